// Applied mechanical loads, scaled by the load-stepping factor s and a time function g(t):
//
//   discrete (on `node`):   R = -s g(t) [F; M]   with [F; M] in one of four frames:
//     global    fixed in the axes of the node's frame (the DOF axes): F = F0
//     inertial  fixed in inertial axes: F = A^T F0, A = orientation of the node's frame
//     node      fixed in the node, rotating with its small rotation theta: F = (I + [theta x]) F0
//     follower  rotating with the node's finite rotation vector theta: F = Rot(theta) F0
//   distributed (along `nodes`, a chain of linear_beam-like segments of six-DOF nodes):
//     a line load p(x) in N/m, varying linearly with arc length from `line_load` at the first node
//     to `line_load_end` at the last, turned into consistent nodal loads with the shape
//     functions of the linear beam (linear axial, cubic Hermite transverse).
//
// Time functions g(t): constant 1; harmonic mean + amplitude cos(2 pi f t + phase); table of
// (t, g) rows (monotone cubic or linear, held at the end values outside); step and ramp from
// 0 to `amplitude` at start_time (ramp over `duration`).
// Tangents are exact: K = dR/dq is zero except for the node and follower frames, where it is
// not symmetric (a follower load is not conservative).
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <rotorkit/connector.hpp>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Rot(theta) = I + a [theta x] + b [theta x]^2 (Rodrigues) and the left Jacobian
// J = I + b [theta x] + c [theta x]^2, with which d(Rot v)/dtheta = -[(Rot v) x] J.
// a = sin p / p, b = (1 - cos p) / p^2, c = (p - sin p) / p^3, series below p = 1e-4.
struct Rotation {
  Eigen::Matrix3d R, J;
  explicit Rotation(const Eigen::Vector3d& theta) {
    const double p2 = theta.squaredNorm(), p = std::sqrt(p2);
    double a, b, c;
    if (p < 1e-4) {
      a = 1 - p2 / 6, b = 0.5 - p2 / 24, c = 1.0 / 6 - p2 / 120;
    } else {
      a = std::sin(p) / p, b = (1 - std::cos(p)) / p2, c = (p - std::sin(p)) / (p2 * p);
    }
    const Eigen::Matrix3d S = skew(theta), S2 = S * S;
    R = Eigen::Matrix3d::Identity() + a * S + b * S2;
    J = Eigen::Matrix3d::Identity() + b * S + c * S2;
  }
};

// g(t), the time function multiplying the load.
class TimeFunction {
 public:
  static rk::ParamList params() {
    return {
        rk::text("time_function", "time function g(t) multiplying the load: constant (g = 1), harmonic, table, step or ramp")
            .one_of({"constant", "harmonic", "table", "step", "ramp"})
            .def(std::string("constant")),
        rk::real("amplitude", "1", "harmonic amplitude; final value of step and ramp").def(1.0),
        rk::real("mean", "1", "harmonic mean value (g = mean + amplitude cos(2 pi f t + phase))").def(0.0),
        rk::real("frequency", "Hz", "harmonic frequency f").non_negative().def(0.0),
        rk::real("phase", "rad", "harmonic phase").def(0.0),
        rk::real("start_time", "s", "time at which step and ramp start").def(0.0),
        rk::real("duration", "s", "rise time of the ramp").positive().def(1.0),
        rk::matrix("table", "s, 1", "rows [t, g] with t strictly increasing (time_function = \"table\"); g is held at the end values outside")
            .def(rk::RealMatrix{}),
        rk::text("interpolation", "table interpolation: monotone_cubic (Fritsch-Carlson, C1, no overshoot) or linear")
            .one_of({"monotone_cubic", "linear"})
            .def(std::string("monotone_cubic")),
    };
  }

  TimeFunction(const rk::Params& p)
      : kind_(p.text("time_function")), amplitude_(p.real("amplitude")), mean_(p.real("mean")),
        omega_(2 * std::numbers::pi * p.real("frequency")), phase_(p.real("phase")), t0_(p.real("start_time")),
        duration_(p.real("duration")), linear_(p.text("interpolation") == "linear") {
    // A key that only other time functions use would be ignored: set, it is refused.
    static const std::map<std::string, std::vector<std::string>> uses = {
        {"constant", {}}, {"harmonic", {"amplitude", "mean", "frequency", "phase"}}, {"table", {"table", "interpolation"}},
        {"step", {"amplitude", "start_time"}}, {"ramp", {"amplitude", "start_time", "duration"}}};
    // (A key at its default is let through: `rotorkit export` writes every default.)
    static const rk::Params defaults = rk::Params::from(params(), {});
    const auto& used = uses.at(kind_);
    for (const char* key : {"amplitude", "mean", "frequency", "phase", "start_time", "duration", "table", "interpolation"})
      if (p.values().at(key) != defaults.values().at(key) && std::find(used.begin(), used.end(), key) == used.end())
        throw rk::Error(fmt::format("'{}' does not apply to time_function = \"{}\"{}", key, kind_,
                                    used.empty() ? " (g = 1)" : fmt::format(", which uses '{}'", fmt::join(used, "', '"))));
    const rk::RealMatrix& t = p.matrix("table");
    if (kind_ != "table") return;
    if (t.size() < 2) throw rk::Error("time_function = \"table\" needs at least 2 rows [t, g] in 'table'");
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i].size() != 2) throw rk::Error(fmt::format("row {} of 'table' has {} entries; each row is [t, g]", i + 1, t[i].size()));
      if (i > 0 && !(t[i][0] > t[i - 1][0]))
        throw rk::Error(fmt::format("'table' times must increase strictly (row {} has {} after {})", i + 1, t[i][0], t[i - 1][0]));
    }
    table_ = rk::ForceLaw(rk::Params::from(rk::ForceLaw::params("", "g", "1", "s, 1"), {{"table", t}}), "");
  }

  double operator()(double t) const {
    if (kind_ == "constant") return 1.0;
    if (kind_ == "harmonic") return mean_ + amplitude_ * std::cos(omega_ * t + phase_);
    if (kind_ == "step") return t >= t0_ ? amplitude_ : 0.0;
    if (kind_ == "ramp") return amplitude_ * std::clamp((t - t0_) / duration_, 0.0, 1.0);
    const auto& x = table_.x;
    const auto& g = table_.f;
    if (t <= x.front()) return g.front();
    if (t >= x.back()) return g.back();
    if (!linear_) return table_(t).first;
    const std::size_t j = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), t) - x.begin());
    return g[j - 1] + (g[j] - g[j - 1]) * (t - x[j - 1]) / (x[j] - x[j - 1]);
  }

 private:
  std::string kind_;
  double amplitude_, mean_, omega_, phase_, t0_, duration_;
  bool linear_;
  rk::ForceLaw table_;
};

bool is_zero(const std::vector<double>& v) {
  for (double x : v)
    if (x != 0.0) return false;
  return true;
}

class AppliedLoad final : public rk::Element {
 public:
  static rk::ParamList params() {
    rk::ParamList p = {
        rk::node_name("node", "loaded node (discrete load)").def(std::string("")),
        rk::reals("force", "N", "force F0 in the axes chosen by 'frame' (scalar node: generalised force in the first entry)")
            .size(3)
            .def(std::vector<double>{0, 0, 0}),
        rk::reals("moment", "N m", "moment M0 in the axes chosen by 'frame'").size(3).def(std::vector<double>{0, 0, 0}),
        rk::text("frame", "axes of the load: global (the node frame's fixed axes), inertial, node (rotates with the node's small rotation) or follower (finite rotation)")
            .one_of({"global", "inertial", "node", "follower"})
            .def(std::string("global")),
        rk::node_names("nodes", "chain of six-DOF nodes carrying a distributed line load (instead of 'node')").def(std::vector<std::string>{}),
        rk::reals("line_load", "N/m", "line load per unit length at the first node of 'nodes', global axes").size(3).def(std::vector<double>{0, 0, 0}),
        rk::reals("line_load_end", "N/m", "line load at the last node of 'nodes' (linear in arc length between; empty: equal to line_load)")
            .size(0, 3)
            .def(std::vector<double>{}),
    };
    for (auto& s : TimeFunction::params()) p.push_back(std::move(s));
    return p;
  }

  AppliedLoad(const rk::Params& p, const rk::BuildContext& ctx) : time_(p) {
    const std::string frame = p.text("frame");
    frame_ = frame == "global" ? Frame::global : frame == "inertial" ? Frame::inertial : frame == "node" ? Frame::node : Frame::follower;
    const auto& f = p.reals("force");
    const auto& m = p.reals("moment");
    nodes_ = p.texts("nodes");
    if (!nodes_.empty()) {
      // Decided on values, not on which keys were written: `rotorkit export` writes every default.
      if (!p.text("node").empty() || !is_zero(p.reals("force")) || !is_zero(p.reals("moment")))
        throw rk::Error("a distributed load takes 'nodes' and 'line_load'; 'node', 'force' and 'moment' belong to a discrete load");
      if (frame_ == Frame::node || frame_ == Frame::follower)
        throw rk::Error("a distributed load is fixed in global or inertial axes; frame = \"node\" and \"follower\" apply to a discrete load");
      build_distributed(p, ctx);
      return;
    }
    if (!is_zero(p.reals("line_load")) || !p.reals("line_load_end").empty()) throw rk::Error("'line_load' needs the chain of nodes 'nodes'");
    if (p.text("node").empty()) throw rk::Error("give 'node' (a discrete load) or 'nodes' (a distributed load)");
    nodes_ = {p.text("node")};
    if (ctx.node(nodes_[0]).kind == rk::NodeKind::scalar) {
      if (frame_ != Frame::global) throw rk::Error(fmt::format("node '{}' is a scalar node: only frame = \"global\" applies", nodes_[0]));
      load_ = Eigen::VectorXd::Constant(1, f[0]);
    } else {
      load_.resize(6);
      load_ << f[0], f[1], f[2], m[0], m[1], m[2];
    }
  }

  std::vector<std::string> node_names() const override { return nodes_; }
  rk::ElementTraits traits() const override {
    return {.applies_loads = true, .symmetric_stiffness = frame_ != Frame::node && frame_ != Frame::follower};
  }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    const double scale = s.load_scale * time_(s.time);
    if (frame_ == Frame::global) {
      r.residual = -scale * load_;
      return;
    }
    if (frame_ == Frame::inertial) {
      // Loads given in inertial axes, expressed in the DOF axes of the element's frame.
      const Eigen::Matrix3d At = s.frame.orientation.transpose();
      r.residual.resize(load_.size());
      for (Eigen::Index k = 0; k + 3 <= load_.size(); k += 3) r.residual.segment<3>(k) = -scale * (At * load_.segment<3>(k));
      return;
    }
    const Eigen::Vector3d theta = s.q.segment<3>(3), F0 = load_.head<3>(), M0 = load_.tail<3>();
    r.residual.resize(6);
    if (frame_ == Frame::node) {
      // F = F0 + theta x F0 = F0 - [F0 x] theta, so dR/dtheta = s [F0 x].
      r.residual.head<3>() = -scale * (F0 + theta.cross(F0));
      r.residual.tail<3>() = -scale * (M0 + theta.cross(M0));
      if (r.want_jacobians) {
        r.K.block<3, 3>(0, 3) = scale * skew(F0);
        r.K.block<3, 3>(3, 3) = scale * skew(M0);
      }
      return;
    }
    const Rotation rot(theta);
    const Eigen::Vector3d F = rot.R * F0, M = rot.R * M0;
    r.residual.head<3>() = -scale * F;
    r.residual.tail<3>() = -scale * M;
    if (r.want_jacobians) {
      r.K.block<3, 3>(0, 3) = scale * skew(F) * rot.J;
      r.K.block<3, 3>(3, 3) = scale * skew(M) * rot.J;
    }
  }

 private:
  enum class Frame { global, inertial, node, follower };

  // Consistent loads of p(xi) = pa (1 - xi) + pb xi on a segment of length L along unit x:
  // axial part with linear shape functions, transverse part with the cubic Hermite functions
  // (moments about x cross the transverse direction, theta = x cross d times the slope).
  void build_distributed(const rk::Params& p, const rk::BuildContext& ctx) {
    if (nodes_.size() < 2) throw rk::Error("'nodes' of a distributed load needs at least 2 nodes (the segment ends)");
    std::vector<Eigen::Vector3d> pos;
    for (const auto& n : nodes_) {
      const rk::NodeInfo& info = ctx.node(n);
      if (info.kind != rk::NodeKind::six_dof) throw rk::Error(fmt::format("node '{}' of a distributed load must be a six-DOF node", n));
      pos.push_back(info.position);
    }
    std::vector<double> s(nodes_.size(), 0.0);  // arc length at each node
    for (std::size_t k = 1; k < nodes_.size(); ++k) {
      const double L = (pos[k] - pos[k - 1]).norm();
      if (L == 0.0) throw rk::Error(fmt::format("nodes '{}' and '{}' coincide: a load segment has zero length", nodes_[k - 1], nodes_[k]));
      s[k] = s[k - 1] + L;
    }
    const Eigen::Vector3d p0(p.reals("line_load").data());
    const auto& end = p.reals("line_load_end");
    if (!end.empty() && end.size() != 3) throw rk::Error(fmt::format("'line_load_end' has {} entries (expected 3, or none)", end.size()));
    const Eigen::Vector3d p1 = end.empty() ? p0 : Eigen::Vector3d(end.data());
    load_.setZero(6 * static_cast<Eigen::Index>(nodes_.size()));
    for (std::size_t k = 1; k < nodes_.size(); ++k) {
      const double L = s[k] - s[k - 1];
      const Eigen::Vector3d x = (pos[k] - pos[k - 1]) / L;
      const Eigen::Vector3d pa = p0 + (p1 - p0) * (s[k - 1] / s.back()), pb = p0 + (p1 - p0) * (s[k] / s.back());
      const Eigen::Vector3d aa = x * x.dot(pa), ab = x * x.dot(pb);  // axial parts
      const Eigen::Vector3d ta = pa - aa, tb = pb - ab;              // transverse parts
      auto a = load_.segment<6>(6 * static_cast<Eigen::Index>(k - 1));
      auto b = load_.segment<6>(6 * static_cast<Eigen::Index>(k));
      a.head<3>() += L * (2 * aa + ab) / 6 + L * (7 * ta + 3 * tb) / 20;
      b.head<3>() += L * (aa + 2 * ab) / 6 + L * (3 * ta + 7 * tb) / 20;
      a.tail<3>() += x.cross(L * L * (3 * ta + 2 * tb) / 60);
      b.tail<3>() -= x.cross(L * L * (2 * ta + 3 * tb) / 60);
    }
  }

  std::vector<std::string> nodes_;
  Frame frame_ = Frame::global;
  TimeFunction time_;
  Eigen::VectorXd load_;  // F0, M0 per node (global and inertial: the nodal loads)
};

// The conformance kit checks every element of this model: all four frames, a distributed load
// and each kind of time function.
const char* example = R"(
[[nodes]]
name = "root"
[[nodes]]
name = "mid"
position = [1.0, 0.2, 0.0]
[[nodes]]
name = "tip"
position = [2.0, 0.0, 0.3]
[[elements]]
type = "applied_load"
name = "tip_load"
node = "tip"
force = [0.0, 0.0, -100.0]
moment = [5.0, 0.0, 0.0]
[[elements]]
type = "applied_load"
name = "inertial_harmonic"
node = "mid"
frame = "inertial"
force = [10.0, 20.0, 0.0]
time_function = "harmonic"
amplitude = 0.5
mean = 1.0
frequency = 2.0
phase = 0.3
[[elements]]
type = "applied_load"
name = "node_frame"
node = "tip"
frame = "node"
force = [30.0, -20.0, 50.0]
moment = [4.0, 6.0, -2.0]
time_function = "ramp"
duration = 0.5
[[elements]]
type = "applied_load"
name = "follower"
node = "mid"
frame = "follower"
force = [-40.0, 10.0, 25.0]
moment = [3.0, -5.0, 8.0]
time_function = "table"
table = [[0.0, 0.0], [0.2, 0.5], [0.5, 1.5], [1.0, 1.0]]
[[elements]]
type = "applied_load"
name = "line_load"
nodes = ["root", "mid", "tip"]
line_load = [0.0, 10.0, -200.0]
line_load_end = [5.0, 0.0, -50.0]
time_function = "step"
start_time = 0.1
)";

}  // namespace

ROTORKIT_PLUGIN("applied_load", "1.1.0") {
  registry.add<rk::Element, AppliedLoad>(
      {"applied_load",
       "nodal force and moment (global, inertial, node-fixed or follower axes) or a distributed line load along a beam, times a time function",
       AppliedLoad::params(), example});
}

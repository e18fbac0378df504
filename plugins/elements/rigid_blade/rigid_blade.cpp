// Rigid blade on a hinge: 7 DOFs = the hub node's six (small hub translations and rotations)
// plus the hinge angle (a scalar node, exact: any size). The blade runs along +x of its axes from
// a hinge at `offset`; its mass per length comes from a table. The residual is the d'Alembert
// inertia of the blade in the element's moving frame (centrifugal, Coriolis, frame
// acceleration) plus a hinge spring and damper; K, C, M are its exact derivatives.
#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

constexpr int N = 7;
using Vec = Eigen::Matrix<double, N, 1>;
using Mat = Eigen::Matrix<double, N, N>;
using Mat3N = Eigen::Matrix<double, 3, N>;
using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;

M3 skew(const V3& a) {
  M3 s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

class RigidBlade final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_names("nodes", "the hub node (six-DOF) and the hinge-angle node (scalar)").size(2),
        rk::text("hinge", "flap: the angle turns the blade about -y (positive lifts the tip to +z); lag: about +z (positive leads toward +y)")
            .one_of({"flap", "lag"})
            .def(std::string("flap")),
        rk::real("offset", "m", "hinge offset: distance of the hinge from the hub node along the blade axis (+x)").non_negative().def(0.0),
        rk::matrix("mass", "m, kg/m",
                   "distributed mass: rows [r, mass per length] with r from the hub node, increasing, r >= offset; linear in between "
                   "(or give blade_mass, first_moment and second_moment)")
            .def(rk::RealMatrix{}),
        rk::real("blade_mass", "kg", "the blade's mass (with first_moment and second_moment, instead of the 'mass' table)").non_negative().def(0.0),
        rk::real("first_moment", "kg m", "the blade's first mass moment about the hinge, S = int m' s ds (s from the hinge)").non_negative().def(0.0),
        rk::real("second_moment", "kg m^2", "the blade's second mass moment about the hinge, I = int m' s^2 ds (the flap or lag inertia)")
            .non_negative()
            .def(0.0),
        rk::real("k", "N m/rad", "hinge spring stiffness").non_negative().def(0.0),
        rk::real("c", "N m s/rad", "hinge damper coefficient").non_negative().def(0.0),
        rk::real("angle0", "rad", "hinge angle at which the spring is free (e.g. precone)").def(0.0),
    };
  }

  RigidBlade(const rk::Params& p, const rk::BuildContext& ctx)
      : nodes_(p.texts("nodes")), lag_(p.text("hinge") == "lag"), e_(p.real("offset")), k_(p.real("k")), c_(p.real("c")), angle0_(p.real("angle0")) {
    if (ctx.node(nodes_[0]).kind != rk::NodeKind::six_dof) throw rk::Error(fmt::format("the hub node '{}' must be a six-DOF node", nodes_[0]));
    if (ctx.node(nodes_[1]).kind != rk::NodeKind::scalar)
      throw rk::Error(fmt::format("the hinge-angle node '{}' must be a scalar node (kind = \"scalar\")", nodes_[1]));
    hub_ = ctx.node(nodes_[0]).position;
    const auto& table = p.matrix("mass");
    const bool lumped = p.real("blade_mass") > 0 || p.real("first_moment") > 0 || p.real("second_moment") > 0;
    if (lumped == !table.empty())
      throw rk::Error(lumped ? "give the mass either as the 'mass' table or as blade_mass, first_moment and second_moment, not both"
                             : "give the blade's mass: the 'mass' table, or blade_mass, first_moment and second_moment");
    if (lumped) {
      lumped_points(p.real("blade_mass"), p.real("first_moment"), p.real("second_moment"));
      return;
    }
    if (table.size() < 2) throw rk::Error("'mass' needs at least two rows [r, mass per length]");
    for (std::size_t i = 0; i < table.size(); ++i) {
      if (table[i].size() != 2) throw rk::Error(fmt::format("row {} of 'mass' must be [r, mass per length]", i + 1));
      if (table[i][0] < e_) throw rk::Error(fmt::format("row {} of 'mass' lies inboard of the hinge (r = {} < offset = {})", i + 1, table[i][0], e_));
      if (table[i][1] < 0) throw rk::Error(fmt::format("row {} of 'mass' has a negative mass per length", i + 1));
      if (i > 0 && table[i][0] <= table[i - 1][0]) throw rk::Error(fmt::format("the stations of 'mass' must increase (row {})", i + 1));
    }
    // Two-point Gauss per table segment: exact, since the integrands are cubic in r there
    // (linear mass per length times quadratic kinetic terms).
    const double g = 0.5 / std::sqrt(3.0);
    for (std::size_t i = 0; i + 1 < table.size(); ++i) {
      const double r0 = table[i][0], r1 = table[i + 1][0], m0 = table[i][1], m1 = table[i + 1][1], len = r1 - r0;
      for (double t : {0.5 - g, 0.5 + g}) {
        const double w = 0.5 * len * (m0 + (m1 - m0) * t);
        if (w > 0) points_.push_back({w, r0 + t * len - e_});
      }
    }
    if (points_.empty()) throw rk::Error("the blade has no mass: give a positive mass per length in 'mass'");
  }

  std::vector<std::string> node_names() const override { return nodes_; }

  // The element's kinetic terms are quadratic in the distance s from the hinge, so the blade's
  // mass M and its first and second moments S and I about the hinge are all it needs: two points
  // of M/2 at s = S/M -+ sqrt(I/M - (S/M)^2) carry exactly these moments (I M >= S^2 for any
  // real mass distribution, with equality for a point mass).
  void lumped_points(double M, double S, double I) {
    if (!(M > 0)) throw rk::Error("blade_mass must be positive when the blade's mass is given by its moments");
    const double c = S / M, spread = I / M - c * c;
    if (spread < -1e-12 * std::max(I / M, 1e-300))
      throw rk::Error(fmt::format("second_moment {} kg m^2 is below first_moment^2 / blade_mass = {} kg m^2: no mass distribution has these "
                                  "moments",
                                  I, S * S / M));
    const double d = std::sqrt(std::max(spread, 0.0));
    points_.push_back({0.5 * M, c - d});
    points_.push_back({0.5 * M, c + d});
  }

  void evaluate(const rk::ElementState& st, rk::ElementResult& r) const override {
    const Vec q = st.q, qd = st.qd, qdd = st.qdd;
    const V3 th = q.segment<3>(3), thd = qd.segment<3>(3);
    const double b = q[6], bd = qd[6];
    // Blade direction d(b) and its derivatives; planar rotation, so d'' = -d.
    const V3 d = lag_ ? V3(std::cos(b), std::sin(b), 0) : V3(std::cos(b), 0, std::sin(b));
    const V3 d1 = lag_ ? V3(-std::sin(b), std::cos(b), 0) : V3(-std::sin(b), 0, std::cos(b));
    const M3 W = skew(st.frame.omega), Wd = skew(st.frame.omega_dot);
    const M3 I3 = M3::Identity(), Tth = I3 + skew(th);
    const bool jac = r.want_jacobians;
    Vec R = Vec::Zero();
    Mat K = Mat::Zero(), C = Mat::Zero(), M = Mat::Zero();
    for (const auto& [mass, s] : points_) {
      // X = hub + u + (I + [th x]) p(b), p = e x + s d(b): exact in b, first order in the hub
      // rotation (the node's small rotations).
      const V3 p = V3(e_, 0, 0) + s * d, p1 = s * d1, p2 = -s * d, p3 = -s * d1;
      const V3 X = hub_ + q.segment<3>(0) + Tth * p;
      Mat3N J;
      J.block<3, 3>(0, 0) = I3, J.block<3, 3>(0, 3) = -skew(p), J.col(6) = Tth * p1;
      // Second derivatives: d2X/dth_i db = e_i x p1, d2X/db2 = Tth p2.
      const V3 Xbb = Tth * p2;
      const V3 h = 2 * bd * thd.cross(p1) + bd * bd * Xbb;  // [q'^T H_i q']_i
      const V3 a = J * qdd + h + 2 * W * (J * qd) + (Wd + W * W) * X + st.frame.origin_acceleration;
      R += mass * J.transpose() * a;
      if (!jac) continue;
      // D(v): d(J v)/dq, rows (H_i v)^T; D3 = d h / dq at fixed q'.
      auto D = [&](const Vec& v) {
        Mat3N out = Mat3N::Zero();
        out.block<3, 3>(0, 3) = -v[6] * skew(p1);
        out.col(6) = v.segment<3>(3).cross(p1) + v[6] * Xbb;
        return out;
      };
      Mat3N D3 = Mat3N::Zero();
      D3.block<3, 3>(0, 3) = -bd * bd * skew(p2);
      D3.col(6) = 2 * bd * thd.cross(p2) + bd * bd * Tth * p3;
      const Mat3N Dqd = D(qd);
      Mat aH = Mat::Zero();  // sum_i a_i H_i
      const V3 t = p1.cross(a);
      aH.block<3, 1>(3, 6) = t, aH.block<1, 3>(6, 3) = t.transpose();
      aH(6, 6) = a.dot(Xbb);
      K += mass * (aH + J.transpose() * (D(qdd) + D3 + 2 * W * Dqd + (Wd + W * W) * J));
      C += 2 * mass * J.transpose() * (Dqd + W * J);
      M += mass * J.transpose() * J;
    }
    R[6] += k_ * (b - angle0_) + c_ * bd;
    r.residual = R;
    if (jac) {
      K(6, 6) += k_, C(6, 6) += c_;
      r.K = K, r.C = C, r.M = M;
    }
  }

 private:
  struct Point {
    double mass;  // kg
    double s;     // distance from the hinge, m
  };
  std::vector<std::string> nodes_;
  bool lag_;
  double e_, k_, c_, angle0_;
  V3 hub_;
  std::vector<Point> points_;
};

// Three rigid flapping blades, 5 % hinge offset, flap spring and damper, on a fixed hub.
const char* example = R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
blades = 3
omega = 40.0
[[subsystems.nodes]]
name = "hub"
[[subsystems.constraints]]
type = "fix"
node = "hub"
[[subsystems.primitives]]
name = "blade"
[[subsystems.primitives.nodes]]
name = "beta"
kind = "scalar"
[[subsystems.primitives.elements]]
type = "rigid_blade"
nodes = ["hub", "beta"]
offset = 0.25
mass = [[0.25, 6.0], [2.0, 5.0], [5.0, 4.0]]
k = 2000.0
c = 50.0
[[analyses]]
type = "static"
[[analyses]]
type = "eigen"
damped = true
modes = 3
)";

}  // namespace

ROTORKIT_PLUGIN("rigid_blade", "1.0.0") {
  registry.add<rk::Element, RigidBlade>(
      {"rigid_blade", "rigid blade on a flap or lag hinge at an offset, 7 DOFs (hub + exact hinge angle), inertia in the rotating frame",
       RigidBlade::params(), example});
}

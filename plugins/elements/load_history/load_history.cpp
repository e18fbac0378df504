// Time-dependent generalised force on one DOF of a node: R = -s f(t) on that DOF, with f(t) one
// of the input histories of a transient analysis (t0 = start_time, A = amplitude):
//   step      f = A for t >= t0, else 0
//   ramp      f = A min(1, (t - t0)/duration) for t >= t0, else 0
//   doublet   f = +A on [t0, t0 + duration/2), -A on [t0 + duration/2, t0 + duration), else 0
//   pulse     f = A on [t0, t0 + duration), else 0
//   harmonic  f = A cos(omega (t - t0) + phase) for t >= t0 (all t when start_time = -inf default)
//   table     f linear in the rows [[t, f], ...] of `table`, held constant beyond its ends (A scales it)
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

class LoadHistory final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_name("node", "loaded node"),
        rk::text("dof", "loaded DOF: ux, uy, uz (force) or rx, ry, rz (moment); q on a scalar node").def(std::string("q")),
        rk::text("shape", "time function").one_of({"step", "ramp", "doublet", "pulse", "harmonic", "table"}),
        rk::real("amplitude", "N or N m", "amplitude A (scales the table values too)").def(1.0),
        rk::real("start_time", "s", "time t0 the input starts (harmonic: phase reference)").def(0.0),
        rk::real("duration", "s", "ramp rise time, pulse length, or full doublet length").positive().def(1.0),
        rk::real("omega", "rad/s", "circular frequency of the harmonic input").non_negative().def(0.0),
        rk::real("phase", "rad", "phase of the harmonic input").def(0.0),
        rk::flag("harmonic_before_start", "harmonic input also acts before start_time (a steady periodic forcing)").def(true),
        rk::matrix("table", "s, N", "rows [t, f] with increasing t (shape = \"table\")").def(rk::RealMatrix{}),
    };
  }

  LoadHistory(const rk::Params& p, const rk::BuildContext& ctx)
      : node_(p.text("node")), shape_(p.text("shape")), A_(p.real("amplitude")), t0_(p.real("start_time")),
        T_(p.real("duration")), w_(p.real("omega")), phase_(p.real("phase")), always_(p.flag("harmonic_before_start")),
        table_(p.matrix("table")) {
    const rk::NodeInfo& n = ctx.node(node_);
    index_ = rk::dof_index(n.kind, p.text("dof"));
    if (index_ < 0)
      throw rk::Error(fmt::format("'dof' = \"{}\" is not a DOF of node '{}' (use {})", p.text("dof"), node_,
                                  n.kind == rk::NodeKind::scalar ? "q" : "ux, uy, uz, rx, ry or rz"));
    size_ = rk::dof_count(n.kind);
    // A key that only other shapes use would be ignored: set to other than its default (which
    // `rotorkit export` writes), it is refused.
    static const std::map<std::string, std::vector<std::string>> uses = {
        {"step", {"amplitude", "start_time"}},
        {"ramp", {"amplitude", "start_time", "duration"}},
        {"doublet", {"amplitude", "start_time", "duration"}},
        {"pulse", {"amplitude", "start_time", "duration"}},
        {"harmonic", {"amplitude", "start_time", "omega", "phase", "harmonic_before_start"}},
        {"table", {"amplitude", "table"}}};
    const auto& used = uses.at(shape_);
    static const std::vector<std::string> keys = {"amplitude", "start_time", "duration", "omega", "phase", "harmonic_before_start", "table"};
    for (const auto& s : params())
      if (std::find(keys.begin(), keys.end(), s.name) != keys.end() && p.values().at(s.name) != *s.default_value &&
          std::find(used.begin(), used.end(), s.name) == used.end())
        throw rk::Error(fmt::format("'{}' does not apply to shape = \"{}\", which uses '{}'", s.name, shape_, fmt::join(used, "', '")));
    if (shape_ == "table") {
      if (table_.size() < 2) throw rk::Error("shape \"table\" needs at least two rows [t, f] in 'table'");
      for (std::size_t i = 0; i < table_.size(); ++i) {
        if (table_[i].size() != 2) throw rk::Error(fmt::format("row {} of 'table' must be [t, f] (two numbers)", i + 1));
        if (i && !(table_[i][0] > table_[i - 1][0])) throw rk::Error(fmt::format("the times in 'table' must increase (row {})", i + 1));
      }
    }
  }

  std::vector<std::string> node_names() const override { return {node_}; }
  rk::ElementTraits traits() const override { return {.applies_loads = true}; }

  double value(double t) const {
    if (shape_ == "harmonic") return (always_ || t >= t0_) ? A_ * std::cos(w_ * (t - t0_) + phase_) : 0.0;
    if (shape_ == "table") {
      if (t <= table_.front()[0]) return A_ * table_.front()[1];
      if (t >= table_.back()[0]) return A_ * table_.back()[1];
      auto it = std::upper_bound(table_.begin(), table_.end(), t, [](double x, const std::vector<double>& r) { return x < r[0]; });
      const auto& b = *it;
      const auto& a = *(it - 1);
      return A_ * (a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0]));
    }
    if (t < t0_) return 0.0;
    if (shape_ == "step") return A_;
    if (shape_ == "ramp") return A_ * std::min(1.0, (t - t0_) / T_);
    if (shape_ == "pulse") return t < t0_ + T_ ? A_ : 0.0;
    // doublet
    if (t < t0_ + 0.5 * T_) return A_;
    return t < t0_ + T_ ? -A_ : 0.0;
  }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    r.residual.setZero(size_);
    r.residual[index_] = -s.load_scale * value(s.time);
  }

 private:
  std::string node_, shape_;
  double A_, t0_, T_, w_, phase_;
  bool always_;
  rk::RealMatrix table_;
  int index_ = 0, size_ = 1;
};

const char* example = R"(
[[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "load_history"
node = "a"
shape = "harmonic"
amplitude = 10.0
omega = 6.0
)";

}  // namespace

ROTORKIT_PLUGIN("load_history", "1.0.0") {
  registry.add<rk::Element, LoadHistory>({"load_history", "generalised force on one node DOF following a step, ramp, doublet, pulse, harmonic or table time history", LoadHistory::params(), example});
}

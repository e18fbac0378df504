// Planar pendulum: a point mass m on a rigid massless rod of length L about a revolute axis, in
// uniform gravity g. One scalar-node DOF theta (rad, 0 = hanging straight down). Exact
// nonlinear residual and tangents:
//   R = m L^2 theta'' + m g L sin(theta),  K = m g L cos(theta),  M = m L^2.
#include <cmath>

#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

class Pendulum final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_name("node", "scalar node carrying the swing angle theta (0 = hanging down)"),
        rk::real("mass", "kg", "point mass at the end of the rod").positive(),
        rk::real("length", "m", "rod length from the axis to the mass").positive(),
        rk::real("g", "m/s^2", "gravitational acceleration").non_negative().def(9.80665),
    };
  }

  Pendulum(const rk::Params& p, const rk::BuildContext& ctx)
      : node_(p.text("node")), m_(p.real("mass")), L_(p.real("length")), g_(p.real("g")) {
    if (ctx.node(node_).kind != rk::NodeKind::scalar)
      throw rk::Error(fmt::format("node '{}' must be a scalar node (kind = \"scalar\"): the pendulum has one DOF", node_));
  }

  std::vector<std::string> node_names() const override { return {node_}; }
  // Gravity holds it: rigid-body rotation about the axis is resisted (a restoring moment).
  rk::ElementTraits traits() const override { return {.grounded = true}; }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    const double th = s.q[0];
    r.residual.resize(1);
    r.residual[0] = m_ * L_ * L_ * s.qdd[0] + m_ * g_ * L_ * std::sin(th);
    if (r.want_jacobians) {
      r.K(0, 0) = m_ * g_ * L_ * std::cos(th);
      r.M(0, 0) = m_ * L_ * L_;
    }
  }

 private:
  std::string node_;
  double m_, L_, g_;
};

const char* example = R"(
[[nodes]]
name = "pivot"
kind = "scalar"
[[elements]]
type = "pendulum"
node = "pivot"
mass = 2.0
length = 1.5
)";

}  // namespace

ROTORKIT_PLUGIN("pendulum", "1.0.0") {
  registry.add<rk::Element, Pendulum>({"pendulum", "point mass on a rigid rod about a revolute axis in gravity, exact large-angle residual", Pendulum::params(), example});
}

// Mathieu oscillator on a scalar node: a periodic-coefficient element, the reference problem of
// Floquet analysis. In dimensionless time tau = omega t the equation is the Mathieu equation
//     y_tautau + (a - 2 q cos 2 tau) y = 0       (Abramowitz & Stegun 20.1.1),
// so in time t:  R = m y'' + c y' + m omega^2 (a - 2 q cos 2 omega t) y  (period pi / omega).
#include <cmath>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

class Mathieu final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_name("node", "scalar node carrying y"),
        rk::real("a", "1", "Mathieu parameter a (mean stiffness in units of m omega^2)").def(0.0),
        rk::real("q", "1", "Mathieu parameter q (stiffness modulation: k = m omega^2 (a - 2 q cos 2 omega t))").def(0.0),
        rk::real("omega", "rad/s", "time scale omega: tau = omega t, stiffness period pi / omega").positive().def(1.0),
        rk::real("mass", "kg", "generalised mass m").positive().def(1.0),
        rk::real("damping", "N s/m", "viscous damping c (det of the monodromy matrix is exp(-c T / m))").non_negative().def(0.0),
    };
  }

  Mathieu(const rk::Params& p, const rk::BuildContext& ctx)
      : node_(p.text("node")), a_(p.real("a")), q_(p.real("q")), w_(p.real("omega")), m_(p.real("mass")), c_(p.real("damping")) {
    if (ctx.node(node_).kind != rk::NodeKind::scalar) throw rk::Error("the mathieu element needs a scalar node (kind = \"scalar\")");
  }

  std::vector<std::string> node_names() const override { return {node_}; }
  rk::ElementTraits traits() const override { return {.grounded = true}; }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    const double k = m_ * w_ * w_ * (a_ - 2 * q_ * std::cos(2 * w_ * s.time));
    r.residual.setConstant(1, m_ * s.qdd[0] + c_ * s.qd[0] + k * s.q[0]);
    if (r.want_jacobians) {
      r.K.setConstant(1, 1, k);
      r.C.setConstant(1, 1, c_);
      r.M.setConstant(1, 1, m_);
    }
  }

 private:
  std::string node_;
  double a_, q_, w_, m_, c_;
};

const char* example = R"(
[[nodes]]
name = "y"
kind = "scalar"
[[elements]]
type = "mathieu"
node = "y"
a = 0.5
q = 1.0
damping = 0.01
)";

}  // namespace

ROTORKIT_PLUGIN("mathieu", "1.0.0") {
  registry.add<rk::Element, Mathieu>(
      {"mathieu", "Mathieu oscillator y'' + (a - 2 q cos 2 omega t) omega^2 y = 0 on a scalar node (periodic stiffness)", Mathieu::params(),
       example});
}

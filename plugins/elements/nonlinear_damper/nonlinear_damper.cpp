// Nonlinear damper, node-node or node-ground, translational or rotational (rk::Connector),
// d = P q, v = P q'. Three models:
//   viscous       F = fd(v)
//   kelvin_voigt  F = fs(d) + fd(v)                      (spring and damper in parallel)
//   zener         F = fs(d) + k2 (d - y),  k2 (d - y) = fd(y')   (elastomeric lead-lag damper:
//                 a spring in parallel with a series spring-damper; y, the damper stroke, is an
//                 internal DOF with residual fd(y') - k2 (d - y) and no mass)
// fs and fd are rk::ForceLaw (polynomial or monotone-cubic table); tangents are exact.
#include <rotorkit/connector.hpp>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

class NonlinearDamper final : public rk::Element {
 public:
  static rk::ParamList params() {
    rk::ParamList p = rk::Connector::params();
    p.push_back(rk::text("model", "viscous: F = fd(v); kelvin_voigt: F = fs(d) + fd(v); zener: elastomeric, fs(d) in parallel with a spring k2 in series with fd")
                    .one_of({"viscous", "kelvin_voigt", "zener"})
                    .def(std::string("viscous")));
    for (auto& s : rk::ForceLaw::params("", "the damper force fd(v)", "N s^k/m^k or N m s^k/rad^k", "m/s or rad/s, N or N m")) p.push_back(s);
    for (auto& s : rk::ForceLaw::params("spring_", "the parallel spring force fs(d) (kelvin_voigt, zener)", "N/m^k or N m/rad^k", "m or rad, N or N m"))
      p.push_back(s);
    p.push_back(rk::real("series_stiffness", "N/m or N m/rad", "stiffness k2 in series with the damper (zener)").non_negative().def(0.0));
    return p;
  }

  NonlinearDamper(const rk::Params& p, const rk::BuildContext& ctx) : c_(p, ctx), damper_(p, "") {
    const std::string& model = p.text("model");
    zener_ = model == "zener";
    // Judged by value, not by being written: `rotorkit export` writes every default (empty laws, k2 = 0).
    const bool spring_given = !p.reals("spring_coefficients").empty() || !p.matrix("spring_table").empty();
    if (model == "viscous") {
      if (spring_given) throw rk::Error("'spring_coefficients'/'spring_table' need model = \"kelvin_voigt\" or \"zener\"");
    } else {
      spring_ = rk::ForceLaw(p, "spring_");
      has_spring_ = true;
    }
    k2_ = p.real("series_stiffness");
    if (zener_ && !(k2_ > 0)) throw rk::Error("model = \"zener\" needs 'series_stiffness' > 0");
    if (!zener_ && k2_ != 0.0) throw rk::Error("'series_stiffness' belongs to model = \"zener\"");
  }

  std::vector<std::string> node_names() const override { return c_.nodes; }
  int internal_state_count() const override { return zener_ ? 1 : 0; }
  rk::ElementTraits traits() const override { return {.grounded = c_.nodes.size() == 1}; }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    const Eigen::Index n = c_.P.size();
    const double d = c_.P.dot(s.q.head(n));
    const auto [fs, ks] = has_spring_ ? spring_(d) : std::pair{0.0, 0.0};
    if (!zener_) {
      const auto [fd, cd] = damper_(c_.P.dot(s.qd.head(n)));
      r.residual = (fs + fd) * c_.P.transpose();
      if (r.want_jacobians) r.K = ks * c_.P.transpose() * c_.P, r.C = cd * c_.P.transpose() * c_.P;
      return;
    }
    const double y = s.q[n], stroke_force = k2_ * (d - y);
    const auto [fd, cd] = damper_(s.qd[n]);
    r.residual.head(n) = (fs + stroke_force) * c_.P.transpose();
    r.residual[n] = fd - stroke_force;
    if (!r.want_jacobians) return;
    r.K.topLeftCorner(n, n) = (ks + k2_) * c_.P.transpose() * c_.P;
    r.K.topRightCorner(n, 1) = -k2_ * c_.P.transpose();
    r.K.bottomLeftCorner(1, n) = -k2_ * c_.P;
    r.K(n, n) = k2_;
    r.C(n, n) = cd;
  }

 private:
  rk::Connector c_;
  rk::ForceLaw damper_, spring_;
  bool zener_ = false, has_spring_ = false;
  double k2_ = 0.0;
};

const char* example = R"(
[[nodes]]
name = "a"
[[nodes]]
name = "b"
position = [0.0, 2.0, 0.0]
[[nodes]]
name = "lag"
kind = "scalar"
[[elements]]
type = "nonlinear_damper"
name = "quadratic"
nodes = ["a", "b"]
direction = [0.0, 1.0, 0.0]
coefficients = [20.0, 300.0]
odd = true
[[elements]]
type = "nonlinear_damper"
name = "kelvin_voigt"
nodes = ["b"]
kind = "rotational"
direction = [0.0, 0.0, 1.0]
model = "kelvin_voigt"
table = [[-2.0, -45.0], [-1.0, -25.0], [0.0, 0.0], [1.0, 25.0], [2.0, 45.0]]
spring_coefficients = [1000.0, 0.0, 2.0e4]
[[elements]]
type = "nonlinear_damper"
name = "elastomeric"
nodes = ["lag"]
model = "zener"
spring_coefficients = [5.0e3]
series_stiffness = 2.0e4
coefficients = [150.0, 0.0, 40.0]
)";

}  // namespace

ROTORKIT_PLUGIN("nonlinear_damper", "1.0.0") {
  registry.add<rk::Element, NonlinearDamper>(
      {"nonlinear_damper", "nonlinear viscous, Kelvin-Voigt or elastomeric (Zener) damper with polynomial or tabulated laws", NonlinearDamper::params(),
       example});
}

// Rigid blade on a lag hinge, written in the inertial frame. The hub centre H = H0 + (x, y)
// translates in its plane (DOFs of a six-DOF hub node, ux and uy, or of two scalar nodes) and
// spins at its rotor's constant speed: azimuth psi(t) = w t + psi_k, w = +-Omega (ccw / cw about
// +z), Omega and the sense being those of the rotor subsystem the element is declared in
// (BuildContext::rotor()), so a rotor's speed is written once and a sweep of "<rotor>.omega"
// turns every blade. The element is a rotating-nonrotating coupling: its hub nodes belong to the
// non-rotating airframe (any frame); it is written in inertial axes and adds its own spin, so it
// takes no frame motion. The hinge sits at e (cos psi, sin psi) from H; the blade's axis makes the angle
// theta = psi + zeta with x, zeta the lag angle (about +z, a scalar node). With the blade's mass m,
// first and second mass moments S, I about the hinge, Lagrange's equations are, exactly:
//   R_x    = m x'' - m e w^2 cos psi - S zeta'' sin theta - S (w + zeta')^2 cos theta
//   R_y    = m y'' - m e w^2 sin psi + S zeta'' cos theta - S (w + zeta')^2 sin theta
//   R_zeta = I zeta'' + S e w^2 sin zeta - S x'' sin theta + S y'' cos theta + k zeta + c zeta'
// (k, c: a lag spring and damper between hub and blade). K, C, M are their exact derivatives.
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>
#include <rotorkit/system.hpp>

namespace {

class RigidLagBlade final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_name("hub", "six-DOF hub node whose ux, uy are the hub centre's in-plane translation (or give hub_x and hub_y)").def(std::string("")),
        rk::node_name("hub_x", "scalar node: hub centre translation along x (with hub_y, instead of hub)").def(std::string("")),
        rk::node_name("hub_y", "scalar node: hub centre translation along y").def(std::string("")),
        rk::node_name("lag", "scalar node carrying the lag angle zeta (rad, about +z, 0 = radial)"),
        rk::real("azimuth", "rad", "azimuth psi_k of this blade's hinge at t = 0, from +x about +z").def(0.0),
        rk::real("hinge_offset", "m", "distance e of the lag hinge from the hub centre").non_negative(),
        rk::real("mass", "kg", "blade mass m (outboard of the hinge)").positive(),
        rk::real("first_moment", "kg m", "first mass moment S of the blade about the hinge").non_negative(),
        rk::real("second_moment", "kg m^2", "second mass moment I of the blade about the hinge (its lag inertia); I >= S^2 / m").positive(),
        rk::real("lag_stiffness", "N m/rad", "lag spring between hub and blade").non_negative().def(0.0),
        rk::real("lag_damping", "N m s/rad", "lag damper between hub and blade").non_negative().def(0.0),
    };
  }

  RigidLagBlade(const rk::Params& p, const rk::BuildContext& ctx)
      : w_(spin(ctx)), psi0_(p.real("azimuth")), e_(p.real("hinge_offset")), m_(p.real("mass")), S_(p.real("first_moment")),
        I_(p.real("second_moment")), k_(p.real("lag_stiffness")), c_(p.real("lag_damping")) {
    const std::string hub = p.text("hub"), hx = p.text("hub_x"), hy = p.text("hub_y");
    if (!hub.empty() == (!hx.empty() || !hy.empty()) || (hub.empty() && (hx.empty() || hy.empty())))
      throw rk::Error("give either hub (a six-DOF node) or both hub_x and hub_y (scalar nodes)");
    auto need = [&](const std::string& n, rk::NodeKind kind, const char* what) {
      if (ctx.node(n).kind != kind) throw rk::Error(fmt::format("node '{}' must be {}", n, what));
    };
    if (!hub.empty()) {
      need(hub, rk::NodeKind::six_dof, "a six-DOF node (hub)");
      nodes_ = {hub};
      iz_ = 6;
    } else {
      need(hx, rk::NodeKind::scalar, "a scalar node (hub_x)");
      need(hy, rk::NodeKind::scalar, "a scalar node (hub_y)");
      nodes_ = {hx, hy};
      iz_ = 2;
    }
    need(p.text("lag"), rk::NodeKind::scalar, "a scalar node (lag)");
    nodes_.push_back(p.text("lag"));
    if (I_ * m_ < S_ * S_)
      throw rk::Error(fmt::format("second_moment {} kg m^2 is below first_moment^2 / mass = {} kg m^2: no real blade has that", I_, S_ * S_ / m_));
  }

  // w = +-Omega of the rotor subsystem the element is declared in (+ ccw, - cw).
  static double spin(const rk::BuildContext& ctx) {
    const rk::RotorInfo* r = ctx.rotor();
    if (!r)
      throw rk::Error("a rigid_lag_blade turns with its rotor: declare it in a rotor subsystem ([[subsystems]] kind = \"rotor\", whose omega "
                      "and direction it takes); its hub nodes may stay in the airframe");
    return r->omega * r->direction;
  }

  std::vector<std::string> node_names() const override { return nodes_; }
  // The prescribed spin refers to ground; the gyroscopic/centrifugal coupling is not conservative.
  // It couples the rotor (its lag angle) to the non-rotating hub, so its nodes may be in different frames.
  rk::ElementTraits traits() const override { return {.grounded = true, .symmetric_stiffness = false, .spans_frames = true}; }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    const int x = 0, y = 1, z = iz_;
    const double zeta = s.q[z], zd = s.qd[z], zdd = s.qdd[z];
    const double xdd = s.qdd[x], ydd = s.qdd[y];
    const double psi = w_ * s.time + psi0_, th = psi + zeta;
    const double cp = std::cos(psi), sp = std::sin(psi), ct = std::cos(th), st = std::sin(th);
    const double wt = w_ + zd, w2 = w_ * w_;
    r.residual[x] = m_ * xdd - m_ * e_ * w2 * cp - S_ * zdd * st - S_ * wt * wt * ct;
    r.residual[y] = m_ * ydd - m_ * e_ * w2 * sp + S_ * zdd * ct - S_ * wt * wt * st;
    r.residual[z] = I_ * zdd + S_ * e_ * w2 * std::sin(zeta) - S_ * xdd * st + S_ * ydd * ct + k_ * zeta + c_ * zd;
    if (!r.want_jacobians) return;
    r.K(x, z) = -S_ * zdd * ct + S_ * wt * wt * st;
    r.K(y, z) = -S_ * zdd * st - S_ * wt * wt * ct;
    r.K(z, z) = S_ * e_ * w2 * std::cos(zeta) - S_ * xdd * ct - S_ * ydd * st + k_;
    r.C(x, z) = -2 * S_ * wt * ct;
    r.C(y, z) = -2 * S_ * wt * st;
    r.C(z, z) = c_;
    r.M(x, x) = m_, r.M(y, y) = m_, r.M(z, z) = I_;
    r.M(x, z) = r.M(z, x) = -S_ * st;
    r.M(y, z) = r.M(z, y) = S_ * ct;
  }

 private:
  std::vector<std::string> nodes_;
  int iz_ = 2;
  double w_, psi0_, e_, m_, S_, I_, k_, c_;
};

const char* example = R"(
[[nodes]]
name = "hub"
position = [0.0, 0.0, 2.0]
[[nodes]]
name = "hx"
kind = "scalar"
[[nodes]]
name = "hy"
kind = "scalar"
[[subsystems]]
name = "rotor"
kind = "rotor"
omega = 26.18
[[subsystems.nodes]]
name = "lag"
kind = "scalar"
[[subsystems.elements]]
type = "rigid_lag_blade"
name = "blade_ccw"
hub = "hub"
lag = "lag"
azimuth = 0.4
hinge_offset = 0.3048
mass = 94.9
first_moment = 289.1
second_moment = 1084.7
lag_damping = 4067.5
[[subsystems]]
name = "rotor_cw"
kind = "rotor"
omega = 26.18
direction = "cw"
[[subsystems.nodes]]
name = "lag2"
kind = "scalar"
[[subsystems.elements]]
type = "rigid_lag_blade"
name = "blade_cw"
hub_x = "hx"
hub_y = "hy"
lag = "lag2"
azimuth = 2.0
hinge_offset = 0.3048
mass = 94.9
first_moment = 289.1
second_moment = 1084.7
lag_stiffness = 1.0e4
)";

}  // namespace

ROTORKIT_PLUGIN("rigid_lag_blade", "1.0.0") {
  registry.add<rk::Element, RigidLagBlade>(
      {.name = "rigid_lag_blade",
       .summary = "rigid blade on a lag hinge of a hub spinning at its rotor's speed and translating in its plane (inertial frame, exact nonlinear)",
       .params = RigidLagBlade::params(),
       .example = example,
       .removed = {{"omega", "the blade's speed now comes from its rotor subsystem's omega: declare it in a [[subsystems]] of kind \"rotor\""},
                   {"direction", "the sense of rotation now comes from its rotor subsystem's direction"}}});
}

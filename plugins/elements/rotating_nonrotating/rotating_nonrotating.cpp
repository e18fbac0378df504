// Couples a rotor's hub node (rotor frame, rotating axes) to a fuselage/mast node (global frame)
// through Lagrange multipliers, since the relation between the two sets of DOFs turns with the
// rotor: with O(t) the rotor frame's axes in global axes (FrameMotion::orientation) and
// Q = diag(O^T, O^T),
//     g = P (q_hub - Q q_mast) = 0,
// P selecting all six components, or five when the rotor azimuth is a DOF of its own (the
// rotation about the shaft left free, e.g. for a drive train). With multipliers lambda scaled by s:
//     R_hub = s P^T lambda,  R_mast = -s Q^T P^T lambda,  R_lambda = s g.
#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

class RotatingNonrotating final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_name("hub", "hub node of the rotor (in the rotor's frame, six-DOF)"),
        rk::node_name("mast", "node it is attached to in the non-rotating frame (six-DOF)"),
        rk::flag("azimuth_dof", "leave the rotation about the shaft free (the rotor azimuth becomes a DOF, e.g. for a drive train)").def(false),
        rk::real("scale", "N/m", "scale of the multiplier equations, for conditioning: about the stiffness of the connected structure")
            .positive()
            .def(1.0),
    };
  }

  RotatingNonrotating(const rk::Params& p, const rk::BuildContext& ctx)
      : hub_(p.text("hub")), mast_(p.text("mast")), count_(p.flag("azimuth_dof") ? 5 : 6), s_(p.real("scale")) {
    if (ctx.node(hub_).kind != rk::NodeKind::six_dof || ctx.node(mast_).kind != rk::NodeKind::six_dof)
      throw rk::Error("'hub' and 'mast' must be six-DOF nodes");
    if (ctx.node(hub_).frame == ctx.node(mast_).frame)
      throw rk::Error(fmt::format("'hub' and 'mast' are both in frame '{}'; couple nodes of one frame with a constraint instead", ctx.node(hub_).frame));
  }

  std::vector<std::string> node_names() const override { return {hub_, mast_}; }
  int internal_state_count() const override { return count_; }
  rk::ElementTraits traits() const override { return {.spans_frames = true}; }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
    Q.topLeftCorner<3, 3>() = s.frame.orientation.transpose();
    Q.bottomRightCorner<3, 3>() = s.frame.orientation.transpose();
    const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(6, 6).topRows(count_);  // rz is the last row
    const Eigen::VectorXd lambda = s.q.tail(count_);
    r.residual.segment<6>(0) = s_ * P.transpose() * lambda;
    r.residual.segment<6>(6) = -s_ * Q.transpose() * P.transpose() * lambda;
    r.residual.tail(count_) = s_ * P * (s.q.segment<6>(0) - Q * s.q.segment<6>(6));
    if (!r.want_jacobians) return;
    r.K.block(0, 12, 6, count_) = s_ * P.transpose();
    r.K.block(6, 12, 6, count_) = -s_ * Q.transpose() * P.transpose();
    r.K.block(12, 0, count_, 6) = s_ * P;
    r.K.block(12, 6, count_, 6) = -s_ * P * Q;
  }

 private:
  std::string hub_, mast_;
  int count_;
  double s_;
};

const char* example = R"(
[[nodes]]
name = "mast"
position = [0.0, 0.0, 1.0]
[[subsystems]]
name = "rotor"
kind = "rotor"
omega = 30.0
[[subsystems.nodes]]
name = "hub"
[[subsystems.elements]]
type = "rotating_nonrotating"
hub = "hub"
mast = "mast"
scale = 1000.0
)";

}  // namespace

ROTORKIT_PLUGIN("rotating_nonrotating", "1.0.0") {
  registry.add<rk::Element, RotatingNonrotating>(
      {"rotating_nonrotating", "couples a rotor hub (rotating frame) to a non-rotating node, through multipliers", RotatingNonrotating::params(),
       example});
}

// An exact chain of hinges between two six-DOF nodes: node b's orientation is node a's turned
// in sequence about the joint's axes by the angles of scalar nodes, and b's position is carried
// rigidly by a's rotation,
//     R_b = R_a R(e_1, q_1) ... R(e_n, q_n),    x_b = x_a + R_a d   (d = X_b - X_a),
// with R(e, q) = exp(q [e]x) and each axis e_i carried by the rotations before it (a flap hinge,
// then a lag hinge, then the pitch bearing: the order of an articulated blade root from inboard
// out). Rotation DOFs are rotation vectors used exactly, R = exp([phi]x), as the aerodynamic
// coupling uses them. Imposed with six Lagrange multipliers lambda (scaled by s):
//     g_u = u_b - u_a - (R_a - I) d,
//     g_r = vee(E - E^T) / 2,   E = R_t^T R_b,  R_t = R_a R(e_1, q_1) ... R(e_n, q_n),
//     R_x = s J^T lambda (x: the node DOFs and angles),  R_lambda = s g,  J = dg/dx.
// Why not linear constraints on the rotation-vector components: with a pitch theta and a flap
// beta the rotation vector of R_y(beta) R_x(theta) is not (theta, beta, 0) but has a third
// component ~ theta beta / 2, and the moment a linear tie transmits about the shaft is off by
// ~ theta M_flap / 2 (a large part of a rotor's torque at 10-20 deg of collective). Here the
// moment about the shaft reaches node a exactly; the moment about each hinge axis is the
// generalised force on that hinge's angle.
//
// Variations (spatial virtual rotations delta psi = T(phi) delta phi): delta E = [w]x E with
// w = R_t^T (delta psi_b - delta psi_a - sum_i c_i delta q_i), c_i = R_a R_1 ... R_{i-1} e_i,
// so delta g_r = G w with G w = vee of the skew part of ([w]x E + E^T [w]x) / 2 (G = I at E = I);
// delta g_u = delta u_b - delta u_a + [R_a d]x T_a delta phi_a. J is exact; the multipliers'
// geometric stiffness d(J^T lambda)/dx is a central difference of J^T lambda (step 1e-6 rad,
// truncation ~1e-12 of it, round-off ~1e-10).
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <fmt/format.h>
#include <rotorkit/aero_model.hpp>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

// The rotation-vector helpers are the aerodynamic coupling's (rk::aero): one definition of R and T.
using rk::aero::skew;
Eigen::Vector3d vee_of_skew_part(const Eigen::Matrix3d& A) {
  return 0.5 * Eigen::Vector3d(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
}

class Joint final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_names("nodes", "the two six-DOF nodes: a (inboard, e.g. the hub) then b (outboard, e.g. the blade root)").size(2, 2),
        rk::matrix("axes", "1", "hinge axes in sequence, in the element's axes at the reference (each turned by the hinges before it), e.g. "
                                "[[0, -1, 0], [1, 0, 0]]: flap up, then pitch nose-up"),
        rk::node_names("angles", "the scalar node holding each hinge's angle, in the order of `axes` (rad)"),
        rk::real("scale", "N/m", "scale of the multiplier equations, for conditioning: about the stiffness of the connected structure")
            .positive()
            .def(1.0),
    };
  }

  Joint(const rk::Params& p, const rk::BuildContext& ctx) : nodes_(p.texts("nodes")), angles_(p.texts("angles")), s_(p.real("scale")) {
    for (const auto& n : nodes_)
      if (ctx.node(n).kind != rk::NodeKind::six_dof) throw rk::Error(fmt::format("'nodes' must be six-DOF nodes; '{}' is a scalar node", n));
    if (ctx.node(nodes_[0]).frame != ctx.node(nodes_[1]).frame)
      throw rk::Error(fmt::format("'{}' and '{}' are in different frames ('{}', '{}'); a joint joins nodes of one frame", nodes_[0], nodes_[1],
                                  ctx.node(nodes_[0]).frame, ctx.node(nodes_[1]).frame));
    d_ = ctx.node(nodes_[1]).position - ctx.node(nodes_[0]).position;
    const auto& axes = p.matrix("axes");
    if (axes.empty() || axes.size() > 3) throw rk::Error(fmt::format("'axes' must list 1 to 3 hinge axes, not {}", axes.size()));
    if (axes.size() != angles_.size())
      throw rk::Error(fmt::format("'axes' lists {} hinge axes but 'angles' names {} nodes; give one angle node per axis", axes.size(), angles_.size()));
    for (std::size_t i = 0; i < axes.size(); ++i) {
      if (axes[i].size() != 3) throw rk::Error(fmt::format("'axes' row {} must have 3 components, not {}", i + 1, axes[i].size()));
      const Eigen::Vector3d e(axes[i][0], axes[i][1], axes[i][2]);
      if (!(e.norm() > 0.0) || !std::isfinite(e.norm())) throw rk::Error(fmt::format("'axes' row {} is not a direction (zero or not finite)", i + 1));
      axes_.push_back(e.normalized());
      if (ctx.node(angles_[i]).kind != rk::NodeKind::scalar)
        throw rk::Error(fmt::format("'angles' must name scalar nodes; '{}' is a six-DOF node", angles_[i]));
    }
  }

  std::vector<std::string> node_names() const override {
    std::vector<std::string> out = nodes_;
    out.insert(out.end(), angles_.begin(), angles_.end());
    return out;
  }
  int internal_state_count() const override { return 6; }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    const int m = node_dofs();
    const Eigen::VectorXd x = s.q.head(m);
    const Eigen::Matrix<double, 6, 1> lambda = s.q.segment<6>(m);
    Eigen::Matrix<double, 6, 1> g;
    Eigen::MatrixXd J;
    constraint(x, g, J);
    r.residual.head(m) = s_ * J.transpose() * lambda;
    r.residual.segment<6>(m) = s_ * g;
    if (!r.want_jacobians) return;
    r.K.block(0, m, m, 6) = s_ * J.transpose();
    r.K.block(m, 0, 6, m) = s_ * J;
    // The multipliers' geometric stiffness, by central differences of J^T lambda.
    const double h = 1e-6;
    for (int k = 0; k < m; ++k) {
      Eigen::VectorXd xp = x, xm = x;
      xp[k] += h, xm[k] -= h;
      Eigen::Matrix<double, 6, 1> gp, gm;
      Eigen::MatrixXd Jp, Jm;
      constraint(xp, gp, Jp);
      constraint(xm, gm, Jm);
      r.K.block(0, k, m, 1) = s_ * (Jp - Jm).transpose() * lambda / (2 * h);
    }
  }

 private:
  int node_dofs() const { return 12 + static_cast<int>(angles_.size()); }

  // g(x) and J = dg/dx at the node DOFs x = (u_a, phi_a, u_b, phi_b, q_1 ... q_n).
  void constraint(const Eigen::VectorXd& x, Eigen::Matrix<double, 6, 1>& g, Eigen::MatrixXd& J) const {
    const int n = static_cast<int>(axes_.size());
    const Eigen::Vector3d phi_a = x.segment<3>(3), phi_b = x.segment<3>(9);
    const Eigen::Matrix3d Ra = rk::aero::rotation_of(phi_a), Rb = rk::aero::rotation_of(phi_b);
    Eigen::Matrix3d P = Eigen::Matrix3d::Identity();  // R_1 ... R_i
    std::vector<Eigen::Vector3d> c(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      c[static_cast<std::size_t>(i)] = Ra * P * axes_[static_cast<std::size_t>(i)];
      P = P * Eigen::AngleAxisd(x[12 + i], axes_[static_cast<std::size_t>(i)]).toRotationMatrix();
    }
    const Eigen::Matrix3d Rt = Ra * P, E = Rt.transpose() * Rb;
    const Eigen::Vector3d arm = Ra * d_;
    g.head<3>() = x.segment<3>(6) - x.segment<3>(0) - (arm - d_);
    g.tail<3>() = vee_of_skew_part(E);

    Eigen::Matrix3d G;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Matrix3d W = skew(Eigen::Vector3d::Unit(k));
      G.col(k) = 0.5 * vee_of_skew_part(W * E + E.transpose() * W);
    }
    const Eigen::Matrix3d GRt = G * Rt.transpose();
    const Eigen::Matrix3d Ta = rk::aero::tangent_of(phi_a);
    J.setZero(6, node_dofs());
    J.block<3, 3>(0, 0) = -Eigen::Matrix3d::Identity();
    J.block<3, 3>(0, 3) = skew(arm) * Ta;
    J.block<3, 3>(0, 6) = Eigen::Matrix3d::Identity();
    J.block<3, 3>(3, 3) = -GRt * Ta;
    J.block<3, 3>(3, 9) = GRt * rk::aero::tangent_of(phi_b);
    for (int i = 0; i < n; ++i) J.block<3, 1>(3, 12 + i) = -GRt * c[static_cast<std::size_t>(i)];
  }

  std::vector<std::string> nodes_, angles_;
  std::vector<Eigen::Vector3d> axes_;
  Eigen::Vector3d d_ = Eigen::Vector3d::Zero();
  double s_;
};

const char* example = R"(
[[nodes]]
name = "hub"
[[nodes]]
name = "root"
position = [0.4, 0.0, 0.0]
[[nodes]]
name = "beta"
kind = "scalar"
[[nodes]]
name = "theta"
kind = "scalar"
[[elements]]
type = "joint"
nodes = ["hub", "root"]
axes = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]]
angles = ["beta", "theta"]
scale = 1000.0
)";

}  // namespace

ROTORKIT_PLUGIN("joint", "1.0.0") {
  registry.add<rk::Element, Joint>(
      {"joint", "an exact chain of hinges (flap, lag, pitch bearing) between two nodes, through multipliers", Joint::params(), example});
}

// Rigid body attached to a node: mass, full inertia tensor about its centre of gravity, and the
// CG offset rho from the node. Small motion: v_cg = u' + theta' x rho = u' - S(rho) theta', so
//   M = [ m I       -m S      ]
//       [ m S   J_cg - m S S  ]       (S(rho) x = rho x x)
// In an inertial frame R = M q'' exactly. In a moving frame (angular velocity w, angular
// acceleration w', origin acceleration a0, all in the element's axes) the body also carries the
// inertial loads of the frame motion. A material point at frame position x = p0 + u + R(theta) s
// (p0 the node's position, s its position from the node, R = I + Theta + Theta^2/2 to second
// order in the small rotation) has the absolute acceleration a = a0 + x'' + 2 w x x' + w x (w x x)
// + w' x x. The d'Alembert generalised force sum_j mu_j (dx/dq)^T a, expanded consistently to
// first order in (q, q', q'') (the equations of the second-order Lagrangian), is
//   R = M q'' + G q' + K_f q + F0,
//   G   = sum 2 mu P^T W P                    (Coriolis; W = skew(w), P = [I, -skew(s)])
//   K_f = sum mu P^T (W^2 + W') P + blkdiag(0, mu H(a_c, s))   (centrifugal softening, w', and
//         the second-order rotation term of the frame-fixed field a_c = a0 + (W^2 + W')(p0 + s))
//   F0  = sum mu P^T a_c                      (steady centrifugal / gravity / frame-acceleration load)
//   H(a, s) = (a s^T + s a^T)/2 - (a . s) I.
// Every term is at most quadratic in s, so the sums over a set of point masses with the body's
// mass, first and second moments are exact: the centre mass m - tr(B) at rho and pairs
// lambda_i/2 at rho +- v_i (B = tr(J)/2 I - J = sum lambda_i v_i v_i^T, the second moment about
// the CG). K, C, M are the exact tangents of this R.
// On a scalar node it is a plain mass (or inertia) on that DOF; a scalar DOF has no direction,
// so no frame terms are added there.
#include <array>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

class RigidBodyMass final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_name("node", "node the body is attached to"),
        rk::real("mass", "kg", "mass (on a scalar node: the generalised mass or inertia of its DOF)").non_negative(),
        rk::reals("inertia", "kg m^2", "inertia tensor about the CG in global axes: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (products as tensor entries)")
            .size(6)
            .def(std::vector<double>{0, 0, 0, 0, 0, 0}),
        rk::reals("cg_offset", "m", "position of the CG relative to the node, global axes").size(3).def(std::vector<double>{0, 0, 0}),
    };
  }

  RigidBodyMass(const rk::Params& p, const rk::BuildContext& ctx) : node_(p.text("node")) {
    const double m = p.real("mass");
    const rk::NodeInfo& info = ctx.node(node_);
    if (info.kind == rk::NodeKind::scalar) {
      M_ = Eigen::MatrixXd::Constant(1, 1, m);
      return;
    }
    const auto& i = p.reals("inertia");
    Eigen::Matrix3d J;
    J << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
    if (eig.eigenvalues().minCoeff() < -1e-12 * std::max(1.0, J.norm()))
      throw rk::Error(fmt::format("'inertia' is not positive semi-definite (principal moments {}, {}, {} kg m^2)", eig.eigenvalues()[0],
                                  eig.eigenvalues()[1], eig.eigenvalues()[2]));
    const Eigen::Vector3d rho(p.reals("cg_offset").data());
    const Eigen::Matrix3d S = skew(rho);
    M_.setZero(6, 6);
    M_.topLeftCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
    M_.topRightCorner<3, 3>() = -m * S;
    M_.bottomLeftCorner<3, 3>() = m * S;
    M_.bottomRightCorner<3, 3>() = J - m * S * S;
    six_ = true;
    p0_ = info.position;
    // Point masses with the body's mass, first and second moments (masses may be negative for
    // a body whose inertia violates the triangle inequality, e.g. a planar idealisation; the
    // sums stay exact because every frame term is quadratic in the point positions).
    const Eigen::Matrix3d B = 0.5 * J.trace() * Eigen::Matrix3d::Identity() - J;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eb(B);
    points_[0] = {rho, m - eb.eigenvalues().sum()};
    for (int k = 0; k < 3; ++k) {
      points_[1 + 2 * k] = {rho + eb.eigenvectors().col(k), 0.5 * eb.eigenvalues()[k]};
      points_[2 + 2 * k] = {rho - eb.eigenvectors().col(k), 0.5 * eb.eigenvalues()[k]};
    }
  }

  std::vector<std::string> node_names() const override { return {node_}; }
  // A moving frame adds a circulatory term (w') and the steady load; at the reference state of
  // an inertial frame (where the kit checks) K = 0.
  rk::ElementTraits traits() const override { return {}; }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    r.residual = M_ * s.qdd;
    if (r.want_jacobians) r.M = M_;
    if (!six_ || s.frame.is_inertial()) return;
    const Eigen::Matrix3d W = skew(s.frame.omega), Wd = skew(s.frame.omega_dot);
    const Eigen::Matrix3d A = W * W + Wd;
    Eigen::Matrix<double, 6, 6> G = Eigen::Matrix<double, 6, 6>::Zero(), K = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> F = Eigen::Matrix<double, 6, 1>::Zero();
    for (const auto& pt : points_) {
      if (pt.mass == 0.0) continue;
      Eigen::Matrix<double, 3, 6> P;
      P.leftCols<3>().setIdentity();
      P.rightCols<3>() = -skew(pt.s);
      const Eigen::Vector3d ac = s.frame.origin_acceleration + A * (p0_ + pt.s);
      G.noalias() += 2 * pt.mass * P.transpose() * W * P;
      K.noalias() += pt.mass * P.transpose() * A * P;
      const Eigen::Matrix3d as = ac * pt.s.transpose();
      K.bottomRightCorner<3, 3>() += pt.mass * (0.5 * (as + as.transpose()) - ac.dot(pt.s) * Eigen::Matrix3d::Identity());
      F.noalias() += pt.mass * P.transpose() * ac;
    }
    r.residual += G * s.qd + K * s.q + F;
    if (r.want_jacobians) r.C = G, r.K = K;
  }

 private:
  struct Point {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();  // position from the node, m
    double mass = 0.0;                            // kg
  };
  std::string node_;
  Eigen::MatrixXd M_;
  bool six_ = false;
  Eigen::Vector3d p0_ = Eigen::Vector3d::Zero();
  std::array<Point, 7> points_{};
};

const char* example = R"(
[[nodes]]
name = "hub"
position = [0.5, 0.0, 1.0]
[[elements]]
type = "rigid_body_mass"
node = "hub"
mass = 120.0
inertia = [30.0, 40.0, 50.0, 1.0, -2.0, 0.5]
cg_offset = [0.1, -0.2, 0.3]
)";

}  // namespace

ROTORKIT_PLUGIN("rigid_body_mass", "1.1.0") {
  registry.add<rk::Element, RigidBodyMass>(
      {"rigid_body_mass", "rigid body on a node: mass, inertia tensor about the CG, CG offset; inertial loads of a moving frame", RigidBodyMass::params(), example});
}

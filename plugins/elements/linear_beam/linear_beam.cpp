// Linear 3-D beam, 12 DOFs: Euler-Bernoulli bending with cubic Hermite shape functions
// (exact for end loads), optional Timoshenko shear through Phi = 12 EI / (GA L^2), linear
// axial and torsion, consistent mass. R = K q + M q''. See README.md for the matrices.
#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

using Mat12 = Eigen::Matrix<double, 12, 12>;

class LinearBeam final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_names("nodes", "end nodes (six-DOF)").size(2),
        rk::real("EA", "N", "axial stiffness").positive(),
        rk::real("EIy", "N m^2", "bending stiffness about local y (deflection along local z, e.g. flap)").positive(),
        rk::real("EIz", "N m^2", "bending stiffness about local z (deflection along local y, e.g. lag)").positive(),
        rk::real("GJ", "N m^2", "torsional stiffness").positive(),
        rk::real("m", "kg/m", "mass per unit length").non_negative().def(0.0),
        rk::real("ip", "kg m", "polar mass moment of inertia per unit length (torsion inertia)").non_negative().def(0.0),
        rk::real("GAy", "N", "shear stiffness along local y; 0 = rigid in shear (Euler-Bernoulli)").non_negative().def(0.0),
        rk::real("GAz", "N", "shear stiffness along local z; 0 = rigid in shear (Euler-Bernoulli)").non_negative().def(0.0),
        rk::reals("zaxis", "1", "approximate direction of the local z axis (global axes); its part normal to the beam is used")
            .size(3)
            .def(std::vector<double>{0, 0, 1}),
    };
  }

  LinearBeam(const rk::Params& p, const rk::BuildContext& ctx) : nodes_(p.texts("nodes")) {
    const rk::NodeInfo& a = ctx.node(nodes_[0]);
    const rk::NodeInfo& b = ctx.node(nodes_[1]);
    if (a.kind != rk::NodeKind::six_dof || b.kind != rk::NodeKind::six_dof) throw rk::Error("both nodes must be six-DOF nodes");
    Eigen::Vector3d x = b.position - a.position;
    const double L = x.norm();
    if (L == 0.0) throw rk::Error(fmt::format("nodes '{}' and '{}' coincide: the beam has zero length", nodes_[0], nodes_[1]));
    x /= L;
    Eigen::Vector3d z(p.reals("zaxis").data());
    z -= z.dot(x) * x;
    if (z.norm() < 1e-8) throw rk::Error("'zaxis' is parallel to the beam; give a direction across it");
    z.normalize();
    const Eigen::Vector3d y = z.cross(x);

    const double EA = p.real("EA"), EIy = p.real("EIy"), EIz = p.real("EIz"), GJ = p.real("GJ");
    const double phi_y = p.real("GAy") > 0 ? 12 * EIz / (p.real("GAy") * L * L) : 0.0;  // bending in the x-y plane
    const double phi_z = p.real("GAz") > 0 ? 12 * EIy / (p.real("GAz") * L * L) : 0.0;  // bending in the x-z plane
    Mat12 K = Mat12::Zero(), M = Mat12::Zero();
    auto sym = [](Mat12& A, int i, int j, double v) { A(i, j) = A(j, i) = v; };
    // Axial and torsion.
    sym(K, 0, 0, EA / L), sym(K, 6, 6, EA / L), sym(K, 0, 6, -EA / L);
    sym(K, 3, 3, GJ / L), sym(K, 9, 9, GJ / L), sym(K, 3, 9, -GJ / L);
    // Bending in x-y (v, theta_z).
    const double c = EIz / (L * L * L * (1 + phi_y));
    sym(K, 1, 1, 12 * c), sym(K, 1, 5, 6 * L * c), sym(K, 1, 7, -12 * c), sym(K, 1, 11, 6 * L * c);
    sym(K, 5, 5, (4 + phi_y) * L * L * c), sym(K, 5, 7, -6 * L * c), sym(K, 5, 11, (2 - phi_y) * L * L * c);
    sym(K, 7, 7, 12 * c), sym(K, 7, 11, -6 * L * c), sym(K, 11, 11, (4 + phi_y) * L * L * c);
    // Bending in x-z (w, theta_y): theta_y = -dw/dx flips the coupling signs.
    const double d = EIy / (L * L * L * (1 + phi_z));
    sym(K, 2, 2, 12 * d), sym(K, 2, 4, -6 * L * d), sym(K, 2, 8, -12 * d), sym(K, 2, 10, -6 * L * d);
    sym(K, 4, 4, (4 + phi_z) * L * L * d), sym(K, 4, 8, 6 * L * d), sym(K, 4, 10, (2 - phi_z) * L * L * d);
    sym(K, 8, 8, 12 * d), sym(K, 8, 10, 6 * L * d), sym(K, 10, 10, (4 + phi_z) * L * L * d);

    // Consistent mass (Euler-Bernoulli shape functions).
    const double m = p.real("m"), ip = p.real("ip");
    sym(M, 0, 0, m * L / 3), sym(M, 6, 6, m * L / 3), sym(M, 0, 6, m * L / 6);
    sym(M, 3, 3, ip * L / 3), sym(M, 9, 9, ip * L / 3), sym(M, 3, 9, ip * L / 6);
    const double q = m * L / 420;
    sym(M, 1, 1, 156 * q), sym(M, 1, 5, 22 * L * q), sym(M, 1, 7, 54 * q), sym(M, 1, 11, -13 * L * q);
    sym(M, 5, 5, 4 * L * L * q), sym(M, 5, 7, 13 * L * q), sym(M, 5, 11, -3 * L * L * q);
    sym(M, 7, 7, 156 * q), sym(M, 7, 11, -22 * L * q), sym(M, 11, 11, 4 * L * L * q);
    sym(M, 2, 2, 156 * q), sym(M, 2, 4, -22 * L * q), sym(M, 2, 8, 54 * q), sym(M, 2, 10, 13 * L * q);
    sym(M, 4, 4, 4 * L * L * q), sym(M, 4, 8, -13 * L * q), sym(M, 4, 10, -3 * L * L * q);
    sym(M, 8, 8, 156 * q), sym(M, 8, 10, 22 * L * q), sym(M, 10, 10, 4 * L * L * q);

    // Global = T^T local T, T = diag(Lambda x4), Lambda rows = local axes in global axes.
    Eigen::Matrix3d Lambda;
    Lambda.row(0) = x, Lambda.row(1) = y, Lambda.row(2) = z;
    Mat12 T = Mat12::Zero();
    for (int k = 0; k < 4; ++k) T.block<3, 3>(3 * k, 3 * k) = Lambda;
    K_ = T.transpose() * K * T;
    M_ = T.transpose() * M * T;
  }

  std::vector<std::string> node_names() const override { return nodes_; }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    r.residual = K_ * s.q + M_ * s.qdd;
    if (r.want_jacobians) r.K = K_, r.M = M_;
  }

 private:
  std::vector<std::string> nodes_;
  Mat12 K_, M_;
};

const char* example = R"(
[[nodes]]
name = "a"
position = [0.0, 0.0, 0.0]
[[nodes]]
name = "b"
position = [2.0, 1.0, 0.5]
[[elements]]
type = "linear_beam"
nodes = ["a", "b"]
EA = 2.0e8
EIy = 3.0e5
EIz = 1.0e6
GJ = 2.0e5
m = 10.0
ip = 0.5
GAy = 5.0e7
GAz = 4.0e7
)";

}  // namespace

ROTORKIT_PLUGIN("linear_beam", "1.0.0") {
  registry.add<rk::Element, LinearBeam>(
      {"linear_beam", "linear 3-D Euler-Bernoulli beam, 12 DOFs, optional Timoshenko shear, consistent mass", LinearBeam::params(), example});
}

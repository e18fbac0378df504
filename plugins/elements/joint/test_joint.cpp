// The exact hinge chain: a moment on the blade root reaches the hub and the hinges exactly at
// finite flap and pitch angles (statics against the virtual-work balance written out below).
#include <cmath>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/testing.hpp>

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}
// omega = T(phi) phi' for R = exp([phi]x) (the same tangent as the aerodynamic coupling's).
Eigen::Matrix3d tangent(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  const Eigen::Matrix3d S = skew(phi);
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(a)) / (a * a) * S + (a - std::sin(a)) / (a * a * a) * S * S;
}
Eigen::Matrix3d rotation(const Eigen::Vector3d& phi) { return Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix(); }

}  // namespace

TEST_CASE("joint passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

TEST_CASE("a moment on a flapped and pitched blade root reaches the hub's shaft exactly") {
  // Hub: translations and rx, ry held, rz on a torsion spring k (the shaft). Blade root at the
  // hinge offset d = (0.4, 0, 0), joined by flap (about -y, angle beta on a spring k_beta) then
  // pitch (about the flapped span axis, angle theta held at theta0 = 0.35 rad, ~20 deg). A
  // generalised moment Q0 on the root's rotation DOFs is the physical moment M = T_b^-T Q0
  // (T_b the tangent at the root's rotation vector). Virtual work of M over the joint's motions,
  // delta psi_b = e_z delta psi + c_beta delta beta + c_theta delta theta, gives
  //     k psi = M_z,   k_beta beta = M . c_beta,  c_beta = R_z(psi) (0, -1, 0),
  // exactly (the shaft's torque is the moment's shaft component, whatever beta and theta are).
  // The root's orientation is R_z(psi) R(-y, beta) R(x, theta0).
  const double k = 2.0e4, k_beta = 3.0e3, theta0 = 0.35;
  const Eigen::Vector3d Q0(400.0, -900.0, 250.0);  // N m: a flap moment ~4x the torque
  rk::testing::Session s;
  const auto out = s.run(fmt::format(R"(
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
[[constraints]]
type = "fix"
name = "hub_held"
node = "hub"
dofs = ["ux", "uy", "uz", "rx", "ry"]
[[constraints]]
type = "fix"
name = "collective"
node = "theta"
dofs = ["q"]
values = [{theta0}]
[[elements]]
type = "spring"
nodes = ["hub"]
kind = "rotational"
direction = [0.0, 0.0, 1.0]
k = {k}
[[elements]]
type = "spring"
nodes = ["beta"]
k = {k_beta}
[[elements]]
type = "joint"
nodes = ["hub", "root"]
axes = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]]
angles = ["beta", "theta"]
scale = 1e4
[[elements]]
type = "applied_load"
node = "root"
moment = [{mx}, {my}, {mz}]
[[analyses]]
type = "static"
)",
                                     fmt::arg("theta0", theta0), fmt::arg("k", k), fmt::arg("k_beta", k_beta), fmt::arg("mx", Q0.x()),
                                     fmt::arg("my", Q0.y()), fmt::arg("mz", Q0.z())));
  const auto d = rk::testing::read_csv(out / "displacements.csv");
  const auto sc = rk::testing::read_csv(out / "scalar_displacements.csv");
  auto row = [](const rk::testing::Csv& c, const std::string& node) {
    for (std::size_t i = 0; i < c.rows.size(); ++i)
      if (c.text(i, "node") == node) return i;
    FAIL("no row for node " << node);
    return std::size_t{0};
  };
  const std::size_t h = row(d, "hub"), r = row(d, "root");
  const double psi = d.number(h, "rz");
  const Eigen::Vector3d phi_b(d.number(r, "rx"), d.number(r, "ry"), d.number(r, "rz"));
  const double beta = sc.number(row(sc, "beta"), "q"), theta = sc.number(row(sc, "theta"), "q");
  const Eigen::Vector3d M = tangent(phi_b).transpose().inverse() * Q0;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  INFO("psi " << psi << " beta " << beta << " theta " << theta << " M " << M.transpose());
  CHECK(theta == Approx(theta0).epsilon(1e-14));
  CHECK(std::abs(beta) > 0.2);  // a large flap angle: the case a linear tie gets wrong
  // Tolerances: the static Newton stops at a residual of ~1e-10 of the loads, the multipliers'
  // geometric stiffness is a central difference (~1e-10 relative); 1e-8 covers both.
  CHECK(k * psi == Approx(M.z()).epsilon(1e-8));
  CHECK(k_beta * beta == Approx(M.dot(Rz * Eigen::Vector3d(0.0, -1.0, 0.0))).epsilon(1e-8));
  // The root's orientation and position are the joint's: R_z(psi) R(-y, beta) R(x, theta), and
  // the hinge point carried by the hub's rotation.
  const Eigen::Matrix3d R = Rz * Eigen::AngleAxisd(beta, -Eigen::Vector3d::UnitY()).toRotationMatrix() *
                            Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX()).toRotationMatrix();
  CHECK((rotation(phi_b) - R).norm() <= 1e-10);
  const Eigen::Vector3d u_root(d.number(r, "ux"), d.number(r, "uy"), d.number(r, "uz"));
  CHECK((u_root - (Rz - Eigen::Matrix3d::Identity()) * Eigen::Vector3d(0.4, 0.0, 0.0)).norm() <= 1e-12);
}

TEST_CASE("joint input errors name the cause") {
  rk::testing::Session s;
  const std::string nodes = R"(
[[nodes]]
name = "hub"
[[nodes]]
name = "root"
[[nodes]]
name = "beta"
kind = "scalar"
[[elements]]
type = "joint"
nodes = ["hub", "root"]
)";
  CHECK_THROWS_WITH(s.run(nodes + "axes = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]\nangles = [\"beta\"]\n"),
                    Catch::Contains("'axes' lists 2 hinge axes but 'angles' names 1 nodes"));
  CHECK_THROWS_WITH(s.run(nodes + "axes = [[0.0, 0.0, 0.0]]\nangles = [\"beta\"]\n"), Catch::Contains("'axes' row 1 is not a direction"));
  CHECK_THROWS_WITH(s.run(nodes + "axes = [[0.0, 1.0, 0.0]]\nangles = [\"hub\"]\n"), Catch::Contains("'angles' must name scalar nodes"));
}

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <rotorkit/numerics/biot_savart.hpp>
#include <rotorkit/conformance.hpp>
#include <rotorkit/interference.hpp>

#include "../common/inflow_test.hpp"

namespace bs = rk::biot_savart;
using Eigen::Vector3d;
constexpr double pi = std::numbers::pi;

// Straight segment (Katz & Plotkin, Low-Speed Aerodynamics, eq. 2.69):
// |u| = Gamma / (4 pi h) (cos theta1 - cos theta2), direction (B - A) x (P - A), theta_i the
// angles between the segment and the rays from its ends. Evaluated with atan2 independently of
// the kernel's algebra; agreement to 1e-13 relative is round-off of the two forms.
TEST_CASE("Biot-Savart: a straight segment matches the closed form") {
  bs::Segments s;
  Vector3d a(0.2, -0.3, 0.1), b(1.7, 0.4, -0.5);
  s.add(a, b, 2.5);
  double worst = 0.0;
  for (Vector3d p : {Vector3d(0.3, 1.0, 0.2), Vector3d(-2.0, 0.5, 3.0), Vector3d(5.0, 1.0, -1.0), Vector3d(1.0, 0.0, -0.2)}) {
    Vector3d e = (b - a).normalized();
    Vector3d foot = a + e * e.dot(p - a);
    double h = (p - foot).norm();
    double t1 = std::atan2(h, e.dot(p - a)), t2 = std::atan2(h, e.dot(p - b));
    Vector3d dir = (b - a).cross(p - a).normalized();
    Vector3d exact = 2.5 / (4 * pi * h) * (std::cos(t1) - std::cos(t2)) * dir;
    for (bool core : {false, true}) {  // core radius 0: both forms must agree
      Vector3d u = bs::velocity(s, p, core);
      worst = std::max(worst, (u - exact).norm() / exact.norm());
    }
  }
  INFO("worst relative error " << worst);
  CHECK(worst < 1e-13);
}

// Vortex ring on its axis: u_z = Gamma R^2 / (2 (R^2 + z^2)^{3/2}) (Lamb, Hydrodynamics, §161;
// Saffman, Vortex Dynamics). The ring is a regular N-gon of straight segments, so the error is
// the polygon's O(1/N^2) discretisation: measured ratio of errors for N and 2N must be ~4, and
// at N = 2048 the error is below 1e-6 relative.
TEST_CASE("Biot-Savart: a polygonal vortex ring converges to the ring's on-axis velocity") {
  const double R = 1.3, G = 3.0;
  auto ring = [&](int n) {
    bs::Segments s;
    for (int k = 0; k < n; ++k) {
      double a0 = 2 * pi * k / n, a1 = 2 * pi * (k + 1) / n;
      s.add({R * std::cos(a0), R * std::sin(a0), 0}, {R * std::cos(a1), R * std::sin(a1), 0}, G);
    }
    return s;
  };
  for (double z : {0.0, 0.5, 2.0}) {
    double exact = G * R * R / (2 * std::pow(R * R + z * z, 1.5));
    double e1 = std::abs(bs::velocity(ring(1024), {0, 0, z}, false).z() - exact) / exact;
    double e2 = std::abs(bs::velocity(ring(2048), {0, 0, z}, false).z() - exact) / exact;
    INFO("z = " << z << ": errors " << e1 << ", " << e2);
    CHECK(e2 < 1e-6);
    CHECK(e1 / e2 == Approx(4.0).epsilon(0.01));  // second order in 1/N
    CHECK(std::abs(bs::velocity(ring(2048), {0, 0, z}, false).x()) < 1e-14);
  }
}

// Vatistas n = 2 core (Vatistas, Kozel & Mih, Exp. Fluids 11, 1991): the swirl about a long
// straight vortex is Gamma r / (2 pi sqrt(rc^4 + r^4)). A segment of length 2e5 m seen from its
// middle at r <= 1 m differs from the infinite line by O((r/L)^2) ~ 1e-10.
TEST_CASE("Biot-Savart: the Vatistas core reproduces its swirl profile about a long vortex") {
  bs::Segments s;
  const double rc = 0.1, G = 1.7;
  s.add({0, 0, -1e5}, {0, 0, 1e5}, G, rc);
  for (double r : {0.01, 0.05, 0.1, 0.2, 1.0}) {
    double u = bs::velocity(s, {r, 0, 0}, true).y();
    CHECK(std::abs(u - bs::vatistas_swirl(G, r, rc)) / bs::vatistas_swirl(G, r, rc) < 1e-9);
    double singular = bs::velocity(s, {r, 0, 0}, false).y();
    CHECK(std::abs(singular - G / (2 * pi * r)) / (G / (2 * pi * r)) < 1e-9);
  }
  // On the filament itself the induced velocity is zero, not a NaN.
  CHECK(bs::velocity(s, {0, 0, 3.0}, true).norm() == 0.0);
  CHECK(bs::velocity(s, {0, 0, 3.0}, false).norm() == 0.0);
  CHECK(bs::velocity(s, {0, 0, 1e5}, false).allFinite());
}

// Scully core (Scully 1975; Vatistas n = 1): swirl Gamma r / (2 pi (rc^2 + r^2)) about a long
// straight vortex; the same segment and O((r/L)^2) argument as above.
TEST_CASE("Biot-Savart: the Scully core reproduces its swirl profile about a long vortex") {
  bs::Segments s;
  const double rc = 0.1, G = 1.7;
  s.law = bs::CoreLaw::scully;
  s.add({0, 0, -1e5}, {0, 0, 1e5}, G, rc);
  for (double r : {0.01, 0.05, 0.1, 0.2, 1.0}) {
    const double u = bs::velocity(s, {r, 0, 0}, true).y();
    CHECK(std::abs(u - bs::scully_swirl(G, r, rc)) / bs::scully_swirl(G, r, rc) < 1e-9);
  }
  // Peak swirl at r = rc: Gamma / (4 pi rc) (Vatistas n = 2: Gamma / (2 sqrt 2 pi rc), higher).
  CHECK(bs::velocity(s, {rc, 0, 0}, true).y() == Approx(G / (4 * pi * rc)).epsilon(1e-9));
  CHECK(bs::velocity(s, {0, 0, 3.0}, true).norm() == 0.0);
}

TEST_CASE("Biot-Savart: threaded sums equal the serial ones bit for bit") {
  bs::Segments s;
  for (int k = 0; k < 300; ++k) s.add({std::sin(k), std::cos(k), 0.01 * k}, {std::sin(k + 1), std::cos(k + 1), 0.01 * k + 0.01}, 1.0 + 0.001 * k, 0.02);
  Eigen::Matrix3Xd pts(3, 37), u1, u2;
  for (int j = 0; j < 37; ++j) pts.col(j) = Vector3d(0.1 * j - 1.5, 0.3, 0.02 * j);
  bs::velocities(s, pts, u1, true, 1);
  bs::velocities(s, pts, u2, true, 3);
  CHECK((u1 - u2).norm() == 0.0);
}

TEST_CASE("discrete_vortex_wake sums its filaments and rejects malformed rows") {
  rk::inflow_test::Library lib(ROTORKIT_PLUGIN_FILE);
  rk::RealMatrix rows;
  const int n = 512;
  for (int k = 0; k < n; ++k) {
    double a0 = 2 * pi * k / n, a1 = 2 * pi * (k + 1) / n;
    rows.push_back({std::cos(a0), std::sin(a0), 0, std::cos(a1), std::sin(a1), 0, 2.0, 0.0});
  }
  auto m = lib.make<rk::Interference>("interference", "discrete_vortex_wake", {{"segments", rows}});
  double exact = 2.0 / (2 * std::pow(1.0 + 0.25, 1.5));
  CHECK(m->velocity_at({0, 0, 0.5}).z() == Approx(exact).epsilon(2e-5));  // polygon error ~ 2e-5 at N = 512
  rows[3].pop_back();
  CHECK_THROWS_WITH(lib.make<rk::Interference>("interference", "discrete_vortex_wake", {{"segments", rows}}),
                    Catch::Contains("8 numbers"));
}

TEST_CASE("discrete_vortex_wake: core = scully, vatistas and none give their own swirl at the core radius") {
  rk::inflow_test::Library lib(ROTORKIT_PLUGIN_FILE);
  const double rc = 0.1, G = 1.7;
  const rk::RealMatrix rows{{0, 0, -1e5, 0, 0, 1e5, G, rc}};
  auto swirl = [&](const std::string& core) {
    return lib.make<rk::Interference>("interference", "discrete_vortex_wake", {{"segments", rows}, {"core", core}})->velocity_at({rc, 0, 0}).y();
  };
  CHECK(swirl("scully") == Approx(bs::scully_swirl(G, rc, rc)).epsilon(1e-9));
  CHECK(swirl("vatistas") == Approx(bs::vatistas_swirl(G, rc, rc)).epsilon(1e-9));
  CHECK(swirl("none") == Approx(G / (2 * pi * rc)).epsilon(1e-9));
}

TEST_CASE("discrete_vortex_wake passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

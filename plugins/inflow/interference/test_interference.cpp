#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>

#include <Eigen/Geometry>
#include <rotorkit/numerics/biot_savart.hpp>
#include <rotorkit/conformance.hpp>
#include <rotorkit/interference.hpp>
#include <rotorkit/numerics/momentum.hpp>
#include <rotorkit/plot.hpp>

#include "../common/inflow_test.hpp"

using Eigen::Vector3d;
using V = std::vector<double>;
constexpr double pi = std::numbers::pi;

namespace {
rk::inflow_test::Library& lib() {
  static rk::inflow_test::Library l(ROTORKIT_PLUGIN_FILE);
  return l;
}
std::unique_ptr<rk::Interference> make(const std::string& name, std::map<std::string, rk::ParamValue> v) {
  return lib().make<rk::Interference>("interference", name, std::move(v));
}
// Root of f on [a, b] by bisection (f(a), f(b) of opposite signs), to the last bits.
double bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    double m = 0.5 * (a + b), fm = f(m);
    if ((fm < 0) == (fa < 0)) a = m, fa = fm; else b = m;
  }
  return 0.5 * (a + b);
}
}  // namespace

// Cheeseman & Bennett (ARC R&M 3021, 1955): v_IGE / v_OGE = 1 - (R / 4z)^2 at the rotor centre.
// The image-source model gives it exactly; tolerance a few ulps.
TEST_CASE("ground_effect: induced-velocity ratio is Cheeseman-Bennett's 1 - (R/4z)^2") {
  const double R = 5.0, v = 8.0, g = -1.0;
  for (double zr : {0.5, 0.75, 1.0, 1.5, 3.0}) {
    double z = zr * R;
    auto m = make("ground_effect", {{"rotor_center", V{2.0, 1.0, g + z}}, {"radius", R}, {"induced_velocity", v}, {"ground_height", g}});
    double ratio = (v - m->velocity_at({2.0, 1.0, g + z}).z()) / v;
    CHECK(std::abs(ratio - (1 - std::pow(R / (4 * z), 2))) < 1e-15);
  }
  // The image cancels the rotor source's normal velocity on the ground (no penetration).
  auto m = make("ground_effect", {{"rotor_center", V{0.0, 0.0, 4.0}}, {"radius", R}, {"induced_velocity", v}, {"ground_height", 0.0}});
  for (Vector3d p : {Vector3d(0, 0, 0), Vector3d(3, -2, 0), Vector3d(10, 7, 0)}) {
    Vector3d d = p - Vector3d(0, 0, 4);
    double source_w = R * R * v / 4 * d.z() / std::pow(d.norm(), 3);
    CHECK(std::abs(m->velocity_at(p).z() + source_w) < 1e-15);
  }
  CHECK_THROWS_WITH(make("ground_effect", {{"rotor_center", V{0.0, 0.0, -1.0}}}), Catch::Contains("above the ground"));
}

// Semi-infinite cylindrical vortex sheet on its axis: u = gamma/2 (1 + z / sqrt(R^2 + z^2))
// (classical; e.g. Branlard & Gaunaa, Wind Energy 18, 2015, eq. 10). Exact: tolerance 1e-14.
// Off the axis the elliptic-integral closed form is checked against the sheet built as a
// continuum of vortex rings (ring field: Lamb, Hydrodynamics §161, in K and E), integrated by
// Simpson's rule in s = z + R tan(theta) with 20000 intervals: error ~1e-11, tolerance 1e-9.
TEST_CASE("cylindrical_vortex_sheet: on-axis closed form and off-axis ring integral") {
  const double R = 2.0, G = 3.0;
  auto m = make("cylindrical_vortex_sheet", {{"center", V{1.0, 0.0, 5.0}}, {"wake_direction", V{0.0, 0.0, -2.0}}, {"radius", R}, {"strength", G}});
  for (double z : {-4.0, -1.0, 0.0, 0.5, 3.0, 40.0}) {  // z downstream of the disk (global -z)
    Vector3d u = m->velocity_at({1.0, 0.0, 5.0 - z});
    CHECK(std::abs(-u.z() - G / 2 * (1 + z / std::hypot(R, z))) < 1e-14);
    CHECK(std::hypot(u.x(), u.y()) < 1e-15);
  }
  auto ring = [&](double r, double dz) {  // (u_z, u_r) of a unit-circulation ring of radius R
    double q = (R + r) * (R + r) + dz * dz, k = std::sqrt(4 * R * r / q), d = (R - r) * (R - r) + dz * dz;
    double K = std::comp_ellint_1(k), E = std::comp_ellint_2(k);
    return std::pair{1 / (2 * pi * std::sqrt(q)) * (K + (R * R - r * r - dz * dz) / d * E),
                     dz / (2 * pi * r * std::sqrt(q)) * (-K + (R * R + r * r + dz * dz) / d * E)};
  };
  double worst = 0.0;
  for (double r : {0.6, 1.4, 3.0})
    for (double z : {-2.0, 0.7, 4.0}) {
      double t0 = std::atan(-z / R), t1 = pi / 2;
      const int n = 20000;
      double uz = 0, ur = 0;
      for (int i = 0; i <= n; ++i) {
        double t = t0 + (t1 - t0) * i / n, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        if (i == n) continue;  // the integrand vanishes at s = infinity
        double s = z + R * std::tan(t), ds = R / std::pow(std::cos(t), 2);
        auto [a, b] = ring(r, z - s);
        uz += w * a * ds, ur += w * b * ds;
      }
      uz *= G * (t1 - t0) / (3 * n), ur *= G * (t1 - t0) / (3 * n);
      Vector3d u = m->velocity_at({1.0 + r, 0.0, 5.0 - z});
      worst = std::max({worst, std::abs(-u.z() - uz), std::abs(u.x() - ur)});
    }
  INFO("worst difference vs ring integral " << worst);
  CHECK(worst < 1e-9);
  // Far downstream the axial velocity jumps by gamma across the sheet (gamma inside, 0 outside).
  CHECK(-m->velocity_at({1.0 + 0.5 * R, 0, 5.0 - 1e3 * R}).z() == Approx(G).epsilon(1e-6));
  CHECK(std::abs(m->velocity_at({1.0 + 2 * R, 0, 5.0 - 1e3 * R}).z()) < 1e-6);
}

// Rankine ovoid (Milne-Thomson, Theoretical Hydrodynamics; Katz & Plotkin §3.x): source Q at -a,
// sink at +a in a stream U. The dividing surface 1/2 U rho^2 = Q/(4 pi) ((x+a)/d1 - (x-a)/d2) is
// a streamline: the total velocity there has no normal component; at x = 0 the surface speed is
// U + Q a / (2 pi (a^2 + rho0^2)^{3/2}); the stagnation points satisfy
// U = Q/(4 pi) (1/(x-a)^2 - 1/(x+a)^2). Tolerances: 1e-12 relative (root finding to the last bits).
TEST_CASE("body_source_sink: the Rankine ovoid's surface is a streamline with the analytic speed") {
  const double a = 1.2, Q = 3.0, U = 2.0;
  auto m = make("body_source_sink", {{"center", V{0, 0, 0}}, {"half_spacing", V{a, 0.3, 0.3}}, {"strength", V{Q, 0, 0}}});
  auto psi = [&](double x, double rho) {
    return 0.5 * U * rho * rho - Q / (4 * pi) * ((x + a) / std::hypot(x + a, rho) - (x - a) / std::hypot(x - a, rho));
  };
  double rho0 = bisect([&](double r) { return psi(0, r); }, 1e-6, 10.0);
  Vector3d u0 = m->velocity_at({0, rho0, 0}) + Vector3d(U, 0, 0);
  CHECK(u0.x() == Approx(U + Q * a / (2 * pi * std::pow(a * a + rho0 * rho0, 1.5))).epsilon(1e-12));
  CHECK(std::abs(u0.y()) < 1e-12);
  double xs = bisect([&](double x) { return U - Q / (4 * pi) * (1 / std::pow(x - a, 2) - 1 / std::pow(x + a, 2)); }, a * 1.0001, 50.0);
  CHECK((m->velocity_at({xs, 0, 0}) + Vector3d(U, 0, 0)).norm() < 1e-12 * U);
  CHECK((m->velocity_at({-xs, 0, 0}) + Vector3d(U, 0, 0)).norm() < 1e-12 * U);
  double worst = 0;
  for (double x : {-0.9 * xs, -0.5 * xs, -0.1, 0.4 * xs, 0.8 * xs}) {
    double rho = bisect([&](double r) { return psi(x, r); }, 1e-9, 10.0);
    for (double phi : {0.0, 1.0, 2.5}) {
      Vector3d p(x, rho * std::cos(phi), rho * std::sin(phi));
      Vector3d u = m->velocity_at(p) + Vector3d(U, 0, 0);
      // Normal = grad Psi (axisymmetric), by central differences of the analytic Psi.
      double h = 1e-6;
      double dpx = (psi(x + h, rho) - psi(x - h, rho)) / (2 * h), dpr = (psi(x, rho + h) - psi(x, rho - h)) / (2 * h);
      Vector3d n = Vector3d(dpx, dpr * std::cos(phi), dpr * std::sin(phi)).normalized();
      worst = std::max(worst, std::abs(n.dot(u)) / u.norm());
    }
  }
  INFO("worst normal/total velocity on the surface " << worst);
  CHECK(worst < 1e-8);  // central-difference normal: O(h^2) ~ 1e-12, round-off eps/h ~ 1e-10
  // A pair on the y axis is the x pair rotated.
  auto my = make("body_source_sink", {{"half_spacing", V{1.0, a, 0.3}}, {"strength", V{0, Q, 0}}});
  Vector3d ux = m->velocity_at({0.3, 0.7, -0.2}), uy = my->velocity_at({-0.7, 0.3, -0.2});
  CHECK((Vector3d(uy.y(), -uy.x(), uy.z()) - ux).norm() < 1e-15);
}

// Horseshoe vortex (Katz & Plotkin §10.4; Anderson, Fundamentals of Aerodynamics §5.3): at the
// midpoint of the bound vortex of span b the trailing legs induce Gamma / (pi b) downward; far
// downstream (Trefftz plane) 2 Gamma / (pi b). Exact / O(b/X) respectively. A generic point is
// compared with three straight segments whose legs are 1e7 b long (error O(b/L) ~ 1e-7).
TEST_CASE("horseshoe_vortex: downwash at the bound vortex and in the Trefftz plane") {
  const double b = 3.0, G = 2.5;
  auto m = make("horseshoe_vortex", {{"a", V{0, -b / 2, 0}}, {"b", V{0, b / 2, 0}}, {"circulation", G}, {"core_radius", 0.0}});
  CHECK(m->velocity_at({0, 0, 0}).z() == Approx(-G / (pi * b)).epsilon(1e-14));
  CHECK(m->velocity_at({1e7 * b, 0, 0}).z() == Approx(-2 * G / (pi * b)).epsilon(1e-6));
  rk::biot_savart::Segments s;
  const double L = 1e7 * b;
  s.add({L, -b / 2, 0}, {0, -b / 2, 0}, G);
  s.add({0, -b / 2, 0}, {0, b / 2, 0}, G);
  s.add({0, b / 2, 0}, {L, b / 2, 0}, G);
  for (Vector3d p : {Vector3d(0.4, 0.3, 0.2), Vector3d(-2.0, 1.9, -0.5), Vector3d(5.0, -0.2, 1.0)}) {
    Vector3d ref = rk::biot_savart::velocity(s, p, false), u = m->velocity_at(p);
    CHECK((u - ref).norm() < 1e-6 * ref.norm());
  }
  // With a core, far down a leg the swirl is Vatistas': Gamma r / (2 pi sqrt(rc^4 + r^4)), less
  // the other leg's line-vortex velocity 2e4 m away (the bound vortex 1e6 m away adds ~1e-13).
  auto c = make("horseshoe_vortex", {{"a", V{0, -1e4, 0}}, {"b", V{0, 1e4, 0}}, {"circulation", G}, {"core_radius", 0.1}});
  double r = 0.07;
  Vector3d u = c->velocity_at({1e6, 1e4 + r, 0});
  CHECK(std::abs(u.z()) == Approx(rk::biot_savart::vatistas_swirl(G, r, 0.1) - G / (2 * pi * (2e4 + r))).epsilon(1e-9));
}

// rotor_to_rotor_simple. On the axis of a hovering source its law is the uniformly loaded
// semi-infinite actuator-disk cylinder's, v0 (1 + z / sqrt(R^2 + z^2)): cross-checked against
// cylindrical_vortex_sheet with gamma = 2 v0 (closed form, tolerance 1e-14 relative). v0 is
// Glauert's: Omega R sqrt(CT/2) in hover (1e-14).
TEST_CASE("rotor_to_rotor_simple: hover axis law equals the cylindrical vortex sheet's") {
  const double R = 3.0, vt = 180.0, ct = 0.007, v0 = vt * std::sqrt(ct / 2);
  const Vector3d hub(2.0, -1.0, 4.0);
  auto m = make("rotor_to_rotor_simple", {{"hub", V{2.0, -1.0, 4.0}}, {"shaft_axis", V{0.0, 0.0, 2.0}}, {"radius", R},
                                          {"tip_speed", vt}, {"thrust_coefficient", ct}});
  auto sheet = make("cylindrical_vortex_sheet", {{"center", V{2.0, -1.0, 4.0}}, {"wake_direction", V{0.0, 0.0, -1.0}},
                                                 {"radius", R}, {"strength", 2 * v0}});
  CHECK(std::abs(-m->velocity_at(hub).z() / v0 - 1) < 1e-14);
  for (double z : {0.0, 0.3, 1.0, 4.0, 50.0}) {
    const Vector3d p = hub - Vector3d(0, 0, z * R);
    const Vector3d u = m->velocity_at(p), ref = sheet->velocity_at(p);
    INFO("z / R = " << z);
    CHECK((u - ref).norm() < 1e-14 * ref.norm());
    CHECK(-u.z() == Approx(v0 * (1 + z / std::hypot(1.0, z))).epsilon(1e-14));
  }
  // Upstream (above the disk) and outside the wake: nothing.
  CHECK(m->velocity_at(hub + Vector3d(0, 0, 0.1)).norm() == 0.0);
  CHECK(m->velocity_at(hub + Vector3d(1.01 * R, 0, -2.0)).norm() == 0.0);
  // Inside, off the axis: the contraction term points to the axis, |u_r| = r/2 dw/dz (continuity).
  const double r = 0.6 * R, z = 0.8 * R, dw = v0 * R * R / std::pow(R * R + z * z, 1.5);
  const Vector3d u = m->velocity_at(hub + Vector3d(r, 0, -z));
  CHECK(u.x() == Approx(-0.5 * r * dw).epsilon(1e-13));
  CHECK(-u.z() == Approx(v0 * (1 + z / std::hypot(R, z))).epsilon(1e-14));
}

// Plot for docs/validation/wakes.md: axial velocity below a hovering source, on the axis and at
// r = 0.7 R, rotor_to_rotor_simple against cylindrical_vortex_sheet (gamma = 2 v0); written to the
// working directory. On the axis the curves coincide (checked above); off it the sheet is larger
// near the rim and non-zero above the disk.
TEST_CASE("rotor_to_rotor_simple: axial-law plot against the vortex sheet") {
  const double v0 = 10.0;
  auto m = make("rotor_to_rotor_simple", {{"induced_velocity", v0}});
  auto sheet = make("cylindrical_vortex_sheet", {{"strength", 2 * v0}});
  rk::Plot plot{"Axial velocity: rotor_to_rotor_simple vs vortex sheet (hover)", "distance below the disk / R", "w / v0", {}};
  for (double r : {0.0, 0.7}) {
    rk::PlotSeries a, b;
    a.name = "simple, r = " + std::string(r == 0 ? "0" : "0.7 R");
    b.name = "sheet, r = " + std::string(r == 0 ? "0" : "0.7 R");
    b.dashed = true;
    for (int k = 0; k <= 120; ++k) {
      const double z = -2.0 + 6.0 * k / 120;
      a.x.push_back(z), a.y.push_back(-m->velocity_at({r, 0, -z}).z() / v0);
      b.x.push_back(z), b.y.push_back(-sheet->velocity_at({r, 0, -z}).z() / v0);
    }
    plot.series.push_back(a), plot.series.push_back(b);
  }
  std::ofstream("wakes_rotor_to_rotor_axis.svg") << plot.svg();
  CHECK(plot.series[0].y.back() == Approx(plot.series[1].y.back()).epsilon(1e-14));
}

// Skewed wake: the source flies at U = 10 m/s (mu = 0.05, chi ~ 50 deg) along +x with its shaft up, so the wake leaves along
// (-sin chi, 0, -cos chi), tan chi = mu / lambda (momentum theory, lambda = Glauert's induced
// inflow). Points on that line get w(s) along -n; points a hair (1e-9 R) inside the skewed
// cylinder's rim get the field, a hair outside nothing; the field is divergence free inside
// (central differences, h = 1e-4 m: truncation ~1e-9 relative; tolerance 1e-6).
TEST_CASE("rotor_to_rotor_simple: skewed wake cylinder, rim, upstream and divergence") {
  const double R = 2.0, vt = 200.0, ct = 0.006, U = 10.0, K = 1.3;
  auto m = make("rotor_to_rotor_simple", {{"radius", R}, {"tip_speed", vt}, {"thrust_coefficient", ct},
                                          {"flight_velocity", V{U, 0.0, 0.0}}, {"interference_factor", K}});
  const double li = rk::momentum::glauert_induced_inflow(ct, U / vt, 0.0), v0 = li * vt;
  const double chi = std::atan2(U / vt, li);
  const Vector3d d(-std::sin(chi), 0, -std::cos(chi)), n(0, 0, 1);
  for (double s : {0.0, 0.5, 2.0, 7.0}) {
    const Vector3d c = s * d;
    const double w = K * v0 * (1 + s / std::hypot(R, s));
    CHECK((m->velocity_at(c) + w * n).norm() < 1e-13 * w);
    for (Vector3d e : {Vector3d(1, 0, 0), Vector3d(-1, 0, 0), Vector3d(0, 1, 0), Vector3d(0.6, -0.8, 0)}) {
      CHECK(m->velocity_at(c + (1 - 1e-9) * R * e).norm() > 0.9 * w);
      CHECK(m->velocity_at(c + (1 + 1e-9) * R * e).norm() == 0.0);
    }
  }
  // A point below the front of the disk, not yet reached by the skewed wake, and one above it.
  CHECK(m->velocity_at({0.9 * R, 0, -0.5 * R}).norm() == 0.0);
  CHECK(m->velocity_at({-0.5 * R, 0, 0.2}).norm() == 0.0);
  // The same point below the rear of the disk is in the wake.
  CHECK(m->velocity_at({-0.9 * R, 0, -0.5 * R}).norm() > 0.0);
  double worst = 0;
  for (Vector3d p : {Vector3d(-1.0, 0.3, -0.5), Vector3d(-3.0, -0.7, -2.0), Vector3d(-6.0, 1.1, -4.0)}) {
    Eigen::Matrix3d g;
    const double h = 1e-4;
    for (int j = 0; j < 3; ++j) {
      Vector3d e = Vector3d::Zero();
      e[j] = h;
      g.col(j) = (m->velocity_at(p + e) - m->velocity_at(p - e)) / (2 * h);
    }
    REQUIRE(m->velocity_at(p).norm() > 0.0);
    worst = std::max(worst, std::abs(g.trace()) / g.norm());
  }
  INFO("|div u| / |grad u| = " << worst);
  CHECK(worst < 1e-6);
  // The factor scales the field; a given induced velocity replaces momentum theory.
  auto one = make("rotor_to_rotor_simple", {{"radius", R}, {"tip_speed", vt}, {"thrust_coefficient", ct},
                                            {"flight_velocity", V{U, 0.0, 0.0}}});
  CHECK((m->velocity_at({-1.0, 0.2, -1.0}) - K * one->velocity_at({-1.0, 0.2, -1.0})).norm() < 1e-14 * v0);
  auto given = make("rotor_to_rotor_simple", {{"induced_velocity", 7.0}});
  CHECK(given->velocity_at({0.1, 0.2, 0.0}).z() == Approx(-7.0).epsilon(1e-15));
  CHECK_THROWS_WITH(make("rotor_to_rotor_simple", {{"induced_velocity", 5.0}, {"flight_velocity", V{0.0, 0.0, -20.0}}}),
                    Catch::Contains("does not leave the disk downward"));
}

TEST_CASE("interference models pass the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

// The initial trim estimate's rotor model (trim_estimate.hpp) against closed forms of rigid-blade
// flapping theory. The estimate run on models, and trim from it, are tested in
// tests/test_aeroelastic.cpp ([trim]).
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "../../../tests/flap_theory.hpp"
#include "trim_estimate.hpp"

namespace {

namespace est = rk_time::estimate;
constexpr double pi = std::numbers::pi, deg = pi / 180;

// Strips at the points of an n-point Gauss-Legendre rule on [a, 1] (constant chord c/R = chord,
// linear twist theta_tw r): the radial integrals of the strip theory are polynomials of degree
// <= 5 in r, which 8 points integrate exactly.
std::vector<est::Strip> gauss_strips(double a, double chord, double theta_tw, int n = 8) {
  const auto g = rk::flap_theory::gauss_legendre(n);
  std::vector<est::Strip> s;
  for (int i = 0; i < n; ++i) {
    const double r = 0.5 * (a + 1) + 0.5 * (1 - a) * g.x[i];
    s.push_back({r, 0.5 * (1 - a) * g.w[i], chord, theta_tw * r});
  }
  return s;
}

est::InducedInflow prescribed(double lambda) {
  return [lambda](double, double, double) { return lambda; };
}

}  // namespace

TEST_CASE("initial trim estimate: the closed-form trim of Johnson ch. 5 (e = 0, uniform inflow)", "[initial_trim]") {
  // Johnson, Helicopter Theory (1980), sec. 5.4-5.5 (as tests/test_aeroelastic.cpp writes it):
  //   CT/(sigma a) = 1/2 [theta0 (1/3 + mu^2/2) + theta_tw (1 + mu^2)/4 + mu theta1s / 2 - lambda/2],
  //   theta1s = -(8/3) mu (theta0 - 3/4 lambda + 3/4 theta_tw) / (1 + 3/2 mu^2)   (beta1c = 0),
  //   theta1c = (4/3) mu beta0 / (1 + mu^2/2)                                      (beta1s = 0),
  //   beta0 = gamma/2 [theta0 (1 + mu^2)/4 + theta_tw (1/5 + mu^2/6) + mu theta1s / 3 - lambda/3].
  // These are the first-harmonic balance of the small-angle flap equation without reverse flow,
  // which the estimate solves with these options; its radial sums (8 Gauss points) and azimuth
  // means (36 points, integrands trigonometric polynomials of degree <= 5) are exact, and its
  // Newton iteration stops at corrections of 1e-12 rad on a problem linear in the controls. So
  // the difference is round-off of sums of O(1) terms: allowed 1e-12 rad (measured below).
  const double gamma = 8.0, a = 5.73, tw = -6.0 * deg, lambda = 0.03, target = 0.07, chord = 0.05;
  for (double mu : {0.0, 0.1, 0.2, 0.3, 0.35}) {
    est::Rotor rot;
    rot.blades = 4, rot.lock = gamma, rot.lift_slope = a, rot.reverse_flow = false;
    rot.strips = gauss_strips(0.0, chord, tw);
    rot.solidity = rot.blades * chord / pi;
    const est::Condition cond{mu, 0.0, 0.0};
    std::vector<est::Goal> goals(3);
    goals[0].weights[0] = 1.0 / rot.solidity, goals[0].value = target;
    goals[1].weights[2] = 1.0, goals[2].weights[3] = 1.0;
    const auto sol = est::solve_controls(rot, cond, prescribed(lambda), goals,
                                         [](const Eigen::VectorXd& x) { return est::Pitch{x[0], x[1], x[2]}; }, Eigen::Vector3d::Zero());
    const double D = 1 + 1.5 * mu * mu, c1 = 0.75 * (tw - lambda), A = 2 * target / a;
    const double t0 = (A - tw * (1 + mu * mu) / 4 + (4.0 / 3) * mu * mu * c1 / D + lambda / 2) / (1.0 / 3 + mu * mu / 2 - (4.0 / 3) * mu * mu / D);
    const double t1s = -(8.0 / 3) * mu * (t0 + c1) / D;
    const double beta0 = gamma / 2 * (t0 * (1 + mu * mu) / 4 + tw * (0.2 + mu * mu / 6) + mu * t1s / 3 - lambda / 3);
    const double t1c = (4.0 / 3) * mu * beta0 / (1 + mu * mu / 2);
    const double err = std::max({std::abs(sol.x[0] - t0), std::abs(sol.x[1] - t1c), std::abs(sol.x[2] - t1s), std::abs(sol.response.beta0 - beta0)});
    WARN(fmt::format("estimate vs closed form, mu = {}: theta0 {:.10f} deg ({:.10f}), theta1c {:.10f} ({:.10f}), theta1s {:.10f} ({:.10f}), "
                     "beta0 {:.10f} ({:.10f}); largest difference {:.2e} rad, {} Newton iterations",
                     mu, sol.x[0] / deg, t0 / deg, sol.x[1] / deg, t1c / deg, sol.x[2] / deg, t1s / deg, sol.response.beta0 / deg, beta0 / deg,
                     err, sol.iterations));
    CHECK(err <= 1e-12);
    CHECK(std::abs(sol.response.ct / rot.solidity - target) <= 1e-13);
    CHECK(std::abs(sol.response.beta1c) <= 1e-13);
    CHECK(std::abs(sol.response.beta1s) <= 1e-13);
  }
}

TEST_CASE("initial trim estimate: hinge offset and flap spring in hover against the closed form", "[initial_trim]") {
  // Hover, constant pitch theta0 + theta1c cos psi + theta1s sin psi, uniform inflow lambda,
  // rigid blade hinged at e with a spring (nu > 1), blade from the hinge to the tip:
  //   beta'' + nu^2 beta = gamma/2 int_e^1 (r - e) (r^2 theta - r lambda - r (r - e) beta') dr.
  // With I3 = int_e^1 (r - e) r^2 dr = 1/4 - e/3 + e^4/12, I2 = int_e^1 (r - e) r dr = 1/3 - e/2 + e^3/6,
  // D = 1/2 int_e^1 (r - e)^2 r dr = (1/4 - 2e/3 + e^2/2 - e^4/12)/2, the harmonic balance is
  //   nu^2 beta0 = gamma (theta0 I3 - lambda I2)/2,
  //   (nu^2 - 1) beta1c + gamma D beta1s = gamma I3 theta1c / 2,
  //   (nu^2 - 1) beta1s - gamma D beta1c = gamma I3 theta1s / 2,
  // so with nu > 1 the flapping lags the cyclic by less than 90 deg (atan(gamma D / (nu^2 - 1)));
  // and CT = (sigma a/2)(theta0 (1 - e^3)/3 - lambda (1 - e^2)/2) (Johnson, Helicopter Theory,
  // sec. 5.3 and 9.2 for the hinge offset and spring). Exact sums as in the previous case:
  // allowed 1e-13 rad (round-off).
  const double gamma = 6.0, e = 0.05, nu = 1.08, a = 5.73, chord = 0.06, lambda = 0.05;
  const est::Pitch pitch{8.0 * deg, 1.0 * deg, -2.0 * deg};
  est::Rotor rot;
  rot.blades = 3, rot.lock = gamma, rot.lift_slope = a, rot.hinge = e, rot.nu = nu;
  rot.strips = gauss_strips(e, chord, 0.0);
  rot.solidity = rot.blades * chord / pi;
  const auto r = est::respond(rot, est::Condition{}, prescribed(lambda), pitch);
  const double I3 = 0.25 - e / 3 + std::pow(e, 4) / 12, I2 = 1.0 / 3 - e / 2 + std::pow(e, 3) / 6;
  const double D = 0.5 * (0.25 - 2 * e / 3 + e * e / 2 - std::pow(e, 4) / 12), k = nu * nu - 1;
  const double beta0 = gamma * (pitch.theta0 * I3 - lambda * I2) / (2 * nu * nu);
  const Eigen::Vector2d b = (Eigen::Matrix2d() << k, gamma * D, -gamma * D, k).finished().inverse() *
                            Eigen::Vector2d(gamma * I3 * pitch.theta1c / 2, gamma * I3 * pitch.theta1s / 2);
  // CT with the chord over R: N/pi sum c f dr = sigma a/2 (...).
  const double ct = rot.solidity * a / 2 * (pitch.theta0 * (1 - std::pow(e, 3)) / 3 - lambda * (1 - e * e) / 2);
  WARN(fmt::format("hinge offset {} and spring (nu = {}): beta0 {:.10f} deg ({:.10f}), beta1c {:.10f} ({:.10f}), beta1s {:.10f} ({:.10f}), "
                   "CT {:.10e} ({:.10e}); lag of the flapping behind the cyclic {:.3f} deg (nu = 1: 90)",
                   e, nu, r.beta0 / deg, beta0 / deg, r.beta1c / deg, b[0] / deg, r.beta1s / deg, b[1] / deg, r.ct, ct,
                   std::atan2(gamma * D, k) / deg));
  CHECK(std::abs(r.beta0 - beta0) <= 1e-13);
  CHECK(std::abs(r.beta1c - b[0]) <= 1e-13);
  CHECK(std::abs(r.beta1s - b[1]) <= 1e-13);
  CHECK(std::abs(r.ct - ct) <= 1e-15);
}

TEST_CASE("initial trim estimate: flap spring, cut-out, forward flight against flap_theory", "[initial_trim]") {
  // flap_theory::periodic_flapping(p, 1) without reverse flow is the first-harmonic balance of the
  // same strip theory (e = 0, nu, root cut-out r0, linear twist, uniform inflow), written
  // independently (its own radial and azimuthal quadratures, exact for these polynomials): the
  // two agree to round-off (allowed 1e-13 rad).
  rk::flap_theory::FlapParams p;
  p.gamma = 7.0, p.nu = 1.15, p.mu = 0.3, p.lambda = 0.04, p.theta0 = 9.0 * deg, p.theta_tw = -8.0 * deg;
  p.theta1c = 1.5 * deg, p.theta1s = -4.0 * deg, p.r0 = 0.2, p.reverse_flow = false;
  const auto ref = rk::flap_theory::periodic_flapping(p, 1);
  est::Rotor rot;
  rot.blades = 4, rot.lock = p.gamma, rot.nu = p.nu, rot.lift_slope = 5.73, rot.reverse_flow = false;
  rot.strips = gauss_strips(p.r0, 0.05, p.theta_tw);
  const auto r = est::respond(rot, est::Condition{p.mu, 0.0, 0.0}, prescribed(p.lambda), {p.theta0, p.theta1c, p.theta1s});
  WARN(fmt::format("flap spring nu = {}, cut-out {}, mu = {}: beta0 {:.10f} deg ({:.10f}), beta1c {:.10f} ({:.10f}), beta1s {:.10f} ({:.10f})",
                   p.nu, p.r0, p.mu, r.beta0 / deg, ref.beta0 / deg, r.beta1c / deg, ref.beta1c / deg, r.beta1s / deg, ref.beta1s / deg));
  CHECK(std::abs(r.beta0 - ref.beta0) <= 1e-13);
  CHECK(std::abs(r.beta1c - ref.beta1c) <= 1e-13);
  CHECK(std::abs(r.beta1s - ref.beta1s) <= 1e-13);
}

TEST_CASE("initial trim estimate: inflow, tip loss and compressibility move the collective", "[initial_trim]") {
  // Not a reference value: signs and sizes. More induced inflow (momentum instead of none) needs
  // more collective; tip loss takes lift off the tip, so more collective again; Prandtl-Glauert
  // raises the lift slope on the advancing side, so less collective.
  est::Rotor rot;
  rot.blades = 4, rot.lock = 8.0, rot.lift_slope = 5.73, rot.cd0 = 0.01;
  rot.strips = gauss_strips(0.15, 0.06, -10.0 * deg, 16);
  rot.solidity = rot.blades * 0.06 / pi;
  const est::Condition cond{0.25, 0.0, 0.6};
  std::vector<est::Goal> goals(3);
  goals[0].weights[0] = 1.0, goals[0].value = 0.006;
  goals[1].weights[2] = 1.0, goals[2].weights[3] = 1.0;
  auto collective = [&](const est::Rotor& r, const est::InducedInflow& in) {
    return est::solve_controls(r, cond, in, goals, [](const Eigen::VectorXd& x) { return est::Pitch{x[0], x[1], x[2]}; },
                               Eigen::Vector3d::Zero()).x[0];
  };
  const est::InducedInflow glauert = [&](double ct, double, double) { return ct / (2 * cond.mu); };  // high-speed momentum
  const double none = collective(rot, prescribed(0.0)), mom = collective(rot, glauert);
  est::Rotor tl = rot;
  tl.tip_loss = est::TipLoss::factor;
  est::Rotor pg = rot;
  pg.slope_at_mach = [](double m) { return 5.73 / std::sqrt(1 - std::min(m * m, 0.9)); };
  const double with_tip = collective(tl, glauert), with_pg = collective(pg, glauert);
  WARN(fmt::format("collective: no inflow {:.3f} deg, momentum {:.3f}, with tip loss B = 0.97 {:.3f}, with Prandtl-Glauert {:.3f}", none / deg,
                   mom / deg, with_tip / deg, with_pg / deg));
  CHECK(mom > none);
  CHECK(with_tip > mom);
  CHECK(with_pg < mom);
}

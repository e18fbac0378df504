#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include <rotorkit/conformance.hpp>
#include <rotorkit/inflow.hpp>
#include <rotorkit/numerics/momentum.hpp>

#include "../common/inflow_test.hpp"

using rk::RotorCondition;
using rk::RotorLoads;

namespace {
rk::inflow_test::Library& lib() {
  static rk::inflow_test::Library l(ROTORKIT_PLUGIN_FILE);
  return l;
}
double lambda_i(rk::Inflow& m, double ct, double mu, double mu_z) {
  RotorCondition c;
  c.mu = mu, c.mu_z = mu_z;
  RotorLoads l;
  l.ct = ct;
  return m.inflow_ratio(c, l, {}, 0.7, 1.0);
}
}  // namespace

// Momentum theory (Glauert 1926; Leishman, Principles of Helicopter Aerodynamics, 2nd ed.,
// eqs. 2.15, 2.126). Closed forms are exact, so the tolerance is a few ulps of the result.
TEST_CASE("uniform momentum: hover inflow is sqrt(CT/2) and climb matches the closed form") {
  auto m = lib().make<rk::Inflow>("inflow", "uniform_momentum");
  for (double ct : {0.001, 0.005, 0.012}) {
    CHECK(std::abs(lambda_i(*m, ct, 0.0, 0.0) - std::sqrt(ct / 2)) <= 1e-15);
    for (double mu_z : {0.01, 0.05, 0.2}) {  // axial climb: li = -mu_z/2 + sqrt(mu_z^2/4 + CT/2)
      double exact = -mu_z / 2 + std::sqrt(mu_z * mu_z / 4 + ct / 2);
      CHECK(std::abs(lambda_i(*m, ct, 0.0, mu_z) - exact) <= 1e-15);
    }
    CHECK(std::abs(lambda_i(*m, -ct, 0.0, 0.0) + std::sqrt(ct / 2)) <= 1e-15);  // reversed thrust mirrors
  }
}

// Forward flight: lambda = mu tan(alpha) + CT / (2 sqrt(mu^2 + lambda^2)) solved to 1e-12
// (the requirement) at mu = 0 .. 0.4 and disk angles from 10 deg nose up (descent
// component, mu_z < 0) to 20 deg nose down.
TEST_CASE("uniform momentum: forward flight satisfies the Glauert equation to 1e-12") {
  auto m = lib().make<rk::Inflow>("inflow", "uniform_momentum");
  double worst = 0.0;
  for (double ct : {0.004, 0.008}) {
    for (int k = 0; k <= 8; ++k) {
      double mu = 0.05 * k;
      for (double alpha_deg : {-10.0, -4.0, 0.0, 2.0, 6.0, 12.0, 20.0}) {
        double mu_z = mu * std::tan(alpha_deg * std::numbers::pi / 180);
        double li = lambda_i(*m, ct, mu, mu_z), lambda = mu_z + li;
        double res = lambda - mu_z - ct / (2 * std::sqrt(mu * mu + lambda * lambda));
        worst = std::max(worst, std::abs(res));
        CHECK(std::abs(res) <= 1e-12);
        CHECK(li > 0.0);
      }
    }
  }
  INFO("worst Glauert residual " << worst);
  CHECK(worst <= 1e-15);  // measured ~1e-17: the solver converges to the last bits
  // High-speed limit: li -> CT / (2 mu) (Glauert's "wing" result), error O(li^2/mu^2).
  double li = lambda_i(*m, 0.008, 0.4, 0.0);
  CHECK(std::abs(li - 0.008 / 0.8) / li < 1e-3);
}

// Descent: axial descent has the normal-branch root (li lambda = CT/2); at forward speed with a
// strong descent component the normal branch has no root and the windmill-brake root
// (net flow up through the disk) is returned; the equation is still satisfied to 1e-12.
TEST_CASE("uniform momentum: descent roots satisfy the Glauert equation") {
  auto m = lib().make<rk::Inflow>("inflow", "uniform_momentum");
  const double ct = 0.006, vh = std::sqrt(ct / 2);
  for (double ratio : {-0.5, -1.0, -2.5, -4.0}) {  // Vc / vh
    for (double mu : {0.0, 0.02, 0.1, 0.3}) {
      double mu_z = ratio * vh;
      double li = lambda_i(*m, ct, mu, mu_z), lambda = mu_z + li;
      CHECK(std::abs(rk::momentum::glauert_residual(ct, mu, mu_z, li)) <= 1e-12);
      CHECK(li > 0.0);
      if (mu == 0.0) CHECK(std::abs(li - (-mu_z / 2 + std::sqrt(mu_z * mu_z / 4 + ct / 2))) <= 1e-15);
      if (mu > 0.0 && std::abs(mu_z) > ct / (2 * mu)) CHECK(lambda < 0.0);  // windmill brake
    }
  }
}

TEST_CASE("uniform momentum: linear variations keep the disk-average inflow and vanish in hover") {
  auto drees = lib().make<rk::Inflow>("inflow", "uniform_momentum", {{"variation", std::string("drees")}});
  auto pp = lib().make<rk::Inflow>("inflow", "uniform_momentum", {{"variation", std::string("pitt_peters")}});
  RotorCondition c;
  RotorLoads l;
  l.ct = 0.006;
  CHECK(std::abs(drees->inflow_ratio(c, l, {}, 0.9, 0.3) - std::sqrt(0.003)) <= 1e-15);
  c.mu = 0.2, c.mu_z = 0.01;
  double li = rk::momentum::glauert_induced_inflow(l.ct, c.mu, c.mu_z);
  double chi = std::atan(c.mu / (c.mu_z + li));
  // Pitt–Peters static gain kx = 15 pi/32 tan(chi/2) (Pitt & Peters, Vertica 5, 1981).
  double kx = 15 * std::numbers::pi / 32 * std::tan(chi / 2);
  CHECK(std::abs(pp->inflow_ratio(c, l, {}, 1.0, 0.0) - li * (1 + kx)) <= 1e-15);
  // Drees: at r = 1, psi = 90 deg, lambda = li (1 + ky) with ky = -2 mu.
  CHECK(std::abs(drees->inflow_ratio(c, l, {}, 1.0, std::numbers::pi / 2) - li * (1 - 0.4)) <= 1e-14);
  // Disk average (area weighted) of a linear variation is the uniform value: the psi sum is
  // exact for cos and sin, and the midpoint rule in r exact for the remaining integral of r.
  double sum = 0.0;
  const int n = 64;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double r = (i + 0.5) / n, psi = 2 * std::numbers::pi * j / n;
      sum += drees->inflow_ratio(c, l, {}, r, psi) * r;
    }
  CHECK(std::abs(sum / (n * n) * 2 - li) <= 1e-14);
}

TEST_CASE("uniform momentum: bad input gives one clear sentence") {
  auto m = lib().make<rk::Inflow>("inflow", "uniform_momentum");
  RotorCondition c;
  c.mu = std::nan("");
  RotorLoads l;
  l.ct = 0.005;
  CHECK_THROWS_WITH(m->inflow_ratio(c, l, {}, 0.5, 0.0), Catch::Contains("finite"));
}

TEST_CASE("uniform momentum passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Dense>
#include <rotorkit/conformance.hpp>
#include <rotorkit/inflow.hpp>
#include <rotorkit/numerics/momentum.hpp>

#include "../common/inflow_test.hpp"

using rk::RotorCondition;
using rk::RotorLoads;
constexpr double pi = std::numbers::pi;

namespace {
std::unique_ptr<rk::Inflow> model() {
  static rk::inflow_test::Library l(ROTORKIT_PLUGIN_FILE);
  return l.make<rk::Inflow>("inflow", "pitt_peters");
}
Eigen::Vector3d deriv(const rk::Inflow& m, const RotorCondition& c, const RotorLoads& l, Eigen::Vector3d x) {
  std::vector<double> xs(x.data(), x.data() + 3), d(3);
  m.derivatives(c, l, xs, d);
  return {d[0], d[1], d[2]};
}
}  // namespace

// Pitt & Peters (Vertica 5, 1981), apparent-mass matrix M = diag(128/(75 pi), -16/(45 pi),
// -16/(45 pi)) (moment rows negated here, see the README): with zero inflow states and zero
// flow the state equation reduces to M lambda' = F, so lambda' / Omega = F / M exactly.
TEST_CASE("pitt_peters: apparent mass matrix is Pitt-Peters' M") {
  auto m = model();
  RotorCondition c;
  c.omega = 27.0;
  RotorLoads l{0.006, 0.0004, -0.0003};
  Eigen::Vector3d d = deriv(*m, c, l, Eigen::Vector3d::Zero()) / c.omega;
  CHECK(d[0] == Approx(0.006 / (128 / (75 * pi))).epsilon(1e-14));
  CHECK(d[1] == Approx(0.0004 / (16 / (45 * pi))).epsilon(1e-14));
  CHECK(d[2] == Approx(0.0003 / (16 / (45 * pi))).epsilon(1e-14));
}

// The static operator V L^{-1} recovered from the state equation (F = 0, columns by linearity in
// lambda_s, lambda_c) equals the inverse of Pitt-Peters' published L matrix with the
// Peters-HaQuang mass flows, L~ = [[1/(2 V_T), 0, -a/V], [0, b/V, 0], [a/V_T, 0, c/V]],
// a = 15 pi/64 tan(chi/2), b = 4/(1+cos chi), c = 4 cos chi/(1+cos chi), at skew angles
// 0, 30, 60, 85 deg. Tolerance 1e-12: inversion round-off of a 3x3 with condition < 1e3.
TEST_CASE("pitt_peters: L matrix matches Pitt-Peters' published L at several skew angles") {
  auto m = model();
  RotorLoads zero{0, 0, 0};
  for (double chi_deg : {0.0, 30.0, 60.0, 85.0}) {
    double chi = chi_deg * pi / 180, l0 = 0.04, mu_z = 0.01, lam = mu_z + l0;
    RotorCondition c;
    c.mu = lam * std::tan(chi), c.mu_z = mu_z;
    auto op = [&](Eigen::Vector3d x) { return Eigen::Vector3d(-(deriv(*m, c, zero, x).array() * Eigen::Array3d(128 / (75 * pi), 16 / (45 * pi), 16 / (45 * pi))).matrix()); };
    Eigen::Vector3d base = op({l0, 0, 0}), c2 = op({l0, 1, 0}) - base, c3 = op({l0, 0, 1}) - base;
    Eigen::Matrix3d A;
    A << base / l0, c2, c3;
    double vt = std::sqrt(c.mu * c.mu + lam * lam), vm = (c.mu * c.mu + lam * (lam + l0)) / vt;
    double a = 15 * pi / 64 * std::tan(chi / 2), b = 4 / (1 + std::cos(chi)), cc = 4 * std::cos(chi) / (1 + std::cos(chi));
    Eigen::Matrix3d Lpub;
    Lpub << 0.5 / vt, 0, -a / vm, 0, b / vm, 0, a / vt, 0, cc / vm;
    double err = (A.inverse() - Lpub).cwiseAbs().maxCoeff() / Lpub.cwiseAbs().maxCoeff();
    INFO("chi = " << chi_deg << " deg, relative error " << err);
    CHECK(err < 1e-12);
  }
}

// Steady hover with uniform loading: lambda_0 = sqrt(CT/2) (momentum theory); forward flight
// with CT only: the steady states are Glauert's lambda_0 and the Pitt-Peters static gain
// lambda_c / lambda_0 = 15 pi/32 tan(chi/2) (same figure as uniform_momentum's pitt_peters
// variation). Exact relations: tolerance a few ulps.
TEST_CASE("pitt_peters: steady states reproduce momentum theory and the static gains") {
  auto m = model();
  std::vector<double> x(3);
  RotorCondition c;
  for (double ct : {0.002, 0.006, 0.01}) {
    m->initialize(c, {ct, 0, 0}, x);
    CHECK(std::abs(x[0] - std::sqrt(ct / 2)) <= 1e-15);
    CHECK(x[1] == 0.0);
    CHECK(x[2] == 0.0);
  }
  for (double mu : {0.05, 0.15, 0.3}) {
    c.mu = mu, c.mu_z = 0.02;
    m->initialize(c, {0.007, 0, 0}, x);
    double li = rk::momentum::glauert_induced_inflow(0.007, mu, 0.02);
    double chi = std::atan(mu / (0.02 + li));
    CHECK(std::abs(x[0] - li) <= 1e-15);
    CHECK(x[2] / x[0] == Approx(15 * pi / 32 * std::tan(chi / 2)).epsilon(1e-13));
    CHECK(std::abs(x[1]) < 1e-18);
  }
  // With moments, the initialised states are an equilibrium of the state equation.
  c.mu = 0.2, c.mu_z = 0.01;
  RotorLoads l{0.006, 2e-4, -3e-4};
  m->initialize(c, l, x);
  Eigen::Vector3d d = deriv(*m, c, l, {x[0], x[1], x[2]});
  CHECK(d.norm() < 1e-14);
}

// Hover transient: M11 lambda_0' = CT - 2 lambda_0^2 (psi time) has the closed-form solution
// lambda_0 = lh tanh(2 lh psi / M11 + atanh(lambda_0(0) / lh)), lh = sqrt(CT/2). RK4 with 2000
// steps per rev over 2 revs: error O(h^4) ~ 1e-13, tolerance 1e-10.
TEST_CASE("pitt_peters: hover inflow transient follows the Riccati closed form") {
  auto m = model();
  RotorCondition c;
  c.omega = 1.0;
  RotorLoads l{0.008, 0, 0};
  const double lh = std::sqrt(0.004), M11 = 128 / (75 * pi);
  Eigen::Vector3d x(0.3 * lh, 0, 0);
  const int n = 4000;
  const double h = 4 * pi / n;
  x = rk::inflow_test::rk4([&](const auto& y) { return deriv(*m, c, l, y); }, x, h, n);
  double exact = lh * std::tanh(2 * lh * 4 * pi / M11 + std::atanh(0.3));
  INFO("error " << std::abs(x[0] - exact));
  CHECK(std::abs(x[0] - exact) < 1e-10);
}

TEST_CASE("pitt_peters: exact state Jacobian agrees with finite differences in skewed flow") {
  auto m = model();
  RotorCondition c;
  c.omega = 30, c.mu = 0.25, c.mu_z = -0.01;
  RotorLoads l{0.006, 1e-4, 2e-4};
  std::vector<double> x{0.03, 0.004, -0.006};
  Eigen::MatrixXd J(3, 3), fd(3, 3);
  REQUIRE(m->state_jacobian(c, l, x, J));
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d xp(x[0], x[1], x[2]), xm = xp;
    xp[j] += 1e-7, xm[j] -= 1e-7;
    fd.col(j) = (deriv(*m, c, l, xp) - deriv(*m, c, l, xm)) / 2e-7;
  }
  CHECK((J - fd).cwiseAbs().maxCoeff() < 1e-6 * fd.cwiseAbs().maxCoeff());
}

TEST_CASE("pitt_peters passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

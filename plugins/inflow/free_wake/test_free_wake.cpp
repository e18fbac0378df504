#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include <rotorkit/conformance.hpp>
#include <rotorkit/inflow.hpp>
#include <rotorkit/kernel/testing.hpp>
#include <rotorkit/numerics/momentum.hpp>

#include "../common/inflow_test.hpp"
#include "free_wake_solver.hpp"

constexpr double pi = std::numbers::pi;

namespace {
rk::free_wake::Settings coarse() {
  rk::free_wake::Settings s;
  s.free_turns = 3.0, s.steps_per_rev = 24, s.threads = 2;
  return s;
}
}  // namespace

// Newton on the steady blade-frame wake equations converges quadratically from Landgrebe's
// geometry: the residual falls below 1e-10 R per marker within 8 iterations, with a measured
// order of convergence p = log(e3/e2) / log(e2/e1) above 1.6 over the last three iterates before
// round-off (2 for exact Newton; the difference Jacobian lowers it slightly).
TEST_CASE("free_wake: the hover wake converges to a steady geometry") {
  auto res = rk::free_wake::relax(coarse());
  REQUIRE(res.converged);
  // Uniform loading reproduces the previous (tip- and root-vortex only) version: its tip markers
  // (commit aef7ee9, same settings, printed to 17 digits) to 1e-13 R (measured: bit for bit; the
  // filaments are the same in the same order; 1e-13 leaves room for a compiler's summation order).
  const double previous[5][4] = {{1, 0.96089302116923958, -0.2560691232002662, 0.0044062897785628746},
                                 {12, -0.89886745355902087, -0.013813466984118342, 0.017100594552899445},
                                 {24, 0.81561562680254485, 0.030581173992191811, -0.10812537805826862},
                                 {48, 0.76583923013002508, 0.080411412039068195, -0.40609837885830624},
                                 {72, 0.81649142550494092, 0.14072541614137871, -0.66963214305349406}};
  for (const auto& p : previous) {
    const auto& q = res.tip[0][static_cast<std::size_t>(p[0])];
    CHECK((q - Eigen::Vector3d(p[1], p[2], p[3])).norm() < 1e-13);
  }
  CHECK(res.history.size() <= 9);
  CHECK(res.history.back() < 1e-10);
  const auto n = res.history.size();
  const double e1 = res.history[n - 4], e2 = res.history[n - 3], e3 = res.history[n - 2];
  INFO("residuals " << e1 << ", " << e2 << ", " << e3);
  CHECK(std::log(e3 / e2) / std::log(e2 / e1) > 1.6);
}

// Converged geometry against Landgrebe (JAHS 17(4), 1972) and the vortex-sheet estimate:
// - contraction one revolution behind the blade within 3% of Landgrebe's 0.78 + 0.22 e^{-L psi}
//   (measured 1.5%: contraction is the best-predicted feature of free wakes);
// - far-wake descent: a tip vortex on the wake boundary moves with the mean of the inside and
//   outside velocities, half the momentum far-wake velocity w = sqrt(CT) / r_c of the contracted
//   wake; measured in the second revolution within 10% (the wake is not yet fully developed).
//   Landgrebe's k2 (1.41 sqrt(CT/2)) is faster than this estimate for real blade loadings; with
//   uniform circulation the free wake follows the sheet estimate, and the test says so.
TEST_CASE("free_wake: contraction matches Landgrebe, descent the vortex-sheet estimate") {
  const auto s = coarse();
  auto res = rk::free_wake::relax(s);
  REQUIRE(res.converged);
  const rk::wake::Landgrebe lg{s.ct, s.solidity, s.twist_deg, s.blades};
  const int rev = s.steps_per_rev;
  double r1 = std::hypot(res.tip[0][rev].x(), res.tip[0][rev].y());
  INFO("r at one revolution: free " << r1 << ", Landgrebe " << lg.radius(2 * pi));
  CHECK(std::abs(r1 / lg.radius(2 * pi) - 1) < 0.03);
  double rc = std::hypot(res.tip[0][2 * rev].x(), res.tip[0][2 * rev].y());
  double descent = -(res.tip[0][2 * rev].z() - res.tip[0][rev].z()) / (2 * pi);
  double sheet = 0.5 * std::sqrt(s.ct) / rc;
  INFO("descent per rad in the second revolution " << descent << ", sheet estimate " << sheet);
  CHECK(std::abs(descent / sheet - 1) < 0.1);
  // The first blade passage: the vortex stays near the disk plane until the next blade passes.
  CHECK(std::abs(res.tip[0][rev / 2].z()) < 0.05);
}

// The Scully core (Vatistas n = 1, swirl peak Gamma/(4 pi rc) against n = 2's Gamma/(2 sqrt2 pi rc))
// changes only the close-range velocities: the relaxed hover wake converges the same way and its
// geometry stays within the Landgrebe criterion above; the two cores' tip paths differ by less
// than the core radius (the blade passage at ~0.1 R is the only close encounter).
TEST_CASE("free_wake: the Scully core gives a converged hover wake close to the Vatistas one") {
  auto s = coarse();
  const auto vatistas = rk::free_wake::relax(s);
  s.core_law = rk::biot_savart::CoreLaw::scully;
  const auto scully = rk::free_wake::relax(s);
  REQUIRE(scully.converged);
  CHECK(scully.history.back() < 1e-10);
  const rk::wake::Landgrebe lg{s.ct, s.solidity, s.twist_deg, s.blades};
  const int rev = s.steps_per_rev;
  const double r1 = std::hypot(scully.tip[0][rev].x(), scully.tip[0][rev].y());
  CHECK(std::abs(r1 / lg.radius(2 * pi) - 1) < 0.03);
  double gap = 0.0;
  for (std::size_t k = 0; k < scully.tip[0].size(); ++k) gap = std::max(gap, (scully.tip[0][k] - vatistas.tip[0][k]).norm());
  CHECK(gap > 0.0);               // the law is really used
  CHECK(gap < s.core_radius);     // and changes only the close encounters
  WARN("Scully vs Vatistas core, hover 3 x 24: contraction at one revolution " << r1 << " (Landgrebe " << lg.radius(2 * pi)
                                                                               << "), largest tip-path difference " << gap << " R, "
                                                                               << scully.history.size() << " Newton iterations");
}

TEST_CASE("free_wake_hover analysis writes the geometry, history and plots") {
  rk::testing::Session session;
  auto out = session.run(R"(
[[analyses]]
type = "free_wake_hover"
free_turns = 1.0
steps_per_rev = 12
far_turns = 10.0
)");
  auto geo = rk::testing::read_csv(out / "free_wake_geometry.csv");
  CHECK(geo.rows.size() == 13);
  auto hist = rk::testing::read_csv(out / "free_wake_history.csv");
  CHECK(hist.number(hist.rows.size() - 1, "rms_residual") < 1e-10);
  CHECK(std::filesystem::exists(out / "tip_vortex_radius.svg"));
  CHECK(std::filesystem::exists(out / "tip_vortex_descent.svg"));
  auto inflow = rk::testing::read_csv(out / "free_wake_inflow.csv");
  CHECK(inflow.rows.size() == 20);
}

namespace {
// Coarse forward-flight case of the tests: 12 steps (30 deg), 1.5 free turns, 3 far turns.
rk::free_wake::Settings coarse_forward(double mu) {
  rk::free_wake::Settings s;
  s.mu = mu, s.steps_per_rev = 12, s.free_turns = 1.5, s.far_turns = 3.0, s.max_iterations = 40, s.threads = 2;
  return s;
}
}  // namespace

// The periodic forward-flight equations at mu = 0 are solved by the axisymmetric hover geometry
// (the blade-frame trapezoid rule is the same one): started from Landgrebe's geometry at every
// azimuth step, the periodic Newton converges to the hover solution at every step, to round-off
// (measured 5e-16 R; tolerance 1e-12 R, far above round-off, far below any discretisation
// effect).
TEST_CASE("free_wake: the forward-flight relaxation at mu = 0 reduces to the hover solution") {
  auto s = coarse_forward(0.0);
  s.far_turns = 10.0;
  const auto hover = rk::free_wake::relax_hover(s);
  const auto fwd = rk::free_wake::relax_forward(s);
  REQUIRE(hover.converged);
  REQUIRE(fwd.converged);
  REQUIRE(fwd.tip.size() == 12);
  double worst = 0.0;
  for (const auto& step : fwd.tip)
    for (std::size_t k = 0; k < step.size(); ++k) worst = std::max(worst, (step[k] - hover.tip[0][k]).norm());
  INFO("max distance between the periodic and the hover geometry " << worst << " R");
  CHECK(worst < 1e-12);
  CHECK(fwd.periodicity.back() < 1e-10);
}

// Thread count: every Jacobian column and every azimuth step is computed by the same code in the
// same order whatever the split, so one and two threads give the same geometry bit for bit (two
// Newton iterations from the helix at mu = 0.2).
TEST_CASE("free_wake: forward-flight results are bitwise independent of the thread count") {
  auto s = coarse_forward(0.2);
  s.max_iterations = 2;
  s.threads = 1;
  const auto one = rk::free_wake::relax_forward(s);
  s.threads = 2;
  const auto two = rk::free_wake::relax_forward(s);
  REQUIRE(one.history.size() == 3);
  CHECK(one.history == two.history);
  bool same = true;
  for (std::size_t i = 0; i < one.tip.size(); ++i) same = same && one.tip[i] == two.tip[i];
  CHECK(same);
  CHECK(one.interactions == two.interactions);
}

// Steady forward flight, mu = 0.2, CT = 0.006, two blades (the analysis, coarse): Newton (with
// Levenberg-Marquardt steps while far from the solution) converges to the periodic geometry,
// the residual closing the period with it.
// - Disk-average induced inflow (all azimuth steps, whole disk) against Glauert's momentum value
//   CT / (2 sqrt(mu^2 + lambda^2)) (Glauert, ARC R&M 1111, 1926; uniform_momentum): tolerance 10%
//   for the unloaded root cutout (-2.8% in hover for the rigid helix, prescribed_wake), two
//   discrete blades and the 30-degree steps.
// - Wake skew angle from the tip-vortex displacement one revolution after release against
//   momentum theory chi = atan(mu / lambda) (Leishman, Principles of Helicopter Aerodynamics,
//   2nd ed., ch. 2): tolerance 1.5 deg (measured 0.5 deg; the tip vortex is not the mean wake: it descends
//   with the local, not the mean, induced velocity).
TEST_CASE("free_wake_forward at mu = 0.2: convergence, periodicity, Glauert inflow and wake skew") {
  rk::testing::Session session;
  auto out = session.run(R"(
[[analyses]]
type = "free_wake_forward"
ct = 0.006
mu = 0.2
free_turns = 1.5
far_turns = 3.0
steps_per_rev = 12
threads = 2
)");
  auto hist = rk::testing::read_csv(out / "free_wake_forward_history.csv");
  const auto last = hist.rows.size() - 1;
  CHECK(hist.number(last, "rms_residual") < 1e-10);
  CHECK(hist.number(last, "periodicity_residual") < 1e-10);
  CHECK(hist.number(0, "rms_residual") > 1e-3);
  auto sum = rk::testing::read_csv(out / "free_wake_forward_summary.csv");
  const double ratio = sum.number(0, "mean_over_glauert"), chi = sum.number(0, "chi_wake_deg"), chi_m = sum.number(0, "chi_momentum_deg");
  INFO("disk-average inflow / Glauert " << ratio << ", wake skew " << chi << " deg, momentum " << chi_m << " deg");
  CHECK(std::abs(ratio - 1.0) < 0.1);
  CHECK(std::abs(chi - chi_m) < 1.5);
  auto geo = rk::testing::read_csv(out / "free_wake_forward_geometry.csv");
  CHECK(geo.rows.size() == 12 * 19);
  // Uniform loading reproduces the previous version's periodic wake (commit aef7ee9, same case:
  // blade-frame tip markers {step, k, x, y, z}) to 1e-12 R (measured 1.1e-16 R: the same
  // filaments; the vectorised sums' order can differ with the arrays' alignment).
  const double previous[6][5] = {{0, 1, 0.98181944785355302, -0.48117690582427775, -0.01944830590934167},
                                 {0, 9, 0.77942471817911008, 0.96944476288775905, 0.07227486661291406},
                                 {0, 18, 0.79899316472757942, 0.038334387597008385, 0.004446028356875853},
                                 {5, 1, 0.78725694412842684, -0.53947224216784784, 0.0018903560662215757},
                                 {5, 9, -0.85001380875040899, 0.52211523797460746, -0.033482494673656431},
                                 {5, 18, -2.4241088170592642, -1.3701510002424178, -0.13015149459293077}};
  for (const auto& p : previous) {
    const Eigen::Vector3d q = rk::free_wake::rotate(p[0] * pi / 6.0, Eigen::Vector3d(p[2], p[3], p[4]));
    const std::size_t row = static_cast<std::size_t>(p[0] * 19 + p[1]);
    CHECK(std::abs(geo.number(row, "x") - q.x()) < 1e-12);
    CHECK(std::abs(geo.number(row, "y") - q.y()) < 1e-12);
    CHECK(std::abs(geo.number(row, "z") - q.z()) < 1e-12);
  }
  for (const char* f : {"free_wake_forward_history.svg", "tip_vortex_side.svg", "tip_vortex_top.svg", "inflow_longitudinal.svg"})
    CHECK(std::filesystem::exists(out / f));
}

// The inflow model answers the relaxed wake's induced velocity at blade points: in hover the
// same at every azimuth and equal to the hover analysis' blade inflow; at azimuth steps exactly
// the step's value, between them a linear interpolation.
TEST_CASE("free_wake inflow model: blade-point inflow from the relaxed wake") {
  rk::inflow_test::Library lib(ROTORKIT_PLUGIN_FILE);
  auto m = lib.make<rk::Inflow>("inflow", "free_wake", {{"far_turns", 10.0}});
  rk::RotorCondition c;
  rk::RotorLoads l{0.006, 0.0, 0.0};
  auto s = coarse_forward(0.0);
  s.far_turns = 10.0;
  const auto hover = rk::free_wake::relax_hover(s);
  const auto segs = rk::free_wake::wake_at(s, hover, 0);
  for (double r : {0.3, 0.6, 0.9}) {
    const double ref = -rk::biot_savart::velocity(segs, {r, 0.0, 0.0}).z();
    CHECK(m->inflow_ratio(c, l, {}, r, 0.0) == Approx(ref).epsilon(1e-12));
    CHECK(m->inflow_ratio(c, l, {}, r, 2.1) == Approx(ref).epsilon(1e-12));
  }
  CHECK(m->inflow_ratio(c, {0.0, 0.0, 0.0}, {}, 0.5, 0.0) == 0.0);
  CHECK_THROWS_WITH(m->inflow_ratio(c, {-0.006, 0.0, 0.0}, {}, 0.5, 0.0), Catch::Contains("positive thrust"));
}

namespace {
// Hover with inboard trailers, coarse: 12 steps (30 deg), 2 free turns, 10 far turns, 6 panels,
// inboard trailers free over 90 deg.
rk::free_wake::Settings coarse_inboard(rk::free_wake::Loading loading) {
  rk::free_wake::Settings s;
  s.steps_per_rev = 12, s.free_turns = 2.0, s.far_turns = 10.0, s.threads = 2, s.loading = loading, s.panels = 6;
  s.inboard_free_deg = 90.0;
  return s;
}
}  // namespace

// A table of constant circulation on 6 panels has inboard trailers of zero strength (left out of
// the filaments; their free markers are passive tracers): the tip vortex must be the uniform
// loading's, to the Newton tolerance (both converge below 1e-15 R; tolerance 1e-10 R, the
// difference Jacobians differ). The zero-strength trailers move with the flow: the one next to
// the tip stays inside the tip vortex.
TEST_CASE("free_wake: constant tabulated circulation on panels reproduces the uniform loading") {
  auto s = coarse_inboard(rk::free_wake::Loading::table);
  s.table_r = {0.0, 1.0}, s.table_gamma = {1.0, 1.0};
  const auto tab = rk::free_wake::relax(s);
  const auto uni = rk::free_wake::relax(coarse_inboard(rk::free_wake::Loading::uniform));
  REQUIRE(tab.converged);
  REQUIRE(uni.converged);
  REQUIRE(tab.inboard[0].size() == 5);
  double worst = 0.0;
  for (std::size_t k = 0; k < uni.tip[0].size(); ++k) worst = std::max(worst, (tab.tip[0][k] - uni.tip[0][k]).norm());
  INFO("largest tip-marker difference " << worst << " R");
  CHECK(worst < 1e-10);
  const auto& outer = tab.inboard[0][4];
  CHECK(std::hypot(outer.back().x(), outer.back().y()) < std::hypot(tab.tip[0][3].x(), tab.tip[0][3].y()));
}

// Kelvin / Helmholtz on the lattice of one blade in forward flight (linear loading on 4 panels,
// first harmonics g1c = 0.2, g1s = 0.1, mu = 0.2, the starting geometry): the bound vortex
// carries Gamma(r, psi) of the distribution (to 1e-15); vortex lines do not end: at every
// lattice node the strengths in and out balance to round-off (1e-15 of Gamma_ref) except at the
// wake's ends (one per line: root, 3 inboard trailers, tip); at every age the inboard trailers
// carry the root-to-peak circulation change; over a revolution the shed strengths of each panel
// sum to zero (periodic loading; 1e-15) while one shed strength is of order 0.1 Gamma_ref.
TEST_CASE("free_wake: trailed and shed vortices conserve circulation (Kelvin, Helmholtz)") {
  rk::free_wake::Settings s;
  s.mu = 0.2, s.steps_per_rev = 12, s.free_turns = 1.0, s.far_turns = 1.0, s.loading = rk::free_wake::Loading::linear, s.panels = 4;
  s.gamma_1c = 0.2, s.gamma_1s = 0.1;
  const rk::free_wake::Wake w(s, false);
  REQUIRE(w.T == 3);
  const Eigen::VectorXd x = w.start();
  const double psi = 2 * w.d;
  rk::free_wake::Markers tip(w.n + 1);
  std::vector<rk::free_wake::Markers> in(w.T, rk::free_wake::Markers(w.m + 1));
  for (int k = 0; k <= w.n; ++k) tip[k] = rk::free_wake::rotate(psi, w.marker(x, 2, 0, k));
  for (int t = 0; t < w.T; ++t)
    for (int k = 0; k <= w.m; ++k) in[t][k] = rk::free_wake::rotate(psi, w.marker(x, 2, t + 1, k));
  rk::biot_savart::Segments seg;
  rk::free_wake::add_blade(s, w.sp, psi, tip, in, seg);
  const int T = w.T, n = w.n, K = n + static_cast<int>(std::ceil(s.far_turns * s.steps_per_rev)), N = s.steps_per_rev;
  REQUIRE(static_cast<int>(seg.size()) == (T + 1) + K + K + T * K + K * (T + 1));
  const double g = w.sp.gamma_ref;
  for (int j = 0; j <= T; ++j) {
    const double mid = 0.5 * (w.sp.r[j] + w.sp.r[j + 1]);
    CHECK(std::abs(seg.gamma[j] - rk::free_wake::bound_circulation(s, w.sp, mid, psi)) < 1e-15);
  }
  std::map<std::tuple<double, double, double>, double> net;
  for (std::size_t i = 0; i < seg.size(); ++i) {
    net[{seg.ax[i], seg.ay[i], seg.az[i]}] -= seg.gamma[i];
    net[{seg.bx[i], seg.by[i], seg.bz[i]}] += seg.gamma[i];
  }
  int open = 0;
  for (const auto& [node, sum] : net) open += std::abs(sum) > 1e-15 * g;
  CHECK(open == T + 2);
  const std::size_t trailers = static_cast<std::size_t>((T + 1) + 2 * K), shed = trailers + static_cast<std::size_t>(T * K);
  for (int k : {0, 5, 17}) {
    double sum = 0.0;
    for (int e = 0; e < T; ++e) sum += seg.gamma[trailers + static_cast<std::size_t>(e * K + k)];
    const double a = psi - k * w.d, root = rk::free_wake::bound_circulation(s, w.sp, s.root_cutout + 1e-9, a);
    const double peak = rk::free_wake::bound_circulation(s, w.sp, 1.0, a);
    CHECK(std::abs(sum - (root - peak)) < 1e-15);
  }
  for (int j = 0; j <= T; ++j) {
    double sum = 0.0, largest = 0.0;
    for (int k = 1; k <= N; ++k) {
      const double v = seg.gamma[shed + static_cast<std::size_t>((k - 1) * (T + 1) + j)];
      sum += v, largest = std::max(largest, std::abs(v));
    }
    CHECK(std::abs(sum) < 1e-15);
    CHECK(largest > 0.02 * g * w.sp.g[j]);
  }
}

// Hover with linear loading Gamma = Gamma_ref r on 6 panels (CT = 0.006, Gamma_ref from the
// Kutta-Joukowski thrust integral), against the uniform loading with the same discretisation:
// - the Kutta-Joukowski thrust of the discrete distribution is CT (to 1e-14);
// - the disk-average inflow is within 10% of momentum theory sqrt(CT/2) (Johnson, Rotorcraft
//   Aeromechanics, ch. 3; measured -5.6%; the unloaded root and the upwash outside the
//   contracted tip vortex lower it, -4.4% for uniform loading at this discretisation);
// - the inflow follows the loading: over the mid-span it grows outboard, lambda(0.7)/lambda(0.3)
//   above sqrt(0.7/0.3) = 1.53, the blade-element momentum ratio for Gamma ~ r (measured 2.4),
//   while the uniform loading's varies by less than 30% (measured 1.27);
// - the tip vortex, 1.4 times stronger than the uniform loading's, descends faster in the first
//   revolution, toward Landgrebe's (fitted to real, outboard-loaded blades): |z - z_L| smaller.
TEST_CASE("free_wake: hover with linear (Gamma ~ r) loading against uniform loading and Landgrebe") {
  const auto s = coarse_inboard(rk::free_wake::Loading::linear);
  const auto lin = rk::free_wake::relax(s);
  const auto su = coarse_inboard(rk::free_wake::Loading::uniform);
  const auto uni = rk::free_wake::relax(su);
  REQUIRE(lin.converged);
  REQUIRE(uni.converged);
  const auto sp = rk::free_wake::span(s);
  double ct = 0.0;
  const int fine = 6000;
  for (int i = 0; i < fine; ++i) {
    const double r = s.root_cutout + (1 - s.root_cutout) * (i + 0.5) / fine;
    ct += s.blades / pi * r * rk::free_wake::bound_circulation(s, sp, r, 0.0) * (1 - s.root_cutout) / fine;
  }
  CHECK(std::abs(ct / s.ct - 1) < 1e-10);
  const double lm = std::sqrt(s.ct / 2);
  const double avg = rk::free_wake::disk_average(s, lin);
  INFO("disk-average inflow " << avg << ", momentum " << lm);
  CHECK(std::abs(avg / lm - 1) < 0.1);
  auto ring = [&](const rk::free_wake::Settings& st, const rk::free_wake::Result& r, double radius) {
    const auto segs = rk::free_wake::filaments(st, r);
    double sum = 0.0;
    for (int m = 0; m < 36; ++m) {
      const double a = 2 * pi * (m + 0.5) / 36;
      sum -= rk::biot_savart::velocity(segs, {radius * std::cos(a), radius * std::sin(a), 0.0}).z();
    }
    return sum / 36;
  };
  const double lin_ratio = ring(s, lin, 0.7) / ring(s, lin, 0.3), uni_ratio = ring(su, uni, 0.7) / ring(su, uni, 0.3);
  INFO("lambda(0.7)/lambda(0.3): linear " << lin_ratio << ", uniform " << uni_ratio);
  CHECK(lin_ratio > std::sqrt(0.7 / 0.3));
  CHECK(std::abs(uni_ratio - 1) < 0.3);
  const rk::wake::Landgrebe lg{s.ct, s.solidity, s.twist_deg, s.blades};
  const double zl = lin.tip[0][12].z(), zu = uni.tip[0][12].z(), zL = lg.axial(2 * pi);
  INFO("tip vortex z one revolution old: linear " << zl << ", uniform " << zu << ", Landgrebe " << zL);
  CHECK(zl < zu);
  CHECK(std::abs(zl - zL) < std::abs(zu - zL));
}

// Transition remedy (continuation in the core radius, used by relax where Newton from the
// helix stalls: mu = 0.08 and 0.1 with 1.5 free turns, docs/validation/free_wake.md): on a
// case where Newton from the helix also converges (mu = 0.1, 12 steps, 1 free turn), the
// continuation from the doubled core down to the requested one lands on the same periodic
// wake (tolerance 1e-8 R: both residuals are below 1e-10 R and the Newton matrix is well
// conditioned there), through the core radii 0.1, 0.09, ..., 0.05.
TEST_CASE("free_wake: transition, the core-radius continuation finds the periodic wake Newton finds directly") {
  auto s = coarse_forward(0.1);
  s.free_turns = 1.0, s.far_turns = 2.0;
  const auto direct = rk::free_wake::relax_forward(s);
  const auto core = rk::free_wake::relax_forward_core_continued(s);
  REQUIRE(direct.converged);
  REQUIRE(core.converged);
  CHECK(core.cores.front() == Approx(0.1));
  CHECK(core.cores.back() == s.core_radius);
  CHECK(core.cores.size() == 6);
  double worst = 0.0;
  for (std::size_t i = 0; i < direct.tip.size(); ++i)
    for (std::size_t k = 0; k < direct.tip[i].size(); ++k) worst = std::max(worst, (direct.tip[i][k] - core.tip[i][k]).norm());
  INFO("largest marker distance " << worst << " R");
  CHECK(worst < 1e-8);
}

// Forward flight with the inboard and shed wake (the analysis, coarse: 12 steps, 1 free + 2 far
// turns; linear loading on 2 panels, one inboard trailer free over 30 deg; g1s = 0.2, so every
// step sheds): Newton converges to the periodic wake; the disk-average inflow is within 15% of
// Glauert (measured -9.2%: the unloaded root, the shorter wake than the uniform test's (-3.1%)
// and the load moved outboard, where the upwash outside the tip vortex weighs most) and the wake
// skew within 1.5 deg of momentum theory (measured +0.85 deg).
TEST_CASE("free_wake_forward with linear loading and a first-harmonic circulation converges") {
  rk::testing::Session session;
  auto out = session.run(R"(
[[analyses]]
type = "free_wake_forward"
ct = 0.006
mu = 0.2
free_turns = 1.0
far_turns = 2.0
steps_per_rev = 12
loading = "linear"
panels = 2
inboard_free_deg = 30.0
gamma_1s = 0.2
threads = 2
)");
  auto sum = rk::testing::read_csv(out / "free_wake_forward_summary.csv");
  CHECK(sum.number(0, "rms_residual") < 1e-10);
  CHECK(sum.number(0, "periodicity_residual") < 1e-10);
  const double ratio = sum.number(0, "mean_over_glauert"), chi = sum.number(0, "chi_wake_deg"), chi_m = sum.number(0, "chi_momentum_deg");
  INFO("disk-average inflow / Glauert " << ratio << ", wake skew " << chi << " deg, momentum " << chi_m << " deg");
  CHECK(std::abs(ratio - 1.0) < 0.15);
  CHECK(std::abs(chi - chi_m) < 1.5);
}

// Non-convergence is a SolverError naming the condition and where the residual is largest.
TEST_CASE("free_wake inflow model: non-convergence names the condition and the worst marker") {
  rk::inflow_test::Library lib(ROTORKIT_PLUGIN_FILE);
  auto m = lib.make<rk::Inflow>("inflow", "free_wake", {{"max_iterations", 1L}, {"far_turns", 2.0}, {"free_turns", 1.0}});
  rk::RotorCondition c;
  rk::RotorLoads l{0.006, 0.0, 0.0};
  CHECK_THROWS_WITH(m->inflow_ratio(c, l, {}, 0.5, 0.0), Catch::Contains("mu = 0") && Catch::Contains("tip vortex at blade azimuth"));
}

TEST_CASE("free_wake: bad input is refused with one sentence") {
  {
    auto s = coarse_forward(0.2);
    s.loading = rk::free_wake::Loading::table;
    s.table_r = {0.5, 0.4}, s.table_gamma = {1.0, 1.0};
    CHECK_THROWS_WITH(rk::free_wake::relax_forward(s), Catch::Contains("increase strictly"));
    s.table_r = {0.0, 1.0}, s.gamma_1c = 0.8, s.gamma_1s = 0.8;
    CHECK_THROWS_WITH(rk::free_wake::relax_forward(s), Catch::Contains("keeps its sign"));
  }
  auto s = coarse_forward(0.2);
  s.steps_per_rev = 13;
  CHECK_THROWS_WITH(rk::free_wake::relax_forward(s), Catch::Contains("multiple of the number of blades"));
  s = coarse_forward(0.2);
  CHECK_THROWS_WITH(rk::free_wake::relax_hover(s), Catch::Contains("mu = 0"));
}

TEST_CASE("free_wake passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

// Validation of the time integrators. References:
//   [HHT]  H. M. Hilber, T. J. R. Hughes, R. L. Taylor, "Improved numerical dissipation for time
//          integration algorithms in structural dynamics", Earthquake Eng. Struct. Dyn. 5 (1977) 283-292.
//   [H]    T. J. R. Hughes, "The Finite Element Method", Prentice-Hall 1987 / Dover 2000, ch. 9
//          (Newmark amplification matrix, period elongation of the trapezoidal rule, HHT-alpha).
//   [CH]   J. Chung, G. M. Hulbert, J. Appl. Mech. 60 (1993) 371-375 (generalized-alpha).
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/conformance.hpp>
#include <rotorkit/error.hpp>
#include <rotorkit/kernel/testing.hpp>

#include <rotorkit/kernel/integrator_conformance.hpp>

namespace {

using rk::testing::read_csv;
constexpr double pi = std::numbers::pi;

// Undamped (or damped) scalar oscillator m q'' + c q' + k q = f(t).
std::string oscillator(double m, double c, double k, const std::string& extra_elements, const std::string& analysis) {
  return fmt::format(R"(
[[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = {:.17g}
[[elements]]
type = "spring"
nodes = ["a"]
k = {:.17g}
[[elements]]
type = "damper"
nodes = ["a"]
c = {:.17g}
{}
[[analyses]]
{}
)",
                     m, k, c, extra_elements, analysis);
}

std::vector<double> column(const rk::testing::Csv& csv, const std::string& name) {
  std::vector<double> v;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) v.push_back(csv.number(i, name));
  return v;
}

// The HHT-alpha amplification matrix of [HHT] / [H] (eq. 9.3.x) for m a + k d = 0 in the
// variables (d, h v, h^2 a), built from the method's defining equations (alpha >= 0 here is
// Hilber's -alpha): d1 = d + h v + h^2 ((1/2 - beta) a + beta a1), v1 = v + h ((1 - gamma) a +
// gamma a1), a1 + (1 - alpha) w^2 d1 + alpha w^2 d = 0.
Eigen::Matrix3d hht_amplification(double wh, double alpha) {
  const double b = 0.25 * (1 + alpha) * (1 + alpha), g = 0.5 + alpha, W = wh * wh;
  Eigen::Matrix3d A;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    const double d = e[0], v = e[1], a = e[2];
    const double a1 = -W * (d + (1 - alpha) * (v + (0.5 - b) * a)) / (1 + (1 - alpha) * W * b);
    A.col(k) << d + v + (0.5 - b) * a + b * a1, v + (1 - g) * a + g * a1, a1;
  }
  return A;
}

}  // namespace

TEST_CASE("transient passes the conformance kit (declaration and examples)") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

TEST_CASE("solver conformance: order of accuracy, determinism, bit-exact restart (newmark, hht, generalized_alpha)") {
  rk::testing::Session s;
  for (std::string extra : {"method = \"newmark\"\n", "method = \"hht\"\nrho_infinity = 0.7\n",
                            "method = \"generalized_alpha\"\nrho_infinity = 0.3\n", "method = \"hht\"\nalpha = 0.1\nnewton = \"modified\"\n"}) {
    auto report = rk::conformance::check_integrator(s, "transient", extra);
    INFO(extra << report.text());
    CHECK(report.passed());
  }
}

TEST_CASE("Newmark average acceleration conserves the energy of a linear oscillator to round-off [H 9.3]") {
  rk::testing::Session s;
  const double m = 2.0, k = 50.0, w = std::sqrt(k / m);
  const double h = 0.3 / w;  // omega h = 0.3; conservation holds for any step
  auto out = s.run(oscillator(m, 0.0, k, "", fmt::format(R"(type = "transient"
method = "newmark"
time_step = {:.17g}
steps = 3000
set_dofs = ["a.q"]
set_q = [0.2]
set_qd = [1.0]
rates = true
plots = false)", h)));
  auto csv = read_csv(out / "time_history.csv");
  auto q = column(csv, "a.q"), v = column(csv, "a.q.rate");
  const double E0 = 0.5 * m * v[0] * v[0] + 0.5 * k * q[0] * q[0];
  double worst = 0;
  for (std::size_t i = 0; i < q.size(); ++i) worst = std::max(worst, std::abs(0.5 * m * v[i] * v[i] + 0.5 * k * q[i] * q[i] - E0) / E0);
  INFO("max relative energy change over 3000 steps: " << worst);
  // Round-off: each step adds a few ulps (Newton converges to round-off on a linear problem).
  CHECK(worst < 1e-12);
}

TEST_CASE("Newmark average acceleration: period elongation 2 atan(w h / 2) per step [H 9.3]") {
  rk::testing::Session s;
  const double m = 1.0, k = 4 * pi * pi, w = 2 * pi;
  for (double wh : {0.1, 1.0, 10.0}) {
    auto out = s.run(oscillator(m, 0.0, k, "", fmt::format(R"(type = "transient"
method = "newmark"
time_step = {:.17g}
steps = 50
set_dofs = ["a.q"]
set_q = [1.0]
rates = true
plots = false)", wh / w)));
    auto csv = read_csv(out / "time_history.csv");
    auto q = column(csv, "a.q"), v = column(csv, "a.q.rate");
    // The discrete motion is a rotation of (q, v / w) by w_bar h per step.
    double worst = 0;
    const double exact = 2 * std::atan(wh / 2);
    for (std::size_t i = 0; i + 1 < q.size(); ++i) {
      const double x0 = q[i], y0 = v[i] / w, x1 = q[i + 1], y1 = v[i + 1] / w;
      const double angle = -std::atan2(x0 * y1 - y0 * x1, x0 * x1 + y0 * y1);
      worst = std::max(worst, std::abs(angle - exact));
    }
    const double elongation = wh / exact - 1;
    INFO("omega h = " << wh << ": period elongation " << elongation << ", worst phase-per-step error " << worst);
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("HHT-alpha: one step equals the analytic amplification matrix and the free-vibration decay its spectral radius [HHT]") {
  rk::testing::Session s;
  const double m = 1.0, k = 4 * pi * pi, w = 2 * pi;
  const double rho_inf = 0.8, alpha = (1 - rho_inf) / (1 + rho_inf);
  for (double wh : {0.1, 1.0, 10.0}) {
    const double h = wh / w;
    const std::string analysis = fmt::format(R"(type = "transient"
method = "hht"
rho_infinity = {}
time_step = {:.17g}
rates = true
plots = false
tolerance = 1e-13
increment_tolerance = 1e-13
)", rho_inf, h);
    // (a) Columns of the amplification matrix: one step from unit states in (d, h v, h^2 a).
    Eigen::Matrix3d A;
    for (int c = 0; c < 3; ++c) {
      const double d = c == 0, v = (c == 1) / h, a = (c == 2) / (h * h);
      {
        std::ofstream f(s.folder() / "unit_state.csv");
        f << fmt::format("dof,q,qd,qdd\n@time,0,1,0\na.q,{:a},{:a},{:a}\n", d, v, a);
      }
      auto out = s.run(oscillator(m, 0.0, k, "", analysis + "steps = 1\ninitial_state = \"unit_state.csv\"\n"), fmt::format("unit{}", c));
      auto csv = read_csv(out / "time_history.csv");
      A.col(c) << csv.number(1, "a.q"), h * csv.number(1, "a.q.rate"), h * h * csv.number(1, "a.q.accel");
    }
    const Eigen::Matrix3d Aref = hht_amplification(wh, alpha);
    INFO("omega h = " << wh << "\nmeasured A =\n" << A << "\nanalytic A =\n" << Aref);
    CHECK((A - Aref).cwiseAbs().maxCoeff() < 1e-10 * Aref.cwiseAbs().maxCoeff());
    Eigen::Vector3cd lam = Aref.eigenvalues();
    // Principal pair: the complex pair (largest modulus); the third root is the spurious one.
    std::sort(lam.data(), lam.data() + 3, [](auto x, auto y) { return std::abs(x) > std::abs(y); });
    const double rho = std::abs(lam[0]), spurious = std::abs(lam[2]);
    REQUIRE(std::abs(lam[0].imag()) > 0);
    REQUIRE(spurious < rho);
    // (b) Free vibration: once the spurious root has died out, q_n obeys q_{n+1} = p q_n - r q_{n-1}
    // with r = rho^2 (the principal roots' modulus squared).
    const long start = static_cast<long>(std::ceil(std::log(1e-14) / std::log(spurious / rho))) + 2;
    auto out = s.run(oscillator(m, 0.0, k, "", analysis + fmt::format("steps = {}\nset_dofs = [\"a.q\"]\nset_q = [1.0]\n", start + 4)),
                     fmt::format("free{}", static_cast<int>(wh * 10)));
    auto q = column(read_csv(out / "time_history.csv"), "a.q");
    const std::size_t n = start;
    Eigen::Matrix2d G;
    G << q[n], -q[n - 1], q[n + 1], -q[n];
    const Eigen::Vector2d pr = G.colPivHouseholderQr().solve(Eigen::Vector2d(q[n + 1], q[n + 2]));
    const double rho_measured = std::sqrt(pr[1]);
    const double wbar_h = std::arg(lam[0]);
    const double per_cycle = std::pow(rho_measured, 2 * pi / std::abs(wbar_h));
    INFO("omega h = " << wh << ": spectral radius analytic " << rho << ", measured " << rho_measured << "; amplitude ratio per cycle "
                      << per_cycle << " (analytic " << std::pow(rho, 2 * pi / std::abs(wbar_h)) << ")");
    CHECK(std::abs(rho_measured - rho) < 1e-8);
  }
  // rho_infinity itself: the spectral radius as omega h -> infinity is (1 - alpha)/(1 + alpha) [HHT].
  Eigen::Vector3cd lam = hht_amplification(1e7, alpha).eigenvalues();
  double r = 0;
  for (auto l : lam) r = std::max(r, std::abs(l));
  CHECK(std::abs(r - rho_inf) < 1e-6);
}

TEST_CASE("second-order convergence of the error vs step size (Newmark and HHT-alpha)") {
  rk::testing::Session s;
  for (std::string method : {"method = \"newmark\"", "method = \"hht\"\nalpha = 0.1"}) {
    double e[3];
    for (int i = 0; i < 3; ++i) {
      const long n = 50L << i;
      auto out = s.run(oscillator(1.0, 0.0, 4 * pi * pi, "", fmt::format("type = \"transient\"\n{}\ntime_step = {:.17g}\nsteps = {}\nset_dofs = [\"a.q\"]\nset_q = [1.0]\nplots = false", method, 2.0 / n, n)));
      auto csv = read_csv(out / "time_history.csv");
      e[i] = 0;  // max over the trajectory: at a peak of cos the phase error is hidden (error ~ h^4 there)
      for (std::size_t r = 0; r < csv.rows.size(); ++r) e[i] = std::max(e[i], std::abs(csv.number(r, "a.q") - std::cos(2 * pi * csv.number(r, "time"))));
    }
    const double p1 = std::log2(e[0] / e[1]), p2 = std::log2(e[1] / e[2]);
    INFO(method << ": errors " << e[0] << ", " << e[1] << ", " << e[2] << "; observed orders " << p1 << ", " << p2);
    // Asymptotic range (omega h <= 0.25): the leading error term dominates to ~2 %.
    CHECK(std::abs(p1 - 2) < 0.05);
    CHECK(std::abs(p2 - 2) < 0.05);
  }
}

TEST_CASE("large-amplitude pendulum: period 4 sqrt(L/g) K(sin(theta0/2)) at 90 and 170 degrees within 0.01 %") {
  rk::testing::Session s;
  const double L = 1.2, g = 9.80665;
  for (double deg : {90.0, 170.0}) {
    const double th0 = deg * pi / 180;
    const double T = 4 * std::sqrt(L / g) * std::comp_ellint_1(std::sin(th0 / 2));
    const long N = 4000;  // steps per period: (w0 h)^2 / 12 < 1e-6 even at 170 deg
    auto out = s.run(fmt::format(R"(
[[nodes]]
name = "pivot"
kind = "scalar"
[[elements]]
type = "pendulum"
node = "pivot"
mass = 3.0
length = {}
g = {}
[[analyses]]
type = "transient"
method = "newmark"
time_step = {:.17g}
steps = {}
set_dofs = ["pivot.q"]
set_q = [{:.17g}]
rates = true
plots = false
tolerance = 1e-12
increment_tolerance = 1e-12
)", L, g, T / N, N + N / 10, th0), fmt::format("pendulum{}", static_cast<int>(deg)));
    auto csv = read_csv(out / "time_history.csv");
    auto t = column(csv, "time"), q = column(csv, "pivot.q"), v = column(csv, "pivot.q.rate");
    // Zero crossings of theta, located by cubic Hermite interpolation on (q, q') in the step.
    std::vector<double> crossings;
    for (std::size_t i = 0; i + 1 < q.size(); ++i) {
      if ((q[i] > 0) == (q[i + 1] > 0)) continue;
      const double h = t[i + 1] - t[i];
      auto H = [&](double s) {
        const double s2 = s * s, s3 = s2 * s;
        return (2 * s3 - 3 * s2 + 1) * q[i] + (s3 - 2 * s2 + s) * h * v[i] + (-2 * s3 + 3 * s2) * q[i + 1] + (s3 - s2) * h * v[i + 1];
      };
      double a = 0, b = 1;
      for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (a + b);
        ((H(a) > 0) == (H(m) > 0) ? a : b) = m;
      }
      crossings.push_back(t[i] + 0.5 * (a + b) * h);
    }
    REQUIRE(crossings.size() >= 2);
    const double T_measured = 2 * (crossings[1] - crossings[0]);
    INFO(deg << " deg: period " << T_measured << " s, exact " << T << " s, relative error " << (T_measured - T) / T);
    CHECK(std::abs(T_measured - T) / T < 1e-4);
  }
}

TEST_CASE("periodic steady state of a forced damped oscillator equals the frequency response; harmonics.csv") {
  rk::testing::Session s;
  const double m = 1.5, wn = 2 * pi, k = m * wn * wn, zeta = 0.1, c = 2 * zeta * wn * m, F0 = 10.0, W = 1.3 * wn;
  const std::string force = fmt::format(R"(
[[elements]]
type = "load_history"
node = "a"
shape = "harmonic"
amplitude = {}
omega = {:.17g}
)", F0, W);
  auto out = s.run(oscillator(m, c, k, force, fmt::format(R"(type = "periodic"
method = "newmark"
period = {:.17g}
steps_per_period = 400
periodicity_tolerance = 1e-10
harmonics = 3
plots = false
)", 2 * pi / W)));
  const double X = F0 / std::hypot(k - m * W * W, c * W), phi = std::atan2(c * W, k - m * W * W);
  auto h = read_csv(out / "harmonics.csv");
  double amp = 0, phase = 0, a2 = 0;
  for (std::size_t i = 0; i < h.rows.size(); ++i) {
    if (h.number(i, "harmonic") == 1) amp = h.number(i, "amplitude"), phase = h.number(i, "phase_deg");
    if (h.number(i, "harmonic") == 2) a2 = h.number(i, "amplitude");
  }
  auto conv = read_csv(out / "periodic_convergence.csv");
  INFO("amplitude " << amp << " vs " << X << " (relative " << (amp - X) / X << "); phase " << phase << " deg vs " << -phi * 180 / pi
                    << " deg; periods " << conv.rows.size() << ", last change " << conv.number(conv.rows.size() - 1, "change"));
  // Newmark's discretisation error at W h = 2 pi / 400: (W h)^2 / 12 ~ 2e-5 in frequency, amplified
  // near resonance by ~ 1/(1 - (W/wn)^2) ~ 1.5: 1e-4 relative amplitude and 0.01 deg leave margin.
  CHECK(std::abs(amp - X) / X < 1e-4);
  CHECK(std::abs(phase + phi * 180 / pi) < 0.01);
  CHECK(a2 < 1e-8 * X);  // a linear system responds at the forcing frequency only
  CHECK(conv.number(conv.rows.size() - 1, "change") <= 1e-10);
}

TEST_CASE("periodic vibration.csv: the N/rev acceleration of an airframe node equals the forced response's (N Omega)^2 X") {
  // A fuselage mass on a vertical spring and damper, forced at 4 per period (a 4-bladed rotor's
  // 4P): steady acceleration amplitude (4 W)^2 F0 / |k - m (4 W)^2 + i c 4 W|, nothing at 1-3P nor
  // along x, y. Newmark at 4 W h = 2 pi / 200 (800 steps per period): (4 W h)^2 / 12 ~ 8e-5 in
  // frequency, which moves the response (dynamic amplification 1.33, the acceleration ~ f^2) by a
  // few 1e-4 (measured 2.2e-4 here, 8.8e-4 at 400 steps): 1e-3 relative amplitude.
  rk::testing::Session s;
  const double W = 2 * pi * 4.0, f = 4 * W, m = 800.0, wn = 2 * f, k = m * wn * wn, c = 2 * 0.05 * wn * m, F0 = 2000.0;
  const std::string model = fmt::format(R"(
[[nodes]]
name = "cg"
[[nodes]]
name = "pivot"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "cg"
mass = {m}
[[elements]]
type = "spring"
nodes = ["cg"]
direction = [0.0, 0.0, 1.0]
k = {k:.17g}
[[elements]]
type = "damper"
nodes = ["cg"]
direction = [0.0, 0.0, 1.0]
c = {c:.17g}
[[elements]]
type = "spring"
nodes = ["pivot"]
k = 1.0
[[constraints]]
type = "fix"
node = "cg"
dofs = ["ux", "uy", "rx", "ry", "rz"]
[[elements]]
type = "load_history"
node = "cg"
dof = "uz"
shape = "harmonic"
amplitude = {F0}
omega = {f:.17g}
[[analyses]]
type = "periodic"
method = "newmark"
period = {T:.17g}
steps_per_period = 800
periodicity_tolerance = 1e-10
harmonics = 6
vibration_nodes = ["cg"]
)", fmt::arg("m", m), fmt::arg("k", k), fmt::arg("c", c), fmt::arg("F0", F0), fmt::arg("f", f), fmt::arg("T", 2 * pi / W));
  const auto v = read_csv(s.run(model, "vibration") / "vibration.csv");
  const double want = f * f * F0 / std::hypot(k - m * f * f, c * f);
  REQUIRE(v.rows.size() == 3 * 6);
  for (std::size_t i = 0; i < v.rows.size(); ++i) {
    const double amp = v.number(i, "amplitude_m_per_s2");
    INFO(v.text(i, "direction") << " " << v.number(i, "harmonic") << "P: " << amp << " m/s^2 (theory 4P z " << want << ")");
    CHECK(v.text(i, "node") == "cg");
    if (v.text(i, "direction") == "z" && v.number(i, "harmonic") == 4) {
      WARN("vibration 4P z: " << amp << " m/s^2, theory " << want << " (relative " << (amp - want) / want << ")");
      CHECK(std::abs(amp - want) <= 1e-3 * want);
      CHECK(std::abs(v.number(i, "amplitude_g") - amp / 9.80665) <= 1e-12 * amp);
    } else {
      CHECK(amp <= 1e-8 * want);
    }
  }
  // Only six-DOF nodes of the fixed frame: one sentence otherwise.
  std::string bad = model;
  const std::string named = "vibration_nodes = [\"cg\"]";
  bad.replace(bad.find(named), named.size(), "vibration_nodes = [\"pivot\"]");
  CHECK_THROWS_WITH(s.run(bad, "vibration_bad"), Catch::Contains("vibration_nodes: 'pivot' is a scalar node; name six-DOF nodes of the fixed frame"));
}

TEST_CASE("transient response to a step input: undamped oscillator x = F/k (1 - cos w t)") {
  rk::testing::Session s;
  const double m = 1.0, k = 100.0, w = 10.0, F = 5.0;
  auto out = s.run(oscillator(m, 0.0, k, R"(
[[elements]]
type = "load_history"
node = "a"
shape = "step"
amplitude = 5.0
start_time = 0.0
)", "type = \"transient\"\nmethod = \"newmark\"\ntime_step = 0.001\nend_time = 2.0\nplots = true"));
  auto csv = read_csv(out / "time_history.csv");
  double worst = 0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) worst = std::max(worst, std::abs(csv.number(i, "a.q") - F / k * (1 - std::cos(w * csv.number(i, "time")))));
  INFO("max error " << worst << " of F/k = " << F / k);
  // Phase error after w t = 20 rad: 20 (w h)^2 / 12 = 1.7e-4 rad -> 1.7e-4 F/k.
  CHECK(worst < 3e-4 * F / k);
  CHECK(csv.rows.size() == 2001);
  CHECK(std::filesystem::exists(out / "time_a.q.svg"));
}

TEST_CASE("the time after n steps is t0 + n h to a few ulp (no running sum), also across a restart") {
  // h = 1 ms is not a binary fraction: a running sum t += h drifts (1.6e-13 s after 2500 steps,
  // measured); t0 + n h is within one rounding of n h and of the decimal value (measured: 0 ulp).
  rk::testing::Session s;
  const std::string model = oscillator(1.0, 0.5, 40.0, "", "type = \"transient\"\ntime_step = 0.001\nsteps = 2500\nset_dofs = [\"a.q\"]\nset_q = [0.01]\nplots = false");
  auto csv = read_csv(s.run(model) / "time_history.csv");
  REQUIRE(csv.rows.size() == 2501);
  auto ulps = [](double a, double b) { return std::abs(a - b) / (std::nextafter(std::abs(b), 1e300) - std::abs(b)); };
  double worst = 0, sum = 0, sum_drift = 0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    worst = std::max(worst, ulps(csv.number(i, "time"), static_cast<double>(i) * 0.001));
    if (i) sum += 0.001, sum_drift = std::max(sum_drift, std::abs(sum - static_cast<double>(i) * 0.001));
  }
  WARN("time column: worst " << worst << " ulp from i h; a running sum would be off by " << sum_drift << " s");
  CHECK(worst <= 2);
  CHECK(ulps(csv.number(2500, "time"), 2.5) <= 2);
  // A run restarted from its final state continues the same clock: 2500 more steps end at 5 s.
  std::filesystem::copy_file(s.run(model, "first") / "final_state.csv", s.folder() / "first_state.csv");
  auto rest = read_csv(s.run(oscillator(1.0, 0.5, 40.0, "", "type = \"transient\"\ntime_step = 0.001\nsteps = 2500\ninitial_state = \"first_state.csv\"\nplots = false"), "rest") /
                       "time_history.csv");
  CHECK(ulps(rest.number(2500, "time"), 5.0) <= 2);
}

TEST_CASE("fixed step as an azimuth increment: 5 deg steps, ten revolutions") {
  rk::testing::Session s;
  // Azimuth steps and revolutions of the model's rotor subsystem (an empty one here) at its omega.
  const std::string rotor = "[[subsystems]]\nname = \"rotor\"\nkind = \"rotor\"\nomega = 27.0\n";
  auto out = s.run(oscillator(1.0, 0.5, 40.0, rotor, "type = \"transient\"\nazimuth_step_deg = 5.0\nrevolutions = 10\nset_dofs = [\"a.q\"]\nset_q = [0.01]\nplots = false"));
  auto st = read_csv(out / "transient_stats.csv");
  CHECK(st.number(0, "steps") == 720);
  auto csv = read_csv(out / "time_history.csv");
  CHECK(csv.number(csv.rows.size() - 1, "time") == Approx(10 * 2 * pi / 27.0).epsilon(1e-12));
}

TEST_CASE("a step that fails is retried with halved steps; a step that keeps failing names the time, DOF and element") {
  rk::testing::Session s;
  const std::string pend = R"(
[[nodes]]
name = "pivot"
kind = "scalar"
[[elements]]
type = "pendulum"
name = "arm"
node = "pivot"
mass = 1.0
length = 1.0
[[analyses]]
type = "transient"
plots = false
set_dofs = ["pivot.q"]
set_q = [3.0]
)";
  // Newton from the constant-acceleration predictor needs more than 2 corrections for a 0.4 s
  // step near the inverted position, but converges on the halves: retries, same answer as small steps.
  auto out = s.run(pend + "time_step = 0.4\nsteps = 5\nmax_iterations = 2\nmax_retries = 6\n", "retry");
  auto st = read_csv(out / "transient_stats.csv");
  INFO("retries " << st.number(0, "retries") << ", substeps " << st.number(0, "substeps"));
  CHECK(st.number(0, "retries") > 0);
  CHECK(st.number(0, "substeps") > 5);
  try {
    s.run(pend + "time_step = 0.5\nsteps = 4\nmax_iterations = 1\nmax_retries = 1\n", "fail");
    FAIL("no error");
  } catch (const rk::Error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("t = 0 s") != std::string::npos);
    CHECK(msg.find("pivot.q") != std::string::npos);
    CHECK(msg.find("pendulum 'arm'") != std::string::npos);
    CHECK(e.code() == rk::ExitCode::solver_error);
  }
}

TEST_CASE("bad input gives one clear sentence") {
  rk::testing::Session s;
  auto err = [&](const std::string& analysis) {
    try {
      s.run(oscillator(1, 0, 1, "", "type = \"transient\"\n" + analysis));
    } catch (const rk::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(err("time_step = 0.1\nazimuth_step_deg = 5\nsteps = 3"), Catch::Contains("exactly one of time_step and azimuth_step_deg"));
  // Azimuth steps and revolutions need a rotor subsystem (its omega); the old rotor_speed is refused.
  CHECK_THAT(err("azimuth_step_deg = 5\nsteps = 3"), Catch::Contains("azimuth_step_deg needs a rotor subsystem"));
  CHECK_THAT(err("time_step = 0.1\nrevolutions = 3"), Catch::Contains("revolutions needs a rotor subsystem"));
  CHECK_THAT(err("time_step = 0.1\nsteps = 3\nrotor = \"rotor\""), Catch::Contains("rotor is for azimuth_step_deg and revolutions"));
  CHECK_THAT(err("azimuth_step_deg = 5\nsteps = 3\nrotor_speed = 27.0"),
             Catch::Contains(".toml:22:") && Catch::Contains("'rotor_speed' is no longer a parameter: the rotor speed now comes from the rotor subsystem's omega"));
  CHECK_THAT(err("time_step = 0.1"), Catch::Contains("exactly one of steps, end_time and revolutions"));
  CHECK_THAT(err("time_step = 0.1\nsteps = 2\noutputs = [\"a.x\"]"), Catch::Contains("did you mean 'a.q'"));
  CHECK_THAT(err("time_step = 0.1\nsteps = 2\nmethod = \"hht\"\nrho_infinity = 0.3"), Catch::Contains("generalized_alpha"));
  // initial_state is an rk::file_path: a missing file is refused when the model is read, at its line.
  CHECK_THAT(err("time_step = 0.1\nsteps = 2\ninitial_state = \"missing.csv\""),
             Catch::Contains("'initial_state' names the file 'missing.csv', which does not exist (looked for "));
  // A step count beyond any run is said as such, not as an end before the start (issue 18:
  // end_time = 1e308, time_step = 1e-320).
  CHECK_THAT(err("time_step = 0.005\nend_time = 1e308"),
             Catch::Contains("a time step of 0.005 s from the start time 0 s to end_time 1e+308 s is too many steps to count, more than the 1e+10"));
  CHECK_THAT(err("time_step = 1e-320\nend_time = 12.0"),
             Catch::Contains("a time step of 1e-320 s from the start time 0 s to end_time 12 s is too many steps to count, more than the 1e+10 a run may take"));
  CHECK_THAT(err("time_step = 1e-6\nend_time = 1e5"),
             Catch::Contains("a time step of 1e-06 s from the start time 0 s to end_time 100000 s is 1e+11 steps, more than the 1e+10 a run may take"));
  CHECK_THAT(err("time_step = 0.1\nend_time = 0.01"), Catch::Contains("end_time 0.01 s is not after the start time 0 s by a step (0.1 s)"));
  // Issue 18 (run4_unclear_noloc_411): an end far before the start is not "too many steps".
  CHECK_THAT(err("time_step = 0.002\nend_time = -1e308"),
             Catch::Contains("end_time -1e+308 s is not after the start time 0 s") && !Catch::Contains("too many steps"));
  CHECK_THAT(err("time_step = 0.1\nsteps = 100000000000"), Catch::Contains("steps = 100000000000 is more than the 1e+10 steps a run may take"));
}

TEST_CASE("the examples transient_pendulum and transient_forced_oscillator run and meet their references") {
  rk::testing::Session s;
  const std::filesystem::path ex = std::filesystem::path(ROTORKIT_SOURCE_DIR) / ".." / ".." / ".." / "examples";
  auto text = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  {
    auto out = s.run(text(ex / "transient_pendulum" / "pendulum.toml"), "pendulum_example");
    auto csv = read_csv(out / "time_history.csv");
    // Released at rest from 170 deg: the next turning point (theta' = 0, theta < 0) is at T/2.
    const double T = 4 * std::sqrt(1.2 / 9.80665) * std::comp_ellint_1(std::sin(85.0 * pi / 180));
    double t_turn = 0;
    for (std::size_t i = 1; i < csv.rows.size(); ++i)
      if (csv.number(i - 1, "pivot.q.rate") < 0 && csv.number(i, "pivot.q.rate") >= 0) {
        t_turn = csv.number(i, "time");
        break;
      }
    INFO("first turning point " << t_turn << " s, T/2 = " << T / 2);
    CHECK(std::abs(t_turn - T / 2) < 0.002 + 1e-3 * T);  // one output step (0.002 s) plus the HHT phase error
    CHECK(std::filesystem::exists(out / "time_pivot.q.svg"));
  }
  {
    auto out = s.run(text(ex / "transient_forced_oscillator" / "forced_oscillator.toml"), "forced_example");
    auto h = read_csv(out / "harmonics.csv");
    const double m = 1.5, k = 59.21762640653615, c = 1.8849555921538759, W = 8.168140899333462;
    const double X = 10.0 / std::hypot(k - m * W * W, c * W);
    CHECK(h.number(1, "amplitude") == Approx(X).epsilon(1e-4));  // Newmark error at 400 steps per period ~ 2e-5
  }
}

// First-order DOFs follow the first-order generalized-alpha (Jansen, Whiting & Hulbert 2000):
// q1 = q0 + h ((1 - g1) v0 + g1 v1) with the residual c v_m + k q_m = 0 at
// v_m = (1 - am1) v1 + am1 v0, q_m = (1 - af) q1 + af q0; g1 = 1/(1 + rho_inf), am1 = 1/2 + af - g1
// (newmark: g1 = 1/2, am1 = af = 0, the trapezoidal rule q_n = ((1 - z/2)/(1 + z/2))^n, z = k h / c).
// Eliminating v1 gives the one-step map of (q, v), written out here from those relations.
TEST_CASE("first-order DOF (spring and damper, no mass): the first-order generalized-alpha recurrence, trapezoidal at rho_inf = 1") {
  rk::testing::Session s;
  const double c = 2.0, k = 5.0, h = 0.05, z = k * h / c;
  struct Case {
    std::string text;
    double af, g1;
  };
  const double rho = 0.6;
  const std::vector<Case> cases = {{"method = \"newmark\"", 0.0, 0.5},
                                   {"method = \"hht\"\nrho_infinity = 0.6", (1 - rho) / (1 + rho), 1 / (1 + rho)},
                                   {"method = \"generalized_alpha\"\nrho_infinity = 0.6", rho / (1 + rho), 1 / (1 + rho)}};
  for (const Case& cs : cases) {
    const double am1 = 0.5 + cs.af - cs.g1, a = c * (1 - am1) / (cs.g1 * h), den = a + k * (1 - cs.af);
    Eigen::Matrix2d A;
    A(0, 0) = (a - k * cs.af) / den;
    A(0, 1) = (c * (1 - am1) * (1 - cs.g1) / cs.g1 - c * am1) / den;
    A(1, 0) = (A(0, 0) - 1) / (cs.g1 * h);
    A(1, 1) = (A(0, 1) - h * (1 - cs.g1)) / (cs.g1 * h);
    auto out = s.run(R"(
[[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "spring"
nodes = ["a"]
k = 5.0
[[elements]]
type = "damper"
nodes = ["a"]
c = 2.0
[[analyses]]
type = "transient"
time_step = 0.05
steps = 60
set_dofs = ["a.q"]
set_q = [1.0]
plots = false
)" + cs.text);
    auto csv = read_csv(out / "time_history.csv");
    Eigen::Vector2d x(1.0, -k / c);  // the consistent start: c q' + k q = 0
    double worst = 0, worst_exact = 0, worst_trapezoid = 0;
    for (std::size_t i = 0; i < csv.rows.size(); ++i) {
      const double q = csv.number(i, "a.q");
      worst = std::max(worst, std::abs(q - x[0]));
      worst_exact = std::max(worst_exact, std::abs(q - std::exp(-k / c * csv.number(i, "time"))));
      worst_trapezoid = std::max(worst_trapezoid, std::abs(q - std::pow((1 - z / 2) / (1 + z / 2), static_cast<double>(i))));
      x = A * x;
    }
    INFO(cs.text << ": vs the recurrence " << worst << ", vs exp(-k t / c) " << worst_exact << ", vs the trapezoidal rule " << worst_trapezoid);
    CHECK(worst < 1e-12);       // the scheme exactly (round-off)
    CHECK(worst_exact < 2e-3);  // second order: z^3/12 per step accumulated, ~1.3e-3 at most
    if (cs.g1 == 0.5) CHECK(worst_trapezoid < 1e-12);
    // Numerical damping of a stiff first-order mode: the step map's spectral radius as k h / c
    // grows without bound is rho_inf (1 for the trapezoidal rule, whose rate mode never decays).
    const double c_stiff = c * 1e-9, a_s = c_stiff * (1 - am1) / (cs.g1 * h), den_s = a_s + k * (1 - cs.af);
    Eigen::Matrix2d S;
    S(0, 0) = (a_s - k * cs.af) / den_s;
    S(0, 1) = (c_stiff * (1 - am1) * (1 - cs.g1) / cs.g1 - c_stiff * am1) / den_s;
    S(1, 0) = (S(0, 0) - 1) / (cs.g1 * h);
    S(1, 1) = (S(0, 1) - h * (1 - cs.g1)) / (cs.g1 * h);
    const double radius = S.eigenvalues().cwiseAbs().maxCoeff();
    INFO("spectral radius at k h / c = " << k * h / c_stiff << ": " << radius);
    CHECK(radius == Approx(cs.g1 == 0.5 ? 1.0 : rho).margin(1e-6));
  }
}

// A balanced rotor at rest: examples/ground_resonance (four rigid lag-hinged blades on a hub tied
// to the mast by multipliers, no loads) from the zero state. Its residual there is round-off of
// the blades' cancelling centrifugal pulls (~5e-14 N against S Omega^2 = 2000 N), so Newton's
// corrections are round-off of a zero state; measured against |q| = 0 alone they never counted as
// converged (the first step failed after 4 halvings). Against the model's smallest DOF length the
// step converges and the rotor stays at rest to round-off (|q| <= 1e-12; measured ~6e-17).
TEST_CASE("transient: a balanced rotor started at rest stays at rest (round-off residual of an exact equilibrium)") {
  std::ifstream in(std::filesystem::path(ROTORKIT_SOURCE_DIR) / "../../../examples/ground_resonance/ground_resonance.toml");
  REQUIRE(in);
  const std::string example((std::istreambuf_iterator<char>(in)), {});
  const std::string model = example.substr(0, example.find("[[analyses]]")) +
                            "[[analyses]]\ntype = \"transient\"\ntime_step = 0.01\nend_time = 0.1\n";
  rk::testing::Session session;
  std::filesystem::path out;
  REQUIRE_NOTHROW(out = session.run(model, "balanced"));
  const auto h = rk::testing::read_csv(out / "time_history.csv");
  REQUIRE(h.rows.size() == 11);
  double worst = 0.0;
  for (std::size_t r = 0; r < h.rows.size(); ++r)
    for (std::size_t c = 1; c < h.columns.size(); ++c) worst = std::max(worst, std::abs(h.number(r, h.columns[c])));
  CHECK(worst <= 1e-12);
  WARN("balanced rotor at rest: largest |q| over 10 steps " << worst);
}

// The periodic analysis at an exact equilibrium: the two-bladed rotor of
// examples/two_bladed_ground_resonance at 15.7 rad/s (below its unstable band), unforced, from
// rest. Its motion is round-off (~1e-17), which changes by O(1) of itself every period, so a test
// relative to the state alone never passed (20 periods, "did not become periodic"); measured
// against round-off of the smallest DOF length it is periodic after the first period.
TEST_CASE("periodic: an unforced balanced rotor at rest is periodic at once (round-off motion of an exact equilibrium)") {
  std::ifstream in(std::filesystem::path(ROTORKIT_SOURCE_DIR) / "../../../examples/two_bladed_ground_resonance/two_bladed_290rpm.toml");
  REQUIRE(in);
  std::string model((std::istreambuf_iterator<char>(in)), {});
  model = model.substr(0, model.find("[[analyses]]")) +
          "[[analyses]]\ntype = \"periodic\"\nsteps_per_period = 36\nmax_periods = 20\n";  // one revolution of the rotor
  const std::string key = "omega = 30.36872898470133";
  for (std::size_t at; (at = model.find(key)) != std::string::npos;) model.replace(at, key.size(), "omega = 15.7");
  rk::testing::Session session;
  std::filesystem::path out;
  REQUIRE_NOTHROW(out = session.run(model, "balanced_periodic"));
  CHECK(rk::testing::read_csv(out / "periodic_convergence.csv").rows.size() <= 2);
  const auto h = rk::testing::read_csv(out / "periodic_response.csv");
  double worst = 0.0;
  for (std::size_t r = 0; r < h.rows.size(); ++r)
    for (std::size_t c = 1; c < h.columns.size(); ++c) worst = std::max(worst, std::abs(h.number(r, h.columns[c])));
  CHECK(worst <= 1e-12);
}

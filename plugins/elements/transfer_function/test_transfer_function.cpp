// Validation of transfer_function against the analytic transfer function
//     G(s) = gain (b2 s^2 + b1 s + b0) / (a2 s^2 + a1 s + a0)
// (e.g. Franklin, Powell & Emami-Naeini, "Feedback Control of Dynamic Systems", ch. 3: step
// response by partial fractions, frequency response G(i w)), for second-, first- and zeroth-order
// denominators in both forms; closed-loop poles against the roots of the characteristic
// polynomial; a governor root locus over a [sweep] of the gain; the refusals.
#include <fmt/format.h>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <map>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/input.hpp>
#include <rotorkit/kernel/model.hpp>
#include <rotorkit/kernel/testing.hpp>

namespace {

using cd = std::complex<double>;
using rk::testing::read_csv;

struct Tf {
  double gain = 1, b2 = 0, b1 = 0, b0 = 1, a2 = 0, a1 = 0, a0 = 1;
  cd num(cd s) const { return gain * (b2 * s * s + b1 * s + b0); }
  cd den(cd s) const { return a2 * s * s + a1 * s + a0; }
  cd operator()(cd s) const { return num(s) / den(s); }
  // Roots of the denominator (distinct in the cases below).
  std::vector<cd> poles() const {
    if (a2 != 0) {
      const cd d = std::sqrt(cd(a1 * a1 - 4 * a2 * a0));
      return {(-a1 + d) / (2 * a2), (-a1 - d) / (2 * a2)};
    }
    if (a1 != 0) return {cd(-a0 / a1)};
    return {};
  }
  std::string toml() const { return fmt::format("gain = {}\nb2 = {}\nb1 = {}\nb0 = {}\na2 = {}\na1 = {}\na0 = {}\n", gain, b2, b1, b0, a2, a1, a0); }
};

// Inverse Laplace transform of G(s) W(s) by residues at simple poles, W = 1/s (step response of
// G) or 1/(s (s + kappa)) (G's output force driving the first-order target q' + kappa q = F).
double step(const Tf& g, double t, double kappa = -1) {
  cd y = 0;
  auto W = [&](cd s) { return kappa < 0 ? 1.0 / s : 1.0 / (s * (s + kappa)); };
  for (cd r : g.poles()) y += g.num(r) / (2 * g.a2 * r + g.a1) * W(r) * std::exp(r * t);  // Res of N/D at a root r: N(r)/D'(r)
  if (kappa < 0) {
    y += g(0.0);
  } else {
    y += g(0.0) / kappa;
    y += g(-kappa) / (-kappa) * std::exp(-kappa * t);
  }
  return y.real();
}

// The transfer function alone: input = the command, driven by control "cmd"; output y (form
// dof), or the force on a target t with t' + kappa t = F (form force, step) or t = F (frequency).
std::string single(const Tf& g, const std::string& form, const std::string& target, const std::string& analysis) {
  return fmt::format(R"(
[[nodes]]
name = "y"
kind = "scalar"
[[elements]]
type = "transfer_function"
name = "g"
form = "{}"
output_node = "y"
{}{}
[[controls]]
name = "cmd"
value = 0.0
drives = ["g.command"]
gains = [1.0]
{}
)",
                     form, g.toml(), target, analysis);
}

constexpr double kappa = 1.5;
const std::string first_order_target = "[[elements]]\ntype = \"damper\"\nnodes = [\"y\"]\nc = 1.0\n[[elements]]\ntype = \"spring\"\nnodes = [\"y\"]\nk = 1.5\n";
const std::string algebraic_target = "[[elements]]\ntype = \"spring\"\nnodes = [\"y\"]\nk = 1.0\n";

// The cases: second order with only b0 (one second-order equation), with zeros and a direct
// term, first order without and with a direct term (lead-lag), zeroth order (a gain).
const std::map<std::string, Tf> cases = {
    {"2nd order, b0 only", {2.0, 0, 0, 3.0, 0.5, 0.4, 8.0}},
    {"2nd order, zero", {1.0, 0, 2.0, 3.0, 1.0, 0.6, 4.0}},
    {"2nd order, direct term", {0.5, 1.5, 2.0, 3.0, 2.0, 1.0, 5.0}},
    {"1st order", {1.0, 0, 0, 4.0, 0, 0.25, 1.0}},
    {"1st order, lead-lag", {2.0, 0, 0.5, 1.0, 0, 0.1, 1.0}},
    {"0th order", {1.0, 0, 0, 3.0, 0, 0, 2.0}},
};

int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// Closed-loop poles from an eigen analysis (modes.csv: one of each conjugate pair) against the
// roots (imaginary part >= 0) of the polynomial p (highest power first), leaving out s = 0.
double pole_error(const rk::testing::Csv& modes, const std::vector<std::size_t>& rows, const std::vector<double>& p) {
  const int n = static_cast<int>(p.size()) - 1;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) companion(0, k) = -p[static_cast<std::size_t>(k) + 1] / p[0];
  for (int k = 1; k < n; ++k) companion(k, k - 1) = 1.0;
  const Eigen::VectorXcd roots = companion.eigenvalues();
  std::vector<cd> eig;
  for (std::size_t r : rows) {
    const cd l(modes.number(r, "sigma_per_s"), modes.number(r, "omega_rad_per_s"));
    if (std::abs(l) > 1e-7) eig.push_back(l);
  }
  int expected = 0;
  double worst = 0;
  for (int k = 0; k < n; ++k) {
    const cd r = roots[k];
    if (r.imag() < -1e-9 * std::abs(r) || std::abs(r) < 1e-7) continue;
    ++expected;
    double best = 1e300;
    for (cd l : eig) best = std::min(best, std::abs(l - cd(r.real(), std::abs(r.imag()))) / std::abs(r));
    worst = std::max(worst, best);
  }
  CHECK(static_cast<int>(eig.size()) == expected);
  return worst;
}

}  // namespace

TEST_CASE("transfer_function passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

TEST_CASE("frequency response equals G(i w) to 1e-12 for 2nd-, 1st- and 0th-order denominators, both forms") {
  rk::testing::Session s;
  double worst = 0;
  for (const auto& [name, g] : cases)
    for (const std::string form : {"dof", "force"}) {
      // H(i w) = -(K + i w C - w^2 M)^-1 R_u, R_u = dR/d(command) (the residual at rest with command = 1).
      const std::string text = single(g, form, form == "force" ? algebraic_target : "", "") + "\n[[analyses]]\ntype = \"static\"\n";
      rk::ModelInput in = rk::read_model_text(text, "frequency", ".", s.registry, s.loader);
      std::vector<double> one = {1.0};
      rk::AssembledModel model(in, s.registry, &one);
      rk::SystemState st;
      st.resize(model.size());
      Eigen::VectorXd R;
      rk::SystemJacobians J;
      model.jacobians(st, R, J);
      const Eigen::MatrixXd K(J.K), C(J.C), M(J.M);
      const int y = static_cast<int>(std::find(model.dof_labels().begin(), model.dof_labels().end(), "y.q") - model.dof_labels().begin());
      for (double w : {0.0, 0.3, 1.0, 2.0, 2.83, 7.0, 50.0}) {
        const Eigen::MatrixXcd A = K.cast<cd>() + cd(0, w) * C.cast<cd>() - w * w * M.cast<cd>();
        const Eigen::VectorXcd x = A.fullPivLu().solve(-R.cast<cd>());
        const cd expect = g(cd(0, w));
        const double err = std::abs(x[y] - expect) / std::abs(expect);
        INFO(name << " form " << form << " w " << w << ": " << x[y] << " vs " << expect);
        CHECK(err <= 1e-12);
        worst = std::max(worst, err);
      }
    }
  WARN(fmt::format("frequency response: worst relative error {:.2e}", worst));
}

TEST_CASE("step response equals the partial-fraction inverse of G(s)/s to 1e-8 (linear_transient, exact steps)") {
  rk::testing::Session s;
  double worst = 0;
  for (const auto& [name, g] : cases)
    for (const std::string form : {"dof", "force"}) {
      // A DOF-form output with a direct term is algebraic (y = x + D u): linear_transient takes no
      // algebraic DOFs, so those are integrated by `transient` (exact for the 0th order only).
      const bool algebraic = form == "dof" && (g.b2 != 0 || (g.poles().size() < 2 && g.b1 != 0) || g.poles().empty());
      if (algebraic && !g.poles().empty()) continue;
      const std::string analysis =
          algebraic ? "[[analyses]]\ntype = \"transient\"\ntime_step = 0.02\nend_time = 4.0\n"
                    : "[[analyses]]\ntype = \"linear_transient\"\ntime_step = 0.02\nduration = 4.0\ninputs = [\"cmd\"]\nshapes = [\"step\"]\n"
                      "amplitudes = [1.0]\nstart_times = [0.0]\ndurations = [1.0]\n";
      std::string text = single(g, form, form == "force" ? first_order_target : "", analysis);
      if (algebraic) text.replace(text.find("value = 0.0"), 11, "value = 1.0");
      auto out = s.run(text, "step");
      auto h = read_csv(out / (algebraic ? "time_history.csv" : "linear_time_history.csv"));
      double scale = 0, err = 0;
      for (std::size_t r = 1; r < h.rows.size(); ++r) {
        const double t = h.number(r, "time"), expect = step(g, t, form == "force" ? kappa : -1);
        scale = std::max(scale, std::abs(expect));
        err = std::max(err, std::abs(h.number(r, "y.q") - expect));
      }
      INFO(name << " form " << form);
      CHECK(err <= 1e-8 * scale);
      worst = std::max(worst, err / scale);
    }
  WARN(fmt::format("step response: worst relative error {:.2e}", worst));
}

// Plant m x'' + c x' + k x = F; sensor z = x / (tau s + 1) (form dof, output z.q); controller
// F = -Kc (b1 s + b0) / (a2 s^2 + a1 s + a0) z (form force on x). Closed loop:
//     (m s^2 + c s + k)(tau s + 1)(a2 s^2 + a1 s + a0) + Kc (b1 s + b0) = 0.
TEST_CASE("closed-loop poles equal the roots of the characteristic polynomial to 1e-8") {
  const double m = 2.0, c = 0.4, k = 50.0, tau = 0.05, Kc = 30.0, b1 = 0.2, b0 = 1.0, a2 = 0.01, a1 = 0.3, a0 = 1.0;
  rk::testing::Session s;
  auto out = s.run(fmt::format(R"(
[[nodes]]
name = "x"
kind = "scalar"
[[nodes]]
name = "z"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "x"
mass = {m}
[[elements]]
type = "damper"
nodes = ["x"]
c = {c}
[[elements]]
type = "spring"
nodes = ["x"]
k = {k}
[[elements]]
type = "transfer_function"
name = "sensor"
input_node = "x"
output_node = "z"
a1 = {tau}
[[elements]]
type = "transfer_function"
name = "controller"
form = "force"
input_node = "z"
output_node = "x"
gain = {mKc}
b1 = {b1}
b0 = {b0}
a2 = {a2}
a1 = {a1}
a0 = {a0}
[[analyses]]
type = "eigen"
damped = true
)",
                               fmt::arg("m", m), fmt::arg("c", c), fmt::arg("k", k), fmt::arg("tau", tau), fmt::arg("mKc", -Kc),
                               fmt::arg("b1", b1), fmt::arg("b0", b0), fmt::arg("a2", a2), fmt::arg("a1", a1), fmt::arg("a0", a0)));
  auto modes = read_csv(out / "modes.csv");
  // The polynomial written out: (m s^2 + c s + k)(tau s + 1) = m tau s^3 + (m + c tau) s^2 + (c + k tau) s + k, times a(s).
  const double p3[4] = {m * tau, m + c * tau, c + k * tau, k}, a[3] = {a2, a1, a0};
  std::vector<double> p(6, 0.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) p[static_cast<std::size_t>(i + j)] += p3[i] * a[j];
  p[4] += Kc * b1, p[5] += Kc * b0;
  std::vector<std::size_t> rows(modes.rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = r;
  const double err = pole_error(modes, rows, p);
  WARN(fmt::format("closed-loop poles: worst relative error {:.2e}", err));
  CHECK(err <= 1e-8);
}

// Reduced engine-rotor model: rotor J_r and engine J_e on a shaft spring k, engine damping c_e;
// governor th = -K_g / (tau_g s + 1) Omega_r (form dof, from the rotor speed), torque generator
// Q = K_q / (tau_e s + 1) th (form force on the engine). With theta_r free,
//     s [ (tau_e s + 1)(tau_g s + 1)(J_r J_e s^3 + J_r c_e s^2 + (J_r + J_e) k s + c_e k) + k K_q K_g ] = 0.
// The root locus over K_g is one [sweep] of governor.gain.
TEST_CASE("governor root locus over a gain sweep equals the polynomial roots to 1e-8") {
  const double Jr = 50.0, Je = 1.0, k = 2000.0, ce = 0.5, tg = 0.1, te = 0.3, Kq = 1.0;
  const std::vector<double> gains = {0.0, 50.0, 200.0, 800.0, 3000.0};
  rk::testing::Session s;
  auto out = s.run(fmt::format(R"(
[[nodes]]
name = "rotor"
kind = "scalar"
[[nodes]]
name = "engine"
kind = "scalar"
[[nodes]]
name = "throttle"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "rotor"
mass = {Jr}
[[elements]]
type = "rigid_body_mass"
node = "engine"
mass = {Je}
[[elements]]
type = "spring"
nodes = ["engine", "rotor"]
k = {k}
[[elements]]
type = "damper"
name = "engine_damper"
nodes = ["engine"]
c = {ce}
[[elements]]
type = "transfer_function"
name = "governor"
input_node = "rotor"
input_rate = true
output_node = "throttle"
b0 = -1.0
a1 = {tg}
[[elements]]
type = "transfer_function"
name = "torque"
form = "force"
input_node = "throttle"
output_node = "engine"
b0 = {Kq}
a1 = {te}
[[analyses]]
type = "eigen"
damped = true
[sweep]
parameter = "governor.gain"
values = [{gains}]
)",
                               fmt::arg("Jr", Jr), fmt::arg("Je", Je), fmt::arg("k", k), fmt::arg("ce", ce), fmt::arg("tg", tg),
                               fmt::arg("te", te), fmt::arg("Kq", Kq), fmt::arg("gains", fmt::join(gains, ", "))),
                   "governor");
  auto t = read_csv(out / "sweep_modes.csv");
  double worst = 0;
  for (double Kg : gains) {
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < t.rows.size(); ++r)
      if (t.number(r, "param") == Kg) rows.push_back(r);
    // (tau_e s + 1)(tau_g s + 1) = te tg s^2 + (te + tg) s + 1, times the cubic, plus k Kq Kg.
    const double q[3] = {te * tg, te + tg, 1.0}, cubic[4] = {Jr * Je, Jr * ce, (Jr + Je) * k, ce * k};
    std::vector<double> p(6, 0.0);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) p[static_cast<std::size_t>(i + j)] += q[i] * cubic[j];
    p[5] += k * Kq * Kg;
    INFO("K_g = " << Kg);
    worst = std::max(worst, pole_error(t, rows, p));
  }
  WARN(fmt::format("governor root locus: worst relative error {:.2e}", worst));
  CHECK(worst <= 1e-8);
  CHECK(std::filesystem::exists(out / "root_locus.svg"));
}

TEST_CASE("a zero denominator, an improper transfer function and an algebraic loop are refused with file:line") {
  rk::testing::Session s;
  const std::string zero = single({1.0, 0, 0, 1.0, 0, 0, 0.0}, "dof", "", "[[analyses]]\ntype = \"static\"\n");
  CHECK_THROWS_WITH(s.run(zero, "zero"), Catch::Contains(fmt::format("zero.toml:{}", line_of(zero, "[[elements]]"))) &&
                                             Catch::Contains("the denominator a2 s^2 + a1 s + a0 is zero"));
  const std::string improper = single({1.0, 0, 1.0, 1.0, 0, 0, 1.0}, "dof", "", "[[analyses]]\ntype = \"static\"\n");
  CHECK_THROWS_WITH(s.run(improper, "improper"), Catch::Contains(fmt::format("improper.toml:{}", line_of(improper, "[[elements]]"))) &&
                                                     Catch::Contains("improper (numerator of order 1 over a denominator of order 0)"));
  // Two gains feeding each other: y1 = 0.5 y2, y2 = 0.3 y1 + command; a lag on either breaks the loop.
  const std::string loop = R"(
[[nodes]]
name = "y1"
kind = "scalar"
[[nodes]]
name = "y2"
kind = "scalar"
[[elements]]
type = "transfer_function"
name = "g1"
input_node = "y2"
output_node = "y1"
b0 = 0.5
[[elements]]
type = "transfer_function"
name = "g2"
input_node = "y1"
output_node = "y2"
command = 1.0
b0 = 0.3
[[analyses]]
type = "static"
)";
  CHECK_THROWS_WITH(s.run(loop, "loop"),
                    Catch::Contains(fmt::format("loop.toml:{}", line_of(loop, "[[elements]]"))) &&
                        Catch::Contains("feedback with no dynamics (an algebraic loop): y1.q <- y2.q <- y1.q, each arrow a direct term of") &&
                        Catch::Contains("element 'g2' (transfer_function) at ") &&
                        Catch::Contains(fmt::format("loop.toml:{}:1; give one of them dynamics", line_of(loop, "name = \"g2\"") - 2)));
  CHECK_NOTHROW(s.run(std::string(loop).replace(loop.find("b0 = 0.3"), 8, "b0 = 0.3\na1 = 0.1"), "lag"));
}

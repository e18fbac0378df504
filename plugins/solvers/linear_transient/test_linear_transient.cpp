// Validation of the linearised transient response against the closed-form responses of a
// damped single-DOF oscillator m x'' + c x' + k x = f(t) (e.g. Meirovitch, "Elements of
// Vibration Analysis", 2nd ed., 1986, sec. 4.4-4.5: step and ramp responses; a doublet and a
// tabulated ramp-and-hold are superpositions of them).
#include <fmt/format.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/testing.hpp>

namespace {

using rk::testing::read_csv;
constexpr double m = 2.0, c = 1.2, k = 80.0;

// Unit-step and unit-slope-ramp responses of m x'' + c x' + k x = f from rest.
double step_response(double t) {
  if (t <= 0) return 0.0;
  const double wn = std::sqrt(k / m), z = c / (2 * std::sqrt(k * m)), wd = wn * std::sqrt(1 - z * z);
  return (1 - std::exp(-z * wn * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t))) / k;
}
double ramp_response(double t) {
  if (t <= 0) return 0.0;
  const double wn = std::sqrt(k / m), z = c / (2 * std::sqrt(k * m)), wd = wn * std::sqrt(1 - z * z);
  return (t - 2 * z / wn + std::exp(-z * wn * t) * (2 * z / wn * std::cos(wd * t) - (1 - 2 * z * z) / wd * std::sin(wd * t))) / k;
}

std::string oscillator(const std::string& analysis) {
  return fmt::format(R"(
[[nodes]]
name = "x"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "x"
mass = {}
[[elements]]
type = "damper"
nodes = ["x"]
c = {}
[[elements]]
type = "spring"
nodes = ["x"]
k = {}
[[analyses]]
type = "linear_transient"
time_step = 0.01
duration = 3.0
{}
)",
                     m, c, k, analysis);
}

}  // namespace

TEST_CASE("linear_transient passes the conformance kit (declaration)") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

TEST_CASE("step, doublet and table inputs reproduce the closed-form oscillator responses to round-off") {
  rk::testing::Session s;
  const double F = 5.0, t0 = 0.2, T = 0.6;
  auto out = s.run(oscillator(fmt::format(R"(inputs = ["x.q", "x.q", "x.q"]
shapes = ["step", "doublet", "table"]
amplitudes = [{}, {}, 2.0]
start_times = [{}, {}, 0.0]
durations = [1.0, {}, 1.0]
table = [[0.0, 0.0], [0.5, 0.0], [1.0, 1.5], [10.0, 1.5]]
rates = true
)",
                                          F, 2 * F, t0, t0 + 0.3, T)));
  auto h = read_csv(out / "linear_time_history.csv");
  REQUIRE(h.rows.size() == 301);
  double worst = 0.0;
  for (std::size_t r = 0; r < h.rows.size(); ++r) {
    const double t = h.number(r, "time");
    const double td = t - (t0 + 0.3);
    const double exact = F * step_response(t - t0) + 2 * F * (step_response(td) - 2 * step_response(td - T / 2) + step_response(td - T)) +
                         2.0 * 3.0 * (ramp_response(t - 0.5) - ramp_response(t - 1.0));  // g rises 1.5 over 0.5 s: slope 3
    worst = std::max(worst, std::abs(h.number(r, "x.q") - exact));
  }
  // Exact discretisation (breakpoints on the grid): round-off of the matrix exponential only,
  // relative to the response scale F/k ~ 0.06.
  CHECK(worst < 1e-12);
  WARN("worst error vs closed form: " << worst);
  // The input channels are written: the doublet's negative half at t = 0.5 + 0.3 + 0.1.
  CHECK(h.number(90, "input1.x.q") == F);
  CHECK(h.number(90, "input2.x.q") == -2 * F);
}

TEST_CASE("linear_transient rejects inconsistent inputs with one sentence") {
  rk::testing::Session s;
  REQUIRE_THROWS_WITH(s.run(oscillator("inputs = [\"x.q\"]\nshapes = [\"step\", \"step\"]\namplitudes = [1.0]\n")),
                      Catch::Contains("one shape per input"));
  REQUIRE_THROWS_WITH(s.run(oscillator("inputs = [\"y.q\"]\nshapes = [\"step\"]\namplitudes = [1.0]\n")),
                      Catch::Contains("not a free DOF"));
}

TEST_CASE("a control input (a prescribed actuator displacement) gives the closed-form base-excitation response") {
  // The spring k runs from x to an actuator node whose displacement u the control `command`
  // prescribes: m x'' + c x' + k x = k u. A step of u by A is a force step k A; a doublet of the
  // force on x.q beside it superposes.
  rk::testing::Session s;
  const double A = 0.02, F = 3.0;
  auto out = s.run(fmt::format(R"(
[[nodes]]
name = "act"
kind = "scalar"
[[nodes]]
name = "x"
kind = "scalar"
[[constraints]]
type = "fix"
name = "actuator"
node = "act"
values = [0.0]
[[elements]]
type = "rigid_body_mass"
node = "x"
mass = {}
[[elements]]
type = "damper"
nodes = ["x"]
c = {}
[[elements]]
type = "spring"
nodes = ["act", "x"]
k = {}
[[controls]]
name = "command"
unit = "m"
drives = ["actuator.values[0]"]
[[analyses]]
type = "linear_transient"
time_step = 0.01
duration = 3.0
inputs = ["command", "x.q"]
shapes = ["step", "doublet"]
amplitudes = [{}, {}]
start_times = [0.1, 0.5]
durations = [1.0, 0.4]
)",
                               m, c, k, A, F));
  auto h = read_csv(out / "linear_time_history.csv");
  double worst = 0.0;
  for (std::size_t r = 0; r < h.rows.size(); ++r) {
    const double t = h.number(r, "time"), td = t - 0.5;
    const double exact =
        k * A * step_response(t - 0.1) + F * (step_response(td) - 2 * step_response(td - 0.2) + step_response(td - 0.4));
    worst = std::max(worst, std::abs(h.number(r, "x.q") - exact));
  }
  // Exact discretisation, and dR/du = -k by central differences of a residual linear in u
  // (round-off eps k |u| / h): the error stays at round-off of the response scale A ~ 0.02.
  CHECK(worst < 1e-12);
  WARN("control step + force doublet: worst error vs closed form " << worst);
  CHECK(h.number(50, "input1.command") == A);
  REQUIRE_THROWS_WITH(s.run(oscillator("inputs = [\"collective\"]\nshapes = [\"step\"]\namplitudes = [1.0]\n")),
                      Catch::Contains("not a free DOF") && Catch::Contains("the model has no [[controls]]"));
}

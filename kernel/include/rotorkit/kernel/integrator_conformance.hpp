#pragma once
// Solver conformance checks for any time-integration analysis plugin, part of the conformance kit
// (header only; include <rotorkit/kernel/integrator_conformance.hpp> from a Catch2 test of your plugin). The analysis must accept
// the parameters time_step, steps, set_dofs, set_q, rates, plots, initial_state and
// initial_acceleration as the "transient" analysis does, and write time_history.csv (columns
// time, <dof>, ...) and final_state.csv (the restart file).
//
//   auto report = rk::conformance::check_integrator(session, "transient", "method = \"hht\"\nrho_infinity = 0.8\n");
//   INFO(report.text()); REQUIRE(report.passed());
//
// Checks: observed order of accuracy on a linear oscillator (exact solution cos(omega t));
// determinism (two runs agree bit for bit); restart from a saved state mid-run reproduces the
// uninterrupted run bit for bit, on a nonlinear pendulum (needs the "pendulum" element plugin).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/testing.hpp>

namespace rk::conformance {

inline std::string oscillator_model(const std::string& analysis, const std::string& extra, double h, long steps) {
  // m = 1 kg, k = (2 pi)^2 N/m: omega = 2 pi rad/s, q(0) = 1, q'(0) = 0 -> q = cos(2 pi t).
  return fmt::format(R"(
[[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = 1.0
[[elements]]
type = "spring"
nodes = ["a"]
k = {:.17g}
[[analyses]]
type = "{}"
time_step = {:.17g}
steps = {}
set_dofs = ["a.q"]
set_q = [1.0]
plots = false
{}
)",
                     4 * std::numbers::pi * std::numbers::pi, analysis, h, steps, extra);
}

inline std::string pendulum_model(const std::string& analysis, const std::string& extra, long steps, const std::string& start) {
  return fmt::format(R"(
[[nodes]]
name = "pivot"
kind = "scalar"
[[elements]]
type = "pendulum"
name = "arm"
node = "pivot"
mass = 1.5
length = 0.8
[[analyses]]
type = "{}"
time_step = 0.01
steps = {}
plots = false
rates = true
{}
{}
)",
                     analysis, steps, start, extra);
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline rk::conformance::Report check_integrator(rk::testing::Session& session, const std::string& analysis, const std::string& extra) {
  rk::conformance::Report report;
  const std::string model = fmt::format("analysis '{}'", analysis);
  auto add = [&](const std::string& name, bool ok, const std::string& detail = "") { report.checks.push_back({model, name, ok, detail}); };
  // Observed order: error at t = 1 s for h = 1/40, 1/80, 1/160 (omega h = 0.157 .. 0.039, well in
  // the asymptotic range). A second-order method gives log2(e1/e2) = 2 +- a few percent.
  double e[3];
  for (int k = 0; k < 3; ++k) {
    const long n = 40L << k;
    auto out = session.run(oscillator_model(analysis, extra, 1.0 / n, n), fmt::format("order{}", k));
    auto csv = rk::testing::read_csv(out / "time_history.csv");
    e[k] = 0;  // max over the trajectory (at a single time the phase error can hide, e.g. at a peak)
    for (std::size_t i = 0; i < csv.rows.size(); ++i)
      e[k] = std::max(e[k], std::abs(csv.number(i, "a.q") - std::cos(2 * std::numbers::pi * csv.number(i, "time"))));
  }
  const double p1 = std::log2(e[0] / e[1]), p2 = std::log2(e[1] / e[2]);
  add("observed order of accuracy 2 +- 0.1 on a linear oscillator", std::abs(p1 - 2) < 0.1 && std::abs(p2 - 2) < 0.1,
        fmt::format("errors {:.3e}, {:.3e}, {:.3e}: orders {:.4f}, {:.4f}", e[0], e[1], e[2], p1, p2));
  // Determinism and restart, on the nonlinear pendulum from 2.5 rad.
  const std::string from = "set_dofs = [\"pivot.q\"]\nset_q = [2.5]\n";
  auto a = session.run(pendulum_model(analysis, extra, 200, from), "whole");
  auto a2 = session.run(pendulum_model(analysis, extra, 200, from), "whole_again");
  add("deterministic: two runs agree bit for bit", slurp(a / "time_history.csv") == slurp(a2 / "time_history.csv") &&
                                                         slurp(a / "final_state.csv") == slurp(a2 / "final_state.csv"));
  auto half = session.run(pendulum_model(analysis, extra, 100, from), "first_half");
  std::filesystem::copy_file(half / "final_state.csv", session.folder() / "half_state.csv", std::filesystem::copy_options::overwrite_existing);
  auto rest = session.run(pendulum_model(analysis, extra, 100, "initial_state = \"half_state.csv\"\n"), "second_half");
  const bool same_end = slurp(a / "final_state.csv") == slurp(rest / "final_state.csv");
  auto whole = rk::testing::read_csv(a / "time_history.csv");
  auto second = rk::testing::read_csv(rest / "time_history.csv");
  bool same_rows = second.rows.size() == 101 && whole.rows.size() == 201;
  for (std::size_t i = 0; same_rows && i < second.rows.size(); ++i) same_rows = second.rows[i] == whole.rows[100 + i];
  add("restart from a saved state reproduces the uninterrupted run bit for bit", same_end && same_rows,
        same_end ? (same_rows ? "" : "time histories differ") : "final states differ");
  return report;
}

}  // namespace rk::conformance

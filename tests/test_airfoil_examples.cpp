// Regression tests of the section-driver cases in examples/airfoil: each case is run through the
// command line program (`rotorkit airfoil CASE.toml -o DIR`) and every channel of every model's
// table is compared with the stored reference (examples/airfoil/reference/CASE/MODEL.csv, every
// few rows of the run, the row index in the first column) by a normalised max-norm
//   max_i |y_i - y_ref,i| / max(max_i |y_ref,i|, 1e-3)  <=  1e-6.
// The tolerance: the runs are deterministic, so differences come only from compilers, flags and
// libm (round-off ~1e-15, amplified by the integration over a few thousand steps to ~1e-12); 1e-6
// is far above that and far below any change of a model (those move channels by 1e-3 or more).
// ROTORKIT_UPDATE_REFERENCE=1 rewrites the references instead (review the diff before committing).
//
// The OpenFAST UnsteadyAero comparison (ua_redfreq, UA2) is also computed here: Rotorkit's
// leishman_beddoes and linear_unsteady against OpenFAST's published output, with the differences
// documented in docs/validation/aero.md, and the plots written for it.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>
#include <rotorkit/plot.hpp>

namespace fs = std::filesystem;

namespace {

const fs::path examples = fs::path(ROTORKIT_SOURCE_DIR) / "examples" / "airfoil";

using Folder = rk::testing::TempFolder;

// Run a case; returns the output folder (inside `f`).
fs::path run_case(const std::string& name, Folder& f) {
  const fs::path out = f.path / "out";
  const auto r = rk::testing::run_command(ROTORKIT_CLI, fmt::format("airfoil \"{}\" -o \"{}\"", (examples / (name + ".toml")).string(), out.string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  return out;
}

int stride_of(const std::string& name) { return name == "theodorsen_pitch" ? 5 : 10; }

void regression(const std::string& name) {
  Folder f("rotorkit-airfoil");
  const fs::path run = run_case(name, f);
  // Every stride-th row, all channels numeric, scale at least 1e-3.
  const auto report = rk::testing::compare_to_reference(run, examples / "reference" / name, {1e-3, static_cast<std::size_t>(stride_of(name)), {}});
  if (report.updated) {
    WARN("reference of " << name << " rewritten");
    return;
  }
  for (const auto& t : report.tables) {
    INFO(name << "/" << t.table << ": worst channel " << t.channel << ", normalised max difference " << t.error);
    CHECK(t.error <= 1e-6);
  }
  CHECK(report.text_mismatches.empty());
  CHECK(report.tables.size() > 0);
  // Every table the run writes has a reference (a new model in a case needs its reference).
  CHECK(report.run_tables == report.tables.size());
}

// OpenFAST UnsteadyAero text output: header line starting with "Time", a units line, then rows.
struct OpenFast {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<double> column(const std::string& name) const {
    auto it = std::find(columns.begin(), columns.end(), name);
    REQUIRE(it != columns.end());
    std::vector<double> v;
    for (const auto& r : rows) v.push_back(r[static_cast<std::size_t>(it - columns.begin())]);
    return v;
  }
};

OpenFast read_openfast(const fs::path& file) {
  std::ifstream in(file);
  REQUIRE(in);
  OpenFast o;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::vector<std::string> w;
    std::string t;
    while (s >> t) w.push_back(t);
    if (w.empty()) continue;
    if (w[0] == "Time") {
      o.columns = w;
      continue;
    }
    if (o.columns.empty() || !(std::isdigit(static_cast<unsigned char>(w[0][0])) || w[0][0] == '-')) continue;
    std::vector<double> r;
    for (const auto& x : w) r.push_back(std::strtod(x.c_str(), nullptr));
    if (r.size() == o.columns.size()) o.rows.push_back(std::move(r));
  }
  return o;
}

}  // namespace

TEST_CASE("examples/airfoil/theodorsen_pitch.toml reproduces its reference channels") { regression("theodorsen_pitch"); }
TEST_CASE("examples/airfoil/lb_naca0012_dynamic_stall.toml reproduces its reference channels") { regression("lb_naca0012_dynamic_stall"); }
TEST_CASE("examples/airfoil/ua_redfreq_du21.toml reproduces its reference channels") { regression("ua_redfreq_du21"); }
TEST_CASE("examples/airfoil/ua_redfreq_du21_filtered.toml reproduces its reference channels") { regression("ua_redfreq_du21_filtered"); }
TEST_CASE("examples/airfoil/lb_naca0012_deep_stall.toml reproduces its reference channels") { regression("lb_naca0012_deep_stall"); }

// Peer comparison: OpenFAST UA2 (examples/airfoil/reference/openfast_UA2.out, published r-test
// output, one cycle from t = 0 at 60 steps) against the Rotorkit run of the same case from the same
// start (t = 0 from the steady state, 600 RK4 steps per cycle, sampled at OpenFAST's instants).
// The bounds are the measured differences (docs/validation/aero.md) rounded up by ~25 %: this
// guards the comparison against regressions; it does not claim agreement to that level is right.
namespace {
struct PeerModel {
  std::string name;
  double bound_cl, bound_cd, bound_cm;
};

void compare_with_openfast(const std::string& case_name, const std::vector<PeerModel>& models, const std::string& plot_prefix) {
  Folder f("rotorkit-airfoil");
  const fs::path run = run_case(case_name, f);
  const OpenFast of = read_openfast(examples / "reference" / "openfast_UA2.out");
  REQUIRE(of.rows.size() == 60);
  const auto t_of = of.column("Time");
  std::array<rk::Plot, 3> plots = {rk::Plot{"DU21_A17, " + case_name + " (7.5 +- 2 deg, 1 Hz, 40 m/s): Cl", "t, s", "Cl", {}},
                                   rk::Plot{"DU21_A17, " + case_name + ": Cd", "t, s", "Cd", {}},
                                   rk::Plot{"DU21_A17, " + case_name + ": Cm (1/4 chord)", "t, s", "Cm", {}}};
  const std::array<std::string, 3> of_names = {"Cl", "Cd", "Cm"}, rk_names = {"cl", "cd", "cm"};
  for (int c = 0; c < 3; ++c) plots[c].series.push_back({"OpenFAST UA2", t_of, of.column(of_names[c]), true, false});
  for (const auto& m : models) {
    auto csv = rk::testing::read_csv(run / (m.name + ".csv"));
    std::array<double, 3> rms{}, bound = {m.bound_cl, m.bound_cd, m.bound_cm};
    for (int c = 0; c < 3; ++c) {
      const auto ref = of.column(of_names[c]);
      rk::PlotSeries s{m.name, {}, {}};
      // Row 0 of OpenFAST's output is written before its states exist (all UA outputs zero):
      // compared from row 1.
      for (std::size_t j = 1; j < ref.size(); ++j) {
        const std::size_t i = 10 * j;  // 600 Rotorkit steps per OpenFAST's 60
        REQUIRE(std::abs(csv.number(i, "time") - t_of[j]) < 1e-5);
        const double d = csv.number(i, rk_names[c]) - ref[j];
        rms[c] += d * d;
      }
      rms[c] = std::sqrt(rms[c] / static_cast<double>(ref.size() - 1));
      for (std::size_t i = 0; i <= 600; ++i) s.x.push_back(csv.number(i, "time")), s.y.push_back(csv.number(i, rk_names[c]));
      s.dashed = m.name == "static_table";
      plots[c].series.push_back(std::move(s));
    }
    INFO(m.name << ": rms difference to OpenFAST UA2 Cl " << rms[0] << ", Cd " << rms[1] << ", Cm " << rms[2]);
    CHECK(rms[0] < bound[0]);
    CHECK(rms[1] < bound[1]);
    CHECK(rms[2] < bound[2]);
  }
  // The plots (copied into docs/validation as aero_ua2*.svg) go to the build tree, not the working directory.
  const fs::path plot_dir = ROTORKIT_PLOT_DIR;
  fs::create_directories(plot_dir);
  std::ofstream(plot_dir / (plot_prefix + "_cl.svg")) << plots[0].svg();
  std::ofstream(plot_dir / (plot_prefix + "_cd.svg")) << plots[1].svg();
  std::ofstream(plot_dir / (plot_prefix + "_cm.svg")) << plots[2].svg();
  REQUIRE(fs::exists(plot_dir / (plot_prefix + "_cm.svg")));
}
}  // namespace

TEST_CASE("OpenFAST UA2 ua_redfreq: leishman_beddoes and linear_unsteady stay within the documented differences") {
  compare_with_openfast("ua_redfreq_du21", {{"leishman_beddoes", 0.12, 0.02, 0.025}, {"theodorsen", 0.058, 0.012, 0.013}, {"static_table", 0.087, 0.008, 0.023}},
                        "ua_redfreq");
}

// The same with OpenFAST's input filter (filtCutOff = 0.5) reproduced in the driver: the
// differences fall (docs/validation/aero.md), which is the evidence for the filter as a cause.
TEST_CASE("OpenFAST UA2 ua_redfreq with OpenFAST's input filter: the differences fall to the documented values") {
  compare_with_openfast("ua_redfreq_du21_filtered",
                        {{"leishman_beddoes", 0.093, 0.0125, 0.013}, {"theodorsen", 0.044, 0.012, 0.0085}, {"static_table", 0.065, 0.0082, 0.0193}},
                        "ua_redfreq_filtered");
}

// The driver's input filter is the exact first-order low-pass y' = w_c (u - y): after the
// transient (exp(-w_c t) < 1e-9 by t = 2 s here) the pitch seen by the models has amplitude
// A / sqrt(1 + r^2) and phase -atan(r), r = w / w_c (w_c = 2 U k_c / c = 11.43 rad/s).
TEST_CASE("rotorkit airfoil: the input filter of the motion is the first-order low-pass") {
  Folder f("rotorkit-airfoil");
  const fs::path run = run_case("ua_redfreq_du21_filtered", f);
  auto csv = rk::testing::read_csv(run / "theodorsen.csv");
  const double pi = 3.14159265358979323846, w = 2 * pi, wc = 2 * 40.0 * 0.5 / 3.5, r = w / wc;
  double s = 0, c = 0;
  for (std::size_t i = 1200; i < 1800; ++i) {
    const double t = csv.number(i, "time"), th = csv.number(i, "theta_deg") - 7.5;
    s += th * std::sin(w * t) / 300.0, c += th * std::cos(w * t) / 300.0;
  }
  // Exact closed form sampled at 600 points per cycle: the discrete Fourier sums are exact for a
  // pure harmonic, so only round-off remains (1e-9).
  CHECK(std::hypot(s, c) == Approx(2.0 / std::sqrt(1 + r * r)).epsilon(1e-9));
  CHECK(std::atan2(c, s) == Approx(-std::atan(r)).epsilon(1e-9));
}

// Issue 18: a [motion] or [time] key that the chosen motion does not use was silently ignored.
TEST_CASE("rotorkit airfoil: a key that does not apply to the motion type is refused at its line") {
  Folder f("rotorkit-airfoil");
  auto run = [&](const std::string& motion, const std::string& time) {
    const auto file = f.write("case.toml", "[flow]\nspeed = 40.0\n[motion]\n" + motion + "[time]\n" + time + "[[airloads]]\ntype = \"simple_airloads\"\n");
    return rk::testing::run_command(ROTORKIT_CLI, fmt::format("-q airfoil \"{}\" -o \"{}\"", file.string(), (f.path / "out").string()));
  };
  const auto plunge = run("type = \"plunge\"\namplitude = 0.1\namplitude_deg = 5.0\nfrequency = 1.0\n", "cycles = 1\n");
  CHECK(plunge.code == 2);
  CHECK_THAT(plunge.output, Catch::Contains("case.toml:6:") &&
                                Catch::Contains("[motion]: 'amplitude_deg' does not apply to a plunge motion, which uses 'mean_deg', 'amplitude'"));
  const auto ramp = run("type = \"ramp\"\nramp_rate_deg = 10.0\nfrequency = 2.0\n", "duration = 1.0\ndt = 0.01\n");
  CHECK(ramp.code == 2);
  CHECK_THAT(ramp.output, Catch::Contains("case.toml:6:") && Catch::Contains("'frequency' does not apply to a ramp motion"));
  const auto time = run("type = \"pitch\"\namplitude_deg = 2.0\nfrequency = 1.0\n", "cycles = 1\ndt = 0.01\n");
  CHECK(time.code == 2);
  CHECK_THAT(time.output, Catch::Contains("case.toml:9:") && Catch::Contains("[time]: 'dt' does not apply to an oscillation, which uses 'cycles', 'steps_per_cycle'"));
  CHECK_FALSE(std::filesystem::exists(f.path / "out"));
  const auto ok = run("type = \"pitch\"\namplitude_deg = 2.0\nfrequency = 1.0\n", "cycles = 1\nsteps_per_cycle = 16\n");
  INFO(ok.output);
  CHECK(ok.code == 0);
}

// Issue 18 (airfoilcase_unclear_noloc_292, _428): mean_deg = -1e308 ran and ended with "states
// became non-finite at t = 0 s", naming neither file nor line. Angles, frequencies and step counts
// are range-checked at their key, and a model whose states still blow up is named with its table.
TEST_CASE("rotorkit airfoil: out-of-range motion and time values are refused at their line") {
  Folder f("rotorkit-airfoil");
  auto run = [&](const std::string& motion, const std::string& time, const std::string& model = "type = \"simple_airloads\"\n") {
    const auto file = f.write("case.toml", "[flow]\nspeed = 40.0\n[motion]\n" + motion + "[time]\n" + time + "[[airloads]]\n" + model);
    return rk::testing::run_command(ROTORKIT_CLI, fmt::format("-q airfoil \"{}\" -o \"{}\"", file.string(), (f.path / "out").string()));
  };
  struct Case {
    const char *motion, *time, *line, *says;
  };
  const Case cases[] = {
      {"type = \"pitch\"\nmean_deg = -1e308\namplitude_deg = 2.0\nreduced_frequency = 0.1\n", "cycles = 1\n", "case.toml:5:",
       "'mean_deg' -1e+308 is out of range (expected [ -180.0 .. 180.0 ])"},
      {"type = \"pitch\"\namplitude_deg = 2.0\nreduced_frequency = 1e300\n", "cycles = 1\n", "case.toml:6:", "'reduced_frequency'"},
      {"type = \"pitch\"\namplitude_deg = 2.0\nfrequency = 1e300\n", "cycles = 1\n", "case.toml:6:", "is a reduced frequency of"},
      {"type = \"plunge\"\namplitude = 1e300\nfrequency = 1.0\n", "cycles = 1\n", "case.toml:5:", "more than 100 chords"},
      {"type = \"step\"\namplitude_deg = 2.0\n", "duration = 1.0\ndt = 1e-320\n", "case.toml:6:", "steps; at most 1e+07 are run"},
      {"type = \"pitch\"\namplitude_deg = 2.0\nfrequency = 1.0\n", "cycles = 1000000000000\n", "case.toml:7:", "steps; at most 1e+07 are run"},
      {"type = \"ramp\"\nramp_rate_deg = 1e300\n", "duration = 1.0\ndt = 0.01\n", "case.toml:5:", "at most 1e6 deg is accepted"},
  };
  for (const auto& c : cases) {
    const auto r = run(c.motion, c.time);
    INFO(c.motion << c.time);
    CHECK(r.code == 2);
    CHECK_THAT(r.output, Catch::Contains(c.line) && Catch::Contains(c.says));
  }
  CHECK_FALSE(std::filesystem::exists(f.path / "out"));
}

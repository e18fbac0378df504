// Rotor examples and articulated-blade validation with the element plugins nonlinear_beam and
// rigid_blade:
//  - examples/rotating_beam and examples/articulated_rotor run through the command line program
//    (`rotorkit run MODEL.toml -o DIR`) and every numeric channel of their tables is compared with
//    the stored reference (examples/<name>/reference/*.csv) by a normalised max-norm
//        max_i |y_i - y_ref,i| / s  <=  1e-5,  s = max_i |y_ref,i| (the table's largest value for
//        a channel that is zero in the reference).
//    Tolerance: the runs are deterministic (the -O1 sanitizer build differs from -O2 by 4e-12),
//    but the damped state-space QZ is sensitive on these stiff pencils: two models that differ
//    only by the round-off of rotated node positions give the rotating beam's first lag
//    eigenvalue 3e-6 apart (EA = 1e7), so round-off changes from another compiler or libm can
//    move channels that much. 1e-5 is above that and far below any change of a model (a 0.1 %
//    change of one stiffness moves frequencies by ~1e-4). ROTORKIT_UPDATE_REFERENCE=1 rewrites
//    the references instead.
//  - the examples' physics: the rotating beam at lambda = 6 against Wright et al. (1982); the
//    articulated rotor's repeated blade modes and its near-rigid lag and flap frequencies.
//  - a rigid articulated uniform blade built from a very stiff nonlinear_beam on coincident flap
//    and lag hinges (released_dofs): flap nu^2 = 1 + 3e/(2(1-e)) (+ K/(I Omega^2) with a flap
//    spring), lag nu^2 = 3e/(2(1-e)).
#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

namespace fs = std::filesystem;
using rk::testing::read_csv;
using rk::testing::Session;

namespace {

const fs::path examples = fs::path(ROTORKIT_SOURCE_DIR) / "examples";

using Folder = rk::testing::TempFolder;

fs::path run_example(const std::string& name, Folder& f) {
  const fs::path out = f.path / "out";
  const auto r = rk::testing::run_command(ROTORKIT_CLI, fmt::format("run \"{}\" -o \"{}\"", (examples / name / (name + ".toml")).string(), out.string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  return out;
}

// All rows; text columns (node, dof) must match exactly, except the mode label (the dominant DOF
// of a repeated mode); a channel that is zero in the reference is scaled by the table's largest value.
void regression(const std::string& name, const fs::path& run, const std::vector<std::string>& tables) {
  const auto report = rk::testing::compare_to_reference(run, examples / name / "reference", {0.0, 0, {"label"}}, tables);
  if (report.updated) {
    WARN("reference of " << name << " rewritten");
    return;
  }
  REQUIRE(report.tables.size() == tables.size());
  for (const auto& t : report.tables) {
    INFO(name << "/" << t.table << ": worst channel " << t.channel << ", normalised max difference " << t.error);
    CHECK(t.error <= 1e-5);
  }
  for (const auto& m : report.text_mismatches) FAIL_CHECK(m);
}

// Frequencies (rad/s) of the modes whose dominant DOF is one of `dofs`.
std::vector<double> frequencies(const rk::testing::Csv& modes, const std::vector<std::string>& dofs) {
  std::vector<double> out;
  for (std::size_t r = 0; r < modes.rows.size(); ++r) {
    const std::string& label = modes.text(r, "label");
    const std::string dof = label.substr(label.rfind('.') + 1);
    if (modes.number(r, "omega_rad_per_s") > 0 && std::find(dofs.begin(), dofs.end(), dof) != dofs.end())
      out.push_back(modes.number(r, "omega_rad_per_s"));
  }
  return out;
}

// One blade: a very stiff uniform nonlinear_beam (m = 2 kg/m, R = 1 m, 4 elements) from coincident
// flap and lag hinges at e R (released ry, rz of its root against a fixed hinge node), with a
// flap spring k; Omega = 25 rad/s.
std::string stiff_articulated(double e, double k) {
  std::string t = fmt::format(R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
omega = 25.0
[[subsystems.primitives]]
name = "blade"
[[subsystems.primitives.nodes]]
name = "hinge"
position = [{}, 0.0, 0.0]
[[subsystems.primitives.constraints]]
type = "fix"
node = "hinge"
[[subsystems.primitives.constraints]]
type = "released_dofs"
nodes = ["hinge", "n0"]
released = ["ry", "rz"]
[[subsystems.primitives.elements]]
type = "spring"
nodes = ["hinge", "n0"]
kind = "rotational"
direction = [0.0, 1.0, 0.0]
k = {}
[[analyses]]
type = "static"
[[analyses]]
type = "eigen"
damped = true
modes = 4
)",
                              e, k);
  const int n = 4;
  for (int i = 0; i <= n; ++i) t += fmt::format("[[subsystems.primitives.nodes]]\nname = \"n{}\"\nposition = [{}, 0.0, 0.0]\n", i, e + (1 - e) * i / n);
  for (int i = 0; i < n; ++i)
    t += fmt::format(
        "[[subsystems.primitives.elements]]\ntype = \"nonlinear_beam\"\nnodes = [\"n{}\", \"n{}\"]\nEA = 1.0e10\nEI_flap = 1.25e7\nEI_lag = 1.25e7\nGJ = "
        "1.0e7\nm = 2.0\n",
        i, i + 1);
  return t;
}

}  // namespace

TEST_CASE("examples/rotating_beam runs, matches its reference, and gives Wright et al.'s lambda = 6 frequencies") {
  Folder f("rotorkit-rotor");
  const fs::path run = run_example("rotating_beam", f);
  regression("rotating_beam", run, {"modes.csv", "mode_shapes.csv", "displacements.csv"});
  // lambda = 6 (m = L = EI_flap = 1): flap 7.3604, 26.8091 (Wright, Smith, Thresher & Wang,
  // J. Appl. Mech. 1982; 0.05 %, see plugins/elements/nonlinear_beam/test_nonlinear_beam.cpp).
  auto modes = read_csv(run / "modes.csv");
  auto flap = frequencies(modes, {"uz", "ry"});
  REQUIRE(flap.size() >= 2);
  CHECK(flap[0] == Approx(7.3604).epsilon(5e-4));
  CHECK(flap[1] == Approx(26.8091).epsilon(5e-4));
}

TEST_CASE("examples/articulated_rotor runs, matches its reference; four identical blades, near-rigid flap and lag, damped lag") {
  Folder f("rotorkit-rotor");
  const fs::path run = run_example("articulated_rotor", f);
  regression("articulated_rotor", run, {"modes.csv", "displacements.csv"});
  auto modes = read_csv(run / "modes.csv");
  const double Omega = 27.0, e = 0.381 / 8.18;
  // Every oscillatory mode is a blade mode repeated for the four blades (fixed hub).
  std::vector<std::size_t> oscillatory;
  for (std::size_t r = 0; r < modes.rows.size(); ++r)
    if (modes.number(r, "omega_rad_per_s") > 0) oscillatory.push_back(r);
  REQUIRE(oscillatory.size() >= 16);
  for (std::size_t g = 0; g + 4 <= 16; g += 4)
    for (std::size_t k = 1; k < 4; ++k)
      CHECK(modes.number(oscillatory[g + k], "omega_rad_per_s") == Approx(modes.number(oscillatory[g], "omega_rad_per_s")).epsilon(1e-6));
  // The blade is stiff against its hinges' frequencies, so its first lag and flap modes are
  // within 1 % of the rigid blade's sqrt(3e/(2(1-e))) and sqrt(1 + 3e/(2(1-e))) per rev, and the
  // lag damper damps the lag mode (damping ratio near 9 %) and hardly the flap mode.
  auto lag = frequencies(modes, {"uy", "rz"});
  auto flap = frequencies(modes, {"uz", "ry"});
  REQUIRE(!lag.empty());
  REQUIRE(!flap.empty());
  CHECK(lag[0] / Omega == Approx(std::sqrt(1.5 * e / (1 - e))).epsilon(0.01));
  CHECK(flap[0] / Omega == Approx(std::sqrt(1 + 1.5 * e / (1 - e))).epsilon(0.01));
  CHECK(modes.number(oscillatory[0], "damping_ratio") > 0.05);
  CHECK(modes.number(oscillatory[4], "damping_ratio") < 1e-3);
}

TEST_CASE("very stiff nonlinear_beam on coincident flap and lag hinges: flap nu^2 = 1 + 3e/(2(1-e)) + K/(I Omega^2), lag nu^2 = 3e/(2(1-e))") {
  // Tolerance 1e-5 on nu^2: the blade's elastic frequencies are ~1500/rev (EI = 1e4 m Omega^2 R^4),
  // so its flexibility moves the rigid-body frequencies by ~(1/1500)^2 ~ 4e-7, and the QZ
  // eigensolver's scatter on this stiff pencil is ~1e-6 (measured <= 1.6e-6).
  Session s;
  const double Omega = 25.0, m = 2.0;
  for (const double e : {0.05, 0.1}) {
    const double I = m * std::pow(1 - e, 3) / 3;
    for (const double spring : {0.0, 0.3}) {
      const double K = spring * I * Omega * Omega;
      auto modes = read_csv(s.run(stiff_articulated(e, K), "stiff") / "modes.csv");
      auto lag = frequencies(modes, {"uy", "rz"});
      auto flap = frequencies(modes, {"uz", "ry"});
      REQUIRE(!lag.empty());
      REQUIRE(!flap.empty());
      INFO("e = " << e << ", K / (I Omega^2) = " << spring);
      CHECK(std::pow(flap[0] / Omega, 2) == Approx(1 + 1.5 * e / (1 - e) + spring).epsilon(1e-5));
      CHECK(std::pow(lag[0] / Omega, 2) == Approx(1.5 * e / (1 - e)).epsilon(1e-5));
    }
  }
}

TEST_CASE("examples/swashplate: controls set collective and cyclic pitch through a swashplate; the pitch response is the exact discrete steady state") {
  // Each horn follows theta0 + theta1c cos psi_k + theta1s sin psi_k (psi_k = Omega t + 2 pi k / 3),
  // a kinematic chain of constraints: exact to round-off. The pitch J theta'' + c theta' + k theta
  // = k theta_horn(t) integrated by the periodic analysis (HHT with rho_inf = 1: the trapezoidal
  // rule) has the steady response of the trapezoidal rule exactly: s = i Omega becomes
  // i Omega', Omega' = (2/h) tan(Omega h / 2), so theta = theta0 + Re[H (theta1c - i theta1s) e^{i psi}],
  // H = k / (k - J Omega'^2 + i c Omega'); what is left is the marching's periodicity tolerance 1e-8.
  Folder f("rotorkit-swashplate");
  const fs::path out = f.path / "out";
  auto r = rk::testing::run_command(ROTORKIT_CLI, fmt::format("-q run \"{}\" -o \"{}\"", (examples / "swashplate" / "swashplate.toml").string(),
                                                                out.string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  const double theta0 = 0.1, c1 = 0.05, s1 = -0.03, Omega = 30.0, J = 1.0, c = 40.0, k = 2000.0, h = 2 * M_PI / Omega / 72;
  const double W = 2 / h * std::tan(Omega * h / 2);
  const std::complex<double> H = k / std::complex<double>(k - J * W * W, c * W);
  auto t = read_csv(out / "periodic_response.csv");
  double worst_horn = 0.0, worst_pitch = 0.0;
  for (std::size_t row = 0; row < t.rows.size(); ++row) {
    const double time = t.number(row, "time");
    for (int b = 0; b < 3; ++b) {
      const double psi = Omega * time + 2 * M_PI * b / 3;
      const double horn = theta0 + c1 * std::cos(psi) + s1 * std::sin(psi);
      const double pitch = theta0 + std::real(H * std::complex<double>(c1, -s1) * std::exp(std::complex<double>(0, psi)));
      worst_horn = std::max(worst_horn, std::abs(t.number(row, fmt::format("horn_b{}.q", b + 1)) - horn));
      worst_pitch = std::max(worst_pitch, std::abs(t.number(row, fmt::format("pitch_b{}.q", b + 1)) - pitch));
    }
  }
  CHECK(worst_horn < 1e-12);
  CHECK(worst_pitch < 1e-8 * 0.1 * 10);  // periodicity_tolerance 1e-8 of a response ~0.1 rad, x10 margin
  WARN("swashplate: horn pitch error " << worst_horn << " rad, blade pitch vs the discrete steady state " << worst_pitch << " rad");

  // dR/du along the revolution about the collective-only state: the rotating swashplate's
  // multiplier rows R = q_rot - O^T q_swash see -0.2 for the collective (uz = 0.2 theta0) and the
  // cyclic columns turning with psi: cyclic_cos (ry = -u) gives (sin psi, cos psi) on the (rx, ry)
  // rows, cyclic_sin (rx = u) gives (-cos psi, sin psi).
  const fs::path lin = f.path / "lin";
  r = rk::testing::run_command(ROTORKIT_CLI, fmt::format("-q run \"{}\" -o \"{}\"", (examples / "swashplate" / "swashplate_linear.toml").string(),
                                                           lin.string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  auto m = read_csv(lin / "periodic_matrices.csv");
  int entries = 0;
  double worst = 0.0;
  for (std::size_t row = 0; row < m.rows.size(); ++row) {
    if (m.text(row, "matrix") != "Ru") continue;
    const double psi = m.number(row, "psi_deg") * M_PI / 180;
    const std::string dof = m.text(row, "row"), u = m.text(row, "column");
    double expect = 0.0;
    if (u == "collective") expect = dof == "rotating_nonrotating_1.x2" ? -0.2 : 0.0;
    if (u == "cyclic_cos") expect = dof == "rotating_nonrotating_1.x3" ? std::sin(psi) : dof == "rotating_nonrotating_1.x4" ? std::cos(psi) : 0.0;
    if (u == "cyclic_sin") expect = dof == "rotating_nonrotating_1.x3" ? -std::cos(psi) : dof == "rotating_nonrotating_1.x4" ? std::sin(psi) : 0.0;
    worst = std::max(worst, std::abs(m.number(row, "value") - expect));
    ++entries;
  }
  CHECK(entries >= 12 * 5);
  CHECK(worst < 1e-9);  // R linear in u: central-difference round-off eps |R| / h only
  WARN("swashplate: dR/du along the revolution, worst entry error " << worst);
}

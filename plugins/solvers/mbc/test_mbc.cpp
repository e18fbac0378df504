// Validation of the multiblade coordinate transform on a mock rk::System: Coleman's ground
// resonance model (R. P. Coleman, A. M. Feingold, NACA TR 1351, 1958; W. Johnson, "Helicopter
// Theory", 1980, sec. 12.4): N rigid blades with lag hinges at offset e on a hub of mass
// (with blades) Mt on springs kx, ky and dampers cx, cy. Blade k at psi_k = Omega t + 2 pi k / N,
// first moment S and inertia I about the hinge, lag spring kz and damper cz. Linearised:
//   hub x:  Mt x'' + cx x' + kx x + S sum_k [-(z_k'' - Omega^2 z_k) sin psi_k - 2 Omega z_k' cos psi_k] = 0
//   hub y:  Mt y'' + cy y' + ky y + S sum_k [ (z_k'' - Omega^2 z_k) cos psi_k - 2 Omega z_k' sin psi_k] = 0
//   blade:  I z_k'' + cz z_k' + (kz + Omega^2 e S) z_k + S (-x'' sin psi_k + y'' cos psi_k) = 0
// (periodic coefficients in blade coordinates). In multiblade coordinates: the closed form of
// coleman.hpp (shared with the floquet test of examples/ground_resonance), derived in
// docs/validation/linear.md (constant coefficients for N >= 3).
#include <fmt/format.h>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <rotorkit/analysis.hpp>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/loader.hpp>
#include <rotorkit/kernel/testing.hpp>
#include <rotorkit/numerics/modes.hpp>
#include <rotorkit/registry.hpp>
#include <set>
#include <sstream>

#include "coleman.hpp"

namespace {

constexpr double pi = std::numbers::pi;
using cd = std::complex<double>;

using coleman::closed_form;
using coleman::closed_form_growth;
using coleman::Rotor;

// Coleman's model as a mock System: hub_x, hub_y and the blades' lag angles b1_lag .. bN_lag, the
// blade DOFs of rotor "main".
rk::testing::MockSystem ground_resonance(const Rotor& r) {
  std::vector<std::string> names = {"hub_x", "hub_y"};
  for (int k = 0; k < r.N; ++k) names.push_back(fmt::format("b{}_lag", k + 1));
  const int n = 2 + r.N;
  rk::testing::MockSystem sys(names, [r, n](double t, Eigen::MatrixXd& K, Eigen::MatrixXd& C, Eigen::MatrixXd& M) {
    K.setZero(n, n), C.setZero(n, n), M.setZero(n, n);
    const double W = r.Omega, S = r.S;
    M(0, 0) = M(1, 1) = r.Mt;
    C(0, 0) = r.cx, C(1, 1) = r.cy, K(0, 0) = r.kx, K(1, 1) = r.ky;
    for (int k = 0; k < r.N; ++k) {
      const double psi = W * t + 2 * pi * k / r.N, s = std::sin(psi), c = std::cos(psi);
      const int b = 2 + k;
      M(0, b) = M(b, 0) = -S * s, C(0, b) = -2 * W * S * c, K(0, b) = W * W * S * s;
      M(1, b) = M(b, 1) = S * c, C(1, b) = -2 * W * S * s, K(1, b) = -W * W * S * c;
      M(b, b) = r.I, C(b, b) = r.cz, K(b, b) = r.Kp();
    }
  });
  sys.rotor_info = {{"main", r.N, r.Omega, 1}};
  for (int k = 0; k < r.N; ++k) sys.blade_info.push_back({2 + k, "main", k, "lag.q"});
  return sys;
}

using rk::testing::MockContext;

// The plugins (mbc and floquet from the build folder), loaded once.
rk::Registry& registry() {
  static rk::Registry reg;
  static rk::PluginLoader loader(reg);
  static bool loaded = false;
  if (!loaded) loader.load_default_plugins(), loaded = true;
  return reg;
}

double num(const rk::Table& t, std::size_t row, const std::string& col) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), col);
  REQUIRE(it != t.columns.end());
  const auto& cell = t.rows.at(row).at(it - t.columns.begin());
  if (std::holds_alternative<long>(cell)) return static_cast<double>(std::get<long>(cell));
  return std::get<double>(cell);
}
std::string text(const rk::Table& t, std::size_t row, const std::string& col) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), col);
  REQUIRE(it != t.columns.end());
  return std::get<std::string>(t.rows.at(row).at(it - t.columns.begin()));
}

}  // namespace

TEST_CASE("mbc passes the conformance kit (declaration)") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

TEST_CASE("MBC of Coleman's ground-resonance model gives constant coefficients equal to the closed form, N = 3, 4, 5") {
  for (int N : {3, 4, 5}) {
    Rotor r;
    r.N = N, r.cz = 15.0, r.kz = 500.0;
    const auto sys = ground_resonance(r);
    MockContext ctx(sys);
    ctx.st.time = 0.137;  // any azimuth
    rk::testing::make_analysis(registry(), "mbc", {{"blade_labels", std::vector<std::string>{"lag.q=L1"}}, {"azimuths", 7L}})->run(ctx);
    INFO("N = " << N);
    const auto& co = ctx.sink.tables.at("mbc_coordinates");
    REQUIRE(static_cast<int>(co.rows.size()) == N + 2);
    // Isotropic rotor: the transformed coefficients do not depend on azimuth (round-off only).
    CHECK(num(ctx.sink.tables.at("mbc_summary"), 0, "coefficient_variation") < 1e-12);
    const Eigen::MatrixXd K = rk::testing::parse_mtx(ctx.sink.files.at("mbc_K.mtx")), C = rk::testing::parse_mtx(ctx.sink.files.at("mbc_C.mtx")),
                          M = rk::testing::parse_mtx(ctx.sink.files.at("mbc_M.mtx"));
    Eigen::MatrixXd Ke, Ce, Me;
    closed_form(r, Ke, Ce, Me);
    // Coordinates: hub_x, hub_y, L1C, L1_1c, L1_1s, then L1_2c, L1_2s (N = 5) or L1D (N = 4).
    std::vector<int> map = {0, 1, 2, 3, 4};
    if (N == 4) map.push_back(5);
    CHECK(text(co, 3, "name") == "L1_1c");
    for (int i = 0; i < static_cast<int>(map.size()); ++i)
      for (int j = 0; j < static_cast<int>(map.size()); ++j) {
        // Round-off of the projection, relative to the largest entries (~1e4).
        CHECK(K(map[i], map[j]) == Approx(Ke(i, j)).margin(1e-9 * Ke.cwiseAbs().maxCoeff()));
        CHECK(C(map[i], map[j]) == Approx(Ce(i, j)).margin(1e-9 * Ce.cwiseAbs().maxCoeff()));
        CHECK(M(map[i], map[j]) == Approx(Me(i, j)).margin(1e-9 * Me.cwiseAbs().maxCoeff()));
      }
    if (N == 5) {
      // The second cyclic harmonic decouples from the hub: I(z'' + 4 W zs' - 4 W^2 zc) + ... on z_2c.
      CHECK(M(5, 5) == Approx(r.I));
      CHECK(C(5, 6) == Approx(4 * r.Omega * r.I));
      CHECK(K(5, 5) == Approx(r.Kp() - 4 * r.Omega * r.Omega * r.I));
      CHECK(std::abs(M(5, 1)) < 1e-9);
    }
  }
}

TEST_CASE("MBC modes carry 2GCHAS labels: L1C L1P L1R (N = 3), L1C L1D L1P L1R (N = 4), L1C L1P1 L1P2 L1R1 L1R2 (N = 5)") {
  const std::map<int, std::set<std::string>> expected = {{3, {"hub_x.q", "hub_y.q", "L1C", "L1P", "L1R"}},
                                                         {4, {"hub_x.q", "hub_y.q", "L1C", "L1D", "L1P", "L1R"}},
                                                         {5, {"hub_x.q", "hub_y.q", "L1C", "L1P1", "L1P2", "L1R1", "L1R2"}}};
  for (const auto& [N, labels] : expected) {
    Rotor r;
    // A heavy, anisotropic hub (weak hub-lag coupling, distinct x and y modes at 6 and 7 rad/s).
    r.N = N, r.Omega = 30.0, r.cz = 15.0, r.Mt = 1e5, r.kx = 36e5, r.ky = 49e5;
    const auto sys = ground_resonance(r);
    MockContext ctx(sys);
    rk::testing::make_analysis(registry(), "mbc", {{"blade_labels", std::vector<std::string>{"lag.q=L1"}}})->run(ctx);
    const auto& m = ctx.sink.tables.at("mbc_modes");
    std::set<std::string> got;
    std::map<std::string, double> freq;
    for (std::size_t i = 0; i < m.rows.size(); ++i)
      got.insert(text(m, i, "label")), freq[text(m, i, "label")] = num(m, i, "omega_rad_per_s");
    INFO("N = " << N);
    CHECK(got == labels);
    // Rotating lag frequency nu Omega; fixed frame: progressive nu Omega + n Omega, regressive |nu Omega - n Omega|.
    const double wz = std::sqrt(r.Kp() / r.I - std::pow(r.cz / (2 * r.I), 2));
    CHECK(freq["L1C"] == Approx(wz).epsilon(1e-10));  // collective: exactly the single blade
    const std::string P = N == 5 ? "L1P1" : "L1P", R = N == 5 ? "L1R1" : "L1R";
    CHECK(freq[P] > freq[R]);
    // The hub's inertial coupling (N S^2 / (2 Mt I) ~ 1e-4) shifts them by ~1e-4.
    CHECK(freq[P] == Approx(wz + r.Omega).epsilon(1e-3));
    CHECK(freq[R] == Approx(std::abs(wz - r.Omega)).epsilon(1e-3));
    if (N == 5) {
      CHECK(freq["L1P2"] == Approx(wz + 2 * r.Omega).epsilon(1e-10));  // n = 2 is decoupled from the hub
      CHECK(freq["L1R2"] == Approx(std::abs(wz - 2 * r.Omega)).epsilon(1e-10));
    }
  }
}

TEST_CASE(
    "ground resonance: the unstable regressive-lag band of MBC + eigen matches the closed form, and Floquet on the blade coordinates "
    "agrees to 1e-6") {
  // Closed-form band by bisection on the largest real part of the constant-coefficient roots.
  Rotor r;
  r.N = 4, r.cz = 30.0;
  auto growth = [&](double W) {
    Rotor x = r;
    x.Omega = W;
    return closed_form_growth(x);
  };
  // The band lies around Omega (1 - nu) = omega_hub, nu^2 = e S / I, omega_hub = 6 rad/s.
  const double centre = 6.0 / (1 - std::sqrt(r.e * r.S / r.I));
  REQUIRE(growth(centre) > 0);
  auto edge = [&](double stable, double unstable) {
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (stable + unstable);
      (growth(mid) > 0 ? unstable : stable) = mid;
    }
    return 0.5 * (stable + unstable);
  };
  REQUIRE(growth(0.5 * centre) < 0);
  REQUIRE(growth(2.0 * centre) < 0);
  const double lo = edge(0.5 * centre, centre), hi = edge(2.0 * centre, centre);
  WARN(fmt::format("closed-form unstable band: {:.6f} .. {:.6f} rad/s", lo, hi));
  REQUIRE(hi > lo);
  for (double W : {lo - 0.05, 0.5 * (lo + hi), hi + 0.05}) {
    Rotor x = r;
    x.Omega = W;
    const auto sys = ground_resonance(x);
    MockContext ctx(sys);
    rk::testing::make_analysis(registry(), "mbc", {{"blade_labels", std::vector<std::string>{"lag.q=L1"}}})->run(ctx);
    const auto& m = ctx.sink.tables.at("mbc_modes");
    double worst = -1e300;
    std::string worst_label;
    for (std::size_t i = 0; i < m.rows.size(); ++i)
      if (num(m, i, "sigma_per_s") > worst) worst = num(m, i, "sigma_per_s"), worst_label = text(m, i, "label");
    INFO("Omega = " << W);
    CHECK((worst > 0) == (W > lo && W < hi));
    CHECK(worst == Approx(closed_form_growth(x)).epsilon(1e-9));
    if (worst > 0) CHECK(worst_label == "L1R");
    // Floquet on the untransformed (blade-coordinate, periodic) system: exponents agree with MBC
    // + eigen, real parts directly, frequencies modulo Omega (the Floquet ambiguity).
    MockContext fctx(sys);
    // (its period: one revolution of the system's rotor, turning at W)
    rk::testing::make_analysis(registry(), "floquet", {{"steps", 1024L}, {"samples", 64L}, {"error_estimate", false}})->run(fctx);
    const auto& f = fctx.sink.tables.at("floquet_modes");
    double worst_gap = 0.0;
    REQUIRE(f.rows.size() == m.rows.size());
    for (std::size_t i = 0; i < m.rows.size(); ++i) {
      const double s = num(m, i, "sigma_per_s"), w = num(m, i, "omega_rad_per_s");
      double best = 1e300;
      for (std::size_t j = 0; j < f.rows.size(); ++j) {
        double dw = std::fmod(std::abs(num(f, j, "omega_rad_per_s") - w), W);
        double dw2 = std::fmod(std::abs(num(f, j, "omega_rad_per_s") + w), W);
        dw = std::min({dw, W - dw, dw2, W - dw2});
        best = std::min(best, std::hypot(num(f, j, "sigma_per_s") - s, dw));
      }
      // RK4, 1024 steps per revolution: (h |lambda|)^4 ~ 1e-11; the requirement is 1e-6.
      CHECK(best < 1e-6);
      worst_gap = std::max(worst_gap, best);
    }
    WARN(fmt::format("Omega = {:.6f}: max sigma {:.6e} (closed form {:.6e}), worst |lambda_MBC - lambda_Floquet| (mod Omega) {:.2e}", W,
                     worst, closed_form_growth(x), worst_gap));
  }
}

// The tracked sweep with its fan, damping and root-locus plots is the kernel's [sweep], tested on
// the same rotor built from kernel parts in plugins/solvers/floquet/test_ground_resonance.cpp;
// here each speed of the mock system is checked on its own.
TEST_CASE("across rotor speed, MBC + eigen has an unstable mode exactly inside the closed-form band, labelled L1R") {
  Rotor r;
  r.N = 4, r.cz = 30.0;
  int unstable_points = 0;
  for (int i = 0; i <= 48; ++i) {
    Rotor x = r;
    x.Omega = 4.0 + 0.25 * i;
    const auto sys = ground_resonance(x);
    MockContext ctx(sys);
    rk::testing::make_analysis(registry(), "mbc", {{"blade_labels", std::vector<std::string>{"lag.q=L1"}}})->run(ctx);
    const auto& m = ctx.sink.tables.at("mbc_modes");
    INFO("Omega = " << x.Omega);
    int unstable = 0;
    for (std::size_t k = 0; k < m.rows.size(); ++k)
      if (num(m, k, "sigma_per_s") > 0) {
        ++unstable;
        CHECK(text(m, k, "label") == "L1R");  // the regressive lag mode is the unstable one
      }
    CHECK(unstable == (closed_form_growth(x) > 0 ? 1 : 0));
    unstable_points += unstable;
  }
  CHECK(unstable_points > 0);
}

TEST_CASE(
    "MBC of the articulated rotor example (kernel rotor subsystem, fixed hub): constant coefficients, C/D/P/R flap and lag frequencies") {
  // examples/articulated_rotor: 4 elastic blades on coincident flap/lag hinges at e = 4.66 %,
  // Omega = 27 rad/s. With a fixed hub the fixed-frame modes are the rotating ones shifted by
  // the cyclic harmonic: collective = differential = omega_R, progressive omega_R + Omega,
  // regressive |omega_R - Omega|; the flap root is near the rigid-blade nu^2 = 1 + 3e / (2(1 - e)).
  std::ifstream in(std::filesystem::path(ROTORKIT_SOURCE_DIR) / "../../../examples/articulated_rotor/articulated_rotor.toml");
  REQUIRE(in);
  std::stringstream buf;
  buf << in.rdbuf();
  std::string model = buf.str();
  model = model.substr(0, model.find("[[analyses]]")) +
          "[[analyses]]\ntype = \"static\"\n[[analyses]]\ntype = \"mbc\"\nazimuths = 2\nmodes = 24\n";
  rk::testing::Session s;
  auto out = s.run(model);
  CHECK(rk::testing::read_csv(out / "mbc_summary.csv").number(0, "coefficient_variation") < 1e-12);
  auto m = rk::testing::read_csv(out / "mbc_modes.csv");
  std::map<std::string, std::vector<double>> by_label;
  for (std::size_t r = 0; r < m.rows.size(); ++r) by_label[m.text(r, "label")].push_back(m.number(r, "omega_rad_per_s"));
  const double W = 27.0, e = 0.381 / 8.18;
  // Lowest flap (n8.uz) collective, differential, progressive and regressive.
  REQUIRE(by_label.count("n8.uz.C"));
  const double wf = *std::min_element(by_label["n8.uz.C"].begin(), by_label["n8.uz.C"].end());
  CHECK(wf == Approx(W * std::sqrt(1 + 1.5 * e / (1 - e))).epsilon(0.01));  // elastic blade, stiff: ~0.1 % above rigid
  auto has = [&](const std::string& label, double w) {
    for (double x : by_label[label])
      if (std::abs(x - w) < 1e-6 * W) return true;
    return false;
  };
  CHECK(has("n8.uz.D", wf));
  CHECK(has("n8.uz.P", wf + W));
  CHECK(has("n8.uz.R", std::abs(wf - W)));
}

TEST_CASE("mbc on a model without rotors says so in one sentence") {
  rk::testing::Session s;
  REQUIRE_THROWS_WITH(s.run(R"(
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
k = 1.0
[[analyses]]
type = "mbc"
)"),
                      Catch::Contains("no rotor with blade DOFs"));
}

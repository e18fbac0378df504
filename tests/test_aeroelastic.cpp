// Aeroelastic coupling: airloads and inflow in the structural residual (kernel/src/aero_coupling.cpp),
// validated against blade-element/momentum theory and classical flapping theory.
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/aero_model.hpp>
#include <rotorkit/kernel/model.hpp>
#include <rotorkit/kernel/testing.hpp>

#include "flap_theory.hpp"

namespace {

constexpr double pi = std::numbers::pi;
using rk::testing::Session;

// A model read from TOML text and assembled (the input outlives the model that refers to it).
struct Built {
  std::unique_ptr<rk::ModelInput> input;
  std::unique_ptr<rk::AssembledModel> model;
};

Built build(Session& s, const std::string& toml) {
  Built b;
  b.input = std::make_unique<rk::ModelInput>(rk::read_model_text(toml, "model.toml", ".", s.registry, s.loader));
  b.model = std::make_unique<rk::AssembledModel>(*b.input, s.registry);
  return b;
}

// A hovering rotor of rigid, clamped blades (no structural DOFs: the loads are the aerodynamics
// alone) with linear twist theta = theta0 + theta_tw r/R, constant chord, ACPs from the centre
// of rotation to the tip.
std::string clamped_rotor(int blades, double R, double omega, double chord, double theta0, double theta_tw, int segments,
                          const std::string& airloads, const std::string& inflow) {
  return fmt::format(R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
blades = {0}
omega = {2}

[[subsystems.primitives]]
name = "blade"

[[subsystems.primitives.nodes]]
name = "root"
position = [0.0, 0.0, 0.0]

[[subsystems.primitives.nodes]]
name = "tip"
position = [{1}, 0.0, 0.0]

[[subsystems.primitives.constraints]]
type = "fix"
name = "clamp_root"
node = "root"

[[subsystems.primitives.constraints]]
type = "fix"
name = "clamp_tip"
node = "tip"

[[subsystems.aero]]
primitive = "blade"
span = [0.0, {1}]
count = {6}
chord = [{3}]
stations = [0.0, {1}]
twist = [{4}, {5}]
airloads = {{ {7} }}
inflow = {{ {8} }}
)",
                     blades, R, omega, chord, theta0, theta0 + theta_tw, segments, airloads, inflow);
}

rk::RotorAeroLoads rotor_loads(const rk::System& sys, const rk::SystemState& st) {
  rk::AeroLoads loads;
  sys.aero_loads(st, loads);
  REQUIRE(loads.rotors.size() == 1);
  return loads.rotors[0];
}

// A rigid blade flapping about a hinge at the centre of rotation (e = 0): rigid_blade (exact
// inertia and centrifugal loads at any angle) on the fixed hub with its angle `beta`, and a
// six-DOF node "flap" at the hinge whose pitch-axis rotation follows it (ry = -beta: flap up
// turns the blade about -y), to which every ACP is linked rigidly ("nearest" link). Uniform mass
// m per length from 0 to R, so I_b = m R^3 / 3 and gamma = rho a c R^4 / I_b; chord from gamma.
struct FlapRotor {
  int blades = 1;
  double R = 5.0, omega = 30.0, m = 10.0, gamma = 8.0, a = 5.73, cd0 = 0.0;
  double theta0 = 0.0, theta_tw = 0.0, mu = 0.0;
  // Cyclic pitch through a swashplate: the non-rotating plate's tilts (fix, set by two controls)
  // reach a rotating plate by rotating_nonrotating (multipliers), and each blade's pitch rx
  // follows it at the blade's azimuth (0.2 rx = uz - 0.2 ry, blade axes): rx = collective + theta1c cos psi +
  // theta1s sin psi (and the `collective` control) on top of the twist.
  bool swashplate = false;
  double collective = 0.0, theta1c = 0.0, theta1s = 0.0;  // swashplate controls (collective on top of theta0)
  int segments = 40;
  std::string inflow = "type = \"prescribed_inflow\"";
  std::string analyses;
  double inertia() const { return m * R * R * R / 3; }
  double chord() const { return gamma * inertia() / (1.225 * a * std::pow(R, 4)); }
  double sigma() const { return blades * chord() * R / (pi * R * R); }
  std::string toml() const {
    return fmt::format(R"(
[global_frame]
velocity = [{mu_v}, 0.0, 0.0]

[[subsystems]]
name = "rotor"
kind = "rotor"
blades = {blades}
omega = {omega}

[[subsystems.nodes]]
name = "hub"
position = [0.0, 0.0, 0.0]

[[subsystems.constraints]]
type = "fix"
name = "fixed_hub"
node = "hub"
{rotating_plate}
[[subsystems.primitives]]
name = "blade"

[[subsystems.primitives.nodes]]
name = "beta"
kind = "scalar"

[[subsystems.primitives.nodes]]
name = "flap"
position = [0.0, 0.0, 0.0]

[[subsystems.primitives.constraints]]
type = "fix"
name = "flap_hinge"
node = "flap"
dofs = {hinge_dofs}
{pitch_link}
[[subsystems.primitives.constraints]]
type = "linear_mpc"
name = "flap_follows_beta"
nodes = ["flap", "beta"]
dofs = ["ry", "q"]
coefficients = [1.0, 1.0]

[[subsystems.primitives.elements]]
type = "rigid_blade"
name = "blade_inertia"
nodes = ["hub", "beta"]
mass = [[0.0, {m}], [{R}, {m}]]

[[subsystems.aero]]
primitive = "blade"
link = "nearest"
span = [0.0, {R}]
count = {segments}
chord = [{chord}]
stations = [0.0, {R}]
twist = [{t0}, {t1}]
airloads = {{ type = "simple_airloads", lift_slope = {a}, cd0 = {cd0} }}
inflow = {{ {inflow} }}
{controls}
{analyses}
)",
                       fmt::arg("hinge_dofs", swashplate ? R"(["ux", "uy", "uz", "rz"])" : R"(["ux", "uy", "uz", "rx", "rz"])"),
                       fmt::arg("pitch_link", swashplate ? R"(
[[subsystems.primitives.constraints]]
type = "linear_mpc"
name = "pitch_link"
nodes = ["flap", "swash_rot", "swash_rot"]
dofs = ["rx", "uz", "ry"]
coefficients = [0.2, -1.0, 0.2]
)" : ""),
                       fmt::arg("rotating_plate", swashplate ? R"(
[[subsystems.nodes]]
name = "swash_rot"
position = [0.0, 0.0, 0.0]

[[subsystems.elements]]
type = "rotating_nonrotating"
hub = "swash_rot"
mast = "swash"
scale = 1.0e4
)" : ""),
                       fmt::arg("controls", swashplate ? fmt::format(R"(
[[nodes]]
name = "swash"
position = [0.0, 0.0, 0.0]

[[constraints]]
type = "fix"
name = "swash_set"
node = "swash"
values = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

[[controls]]
name = "collective"
unit = "rad"
value = {}
drives = ["swash_set.values[2]"]
gains = [0.2]

[[controls]]
name = "cyclic_cos"
unit = "rad"
value = {}
drives = ["swash_set.values[4]"]
gains = [-1.0]

[[controls]]
name = "cyclic_sin"
unit = "rad"
value = {}
drives = ["swash_set.values[3]"]
gains = [1.0]
)", collective, theta1c, theta1s) : std::string()),
                       fmt::arg("mu_v", -mu * omega * R), fmt::arg("blades", blades), fmt::arg("omega", omega), fmt::arg("m", m), fmt::arg("R", R),
                       fmt::arg("segments", segments), fmt::arg("chord", chord()), fmt::arg("t0", theta0), fmt::arg("t1", theta0 + theta_tw),
                       fmt::arg("a", a), fmt::arg("cd0", cd0), fmt::arg("inflow", inflow), fmt::arg("analyses", analyses));
  }
};

// Eigenvalues (per rev, sigma + i omega over Omega) of the oscillatory modes in modes.csv.
std::vector<std::complex<double>> roots_per_rev(const std::filesystem::path& out, double omega) {
  auto modes = rk::testing::read_csv(out / "modes.csv");
  std::vector<std::complex<double>> roots;
  for (std::size_t r = 0; r < modes.rows.size(); ++r)
    if (modes.number(r, "omega_rad_per_s") > 0)
      roots.emplace_back(modes.number(r, "sigma_per_s") / omega, modes.number(r, "omega_rad_per_s") / omega);
  return roots;
}

}  // namespace

// Blade-element momentum theory of a hovering rotor, uniform inflow from momentum, evaluated at
// the midpoints of n equal segments from the centre to the tip. `exact`: the section as the
// coupled model evaluates it (V^2 = uT^2 + uP^2, phi = atan2, lift and drag normal and along the
// wind); otherwise the small-angle strip theory of the closed form. Nondimensional (r = r/R,
// velocities over Omega R); simple_airloads cl = a alpha, cd = cd0.
std::pair<double, double> bemt_hover(double sigma, double a, double cd0, double theta0, double theta_tw, int n, bool exact) {
  double lambda = 0.05, ct = 0.0, cp = 0.0;
  for (int it = 0; it < 500; ++it) {
    ct = cp = 0.0;
    for (int i = 0; i < n; ++i) {
      const double r = (i + 0.5) / n, dr = 1.0 / n, th = theta0 + theta_tw * r, ut = r, up = -lambda;
      double fz = 0.0, fy = 0.0;  // normal and in-plane (toward the leading edge) force / (rho c (Omega R)^2)
      if (exact) {
        const double v2 = ut * ut + up * up, v = std::sqrt(v2), lift = 0.5 * v2 * a * (th + std::atan2(up, ut)), drag = 0.5 * v2 * cd0;
        fz = (lift * ut + drag * up) / v, fy = (lift * up - drag * ut) / v;
      } else {
        fz = 0.5 * a * (th * ut * ut + up * ut), fy = 0.5 * a * (th * ut * up + up * up) - 0.5 * cd0 * ut * ut;
      }
      ct += sigma * fz * dr, cp -= sigma * fy * r * dr;
    }
    const double next = std::sqrt(ct / 2);
    if (std::abs(next - lambda) <= 1e-16) break;
    lambda = next;
  }
  return {ct, cp};
}

TEST_CASE("hover, clamped rigid blades, simple_airloads and coupled uniform_momentum: CT and CP against blade-element momentum theory") {
  // Closed form (Johnson, Helicopter Theory, 1980, sec. 2.4.1; Leishman, Principles of Helicopter
  // Aerodynamics, 2nd ed., eqs. 3.45 and 3.61): uniform inflow, linear twist, no root cutout,
  //   CT = (sigma a / 2)(theta0/3 + theta_tw/4 - lambda/2),  lambda = sqrt(CT/2),
  //   CP = lambda CT + sigma cd0 / 8.
  // The closed form linearises the section in the inflow angle phi = lambda / r; the coupled
  // model evaluates it exactly. So the test has three parts:
  //  1. the model against the same strip theory with the exact section, integrated here by the
  //     same midpoint rule: an independent evaluation of the identical equations, 1e-9 (the
  //     momentum solves converge to 1e-14; the rest is round-off of a 40-term sum);
  //  2. the model against the closed form: CT within 0.2 %. CP carries the O(phi^2) terms of the
  //     exact induced and profile power (lift tilt, drag with V^2), which the closed form drops:
  //     0.2 to 0.35 % at CT/sigma 0.04 to 0.07 (the small-angle strip theory reproduces the closed
  //     form to its N^-2 quadrature error, checked too), so CP is allowed 0.5 %;
  //  3. the quadrature error of the model falls as N^-2 (midpoint rule): successive differences
  //     over N = 10, 20, 40, 80 shrink by 4.
  Session s;
  const int blades = 4;
  const double R = 5.0, omega = 30.0, chord = 0.3, a = 5.73, cd0 = 0.01;
  const double sigma = blades * chord * R / (pi * R * R);
  const std::string airloads = fmt::format("type = \"simple_airloads\", lift_slope = {}, cd0 = {}", a, cd0);
  for (const auto& [theta0, theta_tw] : {std::pair{8.0, 0.0}, std::pair{10.0, -6.0}}) {
    const double t0 = theta0 * pi / 180, ttw = theta_tw * pi / 180;
    const auto ref = rk::flap_theory::hover_thrust(sigma, a, t0, ttw, cd0);
    std::vector<double> ct;
    for (int n : {10, 20, 40, 80}) {
      Built m = build(s, clamped_rotor(blades, R, omega, chord, t0, ttw, n, airloads, "type = \"uniform_momentum\""));
      rk::SystemState st;
      st.resize(m.model->size());
      const rk::RotorAeroLoads L = rotor_loads(*m.model, st);
      ct.push_back(L.ct);
      const auto [ct_exact, cp_exact] = bemt_hover(sigma, a, cd0, t0, ttw, n, true);
      INFO("theta0 = " << theta0 << " deg, theta_tw = " << theta_tw << " deg, " << n << " segments: CT = " << L.ct << " (closed form " << ref.ct
                       << ", exact strip theory " << ct_exact << "), CP = " << L.cp << " (closed form " << ref.cp << ", exact strip " << cp_exact
                       << ")");
      CHECK(L.solidity == Approx(sigma).epsilon(1e-12));
      CHECK(L.ct == Approx(ct_exact).epsilon(1e-9));
      CHECK(L.cp == Approx(cp_exact).epsilon(1e-9));
      // Momentum consistency of the solved inflow: the solve's tolerance.
      CHECK(L.lambda_i == Approx(std::sqrt(L.inflow_ct / 2)).epsilon(1e-10));
      CHECK(L.inflow_ct == Approx(L.ct).epsilon(1e-10));
      if (n == 40) {
        const auto [ct_lin, cp_lin] = bemt_hover(sigma, a, cd0, t0, ttw, n, false);
        // The midpoint rule's own error at 40 segments: 1/(8 N^2) relative for int r^2, 1/(2 N^2) = 3.1e-4 for int r^3.
        CHECK(std::abs(ct_lin / ref.ct - 1) < 4e-4);
        CHECK(std::abs(cp_lin / ref.cp - 1) < 4e-4);
        CHECK(std::abs(L.ct / ref.ct - 1) < 2e-3);
        CHECK(std::abs(L.cp / ref.cp - 1) < 5e-3);
        WARN(fmt::format("hover theta0 = {} deg, theta_tw = {} deg, 40 segments: CT = {:.6g} vs closed form {:.6g} ({:+.3f} %), CP = {:.6g} vs {:.6g} "
                         "({:+.3f} %; exact-section strip theory {:.6g}, model - it {:.1e}), FM = {:.4f}",
                         theta0, theta_tw, L.ct, ref.ct, 100 * (L.ct / ref.ct - 1), L.cp, ref.cp, 100 * (L.cp / ref.cp - 1), cp_exact,
                         L.cp / cp_exact - 1, L.figure_of_merit()));
      }
    }
    const double r1 = (ct[0] - ct[1]) / (ct[1] - ct[2]), r2 = (ct[1] - ct[2]) / (ct[2] - ct[3]);
    WARN(fmt::format("hover theta_tw = {} deg: CT convergence ratios (10-20)/(20-40) = {:.3f}, (20-40)/(40-80) = {:.3f} (N^-2: 4)", theta_tw, r1, r2));
    // Untwisted: the N^-2 term (proportional to the integral of the loading's second derivative)
    // dominates; with this twist it nearly cancels (2 theta0 + 3 theta_tw ~ 0), leaving N^-4 terms
    // visible, so only the untwisted blade shows the clean ratio 4.
    if (theta_tw == 0.0) {
      CHECK(r1 == Approx(4.0).epsilon(0.1));  // N = 10 still carries the N^-4 term
      CHECK(r2 == Approx(4.0).epsilon(0.05));
    }
  }
}

TEST_CASE("Lock-number flap damping: eigen about the coupled hover equilibrium of a rigid flapping blade (e = 0, frozen inflow)") {
  // Johnson, Helicopter Theory, sec. 9.2 (and flap_theory.hpp at mu = 0): with the inflow held,
  //   beta'' + (gamma/8) beta' + beta = 0  ->  zeta = gamma/16, omega_d = sqrt(1 - (gamma/16)^2) per rev.
  // The equilibrium is coned by beta0 = gamma theta0/8 (2 deg here); about it the exact rigid
  // blade has nu^2 = cos(2 beta0) and its aerodynamic damping goes with cos^2(beta0), both 1 - O(beta0^2)
  // ~ 1e-3, the size of the difference allowed (0.5 %). cd0 = 0: the theory has no drag term.
  Session s;
  for (double gamma : {4.0, 8.0, 12.0}) {
    FlapRotor r;
    r.gamma = gamma, r.theta0 = 2.0 * pi / 180 * 8.0 / gamma;  // same coning for every Lock number
    r.inflow = "type = \"prescribed_inflow\", lambda_0 = 0.0";
    r.analyses = "[[analyses]]\ntype = \"static\"\n\n[[analyses]]\ntype = \"eigen\"\ndamped = true\nmodes = 4\n";
    const auto roots = roots_per_rev(s.run(r.toml(), "lock"), r.omega);
    REQUIRE(roots.size() == 1);
    const double zeta = -roots[0].real() / std::abs(roots[0]);
    INFO("gamma = " << gamma << ": root " << roots[0] << " per rev");
    CHECK(zeta == Approx(gamma / 16).epsilon(5e-3));
    CHECK(roots[0].imag() == Approx(std::sqrt(1 - gamma * gamma / 256)).epsilon(5e-3));
    WARN(fmt::format("Lock damping gamma = {}: zeta = {:.5f} (gamma/16 = {:.5f}, {:+.3f} %), omega_d = {:.5f}/rev (theory {:.5f}, {:+.3f} %)", gamma,
                     zeta, gamma / 16, 100 * (zeta / (gamma / 16) - 1), roots[0].imag(), std::sqrt(1 - gamma * gamma / 256),
                     100 * (roots[0].imag() / std::sqrt(1 - gamma * gamma / 256) - 1)));
  }
}

TEST_CASE("hover collective flap coupled with Pitt-Peters inflow: the flap-inflow eigenproblem") {
  // The coupled linear problem of flap_theory.hpp (pitt_peters_hover_collective): the collective
  // flap beta0 of all blades and the uniform inflow state, linearised about hover with steady
  // inflow lambda_bar (Pitt & Peters 1981, M11 = 128/(75 pi); flap equation of Johnson sec. 9.2):
  //   beta'' + gamma/8 beta' + beta = -gamma/6 dl,   M11 dl' + 4 lambda_bar dl = dCT,
  //   dCT = (sigma a / 2)(-dl/2 - beta'/3).
  // lambda_bar from the same theory's hover thrust. The coupled model's section is exact (inflow
  // angle phi ~ lambda/r kept in atan2, V^2, the lift direction), so its equilibrium inflow and
  // its derivatives differ by O(phi^2) ~ 0.3 % from the linear theory: allowed 1 %.
  Session s;
  FlapRotor r;
  r.blades = 4, r.gamma = 8.0, r.theta0 = 0.14, r.m = 10.0;
  r.inflow = "type = \"pitt_peters\"";
  r.analyses = "[[analyses]]\ntype = \"static\"\n\n[[analyses]]\ntype = \"eigen\"\ndamped = true\nmodes = 12\n";
  const auto roots = roots_per_rev(s.run(r.toml(), "pitt_peters_hover"), r.omega);
  rk::flap_theory::HoverCollectiveParams p;
  p.gamma = r.gamma, p.nu = 1.0, p.sigma = r.sigma(), p.a = r.a;
  p.lambda_bar = rk::flap_theory::hover_thrust(p.sigma, p.a, r.theta0, 0.0, 0.0).lambda;
  const std::complex<double> want = rk::flap_theory::pitt_peters_hover_collective(p).flap;
  const std::complex<double> frozen = rk::flap_theory::frozen_inflow_collective_flap(p);
  REQUIRE(!roots.empty());
  std::complex<double> best = roots[0];
  for (const auto& z : roots)
    if (std::abs(z - want) < std::abs(best - want)) best = z;
  INFO("collective flap: model " << best << " per rev, theory " << want << ", frozen inflow " << frozen);
  CHECK(best.real() == Approx(want.real()).epsilon(1e-2));
  CHECK(best.imag() == Approx(want.imag()).epsilon(1e-2));
  // The reactionless (differential) mode of the four blades moves no inflow state: it keeps the
  // frozen-inflow root (the cyclic pair couples with the first-harmonic inflow states).
  bool reactionless = false;
  std::string all;
  // (1.5 %: about the hover equilibrium the inflow angle phi ~ lambda/r is not zero, and the exact
  // section's damping differs from the linear theory's by O(phi alpha) ~ 1 %.)
  for (const auto& z : roots) reactionless = reactionless || std::abs(z - frozen) < 1.5e-2 * std::abs(frozen), all += fmt::format(" {:.5f}{:+.5f}i", z.real(), z.imag());
  INFO("roots per rev:" << all);
  CHECK(reactionless);
  WARN(fmt::format("Pitt-Peters hover collective flap: {:.5f} {:+.5f}i per rev vs theory {:.5f} {:+.5f}i (frozen inflow {:.3f} {:+.3f}i)",
                   best.real(), best.imag(), want.real(), want.imag(), frozen.real(), frozen.imag()));
}

TEST_CASE("forward flight, rigid flapping blade (e = 0), prescribed uniform inflow: periodic beta0, beta1c, beta1s against harmonic balance") {
  // Reference: flap_theory.hpp's harmonic balance (16 harmonics) of the strip-theory flap
  // equation of Johnson, Helicopter Theory, ch. 5 (reverse flow included), the same blade, Lock
  // number, twist and uniform inflow. The coupled model differs by its exact section (the
  // inflow angle kept in atan2, V^2 and the lift direction: O(phi^2), largest inboard on the
  // retreating side where the moment arm is small), by the midpoint rule over 40 segments
  // (1e-4) and by the time integration (trapezoidal rule, 2 deg steps: phase error
  // (Omega h)^2/12 ~ 3e-4). Allowed: 1 % of each harmonic (measured at most 0.63 %, beta1s at mu = 0.3).
  Session s;
  for (double mu : rk::testing::sweep_points({0.1, 0.2, 0.3})) {
    FlapRotor r;
    r.gamma = 8.0, r.theta0 = 10.0 * pi / 180, r.theta_tw = -6.0 * pi / 180, r.mu = mu;
    const double lambda = 0.03;
    r.inflow = fmt::format("type = \"prescribed_inflow\", lambda_0 = {}", lambda);
    r.analyses =
        "[[analyses]]\ntype = \"periodic\"\nazimuth_step_deg = 2.0\nperiodicity_tolerance = 1e-9\noutputs = [\"flap_b1.ry\"]\nharmonics = 3\nplots = false\n";
    auto h = rk::testing::read_csv(s.run(r.toml(), "forward") / "harmonics.csv");
    double got[3] = {0, 0, 0};
    for (std::size_t row = 0; row < h.rows.size(); ++row) {
      const int k = static_cast<int>(h.number(row, "harmonic"));
      // beta = -flap.ry (the hinge node turns about -y when the blade flaps up).
      if (k == 0) got[0] = -h.number(row, "cosine");
      if (k == 1) got[1] = -h.number(row, "cosine"), got[2] = -h.number(row, "sine");
    }
    rk::flap_theory::FlapParams p;
    p.gamma = r.gamma, p.mu = mu, p.lambda = lambda, p.theta0 = r.theta0, p.theta_tw = r.theta_tw;
    const auto ref = rk::flap_theory::periodic_flapping(p, 16);
    const double want[3] = {ref.beta0, ref.beta1c, ref.beta1s};
    const double scale = std::max({std::abs(want[0]), std::abs(want[1]), std::abs(want[2])});
    const char* names[3] = {"beta0", "beta1c", "beta1s"};
    std::string line = fmt::format("forward flight mu = {}:", mu);
    for (int i = 0; i < 3; ++i) {
      INFO("mu = " << mu << ": " << names[i] << " = " << got[i] << " rad, theory " << want[i]);
      CHECK(std::abs(got[i] - want[i]) <= 0.01 * std::abs(want[i]));
      line += fmt::format(" {} {:.5f} deg (theory {:.5f}, diff {:.2f} % of max)", names[i], got[i] * 180 / pi, want[i] * 180 / pi,
                          100 * (got[i] - want[i]) / scale);
    }
    WARN(line);
  }
}

TEST_CASE("forward flight with cyclic pitch through a swashplate: the periodic solution converges, beta harmonics against harmonic balance") {
  // The same rotor and reference as the previous case, with lateral and longitudinal cyclic
  // (1 deg, -2 deg) through the swashplate's rotating_nonrotating multipliers. Their rates enter
  // no equation; the integrator keeps them bounded (backward difference, no acceleration), so the
  // state repeats and `periodic` converges (before, the multipliers' rates drifted by a constant
  // each period and it never did). Cyclic makes some harmonics small (beta1s ~ 0.04 deg at
  // mu = 0.3), so each is allowed 1 % of the largest (the flapping's size): the exact section's
  // O(phi^2) difference from the reference grows with the pitch excursions (with 2 and -5 deg
  // cyclic it reached 1.04 % of the largest; here at most 0.37 %).
  Session s;
  for (double mu : rk::testing::sweep_points({0.2, 0.3})) {
    FlapRotor r;
    r.gamma = 8.0, r.theta0 = 10.0 * pi / 180, r.theta_tw = -6.0 * pi / 180, r.mu = mu;
    r.swashplate = true, r.theta1c = 1.0 * pi / 180, r.theta1s = -2.0 * pi / 180;
    const double lambda = 0.03;
    r.inflow = fmt::format("type = \"prescribed_inflow\", lambda_0 = {}", lambda);
    r.analyses = "[[analyses]]\ntype = \"periodic\"\nazimuth_step_deg = 2.0\nperiodicity_tolerance = 1e-9\nmax_periods = 30\n"
                 "outputs = [\"flap_b1.ry\", \"flap_b1.rx\"]\nharmonics = 3\nplots = false\n";
    const auto out = s.run(r.toml(), "cyclic");
    auto h = rk::testing::read_csv(out / "harmonics.csv");
    const long periods = static_cast<long>(rk::testing::read_csv(out / "periodic_convergence.csv").rows.size());
    double got[3] = {0, 0, 0}, pitch_c = 0, pitch_s = 0;
    for (std::size_t row = 0; row < h.rows.size(); ++row) {
      const int k = static_cast<int>(h.number(row, "harmonic"));
      if (h.text(row, "dof") == "flap_b1.rx") {
        if (k == 1) pitch_c = h.number(row, "cosine"), pitch_s = h.number(row, "sine");
        continue;
      }
      if (k == 0) got[0] = -h.number(row, "cosine");
      if (k == 1) got[1] = -h.number(row, "cosine"), got[2] = -h.number(row, "sine");
    }
    // The blade's pitch is exactly the commanded cyclic (the link is a linear constraint).
    CHECK(std::abs(pitch_c - r.theta1c) < 1e-12);
    CHECK(std::abs(pitch_s - r.theta1s) < 1e-12);
    rk::flap_theory::FlapParams p;
    p.gamma = r.gamma, p.mu = mu, p.lambda = lambda, p.theta0 = r.theta0, p.theta_tw = r.theta_tw, p.theta1c = r.theta1c, p.theta1s = r.theta1s;
    const auto ref = rk::flap_theory::periodic_flapping(p, 16);
    const double want[3] = {ref.beta0, ref.beta1c, ref.beta1s};
    const double scale = std::max({std::abs(want[0]), std::abs(want[1]), std::abs(want[2])});
    const char* names[3] = {"beta0", "beta1c", "beta1s"};
    std::string line = fmt::format("cyclic pitch mu = {} (converged in {} periods):", mu, periods);
    for (int i = 0; i < 3; ++i) {
      INFO("mu = " << mu << ": " << names[i] << " = " << got[i] << " rad, theory " << want[i]);
      CHECK(std::abs(got[i] - want[i]) <= 0.01 * scale);
      line += fmt::format(" {} {:.5f} deg (theory {:.5f}, diff {:.2f} % of max)", names[i], got[i] * 180 / pi, want[i] * 180 / pi,
                          100 * (got[i] - want[i]) / scale);
    }
    WARN(line);
  }
}

TEST_CASE("wind-tunnel trim of a rigid articulated rotor to CT/sigma with zero first-harmonic flapping: controls against the closed form", "[trim]") {
  // Johnson, Helicopter Theory (1980), sec. 5.4-5.5, rigid blade, e = 0, nu = 1, uniform inflow
  // lambda, linear twist, no tip loss, small angles, reverse flow neglected:
  //   CT/(sigma a) = 1/2 [theta0 (1/3 + mu^2/2) + theta_tw (1 + mu^2)/4 + mu theta1s / 2 - lambda/2],
  //   theta1s = -(8/3) mu (theta0 - 3/4 lambda + 3/4 theta_tw) / (1 + 3/2 mu^2)   (beta1c = 0),
  //   theta1c = (4/3) mu beta0 / (1 + mu^2/2)                                      (beta1s = 0),
  //   beta0 = gamma/2 [theta0 (1 + mu^2)/4 + theta_tw (1/5 + mu^2/6) + mu theta1s / 3 - lambda/3].
  // The model: a one-bladed rotor (gamma = 8, a = 5.73, theta_tw = -6 deg, prescribed lambda =
  // 0.03) with collective and cyclic through the swashplate, trimmed to CT/sigma = 0.07 and
  // flap_b1.ry 1c = 1s = 0 (beta = -ry). It differs from the closed form by its exact section
  // (atan2, V^2, the lift direction: O(phi^2)), reverse flow (the region r < mu sin psi carries
  // loads of order mu^4) and the midpoint rule (1e-4). Allowed: 1 % of each control, 1 % of
  // theta0 for theta1c (it is small at low mu; what matters is its size beside the collective);
  // see the checks below for what holds at which mu.
  Session s;
  for (double mu : rk::testing::sweep_points({0.1, 0.2, 0.3, 0.35})) {
    FlapRotor r;
    // The collective's bulk in the twist (11 deg at the root), the control trims the rest: the
    // pitch link turns the hinge node's rotation vector, whose composition with the flap angle
    // departs from a pitch bearing outboard of the hinge at second order (theta^2 beta / 6).
    r.gamma = 8.0, r.theta0 = 11.0 * pi / 180, r.theta_tw = -6.0 * pi / 180, r.mu = mu, r.swashplate = true;
    const double lambda = 0.03, target = 0.07;
    r.inflow = fmt::format("type = \"prescribed_inflow\", lambda_0 = {}", lambda);
    r.analyses =
        "[[analyses]]\ntype = \"trim\"\ncontrols = [\"collective\", \"cyclic_cos\", \"cyclic_sin\"]\n"
        "targets = [\"ct_sigma\", \"flap_b1.ry:1c\", \"flap_b1.ry:1s\"]\nvalues = [0.07, 0.0, 0.0]\nazimuth_step_deg = 2.0\n"
        "periodicity_tolerance = 1e-9\nmax_periods = 40\ncontrol_tolerance = 1e-7\noutputs = [\"flap_b1.ry\"]\nplots = false\n";
    const auto out = s.run(r.toml(), "trim");
    const auto t = rk::testing::read_csv(out / "trim.csv");
    auto value = [&](const std::string& q) {
      for (std::size_t row = 0; row < t.rows.size(); ++row)
        if (t.text(row, "quantity") == q) return t.number(row, "value");
      FAIL("trim.csv has no row " << q);
      return 0.0;
    };
    const double got0 = r.theta0 + value("control collective"), got1c = value("control cyclic_cos"), got1s = value("control cyclic_sin");
    const long iterations = static_cast<long>(rk::testing::read_csv(out / "trim_history.csv").rows.size());
    // The closed form: theta1s in terms of theta0, then the thrust equation linear in theta0.
    const double a = r.a, tw = r.theta_tw, D = 1 + 1.5 * mu * mu, c1 = 0.75 * (tw - lambda);
    const double A = 2 * target / a;
    const double t0 = (A - tw * (1 + mu * mu) / 4 + (4.0 / 3) * mu * mu * c1 / D + lambda / 2) / (1.0 / 3 + mu * mu / 2 - (4.0 / 3) * mu * mu / D);
    const double t1s = -(8.0 / 3) * mu * (t0 + c1) / D;
    const double beta0 = r.gamma / 2 * (t0 * (1 + mu * mu) / 4 + tw * (0.2 + mu * mu / 6) + mu * t1s / 3 - lambda / 3);
    const double t1c = (4.0 / 3) * mu * beta0 / (1 + mu * mu / 2);
    constexpr double deg = 180 / pi;
    WARN(fmt::format("trim mu = {}: {} iterations; theta0 {:.4f} deg (closed form {:.4f}, {:+.2f} %), theta1c {:.4f} deg ({:.4f}, {:+.2f} % of theta0), "
                     "theta1s {:.4f} deg ({:.4f}, {:+.2f} %)",
                     mu, iterations, got0 * deg, t0 * deg, 100 * (got0 / t0 - 1), got1c * deg, t1c * deg, 100 * (got1c - t1c) / t0, got1s * deg,
                     t1s * deg, 100 * (got1s / t1s - 1)));
    auto flapping = [&](double c0, double c1c, double c1s) {
      rk::flap_theory::FlapParams p;
      p.gamma = r.gamma, p.mu = mu, p.lambda = lambda, p.theta0 = c0, p.theta_tw = tw, p.theta1c = c1c, p.theta1s = c1s;
      return rk::flap_theory::periodic_flapping(p, 16);
    };
    const auto at_model = flapping(got0, got1c, got1s), at_closed = flapping(t0, t1c, t1s);
    WARN(fmt::format("  harmonic balance at the trimmed controls: beta0 {:.4f} beta1c {:.5f} beta1s {:.5f} deg; at the closed form's: "
                     "beta0 {:.4f} beta1c {:.5f} beta1s {:.5f} deg (closed-form beta0 {:.4f})",
                     at_model.beta0 * deg, at_model.beta1c * deg, at_model.beta1s * deg, at_closed.beta0 * deg, at_closed.beta1c * deg,
                     at_closed.beta1s * deg, beta0 * deg));
    // The flapping at the trimmed controls by the same strip theory with reverse flow and all
    // harmonics (flap_theory.hpp): the trim's zero first harmonics, within 1 % of the coning.
    CHECK(std::abs(at_model.beta1c) <= 0.01 * at_model.beta0);
    CHECK(std::abs(at_model.beta1s) <= 0.01 * at_model.beta0);
    // The closed form truncates the flapping to its first harmonics and neglects reverse flow:
    // held to 1 % at mu = 0.1 only. Above, the trimmed collective and longitudinal cyclic depart
    // from it (+1.0 %, +2.6 % at mu = 0.2; +2.9 %, +6.8 % at 0.3) by reverse flow, which moves the
    // exact trim of the same strip theory by +1.0 %, +2.6 % and +3.4 %, +8.1 % there
    // (docs/validation/trim.md); the harmonic-balance checks above hold at every mu.
    if (mu <= 0.1) {
      CHECK(std::abs(got0 - t0) <= 0.01 * std::abs(t0));
      CHECK(std::abs(got1c - t1c) <= 0.01 * std::abs(t0));
      CHECK(std::abs(got1s - t1s) <= 0.01 * std::abs(t1s));
    }
    CHECK(iterations <= 8);
    // The trimmed periodic solution was written at the trimmed controls: no first harmonic.
    const auto h = rk::testing::read_csv(out / "harmonics.csv");
    for (std::size_t row = 0; row < h.rows.size(); ++row)
      if (h.number(row, "harmonic") == 1) CHECK(h.number(row, "amplitude") < 1e-6);
  }
}

TEST_CASE("trim: bad input and failures say what is wrong (the targets' residuals and the last controls)", "[trim]") {
  Session s;
  auto message = [&](const std::string& trim) {
    FlapRotor r;
    r.gamma = 8.0, r.theta0 = 11.0 * pi / 180, r.theta_tw = -6.0 * pi / 180, r.mu = 0.1, r.swashplate = true;
    r.inflow = "type = \"prescribed_inflow\", lambda_0 = 0.03";
    r.analyses = "[[analyses]]\ntype = \"trim\"\nazimuth_step_deg = 5.0\nmax_periods = 40\nplots = false\n" + trim;
    try {
      s.run(r.toml(), "trim_bad");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto has = [](const std::string& m, const std::string& part) {
    INFO(m);
    CHECK(m.find(part) != std::string::npos);
  };
  // At build, with the analysis' file:line.
  std::string m = message("targets = [\"ct_sigma\", \"flap_b1.ry:1c\"]\nvalues = [0.07]\n");
  has(m, "trim_bad.toml:"), has(m, "2 targets and 1 values");
  m = message("targets = [\"lift\"]\nvalues = [1.0]\n");
  has(m, "trim_bad.toml:"), has(m, "'lift' is neither a rotor quantity");
  m = message("targets = [\"flap_b1.ry:1x\"]\nvalues = [0.0]\n");
  has(m, "expected a DOF and a harmonic after ':'");
  // At run.
  m = message("controls = [\"collective\"]\ntargets = [\"ct_sigma\", \"flap_b1.ry:1c\"]\nvalues = [0.07, 0.0]\n");
  has(m, "moves 1 controls to meet 2 targets");
  m = message("controls = [\"collective\"]\ntargets = [\"flap_b1.rz:1c\"]\nvalues = [0.0]\n");
  has(m, "has no independent DOF 'flap_b1.rz'");
  // Targets that do not move independently (one target twice): a singular sensitivity matrix.
  m = message("controls = [\"collective\", \"cyclic_cos\"]\ntargets = [\"ct_sigma\", \"ct_sigma\"]\nvalues = [0.07, 0.07]\n");
  has(m, "do not move independently with the controls"), has(m, "residuals [");
  // An unreachable target: the iterations run out, naming the controls and residuals.
  m = message("controls = [\"collective\"]\ntargets = [\"ct_sigma\"]\nvalues = [3.0]\nmax_trim_iterations = 3\n");
  has(m, "trim did not converge in 3 iterations"), has(m, "collective = "), has(m, "residuals [");
}

TEST_CASE("free-flight trim: thrust, pitch and roll attitude that zero the airframe restraint's reactions, against the statics of the airframe", "[trim]") {
  // The airframe (x aft, y right, z up) is a 7400 kg mass at the cg with the drag of a flat plate
  // f = 2 m^2 (quadratic_body, cd0 on a 1 m^2 section whose span is y) and a lifting force T along
  // its z axis (an applied_load the control "thrust" drives), held at the cg by a restraint. trim
  // moves T and the global frame's pitch and roll (controls driving global_frame.pitch/roll) until
  // the period-mean reactions vanish. Level flight at V toward -x: in body axes the weight is
  // m g (sin th, 0, -cos th) and the drag D (cos th, 0, sin th), so tan th = -D/W and
  // T = sqrt(W^2 + D^2). Hovering with a side force F_s along body y (a tail rotor's): th = 0,
  // sin phi = F_s/W, T = sqrt(W^2 - F_s^2). Exact statics: allowed 1e-6 (trim's control tolerance,
  // 1e-9 rad; the reactions' period means are exact for a model at rest).
  Session s;
  const double m = 7400.0, g = 9.81, W = m * g, rho = 1.225, f = 2.0;
  auto model = [&](double V, double side) {
    return fmt::format(R"(
[global_frame]
velocity = [{}, 0.0, 0.0]
gravity = [0.0, 0.0, -9.81]
[[subsystems]]
name = "airframe"
kind = "generic"
[[subsystems.primitives]]
name = "body"
[[subsystems.primitives.nodes]]
name = "cg"
[[subsystems.primitives.constraints]]
type = "fix"
name = "restraint"
node = "cg"
[[subsystems.primitives.elements]]
type = "rigid_body_mass"
node = "cg"
mass = {}
[[subsystems.primitives.elements]]
type = "applied_load"
name = "lift"
node = "cg"
force = [0.0, {}, 0.0]
[[subsystems.aero]]
primitive = "body"
kind = "aerobody"
nodes = ["cg"]
link = "nearest"
span = [-0.5, 0.5]
count = 1
chord = [1.0]
span_axis = [0.0, 1.0, 0.0]
airloads = {{ type = "quadratic_body", cd0 = {} }}
[[nodes]]
name = "p"
kind = "scalar"
[[elements]]
type = "spring"
nodes = ["p"]
k = 1.0
[[elements]]
type = "damper"
nodes = ["p"]
c = 1.0
[[controls]]
name = "thrust"
unit = "N"
value = 70000.0
drives = ["lift.force[2]"]
[[controls]]
name = "pitch"
unit = "rad"
drives = ["global_frame.pitch"]
[[controls]]
name = "roll"
unit = "rad"
drives = ["global_frame.roll"]
[[analyses]]
type = "trim"
targets = ["cg.ux:reaction", "cg.uy:reaction", "cg.uz:reaction"]
values = [0.0, 0.0, 0.0]
start = "model"
period = 1.0
steps_per_period = 4
control_tolerance = 1e-9
step_limit = 1.0e5
perturbation = 1e-5
plots = false
)",
                       -V, m, side, f);
  };
  auto controls = [&](const std::filesystem::path& out) {
    const auto t = rk::testing::read_csv(out / "trim.csv");
    std::map<std::string, double> c;
    for (std::size_t r = 0; r < t.rows.size(); ++r) c[t.text(r, "quantity")] = t.number(r, "value");
    return c;
  };
  for (double V : rk::testing::sweep_points({40.0, 20.0, 70.0})) {
    const auto c = controls(s.run(model(V, 0.0), fmt::format("free_flight_{}", V)));
    const double D = 0.5 * rho * V * V * f, th = -std::atan(D / W), T = std::hypot(W, D);
    WARN(fmt::format("free flight V = {} m/s: pitch {:.6f} deg (statics {:.6f}), roll {:.2e}, thrust {:.3f} N ({:.3f})", V,
                     c.at("control pitch") * 180 / pi, th * 180 / pi, c.at("control roll"), c.at("control thrust"), T));
    CHECK(std::abs(c.at("control pitch") - th) <= 1e-6 * std::abs(th));
    CHECK(std::abs(c.at("control roll")) <= 1e-9);
    CHECK(std::abs(c.at("control thrust") - T) <= 1e-6 * T);
  }
  const double Fs = 3000.0;
  const auto c = controls(s.run(model(0.0, Fs), "hover_side_force"));
  CHECK(std::abs(c.at("control roll") - std::asin(Fs / W)) <= 1e-6 * std::asin(Fs / W));
  CHECK(std::abs(c.at("control pitch")) <= 1e-9);
  CHECK(std::abs(c.at("control thrust") - std::sqrt(W * W - Fs * Fs)) <= 1e-6 * W);
  // A trim sweep over the flight speed, continued: point 2's first iterate is point 1's trimmed
  // controls (start = "model" takes the controls the previous point left).
  const auto swept = s.run(model(20.0, 0.0) + "[sweep]\nparameter = \"global_frame.velocity[0]\"\nvalues = [-20.0, -40.0]\n", "free_flight_sweep");
  const auto first = controls(swept / "point_001");
  const auto start2 = rk::testing::read_csv(swept / "point_002" / "trim_history.csv");
  CHECK(start2.number(0, "pitch") == first.at("control pitch"));
  CHECK(start2.number(0, "thrust") == first.at("control thrust"));
  CHECK(std::abs(controls(swept / "point_002").at("control pitch") + std::atan(0.5 * rho * 1600.0 * f / W)) <= 1e-6 * std::atan(0.5 * rho * 1600.0 * f / W));
  // The sweep's summary: a row per point with the points' trim quantities, and the controls'
  // plot against the swept parameter.
  const auto summary = rk::testing::read_csv(swept / "sweep_trim.csv");
  REQUIRE(summary.rows.size() == 2);
  CHECK(summary.number(0, "param") == -20.0);
  CHECK(summary.number(0, "control pitch") == first.at("control pitch"));
  CHECK(summary.number(1, "control thrust") == controls(swept / "point_002").at("control thrust"));
  CHECK(std::filesystem::exists(swept / "sweep_trim_controls.svg"));
  // A target no control moves (the lift cannot change the drag reaction at zero attitude), and a
  // control that moves no target: each named.
  std::string unmoved = model(20.0, 0.0);
  auto swap = [](std::string& text, const std::string& from, const std::string& to) { text.replace(text.find(from), from.size(), to); };
  swap(unmoved, "type = \"trim\"\n", "type = \"trim\"\ncontrols = [\"thrust\", \"roll\"]\n");
  swap(unmoved, "targets = [\"cg.ux:reaction\", \"cg.uy:reaction\", \"cg.uz:reaction\"]\nvalues = [0.0, 0.0, 0.0]",
       "targets = [\"cg.ux:reaction\", \"cg.uz:reaction\"]\nvalues = [0.0, 0.0]");
  CHECK_THROWS_WITH(s.run(unmoved, "free_flight_unmoved"), Catch::Contains("target 'cg.ux:reaction' does not move with any of the controls"));
  // A reaction target needs the DOF held.
  std::string free = model(20.0, 0.0);
  free.replace(free.find("\"cg.ux:reaction\""), 16, "\"p.q:reaction\"");
  CHECK_THROWS_WITH(s.run(free, "free_flight_bad"), Catch::Contains("p.q is free, not held"));
}

TEST_CASE("Floquet about the periodic solution at high advance ratio (reverse flow): the periodic-coefficient flap equation's exponents") {
  // Untwisted, zero pitch, no inflow, cd0 = 0: the periodic solution is beta = 0 (no loads), and
  // about it the exact section linearises to the classical |uT| strip theory, so the coupled
  // model's monodromy matrix is that of beta'' + gamma C(psi) beta' + (1 + gamma K(psi)) beta = 0
  // (flap_theory.hpp, reverse flow included) up to the midpoint rule over 80 segments (the |uT|
  // kink at the reverse-flow boundary limits it to O(h^2) ~ 1e-4 of the coefficients) and
  // floquet's RK4 (2048 steps per rev, 1e-12). Allowed: 1e-3 on the exponents per rev.
  Session s;
  for (double mu : rk::testing::sweep_points({1.0, 0.5, 1.5})) {
    FlapRotor r;
    r.gamma = 8.0, r.mu = mu, r.segments = 80;
    r.inflow = "type = \"prescribed_inflow\"";
    r.analyses = "[[analyses]]\ntype = \"floquet\"\nsteps = 2048\nsamples = 64\n";
    auto t = rk::testing::read_csv(s.run(r.toml(), "floquet") / "floquet_multipliers.csv");
    rk::flap_theory::FlapParams p;
    p.gamma = r.gamma, p.mu = mu;
    const auto ref = rk::flap_theory::floquet(p, 4000);
    REQUIRE(!t.rows.empty());
    for (const auto& want : ref.exponents) {
      double best = 1e9;
      std::complex<double> best_s;
      for (std::size_t row = 0; row < t.rows.size(); ++row)
        for (double sign : {1.0, -1.0}) {  // a complex pair is written once
          const std::complex<double> Lambda(t.number(row, "real"), sign * t.number(row, "imag"));
          std::complex<double> e = std::log(Lambda) / (2 * pi);
          const double d = std::abs(e - want);
          if (d < best) best = d, best_s = e;
        }
      INFO("mu = " << mu << ": exponent " << best_s << " per rev, theory " << want);
      CHECK(best <= 1e-3);
      WARN(fmt::format("Floquet mu = {}: exponent {:.6f} {:+.6f}i per rev, theory {:.6f} {:+.6f}i (|diff| {:.1e})", mu, best_s.real(), best_s.imag(),
                       want.real(), want.imag(), best));
    }
  }
}

TEST_CASE("bad aerodynamic input: one sentence with file:line") {
  Session s;
  auto fails = [&](const std::string& toml, const std::string& expect) {
    try {
      Built b = build(s, toml);
      FAIL("no error; expected: " << expect);
    } catch (const rk::Error& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find("model.toml:") != std::string::npos);
      CHECK(std::string(e.what()).find(expect) != std::string::npos);
    }
  };
  const std::string good = clamped_rotor(2, 5.0, 30.0, 0.3, 0.1, 0.0, 10, "type = \"simple_airloads\"", "type = \"uniform_momentum\"");
  // An ACP linked to a node the primitive does not have.
  std::string missing = good;
  missing.replace(missing.find("primitive = \"blade\"\nspan"), 19, "primitive = \"blade\"\nnodes = [\"root\", \"tipp\"]");
  fails(missing, "has no node named 'tipp' (did you mean 'tip'?)");
  // A wake model asked for before it is coupled.
  std::string wake = good;
  wake.replace(wake.find("type = \"uniform_momentum\""), 25, "type = \"free_wake\"");
  fails(wake, "is not coupled to the rotor's computed loads yet");
  // An inflow model on a wing.
  fails(R"(
[[subsystems]]
name = "wing"
kind = "generic"

[[subsystems.primitives]]
name = "left"

[[subsystems.primitives.nodes]]
name = "w0"
position = [0.0, 0.0, 0.0]

[[subsystems.primitives.nodes]]
name = "w1"
position = [0.0, 5.0, 0.0]

[[subsystems.aero]]
primitive = "left"
span = [0.0, 5.0]
count = 4
chord = [1.0]
airloads = { type = "simple_airloads" }
inflow = { type = "uniform_momentum" }
)",
        "an inflow model belongs to a rotor");
}

TEST_CASE("uniform cantilever wing in a free stream: torsional divergence dynamic pressure against the closed form") {
  // Bisplinghoff, Ashley & Halfman, Aeroelasticity (1955), sec. 8-2 (also Hodges & Pierce,
  // Introduction to Structural Dynamics and Aeroelasticity, 2011, sec. 5.2): a uniform unswept
  // wing clamped at the root, torsional stiffness GJ, semi-span L, chord c, lift slope a, the
  // aerodynamic centre (quarter chord) a distance e ahead of the elastic axis, strip theory:
  //   GJ theta'' + q c e a (theta_r + theta) = 0  ->  q_D = (pi / (2 L))^2 GJ / (e c a).
  // The coupled model: 20 linear beams (linear torsion shape functions), 40 aerosegments
  // linked to the beam line; q_D from its tangent stiffness: K(q) = K_s - q K_a is linear in q
  // (simple_airloads at alpha = 0), so 1/q_D is the largest eigenvalue of K_s^{-1} K_a. The beam's
  // linear shape functions converge as 1/N^2 (~0.3 % at 20 elements for the first torsion mode,
  // measured below): allowed 1 %.
  Session s;
  const double L = 8.0, c = 1.2, e = 0.12, a = 2 * pi, GJ = 4.0e5;
  auto model = [&](double V) {
    std::string t = fmt::format(R"(
[global_frame]
velocity = [{}, 0.0, 0.0]

[[subsystems]]
name = "wing"
kind = "generic"

[[subsystems.primitives]]
name = "right_wing"

[[subsystems.primitives.constraints]]
type = "fix"
name = "root"
node = "w0"

[[subsystems.aero]]
primitive = "right_wing"
kind = "wing"
span = [0.0, {}]
count = 40
chord = [{}]
qc_offset = [{}]
span_axis = [0.0, 1.0, 0.0]
up_axis = [0.0, 0.0, 1.0]
leading_edge_axis = [-1.0, 0.0, 0.0]
airloads = {{ type = "simple_airloads", lift_slope = {}, cd0 = 0.0 }}
)",
                                -V, L, c, e, a);
    for (int i = 0; i <= 20; ++i) t += fmt::format("\n[[subsystems.primitives.nodes]]\nname = \"w{}\"\nposition = [0.0, {}, 0.0]\n", i, L * i / 20);
    for (int i = 0; i < 20; ++i)
      t += fmt::format(
          "\n[[subsystems.primitives.elements]]\ntype = \"linear_beam\"\nnodes = [\"w{}\", \"w{}\"]\nEA = 1.0e9\nEIy = 2.0e6\nEIz = 5.0e7\nGJ = {}\nm = 20.0\n"
          "zaxis = [0.0, 0.0, 1.0]\n",
          i, i + 1, GJ);
    return t;
  };
  const double V = 40.0, q = 0.5 * 1.225 * V * V;
  Built still = build(s, model(0.0)), moving = build(s, model(V));
  rk::SystemState st;
  st.resize(still.model->size());
  Eigen::VectorXd R;
  rk::SystemJacobians Js, Jq;
  still.model->jacobians(st, R, Js);
  moving.model->jacobians(st, R, Jq);
  const Eigen::MatrixXd Ks(Js.K), Ka = (Ks - Eigen::MatrixXd(Jq.K)) / q;
  const Eigen::VectorXcd mu = Ks.partialPivLu().solve(Ka).eigenvalues();
  double largest = 0.0;
  for (const auto& z : mu)
    if (std::abs(z.imag()) < 1e-9 * std::abs(z) && z.real() > largest) largest = z.real();
  REQUIRE(largest > 0.0);
  const double qD = 1.0 / largest, want = std::pow(pi / (2 * L), 2) * GJ / (e * c * a);
  WARN(fmt::format("wing divergence: q_D = {:.2f} Pa vs closed form {:.2f} Pa ({:+.3f} %)", qD, want, 100 * (qD / want - 1)));
  CHECK(qD == Approx(want).epsilon(1e-2));
}

TEST_CASE("Caradonna-Tung hover: CT with uniform momentum and with Peters-He inflow beside the measured 0.00459") {
  // Caradonna & Tung, "Experimental and analytical studies of a model helicopter rotor in
  // hover", NASA TM-81232 (1981): two untwisted NACA 0012 blades, R = 1.143 m, c = 0.1905 m,
  // collective 8 deg, tip Mach 0.439 (Omega R = 149.4 m/s at a = 340.3 m/s); measured CT = 0.00459.
  // Blade element with simple_airloads (a = 5.73 with Prandtl-Glauert, cd0 = 0.011), ACPs from
  // 20 % radius, Prandtl's tip loss. Strip theory with uniform inflow is known to over-predict
  // this rotor's thrust (no tip relief beyond Prandtl's factor, no 3-D root effects); the test
  // records the numbers and checks only what the models must do: both within 30 % of the
  // measurement (measured +26 % and +25 %), and the tip loss lowering the thrust.
  Session s;
  const double R = 1.143, chord = 0.1905, omega = 0.439 * 340.3 / R, theta = 8.0 * pi / 180;
  auto ct_of = [&](const std::string& inflow, bool tip_loss) {
    std::string toml = clamped_rotor(2, R, omega, chord, theta, 0.0, 40,
                                     fmt::format("type = \"simple_airloads\", lift_slope = 5.73, cd0 = 0.011, prandtl_glauert = true, "
                                                 "tip_loss = {}, blades = 2",
                                                 tip_loss ? "true" : "false"),
                                     inflow);
    toml.replace(toml.find("span = [0.0,"), 12, fmt::format("span = [{},", 0.2 * R));
    Built m = build(s, toml);
    // The steady state (Peters-He: its states solve their equations with the loads) by `static`.
    rk::testing::MockContext ctx(*m.model);
    // Peters-He's mass-flow parameter vanishes with the inflow in hover, so its states start from
    // a non-zero inflow (the first state, the uniform mode) rather than from rest.
    if (m.model->size() > 0) {
      ctx.st.q[0] = 0.05;
      rk::testing::make_analysis(s.registry, "static", {})->run(ctx);
    }
    return rotor_loads(*m.model, ctx.st).ct;
  };
  const double uniform = ct_of("type = \"uniform_momentum\"", true), uniform_no_loss = ct_of("type = \"uniform_momentum\"", false);
  // Peters-He driven by the blades' section loads projected on its shape functions. A steady
  // solution in the rotating frame (static) can hold only its axisymmetric states steady: the
  // loads of two blades at fixed azimuths also force the m = 2, 4 states, which in the real
  // rotor turn with the blades at 2/rev and respond ~1/(2 m K V^-1) ~ 20 times less than their
  // steady value. So hover by `static` takes harmonics = 0 (radial shapes to r^8).
  const double peters_he = ct_of("type = \"peters_he\", harmonics = 0, max_power = 8", true);
  WARN(fmt::format("Caradonna-Tung: CT with tip loss: uniform momentum {:.5f} ({:+.1f} % vs measured 0.00459), Peters-He {:.5f} ({:+.1f} %); "
                   "uniform momentum without tip loss {:.5f}",
                   uniform, 100 * (uniform / 0.00459 - 1), peters_he, 100 * (peters_he / 0.00459 - 1), uniform_no_loss));
  CHECK(uniform < uniform_no_loss);
  CHECK(std::abs(uniform / 0.00459 - 1) < 0.3);
  CHECK(std::abs(peters_he / 0.00459 - 1) < 0.3);
}

TEST_CASE("examples/hover_rotor, forward_flight_rotor and wind_tunnel_trim run; hover CT and CP beside blade-element momentum theory, 4P hub loads, trim residuals", "[examples]") {
  // hover_rotor: 4 rigid articulated blades from 20 % radius, linear twist. The closed form of
  // the first test with a root cutout r0 = 0.2 (Johnson sec. 2.4.1: the integrals from r0),
  //   CT = (sigma a / 2)[theta_0 (1 - r0^3)/3 + theta_tw (1 - r0^4)/4 - lambda (1 - r0^2)/2],
  // theta_0 the pitch at the centre of rotation; lambda = sqrt(CT/2). The blades cone (beta0 ~ 3 deg)
  // and the section is exact: allowed 1 % on CT. forward_flight_rotor: the periodic solution
  // converges, and the 4-bladed rotor's fixed-frame thrust has a 4P part (the N/rev filter:
  // 1P, 2P and 3P cancel to round-off).
  const std::filesystem::path examples = std::filesystem::path(ROTORKIT_SOURCE_DIR) / "examples";
  rk::testing::TempFolder f("rotorkit-aeroelastic-examples");
  auto run = [&](const std::string& name) {
    const auto out = f.path / name;
    const auto r = rk::testing::run_command(ROTORKIT_CLI, fmt::format("-q run \"{}\" -o \"{}\"", (examples / name / (name + ".toml")).string(), out.string()));
    INFO(r.output);
    REQUIRE(r.code == 0);
    return out;
  };
  const auto hover = rk::testing::read_csv(run("hover_rotor") / "rotor_loads.csv");
  const double sigma = 4 * 0.53 / (pi * 8.18), a = 5.73, r0 = 0.2, t0 = 21.0 * pi / 180, ttw = -16.0 * pi / 180;
  double lambda = 0.05, ct = 0.0;
  for (int i = 0; i < 200; ++i) {
    ct = sigma * a / 2 * (t0 * (1 - std::pow(r0, 3)) / 3 + ttw * (1 - std::pow(r0, 4)) / 4 - lambda * (1 - r0 * r0) / 2);
    lambda = std::sqrt(ct / 2);
  }
  WARN(fmt::format("examples/hover_rotor: CT = {:.6f} (closed form with root cutout {:.6f}), CT/sigma = {:.4f}, CP = {:.6g}, FM = {:.3f}, thrust {:.0f} N",
                   hover.number(0, "ct"), ct, hover.number(0, "ct_sigma"), hover.number(0, "cp"), hover.number(0, "figure_of_merit"),
                   hover.number(0, "thrust")));
  CHECK(hover.number(0, "ct") == Approx(ct).epsilon(1e-2));
  const auto h = rk::testing::read_csv(run("forward_flight_rotor") / "rotor_harmonics.csv");
  double mean = 0.0, p4 = 0.0, low = 0.0;
  for (std::size_t row = 0; row < h.rows.size(); ++row) {
    if (h.text(row, "quantity") != "thrust") continue;
    const int k = static_cast<int>(h.number(row, "harmonic"));
    const double amp = h.number(row, "amplitude");
    if (k == 0) mean = amp;
    if (k == 4) p4 = amp;
    if (k >= 1 && k <= 3) low = std::max(low, amp);
  }
  WARN(fmt::format("examples/forward_flight_rotor: mean thrust {:.0f} N, 4P amplitude {:.1f} N, largest 1P-3P {:.1e} N", mean, p4, low));
  CHECK(mean > 0.0);
  CHECK(p4 > 1e-4 * mean);
  CHECK(low < 1e-8 * mean);  // identical blades: only multiples of 4P reach the hub
  // wind_tunnel_trim: the three controls meet CT/sigma = 0.07 and zero first-harmonic flapping.
  const auto trimmed = run("wind_tunnel_trim");
  const auto t = rk::testing::read_csv(trimmed / "trim.csv");
  int targets = 0;
  for (std::size_t row = 0; row < t.rows.size(); ++row)
    if (t.text(row, "quantity").rfind("target ", 0) == 0) {
      ++targets;
      CHECK(std::abs(t.number(row, "residual")) < 1e-6);
    }
  CHECK(targets == 3);
  const auto history = rk::testing::read_csv(trimmed / "trim_history.csv");
  WARN(fmt::format("examples/wind_tunnel_trim: {} trim iterations", history.rows.size()));
  CHECK(history.rows.size() <= 6);
}

TEST_CASE("initial_trim on the articulated rotor: controls beside the closed form, initial_trim.csv, bad input", "[trim]") {
  // The estimate of the FlapRotor (one blade, e = 0, gamma = 8, prescribed lambda = 0.03,
  // pitch through the swashplate) from what the model gives: the strips (40 segments), lift
  // slope and cd0 of simple_airloads, the flap inertia and frequency of flap_b1.ry, and how the
  // three controls set the pitch. With reverse_flow = false it is the closed form's theory
  // (Johnson ch. 5, as in the trim test above) but for the midpoint rule over the 40 segments:
  // allowed 0.1 % of theta0 on each control (measured below). With reverse flow (the default)
  // the estimate moves away from the closed form toward the trimmed model (docs/validation/trim.md).
  Session s;
  const double mu = 0.2, lambda = 0.03, target = 0.07, tw = -6.0 * pi / 180;
  FlapRotor r;
  r.gamma = 8.0, r.theta0 = 11.0 * pi / 180, r.theta_tw = tw, r.mu = mu, r.swashplate = true;
  r.inflow = fmt::format("type = \"prescribed_inflow\", lambda_0 = {}", lambda);
  auto estimate = [&](const std::string& extra, const std::string& thrust = "ct_sigma") {
    r.analyses = "[[analyses]]\ntype = \"initial_trim\"\ntargets = [\"" + thrust + "\", \"flap_b1.ry:1c\", \"flap_b1.ry:1s\"]\nvalues = [0.07, 0.0, 0.0]\n" + extra;
    return rk::testing::read_csv(s.run(r.toml(), "initial_trim") / "initial_trim.csv");
  };
  auto value = [&](const rk::testing::Csv& t, const std::string& q) {
    for (std::size_t row = 0; row < t.rows.size(); ++row)
      if (t.text(row, "quantity") == q) return t.number(row, "value");
    FAIL("initial_trim.csv has no row " << q);
    return 0.0;
  };
  const double a = r.a, D = 1 + 1.5 * mu * mu, c1 = 0.75 * (tw - lambda), A = 2 * target / a;
  const double t0 = (A - tw * (1 + mu * mu) / 4 + (4.0 / 3) * mu * mu * c1 / D + lambda / 2) / (1.0 / 3 + mu * mu / 2 - (4.0 / 3) * mu * mu / D);
  const double t1s = -(8.0 / 3) * mu * (t0 + c1) / D;
  const double beta0 = r.gamma / 2 * (t0 * (1 + mu * mu) / 4 + tw * (0.2 + mu * mu / 6) + mu * t1s / 3 - lambda / 3);
  const double t1c = (4.0 / 3) * mu * beta0 / (1 + mu * mu / 2);
  constexpr double deg = 180 / pi;
  for (bool reverse : {false, true}) {
    const auto t = estimate(reverse ? "" : "reverse_flow = false\n");
    const double got0 = r.theta0 + value(t, "control collective"), got1c = value(t, "control cyclic_cos"), got1s = value(t, "control cyclic_sin");
    WARN(fmt::format("initial_trim mu = {}{}: theta0 {:.4f} deg (closed form {:.4f}), theta1c {:.4f} ({:.4f}), theta1s {:.4f} ({:.4f}); "
                     "Lock number {:.6f}, nu {:.6f}, CT/sigma {:.6f}",
                     mu, reverse ? ", reverse flow" : "", got0 * deg, t0 * deg, got1c * deg, t1c * deg, got1s * deg, t1s * deg,
                     value(t, "lock_number"), value(t, "flap_frequency"), value(t, "ct_sigma")));
    CHECK(value(t, "lock_number") == Approx(r.gamma).epsilon(1e-9));  // the flap DOF's mass is I_b = m R^3 / 3
    CHECK(value(t, "flap_frequency") == Approx(1.0).epsilon(1e-9));   // e = 0, no spring: centrifugal stiffness I_b Omega^2
    CHECK(value(t, "ct_sigma") == Approx(target).epsilon(1e-9));
    if (!reverse) {
      CHECK(std::abs(got0 - t0) <= 1e-3 * t0);
      CHECK(std::abs(got1c - t1c) <= 1e-3 * t0);
      CHECK(std::abs(got1s - t1s) <= 1e-3 * t0);
    }
  }
  // A target the estimate does not model: one sentence.
  std::string m = "no error";
  try {
    estimate("", "h_force");
  } catch (const std::exception& e) {
    m = e.what();
  }
  INFO(m);
  CHECK(m.find("does not model the target 'h_force'") != std::string::npos);
}

TEST_CASE("trim from the initial estimate: the articulated rotor trims in at most 6 iterations for mu = 0 to 0.35", "[trim]") {
  // The FlapRotor (one blade, e = 0, gamma = 8, twist -6 deg, collective and cyclic through the
  // swashplate) with uniform momentum inflow, trimmed to CT/sigma = 0.07 and zero first-harmonic
  // flapping from the estimate (start = "estimate", the default). Small on purpose (it runs
  // under the sanitizers): 10 segments, 10 deg azimuth steps, periodicity 1e-7.
  Session s;
  for (double mu : {0.0, 0.1, 0.2, 0.3, 0.35}) {
    FlapRotor r;
    r.gamma = 8.0, r.theta0 = 11.0 * pi / 180, r.theta_tw = -6.0 * pi / 180, r.mu = mu, r.swashplate = true, r.segments = 10;
    r.inflow = "type = \"uniform_momentum\"";
    r.analyses =
        "[[analyses]]\ntype = \"trim\"\ntargets = [\"ct_sigma\", \"flap_b1.ry:1c\", \"flap_b1.ry:1s\"]\nvalues = [0.07, 0.0, 0.0]\n"
        "azimuth_step_deg = 10.0\nperiodicity_tolerance = 1e-7\nmax_periods = 40\noutputs = [\"flap_b1.ry\"]\nplots = false\n";
    const auto out = s.run(r.toml(), "trim_estimate");
    const auto h = rk::testing::read_csv(out / "trim_history.csv");
    const long iterations = static_cast<long>(h.rows.size());
    const double first = std::max({std::abs(h.number(0, "residual ct_sigma")) / 0.07, std::abs(h.number(0, "residual flap_b1.ry:1c")),
                                   std::abs(h.number(0, "residual flap_b1.ry:1s"))});
    WARN(fmt::format("trim from the estimate, mu = {}: {} iterations; first residuals CT/sigma {:+.2e} (relative), beta1c {:+.2e}, beta1s {:+.2e} rad; "
                     "estimate [{:.5f}, {:.5f}, {:.5f}], trimmed [{:.5f}, {:.5f}, {:.5f}] rad",
                     mu, iterations, h.number(0, "residual ct_sigma") / 0.07, h.number(0, "residual flap_b1.ry:1c"), h.number(0, "residual flap_b1.ry:1s"),
                     h.number(0, "collective"), h.number(0, "cyclic_cos"), h.number(0, "cyclic_sin"), h.number(h.rows.size() - 1, "collective"),
                     h.number(h.rows.size() - 1, "cyclic_cos"), h.number(h.rows.size() - 1, "cyclic_sin")));
    CHECK(first < 0.05);
    CHECK(iterations <= 6);
  }
}

// Linearisation by central differences: closed-form tangent of a hardening spring about its
// static equilibrium, the analytic-Jacobian check on a beam model, the state-space form.
#include <fmt/format.h>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <rotorkit/analysis.hpp>
#include <rotorkit/conformance.hpp>
#include <rotorkit/error.hpp>
#include <rotorkit/kernel/loader.hpp>
#include <rotorkit/kernel/testing.hpp>
#include <sstream>

namespace {

using rk::testing::read_csv;
using rk::testing::read_mtx;

// m x'' + c x' + k1 x + k3 x^3 = F on a scalar node, static equilibrium then linearisation.
std::string hardening(double F, const std::string& linearize) {
  return fmt::format(R"(
[[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = 2.0
[[elements]]
type = "damper"
nodes = ["a"]
c = 0.3
[[elements]]
type = "nonlinear_spring"
nodes = ["a"]
coefficients = [100.0, 0.0, 4000.0]
[[elements]]
type = "applied_load"
node = "a"
force = [{}, 0.0, 0.0]
[[analyses]]
type = "static"
[[analyses]]
type = "linearize"
{}
)",
                     F, linearize);
}

}  // namespace

TEST_CASE("linearize passes the conformance kit (declaration)") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

TEST_CASE("central differences give the closed-form tangent k1 + 3 k3 x0^2 of a hardening spring at its static equilibrium") {
  rk::testing::Session s;
  const double F = 30.0, k1 = 100.0, k3 = 4000.0;
  auto out = s.run(hardening(F, "check = true"));
  // x0: the real root of k3 x^3 + k1 x - F = 0 (Cardano, one real root since k1, k3 > 0).
  const double p = k1 / k3, qq = -F / k3, D = std::sqrt(qq * qq / 4 + p * p * p / 27);
  const double x0 = std::cbrt(-qq / 2 + D) + std::cbrt(-qq / 2 - D);
  const Eigen::MatrixXd K = read_mtx(out / "K.mtx"), C = read_mtx(out / "C.mtx"), M = read_mtx(out / "M.mtx");
  // Central differences with h = 1e-6 (1 + |x0|): truncation k3 h^2 ~ 4e-9 relative to K ~ 1e3
  // is 1e-11; round-off eps |R| / h ~ 1e-10 relative; 1e-8 covers both and the static solver's
  // tolerance on x0.
  CHECK(K(0, 0) == Approx(k1 + 3 * k3 * x0 * x0).epsilon(1e-8));
  WARN("hardening spring: K relative error " << std::abs(K(0, 0) / (k1 + 3 * k3 * x0 * x0) - 1));
  CHECK(C(0, 0) == Approx(0.3).epsilon(1e-8));
  CHECK(M(0, 0) == Approx(2.0).epsilon(1e-8));
  auto chk = read_csv(out / "linearize_check.csv");
  REQUIRE(chk.rows.size() == 3);
  for (std::size_t r = 0; r < 3; ++r) CHECK(chk.number(r, "relative_error") < 1e-8);
  // State space y = [x; x'], A = [0 1; -K/m -c/m].
  const Eigen::MatrixXd A = read_mtx(out / "A.mtx");
  REQUIRE(A.rows() == 2);
  CHECK(A(0, 1) == 1.0);
  CHECK(A(1, 0) == Approx(-K(0, 0) / M(0, 0)).epsilon(1e-12));  // same matrices, one division
  CHECK(A(1, 1) == Approx(-C(0, 0) / M(0, 0)).epsilon(1e-12));
}

TEST_CASE("the Jacobian check passes on a cantilever of linear beams and reports the worst entry") {
  rk::testing::Session s;
  std::string model = R"(
[[nodes]]
name = "n0"
[[nodes]]
name = "n1"
position = [0.5, 0.0, 0.0]
[[nodes]]
name = "n2"
position = [1.0, 0.0, 0.0]
[[elements]]
type = "linear_beam"
nodes = ["n0", "n1"]
EA = 1.0e8
EIy = 2.0e5
EIz = 3.0e5
GJ = 1.0e5
m = 5.0
ip = 0.1
[[elements]]
type = "linear_beam"
nodes = ["n1", "n2"]
EA = 1.0e8
EIy = 2.0e5
EIz = 3.0e5
GJ = 1.0e5
m = 5.0
ip = 0.1
[[constraints]]
type = "fix"
node = "n0"
[[analyses]]
type = "linearize"
check = true
format = "csv"
)";
  auto out = s.run(model);
  auto chk = read_csv(out / "linearize_check.csv");
  REQUIRE(chk.rows.size() == 3);
  // A linear element: central differences are exact up to round-off eps |K| |q-range| / h.
  for (std::size_t r = 0; r < 3; ++r) {
    CHECK(chk.number(r, "relative_error") < 1e-7);
    WARN("beam check, worst " << chk.text(r, "matrix") << " entry relative error " << chk.number(r, "relative_error"));
  }
  auto K = read_csv(out / "K.csv");
  CHECK(K.rows.size() == 12);
  CHECK(std::filesystem::exists(out / "A.csv"));
}

namespace {

// A one-DOF system R = k x + k3 x^3 whose "analytic" tangent forgets the cubic term: the check
// must catch it (what an element with a wrong Jacobian would do).
class WrongTangent final : public rk::testing::MockSystem {
 public:
  WrongTangent() : MockSystem({"a"}, Eigen::MatrixXd::Constant(1, 1, 10.0), Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1)) {
    elements = {"cubic 'wrong'"};
  }
  void residual(const rk::SystemState& s, Eigen::VectorXd& R) const override { R.setConstant(1, 10 * s.q[0] + 50 * std::pow(s.q[0], 3)); }
  void jacobians(const rk::SystemState& s, Eigen::VectorXd& R, rk::SystemJacobians& J) const override {
    MockSystem::jacobians(s, R, J);  // the tangent of the linear part only
    residual(s, R);
  }
};

}  // namespace

TEST_CASE("the Jacobian check reports a wrong analytic tangent: entry, both values, the elements there") {
  rk::Registry reg;
  rk::PluginLoader loader(reg);
  loader.load(ROTORKIT_PLUGIN_FILE);
  WrongTangent sys;
  rk::testing::MockContext ctx(sys);
  ctx.st.q[0] = 0.5;
  auto a = rk::testing::make_analysis(reg, "linearize", {{"check", true}});
  // Analytic 10 against 10 + 150 x^2 = 47.5 at x = 0.5.
  REQUIRE_THROWS_WITH(a->run(ctx), Catch::Contains("analytic K differs") && Catch::Contains("(a.q, a.q)") && Catch::Contains("47.5") &&
                                       Catch::Contains("cubic 'wrong'"));
  const auto& t = ctx.sink.tables.at("linearize_check");
  REQUIRE(t.rows.size() == 3);
  CHECK(std::get<double>(t.rows[0][4]) == Approx(47.5).epsilon(1e-9));
}

TEST_CASE("linearize rejects an unknown format with one sentence") {
  rk::testing::Session s;
  REQUIRE_THROWS_WITH(s.run(hardening(1.0, "format = \"netcdf\"")), Catch::Contains("format") && Catch::Contains("hdf5"));
}

namespace {

// Entries of <prefix>periodic_matrices.csv: (matrix, row, column) -> value per step.
std::map<std::string, std::vector<double>> periodic_entries(const rk::testing::Csv& t) {
  std::map<std::string, std::vector<double>> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    auto& v = out[t.text(r, "matrix") + ":" + t.text(r, "row") + ":" + t.text(r, "column")];
    const auto k = static_cast<std::size_t>(t.number(r, "step"));
    if (v.size() <= k) v.resize(k + 1, 0.0);
    v[k] = t.number(r, "value");
  }
  return out;
}

}  // namespace

// Mathieu oscillator m y'' + c y' + m w^2 (a - 2 q cos 2 w t) y = 0 (plugins/elements/mathieu;
// Abramowitz & Stegun 20.1.1 in tau = w t): along its period pi / w the linearised stiffness is
// K(t_k) = m w^2 (a - 2 q cos 2 w t_k), C = c, M = m; the average over equally spaced steps is
// m w^2 a exactly (the cosine sums to zero over N >= 2 equally spaced samples of its period).
TEST_CASE("linearize along a period: Mathieu stiffness a - 2q cos 2t at each step, average a") {
  rk::testing::Session s;
  const double a = 0.3, q = 0.7, w = 1.3, m = 2.0, c = 0.1;
  const std::string model = fmt::format(R"(
[[nodes]]
name = "y"
kind = "scalar"
[[elements]]
type = "mathieu"
node = "y"
a = {}
q = {}
omega = {}
mass = {}
damping = {}
[[analyses]]
type = "linearize"
along = "period"
period = {}
steps = 12
format = "csv"
)",
                                        a, q, w, m, c, std::numbers::pi / w);
  const auto out = s.run(model, "mathieu_period");
  const auto e = periodic_entries(read_csv(out / "periodic_matrices.csv"));
  const auto& K = e.at("K:y.q:y.q");
  REQUIRE(K.size() == 12);
  double worst = 0.0;
  for (int k = 0; k < 12; ++k) {
    const double t = std::numbers::pi / w * k / 12.0, exact = m * w * w * (a - 2 * q * std::cos(2 * w * t));
    worst = std::max(worst, std::abs(K[k] - exact) / (m * w * w * (a + 2 * q)));
    CHECK(e.at("C:y.q:y.q")[k] == Approx(c).epsilon(1e-8));
    CHECK(e.at("M:y.q:y.q")[k] == Approx(m).epsilon(1e-8));
  }
  std::cout << fmt::format("linearize along the period, Mathieu: worst relative error of K(t_k) {:.2e}\n", worst);
  // R is linear in y: the central difference is exact but for round-off eps |R| / h ~ 1e-10.
  CHECK(worst < 1e-8);
  // The same steps from the element's analytic Jacobians.
  std::string analytic = model;
  analytic.replace(analytic.find("steps = 12"), 10, "steps = 12\njacobians = \"analytic\"");
  const auto ea = periodic_entries(read_csv(s.run(analytic, "mathieu_period_analytic") / "periodic_matrices.csv"));
  for (int k = 0; k < 12; ++k) CHECK(ea.at("K:y.q:y.q")[k] == Approx(K[k]).epsilon(1e-9));
  auto Kavg = read_csv(out / "K_average.csv");
  CHECK(std::stod(Kavg.rows[0][1]) == Approx(m * w * w * a).epsilon(1e-8));
  auto sum = read_csv(out / "periodic_summary.csv");
  for (std::size_t r = 0; r < sum.rows.size(); ++r)
    if (sum.text(r, "matrix") == "K") CHECK(sum.number(r, "max_departure_from_average") == Approx(2 * q * m * w * w).epsilon(1e-8));
}

TEST_CASE("linearize along a period: a state that is not a constant solution is refused") {
  rk::testing::Session s;
  const std::string model = R"(
[[nodes]]
name = "y"
kind = "scalar"
[[elements]]
type = "mathieu"
node = "y"
a = 1.0
q = 0.5
[[analyses]]
type = "transient"
time_step = 0.01
end_time = 0.1
set_dofs = ["y.q"]
set_q = [0.1]
plots = false
[[analyses]]
type = "linearize"
along = "period"
period = 6.283185307179586
)";
  CHECK_THROWS_WITH(s.run(model, "moving"), Catch::Contains("is not a solution at t ="));
  CHECK_THROWS_WITH(s.run("[[nodes]]\nname = \"y\"\nkind = \"scalar\"\n[[elements]]\ntype = \"mathieu\"\nnode = \"y\"\n"
                          "[[analyses]]\ntype = \"linearize\"\nalong = \"period\"\n",
                          "noperiod"),
                    Catch::Contains("along = \"period\" needs the period: the model has no rotor subsystem"));
  CHECK_THROWS_WITH(s.run("[[nodes]]\nname = \"y\"\nkind = \"scalar\"\n[[elements]]\ntype = \"mathieu\"\nnode = \"y\"\n"
                          "[[analyses]]\ntype = \"linearize\"\nalong = \"period\"\nrotor_speed = 1.0\n",
                          "old_rotor_speed"),
                    Catch::Contains("old_rotor_speed.toml:10:") && Catch::Contains("'rotor_speed' is no longer a parameter"));
  CHECK_THROWS_WITH(s.run("[[nodes]]\nname = \"y\"\nkind = \"scalar\"\n[[elements]]\ntype = \"mathieu\"\nnode = \"y\"\n"
                          "[[analyses]]\ntype = \"linearize\"\nsteps = 4\n",
                          "stepsonly"),
                    Catch::Contains("are for along = \"period\""));
}

// Forced hardening oscillator m x'' + c x' + k1 x + k3 x^3 = F cos W t: its periodic orbit moves
// in the DOF, so the tangent stiffness along it is K(t) = k1 + 3 k3 x(t)^2 (the derivative of the
// spring law at the orbit's displacement). base = "integrated" integrates the orbit over the
// period from where the periodic analysis left it and linearises at each step.
TEST_CASE("linearize along a moving periodic solution: K(t_k) = k1 + 3 k3 x(t_k)^2 on the orbit of a forced hardening oscillator") {
  rk::testing::Session s;
  const double m = 2.0, c = 0.3, k1 = 100.0, k3 = 4000.0, F = 10.0, W = 5.0, T = 2 * std::numbers::pi / W;
  const std::string model = fmt::format(R"(
[[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = {}
[[elements]]
type = "damper"
nodes = ["a"]
c = {}
[[elements]]
type = "nonlinear_spring"
nodes = ["a"]
coefficients = [{}, 0.0, {}]
[[elements]]
type = "load_history"
node = "a"
shape = "harmonic"
amplitude = {}
omega = {}
[[analyses]]
type = "periodic"
method = "newmark"
period = {:.17g}
steps_per_period = 4000
periodicity_tolerance = 1e-11
[[analyses]]
type = "linearize"
along = "period"
period = {:.17g}
steps = 16
base = "integrated"
substeps = 64
# Newmark's orbit (the start) differs from the exact one by O(h^2) ~ 1e-6: RK4 from it closes to
# that level, not to round-off.
periodicity_tolerance = 1e-4
format = "csv"
)",
                                        m, c, k1, k3, F, W, T, T);
  const auto out = s.run(model, "duffing_orbit");
  const auto e = periodic_entries(read_csv(out / "periodic_matrices.csv"));
  const auto base = read_csv(out / "periodic_base.csv");
  const auto response = read_csv(out / "periodic_response.csv");  // 4000 samples of the last period
  const auto& K = e.at("K:a.q:a.q");
  REQUIRE(K.size() == 16);
  REQUIRE(base.rows.size() == 16);
  double worst_k = 0.0, worst_orbit = 0.0, amplitude = 0.0;
  for (std::size_t r = 0; r < response.rows.size(); ++r) amplitude = std::max(amplitude, std::abs(response.number(r, "a.q")));
  REQUIRE(amplitude > 0.01);  // a real orbit: the stiffness varies along it
  for (std::size_t k = 0; k < 16; ++k) {
    const double x = base.number(k, "q");
    worst_k = std::max(worst_k, std::abs(K[k] - (k1 + 3 * k3 * x * x)) / (k1 + 3 * k3 * amplitude * amplitude));
    CHECK(e.at("C:a.q:a.q")[k] == Approx(c).epsilon(1e-8));
    CHECK(e.at("M:a.q:a.q")[k] == Approx(m).epsilon(1e-8));
    // The orbit is periodic: step k is the periodic response's sample 250 k of the period before.
    worst_orbit = std::max(worst_orbit, std::abs(x - response.number(250 * k, "a.q")) / amplitude);
  }
  std::cout << fmt::format("linearize along a moving orbit: worst K(t_k) error {:.2e}, orbit vs Newmark's periodic response {:.2e}\n",
                           worst_k, worst_orbit);
  // Central differences of a cubic law: truncation k3 h^2 with h ~ 1e-6, round-off eps |R| / h.
  CHECK(worst_k < 1e-7);
  // RK4 (64 substeps per step) against Newmark with 4000 steps per period: Newmark's O(h^2) error.
  CHECK(worst_orbit < 1e-4);
  // The same state held constant is not a solution of the forced equations: refused.
  std::string held = model;
  held.replace(held.find("base = \"integrated\""), 19, "base = \"held\"      ");
  CHECK_THROWS_WITH(s.run(held, "duffing_held"), Catch::Contains("is not a solution at t ="));
}

TEST_CASE("linearize along a period, base = integrated: a start that is not on a periodic orbit is refused with one sentence") {
  rk::testing::Session s;
  CHECK_THROWS_WITH(
      s.run("[[nodes]]\nname = \"y\"\nkind = \"scalar\"\n[[elements]]\ntype = \"rigid_body_mass\"\nnode = \"y\"\nmass = 1.0\n"
            "[[elements]]\ntype = \"spring\"\nnodes = [\"y\"]\nk = 1.0\n[[elements]]\ntype = \"damper\"\nnodes = [\"y\"]\nc = 0.5\n"
            "[[elements]]\ntype = \"applied_load\"\nnode = \"y\"\nforce = [1.0, 0.0, 0.0]\n"
            "[[analyses]]\ntype = \"linearize\"\nalong = \"period\"\nperiod = 1.0\nbase = \"integrated\"\n",
            "not_periodic"),
      Catch::Contains("is not periodic"));
}

namespace {

// q of a scalar node in scalar_displacements.csv (node, q; prescribed nodes included).
double displacement(const std::filesystem::path& out, const std::string& node) {
  auto t = read_csv(out / "scalar_displacements.csv");
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (t.text(r, "node") == node) return t.number(r, "q");
  throw std::runtime_error("no node " + node + " in " + out.string());
}

// An actuator node prescribed by the fix constraint `actuator` (its value the control `command`,
// m), a spring k to the mass m on x, a damper c from x to ground:
//     m x'' + c x' + k (x - u) = 0,   so dR/du = -k at x and, in y = [x; x'], B_u = [0; k/m].
std::string actuated(double u, const std::string& analyses) {
  return fmt::format(R"(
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
type = "spring"
nodes = ["act", "x"]
k = 400.0
[[elements]]
type = "rigid_body_mass"
node = "x"
mass = 2.0
[[elements]]
type = "damper"
nodes = ["x"]
c = 3.0
[[controls]]
name = "command"
unit = "m"
value = {}
drives = ["actuator.values[0]"]
{}
)",
                     u, analyses);
}

}  // namespace

TEST_CASE("controls: a prescribed actuator displacement enters as dR/du = -k and B_u = [0; k/m]; static follows the control") {
  rk::testing::Session s;
  auto out = s.run(actuated(0.05, "[[analyses]]\ntype = \"static\"\n[[analyses]]\ntype = \"linearize\"\nformat = \"csv\"\n"));
  // The spring is the only stiffness: the static solution is x = u exactly (a linear solve).
  CHECK(displacement(out, "x") == Approx(0.05).epsilon(1e-12));
  auto G = read_csv(out / "Ru.csv"), Bu = read_csv(out / "Bu.csv"), controls = read_csv(out / "linear_controls.csv");
  REQUIRE(G.rows.size() == 1);
  // The residual is linear in u: central differences are exact to round-off eps |R| / h, with
  // |R| ~ k |u| = 20 N and h = 1e-6 (1 + 0.05): ~4e-9 N/m on 400; 1e-10 relative covers it.
  CHECK(G.number(0, "command") == Approx(-400.0).epsilon(1e-10));
  WARN("actuator: dR/du relative error " << std::abs(G.number(0, "command") / -400.0 - 1));
  REQUIRE(Bu.rows.size() == 2);
  CHECK(std::abs(Bu.number(0, "command")) < 1e-12);
  CHECK(Bu.number(1, "command") == Approx(400.0 / 2.0).epsilon(1e-10));
  CHECK(controls.text(0, "name") == "command");
  CHECK(controls.text(0, "unit") == "m");
  CHECK(controls.number(0, "value") == 0.05);
}

TEST_CASE("controls: a load and a spring coefficient as controls; -K^-1 dR/du equals the change of the static solution") {
  // Hardening spring k1 x + k3 x^3 = F with F = 30 N through the control "load" (drives the
  // applied force) and k3 = 1000 * "stiffening" (drives the cubic coefficient, written as 0).
  // R = k1 x + k3 x^3 - F: dR/dF = -1 and dR/d(stiffening) = 1000 x0^3 at the equilibrium x0.
  rk::testing::Session s;
  auto model = [](double F, double stiff) {
    return fmt::format(R"(
[[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = 2.0
[[elements]]
type = "nonlinear_spring"
name = "spring"
nodes = ["a"]
coefficients = [100.0, 0.0, 0.0]
[[elements]]
type = "applied_load"
name = "push"
node = "a"
[[controls]]
name = "load"
unit = "N"
value = {}
drives = ["push.force[0]"]
[[controls]]
name = "stiffening"
value = {}
drives = ["spring.coefficients[2]"]
gains = [1000.0]
[[analyses]]
type = "static"
[[analyses]]
type = "linearize"
format = "csv"
)",
                       F, stiff);
  };
  const double F = 30.0, k1 = 100.0, k3 = 4000.0;
  auto out = s.run(model(F, 4.0));
  const double p = k1 / k3, qq = -F / k3, D = std::sqrt(qq * qq / 4 + p * p * p / 27);
  const double x0 = std::cbrt(-qq / 2 + D) + std::cbrt(-qq / 2 - D);
  CHECK(displacement(out, "a") == Approx(x0).epsilon(1e-9));
  auto G = read_csv(out / "Ru.csv");
  // Both controls enter R linearly: exact to round-off (|R| / h ~ 30 eps / 1e-6 relative to 1).
  CHECK(G.number(0, "load") == Approx(-1.0).epsilon(1e-8));
  CHECK(G.number(0, "stiffening") == Approx(1000.0 * x0 * x0 * x0).epsilon(1e-8));
  // The implicit-function sensitivities dx/du = -K^-1 dR/du against two more static solutions
  // at u +- 1e-3 (their central difference is O(1e-6 relative) from the derivative, the cubic's
  // third derivative times 1e-6; tolerance 1e-5).
  auto Kc = read_csv(out / "K.csv");
  const double k_tangent = Kc.number(0, "a.q");
  auto x_at = [&](double f, double st) { return displacement(s.run(model(f, st)), "a"); };
  const double dx_dF = (x_at(F + 1e-3, 4.0) - x_at(F - 1e-3, 4.0)) / 2e-3;
  const double dx_ds = (x_at(F, 4.0 + 1e-3) - x_at(F, 4.0 - 1e-3)) / 2e-3;
  CHECK(-G.number(0, "load") / k_tangent == Approx(dx_dF).epsilon(1e-5));
  CHECK(-G.number(0, "stiffening") / k_tangent == Approx(dx_ds).epsilon(1e-5));
  WARN("controls: dx/dF relative difference " << std::abs(-G.number(0, "load") / k_tangent / dx_dF - 1) << ", dx/ds "
                                              << std::abs(-G.number(0, "stiffening") / k_tangent / dx_ds - 1) << ", dR/ds "
                                              << std::abs(G.number(0, "stiffening") / (1000.0 * x0 * x0 * x0) - 1));
}

TEST_CASE("controls: a collective control on the blade primitive drives every blade copy; a sweep sets a control's value") {
  // Three blades, each a pitch inertia on a torsion spring to its pitch horn, whose angle the
  // horn's fix constraint prescribes; `collective` drives that constraint on the blade
  // primitive, hence on all three copies: dR/du = -k at each blade's pitch DOF.
  const std::string model = R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
blades = 3
omega = 20.0
[[subsystems.primitives]]
name = "blade"
[[subsystems.primitives.nodes]]
name = "horn"
kind = "scalar"
[[subsystems.primitives.nodes]]
name = "pitch"
kind = "scalar"
[[subsystems.primitives.constraints]]
type = "fix"
name = "horn_angle"
node = "horn"
values = [0.0]
[[subsystems.primitives.elements]]
type = "spring"
nodes = ["horn", "pitch"]
k = 250.0
[[subsystems.primitives.elements]]
type = "rigid_body_mass"
node = "pitch"
mass = 0.5
[[controls]]
name = "collective"
unit = "rad"
value = 0.1
drives = ["horn_angle.values[0]"]
[[analyses]]
type = "static"
[[analyses]]
type = "linearize"
format = "csv"
)";
  rk::testing::Session s;
  auto out = s.run(model);
  for (int b = 1; b <= 3; ++b) CHECK(displacement(out, fmt::format("pitch_b{}", b)) == Approx(0.1).epsilon(1e-12));
  auto G = read_csv(out / "Ru.csv");
  REQUIRE(G.rows.size() == 3);
  for (std::size_t r = 0; r < 3; ++r) CHECK(G.number(r, "collective") == Approx(-250.0).epsilon(1e-10));
  // The sweep sets the control's value: the pitch follows it at every point.
  auto swept = s.run(model + "[sweep]\nparameter = \"collective.value\"\nvalues = [0.0, 0.2]\n", "swept");
  CHECK(std::abs(displacement(swept / "point_001", "pitch_b1")) < 1e-15);
  CHECK(displacement(swept / "point_002", "pitch_b3") == Approx(0.2).epsilon(1e-12));
}

TEST_CASE("controls: along a period dR/du is written at every step and averaged") {
  rk::testing::Session s;
  auto out = s.run(actuated(0.0, "[[analyses]]\ntype = \"linearize\"\nalong = \"period\"\nperiod = 1.0\nsteps = 4\nformat = \"csv\"\n"));
  auto G = read_csv(out / "Ru_average.csv");
  CHECK(G.number(0, "command") == Approx(-400.0).epsilon(1e-10));
  auto long_table = read_csv(out / "periodic_matrices.csv");
  int rows = 0;
  for (std::size_t r = 0; r < long_table.rows.size(); ++r)
    if (long_table.text(r, "matrix") == "Ru") {
      ++rows;
      CHECK(long_table.text(r, "column") == "command");
      CHECK(long_table.number(r, "value") == Approx(-400.0).epsilon(1e-10));
    }
  CHECK(rows == 4);
  CHECK(read_csv(out / "Bu_average.csv").number(1, "command") == Approx(200.0).epsilon(1e-10));
}

TEST_CASE("base = integrated with an algebraic DOF: a forced mass through a massless node, on the orbit floquet's shooting leaves") {
  // m a'' + c a' + k3 a^3 + k1 (a - b) = 0 and k1 (b - a) + k2 b = F cos W t with b massless: the
  // base is integrated by coordinate partitioning (b solved at every stage), so at each step
  // b = (k1 a + F cos W t) / (k1 + k2) and K_aa = k1 + 3 k3 a^2, K_ab = -k1, K_bb = k1 + k2.
  const double m = 2.0, c = 0.6, k1 = 300.0, k2 = 100.0, k3 = 1000.0, F = 20.0, W = 5.0, T = 2 * std::numbers::pi / W;
  rk::testing::Session s;
  const auto out = s.run(fmt::format(R"(
[[nodes]]
name = "a"
kind = "scalar"
[[nodes]]
name = "b"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = {}
[[elements]]
type = "damper"
nodes = ["a"]
c = {}
[[elements]]
type = "nonlinear_spring"
nodes = ["a"]
coefficients = [0.0, 0.0, {}]
[[elements]]
type = "spring"
nodes = ["a", "b"]
k = {}
[[elements]]
type = "spring"
nodes = ["b"]
k = {}
[[elements]]
type = "load_history"
node = "b"
shape = "harmonic"
amplitude = {}
omega = {}
[[analyses]]
type = "floquet"
period = {:.17g}
steps = 256
samples = 16
shooting_iterations = 10
[[analyses]]
type = "linearize"
along = "period"
period = {:.17g}
steps = 16
base = "integrated"
substeps = 16
state_space = false
format = "csv"
)",
                                     m, c, k3, k1, k2, F, W, T, T),
                         "massless_orbit");
  const auto e = periodic_entries(read_csv(out / "periodic_matrices.csv"));
  const auto base = read_csv(out / "periodic_base.csv");
  std::map<std::pair<long, std::string>, double> q;
  for (std::size_t r = 0; r < base.rows.size(); ++r) q[{std::lround(base.number(r, "step")), base.text(r, "dof")}] = base.number(r, "q");
  double worst_b = 0.0, worst_k = 0.0, amplitude = 0.0;
  for (long k = 0; k < 16; ++k) {
    const double a = q.at({k, "a.q"}), t = T * static_cast<double>(k) / 16;
    amplitude = std::max(amplitude, std::abs(a));
    worst_b = std::max(worst_b, std::abs(q.at({k, "b.q"}) - (k1 * a + F * std::cos(W * t)) / (k1 + k2)));
    worst_k = std::max(worst_k, std::abs(e.at("K:a.q:a.q")[k] - (k1 + 3 * k3 * a * a)) / (k1 + 3 * k3 * 0.0625));
    CHECK(e.at("K:a.q:b.q")[k] == Approx(-k1).epsilon(1e-8));
    CHECK(e.at("K:b.q:b.q")[k] == Approx(k1 + k2).epsilon(1e-8));
  }
  REQUIRE(amplitude > 0.2);  // 3 k3 a^2 ~ 2.3 k at the peak: strongly nonlinear
  WARN(fmt::format("linearize on a massless-node orbit: b vs closed form {:.2e} m, K_aa vs k1 + 3 k3 a^2 {:.2e} relative", worst_b, worst_k));
  CHECK(worst_b < 1e-12);  // the position level is solved by Newton to round-off at every stage
  CHECK(worst_k < 1e-7);   // central differences of a cubic law (truncation k3 h^2, round-off eps |R| / h)
}

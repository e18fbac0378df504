// rigid_blade: conformance, exact Jacobians in a moving frame, and the rigid articulated uniform
// blade: flap nu^2 = 1 + 3e/(2(1-e)) (+ K_beta/(I_beta Omega^2) with a flap spring), lag
// nu^2 = 3e/(2(1-e)), per rev squared (e.g. Johnson, "Rotorcraft Aeromechanics", 2013, ch. 9;
// Bramwell, Done & Balmford, "Helicopter Dynamics", 2001, ch. 8).
#include <cmath>
#include <map>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/conformance.hpp>
#include <rotorkit/element.hpp>
#include <rotorkit/kernel/loader.hpp>
#include <rotorkit/kernel/testing.hpp>
#include <rotorkit/registry.hpp>

using rk::testing::read_csv;
using rk::testing::Session;

namespace {

struct Context final : rk::BuildContext {
  std::map<std::string, rk::NodeInfo> nodes;
  std::string name = "test blade";
  const rk::NodeInfo& node(const std::string& n) const override { return nodes.at(n); }
  std::filesystem::path resolve_path(const std::string& p) const override { return p; }
  const std::string& instance_name() const override { return name; }
};

// The test blade's mass table (offset 0.3 m); `lumped`: the same blade given by its mass and its
// first and second moments about the hinge instead (exact integrals of the piecewise-linear
// table: Simpson's rule is exact for the cubic integrands).
const rk::RealMatrix test_table = {{0.3, 7.0}, {2.0, 5.0}, {4.5, 3.0}};

std::unique_ptr<rk::Element> blade(rk::Registry& registry, const std::string& hinge, bool lumped = false) {
  Context ctx;
  ctx.nodes["hub"] = {"hub", rk::NodeKind::six_dof, Eigen::Vector3d(0.1, -0.3, 0.2), "rotor"};
  ctx.nodes["beta"] = {"beta", rk::NodeKind::scalar, Eigen::Vector3d::Zero(), "rotor"};
  std::map<std::string, rk::ParamValue> v = {{"nodes", std::vector<std::string>{"hub", "beta"}},
                                             {"hinge", hinge},
                                             {"offset", 0.3},
                                             {"k", 800.0},
                                             {"c", 30.0},
                                             {"angle0", 0.05}};
  if (!lumped) {
    v["mass"] = test_table;
  } else {
    double moments[3] = {0, 0, 0};
    for (std::size_t i = 0; i + 1 < test_table.size(); ++i) {
      const double r0 = test_table[i][0], r1 = test_table[i + 1][0], m0 = test_table[i][1], m1 = test_table[i + 1][1];
      for (int k = 0; k < 3; ++k) {
        auto f = [&](double r) { return (m0 + (m1 - m0) * (r - r0) / (r1 - r0)) * std::pow(r - 0.3, k); };
        moments[k] += (r1 - r0) / 6 * (f(r0) + 4 * f(0.5 * (r0 + r1)) + f(r1));
      }
    }
    v["blade_mass"] = moments[0], v["first_moment"] = moments[1], v["second_moment"] = moments[2];
  }
  const auto& spec = registry.find("element", "rigid_blade").decl.params;
  return registry.create<rk::Element>("rigid_blade", rk::Params::from(spec, v), ctx);
}

Eigen::VectorXd residual(const rk::Element& e, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                         const rk::FrameMotion& f, rk::ElementResult* out = nullptr) {
  rk::ElementState s{q, qd, qdd, 0.0, 1.0, f};
  rk::ElementResult r;
  r.reset(7, out != nullptr);
  e.evaluate(s, r);
  if (out) *out = r;
  return r.residual;
}

// A spinning, accelerating frame, and a random state (seeded) at hinge angle `angle`: where the
// Jacobian and equivalence checks evaluate the element.
rk::FrameMotion moving_frame() {
  rk::FrameMotion f;
  f.omega = {0.4, -0.9, 12.0};
  f.omega_dot = {0.3, 0.1, -2.0};
  f.origin_acceleration = {0.5, 1.0, 9.81};
  return f;
}

void random_state(unsigned seed, double angle, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  q.resize(7), qd.resize(7), qdd.resize(7);
  for (int k = 0; k < 7; ++k) q[k] = 0.05 * u(rng), qd[k] = 0.5 * u(rng), qdd[k] = 3 * u(rng);
  q[6] = angle;
}

// One blade on a fixed hub; uniform mass per length 2 kg/m from the hinge at e R to R = 1 m.
std::string articulated(const std::string& hinge, double e, double omega, double k, double c, int blades = 1) {
  return fmt::format(R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
blades = {}
omega = {}
azimuth0 = 0.4
[[subsystems.nodes]]
name = "hub"
[[subsystems.constraints]]
type = "fix"
node = "hub"
[[subsystems.primitives]]
name = "blade"
[[subsystems.primitives.nodes]]
name = "angle"
kind = "scalar"
[[subsystems.primitives.elements]]
type = "rigid_blade"
nodes = ["hub", "angle"]
hinge = "{}"
offset = {}
mass = [[{}, 2.0], [1.0, 2.0]]
k = {}
c = {}
[[analyses]]
type = "static"
[[analyses]]
type = "eigen"
damped = true
modes = 6
)",
                     blades, omega, hinge, e, e, k, c);
}

}  // namespace

TEST_CASE("rigid_blade passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

TEST_CASE("rigid_blade: K, C, M are the exact derivatives of R in a rotating, accelerating frame, large hinge angles") {
  rk::Registry registry;
  rk::PluginLoader loader(registry);
  loader.load(ROTORKIT_PLUGIN_FILE);
  const rk::FrameMotion f = moving_frame();
  for (const std::string hinge : {"flap", "lag"}) {
    auto e = blade(registry, hinge);
    Eigen::VectorXd q, qd, qdd;
    random_state(3, 0.8, q, qd, qdd);  // a large hinge angle: the angle is exact
    rk::ElementResult base;
    residual(*e, q, qd, qdd, f, &base);
    for (int which = 0; which < 3; ++which) {
      Eigen::MatrixXd fd(7, 7);
      for (int k = 0; k < 7; ++k) {
        Eigen::VectorXd v[3] = {q, qd, qdd}, w[3] = {q, qd, qdd};
        const double h = 1e-6;
        v[which][k] += h, w[which][k] -= h;
        fd.col(k) = (residual(*e, v[0], v[1], v[2], f) - residual(*e, w[0], w[1], w[2], f)) / (2 * h);
      }
      const Eigen::MatrixXd& J = which == 0 ? base.K : which == 1 ? base.C : base.M;
      // h = 1e-6 central differences: truncation and round-off both below 1e-7 of max |J|.
      const double err = (J - fd).cwiseAbs().maxCoeff() / J.cwiseAbs().maxCoeff();
      INFO(hinge << " " << "KCM"[which] << ": max |J - FD| / max |J| = " << err);
      CHECK(err < 1e-7);
    }
  }
}

TEST_CASE("rigid articulated uniform blade: flap nu^2 = 1 + 3e/(2(1-e)) + K/(I Omega^2), lag nu^2 = 3e/(2(1-e)), damping c/(2I)") {
  // The rigid blade's equations are exact, so the only error is round-off in the eigensolver
  // (tolerance 1e-9). I_beta = m R^3 (1-e)^3 / 3 for the uniform blade of mass per length m.
  Session s;
  const double Omega = 25.0, m = 2.0;
  for (const double e : {0.0, 0.05, 0.1}) {
    const double I = m * std::pow(1 - e, 3) / 3;
    const double flap2 = 1 + 1.5 * e / (1 - e), lag2 = 1.5 * e / (1 - e);
    auto flap = read_csv(s.run(articulated("flap", e, Omega, 0.0, 0.0), "flap") / "modes.csv");
    CHECK(std::pow(flap.number(0, "omega_rad_per_s") / Omega, 2) == Approx(flap2).epsilon(1e-9));
    // A flap spring adds K / (I Omega^2); a damper gives sigma = -c / (2 I).
    const double K = 0.3 * I * Omega * Omega, c = 0.2 * I * Omega;
    auto sprung = read_csv(s.run(articulated("flap", e, Omega, K, c), "sprung") / "modes.csv");
    const double sigma = -c / (2 * I);
    CHECK(sprung.number(0, "sigma_per_s") == Approx(sigma).epsilon(1e-9));
    const double w = sprung.number(0, "omega_rad_per_s");
    CHECK((w * w + sigma * sigma) / (Omega * Omega) == Approx(flap2 + K / (I * Omega * Omega)).epsilon(1e-9));
    if (e == 0.0) continue;  // no lag stiffness without offset
    auto lag = read_csv(s.run(articulated("lag", e, Omega, 0.0, 0.0), "lag") / "modes.csv");
    CHECK(std::pow(lag.number(0, "omega_rad_per_s") / Omega, 2) == Approx(lag2).epsilon(1e-9));
  }
}

TEST_CASE("rigid_blade: the same blade at another azimuth or blade index has the same frequencies") {
  Session s;
  auto one = read_csv(s.run(articulated("flap", 0.05, 25.0, 100.0, 1.0), "one") / "modes.csv");
  auto four = read_csv(s.run(articulated("flap", 0.05, 25.0, 100.0, 1.0, 4), "four") / "modes.csv");
  REQUIRE(four.rows.size() >= 4);
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(four.number(k, "omega_rad_per_s") == Approx(one.number(0, "omega_rad_per_s")).epsilon(1e-9));
    CHECK(four.number(k, "sigma_per_s") == Approx(one.number(0, "sigma_per_s")).epsilon(1e-9));
  }
}

TEST_CASE("rigid_blade: a blade given by its mass and first and second moments about the hinge equals the same blade's mass table") {
  // The kinetic terms are quadratic in the distance from the hinge: M, S and I determine them
  // exactly. Residual and K, C, M at a random state in a rotating, accelerating frame, both hinges:
  // equal to round-off (1e-12 relative; the two quadratures sum in different orders).
  rk::Registry registry;
  rk::PluginLoader loader(registry);
  loader.load(ROTORKIT_PLUGIN_FILE);
  const rk::FrameMotion f = moving_frame();
  for (const std::string hinge : {"flap", "lag"}) {
    auto table = blade(registry, hinge), lumped = blade(registry, hinge, true);
    Eigen::VectorXd q, qd, qdd;
    random_state(5, 0.6, q, qd, qdd);
    rk::ElementResult a, b;
    residual(*table, q, qd, qdd, f, &a);
    residual(*lumped, q, qd, qdd, f, &b);
    auto rel = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) { return (x - y).cwiseAbs().maxCoeff() / y.cwiseAbs().maxCoeff(); };
    INFO(hinge << ": R " << rel(b.residual, a.residual) << ", K " << rel(b.K, a.K) << ", C " << rel(b.C, a.C) << ", M " << rel(b.M, a.M));
    CHECK(rel(b.residual, a.residual) < 1e-12);
    CHECK(rel(b.K, a.K) < 1e-12);
    CHECK(rel(b.C, a.C) < 1e-12);
    CHECK(rel(b.M, a.M) < 1e-12);
  }
}

TEST_CASE("rigid_blade: bad input is one clear sentence") {
  Session s;
  std::string bad = articulated("flap", 0.05, 25.0, 0.0, 0.0);
  bad.replace(bad.find("mass = [[0.05, 2.0]"), 19, "mass = [[0.01, 2.0]");
  CHECK_THROWS_WITH(s.run(bad, "bad"), Catch::Contains("lies inboard of the hinge"));
  // The moments of a mass distribution: I M >= S^2; one of the two ways of giving the mass.
  std::string moments = articulated("flap", 0.05, 25.0, 0.0, 0.0);
  const auto at = moments.find("mass = [[0.05, 2.0]");
  moments.replace(at, moments.find('\n', at) - at, "blade_mass = 1.9\nfirst_moment = 0.9\nsecond_moment = 0.1");
  CHECK_THROWS_WITH(s.run(moments, "bad_moments"), Catch::Contains("no mass distribution has these moments"));
  std::string both = articulated("flap", 0.05, 25.0, 0.0, 0.0);
  both.replace(both.find("mass = [[0.05, 2.0]"), 0, "blade_mass = 1.9\n");
  CHECK_THROWS_WITH(s.run(both, "bad_both"), Catch::Contains("not both"));
}

TEST_CASE("rigid_blade: at rest in a moving frame the hub carries the rigid body's inertial load, at any hinge angle") {
  // Hub force = M (Omega' x c + Omega x (Omega x c) + a0), c the blade's mass centre at angle beta.
  rk::Registry registry;
  rk::PluginLoader loader(registry);
  loader.load(ROTORKIT_PLUGIN_FILE);
  auto e = blade(registry, "flap");
  rk::FrameMotion f;
  f.omega = {0.4, -0.9, 12.0}, f.omega_dot = {0.3, 0.1, -2.0}, f.origin_acceleration = {0.5, 1.0, 9.81};
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7), zero = Eigen::VectorXd::Zero(7);
  const double beta = 0.6;
  q[6] = beta;
  const Eigen::VectorXd R = residual(*e, q, zero, zero, f);
  // Mass table [[0.3, 7], [2.0, 5], [4.5, 3]] from the hub at (0.1, -0.3, 0.2), hinge at 0.3.
  double M = 0, S = 0;  // mass and first moment about the hinge
  const double seg[2][4] = {{0.3, 2.0, 7.0, 5.0}, {2.0, 4.5, 5.0, 3.0}};
  for (const auto& sg : seg) {
    const double r0 = sg[0], r1 = sg[1], m0 = sg[2], m1 = sg[3], l = r1 - r0;
    M += 0.5 * (m0 + m1) * l;
    // integral of m(r) (r - 0.3) dr with m linear: exact by Simpson
    auto g = [&](double r) { return (m0 + (m1 - m0) * (r - r0) / l) * (r - 0.3); };
    S += l / 6 * (g(r0) + 4 * g(0.5 * (r0 + r1)) + g(r1));
  }
  const Eigen::Vector3d c = Eigen::Vector3d(0.1, -0.3, 0.2) + Eigen::Vector3d(0.3, 0, 0) + S / M * Eigen::Vector3d(std::cos(beta), 0, std::sin(beta));
  const Eigen::Vector3d expected = M * (f.omega_dot.cross(c) + f.omega.cross(f.omega.cross(c)) + f.origin_acceleration);
  CHECK((R.segment<3>(0) - expected).norm() < 1e-12 * expected.norm());
}

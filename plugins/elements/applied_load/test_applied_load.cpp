#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <rotorkit/conformance.hpp>
#include <rotorkit/element.hpp>
#include <rotorkit/kernel/testing.hpp>

namespace {

using rk::testing::Csv;

double value_at(const Csv& csv, const std::string& node, const std::string& col) {
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    if (csv.text(r, "node") == node) return csv.number(r, col);
  throw std::runtime_error("node missing: " + node);
}

Eigen::Vector3d vec(const Csv& csv, const std::string& node, int offset) {
  const char* names[6] = {"ux", "uy", "uz", "rx", "ry", "rz"};
  return {value_at(csv, node, names[offset]), value_at(csv, node, names[offset + 1]), value_at(csv, node, names[offset + 2])};
}

// A cantilever of `n` linear_beam elements from the origin along unit direction `x`, length L,
// clamped at n0; `extra` adds loads and analyses.
std::string cantilever(int n, double L, const Eigen::Vector3d& x, double EA, double EIy, double EIz, const std::string& extra) {
  std::string t;
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector3d p = x * (L * k / n);
    t += fmt::format("[[nodes]]\nname = \"n{}\"\nposition = [{}, {}, {}]\n", k, p.x(), p.y(), p.z());
  }
  for (int k = 0; k < n; ++k)
    t += fmt::format("[[elements]]\ntype = \"linear_beam\"\nnodes = [\"n{}\", \"n{}\"]\nEA = {}\nEIy = {}\nEIz = {}\nGJ = 1.0e5\n", k, k + 1,
                     EA, EIy, EIz);
  t += "[[constraints]]\ntype = \"fix\"\nnode = \"n0\"\n";
  return t + extra;
}

std::string chain(int n) {
  std::string s = "[";
  for (int k = 0; k <= n; ++k) s += fmt::format("{}\"n{}\"", k ? ", " : "", k);
  return s + "]";
}

// A BuildContext for building one element directly (time-function checks).
class OneNode final : public rk::BuildContext {
 public:
  const rk::NodeInfo& node(const std::string&) const override { return info_; }
  std::filesystem::path resolve_path(const std::string& p) const override { return p; }
  const std::string& instance_name() const override { return name_; }

 private:
  rk::NodeInfo info_{"a", rk::NodeKind::six_dof, Eigen::Vector3d::Zero(), "global"};
  std::string name_ = "load";
};

// The x component of the force of a unit-force load built from `values`, at time t.
struct Probe {
  rk::testing::Session session;
  std::unique_ptr<rk::Element> element;
  explicit Probe(std::map<std::string, rk::ParamValue> values) {
    values["node"] = std::string("a");
    values["force"] = std::vector<double>{1.0, 0.0, 0.0};
    const auto& spec = session.registry.find("element", "applied_load").decl.params;
    element = session.registry.create<rk::Element>("applied_load", rk::Params::from(spec, values), OneNode{});
  }
  double operator()(double t) const {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(6);
    rk::FrameMotion frame;
    rk::ElementState s{z, z, z, t, 1.0, frame};
    rk::ElementResult r;
    r.reset(6, false);
    element->evaluate(s, r);
    return -r.residual[0];
  }
};

}  // namespace

TEST_CASE("applied_load passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

// Euler-Bernoulli cantilever under a uniform line load w: tip deflection w L^4/(8 EI) and tip
// rotation w L^3/(6 EI) (Timoshenko & Gere, Mechanics of Materials, table of cantilever
// deflections). Cubic Hermite elements with consistent nodal loads reproduce the nodal values of
// the exact solution for any load (Tong, AIAA J. 7, 1969), so only round-off remains: 1e-9.
TEST_CASE("uniform line load on a cantilever: tip deflection w L^4/(8EI) and rotation w L^3/(6EI) exactly") {
  const double L = 2.0, EI = 3.0e5, w = 1500.0;
  rk::testing::Session session;
  auto out = session.run(cantilever(4, L, Eigen::Vector3d::UnitX(), 2.0e8, EI, 2 * EI,
                                    fmt::format("[[elements]]\ntype = \"applied_load\"\nnodes = {}\nline_load = [0.0, 0.0, {}]\n"
                                                "[[analyses]]\ntype = \"static\"\nmethod = \"linear\"\n",
                                                chain(4), -w)));
  auto disp = rk::testing::read_csv(out / "displacements.csv");
  const double d = w * std::pow(L, 4) / (8 * EI), r = w * std::pow(L, 3) / (6 * EI);
  CHECK(std::abs(value_at(disp, "n4", "uz") + d) <= 1e-9 * d);  // downward
  CHECK(std::abs(value_at(disp, "n4", "ry") - r) <= 1e-9 * r);  // theta_y = -dw/dx > 0
  // An interior node too: w x^2 (6L^2 - 4Lx + x^2) / (24 EI) at x = L/2.
  const double x = L / 2, dm = w * x * x * (6 * L * L - 4 * L * x + x * x) / (24 * EI);
  CHECK(std::abs(value_at(disp, "n2", "uz") + dm) <= 1e-9 * dm);
}

// Linearly varying load, zero at the root and p at the tip, on a skew cantilever (direction
// (0.6, 0.8, 0)) with axial, in-plane and out-of-plane components: bending tip deflection
// 11 p L^4/(120 EI), tip slope p L^3/(8 EI) (Timoshenko & Gere), axial tip displacement
// p_x L^2/(3 EA) (N(x) = p (L^2 - x^2)/(2L)). Nodally exact as above: 1e-9.
TEST_CASE("triangular line load on a skew cantilever: axial and both bending planes exact at the tip") {
  const double L = 1.5, EA = 4.0e7, EIy = 2.0e5, EIz = 5.0e5;
  const Eigen::Vector3d x(0.6, 0.8, 0.0), z = Eigen::Vector3d::UnitZ(), y = z.cross(x);
  const double px = 3000.0, py = -800.0, pz = 1200.0;
  const Eigen::Vector3d p = px * x + py * y + pz * z;
  rk::testing::Session session;
  auto out = session.run(cantilever(5, L, x, EA, EIy, EIz,
                                    fmt::format("[[elements]]\ntype = \"applied_load\"\nnodes = {}\nline_load = [0.0, 0.0, 0.0]\n"
                                                "line_load_end = [{}, {}, {}]\n[[analyses]]\ntype = \"static\"\nmethod = \"linear\"\n",
                                                chain(5), p.x(), p.y(), p.z())));
  auto disp = rk::testing::read_csv(out / "displacements.csv");
  const Eigen::Vector3d u = px * L * L / (3 * EA) * x + 11 * py * std::pow(L, 4) / (120 * EIz) * y + 11 * pz * std::pow(L, 4) / (120 * EIy) * z;
  // Rotation = (x cross d) times the slope along d.
  const Eigen::Vector3d th = py * std::pow(L, 3) / (8 * EIz) * x.cross(y) + pz * std::pow(L, 3) / (8 * EIy) * x.cross(z);
  CHECK((vec(disp, "n5", 0) - u).norm() <= 1e-9 * u.norm());
  CHECK((vec(disp, "n5", 3) - th).norm() <= 1e-9 * th.norm());
}

// Time functions, evaluated on the element: harmonic g = mean + A cos(2 pi f t + phase); table
// (linear: exact at midpoints; monotone cubic: through the data, held outside); step; ramp.
TEST_CASE("time functions: harmonic, table, step and ramp values") {
  const double mean = 0.25, A = 1.5, f = 3.0, phase = 0.4;
  Probe harmonic({{"time_function", std::string("harmonic")}, {"mean", mean}, {"amplitude", A}, {"frequency", f}, {"phase", phase}});
  for (double t : {0.0, 0.013, 0.1, 0.37, 2.5})
    CHECK(harmonic(t) == Approx(mean + A * std::cos(2 * std::numbers::pi * f * t + phase)).epsilon(1e-14).margin(1e-14));

  const rk::RealMatrix rows{{0.0, 0.0}, {1.0, 2.0}, {2.0, 2.5}, {4.0, 0.5}};
  Probe linear({{"time_function", std::string("table")}, {"table", rows}, {"interpolation", std::string("linear")}});
  CHECK(linear(0.5) == Approx(1.0).epsilon(1e-15));
  CHECK(linear(3.0) == Approx(1.5).epsilon(1e-15));
  CHECK(linear(-1.0) == 0.0);
  CHECK(linear(9.0) == 0.5);
  Probe cubic({{"time_function", std::string("table")}, {"table", rows}});
  for (const auto& row : rows) CHECK(cubic(row[0]) == Approx(row[1]).margin(1e-15));
  CHECK(cubic(9.0) == 0.5);
  // Monotone data between rows 0..2: no overshoot above 2.5 anywhere, and increasing there.
  double prev = -1.0, top = 0.0;
  for (double t = 0.0; t <= 2.0; t += 1e-3) {
    CHECK(cubic(t) >= prev - 1e-15);
    prev = cubic(t), top = std::max(top, prev);
  }
  CHECK(top <= 2.5 + 1e-15);

  Probe step({{"time_function", std::string("step")}, {"amplitude", 2.0}, {"start_time", 0.3}});
  CHECK(step(0.29) == 0.0);
  CHECK(step(0.3) == 2.0);
  Probe ramp({{"time_function", std::string("ramp")}, {"start_time", 0.2}, {"duration", 0.5}});
  CHECK(ramp(0.1) == 0.0);
  CHECK(ramp(0.45) == Approx(0.5).epsilon(1e-14));
  CHECK(ramp(5.0) == 1.0);
}

// Tip load -P z on a one-element cantilever (Hermite beam: exact for end loads).
//   global:   theta = c = P L^2/(2 EI), uz = -P L^3/(3 EI), ux = 0;
//   node:     F = (I + [theta x]) F0 = -P z - P theta x: same bending, ux = -P c L/EA;
//   follower: F = Rot_y(theta) F0 = -P (sin theta, 0, cos theta): Newton must reach the root of
//             theta = c cos theta (solved here), with uz = -P cos theta L^3/(3 EI),
//             ux = -P sin theta L/EA. A large c (0.6) makes this a genuinely nonlinear check
//             of the finite rotation and of its exact tangent (Newton converges to 1e-10).
// At a small load (c = 1e-5) the follower answer equals the fixed one to O(c^2).
TEST_CASE("follower and node-frame tip loads on a cantilever: closed-form equilibria, small-load limit equals the fixed load") {
  const double L = 1.2, EA = 5.0e6, EI = 4.0e4;
  auto run = [&](const std::string& frame, double P) {
    rk::testing::Session session;
    auto out = session.run(cantilever(1, L, Eigen::Vector3d::UnitX(), EA, EI, EI,
                                      fmt::format("[[elements]]\ntype = \"applied_load\"\nnode = \"n1\"\nframe = \"{}\"\nforce = [0.0, 0.0, {}]\n"
                                                  "[[analyses]]\ntype = \"static\"\nload_steps = 2\n",
                                                  frame, -P)));
    return rk::testing::read_csv(out / "displacements.csv");
  };
  const double P = 0.6 * 2 * EI / (L * L), c = P * L * L / (2 * EI);
  double th = c;
  for (int it = 0; it < 50; ++it) th -= (th - c * std::cos(th)) / (1 + c * std::sin(th));
  REQUIRE(std::abs(th - c * std::cos(th)) < 1e-15);

  auto fol = run("follower", P);
  CHECK(value_at(fol, "n1", "ry") == Approx(th).epsilon(1e-9));
  CHECK(value_at(fol, "n1", "uz") == Approx(-P * std::cos(th) * std::pow(L, 3) / (3 * EI)).epsilon(1e-9));
  CHECK(value_at(fol, "n1", "ux") == Approx(-P * std::sin(th) * L / EA).epsilon(1e-9));

  auto node = run("node", P);
  CHECK(value_at(node, "n1", "ry") == Approx(c).epsilon(1e-9));
  CHECK(value_at(node, "n1", "ux") == Approx(-P * c * L / EA).epsilon(1e-9));

  const double Ps = 1e-5 * 2 * EI / (L * L);
  auto small = run("follower", Ps);
  auto fixed = run("global", Ps);
  const double uz = -Ps * std::pow(L, 3) / (3 * EI);
  CHECK(value_at(fixed, "n1", "uz") == Approx(uz).epsilon(1e-12));
  CHECK(value_at(fixed, "n1", "ux") == 0.0);
  CHECK(std::abs(value_at(small, "n1", "uz") - uz) <= 1e-9 * std::abs(uz));  // 1 - cos theta = 5e-11
}

TEST_CASE("applied_load refuses inconsistent inputs in one sentence") {
  rk::testing::Session session;
  const std::string base = cantilever(1, 1.0, Eigen::Vector3d::UnitX(), 1e6, 1e4, 1e4, "");
  CHECK_THROWS_WITH(session.run(base + "[[elements]]\ntype = \"applied_load\"\nforce = [1.0, 0.0, 0.0]\n"),
                    Catch::Contains("give 'node' (a discrete load) or 'nodes'"));
  CHECK_THROWS_WITH(session.run(base + "[[elements]]\ntype = \"applied_load\"\nnodes = [\"n0\", \"n1\"]\nframe = \"follower\"\nline_load = [0.0, 0.0, 1.0]\n"),
                    Catch::Contains("frame = \"node\" and \"follower\" apply to a discrete load"));
  CHECK_THROWS_WITH(session.run(base + "[[elements]]\ntype = \"applied_load\"\nnode = \"n1\"\ntime_function = \"table\"\ntable = [[0.0, 1.0], [0.0, 2.0]]\n"),
                    Catch::Contains("must increase strictly"));
}

// Issue 18: a parameter of another time function (frequency with a step, start_time with a
// harmonic) was silently ignored; it is refused, saying which keys the chosen function uses.
TEST_CASE("applied_load refuses a time-function parameter that the chosen time function does not use") {
  rk::testing::Session session;
  const std::string base = cantilever(1, 1.0, Eigen::Vector3d::UnitX(), 1e6, 1e4, 1e4, "") +
                           "[[elements]]\ntype = \"applied_load\"\nname = \"tip\"\nnode = \"n1\"\nforce = [0.0, 0.0, 1.0]\n";
  CHECK_THROWS_WITH(session.run(base + "time_function = \"step\"\nfrequency = 2.0\n"),
                    Catch::Contains("element 'tip' (applied_load)") &&
                        Catch::Contains("'frequency' does not apply to time_function = \"step\", which uses 'amplitude', 'start_time'"));
  CHECK_THROWS_WITH(session.run(base + "time_function = \"harmonic\"\nfrequency = 2.0\nstart_time = 1.0\n"),
                    Catch::Contains("'start_time' does not apply to time_function = \"harmonic\""));
  CHECK_THROWS_WITH(session.run(base + "amplitude = 2.0\n"), Catch::Contains("'amplitude' does not apply to time_function = \"constant\" (g = 1)"));
  CHECK_THROWS_WITH(session.run(base + "time_function = \"ramp\"\ntable = [[0.0, 1.0], [1.0, 2.0]]\n"),
                    Catch::Contains("'table' does not apply to time_function = \"ramp\""));
  CHECK_NOTHROW(session.run(base + "time_function = \"ramp\"\namplitude = 2.0\nstart_time = 0.1\nduration = 0.5\n[[analyses]]\ntype = \"static\"\n"));
}

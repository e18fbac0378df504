#include <catch2/catch.hpp>
#include <cmath>
#include <Eigen/Geometry>
#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

namespace {

using rk::testing::Csv;

Eigen::Matrix<double, 6, 1> six(const Csv& csv, const std::string& node) {
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    if (csv.text(r, "node") == node) {
      Eigen::Matrix<double, 6, 1> v;
      const char* names[6] = {"ux", "uy", "uz", "rx", "ry", "rz"};
      for (int k = 0; k < 6; ++k) v[k] = csv.number(r, names[k]);
      return v;
    }
  throw std::runtime_error("node missing: " + node);
}

}  // namespace

// Two-gear train: theta2 = n theta1 through a linear_mpc; J1 on shaft 1, J2 and a torsional
// spring k to ground on shaft 2. Energy: T = (J1 + n^2 J2) theta1'^2 / 2, V = k n^2 theta1^2 / 2,
// so omega^2 = k n^2 / (J1 + n^2 J2) (e.g. Den Hartog, Mechanical Vibrations, geared systems).
TEST_CASE("two-gear train through linear_mpc gives omega^2 = k n^2 / (J1 + n^2 J2)") {
  const double J1 = 0.8, J2 = 0.05, k = 2.0e4, n = 3.5;
  rk::testing::Session session;
  auto out = session.run(fmt::format(R"(
[[nodes]]
name = "shaft1"
kind = "scalar"
[[nodes]]
name = "shaft2"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "shaft1"
mass = {J1}
[[elements]]
type = "rigid_body_mass"
node = "shaft2"
mass = {J2}
[[elements]]
type = "spring"
nodes = ["shaft2"]
k = {k}
[[constraints]]
type = "linear_mpc"
name = "gear_mesh"
nodes = ["shaft2", "shaft1"]
dofs = ["q", "q"]
coefficients = [1.0, {mn}]
[[analyses]]
type = "eigen"
)", fmt::arg("J1", J1), fmt::arg("J2", J2), fmt::arg("k", k), fmt::arg("mn", -n)));
  auto modes = rk::testing::read_csv(out / "modes.csv");
  REQUIRE(modes.rows.size() == 1);
  const double omega = std::sqrt(k * n * n / (J1 + n * n * J2));
  CHECK(std::abs(modes.number(0, "omega_rad_per_s") - omega) <= 1e-12 * omega);  // 1 DOF: round-off only
}

// Geared drive trains from gear constraints, shaft springs and inertias on scalar nodes (shaft
// angles). Referred to the driving shaft through theta_driven = -/+ n theta_driving, a driven
// inertia J counts n^2 J and a driven shaft spring n^2 k (Den Hartog, Mechanical Vibrations, 4th
// ed., sec. 5.2, geared systems). Free-free two-inertia train J1 | gear | k | J2:
//     omega^2 = k' (J1 + J2') / (J1 J2'),  J2' = n^2 J2, k' = n^2 k;
// three-inertia train J1 -k1- J2 | gear | k2 -J3 (engine, transmission, rotor): with J3' = n^2 J3,
// k2' = n^2 k2, the free-free chain gives  A w^4 - B w^2 + C = 0,
//     A = J1 J2 J3',  B = k1 J3' (J1 + J2) + k2' J1 (J2 + J3'),  C = k1 k2' (J1 + J2 + J3').
namespace {
std::vector<double> elastic_frequencies(const Csv& modes) {
  std::vector<double> w;
  for (std::size_t r = 0; r < modes.rows.size(); ++r)
    if (modes.number(r, "omega_rad_per_s") > 1e-3) w.push_back(modes.number(r, "omega_rad_per_s"));
  return w;
}
}  // namespace

TEST_CASE("geared two-inertia train: the torsional frequency equals the closed form") {
  const double J1 = 0.6, J2 = 40.0, k = 3.0e4, n = 0.25;
  rk::testing::Session session;
  for (const char* reversed : {"false", "true"}) {
    auto out = session.run(fmt::format(R"(
[[nodes]]
name = "engine"
kind = "scalar"
[[nodes]]
name = "gear_out"
kind = "scalar"
[[nodes]]
name = "rotor"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "engine"
mass = {J1}
[[elements]]
type = "rigid_body_mass"
node = "rotor"
mass = {J2}
[[elements]]
type = "spring"
name = "shaft"
nodes = ["gear_out", "rotor"]
k = {k}
[[constraints]]
type = "gear"
nodes = ["engine", "gear_out"]
ratio = {n}
reversed = {rev}
[[analyses]]
type = "eigen"
)", fmt::arg("J1", J1), fmt::arg("J2", J2), fmt::arg("k", k), fmt::arg("n", n), fmt::arg("rev", reversed)));
    const auto w = elastic_frequencies(rk::testing::read_csv(out / "modes.csv"));
    REQUIRE(w.size() == 1);
    const double J2r = n * n * J2, kr = n * n * k, expect = std::sqrt(kr * (J1 + J2r) / (J1 * J2r));
    WARN(fmt::format("geared two-inertia train (reversed = {}): {:.15g} rad/s vs {:.15g}, relative {:.1e}", reversed, w[0], expect,
                     std::abs(w[0] / expect - 1)));
    CHECK(std::abs(w[0] - expect) <= 1e-10 * expect);
  }
}

TEST_CASE("geared three-inertia train (engine, transmission, rotor): both torsional frequencies equal the closed form") {
  const double J1 = 0.5, J2 = 2.0, J3 = 900.0, k1 = 8.0e3, k2 = 6.0e5, n = 1.0 / 15.0;
  rk::testing::Session session;
  // Undamped: the free train's singular K is shifted (sigma = -1e-6 max K_ii / max M_ii), which
  // leaves ~1e-10 of the elastic frequencies; damped (QZ on the state space): round-off.
  for (const char* damped : {"false", "true"}) {
    auto out = session.run(fmt::format(R"(
[[nodes]]
name = "engine"
kind = "scalar"
[[nodes]]
name = "transmission"
kind = "scalar"
[[nodes]]
name = "mast"
kind = "scalar"
[[nodes]]
name = "rotor"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "engine"
mass = {J1}
[[elements]]
type = "rigid_body_mass"
node = "transmission"
mass = {J2}
[[elements]]
type = "rigid_body_mass"
node = "rotor"
mass = {J3}
[[elements]]
type = "spring"
name = "engine_shaft"
nodes = ["engine", "transmission"]
k = {k1}
[[elements]]
type = "spring"
name = "rotor_shaft"
nodes = ["mast", "rotor"]
k = {k2}
[[constraints]]
type = "gear"
name = "main_gearbox"
nodes = ["transmission", "mast"]
ratio = {n}
reversed = true
[[analyses]]
type = "eigen"
damped = {damped}
)", fmt::arg("J1", J1), fmt::arg("J2", J2), fmt::arg("J3", J3), fmt::arg("k1", k1), fmt::arg("k2", k2), fmt::arg("n", n), fmt::arg("damped", damped)));
    auto w = elastic_frequencies(rk::testing::read_csv(out / "modes.csv"));
    REQUIRE(w.size() == 2);
    std::sort(w.begin(), w.end());
    const double J3r = n * n * J3, k2r = n * n * k2;
    const double A = J1 * J2 * J3r, B = k1 * J3r * (J1 + J2) + k2r * J1 * (J2 + J3r), C = k1 * k2r * (J1 + J2 + J3r);
    const double d = std::sqrt(B * B - 4 * A * C);
    const double expect[2] = {std::sqrt((B - d) / (2 * A)), std::sqrt((B + d) / (2 * A))};
    for (int i = 0; i < 2; ++i) {
      WARN(fmt::format("geared three-inertia train mode {} (damped = {}): {:.15g} rad/s vs {:.15g}, relative {:.1e}", i + 1, damped,
                       w[static_cast<std::size_t>(i)], expect[i], std::abs(w[static_cast<std::size_t>(i)] / expect[i] - 1)));
      CHECK(std::abs(w[static_cast<std::size_t>(i)] - expect[i]) <= (damped[0] == 't' ? 1e-12 : 1e-9) * expect[i]);
    }
  }
}

TEST_CASE("a gear on a translational DOF is refused with file:line; rotations of six-DOF nodes are accepted") {
  rk::testing::Session session;
  const std::string model = R"(
[[nodes]]
name = "a"
[[nodes]]
name = "b"
position = [1.0, 0.0, 0.0]
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = 1.0
inertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
[[elements]]
type = "rigid_body_mass"
node = "b"
mass = 1.0
inertia = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
[[elements]]
type = "spring"
nodes = ["b"]
kind = "rotational"
k = 100.0
[[constraints]]
type = "fix"
node = "a"
dofs = ["ux", "uy", "uz", "rx", "ry"]
[[constraints]]
type = "fix"
node = "b"
dofs = ["ux", "uy", "uz", "ry", "rz"]
[[constraints]]
type = "gear"
name = "bevel"
nodes = ["a", "b"]
dofs = ["rz", "DOF"]
ratio = 2.0
[[analyses]]
type = "eigen"
)";
  const std::string bad = std::string(model).replace(model.find("\"DOF\""), 5, "\"ux\"");
  const int line = static_cast<int>(std::count(bad.begin(), bad.begin() + static_cast<std::ptrdiff_t>(bad.find("type = \"gear\"")), '\n'));  // its [[constraints]] line
  CHECK_THROWS_WITH(session.run(bad, "gear_ux"), Catch::Contains(fmt::format("gear_ux.toml:{}", line)) &&
                                                     Catch::Contains("a gear meshes rotations, but the driven DOF 'b.ux' is a translation"));
  // Bevel pair a.rz -> b.rx at n = 2: J = Izz_a + n^2 Ixx_b = 5, k' = n^2 k = 400 about a.rz.
  auto out = session.run(std::string(model).replace(model.find("\"DOF\""), 5, "\"rx\""), "gear_rx");
  const auto w = elastic_frequencies(rk::testing::read_csv(out / "modes.csv"));
  REQUIRE(w.size() == 1);
  CHECK(std::abs(w[0] - std::sqrt(80.0)) <= 1e-12 * std::sqrt(80.0));
}

// A chain of three rigid links from a support to a tip: the support reactions must equal the
// tip load and its moment about the support (statics of a rigid body), and every node must move
// as the support does (u = u_A + theta_A x r). The support is six springs of stiffness ks to
// ground, so the reactions are -ks q_A and the springs' deflections give them exactly.
TEST_CASE("rigid-link chain transmits a tip load to the exact support reactions") {
  const double ks = 1.0e6;
  const Eigen::Vector3d xA(0.2, -0.1, 0.0), xB(1.0, 0.0, 0.5), xC(2.0, 1.0, 0.5), xD(3.0, 1.5, -0.2);
  const Eigen::Vector3d F(10.0, -20.0, 30.0), M(1.0, 2.0, -3.0);
  std::string springs;
  const char* axes[3] = {"[1.0, 0.0, 0.0]", "[0.0, 1.0, 0.0]", "[0.0, 0.0, 1.0]"};
  for (const char* kind : {"translational", "rotational"})
    for (auto* a : axes)
      springs += fmt::format("[[elements]]\ntype = \"spring\"\nnodes = [\"A\"]\nkind = \"{}\"\ndirection = {}\nk = {}\n", kind, a, ks);
  auto pos = [](const Eigen::Vector3d& x) { return fmt::format("[{}, {}, {}]", x.x(), x.y(), x.z()); };
  rk::testing::Session session;
  auto out = session.run(fmt::format(R"(
[[nodes]]
name = "A"
position = {}
[[nodes]]
name = "B"
position = {}
[[nodes]]
name = "C"
position = {}
[[nodes]]
name = "D"
position = {}
{}
[[elements]]
type = "applied_load"
node = "D"
force = {}
moment = {}
[[constraints]]
type = "rigid_link"
master = "A"
slaves = ["B"]
[[constraints]]
type = "rigid_link"
master = "B"
slaves = ["C"]
[[constraints]]
type = "rigid_link"
master = "C"
slaves = ["D"]
[[analyses]]
type = "static"
method = "linear"
)", pos(xA), pos(xB), pos(xC), pos(xD), springs, pos(F), pos(M)));
  auto disp = rk::testing::read_csv(out / "displacements.csv");
  const auto qA = six(disp, "A");
  const Eigen::Vector3d reaction_force = -ks * qA.head<3>(), reaction_moment = -ks * qA.tail<3>();
  const Eigen::Vector3d exact_force = -F, exact_moment = -(M + (xD - xA).cross(F));
  // One linear solve of a 6-DOF system with entries ~1e6 and lever arms ~3 m: round-off ~1e-13.
  CHECK((reaction_force - exact_force).norm() <= 1e-10 * F.norm());
  CHECK((reaction_moment - exact_moment).norm() <= 1e-10 * exact_moment.norm());
  for (auto [name, x] : {std::pair{"B", xB}, std::pair{"C", xC}, std::pair{"D", xD}}) {
    const auto q = six(disp, name);
    const Eigen::Vector3d u = qA.head<3>() + qA.tail<3>().cross(x - xA);
    CHECK((q.head<3>() - u).norm() <= 1e-12 * u.norm());
    CHECK((q.tail<3>() - qA.tail<3>()).norm() <= 1e-12 * qA.tail<3>().norm());
  }
}

namespace {

// Cantilever of two beams joined at x = L1 by a hinge about y (coincident nodes) with a
// rotational spring kh across it, tip load P along z.
std::string hinged_cantilever(const std::string& joint, double L1, double L2, double EI, double kh, double P) {
  return fmt::format(R"(
[[nodes]]
name = "n0"
[[nodes]]
name = "n1"
position = [{L1}, 0.0, 0.0]
[[nodes]]
name = "n1h"
position = [{L1}, 0.0, 0.0]
[[nodes]]
name = "n2"
position = [{L}, 0.0, 0.0]
[[elements]]
type = "linear_beam"
nodes = ["n0", "n1"]
EA = 1.0e9
EIy = {EI}
EIz = {EI}
GJ = 1.0e5
[[elements]]
type = "linear_beam"
nodes = ["n1h", "n2"]
EA = 1.0e9
EIy = {EI}
EIz = {EI}
GJ = 1.0e5
[[elements]]
type = "spring"
nodes = ["n1", "n1h"]
kind = "rotational"
direction = [0.0, 1.0, 0.0]
k = {kh}
[[elements]]
type = "applied_load"
node = "n2"
force = [0.0, 0.0, {P}]
[[constraints]]
type = "fix"
node = "n0"
{joint}
[[analyses]]
type = "static"
method = "linear"
)", fmt::arg("L1", L1), fmt::arg("L", L1 + L2), fmt::arg("EI", EI), fmt::arg("kh", kh), fmt::arg("P", P), fmt::arg("joint", joint));
}

}  // namespace

// Superposition of cantilever end-load formulas (Timoshenko & Gere, Mechanics of Materials):
// beam 1 carries shear P and moment P L2 at its end; the hinge spring turns by P L2 / kh; beam 2
// is a cantilever from the hinge. Cubic Hermite beams are exact for end loads.
TEST_CASE("hinge and released_dofs release one rotation: hinged cantilever tip deflection is exact") {
  const double L1 = 1.2, L2 = 0.8, EI = 2.0e4, kh = 3.0e3, P = 150.0;
  const double w1 = P * L1 * L1 * L1 / (3 * EI) + P * L2 * L1 * L1 / (2 * EI);
  const double t1 = P * L1 * L1 / (2 * EI) + P * L2 * L1 / EI;
  const double tip = w1 + (t1 + P * L2 / kh) * L2 + P * L2 * L2 * L2 / (3 * EI);
  rk::testing::Session session;
  for (const std::string joint : {"[[constraints]]\ntype = \"hinge\"\nnodes = [\"n1\", \"n1h\"]\naxis = [0.0, 2.0, 0.0]\n",
                                  "[[constraints]]\ntype = \"released_dofs\"\nnodes = [\"n1\", \"n1h\"]\nreleased = [\"ry\"]\n"}) {
    auto disp = rk::testing::read_csv(session.run(hinged_cantilever(joint, L1, L2, EI, kh, P)) / "displacements.csv");
    INFO(joint);
    CHECK(six(disp, "n2")[2] == Approx(tip).epsilon(1e-9));  // exact elements: round-off only
    CHECK(std::abs(six(disp, "n1h")[4] - six(disp, "n1")[4]) == Approx(P * L2 / kh).epsilon(1e-9));
    CHECK(six(disp, "n1h")[2] == Approx(six(disp, "n1")[2]).epsilon(1e-12));
  }
}

TEST_CASE("a hinge about a skew axis keeps the rotation normal to it continuous") {
  // Same cantilever, hinge axis in the x-y plane at 30 degrees: the rotation jump lies along it.
  rk::testing::Session session;
  const Eigen::Vector3d axis(std::cos(0.5236), std::sin(0.5236), 0.0);
  auto disp = rk::testing::read_csv(
      session.run(hinged_cantilever(fmt::format("[[constraints]]\ntype = \"hinge\"\nnodes = [\"n1\", \"n1h\"]\naxis = [{}, {}, 0.0]\n", axis.x(),
                                                axis.y()),
                                    1.0, 1.0, 1.0e4, 1.0e3, 10.0)) /
      "displacements.csv");
  const Eigen::Vector3d jump = six(disp, "n1h").tail<3>() - six(disp, "n1").tail<3>();
  CHECK(jump.norm() > 1e-4);
  CHECK((jump - jump.dot(axis) * axis).norm() <= 1e-12 * jump.norm());
}

TEST_CASE("redundant and contradictory constraints on rigid links are reported by name") {
  const std::string base = R"(
[[nodes]]
name = "A"
[[nodes]]
name = "B"
position = [1.0, 0.0, 0.0]
[[elements]]
type = "rigid_body_mass"
node = "B"
mass = 1.0
[[constraints]]
type = "fix"
node = "A"
[[constraints]]
type = "rigid_link"
name = "link"
master = "A"
slaves = ["B"]
[[analyses]]
type = "eigen"
)";
  rk::testing::Session session;
  CHECK_THROWS_WITH(session.run(base + "[[constraints]]\ntype = \"fix\"\nname = \"again\"\nnode = \"B\"\ndofs = [\"uy\"]\n"),
                    Catch::Contains("again") && Catch::Contains("redundant"));
  CHECK_THROWS_WITH(session.run(base + "[[constraints]]\ntype = \"fix\"\nname = \"clash\"\nnode = \"B\"\ndofs = [\"uy\"]\nvalues = [0.1]\n"),
                    Catch::Contains("clash") && Catch::Contains("contradicts"));
}

TEST_CASE("hinge on nodes apart and rigid_link on scalar nodes are refused in one sentence") {
  rk::testing::Session session;
  CHECK_THROWS_WITH(session.run(R"(
[[nodes]]
name = "a"
[[nodes]]
name = "b"
position = [0.0, 0.1, 0.0]
[[constraints]]
type = "hinge"
nodes = ["a", "b"]
axis = [0.0, 0.0, 1.0]
)"),
                    Catch::Contains("are 0.1 m apart"));
  CHECK_THROWS_WITH(session.run(R"(
[[nodes]]
name = "a"
[[nodes]]
name = "s"
kind = "scalar"
[[constraints]]
type = "rigid_link"
master = "a"
slaves = ["s"]
)"),
                    Catch::Contains("'s' is a scalar node"));
}

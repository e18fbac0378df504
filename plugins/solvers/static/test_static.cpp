#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

namespace {

using rk::testing::Csv;

// Reactions of a node as (force, moment) from reactions.csv.
Eigen::Matrix<double, 6, 1> reactions(const Csv& csv, const std::string& node) {
  Eigen::Matrix<double, 6, 1> r = Eigen::Matrix<double, 6, 1>::Constant(std::nan(""));
  const char* names[6] = {"ux", "uy", "uz", "rx", "ry", "rz"};
  for (std::size_t row = 0; row < csv.rows.size(); ++row)
    if (csv.text(row, "node") == node)
      for (int k = 0; k < 6; ++k)
        if (csv.text(row, "dof") == names[k]) r[k] = csv.number(row, "reaction");
  return r;
}

std::string pos(const Eigen::Vector3d& v) { return fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z()); }

// n linear_beam elements n0..n_n along x, length L; `extra` adds constraints, loads, analyses.
std::string beam(int n, double L, const std::string& extra) {
  std::string t;
  for (int k = 0; k <= n; ++k) t += fmt::format("[[nodes]]\nname = \"n{}\"\nposition = [{}, 0.0, 0.0]\n", k, L * k / n);
  for (int k = 0; k < n; ++k)
    t += fmt::format("[[elements]]\ntype = \"linear_beam\"\nnodes = [\"n{}\", \"n{}\"]\nEA = 1.0e8\nEIy = 2.0e5\nEIz = 3.0e5\nGJ = 1.0e5\n", k, k + 1);
  return t + extra;
}

}  // namespace

// Statics of a clamped cantilever (rigid-body equilibrium of the whole beam): the root carries
// R_F = -F and R_M = -(M + r x F), r = L x from the root to the tip; for F = -P z that is
// uz: +P and ry: -P L. Exact up to the round-off of one solve: 1e-10 relative.
TEST_CASE("static writes reactions: a cantilever tip load gives root reactions F and F L exactly") {
  const double L = 2.5;
  const Eigen::Vector3d F(120.0, -300.0, -900.0), M(40.0, -25.0, 60.0), r(L, 0.0, 0.0);
  rk::testing::Session session;
  auto out = session.run(beam(3, L, fmt::format("[[constraints]]\ntype = \"fix\"\nnode = \"n0\"\n"
                                                "[[elements]]\ntype = \"applied_load\"\nnode = \"n3\"\nforce = {}\nmoment = {}\n"
                                                "[[analyses]]\ntype = \"static\"\nmethod = \"linear\"\n",
                                                pos(F), pos(M))));
  auto csv = rk::testing::read_csv(out / "reactions.csv");
  REQUIRE(csv.rows.size() == 6);  // only the fixed DOFs of n0
  const auto R = reactions(csv, "n0");
  const Eigen::Vector3d RF = -F, RM = -(M + r.cross(F));
  CHECK((R.head<3>() - RF).norm() <= 1e-10 * F.norm());
  CHECK((R.tail<3>() - RM).norm() <= 1e-10 * RM.norm());
  CHECK(R[2] == Approx(900.0).epsilon(1e-10));
  CHECK(R[4] == Approx(-(M.y() + 900.0 * L)).epsilon(1e-10));  // ry: -(M_y + P L), P = 900 N downward
}

// Propped cantilever under a uniform load w (statically indeterminate): clamped-end reaction
// 5 w L / 8 and moment w L^2 / 8, prop reaction 3 w L / 8 (Timoshenko & Gere, Mechanics of
// Materials, propped cantilever). Hermite elements with consistent loads are nodally exact, so
// the redundant reaction comes out to round-off: 1e-9.
TEST_CASE("static reactions of a propped cantilever under a uniform load: 5wL/8, wL^2/8 and 3wL/8") {
  const double L = 3.0, w = 2000.0;
  rk::testing::Session session;
  auto out = session.run(beam(4, L, fmt::format("[[constraints]]\ntype = \"fix\"\nnode = \"n0\"\n"
                                                "[[constraints]]\ntype = \"fix\"\nnode = \"n4\"\ndofs = [\"uy\", \"uz\", \"rx\"]\n"
                                                "[[elements]]\ntype = \"applied_load\"\nnodes = [\"n0\", \"n1\", \"n2\", \"n3\", \"n4\"]\n"
                                                "line_load = [0.0, 0.0, {}]\n[[analyses]]\ntype = \"static\"\nmethod = \"linear\"\n",
                                                -w)));
  auto csv = rk::testing::read_csv(out / "reactions.csv");
  REQUIRE(csv.rows.size() == 9);
  const auto root = reactions(csv, "n0"), prop = reactions(csv, "n4");
  CHECK(root[2] == Approx(5 * w * L / 8).epsilon(1e-9));
  CHECK(root[4] == Approx(-w * L * L / 8).epsilon(1e-9));  // moment about +y opposing the sag
  CHECK(prop[2] == Approx(3 * w * L / 8).epsilon(1e-9));
  CHECK(std::abs(root[0]) + std::abs(root[1]) + std::abs(root[3]) + std::abs(root[5]) + std::abs(prop[1]) + std::abs(prop[3]) <= 1e-9 * w * L);
}

// A clamped cantilever whose tip carries a chain of two rigid links (skew lever arms) with the
// load at the last slave: the root reactions are those of the rigid body, R_F = -F,
// R_M = -(M + (x_load - x_root) x F) (the links transmit the lever arm exactly). 1e-10.
TEST_CASE("static reactions through a rigid_link chain: the root carries the load and its full lever arm") {
  const double L = 1.0;
  const Eigen::Vector3d xa(1.4, 0.5, -0.3), xb(2.1, -0.4, 0.8), F(-250.0, 400.0, -700.0), M(30.0, 0.0, -45.0);
  rk::testing::Session session;
  auto out = session.run(beam(2, L, fmt::format("[[nodes]]\nname = \"a\"\nposition = {}\n[[nodes]]\nname = \"b\"\nposition = {}\n"
                                                "[[constraints]]\ntype = \"fix\"\nnode = \"n0\"\n"
                                                "[[constraints]]\ntype = \"rigid_link\"\nmaster = \"n2\"\nslaves = [\"a\"]\n"
                                                "[[constraints]]\ntype = \"rigid_link\"\nmaster = \"a\"\nslaves = [\"b\"]\n"
                                                "[[elements]]\ntype = \"applied_load\"\nnode = \"b\"\nforce = {}\nmoment = {}\n"
                                                "[[analyses]]\ntype = \"static\"\nmethod = \"linear\"\n",
                                                pos(xa), pos(xb), pos(F), pos(M))));
  auto csv = rk::testing::read_csv(out / "reactions.csv");
  REQUIRE(csv.rows.size() == 6);  // slaved DOFs follow free DOFs: they are not supports
  const auto R = reactions(csv, "n0");
  const Eigen::Vector3d RM = -(M + xb.cross(F));
  CHECK((R.head<3>() + F).norm() <= 1e-10 * F.norm());
  CHECK((R.tail<3>() - RM).norm() <= 1e-10 * RM.norm());
}

TEST_CASE("static writes no reactions file when nothing is prescribed") {
  rk::testing::Session session;
  auto out = session.run(R"(
[[nodes]]
name = "x"
kind = "scalar"
[[elements]]
type = "spring"
nodes = ["x"]
k = 100.0
[[elements]]
type = "applied_load"
node = "x"
force = [5.0, 0.0, 0.0]
[[analyses]]
type = "static"
)");
  CHECK(std::filesystem::exists(out / "scalar_displacements.csv"));
  CHECK(!std::filesystem::exists(out / "reactions.csv"));
}

// Starting at an exact equilibrium whose residual is round-off: the ground-resonance rotor of
// examples/ground_resonance (rigid lag-hinged blades on a hub, no loads) with 3 and 5 blades. At
// the zero state the blades' centrifugal pulls on the hub (S Omega^2 = 2000 N each) cancel only to
// round-off, |R0| ~ 5e-13 N, and every Newton iterate stays at that level; a test relative to |R0|
// alone never passed (50 iterations, "did not converge"). With the floor tol * F (F = sum |K_ij| l_j
// ~ 2e3 here) it converges, and the equilibrium is the zero state to round-off: |q| <= 1e-12
// (m at the mast, rad at the hinges; the round-off response is ~5e-16).
TEST_CASE("static converges when it starts at an exact equilibrium with a round-off residual (balanced 3- and 5-bladed rotor)") {
  std::ifstream in(std::filesystem::path(ROTORKIT_SOURCE_DIR) / "../../../examples/ground_resonance/ground_resonance.toml");
  REQUIRE(in);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string example = buf.str();
  REQUIRE(example.find("blades = 4") != std::string::npos);
  for (int N : {3, 5}) {
    INFO(N << " blades");
    std::string model = example.substr(0, example.find("[[analyses]]")) + "[[analyses]]\ntype = \"static\"\n";
    model.replace(model.find("blades = 4"), 10, fmt::format("blades = {}", N));
    rk::testing::Session session;
    std::filesystem::path out;
    REQUIRE_NOTHROW(out = session.run(model));
    const auto mast = rk::testing::read_csv(out / "displacements.csv");
    for (std::size_t r = 0; r < mast.rows.size(); ++r)
      for (const char* c : {"ux", "uy", "uz", "rx", "ry", "rz"}) CHECK(std::abs(mast.number(r, c)) <= 1e-12);
    const auto lag = rk::testing::read_csv(out / "scalar_displacements.csv");
    REQUIRE(static_cast<int>(lag.rows.size()) == N);
    for (std::size_t r = 0; r < lag.rows.size(); ++r) CHECK(std::abs(lag.number(r, "q")) <= 1e-12);
  }
}

// Issue 18: Newton's settings written for method = "linear" were silently ignored.
TEST_CASE("static refuses Newton settings for method = linear") {
  rk::testing::Session session;
  const std::string model = beam(1, 1.0, "[[constraints]]\ntype = \"fix\"\nnode = \"n0\"\n[[analyses]]\ntype = \"static\"\nmethod = \"linear\"\n");
  for (const char* key : {"load_steps = 4\n", "max_iterations = 3\n", "tolerance = 1e-6\n"})
    CHECK_THROWS_WITH(session.run(model + key), Catch::Contains("analysis 'static_1' (static)") && Catch::Contains("does not apply to method = \"linear\""));
  CHECK_NOTHROW(session.run(model));
}

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/testing.hpp>

namespace {

using rk::testing::Csv;

// The reference computations use dynamic-size matrices only: every fixed size (3x3, 4x4, 8x8)
// instantiates Eigen's decompositions anew, which cost ~25 s of compile CPU in this file.
Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  std::copy(v.begin(), v.end(), out.data());
  return out;
}

double value_at(const Csv& csv, const std::string& node, const std::string& col) {
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    if (csv.text(r, "node") == node) return csv.number(r, col);
  throw std::runtime_error("node missing: " + node);
}

void write(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
}

// Bulk-data lines with fields padded to their columns: small field (8 characters), large field
// (the name and '*' continuations take 8, the data fields 16).
std::string small(const std::vector<std::string>& f) {
  std::string out;
  for (const auto& x : f) out += fmt::format("{:<8}", x);
  return out + "\n";
}
std::string large(const std::vector<std::string>& f) {
  std::string out = fmt::format("{:<8}", f[0]);
  for (std::size_t k = 1; k < f.size(); ++k) out += fmt::format("{:>16}", f[k]);
  return out + "\n";
}

// A hand-written NASTRAN punch file: a symmetric stiffness (IFO = 6, upper triangle only) in
// large-field format with D exponents, a mass in small-field format with a continuation and an
// implicit exponent, a load in free field. Grids 101 (components 1 and 3) and 102 (component 3).
const std::string punch = "$ hand-written DMIG test deck\n" + small({"DMIG", "KAAX", "0", "6", "2", "0"}) +
                          large({"DMIG*", "KAAX", "101", "1", ""}) + large({"*", "101", "1", "2.000000000D+05", ""}) +
                          large({"DMIG*", "KAAX", "101", "3", ""}) + large({"*", "101", "1", "-5.000000000D+04", ""}) +
                          large({"*", "101", "3", "3.000000000D+05", ""}) + large({"DMIG*", "KAAX", "102", "3", ""}) +
                          large({"*", "101", "3", "-1.000000000D+05", ""}) + large({"*", "102", "3", "1.500000000D+05", ""}) +
                          small({"DMIG", "MAAX", "0", "6", "2", "0"}) + small({"DMIG", "MAAX", "101", "1", "", "101", "1", "4.0"}) +
                          small({"DMIG", "MAAX", "101", "3", "", "101", "3", "4.0"}) +
                          small({"DMIG", "MAAX", "102", "3", "", "101", "3", "0.5", "", "+M1"}) + small({"+M1", "102", "3", "2.+0"}) +
                          "DMIG,PAX,0,9,2,0,,,1\nDMIG,PAX,1,0,,101,1,100.,,102,3,-250.0\n";

std::string dmig_model(const std::string& file) {
  return fmt::format(R"(
[[nodes]]
name = "g101"
[[nodes]]
name = "g102"
position = [1.0, 0.0, 0.0]
[[elements]]
type = "direct_matrix"
name = "airframe"
dmig_file = "{}"
K_name = "KAAX"
M_name = "maax"
P_name = "PAX"
grids = [101, 102]
grid_nodes = ["g101", "g102"]
[[constraints]]
type = "fix"
node = "g101"
dofs = ["uy", "rx", "ry", "rz"]
[[constraints]]
type = "fix"
node = "g102"
dofs = ["ux", "uy", "rx", "ry", "rz"]
[[analyses]]
type = "static"
method = "linear"
[[analyses]]
type = "eigen"
)", file);
}

}  // namespace

TEST_CASE("direct_matrix passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

// The deck's matrices written out by hand: the static solution K u = P and the eigenvalues of
// K phi = omega^2 M phi must come back from the run (DMIG parsing, mirroring, DOF mapping).
TEST_CASE("DMIG punch file: stiffness, mass and load read from small, large and free field cards") {
  rk::testing::Session session;
  write(session.folder() / "airframe.pch", punch);
  auto out = session.run(dmig_model("airframe.pch"));
  Eigen::MatrixXd K(3, 3), M(3, 3);  // order: 101.ux, 101.uz, 102.uz
  K << 2e5, -5e4, 0, -5e4, 3e5, -1e5, 0, -1e5, 1.5e5;
  M << 4, 0, 0, 0, 4, 0.5, 0, 0.5, 2;
  const Eigen::VectorXd P = vec({100, 0, -250}), u = K.lu().solve(P);
  auto disp = rk::testing::read_csv(out / "displacements.csv");
  const Eigen::VectorXd got = vec({value_at(disp, "g101", "ux"), value_at(disp, "g101", "uz"), value_at(disp, "g102", "uz")});
  CHECK((got - u).norm() <= 1e-12 * u.norm());  // one 3x3 solve: round-off
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  auto modes = rk::testing::read_csv(out / "modes.csv");
  REQUIRE(modes.rows.size() == 3);
  for (int j = 0; j < 3; ++j) CHECK(modes.number(j, "omega_rad_per_s") == Approx(std::sqrt(es.eigenvalues()[j])).epsilon(1e-10));
}

TEST_CASE("malformed DMIG and Matrix Market files are refused with the file and line") {
  rk::testing::Session session;
  // Wrong column count: the second term of a column has G and C but no value.
  write(session.folder() / "short.pch", small({"DMIG", "KAAX", "0", "6", "2", "0"}) + small({"DMIG", "KAAX", "101", "1", "", "101", "1", "2.0E5"}) +
                                            small({"+", "101", "3"}));
  CHECK_THROWS_WITH(session.run(dmig_model("short.pch")), Catch::Contains("short.pch:3:") && Catch::Contains("term fields"));
  // Declared symmetric (IFO = 6) but (101 3, 101 1) differs from (101 1, 101 3).
  write(session.folder() / "asym.pch", small({"DMIG", "KAAX", "0", "6", "2", "0"}) + small({"DMIG", "KAAX", "101", "1", "", "101", "1", "2.0E5"}) +
                                           small({"+", "101", "3", "-5.E4"}) + small({"DMIG", "KAAX", "101", "3", "", "101", "1", "-4.E4"}));
  CHECK_THROWS_WITH(session.run(dmig_model("asym.pch")),
                    Catch::Contains("asym.pch:4:") && Catch::Contains("declared symmetric") && Catch::Contains("line 3"));
  // A grid that the model does not map.
  write(session.folder() / "grid.pch", small({"DMIG", "KAAX", "0", "6", "2", "0"}) + small({"DMIG", "KAAX", "101", "1", "", "999", "1", "2.0E5"}));
  CHECK_THROWS_WITH(session.run(dmig_model("grid.pch")), Catch::Contains("grid.pch:2:") && Catch::Contains("grid 999"));

  const std::string mm_model = R"(
[[nodes]]
name = "s"
kind = "scalar"
[[nodes]]
name = "t"
kind = "scalar"
[[elements]]
type = "direct_matrix"
dofs = ["s.q", "t.q"]
K_file = "k.mtx"
)";
  write(session.folder() / "k.mtx", "%%MatrixMarket matrix coordinate real symmetric\n% comment\n2 2 3\n1 1 4.0\n2 1\n2 2 3.0\n");
  CHECK_THROWS_WITH(session.run(mm_model), Catch::Contains("k.mtx:5:") && Catch::Contains("has 2 columns; expected 3"));
  write(session.folder() / "k.mtx", "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 4.0\n1 2 -1.0\n");
  CHECK_THROWS_WITH(session.run(mm_model), Catch::Contains("k.mtx:4:") && Catch::Contains("above the diagonal"));
  write(session.folder() / "k.mtx", "%%MatrixMarket matrix array real general\n3 3\n1\n2\n3\n4\n5\n6\n7\n8\n9\n");
  CHECK_THROWS_WITH(session.run(mm_model), Catch::Contains("is 3x3 but 'dofs' needs 2x2"));
  // Issue 18 (mtx_unclear_noloc_104, dmig_leftover_253): an entry of 1e308 is finite, but K q and
  // the solvers' norms overflow with it; it is refused at its line.
  write(session.folder() / "k.mtx", "%%MatrixMarket matrix array real general\n2 2\n1e308\n0\n0\n1\n");
  CHECK_THROWS_WITH(session.run(mm_model), Catch::Contains("k.mtx:3: 1e+308 is larger in magnitude than 1e+100, the largest entry accepted"));
  write(session.folder() / "huge.pch", small({"DMIG", "KAAX", "0", "6", "2", "0"}) + small({"DMIG", "KAAX", "101", "1", "", "101", "1", "-1.E308"}));
  CHECK_THROWS_WITH(session.run(dmig_model("huge.pch")), Catch::Contains("huge.pch:2: DMIG 'KAAX': -1e+308 is larger in magnitude than 1e+100"));
}

TEST_CASE("Matrix Market coordinate-symmetric and array matrices equal the same matrices inline") {
  rk::testing::Session session;
  write(session.folder() / "k.mtx", "%%MatrixMarket matrix coordinate real symmetric\n2 2 3\n1 1 4.0e3\n2 1 -1.0e3\n2 2 3.0e3\n");
  write(session.folder() / "m.mtx", "%%MatrixMarket matrix array real general\n2 2\n2.0\n0.25\n0.25\n1.0\n");
  auto model = [](const std::string& matrices) {
    return R"(
[[nodes]]
name = "s"
kind = "scalar"
[[nodes]]
name = "t"
kind = "scalar"
[[elements]]
type = "direct_matrix"
dofs = ["s.q", "t.q"]
)" + matrices + "\n[[analyses]]\ntype = \"eigen\"\n";
  };
  auto a = rk::testing::read_csv(session.run(model("K_file = \"k.mtx\"\nM_file = \"m.mtx\""), "files") / "modes.csv");
  auto b = rk::testing::read_csv(
      session.run(model("K = [[4.0e3, -1.0e3], [-1.0e3, 3.0e3]]\nM = [[2.0, 0.25], [0.25, 1.0]]"), "inline") / "modes.csv");
  REQUIRE(a.rows.size() == 2);
  for (int j = 0; j < 2; ++j) CHECK(a.number(j, "omega_rad_per_s") == b.number(j, "omega_rad_per_s"));
}

namespace {

// A modal fuselage: three modes with interface shapes at node "attach" (uz, ry), a spring k from
// attach (z) to a mass m at node "mass". DOFs not in the model are fixed.
struct ModalCase {
  double f[3] = {3.0, 7.5, 12.0}, mm[3] = {120.0, 45.0, 30.0}, zeta[3] = {0.02, 0.01, 0.03};
  double phi_z[3] = {1.0, -0.6, 0.35}, phi_ry[3] = {0.1, 0.8, -0.5};
  double k = 4.0e4, m = 15.0;
};

std::string modal_model(const ModalCase& c, const std::string& extra) {
  return fmt::format(R"(
[[nodes]]
name = "attach"
[[nodes]]
name = "mass"
position = [0.0, 0.0, -0.5]
[[elements]]
type = "direct_matrix"
name = "fuselage"
form = "modal"
dofs = ["attach.uz", "attach.ry"]
frequencies = [{}, {}, {}]
modal_masses = [{}, {}, {}]
damping_ratios = [{}, {}, {}]
mode_shapes = [[{}, {}, {}], [{}, {}, {}]]
[[elements]]
type = "spring"
nodes = ["attach", "mass"]
direction = [0.0, 0.0, 1.0]
k = {}
[[elements]]
type = "rigid_body_mass"
node = "mass"
mass = {}
[[constraints]]
type = "fix"
node = "attach"
dofs = ["ux", "uy", "rx", "rz"]
[[constraints]]
type = "fix"
node = "mass"
dofs = ["ux", "uy", "rx", "ry", "rz"]
{}
)", c.f[0], c.f[1], c.f[2], c.mm[0], c.mm[1], c.mm[2], c.zeta[0], c.zeta[1], c.zeta[2], c.phi_z[0], c.phi_z[1], c.phi_z[2], c.phi_ry[0],
                     c.phi_ry[1], c.phi_ry[2], c.k, c.m, extra);
}

}  // namespace

// The same system assembled by hand in (eta1, eta2, eta3, w_mass): M = diag(m_j, m),
// C = diag(2 zeta_j omega_j m_j, 0), K = diag(omega_j^2 m_j) + k b b^T with b = (-phi_z, 1).
TEST_CASE("modal direct_matrix coupled by a spring to a mass reproduces the hand-assembled eigenvalues to 1e-10") {
  ModalCase c;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(4, 4), C = Eigen::MatrixXd::Zero(4, 4), M = Eigen::MatrixXd::Zero(4, 4);
  const Eigen::VectorXd b = vec({-c.phi_z[0], -c.phi_z[1], -c.phi_z[2], 1.0});
  for (int j = 0; j < 3; ++j) {
    const double w = 2 * std::numbers::pi * c.f[j];
    M(j, j) = c.mm[j], C(j, j) = 2 * c.zeta[j] * w * c.mm[j], K(j, j) = w * w * c.mm[j];
  }
  M(3, 3) = c.m;
  K += c.k * b * b.transpose();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(8, 8);
  A.topRightCorner(4, 4).setIdentity();
  A.bottomLeftCorner(4, 4) = -M.inverse() * K;
  A.bottomRightCorner(4, 4) = -M.inverse() * C;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  std::vector<std::complex<double>> exact;
  for (int i = 0; i < 8; ++i)
    if (es.eigenvalues()[i].imag() > 0) exact.push_back(es.eigenvalues()[i]);
  std::sort(exact.begin(), exact.end(), [](auto x, auto y) { return x.imag() < y.imag(); });
  REQUIRE(exact.size() == 4);

  rk::testing::Session session;
  auto out = session.run(modal_model(c, "[[analyses]]\ntype = \"eigen\"\ndamped = true\n"));
  auto modes = rk::testing::read_csv(out / "modes.csv");
  REQUIRE(modes.rows.size() == 4);
  for (int j = 0; j < 4; ++j) {
    INFO("mode " << j + 1);
    // QZ on a 15-state pencil with infinite eigenvalues (the multipliers): backward stable,
    // eigenvalues of this well-separated spectrum accurate to ~1e-13 relative.
    CHECK(std::abs(modes.number(j, "omega_rad_per_s") - exact[j].imag()) <= 1e-10 * std::abs(exact[j]));
    CHECK(std::abs(modes.number(j, "sigma_per_s") - exact[j].real()) <= 1e-10 * std::abs(exact[j]));
  }
}

// The undamped path on the same model: K is indefinite (multipliers) and node "attach" is massless
// (a spring and the modal tie only); eigen condenses both out, leaving the symmetric definite
// problem of the hand-assembled (eta, w) system: omega^2 = eig(K, M), 1e-10 relative (a
// symmetric-definite solve on a condensed 4x4 pencil: round-off).
TEST_CASE("modal direct_matrix in the undamped eigen path: multipliers and the massless interface node condensed, frequencies exact") {
  ModalCase c;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(4, 4), M = Eigen::MatrixXd::Zero(4, 4);
  const Eigen::VectorXd b = vec({-c.phi_z[0], -c.phi_z[1], -c.phi_z[2], 1.0});
  for (int j = 0; j < 3; ++j) M(j, j) = c.mm[j], K(j, j) = std::pow(2 * std::numbers::pi * c.f[j], 2) * c.mm[j];
  M(3, 3) = c.m;
  K += c.k * b * b.transpose();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  rk::testing::Session session;
  auto out = session.run(modal_model(c, "[[analyses]]\ntype = \"eigen\"\n"));
  auto modes = rk::testing::read_csv(out / "modes.csv");
  REQUIRE(modes.rows.size() == 4);
  for (int j = 0; j < 4; ++j) {
    const double w = std::sqrt(es.eigenvalues()[j]);
    CHECK(std::abs(modes.number(j, "omega_rad_per_s") - w) <= 1e-10 * w);
  }
  // The mass's shape entry relative to the interface: attach.uz = phi_z . eta, rebuilt from the
  // condensation (a = E x_d), must match the hand eigenvector's.
  auto shapes = rk::testing::read_csv(out / "mode_shapes.csv");
  for (int j = 0; j < 4; ++j) {
    const Eigen::VectorXd v = es.eigenvectors().col(j);
    const double attach = c.phi_z[0] * v[0] + c.phi_z[1] * v[1] + c.phi_z[2] * v[2];
    double got_attach = 0, got_mass = 0;
    for (std::size_t r = 0; r < shapes.rows.size(); ++r) {
      if (shapes.number(r, "mode") != j + 1 || shapes.text(r, "dof") != "uz") continue;
      (shapes.text(r, "node") == "attach" ? got_attach : got_mass) = shapes.number(r, "real");
    }
    INFO("mode " << j + 1);
    CHECK(got_attach * v[3] == Approx(got_mass * attach).margin(1e-10 * std::max(std::abs(got_mass * attach), 1.0)));
  }
}

TEST_CASE("modal direct_matrix static response equals the hand-assembled solve and u = Phi eta at the interface") {
  ModalCase c;
  const double F = -900.0;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(4, 4);
  const Eigen::VectorXd b = vec({-c.phi_z[0], -c.phi_z[1], -c.phi_z[2], 1.0});
  for (int j = 0; j < 3; ++j) K(j, j) = std::pow(2 * std::numbers::pi * c.f[j], 2) * c.mm[j];
  K += c.k * b * b.transpose();
  const Eigen::VectorXd x = K.lu().solve(vec({0, 0, 0, F}));
  rk::testing::Session session;
  auto out = session.run(modal_model(c, fmt::format("[[elements]]\ntype = \"applied_load\"\nnode = \"mass\"\nforce = [0.0, 0.0, {}]\n"
                                                    "[[analyses]]\ntype = \"static\"\nmethod = \"linear\"\n",
                                                    F)));
  auto disp = rk::testing::read_csv(out / "displacements.csv");
  CHECK(value_at(disp, "mass", "uz") == Approx(x[3]).epsilon(1e-10));
  const double uz = c.phi_z[0] * x[0] + c.phi_z[1] * x[1] + c.phi_z[2] * x[2];
  const double ry = c.phi_ry[0] * x[0] + c.phi_ry[1] * x[1] + c.phi_ry[2] * x[2];
  CHECK(value_at(disp, "attach", "uz") == Approx(uz).epsilon(1e-10));
  CHECK(value_at(disp, "attach", "ry") == Approx(ry).epsilon(1e-10));
}

TEST_CASE("direct_matrix refuses mismatched dimensions and a non-symmetric mass in one sentence") {
  rk::testing::Session session;
  const std::string nodes = "[[nodes]]\nname = \"s\"\nkind = \"scalar\"\n[[nodes]]\nname = \"t\"\nkind = \"scalar\"\n";
  CHECK_THROWS_WITH(session.run(nodes + "[[elements]]\ntype = \"direct_matrix\"\ndofs = [\"s.q\", \"t.q\"]\nK = [[1.0, 0.0], [0.0]]\n"),
                    Catch::Contains("row 2 of 'K' has 1 entries; expected 2"));
  CHECK_THROWS_WITH(session.run(nodes + "[[elements]]\ntype = \"direct_matrix\"\ndofs = [\"s.q\", \"t.q\"]\nM = [[1.0, 0.2], [0.0, 1.0]]\n"),
                    Catch::Contains("mass matrix is not symmetric"));
  CHECK_THROWS_WITH(session.run(nodes + "[[elements]]\ntype = \"direct_matrix\"\ndofs = [\"s.uz\"]\nK = [[1.0]]\n"),
                    Catch::Contains("node 's' has no DOF 'uz'"));
}

namespace {

std::filesystem::path run_fuselage(rk::testing::Session& session, const std::string& name, const std::function<std::string(std::string)>& edit) {
  const std::filesystem::path dir = std::filesystem::path(ROTORKIT_SOURCE_DIR) / "../../../examples/modal_fuselage";
  if (!std::filesystem::exists(session.folder() / "airframe_modes.pch"))
    std::filesystem::copy_file(dir / "airframe_modes.pch", session.folder() / "airframe_modes.pch");
  std::ifstream in(dir / "modal_fuselage.toml");
  std::stringstream toml;
  toml << in.rdbuf();
  return session.run(edit(toml.str()), name);
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  if (at == std::string::npos) throw std::runtime_error("not in the example: " + from);
  return s.replace(at, from.size(), to);
}

}  // namespace

// The modal fuselage with its massless interface node "nose" (an output point: the modal tie is
// its only element, so its DOFs carry neither mass nor stiffness of their own). Without the
// condensation, QZ met the multipliers' high-index infinite eigenvalues at this node. Checks:
//  * the count of modes is exactly the number of finite eigenvalues, 30 massive node DOFs + 8
//    modal coordinates - 12 interface constraints at hub and boom_root = 26 (no spurious ones);
//  * an output point does not change the dynamics: the eigenvalues equal those of the model
//    without the nose (grids 200, 300 only) to 1e-9 |lambda| (two QZ runs on different pencils);
//  * the undamped path (symmetric definite, multipliers condensed) gives the frequencies of the
//    damped path run with zero modal damping, 1e-9 relative (two different algorithms);
//  * the nose shape is Phi_nose eta, eta fitted from the hub and boom_root shapes (12 equations,
//    8 unknowns, consistent), to 1e-8 of the largest entry.
TEST_CASE("modal_fuselage with a massless interface node: exact mode count, unchanged eigenvalues, undamped path agrees") {
  rk::testing::Session session;
  auto all = [](std::string s) { return replace(s, "modes = 12", "modes = 100"); };
  auto with_nose = rk::testing::read_csv(run_fuselage(session, "nose", all) / "modes.csv");
  {  // the same punch file without the nose rows
    std::ifstream pch(session.folder() / "airframe_modes.pch");
    std::ofstream cut(session.folder() / "airframe_no_nose.pch");
    std::string line;
    while (std::getline(pch, line))
      if (!(line.rfind("*", 0) == 0 && line.substr(8, 16).find("100") != std::string::npos)) cut << line << "\n";
  }
  auto without = rk::testing::read_csv(run_fuselage(session, "no_nose", [&](std::string s) {
                                         s = replace(all(s), "grids = [100, 200, 300]", "grids = [200, 300]");
                                         s = replace(s, "\"airframe_modes.pch\"", "\"airframe_no_nose.pch\"");
                                         s = replace(s, "[[nodes]]\nname = \"nose\"\nposition = [0.5, 0.0, 0.8]\n", "");
                                         return replace(s, "grid_nodes = [\"nose\", \"hub\", \"boom_root\"]", "grid_nodes = [\"hub\", \"boom_root\"]");
                                       }) / "modes.csv");
  REQUIRE(with_nose.rows.size() == 26);
  REQUIRE(without.rows.size() == 26);
  for (std::size_t j = 0; j < 26; ++j) {
    const std::complex<double> a(with_nose.number(j, "sigma_per_s"), with_nose.number(j, "omega_rad_per_s")),
        b(without.number(j, "sigma_per_s"), without.number(j, "omega_rad_per_s"));
    INFO("mode " << j + 1 << ": " << a << " vs " << b);
    CHECK(std::abs(a - b) <= 1e-9 * std::abs(b));
  }
  auto undamped_edit = [&](std::string s) { return replace(replace(all(s), "damped = true", "damped = false"), "damping_ratios = [0.05, 0.05, 0.04, 0.03, 0.03, 0.03, 0.02, 0.02]\n", ""); };
  const auto undamped_out = run_fuselage(session, "undamped", undamped_edit);
  auto undamped = rk::testing::read_csv(undamped_out / "modes.csv");
  auto zero_damping = rk::testing::read_csv(run_fuselage(session, "zero_damping", [&](std::string s) {
                                              return replace(all(s), "damping_ratios = [0.05, 0.05, 0.04, 0.03, 0.03, 0.03, 0.02, 0.02]\n", "");
                                            }) / "modes.csv");
  REQUIRE(undamped.rows.size() == 26);
  REQUIRE(zero_damping.rows.size() == 26);
  for (std::size_t j = 0; j < 26; ++j) {
    INFO("mode " << j + 1);
    CHECK(undamped.number(j, "omega_rad_per_s") == Approx(zero_damping.number(j, "omega_rad_per_s")).epsilon(1e-9));
    CHECK(std::abs(zero_damping.number(j, "sigma_per_s")) <= 1e-9 * zero_damping.number(j, "omega_rad_per_s"));
  }

  // Mode shapes at the nose against Phi eta; Phi read from the large-field punch file (DMIG*
  // header: column j; '*' rows: grid, component, value).
  std::map<std::pair<int, int>, int> row_of = {};
  const int grids[3] = {200, 300, 100};
  for (int g = 0; g < 3; ++g)
    for (int comp = 1; comp <= 6; ++comp) row_of[{grids[g], comp}] = 6 * g + comp - 1;
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(18, 8);
  {
    std::ifstream pch(session.folder() / "airframe_modes.pch");
    std::string line;
    int column = 0;
    auto field = [&](int k) { return line.substr(8 + 16 * k, 16); };
    while (std::getline(pch, line)) {
      if (line.rfind("DMIG*", 0) == 0) column = std::stoi(field(1));
      else if (line.rfind("*", 0) == 0 && column > 0) {
        std::string v = field(2);
        std::replace(v.begin(), v.end(), 'D', 'E');
        Phi(row_of.at({std::stoi(field(0)), std::stoi(field(1))}), column - 1) = std::stod(v);
      }
    }
  }
  auto shapes = rk::testing::read_csv(undamped_out / "mode_shapes.csv");
  const char* names[6] = {"ux", "uy", "uz", "rx", "ry", "rz"};
  const std::map<std::string, int> node_block = {{"hub", 0}, {"boom_root", 1}, {"nose", 2}};
  for (int j = 1; j <= 26; ++j) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(18);
    for (std::size_t r = 0; r < shapes.rows.size(); ++r) {
      if (shapes.number(r, "mode") != j) continue;
      auto nb = node_block.find(shapes.text(r, "node"));
      if (nb == node_block.end()) continue;
      for (int k = 0; k < 6; ++k)
        if (shapes.text(r, "dof") == names[k]) u[6 * nb->second + k] = shapes.number(r, "real");
    }
    const Eigen::VectorXd eta = Phi.topRows(12).colPivHouseholderQr().solve(u.head(12));
    INFO("mode " << j);
    const double top = std::max(u.cwiseAbs().maxCoeff(), 1e-300);
    CHECK((Phi.topRows(12) * eta - u.head(12)).cwiseAbs().maxCoeff() <= 1e-8 * top);  // the tie holds at hub and boom_root
    CHECK((Phi.bottomRows(6) * eta - u.tail(6)).cwiseAbs().maxCoeff() <= 1e-8 * top);   // and at the condensed nose
  }
}

// The example runs end to end; its modes are all stable and damped below the largest modal
// damping ratio (5 %) plus the structural coupling, and the tail boom deflects toward the thrust.
TEST_CASE("modal_fuselage example runs static and eigen from its DMIG file") {
  const std::filesystem::path dir = std::filesystem::path(ROTORKIT_SOURCE_DIR) / "../../../examples/modal_fuselage";
  rk::testing::Session session;
  std::filesystem::copy_file(dir / "airframe_modes.pch", session.folder() / "airframe_modes.pch");
  std::ifstream in(dir / "modal_fuselage.toml");
  std::stringstream toml;
  toml << in.rdbuf();
  auto out = session.run(toml.str(), "modal_fuselage");
  auto modes = rk::testing::read_csv(out / "modes.csv");
  REQUIRE(modes.rows.size() == 12);
  for (std::size_t j = 0; j < modes.rows.size(); ++j) {
    CHECK(modes.number(j, "omega_rad_per_s") > 0.0);
    CHECK(modes.number(j, "damping_ratio") > 0.0);
    CHECK(modes.number(j, "damping_ratio") < 0.06);
  }
  CHECK(value_at(rk::testing::read_csv(out / "displacements.csv"), "tail_rotor", "uy") > 0.0);
}

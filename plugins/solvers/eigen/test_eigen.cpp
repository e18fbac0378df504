#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

namespace {

// ground -k1- a (massless) -k2- b (mass m), scalar nodes; `extra` adds elements and analyses.
std::string chain(double k1, double k2, double m, double c, const std::string& analysis) {
  return fmt::format(R"(
[[nodes]]
name = "a"
kind = "scalar"
[[nodes]]
name = "b"
kind = "scalar"
[[elements]]
type = "spring"
nodes = ["a"]
k = {}
[[elements]]
type = "spring"
nodes = ["a", "b"]
k = {}
[[elements]]
type = "damper"
nodes = ["b"]
c = {}
[[elements]]
type = "rigid_body_mass"
node = "b"
mass = {}
{}
)", k1, k2, c, m, analysis);
}

// A mass on a spring and a scalar DOF with neither stiffness nor mass ("loose").
std::string loose_model() {
  return R"(
[[nodes]]
name = "b"
kind = "scalar"
[[nodes]]
name = "loose"
kind = "scalar"
[[elements]]
type = "spring"
nodes = ["b"]
k = 100.0
[[elements]]
type = "rigid_body_mass"
node = "b"
mass = 1.0
[[elements]]
type = "applied_load"
node = "loose"
force = [0.0, 0.0, 0.0]
)";
}

}  // namespace

// Two springs in series through a massless node: static condensation is exact, so
// omega^2 = k_s / m with k_s = k1 k2 / (k1 + k2); damped: lambda = -c/2m +- i sqrt(k_s/m - (c/2m)^2).
// Both paths condense node a; 1e-12 (a 1-DOF reduced problem: round-off).
TEST_CASE("eigen condenses a massless node exactly: springs in series, undamped and damped") {
  const double k1 = 3.0e4, k2 = 1.0e4, m = 2.0, c = 12.0, ks = k1 * k2 / (k1 + k2);
  rk::testing::Session session;
  auto undamped = rk::testing::read_csv(session.run(chain(k1, k2, m, c, "[[analyses]]\ntype = \"eigen\"\n"), "undamped") / "modes.csv");
  REQUIRE(undamped.rows.size() == 1);
  CHECK(std::abs(undamped.number(0, "omega_rad_per_s") - std::sqrt(ks / m)) <= 1e-12 * std::sqrt(ks / m));
  CHECK(undamped.text(0, "label") == "b.q");
  auto damped = rk::testing::read_csv(session.run(chain(k1, k2, m, c, "[[analyses]]\ntype = \"eigen\"\ndamped = true\n"), "damped") / "modes.csv");
  REQUIRE(damped.rows.size() == 1);
  const double s = -c / (2 * m), w = std::sqrt(ks / m - s * s);
  CHECK(std::abs(damped.number(0, "sigma_per_s") - s) <= 1e-12 * std::sqrt(ks / m));
  CHECK(std::abs(damped.number(0, "omega_rad_per_s") - w) <= 1e-12 * std::sqrt(ks / m));
  // The massless node's shape entry is the static deflection ratio k2 / (k1 + k2).
  auto shapes = rk::testing::read_csv(session.run(chain(k1, k2, m, c, "[[analyses]]\ntype = \"eigen\"\n"), "shape") / "mode_shapes.csv");
  for (std::size_t r = 0; r < shapes.rows.size(); ++r)
    if (shapes.text(r, "node") == "a") CHECK(shapes.number(r, "real") == Approx(k2 / (k1 + k2)).epsilon(1e-12));
}

TEST_CASE("eigen refuses a massless DOF with no stiffness, naming it") {
  rk::testing::Session session;
  const std::string model = loose_model();
  CHECK_THROWS_WITH(session.run(model + "[[analyses]]\ntype = \"eigen\"\n", "u"), Catch::Contains("loose.q") && Catch::Contains("neither stiffness nor mass"));
  CHECK_THROWS_WITH(session.run(model + "[[analyses]]\ntype = \"eigen\"\ndamped = true\n", "d"), Catch::Contains("loose.q"));
  // An indefinite (not singular) stiffness names the DOF of its most negative direction.
  const std::string unstable = R"(
[[nodes]]
name = "a"
kind = "scalar"
[[nodes]]
name = "b"
kind = "scalar"
[[elements]]
type = "direct_matrix"
dofs = ["a.q", "b.q"]
K = [[100.0, 0.0], [0.0, -40.0]]
M = [[1.0, 0.0], [0.0, 1.0]]
[[analyses]]
type = "eigen"
)";
  CHECK_THROWS_WITH(session.run(unstable, "indefinite"), Catch::Contains("the stiffness is indefinite") && Catch::Contains("-40") &&
                                                             Catch::Contains("mostly on DOF b.q"));
}

// ---- method = "sparse": the requested modes by shift-invert Lanczos/Arnoldi, checked against the
// dense solution of the same model (every mode there; each sparse mode matched to the nearest). ----
namespace {

std::string example(const std::string& name) {
  std::ifstream f(fmt::format("{}/../../../examples/{}/{}.toml", ROTORKIT_SOURCE_DIR, name, name));
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string s = ss.str();
  return s.substr(0, s.find("[[analyses]]"));  // the model without its analyses
}

struct Lambda {
  std::complex<double> l;
  std::string label;
};

std::vector<Lambda> modes_of(const std::filesystem::path& out) {
  auto t = rk::testing::read_csv(out / "modes.csv");
  std::vector<Lambda> v;
  for (std::size_t r = 0; r < t.rows.size(); ++r) v.push_back({{t.number(r, "sigma_per_s"), t.number(r, "omega_rad_per_s")}, t.text(r, "label")});
  return v;
}

// Every sparse mode is within `tol` (relative) of a dense one and the dense list has no mode
// nearer the shift that the sparse list misses (undamped: omega^2 nearest shift^2, damped: lambda
// nearest i shift); returns the largest relative difference.
double agreement(const std::vector<Lambda>& sparse, const std::vector<Lambda>& dense, double shift, bool damped, double tol) {
  REQUIRE(!sparse.empty());
  const auto distance = [&](std::complex<double> l) {
    return damped ? std::abs(l - std::complex<double>(0.0, shift)) : std::abs(l.imag() * l.imag() - shift * shift);
  };
  double worst = 0.0, reach = 0.0;
  for (const auto& s : sparse) {
    double best = 1e300;
    for (const auto& d : dense) best = std::min(best, std::abs(s.l - d.l) / std::abs(d.l));
    worst = std::max(worst, best);
    reach = std::max(reach, distance(s.l));
  }
  // The dense modes strictly inside the sparse list's radius about the shift are as many as it holds.
  long inside = 0;
  for (const auto& d : dense)
    if (distance(d.l) < reach * (1 - 1e-9)) ++inside;
  CHECK(inside <= static_cast<long>(sparse.size()));
  CHECK(worst <= tol);
  return worst;
}

std::string eigen(const std::string& method, bool damped, long modes, double shift = 0.0) {
  return fmt::format("[[analyses]]\ntype = \"eigen\"\nmethod = \"{}\"\ndamped = {}\nmodes = {}\nshift = {:e}\n", method, damped, modes, shift);
}

// A chain of 8 masses on springs, each pair of masses joined through a massless node (springs
// in series), the masses damped to ground: 8 DOFs with mass, 8 algebraic ones.
std::string massless_chain() {
  std::string m;
  for (int i = 0; i < 16; ++i) m += fmt::format("[[nodes]]\nname = \"p{}\"\nkind = \"scalar\"\n", i);
  for (int i = 0; i < 16; ++i) {
    m += fmt::format("[[elements]]\ntype = \"spring\"\nnodes = [{}\"p{}\"]\nk = {}\n", i ? fmt::format("\"p{}\", ", i - 1) : "", i, 1.0e4 * (1 + 0.3 * i));
    if (i % 2 == 1) m += fmt::format("[[elements]]\ntype = \"rigid_body_mass\"\nnode = \"p{}\"\nmass = {}\n[[elements]]\ntype = \"damper\"\nnodes = [\"p{}\"]\nc = {}\n", i, 1.0 + 0.2 * i, i, 3.0 + i);
  }
  return m;
}

}  // namespace

TEST_CASE("eigen method = sparse: massless nodes stay in the pencil, same modes as the dense condensation") {
  rk::testing::Session session;
  const std::string m = massless_chain();
  for (const bool damped : {false, true}) {
    const auto dense = modes_of(session.run(m + eigen("dense", damped, 100), damped ? "dd" : "du"));
    const auto sparse = modes_of(session.run(m + eigen("sparse", damped, 3), damped ? "sd" : "su"));
    REQUIRE(sparse.size() == 3);
    agreement(sparse, dense, 0.0, damped, 1e-10);
    CHECK(sparse[0].label == dense[0].label);
    // A shift between modes: the three nearest it.
    const double shift = damped ? dense[4].l.imag() : dense[4].l.imag() * 1.01;
    const auto near = modes_of(session.run(m + eigen("sparse", damped, 3, shift), damped ? "sds" : "sus"));
    agreement(near, dense, shift, damped, 1e-10);
    bool has = false;
    for (const auto& l : near) has = has || std::abs(l.l - dense[4].l) <= 1e-10 * std::abs(dense[4].l);
    CHECK(has);
  }
}

TEST_CASE("eigen method = sparse agrees with dense on the cantilever (undamped) and the articulated rotor (damped, Coriolis)") {
  rk::testing::Session session;
  const std::string cantilever = example("cantilever") + "[[analyses]]\ntype = \"static\"\n";
  const auto cd = modes_of(session.run(cantilever + eigen("dense", false, 1000), "cd"));
  const auto cs = modes_of(session.run(cantilever + eigen("sparse", false, 8), "cs"));
  REQUIRE(cs.size() == 8);
  agreement(cs, cd, 0.0, false, 1e-10);
  // Mode shapes: the same dominant DOF, mode by mode (dense sorted the same way).
  for (std::size_t i = 0; i < cs.size(); ++i) CHECK(std::abs(cs[i].l - cd[i].l) <= 1e-10 * std::abs(cd[i].l));

  const std::string rotor = example("articulated_rotor") + "[[analyses]]\ntype = \"static\"\n";
  const auto rd = modes_of(session.run(rotor + eigen("dense", true, 24, 1e-6), "rd"));
  const auto rs = modes_of(session.run(rotor + eigen("sparse", true, 24), "rs"));
  REQUIRE(rs.size() == 24);
  agreement(rs, rd, 0.0, true, 1e-8);
  for (std::size_t i = 0; i < rs.size(); ++i) CHECK(std::abs(rs[i].l - rd[i].l) <= 1e-8 * std::abs(rd[i].l));
  // Near 3/rev (81 rad/s): the second flap modes (74.4 rad/s) first.
  const auto r3 = modes_of(session.run(rotor + eigen("sparse", true, 4, 81.0), "r3"));
  REQUIRE(r3.size() == 4);
  for (const auto& l : r3) CHECK(std::abs(l.l.imag() - 74.373) < 0.01);
}

TEST_CASE("eigen method = sparse refuses a massless DOF with no stiffness, naming it, and too many modes for the model") {
  rk::testing::Session session;
  const std::string model = loose_model();
  CHECK_THROWS_WITH(session.run(model + eigen("sparse", false, 1), "u"), Catch::Contains("loose.q") && Catch::Contains("neither stiffness nor mass"));
  CHECK_THROWS_WITH(session.run(model + eigen("sparse", true, 1), "d"), Catch::Contains("loose.q") && Catch::Contains("neither stiffness nor mass"));
  CHECK_THROWS_WITH(session.run(massless_chain() + eigen("sparse", false, 8), "many"), Catch::Contains("method = \"dense\""));
}

// The modal airframe example: Lagrange multipliers of the modal direct_matrix and a massless nose
// (24 algebraic DOFs of 62), kept in the sparse pencil, condensed by the dense path: eigenvalues
// and shapes (multipliers and the nose included) the same.
TEST_CASE("eigen method = sparse keeps multipliers in the pencil: modal airframe, undamped and damped, values and shapes") {
  rk::testing::Session session;
  std::string model = example("modal_fuselage") + "[[analyses]]\ntype = \"static\"\nmethod = \"linear\"\n";
  // The DMIG file is named relative to the model file: point at the example's folder.
  const auto at = model.find("dmig_file = \"");
  model.insert(at + 13, fmt::format("{}/../../../examples/modal_fuselage/", ROTORKIT_SOURCE_DIR));
  for (const bool damped : {false, true}) {
    const auto dense_out = session.run(model + eigen("dense", damped, 100), damped ? "dd" : "du");
    const auto sparse_out = session.run(model + eigen("sparse", damped, 6), damped ? "sd" : "su");
    const auto dense = modes_of(dense_out), sparse = modes_of(sparse_out);
    REQUIRE(sparse.size() == 6);
    agreement(sparse, dense, 0.0, damped, 1e-10);
    auto ds = rk::testing::read_csv(dense_out / "mode_shapes.csv"), ss = rk::testing::read_csv(sparse_out / "mode_shapes.csv");
    double worst = 0.0;
    for (std::size_t r = 0; r < ss.rows.size(); ++r) {
      REQUIRE(ss.text(r, "node") == ds.text(r, "node"));
      worst = std::max(worst, std::abs(std::complex<double>(ss.number(r, "real") - ds.number(r, "real"), ss.number(r, "imag") - ds.number(r, "imag"))));
    }
    CHECK(worst <= 1e-9);
  }
}

// Validation of model reduction.
//   Guyan (R. J. Guyan, "Reduction of stiffness and mass matrices", AIAA J. 3(2), 1965): static
//   condensation is exact for statics, so a cantilever reduced onto its tip node must have the
//   exact Euler-Bernoulli tip flexibility: L/EA, L^3/(3 EI), L/GJ, L/EI and the coupling L^2/(2 EI)
//   (Hermite beam elements are nodally exact for end loads).
//   Modal truncation: the reduced state matrix keeps the retained eigenvalues to round-off.
#include <fmt/format.h>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/testing.hpp>

namespace {

using rk::testing::read_csv;
using rk::testing::read_mtx;

constexpr double L = 2.0, EA = 1.4e9, EIy = 2.0e5, EIz = 8.0e5, GJ = 1.5e5;

std::string cantilever(const std::string& analyses) {
  std::string t;
  const int N = 10;
  for (int i = 0; i <= N; ++i) t += fmt::format("[[nodes]]\nname = \"n{}\"\nposition = [{:.17g}, 0.0, 0.0]\n", i, L * i / N);
  for (int i = 0; i < N; ++i)
    t += fmt::format(
        "[[elements]]\ntype = \"linear_beam\"\nnodes = [\"n{}\", \"n{}\"]\nEA = {}\nEIy = {}\nEIz = {}\nGJ = {}\nm = 20.0\nip = 0.1\n", i,
        i + 1, EA, EIy, EIz, GJ);
  return t + "[[constraints]]\ntype = \"fix\"\nnode = \"n0\"\n" + analyses;
}

// Six masses in a chain with springs and non-proportional dampers: complex modes.
std::string chain(const std::string& analyses) {
  std::string t;
  const double m[6] = {1.0, 1.5, 0.8, 2.0, 1.2, 0.9}, k[6] = {200, 150, 300, 120, 250, 180}, c[6] = {0.5, 0.0, 1.5, 0.2, 0.0, 2.0};
  for (int i = 0; i < 6; ++i) {
    t += fmt::format("[[nodes]]\nname = \"x{}\"\nkind = \"scalar\"\n[[elements]]\ntype = \"rigid_body_mass\"\nnode = \"x{}\"\nmass = {}\n",
                     i, i, m[i]);
    const std::string nodes = i == 0 ? "[\"x0\"]" : fmt::format("[\"x{}\", \"x{}\"]", i - 1, i);
    t += fmt::format("[[elements]]\ntype = \"spring\"\nnodes = {}\nk = {}\n", nodes, k[i]);
    if (c[i] > 0) t += fmt::format("[[elements]]\ntype = \"damper\"\nnodes = {}\nc = {}\n", nodes, c[i]);
  }
  return t + analyses;
}

}  // namespace

TEST_CASE("reduction passes the conformance kit (declaration)") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

TEST_CASE("Guyan reduction of a cantilever onto its tip node reproduces the exact static tip flexibility") {
  rk::testing::Session s;
  auto out = s.run(cantilever("[[analyses]]\ntype = \"reduction\"\nmethod = \"guyan\"\nretain = [\"n10\"]\n"));
  const Eigen::MatrixXd K = read_mtx(out / "reduced_K.mtx");
  REQUIRE(K.rows() == 6);
  const Eigen::MatrixXd F = K.inverse();  // tip flexibility, DOFs ux uy uz rx ry rz
  // Round-off of condensing a 60-DOF stiffness with EA L^2 / EI ~ 3e4: 1e-9 relative.
  const double tol = 1e-9;
  CHECK(F(0, 0) == Approx(L / EA).epsilon(tol));
  CHECK(F(1, 1) == Approx(L * L * L / (3 * EIz)).epsilon(tol));
  CHECK(F(2, 2) == Approx(L * L * L / (3 * EIy)).epsilon(tol));
  CHECK(F(3, 3) == Approx(L / GJ).epsilon(tol));
  CHECK(F(4, 4) == Approx(L / EIy).epsilon(tol));
  CHECK(F(5, 5) == Approx(L / EIz).epsilon(tol));
  // Coupling signs (right-handed axes, beam along x): a +z tip force turns the tip about -y,
  // a +y force about +z.
  CHECK(F(2, 4) == Approx(-L * L / (2 * EIy)).epsilon(tol));
  CHECK(F(1, 5) == Approx(L * L / (2 * EIz)).epsilon(tol));
  CHECK(std::abs(F(0, 2)) < 1e-12 * F(2, 2));
  const double exact[8] = {L / EA,  L * L * L / (3 * EIz), L * L * L / (3 * EIy), L / GJ, L / EIy,
                           L / EIz, -L * L / (2 * EIy),    L * L / (2 * EIz)};
  const double got[8] = {F(0, 0), F(1, 1), F(2, 2), F(3, 3), F(4, 4), F(5, 5), F(2, 4), F(1, 5)};
  double worst = 0.0;
  for (int i = 0; i < 8; ++i) worst = std::max(worst, std::abs(got[i] / exact[i] - 1));
  WARN("Guyan tip flexibility: worst relative error " << worst);
  auto dofs = read_csv(out / "reduced_dofs.csv");
  CHECK(dofs.text(2, "label") == "n10.uz");
}

TEST_CASE("Guyan reduction onto two DOFs keeps their exact flexibility; a bad label is one sentence") {
  rk::testing::Session s;
  auto out = s.run(cantilever("[[analyses]]\ntype = \"reduction\"\nmethod = \"guyan\"\nretain = [\"n10.uz\", \"n5.uz\"]\n"));
  const Eigen::MatrixXd F = read_mtx(out / "reduced_K.mtx").inverse();
  REQUIRE(F.rows() == 2);
  // Retained in DOF order: n5.uz, n10.uz. Influence coefficients of a cantilever:
  // f(a, a) = a^3 / 3EI, f(a, L) = a^2 (3L - a) / 6EI.
  const double a = L / 2;
  CHECK(F(0, 0) == Approx(a * a * a / (3 * EIy)).epsilon(1e-9));
  CHECK(F(0, 1) == Approx(a * a * (3 * L - a) / (6 * EIy)).epsilon(1e-9));
  CHECK(F(1, 1) == Approx(L * L * L / (3 * EIy)).epsilon(1e-9));
  REQUIRE_THROWS_WITH(s.run(cantilever("[[analyses]]\ntype = \"reduction\"\nmethod = \"guyan\"\nretain = [\"n0.uz\"]\n")),
                      Catch::Contains("constrained"));
  // Issue 18: modes written for method = "guyan" was silently ignored.
  REQUIRE_THROWS_WITH(s.run(cantilever("[[analyses]]\ntype = \"reduction\"\nmethod = \"guyan\"\nretain = [\"n10.uz\"]\nmodes = 2\n")),
                      Catch::Contains("modes applies to method modal only"));
}

TEST_CASE("modal truncation keeps the retained eigenvalues to 1e-10 and matches the damped eigenanalysis") {
  rk::testing::Session s;
  auto out =
      s.run(chain("[[analyses]]\ntype = \"eigen\"\ndamped = true\n[[analyses]]\ntype = \"reduction\"\nmethod = \"modal\"\nmodes = 3\n"));
  auto tr = read_csv(out / "reduced_truncation.csv");
  REQUIRE(tr.rows.size() == 3);
  double worst = 0.0;
  for (std::size_t r = 0; r < 3; ++r) {
    CHECK(tr.number(r, "relative_error") < 1e-10);  // issue requirement
    worst = std::max(worst, tr.number(r, "relative_error"));
  }
  WARN("modal truncation: worst retained-eigenvalue relative error " << worst);
  const Eigen::MatrixXd A = read_mtx(out / "reduced_A.mtx");
  CHECK(A.rows() == 6);
  auto e = read_csv(out / "modes.csv"), m = read_csv(out / "reduced_modes.csv");
  REQUIRE(m.rows.size() == 3);
  for (std::size_t r = 0; r < 3; ++r) {
    // Two different algorithms (QZ on the pencil, Hessenberg QR on A): round-off ~1e-13 relative.
    CHECK(m.number(r, "omega_rad_per_s") == Approx(e.number(r, "omega_rad_per_s")).epsilon(1e-9));
    CHECK(m.number(r, "sigma_per_s") == Approx(e.number(r, "sigma_per_s")).epsilon(1e-7).margin(1e-12));
    CHECK(m.text(r, "label") == e.text(r, "label"));
  }
}

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <vector>

#include <Eigen/Dense>
#include <rotorkit/conformance.hpp>
#include <rotorkit/inflow.hpp>
#include <rotorkit/numerics/momentum.hpp>

#include "../common/inflow_test.hpp"
#include "peters_he_model.hpp"

using rk::RotorCondition;
using rk::RotorLoads;
using rk::peters_he::Basis;
constexpr double pi = std::numbers::pi;

namespace {

std::unique_ptr<rk::Inflow> model(long harmonics, long power, const std::string& loading = "uniform") {
  static rk::inflow_test::Library l(ROTORKIT_PLUGIN_FILE);
  return l.make<rk::Inflow>("inflow", "peters_he",
                            {{"harmonics", harmonics}, {"max_power", power}, {"loading", loading}});
}

Eigen::VectorXd deriv(const rk::Inflow& m, const RotorCondition& c, const RotorLoads& l, const Eigen::VectorXd& x) {
  std::vector<double> xs(x.data(), x.data() + x.size()), d(x.size());
  m.derivatives(c, l, xs, d);
  return Eigen::Map<Eigen::VectorXd>(d.data(), d.size());
}

// Integral over r in [0, 1] by Gauss–Legendre in theta, r = sin(theta) (smooth at the tip).
template <class F>
double radial(F f, int n = 64) {
  std::vector<double> t, w;
  rk::peters_he::detail::gauss_legendre(n, t, w);
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double th = pi / 2 * t[i];
    s += pi / 2 * w[i] * std::cos(th) * f(std::sin(th), std::cos(th));
  }
  return s;
}

// Steady states for unit V (alpha = L(X) tau / 2), the linear part of the model.
Eigen::VectorXd response(const Basis& b, double X, const Eigen::VectorXd& tau) {
  Eigen::MatrixXd L, dL;
  b.l_matrix(X, L, dL);
  return L * tau / 2;
}

int index(const Basis& b, int m, int n, bool sine) {
  for (int k = 0; k < b.size(); ++k)
    if (b.modes()[k].m == m && b.modes()[k].n == n && b.modes()[k].sine == sine) return k;
  return -1;
}

}  // namespace

// State count: harmonic m has floor((Q - m)/2) + 1 cosine states and as many sine states for
// m >= 1 (Peters & He 1995); the standard (M_h, Q) = (4, 4) set has 15 states. Shape functions:
// phi_1^0 = sqrt(3), phi_2^1 = sqrt(15/2) r (the Pitt–Peters shapes), and the published
// orthogonality int_0^1 phi_n^m phi_j^m sqrt(1 - r^2) r dr = delta_nj (the weight sqrt(1 - r^2)
// is part of it: without it int phi_1^0 phi_1^0 r dr = 3/2). Quadrature of 64 Gauss points in
// theta = asin r on a trigonometric polynomial of degree <= 2Q + 4 converges to round-off; the
// power-series coefficients alternate and grow with n (~1e4 at n = 17), so the round-off is
// ~1e-12 at Q = 16: tolerance 1e-11.
TEST_CASE("peters_he: state count formula and shape-function orthogonality") {
  CHECK(Basis(4, 4).size() == 15);
  CHECK(Basis(1, 1).size() == 3);
  CHECK(Basis(0, 0).size() == 1);
  for (auto [mh, q] : std::vector<std::pair<int, int>>{{0, 0}, {1, 1}, {2, 5}, {4, 4}, {6, 9}, {8, 12}, {10, 16}}) {
    Basis b(mh, q);
    int expected = 0;
    for (int m = 0; m <= mh; ++m) expected += (m == 0 ? 1 : 2) * ((q - m) / 2 + 1);
    CHECK(b.size() == expected);
    double worst = 0.0;
    for (int i = 0; i < b.size(); ++i)
      for (int j = 0; j < b.size(); ++j) {
        if (b.modes()[i].m != b.modes()[j].m || b.modes()[i].sine != b.modes()[j].sine) continue;
        const double v = radial([&](double r, double nu) { return b.phi(i, r) * b.phi(j, r) * nu * r; });
        worst = std::max(worst, std::abs(v - (i == j ? 1.0 : 0.0)));
      }
    INFO("M_h = " << mh << ", Q = " << q << ": worst orthogonality error " << worst);
    CHECK(worst < 1e-11);
  }
  Basis b(1, 1);
  CHECK(b.phi(0, 0.3) == Approx(std::sqrt(3.0)).epsilon(1e-15));
  CHECK(b.phi(1, 0.3) == Approx(std::sqrt(7.5) * 0.3).epsilon(1e-15));
  CHECK(radial([&](double r, double) { return b.phi(0, r) * b.phi(0, r) * r; }) == Approx(1.5).epsilon(1e-12));
}

// In axial flow the linearised induced velocity at the disk is locally dP / (2 V) (the
// acceleration potential carried straight down the streamline), so the hover L matrix must be the
// Galerkin integral Gamma_jn^mm = int_0^1 phi_j phi_n (1 - r^2) r dr (pressure shapes as test
// functions). Checks the closed form (r + m even) by quadrature; tolerance 1e-12 (round-off).
TEST_CASE("peters_he: hover L matrix closed form equals the Galerkin integral of local momentum") {
  Basis b(6, 10);
  Eigen::MatrixXd L, dL;
  b.l_matrix(0.0, L, dL);
  double worst = 0.0;
  for (int i = 0; i < b.size(); ++i)
    for (int j = 0; j < b.size(); ++j) {
      const auto &a = b.modes()[i], &c = b.modes()[j];
      const double ref = a.m == c.m && a.sine == c.sine
                             ? radial([&](double r, double nu) { return b.phi(i, r) * b.phi(j, r) * nu * nu * r; })
                             : 0.0;
      worst = std::max(worst, std::abs(L(i, j) - ref));
    }
  INFO("worst error " << worst);
  CHECK(worst < 1e-12);
}

namespace {
// Acceleration potential of the (m, n) = (0, 1) pressure shape, Phi = nu (1 - eta acot eta) in
// oblate spheroidal coordinates (r^2 = (1 + eta^2)(1 - nu^2), z = nu eta): dP = 2 nu on the disk.
// Returns dPhi/dz at (x, y, z), z > 0, analytically.
double dphi_dz(double x, double y, double z) {
  const double a = x * x + y * y + z * z - 1.0;
  const double root = std::sqrt(a * a + 4 * z * z);
  const double e = a >= 0 ? 0.5 * (a + root) : 2 * z * z / (root - a);  // eta^2, without cancellation
  const double eta = std::sqrt(e), u = 1.0 / eta;
  const double ez = 2 * z * (e + 1) / (2 * e - a), etaz = ez / (2 * eta), uz = -etaz / e;
  return (u - std::atan(u)) + z * u * u / (1 + u * u) * uz;
}
// Linearised downwash at disk point (x, y) for unit free stream at skew chi (from above, moving
// aft, +x): w = -int_0^inf dPhi/dz (x - s sin chi, y, s cos chi) ds, s = t^2 / (1 - t)^2.
double exact_downwash(double x, double y, double chi) {
  static thread_local std::vector<double> tt, ww;
  if (tt.empty()) rk::peters_he::detail::gauss_legendre(160, tt, ww);
  double sum = 0.0;
  for (std::size_t i = 0; i < tt.size(); ++i) {
    const double q = tt[i], s = q * q / ((1 - q) * (1 - q)), ds = 2 * q / ((1 - q) * (1 - q) * (1 - q));
    sum += ww[i] * ds * dphi_dz(x - s * std::sin(chi), y, s * std::cos(chi));
  }
  return -sum;
}
}  // namespace

// Skewed flow: the closed-form L column of the (0, 1) pressure shape against the exact linear
// potential-flow solution, obtained independently here by integrating the acceleration potential
// along the skewed streamlines (Peters & He's own construction, done numerically) and projecting
// the downwash on the pressure shapes (alpha_j^r = int w P_j^r trig dA / norm). Rows checked:
// (0,1) (X^0), (1,2)c (2 X Gamma, r + m odd), (2,3)c (2 X^2 Gamma, r + m even), and (3,4)c, zero. Tolerance
// 2e-4 of the largest: the quadrature (24 x 32 disk points, 160 points along each streamline) of a
// downwash with a square-root edge singularity; measured below.
TEST_CASE("peters_he: skewed-flow L matrix equals the exact potential-flow downwash projection") {
  Basis b(3, 4);
  const int nr = 24, npsi = 32;
  std::vector<double> t, w;
  rk::peters_he::detail::gauss_legendre(nr, t, w);
  for (double chi_deg : {25.0, 50.0}) {
    const double chi = chi_deg * pi / 180, X = std::tan(chi / 2);
    Eigen::VectorXd proj = Eigen::VectorXd::Zero(b.size());
    for (int i = 0; i < nr; ++i) {
      const double th = pi / 2 * t[i], r = std::sin(th), nu = std::cos(th), wr = pi / 2 * w[i] * nu * r;
      for (int j = 0; j < npsi; ++j) {
        const double psi = 2 * pi * j / npsi, dw = exact_downwash(r * std::cos(psi), r * std::sin(psi), chi);
        for (int k = 0; k < b.size(); ++k) {
          const auto& md = b.modes()[k];
          const double trig = md.m == 0 ? 0.5 : (md.sine ? std::sin(md.m * psi) : std::cos(md.m * psi));
          proj[k] += dw * nu * b.phi(k, r) * trig * wr * (2 * pi / npsi) / pi;
        }
      }
    }
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(b.size());
    tau[index(b, 0, 1, false)] = radial([&](double r, double nu) { return 2 * nu * b.phi(0, r) * r; });
    const Eigen::VectorXd model = response(b, X, tau);
    const double err = (proj - model).cwiseAbs().maxCoeff() / model.cwiseAbs().maxCoeff();
    std::printf("peters_he skew check chi = %.0f deg: max |exact - L| / max = %.2e; (1,2)c exact %.6f model %.6f\n",
                chi_deg, err, proj[index(b, 1, 2, false)], model[index(b, 1, 2, false)]);
    INFO("chi = " << chi_deg << " deg, relative error " << err);
    CHECK(err < 1e-10);
    CHECK(std::abs(model[index(b, 2, 3, false)]) > 1e-3);  // the rows checked are not trivially zero
    CHECK(std::abs(proj[index(b, 3, 4, false)]) < 1e-5);   // Gamma = 0 (r + m odd, |j - n| = 3) is zero
  }
}

// Three states (M_h = 1, Q = 1). In Pitt–Peters' variables (lambda_0 = sqrt(3) alpha_1^0,
// lambda_c,s = sqrt(15/2) alpha_2^1c,s; forcing tau_1^0 = sqrt(3)/2 CT, tau_2^1c = -sqrt(15/2) cm,
// tau_2^1s = sqrt(15/2) cl) the static operator D L T / 2 has exactly the structure of Pitt & Peters'
// published L = [[1/2, 0, -15pi/64 X], [0, 2(1+X^2), 0], [15pi/64 X, 0, 2(1-X^2)]], X = tan(chi/2)
// (the pitt_peters plugin's, itself checked to 2e-16): every element is the Pitt–Peters element
// times a constant, the same at chi = 0, 30, 60, 90 deg: 9/8 (L11), 75/64 (L22, L33), 8/5
// (L13, L31). The constants are the Galerkin (pressure-weighted) inflow definitions of Peters–He
// against Pitt–Peters' area-mean and first-moment ones; the next test shows the Pitt–Peters values
// are recovered in Pitt–Peters' definitions as Q grows. Tolerance 1e-14 (round-off).
TEST_CASE("peters_he: three-state L matrix has Pitt-Peters' published L structure at several skew angles") {
  Basis b(1, 1);
  REQUIRE(b.size() == 3);
  const Eigen::Vector3d d(std::sqrt(3.0), std::sqrt(7.5), std::sqrt(7.5));  // lambda / alpha (0, s, c)
  const Eigen::Vector3d tt(std::sqrt(3.0) / 2, std::sqrt(7.5), std::sqrt(7.5));  // tau / F
  const int perm[3] = {0, 2, 1};  // PP order (0, s, c) -> Peters–He states (0c, 1c, 1s)
  Eigen::Matrix3d S;
  S << 9.0 / 8, 0, 8.0 / 5, 0, 75.0 / 64, 0, 8.0 / 5, 0, 75.0 / 64;
  for (double chi_deg : {0.0, 30.0, 60.0, 90.0}) {
    const double chi = chi_deg * pi / 180, X = std::tan(chi / 2);
    Eigen::MatrixXd L, dL;
    b.l_matrix(X, L, dL);
    Eigen::Matrix3d eff, pp;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) eff(i, j) = d[i] * L(perm[i], perm[j]) * tt[j] / 2;
    const double a = 15 * pi / 64 * X;
    pp << 0.5, 0, -a, 0, 4 / (1 + std::cos(chi)), 0, a, 0, 4 * std::cos(chi) / (1 + std::cos(chi));
    const double err = (eff - S.cwiseProduct(pp)).cwiseAbs().maxCoeff();
    INFO("chi = " << chi_deg << " deg: Peters-He in Pitt-Peters variables\n" << eff << "\nPitt-Peters\n" << pp);
    CHECK(err < 1e-14);
  }
}

// Beside the pitt_peters plugin itself (same library folder), same inputs, three states with the
// Pitt–Peters loading. Apparent mass (derivatives at zero states): the moment states coincide
// exactly with Pitt–Peters' 16/(45 pi) (Peters–He K_2^1 = 4/(3 pi) in Pitt–Peters' variables),
// the thrust state has 8/(3 pi) against 128/(75 pi), so lambda_0' is 16/25 of pitt_peters'.
// Steady, CT only: lambda_0 is Glauert's for 9/8 CT (pitt_peters: for CT) and the longitudinal
// gain over tan(chi/2) is 64/45 of pitt_peters' (the L-structure constants). Exact relations,
// tolerance 1e-12.
TEST_CASE("peters_he: three-state response beside the pitt_peters plugin") {
  const auto pp_file = std::filesystem::path(ROTORKIT_PLUGIN_FILE).parent_path() / "libpitt_peters.so";
  if (!std::filesystem::exists(pp_file)) {
    WARN("pitt_peters not built beside peters_he (" << pp_file << "); comparison skipped");
    return;
  }
  static rk::inflow_test::Library ppl(pp_file.string());
  auto pp = ppl.make<rk::Inflow>("inflow", "pitt_peters");
  auto ph = model(1, 1, "lowest_modes");
  const double s3 = std::sqrt(3.0), s75 = std::sqrt(7.5);
  RotorCondition c;
  c.omega = 27, c.mu = 0.2, c.mu_z = 0.01;
  const RotorLoads l{0.006, 2e-4, -3e-4};
  std::vector<double> zero(3, 0.0), dpp(3), dph(3);
  pp->derivatives(c, l, zero, dpp);
  ph->derivatives(c, l, zero, dph);
  // pitt_peters states (lambda_0, lambda_s, lambda_c); peters_he (alpha_1^0, alpha_2^1c, alpha_2^1s).
  CHECK(s3 * dph[0] / dpp[0] == Approx(16.0 / 25).epsilon(1e-12));
  CHECK(s75 * dph[1] == Approx(dpp[2]).epsilon(1e-12));
  CHECK(s75 * dph[2] == Approx(dpp[1]).epsilon(1e-12));
  for (double mu : {0.05, 0.15, 0.3}) {
    c.mu = mu;
    std::vector<double> xp(3), xh(3);
    pp->initialize(c, {0.006, 0, 0}, xp);
    ph->initialize(c, {0.006, 0, 0}, xh);
    const double l0 = s3 * xh[0], lc = s75 * xh[1];
    CHECK(xp[0] == Approx(rk::momentum::glauert_induced_inflow(0.006, mu, 0.01)).epsilon(1e-13));
    CHECK(l0 == Approx(rk::momentum::glauert_induced_inflow(9.0 / 8 * 0.006, mu, 0.01)).epsilon(1e-13));
    const double gpp = xp[2] / xp[0] / std::tan(std::atan2(mu, 0.01 + xp[0]) / 2);
    const double gph = lc / l0 / std::tan(std::atan2(mu, 0.01 + l0) / 2);
    CHECK(gph / gpp == Approx(64.0 / 45).epsilon(1e-12));
  }
}

// Pitt–Peters' own definitions applied to the Peters–He inflow: lambda_0 = area mean,
// lambda_c = 4/pi int int lambda r cos(psi) dA (first moment). In hover, the response to the
// thrust shape tends to Pitt–Peters' L11 = 1/2 and to the pitch shape to L33 = 2 as Q grows
// (measured: Q = 1: 0.5625, 2.344; Q = 25: 0.500034, 2.00031; the error falls as Q^-2); in skewed
// flow the thrust row of the pitch shape is -15pi/64 tan(chi/2) exactly (Pitt–Peters' L13) once
// Q >= 3. Tolerances: the measured truncation of each Q with 5% margin; 1e-13 for the exact one.
TEST_CASE("peters_he: Pitt-Peters' hover L and L13 recovered in Pitt-Peters' definitions as Q grows") {
  const std::vector<std::pair<int, double>> expect0 = {{1, 0.0625}, {3, 0.0078125}, {9, 6.0e-4}, {25, 3.5e-5}};
  double prev0 = 1.0, prevc = 1.0;
  for (auto [q, tol0] : expect0) {
    Basis b(1, q);
    Eigen::VectorXd t0 = Eigen::VectorXd::Zero(b.size()), tc = t0;
    t0[index(b, 0, 1, false)] = std::sqrt(3.0) / 2;
    tc[index(b, 1, 2, false)] = std::sqrt(7.5);
    const Eigen::VectorXd a0 = response(b, 0.0, t0), ac = response(b, 0.0, tc);
    double l0 = 0.0, lc = 0.0;
    for (int k = 0; k < b.size(); ++k) {
      if (b.modes()[k].m == 0) l0 += 2 * b.moment(k, 1) * a0[k];
      if (b.modes()[k].m == 1 && !b.modes()[k].sine) lc += 4 * b.moment(k, 2) * ac[k];
    }
    std::printf("peters_he Q = %d: hover L11 %.7f (Pitt-Peters 1/2), L33 %.6f (2)\n", q, l0, lc);
    CHECK(std::abs(l0 - 0.5) < 1.05 * tol0);
    CHECK(std::abs(l0 - 0.5) < prev0);
    CHECK(std::abs(lc - 2.0) < prevc);
    prev0 = std::abs(l0 - 0.5), prevc = std::abs(lc - 2.0);
    for (double chi_deg : {30.0, 60.0}) {
      const double X = std::tan(chi_deg * pi / 360);
      const Eigen::VectorXd s = response(b, X, tc);
      double m0 = 0.0;
      for (int k = 0; k < b.size(); ++k)
        if (b.modes()[k].m == 0) m0 += 2 * b.moment(k, 1) * s[k];
      if (q >= 3) CHECK(std::abs(m0 - -15 * pi / 64 * X) < 1e-13);
    }
  }
  CHECK(prevc < 4e-4);
}

// Forcing integrals: tau from a disk pressure (Basis::forcing) and from the section lift of Nb
// blades (Basis::forcing_from_blades, L_q = 2 pi r dP / Nb) against the closed-form moments the
// plugin uses for dP = CT + 4 cl r sin(psi) - 4 cm r cos(psi): tau_n^0 = CT int phi r dr,
// tau_n^1s = 4 cl int phi r^2 dr, tau_n^1c = -4 cm int phi r^2 dr, zero for m >= 2. Gauss
// quadrature exact for these polynomials, the 8-blade sum exact for harmonics below 8: 1e-15.
TEST_CASE("peters_he: forcing integrals from disk pressure and from blade lift") {
  Basis b(3, 6);
  const double ct = 0.006, cl = 2e-4, cm = -3e-4;
  auto dp = [&](double r, double psi) { return ct + 4 * cl * r * std::sin(psi) - 4 * cm * r * std::cos(psi); };
  const int nb = 8;
  const Eigen::VectorXd t1 = b.forcing(dp);
  const Eigen::VectorXd t2 = b.forcing_from_blades([&](double r, double psi) { return 2 * pi * r * dp(r, psi) / nb; }, nb, 0.3);
  for (int k = 0; k < b.size(); ++k) {
    const auto& md = b.modes()[k];
    const double expected = md.m == 0 ? ct * b.moment(k, 1) : md.m == 1 ? (md.sine ? 4 * cl : -4 * cm) * b.moment(k, 2) : 0.0;
    INFO("state (" << md.m << ", " << md.n << (md.sine ? "s" : "c") << ")");
    CHECK(std::abs(t1[k] - expected) < 1e-15);
    CHECK(std::abs(t2[k] - expected) < 1e-15);
  }
  // The plugin with these loads: its steady states are L V^-1 tau / 2 with this tau.
  auto m = model(3, 6);
  RotorCondition c;
  c.mu = 0.15, c.mu_z = 0.01;
  std::vector<double> x(m->state_count());
  m->initialize(c, {ct, cl, cm}, x);
  const double lm = std::sqrt(3.0) * x[b.lowest()], lam = c.mu_z + lm;
  const double vt = std::hypot(c.mu, lam), vm = (c.mu * c.mu + lam * (lam + lm)) / vt;
  Eigen::VectorXd v = t1 / 2;
  for (int k = 0; k < b.size(); ++k) v[k] /= b.modes()[k].m == 0 ? vt : vm;
  const Eigen::VectorXd a = response(b, std::tan(std::atan2(c.mu, lam) / 2), 2 * v);
  for (int k = 0; k < b.size(); ++k) CHECK(std::abs(a[k] - x[k]) < 1e-14);
}

// A coupled rotor drives the model by its blade sections (RotorLoads::sections): each section's
// thrust share is a point load in the pressure forcing. Sections that sample the uniform-plus-
// linear disk loading of the previous case (8 blades, Gauss–Legendre points in r: the integrand
// r dP phi is a polynomial of degree <= Q + 2, so 48 points integrate it exactly, and 8 blades sum
// harmonics 0..3 exactly) must give the same state derivatives as CT, cl, cm with the "uniform"
// assumption, to round-off (1e-12 of the largest). With the sections given, `loading` no longer
// matters, and a load moved between sections at constant totals changes the answer (the model
// reads the distribution, not only its totals).
TEST_CASE("peters_he: driven by blade section loads, the projection equals the disk-pressure forcing") {
  const double ct = 0.006, cl = 2e-4, cm = -3e-4;
  auto dp = [&](double r, double psi) { return ct + 4 * cl * r * std::sin(psi) - 4 * cm * r * std::cos(psi); };
  const int nb = 8, nr = 48;
  std::vector<double> t, w;
  rk::peters_he::detail::gauss_legendre(nr, t, w);
  std::vector<rk::SectionThrust> sections;
  double total = 0.0;
  for (int b = 0; b < nb; ++b)
    for (int i = 0; i < nr; ++i) {
      const double psi = 0.3 + 2 * pi * b / nb;
      sections.push_back({t[i], psi, 2 * t[i] * dp(t[i], psi) * w[i] / nb});
      total += sections.back().ct;
    }
  CHECK(std::abs(total - ct) < 1e-15);
  RotorCondition c;
  c.mu = 0.15, c.mu_z = 0.01, c.omega = 27.0;
  for (const std::string loading : {"uniform", "lowest_modes"}) {
    auto m = model(3, 6, loading);
    REQUIRE(m->uses_section_loads());
    Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(m->state_count(), 0.01, 0.03);
    const Eigen::VectorXd with_sections = deriv(*m, c, RotorLoads{ct, cl, cm, sections}, x);
    const Eigen::VectorXd assumed = deriv(*model(3, 6, "uniform"), c, RotorLoads{ct, cl, cm}, x);
    INFO("loading = " << loading);
    CHECK((with_sections - assumed).cwiseAbs().maxCoeff() < 1e-12 * assumed.cwiseAbs().maxCoeff());
  }
  auto m = model(3, 6);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(m->state_count(), 0.01, 0.03);
  std::vector<rk::SectionThrust> moved = sections;
  moved[5].ct += 1e-4, moved[40].ct -= 1e-4;  // same blade, inboard to outboard: CT unchanged
  const Eigen::VectorXd a = deriv(*m, c, RotorLoads{ct, cl, cm, sections}, x), b = deriv(*m, c, RotorLoads{ct, cl, cm, moved}, x);
  CHECK((a - b).cwiseAbs().maxCoeff() > 1e-3 * a.cwiseAbs().maxCoeff());
}

// Steady hover, uniform loading: momentum theory lambda = sqrt(CT/2) for the disk average. The
// model is exact in the limit (local momentum dP/(2V) is the axial-flow solution); the uniform
// pressure is not a finite sum of the pressure shapes (which vanish like sqrt(1 - r^2) at the tip),
// so each Q carries a truncation error, measured here and required to fall with Q. Tolerance per Q:
// the measured error with 10% margin (it is also what the model declares to the conformance kit).
TEST_CASE("peters_he: steady hover with uniform loading reproduces momentum inflow") {
  RotorCondition hover;
  hover.omega = 30;
  double prev = 1.0;
  for (auto [mh, q] : std::vector<std::pair<long, long>>{{0, 0}, {2, 2}, {4, 4}, {4, 8}, {6, 12}, {8, 20}}) {
    auto m = model(mh, q);
    std::vector<double> x(m->state_count());
    for (double ct : {0.002, 0.008}) {
      m->initialize(hover, {ct, 0, 0}, x);
      double avg = radial(
          [&](double r, double) {
            double s = 0;
            for (int j = 0; j < 36; ++j) s += m->inflow_ratio(hover, {ct, 0, 0}, x, r, 2 * pi * j / 36);
            return 2 * r * s / 36;
          },
          80);
      const double err = std::abs(avg / std::sqrt(ct / 2) - 1);
      if (ct == 0.002) std::printf("peters_he hover M_h = %ld, Q = %ld (%zu states): disk-average error %.3e\n", mh, q, x.size(), err);
      INFO("M_h " << mh << " Q " << q << " CT " << ct << ": error " << err);
      CHECK(err <= m->hover_momentum_tolerance());
      CHECK(err < prev * 1.0000001);
      if (ct == 0.008) prev = err;
      // The equilibrium is the state equation's.
      CHECK(deriv(*m, hover, {ct, 0, 0}, Eigen::Map<Eigen::VectorXd>(x.data(), x.size())).norm() < 1e-12);
    }
  }
  CHECK(prev < 3.5e-3);  // measured 3.21e-3 at Q = 20 (147 states)
}

// Convergence of the radial distribution: hover, unit mass flow, blade loading given as section
// lift of Nb blades. Linearised axial-flow theory (annulus momentum, the momentum–blade-element
// result) gives the local inflow dP/(2V), dP = Nb L(r) / (2 pi r): a lift linear in r (ideal twist)
// gives uniform inflow; L ~ r^3 gives inflow ~ r^2; L ~ r sqrt(1 - r^2) gives inflow ~ sqrt(1 - r^2).
// The RMS error over 0 <= r <= 0.9 must fall with every Q. A loading that stays finite at the tip
// (uniform, cubic) is not a finite sum of the pressure shapes, which vanish like sqrt(1 - r^2), so
// it converges slowly (2% at Q = 24, like 1/Q); the elliptic pressure, which vanishes there,
// converges fast (1.5e-4 at Q = 24).
TEST_CASE("peters_he: inflow distribution converges to local momentum with more radial functions") {
  struct Load {
    const char* name;
    double (*lift)(double);
    double bound;  // RMS error / peak at Q = 24: measured with 10% margin
  };
  const Load loads[] = {{"linear lift (uniform inflow)", [](double r) { return r; }, 2.5e-2},
                        {"cubic lift", [](double r) { return r * r * r; }, 3.1e-2},
                        {"elliptic pressure", [](double r) { return r * std::sqrt(std::max(0.0, 1 - r * r)); }, 1.7e-4}};
  const int blades = 4;
  for (const Load& ld : loads) {
    double prev = 1e9, last = 0;
    for (int q : {2, 4, 8, 16, 24}) {
      Basis b(0, q);
      const Eigen::VectorXd tau = b.forcing_from_blades([&](double r, double) { return ld.lift(r); }, blades, 0.0, 96);
      const Eigen::VectorXd a = response(b, 0.0, tau);
      double se = 0, peak = 0;
      const int n = 90;
      for (int i = 0; i <= n; ++i) {
        const double r = 0.9 * i / n, exact = blades * ld.lift(std::max(r, 1e-9)) / (2 * pi * std::max(r, 1e-9)) / 2;
        const double e = b.inflow(a.data(), r, 0.0) - exact;
        se += e * e, peak = std::max(peak, std::abs(exact));
      }
      const double rms = std::sqrt(se / (n + 1)) / peak;
      std::printf("peters_he %s, Q = %d: RMS error / peak %.3e\n", ld.name, q, rms);
      CHECK(rms < prev);
      prev = rms, last = rms;
    }
    INFO(ld.name);
    CHECK(last < ld.bound);
  }
}

// Hover transient of the one-state model (M_h = 0, Q = 0): (2/pi) alpha' + V alpha / (3/4) =
// tau/2 with V = lambda = sqrt(3) alpha, tau = sqrt(3)/2 CT gives the Riccati equation
// lambda' = (2 pi / 3)(lh^2 - lambda^2), lh^2 = 9 CT / 16, solved by lambda = lh tanh(2 pi lh psi / 3
// + atanh(lambda(0)/lh)). Checks the apparent mass K = 2/pi H and the mass-flow term. RK4 at 2000
// steps per rev over 2 revs: error O(h^4) ~ 1e-13; tolerance 1e-10.
TEST_CASE("peters_he: one-state hover transient follows the Riccati closed form") {
  auto m = model(0, 0);
  RotorCondition c;
  c.omega = 1.0;
  RotorLoads l{0.008, 0, 0};
  const double lh = std::sqrt(9 * 0.008 / 16);
  const int n = 4000;
  const double h = 4 * pi / n;
  auto f = [&](double a) {
    std::vector<double> xs{a}, d(1);
    m->derivatives(c, l, xs, d);
    return d[0];
  };
  const double x = rk::inflow_test::rk4(f, 0.3 * lh / std::sqrt(3.0), h, n);
  const double exact = lh * std::tanh(2 * pi / 3 * lh * 4 * pi + std::atanh(0.3));
  INFO("error " << std::abs(std::sqrt(3.0) * x - exact));
  CHECK(std::abs(std::sqrt(3.0) * x - exact) < 1e-10);
}

// Forward flight, thrust only. Where the models coincide: the mean inflow obeys Glauert's
// momentum relation lambda_m V_T = c CT with the same constant c as in hover (the m = 0 block of L
// does not depend on skew), so lambda_m equals Glauert's root for the thrust 2c CT exactly
// (tolerance 1e-13); the lateral (sin psi) inflow vanishes; the longitudinal first-moment gradient
// grows as tan(chi/2) like Pitt–Peters' 15pi/32 tan(chi/2), in a fixed ratio. For three states with
// the Pitt–Peters loading the ratio is (2pi/3)/(15pi/32) = 64/45 (the constants of the L-structure
// test); tolerance 1e-12.
TEST_CASE("peters_he: forward-flight steady inflow against Glauert and the Pitt-Peters gains") {
  for (auto [mh, q, loading] : std::vector<std::tuple<long, long, std::string>>{{1, 1, "lowest_modes"}, {4, 4, "uniform"}, {6, 10, "uniform"}}) {
    auto m = model(mh, q, loading);
    Basis b(static_cast<int>(mh), static_cast<int>(q));
    std::vector<double> x(m->state_count());
    RotorCondition hover;
    m->initialize(hover, {0.006, 0, 0}, x);
    const double lh = std::sqrt(3.0) * x[b.lowest()], cc = lh * lh / 0.006;
    double ratio0 = 0;
    for (double mu : {0.05, 0.15, 0.3}) {
      RotorCondition c;
      c.mu = mu, c.mu_z = 0.02, c.omega = 25;
      m->initialize(c, {0.006, 0, 0}, x);
      const double lm = std::sqrt(3.0) * x[b.lowest()];
      CHECK(lm == Approx(rk::momentum::glauert_induced_inflow(2 * cc * 0.006, mu, 0.02)).epsilon(1e-13));
      // First moments in Pitt–Peters' definitions.
      double l0 = 0, lc = 0, ls = 0;
      for (int k = 0; k < b.size(); ++k) {
        const auto& md = b.modes()[k];
        if (md.m == 0) l0 += 2 * b.moment(k, 1) * x[k];
        if (md.m == 1) (md.sine ? ls : lc) += 4 * b.moment(k, 2) * x[k];
      }
      const double chi = std::atan2(mu, 0.02 + lm), gain = lc / l0 / (15 * pi / 32 * std::tan(chi / 2));
      std::printf("peters_he M_h = %ld Q = %ld %s mu = %.2f: lambda_m %.6f, lambda_c/lambda_0 = %.4f x Pitt-Peters\n", mh, q,
                  loading.c_str(), mu, lm, gain);
      CHECK(std::abs(ls) < 1e-15);
      if (ratio0 == 0) ratio0 = gain;
      CHECK(gain == Approx(ratio0).epsilon(1e-12));
      if (q == 1) CHECK(gain == Approx(64.0 / 45).epsilon(1e-12));
    }
  }
}

TEST_CASE("peters_he: exact state Jacobian agrees with finite differences in skewed flow") {
  auto m = model(4, 6);
  RotorCondition c;
  c.omega = 30, c.mu = 0.25, c.mu_z = -0.01;
  RotorLoads l{0.006, 1e-4, 2e-4};
  const int n = m->state_count();
  std::vector<double> x(n);
  m->initialize(c, l, x);
  for (int k = 0; k < n; ++k) x[k] *= 1.0 + 0.1 * std::sin(k + 1.0);
  Eigen::MatrixXd J(n, n), fd(n, n);
  REQUIRE(m->state_jacobian(c, l, x, J));
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd xp = Eigen::Map<Eigen::VectorXd>(x.data(), n), xm = xp;
    xp[j] += 1e-7, xm[j] -= 1e-7;
    fd.col(j) = (deriv(*m, c, l, xp) - deriv(*m, c, l, xm)) / 2e-7;
  }
  CHECK((J - fd).cwiseAbs().maxCoeff() < 1e-6 * fd.cwiseAbs().maxCoeff());
}

TEST_CASE("peters_he: bad input is refused with one sentence") {
  static rk::inflow_test::Library l(ROTORKIT_PLUGIN_FILE);
  CHECK_THROWS_WITH(l.make<rk::Inflow>("inflow", "peters_he", {{"harmonics", 4L}, {"max_power", 2L}}),
                    Catch::Contains("max_power >= harmonics"));
  auto m = model(2, 2);
  std::vector<double> x(2);
  CHECK_THROWS_WITH(m->inflow_ratio({}, {}, x, 0.5, 0.0), Catch::Contains("needs its 6 states"));
}

TEST_CASE("peters_he passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

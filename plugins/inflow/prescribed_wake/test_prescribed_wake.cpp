#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <numbers>

#include <rotorkit/conformance.hpp>
#include <rotorkit/inflow.hpp>
#include <rotorkit/numerics/momentum.hpp>
#include <rotorkit/plot.hpp>

#include "../common/inflow_test.hpp"
#include "../common/wake_geometry.hpp"
#include "beddoes_wake.hpp"

using rk::RotorCondition;
using rk::RotorLoads;
constexpr double pi = std::numbers::pi;

namespace {
rk::inflow_test::Library& lib() {
  static rk::inflow_test::Library l(ROTORKIT_PLUGIN_FILE);
  return l;
}
std::unique_ptr<rk::Inflow> make(std::map<std::string, rk::ParamValue> v) {
  return lib().make<rk::Inflow>("inflow", "prescribed_wake", std::move(v));
}
}  // namespace

// Many blades with uniform circulation turn the tip vortices into a semi-infinite cylindrical
// vortex sheet of strength gamma = Nb Gamma / (2 pi lambda R), whose velocity in the disk plane
// inside the sheet is exactly gamma / 2 (Branlard & Gaunaa 2015; the root vortices cancel it
// inside the root cutout). With the momentum transport velocity this is the momentum inflow of
// the loaded annulus. Nb = 16, 40 turns, 72 steps per turn: measured 0.25% low, which is the
// truncated far wake (gamma/2 (1 - z/sqrt(1 + z^2)) at z = 14 R: 0.25%); tolerance 1%.
TEST_CASE("prescribed_wake: many-bladed rigid helix in hover gives momentum inflow on the annulus") {
  const double ct = 0.006, r0 = 0.15;
  auto m = make({{"blades", 16L}, {"turns", 40.0}, {"steps_per_rev", 72L}, {"root_cutout", r0}, {"core_radius", 0.02}});
  RotorCondition c;
  RotorLoads l{ct, 0, 0};
  const double la = std::sqrt(ct / (2 * (1 - r0 * r0)));
  for (double r : {0.35, 0.55, 0.75, 0.9}) {
    double li = m->inflow_ratio(c, l, {}, r, 0.3);
    INFO("r = " << r << ": lambda_i / lambda_momentum = " << li / la);
    CHECK(std::abs(li / la - 1) < 0.01);
  }
  CHECK(std::abs(m->inflow_ratio(c, l, {}, 0.05, 0.3)) < 0.05 * la);  // inside the root vortices
}

// Skewed rigid helix (undistorted wake of Coleman, Feingold & Stempin, NACA WR L-126, 1945): the
// normal induced velocity at the disk centre equals the Glauert momentum value CT / (2 V_T);
// Coleman's longitudinal gradient (1 + tan(chi/2) x/R) makes the aft disk inflow larger than the
// front. Nb = 16, 60 turns, 72 steps: measured within 2e-4; tolerance 0.5% (wake truncation and
// the polygonal helix).
TEST_CASE("prescribed_wake: skewed helix gives Glauert inflow at the disk centre") {
  auto m = make({{"blades", 16L}, {"turns", 60.0}, {"steps_per_rev", 72L}, {"root_cutout", 0.0}, {"core_radius", 0.02}});
  for (double mu : {0.05, 0.1, 0.2}) {
    RotorCondition c;
    c.mu = mu, c.mu_z = 0.01;
    RotorLoads l{0.006, 0, 0};
    double li = rk::momentum::glauert_induced_inflow(0.006, mu, 0.01);
    double centre = m->inflow_ratio(c, l, {}, 0.0, 0.0);
    INFO("mu = " << mu << ": centre inflow / Glauert = " << centre / li);
    CHECK(std::abs(centre / li - 1) < 0.005);
    CHECK(m->inflow_ratio(c, l, {}, 0.5, 0.0) > m->inflow_ratio(c, l, {}, 0.5, pi));  // aft > front
  }
}

// Landgrebe's wake: its geometry functions and its disk-average inflow. The average is a
// plausibility band, not a reference value: with uniform circulation, a sheet of Landgrebe's
// far-wake pitch (descent k2 ~ -1.41 sqrt(CT/2)) gives ~0.73 sqrt(CT/2) at the disk, and the slow
// near-wake descent k1 keeps vorticity near the disk and raises it; measured 0.78 (2 blades,
// 30 turns). Band [0.65, 0.95].
TEST_CASE("prescribed_wake: Landgrebe hover geometry and inflow") {
  const double ct = 0.006;
  rk::wake::Landgrebe lg{ct, 0.1, -8.0, 2};
  CHECK(lg.k1() == Approx(-0.25 * (0.06 - 0.008)));
  CHECK(lg.k2() == Approx(-(1.41 - 0.1128) * std::sqrt(0.003)));
  CHECK(lg.radius(0.0) == 1.0);
  CHECK(lg.radius(1e3) == Approx(0.78));
  CHECK(lg.tip(0.0, pi).z() == Approx(lg.k1() * pi));
  CHECK(lg.tip(0.0, 3 * pi).z() == Approx(lg.k1() * pi + lg.k2() * 2 * pi));
  auto m = make({{"geometry", std::string("landgrebe")}, {"twist_deg", -8.0}});
  RotorCondition c;
  RotorLoads l{ct, 0, 0};
  double sum = 0;
  const int n = 40;
  for (int i = 0; i < n; ++i) {
    double r = (i + 0.5) / n;
    sum += m->inflow_ratio(c, l, {}, r, 0.0) * r;
  }
  double avg = 2 * sum / n;
  INFO("Landgrebe wake disk-average inflow / sqrt(CT/2) = " << avg / std::sqrt(ct / 2));
  CHECK(avg / std::sqrt(ct / 2) > 0.65);
  CHECK(avg / std::sqrt(ct / 2) < 0.95);
  c.mu = 0.1;
  CHECK_THROWS_WITH(m->inflow_ratio(c, l, {}, 0.5, 0.0), Catch::Contains("hover wake"));
}

// Beddoes' generalised wake (Beddoes 1985; Leishman, Principles of Helicopter Aerodynamics, 2nd
// ed., ch. 10, eqs. 10.81-10.86). The closed-form displacement is checked three ways: against
// Beddoes' own three cases for the tip vortex (10.84 still over the disk, 10.85 released at the
// rear half, 10.86 crossed the rear edge: algebraically the same, so tolerance 1e-14 of the
// displacement), against a direct numerical integration of the assumed inflow (10.81, 10.82)
// along the element's path (midpoint rule, 2e5 steps: O(h) at the rear-edge jump, ~1e-7;
// tolerance 1e-6), and in its limits: E = 0 with the far-wake factor 1 is the rigid helix
// (1e-15), and the geometry is mirror symmetric about the x axis (|y|^3: exact).
TEST_CASE("prescribed_wake: Beddoes wake geometry, its integral and its limits") {
  const double mu = 0.15, mu_z = 0.01, l0 = 0.025, E = rk::wake::Beddoes::distortion(0.5, mu, mu_z + l0);
  CHECK(E == Approx(0.5 * std::atan(mu / (mu_z + l0))));
  const rk::wake::Beddoes b{mu, mu_z, l0, E};
  double worst_cases = 0, worst_ode = 0, worst_sym = 0, worst_helix = 0;
  const rk::wake::Beddoes flat{mu, mu_z, l0, 0.0, 1.0};
  const rk::wake::RigidHelix helix{mu, mu_z + l0};
  for (double pb : {0.0, 0.7, 2.0, 3.3, 4.4, 5.9})
    for (double pw : {0.3, 1.5, 4.0, 9.0, 20.0}) {
      const double a = pb - pw, x0 = std::cos(a), y = std::sin(a), xt = x0 + mu * pw, g = 1 - E * std::abs(y * y * y);
      // Beddoes' cases for the tip vortex, as published.
      double integral;
      if (xt < -x0) integral = l0 * (1 + E * (x0 + 0.5 * mu * pw - std::abs(y * y * y))) * pw;  // 10.84
      else if (x0 > 0) integral = 2 * l0 * g * pw;                                               // 10.85
      else integral = 2 * l0 * xt * g / mu;                                                       // 10.86
      const Eigen::Vector3d p = b.point(1.0, pb, pw);
      worst_cases = std::max(worst_cases, std::abs(p.z() - (-mu_z * pw - integral)) / std::abs(p.z()));
      CHECK(p.x() == Approx(xt));
      CHECK(p.y() == Approx(y));
      // Direct integration of dz/dt = -mu_z - lambda_i(x(t), y) at radii 1 and 0.3.
      for (double r : {1.0, 0.3}) {
        const int n = 200000;
        double z = 0;
        const double h = pw / n, xr = r * std::cos(a), yr = r * std::sin(a);
        for (int i = 0; i < n; ++i) {
          double x = xr + mu * (i + 0.5) * h;
          bool over = x * x + yr * yr < 1 && !(r == 1.0 && x0 > 0);  // the tip at the rear half starts on the edge
          z -= h * (mu_z + (over ? b.over_disk(x, yr) : b.behind_disk(yr)));
        }
        worst_ode = std::max(worst_ode, std::abs(b.point(r, pb, pw).z() - z));
      }
      // Mirror symmetry: release azimuth a and -a.
      const Eigen::Vector3d m = b.point(1.0, pw - a, pw);
      worst_sym = std::max({worst_sym, std::abs(m.x() - p.x()), std::abs(m.y() + p.y()), std::abs(m.z() - p.z())});
      for (double r : {1.0, 0.15}) worst_helix = std::max(worst_helix, (flat.point(r, pb, pw) - helix.point(r, pb, pw)).norm());
    }
  INFO("vs Beddoes' cases " << worst_cases << ", vs integration " << worst_ode << ", symmetry " << worst_sym
                            << ", E = 0 vs rigid helix " << worst_helix);
  CHECK(worst_cases < 1e-14);
  CHECK(worst_ode < 1e-6);
  CHECK(worst_sym < 1e-14);  // the mirrored azimuth psi_w - a is rounded: a few ulps of 2 pi
  CHECK(worst_helix < 1e-15);
  // The area mean of the assumed disk inflow is lambda0 (1 - E <|y|^3>), <|y|^3> = 8 / (15 pi) over
  // the unit disk: Beddoes' distribution carries momentum lambda0 only to within 0.17 E. Polar
  // midpoint quadrature 400 x 400: error ~1e-6; tolerance 1e-5.
  double sum = 0;
  const int nr = 400, np = 400;
  for (int i = 0; i < nr; ++i)
    for (int j = 0; j < np; ++j) {
      double r = (i + 0.5) / nr, t = 2 * pi * (j + 0.5) / np;
      sum += b.over_disk(r * std::cos(t), r * std::sin(t)) * r;
    }
  const double mean = 2 * sum / (nr * np) / l0;
  INFO("disk-mean distortion factor " << mean);
  CHECK(std::abs(mean - (1 - 8 * E / (15 * pi))) < 1e-5);
  // The plugin with beddoes_e = 0 and beddoes_far_factor = 1 answers the rigid helix's inflow
  // (same filaments up to rounding of the positions: 1e-12 relative).
  auto bm = make({{"geometry", std::string("beddoes")}, {"beddoes_e", 0.0}, {"beddoes_far_factor", 1.0}});
  auto hm = make({});
  RotorCondition c;
  c.mu = mu, c.mu_z = mu_z;
  RotorLoads l{0.006, 0, 0};
  for (double r : {0.2, 0.6, 0.95})
    for (double psi : {0.0, 2.0, 4.5}) {
      const double ref = hm->inflow_ratio(c, l, {}, r, psi);
      CHECK(std::abs(bm->inflow_ratio(c, l, {}, r, psi) - ref) < 1e-12 * std::abs(ref));
    }
}

// Inflow at the disk of the Beddoes wake (Biot-Savart sum over its filaments) against the uniform
// momentum (Glauert) value, 16 blades, 60 turns, 72 steps, mu = 0.1 ... 0.25, CT = 0.006, e = 1/2,
// disk average by an 8 x 9 (r, psi) midpoint rule. Not an identity: the prescribed geometry is not
// force free, and Beddoes' assumed inflow has the mean lambda0 (1 - 8E/(15 pi)) over the disk and
// 2 lambda0 behind it. Measured 1.038, 1.039, 0.972 of Glauert (1.039, 1.020, 0.984 with a 10 x 12
// rule); tolerance 5%. The aft disk sees more than twice the front's inflow (Coleman's
// longitudinal gradient, stronger here than the E x Beddoes assumes).
TEST_CASE("prescribed_wake: Beddoes wake inflow at the disk against momentum theory") {
  const double ct = 0.006;
  for (double e : {0.5}) {
    auto m = make({{"geometry", std::string("beddoes")}, {"beddoes_e", e}, {"blades", 16L}, {"turns", 60.0},
                   {"steps_per_rev", 72L}, {"root_cutout", 0.0}, {"core_radius", 0.02}});
    for (double mu : {0.1, 0.15, 0.25}) {
      RotorCondition c;
      c.mu = mu, c.mu_z = 0.01;
      RotorLoads l{ct, 0, 0};
      const double li = rk::momentum::glauert_induced_inflow(ct, mu, 0.01);
      double sum = 0;
      const int nr = 8, np = 9;
      for (int i = 0; i < nr; ++i)
        for (int j = 0; j < np; ++j) sum += m->inflow_ratio(c, l, {}, (i + 0.5) / nr, 2 * pi * j / np) * (i + 0.5) / nr;
      const double avg = 2 * sum / (nr * np) / li;
      const double front = m->inflow_ratio(c, l, {}, 0.7, pi), aft = m->inflow_ratio(c, l, {}, 0.7, 0.0);
      INFO("e = " << e << " mu = " << mu << ": disk average / Glauert " << avg << ", front " << front / li << ", aft "
                  << aft / li);
      CHECK(std::abs(avg - 1) < 0.05);
      CHECK(aft > 2 * front);
    }
  }
}

// Plots for docs/validation/wakes.md: the tip vortex of one blade (now at psi = 0) over three
// turns, mu = 0.15, mu_z = 0.01, CT = 0.006, side and top views; written to the working directory.
TEST_CASE("prescribed_wake: Beddoes tip-vortex plots") {
  const double mu = 0.15, mu_z = 0.01, li = rk::momentum::glauert_induced_inflow(0.006, mu, mu_z);
  const rk::wake::RigidHelix helix{mu, mu_z + li};
  const rk::wake::Beddoes b{mu, mu_z, li, rk::wake::Beddoes::distortion(0.5, mu, mu_z + li)};
  const rk::wake::Beddoes b0{mu, mu_z, li, 0.0};
  rk::PlotSeries sh, sb, s0, top, disk;
  sh.name = "rigid helix", sb.name = "Beddoes, E = chi/2", s0.name = "Beddoes, E = 0";
  top.name = "tip vortex (top view)", disk.name = "disk";
  sh.dashed = true;
  for (int k = 0; k <= 3 * 72; ++k) {
    double pw = 2 * pi * k / 72;
    Eigen::Vector3d h = helix.point(1, 0, pw), p = b.point(1, 0, pw), q = b0.point(1, 0, pw);
    sh.x.push_back(h.x()), sh.y.push_back(h.z());
    sb.x.push_back(p.x()), sb.y.push_back(p.z());
    s0.x.push_back(q.x()), s0.y.push_back(q.z());
    top.x.push_back(p.x()), top.y.push_back(p.y());
  }
  for (int k = 0; k <= 72; ++k) disk.x.push_back(std::cos(2 * pi * k / 72)), disk.y.push_back(std::sin(2 * pi * k / 72));
  disk.dashed = true;
  rk::Plot side{"Tip vortex, side view (mu = 0.15, CT = 0.006)", "x / R (aft)", "z / R", {sh, s0, sb}};
  rk::Plot plan{"Tip vortex, top view (mu = 0.15)", "x / R (aft)", "y / R (advancing side)", {top, disk}};
  std::ofstream("wakes_beddoes_side.svg") << side.svg();
  std::ofstream("wakes_beddoes_top.svg") << plan.svg();
  CHECK(sb.y.back() < sh.y.back());  // behind the disk Beddoes' wake descends at 2 lambda0
}

TEST_CASE("prescribed_wake passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

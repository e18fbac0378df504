// The loads engineers read: acp_loads, rotor_loads, rotor_harmonics (sdk rotorkit/numerics/aero_output.hpp)
// and blade_loads (sdk rotorkit/numerics/blade_loads.hpp) as static, transient and periodic write them, and
// the rotor-disk map plot (rk::DiskMap), each against values computed by hand.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/numerics/aero_output.hpp>
#include <rotorkit/numerics/blade_loads.hpp>
#include <rotorkit/numerics/harmonics.hpp>
#include <rotorkit/kernel/testing.hpp>
#include <rotorkit/plot.hpp>

namespace {

constexpr double pi = std::numbers::pi;
using rk::testing::Csv;
using rk::testing::read_csv;

// Rows of a table whose text column `col` equals `value`.
std::vector<std::size_t> rows_where(const Csv& csv, const std::string& col, const std::string& value) {
  std::vector<std::size_t> out;
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    if (csv.text(r, col) == value) out.push_back(r);
  return out;
}

// A rotor of rigid blades, each clamped at its root and tip nodes (no structural DOF: the loads are
// the aerodynamics alone), one or more aerosegments of constant chord and pitch over [r0, r1],
// simple_airloads (cl = a alpha, cd = cd0) and no inflow model, so that every section sees
// u_T = Omega r + V sin psi, u_P = 0, alpha = theta. A scalar DOF on a spring, unrelated to the
// rotor, gives static and periodic something to solve.
struct Rotor {
  int blades = 2;
  double omega = 30.0, R = 5.0, r0 = 1.0, r1 = 5.0, chord = 0.3, theta = 0.1, a = 5.73, cd0 = 0.01, V = 0.0;
  int segments = 1;
  std::string analyses = "[[analyses]]\ntype = \"static\"\n";

  std::string toml() const {
    return fmt::format(R"(
global_frame = {{ velocity = [{9}, 0.0, 0.0] }}
[[nodes]]
name = "dummy"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "dummy"
mass = 1.0
[[elements]]
type = "spring"
nodes = ["dummy"]
k = 100.0

[[subsystems]]
name = "rotor"
kind = "rotor"
blades = {0}
omega = {1}
[[subsystems.primitives]]
name = "blade"
[[subsystems.primitives.nodes]]
name = "root"
position = [0.0, 0.0, 0.0]
[[subsystems.primitives.nodes]]
name = "tip"
position = [{2}, 0.0, 0.0]
[[subsystems.primitives.constraints]]
type = "fix"
name = "clamp_root"
node = "root"
[[subsystems.primitives.constraints]]
type = "fix"
name = "clamp_tip"
node = "tip"
[[subsystems.aero]]
primitive = "blade"
span = [{3}, {4}]
count = {10}
chord = [{5}]
twist = [{6}]
airloads = {{ type = "simple_airloads", lift_slope = {7}, cd0 = {8} }}
{11}
)",
                       blades, omega, R, r0, r1, chord, theta, a, cd0, 0.0 - V, segments, analyses);
  }
};

}  // namespace

TEST_CASE("acp_loads: one clamped blade segment at a known angle of attack, by hand (static)") {
  // Hover, no inflow: u_T = Omega r, u_P = 0, alpha = theta; q = rho (Omega r)^2 / 2,
  // lift = q c a theta, drag = q c cd0, acting up (+z) and aft (-y of a counter-clockwise blade).
  Rotor m;
  rk::testing::Session s;
  const auto out = s.run(m.toml());
  const Csv csv = read_csv(out / "acp_loads.csv");
  const std::vector<std::string> columns = {"time", "supercomponent", "component", "blade", "segment", "r", "r_over_R", "chord", "psi_deg",
                                            "ut", "up", "ur", "inflow_ratio", "theta_deg", "alpha_deg", "mach", "cl", "cd", "cm", "lift",
                                            "drag", "moment", "normal_force", "fx", "fy", "fz", "mx", "my", "mz"};
  CHECK(csv.columns == columns);
  REQUIRE(csv.rows.size() == 2);  // one ACP on each of the two blades
  const double r = 0.5 * (m.r0 + m.r1), q = 0.5 * 1.225 * std::pow(m.omega * r, 2);
  const double lift = q * m.chord * m.a * m.theta, drag = q * m.chord * m.cd0;
  for (std::size_t row = 0; row < 2; ++row) {
    INFO("row " << row);
    CHECK(csv.text(row, "supercomponent") == "rotor");
    CHECK(csv.text(row, "component") == fmt::format("blade_b{}", row + 1));
    CHECK(csv.number(row, "blade") == static_cast<double>(row + 1));
    CHECK(csv.number(row, "segment") == 1.0);
    CHECK(csv.number(row, "r") == Approx(r).epsilon(1e-14));
    CHECK(csv.number(row, "r_over_R") == Approx(r / m.R).epsilon(1e-14));
    CHECK(csv.number(row, "psi_deg") == Approx(180.0 * row).margin(1e-12));
    CHECK(csv.number(row, "ut") == Approx(m.omega * r).epsilon(1e-13));
    CHECK(std::abs(csv.number(row, "up")) < 1e-12);
    CHECK(csv.number(row, "inflow_ratio") == 0.0);
    CHECK(csv.number(row, "alpha_deg") == Approx(m.theta * 180 / pi).epsilon(1e-13));
    CHECK(csv.number(row, "mach") == Approx(m.omega * r / 340.3).epsilon(1e-13));
    CHECK(csv.number(row, "cl") == Approx(m.a * m.theta).epsilon(1e-13));
    CHECK(csv.number(row, "cd") == Approx(m.cd0).epsilon(1e-13));
    CHECK(csv.number(row, "lift") == Approx(lift).epsilon(1e-12));
    CHECK(csv.number(row, "drag") == Approx(drag).epsilon(1e-12));
    CHECK(csv.number(row, "normal_force") == Approx(lift).epsilon(1e-12));
    CHECK(csv.number(row, "fz") == Approx(lift).epsilon(1e-12));
    CHECK(csv.number(row, "fy") == Approx(-drag).epsilon(1e-12));
    CHECK(std::abs(csv.number(row, "fx")) < 1e-12 * lift);
    CHECK(std::abs(csv.number(row, "mx")) + std::abs(csv.number(row, "my")) + std::abs(csv.number(row, "mz")) < 1e-12 * lift);
  }
}

TEST_CASE("rotor_loads: thrust, torque, power, CT, CP and FM of two clamped blades in hover, by hand (static)") {
  Rotor m;
  rk::testing::Session s;
  const auto out = s.run(m.toml());
  const Csv csv = read_csv(out / "rotor_loads.csv");
  const std::vector<std::string> head = {"time", "rotor", "psi_deg", "thrust", "h_force", "y_force", "roll", "pitch", "torque", "power",
                                         "ct", "cq", "cp", "ct_sigma", "figure_of_merit", "solidity", "mu", "mu_z", "lambda_i"};
  REQUIRE(csv.columns.size() >= head.size());
  CHECK(std::vector<std::string>(csv.columns.begin(), csv.columns.begin() + static_cast<long>(head.size())) == head);
  for (const char* c : {"fx_shaft", "mz_shaft", "fx_global", "mz_global", "inflow_ct", "inflow_cl", "inflow_cm"})
    CHECK(std::find(csv.columns.begin(), csv.columns.end(), c) != csv.columns.end());
  REQUIRE(csv.rows.size() == 1);
  const double r = 0.5 * (m.r0 + m.r1), w = m.r1 - m.r0, q = 0.5 * 1.225 * std::pow(m.omega * r, 2);
  const double T = m.blades * q * m.chord * m.a * m.theta * w, Q = m.blades * q * m.chord * m.cd0 * w * r;
  const double A = pi * m.R * m.R, tip = m.omega * m.R, ct = T / (1.225 * A * tip * tip), cp = Q * m.omega / (1.225 * A * tip * tip * tip);
  const double sigma = m.blades * m.chord / (pi * m.R);  // N c / (pi R): a root cutout does not lower it
  CHECK(csv.text(0, "rotor") == "rotor");
  CHECK(csv.number(0, "thrust") == Approx(T).epsilon(1e-12));
  CHECK(csv.number(0, "fz_shaft") == Approx(T).epsilon(1e-12));
  CHECK(csv.number(0, "fz_global") == Approx(T).epsilon(1e-12));
  CHECK(csv.number(0, "torque") == Approx(Q).epsilon(1e-12));
  CHECK(csv.number(0, "mz_shaft") == Approx(-Q).epsilon(1e-12));  // the air turns a counter-clockwise rotor back
  CHECK(csv.number(0, "power") == Approx(Q * m.omega).epsilon(1e-12));
  CHECK(csv.number(0, "ct") == Approx(ct).epsilon(1e-12));
  CHECK(csv.number(0, "cp") == Approx(cp).epsilon(1e-12));
  CHECK(csv.number(0, "solidity") == Approx(sigma).epsilon(1e-12));
  CHECK(csv.number(0, "ct_sigma") == Approx(ct / sigma).epsilon(1e-12));
  CHECK(csv.number(0, "figure_of_merit") == Approx(std::pow(ct, 1.5) / (std::sqrt(2.0) * cp)).epsilon(1e-12));
  // Two opposite blades: no in-plane force or hub moment.
  for (const char* c : {"h_force", "y_force", "roll", "pitch", "mu", "mu_z", "lambda_i"}) CHECK(std::abs(csv.number(0, c)) < 1e-12 * T);
}

TEST_CASE("rotor_harmonics in forward flight: two clamped blades, mean and 2P thrust by hand, odd harmonics zero (periodic)") {
  // u_T = Omega r + V sin psi on blade k at psi + k pi: the thrust of the two blades is
  //   T = sum_seg rho c a theta w [(Omega r)^2 + V^2 sin^2 psi] = sum rho c a theta w [(Omega r)^2 + V^2/2 - V^2/2 cos 2 psi],
  // the mean and a 2P cosine; 1P and 3P vanish (identical blades), and so do 4P (no sin^4 term).
  Rotor m;
  m.V = 20.0, m.segments = 4, m.cd0 = 0.0;
  m.analyses = "[[analyses]]\ntype = \"periodic\"\nazimuth_step_deg = 10.0\n";
  rk::testing::Session s;
  const auto out = s.run(m.toml());
  const Csv h = read_csv(out / "rotor_harmonics.csv");
  CHECK(h.columns == std::vector<std::string>{"rotor", "quantity", "harmonic", "cosine", "sine", "amplitude", "phase_deg"});
  CHECK(h.rows.size() == 14 * 5);  // 14 quantities, harmonics 0 .. 2N = 4
  double k = 0, sum_r2 = 0;
  for (int i = 0; i < m.segments; ++i) sum_r2 += std::pow(m.r0 + (i + 0.5) * (m.r1 - m.r0) / m.segments, 2);
  k = 1.225 * m.chord * m.a * m.theta * (m.r1 - m.r0) / m.segments;
  const double mean = k * (m.omega * m.omega * sum_r2 + m.segments * m.V * m.V / 2), c2 = -k * m.segments * m.V * m.V / 2;
  std::map<long, std::pair<double, double>> thrust;
  for (std::size_t r : rows_where(h, "quantity", "thrust")) thrust[std::lround(h.number(r, "harmonic"))] = {h.number(r, "cosine"), h.number(r, "sine")};
  REQUIRE(thrust.size() == 5);
  CHECK(thrust[0].first == Approx(mean).epsilon(1e-12));
  CHECK(thrust[2].first == Approx(c2).epsilon(1e-10));
  CHECK(std::abs(thrust[2].second) < 1e-10 * mean);
  for (long n : {1L, 3L, 4L}) CHECK(std::hypot(thrust[n].first, thrust[n].second) < 1e-10 * mean);
  // The same thrust in rotor_loads over the converged period, one row per step and its end.
  const Csv loads = read_csv(out / "rotor_loads.csv");
  REQUIRE(loads.rows.size() == 37);
  for (std::size_t r = 0; r < loads.rows.size(); ++r) {
    const double psi = loads.number(r, "psi_deg") * pi / 180;
    CHECK(loads.number(r, "thrust") == Approx(mean + c2 * std::cos(2 * psi)).epsilon(1e-11));
  }
  // acp_loads: blade 1's section at psi = 90 deg sees Omega r + V.
  const Csv acp = read_csv(out / "acp_loads.csv");
  CHECK(acp.rows.size() == 37 * 2 * 4);
  bool seen = false;
  for (std::size_t r = 0; r < acp.rows.size(); ++r)
    if (acp.number(r, "blade") == 1 && std::abs(acp.number(r, "psi_deg") - 90) < 1e-9) {
      seen = true;
      CHECK(acp.number(r, "ut") == Approx(m.omega * acp.number(r, "r") + m.V).epsilon(1e-12));
    }
  CHECK(seen);
  // blade_loads over the period: blade 1's root (clamped, at the centre) carries its lift,
  // sum_seg rho c a theta w (Omega r + V sin psi)^2 / 2 at psi = Omega t.
  const Csv blades = read_csv(out / "blade_loads.csv");
  REQUIRE(blades.rows.size() == 37 * 2 * 2);  // steps, blades, nodes (root and tip)
  int roots = 0;
  for (std::size_t r = 0; r < blades.rows.size(); ++r) {
    if (blades.number(r, "blade") != 1.0 || blades.text(r, "station") != "root") continue;
    ++roots;
    const double psi = m.omega * blades.number(r, "time");
    double lift = 0;
    for (int i = 0; i < m.segments; ++i) lift += k / 2 * std::pow(m.omega * (m.r0 + (i + 0.5) * (m.r1 - m.r0) / m.segments) + m.V * std::sin(psi), 2);
    CHECK(blades.number(r, "flap_shear") == Approx(lift).epsilon(1e-11));
  }
  CHECK(roots == 37);
  // The plots of the period.
  for (const char* f : {"periodic_rotor_normal_force_azimuth.svg", "periodic_rotor_spanwise_loading.svg", "periodic_rotor_disk_alpha.svg",
                        "periodic_rotor_disk_normal_force.svg"})
    CHECK(std::filesystem::exists(out / f));
}

TEST_CASE("transient writes acp_loads and rotor_loads at every output step") {
  Rotor m;
  m.V = 20.0;
  m.analyses = "[[analyses]]\ntype = \"transient\"\nazimuth_step_deg = 10.0\nsteps = 9\noutput_every = 3\n";
  rk::testing::Session s;
  const auto out = s.run(m.toml());
  const Csv loads = read_csv(out / "rotor_loads.csv"), acp = read_csv(out / "acp_loads.csv");
  REQUIRE(loads.rows.size() == 4);  // the start and steps 3, 6, 9
  CHECK(acp.rows.size() == 4 * 2);
  for (std::size_t r = 0; r < 4; ++r) CHECK(loads.number(r, "psi_deg") == Approx(30.0 * r).margin(1e-9));
  CHECK_FALSE(std::filesystem::exists(out / "rotor_harmonics.csv"));
}

// A cantilever blade of linear beams along x from the root (clamped) to the tip at L, and a tip
// load (force P, moment C, blade axes) on every blade of a rotor that does not turn. Statics of the
// part outboard of node j (linear theory, as the linear beams: the reference geometry):
// F = P, M = C + (L - r_j) e_x x P, in the blade axes whichever blade. The section loads are the
// beams' end loads, exact to round-off.
TEST_CASE("blade_loads of a cantilever under a tip load: shear and bending along the span against statics (static)") {
  const double L = 4.0;
  const int n = 4;
  const Eigen::Vector3d P(300.0, -200.0, 900.0), C(40.0, -25.0, 60.0);
  std::string prim;
  for (int k = 0; k <= n; ++k) prim += fmt::format("[[subsystems.primitives.nodes]]\nname = \"n{}\"\nposition = [{}, 0.0, 0.0]\n", k, L * k / n);
  for (int k = 0; k < n; ++k)
    prim += fmt::format("[[subsystems.primitives.elements]]\ntype = \"linear_beam\"\nname = \"beam{}\"\nnodes = [\"n{}\", \"n{}\"]\n"
                        "EA = 1.0e11\nEIy = 2.0e9\nEIz = 3.0e9\nGJ = 1.0e9\n",
                        k, k, k + 1);
  const std::string toml = fmt::format(R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
blades = 3
[[subsystems.primitives]]
name = "blade"
{}
[[subsystems.primitives.constraints]]
type = "fix"
name = "clamp"
node = "n0"
[[subsystems.primitives.elements]]
type = "applied_load"
name = "tip_load"
node = "n{}"
force = [{}, {}, {}]
moment = [{}, {}, {}]
[[analyses]]
type = "static"
method = "linear"
)",
                                       prim, n, P.x(), P.y(), P.z(), C.x(), C.y(), C.z());
  rk::testing::Session s;
  const auto out = s.run(toml);
  const Csv csv = read_csv(out / "blade_loads.csv"), reactions = read_csv(out / "reactions.csv");
  CHECK(csv.columns == std::vector<std::string>{"time", "rotor", "blade", "node", "station", "r", "fx", "fy", "fz", "mx", "my", "mz", "tension",
                                                "lag_shear", "flap_shear", "torsion", "lag_moment", "flap_moment"});
  REQUIRE(csv.rows.size() == 3 * (n + 1));
  for (int b = 1; b <= 3; ++b) {
    for (int k = 0; k <= n; ++k) {
      const std::size_t row = static_cast<std::size_t>((b - 1) * (n + 1) + k);
      INFO("blade " << b << ", node n" << k);
      CHECK(csv.number(row, "blade") == static_cast<double>(b));
      CHECK(csv.text(row, "node") == fmt::format("n{}_b{}", k, b));
      CHECK(csv.text(row, "station") == fmt::format("n{}", k));
      const double r = L * k / n;
      CHECK(csv.number(row, "r") == Approx(r).margin(1e-12));
      const Eigen::Vector3d F(csv.number(row, "fx"), csv.number(row, "fy"), csv.number(row, "fz"));
      const Eigen::Vector3d M(csv.number(row, "mx"), csv.number(row, "my"), csv.number(row, "mz"));
      const double arm = L - r;
      const Eigen::Vector3d M_ref = C + (arm * Eigen::Vector3d::UnitX()).cross(P);
      CHECK((F - P).norm() <= 1e-9 * P.norm());
      CHECK((M - M_ref).norm() <= 1e-9 * P.norm() * L);
      // The engineering names and signs (a counter-clockwise rotor: lead = +1).
      const double tol = 1e-9 * P.norm() * L;
      CHECK(csv.number(row, "tension") == Approx(P.x()).margin(tol));
      CHECK(csv.number(row, "flap_shear") == Approx(P.z()).margin(tol));
      CHECK(csv.number(row, "lag_shear") == Approx(-P.y()).margin(tol));
      CHECK(csv.number(row, "torsion") == Approx(C.x()).margin(tol));
      CHECK(csv.number(row, "flap_moment") == Approx(P.z() * arm - C.y()).margin(tol));  // tip up for P_z > 0
      CHECK(csv.number(row, "lag_moment") == Approx(-(C.z() + arm * P.y())).margin(tol));  // tip aft for P_y < 0 (drag)
    }
    // Root loads: what the blade applies to its clamp, minus the clamp's reaction.
    for (int d = 0; d < 6; ++d) {
      static const char* dofs[] = {"ux", "uy", "uz", "rx", "ry", "rz"};
      static const char* cols[] = {"fx", "fy", "fz", "mx", "my", "mz"};
      for (std::size_t row = 0; row < reactions.rows.size(); ++row)
        if (reactions.text(row, "node") == fmt::format("n0_b{}", b) && reactions.text(row, "dof") == dofs[d])
          CHECK(csv.number(static_cast<std::size_t>((b - 1) * (n + 1)), cols[d]) ==
                Approx(-reactions.number(row, "reaction")).margin(1e-9 * P.norm() * L));
    }
  }
}

TEST_CASE("blade_loads of a spinning blade: centrifugal tension m Omega^2 (R^2 - r^2) / 2 (static, nonlinear_beam)") {
  // A uniform blade clamped at the centre of rotation, spinning at Omega, nearly inextensible:
  // the tension at r is the centrifugal force of the blade outboard of r, integral_r^R m Omega^2 x dx
  // (the stretch adds u/R ~ m Omega^2 R^2 / EA = 2e-7 relative).
  const double L = 5.0, m = 10.0, omega = 20.0;
  const int n = 5;
  std::string prim;
  for (int k = 0; k <= n; ++k) prim += fmt::format("[[subsystems.primitives.nodes]]\nname = \"n{}\"\nposition = [{}, 0.0, 0.0]\n", k, L * k / n);
  for (int k = 0; k < n; ++k)
    prim += fmt::format("[[subsystems.primitives.elements]]\ntype = \"nonlinear_beam\"\nname = \"beam{}\"\nnodes = [\"n{}\", \"n{}\"]\n"
                        "EA = 1.0e11\nEI_flap = 1.0e6\nEI_lag = 1.0e7\nGJ = 1.0e6\nm = {}\n",
                        k, k, k + 1, m);
  const std::string toml = fmt::format(R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
blades = 2
omega = {}
[[subsystems.primitives]]
name = "blade"
{}
[[subsystems.primitives.constraints]]
type = "fix"
name = "clamp"
node = "n0"
[[analyses]]
type = "static"
)",
                                       omega, prim);
  rk::testing::Session s;
  const auto out = s.run(toml);
  const Csv csv = read_csv(out / "blade_loads.csv");
  REQUIRE(csv.rows.size() == 2 * (n + 1));
  for (std::size_t row = 0; row < csv.rows.size(); ++row) {
    const double r = csv.number(row, "r"), T = m * omega * omega * (L * L - r * r) / 2;
    INFO("blade " << csv.text(row, "blade") << " r = " << r);
    CHECK(csv.number(row, "tension") == Approx(T).epsilon(1e-6).margin(1e-9 * m * omega * omega * L * L));
    for (const char* c : {"flap_shear", "lag_shear", "flap_moment", "lag_moment", "torsion"})
      CHECK(std::abs(csv.number(row, c)) < 1e-6 * m * omega * omega * L * L);
  }
}

TEST_CASE("blade_loads with airloads: the root flap shears add up to the rotor's thrust, zero outboard of the last ACP (static)") {
  // A flexible blade (two linear beams, clamped root at 0.5 m), hovering with its airloads and a
  // coupled uniform_momentum inflow: the loads act at the ACPs, so the section at the tip carries
  // nothing and the roots carry the whole thrust (blade z is the shaft).
  const std::string toml = R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
blades = 3
omega = 30.0
[[subsystems.primitives]]
name = "blade"
[[subsystems.primitives.nodes]]
name = "root"
position = [0.5, 0.0, 0.0]
[[subsystems.primitives.nodes]]
name = "mid"
position = [2.75, 0.0, 0.0]
[[subsystems.primitives.nodes]]
name = "tip"
position = [5.0, 0.0, 0.0]
[[subsystems.primitives.constraints]]
type = "fix"
name = "clamp_root"
node = "root"
[[subsystems.primitives.elements]]
type = "linear_beam"
name = "inner"
nodes = ["root", "mid"]
EA = 1.0e9
EIy = 1.0e6
EIz = 1.0e7
GJ = 1.0e6
[[subsystems.primitives.elements]]
type = "linear_beam"
name = "outer"
nodes = ["mid", "tip"]
EA = 1.0e9
EIy = 1.0e6
EIz = 1.0e7
GJ = 1.0e6
[[subsystems.aero]]
primitive = "blade"
span = [0.5, 5.0]
count = 9
chord = [0.3]
twist = [0.1]
airloads = { type = "simple_airloads", lift_slope = 5.73, cd0 = 0.01 }
inflow = { type = "uniform_momentum" }
[[analyses]]
type = "static"
)";
  rk::testing::Session s;
  const auto out = s.run(toml);
  const Csv blade = read_csv(out / "blade_loads.csv"), rotor = read_csv(out / "rotor_loads.csv");
  const double T = rotor.number(0, "thrust");
  REQUIRE(T > 1000.0);
  double roots = 0.0;
  for (std::size_t r = 0; r < blade.rows.size(); ++r) {
    if (blade.text(r, "station") == "root") roots += blade.number(r, "flap_shear");
    if (blade.text(r, "station") == "tip")
      for (const char* c : {"fx", "fy", "fz", "mx", "my", "mz"}) CHECK(blade.number(r, c) == 0.0);
    if (blade.text(r, "station") == "mid") CHECK(blade.number(r, "flap_moment") > 0.0);  // lift bends the tip up
  }
  CHECK(roots == Approx(T).epsilon(1e-10));
  for (const char* f : {"static_rotor_spanwise_loading.svg", "static_rotor_disk_alpha.svg", "static_rotor_disk_normal_force.svg"})
    CHECK(std::filesystem::exists(out / f));
}

namespace {

// The centre of a polygon's points ("x,y x,y ...").
Eigen::Vector2d centre(const std::string& points) {
  std::istringstream in(points);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  std::string p;
  while (in >> p) {
    const auto comma = p.find(',');
    sum += Eigen::Vector2d(std::stod(p.substr(0, comma)), std::stod(p.substr(comma + 1)));
    ++n;
  }
  return sum / std::max(n, 1);
}

// Parses an SVG document (throws on XML that is not well-formed) and returns its polygons' centres
// in document order, and the number of colour-bar bands.
std::pair<std::vector<Eigen::Vector2d>, int> parse_disk(const std::string& svg) {
  namespace pt = boost::property_tree;
  pt::ptree tree;
  std::istringstream in(svg);
  pt::read_xml(in, tree);
  std::vector<Eigen::Vector2d> cells;
  int bands = 0;
  const pt::ptree& root = tree.get_child("svg");
  for (const auto& [tag, node] : root) {
    if (tag == "g")
      for (const auto& [t, c] : node)
        if (t == "polygon" && c.get<std::string>("<xmlattr>.class", "") == "cell") cells.push_back(centre(c.get<std::string>("<xmlattr>.points")));
    if (tag == "rect" && node.get<std::string>("<xmlattr>.class", "") == "bar") ++bands;
  }
  return {cells, bands};
}

}  // namespace

TEST_CASE("disk map SVG: well-formed, one filled cell per (r, psi) cell, psi = 0 at the bottom, advancing side right for ccw") {
  for (int direction : {1, -1}) {
    rk::DiskMap map{"alpha & <loads>", "alpha (deg)", {}, direction};
    const int nr = 5, npsi = 24;
    for (int i = 0; i < npsi; ++i)
      for (int j = 0; j < nr; ++j) {
        const double psi = 2 * pi * i / npsi;
        map.cells.push_back({1.0 + j, 2.0 + j, psi - pi / npsi, psi + pi / npsi, std::sin(psi) * (j + 1)});
      }
    const std::string svg = map.svg();
    INFO(svg.substr(0, 400));
    std::pair<std::vector<Eigen::Vector2d>, int> parsed;
    REQUIRE_NOTHROW(parsed = parse_disk(svg));
    const auto& [cells, bands] = parsed;
    REQUIRE(cells.size() == static_cast<std::size_t>(nr * npsi));
    CHECK(bands == 64);
    CHECK(svg.find("alpha &amp; &lt;loads&gt;") != std::string::npos);
    // Outermost cells at psi = 0, 90, 180 deg: below, beside (right for ccw) and above the centre.
    const Eigen::Vector2d c0 = cells[nr - 1], c90 = cells[static_cast<std::size_t>(npsi / 4 * nr + nr - 1)], c180 = cells[static_cast<std::size_t>(npsi / 2 * nr + nr - 1)];
    const Eigen::Vector2d mid = (c0 + c180) / 2;
    CHECK(c0.y() > c180.y() + 100);  // page y grows downward
    CHECK(std::abs(c0.x() - c180.x()) < 0.05);
    CHECK(direction * (c90.x() - mid.x()) > 100);
  }
  // A uniform field, exactly or to round-off (hover): one colour, a colour bar with a tick, no endless ticks.
  for (double spread : {0.0, 1e-15}) {
    rk::DiskMap flat{"uniform", "alpha (deg)", {{0.5, 1.0, 0.0, pi, 5.7}, {0.5, 1.0, pi, 2 * pi, 5.7 + spread}}, 1};
    const auto [cells, bands] = parse_disk(flat.svg());
    CHECK(cells.size() == 2);
    CHECK(bands == 64);
  }
  // The one written by a periodic run parses too.
  Rotor m;
  m.V = 10.0, m.segments = 3;
  m.analyses = "[[analyses]]\ntype = \"periodic\"\nazimuth_step_deg = 30.0\n";
  rk::testing::Session s;
  const auto out = s.run(m.toml());
  std::ifstream file(out / "periodic_rotor_disk_alpha.svg");
  std::stringstream text;
  text << file.rdbuf();
  const auto [cells, bands] = parse_disk(text.str());
  CHECK(cells.size() == 12 * 3);  // blade 1's 3 ACPs at 12 azimuths
  CHECK(bands == 64);
}

TEST_CASE("rk::harmonic: mean, cosines and sines of a trigonometric polynomial exactly") {
  const double w = 3.0;
  const std::size_t N = 16;
  std::vector<double> t(N + 1), x(N + 1);
  for (std::size_t j = 0; j <= N; ++j) {
    t[j] = 0.25 + 2 * pi / w * j / N;
    x[j] = 1.5 + 2.0 * std::cos(w * t[j]) - 0.5 * std::sin(3 * w * t[j]) + 0.25 * std::cos(7 * w * t[j]);
  }
  CHECK(rk::highest_harmonic(N) == 7);
  CHECK(rk::harmonic(t, x, N, 0, w).cosine == Approx(1.5).epsilon(1e-14));
  CHECK(rk::harmonic(t, x, N, 1, w).cosine == Approx(2.0).epsilon(1e-14));
  CHECK(rk::harmonic(t, x, N, 3, w).sine == Approx(-0.5).epsilon(1e-14));
  CHECK(rk::harmonic(t, x, N, 7, w).cosine == Approx(0.25).epsilon(1e-13));
  CHECK(rk::harmonic(t, x, N, 2, w).amplitude() < 1e-14);
  CHECK(rk::harmonic(t, x, N, 1, w).phase_deg() == Approx(0.0).margin(1e-12));
}

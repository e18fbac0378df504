// Rotor subsystems: a blade written once is replicated at psi_k = azimuth0 + 2 pi k / N in the
// rotor's spinning frame, each copy in its own axes.
#include <cmath>
#include <fstream>
#include <sstream>
#include <numbers>
#include <set>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "rotorkit/kernel/model.hpp"
#include "rotorkit/kernel/run.hpp"
#include "rotorkit/linear_solver.hpp"
#include "rotorkit/kernel/testing.hpp"

using rk::testing::read_csv;
using rk::testing::Session;

namespace {

// N cantilevered beams from a common hub along each blade's x axis; the hub fixed.
std::string rotor(int blades, const std::string& direction) {
  std::string t = fmt::format(R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
blades = {}
omega = 20.0
direction = "{}"
azimuth0 = 0.3
[[subsystems.nodes]]
name = "hub"
[[subsystems.constraints]]
type = "fix"
node = "hub"
[[subsystems.primitives]]
name = "blade"
[[subsystems.primitives.nodes]]
name = "root"
position = [0.5, 0.0, 0.0]
[[subsystems.primitives.nodes]]
name = "tip"
position = [3.0, 0.0, 0.0]
[[subsystems.primitives.constraints]]
type = "hinge"
nodes = ["hub_root", "root"]
axis = [0.0, 1.0, 0.0]
[[subsystems.primitives.nodes]]
name = "hub_root"
position = [0.5, 0.0, 0.0]
[[subsystems.primitives.elements]]
type = "linear_beam"
nodes = ["hub", "hub_root"]
EA = 1e9
EIy = 1e7
EIz = 1e7
GJ = 1e7
[[subsystems.primitives.elements]]
type = "linear_beam"
nodes = ["root", "tip"]
EA = 1e9
EIy = 2e5
EIz = 5e5
GJ = 1e5
m = 10.0
ip = 0.1
[[subsystems.primitives.elements]]
type = "spring"
nodes = ["hub_root", "root"]
kind = "rotational"
direction = [0.0, 1.0, 0.0]
k = 3000.0
[[analyses]]
type = "eigen"
modes = 40
)",
                              blades, direction);
  return t;
}

}  // namespace

TEST_CASE("a rotor's blade is replicated: names, azimuths, blade DOF labels, repeated frequencies") {
  Session s;
  for (const std::string dir : {"ccw", "cw"}) {
    const int N = 3;
    auto out = s.run(rotor(N, dir), "rotor_" + dir);
    rk::PluginLoader loader(s.registry);
    auto input = rk::read_model(s.folder() / ("rotor_" + dir + ".toml"), s.registry, loader);
    rk::AssembledModel model(input, s.registry);
    REQUIRE(input.rotors.size() == 1);
    CHECK(model.rotors()[0].blade_count == N);
    CHECK(model.rotors()[0].direction == (dir == "cw" ? -1 : 1));
    // Tip k sits at azimuth dir * (0.3 + 2 pi k / N) in the rotor frame.
    for (int k = 0; k < N; ++k) {
      const std::string name = fmt::format("tip_b{}", k + 1);
      const rk::NodeInfo* tip = nullptr;
      for (const auto& n : model.nodes())
        if (n.name == name) tip = &n;
      REQUIRE(tip);
      CHECK(tip->frame == "rotor");
      const double psi = (dir == "cw" ? -1 : 1) * (0.3 + 2 * std::numbers::pi * k / N);
      CHECK(tip->position.x() == Approx(3.0 * std::cos(psi)).margin(1e-12));
      CHECK(tip->position.y() == Approx(3.0 * std::sin(psi)).margin(1e-12));
    }
    // Every blade DOF is labelled with its blade and its reference-blade label.
    auto blade = model.blade_dofs();
    int on_tip_uz = 0;
    for (const auto& b : blade) {
      if (b.local != "tip.uz") continue;
      ++on_tip_uz;
      CHECK(model.dof_labels()[b.index] == fmt::format("tip_b{}.uz", b.blade + 1));
    }
    CHECK(on_tip_uz == N);
    // Identical blades on a fixed hub: every frequency appears N times (in-vacuo, no rotation
    // terms in linear_beam), and equals the single-blade model's.
    auto modes = read_csv(out / "modes.csv");
    auto single = read_csv(s.run(rotor(1, dir), "single_" + dir) / "modes.csv");
    for (std::size_t m = 0; m < 6; ++m) {
      const double f = single.number(m, "freq_hz");
      for (int k = 0; k < N; ++k) CHECK(modes.number(N * m + k, "freq_hz") == Approx(f).epsilon(1e-9));
    }
  }
}

TEST_CASE("an element may not connect nodes of different frames") {
  Session s;
  CHECK_THROWS_WITH(s.run(R"(
[[nodes]]
name = "mast"
[[subsystems]]
name = "rotor"
kind = "rotor"
[[subsystems.nodes]]
name = "hub"
[[subsystems.elements]]
type = "spring"
nodes = ["mast", "hub"]
k = 1.0
)",
                          "frames"),
                    Catch::Contains("frames.toml:") && Catch::Contains("is in frame 'rotor' but its node 'mast' is in frame 'global'"));
  CHECK_THROWS_WITH(s.run("[[subsystems]]\nname = \"r\"\nkind = \"rotor\"\nblades = 2\n", "noblade"),
                    Catch::Contains("rotor 'r' has 2 blades but no primitive named 'blade'"));
}

// Two unit-mass oscillators x1 (k1 = 400) and x2 (k2 = s2.k, swept by `values`), with `extra`
// elements between them, analysed by eigen.
std::string two_oscillators(const std::string& extra, const std::string& values) {
  return R"(
[[nodes]]
name = "x1"
kind = "scalar"
[[nodes]]
name = "x2"
kind = "scalar"
[[elements]]
type = "spring"
nodes = ["x1"]
k = 400.0
[[elements]]
type = "spring"
name = "s2"
nodes = ["x2"]
k = 100.0
)" + extra + R"(
[[elements]]
type = "rigid_body_mass"
node = "x1"
mass = 1.0
[[elements]]
type = "rigid_body_mass"
node = "x2"
mass = 1.0
[[analyses]]
type = "eigen"
[sweep]
parameter = "s2.k"
)" + values;
}

TEST_CASE("a sweep tracks modes by eigenvector correlation through a frequency crossing") {
  // Two uncoupled oscillators: x1 with k1 = 400 (w = 20 rad/s), x2 with k2 swept 100..900, so the
  // x2 frequency sqrt(k2/m) crosses x1's. Sort order would swap them at the crossing; the tracks
  // must keep their shapes (labels) and frequencies.
  Session s;
  auto out = s.run(two_oscillators("", "start = 100.0\nstop = 900.0\ncount = 9\n"), "sweep");
  auto t = read_csv(out / "sweep_modes.csv");
  REQUIRE(t.columns.front() == "param");
  REQUIRE(t.rows.size() == 18);
  std::map<long, std::set<std::string>> labels;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const long track = static_cast<long>(t.number(r, "mode"));
    labels[track].insert(t.text(r, "label"));
    const double expect = t.text(r, "label") == "x1.q" ? 20.0 : std::sqrt(t.number(r, "param"));
    CHECK(t.number(r, "omega_rad_per_s") == Approx(expect).epsilon(1e-12));
  }
  REQUIRE(labels.size() == 2);
  for (const auto& [track, l] : labels) CHECK(l.size() == 1);
  CHECK(std::filesystem::exists(out / "point_001" / "modes.csv"));
  CHECK(std::filesystem::exists(out / "point_009" / "mode_shapes.csv"));
  CHECK(std::filesystem::exists(out / "fan_plot.svg"));
  CHECK(std::filesystem::exists(out / "damping_plot.svg"));
  CHECK(std::filesystem::exists(out / "root_locus.svg"));
}

TEST_CASE("a sweep track's legend is the label it holds at most points, not its first point's") {
  // Two oscillators (k1 = 400) coupled by kc = 10, k2 swept through veering: the lower branch is
  // x2-dominant at k2 = 100 and 390 and x1-dominant at 410, 700 and 900, and stays one track (MAC
  // 0.81 across the veering). Its legend must say x1.q.
  Session s;
  auto out = s.run(two_oscillators("[[elements]]\ntype = \"spring\"\nnodes = [\"x1\", \"x2\"]\nk = 10.0\n",
                                   "values = [100.0, 390.0, 410.0, 700.0, 900.0]\n"),
                   "veering");
  const auto t = read_csv(out / "sweep_modes.csv");
  long lower = -1;
  double lowest = 1e9;
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (t.number(r, "param") == 100.0 && t.number(r, "omega_rad_per_s") < lowest)
      lowest = t.number(r, "omega_rad_per_s"), lower = static_cast<long>(t.number(r, "mode"));
  int x1 = 0, x2 = 0;
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (static_cast<long>(t.number(r, "mode")) == lower) (t.text(r, "label") == "x1.q" ? x1 : x2)++;
  REQUIRE(x1 == 3);
  REQUIRE(x2 == 2);
  std::ifstream svg(out / "fan_plot.svg");
  std::stringstream text;
  text << svg.rdbuf();
  CHECK_THAT(text.str(), Catch::Contains(fmt::format("mode {} (x1.q)", lower)));
  CHECK_THAT(text.str(), !Catch::Contains(fmt::format("mode {} (x2.q)", lower)));
}

TEST_CASE("a rotor-speed sweep writes per-rev fan plots, and a bad sweep parameter is named") {
  Session s;
  std::string model = rotor(2, "ccw") + "[sweep]\nparameter = \"rotor.omega\"\nvalues = [0.0, 10.0, 20.0]\n";
  auto out = s.run(model, "speed");
  CHECK(std::filesystem::exists(out / "fan_plot_per_rev.svg"));
  auto t = read_csv(out / "sweep_modes.csv");
  CHECK(t.number(0, "param") == 0.0);
  CHECK(t.number(t.rows.size() - 1, "param") == 20.0);
  CHECK_THROWS_WITH(s.run(rotor(2, "ccw") + "[sweep]\nparameter = \"rotr.omega\"\nvalues = [1.0]\n", "badsweep"),
                    Catch::Contains("badsweep.toml:") && Catch::Contains("no subsystem, element, constraint, analysis or control is named 'rotr'"));
  CHECK_FALSE(std::filesystem::exists(s.folder() / "badsweep_out"));
}

TEST_CASE("the airframe's attitude turns the flight velocity and gravity into its axes; a control drives it") {
  // A 10 kg mass held at a fixed node under gravity g = 9.81 along -z of the heading axes. With
  // the global (airframe) axes pitched by theta about y, gravity in them is g (sin theta, 0,
  // -cos theta) and the support holds (-m g sin theta, 0, m g cos theta); rolled by phi about x,
  // g (0, -sin phi, -cos phi) and the support (0, m g sin phi, m g cos phi).
  const double m = 10.0, g = 9.81;
  auto model = [&](const std::string& frame, const std::string& controls) {
    return "[global_frame]\ngravity = [0.0, 0.0, -9.81]\n" + frame +
           "[[nodes]]\nname = \"cg\"\n[[elements]]\ntype = \"rigid_body_mass\"\nnode = \"cg\"\nmass = 10.0\n"
           "[[constraints]]\ntype = \"fix\"\nnode = \"cg\"\n"
           // (a free DOF for static to solve)
           "[[nodes]]\nname = \"p\"\nkind = \"scalar\"\n[[elements]]\ntype = \"spring\"\nnodes = [\"p\"]\nk = 1.0\n" +
           controls + "[[analyses]]\ntype = \"static\"\n";
  };
  Session s;
  auto reaction = [&](const std::filesystem::path& out, const std::string& dof) {
    const auto t = read_csv(out / "reactions.csv");
    for (std::size_t r = 0; r < t.rows.size(); ++r)
      if (t.text(r, "node") == "cg" && t.text(r, "dof") == dof) return t.number(r, "reaction");
    FAIL("no reaction at cg." << dof);
    return 0.0;
  };
  const double theta = 0.2, phi = 0.3;
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"written", model("pitch = 0.2\n", "")},
           {"controlled", model("", "[[controls]]\nname = \"attitude\"\nunit = \"deg\"\nvalue = 11.459155902616464\ndrives = [\"global_frame.pitch\"]\n"
                                     "gains = [0.017453292519943295]\n")}}) {
    INFO(name);
    const auto out = s.run(text, "pitched_" + name);
    CHECK(std::abs(reaction(out, "ux") + m * g * std::sin(theta)) < 1e-12 * m * g);
    CHECK(std::abs(reaction(out, "uy")) < 1e-12 * m * g);
    CHECK(std::abs(reaction(out, "uz") - m * g * std::cos(theta)) < 1e-12 * m * g);
  }
  const auto rolled = s.run(model("roll = 0.3\n", ""), "rolled");
  CHECK(std::abs(reaction(rolled, "ux")) < 1e-12 * m * g);
  CHECK(std::abs(reaction(rolled, "uy") - m * g * std::sin(phi)) < 1e-12 * m * g);
  CHECK(std::abs(reaction(rolled, "uz") - m * g * std::cos(phi)) < 1e-12 * m * g);
  // A sweep sets an entry of the flight velocity: in a steady turn (angular rate 1 rad/s about z)
  // the support holds the centripetal load m (w x V), here m V along y.
  const auto swept = s.run(model("angular_rate = [0.0, 0.0, 1.0]\n", "") + "[sweep]\nparameter = \"global_frame.velocity[0]\"\nvalues = [-10.0, -20.0]\n",
                           "speed_sweep");
  CHECK(std::abs(reaction(swept / "point_001", "uy") - m * -10.0) < 1e-12 * m * 10);
  CHECK(std::abs(reaction(swept / "point_002", "uy") - m * -20.0) < 1e-12 * m * 20);
  // A drive of the global frame names pitch or roll only.
  CHECK_THROWS_WITH(s.run(model("", "[[controls]]\nname = \"a\"\ndrives = [\"global_frame.yaw\"]\n"), "bad_attitude"),
                    Catch::Contains("the global frame's driven parameters are 'pitch' and 'roll'"));
}

TEST_CASE("a continued sweep starts each point from the previous point's final state; continuation = false from rest") {
  // m q'' + k q = f from rest: 20 steps of 0.05 s. Continued, point 2 starts where point 1 ended
  // (its first row is point 1's last, exactly: the state is copied); otherwise from q = 0.
  const std::string model =
      "[[nodes]]\nname = \"a\"\nkind = \"scalar\"\n"
      "[[elements]]\ntype = \"spring\"\nname = \"s1\"\nnodes = [\"a\"]\nk = 100.0\n"
      "[[elements]]\ntype = \"direct_matrix\"\nname = \"m\"\ndofs = [\"a.q\"]\nM = [[2.0]]\nforce = [50.0]\n"
      "[[analyses]]\ntype = \"transient\"\ntime_step = 0.05\nsteps = 20\n"
      "[sweep]\nparameter = \"s1.k\"\nvalues = [100.0, 100.0]\n";
  Session s;
  for (bool continued : {true, false}) {
    const auto out = s.run(model + (continued ? "" : "continuation = false\n"), continued ? "continued" : "from_rest");
    const auto p1 = read_csv(out / "point_001" / "time_history.csv"), p2 = read_csv(out / "point_002" / "time_history.csv");
    const double end1 = p1.number(p1.rows.size() - 1, "a.q");
    REQUIRE(std::abs(end1) > 0.1);  // the load moved the mass (static deflection 0.5)
    INFO("continued " << continued << ": point 1 ends at " << end1 << ", point 2 starts at " << p2.number(0, "a.q"));
    CHECK(p2.number(0, "a.q") == (continued ? end1 : 0.0));
  }
}

TEST_CASE("rotating beam example swept over lambda: tracked flap modes match Wright et al. (1982) within 0.05 %") {
  // examples/rotating_beam in nondimensional units (lambda = Omega); --sweep rotor.omega=0,3,6,12.
  // Published first/second flap (Wright, Smith, Thresher & Wang, J. Appl. Mech. 1982; Hodges &
  // Rutkowski, AIAA J. 1981); 0.05 % is the issue's accuracy for 10 elements.
  Session s;
  rk::RunOptions o;
  o.output = s.folder() / "rotating_beam_sweep";
  o.sweep = "rotor.omega=0,3,6,12";
  auto out = rk::run_model(std::filesystem::path(ROTORKIT_SOURCE_DIR) / "examples/rotating_beam/rotating_beam.toml", o, s.registry, s.loader);
  auto t = read_csv(out / "sweep_modes.csv");
  const std::map<double, std::pair<double, double>> published = {{0, {3.5160, 22.0345}}, {3, {4.7973, 23.3203}}, {6, {7.3604, 26.8091}},
                                                                 {12, {13.1702, 37.6031}}};
  // The track of the lowest mode at lambda = 0 is the first flap; the flap track whose frequency
  // is nearest 22 at lambda = 0 is the second. Follow each through the sweep by its track number.
  long first = -1, second = -1;
  double best = 1e9;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.number(r, "param") != 0.0) continue;
    const double w = t.number(r, "omega_rad_per_s");
    if (first < 0) first = static_cast<long>(t.number(r, "mode"));  // rows are sorted by track; track 1 appears first
    if (std::abs(w - 22.0345) < best) best = std::abs(w - 22.0345), second = static_cast<long>(t.number(r, "mode"));
  }
  int checked = 0;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const long track = static_cast<long>(t.number(r, "mode"));
    const double lambda = t.number(r, "param"), w = t.number(r, "omega_rad_per_s");
    if (track != first && track != second) continue;
    const double expect = track == first ? published.at(lambda).first : published.at(lambda).second;
    INFO("lambda " << lambda << ": " << w << " vs " << expect);
    CHECK(std::abs(w - expect) / expect < 5e-4);
    ++checked;
  }
  CHECK(checked == 8);
  CHECK(std::filesystem::exists(out / "fan_plot_per_rev.svg"));
}

TEST_CASE("global frame: gravity loads masses; a tilted shaft carries a rotor-frame thrust along the shaft") {
  // Gravity g on a tip mass m of a massless cantilever: tip deflection m g L^3 / (3 EI) (exact for
  // cubic elements); the rigid_body_mass adds -m a0 with a0 = -g, the frame's origin acceleration.
  Session s;
  const double m = 50.0, g = 9.81, L = 2.0, EI = 3e5;
  std::string cantilever = fmt::format(R"(
[global_frame]
gravity = [0.0, 0.0, {}]
[[nodes]]
name = "root"
[[nodes]]
name = "mid"
position = [1.0, 0.0, 0.0]
[[nodes]]
name = "tip"
position = [2.0, 0.0, 0.0]
[[elements]]
type = "linear_beam"
nodes = ["root", "mid"]
EA = 1e9
EIy = {}
EIz = {}
GJ = 1e5
[[elements]]
type = "linear_beam"
nodes = ["mid", "tip"]
EA = 1e9
EIy = {}
EIz = {}
GJ = 1e5
[[elements]]
type = "rigid_body_mass"
node = "tip"
mass = {}
[[constraints]]
type = "fix"
node = "root"
[[analyses]]
type = "static"
)",
                                       -g, EI, EI, EI, EI, m);
  auto d = read_csv(s.run(cantilever, "gravity") / "displacements.csv");
  CHECK(d.number(2, "uz") == Approx(-m * g * L * L * L / (3 * EI)).epsilon(1e-9));

  // Shaft along global +x: the rotor frame's z axis is global x at every azimuth, so a thrust
  // along rotor z reaches the mast as a global x force, F / kx, whatever the azimuth.
  rk::PluginLoader loader(s.registry);
  std::string rotor_model = R"(
[[nodes]]
name = "mast"
[[elements]]
type = "spring"
nodes = ["mast"]
direction = [1.0, 0.0, 0.0]
k = 2000.0
[[elements]]
type = "spring"
nodes = ["mast"]
direction = [0.0, 1.0, 0.0]
k = 3000.0
[[elements]]
type = "spring"
nodes = ["mast"]
direction = [0.0, 0.0, 1.0]
k = 4000.0
[[elements]]
type = "spring"
nodes = ["mast"]
kind = "rotational"
direction = [1.0, 0.0, 0.0]
k = 1e4
[[elements]]
type = "spring"
nodes = ["mast"]
kind = "rotational"
direction = [0.0, 1.0, 0.0]
k = 1e4
[[elements]]
type = "spring"
nodes = ["mast"]
kind = "rotational"
direction = [0.0, 0.0, 1.0]
k = 1e4
[[subsystems]]
name = "tail_rotor"
kind = "rotor"
omega = 100.0
shaft_axis = [1.0, 0.0, 0.0]
hub_position = [-8.0, 0.0, 1.0]
[[subsystems.nodes]]
name = "hub"
[[subsystems.elements]]
type = "rotating_nonrotating"
hub = "hub"
mast = "mast"
scale = 1e3
[[subsystems.elements]]
type = "applied_load"
node = "hub"
force = [0.0, 0.0, 600.0]
)";
  auto input = rk::read_model_text(rotor_model, "tilted", ".", s.registry, loader);
  rk::AssembledModel model(input, s.registry);
  for (double t : {0.0, 0.013, 0.4}) {
    rk::SystemState st;
    st.resize(model.size());
    st.time = t;
    Eigen::VectorXd R;
    rk::SystemJacobians J;
    model.jacobians(st, R, J);
    rk::SparseLU lu;
    REQUIRE(lu.factorize(J.K));
    st.q = lu.solve(-R);
    const Eigen::VectorXd q = model.expand(st.q, false);
    CHECK(q[model.full_index(0, 0)] == Approx(600.0 / 2000.0).epsilon(1e-10));
    CHECK(std::abs(q[model.full_index(0, 1)]) < 1e-12);
    CHECK(std::abs(q[model.full_index(0, 2)]) < 1e-12);
  }
}

TEST_CASE("a replicated blade's keyword parameters are never renamed, even when a blade node has the same name") {
  // rigid_blade's hinge = "lag" is a choice, not a node: naming the lag-angle node "lag" too must
  // give exactly the model of examples/ground_resonance (whose node is called "zeta").
  std::ifstream in(std::filesystem::path(ROTORKIT_SOURCE_DIR) / "examples/ground_resonance/ground_resonance.toml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string original = text.str();
  std::string renamed = original;
  for (std::size_t at; (at = renamed.find("\"zeta")) != std::string::npos;) renamed.replace(at, 5, "\"lag");
  REQUIRE(renamed != original);
  Session s;
  auto a = read_csv(s.run(original, "zeta") / "mbc_modes.csv");
  auto b = read_csv(s.run(renamed, "lag") / "mbc_modes.csv");
  REQUIRE(a.rows.size() == b.rows.size());
  for (std::size_t m = 0; m < a.rows.size(); ++m) {
    CHECK(b.number(m, "sigma_per_s") == Approx(a.number(m, "sigma_per_s")).margin(1e-12));  // same model, same arithmetic
    CHECK(b.number(m, "omega_rad_per_s") == Approx(a.number(m, "omega_rad_per_s")).margin(1e-12));
  }
}

TEST_CASE("two rotors written alike need no instance names: a default name another group took gets the group's name in front") {
  Session s;
  auto rotor_of = [](const std::string& name, double x) {
    return fmt::format(R"(
[[subsystems]]
name = "{}"
kind = "rotor"
omega = 20.0
hub_position = [{}, 0.0, 0.0]
[[subsystems.nodes]]
name = "{}_hub"
[[subsystems.constraints]]
type = "fix"
node = "{}_hub"
[[subsystems.elements]]
type = "rigid_body_mass"
node = "{}_hub"
mass = 1.0
)",
                       name, x, name, name, name);
  };
  const auto input = rk::read_model_text(rotor_of("front", 0.0) + rotor_of("rear", 5.0), "tandem.toml", ".", s.registry, s.loader);
  std::set<std::string> elements, constraints;
  for (const auto* e : input.all_elements()) elements.insert(e->name);
  for (const auto* c : input.all_constraints()) constraints.insert(c->name);
  CHECK(elements == std::set<std::string>{"rigid_body_mass_1", "rear_rigid_body_mass_1"});
  CHECK(constraints == std::set<std::string>{"fix_1", "rear_fix_1"});
  // A name the user gave is still checked: two given names that clash are an error.
  CHECK_THROWS_WITH(rk::read_model_text(rotor_of("front", 0.0) + "name = \"m\"\n" + rotor_of("rear", 5.0) + "name = \"m\"\n", "tandem.toml", ".",
                                        s.registry, s.loader),
                    Catch::Contains("element name 'm' is already used at tandem.toml:"));
}

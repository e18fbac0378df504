// bench_forward_flight: the coupled forward-flight rotor of examples/forward_flight_rotor (4 rigid
// articulated blades, 20 ACPs each, collective as a control) cut to 10 ACPs per blade as the issue
// asks, marched by `transient` for a number of revolutions at 5 deg steps, with uniform momentum
// (solved with the loads at every evaluation) and with Pitt-Peters inflow (3 states), modified
// Newton (the iteration matrix kept while it converges). Prints revolutions per second of wall
// time and the ratio to real time (one revolution takes 2 pi / Omega = 0.233 s of flight), with
// the airloads tables recorded at every step (29 columns per ACP) and once per revolution.
// Usage: bench_forward_flight [revolutions]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

namespace {

std::string model(const std::string& inflow, double revolutions, int output_every) {
  std::ifstream in(std::string(ROTORKIT_SOURCE_DIR) + "/examples/forward_flight_rotor/forward_flight_rotor.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string m = ss.str();
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = m.find(from);
    if (at == std::string::npos) throw std::runtime_error("bench: the example no longer has '" + from + "'");
    m.replace(at, from.size(), to);
  };
  replace("count = 20", "count = 10");
  replace("inflow = { type = \"uniform_momentum\", variation = \"drees\" }", "inflow = { " + inflow + " }");
  m = m.substr(0, m.find("[[analyses]]"));
  m += fmt::format("[[analyses]]\ntype = \"transient\"\nazimuth_step_deg = 5.0\nrevolutions = {}\noutputs = [\"flap_b1.ry\"]\nplots = false\nnewton = \"modified\"\noutput_every = {}\n", revolutions, output_every);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  const double revs = argc > 1 ? std::atof(argv[1]) : 10.0;
  const double omega = 27.0, period = 2 * 3.14159265358979323846 / omega;
  rk::testing::Session session;
  for (const std::string inflow : {"type = \"uniform_momentum\"", "type = \"pitt_peters\""})
    for (const int every : {1, 72}) {
      auto out = session.run(model(inflow, revs, every), "bench_forward_flight");
      auto s = rk::testing::read_csv(out / "transient_stats.csv");
      const double wall = s.number(0, "wall_s"), rps = revs / wall;
      std::printf("forward flight, 4 blades x 10 ACPs, %s, outputs every %s: %.0f steps, %.2f revolutions/s, %.1f x real time, "
                  "%.2f Newton iterations/step, %.3f factorizations/step, wall %.3f s\n",
                  inflow.c_str(), every == 1 ? "step (5 deg)" : "revolution", s.number(0, "steps"), rps, rps * period,
                  s.number(0, "iterations_per_step"), s.number(0, "factorizations_per_step"), wall);
    }
  return 0;
}

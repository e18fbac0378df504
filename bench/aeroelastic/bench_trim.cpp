// bench_trim: the cost of a wind-tunnel trim in revolutions. examples/wind_tunnel_trim (4 rigid
// articulated blades, 10 ACPs each, swashplate, uniform momentum with Drees, mu = 0.25) trimmed
// to CT/sigma = 0.07 with no first-harmonic flapping, once from the model's controls and once
// from the initial estimate; and the same model marched by `transient` at the trim's 5 deg
// steps. Prints the trim's wall time divided by the wall time of one revolution (the issue's
// figure: at most 25 on this machine kind), the iterations and the periodic solutions it took.
// Usage: bench_trim [revolutions of the reference march]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

namespace {

std::string example() {
  std::ifstream in(std::string(ROTORKIT_SOURCE_DIR) + "/examples/wind_tunnel_trim/wind_tunnel_trim.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The analyses' wall times from run.json ("type": "...", "wall_s": x), the one of type `type`.
double analysis_wall(const std::filesystem::path& out, const std::string& type) {
  std::ifstream in(out / "run.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string j = ss.str();
  const auto at = j.find("\"type\": \"" + type + "\"");
  if (at == std::string::npos) throw std::runtime_error("bench_trim: run.json has no analysis of type " + type);
  const auto w = j.find("\"wall_s\": ", at);
  return std::atof(j.c_str() + w + 10);
}

}  // namespace

int main(int argc, char** argv) {
  const double revs = argc > 1 ? std::atof(argv[1]) : 20.0;
  rk::testing::Session session;
  const std::string m = example(), head = m.substr(0, m.find("[[analyses]]"));
  // One revolution: the trimmed model marched at the trim's step (5 deg), modified Newton as trim's march.
  const auto march = session.run(head + fmt::format("[[analyses]]\ntype = \"static\"\n[[analyses]]\ntype = \"transient\"\nazimuth_step_deg = 5.0\n"
                                                    "revolutions = {}\noutputs = [\"flap_b1.ry\"]\nplots = false\noutput_every = 72\n",
                                                    revs),
                                 "bench_trim_march");
  const double per_rev = analysis_wall(march, "transient") / revs;
  for (const std::string start : {"model", "estimate"}) {
    std::string trim = m.substr(m.find("[[analyses]]\ntype = \"trim\""));
    const std::string from = "start = \"model\"";
    trim.replace(trim.find(from), from.size(), "start = \"" + start + "\"");
    const auto out = session.run(head + "[[analyses]]\ntype = \"static\"\n" + trim + "plots = false\n", "bench_trim_" + start);
    const double wall = analysis_wall(out, "trim");
    const auto history = rk::testing::read_csv(out / "trim_history.csv");
    double periods = 0;
    for (std::size_t r = 0; r < history.rows.size(); ++r) periods += history.number(r, "periods");
    std::printf("wind-tunnel trim (examples/wind_tunnel_trim, 3 controls, start = %s): %zu iterations, %.0f periods on the main path, "
                "wall %.3f s = %.1f revolutions of %.4f s (target <= 25)\n",
                start.c_str(), history.rows.size(), periods, wall, wall / per_rev, per_rev);
  }
  return 0;
}

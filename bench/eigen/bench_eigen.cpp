// bench_eigen: the damped eigenanalysis (24 modes) of the four-bladed articulated rotor of
// examples/articulated_rotor with each blade refined to E nonlinear_beam elements (4 (3 + 9 E)
// DOFs, each element having 3 internal DOFs: 300, 588, 1164, 5016, 19992 for E = 8, 16, 32,
// 139, 555; E = 8 is the example itself), by method = "sparse" and, up to a size
// limit, method = "dense" (the dense run computes every mode). Prints the eigen analysis' wall time
// of each (run.json), the largest relative difference of the sparse modes from the nearest dense
// ones, the scatter of the four copies of each blade mode (identical blades on a fixed hub: equal
// in exact arithmetic) in either solution, and the growth exponent d log t / d log n between
// successive sizes.
// Usage: bench_eigen [dense_limit_dofs=600] [elements per blade ...]
//        bench_eigen --write E dense|sparse FILE   (the model, for `rotorkit run -v`)
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

namespace {

// The example's rotor (its hub, hinges, pitch-link spring and lag damper, read from the example
// file), each blade E elements of the same properties with the built-in twist from 0.20 rad at
// the root to -0.11 rad at the tip.
std::string rotor(int E, const std::string& method, double shift = 0.0) {
  std::ifstream f(ROTORKIT_EXAMPLES_DIR "/articulated_rotor/articulated_rotor.toml");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string example = ss.str();
  const auto blade = example.find("[[subsystems.primitives.nodes]]\nname = \"n0\"");
  if (blade == std::string::npos) throw std::runtime_error("bench_eigen: examples/articulated_rotor has no blade node n0");
  std::string m = example.substr(0, blade);
  const double r0 = 0.381, R = 8.18, t0 = 0.20, t1 = -0.11;
  for (int i = 0; i <= E; ++i)
    m += fmt::format("[[subsystems.primitives.nodes]]\nname = \"n{}\"\nposition = [{:.17g}, 0.0, 0.0]\n", i, r0 + (R - r0) * i / E);
  for (int i = 0; i < E; ++i)
    m += fmt::format("[[subsystems.primitives.elements]]\ntype = \"nonlinear_beam\"\nnodes = [\"n{}\", \"n{}\"]\nEA = 3.5e8\nEI_flap = 1.5e5\n"
                     "EI_lag = 2.5e6\nGJ = 1.0e5\nm = 13.9\nkm1 = 0.01\nkm2 = 0.12\ntwist = [{:.17g}, {:.17g}]\n",
                     i, i + 1, t0 + (t1 - t0) * i / E, t0 + (t1 - t0) * (i + 1) / E);
  m += "[[analyses]]\ntype = \"static\"\n";
  m += fmt::format("[[analyses]]\ntype = \"eigen\"\nname = \"modes\"\ndamped = true\nmodes = 24\nmethod = \"{}\"\nshift = {:e}\n", method, shift);
  return m;
}

double eigen_wall(const std::filesystem::path& out) {
  std::ifstream f(out / "run.json");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string j = ss.str();
  const auto at = j.find("\"name\": \"modes\"");
  const auto w = j.find("\"wall_s\": ", at);
  return std::atof(j.c_str() + w + 10);
}

std::vector<std::complex<double>> eigenvalues(const std::filesystem::path& out) {
  auto t = rk::testing::read_csv(out / "modes.csv");
  std::vector<std::complex<double>> l;
  for (std::size_t r = 0; r < t.rows.size(); ++r) l.emplace_back(t.number(r, "sigma_per_s"), t.number(r, "omega_rad_per_s"));
  return l;
}

// Each blade mode of the fixed-hub rotor appears four times (identical blades): the largest
// relative spread of a mode's copies, the solver's own round-off scatter.
double spread(const std::vector<std::complex<double>>& l, const std::vector<std::complex<double>>& among) {
  double worst = 0.0;
  for (auto a : l) {
    std::vector<double> d;
    for (auto b : among) d.push_back(std::abs(a - b) / std::abs(a));
    std::sort(d.begin(), d.end());
    if (d.size() >= 4) worst = std::max(worst, d[3]);  // itself and its three copies
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "--write") {  // --write E METHOD FILE: the model file alone
    std::ofstream(argv[4]) << rotor(std::atoi(argv[2]), argv[3], std::string(argv[3]) == "dense" ? 1e-6 : 0.0);
    return 0;
  }
  const int dense_limit = argc > 1 ? std::atoi(argv[1]) : 600;
  std::vector<int> elements;
  for (int i = 2; i < argc; ++i) elements.push_back(std::atoi(argv[i]));
  if (elements.empty()) elements = {8, 16, 32, 139, 555};
  rk::testing::Session session;
  std::printf("damped eigen, articulated rotor, 24 modes (time of the eigen analysis: K, C, M at the equilibrium, solve, tables)\n");
  std::printf("%8s %12s %12s %22s %14s %14s %10s %10s\n", "DOFs", "sparse_s", "dense_s", "max |dl|/|l| vs dense", "spread_sparse",
              "spread_dense", "exp_sp", "exp_dense");
  double prev_n = 0, prev_s = 0, prev_d = 0;
  for (int E : elements) {
    const int n = 4 * (3 + 9 * E);
    const auto sp_out = session.run(rotor(E, "sparse"), fmt::format("sparse_{}", E));
    const double ts = eigen_wall(sp_out);
    const auto ls = eigenvalues(sp_out);
    double td = -1, diff = -1, sd = -1;
    if (n <= dense_limit) {
      // The dense path at shift 0 lists the lowest frequencies, the far overdamped real roots
      // first; a shift of 1e-6 rad/s makes it keep the 24 nearest lambda = 0, as the sparse path does.
      const auto all = session.run(rotor(E, "dense", 1e-6), fmt::format("dense_{}", E));
      td = eigen_wall(all);
      const auto ld = eigenvalues(all);
      sd = spread(ld, ld);
      diff = 0;
      for (auto l : ls) {
        double best = 1e300;
        for (auto d : ld) best = std::min(best, std::abs(l - d) / std::abs(d));
        diff = std::max(diff, best);
      }
    }
    const std::string es = prev_n > 0 ? fmt::format("{:.2f}", std::log(ts / prev_s) / std::log(n / prev_n)) : "-";
    const std::string ed = prev_n > 0 && td > 0 && prev_d > 0 ? fmt::format("{:.2f}", std::log(td / prev_d) / std::log(n / prev_n)) : "-";
    std::printf("%8d %12.3f %12s %22s %14.2e %14s %10s %10s\n", n, ts, td > 0 ? fmt::format("{:.3f}", td).c_str() : "-",
                diff >= 0 ? fmt::format("{:.2e}", diff).c_str() : "-", spread(ls, ls), sd >= 0 ? fmt::format("{:.2e}", sd).c_str() : "-",
                es.c_str(), ed.c_str());
    std::fflush(stdout);
    prev_n = n, prev_s = ts, prev_d = td;
  }
  return 0;
}

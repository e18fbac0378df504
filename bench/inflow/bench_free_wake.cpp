// Free-wake relaxation time: the hover example's case (2 blades, CT = 0.006, 4 free turns, 36
// markers per turn, 20 far turns) solved by Newton from Landgrebe's geometry, a forward-flight
// case (mu = 0.2, 12 azimuth steps, 1.5 free + 3 far turns) from the rigid skewed helix, the
// linear-loading hover example (inboard trailers) and a transition case (mu = 0.1), each on
// one thread and on all hardware threads, with the speed-up and the load average at the time
// (the speed-up only means something on an otherwise idle machine).
#include <cstdio>
#include <string>
#include <thread>

#include "load_average.hpp"

#include "../../plugins/inflow/free_wake/free_wake_solver.hpp"


int main() {
  const unsigned all = std::max(1u, std::thread::hardware_concurrency());
  std::printf("load average before: %s (%u hardware threads)\n", load_average().c_str(), all);
  const char* names[] = {"hover (2 blades, 4 free turns x 36)", "forward mu = 0.2 (2 blades, 12 steps x 1.5 free turns)",
                         "hover, linear loading, 6 panels, 5 inboard trailers free over 90 deg (3 free turns x 24)",
                         "transition mu = 0.1 (12 steps x 1.5 free turns; Newton from the helix stalls, core continuation)"};
  for (int c = 0; c < 4; ++c) {
    const bool forward = c == 1 || c == 3;
    double first = 0.0;
    for (unsigned threads : {1u, all}) {
      rk::free_wake::Settings s;
      if (forward)
        s.mu = c == 1 ? 0.2 : 0.1, s.free_turns = 1.5, s.far_turns = 3.0, s.steps_per_rev = 12, s.max_iterations = 40;
      else if (c == 0)
        s.free_turns = 4.0, s.steps_per_rev = 36;
      else
        s.free_turns = 3.0, s.steps_per_rev = 24, s.loading = rk::free_wake::Loading::linear, s.panels = 6;
      s.threads = threads;
      const auto r = rk::free_wake::relax(s);
      if (threads == 1) first = r.seconds;
      std::printf("free wake %s: %u thread(s): %.2f s, %zu Newton iterations, residual %.1e R, %.3g interactions (%.3g /s)%s%s\n",
                  names[c], threads,
                  r.seconds, r.history.size() - 1, r.history.back(), double(r.interactions), r.interactions / r.seconds,
                  threads > 1 ? (", speed-up " + std::to_string(first / r.seconds).substr(0, 4) + "x").c_str() : "",
                  r.converged ? "" : "  NOT CONVERGED");
      if (threads == all && all == 1) break;
    }
  }
  std::printf("load average after: %s\n", load_average().c_str());
  return 0;
}

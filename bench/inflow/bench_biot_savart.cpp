// Biot–Savart throughput: segment–point interactions per second of rk::biot_savart on one
// thread and on all hardware threads (or argv[3] threads), singular and with the Vatistas n = 2
// core; usage: bench_biot_savart [segments] [points] [threads]. The geometry is
// a helical tip vortex (what a wake sums); each timing repeats sweeps for at least 0.5 s.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <rotorkit/numerics/biot_savart.hpp>

#include "load_average.hpp"

namespace bs = rk::biot_savart;


int main(int argc, char** argv) {
  const int segments = argc > 1 ? std::atoi(argv[1]) : 4096, points = argc > 2 ? std::atoi(argv[2]) : 2048;
  bs::Segments s;
  for (int k = 0; k < segments; ++k) {
    double a0 = 0.05 * k, a1 = 0.05 * (k + 1);
    s.add({std::cos(a0), std::sin(a0), -0.01 * a0}, {std::cos(a1), std::sin(a1), -0.01 * a1}, 1.0, 0.05);
  }
  Eigen::Matrix3Xd pts(3, points), out;
  for (int j = 0; j < points; ++j) pts.col(j) = Eigen::Vector3d(0.9 * std::cos(0.7 * j), 0.9 * std::sin(0.7 * j), -0.003 * j);
  // Third argument: the thread count of the "all cores" runs (default: hardware concurrency).
  const unsigned all = argc > 3 ? static_cast<unsigned>(std::max(1, std::atoi(argv[3]))) : std::max(1u, std::thread::hardware_concurrency());
  std::printf("Biot-Savart: %d segments x %d points, double precision, %u threads; load average %s\n", segments, points,
              all, load_average().c_str());
  double single[2] = {0, 0};
  for (bool core : {false, true})
    for (unsigned threads : {1u, all}) {
      auto t0 = std::chrono::steady_clock::now();
      double elapsed = 0.0, sink = 0.0;
      long sweeps = 0;
      do {
        bs::velocities(s, pts, out, core, threads);
        sink += out(0, 0);
        ++sweeps;
        elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } while (elapsed < 0.5);
      double rate = double(sweeps) * segments * points / elapsed;
      if (threads == 1) single[core] = rate;
      std::printf("  %-8s core, %u thread(s): %.3e interactions/s (%.3e per thread)%s  [check %.6g]\n",
                  core ? "Vatistas" : "no", threads, rate, rate / threads,
                  threads > 1 ? (" speed-up " + std::to_string(rate / single[core]).substr(0, 4) + "x").c_str() : "",
                  sink / sweeps);
    }
  std::printf("summary: Vatistas core %.3e interactions/s per core (target 3e8); %u-thread speed-up see above (target 1.8x on 2 "
              "cores, meaningful on an idle machine only); load average after %s\n",
              single[1], all, load_average().c_str());
  return 0;
}

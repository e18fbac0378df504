#pragma once
// Biot–Savart law for straight vortex segments, shared by the wake and interference plugins
// (header only). The velocity induced at P by a segment A -> B of circulation Gamma is
//
//   u = Gamma / (4 pi) (r1 x r2) (r0 . (r1/|r1| - r2/|r2|)) / D,   r0 = B - A, r1 = P - A, r2 = P - B,
//
// with D = |r1 x r2|^2 for the singular line vortex. The Vatistas (1991) n = 2 core, whose
// swirl about an infinite line is Gamma r / (2 pi sqrt(rc^4 + r^4)), replaces it by
// D = sqrt(|r1 x r2|^4 + (rc^2 |r0|^2)^2) (|r1 x r2| = h |r0|, h the distance to the line).
// The Scully core (Vatistas n = 1: swirl Gamma r / (2 pi (rc^2 + r^2))) uses
// D = |r1 x r2|^2 + rc^2 |r0|^2. The law is chosen per set of segments (Segments::law).
//
// The sums run over a structure of arrays and are written so that GCC vectorises them
// (`#pragma omp simd` reductions; build with -fopenmp-simd and -fno-math-errno, else sqrt is
// a library call and the loop stays scalar). Points are split over std::threads.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <thread>
#include <vector>

#include <Eigen/Core>

namespace rk::biot_savart {

inline constexpr double inv_four_pi = 0.07957747154594767;  // 1 / (4 pi)

// Core laws of the desingularised segments (Vatistas 1991, n = 2 and n = 1).
enum class CoreLaw { vatistas, scully };

// Segments as a structure of arrays: endpoints, circulation (m^2/s) and core radius squared (m^2),
// all with one core law.
struct Segments {
  std::vector<double> ax, ay, az, bx, by, bz, gamma, core2;
  CoreLaw law = CoreLaw::vatistas;

  std::size_t size() const { return gamma.size(); }
  void clear() {
    for (auto* v : {&ax, &ay, &az, &bx, &by, &bz, &gamma, &core2}) v->clear();
  }
  void reserve(std::size_t n) {
    for (auto* v : {&ax, &ay, &az, &bx, &by, &bz, &gamma, &core2}) v->reserve(n);
  }
  void add(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double circulation, double core_radius = 0.0) {
    ax.push_back(a.x()), ay.push_back(a.y()), az.push_back(a.z());
    bx.push_back(b.x()), by.push_back(b.y()), bz.push_back(b.z());
    gamma.push_back(circulation), core2.push_back(core_radius * core_radius);
  }
};

// Distance (relative to the segment length) inside which a singular segment induces nothing:
// keeps the self-induced velocity of a point on the line finite (zero) without a branch.
inline constexpr double cutoff2 = 1e-24;

// Velocity at one point from segments [begin, end). `n` = 0 ignores the core radii (singular
// line vortices), 1 is the Scully core, 2 Vatistas n = 2; each form is branch free so the loop
// vectorises.
template <int n>
inline Eigen::Vector3d velocity_range(const Segments& s, std::size_t begin, std::size_t end, double px, double py,
                                      double pz) {
  const double *ax = s.ax.data(), *ay = s.ay.data(), *az = s.az.data(), *bx = s.bx.data(), *by = s.by.data(),
               *bz = s.bz.data(), *g = s.gamma.data(), *c2 = s.core2.data();
  double u = 0.0, v = 0.0, w = 0.0;
#pragma omp simd reduction(+ : u, v, w)
  for (std::size_t i = begin; i < end; ++i) {
    const double r1x = px - ax[i], r1y = py - ay[i], r1z = pz - az[i];
    const double r2x = px - bx[i], r2y = py - by[i], r2z = pz - bz[i];
    const double r0x = bx[i] - ax[i], r0y = by[i] - ay[i], r0z = bz[i] - az[i];
    const double cx = r1y * r2z - r1z * r2y, cy = r1z * r2x - r1x * r2z, cz = r1x * r2y - r1y * r2x;
    const double cc = cx * cx + cy * cy + cz * cz;
    const double l2 = r0x * r0x + r0y * r0y + r0z * r0z;
    const double n1 = std::sqrt(r1x * r1x + r1y * r1y + r1z * r1z), n2 = std::sqrt(r2x * r2x + r2y * r2y + r2z * r2z);
    const double d1 = r0x * r1x + r0y * r1y + r0z * r1z, d2 = r0x * r2x + r0y * r2y + r0z * r2z;
    double den;
    if constexpr (n == 2) {
      const double k = c2[i] * l2;
      den = std::sqrt(cc * cc + k * k) + cutoff2 * l2 * l2;
    } else if constexpr (n == 1) {
      den = cc + c2[i] * l2 + cutoff2 * l2 * l2;
    } else {
      den = cc + cutoff2 * l2 * l2;
    }
    // (d1/n1 - d2/n2) over one division; 1e-300 keeps a point on an endpoint at 0/tiny = 0.
    const double f = g[i] * (d1 * n2 - d2 * n1) / (n1 * n2 * den + 1e-300);
    u += f * cx, v += f * cy, w += f * cz;
  }
  return inv_four_pi * Eigen::Vector3d(u, v, w);
}

inline Eigen::Vector3d velocity(const Segments& s, const Eigen::Vector3d& p, bool core = true) {
  if (!core) return velocity_range<0>(s, 0, s.size(), p.x(), p.y(), p.z());
  return s.law == CoreLaw::scully ? velocity_range<1>(s, 0, s.size(), p.x(), p.y(), p.z())
                                  : velocity_range<2>(s, 0, s.size(), p.x(), p.y(), p.z());
}

// Velocities at many points (3 x n, column per point), the points split over `threads`
// std::threads (0: hardware concurrency). Each point's sum runs in the same order whatever the
// thread count, so results are bitwise independent of it.
inline void velocities(const Segments& s, const Eigen::Matrix3Xd& points, Eigen::Matrix3Xd& out, bool core = true,
                       unsigned threads = 1) {
  const std::size_t n = static_cast<std::size_t>(points.cols());
  out.resize(3, points.cols());
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(1, n)));
  auto work = [&](std::size_t lo, std::size_t hi) {
    for (std::size_t j = lo; j < hi; ++j) out.col(static_cast<Eigen::Index>(j)) = velocity(s, points.col(static_cast<Eigen::Index>(j)), core);
  };
  if (threads == 1) return work(0, n);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(work, n * t / threads, n * (t + 1) / threads);
  for (auto& t : pool) t.join();
}

// Vatistas n = 2 swirl velocity about an infinite straight vortex at distance r (reference).
inline double vatistas_swirl(double gamma, double r, double core_radius) {
  const double rc2 = core_radius * core_radius;
  return gamma * r / (2.0 * M_PI * std::sqrt(rc2 * rc2 + r * r * r * r));
}

// Scully (Vatistas n = 1) swirl velocity about an infinite straight vortex at distance r (reference).
inline double scully_swirl(double gamma, double r, double core_radius) {
  return gamma * r / (2.0 * M_PI * (core_radius * core_radius + r * r));
}

}  // namespace rk::biot_savart

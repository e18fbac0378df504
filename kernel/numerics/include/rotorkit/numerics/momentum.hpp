#pragma once
// Actuator-disk momentum theory shared by the inflow plugins: the Glauert equation
//   lambda = mu_z + lambda_i,   lambda_i = CT / (2 sqrt(mu^2 + lambda^2))
// solved for the induced inflow ratio lambda_i (header only, no kernel code).
#include <cmath>

#include "rotorkit/error.hpp"

namespace rk::momentum {

// The Glauert residual g(lambda_i) = lambda_i - CT / (2 sqrt(mu^2 + (mu_z + lambda_i)^2)).
inline double glauert_residual(double ct, double mu, double mu_z, double lambda_i) {
  const double l = mu_z + lambda_i;
  return lambda_i - ct / (2.0 * std::sqrt(mu * mu + l * l));
}

// Induced inflow ratio from the Glauert equation, for any sign of CT, mu_z (climb > 0, descent
// < 0) and any advance ratio. Root chosen: on the branch continuous with hover, where the net
// flow goes down through the disk (lambda >= 0): there g' >= 1, so the root is unique and found
// by safeguarded Newton from a proven bracket. When that branch has no root (descent at
// forward speed with |mu_z| > CT / (2 mu)), the largest root with net flow up through the disk
// (windmill-brake branch), which then exists by the intermediate value theorem. Converged to
// the last bits of double precision (|step| <= 4 eps |lambda_i|).
inline double glauert_induced_inflow(double ct, double mu, double mu_z) {
  if (!std::isfinite(ct) || !std::isfinite(mu) || !std::isfinite(mu_z))
    throw Error("the momentum inflow needs finite CT, mu and mu_z");
  if (ct == 0.0) return 0.0;
  // Negative thrust mirrors the problem: lambda_i -> -lambda_i, mu_z -> -mu_z.
  const double sign = ct > 0.0 ? 1.0 : -1.0;
  ct = std::abs(ct), mu = std::abs(mu), mu_z *= sign;
  auto g = [&](double li) { return glauert_residual(ct, mu, mu_z, li); };
  // Newton runs on F = g sqrt(mu^2 + lambda^2) = li sqrt(mu^2 + lambda^2) - CT/2: the same roots,
  // but no pole where the net flow through the disk vanishes.
  auto F = [&](double li) {
    const double l = mu_z + li;
    return li * std::sqrt(mu * mu + l * l) - 0.5 * ct;
  };
  auto dF = [&](double li) {
    const double l = mu_z + li, q = std::sqrt(mu * mu + l * l);
    return q + li * l / q;
  };
  const double eps = 2.220446049250313e-16;
  // Bracketed Newton on [lo, hi] with F(lo) <= 0 <= F(hi); bisection when a step leaves it.
  auto solve = [&](double lo, double hi, double x) {
    for (int it = 0; it < 200; ++it) {
      const double fx = F(x);
      if (fx == 0.0) return x;
      (fx < 0.0 ? lo : hi) = x;
      double d = dF(x), next = d > 0.0 ? x - fx / d : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (std::abs(next - x) <= 4.0 * eps * std::abs(x) || hi - lo <= 4.0 * eps * std::abs(hi)) return next;
      x = next;
    }
    return x;
  };
  const double lo = std::max(0.0, -mu_z);
  const double hover = std::sqrt(0.5 * ct);
  // g(lo + hover) >= 0 on the normal branch: there lambda >= hover, so CT / (2 sqrt(.)) <= hover.
  const bool normal = mu == 0.0 || g(lo) <= 0.0;
  if (normal) return sign * solve(lo, lo + hover, lo + hover);
  // Windmill brake: g(0) < 0 < g(lo); scan down from lo for the largest sign change.
  const int n = 4096;
  double b = lo, gb = g(lo);
  for (int k = n - 1; k >= 0; --k) {
    const double a = lo * k / n, ga = g(a);
    if (ga <= 0.0 && gb > 0.0) return sign * solve(a, b, 0.5 * (a + b));
    b = a, gb = ga;
  }
  throw SolverError("the Glauert momentum equation found no root");
}

// Wake skew angle chi = atan(mu / lambda) (0 in hover, pi/2 edgewise), lambda the total inflow.
inline double wake_skew(double mu, double lambda) { return std::atan2(std::abs(mu), lambda); }

}  // namespace rk::momentum

#pragma once
// Fourier coefficients of one period of equally spaced samples (the periodic analysis' harmonics
// of its outputs and of the rotor loads):
//   x(t) = a0 + sum_n [a_n cos(n w t) + b_n sin(n w t)] = sum_n A_n cos(n w t + phi_n),
// from the N samples x_j at t_j of one period 2 pi / w (the endpoint, which repeats the start, left
// out): exact for trigonometric polynomials up to harmonic N/2 - 1.
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace rk {

struct Harmonic {
  double cosine = 0.0, sine = 0.0;  // a_n, b_n (n = 0: the mean, sine 0)
  double amplitude() const { return std::hypot(cosine, sine); }
  double phase_deg() const { return std::atan2(-sine, cosine) * 180.0 / std::numbers::pi; }  // phi_n
};

// Harmonic n at fundamental angular frequency w from the first N samples (N <= t.size(), x.size()).
inline Harmonic harmonic(const std::vector<double>& t, const std::vector<double>& x, std::size_t N, long n, double w) {
  double a = 0, b = 0;
  for (std::size_t j = 0; j < N; ++j) {
    const double psi = n * w * t[j];
    a += x[j] * std::cos(psi), b += x[j] * std::sin(psi);
  }
  a *= (n == 0 ? 1.0 : 2.0) / static_cast<double>(N), b *= (n == 0 ? 0.0 : 2.0) / static_cast<double>(N);
  return {a, b};
}

// The highest harmonic N samples of a period resolve exactly.
inline long highest_harmonic(std::size_t N) { return static_cast<long>(N / 2) - 1; }

}  // namespace rk

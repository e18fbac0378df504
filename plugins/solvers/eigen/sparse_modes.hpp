#pragma once
// The requested modes only, by shift-invert Arnoldi/Lanczos (Spectra) on sparse factorised
// matrices: what the eigen analysis runs for large models (method = "sparse"). Algebraic DOFs
// (no mass, and for the damped problem no damping: massless nodes, multipliers, first-order DOFs
// in the undamped problem) stay in the pencil: their eigenvalues are infinite, which the
// shift-invert operator maps to zero and the iteration never selects; the start vector and every
// eigenvector are put in the operator's range, so the shapes carry no component of them.
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <rotorkit/system.hpp>

namespace rk::eigen {

struct SparseModes {
  std::vector<std::complex<double>> lambda;  // undamped: i omega; damped: sigma + i omega, omega >= 0
  std::vector<Eigen::VectorXcd> shapes;      // on every independent DOF (algebraic ones from the solve)
  std::vector<int> dynamic;                  // DOFs with mass (damped: or damping): where shapes are normalised
  double shift_used = 0.0;                   // the operator's shift s (undamped rad^2/s^2; damped its real part, 1/s)
  long operations = 0;                       // operator applications (one sparse solve each)
};

// K x = omega^2 M x: the `count` modes whose omega^2 lies nearest shift^2 (shift in rad/s; 0: the
// lowest). K and M are symmetrised. A singular K - shift^2 M at shift 0 (a free-floating model)
// is retried at -1e-6 max K_ii / max M_ii, as the dense path does.
SparseModes sparse_undamped(const SparseMatrix& K, const SparseMatrix& M, long count, double shift, const std::vector<std::string>& labels);

// (lambda^2 M + lambda C + K) x = 0 in first-order form [0 I; -K -C] y = lambda [I 0; 0 M] y: the
// `count` modes (one of each conjugate pair, omega >= 0) nearest lambda = i shift (shift in rad/s;
// 0: the smallest |lambda|). The operator (A - s B)^{-1} B is applied through one sparse solve with
// Q(s) = s^2 M + s C + K per application; the 2n x 2n matrix is never formed. A singular K at
// shift 0 is retried at s = -1e-3 sqrt(max K_ii / max M_ii).
SparseModes sparse_damped(const SparseMatrix& K, const SparseMatrix& C, const SparseMatrix& M, long count, double shift,
                          const std::vector<std::string>& labels);

}  // namespace rk::eigen

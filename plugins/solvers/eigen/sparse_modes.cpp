// Shift-invert Lanczos (undamped) and Arnoldi (damped) on sparse factorisations; see sparse_modes.hpp.
#include "sparse_modes.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
// GCC 12 reports a use-after-free inside Eigen's aligned_free when Spectra's Hessenberg
// eigenvector code is inlined here (a false positive of -Wuse-after-free in Eigen's headers).
#pragma GCC diagnostic push
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wuse-after-free"
#endif
#include <Spectra/GenEigsSolver.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <Spectra/Util/SimpleRandom.h>
#pragma GCC diagnostic pop
#include <fmt/format.h>
#include <rotorkit/analysis.hpp>
#include <rotorkit/linear_solver.hpp>

namespace rk::eigen {
namespace {

using cd = std::complex<double>;
using Eigen::Index;
using ComplexSparse = Eigen::SparseMatrix<cd>;

// Stopping tolerance of the Ritz residuals relative to |nu| (Spectra's criterion): the eigenvalues
// then agree with the dense solutions to 1e-10 or better (docs/validation/linear.md).
constexpr double kTolerance = 1e-13;
constexpr Index kRestarts = 1000;

// A factorisation of a real matrix (the project's SparseLU, KLU) or of a complex one (Eigen's
// supernodal SparseLU: a damped shift off the real axis), solving for complex right-hand sides.
class Factor {
 public:
  bool factorize(const SparseMatrix& A) {
    complex_ = false;
    return real_.factorize(A);
  }
  bool factorize(const ComplexSparse& A) {
    complex_ = true;
    cplx_.analyzePattern(A);
    cplx_.factorize(A);
    return cplx_.info() == Eigen::Success;
  }
  bool is_complex() const { return complex_; }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return real_.solve(b); }
  Eigen::VectorXcd solve(const Eigen::VectorXcd& b) const {
    if (complex_) return cplx_.solve(b);
    Eigen::VectorXcd x(b.size());
    x.real() = real_.solve(b.real());
    x.imag() = real_.solve(b.imag());
    return x;
  }

 private:
  bool complex_ = false;
  // KLU: on the refined articulated rotor (19,992 DOFs, 1.4 cm beam elements) the four copies of
  // each blade mode agree to 6e-10 with it and scatter by up to 3e-4 with UMFPACK's solves.
  rk::SparseLU real_{rk::SparseLU::Backend::klu};
  Eigen::SparseLU<ComplexSparse, Eigen::COLAMDOrdering<int>> cplx_;
};

Eigen::VectorXcd times(const SparseMatrix& A, const Eigen::VectorXcd& x) {
  Eigen::VectorXcd y(A.rows());
  y.real() = A * x.real();
  y.imag() = A * x.imag();
  return y;
}

// DOFs with a nonzero entry in their row or column of one of the matrices given.
std::vector<int> dynamic_dofs(std::initializer_list<const SparseMatrix*> mats, Index n) {
  std::vector<char> has(static_cast<std::size_t>(n), 0);
  for (const SparseMatrix* A : mats)
    for (Index k = 0; k < A->outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(*A, k); it; ++it)
        if (it.value() != 0.0) has[static_cast<std::size_t>(it.row())] = has[static_cast<std::size_t>(it.col())] = 1;
  std::vector<int> d;
  for (Index i = 0; i < n; ++i)
    if (has[static_cast<std::size_t>(i)]) d.push_back(static_cast<int>(i));
  return d;
}

// The refusal of a singular shifted matrix, naming the DOFs: rows with no entry (neither stiffness
// nor mass), else a rank-revealing look at the null space for models small enough to afford it.
[[noreturn]] void refuse_singular(const SparseMatrix& A, const std::string& what, const std::vector<std::string>& labels) {
  std::vector<int> empty;
  Eigen::VectorXd rowmax = Eigen::VectorXd::Zero(A.rows());
  for (Index k = 0; k < A.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(A, k); it; ++it) rowmax[it.row()] = std::max(rowmax[it.row()], std::abs(it.value()));
  for (Index i = 0; i < A.rows(); ++i)
    if (rowmax[i] == 0.0) empty.push_back(static_cast<int>(i));
  if (empty.empty() && A.rows() <= 3000) empty = rk::null_space_dofs(A);
  if (empty.empty())
    throw rk::SolverError(fmt::format("{} is singular: DOFs with neither stiffness nor mass, or a mode exactly at the shift (give another shift)", what));
  throw rk::SolverError(fmt::format("DOFs {} have neither stiffness nor mass ({} is singular)", rk::list_labels(labels, empty), what));
}

// `available`: how many modes the iteration can find in this model (fewer than its finite eigenvalues).
void check_count(long count, long available) {
  if (count > available)
    throw rk::SolverError(fmt::format("method = \"sparse\" finds a few modes of a large model: this one has room for at most {} (modes = {}); "
                                      "use method = \"dense\" or \"auto\"",
                                      std::max(available, 0L), count));
}

Eigen::Index subspace(Index nev, Index n) { return std::min(n, std::max<Index>(2 * nev + 1, 20)); }

// ---- undamped: (K - s M)^{-1} M, self-adjoint in the M inner product (Spectra's Lanczos) ----

class ShiftInvertOp {
 public:
  using Scalar = double;
  explicit ShiftInvertOp(const Factor& f, Index n) : f_(f), n_(n) {}
  Index rows() const { return n_; }
  Index cols() const { return n_; }
  void set_shift(double) {}  // factorised at the shift before the solver is built
  void perform_op(const double* x, double* y) const {
    Eigen::Map<Eigen::VectorXd>(y, n_) = f_.solve(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(x, n_)));
  }

 private:
  const Factor& f_;
  Index n_;
};

class MassOp {
 public:
  using Scalar = double;
  explicit MassOp(const SparseMatrix& M) : M_(M) {}
  Index rows() const { return M_.rows(); }
  Index cols() const { return M_.cols(); }
  void perform_op(const double* x, double* y) const {
    Eigen::Map<Eigen::VectorXd>(y, M_.rows()).noalias() = M_ * Eigen::Map<const Eigen::VectorXd>(x, M_.cols());
  }

 private:
  const SparseMatrix& M_;
};

// ---- damped: S = (A - s B)^{-1} B of the first-order pencil, through Q(s) = s^2 M + s C + K ----
// With y = [u; v] (v = lambda u), (A - sB) [u; v] = [f; g] gives u = -Q(s)^{-1} (g + (C + s M) f),
// v = f + s u. The state is scaled as [u; v / gamma] (gamma ~ the model's frequency scale) so both
// halves weigh alike in the Euclidean inner product. For a complex s the operator Spectra sees is
// the real part Re(S) = (S(s) + S(conj s)) / 2, real with the same eigenvectors (the trick of
// Spectra's GenEigsComplexShiftSolver); each eigenvalue is recovered by a Rayleigh quotient of S.
class DampedOp {
 public:
  using Scalar = double;
  DampedOp(const SparseMatrix& C, const SparseMatrix& M, cd s, double gamma, const Factor& f)
      : C_(C), M_(M), s_(s), gamma_(gamma), f_(f), n_(M.rows()) {}
  Index rows() const { return 2 * n_; }
  Index cols() const { return 2 * n_; }
  void perform_op(const double* x, double* y) const {
    const Eigen::Map<const Eigen::VectorXd> xv(x, 2 * n_);
    Eigen::Map<Eigen::VectorXd> yv(y, 2 * n_);
    if (!f_.is_complex() && s_.imag() == 0.0) {
      const Eigen::VectorXd f = xv.head(n_);
      const Eigen::VectorXd rhs = gamma_ * (M_ * xv.tail(n_)) + C_ * f + s_.real() * (M_ * f);
      const Eigen::VectorXd u = -f_.solve(rhs);
      yv.head(n_) = u;
      yv.tail(n_) = (f + s_.real() * u) / gamma_;
      return;
    }
    yv = apply(xv.cast<cd>()).real();
  }
  // S x for a complex x.
  Eigen::VectorXcd apply(const Eigen::VectorXcd& x) const {
    const Eigen::VectorXcd f = x.head(n_);
    const Eigen::VectorXcd rhs = gamma_ * times(M_, x.tail(n_)) + times(C_, f) + s_ * times(M_, f);
    const Eigen::VectorXcd u = -f_.solve(rhs);
    Eigen::VectorXcd y(2 * n_);
    y.head(n_) = u;
    y.tail(n_) = (f + s_ * u) / gamma_;
    return y;
  }

 private:
  const SparseMatrix &C_, &M_;
  cd s_;
  double gamma_;
  const Factor& f_;
  Index n_;
};

double max_diagonal(const SparseMatrix& A) { return A.diagonal().cwiseAbs().maxCoeff(); }

struct Found {
  cd lambda;
  Eigen::VectorXcd shape;
};

SparseModes undamped_at(const SparseMatrix& K, const SparseMatrix& M, long count, double shift, const std::vector<std::string>& labels) {
  const Index n = K.rows();
  SparseModes out;
  out.dynamic = dynamic_dofs({&M}, n);
  double s = shift * shift;
  Factor factor;
  SparseMatrix A = K - s * M;
  if (!factor.factorize(A)) {
    if (shift != 0.0) refuse_singular(A, fmt::format("K - {:g}^2 M", shift), labels);
    s = -1e-6 * max_diagonal(K) / max_diagonal(M);  // a free-floating model: its rigid-body modes at 0
    A = K - s * M;
    if (!factor.factorize(A)) refuse_singular(A, "the stiffness", labels);
  }
  out.shift_used = s;
  check_count(count, static_cast<long>(out.dynamic.size()) - 1);
  ShiftInvertOp op(factor, n);
  MassOp bop(M);
  const Index nev = count;
  // At most as many Lanczos vectors as DOFs with mass: the operator's range has no more
  // dimensions, and a Krylov space exhausted early would be restarted along the massless DOFs.
  const Index ncv = std::min<Index>(static_cast<Index>(out.dynamic.size()), subspace(nev, n));
  Spectra::SymGEigsShiftSolver<ShiftInvertOp, MassOp, Spectra::GEigsMode::ShiftInvert> solver(op, bop, nev, ncv, s);
  // Start in the operator's range twice over (Spectra applies it once more): no component along
  // the massless DOFs' and multipliers' infinite eigenvalues.
  Spectra::SimpleRandom<double> rng(0);
  const Eigen::VectorXd r = rng.random_vec(n);
  const Eigen::VectorXd v0 = factor.solve(Eigen::VectorXd(M * r));
  solver.init(v0.data());
  solver.compute(Spectra::SortRule::LargestMagn, kRestarts, kTolerance);
  if (solver.info() != Spectra::CompInfo::Successful)
    throw rk::SolverError(fmt::format("the shift-invert Lanczos iteration did not converge to {} modes in {} restarts (try method = \"dense\" or fewer modes)", count, kRestarts));
  out.operations = solver.num_operations();
  const Eigen::VectorXd w2 = solver.eigenvalues();
  const Eigen::MatrixXd X = solver.eigenvectors();
  const double scale = w2.cwiseAbs().maxCoeff();
  for (Index i = 0; i < w2.size(); ++i) {
    if (w2[i] < -1e-8 * scale)
      throw rk::SolverError(fmt::format("the stiffness is indefinite on the DOFs that carry mass (omega^2 = {:.6g} rad^2/s^2: an unstable equilibrium)", w2[i]));
    // One more application purifies the shape of round-off along the infinite eigenvalues.
    Eigen::VectorXd x = factor.solve(Eigen::VectorXd(M * X.col(i)));
    out.lambda.emplace_back(0.0, std::sqrt(std::max(w2[i], 0.0)));
    out.shapes.push_back(x.cast<cd>());
  }
  return out;
}

SparseModes damped_at(const SparseMatrix& K, const SparseMatrix& C, const SparseMatrix& M, long count, double shift,
                      const std::vector<std::string>& labels) {
  const Index n = K.rows();
  SparseModes out;
  out.dynamic = dynamic_dofs({&M, &C}, n);
  const double nk = K.norm(), nm = M.norm();
  const double gamma = nk > 0 && nm > 0 ? std::sqrt(nk / nm) : 1.0;
  cd s(0.0, shift);
  Factor factor;
  bool ok;
  SparseMatrix Qr;
  ComplexSparse Qc;
  if (shift == 0.0) {
    ok = factor.factorize(K);
    if (!ok) {  // a free-floating model: its rigid-body modes at 0
      s = -1e-3 * std::sqrt(max_diagonal(K) / max_diagonal(M));
      Qr = K + s.real() * C + (s.real() * s.real()) * M;
      ok = factor.factorize(Qr);
      if (!ok) refuse_singular(Qr, "the stiffness", labels);
    }
  } else {
    Qc = K.cast<cd>() + s * C.cast<cd>() + (s * s) * M.cast<cd>();
    if (!factor.factorize(Qc)) {
      const SparseMatrix Qabs = K + shift * C - shift * shift * M;
      refuse_singular(Qabs, fmt::format("K + i{0:g} C - {0:g}^2 M", shift), labels);
    }
  }
  out.shift_used = s.real();
  // The finite eigenvalues are at most two per DOF with mass and one per DOF with damping only:
  // no more Arnoldi vectors than that (the operator's range), two more than the Ritz values asked.
  const long with_mass = static_cast<long>(dynamic_dofs({&M}, n).size());
  const long finite = 2 * with_mass + (static_cast<long>(out.dynamic.size()) - with_mass);
  check_count(count, (finite - 2) / 2);
  DampedOp op(C, M, s, gamma, factor);
  const Index N = 2 * n, nev = 2 * count;
  Spectra::GenEigsSolver<DampedOp> solver(op, nev, std::min<Index>(finite, subspace(nev, N)));
  Spectra::SimpleRandom<double> rng(0);
  const Eigen::VectorXd r = rng.random_vec(N);
  Eigen::VectorXd v0(N);
  op.perform_op(r.data(), v0.data());
  solver.init(v0.data());
  solver.compute(Spectra::SortRule::LargestMagn, kRestarts, kTolerance);
  if (solver.info() != Spectra::CompInfo::Successful)
    throw rk::SolverError(fmt::format("the shift-invert Arnoldi iteration did not converge to {} modes in {} restarts (try method = \"dense\" or fewer modes)", count, kRestarts));
  out.operations = solver.num_operations();
  const Eigen::VectorXcd nu = solver.eigenvalues();
  const Eigen::MatrixXcd Z = solver.eigenvectors();
  const double numax = nu.cwiseAbs().maxCoeff();
  std::vector<Found> found;
  for (Index i = 0; i < nu.size(); ++i) {
    if (std::abs(nu[i]) <= 1e-10 * numax) continue;  // an infinite eigenvalue (no mass, no damping)
    // Rayleigh quotient of S at the eigenvector (exact for the real shift's nu, and what recovers
    // lambda from Re(S)'s eigenvalue for a complex one); t = S z also purifies the shape.
    const Eigen::VectorXcd z = Z.col(i), t = op.apply(z);
    cd lambda = s + z.squaredNorm() / z.dot(t);
    if (lambda.imag() < -1e-10 * std::abs(lambda)) continue;  // one of each conjugate pair
    if (std::abs(lambda.imag()) < 1e-12 * std::abs(lambda)) lambda.imag(0.0);
    // A real eigenvalue's Ritz vector of a real shift is real; a conjugate pair found twice (real
    // shift, lambda.imag() ~ 0 from both sides) is kept once.
    bool twin = false;
    for (const Found& f : found)
      if (std::abs(f.lambda - lambda) <= 1e-9 * std::abs(lambda) && std::abs(std::abs(f.shape.head(n).dot(t.head(n))) - f.shape.head(n).norm() * t.head(n).norm()) <= 1e-6 * f.shape.head(n).norm() * t.head(n).norm())
        twin = true;
    if (!twin) found.push_back({lambda, t.head(n)});
  }
  const cd target(0.0, shift);
  std::stable_sort(found.begin(), found.end(), [&](const Found& a, const Found& b) { return std::abs(a.lambda - target) < std::abs(b.lambda - target); });
  if (static_cast<long>(found.size()) > count) found.resize(static_cast<std::size_t>(count));
  for (auto& f : found) {
    out.lambda.push_back(f.lambda);
    out.shapes.push_back(std::move(f.shape));
  }
  return out;
}

}  // namespace

SparseModes sparse_undamped(const SparseMatrix& K_in, const SparseMatrix& M_in, long count, double shift, const std::vector<std::string>& labels) {
  const SparseMatrix K = 0.5 * (K_in + SparseMatrix(K_in.transpose())), M = 0.5 * (M_in + SparseMatrix(M_in.transpose()));
  return undamped_at(K, M, count, shift, labels);
}

SparseModes sparse_damped(const SparseMatrix& K, const SparseMatrix& C, const SparseMatrix& M, long count, double shift,
                          const std::vector<std::string>& labels) {
  return damped_at(K, C, M, count, shift, labels);
}

}  // namespace rk::eigen

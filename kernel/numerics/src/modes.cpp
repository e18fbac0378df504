// rotorkit/numerics/modes.hpp: state-space form, condensation of algebraic DOFs, modes tables,
// matrices as text, and the linearised system along a base solution.
#include "rotorkit/numerics/modes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "rotorkit/linear_solver.hpp"

namespace rk::linear {

std::vector<int> second_order_dofs(const Eigen::MatrixXd& M) {
  std::vector<int> out;
  for (int i = 0; i < M.rows(); ++i)
    if (M.row(i).cwiseAbs().maxCoeff() > 0.0 || M.col(i).cwiseAbs().maxCoeff() > 0.0) out.push_back(i);
  return out;
}

StateSpace state_space(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& M, const std::vector<int>& second,
                       const std::vector<std::string>& labels) {
  StateSpace ss;
  const int n = static_cast<int>(K.rows());
  ss.n = n;
  ss.second = second;
  std::vector<char> is2(n, 0);
  for (int i : second) is2[i] = 1;
  for (int i = 0; i < n; ++i)
    if (!is2[i]) ss.first.push_back(i);
  const int n2 = static_cast<int>(second.size()), n1 = static_cast<int>(ss.first.size());
  // Unknowns z = [q''_2 ; q'_1]; equations: all rows, ordered [second ; first].
  //   E z = f - K q - C_{:,2} v,   E = [M_22 C_21 ; M_12 C_11].
  std::vector<int> rows = second;
  rows.insert(rows.end(), ss.first.begin(), ss.first.end());
  Eigen::MatrixXd E(n, n), Kr(n, n), Cv(n, n2), F = Eigen::MatrixXd::Zero(n, n);
  for (int r = 0; r < n; ++r) {
    const int i = rows[r];
    for (int c = 0; c < n2; ++c) E(r, c) = M(i, second[c]), Cv(r, c) = C(i, second[c]);
    for (int c = 0; c < n1; ++c) E(r, n2 + c) = C(i, ss.first[c]);
    Kr.row(r) = K.row(i);
    F(r, i) = 1.0;
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(E);
  if (!lu.isInvertible()) {
    std::vector<int> bad;
    for (int i = 0; i < n; ++i)
      if (M.row(i).cwiseAbs().maxCoeff() == 0.0 && C.row(i).cwiseAbs().maxCoeff() == 0.0) bad.push_back(i);
    throw SolverError(
        bad.empty()
            ? std::string("the mass-damping matrix of the state-space form is singular (a DOF with neither mass nor a first-order rate)")
            : fmt::format(
                  "DOFs {} have neither mass nor damping: condense them out (reduction, method guyan) before a state-space analysis",
                  list_labels(labels, bad)));
  }
  // (A model of first-order DOFs only has no velocity columns: an empty solve is skipped, since
  // Eigen's triangular solve would bind a reference to the empty block's null data.)
  const Eigen::MatrixXd Zq = lu.solve(-Kr), Zv = n2 > 0 ? Eigen::MatrixXd(lu.solve(-Cv)) : Eigen::MatrixXd(n, 0), Zf = lu.solve(F);
  ss.A.setZero(n + n2, n + n2);
  ss.B.setZero(n + n2, n);
  for (int k = 0; k < n2; ++k) ss.A(second[k], n + k) = 1.0;  // q_2' = v
  for (int k = 0; k < n1; ++k) {                              // q_1' = z_1
    ss.A.block(ss.first[k], 0, 1, n) = Zq.row(n2 + k);
    ss.A.block(ss.first[k], n, 1, n2) = Zv.row(n2 + k);
    ss.B.row(ss.first[k]) = Zf.row(n2 + k);
  }
  ss.A.block(n, 0, n2, n) = Zq.topRows(n2);  // v' = z_2
  ss.A.block(n, n, n2, n2) = Zv.topRows(n2);
  ss.B.bottomRows(n2) = Zf.topRows(n2);
  return ss;
}

StateSpace state_space(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& M,
                       const std::vector<std::string>& labels) {
  return state_space(K, C, M, second_order_dofs(M), labels);
}

Condensation::Condensation(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& M, bool with_damping,
                           const std::vector<std::string>& labels, const std::vector<int>& keep, const Partition* partition) {
  const Eigen::Index n = K.rows();
  n_ = n;
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool massless = M.row(i).cwiseAbs().maxCoeff() == 0.0 && M.col(i).cwiseAbs().maxCoeff() == 0.0;
    const bool undamped = !with_damping || (C.row(i).cwiseAbs().maxCoeff() == 0.0 && C.col(i).cwiseAbs().maxCoeff() == 0.0);
    (massless && undamped ? s_ : d_).push_back(static_cast<int>(i));
  }
  Mdd_ = block(M, d_, d_), Cdd_ = block(C, d_, d_);
  const Eigen::MatrixXd Kdd = block(K, d_, d_);
  const Eigen::Index ns = static_cast<Eigen::Index>(s_.size()), nd = static_cast<Eigen::Index>(d_.size());
  if (s_.empty()) {
    N_ = W_ = Eigen::MatrixXd::Identity(nd, nd);
    Kp_ = Kdd;
    independent_ = d_;
    partition_.valid = true;
    return;
  }
  if (d_.empty()) throw SolverError("the model has no DOF with mass or damping: nothing moves dynamically");
  if (partition && partition->valid && (partition->dependent_N.size() > d_.size()))
    throw SolverError("the algebraic DOFs of the model changed between two evaluations (another DOF lost its mass or damping)");
  const Eigen::MatrixXd Kss = block(K, s_, s_), Ksd = block(K, s_, d_), Kds = block(K, d_, s_);
  const double kscale = K.cwiseAbs().maxCoeff();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Kss, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Index r = 0;
  while (r < svd.singularValues().size() && svd.singularValues()[r] > 1e-10 * kscale) ++r;
  V1_ = svd.matrixV().leftCols(r), V2_ = svd.matrixV().rightCols(ns - r);
  E_ = -(svd.singularValues().head(r).cwiseInverse().asDiagonal() * svd.matrixU().leftCols(r).transpose() * Ksd);
  Kp_ = Kdd + Kds * V1_ * E_;
  H_ = Kds * V2_;
  const Eigen::MatrixXd G = svd.matrixU().rightCols(ns - r).transpose() * Ksd;
  std::vector<int> priority(d_.size(), 0);
  if (!keep.empty())
    for (std::size_t k = 0; k < d_.size(); ++k) priority[k] = keep.at(d_[k]);
  const bool given = partition && partition->valid;
  partition_.dependent_N = given ? partition->dependent_N : std::vector<int>{};
  N_ = partitioned_null_space(G, priority, partition_.dependent_N, !given);
  // Every direction of null(K_ss) must constrain x_d (a multiplier); one that does not is a DOF
  // with neither mass nor stiffness, or a multiplier of a redundant constraint.
  if (nd - N_.cols() != ns - r)
    throw SolverError(fmt::format(
        "among the massless DOFs {} some have neither stiffness nor mass, or belong to redundant constraints ({} of {} multiplier "
        "directions constrain anything)",
        list_labels(labels, s_), nd - N_.cols(), ns - r));
  symmetric_ =
      (Ksd - Kds.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * kscale && (Kss - Kss.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * kscale;
  if (symmetric_) {
    W_ = N_;
    partition_.dependent_W = partition_.dependent_N;
  } else {
    partition_.dependent_W = given ? partition->dependent_W : std::vector<int>{};
    W_ = partitioned_null_space(H_.transpose(), priority, partition_.dependent_W, !given);
  }
  if (W_.cols() != N_.cols())
    throw SolverError(fmt::format(
        "the massless DOFs {} give {} independent constraint equations but {} independent multipliers: the constraints are redundant "
        "or incomplete",
        list_labels(labels, s_), nd - N_.cols(), nd - W_.cols()));
  std::vector<char> dep(d_.size(), 0);
  for (int k : partition_.dependent_N) dep[k] = 1;
  for (std::size_t k = 0; k < d_.size(); ++k)
    if (!dep[k]) independent_.push_back(d_[k]);
  partition_.valid = true;
}

void Condensation::reduce(const Eigen::MatrixXd& Nd, const Eigen::MatrixXd& Ndd, Eigen::MatrixXd& K, Eigen::MatrixXd& C, Eigen::MatrixXd& M) const {
  M = W_.transpose() * Mdd_ * N_;
  C = W_.transpose() * (Cdd_ * N_ + 2 * Mdd_ * Nd);
  K = W_.transpose() * (Kp_ * N_ + Cdd_ * Nd + Mdd_ * Ndd);
}

Eigen::MatrixXd Condensation::expansion() const {
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n_, N_.cols());
  for (std::size_t k = 0; k < d_.size(); ++k) X.row(d_[k]) = N_.row(static_cast<Eigen::Index>(k));
  if (!s_.empty()) {
    const Eigen::MatrixXd Xs = V1_ * (E_ * N_);
    for (std::size_t k = 0; k < s_.size(); ++k) X.row(s_[k]) = Xs.row(static_cast<Eigen::Index>(k));
  }
  return X;
}

Eigen::VectorXcd Condensation::expand(const Eigen::VectorXcd& z, cd lambda, bool with_damping) const {
  const Eigen::VectorXcd xd = N_.cast<cd>() * z;
  Eigen::VectorXcd x = Eigen::VectorXcd::Zero(n_);
  for (std::size_t k = 0; k < d_.size(); ++k) x[d_[k]] = xd[static_cast<Eigen::Index>(k)];
  if (s_.empty()) return x;
  Eigen::VectorXcd xs = V1_.cast<cd>() * (E_.cast<cd>() * xd);
  if (H_.cols() > 0) {
    const Eigen::MatrixXcd P = lambda * lambda * Mdd_.cast<cd>() + (with_damping ? lambda : cd(0.0)) * Cdd_.cast<cd>() + Kp_.cast<cd>();
    const Eigen::VectorXcd b = -H_.cast<cd>().completeOrthogonalDecomposition().solve(P * xd);
    xs += V2_.cast<cd>() * b;
  }
  for (std::size_t k = 0; k < s_.size(); ++k) x[s_[k]] = xs[static_cast<Eigen::Index>(k)];
  return x;
}

Eigen::MatrixXd Condensation::partitioned_null_space(const Eigen::MatrixXd& A, const std::vector<int>& priority, std::vector<int>& D,
                                                     bool choose) {
  const Eigen::Index n = A.cols();
  if (choose) {
    D.clear();
    if (A.rows() > 0 && n > 0) {
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
      const auto& sv = svd.singularValues();
      Eigen::Index rank = 0;
      while (rank < sv.size() && sv[rank] > 1e-10 * sv[0]) ++rank;
      std::vector<int> order(static_cast<std::size_t>(n));
      for (Eigen::Index j = 0; j < n; ++j) order[static_cast<std::size_t>(j)] = static_cast<int>(j);
      const double biggest = A.colwise().norm().maxCoeff();
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        if (priority[a] != priority[b]) return priority[a] < priority[b];
        return A.col(a).norm() > A.col(b).norm() * (1 + 1e-12);
      });
      // Greedy: a column joins D when it adds a direction well outside the span of those chosen
      // (1e-6 of its norm: A_D stays well conditioned); a second pass at 1e-10 completes the rank.
      for (double tol : {1e-6, 1e-10}) {
        Eigen::MatrixXd Q(A.rows(), 0);
        for (int j : D) {
          Eigen::VectorXd v = A.col(j) - Q * (Q.transpose() * A.col(j));
          Q.conservativeResize(Eigen::NoChange, Q.cols() + 1);
          Q.col(Q.cols() - 1) = v.normalized();
        }
        for (int j : order) {
          if (static_cast<Eigen::Index>(D.size()) >= rank) break;
          if (std::find(D.begin(), D.end(), j) != D.end()) continue;
          const double norm = A.col(j).norm();
          if (norm <= 1e-10 * biggest) continue;
          Eigen::VectorXd v = A.col(j) - Q * (Q.transpose() * A.col(j));
          v -= Q * (Q.transpose() * v);  // twice is enough (Kahan)
          if (v.norm() <= tol * norm) continue;
          D.push_back(j);
          Q.conservativeResize(Eigen::NoChange, Q.cols() + 1);
          Q.col(Q.cols() - 1) = v.normalized();
        }
      }
      std::sort(D.begin(), D.end());
    }
  }
  std::vector<char> dep(static_cast<std::size_t>(n), 0);
  for (int j : D) dep[static_cast<std::size_t>(j)] = 1;
  std::vector<int> I;
  for (Eigen::Index j = 0; j < n; ++j)
    if (!dep[static_cast<std::size_t>(j)]) I.push_back(static_cast<int>(j));
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(I.size()));
  for (std::size_t k = 0; k < I.size(); ++k) N(I[k], static_cast<Eigen::Index>(k)) = 1.0;
  if (!D.empty()) {
    Eigen::MatrixXd AD(A.rows(), static_cast<Eigen::Index>(D.size())), AI(A.rows(), static_cast<Eigen::Index>(I.size()));
    for (std::size_t k = 0; k < D.size(); ++k) AD.col(static_cast<Eigen::Index>(k)) = A.col(D[k]);
    for (std::size_t k = 0; k < I.size(); ++k) AI.col(static_cast<Eigen::Index>(k)) = A.col(I[k]);
    const Eigen::MatrixXd X = -AD.colPivHouseholderQr().solve(AI);
    for (std::size_t k = 0; k < D.size(); ++k) N.row(D[k]) = X.row(static_cast<Eigen::Index>(k));
  }
  return N;
}

Eigen::MatrixXd Condensation::block(const Eigen::MatrixXd& A, const std::vector<int>& rows, const std::vector<int>& cols) {
  Eigen::MatrixXd B(rows.size(), cols.size());
  for (std::size_t a = 0; a < rows.size(); ++a)
    for (std::size_t b = 0; b < cols.size(); ++b) B(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = A(rows[a], cols[b]);
  return B;
}

std::vector<int> coordinate_priority(const System& sys) {
  std::vector<int> keep(static_cast<std::size_t>(sys.size()), 0);
  for (int node = 0; node < static_cast<int>(sys.nodes().size()); ++node)
    if (sys.nodes()[node].frame == "global")
      for (int d = 0; d < dof_count(sys.nodes()[node].kind); ++d) {
        const int i = sys.independent_of(sys.full_index(node, d));
        if (i >= 0 && i < sys.size()) keep[static_cast<std::size_t>(i)] = 1;
      }
  for (const auto& b : sys.blade_dofs())
    if (b.index >= 0 && b.index < sys.size()) keep[static_cast<std::size_t>(b.index)] = 2;
  return keep;
}

void normalise(Eigen::VectorXcd& v) {
  if (v.size() == 0) return;
  Eigen::Index k;
  v.cwiseAbs().maxCoeff(&k);
  if (std::abs(v[k]) > 0) v /= v[k];
}

int dominant(const Eigen::VectorXcd& v) {
  Eigen::Index k = 0;
  if (v.size() > 0) v.cwiseAbs().maxCoeff(&k);
  return static_cast<int>(k);
}

Table modes_table(const std::string& prefix, const std::vector<Mode>& modes, const std::vector<std::string>& labels) {
  Table table{prefix + "modes", {"mode", "label", "sigma_per_s", "omega_rad_per_s", "freq_hz", "damping_ratio"}, {}};
  long index = 0;
  for (const auto& m : modes) {
    ++index;
    const double mag = std::abs(m.lambda);
    const double zeta = mag > 0 ? 0.0 - m.lambda.real() / mag : 0.0;  // 0.0 - x: never "-0"
    std::string label = m.label;
    if (label.empty() && m.shape.size() > 0) label = labels.at(dominant(m.shape));
    table.add({index, label, m.lambda.real(), m.lambda.imag(), m.lambda.imag() / (2 * std::numbers::pi), zeta});
  }
  return table;
}

Table mode_shapes_table(const std::string& prefix, const std::vector<Mode>& modes, const System& sys) {
  Table shapes{prefix + "mode_shapes", {"mode", "node", "dof", "real", "imag"}, {}};
  long index = 0;
  for (const auto& m : modes) {
    ++index;
    Eigen::VectorXd re = sys.expand(m.shape.real(), true), im = sys.expand(m.shape.imag(), true);
    for (int n = 0; n < static_cast<int>(sys.nodes().size()); ++n) {
      const auto& node = sys.nodes()[n];
      for (int d = 0; d < dof_count(node.kind); ++d) {
        const int f = sys.full_index(n, d);
        shapes.add({index, node.name, dof_name(node.kind, d), re[f], im[f]});
      }
    }
  }
  return shapes;
}

Table coordinate_shapes_table(const std::string& prefix, const std::vector<Mode>& modes, const std::string& group,
                                     const std::vector<std::string>& names) {
  Table shapes{prefix + "mode_shapes", {"mode", "node", "dof", "real", "imag"}, {}};
  long index = 0;
  for (const auto& m : modes) {
    ++index;
    for (int k = 0; k < m.shape.size(); ++k) shapes.add({index, group, names.at(k), m.shape[k].real(), m.shape[k].imag()});
  }
  return shapes;
}

void sort_modes(std::vector<Mode>& modes) {
  std::sort(modes.begin(), modes.end(), [](const Mode& a, const Mode& b) {
    if (std::abs(a.lambda.imag() - b.lambda.imag()) > 1e-12 * std::max(1.0, std::abs(b.lambda))) return a.lambda.imag() < b.lambda.imag();
    return std::abs(a.lambda) < std::abs(b.lambda);
  });
}

std::vector<Mode> state_space_modes(const Eigen::MatrixXd& A, int n) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, true);
  if (es.info() != Eigen::Success) throw SolverError("the eigenvalue iteration of the state matrix did not converge");
  std::vector<Mode> out;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    const cd lambda = es.eigenvalues()[i];
    if (lambda.imag() < 0) continue;
    Mode m{lambda, es.eigenvectors().col(i).head(n), {}};
    normalise(m.shape);
    out.push_back(std::move(m));
  }
  sort_modes(out);
  return out;
}

// dR/dq, dR/dq', dR/dq'' by central differences of the full residual, DOF by DOF, with the step
// h_j = relative |x_j| + absolute for each variable x_j (q_j, q'_j or q''_j): truncation error
// O(h^2), round-off O(eps |R| / h).

DenseJacobians numerical_jacobians(const System& sys, const SystemState& s0, double relative, double absolute) {
  const int n = sys.size();
  DenseJacobians J{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)};
  SystemState s = s0;
  Eigen::VectorXd Rp, Rm;
  Eigen::VectorXd SystemState::*vars[3] = {&SystemState::q, &SystemState::qd, &SystemState::qdd};
  Eigen::MatrixXd* outs[3] = {&J.K, &J.C, &J.M};
  for (int v = 0; v < 3; ++v) {
    Eigen::VectorXd& x = s.*vars[v];
    for (int j = 0; j < n; ++j) {
      const double x0 = x[j], h = relative * std::abs(x0) + absolute;
      x[j] = x0 + h;
      sys.residual(s, Rp);
      x[j] = x0 - h;
      sys.residual(s, Rm);
      x[j] = x0;
      outs[v]->col(j) = (Rp - Rm) / (2 * h);
    }
  }
  return J;
}

std::string matrix_market(const Eigen::MatrixXd& A, const std::string& comment) {
  std::string out = "%%MatrixMarket matrix coordinate real general\n";
  if (!comment.empty()) out += "% " + comment + "\n";
  long nnz = 0;
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i) nnz += A(i, j) != 0.0;
  out += fmt::format("{} {} {}\n", A.rows(), A.cols(), nnz);
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      if (A(i, j) != 0.0) out += fmt::format("{} {} {:.17g}\n", i + 1, j + 1, A(i, j));
  return out;
}

std::string matrix_csv(const Eigen::MatrixXd& A, const std::vector<std::string>& column_labels,
                       const std::vector<std::string>& row_labels) {
  std::string out = "row";
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    out += "," + (j < static_cast<Eigen::Index>(column_labels.size()) ? column_labels[j] : fmt::format("c{}", j + 1));
  out += "\n";
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    const auto& rows = row_labels.empty() && A.rows() == A.cols() ? column_labels : row_labels;
    out += i < static_cast<Eigen::Index>(rows.size()) ? rows[i] : fmt::format("r{}", i + 1);
    for (Eigen::Index j = 0; j < A.cols(); ++j) out += fmt::format(",{:.17g}", A(i, j));
    out += "\n";
  }
  return out;
}

void write_matrix(OutputSink& out, const std::string& name, const Eigen::MatrixXd& A, const std::string& format,
                  const std::vector<std::string>& labels, const std::string& comment, const std::vector<std::string>& row_labels) {
  if (format == "csv")
    out.write_file(name + ".csv", matrix_csv(A, labels, row_labels));
  else
    out.write_file(name + ".mtx", matrix_market(A, comment));
}

namespace {
double inf_norm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }
}  // namespace

Linearised::Linearised(const rk::System& sys, const rk::SystemState& s0, bool numerical, double rel, double abs, double period)
    : sys_(sys), numerical_(numerical), rel_(rel), abs_(abs), s_(s0) {
  n_ = sys.size();
  const rk::linear::DenseJacobians J = jac(s_);
  keep_ = rk::linear::coordinate_priority(sys);
  const rk::linear::Condensation c(J.K, J.C, J.M, true, sys.dof_labels(), keep_);
  if (c.active()) {
    condensed_ = true;
    // Basis rate ~ 2 pi / period: h w = 5e-3 balances truncation (h w)^4 / 90 ~ 7e-12 and
    // round-off 5 eps / (h w)^2 ~ 2e-11 in N''.
    h_ = 5e-3 * period / (2 * std::numbers::pi);
    moving_ = !held_equilibrium(J, period);
    if (moving_) {
      setup_moving(c);
      return;
    }
    const auto cm = condensed(s0.time);
    for (int i : cm.condensation.independent()) zlabels_.push_back(sys.dof_labels()[i]);
    nz_ = static_cast<int>(zlabels_.size());
    second_ = rk::linear::second_order_dofs(cm.M);
    spdlog::debug("linearised system: {} algebraic DOFs condensed at each time, {} coordinates remain", c.algebraic_dofs().size(), nz_);
    return;
  }
  nz_ = n_;
  zlabels_ = sys.dof_labels();
  second_ = rk::linear::second_order_dofs(J.M);
  for (int i = 0, k = 0; i < n_; ++i) {
    if (k < static_cast<int>(second_.size()) && second_[k] == i)
      ++k;
    else
      first_.push_back(i);
  }
}
// Whether the base state is integrated (evaluate() moves it and state() is the base solution
// at the evaluated y and t): false only for a condensed model about a held equilibrium.

Eigen::VectorXd Linearised::initial(const rk::SystemState& s) const {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(states());
  if (condensed_ && !moving_) return y;  // the base state stays where it is; y holds nothing of it
  if (moving_) {
    for (int k = 0; k < nz_; ++k) y[k] = s.q[zdof_[k]];
    for (std::size_t k = 0; k < second_.size(); ++k) y[nz_ + k] = s.qd[zdof_[second_[k]]];
    return y;
  }
  y.head(n_) = s.q;
  for (std::size_t k = 0; k < second_.size(); ++k) y[n_ + k] = s.qd[second_[k]];
  return y;
}

Eigen::MatrixXd Linearised::expansion(double t) {
  if (!condensed_) return Eigen::MatrixXd::Identity(n_, n_);
  if (moving_) return last_.expansion();
  s_.time = t;
  const rk::linear::DenseJacobians J = jac(s_);
  return rk::linear::Condensation(J.K, J.C, J.M, true, sys_.dof_labels(), keep_, &partition_).expansion();
}

// The system state (q, q', q'') that the last evaluate() found at its y and t.

void Linearised::evaluate(const Eigen::VectorXd& y, double t, Eigen::VectorXd& rate, Eigen::MatrixXd& A) {
  if (condensed_ && !moving_) {
    const auto cm = condensed(t);
    A = rk::linear::state_space(cm.K, cm.C, cm.M, second_, zlabels_).A;
    rate = Eigen::VectorXd::Zero(states());
    return;
  }
  if (moving_) {
    evaluate_moving(y, t, rate, A);
    return;
  }
  s_.time = t;
  s_.q = y.head(n_);
  for (std::size_t k = 0; k < second_.size(); ++k) s_.qd[second_[k]] = y[n_ + k];
  rk::linear::StateSpace ss;
  for (int it = 0; it < 8; ++it) {
    Eigen::VectorXd R;
    rk::linear::DenseJacobians J = jac(s_, &R);
    ss = rk::linear::state_space(J.K, J.C, J.M, second_, sys_.dof_labels());
    // z correction: E dz = -R; the state-space B = [..] E^{-1} spreads it: dz from B R.
    const Eigen::VectorXd dy = ss.B * (-R);  // rows: q_1 rates (first-order DOFs) and v' (second)
    double change = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < second_.size(); ++k) {
      s_.qdd[second_[k]] += dy[n_ + k];
      change = std::max(change, std::abs(dy[n_ + k])), scale = std::max(scale, std::abs(s_.qdd[second_[k]]));
    }
    for (int i : first_) {
      s_.qd[i] += dy[i];
      change = std::max(change, std::abs(dy[i])), scale = std::max(scale, std::abs(s_.qd[i]));
    }
    if (!std::isfinite(change)) throw rk::SolverError(fmt::format("the base solution has non-finite accelerations at t = {} s", t));
    if (change <= 1e-10 * scale || change == 0.0) break;
  }
  rate.resize(states());
  for (std::size_t k = 0; k < second_.size(); ++k) rate[second_[k]] = y[n_ + k], rate[n_ + k] = s_.qdd[second_[k]];
  for (int i : first_) rate[i] = s_.qd[i];
  A = ss.A;
}

CondensedMatrices Linearised::condensed(double t) {
  auto at = [&](double time) {
    s_.time = time;
    return jac(s_);
  };
  return rk::linear::condense_in_time(at, t, h_, true, sys_.dof_labels(), keep_, partition_);
}

DenseJacobians Linearised::jac(const rk::SystemState& s, Eigen::VectorXd* R) const {
  if (numerical_) {
    if (R) sys_.residual(s, *R);
    return rk::linear::numerical_jacobians(sys_, s, rel_, abs_);
  }
  Eigen::VectorXd r;
  rk::SystemJacobians J;
  sys_.jacobians(s, r, J);
  if (R) *R = r;
  return {Eigen::MatrixXd(J.K), Eigen::MatrixXd(J.C), Eigen::MatrixXd(J.M)};
}

bool Linearised::held_equilibrium(const rk::linear::DenseJacobians& J, double period) const {
  if (s_.qd.cwiseAbs().maxCoeff() > 0.0 || s_.qdd.cwiseAbs().maxCoeff() > 0.0) return false;
  const double scale = (J.K.rows() ? J.K.cwiseAbs().rowwise().sum().maxCoeff() : 0.0) * std::max(s_.q.cwiseAbs().maxCoeff(), 1e-6);
  rk::SystemState s = s_;
  Eigen::VectorXd R;
  for (int k = 0; k < 8; ++k) {
    s.time = s_.time + period * k / 8.0;
    sys_.residual(s, R);
    if (R.size() && R.cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  }
  return true;
}

void Linearised::setup_moving(const rk::linear::Condensation& c) {
  partition_ = c.partition();
  d_ = c.dynamic_dofs(), s_dofs_ = c.algebraic_dofs();
  zdof_ = c.independent();
  nz_ = static_cast<int>(zdof_.size());
  for (int i : zdof_) zlabels_.push_back(sys_.dof_labels()[i]);
  std::vector<char> dependent(static_cast<std::size_t>(n_), 0);
  for (int k : partition_.dependent_N) dependent[d_[k]] = 1, pos_.push_back(d_[k]);
  pos_.insert(pos_.end(), s_dofs_.begin(), s_dofs_.end());
  const rk::linear::DenseJacobians J = jac(s_);
  mass_.assign(static_cast<std::size_t>(n_), 0);
  for (int i : d_) mass_[i] = J.M.row(i).cwiseAbs().maxCoeff() > 0.0 || J.M.col(i).cwiseAbs().maxCoeff() > 0.0;
  for (int i : d_)
    if (!mass_[i]) {
      bool in_rows = false;
      for (int r : s_dofs_) in_rows = in_rows || J.K(r, i) != 0.0;
      if (dependent[i] || in_rows)
        throw rk::SolverError(fmt::format("the first-order DOF {} (damping without mass) enters the algebraic equations; a moving base "
                                          "with condensed multipliers supports first-order DOFs only outside the constraints",
                                          sys_.dof_labels()[i]));
    }
  // Project the start: the dependent coordinates (and massless DOFs) from the independent ones.
  const rk::SystemState given = s_;
  solve_base(s_.time);
  double dq = 0.0, dv = 0.0, q = 1.0, v = 1.0;
  for (int i : d_) q = std::max(q, std::abs(given.q[i])), v = std::max(v, std::abs(given.qd[i]));
  for (int i : pos_)
    if (i < n_ && mass_[i] && dependent[i]) dv = std::max(dv, std::abs(s_.qd[i] - given.qd[i]));
  for (int k : partition_.dependent_N) dq = std::max(dq, std::abs(s_.q[d_[k]] - given.q[d_[k]]));
  // 1e-6 relative: far above the Newton tolerance a consistent start carries (static or
  // periodic analyses solve the constraints to round-off), far below a real violation.
  if (dq > 1e-6 * q || dv > 1e-6 * v)
    throw rk::Error(fmt::format(
        "the base state violates the constraints at t = {} s (projecting it onto them moves the dependent DOFs by {:.3g} in position and "
        "{:.3g} in rate): start from a consistent state (a static, transient or periodic analysis)",
        s_.time, dq, dv));
  const auto cm = linearise_base();
  second_ = rk::linear::second_order_dofs(cm.M);
  std::vector<char> is2(static_cast<std::size_t>(nz_), 0);
  for (int k : second_) is2[k] = 1;
  for (int k = 0; k < nz_; ++k)
    if (static_cast<bool>(is2[k]) != static_cast<bool>(mass_[zdof_[k]]))
      throw rk::SolverError(fmt::format("the coordinate {} is {} in the condensed equations but {} on its own: a moving base cannot "
                                        "integrate it",
                                        zlabels_[k], is2[k] ? "second-order" : "first-order", mass_[zdof_[k]] ? "has mass" : "massless"));
  spdlog::debug("linearised system: {} algebraic DOFs condensed along a moving base (coordinate partitioning), {} coordinates remain",
                s_dofs_.size(), nz_);
}

Eigen::VectorXd Linearised::rows_s(const Eigen::VectorXd& q, double t) const {
  rk::SystemState s = s_;
  s.q = q, s.time = t;
  Eigen::VectorXd R, out(static_cast<Eigen::Index>(s_dofs_.size()));
  sys_.residual(s, R);
  for (std::size_t k = 0; k < s_dofs_.size(); ++k) out[static_cast<Eigen::Index>(k)] = R[s_dofs_[k]];
  return out;
}

void Linearised::solve_base(double t) {
  s_.time = t;
  const Eigen::Index ns = static_cast<Eigen::Index>(s_dofs_.size()), np = static_cast<Eigen::Index>(pos_.size()),
                     nd = static_cast<Eigen::Index>(d_.size());
  auto gather = [](const Eigen::VectorXd& v, const std::vector<int>& idx) {
    Eigen::VectorXd out(static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) out[static_cast<Eigen::Index>(k)] = v[idx[k]];
    return out;
  };
  // Position level: R_s(q, t) = 0 for q on pos_ (chord Newton, Jacobian refreshed every 4).
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  rk::linear::DenseJacobians J;
  bool converged = false;
  for (int it = 0; it < 40 && !converged; ++it) {
    if (it % 4 == 0) {
      J = jac(s_);
      Eigen::MatrixXd Jp(ns, np);
      for (Eigen::Index a = 0; a < ns; ++a)
        for (Eigen::Index b = 0; b < np; ++b) Jp(a, b) = J.K(s_dofs_[a], pos_[b]);
      cod.compute(Jp);
    }
    const Eigen::VectorXd dx = cod.solve(-rows_s(s_.q, t));
    if (!dx.allFinite()) break;
    for (Eigen::Index b = 0; b < np; ++b) s_.q[pos_[b]] += dx[b];
    converged = inf_norm(dx) <= 1e-12 * std::max(inf_norm(gather(s_.q, pos_)), inf_norm(gather(s_.q, d_)));
  }
  if (!converged)
    throw rk::SolverError(fmt::format("the constraints of the base solution cannot be satisfied at t = {} s (the position-level Newton "
                                      "iteration for the dependent DOFs did not converge)",
                                      t));
  J = jac(s_);  // K_s at the solved positions (rows s depend on q and t only)
  Eigen::MatrixXd Ks(ns, n_), Jp(ns, np);
  for (Eigen::Index a = 0; a < ns; ++a) {
    Ks.row(a) = J.K.row(s_dofs_[a]);
    for (Eigen::Index b = 0; b < np; ++b) Jp(a, b) = J.K(s_dofs_[a], pos_[b]);
  }
  cod.compute(Jp);
  const double h = h_;
  // Velocity level: K_s q' + dR_s/dt = 0 for q' on pos_.
  {
    const Eigen::VectorXd Rt = (8.0 * (rows_s(s_.q, t + h) - rows_s(s_.q, t - h)) - (rows_s(s_.q, t + 2 * h) - rows_s(s_.q, t - 2 * h))) / (12 * h);
    Eigen::VectorXd known = s_.qd;
    for (int i : pos_) known[i] = 0.0;
    const Eigen::VectorXd v = cod.solve(-(Rt + Ks * known));
    for (Eigen::Index b = 0; b < np; ++b) s_.qd[pos_[b]] = v[b];
  }
  // gamma = d2/dtau2 R_s(q + tau q', t + tau) at tau = 0.
  const Eigen::VectorXd R0 = rows_s(s_.q, t);
  const Eigen::VectorXd gamma = (-rows_s(s_.q + 2 * h * s_.qd, t + 2 * h) + 16.0 * rows_s(s_.q + h * s_.qd, t + h) - 30.0 * R0 +
                                 16.0 * rows_s(s_.q - h * s_.qd, t - h) - rows_s(s_.q - 2 * h * s_.qd, t - 2 * h)) /
                                (12 * h * h);
  // Acceleration level with the dynamic rows: unknowns [q'' (q' first-order) on d; q''_s; dq_s],
  // rows [R_d; K_s q'' + gamma; K_ss dq_s = 0] (dq_s: the multipliers, in null(K_ss)).
  // Chord Newton: one step for residuals linear in q'' and the multipliers (the element
  // convention), the factorisation refreshed every third iteration otherwise.
  Eigen::VectorXd R;
  sys_.residual(s_, R);
  const Eigen::Index m = nd + 2 * ns;
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> dyn;
  for (int it = 0; it < 12; ++it) {
    if (it > 0 && it % 3 == 0) J = jac(s_, &R);
    else if (it > 0) sys_.residual(s_, R);
    if (it % 3 == 0) {
      Eigen::MatrixXd B = Eigen::MatrixXd::Zero(m, m);
      for (Eigen::Index a = 0; a < nd; ++a) {
        const int r = d_[a];
        for (Eigen::Index b = 0; b < nd; ++b) B(a, b) = mass_[d_[b]] ? J.M(r, d_[b]) : J.C(r, d_[b]);
        for (Eigen::Index k = 0; k < ns; ++k) B(a, nd + ns + k) = J.K(r, s_dofs_[k]);
      }
      for (Eigen::Index a = 0; a < ns; ++a) {
        const int r = s_dofs_[a];
        for (Eigen::Index b = 0; b < nd; ++b)
          if (mass_[d_[b]]) B(nd + a, b) = J.K(r, d_[b]);
        for (Eigen::Index k = 0; k < ns; ++k) B(nd + a, nd + k) = B(nd + ns + a, nd + ns + k) = J.K(r, s_dofs_[k]);
      }
      dyn.compute(B);
    }
    Eigen::VectorXd rhs(m);
    for (Eigen::Index a = 0; a < nd; ++a) rhs[a] = -R[d_[a]];
    for (Eigen::Index a = 0; a < ns; ++a) {
      double acc = gamma[a];
      for (Eigen::Index b = 0; b < nd; ++b)
        if (mass_[d_[b]]) acc += Ks(a, d_[b]) * s_.qdd[d_[b]];
      for (Eigen::Index k = 0; k < ns; ++k) acc += Ks(a, s_dofs_[k]) * s_.qdd[s_dofs_[k]];
      rhs[nd + a] = -acc;
      rhs[nd + ns + a] = 0.0;
    }
    const Eigen::VectorXd u = dyn.solve(rhs);
    if (!u.allFinite()) throw rk::SolverError(fmt::format("the base solution has non-finite accelerations at t = {} s", t));
    double change = 0.0, scale = 0.0, dl = 0.0, lscale = 0.0;
    for (Eigen::Index b = 0; b < nd; ++b) {
      double& x = mass_[d_[b]] ? s_.qdd[d_[b]] : s_.qd[d_[b]];
      x += u[b];
      change = std::max(change, std::abs(u[b])), scale = std::max(scale, std::abs(x));
    }
    for (Eigen::Index k = 0; k < ns; ++k) {
      s_.qdd[s_dofs_[k]] += u[nd + k];
      s_.q[s_dofs_[k]] += u[nd + ns + k];
      dl = std::max(dl, std::abs(u[nd + ns + k])), lscale = std::max(lscale, std::abs(s_.q[s_dofs_[k]]));
    }
    if ((change <= 1e-10 * scale || change == 0.0) && (dl <= 1e-10 * lscale || dl == 0.0)) return;
  }
  spdlog::debug("linearised system: the accelerations of the base solution at t = {} s stopped at 12 chord iterations", t);
}

CondensedMatrices Linearised::linearise_base() {
  const rk::SystemState base = s_;
  auto at = [&](double time) {
    const double tau = time - base.time;
    rk::SystemState s = base;
    s.time = time;
    s.q = base.q + tau * base.qd + 0.5 * tau * tau * base.qdd;
    s.qd = base.qd + tau * base.qdd;
    return jac(s);
  };
  if (pos_.size() == s_dofs_.size() && partition_.dependent_W.empty()) {
    // No dependent coordinates (massless nodes only: static condensation, N = W = I).
    const rk::linear::DenseJacobians J = at(base.time);
    rk::linear::CondensedMatrices cm{rk::linear::Condensation(J.K, J.C, J.M, true, sys_.dof_labels(), keep_, &partition_), {}, {}, {}};
    cm.K = cm.condensation.reduce_K(), cm.C = cm.condensation.reduce_C(), cm.M = cm.condensation.reduce_M();
    last_ = cm.condensation;
    return cm;
  }
  auto cm = rk::linear::condense_in_time(at, base.time, h_, true, sys_.dof_labels(), keep_, partition_);
  last_ = cm.condensation;
  return cm;
}

void Linearised::evaluate_moving(const Eigen::VectorXd& y, double t, Eigen::VectorXd& rate, Eigen::MatrixXd& A) {
  for (int k = 0; k < nz_; ++k) s_.q[zdof_[k]] = y[k];
  for (std::size_t k = 0; k < second_.size(); ++k) s_.qd[zdof_[second_[k]]] = y[nz_ + k];
  solve_base(t);
  const auto cm = linearise_base();
  A = rk::linear::state_space(cm.K, cm.C, cm.M, second_, zlabels_).A;
  rate.resize(states());
  std::vector<char> is2(static_cast<std::size_t>(nz_), 0);
  for (int k : second_) is2[k] = 1;
  for (int k = 0; k < nz_; ++k)
    if (!is2[k]) rate[k] = s_.qd[zdof_[k]];
  for (std::size_t k = 0; k < second_.size(); ++k) rate[second_[k]] = y[nz_ + k], rate[nz_ + k] = s_.qdd[zdof_[second_[k]]];
}

}  // namespace rk::linear

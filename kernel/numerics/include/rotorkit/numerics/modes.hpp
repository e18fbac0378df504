#pragma once
// Linearised systems for analysis plugins (eigen, Floquet, reduction, linear transient, MBC):
//   - the first-order (state-space) form of  M q'' + C q' + K q = f,
//   - the exact condensation of algebraic DOFs (multipliers, massless nodes), also along a
//     base solution whose constraints turn with time (Linearised),
//   - the modes tables every modal analysis writes: <prefix>modes.csv
//       mode, label, sigma_per_s, omega_rad_per_s, freq_hz, damping_ratio
//     and <prefix>mode_shapes.csv  mode, node, dof, real, imag  (shapes normalised so that the
//     dominant entry is 1; the label is the dominant DOF unless the analysis gives one),
//   - matrices written as Matrix Market or CSV text.
// Part of rotorkit::numerics (kernel/numerics/src/modes.cpp): a plugin that uses it links that
// library (rotorkit_add_plugin(... LIBRARIES rotorkit::numerics)); it uses only sdk interfaces.
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "rotorkit/analysis.hpp"
#include "rotorkit/error.hpp"
#include "rotorkit/system.hpp"

namespace rk::linear {

using cd = std::complex<double>;

// State-space form y' = A y + B f of M q'' + C q' + K q = f on the independent DOFs.
// Second-order DOFs are those with a non-zero row or column of M; the others are first-order
// states (aerodynamic, inflow, damper states: C q' + K q = f on their rows). The state is
//     y = [ q (all n DOFs) ; v (rates of the second-order DOFs, in `second` order) ].
// Rows of first-order DOFs must have no M entries (the element convention); a DOF with neither
// mass nor damping (an algebraic DOF) is an error: condense it out first (reduction, Guyan).
struct StateSpace {
  std::vector<int> second;  // DOF index of each rate state v_k
  std::vector<int> first;   // first-order DOFs
  Eigen::MatrixXd A, B;     // (n + n2) x (n + n2), (n + n2) x n
  int n = 0;
  int size() const { return static_cast<int>(A.rows()); }
  // Label of state k ("tip.uz" or "tip.uz.rate").
  std::string label(const std::vector<std::string>& dof_labels, int k) const {
    return k < n ? dof_labels[k] : dof_labels[second[k - n]] + ".rate";
  }
};

// Which DOFs are second-order (the split stays the same along a periodic solution when it is
// taken from the structural mass pattern of one evaluation).
std::vector<int> second_order_dofs(const Eigen::MatrixXd& M);

// Build A and B with a given second-order set (labels for the error message).
StateSpace state_space(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& M, const std::vector<int>& second,
                       const std::vector<std::string>& labels);
StateSpace state_space(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& M,
                       const std::vector<std::string>& labels);

// Dense K, C, M (from the system's sparse Jacobians or from central differences).
struct DenseJacobians {
  Eigen::MatrixXd K, C, M;
};

// Exact elimination of the algebraic DOFs s (zero rows and columns of M and, when damped, of C:
// Lagrange multipliers of constraint elements such as rotating_nonrotating, massless nodes) from
// M x'' + C x' + K x = f, split as x = (x_d, x_s):
//   rows d: M_dd x_d'' + C_dd x_d' + K_dd x_d + K_ds x_s = f_d,     rows s: K_sd x_d + K_ss x_s = 0.
// With the SVD K_ss = U S V^T split by rank r (S1 > 0), x_s = V1 a + V2 b:
//   a = E x_d, E = -S1^-1 U1^T K_sd          (massless DOFs with stiffness: static condensation)
//   G x_d = 0, G = U2^T K_sd                  (constraints the multipliers b impose on x_d)
// and the multipliers b enter rows d through H = K_ds V2. With N a basis of null(G) (x_d = N z)
// and W a basis of null(H^T) (the left factor that removes b), the reduced equations are
//   W^T M_dd N z'' + W^T C_dd N z' + W^T K' N z = W^T f_d,   K' = K_dd + K_ds V1 E,
// of the same finite eigenvalues and none of the multipliers' infinite ones. W = N when the
// multiplier coupling is symmetric (K_sd = K_ds^T, K_ss = K_ss^T), so a symmetric problem stays
// symmetric.
// The bases are partitioned (generalized coordinate partitioning, Wehage & Haug, J. Mech. Des.
// 104, 1982): the reduced coordinates z are the x_d of the independent DOFs I, and the dependent
// ones D follow, x_D = -G_D^+ G_I x_I. A basis so defined is a smooth function of the constraint
// (it depends on null(G) only, not on the SVD's choice of U2), which is what a constraint that
// turns with time (a rotor hub coupled to a non-rotating mast) needs: keep the partition of one
// time (partition()) and pass it back at the others. D is chosen greedily among the columns of
// G, lowest `keep` priority first (then larger column, then lower index).
// Rank decisions: K_ss against 1e-10 of the largest |K| entry (an algebraic DOF with stiffness
// 1e-10 of the model's is not a stiffness but round-off); G and H against 1e-10 of their own
// largest singular value (constraint rows have their own scale).
class Condensation {
 public:
  struct Partition {
    std::vector<int> dependent_N, dependent_W;  // positions in the dynamic set
    bool valid = false;
  };

  Condensation() = default;
  // keep: per DOF, a priority to stay an independent coordinate (empty: all equal).
  Condensation(const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& M, bool with_damping,
               const std::vector<std::string>& labels, const std::vector<int>& keep = {}, const Partition* partition = nullptr);

  bool active() const { return !s_.empty(); }
  // The partition of the bases, to build the same coordinates at another time.
  const Partition& partition() const { return partition_; }
  // DOFs that carry inertia or damping (mode shapes are normalised and labelled on these).
  const std::vector<int>& dynamic_dofs() const { return d_; }
  const std::vector<int>& algebraic_dofs() const { return s_; }
  // The DOF of each reduced coordinate z_k (x_d = N z, z = x on these DOFs).
  const std::vector<int>& independent() const { return independent_; }
  const Eigen::MatrixXd& basis() const { return N_; }
  Eigen::MatrixXd reduce_K() const { return W_.transpose() * Kp_ * N_; }
  Eigen::MatrixXd reduce_C() const { return W_.transpose() * Cdd_ * N_; }
  Eigen::MatrixXd reduce_M() const { return W_.transpose() * Mdd_ * N_; }
  // The reduced matrices when the basis moves, x_d = N(t) z (Nd = N', Ndd = N''):
  //   M_r = W^T M N,  C_r = W^T (C N + 2 M N'),  K_r = W^T (K' N + C N' + M N'').
  void reduce(const Eigen::MatrixXd& Nd, const Eigen::MatrixXd& Ndd, Eigen::MatrixXd& K, Eigen::MatrixXd& C, Eigen::MatrixXd& M) const;
  // q on all DOFs from z (multipliers set to zero: they are reactions, not motion).
  Eigen::MatrixXd expansion() const;

  // The full shape from reduced coordinates z at eigenvalue lambda of a constant basis
  // (undamped: lambda = i omega, C = 0); the multipliers b = -H^+ P(lambda) x_d.
  Eigen::VectorXcd expand(const Eigen::VectorXcd& z, cd lambda, bool with_damping) const;

  // Basis of null(A) partitioned on A's columns: x_D = -A_D^+ A_I x_I, rows I the identity. When
  // `choose`, D (positions, increasing) is picked greedily; otherwise the given D is used.
  static Eigen::MatrixXd partitioned_null_space(const Eigen::MatrixXd& A, const std::vector<int>& priority, std::vector<int>& D,
                                                bool choose);

 private:
  static Eigen::MatrixXd block(const Eigen::MatrixXd& A, const std::vector<int>& rows, const std::vector<int>& cols);


  Eigen::Index n_ = 0;
  std::vector<int> d_, s_, independent_;
  bool symmetric_ = true;
  Partition partition_;
  Eigen::MatrixXd Mdd_, Cdd_, Kp_, E_, V1_, V2_, H_, N_, W_;
};

// Priority of each independent DOF to stay a reduced coordinate of a Condensation: blade DOFs
// (2), DOFs of nodes in the global (non-rotating) frame (1), the rest (0). So a rotor hub coupled
// to a mast by multipliers is eliminated in favour of the mast, and the blade DOFs stay what the
// multiblade transform works on.
std::vector<int> coordinate_priority(const System& sys);


// The condensed matrices at time t of a system whose constraints may turn with time: x_d = N(t) z
// with the partition fixed (taken from the first call when `partition` is not valid yet), N' and
// N'' by fourth-order central differences of N at t +- h, t +- 2h (truncation O((h w)^4), w the
// basis' rate of change; round-off ~ 5 eps / (h w)^2 relative to N''). jacobians(t) returns the
// DenseJacobians at time t. Without algebraic DOFs this is one evaluation and the plain matrices.
struct CondensedMatrices {
  Condensation condensation;
  Eigen::MatrixXd K, C, M;
};

template <class JacobiansAt>
CondensedMatrices condense_in_time(JacobiansAt&& jacobians, double t, double h, bool with_damping, const std::vector<std::string>& labels,
                                   const std::vector<int>& keep, Condensation::Partition& partition) {
  const DenseJacobians J0 = jacobians(t);
  CondensedMatrices out{Condensation(J0.K, J0.C, J0.M, with_damping, labels, keep, partition.valid ? &partition : nullptr), {}, {}, {}};
  if (!partition.valid) partition = out.condensation.partition();
  const Condensation& c0 = out.condensation;
  if (!c0.active()) {
    out.K = c0.reduce_K(), out.C = c0.reduce_C(), out.M = c0.reduce_M();
    return out;
  }
  Eigen::MatrixXd Ns[4];
  const double steps[4] = {-2 * h, -h, h, 2 * h};
  for (int k = 0; k < 4; ++k) {
    const DenseJacobians J = jacobians(t + steps[k]);
    const Condensation c(J.K, J.C, J.M, with_damping, labels, keep, &partition);
    if (c.basis().rows() != c0.basis().rows() || c.basis().cols() != c0.basis().cols())
      throw SolverError("the number of algebraic DOFs or constraints of the model changes with time");
    Ns[k] = c.basis();
  }
  const Eigen::MatrixXd& N = c0.basis();
  const Eigen::MatrixXd Nd = (8.0 * (Ns[2] - Ns[1]) - (Ns[3] - Ns[0])) / (12.0 * h);
  const Eigen::MatrixXd Ndd = (-Ns[3] + 16.0 * Ns[2] - 30.0 * N + 16.0 * Ns[1] - Ns[0]) / (12.0 * h * h);
  c0.reduce(Nd, Ndd, out.K, out.C, out.M);
  return out;
}

// One mode: eigenvalue lambda = sigma + i omega, shape on the independent DOFs, optional label.
struct Mode {
  cd lambda;
  Eigen::VectorXcd shape;
  std::string label;  // empty: the dominant DOF's label
};

void normalise(Eigen::VectorXcd& v);

// Index of the largest entry of a shape (the dominant DOF).
int dominant(const Eigen::VectorXcd& v);

// The modes table (dominant-DOF labels from `labels` unless the mode carries one).
Table modes_table(const std::string& prefix, const std::vector<Mode>& modes, const std::vector<std::string>& labels);

// Mode shapes on the model's nodes (shapes on the independent DOFs, expanded by the system).
Table mode_shapes_table(const std::string& prefix, const std::vector<Mode>& modes, const System& sys);

// Mode shapes on named coordinates that are not node DOFs (multiblade coordinates, modal
// coordinates): node = `group`, dof = the coordinate's name.
Table coordinate_shapes_table(const std::string& prefix, const std::vector<Mode>& modes, const std::string& group,
                              const std::vector<std::string>& names);

// Sort by frequency (then magnitude), the order of every modes table.
void sort_modes(std::vector<Mode>& modes);

// Eigenvalues of a real state matrix as modes (one of each conjugate pair: omega >= 0), the
// shape being the displacement part (first `n` states) of the eigenvector.
std::vector<Mode> state_space_modes(const Eigen::MatrixXd& A, int n);

// dR/dq, dR/dq', dR/dq'' by central differences of the full residual, DOF by DOF, with the step
// h_j = relative |x_j| + absolute for each variable x_j (q_j, q'_j or q''_j): truncation error
// O(h^2), round-off O(eps |R| / h).
DenseJacobians numerical_jacobians(const System& sys, const SystemState& s0, double relative, double absolute);

// Matrices as text: Matrix Market coordinate format (1-based, every non-zero) or dense CSV.
std::string matrix_market(const Eigen::MatrixXd& A, const std::string& comment = {});

// Rows are labelled by `row_labels`, or by the column labels when A is square and none are given.
std::string matrix_csv(const Eigen::MatrixXd& A, const std::vector<std::string>& column_labels,
                       const std::vector<std::string>& row_labels = {});

// Write one matrix as NAME.mtx or NAME.csv (format "matrix_market" or "csv").
void write_matrix(OutputSink& out, const std::string& name, const Eigen::MatrixXd& A, const std::string& format,
                  const std::vector<std::string>& labels, const std::string& comment = {}, const std::vector<std::string>& row_labels = {});


// The linearised system along the base solution: rate of the base state and A(t) there.
// Algebraic DOFs (Lagrange multipliers of constraint elements, massless nodes without damping)
// are condensed at each time with rk::linear::Condensation: x_d = N(t) z on the partitioned
// basis, whose time derivatives enter the reduced damping and stiffness (condense_in_time), so a
// constraint that turns with the rotor (rotating_nonrotating) is exact. The state is then
// y = [z ; rates of z's second-order coordinates], z the independent coordinates of the
// partition (Wehage & Haug, J. Mech. Des. 104, 1982).
//  - Equilibrium base (q' = q'' = 0 and R = 0 at eight times of the period, e.g. a static
//    analysis's state): the state is held; its Jacobians are taken at each time and y stays 0.
//  - Moving base: y is integrated (coordinate partitioning). At each evaluation, from z, z' and t:
//    position level, the algebraic rows R_s(q, t) = 0 (constraints and massless nodes' balance)
//    by Newton for the dependent coordinates and the massless DOFs (minimum-norm steps, which
//    leave the multipliers alone); velocity level, K_s q' = -dR_s/dt (at fixed q); acceleration
//    level K_s q'' = -gamma, gamma = d2/dtau2 R_s(q + tau q', t + tau) (the velocity-squared and
//    explicit-time terms), solved with the dynamic rows R_d = 0 for q'' (q' of first-order DOFs)
//    and the multipliers. dR_s/dt and gamma are fourth-order central differences (step h below).
//    Every stage satisfies the constraints at all three levels: no drift. The Jacobians are then
//    taken at that full state, and N', N'' along the base curve q + tau q' + tau^2/2 q'' (which
//    has the base solution's first two derivatives, all that N' and N'' depend on).
//    A(t) is then the exact variational matrix of the partitioned ODE (its Jacobian in y).
// Used by floquet (the transition matrix along the base solution) and linearize (along = "period"
// with base = "integrated": the base solution's states at each azimuth step).
class Linearised {
 public:
  Linearised(const rk::System& sys, const rk::SystemState& s0, bool numerical, double rel, double abs, double period);
  bool condensed() const { return condensed_; }
  // Whether the base state is integrated (evaluate() moves it and state() is the base solution
  // at the evaluated y and t): false only for a condensed model about a held equilibrium.
  bool integrated() const { return !condensed_ || moving_; }
  int coordinates() const { return nz_; }
  int states() const { return nz_ + static_cast<int>(second_.size()); }
  const std::vector<int>& second() const { return second_; }
  const std::vector<std::string>& coordinate_labels() const { return zlabels_; }

  Eigen::VectorXd initial(const rk::SystemState& s) const;

  // The independent DOFs from the coordinates at time t (the identity without condensation).
  // Moving condensed base: at the base state of the last evaluate() (t is not used).
  Eigen::MatrixXd expansion(double t);

  // The system state (q, q', q'') that the last evaluate() found at its y and t.
  const rk::SystemState& state() const { return s_; }

  // y0' and A at (y0, t). The unknown accelerations and first-order rates z = [q''_2; q'_1]
  // solve R = 0 by Newton (one step for residuals linear in them, as the element convention
  // R = M q'' + C q' + ... makes the accelerations).
  void evaluate(const Eigen::VectorXd& y, double t, Eigen::VectorXd& rate, Eigen::MatrixXd& A);

 private:
  rk::linear::CondensedMatrices condensed(double t);
  rk::linear::DenseJacobians jac(const rk::SystemState& s, Eigen::VectorXd* R = nullptr) const;
  // A held equilibrium: at rest, and R = 0 (to 1e-9 of the force scale |K| max(|q|, 1e-6)) at
  // eight times of the period. Otherwise the base moves (or is forced to move) and is integrated.
  bool held_equilibrium(const rk::linear::DenseJacobians& J, double period) const;
  // The moving condensed base: the partition and coordinates from the start, the start projected
  // onto the constraints (a start that violates them is refused), its accelerations solved.
  void setup_moving(const rk::linear::Condensation& c);
  // Rows s of the residual at (q, t), the rest of the state as in s_.
  Eigen::VectorXd rows_s(const Eigen::VectorXd& q, double t) const;
  // The base state at t from the independent coordinates and rates in s_ (Wehage-Haug).
  void solve_base(double t);
  // The condensed matrices at the base state s_ (N', N'' along q + tau q' + tau^2/2 q'').
  rk::linear::CondensedMatrices linearise_base();
  void evaluate_moving(const Eigen::VectorXd& y, double t, Eigen::VectorXd& rate, Eigen::MatrixXd& A);


  const rk::System& sys_;
  bool numerical_;
  double rel_, abs_;
  rk::SystemState s_;
  int n_ = 0, nz_ = 0;
  std::vector<int> second_, first_;
  bool condensed_ = false, moving_ = false;
  double h_ = 0.0;
  std::vector<int> keep_;
  std::vector<std::string> zlabels_;
  rk::linear::Condensation::Partition partition_;
  // Moving condensed base: dynamic and algebraic DOFs, the DOF of each coordinate z_k, the
  // position-level unknowns (dependent coordinates, then the algebraic DOFs), which d DOFs have
  // mass, the condensation at the last evaluation.
  std::vector<int> d_, s_dofs_, zdof_, pos_;
  std::vector<char> mass_;
  rk::linear::Condensation last_;
};

}  // namespace rk::linear

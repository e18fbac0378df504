#pragma once
// One-step implicit integrator for the assembled residual R(t, q, q', q'') = 0 (see transient.cpp
// for the scheme). Shared by the "transient" and "periodic" analyses of this plugin.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <rotorkit/linear_solver.hpp>
#include <rotorkit/params.hpp>
#include <rotorkit/system.hpp>

namespace rk_time {

// Generalized-alpha family in the Chung-Hulbert form: the residual is evaluated at
// q_{n+1-af}, q'_{n+1-af}, q''_{n+1-am}, t_{n+1-af}. am = 0 is HHT-alpha (af = alpha), am = af = 0
// is Newmark.
struct Scheme {
  double alpha_m = 0.0, alpha_f = 0.0, beta = 0.25, gamma = 0.5;
  // First-order DOFs (no mass: aerodynamic and inflow states, massless damped nodes):
  // q1 = q0 + h ((1 - gamma1) q'0 + gamma1 q'1), their rate taken at (1 - alpha_m1) q'1 + alpha_m1 q'0
  // (the first-order generalized-alpha of Jansen, Whiting & Hulbert 2000). gamma1 = 1/(1 + rho_inf)
  // damps their rate's mode at infinity to -rho_inf (the trapezoidal rule's -1 never decays: a
  // massless node held by a joint's multipliers would carry a spurious rate forever);
  // alpha_m1 = 1/2 + alpha_f - gamma1 keeps second order. rho_inf = 1 (and newmark): the trapezoidal rule.
  double gamma1 = 0.5, alpha_m1 = 0.0;
  std::string name;
};

struct NewtonSettings {
  bool modified = false;       // modified Newton: keep the iteration matrix until convergence slows
  double refresh_ratio = 0.5;  // modified: refresh when |R_k| / |R_{k-1}| exceeds this
  int max_iterations = 20;
  double tolerance = 1e-8;            // |R| <= tol * force scale
  double increment_tolerance = 1e-8;  // |dq| <= tol * displacement scale
  int max_retries = 4;                // step halvings allowed for a step that fails
};

struct Stats {
  long steps = 0, substeps = 0, retries = 0, newton_iterations = 0, jacobian_evaluations = 0, residual_evaluations = 0,
       factorizations = 0, factorizations_skipped = 0;
};

// The parameters shared by both analyses (scheme, Newton, initial state), declared once.
rk::ParamList scheme_params();
Scheme scheme_from(const rk::Params& p);
NewtonSettings newton_from(const rk::Params& p);

class Integrator {
 public:
  Integrator(const rk::System& sys, Scheme scheme, NewtonSettings newton);

  // Starts from s; when consistent, solves the equation at t0 for the accelerations (and the
  // rates of first-order states) first.
  void start(const rk::SystemState& s, bool consistent);
  // Advances by h, halving on failure up to max_retries times; throws rk::SolverError naming
  // the time, the DOF with the largest residual and its elements when it cannot.
  void advance(double h);

  // The time after step n of size h from the origin t0 is t0 + n h, not a running sum of h
  // (which drifts by ~n eps t); a step of another size starts a new origin at the current time.
  struct Clock {
    double t0 = 0.0, h = 0.0;
    long n = 0;
  };
  const Clock& clock() const { return clock_; }
  // After start() from a saved state: continue its clock (ignored unless it gives the state's time).
  void restore_clock(const Clock& c);

  const rk::SystemState& state() const { return x_; }
  const Stats& stats() const { return stats_; }
  const std::vector<char>& first_order() const { return first_order_; }
  // Modified Newton keeps an iteration matrix across steps; a restart re-forms it where it was
  // formed (the evaluation point and the step), so that the restarted run repeats bit for bit.
  bool has_kept_matrix() const { return newton_modified() && have_matrix_; }
  const rk::SystemState& matrix_point() const { return jac_at_; }
  double matrix_step() const { return h_matrix_; }
  void restore_matrix(const rk::SystemState& at, double h);

 private:
  bool newton_modified() const { return nw_.modified; }
  bool try_step(double h, double t1);
  void classify_algebraic(const rk::SystemJacobians& J);
  void build_matrix(const rk::SystemJacobians& J, double h);
  bool factorize();
  [[noreturn]] void fail(double h) const;
  void mid_state(const Eigen::VectorXd& q1, double h);

  const rk::System& sys_;
  Scheme sc_;
  NewtonSettings nw_;
  double length_floor_;  // the model's smallest DOF length: the round-off scale of q near zero
  rk::SystemState x_, mid_, trial_, jac_at_;  // accepted state at t_n, the evaluation point, the trial state at t_{n+1}
  std::vector<char> first_order_;   // DOF has neither mass row nor mass column: q' integrated by the trapezoidal rule
  // First-order DOF with no damping row or column either (a Lagrange multiplier, an algebraic
  // state): no equation reads its rates, so q' is the backward difference and q'' is 0 (the
  // trapezoidal rule would let q' drift by a constant per period and q'' grow without bound).
  // Classified at every iteration matrix, so a DOF whose damping appears later is integrated.
  std::vector<char> algebraic_;
  Eigen::VectorXd cv_, ca_;          // d q'_mid / d q_{n+1}, d q''_mid / d q_{n+1} per DOF
  rk::SparseMatrix S_, S_factored_;
  double h_matrix_ = -1.0;  // step the current factorization was formed for
  bool have_matrix_ = false;
  rk::SparseLU lu_;
  rk::SystemJacobians J_;
  Eigen::VectorXd R_;
  Stats stats_;
  Clock clock_;
  double t_next_ = 0.0;  // time at the end of the step being tried
  // Where the last failed attempt stopped (for the message).
  Eigen::VectorXd fail_R_;
  double fail_t_ = 0.0;
  std::string fail_why_;
};

// Independent DOF indices of "node.dof" labels (all when empty); throws rk::Error naming an unknown one.
std::vector<int> channels(const rk::System& sys, const std::vector<std::string>& labels);
// Apply set_dofs / set_q / set_qd overrides.
void apply_overrides(const rk::System& sys, const rk::Params& p, rk::SystemState& s);

// State files (restart): one row per DOF with q, q', q'' as hexadecimal floating point (exact).
// With a kept modified-Newton matrix, three more columns hold its evaluation point.
std::string state_file(const rk::System& sys, const Integrator& integ);
struct SavedState {
  rk::SystemState state;
  bool has_matrix = false;
  bool has_clock = false;
  Integrator::Clock clock;
  rk::SystemState matrix_point;
  double matrix_step = 0.0;
};
SavedState read_state_file(const rk::System& sys, const std::string& path);

}  // namespace rk_time

// The one-step scheme (see README.md for the derivation and references).
//
// Second-order DOFs (Newmark relations, Newton unknown q_{n+1}):
//   q''_{n+1} = (q_{n+1} - q_n - h q'_n - h^2 (1/2 - beta) q''_n) / (beta h^2)
//   q'_{n+1}  = q'_n + h ((1 - gamma) q''_n + gamma q''_{n+1})
// First-order DOFs (no mass row or column: aerodynamic, inflow, damper states) by the trapezoidal
// rule q_{n+1} = q_n + h/2 (q'_n + q'_{n+1}), second-order accurate and A-stable.
// The residual is evaluated at the generalized-alpha point (Chung & Hulbert 1993):
//   R(t_{n+1-af}, q_{n+1-af}, q'_{n+1-af}, q''_{n+1-am}) = 0,  x_{n+1-a} = (1 - a) x_{n+1} + a x_n,
// which for am = 0 is the HHT-alpha method (Hilber, Hughes & Taylor 1977; alpha = af = -alpha_HHT)
// and for am = af = 0 Newmark's method.
#include "integrator.hpp"
#include "periodic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <rotorkit/error.hpp>
#include <rotorkit/registry.hpp>

namespace rk_time {

namespace {
double inf_norm(const Eigen::VectorXd& v) { return v.size() ? v.lpNorm<Eigen::Infinity>() : 0.0; }
}  // namespace

rk::ParamList scheme_params() {
  return {
      rk::text("method", "newmark: Newmark-beta with beta and gamma; hht: Hilber-Hughes-Taylor alpha; generalized_alpha: Chung-Hulbert")
          .one_of({"newmark", "hht", "generalized_alpha"})
          .def(std::string("hht")),
      rk::real("rho_infinity", "1", "spectral radius at infinite step (hht: 0.5 to 1; generalized_alpha: 0 to 1); 1 = no numerical damping")
          .min(0.0)
          .max(1.0)
          .def(1.0),
      rk::real("alpha", "1", "HHT alpha in [0, 1/3] (Hilber's -alpha); when given it replaces rho_infinity").min(0.0).max(1.0 / 3.0).def(0.0),
      rk::real("beta", "1", "Newmark beta (method newmark); 0.25 with gamma 0.5 is the average-acceleration rule").positive().max(1.0).def(0.25),
      rk::real("gamma", "1", "Newmark gamma (method newmark); above 0.5 adds numerical damping").min(0.5).max(1.5).def(0.5),
      rk::text("newton", "full: new iteration matrix every iteration; modified: keep it until convergence slows")
          .one_of({"full", "modified"})
          .def(std::string("full")),
      rk::real("refresh_ratio", "1", "modified Newton: refresh the matrix when |R| falls by less than this factor in an iteration").above(0.0).below(1.0).def(0.5),
      rk::integer("max_iterations", "1", "Newton corrections allowed per step").min(1).def(20L),
      rk::real("tolerance", "1", "residual test: |R| <= tolerance * force scale (inertial, damping, elastic and applied forces)").positive().def(1e-8),
      rk::real("increment_tolerance", "1", "increment test: |dq| <= increment_tolerance * max(|q|, |q_{n+1} - q_n|)").positive().def(1e-8),
      rk::integer("max_retries", "1", "step halvings allowed for a step whose Newton iterations fail").min(0).max(30).def(4L),
      rk::texts("set_dofs", "DOFs (\"node.dof\") whose initial values set_q and set_qd replace").def(std::vector<std::string>{}),
      rk::reals("set_q", "m or rad", "initial displacements of set_dofs").def(std::vector<double>{}),
      rk::reals("set_qd", "m/s or rad/s", "initial rates of set_dofs (empty: unchanged)").def(std::vector<double>{}),
      rk::file_path("initial_state", "state file (final_state.csv of an earlier run) to restart from; \"\": the pipeline state").def(std::string("")),
      rk::text("initial_acceleration", "equilibrium: solve the equations at t0 for q'' (and first-order rates); given: take them from the state")
          .one_of({"equilibrium", "given"})
          .def(std::string("equilibrium")),
      rk::texts("outputs", "DOFs (\"node.dof\") written as time histories; empty: all").def(std::vector<std::string>{}),
      rk::flag("rates", "also write the rate and acceleration of each output DOF").def(false),
      rk::flag("plots", "write an SVG plot per output DOF").def(true),
  };
}

Scheme scheme_from(const rk::Params& p) {
  Scheme s;
  s.name = p.text("method");
  const double rho = p.real("rho_infinity");
  // Written with a value other than its default (`rotorkit export` writes every default, and a
  // default means the same as leaving the key out).
  static const rk::Params defaults = rk::Params::from(scheme_params(), {});
  auto given = [&](const char* key) { return p.values().at(key) != defaults.values().at(key); };
  if (s.name == "newmark") {
    if (given("alpha") || given("rho_infinity")) throw rk::Error("method \"newmark\" takes beta and gamma; alpha and rho_infinity belong to hht and generalized_alpha");
    s.beta = p.real("beta"), s.gamma = p.real("gamma");
  } else {
    if (given("beta") || given("gamma")) throw rk::Error(fmt::format("method \"{}\" sets beta and gamma from alpha or rho_infinity: leave beta and gamma out", s.name));
    if (s.name == "hht") {
      if (given("alpha") && given("rho_infinity")) throw rk::Error("give alpha or rho_infinity, not both");
      if (!given("alpha") && rho < 0.5) throw rk::Error(fmt::format("HHT-alpha reaches rho_infinity = 0.5 at most (alpha = 1/3); {} needs method \"generalized_alpha\"", rho));
      s.alpha_f = given("alpha") ? p.real("alpha") : (1.0 - rho) / (1.0 + rho);
    } else {
      if (given("alpha")) throw rk::Error("method \"generalized_alpha\" takes rho_infinity, not alpha");
      s.alpha_m = (2.0 * rho - 1.0) / (rho + 1.0);
      s.alpha_f = rho / (rho + 1.0);
    }
    s.gamma = 0.5 - s.alpha_m + s.alpha_f;
    s.beta = 0.25 * (1.0 - s.alpha_m + s.alpha_f) * (1.0 - s.alpha_m + s.alpha_f);
    const double rho_inf = s.name == "hht" && given("alpha") ? (1.0 - s.alpha_f) / (1.0 + s.alpha_f) : rho;
    s.gamma1 = 1.0 / (1.0 + rho_inf);
  }
  s.alpha_m1 = 0.5 + s.alpha_f - s.gamma1;
  return s;
}

NewtonSettings newton_from(const rk::Params& p) {
  NewtonSettings n;
  n.modified = p.text("newton") == "modified";
  n.refresh_ratio = p.real("refresh_ratio");
  n.max_iterations = static_cast<int>(p.integer("max_iterations"));
  n.tolerance = p.real("tolerance");
  n.increment_tolerance = p.real("increment_tolerance");
  n.max_retries = static_cast<int>(p.integer("max_retries"));
  return n;
}

Integrator::Integrator(const rk::System& sys, Scheme scheme, NewtonSettings newton)
    : sys_(sys), sc_(std::move(scheme)), nw_(newton), length_floor_(rk::smallest_dof_length(sys)) {}

void Integrator::start(const rk::SystemState& s, bool consistent) {
  const int n = sys_.size();
  if (n == 0) throw rk::SolverError("the model has no free DOFs: every DOF is constrained");
  x_ = s;
  clock_ = {s.time, 0.0, 0};
  if (x_.q.size() != n) x_.q.setZero(n);
  if (x_.qd.size() != n) x_.qd.setZero(n);
  if (x_.qdd.size() != n) x_.qdd.setZero(n);
  sys_.jacobians(x_, R_, J_);
  ++stats_.jacobian_evaluations;
  // Classify DOFs: no mass in row and column -> first-order (or algebraic) DOF.
  Eigen::VectorXd mrow = Eigen::VectorXd::Zero(n), mcol = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < J_.M.outerSize(); ++k)
    for (rk::SparseMatrix::InnerIterator it(J_.M, k); it; ++it) mrow[it.row()] += std::abs(it.value()), mcol[it.col()] += std::abs(it.value());
  first_order_.assign(n, 0);
  for (int j = 0; j < n; ++j) first_order_[j] = mrow[j] == 0.0 && mcol[j] == 0.0;
  classify_algebraic(J_);
  const std::vector<char>& algebraic = algebraic_;
  have_matrix_ = false;
  if (!consistent) return;
  // Solve R(t0, q0, q'0, q''0) = 0 for q''0 (second-order DOFs) and q'0 (first-order DOFs);
  // algebraic DOFs keep their rate. Newton, exact in one iteration when R is linear in them.
  Eigen::VectorXd so(n), fo(n), alg(n);
  for (int j = 0; j < n; ++j) so[j] = !first_order_[j], fo[j] = first_order_[j] && !algebraic[j], alg[j] = algebraic[j];
  rk::SparseLU lu;
  for (int it = 0; it < 10; ++it) {
    if (it) sys_.jacobians(x_, R_, J_), ++stats_.jacobian_evaluations;
    rk::SparseMatrix A = J_.M * so.asDiagonal();
    A += rk::SparseMatrix(J_.C * fo.asDiagonal());
    rk::SparseMatrix I(n, n);
    I.setIdentity();
    A += rk::SparseMatrix(I * alg.asDiagonal());
    Eigen::VectorXd rhs = -R_.cwiseProduct(Eigen::VectorXd::Ones(n) - alg);
    if (!lu.factorize(A)) {
      auto dofs = n <= 3000 ? rk::null_space_dofs(A) : std::vector<int>{};
      throw rk::SolverError(fmt::format("cannot compute consistent initial accelerations: DOFs {} have no mass in their equations (give "
                                        "initial_acceleration = \"given\", or add mass)",
                                        dofs.empty() ? std::string("(many)") : rk::list_labels(sys_.dof_labels(), dofs)));
    }
    Eigen::VectorXd dz = lu.solve(rhs);
    x_.qdd += dz.cwiseProduct(so);
    x_.qd += dz.cwiseProduct(fo);
    const double scale = std::max({inf_norm(x_.qdd), inf_norm(x_.qd), 1e-300});
    if (inf_norm(dz) <= 1e-13 * scale) break;
    if (it == 9) spdlog::warn("transient: the initial accelerations did not converge in 10 iterations (|dz| = {:.3e})", inf_norm(dz));
    // Re-evaluate for the next correction (loop head).
    if (!R_.allFinite()) throw rk::SolverError("the residual at the initial state is not finite");
  }
  sys_.residual(x_, R_);
  ++stats_.residual_evaluations;
}

void Integrator::restore_clock(const Clock& c) {
  if (c.h > 0 && c.n > 0 && c.t0 + static_cast<double>(c.n) * c.h == x_.time) clock_ = c;
}

void Integrator::restore_matrix(const rk::SystemState& at, double h) {
  sys_.jacobians(at, R_, J_);
  ++stats_.jacobian_evaluations;
  jac_at_ = at;
  build_matrix(J_, h);
  if (!factorize()) throw rk::SolverError("the iteration matrix saved in the state file is singular for this model");
}

void Integrator::mid_state(const Eigen::VectorXd& q1, double h) {
  const int n = sys_.size();
  const double b = sc_.beta, g = sc_.gamma, af = sc_.alpha_f, am = sc_.alpha_m;
  trial_.q = q1;
  trial_.qd.resize(n), trial_.qdd.resize(n);
  trial_.time = t_next_;
  trial_.load_scale = x_.load_scale;
  for (int j = 0; j < n; ++j) {
    if (algebraic_[j]) {
      trial_.qd[j] = (q1[j] - x_.q[j]) / h;
      trial_.qdd[j] = 0.0;
    } else if (first_order_[j]) {
      trial_.qd[j] = (q1[j] - x_.q[j] - h * (1.0 - sc_.gamma1) * x_.qd[j]) / (sc_.gamma1 * h);
      trial_.qdd[j] = (trial_.qd[j] - x_.qd[j]) / h;
    } else {
      trial_.qdd[j] = (q1[j] - x_.q[j] - h * x_.qd[j] - h * h * (0.5 - b) * x_.qdd[j]) / (b * h * h);
      trial_.qd[j] = x_.qd[j] + h * ((1.0 - g) * x_.qdd[j] + g * trial_.qdd[j]);
    }
  }
  mid_.q = (1.0 - af) * trial_.q + af * x_.q;
  mid_.qd = (1.0 - af) * trial_.qd + af * x_.qd;
  for (int j = 0; j < n; ++j)
    if (first_order_[j] && !algebraic_[j]) mid_.qd[j] = (1.0 - sc_.alpha_m1) * trial_.qd[j] + sc_.alpha_m1 * x_.qd[j];
  mid_.qdd = (1.0 - am) * trial_.qdd + am * x_.qdd;
  mid_.time = (1.0 - af) * trial_.time + af * x_.time;
  mid_.load_scale = x_.load_scale;
}

void Integrator::classify_algebraic(const rk::SystemJacobians& J) {
  const int n = sys_.size();
  std::vector<char> damped(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < J.C.outerSize(); ++k)
    for (rk::SparseMatrix::InnerIterator it(J.C, k); it; ++it)
      if (it.value() != 0.0) damped[static_cast<std::size_t>(it.row())] = damped[static_cast<std::size_t>(it.col())] = 1;
  algebraic_.assign(static_cast<std::size_t>(n), 0);
  for (int j = 0; j < n; ++j) algebraic_[static_cast<std::size_t>(j)] = first_order_[static_cast<std::size_t>(j)] && !damped[static_cast<std::size_t>(j)];
}

void Integrator::build_matrix(const rk::SystemJacobians& J, double h) {
  const int n = sys_.size();
  const double b = sc_.beta, g = sc_.gamma, af = sc_.alpha_f, am = sc_.alpha_m;
  cv_.resize(n), ca_.resize(n);
  classify_algebraic(J);
  for (int j = 0; j < n; ++j) {
    if (algebraic_[j]) {
      cv_[j] = (1.0 - af) / h, ca_[j] = 0.0;
    } else if (first_order_[j]) {
      cv_[j] = (1.0 - sc_.alpha_m1) / (sc_.gamma1 * h);
      ca_[j] = (1.0 - am) / (sc_.gamma1 * h * h);
    } else {
      cv_[j] = (1.0 - af) * g / (b * h);
      ca_[j] = (1.0 - am) / (b * h * h);
    }
  }
  S_ = (1.0 - af) * J.K;
  S_ += rk::SparseMatrix(J.C * cv_.asDiagonal());
  S_ += rk::SparseMatrix(J.M * ca_.asDiagonal());
  S_.makeCompressed();
  h_matrix_ = h;
}

bool Integrator::factorize() {
  // Full Newton on a linear model forms the same matrix every time: factorise it once.
  if (have_matrix_ && S_.nonZeros() == S_factored_.nonZeros() && S_.rows() == S_factored_.rows() &&
      std::memcmp(S_.outerIndexPtr(), S_factored_.outerIndexPtr(), sizeof(int) * (S_.outerSize() + 1)) == 0 &&
      std::memcmp(S_.innerIndexPtr(), S_factored_.innerIndexPtr(), sizeof(int) * S_.nonZeros()) == 0 &&
      std::memcmp(S_.valuePtr(), S_factored_.valuePtr(), sizeof(double) * S_.nonZeros()) == 0) {
    ++stats_.factorizations_skipped;
    return true;
  }
  ++stats_.factorizations;
  have_matrix_ = lu_.factorize(S_);
  if (have_matrix_) S_factored_ = S_;
  return have_matrix_;
}

bool Integrator::try_step(double h, double t1) {
  const int n = sys_.size();
  t_next_ = t1;
  // Predictor: constant acceleration (second-order DOFs), constant rate (first-order DOFs).
  Eigen::VectorXd q1(n);
  for (int j = 0; j < n; ++j)
    q1[j] = first_order_[j] ? x_.q[j] + h * x_.qd[j] : x_.q[j] + h * x_.qd[j] + 0.5 * h * h * x_.qdd[j];
  double force_scale = 0.0, prev_r = std::numeric_limits<double>::infinity();
  Eigen::VectorXd dq, dq_next;
  for (int it = 0;; ++it) {
    mid_state(q1, h);
    // Full Newton evaluates the tangent at the first iteration and, after the convergence test,
    // at later ones; modified Newton only when it has no matrix for this step size.
    bool want_j = nw_.modified ? (!have_matrix_ || h_matrix_ != h) : (it == 0 || !have_matrix_);
    if (want_j) {
      sys_.jacobians(mid_, R_, J_);
      ++stats_.jacobian_evaluations;
      jac_at_ = mid_;
    } else {
      sys_.residual(mid_, R_);
      ++stats_.residual_evaluations;
    }
    if (!R_.allFinite()) {
      fail_why_ = "the residual is not finite";
      fail_R_ = R_, fail_t_ = x_.time;
      return false;
    }
    const double r = inf_norm(R_);
    if (it == 0)
      force_scale = std::max({r, inf_norm(J_.M * mid_.qdd), inf_norm(J_.C * mid_.qd), inf_norm(J_.K * mid_.q)});
    if (it >= 1 && have_matrix_) {
      dq_next = lu_.solve(-R_);
      const double q_scale = std::max(inf_norm(q1), inf_norm(q1 - x_.q));
      // Converged on both tests, or the correction is at the round-off level of q (the residual,
      // computed through q'' = (q_{n+1} - ...)/(beta h^2), then has a floor ~ eps |q| |M| / (beta h^2)
      // that a small step or a tight tolerance can put above tolerance * force scale). The round-off
      // level is measured against |q| or, at a state near zero (a balanced rotor at rest, whose
      // residual is round-off of the cancelling centrifugal pulls), the model's smallest DOF length.
      const double dqn = inf_norm(dq_next);
      const bool at_round_off = dqn <= 64 * std::numeric_limits<double>::epsilon() * std::max(q_scale, length_floor_);
      if (dq_next.allFinite() && ((r <= nw_.tolerance * force_scale && dqn <= nw_.increment_tolerance * q_scale) || at_round_off)) {
        q1 += dq_next;
        mid_state(q1, h);
        x_ = trial_;
        return true;
      }
    }
    if (it == nw_.max_iterations) {
      fail_why_ = fmt::format("in {} Newton iterations", nw_.max_iterations);
      fail_R_ = R_, fail_t_ = x_.time;
      return false;
    }
    if (!want_j && (!nw_.modified || r > nw_.refresh_ratio * prev_r)) {
      sys_.jacobians(mid_, R_, J_);  // full Newton, or modified Newton whose convergence slowed: new tangent
      jac_at_ = mid_;
      ++stats_.jacobian_evaluations;
      want_j = true;
    }
    if (want_j) {
      build_matrix(J_, h);
      if (!factorize()) {
        fail_why_ = "because the iteration matrix is singular";
        fail_R_ = R_, fail_t_ = x_.time;
        return false;
      }
      dq = lu_.solve(-R_);
    } else {
      dq = it >= 1 ? dq_next : lu_.solve(-R_);
    }
    if (!dq.allFinite()) {
      fail_why_ = "because the Newton correction is not finite";
      fail_R_ = R_, fail_t_ = x_.time;
      return false;
    }
    q1 += dq;
    ++stats_.newton_iterations;
    prev_r = r;
  }
}

void Integrator::advance(double h) {
  ++stats_.steps;
  if (h != clock_.h) {
    // The first step after start(): a start time on this step's grid from t = 0 (the end of an
    // earlier march with this step, a restart from the run database) continues that grid, so the
    // times, and the forcing at them, are those of the uninterrupted march bit for bit.
    const double n = clock_.h == 0.0 && clock_.n == 0 ? std::round(x_.time / h) : 0.0;
    if (n >= 1 && n < 9e15 && n * h == x_.time) clock_ = {0.0, h, static_cast<long>(n)};
    else clock_ = {x_.time, h, 0};
  }
  // Substeps of a halved step end at x_.time + hh, the last one at the step's end.
  auto sub = [&](auto&& self, double hh, double t1, int depth) -> void {
    if (try_step(hh, t1)) {
      ++stats_.substeps;
      return;
    }
    if (depth >= nw_.max_retries) fail(hh);
    ++stats_.retries;
    spdlog::debug("transient: step at t = {} s failed ({}); retrying with h = {} s", x_.time, fail_why_, hh / 2);
    self(self, hh / 2, x_.time + hh / 2, depth + 1);
    self(self, hh / 2, t1, depth + 1);
  };
  sub(sub, h, clock_.t0 + static_cast<double>(clock_.n + 1) * h, 0);
  ++clock_.n;
}

void Integrator::fail(double h) const {
  Eigen::Index worst = 0;
  if (fail_R_.size()) fail_R_.cwiseAbs().maxCoeff(&worst);
  const double rmax = fail_R_.size() ? std::abs(fail_R_[worst]) : 0.0;
  // Elements at the full DOFs the worst independent DOF carries.
  const int full = static_cast<int>(sys_.expand(Eigen::VectorXd::Zero(sys_.size()), true).size());
  std::vector<std::string> elements;
  for (int i = 0; i < full; ++i)
    if (sys_.independent_of(i) == worst)
      for (auto& e : sys_.elements_at(i))
        if (std::find(elements.begin(), elements.end(), e) == elements.end()) elements.push_back(e);
  std::string where = elements.empty() ? std::string("no element") : elements.front();
  for (std::size_t k = 1; k < elements.size() && k < 4; ++k) where += ", " + elements[k];
  if (elements.size() > 4) where += fmt::format(" and {} more", elements.size() - 4);
  throw rk::SolverError(fmt::format(
      "the time step from t = {:.9g} s did not converge {} even after {} step halvings (last step {:.3e} s): the largest residual "
      "{:.3e} is at DOF {} of {} (try a smaller time step or more max_iterations)",
      fail_t_, fail_why_, nw_.max_retries, h, rmax, sys_.dof_labels()[worst], where));
}

std::vector<int> channels(const rk::System& sys, const std::vector<std::string>& labels) {
  const auto& all = sys.dof_labels();
  std::vector<int> out;
  if (labels.empty()) {
    for (int j = 0; j < sys.size(); ++j) out.push_back(j);
    return out;
  }
  std::map<std::string, int> index;
  for (int j = 0; j < static_cast<int>(all.size()); ++j) index[all[j]] = j;
  for (const auto& l : labels) {
    auto it = index.find(l);
    if (it == index.end()) {
      std::string near = rk::closest_match(l, all);
      throw rk::Error(fmt::format("'{}' is not a free DOF of the model{}", l, near.empty() ? std::string("") : fmt::format(" (did you mean '{}'?)", near)));
    }
    out.push_back(it->second);
  }
  return out;
}

void apply_overrides(const rk::System& sys, const rk::Params& p, rk::SystemState& s) {
  const auto& dofs = p.texts("set_dofs");
  const auto& q = p.reals("set_q");
  const auto& qd = p.reals("set_qd");
  if (q.size() != dofs.size()) throw rk::Error(fmt::format("set_q has {} values for {} set_dofs", q.size(), dofs.size()));
  if (!qd.empty() && qd.size() != dofs.size()) throw rk::Error(fmt::format("set_qd has {} values for {} set_dofs (give none or one each)", qd.size(), dofs.size()));
  auto idx = channels(sys, dofs);
  for (std::size_t k = 0; k < idx.size() && !dofs.empty(); ++k) {
    s.q[idx[k]] = q[k];
    if (!qd.empty()) s.qd[idx[k]] = qd[k];
  }
}

std::string state_file(const rk::System& sys, const Integrator& integ) {
  const rk::SystemState& s = integ.state();
  const bool m = integ.has_kept_matrix();
  const rk::SystemState& J = integ.matrix_point();
  std::string out = m ? "dof,q,qd,qdd,matrix_q,matrix_qd,matrix_qdd\n" : "dof,q,qd,qdd\n";
  out += fmt::format("@time,{:a},{:a},0x0p+0{}\n", s.time, s.load_scale, m ? fmt::format(",{:a},{:a},{:a}", J.time, integ.matrix_step(), J.load_scale) : "");
  const auto& c = integ.clock();
  if (c.n > 0) out += fmt::format("@clock,{:a},{:a},{}\n", c.t0, c.h, c.n);
  for (int j = 0; j < sys.size(); ++j) {
    out += fmt::format("{},{:a},{:a},{:a}", sys.dof_labels()[j], s.q[j], s.qd[j], s.qdd[j]);
    out += m ? fmt::format(",{:a},{:a},{:a}\n", J.q[j], J.qd[j], J.qdd[j]) : "\n";
  }
  return out;
}

SavedState read_state_file(const rk::System& sys, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw rk::Error(fmt::format("cannot read the state file '{}'", path));
  std::map<std::string, int> index;
  for (int j = 0; j < sys.size(); ++j) index[sys.dof_labels()[j]] = j;
  SavedState out;
  rk::SystemState& s = out.state;
  s.resize(sys.size());
  std::vector<char> seen(sys.size(), 0);
  bool have_time = false;
  std::string line;
  std::getline(in, line);
  if (line.rfind("dof,q,qd,qdd", 0) != 0) throw rk::Error(fmt::format("'{}' is not a state file (its header is not dof,q,qd,qdd)", path));
  out.has_matrix = line.find("matrix_q") != std::string::npos;
  if (out.has_matrix) out.matrix_point.resize(sys.size());
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string name, f[6];
    std::getline(ss, name, ',');
    for (auto& x : f) std::getline(ss, x, ',');
    auto num = [&](const std::string& t) {
      char* end = nullptr;
      double v = std::strtod(t.c_str(), &end);
      if (t.empty() || end == t.c_str()) throw rk::Error(fmt::format("line {} of the state file '{}' has a value that is not a number", row, path));
      return v;
    };
    if (name == "@time") {
      s.time = num(f[0]), s.load_scale = num(f[1]), have_time = true;
      if (out.has_matrix) out.matrix_point.time = num(f[3]), out.matrix_step = num(f[4]), out.matrix_point.load_scale = num(f[5]);
      continue;
    }
    if (name == "@clock") {  // time origin, step and step count: the restart continues t0 + n h
      out.clock = {num(f[0]), num(f[1]), std::lround(num(f[2]))}, out.has_clock = true;
      continue;
    }
    auto it = index.find(name);
    if (it == index.end()) throw rk::Error(fmt::format("the state file '{}' has DOF '{}', which is not a free DOF of this model", path, name));
    const int j = it->second;
    s.q[j] = num(f[0]), s.qd[j] = num(f[1]), s.qdd[j] = num(f[2]);
    if (out.has_matrix) out.matrix_point.q[j] = num(f[3]), out.matrix_point.qd[j] = num(f[4]), out.matrix_point.qdd[j] = num(f[5]);
    seen[j] = 1;
  }
  if (!have_time) throw rk::Error(fmt::format("the state file '{}' has no @time row", path));
  for (int j = 0; j < sys.size(); ++j)
    if (!seen[j]) throw rk::Error(fmt::format("the state file '{}' has no row for DOF '{}' of this model", path, sys.dof_labels()[j]));
  return out;
}

PeriodicMarch march_periodic(const rk::System& sys, Integrator& integ, double period, long steps, double tolerance, long max_periods,
                             const std::function<void(const rk::SystemState&)>& begin, const std::function<void(const rk::SystemState&)>& step,
                             const std::function<void(long, double, double)>& done) {
  const double h = period / static_cast<double>(steps), vs = period / (2 * std::numbers::pi);
  const double length_floor = rk::smallest_dof_length(sys);
  PeriodicMarch m;
  for (long k = 1; k <= max_periods; ++k) {
    const rk::SystemState start = integ.state();
    begin(start);
    for (long n = 1; n <= steps; ++n) {
      integ.advance(h);
      step(integ.state());
    }
    // Change of the state at the same azimuth, rates in displacement units (times T / 2 pi).
    const auto& end = integ.state();
    const double dq = (end.q - start.q).lpNorm<Eigen::Infinity>(), dv = vs * (end.qd - start.qd).lpNorm<Eigen::Infinity>();
    const double scale = std::max({end.q.lpNorm<Eigen::Infinity>(), vs * end.qd.lpNorm<Eigen::Infinity>(), 1e-300});
    m.periods = k, m.change = std::max(dq, dv) / scale;
    done(k, end.time, m.change);
    // A state at rest whose motion is round-off (an exact equilibrium, e.g. a balanced rotor
    // unforced) never changes by a factor tol of itself; its change is round-off of the model's
    // smallest DOF length.
    if (m.change <= tolerance || std::max(dq, dv) <= 64 * std::numeric_limits<double>::epsilon() * length_floor) {
      m.converged = true;
      break;
    }
  }
  return m;
}

}  // namespace rk_time

// Numerical linearisation of the full residual about the current pipeline state (a static
// equilibrium, or the state a time-domain analysis left):
//     K = dR/dq, C = dR/dq', M = dR/dq''  by central differences, one DOF at a time,
// with per-DOF steps h_j = relative_step |x_j| + absolute_step. Writes K, C, M (and the
// state-space A, B of rotorkit/numerics/modes.hpp) as Matrix Market or CSV; with check = true compares
// with the analytic Jacobians the elements supply and reports the worst entry of each matrix.
// With along = "period" the same central differences are taken at `steps` equally spaced times
// t_k = t0 + k T / steps of one period T of a periodic system, about the pipeline state held at
// each t_k (base = "held": a solution that is constant in the DOFs, the zero state of a Mathieu
// oscillator or of a balanced rotor on its hub, checked through the residual at every t_k), or
// about the periodic solution that moves in the DOFs (base = "integrated": integrated over the
// period from the pipeline state, e.g. a periodic analysis's orbit, and checked to close on
// itself; its states are written to periodic_base.csv). Written: K, C, M at
// every step (long table with the azimuth psi_k = 2 pi k / steps), their average over the period
// (the constant-coefficient approximation) and how far each matrix departs from its average.
// The model's controls are inputs: G = dR/du (Ru) by central differences in each control (the
// model rebuilt at u +- h, rotorkit/numerics/controls.hpp), and B_u = -B G of y' = A y + B f + B_u du.
#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <rotorkit/analysis.hpp>
#include <rotorkit/hdf5.hpp>
#include <rotorkit/numerics/controls.hpp>
#include <rotorkit/numerics/modes.hpp>
#include <rotorkit/plugin.hpp>
#include <rotorkit/rotor.hpp>

namespace {

struct Worst {
  double rel = 0.0, analytic = 0.0, numerical = 0.0;
  int row = 0, col = 0;
};

// Where the matrices go: one file each (format matrix_market: NAME.mtx, csv: NAME.csv with its
// labels), or all of them in <prefix>linear_model.h5 (format hdf5: datasets NAME, float64 at full
// precision, with the labels as string datasets and the analysis as attributes; layout in
// docs/hdf5_layout.md), written when the linearisation is complete.
class MatrixOutput {
 public:
  MatrixOutput(rk::AnalysisContext& ctx, std::string prefix, std::string format)
      : ctx_(ctx), prefix_(std::move(prefix)), format_(std::move(format)) {
    if (format_ == "hdf5") h5_.emplace();
  }
  // rows_name / columns_name: the label datasets of the rows and columns (hdf5).
  void write(const std::string& name, const Eigen::MatrixXd& A, const std::vector<std::string>& columns, const std::string& columns_name,
             const std::string& comment, const std::vector<std::string>& rows = {}, const std::string& rows_name = "") {
    if (!h5_) return rk::linear::write_matrix(ctx_.output(), prefix_ + name, A, format_, columns, comment, rows);
    h5_->matrix(name, A);
    h5_->text_attribute(name, "description", comment);
    h5_->text_attribute(name, "rows", rows_name.empty() ? columns_name : rows_name);
    h5_->text_attribute(name, "columns", columns_name);
    labels(columns_name, columns);
    if (!rows.empty()) labels(rows_name, rows);
  }
  void labels(const std::string& name, const std::vector<std::string>& l) {
    if (h5_ && !h5_->exists(name)) h5_->strings(name, l);
  }
  rk::hdf5::File* h5() { return h5_ ? &*h5_ : nullptr; }
  void finish() {
    if (h5_) ctx_.output().write_file(prefix_ + "linear_model.h5", h5_->bytes());
  }

 private:
  rk::AnalysisContext& ctx_;
  std::string prefix_, format_;
  std::optional<rk::hdf5::File> h5_;
};

// Worst entry of |A - N|, relative to the max-norm of A (or of N when A is zero).
Worst worst_entry(const Eigen::MatrixXd& A, const Eigen::MatrixXd& N) {
  Worst w;
  const double scale = std::max({A.cwiseAbs().maxCoeff(), N.cwiseAbs().maxCoeff(), 1e-300});
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      const double e = std::abs(A(i, j) - N(i, j)) / scale;
      if (e > w.rel || (i == 0 && j == 0)) w = {e, A(i, j), N(i, j), static_cast<int>(i), static_cast<int>(j)};
    }
  return w;
}

class Linearize final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    return {
        rk::real("relative_step", "1", "finite-difference step per DOF, relative to the DOF's current value").non_negative().def(1e-6),
        rk::real("absolute_step", "m or rad (the DOF's unit)", "finite-difference step added to the relative one (what a DOF at zero gets)")
            .positive()
            .def(1e-6),
        rk::real("control_step", "the control's unit", "finite-difference step of each control, added to relative_step |u|")
            .positive()
            .def(1e-6),
        rk::flag("check", "compare the central differences with the elements' analytic Jacobians and report the worst entry").def(false),
        rk::real("check_tolerance", "1", "with check: largest allowed |analytic - numerical| relative to the matrix max-norm")
            .positive()
            .def(1e-4),
        rk::text("jacobians", "which matrices are written: the central differences or the analytic Jacobians")
            .one_of({"numerical", "analytic"})
            .def(std::string("numerical")),
        rk::text("format", "file format of the matrices: NAME.mtx, NAME.csv, or all in <prefix>linear_model.h5 (docs/hdf5_layout.md)")
            .one_of({"matrix_market", "csv", "hdf5"})
            .def(std::string("matrix_market")),
        rk::flag("state_space", "also write the first-order form y' = A y + B f, y = [q; rates of the DOFs with mass]").def(true),
        rk::text("prefix", "prefix of the file names written (several linearisations in one run)").def(std::string("")),
        rk::text("along", "state: linearise once about the pipeline state; period: at each of `steps` times along one period")
            .one_of({"state", "period"})
            .def(std::string("state")),
        rk::real("period", "s", "along = period: the period of the system's coefficients (0: one revolution 2 pi / omega of the model's rotor subsystem)")
            .non_negative()
            .def(0.0),
        rk::rotor_choice("sets the period when along = period and period = 0"),
        rk::integer("steps", "1", "along = period: linearisations per period, at t0 + k T / steps, k = 0 .. steps - 1").min(1).def(36L),
        rk::real("base_tolerance", "1",
                 "along = period: largest residual of the held state at any step, relative to |K| |q| + |C| |q'| + |M| |q''| "
                 "(with the finite-difference steps as the smallest |q|)")
            .positive()
            .def(1e-8),
        rk::text("base",
                 "along = period: held: the pipeline state held constant (checked to solve the equations at every step); "
                 "integrated: the solution integrated over the period from the pipeline state (e.g. where a periodic "
                 "analysis left its orbit)")
            .one_of({"held", "integrated"})
            .def(std::string("held")),
        rk::integer("substeps", "1", "along = period, base = integrated: RK4 steps between two linearisations").min(1).def(16L),
        rk::real("periodicity_tolerance", "1",
                 "along = period, base = integrated: largest |y(T) - y(0)| / max(|y(0)|, 1) accepted, y = [q; rates of the DOFs with "
                 "mass] (the base must be periodic)")
            .positive()
            .def(1e-6),
    };
  }

  Linearize(const rk::Params& p, const rk::BuildContext&) : p_(p) {
    const double T = p.real("period");
    if (p.text("along") == "period") {
      if (T > 0 && !p.text("rotor").empty()) throw rk::Error("give period or rotor, not both (rotor: one revolution of it is the period)");
      given_period_ = T;  // 0: one revolution of the model's rotor (at run)
      if (p.flag("check")) throw rk::Error("check is for along = \"state\" (one linearisation); run it about one state");
    } else if (T > 0 || !p.text("rotor").empty() || differs_from_default(p, "steps") || differs_from_default(p, "base")) {
      throw rk::Error("period, rotor, steps and base are for along = \"period\"");
    }
  }

  // Written with another value than its default (`rotorkit export` writes every default).
  static bool differs_from_default(const rk::Params& p, const std::string& key) {
    for (const auto& s : params())
      if (s.name == key) return !s.default_value || p.values().at(key) != *s.default_value;
    return false;
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    rk::SystemState s = ctx.state();
    if (s.q.size() != sys.size()) s.resize(sys.size());
    if (p_.text("along") == "period") return along_period(ctx, s);
    const auto& labels = sys.dof_labels();
    const std::string pre = p_.text("prefix"), fmt = p_.text("format");
    rk::linear::DenseJacobians N = rk::linear::numerical_jacobians(sys, s, p_.real("relative_step"), p_.real("absolute_step"));
    rk::linear::DenseJacobians W = N;
    const bool analytic = p_.text("jacobians") == "analytic";
    if (p_.flag("check") || analytic) {
      Eigen::VectorXd R;
      rk::SystemJacobians J;
      sys.jacobians(s, R, J);
      rk::linear::DenseJacobians A{Eigen::MatrixXd(J.K), Eigen::MatrixXd(J.C), Eigen::MatrixXd(J.M)};
      if (analytic) W = A;
      if (p_.flag("check")) check(ctx, A, N);
    }
    const std::string where = fmt::format("about t = {} s", s.time);
    MatrixOutput out(ctx, pre, fmt);
    describe(out, sys, s.time);
    out.write("K", W.K, labels, "dof_labels", "dR/dq " + where);
    out.write("C", W.C, labels, "dof_labels", "dR/dq' " + where);
    out.write("M", W.M, labels, "dof_labels", "dR/dq'' " + where);
    const bool controlled = !sys.controls().empty();
    Eigen::MatrixXd G;
    if (controlled) {
      G = rk::linear::control_jacobian(sys, s, p_.real("relative_step"), p_.real("control_step"));
      out.write("Ru", G, rk::linear::control_names(sys), "control_labels", "dR/du (rows: DOFs, columns: controls) " + where, labels, "dof_labels");
      write_controls(ctx, out);
    }
    rk::Table dofs{pre + "linear_dofs", {"index", "label"}, {}};
    for (int i = 0; i < sys.size(); ++i) dofs.add({static_cast<long>(i + 1), labels[i]});
    ctx.output().write_table(dofs);
    out.labels("dof_labels", labels);
    if (p_.flag("state_space")) write_state_space(ctx, out, W, controlled ? &G : nullptr, "", where);
    out.finish();
    ctx.progress(fmt::format("linearize: {} DOFs{} {}", sys.size(), controlled ? fmt::format(", {} controls", G.cols()) : "", where));
  }

 private:
  // A, B (and B_u = -B G with controls) with linear_states.csv.
  void write_state_space(rk::AnalysisContext& ctx, MatrixOutput& out, const rk::linear::DenseJacobians& W, const Eigen::MatrixXd* G,
                         const std::string& suffix, const std::string& where) const {
    const auto& labels = ctx.system().dof_labels();
    const std::string pre = p_.text("prefix");
    const auto ss = rk::linear::state_space(W.K, W.C, W.M, labels);
    std::vector<std::string> state_labels;
    rk::Table states{pre + "linear_states", {"index", "label"}, {}};
    for (int k = 0; k < ss.size(); ++k) {
      state_labels.push_back(ss.label(labels, k));
      states.add({static_cast<long>(k + 1), state_labels.back()});
    }
    out.write("A" + suffix, ss.A, state_labels, "state_labels", "y' = A y + B f " + where);
    out.write("B" + suffix, ss.B, labels, "dof_labels", "y' = A y + B f (rows: states, columns: DOF forces) " + where, state_labels,
              "state_labels");
    if (G) {
      const Eigen::MatrixXd Bu = -ss.B * *G;
      out.write("Bu" + suffix, Bu, rk::linear::control_names(ctx.system()), "control_labels",
                "y' = A y + B f + Bu du (rows: states, columns: controls) " + where, state_labels, "state_labels");
    }
    if (auto* h = out.h5()) h->integer_attribute("/", "states", ss.size());
    ctx.output().write_table(states);
  }

  void write_controls(rk::AnalysisContext& ctx, MatrixOutput& out) const {
    rk::Table t{p_.text("prefix") + "linear_controls", {"index", "name", "unit", "value"}, {}};
    long k = 0;
    for (const auto& c : ctx.system().controls()) t.add({++k, c.name, c.unit, c.value});
    ctx.output().write_table(t);
    if (auto* h = out.h5()) h->table("controls", t);
  }

  // The analysis as attributes of the HDF5 file's root (hdf5 only).
  void describe(MatrixOutput& out, const rk::System& sys, double time) const {
    auto* h = out.h5();
    if (!h) return;
    h->text_attribute("/", "analysis", "linearize");
    h->text_attribute("/", "equations", "M q'' + C q' + K q = f (K = dR/dq, C = dR/dq', M = dR/dq''); y' = A y + B f + Bu du");
    h->text_attribute("/", "jacobians", p_.text("jacobians"));
    h->text_attribute("/", "along", p_.text("along"));
    h->real_attribute("/", "time_s", time);
    h->real_attribute("/", "relative_step", p_.real("relative_step"));
    h->real_attribute("/", "absolute_step", p_.real("absolute_step"));
    h->integer_attribute("/", "dofs", sys.size());
    h->integer_attribute("/", "controls", static_cast<long>(sys.controls().size()));
  }

  // K, C, M at t_k = t0 + k T / N about the held state; the long table, the averages, the
  // departures from the average.
  void along_period(rk::AnalysisContext& ctx, rk::SystemState s) const {
    const rk::System& sys = ctx.system();
    const auto& labels = sys.dof_labels();
    const std::string pre = p_.text("prefix"), fmt = p_.text("format");
    const long N = p_.integer("steps");
    const double t0 = s.time, rel = p_.real("relative_step"), abs = p_.real("absolute_step");
    const double period = given_period_ > 0 ? given_period_ : rotor_period(sys, p_.text("rotor"));
    const bool analytic = p_.text("jacobians") == "analytic";
    const int n = sys.size();
    std::vector<rk::linear::DenseJacobians> J;
    std::vector<Eigen::MatrixXd> G;  // dR/du at each step (models with controls)
    const bool controlled = !sys.controls().empty();
    std::vector<double> times;
    // base = integrated: the base solution y = [q; rates of the DOFs with mass] is integrated by
    // RK4 from the pipeline state (floquet's base-solution integration, rk::linear::Linearised);
    // at each t_k its state (with the accelerations that solve R = 0) is the linearisation point.
    const bool integrated = p_.text("base") == "integrated";
    std::optional<rk::linear::Linearised> base;
    Eigen::VectorXd y, y_start, rate;
    Eigen::MatrixXd A_unused;
    rk::Table base_table{pre + "periodic_base", {"step", "time_s", "psi_deg", "dof", "q", "qd", "qdd"}, {}};
    if (integrated) {
      base.emplace(sys, s, !analytic, rel, abs, period);
      y = y_start = base->initial(s);
    }
    const long substeps = p_.integer("substeps");
    const double h = period / static_cast<double>(N * substeps);
    for (long k = 0; k < N; ++k) {
      const double tk = t0 + period * static_cast<double>(k) / static_cast<double>(N);
      if (integrated && base->integrated()) {
        base->evaluate(y, tk, rate, A_unused);
        s = base->state();  // a copy of the pipeline state (load scale included) at y(t_k)
        for (int i = 0; i < n; ++i)
          base_table.add({k, tk, 360.0 * static_cast<double>(k) / static_cast<double>(N), labels[i], s.q[i], s.qd[i], s.qdd[i]});
      }
      s.time = tk;
      times.push_back(s.time);
      Eigen::VectorXd R;
      if (analytic) {
        rk::SystemJacobians A;
        sys.jacobians(s, R, A);
        J.push_back({Eigen::MatrixXd(A.K), Eigen::MatrixXd(A.C), Eigen::MatrixXd(A.M)});
      } else {
        sys.residual(s, R);
        J.push_back(rk::linear::numerical_jacobians(sys, s, rel, abs));
      }
      if (controlled) G.push_back(rk::linear::control_jacobian(sys, s, rel, p_.real("control_step")));
      // The held state must solve the equations at every t_k (else the base is not this state).
      auto norm = [](const Eigen::MatrixXd& X) { return X.size() ? X.cwiseAbs().rowwise().sum().maxCoeff() : 0.0; };
      auto vnorm = [](const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; };
      const double scale = norm(J.back().K) * std::max(vnorm(s.q), abs) + norm(J.back().C) * std::max(vnorm(s.qd), abs) +
                           norm(J.back().M) * std::max(vnorm(s.qdd), abs);
      const double r = vnorm(R);
      if (integrated && base->integrated()) {
        // The next step's base state: RK4 over the substeps.
        Eigen::VectorXd r1, r2, r3, r4;
        for (long j = 0; j < substeps; ++j) {
          const double t = tk + static_cast<double>(j) * h;
          base->evaluate(y, t, r1, A_unused);
          base->evaluate(y + 0.5 * h * r1, t + 0.5 * h, r2, A_unused);
          base->evaluate(y + 0.5 * h * r2, t + 0.5 * h, r3, A_unused);
          base->evaluate(y + h * r3, t + h, r4, A_unused);
          y += h / 6 * (r1 + 2 * r2 + 2 * r3 + r4);
        }
        continue;  // the accelerations solve R = 0 at this state (to the Newton tolerance)
      }
      if (r > p_.real("base_tolerance") * std::max(scale, 1e-300)) {
        int worst = 0;
        R.cwiseAbs().maxCoeff(&worst);
        throw rk::Error(
            fmt::format("along = \"period\" linearises about the pipeline state held constant, but it is not a solution at t = {} s "
                        "(residual {:.3g} at {} against a force scale {:.3g}): give a constant periodic solution (e.g. the zero state of a "
                        "balanced rotor)",
                        s.time, r, labels[worst], scale));
      }
    }
    if (integrated && base->integrated()) {
      const double gap = (y - y_start).cwiseAbs().maxCoeff() / std::max(y_start.cwiseAbs().maxCoeff(), 1.0);
      if (gap > p_.real("periodicity_tolerance"))
        throw rk::SolverError(fmt::format(
            "along = \"period\", base = \"integrated\": the solution integrated from the pipeline state is not periodic (|y(T) - y(0)| "
            "= {:.3g} relative > periodicity_tolerance {:.3g}): start from a periodic solution (run a periodic analysis first)",
            gap, p_.real("periodicity_tolerance")));
      ctx.output().write_table(base_table);
    }
    rk::linear::DenseJacobians avg{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n)};
    for (const auto& j : J)
      avg.K += j.K / static_cast<double>(N), avg.C += j.C / static_cast<double>(N), avg.M += j.M / static_cast<double>(N);
    // Long table: every entry that is non-zero at some step, at every step.
    rk::Table t{pre + "periodic_matrices", {"step", "time_s", "psi_deg", "matrix", "row", "column", "value"}, {}};
    rk::Table var{pre + "periodic_summary",
                  {"matrix", "steps", "period_s", "max_norm_of_average", "max_departure_from_average", "relative_variation"},
                  {}};
    const auto controls = rk::linear::control_names(sys);
    Eigen::MatrixXd G_avg = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(controls.size()));
    for (const auto& g : G) G_avg += g / static_cast<double>(N);
    // One matrix X(t_k): its entries that are non-zero at some step, at every step, and how far it
    // departs from its average.
    auto record = [&](const std::string& name, const std::function<const Eigen::MatrixXd&(long)>& X, const Eigen::MatrixXd& average,
                      const std::vector<std::string>& columns) {
      std::vector<std::pair<int, int>> entries;
      for (int j = 0; j < average.cols(); ++j)
        for (int i = 0; i < n; ++i)
          for (long k = 0; k < N; ++k)
            if (X(k)(i, j) != 0.0) {
              entries.emplace_back(i, j);
              break;
            }
      double dep = 0.0;
      const double amax = average.size() ? average.cwiseAbs().maxCoeff() : 0.0;
      for (long k = 0; k < N; ++k) {
        if (average.size()) dep = std::max(dep, (X(k) - average).cwiseAbs().maxCoeff());
        for (const auto& [i, j] : entries)
          t.add({k, times[k], 360.0 * static_cast<double>(k) / static_cast<double>(N), name, labels[i], columns[j], X(k)(i, j)});
      }
      var.add({name, N, period, amax, dep, amax > 0 ? dep / amax : (dep > 0 ? 1.0 : 0.0)});
    };
    record("K", [&](long k) -> const Eigen::MatrixXd& { return J[k].K; }, avg.K, labels);
    record("C", [&](long k) -> const Eigen::MatrixXd& { return J[k].C; }, avg.C, labels);
    record("M", [&](long k) -> const Eigen::MatrixXd& { return J[k].M; }, avg.M, labels);
    if (controlled) record("Ru", [&](long k) -> const Eigen::MatrixXd& { return G[k]; }, G_avg, controls);
    ctx.output().write_table(t);
    ctx.output().write_table(var);
    const std::string where = fmt::format("averaged over {} steps of the period {} s from t = {} s", N, period, t0);
    MatrixOutput out(ctx, pre, fmt);
    describe(out, sys, t0);
    out.write("K_average", avg.K, labels, "dof_labels", "dR/dq " + where);
    out.write("C_average", avg.C, labels, "dof_labels", "dR/dq' " + where);
    out.write("M_average", avg.M, labels, "dof_labels", "dR/dq'' " + where);
    if (controlled) {
      out.write("Ru_average", G_avg, controls, "control_labels", "dR/du (rows: DOFs, columns: controls) " + where, labels, "dof_labels");
      write_controls(ctx, out);
    }
    if (auto* h = out.h5()) {
      // Every step's matrices: (steps, rows, columns), with the steps' times and azimuths.
      std::vector<Eigen::MatrixXd> Ks, Cs, Ms;
      std::vector<double> psi;
      for (long k = 0; k < N; ++k) {
        Ks.push_back(J[k].K), Cs.push_back(J[k].C), Ms.push_back(J[k].M);
        psi.push_back(360.0 * static_cast<double>(k) / static_cast<double>(N));
      }
      h->matrices("periodic/K", Ks), h->matrices("periodic/C", Cs), h->matrices("periodic/M", Ms);
      if (controlled) h->matrices("periodic/Ru", G);
      h->reals("periodic/time_s", times), h->reals("periodic/psi_deg", psi);
      h->real_attribute("/", "period_s", period);
      h->integer_attribute("/", "steps", N);
      h->text_attribute("/", "base", p_.text("base"));
    }
    rk::Table dofs{pre + "linear_dofs", {"index", "label"}, {}};
    for (int i = 0; i < n; ++i) dofs.add({static_cast<long>(i + 1), labels[i]});
    ctx.output().write_table(dofs);
    out.labels("dof_labels", labels);
    if (p_.flag("state_space")) write_state_space(ctx, out, avg, controlled ? &G_avg : nullptr, "_average", where);
    out.finish();
    ctx.progress(fmt::format("linearize: {} DOFs at {} steps along the period {:.6g} s", n, N, period));
  }

  void check(rk::AnalysisContext& ctx, const rk::linear::DenseJacobians& A, const rk::linear::DenseJacobians& N) const {
    const auto& labels = ctx.system().dof_labels();
    rk::Table t{p_.text("prefix") + "linearize_check", {"matrix", "row", "column", "analytic", "numerical", "relative_error"}, {}};
    const std::pair<const char*, Worst> all[3] = {{"K", worst_entry(A.K, N.K)}, {"C", worst_entry(A.C, N.C)}, {"M", worst_entry(A.M, N.M)}};
    const Worst* worst = nullptr;
    const char* worst_name = "";
    for (const auto& [name, w] : all) {
      if (A.K.size() == 0) break;
      t.add({std::string(name), labels[w.row], labels[w.col], w.analytic, w.numerical, w.rel});
      ctx.progress(fmt::format("linearize check: worst {} entry ({}, {}): analytic {:.10g}, numerical {:.10g}, relative error {:.3g}", name,
                               labels[w.row], labels[w.col], w.analytic, w.numerical, w.rel));
      if (!worst || w.rel > worst->rel) worst = &w, worst_name = name;
    }
    ctx.output().write_table(t);
    if (worst && worst->rel > p_.real("check_tolerance"))
      throw rk::SolverError(
          fmt::format("the analytic {} differs from central differences at ({}, {}): {:.10g} against {:.10g}, "
                      "relative error {:.3g} > check_tolerance {:.3g} (elements there: {})",
                      worst_name, labels[worst->row], labels[worst->col], worst->analytic, worst->numerical, worst->rel,
                      p_.real("check_tolerance"), elements_text(ctx.system(), worst->row)));
  }

  static std::string elements_text(const rk::System& sys, int dof) {
    std::string out;
    for (int n = 0; n < static_cast<int>(sys.nodes().size()); ++n)
      for (int d = 0; d < rk::dof_count(sys.nodes()[n].kind); ++d) {
        const int f = sys.full_index(n, d);
        if (sys.independent_of(f) != dof) continue;
        for (const auto& e : sys.elements_at(f)) out += (out.empty() ? "" : ", ") + e;
      }
    return out.empty() ? "none" : out;
  }

  rk::Params p_;
  // One revolution of the model's rotor (the one named `rotor`, if given).
  static double rotor_period(const rk::System& sys, const std::string& rotor) {
    const auto r = rk::analysis_rotor(sys, rotor);
    if (!r) throw rk::Error("along = \"period\" needs the period: the model has no rotor subsystem whose revolution would set it");
    if (r->omega == 0.0) throw rk::Error(fmt::format("rotor '{}' does not turn (omega = 0): give the period", r->name));
    return 2 * std::numbers::pi / std::abs(r->omega);
  }

  double given_period_ = 0.0;
};

}  // namespace

ROTORKIT_PLUGIN("linearize", "1.0.0") {
  registry.add<rk::Analysis, Linearize>(
      {.name = "linearize",
       .summary = "central-difference linearisation K, C, M (and state-space A, B) about the current state, with an analytic-Jacobian check",
       .params = Linearize::params(),
       .removed = {{"rotor_speed", rk::rotor_speed_removed}}});
}

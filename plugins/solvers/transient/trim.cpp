// trim: the controls for which the periodic solution meets chosen targets (wind-tunnel trim:
// the shaft fixed, the model's [[controls]] moved).
//
// For controls u the periodic solution comes from march_periodic (the `periodic` analysis'
// march), started from the last converged state; the targets y(u) are period means of a rotor's
// loads (thrust, CT/sigma, hub moments, power, ...) and harmonics of DOFs (flapping 1c, 1s).
// Newton on y(u) = y*: the sensitivity matrix dy/du by forward differences (its columns solved
// in parallel), then Broyden's update while the residual falls (a new matrix when it does not),
// each step limited to `step_limit` per control. Converged when the Newton correction is below
// `tolerance` in every control. Then the controls stay set (AnalysisContext::set_controls) and
// `periodic` writes its usual outputs at the trimmed state; trim_history.csv and trim.csv
// record the iterations and the result.
#include <algorithm>
#include <cmath>
#include <future>
#include <numbers>
#include <thread>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <rotorkit/aero_model.hpp>
#include <rotorkit/analysis.hpp>
#include <rotorkit/numerics/harmonics.hpp>
#include <rotorkit/plugin.hpp>
#include <spdlog/spdlog.h>

#include "initial_trim.hpp"
#include "periodic.hpp"
#include "trim_targets.hpp"

namespace {

using rk_time::parse_target;
using rk_time::rotor_quantities;
using rk_time::rotor_quantity;
using rk_time::Target;

class Trim final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    rk::ParamList p = rk_time::periodic_params();
    for (auto& q : rk::ParamList{
             rk::texts("controls", "the [[controls]] trim moves (empty: all the model's, in their order)").def(std::vector<std::string>{}),
             rk::texts("targets", "what the periodic solution must meet: a rotor quantity's period mean (thrust, h_force, y_force, roll, "
                                  "pitch, torque, power, ct, cq, cp, ct_sigma), a DOF's harmonic \"<dof>:<n>[c|s]\", e.g. \"flap_b1.ry:1c\", or "
                                  "the period mean of a held DOF's reaction \"<node>.<dof>:reaction\" (free flight: the airframe restraint's, zero)")
                 .size(1, 64),
             rk::reals("values", "N, N m, W, 1 or the DOF's unit", "target values, one per target").size(1, 64),
             rk::integer("max_trim_iterations", "1", "trim iterations (periodic solutions at new controls) at most").min(1).def(20L),
             rk::real("control_tolerance", "rad", "converged when the Newton correction of every control is below this").positive().def(1e-6),
             rk::real("step_limit", "rad", "largest change of a control in one iteration").positive().def(0.05),
             rk::real("perturbation", "rad", "control step of the finite-difference sensitivities").positive().def(1e-4),
             rk::text("update", "sensitivity matrix after the first: broyden (rank-one updates, a new one when the residual does not fall) "
                                "or newton (differenced every iteration)")
                 .one_of({"broyden", "newton"})
                 .def(std::string("broyden")),
             rk::text("start", "first controls: estimate (initial_trim's estimate from the model, with its defaults; the model's controls when it "
                               "cannot be made) or model (the controls' values)")
                 .one_of({"estimate", "model"})
                 .def(std::string("estimate")),
         })
      p.push_back(q);
    return p;
  }

  Trim(const rk::Params& p, const rk::BuildContext& ctx)
      : p_(p), periodic_(rk_time::make_periodic(on_orbit(p), ctx)), scheme_(rk_time::scheme_from(p)), newton_(rk_time::newton_from(p)),
        steps_(rk_time::period_steps(p)) {
    const auto names = p.texts("targets");
    const auto values = p.reals("values");
    if (names.size() != values.size())
      throw rk::Error(fmt::format("trim has {} targets and {} values; give one value per target", names.size(), values.size()));
    for (std::size_t i = 0; i < names.size(); ++i) targets_.push_back(parse_target(names[i], values[i]));
    if (!p.text("initial_state").empty()) throw rk::Error("trim starts from the pipeline state; initial_state is not used by it");
  }

  // The outputs at the trimmed state start on the converged orbit, with its accelerations as they
  // are (solving them again at t0 is needless there, and ill-posed with stiff massless parts).
  static rk::Params on_orbit(const rk::Params& p) {
    std::map<std::string, rk::ParamValue> values = p.values();
    std::map<std::string, bool> given;
    for (const auto& [key, _] : values) given[key] = p.given(key);
    values["initial_acceleration"] = std::string("given");
    return rk::Params(std::move(values), std::move(given));
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& base = ctx.system();
    const auto controls = base.controls();
    // The trimmed controls (indices into the model's).
    const std::vector<int> moved = rk_time::moved_controls(controls, p_.texts("controls"), targets_.size(), "trim", "move");
    for (const auto& t : targets_) {
      if (t.harmonic) dof_of(base, t);
      if (t.reaction) held_dof(base, t);
    }
    const int m = static_cast<int>(moved.size());
    Eigen::VectorXd all(static_cast<Eigen::Index>(controls.size()));
    for (std::size_t i = 0; i < controls.size(); ++i) all[static_cast<Eigen::Index>(i)] = controls[i].value;
    auto full = [&](const Eigen::VectorXd& u) {
      Eigen::VectorXd v = all;
      for (int j = 0; j < m; ++j) v[moved[static_cast<std::size_t>(j)]] = u[j];
      return v;
    };
    Eigen::VectorXd u(m), target(m);
    for (int j = 0; j < m; ++j) u[j] = all[moved[static_cast<std::size_t>(j)]], target[j] = targets_[static_cast<std::size_t>(j)].value;
    if (p_.text("start") == "estimate") start_from_estimate(ctx, base, moved, u);

    rk::Table history{"trim_history", {"iteration"}, {}};
    for (int j : moved) history.columns.push_back(controls[static_cast<std::size_t>(j)].name);
    for (const auto& t : targets_) history.columns.push_back(t.text);
    for (const auto& t : targets_) history.columns.push_back("residual " + t.text);
    history.columns.push_back("correction");
    history.columns.push_back("periods");

    const double limit = p_.real("step_limit"), tol = p_.real("control_tolerance");
    const long max_it = p_.integer("max_trim_iterations");
    const bool broyden = p_.text("update") == "broyden";
    // Every failure (no periodic solution at some controls, a singular sensitivity matrix, no
    // convergence) keeps the iterations so far in trim_history.csv.
    Evaluation at;
    try {
      at = evaluate(base, full(u), ctx.state(), true);
      Eigen::MatrixXd J;
      StateSensitivity dS;
      bool fresh = false;
      for (long it = 1;; ++it) {
        const Eigen::VectorXd r = at.y - target;
        if (J.size() == 0 || !broyden) {
          J = sensitivities(base, full, u, at, dS), fresh = true;
          refuse_unmoved(J, controls, moved, u, r);
        }
        const Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
        Eigen::VectorXd du = -lu.solve(r);
        if (!du.allFinite() || lu.rank() < m) {
          history_row(history, it, u, at, r, NAN);
          throw rk::SolverError(fmt::format("trim: the targets do not move independently with the controls (sensitivity matrix of rank {} "
                                            "for {} controls); {}",
                                            lu.rank(), m, describe(controls, moved, u, r)));
        }
        const double correction = du.cwiseAbs().maxCoeff();
        history_row(history, it, u, at, r, correction);
        ctx.progress(fmt::format("trim: iteration {}, correction {:.3e} rad, {}", it, correction, describe(controls, moved, u, r)));
        if (correction <= tol) break;
        if (it >= max_it)
          throw rk::SolverError(fmt::format("trim did not converge in {} iterations (last correction {:.3e} rad, tolerance {:.1e}): {}", max_it,
                                            correction, tol, describe(controls, moved, u, r)));
        if (correction > limit) du *= limit / correction;
        const Eigen::VectorXd u_next = u + du;
        Evaluation next = evaluate(base, full(u_next), predicted(at.state, dS, du), false);
        if (broyden) {
          // Broyden's rank-one update; a residual that does not fall asks for a new matrix.
          J += (next.y - at.y - J * du) * du.transpose() / du.squaredNorm();
          if (!fresh && (next.y - target).norm() >= r.norm()) J.resize(0, 0);
          fresh = false;
        }
        u = u_next, at = std::move(next);
      }
    } catch (const rk::SolverError&) {
      ctx.output().write_table(history);
      throw;
    }
    ctx.output().write_table(history);
    ctx.output().write_table(result(controls, moved, u, at, target));
    // The trimmed state: the controls stay set, and `periodic` writes its outputs there.
    ctx.set_controls(full(u));
    ctx.state() = at.state;
    periodic_->run(ctx);
  }

 private:
  struct Evaluation {
    Eigen::VectorXd y;
    rk::SystemState state;  // the converged period's end
    long periods = 0;
    std::vector<rk::RotorAeroLoads> rotors;  // period means of each rotor's loads
  };

  // The initial trim estimate (initial_trim.cpp) as the first controls; where the model does not
  // give what it needs (or it fails), the model's controls, said in the log.
  void start_from_estimate(rk::AnalysisContext& ctx, const rk::System& base, const std::vector<int>& moved, Eigen::VectorXd& u) const {
    try {
      const rk_time::TrimEstimate est = rk_time::estimate_trim(base, rk::Params::from(rk_time::estimate_params(), {}), moved, targets_, p_.text("rotor"));
      for (const auto& n : est.notes) spdlog::debug("trim: estimate: {}", n);
      u = est.controls;
      ctx.progress(fmt::format("trim: starting from the initial estimate [{:.6g}] (theta_75 {:.3f} deg, CT/sigma {:.4f})", fmt::join(u, ", "),
                               est.theta75 * 180 / std::numbers::pi, est.response.ct / est.model.solidity));
    } catch (const rk::Error& e) {
      spdlog::warn("trim: starting from the model's controls, no initial estimate: {}", e.what());
    }
  }

  // The full DOF of a reaction target: a node DOF whose value is held (prescribed).
  static int held_dof(const rk::System& sys, const Target& t) {
    const auto dot = t.quantity.rfind('.');
    const std::string node = t.quantity.substr(0, dot), dof = t.quantity.substr(dot + 1);
    const int n = rk_time::node_index(sys, node);
    if (n < 0) throw rk::Error(fmt::format("trim target '{}': the model has no node '{}'", t.text, node));
    const rk::NodeKind kind = sys.nodes()[static_cast<std::size_t>(n)].kind;
    for (int d = 0; d < rk::dof_count(kind); ++d)
      if (rk::dof_name(kind, d) == dof) {
        const int full = sys.full_index(n, d);
        if (sys.independent_of(full) >= 0)
          throw rk::Error(fmt::format("trim target '{}': {} is free, not held: a reaction target needs the DOF fixed (e.g. the airframe "
                                      "restrained by a fix constraint, whose reactions free-flight trim drives to zero)",
                                      t.text, t.quantity));
        return full;
      }
    throw rk::Error(fmt::format("trim target '{}': node '{}' has no DOF '{}'", t.text, node, dof));
  }

  int dof_of(const rk::System& sys, const Target& t) const {
    const auto& labels = sys.dof_labels();
    const auto it = std::find(labels.begin(), labels.end(), t.quantity);
    if (it == labels.end()) throw rk::Error(fmt::format("trim target '{}': the model has no independent DOF '{}'", t.text, t.quantity));
    return static_cast<int>(it - labels.begin());
  }

  // The periodic solution at controls `u` from state `from`, and the targets there.
  // `loose`: the sensitivities' columns, which need a few digits of a difference, stop at 100 x
  // periodicity_tolerance (Newton and Broyden converge with an inexact matrix; the main path does not
  // loosen, so the trimmed state is as periodic as asked).
  Evaluation evaluate(const rk::System& base, const Eigen::VectorXd& u, const rk::SystemState& from, bool first, bool loose = false) const {
    const std::shared_ptr<const rk::System> sys = base.at_controls(u);
    const double period = rk_time::period_of(*sys, p_);
    rk_time::Integrator integ(*sys, scheme_, newton_);
    rk::SystemState s = from;
    if (s.q.size() != sys->size()) s.resize(sys->size());
    integ.start(s, first && p_.text("initial_acceleration") == "equilibrium");
    std::vector<rk::SystemState> states;
    const auto march = rk_time::march_periodic(
        *sys, integ, period, steps_, p_.real("periodicity_tolerance") * (loose ? 100.0 : 1.0), p_.integer("max_periods"),
        [&](const rk::SystemState& st) { states.assign(1, st); }, [&](const rk::SystemState& st) { states.push_back(st); },
        [](long, double, double) {});
    if (!march.converged)
      throw rk::SolverError(fmt::format("trim: the response at controls [{:.6g}] did not become periodic in {} periods (last change {:.3e})",
                                        fmt::join(u, ", "), march.periods, march.change));
    Evaluation e;
    e.state = integ.state(), e.periods = march.periods;
    // Period means over the N samples (the endpoint repeats the start and is left out).
    const std::size_t N = states.size() - 1;
    for (std::size_t k = 0; k < N; ++k) {
      rk::AeroLoads loads;
      sys->aero_loads(states[k], loads);
      if (e.rotors.empty()) e.rotors.resize(loads.rotors.size());
      for (std::size_t i = 0; i < loads.rotors.size(); ++i) {
        rk::RotorAeroLoads& a = e.rotors[i];
        const rk::RotorAeroLoads& b = loads.rotors[i];
        a.name = b.name, a.solidity = b.solidity;
        for (const auto& q : rotor_quantities) a.*q.field += b.*q.field / static_cast<double>(N);
      }
    }
    const double omega = 2 * std::numbers::pi / period;
    std::vector<double> t(states.size());
    for (std::size_t k = 0; k < states.size(); ++k) t[k] = states[k].time;
    e.y.resize(static_cast<Eigen::Index>(targets_.size()));
    for (std::size_t i = 0; i < targets_.size(); ++i) {
      const Target& tg = targets_[i];
      if (tg.reaction) {
        // The reaction's period mean (the support's force or moment there: R_full at a held DOF).
        const int full = held_dof(*sys, tg);
        double mean = 0.0;
        for (std::size_t k = 0; k < N; ++k) mean += sys->full_residual(states[k])[full] / static_cast<double>(N);
        e.y[static_cast<Eigen::Index>(i)] = mean;
      } else if (tg.harmonic) {
        const int d = dof_of(*sys, tg);
        std::vector<double> x(states.size());
        for (std::size_t k = 0; k < states.size(); ++k) x[k] = states[k].q[d];
        const rk::Harmonic a = rk::harmonic(t, x, N, tg.order, omega);
        e.y[static_cast<Eigen::Index>(i)] = tg.sine ? a.sine : a.cosine;
      } else {
        e.y[static_cast<Eigen::Index>(i)] = rotor_of(e).*rotor_quantity(tg.quantity)->field;
      }
    }
    return e;
  }

  // The rotor the rotor targets refer to: `rotor`, or the model's only rotor with airloads.
  const rk::RotorAeroLoads& rotor_of(const Evaluation& e) const {
    const std::string& name = p_.text("rotor");
    if (e.rotors.empty()) throw rk::Error("trim: a rotor target needs a rotor with airloads ([[subsystems.aero]] with an airloads model)");
    if (name.empty()) {
      if (e.rotors.size() > 1) throw rk::Error("trim: the model has several rotors with airloads; name the one the targets refer to (rotor)");
      return e.rotors.front();
    }
    for (const auto& r : e.rotors)
      if (r.name == name) return r;
    throw rk::Error(fmt::format("trim: rotor '{}' has no airloads", name));
  }

  // dy/du by forward differences, the columns' periodic solutions in parallel.
  // The periodic state's derivative by each control, from the same columns: the next evaluation
  // starts from at.state + dS du, near its periodic solution (fewer periods to converge).
  struct StateSensitivity {
    std::vector<rk::SystemState> columns;  // d(state)/du_j (q, q', q'' parts; time unused)
  };

  template <class Full>
  Eigen::MatrixXd sensitivities(const rk::System& base, const Full& full, const Eigen::VectorXd& u, const Evaluation& at,
                                StateSensitivity& dS) const {
    const int m = static_cast<int>(u.size());
    const double h = p_.real("perturbation");
    Eigen::MatrixXd J(at.y.size(), m);
    std::vector<std::future<Evaluation>> columns;
    const bool parallel = std::thread::hardware_concurrency() > 1;
    for (int j = 0; j < m; ++j) {
      Eigen::VectorXd up = u;
      up[j] += h;
      auto work = [this, &base, &at, v = full(up)] { return evaluate(base, v, at.state, false, true); };
      columns.push_back(std::async(parallel ? std::launch::async : std::launch::deferred, work));
    }
    dS.columns.assign(static_cast<std::size_t>(m), at.state);
    for (int j = 0; j < m; ++j) {
      const Evaluation e = columns[static_cast<std::size_t>(j)].get();
      J.col(j) = (e.y - at.y) / h;
      rk::SystemState& d = dS.columns[static_cast<std::size_t>(j)];
      d.q = (e.state.q - at.state.q) / h, d.qd = (e.state.qd - at.state.qd) / h, d.qdd = (e.state.qdd - at.state.qdd) / h;
    }
    return J;
  }

  // at.state moved to first order by the controls' change du (the state sensitivities of the last
  // differenced matrix; the state itself when there are none).
  static rk::SystemState predicted(const rk::SystemState& s, const StateSensitivity& dS, const Eigen::VectorXd& du) {
    rk::SystemState out = s;
    if (dS.columns.size() != static_cast<std::size_t>(du.size())) return out;
    for (std::size_t j = 0; j < dS.columns.size(); ++j) {
      const double d = du[static_cast<Eigen::Index>(j)];
      out.q += d * dS.columns[j].q, out.qd += d * dS.columns[j].qd, out.qdd += d * dS.columns[j].qdd;
    }
    return out;
  }

  // A target that no control moves, or a control that moves no target (a zero row or column of
  // the differenced sensitivities, against 1e-12 of the largest entry), named before Newton
  // fails on the singular matrix.
  void refuse_unmoved(const Eigen::MatrixXd& J, const std::vector<rk::ControlInfo>& controls, const std::vector<int>& moved,
                      const Eigen::VectorXd& u, const Eigen::VectorXd& r) const {
    const double scale = J.cwiseAbs().maxCoeff();
    for (Eigen::Index i = 0; i < J.rows(); ++i)
      if (J.row(i).cwiseAbs().maxCoeff() <= 1e-12 * scale)
        throw rk::SolverError(fmt::format("trim: target '{}' does not move with any of the controls it is given (its sensitivity to each is "
                                          "zero): give a control that moves it; {}",
                                          targets_[static_cast<std::size_t>(i)].text, describe(controls, moved, u, r)));
    for (Eigen::Index j = 0; j < J.cols(); ++j)
      if (J.col(j).cwiseAbs().maxCoeff() <= 1e-12 * scale)
        throw rk::SolverError(fmt::format("trim: control '{}' moves none of the targets: give a target it moves; {}",
                                          controls[static_cast<std::size_t>(moved[static_cast<std::size_t>(j)])].name,
                                          describe(controls, moved, u, r)));
  }

  static std::string describe(const std::vector<rk::ControlInfo>& controls, const std::vector<int>& moved, const Eigen::VectorXd& u,
                              const Eigen::VectorXd& r) {
    std::string s = "controls";
    for (std::size_t j = 0; j < moved.size(); ++j)
      s += fmt::format(" {} = {:.6g}", controls[static_cast<std::size_t>(moved[j])].name, u[static_cast<Eigen::Index>(j)]);
    s += fmt::format(", residuals [{:.3e}]", fmt::join(r, ", "));
    return s;
  }

  void history_row(rk::Table& tab, long it, const Eigen::VectorXd& u, const Evaluation& at, const Eigen::VectorXd& r, double correction) const {
    std::vector<rk::Table::Cell> row{it};
    for (double v : u) row.push_back(v);
    for (double v : at.y) row.push_back(v);
    for (double v : r) row.push_back(v);
    row.push_back(correction);
    row.push_back(at.periods);
    tab.add(std::move(row));
  }

  rk::Table result(const std::vector<rk::ControlInfo>& controls, const std::vector<int>& moved,
                   const Eigen::VectorXd& u, const Evaluation& at, const Eigen::VectorXd& target) const {
    rk::Table tab{"trim", {"quantity", "value", "target", "residual"}, {}};
    for (std::size_t j = 0; j < moved.size(); ++j)
      tab.add({"control " + controls[static_cast<std::size_t>(moved[j])].name, u[static_cast<Eigen::Index>(j)], std::string(), std::string()});
    for (std::size_t i = 0; i < targets_.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      tab.add({"target " + targets_[i].text, at.y[k], target[k], at.y[k] - target[k]});
    }
    for (const auto& r : at.rotors)
      for (const auto& q : rotor_quantities) tab.add({r.name + " " + q.name, r.*q.field, std::string(), std::string()});
    return tab;
  }

  rk::Params p_;
  std::unique_ptr<rk::Analysis> periodic_;  // writes the outputs at the trimmed state
  rk_time::Scheme scheme_;
  rk_time::NewtonSettings newton_;
  long steps_ = 0;
  std::vector<Target> targets_;
};

}  // namespace

void rk_time::register_trim(rk::Registry& registry) {
  registry.add<rk::Analysis, Trim>({.name = "trim",
                                    .summary = "trim: the controls (and attitudes) for which the periodic solution meets rotor-load, flapping or "
                                               "airframe-reaction targets (wind tunnel or free flight)",
                                    .params = Trim::params()});
  rk_time::register_initial_trim(registry);
}

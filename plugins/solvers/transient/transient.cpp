// Time-domain analyses on the assembled residual:
//   transient: nonlinear transient response from the pipeline state (e.g. a static equilibrium),
//              a state file, or given initial values; time histories of chosen DOFs.
//   periodic:  periodic steady state, integrating period after period (revolution after
//              revolution) until the state at the same azimuth repeats; harmonics of the outputs.
// Both use the generalized-alpha / HHT-alpha / Newmark integrator of integrator.cpp.
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <fmt/format.h>
#include <rotorkit/numerics/aero_output.hpp>
#include <rotorkit/analysis.hpp>
#include <rotorkit/numerics/blade_loads.hpp>
#include <rotorkit/numerics/harmonics.hpp>
#include <rotorkit/plot.hpp>
#include <rotorkit/plugin.hpp>
#include <rotorkit/rotor.hpp>
#include <rotorkit/vtk.hpp>

#include "integrator.hpp"
#include "periodic.hpp"

namespace {

using rk_time::Integrator;

// The time-history table and its plots, shared by both analyses; and the loads engineers read
// along them (rotorkit/numerics/aero_output.hpp, rotorkit/numerics/blade_loads.hpp): transient records the airloads
// at every output step; periodic (deferred_loads) keeps the states of the period and, once the
// period has converged, records its airloads and blade internal loads.
struct History {
  std::vector<int> dofs;
  bool rates = false;
  std::vector<double> t;
  std::vector<std::vector<double>> q, qd, qdd;  // per channel
  const rk::System& model;
  rk::AeroOutput aero;
  bool deferred_loads = false;
  bool blades = false;                  // the model has rotor blades (blade_loads)
  std::vector<rk::SystemState> states;  // deferred_loads: the period's states
  // Vibration (periodic's vibration_nodes): the full DOF of each node's ux, uy, uz and its
  // acceleration at every recorded time.
  std::vector<int> accel_dofs;
  std::vector<std::vector<double>> accel;

  History(const rk::System& s, const rk::Params& p)
      : dofs(rk_time::channels(s, p.texts("outputs"))), rates(p.flag("rates")), model(s), aero(s), blades(!s.blade_nodes().empty()) {
    q.resize(dofs.size()), qd.resize(dofs.size()), qdd.resize(dofs.size());
  }
  void record(const rk::SystemState& s) {
    t.push_back(s.time);
    for (std::size_t c = 0; c < dofs.size(); ++c) {
      q[c].push_back(s.q[dofs[c]]);
      if (rates) qd[c].push_back(s.qd[dofs[c]]), qdd[c].push_back(s.qdd[dofs[c]]);
    }
    if (!accel_dofs.empty()) {
      const Eigen::VectorXd a = model.expand(s.qdd, true);
      for (std::size_t c = 0; c < accel_dofs.size(); ++c) accel[c].push_back(a[accel_dofs[c]]);
    }
    if (deferred_loads) {
      if (aero.active() || blades) states.push_back(s);
    } else {
      aero.record(model, s);
    }
  }
  void clear() {
    t.clear();
    for (auto* v : {&q, &qd, &qdd, &accel})
      for (auto& c : *v) c.clear();
    states.clear();
  }
  // The loads tables (and with `plots` their SVG plots, "<prefix>_<rotor>_*.svg"). Periodic
  // (deferred_loads, `period` > 0): acp_loads, rotor_loads, rotor_harmonics and blade_loads over
  // the converged period; transient: acp_loads and rotor_loads as recorded.
  void write_loads(rk::AnalysisContext& ctx, const std::string& prefix, double period, bool plots) {
    if (deferred_loads) {
      aero.clear();
      for (const auto& s : states) aero.record(model, s);
      rk::BladeLoadsTable blade_loads;
      try {
        bool any = false;
        for (const auto& s : states) any = blade_loads.record(model, s) || any;
        if (any) ctx.output().write_table(blade_loads.table);
      } catch (const rk::SolverError&) {
        throw;
      } catch (const rk::Error& e) {  // a System without per-element residuals
        ctx.progress(fmt::format("{}: blade loads not written: {}", prefix, e.what()));
      }
    }
    if (!aero.active()) return;
    aero.write_tables(ctx.output());
    if (deferred_loads && period > 0) {
      std::vector<std::string> notes;
      const rk::Table harmonics = aero.harmonics(period, &notes);
      for (const auto& n : notes) ctx.progress(fmt::format("{}: {}", prefix, n));
      if (!harmonics.rows.empty()) ctx.output().write_table(harmonics);
    }
    if (plots && deferred_loads) aero.write_plots(ctx.output(), prefix);
  }
  rk::Table table(const rk::System& sys, const std::string& name) const {
    rk::Table tab{name, {"time"}, {}};
    for (int d : dofs) tab.columns.push_back(sys.dof_labels()[d]);
    if (rates)
      for (int d : dofs) tab.columns.push_back(sys.dof_labels()[d] + ".rate"), tab.columns.push_back(sys.dof_labels()[d] + ".accel");
    for (std::size_t i = 0; i < t.size(); ++i) {
      std::vector<rk::Table::Cell> row{t[i]};
      for (std::size_t c = 0; c < dofs.size(); ++c) row.push_back(q[c][i]);
      if (rates)
        for (std::size_t c = 0; c < dofs.size(); ++c) row.push_back(qd[c][i]), row.push_back(qdd[c][i]);
      tab.add(std::move(row));
    }
    return tab;
  }
  void plots(rk::AnalysisContext& ctx, const std::string& prefix, const std::string& title) const {
    const auto& sys = ctx.system();
    for (std::size_t c = 0; c < dofs.size(); ++c) {
      const std::string& label = sys.dof_labels()[dofs[c]];
      rk::Plot plot{fmt::format("{}: {}", title, label), "time (s)", label, {{label, t, q[c]}}};
      ctx.output().write_file(fmt::format("{}_{}.svg", prefix, label), plot.svg());
    }
  }
};

rk::Table stats_table(const rk_time::Stats& s, double wall) {
  const double steps = std::max<double>(1.0, static_cast<double>(s.steps));
  return rk::Table{"transient_stats",
                   {"steps", "substeps", "retries", "newton_iterations", "jacobian_evaluations", "residual_evaluations", "factorizations",
                    "factorizations_reused", "iterations_per_step", "factorizations_per_step", "wall_s", "steps_per_s"},
                   {{s.steps, s.substeps, s.retries, s.newton_iterations, s.jacobian_evaluations, s.residual_evaluations,
                     s.factorizations, s.factorizations_skipped, s.newton_iterations / steps, s.factorizations / steps, wall,
                     wall > 0 ? steps / wall : 0.0}}};
}

// Start state: a state file, or the pipeline state with overrides.
void start(Integrator& integ, rk::AnalysisContext& ctx, const rk::Params& p, const std::string& file) {
  const rk::System& sys = ctx.system();
  if (!file.empty()) {
    if (p.given("set_dofs")) throw rk::Error("initial_state and set_dofs exclude each other: a restart takes the whole state from the file");
    auto saved = rk_time::read_state_file(sys, file);
    integ.start(saved.state, false);
    if (saved.has_clock) integ.restore_clock(saved.clock);
    if (saved.has_matrix && p.text("newton") == "modified") integ.restore_matrix(saved.matrix_point, saved.matrix_step);
    return;
  }
  rk::SystemState s = ctx.state();
  if (s.q.size() != sys.size()) s.resize(sys.size());
  rk_time::apply_overrides(sys, p, s);
  integ.start(s, p.text("initial_acceleration") == "equilibrium");
}

double start_time(rk::AnalysisContext& ctx, const std::string& file) {
  return file.empty() ? ctx.state().time : rk_time::read_state_file(ctx.system(), file).state.time;
}

// ParaView output of a time integration (transient's paraview = true): the deformed structure
// at every output step, paraview/transient/step_NNNNNN.vtu (point data displacement and rotation,
// the full DOFs' values), collected by paraview/transient.pvd (timestep: the time in s).
struct ParaviewSeries {
  rk::vtk::Structure structure;
  std::vector<rk::vtk::SeriesEntry> steps;
  explicit ParaviewSeries(const rk::System& sys) : structure(rk::vtk::structure(sys)) {}
  void record(rk::AnalysisContext& ctx, const rk::System& sys, const rk::SystemState& s) {
    rk::vtk::set_motion(structure, sys, sys.expand(s.q));
    const std::string file = fmt::format("transient/step_{:06}.vtu", steps.size());
    ctx.output().write_file("paraview/" + file, rk::vtk::vtu(structure.grid));
    steps.push_back({s.time, file});
  }
  void finish(rk::AnalysisContext& ctx) const {
    ctx.output().write_file("paraview/structure.vtu", rk::vtk::vtu(rk::vtk::structure(ctx.system()).grid));
    ctx.output().write_file("paraview/transient.pvd", rk::vtk::pvd(steps));
  }
};

class Transient final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    rk::ParamList p = {
        rk::real("time_step", "s", "fixed time step (or give azimuth_step_deg)").non_negative().def(0.0),
        rk::real("azimuth_step_deg", "deg", "fixed step as an azimuth increment of the model's rotor subsystem (at its omega)")
            .non_negative()
            .max(360.0)
            .def(0.0),
        rk::integer("steps", "1", "number of steps (or give end_time or revolutions)").min(0).def(0L),
        rk::real("end_time", "s", "time to integrate to").def(0.0),
        rk::real("revolutions", "1", "revolutions of the model's rotor subsystem to integrate (at its omega)").non_negative().def(0.0),
        rk::rotor_choice("turns azimuth_step_deg and revolutions into time"),
        rk::integer("output_every", "1", "write every n-th step to the time histories").min(1).def(1L),
        rk::flag("paraview", "also write the deformed structure at every output step for ParaView: paraview/transient.pvd (docs/paraview.md)")
            .def(false),
    };
    for (auto& s : rk_time::scheme_params()) p.push_back(s);
    return p;
  }

  Transient(const rk::Params& p, const rk::BuildContext& ctx)
      : p_(p), scheme_(rk_time::scheme_from(p)), newton_(rk_time::newton_from(p)),
        state_file_(p.text("initial_state").empty() ? std::string() : ctx.resolve_path(p.text("initial_state")).string()) {
    const double dt = p.real("time_step"), az = p.real("azimuth_step_deg");
    if ((dt > 0) == (az > 0)) throw rk::Error("give exactly one of time_step and azimuth_step_deg");
    // end_time at its default (0, which `rotorkit export` writes) is not given: no run ends at 0.
    const int ends = (p.integer("steps") > 0) + (p.real("end_time") != 0.0) + (p.real("revolutions") > 0);
    if (ends != 1) throw rk::Error("give exactly one of steps, end_time and revolutions");
    if (!p.text("rotor").empty() && az == 0 && p.real("revolutions") == 0)
      throw rk::Error("rotor is for azimuth_step_deg and revolutions (its speed turns them into time); neither is given");
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    // Azimuth steps and revolutions are of the rotor subsystem, at its omega.
    const double az = p_.real("azimuth_step_deg");
    const double omega = az > 0 || p_.real("revolutions") > 0 ? rotor_speed(sys) : 0.0;
    h_ = az > 0 ? az * std::numbers::pi / 180.0 / omega : p_.real("time_step");
    long steps = p_.integer("steps");
    if (p_.real("end_time") != 0.0) {
      const double t_start = start_time(ctx, state_file_);
      // An end before the start is that, whatever the step (-1e308 would read as too many steps).
      if (!(p_.real("end_time") > t_start))
        throw rk::Error(fmt::format("end_time {} s is not after the start time {} s", p_.real("end_time"), t_start));
      steps = step_count((p_.real("end_time") - t_start) / h_, fmt::format("from the start time {} s to end_time {} s", t_start, p_.real("end_time")));
      if (steps <= 0)
        throw rk::Error(fmt::format("end_time {} s is not after the start time {} s by a step ({} s)", p_.real("end_time"), t_start, h_));
    } else if (p_.real("revolutions") > 0) {
      steps = step_count(p_.real("revolutions") * 2 * std::numbers::pi / omega / h_, fmt::format("for {} revolutions", p_.real("revolutions")));
    }
    if (static_cast<double>(steps) > max_steps) throw rk::Error(fmt::format("steps = {} is more than the {:g} steps a run may take", steps, max_steps));
    History hist(sys, p_);
    Integrator integ(sys, scheme_, newton_);
    const auto t0 = std::chrono::steady_clock::now();
    start(integ, ctx, p_, state_file_);
    std::optional<ParaviewSeries> paraview;
    if (p_.flag("paraview")) paraview.emplace(sys);
    auto record = [&] {
      hist.record(integ.state());
      if (paraview) paraview->record(ctx, sys, integ.state());
    };
    record();
    const long every = p_.integer("output_every");
    auto finish = [&](bool ok) {
      if (paraview) paraview->finish(ctx);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ctx.output().write_table(hist.table(sys, "time_history"));
      ctx.output().write_table(stats_table(integ.stats(), wall));
      ctx.output().write_file("final_state.csv", rk_time::state_file(sys, integ));
      hist.write_loads(ctx, "transient", 0.0, false);
      if (ok && p_.flag("plots")) hist.plots(ctx, "time", "transient");
    };
    for (long n = 1; n <= steps; ++n) {
      try {
        integ.advance(h_);
      } catch (const rk::SolverError&) {
        finish(false);  // what was integrated so far is written before the failure is reported
        throw;
      }
      if (n % every == 0 || n == steps) record();
      if (steps >= 10 && n % (steps / 10) == 0)
        ctx.progress(fmt::format("transient: step {}/{}, t = {:.6g} s, {} Newton iterations so far", n, steps, integ.state().time,
                                 integ.stats().newton_iterations));
    }
    finish(true);
    ctx.state() = integ.state();
  }

 private:
  // More steps than this are a mistake of units or of a number (a run of 1e10 steps would take days).
  static constexpr double max_steps = 1e10;

  // The whole number of steps of the time step h_ in `n` steps' worth of time (`span` says which
  // time), refused with the count and the step when it is not a number a run can take.
  long step_count(double n, const std::string& span) const {
    if (!(std::abs(n) <= max_steps))
      throw rk::Error(fmt::format("a time step of {} s {} is {}, more than the {:g} a run may take; give a larger time step or a shorter time", h_,
                                  span, std::isfinite(n) ? fmt::format("{:.3g} steps", n) : std::string("too many steps to count"), max_steps));
    return std::lround(n);
  }

  // Speed of the rotor subsystem that azimuth_step_deg and revolutions refer to.
  double rotor_speed(const rk::System& sys) const {
    const auto r = rk::analysis_rotor(sys, p_.text("rotor"));
    const char* what = p_.real("azimuth_step_deg") > 0 ? "azimuth_step_deg" : "revolutions";
    if (!r) throw rk::Error(fmt::format("{} needs a rotor subsystem whose speed turns it into time; the model has none (give time_step or steps)", what));
    if (r->omega == 0.0) throw rk::Error(fmt::format("{} needs a turning rotor; rotor '{}' has omega = 0", what, r->name));
    return std::abs(r->omega);
  }

  rk::Params p_;
  rk_time::Scheme scheme_;
  rk_time::NewtonSettings newton_;
  std::string state_file_;
  double h_ = 0.0;
};

}  // namespace

long rk_time::period_steps(const rk::Params& p) {
  const long n = p.integer("steps_per_period");
  const double az = p.real("azimuth_step_deg");
  if ((n > 0) == (az > 0)) throw rk::Error("give exactly one of steps_per_period and azimuth_step_deg");
  if (az <= 0) return n;
  const double k = 360.0 / az;
  if (std::abs(k - std::round(k)) > 1e-9 * k) throw rk::Error(fmt::format("azimuth_step_deg = {} does not divide 360 degrees", az));
  return std::lround(k);
}

double rk_time::period_of(const rk::System& sys, const rk::Params& p) {
  if (p.real("period") > 0) return p.real("period");
  const auto r = rk::analysis_rotor(sys, p.text("rotor"));
  if (!r) throw rk::Error("give the period: the model has no rotor subsystem whose revolution would set it");
  if (r->omega == 0.0) throw rk::Error(fmt::format("rotor '{}' does not turn (omega = 0): give the period", r->name));
  return 2 * std::numbers::pi / std::abs(r->omega);
}

namespace {

class Periodic final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    rk::ParamList p = {
        rk::real("period", "s", "period of the forcing (0: one revolution 2 pi / omega of the model's rotor subsystem)").non_negative().def(0.0),
        rk::rotor_choice("sets the period when period = 0"),
        rk::integer("steps_per_period", "1", "steps per period (or give azimuth_step_deg)").min(0).def(0L),
        rk::real("azimuth_step_deg", "deg", "step as an azimuth increment; must divide 360").non_negative().max(360.0).def(0.0),
        rk::real("periodicity_tolerance", "1", "converged when the state at the same azimuth changes by less than this (relative) over a period")
            .positive()
            .def(1e-8),
        rk::integer("max_periods", "1", "periods integrated at most").min(1).def(500L),
        rk::integer("harmonics", "1", "highest harmonic written to harmonics.csv and vibration.csv").min(0).def(6L),
        rk::node_names("vibration_nodes", "six-DOF nodes of the fixed frame (airframe) whose acceleration harmonics vibration.csv gives")
            .def(std::vector<std::string>{}),
    };
    for (auto& s : rk_time::scheme_params()) p.push_back(s);
    return p;
  }

  Periodic(const rk::Params& p, const rk::BuildContext& ctx)
      : p_(p), scheme_(rk_time::scheme_from(p)), newton_(rk_time::newton_from(p)),
        state_file_(p.text("initial_state").empty() ? std::string() : ctx.resolve_path(p.text("initial_state")).string()) {
    if (p.real("period") > 0 && !p.text("rotor").empty()) throw rk::Error("give period or rotor, not both (rotor: one revolution of it is the period)");
    steps_ = rk_time::period_steps(p);
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    const double period = rk_time::period_of(sys, p_);
    const double omega = 2 * std::numbers::pi / period;
    History hist(sys, p_);
    hist.deferred_loads = true;  // the loads of the converged period only
    vibration_channels(sys, hist);
    Integrator integ(sys, scheme_, newton_);
    const auto t0 = std::chrono::steady_clock::now();
    start(integ, ctx, p_, state_file_);
    rk::Table conv{"periodic_convergence", {"period", "time", "change"}, {}};
    const double tol = p_.real("periodicity_tolerance");
    const long max_periods = p_.integer("max_periods");
    auto finish = [&] {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ctx.output().write_table(conv);
      ctx.output().write_table(hist.table(sys, "periodic_response"));
      ctx.output().write_table(stats_table(integ.stats(), wall));
      ctx.output().write_file("final_state.csv", rk_time::state_file(sys, integ));
    };
    rk_time::PeriodicMarch march;
    try {
      march = rk_time::march_periodic(
          sys, integ, period, steps_, tol, max_periods, [&](const rk::SystemState& s) { hist.clear(), hist.record(s); },
          [&](const rk::SystemState& s) { hist.record(s); },
          [&](long k, double time, double change) {
            conv.add({k, time, change});
            ctx.progress(fmt::format("periodic: period {}, change {:.3e}", k, change));
          });
    } catch (const rk::SolverError&) {
      finish();
      throw;
    }
    const bool converged = march.converged;
    const double change = march.change;
    finish();
    if (!converged)
      throw rk::SolverError(fmt::format("the response did not become periodic in {} periods: the last per-period change is {:.3e} "
                                        "(periodicity_tolerance {:.1e}); raise max_periods, or the motion is not periodic (unstable or chaotic)",
                                        max_periods, change, tol));
    write_harmonics(ctx, hist, omega);
    write_vibration(ctx, hist, omega);
    hist.write_loads(ctx, "periodic", period, p_.flag("plots"));
    if (p_.flag("plots")) hist.plots(ctx, "periodic", "periodic response");
    ctx.state() = integ.state();
  }

 private:
  // x(psi) = a0 + sum_n [a_n cos(n psi) + b_n sin(n psi)] = sum_n A_n cos(n psi + phi_n), psi = Omega t.
  // From the N samples of one period (the endpoint repeats the start and is left out): exact for
  // trigonometric polynomials up to harmonic N/2 - 1.
  void write_harmonics(rk::AnalysisContext& ctx, const History& hist, double omega) const {
    const auto& sys = ctx.system();
    rk::Table tab{"harmonics", {"dof", "harmonic", "cosine", "sine", "amplitude", "phase_deg"}, {}};
    const std::size_t N = hist.t.size() - 1;
    const long H = std::min<long>(p_.integer("harmonics"), rk::highest_harmonic(N));
    for (std::size_t c = 0; c < hist.dofs.size(); ++c) {
      for (long n = 0; n <= H; ++n) {
        const rk::Harmonic a = rk::harmonic(hist.t, hist.q[c], N, n, omega);
        tab.add({sys.dof_labels()[hist.dofs[c]], n, a.cosine, a.sine, a.amplitude(), a.phase_deg()});
      }
    }
    ctx.output().write_table(tab);
  }

  // The translations of each vibration node: six-DOF nodes of the fixed frame, whose DOF axes are
  // the fixed (airframe) axes.
  void vibration_channels(const rk::System& sys, History& hist) const {
    for (const auto& name : p_.texts("vibration_nodes")) {
      const int node = rk_time::node_index(sys, name);
      if (node < 0) throw rk::Error(fmt::format("vibration_nodes: the model has no node '{}'", name));
      const rk::NodeInfo& info = sys.nodes()[node];
      if (info.kind != rk::NodeKind::six_dof || info.frame != "global")
        throw rk::Error(fmt::format("vibration_nodes: '{}' is {}; name six-DOF nodes of the fixed frame (the airframe)", name,
                                    info.kind != rk::NodeKind::six_dof ? "a scalar node" : "in the rotating frame '" + info.frame + "'"));
      for (int d = 0; d < 3; ++d) hist.accel_dofs.push_back(sys.full_index(node, d));
    }
    hist.accel.resize(hist.accel_dofs.size());
  }

  // vibration.csv: harmonics n = 1 .. `harmonics` of each vibration node's acceleration along the
  // fixed axes x, y, z over the converged period (N/rev for an N-bladed rotor's period), in m/s^2
  // and in g (9.80665 m/s^2); a(t) = sum_n A_n cos(n Omega t + phi_n).
  void write_vibration(rk::AnalysisContext& ctx, const History& hist, double omega) const {
    if (hist.accel_dofs.empty()) return;
    constexpr double g = 9.80665;
    const auto& names = p_.texts("vibration_nodes");
    rk::Table tab{"vibration", {"node", "direction", "harmonic", "cosine_m_per_s2", "sine_m_per_s2", "amplitude_m_per_s2", "amplitude_g", "phase_deg"}, {}};
    const std::size_t N = hist.t.size() - 1;
    const long H = std::min<long>(p_.integer("harmonics"), rk::highest_harmonic(N));
    for (std::size_t c = 0; c < hist.accel_dofs.size(); ++c) {
      for (long n = 1; n <= H; ++n) {
        const rk::Harmonic a = rk::harmonic(hist.t, hist.accel[c], N, n, omega);
        tab.add({names[c / 3], std::string(1, "xyz"[c % 3]), n, a.cosine, a.sine, a.amplitude(), a.amplitude() / g, a.phase_deg()});
      }
    }
    ctx.output().write_table(tab);
  }

  rk::Params p_;
  rk_time::Scheme scheme_;
  rk_time::NewtonSettings newton_;
  std::string state_file_;
  long steps_ = 0;
};

const char* transient_example = R"(
[[nodes]]
name = "pivot"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "pivot"
mass = 2.0
[[elements]]
type = "spring"
nodes = ["pivot"]
k = 800.0
[[elements]]
type = "damper"
nodes = ["pivot"]
c = 4.0
[[analyses]]
type = "transient"
time_step = 0.005
steps = 200
set_dofs = ["pivot.q"]
set_q = [0.1]
)";

const char* periodic_example = R"(
[[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = 1.0
[[elements]]
type = "spring"
nodes = ["a"]
k = 39.47841760435743
[[elements]]
type = "damper"
nodes = ["a"]
c = 2.0
[[analyses]]
type = "periodic"
period = 1.0
steps_per_period = 100
)";

}  // namespace

rk::ParamList rk_time::periodic_params() { return Periodic::params(); }

std::unique_ptr<rk::Analysis> rk_time::make_periodic(const rk::Params& p, const rk::BuildContext& ctx) {
  return std::make_unique<Periodic>(p, ctx);
}

ROTORKIT_PLUGIN("transient", "1.0.0") {
  registry.add<rk::Analysis, Transient>({.name = "transient",
                                         .summary = "nonlinear transient response: Newmark, HHT-alpha or generalized-alpha with Newton iterations per step",
                                         .params = Transient::params(),
                                         .example = transient_example,
                                         .removed = {{"rotor_speed", rk::rotor_speed_removed}}});
  registry.add<rk::Analysis, Periodic>({.name = "periodic",
                                        .summary = "periodic steady state by time marching period after period, with harmonics of the outputs",
                                        .params = Periodic::params(),
                                        .example = periodic_example,
                                        .removed = {{"rotor_speed", rk::rotor_speed_removed}}});
  rk_time::register_trim(registry);
}

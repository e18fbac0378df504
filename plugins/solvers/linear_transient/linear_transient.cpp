// Linearised transient response: the system linearised about the current state (analytic
// Jacobians), y' = A y + B f (rotorkit/numerics/modes.hpp), integrated in time for input histories
// u_j(t) applied as generalised forces on chosen DOFs, or as deviations of the model's controls
// (pilot controls, actuator commands: f = -G du, G = dR/du, rotorkit/numerics/controls.hpp). Each step is exact for inputs linear
// over the step (first-order hold, discontinuities of step/doublet/pulse on step boundaries):
//     y_{n+1} = e^{A h} y_n + G0 u_n^+ + G1 (u_{n+1}^- - u_n^+),
// from the exponential of the block matrix [[A h, B h, 0], [0, 0, I], [0, 0, 0]] (Van Loan 1978).
// The response is written as the DOFs' values q0 + dq (q0 the linearisation state).
#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#endif
#include <unsupported/Eigen/MatrixFunctions>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <rotorkit/analysis.hpp>
#include <rotorkit/numerics/controls.hpp>
#include <rotorkit/numerics/modes.hpp>
#include <rotorkit/plot.hpp>
#include <rotorkit/plugin.hpp>

namespace {

struct Input {
  int dof = 0;      // the DOF a generalised-force input loads (-1 for a control)
  int control = -1; // the model control a control input moves
  std::string label, shape;
  double amplitude = 1.0, start = 0.0, duration = 1.0;
  int table_column = 0;
};

class LinearTransient final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    return {
        rk::real("time_step", "s", "fixed time step h").positive(),
        rk::real("duration", "s", "length of the response, from the time of the linearisation state").positive(),
        rk::texts("inputs", "what each input history drives: a DOF (node.dof label, a generalised force) or a model control (its name, "
                            "a deviation from its value)").def(std::vector<std::string>{}),
        rk::texts("shapes", "shape of each input: step, doublet, pulse, ramp or table (one per input)").def(std::vector<std::string>{}),
        rk::reals("amplitudes", "N or N m (a DOF's generalised force), or the control's unit", "amplitude A of each input (one per input; table: scale)")
            .def(std::vector<double>{}),
        rk::reals("start_times", "s", "start time t0 of each input, relative to the linearisation time (default 0)")
            .def(std::vector<double>{}),
        rk::reals("durations", "s",
                  "duration T of doublet and pulse (+A on [t0, t0 + T/2), -A on [t0 + T/2, t0 + T) for the doublet) and "
                  "rise time of the ramp (default 1 s)")
            .positive()
            .def(std::vector<double>{}),
        rk::matrix("table", "s, 1",
                   "rows [t, g_1, g_2, ...], t from the linearisation time: one column per input of shape table, in input order; linear "
                   "between rows, "
                   "constant beyond; the force is amplitude x g")
            .def(rk::RealMatrix{}),
        rk::real("control_step", "the control's unit", "central-difference step of a control input's dR/du").positive().def(1e-6),
        rk::texts("outputs", "DOFs written to the time history (node.dof labels; default all)").def(std::vector<std::string>{}),
        rk::flag("rates", "also write the DOFs' rates (DOFs with mass and first-order states)").def(false),
        rk::flag("plots", "write one SVG time history per output DOF").def(false),
        rk::text("prefix", "prefix of the files written").def(std::string("linear_")),
    };
  }

  LinearTransient(const rk::Params& p, const rk::BuildContext&) : p_(p) {
    const std::size_t ni = p.texts("inputs").size();
    if (p.texts("shapes").size() != ni)
      throw rk::Error(fmt::format("shapes has {} entries for {} inputs: give one shape per input", p.texts("shapes").size(), ni));
    if (p.reals("amplitudes").size() != ni)
      throw rk::Error(
          fmt::format("amplitudes has {} entries for {} inputs: give one amplitude per input", p.reals("amplitudes").size(), ni));
    for (const char* key : {"start_times", "durations"})
      if (p.given(key) && p.reals(key).size() != ni)
        throw rk::Error(fmt::format("{} has {} entries for {} inputs", key, p.reals(key).size(), ni));
    int tables = 0;
    for (const auto& s : p.texts("shapes")) {
      if (s != "step" && s != "doublet" && s != "pulse" && s != "ramp" && s != "table")
        throw rk::Error(fmt::format("input shape '{}' is not one of step, doublet, pulse, ramp, table", s));
      tables += s == "table";
    }
    const auto& t = p.matrix("table");
    if (tables > 0) {
      if (t.size() < 2) throw rk::Error("an input of shape table needs a table of at least two rows [t, g_1, ...]");
      for (std::size_t r = 0; r < t.size(); ++r) {
        if (static_cast<int>(t[r].size()) != tables + 1)
          throw rk::Error(
              fmt::format("table row {} has {} values; {} inputs of shape table need {}", r + 1, t[r].size(), tables, tables + 1));
        if (r > 0 && !(t[r][0] > t[r - 1][0])) throw rk::Error(fmt::format("table times must increase (row {})", r + 1));
      }
    } else if (!t.empty()) {
      throw rk::Error("a table is given but no input has shape table");
    }
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    const auto& labels = sys.dof_labels();
    rk::SystemState s0 = ctx.state();
    if (s0.q.size() != sys.size()) s0.resize(sys.size());
    std::vector<Input> inputs = make_inputs(sys);
    const std::vector<int> outputs = dofs_of(sys, p_.texts("outputs"), "outputs", true);

    Eigen::VectorXd R;
    rk::SystemJacobians J;
    sys.jacobians(s0, R, J);
    const auto ss = rk::linear::state_space(Eigen::MatrixXd(J.K), Eigen::MatrixXd(J.C), Eigen::MatrixXd(J.M), labels);
    const int nx = ss.size(), ni = static_cast<int>(inputs.size());
    Eigen::MatrixXd Bu(nx, ni), G;
    for (int j = 0; j < ni; ++j) {
      if (inputs[j].control < 0) {
        Bu.col(j) = ss.B.col(inputs[j].dof);
        continue;
      }
      if (G.size() == 0) G = rk::linear::control_jacobian(sys, s0, 0.0, p_.real("control_step"));
      Bu.col(j) = -ss.B * G.col(inputs[j].control);
    }
    const double h = p_.real("time_step");
    const long steps = std::lround(p_.real("duration") / h);
    if (steps < 1) throw rk::Error("duration is shorter than one time step");
    // Van Loan block exponential.
    const int nb = nx + 2 * ni;
    Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(nb, nb);
    Z.topLeftCorner(nx, nx) = ss.A * h;
    Z.block(0, nx, nx, ni) = Bu * h;
    Z.block(nx, nx + ni, ni, ni).setIdentity();
    const Eigen::MatrixXd E = Z.exp();
    const Eigen::MatrixXd Phi = E.topLeftCorner(nx, nx), G0 = E.block(0, nx, nx, ni), G1 = E.block(0, nx + ni, nx, ni);
    if (!Phi.allFinite())
      throw rk::SolverError(
          "the matrix exponential of the state matrix is not finite: the linear system is too unstable for this time step");

    // State of the deviation: dq (all DOFs), dv (rates of DOFs with mass).
    Eigen::VectorXd y = Eigen::VectorXd::Zero(nx);
    const std::string pre = p_.text("prefix");
    rk::Table hist{pre + "time_history", {"time"}, {}};
    for (int d : outputs) hist.columns.push_back(labels[d]);
    std::vector<int> rate_state(sys.size(), -1);
    for (std::size_t k = 0; k < ss.second.size(); ++k) rate_state[ss.second[k]] = ss.n + static_cast<int>(k);
    const bool rates = p_.flag("rates");
    if (rates)
      for (int d : outputs) hist.columns.push_back(labels[d] + ".rate");
    for (int j = 0; j < ni; ++j) hist.columns.push_back(fmt::format("input{}.{}", j + 1, inputs[j].label));
    std::vector<std::vector<double>> series(outputs.size());
    std::vector<double> times;
    Eigen::VectorXd u0(ni), u1(ni);
    auto record = [&](double tau, const Eigen::VectorXd& u) {
      std::vector<rk::Table::Cell> row{s0.time + tau};
      times.push_back(s0.time + tau);
      for (std::size_t c = 0; c < outputs.size(); ++c) {
        const double v = s0.q[outputs[c]] + y[outputs[c]];
        row.push_back(v);
        series[c].push_back(v);
      }
      if (rates) {
        const Eigen::VectorXd yd = ss.A * y + Bu * u;
        for (int d : outputs) row.push_back(s0.qd[d] + (rate_state[d] >= 0 ? y[rate_state[d]] : yd[d]));
      }
      for (int j = 0; j < ni; ++j) row.push_back(u[j]);
      hist.add(std::move(row));
    };
    for (int j = 0; j < ni; ++j) u0[j] = value(inputs[j], 0.0, +1, h);
    record(0.0, u0);
    for (long k = 0; k < steps; ++k) {
      const double ta = static_cast<double>(k) * h, tb = static_cast<double>(k + 1) * h;
      for (int j = 0; j < ni; ++j) u0[j] = value(inputs[j], ta, +1, h), u1[j] = value(inputs[j], tb, -1, h);
      y = Phi * y + G0 * u0 + G1 * (u1 - u0);
      for (int j = 0; j < ni; ++j) u1[j] = value(inputs[j], tb, +1, h);
      record(tb, u1);
    }
    ctx.output().write_table(hist);
    if (p_.flag("plots"))
      for (std::size_t c = 0; c < outputs.size(); ++c) {
        const std::string& l = labels[outputs[c]];
        rk::Plot plot{"linearised response: " + l, "time (s)", l, {{l, times, series[c]}}};
        ctx.output().write_file(fmt::format("{}time_{}.svg", pre, l), plot.svg());
      }
    ctx.progress(fmt::format("linear_transient: {} states, {} inputs, {} steps of {} s", nx, ni, steps, h));
  }

 private:
  static std::vector<int> dofs_of(const rk::System& sys, const std::vector<std::string>& names, const char* key, bool all_if_empty) {
    std::vector<int> out;
    if (names.empty() && all_if_empty)
      for (int i = 0; i < sys.size(); ++i) out.push_back(i);
    for (const auto& n : names) {
      auto it = std::find(sys.dof_labels().begin(), sys.dof_labels().end(), n);
      if (it == sys.dof_labels().end()) {
        const auto controls = rk::linear::control_names(sys);
        const std::string or_control = std::string(key) != "inputs" ? ""
                                       : controls.empty()           ? "; the model has no [[controls]]"
                                                                    : fmt::format(", or a control: {}", fmt::join(controls, ", "));
        throw rk::Error(fmt::format("{}: '{}' is not a free DOF (give node.dof labels of unconstrained DOFs, e.g. '{}'{})", key, n,
                                    sys.dof_labels().empty() ? std::string("a.q") : sys.dof_labels().front(), or_control));
      }
      out.push_back(static_cast<int>(it - sys.dof_labels().begin()));
    }
    return out;
  }

  std::vector<Input> make_inputs(const rk::System& sys) const {
    const auto controls = rk::linear::control_names(sys);
    std::vector<std::string> forces;  // the inputs that are not controls: DOF labels
    for (const auto& name : p_.texts("inputs"))
      if (std::find(controls.begin(), controls.end(), name) == controls.end()) forces.push_back(name);
    const auto dofs = dofs_of(sys, forces, "inputs", false);
    std::vector<Input> out;
    int table_col = 0;
    for (std::size_t j = 0, f = 0; j < p_.texts("inputs").size(); ++j) {
      Input in;
      const auto c = std::find(controls.begin(), controls.end(), p_.texts("inputs")[j]);
      if (c != controls.end())
        in.dof = -1, in.control = static_cast<int>(c - controls.begin());
      else
        in.dof = dofs[f++];
      in.label = p_.texts("inputs")[j];
      in.shape = p_.texts("shapes")[j];
      in.amplitude = p_.reals("amplitudes")[j];
      if (p_.given("start_times")) in.start = p_.reals("start_times")[j];
      if (p_.given("durations")) in.duration = p_.reals("durations")[j];
      if (in.shape == "table") in.table_column = ++table_col;
      out.push_back(in);
    }
    return out;
  }

  // Input value at tau (time since the linearisation state); at a discontinuity `side` picks
  // the limit from the right (+1) or the left (-1).
  double value(const Input& in, double tau, int side, double h) const {
    const double eps = 1e-9 * h;
    const double t = tau + side * eps - in.start;  // piecewise-constant shapes: the one-sided limit
    const double A = in.amplitude, T = in.duration;
    if (in.shape == "step") return t >= 0 ? A : 0.0;
    if (in.shape == "pulse") return t >= 0 && t < T ? A : 0.0;
    if (in.shape == "doublet") return t < 0 || t >= T ? 0.0 : (t < T / 2 ? A : -A);
    const double tc = tau - in.start;  // continuous shapes: the exact value
    if (in.shape == "ramp") return tc <= 0 ? 0.0 : A * std::min(1.0, tc / T);
    const auto& tab = p_.matrix("table");
    const int c = in.table_column;
    if (tau <= tab.front()[0]) return A * tab.front()[c];
    if (tau >= tab.back()[0]) return A * tab.back()[c];
    std::size_t r = 1;
    while (tab[r][0] < tau) ++r;
    const double w = (tau - tab[r - 1][0]) / (tab[r][0] - tab[r - 1][0]);
    return A * ((1 - w) * tab[r - 1][c] + w * tab[r][c]);
  }

  rk::Params p_;
};

}  // namespace

ROTORKIT_PLUGIN("linear_transient", "1.0.0") {
  registry.add<rk::Analysis, LinearTransient>(
      {"linear_transient", "linearised time response to step, doublet, pulse, ramp or table inputs (exact first-order-hold steps)",
       LinearTransient::params()});
}

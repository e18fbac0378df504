// Floquet analysis of a periodic system. The base solution y0(t) (from the pipeline state, e.g.
// the state a `periodic` analysis left) and the transition matrix Phi(t) of the linearised
// state-space system y' = A(t) y are integrated together over one period T with the classical
// fourth-order Runge-Kutta method (global error O(h^4); the analysis also integrates with half as
// many steps and reports the Richardson estimate |Phi_N - Phi_N/2| / 15 of the error):
//     Phi' = A(t) Phi,  Phi(0) = I,   Phi(T) = monodromy matrix.
// Eigenvalues mu_k of Phi(T) are the characteristic multipliers; the exponents are
//     lambda_k = ln(mu_k) / T + i m Omega_p,   Omega_p = 2 pi / T,
// whose integer m (the frequency ambiguity) is resolved from the harmonic content of the
// periodic part P(t) = Phi(t) v_k e^{-lambda0 t} of the eigenvector's solution: m is the
// dominant harmonic of P over the displacement states. Liouville's formula
// det Phi(T) = exp(int_0^T trace A dt) is checked and reported.
// With shooting_iterations > 0 the start y0 is first made periodic by Newton shooting,
// y0 -= (Phi(T) - I)^-1 (y(T) - y0) (Phi(T) is the exact derivative of the RK4 map). Models with
// algebraic DOFs are condensed about a held equilibrium or, when the base moves, along it by
// coordinate partitioning (rk::linear::Linearised); the base solution at the sample times is
// written to <prefix>base.csv whenever it is integrated. A start made periodic by the shooting is
// left as the pipeline state.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <numbers>
#include <rotorkit/analysis.hpp>
#include <rotorkit/numerics/modes.hpp>
#include <rotorkit/plugin.hpp>
#include <rotorkit/rotor.hpp>

namespace {

using cd = std::complex<double>;
constexpr double pi = std::numbers::pi;

using rk::linear::Linearised;

struct Integration {
  Eigen::MatrixXd Phi;                   // monodromy matrix
  std::vector<Eigen::MatrixXd> samples;  // Phi(j T / S), j = 0..S-1
  double trace_integral = 0.0;
  Eigen::VectorXd y_end;
  // Moving condensed base: the expansion to the independent DOFs at the sample times (the
  // partitioned basis moves with the base state). Every integrated base: its states there.
  std::vector<Eigen::MatrixXd> expansions;
  std::vector<rk::SystemState> base;
};

Integration integrate(Linearised& L, const Eigen::VectorXd& y0, double t0, double T, long steps, long samples) {
  const int m = L.states();
  const double h = T / static_cast<double>(steps);
  Integration out;
  Eigen::VectorXd y = y0, r1, r2, r3, r4;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(m, m), A1, A2, A3, A4;
  const long every = samples > 0 ? steps / samples : 0;
  for (long k = 0; k < steps; ++k) {
    if (every > 0 && k % every == 0) out.samples.push_back(P);
    const double t = t0 + static_cast<double>(k) * h;
    L.evaluate(y, t, r1, A1);
    if (every > 0 && k % every == 0 && L.integrated()) {
      out.base.push_back(L.state());
      if (L.condensed()) out.expansions.push_back(L.expansion(t));
    }
    const Eigen::MatrixXd K1 = A1 * P;
    L.evaluate(y + 0.5 * h * r1, t + 0.5 * h, r2, A2);
    const Eigen::MatrixXd K2 = A2 * (P + 0.5 * h * K1);
    L.evaluate(y + 0.5 * h * r2, t + 0.5 * h, r3, A3);
    const Eigen::MatrixXd K3 = A3 * (P + 0.5 * h * K2);
    L.evaluate(y + h * r3, t + h, r4, A4);
    const Eigen::MatrixXd K4 = A4 * (P + h * K3);
    y += h / 6 * (r1 + 2 * r2 + 2 * r3 + r4);
    P += h / 6 * (K1 + 2 * K2 + 2 * K3 + K4);
    // Simpson's rule on trace A (the mid-step value as the mean of the two midpoint stages).
    out.trace_integral += h / 6 * (A1.trace() + 2 * A2.trace() + 2 * A3.trace() + A4.trace());
  }
  out.Phi = P;
  out.y_end = y;
  return out;
}

struct FloquetMode {
  rk::linear::Mode mode;
  cd mu;
  double principal_omega = 0.0;
  long harmonic = 0;
  double fraction = 0.0;
};

class Floquet final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    return {
        rk::real("period", "s", "period of the system's coefficients (0: one revolution 2 pi / omega of the model's rotor subsystem)")
            .non_negative()
            .def(0.0),
        rk::rotor_choice("sets the period when period = 0"),
        rk::integer("steps", "1", "Runge-Kutta steps per period (a multiple of samples and even)").min(2).def(1024L),
        rk::integer("samples", "1", "samples of the transition matrix per period for the harmonic analysis of the eigenvectors")
            .min(4)
            .def(64L),
        rk::text("jacobians", "A(t) from the elements' analytic Jacobians or from central differences of the residual")
            .one_of({"analytic", "numerical"})
            .def(std::string("analytic")),
        rk::real("relative_step", "1", "central-difference step relative to each DOF's value (jacobians = numerical)")
            .non_negative()
            .def(1e-6),
        rk::real("absolute_step", "m or rad (the DOF's unit)", "central-difference step added to the relative one (jacobians = numerical)")
            .positive()
            .def(1e-6),
        rk::flag("error_estimate", "integrate also with steps/2 and report the Richardson estimate of the monodromy matrix error")
            .def(true),
        rk::integer("modes", "1", "number of modes written (lowest frequencies first)").min(1).def(50L),
        rk::text("prefix", "prefix of the tables written").def(std::string("floquet_")),
        rk::flag("write_monodromy", "write the monodromy matrix (Matrix Market) with the state labels").def(false),
        rk::integer("shooting_iterations", "1",
                    "Newton shooting iterations that make the base solution periodic, y(0) -= (Phi(T) - I)^-1 (y(T) - y(0)) (0: integrate "
                    "from the pipeline state as it is)")
            .min(0)
            .def(0L),
        rk::real("periodicity_tolerance", "1", "shooting: converged when |y(T) - y(0)| <= this times max(|y(0)|, 1)").positive().def(1e-10),
    };
  }

  Floquet(const rk::Params& p, const rk::BuildContext&) : p_(p) {
    given_period_ = p.real("period");  // 0: one revolution of the model's rotor (at run)
    if (given_period_ > 0 && !p.text("rotor").empty()) throw rk::Error("give period or rotor, not both (rotor: one revolution of it is the period)");
    if (p.integer("steps") % p.integer("samples") != 0)
      throw rk::Error(fmt::format("steps ({}) must be a multiple of samples ({})", p.integer("steps"), p.integer("samples")));
    if (p.flag("error_estimate") && p.integer("steps") % 2 != 0) throw rk::Error("steps must be even for the error estimate (steps/2)");
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    rk::SystemState s0 = ctx.state();
    if (s0.q.size() != sys.size()) s0.resize(sys.size());
    period_ = given_period_ > 0 ? given_period_ : rotor_period(sys, p_.text("rotor"));
    const bool numerical = p_.text("jacobians") == "numerical";
    Linearised L(sys, s0, numerical, p_.real("relative_step"), p_.real("absolute_step"), period_);
    Eigen::VectorXd y0 = L.initial(s0);
    const long steps = p_.integer("steps"), samples = p_.integer("samples");
    Integration I = integrate(L, y0, s0.time, period_, steps, samples);
    // Shooting: Phi(T) is the exact derivative of the RK4 map y(0) -> y(T) (the variational
    // equations integrated with the same stages), so Newton converges quadratically.
    const long max_shots = p_.integer("shooting_iterations");
    const double tol = p_.real("periodicity_tolerance");
    auto gap_of = [&](const Integration& X) { return (X.y_end - y0).cwiseAbs().maxCoeff() / std::max(y0.cwiseAbs().maxCoeff(), 1.0); };
    long shots = 0;
    while (max_shots > 0 && y0.size() > 0 && gap_of(I) > tol) {
      if (shots == max_shots)
        throw rk::SolverError(fmt::format("the shooting for a periodic base solution did not converge in {} iterations (|y(T) - y(0)| = "
                                          "{:.3g} relative > periodicity_tolerance {:.3g}): the response may not be periodic with this "
                                          "period; start closer to the orbit (a periodic analysis) or allow more iterations",
                                          max_shots, gap_of(I), tol));
      const Eigen::MatrixXd D = I.Phi - Eigen::MatrixXd::Identity(I.Phi.rows(), I.Phi.cols());
      Eigen::FullPivLU<Eigen::MatrixXd> lu(D);
      if (!lu.isInvertible() || lu.rcond() < 1e-13)
        throw rk::SolverError("shooting for a periodic base solution: a characteristic multiplier is 1 (Phi(T) - I is singular), so the "
                              "periodic orbit is not isolated (a free rigid-body motion or an autonomous system); shoot without it");
      y0 -= lu.solve(I.y_end - y0);
      ++shots;
      spdlog::debug("floquet shooting iteration {}: |y(T) - y(0)| = {:.3g} before the update", shots, gap_of(I));
      I = integrate(L, y0, s0.time, period_, steps, samples);
    }
    // The periodic start the shooting found becomes the pipeline state (for a following linearize
    // with base = "integrated", or a transient from the orbit).
    if (shots > 0 && !I.base.empty()) ctx.state() = I.base.front();
    double error = -1.0;
    if (p_.flag("error_estimate")) {
      Linearised L2(sys, s0, numerical, p_.real("relative_step"), p_.real("absolute_step"), period_);
      const Integration half = integrate(L2, y0, s0.time, period_, steps / 2, 0);
      error = (I.Phi - half.Phi).cwiseAbs().maxCoeff() / 15.0 / std::max(I.Phi.cwiseAbs().maxCoeff(), 1e-300);
    }
    const int m = L.states();
    const double det = I.Phi.determinant(), liouville = std::exp(I.trace_integral);
    const double base_change = gap_of(I);

    std::vector<FloquetMode> modes = analyse(I, m, L, s0.time);
    std::sort(modes.begin(), modes.end(), [](const FloquetMode& a, const FloquetMode& b) {
      const cd la = a.mode.lambda, lb = b.mode.lambda;
      if (std::abs(la.imag() - lb.imag()) > 1e-12 * std::max(1.0, std::abs(lb))) return la.imag() < lb.imag();
      return std::abs(la) < std::abs(lb);
    });
    if (static_cast<long>(modes.size()) > p_.integer("modes")) modes.resize(p_.integer("modes"));
    double mu_max = 0.0;
    for (const auto& fm : modes) mu_max = std::max(mu_max, std::abs(fm.mu));

    const std::string pre = p_.text("prefix");
    std::vector<rk::linear::Mode> plain;
    rk::Table mult{
        pre + "multipliers",
        {"mode", "real", "imag", "magnitude", "exponent_real_per_s", "principal_omega_rad_per_s", "harmonic", "harmonic_fraction"},
        {}};
    long k = 0;
    for (const auto& fm : modes) {
      plain.push_back(fm.mode);
      mult.add({++k, fm.mu.real(), fm.mu.imag(), std::abs(fm.mu), fm.mode.lambda.real(), fm.principal_omega, fm.harmonic, fm.fraction});
    }
    ctx.output().write_table(rk::linear::modes_table(pre, plain, sys.dof_labels()));
    ctx.output().write_table(rk::linear::mode_shapes_table(pre, plain, sys));
    ctx.output().write_table(mult);
    ctx.output().write_table(rk::Table{
        pre + "summary",
        {"period_s", "steps", "states", "det_monodromy", "exp_integral_trace_A", "liouville_relative_error", "rk4_error_estimate",
         "base_periodicity_error", "max_multiplier_magnitude", "shooting_iterations"},
        {{period_, steps, static_cast<long>(m), det, liouville, std::abs(det - liouville) / liouville, error, base_change, mu_max, shots}}});
    if (!I.base.empty()) {
      // The base solution at the sample times (all DOFs, multipliers included).
      rk::Table bt{pre + "base", {"sample", "time_s", "dof", "q", "qd", "qdd"}, {}};
      for (std::size_t j = 0; j < I.base.size(); ++j)
        for (int i = 0; i < sys.size(); ++i)
          bt.add({static_cast<long>(j), I.base[j].time, sys.dof_labels()[i], I.base[j].q[i], I.base[j].qd[i], I.base[j].qdd[i]});
      ctx.output().write_table(bt);
    }
    if (p_.flag("write_monodromy")) {
      std::vector<std::string> labels;
      rk::linear::StateSpace lab;
      lab.n = L.coordinates();
      lab.second = L.second();
      for (int i = 0; i < m; ++i) labels.push_back(lab.label(L.coordinate_labels(), i));
      std::string comment = "monodromy matrix; states:";
      for (const auto& l : labels) comment += " " + l;
      ctx.output().write_file(pre + "monodromy.mtx", rk::linear::matrix_market(I.Phi, comment));
    }
    ctx.progress(
        fmt::format("floquet: period {:.6g} s, {} states, max |multiplier| {:.10g}, Liouville error {:.2g}, RK4 error estimate {:.2g}",
                    period_, m, mu_max, std::abs(det - liouville) / liouville, error));
    if (base_change > 1e-6)
      ctx.progress(
          fmt::format("floquet: warning: the base solution changes by {:.3g} (relative) over the period: it is not periodic "
                      "(run a periodic analysis first, or set shooting_iterations)",
                      base_change));
  }

 private:
  // One revolution of the model's rotor (the one named `rotor`, if given).
  static double rotor_period(const rk::System& sys, const std::string& rotor) {
    const auto r = rk::analysis_rotor(sys, rotor);
    if (!r) throw rk::Error("give the period: the model has no rotor subsystem whose revolution would set it");
    if (r->omega == 0.0) throw rk::Error(fmt::format("rotor '{}' does not turn (omega = 0): give the period", r->name));
    return 2 * pi / std::abs(r->omega);
  }

  std::vector<FloquetMode> analyse(const Integration& I, int m, Linearised& L, double t0) const {
    const int nz = L.coordinates();
    Eigen::EigenSolver<Eigen::MatrixXd> es(I.Phi, true);
    if (es.info() != Eigen::Success) throw rk::SolverError("the eigenvalue iteration of the monodromy matrix did not converge");
    const double T = period_, Wp = 2 * pi / T;
    const int S = static_cast<int>(I.samples.size());
    std::vector<FloquetMode> out;
    std::vector<Eigen::MatrixXd> X;  // expansion to the independent DOFs at the sample times
    for (int i = 0; i < m; ++i) {
      const cd mu = es.eigenvalues()[i];
      if (std::abs(mu) == 0.0) continue;  // no exponent (a state that is annihilated over the period)
      const bool real = mu.imag() == 0.0;
      const cd lambda0 = std::log(mu) / T;
      const Eigen::VectorXcd v = es.eigenvectors().col(i);
      // Fourier coefficients c_h of P(t_j) = Phi(t_j) v e^{-lambda0 t_j} on the displacement states.
      std::vector<Eigen::VectorXcd> P(S);
      if (X.empty()) {
        if (!I.expansions.empty())
          X = I.expansions;  // a moving condensed base: recorded along it
        else
          for (int j = 0; j < S; ++j) X.push_back(L.expansion(t0 + T * j / S));
      }
      for (int j = 0; j < S; ++j) {
        const double t = T * j / S;
        P[j] = X[j].cast<cd>() * ((I.samples[j].topRows(nz).cast<cd>() * v) * std::exp(-lambda0 * t));
      }
      const int n = static_cast<int>(X.front().rows());
      long best_h = 0;
      double best_e = -1.0, total = 0.0, best_w = 0.0;
      Eigen::VectorXcd best_c;
      for (int h = -S / 2 + 1; h <= S / 2; ++h) {
        Eigen::VectorXcd c = Eigen::VectorXcd::Zero(n);
        for (int j = 0; j < S; ++j) c += P[j] * std::exp(cd(0.0, -2 * pi * h * j / S));
        c /= S;
        const double e = c.squaredNorm();
        total += e;
        double w = lambda0.imag() + h * Wp;
        if (real) w = std::abs(w);
        // Ties (real multipliers: harmonics h and -h or -h-1 carry equal content) go to the lower frequency.
        if (e > best_e * (1 + 1e-9) || (e >= best_e * (1 - 1e-9) && std::abs(w) < std::abs(best_w)))
          best_e = e, best_h = h, best_w = w, best_c = c;
      }
      if (!real && best_w < 0) continue;  // the conjugate multiplier gives the same mode with +omega
      if (real && best_w == 0 && lambda0.imag() == 0) best_w = 0.0;
      FloquetMode fm;
      fm.mu = mu;
      fm.mode.lambda = cd(lambda0.real(), best_w);
      fm.mode.shape = best_c;
      rk::linear::normalise(fm.mode.shape);
      fm.principal_omega = lambda0.imag();
      fm.harmonic = best_h;
      fm.fraction = total > 0 ? best_e / total : 0.0;
      out.push_back(std::move(fm));
    }
    return out;
  }

  rk::Params p_;
  double given_period_ = 0.0, period_ = 0.0;
};

}  // namespace

ROTORKIT_PLUGIN("floquet", "1.0.0") {
  registry.add<rk::Analysis, Floquet>(
      {.name = "floquet",
       .summary = "Floquet analysis: RK4 monodromy matrix, characteristic exponents with the frequency ambiguity resolved, Liouville check",
       .params = Floquet::params(),
       .removed = {{"rotor_speed", rk::rotor_speed_removed}}});
}

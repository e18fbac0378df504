// Eigenanalysis about the current state (e.g. a static equilibrium).
//   undamped: K phi = omega^2 M phi, generalized symmetric (shifted when K is singular);
//   damped:   state space, [0 I; -K -C] y = lambda [I 0; 0 M] y, solved by QZ (M may be singular).
// Algebraic DOFs -- a zero row and column of M (and, damped, of C): massless nodes, Lagrange
// multipliers -- are condensed out exactly before either problem (rk::linear::Condensation, rotorkit/numerics/modes.hpp), so
// the multipliers' high-index infinite eigenvalues never reach QZ and a K that is indefinite
// only because of multipliers becomes the constrained (definite) stiffness.
// method = "sparse" (and "auto" from kSparseFrom DOFs): the requested modes only, by shift-invert
// Lanczos/Arnoldi on sparse factorisations (sparse_modes.hpp), the dense path kept for small models
// and as the cross-check.
// Writes modes.csv (sorted by frequency) and mode_shapes.csv (normalised: dominant entry = 1).
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <fmt/format.h>
#include <rotorkit/analysis.hpp>
#include <rotorkit/linear_solver.hpp>
#include <rotorkit/numerics/modes.hpp>
#include <rotorkit/plugin.hpp>
#include <rotorkit/vtk.hpp>
#include <spdlog/spdlog.h>

#include "sparse_modes.hpp"

namespace {

using cd = std::complex<double>;

struct Mode {
  cd lambda;
  Eigen::VectorXcd shape;  // independent DOFs
  int dominant = 0;        // the DOF whose entry is 1 (the mode's label)
};

// The condensation of the algebraic DOFs is rk::linear::Condensation (rotorkit/numerics/modes.hpp), the one
// the state-space analyses (floquet, mbc) use too.
using rk::linear::Condensation;

// method = "auto": the sparse path from this many independent DOFs, when the modes asked for are at
// most a quarter of them. Measured (bench/eigen, damped, 24 modes, this machine): the dense QZ
// takes 1.6 s at 300 DOFs and 12.6 s at 588 (n^3), the sparse path 0.04-0.07 s; below 500 DOFs
// the dense solution costs seconds and gives every mode at once, including far overdamped roots
// that shift-invert does not reach, so every example and test model (the 300-DOF articulated
// rotor the largest) keeps its dense results.
constexpr long kSparseFrom = 500;

void log_condensation(const Condensation& c) {
  if (c.active())
    spdlog::debug("eigen: {} algebraic DOFs condensed, {} DOFs remain", c.algebraic_dofs().size(), c.independent().size());
}

class EigenAnalysis final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    return {
        rk::integer("modes", "1", "number of modes written (lowest frequencies first, or nearest the shift)").min(1).def(20L),
        rk::flag("damped", "solve the damped problem in state-space form (otherwise K and M only)").def(false),
        rk::text("method", "dense: every mode by QZ / symmetric eigensolver; sparse: the requested modes only, by shift-invert Lanczos/Arnoldi on "
                           "sparse factorisations; auto: sparse from " + std::to_string(kSparseFrom) + " DOFs when modes <= DOFs / 4")
            .one_of({"auto", "dense", "sparse"})
            .def(std::string("auto")),
        rk::real("shift", "rad/s", "the modes nearest this frequency are written (undamped: omega^2 nearest shift^2; damped: lambda nearest i shift); 0: the lowest")
            .min(0.0)
            .def(0.0),
        rk::flag("paraview", "also write ParaView files: paraview/structure.vtu and each mode's shape over one cycle, paraview/mode_NNN.pvd "
                             "(point data displacement, for Warp By Vector; docs/paraview.md)")
            .def(false),
        rk::integer("paraview_phases", "1", "with paraview: phases per cycle of each animated mode shape").min(2).max(360).def(16L),
    };
  }

  EigenAnalysis(const rk::Params& p, const rk::BuildContext&)
      : count_(p.integer("modes")),
        damped_(p.flag("damped")),
        method_(p.text("method")),
        shift_(p.real("shift")),
        paraview_(p.flag("paraview")),
        phases_(p.integer("paraview_phases")) {}

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    Eigen::VectorXd R;
    rk::SystemJacobians J;
    sys.jacobians(ctx.state(), R, J);
    if (J.M.rows() == 0 || J.M.nonZeros() == 0 || J.M.coeffs().cwiseAbs().maxCoeff() == 0.0)
      throw rk::SolverError("the model has no mass: add masses or beam mass per length");
    const long n = J.K.rows();
    const bool sparse = method_ == "sparse" || (method_ == "auto" && n >= kSparseFrom && 4 * count_ <= n);
    std::vector<Mode> modes;
    if (sparse) {
      modes = sparse_modes(sys, J);
    } else {
      const Eigen::MatrixXd K(J.K), C(J.C), M(J.M);
      modes = damped_ ? damped(sys, K, C, M) : undamped(sys, K, M);
      if (shift_ != 0.0) keep_nearest(modes);
    }
    spdlog::debug("eigen: {} path, {} DOFs", sparse ? "sparse" : "dense", n);
    std::sort(modes.begin(), modes.end(), [](const Mode& a, const Mode& b) {
      if (std::abs(a.lambda.imag() - b.lambda.imag()) > 1e-12 * std::max(1.0, std::abs(b.lambda))) return a.lambda.imag() < b.lambda.imag();
      return std::abs(a.lambda) < std::abs(b.lambda);
    });
    if (static_cast<long>(modes.size()) > count_) modes.resize(count_);
    spdlog::debug("eigen: largest backward error of the {} modes written {:.3g}", modes.size(), backward_error(J, modes));
    ctx.progress(fmt::format("eigen: {} modes, lowest {:.6g} Hz", modes.size(), modes.empty() ? 0.0 : modes[0].lambda.imag() / (2 * std::numbers::pi)));
    write(ctx, modes);
    if (paraview_) write_paraview(ctx, modes);
  }

 private:
  // Scale so that the largest entry among the dynamic DOFs is 1 (multipliers and other algebraic
  // DOFs are not what a mode shape shows).
  static void normalise(Mode& m, const std::vector<int>& dofs) {
    int k = dofs.front();
    for (int i : dofs)
      if (std::abs(m.shape[i]) > std::abs(m.shape[k])) k = i;
    m.shape /= m.shape[k];
    m.dominant = k;
  }

  // max over the modes of |(lambda^2 M + lambda C + K) x| / ((|K| + |lambda| |C| + |lambda|^2 |M|) |x|)
  // (Frobenius norms; undamped without C), on every independent DOF: what -v reports for both paths.
  double backward_error(const rk::SystemJacobians& J, const std::vector<Mode>& modes) const {
    const double nk = J.K.norm(), nc = damped_ ? J.C.norm() : 0.0, nm = J.M.norm();
    double worst = 0.0;
    for (const Mode& m : modes) {
      const cd l = m.lambda;
      const Eigen::VectorXd xr = m.shape.real(), xi = m.shape.imag();
      Eigen::VectorXcd r(xr.size());
      r.real() = J.K * xr, r.imag() = J.K * xi;
      const auto add = [&](const rk::SparseMatrix& A, cd f) {
        Eigen::VectorXcd y(xr.size());
        y.real() = A * xr, y.imag() = A * xi;
        r += f * y;
      };
      if (damped_) add(J.C, l);
      add(J.M, l * l);
      const double a = std::abs(l);
      worst = std::max(worst, r.norm() / ((nk + a * nc + a * a * nm) * m.shape.norm()));
    }
    return worst;
  }

  // The sparse path: the count_ modes nearest the shift.
  std::vector<Mode> sparse_modes(const rk::System& sys, const rk::SystemJacobians& J) const {
    const rk::eigen::SparseModes found = damped_ ? rk::eigen::sparse_damped(J.K, J.C, J.M, count_, shift_, sys.dof_labels())
                                                 : rk::eigen::sparse_undamped(J.K, J.M, count_, shift_, sys.dof_labels());
    spdlog::debug("eigen: sparse, shift {:g} rad/s (operator shift s: {:g}), {} operator applications", shift_, found.shift_used, found.operations);
    std::vector<Mode> out;
    for (std::size_t i = 0; i < found.lambda.size(); ++i) {
      Mode m{found.lambda[i], found.shapes[i]};
      normalise(m, found.dynamic);
      out.push_back(std::move(m));
    }
    return out;
  }

  // The dense path with a shift: the count_ modes nearest it, as the sparse path selects them.
  void keep_nearest(std::vector<Mode>& modes) const {
    const auto distance = [&](const Mode& m) {
      return damped_ ? std::abs(m.lambda - cd(0.0, shift_)) : std::abs(m.lambda.imag() * m.lambda.imag() - shift_ * shift_);
    };
    std::stable_sort(modes.begin(), modes.end(), [&](const Mode& a, const Mode& b) { return distance(a) < distance(b); });
    if (static_cast<long>(modes.size()) > count_) modes.resize(static_cast<std::size_t>(count_));
  }

  std::vector<Mode> undamped(const rk::System& sys, const Eigen::MatrixXd& K_in, const Eigen::MatrixXd& M_in) const {
    const Eigen::MatrixXd Ks = 0.5 * (K_in + K_in.transpose()), Ms = 0.5 * (M_in + M_in.transpose());
    const Condensation cond(Ks, Eigen::MatrixXd::Zero(Ks.rows(), Ks.cols()), Ms, false, sys.dof_labels(), rk::linear::coordinate_priority(sys));
    log_condensation(cond);
    Eigen::MatrixXd K = cond.reduce_K(), M = cond.reduce_M();
    K = 0.5 * (K + K.transpose()), M = 0.5 * (M + M.transpose());
    // M phi = mu (K - sigma M) phi with K - sigma M positive definite; omega^2 = 1/mu + sigma.
    // sigma = 0 when K is positive definite, a small negative shift for free-floating models.
    // A Cholesky factorisation of a singular K (a free drive train, a free-floating airframe) may
    // succeed on a round-off pivot; then 1/mu of the rigid mode is that pivot and the elastic mu
    // fall below the massless cut: a pivot below 1e-12 of K's largest diagonal counts as singular.
    double sigma = 0.0;
    const Eigen::LLT<Eigen::MatrixXd> llt(K);
    const double kmax = K.diagonal().cwiseAbs().maxCoeff();
    if (llt.info() != Eigen::Success || llt.matrixLLT().diagonal().cwiseAbs2().minCoeff() <= 1e-12 * kmax)
      sigma = -1e-6 * K.diagonal().cwiseAbs().maxCoeff() / M.diagonal().cwiseAbs().maxCoeff();
    const Eigen::MatrixXd B = K - sigma * M;
    if (Eigen::LLT<Eigen::MatrixXd>(B).info() != Eigen::Success) {
      if (cond.active())
        throw rk::SolverError(
            "the stiffness is indefinite on the DOFs that carry mass, after condensing the massless DOFs and multipliers (an unstable equilibrium, or DOFs with neither stiffness nor mass)");
      auto dofs = rk::null_space_dofs(B.sparseView());
      if (dofs.empty()) {
        // Not singular but indefinite: name the DOF the most negative stiffness direction is mostly on.
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ev(B);
        Eigen::Index j = 0;
        ev.eigenvectors().col(0).cwiseAbs().maxCoeff(&j);
        throw rk::SolverError(fmt::format("the stiffness is indefinite (an unstable equilibrium): its most negative eigenvalue {:.4g} is mostly "
                                          "on DOF {}",
                                          ev.eigenvalues()[0] + sigma, sys.dof_labels()[static_cast<std::size_t>(j)]));
      }
      throw rk::SolverError(fmt::format("DOFs {} have neither stiffness nor mass, or the stiffness is indefinite (an unstable equilibrium)",
                                        rk::list_labels(sys.dof_labels(), dofs)));
    }
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(M, B);
    std::vector<Mode> out;
    const double mu_max = es.eigenvalues().cwiseAbs().maxCoeff();
    for (int i = 0; i < es.eigenvalues().size(); ++i) {
      const double mu = es.eigenvalues()[i];
      if (mu <= 1e-13 * mu_max) continue;  // a massless combination left after condensation: infinite frequency
      const double w = std::sqrt(std::max(1.0 / mu + sigma, 0.0));
      Mode m{cd(0.0, w), cond.expand(es.eigenvectors().col(i).cast<cd>(), cd(0.0, w), false)};
      normalise(m, cond.dynamic_dofs());
      out.push_back(std::move(m));
    }
    return out;
  }

  std::vector<Mode> damped(const rk::System& sys, const Eigen::MatrixXd& K_in, const Eigen::MatrixXd& C_in, const Eigen::MatrixXd& M_in) const {
    const Condensation cond(K_in, C_in, M_in, true, sys.dof_labels(), rk::linear::coordinate_priority(sys));
    log_condensation(cond);
    // Fan, Lin & Van Dooren scaling (SIAM J. Matrix Anal. Appl. 26, 2004): lambda = gamma mu,
    // gamma = sqrt(|K| / |M|), and the pencil divided by delta, so the linearisation's blocks have
    // norm ~1 (a model with |K| ~ 1e9 and |M| ~ 1 otherwise loses digits in QZ).
    const Eigen::MatrixXd K0 = cond.reduce_K(), C0 = cond.reduce_C(), M0 = cond.reduce_M();
    const double nk = K0.norm(), nc = C0.norm(), nm = M0.norm();
    const double gamma = nk > 0 && nm > 0 ? std::sqrt(nk / nm) : 1.0, delta = nk + nc * gamma > 0 ? 2.0 / (nk + nc * gamma) : 1.0;
    const Eigen::MatrixXd K = delta * K0, C = (delta * gamma) * C0, M = (delta * gamma * gamma) * M0;
    const Eigen::Index n = K.rows();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n), B = Eigen::MatrixXd::Zero(2 * n, 2 * n);
    A.topRightCorner(n, n).setIdentity();
    A.bottomLeftCorner(n, n) = -K;
    A.bottomRightCorner(n, n) = -C;
    B.topLeftCorner(n, n).setIdentity();
    B.bottomRightCorner(n, n) = M;
    Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(A, B, true);
    if (ges.info() != Eigen::Success) throw rk::SolverError("the QZ iteration of the damped eigenproblem did not converge");
    std::vector<Mode> out;
    const double scale = std::max(A.cwiseAbs().maxCoeff(), 1.0);
    for (Eigen::Index i = 0; i < 2 * n; ++i) {
      const cd alpha = ges.alphas()[i];
      const double beta = ges.betas()[i];
      // Infinite eigenvalues left after condensation are of index 1 (a singular reduced M with
      // damping, e.g. a mass without rotary inertia): QZ returns them with beta at round-off.
      if (std::abs(beta) <= 1e-13 * std::abs(alpha) || std::abs(beta) < 1e-300) continue;
      const cd lambda = gamma * alpha / beta;
      if (lambda.imag() < -1e-12 * std::max(std::abs(lambda), 1e-300 * scale)) continue;  // keep one of each conjugate pair
      const cd l(lambda.real(), std::abs(lambda.imag()) < 1e-14 * std::abs(lambda) ? 0.0 : lambda.imag());
      Mode m{l, cond.expand(ges.eigenvectors().col(i).head(n), l, true)};
      normalise(m, cond.dynamic_dofs());
      out.push_back(std::move(m));
    }
    return out;
  }

  static void write(rk::AnalysisContext& ctx, const std::vector<Mode>& modes) {
    const rk::System& sys = ctx.system();
    rk::Table table{"modes", {"mode", "label", "sigma_per_s", "omega_rad_per_s", "freq_hz", "damping_ratio"}, {}};
    rk::Table shapes{"mode_shapes", {"mode", "node", "dof", "real", "imag"}, {}};
    long index = 0;
    for (const auto& m : modes) {
      ++index;
      const int k = m.dominant;
      const double mag = std::abs(m.lambda);
      const double zeta = mag > 0 ? 0.0 - m.lambda.real() / mag : 0.0;  // 0.0 - x: never "-0"
      table.add({index, sys.dof_labels()[k], m.lambda.real(), m.lambda.imag(), m.lambda.imag() / (2 * std::numbers::pi), zeta});
      Eigen::VectorXd re = sys.expand(m.shape.real(), true), im = sys.expand(m.shape.imag(), true);
      for (int n = 0; n < static_cast<int>(sys.nodes().size()); ++n) {
        const auto& node = sys.nodes()[n];
        for (int d = 0; d < rk::dof_count(node.kind); ++d) {
          const int f = sys.full_index(n, d);
          shapes.add({index, node.name, rk::dof_name(node.kind, d), re[f], im[f]});
        }
      }
    }
    ctx.output().write_table(table);
    ctx.output().write_table(shapes);
  }

  // The structure, and each mode's shape animated over one cycle: at phase theta_k = 2 pi k / phases
  // the displacement Re(phi e^{i theta_k}) (the shape as normalised in mode_shapes.csv), one .vtu
  // per phase in paraview/mode_NNN/, collected by paraview/mode_NNN.pvd (timestep: the phase in deg).
  void write_paraview(rk::AnalysisContext& ctx, const std::vector<Mode>& modes) const {
    const rk::System& sys = ctx.system();
    rk::vtk::Structure st = rk::vtk::structure(sys);
    ctx.output().write_file("paraview/structure.vtu", rk::vtk::vtu(st.grid));
    long index = 0;
    for (const auto& m : modes) {
      ++index;
      const Eigen::VectorXd re = sys.expand(m.shape.real(), true), im = sys.expand(m.shape.imag(), true);
      std::vector<rk::vtk::SeriesEntry> series;
      for (long k = 0; k < phases_; ++k) {
        const double theta = 2 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(phases_);
        rk::vtk::set_motion(st, sys, std::cos(theta) * re - std::sin(theta) * im);
        const std::string file = fmt::format("mode_{:03}/phase_{:03}.vtu", index, k);
        ctx.output().write_file("paraview/" + file, rk::vtk::vtu(st.grid));
        series.push_back({360.0 * static_cast<double>(k) / static_cast<double>(phases_), file});
      }
      ctx.output().write_file(fmt::format("paraview/mode_{:03}.pvd", index), rk::vtk::pvd(series));
    }
  }

  long count_;
  bool damped_;
  std::string method_;
  double shift_;
  bool paraview_;
  long phases_;
};

}  // namespace

ROTORKIT_PLUGIN("eigen", "1.1.0") {
  registry.add<rk::Analysis, EigenAnalysis>(
      {"eigen", "eigenanalysis: undamped generalized symmetric, or damped in state-space form", EigenAnalysis::params()});
}

// Static equilibrium R(q) = 0 (rates and accelerations zero). "linear": one solve K dq = -R at
// the current state. "newton": Newton-Raphson with the exact tangent K, external loads applied
// in equal load steps, each converged on residual and increment. At the equilibrium, the
// reactions at prescribed DOFs are the full residual there (R_full = f_int - s f_ext: the force
// the support applies to the structure).
//
// Convergence of a load step: |R| <= tol * max(|R0|, F) and |dq| <= tol * max(|q|, l_min), with
// R0 the residual at the start of the step, F = max_i sum_j |K_ij| l_j the model's force scale
// (the force that moves every DOF by its length l_j: a translation the model's size, a rotation
// 1 rad, a scalar DOF one unit of it) and l_min the smallest of those lengths. The floors matter
// when the step starts at an equilibrium: R0 is then round-off (a balanced rotor's centrifugal
// pulls cancel to ~1e-16 of themselves) and no iteration can reduce it by a factor tol.
//
// At the equilibrium it also writes the loads engineers read: with airloads, acp_loads and
// rotor_loads (rotorkit/numerics/aero_output.hpp) and their plots; with rotor blades, blade_loads
// (rotorkit/numerics/blade_loads.hpp: root and spanwise internal loads).
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <rotorkit/numerics/aero_output.hpp>
#include <rotorkit/analysis.hpp>
#include <rotorkit/numerics/blade_loads.hpp>
#include <rotorkit/linear_solver.hpp>
#include <rotorkit/plugin.hpp>
#include <rotorkit/vtk.hpp>
#include <spdlog/spdlog.h>

namespace {

class Static final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    return {
        rk::text("method", "linear: one solve about the current state; newton: Newton-Raphson iterations")
            .one_of({"linear", "newton"})
            .def(std::string("newton")),
        rk::integer("load_steps", "1", "number of equal load increments (newton)").min(1).def(1L),
        rk::integer("max_iterations", "1", "Newton iterations allowed per load step").min(1).def(50L),
        rk::real("tolerance", "1", "convergence: |R| <= tol * max(|R0|, model force scale) and |dq| <= tol * max(|q|, smallest DOF length)").positive().def(1e-10),
        rk::flag("plots", "write SVG plots of the rotors' airloads (spanwise loading, disk maps)").def(true),
        rk::flag("paraview", "also write the structure and its static deflection for ParaView: paraview/structure.vtu, paraview/static.vtu "
                             "(docs/paraview.md)")
            .def(false),
    };
  }

  Static(const rk::Params& p, const rk::BuildContext&)
      : newton_(p.text("method") == "newton"), steps_(p.integer("load_steps")), max_it_(p.integer("max_iterations")), tol_(p.real("tolerance")),
        plots_(p.flag("plots")), paraview_(p.flag("paraview")) {
    // Newton's settings would be ignored by the one linear solve: set to other than their defaults
    // (which `rotorkit export` writes), they are refused.
    if (!newton_)
      for (const auto& s : params())
        if ((s.name == "load_steps" || s.name == "max_iterations" || s.name == "tolerance") && p.values().at(s.name) != *s.default_value)
          throw rk::Error(fmt::format("'{}' does not apply to method = \"linear\" (one solve, no iterations); it is a setting of method = \"newton\"", s.name));
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    rk::SystemState& st = ctx.state();
    st.qd.setZero(), st.qdd.setZero();
    if (sys.size() == 0) throw rk::SolverError("the model has no free DOFs: every DOF is constrained");
    rk::SparseLU lu;
    Eigen::VectorXd R;
    rk::SystemJacobians J;
    const long steps = newton_ ? steps_ : 1;
    const Eigen::VectorXd lengths = rk::dof_lengths(sys);
    const double length_floor = rk::smallest_dof_length(sys);
    for (long step = 1; step <= steps; ++step) {
      st.load_scale = static_cast<double>(step) / steps;
      // Force scale for the residual test: the residual at the start of the step (the load
      // increment), at least the model's force scale F (see the top of the file).
      sys.jacobians(st, R, J);
      const double scale = std::max(R.lpNorm<Eigen::Infinity>(), force_scale(J.K, lengths));
      bool converged = false;
      for (long it = 1; it <= (newton_ ? max_it_ : 1); ++it) {
        if (it > 1) sys.jacobians(st, R, J);
        if (!lu.factorize(J.K)) fail_singular(sys, J.K);
        Eigen::VectorXd dq = lu.solve(-R);
        if (!dq.allFinite()) fail_singular(sys, J.K);
        st.q += dq;
        sys.residual(st, R);
        const double rnorm = R.lpNorm<Eigen::Infinity>(), dnorm = dq.lpNorm<Eigen::Infinity>();
        ctx.progress(fmt::format("static: load step {}/{}, iteration {}: |R| = {:.3e}, |dq| = {:.3e}", step, steps, it, rnorm, dnorm));
        if (!newton_) break;
        if (rnorm <= tol_ * scale && dnorm <= tol_ * std::max(st.q.lpNorm<Eigen::Infinity>(), length_floor)) {
          converged = true;
          break;
        }
      }
      if (newton_ && !converged) {
        Eigen::Index worst;
        R.cwiseAbs().maxCoeff(&worst);
        throw rk::SolverError(fmt::format(
            "Newton iterations did not converge in {} iterations at load step {}/{}: the largest residual {:.3e} is at {} (try more load_steps)",
            max_it_, step, steps, std::abs(R[worst]), sys.dof_labels()[worst]));
      }
    }
    write_displacements(ctx);
    if (paraview_) write_paraview(ctx);
    write_reactions(ctx);
    write_loads(ctx, plots_);
  }

 private:
  // F = max_i sum_j |K_ij| l_j.
  static double force_scale(const rk::SparseMatrix& K, const Eigen::VectorXd& lengths) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(K.rows());
    for (int j = 0; j < K.outerSize(); ++j)
      for (rk::SparseMatrix::InnerIterator it(K, j); it; ++it) f[it.row()] += std::abs(it.value()) * lengths[it.col()];
    return f.size() ? f.maxCoeff() : 0.0;
  }

  [[noreturn]] static void fail_singular(const rk::System& sys, const rk::SparseMatrix& K) {
    if (K.rows() > 3000)
      throw rk::SolverError(fmt::format("the stiffness matrix ({} DOFs) is singular: some DOFs carry no stiffness (add constraints or springs)", K.rows()));
    auto dofs = rk::null_space_dofs(K);
    throw rk::SolverError(fmt::format("the stiffness matrix is singular: DOFs {} carry no stiffness (add constraints or springs)",
                                      rk::list_labels(sys.dof_labels(), dofs)));
  }

  static void write_displacements(rk::AnalysisContext& ctx) {
    const rk::System& sys = ctx.system();
    Eigen::VectorXd q = sys.expand(ctx.state().q, false);
    rk::Table six{"displacements", {"node", "ux", "uy", "uz", "rx", "ry", "rz"}, {}};
    rk::Table scalar{"scalar_displacements", {"node", "q"}, {}};
    for (int n = 0; n < static_cast<int>(sys.nodes().size()); ++n) {
      const auto& node = sys.nodes()[n];
      if (node.kind == rk::NodeKind::scalar) {
        scalar.add({node.name, q[sys.full_index(n, 0)]});
        continue;
      }
      std::vector<rk::Table::Cell> row{node.name};
      for (int k = 0; k < 6; ++k) row.push_back(q[sys.full_index(n, k)]);
      six.add(std::move(row));
    }
    ctx.output().write_table(six);
    if (!scalar.rows.empty()) ctx.output().write_table(scalar);
  }

  // The structure, and the same grid with the equilibrium's displacement and rotation (of the full
  // DOFs, prescribed values included) as point vectors.
  static void write_paraview(rk::AnalysisContext& ctx) {
    const rk::System& sys = ctx.system();
    rk::vtk::Structure st = rk::vtk::structure(sys);
    ctx.output().write_file("paraview/structure.vtu", rk::vtk::vtu(st.grid));
    rk::vtk::set_motion(st, sys, sys.expand(ctx.state().q, false));
    ctx.output().write_file("paraview/static.vtu", rk::vtk::vtu(st.grid));
  }

  // reactions.csv: node, dof, reaction at every node DOF whose value is prescribed (fixed, or tied
  // by constraints to prescribed DOFs only), i.e. carried by no independent DOF.
  static void write_reactions(rk::AnalysisContext& ctx) {
    const rk::System& sys = ctx.system();
    rk::Table table{"reactions", {"node", "dof", "reaction"}, {}};
    Eigen::VectorXd full;
    bool any = false;
    for (int n = 0; n < static_cast<int>(sys.nodes().size()) && !any; ++n)
      for (int d = 0; d < rk::dof_count(sys.nodes()[n].kind); ++d) any = any || sys.independent_of(sys.full_index(n, d)) < 0;
    if (!any) return;
    try {
      full = sys.full_residual(ctx.state());
    } catch (const rk::Error& e) {
      spdlog::warn("static: reactions not written: {}", e.what());
      return;
    }
    for (int n = 0; n < static_cast<int>(sys.nodes().size()); ++n) {
      const auto& node = sys.nodes()[n];
      for (int d = 0; d < rk::dof_count(node.kind); ++d) {
        const int f = sys.full_index(n, d);
        if (sys.independent_of(f) < 0) table.add({node.name, rk::dof_name(node.kind, d), full[f]});
      }
    }
    ctx.output().write_table(table);
  }

  // acp_loads, rotor_loads (and plots "static_<rotor>_*.svg") and blade_loads at the equilibrium.
  static void write_loads(rk::AnalysisContext& ctx, bool plots) {
    const rk::System& sys = ctx.system();
    rk::AeroOutput aero(sys);
    aero.record(sys, ctx.state());
    aero.write_tables(ctx.output());
    if (plots) aero.write_plots(ctx.output(), "static");
    rk::BladeLoadsTable blades;
    try {
      if (blades.record(sys, ctx.state())) ctx.output().write_table(blades.table);
    } catch (const rk::SolverError&) {
      throw;
    } catch (const rk::Error& e) {  // a System without per-element residuals
      spdlog::warn("static: blade loads not written: {}", e.what());
    }
  }

  bool newton_;
  long steps_, max_it_;
  double tol_;
  bool plots_, paraview_;
};

}  // namespace

ROTORKIT_PLUGIN("static", "1.0.0") {
  registry.add<rk::Analysis, Static>({"static", "static equilibrium: linear solve or Newton-Raphson with load stepping", Static::params()});
}

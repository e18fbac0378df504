// Model order reduction about the current state.
//   guyan: static condensation onto chosen (master) DOFs r; the omitted DOFs o follow statically,
//          q = T q_r,  T = [I ; -K_oo^{-1} K_or],  K_r = T^T K T,  C_r = T^T C T,  M_r = T^T M T.
//          K_r is the exact static stiffness seen at the masters (Guyan 1965).
//   modal: state-space modal truncation: y' = A y + B f is projected onto the invariant subspace
//          of the retained modes (lowest frequencies) in real form, z' = A_r z + B_r f, y = V z,
//          A_r = W A V, B_r = W B with W V = I the matching rows of the inverse real eigenbasis:
//          the retained eigenvalues are kept exactly (up to round-off).
#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <rotorkit/analysis.hpp>
#include <rotorkit/linear_solver.hpp>
#include <rotorkit/numerics/modes.hpp>
#include <rotorkit/plugin.hpp>

namespace {

using cd = std::complex<double>;

class Reduction final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    return {
        rk::text("method", "guyan (static condensation onto the retained DOFs) or modal (state-space modal truncation)")
            .one_of({"guyan", "modal"}),
        rk::texts("retain", "guyan: retained DOFs as node.dof labels (\"tip.uz\") or node names (all free DOFs of the node)")
            .def(std::vector<std::string>{}),
        rk::integer("modes", "1", "modal: number of retained modes, lowest frequencies first (a complex pair is one mode)").min(1).def(10L),
        rk::text("format", "file format of the reduced matrices").one_of({"matrix_market", "csv"}).def(std::string("matrix_market")),
        rk::text("prefix", "prefix of the files written").def(std::string("reduced_")),
    };
  }

  Reduction(const rk::Params& p, const rk::BuildContext&) : p_(p) {
    if (p.text("method") == "guyan" && p.texts("retain").empty())
      throw rk::Error("method guyan needs the retained DOFs: give retain = [\"node.dof\", ...]");
    if (p.text("method") == "modal" && !p.texts("retain").empty())
      throw rk::Error("retain applies to method guyan only; method modal takes modes");
    // (modes at its default, which `rotorkit export` writes, is let through.)
    for (const auto& s : params())
      if (s.name == "modes" && p.text("method") == "guyan" && p.values().at("modes") != *s.default_value)
        throw rk::Error("modes applies to method modal only; method guyan takes retain");
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    rk::SystemState s = ctx.state();
    if (s.q.size() != sys.size()) s.resize(sys.size());
    Eigen::VectorXd R;
    rk::SystemJacobians J;
    sys.jacobians(s, R, J);
    const Eigen::MatrixXd K(J.K), C(J.C), M(J.M);
    if (p_.text("method") == "guyan")
      guyan(ctx, K, C, M);
    else
      modal(ctx, K, C, M);
  }

 private:
  std::vector<int> retained(const rk::System& sys) const {
    const auto& labels = sys.dof_labels();
    std::vector<char> keep(sys.size(), 0);
    for (const auto& name : p_.texts("retain")) {
      bool found = false;
      for (int i = 0; i < sys.size(); ++i)
        if (labels[i] == name || labels[i].rfind(name + ".", 0) == 0) keep[i] = 1, found = true;
      if (!found) {
        std::string why = "it is not a free DOF or a node with free DOFs";
        for (const auto& node : sys.nodes())
          if (node.name == name || name.rfind(node.name + ".", 0) == 0) why = "it is constrained or eliminated";
        throw rk::Error(fmt::format("retain: '{}' cannot be retained: {}", name, why));
      }
    }
    std::vector<int> out;
    for (int i = 0; i < sys.size(); ++i)
      if (keep[i]) out.push_back(i);
    return out;
  }

  void guyan(rk::AnalysisContext& ctx, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& M) const {
    const rk::System& sys = ctx.system();
    const auto& labels = sys.dof_labels();
    const std::vector<int> r = retained(sys);
    std::vector<int> o;
    for (int i = 0, k = 0; i < sys.size(); ++i) {
      if (k < static_cast<int>(r.size()) && r[k] == i)
        ++k;
      else
        o.push_back(i);
    }
    const int n = sys.size(), nr = static_cast<int>(r.size()), no = static_cast<int>(o.size());
    Eigen::MatrixXd Koo(no, no), Kor(no, nr);
    for (int a = 0; a < no; ++a) {
      for (int b = 0; b < no; ++b) Koo(a, b) = K(o[a], o[b]);
      for (int b = 0; b < nr; ++b) Kor(a, b) = K(o[a], r[b]);
    }
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n, nr);
    for (int b = 0; b < nr; ++b) T(r[b], b) = 1.0;
    if (no > 0) {
      Eigen::FullPivLU<Eigen::MatrixXd> lu(Koo);
      if (!lu.isInvertible()) {
        std::vector<int> bad;
        for (int i : rk::null_space_dofs(Koo.sparseView())) bad.push_back(o[i]);
        throw rk::SolverError(
            fmt::format("the omitted DOFs {} carry no stiffness of their own: retain them or add stiffness", rk::list_labels(labels, bad)));
      }
      const Eigen::MatrixXd X = -lu.solve(Kor);
      for (int a = 0; a < no; ++a) T.row(o[a]) = X.row(a);
    }
    const Eigen::MatrixXd Kr = T.transpose() * K * T, Cr = T.transpose() * C * T, Mr = T.transpose() * M * T;
    std::vector<std::string> rl;
    for (int i : r) rl.push_back(labels[i]);
    const std::string pre = p_.text("prefix"), f = p_.text("format");
    rk::linear::write_matrix(ctx.output(), pre + "K", Kr, f, rl, "Guyan-reduced stiffness");
    rk::linear::write_matrix(ctx.output(), pre + "C", Cr, f, rl, "Guyan-reduced damping");
    rk::linear::write_matrix(ctx.output(), pre + "M", Mr, f, rl, "Guyan-reduced mass");
    rk::linear::write_matrix(ctx.output(), pre + "T", T, f, rl, "q = T q_r (rows: independent DOFs, columns: retained DOFs)");
    rk::Table dofs{pre + "dofs", {"index", "label"}, {}};
    for (int b = 0; b < nr; ++b) dofs.add({static_cast<long>(b + 1), rl[b]});
    ctx.output().write_table(dofs);
    // Undamped modes of the reduced model (upper bounds of the full model's frequencies).
    std::vector<rk::linear::Mode> modes;
    const Eigen::MatrixXd Ms = 0.5 * (Mr + Mr.transpose()), Ks = 0.5 * (Kr + Kr.transpose());
    if (Eigen::LLT<Eigen::MatrixXd>(Ms).info() == Eigen::Success) {
      Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Ks, Ms);
      for (int i = 0; i < nr; ++i) {
        rk::linear::Mode m{cd(0.0, std::sqrt(std::max(es.eigenvalues()[i], 0.0))), (T * es.eigenvectors().col(i)).cast<cd>(), {}};
        rk::linear::normalise(m.shape);
        modes.push_back(std::move(m));
      }
      ctx.output().write_table(rk::linear::modes_table(pre, modes, labels));
      ctx.output().write_table(rk::linear::mode_shapes_table(pre, modes, sys));
    }
    ctx.progress(fmt::format("reduction: Guyan, {} DOFs onto {}", n, nr));
  }

  void modal(rk::AnalysisContext& ctx, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, const Eigen::MatrixXd& M) const {
    const rk::System& sys = ctx.system();
    const auto& labels = sys.dof_labels();
    const auto ss = rk::linear::state_space(K, C, M, labels);
    const int nx = ss.size();
    Eigen::EigenSolver<Eigen::MatrixXd> es(ss.A, true);
    if (es.info() != Eigen::Success) throw rk::SolverError("the eigenvalue iteration of the state matrix did not converge");
    // One entry per mode: eigenvalues with omega >= 0, sorted like every modes table.
    struct Entry {
      cd lambda;
      int index;
    };
    std::vector<Entry> all;
    for (int i = 0; i < nx; ++i)
      if (es.eigenvalues()[i].imag() >= 0) all.push_back({es.eigenvalues()[i], i});
    std::sort(all.begin(), all.end(), [](const Entry& a, const Entry& b) {
      if (std::abs(a.lambda.imag() - b.lambda.imag()) > 1e-12 * std::max(1.0, std::abs(b.lambda))) return a.lambda.imag() < b.lambda.imag();
      return std::abs(a.lambda) < std::abs(b.lambda);
    });
    const long keep = p_.integer("modes");
    if (keep > static_cast<long>(all.size()))
      throw rk::Error(fmt::format("modes = {} exceeds the {} modes of the system", keep, all.size()));
    // Real eigenbasis of the whole state space: [Re v, Im v] per complex pair, v per real root;
    // retained columns first.
    Eigen::MatrixXd V(nx, nx);
    std::vector<char> used(nx, 0);
    int col = 0;
    std::vector<cd> kept;
    auto put = [&](int i) {
      const Eigen::VectorXcd v = es.eigenvectors().col(i);
      if (col + (es.eigenvalues()[i].imag() > 0 ? 2 : 1) > nx)
        throw rk::SolverError("the eigenvalues of the state matrix do not come in conjugate pairs");
      if (es.eigenvalues()[i].imag() > 0)
        V.col(col++) = v.real(), V.col(col++) = v.imag();
      else
        V.col(col++) = v.real();
    };
    for (long k = 0; k < keep; ++k) put(all[k].index), kept.push_back(all[k].lambda);
    const int nz = col;
    for (std::size_t k = keep; k < all.size(); ++k) put(all[k].index);
    if (col != nx)
      throw rk::SolverError("the state matrix is defective (repeated roots without a full eigenbasis): modal truncation needs one");
    Eigen::FullPivLU<Eigen::MatrixXd> lu(V);
    if (!lu.isInvertible())
      throw rk::SolverError("the eigenvectors of the state matrix are not independent: modal truncation needs a full eigenbasis");
    const Eigen::MatrixXd W = lu.inverse().topRows(nz), Vr = V.leftCols(nz);
    const Eigen::MatrixXd Ar = W * ss.A * Vr, Br = W * ss.B;
    // Eigenvalues of the reduced model, matched to the retained ones.
    Eigen::EigenSolver<Eigen::MatrixXd> er(Ar, true);
    rk::Table check{
        p_.text("prefix") + "truncation", {"mode", "retained_real", "retained_imag", "reduced_real", "reduced_imag", "relative_error"}, {}};
    std::vector<rk::linear::Mode> modes;
    double worst = 0.0;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      int best = 0;
      for (int j = 1; j < nz; ++j)
        if (std::abs(er.eigenvalues()[j] - kept[k]) < std::abs(er.eigenvalues()[best] - kept[k])) best = j;
      const cd lr = er.eigenvalues()[best];
      const double e = std::abs(lr - kept[k]) / std::max(std::abs(kept[k]), 1e-300);
      worst = std::max(worst, e);
      check.add({static_cast<long>(k + 1), kept[k].real(), kept[k].imag(), lr.real(), lr.imag(), e});
      rk::linear::Mode m{cd(lr.real(), std::abs(lr.imag())), (Vr * er.eigenvectors().col(best)).head(ss.n), {}};
      if (lr.imag() < 0) m.shape = m.shape.conjugate();
      rk::linear::normalise(m.shape);
      modes.push_back(std::move(m));
    }
    const std::string pre = p_.text("prefix"), f = p_.text("format");
    std::vector<std::string> zl, yl;
    for (int j = 0; j < nz; ++j) zl.push_back(fmt::format("z{}", j + 1));
    for (int i = 0; i < nx; ++i) yl.push_back(ss.label(labels, i));
    rk::linear::write_matrix(ctx.output(), pre + "A", Ar, f, zl, "z' = A_r z + B_r f");
    rk::linear::write_matrix(ctx.output(), pre + "B", Br, f, zl, "z' = A_r z + B_r f (columns: forces on the independent DOFs)");
    std::string comment = "y = V z; rows:";
    for (const auto& l : yl) comment += " " + l;
    rk::linear::write_matrix(ctx.output(), pre + "V", Vr, f, zl, comment);
    ctx.output().write_table(check);
    ctx.output().write_table(rk::linear::modes_table(pre, modes, labels));
    ctx.output().write_table(rk::linear::mode_shapes_table(pre, modes, sys));
    ctx.progress(fmt::format("reduction: modal truncation, {} states onto {} ({} modes), worst retained-eigenvalue error {:.2g}", nx, nz,
                             keep, worst));
  }

  rk::Params p_;
};

}  // namespace

ROTORKIT_PLUGIN("reduction", "1.0.0") {
  registry.add<rk::Analysis, Reduction>(
      {"reduction", "model order reduction: Guyan static condensation or state-space modal truncation", Reduction::params()});
}

// Direct matrix input: a subsystem given as matrices from another code.
//   form = "matrices":  R = K q + C q' + M q'' - s f   on a list of node DOFs (inline, Matrix
//                        Market files or NASTRAN DMIG cards of a punch file);
//   form = "modal":     modal coordinates eta (internal DOFs) with modal mass m_j, frequency
//                        omega_j and damping ratio zeta_j, tied to the interface node DOFs u by
//                        u = Phi eta (mode shapes at the interface) through Lagrange multipliers
//                        lambda (internal DOFs, scaled by a to keep the pivots balanced):
//        R_u   = a lambda
//        R_eta = m eta'' + 2 zeta omega m eta' + omega^2 m eta - a Phi^T lambda
//        R_lam = a (u - Phi eta)
//   The multipliers are the interface forces / a. K is symmetric and indefinite (a saddle
//   point); eigen condenses the multipliers (and massless interface DOFs) out exactly.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

#include "matrix_files.hpp"

namespace {

struct LocalDof {
  std::string node;
  int dof = 0;
};

class DirectMatrix final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::text("form", "matrices: K, C, M, f on node DOFs; modal: modal mass, frequency, damping and interface mode shapes")
            .one_of({"matrices", "modal"})
            .def(std::string("matrices")),
        rk::texts("dofs", "DOFs of the matrix rows (matrices form) or of the mode-shape rows (modal form), as \"node.dof\", e.g. \"nose.uz\"")
            .def(std::vector<std::string>{}),
        rk::matrix("K", "N/m, N/rad, N m/rad", "stiffness matrix on 'dofs' (rows of numbers)").def(rk::RealMatrix{}),
        rk::matrix("C", "N s/m, N m s/rad", "damping matrix on 'dofs'").def(rk::RealMatrix{}),
        rk::matrix("M", "kg, kg m, kg m^2", "mass matrix on 'dofs' (symmetric)").def(rk::RealMatrix{}),
        rk::reals("force", "N or N m", "applied load vector on 'dofs' (scaled by the load factor)").def(std::vector<double>{}),
        rk::file_path("K_file", "Matrix Market file of the stiffness matrix on 'dofs'").def(std::string("")),
        rk::file_path("C_file", "Matrix Market file of the damping matrix on 'dofs'").def(std::string("")),
        rk::file_path("M_file", "Matrix Market file of the mass matrix on 'dofs'").def(std::string("")),
        rk::file_path("force_file", "Matrix Market file of the load vector on 'dofs' (n x 1)").def(std::string("")),
        rk::file_path("dmig_file", "NASTRAN punch / bulk-data file holding DMIG matrices").def(std::string("")),
        rk::text("K_name", "DMIG name of the stiffness matrix (e.g. KAAX)").def(std::string("")),
        rk::text("C_name", "DMIG name of the damping matrix").def(std::string("")),
        rk::text("M_name", "DMIG name of the mass matrix (e.g. MAAX)").def(std::string("")),
        rk::text("P_name", "DMIG name of the load vector (one column)").def(std::string("")),
        rk::text("phi_name", "DMIG name of the mode shapes (modal form): rows grid/component, column j = mode j (CJ = 0)").def(std::string("")),
        rk::reals("grids", "1", "DMIG grid and scalar point numbers, in the order of 'grid_nodes'").def(std::vector<double>{}),
        rk::node_names("grid_nodes", "node of each DMIG grid (six-DOF node: components 1-6) or scalar point (scalar node: component 0)")
            .def(std::vector<std::string>{}),
        rk::reals("modal_masses", "kg or kg m^2", "generalized mass of each mode (empty: 1 each)").positive().def(std::vector<double>{}),
        rk::reals("frequencies", "Hz", "natural frequency of each mode").non_negative().def(std::vector<double>{}),
        rk::reals("damping_ratios", "1", "modal damping ratio of each mode (empty: 0)").non_negative().def(std::vector<double>{}),
        rk::matrix("mode_shapes", "m or rad", "mode shapes at the interface: one row per entry of 'dofs', one column per mode").def(rk::RealMatrix{}),
    };
  }

  DirectMatrix(const rk::Params& p, const rk::BuildContext& ctx) : ctx_(ctx) {
    const bool modal = p.text("form") == "modal";
    const std::string dmig = p.text("dmig_file");
    std::map<std::string, rkdm::DmigMatrix> cards;
    if (!dmig.empty()) {
      dmig_path_ = ctx.resolve_path(dmig);
      cards = rkdm::read_dmig(dmig_path_);
      const auto& grids = p.reals("grids");
      const auto& gnodes = p.texts("grid_nodes");
      if (grids.size() != gnodes.size())
        throw rk::Error(fmt::format("'grids' has {} entries but 'grid_nodes' has {}", grids.size(), gnodes.size()));
      for (std::size_t k = 0; k < grids.size(); ++k) grid_node_[std::lround(grids[k])] = gnodes[k];
    } else {
      for (const char* key : {"K_name", "C_name", "M_name", "P_name", "phi_name"})
        if (!p.text(key).empty()) throw rk::Error(fmt::format("'{}' names a DMIG matrix but no 'dmig_file' is given", key));
    }
    std::vector<int> listed;  // local indices of 'dofs'
    for (const auto& d : p.texts("dofs")) listed.push_back(local_of(parse_dof(d)));

    if (!modal) {
      const std::size_t n = listed.size();
      using Trips = std::vector<std::tuple<int, int, double>>;
      auto from_list = [&](const Eigen::MatrixXd& A, bool vector = false) {
        Trips t;
        for (Eigen::Index a = 0; a < A.rows(); ++a)
          for (Eigen::Index b = 0; b < A.cols(); ++b)
            if (A(a, b) != 0.0) t.emplace_back(listed[a], vector ? 0 : listed[b], A(a, b));
        return t;
      };
      auto one = [&](const char* inline_key, const char* file_key, const char* dmig_key, Trips& t) {
        const rk::RealMatrix& rows = p.matrix(inline_key);
        const std::string file = p.text(file_key), dname = p.text(dmig_key);
        const int given = !rows.empty() + !file.empty() + !dname.empty();
        if (given > 1) throw rk::Error(fmt::format("give '{}' only once: inline, as '{}' or as '{}'", inline_key, file_key, dmig_key));
        if (!rows.empty()) t = from_list(from_rows(rows, inline_key, n));
        if (!file.empty()) t = from_list(from_market(ctx.resolve_path(file), n));
        if (!dname.empty()) t = from_dmig(cards, dname, false);
        return given;
      };
      Trips K, C, M, f;
      int any = one("K", "K_file", "K_name", K) + one("C", "C_file", "C_name", C) + one("M", "M_file", "M_name", M);
      const auto& inline_force = p.reals("force");
      const int forces = !inline_force.empty() + !p.text("force_file").empty() + !p.text("P_name").empty();
      if (forces > 1) throw rk::Error("give the load vector only once: 'force', 'force_file' or 'P_name'");
      if (!inline_force.empty()) {
        if (inline_force.size() != n) throw rk::Error(fmt::format("'force' has {} entries but 'dofs' lists {} DOFs", inline_force.size(), n));
        f = from_list(Eigen::Map<const Eigen::VectorXd>(inline_force.data(), static_cast<Eigen::Index>(n)), true);
      }
      if (!p.text("force_file").empty()) f = from_list(from_market(ctx.resolve_path(p.text("force_file")), n, 1), true);
      if (!p.text("P_name").empty()) f = from_dmig(cards, p.text("P_name"), true);
      if (any + forces == 0) throw rk::Error("no matrix is given: set K, C, M or force (inline, from Matrix Market files or DMIG names)");
      const int nl = local_size();
      auto dense = [nl](const Trips& t, int cols) {
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nl, cols);
        for (auto [r, c, v] : t) A(r, c) += v;
        return A;
      };
      K_ = dense(K, nl), C_ = dense(C, nl), M_ = dense(M, nl), f_ = dense(f, 1).col(0);
      const double masym = (M_ - M_.transpose()).cwiseAbs().maxCoeff();
      if (masym > 1e-10 * std::max(M_.cwiseAbs().maxCoeff(), 1e-300))
        throw rk::Error(fmt::format("the mass matrix is not symmetric (largest |M - M^T| = {:.3e})", masym));
      symmetric_ = (K_ - K_.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * std::max(K_.cwiseAbs().maxCoeff(), 1e-300);
      return;
    }

    // Modal form.
    for (const char* key : {"K", "C", "M"})
      if (!p.matrix(key).empty()) throw rk::Error(fmt::format("'{}' belongs to form = \"matrices\"; the modal form takes modal data", key));
    const auto& freq = p.reals("frequencies");
    const std::size_t m = freq.size();
    if (m == 0) throw rk::Error("the modal form needs 'frequencies' (one per mode)");
    Eigen::MatrixXd phi;  // interface DOFs x modes, rows in the order of iface_
    if (!p.text("phi_name").empty()) {
      if (!p.matrix("mode_shapes").empty()) throw rk::Error("give the mode shapes once: 'mode_shapes' or 'phi_name'");
      phi = modal_from_dmig(cards, p.text("phi_name"), m);
    } else {
      const rk::RealMatrix& rows = p.matrix("mode_shapes");
      if (rows.size() != listed.size())
        throw rk::Error(fmt::format("'mode_shapes' has {} rows but 'dofs' lists {} interface DOFs", rows.size(), listed.size()));
      if (rows.empty()) throw rk::Error("the modal form needs 'mode_shapes' (and 'dofs') or 'phi_name' in a DMIG file");
      phi.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(m));
      for (std::size_t r = 0; r < rows.size(); ++r) {
        if (rows[r].size() != m)
          throw rk::Error(fmt::format("row {} of 'mode_shapes' has {} entries for {} modes", r + 1, rows[r].size(), m));
        for (std::size_t j = 0; j < m; ++j) phi(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j)) = rows[r][j];
      }
      iface_ = listed;
    }
    std::set<int> unique(iface_.begin(), iface_.end());
    if (unique.size() != iface_.size()) throw rk::Error("an interface DOF is listed twice");
    auto per_mode = [&](const char* key, double fallback) {
      std::vector<double> v = p.reals(key);
      if (v.empty()) v.assign(m, fallback);
      if (v.size() != m) throw rk::Error(fmt::format("'{}' has {} entries for {} modes", key, v.size(), m));
      return v;
    };
    const auto mass = per_mode("modal_masses", 1.0), zeta = per_mode("damping_ratios", 0.0);
    const int nu = local_size(), nm = static_cast<int>(m), nl = static_cast<int>(iface_.size());
    internal_ = nm + nl;
    const int n = nu + internal_;
    K_.setZero(n, n), C_.setZero(n, n), M_.setZero(n, n), f_.setZero(n);
    double kmax = 0.0;
    for (int j = 0; j < nm; ++j) {
      const double w = 2 * std::numbers::pi * freq[j];
      M_(nu + j, nu + j) = mass[j];
      C_(nu + j, nu + j) = 2 * zeta[j] * w * mass[j];
      K_(nu + j, nu + j) = w * w * mass[j];
      kmax = std::max(kmax, w * w * mass[j]);
    }
    const double a = std::max(kmax, 1.0);
    for (int i = 0; i < nl; ++i) {
      const int lam = nu + nm + i;
      K_(iface_[i], lam) = K_(lam, iface_[i]) = a;
      for (int j = 0; j < nm; ++j) K_(nu + j, lam) = K_(lam, nu + j) = -a * phi(i, j);
    }
    symmetric_ = true;
  }

  std::vector<std::string> node_names() const override { return nodes_; }
  int internal_state_count() const override { return internal_; }
  // A direct matrix need not be free of rigid-body stiffness (it may hold ground springs).
  rk::ElementTraits traits() const override {
    return {.grounded = true, .applies_loads = !f_.isZero(0), .symmetric_stiffness = symmetric_};
  }

  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    r.residual = K_ * s.q + C_ * s.qd + M_ * s.qdd - s.load_scale * f_;
    if (r.want_jacobians) r.K = K_, r.C = C_, r.M = M_;
  }

 private:
  LocalDof parse_dof(const std::string& label) const {
    const auto dot = label.rfind('.');
    if (dot == std::string::npos || dot == 0)
      throw rk::Error(fmt::format("DOF '{}' is not of the form \"node.dof\" (e.g. \"nose.uz\")", label));
    const std::string node = label.substr(0, dot), dof = label.substr(dot + 1);
    const rk::NodeInfo& info = ctx_.node(node);
    const int d = rk::dof_index(info.kind, dof);
    if (d < 0)
      throw rk::Error(fmt::format("node '{}' has no DOF '{}' (expected {})", node, dof,
                                  info.kind == rk::NodeKind::scalar ? "q" : "ux, uy, uz, rx, ry or rz"));
    return {node, d};
  }

  // Local index of a node DOF, adding the node (all its DOFs) on first use.
  int local_of(const LocalDof& d) {
    auto it = std::find(nodes_.begin(), nodes_.end(), d.node);
    if (it == nodes_.end()) {
      offset_.push_back(local_size());
      sizes_.push_back(rk::dof_count(ctx_.node(d.node).kind));
      nodes_.push_back(d.node);
      it = nodes_.end() - 1;
    }
    return offset_[it - nodes_.begin()] + d.dof;
  }
  int local_size() const { return offset_.empty() ? 0 : offset_.back() + sizes_.back(); }

  LocalDof dmig_dof(const rkdm::DmigKey& k, const std::string& matrix, int line) const {
    auto it = grid_node_.find(k.grid);
    if (it == grid_node_.end())
      throw rk::Error(fmt::format("{}:{}: DMIG '{}' refers to grid {} which is not in 'grids'", dmig_path_.string(), line, matrix, k.grid));
    const rk::NodeInfo& info = ctx_.node(it->second);
    const bool scalar = info.kind == rk::NodeKind::scalar;
    if (scalar != (k.component == 0))
      throw rk::Error(fmt::format("{}:{}: DMIG '{}' uses component {} of grid {}, but node '{}' is a {} node (components {})", dmig_path_.string(),
                                  line, matrix, k.component, k.grid, info.name, scalar ? "scalar" : "six-DOF", scalar ? "0" : "1-6"));
    return {info.name, scalar ? 0 : k.component - 1};
  }

  const rkdm::DmigMatrix& find_dmig(const std::map<std::string, rkdm::DmigMatrix>& cards, const std::string& name) const {
    std::string key = name;
    for (auto& c : key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    auto it = cards.find(key);
    if (it == cards.end()) {
      std::string have;
      for (const auto& [n, _] : cards) have += (have.empty() ? "" : ", ") + n;
      throw rk::Error(fmt::format("{} has no DMIG matrix '{}' (it has: {})", dmig_path_.string(), name, have.empty() ? "none" : have));
    }
    return it->second;
  }

  // A DMIG matrix as (local row, local column, value), nodes added as they appear.
  std::vector<std::tuple<int, int, double>> from_dmig(const std::map<std::string, rkdm::DmigMatrix>& cards, const std::string& name, bool vector) {
    const rkdm::DmigMatrix& m = find_dmig(cards, name);
    std::vector<std::tuple<int, int, double>> t;
    std::set<rkdm::DmigKey> cols;
    for (const auto& e : m.entries) {
      const int r = local_of(dmig_dof(e.row, m.name, e.line));
      const int c = vector ? 0 : local_of(dmig_dof(e.col, m.name, e.line));
      cols.insert(e.col);
      t.emplace_back(r, c, e.value);
    }
    if (vector && cols.size() > 1)
      throw rk::Error(fmt::format("{}: DMIG '{}' has {} columns; a load vector has one", dmig_path_.string(), m.name, cols.size()));
    return t;
  }

  Eigen::MatrixXd modal_from_dmig(const std::map<std::string, rkdm::DmigMatrix>& cards, const std::string& name, std::size_t modes) {
    const rkdm::DmigMatrix& m = find_dmig(cards, name);
    std::map<int, int> row_of;  // local DOF -> interface row
    std::vector<std::tuple<int, long, double, int>> t;
    for (const auto& e : m.entries) {
      if (e.col.component != 0 || e.col.grid < 1 || e.col.grid > static_cast<long>(modes))
        throw rk::Error(fmt::format("{}:{}: DMIG '{}' column ({}, {}) is not a mode number 1..{} with component 0", dmig_path_.string(), e.line, m.name,
                                    e.col.grid, e.col.component, modes));
      const int l = local_of(dmig_dof(e.row, m.name, e.line));
      if (!row_of.count(l)) row_of[l] = static_cast<int>(iface_.size()), iface_.push_back(l);
      t.emplace_back(row_of[l], e.col.grid - 1, e.value, e.line);
    }
    Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(iface_.size()), static_cast<Eigen::Index>(modes));
    for (auto [r, c, v, line] : t) phi(r, c) = v;
    return phi;
  }

  static Eigen::MatrixXd from_rows(const rk::RealMatrix& rows, const char* key, std::size_t n) {
    if (rows.size() != n) throw rk::Error(fmt::format("'{}' has {} rows but 'dofs' lists {} DOFs", key, rows.size(), n));
    Eigen::MatrixXd A(n, n);
    for (std::size_t r = 0; r < n; ++r) {
      if (rows[r].size() != n) throw rk::Error(fmt::format("row {} of '{}' has {} entries; expected {} (one per DOF)", r + 1, key, rows[r].size(), n));
      for (std::size_t c = 0; c < n; ++c) A(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
    }
    return A;
  }

  static Eigen::MatrixXd from_market(const std::filesystem::path& file, std::size_t n, long cols = -1) {
    rkdm::MarketMatrix m = rkdm::read_matrix_market(file);
    const long want_cols = cols < 0 ? static_cast<long>(n) : cols;
    if (m.rows != static_cast<long>(n) || m.cols != want_cols)
      throw rk::Error(fmt::format("{}: the matrix is {}x{} but 'dofs' needs {}x{}", file.string(), m.rows, m.cols, n, want_cols));
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m.rows, m.cols);
    for (const auto& e : m.entries) A(e.row - 1, e.col - 1) += e.value;
    return A;
  }

  const rk::BuildContext& ctx_;
  std::filesystem::path dmig_path_;
  std::map<long, std::string> grid_node_;
  std::vector<std::string> nodes_;
  std::vector<int> offset_, sizes_;
  std::vector<int> iface_;
  int internal_ = 0;
  bool symmetric_ = true;
  Eigen::MatrixXd K_, C_, M_;
  Eigen::VectorXd f_;
};

}  // namespace

namespace {

const char* example = R"(
[[nodes]]
name = "a"
[[nodes]]
name = "b"
position = [1.0, 0.0, 0.0]
[[nodes]]
name = "s"
kind = "scalar"
[[elements]]
type = "direct_matrix"
name = "matrices"
dofs = ["a.uz", "b.uz", "s.q"]
K = [[2000.0, -1000.0, 0.0], [-1000.0, 1500.0, -500.0], [0.0, -500.0, 500.0]]
C = [[2.0, -1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, 0.5]]
M = [[3.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 1.0]]
force = [0.0, 10.0, -5.0]
[[elements]]
type = "direct_matrix"
name = "modal"
form = "modal"
dofs = ["a.uz", "b.uz", "b.ry"]
frequencies = [4.0, 11.0]
modal_masses = [50.0, 20.0]
damping_ratios = [0.02, 0.03]
mode_shapes = [[1.0, 0.3], [-0.5, 1.0], [0.2, -0.8]]
)";

}  // namespace

ROTORKIT_PLUGIN("direct_matrix", "1.0.0") {
  registry.add<rk::Element, DirectMatrix>(
      {"direct_matrix", "user matrices (inline, Matrix Market, NASTRAN DMIG) or a modal subsystem on interface node DOFs", DirectMatrix::params(),
       example});
}

// Linear constraints eliminated by the kernel's transformation q = T q_hat + q0:
//   fix            q_i = value for chosen DOFs of a node (single-point constraints)
//   linear_mpc     sum_i c_i q_i = rhs over DOFs of any nodes (gear ratios, sums, differentials)
//   rigid_link     slaves follow a master rigidly (small rotations):
//                    u_s = u_m + theta_m x (x_s - x_m),  theta_s = theta_m
//   hinge          two coincident nodes share all DOFs but the rotation about an axis:
//                    u_b = u_a,  (theta_b - theta_a) . e_k = 0 for the two axes e_k normal to it
//   released_dofs  two nodes share all DOFs but the released ones (a pin, a slider)
#include <cmath>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/constraint.hpp>
#include <rotorkit/plugin.hpp>

namespace {

class Fix final : public rk::Constraint {
 public:
  static rk::ParamList params() {
    return {
        rk::node_name("node", "constrained node"),
        rk::texts("dofs", "DOFs to fix: any of ux, uy, uz, rx, ry, rz (q on scalar nodes), or \"all\"").size(1, 6).def(std::vector<std::string>{"all"}),
        rk::reals("values", "m or rad", "prescribed values, one per DOF (empty: all zero)").def(std::vector<double>{}),
    };
  }

  Fix(const rk::Params& p, const rk::BuildContext& ctx) {
    const rk::NodeInfo& n = ctx.node(p.text("node"));
    std::vector<int> dofs;
    for (const auto& name : p.texts("dofs")) {
      if (name == "all")
        for (int k = 0; k < rk::dof_count(n.kind); ++k) dofs.push_back(k);
      else
        dofs.push_back(rk::dof_of(n, name));
    }
    const auto& values = p.reals("values");
    if (!values.empty() && values.size() != dofs.size())
      throw rk::Error(fmt::format("'values' has {} entries for {} fixed DOFs", values.size(), dofs.size()));
    for (std::size_t k = 0; k < dofs.size(); ++k)
      eqs_.push_back({{{n.name, dofs[k]}}, {1.0}, values.empty() ? 0.0 : values[k]});
  }

  std::vector<rk::LinearConstraintEquation> equations() const override { return eqs_; }

 private:
  std::vector<rk::LinearConstraintEquation> eqs_;
};

class LinearMpc final : public rk::Constraint {
 public:
  static rk::ParamList params() {
    return {
        rk::node_names("nodes", "node of each term").size(1, 1000),
        rk::texts("dofs", "DOF of each term (ux, uy, uz, rx, ry, rz; q on scalar nodes)").size(1, 1000),
        rk::reals("coefficients", "1", "coefficient of each term").size(1, 1000),
        rk::real("rhs", "m or rad", "right-hand side").def(0.0),
    };
  }

  LinearMpc(const rk::Params& p, const rk::BuildContext& ctx) {
    const auto& nodes = p.texts("nodes");
    const auto& dofs = p.texts("dofs");
    const auto& coef = p.reals("coefficients");
    if (nodes.size() != dofs.size() || nodes.size() != coef.size())
      throw rk::Error(fmt::format("'nodes', 'dofs' and 'coefficients' must have the same length (they have {}, {} and {})", nodes.size(),
                                  dofs.size(), coef.size()));
    eq_.rhs = p.real("rhs");
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      eq_.dofs.push_back({nodes[k], rk::dof_of(ctx.node(nodes[k]), dofs[k])});
      eq_.coefficients.push_back(coef[k]);
    }
  }

  std::vector<rk::LinearConstraintEquation> equations() const override { return {eq_}; }

 private:
  rk::LinearConstraintEquation eq_;
};

// Gear mesh between two rotational DOFs: theta_driven = -/+ ratio theta_driving ("reversed": the
// driven shaft turns the other way, as between two spur gears in mesh). The DOFs must be
// rotations: rx, ry, rz of six-DOF nodes (a bevel pair names different axes) or scalar DOFs (a
// drive-train angle).
class Gear final : public rk::Constraint {
 public:
  static rk::ParamList params() {
    return {
        rk::node_names("nodes", "driving node, then driven node").size(2),
        rk::texts("dofs", "rotation of each node: rx, ry or rz on a six-DOF node, q on a scalar node").size(2).def(std::vector<std::string>{"q", "q"}),
        rk::real("ratio", "1", "speed ratio n = driven speed / driving speed (a reduction gear has n < 1)").positive(),
        rk::flag("reversed", "the driven shaft turns the opposite way (theta_driven = -n theta_driving)").def(false),
    };
  }

  Gear(const rk::Params& p, const rk::BuildContext& ctx) {
    const auto& nodes = p.texts("nodes");
    const auto& dofs = p.texts("dofs");
    const double n = p.real("ratio"), sign = p.flag("reversed") ? -1.0 : 1.0;
    for (int k = 0; k < 2; ++k) {
      const rk::NodeInfo& node = ctx.node(nodes[k]);
      const int d = rk::dof_of(node, dofs[k]);
      if (node.kind == rk::NodeKind::six_dof && d < 3)
        throw rk::Error(fmt::format("a gear meshes rotations, but the {} DOF '{}.{}' is a translation (use rx, ry or rz, or a scalar node)",
                                    k == 0 ? "driving" : "driven", nodes[k], dofs[k]));
      eq_.dofs.push_back({nodes[k], d});
    }
    eq_.coefficients = {-sign * n, 1.0};
    eq_.rhs = 0.0;
  }

  std::vector<rk::LinearConstraintEquation> equations() const override { return {eq_}; }

 private:
  rk::LinearConstraintEquation eq_;
};

const rk::NodeInfo& six_dof_node(const rk::BuildContext& ctx, const std::string& name) {
  const rk::NodeInfo& n = ctx.node(name);
  if (n.kind != rk::NodeKind::six_dof) throw rk::Error(fmt::format("node '{}' is a scalar node; this constraint needs six-DOF nodes", name));
  return n;
}

class RigidLink final : public rk::Constraint {
 public:
  static rk::ParamList params() {
    return {
        rk::node_name("master", "node whose motion the slaves follow (six-DOF)"),
        rk::node_names("slaves", "nodes moving rigidly with the master (six-DOF)").size(1, 100000),
        rk::texts("dofs", "slave DOFs that are slaved: any of ux, uy, uz, rx, ry, rz, or \"all\"").size(1, 6).def(std::vector<std::string>{"all"}),
    };
  }

  RigidLink(const rk::Params& p, const rk::BuildContext& ctx) {
    const rk::NodeInfo& m = six_dof_node(ctx, p.text("master"));
    std::vector<int> dofs;
    for (const auto& name : p.texts("dofs")) {
      if (name == "all")
        for (int k = 0; k < 6; ++k) dofs.push_back(k);
      else
        dofs.push_back(rk::dof_of(m, name));
    }
    for (const auto& sname : p.texts("slaves")) {
      const rk::NodeInfo& s = six_dof_node(ctx, sname);
      if (s.name == m.name) throw rk::Error(fmt::format("node '{}' is both the master and a slave", s.name));
      const Eigen::Vector3d r = s.position - m.position;
      for (int d : dofs) {
        rk::LinearConstraintEquation eq;
        eq.dofs = {{s.name, d}, {m.name, d}};
        eq.coefficients = {1.0, -1.0};
        if (d < 3) {
          // (theta x r)_d = theta_{d+1} r_{d+2} - theta_{d+2} r_{d+1}  (indices mod 3)
          const int a = (d + 1) % 3, b = (d + 2) % 3;
          if (r[b] != 0.0) eq.dofs.push_back({m.name, 3 + a}), eq.coefficients.push_back(-r[b]);
          if (r[a] != 0.0) eq.dofs.push_back({m.name, 3 + b}), eq.coefficients.push_back(r[a]);
        }
        eqs_.push_back(std::move(eq));
      }
    }
  }

  std::vector<rk::LinearConstraintEquation> equations() const override { return eqs_; }

 private:
  std::vector<rk::LinearConstraintEquation> eqs_;
};

// Two nodes at the same place (checked to 1e-9 of the model size) joined by equations on the
// differences of their DOFs.
void check_coincident(const rk::NodeInfo& a, const rk::NodeInfo& b) {
  const double gap = (a.position - b.position).norm();
  if (gap > 1e-9 * std::max({1.0, a.position.norm(), b.position.norm()}))
    throw rk::Error(fmt::format("nodes '{}' and '{}' are {} m apart; a hinge joins coincident nodes (use a rigid_link for an offset)", a.name,
                                b.name, gap));
}

rk::LinearConstraintEquation difference(const std::string& a, const std::string& b, int first, const Eigen::Vector3d& e) {
  rk::LinearConstraintEquation eq;
  for (int k = 0; k < 3; ++k) {
    if (e[k] == 0.0) continue;
    eq.dofs.push_back({b, first + k}), eq.coefficients.push_back(e[k]);
    eq.dofs.push_back({a, first + k}), eq.coefficients.push_back(-e[k]);
  }
  return eq;
}

class Hinge final : public rk::Constraint {
 public:
  static rk::ParamList params() {
    return {
        rk::node_names("nodes", "the two coincident six-DOF nodes joined by the hinge").size(2),
        rk::reals("axis", "1", "hinge axis in global axes (the released rotation); normalised").size(3),
    };
  }

  Hinge(const rk::Params& p, const rk::BuildContext& ctx) {
    const auto& names = p.texts("nodes");
    const rk::NodeInfo& a = six_dof_node(ctx, names[0]);
    const rk::NodeInfo& b = six_dof_node(ctx, names[1]);
    if (a.name == b.name) throw rk::Error("a hinge joins two different nodes");
    check_coincident(a, b);
    Eigen::Vector3d axis(p.reals("axis").data());
    if (axis.norm() == 0.0) throw rk::Error("'axis' must not be the zero vector");
    axis.normalize();
    // Two unit vectors normal to the axis: the rotations about them are shared.
    Eigen::Index k;
    axis.cwiseAbs().minCoeff(&k);
    const Eigen::Vector3d e1 = axis.cross(Eigen::Vector3d::Unit(k)).normalized(), e2 = axis.cross(e1);
    for (int d = 0; d < 3; ++d) eqs_.push_back({{{b.name, d}, {a.name, d}}, {1.0, -1.0}, 0.0});
    for (const Eigen::Vector3d& e : {e1, e2}) {
      Eigen::Vector3d c = e;
      for (int j = 0; j < 3; ++j)
        if (std::abs(c[j]) < 1e-15) c[j] = 0.0;
      eqs_.push_back(difference(a.name, b.name, 3, c));
    }
  }

  std::vector<rk::LinearConstraintEquation> equations() const override { return eqs_; }

 private:
  std::vector<rk::LinearConstraintEquation> eqs_;
};

class ReleasedDofs final : public rk::Constraint {
 public:
  static rk::ParamList params() {
    return {
        rk::node_names("nodes", "the two coincident six-DOF nodes joined").size(2),
        rk::texts("released", "DOFs left free between them: any of ux, uy, uz, rx, ry, rz (global axes)").size(1, 5),
    };
  }

  ReleasedDofs(const rk::Params& p, const rk::BuildContext& ctx) {
    const auto& names = p.texts("nodes");
    const rk::NodeInfo& a = six_dof_node(ctx, names[0]);
    const rk::NodeInfo& b = six_dof_node(ctx, names[1]);
    if (a.name == b.name) throw rk::Error("'nodes' must name two different nodes");
    check_coincident(a, b);
    std::vector<bool> released(6, false);
    for (const auto& name : p.texts("released")) {
      const int d = rk::dof_of(a, name);
      if (released[d]) throw rk::Error(fmt::format("DOF '{}' is listed twice in 'released'", name));
      released[d] = true;
    }
    for (int d = 0; d < 6; ++d)
      if (!released[d]) eqs_.push_back({{{b.name, d}, {a.name, d}}, {1.0, -1.0}, 0.0});
  }

  std::vector<rk::LinearConstraintEquation> equations() const override { return eqs_; }

 private:
  std::vector<rk::LinearConstraintEquation> eqs_;
};

}  // namespace

ROTORKIT_PLUGIN("constraints", "1.0.0") {
  registry.add<rk::Constraint, Fix>({"fix", "single-point constraints: fix or prescribe DOFs of a node", Fix::params()});
  registry.add<rk::Constraint, LinearMpc>({"linear_mpc", "linear multi-point constraint sum c_i q_i = rhs", LinearMpc::params()});
  registry.add<rk::Constraint, Gear>({"gear", "gear mesh theta_driven = +/- ratio theta_driving between two rotational DOFs", Gear::params()});
  registry.add<rk::Constraint, RigidLink>({"rigid_link", "slave nodes follow a master node rigidly, with the lever arm (small rotations)", RigidLink::params()});
  registry.add<rk::Constraint, Hinge>({"hinge", "two coincident nodes share all DOFs except the rotation about an axis", Hinge::params()});
  registry.add<rk::Constraint, ReleasedDofs>({"released_dofs", "two coincident nodes share all DOFs except the listed ones", ReleasedDofs::params()});
}

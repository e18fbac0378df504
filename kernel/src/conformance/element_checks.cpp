// Element checks: exact Jacobians (vs central finite differences), mass symmetric and positive
// semi-definite, symmetric stiffness for conservative elements, zero elastic force under
// rigid-body motion, determinism. Each runs on every element of the model's example.
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fmt/format.h>

#include "conformance_checks.hpp"
#include "rotorkit/element.hpp"
#include "rotorkit/kernel/input.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/kernel/model.hpp"

namespace rk::conformance {

namespace {

struct Evaluation {
  Eigen::VectorXd R;
  Eigen::MatrixXd K, C, M;
};

// A frame that spins about a general axis, accelerates and translates: every inertial term an
// element adds in a moving frame (centrifugal, Coriolis, Euler, origin acceleration) is then in
// its Jacobians.
FrameMotion moving_frame() {
  FrameMotion f;
  f.omega = Eigen::Vector3d(0.3, -0.2, 5.0);
  f.omega_dot = Eigen::Vector3d(0.1, 0.2, -0.3);
  f.origin_velocity = Eigen::Vector3d(1.0, 0.5, 0.0);
  f.origin_acceleration = Eigen::Vector3d(0.5, -1.0, -9.81);
  f.azimuth = 1.85;
  f.orientation = Eigen::AngleAxisd(1.85, Eigen::Vector3d(0.1, 0.0, 1.0).normalized()).toRotationMatrix();
  return f;
}

Evaluation evaluate(const Element& e, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                    double load_scale, bool jac, const FrameMotion& frame = FrameMotion{}) {
  ElementState s{q, qd, qdd, 0.37, load_scale, frame};
  ElementResult r;
  r.reset(static_cast<int>(q.size()), jac);
  e.evaluate(s, r);
  return {r.residual, r.K, r.C, r.M};
}

// Per local DOF: is it a translation (scaled by the element's length) or not.
std::vector<bool> translation_dofs(const AssembledModel& model, const ElementInstance& inst) {
  std::vector<bool> out;
  for (const auto& name : inst.element->node_names())
    for (const auto& n : model.nodes())
      if (n.name == name) {
        for (int k = 0; k < dof_count(n.kind); ++k) out.push_back(n.kind == NodeKind::six_dof && k < 3);
      }
  out.resize(inst.dofs.size(), false);
  return out;
}

// Per local DOF, its label: "node.ux" (six-DOF node), "node.q" (scalar node), "internal state k".
std::vector<std::string> dof_labels(const AssembledModel& model, const ElementInstance& inst) {
  std::vector<std::string> out;
  for (const auto& name : inst.element->node_names())
    for (const auto& n : model.nodes())
      if (n.name == name) {
        for (int k = 0; k < dof_count(n.kind); ++k) out.push_back(n.kind == NodeKind::six_dof ? name + "." + six_dof_names[k] : name + ".q");
      }
  for (std::size_t k = out.size(); k < inst.dofs.size(); ++k) out.push_back(fmt::format("internal state {}", k - out.size() + 1));
  out.resize(inst.dofs.size());
  return out;
}

// "entry (row 7, column 7) = (b.ux, b.ux)" of a local matrix.
std::string entry_text(const std::vector<std::string>& labels, Eigen::Index i, Eigen::Index j) {
  return fmt::format("entry (row {}, column {}) = ({}, {})", i + 1, j + 1, labels[static_cast<std::size_t>(i)], labels[static_cast<std::size_t>(j)]);
}

// Where two evaluations first differ ("" when bit-identical), e.g. "R row 7 (b.ux): 1.0000000000000002 vs 1".
std::string first_difference(const Evaluation& a, const Evaluation& b, const std::vector<std::string>& labels) {
  for (Eigen::Index i = 0; i < a.R.size(); ++i)
    if (!(a.R[i] == b.R[i])) return fmt::format("R row {} ({}): {} vs {}", i + 1, labels[static_cast<std::size_t>(i)], a.R[i], b.R[i]);
  const Eigen::MatrixXd* A[3] = {&a.K, &a.C, &a.M};
  const Eigen::MatrixXd* B[3] = {&b.K, &b.C, &b.M};
  const char* names[3] = {"K", "C", "M"};
  for (int m = 0; m < 3; ++m) {
    if (A[m]->rows() != B[m]->rows() || A[m]->cols() != B[m]->cols()) return fmt::format("{} has another size", names[m]);
    for (Eigen::Index j = 0; j < A[m]->cols(); ++j)
      for (Eigen::Index i = 0; i < A[m]->rows(); ++i)
        if (!((*A[m])(i, j) == (*B[m])(i, j)))
          return fmt::format("{} {}: {} vs {}", names[m], entry_text(labels, i, j), (*A[m])(i, j), (*B[m])(i, j));
  }
  return "";
}

// `twin`: the same instance in a second model built from the same input (for the determinism check).
void check_instance(const AssembledModel& model, const ElementInstance& inst, const ElementInstance& twin, Collector& c, const std::string& where) {
  const Element& e = *inst.element;
  const int n = static_cast<int>(inst.dofs.size());
  std::vector<const NodeInfo*> nodes;
  for (const auto& name : e.node_names())
    for (const auto& nd : model.nodes())
      if (nd.name == name) nodes.push_back(&nd);
  double length = 0.0;
  for (auto* a : nodes)
    for (auto* b : nodes) length = std::max(length, (a->position - b->position).norm());
  if (length == 0.0) length = 1.0;
  auto is_translation = translation_dofs(model, inst);
  const auto labels = dof_labels(model, inst);

  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  for (int k = 0; k < n; ++k) {
    double s = is_translation[k] ? length : 1.0;
    q[k] = 1e-2 * s * u(rng), qd[k] = 1e-1 * s * u(rng), qdd[k] = s * u(rng);
  }

  // 1. Jacobians vs central differences. Steps: 1e-6 of the variable's scale for q (truncation
  // O(h^2) ~ 1e-12 relative); 1e-3 for q' and q'', on which residuals are usually linear, so that
  // the round-off eps |R| / h of a residual dominated by stiff K q terms stays small. The allowed
  // difference is 1e-6 of the largest entry plus that round-off bound.
  const char* names[3] = {"K = dR/dq", "C = dR/dq'", "M = dR/dq''"};
  const double eps = std::numeric_limits<double>::epsilon();
  const FrameMotion frames[2] = {FrameMotion{}, moving_frame()};
  const char* frame_names[2] = {"", " in a moving frame"};
  for (int fr = 0; fr < 2; ++fr) {
    Evaluation at = evaluate(e, q, qd, qdd, 1.0, true, frames[fr]);
    for (int which = 0; which < 3; ++which) {
      Eigen::MatrixXd fd(n, n);
      double roundoff = 0.0;
      for (int k = 0; k < n; ++k) {
        Eigen::VectorXd vp[3] = {q, qd, qdd}, vm[3] = {q, qd, qdd};
        double s = is_translation[k] ? length : 1.0;
        double h = (which == 0 ? 1e-6 : 1e-3) * (s + std::abs(vp[which][k]));
        vp[which][k] += h, vm[which][k] -= h;
        Eigen::VectorXd rp = evaluate(e, vp[0], vp[1], vp[2], 1.0, false, frames[fr]).R;
        Eigen::VectorXd rm = evaluate(e, vm[0], vm[1], vm[2], 1.0, false, frames[fr]).R;
        fd.col(k) = (rp - rm) / (2 * h);
        roundoff = std::max(roundoff, 10 * eps * std::max(rp.cwiseAbs().maxCoeff(), rm.cwiseAbs().maxCoeff()) / h);
      }
      const Eigen::MatrixXd& J = which == 0 ? at.K : which == 1 ? at.C : at.M;
      Eigen::Index wi = 0, wj = 0;
      const double diff = n > 0 ? (J - fd).cwiseAbs().maxCoeff(&wi, &wj) : 0.0;
      const double scale = std::max(J.cwiseAbs().maxCoeff(), fd.cwiseAbs().maxCoeff());
      const bool ok = diff <= 1e-6 * scale + roundoff;
      c.add(fmt::format("{}: Jacobian {} matches central finite differences{}", where, names[which], frame_names[fr]), ok,
            fmt::format("max difference {:.2e} of largest entry {:.2e}; allowed 1e-6 of it + round-off {:.1e}{}", diff, scale, roundoff,
                        ok ? "" : fmt::format("; worst {}: reported {:.6g}, finite differences {:.6g}", entry_text(labels, wi, wj), J(wi, wj), fd(wi, wj))));
    }
  }
  Evaluation base = evaluate(e, q, qd, qdd, 1.0, true);

  // 2. Mass: symmetric and positive semi-definite.
  const Eigen::MatrixXd& M = base.M;
  double mscale = std::max(M.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::Index ai = 0, aj = 0;
  double asym = n > 0 ? (M - M.transpose()).cwiseAbs().maxCoeff(&ai, &aj) / mscale : 0.0;
  c.add(fmt::format("{}: mass matrix symmetric", where), asym <= 1e-12,
        fmt::format("asymmetry {:.2e}{}", asym,
                    asym <= 1e-12 ? "" : fmt::format(" at {}: {:.6g} vs {:.6g} transposed", entry_text(labels, ai, aj), M(ai, aj), M(aj, ai))));
  double min_eig = 0.0;
  if (!M.isZero(0)) min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose())).eigenvalues().minCoeff() / mscale;
  c.add(fmt::format("{}: mass matrix positive semi-definite", where), min_eig >= -1e-10,
        fmt::format("smallest eigenvalue / largest entry {:.2e}", min_eig));

  // 3. Conservative elements: K symmetric at the reference state.
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  ElementTraits traits = e.traits();
  if (traits.symmetric_stiffness) {
    Eigen::MatrixXd K0 = evaluate(e, zero, zero, zero, 0.0, true).K;
    Eigen::Index ki = 0, kj = 0;
    double kasym = K0.isZero(0) ? 0.0 : (K0 - K0.transpose()).cwiseAbs().maxCoeff(&ki, &kj) / K0.cwiseAbs().maxCoeff();
    c.add(fmt::format("{}: stiffness symmetric at the reference state", where), kasym <= 1e-10,
          fmt::format("asymmetry {:.2e}{}", kasym,
                      kasym <= 1e-10 ? "" : fmt::format(" at {}: {:.6g} vs {:.6g} transposed", entry_text(labels, ki, kj), K0(ki, kj), K0(kj, ki))));
  }

  // 4. Rigid-body motion produces no elastic force (external loads switched off by load scale 0).
  if (traits.grounded || traits.applies_loads) {
    c.add(fmt::format("{}: zero elastic force under rigid-body motion", where), true,
          traits.grounded ? "not applicable: attached to ground" : "not applicable: applies external loads");
  } else {
    bool all_six = true, all_scalar = true;
    for (auto* nd : nodes) all_six = all_six && nd->kind == NodeKind::six_dof, all_scalar = all_scalar && nd->kind == NodeKind::scalar;
    std::vector<Eigen::VectorXd> modes;
    std::vector<std::string> mode_names;
    if (all_six && e.internal_state_count() == 0) {
      Eigen::Vector3d centre = nodes.front()->position;
      for (int axis = 0; axis < 3; ++axis) {
        Eigen::VectorXd t = Eigen::VectorXd::Zero(n), r = Eigen::VectorXd::Zero(n);
        Eigen::Vector3d a = Eigen::Vector3d::Unit(axis);
        for (std::size_t k = 0; k < nodes.size(); ++k) {
          t[6 * k + axis] = length;
          r.segment<3>(6 * k) = a.cross(nodes[k]->position - centre);
          r.segment<3>(6 * k + 3) = a;
        }
        modes.push_back(t), modes.push_back(r);
        mode_names.push_back(fmt::format("translation along {}", "xyz"[axis]));
        mode_names.push_back(fmt::format("rotation about {} through node '{}'", "xyz"[axis], nodes.front()->name));
      }
    } else if (all_scalar && e.internal_state_count() == 0) {
      modes.push_back(Eigen::VectorXd::Ones(n));
      mode_names.push_back("equal motion of every scalar node");
    }
    if (modes.empty()) {
      c.add(fmt::format("{}: zero elastic force under rigid-body motion", where), true, "not applicable: mixed node kinds or internal states");
    } else {
      // Amplitude 1e-8: second-order terms of a nonlinear element stay ~1e-8 relative, below 1e-6.
      double worst = 0.0;
      std::string failed;
      double kscale = std::max(base.K.cwiseAbs().maxCoeff(), 1e-300);
      for (std::size_t k = 0; k < modes.size(); ++k) {
        Eigen::VectorXd qr = 1e-8 * modes[k];
        Eigen::VectorXd R = evaluate(e, qr, zero, zero, 0.0, false).R;
        Eigen::Index row = 0;
        const double ratio = R.cwiseAbs().maxCoeff(&row) / (kscale * qr.cwiseAbs().maxCoeff());
        if (ratio > 1e-6 && !(ratio <= worst))
          failed = fmt::format("; worst mode: {}, force {:.3g} at row {} ({})", mode_names[k], R[row], row + 1, labels[static_cast<std::size_t>(row)]);
        worst = std::max(worst, ratio);
      }
      c.add(fmt::format("{}: zero elastic force under rigid-body motion", where), worst <= 1e-6,
            fmt::format("largest force / (|K| |q|) {:.2e}{}", worst, failed));
    }
  }

  // 5. Determinism: the same state gives bit-identical results in consecutive calls (eight, so a
  // result that changes every 2nd to 8th call shows), after calls at other states and without
  // Jacobians (another order), and from a second instance built from the same parameters.
  std::string why;
  const Evaluation first = evaluate(e, q, qd, qdd, 1.0, true);
  for (int k = 2; k <= 8 && why.empty(); ++k) {
    const std::string d = first_difference(first, evaluate(e, q, qd, qdd, 1.0, true), labels);
    if (!d.empty()) why = fmt::format("call {} of 8 consecutive calls at one state differs from the first: {}", k, d);
  }
  if (why.empty()) {
    const Eigen::VectorXd q2 = 0.5 * q, qd2 = -qd;
    for (int k = 0; k < 3 && why.empty(); ++k) {
      evaluate(e, q2, qd2, qdd, 1.0, k != 1);
      if (k == 2) evaluate(e, q, qd, qdd, 1.0, false);
      const std::string d = first_difference(first, evaluate(e, q, qd, qdd, 1.0, true), labels);
      if (!d.empty()) why = fmt::format("a call after calls at another state differs from the first: {}", d);
    }
  }
  if (why.empty()) {
    const std::string d = first_difference(first, evaluate(*twin.element, q, qd, qdd, 1.0, true), labels);
    if (!d.empty()) why = fmt::format("a second instance built from the same parameters differs: {}", d);
  }
  c.add(fmt::format("{}: deterministic", where), why.empty(), why);
}

}  // namespace

void check_element(Registry& registry, const ModelInfo& info, Collector& c) {
  if (info.decl.example.empty()) {
    c.add("has an example model", false, "declare ModelDeclaration::example: a small TOML model using the element");
    return;
  }
  try {
    PluginLoader loader(registry);
    ModelInput input = read_model_text(info.decl.example, info.decl.name + " example", ".", registry, loader);
    AssembledModel model(input, registry), twin(input, registry);
    int count = 0;
    for (std::size_t i = 0; i < model.elements().size(); ++i) {
      const auto& inst = model.elements()[i];
      if (inst.input->type != info.decl.name) continue;
      ++count;
      check_instance(model, inst, twin.elements()[i], c, fmt::format("example element '{}'", inst.input->name));
    }
    c.add("example model builds and uses the element", count > 0, fmt::format("{} instance(s)", count));
  } catch (const std::exception& e) {
    c.add("example model builds and uses the element", false, e.what());
  }
}

}  // namespace rk::conformance

#pragma once
// System: the assembled model as analyses see it. Constraints are already eliminated: the
// unknowns are the independent DOFs q_hat with q = T q_hat + q0, and every analysis (static,
// eigen, time marching, trim, linearisation, Floquet) is written against
//
//     R(t, q_hat, q_hat', q_hat'') = T^T R_full(t, T q_hat + q0, T q_hat', T q_hat'') = 0
//
// and its sparse Jacobians K, C, M (derivatives with respect to q_hat, q_hat', q_hat'').
#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "rotorkit/error.hpp"
#include "rotorkit/frame.hpp"
#include "rotorkit/node.hpp"

namespace rk {

using SparseMatrix = Eigen::SparseMatrix<double>;

struct AeroModel;  // rotorkit/aero_model.hpp
struct AeroLoads;  // rotorkit/aero_model.hpp

struct SystemState {
  Eigen::VectorXd q, qd, qdd;  // independent DOFs and their rates
  double time = 0.0;
  double load_scale = 1.0;

  void resize(int n) { q.setZero(n); qd.setZero(n); qdd.setZero(n); }
};

// A rotor of the model (a rotor subsystem), as the multiblade transform, fan plots and the models
// built in it (BuildContext::rotor()) need it.
struct RotorInfo {
  std::string name;
  int blade_count = 0;
  double omega = 0.0;      // rotor speed, rad/s (positive about the rotation direction)
  int direction = 1;       // +1 counter-clockwise seen from above (about +z of the shaft), -1 clockwise
  // Largest distance of a node of the rotor's frame from its shaft axis, m (0 when all its nodes
  // are on the shaft). Filled by BuildContext::rotor(); System::rotors() leaves it 0 for now.
  double radius = 0.0;
};

// An independent DOF that belongs to a blade of a rotor: blade k (0-based) of `rotor`, and its
// label on the reference blade ("tip.uz"), the same for every blade (what MBC pairs up).
struct BladeDof {
  int index = 0;           // independent DOF index
  std::string rotor;
  int blade = 0;
  std::string local;
};

// A control of the model (a pilot control, an actuator command): named, with its unit and the
// value the model was built at. Controls set model parameters (e.g. a constraint's prescribed
// swashplate angle, an applied load); the linearisation's input matrix is dR/du.
struct ControlInfo {
  std::string name, unit;
  double value = 0.0;
};

struct SystemJacobians {
  SparseMatrix K, C, M;
};

// One element's part of the full residual at a state (System::element_residuals): the rows of
// its nodes' DOFs (6 per six-DOF node, 1 per scalar node, node after node in `nodes` order;
// internal DOFs left out), in each node's own DOF axes (a blade copy's nodes: its blade's axes).
// By the residual convention (element.hpp) it is the load each node applies to the element:
// minus the load the element applies to the node (elastic, damping and inertial, and minus its
// external loads for elements that apply loads). Summed over the elements at a node it is R_full.
struct ElementResidual {
  std::string name;            // instance name (an aerodynamic supercomponent's element: its name)
  bool applies_loads = false;  // ElementTraits::applies_loads: external loads (airloads, applied loads), not a load path
  int supercomponent = -1;     // the aerodynamic supercomponent whose airloads it applies (index into AeroModel), else -1
  std::vector<int> nodes;      // indices into System::nodes()
  Eigen::VectorXd residual;
};

// A node on a rotor blade: a copy of a rotor subsystem's blade primitive (System::blade_nodes).
struct BladeNode {
  int node = 0;             // index into System::nodes()
  std::string rotor;        // the rotor subsystem (the node's frame)
  int blade = 0;            // 0-based
  double axes_angle = 0.0;  // its DOF axes (the blade's axes): the rotor frame's turned by this about z, rad
  std::string local;        // its name on the reference blade
};

class System {
 public:
  virtual ~System();

  // Number of independent DOFs.
  virtual int size() const = 0;
  // "node.dof" of each independent DOF, e.g. "tip.uz".
  virtual const std::vector<std::string>& dof_labels() const = 0;

  virtual void residual(const SystemState& s, Eigen::VectorXd& R) const = 0;
  virtual void jacobians(const SystemState& s, Eigen::VectorXd& R, SystemJacobians& J) const = 0;
  // R_full(t, T q_hat + q0, T q_hat', T q_hat'') on every node and internal DOF, before the
  // projection T^T. At a prescribed DOF (independent_of = -1) of an equilibrium it is the
  // reaction: the force or moment the support applies to the structure there.
  virtual Eigen::VectorXd full_residual(const SystemState& s) const {
    (void)s;
    throw Error("this System does not provide full residuals (reactions are not available)");
  }

  // The node DOFs (all of them, including prescribed ones) of an independent-DOF vector;
  // `rates` leaves out the prescribed offset q0.
  virtual Eigen::VectorXd expand(const Eigen::VectorXd& q_hat, bool rates = false) const = 0;
  virtual const std::vector<NodeInfo>& nodes() const = 0;
  // Position of node `node`'s DOF `dof` in the expanded vector.
  virtual int full_index(int node, int dof) const = 0;
  // Elements connected to a full DOF, as "type 'name'" (for messages that say where).
  virtual std::vector<std::string> elements_at(int full_dof) const = 0;
  // The independent DOF that carries most of a full DOF (for labels), or -1 when prescribed.
  virtual int independent_of(int full_dof) const = 0;

  // Rotors and the blade DOFs of each (empty for models without rotor subsystems).
  virtual std::vector<RotorInfo> rotors() const { return {}; }
  virtual std::vector<BladeDof> blade_dofs() const { return {}; }

  // The model's controls (empty when it has none), and the residual at state s with the controls
  // at u (one value per control) instead of their values: the same independent DOFs, the model's
  // parameters (and prescribed values) set by u.
  virtual std::vector<ControlInfo> controls() const { return {}; }
  virtual void residual_at_controls(const SystemState& s, const Eigen::VectorXd& u, Eigen::VectorXd& R) const {
    (void)s, (void)u, (void)R;
    throw Error("this System has no controls");
  }
  // The same model with its controls at u (one value per control): the same independent DOFs,
  // so a state of this System is a state of the other (trim moves the controls this way).
  virtual std::shared_ptr<const System> at_controls(const Eigen::VectorXd& u) const {
    (void)u;
    throw Error("this System cannot be rebuilt at other control values");
  }

  // The aerodynamic model (supercomponents, components, aerosegments and their ACPs), or nullptr
  // when the model has none.
  virtual const AeroModel* aero_model() const { return nullptr; }
  // The coupled aerodynamics at state s: every ACP's kinematics, inflow and loads, and each
  // rotor's integrated loads (empty when the model has no aerodynamics).
  virtual void aero_loads(const SystemState& s, AeroLoads& out) const;
  // Motion of a frame ("global" or a rotor subsystem's name) at time t, in its own axes.
  virtual FrameMotion frame_motion(const std::string& frame, double t) const {
    (void)t;
    throw Error("this System does not provide the motion of frame '" + frame + "'");
  }

  // Each element's part of the full residual at state s, at its nodes (internal loads: the
  // loads carried across a cut of the structure are those of the elements it cuts).
  virtual std::vector<ElementResidual> element_residuals(const SystemState& s) const {
    (void)s;
    throw Error("this System does not provide per-element residuals (internal loads are not available)");
  }
  // The nodes of the rotors' blades (empty for models without rotor subsystems).
  virtual std::vector<BladeNode> blade_nodes() const { return {}; }
};

// Length of each independent DOF, the scale a solver can measure its increments and the model's
// forces by: a translation's is the model's size (the diagonal of the box around the node
// positions), a rotation's 1 rad, a scalar DOF's one unit of it; DOFs on no node
// (element-internal DOFs, multipliers) have none (0).
inline Eigen::VectorXd dof_lengths(const System& sys) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& node : sys.nodes()) lo = lo.cwiseMin(node.position), hi = hi.cwiseMax(node.position);
  const double size = sys.nodes().empty() ? 0.0 : (hi - lo).norm();
  Eigen::VectorXd l = Eigen::VectorXd::Zero(sys.size());
  for (int n = 0; n < static_cast<int>(sys.nodes().size()); ++n) {
    const NodeKind kind = sys.nodes()[n].kind;
    for (int d = 0; d < dof_count(kind); ++d) {
      const int i = sys.independent_of(sys.full_index(n, d));
      if (i >= 0) l[i] = std::max(l[i], kind == NodeKind::six_dof && d < 3 ? size : 1.0);
    }
  }
  return l;
}

// The smallest positive DOF length (0 when no DOF has one).
inline double smallest_dof_length(const System& sys) {
  double out = 0.0;
  for (double l : dof_lengths(sys))
    if (l > 0 && (out == 0 || l < out)) out = l;
  return out;
}

}  // namespace rk

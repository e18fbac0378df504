#pragma once
// The assembled model: nodes, element and constraint instances built through the registry,
// the DOF map, constraint elimination q = T q_hat + q0, and sparse assembly of R, K, C, M.
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "rotorkit/constraint.hpp"
#include "rotorkit/element.hpp"
#include "rotorkit/kernel/input.hpp"
#include "rotorkit/system.hpp"

namespace rk {

class Registry;

struct ElementInstance {
  std::unique_ptr<Element> element;
  const InstanceInput* input = nullptr;
  std::vector<int> dofs;  // local DOF -> full DOF (node DOFs, then internal states)
  int frame = 0;          // index into the model's frames
  // Node axes -> element axes, per local DOF block of three (empty when all axes agree):
  // q_element = G q_node on each block.
  std::vector<Eigen::Matrix3d> axes;
};

class AssembledModel final : public System {
 public:
  // `control_values`: one per model control (nullptr: the controls' own values).
  AssembledModel(const ModelInput& input, const Registry& registry, const std::vector<double>* control_values = nullptr);
  ~AssembledModel() override;

  int size() const override { return static_cast<int>(T_.cols()); }
  const std::vector<std::string>& dof_labels() const override { return labels_; }
  void residual(const SystemState& s, Eigen::VectorXd& R) const override;
  void jacobians(const SystemState& s, Eigen::VectorXd& R, SystemJacobians& J) const override;
  Eigen::VectorXd full_residual(const SystemState& s) const override;
  Eigen::VectorXd expand(const Eigen::VectorXd& q_hat, bool rates) const override;
  const std::vector<NodeInfo>& nodes() const override { return nodes_; }
  int full_index(int node, int dof) const override { return node_offset_[node] + dof; }
  std::vector<std::string> elements_at(int full_dof) const override;
  int independent_of(int full_dof) const override;
  std::vector<RotorInfo> rotors() const override;
  std::vector<BladeDof> blade_dofs() const override;
  const AeroModel* aero_model() const override { return aero_.empty() ? nullptr : &aero_; }
  FrameMotion frame_motion(const std::string& frame, double t) const override;
  void aero_loads(const SystemState& s, AeroLoads& out) const override;
  std::vector<ControlInfo> controls() const override;
  void residual_at_controls(const SystemState& s, const Eigen::VectorXd& u, Eigen::VectorXd& R) const override;
  std::shared_ptr<const System> at_controls(const Eigen::VectorXd& u) const override;
  std::vector<ElementResidual> element_residuals(const SystemState& s) const override;
  std::vector<BladeNode> blade_nodes() const override;

  int full_size() const { return full_size_; }
  const std::vector<ElementInstance>& elements() const { return elements_; }
  const std::vector<std::string>& full_labels() const { return full_labels_; }
  const SparseMatrix& transformation() const { return T_; }
  const ModelInput& input() const { return input_; }

  // Evaluate every element at full-DOF state vectors (R, and K, C, M when J is given).
  void assemble_full(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, double t,
                     double load_scale, Eigen::VectorXd& R, SystemJacobians* J) const;

 private:
  // An element's local DOFs (node axes turned into the element's) and its frame's motion in its axes.
  const FrameMotion& local_state(const ElementInstance& inst, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                                 const std::vector<FrameMotion>& frames, Eigen::VectorXd& lq, Eigen::VectorXd& lqd, Eigen::VectorXd& lqdd,
                                 FrameMotion& turned) const;
  template <class F>
  static void for_each_axes_block(const ElementInstance& inst, F&& f);
  void eliminate_constraints(const std::vector<std::pair<const InstanceInput*, std::vector<LinearConstraintEquation>>>& eqs);
  void refuse_algebraic_loops() const;

  const ModelInput& input_;
  const Registry& registry_;
  std::vector<double> control_values_;
  // The model rebuilt at other control values (central differences ask for the same few again).
  // Shared, so a model in use by one thread outlives the cache's clearing by another.
  mutable std::map<std::vector<double>, std::shared_ptr<const AssembledModel>> at_controls_;
  mutable std::mutex at_controls_mutex_;
  std::vector<NodeInfo> nodes_;
  std::vector<int> node_offset_;
  std::vector<ElementInstance> elements_;
  int full_size_ = 0;
  std::vector<std::string> full_labels_, labels_;
  SparseMatrix T_;       // full x independent
  SparseMatrix Tt_;      // its transpose, kept for assembly
  Eigen::VectorXd q0_;   // prescribed offsets
  bool unconstrained_ = false;  // T = I, q0 = 0
  std::vector<int> independent_of_;
  // Frame 0 is the global frame; then one per rotor subsystem.
  struct Frame {
    std::string name;
    const RotorInput* rotor = nullptr;
    const GlobalFrameInput* global = nullptr;
    FrameMotion at(double t) const;
  };
  GlobalFrameInput global_frame_;  // the input's, with the controls' attitude (frames_ point here)
  std::vector<Frame> frames_;
  std::vector<double> node_axes_;        // per node: angle of its DOF axes about its frame's z
  std::vector<int> full_blade_;          // per full DOF: blade index or -1
  std::vector<std::string> full_local_;  // per full DOF: label on the reference blade
  std::vector<std::string> full_frame_;  // per full DOF: frame name
  std::vector<int> full_of_independent_;
  AeroModel aero_;  // the input's, with node indices and airloads models
  std::deque<InstanceInput> aero_instances_;                      // what the aerodynamic elements report as
  std::vector<std::pair<std::size_t, std::size_t>> aero_elements_;  // (element, supercomponent) of each
};

}  // namespace rk

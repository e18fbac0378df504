#pragma once
// The aerodynamic loads of one supercomponent (a rotor, a wing, a body) as an element of the
// structural system; kernel-internal. See aero_coupling.cpp for the equations.
#include <functional>
#include <vector>

#include "rotorkit/aero_model.hpp"
#include "rotorkit/element.hpp"
#include "rotorkit/inflow.hpp"
#include "rotorkit/node.hpp"

namespace rk {

class AeroCoupling final : public Element {
 public:
  // `nodes`: the system's nodes (the ACPs' links index into it); `frame_at(t)`: the motion of the
  // supercomponent's frame, for the time rates of unsteady airloads.
  AeroCoupling(const Supercomponent& sc, const std::vector<NodeInfo>& nodes, std::function<FrameMotion(double)> frame_at);

  std::vector<std::string> node_names() const override { return node_names_; }
  int internal_state_count() const override { return inflow_dofs_ + airload_states_; }
  ElementTraits traits() const override {
    ElementTraits t;
    t.applies_loads = true, t.symmetric_stiffness = false;
    return t;
  }
  void evaluate(const ElementState& state, ElementResult& result) const override;

  // What every ACP sees and produces at this state, and the rotor's integrated loads (rotors),
  // appended to `out` (supercomponent index `index`).
  void report(const ElementState& state, int index, AeroLoads& out) const;

  // Labels of the internal DOFs ("inflow.lambda0", "blade_b1.s3.x0").
  std::vector<std::string> internal_labels() const;

 private:
  struct Segment {
    int component = 0, index = 0;
    int a = 0, b = 0;      // local node indices (b == a: one node)
    int states = 0;        // first airloads state (local internal index, after the inflow DOFs)
    double state_scale = 1.0;
  };
  struct Inflow {
    RotorCondition condition;
    RotorLoads drive;  // the loads the inflow model is evaluated with
    const double* states = nullptr;
    int count = 0;
    double load_scale = 1.0;  // the load-stepping factor on the aerodynamic loads
  };
  struct SegmentResult {
    Eigen::Matrix<double, 12, 1> link = Eigen::Matrix<double, 12, 1>::Zero();  // generalised forces on the link DOFs (residual part)
    Eigen::VectorXd states;                                                   // airloads state rows
    Eigen::Vector3d coefficients = Eigen::Vector3d::Zero();                   // contribution to (CT, cl, cm) of the inflow convention
    double thrust = 0.0;                                                      // the CT share (force along the shaft / rho pi R^2 (Omega R)^2)
  };

  // The motion-dependent part of a segment at zero induced velocity: the section's kinematics
  // (and, for stateful airloads, the kinematics at t -+ h for the time rates), the link point's
  // rotation and the nodes' tangent operators for the virtual work. The inflow is added after
  // (add_air_velocity), so the inflow solve does not redo the structural kinematics.
  struct Section {
    SectionKinematics now, before, after;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity(), Ta = Eigen::Matrix3d::Identity(), Tb = Eigen::Matrix3d::Identity();
    double sin_psi = 0.0, cos_psi = 1.0;  // rotor blades: of the ACP's azimuth (the moment coefficients' arms)
  };
  // The frame at t and, for the rates, at t -+ rate_step().
  struct Frames {
    FrameMotion now, before, after;
  };
  Frames frames(const FrameMotion& f, double t) const;
  double rate_step() const { return 1e-3 * length_ / speed_; }
  Section section(const Segment& g, const double* z, const double* zd, const double* zdd, const Frames& fr) const;
  std::vector<Section> sections(const std::vector<double>& q, const std::vector<double>& qd, const std::vector<double>& qdd,
                                const Frames& fr) const;
  // A segment's loads with section `s` at induced inflow ratio `lambda`; `link`: with the
  // generalised forces on the link DOFs (else only the state rows and load coefficients).
  void loads(const Segment& g, const Section& s, const double* x, const double* xd, const Inflow& in, double lambda, double t,
             const FrameMotion& f, bool link, SegmentResult& out, AcpLoads* report) const;
  double inflow_ratio(const Segment& g, const Inflow& in, const FrameMotion& f) const;
  bool follows_moments(const Inflow& in) const;
  Inflow inflow_at(const FrameMotion& f, const double* dofs) const;
  // The rotor load coefficients of all segments at inflow `in`.
  Eigen::Vector3d coefficients(const std::vector<Section>& s, const Eigen::VectorXd& internal, const Eigen::VectorXd& internal_d,
                               const Inflow& in, double t, const FrameMotion& f) const;
  // Consistent loads for a stateless inflow model: c = coefficients(c).
  Eigen::Vector3d solve_inflow(const std::vector<Section>& s, const Eigen::VectorXd& internal, const Eigen::VectorXd& internal_d, Inflow in,
                               double t, const FrameMotion& f) const;
  void gather(const Segment& g, const std::vector<double>& all, double* z) const;

  const Supercomponent& sc_;
  std::function<FrameMotion(double)> frame_at_;
  std::vector<std::string> node_names_;
  std::vector<Eigen::Vector3d> positions_;  // reference positions of the local nodes, frame axes
  std::vector<Segment> segments_;
  bool rotor_ = false;
  bool consistent_ = false;  // stateless inflow model solved with the loads at every evaluation
  int inflow_states_ = 0;    // the inflow model's own states (system DOFs)
  int inflow_dofs_ = 0;      // internal DOFs of the inflow: its states, or the 3 lagged load coefficients
  int airload_states_ = 0;
  bool rates_ = false;       // stateful airloads: the section's time rates are needed
  double force_scale_ = 1.0, moment_scale_ = 1.0;  // rho pi R^2 (Omega R)^2, times R
  double length_ = 1.0, speed_ = 1.0;               // reference length and speed of the finite-difference steps
};

}  // namespace rk

#pragma once
// Controls as inputs of the linearised system. A model's controls u (System::controls(): pilot
// controls, actuator commands) set parameters and prescribed values, so the residual is
// R(t, q, q', q''; u) and its linearisation about (q0, u0) is
//
//     M dq'' + C dq' + K dq + G du = 0,   G = dR/du,
//
// i.e. the controls act as the generalised force f = -G du; in first-order form
// y' = A y + B f = A y + B_u du with B_u = -B G (B of rotorkit/numerics/modes.hpp's state_space).
// G is taken by central differences, the model being rebuilt at u0 +- h_j e_j: control-rate
// terms (a prescribed DOF's velocity times damping) are not part of it.
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rotorkit/system.hpp"

namespace rk::linear {

// Column j = (R(u0 + h_j e_j) - R(u0 - h_j e_j)) / (2 h_j), h_j = relative |u0_j| + absolute:
// exact (to round-off) for controls that enter linearly, O(h^2) otherwise.
inline Eigen::MatrixXd control_jacobian(const System& sys, const SystemState& s, double relative, double absolute) {
  const auto controls = sys.controls();
  const int m = static_cast<int>(controls.size());
  Eigen::VectorXd u0(m);
  for (int j = 0; j < m; ++j) u0[j] = controls[j].value;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(sys.size(), m);
  Eigen::VectorXd Rp, Rm, u = u0;
  for (int j = 0; j < m; ++j) {
    const double h = relative * std::abs(u0[j]) + absolute;
    u[j] = u0[j] + h;
    sys.residual_at_controls(s, u, Rp);
    u[j] = u0[j] - h;
    sys.residual_at_controls(s, u, Rm);
    u[j] = u0[j];
    G.col(j) = (Rp - Rm) / (2 * h);
  }
  return G;
}

inline std::vector<std::string> control_names(const System& sys) {
  std::vector<std::string> out;
  for (const auto& c : sys.controls()) out.push_back(c.name);
  return out;
}

}  // namespace rk::linear

#pragma once
// The initial trim estimate of a model (analysis `initial_trim`, and the start of `trim`): the
// rotor, its blades' aerodynamics, flap inertia and frequency, the flight condition and how the
// controls set the blade pitch, taken from the assembled System, then trim_estimate.hpp's model
// solved for the controls.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <rotorkit/params.hpp>
#include <rotorkit/registry.hpp>
#include <rotorkit/system.hpp>

#include "trim_estimate.hpp"
#include "trim_targets.hpp"

namespace rk_time {

// The estimate's settings (initial_trim's parameters besides controls, targets and values).
rk::ParamList estimate_params();

struct TrimEstimate {
  std::string rotor;          // the supercomponent
  Eigen::VectorXd controls;   // the moved controls' estimated values
  estimate::Rotor model;      // what was taken from the model
  estimate::Condition condition;
  estimate::Response response;
  double theta75 = 0.0;       // the estimated collective pitch at 75 % radius, rad
  double radius = 0.0, omega = 0.0, density = 0.0;
  int iterations = 0;
  std::vector<std::string> notes;  // where each property came from (logged)
};

// The estimate for the controls `moved` (indices into sys.controls()) to meet `targets` of the
// rotor `rotor` ("" : the model's only rotor with airloads). Throws rk::Error with one sentence
// when the model does not give what the estimate needs and the settings do not either.
TrimEstimate estimate_trim(const rk::System& sys, const rk::Params& settings, const std::vector<int>& moved,
                           const std::vector<Target>& targets, const std::string& rotor);

// The `initial_trim` analysis (initial_trim.cpp).
void register_initial_trim(rk::Registry& registry);

}  // namespace rk_time

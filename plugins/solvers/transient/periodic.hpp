#pragma once
// The periodic march shared by `periodic` and `trim`: period after period from the integrator's
// state until the state at the same azimuth repeats.
#include <functional>
#include <memory>
#include <string>

#include <rotorkit/analysis.hpp>
#include <rotorkit/registry.hpp>

#include "integrator.hpp"

namespace rk_time {

struct PeriodicMarch {
  long periods = 0;      // periods integrated
  double change = 0.0;   // relative change of the state over the last one
  bool converged = false;
};

// Integrates up to `max_periods` periods of `steps` steps. Converged when the state (rates in
// displacement units, times period / 2 pi) changes by less than `tolerance` of its size over a
// period, or by round-off of the model's smallest DOF length (a state at rest). Calls `begin`
// with each period's first state, `step` after every step, `done(k, time, change)` after period k.
PeriodicMarch march_periodic(const rk::System& sys, Integrator& integ, double period, long steps, double tolerance, long max_periods,
                             const std::function<void(const rk::SystemState&)>& begin, const std::function<void(const rk::SystemState&)>& step,
                             const std::function<void(long, double, double)>& done);

// Steps per period from steps_per_period or azimuth_step_deg (exactly one, dividing 360 deg).
long period_steps(const rk::Params& p);
// The period: `period`, or one revolution of the rotor subsystem `rotor` (the model's one).
double period_of(const rk::System& sys, const rk::Params& p);

// The index of node `name` in sys.nodes(), or -1 (vibration nodes, trim's reaction targets).
inline int node_index(const rk::System& sys, const std::string& name) {
  for (int n = 0; n < static_cast<int>(sys.nodes().size()); ++n)
    if (sys.nodes()[static_cast<std::size_t>(n)].name == name) return n;
  return -1;
}

// The `periodic` analysis (transient.cpp), for analyses built on it.
rk::ParamList periodic_params();
std::unique_ptr<rk::Analysis> make_periodic(const rk::Params& p, const rk::BuildContext& ctx);

// The `trim` analysis (trim.cpp).
void register_trim(rk::Registry& registry);

}  // namespace rk_time

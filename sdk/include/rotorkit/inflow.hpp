#pragma once
// Inflow: a rotor-level induced-velocity model with its own states. Two-way: the rotor gives
// its loads (thrust, roll and pitch moment coefficients) and the flight condition; the model
// answers the induced velocity at any point of the disk.
//
// Conventions (rotor frame): z along the shaft toward the thrust; inflow ratios are positive
// down through the disk (against z) and divided by the tip speed Omega R; azimuth psi = 0 over
// the tail (downstream), increasing in the direction of rotation, so r cos(psi) points aft and
// r sin(psi) toward the advancing side. Time derivatives of states are with respect to time in
// seconds (models written in rotor revolutions multiply by Omega). Every method is const and
// must be safe to call from several threads at once.
#include <span>

#include <Eigen/Core>

namespace rk {

struct RotorCondition {
  double omega = 1.0;     // rotor speed, rad/s
  double radius = 1.0;    // m
  double density = 1.225; // kg/m^3
  double mu = 0.0;        // advance ratio, V cos(alpha) / (Omega R)
  double mu_z = 0.0;      // normal inflow ratio of the free stream, V sin(alpha) / (Omega R), positive down through the disk
};

// One blade section's share of the thrust: at r/R and azimuth psi, its force along the shaft
// over rho pi R^2 (Omega R)^2 (a rotor's sections sum to CT).
struct SectionThrust {
  double r = 0.0, psi = 0.0, ct = 0.0;
};

struct RotorLoads {
  double ct = 0.0;  // thrust coefficient T / (rho pi R^2 (Omega R)^2)
  double cl = 0.0;  // roll moment coefficient L / (rho pi R^3 (Omega R)^2), positive advancing side up
  double cm = 0.0;  // pitch moment coefficient M / (rho pi R^3 (Omega R)^2), positive nose up
  // The blade sections that make up these totals, when known (a coupled rotor gives them; empty
  // when only the totals are). Models that resolve the disk loading (uses_section_loads()) are
  // driven by them instead of an assumed loading.
  std::span<const SectionThrust> sections = {};
};

class Inflow {
 public:
  virtual ~Inflow();
  virtual int state_count() const { return 0; }
  // Whether derivatives() reads RotorLoads::sections when they are given (the coupled rotor then
  // differentiates the state equations by each section's load, not only by CT, cl, cm).
  virtual bool uses_section_loads() const { return false; }
  // The steady states for these loads (what derivatives() drives the states to); a model
  // without states ignores the call.
  virtual void initialize(const RotorCondition&, const RotorLoads&, std::span<double> states) const { (void)states; }
  // d(states)/dt in 1/s.
  virtual void derivatives(const RotorCondition&, const RotorLoads&, std::span<const double> states,
                           std::span<double> state_derivatives) const { (void)states; (void)state_derivatives; }
  // Optional exact Jacobian A = d(state_derivatives)/d(states) (state_count() square, column
  // major). Returns false when the model does not provide it (callers then difference).
  virtual bool state_jacobian(const RotorCondition&, const RotorLoads&, std::span<const double> states,
                              Eigen::Ref<Eigen::MatrixXd> jacobian) const {
    (void)states; (void)jacobian;
    return false;
  }
  // Relative accuracy with which the model, at its default parameters, reproduces momentum
  // theory in hover (disk-average inflow sqrt(CT/2) under uniform loading). Exact models keep
  // the default; discretised wakes (finite blade count, wake length) declare what they meet,
  // which the conformance kit then checks and reports. A model whose inflow does not follow the
  // loads (a prescribed inflow) returns infinity, and the kit checks that independence instead.
  virtual double hover_momentum_tolerance() const { return 1e-6; }
  // Induced inflow ratio (positive down through the disk, divided by Omega R; the free stream's
  // mu_z is not included) at the nondimensional radius r/R and azimuth psi.
  virtual double inflow_ratio(const RotorCondition&, const RotorLoads&, std::span<const double> states,
                              double r, double psi) const = 0;
};

}  // namespace rk

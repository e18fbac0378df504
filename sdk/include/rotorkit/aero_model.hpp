#pragma once
// The aerodynamic model of a vehicle, the 2GCHAS hierarchy: supercomponents (a rotor, a wing, an
// aerodynamic body) -> components (one blade, one wing half) -> aerosegments, each evaluated at an
// Aerodynamic Computation Point (ACP) tied to the structure. And the section kinematics at an ACP:
// the relative air velocity (tangential, perpendicular, radial), pitch, pitch rate, angle of attack
// and Mach number, returned as an rk::SectionInput so any airloads plugin can be evaluated on it.
//
// Frames and signs (the kernel's blade axes; docs/validation/aero_model.md):
// - Everything structural is given in the axes of the supercomponent's frame F (the global frame,
//   or a rotor subsystem's frame spinning about its z axis, the shaft). FrameMotion gives F's
//   motion in F's own axes and F's orientation in global axes.
// - Component axes (columns of Component::axes, in F's axes): x along the span (outboard), z
//   "up" (for a rotor blade: along the shaft, the thrust direction), y = z x x. A rotor blade k's
//   axes are F's axes turned by its azimuth offset about z, exactly the axes the kernel writes that
//   blade copy's DOFs in. The leading edge points toward lead * y: a blade of a counter-clockwise
//   rotor (about +z) moves toward +y, so lead = +1; a clockwise rotor's blade has lead = -1.
// - Section axes at an ACP: the component axes carried by the structural rotation, split into the
//   flap/lag part B (the smallest rotation taking the reference span axis to the deformed one) and
//   the elastic pitch about the deformed span axis. The velocities are resolved in B:
//     u_t = -(w . lead B e_y)  > 0: air arriving at the leading edge,
//     u_p =  (w . B e_z)       > 0: air moving up through the section (Johnson's U_P = -u_p),
//     u_r =  (w . B e_x)       > 0: air moving outboard,
//   with w the air velocity relative to the section (wind + induced minus the section's inertial
//   velocity). Pitch theta = twist + elastic pitch (nose-up: leading edge up, i.e. about lead * x),
//   and alpha = theta + atan2(u_p, u_t) (airloads.hpp).
// - Section offsets, chordwise and positive toward the leading edge along the pitched chord: the
//   elastic axis lies ea_offset ahead of the structural reference point (the node line), and the
//   quarter chord qc_offset ahead of the elastic axis. The velocities are taken at the elastic
//   axis, which is therefore SectionInput::pitch_axis = 0.25 + qc_offset / chord (fraction aft of
//   the leading edge).
// - Structural rotations are rotation vectors (the nodes' rx, ry, rz, small in the kernel's
//   elements; used exactly here: R = exp([phi]x), omega = T(phi) phi').
#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "rotorkit/airloads.hpp"
#include "rotorkit/frame.hpp"
#include "rotorkit/params.hpp"

namespace rk {

enum class AeroKind { rotor, wing, aerobody };

inline const char* to_string(AeroKind k) { return k == AeroKind::rotor ? "rotor" : k == AeroKind::wing ? "wing" : "aerobody"; }

// Where an ACP takes its motion from: a point between two nodes (eta = 0 at a, 1 at b; a == b for
// one node), plus a rigid offset carried by the structural rotation.
struct StructuralLink {
  std::string node_a, node_b;         // node names as built (blade copies: _bK)
  int a = -1, b = -1;                 // indices into System::nodes() (set by the kernel)
  double axes_a = 0.0, axes_b = 0.0;  // angle about F's z of each node's DOF axes (blade copies)
  double eta = 0.0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // reference offset from the node line, F's axes, m
};

struct AeroComputationPoint {
  double r = 0.0;          // span position: x in component axes from the component origin, m
  double chord = 1.0;      // m
  double twist = 0.0;      // built-in pitch, nose-up, rad
  double ea_offset = 0.0;  // elastic axis ahead of the structural reference point, m
  double qc_offset = 0.0;  // quarter chord ahead of the elastic axis, m
  StructuralLink link;
};

struct Aerosegment {
  int index = 0;                      // 0-based along the component
  double r_start = 0.0, r_end = 0.0;  // m
  AeroComputationPoint acp;
  double width() const { return r_end - r_start; }
};

struct AeroComponent {
  std::string name;                                    // "blade_b1", "left_wing"
  std::string primitive;                               // the linked structural primitive (blade copies: _bK)
  int blade = -1;                                      // rotor blades: 0-based blade index
  double azimuth_offset = 0.0;                         // rotor blades: psi_k - Omega t = azimuth0 + 2 pi k / N, rad
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // component axes (columns) in F's axes
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();    // F's axes, m (rotor: the hub centre)
  int lead = 1;                                        // leading edge toward +y (1) or -y (-1) of the component axes
  std::vector<Aerosegment> segments;
};

class Airloads;
class Inflow;

struct Supercomponent {
  std::string name;
  AeroKind kind = AeroKind::rotor;
  std::string subsystem;         // the subsystem it is written in
  std::string frame = "global";  // F: "global" or the rotor subsystem's name
  std::string airloads;          // airloads model type ("" when none)
  Params airloads_params;
  std::shared_ptr<const Airloads> airloads_model;  // built by the kernel when `airloads` is given
  // Rotors: the inflow model coupled to the rotor's computed loads ("" when none: no induced
  // velocity), its parameters, and the time constant of the load lag when the model has no
  // states of its own (0: the inflow is solved consistently with the loads at every evaluation).
  std::string inflow;
  Params inflow_params;
  std::shared_ptr<const Inflow> inflow_model;
  double inflow_time_constant = 0.0;  // s
  double air_density = 1.225;                      // kg/m^3
  double speed_of_sound = 340.3;                   // m/s
  // Rotors: blade count, speed, rotation direction, radius (largest r_end).
  int blades = 0;
  double omega = 0.0;
  int direction = 1;
  double radius = 0.0;
  std::vector<AeroComponent> components;
};

struct AeroModel {
  std::vector<Supercomponent> supercomponents;
  bool empty() const { return supercomponents.empty(); }
};


// Motion of the structural reference point of an ACP, in F's axes.
struct PointMotion {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          // current position, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // relative to F, m/s
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();          // rotation vector from the reference orientation, rad
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // relative to F, rad/s
};

struct SectionKinematics {
  SectionInput input;                                  // ut, up, ur, theta, theta_dot, chord, pitch_axis, mach, density, speed of sound
  double alpha = 0.0;                                  // theta + atan2(up, ut), rad
  double speed = 0.0;                                  // hypot(ut, up), m/s
  double dynamic_pressure = 0.0;                       // rho speed^2 / 2, Pa
  double elastic_pitch = 0.0;                          // rad (in theta)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // elastic-axis point, F's axes, m
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // B: span, y, up (columns) in F's axes
};

// The coupled aerodynamics evaluated at a system state (System::aero_loads): what every ACP sees
// and produces, and each rotor's integrated loads.
struct AcpLoads {
  int supercomponent = 0, component = 0, segment = 0;  // indices into AeroModel
  double psi = 0.0;                                    // rotor blades: azimuth of the blade, rad (0 over the tail)
  SectionKinematics kinematics;                        // induced velocity included
  double inflow_ratio = 0.0;                           // rotors: induced inflow ratio at the ACP (down through the disk, / Omega R)
  Eigen::Vector3d induced_velocity = Eigen::Vector3d::Zero();  // F's axes, m/s
  SectionOutput out;                                   // the airloads model's coefficients and loads per span
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     // load per span at the elastic axis, F's axes, N/m
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();    // moment per span about the elastic axis, F's axes, N m/m
  double normal_force = 0.0;                           // per span along the section's up axis (B e_z), N/m
};

// A rotor's loads from its blades' airloads, about the hub. Shaft axes: the rotor's non-rotating
// axes (x aft, i.e. psi = 0; z along the shaft toward the thrust; y = z x x, toward the
// advancing side of a counter-clockwise rotor). Signs as in Johnson's Rotorcraft Aeromechanics:
// thrust T = F_z, H force = F_x (aft), Y force = F_y; roll M_x and pitch M_y moments about the
// hub; torque Q = the moment the air applies against the rotation (positive when power is
// absorbed), power P = Q Omega.
struct RotorAeroLoads {
  std::string name;
  int supercomponent = 0;
  double omega = 0.0, radius = 0.0, solidity = 0.0, density = 1.225;
  double mu = 0.0, mu_z = 0.0;  // advance ratio and normal inflow ratio of the free stream (down through the disk)
  double lambda_i = 0.0;        // mean induced inflow ratio over the disk (area-weighted at the ACPs)
  Eigen::Vector3d force_shaft = Eigen::Vector3d::Zero(), moment_shaft = Eigen::Vector3d::Zero();    // N, N m
  Eigen::Vector3d force_global = Eigen::Vector3d::Zero(), moment_global = Eigen::Vector3d::Zero();  // global axes, N, N m
  double thrust = 0.0, h_force = 0.0, y_force = 0.0, roll = 0.0, pitch = 0.0, torque = 0.0, power = 0.0;
  double ct = 0.0, cq = 0.0, cp = 0.0, ct_sigma = 0.0;
  // The load coefficients that drive the inflow model (inflow.hpp conventions).
  double inflow_ct = 0.0, inflow_cl = 0.0, inflow_cm = 0.0;
  std::vector<double> inflow_states;
  // Ideal power over actual in hover, CT^(3/2) / (sqrt(2) CP) (0 when CP <= 0).
  double figure_of_merit() const { return cp > 0.0 && ct > 0.0 ? std::pow(ct, 1.5) / (std::sqrt(2.0) * cp) : 0.0; }
};

struct AeroLoads {
  std::vector<AcpLoads> acps;
  std::vector<RotorAeroLoads> rotors;
};

// Defined in the kernel (kernel/src/aero_model.cpp): their Eigen expressions are compiled once
// there, not in every file that includes this header.
namespace aero {

Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// exp([phi]x) and the tangent operator T(phi) with omega = T(phi) phi' (spatial angular velocity).
Eigen::Matrix3d rotation_of(const Eigen::Vector3d& phi);
Eigen::Matrix3d tangent_of(const Eigen::Vector3d& phi);

// Node motion in F's axes from its DOFs (ux, uy, uz, rx, ry, rz) written in axes turned by
// `axes_angle` about F's z, and the node's reference position (F's axes).
PointMotion node_motion(const Eigen::Vector3d& reference, double axes_angle, const double* q, const double* qd);

// Linear interpolation between two point motions (eta = 0: a), then the link's rigid offset
// carried by the rotation. Rotation vectors are interpolated linearly (exact for equal rotations,
// second order in their difference otherwise).
PointMotion linked_motion(const StructuralLink& link, const PointMotion& a, const PointMotion& b);

}  // namespace aero

// Section kinematics at an ACP of a component: the structural point's motion relative to F, F's
// motion, and the air's own velocity (wind plus induced velocity) in global axes. Pure and
// thread-safe. The rates ut_dot, up_dot and theta_ddot are left at zero (see section_rates()).
SectionKinematics section_kinematics(const AeroComputationPoint& acp, const AeroComponent& component, const PointMotion& point,
                                     const FrameMotion& frame, const Eigen::Vector3d& air_velocity_global, double air_density,
                                     double speed_of_sound);

// The kinematics with a uniform air velocity `air` (F's axes, m/s) added: ut, up, ur, the speed,
// Mach number, angle of attack and dynamic pressure (what section_kinematics gives with that
// velocity added to the air's, to round-off). The coupling adds the induced velocity this way, so
// the inflow solve does not redo the structural kinematics.
void add_air_velocity(SectionKinematics& k, const AeroComponent& component, const Eigen::Vector3d& air);

// ut_dot, up_dot, theta_ddot (and the angle-of-attack rate, returned) by central differences of
// the kinematics at t - h and t + h (the caller evaluates them with the state advanced by
// q +- h q' + h^2/2 q'', q' +- h q''; truncation O(h^2)).
double section_rates(SectionKinematics& at, const SectionKinematics& minus, const SectionKinematics& plus, double h);

}  // namespace rk

// The section kinematics of rotorkit/aero_model.hpp, compiled once in the kernel.
#include "rotorkit/aero_model.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace rk {

namespace aero {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Matrix3d rotation_of(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

Eigen::Matrix3d tangent_of(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  const Eigen::Matrix3d S = skew(phi);
  if (a < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * S + S * S / 6.0;  // series, error O(a^4)
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(a)) / (a * a) * S + (a - std::sin(a)) / (a * a * a) * S * S;
}

PointMotion node_motion(const Eigen::Vector3d& reference, double axes_angle, const double* q, const double* qd) {
  const Eigen::Matrix3d G = Eigen::AngleAxisd(axes_angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  PointMotion m;
  const Eigen::Vector3d phi = G * Eigen::Vector3d(q[3], q[4], q[5]);
  m.position = reference + G * Eigen::Vector3d(q[0], q[1], q[2]);
  m.velocity = G * Eigen::Vector3d(qd[0], qd[1], qd[2]);
  m.rotation = phi;
  m.angular_velocity = tangent_of(phi) * (G * Eigen::Vector3d(qd[3], qd[4], qd[5]));
  return m;
}

PointMotion linked_motion(const StructuralLink& link, const PointMotion& a, const PointMotion& b) {
  const double e = link.eta;
  PointMotion m;
  m.position = (1 - e) * a.position + e * b.position;
  m.velocity = (1 - e) * a.velocity + e * b.velocity;
  m.rotation = (1 - e) * a.rotation + e * b.rotation;
  m.angular_velocity = (1 - e) * a.angular_velocity + e * b.angular_velocity;
  if (!link.offset.isZero(0)) {
    const Eigen::Vector3d d = rotation_of(m.rotation) * link.offset;
    m.position += d;
    m.velocity += m.angular_velocity.cross(d);
  }
  return m;
}

}  // namespace aero

SectionKinematics section_kinematics(const AeroComputationPoint& acp, const AeroComponent& component, const PointMotion& point,
                                     const FrameMotion& frame, const Eigen::Vector3d& air_velocity_global, double air_density,
                                     double speed_of_sound) {
  SectionKinematics k;
  const Eigen::Matrix3d& A = component.axes;
  const Eigen::Matrix3d R = aero::rotation_of(point.rotation);
  const Eigen::Matrix3d C = R * A;  // deformed section axes (pitch included)
  const Eigen::Vector3d span = C.col(0);
  const Eigen::Matrix3d B = Eigen::Quaterniond::FromTwoVectors(A.col(0), span).toRotationMatrix() * A;
  const Eigen::Matrix3d P = B.transpose() * C;  // rotation about x by the elastic pitch
  const double lead = component.lead >= 0 ? 1.0 : -1.0;
  k.elastic_pitch = lead * std::atan2(P(2, 1), P(1, 1));
  const double theta = acp.twist + k.elastic_pitch;
  // Chord direction toward the leading edge (pitched nose-up by theta from lead * B e_y).
  const Eigen::Vector3d chord_lead = std::cos(theta) * lead * B.col(1) + std::sin(theta) * B.col(2);
  const Eigen::Vector3d d = acp.ea_offset * chord_lead;
  const Eigen::Vector3d x = point.position + d;
  const Eigen::Vector3d v_rel = point.velocity + point.angular_velocity.cross(d);
  const Eigen::Vector3d v = frame.origin_velocity + frame.omega.cross(x) + v_rel;  // inertial velocity, F's axes
  const Eigen::Vector3d w = frame.orientation.transpose() * air_velocity_global - v;
  SectionInput& in = k.input;
  in.ut = -lead * w.dot(B.col(1));
  in.up = w.dot(B.col(2));
  in.ur = w.dot(B.col(0));
  in.theta = theta;
  in.theta_dot = lead * (frame.omega + point.angular_velocity).dot(span);
  in.chord = acp.chord;
  in.pitch_axis = 0.25 + acp.qc_offset / acp.chord;
  in.air_density = air_density;
  in.speed_of_sound = speed_of_sound;
  k.speed = std::hypot(in.ut, in.up);
  in.mach = k.speed / speed_of_sound;
  k.alpha = airloads::alpha_of(in);
  k.dynamic_pressure = 0.5 * air_density * k.speed * k.speed;
  k.position = x;
  k.axes = B;
  return k;
}

void add_air_velocity(SectionKinematics& k, const AeroComponent& component, const Eigen::Vector3d& air) {
  const Eigen::Matrix3d& B = k.axes;
  const double lead = component.lead >= 0 ? 1.0 : -1.0;
  SectionInput& in = k.input;
  in.ut -= lead * air.dot(B.col(1));
  in.up += air.dot(B.col(2));
  in.ur += air.dot(B.col(0));
  k.speed = std::hypot(in.ut, in.up);
  in.mach = k.speed / in.speed_of_sound;
  k.alpha = airloads::alpha_of(in);
  k.dynamic_pressure = 0.5 * in.air_density * k.speed * k.speed;
}

double section_rates(SectionKinematics& at, const SectionKinematics& minus, const SectionKinematics& plus, double h) {
  at.input.ut_dot = (plus.input.ut - minus.input.ut) / (2 * h);
  at.input.up_dot = (plus.input.up - minus.input.up) / (2 * h);
  at.input.theta_ddot = (plus.input.theta_dot - minus.input.theta_dot) / (2 * h);
  return airloads::wrap_pi(plus.alpha - minus.alpha) / (2 * h);
}

}  // namespace rk

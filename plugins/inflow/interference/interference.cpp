// Interference models answering the velocity (m/s, global frame) induced at points by a
// component: ground_effect (Cheeseman–Bennett image source), cylindrical_vortex_sheet (the wake
// of an equivalent rotor with infinitely many blades), body_source_sink (Rankine-type body from
// sources and sinks on the three body axes), horseshoe_vortex (bound vortex with two trailing
// legs, optional Vatistas core), rotor_to_rotor_simple (a source rotor's momentum induced velocity
// carried along its skewed wake cylinder).
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include <rotorkit/interference.hpp>
#include <rotorkit/numerics/momentum.hpp>
#include <rotorkit/plugin.hpp>

namespace {

using Eigen::Vector3d;
constexpr double pi = std::numbers::pi;

Vector3d vec3(const rk::Params& p, const std::string& name) {
  const auto& v = p.reals(name);
  return {v[0], v[1], v[2]};
}
Vector3d unit(const rk::Params& p, const std::string& name) {
  Vector3d v = vec3(p, name);
  if (v.norm() == 0.0) throw rk::Error("'" + name + "' must be a non-zero direction");
  return v.normalized();
}

// ---------------------------------------------------------------------------------------------
// Ground effect, Cheeseman & Bennett (ARC R&M 3021, 1955): the rotor is a point source of volume
// flux Q = pi R^2 v (v its out-of-ground-effect induced velocity, the flux it pushes through the
// disk); the ground z = ground_height is modelled by the image source mirrored below it, whose
// velocity is the ground's blockage. At the rotor centre, height z above the ground, the image
// gives an upwash v (R / 4z)^2, hence v_IGE / v_OGE = 1 - (R / 4z)^2.
class GroundEffect final : public rk::Interference {
 public:
  static rk::ParamList params() {
    return {
        rk::reals("rotor_center", "m", "rotor hub centre").size(3).def(std::vector<double>{0.0, 0.0, 1.0}),
        rk::real("radius", "m", "rotor radius").positive().def(1.0),
        rk::real("induced_velocity", "m/s", "out-of-ground-effect induced velocity through the disk (positive down)").def(5.0),
        rk::real("ground_height", "m", "height of the horizontal ground plane (z = ground_height, global z up)").def(0.0),
    };
  }
  GroundEffect(const rk::Params& p, const rk::BuildContext&) {
    Vector3d c = vec3(p, "rotor_center");
    const double g = p.real("ground_height"), R = p.real("radius");
    if (c.z() <= g) throw rk::Error("the rotor centre must be above the ground plane");
    image_ = {c.x(), c.y(), 2.0 * g - c.z()};
    strength_ = pi * R * R * p.real("induced_velocity") / (4.0 * pi);  // Q / (4 pi)
  }
  Vector3d velocity_at(const Vector3d& x) const override {
    const Vector3d d = x - image_;
    const double r2 = d.squaredNorm();
    if (r2 == 0.0) return Vector3d::Zero();
    return strength_ * d / (r2 * std::sqrt(r2));
  }

 private:
  Vector3d image_;
  double strength_;
};

// ---------------------------------------------------------------------------------------------
// Semi-infinite right cylindrical vortex sheet (radius R, tangential vorticity gamma per unit
// length, starting at the disk and extending to infinity along the wake direction e). Closed form
// of Branlard & Gaunaa (Wind Energy 18, 2015), with z the distance downstream of the disk along e
// and r the distance from the axis, k^2 = 4 r R / ((R + r)^2 + z^2), k0^2 = 4 r R / (R + r)^2:
//   u_z = gamma/2 [ (R - r + |R - r|) / (2 |R - r|) + z k / (2 pi sqrt(r R)) (K(k) + (R - r)/(R + r) Pi(k0^2, k)) ]
//   u_r = -gamma/(2 pi) sqrt(R / r) [ (2 - k^2)/k K(k) - 2/k E(k) ]
// positive u_z along e. On the axis u_z = gamma/2 (1 + z / sqrt(R^2 + z^2)). An equivalent rotor
// with momentum induced velocity v has gamma = 2 v (v at the disk, 2 v far downstream).
class CylindricalVortexSheet final : public rk::Interference {
 public:
  static rk::ParamList params() {
    return {
        rk::reals("center", "m", "centre of the disk where the sheet starts").size(3).def(std::vector<double>{0.0, 0.0, 0.0}),
        rk::reals("wake_direction", "1", "direction the wake runs from the disk (unit vector after normalisation)")
            .size(3)
            .def(std::vector<double>{0.0, 0.0, -1.0}),
        rk::real("radius", "m", "sheet (rotor) radius").positive().def(1.0),
        rk::real("strength", "m/s", "tangential vorticity per unit length gamma (2 v for a rotor of induced velocity v)").def(10.0),
    };
  }
  CylindricalVortexSheet(const rk::Params& p, const rk::BuildContext&)
      : c_(vec3(p, "center")), e_(unit(p, "wake_direction")), R_(p.real("radius")), g_(p.real("strength")) {}

  Vector3d velocity_at(const Vector3d& x) const override {
    const Vector3d d = x - c_;
    const double z = d.dot(e_);
    Vector3d radial = d - z * e_;
    double r = radial.norm();
    if (r < 1e-12 * R_) return 0.5 * g_ * (1.0 + z / std::hypot(R_, z)) * e_;
    radial /= r;
    if (std::abs(r - R_) < 1e-12 * R_) r = R_ * (1.0 - 1e-12);  // on the sheet: the inner side
    const double k2 = 4.0 * r * R_ / ((R_ + r) * (R_ + r) + z * z), k = std::sqrt(k2);
    const double k02 = 4.0 * r * R_ / ((R_ + r) * (R_ + r));
    const double K = std::comp_ellint_1(k), E = std::comp_ellint_2(k), P = std::comp_ellint_3(k, k02);
    const double step = R_ > r ? 1.0 : 0.0;
    const double uz = 0.5 * g_ * (step + z * k / (2.0 * pi * std::sqrt(r * R_)) * (K + (R_ - r) / (R_ + r) * P));
    const double ur = -g_ / (2.0 * pi) * std::sqrt(R_ / r) * ((2.0 - k2) / k * K - 2.0 / k * E);
    return uz * e_ + ur * radial;
  }

 private:
  Vector3d c_, e_;
  double R_, g_;
};

// ---------------------------------------------------------------------------------------------
// Body modelled by three source-sink pairs on its axes (Rankine-type): along each axis i a
// source of volume flux Q_i at centre - a_i e_i and a sink of the same flux at centre + a_i e_i.
// In a free stream U e_i a pair alone closes a Rankine ovoid; the model returns the singularities'
// velocity (the body's perturbation, without the free stream).
class BodySourceSink final : public rk::Interference {
 public:
  static rk::ParamList params() {
    return {
        rk::reals("center", "m", "body centre").size(3).def(std::vector<double>{0.0, 0.0, 0.0}),
        rk::reals("half_spacing", "m", "distance a_i of the source and the sink from the centre along x, y, z").size(3).non_negative().def(std::vector<double>{1.0, 0.3, 0.3}),
        rk::reals("strength", "m^3/s", "volume flux Q_i of each pair along x, y, z (source on the negative side)").size(3).def(std::vector<double>{2.0, 0.0, 0.0}),
    };
  }
  BodySourceSink(const rk::Params& p, const rk::BuildContext&) {
    const Vector3d c = vec3(p, "center"), a = vec3(p, "half_spacing"), q = vec3(p, "strength");
    for (int i = 0; i < 3; ++i) {
      if (q[i] == 0.0) continue;
      if (a[i] == 0.0) throw rk::Error("a source-sink pair with non-zero strength needs a non-zero half spacing");
      Vector3d e = Vector3d::Unit(i) * a[i];
      points_[n_] = c - e, q_[n_++] = q[i] / (4.0 * pi);
      points_[n_] = c + e, q_[n_++] = -q[i] / (4.0 * pi);
    }
  }
  Vector3d velocity_at(const Vector3d& x) const override {
    Vector3d u = Vector3d::Zero();
    for (int k = 0; k < n_; ++k) {
      const Vector3d d = x - points_[k];
      const double r2 = d.squaredNorm();
      if (r2 > 0.0) u += q_[k] * d / (r2 * std::sqrt(r2));
    }
    return u;
  }

 private:
  std::array<Vector3d, 6> points_;
  std::array<double, 6> q_{};
  int n_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Horseshoe vortex: bound segment A -> B of circulation Gamma and trailing legs from A and B to
// infinity along d (Katz & Plotkin, Low-Speed Aerodynamics, §10.4). Semi-infinite filament from P0
// along unit e: u = Gamma/(4 pi) (e x r)/|e x r|^2 (1 + e.r/|r|), r = x - P0; the leg at A carries
// -Gamma, the one at B +Gamma. The Vatistas n = 2 core replaces |e x r|^2 by sqrt(|e x r|^4 + rc^4).
class HorseshoeVortex final : public rk::Interference {
 public:
  static rk::ParamList params() {
    return {
        rk::reals("a", "m", "start of the bound vortex").size(3).def(std::vector<double>{0.0, -1.0, 0.0}),
        rk::reals("b", "m", "end of the bound vortex").size(3).def(std::vector<double>{0.0, 1.0, 0.0}),
        rk::reals("trailing_direction", "1", "direction of the trailing legs (the free stream)").size(3).def(std::vector<double>{1.0, 0.0, 0.0}),
        rk::real("circulation", "m^2/s", "circulation Gamma, positive by the right-hand rule about a -> b").def(1.0),
        rk::real("core_radius", "m", "Vatistas n = 2 core radius (0: singular filaments)").non_negative().def(0.05),
    };
  }
  HorseshoeVortex(const rk::Params& p, const rk::BuildContext&)
      : a_(vec3(p, "a")), b_(vec3(p, "b")), d_(unit(p, "trailing_direction")), g_(p.real("circulation")),
        rc2_(p.real("core_radius") * p.real("core_radius")) {
    if ((b_ - a_).norm() == 0.0) throw rk::Error("the bound vortex needs two different end points a and b");
  }
  Vector3d velocity_at(const Vector3d& x) const override {
    return bound(x) + leg(x, b_, g_) + leg(x, a_, -g_);
  }

 private:
  // |r1 x r2|^2 = h^2 l^2 regularised by the core: sqrt(|r1 x r2|^4 + (rc^2 l^2)^2), cut-off h ~ 1e-12 l.
  static double regular(double c2, double l2, double rc2) {
    const double k = rc2 * l2;
    return std::sqrt(c2 * c2 + k * k) + 1e-24 * l2 * l2;
  }
  Vector3d bound(const Vector3d& x) const {
    const Vector3d r0 = b_ - a_, r1 = x - a_, r2 = x - b_, c = r1.cross(r2);
    const double n1 = r1.norm(), n2 = r2.norm(), l2 = r0.squaredNorm();
    if (n1 == 0.0 || n2 == 0.0) return Vector3d::Zero();
    return g_ / (4 * pi) * c * (r0.dot(r1) / n1 - r0.dot(r2) / n2) / regular(c.squaredNorm(), l2, rc2_);
  }
  Vector3d leg(const Vector3d& x, const Vector3d& p0, double g) const {
    const Vector3d r = x - p0, c = d_.cross(r);
    const double n = r.norm();
    if (n == 0.0) return Vector3d::Zero();
    // |e x r|^2 = h^2 (e a unit vector); the cut-off is 1e-12 of the bound length, as for segments.
    const double h2 = c.squaredNorm();
    return g / (4 * pi) * c * (1.0 + d_.dot(r) / n) / (std::sqrt(h2 * h2 + rc2_ * rc2_) + 1e-24 * (b_ - a_).squaredNorm());
  }
  Vector3d a_, b_, d_;
  double g_, rc2_;
};

// ---------------------------------------------------------------------------------------------
// Simple rotor-to-rotor interference, as comprehensive codes apply it to another rotor, a tail or
// a wing: the source rotor's mean momentum induced velocity v0 (Glauert, from CT, or given),
// carried by a straight skewed wake cylinder. The wake leaves the disk along the transport
// velocity at the disk, d = (V_air - v0 n) / |.|, V_air = -flight_velocity the air seen by the
// rotor, n the shaft axis toward the thrust; the skew angle is chi = atan(mu / lambda) of
// momentum theory. A point p (relative to the hub) lies at the wake distance s = (p.n)/(d.n)
// along d from the disk plane and at q = p - s d in it; inside the cylinder (s >= 0, |q| < R)
//   u = -K [ w(s) n + w'(s) / (2 |d.n|) q ],   w(s) = v0 (1 + s / sqrt(R^2 + s^2)),
// the axial law of the uniformly loaded semi-infinite actuator-disk cylinder (v0 at the disk, 2 v0
// far downstream), K the interference factor. The second term is the inflow toward the axis
// (the contracting stream tube) that makes the field divergence free inside; outside the
// cylinder and upstream of the disk the velocity is zero.
class RotorToRotorSimple final : public rk::Interference {
 public:
  static rk::ParamList params() {
    return {
        rk::reals("hub", "m", "hub centre of the source rotor").size(3).def(std::vector<double>{0.0, 0.0, 0.0}),
        rk::reals("shaft_axis", "1", "shaft axis of the source rotor, toward its thrust (normalised)").size(3).def(std::vector<double>{0.0, 0.0, 1.0}),
        rk::real("radius", "m", "source rotor radius").positive().def(1.0),
        rk::real("tip_speed", "m/s", "source rotor tip speed Omega R (scales CT and mu)").positive().def(200.0),
        rk::real("thrust_coefficient", "1", "source rotor CT = T / (rho pi R^2 (Omega R)^2), for the Glauert momentum inflow").min(0.0).max(0.1).def(0.006),
        rk::real("induced_velocity", "m/s", "mean induced velocity at the disk; 0 takes Glauert's value from thrust_coefficient").min(0.0).def(0.0),
        rk::reals("flight_velocity", "m/s", "velocity of the source rotor through the air (global frame)").size(3).def(std::vector<double>{0.0, 0.0, 0.0}),
        rk::real("interference_factor", "1", "factor K on the interference velocity (1: momentum theory)").min(0.0).max(10.0).def(1.0),
    };
  }
  RotorToRotorSimple(const rk::Params& p, const rk::BuildContext&)
      : hub_(vec3(p, "hub")), n_(unit(p, "shaft_axis")), R_(p.real("radius")), K_(p.real("interference_factor")) {
    const Vector3d air = -vec3(p, "flight_velocity");
    const double vt = p.real("tip_speed");
    v0_ = p.real("induced_velocity");
    if (v0_ == 0.0) {
      const double mu = (air - air.dot(n_) * n_).norm() / vt, mu_z = -air.dot(n_) / vt;
      v0_ = vt * rk::momentum::glauert_induced_inflow(p.real("thrust_coefficient"), mu, mu_z);
    }
    const Vector3d t = air - v0_ * n_;
    if (!(t.dot(n_) < -1e-9 * (t.norm() + vt)))
      throw rk::Error("the source rotor's wake does not leave the disk downward (net flow up through it, or edgewise with no inflow): rotor_to_rotor_simple needs a wake below the disk");
    d_ = t.normalized();
    dn_ = -d_.dot(n_);
  }
  Vector3d velocity_at(const Vector3d& x) const override {
    const Vector3d p = x - hub_;
    const double s = -p.dot(n_) / dn_;  // distance along the wake from the disk plane
    if (s < 0.0) return Vector3d::Zero();
    const Vector3d q = p - s * d_;
    if (q.squaredNorm() >= R_ * R_) return Vector3d::Zero();
    const double h = std::hypot(R_, s), w = v0_ * (1.0 + s / h), dw = v0_ * R_ * R_ / (h * h * h);
    return -K_ * (w * n_ + dw / (2.0 * dn_) * q);
  }
 private:
  Vector3d hub_, n_, d_;
  double R_, K_, v0_ = 0.0, dn_ = 1.0;
};

}  // namespace

ROTORKIT_PLUGIN("interference", "1.0.0") {
  registry.add<rk::Interference, GroundEffect>(
      {"ground_effect", "ground blockage by the Cheeseman-Bennett image source of a rotor", GroundEffect::params()});
  registry.add<rk::Interference, CylindricalVortexSheet>(
      {"cylindrical_vortex_sheet", "semi-infinite cylindrical vortex sheet: wake of a rotor with infinitely many blades",
       CylindricalVortexSheet::params()});
  registry.add<rk::Interference, BodySourceSink>(
      {"body_source_sink", "body modelled by source-sink pairs on its three axes (Rankine-type)", BodySourceSink::params()});
  registry.add<rk::Interference, HorseshoeVortex>(
      {"horseshoe_vortex", "bound vortex with two semi-infinite trailing legs, optional Vatistas core",
       HorseshoeVortex::params()});
  registry.add<rk::Interference, RotorToRotorSimple>(
      {"rotor_to_rotor_simple", "a source rotor's momentum induced velocity carried along its skewed wake cylinder",
       RotorToRotorSimple::params()});
}

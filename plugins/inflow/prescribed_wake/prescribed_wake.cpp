// Prescribed vortex wake inflow: uniform bound circulation from CT, tip and root vortices as
// straight segments along a prescribed geometry (Landgrebe's contracting hover wake, the
// undistorted skewed helix convected by the momentum transport velocity, or Beddoes' generalised
// wake with its semi-empirical axial distortion in forward flight), induced velocity by
// Biot–Savart with the Vatistas core. Lengths in R, velocities in Omega R (see wake_geometry.hpp).
#include <cmath>
#include <numbers>

#include <rotorkit/numerics/biot_savart.hpp>
#include <rotorkit/inflow.hpp>
#include <rotorkit/numerics/momentum.hpp>
#include <rotorkit/plugin.hpp>

#include "../common/wake_geometry.hpp"
#include "beddoes_wake.hpp"

namespace {

constexpr double pi = std::numbers::pi;

class PrescribedWake final : public rk::Inflow {
 public:
  static rk::ParamList params() {
    return {
        rk::integer("blades", "1", "number of blades").min(1).max(64).def(2L),
        rk::text("geometry",
                 "tip vortex geometry: landgrebe (hover, contracting), rigid_helix (undistorted, skewed in forward flight) or "
                 "beddoes (forward flight, axial distortion from Beddoes' assumed inflow)")
            .one_of({"landgrebe", "rigid_helix", "beddoes"})
            .def(std::string("rigid_helix")),
        rk::real("turns", "1", "wake length in rotor revolutions").min(1.0).max(200.0).def(30.0),
        rk::integer("steps_per_rev", "1", "straight segments per revolution of each trailed vortex").min(8).max(720).def(36L),
        rk::real("core_radius", "1", "Vatistas n = 2 core radius of the trailed and bound vortices, over R").positive().def(0.05),
        rk::real("root_cutout", "1", "radius of the blade root (start of the bound vortex and of the root vortex), over R").min(0.0).below(0.9).def(0.15),
        rk::real("solidity", "1", "rotor solidity sigma (Landgrebe's k1)").positive().def(0.1),
        rk::real("twist_deg", "deg", "linear blade twist, negative nose down toward the tip (Landgrebe's k1, k2)").min(-30.0).max(10.0).def(0.0),
        rk::real("beddoes_e", "1", "Beddoes' distortion E = beddoes_e times the wake skew angle chi (rad); Beddoes 1, Leishman 1/2")
            .min(0.0)
            .max(2.0)
            .def(0.5),
        rk::real("beddoes_far_factor", "1",
                 "Beddoes' inflow behind the disk over lambda0 (2: the far-wake momentum value; 1 with beddoes_e = 0 gives the rigid helix)")
            .min(1.0)
            .max(2.0)
            .def(2.0),
    };
  }

  PrescribedWake(const rk::Params& p, const rk::BuildContext&)
      : blades_(static_cast<int>(p.integer("blades"))), landgrebe_(p.text("geometry") == "landgrebe"),
        beddoes_(p.text("geometry") == "beddoes"), beddoes_e_(p.real("beddoes_e")), beddoes_far_(p.real("beddoes_far_factor")),
        turns_(p.real("turns")), steps_(static_cast<int>(p.integer("steps_per_rev"))), core_(p.real("core_radius")),
        root_(p.real("root_cutout")), solidity_(p.real("solidity")), twist_(p.real("twist_deg")) {}

  // Filaments of the whole rotor with blade 0 at azimuth psi (nondimensional).
  rk::biot_savart::Segments wake(const rk::RotorCondition& c, const rk::RotorLoads& l, double psi) const {
    if (landgrebe_ && c.mu > 0.01)
      throw rk::Error("the landgrebe wake geometry is a hover wake (mu <= 0.01); use geometry = \"rigid_helix\" in forward flight");
    // Momentum transport velocity: Glauert over the loaded annulus (the bound circulation carries
    // CT on root_cutout < r < 1), so that many blades give the annulus its momentum inflow.
    const double li = rk::momentum::glauert_induced_inflow(l.ct / (1.0 - root_ * root_), c.mu, c.mu_z), lam = c.mu_z + li;
    const double gamma = 2.0 * pi * l.ct / (blades_ * (1.0 - root_ * root_));  // Gamma / (Omega R^2)
    const rk::wake::Landgrebe lg{l.ct, solidity_, twist_, blades_};
    const rk::wake::RigidHelix helix{c.mu, lam};
    const rk::wake::Beddoes bed{c.mu, c.mu_z, li, rk::wake::Beddoes::distortion(beddoes_e_, c.mu, lam), beddoes_far_};
    const int n = static_cast<int>(std::ceil(turns_ * steps_));
    const double d = 2.0 * pi / steps_;
    rk::biot_savart::Segments s;
    s.reserve(static_cast<std::size_t>(blades_) * (2 * n + 1));
    for (int q = 0; q < blades_; ++q) {
      const double pb = psi + 2.0 * pi * q / blades_;
      auto tip = [&](double a) { return landgrebe_ ? lg.tip(pb, a) : beddoes_ ? bed.point(1.0, pb, a) : helix.point(1.0, pb, a); };
      auto root = [&](double a) { return beddoes_ ? bed.point(root_, pb, a) : helix.point(root_, pb, a); };
      s.add(root(0.0), tip(0.0), gamma, core_);  // bound: root -> tip
      for (int k = 0; k < n; ++k) {
        s.add(tip(k * d), tip((k + 1) * d), gamma, core_);     // tip vortex, away from the blade
        s.add(root((k + 1) * d), root(k * d), gamma, core_);  // root vortex, toward it
      }
    }
    return s;
  }

  double inflow_ratio(const rk::RotorCondition& c, const rk::RotorLoads& l, std::span<const double>, double r,
                      double psi) const override {
    if (l.ct == 0.0) return 0.0;
    const auto s = wake(c, l, psi);
    const Eigen::Vector3d p(r * std::cos(psi), r * std::sin(psi), 0.0);
    return -rk::biot_savart::velocity(s, p, true).z();
  }

  // Defaults (rigid helix, two blades, 30 turns): the annulus inflow is within 1% of momentum
  // theory and the root cutout leaves the disk average 2-3% below sqrt(CT/2) (README).
  double hover_momentum_tolerance() const override { return 0.05; }

 private:
  int blades_;
  bool landgrebe_, beddoes_;
  double beddoes_e_, beddoes_far_;
  double turns_;
  int steps_;
  double core_, root_, solidity_, twist_;
};

}  // namespace

ROTORKIT_PLUGIN("prescribed_wake", "1.0.0") {
  registry.add<rk::Inflow, PrescribedWake>(
      {"prescribed_wake", "prescribed vortex wake (Landgrebe hover, rigid skewed helix or Beddoes distorted wake), Biot-Savart inflow",
       PrescribedWake::params()});
}

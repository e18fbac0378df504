// Uniform momentum inflow: actuator-disk (Glauert) induced inflow for hover, climb, descent and
// forward flight, with an optional static linear variation over the disk (Drees, or the
// Pitt–Peters static gains).
#include <atomic>
#include <cmath>
#include <numbers>

#include <rotorkit/inflow.hpp>
#include <rotorkit/numerics/momentum.hpp>
#include <rotorkit/plugin.hpp>

namespace {

class UniformMomentum final : public rk::Inflow {
 public:
  static rk::ParamList params() {
    return {
        rk::text("variation", "linear variation of inflow over the disk: none (uniform), drees, or pitt_peters (static gains)")
            .one_of({"none", "drees", "pitt_peters"})
            .def(std::string("none")),
        rk::real("kappa", "1", "empirical induced-power factor multiplying the ideal induced inflow").min(1.0).max(3.0).def(1.0),
    };
  }

  UniformMomentum(const rk::Params& p, const rk::BuildContext&) : variation_(p.text("variation")), kappa_(p.real("kappa")) {}

  double inflow_ratio(const rk::RotorCondition& c, const rk::RotorLoads& l, std::span<const double>, double r,
                      double psi) const override {
    const Disk& d = disk(c, l);
    return d.li * (1.0 + d.kx * r * std::cos(psi) + d.ky * r * std::sin(psi));
  }

 private:
  // The mean induced inflow and its first-harmonic gradients for one flight condition and thrust.
  struct Disk {
    unsigned long model = 0;  // the instance's id (an address could be reused by a later model)
    double ct = 0.0, mu = 0.0, mu_z = 0.0;
    double li = 0.0, kx = 0.0, ky = 0.0;
  };
  // A coupled rotor asks for the inflow at every ACP with the same loads: the last disk solved on
  // this thread is kept (a memo of a pure function, so results do not depend on call order).
  const Disk& disk(const rk::RotorCondition& c, const rk::RotorLoads& l) const {
    thread_local Disk last;
    if (last.model == id_ && last.ct == l.ct && last.mu == c.mu && last.mu_z == c.mu_z) return last;
    Disk d;
    d.model = id_, d.ct = l.ct, d.mu = c.mu, d.mu_z = c.mu_z;
    d.li = kappa_ * rk::momentum::glauert_induced_inflow(l.ct, c.mu, c.mu_z);
    if (variation_ != "none") {
      const double chi = rk::momentum::wake_skew(c.mu, c.mu_z + d.li);
      if (variation_ == "drees") {
        // Drees (1949): kx = 4/3 (1 - cos chi - 1.8 mu^2) / sin chi, ky = -2 mu; 1 - cos chi over
        // sin chi written as tan(chi/2), which stays finite in hover.
        d.kx = (4.0 / 3.0) * (std::tan(0.5 * chi) - (c.mu == 0.0 ? 0.0 : 1.8 * c.mu * c.mu / std::sin(chi)));
        d.ky = -2.0 * c.mu;
      } else {
        d.kx = 15.0 * std::numbers::pi / 32.0 * std::tan(0.5 * chi);  // Pitt & Peters (1981)
      }
    }
    last = d;
    return last;
  }

 private:
  std::string variation_;
  double kappa_;
  const unsigned long id_ = next_id();
  static unsigned long next_id() {
    static std::atomic<unsigned long> n{0};
    return ++n;
  }
};

}  // namespace

ROTORKIT_PLUGIN("uniform_momentum", "1.0.0") {
  registry.add<rk::Inflow, UniformMomentum>(
      {"uniform_momentum", "actuator-disk momentum inflow (Glauert), optional Drees or Pitt-Peters linear variation",
       UniformMomentum::params()});
}

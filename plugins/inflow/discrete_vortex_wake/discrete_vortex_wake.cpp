// Discrete vortex wake interference: the velocity induced at points by a set of straight vortex
// filaments (a prescribed or free wake's segments, or any lattice), by the Biot–Savart law with
// an optional Vatistas n = 2 core.
#include <rotorkit/numerics/biot_savart.hpp>
#include <rotorkit/interference.hpp>
#include <rotorkit/plugin.hpp>

namespace {

class DiscreteVortexWake final : public rk::Interference {
 public:
  static rk::ParamList params() {
    return {
        rk::matrix("segments", "m, m^2/s",
                   "filaments, one row each: [ax, ay, az, bx, by, bz, circulation, core_radius] (circulation positive "
                   "by the right-hand rule about a -> b)")
            .def(rk::RealMatrix{{0, 0, 0, 1, 0, 0, 1, 0.05}, {1, 0, 0, 1, 1, 0, 1, 0.05}, {1, 1, 0, 0, 1, 0, 1, 0.05},
                                {0, 1, 0, 0, 0, 0, 1, 0.05}}),
        rk::text("core", "vortex core model: vatistas (n = 2), scully (Vatistas n = 1), radius per filament; or none (singular line vortices)")
            .one_of({"vatistas", "scully", "none"})
            .def(std::string("vatistas")),
    };
  }

  DiscreteVortexWake(const rk::Params& p, const rk::BuildContext&) : core_(p.text("core") != "none") {
    if (p.text("core") == "scully") segments_.law = rk::biot_savart::CoreLaw::scully;
    const auto& rows = p.matrix("segments");
    if (rows.empty()) throw rk::Error("discrete_vortex_wake needs at least one segment");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      if (r.size() != 8)
        throw rk::Error("each row of 'segments' needs 8 numbers [ax, ay, az, bx, by, bz, circulation, core_radius], row " +
                        std::to_string(i + 1) + " has " + std::to_string(r.size()));
      if (r[7] < 0.0) throw rk::Error("the core radius of segment " + std::to_string(i + 1) + " is negative");
      segments_.add({r[0], r[1], r[2]}, {r[3], r[4], r[5]}, r[6], r[7]);
    }
  }

  Eigen::Vector3d velocity_at(const Eigen::Vector3d& point) const override {
    return rk::biot_savart::velocity(segments_, point, core_);
  }

 private:
  rk::biot_savart::Segments segments_;
  bool core_;
};

}  // namespace

ROTORKIT_PLUGIN("discrete_vortex_wake", "1.0.0") {
  registry.add<rk::Interference, DiscreteVortexWake>(
      {"discrete_vortex_wake", "velocity induced by straight vortex filaments (Biot-Savart, Vatistas core)",
       DiscreteVortexWake::params()});
}

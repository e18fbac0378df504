// Pitt–Peters three-state dynamic inflow (Pitt & Peters, Vertica 5, 1981) with the Peters–HaQuang
// (1988) mass-flow parameters: states lambda = (lambda_0, lambda_s, lambda_c), inflow
// lambda_0 + r (lambda_s sin psi + lambda_c cos psi), equations in rotor time psi = Omega t
//
//   M lambda' + V L(chi)^{-1} lambda = F,   F = (CT, cl, -cm),
//   M = diag(128/(75 pi), 16/(45 pi), 16/(45 pi)),  V = diag(V_T, V_m, V_m),
//   L = [[1/2, 0, -a], [0, b, 0], [a, 0, c]],  a = 15 pi/64 tan(chi/2), b = 4/(1+cos chi),
//       c = 4 cos chi/(1 + cos chi),
//   V_T = sqrt(mu^2 + lambda^2), V_m = (mu^2 + lambda (lambda + lambda_0)) / V_T,
//   lambda = mu_z + lambda_0, chi = atan(mu / lambda).
// (Pitt & Peters write the moment rows with the opposite sign, M22 = M33 = -16/(45 pi), and
// forcing (CT, CL, CM) in their roll/pitch convention; negating those rows gives this form.)
#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include <rotorkit/inflow.hpp>
#include <rotorkit/numerics/momentum.hpp>
#include <rotorkit/plugin.hpp>

#include "../common/mass_flow.hpp"

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;

struct Operator {
  Mat3 A;   // V L^{-1}
  Mat3 dA;  // d(V L^{-1}) / d lambda_0
};

// V L^{-1} and its derivative with respect to lambda_0 (through V_T, V_m and chi).
Operator flow_operator(const rk::RotorCondition& c, double l0) {
  const rk::inflow::MassFlow f = rk::inflow::mass_flow(c.mu, c.mu_z, l0);
  const double vt = f.vt, vm = f.vm, dvt = f.dvt, dvm = f.dvm, chi = f.chi, dchi = f.dchi;
  const double t = std::tan(0.5 * chi), cc = std::cos(chi), s = std::sin(chi);
  const double a = 15.0 * pi / 64.0 * t, b = 4.0 / (1.0 + cc), cz = 4.0 * cc / (1.0 + cc);
  const double da = 15.0 * pi / 128.0 * (1.0 + t * t), db = 4.0 * s / ((1.0 + cc) * (1.0 + cc)), dc = -db;
  Mat3 L, dL;
  L << 0.5, 0, -a, 0, b, 0, a, 0, cz;
  dL << 0, 0, -da, 0, db, 0, da, 0, dc;
  dL *= dchi;
  const Mat3 Li = L.inverse();
  const Mat3 dLi = -Li * dL * Li;
  const Vec3 v(vt, vm, vm), dv(dvt, dvm, dvm);
  return {v.asDiagonal() * Li, dv.asDiagonal() * Li + v.asDiagonal() * dLi};
}

const Vec3 mass(128.0 / (75.0 * pi), 16.0 / (45.0 * pi), 16.0 / (45.0 * pi));

class PittPeters final : public rk::Inflow {
 public:
  static rk::ParamList params() { return {}; }
  PittPeters(const rk::Params&, const rk::BuildContext&) {}

  int state_count() const override { return 3; }

  static Vec3 forcing(const rk::RotorLoads& l) { return {l.ct, l.cl, -l.cm}; }

  void initialize(const rk::RotorCondition& c, const rk::RotorLoads& l, std::span<double> x) const override {
    // Steady states solve V L^{-1} lambda = F. Given lambda_0 the rest is linear, so only the
    // scalar h(lambda_0) = lambda_0 - [L V^{-1} F]_0 is iterated (Newton, derivative by central
    // differences), from the Glauert root, which is exact when cm = 0.
    const Vec3 f = forcing(l);
    auto solve_at = [&](double l0) { return Vec3(flow_operator(c, l0).A.partialPivLu().solve(f)); };
    double l0 = rk::momentum::glauert_induced_inflow(l.ct, c.mu, c.mu_z);
    for (int it = 0; it < 60 && l.cm != 0.0; ++it) {
      const double h = l0 - solve_at(l0)[0];
      const double d = 1e-7 * std::max(std::abs(l0), 1e-6);
      const double dh = 1.0 - (solve_at(l0 + d)[0] - solve_at(l0 - d)[0]) / (2 * d);
      const double step = h / dh;
      l0 -= step;
      if (std::abs(step) <= 1e-15 * std::max(std::abs(l0), 1e-12)) break;
    }
    if (!std::isfinite(l0)) throw rk::SolverError("the Pitt-Peters steady inflow did not converge");
    Vec3 s = Vec3::Zero();
    if (l.ct != 0.0 || l.cl != 0.0 || l.cm != 0.0) s = solve_at(l0), s[0] = l0;
    for (int i = 0; i < 3; ++i) x[i] = s[i];
  }

  void derivatives(const rk::RotorCondition& c, const rk::RotorLoads& l, std::span<const double> x,
                   std::span<double> xd) const override {
    const Vec3 s(x[0], x[1], x[2]);
    const Vec3 r = c.omega * (forcing(l) - flow_operator(c, s[0]).A * s).cwiseQuotient(mass);
    for (int i = 0; i < 3; ++i) xd[i] = r[i];
  }

  bool state_jacobian(const rk::RotorCondition& c, const rk::RotorLoads&, std::span<const double> x,
                      Eigen::Ref<Eigen::MatrixXd> J) const override {
    const Vec3 s(x[0], x[1], x[2]);
    const Operator op = flow_operator(c, s[0]);
    Mat3 d = op.A;
    d.col(0) += op.dA * s;
    J = -c.omega * (mass.cwiseInverse().asDiagonal() * d);
    return true;
  }

  double inflow_ratio(const rk::RotorCondition&, const rk::RotorLoads&, std::span<const double> x, double r,
                      double psi) const override {
    if (x.size() < 3) throw rk::Error("pitt_peters needs its 3 states (initialize them first)");
    return x[0] + r * (x[1] * std::sin(psi) + x[2] * std::cos(psi));
  }
};

}  // namespace

ROTORKIT_PLUGIN("pitt_peters", "1.0.0") {
  registry.add<rk::Inflow, PittPeters>(
      {"pitt_peters", "Pitt-Peters three-state dynamic inflow with Peters-HaQuang mass-flow parameters",
       PittPeters::params()});
}

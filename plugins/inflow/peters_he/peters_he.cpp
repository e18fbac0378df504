// Peters–He finite-state generalised dynamic wake with a user-chosen number of harmonics M_h
// and highest radial power Q (equations in peters_he_model.hpp and README.md). The rotor loads
// are turned into the pressure forcing tau: from the blade sections' loads projected on the
// shape functions when the coupled rotor gives them, otherwise from (CT, cl, cm) through an
// assumed disk loading: uniform pressure for the thrust and a pressure linear in r for the
// moments ("uniform"), or only the lowest pressure shape of harmonics 0 and 1 ("lowest_modes",
// the Pitt–Peters loading).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <rotorkit/inflow.hpp>
#include <rotorkit/numerics/momentum.hpp>
#include <rotorkit/plugin.hpp>

#include "../common/mass_flow.hpp"
#include "peters_he_model.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using rk::peters_he::Basis;

class PetersHe final : public rk::Inflow {
 public:
  static rk::ParamList params() {
    return {
        rk::integer("harmonics", "1", "highest azimuthal harmonic M_h of the inflow expansion").min(0).max(12).def(4L),
        rk::integer("max_power", "1", "highest power Q of r in the radial shape functions (at least harmonics)")
            .min(0)
            .max(24)
            .def(4L),
        rk::text("loading", "disk loading assumed when only CT, cl, cm are given (a coupled rotor gives its section loads, "
                            "which replace it): uniform pressure (moments linear in r), or only the lowest pressure shapes of harmonics 0 and 1")
            .one_of({"uniform", "lowest_modes"})
            .def(std::string("uniform")),
    };
  }

  PetersHe(const rk::Params& p, const rk::BuildContext&)
      : basis_(static_cast<int>(p.integer("harmonics")), static_cast<int>(p.integer("max_power"))),
        uniform_(p.text("loading") == "uniform") {
    if (basis_.max_power() < basis_.harmonics())
      throw rk::Error("peters_he needs max_power >= harmonics, so that every harmonic has a radial shape function");
    const int n = basis_.size();
    mass_.resize(n), per_load_.setZero(n, 3);
    for (int k = 0; k < n; ++k) {
      const auto& md = basis_.modes()[k];
      mass_[k] = basis_.apparent_mass(k);
      // tau per unit CT, cl, cm: dP = CT + 4 cl r sin(psi) - 4 cm r cos(psi).
      const bool keep = uniform_ || (md.m == 0 && md.n == 1) || (md.m == 1 && md.n == 2);
      if (!keep) continue;
      if (md.m == 0) per_load_(k, 0) = basis_.moment(k, 1);
      if (md.m == 1 && md.sine) per_load_(k, 1) = 4.0 * basis_.moment(k, 2);
      if (md.m == 1 && !md.sine) per_load_(k, 2) = -4.0 * basis_.moment(k, 2);
    }
    hover_tolerance_ = hover_error();
  }

  int state_count() const override { return basis_.size(); }

  bool uses_section_loads() const override { return true; }

  // tau from the blade sections when the rotor gives them: each section's thrust share c_q at
  // (r_q, psi_q) is a point load in dP, so tau_n^0 = 1/2 sum c_q phi_n^0(r_q) and
  // tau_n^mc,s = sum c_q phi_n^m(r_q) {cos, sin}(m psi_q) (Peters & He 1991, eq. 7 with the
  // blades' lift as the pressure jump); otherwise from CT, cl, cm through the assumed loading.
  VectorXd forcing(const rk::RotorLoads& l) const {
    if (l.sections.empty()) return per_load_ * Eigen::Vector3d(l.ct, l.cl, l.cm);
    VectorXd tau = VectorXd::Zero(basis_.size());
    std::vector<double> cosm(static_cast<std::size_t>(basis_.harmonics()) + 1), sinm(cosm.size());
    for (const auto& q : l.sections) {
      for (std::size_t m = 0; m < cosm.size(); ++m) cosm[m] = std::cos(static_cast<double>(m) * q.psi), sinm[m] = std::sin(static_cast<double>(m) * q.psi);
      for (int k = 0; k < basis_.size(); ++k) {
        const auto& md = basis_.modes()[k];
        const auto m = static_cast<std::size_t>(md.m);
        const double w = md.m == 0 ? 0.5 : md.sine ? sinm[m] : cosm[m];
        tau[k] += q.ct * w * basis_.phi(k, q.r);
      }
    }
    return tau;
  }

  // alpha = L V^{-1} tau / 2: the steady states for a given lambda_m.
  VectorXd steady_at(const rk::RotorCondition& c, const VectorXd& tau, double lm) const {
    const rk::inflow::MassFlow f = rk::inflow::mass_flow(c.mu, c.mu_z, lm);
    MatrixXd L, dL;
    basis_.l_matrix(std::tan(0.5 * f.chi), L, dL);
    VectorXd v = tau / 2;
    for (int k = 0; k < basis_.size(); ++k) v[k] /= basis_.modes()[k].m == 0 ? f.vt : f.vm;
    return L * v;
  }

  void initialize(const rk::RotorCondition& c, const rk::RotorLoads& l, std::span<double> x) const override {
    const VectorXd tau = forcing(l);
    const int n = basis_.size();
    if (tau.cwiseAbs().maxCoeff() == 0.0) {
      std::fill(x.begin(), x.end(), 0.0);
      return;
    }
    // lambda_m = sqrt(3) alpha_1^0 is the only nonlinearity: Newton on
    // h(lambda_m) = lambda_m - sqrt(3) alpha_1^0(lambda_m), derivative by central differences,
    // from Glauert's root.
    const double s3 = std::sqrt(3.0);
    auto h = [&](double lm) { return lm - s3 * steady_at(c, tau, lm)[basis_.lowest()]; };
    double lm = rk::momentum::glauert_induced_inflow(std::max(l.ct, 1e-6), c.mu, c.mu_z);
    for (int it = 0; it < 100; ++it) {
      const double d = 1e-7 * std::max(std::abs(lm), 1e-6);
      const double dh = (h(lm + d) - h(lm - d)) / (2 * d);
      const double step = h(lm) / dh;
      lm -= step;
      if (!std::isfinite(lm)) break;
      if (std::abs(step) <= 1e-15 * std::max(std::abs(lm), 1e-12)) break;
    }
    const VectorXd a = steady_at(c, tau, lm);
    if (!std::isfinite(lm) || !a.allFinite())
      throw rk::SolverError("the Peters-He steady inflow did not converge (no momentum inflow for these loads)");
    for (int k = 0; k < n; ++k) x[k] = a[k];
  }

  void derivatives(const rk::RotorCondition& c, const rk::RotorLoads& l, std::span<const double> x,
                   std::span<double> xd) const override {
    const int n = basis_.size();
    const Eigen::Map<const VectorXd> a(x.data(), n);
    const rk::inflow::MassFlow f = rk::inflow::mass_flow(c.mu, c.mu_z, std::sqrt(3.0) * a[basis_.lowest()]);
    MatrixXd L, dL;
    basis_.l_matrix(std::tan(0.5 * f.chi), L, dL);
    const VectorXd y = L.partialPivLu().solve(a);
    const VectorXd tau = forcing(l);
    for (int k = 0; k < n; ++k) {
      const double v = basis_.modes()[k].m == 0 ? f.vt : f.vm;
      xd[k] = c.omega * (0.5 * tau[k] - v * y[k]) / mass_[k];
    }
  }

  bool state_jacobian(const rk::RotorCondition& c, const rk::RotorLoads&, std::span<const double> x,
                      Eigen::Ref<MatrixXd> J) const override {
    // d/d alpha of V L^{-1} alpha = V L^{-1} + sqrt(3) (dV y - V L^{-1} dL/dlambda_m y) e_(0,1)^T,
    // y = L^{-1} alpha, dL/dlambda_m = dL/dX (1 + X^2)/2 dchi/dlambda_m.
    const int n = basis_.size();
    const Eigen::Map<const VectorXd> a(x.data(), n);
    const rk::inflow::MassFlow f = rk::inflow::mass_flow(c.mu, c.mu_z, std::sqrt(3.0) * a[basis_.lowest()]);
    const double X = std::tan(0.5 * f.chi);
    MatrixXd L, dL;
    basis_.l_matrix(X, L, dL);
    dL *= 0.5 * (1.0 + X * X) * f.dchi;
    const Eigen::PartialPivLU<MatrixXd> lu(L);
    const MatrixXd Li = lu.inverse();
    const VectorXd y = lu.solve(a);
    VectorXd v(n), dv(n);
    for (int k = 0; k < n; ++k) {
      const bool zero = basis_.modes()[k].m == 0;
      v[k] = zero ? f.vt : f.vm, dv[k] = zero ? f.dvt : f.dvm;
    }
    MatrixXd A = v.asDiagonal() * Li;
    A.col(basis_.lowest()) += std::sqrt(3.0) * (dv.cwiseProduct(y) - v.asDiagonal() * (Li * (dL * y)));
    J = -c.omega * (mass_.cwiseInverse().asDiagonal() * A);
    return true;
  }

  double hover_momentum_tolerance() const override { return hover_tolerance_; }

  double inflow_ratio(const rk::RotorCondition&, const rk::RotorLoads&, std::span<const double> x, double r,
                      double psi) const override {
    if (static_cast<int>(x.size()) < basis_.size())
      throw rk::Error("peters_he needs its " + std::to_string(basis_.size()) + " states (initialize them first)");
    return basis_.inflow(x.data(), r, psi);
  }

 private:
  // Relative error of the hover disk-average inflow against momentum theory sqrt(CT/2) for these
  // loads (independent of CT: the states scale as sqrt(CT)), the truncation error of the radial
  // expansion; declared (with a 10% margin) as this model's momentum tolerance.
  double hover_error() const {
    rk::RotorCondition hover;
    rk::RotorLoads l{0.005, 0.0, 0.0};
    VectorXd a(basis_.size());
    initialize(hover, l, {a.data(), static_cast<std::size_t>(a.size())});
    double avg = 0.0;
    for (int k = 0; k < basis_.size(); ++k)
      if (basis_.modes()[k].m == 0) avg += 2.0 * basis_.moment(k, 1) * a[k];
    return std::max(1.1 * std::abs(avg / std::sqrt(l.ct / 2.0) - 1.0), 1e-9);
  }

  Basis basis_;
  bool uniform_;
  VectorXd mass_;
  MatrixXd per_load_;
  double hover_tolerance_ = 1e-6;
};

}  // namespace

ROTORKIT_PLUGIN("peters_he", "1.0.0") {
  registry.add<rk::Inflow, PetersHe>(
      {"peters_he",
       "Peters-He finite-state generalised dynamic wake (M_h harmonics, radial shapes up to r^Q, skewed-flow L matrix)",
       PetersHe::params()});
}

#pragma once
// The rotor model of the initial trim estimate (analysis `initial_trim`, and the start of `trim`):
// rigid flapping blades with hinge offset e and flap spring (flap frequency nu, per rev), quasi-
// steady small-angle strip theory on given strips (root cut-out, chord and built-in pitch per
// strip), tip loss (Prandtl's factor or a tip-loss factor B), a lift slope that may depend on the
// section Mach number (Prandtl-Glauert or the airloads model's own), an induced inflow given as a
// function of CT (uniform momentum, Drees, the model's inflow), flapping by harmonic balance on
// beta0, beta1c, beta1s, and Newton on the controls for chosen targets.
//
// Nondimensional as Johnson, Helicopter Theory (1980) ch. 5: lengths over R, velocities over
// Omega R, psi = Omega t from the tail in the direction of rotation; inflow positive down.
// Header only (Eigen, the standard library and the sdk's Prandtl factor), so the tests call it
// directly.
//
//   u_T = r + mu sin psi,  u_P = lambda(r, psi) + (r - e) beta' + mu beta cos psi,
//   theta = theta_i + theta0 + theta1c cos psi + theta1s sin psi        (theta_i: strip i's pitch)
//   f_z  = 1/2 a(M) F m (u_T theta - u_P),  m = |u_T| (reverse flow) or u_T,  M = M_tip u_T
//   f_x  = 1/2 a(M) F sgn(u_T) (u_T theta - u_P) u_P + 1/2 cd0 |u_T| u_T      (f_z phi + drag)
//   beta'' + nu^2 beta = gamma sum_i (r_i - e) (c_i / c_ref) f_z,i / a0 dr_i          (r_i > e)
//   CT = N/pi < sum_i c_i f_z,i dr_i >,   CP = N/pi < sum_i c_i r_i f_x,i dr_i >
// with < > the mean over psi, c_i the chord over R, gamma = rho a0 c_ref R^4 / I_beta (I_beta
// about the hinge). f_z is linear in beta and beta', so the harmonic balance on 1, cos psi, sin psi
// (the mean over `azimuths` equally spaced azimuths: exact for trigonometric polynomials of
// degree below it) is a 3 x 3 linear solve; the inflow is made consistent with the thrust by
// regula falsi (Illinois) on CT.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <rotorkit/airloads.hpp>

namespace rk_time::estimate {

struct Strip {
  double r = 0.0;      // radius of its computation point over R
  double dr = 0.0;     // width over R
  double chord = 0.0;  // over R
  double pitch = 0.0;  // built-in pitch at zero controls, rad (twist, rigging, minus the zero-lift angle)
};

enum class TipLoss { none, prandtl, factor };

struct Rotor {
  int blades = 1;
  std::vector<Strip> strips;
  double hinge = 0.0;      // flap hinge offset e over R
  double nu = 1.0;         // rotating flap frequency, per rev
  double lock = 8.0;       // gamma = rho a0 c_ref R^4 / I_beta
  double chord_ref = 0.0;  // c_ref over R (0: the strips' mean chord)
  double lift_slope = 2.0 * std::numbers::pi;  // a0, 1/rad (incompressible)
  std::function<double(double)> slope_at_mach;  // a(M); empty: a0 at every Mach number
  double cd0 = 0.0;
  double solidity = 0.0;   // N c / (pi R) as the kernel writes it (for CT/sigma)
  TipLoss tip_loss = TipLoss::none;
  double tip_factor = 0.97;  // B: no lift outboard of B R (tip_loss = factor)
  bool reverse_flow = true;  // m = |u_T|; false: m = u_T (the classical theory)
};

struct Condition {
  double mu = 0.0, mu_z = 0.0;  // advance ratio, free-stream inflow ratio (down through the disk)
  double tip_mach = 0.0;        // Omega R / speed of sound
};

// Induced inflow ratio (positive down, without mu_z) at (r, psi) for the thrust coefficient CT.
using InducedInflow = std::function<double(double ct, double r, double psi)>;

struct Pitch {
  double theta0 = 0.0, theta1c = 0.0, theta1s = 0.0;  // added to every strip's pitch, rad
};

struct Response {
  Pitch pitch;
  double beta0 = 0.0, beta1c = 0.0, beta1s = 0.0;  // rad, beta positive up
  double ct = 0.0, cp = 0.0;
  double lambda = 0.0;    // mean total inflow ratio over the strips and azimuths (area-weighted)
  double lambda_i = 0.0;  // its induced part
  int inflow_iterations = 0;
};

// The rotor's flapping, thrust and power at `pitch`, the inflow consistent with the thrust.
inline Response respond(const Rotor& rot, const Condition& cond, const InducedInflow& induced, const Pitch& pitch, int azimuths = 36) {
  if (rot.strips.empty()) throw std::invalid_argument("the rotor has no blade strips");
  const int n = std::max(azimuths, 8);
  const double e = rot.hinge, mu = cond.mu, pi = std::numbers::pi;
  double c_ref = rot.chord_ref;
  if (!(c_ref > 0.0)) {
    double area = 0.0, span = 0.0;
    for (const Strip& s : rot.strips) area += s.chord * s.dr, span += s.dr;
    c_ref = area / span;
  }
  struct Point {
    double s, c, ut, m, sg, a, th;
  };
  // Everything that does not depend on the inflow, per azimuth and strip.
  std::vector<Point> pts(static_cast<std::size_t>(n) * rot.strips.size());
  for (int k = 0; k < n; ++k) {
    const double psi = 2.0 * pi * k / n, s = std::sin(psi), c = std::cos(psi);
    for (std::size_t i = 0; i < rot.strips.size(); ++i) {
      const Strip& st = rot.strips[i];
      Point& p = pts[static_cast<std::size_t>(k) * rot.strips.size() + i];
      p.s = s, p.c = c, p.ut = st.r + mu * s;
      p.m = rot.reverse_flow ? std::abs(p.ut) : p.ut;
      p.sg = rot.reverse_flow ? (p.ut < 0.0 ? -1.0 : 1.0) : 1.0;
      p.a = rot.slope_at_mach ? rot.slope_at_mach(cond.tip_mach * std::abs(p.ut)) : rot.lift_slope;
      p.th = st.pitch + pitch.theta0 + pitch.theta1c * c + pitch.theta1s * s;
    }
  }
  auto psi_of = [&](int k) { return 2.0 * pi * k / n; };
  auto inflow_at = [&](double ct, std::size_t i, int k) { return cond.mu_z + induced(ct, rot.strips[i].r, psi_of(k)); };
  auto tip = [&](std::size_t i, double lam, double ut) {
    const double r = rot.strips[i].r;
    switch (rot.tip_loss) {
      case TipLoss::prandtl: return rk::airloads::prandtl_tip_loss(rot.blades, r, std::atan2(lam, std::abs(ut)));
      case TipLoss::factor: return r > rot.tip_factor ? 0.0 : 1.0;
      default: return 1.0;
    }
  };
  Response out;
  out.pitch = pitch;
  // Flapping and thrust with the inflow of thrust `ct`.
  auto solve = [&](double ct, Response& res, bool power) {
    Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    std::vector<std::array<double, 6>> az(static_cast<std::size_t>(n));  // M0, C, K, T0, TC, TK per azimuth
    double lam_sum = 0.0, li_sum = 0.0, w_sum = 0.0;
    for (int k = 0; k < n; ++k) {
      std::array<double, 6> q{};
      for (std::size_t i = 0; i < rot.strips.size(); ++i) {
        const Strip& st = rot.strips[i];
        const Point& p = pts[static_cast<std::size_t>(k) * rot.strips.size() + i];
        const double lam = inflow_at(ct, i, k), arm = std::max(st.r - e, 0.0);
        const double h = 0.5 * p.a * tip(i, lam, p.ut) * p.m;  // f_z = h (u_T theta - u_P)
        const double f0 = h * (p.ut * p.th - lam);
        const double wm = arm * st.chord / c_ref / rot.lift_slope * st.dr, wt = st.chord * st.dr;
        q[0] += wm * f0, q[1] += wm * h * arm, q[2] += wm * h * mu * p.c;
        q[3] += wt * f0, q[4] += wt * h * arm, q[5] += wt * h * mu * p.c;
        const double wa = std::abs(st.r) * st.dr;
        lam_sum += wa * lam, li_sum += wa * (lam - cond.mu_z), w_sum += wa;
      }
      az[static_cast<std::size_t>(k)] = q;
      // beta'' + gamma C beta' + (nu^2 + gamma K) beta = gamma M0 projected on 1, cos, sin.
      const double psi = psi_of(k), s = std::sin(psi), c = std::cos(psi);
      const Eigen::Vector3d phi(1.0, c, s), dphi(0.0, -s, c), ddphi(0.0, -c, -s);
      const Eigen::Vector3d op = ddphi + rot.nu * rot.nu * phi + rot.lock * (q[1] * dphi + q[2] * phi);
      G += phi * op.transpose() / n;
      g += phi * rot.lock * q[0] / n;
    }
    const Eigen::Vector3d b = G.fullPivLu().solve(g);
    res.beta0 = b[0], res.beta1c = b[1], res.beta1s = b[2];
    res.lambda = lam_sum / w_sum, res.lambda_i = li_sum / w_sum;
    double ct_new = 0.0;
    for (int k = 0; k < n; ++k) {
      const double psi = psi_of(k), s = std::sin(psi), c = std::cos(psi);
      const double beta = b[0] + b[1] * c + b[2] * s, dbeta = -b[1] * s + b[2] * c;
      const auto& q = az[static_cast<std::size_t>(k)];
      ct_new += (q[3] - q[4] * dbeta - q[5] * beta) / n;
    }
    res.ct = rot.blades / pi * ct_new;
    if (power) {
      double cp = 0.0;
      for (int k = 0; k < n; ++k) {
        const double psi = psi_of(k), s = std::sin(psi), c = std::cos(psi);
        const double beta = b[0] + b[1] * c + b[2] * s, dbeta = -b[1] * s + b[2] * c;
        for (std::size_t i = 0; i < rot.strips.size(); ++i) {
          const Strip& st = rot.strips[i];
          const Point& p = pts[static_cast<std::size_t>(k) * rot.strips.size() + i];
          const double lam = inflow_at(ct, i, k), up = lam + std::max(st.r - e, 0.0) * dbeta + mu * beta * p.c;
          const double fx = 0.5 * p.a * tip(i, lam, p.ut) * p.sg * (p.ut * p.th - up) * up + 0.5 * rot.cd0 * p.m * p.ut;
          cp += st.chord * st.r * fx * st.dr / n;
        }
      }
      res.cp = rot.blades / pi * cp;
    }
    return res.ct - ct;
  };
  // CT(ct) - ct = 0 by regula falsi (Illinois). With the induced inflow growing with the thrust,
  // CT(ct) <= CT(0) for ct >= 0, so [0, CT(0)] (or [CT(0), 0]) brackets the root.
  double a = 0.0, fa = solve(a, out, false);
  double b = fa, fb = solve(b, out, false);
  out.inflow_iterations = 2;
  for (int grow = 0; fa * fb > 0.0 && grow < 60; ++grow) b *= 2.0, fb = solve(b, out, false), ++out.inflow_iterations;
  if (fa * fb > 0.0) throw std::runtime_error("the estimate found no thrust consistent with the inflow");
  double x = b;
  if (fb != 0.0 && fa != 0.0) {
    int side = 0;
    for (int it = 0; it < 200; ++it) {
      x = (a * fb - b * fa) / (fb - fa);
      const double fx = solve(x, out, false);
      ++out.inflow_iterations;
      if (fx == 0.0 || std::abs(b - a) <= 1e-15 * std::max(std::abs(x), 1e-300) + 1e-300) break;
      if (fx * fb < 0.0) {
        a = b, fa = fb, b = x, fb = fx, side = 0;
      } else {
        b = x, fb = fx;
        if (side == -1) fa *= 0.5;
        side = -1;
      }
      if (std::abs(fx) <= 1e-15 * std::abs(x)) break;
    }
  } else {
    x = fa == 0.0 ? a : b;
  }
  solve(x, out, true);
  return out;
}

// A target of the estimate: a linear combination of the response's CT, beta0, beta1c, beta1s
// and CP (weights in that order) that must take `value` (e.g. a flap DOF's harmonic in another
// blade's phase, or CT/sigma as CT with weight 1/sigma).
struct Goal {
  std::array<double, 5> weights{};
  double value = 0.0;
};

inline double value_of(const Response& r, const Goal& g) {
  const std::array<double, 5> y{r.ct, r.beta0, r.beta1c, r.beta1s, r.cp};
  double v = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) v += g.weights[i] * y[i];
  return v;
}

struct Solution {
  Eigen::VectorXd x;  // the unknowns (the controls)
  Response response;
  int iterations = 0;
  double correction = 0.0;  // the last Newton correction's largest entry
};

// Newton on the unknowns x (the controls) with the pitch an affine function of them, pitch(x),
// until every goal is met: the Jacobian by central differences of `h`, each correction limited
// to `step_limit` in its largest entry, converged when the correction is below `tolerance`.
inline Solution solve_controls(const Rotor& rot, const Condition& cond, const InducedInflow& induced, const std::vector<Goal>& goals,
                               const std::function<Pitch(const Eigen::VectorXd&)>& pitch_of, Eigen::VectorXd x, int azimuths = 36,
                               double tolerance = 1e-12, double step_limit = 0.2, int max_iterations = 50, double h = 1e-6) {
  const auto m = static_cast<Eigen::Index>(goals.size());
  if (x.size() != m) throw std::invalid_argument("the estimate needs as many unknowns as goals");
  auto residual = [&](const Eigen::VectorXd& u, Response* keep) {
    const Response r = respond(rot, cond, induced, pitch_of(u), azimuths);
    Eigen::VectorXd y(m);
    for (Eigen::Index i = 0; i < m; ++i) y[i] = value_of(r, goals[static_cast<std::size_t>(i)]) - goals[static_cast<std::size_t>(i)].value;
    if (keep) *keep = r;
    return y;
  };
  Solution sol;
  for (int it = 1; it <= max_iterations; ++it) {
    const Eigen::VectorXd r = residual(x, &sol.response);
    Eigen::MatrixXd J(m, m);
    for (Eigen::Index j = 0; j < m; ++j) {
      Eigen::VectorXd up = x, um = x;
      up[j] += h, um[j] -= h;
      J.col(j) = (residual(up, nullptr) - residual(um, nullptr)) / (2.0 * h);
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(J);
    if (lu.rank() < m) throw std::runtime_error("the estimate's targets do not move independently with its controls");
    Eigen::VectorXd dx = -lu.solve(r);
    sol.iterations = it, sol.correction = dx.cwiseAbs().maxCoeff();
    if (!std::isfinite(sol.correction)) throw std::runtime_error("the estimate's Newton iteration diverged");
    if (sol.correction > step_limit) dx *= step_limit / sol.correction;
    x += dx;
    if (sol.correction <= tolerance) break;
    if (it == max_iterations) throw std::runtime_error("the estimate's Newton iteration did not converge");
  }
  sol.x = x;
  residual(x, &sol.response);
  return sol;
}

}  // namespace rk_time::estimate

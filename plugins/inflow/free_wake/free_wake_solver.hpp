#pragma once
// Free-vortex wake of a rotor, relaxed to its steady periodic geometry, in hover (axisymmetric:
// one blade's wake is unknown) and in steady forward flight (the wake of blade 0 at every azimuth
// step is unknown). Header only: used by the free_wake plugin and bench/inflow.
// Nondimensional: lengths in R, velocities in Omega R, time as blade azimuth psi and wake age
// psi_w (rad), circulation Gamma / (Omega R^2); hub frame as in ../common/wake_geometry.hpp
// (x aft, y advancing side, z up the shaft; the free stream is (mu, 0, -mu_z)).
//
// Bound circulation Gamma(r, psi) = Gamma_ref g(r) a(psi), a = 1 + g1c cos psi + g1s sin psi,
// g piecewise constant on `panels` equal spanwise panels r0 -> 1 (uniform: one panel, g = 1;
// linear: g = r at the panel midpoint, the ideal twist; table: interpolated), Gamma_ref from CT
// by Kutta-Joukowski, dT = rho (Omega r + V sin psi) Gamma dr per blade, averaged over psi:
//   CT = (Nb / pi) Gamma_ref [sum_j g_j (r_j+1^2 - r_j^2) / 2 + (mu g1s / 2) sum_j g_j (r_j+1 - r_j)].
// Wake of each blade as a vortex lattice on lines leaving the panel edges: ring (j, k) between
// wake ages k d and (k+1) d carries the circulation panel j had when it was shed,
// G_jk = Gamma_j(psi_b - k d); the spanwise line at age 0 is the bound vortex, the one at age
// k >= 1 the shed vortex G_jk - G_j,k-1 (minus the change of bound circulation over a step), the
// line along edge e the trailed vortex G_e-1,k - G_e,k (the spanwise jump). Outboard of the peak
// panel j* the trailers roll up: the tip vortex leaves the tip with the peak circulation
// G_j*,k and the bound vortex carries it from r_j* to the tip. Lines: the root vortex on the rigid
// skewed helix of the momentum transport velocity; the tip vortex free (Scully-type markers joined
// by straight segments) over free_turns, then a rigid far wake; inboard trailers free over
// inboard_free_deg, then continued rigidly (see add_blade). Uniform loading gives exactly the
// tip-and-root-vortex model of the previous version (same filaments, same order).
// A marker moves with the local velocity (free stream plus the induced velocity of all
// filaments); in the frame of its blade, with Q the position there,
//   dQ/dpsi + dQ/dpsi_w = R(-psi) (V_inf + u(P)) - e_z x Q,   P = R(psi) Q,
// which in hover has the steady solution Q(psi_w) (dQ/dpsi = 0). Both are discretised with
// Delta psi = Delta psi_w = 2 pi / steps_per_rev and the trapezoid rule along the characteristic
// (psi_i, psi_w,k) -> (psi_i+1, psi_w,k+1):
//   R_ik = Q_i+1,k+1 - Q_i,k - (Delta psi / 2) (f_i,k + f_i+1,k+1),  i + 1 taken modulo N,
// so the forward-flight geometry is periodic by construction and, at mu = 0, the hover
// geometry (Q_i,k = Q_k) solves it exactly. Blade q at step i is blade 0 at step i + q N / Nb.
// Both systems are solved by Newton's method (Jacobian by central differences, step halving,
// Levenberg-Marquardt far from the solution); in transition, where Newton from the skewed helix
// stalls, by continuation in the core radius (relax_forward_core_continued) and, failing that,
// in mu from hover (relax_forward_continued). Vatistas n = 2 cores grow with age (Squire / Bhagwat & Leishman):
// rc^2 = rc0^2 + 4 alpha nu_eff psi_w, alpha = 1.25643, nu_eff = delta nu / (Omega R^2).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <fmt/format.h>

#include <rotorkit/numerics/biot_savart.hpp>
#include <rotorkit/error.hpp>
#include <rotorkit/numerics/momentum.hpp>

#include "../common/parallel.hpp"
#include "../common/wake_geometry.hpp"

namespace rk::free_wake {

using Markers = std::vector<Eigen::Vector3d>;

enum class Loading { uniform, linear, table };

struct Settings {
  int blades = 2;
  double ct = 0.006;
  double mu = 0.0, mu_z = 0.0;  // advance ratio and free-stream inflow ratio (positive down)
  double root_cutout = 0.15;
  double free_turns = 4.0, far_turns = 20.0;
  int steps_per_rev = 36;
  double core_radius = 0.05, core_growth = 2e-5;  // rc0 / R; nu_eff = delta nu / (Omega R^2)
  rk::biot_savart::CoreLaw core_law = rk::biot_savart::CoreLaw::vatistas;
  double tolerance = 1e-10;  // rms residual per marker (R)
  int max_iterations = 20;   // Newton iterations
  double solidity = 0.1, twist_deg = 0.0;  // for Landgrebe's starting geometry
  unsigned threads = 1;      // 0: hardware concurrency
  // Bound circulation (see the header comment).
  Loading loading = Loading::uniform;
  int panels = 6;                                   // spanwise panels (uniform: always one)
  std::vector<double> table_r, table_gamma;         // loading = table: r/R and Gamma / Gamma_ref
  double gamma_1c = 0.0, gamma_1s = 0.0;            // first-harmonic azimuthal variation
  double inboard_free_deg = 90.0;                   // free wake age of the inboard trailers
  double continuation_step = 0.05;                  // largest mu step of the transition continuation
};

// Spanwise layout: wake edges r[0] = r0 (root vortex), r[1..T] (inboard trailers), r[T+1] = 1
// (tip vortex); wake panel j (r[j] -> r[j+1]) carries Gamma_ref g[j] a(psi).
struct Span {
  std::vector<double> r, g;
  double gamma_ref = 0.0;
  int trailers = 0;  // T
};

struct Result {
  std::vector<double> age;            // psi_w of the tip markers
  std::vector<Markers> tip;           // tip markers of blade 0 in its own frame, per azimuth step (one in hover)
  std::vector<std::vector<Markers>> inboard;  // [step][trailer][k] inboard trailer markers, blade frame (k <= free age)
  Eigen::VectorXd x;                  // the unknowns (solver layout)
  std::vector<double> history;        // rms residual per marker after each Newton iteration (R)
  std::vector<double> periodicity;    // rms residual of the equations closing the period (forward flight)
  std::vector<double> path;           // continuation in mu: the advance ratios solved on the way (last: the one tried last)
  std::vector<double> cores;          // continuation in the core radius: the radii solved on the way (last: tried last)
  std::string worst;                  // where the largest marker residual is (filament, azimuth, age)
  bool converged = false;
  double seconds = 0.0;
  long interactions = 0;
};

inline double pi() { return std::numbers::pi; }
inline double step(const Settings& s) { return 2.0 * pi() / s.steps_per_rev; }
inline int free_markers(const Settings& s) { return static_cast<int>(std::ceil(s.free_turns * s.steps_per_rev)); }
inline int inboard_markers(const Settings& s) {
  return std::min(free_markers(s), static_cast<int>(std::ceil(s.inboard_free_deg / 360.0 * s.steps_per_rev - 1e-9)));
}
inline bool steady_loading(const Settings& s) { return s.gamma_1c == 0.0 && s.gamma_1s == 0.0; }
inline double azimuth_factor(const Settings& s, double psi) { return 1.0 + s.gamma_1c * std::cos(psi) + s.gamma_1s * std::sin(psi); }

inline double table_value(const Settings& s, double r) {
  const auto& x = s.table_r;
  const auto& y = s.table_gamma;
  if (r <= x.front()) return y.front();
  if (r >= x.back()) return y.back();
  const auto j = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), r) - x.begin());
  const double t = (r - x[j - 1]) / (x[j] - x[j - 1]);
  return (1.0 - t) * y[j - 1] + t * y[j];
}

inline void check(const Settings& s) {
  if (s.blades < 1 || !(s.ct > 0.0)) throw rk::Error("the free wake needs at least one blade and a positive thrust coefficient");
  if (!(s.mu >= 0.0) || !std::isfinite(s.mu) || !std::isfinite(s.mu_z))
    throw rk::Error("the free wake needs a finite advance ratio mu >= 0 and a finite mu_z");
  if (s.steps_per_rev % s.blades != 0)
    throw rk::Error("steps_per_rev must be a multiple of the number of blades (each blade's azimuth falls on a step)");
  if (s.loading != Loading::uniform && s.panels < 1) throw rk::Error("the free wake needs at least one spanwise panel");
  if (!(std::hypot(s.gamma_1c, s.gamma_1s) < 1.0))
    throw rk::Error("the first-harmonic circulation amplitudes need sqrt(g1c^2 + g1s^2) < 1 (the bound circulation keeps its sign)");
  if (s.loading == Loading::table) {
    if (s.table_r.size() < 2 || s.table_r.size() != s.table_gamma.size())
      throw rk::Error("the circulation table needs at least two (r/R, Gamma/Gamma_ref) pairs of equal length");
    for (std::size_t j = 0; j < s.table_r.size(); ++j) {
      if (!(s.table_r[j] >= 0.0 && s.table_r[j] <= 1.0) || (j > 0 && !(s.table_r[j] > s.table_r[j - 1])))
        throw rk::Error("the circulation table's r/R must increase strictly within [0, 1]");
      if (!(s.table_gamma[j] >= 0.0) || !std::isfinite(s.table_gamma[j]))
        throw rk::Error("the circulation table's Gamma/Gamma_ref must be finite and non-negative");
    }
  }
}

// Blade panels, their shape g, the roll-up to the peak panel and Gamma_ref from CT.
inline Span span(const Settings& s) {
  const double r0 = s.root_cutout;
  const int P = s.loading == Loading::uniform ? 1 : s.panels;
  std::vector<double> edge(P + 1), g(P);
  for (int j = 0; j <= P; ++j) edge[j] = j == P ? 1.0 : r0 + (1.0 - r0) * j / P;
  for (int j = 0; j < P; ++j) {
    const double mid = 0.5 * (edge[j] + edge[j + 1]);
    g[j] = s.loading == Loading::uniform ? 1.0 : s.loading == Loading::linear ? mid : table_value(s, mid);
  }
  int peak = 0;
  for (int j = 0; j < P; ++j)
    if (g[j] >= g[peak]) peak = j;
  if (!(g[peak] > 0.0)) throw rk::Error("the bound circulation distribution is zero everywhere on the blade");
  Span sp;
  sp.trailers = peak;
  sp.r.assign(edge.begin(), edge.begin() + peak + 1);
  sp.r.push_back(1.0);
  sp.g.assign(g.begin(), g.begin() + peak + 1);
  if (P == 1 && steady_loading(s)) {
    sp.gamma_ref = 2.0 * pi() * s.ct / (s.blades * (1.0 - r0 * r0));  // the previous version's expression, bit for bit
  } else {
    double a = 0.0, b = 0.0;
    for (int j = 0; j < P; ++j) a += g[j] * 0.5 * (edge[j + 1] * edge[j + 1] - edge[j] * edge[j]), b += g[j] * (edge[j + 1] - edge[j]);
    sp.gamma_ref = pi() * s.ct / (s.blades * (a + 0.5 * s.mu * s.gamma_1s * b));
  }
  return sp;
}

// Bound circulation Gamma(r, psi) / (Omega R^2) of the given distribution (0 off the blade).
inline double bound_circulation(const Settings& s, const Span& sp, double r, double psi) {
  if (r < s.root_cutout || r > 1.0) return 0.0;
  const int P = s.loading == Loading::uniform ? 1 : s.panels;
  const int j = std::min(P - 1, static_cast<int>((r - s.root_cutout) / (1.0 - s.root_cutout) * P));
  const double mid = s.root_cutout + (1.0 - s.root_cutout) * (j + 0.5) / P;
  const double g = s.loading == Loading::uniform ? 1.0 : s.loading == Loading::linear ? mid : table_value(s, mid);
  return sp.gamma_ref * g * azimuth_factor(s, psi);
}

// Momentum transport inflow (free stream included) of the loaded annulus.
inline double transport_inflow(const Settings& s) {
  return s.mu_z + rk::momentum::glauert_induced_inflow(s.ct / (1.0 - s.root_cutout * s.root_cutout), s.mu, s.mu_z);
}
inline double core_at(const Settings& s, double age) {
  return std::sqrt(s.core_radius * s.core_radius + 4.0 * 1.25643 * s.core_growth * age);
}
inline Eigen::Vector3d rotate(double a, const Eigen::Vector3d& p) {
  const double c = std::cos(a), sn = std::sin(a);
  return {c * p.x() - sn * p.y(), sn * p.x() + c * p.y(), p.z()};
}

// Filaments of one blade at azimuth psi_b (hub frame): tip markers `tip` (tip[0] at the blade
// tip) and inboard trailer markers inboard[t] (t = 0 .. T-1, [0] at the panel edge). Order:
// bound vortex, free tip vortex, rigid far wake, root vortex, inboard trailers, shed vortices;
// segments of zero strength are left out (uniform loading: the first four only).
inline void add_blade(const Settings& s, const Span& sp, double psi_b, const Markers& tip, const std::vector<Markers>& inboard,
                      rk::biot_savart::Segments& out) {
  out.law = s.core_law;
  const double d = step(s);
  const int n = static_cast<int>(tip.size()) - 1, far = static_cast<int>(std::ceil(s.far_turns * s.steps_per_rev));
  const int T = sp.trailers, K = n + far;
  // Annulus momentum: a wake line trailed where the bound circulation is Gamma descends (when
  // rigid) with the Glauert inflow of the annulus thrust coefficient Nb Gamma / (2 pi) (dT =
  // rho Omega r Gamma dr per blade against 4 pi rho r v^2 dr); for uniform loading this is the
  // transport inflow of the loaded annulus.
  auto local_inflow = [&](double gamma) { return s.mu_z + rk::momentum::glauert_induced_inflow(s.blades * gamma / (2.0 * pi()), s.mu, s.mu_z); };
  const rk::wake::RigidHelix root{s.mu, T == 0 ? transport_inflow(s) : local_inflow(sp.gamma_ref * sp.g[0])};
  const double cb = std::cos(psi_b), sb = std::sin(psi_b);
  std::vector<double> fa(K + 1, 1.0);
  if (!steady_loading(s))
    for (int k = 0; k <= K; ++k) fa[k] = azimuth_factor(s, psi_b - k * d);
  auto G = [&](int j, int k) { return sp.gamma_ref * sp.g[j] * fa[k]; };
  // Bound vortex, panel by panel (the peak panel to the tip).
  for (int j = 0; j <= T; ++j)
    out.add({sp.r[j] * cb, sp.r[j] * sb, 0.0}, j == T ? Eigen::Vector3d(cb, sb, 0.0) : Eigen::Vector3d(sp.r[j + 1] * cb, sp.r[j + 1] * sb, 0.0),
            G(j, 0), s.core_radius);
  for (int k = 0; k < n; ++k) out.add(tip[k], tip[k + 1], G(T, k), core_at(s, (k + 0.5) * d));
  // Far wake: a rigid helix about the centre (mu psi_w, 0) the free stream has carried the last
  // marker's release point to, with that marker's radius about it; descent mu_z plus the
  // far-wake momentum velocity 2 lambda of the contracted wake (area ratio r_far^2; Glauert
  // lambda_i scaled from its hover value), fixed rather than taken from the free turns, which
  // would feed the end's motion back.
  const Eigen::Vector3d& last = tip[n];
  const double cx = s.mu * n * d, r_far = std::hypot(last.x() - cx, last.y()), theta0 = std::atan2(last.y(), last.x() - cx);
  const double scale = rk::momentum::glauert_induced_inflow(s.ct, s.mu, s.mu_z) / rk::momentum::glauert_induced_inflow(s.ct, 0.0, 0.0);
  const double dz = -s.mu_z - std::sqrt(s.ct / (2.0 * r_far * r_far)) * std::sqrt(2.0) * scale;
  auto far_point = [&](int j) {
    if (j == 0) return last;
    const double th = theta0 - j * d;
    return Eigen::Vector3d(cx + s.mu * j * d + r_far * std::cos(th), r_far * std::sin(th), last.z() + dz * j * d);
  };
  for (int j = 0; j < far; ++j) out.add(far_point(j), far_point(j + 1), G(T, n + j), core_at(s, (n + j + 0.5) * d));
  for (int k = 0; k < K; ++k)
    out.add(root.point(s.root_cutout, psi_b, (k + 1) * d), root.point(s.root_cutout, psi_b, k * d), G(0, k), core_at(s, (k + 0.5) * d));
  if (T == 0 && steady_loading(s)) return;
  // Lines of all wake edges at ages k d, k = 0 .. K. An inboard trailer beyond its free markers
  // continues rigidly: about the convected centre (mu psi_w, 0) its radius scales with the tip
  // vortex's at the same age (the slipstream contracts as a whole), its azimuth is that of its
  // release, and it descends with the annulus momentum inflow of the mean circulation of the
  // panels on either side (local_inflow).
  std::vector<Markers> line(T + 2, Markers(K + 1));
  for (int k = 0; k <= K; ++k) line[0][k] = root.point(s.root_cutout, psi_b, k * d), line[T + 1][k] = k <= n ? tip[k] : far_point(k - n);
  auto radius_about = [&](const Eigen::Vector3d& p, int k) { return std::hypot(p.x() - s.mu * k * d, p.y()); };
  for (int t = 0; t < T; ++t) {
    const Markers& q = inboard[t];
    const double lambda = local_inflow(0.5 * sp.gamma_ref * (sp.g[t] + sp.g[t + 1]));
    const int m = static_cast<int>(q.size()) - 1;
    const double rho = radius_about(q[m], m) / radius_about(line[T + 1][m], m);
    const double th = std::atan2(q[m].y(), q[m].x() - s.mu * m * d);
    for (int k = 0; k <= K; ++k) {
      if (k <= m) {
        line[t + 1][k] = q[k];
        continue;
      }
      const double rr = rho * radius_about(line[T + 1][k], k), a = th - (k - m) * d;
      line[t + 1][k] = {s.mu * k * d + rr * std::cos(a), rr * std::sin(a), q[m].z() - lambda * (k - m) * d};
    }
  }
  // Trailed vortices along the inboard edges (young -> old): G_e-1,k - G_e,k.
  for (int e = 1; e <= T; ++e)
    for (int k = 0; k < K; ++k) {
      const double g = G(e - 1, k) - G(e, k);
      if (g != 0.0) out.add(line[e][k], line[e][k + 1], g, core_at(s, (k + 0.5) * d));
    }
  // Shed vortices (root -> tip) at ages k >= 1: G_jk - G_j,k-1.
  for (int k = 1; k <= K; ++k)
    for (int j = 0; j <= T; ++j) {
      const double g = G(j, k) - G(j, k - 1);
      if (g != 0.0) out.add(line[j][k], line[j + 1][k], g, core_at(s, k * d));
    }
}

// ---------------------------------------------------------------------------------------------
// The discretised wake. Hover (axisymmetric): one step, blade b a copy rotated by 2 pi b / Nb.
// Forward flight: N = steps_per_rev azimuth steps; the markers of blade 0 when it is at
// psi_i = i d, in the blade's frame. Per step the unknowns are the tip markers k = 1 .. n and the
// markers k = 1 .. m of each of the T inboard trailers (marker 0 is the release point).

struct Wake {
  const Settings& s;
  Span sp;
  bool axi;
  int N, n, m, T, M, per;  // steps, tip markers, inboard markers, trailers, markers per step, steps between blades
  double d;
  Wake(const Settings& st, bool axisymmetric)
      : s(st), sp(span(st)), axi(axisymmetric), N(axisymmetric ? 1 : st.steps_per_rev), n(free_markers(st)),
        m(sp.trailers > 0 ? inboard_markers(st) : 0), T(sp.trailers), M(n + T * m), per(axisymmetric ? 0 : st.steps_per_rev / st.blades),
        d(step(st)) {}

  int unknowns() const { return 3 * N * M; }
  int length(int f) const { return f == 0 ? n : m; }
  int points() const { return n + 1 + T * (m + 1); }
  Eigen::Index index(int i, int f, int k) const {
    return 3 * (static_cast<Eigen::Index>(i) * M + (f == 0 ? k - 1 : n + (f - 1) * m + k - 1));
  }
  int point(int f, int k) const { return f == 0 ? k : n + 1 + (f - 1) * (m + 1) + k; }
  double release(int f) const { return f == 0 ? 1.0 : sp.r[f]; }
  Eigen::Vector3d marker(const Eigen::VectorXd& x, int i, int f, int k) const {
    return k == 0 ? Eigen::Vector3d(release(f), 0.0, 0.0) : Eigen::Vector3d(x.segment<3>(index(i, f, k)));
  }
  int step_of(int i, int b) const { return axi ? 0 : (i + b * per) % N; }

  // All filaments with blade 0 at psi_i (hover: at psi0).
  rk::biot_savart::Segments filaments(const Eigen::VectorXd& x, int i, double psi0 = 0.0) const {
    rk::biot_savart::Segments out;
    const std::size_t far = static_cast<std::size_t>(std::ceil(s.far_turns * s.steps_per_rev));
    out.reserve(static_cast<std::size_t>(s.blades) * (2 * (n + 1) + 2 * far + 1) * (T == 0 && steady_loading(s) ? 1 : 2 * T + 2));
    Markers q(n + 1);
    std::vector<Markers> in(T, Markers(m + 1));
    for (int b = 0; b < s.blades; ++b) {
      const int l = step_of(i, b);
      const double a = axi ? psi0 + 2.0 * pi() * b / s.blades : l * d;
      for (int k = 0; k <= n; ++k) q[k] = rotate(a, marker(x, l, 0, k));
      for (int t = 0; t < T; ++t)
        for (int k = 0; k <= m; ++k) in[t][k] = rotate(a, marker(x, l, t + 1, k));
      add_blade(s, sp, a, q, in, out);
    }
    return out;
  }

  // f = R(-psi_i) (V_inf + u(P)) - e_z x Q at the markers of step i (3 x points()).
  Eigen::Matrix3Xd rates(const Eigen::VectorXd& x, int i, long& interactions, unsigned threads = 1) const {
    const auto segs = filaments(x, i);
    const double a = axi ? 0.0 : i * d;
    const int np = points();
    Eigen::Matrix3Xd pts(3, np), u, f(3, np);
    for (int fl = 0; fl <= T; ++fl)
      for (int k = 0; k <= length(fl); ++k) pts.col(point(fl, k)) = rotate(a, marker(x, i, fl, k));
    rk::biot_savart::velocities(segs, pts, u, true, threads);
    interactions += static_cast<long>(segs.size()) * np;
    for (int fl = 0; fl <= T; ++fl)
      for (int k = 0; k <= length(fl); ++k) {
        const int c = point(fl, k);
        const Eigen::Vector3d g = rotate(-a, Eigen::Vector3d(s.mu + u(0, c), u(1, c), -s.mu_z + u(2, c)));
        const Eigen::Vector3d q = marker(x, i, fl, k);
        f.col(c) = Eigen::Vector3d(g.x() + q.y(), g.y() - q.x(), g.z());
      }
    return f;
  }

  // Rows of step i: R_ifk for every filament f and k = 0 .. length - 1, into r at index(i, 0, 1).
  void rows(const Eigen::VectorXd& x, int i, const Eigen::Matrix3Xd& fi, const Eigen::Matrix3Xd& fj, Eigen::Ref<Eigen::VectorXd> r) const {
    const int j = axi ? i : (i + 1) % N;
    const Eigen::Index base = index(i, 0, 1);
    for (int f = 0; f <= T; ++f)
      for (int k = 0; k < length(f); ++k)
        r.segment<3>(index(i, f, k + 1) - base) =
            marker(x, j, f, k + 1) - marker(x, i, f, k) - 0.5 * d * (fi.col(point(f, k)) + fj.col(point(f, k + 1)));
  }

  Eigen::VectorXd residual(const Eigen::VectorXd& x, long& interactions, unsigned threads) const {
    std::vector<Eigen::Matrix3Xd> f(N);
    std::vector<long> counts(rk::inflow::resolve_threads(threads), 0);
    if (N == 1) {
      f[0] = rates(x, 0, counts[0], threads);
    } else {
      rk::inflow::parallel_blocks(static_cast<std::size_t>(N), threads, [&](std::size_t lo, std::size_t hi, unsigned t) {
        for (std::size_t i = lo; i < hi; ++i) f[i] = rates(x, static_cast<int>(i), counts[t]);
      });
    }
    for (long c : counts) interactions += c;
    Eigen::VectorXd r(unknowns());
    for (int i = 0; i < N; ++i) rows(x, i, f[i], f[(i + 1) % N], r.segment(index(i, 0, 1), 3 * M));
    return r;
  }

  // Jacobian columns: perturbing a marker of step i changes the filaments of the steps where
  // blade 0 or another blade is at step i's azimuth (i - b per), hence the rates there, hence
  // the rows of those steps and of the steps before them.
  void columns(const Eigen::VectorXd& x0, Eigen::MatrixXd& J, long& interactions, unsigned threads) const {
    std::vector<Eigen::Matrix3Xd> base(N);
    std::vector<long> counts(rk::inflow::resolve_threads(threads), 0);
    rk::inflow::parallel_blocks(static_cast<std::size_t>(N), threads, [&](std::size_t lo, std::size_t hi, unsigned t) {
      for (std::size_t i = lo; i < hi; ++i) base[i] = rates(x0, static_cast<int>(i), counts[t]);
    });
    rk::inflow::parallel_blocks(static_cast<std::size_t>(unknowns()), threads, [&](std::size_t lo, std::size_t hi, unsigned t) {
      Eigen::VectorXd xp = x0, xm = x0;
      std::vector<Eigen::Matrix3Xd> fp(N), fm(N);
      std::vector<char> touched(N);
      Eigen::VectorXd rp(3 * M), rm(3 * M);
      for (std::size_t c = lo; c < hi; ++c) {
        const int i = static_cast<int>(c / (3 * M));
        xp[c] += fd_step(), xm[c] -= fd_step();
        std::fill(touched.begin(), touched.end(), 0);
        for (int b = 0; b < (axi ? 1 : s.blades); ++b) {
          const int l = axi ? 0 : ((i - b * per) % N + N) % N;
          touched[l] = 1;
          fp[l] = rates(xp, l, counts[t]), fm[l] = rates(xm, l, counts[t]);
        }
        for (int row = 0; row < N; ++row) {
          const int next = axi ? row : (row + 1) % N;
          if (!touched[row] && !touched[next]) continue;
          rows(xp, row, touched[row] ? fp[row] : base[row], touched[next] ? fp[next] : base[next], rp);
          rows(xm, row, touched[row] ? fm[row] : base[row], touched[next] ? fm[next] : base[next], rm);
          J.block(index(row, 0, 1), static_cast<Eigen::Index>(c), 3 * M, 1) = (rp - rm) / (2 * fd_step());
        }
        xp[c] = xm[c] = x0[c];
      }
    });
    for (long c : counts) interactions += c;
  }
  static constexpr double fd_step() { return 1e-6; }  // R: central-difference step of the Jacobian

  // Starting geometry: hover, Landgrebe's tip vortex, the inboard trailers at their release
  // radius times Landgrebe's contraction, descending with the transport velocity; forward flight,
  // the undistorted skewed helix of the momentum transport velocity.
  Eigen::VectorXd start() const {
    Eigen::VectorXd x(unknowns());
    const rk::wake::Landgrebe lg{s.ct, s.solidity, s.twist_deg, s.blades};
    const rk::wake::RigidHelix helix{s.mu, transport_inflow(s)};
    const double lambda = transport_inflow(s);
    for (int i = 0; i < N; ++i)
      for (int f = 0; f <= T; ++f)
        for (int k = 1; k <= length(f); ++k) {
          const double w = k * d;
          Eigen::Vector3d p;
          if (s.mu != 0.0)
            p = rotate(-i * d, helix.point(release(f), i * d, w));
          else if (f == 0)
            p = lg.tip(0.0, w);
          else
            p = {release(f) * lg.radius(w) * std::cos(-w), release(f) * lg.radius(w) * std::sin(-w), -lambda * w};
          x.segment<3>(index(i, f, k)) = p;
        }
    return x;
  }

  void unpack(const Eigen::VectorXd& x, Result& res) const {
    res.x = x;
    res.age.clear();
    for (int k = 0; k <= n; ++k) res.age.push_back(k * d);
    res.tip.assign(N, Markers());
    res.inboard.assign(N, std::vector<Markers>(T));
    for (int i = 0; i < N; ++i) {
      for (int k = 0; k <= n; ++k) res.tip[i].push_back(marker(x, i, 0, k));
      for (int t = 0; t < T; ++t)
        for (int k = 0; k <= m; ++k) res.inboard[i][t].push_back(marker(x, i, t + 1, k));
    }
  }

  // Where the residual is largest: filament, azimuth step and wake age.
  std::string where(const Eigen::VectorXd& r) const {
    Eigen::Index best = 0;
    double worst = -1.0;
    for (Eigen::Index j = 0; j + 2 < r.size(); j += 3)
      if (r.segment<3>(j).norm() > worst) worst = r.segment<3>(j).norm(), best = j;
    const int i = static_cast<int>(best / (3 * M)), local = static_cast<int>(best / 3 % M);
    const int f = local < n ? 0 : 1 + (local - n) / m, k = 1 + (local < n ? local : (local - n) % m);
    return fmt::format("{} at blade azimuth {:.0f} deg, wake age {:.0f} deg (residual {:.2e} R)",
                       f == 0 ? std::string("tip vortex") : fmt::format("inboard trailer at r/R = {:.3f}", release(f)),
                       axi ? 0.0 : i * 360.0 / N, (k - 0.5) * 360.0 / s.steps_per_rev, worst);
  }
};

// Newton's method on x with a difference Jacobian whose columns `jacobian_columns` fills (in
// parallel, each column the same computation whatever the thread count), damped by halving the
// step until the residual norm falls. Relaxation sweeps (Scully type) do not converge in hover:
// the steady helical wake is dynamically unstable and sweeps that march the geometry from the
// blade amplify those modes; Newton solves the periodic equations directly.
template <class Residual, class Columns, class Period>
Eigen::VectorXd newton(const Settings& s, Eigen::VectorXd& x, int markers, Residual&& residual_of, Columns&& jacobian_columns,
                       Period&& period_of, Result& res) {
  Eigen::VectorXd r = residual_of(x);
  res.history.push_back(r.norm() / std::sqrt(double(markers)));
  res.periodicity.push_back(period_of(r));
  Eigen::MatrixXd J(x.size(), x.size());
  for (int it = 0; it < s.max_iterations && res.history.back() > s.tolerance; ++it) {
    J.setZero();
    jacobian_columns(x, J);
    const Eigen::VectorXd dx = J.partialPivLu().solve(-r);
    double a = 1.0;
    Eigen::VectorXd xn, rn;
    for (int back = 0; back < 20; ++back, a *= 0.5) {
      xn = x + a * dx;
      rn = residual_of(xn);
      if (rn.norm() < r.norm()) break;
    }
    if (!(rn.norm() < r.norm())) {
      // Far from the solution (close vortex encounters in forward flight) the Newton direction
      // may not reduce |R|; a Levenberg-Marquardt step (J^T J + lambda I) dx = -J^T R does for
      // large enough lambda.
      const Eigen::MatrixXd JtJ = J.transpose() * J;
      const Eigen::VectorXd g = J.transpose() * r;
      double lambda = 1e-4 * JtJ.diagonal().maxCoeff();
      for (int t = 0; t < 12; ++t, lambda *= 10.0) {
        Eigen::MatrixXd A = JtJ;
        A.diagonal().array() += lambda;
        xn = x + A.llt().solve(-g);
        rn = residual_of(xn);
        if (rn.norm() < r.norm()) break;
      }
    }
    if (!std::isfinite(rn.norm())) throw rk::SolverError("the free-wake Newton iteration diverged (the residual is not finite)");
    x = xn, r = rn;
    res.history.push_back(r.norm() / std::sqrt(double(markers)));
    res.periodicity.push_back(period_of(r));
  }
  res.converged = res.history.back() <= s.tolerance;
  return r;
}

inline constexpr double fd_step = Wake::fd_step();

// Solves the discretised wake from x (the starting geometry when empty).
inline Result solve(const Settings& s, bool axisymmetric, Eigen::VectorXd x = {}) {
  check(s);
  const auto t0 = std::chrono::steady_clock::now();
  const Wake w(s, axisymmetric);
  if (x.size() == 0) x = w.start();
  if (x.size() != w.unknowns()) throw rk::Error("the free-wake starting geometry has another discretisation");
  const unsigned threads = rk::inflow::resolve_threads(s.threads);
  long count = 0;
  Result res;
  // Periodicity residual: the rms residual per marker of the rows that close the period (the
  // step from psi_N-1 back to psi_0); none in hover.
  auto period = [&](const Eigen::VectorXd& r) {
    return axisymmetric ? 0.0 : r.segment(w.index(w.N - 1, 0, 1), 3 * w.M).norm() / std::sqrt(double(w.M));
  };
  const Eigen::VectorXd r = newton(s, x, w.N * w.M, [&](const Eigen::VectorXd& v) { return w.residual(v, count, threads); },
                                   [&](const Eigen::VectorXd& v, Eigen::MatrixXd& J) { w.columns(v, J, count, threads); }, period, res);
  w.unpack(x, res);
  if (!res.converged) res.worst = w.where(r);
  res.path = {s.mu};
  res.interactions = count;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

inline Result relax_hover(const Settings& s) {
  if (s.mu != 0.0) throw rk::Error("the hover free wake needs mu = 0 (use the forward-flight solver for mu > 0)");
  if (!steady_loading(s)) throw rk::Error("the hover free wake needs an azimuthally uniform circulation (use the forward-flight solver)");
  return solve(s, true);
}

// `from`: a converged geometry of the same discretisation (hover: one step, used at every
// azimuth) to start from instead of the helix.
inline Result relax_forward(const Settings& s, const Result* from = nullptr) {
  check(s);
  const Wake w(s, false);
  Eigen::VectorXd x;
  if (from) {
    const Eigen::Index block = 3 * w.M;
    if (from->x.size() != block && from->x.size() != w.unknowns())
      throw rk::Error("the free-wake starting geometry has another discretisation");
    x.resize(w.unknowns());
    for (int i = 0; i < w.N; ++i) x.segment(i * block, block) = from->x.size() == block ? from->x : from->x.segment(i * block, block);
  }
  return solve(s, false, x);
}

// Natural-parameter continuation of the periodic wake: from `prev` (solved at value `from`)
// toward `to` in steps of at most `step`, each Newton started from the last solution; a failed
// step is halved (giving up below step / 64). `set` writes a value into the settings. `path`
// gets the values solved (on failure, last the one tried last).
template <class Set>
Result continuation(const Settings& s, Result prev, double from, double to, double step, Set&& set, std::vector<double>& path) {
  long count = prev.interactions;
  path = {from};
  const double sign = to > from ? 1.0 : -1.0;
  double at = from, h = step;
  while (prev.converged && sign * (to - at) > 0.0) {
    double v = at + sign * std::min(h, sign * (to - at));
    if (std::abs(to - v) < 1e-3 * step) v = to;
    Settings c = s;
    set(c, v);
    Result next = relax_forward(c, &prev);
    count += next.interactions;
    if (next.converged) {
      at = v, prev = std::move(next), path.push_back(v);
      continue;
    }
    if (std::abs(v - at) < step / 64.0) {
      prev = std::move(next), path.push_back(v);
      break;
    }
    h = 0.5 * std::abs(v - at);
  }
  prev.interactions = count;
  return prev;
}

// Transition, last remedy: continuation in mu from the hover geometry (mu = 0, the hover
// solver) in steps of at most continuation_step. It folds with 30-degree steps (at mu ~ 0.082
// from hover; down from the helix branch at mu ~ 0.104), hence the core continuation first.
inline Result relax_forward_continued(const Settings& s) {
  check(s);
  const auto t0 = std::chrono::steady_clock::now();
  Settings h = s;
  h.mu = 0.0;
  std::vector<double> path;
  Result res = continuation(s, steady_loading(s) ? relax_hover(h) : relax_forward(h), 0.0, s.mu, s.continuation_step,
                            [](Settings& c, double v) { c.mu = v; }, path);
  res.path = path;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

// Transition, first remedy: continuation in the core radius. With 30-degree steps a tip vortex
// passing a following blade at a few core radii is under-resolved (a segment is ~0.5 R long
// against a 0.05 R core) and Newton from the helix stalls; with the core doubled the induced
// velocities are smoother and Newton converges, and the solution is then carried down to the
// requested core in steps of core_radius / 5.
inline Result relax_forward_core_continued(const Settings& s) {
  check(s);
  const auto t0 = std::chrono::steady_clock::now();
  Settings c = s;
  c.core_radius = 2.0 * s.core_radius;
  std::vector<double> cores;
  Result res = continuation(s, relax_forward(c), c.core_radius, s.core_radius, 0.2 * s.core_radius,
                            [](Settings& t, double v) { t.core_radius = v; }, cores);
  res.cores = cores;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

// The axisymmetric solver at mu = 0 (hover and axial flight) for steady loading; for mu > 0 the
// periodic one from the skewed helix; when that fails (transition), the continuation in the core
// radius, and when that fails too, the continuation in mu from hover. A result that has not
// converged keeps the history of the last attempt.
inline Result relax(const Settings& s) {
  if (s.mu == 0.0) return steady_loading(s) ? relax_hover(s) : relax_forward(s);
  Result direct = relax_forward(s);
  if (direct.converged) return direct;
  long count = direct.interactions;
  double seconds = direct.seconds;
  Result core = relax_forward_core_continued(s);
  count += core.interactions, seconds += core.seconds;
  if (!core.converged) {
    Result cont = relax_forward_continued(s);
    cont.cores = core.cores;
    count += cont.interactions, seconds += cont.seconds;
    core = std::move(cont);
  }
  core.interactions = count, core.seconds = seconds;
  return core;
}

// Filaments of the converged wake with blade 0 at azimuth step i (hover: any i, rotated).
inline rk::biot_savart::Segments wake_at(const Settings& s, const Result& res, int i) {
  const bool axi = res.tip.size() == 1;
  const Wake w(s, axi);
  return axi ? w.filaments(res.x, 0, i * step(s)) : w.filaments(res.x, i);
}

// Hover helpers on the converged geometry of relax_hover (one step).
inline rk::biot_savart::Segments filaments(const Settings& s, const Result& res) { return wake_at(s, res, 0); }

// Hub-frame tip marker k of blade 0 at azimuth step i.
inline Eigen::Vector3d hub_marker(const Settings& s, const Result& res, int i, int k) {
  return rotate(i * step(s), res.tip[res.tip.size() == 1 ? 0 : i][k]);
}

// Induced inflow ratio (positive down, free stream excluded) averaged over the disk and the
// period: at every azimuth step the whole disk (area-weighted midpoint rule, nr radii x np
// azimuths, offset from the blades by half an azimuth interval) under that step's filaments.
inline double disk_average(const Settings& s, const Result& res, int nr = 20, int np = 36) {
  const int levels = res.tip.size() == 1 ? 1 : s.steps_per_rev;
  double sum = 0.0;
  for (int i = 0; i < levels; ++i) {
    const auto segs = wake_at(s, res, i);
    for (int m = 0; m < np; ++m)
      for (int j = 0; j < nr; ++j) {
        const double r = (j + 0.5) / nr, a = i * step(s) + 2.0 * pi() * (m + 0.5) / np;
        sum -= rk::biot_savart::velocity(segs, {r * std::cos(a), r * std::sin(a), 0.0}).z() * r;
      }
  }
  return 2.0 * sum / (double(nr) * np * levels);
}

// Wake skew angle of the free tip vortex: over every azimuth step, the displacement of the
// marker one revolution old (age 2 pi, or the oldest free marker) from its release point at the
// blade tip; chi = atan(mean aft displacement / mean descent), compared with momentum theory's
// atan(mu / lambda).
inline double wake_skew(const Settings& s, const Result& res) {
  const int levels = s.steps_per_rev;
  const int k = std::min<int>(s.steps_per_rev, static_cast<int>(res.age.size()) - 1);
  double dx = 0.0, dz = 0.0;
  for (int i = 0; i < levels; ++i) {
    const double a = i * step(s) - res.age[k];
    const Eigen::Vector3d p = hub_marker(s, res, i, k);
    dx += p.x() - std::cos(a), dz -= p.z();
  }
  return std::atan2(dx, dz);
}

}  // namespace rk::free_wake

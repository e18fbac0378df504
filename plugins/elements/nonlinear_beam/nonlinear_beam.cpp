// Nonlinear beam for rotor blades (the 2GCHAS/UMARC class): moderate rotations with the
// second-order (Hodges-Dowell type) terms, 15 DOFs = two six-DOF end nodes + three internal DOFs
// (axial displacement at l/3 and 2l/3, elastic twist at l/2): cubic axial, cubic (Hermite)
// bending, quadratic torsion. The residual is the gradient of the second-order strain energy
// plus the d'Alembert inertia of the section in the element's moving frame (centrifugal,
// Coriolis, frame acceleration), Gauss-integrated; K, C, M are its exact derivatives.
// See README.md for the equations.
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

constexpr int N = 15;
using Row = Eigen::Matrix<double, 1, N>;
using Vec = Eigen::Matrix<double, N, 1>;
using Mat = Eigen::Matrix<double, N, N>;
using Mat3N = Eigen::Matrix<double, 3, N>;
using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;

// Local DOF order: node A (u v w rx ry rz), node B (same), internal u(l/3), u(2l/3), phi(l/2).
enum : int { uA = 0, vA, wA, txA, tyA, tzA, uB, vB, wB, txB, tyB, tzB, u1, u2, phim };

M3 skew(const V3& a) {
  M3 s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

// A material point whose position (element axes, from the frame origin) is quadratic in q:
// X = X0 + L q + 1/2 [q^T H_i q]_i. Its d'Alembert force in the moving frame,
//   R = m J^T a,  a = J q'' + [q'^T H_i q']_i + 2 W J q' + (W' + W W) X + a0,  J = L + [H_i q]^T,
// with W = [omega x], and the exact derivatives (third derivatives of X vanish):
//   K = m (sum_i a_i H_i + J^T (D(q'') + 2 W D(q') + (W' + W W) J)),  D(v) rows (H_i v)^T,
//   C = 2 m J^T (D(q') + W J),  M = m J^T J.
struct MassPoint {
  double mass;  // kg (quadrature weight included)
  V3 X0;
  Mat3N L;
  std::array<Mat, 3> H;
  bool curved;  // any H non-zero
};

struct Motion {
  V3 omega, omega_dot, a0;
};

void point_inertia(const MassPoint& p, const Motion& f, const Vec& q, const Vec& qd, const Vec& qdd, Vec& R, Mat* K, Mat* C,
                   Mat* M) {
  Mat3N J = p.L;
  V3 X = p.X0 + p.L * q, h = V3::Zero();
  Mat3N Dqd = Mat3N::Zero(), Dqdd = Mat3N::Zero();
  if (p.curved)
    for (int i = 0; i < 3; ++i) {
      const Vec Hq = p.H[i] * q, Hqd = p.H[i] * qd;
      J.row(i) += Hq.transpose();
      X[i] += 0.5 * q.dot(Hq);
      h[i] = qd.dot(Hqd);
      Dqd.row(i) = Hqd.transpose();
      Dqdd.row(i) = (p.H[i] * qdd).transpose();
    }
  const M3 W = skew(f.omega), Wd = skew(f.omega_dot);
  const V3 a = J * qdd + h + 2 * W * (J * qd) + (Wd + W * W) * X + f.a0;
  R += p.mass * J.transpose() * a;
  if (!K) return;
  const Mat3N A = Dqdd + 2 * W * Dqd + (Wd + W * W) * J;
  *K += p.mass * (J.transpose() * A);
  if (p.curved)
    for (int i = 0; i < 3; ++i) *K += p.mass * a[i] * p.H[i];
  *C += 2 * p.mass * J.transpose() * (Dqd + W * J);
  *M += p.mass * J.transpose() * J;
}

// Shape functions and section data at one Gauss point.
struct GaussPoint {
  double weight;  // quadrature weight times element length, m
  double theta;   // built-in pitch (pretwist), rad
  Row dNu, dNv, ddNv, dNw, ddNw, Nphi, dNphi;
  std::vector<MassPoint> masses;
};


Mat sym2(const Row& a, const Row& b) { return a.transpose() * b + b.transpose() * a; }

class NonlinearBeam final : public rk::Element {
 public:
  static rk::ParamList params() {
    return {
        rk::node_names("nodes", "end nodes A and B (six-DOF); the elastic axis runs straight from A to B").size(2),
        rk::real("EA", "N", "axial stiffness").positive(),
        rk::real("EI_flap", "N m^2", "flapwise bending stiffness (deflection normal to the chord, along the section's zeta axis)").positive(),
        rk::real("EI_lag", "N m^2", "lagwise (chordwise) bending stiffness about the tension centre (deflection along the chord)").positive(),
        rk::real("GJ", "N m^2", "torsional stiffness").positive(),
        rk::real("m", "kg/m", "mass per unit length").non_negative().def(0.0),
        rk::real("km1", "m", "flapwise mass radius of gyration: integral of rho zeta^2 over the section = m km1^2").non_negative().def(0.0),
        rk::real("km2", "m", "chordwise mass radius of gyration about the mass centre: integral of rho (eta - eg)^2 = m km2^2")
            .non_negative()
            .def(0.0),
        rk::real("eg", "m", "mass centre offset from the elastic axis along the chord (local eta, positive toward +y at zero pitch)").def(0.0),
        rk::real("ea", "m", "tension centre offset from the elastic axis along the chord (local eta)").def(0.0),
        rk::reals("twist", "rad", "built-in pitch of the section at A and at B, linear in between (pretwist); positive nose up about +x")
            .size(2)
            .def(std::vector<double>{0.0, 0.0}),
        rk::reals("zaxis", "1", "approximate direction of the section's zeta axis at zero pitch (element axes); its part normal to the beam is used")
            .size(3)
            .def(std::vector<double>{0, 0, 1}),
    };
  }

  NonlinearBeam(const rk::Params& p, const rk::BuildContext& ctx) : nodes_(p.texts("nodes")) {
    const rk::NodeInfo& a = ctx.node(nodes_[0]);
    const rk::NodeInfo& b = ctx.node(nodes_[1]);
    if (a.kind != rk::NodeKind::six_dof || b.kind != rk::NodeKind::six_dof) throw rk::Error("both end nodes must be six-DOF nodes");
    V3 x = b.position - a.position;
    const double l = x.norm();
    if (l == 0.0) throw rk::Error(fmt::format("nodes '{}' and '{}' coincide: the beam has zero length", nodes_[0], nodes_[1]));
    // Direction cosines below 1e-12 are the round-off of a rotated copy's node positions (a
    // blade at another azimuth): dropping them gives every copy the reference blade's exact
    // axes, so no DOF picks up round-off-sized couplings (e.g. a massless twist DOF a 1e-17 mass).
    auto clean = [](V3 v) {
      for (int i = 0; i < 3; ++i)
        if (std::abs(v[i]) < 1e-12 * v.norm()) v[i] = 0.0;
      return v.normalized();
    };
    x = clean(x / l);
    V3 z(p.reals("zaxis").data());
    z -= z.dot(x) * x;
    if (z.norm() < 1e-8) throw rk::Error("'zaxis' is parallel to the beam; give a direction across it");
    z = clean(z);
    z = (z - z.dot(x) * x).normalized();
    Lambda_.row(0) = x, Lambda_.row(1) = z.cross(x), Lambda_.row(2) = z;
    const V3 origin = Lambda_ * a.position;  // node A from the frame origin, element axes

    EA_ = p.real("EA"), EIf_ = p.real("EI_flap"), EIl_ = p.real("EI_lag"), GJ_ = p.real("GJ"), ea_ = p.real("ea");
    const double m = p.real("m"), k1 = p.real("km1"), k2 = p.real("km2"), eg = p.real("eg");
    const double thA = p.reals("twist")[0], thB = p.reals("twist")[1];
    // Section mass as four equal points with the section's mass, first and second moments
    // (eta, zeta about the elastic axis): the kinetic terms are quadratic in (eta, zeta), so these
    // moments are all that enter. One point when the section has no size.
    std::vector<std::array<double, 3>> section;  // fraction, eta, zeta
    if (k1 == 0.0 && k2 == 0.0) {
      section.push_back({1.0, eg, 0.0});
    } else {
      const double d2 = std::sqrt(2.0) * k2, d1 = std::sqrt(2.0) * k1;
      section = {{0.25, eg + d2, 0.0}, {0.25, eg - d2, 0.0}, {0.25, eg, d1}, {0.25, eg, -d1}};
    }

    // 5-point Gauss on [0, 1]: exact for the degree-8 polynomials of the strain energy.
    static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
    static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665, 0.2369268850561891};
    for (int g = 0; g < 5; ++g) {
      const double s = 0.5 * (1 + gx[g]), s2 = s * s, s3 = s2 * s;
      GaussPoint gp;
      gp.weight = 0.5 * gw[g] * l;
      gp.theta = thA + (thB - thA) * s;
      // Axial: cubic Lagrange at 0, 1/3, 2/3, 1.
      Row Nu = Row::Zero();
      Nu[uA] = -4.5 * s3 + 9 * s2 - 5.5 * s + 1, Nu[u1] = 13.5 * s3 - 22.5 * s2 + 9 * s;
      Nu[u2] = -13.5 * s3 + 18 * s2 - 4.5 * s, Nu[uB] = 4.5 * s3 - 4.5 * s2 + s;
      gp.dNu.setZero();
      gp.dNu[uA] = (-13.5 * s2 + 18 * s - 5.5) / l, gp.dNu[u1] = (40.5 * s2 - 45 * s + 9) / l;
      gp.dNu[u2] = (-40.5 * s2 + 36 * s - 4.5) / l, gp.dNu[uB] = (13.5 * s2 - 9 * s + 1) / l;
      // Bending: cubic Hermite; v' = rz, w' = -ry at the nodes.
      const double H[4] = {1 - 3 * s2 + 2 * s3, l * (s - 2 * s2 + s3), 3 * s2 - 2 * s3, l * (s3 - s2)};
      const double dH[4] = {(-6 * s + 6 * s2) / l, 1 - 4 * s + 3 * s2, (6 * s - 6 * s2) / l, 3 * s2 - 2 * s};
      const double ddH[4] = {(-6 + 12 * s) / (l * l), (-4 + 6 * s) / l, (6 - 12 * s) / (l * l), (6 * s - 2) / l};
      Row Nv = Row::Zero(), Nw = Row::Zero();
      gp.dNv.setZero(), gp.ddNv.setZero(), gp.dNw.setZero(), gp.ddNw.setZero();
      const int vd[4] = {vA, tzA, vB, tzB}, wd[4] = {wA, tyA, wB, tyB};
      const double wsign[4] = {1, -1, 1, -1};
      for (int k = 0; k < 4; ++k) {
        Nv[vd[k]] = H[k], gp.dNv[vd[k]] = dH[k], gp.ddNv[vd[k]] = ddH[k];
        Nw[wd[k]] = wsign[k] * H[k], gp.dNw[wd[k]] = wsign[k] * dH[k], gp.ddNw[wd[k]] = wsign[k] * ddH[k];
      }
      // Torsion: quadratic Lagrange at 0, 1/2, 1.
      gp.Nphi.setZero(), gp.dNphi.setZero();
      gp.Nphi[txA] = 2 * s2 - 3 * s + 1, gp.Nphi[phim] = -4 * s2 + 4 * s, gp.Nphi[txB] = 2 * s2 - s;
      gp.dNphi[txA] = (4 * s - 3) / l, gp.dNphi[phim] = (-8 * s + 4) / l, gp.dNphi[txB] = (4 * s - 1) / l;

      // Section rotation vector to first order, Theta = (phi, -w', v'); a section point at
      // offset c0 moves to c0 + Theta x c0 + 1/2 Theta x (Theta x c0) (second order).
      Mat3N NT;
      NT.row(0) = gp.Nphi, NT.row(1) = -gp.dNw, NT.row(2) = gp.dNv;
      Mat3N Lea = Mat3N::Zero();
      Lea.row(0) = Nu, Lea.row(1) = Nv, Lea.row(2) = Nw;
      const V3 a0(0, std::cos(gp.theta), std::sin(gp.theta)), b0(0, -std::sin(gp.theta), std::cos(gp.theta));
      if (m > 0)
        for (const auto& [frac, eta, zeta] : section) {
          MassPoint mp;
          mp.mass = m * frac * gp.weight;
          const V3 c0 = eta * a0 + zeta * b0;
          mp.X0 = origin + V3(s * l, 0, 0) + c0;
          mp.L = Lea - skew(c0) * NT;
          mp.curved = c0.norm() > 0;
          for (int i = 0; i < 3; ++i) {
            // Quadratic part, component i: 1/2 Theta^T Q_i Theta, Q_i = sym(e_i c0^T) - c0_i I.
            M3 Q = -c0[i] * M3::Identity();
            Q.row(i) += 0.5 * c0.transpose();
            Q.col(i) += 0.5 * c0;
            mp.H[i] = NT.transpose() * Q * NT;
          }
          gp.masses.push_back(std::move(mp));
        }
      gauss_.push_back(std::move(gp));
    }
    T_.setIdentity();
    for (int k = 0; k < 4; ++k) T_.block<3, 3>(3 * k, 3 * k) = Lambda_;
  }

  std::vector<std::string> node_names() const override { return nodes_; }
  int internal_state_count() const override { return 3; }

  void evaluate(const rk::ElementState& st, rk::ElementResult& r) const override {
    const Vec q = T_ * st.q, qd = T_ * st.qd, qdd = T_ * st.qdd;
    const Motion f{Lambda_ * st.frame.omega, Lambda_ * st.frame.omega_dot, Lambda_ * st.frame.origin_acceleration};
    const bool jac = r.want_jacobians;
    Vec R = Vec::Zero();
    Mat K = Mat::Zero(), C = Mat::Zero(), M = Mat::Zero();
    for (const auto& g : gauss_) {
      // Strains of the elastic axis: stretch, chordwise and flapwise bending, torsion.
      const double up = g.dNu.dot(q), vp = g.dNv.dot(q), wp = g.dNw.dot(q), vpp = g.ddNv.dot(q), wpp = g.ddNw.dot(q);
      const double phi = g.Nphi.dot(q), phip = g.dNphi.dot(q);
      const double c = std::cos(g.theta + phi), s = std::sin(g.theta + phi);
      const double eps = up + 0.5 * (vp * vp + wp * wp);
      const double kc = vpp * c + wpp * s, kf = wpp * c - vpp * s, kx = phip + wpp * vp;
      const Row Geps = g.dNu + vp * g.dNv + wp * g.dNw;
      const Row Gkc = c * g.ddNv + s * g.ddNw + kf * g.Nphi;
      const Row Gkf = c * g.ddNw - s * g.ddNv - kc * g.Nphi;
      const Row Gkx = g.dNphi + vp * g.ddNw + wpp * g.dNv;
      // Section resultants from W = EA/2 (eps - ea kc)^2 + EI_lag/2 kc^2 + EI_flap/2 kf^2 + GJ/2 kx^2.
      const double Nx = EA_ * (eps - ea_ * kc);
      const double Mc = -ea_ * Nx + EIl_ * kc, Mf = EIf_ * kf, Mx = GJ_ * kx;
      R += g.weight * (Nx * Geps + Mc * Gkc + Mf * Gkf + Mx * Gkx).transpose();
      if (jac) {
        const Row Gt = Geps - ea_ * Gkc;  // d(eps - ea kc)/dq
        K += g.weight * (EA_ * Gt.transpose() * Gt + EIl_ * Gkc.transpose() * Gkc + EIf_ * Gkf.transpose() * Gkf +
                         GJ_ * Gkx.transpose() * Gkx);
        const Mat Heps = g.dNv.transpose() * g.dNv + g.dNw.transpose() * g.dNw;
        const Mat Hkc = -s * sym2(g.ddNv, g.Nphi) + c * sym2(g.ddNw, g.Nphi) - kc * g.Nphi.transpose() * g.Nphi;
        const Mat Hkf = -s * sym2(g.ddNw, g.Nphi) - c * sym2(g.ddNv, g.Nphi) - kf * g.Nphi.transpose() * g.Nphi;
        const Mat Hkx = sym2(g.ddNw, g.dNv);
        K += g.weight * (Nx * Heps + Mc * Hkc + Mf * Hkf + Mx * Hkx);
      }
      for (const auto& mp : g.masses) point_inertia(mp, f, q, qd, qdd, R, jac ? &K : nullptr, &C, &M);
    }
    r.residual = T_.transpose() * R;
    if (jac) {
      r.K = T_.transpose() * K * T_;
      r.C = T_.transpose() * C * T_;
      r.M = T_.transpose() * M * T_;
    }
  }

 private:
  std::vector<std::string> nodes_;
  M3 Lambda_;  // rows: element axes in the instance's axes
  Mat T_;      // instance DOFs -> element DOFs
  double EA_, EIf_, EIl_, GJ_, ea_;
  std::vector<GaussPoint> gauss_;
};

// A two-element blade with precone, pretwist and section offsets, in a spinning rotor frame.
const char* example = R"(
[[subsystems]]
name = "rotor"
kind = "rotor"
omega = 30.0
[[subsystems.nodes]]
name = "hub"
[[subsystems.constraints]]
type = "fix"
node = "hub"
[[subsystems.primitives]]
name = "blade"
[[subsystems.primitives.nodes]]
name = "mid"
position = [2.0, 0.0, 0.07]
[[subsystems.primitives.nodes]]
name = "tip"
position = [4.0, 0.0, 0.14]
[[subsystems.primitives.elements]]
type = "nonlinear_beam"
nodes = ["hub", "mid"]
EA = 2.0e8
EI_flap = 2.0e5
EI_lag = 1.5e6
GJ = 1.0e5
m = 10.0
km1 = 0.01
km2 = 0.08
eg = 0.02
ea = 0.01
twist = [0.1, 0.05]
[[subsystems.primitives.elements]]
type = "nonlinear_beam"
nodes = ["mid", "tip"]
EA = 2.0e8
EI_flap = 2.0e5
EI_lag = 1.5e6
GJ = 1.0e5
m = 10.0
km1 = 0.01
km2 = 0.08
eg = 0.02
ea = 0.01
twist = [0.05, 0.0]
[[analyses]]
type = "static"
[[analyses]]
type = "eigen"
damped = true
modes = 6
)";

}  // namespace

ROTORKIT_PLUGIN("nonlinear_beam", "1.0.0") {
  registry.add<rk::Element, NonlinearBeam>(
      {"nonlinear_beam",
       "moderate-rotation blade beam (Hodges-Dowell second order), 15 DOFs with 3 internal, inertia in the rotating frame",
       NonlinearBeam::params(), example});
}

// Free-flight trim of a helicopter with its rotors (examples/simple_helicopter) against the
// textbook trim equations, written out here: the six-degree-of-freedom equilibrium of the vehicle
// (Padfield, Helicopter Flight Dynamics, 2nd ed. 2007, ch. 4.2: forces and moments about the cg
// from the main rotor, the tail rotor, the fuselage drag and the weight) with each rotor's mean
// loads from quasi-steady strip theory (Johnson, Helicopter Theory, 1980, ch. 5: small angles,
// cl = a alpha, constant cd0, uniform Glauert inflow, rigid blades flapping about a hinge at the
// centre, first-harmonic flapping by harmonic balance, no reverse flow), integrated by quadrature
// (the closed forms' own integrals, without their algebra).
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

#include "flap_theory.hpp"

namespace {

constexpr double pi = std::numbers::pi;
constexpr double rho = 1.225, g = 9.81;

// ---- the textbook rotor: strip theory by quadrature ----------------------------------------

struct RotorSpec {
  int blades = 4;
  double R = 8.18, omega = 27.0, chord = 0.53, a = 5.73, cd0 = 0.008, r0 = 0.2;
  double twist0 = 0.0, twist_slope = 0.0;  // built-in pitch theta_b(r) = twist0 + twist_slope r, r = x/R
  bool flapping = true;                    // rigid blades on a flap hinge at the centre (e = 0), else rigid in flap
  double mass_per_length = 13.9;           // kg/m, uniform, from the centre to the tip
  double first_moment() const { return mass_per_length * R * R / 2; }
  double second_moment() const { return mass_per_length * R * R * R / 3; }
};

struct RotorMean {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // the air's force on the rotor, shaft axes, N
  double torque = 0.0;                              // Q: the air's moment on the rotor about the shaft is -Q, N m
  Eigen::Vector3d moment = Eigen::Vector3d::Zero(); // the air's moment on the blades about the hub, shaft axes, N m
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();   // beta0, beta1c, beta1s (rad)
  double lambda_i = 0.0;
};

// The rotor's mean loads in air velocity W (relative to the hub, shaft axes: x over the tail at
// psi = 0, z the shaft, rotation counter-clockwise about z) with induced velocity v_i (down
// through the disk), at controls theta0, theta1c, theta1s, gravity g_s (shaft axes) on the
// flapping blades. Section at r, azimuth psi (e_r radial, e_t the direction of motion):
//   U_T = Omega r R + W_x sin psi - W_y cos psi,
//   U_P = v_i - W_z + r R Omega beta' + beta (W_x cos psi + W_y sin psi),
//   F_z = rho c / 2 a (theta U_T^2 - U_P U_T),  F_x = rho c / 2 (a (theta U_P U_T - U_P^2) + cd0 U_T^2),
//   force on the blade F_z e_z - beta F_z e_r - F_x e_t, torque Q = int r R F_x.
// Flapping (e = 0, nu = 1): I Omega^2 (beta'' + beta) = M_aero - S (g_z... ) by harmonic balance of
// the mean and first harmonics; the weight's moment about the hinge is S g . (e_z - beta e_r).
struct StripRotor {
  RotorSpec s;
  std::vector<double> rx, rw;  // radial nodes (r/R) and weights
  static constexpr int N = 72; // azimuth points: exact for the integrands' low harmonics

  explicit StripRotor(RotorSpec spec) : s(spec) {
    const rk::flap_theory::GaussRule g = rk::flap_theory::gauss_legendre(24);
    for (Eigen::Index i = 0; i < g.x.size(); ++i) {
      rx.push_back(s.r0 + (1 - s.r0) * (g.x[i] + 1) / 2);
      rw.push_back((1 - s.r0) / 2 * g.w[i]);
    }
  }

  // The blade's loads over one revolution at flapping beta; `moment`: the aerodynamic and weight
  // flap moments' mean and first harmonics (the harmonic-balance residuals).
  void integrate(const Eigen::Vector3d& W, double vi, const Eigen::Vector3d& gs, const Eigen::Vector3d& th, const Eigen::Vector3d& beta,
                 RotorMean& out, Eigen::Vector3d& moment) const {
    out.force.setZero(), out.torque = 0.0, out.moment.setZero(), moment.setZero();
    const double OR = s.omega * s.R;
    for (int k = 0; k < N; ++k) {
      const double psi = 2 * pi * k / N, c = std::cos(psi), sn = std::sin(psi);
      const double b = beta[0] + beta[1] * c + beta[2] * sn, db = -beta[1] * sn + beta[2] * c;  // beta, d beta / d psi
      const Eigen::Vector3d er(c, sn, 0.0), et(-sn, c, 0.0), ez = Eigen::Vector3d::UnitZ();
      double Mf = 0.0;
      for (std::size_t i = 0; i < rx.size(); ++i) {
        const double r = rx[i], dr = rw[i] * s.R;
        const double cb = std::cos(b), sb = std::sin(b);
        const double UT = OR * r * cb + W.x() * sn - W.y() * c;
        const double UP = (vi - W.z()) * cb + r * OR * db + sb * (W.x() * c + W.y() * sn);
        const double theta = th[0] + s.twist0 + s.twist_slope * r + th[1] * c + th[2] * sn;
        const double Fz = 0.5 * rho * s.chord * s.a * (theta * UT * UT - UP * UT);
        const double Fx = 0.5 * rho * s.chord * (s.a * (theta * UP * UT - UP * UP) + s.cd0 * UT * UT);
        const Eigen::Vector3d f = Fz * (cb * ez - sb * er) - Fx * et;
        out.force += f * dr;
        out.moment += (r * s.R * (cb * er + sb * ez)).cross(f) * dr;
        out.torque += r * s.R * Fx * dr;
        Mf += r * s.R * Fz * dr;
      }
      Mf += s.first_moment() * gs.dot(std::cos(b) * ez - std::sin(b) * er);
      // Less the inertial moment I Omega^2 (beta'' + sin beta cos beta) of the rigid blade.
      const double ddb = -beta[1] * c - beta[2] * sn;
      Mf -= s.second_moment() * s.omega * s.omega * (ddb + 0.5 * std::sin(2 * b));
      moment += Eigen::Vector3d(1.0, 2 * c, 2 * sn) * Mf / N;
    }
    out.force *= static_cast<double>(s.blades) / N;
    out.moment *= static_cast<double>(s.blades) / N;
    out.torque *= static_cast<double>(s.blades) / N;
  }

  // Flapping by harmonic balance and the Glauert inflow consistent with the thrust.
  RotorMean solve(const Eigen::Vector3d& W, const Eigen::Vector3d& gs, const Eigen::Vector3d& th) const {
    const double OR = s.omega * s.R, A = pi * s.R * s.R;
    const double mu = std::hypot(W.x(), W.y()) / OR, muz = -W.z() / OR;  // muz: free stream down through the disk
    RotorMean m;
    double li = 0.05;
    for (int it = 0; it < 200; ++it) {
      const double vi = li * OR;
      Eigen::Vector3d beta = Eigen::Vector3d::Zero();
      if (s.flapping) {
        // The flap equation's mean and first harmonics (aerodynamic, weight and inertial moments
        // about the hinge) vanish: Newton with a difference Jacobian from the last beta.
        auto residual = [&](const Eigen::Vector3d& bt) {
          RotorMean tmp;
          Eigen::Vector3d mom;
          integrate(W, vi, gs, th, bt, tmp, mom);
          return mom;
        };
        beta = m.beta;
        for (int n = 0; n < 20; ++n) {
          const Eigen::Vector3d e0 = residual(beta);
          Eigen::Matrix3d J;
          for (int j = 0; j < 3; ++j) J.col(j) = (residual(beta + 1e-6 * Eigen::Vector3d::Unit(j)) - e0) / 1e-6;
          const Eigen::Vector3d step = J.lu().solve(e0);
          beta -= step;
          if (step.norm() < 1e-13) break;
        }
      }
      Eigen::Vector3d mom;
      integrate(W, vi, gs, th, beta, m, mom);
      m.beta = beta;
      const double CT = m.force.z() / (rho * A * OR * OR);
      // Glauert: li sqrt(mu^2 + (muz + li)^2) = CT / 2, by Newton from the current li.
      double l = li;
      for (int n = 0; n < 50; ++n) {
        const double q = std::sqrt(mu * mu + (muz + l) * (muz + l));
        const double f = l * q - CT / 2, df = q + l * (muz + l) / q;
        l -= f / df;
      }
      const bool done = std::abs(l - li) < 1e-14;
      li = 0.5 * (li + l);  // damped: the thrust moves with the inflow
      if (done) break;
    }
    m.lambda_i = li;
    return m;
  }
};

// ---- the textbook vehicle -----------------------------------------------------------------

struct Vehicle {
  double V = 30.0;                      // flight speed, level, toward -x (x aft, y right, z up)
  double m_airframe = 6800.0, f = 2.0;  // kg; flat-plate drag area, m^2
  double h = 1.8, l_tail = 9.9;         // main hub above the cg; tail hub aft of it, m
  StripRotor main{[] {
    RotorSpec r;
    r.twist0 = 0.209440, r.twist_slope = -0.069813 - 0.209440;  // 12 deg at the centre to -4 deg at the tip
    return r;
  }()};
  StripRotor tail{[] {
    RotorSpec r;
    r.R = 1.68, r.omega = 135.0, r.chord = 0.25, r.r0 = 0.3 / 1.68, r.flapping = false, r.mass_per_length = 0.0;
    return r;
  }()};

  double main_blade_mass() const { return main.s.mass_per_length * main.s.R; }
  double mass() const { return m_airframe + main.s.blades * main_blade_mass(); }

  // Attitude: body axes = heading axes turned by roll about x, then pitch about y (the model's
  // [global_frame] convention); A maps body to heading axes, v_body = A^T v_heading.
  static Eigen::Matrix3d attitude(double pitch, double roll) {
    return (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
  }

  struct Loads {
    RotorMean main, tail;
    Eigen::Matrix<double, 6, 1> residual;  // net force (N) and moment about the cg (N m), body axes
  };

  // x = (collective, cyclic_cos, cyclic_sin, tail collective, pitch, roll).
  Loads loads(const Eigen::Matrix<double, 6, 1>& x) const {
    const Eigen::Matrix3d A = attitude(x[4], x[5]);
    const Eigen::Vector3d Vb = A.transpose() * Eigen::Vector3d(-V, 0.0, 0.0), gb = A.transpose() * Eigen::Vector3d(0.0, 0.0, -g);
    const Eigen::Vector3d W = -Vb;  // the air's velocity relative to the vehicle
    Loads L;
    // Main rotor: shaft axes are the body axes.
    L.main = main.solve(W, gb, Eigen::Vector3d(x[0], x[1], x[2]));
    // Tail rotor: shaft along body y; its axes x_T = x, y_T = -z, z_T = y.
    Eigen::Matrix3d T;  // columns: the tail's axes in body axes
    T.col(0) = Eigen::Vector3d::UnitX(), T.col(1) = -Eigen::Vector3d::UnitZ(), T.col(2) = Eigen::Vector3d::UnitY();
    L.tail = tail.solve(T.transpose() * W, T.transpose() * gb, Eigen::Vector3d(x[3], 0.0, 0.0));
    const Eigen::Vector3d Ftail = T * L.tail.force;
    // Fuselage drag: flat plate f in the flow normal to its (lateral) span axis.
    Eigen::Vector3d wn = W;
    wn.y() = 0.0;
    const Eigen::Vector3d D = 0.5 * rho * f * wn.norm() * wn;
    // The main rotor blades' weight acts at their mean mass centre, on the shaft, raised by coning.
    const double zb = h + main.s.first_moment() / main_blade_mass() * std::sin(L.main.beta[0]);
    const Eigen::Vector3d rM(0, 0, h), rT(l_tail, 0, 0), rB(0, 0, zb);
    const Eigen::Vector3d F = L.main.force + Ftail + D + mass() * gb;
    // Each rotor's mean moment on the airframe is the mean moment of the air and the weight on
    // its blades about its hub: their angular momentum is periodic, so the inertial moments'
    // mean is zero (hinged or not). For the main rotor that is the torque, tilted with the coned
    // and flapped blades (their in-plane loads act at height r beta), and no flap moment (at the
    // flap frequency 1/rev the first-harmonic flap moment vanishes).
    const Eigen::Vector3d M = rM.cross(L.main.force) + L.main.moment + rT.cross(Ftail) + T * L.tail.moment +
                              rB.cross(main.s.blades * main_blade_mass() * gb);
    L.residual << F, M;
    return L;
  }

  // Newton with a finite-difference Jacobian on the six unknowns.
  Eigen::Matrix<double, 6, 1> trim(Eigen::Matrix<double, 6, 1> x) const {
    const double Wt = mass() * g;
    Eigen::Matrix<double, 6, 1> scale;
    scale << Wt, Wt, Wt, Wt * h, Wt * h, Wt * h;
    for (int it = 0; it < 30; ++it) {
      const Eigen::Matrix<double, 6, 1> r = loads(x).residual.cwiseQuotient(scale);
      if (r.norm() < 1e-12) return x;
      Eigen::Matrix<double, 6, 6> J;
      for (int j = 0; j < 6; ++j) {
        Eigen::Matrix<double, 6, 1> xp = x;
        xp[j] += 1e-7;
        J.col(j) = (loads(xp).residual.cwiseQuotient(scale) - r) / 1e-7;
      }
      x -= J.lu().solve(r);
    }
    FAIL("the textbook trim did not converge");
    return x;
  }
};

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("free-flight trim of a helicopter with main and tail rotors against the textbook trim equations", "[trim]") {
  rk::testing::Session s;
  const std::string example = read_text(std::filesystem::path(ROTORKIT_SOURCE_DIR) / "examples/simple_helicopter/simple_helicopter.toml");
  for (const double V : rk::testing::sweep_points({30.0, 15.0, 45.0})) {
    std::string model = example;
    const std::string speed = "velocity = [-30.0, 0.0, 0.0]";
    REQUIRE(model.find(speed) != std::string::npos);
    model.replace(model.find(speed), speed.size(), fmt::format("velocity = [{}, 0.0, 0.0]", -V));
    // 10 deg azimuth steps instead of the example's 5 (half the cost; CI runs this under the
    // sanitizers too): the main rotor's flapping keeps its accuracy at second order, and the
    // massless tail rotor's period means stay exact for its loads' harmonics below 36/rev.
    const std::string step = "azimuth_step_deg = 5.0";
    REQUIRE(model.find(step) != std::string::npos);
    model.replace(model.find(step), step.size(), "azimuth_step_deg = 10.0");
    const auto out = s.run(model, fmt::format("helicopter_{}", V));
    const auto t = rk::testing::read_csv(out / "trim.csv");
    std::map<std::string, double> c;
    for (std::size_t r = 0; r < t.rows.size(); ++r) c[t.text(r, "quantity")] = t.number(r, "value");

    Vehicle v;
    v.V = V;
    Eigen::Matrix<double, 6, 1> x;
    x << c.at("control collective"), c.at("control cyclic_cos"), c.at("control cyclic_sin"), c.at("control tail_collective"), c.at("control pitch"),
        c.at("control roll");
    const Eigen::Matrix<double, 6, 1> ref = v.trim(x);
    const auto L = v.loads(ref);
    const char* names[6] = {"collective", "cyclic_cos", "cyclic_sin", "tail_collective", "pitch", "roll"};
    for (int i = 0; i < 6; ++i)
      WARN(fmt::format("V = {} m/s: {} {:.4f} deg (textbook {:.4f} deg, {:+.2f} %)", V, names[i], x[i] * 180 / pi, ref[i] * 180 / pi,
                       100 * (x[i] - ref[i]) / std::abs(ref[i])));
    WARN(fmt::format("textbook: main force [{:.1f}, {:.1f}, {:.1f}] N, moment [{:.1f}, {:.1f}] N m, torque {:.1f} N m, beta {:.4f} {:.4f} {:.4f}; "
                     "tail force [{:.1f}, {:.1f}, {:.1f}] N, moment [{:.1f}, {:.1f}] N m, torque {:.1f} N m",
                     L.main.force.x(), L.main.force.y(), L.main.force.z(), L.main.moment.x(), L.main.moment.y(), L.main.torque, L.main.beta[0],
                     L.main.beta[1], L.main.beta[2], L.tail.force.x(), L.tail.force.y(), L.tail.force.z(), L.tail.moment.x(), L.tail.moment.y(),
                     L.tail.torque));
    // Within 1 % of each value (measured: 0.02-0.64 %; the model's sections are exact, with the
    // inflow angle itself rather than its small-angle form, and its flapping has every harmonic),
    // except the lateral cyclic: 0.03 deg (measured 0.004-0.022 deg, 0.8-3.0 % of its 0.5-0.7 deg).
    // At e = 0 it only balances the small lateral flapping that coning and the lateral force leave,
    // where second-order section effects are a few hundredths of a degree.
    for (int i = 0; i < 6; ++i) {
      INFO(names[i]);
      CHECK(std::abs(x[i] - ref[i]) <= (i == 1 ? 0.03 * pi / 180 : 0.01 * std::abs(ref[i])));
    }
  }
}

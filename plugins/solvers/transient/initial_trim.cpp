// initial_trim: starting controls for a wind-tunnel trim from rigid-blade flapping theory
// (trim_estimate.hpp), with what the theory needs taken from the model:
// - the rotor (blades, speed, radius, air density and speed of sound) and its blade strips (each
//   aerosegment of blade 1: span station, width, chord; the root cut-out is where the first
//   segment starts) from System::aero_model();
// - the lift slope, zero-lift angle, cd0 and the lift slope's Mach dependence from the segment's
//   airloads model (static_coefficients at small angles), or from parameters;
// - the flap inertia I_beta and frequency nu from the flap DOF's diagonal mass and stiffness at
//   zero loads (nu^2 = K / (I_beta Omega^2): centrifugal stiffening, hinge offset and spring
//   together), the hinge offset from the flap DOF's node, or all three from parameters;
// - mu and mu_z from the hub's motion (System::aero_loads), the induced inflow from the rotor's
//   inflow model (asked at each strip and azimuth for the estimate's CT) or momentum theory;
// - how the controls set the blade pitch: at six azimuths the static solution at zero loads
//   (K dq = -R, then the same with each control perturbed; the pitch follows the controls
//   through the constraints and swashplate exactly) gives each segment's pitch, whose mean and
//   first harmonics per control make the pitch an affine function of the controls.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <rotorkit/aero_model.hpp>
#include <rotorkit/analysis.hpp>
#include <rotorkit/inflow.hpp>
#include <rotorkit/linear_solver.hpp>
#include <rotorkit/numerics/momentum.hpp>
#include <spdlog/spdlog.h>

#include "initial_trim.hpp"

namespace rk_time {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = 180.0 / pi;

const rk::Supercomponent& rotor_supercomponent(const rk::System& sys, const std::string& name, int& index) {
  const rk::AeroModel* aero = sys.aero_model();
  std::vector<int> rotors;
  if (aero)
    for (std::size_t i = 0; i < aero->supercomponents.size(); ++i) {
      const auto& sc = aero->supercomponents[i];
      if (sc.kind == rk::AeroKind::rotor && sc.airloads_model && !sc.components.empty() && (name.empty() || sc.name == name || sc.subsystem == name))
        rotors.push_back(static_cast<int>(i));
    }
  if (rotors.empty())
    throw rk::Error(name.empty() ? std::string("the initial trim estimate needs a rotor with airloads ([[subsystems.aero]] with an airloads model)")
                                 : fmt::format("the initial trim estimate found no rotor '{}' with airloads", name));
  if (rotors.size() > 1) throw rk::Error("the model has several rotors with airloads; name the one the estimate is for (rotor)");
  index = rotors.front();
  return aero->supercomponents[static_cast<std::size_t>(index)];
}

// A segment's pitch at the six azimuths, as mean and first harmonics (least squares).
using Harmonics = Eigen::Matrix<double, 3, Eigen::Dynamic>;

}  // namespace

rk::ParamList estimate_params() {
  return {
      rk::text("flap_dof", "the flap DOF of a blade (\"flap_b1.ry\": beta = -ry; a scalar DOF: beta = q); \"\": the DOF of the flap harmonic targets")
          .def(std::string("")),
      rk::text("blade", "flap inertia, frequency and hinge offset: model (the flap DOF's mass and stiffness at zero loads, its node's radius) "
                        "or parameters (lock_number, flap_frequency, hinge_offset)")
          .one_of({"model", "parameters"})
          .def(std::string("model")),
      rk::real("lock_number", "1", "Lock number rho a c R^4 / I_beta, c the mean chord (blade = parameters)").positive().def(8.0),
      rk::real("flap_frequency", "1", "rotating flap frequency per rev (blade = parameters)").positive().def(1.0),
      rk::real("hinge_offset", "1", "flap hinge offset over R (blade = parameters, or a scalar flap DOF)").non_negative().below(1.0).def(0.0),
      rk::text("airfoil", "lift slope, zero-lift angle and cd0: model (the segments' airloads model at small angles) or parameters")
          .one_of({"model", "parameters"})
          .def(std::string("model")),
      rk::real("lift_slope", "1/rad", "lift-curve slope a (airfoil = parameters)").positive().def(5.73),
      rk::real("cd0", "1", "profile drag coefficient (airfoil = parameters)").non_negative().def(0.01),
      rk::text("compressibility", "lift slope against Mach number: model (the airloads model's), prandtl_glauert (a / sqrt(1 - M^2)) or none")
          .one_of({"model", "prandtl_glauert", "none"})
          .def(std::string("model")),
      rk::text("tip_loss", "model (Prandtl's factor when the airloads model has tip_loss on), prandtl, factor (no lift outboard of "
                           "tip_loss_factor R) or none")
          .one_of({"model", "prandtl", "factor", "none"})
          .def(std::string("model")),
      rk::real("tip_loss_factor", "1", "B: no lift outboard of B R (tip_loss = factor)").positive().max(1.0).def(0.97),
      rk::text("inflow", "induced inflow: model (the rotor's inflow model at the estimate's thrust), uniform (Glauert momentum theory) "
                         "or drees (momentum with Drees' linear variation)")
          .one_of({"model", "uniform", "drees"})
          .def(std::string("model")),
      rk::flag("reverse_flow", "lift with |u_T| u_T in the reverse-flow region (false: u_T^2, the classical theory)").def(true),
      rk::integer("azimuths", "1", "azimuths of the harmonic balance and the period means").min(8).max(720).def(36L),
  };
}

TrimEstimate estimate_trim(const rk::System& sys, const rk::Params& p, const std::vector<int>& moved, const std::vector<Target>& targets,
                           const std::string& rotor_name) {
  TrimEstimate est;
  int sc_index = 0;
  const rk::Supercomponent& sc = rotor_supercomponent(sys, rotor_name, sc_index);
  const rk::AeroComponent& blade = sc.components.front();
  const double R = sc.radius, omega = sc.omega;
  if (!(R > 0.0) || !(omega > 0.0)) throw rk::Error(fmt::format("the initial trim estimate needs rotor '{}' turning with a radius", sc.name));
  est.rotor = sc.name, est.radius = R, est.omega = omega, est.density = sc.air_density;
  estimate::Rotor& rot = est.model;
  rot.blades = sc.blades;
  for (const auto& seg : blade.segments) rot.strips.push_back({seg.acp.r / R, seg.width() / R, seg.acp.chord / R, 0.0});

  // The section: the airloads model at small angles, or the parameters.
  const rk::Airloads& air = *sc.airloads_model;
  double alpha0 = 0.0;
  if (p.text("airfoil") == "model") {
    const double d = 0.01;
    rot.lift_slope = (air.static_coefficients(d, 0.0).cl - air.static_coefficients(-d, 0.0).cl) / (2 * d);
    if (!(rot.lift_slope > 0.0)) throw rk::Error(fmt::format("rotor '{}': its airloads model gives no positive lift slope at zero Mach number; "
                                                             "give airfoil = \"parameters\" with lift_slope and cd0", sc.name));
    alpha0 = -air.static_coefficients(0.0, 0.0).cl / rot.lift_slope;
    rot.cd0 = air.static_coefficients(alpha0, 0.0).cd;
    est.notes.push_back(fmt::format("lift slope {:.4g}/rad, zero-lift angle {:.3g} deg, cd0 {:.4g} from {}", rot.lift_slope, alpha0 * deg, rot.cd0,
                                    sc.airloads));
  } else {
    rot.lift_slope = p.real("lift_slope"), rot.cd0 = p.real("cd0");
  }
  const std::string& comp = p.text("compressibility");
  if (comp == "prandtl_glauert") {
    const double a0 = rot.lift_slope;
    rot.slope_at_mach = [a0](double m) { return a0 / std::sqrt(1.0 - std::min(m * m, 0.95 * 0.95)); };
  } else if (comp == "model") {
    // The airloads model's slope at Mach 0, 0.05, ..., 0.95, interpolated (the last held beyond).
    std::vector<double> slope;
    for (int k = 0; k <= 19; ++k) {
      const double m = 0.05 * k, d = 0.01;
      slope.push_back((air.static_coefficients(alpha0 + d, m).cl - air.static_coefficients(alpha0 - d, m).cl) / (2 * d));
    }
    if (std::abs(slope.back() / slope.front() - 1.0) > 1e-9)
      rot.slope_at_mach = [slope](double m) {
        const double x = std::clamp(m / 0.05, 0.0, 19.0);
        const auto k = std::min<std::size_t>(static_cast<std::size_t>(x), 18);
        return slope[k] + (x - static_cast<double>(k)) * (slope[k + 1] - slope[k]);
      };
    if (p.text("airfoil") == "parameters" && rot.slope_at_mach) {
      const double scale = rot.lift_slope / slope.front();
      rot.slope_at_mach = [f = rot.slope_at_mach, scale](double m) { return scale * f(m); };
    }
  }
  const std::string& tip = p.text("tip_loss");
  if (tip == "prandtl" || (tip == "model" && sc.airloads_params.values().count("tip_loss") && sc.airloads_params.flag("tip_loss")))
    rot.tip_loss = estimate::TipLoss::prandtl;
  else if (tip == "factor")
    rot.tip_loss = estimate::TipLoss::factor, rot.tip_factor = p.real("tip_loss_factor");
  rot.reverse_flow = p.flag("reverse_flow");
  {
    double area = 0.0, span = 0.0;
    for (const auto& s : blade.segments) area += s.acp.chord * s.width(), span += s.width();
    rot.solidity = sc.blades * (area / span) / (pi * R);  // as the kernel's rotor loads
    rot.chord_ref = area / span / R;
  }

  // The controls' effect on the pitch, and the flight condition: static solutions at zero loads.
  const auto controls = sys.controls();
  Eigen::VectorXd u0(static_cast<Eigen::Index>(controls.size()));
  for (std::size_t i = 0; i < controls.size(); ++i) u0[static_cast<Eigen::Index>(i)] = controls[i].value;
  const int m = static_cast<int>(moved.size());
  const double h = 1e-3;
  std::vector<std::shared_ptr<const rk::System>> perturbed;
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd u = u0;
    u[moved[static_cast<std::size_t>(j)]] += h;
    perturbed.push_back(sys.at_controls(u));
  }
  const int samples = 6, ns = static_cast<int>(blade.segments.size());
  Eigen::MatrixXd A(samples, 3);
  std::vector<Eigen::MatrixXd> theta(static_cast<std::size_t>(m + 1), Eigen::MatrixXd(samples, ns));
  rk::SparseLU lu;
  double mu = 0.0, mu_z = 0.0;
  Eigen::SparseMatrix<double> K0, M0;
  auto pitch_at = [&](const rk::System& s, const rk::SystemState& st, Eigen::MatrixXd& out, int row, double* psi) {
    rk::AeroLoads loads;
    s.aero_loads(st, loads);
    for (const auto& a : loads.acps)
      if (a.supercomponent == sc_index && a.component == 0) out(row, a.segment) = a.kinematics.input.theta, *psi = a.psi;
    for (const auto& r : loads.rotors)
      if (r.supercomponent == sc_index) mu = r.mu, mu_z = r.mu_z;
  };
  for (int k = 0; k < samples; ++k) {
    rk::SystemState st;
    st.resize(sys.size());
    st.time = 2 * pi * k / (samples * omega), st.load_scale = 0.0;
    Eigen::VectorXd res;
    rk::SystemJacobians J;
    sys.jacobians(st, res, J);
    if (k == 0) K0 = J.K, M0 = J.M;
    if (!lu.factorize(J.K))
      throw rk::Error("the initial trim estimate cannot tell how the controls set the blade pitch: the stiffness at zero loads is singular "
                      "(a DOF with no stiffness); start trim from the model's controls (start = \"model\")");
    st.q = -lu.solve(res);
    double psi = 0.0;
    pitch_at(sys, st, theta[0], k, &psi);
    A.row(k) << 1.0, std::cos(psi), std::sin(psi);
    for (int j = 0; j < m; ++j) {
      rk::SystemState sj = st;
      perturbed[static_cast<std::size_t>(j)]->residual(st, res);
      sj.q -= lu.solve(res);
      pitch_at(*perturbed[static_cast<std::size_t>(j)], sj, theta[static_cast<std::size_t>(j + 1)], k, &psi);
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> fit(A);
  const Eigen::MatrixXd base = fit.solve(theta[0]);  // 3 x segments
  Eigen::MatrixXd D(3, m);                            // d(theta0, theta1c, theta1s) / du, mean over the segments
  for (int j = 0; j < m; ++j) D.col(j) = ((fit.solve(theta[static_cast<std::size_t>(j + 1)]) - base) / h).rowwise().mean();
  for (int i = 0; i < ns; ++i) rot.strips[static_cast<std::size_t>(i)].pitch = base(0, i) - alpha0;
  const estimate::Pitch base_cyclic{0.0, base.row(1).mean(), base.row(2).mean()};
  est.condition = {mu, mu_z, omega * R / sc.speed_of_sound};

  // The blade's flap inertia, frequency and hinge offset.
  std::string flap = p.text("flap_dof");
  for (const auto& t : targets)
    if (t.harmonic && flap.empty()) flap = t.quantity;
  double sign = 1.0, phase = 0.0;
  if (!flap.empty()) {
    const auto& labels = sys.dof_labels();
    const auto it = std::find(labels.begin(), labels.end(), flap);
    if (it == labels.end()) throw rk::Error(fmt::format("the initial trim estimate's flap DOF '{}' is not an independent DOF of the model", flap));
    const int d = static_cast<int>(it - labels.begin());
    const std::string node = flap.substr(0, flap.rfind('.')), dof = flap.substr(flap.rfind('.') + 1);
    if (dof != "ry" && dof != "q")
      throw rk::Error(fmt::format("the initial trim estimate's flap DOF '{}' must be a rotation about a blade's y axis (ry, beta = -ry) or a scalar "
                                  "flap angle (q)", flap));
    sign = dof == "ry" ? -1.0 : 1.0;
    for (const auto& b : sys.blade_dofs())
      if (b.index == d)
        for (const auto& c : sc.components)
          if (c.blade == b.blade) phase = c.azimuth_offset;
    if (p.text("blade") == "model") {
      const double Ib = M0.coeff(d, d), Kb = K0.coeff(d, d);
      if (!(Ib > 0.0) || !(Kb > 0.0))
        throw rk::Error(fmt::format("the flap DOF '{}' has no mass or no stiffness at zero loads (mass {:.4g}, stiffness {:.4g}); give blade = "
                                    "\"parameters\" with lock_number and flap_frequency",
                                    flap, Ib, Kb));
      rot.nu = std::sqrt(Kb / (Ib * omega * omega));
      rot.lock = sc.air_density * rot.lift_slope * rot.chord_ref * std::pow(R, 5) / Ib;
      rot.hinge = p.real("hinge_offset");
      for (const auto& n : sys.nodes())
        if (n.name == node && dof == "ry") rot.hinge = std::hypot(n.position.x(), n.position.y()) / R;
      est.notes.push_back(fmt::format("flap inertia {:.5g} kg m^2 (Lock number {:.4g}), flap frequency {:.4f}/rev, hinge offset {:.4f} R from '{}'",
                                      Ib, rot.lock, rot.nu, rot.hinge, flap));
    }
  } else if (p.text("blade") == "model") {
    throw rk::Error("the initial trim estimate takes the flap inertia and frequency from the flap DOF: give a flap harmonic target or flap_dof, "
                    "or blade = \"parameters\" with lock_number, flap_frequency and hinge_offset");
  }
  if (p.text("blade") == "parameters")
    rot.lock = p.real("lock_number"), rot.nu = p.real("flap_frequency"), rot.hinge = p.real("hinge_offset");

  // The induced inflow.
  const std::string& inflow = p.text("inflow");
  const rk::RotorCondition rc{omega, R, sc.air_density, mu, mu_z};
  estimate::InducedInflow induced;
  if (inflow == "model") {
    if (!sc.inflow_model) {
      induced = [](double, double, double) { return 0.0; };
      est.notes.push_back("no inflow model: no induced inflow");
    } else {
      const auto model = sc.inflow_model;
      // The steady states of a model with states, for the last thrust asked.
      auto states = std::make_shared<std::vector<double>>(static_cast<std::size_t>(model->state_count()));
      auto last = std::make_shared<double>(NAN);
      induced = [model, rc, states, last](double ct, double r, double psi) {
        const rk::RotorLoads loads{ct, 0.0, 0.0, {}};
        if (!states->empty() && ct != *last) model->initialize(rc, loads, *states), *last = ct;
        return model->inflow_ratio(rc, loads, *states, r, psi);
      };
      est.notes.push_back(fmt::format("induced inflow from {}", sc.inflow));
    }
  } else {
    const bool drees = inflow == "drees";
    induced = [mu, mu_z, drees](double ct, double r, double psi) {
      const double li = rk::momentum::glauert_induced_inflow(ct, mu, mu_z);
      if (!drees) return li;
      // Drees (1949): kx = 4/3 (1 - cos chi - 1.8 mu^2) / sin chi, ky = -2 mu (Johnson 1980 sec. 4.2.1).
      const double chi = rk::momentum::wake_skew(mu, mu_z + li);
      const double kx = 4.0 / 3.0 * (std::tan(0.5 * chi) - (mu == 0.0 ? 0.0 : 1.8 * mu * mu / std::sin(chi)));
      return li * (1.0 + kx * r * std::cos(psi) - 2.0 * mu * r * std::sin(psi));
    };
  }

  // The targets as goals of the estimate.
  const double force = sc.air_density * pi * R * R * std::pow(omega * R, 2);
  std::vector<estimate::Goal> goals;
  for (const auto& t : targets) {
    estimate::Goal g;
    g.value = t.value;
    if (!t.harmonic) {
      if (t.quantity == "ct") g.weights[0] = 1.0;
      else if (t.quantity == "ct_sigma") g.weights[0] = 1.0 / rot.solidity;
      else if (t.quantity == "thrust") g.weights[0] = force;
      else if (t.quantity == "cp" || t.quantity == "cq") g.weights[4] = 1.0;
      else if (t.quantity == "power") g.weights[4] = force * omega * R;
      else if (t.quantity == "torque") g.weights[4] = force * R;
      else
        throw rk::Error(fmt::format("the initial trim estimate does not model the target '{}' (it takes thrust, ct, ct_sigma, power, torque, cp, cq "
                                    "and the flap DOF's harmonics 0, 1c, 1s)",
                                    t.text));
    } else {
      if (t.quantity != flap || t.order > 1)
        throw rk::Error(fmt::format("the initial trim estimate models the harmonics 0, 1c and 1s of one flap DOF ('{}'), not the target '{}'", flap,
                                    t.text));
      // q = sign beta(psi_t + phase): q1c = sign (beta1c cos phase + beta1s sin phase), q1s = sign (beta1s cos phase - beta1c sin phase).
      if (t.order == 0) g.weights[1] = sign;
      else if (!t.sine) g.weights[2] = sign * std::cos(phase), g.weights[3] = sign * std::sin(phase);
      else g.weights[2] = -sign * std::sin(phase), g.weights[3] = sign * std::cos(phase);
    }
    goals.push_back(g);
  }

  Eigen::VectorXd x(m);
  for (int j = 0; j < m; ++j) x[j] = u0[moved[static_cast<std::size_t>(j)]];
  const Eigen::VectorXd x0 = x;
  auto pitch_of = [&](const Eigen::VectorXd& u) {
    const Eigen::Vector3d th = D * (u - x0);
    return estimate::Pitch{th[0], base_cyclic.theta1c + th[1], base_cyclic.theta1s + th[2]};
  };
  try {
    const auto sol = estimate::solve_controls(rot, est.condition, induced, goals, pitch_of, x, static_cast<int>(p.integer("azimuths")));
    est.controls = sol.x, est.response = sol.response, est.iterations = sol.iterations;
  } catch (const std::runtime_error& e) {
    std::vector<std::string> names;
    for (int j : moved) names.push_back(controls[static_cast<std::size_t>(j)].name);
    throw rk::Error(fmt::format("the initial trim estimate of rotor '{}' failed ({}); the controls [{}] move its pitch by d(theta0, theta1c, "
                                "theta1s)/du = [{:.4g}]",
                                sc.name, e.what(), fmt::join(names, ", "), fmt::join(D.reshaped(), ", ")));
  }
  // Collective pitch at 75 % radius: the strips' pitch interpolated there, plus theta0.
  double t75 = rot.strips.back().pitch;
  for (std::size_t i = 0; i + 1 < rot.strips.size(); ++i) {
    const auto &a = rot.strips[i], &b = rot.strips[i + 1];
    if (a.r <= 0.75 && b.r >= 0.75) t75 = a.pitch + (0.75 - a.r) / (b.r - a.r) * (b.pitch - a.pitch);
  }
  if (rot.strips.front().r > 0.75) t75 = rot.strips.front().pitch;
  est.theta75 = t75 + alpha0 + est.response.pitch.theta0;
  // Beyond small angles the estimate means nothing (an unreachable target, most likely).
  const double largest = std::max({std::abs(est.theta75), std::abs(est.response.pitch.theta1c), std::abs(est.response.pitch.theta1s),
                                   std::abs(est.response.beta0), std::abs(est.response.beta1c), std::abs(est.response.beta1s)});
  if (largest > 0.6)
    throw rk::Error(fmt::format("the initial trim estimate of rotor '{}' needs pitch or flapping of {:.0f} deg, beyond the small angles it "
                                "assumes (is the target reachable?)",
                                sc.name, largest * deg));
  return est;
}

namespace {

class InitialTrim final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    rk::ParamList p{
        rk::texts("controls", "the [[controls]] the estimate sets (empty: all the model's, in their order)").def(std::vector<std::string>{}),
        rk::texts("targets", "what the trim must meet, as trim's targets: thrust, ct, ct_sigma, power, torque, cp, cq, or the flap DOF's harmonics "
                             "\"<dof>:0\", \"<dof>:1c\", \"<dof>:1s\"")
            .size(1, 3),
        rk::reals("values", "N, W, N m, 1 or rad", "target values, one per target").size(1, 3),
        rk::text("rotor", "the rotor (aerodynamic supercomponent or its subsystem) the targets refer to; \"\": the model's only rotor with airloads")
            .def(std::string("")),
        rk::flag("set_controls", "leave the estimated controls set for the analyses after it").def(true),
    };
    for (auto& q : estimate_params()) p.push_back(q);
    return p;
  }

  InitialTrim(const rk::Params& p, const rk::BuildContext&) : p_(p) {
    const auto names = p.texts("targets");
    const auto values = p.reals("values");
    if (names.size() != values.size())
      throw rk::Error(fmt::format("initial_trim has {} targets and {} values; give one value per target", names.size(), values.size()));
    for (std::size_t i = 0; i < names.size(); ++i) targets_.push_back(parse_target(names[i], values[i]));
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    const auto controls = sys.controls();
    const std::vector<int> moved = moved_controls(controls, p_.texts("controls"), targets_.size(), "initial_trim", "set");
    const TrimEstimate est = estimate_trim(sys, p_, moved, targets_, p_.text("rotor"));
    for (const auto& n : est.notes) spdlog::info("initial_trim: {}", n);
    const auto& r = est.response;
    rk::Table tab{"initial_trim", {"quantity", "value", "unit", "deg"}, {}};
    auto angle = [&](const std::string& q, double v) { tab.add({q, v, std::string("rad"), v * deg}); };
    auto number = [&](const std::string& q, double v, const std::string& unit) { tab.add({q, v, unit, std::string()}); };
    std::string line = "initial_trim:";
    for (std::size_t j = 0; j < moved.size(); ++j) {
      const auto& c = controls[static_cast<std::size_t>(moved[j])];
      const double v = est.controls[static_cast<Eigen::Index>(j)];
      if (c.unit == "rad") angle("control " + c.name, v);
      else number("control " + c.name, v, c.unit);
      line += fmt::format(" {} = {:.6g}", c.name, v);
    }
    angle("theta_75", est.theta75), angle("collective_change", r.pitch.theta0), angle("theta1c", r.pitch.theta1c), angle("theta1s", r.pitch.theta1s);
    angle("beta0", r.beta0), angle("beta1c", r.beta1c), angle("beta1s", r.beta1s);
    number("lambda", r.lambda, "1"), number("lambda_i", r.lambda_i, "1"), number("mu", est.condition.mu, "1"), number("mu_z", est.condition.mu_z, "1");
    number("ct", r.ct, "1"), number("ct_sigma", r.ct / est.model.solidity, "1"), number("cp", r.cp, "1");
    const double force = est.density * pi * std::pow(est.radius, 2) * std::pow(est.omega * est.radius, 2);
    number("thrust", r.ct * force, "N"), number("power", r.cp * force * est.omega * est.radius, "W");
    number("lock_number", est.model.lock, "1"), number("flap_frequency", est.model.nu, "1/rev"), number("hinge_offset", est.model.hinge, "1");
    number("root_cutout", est.model.strips.front().r - 0.5 * est.model.strips.front().dr, "1"), number("solidity", est.model.solidity, "1");
    number("lift_slope", est.model.lift_slope, "1/rad"), number("cd0", est.model.cd0, "1");
    number("newton_iterations", est.iterations, "1");
    ctx.output().write_table(tab);
    ctx.progress(fmt::format("{}; theta_75 {:.3f} deg, theta1c {:.3f} deg, theta1s {:.3f} deg, beta0 {:.3f} deg, CT/sigma {:.4f}, lambda {:.4f}", line,
                             est.theta75 * deg, r.pitch.theta1c * deg, r.pitch.theta1s * deg, r.beta0 * deg, r.ct / est.model.solidity, r.lambda));
    if (p_.flag("set_controls")) {
      Eigen::VectorXd all(static_cast<Eigen::Index>(controls.size()));
      for (std::size_t i = 0; i < controls.size(); ++i) all[static_cast<Eigen::Index>(i)] = controls[i].value;
      for (std::size_t j = 0; j < moved.size(); ++j) all[moved[j]] = est.controls[static_cast<Eigen::Index>(j)];
      ctx.set_controls(all);
    }
  }

 private:
  rk::Params p_;
  std::vector<Target> targets_;
};

}  // namespace

void register_initial_trim(rk::Registry& registry) {
  registry.add<rk::Analysis, InitialTrim>({.name = "initial_trim",
                                           .summary = "initial trim estimate: controls from rigid flapping blades, strip theory and momentum inflow",
                                           .params = InitialTrim::params()});
}

}  // namespace rk_time

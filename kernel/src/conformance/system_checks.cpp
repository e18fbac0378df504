// Checks of an assembled system's tangents, and the coupled-rotor checks of the airloads and inflow
// families: a model in the structural residual must give Jacobians that agree with differences
// of the residual.
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "conformance_checks.hpp"
#include "rotorkit/kernel/input.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/kernel/model.hpp"
#include "rotorkit/system.hpp"

namespace rk::conformance {

namespace {

// A two-bladed hingeless rotor of two nonlinear beams per blade in forward flight (mu ~ 0.2),
// ten aerosegments per blade with offsets, twist and an inline airloads and inflow table.
std::string coupled_rotor(const std::string& airloads, const std::string& inflow) {
  std::string nodes, beams;
  for (int i = 0; i <= 2; ++i) nodes += fmt::format("\n[[subsystems.primitives.nodes]]\nname = \"n{}\"\nposition = [{}, 0.0, 0.0]\n", i, 0.5 + 2.25 * i);
  for (int i = 1; i <= 2; ++i)
    beams += fmt::format(
        "\n[[subsystems.primitives.elements]]\ntype = \"nonlinear_beam\"\nname = \"beam{}\"\nnodes = [\"n{}\", \"n{}\"]\nEA = 1.0e8\nEI_flap = 5.0e4\n"
        "EI_lag = 1.0e6\nGJ = 5.0e4\nm = 8.0\n",
        i, i - 1, i);
  return fmt::format(R"(
[global_frame]
velocity = [-30.0, 0.0, -2.0]

[[subsystems]]
name = "rotor"
kind = "rotor"
blades = 2
omega = 30.0

[[subsystems.nodes]]
name = "hub"
position = [0.0, 0.0, 0.0]

[[subsystems.constraints]]
type = "fix"
name = "fixed_hub"
node = "hub"

[[subsystems.primitives]]
name = "blade"
{}
[[subsystems.primitives.constraints]]
type = "rigid_link"
name = "root_clamp"
master = "hub"
slaves = ["n0"]
{}
[[subsystems.aero]]
primitive = "blade"
span = [0.6, 5.0]
count = 10
chord = [0.3]
stations = [0.6, 5.0]
twist = [0.15, 0.0]
ea_offset = [0.02]
qc_offset = [0.03]
airloads = {}
inflow = {}
)",
                     nodes, beams, airloads, inflow);
}

}  // namespace

Report check_system(const System& sys, const SystemState& s, const std::string& name) {
  Collector c;
  c.model = name;
  const int n = sys.size();
  Eigen::VectorXd R, R2;
  SystemJacobians J, J2;
  sys.jacobians(s, R, J);
  // Eight consecutive calls: a result that changes every 2nd to 8th call shows.
  std::string why;
  for (int call = 2; call <= 8 && why.empty(); ++call) {
    sys.jacobians(s, R2, J2);
    const bool same = R == R2 && Eigen::MatrixXd(J.K) == Eigen::MatrixXd(J2.K) && Eigen::MatrixXd(J.C) == Eigen::MatrixXd(J2.C) &&
                      Eigen::MatrixXd(J.M) == Eigen::MatrixXd(J2.M);
    if (same) continue;
    why = fmt::format("call {} of 8 consecutive calls at one state differs from the first", call);
    for (int i = 0; i < n; ++i)
      if (!(R[i] == R2[i])) {
        why += fmt::format(": R row {} ({}): {} vs {}", i + 1, sys.dof_labels()[static_cast<std::size_t>(i)], R[i], R2[i]);
        break;
      }
  }
  c.add("residual and tangents are deterministic", why.empty(), why);
  c.add("residual is finite", R.allFinite());
  const Eigen::VectorXd l = dof_lengths(sys);
  // Central differences with a step 1e-5 of each DOF's size (or of its value): truncation
  // ~1e-10 relative, round-off ~eps/1e-5 ~ 2e-11 of the residual. The tangents under test may
  // themselves be differences (steps 1e-6): they agree with these to ~1e-9 of a row's largest
  // entry, allowed 1e-6 of it.
  const char* names[3] = {"K", "C", "M"};
  const Eigen::MatrixXd exact[3] = {Eigen::MatrixXd(J.K), Eigen::MatrixXd(J.C), Eigen::MatrixXd(J.M)};
  for (int level = 0; level < 3; ++level) {
    Eigen::MatrixXd fd(n, n);
    for (int j = 0; j < n; ++j) {
      SystemState p = s, m = s;
      Eigen::VectorXd& vp = level == 0 ? p.q : level == 1 ? p.qd : p.qdd;
      Eigen::VectorXd& vm = level == 0 ? m.q : level == 1 ? m.qd : m.qdd;
      const Eigen::VectorXd& v = level == 0 ? s.q : level == 1 ? s.qd : s.qdd;
      const double ref = level == 0 ? (l[j] > 0 ? 1e-2 * l[j] : 1e-2) : 1.0;
      const double h = 1e-5 * std::max(std::abs(v[j]), ref);
      vp[j] += h, vm[j] -= h;
      Eigen::VectorXd Rp, Rm;
      sys.residual(p, Rp), sys.residual(m, Rm);
      fd.col(j) = (Rp - Rm) / (2 * h);
    }
    double worst = 0.0;
    std::string at;
    for (int i = 0; i < n; ++i) {
      const double scale = std::max(fd.row(i).cwiseAbs().maxCoeff(), exact[level].row(i).cwiseAbs().maxCoeff());
      if (scale == 0.0) continue;
      for (int j = 0; j < n; ++j) {
        const double e = std::abs(fd(i, j) - exact[level](i, j)) / scale;
        if (e > worst) worst = e, at = fmt::format("{} / {}", sys.dof_labels()[static_cast<std::size_t>(i)], sys.dof_labels()[static_cast<std::size_t>(j)]);
      }
    }
    c.add(fmt::format("tangent {} vs central differences of the residual", names[level]), worst <= 1e-6,
          fmt::format("worst {:.2e} of its row's largest entry{}", worst, at.empty() ? "" : " at " + at));
  }
  return c.report;
}

void check_coupled(Registry& registry, const std::string& airloads, const std::string& inflow, const std::string& where, Collector& c) {
  try {
    PluginLoader loader(registry);
    const ModelInput input = read_model_text(coupled_rotor(airloads, inflow), "coupled_rotor.toml", ".", registry, loader);
    const AssembledModel model(input, registry);
    // The rotor's aerodynamic element alone (the beams' own tangents are the element checks'
    // business), at a state away from equilibrium so that every term is exercised: node
    // displacements ~1 cm and 0.01 rad, rates and accelerations of the rotor's frequency, inflow
    // and airloads states ~0.02.
    const ElementInstance* aero = nullptr;
    for (const auto& e : model.elements())
      if (e.input->interface == "aerodynamics") aero = &e;
    if (!aero) throw Error("the coupled rotor has no aerodynamic element");
    const Element& el = *aero->element;
    const int n = static_cast<int>(aero->dofs.size()), nodes = n - el.internal_state_count();
    std::mt19937 rng(20261221);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) {
      q[i] = i < nodes ? 0.01 * u(rng) : 0.02 * (1.0 + 0.5 * u(rng));
      qd[i] = 30.0 * std::abs(q[i]) * u(rng), qdd[i] = 900.0 * std::abs(q[i]) * u(rng);
    }
    const double t = 0.013;
    const FrameMotion frame = model.frame_motion("rotor", t);
    auto eval = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& d, bool jac) {
      ElementResult r;
      r.reset(n, jac);
      el.evaluate(ElementState{a, b, d, t, 1.0, frame}, r);
      return r;
    };
    const ElementResult r0 = eval(q, qd, qdd, true);
    int differs = 0;  // the first of eight consecutive calls that differs from the first
    for (int call = 2; call <= 8 && differs == 0; ++call) {
      const ElementResult r1 = eval(q, qd, qdd, true);
      if (!(r0.residual == r1.residual && r0.K == r1.K && r0.C == r1.C && r0.M == r1.M)) differs = call;
    }
    c.add(where + "coupled in a rotor: the aerodynamic element is deterministic", differs == 0,
          differs ? fmt::format("call {} of 8 consecutive calls at one state differs from the first", differs) : "");
    c.add(where + "coupled in a rotor: residual is finite", r0.residual.allFinite());
    // Central differences, steps 1e-5 of each variable's size (1 cm, 0.3 m/s, 9 m/s^2 and their
    // rotation counterparts): truncation ~1e-10, round-off ~1e-11 of the residual. The element's
    // own tangents are differences too (steps 1e-6): for smooth models they agree to ~1e-7 of a
    // row's largest entry; a stall model's state equations (leishman_beddoes: time constants
    // modulated by the stall phase) leave 1.3e-5. Allowed 1e-4: a wrong or missing term is O(1).
    const char* names[3] = {"K", "C", "M"};
    const Eigen::MatrixXd* exact[3] = {&r0.K, &r0.C, &r0.M};
    for (int level = 0; level < 3; ++level) {
      // Central differences with steps h and h/2: their difference estimates the truncation error
      // (a strongly curved model, e.g. a separation curve near stall), which is allowed on top.
      Eigen::MatrixXd fd(n, n), kink(n, n), truncation(n, n);
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd a = q, b = qd, d = qdd;
        Eigen::VectorXd& v = level == 0 ? a : level == 1 ? b : d;
        const double h = 1e-5 * std::max(std::abs(v[j]), level == 0 ? 0.01 : level == 1 ? 0.3 : 9.0);
        const double keep = v[j];
        auto at = [&](double x) {
          v[j] = keep + x;
          Eigen::VectorXd R = eval(a, b, d, false).residual;
          v[j] = keep;
          return R;
        };
        const Eigen::VectorXd Rp = at(h), Rm = at(-h), Rp2 = at(h / 2), Rm2 = at(-h / 2);
        const Eigen::VectorXd coarse = (Rp - Rm) / (2 * h);
        fd.col(j) = (Rp2 - Rm2) / h;
        truncation.col(j) = (fd.col(j) - coarse).cwiseAbs();
        // Forward minus backward difference: h f'' where the model is smooth (halving with h), the
        // jump of the slope at a kink (the same at h/2).
        const Eigen::VectorXd jump = ((Rp - r0.residual) - (r0.residual - Rm)).cwiseAbs() / h;
        const Eigen::VectorXd jump2 = ((Rp2 - r0.residual) - (r0.residual - Rm2)).cwiseAbs() / (h / 2);
        for (int i = 0; i < n; ++i) kink(i, j) = jump2[i] > 0.75 * jump[i] ? jump[i] : 0.0;
      }
      // An entry at a kink of the model at this state (a stall switch, a limiter) has no tangent to
      // check: it is left out when its slope jump is above 1e-6 of the row (round-off is not a kink).
      double worst = 0.0;
      int wi = -1, wj = -1, kinks = 0;
      for (int i = 0; i < n; ++i) {
        const double scale = std::max(fd.row(i).cwiseAbs().maxCoeff(), exact[level]->row(i).cwiseAbs().maxCoeff());
        if (scale == 0.0) continue;
        for (int j = 0; j < n; ++j) {
          if (kink(i, j) > 1e-6 * scale) {
            ++kinks;
            continue;
          }
          const double e = std::max(0.0, std::abs(fd(i, j) - (*exact[level])(i, j)) - truncation(i, j)) / scale;
          if (e > worst) worst = e, wi = i, wj = j;
        }
      }
      const auto& labels = model.full_labels();
      c.add(fmt::format("{}coupled in a rotor: tangent {} vs central differences of the residual", where, names[level]),
            worst <= 1e-4 && kinks <= n * n / 20,
            fmt::format("worst {:.2e} of its row's largest entry beyond the differences' own truncation{}{}", worst, kinks ? fmt::format(", {} entries at kinks skipped", kinks) : "",
                        wi < 0 ? "" : fmt::format(" at {} / {}", labels[static_cast<std::size_t>(aero->dofs[static_cast<std::size_t>(wi)])],
                                                  labels[static_cast<std::size_t>(aero->dofs[static_cast<std::size_t>(wj)])])));
    }
  } catch (const std::exception& e) {
    c.add(where + "coupled in a rotor: builds and evaluates", false, e.what());
  }
}

}  // namespace rk::conformance

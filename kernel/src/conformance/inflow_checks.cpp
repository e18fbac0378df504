// Inflow and interference checks. Inflow: steady limit (derivatives vanish at the initialised
// states), momentum-theory limit in hover (disk-average inflow = sqrt(CT/2) for uniform
// loading), state Jacobian vs central finite differences, determinism, finite answers over the
// disk. Interference: finite, deterministic, divergence-free velocity (every model here is a
// potential or vortex flow) where the field is smooth. Models are built from their defaults.
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "conformance_checks.hpp"
#include "rotorkit/inflow.hpp"
#include "rotorkit/interference.hpp"

namespace rk::conformance {

namespace {

class StandaloneContext final : public BuildContext {
 public:
  const NodeInfo& node(const std::string& name) const override {
    throw Error(fmt::format("the conformance kit builds models without nodes, but the model asked for node '{}'", name));
  }
  std::filesystem::path resolve_path(const std::string& path) const override { return path; }
  const std::string& instance_name() const override { return name_; }

 private:
  std::string name_ = "conformance";
};

template <class I>
std::unique_ptr<I> build_default(Registry& registry, const ModelInfo& info, Collector& c) {
  try {
    StandaloneContext ctx;
    auto m = registry.create<I>(info.decl.name, Params::from(info.decl.params, {}), ctx);
    c.add("builds from its defaults", m != nullptr);
    return m;
  } catch (const std::exception& e) {
    c.add("builds from its defaults", false, e.what());
    return nullptr;
  }
}

struct Case {
  const char* name;
  RotorCondition cond;
  RotorLoads loads;
};

std::vector<Case> cases() {
  RotorCondition hover;
  hover.omega = 30.0, hover.radius = 5.0;
  RotorCondition forward = hover;
  forward.mu = 0.2, forward.mu_z = 0.02;
  return {{"hover", hover, {0.006, 0.0, 0.0}}, {"forward flight", forward, {0.006, 2e-4, -3e-4}}};
}

double disk_average(const Inflow& m, const Case& k, std::span<const double> x) {
  // Midpoint rule in r (area weighted) and uniform psi: exact for the polynomial-in-r,
  // trigonometric-in-psi shapes of the finite-state models to the order used.
  const int nr = 40, np = 36;
  double sum = 0.0;
  for (int i = 0; i < nr; ++i)
    for (int j = 0; j < np; ++j) {
      double r = (i + 0.5) / nr, psi = 2.0 * M_PI * j / np;
      sum += m.inflow_ratio(k.cond, k.loads, x, r, psi) * r;
    }
  return 2.0 * sum / (nr * np);
}

}  // namespace

void check_inflow_coupled(Registry& registry, const ModelInfo& info, Collector& c);

void check_inflow(Registry& registry, const ModelInfo& info, Collector& c) {
  auto m = build_default<Inflow>(registry, info, c);
  if (!m) return;
  auto again = build_default<Inflow>(registry, info, c);
  const int n = m->state_count();
  c.add("state count is not negative", n >= 0, fmt::format("{} states", n));
  if (n < 0) return;
  for (const auto& k : cases()) {
    try {
      std::vector<double> x(n), x2(n), xd(n), xd2(n);
      m->initialize(k.cond, k.loads, x);
      again->initialize(k.cond, k.loads, x2);
      bool finite = true, same = x == x2;
      for (double r : {0.0, 0.3, 0.75, 1.0})
        for (double psi : {0.0, 1.0, 2.5, 4.0}) {
          double a = m->inflow_ratio(k.cond, k.loads, x, r, psi), b = again->inflow_ratio(k.cond, k.loads, x2, r, psi);
          finite = finite && std::isfinite(a);
          same = same && (a == b || (std::isnan(a) && std::isnan(b)));
          // Consecutive calls too (a result that changes every 2nd to 8th call shows).
          for (int call = 2; call <= 8 && same; ++call) {
            const double again_a = m->inflow_ratio(k.cond, k.loads, x, r, psi);
            same = again_a == a || (std::isnan(a) && std::isnan(again_a));
          }
        }
      c.add(fmt::format("{}: inflow finite over the disk", k.name), finite);
      if (n > 0) {
        m->derivatives(k.cond, k.loads, x, xd);
        again->derivatives(k.cond, k.loads, x2, xd2);
        same = same && xd == xd2;
        for (int call = 2; call <= 8 && same; ++call) {
          m->derivatives(k.cond, k.loads, x, xd2);
          same = xd == xd2;
        }
        // Steady limit: the initialised states are the model's equilibrium for these loads.
        double scale = 0.0, worst = 0.0;
        for (int i = 0; i < n; ++i) scale = std::max(scale, std::abs(x[i]));
        for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(xd[i]));
        double rate = worst / (std::max(scale, 1e-12) * k.cond.omega);
        c.add(fmt::format("{}: derivatives vanish at the initialised (steady) states", k.name), rate <= 1e-9,
              fmt::format("|x'| / (|x| Omega) = {:.2e}", rate));
        // Jacobian vs central differences, step 1e-6 of the state scale: truncation O(h^2)
        // relative ~1e-12, round-off ~eps/1e-6 ~ 2e-10; allowed 1e-6 of the largest entry.
        Eigen::MatrixXd fd(n, n), exact(n, n);
        const double h = 1e-6 * std::max(scale, 1e-3);
        for (int j = 0; j < n; ++j) {
          std::vector<double> xp = x, xm = x, fp(n), fm(n);
          xp[j] += h, xm[j] -= h;
          m->derivatives(k.cond, k.loads, xp, fp);
          m->derivatives(k.cond, k.loads, xm, fm);
          for (int i = 0; i < n; ++i) fd(i, j) = (fp[i] - fm[i]) / (2 * h);
        }
        bool finite_fd = fd.allFinite();
        c.add(fmt::format("{}: finite-difference state Jacobian finite", k.name), finite_fd);
        if (m->state_jacobian(k.cond, k.loads, x, exact)) {
          double err = (exact - fd).cwiseAbs().maxCoeff(), big = fd.cwiseAbs().maxCoeff();
          c.add(fmt::format("{}: state Jacobian vs finite differences", k.name), err <= 1e-6 * big + 1e-12,
                fmt::format("max error {:.2e} of max entry {:.2e}", err, big));
        }
      }
      c.add(fmt::format("{}: deterministic (consecutive calls and two instances, same answers bit for bit)", k.name), same);
      if (std::string(k.name) == "hover") {
        // Momentum limit: uniform loading in hover gives the disk-average inflow sqrt(CT/2), to
        // 1e-6 for exact models (quadrature of 40 x 36 points is exact for their shapes), or to
        // the tolerance a discretised wake declares (and must keep below 10%).
        double avg = disk_average(*m, k, x), ref = std::sqrt(k.loads.ct / 2.0);
        double err = std::abs(avg - ref) / ref, tol = m->hover_momentum_tolerance();
        if (std::isinf(tol)) {
          // A prescribed inflow declares no momentum limit: it must then not depend on the loads.
          Case other = k;
          other.loads.ct *= 2.0, other.loads.cl += 1e-3, other.loads.cm -= 1e-3;
          std::vector<double> y(n);
          m->initialize(other.cond, other.loads, y);
          const double a = disk_average(*m, k, x), b = disk_average(*m, other, y);
          c.add("hover: a model without a momentum limit gives the same inflow for other loads", a == b,
                fmt::format("disk average {:.6g} vs {:.6g} at twice the thrust", a, b));
        } else {
          c.add("hover: disk-average inflow equals momentum theory sqrt(CT/2)", err <= tol && tol <= 0.1,
                fmt::format("relative error {:.2e}, declared tolerance {:.1e}", err, tol));
        }
      }
    } catch (const std::exception& e) {
      c.add(fmt::format("{}: evaluates without error", k.name), false, e.what());
    }
  }
  check_inflow_coupled(registry, info, c);
}

void check_inflow_coupled(Registry& registry, const ModelInfo& info, Collector& c) {
  // Vortex wakes are not coupled to computed loads yet (the model reader refuses them).
  if (info.decl.name == "prescribed_wake" || info.decl.name == "free_wake") return;
  const std::string airloads = "{ type = \"simple_airloads\", lift_slope = 5.7, cd0 = 0.01 }";
  check_coupled(registry, airloads, fmt::format("{{ type = \"{}\" }}", info.decl.name), "", c);
  // A model without states also as a lagged state (time constant), the other coupling.
  auto m = build_default<Inflow>(registry, info, c);
  if (m && m->state_count() == 0)
    check_coupled(registry, airloads, fmt::format("{{ type = \"{}\", time_constant = 0.05 }}", info.decl.name), "lagged: ", c);
}

void check_interference(Registry& registry, const ModelInfo& info, Collector& c) {
  auto m = build_default<Interference>(registry, info, c);
  if (!m) return;
  auto again = build_default<Interference>(registry, info, c);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  bool finite = true, same = true;
  int smooth = 0;
  double worst = 0.0;
  try {
    for (int k = 0; k < 40; ++k) {
      Eigen::Vector3d p(u(rng), u(rng), u(rng) + 0.5);
      Eigen::Vector3d v = m->velocity_at(p);
      finite = finite && v.allFinite();
      same = same && v == again->velocity_at(p);
      for (int call = 2; call <= 8 && same; ++call) same = m->velocity_at(p) == v;  // consecutive calls
      // Divergence by central differences at steps h and 2h; only where the two gradients agree
      // to 1% (away from sheets, filaments and cores) is the field smooth enough to judge.
      auto grad = [&](double h) {
        Eigen::Matrix3d g;
        for (int j = 0; j < 3; ++j) {
          Eigen::Vector3d e = Eigen::Vector3d::Zero();
          e[j] = h;
          g.col(j) = (m->velocity_at(p + e) - m->velocity_at(p - e)) / (2 * h);
        }
        return g;
      };
      Eigen::Matrix3d g1 = grad(1e-4), g2 = grad(2e-4);
      double gn = g1.norm();
      if (gn == 0.0 || (g1 - g2).norm() > 1e-2 * gn) continue;
      ++smooth;
      worst = std::max(worst, std::abs(g1.trace()) / gn);
    }
  } catch (const std::exception& e) {
    c.add("evaluates without error", false, e.what());
    return;
  }
  c.add("velocity finite at points around it", finite);
  c.add("deterministic (consecutive calls and two instances, same answers bit for bit)", same);
  // Truncation O(h^2 |u'''|) relative ~1e-8 at h = 1e-4 m on metre-scale fields.
  c.add("velocity field divergence-free where smooth", smooth == 0 || worst <= 1e-5,
        fmt::format("|div u| / |grad u| <= {:.2e} at {} smooth points", worst, smooth));
}

}  // namespace rk::conformance

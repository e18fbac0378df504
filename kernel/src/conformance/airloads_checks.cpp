// Airloads checks: determinism, steady limit (zero-rate equilibrium of the states and outputs equal
// to the model's static curve), state-derivative Jacobians vs central finite differences, and
// continuity of the static curve across alpha and Mach (table breakpoints, model blends).
// Instances come from the model's example: TOML text with [[airloads]] tables (type + parameters),
// the same syntax as a `rotorkit airfoil` case; with no example, the defaults are used.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "conformance_checks.hpp"
#include "rotorkit/airloads.hpp"
#include "rotorkit/kernel/toml_params.hpp"

namespace rk::conformance {

namespace {

class ExampleContext final : public BuildContext {
 public:
  explicit ExampleContext(std::string name) : name_(std::move(name)) {}
  const NodeInfo& node(const std::string& n) const override { throw Error(fmt::format("an airloads example has no node '{}'", n)); }
  std::filesystem::path resolve_path(const std::string& p) const override { return std::filesystem::absolute(p); }
  const std::string& instance_name() const override { return name_; }

 private:
  std::string name_;
};

// The example's instances as inline TOML tables ("{ type = ..., ... }"), for the coupled check.
std::vector<std::string> example_tables(const ModelInfo& info) {
  if (info.decl.example.empty()) return {fmt::format("{{ type = \"{}\" }}", info.decl.name)};
  std::vector<std::string> out;
  toml::table root = toml::parse(std::string_view(info.decl.example), std::string_view("example"));
  if (const auto* arr = root["airloads"].as_array())
    for (const auto& item : *arr) {
      const auto* t = item.as_table();
      if (!t || (*t)["type"].value_or(std::string()) != info.decl.name) continue;
      toml::table copy = *t;
      copy.erase("name");
      copy.is_inline(true);
      std::ostringstream os;
      os << copy;
      out.push_back(os.str());
    }
  return out;
}

std::vector<Params> example_params(const ModelInfo& info) {
  std::vector<Params> out;
  if (info.decl.example.empty()) {
    out.push_back(Params::from(info.decl.params, {}));
    return out;
  }
  toml::table root = toml::parse(std::string_view(info.decl.example), std::string_view("example"));
  const auto* arr = root["airloads"].as_array();
  if (!arr) throw Error("the example has no [[airloads]] tables");
  for (const auto& item : *arr) {
    const auto* t = item.as_table();
    if (!t || t->get("type") == nullptr || (*t)["type"].value_or(std::string()) != info.decl.name) continue;
    out.push_back(read_params(*t, info.decl.params, {"type", "name"}, fmt::format("airloads example ({})", info.decl.name), "example"));
  }
  if (out.empty()) throw Error(fmt::format("the example has no [[airloads]] table of type '{}'", info.decl.name));
  return out;
}

SectionInput steady_input(double alpha, double mach) {
  SectionInput in;
  in.speed_of_sound = 340.0;
  in.mach = mach;
  in.ut = std::max(mach, 0.05) * in.speed_of_sound;
  in.up = 0.0;
  in.theta = alpha;
  in.chord = 0.5;
  return in;
}

struct Eval {
  SectionOutput out;
  std::vector<double> dx;
};

Eval run(const Airloads& m, const SectionInput& in, const std::vector<double>& x) {
  Eval e;
  e.dx.assign(x.size(), 0.0);
  m.evaluate(in, x, e.out, e.dx);
  return e;
}

// Where two evaluations first differ ("" when bit-identical).
std::string first_difference(const Eval& a, const Eval& b, const std::vector<std::string>& states) {
  auto eq = [](double u, double v) { return u == v || (std::isnan(u) && std::isnan(v)); };
  const std::pair<const char*, double> pa[] = {{"cl", a.out.cl}, {"cd", a.out.cd}, {"cm", a.out.cm}, {"cn", a.out.cn},
                                               {"cc", a.out.cc}, {"lift", a.out.lift}, {"moment", a.out.moment}};
  const double pb[] = {b.out.cl, b.out.cd, b.out.cm, b.out.cn, b.out.cc, b.out.lift, b.out.moment};
  for (std::size_t i = 0; i < std::size(pb); ++i)
    if (!eq(pa[i].second, pb[i])) return fmt::format("{}: {} vs {}", pa[i].first, pa[i].second, pb[i]);
  for (std::size_t i = 0; i < a.dx.size(); ++i)
    if (!eq(a.dx[i], b.dx[i]))
      return fmt::format("the rate of state {} ({}): {} vs {}", i + 1, i < states.size() ? states[i] : std::string("?"), a.dx[i], b.dx[i]);
  return "";
}

// `twin`: a second instance built from the same parameters (for the determinism check).
void check_instance(const Airloads& m, const Airloads& twin, Collector& c, const std::string& where) {
  const double deg = std::numbers::pi / 180.0;
  const int n = m.state_count();
  c.add(where + "state names match the state count", static_cast<int>(m.state_names().size()) == n);

  // A moving input (rates and accelerations non-zero) exercises every term.
  SectionInput moving = steady_input(6.0 * deg, 0.3);
  moving.up = 3.0, moving.up_dot = 40.0, moving.theta_dot = 0.8, moving.theta_ddot = 12.0, moving.ut_dot = 5.0;
  moving.time = 0.37;
  std::vector<double> x(n, 0.0);
  m.initialize(moving, x);
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& v : x) v += 0.02 * u(rng) * std::max(1.0, std::abs(v));

  // 1. Determinism: the same call gives the same bits in eight consecutive calls (a result that
  // changes every 2nd to 8th call shows), after calls at another input, and from a second
  // instance built from the same parameters; all outputs finite.
  const auto states = m.state_names();
  Eval e1 = run(m, moving, x);
  std::string why;
  for (int k = 2; k <= 8 && why.empty(); ++k) {
    const std::string d = first_difference(e1, run(m, moving, x), states);
    if (!d.empty()) why = fmt::format("call {} of 8 consecutive calls with one input differs from the first: {}", k, d);
  }
  if (why.empty()) {
    SectionInput other = steady_input(-3.0 * deg, 0.5);
    for (int k = 0; k < 3 && why.empty(); ++k) {
      for (int j = 0; j <= k; ++j) run(m, other, x);
      const std::string d = first_difference(e1, run(m, moving, x), states);
      if (!d.empty()) why = fmt::format("a call after calls with another input differs from the first: {}", d);
    }
  }
  if (why.empty()) {
    const std::string d = first_difference(e1, run(twin, moving, x), states);
    if (!d.empty()) why = fmt::format("a second instance built from the same parameters differs: {}", d);
  }
  bool finite = std::isfinite(e1.out.cl) && std::isfinite(e1.out.cd) && std::isfinite(e1.out.cm);
  for (double v : e1.dx) finite = finite && std::isfinite(v);
  c.add(where + "evaluation is deterministic", why.empty(), why);
  c.add(where + "outputs and state derivatives are finite", finite);

  // 2. Steady limit: from initialize() at constant inputs, the derivatives vanish and the
  // coefficients equal static_coefficients().  Tolerances: 1e-9 relative (round-off of the
  // model's own arithmetic; any modelling difference is far larger).
  double worst_c = 0.0, worst_dx = 0.0;
  for (double mach : {0.1, 0.3, 0.6})
    for (double a_deg : {-12.0, -4.0, 0.0, 2.5, 7.0, 11.0, 15.0, 20.0}) {
      SectionInput in = steady_input(a_deg * deg, mach);
      std::vector<double> xs(n, 0.0);
      m.initialize(in, xs);
      Eval e = run(m, in, xs);
      StaticCoefficients s = m.static_coefficients(a_deg * deg, mach);
      worst_c = std::max({worst_c, std::abs(e.out.cl - s.cl), std::abs(e.out.cd - s.cd), std::abs(e.out.cm - s.cm)});
      const double rate = 2.0 * in.ut / in.chord;  // states change on the convective time scale
      for (int i = 0; i < n; ++i) worst_dx = std::max(worst_dx, std::abs(e.dx[i]) / (rate * std::max(1.0, std::abs(xs[i]))));
    }
  c.add(where + "steady limit equals the static curve", worst_c <= 1e-9, fmt::format("max |c - c_static| = {:.2e}", worst_c));
  if (n > 0) c.add(where + "steady states are an equilibrium", worst_dx <= 1e-9, fmt::format("max |dx/dt| / (2U/c) = {:.2e}", worst_dx));

  // 3. State-derivative Jacobian vs central differences (step 1e-6 of the state's scale: O(h^2)
  // truncation ~1e-12, round-off ~eps/h ~1e-10 of the derivative's size).
  if (n > 0) {
    std::vector<double> jac(static_cast<std::size_t>(n) * n, 0.0);
    if (m.state_jacobian(moving, x, jac)) {
      double err = 0.0, scale = 1e-12;
      int wi = 0, wk = 0;
      for (double v : jac) scale = std::max(scale, std::abs(v));
      for (int k = 0; k < n; ++k) {
        const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
        auto xp = x, xm = x;
        xp[k] += h, xm[k] -= h;
        Eval ep = run(m, moving, xp), em = run(m, moving, xm);
        for (int i = 0; i < n; ++i) {
          const double e = std::abs((ep.dx[i] - em.dx[i]) / (2 * h) - jac[i * n + k]);
          if (e > err) err = e, wi = i, wk = k;
        }
      }
      const bool ok = err <= 1e-6 * scale;
      auto state = [&](int i) { return fmt::format("{} ({})", i + 1, i < static_cast<int>(states.size()) ? states[i] : std::string("?")); };
      c.add(where + "state Jacobian vs finite differences", ok,
            fmt::format("max error {:.2e} of {:.2e}{}", err, scale,
                        ok ? "" : fmt::format(" at entry (row {}, column {}): the rate of state {} by state {}", wi + 1, wk + 1, state(wi), state(wk))));
    } else {
      c.add(where + "state Jacobian vs finite differences", true, "no analytic Jacobian: callers difference evaluate()");
    }
  }

  // 4. Continuity of the static curve in alpha (-60..60 deg, through every table breakpoint of the
  // attached and stall range) and in Mach (0..0.9).  A jump shows as a step between two samples
  // that is 20 times larger than both neighbouring steps (a kink or a steep slope is not a jump).
  auto jumps = [](const std::vector<double>& v, double floor) {
    int count = 0;
    for (std::size_t i = 1; i + 2 < v.size(); ++i) {
      double d = std::abs(v[i + 1] - v[i]), before = std::abs(v[i] - v[i - 1]), after = std::abs(v[i + 2] - v[i + 1]);
      if (d > floor && d > 20.0 * std::max(before, after)) ++count;
    }
    return count;
  };
  int alpha_jumps = 0, mach_jumps = 0;
  for (double mach : {0.0, 0.25, 0.45, 0.7}) {
    std::vector<double> cl, cd, cm;
    for (double a = -60.0; a <= 60.0; a += 0.01) {
      auto s = m.static_coefficients(a * deg, mach);
      cl.push_back(s.cl), cd.push_back(s.cd), cm.push_back(s.cm);
    }
    alpha_jumps += jumps(cl, 1e-6) + jumps(cd, 1e-6) + jumps(cm, 1e-6);
  }
  for (double a_deg : {-14.0, -3.0, 0.0, 4.0, 9.0, 13.0, 18.0, 30.0}) {
    std::vector<double> cl, cd, cm;
    for (double mach = 0.0; mach <= 0.9; mach += 0.0005) {
      auto s = m.static_coefficients(a_deg * deg, mach);
      cl.push_back(s.cl), cd.push_back(s.cd), cm.push_back(s.cm);
    }
    mach_jumps += jumps(cl, 1e-6) + jumps(cd, 1e-6) + jumps(cm, 1e-6);
  }
  c.add(where + "static curve continuous in alpha", alpha_jumps == 0, fmt::format("{} jumps in -60..60 deg", alpha_jumps));
  c.add(where + "static curve continuous in Mach", mach_jumps == 0, fmt::format("{} jumps in M 0..0.9", mach_jumps));
}

}  // namespace

void check_airloads(Registry& registry, const ModelInfo& info, Collector& c) {
  std::vector<Params> list;
  try {
    list = example_params(info);
  } catch (const std::exception& e) {
    c.add("example builds", false, e.what());
    return;
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    std::string where = list.size() > 1 ? fmt::format("example {}: ", i + 1) : "";
    ExampleContext ctx(fmt::format("{}_{}", info.decl.name, i + 1));
    std::unique_ptr<Airloads> m, twin;
    try {
      m = registry.create<Airloads>(info.decl.name, list[i], ctx);
      twin = registry.create<Airloads>(info.decl.name, list[i], ctx);
    } catch (const std::exception& e) {
      c.add(where + "example builds", false, e.what());
      continue;
    }
    c.add(where + "example builds", true);
    check_instance(*m, *twin, c, where);
  }
  // In the structural residual: the first example on a flexible rotor with Pitt-Peters inflow.
  std::vector<std::string> tables;
  try {
    tables = example_tables(info);
  } catch (const std::exception&) {
  }
  if (!tables.empty()) check_coupled(registry, tables.front(), "{ type = \"pitt_peters\" }", "", c);
}

}  // namespace rk::conformance

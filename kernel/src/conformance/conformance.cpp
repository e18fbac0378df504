// The conformance kit's driver: which checks apply to which interface, and the checks common to
// every model (documentation, defaults, the example).
#include "rotorkit/conformance.hpp"

#include <fmt/format.h>

#include "conformance_checks.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/registry.hpp"

namespace rk::conformance {

bool Report::passed() const {
  for (const auto& c : checks)
    if (!c.passed) return false;
  return !checks.empty();
}

std::string Report::text() const {
  std::string out;
  int pass = 0, fail = 0;
  for (const auto& c : checks) {
    out += fmt::format("{} {}: {}{}\n", c.passed ? "PASS" : "FAIL", c.model, c.name, c.detail.empty() ? "" : " (" + c.detail + ")");
    (c.passed ? pass : fail)++;
  }
  out += fmt::format("{} passed, {} failed\n", pass, fail);
  return out;
}

void Collector::add(const std::string& name, bool ok, const std::string& detail) { report.checks.push_back({model, name, ok, detail}); }

namespace {

// Text made only of blanks documents nothing.
bool blank(const std::string& s) { return s.find_first_not_of(" \t\r\n\v\f") == std::string::npos; }

void check_declaration(const ModelInfo& info, Collector& c) {
  c.add("has a one-line summary", !blank(info.decl.summary) && info.decl.summary.find('\n') == std::string::npos);
  for (const auto& p : info.decl.params) {
    bool numeric = p.type == ParamType::real || p.type == ParamType::integer || p.type == ParamType::reals || p.type == ParamType::matrix;
    std::string why;
    if (p.doc.empty()) why = "no doc string";
    else if (blank(p.doc)) why = "the doc string is only blanks";
    else if (numeric && p.unit.empty()) why = "no unit (use \"1\" for dimensionless)";
    else if (numeric && blank(p.unit)) why = "the unit is only blanks (use \"1\" for dimensionless)";
    c.add(fmt::format("parameter '{}' documented", p.name), why.empty(), why);
    if (p.default_value) {
      std::string v = p.violation(*p.default_value);
      c.add(fmt::format("default of '{}' satisfies its own range", p.name), v.empty(), v);
    }
  }
}

using InterfaceChecks = void (*)(Registry&, const ModelInfo&, Collector&);

InterfaceChecks checks_for(const std::string& interface) {
  if (interface == "element") return &check_element;
  if (interface == "inflow") return &check_inflow;
  if (interface == "interference") return &check_interference;
  if (interface == "airloads") return &check_airloads;
  return nullptr;
}

}  // namespace

Report check_model(Registry& registry, const std::string& interface, const std::string& name) {
  const ModelInfo& info = registry.find(interface, name);
  Collector c;
  c.model = fmt::format("{} '{}'", interface, info.decl.name);
  check_declaration(info, c);
  // The families catch what the model throws as a failed check; anything else (an exception that
  // is not a std::exception, or one where a family does not expect it) fails here, not the kit.
  if (auto f = checks_for(interface)) {
    try {
      f(registry, info, c);
    } catch (const std::exception& e) {
      c.add("runs its checks without an exception", false, e.what());
    } catch (...) {
      c.add("runs its checks without an exception", false, "it threw an exception that is not a std::exception");
    }
  }
  return c.report;
}

Report check_library(const std::string& library_path) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load(library_path);
  // The built-in plugins too, so that examples may use a constraint or an analysis (a library
  // that is itself on the default path is loaded once).
  loader.load_default_plugins();
  Report all;
  for (const auto* m : registry.from_library(loader.loaded().front().library)) {
    Report r = check_model(registry, m->interface, m->decl.name);
    all.checks.insert(all.checks.end(), r.checks.begin(), r.checks.end());
  }
  return all;
}

}  // namespace rk::conformance

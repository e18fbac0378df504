// plugins [--doc NAME] and conform LIB_OR_NAME.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "command.hpp"
#include "rotorkit/conformance.hpp"
#include "rotorkit/kernel/input.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/registry.hpp"

namespace rk::cli {
namespace {

const ModelInfo& find_any(const Registry& registry, const std::string& name) {
  std::vector<std::string> names;
  for (const auto* m : registry.all()) {
    if (m->decl.name == name) return *m;
    for (const auto& a : m->decl.aliases)
      if (a == name) return *m;
    names.push_back(m->decl.name);
  }
  std::string near = closest_match(name, names);
  throw Error(fmt::format("no model named '{}' is loaded{}; `rotorkit plugins` lists them", name,
                          near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
}

std::string doc(const ModelInfo& m) {
  std::string out = fmt::format("{} '{}': {}\nplugin: {} {} ({})\n", m.interface, m.decl.name, m.decl.summary, m.plugin, m.plugin_version,
                                m.library);
  if (!m.decl.aliases.empty()) {
    out += "aliases:";
    for (const auto& a : m.decl.aliases) out += " " + a;
    out += "\n";
  }
  if (!m.decl.deprecated.empty()) out += "deprecated: " + m.decl.deprecated + "\n";
  out += "\nparameters:\n";
  for (const auto& p : m.decl.params) {
    out += fmt::format("  {:<14} {:<20} unit: {:<8} default: {:<14} range: {}\n      {}\n", p.name, p.type_text(),
                       p.unit.empty() ? "-" : p.unit, p.required() ? "(required)" : to_toml(*p.default_value),
                       p.range_text().empty() ? "-" : p.range_text(), p.doc);
  }
  if (!m.decl.removed.empty()) {
    out += "\nremoved parameters (refused):\n";
    for (const auto& [key, why] : m.decl.removed) out += fmt::format("  {:<14} {}\n", key, why);
  }
  // Only a template that a model file takes (a model it refuses gets the reason instead).
  if (const std::string why = not_read_from_model_files(m.interface, m.decl.name); !why.empty())
    out += fmt::format("\ntemplate: none; {} '{}' {}\n", m.interface, m.decl.name, why);
  else
    out += "\ntemplate:\n" + toml_template(m.interface, m.decl.name, m.decl.params);
  return out;
}

int plugins(const std::vector<std::string>& args, const Options&) {
  Registry registry;
  PluginLoader loader(registry);
  loader.load_default_plugins();
  if (args.size() == 2 && args[0] == "--doc") {
    std::fputs(doc(find_any(registry, args[1])).c_str(), stdout);
    return 0;
  }
  if (!args.empty()) throw Error("usage: rotorkit plugins [--doc NAME]");
  auto all = registry.all();
  std::sort(all.begin(), all.end(), [](auto* a, auto* b) { return std::tie(a->interface, a->decl.name) < std::tie(b->interface, b->decl.name); });
  std::printf("%-13s %-22s %-8s %-20s %s\n", "interface", "name", "version", "plugin", "summary");
  for (const auto* m : all)
    std::printf("%-13s %-22s %-8s %-20s %s\n", m->interface.c_str(), m->decl.name.c_str(), m->plugin_version.c_str(), m->plugin.c_str(),
                m->decl.summary.c_str());
  return 0;
}

int conform(const std::vector<std::string>& args, const Options& o) {
  if (args.size() != 1) throw Error("usage: rotorkit conform LIBRARY.so|MODEL_NAME");
  conformance::Report report;
  const std::string& what = args[0];
  if (std::filesystem::exists(what) || what.find(".so") != std::string::npos) {
    report = conformance::check_library(what);
  } else {
    Registry registry;
    PluginLoader loader(registry);
    loader.load_default_plugins();
    const ModelInfo& m = find_any(registry, what);
    report = conformance::check_model(registry, m.interface, m.decl.name);
  }
  std::string text = report.text();
  if (o.verbosity < 0) text = text.substr(text.rfind('\n', text.size() - 2) + 1);
  std::fputs(text.c_str(), stdout);
  return report.passed() ? 0 : static_cast<int>(ExitCode::conformance_failed);
}

CommandRegistration r1({"plugins", "plugins [--doc NAME]", "list loaded models, or document one", plugins});
CommandRegistration r2({"conform", "conform LIBRARY.so|NAME", "run the plugin conformance kit", conform});

}  // namespace
}  // namespace rk::cli

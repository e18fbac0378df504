// The one conversion of TOML values into validated Params, shared by every reader of TOML input
// (model files, section-driver cases, conformance examples).
#include "rotorkit/kernel/toml_params.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>

#include "rotorkit/error.hpp"
#include "rotorkit/registry.hpp"

namespace rk {

namespace fs = std::filesystem;

namespace {

struct Located {
  std::string file;
  std::string where(const toml::node& n) const { return fmt::format("{}:{}:{}", file, n.source().begin.line, n.source().begin.column); }
  [[noreturn]] void fail(const toml::node& n, const std::string& what) const { throw Error(fmt::format("{}: {}", where(n), what)); }
};

std::string article(const std::string& word) { return (std::string("aeiou").find(word[0]) != std::string::npos ? "an " : "a ") + word; }

std::string type_name(const toml::node& v) {
  switch (v.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a real";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

ParamValue convert(const Located& at, const toml::node& v, const ParamSpec& s, const std::string& context) {
  auto wrong = [&]() -> ParamValue {
    at.fail(v, fmt::format("{}: '{}' must be {} ({}), not {}", context, s.name, article(to_string(s.type)), s.doc, type_name(v)));
  };
  auto number = [&](const toml::node& n, double& out) {
    if (auto d = n.as_floating_point()) return out = d->get(), true;
    if (auto i = n.as_integer()) return out = static_cast<double>(i->get()), true;
    return false;
  };
  switch (s.type) {
    case ParamType::real: {
      double d;
      if (!number(v, d)) return wrong();
      return d;
    }
    case ParamType::integer:
      if (auto i = v.as_integer()) return static_cast<long>(i->get());
      return wrong();
    case ParamType::boolean:
      if (auto b = v.as_boolean()) return b->get();
      return wrong();
    case ParamType::text:
      if (auto str = v.as_string()) return str->get();
      return wrong();
    case ParamType::reals: {
      const auto* arr = v.as_array();
      if (!arr) return wrong();
      std::vector<double> out;
      for (const auto& e : *arr) {
        double d;
        if (!number(e, d)) at.fail(e, fmt::format("{}: every entry of '{}' must be a number", context, s.name));
        out.push_back(d);
      }
      return out;
    }
    case ParamType::texts: {
      const auto* arr = v.as_array();
      if (!arr) return wrong();
      std::vector<std::string> out;
      for (const auto& e : *arr) {
        auto str = e.value<std::string>();
        if (!str) at.fail(e, fmt::format("{}: every entry of '{}' must be a string", context, s.name));
        out.push_back(*str);
      }
      return out;
    }
    case ParamType::matrix: {
      const auto* arr = v.as_array();
      if (!arr) return wrong();
      RealMatrix out;
      for (const auto& row : *arr) {
        const auto* r = row.as_array();
        if (!r) at.fail(row, fmt::format("{}: every row of '{}' must be an array of numbers", context, s.name));
        std::vector<double> vals;
        for (const auto& e : *r) {
          double d;
          if (!number(e, d)) at.fail(e, fmt::format("{}: every entry of '{}' must be a number", context, s.name));
          vals.push_back(d);
        }
        out.push_back(std::move(vals));
      }
      return out;
    }
  }
  return wrong();
}

}  // namespace

Params read_params(const toml::table& t, const ParamList& spec, const std::vector<std::string>& reserved, const std::string& context,
                   const std::string& file) {
  const Located at{file};
  std::map<std::string, ParamValue> values;
  std::map<std::string, bool> given;
  std::vector<std::string> names = reserved;
  for (const auto& s : spec) names.push_back(s.name);
  for (const auto& [k, v] : t) {
    std::string key(k.str());
    if (std::find(reserved.begin(), reserved.end(), key) != reserved.end()) continue;
    const ParamSpec* s = nullptr;
    for (const auto& c : spec) {
      if (c.name == key) s = &c;
      for (const auto& old : c.renamed_from)
        if (old == key) {
          s = &c;
          spdlog::warn("{}: {}: key '{}' is now called '{}'", at.where(v), context, key, c.name);
        }
    }
    if (!s) {
      std::string near = closest_match(key, names);
      at.fail(v, fmt::format("{}: unknown key '{}'{}", context, key, near.empty() ? "" : fmt::format("; did you mean '{}'?", near)));
    }
    ParamValue value = convert(at, v, *s, context);
    if (auto why = s->violation(value); !why.empty()) at.fail(v, fmt::format("{}: '{}' {}", context, s->name, why));
    // A file is looked for beside the file that names it (when that is a file: not for text
    // read from elsewhere, whose models resolve paths themselves).
    if (s->refers == ParamRef::file)
      if (const auto* path = std::get_if<std::string>(&value); path && !path->empty()) {
        std::error_code ec;
        const fs::path written(file), named(*path);
        if (fs::is_regular_file(written, ec)) {
          const fs::path full = named.is_absolute() ? named : written.parent_path() / named;
          if (!fs::is_regular_file(full, ec))
            at.fail(v, fmt::format("{}: '{}' names the file '{}', which {} (looked for {})", context, s->name, *path,
                                   fs::exists(full, ec) ? "is not a regular file" : "does not exist", full.string()));
        }
      }
    values[s->name] = std::move(value);
    given[s->name] = true;
  }
  for (const auto& s : spec) {
    if (values.count(s.name)) continue;
    if (s.required())
      at.fail(t, fmt::format("{}: missing required key '{}' ({}{}{})", context, s.name, s.doc, s.unit.empty() ? "" : ", ", s.unit));
    values[s.name] = *s.default_value;
    given[s.name] = false;
  }
  return Params(std::move(values), std::move(given));
}

}  // namespace rk

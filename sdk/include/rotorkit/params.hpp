#pragma once
// Parameters are declared once per model (ParamSpec) and that one declaration drives input
// validation, `rotorkit plugins --doc`, TOML templates and the generated reference. Models
// receive validated values (Params) and never see toml++ types.
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace rk {

enum class ParamType { real, integer, boolean, text, reals, texts, matrix };
const char* to_string(ParamType t);

using RealMatrix = std::vector<std::vector<double>>;  // rows of a table, e.g. [[x, f], ...]
using ParamValue =
    std::variant<double, long, bool, std::string, std::vector<double>, std::vector<std::string>, RealMatrix>;

// Render a value as TOML text (used by templates, `export` and the docs).
std::string to_toml(const ParamValue& v);

// What a text (or texts) parameter names. A node: every name must be a node of the model (checked
// when the model is read, with the key's file:line), and inside a rotor's blade primitive it is
// renamed to each blade's copy. A file: resolved against the folder of the file it is written in
// and checked to exist when it is read (models open it with BuildContext::resolve_path).
enum class ParamRef { none, node, file };

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::real;
  std::string unit;  // SI unit, "1" for dimensionless numbers, "" for text and flags
  std::string doc;   // one sentence
  std::optional<ParamValue> default_value;  // none: the key is required
  std::optional<double> lower, upper;       // numeric range, applied to every element of a list
  bool lower_open = false, upper_open = false;
  std::vector<std::string> choices;         // allowed text values (text and texts)
  std::size_t min_size = 0, max_size = std::numeric_limits<std::size_t>::max();  // lists
  std::vector<std::string> renamed_from;    // old names still accepted, with a warning
  ParamRef refers = ParamRef::none;         // what a text value names (node_name, node_names, file_path)

  bool required() const { return !default_value.has_value(); }
  // The type as the docs and messages say it: "string", "node name", "array of node names", "file path", ...
  std::string type_text() const;

  // Chainable refinements: rk::real("k", "N/m", "stiffness").positive().def(1.0)
  ParamSpec& def(ParamValue v) { default_value = std::move(v); return *this; }
  ParamSpec& min(double v) { lower = v; lower_open = false; return *this; }
  ParamSpec& above(double v) { lower = v; lower_open = true; return *this; }
  ParamSpec& max(double v) { upper = v; upper_open = false; return *this; }
  ParamSpec& below(double v) { upper = v; upper_open = true; return *this; }
  ParamSpec& positive() { return above(0.0); }
  ParamSpec& non_negative() { return min(0.0); }
  ParamSpec& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
  ParamSpec& size(std::size_t lo, std::size_t hi) { min_size = lo; max_size = hi; return *this; }
  ParamSpec& size(std::size_t n) { return size(n, n); }
  ParamSpec& renamed(std::string old_name) { renamed_from.push_back(std::move(old_name)); return *this; }

  // Why `v` violates this spec, or "" when it is valid (type already checked).
  std::string violation(const ParamValue& v) const;
  // The range and choices as text, e.g. "> 0", "one of: a, b", "" when unconstrained.
  std::string range_text() const;
};

using ParamList = std::vector<ParamSpec>;

inline ParamSpec param(std::string name, ParamType type, std::string unit, std::string doc) {
  ParamSpec s;
  s.name = std::move(name), s.type = type, s.unit = std::move(unit), s.doc = std::move(doc);
  return s;
}
inline ParamSpec real(std::string n, std::string unit, std::string doc) { return param(std::move(n), ParamType::real, std::move(unit), std::move(doc)); }
inline ParamSpec integer(std::string n, std::string unit, std::string doc) { return param(std::move(n), ParamType::integer, std::move(unit), std::move(doc)); }
inline ParamSpec flag(std::string n, std::string doc) { return param(std::move(n), ParamType::boolean, "", std::move(doc)); }
inline ParamSpec text(std::string n, std::string doc) { return param(std::move(n), ParamType::text, "", std::move(doc)); }
inline ParamSpec reals(std::string n, std::string unit, std::string doc) { return param(std::move(n), ParamType::reals, std::move(unit), std::move(doc)); }
inline ParamSpec texts(std::string n, std::string doc) { return param(std::move(n), ParamType::texts, "", std::move(doc)); }
inline ParamSpec matrix(std::string n, std::string unit, std::string doc) { return param(std::move(n), ParamType::matrix, std::move(unit), std::move(doc)); }
// A node of the model, a list of them, a file (see ParamRef).
inline ParamSpec node_name(std::string n, std::string doc) { ParamSpec s = text(std::move(n), std::move(doc)); s.refers = ParamRef::node; return s; }
inline ParamSpec node_names(std::string n, std::string doc) { ParamSpec s = texts(std::move(n), std::move(doc)); s.refers = ParamRef::node; return s; }
inline ParamSpec file_path(std::string n, std::string doc) { ParamSpec s = text(std::move(n), std::move(doc)); s.refers = ParamRef::file; return s; }

// Validated values of one model instance: every declared parameter is present (given or default).
class Params {
 public:
  Params() = default;
  Params(std::map<std::string, ParamValue> values, std::map<std::string, bool> given)
      : values_(std::move(values)), given_(std::move(given)) {}

  double real(const std::string& n) const;
  long integer(const std::string& n) const;
  bool flag(const std::string& n) const;
  const std::string& text(const std::string& n) const;
  const std::vector<double>& reals(const std::string& n) const;
  const std::vector<std::string>& texts(const std::string& n) const;
  const RealMatrix& matrix(const std::string& n) const;
  // True when the user wrote the key (false when the default was taken).
  bool given(const std::string& n) const;
  const std::map<std::string, ParamValue>& values() const { return values_; }

  // Fill defaults and check values against a spec (for models built in code, e.g. tests).
  static Params from(const ParamList& spec, std::map<std::string, ParamValue> values);

 private:
  const ParamValue& at(const std::string& n) const;
  std::map<std::string, ParamValue> values_;
  std::map<std::string, bool> given_;
};

}  // namespace rk

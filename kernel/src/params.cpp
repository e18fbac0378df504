#include "rotorkit/params.hpp"

#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "rotorkit/error.hpp"

namespace rk {

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::real: return "real";
    case ParamType::integer: return "integer";
    case ParamType::boolean: return "boolean";
    case ParamType::text: return "string";
    case ParamType::reals: return "array of reals";
    case ParamType::texts: return "array of strings";
    case ParamType::matrix: return "array of real arrays";
  }
  return "?";
}

std::string ParamSpec::type_text() const {
  if (refers == ParamRef::node) return type == ParamType::texts ? "array of node names" : "node name";
  if (refers == ParamRef::file) return "file path";
  return to_string(type);
}

namespace {

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  std::string s = fmt::format("{}", v);  // shortest representation that round-trips
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string join_numbers(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + number(v[i]);
  return out + "]";
}

}  // namespace

std::string to_toml(const ParamValue& v) {
  struct Visitor {
    std::string operator()(double d) const { return number(d); }
    std::string operator()(long i) const { return std::to_string(i); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::string& s) const { return quoted(s); }
    std::string operator()(const std::vector<double>& v) const { return join_numbers(v); }
    std::string operator()(const std::vector<std::string>& v) const {
      std::string out = "[";
      for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + quoted(v[i]);
      return out + "]";
    }
    std::string operator()(const RealMatrix& m) const {
      std::string out = "[";
      for (std::size_t i = 0; i < m.size(); ++i) out += (i ? ", " : "") + join_numbers(m[i]);
      return out + "]";
    }
  };
  return std::visit(Visitor{}, v);
}

std::string ParamSpec::range_text() const {
  std::vector<std::string> parts;
  if (lower && upper) {
    parts.push_back(fmt::format("{} {} .. {} {}", lower_open ? "(" : "[", number(*lower), number(*upper), upper_open ? ")" : "]"));
  } else if (lower) {
    parts.push_back(fmt::format("{} {}", lower_open ? ">" : ">=", number(*lower)));
  } else if (upper) {
    parts.push_back(fmt::format("{} {}", upper_open ? "<" : "<=", number(*upper)));
  }
  if (!choices.empty()) {
    std::string c = "one of:";
    for (std::size_t i = 0; i < choices.size(); ++i) c += (i ? ", " : " ") + choices[i];
    parts.push_back(c);
  }
  if (min_size > 0 || max_size != std::numeric_limits<std::size_t>::max()) {
    if (min_size == max_size)
      parts.push_back(fmt::format("{} entries", min_size));
    else if (max_size == std::numeric_limits<std::size_t>::max())
      parts.push_back(fmt::format("at least {} entries", min_size));
    else
      parts.push_back(fmt::format("{} to {} entries", min_size, max_size));
  }
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? "; " : "") + parts[i];
  return out;
}

std::string ParamSpec::violation(const ParamValue& v) const {
  auto check_number = [&](double x) -> std::string {
    if (!std::isfinite(x)) return fmt::format("{} is not a finite number", number(x));
    bool low = lower && (lower_open ? !(x > *lower) : !(x >= *lower));
    bool high = upper && (upper_open ? !(x < *upper) : !(x <= *upper));
    if (low || high) return fmt::format("{} is out of range (expected {})", number(x), range_text());
    return "";
  };
  auto check_choice = [&](const std::string& s) -> std::string {
    if (choices.empty()) return "";
    for (const auto& c : choices)
      if (c == s) return "";
    return fmt::format("\"{}\" is not allowed (expected {})", s, range_text());
  };
  auto check_size = [&](std::size_t n) -> std::string {
    if (n < min_size || n > max_size) return fmt::format("has {} entries (expected {})", n, range_text());
    return "";
  };
  std::string why;
  if (auto d = std::get_if<double>(&v)) {
    why = check_number(*d);
  } else if (auto i = std::get_if<long>(&v)) {
    why = check_number(static_cast<double>(*i));
  } else if (auto s = std::get_if<std::string>(&v)) {
    why = check_choice(*s);
  } else if (auto r = std::get_if<std::vector<double>>(&v)) {
    why = check_size(r->size());
    for (std::size_t k = 0; why.empty() && k < r->size(); ++k) {
      why = check_number((*r)[k]);
      if (!why.empty()) why = fmt::format("entry {}: {}", k + 1, why);
    }
  } else if (auto t = std::get_if<std::vector<std::string>>(&v)) {
    why = check_size(t->size());
    for (std::size_t k = 0; why.empty() && k < t->size(); ++k) why = check_choice((*t)[k]);
  } else if (auto m = std::get_if<RealMatrix>(&v)) {
    why = check_size(m->size());
    for (std::size_t k = 0; why.empty() && k < m->size(); ++k)
      for (double x : (*m)[k])
        if (why.empty()) why = check_number(x);
  }
  return why;
}

bool Params::given(const std::string& n) const {
  auto it = given_.find(n);
  return it != given_.end() && it->second;
}

const ParamValue& Params::at(const std::string& n) const {
  auto it = values_.find(n);
  if (it == values_.end()) throw Error("internal: parameter '" + n + "' is not declared by this model", ExitCode::internal_error);
  return it->second;
}

namespace {
template <class T>
const T& get_as(const ParamValue& v, const std::string& n, const char* want) {
  if (auto p = std::get_if<T>(&v)) return *p;
  throw Error(fmt::format("internal: parameter '{}' is not of type {}", n, want), ExitCode::internal_error);
}
}  // namespace

double Params::real(const std::string& n) const {
  const auto& v = at(n);
  if (auto i = std::get_if<long>(&v)) return static_cast<double>(*i);
  return get_as<double>(v, n, "real");
}
long Params::integer(const std::string& n) const { return get_as<long>(at(n), n, "integer"); }
bool Params::flag(const std::string& n) const { return get_as<bool>(at(n), n, "boolean"); }
const std::string& Params::text(const std::string& n) const { return get_as<std::string>(at(n), n, "string"); }
const std::vector<double>& Params::reals(const std::string& n) const { return get_as<std::vector<double>>(at(n), n, "array of reals"); }
const std::vector<std::string>& Params::texts(const std::string& n) const { return get_as<std::vector<std::string>>(at(n), n, "array of strings"); }
const RealMatrix& Params::matrix(const std::string& n) const { return get_as<RealMatrix>(at(n), n, "array of real arrays"); }

Params Params::from(const ParamList& spec, std::map<std::string, ParamValue> values) {
  std::map<std::string, bool> given;
  for (const auto& [k, v] : values) {
    bool known = false;
    for (const auto& s : spec) known = known || s.name == k;
    if (!known) throw Error("unknown parameter '" + k + "'");
  }
  for (const auto& s : spec) {
    auto it = values.find(s.name);
    given[s.name] = it != values.end();
    if (it == values.end()) {
      if (s.required()) throw Error("missing required parameter '" + s.name + "'");
      values[s.name] = *s.default_value;
    } else if (auto why = s.violation(it->second); !why.empty()) {
      throw Error("parameter '" + s.name + "': " + why);
    }
  }
  return Params(std::move(values), std::move(given));
}

}  // namespace rk

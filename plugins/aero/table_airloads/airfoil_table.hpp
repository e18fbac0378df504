#pragma once
// Airfoil coefficient tables (cl, cd, cm vs alpha for several Mach numbers), the C81 and AeroDyn
// readers, and C1 interpolation: monotone piecewise-cubic Hermite (Fritsch-Carlson) in alpha and
// in Mach, constant outside the Mach range.  Header-only so that other aero plugins (unsteady,
// dynamic stall) reuse it without linking each other.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <rotorkit/error.hpp>
#include <rotorkit/params.hpp>

namespace rk::aero {

// Monotone cubic Hermite slopes (Fritsch & Carlson, SIAM J. Numer. Anal. 17, 1980).
inline std::vector<double> pchip_slopes(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  std::vector<double> d(n, 0.0);
  if (n < 2) return d;
  std::vector<double> h(n - 1), s(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) h[i] = x[i + 1] - x[i], s[i] = (y[i + 1] - y[i]) / h[i];
  if (n == 2) return {s[0], s[0]};
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (s[i - 1] * s[i] <= 0.0) d[i] = 0.0;
    else {
      const double w1 = 2 * h[i] + h[i - 1], w2 = h[i] + 2 * h[i - 1];
      d[i] = (w1 + w2) / (w1 / s[i - 1] + w2 / s[i]);
    }
  }
  auto end = [](double h0, double h1, double s0, double s1) {
    double e = ((2 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
    if (e * s0 <= 0) return 0.0;
    if (s0 * s1 <= 0 && std::abs(e) > std::abs(3 * s0)) return 3 * s0;
    return e;
  };
  d[0] = end(h[0], h[1], s[0], s[1]);
  d[n - 1] = end(h[n - 2], h[n - 3], s[n - 2], s[n - 3]);
  return d;
}

// One curve y(x) with its Hermite slopes; constant beyond the ends.
struct Curve {
  std::vector<double> x, y, d;
  void finish() { d = pchip_slopes(x, y); }
  double operator()(double v) const {
    if (x.size() == 1) return y[0];
    if (v <= x.front()) return y.front();
    if (v >= x.back()) return y.back();
    const std::size_t i = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), v) - x.begin()) - 1;
    const double h = x[i + 1] - x[i], t = (v - x[i]) / h, t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * y[i] + (t3 - 2 * t2 + t) * h * d[i] + (-2 * t3 + 3 * t2) * y[i + 1] + (t3 - t2) * h * d[i + 1];
  }
};

// A coefficient vs (alpha, Mach): one alpha curve per Mach number.
struct Table2 {
  std::vector<double> mach;   // increasing
  std::vector<Curve> curves;  // per Mach; x = alpha in rad, increasing
  double operator()(double alpha, double m) const {
    if (curves.size() == 1) return curves[0](alpha);
    Curve across;
    across.x = mach;
    for (const auto& c : curves) across.y.push_back(c(alpha));
    across.finish();
    return across(m);
  }
};

struct AirfoilTable {
  std::string title;
  Table2 cl, cd, cm;
  bool has_cm = true;
  // Scalar properties found in the file (AeroDyn UA block: alpha0, Cn1, C_nalpha, ...), by name,
  // each with the file:line it was read from; a property given as "default" is absent.
  struct Property {
    std::string name;
    double value;
    std::string where;
  };
  std::vector<Property> properties;
  double property(const std::string& name, double fallback) const {
    for (const auto& p : properties)
      if (p.name == name) return p.value;
    return fallback;
  }
};

namespace detail {

inline std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r"), e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

inline bool to_number(const std::string& text, double& out) {
  std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}

// Text that reads as a number only beyond the range of a double ("1e400", "inf", "nan").
inline bool overflows(const std::string& text) {
  std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  return end && *end == '\0' && !std::isfinite(v);
}

// The magnitude a table coefficient (cl, cd, cm) may have: no airfoil comes near it, and beyond it
// the loads computed from the table (q c^2 cm, squares in the solvers) could overflow.
inline constexpr double max_coefficient = 100.0;

struct Lines {
  std::string file;
  std::vector<std::string> lines;
  std::size_t next = 0;
  explicit Lines(const std::string& path) : file(path) {
    std::ifstream in(path);
    if (!in) throw Error("cannot open airfoil table file '" + path + "'");
    std::string l;
    while (std::getline(in, l)) {
      if (!l.empty() && l.back() == '\r') l.pop_back();
      lines.push_back(l);
    }
  }
  std::string where(std::size_t index) const { return file + ":" + std::to_string(index + 1); }
  [[noreturn]] void fail(std::size_t index, const std::string& what) const { throw Error(where(index) + ": " + what); }
  const std::string& take(const std::string& expected) {
    if (next >= lines.size()) throw Error(file + ":" + std::to_string(lines.size()) + ": the file ends where " + expected + " was expected");
    return lines[next++];
  }
};

inline std::string fmt_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Fixed 7-character fields of a C81 line from column `first` (0-based); at most `max` fields.
inline std::vector<double> c81_fields(Lines& f, std::size_t index, std::size_t first, std::size_t count, const std::string& what) {
  const std::string& l = f.lines[index];
  std::vector<double> out;
  for (std::size_t k = 0; k < count; ++k) {
    std::size_t col = first + 7 * k;
    std::string field = col < l.size() ? l.substr(col, 7) : "";
    double v;
    if (!to_number(field, v))
      f.fail(index, "column " + std::to_string(col + 1) + ": expected " + what + " in a 7-character field, found '" + trim(field) + "'" +
                        (overflows(field) ? " (not a finite number)" : ""));
    out.push_back(v);
  }
  return out;
}

// A C81 block: Mach numbers (after 7 blank columns, 9 per line), then rows of alpha and values.
inline Table2 c81_block(Lines& f, int n_mach, int n_alpha, const std::string& name) {
  if (n_mach < 1 || n_alpha < 2) f.fail(0, "the " + name + " table needs at least 1 Mach number and 2 angles of attack");
  std::vector<double> mach;
  while (static_cast<int>(mach.size()) < n_mach) {
    f.take("the Mach numbers of the " + name + " table");
    std::size_t want = std::min<std::size_t>(9, n_mach - mach.size());
    auto v = c81_fields(f, f.next - 1, 7, want, "a Mach number of the " + name + " table");
    mach.insert(mach.end(), v.begin(), v.end());
  }
  for (std::size_t i = 0; i < mach.size(); ++i) {
    if (mach[i] < 0.0 || mach[i] > 10.0) f.fail(f.next - 1, "Mach number " + fmt_number(mach[i]) + " of the " + name + " table is outside 0..10");
    if (i > 0 && !(mach[i] > mach[i - 1])) f.fail(f.next - 1, "the Mach numbers of the " + name + " table must increase");
  }
  Table2 t;
  t.mach = mach;
  t.curves.resize(mach.size());
  double last_alpha = -1e300;
  for (int r = 0; r < n_alpha; ++r) {
    f.take("row " + std::to_string(r + 1) + " of the " + name + " table");
    std::size_t row_line = f.next - 1;
    auto first = c81_fields(f, row_line, 0, 1 + std::min(9, n_mach), name + " data");
    double alpha = first[0];
    if (alpha < -180.0 - 1e-9 || alpha > 180.0 + 1e-9) f.fail(row_line, "angle of attack " + trim(f.lines[row_line].substr(0, 7)) + " deg is outside -180..180");
    if (!(alpha > last_alpha)) f.fail(row_line, "angles of attack of the " + name + " table must increase");
    last_alpha = alpha;
    std::vector<double> vals(first.begin() + 1, first.end());
    while (static_cast<int>(vals.size()) < n_mach) {
      f.take("a continuation line of the " + name + " table");
      auto more = c81_fields(f, f.next - 1, 7, std::min<std::size_t>(9, n_mach - vals.size()), name + " data");
      vals.insert(vals.end(), more.begin(), more.end());
    }
    for (int m = 0; m < n_mach; ++m) {
      if (std::abs(vals[m]) > max_coefficient)
        f.fail(f.next - 1, name + " coefficient " + fmt_number(vals[m]) + " at " + fmt_number(alpha) + " deg is outside -100..100");
      t.curves[m].x.push_back(alpha * std::numbers::pi / 180.0);
      t.curves[m].y.push_back(vals[m]);
    }
  }
  for (auto& c : t.curves) c.finish();
  return t;
}

}  // namespace detail

// C81 format (the rotorcraft airfoil table of C81/CAMRAD/RCAS): a title in columns 1-30 and six
// 2-digit counts (Mach and alpha counts of the lift, drag and moment tables) in columns 31-42;
// then each table: Mach numbers in 7-character fields after 7 blank columns (9 per line), and
// rows of alpha (deg) followed by one value per Mach number (9 per line, continuation lines
// indented 7 columns).
inline AirfoilTable read_c81(const std::string& path) {
  detail::Lines f(path);
  if (f.lines.empty()) throw Error(path + ":1: the C81 file is empty");
  const std::string& head = f.take("the C81 title line");
  AirfoilTable t;
  t.title = detail::trim(head.substr(0, std::min<std::size_t>(30, head.size())));
  int counts[6];
  for (int k = 0; k < 6; ++k) {
    std::size_t col = 30 + 2 * k;
    std::string field = col < head.size() ? head.substr(col, 2) : "";
    double v;
    if (!detail::to_number(field, v) || v != std::floor(v))
      f.fail(0, "columns " + std::to_string(col + 1) + "-" + std::to_string(col + 2) +
                    ": expected the C81 table size (6 two-digit counts after a 30-character title), found '" + detail::trim(field) + "'");
    counts[k] = static_cast<int>(v);
  }
  t.cl = detail::c81_block(f, counts[0], counts[1], "lift");
  t.cd = detail::c81_block(f, counts[2], counts[3], "drag");
  t.cm = detail::c81_block(f, counts[4], counts[5], "moment");
  for (std::size_t i = f.next; i < f.lines.size(); ++i)
    if (!detail::trim(f.lines[i]).empty()) f.fail(i, "unexpected text after the moment table (the counts on line 1 may be wrong)");
  return t;
}

namespace detail {

// The numeric entries of an AeroDyn airfoil file before the table and the range each must lie in
// (AirfoilInfo v1.01 and the OpenFAST UA documentation; bounds wide enough for any airfoil, tight
// enough that the dynamic-stall equations stay finite). "default" (quoted or not, any case) leaves
// the model's own default where AeroDyn allows it.
struct AerodynEntry {
  const char* name;
  double lo, hi;
  bool lo_open, hi_open, whole, may_default;
};

inline const std::vector<AerodynEntry>& aerodyn_entries() {
  static const std::vector<AerodynEntry> e = {
      {"InterpOrd", 1, 3, false, false, true, true},     {"NonDimArea", 0, 100, true, false, false, false},
      {"NumCoords", 0, 1e9, false, false, true, false},  {"NumTabs", 1, 1e6, false, false, true, false},
      {"Re", 0, 1e6, true, false, false, false},         {"UserProp", -1e6, 1e6, false, false, false, false},
      {"alpha0", -180, 180, false, false, false, true},  {"alpha1", -180, 180, false, false, false, true},
      {"alpha2", -180, 180, false, false, false, true},  {"alphaUpper", -180, 180, false, false, false, true},
      {"alphaLower", -180, 180, false, false, false, true}, {"eta_e", 0, 1, true, false, false, true},
      {"C_nalpha", 0, 50, false, false, false, true},    {"T_f0", 0, 1000, true, false, false, true},
      {"T_V0", 0, 1000, true, false, false, true},       {"T_p", 0, 1000, true, false, false, true},
      {"T_VL", 0, 1000, true, false, false, true},       {"b1", 0, 100, true, false, false, true},
      {"b2", 0, 100, true, false, false, true},          {"b5", 0, 100, true, false, false, true},
      {"A1", 0, 1, true, true, false, true},             {"A2", 0, 1, true, true, false, true},
      {"A5", 0, 1, false, false, false, true},           {"S1", -1000, 1000, false, false, false, true},
      {"S2", -1000, 1000, false, false, false, true},    {"S3", -1000, 1000, false, false, false, true},
      {"S4", -1000, 1000, false, false, false, true},    {"Cn1", 0, 10, false, false, false, true},
      {"Cn2", -10, 0, false, false, false, true},        {"St_sh", 0, 1, true, false, false, true},
      {"Cd0", 0, 2, false, false, false, true},          {"Cm0", -2, 2, false, false, false, true},
      {"k0", -100, 100, false, false, false, true},      {"k1", -100, 100, false, false, false, true},
      {"k2", -100, 100, false, false, false, true},      {"k3", -100, 100, false, false, false, true},
      {"k1_hat", -100, 100, false, false, false, true},  {"x_cp_bar", 0, 0.5, false, false, false, true},
      {"UACutout", 0, 180, false, false, false, true},   {"UACutout_delta", 0, 180, false, false, false, true},
      {"filtCutOff", 0, 100, false, false, false, true},
  };
  return e;
}

inline std::string unquoted_lower(std::string t) {
  if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'') && t.back() == t.front()) t = t.substr(1, t.size() - 2);
  for (auto& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return t;
}

}  // namespace detail

// AeroDyn (OpenFAST AirfoilInfo) polar file: '!' comment lines, "value  Name  ! comment" lines,
// NumTabs (the first table is used), the unsteady-aero constants (kept as properties, each checked
// against its range), NumAlf, then NumAlf rows of alpha (deg), cl, cd and optionally cm (and
// further columns, ignored).
inline AirfoilTable read_aerodyn(const std::string& path) {
  detail::Lines f(path);
  AirfoilTable t;
  t.title = path;
  auto tokens = [](const std::string& l) {
    std::istringstream s(l);
    std::vector<std::string> out;
    std::string w;
    while (s >> w) {
      if (w[0] == '!') break;
      out.push_back(w);
    }
    return out;
  };
  std::size_t i = 0;
  long num_alf = -1;
  for (; i < f.lines.size(); ++i) {
    auto w = tokens(f.lines[i]);
    if (w.size() < 2) continue;
    double v;
    if (w[1] == "NumAlf") {
      if (!detail::to_number(w[0], v) || v < 2 || v != std::floor(v)) f.fail(i, "NumAlf must be an integer of at least 2, found '" + w[0] + "'");
      const std::size_t after = f.lines.size() - i - 1;
      if (v > static_cast<double>(after))
        f.fail(i, "NumAlf is " + w[0] + " but only " + std::to_string(after) + " lines follow it, so the table cannot have that many rows");
      num_alf = static_cast<long>(v);
      ++i;
      break;
    }
    const auto& entries = detail::aerodyn_entries();
    auto rule = std::find_if(entries.begin(), entries.end(), [&](const detail::AerodynEntry& e) { return w[1] == e.name; });
    if (rule != entries.end()) {
      if (rule->may_default && detail::unquoted_lower(w[0]) == "default") continue;
      if (!detail::to_number(w[0], v))
        f.fail(i, w[1] + " must be a number" + std::string(rule->may_default ? " or \"default\"" : "") + ", found '" + w[0] + "'" +
                      (detail::overflows(w[0]) ? " (not a finite number)" : ""));
      const bool low = rule->lo_open ? !(v > rule->lo) : !(v >= rule->lo), high = rule->hi_open ? !(v < rule->hi) : !(v <= rule->hi);
      if (low || high || (rule->whole && v != std::floor(v)))
        f.fail(i, w[1] + " = " + w[0] + " is outside its range: " + (rule->whole ? "a whole number " : "") + (rule->lo_open ? "above " : "from ") +
                      detail::fmt_number(rule->lo) + (rule->hi_open ? " and below " : " to ") + detail::fmt_number(rule->hi));
      t.properties.push_back({w[1], v, f.where(i)});
    } else if (w[1] == "InclUAdata") {
      const std::string b = detail::unquoted_lower(w[0]);
      if (b != "true" && b != "false" && b != "t" && b != "f") f.fail(i, "InclUAdata must be True or False, found '" + w[0] + "'");
    } else if (detail::to_number(w[0], v)) {
      t.properties.push_back({w[1], v, f.where(i)});
    } else if (detail::overflows(w[0])) {
      f.fail(i, w[1] + " = " + w[0] + " is not a finite number");
    }
  }
  if (num_alf < 0) throw Error(path + ": no 'NumAlf' line found; is this an AeroDyn airfoil file?");
  Curve cl, cd, cm;
  std::size_t columns = 0, first_row = 0;
  for (; i < f.lines.size() && static_cast<long>(cl.x.size()) < num_alf; ++i) {
    std::string l = detail::trim(f.lines[i]);
    if (l.empty() || l[0] == '!') continue;
    auto w = tokens(l);
    if (columns == 0) {
      if (w.size() < 3) f.fail(i, "the first table row needs 3 or 4 numbers (alpha, cl, cd[, cm]), found " + std::to_string(w.size()));
      columns = w.size(), first_row = i;
    } else if (w.size() != columns) {
      f.fail(i, "expected " + std::to_string(columns) + " numbers like the first table row (line " + std::to_string(first_row + 1) + "), found " +
                    std::to_string(w.size()));
    }
    double v[4] = {0, 0, 0, 0};
    for (std::size_t k = 0; k < w.size() && k < 4; ++k)
      if (!detail::to_number(w[k], v[k])) f.fail(i, "'" + w[k] + "' is not " + (detail::overflows(w[k]) ? "a finite number" : "a number"));
    if (v[0] < -180.0 - 1e-9 || v[0] > 180.0 + 1e-9) f.fail(i, "angle of attack " + w[0] + " deg is outside -180..180");
    static const char* names[4] = {"alpha", "cl", "cd", "cm"};
    for (std::size_t k = 1; k < w.size() && k < 4; ++k)
      if (std::abs(v[k]) > detail::max_coefficient) f.fail(i, std::string(names[k]) + " " + w[k] + " is outside -100..100");
    const double a = v[0] * std::numbers::pi / 180.0;
    if (!cl.x.empty() && !(a > cl.x.back())) f.fail(i, "angles of attack must increase");
    cl.x.push_back(a), cd.x.push_back(a), cm.x.push_back(a);
    cl.y.push_back(v[1]), cd.y.push_back(v[2]), cm.y.push_back(v[3]);
  }
  if (static_cast<long>(cl.x.size()) < num_alf)
    throw Error(path + ":" + std::to_string(f.lines.size()) + ": the file ends after " + std::to_string(cl.x.size()) + " of " +
                std::to_string(num_alf) + " table rows");
  t.has_cm = columns >= 4;
  cl.finish(), cd.finish(), cm.finish();
  t.cl = {{0.0}, {cl}}, t.cd = {{0.0}, {cd}}, t.cm = {{0.0}, {cm}};
  return t;
}

// By extension/content: ".c81" or a first line with counts in columns 31-42 is C81; a file with a
// NumAlf line is AeroDyn.
inline AirfoilTable read_airfoil_table(const std::string& path, const std::string& format) {
  std::string fmt = format;
  if (fmt == "auto") {
    std::ifstream in(path);
    if (!in) throw Error("cannot open airfoil table file '" + path + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    fmt = ss.str().find("NumAlf") != std::string::npos ? "aerodyn" : "c81";
  }
  return fmt == "aerodyn" ? read_aerodyn(path) : read_c81(path);
}

inline Table2 inline_table(const Params& p, const std::string& key) {
  const auto& alpha = p.reals("alpha_deg");
  const auto& mach = p.reals("mach");
  const auto& rows = p.matrix(key);
  if (rows.size() != mach.size())
    throw Error("'" + key + "' has " + std::to_string(rows.size()) + " rows but 'mach' has " + std::to_string(mach.size()) + " entries (one row per Mach number)");
  Table2 t;
  t.mach = mach;
  for (std::size_t i = 1; i < mach.size(); ++i)
    if (!(mach[i] > mach[i - 1])) throw Error("'mach' must increase");
  for (std::size_t i = 1; i < alpha.size(); ++i)
    if (!(alpha[i] > alpha[i - 1])) throw Error("'alpha_deg' must increase");
  for (const auto& r : rows) {
    if (r.size() != alpha.size())
      throw Error("every row of '" + key + "' needs " + std::to_string(alpha.size()) + " values (one per entry of 'alpha_deg')");
    Curve c;
    for (double a : alpha) c.x.push_back(a * std::numbers::pi / 180.0);
    c.y = r;
    c.finish();
    t.curves.push_back(std::move(c));
  }
  return t;
}

// The inline table of the parameters alpha_deg, mach, cl, cd, cm (see table_params()).
inline AirfoilTable inline_airfoil_table(const Params& p) {
  if (p.reals("alpha_deg").size() < 2) throw Error("give 'file' or an inline table with at least two entries in 'alpha_deg'");
  AirfoilTable t;
  t.title = "inline table";
  t.cl = inline_table(p, "cl");
  t.cd = inline_table(p, "cd");
  t.cm = inline_table(p, "cm");
  return t;
}

// The table parameters shared by every table-driven section model (one declaration, one reader).
inline ParamList table_params() {
  return {
      file_path("file", "airfoil table file (C81 or AeroDyn polar), relative to the input file; empty: use the inline table").def(std::string()),
      text("format", "table file format; auto: AeroDyn when the file has a NumAlf line, else C81").one_of({"auto", "c81", "aerodyn"}).def(std::string("auto")),
      reals("alpha_deg", "deg", "inline table: angles of attack, increasing").def(std::vector<double>{}),
      reals("mach", "1", "inline table: Mach numbers, increasing (one row of cl, cd, cm each)").def(std::vector<double>{0.0}),
      matrix("cl", "1", "inline table: lift coefficient, one row per Mach number").def(RealMatrix{}),
      matrix("cd", "1", "inline table: drag coefficient, one row per Mach number").def(RealMatrix{}),
      matrix("cm", "1", "inline table: quarter-chord moment coefficient, one row per Mach number").def(RealMatrix{}),
  };
}

// The table named by the parameters: the file (resolved by the caller) or the inline table.
inline AirfoilTable airfoil_table_from(const Params& p, const std::string& resolved_file) {
  if (!p.text("file").empty()) {
    if (p.given("alpha_deg") || p.given("cl")) throw Error("give either 'file' or an inline table (alpha_deg, mach, cl, cd, cm), not both");
    return read_airfoil_table(resolved_file, p.text("format"));
  }
  return inline_airfoil_table(p);
}

}  // namespace rk::aero

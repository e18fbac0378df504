#include "matrix_files.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <rotorkit/error.hpp>

namespace rkdm {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, int line, const std::string& what) {
  throw rk::Error(fmt::format("{}:{}: {}", file.string(), line, what));
}

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// NASTRAN real: 1.5, 1.5E3, 1.5D+03, and the implicit exponent 1.5+3 / -2.-4.
bool parse_nastran_real(std::string s, double& out) {
  s = upper(trim(s));
  if (s.empty()) return false;
  for (auto& c : s)
    if (c == 'D') c = 'E';
  if (s.find('E') == std::string::npos) {
    for (std::size_t i = 1; i < s.size(); ++i)
      if ((s[i] == '+' || s[i] == '-') && s[i - 1] != 'E') {
        s = s.substr(0, i) + "E" + s.substr(i);
        break;
      }
  }
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}

// The largest magnitude a matrix or force entry may have: beyond it, products in the assembly and
// the solvers (K q, squares in norms) leave the range of a double and the residual is not finite.
constexpr double max_entry = 1e100;
std::string too_large(double v) {
  return fmt::format("{:g} is larger in magnitude than {:g}, the largest entry accepted (the products of the solution would overflow)", v, max_entry);
}

bool parse_integer(const std::string& s, long& out) {
  std::string t = trim(s);
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtol(t.c_str(), &end, 10);
  return end && *end == '\0';
}

}  // namespace

MarketMatrix read_matrix_market(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw rk::Error(fmt::format("cannot read Matrix Market file {}", file.string()));
  std::string line;
  int n = 0;
  if (!std::getline(in, line)) fail(file, 1, "the file is empty; a Matrix Market file starts with '%%MatrixMarket matrix ...'");
  ++n;
  std::istringstream head(lower(line));
  std::string banner, object, format, field, symmetry;
  head >> banner >> object >> format >> field >> symmetry;
  if (banner != "%%matrixmarket" || object != "matrix")
    fail(file, n, "the first line must be '%%MatrixMarket matrix coordinate|array real general|symmetric'");
  if (format != "coordinate" && format != "array") fail(file, n, fmt::format("format '{}' is not coordinate or array", format));
  if (field != "real" && field != "integer" && field != "double")
    fail(file, n, fmt::format("field '{}' is not supported (real or integer matrices only)", field));
  if (symmetry != "general" && symmetry != "symmetric")
    fail(file, n, fmt::format("symmetry '{}' is not supported (general or symmetric)", symmetry));
  MarketMatrix m;
  m.symmetric = symmetry == "symmetric";
  const bool coordinate = format == "coordinate";
  long nnz = -1, read = 0;
  bool sized = false;
  long array_index = 0;
  while (std::getline(in, line)) {
    ++n;
    std::string t = trim(line);
    if (t.empty() || t[0] == '%') continue;
    std::istringstream is(t);
    std::vector<std::string> words;
    for (std::string w; is >> w;) words.push_back(w);
    if (!sized) {
      const std::size_t want = coordinate ? 3 : 2;
      long v[3] = {0, 0, 0};
      if (words.size() != want) fail(file, n, fmt::format("the size line has {} numbers; expected {} ({})", words.size(), want, coordinate ? "rows columns entries" : "rows columns"));
      for (std::size_t k = 0; k < want; ++k)
        if (!parse_integer(words[k], v[k]) || v[k] < 0) fail(file, n, fmt::format("'{}' is not a non-negative integer", words[k]));
      m.rows = v[0], m.cols = v[1], nnz = coordinate ? v[2] : -1;
      if (m.symmetric && m.rows != m.cols) fail(file, n, fmt::format("a symmetric matrix must be square, not {}x{}", m.rows, m.cols));
      sized = true;
      continue;
    }
    const std::size_t want = coordinate ? 3 : 1;
    if (words.size() != want)
      fail(file, n, fmt::format("an entry line has {} columns; expected {} ({})", words.size(), want, coordinate ? "row column value" : "value"));
    Entry e;
    e.line = n;
    if (coordinate) {
      if (!parse_integer(words[0], e.row) || !parse_integer(words[1], e.col)) fail(file, n, "row and column must be integers");
      if (e.row < 1 || e.row > m.rows || e.col < 1 || e.col > m.cols)
        fail(file, n, fmt::format("entry ({}, {}) is outside the {}x{} matrix", e.row, e.col, m.rows, m.cols));
    } else {
      // Column-major; symmetric arrays hold the lower triangle column by column.
      long col = 0, idx = array_index;
      if (!m.symmetric) {
        if (idx >= m.rows * m.cols) fail(file, n, fmt::format("more than {} values for a {}x{} array", m.rows * m.cols, m.rows, m.cols));
        col = idx / m.rows, e.row = idx % m.rows + 1, e.col = col + 1;
      } else {
        long c = 0;
        while (c < m.cols && idx >= m.rows - c) idx -= m.rows - c, ++c;
        if (c >= m.cols) fail(file, n, "more values than the lower triangle of the symmetric array holds");
        e.col = c + 1, e.row = c + idx + 1;
      }
      ++array_index;
    }
    char* end = nullptr;
    e.value = std::strtod(words.back().c_str(), &end);
    if (!end || *end != '\0' || !std::isfinite(e.value)) fail(file, n, fmt::format("'{}' is not a finite number", words.back()));
    if (std::abs(e.value) > max_entry) fail(file, n, too_large(e.value));
    if (m.symmetric && e.col > e.row)
      fail(file, n, fmt::format("entry ({}, {}) is above the diagonal of a matrix declared symmetric (give the lower triangle only)", e.row, e.col));
    m.entries.push_back(e);
    ++read;
  }
  if (!sized) fail(file, n, "the size line is missing");
  if (coordinate && read != nnz) fail(file, n, fmt::format("the size line announces {} entries but the file has {}", nnz, read));
  if (!coordinate) {
    const long want = m.symmetric ? m.rows * (m.rows + 1) / 2 : m.rows * m.cols;
    if (read != want) fail(file, n, fmt::format("the {}x{} array needs {} values but the file has {}", m.rows, m.cols, want, read));
  }
  if (m.symmetric) {
    const std::size_t count = m.entries.size();
    for (std::size_t k = 0; k < count; ++k) {
      Entry e = m.entries[k];
      if (e.row != e.col) std::swap(e.row, e.col), m.entries.push_back(e);
    }
  }
  return m;
}

namespace {

struct Field {
  std::string text;
  int line = 0;
};

struct Card {
  std::vector<Field> fields;  // fields[0] is the card name
};

// Split bulk data into cards: small field (8 columns), large field (name ending in '*', 16
// columns, '*' continuations) and free field (commas). Comments start with '$'.
std::vector<Card> read_cards(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw rk::Error(fmt::format("cannot read DMIG file {}", file.string()));
  std::vector<Card> cards;
  std::string raw;
  int n = 0;
  while (std::getline(in, raw)) {
    ++n;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (auto d = raw.find('$'); d != std::string::npos) raw = raw.substr(0, d);
    if (trim(raw).empty()) continue;
    std::vector<std::string> f;
    bool large = false;
    if (raw.find(',') != std::string::npos) {
      std::string cur;
      for (char c : raw) {
        if (c == ',') f.push_back(trim(cur)), cur.clear();
        else cur += c;
      }
      f.push_back(trim(cur));
    } else {
      std::string first = raw.substr(0, std::min<std::size_t>(8, raw.size()));
      large = trim(first).size() > 0 && trim(first).back() == '*';
      f.push_back(trim(first));
      const std::size_t width = large ? 16 : 8, count = large ? 4 : 8;
      for (std::size_t k = 0; k < count; ++k) {
        const std::size_t at = 8 + k * width;
        f.push_back(at < raw.size() ? trim(raw.substr(at, width)) : "");
      }
    }
    const std::string head = f[0];
    const bool continuation = head.empty() || head[0] == '+' || head[0] == '*';
    if (continuation) {
      if (cards.empty()) fail(file, n, "a continuation line comes before any card");
    } else {
      cards.push_back({});
      std::string name = upper(head);
      if (!name.empty() && name.back() == '*') name.pop_back();
      cards.back().fields.push_back({name, n});
    }
    for (std::size_t k = 1; k < f.size(); ++k) cards.back().fields.push_back({f[k], n});
  }
  // Drop trailing blank fields (free-field lines and short fixed lines end anywhere).
  for (auto& c : cards)
    while (c.fields.size() > 1 && c.fields.back().text.empty()) c.fields.pop_back();
  return cards;
}

}  // namespace

std::map<std::string, DmigMatrix> read_dmig(const fs::path& file) {
  std::map<std::string, DmigMatrix> out;
  std::map<std::string, int> tin;
  std::map<std::string, std::set<DmigKey>> columns;
  for (const Card& card : read_cards(file)) {
    if (card.fields[0].text != "DMIG") continue;
    const auto& f = card.fields;
    const int line = f[0].line;
    if (f.size() < 4) fail(file, line, "a DMIG card needs at least NAME, GJ and CJ");
    const std::string name = upper(f[1].text);
    if (f[2].text == "0") {  // header: DMIG NAME 0 IFO TIN TOUT POLAR (blank) NCOL
      long ifo = 0, t = 0, ncol = 0;
      if (out.count(name)) fail(file, line, fmt::format("DMIG matrix '{}' has a second header", name));
      if (f.size() < 5 || !parse_integer(f[3].text, ifo) || !parse_integer(f[4].text, t))
        fail(file, line, fmt::format("the DMIG header of '{}' needs integer IFO and TIN fields", name));
      if (ifo != 1 && ifo != 2 && ifo != 6 && ifo != 9)
        fail(file, line, fmt::format("DMIG matrix '{}' has form IFO = {}; supported: 1 (square), 2 or 9 (rectangular), 6 (symmetric)", name, ifo));
      if (t != 1 && t != 2) fail(file, line, fmt::format("DMIG matrix '{}' has TIN = {}: only real matrices (1 or 2) are supported", name, t));
      if (f.size() > 8 && !f[8].text.empty() && !parse_integer(f[8].text, ncol)) fail(file, line, "NCOL must be an integer");
      DmigMatrix m;
      m.name = name, m.form = static_cast<int>(ifo), m.declared_columns = ncol, m.header_line = line;
      out[name] = m;
      tin[name] = static_cast<int>(t);
      continue;
    }
    auto it = out.find(name);
    if (it == out.end()) fail(file, line, fmt::format("DMIG column of '{}' comes before its header card", name));
    DmigMatrix& m = it->second;
    DmigKey col;
    long c = 0;
    if (!parse_integer(f[2].text, col.grid) || !parse_integer(f[3].text, c) || c < 0 || c > 6)
      fail(file, line, fmt::format("DMIG '{}': GJ must be a grid or point number and CJ a component 0..6", name));
    col.component = static_cast<int>(c);
    columns[name].insert(col);
    // Terms start at field 6 in groups of four: Gi Ci Ai Bi (Bi blank for real matrices).
    const std::size_t first = 5;
    if (f.size() <= first) fail(file, line, fmt::format("DMIG '{}' column ({}, {}) has no terms", name, col.grid, col.component));
    const std::size_t terms = f.size() - first;
    if (terms % 4 != 3 && terms % 4 != 0)
      fail(file, f.back().line,
           fmt::format("DMIG '{}' column ({}, {}) has {} term fields; each term is G, C, A (and a blank B for a real matrix)", name, col.grid,
                       col.component, terms));
    for (std::size_t k = first; k + 2 < f.size(); k += 4) {
      DmigEntry e;
      e.col = col;
      e.line = f[k + 2].line;
      long g = 0, cc = 0;
      if (!parse_integer(f[k].text, g) || !parse_integer(f[k + 1].text, cc) || cc < 0 || cc > 6)
        fail(file, f[k].line, fmt::format("DMIG '{}': row '{}' '{}' is not a grid number and a component 0..6", name, f[k].text, f[k + 1].text));
      e.row = {g, static_cast<int>(cc)};
      if (!parse_nastran_real(f[k + 2].text, e.value)) fail(file, e.line, fmt::format("DMIG '{}': '{}' is not a real number", name, f[k + 2].text));
      if (std::abs(e.value) > max_entry) fail(file, e.line, fmt::format("DMIG '{}': {}", name, too_large(e.value)));
      if (k + 3 < f.size() && !f[k + 3].text.empty())
        fail(file, f[k + 3].line, fmt::format("DMIG '{}' is real (TIN = {}) but a term has an imaginary part '{}'", name, tin[name], f[k + 3].text));
      m.entries.push_back(e);
    }
  }
  for (auto& [name, m] : out) {
    const long ncols = static_cast<long>(columns[name].size());
    if ((m.form == 2 || m.form == 9) && m.declared_columns > 0 && ncols > m.declared_columns)
      fail(file, m.header_line, fmt::format("DMIG '{}' declares NCOL = {} but has {} columns", name, m.declared_columns, ncols));
    if (m.form != 6) continue;
    // Symmetric: one triangle, or both when they agree; mirror the rest.
    std::map<std::pair<DmigKey, DmigKey>, const DmigEntry*> seen;
    for (const auto& e : m.entries) seen[{e.row, e.col}] = &e;
    std::vector<DmigEntry> mirrored;
    for (const auto& e : m.entries) {
      if (e.row == e.col) continue;
      auto other = seen.find({e.col, e.row});
      if (other == seen.end()) {
        DmigEntry t = e;
        std::swap(t.row, t.col);
        mirrored.push_back(t);
      } else if (std::abs(other->second->value - e.value) > 1e-12 * std::max(std::abs(e.value), std::abs(other->second->value)) &&
                 e.line > other->second->line) {
        fail(file, e.line,
             fmt::format("DMIG '{}' is declared symmetric (IFO = 6) but term ({} {}, {} {}) = {} differs from its transpose = {} on line {}", name,
                         e.row.grid, e.row.component, e.col.grid, e.col.component, e.value, other->second->value, other->second->line));
      }
    }
    m.entries.insert(m.entries.end(), mirrored.begin(), mirrored.end());
  }
  return out;
}

}  // namespace rkdm

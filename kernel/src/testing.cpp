#include "rotorkit/kernel/testing.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "rotorkit/error.hpp"
#include "rotorkit/kernel/run.hpp"

namespace rk::testing {

namespace fs = std::filesystem;

namespace {

fs::path unique_temp_folder(const std::string& prefix) {
  std::random_device rd;
  fs::path p = fs::temp_directory_path() / fmt::format("{}-{:08x}", prefix, rd());
  fs::create_directories(p);
  return p;
}

}  // namespace

std::size_t Csv::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw Error(fmt::format("CSV has no column '{}'", name));
}

double Csv::number(std::size_t row, const std::string& col) const { return std::stod(rows.at(row).at(column(col))); }
const std::string& Csv::text(std::size_t row, const std::string& col) const { return rows.at(row).at(column(col)); }

Csv read_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("cannot read {}", file.string()));
  Csv csv;
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::string cur;
    bool quoted = false;
    for (char c : l) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) out.push_back(cur), cur.clear();
      else cur += c;
    }
    out.push_back(cur);
    return out;
  };
  if (std::getline(in, line)) csv.columns = split(line);
  while (std::getline(in, line))
    if (!line.empty()) csv.rows.push_back(split(line));
  return csv;
}

std::vector<double> sweep_points(std::initializer_list<double> points) {
  const char* short_run = std::getenv("ROTORKIT_TEST_SHORT");
  if (short_run && *short_run && points.size() > 0) return {*points.begin()};
  return std::vector<double>(points);
}

Session::Session() {
  loader.load_default_plugins();
  folder_ = unique_temp_folder("rotorkit-test");
}

Session::~Session() {
  std::error_code ignored;  // a folder that cannot be removed is left, never an error in a test
  fs::remove_all(folder_, ignored);
}

fs::path Session::run(const std::string& toml, const std::string& name) {
  fs::path file = folder_ / (name + ".toml");
  {
    std::ofstream out(file);
    out << toml;
  }
  RunOptions options;
  options.output = folder_ / (name + "_out");
  return run_model(file, options, registry, loader);
}

Eigen::MatrixXd parse_mtx(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line) && !line.empty() && line[0] == '%') {
  }
  std::istringstream head(line);
  long r = 0, c = 0, nnz = 0;
  if (!(head >> r >> c >> nnz)) throw Error("a Matrix Market coordinate file needs a size line 'rows columns entries'");
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(r, c);
  for (long k = 0; k < nnz; ++k) {
    long i = 0, j = 0;
    double v = 0;
    if (!(in >> i >> j >> v) || i < 1 || i > r || j < 1 || j > c)
      throw Error(fmt::format("entry {} of {} of a Matrix Market coordinate file is missing or out of range", k + 1, nnz));
    A(i - 1, j - 1) = v;
  }
  return A;
}

Eigen::MatrixXd read_mtx(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("cannot read {}", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_mtx(ss.str());
}

TempFolder::TempFolder(const std::string& prefix) : path(unique_temp_folder(prefix)) {}

TempFolder::~TempFolder() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

fs::path TempFolder::write(const std::string& name, const std::string& text) const {
  std::ofstream(path / name) << text;
  return path / name;
}

CommandResult run_command(const std::string& program, const std::string& args) {
  const std::string cmd = fmt::format("\"{}\" {} 2>&1", program, args);
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw Error(fmt::format("cannot run {}", cmd));
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), p)) r.output += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

namespace {

bool numeric(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

void write_reference_table(const fs::path& run_csv, const fs::path& ref_csv, std::size_t stride) {
  auto csv = read_csv(run_csv);
  std::ofstream o(ref_csv);
  if (stride) o << "row,";
  for (std::size_t c = 0; c < csv.columns.size(); ++c) o << (c ? "," : "") << csv.columns[c];
  o << "\n";
  for (std::size_t r = 0; r < csv.rows.size(); r += std::max<std::size_t>(stride, 1)) {
    if (stride) o << r << ",";
    const auto& row = csv.rows[r];
    for (std::size_t c = 0; c < row.size(); ++c) o << (c ? "," : "") << (numeric(row[c]) ? fmt::format("{:.12g}", std::stod(row[c])) : row[c]);
    o << "\n";
  }
}

TableDifference compare_table(const fs::path& run_csv, const fs::path& ref_csv, const ReferenceOptions& opt, std::vector<std::string>& text_mismatches) {
  TableDifference d{ref_csv.filename().string(), 0.0, ""};
  const auto run = read_csv(run_csv);
  const auto ref = read_csv(ref_csv);
  // Row of the run that reference row r stands for.
  auto run_row = [&](std::size_t r) {
    const std::size_t i = opt.stride ? static_cast<std::size_t>(ref.number(r, "row")) : r;
    if (i >= run.rows.size()) throw Error(fmt::format("{}: the run has {} rows, the reference names row {}", d.table, run.rows.size(), i));
    return i;
  };
  if (!opt.stride && run.rows.size() != ref.rows.size())
    throw Error(fmt::format("{}: the run has {} rows, the reference {}", d.table, run.rows.size(), ref.rows.size()));
  double table_scale = 0.0;
  for (const auto& row : ref.rows)
    for (const auto& cell : row)
      if (numeric(cell)) table_scale = std::max(table_scale, std::abs(std::stod(cell)));
  for (const auto& col : ref.columns) {
    if (opt.stride && col == "row") continue;
    if (std::find(run.columns.begin(), run.columns.end(), col) == run.columns.end())
      throw Error(fmt::format("{}: the run has no column '{}'", d.table, col));
    if (std::find(opt.free_text.begin(), opt.free_text.end(), col) != opt.free_text.end()) continue;
    if (ref.rows.empty() || !numeric(ref.text(0, col))) {
      for (std::size_t r = 0; r < ref.rows.size(); ++r)
        if (run.text(run_row(r), col) != ref.text(r, col))
          text_mismatches.push_back(fmt::format("{} row {} column {}: '{}' vs '{}'", d.table, r, col, run.text(run_row(r), col), ref.text(r, col)));
      continue;
    }
    double scale = opt.min_scale, diff = 0.0;
    for (std::size_t r = 0; r < ref.rows.size(); ++r) {
      scale = std::max(scale, std::abs(ref.number(r, col)));
      diff = std::max(diff, std::abs(run.number(run_row(r), col) - ref.number(r, col)));
    }
    if (opt.min_scale <= 0 && scale <= 1e-12 * table_scale) scale = std::max(table_scale, 1e-300);
    if (diff / scale > d.error) d.error = diff / scale, d.channel = col;
  }
  return d;
}

}  // namespace

ReferenceReport compare_to_reference(const fs::path& run, const fs::path& reference, const ReferenceOptions& options,
                                     const std::vector<std::string>& tables) {
  ReferenceReport report;
  for (const auto& e : fs::directory_iterator(run)) report.run_tables += e.path().extension() == ".csv";
  std::vector<std::string> names = tables;
  if (std::getenv("ROTORKIT_UPDATE_REFERENCE")) {
    if (names.empty())
      for (const auto& e : fs::directory_iterator(run))
        if (e.path().extension() == ".csv") names.push_back(e.path().filename().string());
    fs::create_directories(reference);
    for (const auto& t : names) write_reference_table(run / t, reference / t, options.stride);
    report.updated = true;
    return report;
  }
  if (names.empty()) {
    if (!fs::is_directory(reference)) throw Error(fmt::format("there is no reference folder {}", reference.string()));
    for (const auto& e : fs::directory_iterator(reference))
      if (e.path().extension() == ".csv") names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
  }
  for (const auto& t : names) {
    if (!fs::exists(run / t)) throw Error(fmt::format("the run wrote no {} (its reference is {})", t, (reference / t).string()));
    report.tables.push_back(compare_table(run / t, reference / t, options, report.text_mismatches));
  }
  return report;
}

MockSystem::MockSystem(std::vector<std::string> names, Eigen::MatrixXd K, Eigen::MatrixXd C, Eigen::MatrixXd M)
    : MockSystem(std::move(names), [K, C, M](double, Eigen::MatrixXd& k, Eigen::MatrixXd& c, Eigen::MatrixXd& m) { k = K, c = C, m = M; }) {}

MockSystem::MockSystem(std::vector<std::string> names, Matrices matrices) : matrices_(std::move(matrices)) {
  for (auto& n : names) {
    nodes_.push_back({n, NodeKind::scalar, Eigen::Vector3d::Zero(), "global"});
    labels_.push_back(n + ".q");
  }
}

void MockSystem::residual(const SystemState& s, Eigen::VectorXd& R) const {
  Eigen::MatrixXd K, C, M;
  matrices_(s.time, K, C, M);
  R = M * s.qdd + C * s.qd + K * s.q;
}

void MockSystem::jacobians(const SystemState& s, Eigen::VectorXd& R, SystemJacobians& J) const {
  Eigen::MatrixXd K, C, M;
  matrices_(s.time, K, C, M);
  R = M * s.qdd + C * s.qd + K * s.q;
  J.K = K.sparseView(), J.C = C.sparseView(), J.M = M.sparseView();
}

const NodeInfo& NoNodesContext::node(const std::string& n) const { throw Error("no node " + n); }

std::unique_ptr<Analysis> make_analysis(const Registry& registry, const std::string& type, const std::map<std::string, ParamValue>& values) {
  static const NoNodesContext no_nodes;
  return registry.create<Analysis>(type, Params::from(registry.find("analysis", type).decl.params, values), no_nodes);
}

}  // namespace rk::testing

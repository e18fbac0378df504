// runs list | show ID | diff ID ID: what the run database (rotorkit/kernel/run_db.hpp) recorded.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <fmt/format.h>

#include "command.hpp"
#include "rotorkit/error.hpp"
#include "rotorkit/kernel/run_db.hpp"

namespace rk::cli {

std::int64_t parse_run_id(const std::string& text, const std::string& usage) {
  std::size_t used = 0;
  long long id = 0;
  try {
    id = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || id < 1) throw Error(fmt::format("'{}' is not a run id (a whole number >= 1); usage: rotorkit {}", text, usage));
  return id;
}

namespace {

const char* usage = "runs list [-n N] | runs show ID [--input] | runs diff ID ID  [--db PATH]";

void print(const std::string& s) { std::fputs(s.c_str(), stdout); }

std::string wall(const std::optional<double>& s) { return s ? fmt::format("{:.3f}", *s) : std::string("-"); }

int list(RunDb& db, const std::vector<std::string>& args) {
  int limit = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "-n" && i + 1 < args.size()) limit = static_cast<int>(parse_run_id(args[++i], usage));
    else throw Error(fmt::format("unexpected argument '{}'; usage: rotorkit {}", args[i], usage));
  }
  const auto runs = db.runs(limit);
  print(fmt::format("{:>6}  {:<9}  {:<24}  {:>9}  {:<12}  {}\n", "id", "status", "started (UTC)", "wall_s", "analyses", "model -> output"));
  for (const auto& r : runs) {
    std::string types;
    for (const auto& a : db.analyses(r.id)) types += (types.empty() ? "" : ",") + a.type;
    print(fmt::format("{:>6}  {:<9}  {:<24}  {:>9}  {:<12}  {} -> {}\n", r.id, r.status, r.started, wall(r.total_wall_s), types.empty() ? "-" : types,
                      r.model, r.output.empty() ? "-" : r.output));
  }
  return 0;
}

int show(RunDb& db, std::int64_t id, bool input) {
  const auto r = db.run(id);
  print(fmt::format("run {}\n", r.id));
  print(fmt::format("  status:     {}{}\n", r.status, r.error.empty() ? "" : ": " + r.error));
  print(fmt::format("  started:    {} UTC   finished: {}   wall: {} s\n", r.started, r.finished.empty() ? "-" : r.finished + " UTC", wall(r.total_wall_s)));
  print(fmt::format("  host, pid:  {} {}\n", r.host, r.pid));
  print(fmt::format("  model:      {}{}\n", r.model, r.title.empty() ? "" : " (" + r.title + ")"));
  print(fmt::format("  input hash: {}\n", r.input_hash.empty() ? "-" : "fnv1a64 " + r.input_hash));
  print(fmt::format("  rotorkit:   {} (plugin ABI {}, {})\n", r.rotorkit_version, r.plugin_abi, r.abi_tag));
  print(fmt::format("  output:     {}\n", r.output.empty() ? "-" : r.output));
  if (r.restart_of) print(fmt::format("  restart of: run {}\n", *r.restart_of));
  print("plugins:\n");
  for (const auto& p : db.plugins(id)) print(fmt::format("  {} {} ({})\n", p.name, p.version, p.library));
  print("analyses:\n");
  for (const auto& a : db.analyses(id)) print(fmt::format("  {}. {} ({}): {:.3f} s\n", a.position, a.name, a.type, a.wall_s));
  const auto results = db.results(id);
  if (!results.empty()) print("results:\n");
  for (const auto& x : results) print(fmt::format("  {}: {} = {}\n", x.analysis, x.name, x.value));
  try {
    const RunState s = db.final_state(id);
    print(fmt::format("final state: t = {} s, {} DOFs{}\n", s.state.time, s.dof_labels.size(),
                      s.controls ? fmt::format(", {} controls", s.control_names.size()) : std::string()));
  } catch (const Error&) {
    print("final state: none saved\n");
  }
  if (input) print("resolved input:\n" + db.resolved_input(id));
  return 0;
}

int diff(RunDb& db, std::int64_t a, std::int64_t b) {
  const auto ra = db.run(a), rb = db.run(b);
  const std::string ia = db.resolved_input(a), ib = db.resolved_input(b);
  if (ia.empty() || ib.empty())
    throw Error(fmt::format("run {} of the run database '{}' has no resolved input to compare (its model was never read)", ia.empty() ? a : b,
                            db.file().string()));
  const auto changed = diff_inputs(ia, ib);
  print(fmt::format("run {} vs run {}\n", a, b));
  if (ra.model != rb.model) print(fmt::format("model file: {} vs {}\n", ra.model, rb.model));
  print(changed.empty() ? "parameters: the same\n" : fmt::format("parameters ({} changed):\n", changed.size()));
  for (const auto& d : changed) print(fmt::format("  {}{}: {} -> {}\n", d.key, d.alias.empty() ? "" : " (" + d.alias + ")", d.a, d.b));
  std::map<std::string, double> va, vb;
  std::vector<std::string> order;
  for (const auto& x : db.results(a)) {
    const std::string k = x.analysis + ": " + x.name;
    if (va.emplace(k, x.value).second) order.push_back(k);
  }
  for (const auto& x : db.results(b)) {
    const std::string k = x.analysis + ": " + x.name;
    if (vb.emplace(k, x.value).second && !va.count(k)) order.push_back(k);
  }
  // Results that differ by round-off only (relative 1e-9) are counted, not listed.
  constexpr double round_off = 1e-9;
  std::vector<std::string> lines;
  std::size_t close = 0;
  for (const auto& k : order) {
    const auto ia_ = va.find(k), ib_ = vb.find(k);
    if (ia_ != va.end() && ib_ != vb.end()) {
      if (ia_->second == ib_->second) continue;
      const double rel = std::abs(ib_->second - ia_->second) / std::max(std::abs(ia_->second), std::abs(ib_->second));
      if (rel <= round_off) {
        ++close;
        continue;
      }
      lines.push_back(fmt::format("  {}: {} -> {} ({:+.3g} %)\n", k, ia_->second, ib_->second, 100.0 * rel * (ib_->second >= ia_->second ? 1 : -1)));
    } else {
      lines.push_back(fmt::format("  {}: {} -> {}\n", k, ia_ != va.end() ? fmt::format("{}", ia_->second) : "(absent)",
                                  ib_ != vb.end() ? fmt::format("{}", ib_->second) : "(absent)"));
    }
  }
  const std::string also = close ? fmt::format("; {} more differ by less than {:g} relative (round-off)", close, round_off) : std::string();
  print(lines.empty() ? fmt::format("results: the same{}\n", also) : fmt::format("results ({} differ{}):\n", lines.size(), also));
  for (const auto& l : lines) print(l);
  return 0;
}

int runs(const std::vector<std::string>& all, const Options&) {
  std::vector<std::string> args;
  std::string file;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i] == "--db" && i + 1 < all.size()) file = all[++i];
    else args.push_back(all[i]);
  }
  if (args.empty()) throw Error(fmt::format("no runs command given; usage: rotorkit {}", usage));
  const std::string what = args[0];
  if (what != "list" && what != "show" && what != "diff") throw Error(fmt::format("unknown runs command '{}'; usage: rotorkit {}", what, usage));
  // Ids are checked before the database is opened: a typo creates nothing.
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  std::vector<std::int64_t> ids;
  bool input = false;
  if (what == "show" || what == "diff") {
    for (const auto& a : rest) {
      if (what == "show" && a == "--input") input = true;
      else ids.push_back(parse_run_id(a, usage));
    }
    if (ids.size() != (what == "show" ? 1u : 2u)) throw Error(fmt::format("runs {} takes {}; usage: rotorkit {}", what, what == "show" ? "one run id" : "two run ids", usage));
  }
  RunDb db(file.empty() ? default_run_db_path() : std::filesystem::path(file));
  if (what == "list") return list(db, rest);
  if (what == "show") return show(db, ids[0], input);
  return diff(db, ids[0], ids[1]);
}

CommandRegistration r({"runs", "runs list|show ID|diff ID ID [--db F]", "the run database: recorded runs, one run in full, what changed between two", runs});

}  // namespace
}  // namespace rk::cli

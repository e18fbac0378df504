#include "rotorkit/kernel/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <variant>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "rotorkit/abi.hpp"
#include "rotorkit/analysis.hpp"
#include "rotorkit/kernel/input.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/kernel/model.hpp"
#include "rotorkit/kernel/output.hpp"
#include "rotorkit/kernel/sweep.hpp"
#include "rotorkit/registry.hpp"

namespace rk {

namespace fs = std::filesystem;

namespace {

// Where a pipeline ends (and the next point of a continued sweep starts): the state, and the
// controls an analysis set (a trim), if any.
struct PipelineEnd {
  SystemState state;
  std::optional<Eigen::VectorXd> controls;
};

class RunContext final : public AnalysisContext {
 public:
  RunContext(const System& system, OutputSink& out, std::function<void(const std::string&)> progress)
      : system_(&system), out_(out), progress_(std::move(progress)) {
    state_.resize(system.size());
  }
  const System& system() const override { return *system_; }
  void set_controls(const Eigen::VectorXd& u) override {
    moved_ = system_->at_controls(u);
    system_ = moved_.get();
    controls_ = u;
  }
  // Start from where another pipeline ended: its state when the DOFs are the same, its controls
  // when it set some and the model has as many. A sweep's point starts its own time (keep_time
  // false); a restart continues the saved one.
  void start_from(const PipelineEnd& end, bool keep_time = false) {
    if (end.state.q.size() == state_.q.size()) {
      state_ = end.state;
      if (!keep_time) state_.time = 0.0;
    } else {
      spdlog::debug("continuation: {} DOFs here, {} at the previous point: starting from rest", state_.q.size(), end.state.q.size());
    }
    if (end.controls && end.controls->size() == static_cast<Eigen::Index>(system_->controls().size())) set_controls(*end.controls);
  }
  PipelineEnd end() const { return {state_, controls_}; }
  // The state with its DOF labels and the controls, as the run database saves it.
  RunState saved() const {
    RunState r{system_->dof_labels(), state_, {}, controls_, {}};
    for (const auto& c : system_->controls()) r.control_names.push_back(c.name);
    return r;
  }
  SystemState& state() override { return state_; }
  OutputSink& output() override { return out_; }
  void progress(const std::string& line) override {
    if (progress_) progress_(line);
    spdlog::debug("{}", line);
  }

 private:
  const System* system_;
  std::shared_ptr<const System> moved_;  // the model at the controls an analysis set (trim)
  OutputSink& out_;
  SystemState state_;
  std::optional<Eigen::VectorXd> controls_;
  std::function<void(const std::string&)> progress_;
};

// What an analysis is built with: no nodes, and no rotor subsystem (rotor() stays nullptr): an
// analysis takes a rotor's speed from System::rotors() when it runs, so it sees the model it runs on.
class NoNodesContext final : public BuildContext {
 public:
  explicit NoNodesContext(fs::path folder) : folder_(std::move(folder)) {}
  const NodeInfo& node(const std::string& name) const override {
    throw Error(fmt::format("analyses cannot refer to node '{}' here", name));
  }
  fs::path resolve_path(const std::string& p) const override { return fs::path(p).is_absolute() ? fs::path(p) : folder_ / p; }
  const std::string& instance_name() const override { return name_; }
  std::string name_;

 private:
  fs::path folder_;
};

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\u{:04x}", static_cast<int>(c));
        else out += c;
    }
  }
  return out + "\"";
}

// Passes tables and files on to the run's sink, keeping the headline results of the tables.
class RecordingSink final : public OutputSink {
 public:
  explicit RecordingSink(OutputSink& to) : to_(to) {}
  void write_table(const Table& table) override {
    to_.write_table(table);
    for (auto& r : headline_results(table)) results.push_back(std::move(r));
  }
  void write_file(const std::string& name, const std::string& content) override { to_.write_file(name, content); }
  std::vector<std::pair<std::string, double>> results;

 private:
  OutputSink& to_;
};

// Every table and file to the output folder (when there is one) and to the caller's sink (when
// given); the names of what was written, for run.json when there is no folder.
class TeeSink final : public OutputSink {
 public:
  TeeSink(OutputFolder* folder, OutputSink* also) : folder_(folder), also_(also) {}
  void write_table(const Table& table) override {
    if (folder_) folder_->write_table(table);
    if (also_) also_->write_table(table);
    names_.push_back(table.name);
  }
  void write_file(const std::string& name, const std::string& content) override {
    if (folder_) folder_->write_file(name, content);
    if (also_) also_->write_file(name, content);
    names_.push_back(name);
  }
  const std::vector<std::string>& files() const { return folder_ ? folder_->files() : names_; }

 private:
  OutputFolder* folder_;
  OutputSink* also_;
  std::vector<std::string> names_;
};

// Keeps only the analyses named (in the model's order); an unknown name is an input error.
void select_analyses(ModelInput& input, const std::vector<std::string>& names) {
  if (names.empty()) return;
  std::vector<std::string> have;
  for (const auto& a : input.analyses) have.push_back(a.name);
  for (const auto& n : names)
    if (std::find(have.begin(), have.end(), n) == have.end())
      throw Error(fmt::format("{}: the model has no analysis named '{}' (it has: {})", input.file.string(), n, fmt::join(have, ", ")));
  std::vector<InstanceInput> kept;
  for (auto& a : input.analyses)
    if (std::find(names.begin(), names.end(), a.name) != names.end()) kept.push_back(std::move(a));
  input.analyses = std::move(kept);
}

bool ends_with(const std::string& s, const std::string& tail) { return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0; }

// The plugins a model uses (by its elements, constraints and analyses), one per library.
std::vector<RunStart::Plugin> plugins_used(const ModelInput& input, const Registry& registry) {
  std::map<std::string, const ModelInfo*> used;
  std::vector<const InstanceInput*> instances = input.all_elements();
  for (const auto* c : input.all_constraints()) instances.push_back(c);
  for (const auto& a : input.analyses) instances.push_back(&a);
  for (const auto* in : instances) {
    const ModelInfo& info = registry.find(in->interface, in->type);
    used.emplace(info.library, &info);
  }
  std::vector<RunStart::Plugin> out;
  for (const auto& [library, info] : used) out.push_back({info->plugin, info->plugin_version, library});
  return out;
}

// A saved state (a restart) as this model's start: its DOFs matched by label, its controls by
// name; anything else is an input error naming the saved run.
PipelineEnd restart_end(const RunState& saved, const System& sys) {
  const auto& labels = sys.dof_labels();
  std::map<std::string, Eigen::Index> at;
  for (std::size_t j = 0; j < saved.dof_labels.size(); ++j) at[saved.dof_labels[j]] = static_cast<Eigen::Index>(j);
  for (const auto& l : labels)
    if (!at.count(l))
      throw Error(fmt::format("cannot restart from {}: this model's DOF '{}' is not in its saved state ({} DOFs there, {} here)", saved.source, l,
                              saved.dof_labels.size(), labels.size()));
  if (saved.dof_labels.size() != labels.size()) {
    std::map<std::string, int> here;
    for (const auto& l : labels) here[l] = 1;
    for (const auto& l : saved.dof_labels)
      if (!here.count(l))
        throw Error(fmt::format("cannot restart from {}: its saved DOF '{}' is not a free DOF of this model ({} DOFs there, {} here)", saved.source, l,
                                saved.dof_labels.size(), labels.size()));
  }
  PipelineEnd end;
  end.state.resize(static_cast<int>(labels.size()));
  end.state.time = saved.state.time;
  end.state.load_scale = saved.state.load_scale;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const Eigen::Index j = at[labels[i]], k = static_cast<Eigen::Index>(i);
    end.state.q[k] = saved.state.q[j], end.state.qd[k] = saved.state.qd[j], end.state.qdd[k] = saved.state.qdd[j];
  }
  if (saved.controls) {
    const auto controls = sys.controls();
    std::vector<std::string> names;
    for (const auto& c : controls) names.push_back(c.name);
    if (names != saved.control_names)
      throw Error(fmt::format("cannot restart from {}: it saved the controls [{}] and this model has [{}]", saved.source,
                              fmt::join(saved.control_names, ", "), fmt::join(names, ", ")));
    end.controls = saved.controls;
  }
  return end;
}

}  // namespace

std::vector<std::pair<std::string, double>> headline_results(const Table& table) {
  std::vector<std::pair<std::string, double>> out;
  auto col = [&](const std::string& name) {
    for (std::size_t c = 0; c < table.columns.size(); ++c)
      if (table.columns[c] == name) return static_cast<int>(c);
    return -1;
  };
  auto text = [](const Table::Cell& c) {
    if (const auto* s = std::get_if<std::string>(&c)) return *s;
    if (const auto* l = std::get_if<long>(&c)) return std::to_string(*l);
    return fmt::format("{}", std::get<double>(c));
  };
  auto number = [](const Table::Cell& c) -> std::optional<double> {
    if (const auto* d = std::get_if<double>(&c)) return *d;
    if (const auto* l = std::get_if<long>(&c)) return static_cast<double>(*l);
    return std::nullopt;
  };
  // Rows of the table, each row's key from the key columns and the chosen value columns.
  auto take = [&](const std::vector<std::string>& keys, const std::vector<std::string>& values, std::size_t max_rows,
                  const std::function<bool(const std::vector<Table::Cell>&)>& keep = nullptr) {
    std::vector<int> kc, vc;
    for (const auto& k : keys) kc.push_back(col(k));
    for (const auto& v : values) vc.push_back(col(v));
    for (int c : kc)
      if (c < 0) return;
    std::size_t rows = 0;
    for (const auto& row : table.rows) {
      if (row.size() != table.columns.size() || (keep && !keep(row))) continue;
      if (++rows > max_rows) break;
      std::string key = table.name;
      for (std::size_t k = 0; k < kc.size(); ++k) key += k == 0 && keys[0] == "mode" ? "[" + text(row[kc[k]]) + "]" : "." + text(row[kc[k]]);
      for (std::size_t v = 0; v < vc.size(); ++v)
        if (vc[v] >= 0)
          if (auto x = number(row[vc[v]])) out.emplace_back(vc.size() == 1 && values[v] == "reaction" ? key : key + "." + values[v], *x);
    }
  };
  if (table.name == "modes" || ends_with(table.name, "_modes")) {
    take({"mode"}, {"freq_hz", "damping_ratio"}, 20);
  } else if (table.name == "trim") {
    // quantity: "control <name>", "target <text>", "<rotor> <quantity>"; value, and a target's residual.
    const int q = col("quantity"), v = col("value"), r = col("residual");
    if (q < 0 || v < 0) return out;
    for (const auto& row : table.rows) {
      if (row.size() != table.columns.size()) continue;
      std::string key = "trim." + text(row[static_cast<std::size_t>(q)]);
      if (const auto space = key.find(' '); space != std::string::npos) key[space] = '.';
      if (auto x = number(row[static_cast<std::size_t>(v)])) out.emplace_back(key, *x);
      if (r >= 0)
        if (auto x = number(row[static_cast<std::size_t>(r)])) out.emplace_back(key + ".residual", *x);
    }
  } else if (table.name == "rotor_harmonics") {
    // Each rotor quantity's mean; the harmonics of the hub loads in global axes.
    const int q = col("quantity"), h = col("harmonic"), c = col("cosine"), a = col("amplitude"), rc = col("rotor");
    if (q < 0 || h < 0 || c < 0 || a < 0 || rc < 0) return out;
    for (const auto& row : table.rows) {
      if (row.size() != table.columns.size()) continue;
      const std::string quantity = text(row[static_cast<std::size_t>(q)]), key = "rotor_harmonics." + text(row[static_cast<std::size_t>(rc)]) + "." + quantity;
      const auto n = number(row[static_cast<std::size_t>(h)]);
      if (!n) continue;
      if (*n == 0) {
        if (auto x = number(row[static_cast<std::size_t>(c)])) out.emplace_back(key + ".mean", *x);
      } else if (ends_with(quantity, "_global")) {
        if (auto x = number(row[static_cast<std::size_t>(a)])) out.emplace_back(fmt::format("{}.{}p.amplitude", key, *n), *x);
      }
    }
  } else if (table.name == "reactions") {
    take({"node", "dof"}, {"reaction"}, 60);
  } else if (table.name == "vibration") {
    take({"node", "direction", "harmonic"}, {"amplitude_g"}, 60);
  }
  return out;
}

namespace {

struct Timing {
  std::string name, type;
  double seconds;
};

// Run the model's analyses in order on one shared state, writing through `out`; from `start`
// when given (a continued sweep's previous point), leaving where it ended in `end`.
// A restart (`keep_time`) continues the start's time; the recorder hears of each analysis.
std::vector<Timing> run_pipeline(const ModelInput& input, const AssembledModel& model, OutputSink& out, const Registry& registry,
                                 const std::function<void(const std::string&)>& progress, const PipelineEnd* start = nullptr,
                                 PipelineEnd* end = nullptr, bool keep_time = false, RunRecorder* recorder = nullptr,
                                 const std::string& name_suffix = "") {
  using clock = std::chrono::steady_clock;
  RecordingSink sink(out);
  RunContext ctx(model, sink, progress);
  if (start) ctx.start_from(*start, keep_time);
  std::vector<Timing> timings;
  NoNodesContext bctx(input.file.parent_path().empty() ? "." : input.file.parent_path());
  for (const auto& a : input.analyses) {
    bctx.name_ = a.name;
    const ModelInfo& info = registry.find("analysis", a.type);
    std::unique_ptr<Analysis> analysis;
    try {
      analysis = registry.create<Analysis>(a.type, a.params, bctx);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}: {}", a.where.str(), a.describe(), e.what()), e.code());
    } catch (const std::exception& e) {
      throw Error(fmt::format("{}: {}: plugin '{}' ({}) failed to build it: {}", a.where.str(), a.describe(), info.plugin, info.library, e.what()),
                  ExitCode::plugin_error);
    } catch (...) {
      throw Error(fmt::format("{}: {}: plugin '{}' ({}) failed to build it: its constructor threw an exception that is not a std::exception",
                              a.where.str(), a.describe(), info.plugin, info.library),
                  ExitCode::plugin_error);
    }
    ctx.progress(fmt::format("{}: running", a.describe()));
    sink.results.clear();
    const auto ta = clock::now();
    try {
      analysis->run(ctx);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {} failed: {}", a.where.str(), a.describe(), e.what()), e.code());
    } catch (const std::exception& e) {
      throw Error(fmt::format("{}: {} (plugin '{}', {}) failed: {}", a.where.str(), a.describe(), info.plugin, info.library, e.what()),
                  ExitCode::internal_error);
    } catch (...) {
      throw Error(fmt::format("{}: {} (plugin '{}', {}) failed: it threw an exception that is not a std::exception", a.where.str(), a.describe(),
                              info.plugin, info.library),
                  ExitCode::internal_error);
    }
    timings.push_back({a.name, a.type, std::chrono::duration<double>(clock::now() - ta).count()});
    if (recorder) recorder->analysis_done({a.name + name_suffix, a.type, timings.back().seconds, std::move(sink.results)}, ctx.saved());
  }
  if (end) *end = ctx.end();
  return timings;
}

}  // namespace

SweepInput parse_sweep_option(const std::string& text) {
  const auto eq = text.find('=');
  const std::string usage = "expected --sweep PARAM=START:STOP:COUNT or PARAM=V1,V2,... (e.g. rotor.omega=0:12:13)";
  if (eq == std::string::npos || eq == 0 || text.find('.') > eq) throw Error(fmt::format("--sweep '{}': {}", text, usage));
  SweepInput s;
  s.parameter = text.substr(0, eq);
  s.where = {"--sweep"};
  const std::string rest = text.substr(eq + 1);
  auto number = [&](const std::string& v) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v.size() || v.empty()) throw Error(fmt::format("--sweep '{}': '{}' is not a number; {}", text, v, usage));
    return x;
  };
  std::vector<std::string> parts;
  const char sep = rest.find(':') != std::string::npos ? ':' : ',';
  std::size_t start = 0;
  while (true) {
    const auto end = rest.find(sep, start);
    parts.push_back(rest.substr(start, end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (sep == ':') {
    if (parts.size() != 3) throw Error(fmt::format("--sweep '{}': {}", text, usage));
    const double a = number(parts[0]), b = number(parts[1]), n = number(parts[2]);
    if (n < 1 || n != std::floor(n)) throw Error(fmt::format("--sweep '{}': COUNT must be a whole number >= 1", text));
    for (long i = 0; i < static_cast<long>(n); ++i) s.values.push_back(n == 1 ? a : a + (b - a) * i / (n - 1));
  } else {
    for (const auto& p : parts) s.values.push_back(number(p));
  }
  return s;
}

ModelSource ModelSource::from_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open the model file (does it exist and is it readable?)", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return {file, ss.str(), file.parent_path().empty() ? fs::path(".") : file.parent_path(), {}};
}

ModelInput read_model(const ModelSource& source, Registry& registry, PluginLoader& loader, const ParameterOverride* extra) {
  std::vector<ParameterOverride> overrides = source.overrides;
  if (extra) overrides.push_back(*extra);
  ModelInput m = read_model_text(source.text, source.file.string(), source.folder, registry, loader, overrides);
  m.file = source.file;
  return m;
}

fs::path run_model(const fs::path& model_file, const RunOptions& options, Registry& registry, PluginLoader& loader) {
  return run_model(ModelSource::from_file(model_file), options, registry, loader);
}

fs::path run_model(const ModelSource& source, const RunOptions& options, Registry& registry, PluginLoader& loader) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const fs::path& model_file = source.file;
  ModelInput input = read_model(source, registry, loader);
  select_analyses(input, options.analyses);
  if (!options.sweep.empty()) {
    input.sweep = parse_sweep_option(options.sweep);
    for (const auto& r : input.rotors)
      if (input.sweep->parameter == r.name + ".omega") input.sweep->per_rev_rotor = r.name;
  }
  AssembledModel model(input, registry);
  fs::path out_path = options.output.empty() ? fs::path(model_file.stem().string() + "_out") : options.output;
  std::optional<OutputFolder> folder;
  if (options.write_folder) {
    folder.emplace(out_path);
    folder->set_table_format(input.table_format);  // [output] format: CSV files, results.h5 or both
  }
  TeeSink out(folder ? &*folder : nullptr, options.also);
  const std::vector<RunStart::Plugin> plugins = plugins_used(input, registry);
  std::optional<PipelineEnd> restart;
  if (options.restart) restart = restart_end(*options.restart, model);
  RunRecorder* recorder = options.recorder;
  if (recorder)
    recorder->started({fs::absolute(model_file), fs::absolute(out_path), input.title, input.input_hash, export_model(input), plugins});
  // The end of a failed run is recorded on the way out; a recorder's own failure there is said,
  // not put in place of the run's error.
  auto record_failure = [&](const std::string& error) {
    if (!recorder) return;
    try {
      recorder->finished(false, error, std::chrono::duration<double>(clock::now() - t0).count());
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
    }
  };
  std::vector<Timing> timings;
  std::string sweep_json;
  // run.json: what ran, with what, how long; `status` is "ok", or "failed" with the error when an
  // analysis stopped after writing results (a diverged time integration keeps its history).
  auto write_manifest = [&](const std::string& status, const std::string& error) {
    const bool ok = status == "ok";
    std::string j = "{\n";
    j += fmt::format("  \"rotorkit_version\": {},\n  \"abi_tag\": {},\n", json_string(ROTORKIT_VERSION), json_string(kernel_abi_tag()));
    j += fmt::format("  \"model\": {},\n  \"title\": {},\n", json_string(fs::absolute(model_file).string()), json_string(input.title));
    j += fmt::format("  \"input_hash\": {{\"algorithm\": \"fnv1a64\", \"value\": {}}},\n", json_string(input.input_hash));
    j += fmt::format("  \"dofs\": {{\"total\": {}, \"independent\": {}}},\n", model.full_size(), model.size());
    j += sweep_json;
    // The plugins this model used (by its elements, constraints and analyses), with versions.
    j += "  \"plugins\": [";
    bool first = true;
    for (const auto& p : plugins) {
      j += fmt::format("{}\n    {{\"name\": {}, \"version\": {}, \"library\": {}}}", first ? "" : ",", json_string(p.name),
                       json_string(p.version), json_string(p.library));
      first = false;
    }
    j += "\n  ],\n  \"analyses\": [";
    for (std::size_t i = 0; i < timings.size(); ++i)
      j += fmt::format("{}\n    {{\"name\": {}, \"type\": {}, \"wall_s\": {:.6f}}}", i ? "," : "", json_string(timings[i].name),
                       json_string(timings[i].type), timings[i].seconds);
    j += "\n  ],\n  \"files\": [";
    for (std::size_t i = 0; i < out.files().size(); ++i) j += fmt::format("{}{}", i ? ", " : "", json_string(out.files()[i]));
    j += fmt::format("],\n  \"total_wall_s\": {:.6f}\n}}\n", std::chrono::duration<double>(clock::now() - t0).count());
    j.insert(j.size() - 3, fmt::format(",\n  \"status\": {}{}", json_string(status), error.empty() ? "" : ",\n  \"error\": " + json_string(error)));
    out.write_file("run.json", j);
    if (!folder) return;
    if (ok) folder->commit();
    else folder->commit_failed();
  };
  try {
    if (!input.sweep) {
      timings = run_pipeline(input, model, out, registry, options.progress, restart ? &*restart : nullptr, nullptr, true, recorder);
    } else {
      // Each point: the model re-read with the parameter set, the whole pipeline, its tables in
      // point_NNN/; the modes of all points tracked and written as sweep_modes.csv and plots.
      const SweepInput& sweep = *input.sweep;
      SweepCollector collector(sweep);
      std::optional<PipelineEnd> previous = restart;
      for (std::size_t i = 0; i < sweep.values.size(); ++i) {
        const ParameterOverride o{sweep.parameter, sweep.values[i]};
        if (options.progress) options.progress(fmt::format("sweep: point {}/{}: {} = {}", i + 1, sweep.values.size(), sweep.parameter, o.value));
        ModelInput point = read_model(source, registry, loader, &o);
        select_analyses(point, options.analyses);
        AssembledModel point_model(point, registry);
        PrefixSink sink(out, fmt::format("point_{:03}/", i + 1));
        PipelineEnd end;
        auto t = run_pipeline(point, point_model, sink, registry, options.progress, previous ? &*previous : nullptr, &end,
                              i == 0 && restart.has_value(), recorder, fmt::format("@{}", i + 1));
        if (sweep.continuation) previous = std::move(end);
        for (auto& x : t) x.name = fmt::format("{}@{}", x.name, i + 1);
        timings.insert(timings.end(), t.begin(), t.end());
        collector.add(o.value, sink, point_model);
      }
      collector.write(out);
      sweep_json = fmt::format("  \"sweep\": {{\"parameter\": {}, \"points\": {}}},\n", json_string(sweep.parameter), sweep.values.size());
    }
  } catch (const Error& e) {
    // Input and plugin errors leave nothing; a solver that failed after writing keeps its output
    // in NAME.failed, beside (never over) an earlier result in NAME.
    if (folder && e.code() == ExitCode::solver_error && !out.files().empty()) {
      write_manifest("failed", e.what());
      Error failed(fmt::format("{} (results written so far are in {}; {} is left as it was)", e.what(), folder->failed_path().string(),
                               folder->final_path().string()),
                   e.code());
      record_failure(failed.what());
      throw failed;
    }
    record_failure(e.what());
    throw;
  } catch (const std::exception& e) {
    record_failure(e.what());
    throw;
  }
  try {
    write_manifest("ok", "");
  } catch (const std::exception& e) {
    record_failure(e.what());
    throw;
  }
  if (recorder) recorder->finished(true, "", std::chrono::duration<double>(clock::now() - t0).count());
  return out_path;
}

}  // namespace rk

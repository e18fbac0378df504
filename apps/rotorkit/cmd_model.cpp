// run, check, export: the commands that read a model file.
#include <cstdio>
#include <fstream>
#include <iterator>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "command.hpp"
#include "rotorkit/kernel/input.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/kernel/model.hpp"
#include "rotorkit/kernel/run.hpp"
#include "rotorkit/kernel/run_db.hpp"
#include "rotorkit/registry.hpp"

namespace rk::cli {
namespace {

struct ModelArgs {
  std::string model, output, sweep, db, restart;
  bool no_db = false;
};

// MODEL [-o PATH]; for run also --sweep, --db PATH / --no-db and --restart ID (then MODEL may be
// left out: the restarted run's model file).
ModelArgs parse(const std::vector<std::string>& args, const std::string& usage, bool is_run = false) {
  ModelArgs m;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "-o" || args[i] == "--output") && i + 1 < args.size()) m.output = args[++i];
    else if (is_run && args[i] == "--sweep" && i + 1 < args.size()) m.sweep = args[++i];
    else if (is_run && args[i] == "--db" && i + 1 < args.size()) m.db = args[++i];
    else if (is_run && args[i] == "--no-db") m.no_db = true;
    else if (is_run && args[i] == "--restart" && i + 1 < args.size()) m.restart = args[++i];
    else if (m.model.empty() && !args[i].empty() && args[i][0] != '-') m.model = args[i];
    else throw Error(fmt::format("unexpected argument '{}'; usage: rotorkit {}", args[i], usage));
  }
  if (m.no_db && (!m.db.empty() || !m.restart.empty()))
    throw Error(fmt::format("--no-db excludes --db and --restart (a restart reads the run database); usage: rotorkit {}", usage));
  if (m.model.empty() && m.restart.empty()) throw Error(fmt::format("no model file given; usage: rotorkit {}", usage));
  return m;
}

int run(const std::vector<std::string>& args, const Options& o) {
  const std::string usage = "run MODEL.toml [-o DIR] [--sweep PARAM=START:STOP:COUNT] [--db PATH | --no-db] [--restart ID]";
  auto a = parse(args, usage, true);
  // The run database: opened (and the restart's state read) before anything runs.
  std::unique_ptr<RunDb> db;
  std::optional<RunState> restart;
  std::optional<std::int64_t> restart_id;
  if (!a.no_db) db = std::make_unique<RunDb>(a.db.empty() ? default_run_db_path() : std::filesystem::path(a.db));
  if (!a.restart.empty()) {
    restart_id = parse_run_id(a.restart, usage);
    restart = db->final_state(*restart_id);
    if (a.model.empty()) {
      // The saved run's model file, said when it is no longer the input that run read.
      const auto saved = db->run(*restart_id);
      a.model = saved.model;
      std::ifstream in(a.model, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (in && fnv1a64_hex(bytes) != saved.input_hash)
        spdlog::warn("{} has changed since run {} read it (fnv1a64 {} then, {} now): the restart runs it as it is now", a.model, *restart_id,
                     saved.input_hash, fnv1a64_hex(bytes));
    }
  }
  Registry registry;
  PluginLoader loader(registry);
  RunOptions ro;
  ro.output = a.output;
  ro.sweep = a.sweep;
  ro.progress = progress_printer(o);
  ro.restart = restart ? &*restart : nullptr;
  std::optional<RunDbRecorder> recorder;
  if (db) ro.recorder = &recorder.emplace(*db, restart_id);
  std::filesystem::path out;
  try {
    loader.load_default_plugins();
    out = run_model(a.model, ro, registry, loader);
  } catch (const Error& e) {
    // A run that stopped before its model was read and assembled (an input or plugin error) is
    // recorded too, as failed with its error.
    if (recorder && !recorder->id()) {
      try {
        db->insert_unread_run(a.model, e.what());
      } catch (const Error& d) {
        spdlog::error("{}", d.what());
      }
    }
    throw;
  }
  if (o.verbosity >= 0) std::fprintf(stderr, "rotorkit: results in %s\n", out.string().c_str());
  if (recorder && recorder->id()) spdlog::info("run {} recorded in {}", *recorder->id(), db->file().string());
  return 0;
}

int check(const std::vector<std::string>& args, const Options& o) {
  auto a = parse(args, "check MODEL.toml");
  Registry registry;
  PluginLoader loader(registry);
  loader.load_default_plugins();
  ModelInput input = read_model(a.model, registry, loader);
  AssembledModel model(input, registry);
  if (o.verbosity >= 0)
    std::printf("%s: ok (%zu nodes, %zu elements, %d DOFs, %d independent, %zu analyses)\n", a.model.c_str(), model.nodes().size(),
                model.elements().size(), model.full_size(), model.size(), input.analyses.size());
  return 0;
}

int export_cmd(const std::vector<std::string>& args, const Options&) {
  auto a = parse(args, "export MODEL.toml [-o FILE]");
  Registry registry;
  PluginLoader loader(registry);
  loader.load_default_plugins();
  ModelInput input = read_model(a.model, registry, loader);
  AssembledModel model(input, registry);  // a resolved input must also build
  std::string text = export_model(input);
  if (a.output.empty()) {
    std::fputs(text.c_str(), stdout);
  } else {
    std::string tmp = a.output + ".partial";
    {
      std::ofstream out(tmp);
      out << text;
      if (!out) throw Error(fmt::format("cannot write {}", a.output));
    }
    std::rename(tmp.c_str(), a.output.c_str());
  }
  return 0;
}

CommandRegistration r1({"run", "run MODEL.toml [-o DIR] [--sweep P=A:B:N] [--db F|--no-db] [--restart ID]",
                        "run the model's analyses (or a sweep of one parameter) into DIR, recorded in the run database", run});
CommandRegistration r2({"check", "check MODEL.toml", "validate the model without running it", check});
CommandRegistration r3({"export", "export MODEL.toml [-o FILE]", "write the fully resolved input (all defaults filled)", export_cmd});

}  // namespace
}  // namespace rk::cli

#pragma once
// The run database (SQLite): every `rotorkit run` is recorded as it goes (inserted as 'running'
// when it starts, each analysis with its wall time, headline results and final state when it
// ends, the status and error at the end), so that runs can be listed, shown, compared and
// restarted from their saved final state. Many processes may write one database at once: WAL
// journal, a busy timeout, one transaction per record. A run whose process died without
// recording its end (SIGKILL, power loss) is marked 'killed' when the database is next opened
// on its host (its PID no longer runs, or runs another program started later).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rotorkit/kernel/run.hpp"

struct sqlite3;

namespace rk {

// ROTORKIT_DB, else $XDG_DATA_HOME/rotorkit/runs.sqlite, else ~/.local/share/rotorkit/runs.sqlite.
std::filesystem::path default_run_db_path();

class RunDb {
 public:
  // Opens (creating the file, its folder and the schema when missing); throws rk::Error naming
  // the file when it cannot be opened or written, or is not a Rotorkit run database.
  explicit RunDb(std::filesystem::path file);
  ~RunDb();
  RunDb(const RunDb&) = delete;
  RunDb& operator=(const RunDb&) = delete;
  const std::filesystem::path& file() const { return file_; }

  struct Run {
    std::int64_t id = 0;
    std::string started, finished, status, error, host;
    std::int64_t pid = 0;
    std::string model, title, input_hash, rotorkit_version, abi_tag, plugin_abi, output;
    std::optional<double> total_wall_s;
    std::optional<std::int64_t> restart_of;
  };
  struct Plugin {
    std::string name, version, library;
  };
  struct AnalysisRow {
    int position = 0;
    std::string name, type;
    double wall_s = 0.0;
  };
  struct Result {
    int position = 0;  // of the analysis
    std::string analysis, name;
    double value = 0.0;
  };

  // Writing (each one transaction).
  std::int64_t insert_run(const RunStart& start, std::optional<std::int64_t> restart_of);
  // A run that stopped before its model could be read (an input error): the model path and the error.
  std::int64_t insert_unread_run(const std::filesystem::path& model, const std::string& error);
  void add_analysis(std::int64_t id, int position, const AnalysisRecord& record, const RunState& end);
  void finish_run(std::int64_t id, bool ok, const std::string& error, double total_wall_s);

  // Reading; run() throws rk::Error "the run database 'F' has no run N" for an unknown id.
  std::vector<Run> runs(int limit = 0) const;  // newest first; limit 0: all
  Run run(std::int64_t id) const;
  std::vector<Plugin> plugins(std::int64_t id) const;
  std::vector<AnalysisRow> analyses(std::int64_t id) const;
  std::vector<Result> results(std::int64_t id) const;
  std::string resolved_input(std::int64_t id) const;
  // The state saved at the end of the run's last analysis that finished; throws naming the run
  // when it saved none (an input error, or killed before its first analysis ended).
  RunState final_state(std::int64_t id) const;
  std::string integrity_check() const;  // "ok" or SQLite's report

 private:
  std::filesystem::path file_;
  sqlite3* db_ = nullptr;
  void mark_killed();
};

// Records a run into a RunDb (RunOptions::recorder).
class RunDbRecorder final : public RunRecorder {
 public:
  RunDbRecorder(RunDb& db, std::optional<std::int64_t> restart_of = std::nullopt) : db_(db), restart_of_(restart_of) {}
  void started(const RunStart& start) override;
  void analysis_done(const AnalysisRecord& record, const RunState& end) override;
  void finished(bool ok, const std::string& error, double total_wall_s) override;
  std::optional<std::int64_t> id() const { return id_; }

 private:
  RunDb& db_;
  std::optional<std::int64_t> restart_of_, id_;
  int position_ = 0;
};

// The keys whose values differ between two resolved inputs (TOML text, `rotorkit export`), as
// dotted names with array indices ("subsystems[0].omega", "elements[2].k") and, below a named
// table of an array, the model's own name ("rotor.omega", "s1.k": what --sweep takes); a key only
// one has shows "(absent)" on the other side.
struct InputDifference {
  std::string key, alias, a, b;  // alias: "" when no named table holds the key
};
std::vector<InputDifference> diff_inputs(const std::string& a, const std::string& b);

}  // namespace rk

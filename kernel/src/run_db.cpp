// The run database: SQLite in WAL mode (readers never block the writer), a busy timeout so that
// concurrent runs wait for each other's short write transactions, one transaction per record.
#include "rotorkit/kernel/run_db.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <toml++/toml.h>

#include "rotorkit/abi.hpp"
#include "rotorkit/error.hpp"

namespace rk {

namespace fs = std::filesystem;

namespace {

constexpr int schema_version = 1;
constexpr int busy_timeout_ms = 60000;

const char* schema = R"(
CREATE TABLE IF NOT EXISTS rotorkit_meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  started TEXT NOT NULL,                 -- UTC, ISO 8601
  finished TEXT,
  status TEXT NOT NULL CHECK (status IN ('running', 'completed', 'failed', 'killed')),
  error TEXT,                            -- the error sentence of a failed run
  host TEXT NOT NULL,
  pid INTEGER NOT NULL,
  pid_start INTEGER,                     -- the process' start time (clock ticks after boot): a reused PID is not this run
  model TEXT NOT NULL,                   -- absolute path of the model file
  title TEXT,
  input_hash TEXT,                       -- fnv1a64 of the model file's bytes
  resolved_input TEXT,                   -- `rotorkit export` of the model as read (every default written)
  rotorkit_version TEXT NOT NULL,
  abi_tag TEXT NOT NULL,
  plugin_abi TEXT NOT NULL,
  output TEXT,                           -- absolute path of the output folder
  total_wall_s REAL,
  restart_of INTEGER REFERENCES runs(id)
);
CREATE TABLE IF NOT EXISTS run_plugins(
  run_id INTEGER NOT NULL REFERENCES runs(id), name TEXT NOT NULL, version TEXT NOT NULL, library TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS run_analyses(
  run_id INTEGER NOT NULL REFERENCES runs(id), position INTEGER NOT NULL, name TEXT NOT NULL, type TEXT NOT NULL, wall_s REAL NOT NULL,
  PRIMARY KEY (run_id, position));
CREATE TABLE IF NOT EXISTS run_results(
  run_id INTEGER NOT NULL, position INTEGER NOT NULL, name TEXT NOT NULL, value REAL NOT NULL,
  FOREIGN KEY (run_id, position) REFERENCES run_analyses(run_id, position));
-- The state at the end of each analysis: q, q', q'' as little-endian IEEE doubles (exact), the DOF
-- labels one per line, the controls (names one per line, values as doubles) when an analysis set them.
CREATE TABLE IF NOT EXISTS run_states(
  run_id INTEGER NOT NULL, position INTEGER NOT NULL, time REAL NOT NULL, load_scale REAL NOT NULL,
  dof_labels TEXT NOT NULL, q BLOB NOT NULL, qd BLOB NOT NULL, qdd BLOB NOT NULL, control_names TEXT, controls BLOB,
  PRIMARY KEY (run_id, position), FOREIGN KEY (run_id, position) REFERENCES run_analyses(run_id, position));
CREATE INDEX IF NOT EXISTS run_results_by_run ON run_results(run_id);
CREATE INDEX IF NOT EXISTS run_plugins_by_run ON run_plugins(run_id);
)";

std::string now_utc() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

// Field 22 of /proc/PID/stat (the start time after boot, in clock ticks); -1 when the process
// does not exist (or /proc cannot say).
long long process_start(long long pid) {
  std::ifstream in(fmt::format("/proc/{}/stat", pid));
  std::string text;
  if (!in || !std::getline(in, text)) return -1;
  const auto paren = text.rfind(')');  // the command name may hold spaces and parentheses
  if (paren == std::string::npos) return -1;
  std::istringstream rest(text.substr(paren + 1));
  std::string field;
  for (int i = 3; i <= 22; ++i)
    if (!(rest >> field)) return -1;
  try {
    return std::stoll(field);
  } catch (const std::exception&) {
    return -1;
  }
}

bool process_alive(long long pid, std::optional<long long> start) {
  if (pid <= 0) return false;
  if (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) return false;
  if (!start) return true;
  const long long now = process_start(pid);
  return now < 0 || now == *start;  // without /proc, the PID running is all we know
}

std::string blob_of(const Eigen::VectorXd& v) {
  std::string b(static_cast<std::size_t>(v.size()) * 8, '\0');
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::uint64_t u = 0;
    std::memcpy(&u, &v[i], 8);
    for (int k = 0; k < 8; ++k) b[static_cast<std::size_t>(i) * 8 + static_cast<std::size_t>(k)] = static_cast<char>((u >> (8 * k)) & 0xff);
  }
  return b;
}

Eigen::VectorXd vector_of(const std::string& b) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(b.size() / 8));
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::uint64_t u = 0;
    for (int k = 0; k < 8; ++k) u |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[static_cast<std::size_t>(i) * 8 + static_cast<std::size_t>(k)])) << (8 * k);
    std::memcpy(&v[i], &u, 8);
  }
  return v;
}

std::string lines_of(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += s + "\n";
  return out;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// One prepared statement; errors name the database file.
class Stmt {
 public:
  Stmt(sqlite3* db, const fs::path& file, const std::string& sql) : db_(db), file_(file) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st_, nullptr) != SQLITE_OK) fail();
  }
  ~Stmt() { sqlite3_finalize(st_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt& bind(int i, const std::string& s) {
    check(sqlite3_bind_text(st_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& bind(int i, std::int64_t v) {
    check(sqlite3_bind_int64(st_, i, v));
    return *this;
  }
  Stmt& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Stmt& bind(int i, double v) {
    check(sqlite3_bind_double(st_, i, v));
    return *this;
  }
  Stmt& bind_null(int i) {
    check(sqlite3_bind_null(st_, i));
    return *this;
  }
  Stmt& bind_blob(int i, const std::string& b) {
    check(sqlite3_bind_blob(st_, i, b.data(), static_cast<int>(b.size()), SQLITE_TRANSIENT));
    return *this;
  }
  // Next row (true) or done (false).
  bool step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail();
  }
  void run() {
    while (step()) {
    }
  }
  void reset() {
    sqlite3_reset(st_);
    sqlite3_clear_bindings(st_);
  }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(st_, c);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(st_, c))) : std::string();
  }
  std::string blob(int c) const {
    const void* p = sqlite3_column_blob(st_, c);
    return p ? std::string(static_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(st_, c))) : std::string();
  }
  std::int64_t integer(int c) const { return sqlite3_column_int64(st_, c); }
  double real(int c) const { return sqlite3_column_double(st_, c); }
  bool null(int c) const { return sqlite3_column_type(st_, c) == SQLITE_NULL; }

 private:
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
  const fs::path& file_;
  void check(int rc) {
    if (rc != SQLITE_OK) fail();
  }
  [[noreturn]] void fail() const {
    throw Error(fmt::format("the run database '{}' cannot be used: {}", file_.string(), sqlite3_errmsg(db_)));
  }
};

void exec(sqlite3* db, const fs::path& file, const char* sql) {
  char* msg = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
    const std::string m = msg ? msg : sqlite3_errmsg(db);
    sqlite3_free(msg);
    const int code = sqlite3_errcode(db);
    if (code == SQLITE_NOTADB) throw Error(fmt::format("'{}' is not an SQLite database: give a run database with --db or ROTORKIT_DB", file.string()));
    throw Error(fmt::format("the run database '{}' cannot be used: {}", file.string(), m));
  }
}

// BEGIN IMMEDIATE ... COMMIT, rolled back when the scope is left by an exception.
class Transaction {
 public:
  Transaction(sqlite3* db, const fs::path& file) : db_(db), file_(file) { exec(db, file, "BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit() {
    exec(db_, file_, "COMMIT");
    done_ = true;
  }

 private:
  sqlite3* db_;
  const fs::path& file_;
  bool done_ = false;
};

}  // namespace

fs::path default_run_db_path() {
  if (const char* e = std::getenv("ROTORKIT_DB"); e && *e) return e;
  if (const char* x = std::getenv("XDG_DATA_HOME"); x && *x) return fs::path(x) / "rotorkit" / "runs.sqlite";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".local" / "share" / "rotorkit" / "runs.sqlite";
  throw Error("no run database location: HOME is not set; give --db PATH, set ROTORKIT_DB, or run with --no-db");
}

RunDb::RunDb(fs::path file) : file_(std::move(file)) {
  if (fs::is_directory(file_)) throw Error(fmt::format("the run database '{}' is a folder; give a file", file_.string()));
  if (file_.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(file_.parent_path(), ec);
    if (ec) throw Error(fmt::format("cannot create the folder of the run database '{}': {}", file_.string(), ec.message()));
  }
  if (sqlite3_open_v2(file_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string m = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(fmt::format("cannot open or create the run database '{}': {} (is its folder writable?)", file_.string(), m));
  }
  try {
    sqlite3_busy_timeout(db_, busy_timeout_ms);
    sqlite3_extended_result_codes(db_, 0);
    exec(db_, file_, "PRAGMA foreign_keys = ON");
    // Reading the schema is where a file that is not SQLite is found.
    exec(db_, file_, "SELECT count(*) FROM sqlite_master");
    if (sqlite3_db_readonly(db_, "main") == 1)
      throw Error(fmt::format("the run database '{}' is read-only; give a writable file with --db or ROTORKIT_DB, or run with --no-db", file_.string()));
    // Switching to WAL takes a lock the busy handler may not wait for: retried here.
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(busy_timeout_ms);
    while (true) {
      if (sqlite3_exec(db_, "PRAGMA journal_mode = WAL", nullptr, nullptr, nullptr) == SQLITE_OK) break;
      if (sqlite3_errcode(db_) != SQLITE_BUSY && sqlite3_errcode(db_) != SQLITE_LOCKED) exec(db_, file_, "PRAGMA journal_mode = WAL");
      if (std::chrono::steady_clock::now() > until) exec(db_, file_, "PRAGMA journal_mode = WAL");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    exec(db_, file_, "PRAGMA synchronous = NORMAL");
    {
      Transaction t(db_, file_);
      bool ours = false, empty = true;
      {
        Stmt s(db_, file_, "SELECT name FROM sqlite_master WHERE type = 'table'");
        while (s.step()) {
          empty = false;
          if (s.text(0) == "rotorkit_meta") ours = true;
        }
      }
      if (!empty && !ours)
        throw Error(fmt::format("'{}' is an SQLite database but not a Rotorkit run database (it has no rotorkit_meta table)", file_.string()));
      if (ours) {
        Stmt s(db_, file_, "SELECT value FROM rotorkit_meta WHERE key = 'schema_version'");
        const std::string v = s.step() ? s.text(0) : std::string();
        if (v != std::to_string(schema_version))
          throw Error(fmt::format("the run database '{}' has schema version '{}'; this Rotorkit reads version {}", file_.string(), v, schema_version));
      } else {
        exec(db_, file_, schema);
        Stmt(db_, file_, "INSERT INTO rotorkit_meta(key, value) VALUES ('schema_version', ?)").bind(1, std::to_string(schema_version)).run();
      }
      t.commit();
    }
    mark_killed();
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

RunDb::~RunDb() { sqlite3_close(db_); }

// Runs of this host still 'running' whose process is gone: killed without recording an end.
void RunDb::mark_killed() {
  const std::string host = host_name();
  std::vector<std::int64_t> dead;
  {
    Stmt s(db_, file_, "SELECT id, pid, pid_start FROM runs WHERE status = 'running' AND host = ?");
    s.bind(1, host);
    while (s.step())
      if (!process_alive(s.integer(1), s.null(2) ? std::nullopt : std::optional<long long>(s.integer(2)))) dead.push_back(s.integer(0));
  }
  if (dead.empty()) return;
  Transaction t(db_, file_);
  for (auto id : dead) {
    Stmt u(db_, file_, "UPDATE runs SET status = 'killed', error = ? WHERE id = ? AND status = 'running'");
    u.bind(1, std::string("the process ended without recording the end of the run (killed)")).bind(2, id).run();
    spdlog::debug("run database {}: run {} is marked killed (its process no longer runs)", file_.string(), id);
  }
  t.commit();
}

std::int64_t RunDb::insert_run(const RunStart& start, std::optional<std::int64_t> restart_of) {
  Transaction t(db_, file_);
  Stmt s(db_, file_,
         "INSERT INTO runs(started, status, host, pid, pid_start, model, title, input_hash, resolved_input, rotorkit_version, abi_tag, "
         "plugin_abi, output, restart_of) VALUES (?, 'running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  const long long pid = getpid();
  s.bind(1, now_utc()).bind(2, host_name()).bind(3, static_cast<std::int64_t>(pid));
  if (const long long st = process_start(pid); st >= 0) s.bind(4, static_cast<std::int64_t>(st));
  else s.bind_null(4);
  s.bind(5, start.model_file.string()).bind(6, start.title).bind(7, start.input_hash).bind(8, start.resolved_input);
  s.bind(9, std::string(ROTORKIT_VERSION)).bind(10, std::string(kernel_abi_tag())).bind(11, fmt::format("{}.{}", ROTORKIT_ABI_MAJOR, ROTORKIT_ABI_MINOR));
  s.bind(12, start.output.string());
  if (restart_of) s.bind(13, *restart_of);
  else s.bind_null(13);
  s.run();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  for (const auto& p : start.plugins)
    Stmt(db_, file_, "INSERT INTO run_plugins(run_id, name, version, library) VALUES (?, ?, ?, ?)").bind(1, id).bind(2, p.name).bind(3, p.version).bind(4, p.library).run();
  t.commit();
  return id;
}

std::int64_t RunDb::insert_unread_run(const fs::path& model, const std::string& error) {
  Transaction t(db_, file_);
  Stmt s(db_, file_,
         "INSERT INTO runs(started, finished, status, error, host, pid, model, rotorkit_version, abi_tag, plugin_abi) "
         "VALUES (?, ?, 'failed', ?, ?, ?, ?, ?, ?, ?)");
  const std::string now = now_utc();
  s.bind(1, now).bind(2, now).bind(3, error).bind(4, host_name()).bind(5, static_cast<std::int64_t>(getpid()));
  s.bind(6, fs::absolute(model).string()).bind(7, std::string(ROTORKIT_VERSION)).bind(8, std::string(kernel_abi_tag()));
  s.bind(9, fmt::format("{}.{}", ROTORKIT_ABI_MAJOR, ROTORKIT_ABI_MINOR));
  s.run();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  t.commit();
  return id;
}

void RunDb::add_analysis(std::int64_t id, int position, const AnalysisRecord& record, const RunState& end) {
  Transaction t(db_, file_);
  Stmt(db_, file_, "INSERT INTO run_analyses(run_id, position, name, type, wall_s) VALUES (?, ?, ?, ?, ?)")
      .bind(1, id).bind(2, position).bind(3, record.name).bind(4, record.type).bind(5, record.wall_s).run();
  {
    Stmt r(db_, file_, "INSERT INTO run_results(run_id, position, name, value) VALUES (?, ?, ?, ?)");
    for (const auto& [name, value] : record.results) {
      r.bind(1, id).bind(2, position).bind(3, name).bind(4, value).run();
      r.reset();
    }
  }
  Stmt s(db_, file_,
         "INSERT INTO run_states(run_id, position, time, load_scale, dof_labels, q, qd, qdd, control_names, controls) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, id).bind(2, position).bind(3, end.state.time).bind(4, end.state.load_scale).bind(5, lines_of(end.dof_labels));
  s.bind_blob(6, blob_of(end.state.q)).bind_blob(7, blob_of(end.state.qd)).bind_blob(8, blob_of(end.state.qdd));
  if (end.controls) s.bind(9, lines_of(end.control_names)).bind_blob(10, blob_of(*end.controls));
  else s.bind_null(9).bind_null(10);
  s.run();
  t.commit();
}

void RunDb::finish_run(std::int64_t id, bool ok, const std::string& error, double total_wall_s) {
  Transaction t(db_, file_);
  Stmt s(db_, file_, "UPDATE runs SET finished = ?, status = ?, error = ?, total_wall_s = ? WHERE id = ?");
  s.bind(1, now_utc()).bind(2, std::string(ok ? "completed" : "failed"));
  if (error.empty()) s.bind_null(3);
  else s.bind(3, error);
  s.bind(4, total_wall_s).bind(5, id).run();
  t.commit();
}

namespace {
const char* run_columns =
    "id, started, finished, status, error, host, pid, model, title, input_hash, rotorkit_version, abi_tag, plugin_abi, output, total_wall_s, "
    "restart_of FROM runs";

RunDb::Run run_of(const Stmt& s) {
  RunDb::Run r;
  r.id = s.integer(0), r.started = s.text(1), r.finished = s.text(2), r.status = s.text(3), r.error = s.text(4), r.host = s.text(5);
  r.pid = s.integer(6), r.model = s.text(7), r.title = s.text(8), r.input_hash = s.text(9), r.rotorkit_version = s.text(10);
  r.abi_tag = s.text(11), r.plugin_abi = s.text(12), r.output = s.text(13);
  if (!s.null(14)) r.total_wall_s = s.real(14);
  if (!s.null(15)) r.restart_of = s.integer(15);
  return r;
}
}  // namespace

std::vector<RunDb::Run> RunDb::runs(int limit) const {
  Stmt s(db_, file_, fmt::format("SELECT {} ORDER BY id DESC{}", run_columns, limit > 0 ? fmt::format(" LIMIT {}", limit) : std::string()));
  std::vector<Run> out;
  while (s.step()) out.push_back(run_of(s));
  return out;
}

RunDb::Run RunDb::run(std::int64_t id) const {
  Stmt s(db_, file_, fmt::format("SELECT {} WHERE id = ?", run_columns));
  s.bind(1, id);
  if (!s.step()) throw Error(fmt::format("the run database '{}' has no run {}", file_.string(), id));
  return run_of(s);
}

std::vector<RunDb::Plugin> RunDb::plugins(std::int64_t id) const {
  Stmt s(db_, file_, "SELECT name, version, library FROM run_plugins WHERE run_id = ? ORDER BY rowid");
  s.bind(1, id);
  std::vector<Plugin> out;
  while (s.step()) out.push_back({s.text(0), s.text(1), s.text(2)});
  return out;
}

std::vector<RunDb::AnalysisRow> RunDb::analyses(std::int64_t id) const {
  Stmt s(db_, file_, "SELECT position, name, type, wall_s FROM run_analyses WHERE run_id = ? ORDER BY position");
  s.bind(1, id);
  std::vector<AnalysisRow> out;
  while (s.step()) out.push_back({static_cast<int>(s.integer(0)), s.text(1), s.text(2), s.real(3)});
  return out;
}

std::vector<RunDb::Result> RunDb::results(std::int64_t id) const {
  Stmt s(db_, file_,
         "SELECT r.position, a.name, r.name, r.value FROM run_results r JOIN run_analyses a ON a.run_id = r.run_id AND a.position = r.position "
         "WHERE r.run_id = ? ORDER BY r.rowid");
  s.bind(1, id);
  std::vector<Result> out;
  while (s.step()) out.push_back({static_cast<int>(s.integer(0)), s.text(1), s.text(2), s.real(3)});
  return out;
}

std::string RunDb::resolved_input(std::int64_t id) const {
  Stmt s(db_, file_, "SELECT resolved_input FROM runs WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) throw Error(fmt::format("the run database '{}' has no run {}", file_.string(), id));
  return s.text(0);
}

RunState RunDb::final_state(std::int64_t id) const {
  const Run r = run(id);
  Stmt s(db_, file_,
         "SELECT s.time, s.load_scale, s.dof_labels, s.q, s.qd, s.qdd, s.control_names, s.controls, a.name FROM run_states s JOIN run_analyses a "
         "ON a.run_id = s.run_id AND a.position = s.position WHERE s.run_id = ? ORDER BY s.position DESC LIMIT 1");
  s.bind(1, id);
  if (!s.step())
    throw Error(fmt::format("run {} of the run database '{}' saved no state to restart from (status {}: no analysis of it finished)", id,
                            file_.string(), r.status));
  RunState st;
  st.state.time = s.real(0), st.state.load_scale = s.real(1);
  st.dof_labels = split_lines(s.text(2));
  st.state.q = vector_of(s.blob(3)), st.state.qd = vector_of(s.blob(4)), st.state.qdd = vector_of(s.blob(5));
  const auto n = static_cast<Eigen::Index>(st.dof_labels.size());
  if (st.state.q.size() != n || st.state.qd.size() != n || st.state.qdd.size() != n)
    throw Error(fmt::format("run {} of the run database '{}' has a saved state whose vectors do not have its {} DOFs", id, file_.string(), n));
  if (!s.null(7)) {
    st.control_names = split_lines(s.text(6));
    st.controls = vector_of(s.blob(7));
    if (st.controls->size() != static_cast<Eigen::Index>(st.control_names.size()))
      throw Error(fmt::format("run {} of the run database '{}' has saved controls whose values do not match their names", id, file_.string()));
  }
  st.source = fmt::format("run {} of the run database '{}' (the end of its analysis '{}', t = {} s)", id, file_.string(), s.text(8), st.state.time);
  return st;
}

std::string RunDb::integrity_check() const {
  Stmt s(db_, file_, "PRAGMA integrity_check");
  std::string out;
  while (s.step()) out += (out.empty() ? "" : "; ") + s.text(0);
  return out;
}

void RunDbRecorder::started(const RunStart& start) { id_ = db_.insert_run(start, restart_of_); }

void RunDbRecorder::analysis_done(const AnalysisRecord& record, const RunState& end) {
  if (id_) db_.add_analysis(*id_, ++position_, record, end);
}

void RunDbRecorder::finished(bool ok, const std::string& error, double total_wall_s) {
  if (id_) db_.finish_run(*id_, ok, error, total_wall_s);
}

namespace {

// (dotted key, the model's own name for it, value) in the document's order (arrays by index).
struct FlatEntry {
  std::string key, alias, value;
};
using Flat = std::vector<FlatEntry>;

// `alias`: the name of the nearest table with a `name` in an array of tables ("s1" for
// elements[1] named s1), then the keys below it: what --sweep and [[controls]] call a parameter.
void flatten(const toml::node& node, const std::string& key, const std::string& alias, Flat& out) {
  if (const auto* t = node.as_table()) {
    for (const auto& [k, v] : *t) {
      const std::string name(k.str());
      flatten(v, key.empty() ? name : key + "." + name, alias.empty() || name == "name" ? std::string() : alias + "." + name, out);
    }
  } else if (const auto* a = node.as_array()) {
    if (a->empty()) out.push_back({key, alias, "[]"});
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      std::string inner = alias.empty() ? std::string() : fmt::format("{}[{}]", alias, i);
      if (const auto* t = e.as_table())
        if (const auto* n = t->get_as<std::string>("name")) inner = n->get();
      flatten(e, fmt::format("{}[{}]", key, i), inner, out);
    }
  } else {
    std::ostringstream s;
    node.visit([&](const auto& v) { s << v; });
    out.push_back({key, alias, s.str()});
  }
}

Flat flat(const std::string& text, const char* which) {
  try {
    Flat out;
    flatten(toml::parse(text), "", "", out);
    return out;
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("the {} resolved input cannot be read as TOML: {}", which, e.description()));
  }
}

}  // namespace

std::vector<InputDifference> diff_inputs(const std::string& a, const std::string& b) {
  const Flat fa = flat(a, "first"), fb = flat(b, "second");
  std::map<std::string, const FlatEntry*> ma, mb;
  for (const auto& e : fa) ma[e.key] = &e;
  for (const auto& e : fb) mb[e.key] = &e;
  std::vector<InputDifference> out;
  for (const auto& e : fa) {
    const auto it = mb.find(e.key);
    if (it == mb.end()) out.push_back({e.key, e.alias, e.value, "(absent)"});
    else if (it->second->value != e.value) out.push_back({e.key, e.alias, e.value, it->second->value});
  }
  for (const auto& e : fb)
    if (!ma.count(e.key)) out.push_back({e.key, e.alias, "(absent)", e.value});
  return out;
}

}  // namespace rk

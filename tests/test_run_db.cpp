// The run database (rotorkit/kernel/run_db.hpp) through the command line: concurrent writers,
// runs list/show/diff, restart from a saved state bit for bit, a killed run, bad databases.
// Every command is given its own temporary database (--db), never the user's.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wstringop-overflow"
#endif
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/abi.hpp>
#include <rotorkit/kernel/run_db.hpp>
#include <rotorkit/kernel/testing.hpp>

extern char** environ;

namespace fs = std::filesystem;

namespace {

using Folder = rk::testing::TempFolder;
rk::testing::CommandResult cli(const std::string& args) { return rk::testing::run_command(ROTORKIT_CLI, args); }

// A mass on a spring and a damper, harmonically forced (the time enters the residual), integrated
// `steps` steps, then its mode about the end.
std::string oscillator(long steps, double k = 800.0, const std::string& extra = "") {
  return fmt::format(R"([[nodes]]
name = "a"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = 2.0
[[elements]]
type = "spring"
name = "s1"
nodes = ["a"]
k = {}
[[elements]]
type = "damper"
nodes = ["a"]
c = 4.0
[[elements]]
type = "applied_load"
node = "a"
force = [10.0, 0.0, 0.0]
time_function = "harmonic"
frequency = 3.3
[[analyses]]
type = "transient"
time_step = 0.0013
steps = {}
plots = false
{}
[[analyses]]
type = "eigen"
modes = 1
damped = true
)",
                     k, steps, extra);
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

// The one line a failing command prints, its exit code 2, and the words it must name.
void expect_one_sentence(const rk::testing::CommandResult& r, const std::vector<std::string>& names) {
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  for (const auto& n : names) CHECK_THAT(r.output, Catch::Contains(n));
}

}  // namespace

TEST_CASE("100 runs recorded by 4 processes at once: none lost, all completed, the database intact", "[run_db]") {
  Folder f("rotorkit-rundb");
  const auto model = f.write("m.toml", oscillator(5));
  const fs::path db = f.path / "runs.sqlite";
  // CI's sanitizer pass (ROTORKIT_TEST_SHORT) runs 4 x 5; the plain pass the whole 4 x 25.
  const int per_process = std::getenv("ROTORKIT_TEST_SHORT") ? 5 : 25, processes = 4;
  std::string script;
  for (int p = 0; p < processes; ++p)
    script += fmt::format("(for i in $(seq {}); do \"{}\" -q run \"{}\" -o \"{}/out{}\" --db \"{}\" || exit 1; done) & pids=\"$pids $!\"; ", per_process,
                          ROTORKIT_CLI, model.string(), f.path.string(), p, db.string());
  script += "rc=0; for p in $pids; do wait $p || rc=1; done; exit $rc";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(fmt::format("bash -c '{}'", script).c_str());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WARN(fmt::format("{} runs by {} processes in {:.2f} s", per_process * processes, processes, wall));
  REQUIRE(rc == 0);
  rk::RunDb d(db);
  const auto runs = d.runs();
  CHECK(runs.size() == static_cast<std::size_t>(per_process * processes));
  std::set<std::int64_t> ids;
  for (const auto& r : runs) {
    ids.insert(r.id);
    CHECK(r.status == "completed");
    CHECK(d.analyses(r.id).size() == 2);
    CHECK(d.final_state(r.id).dof_labels == std::vector<std::string>{"a.q"});
  }
  CHECK(ids.size() == runs.size());
  CHECK(d.integrity_check() == "ok");
}

TEST_CASE("a run records its input, plugins, analyses, headline results and end; runs list and show print them", "[run_db]") {
  Folder f("rotorkit-rundb");
  const auto model = f.write("m.toml", oscillator(10));
  const std::string db = (f.path / "runs.sqlite").string();
  auto r = cli(fmt::format("-q run {} -o {} --db {}", model.string(), (f.path / "out").string(), db));
  REQUIRE(r.code == 0);
  rk::RunDb d(db);
  const auto run = d.run(1);
  CHECK(run.status == "completed");
  CHECK(run.model == fs::absolute(model).string());
  CHECK(run.output == fs::absolute(f.path / "out").string());
  CHECK(run.input_hash.size() == 16);
  CHECK(run.total_wall_s.value_or(-1) >= 0);
  CHECK(run.rotorkit_version == ROTORKIT_VERSION);
  // The resolved input is the export of the model (every default written) and runs as the model does.
  const auto exported = cli(fmt::format("export {}", model.string()));
  CHECK(d.resolved_input(1) == exported.output);
  std::set<std::string> plugins;
  for (const auto& p : d.plugins(1)) plugins.insert(p.name);
  CHECK(plugins == std::set<std::string>{"applied_load", "damper", "eigen", "rigid_body_mass", "spring", "transient"});
  const auto analyses = d.analyses(1);
  REQUIRE(analyses.size() == 2);
  CHECK(analyses[0].type == "transient");
  CHECK(analyses[1].type == "eigen");
  // Headline results: the modes table's frequency and damping, as written in modes.csv.
  const auto modes = rk::testing::read_csv(f.path / "out" / "modes.csv");
  double freq = -1, zeta = -1;
  for (const auto& x : d.results(1)) {
    if (x.name == "modes[1].freq_hz") freq = x.value;
    if (x.name == "modes[1].damping_ratio") zeta = x.value;
  }
  CHECK(freq == Approx(std::stod(modes.rows.at(0).at(4))).epsilon(1e-15));
  CHECK(zeta == Approx(std::stod(modes.rows.at(0).at(5))).epsilon(1e-15));
  CHECK(zeta > 0);
  // The saved final state is the transient's final_state.csv, exactly.
  const auto state = d.final_state(1);
  CHECK_THAT(read(f.path / "out" / "final_state.csv"), Catch::Contains(fmt::format("a.q,{:a},{:a},{:a}", state.state.q[0], state.state.qd[0], state.state.qdd[0])));
  auto list = cli("runs list --db " + db);
  CHECK(list.code == 0);
  CHECK_THAT(list.output, Catch::Contains("completed") && Catch::Contains("transient,eigen") && Catch::Contains(model.string()));
  auto show = cli("runs show 1 --db " + db);
  CHECK(show.code == 0);
  CHECK_THAT(show.output, Catch::Contains("modes[1].freq_hz") && Catch::Contains("transient 1.0.0") && Catch::Contains("final state: t = 0.013 s, 1 DOFs"));
  // --no-db records nothing, ROTORKIT_DB is the default location.
  const fs::path other = f.path / "env.sqlite";
  setenv("ROTORKIT_DB", other.c_str(), 1);
  CHECK(cli(fmt::format("-q run {} -o {} --no-db", model.string(), (f.path / "out2").string())).code == 0);
  CHECK_FALSE(fs::exists(other));
  CHECK(cli(fmt::format("-q run {} -o {}", model.string(), (f.path / "out2").string())).code == 0);
  CHECK(rk::RunDb(other).runs().size() == 1);
  unsetenv("ROTORKIT_DB");
  // A model that cannot be read is recorded as failed with its error sentence.
  const auto bad = f.write("bad.toml", "[[nodes]]\nname = \"a\"\nkind = \"scalar\"\n[[elements]]\ntype = \"sprung\"\nnodes = [\"a\"]\n");
  auto b = cli(fmt::format("-q run {} -o {} --db {}", bad.string(), (f.path / "out3").string(), db));
  CHECK(b.code == 2);
  const auto failed = d.run(2);
  CHECK(failed.status == "failed");
  CHECK_THAT(b.output, Catch::Contains(failed.error));
  CHECK_THAT(failed.error, Catch::Contains("sprung"));
}

TEST_CASE("runs diff names the changed parameter and the headline results that differ", "[run_db]") {
  Folder f("rotorkit-rundb");
  const std::string db = (f.path / "runs.sqlite").string();
  const auto m1 = f.write("m1.toml", oscillator(4, 800.0));
  const auto m2 = f.write("m2.toml", oscillator(4, 1250.0));
  REQUIRE(cli(fmt::format("-q run {} -o {} --db {}", m1.string(), (f.path / "o1").string(), db)).code == 0);
  REQUIRE(cli(fmt::format("-q run {} -o {} --db {}", m2.string(), (f.path / "o2").string(), db)).code == 0);
  REQUIRE(cli(fmt::format("-q run {} -o {} --db {}", m1.string(), (f.path / "o3").string(), db)).code == 0);
  auto d = cli("runs diff 1 2 --db " + db);
  INFO(d.output);
  CHECK(d.code == 0);
  CHECK_THAT(d.output, Catch::Contains("parameters (1 changed):") && Catch::Contains("elements[1].k (s1.k): 800.0 -> 1250.0"));
  CHECK_THAT(d.output, Catch::Contains("eigen_2: modes[1].freq_hz:"));
  auto same = cli("runs diff 1 3 --db " + db);
  CHECK_THAT(same.output, Catch::Contains("parameters: the same") && Catch::Contains("results: the same"));
  // The differences of two resolved inputs, key by key.
  const auto diffs = rk::diff_inputs("a = 1\n[[x]]\nname = 'p'\nb = [1, 2]\n[[x]]\nb = [1]\n[[y]]\nname = 'rotor'\nomega = 40.0\n",
                                     "a = 1\n[[x]]\nname = 'p'\nb = [1, 3]\n[[x]]\nb = [1]\nc = 'n'\n[[y]]\nname = 'rotor'\nomega = 42.0\n");
  REQUIRE(diffs.size() == 3);
  CHECK(diffs[0].key == "x[0].b[1]");
  CHECK(diffs[0].alias == "p.b[1]");
  CHECK(diffs[1].key == "y[0].omega");
  CHECK(diffs[1].alias == "rotor.omega");
  CHECK(diffs[1].a == "40.0");
  CHECK(diffs[1].b == "42.0");
  CHECK(diffs[2].key == "x[1].c");
  CHECK(diffs[2].alias.empty());
  CHECK(diffs[2].a == "(absent)");
}

TEST_CASE("--restart continues a transient from the saved final state bit for bit", "[run_db]") {
  Folder f("rotorkit-rundb");
  const std::string db = (f.path / "runs.sqlite").string();
  const long n = 150;
  const auto whole = f.write("whole.toml", oscillator(2 * n));
  const auto first = f.write("first.toml", oscillator(n));
  // The continuation takes the saved accelerations (the default re-solves them at the start).
  const auto second = f.write("second.toml", oscillator(n, 800.0, "initial_acceleration = \"given\""));
  auto run = [&](const fs::path& m, const std::string& out, const std::string& extra = "") {
    auto r = cli(fmt::format("-q run {} -o {} --db {} {}", m.string(), (f.path / out).string(), db, extra));
    INFO(r.output);
    REQUIRE(r.code == 0);
  };
  run(whole, "whole");
  run(first, "first");
  run(second, "second", "--restart 2");
  rk::RunDb d(db);
  CHECK(d.run(3).restart_of == std::optional<std::int64_t>(2));
  const auto a = d.final_state(1), b = d.final_state(3);
  CHECK(a.state.time == b.state.time);
  CHECK(same_bits(a.state.q, b.state.q));
  CHECK(same_bits(a.state.qd, b.state.qd));
  CHECK(same_bits(a.state.qdd, b.state.qdd));
  CHECK(read(f.path / "whole" / "final_state.csv") == read(f.path / "second" / "final_state.csv"));  // q, q', q'' in hex and the clock
  // The first half ends elsewhere (the comparison can fail).
  CHECK_FALSE(same_bits(d.final_state(2).state.q, a.state.q));
  // Without a model file the restart runs the saved run's model: run 2's again, from its end (T .. 2T).
  run(fs::path(), "again", "--restart 2");
  CHECK(d.run(4).model == fs::absolute(first).string());
  CHECK(d.final_state(4).state.time == a.state.time);
  {  // a model file changed since the run read it is said (and run as it is now)
    std::ofstream(first, std::ios::app) << "# edited\n";
    auto r = cli(fmt::format("run --restart 2 -o {} --db {}", (f.path / "edited").string(), db));
    CHECK(r.code == 0);
    CHECK_THAT(r.output, Catch::Contains(first.string() + " has changed since run 2 read it"));
  }
  // A periodic analysis restarted from a converged periodic state is periodic in its first period.
  const std::string periodic = "[[analyses]]\ntype = \"periodic\"\nperiod = 0.30303030303030304\nsteps_per_period = 64\nperiodicity_tolerance = 1e-9\n";
  std::string base = oscillator(1);
  base = base.substr(0, base.find("[[analyses]]")) + periodic;
  const auto per = f.write("periodic.toml", base);
  run(per, "p1");
  run(per, "p2", "--restart 6");
  const auto c1 = rk::testing::read_csv(f.path / "p1" / "periodic_convergence.csv"), c2 = rk::testing::read_csv(f.path / "p2" / "periodic_convergence.csv");
  CHECK(c1.rows.size() > 3);
  CHECK(c2.rows.size() == 1);
  CHECK(c2.number(0, "time") > c1.number(c1.rows.size() - 1, "time"));  // its time goes on from the saved one
  // A model whose DOFs are not the saved ones is refused, naming the run and the DOF.
  const auto other = f.write("other.toml", "[[nodes]]\nname = \"b\"\nkind = \"scalar\"\n[[elements]]\ntype = \"spring\"\nnodes = [\"b\"]\nk = 1.0\n"
                                           "[[analyses]]\ntype = \"static\"\n");
  auto r = cli(fmt::format("-q run {} -o {} --db {} --restart 2", other.string(), (f.path / "o").string(), db));
  expect_one_sentence(r, {"cannot restart from run 2", "'b.q'"});
  CHECK_FALSE(fs::exists(f.path / "o"));
}

TEST_CASE("a run killed with SIGKILL stays consistent and is listed as killed", "[run_db]") {
  Folder f("rotorkit-rundb");
  const std::string db = (f.path / "runs.sqlite").string();
  const auto model = f.write("long.toml", oscillator(50000000));
  const std::string out = (f.path / "out").string();
  std::vector<std::string> argv_s = {ROTORKIT_CLI, "-q", "run", model.string(), "-o", out, "--db", db};
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  REQUIRE(posix_spawn(&pid, ROTORKIT_CLI, &fa, nullptr, argv.data(), environ) == 0);
  posix_spawn_file_actions_destroy(&fa);
  // Wait for its record (at most 60 s: the sanitizer build starts slowly), then kill it.
  bool seen = false;
  for (int i = 0; i < 6000 && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!fs::exists(db)) continue;
    rk::RunDb d(db);
    const auto runs = d.runs();
    seen = !runs.empty() && runs[0].status == "running" && runs[0].pid == pid;
  }
  REQUIRE(seen);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  CHECK(WIFSIGNALED(status));
  auto list = cli("runs list --db " + db);
  CHECK_THAT(list.output, Catch::Contains("killed"));
  rk::RunDb d(db);
  CHECK(d.run(1).status == "killed");
  CHECK(d.integrity_check() == "ok");
  // Killed before its first analysis ended: nothing to restart from, said with the run's id.
  expect_one_sentence(cli(fmt::format("-q run {} -o {} --db {} --restart 1", model.string(), out, db)), {"run 1", "saved no state", "killed"});
  // The next run records normally.
  const auto small = f.write("small.toml", oscillator(3));
  CHECK(cli(fmt::format("-q run {} -o {} --db {}", small.string(), out, db)).code == 0);
  CHECK(d.run(2).status == "completed");
}

TEST_CASE("bad run databases and run ids: one sentence naming the file or the id", "[run_db]") {
  Folder f("rotorkit-rundb");
  const auto model = f.write("m.toml", oscillator(3));
  const auto out = (f.path / "out").string();
  // A text file.
  const auto text = f.write("notes.txt", "these are my notes, not a database\n");
  expect_one_sentence(cli(fmt::format("-q run {} -o {} --db {}", model.string(), out, text.string())), {text.string(), "not an SQLite database"});
  CHECK_FALSE(fs::exists(out));
  CHECK(read(text) == "these are my notes, not a database\n");
  expect_one_sentence(cli("runs list --db " + text.string()), {text.string(), "not an SQLite database"});
  // An SQLite database of something else.
  const fs::path foreign = f.path / "foreign.sqlite";
  sqlite3* h = nullptr;
  REQUIRE(sqlite3_open(foreign.c_str(), &h) == SQLITE_OK);
  REQUIRE(sqlite3_exec(h, "CREATE TABLE birds(name TEXT)", nullptr, nullptr, nullptr) == SQLITE_OK);
  sqlite3_close(h);
  expect_one_sentence(cli("runs list --db " + foreign.string()), {foreign.string(), "not a Rotorkit run database"});
  // A path that cannot be written: its folder is a file.
  const auto blocked = (text / "runs.sqlite").string();
  expect_one_sentence(cli(fmt::format("-q run {} -o {} --db {}", model.string(), out, blocked)), {blocked, "Not a directory"});
  CHECK_FALSE(fs::exists(out));
  // Run ids: unknown, and not a number.
  const std::string db = (f.path / "runs.sqlite").string();
  REQUIRE(cli(fmt::format("-q run {} -o {} --db {}", model.string(), out, db)).code == 0);
  expect_one_sentence(cli("runs show 7 --db " + db), {"no run 7", db});
  expect_one_sentence(cli("runs diff 1 9 --db " + db), {"no run 9", db});
  expect_one_sentence(cli(fmt::format("-q run {} -o {} --db {} --restart 12", model.string(), (f.path / "o2").string(), db)), {"no run 12", db});
  CHECK_FALSE(fs::exists(f.path / "o2"));
  expect_one_sentence(cli("runs show x1 --db " + db), {"'x1' is not a run id"});
  expect_one_sentence(cli(fmt::format("run {} --no-db --restart 1", model.string())), {"--no-db excludes"});
}

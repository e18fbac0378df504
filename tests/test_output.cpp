// The output folder (rk::OutputFolder): an earlier result survives a run into the same path that
// is killed at any step of its commit, hidden folders of killed runs are cleaned up, and a failed
// run's partial results go to NAME.failed, never over NAME (issue 18).
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/kernel/output.hpp>
#include <rotorkit/kernel/testing.hpp>

namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// The folder holds one complete result: run.json and a table that says which run wrote it.
std::string result_of(const fs::path& folder) {
  const std::string a = read(folder / "table.csv"), b = read(folder / "run.json");
  return a == b ? a : "inconsistent: '" + a + "' vs '" + b + "'";
}

void write_result(rk::OutputFolder& out, const std::string& which) {
  out.write_file("table.csv", which);
  out.write_file("sub/more.csv", which);
  out.write_file("run.json", which);
}

std::vector<std::string> hidden(const fs::path& folder) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.path().filename().string().find(".partial-") != std::string::npos) out.push_back(e.path().filename().string());
  return out;
}

// In a child process: write a result "new" into `target` and commit it, killing the process with
// SIGKILL before step number `kill_at` of the commit (none: it completes). Returns whether it was killed.
bool commit_in_child(const fs::path& target, int kill_at, bool no_exchange, bool failed = false) {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    int step = 0;
    try {
      rk::OutputFolder out(target);
      write_result(out, "new");
      out.hooks.no_exchange = no_exchange;
      out.hooks.before = [&](const std::string&) {
        if (step++ == kill_at) ::kill(::getpid(), SIGKILL);
      };
      if (failed) out.commit_failed();
      else out.commit();
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) REQUIRE(WEXITSTATUS(status) == 0);
  return WIFSIGNALED(status);
}

}  // namespace

TEST_CASE("OutputFolder: an earlier result survives a later run into the same path killed at each step of its commit") {
  for (bool no_exchange : {false, true}) {
    CAPTURE(no_exchange);
    int killed_at = 0;
    for (int k = 0;; ++k) {
      CAPTURE(k);
      rk::testing::TempFolder f("rotorkit-output");
      const fs::path target = f.path / "target";
      {
        rk::OutputFolder old(target);
        write_result(old, "old");
        old.commit();
      }
      REQUIRE(result_of(target) == "old");
      const bool killed = commit_in_child(target, k, no_exchange);
      // Whenever it was killed, the target holds a complete result, the old or the new one (without
      // the exchange, from when the next run into the path starts: it puts the old one back).
      std::string now = result_of(target);
      if (!no_exchange || !killed) {
        CHECK((now == "old" || now == "new"));
        CHECK(read(target / "sub/more.csv") == now);
      }
      if (!killed) {
        CHECK(now == "new");
        CHECK(hidden(f.path).empty());
        killed_at = k;
        break;
      }
      // The next run into the path cleans up the killed run's hidden folders (its PID is gone) and
      // finds the target in place; its own commit then replaces it.
      {
        rk::OutputFolder next(target);
        CHECK(hidden(f.path) == std::vector<std::string>{next.temp_path().filename().string()});
        if (no_exchange) now = result_of(target);
        CHECK((now == "old" || now == "new"));
        CHECK(read(target / "sub/more.csv") == now);
        CHECK(result_of(target) == now);
        write_result(next, "next");
        next.commit();
      }
      CHECK(result_of(target) == "next");
      CHECK(hidden(f.path).empty());
      REQUIRE(k < 10);
    }
    // The exchange takes two steps (exchange, remove the earlier result), the fallback three.
    CHECK(killed_at == (no_exchange ? 3 : 2));
  }
}

TEST_CASE("OutputFolder: hidden folders of killed runs are removed when their process is gone, kept while it runs") {
  rk::testing::TempFolder f("rotorkit-output");
  const fs::path target = f.path / "res";
  // A run that was killed half way left .res.partial-PID with a dead PID, and one that still runs
  // (this test's parent process, alive) has its own.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  fs::create_directories(f.path / fmt::format(".res.partial-{}", dead) / "sub");
  fs::create_directories(f.path / fmt::format(".res.partial-{}", ::getppid()));
  fs::create_directories(f.path / ".other.partial-1");  // another target's: not ours to touch
  {
    rk::OutputFolder out(target);
    CHECK_FALSE(fs::exists(f.path / fmt::format(".res.partial-{}", dead)));
    CHECK(fs::exists(f.path / fmt::format(".res.partial-{}", ::getppid())));
    CHECK(fs::exists(f.path / ".other.partial-1"));
  }
  // A replacement without the exchange that was killed between its renames left the earlier
  // result as .res.partial-PID.old and no res: it is put back.
  fs::create_directories(f.path / fmt::format(".res.partial-{}.old", dead));
  std::ofstream(f.path / fmt::format(".res.partial-{}.old", dead) / "run.json") << "old";
  { rk::OutputFolder out(target); }
  CHECK(read(target / "run.json") == "old");
}

TEST_CASE("OutputFolder: a failed run's results go to NAME.failed and leave NAME as it was; a good run removes NAME.failed") {
  rk::testing::TempFolder f("rotorkit-output");
  const fs::path target = f.path / "res";
  {
    rk::OutputFolder good(target);
    write_result(good, "good");
    good.commit();
  }
  {
    rk::OutputFolder failed(target);
    write_result(failed, "failed");
    failed.commit_failed();
    CHECK(failed.failed_path() == f.path / "res.failed");
  }
  CHECK(result_of(target) == "good");
  CHECK(result_of(f.path / "res.failed") == "failed");
  // A second failure replaces the first one's results, as atomically as a good run replaces NAME.
  CHECK_FALSE(commit_in_child(target, -1, false, true));
  CHECK(result_of(f.path / "res.failed") == "new");
  CHECK(result_of(target) == "good");
  {
    rk::OutputFolder again(target);
    write_result(again, "again");
    again.commit();
  }
  CHECK(result_of(target) == "again");
  CHECK_FALSE(fs::exists(f.path / "res.failed"));
  CHECK(hidden(f.path).empty());
  // "res/" names the same folder.
  {
    rk::OutputFolder slash(f.path.string() + "/res/");
    write_result(slash, "slash");
    slash.commit();
  }
  CHECK(result_of(target) == "slash");
}

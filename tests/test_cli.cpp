// The command line program end to end: listings, exit codes, and every bad-input path giving one
// sentence that names the file and line (or the library) and leaving no output folder.
// GCC 12 at -O2 reports std::string operator+ on a returned string (base_model() + "...") as
// -Warray-bounds / -Wstringop-overflow (known false positives of its char_traits::copy inlining,
// GCC PR 105329).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wstringop-overflow"
#endif
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <rotorkit/kernel/testing.hpp>

namespace fs = std::filesystem;

namespace {

using Result = rk::testing::CommandResult;
Result cli(const std::string& args) { return rk::testing::run_command(ROTORKIT_CLI, args); }
using Folder = rk::testing::TempFolder;

std::string base_model() {
  return "[[nodes]]\nname = \"a\"\nkind = \"scalar\"\n[[elements]]\ntype = \"spring\"\nname = \"s1\"\nnodes = [\"a\"]\nk = 100.0\n";
}

// A bad model: the CLI exits with `code`, prints one line containing every `expect`, and writes no output.
void expect_failure(const std::string& model_text, int code, const std::vector<std::string>& expect, const std::string& extra_args = "") {
  Folder f("rotorkit-cli");
  auto model = f.write("bad.toml", model_text);
  auto out = f.path / "out";
  Result r = cli(fmt::format("-q run {} -o {} {}", model.string(), out.string(), extra_args));
  INFO(r.output);
  CHECK(r.code == code);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  for (const auto& e : expect) CHECK_THAT(r.output, Catch::Contains(e));
  CHECK_FALSE(fs::exists(out));
  // Nor a hidden partial folder.
  for (const auto& entry : fs::directory_iterator(f.path)) CHECK(entry.path().filename().string().find("partial") == std::string::npos);
}

}  // namespace

TEST_CASE("rotorkit --version and plugins list every plugin with version and summary") {
  auto v = cli("--version");
  CHECK(v.code == 0);
  CHECK_THAT(v.output, Catch::Contains("rotorkit 0.1.0"));
  auto p = cli("plugins");
  CHECK(p.code == 0);
  for (const char* name : {"spring", "damper", "rigid_body_mass", "linear_beam", "applied_load", "fix", "linear_mpc", "static", "eigen"})
    CHECK_THAT(p.output, Catch::Contains(name));
  CHECK_THAT(p.output, Catch::Contains("1.0.0"));
}

TEST_CASE("plugins --doc prints each parameter with type, unit, default and range") {
  auto d = cli("plugins --doc linear_beam");
  CHECK(d.code == 0);
  CHECK_THAT(d.output, Catch::Contains("EIy") && Catch::Contains("N m^2") && Catch::Contains("(required)") && Catch::Contains("> 0.0"));
  CHECK_THAT(d.output, Catch::Contains("GAy") && Catch::Contains("default: 0.0") && Catch::Contains("template:"));
  // Airloads and inflow models are reached as inline tables of an aero table: so is their template.
  auto inflow = cli("plugins --doc uniform_momentum");
  CHECK(inflow.code == 0);
  CHECK_THAT(inflow.output, Catch::Contains("inflow = { type = \"uniform_momentum\", variation = \"none\", kappa = 1.0 }") &&
                                !Catch::Contains("[[inflow]]"));
  auto airloads = cli("plugins --doc simple_airloads");
  CHECK_THAT(airloads.output, Catch::Contains("airloads = { type = \"simple_airloads\"") && Catch::Contains("[[subsystems.aero]]"));
  auto bad = cli("plugins --doc linear_bea");
  CHECK(bad.code == 2);
  CHECK_THAT(bad.output, Catch::Contains("did you mean 'linear_beam'"));
}

TEST_CASE("run writes run.json and tables; export writes a resolved input that runs the same") {
  Folder f("rotorkit-cli");
  auto model = f.write("m.toml", base_model() + "[[elements]]\ntype = \"applied_load\"\nnode = \"a\"\nforce = [10.0, 0.0, 0.0]\n"
                                                "[[analyses]]\ntype = \"static\"\n");
  auto r = cli(fmt::format("run {} -o {}", model.string(), (f.path / "out").string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  CHECK(fs::exists(f.path / "out" / "run.json"));
  CHECK(fs::exists(f.path / "out" / "scalar_displacements.csv"));
  std::ifstream j(f.path / "out" / "run.json");
  std::string json((std::istreambuf_iterator<char>(j)), {});
  CHECK_THAT(json, Catch::Contains("\"input_hash\"") && Catch::Contains("\"wall_s\"") && Catch::Contains("\"spring\""));
  auto e = cli(fmt::format("export {} -o {}", model.string(), (f.path / "resolved.toml").string()));
  REQUIRE(e.code == 0);
  std::ifstream x(f.path / "resolved.toml");
  std::string resolved((std::istreambuf_iterator<char>(x)), {});
  CHECK_THAT(resolved, Catch::Contains("kind = \"translational\"  # default"));
  auto r2 = cli(fmt::format("run {} -o {}", (f.path / "resolved.toml").string(), (f.path / "out2").string()));
  REQUIRE(r2.code == 0);
  std::ifstream a(f.path / "out" / "scalar_displacements.csv"), b(f.path / "out2" / "scalar_displacements.csv");
  CHECK(std::string((std::istreambuf_iterator<char>(a)), {}) == std::string((std::istreambuf_iterator<char>(b)), {}));
  auto c = cli(fmt::format("check {}", model.string()));
  CHECK(c.code == 0);
  CHECK_THAT(c.output, Catch::Contains("ok (1 nodes, 2 elements"));
}

TEST_CASE("bad input: a missing model file") {
  Result r = cli("-q run /nonexistent/model.toml -o /tmp/rotorkit-never");
  CHECK(r.code == 2);
  CHECK_THAT(r.output, Catch::Contains("/nonexistent/model.toml: cannot open the model file"));
  CHECK_FALSE(fs::exists("/tmp/rotorkit-never"));
}

TEST_CASE("bad input: TOML syntax error names line and column") {
  expect_failure("[[nodes]]\nname = \"a\"\nposition = [0.0, 0.0\n", 2, {"bad.toml:3:", "TOML syntax error"});
}

TEST_CASE("bad input: unknown plugin type lists the valid names and suggests the closest") {
  expect_failure("[[nodes]]\nname = \"a\"\n[[elements]]\ntype = \"sprng\"\nnodes = [\"a\"]\n", 2,
                 {"bad.toml:4:", "unknown element type 'sprng'", "did you mean 'spring'", "linear_beam"});
}

TEST_CASE("bad input: unknown key suggests the closest") {
  expect_failure(base_model() + "[[elements]]\ntype = \"spring\"\nnodes = [\"a\"]\nstifness = 3.0\nk = 1.0\n", 2,
                 {"bad.toml:12:", "unknown key 'stifness'"});
}

TEST_CASE("bad input: wrong value type") {
  expect_failure(base_model() + "[[elements]]\ntype = \"spring\"\nnodes = [\"a\"]\nk = \"stiff\"\n", 2,
                 {"bad.toml:12:", "'k' must be a real", "not a string"});
}

TEST_CASE("bad input: value out of range") {
  expect_failure(base_model() + "[[elements]]\ntype = \"spring\"\nnodes = [\"a\"]\nk = -5.0\n", 2, {"bad.toml:12:", "out of range", ">= 0.0"});
}

TEST_CASE("bad input: element naming an undefined node") {
  // A node-name parameter (rk::node_names) is checked when the model is read, at the key's line.
  expect_failure(base_model() + "[[elements]]\ntype = \"spring\"\nname = \"s2\"\nnodes = [\"b\"]\nk = 1.0\n", 2,
                 {"bad.toml:12:9:", "element 's2' (spring)", "'nodes' names node 'b', which the model does not define (did you mean 'a'?)"});
  expect_failure(base_model() + "[[constraints]]\ntype = \"fix\"\nnode = \"aa\"\n", 2,
                 {"bad.toml:11:", "constraint 'fix_1' (fix)", "'node' names node 'aa'"});
}

TEST_CASE("bad input: a file parameter naming a missing file, at its line, with the path looked for") {
  // direct_matrix's K_file is an rk::file_path: looked for beside the model file when it is read.
  expect_failure(base_model() + "[[elements]]\ntype = \"direct_matrix\"\nname = \"m\"\ndofs = [\"a.q\"]\nK_file = \"no_such.mtx\"\n", 2,
                 {"bad.toml:13:", "element 'm' (direct_matrix)", "'K_file' names the file 'no_such.mtx', which does not exist (looked for ",
                  "no_such.mtx)"});
}

TEST_CASE("bad input: unconstrained static model names the DOFs without stiffness") {
  expect_failure(
      "[[nodes]]\nname = \"a\"\nkind = \"scalar\"\n[[nodes]]\nname = \"free\"\nkind = \"scalar\"\n"
      "[[elements]]\ntype = \"spring\"\nnodes = [\"a\"]\nk = 1.0\n[[elements]]\ntype = \"applied_load\"\nnode = \"free\"\nforce = [1.0, 0.0, 0.0]\n"
      "[[analyses]]\ntype = \"static\"\n",
      4, {"analysis 'static_1' (static) failed", "singular", "free.q carry no stiffness"});
}

TEST_CASE("bad input: a library without a descriptor") {
  expect_failure(fmt::format("plugins = [\"{}/libno_descriptor.so\"]\n", ROTORKIT_BAD_PLUGIN_DIR) + base_model(), 3,
                 {"bad.toml:1:", "libno_descriptor.so has no Rotorkit plugin descriptor"});
}

TEST_CASE("bad input: an ABI-mismatched library names both tags") {
  expect_failure(fmt::format("plugins = [\"{}/libbad_abi.so\"]\n", ROTORKIT_BAD_PLUGIN_DIR) + base_model(), 3,
                 {"libbad_abi.so was built with ABI tag 'gcc-1;", "but this kernel has 'gcc-"});
}

TEST_CASE("bad input: two libraries registering the same name") {
  expect_failure(fmt::format("plugins = [\"{}/libduplicate_spring.so\"]\n", ROTORKIT_BAD_PLUGIN_DIR) + base_model(), 3,
                 {"element 'spring' is registered twice", "libspring.so", "libduplicate_spring.so"});
}

TEST_CASE("bad input: a throwing factory is reported with the plugin and model name") {
  expect_failure(fmt::format("plugins = [\"{}/libthrowing_factory.so\"]\n", ROTORKIT_BAD_PLUGIN_DIR) + base_model() +
                     "[[elements]]\ntype = \"throwing_element\"\nname = \"t\"\n",
                 3, {"element 't' (throwing_element)", "plugin 'throwing_factory'", "out of memory in the model's lookup table"});
}

TEST_CASE("bad input: an explicit plugins entry that does not exist is an error at its line") {
  expect_failure("plugins = [\"no/such/libplugin.so\"]\n" + base_model(), 3, {"bad.toml:1:", "libplugin.so does not exist"});
}

// Issue 18 (t4_truncated_so): the dynamic loader mapped a truncated library and died of SIGBUS.
TEST_CASE("bad input: a truncated or non-ELF library is refused before it is opened") {
  Folder f("rotorkit-cli");
  std::ifstream whole(fmt::format("{}/libthrowing_factory.so", ROTORKIT_BAD_PLUGIN_DIR), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(whole)), {});
  REQUIRE(bytes.size() > 8000);
  auto cut = f.write("libtruncated.so", bytes.substr(0, 8000));
  expect_failure(fmt::format("plugins = [\"{}\"]\n", cut.string()) + base_model(), 3,
                 {"bad.toml:1:", "libtruncated.so is not a usable shared library: it is truncated: its ELF headers describe at least",
                  "but the file has 8000", "rebuild or reinstall it"});
  auto header = f.write("libheader.so", bytes.substr(0, 40));
  expect_failure(fmt::format("plugins = [\"{}\"]\n", header.string()) + base_model(), 3, {"libheader.so is not a usable shared library: it is truncated"});
  auto text = f.write("libtext.so", "not a library\n");
  expect_failure(fmt::format("plugins = [\"{}\"]\n", text.string()) + base_model(), 3, {"libtext.so is not a usable shared library: it is not an ELF file"});
  auto r = cli(fmt::format("conform {}", cut.string()));
  CHECK(r.code == 3);
  CHECK_THAT(r.output, Catch::Contains("it is truncated"));
}

// Issue 18 (t4_ctor_throws_int, t4_static_init_throws, t4_evaluate_throws).
TEST_CASE("bad input: a constructor throwing an int, a throwing static initialiser, an evaluate() that throws") {
  const std::string lib = fmt::format("plugins = [\"{}/libthrowing_factory.so\"]\n", ROTORKIT_BAD_PLUGIN_DIR);
  expect_failure(lib + base_model() + "[[elements]]\ntype = \"throwing_int_element\"\nname = \"t\"\n", 3,
                 {"bad.toml:10:", "element 't' (throwing_int_element): plugin 'throwing_factory'", "libthrowing_factory.so",
                  "its constructor threw an exception that is not a std::exception"});
  expect_failure(fmt::format("plugins = [\"{}/libstatic_init_throws.so\"]\n", ROTORKIT_BAD_PLUGIN_DIR) + base_model(), 3,
                 {"bad.toml:1:", "libstatic_init_throws.so failed while it was loaded (a static initialiser threw): static initialiser exploded"});
  // The element and its plugin are blamed, with where the element is declared; not the analysis' library.
  const std::string transient = "[[elements]]\ntype = \"rigid_body_mass\"\nnode = \"a\"\nmass = 1.0\n[[analyses]]\ntype = \"transient\"\n"
                                "time_step = 0.01\nsteps = 3\n";
  for (const char* which : {"", "int = true\n"}) {
    expect_failure(lib + base_model() + "[[elements]]\ntype = \"throwing_evaluate\"\nname = \"boom\"\nnode = \"a\"\n" + which + transient, 3,
                   {"analysis 'transient_1' (transient) failed: ", "bad.toml:10:1: element 'boom' (throwing_evaluate) (plugin 'throwing_factory',",
                    "libthrowing_factory.so) failed to evaluate at t = 0.01 s: ",
                    *which ? "it threw an exception that is not a std::exception" : "evaluate exploded"});
  }
  auto r = cli(fmt::format("conform {}/libstatic_init_throws.so", ROTORKIT_BAD_PLUGIN_DIR));
  CHECK(r.code == 3);
  CHECK_THAT(r.output, Catch::Contains("libstatic_init_throws.so failed while it was loaded"));
  auto c = cli(fmt::format("conform {}/libthrowing_factory.so", ROTORKIT_BAD_PLUGIN_DIR));
  CHECK(c.code == 5);
  CHECK_THAT(c.output, Catch::Contains("its constructor threw an exception that is not a std::exception"));
}

// Issue 18 (t4_plugin_path_*): filesystem errors on the plugin search path were raw
// `filesystem error` text with exit 70, and a symbolic-link loop in a plugin folder stopped every command.
TEST_CASE("plugin search path: entries that cannot be searched are one sentence; missing ones are reported with -v") {
  Folder f("rotorkit-cli");
  auto model = f.write("m.toml", base_model() + "[[analyses]]\ntype = \"static\"\n");
  auto check_with = [&](const std::string& path, const std::string& flags = "") {
    ::setenv("ROTORKIT_PLUGIN_PATH", path.c_str(), 1);
    Result r = cli(fmt::format("{} check {}", flags, model.string()));
    ::unsetenv("ROTORKIT_PLUGIN_PATH");
    return r;
  };
  fs::create_symlink(f.path / "loop2", f.path / "loop1");
  fs::create_symlink(f.path / "loop1", f.path / "loop2");
  Result loop = check_with((f.path / "loop1").string());
  INFO(loop.output);
  CHECK(loop.code == 3);
  CHECK(std::count(loop.output.begin(), loop.output.end(), '\n') == 1);
  CHECK_THAT(loop.output, Catch::Contains(fmt::format("plugin search path entry {} (ROTORKIT_PLUGIN_PATH) cannot be searched: its symbolic links form a loop",
                                                      (f.path / "loop1").string())));
  CHECK_THAT(loop.output, !Catch::Contains("filesystem error"));

  Result long_name = check_with((f.path / std::string(5000, 'a')).string());
  INFO(long_name.output);
  CHECK(long_name.code == 3);
  CHECK_THAT(long_name.output, Catch::Contains("cannot be searched: the path is longer than the system allows") && Catch::Contains("characters)"));
  CHECK(long_name.output.size() < 400);

  // A loop (or a dangling link) inside a plugin folder is skipped with a warning; the command goes on.
  fs::create_directories(f.path / "plugins");
  fs::create_symlink(f.path / "plugins" / "libloop.so", f.path / "plugins" / "libloop.so");
  fs::create_symlink(f.path / "loop1", f.path / "plugins" / "libelsewhere.so");
  Result inside = check_with((f.path / "plugins").string());
  INFO(inside.output);
  CHECK(inside.code == 0);
  CHECK_THAT(inside.output, Catch::Contains("skipping libloop.so: its symbolic links form a loop") && Catch::Contains("skipping libelsewhere.so"));

  // An entry that does not exist is skipped, said only with -v.
  const std::string missing = (f.path / "not-there").string();
  Result quiet = check_with(missing);
  CHECK(quiet.code == 0);
  CHECK_THAT(quiet.output, !Catch::Contains("not-there"));
  Result verbose = check_with(missing, "-v");
  CHECK(verbose.code == 0);
  CHECK_THAT(verbose.output, Catch::Contains(fmt::format("plugin search path entry {} (ROTORKIT_PLUGIN_PATH) does not exist; skipped", missing)));

  // A folder this user cannot search (as root: run as nobody, where setpriv can).
  fs::create_directories(f.path / "locked" / "inner");
  fs::permissions(f.path / "locked", fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const std::string inner = (f.path / "locked" / "inner").string();
  std::string as = "";
  if (::geteuid() == 0) as = rk::testing::run_command("setpriv", "--version").code == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "skip";
  if (as != "skip") {
    f.write("m2.toml", base_model());
    fs::permissions(f.path, fs::perms::all);
    fs::permissions(f.path / "m2.toml", fs::perms::all);
    Result denied = rk::testing::run_command("env", fmt::format("ROTORKIT_PLUGIN_PATH={} {}{} check {}", inner, as, ROTORKIT_CLI, (f.path / "m2.toml").string()));
    INFO(denied.output);
    // As nobody the build tree itself may not be readable; only judge a run that got to the path.
    if (denied.output.find("inner") != std::string::npos) {
      CHECK(denied.code == 3);
      CHECK_THAT(denied.output, Catch::Contains(fmt::format("plugin search path entry {} (ROTORKIT_PLUGIN_PATH) cannot be searched: permission denied", inner)));
    }
  }
  fs::permissions(f.path / "locked", fs::perms::owner_all);
}

TEST_CASE("conform reports on a library and exits non-zero when it is not a plugin") {
  auto ok = cli("conform spring");
  CHECK(ok.code == 0);
  CHECK_THAT(ok.output, Catch::Contains("0 failed"));
  auto bad = cli(fmt::format("conform {}/libno_descriptor.so", ROTORKIT_BAD_PLUGIN_DIR));
  CHECK(bad.code == 3);
}

TEST_CASE("a solver failure after results were written keeps them in NAME.failed, with run.json saying failed") {
  // static writes displacements.csv, then eigen finds no mass: exit 4; the results written so far
  // (a diverged time history is worth keeping) go to out.failed with run.json recording the
  // failure, and out itself is not written (issue 18: leftover -o folders of failed runs).
  Folder f("rotorkit-cli");
  auto model = f.write("m.toml", base_model() + "[[analyses]]\ntype = \"static\"\n[[analyses]]\ntype = \"eigen\"\n");
  auto out = f.path / "out", failed = f.path / "out.failed";
  Result r = cli(fmt::format("-q run {} -o {}", model.string(), out.string()));
  INFO(r.output);
  CHECK(r.code == 4);
  CHECK_THAT(r.output, Catch::Contains("the model has no mass") &&
                           Catch::Contains(fmt::format("results written so far are in {}; {} is left as it was", failed.string(), out.string())));
  CHECK_FALSE(fs::exists(out));
  REQUIRE(fs::exists(failed / "run.json"));
  CHECK(fs::exists(failed / "scalar_displacements.csv"));
  std::ifstream j(failed / "run.json");
  std::string json((std::istreambuf_iterator<char>(j)), {});
  CHECK_THAT(json, Catch::Contains("\"status\": \"failed\"") && Catch::Contains("no mass"));
}

TEST_CASE("a run that fails in a solver never replaces an earlier good result; the next good run removes NAME.failed") {
  // issue 18, t3_solver_failure_replaces_output: the failed run's partial results used to replace prev.
  Folder f("rotorkit-cli");
  auto good = f.write("good.toml", base_model() + "[[elements]]\ntype = \"rigid_body_mass\"\nnode = \"a\"\nmass = 1.0\n"
                                                  "[[analyses]]\ntype = \"static\"\n[[analyses]]\ntype = \"eigen\"\n");
  auto bad = f.write("bad.toml", base_model() + "[[analyses]]\ntype = \"static\"\n[[analyses]]\ntype = \"eigen\"\n");
  auto prev = f.path / "prev";
  REQUIRE(cli(fmt::format("-q run {} -o {}", good.string(), prev.string())).code == 0);
  REQUIRE(fs::exists(prev / "modes.csv"));
  Result r = cli(fmt::format("-q run {} -o {}", bad.string(), prev.string()));
  INFO(r.output);
  CHECK(r.code == 4);
  CHECK(fs::exists(prev / "modes.csv"));
  std::ifstream j(prev / "run.json");
  CHECK_THAT(std::string((std::istreambuf_iterator<char>(j)), {}), Catch::Contains("\"status\": \"ok\""));
  CHECK(fs::exists(f.path / "prev.failed" / "run.json"));
  REQUIRE(cli(fmt::format("-q run {} -o {}", good.string(), prev.string())).code == 0);
  CHECK_FALSE(fs::exists(f.path / "prev.failed"));
  for (const auto& entry : fs::directory_iterator(f.path)) CHECK(entry.path().filename().string().find("partial") == std::string::npos);
}

TEST_CASE("bad input: [[controls]] name the control, the drive and what was expected") {
  auto control = [](const std::string& body) { return base_model() + "[[controls]]\nname = \"c\"\n" + body; };
  expect_failure(control("drives = [\"sl.k\"]\n"), 2,
                 {"bad.toml:9:", "control 'c': drive 'sl.k': no element or constraint is named 'sl'", "did you mean 's1'?"});
  expect_failure(control("drives = [\"s1.nodes\"]\n"), 2, {"bad.toml:9:", "element 's1' (spring) has no real parameter 'nodes'"});
  expect_failure(control("drives = [\"s1.direction\"]\n"), 2, {"bad.toml:9:", "'direction' of element 's1' (spring) is a list"});
  expect_failure(control("drives = [\"s1.k\"]\ngains = [1.0, 2.0]\n"), 2, {"bad.toml:9:", "'gains' has 2 entries for 1 drives"});
  expect_failure(base_model() + "[[constraints]]\ntype = \"fix\"\nname = \"hold\"\nnode = \"a\"\n[[controls]]\nname = \"c\"\ndrives = [\"hold.values[0]\"]\n", 2,
                 {"bad.toml:13:", "'values' of constraint 'hold' (fix) has 0 entries", "write 'values' in full"});
  expect_failure(control("value = -200.0\ndrives = [\"s1.k\"]\n"), 2,
                 {"bad.toml:9:1: control 'c' = -200 drives 'k' of element 's1' (spring) out of its range", "expected >= 0.0"});
  expect_failure(control("drives = [\"s1.k\"]\n[[controls]]\nname = \"c\"\ndrives = [\"s1.k\"]\n"), 2,
                 {"bad.toml:12:", "control name 'c' is already used at", "bad.toml:9:1"});
  // An index too long to be one (it used to escape as an internal error from std::stoi).
  expect_failure(control("drives = [\"s1.direction[99999999999999999999]\"]\n"), 2,
                 {"bad.toml:9:", "drive 's1.direction[99999999999999999999]'", "expected \"<element or constraint>.<key>\""});
  expect_failure(base_model() + "[[analyses]]\ntype = \"static\"\n[sweep]\nparameter = \"global_frame.velocity[99999999999999999999]\"\nvalues = [1.0]\n", 2,
                 {"bad.toml:", "sweep parameter 'global_frame.velocity[99999999999999999999]'", "entry i of a list"});
  expect_failure(base_model() + "[[analyses]]\ntype = \"static\"\n[sweep]\nparameter = \"global_frame.velocity[7]\"\nvalues = [1.0]\n", 2,
                 {"bad.toml:", "'velocity' is not written as a list with an entry 7"});
}

TEST_CASE("export writes [[controls]] with the written (zero-control) parameters, so the export runs the same") {
  Folder f("rotorkit-cli");
  auto model = f.write("m.toml", base_model() + "[[elements]]\ntype = \"applied_load\"\nname = \"push\"\nnode = \"a\"\nforce = [10.0, 0.0, 0.0]\n"
                                                "[[controls]]\nname = \"pull\"\nunit = \"N\"\nvalue = 5.0\ndrives = [\"push.force[0]\"]\n"
                                                "gains = [2.0]\n[[analyses]]\ntype = \"static\"\n");
  REQUIRE(cli(fmt::format("-q run {} -o {}", model.string(), (f.path / "out").string())).code == 0);
  REQUIRE(cli(fmt::format("export {} -o {}", model.string(), (f.path / "resolved.toml").string())).code == 0);
  std::ifstream x(f.path / "resolved.toml");
  const std::string resolved((std::istreambuf_iterator<char>(x)), {});
  CHECK_THAT(resolved, Catch::Contains("force = [10.0, 0.0, 0.0]") && Catch::Contains("[[controls]]") &&
                           Catch::Contains("drives = [\"push.force[0]\"]"));
  REQUIRE(cli(fmt::format("-q run {} -o {}", (f.path / "resolved.toml").string(), (f.path / "out2").string())).code == 0);
  std::ifstream a(f.path / "out" / "scalar_displacements.csv"), b(f.path / "out2" / "scalar_displacements.csv");
  const std::string first((std::istreambuf_iterator<char>(a)), {});
  CHECK_THAT(first, Catch::Contains("a,0.2"));  // (10 + 2 x 5) N on k = 100 N/m
  CHECK(first == std::string((std::istreambuf_iterator<char>(b)), {}));
}

TEST_CASE("export of a rotor model with [[subsystems.aero]] runs the same (examples/aero_model)") {
  Folder f("rotorkit-cli");
  const std::string model = std::string(ROTORKIT_SOURCE_DIR) + "/examples/aero_model/aero_model.toml";
  REQUIRE(cli(fmt::format("export {} -o {}", model, (f.path / "resolved.toml").string())).code == 0);
  std::ifstream x(f.path / "resolved.toml");
  const std::string resolved((std::istreambuf_iterator<char>(x)), {});
  CHECK_THAT(resolved, Catch::Contains("[[subsystems.aero]]") && Catch::Contains("airloads = { type = \"simple_airloads\""));
  REQUIRE(cli(fmt::format("-q run {} -o {}", model, (f.path / "out").string())).code == 0);
  auto r = cli(fmt::format("-q run {} -o {}", (f.path / "resolved.toml").string(), (f.path / "out2").string()));
  INFO(r.output);
  REQUIRE(r.code == 0);
  for (const char* table : {"section_kinematics.csv", "displacements.csv"}) {
    std::ifstream a(f.path / "out" / table), b(f.path / "out2" / table);
    CHECK(std::string((std::istreambuf_iterator<char>(a)), {}) == std::string((std::istreambuf_iterator<char>(b)), {}));
  }
}

// Repository and tool hygiene (issue 18): the test Session leaves no temporary folder behind, the
// docs and examples cite no file outside the repository, `plugins --doc` prints only templates
// a model file takes, and `export` writes a model that reads back.
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "rotorkit/kernel/testing.hpp"

namespace fs = std::filesystem;

namespace {

const std::string tiny_model =
    "[[nodes]]\nname = \"a\"\nkind = \"scalar\"\n[[elements]]\ntype = \"spring\"\nnodes = [\"a\"]\nk = 10.0\n"
    "[[elements]]\ntype = \"load_history\"\nnode = \"a\"\nshape = \"step\"\namplitude = 2.0\n"
    "[[elements]]\ntype = \"nonlinear_damper\"\nnodes = [\"a\"]\ncoefficients = [2.0, 0.5]\n"
    "[[analyses]]\ntype = \"transient\"\ntime_step = 0.01\nsteps = 3\n[[analyses]]\ntype = \"linearize\"\n";

rk::testing::CommandResult cli(const std::string& args) { return rk::testing::run_command(ROTORKIT_CLI, args); }

}  // namespace

TEST_CASE("a test Session removes its temporary folder when it goes") {
  fs::path out;
  {
    rk::testing::Session s;
    out = s.run("[[nodes]]\nname = \"a\"\nkind = \"scalar\"\n[[elements]]\ntype = \"spring\"\nnodes = [\"a\"]\nk = 10.0\n"
                "[[analyses]]\ntype = \"static\"\n");
    REQUIRE(fs::exists(out));
  }
  CHECK_FALSE(fs::exists(out));
}

// docs/ and examples/ (and the READMEs) must state facts and provenance themselves: a user of the
// repository does not have the project's shared/ folder.
TEST_CASE("docs, examples and READMEs cite no file under shared/") {
  const fs::path root = ROTORKIT_SOURCE_DIR;
  const std::regex shared_path(R"((^|[^A-Za-z0-9_])(\.\./)?shared/[A-Za-z0-9_.])");
  std::vector<fs::path> files = {root / "README.md"};
  for (const char* dir : {"docs", "examples", "plugins", "sdk"})
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      const auto ext = e.path().extension();
      const bool text = ext == ".md" || ext == ".toml" || (std::string(dir) == "examples" && (ext == ".py" || ext == ".txt"));
      if (e.is_regular_file() && text) files.push_back(e.path());
    }
  std::vector<std::string> citing;
  for (const auto& f : files) {
    std::ifstream in(f);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      if (std::regex_search(line, shared_path)) citing.push_back(fmt::format("{}:{}: {}", fs::relative(f, root).string(), n, line));
  }
  INFO(fmt::format("{}", fmt::join(citing, "\n")));
  CHECK(citing.empty());
}

// Interference models and the vortex wakes are not read from a model file yet: no template that
// the model file would refuse.
TEST_CASE("plugins --doc prints no template for a model that model files do not take") {
  auto wake = cli("plugins --doc free_wake");
  CHECK(wake.code == 0);
  CHECK_THAT(wake.output, Catch::Contains("template: none; inflow 'free_wake' is not coupled to the rotor's computed loads yet"));
  CHECK_THAT(wake.output, !Catch::Contains("inflow = { type = \"free_wake\""));
  auto ground = cli("plugins --doc ground_effect");
  CHECK(ground.code == 0);
  CHECK_THAT(ground.output, Catch::Contains("template: none; interference 'ground_effect' is not read from a model file yet"));
  CHECK_THAT(ground.output, !Catch::Contains("[[interference]]"));
  auto inflow = cli("plugins --doc pitt_peters");
  CHECK_THAT(inflow.output, Catch::Contains("template:\n") && Catch::Contains("inflow = { type = \"pitt_peters\""));
}

// An exported model writes every default; reading it back gives the same model, so a parameter at
// its default is never refused as not applying to the chosen option.
TEST_CASE("export writes a model that reads back") {
  rk::testing::TempFolder f("rotorkit-test-export");
  const auto model = f.write("m.toml", tiny_model);
  auto exported = cli(fmt::format("export \"{}\" -o \"{}\"", model.string(), (f.path / "exported.toml").string()));
  INFO(exported.output);
  REQUIRE(exported.code == 0);
  // Run, not only check: analyses are built when they run. Before they were judged by value, the
  // exported defaults were refused: the transient's alpha/rho_infinity/beta/gamma and end_time,
  // a viscous nonlinear_damper's spring law and series_stiffness, linearize's steps and base.
  auto run = cli(fmt::format("-q run \"{}\" -o \"{}\"", (f.path / "exported.toml").string(), (f.path / "out").string()));
  INFO(run.output);
  CHECK(run.code == 0);
}

#pragma once
// CLI subcommands: each file apps/rotorkit/cmd_*.cpp registers its own with a static
// CommandRegistration, so adding a command never edits main.cpp.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rk::cli {

struct Options {
  int verbosity = 0;  // -1 quiet, 0 default, 1 verbose
};

struct Command {
  std::string name, usage, summary;
  std::function<int(const std::vector<std::string>& args, const Options&)> run;
};

std::vector<Command>& commands();

struct CommandRegistration {
  explicit CommandRegistration(Command c) { commands().push_back(std::move(c)); }
};

// A run id of the run database (a whole number >= 1), or the usage error naming the text.
std::int64_t parse_run_id(const std::string& text, const std::string& usage);

// A progress printer for the options (nothing when quiet).
std::function<void(const std::string&)> progress_printer(const Options& o);

}  // namespace rk::cli

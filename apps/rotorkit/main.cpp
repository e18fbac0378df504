// rotorkit: the command line program. Thin: it parses arguments, calls the kernel, and turns
// an rk::Error into one line on stderr and its documented exit code.
#include <cstdio>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "command.hpp"
#include "rotorkit/abi.hpp"
#include "rotorkit/error.hpp"

namespace rk::cli {

std::vector<Command>& commands() {
  static std::vector<Command> list;
  return list;
}

std::function<void(const std::string&)> progress_printer(const Options& o) {
  if (o.verbosity < 0) return nullptr;
  return [](const std::string& line) { std::fprintf(stderr, "rotorkit: %s\n", line.c_str()); };
}

}  // namespace rk::cli

namespace {

void usage(std::FILE* to) {
  std::fprintf(to, "usage: rotorkit [-v|-q] COMMAND [ARGS]\n\ncommands:\n");
  auto list = rk::cli::commands();
  std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& c : list) std::fprintf(to, "  %-40s %s\n", c.usage.c_str(), c.summary.c_str());
  std::fprintf(to,
               "\noptions: -v/--verbose more detail, -q/--quiet errors only, --version, --help\n"
               "exit codes: 0 ok, 1 usage, 2 input error, 3 plugin error, 4 solver error, 5 conformance failed, 70 internal error\n");
}

}  // namespace

int main(int argc, char** argv) {
  rk::cli::Options opts;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-v" || a == "--verbose") opts.verbosity = 1;
    else if (a == "-q" || a == "--quiet") opts.verbosity = -1;
    else args.push_back(a);
  }
  auto logger = spdlog::stderr_color_mt("rotorkit");
  logger->set_pattern("rotorkit: %l: %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(opts.verbosity > 0 ? spdlog::level::debug : opts.verbosity < 0 ? spdlog::level::err : spdlog::level::warn);

  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    usage(args.empty() ? stderr : stdout);
    return args.empty() ? 1 : 0;
  }
  if (args[0] == "--version") {
    std::printf("rotorkit %s (plugin ABI %d.%d, %s)\n", ROTORKIT_VERSION, ROTORKIT_ABI_MAJOR, ROTORKIT_ABI_MINOR, rk::kernel_abi_tag());
    return 0;
  }
  for (const auto& c : rk::cli::commands()) {
    if (c.name != args[0]) continue;
    try {
      return c.run({args.begin() + 1, args.end()}, opts);
    } catch (const rk::Error& e) {
      std::fprintf(stderr, "rotorkit: error: %s\n", e.what());
      return static_cast<int>(e.code());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rotorkit: internal error: %s\n", e.what());
      return static_cast<int>(rk::ExitCode::internal_error);
    } catch (...) {
      std::fprintf(stderr, "rotorkit: internal error: an exception that is not a std::exception\n");
      return static_cast<int>(rk::ExitCode::internal_error);
    }
  }
  std::fprintf(stderr, "rotorkit: unknown command '%s'\n", args[0].c_str());
  usage(stderr);
  return 1;
}

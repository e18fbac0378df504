#include "rotorkit/kernel/loader.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <mutex>

#include <dlfcn.h>
#include <elf.h>
#include <link.h>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "rotorkit/abi.hpp"

namespace rk {

namespace fs = std::filesystem;

namespace {

// Opened libraries, never closed: plugin objects and their vtables must outlive every owner.
boost::dll::shared_library& keep_open(boost::dll::shared_library lib) {
  static std::mutex mutex;
  static auto* libraries = new std::deque<boost::dll::shared_library>();  // intentionally leaked
  std::lock_guard lock(mutex);
  libraries->push_back(std::move(lib));
  return libraries->back();
}

bool is_plugin_file(const fs::path& p) {
  auto name = p.filename().string();
  return p.extension() == ".so" && name.rfind("lib", 0) == 0;
}

// A path as a message shows it: whole, or its two ends when it is longer than a line.
std::string shown(const fs::path& p) {
  const std::string s = p.string();
  if (s.size() <= 160) return s;
  return fmt::format("{}...{} ({} characters)", s.substr(0, 60), s.substr(s.size() - 40), s.size());
}

// Why a path could not be used, as the end of a sentence.
std::string reason(const std::error_code& ec) {
  if (ec == std::errc::permission_denied) return "permission denied (it, or a folder on its way, cannot be searched by this user)";
  if (ec == std::errc::too_many_symbolic_link_levels) return "its symbolic links form a loop";
  if (ec == std::errc::filename_too_long) return "the path is longer than the system allows";
  if (ec == std::errc::not_a_directory) return "a part of the path before its end is not a folder";
  return ec.message();
}

// The file's ELF headers checked against the file itself before the dynamic loader maps it: a
// truncated or damaged library would be mapped past its end and fault (SIGBUS) in dlopen.
void check_elf(const fs::path& path, const std::string& file) {
  auto bad = [&](const std::string& why) {
    throw Error(fmt::format("plugin library {} is not a usable shared library: {}; rebuild or reinstall it", file, why), ExitCode::plugin_error);
  };
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) bad(fmt::format("it cannot be read ({})", ec ? reason(ec) : std::string(std::strerror(errno))));
  auto read = [&](std::uintmax_t at, void* to, std::size_t n) {
    in.seekg(static_cast<std::streamoff>(at));
    in.read(static_cast<char*>(to), static_cast<std::streamsize>(n));
    return static_cast<std::size_t>(in.gcount()) == n;
  };
  ElfW(Ehdr) h{};
  if (!read(0, h.e_ident, EI_NIDENT) || std::memcmp(h.e_ident, ELFMAG, SELFMAG) != 0) bad("it is not an ELF file");
  if (h.e_ident[EI_CLASS] != (sizeof(void*) == 8 ? ELFCLASS64 : ELFCLASS32))
    bad(fmt::format("it is a {}-bit ELF file and this program is {}-bit", h.e_ident[EI_CLASS] == ELFCLASS64 ? 64 : 32, 8 * sizeof(void*)));
  const auto truncated = [&](std::uintmax_t need) {
    bad(fmt::format("it is truncated: its ELF headers describe at least {} bytes but the file has {}", need, size));
  };
  if (!read(0, &h, sizeof h)) truncated(sizeof h);
  if (h.e_type != ET_DYN) bad("it is an ELF file but not a shared library (ELF type " + std::to_string(h.e_type) + ")");
  if (h.e_phentsize != sizeof(ElfW(Phdr)) || h.e_phnum == 0) bad("its ELF header has no valid program header table");
  std::uintmax_t need = h.e_phoff + std::uintmax_t{h.e_phnum} * sizeof(ElfW(Phdr));
  if (h.e_shoff != 0) need = std::max(need, h.e_shoff + std::uintmax_t{h.e_shnum} * h.e_shentsize);
  if (need > size) truncated(need);
  std::vector<ElfW(Phdr)> ph(h.e_phnum);
  if (!read(h.e_phoff, ph.data(), ph.size() * sizeof(ElfW(Phdr)))) truncated(need);
  for (const auto& p : ph)
    if (p.p_type != PT_NULL && p.p_filesz > 0) need = std::max(need, std::uintmax_t{p.p_offset} + p.p_filesz);
  if (need > size) truncated(need);
}

// Calls f, turning any exception that is not an rk::Error into one that says what was running
// (`what`, a phrase) and with what message; `code` is the exit code.
template <class F>
void reported(F&& f, const std::string& what, ExitCode code) {
  try {
    f();
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", what, e.what()), e.code());
  } catch (const std::exception& e) {
    throw Error(fmt::format("{}: {}", what, e.what()), code);
  } catch (...) {
    throw Error(fmt::format("{}: it threw an exception that is not a std::exception", what), code);
  }
}

}  // namespace

void PluginLoader::load(const fs::path& library) {
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(library, ec);
  if (ec) canonical = library;
  if (std::find(seen_.begin(), seen_.end(), canonical) != seen_.end()) return;
  const std::string file = shown(library);
  const fs::file_status st = fs::status(library, ec);
  if (st.type() == fs::file_type::not_found) throw Error(fmt::format("plugin library {} does not exist", file), ExitCode::plugin_error);
  if (ec) throw Error(fmt::format("plugin library {} cannot be opened: {}", file, reason(ec)), ExitCode::plugin_error);
  if (!fs::is_regular_file(st)) throw Error(fmt::format("plugin library {} is not a file", file), ExitCode::plugin_error);
  check_elf(library, file);

  // dlopen first for the loader's own message (Boost.DLL drops dlerror()); the handle stays open.
  // The library's static initialisers run inside it: one that throws is reported with the file.
  // glibc declares dlopen nothrow, so a direct call would let the compiler drop the handler:
  // call it through a pointer the compiler cannot see through.
  void* (*volatile open)(const char*, int) = &dlopen;
  void* handle = nullptr;
  reported([&] { handle = open(canonical.c_str(), RTLD_NOW | RTLD_LOCAL); },
           fmt::format("plugin library {} failed while it was loaded (a static initialiser threw)", file), ExitCode::plugin_error);
  if (!handle) {
    const char* why = dlerror();
    throw Error(fmt::format("plugin library {} could not be opened: {}", file, why ? why : "unknown reason"), ExitCode::plugin_error);
  }
  boost::dll::shared_library lib(boost::dll::fs::path(canonical.string()), boost::dll::load_mode::rtld_now);
  if (!lib.has("rotorkit_plugin"))
    throw Error(fmt::format("{} has no Rotorkit plugin descriptor (symbol 'rotorkit_plugin'); plugins declare one with ROTORKIT_PLUGIN(name, version)", file),
                ExitCode::plugin_error);
  auto& kept = keep_open(std::move(lib));
  // Plain data: reading it runs no plugin code.
  const auto& d = kept.get_alias<const PluginDescriptor>("rotorkit_plugin");
  if (d.magic != plugin_magic)
    throw Error(fmt::format("{} exports 'rotorkit_plugin' but it is not a Rotorkit descriptor (wrong magic number)", file), ExitCode::plugin_error);
  if (d.abi_major != ROTORKIT_ABI_MAJOR || d.abi_minor > ROTORKIT_ABI_MINOR)
    throw Error(fmt::format("{} was built for plugin ABI {}.{} but this kernel provides {}.{}; rebuild the plugin against this sdk", file,
                            d.abi_major, d.abi_minor, ROTORKIT_ABI_MAJOR, ROTORKIT_ABI_MINOR),
                ExitCode::plugin_error);
  if (std::strcmp(d.abi_tag, kernel_abi_tag()) != 0)
    throw Error(fmt::format("{} was built with ABI tag '{}' but this kernel has '{}'; rebuild the plugin with the same compiler, build type and libraries",
                            file, d.abi_tag, kernel_abi_tag()),
                ExitCode::plugin_error);

  registry_.begin_library(d.plugin_name, d.plugin_version, library.string());
  try {
    reported([&] { d.register_all(registry_); }, fmt::format("plugin '{}' ({}) failed to register", d.plugin_name, file), ExitCode::plugin_error);
  } catch (...) {
    registry_.end_library();
    throw;
  }
  registry_.end_library();
  if (registry_.from_library(library.string()).empty())
    throw Error(fmt::format("plugin '{}' ({}) registered no models", d.plugin_name, file), ExitCode::plugin_error);
  seen_.push_back(canonical);
  loaded_.push_back({d.plugin_name, d.plugin_version, library.string()});
  spdlog::debug("loaded plugin {} {} from {}", d.plugin_name, d.plugin_version, file);
}

void PluginLoader::load_directory(const fs::path& folder) {
  std::vector<fs::path> files;
  std::error_code ec;
  auto fail = [&] {
    throw Error(fmt::format("plugin folder {} cannot be searched: {}", shown(folder), reason(ec)), ExitCode::plugin_error);
  };
  auto it = fs::directory_iterator(folder, ec);
  if (ec) fail();
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) fail();
    if (!is_plugin_file(it->path())) continue;
    std::error_code entry_ec;
    const fs::file_status st = it->status(entry_ec);  // follows symbolic links
    if (entry_ec) {
      spdlog::warn("plugin folder {}: skipping {}: {}", shown(folder), it->path().filename().string(), reason(entry_ec));
      continue;
    }
    if (fs::is_regular_file(st)) files.push_back(it->path());
  }
  if (ec) fail();
  std::sort(files.begin(), files.end());
  for (const auto& f : files) load(f);
}

std::vector<fs::path> PluginLoader::default_search_path() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("ROTORKIT_PLUGIN_PATH")) {
    std::string s = env;
    std::size_t start = 0;
    while (start <= s.size()) {
      std::size_t end = s.find(':', start);
      if (end == std::string::npos) end = s.size();
      if (end > start) out.emplace_back(s.substr(start, end - start));
      start = end + 1;
    }
  }
  // lib/rotorkit/ beside librotorkit.so: the same layout in the build tree and in an install.
  out.push_back(fs::path(boost::dll::this_line_location().parent_path().string()) / "rotorkit");
  return out;
}

void PluginLoader::load_default_plugins() {
  const auto path = default_search_path();
  for (std::size_t i = 0; i < path.size(); ++i) {
    const fs::path& p = path[i];
    const char* from = i + 1 < path.size() ? "ROTORKIT_PLUGIN_PATH" : "beside librotorkit.so";
    std::error_code ec;
    const fs::file_status st = fs::status(p, ec);
    if (st.type() == fs::file_type::not_found) {
      spdlog::info("plugin search path entry {} ({}) does not exist; skipped", shown(p), from);
      continue;
    }
    if (ec)
      throw Error(fmt::format("plugin search path entry {} ({}) cannot be searched: {}", shown(p), from, reason(ec)), ExitCode::plugin_error);
    if (fs::is_directory(st))
      load_directory(p);
    else
      load(p);
  }
}

}  // namespace rk

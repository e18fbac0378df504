#include "rotorkit/kernel/output.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include "rotorkit/error.hpp"
#include "rotorkit/hdf5.hpp"

namespace rk {

namespace fs = std::filesystem;

namespace {

bool process_runs(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

// Hidden folders of earlier runs into `target` whose process no longer runs: `.NAME.partial-PID`
// (a run killed while it ran or committed: removed) and `.NAME.partial-PID.old` (an earlier result
// moved aside by a replacement without an atomic exchange that was killed before the new result
// was in place: put back if NAME is missing, else removed).
void clean_stale(const fs::path& parent, const fs::path& target) {
  const std::string prefix = "." + target.filename().string() + ".partial-";
  std::vector<fs::path> partial, old;
  std::error_code ec;
  for (auto it = fs::directory_iterator(parent, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    std::string pid = name.substr(prefix.size());
    const bool is_old = pid.size() > 4 && pid.ends_with(".old");
    if (is_old) pid.resize(pid.size() - 4);
    if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const long id = std::stol(pid);
    if (id == ::getpid() || process_runs(id)) continue;
    (is_old ? old : partial).push_back(it->path());
  }
  for (const auto& o : old) {
    if (!fs::exists(fs::symlink_status(target, ec))) {
      fs::rename(o, target, ec);
      if (!ec) continue;
    }
    fs::remove_all(o, ec);
  }
  for (const auto& p : partial) fs::remove_all(p, ec);
}

}  // namespace

OutputFolder::OutputFolder(fs::path final_path) : final_(std::move(final_path)) {
  if (final_.filename().empty() && final_.has_parent_path()) final_ = final_.parent_path();  // "out/" is "out"
  fs::path parent = final_.parent_path().empty() ? fs::path(".") : final_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  clean_stale(parent, final_);
  temp_ = parent / fmt::format(".{}.partial-{}", final_.filename().string(), ::getpid());
  fs::remove_all(temp_, ec);
  if (!fs::create_directory(temp_, ec))
    throw Error(fmt::format("cannot create the output folder {}: {}", temp_.string(), ec.message()));
}

OutputFolder::~OutputFolder() {
  results_.reset();  // an unfinished results.h5 is removed with its folder
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

void OutputFolder::write_file(const std::string& name, const std::string& content) {
  const fs::path p = temp_ / name, partial = p.string() + ".partial";
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  // The cause in the system's words (a full disk, a name that is a folder, permissions).
  auto fail = [&](int err) {
    std::error_code rm;
    fs::remove(partial, rm);
    throw Error(fmt::format("cannot write {}: {}", (final_ / name).string(), std::strerror(err)));
  };
  {
    errno = 0;
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) fail(errno ? errno : EIO);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) fail(errno ? errno : EIO);
  }
  if (::rename(partial.c_str(), p.c_str()) != 0) fail(errno);
  if (std::find(files_.begin(), files_.end(), name) == files_.end()) files_.push_back(name);
}

void OutputFolder::set_table_format(const std::string& format) {
  if (format != "csv" && format != "hdf5" && format != "both")
    throw Error(fmt::format("internal: table format '{}' (expected csv, hdf5 or both)", format), ExitCode::internal_error);
  csv_ = format != "hdf5";
  hdf5_ = format != "csv";
}

void OutputFolder::close_results() {
  if (!results_) return;
  results_->close();
  results_.reset();
}

std::string to_csv(const Table& table) {
  std::string out;
  auto cell = [](const Table::Cell& c) -> std::string {
    if (auto d = std::get_if<double>(&c)) return fmt::format("{}", *d);
    if (auto i = std::get_if<long>(&c)) return std::to_string(*i);
    const auto& s = std::get<std::string>(c);
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  for (std::size_t i = 0; i < table.columns.size(); ++i) out += (i ? "," : "") + table.columns[i];
  out += "\n";
  for (const auto& row : table.rows) {
    if (row.size() != table.columns.size())
      throw Error(fmt::format("internal: table {} has a row of {} cells for {} columns", table.name, row.size(), table.columns.size()),
                  ExitCode::internal_error);
    for (std::size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + cell(row[i]);
    out += "\n";
  }
  return out;
}

void OutputFolder::write_table(const Table& table) {
  if (csv_) write_file(table.name + ".csv", to_csv(table));
  if (!hdf5_) return;
  if (!results_) {
    results_ = std::make_unique<hdf5::File>(temp_ / "results.h5");
    if (std::find(files_.begin(), files_.end(), "results.h5") == files_.end()) files_.push_back("results.h5");
  }
  results_->remove(table.name);  // a table written again replaces the earlier one, as its CSV file does
  results_->table(table.name, table);
}

// The finished temporary folder becomes `target`. An existing target is swapped with it in one
// atomic exchange, then removed from the temporary name; where the file system has no exchange,
// it is first renamed to `.NAME.partial-PID.old` (from where the next run puts it back if this one
// is killed before the new folder is in place).
void OutputFolder::move_into(const fs::path& target) {
  auto step = [&](const char* name) {
    if (hooks.before) hooks.before(name);
  };
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(target, ec))) {
    step("rename into place");
    fs::rename(temp_, target, ec);
    if (ec) throw Error(fmt::format("cannot move the results into {}: {}", target.string(), ec.message()));
    committed_ = true;
    return;
  }
  bool exchanged = false;
#ifdef RENAME_EXCHANGE
  if (!hooks.no_exchange) {
    step("exchange");
    if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0)
      exchanged = true;
    else if (errno != EINVAL && errno != ENOSYS && errno != EOPNOTSUPP)
      throw Error(fmt::format("cannot replace the existing output folder {}: {}", target.string(), std::strerror(errno)));
  }
#endif
  if (exchanged) {
    committed_ = true;  // temp_ now holds the earlier result
    step("remove the earlier result");
    fs::remove_all(temp_, ec);
    return;
  }
  const fs::path old = temp_.string() + ".old";
  fs::remove_all(old, ec);
  step("move the earlier result aside");
  fs::rename(target, old, ec);
  if (ec) throw Error(fmt::format("cannot replace the existing output folder {}: {}", target.string(), ec.message()));
  step("rename into place");
  fs::rename(temp_, target, ec);
  if (ec) {
    std::error_code back;
    fs::rename(old, target, back);
    throw Error(fmt::format("cannot move the results into {}: {}", target.string(), ec.message()));
  }
  committed_ = true;
  step("remove the earlier result");
  fs::remove_all(old, ec);
}

void OutputFolder::commit() {
  close_results();
  move_into(final_);
  // A failed run's partial results beside NAME are out of date now.
  std::error_code ec;
  if (fs::exists(fs::symlink_status(failed_path(), ec))) {
    if (hooks.before) hooks.before("remove an earlier failed result");
    fs::remove_all(failed_path(), ec);
  }
}

void OutputFolder::commit_failed() {
  close_results();
  move_into(failed_path());
}

}  // namespace rk

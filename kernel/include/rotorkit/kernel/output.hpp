#pragma once
// The output folder of a run. Everything is written into a hidden sibling folder
// `.NAME.partial-PID` that is moved into place only when the run ends:
// - a run that succeeds replaces NAME atomically (an earlier NAME is never missing, whenever the
//   process is killed), and removes a `NAME.failed` left by an earlier failed run;
// - a run whose solver failed after writing results moves them to `NAME.failed` (commit_failed),
//   never over NAME;
// - any other failure leaves nothing.
// Hidden folders of runs into NAME that were killed (their PID no longer runs) are cleaned up when
// the next run into NAME starts; a killed replacement's earlier result is restored if NAME is gone.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rotorkit/analysis.hpp"

namespace rk::hdf5 {
class File;
}

namespace rk {

class OutputFolder final : public OutputSink {
 public:
  explicit OutputFolder(std::filesystem::path final_path);
  ~OutputFolder() override;  // removes the temporary folder unless committed
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Tables go to NAME.csv ("csv", the default), to the group NAME of results.h5 ("hdf5", one
  // dataset per column: docs/hdf5_layout.md), or both ("both"); the model's [output] format.
  void write_table(const Table& table) override;
  // Every file is written as NAME.partial and renamed, so none is ever seen half written.
  void write_file(const std::string& name, const std::string& content) override;
  void set_table_format(const std::string& format);
  // Move the finished folder into place, replacing an older result of the same name atomically.
  void commit();
  // Move the results of a failed run to failed_path() (replacing an older one), not over NAME.
  void commit_failed();

  const std::filesystem::path& final_path() const { return final_; }
  std::filesystem::path failed_path() const { return final_.string() + ".failed"; }
  const std::filesystem::path& temp_path() const { return temp_; }

  // For tests: called with the name of each step of a commit before it is taken (a test kills the
  // process there), and a switch that takes the path without an atomic exchange (file systems
  // without renameat2's RENAME_EXCHANGE).
  struct CommitHooks {
    std::function<void(const std::string& step)> before;
    bool no_exchange = false;
  };
  CommitHooks hooks;
  const std::vector<std::string>& files() const { return files_; }

 private:
  std::filesystem::path final_, temp_;
  std::vector<std::string> files_;
  bool committed_ = false;
  bool csv_ = true, hdf5_ = false;
  std::unique_ptr<hdf5::File> results_;  // results.h5 while tables are written into it
  void move_into(const std::filesystem::path& target);
  void close_results();
};

// CSV text of a table (header row, then rows; doubles in shortest round-trip form).
std::string to_csv(const Table& table);

}  // namespace rk

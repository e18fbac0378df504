#pragma once
// Helpers for tests: a registry with the built-in plugins loaded, running a model given as TOML
// text, reading the CSV (and Matrix Market) files a run wrote, running the command line program,
// temporary folders, comparing a run with stored reference tables, and a small mock System with
// an in-memory analysis context for testing an analysis without a model.
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rotorkit/analysis.hpp"
#include "rotorkit/kernel/input.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/registry.hpp"
#include "rotorkit/system.hpp"

namespace rk::testing {

struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::size_t column(const std::string& name) const;  // throws when missing
  double number(std::size_t row, const std::string& col) const;
  const std::string& text(std::size_t row, const std::string& col) const;
};

Csv read_csv(const std::filesystem::path& file);

// A dense matrix from a Matrix Market coordinate file (or its text).
Eigen::MatrixXd read_mtx(const std::filesystem::path& file);
Eigen::MatrixXd parse_mtx(const std::string& text);

// A fresh folder under the system's temporary directory ("<prefix>-<random hex>"), removed with
// everything in it when the object goes.
struct TempFolder {
  explicit TempFolder(const std::string& prefix = "rotorkit-test");
  ~TempFolder();
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  // Writes `text` to the file `name` in the folder; returns its path.
  std::filesystem::path write(const std::string& name, const std::string& text) const;
  std::filesystem::path path;
};

// Runs `"program" args` through the shell; stdout and stderr together, and the exit code (-1
// when the program did not exit normally).
struct CommandResult {
  int code = -1;
  std::string output;
};
CommandResult run_command(const std::string& program, const std::string& args);

// Regression against stored reference tables. Each numeric channel (column) of a table is compared
// by the normalised max-norm  max_i |y_i - y_ref,i| / s,  s = max_i |y_ref,i| (at least
// `min_scale`; with min_scale = 0 a channel that is zero in the reference, below 1e-12 of the
// table's largest value, uses that largest value). Text columns must match exactly, except those
// in `free_text`. With `stride` > 0 the reference keeps every stride-th row of the run, its row
// index in a first column "row"; with 0 it keeps all rows (the counts must match).
struct ReferenceOptions {
  double min_scale = 0.0;
  std::size_t stride = 0;
  std::vector<std::string> free_text;
};
struct TableDifference {
  std::string table;    // file name, e.g. "modes.csv"
  double error = 0.0;   // worst normalised max-norm difference over the channels
  std::string channel;  // where
};
struct ReferenceReport {
  bool updated = false;                     // references rewritten (ROTORKIT_UPDATE_REFERENCE set)
  std::vector<TableDifference> tables;      // one per compared table
  std::vector<std::string> text_mismatches; // "table row r column c: 'run' vs 'reference'"
  std::size_t run_tables = 0;               // CSV files the run wrote
};
// Compares the tables `tables` of the run folder `run` (every CSV file of `reference` when empty)
// with those in `reference`; throws rk::Error for a missing table, column or row. When the
// environment variable ROTORKIT_UPDATE_REFERENCE is set it rewrites the references instead (the
// tables given, or every CSV file of the run; numbers with 12 significant digits).
ReferenceReport compare_to_reference(const std::filesystem::path& run, const std::filesystem::path& reference,
                                     const ReferenceOptions& options, const std::vector<std::string>& tables = {});

// A small System for testing an analysis without a model: one scalar node per name (DOF labels
// "<name>.q"), R = M q'' + C q' + K q with constant matrices or matrices of time. Derive from it
// to make the residual or Jacobians something else (a nonlinear or wrong one).
class MockSystem : public System {
 public:
  using Matrices = std::function<void(double t, Eigen::MatrixXd& K, Eigen::MatrixXd& C, Eigen::MatrixXd& M)>;
  MockSystem(std::vector<std::string> names, Eigen::MatrixXd K, Eigen::MatrixXd C, Eigen::MatrixXd M);
  MockSystem(std::vector<std::string> names, Matrices matrices);

  int size() const override { return static_cast<int>(labels_.size()); }
  const std::vector<std::string>& dof_labels() const override { return labels_; }
  void residual(const SystemState& s, Eigen::VectorXd& R) const override;
  void jacobians(const SystemState& s, Eigen::VectorXd& R, SystemJacobians& J) const override;
  Eigen::VectorXd expand(const Eigen::VectorXd& q, bool) const override { return q; }
  const std::vector<NodeInfo>& nodes() const override { return nodes_; }
  int full_index(int node, int) const override { return node; }
  std::vector<std::string> elements_at(int) const override { return elements; }
  int independent_of(int full_dof) const override { return full_dof; }
  std::vector<RotorInfo> rotors() const override { return rotor_info; }
  std::vector<BladeDof> blade_dofs() const override { return blade_info; }

  std::vector<std::string> elements;  // what elements_at says for every DOF
  std::vector<RotorInfo> rotor_info;
  std::vector<BladeDof> blade_info;

 private:
  Matrices matrices_;
  std::vector<NodeInfo> nodes_;
  std::vector<std::string> labels_;
};

// Output kept in memory: tables by name, files by name.
struct MemoryOutput final : OutputSink {
  std::map<std::string, Table> tables;
  std::map<std::string, std::string> files;
  void write_table(const Table& t) override { tables[t.name] = t; }
  void write_file(const std::string& name, const std::string& content) override { files[name] = content; }
};

// An analysis context on a System (which must outlive it): the state starts at zero.
struct MockContext final : AnalysisContext {
  explicit MockContext(const System& s) : sys(s) { st.resize(s.size()); }
  const System& system() const override { return moved ? *moved : sys; }
  SystemState& state() override { return st; }
  OutputSink& output() override { return sink; }
  void progress(const std::string&) override {}
  void set_controls(const Eigen::VectorXd& u) override { moved = system().at_controls(u); }
  const System& sys;
  std::shared_ptr<const System> moved;  // after set_controls
  SystemState st;
  MemoryOutput sink;
};

// A build context without nodes (for analyses): paths as given, instance name "test".
struct NoNodesContext final : BuildContext {
  const NodeInfo& node(const std::string& name) const override;
  std::filesystem::path resolve_path(const std::string& p) const override { return p; }
  const std::string& instance_name() const override { return name; }
  std::string name = "test";
};

// The points of a validation sweep that a test runs: all of them, or only the first when the
// environment sets ROTORKIT_TEST_SHORT (CI's sanitizer pass, ~13x slower: every point runs the
// same code, and the plain pass runs and checks the whole sweep).
std::vector<double> sweep_points(std::initializer_list<double> points);

// An analysis of type `type` from `registry`, with parameter values checked against its declaration.
std::unique_ptr<Analysis> make_analysis(const Registry& registry, const std::string& type, const std::map<std::string, ParamValue>& values);

class Session {
 public:
  Session();  // loads every plugin on the default search path
  ~Session();  // removes the folder of its runs
  Registry registry;
  PluginLoader loader{registry};

  // Write `toml` to a fresh temporary folder as NAME.toml, run it, return the output folder.
  std::filesystem::path run(const std::string& toml, const std::string& name = "model");
  // The path the model file would be written to (for models that name files beside them).
  std::filesystem::path folder() const { return folder_; }

 private:
  std::filesystem::path folder_;
};

}  // namespace rk::testing

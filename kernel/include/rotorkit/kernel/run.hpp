#pragma once
// A run: read the model, load its plugins, assemble it, run its analyses in order on one shared
// state, write results and run.json into the output folder.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rotorkit/kernel/input.hpp"
#include "rotorkit/system.hpp"

namespace rk {

class Registry;
class PluginLoader;
class OutputSink;
struct Table;

// What a run reports to a recorder (the run database, run_db.hpp) as it goes.
struct RunStart {
  std::filesystem::path model_file, output;  // absolute
  std::string title, input_hash, resolved_input;  // resolved_input: `rotorkit export` of the model as read
  struct Plugin {
    std::string name, version, library;
  };
  std::vector<Plugin> plugins;  // those the model's elements, constraints and analyses use
};
// A pipeline's state with its DOF labels and the controls (names and values; none when no
// analysis set them): what the end of an analysis leaves and a restart starts from.
struct RunState {
  std::vector<std::string> dof_labels;
  SystemState state;
  std::vector<std::string> control_names;
  std::optional<Eigen::VectorXd> controls;
  std::string source;  // for messages: "run 12 of the run database 'F'"
};
struct AnalysisRecord {
  std::string name, type;
  double wall_s = 0.0;
  // Headline results: named scalars the kernel reads from the known tables the analysis wrote
  // (modes: frequency and damping; trim: controls, targets and residuals; rotor_harmonics: the
  // rotor loads' mean and harmonics; reactions; vibration) — headline_results().
  std::vector<std::pair<std::string, double>> results;
};
class RunRecorder {
 public:
  virtual ~RunRecorder() = default;
  virtual void started(const RunStart& start) = 0;                            // the model is read and assembled
  virtual void analysis_done(const AnalysisRecord& record, const RunState& end) = 0;  // after each analysis
  virtual void finished(bool ok, const std::string& error, double total_wall_s) = 0;  // the run ended (or threw)
};

// The headline scalars of one result table (empty for a table that is not one of the known ones).
std::vector<std::pair<std::string, double>> headline_results(const Table& table);

struct RunOptions {
  std::filesystem::path output;           // default: <model stem>_out in the current folder
  std::function<void(const std::string&)> progress;  // progress lines (null: none)
  std::string sweep;  // "PARAM=START:STOP:COUNT" or "PARAM=V1,V2,...": sweep without editing the model (replaces its [sweep])
  RunRecorder* recorder = nullptr;  // told of the run's start, each analysis and its end (null: nothing recorded)
  // Start from this state (a saved run's end, by DOF label; its time kept) and its controls
  // instead of rest; throws rk::Error when the model's DOFs or controls are not the saved ones.
  const RunState* restart = nullptr;
  // Also given every table and file the run writes (the Python package keeps them in memory);
  // with `write_folder` false the run writes no output folder at all.
  OutputSink* also = nullptr;
  bool write_folder = true;
  // Only the analyses of these names, in the model's order (empty: all); an unknown name is an input error.
  std::vector<std::string> analyses;
};

// A model as text with parameter values set over what it says (the Python package's Model).
struct ModelSource {
  std::filesystem::path file;  // the model file (messages, run.json, the default output name); for text: its name
  std::string text;
  std::filesystem::path folder;  // relative paths in the model are from here
  std::vector<ParameterOverride> overrides;  // applied in order, before a sweep point's value
  // Reads the file (throws rk::Error when it cannot be read).
  static ModelSource from_file(const std::filesystem::path& file);
};

// Parse a command-line sweep ("rotor.omega=0:12:13", "damper_1.c=10,20,40"); throws rk::Error.
struct SweepInput;
SweepInput parse_sweep_option(const std::string& text);

// Returns the output folder written.
std::filesystem::path run_model(const std::filesystem::path& model_file, const RunOptions& options, Registry& registry,
                                PluginLoader& loader);
// The same for a model source (run_model reads the file into one).
std::filesystem::path run_model(const ModelSource& source, const RunOptions& options, Registry& registry, PluginLoader& loader);
// The model read from a source (its overrides applied, and `extra` after them when given).
ModelInput read_model(const ModelSource& source, Registry& registry, PluginLoader& loader, const ParameterOverride* extra = nullptr);

}  // namespace rk

#pragma once
// Analysis: runs on the assembled system, reads and updates the state shared along the
// pipeline (e.g. static equilibrium, then eigenanalysis about it), writes results to the sink.
#include <string>
#include <variant>
#include <vector>

#include "rotorkit/system.hpp"

namespace rk {

// A CSV table with a header row. Doubles are written with full precision.
struct Table {
  using Cell = std::variant<double, long, std::string>;
  std::string name;                  // file name without ".csv"
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;

  void add(std::vector<Cell> row) { rows.push_back(std::move(row)); }
};

class OutputSink {
 public:
  virtual ~OutputSink();
  virtual void write_table(const Table& table) = 0;
  // Any other file (SVG plots, text reports), by name relative to the output folder.
  virtual void write_file(const std::string& name, const std::string& content) = 0;
};

class AnalysisContext {
 public:
  virtual ~AnalysisContext();
  virtual const System& system() const = 0;
  virtual SystemState& state() = 0;  // shared along the pipeline
  virtual OutputSink& output() = 0;
  // One progress line (iterations, sweep steps); shown unless the run is quiet.
  virtual void progress(const std::string& line) = 0;
  // Moves the model's controls to u (System::controls() order) for this analysis and the ones
  // after it: system() becomes system().at_controls(u), with the same DOFs, so state() carries
  // over. Trim leaves the controls it found this way.
  virtual void set_controls(const Eigen::VectorXd& u) {
    (void)u;
    throw Error("this run cannot change the model's controls");
  }
};

class Analysis {
 public:
  virtual ~Analysis();
  virtual void run(AnalysisContext& ctx) = 0;
};

}  // namespace rk

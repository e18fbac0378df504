#pragma once
// Parameter sweeps: the pipeline's tables of each point go to point_NNN/, and the modes of all
// points are tracked across the sweep by eigenvector correlation (MAC), not by sort order, into
// sweep_modes.csv with fan and damping plots.
#include <complex>
#include <map>
#include <string>
#include <vector>

#include "rotorkit/analysis.hpp"
#include "rotorkit/kernel/input.hpp"

namespace rk {

class AssembledModel;

// Writes into a subfolder of another sink and keeps the tables it passes on.
class PrefixSink final : public OutputSink {
 public:
  PrefixSink(OutputSink& out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}
  void write_table(const Table& table) override;
  void write_file(const std::string& name, const std::string& content) override { out_.write_file(prefix_ + name, content); }
  const Table* table(const std::string& name) const;

 private:
  OutputSink& out_;
  std::string prefix_;
  std::map<std::string, Table> tables_;
};

class SweepCollector {
 public:
  explicit SweepCollector(SweepInput sweep) : sweep_(std::move(sweep)) {}
  // The modes a point's pipeline wrote (modes and mode_shapes tables), if any.
  void add(double value, const PrefixSink& point, const AssembledModel& model);
  // sweep_modes.csv, fan_plot.svg (+ fan_plot_per_rev.svg for rotor speed sweeps), damping_plot.svg,
  // root_locus.svg.
  void write(OutputSink& out) const;

  struct Mode {
    double param = 0.0;
    int track = 0;
    std::string label;
    double sigma = 0.0, omega = 0.0, freq = 0.0, zeta = 0.0;
  };
  const std::vector<Mode>& modes() const { return modes_; }
  // A trim's results at one point: its trim.csv quantities ("control collective", "main power", ...).
  struct TrimPoint {
    double param = 0.0;
    std::vector<std::pair<std::string, double>> values;
  };
  const std::vector<TrimPoint>& trims() const { return trims_; }

 private:
  using Shape = std::map<std::string, std::complex<double>>;
  SweepInput sweep_;
  std::vector<Mode> modes_;
  std::vector<TrimPoint> trims_;
  std::map<std::string, std::string> control_units_;  // "control collective" -> "rad"
  void write_trims(OutputSink& out) const;
  std::map<int, Shape> last_shape_;  // per track, its shape at the last point it appeared
  int tracks_ = 0;
  int blade_count_ = 0;
};

// Modal assurance criterion of two complex shapes over their common DOFs.
double modal_assurance(const std::map<std::string, std::complex<double>>& a, const std::map<std::string, std::complex<double>>& b);

}  // namespace rk

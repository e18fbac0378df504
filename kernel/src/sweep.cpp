#include "rotorkit/kernel/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include <fmt/format.h>

#include "rotorkit/error.hpp"
#include "rotorkit/kernel/model.hpp"
#include "rotorkit/plot.hpp"

namespace rk {

void PrefixSink::write_table(const Table& table) {
  Table t = table;
  tables_[table.name] = table;
  t.name = prefix_ + table.name;
  out_.write_table(t);
}

const Table* PrefixSink::table(const std::string& name) const {
  auto it = tables_.find(name);
  return it == tables_.end() ? nullptr : &it->second;
}

double modal_assurance(const std::map<std::string, std::complex<double>>& a, const std::map<std::string, std::complex<double>>& b) {
  std::complex<double> ab = 0.0;
  double aa = 0.0, bb = 0.0;
  for (const auto& [k, x] : a) {
    aa += std::norm(x);
    if (auto it = b.find(k); it != b.end()) ab += std::conj(x) * it->second;
  }
  for (const auto& [k, y] : b) bb += std::norm(y);
  return aa > 0 && bb > 0 ? std::norm(ab) / (aa * bb) : 0.0;
}

namespace {

double number(const Table::Cell& c) {
  if (auto d = std::get_if<double>(&c)) return *d;
  if (auto i = std::get_if<long>(&c)) return static_cast<double>(*i);
  return std::stod(std::get<std::string>(c));
}

std::string text(const Table::Cell& c) {
  if (auto s = std::get_if<std::string>(&c)) return *s;
  return fmt::format("{}", number(c));
}

std::size_t column(const Table& t, const std::string& name) {
  for (std::size_t i = 0; i < t.columns.size(); ++i)
    if (t.columns[i] == name) return i;
  throw Error(fmt::format("internal: table {} has no column {}", t.name, name), ExitCode::internal_error);
}

}  // namespace

void SweepCollector::add(double value, const PrefixSink& point, const AssembledModel& model) {
  for (const auto& r : model.rotors())
    if (r.name == sweep_.per_rev_rotor) blade_count_ = r.blade_count;
  if (const Table* trim = point.table("trim")) {
    TrimPoint tp{value, {}};
    const auto cq = column(*trim, "quantity"), cv = column(*trim, "value");
    for (const auto& row : trim->rows) tp.values.emplace_back(text(row[cq]), number(row[cv]));
    trims_.push_back(std::move(tp));
    for (const auto& c : model.controls()) control_units_["control " + c.name] = c.unit;
  }
  const Table* modes = point.table("modes");
  if (!modes) return;
  const Table* shapes = point.table("mode_shapes");
  std::map<long, Shape> shape_of;
  if (shapes) {
    const auto cm = column(*shapes, "mode"), cn = column(*shapes, "node"), cd = column(*shapes, "dof"), cr = column(*shapes, "real"),
               ci = column(*shapes, "imag");
    for (const auto& row : shapes->rows)
      shape_of[static_cast<long>(number(row[cm]))][text(row[cn]) + "." + text(row[cd])] = {number(row[cr]), number(row[ci])};
  }
  struct Current {
    Mode mode;
    long index;
  };
  std::vector<Current> current;
  const auto cm = column(*modes, "mode"), cl = column(*modes, "label"), cs = column(*modes, "sigma_per_s"),
             cw = column(*modes, "omega_rad_per_s"), cf = column(*modes, "freq_hz"), cz = column(*modes, "damping_ratio");
  for (const auto& row : modes->rows)
    current.push_back({{value, 0, text(row[cl]), number(row[cs]), number(row[cw]), number(row[cf]), number(row[cz])},
                       static_cast<long>(number(row[cm]))});
  // Pair the current modes with the tracks seen before, best correlation first; a mode that
  // correlates with no free track (MAC < 0.5) starts a new track.
  struct Pair {
    double mac;
    int track;
    std::size_t mode;
  };
  std::vector<Pair> pairs;
  for (const auto& [track, shape] : last_shape_)
    for (std::size_t m = 0; m < current.size(); ++m) pairs.push_back({modal_assurance(shape, shape_of[current[m].index]), track, m});
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.mac > b.mac; });
  std::set<int> used_tracks;
  std::vector<int> track_of(current.size(), 0);
  for (const auto& p : pairs) {
    if (p.mac < 0.5) break;
    if (used_tracks.count(p.track) || track_of[p.mode]) continue;
    used_tracks.insert(p.track);
    track_of[p.mode] = p.track;
  }
  for (std::size_t m = 0; m < current.size(); ++m) {
    if (!track_of[m]) track_of[m] = ++tracks_;
    current[m].mode.track = track_of[m];
    last_shape_[track_of[m]] = shape_of[current[m].index];
    modes_.push_back(current[m].mode);
  }
}

// sweep_trim.csv: one row per point, a column per trim quantity (the points' trim.csv), and the
// trimmed controls and each rotor's power against the swept parameter.
void SweepCollector::write_trims(OutputSink& out) const {
  if (trims_.empty()) return;
  std::vector<std::string> names;
  for (const auto& tp : trims_)
    for (const auto& [name, v] : tp.values)
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  Table t{"sweep_trim", {"param"}, {}};
  t.columns.insert(t.columns.end(), names.begin(), names.end());
  std::map<std::string, PlotSeries> controls, power;
  for (const auto& tp : trims_) {
    std::vector<Table::Cell> row{tp.param};
    for (const auto& name : names) {
      const auto it = std::find_if(tp.values.begin(), tp.values.end(), [&](const auto& nv) { return nv.first == name; });
      const double v = it == tp.values.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
      row.push_back(v);
      if (it == tp.values.end()) continue;
      if (name.rfind("control ", 0) == 0) {
        const auto u = control_units_.find(name);
        const bool angle = u != control_units_.end() && u->second == "rad";
        PlotSeries& s = controls[name];
        s.name = name.substr(8) + (angle ? " (deg)" : u != control_units_.end() && !u->second.empty() ? " (" + u->second + ")" : "");
        s.x.push_back(tp.param), s.y.push_back(angle ? v * 180 / std::numbers::pi : v);
      } else if (name.size() > 6 && name.compare(name.size() - 6, 6, " power") == 0) {
        PlotSeries& s = power[name];
        s.name = name;
        s.x.push_back(tp.param), s.y.push_back(v / 1e3);
      }
    }
    t.add(row);
  }
  out.write_table(t);
  auto plot = [&](const std::map<std::string, PlotSeries>& series, const std::string& title, const std::string& ylabel) {
    Plot p{title, sweep_.parameter, ylabel, {}};
    for (const auto& [name, s] : series) {
      PlotSeries c = s;
      c.markers = true;
      p.series.push_back(c);
    }
    return p.svg();
  };
  if (!controls.empty()) out.write_file("sweep_trim_controls.svg", plot(controls, "Trimmed controls", "control (deg for angles)"));
  if (!power.empty()) out.write_file("sweep_trim_power.svg", plot(power, "Power", "power (kW)"));
}

void SweepCollector::write(OutputSink& out) const {
  write_trims(out);
  Table t{"sweep_modes", {"param", "mode", "label", "sigma_per_s", "omega_rad_per_s", "freq_hz", "damping_ratio"}, {}};
  std::vector<Mode> sorted = modes_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Mode& a, const Mode& b) { return a.param < b.param || (a.param == b.param && a.track < b.track); });
  for (const auto& m : sorted) t.add({m.param, static_cast<long>(m.track), m.label, m.sigma, m.omega, m.freq, m.zeta});
  out.write_table(t);
  if (modes_.empty()) return;

  // One series per track; the lowest-frequency tracks (by their first appearance) in the plots.
  // A track's legend is the label it holds at most points (the first of equals): a mode's
  // dominant DOF may change along a sweep, and the first point's is not the most telling.
  std::map<int, std::map<std::string, int>> label_count;
  std::map<int, std::vector<std::string>> label_order;
  for (const auto& m : modes_)
    if (label_count[m.track][m.label]++ == 0) label_order[m.track].push_back(m.label);
  auto legend = [&](int track) {
    std::string best;
    int most = 0;
    for (const auto& l : label_order[track])
      if (label_count[track][l] > most) most = label_count[track][l], best = l;
    return best;
  };
  std::map<int, PlotSeries> fan, per_rev, damping, locus;
  for (const auto& m : modes_) {
    auto name = [&](std::map<int, PlotSeries>& s) -> PlotSeries& {
      auto& series = s[m.track];
      if (series.name.empty()) series.name = fmt::format("mode {} ({})", m.track, legend(m.track));
      return series;
    };
    name(fan).x.push_back(m.param), fan[m.track].y.push_back(m.freq);
    name(damping).x.push_back(m.param), damping[m.track].y.push_back(m.zeta);
    name(locus).x.push_back(m.sigma), locus[m.track].y.push_back(m.omega);
    if (!sweep_.per_rev_rotor.empty() && m.param > 0) name(per_rev).x.push_back(m.param), per_rev[m.track].y.push_back(m.omega / m.param);
  }
  std::vector<std::pair<double, int>> order;
  for (const auto& [track, s] : fan) order.push_back({s.y.front(), track});
  std::sort(order.begin(), order.end());
  if (order.size() > 10) order.resize(10);
  auto plot = [&](const std::map<int, PlotSeries>& series, const std::string& title, const std::string& ylabel) {
    Plot p{title, sweep_.parameter + (sweep_.per_rev_rotor.empty() ? "" : " (rad/s)"), ylabel, {}};
    for (const auto& [f, track] : order)
      if (auto it = series.find(track); it != series.end()) {
        PlotSeries s = it->second;
        s.markers = s.x.size() == 1;
        p.series.push_back(s);
      }
    return p;
  };
  Plot fan_plot = plot(fan, "Fan plot", "frequency (Hz)");
  Plot per_rev_plot = plot(per_rev, "Fan plot (per rev)", "frequency / rotor speed (per rev)");
  if (!sweep_.per_rev_rotor.empty()) {
    const double x0 = sweep_.values.front(), x1 = sweep_.values.back();
    for (int n = 1; n <= std::max(4, blade_count_); ++n) {
      fan_plot.series.push_back({fmt::format("{}P", n), {x0, x1}, {n * x0 / (2 * std::numbers::pi), n * x1 / (2 * std::numbers::pi)}, false, true});
      per_rev_plot.series.push_back({fmt::format("{}P", n), {std::max(x0, 1e-9), x1}, {double(n), double(n)}, false, true});
    }
    out.write_file("fan_plot_per_rev.svg", per_rev_plot.svg());
  }
  out.write_file("fan_plot.svg", fan_plot.svg());
  out.write_file("damping_plot.svg", plot(damping, "Damping", "damping ratio").svg());
  // Root locus: each track's eigenvalue path in the complex plane as the parameter changes.
  Plot root_locus = plot(locus, "Root locus (" + sweep_.parameter + ")", "omega (rad/s)");
  root_locus.xlabel = "sigma (1/s)";
  for (auto& s : root_locus.series) s.markers = true;
  out.write_file("root_locus.svg", root_locus.svg());
}

}  // namespace rk

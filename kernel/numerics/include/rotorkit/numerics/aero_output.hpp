#pragma once
// The coupled aerodynamics (System::aero_loads) as the tables and plots rotorcraft engineers read.
// static writes them at its equilibrium, transient at every output step, periodic over the
// converged period (plugins/solvers/static, plugins/solvers/transient).
//
// acp_loads.csv, one row per ACP and output time:
//   time (s), supercomponent, component, blade (1-based; 0: not a rotor blade), segment (1-based),
//   r (m, span position of the ACP), r_over_R (rotors; 0 otherwise), chord (m), psi_deg (the
//   blade's azimuth, 0 over the tail, in the rotation direction), ut, up, ur (m/s, aero_model.hpp:
//   up > 0 is air moving up through the section), inflow_ratio (induced, down through the disk,
//   / Omega R), theta_deg (pitch incl. elastic), alpha_deg (theta + atan2(up, ut)), mach, cl, cd,
//   cm (the airloads model's), lift, drag (N/m), moment (N m/m, quarter chord, nose up),
//   normal_force (N/m, along the section's up axis), fx, fy, fz (N/m) and mx, my, mz (N m/m):
//   the load per span at the elastic axis in the component axes (a blade: x outboard, z up along
//   the shaft, y = z x x).
// rotor_loads.csv, one row per rotor and output time (RotorAeroLoads; Johnson's signs):
//   time, rotor, psi_deg (blade 1's azimuth), thrust, h_force, y_force (N), roll, pitch, torque
//   (N m), power (W), ct, cq, cp, ct_sigma, figure_of_merit, solidity, mu, mu_z, lambda_i,
//   fx_shaft .. mz_shaft (shaft axes: x aft, z along the shaft), fx_global .. mz_global (global
//   axes), inflow_ct, inflow_cl, inflow_cm (the coefficients driving the inflow model) and
//   inflow_state_1 .. K (the inflow model's states, or for a model without states the three
//   coefficients it is evaluated with; empty for rotors with fewer).
// rotor_harmonics.csv (periodic), per rotor, quantity and harmonic n = 0 .. 2 N per rev (N
//   blades): cosine, sine, amplitude, phase_deg of x(psi) = a0 + sum a_n cos n psi + b_n sin n psi
//   = sum A_n cos(n psi + phi_n), psi = Omega t, over the converged period (rotorkit/numerics/harmonics.hpp).
//   For identical blades the fixed-frame loads carry only the harmonics n = kN (4P, 8P for four
//   blades); the other rows measure the rotor's dissimilarity (or the period's lack of convergence).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "rotorkit/aero_model.hpp"
#include "rotorkit/analysis.hpp"
#include "rotorkit/numerics/harmonics.hpp"
#include "rotorkit/inflow.hpp"
#include "rotorkit/plot.hpp"

namespace rk {

// What the plots and harmonics need of one evaluation.
struct AeroRecord {
  struct Acp {
    int supercomponent = 0, component = 0, segment = 0;
    double psi = 0.0, alpha = 0.0, normal_force = 0.0;
  };
  double time = 0.0;
  std::vector<Acp> acps;
  std::vector<RotorAeroLoads> rotors;
};

class AeroOutput {
 public:
  // Inactive (nothing recorded) when the model has no supercomponent with an airloads model.
  explicit AeroOutput(const System& sys) {
    const AeroModel* m = sys.aero_model();
    if (!m) return;
    for (const auto& sc : m->supercomponents)
      if (sc.airloads_model) model_ = m;
    if (!model_) return;
    acp_.columns = {"time",    "supercomponent", "component",    "blade",     "segment",   "r",  "r_over_R", "chord", "psi_deg", "ut",
                    "up",      "ur",             "inflow_ratio", "theta_deg", "alpha_deg", "mach", "cl",     "cd",    "cm",      "lift",
                    "drag",    "moment",         "normal_force", "fx",        "fy",        "fz", "mx",       "my",    "mz"};
    rotor_.columns = {"time",      "rotor",     "psi_deg",   "thrust",    "h_force",   "y_force",   "roll",      "pitch",     "torque",
                      "power",     "ct",        "cq",        "cp",        "ct_sigma",  "figure_of_merit", "solidity", "mu", "mu_z",
                      "lambda_i",  "fx_shaft",  "fy_shaft",  "fz_shaft",  "mx_shaft",  "my_shaft",  "mz_shaft",  "fx_global", "fy_global",
                      "fz_global", "mx_global", "my_global", "mz_global", "inflow_ct", "inflow_cl", "inflow_cm"};
    for (const auto& sc : m->supercomponents)
      if (sc.airloads_model && sc.inflow_model) states_ = std::max(states_, sc.inflow_model->state_count() > 0 ? sc.inflow_model->state_count() : 3);
    for (int i = 1; i <= states_; ++i) rotor_.columns.push_back(fmt::format("inflow_state_{}", i));
  }

  bool active() const { return model_ != nullptr; }
  const AeroModel& model() const { return *model_; }
  const std::vector<AeroRecord>& records() const { return records_; }
  const Table& acp_table() const { return acp_; }
  const Table& rotor_table() const { return rotor_; }

  // The aerodynamics at state s: one row per ACP and per rotor.
  void record(const System& sys, const SystemState& s) {
    if (!model_) return;
    AeroLoads loads;
    sys.aero_loads(s, loads);
    add(loads, s.time);
  }
  void add(const AeroLoads& loads, double time) {
    constexpr double deg = 180.0 / std::numbers::pi;
    AeroRecord rec;
    rec.time = time;
    for (const auto& a : loads.acps) {
      const Supercomponent& sc = model_->supercomponents.at(static_cast<std::size_t>(a.supercomponent));
      const AeroComponent& comp = sc.components.at(static_cast<std::size_t>(a.component));
      const Aerosegment& seg = comp.segments.at(static_cast<std::size_t>(a.segment));
      const bool rotor = sc.kind == AeroKind::rotor;
      const Eigen::Vector3d f = comp.axes.transpose() * a.force, m = comp.axes.transpose() * a.moment;
      const SectionInput& in = a.kinematics.input;
      acp_.add({time, sc.name, comp.name, static_cast<long>(rotor ? comp.blade + 1 : 0), static_cast<long>(a.segment + 1), seg.acp.r,
                rotor && sc.radius > 0 ? seg.acp.r / sc.radius : 0.0, seg.acp.chord, a.psi * deg, in.ut, in.up, in.ur, a.inflow_ratio,
                in.theta * deg, a.kinematics.alpha * deg, in.mach, a.out.cl, a.out.cd, a.out.cm, a.out.lift, a.out.drag, a.out.moment,
                a.normal_force, f.x(), f.y(), f.z(), m.x(), m.y(), m.z()});
      rec.acps.push_back({a.supercomponent, a.component, a.segment, a.psi, a.kinematics.alpha, a.normal_force});
    }
    for (const auto& r : loads.rotors) {
      std::vector<Table::Cell> row{time, r.name, blade1_psi(rec, r.supercomponent) * deg, r.thrust, r.h_force, r.y_force, r.roll, r.pitch,
                                   r.torque, r.power, r.ct, r.cq, r.cp, r.ct_sigma, r.figure_of_merit(), r.solidity, r.mu, r.mu_z,
                                   r.lambda_i};
      for (const auto* v : {&r.force_shaft, &r.moment_shaft, &r.force_global, &r.moment_global})
        for (int k = 0; k < 3; ++k) row.push_back((*v)[k]);
      row.push_back(r.inflow_ct), row.push_back(r.inflow_cl), row.push_back(r.inflow_cm);
      for (int i = 0; i < states_; ++i)
        row.push_back(i < static_cast<int>(r.inflow_states.size()) ? Table::Cell(r.inflow_states[static_cast<std::size_t>(i)])
                                                                   : Table::Cell(std::string()));
      rotor_.add(std::move(row));
      rec.rotors.push_back(r);
    }
    records_.push_back(std::move(rec));
  }

  // Forget what was recorded (periodic: a new period begins).
  void clear() { acp_.rows.clear(), rotor_.rows.clear(), records_.clear(); }

  void write_tables(OutputSink& out) const {
    if (!model_) return;
    out.write_table(acp_);
    if (!rotor_.rows.empty()) out.write_table(rotor_);
  }

  // rotor_harmonics: from the records of one period of length `period` (the last record, which
  // repeats the first azimuth, is left out). A rotor whose revolution does not divide the period
  // is left out, with a sentence in `notes`; so are harmonics the samples do not resolve.
  Table harmonics(double period, std::vector<std::string>* notes = nullptr) const {
    Table tab{"rotor_harmonics", {"rotor", "quantity", "harmonic", "cosine", "sine", "amplitude", "phase_deg"}, {}};
    if (!model_ || records_.size() < 3) return tab;
    const std::size_t N = records_.size() - 1;
    std::vector<double> t(N);
    for (std::size_t j = 0; j < N; ++j) t[j] = records_[j].time;
    static const char* names[] = {"thrust", "h_force", "y_force", "roll", "pitch", "torque", "power", "ct",
                                  "fx_global", "fy_global", "fz_global", "mx_global", "my_global", "mz_global"};
    for (std::size_t k = 0; k < records_.front().rotors.size(); ++k) {
      const RotorAeroLoads& r0 = records_.front().rotors[k];
      const Supercomponent& sc = model_->supercomponents.at(static_cast<std::size_t>(r0.supercomponent));
      const double w = std::abs(r0.omega), revs = period * w / (2 * std::numbers::pi);
      if (std::abs(revs - std::round(revs)) > 1e-9 * std::max(1.0, revs) || std::round(revs) < 1) {
        if (notes) notes->push_back(fmt::format("rotor '{}': the period ({} s) is not a whole number of its revolutions ({:.6g}); no harmonics per rev", r0.name, period, revs));
        continue;
      }
      const long per_period = std::lround(revs), top = 2L * std::max(sc.blades, 1);
      const long resolved = highest_harmonic(N) / per_period;
      if (resolved < top && notes)
        notes->push_back(fmt::format("rotor '{}': {} steps per period resolve harmonics up to {} per rev, not 2N = {}", r0.name, N, resolved, top));
      for (std::size_t q = 0; q < std::size(names); ++q) {
        std::vector<double> x(N);
        for (std::size_t j = 0; j < N; ++j) x[j] = quantity(records_[j].rotors.at(k), q);
        for (long n = 0; n <= std::min(top, resolved); ++n) {
          const Harmonic h = harmonic(t, x, N, n, w);
          tab.add({r0.name, std::string(names[q]), n, h.cosine, h.sine, h.amplitude(), h.phase_deg()});
        }
      }
    }
    return tab;
  }

  // SVG plots of each rotor's loading, named "<prefix>_<rotor>_<plot>.svg": with several records
  // (a period) blade 1's normal force per span against azimuth at a few ACPs, the spanwise
  // loading at psi = 0, 90, 180 and 270 deg, and disk maps of alpha and of the normal force over
  // (r, psi) swept by blade 1; with one record (an equilibrium) the spanwise loading of every
  // blade and the disk maps of the blades at their azimuths.
  void write_plots(OutputSink& out, const std::string& prefix) const {
    if (!model_ || records_.empty()) return;
    constexpr double deg = 180.0 / std::numbers::pi;
    for (std::size_t s = 0; s < model_->supercomponents.size(); ++s) {
      const Supercomponent& sc = model_->supercomponents[s];
      if (sc.kind != AeroKind::rotor || !sc.airloads_model) continue;
      int c1 = -1;
      for (std::size_t c = 0; c < sc.components.size(); ++c)
        if (sc.components[c].blade == 0 && c1 < 0) c1 = static_cast<int>(c);
      if (c1 < 0 || sc.components[static_cast<std::size_t>(c1)].segments.empty()) continue;
      const auto& segs = sc.components[static_cast<std::size_t>(c1)].segments;
      const std::string name = fmt::format("{}_{}_", prefix, sc.name);
      const bool period = records_.size() > 1;
      auto acps_of = [&](const AeroRecord& rec, int component) {
        std::vector<const AeroRecord::Acp*> v;
        for (const auto& a : rec.acps)
          if (a.supercomponent == static_cast<int>(s) && a.component == component) v.push_back(&a);
        std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->segment < b->segment; });
        return v;
      };
      auto spanwise = [&](const AeroRecord& rec, int component, const std::string& label) {
        PlotSeries series{label, {}, {}};
        for (const auto* a : acps_of(rec, component))
          series.x.push_back(sc.components[static_cast<std::size_t>(component)].segments[static_cast<std::size_t>(a->segment)].acp.r),
              series.y.push_back(a->normal_force);
        return series;
      };
      Plot span{fmt::format("{}: spanwise loading", sc.name), "r (m)", "normal force per span (N/m)", {}};
      DiskMap alpha{fmt::format("{}: angle of attack", sc.name), "alpha (deg)", {}, sc.direction};
      DiskMap normal{fmt::format("{}: normal force per span", sc.name), "normal force (N/m)", {}, sc.direction};
      auto cells = [&](const AeroRecord& rec, int component, double width) {
        for (const auto* a : acps_of(rec, component)) {
          const auto& seg = sc.components[static_cast<std::size_t>(component)].segments[static_cast<std::size_t>(a->segment)];
          alpha.cells.push_back({seg.r_start, seg.r_end, a->psi - width / 2, a->psi + width / 2, a->alpha * deg});
          normal.cells.push_back({seg.r_start, seg.r_end, a->psi - width / 2, a->psi + width / 2, a->normal_force});
        }
      };
      if (period) {
        // Blade 1 against azimuth at the ACPs nearest r/R = 0.25, 0.5, 0.75, 0.95.
        Plot az{fmt::format("{}: blade 1 normal force per span", sc.name), "azimuth psi (deg)", "normal force per span (N/m)", {}};
        std::vector<int> picked;
        for (double target : {0.25, 0.5, 0.75, 0.95}) {
          int best = 0;
          for (std::size_t g = 0; g < segs.size(); ++g)
            if (std::abs(segs[g].acp.r / sc.radius - target) < std::abs(segs[static_cast<std::size_t>(best)].acp.r / sc.radius - target))
              best = static_cast<int>(g);
          if (std::find(picked.begin(), picked.end(), best) == picked.end()) picked.push_back(best);
        }
        for (int g : picked) {
          // The period's samples (its end repeats its start) by azimuth, closed at 360 deg.
          std::vector<std::pair<double, double>> pts;
          for (std::size_t j = 0; j + 1 < records_.size(); ++j)
            for (const auto* a : acps_of(records_[j], c1))
              if (a->segment == segs[static_cast<std::size_t>(g)].index) pts.emplace_back(a->psi * deg, a->normal_force);
          std::sort(pts.begin(), pts.end());
          if (!pts.empty()) pts.emplace_back(pts.front().first + 360.0, pts.front().second);
          PlotSeries series{fmt::format("r/R = {:.3g}", segs[static_cast<std::size_t>(g)].acp.r / sc.radius), {}, {}};
          for (const auto& [x, y] : pts) series.x.push_back(x), series.y.push_back(y);
          az.series.push_back(std::move(series));
        }
        out.write_file(name + "normal_force_azimuth.svg", az.svg());
        // Spanwise at the records nearest psi = 0, 90, 180, 270 deg; disk maps swept by blade 1.
        std::vector<std::size_t> at;
        for (double target : {0.0, 90.0, 180.0, 270.0}) {
          std::size_t best = 0;
          double gap = 1e300;
          for (std::size_t j = 0; j < records_.size(); ++j) {
            const auto v = acps_of(records_[j], c1);
            if (v.empty()) continue;
            const double d = std::abs(std::remainder(v.front()->psi * deg - target, 360.0));
            if (d < gap) gap = d, best = j;
          }
          if (std::find(at.begin(), at.end(), best) == at.end()) at.push_back(best);
        }
        for (std::size_t j : at) {
          const auto v = acps_of(records_[j], c1);
          if (!v.empty()) span.series.push_back(spanwise(records_[j], c1, fmt::format("psi = {:.0f} deg", v.front()->psi * deg)));
        }
        const double width = std::abs(sc.omega) * std::abs(records_[1].time - records_[0].time);
        for (std::size_t j = 0; j + 1 < records_.size(); ++j) cells(records_[j], c1, width);
      } else {
        for (std::size_t c = 0; c < sc.components.size(); ++c) {
          const auto v = acps_of(records_.front(), static_cast<int>(c));
          if (v.empty()) continue;
          span.series.push_back(spanwise(records_.front(), static_cast<int>(c),
                                         fmt::format("blade {} (psi = {:.0f} deg)", sc.components[c].blade + 1, v.front()->psi * deg)));
          cells(records_.front(), static_cast<int>(c), 2 * std::numbers::pi / std::max(sc.blades, 1));
        }
      }
      out.write_file(name + "spanwise_loading.svg", span.svg());
      out.write_file(name + "disk_alpha.svg", alpha.svg());
      out.write_file(name + "disk_normal_force.svg", normal.svg());
    }
  }

 private:
  // Blade 1's azimuth: that of the first ACP of the supercomponent's blade 0.
  double blade1_psi(const AeroRecord& rec, int supercomponent) const {
    const Supercomponent& sc = model_->supercomponents.at(static_cast<std::size_t>(supercomponent));
    for (const auto& a : rec.acps)
      if (a.supercomponent == supercomponent && sc.components.at(static_cast<std::size_t>(a.component)).blade == 0) return a.psi;
    return 0.0;
  }
  static double quantity(const RotorAeroLoads& r, std::size_t q) {
    switch (q) {
      case 0: return r.thrust;
      case 1: return r.h_force;
      case 2: return r.y_force;
      case 3: return r.roll;
      case 4: return r.pitch;
      case 5: return r.torque;
      case 6: return r.power;
      case 7: return r.ct;
      default: return q < 11 ? r.force_global[static_cast<Eigen::Index>(q - 8)] : r.moment_global[static_cast<Eigen::Index>(q - 11)];
    }
  }

  const AeroModel* model_ = nullptr;
  int states_ = 0;
  Table acp_{"acp_loads", {}, {}}, rotor_{"rotor_loads", {}, {}};
  std::vector<AeroRecord> records_;
};

}  // namespace rk

// Free-vortex wake (free_wake_solver.hpp): the free_wake_hover analysis (steady hover wake at a
// given CT, plotted beside Landgrebe's prescribed wake), the free_wake_forward analysis (periodic
// wake in steady forward flight, against momentum theory) and the free_wake inflow model (the
// induced velocity at blade points from the relaxed wake, for trim and airloads).
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <tuple>

#include <fmt/format.h>

#include <rotorkit/analysis.hpp>
#include <rotorkit/inflow.hpp>
#include <rotorkit/plot.hpp>
#include <rotorkit/plugin.hpp>
#include <rotorkit/vtk.hpp>

#include "free_wake_solver.hpp"

namespace {

constexpr double deg = 180.0 / std::numbers::pi;

// The vortex core law (shared by the analyses and the inflow model).
rk::ParamSpec core_model_param() {
  return rk::text("core_model", "vortex core law of every filament: vatistas (n = 2) or scully (Vatistas n = 1)")
      .one_of({"vatistas", "scully"})
      .def(std::string("vatistas"));
}

rk::biot_savart::CoreLaw core_law(const rk::Params& p) {
  return p.text("core_model") == "scully" ? rk::biot_savart::CoreLaw::scully : rk::biot_savart::CoreLaw::vatistas;
}

// Parameters shared by the analyses and the inflow model.
rk::ParamList wake_params(double free_turns, double far_turns, long steps) {
  return {
      rk::integer("blades", "1", "number of blades").min(1).max(12).def(2L),
      rk::real("root_cutout", "1", "blade root radius over R (start of the bound vortex and the root vortex)").min(0.0).below(0.9).def(0.15),
      rk::real("free_turns", "1", "length of the free tip vortex in revolutions").min(0.5).max(10.0).def(free_turns),
      rk::real("far_turns", "1", "rigid far-wake continuation in revolutions").min(0.0).max(100.0).def(far_turns),
      rk::integer("steps_per_rev", "1", "markers per revolution of the tip vortex (and azimuth steps in forward flight); a multiple of blades").min(8).max(180).def(steps),
      rk::real("core_radius", "1", "initial core radius over R").positive().def(0.05),
      core_model_param(),
      rk::real("core_growth", "1", "effective viscosity delta nu / (Omega R^2) of the Squire core growth").non_negative().def(2e-5),
      rk::real("solidity", "1", "rotor solidity (Landgrebe starting geometry and reference)").positive().def(0.1),
      rk::real("twist_deg", "deg", "linear blade twist (Landgrebe starting geometry and reference)").min(-30.0).max(10.0).def(0.0),
      rk::real("tolerance", "1", "rms residual per marker (over R) at which Newton stops").positive().def(1e-10),
      rk::integer("max_iterations", "1", "Newton iterations at most").min(1).max(100).def(40L),
      rk::integer("threads", "1", "threads for the Biot-Savart sums and Jacobian columns (0: all hardware threads)").min(0).max(256).def(0L),
  };
}

// Bound circulation distribution (free_wake_solver.hpp): shared by the analyses and the inflow model.
rk::ParamList loading_params(bool harmonics) {
  rk::ParamList p{
      rk::text("loading", "spanwise bound circulation: uniform (tip and root vortex only), linear (Gamma proportional to r, ideal twist) or table").one_of({"uniform", "linear", "table"}).def(std::string("uniform")),
      rk::integer("panels", "1", "equal spanwise panels of the bound circulation (linear and table; trailers leave the panel edges inboard of the peak)").min(1).max(40).def(6L),
      rk::matrix("circulation_table", "1, 1", "rows [r/R, Gamma/Gamma_ref] with r/R strictly increasing in [0, 1] (loading = table; linear interpolation, end values held outside)").def(rk::RealMatrix{}),
      rk::real("inboard_free_deg", "deg", "wake age over which the inboard trailers are free (then continued rigidly); 0: prescribed").min(0.0).max(720.0).def(90.0),
  };
  if (harmonics) {
    p.push_back(rk::real("gamma_1c", "1", "first-harmonic cosine amplitude of the bound circulation, Gamma (1 + g1c cos psi + g1s sin psi)").min(-0.95).max(0.95).def(0.0));
    p.push_back(rk::real("gamma_1s", "1", "first-harmonic sine amplitude of the bound circulation (shed vortices follow)").min(-0.95).max(0.95).def(0.0));
    p.push_back(rk::real("continuation_step", "1", "largest advance-ratio step of the continuation from hover used when Newton from the skewed helix fails").positive().max(0.5).def(0.05));
  }
  return p;
}

void read_loading(const rk::Params& p, rk::free_wake::Settings& s, bool harmonics) {
  const auto& l = p.text("loading");
  s.loading = l == "linear" ? rk::free_wake::Loading::linear : l == "table" ? rk::free_wake::Loading::table : rk::free_wake::Loading::uniform;
  s.panels = static_cast<int>(p.integer("panels"));
  s.inboard_free_deg = p.real("inboard_free_deg");
  s.table_r.clear(), s.table_gamma.clear();
  for (const auto& row : p.matrix("circulation_table")) {
    if (row.size() != 2) throw rk::Error("each circulation_table row must be [r/R, Gamma/Gamma_ref]");
    s.table_r.push_back(row[0]), s.table_gamma.push_back(row[1]);
  }
  if (s.loading == rk::free_wake::Loading::table && s.table_r.empty()) throw rk::Error("loading = \"table\" needs a circulation_table");
  if (harmonics) s.gamma_1c = p.real("gamma_1c"), s.gamma_1s = p.real("gamma_1s"), s.continuation_step = p.real("continuation_step");
}

void read_wake(const rk::Params& p, rk::free_wake::Settings& s) {
  s.blades = static_cast<int>(p.integer("blades"));
  s.root_cutout = p.real("root_cutout");
  s.free_turns = p.real("free_turns"), s.far_turns = p.real("far_turns");
  s.steps_per_rev = static_cast<int>(p.integer("steps_per_rev"));
  s.core_radius = p.real("core_radius"), s.core_growth = p.real("core_growth"), s.core_law = core_law(p);
  s.solidity = p.real("solidity"), s.twist_deg = p.real("twist_deg");
  s.tolerance = p.real("tolerance"), s.max_iterations = static_cast<int>(p.integer("max_iterations"));
  s.threads = static_cast<unsigned>(p.integer("threads"));
  if (s.steps_per_rev % s.blades != 0) throw rk::Error("steps_per_rev must be a multiple of blades");
}

// How the transition remedies went (empty when Newton from the helix was the only attempt).
std::string continuation_note(const rk::free_wake::Result& res) {
  std::string note;
  if (res.cores.size() == 1)
    note += fmt::format("; Newton with the core radius doubled to {:.4f} R did not converge either", res.cores.front());
  else if (!res.cores.empty())
    note += fmt::format("; continuation in the core radius from {:.4f} R reached {:.4f} R", res.cores.front(),
                        res.converged ? res.cores.back() : res.cores[res.cores.size() - 2]);
  if (res.path.size() > 1)
    note += fmt::format("; continuation in mu from hover reached mu = {:.4f}",
                        res.converged ? res.path.back() : res.path.size() > 2 ? res.path[res.path.size() - 2] : 0.0);
  return note;
}

void write_history(rk::AnalysisContext& ctx, const rk::free_wake::Result& res, const std::string& name, bool periodic) {
  rk::Table hist{name, periodic ? std::vector<std::string>{"iteration", "rms_residual", "periodicity_residual"}
                                : std::vector<std::string>{"iteration", "rms_residual"}, {}};
  rk::PlotSeries h{"rms residual per marker", {}, {}, true}, q{"periodicity residual (rows closing the period)", {}, {}, true, true};
  for (std::size_t i = 0; i < res.history.size(); ++i) {
    if (periodic)
      hist.add({static_cast<long>(i), res.history[i], res.periodicity[i]});
    else
      hist.add({static_cast<long>(i), res.history[i]});
    h.x.push_back(double(i)), h.y.push_back(std::log10(std::max(res.history[i], 1e-300)));
    q.x.push_back(double(i)), q.y.push_back(std::log10(std::max(res.periodicity[i], 1e-300)));
  }
  ctx.output().write_table(hist);
  std::vector<rk::PlotSeries> series{h};
  if (periodic) series.push_back(q);
  ctx.output().write_file(name + ".svg", rk::Plot{"Free-wake Newton iterations", "iteration", "log10 residual (R)", series}.svg());
}

rk::ParamSpec paraview_param(const std::string& files) {
  return rk::flag("paraview", "also write the wake for ParaView: " + files +
                                  " (tip vortices and inboard trailers through their markers, in rotor radii; docs/paraview.md)")
      .def(false);
}

// The wake with blade 0 at azimuth step i as a ParaView grid: per blade, its tip vortex and its
// free inboard trailers through their markers (the points), a line cell from each marker to the
// next (hub frame, rotor radii: x aft, y to the advancing side, z up the shaft); point data
// wake_age_deg, cell data blade and filament (0 tip vortex, 1 inboard trailer, 2 Landgrebe's
// prescribed tip vortex, given `landgrebe`).
rk::vtk::Grid wake_grid(const rk::free_wake::Settings& s, const rk::free_wake::Result& res, int i, const rk::wake::Landgrebe* landgrebe) {
  rk::vtk::Grid g;
  rk::vtk::DataArray age{"wake_age_deg", 1, {}}, blade{"blade", 1, {}, true}, filament{"filament", 1, {}, true};
  const int N = s.steps_per_rev;
  auto line = [&](const std::vector<Eigen::Vector3d>& pts, int b, int kind) {
    const int first = static_cast<int>(g.points.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      g.points.push_back(pts[k]);
      age.values.push_back(res.age[k] * deg);
      if (k == 0) continue;
      g.cells.push_back({rk::vtk::CellType::line, {first + static_cast<int>(k) - 1, first + static_cast<int>(k)}});
      blade.values.push_back(b), filament.values.push_back(kind);
    }
  };
  for (int b = 0; b < s.blades; ++b) {
    const int l = (i + b * N / s.blades) % N;  // blade b now is where blade 0 is at step l
    const std::size_t level = res.tip.size() == 1 ? 0 : static_cast<std::size_t>(l);
    std::vector<Eigen::Vector3d> tip;
    for (std::size_t k = 0; k < res.tip[level].size(); ++k) tip.push_back(rk::free_wake::hub_marker(s, res, l, static_cast<int>(k)));
    line(tip, b, 0);
    if (level < res.inboard.size())
      for (const auto& trailer : res.inboard[level]) {
        std::vector<Eigen::Vector3d> pts;
        for (const auto& p : trailer) pts.push_back(rk::free_wake::rotate(l * rk::free_wake::step(s), p));
        line(pts, b, 1);
      }
    if (landgrebe) {
      std::vector<Eigen::Vector3d> pts;
      for (double a : res.age) pts.push_back(landgrebe->tip(l * rk::free_wake::step(s), a));
      line(pts, b, 2);
    }
  }
  g.set_point_data(std::move(age));
  g.set_cell_data(std::move(blade));
  g.set_cell_data(std::move(filament));
  return g;
}

class FreeWakeHover final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    rk::ParamList p{
        rk::integer("blades", "1", "number of blades").min(1).max(12).def(2L),
        rk::real("ct", "1", "thrust coefficient T / (rho pi R^2 (Omega R)^2)").positive().max(0.05).def(0.006),
        rk::real("root_cutout", "1", "blade root radius over R (start of the bound vortex and the root vortex)").min(0.0).below(0.9).def(0.15),
        rk::real("free_turns", "1", "length of the free tip vortex in revolutions").min(0.5).max(10.0).def(3.0),
        rk::real("far_turns", "1", "rigid far-wake continuation in revolutions").min(0.0).max(100.0).def(20.0),
        rk::integer("steps_per_rev", "1", "markers per revolution of the tip vortex").min(8).max(180).def(36L),
        rk::real("core_radius", "1", "initial core radius over R").positive().def(0.05),
        core_model_param(),
        rk::real("core_growth", "1", "effective viscosity delta nu / (Omega R^2) of the Squire core growth").non_negative().def(2e-5),
        rk::real("solidity", "1", "rotor solidity (Landgrebe starting geometry and reference)").positive().def(0.1),
        rk::real("twist_deg", "deg", "linear blade twist (Landgrebe starting geometry and reference)").min(-30.0).max(10.0).def(0.0),
        rk::real("tolerance", "1", "rms residual per marker (over R) at which Newton stops").positive().def(1e-10),
        rk::integer("max_iterations", "1", "Newton iterations at most").min(1).max(100).def(20L),
        rk::integer("threads", "1", "threads for the Biot-Savart sums (0: all hardware threads)").min(0).max(256).def(0L),
    };
    for (auto& q : loading_params(false)) p.push_back(q);
    p.push_back(paraview_param("paraview/free_wake.vtu, with Landgrebe's prescribed tip vortices"));
    return p;
  }

  FreeWakeHover(const rk::Params& p, const rk::BuildContext&) {
    s_.blades = static_cast<int>(p.integer("blades"));
    s_.ct = p.real("ct"), s_.root_cutout = p.real("root_cutout");
    s_.free_turns = p.real("free_turns"), s_.far_turns = p.real("far_turns");
    s_.steps_per_rev = static_cast<int>(p.integer("steps_per_rev"));
    s_.core_radius = p.real("core_radius"), s_.core_growth = p.real("core_growth"), s_.core_law = core_law(p);
    s_.solidity = p.real("solidity"), s_.twist_deg = p.real("twist_deg");
    s_.tolerance = p.real("tolerance"), s_.max_iterations = static_cast<int>(p.integer("max_iterations"));
    s_.threads = static_cast<unsigned>(p.integer("threads"));
    read_loading(p, s_, false);
    paraview_ = p.flag("paraview");
  }

  void run(rk::AnalysisContext& ctx) override {
    const auto res = rk::free_wake::relax_hover(s_);
    for (std::size_t i = 0; i < res.history.size(); ++i)
      ctx.progress(fmt::format("free wake Newton iteration {}: rms residual {:.3e} R", i, res.history[i]));
    if (!res.converged)
      throw rk::SolverError(fmt::format("the free wake did not converge in {} Newton iterations (rms residual {:.2e} R; largest: {})",
                                        s_.max_iterations, res.history.back(), res.worst));
    const rk::wake::Landgrebe lg{s_.ct, s_.solidity, s_.twist_deg, s_.blades};
    rk::Table geo{"free_wake_geometry", {"age_deg", "r", "z", "theta_deg", "landgrebe_r", "landgrebe_z"}, {}};
    rk::PlotSeries fr{"free wake", {}, {}}, lr{"Landgrebe (1972)", {}, {}, false, true}, fz = fr, lz = lr;
    for (std::size_t k = 0; k < res.tip[0].size(); ++k) {
      const auto& p = res.tip[0][k];
      const double a = res.age[k] * deg, r = std::hypot(p.x(), p.y());
      geo.add({a, r, p.z(), std::atan2(p.y(), p.x()) * deg, lg.radius(res.age[k]), lg.axial(res.age[k])});
      fr.x.push_back(a), fr.y.push_back(r), lr.x.push_back(a), lr.y.push_back(lg.radius(res.age[k]));
      fz.x.push_back(a), fz.y.push_back(p.z()), lz.x.push_back(a), lz.y.push_back(lg.axial(res.age[k]));
    }
    ctx.output().write_table(geo);
    if (paraview_) ctx.output().write_file("paraview/free_wake.vtu", rk::vtk::vtu(wake_grid(s_, res, 0, &lg)));
    write_history(ctx, res, "free_wake_history", false);
    const std::string title = fmt::format("{}-bladed rotor in hover, CT = {}", s_.blades, s_.ct);
    ctx.output().write_file("tip_vortex_radius.svg", rk::Plot{"Tip vortex contraction: " + title, "wake age (deg)", "r / R", {fr, lr}}.svg());
    ctx.output().write_file("tip_vortex_descent.svg", rk::Plot{"Tip vortex descent: " + title, "wake age (deg)", "z / R", {fz, lz}}.svg());
    // Inflow along blade 0 from the converged wake (positive down, over Omega R).
    const auto segs = rk::free_wake::filaments(s_, res);
    // lambda_annulus: blade-element momentum of the annulus, 4 pi r v^2 = Nb r Gamma (Omega R units).
    rk::Table inflow{"free_wake_inflow", {"r", "lambda_i", "lambda_momentum", "lambda_annulus"}, {}};
    const double lm = std::sqrt(s_.ct / 2.0);
    const auto sp = rk::free_wake::span(s_);
    for (int i = 0; i < 20; ++i) {
      const double r = (i + 0.5) / 20.0;
      inflow.add({r, -rk::biot_savart::velocity(segs, {r, 0.0, 0.0}).z(), lm,
                  std::sqrt(s_.blades * rk::free_wake::bound_circulation(s_, sp, r, 0.0) / (4.0 * std::numbers::pi))});
    }
    ctx.output().write_table(inflow);
    if (!res.inboard[0].empty()) {
      // Inboard trailers (free part) beside the tip vortex: radius and height against wake age.
      const auto sp = rk::free_wake::span(s_);
      rk::Table in{"free_wake_inboard", {"r_release", "age_deg", "r", "z"}, {}};
      std::vector<rk::PlotSeries> side{{"tip vortex", {}, {}}};
      const std::size_t m = res.inboard[0][0].size();
      for (std::size_t k = 0; k < std::min(res.tip[0].size(), 2 * m + 1); ++k) {
        const auto& p = res.tip[0][k];
        side[0].x.push_back(std::hypot(p.x(), p.y())), side[0].y.push_back(p.z());
      }
      for (std::size_t t = 0; t < res.inboard[0].size(); ++t) {
        rk::PlotSeries ser{fmt::format("trailer from r/R = {:.3f}", sp.r[t + 1]), {}, {}, true};
        for (std::size_t k = 0; k < m; ++k) {
          const auto& p = res.inboard[0][t][k];
          in.add({sp.r[t + 1], res.age[k] * deg, std::hypot(p.x(), p.y()), p.z()});
          ser.x.push_back(std::hypot(p.x(), p.y())), ser.y.push_back(p.z());
        }
        side.push_back(ser);
      }
      ctx.output().write_table(in);
      ctx.output().write_file("inboard_trailers.svg",
                              rk::Plot{"Free inboard trailers and tip vortex (r, z), " + title, "r / R", "z / R", side}.svg());
    }
    ctx.progress(fmt::format("free wake converged in {} Newton iterations, {:.2f} s, {:.3g} Biot-Savart interactions",
                             res.history.size() - 1, res.seconds, double(res.interactions)));
  }

 private:
  rk::free_wake::Settings s_;
  bool paraview_ = false;
};


// Steady forward flight: the periodic free wake at (CT, mu, mu_z), its convergence and
// periodicity, the disk-average inflow against Glauert and the wake skew against momentum.
class FreeWakeForward final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    auto p = wake_params(2.0, 4.0, 24L);
    for (auto& q : loading_params(true)) p.push_back(q);
    p.push_back(rk::real("ct", "1", "thrust coefficient T / (rho pi R^2 (Omega R)^2)").positive().max(0.05).def(0.006));
    p.push_back(rk::real("mu", "1", "advance ratio V cos(alpha) / (Omega R); 0 solves the periodic equations at hover").min(0.0).max(0.5).def(0.2));
    p.push_back(rk::real("mu_z", "1", "free-stream inflow ratio V sin(alpha) / (Omega R), positive down through the disk").min(-0.2).max(0.2).def(0.0));
    p.push_back(paraview_param("paraview/free_wake_forward.pvd, the wake at every azimuth step of blade 0"));
    return p;
  }

  FreeWakeForward(const rk::Params& p, const rk::BuildContext&) {
    read_wake(p, s_);
    read_loading(p, s_, true);
    s_.ct = p.real("ct"), s_.mu = p.real("mu"), s_.mu_z = p.real("mu_z");
    paraview_ = p.flag("paraview");
  }

  void run(rk::AnalysisContext& ctx) override {
    const auto res = s_.mu == 0.0 ? rk::free_wake::relax_forward(s_) : rk::free_wake::relax(s_);
    if (!res.cores.empty()) ctx.progress("Newton from the skewed helix stalled (transition)" + continuation_note(res));
    for (std::size_t i = 0; i < res.history.size(); ++i)
      ctx.progress(fmt::format("free wake Newton iteration {}: rms residual {:.3e} R, periodicity {:.3e} R", i, res.history[i],
                               res.periodicity[i]));
    write_history(ctx, res, "free_wake_forward_history", true);
    if (!res.converged)
      throw rk::SolverError(fmt::format("the forward-flight free wake did not converge at mu = {} in {} Newton iterations (rms residual "
                                        "{:.2e} R; largest: {}{})",
                                        s_.mu, s_.max_iterations, res.history.back(), res.worst, continuation_note(res)));
    const int N = s_.steps_per_rev, n = static_cast<int>(res.age.size()) - 1;
    rk::Table geo{"free_wake_forward_geometry", {"psi_deg", "age_deg", "x", "y", "z"}, {}};
    for (int i = 0; i < N; ++i)
      for (int k = 0; k <= n; ++k) {
        const auto p = rk::free_wake::hub_marker(s_, res, i, k);
        geo.add({i * 360.0 / N, res.age[k] * deg, p.x(), p.y(), p.z()});
      }
    ctx.output().write_table(geo);
    if (paraview_) {
      std::vector<rk::vtk::SeriesEntry> series;
      for (int i = 0; i < N; ++i) {
        const std::string file = fmt::format("free_wake_forward/step_{:03}.vtu", i);
        ctx.output().write_file("paraview/" + file, rk::vtk::vtu(wake_grid(s_, res, i, nullptr)));
        series.push_back({i * 360.0 / N, file});
      }
      ctx.output().write_file("paraview/free_wake_forward.pvd", rk::vtk::pvd(series));
    }
    // Tip vortices of all blades with blade 0 over the tail (psi = 0): side and top views.
    std::vector<rk::PlotSeries> side, top;
    for (int b = 0; b < s_.blades; ++b) {
      const int l = b * N / s_.blades;
      rk::PlotSeries sv{fmt::format("blade {}", b), {}, {}}, tv = sv;
      for (int k = 0; k <= n; ++k) {
        const auto p = rk::free_wake::hub_marker(s_, res, l, k);
        sv.x.push_back(p.x()), sv.y.push_back(p.z()), tv.x.push_back(p.x()), tv.y.push_back(p.y());
      }
      side.push_back(sv), top.push_back(tv);
    }
    rk::PlotSeries disk{"rotor disk", {-1.0, 1.0}, {0.0, 0.0}, false, true};
    side.push_back(disk);
    const std::string title = fmt::format("{}-bladed rotor, CT = {}, mu = {}", s_.blades, s_.ct, s_.mu);
    ctx.output().write_file("tip_vortex_side.svg", rk::Plot{"Tip vortices, side view (x aft): " + title, "x / R", "z / R", side}.svg());
    ctx.output().write_file("tip_vortex_top.svg", rk::Plot{"Tip vortices, top view (x aft, y advancing): " + title, "x / R", "y / R", top}.svg());
    // Inflow along the blade at every azimuth step, and its longitudinal distribution.
    rk::Table inflow{"free_wake_forward_inflow", {"psi_deg", "r", "lambda_i"}, {}};
    rk::PlotSeries lon{"free wake, blade at psi = 0 / 180 deg", {}, {}, true}, mom{"Glauert (uniform)", {}, {}, false, true};
    const double lg = rk::momentum::glauert_induced_inflow(s_.ct, s_.mu, s_.mu_z);
    for (int i = 0; i < N; ++i) {
      const auto segs = rk::free_wake::wake_at(s_, res, i);
      const double a = i * rk::free_wake::step(s_);
      for (int j = 0; j < 20; ++j) {
        const double r = (j + 0.5) / 20.0, li = -rk::biot_savart::velocity(segs, {r * std::cos(a), r * std::sin(a), 0.0}).z();
        inflow.add({i * 360.0 / N, r, li});
        if (2 * i == N) lon.x.push_back(-r), lon.y.push_back(li);
        if (i == 0) lon.x.push_back(r), lon.y.push_back(li);
      }
    }
    std::vector<std::size_t> order(lon.x.size());
    for (std::size_t j = 0; j < order.size(); ++j) order[j] = j;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return lon.x[a] < lon.x[b]; });
    rk::PlotSeries sorted{lon.name, {}, {}, true};
    for (auto j : order) sorted.x.push_back(lon.x[j]), sorted.y.push_back(lon.y[j]);
    mom.x = {-1.0, 1.0}, mom.y = {lg, lg};
    ctx.output().write_table(inflow);
    ctx.output().write_file("inflow_longitudinal.svg",
                            rk::Plot{"Induced inflow along the longitudinal diameter: " + title, "x / R (aft)", "lambda_i", {sorted, mom}}.svg());
    const double avg = rk::free_wake::disk_average(s_, res), chi = rk::free_wake::wake_skew(s_, res);
    const double chi_m = rk::momentum::wake_skew(s_.mu, s_.mu_z + lg);
    rk::Table sum{"free_wake_forward_summary",
                  {"mu", "ct", "lambda_mean", "lambda_glauert", "mean_over_glauert", "chi_wake_deg", "chi_momentum_deg", "iterations",
                   "rms_residual", "periodicity_residual", "seconds"},
                  {}};
    sum.add({s_.mu, s_.ct, avg, lg, avg / lg, chi * deg, chi_m * deg, static_cast<long>(res.history.size() - 1), res.history.back(),
             res.periodicity.back(), res.seconds});
    ctx.output().write_table(sum);
    ctx.progress(fmt::format("forward-flight free wake converged in {} Newton iterations, {:.2f} s, {:.3g} interactions; "
                             "disk-average inflow {:.5f} = {:.3f} x Glauert; wake skew {:.1f} deg (momentum {:.1f})",
                             res.history.size() - 1, res.seconds, double(res.interactions), avg, avg / lg, chi * deg, chi_m * deg));
  }

 private:
  rk::free_wake::Settings s_;
  bool paraview_ = false;
};

// Inflow model: the induced inflow at blade points from the free wake relaxed for the given
// loads (CT; uniform bound circulation) and flight condition. Relaxed wakes are cached per
// (CT, mu, mu_z), each solved from the same starting geometry, so answers do not depend on the
// order of calls; blade-point inflow is interpolated linearly between azimuth steps.
class FreeWakeInflow final : public rk::Inflow {
 public:
  static rk::ParamList params() {
    auto p = wake_params(1.5, 20.0, 12L);
    for (auto& q : loading_params(false)) p.push_back(q);
    p.push_back(rk::real("continuation_step", "1", "largest advance-ratio step of the continuation from hover used when Newton from the skewed helix fails").positive().max(0.5).def(0.05));
    p.push_back(rk::real("far_turns_forward", "1", "rigid far-wake length in revolutions when mu > 0 (the wake leaves the disk)").min(0.0).max(100.0).def(3.0));
    return p;
  }

  FreeWakeInflow(const rk::Params& p, const rk::BuildContext&) : far_forward_(p.real("far_turns_forward")) {
    read_wake(p, s_);
    read_loading(p, s_, false);
    s_.continuation_step = p.real("continuation_step");
  }

  double inflow_ratio(const rk::RotorCondition& c, const rk::RotorLoads& l, std::span<const double>, double r,
                      double psi) const override {
    if (l.ct == 0.0) return 0.0;
    if (!std::isfinite(psi) || !std::isfinite(r)) throw rk::Error("the free wake inflow needs a finite radius and azimuth");
    const auto w = wake(c, l);
    const double d = rk::free_wake::step(w->s);
    if (w->levels.size() == 1) return -rk::biot_savart::velocity(w->levels[0], {r, 0.0, 0.0}).z();
    const int N = static_cast<int>(w->levels.size());
    double t = std::fmod(psi, 2.0 * std::numbers::pi);
    if (t < 0.0) t += 2.0 * std::numbers::pi;
    t /= d;
    const int i0 = std::min(static_cast<int>(t), N - 1), i1 = (i0 + 1) % N;
    const double f = t - i0;
    auto at = [&](int i) {
      const double a = i * d;
      return -rk::biot_savart::velocity(w->levels[i], {r * std::cos(a), r * std::sin(a), 0.0}).z();
    };
    return (1.0 - f) * at(i0) + f * at(i1);
  }

  // Defaults (2 blades, 1.5 free + 20 far turns, 12 steps) in hover: the disk-average inflow is
  // within 3% of sqrt(CT/2) (measured in the conformance report; the unloaded root cutout and
  // the contracted wake); declared 5%.
  double hover_momentum_tolerance() const override { return 0.05; }

 private:
  struct Wake {
    rk::free_wake::Settings s;
    std::vector<rk::biot_savart::Segments> levels;
  };

  std::shared_ptr<const Wake> wake(const rk::RotorCondition& c, const rk::RotorLoads& l) const {
    if (!(l.ct > 0.0)) throw rk::Error("the free wake inflow needs a positive thrust coefficient");
    const auto key = std::make_tuple(l.ct, c.mu, c.mu_z);
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
    auto w = std::make_shared<Wake>();
    w->s = s_;
    w->s.ct = l.ct, w->s.mu = std::abs(c.mu), w->s.mu_z = c.mu_z;
    if (w->s.mu > 0.0) w->s.far_turns = far_forward_;
    const auto res = rk::free_wake::relax(w->s);
    if (!res.converged)
      throw rk::SolverError(fmt::format("the free wake did not converge at CT = {}, mu = {}, mu_z = {} (rms residual {:.2e} R after {} "
                                        "Newton iterations; largest: {}{})",
                                        l.ct, c.mu, c.mu_z, res.history.back(), res.history.size() - 1, res.worst,
                                        continuation_note(res)));
    const int levels = res.tip.size() == 1 ? 1 : w->s.steps_per_rev;
    for (int i = 0; i < levels; ++i) w->levels.push_back(rk::free_wake::wake_at(w->s, res, i));
    if (cache_.size() >= 16) cache_.clear();
    cache_[key] = w;
    return w;
  }

  rk::free_wake::Settings s_;
  double far_forward_;
  mutable std::mutex mutex_;
  mutable std::map<std::tuple<double, double, double>, std::shared_ptr<const Wake>> cache_;
};

const char* forward_example = R"(
[[analyses]]
type = "free_wake_forward"
ct = 0.006
mu = 0.2
free_turns = 1.5
far_turns = 3.0
steps_per_rev = 12
)";

const char* example = R"(
[[analyses]]
type = "free_wake_hover"
blades = 2
ct = 0.006
free_turns = 1.0
steps_per_rev = 12
)";

}  // namespace

ROTORKIT_PLUGIN("free_wake", "1.0.0") {
  registry.add<rk::Analysis, FreeWakeHover>(
      {"free_wake_hover", "steady free-vortex wake of a hovering rotor (tip vortex markers, Newton), plotted beside Landgrebe's",
       FreeWakeHover::params(), example});
  registry.add<rk::Analysis, FreeWakeForward>(
      {"free_wake_forward", "periodic free-vortex wake of a rotor in steady forward flight (Newton), against momentum theory",
       FreeWakeForward::params(), forward_example});
  registry.add<rk::Inflow, FreeWakeInflow>(
      {"free_wake", "induced inflow at blade points from the free-vortex wake relaxed for the given CT and flight condition",
       FreeWakeInflow::params()});
}

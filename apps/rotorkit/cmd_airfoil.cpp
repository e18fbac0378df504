// airfoil: the section driver.  Runs one or more airloads models alone under a prescribed motion
// (pitch or plunge oscillation, step, ramp) and free stream, and writes cl, cd, cm, cn, cc and the
// model's states versus time (one CSV per model) and SVG plots into an output folder.
//
//   title = "..."
//   [flow]    speed, density, speed_of_sound, chord, pitch_axis
//   [motion]  type = "pitch" | "plunge" | "step" | "ramp", mean_deg, amplitude_deg, amplitude,
//             frequency (Hz) or reduced_frequency, ramp_rate_deg (deg/s),
//             filter_reduced_frequency (first-order low-pass of the motion, as OpenFAST UA's filtCutOff)
//   [time]    cycles and steps_per_cycle (oscillations), or duration and dt
//   [[airloads]] type = "...", name = "...", then the model's parameters
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "command.hpp"
#include "rotorkit/airloads.hpp"
#include "rotorkit/analysis.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/kernel/output.hpp"
#include "rotorkit/kernel/toml_params.hpp"
#include "rotorkit/plot.hpp"
#include "rotorkit/registry.hpp"

namespace rk::cli {
namespace {

namespace fs = std::filesystem;
using std::numbers::pi;

const ParamList& flow_spec() {
  static const ParamList s = {
      real("speed", "m/s", "free-stream speed").positive(),
      real("density", "kg/m^3", "air density").positive().def(1.225),
      real("speed_of_sound", "m/s", "speed of sound (sets the Mach number)").positive().def(340.29),
      real("chord", "m", "section chord").positive().def(1.0),
      real("pitch_axis", "1", "pitch axis, fraction of chord aft of the leading edge").min(0.0).max(1.0).def(0.25),
  };
  return s;
}

const ParamList& motion_spec() {
  static const ParamList s = {
      text("type", "prescribed motion").one_of({"pitch", "plunge", "step", "ramp"}),
      real("mean_deg", "deg", "mean (pitch, plunge), initial (step, ramp) pitch angle").min(-180.0).max(180.0).def(0.0),
      real("amplitude_deg", "deg", "pitch amplitude (pitch) or step size (step)").min(-180.0).max(180.0).def(0.0),
      real("amplitude", "m", "plunge amplitude (plunge), at most 100 chords").def(0.0),
      real("frequency", "Hz", "oscillation frequency (or give reduced_frequency); the reduced frequency it gives must not exceed 100").non_negative().def(0.0),
      real("reduced_frequency", "1", "k = omega c / (2 U), used when frequency is 0").non_negative().max(100.0).def(0.0),
      real("ramp_rate_deg", "deg/s", "pitch rate of a ramp; the ramp must stay within 1e6 deg over the duration").def(0.0),
      real("filter_reduced_frequency", "1",
           "first-order low-pass filter of the motion seen by the models, cut-off k_c = omega_c c / (2 U) (OpenFAST UA's filtCutOff); 0: no filter")
          .non_negative()
          .max(100.0)
          .def(0.0),
  };
  return s;
}

const ParamList& time_spec() {
  static const ParamList s = {
      integer("cycles", "1", "oscillation cycles to run").min(1).def(3L),
      integer("steps_per_cycle", "1", "time steps per cycle").min(8).def(360L),
      real("duration", "s", "run time of a step or ramp").non_negative().def(0.0),
      real("dt", "s", "time step of a step or ramp").non_negative().def(0.0),
  };
  return s;
}

class CaseReader {
 public:
  explicit CaseReader(std::string file) : file_(std::move(file)) {}

  std::string where(const toml::node& n) const {
    return fmt::format("{}:{}:{}", file_, n.source().begin.line, n.source().begin.column);
  }
  [[noreturn]] void fail(const toml::node& n, const std::string& what) const { throw Error(fmt::format("{}: {}", where(n), what)); }

  // Refuses every key of `t` but "type" that is not in `used` by `what` (e.g. "a plunge motion").
  void refuse_unused(const toml::table& t, const std::string& section, const std::string& what, const std::vector<std::string>& used) const {
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (key == "type" || std::find(used.begin(), used.end(), key) != used.end()) continue;
      std::string list;
      for (const auto& u : used) list += (list.empty() ? "'" : ", '") + u + "'";
      fail(v, fmt::format("{}: '{}' does not apply to {}, which uses {}", section, key, what, list));
    }
  }

  // Every TOML reader validates through the kernel's one converter (file:line errors, did-you-mean).
  Params params(const toml::table& t, const ParamList& spec, const std::vector<std::string>& reserved, const std::string& ctx) const {
    return read_params(t, spec, reserved, ctx, file_);
  }

 private:
  std::string file_;
};

class CaseContext final : public BuildContext {
 public:
  CaseContext(fs::path folder, std::string name) : folder_(std::move(folder)), name_(std::move(name)) {}
  const NodeInfo& node(const std::string& n) const override { throw Error(fmt::format("an airfoil case has no node '{}'", n)); }
  fs::path resolve_path(const std::string& p) const override { return fs::path(p).is_absolute() ? fs::path(p) : folder_ / p; }
  const std::string& instance_name() const override { return name_; }

 private:
  fs::path folder_;
  std::string name_;
};

struct Motion {
  std::string type;
  double mean = 0, amp = 0, h_amp = 0, omega = 0, ramp = 0;
  double omega_c = 0;  // low-pass cut-off, rad/s (0: none)
  // Pitch angle, rate, acceleration; plunge velocity (h', positive down = air rising) and h''.
  void at(double t, SectionInput& in) const {
    if (omega_c > 0) return filtered(t, in);
    in.theta = mean, in.theta_dot = 0, in.theta_ddot = 0, in.up = 0, in.up_dot = 0;
    if (type == "pitch") {
      in.theta = mean + amp * std::sin(omega * t);
      in.theta_dot = amp * omega * std::cos(omega * t);
      in.theta_ddot = -amp * omega * omega * std::sin(omega * t);
    } else if (type == "plunge") {
      in.up = h_amp * omega * std::cos(omega * t);
      in.up_dot = -h_amp * omega * omega * std::sin(omega * t);
    } else if (type == "step") {
      in.theta = mean + (t > 0.0 ? amp : 0.0);
    } else if (type == "ramp") {
      in.theta = mean + ramp * t;
      in.theta_dot = t > 0.0 ? ramp : 0.0;
    }
  }
  // The motion through y' = omega_c (u - y), y(0) = u(0), in closed form (exact, so the filter
  // adds no integration error): y for the pitch angle (or the plunge velocity), y' = omega_c (u - y)
  // and y'' = omega_c (u' - y').
  void filtered(double t, SectionInput& in) const {
    Motion raw = *this;
    raw.omega_c = 0;
    SectionInput u = in;
    raw.at(t, u);
    const double wc = omega_c, r = omega / wc, d = 1.0 + r * r, e = std::exp(-wc * std::max(t, 0.0));
    double y = 0;
    if (type == "pitch") y = mean + amp * (std::sin(omega * t) - r * std::cos(omega * t) + r * e) / d;
    else if (type == "plunge") y = h_amp * omega * (std::cos(omega * t) + r * std::sin(omega * t) + r * r * e) / d;
    else if (type == "step") y = mean + (t > 0.0 ? amp * (1.0 - e) : 0.0);
    else if (type == "ramp") y = mean + (t > 0.0 ? ramp * (t - (1.0 - e) / wc) : 0.0);
    in = u;
    if (type == "plunge") {
      in.up = y, in.up_dot = wc * (u.up - y);
    } else {
      in.theta = y;
      in.theta_dot = wc * (u.theta - y);
      in.theta_ddot = wc * (u.theta_dot - in.theta_dot);
    }
  }
};

int airfoil(const std::vector<std::string>& args, const Options& o) {
  const std::string usage = "airfoil CASE.toml [-o DIR]";
  std::string file, output;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "-o" || args[i] == "--output") && i + 1 < args.size()) output = args[++i];
    else if (file.empty() && args[i][0] != '-') file = args[i];
    else throw Error(fmt::format("unexpected argument '{}'; usage: rotorkit {}", args[i], usage));
  }
  if (file.empty()) throw Error(fmt::format("no case file given; usage: rotorkit {}", usage));
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("cannot open case file '{}'", file));
  std::stringstream text;
  text << in.rdbuf();
  toml::table root;
  try {
    root = toml::parse(text.str(), file);
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}:{}:{}: TOML syntax error: {}", file, e.source().begin.line, e.source().begin.column, std::string(e.description())));
  }
  CaseReader r(file);
  for (const auto& [k, v] : root) {
    static const std::vector<std::string> top = {"title", "flow", "motion", "time", "airloads"};
    std::string key(k.str());
    if (std::find(top.begin(), top.end(), key) == top.end()) {
      std::string near = closest_match(key, top);
      r.fail(v, fmt::format("unknown key '{}' in the case{}", key, near.empty() ? "" : fmt::format("; did you mean '{}'?", near)));
    }
  }
  auto table = [&](const char* key) -> const toml::table& {
    const auto* t = root[key].as_table();
    if (!t) throw Error(fmt::format("{}: the case needs a [{}] table", file, key));
    return *t;
  };
  Params flow = r.params(table("flow"), flow_spec(), {}, "[flow]");
  Params mot = r.params(table("motion"), motion_spec(), {}, "[motion]");
  static const toml::table empty;
  Params tim = r.params(root["time"].as_table() ? *root["time"].as_table() : empty, time_spec(), {}, "[time]");

  // A key that the motion type does not use would be silently ignored: it is refused.
  const std::string type = mot.text("type");
  const bool oscillation = type == "pitch" || type == "plunge";
  static const std::map<std::string, std::vector<std::string>> motion_keys = {
      {"pitch", {"mean_deg", "amplitude_deg", "frequency", "reduced_frequency", "filter_reduced_frequency"}},
      {"plunge", {"mean_deg", "amplitude", "frequency", "reduced_frequency", "filter_reduced_frequency"}},
      {"step", {"mean_deg", "amplitude_deg", "filter_reduced_frequency"}},
      {"ramp", {"mean_deg", "ramp_rate_deg", "filter_reduced_frequency"}}};
  r.refuse_unused(table("motion"), "[motion]", fmt::format("a {} motion", type), motion_keys.at(type));
  if (const auto* t = root["time"].as_table())
    r.refuse_unused(*t, "[time]", oscillation ? "an oscillation" : fmt::format("a {}", type),
                    oscillation ? std::vector<std::string>{"cycles", "steps_per_cycle"} : std::vector<std::string>{"duration", "dt"});

  const double U = flow.real("speed"), c = flow.real("chord");
  Motion m;
  m.type = type;
  m.mean = mot.real("mean_deg") * pi / 180, m.amp = mot.real("amplitude_deg") * pi / 180, m.h_amp = mot.real("amplitude");
  m.ramp = mot.real("ramp_rate_deg") * pi / 180;
  m.omega = mot.real("frequency") > 0 ? 2 * pi * mot.real("frequency") : mot.real("reduced_frequency") * 2 * U / c;
  m.omega_c = mot.real("filter_reduced_frequency") * 2 * U / c;
  // Relations between values (each refused at the key that breaks it, or at its table).
  auto at_key = [](const toml::table& t, const char* key) -> const toml::node& {
    const toml::node* n = t.get(key);
    return n ? *n : static_cast<const toml::node&>(t);
  };
  const toml::table& time_table = root["time"].as_table() ? *root["time"].as_table() : table("motion");
  if (std::abs(m.h_amp) > 100.0 * c)
    r.fail(at_key(table("motion"), "amplitude"), fmt::format("[motion]: the plunge amplitude {} m is more than 100 chords ({} m)", m.h_amp, 100.0 * c));
  if (mot.real("frequency") > 0 && m.omega * c / (2 * U) > 100.0)
    r.fail(at_key(table("motion"), "frequency"),
           fmt::format("[motion]: frequency {} Hz is a reduced frequency of {:.6g} at this speed and chord; at most 100 is accepted", mot.real("frequency"),
                       m.omega * c / (2 * U)));
  double dt, duration;
  constexpr double max_steps = 1e7;
  if (m.type == "pitch" || m.type == "plunge") {
    if (m.omega <= 0) r.fail(table("motion"), "[motion]: an oscillation needs 'frequency' or 'reduced_frequency' above 0");
    const double n = static_cast<double>(tim.integer("cycles")) * static_cast<double>(tim.integer("steps_per_cycle"));
    if (n > max_steps)
      r.fail(time_table, fmt::format("[time]: {} cycles of {} steps are {:.6g} steps; at most {:.0e} are run (each is written)", tim.integer("cycles"),
                                     tim.integer("steps_per_cycle"), n, max_steps));
    dt = 2 * pi / m.omega / static_cast<double>(tim.integer("steps_per_cycle"));
    duration = 2 * pi / m.omega * static_cast<double>(tim.integer("cycles"));
  } else {
    dt = tim.real("dt"), duration = tim.real("duration");
    if (dt <= 0 || duration <= 0) throw Error(fmt::format("{}: [time] of a {} needs 'duration' and 'dt' above 0", file, m.type));
    const double n = duration / dt;
    if (!(n <= max_steps))
      r.fail(time_table, fmt::format("[time]: duration {} s at dt = {} s is {:.6g} steps; at most {:.0e} are run (each is written)", duration, dt, n,
                                     max_steps));
    if (m.type == "ramp" && std::abs(mot.real("ramp_rate_deg") * duration) > 1e6)
      r.fail(at_key(table("motion"), "ramp_rate_deg"),
             fmt::format("[motion]: a ramp of {} deg/s over {} s turns the section by {:.6g} deg; at most 1e6 deg is accepted", mot.real("ramp_rate_deg"),
                         duration, mot.real("ramp_rate_deg") * duration));
  }
  const long steps = std::lround(duration / dt);

  Registry registry;
  PluginLoader loader(registry);
  loader.load_default_plugins();
  struct Model {
    std::string name;
    std::unique_ptr<Airloads> model;
    std::string where;  // file:line:column of its [[airloads]] table
  };
  std::vector<Model> models;
  const auto* list = root["airloads"].as_array();
  if (!list || list->empty()) throw Error(fmt::format("{}: the case needs at least one [[airloads]] table", file));
  for (const auto& item : *list) {
    const auto* t = item.as_table();
    if (!t) r.fail(item, "each entry of 'airloads' must be a table");
    auto type = (*t)["type"].value<std::string>();
    if (!type) r.fail(*t, "each [[airloads]] table needs a 'type'");
    const ModelInfo* info = nullptr;
    try {
      info = &registry.find("airloads", *type);
    } catch (const Error& e) {
      r.fail(*t->get("type"), e.what());
    }
    std::string name = (*t)["name"].value<std::string>().value_or(fmt::format("{}_{}", info->decl.name, models.size() + 1));
    Params p = r.params(*t, info->decl.params, {"type", "name"}, fmt::format("airloads '{}' ({})", name, info->decl.name));
    CaseContext ctx(fs::absolute(file).parent_path(), name);
    try {
      models.push_back({name, registry.create<Airloads>(info->decl.name, p, ctx), fmt::format("{}: airloads '{}' ({})", r.where(*t), name, info->decl.name)});
    } catch (const Error& e) {
      throw Error(fmt::format("{}: airloads '{}' ({}): {}", r.where(*t), name, info->decl.name, e.what()), e.code());
    }
  }

  if (output.empty()) output = fs::path(file).stem().string() + ".out";
  OutputFolder out(output);
  SectionInput base;
  base.ut = U, base.chord = c, base.pitch_axis = flow.real("pitch_axis"), base.air_density = flow.real("density");
  base.speed_of_sound = flow.real("speed_of_sound"), base.mach = U / base.speed_of_sound;
  auto input_at = [&](double t) {
    SectionInput s = base;
    s.time = t;
    m.at(t, s);
    return s;
  };
  Plot loops{"cl vs alpha", "alpha, deg", "cl", {}}, cms{"cm vs alpha", "alpha, deg", "cm", {}}, hist{"cl vs time", "t, s", "cl", {}};
  for (auto& mod : models) {
    const int n = mod.model->state_count();
    Table tab;
    tab.name = mod.name;
    tab.columns = {"time", "alpha_deg", "theta_deg", "cl", "cd", "cm", "cn", "cc"};
    for (const auto& s : mod.model->state_names()) tab.columns.push_back(s);
    std::vector<double> x(n), k1(n), k2(n), k3(n), k4(n), y(n);
    mod.model->initialize(input_at(0.0), x);
    SectionOutput so;
    PlotSeries a{mod.name, {}, {}}, b{mod.name, {}, {}}, h{mod.name, {}, {}};
    auto f = [&](double t, const std::vector<double>& s, std::vector<double>& d) { mod.model->evaluate(input_at(t), s, so, d); };
    for (long i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) * dt;
      f(t, x, k1);
      for (double v : {so.cl, so.cd, so.cm, so.cn, so.cc})
        if (!std::isfinite(v)) throw SolverError(fmt::format("{}: the model's coefficients became non-finite at t = {} s", mod.where, t));
      std::vector<Table::Cell> row = {t, so.alpha * 180 / pi, input_at(t).theta * 180 / pi, so.cl, so.cd, so.cm, so.cn, so.cc};
      for (double v : x) row.push_back(v);
      tab.add(std::move(row));
      a.x.push_back(so.alpha * 180 / pi), a.y.push_back(so.cl);
      b.x.push_back(so.alpha * 180 / pi), b.y.push_back(so.cm);
      h.x.push_back(t), h.y.push_back(so.cl);
      if (i == steps || n == 0) continue;
      // Classical RK4 on the model's states with the motion evaluated at the stage times.
      for (int j = 0; j < n; ++j) y[j] = x[j] + 0.5 * dt * k1[j];
      f(t + 0.5 * dt, y, k2);
      for (int j = 0; j < n; ++j) y[j] = x[j] + 0.5 * dt * k2[j];
      f(t + 0.5 * dt, y, k3);
      for (int j = 0; j < n; ++j) y[j] = x[j] + dt * k3[j];
      f(t + dt, y, k4);
      for (int j = 0; j < n; ++j) x[j] += dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
      for (double v : x)
        if (!std::isfinite(v)) throw SolverError(fmt::format("{}: the model's states became non-finite at t = {} s", mod.where, t));
    }
    out.write_table(tab);
    loops.series.push_back(std::move(a)), cms.series.push_back(std::move(b)), hist.series.push_back(std::move(h));
  }
  out.write_file("cl_alpha.svg", loops.svg());
  out.write_file("cm_alpha.svg", cms.svg());
  out.write_file("cl_time.svg", hist.svg());
  out.commit();
  if (o.verbosity >= 0) std::fprintf(stderr, "rotorkit: results in %s\n", out.final_path().string().c_str());
  return 0;
}

CommandRegistration reg({"airfoil", "airfoil CASE.toml [-o DIR]", "run section airloads models under a prescribed motion (section driver)", airfoil});

}  // namespace
}  // namespace rk::cli

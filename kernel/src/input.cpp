#include "rotorkit/kernel/input.hpp"

#include <fstream>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <numbers>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <Eigen/Geometry>
#include <toml++/toml.h>

#include "aero_input.hpp"
#include "rotorkit/error.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/kernel/toml_params.hpp"
#include "rotorkit/registry.hpp"

namespace rk {

namespace fs = std::filesystem;

std::string SourceLocation::str() const {
  if (line <= 0) return file;
  return fmt::format("{}:{}:{}", file, line, column);
}

std::string InstanceInput::describe() const { return fmt::format("{} '{}' ({})", interface, name, type); }

const SourceLocation& InstanceInput::where_of(const std::string& key) const {
  auto it = key_where.find(key);
  return it == key_where.end() ? where : it->second;
}

std::string fnv1a64_hex(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

namespace {

// Specs of the kernel's own tables, declared like any model's.
const ParamList& node_spec() {
  static const ParamList spec = {
      text("name", "unique node name"),
      reals("position", "m", "reference position in the node's frame").size(3).def(std::vector<double>{0, 0, 0}),
      text("kind", "six_dof: 3 displacements and 3 rotations; scalar: one DOF").one_of({"six_dof", "scalar"}).def(std::string("six_dof")),
      text("frame", "reference frame of the position and DOFs").one_of({"global"}).def(std::string("global")),
  };
  return spec;
}

}  // namespace

const ParamList& rotor_spec() {
  static const ParamList spec = {
      integer("blades", "1", "number of blades; the blade primitive is replicated at psi_k = azimuth0 + 2 pi k / blades").min(1).def(1L),
      real("omega", "rad/s", "rotor speed (the rotor frame spins at omega about its z axis)").non_negative().def(0.0),
      text("direction", "rotation direction seen from +z: ccw (about +z) or cw").one_of({"ccw", "cw"}).def(std::string("ccw")),
      real("azimuth0", "rad", "azimuth of the first blade, from the rotor frame's x axis in the rotation direction").def(0.0),
      text("blade", "name of the primitive that is the blade, replicated for every blade").def(std::string("blade")),
      reals("hub_position", "m", "origin of the rotor frame (the hub) in global axes").size(3).def(std::vector<double>{0, 0, 0}),
      reals("shaft_axis", "1", "direction of the shaft (the rotor frame's z axis) in global axes; normalised").size(3).def(std::vector<double>{0, 0, 1}),
  };
  return spec;
}

const ParamList& global_frame_spec() {
  static const ParamList spec = {
      reals("velocity", "m/s", "steady velocity of the global frame (the flight velocity), heading axes (the global axes before roll and pitch)")
          .size(3)
          .def(std::vector<double>{0, 0, 0}),
      reals("angular_rate", "rad/s", "steady angular rate of the global frame (turn, pull-up), global axes").size(3).def(std::vector<double>{0, 0, 0}),
      reals("gravity", "m/s^2", "acceleration of gravity in heading axes, e.g. [0, 0, -9.81] with z up").size(3).def(std::vector<double>{0, 0, 0}),
      real("roll", "rad", "attitude: the global (airframe) axes turned from the heading axes by this about x, then by pitch about y").def(0.0),
      real("pitch", "rad", "attitude: rotation of the global axes about y after roll (right-handed; with x aft, z up: nose up)").def(0.0),
  };
  return spec;
}

namespace {

// "key[i]" -> (key, i); "key" -> (key, -1); nothing when the brackets are not "[<digits>]" (at
// most 9 digits: an index beyond any list, not an overflow).
std::optional<std::pair<std::string, int>> indexed_key(const std::string& key) {
  const auto open = key.find('[');
  if (open == std::string::npos) return std::pair{key, -1};
  const std::string index = key.substr(open + 1, key.size() > open + 2 ? key.size() - open - 2 : 0);
  if (key.back() != ']' || index.empty() || index.size() > 9 || index.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return std::pair{key.substr(0, open), std::stoi(index)};
}

// A drive names an instance as written: a blade primitive's instance drives all its copies.
bool drives_instance(const ControlDrive& d, const InstanceInput& in) {
  return in.name == d.instance || (in.blade >= 0 && in.name == fmt::format("{}_b{}", d.instance, in.blade + 1));
}

class Reader {
 public:
  Reader(std::string file, fs::path folder, Registry& registry, PluginLoader& loader)
      : file_(std::move(file)), folder_(std::move(folder)), registry_(registry), loader_(loader) {}

  ModelInput read(const std::string& text, const ParameterOverride* override_value) {
    return read(text, override_value ? std::vector<ParameterOverride>{*override_value} : std::vector<ParameterOverride>{});
  }
  ModelInput read(const std::string& text, const std::vector<ParameterOverride>& overrides) {
    toml::table root;
    try {
      root = toml::parse(text, file_);
    } catch (const toml::parse_error& e) {
      SourceLocation at{file_, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column)};
      throw Error(fmt::format("{}: TOML syntax error: {}", at.str(), std::string(e.description())));
    }
    ModelInput m;
    m.input_hash = fnv1a64_hex(text);
    check_keys(root, {"title", "plugins", "global_frame", "nodes", "elements", "constraints", "subsystems", "analyses", "sweep", "controls", "output"}, "the model");
    if (auto sw = root["sweep"]) m.sweep = read_sweep(*sw.node());
    for (const auto& o : overrides) apply(root, o, m.sweep ? m.sweep->where : SourceLocation{file_});
    if (auto g = root["global_frame"]) {  // after the sweep's value is set: it may be the flight speed
      const auto* t = g.as_table();
      if (!t) fail(*g.node(), "'global_frame' must be a table ([global_frame])");
      Params p = read_params(*t, global_frame_spec(), {}, "[global_frame]");
      m.global_frame = {Eigen::Vector3d(p.reals("velocity").data()), Eigen::Vector3d(p.reals("angular_rate").data()),
                        Eigen::Vector3d(p.reals("gravity").data()), p.real("roll"), p.real("pitch")};
    }
    if (auto t = root["title"]) m.title = expect_string(*t.node(), "title");
    if (auto o = root["output"]) {  // [output]: how the run's tables are written
      const auto* t = o.as_table();
      if (!t) fail(*o.node(), "'output' must be a table ([output])");
      static const ParamList spec = {
          rk::text("format", "the run's tables: csv (one NAME.csv each), hdf5 (groups of results.h5, docs/hdf5_layout.md) or both")
              .one_of({"csv", "hdf5", "both"})
              .def(std::string("csv")),
      };
      m.table_format = read_params(*t, spec, {}, "[output]").text("format");
    }
    if (auto p = root["plugins"]) {
      const auto* arr = p.as_array();
      if (!arr) fail(*p.node(), "'plugins' must be an array of library paths");
      for (const auto& item : *arr) {
        std::string path = expect_string(item, "plugins entry");
        m.plugins.push_back(path);
        fs::path lib = fs::path(path).is_absolute() ? fs::path(path) : folder_ / path;
        try {
          loader_.load(lib);
        } catch (const Error& e) {
          throw Error(fmt::format("{}: {}", where(item).str(), e.what()), e.code());
        }
      }
    }
    m.vehicle = read_group(root, "vehicle", "vehicle", "", "vehicle", {"nodes", "elements", "constraints", "subsystems"});
    if (auto a = root["analyses"]) {
      for_each_table(*a.node(), "analyses", [&](const toml::table& t, int index) {
        m.analyses.push_back(read_instance(t, "analysis", index, "analyses"));
      });
    }
    expand_rotors(m);
    check_references(m);
    if (auto c = root["controls"])
      for_each_table(*c.node(), "controls", [&](const toml::table& t, int) { m.controls.push_back(read_control(t, m)); });
    check_controls(m);
    read_aero_model(root, m, registry_, file_);
    if (m.sweep) {
      const std::string head = m.sweep->parameter.substr(0, m.sweep->parameter.find('.'));
      for (const auto& r : m.rotors)
        if (m.sweep->parameter == r.name + ".omega") m.sweep->per_rev_rotor = r.name;
      (void)head;
    }
    return m;
  }

  SweepInput read_sweep(const toml::node& n) const {
    const auto* t = n.as_table();
    if (!t) fail(n, "'sweep' must be a table ([sweep])");
    static const ParamList spec = {
        text("parameter", "swept parameter: \"<subsystem>.<key>\" (e.g. \"rotor.omega\") or \"<instance name>.<param>\"; a comma-separated list sets each to the value"),
        reals("values", "1", "the values, in order (or give start, stop and count)").def(std::vector<double>{}),
        real("start", "1", "first value (with stop and count)").def(0.0),
        real("stop", "1", "last value (with start and count)").def(0.0),
        integer("count", "1", "number of equally spaced values from start to stop").min(0).def(0L),
        flag("continuation", "start each point from the previous one (its final state and the controls a trim left); false: every point from rest")
            .def(true),
    };
    Params p = read_params(*t, spec, {}, "[sweep]");
    SweepInput s{p.text("parameter"), p.reals("values"), "", where(*t), p.flag("continuation")};
    for (const std::string& one : split_parameters(s.parameter))
      if (one.find('.') == std::string::npos || one.front() == '.' || one.back() == '.')
        fail(*t, fmt::format("[sweep]: parameter '{}' must be \"<subsystem or instance name>.<key>\"", one));
    const long count = p.integer("count");
    if (!s.values.empty() && count > 0) fail(*t, "[sweep]: give either 'values' or 'start', 'stop' and 'count', not both");
    for (long i = 0; i < count; ++i)
      s.values.push_back(count == 1 ? p.real("start") : p.real("start") + (p.real("stop") - p.real("start")) * i / (count - 1));
    if (s.values.empty()) fail(*t, "[sweep]: no values (give 'values', or 'start', 'stop' and 'count')");
    return s;
  }

  // "a.x,b.y": several parameters set to the same value (e.g. the stiffness of two springs that
  // must stay equal; a rotor's speed needs only "<rotor>.omega", which all else takes).
  static std::vector<std::string> split_parameters(const std::string& list) {
    std::vector<std::string> out;
    std::size_t from = 0;
    for (std::size_t comma; (comma = list.find(',', from)) != std::string::npos; from = comma + 1) out.push_back(list.substr(from, comma - from));
    out.push_back(list.substr(from));
    return out;
  }

  // Set "<name>.<key>" in the parsed tree: a rotor subsystem key, or a parameter of the element,
  // constraint or analysis with that instance name (searched through the whole hierarchy).
  // A comma-separated list sets each of them.
  void apply(toml::table& root, const ParameterOverride& o, const SourceLocation& at) const {
    for (const std::string& one : split_parameters(o.parameter)) apply_one(root, {one, o.value}, at);
  }

  void apply_one(toml::table& root, const ParameterOverride& o, const SourceLocation& at) const {
    const auto dot = o.parameter.find('.');
    const std::string name = o.parameter.substr(0, dot), key = o.parameter.substr(dot + 1);
    toml::table* target = nullptr;
    std::function<void(toml::table&)> search = [&](toml::table& t) {
      for (const char* list : {"subsystems", "primitives", "elements", "constraints", "analyses", "controls"}) {
        auto* arr = t[list].as_array();
        if (!arr) continue;
        for (auto& item : *arr)
          if (auto* it = item.as_table()) {
            if (auto n = (*it)["name"].value<std::string>(); n && *n == name && !target) target = it;
            search(*it);
          }
      }
    };
    if (name == "global_frame") {  // [global_frame] (written or not): a flight speed or attitude sweep
      if (!root["global_frame"]) root.insert_or_assign("global_frame", toml::table{});
      target = root["global_frame"].as_table();
    } else {
      search(root);
    }
    if (!target)
      throw Error(fmt::format("{}: sweep parameter '{}': no subsystem, element, constraint, analysis or control is named '{}' (nor is it "
                              "global_frame)",
                              at.str(), o.parameter, name));
    const double v = o.value;
    // "key[i]": entry i of a list (e.g. global_frame.velocity[0], the flight speed).
    const auto entry = indexed_key(key);
    if (!entry)
      throw Error(fmt::format("{}: sweep parameter '{}': expected \"<name>.<key>[i]\" for entry i of a list", at.str(), o.parameter));
    if (entry->second >= 0) {
      const std::string& list = entry->first;
      toml::array* arr = (*target)[list].as_array();
      if (!arr && name == "global_frame") {  // an unwritten vector of the global frame: its default, zero
        target->insert_or_assign(list, toml::array{0.0, 0.0, 0.0});
        arr = (*target)[list].as_array();
      }
      const auto i = static_cast<std::size_t>(entry->second);
      if (!arr || i >= arr->size())
        throw Error(fmt::format("{}: sweep parameter '{}': '{}' is not written as a list with an entry {} (write it in full)", at.str(),
                                o.parameter, list, i));
      arr->replace(arr->begin() + static_cast<std::ptrdiff_t>(i), v);
      return;
    }
    if ((*target)[key].is_integer() && v == std::floor(v))
      target->insert_or_assign(key, static_cast<int64_t>(v));
    else
      target->insert_or_assign(key, v);
  }

  // [[controls]]: name, unit, value, drives = ["instance.key" or "instance.key[i]", ...], gains.
  ControlInput read_control(const toml::table& t, const ModelInput& m) const {
    static const ParamList spec = {
        text("name", "name of the control (e.g. \"collective\"), as analyses and sweeps refer to it"),
        text("unit", "unit of the control's value (e.g. \"rad\", \"deg\", \"1\")").def(std::string("1")),
        real("value", "the control's unit", "the control's value (e.g. the trim setting)").def(0.0),
        texts("drives", "parameters the control drives: \"<element or constraint>.<key>\" or \"<name>.<key>[i]\" (element i, from 0, "
                        "of a list); each becomes its written value + gain x value").size(1, std::numeric_limits<std::size_t>::max()),
        reals("gains", "driven parameter's unit per control unit", "gain of each drive (default 1 for all)").def(std::vector<double>{}),
    };
    const Params p = read_params(t, spec, {}, "a [[controls]] table");
    ControlInput c{p.text("name"), p.text("unit"), p.real("value"), {}, where(t)};
    for (const auto& other : m.controls)
      if (other.name == c.name) fail(t, fmt::format("control name '{}' is already used at {}", c.name, other.where.str()));
    const auto& gains = p.reals("gains");
    const auto& drives = p.texts("drives");
    if (!gains.empty() && gains.size() != drives.size())
      fail(t, fmt::format("control '{}': 'gains' has {} entries for {} drives (give one per drive, or none for all 1)", c.name, gains.size(),
                          drives.size()));
    std::vector<const InstanceInput*> instances = m.all_elements();
    for (const auto* k : m.all_constraints()) instances.push_back(k);
    for (std::size_t i = 0; i < drives.size(); ++i) {
      const std::string& text = drives[i];
      const std::string usage = "expected \"<element or constraint>.<key>\" or \"<name>.<key>[i]\"";
      ControlDrive d;
      d.gain = gains.empty() ? 1.0 : gains[i];
      const auto dot = text.find('.');
      if (dot == std::string::npos || dot == 0 || dot + 1 == text.size())
        fail(t, fmt::format("control '{}': drive '{}': {}", c.name, text, usage));
      d.instance = text.substr(0, dot);
      const auto entry = indexed_key(text.substr(dot + 1));
      if (!entry) fail(t, fmt::format("control '{}': drive '{}': {}", c.name, text, usage));
      d.key = entry->first, d.index = entry->second;
      if (d.instance == "global_frame") {  // the airframe's attitude (free-flight trim)
        if ((d.key != "pitch" && d.key != "roll") || d.index >= 0)
          fail(t, fmt::format("control '{}': drive '{}': the global frame's driven parameters are 'pitch' and 'roll'", c.name, text));
        c.drives.push_back(d);
        continue;
      }
      const InstanceInput* target = nullptr;
      std::vector<std::string> names;
      for (const auto* in : instances) {
        names.push_back(in->name);
        if (!drives_instance(d, *in)) continue;
        if (target && target->interface != in->interface)
          fail(t, fmt::format("control '{}': drive '{}': both an element and a constraint are named '{}'", c.name, text, d.instance));
        target = in;
      }
      if (!target) {
        const std::string near = closest_match(d.instance, names);
        fail(t, fmt::format("control '{}': drive '{}': no element or constraint is named '{}'{}", c.name, text, d.instance,
                            near.empty() ? "" : fmt::format("; did you mean '{}'?", near)));
      }
      const ParamSpec* s = nullptr;
      std::vector<std::string> keys;
      for (const auto& x : registry_.find(target->interface, target->type).decl.params) {
        if (x.type == ParamType::real || x.type == ParamType::reals) keys.push_back(x.name);
        if (x.name == d.key) s = &x;
      }
      if (!s || (s->type != ParamType::real && s->type != ParamType::reals)) {
        const std::string near = closest_match(d.key, keys);
        fail(t, fmt::format("control '{}': drive '{}': {} has no real parameter '{}'{}", c.name, text, target->describe(), d.key,
                            near.empty() ? "" : fmt::format("; did you mean '{}'?", near)));
      }
      if ((s->type == ParamType::reals) != (d.index >= 0))
        fail(t, fmt::format("control '{}': drive '{}': '{}' of {} is {}", c.name, text, d.key, target->describe(),
                            s->type == ParamType::reals ? "a list: name one element, e.g. '" + text + "[0]'" : "a single number: drop the index"));
      if (d.index >= 0 && static_cast<std::size_t>(d.index) >= target->params.reals(d.key).size())
        fail(t, fmt::format("control '{}': drive '{}': '{}' of {} has {} entries (indices from 0){}", c.name, text, d.key, target->describe(),
                            target->params.reals(d.key).size(),
                            target->params.given(d.key) ? "" : fmt::format("; write '{}' in full to drive one of its entries", d.key)));
      c.drives.push_back(d);
    }
    return c;
  }

  // Every driven parameter in its range at the controls' values (checked once all are read).
  void check_controls(const ModelInput& m) const {
    for (const auto* in : m.all_elements()) controlled_params(m, registry_, *in);
    for (const auto* in : m.all_constraints()) controlled_params(m, registry_, *in);
  }

 private:
  SourceLocation where(const toml::node& n) const {
    return {file_, static_cast<int>(n.source().begin.line), static_cast<int>(n.source().begin.column)};
  }

  [[noreturn]] void fail(const toml::node& n, const std::string& what) const {
    throw Error(fmt::format("{}: {}", where(n).str(), what));
  }

  std::string expect_string(const toml::node& n, const std::string& what) const {
    if (auto s = n.value<std::string>()) return *s;
    fail(n, fmt::format("{} must be a string", what));
  }

  void check_keys(const toml::table& t, const std::vector<std::string>& allowed, const std::string& context) const {
    for (const auto& [k, v] : t) {
      std::string key(k.str());
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string near = closest_match(key, allowed);
      fail(v, fmt::format("unknown key '{}' in {}{}", key, context, near.empty() ? "" : fmt::format("; did you mean '{}'?", near)));
    }
  }

  void for_each_table(const toml::node& n, const std::string& key, const std::function<void(const toml::table&, int)>& f) const {
    const auto* arr = n.as_array();
    if (!arr) fail(n, fmt::format("'{}' must be an array of tables ([[{}]])", key, key));
    int i = 0;
    for (const auto& item : *arr) {
      const auto* t = item.as_table();
      if (!t) fail(item, fmt::format("each entry of '{}' must be a table", key));
      f(*t, i++);
    }
  }

  // A default name ("joint_1") another group already gave one of its instances is prefixed with
  // this group's name ("tail_rotor_joint_1"): two rotors written alike need no names to be told apart.
  void distinct_default_name(InstanceInput& in, const std::string& group) {
    if (!default_names_[in.interface].insert(in.name).second) {
      in.name = group + "_" + in.name;
      default_names_[in.interface].insert(in.name);
    }
  }
  std::map<std::string, std::set<std::string>> default_names_;  // by interface

  GroupInput read_group(const toml::table& t, const std::string& level, const std::string& name, const std::string& kind,
                        const std::string& path, const std::vector<std::string>& keys) {
    GroupInput g;
    g.level = level, g.name = name, g.kind = kind, g.path = path;
    if (auto n = t["nodes"])
      for_each_table(*n.node(), "nodes", [&](const toml::table& nt, int) { g.nodes.push_back(read_node(nt, path)); });
    if (auto e = t["elements"])
      for_each_table(*e.node(), "elements", [&](const toml::table& et, int i) {
        g.elements.push_back(read_instance(et, "element", i, "elements"));
        g.elements.back().group = path;
        if (!et.contains("name")) distinct_default_name(g.elements.back(), g.name);
      });
    if (auto c = t["constraints"])
      for_each_table(*c.node(), "constraints", [&](const toml::table& ct, int i) {
        g.constraints.push_back(read_instance(ct, "constraint", i, "constraints"));
        g.constraints.back().group = path;
        if (!ct.contains("name")) distinct_default_name(g.constraints.back(), g.name);
      });
    std::string child_key = level == "vehicle" ? "subsystems" : level == "subsystem" ? "primitives" : "";
    if (!child_key.empty())
      if (auto s = t[child_key]) {
        for_each_table(*s.node(), child_key, [&](const toml::table& st, int) {
          std::vector<std::string> child_keys = {"name", "nodes", "elements", "constraints"};
          if (child_key == "subsystems") child_keys.push_back("kind"), child_keys.push_back("primitives"), child_keys.push_back("aero");
          auto nm = st["name"];
          std::string child_kind;
          if (child_key == "subsystems") {
            child_kind = "generic";
            if (auto k = st["kind"]) {
              child_kind = expect_string(*k.node(), "kind");
              static const std::vector<std::string> kinds = {"fuselage", "rotor", "control", "generic"};
              if (std::find(kinds.begin(), kinds.end(), child_kind) == kinds.end())
                fail(*k.node(), fmt::format("subsystem kind '{}' is not one of fuselage, rotor, control, generic", child_kind));
            }
          }
          Params rotor;
          if (child_kind == "rotor")
            rotor = read_params(st, rotor_spec(), child_keys, "a rotor subsystem");
          else
            check_keys(st, child_keys, fmt::format("a [[{}]] table", child_key));
          if (!nm) fail(st, fmt::format("a [[{}]] table needs a 'name'", child_key));
          std::string child_name = expect_string(*nm.node(), "name");
          g.children.push_back(read_group(st, child_key == "subsystems" ? "subsystem" : "primitive", child_name, child_kind,
                                          path + "/" + child_name, child_keys));
          if (child_kind == "rotor") {
            g.children.back().rotor_params = rotor;
            g.children.back().where = where(st);
          }
        });
      }
    (void)keys;
    return g;
  }

  NodeInput read_node(const toml::table& t, const std::string& group) {
    Params p = read_params(t, node_spec(), {}, "a node");
    NodeInput n;
    n.info.name = p.text("name");
    n.info.kind = p.text("kind") == "scalar" ? NodeKind::scalar : NodeKind::six_dof;
    const auto& x = p.reals("position");
    n.info.position = Eigen::Vector3d(x[0], x[1], x[2]);
    n.info.frame = p.text("frame");
    n.where = where(t);
    n.group = group;
    return n;
  }

  InstanceInput read_instance(const toml::table& t, const std::string& interface, int index, const std::string& key) {
    InstanceInput in;
    in.interface = interface;
    in.where = where(t);
    auto type = t["type"];
    if (!type) fail(t, fmt::format("each [[{}]] table needs a 'type'", key));
    in.type = expect_string(*type.node(), "type");
    const ModelInfo* info = nullptr;
    try {
      info = &registry_.find(interface, in.type);
    } catch (const Error& e) {
      fail(*type.node(), e.what());
    }
    in.type = info->decl.name;  // aliases resolve to the registered name
    if (!info->decl.deprecated.empty())
      spdlog::warn("{}: {} '{}' is deprecated: {}", in.where.str(), interface, in.type, info->decl.deprecated);
    in.name = fmt::format("{}_{}", in.type, index + 1);
    if (auto n = t["name"]) in.name = expect_string(*n.node(), "name");
    // A key the model no longer takes: its sentence (a key a sweep set has no line: the table's).
    for (const auto& [key, why] : info->decl.removed)
      if (const toml::node* v = t.get(key))
        fail(v->source().begin.line > 0 ? *v : static_cast<const toml::node&>(t),
             fmt::format("{}: '{}' is no longer a parameter: {}", in.describe(), key, why));
    in.params = read_params(t, info->decl.params, {"type", "name"}, in.describe());
    for (const auto& [k, v] : t) in.key_where[std::string(k.str())] = where(v);
    return in;
  }

  Params read_params(const toml::table& t, const ParamList& spec, const std::vector<std::string>& reserved,
                     const std::string& context) const {
    return rk::read_params(t, spec, reserved, context, file_);
  }

  // Rotor subsystems: everything in them lives in the rotor's frame; the blade primitive is
  // replicated for every blade with node and instance names suffixed _b1.._bN, positions rotated
  // to the blade's azimuth, and each copy's DOFs and instances in the blade's own axes (so every
  // blade element sees the reference blade's geometry). String parameter values that name a blade
  // node are renamed to that blade's copy.
  void expand_rotors(ModelInput& m) const {
    for (auto& sub : m.vehicle.children) {
      if (sub.kind != "rotor") continue;
      const Params& p = sub.rotor_params;
      RotorInput r{sub.name, p.integer("blades"), p.real("omega"), p.text("direction") == "cw" ? -1 : 1, p.real("azimuth0"), p.text("blade")};
      r.hub_position = Eigen::Vector3d(p.reals("hub_position").data());
      r.shaft_axis = Eigen::Vector3d(p.reals("shaft_axis").data());
      if (r.shaft_axis.norm() == 0.0) throw Error(fmt::format("{}: rotor '{}': 'shaft_axis' must not be the zero vector", sub.where.str(), sub.name));
      r.shaft_axis.normalize();
      std::function<void(GroupInput&)> in_frame = [&](GroupInput& g) {
        for (auto& n : g.nodes) n.info.frame = sub.name;
        for (auto& e : g.elements) e.frame = sub.name;
        for (auto& c : g.constraints) c.frame = sub.name;
        for (auto& c : g.children) in_frame(c);
      };
      in_frame(sub);
      GroupInput* blade = nullptr;
      for (auto& c : sub.children)
        if (c.name == r.blade_primitive) blade = &c;
      if (!blade) {
        if (r.blades > 1)
          throw Error(fmt::format("{}: rotor '{}' has {} blades but no primitive named '{}' to replicate", sub.where.str(), sub.name, r.blades,
                                  r.blade_primitive));
        m.rotors.push_back(r);
        continue;
      }
      blade->replicated = true;
      std::set<std::string> blade_nodes;
      std::function<void(const GroupInput&)> collect = [&](const GroupInput& g) {
        for (const auto& n : g.nodes) blade_nodes.insert(n.info.name);
        for (const auto& c : g.children) collect(c);
      };
      collect(*blade);
      for (long k = 0; k < r.blades; ++k) {
        const double angle = r.direction * (r.azimuth0 + 2 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(r.blades));
        const std::string suffix = fmt::format("_b{}", k + 1);
        const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        auto rename = [&](const std::string& n) { return blade_nodes.count(n) ? n + suffix : n; };
        auto copy_instance = [&](InstanceInput e) {
          // Only parameters declared as node names (rk::node_name, rk::node_names) name nodes.
          std::set<std::string> node_params;
          for (const auto& spec : registry_.find(e.interface, e.type).decl.params)
            if (spec.refers == ParamRef::node) node_params.insert(spec.name);
          std::map<std::string, ParamValue> values;
          std::map<std::string, bool> given;
          for (const auto& [key, v] : e.params.values()) {
            ParamValue nv = v;
            if (node_params.count(key)) {
              if (auto s = std::get_if<std::string>(&nv)) *s = rename(*s);
              if (auto t = std::get_if<std::vector<std::string>>(&nv))
                for (auto& s : *t) s = rename(s);
            }
            values[key] = std::move(nv);
            given[key] = e.params.given(key);
          }
          e.params = Params(std::move(values), std::move(given));
          e.name += suffix;
          e.axes_angle = angle;
          e.blade = static_cast<int>(k);
          return e;
        };
        std::function<GroupInput(const GroupInput&)> copy = [&](const GroupInput& g) {
          GroupInput c = g;
          c.path = g.path + suffix;
          c.replicated = false;
          for (auto& n : c.nodes) {
            n.local = n.info.name;
            n.info.name += suffix;
            n.info.position = R * n.info.position;
            n.axes_angle = angle;
            n.blade = static_cast<int>(k);
            n.group = c.path;
          }
          for (auto& e : c.elements) e = copy_instance(e), e.group = c.path;
          for (auto& e : c.constraints) e = copy_instance(e), e.group = c.path;
          for (auto& ch : c.children) ch = copy(ch);
          return c;
        };
        sub.blades.push_back(copy(*blade));
      }
      m.rotors.push_back(r);
    }
  }

  // Names unique; elements reference defined nodes.
  void check_references(const ModelInput& m) const {
    std::map<std::string, const NodeInput*> nodes;
    for (const auto* n : m.all_nodes()) {
      if (auto [it, fresh] = nodes.emplace(n->info.name, n); !fresh)
        throw Error(fmt::format("{}: node '{}' is already defined at {}", n->where.str(), n->info.name, it->second->where.str()));
    }
    auto check_unique = [](const std::vector<const InstanceInput*>& list) {
      std::map<std::string, const InstanceInput*> seen;
      for (const auto* e : list)
        if (auto [it, fresh] = seen.emplace(e->name, e); !fresh)
          throw Error(fmt::format("{}: {} name '{}' is already used at {}", e->where.str(), e->interface, e->name, it->second->where.str()));
    };
    check_unique(m.all_elements());
    check_unique(m.all_constraints());
    std::vector<const InstanceInput*> analyses;
    for (const auto& a : m.analyses) analyses.push_back(&a);
    check_unique(analyses);
    // Every value of a node-name parameter names a node of the model.
    std::vector<std::string> names;
    for (const auto& [name, _] : nodes) names.push_back(name);
    auto check_nodes = [&](const std::vector<const InstanceInput*>& list) {
      for (const auto* in : list)
        for (const auto& spec : registry_.find(in->interface, in->type).decl.params) {
          if (spec.refers != ParamRef::node) continue;
          std::vector<std::string> values;
          if (spec.type == ParamType::texts)
            values = in->params.texts(spec.name);
          else
            values = {in->params.text(spec.name)};
          for (const auto& v : values)
            if (!v.empty() && nodes.count(v) == 0) {
              const std::string near = closest_match(v, names);
              throw Error(fmt::format("{}: {}: '{}' names node '{}', which the model does not define{}", in->where_of(spec.name).str(),
                                      in->describe(), spec.name, v, near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
            }
        }
    };
    check_nodes(m.all_elements());
    check_nodes(m.all_constraints());
    check_nodes(analyses);
  }

  std::string file_;
  fs::path folder_;
  Registry& registry_;
  PluginLoader& loader_;
};

// Depth first over the model as built: a rotor's replicated blade primitive is visited through
// its copies.
template <class F>
void walk(const GroupInput& g, F&& f) {
  f(g);
  for (const auto& c : g.children)
    if (!c.replicated) walk(c, f);
  for (const auto& b : g.blades) walk(b, f);
}

}  // namespace

std::vector<const NodeInput*> ModelInput::all_nodes() const {
  std::vector<const NodeInput*> out;
  walk(vehicle, [&](const GroupInput& g) { for (const auto& n : g.nodes) out.push_back(&n); });
  return out;
}
std::vector<const InstanceInput*> ModelInput::all_elements() const {
  std::vector<const InstanceInput*> out;
  walk(vehicle, [&](const GroupInput& g) { for (const auto& e : g.elements) out.push_back(&e); });
  return out;
}
std::vector<const InstanceInput*> ModelInput::all_constraints() const {
  std::vector<const InstanceInput*> out;
  walk(vehicle, [&](const GroupInput& g) { for (const auto& c : g.constraints) out.push_back(&c); });
  return out;
}

ModelInput read_model_text(const std::string& text, const std::string& source_name, const fs::path& folder, Registry& registry,
                           PluginLoader& loader, const ParameterOverride* override_value) {
  Reader reader(source_name, folder, registry, loader);
  ModelInput m = reader.read(text, override_value);
  m.file = source_name;
  return m;
}

ModelInput read_model_text(const std::string& text, const std::string& source_name, const fs::path& folder, Registry& registry,
                           PluginLoader& loader, const std::vector<ParameterOverride>& overrides) {
  Reader reader(source_name, folder, registry, loader);
  ModelInput m = reader.read(text, overrides);
  m.file = source_name;
  return m;
}

ModelInput read_model(const fs::path& file, Registry& registry, PluginLoader& loader, const ParameterOverride* override_value) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open the model file (does it exist and is it readable?)", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  ModelInput m = read_model_text(ss.str(), file.string(), folder, registry, loader, override_value);
  m.file = file;
  return m;
}

std::string ControlDrive::text() const {
  return index < 0 ? instance + "." + key : fmt::format("{}.{}[{}]", instance, key, index);
}

Params controlled_params(const ModelInput& m, const Registry& registry, const InstanceInput& in, const std::vector<double>* values) {
  std::optional<std::map<std::string, ParamValue>> changed;
  std::map<std::string, std::string> by;  // driven key -> the control that last set it (for messages)
  for (std::size_t c = 0; c < m.controls.size(); ++c) {
    const ControlInput& control = m.controls[c];
    const double u = values ? (*values)[c] : control.value;
    for (const auto& d : control.drives) {
      if (!drives_instance(d, in)) continue;
      if (!changed) changed = in.params.values();
      ParamValue& v = changed->at(d.key);
      if (d.index < 0)
        std::get<double>(v) += d.gain * u;
      else
        std::get<std::vector<double>>(v).at(static_cast<std::size_t>(d.index)) += d.gain * u;
      by[d.key] = fmt::format("{}: control '{}' = {}{}", control.where.str(), control.name, u, control.unit == "1" ? "" : " " + control.unit);
    }
  }
  if (!changed) return in.params;
  for (const auto& s : registry.find(in.interface, in.type).decl.params)
    if (auto it = by.find(s.name); it != by.end())
      if (const std::string why = s.violation(changed->at(s.name)); !why.empty())
        throw Error(fmt::format("{} drives '{}' of {} out of its range: {}", it->second, s.name, in.describe(), why));
  std::map<std::string, bool> given;
  for (const auto& [k, v] : in.params.values()) given[k] = in.params.given(k);
  return Params(std::move(*changed), std::move(given));
}

Eigen::Matrix3d GlobalFrameInput::axes() const {
  return (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
}

GlobalFrameInput controlled_global_frame(const ModelInput& m, const std::vector<double>* values) {
  GlobalFrameInput g = m.global_frame;
  for (std::size_t c = 0; c < m.controls.size(); ++c)
    for (const auto& d : m.controls[c].drives)
      if (d.instance == "global_frame") (d.key == "pitch" ? g.pitch : g.roll) += d.gain * (values ? (*values)[c] : m.controls[c].value);
  return g;
}

namespace {

void write_instance(std::ostringstream& out, const std::string& table, const InstanceInput& in) {
  out << "\n[[" << table << "]]\ntype = \"" << in.type << "\"\nname = \"" << in.name << "\"\n";
  for (const auto& [k, v] : in.params.values()) out << k << " = " << to_toml(v) << (in.params.given(k) ? "" : "  # default") << "\n";
}

void write_group(std::ostringstream& out, const GroupInput& g, const std::string& prefix, const ModelInput& m) {
  auto key = [&](const std::string& k) { return prefix.empty() ? k : prefix + "." + k; };
  for (const auto& n : g.nodes) {
    out << "\n[[" << key("nodes") << "]]\nname = \"" << n.info.name << "\"\nposition = "
        << to_toml(std::vector<double>{n.info.position.x(), n.info.position.y(), n.info.position.z()}) << "\nkind = \""
        << (n.info.kind == NodeKind::scalar ? "scalar" : "six_dof") << "\"\n";
    // A rotor subsystem's nodes are in its frame by being there; only global nodes say so.
    if (n.info.frame == "global") out << "frame = \"global\"\n";
  }
  for (const auto& e : g.elements) write_instance(out, key("elements"), e);
  for (const auto& c : g.constraints) write_instance(out, key("constraints"), c);
  std::string child = g.level == "vehicle" ? "subsystems" : "primitives";
  for (const auto& c : g.children) {
    out << "\n[[" << key(child) << "]]\nname = \"" << c.name << "\"\n";
    if (c.level == "subsystem") out << "kind = \"" << c.kind << "\"\n";
    if (c.kind == "rotor")
      for (const auto& [k, v] : c.rotor_params.values()) out << k << " = " << to_toml(v) << (c.rotor_params.given(k) ? "" : "  # default") << "\n";
    write_group(out, c, key(child), m);
    if (c.level != "subsystem") continue;
    for (const auto& a : m.aero_tables) {
      if (a.subsystem != c.name) continue;
      out << "\n[[" << key(child) << ".aero]]\n";
      // Defaults as comments: some keys must stay unset (a rotor blade's axes are the rotor's).
      for (const auto& [k, v] : a.params.values()) out << (a.params.given(k) ? "" : "# ") << k << " = " << to_toml(v) << (a.params.given(k) ? "" : "  (default)") << "\n";
      if (!a.airloads_type.empty()) {
        out << "airloads = { type = " << to_toml(a.airloads_type);
        for (const auto& [k, v] : a.airloads_params.values()) out << ", " << k << " = " << to_toml(v);
        out << " }\n";
      }
      if (!a.inflow_type.empty()) {
        out << "inflow = { type = " << to_toml(a.inflow_type) << ", time_constant = " << to_toml(a.inflow_time_constant);
        for (const auto& [k, v] : a.inflow_params.values()) out << ", " << k << " = " << to_toml(v);
        out << " }\n";
      }
    }
  }
}

}  // namespace

std::string export_model(const ModelInput& m) {
  std::ostringstream out;
  out << "# Fully resolved input written by rotorkit export (every default filled in).\n";
  out << "# source: " << m.file.string() << " (fnv1a64 " << m.input_hash << ")\n";
  if (!m.title.empty()) out << "title = " << to_toml(m.title) << "\n";
  if (!m.plugins.empty()) out << "plugins = " << to_toml(m.plugins) << "\n";
  auto vec = [](const Eigen::Vector3d& v) { return to_toml(std::vector<double>{v.x(), v.y(), v.z()}); };
  const auto& g = m.global_frame;
  if (!g.velocity.isZero(0) || !g.angular_rate.isZero(0) || !g.gravity.isZero(0) || g.roll != 0 || g.pitch != 0)
    out << "global_frame = { velocity = " << vec(g.velocity) << ", angular_rate = " << vec(g.angular_rate) << ", gravity = " << vec(g.gravity)
        << ", roll = " << to_toml(g.roll) << ", pitch = " << to_toml(g.pitch) << " }\n";
  write_group(out, m.vehicle, "", m);
  for (const auto& a : m.analyses) write_instance(out, "analyses", a);
  for (const auto& c : m.controls) {
    std::vector<std::string> drives;
    std::vector<double> gains;
    for (const auto& d : c.drives) drives.push_back(d.text()), gains.push_back(d.gain);
    out << "\n[[controls]]\nname = " << to_toml(c.name) << "\nunit = " << to_toml(c.unit) << "\nvalue = " << to_toml(c.value)
        << "\ndrives = " << to_toml(drives) << "\ngains = " << to_toml(gains) << "\n";
  }
  if (m.table_format != "csv") out << "\n[output]\nformat = " << to_toml(m.table_format) << "\n";
  if (m.sweep)
    out << "\n[sweep]\nparameter = " << to_toml(m.sweep->parameter) << "\nvalues = " << to_toml(m.sweep->values)
        << "\ncontinuation = " << (m.sweep->continuation ? "true" : "false") << "\n";
  return out.str();
}

std::string toml_template(const std::string& interface, const std::string& type, const ParamList& spec) {
  static const std::map<std::string, std::string> table = {{"element", "elements"}, {"constraint", "constraints"},
                                                           {"analysis", "analyses"}};
  std::ostringstream out;
  if (interface == "airloads" || interface == "inflow") {
    // Reached from a model as an inline table of an aero table, not as a table of its own.
    out << (interface == "airloads" ? "# in a [[subsystems.aero]] table (the section driver `rotorkit airfoil` takes the same keys as an [[airloads]] table):\n"
                                    : "# in a rotor's [[subsystems.aero]] table (time_constant = tau, s, lags a model without states):\n");
    out << interface << " = { type = \"" << type << "\"";
    for (const auto& s : spec)
      if (!s.required()) out << ", " << s.name << " = " << to_toml(*s.default_value);
    out << " }\n";
    for (const auto& s : spec) {
      std::string range = s.range_text();
      out << "# " << s.name << (s.required() ? " (required)" : "") << ": " << s.doc << " [" << s.type_text()
          << (s.unit.empty() ? "" : ", " + s.unit) << (range.empty() ? "" : ", " + range) << "]\n";
    }
    return out.str();
  }
  auto t = table.find(interface);
  out << "[[" << (t != table.end() ? t->second : interface) << "]]\ntype = \"" << type << "\"\nname = \"my_" << type << "\"\n";
  for (const auto& s : spec) {
    std::string range = s.range_text();
    out << "# " << s.doc << " [" << s.type_text() << (s.unit.empty() ? "" : ", " + s.unit) << (range.empty() ? "" : ", " + range)
        << "]\n";
    if (s.required())
      out << s.name << " = # required\n";
    else
      out << s.name << " = " << to_toml(*s.default_value) << "\n";
  }
  return out.str();
}

}  // namespace rk

// The aerodynamic model's input. Each [[subsystems.aero]] table is one component (a blade, a wing
// half, a body) attached to a primitive of its subsystem; tables naming the same supercomponent
// (default: the subsystem's name) are its components. A rotor subsystem's blade component is
// replicated for every blade like the blade primitive (names _b1.._bN, the blade's own axes).
// Segments are given by their edges along the span (or a span and a count of equal segments);
// chord, twist and the chordwise offsets by one value, one per station of a table (interpolated
// linearly) or one per segment. Each ACP is linked to the primitive's line of six-DOF nodes.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "aero_input.hpp"
#include "rotorkit/error.hpp"
#include "rotorkit/kernel/toml_params.hpp"
#include "rotorkit/registry.hpp"

namespace rk {

namespace {

using Reals = std::vector<double>;

const ParamList& aero_spec() {
  static const ParamList spec = {
      text("name", "component name (rotor blades get _b1.._bN); default: the primitive's name").def(std::string()),
      text("supercomponent", "the supercomponent it belongs to (tables naming the same one are its components); default: the subsystem's name")
          .def(std::string()),
      text("kind", "rotor (a rotor subsystem's blade, replicated per blade; the default there), wing (the default elsewhere) or aerobody")
          .def(std::string()),
      text("primitive", "the primitive of this subsystem the component is attached to"),
      node_names("nodes", "six-DOF nodes of the primitive forming its structural line (default: all of them; coincident ones: the last written)")
          .def(std::vector<std::string>{}),
      text("link", "interpolate: an ACP moves with the node line's point at its span position; nearest: rigidly with the nearest node")
          .one_of({"interpolate", "nearest"})
          .def(std::string("interpolate")),
      reals("edges", "m", "segment boundaries along the span, increasing (or give span and count)").def(Reals{}),
      reals("span", "m", "first and last segment boundary (with count)").def(Reals{}),
      integer("count", "1", "number of equal segments over span").min(0).def(0L),
      real("acp", "1", "ACP position in each segment, as a fraction of its width from the inboard edge").min(0.0).max(1.0).def(0.5),
      reals("stations", "m", "span positions of the chord, twist and offset tables (empty: one value, or one per segment)").def(Reals{}),
      reals("chord", "m", "chord: one value, one per station or one per segment"),
      reals("twist", "rad", "built-in pitch, nose-up: one value, one per station or one per segment").def(Reals{0.0}),
      reals("ea_offset", "m", "elastic axis ahead of the structural node line (chordwise): one value, one per station or one per segment")
          .def(Reals{0.0}),
      reals("qc_offset", "m", "quarter chord ahead of the elastic axis (chordwise): one value, one per station or one per segment")
          .def(Reals{0.0}),
      reals("span_axis", "1", "wings and bodies: span direction (component x) in the frame's axes").size(3).def(Reals{0, 1, 0}),
      reals("up_axis", "1", "wings and bodies: 'up' direction (component z, made normal to the span) in the frame's axes").size(3).def(Reals{0, 0, 1}),
      reals("leading_edge_axis", "1", "wings and bodies: direction the leading edge faces, in the frame's axes").size(3).def(Reals{-1, 0, 0}),
      reals("origin", "m", "wings and bodies: the point of span position 0, in the frame's axes").size(3).def(Reals{0, 0, 0}),
      real("air_density", "kg/m^3", "air density at the supercomponent").positive().def(1.225),
      real("speed_of_sound", "m/s", "speed of sound at the supercomponent").positive().def(340.3),
  };
  return spec;
}

class AeroReader {
 public:
  AeroReader(ModelInput& m, const Registry& registry, const std::string& file) : m_(m), registry_(registry), file_(file) {
    for (const auto* n : m.all_nodes()) nodes_[n->info.name] = n;
  }

  void component(const toml::table& t, const GroupInput& sub) {
    const Params p = rk::read_params(t, aero_spec(), {"airloads", "inflow"}, fmt::format("an aero table of subsystem '{}'", sub.name), file_);
    m_.aero_tables.push_back({sub.name, p, {}, {}, {}, {}, 0.0});
    const std::string prim_name = p.text("primitive");
    const GroupInput* prim = nullptr;
    std::vector<std::string> prims;
    for (const auto& c : sub.children) {
      prims.push_back(c.name);
      if (c.name == prim_name) prim = &c;
    }
    const std::string name = p.text("name").empty() ? prim_name : p.text("name");
    const std::string ctx = fmt::format("{}: aero component '{}'", where(t), name);
    if (!prim) {
      const std::string near = closest_match(prim_name, prims);
      throw Error(fmt::format("{}: subsystem '{}' has no primitive named '{}'{}", ctx, sub.name, prim_name,
                              near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
    }
    std::string kind = p.text("kind");
    if (kind.empty()) kind = sub.kind == "rotor" && prim->replicated ? "rotor" : "wing";
    if (kind != "rotor" && kind != "wing" && kind != "aerobody")
      throw Error(fmt::format("{}: kind '{}' is not one of rotor, wing, aerobody", ctx, kind));
    if ((kind == "rotor") != (sub.kind == "rotor" && prim->replicated))
      throw Error(fmt::format("{}: kind 'rotor' belongs to a rotor subsystem's blade primitive, and that primitive only carries kind 'rotor'", ctx));

    // Component axes and origin of the reference (for a rotor: blade 1 before its azimuth turn).
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    int lead = 1;
    const RotorInput* rotor = nullptr;
    for (const auto& r : m_.rotors)
      if (r.name == sub.name) rotor = &r;
    if (kind == "rotor") {
      for (const char* key : {"span_axis", "up_axis", "leading_edge_axis", "origin"})
        if (p.given(key)) throw Error(fmt::format("{}: '{}' is set by the rotor for its blades (x along the blade, z along the shaft)", ctx, key));
      lead = rotor->direction;
    } else {
      const Eigen::Vector3d x(p.reals("span_axis").data()), up(p.reals("up_axis").data()), le(p.reals("leading_edge_axis").data());
      origin = Eigen::Vector3d(p.reals("origin").data());
      if (x.norm() == 0.0) throw Error(fmt::format("{}: 'span_axis' must not be the zero vector", ctx));
      A.col(0) = x.normalized();
      Eigen::Vector3d z = up - up.dot(A.col(0)) * A.col(0);
      if (z.norm() < 1e-6 * up.norm() || up.norm() == 0.0) throw Error(fmt::format("{}: 'up_axis' must not be parallel to 'span_axis'", ctx));
      A.col(2) = z.normalized();
      A.col(1) = A.col(2).cross(A.col(0));
      const double s = le.norm() > 0.0 ? le.normalized().dot(A.col(1)) : 0.0;
      if (std::abs(s) < 0.5) throw Error(fmt::format("{}: 'leading_edge_axis' must point along the chord (normal to the span and 'up' axes)", ctx));
      lead = s > 0.0 ? 1 : -1;
    }

    // The structural line: six-DOF nodes sorted by span position.
    struct Station {
      std::string name;
      double s;
    };
    std::vector<Station> line;
    auto span_of = [&](const NodeInput& n) { return (n.info.position - origin).dot(A.col(0)); };
    auto six_dof = [&](const NodeInput& n) { return n.info.kind == NodeKind::six_dof; };
    if (p.texts("nodes").empty()) {
      for (const auto& n : prim->nodes)
        if (six_dof(n)) line.push_back({n.info.name, span_of(n)});
    } else {
      std::vector<std::string> names;
      for (const auto& n : prim->nodes) names.push_back(n.info.name);
      for (const auto& want : p.texts("nodes")) {
        auto it = std::find_if(prim->nodes.begin(), prim->nodes.end(), [&](const NodeInput& n) { return n.info.name == want; });
        if (it == prim->nodes.end()) {
          const std::string near = closest_match(want, names);
          throw Error(fmt::format("{}: primitive '{}' has no node named '{}'{}", ctx, prim_name, want,
                                  near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
        }
        if (!six_dof(*it)) throw Error(fmt::format("{}: node '{}' is a scalar node; the structural line needs six-DOF nodes", ctx, want));
        line.push_back({want, span_of(*it)});
      }
    }
    if (line.empty()) throw Error(fmt::format("{}: primitive '{}' has no six-DOF node to attach the aerodynamics to", ctx, prim_name));
    std::stable_sort(line.begin(), line.end(), [](const Station& a, const Station& b) { return a.s < b.s; });
    std::vector<Station> unique;
    for (std::size_t i = 0; i < line.size(); ++i)
      if (i + 1 == line.size() || std::abs(line[i + 1].s - line[i].s) > 1e-12 * (1.0 + std::abs(line[i].s))) unique.push_back(line[i]);
    line = unique;
    const bool interpolate = p.text("link") == "interpolate";
    if (interpolate && line.size() < 2)
      throw Error(fmt::format("{}: the structural line of primitive '{}' has one node; use link = \"nearest\"", ctx, prim_name));

    // Segment edges.
    Reals edges = p.reals("edges");
    const Reals& span = p.reals("span");
    const long count = p.integer("count");
    if (!edges.empty() && (!span.empty() || count > 0)) throw Error(fmt::format("{}: give either 'edges' or 'span' and 'count', not both", ctx));
    if (edges.empty()) {
      if (span.size() != 2 || count < 1) throw Error(fmt::format("{}: give the segments as 'edges' or as 'span' = [start, end] and 'count'", ctx));
      for (long i = 0; i <= count; ++i) edges.push_back(span[0] + (span[1] - span[0]) * static_cast<double>(i) / static_cast<double>(count));
    }
    if (edges.size() < 2) throw Error(fmt::format("{}: 'edges' needs at least two values (one segment)", ctx));
    for (std::size_t i = 1; i < edges.size(); ++i)
      if (!(edges[i] > edges[i - 1])) throw Error(fmt::format("{}: segment edges must increase ({} m follows {} m)", ctx, edges[i], edges[i - 1]));
    const int nseg = static_cast<int>(edges.size()) - 1;
    const double lo = line.front().s, hi = line.back().s, tol = 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi)});
    // A rigid ("nearest") link carries its ACP with the node's rotation wherever it is; an
    // interpolated one must lie on the node line.
    for (int k = 0; k < nseg && interpolate; ++k)
      if (edges[k] < lo - tol || edges[k + 1] > hi + tol)
        throw Error(fmt::format("{}: segment {} ({} .. {} m) lies outside the span of primitive '{}' ({} .. {} m)", ctx, k + 1, edges[k],
                                edges[k + 1], prim_name, lo, hi));

    // Distributions.
    const Reals& stations = p.reals("stations");
    for (std::size_t i = 1; i < stations.size(); ++i)
      if (!(stations[i] > stations[i - 1])) throw Error(fmt::format("{}: 'stations' must increase ({} m follows {} m)", ctx, stations[i], stations[i - 1]));
    auto value = [&](const std::string& key, int segment, double r) {
      const Reals& v = p.reals(key);
      if (v.size() == 1) return v[0];
      if (!stations.empty() && v.size() == stations.size()) {
        if (r < stations.front() - tol || r > stations.back() + tol)
          throw Error(fmt::format("{}: the ACP of segment {} (r = {} m) is outside the stations ({} .. {} m) of '{}'", ctx, segment + 1, r,
                                  stations.front(), stations.back(), key));
        auto it = std::upper_bound(stations.begin(), stations.end(), r);
        const std::size_t j = std::clamp<std::size_t>(static_cast<std::size_t>(it - stations.begin()), 1, stations.size() - 1);
        const double e = std::clamp((r - stations[j - 1]) / (stations[j] - stations[j - 1]), 0.0, 1.0);
        return (1 - e) * v[j - 1] + e * v[j];
      }
      if (stations.empty() && static_cast<int>(v.size()) == nseg) return v[static_cast<std::size_t>(segment)];
      throw Error(fmt::format("{}: '{}' has {} values; give one, one per station ({}) or one per segment ({})", ctx, key, v.size(),
                              stations.size(), nseg));
    };
    for (std::size_t i = 0; i < p.reals("chord").size(); ++i)
      if (!(p.reals("chord")[i] > 0.0)) throw Error(fmt::format("{}: chord value {} is {} m; a chord must be positive", ctx, i + 1, p.reals("chord")[i]));

    AeroComponent ref;
    ref.name = name, ref.primitive = prim_name, ref.axes = A, ref.origin = origin, ref.lead = lead;
    const double acp_at = p.real("acp");
    for (int k = 0; k < nseg; ++k) {
      Aerosegment seg;
      seg.index = k, seg.r_start = edges[k], seg.r_end = edges[k + 1];
      AeroComputationPoint& acp = seg.acp;
      acp.r = edges[k] + acp_at * (edges[k + 1] - edges[k]);
      acp.chord = value("chord", k, acp.r), acp.twist = value("twist", k, acp.r);
      acp.ea_offset = value("ea_offset", k, acp.r), acp.qc_offset = value("qc_offset", k, acp.r);
      StructuralLink& link = acp.link;
      if (interpolate) {
        std::size_t j = 1;
        while (j + 1 < line.size() && line[j].s < acp.r) ++j;
        link.node_a = line[j - 1].name, link.node_b = line[j].name;
        link.eta = std::clamp((acp.r - line[j - 1].s) / (line[j].s - line[j - 1].s), 0.0, 1.0);
      } else {
        std::size_t j = 0;
        for (std::size_t i = 1; i < line.size(); ++i)
          if (std::abs(line[i].s - acp.r) < std::abs(line[j].s - acp.r)) j = i;
        link.node_a = link.node_b = line[j].name;
        link.offset = (acp.r - line[j].s) * A.col(0);
      }
      ref.segments.push_back(seg);
    }

    Supercomponent& sc = supercomponent(t, p, sub, kind, ctx, rotor);
    auto add = [&](AeroComponent c) {
      for (const auto& other : sc.components)
        if (other.name == c.name) throw Error(fmt::format("{}: supercomponent '{}' already has a component named '{}'", ctx, sc.name, c.name));
      for (auto& s : c.segments) {
        s.acp.link.axes_a = nodes_.at(s.acp.link.node_a)->axes_angle;
        s.acp.link.axes_b = nodes_.at(s.acp.link.node_b)->axes_angle;
        if (kind == "rotor") sc.radius = std::max(sc.radius, s.r_end);
      }
      sc.components.push_back(std::move(c));
    };
    if (kind != "rotor") {
      add(ref);
      return;
    }
    for (long k = 0; k < rotor->blades; ++k) {
      const std::string suffix = fmt::format("_b{}", k + 1);
      AeroComponent c = ref;
      c.name += suffix, c.primitive += suffix, c.blade = static_cast<int>(k);
      c.azimuth_offset = rotor->azimuth0 + 2 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(rotor->blades);
      const Eigen::Matrix3d Rk = Eigen::AngleAxisd(rotor->direction * c.azimuth_offset, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      c.axes = Rk * ref.axes;
      for (auto& s : c.segments) {
        s.acp.link.node_a += suffix, s.acp.link.node_b += suffix;
        s.acp.link.offset = Rk * s.acp.link.offset;
      }
      add(std::move(c));
    }
  }

 private:
  std::string where(const toml::node& n) const {
    return SourceLocation{file_, static_cast<int>(n.source().begin.line), static_cast<int>(n.source().begin.column)}.str();
  }

  // The supercomponent this table belongs to: new, or an earlier one it must agree with.
  Supercomponent& supercomponent(const toml::table& t, const Params& p, const GroupInput& sub, const std::string& kind, const std::string& ctx,
                                 const RotorInput* rotor) {
    const std::string name = p.text("supercomponent").empty() ? sub.name : p.text("supercomponent");
    Supercomponent* sc = nullptr;
    std::size_t index = 0;
    for (std::size_t i = 0; i < m_.aero.supercomponents.size(); ++i)
      if (m_.aero.supercomponents[i].name == name) sc = &m_.aero.supercomponents[i], index = i;
    const bool fresh = sc == nullptr;
    if (fresh) {
      sc = &m_.aero.supercomponents.emplace_back();
      m_.aero_airloads.emplace_back();
      m_.aero_inflow.emplace_back();
      index = m_.aero.supercomponents.size() - 1;
      sc->name = name, sc->subsystem = sub.name;
      sc->kind = kind == "rotor" ? AeroKind::rotor : kind == "wing" ? AeroKind::wing : AeroKind::aerobody;
      sc->frame = sub.kind == "rotor" ? sub.name : "global";
      sc->air_density = p.real("air_density"), sc->speed_of_sound = p.real("speed_of_sound");
      if (rotor && kind == "rotor") sc->blades = static_cast<int>(rotor->blades), sc->omega = rotor->omega, sc->direction = rotor->direction;
      where_.push_back(where(t));
    } else {
      const std::string& first = where_[index];
      if (sc->subsystem != sub.name)
        throw Error(fmt::format("{}: supercomponent '{}' belongs to subsystem '{}' (at {})", ctx, name, sc->subsystem, first));
      if (to_string(sc->kind) != kind)
        throw Error(fmt::format("{}: supercomponent '{}' is a {} (at {}), not a {}", ctx, name, to_string(sc->kind), first, kind));
      for (const char* key : {"air_density", "speed_of_sound"}) {
        const double have = std::string(key) == "air_density" ? sc->air_density : sc->speed_of_sound;
        if (p.given(key) && p.real(key) != have)
          throw Error(fmt::format("{}: '{}' differs from the value {} of supercomponent '{}' (at {})", ctx, key, have, name, first));
      }
    }
    if (auto a = t["airloads"]) {
      const auto* at = a.as_table();
      if (!at) throw Error(fmt::format("{}: 'airloads' must be a table, e.g. airloads = {{ type = \"simple_airloads\" }}", where(*a.node())));
      if (!sc->airloads.empty())
        throw Error(fmt::format("{}: supercomponent '{}' already has an airloads model ('{}', at {})", where(*a.node()), name, sc->airloads,
                                m_.aero_airloads[index].where.str()));
      auto type = (*at)["type"];
      if (!type || !type.is_string()) throw Error(fmt::format("{}: 'airloads' needs a 'type' (an airloads model name)", where(*a.node())));
      InstanceInput in;
      in.interface = "airloads", in.name = name;
      in.where = {file_, static_cast<int>(at->source().begin.line), static_cast<int>(at->source().begin.column)};
      const ModelInfo* info = nullptr;
      try {
        info = &registry_.find("airloads", *type.value<std::string>());
      } catch (const Error& e) {
        throw Error(fmt::format("{}: {}", where(*type.node()), e.what()));
      }
      in.type = info->decl.name;
      in.params = rk::read_params(*at, info->decl.params, {"type"}, in.describe(), file_);
      sc->airloads = in.type, sc->airloads_params = in.params;
      m_.aero_tables.back().airloads_type = in.type, m_.aero_tables.back().airloads_params = in.params;
      m_.aero_airloads[index] = std::move(in);
    }
    if (auto a = t["inflow"]) inflow(*a.node(), *sc, index, kind);
    return *sc;
  }

  // The inflow model of a rotor, coupled to its computed loads: `inflow = { type = "...",
  // time_constant = ..., <the model's parameters> }`.
  void inflow(const toml::node& node, Supercomponent& sc, std::size_t index, const std::string& kind) {
    const auto* at = node.as_table();
    if (!at) throw Error(fmt::format("{}: 'inflow' must be a table, e.g. inflow = {{ type = \"uniform_momentum\" }}", where(node)));
    if (kind != "rotor")
      throw Error(fmt::format("{}: supercomponent '{}' is a {}; an inflow model belongs to a rotor (a rotor subsystem's blades)", where(node),
                              sc.name, kind));
    if (!sc.inflow.empty())
      throw Error(fmt::format("{}: rotor '{}' already has an inflow model ('{}', at {})", where(node), sc.name, sc.inflow,
                              m_.aero_inflow[index].where.str()));
    auto type = (*at)["type"];
    if (!type || !type.is_string()) throw Error(fmt::format("{}: 'inflow' needs a 'type' (an inflow model name)", where(node)));
    const ModelInfo* info = nullptr;
    try {
      info = &registry_.find("inflow", *type.value<std::string>());
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}", where(*type.node()), e.what()));
    }
    if (const std::string why = not_read_from_model_files("inflow", info->decl.name); !why.empty())
      throw Error(fmt::format("{}: inflow model '{}' {}", where(*type.node()), info->decl.name, why));
    InstanceInput in;
    in.interface = "inflow", in.name = sc.name, in.type = info->decl.name;
    in.where = {file_, static_cast<int>(at->source().begin.line), static_cast<int>(at->source().begin.column)};
    in.params = rk::read_params(*at, info->decl.params, {"type", "time_constant"}, in.describe(), file_);
    double tau = 0.0;
    if (auto tc = (*at)["time_constant"]) {
      auto v = tc.value<double>();
      if (!v || !(*v >= 0.0))
        throw Error(fmt::format("{}: 'time_constant' must be a number of seconds >= 0 (0: the inflow is solved with the loads at every "
                                "evaluation)",
                                where(*tc.node())));
      tau = *v;
    }
    sc.inflow = in.type, sc.inflow_params = in.params, sc.inflow_time_constant = tau;
    auto& table = m_.aero_tables.back();
    table.inflow_type = in.type, table.inflow_params = in.params, table.inflow_time_constant = tau;
    m_.aero_inflow[index] = std::move(in);
  }

  ModelInput& m_;
  const Registry& registry_;
  const std::string& file_;
  std::map<std::string, const NodeInput*> nodes_;
  std::vector<std::string> where_;  // per supercomponent: its first table
};

}  // namespace

std::string not_read_from_model_files(const std::string& interface, const std::string& type) {
  // Vortex wakes are driven by given loads so far; coupling them to the computed circulation
  // needs the wake iteration between periods (not built yet).
  if (interface == "inflow" && (type == "prescribed_wake" || type == "free_wake"))
    return "is not coupled to the rotor's computed loads yet; the coupled inflow models are uniform_momentum, pitt_peters, peters_he and "
           "prescribed_inflow";
  if (interface == "interference")
    return "is not read from a model file yet: interference between components is not coupled (it is used from code, through "
           "rk::Interference, and checked by `rotorkit conform`)";
  return "";
}

void read_aero_model(const toml::table& root, ModelInput& m, const Registry& registry, const std::string& file) {
  const auto* subs = root["subsystems"].as_array();
  if (!subs) return;
  AeroReader reader(m, registry, file);
  for (std::size_t i = 0; i < subs->size() && i < m.vehicle.children.size(); ++i) {
    const auto* st = (*subs)[i].as_table();
    if (!st) continue;
    auto aero = (*st)["aero"];
    if (!aero) continue;
    const auto* arr = aero.as_array();
    const SourceLocation at{file, static_cast<int>(aero.node()->source().begin.line), static_cast<int>(aero.node()->source().begin.column)};
    if (!arr) throw Error(fmt::format("{}: 'aero' must be an array of tables ([[subsystems.aero]])", at.str()));
    for (const auto& item : *arr) {
      const auto* t = item.as_table();
      if (!t) throw Error(fmt::format("{}: each entry of 'aero' must be a table", at.str()));
      reader.component(*t, m.vehicle.children[i]);
    }
  }
}

void link_aero_nodes(AeroModel& aero, const std::map<std::string, int>& node_index) {
  for (auto& sc : aero.supercomponents)
    for (auto& c : sc.components)
      for (auto& s : c.segments) {
        s.acp.link.a = node_index.at(s.acp.link.node_a);
        s.acp.link.b = node_index.at(s.acp.link.node_b);
      }
}

}  // namespace rk

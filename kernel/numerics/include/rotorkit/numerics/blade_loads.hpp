#pragma once
// Blade internal loads (root loads and spanwise section loads) from the elements' residuals
// (System::element_residuals), and the table blade_loads.csv that static and periodic write.
//
// The section at a node j of a blade's structural line (the blade's six-DOF nodes, ordered by
// their reference span position r, x of the blade axes) is cut just inboard of the node: the
// outboard part is every node of the blade at r >= r_j. The loads it carries are the resultants of
// everything that acts on the outboard part other than through the cut, taken about node j's
// current position:
//     F = - sum_{n outboard} sum_{e not cut} R_e(n),   M = - sum_{n outboard} sum_{e not cut} [R_e,m(n) + (x_n - x_j) x R_e,f(n)],
// where R_e(n) is element e's residual at node n (the load node n applies to e), x_n the node's
// current position in the blade axes, and the elements cut are the load paths that join the
// outboard part to the rest (beams, springs, dampers with a node on each side); elements that
// apply loads (applied loads) act on the nodes they load and are never cut. The airloads of an
// aerodynamic supercomponent are taken where they act, at each ACP (System::aero_loads: the load
// per span times the segment's width, at the elastic-axis point), not lumped at the nodes: an ACP
// at r >= r_j loads the outboard part, so the loads fall to zero outboard of the last ACP and the
// nodal share of the segments just inboard of a node does not count at it. With every
// node in equilibrium (static, and along a time integration by d'Alembert's principle: the
// residual holds the inertial loads) this equals the loads the cut elements transmit, and
// constraint forces between outboard nodes cancel; loads through constraints to the rest (a
// clamped root, a root tied to the hub) are included. At the innermost node these are the blade's
// root loads: what the blade applies to its support.
//
// Signs: F and M are the stress resultants on the cut face whose outward normal is +x of the blade
// axes, i.e. the loads the outboard part applies to the inboard part, in the blade axes (x
// outboard, z up along the shaft, y = z x x; the leading edge toward lead * y, lead = +1 for a
// counter-clockwise rotor). The engineering names follow Johnson (Rotorcraft Aeromechanics):
//     tension     = F_x          (positive pulling outboard: centrifugal)
//     flap_shear  = F_z          (positive up: the lift outboard of the section)
//     lag_shear   = -lead F_y    (positive aft, against the rotation: the drag outboard)
//     torsion     = lead M_x     (positive nose up)
//     flap_moment = -M_y         (positive bending the tip up: upward loads outboard)
//     lag_moment  = -lead M_z    (positive bending the tip aft, the sense of the lag angle zeta)
// A cantilever with an upward tip load P at r = L has flap_shear P and flap_moment P (L - r).
// The loads are exact at nodes where the line is cut between elements; at an interior node of a
// multi-node element that element is cut, and only the loads outboard of the node count.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rotorkit/aero_model.hpp"
#include "rotorkit/analysis.hpp"
#include "rotorkit/node.hpp"
#include "rotorkit/system.hpp"

namespace rk {

struct BladeSectionLoads {
  std::string rotor;
  int blade = 0;                                     // 0-based
  int node = 0;                                      // index into System::nodes()
  std::string local;                                 // the node's name on the reference blade
  double r = 0.0;                                    // reference span position, m
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N, blade axes
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // N m, blade axes, about the node
  int lead = 1;
  double tension() const { return force.x(); }
  double flap_shear() const { return force.z(); }
  double lag_shear() const { return -lead * force.y(); }
  double torsion() const { return lead * moment.x(); }
  double flap_moment() const { return -moment.y(); }
  double lag_moment() const { return -lead * moment.z(); }
};

// The section loads at every six-DOF node of every blade at state s, blade after blade, each
// blade's nodes from root to tip (empty when the model has no blades).
inline std::vector<BladeSectionLoads> blade_section_loads(const System& sys, const SystemState& s) {
  std::vector<BladeSectionLoads> out;
  std::map<std::pair<std::string, int>, std::vector<BladeNode>> blades;
  for (auto& b : sys.blade_nodes())
    if (sys.nodes()[static_cast<std::size_t>(b.node)].kind == NodeKind::six_dof) blades[{b.rotor, b.blade}].push_back(b);
  if (blades.empty()) return out;
  std::map<std::string, int> lead;
  for (const auto& r : sys.rotors()) lead[r.name] = r.direction >= 0 ? 1 : -1;
  const std::vector<ElementResidual> elements = sys.element_residuals(s);
  const Eigen::VectorXd q = sys.expand(s.q, false);
  // The airloads where they act (elements that apply a supercomponent's airloads are replaced by them).
  AeroLoads aero;
  const AeroModel* model = sys.aero_model();
  bool airloads = false;
  for (const auto& e : elements) airloads = airloads || e.supercomponent >= 0;
  if (airloads && model) sys.aero_loads(s, aero);
  for (auto& [key, line] : blades) {
    const std::size_t n = line.size();
    // Reference span positions and current positions, blade axes.
    std::vector<double> r(n);
    std::vector<Eigen::Vector3d> x(n);
    std::map<int, std::size_t> at;  // system node -> position in the line
    for (std::size_t i = 0; i < n; ++i) {
      const NodeInfo& node = sys.nodes()[static_cast<std::size_t>(line[i].node)];
      const double c = std::cos(line[i].axes_angle), sn = std::sin(line[i].axes_angle);
      const Eigen::Vector3d p(c * node.position.x() + sn * node.position.y(), -sn * node.position.x() + c * node.position.y(), node.position.z());
      r[i] = p.x();
      Eigen::Vector3d u;
      for (int k = 0; k < 3; ++k) u[k] = q[sys.full_index(line[i].node, k)];
      x[i] = p + u;
      at[line[i].node] = i;
    }
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r[a] < r[b]; });
    // Each element's rows at the line's nodes: (position in the line, offset in its residual).
    struct Rows {
      std::vector<std::pair<std::size_t, int>> on_line;
      bool elsewhere = false;  // it also has a node off this blade's line (or a scalar node)
    };
    std::vector<Rows> rows(elements.size());
    for (std::size_t e = 0; e < elements.size(); ++e) {
      int offset = 0;
      for (int node : elements[e].nodes) {
        auto it = at.find(node);
        if (it != at.end()) rows[e].on_line.emplace_back(it->second, offset);
        else rows[e].elsewhere = true;
        offset += dof_count(sys.nodes()[static_cast<std::size_t>(node)].kind);
      }
    }
    // This blade's ACPs (linked to its nodes): reference span position, and load and moment
    // about the frame origin's axes turned into the blade's, at the current elastic-axis point.
    struct Point {
      double r;
      Eigen::Vector3d x, force, moment;
    };
    std::vector<Point> points;
    const double c = std::cos(line.front().axes_angle), sn = std::sin(line.front().axes_angle);
    Eigen::Matrix3d to_blade;
    to_blade << c, sn, 0, -sn, c, 0, 0, 0, 1;
    for (const auto& a : aero.acps) {
      const Aerosegment& seg = model->supercomponents.at(static_cast<std::size_t>(a.supercomponent))
                                   .components.at(static_cast<std::size_t>(a.component))
                                   .segments.at(static_cast<std::size_t>(a.segment));
      const StructuralLink& link = seg.acp.link;
      auto ia = at.find(link.a), ib = at.find(link.b);
      if (ia == at.end() || ib == at.end()) continue;
      const double eta = link.a == link.b ? 0.0 : link.eta, w = seg.width() * s.load_scale;
      points.push_back({(1 - eta) * r[ia->second] + eta * r[ib->second] + (to_blade * link.offset).x(), to_blade * a.kinematics.position,
                        w * (to_blade * a.force), w * (to_blade * a.moment)});
    }
    const double scale = std::max(std::abs(r[order.front()]), std::abs(r[order.back()]));
    for (std::size_t j : order) {
      const double cut = r[j] - 1e-12 * scale;
      auto outboard = [&](std::size_t i) { return r[i] >= cut; };
      BladeSectionLoads L;
      L.rotor = key.first, L.blade = key.second, L.node = line[j].node, L.local = line[j].local, L.r = r[j];
      L.lead = lead.count(key.first) ? lead[key.first] : 1;
      for (std::size_t e = 0; e < elements.size(); ++e) {
        const Rows& er = rows[e];
        if (er.on_line.empty() || elements[e].supercomponent >= 0) continue;
        bool in = false, across = er.elsewhere;
        for (const auto& [i, _] : er.on_line) (outboard(i) ? in : across) = true;
        if (!in || (across && !elements[e].applies_loads)) continue;  // not on the outboard part, or a cut load path
        for (const auto& [i, o] : er.on_line) {
          if (!outboard(i)) continue;
          const Eigen::Vector3d f = -elements[e].residual.segment<3>(o), m = -elements[e].residual.segment<3>(o + 3);
          L.force += f;
          L.moment += m + (x[i] - x[j]).cross(f);
        }
      }
      for (const auto& p : points)
        if (p.r >= cut) L.force += p.force, L.moment += p.moment + (p.x - x[j]).cross(p.force);
      out.push_back(std::move(L));
    }
  }
  return out;
}

// blade_loads.csv: time, rotor, blade (1-based), node, station (its name on the reference blade),
// r, the six stress resultants fx..mz in the blade axes and their engineering names.
struct BladeLoadsTable {
  Table table{"blade_loads",
              {"time", "rotor", "blade", "node", "station", "r", "fx", "fy", "fz", "mx", "my", "mz", "tension", "lag_shear", "flap_shear",
               "torsion", "lag_moment", "flap_moment"},
              {}};
  // Appends the loads at state s; false (nothing added) when the model has no blades.
  bool record(const System& sys, const SystemState& s) {
    const auto loads = blade_section_loads(sys, s);
    for (const auto& L : loads)
      table.add({s.time, L.rotor, static_cast<long>(L.blade + 1), sys.nodes()[static_cast<std::size_t>(L.node)].name, L.local, L.r,
                 L.force.x(), L.force.y(), L.force.z(), L.moment.x(), L.moment.y(), L.moment.z(), L.tension(), L.lag_shear(),
                 L.flap_shear(), L.torsion(), L.lag_moment(), L.flap_moment()});
    return !loads.empty();
  }
};

}  // namespace rk

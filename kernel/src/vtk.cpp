// VTK XML unstructured grids and .pvd collections (sdk rotorkit/vtk.hpp), written as ASCII text.
#include "rotorkit/vtk.hpp"

#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "rotorkit/error.hpp"

namespace rk::vtk {

namespace {

void set(std::vector<DataArray>& arrays, DataArray a) {
  for (auto& b : arrays)
    if (b.name == a.name) {
      b = std::move(a);
      return;
    }
  arrays.push_back(std::move(a));
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// A number as text: shortest round-trip form; VTK reads no "inf"/"nan" in ASCII arrays, so those
// are written as the largest double (they mean a broken result, not a shape).
std::string number(double x) {
  if (!std::isfinite(x)) x = std::isnan(x) ? 0.0 : std::copysign(1.79769313486231e308, x);
  return fmt::format("{}", x);
}

void write_array(std::string& out, const DataArray& a, std::size_t count, const std::string& where) {
  if (a.components < 1 || a.values.size() != count * static_cast<std::size_t>(a.components))
    throw Error(fmt::format("internal: VTK {} array '{}' has {} values for {} x {}", where, a.name, a.values.size(), count, a.components),
                ExitCode::internal_error);
  out += fmt::format("        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n          ",
                     a.integer ? "Int64" : "Float64", xml_escape(a.name), a.components);
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    out += a.integer ? fmt::format("{}", static_cast<long long>(std::llround(a.values[i]))) : number(a.values[i]);
    out += (i + 1) % 12 == 0 && i + 1 < a.values.size() ? "\n          " : " ";
  }
  out += "\n        </DataArray>\n";
}

}  // namespace

void Grid::set_point_data(DataArray a) { set(point_data, std::move(a)); }
void Grid::set_cell_data(DataArray a) { set(cell_data, std::move(a)); }

std::string vtu(const Grid& g) {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      "  <UnstructuredGrid>\n";
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", g.points.size(), g.cells.size());
  auto data = [&](const char* tag, const std::vector<DataArray>& arrays, std::size_t count) {
    if (arrays.empty()) return;
    std::string attrs;
    for (const auto& a : arrays)
      if (a.components == 3 && attrs.find("Vectors") == std::string::npos) attrs += fmt::format(" Vectors=\"{}\"", xml_escape(a.name));
    for (const auto& a : arrays)
      if (a.components == 1 && attrs.find("Scalars") == std::string::npos) attrs += fmt::format(" Scalars=\"{}\"", xml_escape(a.name));
    out += fmt::format("      <{}{}>\n", tag, attrs);
    for (const auto& a : arrays) write_array(out, a, count, tag);
    out += fmt::format("      </{}>\n", tag);
  };
  data("PointData", g.point_data, g.points.size());
  data("CellData", g.cell_data, g.cells.size());
  DataArray pts{"Points", 3, {}};
  pts.values.reserve(3 * g.points.size());
  for (const auto& p : g.points) pts.values.insert(pts.values.end(), {p.x(), p.y(), p.z()});
  out += "      <Points>\n";
  write_array(out, pts, g.points.size(), "points");
  out += "      </Points>\n      <Cells>\n";
  DataArray conn{"connectivity", 1, {}, true}, offsets{"offsets", 1, {}, true};
  std::size_t total = 0;
  for (const auto& c : g.cells) {
    for (int p : c.points) {
      if (p < 0 || static_cast<std::size_t>(p) >= g.points.size())
        throw Error(fmt::format("internal: a VTK cell refers to point {} of {}", p, g.points.size()), ExitCode::internal_error);
      conn.values.push_back(p);
    }
    total += c.points.size();
    offsets.values.push_back(static_cast<double>(total));
  }
  write_array(out, conn, total, "cells");
  write_array(out, offsets, g.cells.size(), "cells");
  // VTK's cell types are UInt8.
  std::string t = "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n          ";
  for (std::size_t i = 0; i < g.cells.size(); ++i) t += fmt::format("{} ", static_cast<int>(g.cells[i].type));
  out += t + "\n        </DataArray>\n";
  out += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

std::string pvd(const std::vector<SeriesEntry>& entries) {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& e : entries)
    out += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", number(e.time), xml_escape(e.file));
  return out + "  </Collection>\n</VTKFile>\n";
}

Structure structure(const System& sys) {
  Structure s;
  const auto& nodes = sys.nodes();
  std::vector<int> point_of(nodes.size(), -1);
  DataArray node_index{"node", 1, {}, true};
  for (int n = 0; n < static_cast<int>(nodes.size()); ++n) {
    if (nodes[n].kind != NodeKind::six_dof) continue;
    point_of[n] = static_cast<int>(s.grid.points.size());
    s.grid.points.push_back(nodes[n].position);
    s.node_of_point.push_back(n);
    node_index.values.push_back(n);
  }
  s.axes_angle.assign(s.grid.points.size(), 0.0);
  for (const auto& b : sys.blade_nodes())
    if (b.node >= 0 && b.node < static_cast<int>(nodes.size()) && point_of[b.node] >= 0) s.axes_angle[point_of[b.node]] = b.axes_angle;
  s.grid.set_point_data(std::move(node_index));
  std::vector<ElementResidual> elements;
  try {
    SystemState zero;
    zero.resize(sys.size());
    elements = sys.element_residuals(zero);
  } catch (const Error& e) {
    spdlog::warn("the model's elements are not available for its ParaView grid ({}): nodes only", e.what());
  }
  DataArray element{"element", 1, {}, true};
  for (const auto& e : elements) {
    if (e.supercomponent >= 0 || e.applies_loads) continue;  // aerodynamics and applied loads are no part of the structure
    std::vector<int> pts;
    for (int n : e.nodes)
      if (n >= 0 && n < static_cast<int>(nodes.size()) && point_of[n] >= 0) pts.push_back(point_of[n]);
    if (pts.empty()) continue;
    // One node: a vertex; more: a line from each node to the next (VTK lines, which every reader
    // takes; meshio reads no poly-lines).
    const double index = static_cast<double>(s.elements.size());
    s.elements.push_back(e.name);
    if (pts.size() == 1) {
      s.grid.cells.push_back({CellType::vertex, pts});
      element.values.push_back(index);
    }
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      s.grid.cells.push_back({CellType::line, {pts[k], pts[k + 1]}});
      element.values.push_back(index);
    }
  }
  if (elements.empty())
    for (std::size_t p = 0; p < s.grid.points.size(); ++p) {
      s.grid.cells.push_back({CellType::vertex, {static_cast<int>(p)}});
      element.values.push_back(-1);
    }
  s.grid.set_cell_data(std::move(element));
  return s;
}

void set_motion(Structure& s, const System& sys, const Eigen::VectorXd& full, const std::string& suffix) {
  DataArray u{"displacement" + suffix, 3, {}}, r{"rotation" + suffix, 3, {}};
  for (std::size_t p = 0; p < s.node_of_point.size(); ++p) {
    const int n = s.node_of_point[p];
    Eigen::Vector3d t, w;
    for (int d = 0; d < 3; ++d) t[d] = full[sys.full_index(n, d)], w[d] = full[sys.full_index(n, d + 3)];
    const double a = s.axes_angle[p], c = std::cos(a), sn = std::sin(a);
    Eigen::Matrix3d R;
    R << c, -sn, 0, sn, c, 0, 0, 0, 1;
    t = R * t, w = R * w;
    u.values.insert(u.values.end(), {t.x(), t.y(), t.z()});
    r.values.insert(r.values.end(), {w.x(), w.y(), w.z()});
  }
  s.grid.set_point_data(std::move(u));
  s.grid.set_point_data(std::move(r));
}

}  // namespace rk::vtk

#pragma once
// ParaView output without the VTK library: VTK XML unstructured grids (.vtu, ASCII) and
// collections (.pvd) that put grids in a time or phase series. Implemented in the kernel
// (kernel/src/vtk.cpp); the files are text, written through OutputSink::write_file.
// Conventions (docs/paraview.md): point data "displacement" is a 3-vector, so ParaView's
// Warp By Vector shows the deformed shape.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rotorkit/system.hpp"

namespace rk::vtk {

// VTK cell types used here (vtkCellType.h).
enum class CellType : int { vertex = 1, line = 3, poly_line = 4 };

struct Cell {
  CellType type = CellType::line;
  std::vector<int> points;  // indices into Grid::points
};

// A Float64 data array of `components` values per point or cell (Int64 when `integer`).
struct DataArray {
  std::string name;
  int components = 1;
  std::vector<double> values;  // size = components x points (or cells)
  bool integer = false;
};

struct Grid {
  std::vector<Eigen::Vector3d> points;
  std::vector<Cell> cells;
  std::vector<DataArray> point_data, cell_data;
  // Adds (or replaces) a point-data array.
  void set_point_data(DataArray a);
  // Adds (or replaces) a cell-data array.
  void set_cell_data(DataArray a);
};

// The grid as a VTK XML UnstructuredGrid file (version 1.0, ASCII, doubles in shortest round-trip
// form). Throws rk::Error (internal) for a cell pointing past the points or an array of the wrong size.
std::string vtu(const Grid& grid);

// A .pvd collection: one DataSet per entry, `file` relative to the .pvd's folder.
struct SeriesEntry {
  double time = 0.0;
  std::string file;
};
std::string pvd(const std::vector<SeriesEntry>& entries);

// The structural model of a System: its six-DOF nodes as points at their reference positions (in
// their frame's axes; a rotor's nodes in its rotating frame), each element as line cells from
// each of its six-DOF nodes to the next, or a vertex when it has one; scalar nodes, applied loads
// and the aerodynamic elements the kernel adds are left out. Point data "node" (the System node
// index) and cell data "element" (the element's index in Structure::elements).
struct Structure {
  Grid grid;
  std::vector<int> node_of_point;    // System::nodes() index of each point
  std::vector<double> axes_angle;    // per point: its DOF axes are its frame's turned by this about z (blade copies)
  std::vector<std::string> elements; // element names, by cell data "element"
};
Structure structure(const System& sys);

// Point vectors "displacement" (ux, uy, uz) and "rotation" (rx, ry, rz) of the points, in their
// frame's axes, from a vector over the full DOFs (System::expand). With a `suffix` the names are
// "displacement<suffix>" and "rotation<suffix>".
void set_motion(Structure& s, const System& sys, const Eigen::VectorXd& full, const std::string& suffix = "");

}  // namespace rk::vtk

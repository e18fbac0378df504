// Results for other programs: HDF5 (linearize's linear_model.h5, the run's results.h5 with
// [output] format) read back with the HDF5 C API and compared bit for bit with what was computed;
// ParaView files (.vtu, .pvd) of the structure, eigen's mode shapes, transient's deformation and
// the free wake parsed back and counted; paths that cannot be written named with their cause.
#include <fmt/format.h>
#include <hdf5.h>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <rotorkit/error.hpp>
#include <rotorkit/hdf5.hpp>
#include <rotorkit/kernel/input.hpp>
#include <rotorkit/kernel/model.hpp>
#include <rotorkit/kernel/output.hpp>
#include <rotorkit/kernel/testing.hpp>
#include <rotorkit/numerics/modes.hpp>
#include <rotorkit/vtk.hpp>
#include <sstream>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  REQUIRE(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A read-only HDF5 file opened with the C API (the reader is independent of rk::hdf5::File).
struct Reader {
  hid_t file = H5I_INVALID_HID;
  explicit Reader(const fs::path& p) {
    file = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(file >= 0);
  }
  ~Reader() {
    if (file >= 0) H5Fclose(file);
  }
  std::vector<hsize_t> dims(const std::string& path) const {
    const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t s = H5Dget_space(d);
    std::vector<hsize_t> out(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
    H5Sget_simple_extent_dims(s, out.data(), nullptr);
    H5Sclose(s);
    H5Dclose(d);
    return out;
  }
  bool is_float64(const std::string& path) const {
    const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    const hid_t t = H5Dget_type(d);
    const bool ok = H5Tget_class(t) == H5T_FLOAT && H5Tget_size(t) == 8;
    H5Tclose(t);
    H5Dclose(d);
    return ok;
  }
  std::vector<double> reals(const std::string& path) const {
    hsize_t n = 1;
    for (auto x : dims(path)) n *= x;
    std::vector<double> v(n);
    const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    if (n) REQUIRE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
    H5Dclose(d);
    return v;
  }
  // A 2-D dataset as a matrix (stored row by row, shape (rows, columns)).
  Eigen::MatrixXd matrix(const std::string& path) const {
    const auto d = dims(path);
    REQUIRE(d.size() == 2);
    const auto v = reals(path);
    Eigen::MatrixXd A(d[0], d[1]);
    for (hsize_t i = 0; i < d[0]; ++i)
      for (hsize_t j = 0; j < d[1]; ++j) A(i, j) = v[i * d[1] + j];
    return A;
  }
  std::vector<std::string> strings(const std::string& path) const {
    const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t s = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(s);
    std::vector<char*> raw(static_cast<std::size_t>(n));
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    if (n) REQUIRE(H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) >= 0);
    std::vector<std::string> out(raw.begin(), raw.end());
    if (n) H5Dvlen_reclaim(t, s, H5P_DEFAULT, raw.data());
    H5Tclose(t);
    H5Sclose(s);
    H5Dclose(d);
    return out;
  }
  std::string text_attribute(const std::string& object, const std::string& name) const {
    const hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(a >= 0);
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    char* p = nullptr;
    REQUIRE(H5Aread(a, t, &p) >= 0);
    std::string out = p ? p : "";
    H5free_memory(p);
    H5Tclose(t);
    H5Aclose(a);
    return out;
  }
  long integer_attribute(const std::string& object, const std::string& name) const {
    const hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(a >= 0);
    long v = 0;
    REQUIRE(H5Aread(a, H5T_NATIVE_LONG, &v) >= 0);
    H5Aclose(a);
    return v;
  }
  bool exists(const std::string& path) const { return H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0; }
};

// Bit for bit: same shape and the same 64 bits in every entry.
bool identical(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  return a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// m x'' + c x' + k1 x + k3 x^3 = F on a scalar node and a second mass on a spring to it.
const char* two_masses = R"(
[[nodes]]
name = "a"
kind = "scalar"
[[nodes]]
name = "b"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = 2.0
[[elements]]
type = "rigid_body_mass"
node = "b"
mass = 0.7
[[elements]]
type = "damper"
nodes = ["a"]
c = 0.3
[[elements]]
type = "nonlinear_spring"
nodes = ["a"]
coefficients = [100.0, 0.0, 4000.0]
[[elements]]
type = "spring"
nodes = ["a", "b"]
k = 35.0
[[elements]]
type = "applied_load"
node = "a"
force = [30.0, 0.0, 0.0]
)";

// Runs linearize (format hdf5) in memory on a model about its zero state; returns the file's
// bytes, and the matrices the analysis computed (the same central differences, deterministic).
struct InMemory {
  std::string bytes;
  rk::linear::DenseJacobians J;
  rk::linear::StateSpace ss;
  std::vector<std::string> labels;
};
InMemory linearize_in_memory(rk::testing::Session& s, const rk::ModelInput& input) {
  rk::AssembledModel model(input, s.registry);
  rk::testing::MockContext ctx(model);
  auto a = rk::testing::make_analysis(s.registry, "linearize", {{"format", std::string("hdf5")}});
  a->run(ctx);
  REQUIRE(ctx.sink.files.count("linear_model.h5") == 1);
  REQUIRE(ctx.sink.files.count("K.mtx") == 0);  // hdf5: one file, no Matrix Market files
  InMemory m;
  m.bytes = ctx.sink.files.at("linear_model.h5");
  m.J = rk::linear::numerical_jacobians(model, ctx.st, 1e-6, 1e-6);
  m.labels = model.dof_labels();
  m.ss = rk::linear::state_space(m.J.K, m.J.C, m.J.M, m.labels);
  return m;
}

void check_linear_model(const InMemory& m, const fs::path& file) {
  Reader r(file);
  for (const auto& [name, X] : {std::pair<const char*, const Eigen::MatrixXd*>{"K", &m.J.K}, {"C", &m.J.C}, {"M", &m.J.M}, {"A", &m.ss.A},
                                {"B", &m.ss.B}}) {
    INFO(name);
    CHECK(r.is_float64(name));
    CHECK(identical(r.matrix(name), *X));
  }
  CHECK(r.strings("dof_labels") == m.labels);
  std::vector<std::string> states;
  for (int k = 0; k < m.ss.size(); ++k) states.push_back(m.ss.label(m.labels, k));
  CHECK(r.strings("state_labels") == states);
  CHECK(r.text_attribute("K", "rows") == "dof_labels");
  CHECK(r.text_attribute("B", "rows") == "state_labels");
  CHECK(r.text_attribute("B", "columns") == "dof_labels");
  CHECK(r.text_attribute("/", "analysis") == "linearize");
  CHECK(r.integer_attribute("/", "dofs") == static_cast<long>(m.labels.size()));
  CHECK(r.integer_attribute("/", "states") == m.ss.size());
}

// The value of attribute `name` of the first element `tag` in an XML text.
std::string xml_attribute(const std::string& xml, const std::string& tag, const std::string& name) {
  std::smatch m;
  const std::regex re("<" + tag + "\\b[^>]*\\b" + name + "=\"([^\"]*)\"");
  REQUIRE(std::regex_search(xml, m, re));
  return m[1];
}

// The numbers of the DataArray named `name` (the Points array: inside <Points>).
std::vector<double> xml_array(const std::string& xml, const std::string& name) {
  std::smatch m;
  const std::regex re("<DataArray[^>]*Name=\"" + name + "\"[^>]*>([^<]*)</DataArray>");
  REQUIRE(std::regex_search(xml, m, re));
  std::istringstream in(m[1].str());
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

struct Vtu {
  long points = 0, cells = 0;
  std::vector<double> xyz, connectivity, offsets, types;
};
Vtu read_vtu(const fs::path& p) {
  const std::string x = slurp(p);
  REQUIRE(x.find("<VTKFile type=\"UnstructuredGrid\"") != std::string::npos);
  Vtu v;
  v.points = std::stol(xml_attribute(x, "Piece", "NumberOfPoints"));
  v.cells = std::stol(xml_attribute(x, "Piece", "NumberOfCells"));
  v.xyz = xml_array(x, "Points");
  v.connectivity = xml_array(x, "connectivity");
  v.offsets = xml_array(x, "offsets");
  v.types = xml_array(x, "types");
  CHECK(v.xyz.size() == static_cast<std::size_t>(3 * v.points));
  CHECK(v.offsets.size() == static_cast<std::size_t>(v.cells));
  CHECK(v.types.size() == static_cast<std::size_t>(v.cells));
  CHECK((v.offsets.empty() ? 0.0 : v.offsets.back()) == static_cast<double>(v.connectivity.size()));
  for (double c : v.connectivity) CHECK((c >= 0 && c < static_cast<double>(v.points)));
  return v;
}

// The files of a .pvd's DataSet entries, with their timesteps.
std::vector<std::pair<double, std::string>> read_pvd(const fs::path& p) {
  const std::string x = slurp(p);
  REQUIRE(x.find("<VTKFile type=\"Collection\"") != std::string::npos);
  std::vector<std::pair<double, std::string>> out;
  const std::regex re("<DataSet timestep=\"([^\"]*)\"[^>]*file=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(x.begin(), x.end(), re); it != std::sregex_iterator(); ++it)
    out.emplace_back(std::stod((*it)[1]), (*it)[2]);
  return out;
}

std::string cantilever() { return slurp(fs::path(ROTORKIT_SOURCE_DIR) / "examples/cantilever/cantilever.toml"); }

}  // namespace

TEST_CASE("linearize with format = hdf5 writes K, C, M, A, B of the cantilever and of two masses bit for bit, with their labels") {
  rk::testing::Session s;
  rk::testing::TempFolder dir("rotorkit-h5");
  SECTION("the cantilever example (60 DOFs, beams)") {
    const auto input = rk::read_model(fs::path(ROTORKIT_SOURCE_DIR) / "examples/cantilever/cantilever.toml", s.registry, s.loader);
    const InMemory m = linearize_in_memory(s, input);
    REQUIRE(m.labels.size() == 60);
    REQUIRE(m.J.K.cwiseAbs().maxCoeff() > 0);
    check_linear_model(m, dir.write("cantilever.h5", m.bytes));
  }
  SECTION("two masses with a damper (C is not zero)") {
    const auto input = rk::read_model_text(two_masses, "two_masses.toml", dir.path, s.registry, s.loader);
    const InMemory m = linearize_in_memory(s, input);
    REQUIRE(m.J.C(0, 0) != 0.0);
    check_linear_model(m, dir.write("two_masses.h5", m.bytes));
  }
}

// A dense matrix file of linearize's format = "csv" (row labels, then %.17g numbers: the exact doubles, -0 included).
Eigen::MatrixXd read_matrix_csv(const fs::path& p) {
  const auto csv = rk::testing::read_csv(p);
  Eigen::MatrixXd A(csv.rows.size(), csv.columns.size() - 1);
  for (std::size_t i = 0; i < csv.rows.size(); ++i)
    for (std::size_t j = 1; j < csv.columns.size(); ++j) A(i, j - 1) = std::stod(csv.rows[i][j]);
  return A;
}

TEST_CASE("a run's linearize with format = hdf5 leaves <prefix>linear_model.h5 in the output folder, equal to the CSV matrices") {
  rk::testing::Session s;
  const auto out = s.run(std::string(two_masses) + R"(
[[analyses]]
type = "static"
[[analyses]]
type = "linearize"
format = "hdf5"
prefix = "h5_"
[[analyses]]
type = "linearize"
format = "csv"
)");
  Reader r(out / "h5_linear_model.h5");
  for (const char* name : {"K", "C", "M", "A", "B"}) {
    INFO(name);
    CHECK(identical(r.matrix(name), read_matrix_csv(out / (std::string(name) + ".csv"))));
  }
  CHECK(r.matrix("K")(0, 0) > 135.0);  // about the static solution: k1 + 3 k3 x0^2 + k > k1 + k
  CHECK(r.strings("dof_labels") == std::vector<std::string>{"a.q", "b.q"});
  CHECK(!fs::exists(out / "h5_K.mtx"));
  CHECK(!fs::exists(out / "h5_linear_model.h5.partial"));
}

TEST_CASE("linearize along a period with format = hdf5 writes every step's matrices and their average") {
  rk::testing::Session s;
  const auto out = s.run(R"(
[[nodes]]
name = "x"
kind = "scalar"
[[elements]]
type = "mathieu"
node = "x"
a = 1.0
q = 0.5
[[analyses]]
type = "linearize"
along = "period"
period = 1.0
steps = 8
format = "hdf5"
)");
  Reader r(out / "linear_model.h5");
  CHECK(r.dims("periodic/K") == std::vector<hsize_t>{8, 1, 1});
  const auto K = r.reals("periodic/K");
  double mean = 0.0;
  for (double k : K) mean += k / 8.0;
  CHECK(r.matrix("K_average")(0, 0) == Approx(mean).epsilon(1e-14));
  CHECK(r.reals("periodic/time_s") == std::vector<double>{0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875});
  CHECK(*std::max_element(K.begin(), K.end()) > *std::min_element(K.begin(), K.end()));  // Mathieu: K varies over the period
}

TEST_CASE("[output] format = \"both\" writes every table of a run and of a sweep into results.h5 beside the CSV files") {
  rk::testing::Session s;
  const auto out = s.run(cantilever() + R"(
[output]
format = "both"
[sweep]
parameter = "beam1.EA"
values = [1.4e9, 1.5e9]
)");
  Reader r(out / "results.h5");
  for (const std::string point : {"point_001", "point_002"}) {
    const auto csv = rk::testing::read_csv(out / point / "modes.csv");
    const auto f = r.reals(point + "/modes/freq_hz");
    REQUIRE(f.size() == csv.rows.size());
    for (std::size_t i = 0; i < f.size(); ++i) CHECK(f[i] == std::stod(csv.text(i, "freq_hz")));  // shortest round-trip text: the same double
    CHECK(r.strings(point + "/modes/label")[0] == csv.text(0, "label"));
    const auto d = rk::testing::read_csv(out / point / "displacements.csv");
    CHECK(r.reals(point + "/displacements/uz").back() == std::stod(d.text(d.rows.size() - 1, "uz")));
  }
  CHECK(r.exists("sweep_modes"));
  CHECK(r.reals("sweep_modes/param").size() == rk::testing::read_csv(out / "sweep_modes.csv").rows.size());
}

TEST_CASE("[output] format = \"hdf5\" writes the tables into results.h5 only; a format it does not know is refused at its line") {
  rk::testing::Session s;
  const auto out = s.run(cantilever() + "\n[output]\nformat = \"hdf5\"\n");
  CHECK(!fs::exists(out / "modes.csv"));
  CHECK(!fs::exists(out / "results.h5.partial"));
  Reader r(out / "results.h5");
  CHECK(r.text_attribute("/", "rotorkit_version").size() > 0);
  CHECK(r.reals("modes/freq_hz").size() == 6);
  CHECK(r.dims("mode_shapes/real") == std::vector<hsize_t>{6 * 66});
  REQUIRE_THROWS_WITH(s.run(cantilever() + "\n[output]\nformat = \"xml\"\n"),
                      Catch::Contains("model.toml:") && Catch::Contains("format") && Catch::Contains("hdf5"));
}

TEST_CASE("an HDF5 file or output file that cannot be written is one sentence naming the path and the cause, leaving nothing") {
  rk::testing::TempFolder dir("rotorkit-h5");
  const fs::path file = dir.write("a_file", "not a folder");
  // A path below a regular file: no folder can be there (root or not).
  REQUIRE_THROWS_WITH(rk::hdf5::File(file / "results.h5"),
                      Catch::Equals(fmt::format("cannot write the HDF5 file {}: Not a directory", (file / "results.h5").string())));
  REQUIRE_THROWS_WITH(rk::hdf5::File(dir.path / "missing" / "x.h5"), Catch::Contains("missing/x.h5: No such file or directory"));
  {
    rk::hdf5::File f(dir.path / "x.h5");
    f.reals("v", {1.0, 2.0});
    CHECK(fs::exists(dir.path / "x.h5.partial"));
    CHECK(!fs::exists(dir.path / "x.h5"));
  }  // not closed: the partial file is removed, no file is left
  CHECK(!fs::exists(dir.path / "x.h5.partial"));
  CHECK(!fs::exists(dir.path / "x.h5"));
  {
    rk::hdf5::File f(dir.path / "y.h5");
    f.reals("v", {1.0, 2.0});
    f.close();
  }
  CHECK(Reader(dir.path / "y.h5").reals("v") == std::vector<double>{1.0, 2.0});
  CHECK(!fs::exists(dir.path / "y.h5.partial"));
  rk::OutputFolder out(dir.path / "out");
  out.write_file("plain.txt", "x");
  REQUIRE_THROWS_WITH(out.write_file("plain.txt/inside.txt", "y"), Catch::Contains("plain.txt/inside.txt: Not a directory"));
}

TEST_CASE("eigen with paraview = true writes the structure and each mode over a cycle of phases, displacement as a point vector") {
  rk::testing::Session s;
  std::string text = cantilever();
  text = text.substr(0, text.find("[[analyses]]")) + R"(
[[analyses]]
type = "eigen"
modes = 3
paraview = true
paraview_phases = 4
)";
  const auto out = s.run(text);
  const Vtu st = read_vtu(out / "paraview/structure.vtu");
  CHECK(st.points == 11);  // the nodes
  CHECK(st.cells == 10);   // the beams (the tip load is no part of the structure)
  for (double t : st.types) CHECK(t == 3);  // VTK_LINE
  CHECK(st.xyz[3 * 10] == 2.0);             // n10 at x = 2 m
  const auto shapes = rk::testing::read_csv(out / "mode_shapes.csv");
  for (int mode = 1; mode <= 3; ++mode) {
    const auto series = read_pvd(out / fmt::format("paraview/mode_{:03}.pvd", mode));
    REQUIRE(series.size() == 4);
    for (std::size_t k = 0; k < 4; ++k) CHECK(series[k].first == 90.0 * static_cast<double>(k));
    const Vtu v = read_vtu(out / "paraview" / series[0].second);
    CHECK(v.points == 11);
    const auto u0 = xml_array(slurp(out / "paraview" / series[0].second), "displacement");
    const auto u2 = xml_array(slurp(out / "paraview" / series[2].second), "displacement");
    REQUIRE(u0.size() == 33);
    // Phase 0 is the shape (the real part, as in mode_shapes.csv); half a cycle later, minus it.
    for (std::size_t r = 0; r < shapes.rows.size(); ++r) {
      if (std::stol(shapes.text(r, "mode")) != mode) continue;
      const std::string node = shapes.text(r, "node"), dof = shapes.text(r, "dof");
      const int n = std::stoi(node.substr(1)), d = dof == "ux" ? 0 : dof == "uy" ? 1 : dof == "uz" ? 2 : -1;
      if (d < 0) continue;
      CHECK(u0[3 * n + d] == shapes.number(r, "real"));
      CHECK(u2[3 * n + d] == Approx(-shapes.number(r, "real")).margin(1e-15));
    }
  }
}

TEST_CASE("static with paraview = true writes the structure and its deflection") {
  rk::testing::Session s;
  std::string text = cantilever();
  text = text.substr(0, text.find("[[analyses]]")) + "\n[[analyses]]\ntype = \"static\"\nparaview = true\n";
  const auto out = s.run(text);
  const auto d = rk::testing::read_csv(out / "displacements.csv");
  const std::string x = slurp(out / "paraview/static.vtu");
  const Vtu v = read_vtu(out / "paraview/static.vtu");
  CHECK(v.points == 11);
  CHECK(v.cells == 10);
  const auto u = xml_array(x, "displacement"), r = xml_array(x, "rotation");
  REQUIRE(d.rows.size() == 11);
  for (std::size_t n = 0; n < 11; ++n) {
    CHECK(u[3 * n + 2] == d.number(n, "uz"));
    CHECK(r[3 * n + 1] == d.number(n, "ry"));
  }
  CHECK(u[3 * 10 + 2] < 0);  // the tip load bends the beam down
  CHECK(xml_array(slurp(out / "paraview/structure.vtu"), "node").size() == 11);
}

TEST_CASE("transient with paraview = true writes the deformed structure at every output step in a .pvd series; its time history in results.h5") {
  rk::testing::Session s;
  std::string text = cantilever();
  text = text.substr(0, text.find("[[analyses]]")) + R"(
[[analyses]]
type = "transient"
time_step = 0.001
steps = 4
output_every = 2
outputs = ["n10.uz"]
paraview = true

[output]
format = "both"
)";
  const auto out = s.run(text);
  const auto series = read_pvd(out / "paraview/transient.pvd");
  REQUIRE(series.size() == 3);  // the start and steps 2 and 4
  const auto hist = rk::testing::read_csv(out / "time_history.csv");
  REQUIRE(hist.rows.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(series[k].first == hist.number(k, "time"));
    const Vtu v = read_vtu(out / "paraview" / series[k].second);
    CHECK(v.points == 11);
    CHECK(v.cells == 10);
    CHECK(xml_array(slurp(out / "paraview" / series[k].second), "displacement")[3 * 10 + 2] == hist.number(k, "n10.uz"));
  }
  CHECK(hist.number(2, "n10.uz") < 0);  // the tip load moves the tip down
  // The time history in results.h5 too: the same doubles.
  Reader r(out / "results.h5");
  CHECK(r.reals("time_history/time") == std::vector<double>{hist.number(0, "time"), hist.number(1, "time"), hist.number(2, "time")});
  CHECK(r.reals("time_history/n10.uz") == std::vector<double>{hist.number(0, "n10.uz"), hist.number(1, "n10.uz"), hist.number(2, "n10.uz")});
  CHECK(read_vtu(out / "paraview/structure.vtu").cells == 10);
}

TEST_CASE("free_wake_hover and free_wake_forward with paraview = true write the tip vortices and trailers as lines through their markers") {
  rk::testing::Session s;
  const auto out = s.run(R"(
[[analyses]]
type = "free_wake_hover"
free_turns = 1.0
steps_per_rev = 12
far_turns = 10.0
paraview = true
)");
  const auto geo = rk::testing::read_csv(out / "free_wake_geometry.csv");  // blade 0's tip markers
  const Vtu w = read_vtu(out / "paraview/free_wake.vtu");
  // Two blades, each: the free tip vortex and Landgrebe's (uniform loading: no inboard trailers),
  // a line from each marker to the next.
  CHECK(w.points == static_cast<long>(4 * geo.rows.size()));
  CHECK(w.cells == static_cast<long>(4 * (geo.rows.size() - 1)));
  for (double t : w.types) CHECK(t == 3);  // VTK_LINE
  CHECK(w.connectivity[0] == 0);
  CHECK(w.connectivity[1] == 1);
  // The first marker of blade 0's tip vortex is at the blade tip (r = 1), the radius in the table.
  CHECK(std::hypot(w.xyz[0], w.xyz[1]) == Approx(geo.number(0, "r")).epsilon(1e-12));
  CHECK(std::hypot(w.xyz[3 * 5], w.xyz[3 * 5 + 1]) == Approx(geo.number(5, "r")).epsilon(1e-12));
  CHECK(w.xyz[3 * 5 + 2] == Approx(geo.number(5, "z")).epsilon(1e-12));
  const auto fw = s.run(R"(
[[analyses]]
type = "free_wake_forward"
ct = 0.006
mu = 0.2
free_turns = 0.5
far_turns = 1.0
steps_per_rev = 8
loading = "linear"
panels = 2
inboard_free_deg = 45.0
threads = 2
paraview = true
)");
  const auto series = read_pvd(fw / "paraview/free_wake_forward.pvd");
  REQUIRE(series.size() == 8);  // one per azimuth step of blade 0
  const auto fgeo = rk::testing::read_csv(fw / "free_wake_forward_geometry.csv");
  for (std::size_t i = 0; i < series.size(); i += 3) {
    CHECK(series[i].first == 45.0 * static_cast<double>(i));
    const std::string x = slurp(fw / "paraview" / series[i].second);
    const Vtu v = read_vtu(fw / "paraview" / series[i].second);
    const auto filament = xml_array(x, "filament");
    REQUIRE(filament.size() == static_cast<std::size_t>(v.cells));
    CHECK(std::count(filament.begin(), filament.end(), 1.0) > 0);  // linear loading: free inboard trailers
    CHECK(std::count(filament.begin(), filament.end(), 2.0) == 0);  // no prescribed wake in forward flight
    // Blade 0's tip vortex comes first: the markers of the geometry table at this azimuth.
    std::size_t k = 0;
    for (std::size_t r = 0; r < fgeo.rows.size(); ++r) {
      if (fgeo.number(r, "psi_deg") != series[i].first) continue;
      CHECK(v.xyz[3 * k] == fgeo.number(r, "x"));
      CHECK(v.xyz[3 * k + 2] == fgeo.number(r, "z"));
      ++k;
    }
    CHECK(k == fgeo.rows.size() / 8);  // every marker of the table's azimuth step
  }
}

// The Python module rotorkit._rotorkit (python/README.md): a thin binding of the kernel's run
// (kernel/src/run.cpp: read the model with parameter values set as a sweep sets them, assemble,
// run its analyses) whose tables are kept in memory. No model logic lives here.
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "rotorkit/analysis.hpp"
#include "rotorkit/error.hpp"
#include "rotorkit/kernel/input.hpp"
#include "rotorkit/kernel/loader.hpp"
#include "rotorkit/kernel/run.hpp"
#include "rotorkit/registry.hpp"

namespace py = pybind11;

namespace {

// Tables and files of a run, in the order they were written.
struct Collected final : rk::OutputSink {
  std::vector<std::string> order, file_order;
  std::map<std::string, rk::Table> tables;
  std::map<std::string, std::string> files;
  void write_table(const rk::Table& t) override {
    if (!tables.count(t.name)) order.push_back(t.name);
    tables[t.name] = t;
  }
  void write_file(const std::string& name, const std::string& content) override {
    if (!files.count(name)) file_order.push_back(name);
    files[name] = content;
  }
};

// The registry and the plugins loaded into it (the default search path, then the model's own).
// Reading a model may load its plugins into the registry: one reader or run at a time per model,
// each taken with the GIL released (a run's progress lines take it back).
struct Plugins {
  rk::Registry registry;
  rk::PluginLoader loader{registry};
  std::mutex busy;
  Plugins() { loader.load_default_plugins(); }
};

struct Results {
  std::shared_ptr<Collected> out;
  std::optional<std::string> output_dir;

  const rk::Table& get(const std::string& name) const {
    auto it = out->tables.find(name);
    if (it == out->tables.end())
      throw py::key_error(fmt::format("the run wrote no table '{}' (it wrote: {})", name, fmt::join(out->order, ", ")));
    return it->second;
  }
  // Column name -> numpy array (every cell a number: float64, or int64 when all are integers) or
  // list of str (any text cell; numbers in it written as the CSV writes them).
  py::dict table(const std::string& name) const {
    const rk::Table& t = get(name);
    py::dict d;
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      bool numbers = true, integers = true;
      for (const auto& row : t.rows) {
        if (c >= row.size() || std::holds_alternative<std::string>(row[c])) numbers = false;
        else if (std::holds_alternative<double>(row[c])) integers = false;
      }
      const auto n = static_cast<py::ssize_t>(t.rows.size());
      if (numbers && integers && n > 0) {
        py::array_t<long> a(n);
        auto v = a.mutable_unchecked<1>();
        for (py::ssize_t r = 0; r < n; ++r) v(r) = std::get<long>(t.rows[static_cast<std::size_t>(r)][c]);
        d[py::str(t.columns[c])] = a;
      } else if (numbers) {
        py::array_t<double> a(n);
        auto v = a.mutable_unchecked<1>();
        for (py::ssize_t r = 0; r < n; ++r) {
          const auto& cell = t.rows[static_cast<std::size_t>(r)][c];
          v(r) = std::holds_alternative<double>(cell) ? std::get<double>(cell) : static_cast<double>(std::get<long>(cell));
        }
        d[py::str(t.columns[c])] = a;
      } else {
        py::list l;
        for (const auto& row : t.rows) {
          if (c >= row.size()) l.append("");
          else if (const auto* s = std::get_if<std::string>(&row[c])) l.append(*s);
          else if (const auto* i = std::get_if<long>(&row[c])) l.append(std::to_string(*i));
          else l.append(fmt::format("{}", std::get<double>(row[c])));
        }
        d[py::str(t.columns[c])] = l;
      }
    }
    return d;
  }
  py::object frame(const std::string& name) const {
    py::dict d = table(name);  // the KeyError before pandas is imported
    py::list columns;
    for (const auto& c : get(name).columns) columns.append(c);
    return py::module_::import("pandas").attr("DataFrame")(d, py::arg("columns") = columns);
  }
  const std::string& file(const std::string& name) const {
    auto it = out->files.find(name);
    if (it == out->files.end())
      throw py::key_error(fmt::format("the run wrote no file '{}' (it wrote: {})", name, fmt::join(out->file_order, ", ")));
    return it->second;
  }
};

struct Model {
  std::shared_ptr<Plugins> plugins = std::make_shared<Plugins>();
  rk::ModelSource source;

  static Model from_file(const std::string& path) {
    Model m;
    m.source = rk::ModelSource::from_file(path);
    m.check();
    return m;
  }
  static Model from_toml(const std::string& text, const std::string& name, const std::string& folder) {
    Model m;
    m.source = {name, text, folder.empty() ? std::filesystem::path(".") : std::filesystem::path(folder), {}};
    m.check();
    return m;
  }
  // Reads (and so validates) the model as it stands.
  rk::ModelInput check() const {
    py::gil_scoped_release released;
    std::lock_guard<std::mutex> one(plugins->busy);
    return rk::read_model(source, plugins->registry, plugins->loader);
  }

  // A parameter as --sweep names it ("rotor.omega", "beam1.EI_flap", "global_frame.velocity[0]");
  // an earlier value of the same parameter is replaced. Refused (nothing set) when the model does
  // not read with it.
  void set(const std::string& parameter, double value) {
    const rk::ModelSource before = source;
    std::erase_if(source.overrides, [&](const rk::ParameterOverride& o) { return o.parameter == parameter; });
    source.overrides.push_back({parameter, value});
    try {
      check();
    } catch (...) {
      source = before;
      throw;
    }
  }

  Results run(std::optional<std::string> output_dir, std::optional<std::vector<std::string>> analyses, std::optional<std::string> sweep,
              bool quiet) const {
    auto out = std::make_shared<Collected>();
    rk::RunOptions o;
    o.also = out.get();
    o.write_folder = output_dir.has_value();
    if (output_dir) o.output = *output_dir;
    if (analyses) o.analyses = *analyses;
    if (sweep) o.sweep = *sweep;
    if (!quiet)
      o.progress = [](const std::string& line) {
        py::gil_scoped_acquire gil;
        py::print("rotorkit:", line, py::arg("flush") = true);
      };
    std::filesystem::path written;
    {
      py::gil_scoped_release released;  // other Python threads run meanwhile (the run touches no Python object)
      std::lock_guard<std::mutex> one(plugins->busy);
      written = rk::run_model(source, o, plugins->registry, plugins->loader);
    }
    return {out, output_dir ? std::optional<std::string>(written.string()) : std::nullopt};
  }
};

py::list plugin_list() {
  Plugins p;
  std::map<std::string, py::dict> by_library;
  std::vector<std::string> order;
  for (const rk::ModelInfo* m : p.registry.all()) {
    if (!by_library.count(m->library)) {
      py::dict d;
      d["name"] = m->plugin, d["version"] = m->plugin_version, d["library"] = m->library, d["models"] = py::list();
      by_library[m->library] = d;
      order.push_back(m->library);
    }
    py::list params;
    for (const auto& s : m->decl.params) {
      py::dict q;
      q["name"] = s.name, q["type"] = s.type_text(), q["unit"] = s.unit, q["doc"] = s.doc, q["range"] = s.range_text();
      q["default"] = s.required() ? py::object(py::none()) : py::object(py::str(rk::to_toml(*s.default_value)));
      params.append(q);
    }
    py::dict model;
    model["interface"] = m->interface, model["name"] = m->decl.name, model["summary"] = m->decl.summary, model["parameters"] = params;
    by_library[m->library]["models"].cast<py::list>().append(model);
  }
  py::list out;
  for (const auto& lib : order) out.append(by_library[lib]);
  return out;
}

}  // namespace

PYBIND11_MODULE(_rotorkit, m) {
  m.doc() = "Rotorkit: read a model, set parameters, run it and get its tables in memory (python/README.md).";
  // rotorkit.Error: the kernel's one-sentence message (file:line and what was expected), with the
  // CLI's exit code as `exit_code` (2 input, 3 plugin, 4 solver, 70 internal).
  static py::handle error = py::exception<rk::Error>(m, "Error").release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const rk::Error& e) {
      py::object instance = py::reinterpret_borrow<py::object>(error)(e.what());
      instance.attr("exit_code") = static_cast<int>(e.code());
      PyErr_SetObject(error.ptr(), instance.ptr());
    }
  });

  py::class_<Results>(m, "Results", "The tables (and other files) a run wrote, kept in memory.")
      .def("tables", [](const Results& r) { return r.out->order; }, "Names of the tables, in the order the run wrote them.")
      .def("table", &Results::table, py::arg("name"), "Column name -> numpy array (numbers) or list of str (text).")
      .def("frame", &Results::frame, py::arg("name"), "The table as a pandas DataFrame (needs pandas).")
      .def("files", [](const Results& r) { return r.out->file_order; }, "Names of the other files (plots, run.json).")
      .def("file", &Results::file, py::arg("name"), "The text of one of those files.", py::return_value_policy::copy)
      .def_property_readonly("output_dir", [](const Results& r) { return r.output_dir; }, "The output folder written, or None.")
      .def("__repr__", [](const Results& r) { return fmt::format("<rotorkit.Results: {}>", fmt::join(r.out->order, ", ")); });

  py::class_<Model>(m, "Model", "A model file (or TOML text) with parameter values set over what it says.")
      .def_static("from_file", &Model::from_file, py::arg("path"), "Read and validate a model file.")
      .def_static("from_toml", &Model::from_toml, py::arg("text"), py::arg("name") = "model", py::arg("folder") = ".",
                  "Read and validate a model from TOML text; `name` is the file name in messages, `folder` where its relative paths start.")
      .def("set", &Model::set, py::arg("parameter"), py::arg("value"),
           "Set a parameter named as `rotorkit run --sweep` names it (\"rotor.omega\", \"beam1.EI_flap\").")
      .def_property_readonly("parameters", [](const Model& mo) {
        std::vector<std::pair<std::string, double>> v;
        for (const auto& o : mo.source.overrides) v.emplace_back(o.parameter, o.value);
        return v;
      }, "The values set, in order.")
      .def("export", [](const Model& mo) { return rk::export_model(mo.check()); }, "The fully resolved input (`rotorkit export`).")
      .def("run", [](const Model& mo, std::optional<std::string> output_dir, py::object analysis, std::optional<std::string> sweep, bool quiet) {
        std::optional<std::vector<std::string>> names;
        if (py::isinstance<py::str>(analysis)) names = std::vector<std::string>{analysis.cast<std::string>()};
        else if (!analysis.is_none()) names = analysis.cast<std::vector<std::string>>();
        return mo.run(output_dir, names, sweep, quiet);
      }, py::arg("output_dir") = py::none(), py::arg("analysis") = py::none(), py::arg("sweep") = py::none(), py::arg("quiet") = true,
           "Run the analyses (all, or those named: a name or a list) or a sweep (\"rotor.omega=0:12:13\"); writes an output folder "
           "only when output_dir is given.")
      .def_property_readonly("file", [](const Model& mo) { return mo.source.file.string(); });

  m.def("plugins", &plugin_list, "The loaded plugins: name, version, library, and their models with documented parameters.");
}

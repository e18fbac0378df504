#pragma once
// Reading a model file: TOML syntax, then every table validated against the parameter spec
// of its model (unknown keys with "did you mean", types, required keys, ranges), each error one
// sentence with file:line:column. The result holds validated Params only: nothing downstream
// touches toml++.
#include <filesystem>
#include <optional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rotorkit/aero_model.hpp"
#include "rotorkit/node.hpp"
#include "rotorkit/params.hpp"

namespace rk {

class Registry;
class PluginLoader;

struct SourceLocation {
  std::string file;
  int line = 0, column = 0;
  std::string str() const;  // "file:line:column" (or "file" when unknown)
};

// One model instance (element, constraint, analysis) as written.
struct InstanceInput {
  std::string interface;  // "element", "constraint", "analysis"
  std::string type;       // registered model name
  std::string name;       // instance name (given, or type_N)
  SourceLocation where;
  Params params;
  std::string group;      // hierarchy path, e.g. "vehicle/tail/boom"
  // Where it lives: its frame ("global" or a rotor subsystem's name), the angle about the frame's
  // z axis of the axes it is written in (a replicated blade's azimuth offset), and its blade.
  std::string frame = "global";
  double axes_angle = 0.0;
  int blade = -1;
  std::map<std::string, SourceLocation> key_where;  // where each key written was (messages about one value)

  std::string describe() const;  // "element 'b1' (linear_beam)"
  // Where key `key` was written (the table's location when it was not).
  const SourceLocation& where_of(const std::string& key) const;
};

struct NodeInput {
  NodeInfo info;          // position in its frame's axes (blade copies: already rotated)
  SourceLocation where;
  std::string group;
  double axes_angle = 0.0;  // its DOFs are in the frame's axes rotated by this angle about z
  int blade = -1;           // blade index within its rotor, -1 when not on a blade
  std::string local;        // name on the reference blade (blade copies), else the name
};

// A rotor subsystem: its own frame spinning at omega about its z axis, and a blade primitive
// written once and replicated at azimuths psi_k = azimuth0 + 2 pi k / blades.
struct RotorInput {
  std::string name;
  long blades = 1;
  double omega = 0.0;      // rad/s
  int direction = 1;       // +1 counter-clockwise about +z, -1 clockwise
  double azimuth0 = 0.0;   // rad
  std::string blade_primitive;
  Eigen::Vector3d hub_position = Eigen::Vector3d::Zero();  // rotor frame origin in global axes, m
  Eigen::Vector3d shaft_axis = Eigen::Vector3d::UnitZ();   // rotor frame z axis in global axes (unit)
};

// Steady motion of the global frame (the fuselage's trimmed flight) and gravity, in global axes.
struct GlobalFrameInput {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s, heading axes
  Eigen::Vector3d angular_rate = Eigen::Vector3d::Zero();  // rad/s, global axes
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();       // m/s^2, heading axes, e.g. (0, 0, -9.81)
  // The airframe's attitude: the global axes are the heading axes (in which velocity and gravity
  // are written) turned by `roll` about x, then by `pitch` about y (right-handed, rad). Zero: the
  // same axes. A control may drive them ("global_frame.pitch"): free-flight trim moves them.
  double roll = 0.0, pitch = 0.0;
  // Heading axes -> global axes: v_global = axes().transpose() * v_heading.
  Eigen::Matrix3d axes() const;
  Eigen::Vector3d velocity_in_axes() const { return axes().transpose() * velocity; }
  Eigen::Vector3d gravity_in_axes() const { return axes().transpose() * gravity; }
};

// The model hierarchy: vehicle -> subsystems -> primitives; each level may hold nodes,
// elements and constraints directly.
struct GroupInput {
  std::string level;  // "vehicle", "subsystem", "primitive"
  std::string name;
  std::string kind;   // subsystems: fuselage, rotor, control, generic
  std::string path;   // "vehicle/tail/boom"
  std::vector<NodeInput> nodes;
  std::vector<InstanceInput> elements, constraints;
  std::vector<GroupInput> children;
  std::vector<GroupInput> blades;  // rotor subsystems: the replicated copies of the blade primitive
  Params rotor_params;             // rotor subsystems: their validated rotor keys
  SourceLocation where;
  bool replicated = false;         // the blade primitive of a rotor (its copies in `blades` are used)
};

// A parameter sweep: the whole pipeline reruns for each value of one model parameter, named
// "<subsystem>.<key>" (e.g. "rotor.omega") or "<instance name>.<param>" (e.g. "damper_1.c").
struct SweepInput {
  std::string parameter;
  std::vector<double> values;
  std::string per_rev_rotor;  // the rotor whose speed is swept ("" when the parameter is not a rotor speed)
  SourceLocation where;
  // Each point starts from the previous one: its final state (when the DOFs are the same) and
  // the controls a trim left (when the controls are the same); otherwise from rest, as written.
  bool continuation = true;
};

// Replaces one model parameter before validation (how a sweep sets each value).
struct ParameterOverride {
  std::string parameter;
  double value = 0.0;
};

// A control: a named input of the model (a pilot control, an actuator command). Its value, times
// a gain, is added to each model parameter it drives (the parameter as written is the rigging
// value at zero control), e.g. a fix constraint's prescribed swashplate angle or an applied
// load's magnitude. Analyses see the controls through System::controls(); linearize takes
// dR/du by rebuilding the model at perturbed control values.
struct ControlDrive {
  std::string instance;   // element or constraint name as written (a blade primitive's: every copy), or "global_frame"
  std::string key;        // its real or reals parameter
  int index = -1;         // element of a reals parameter, -1 for a real
  double gain = 1.0;      // parameter units per control unit
  std::string text() const;  // "instance.key" or "instance.key[index]"
};

struct ControlInput {
  std::string name, unit;
  double value = 0.0;
  std::vector<ControlDrive> drives;
  SourceLocation where;
};

// One [[subsystems.aero]] table as written (validated), for `export`.
struct AeroTableInput {
  std::string subsystem;
  Params params;
  std::string airloads_type;  // "" when the table names no airloads model
  Params airloads_params;
  std::string inflow_type;    // "" when the table names no inflow model
  Params inflow_params;
  double inflow_time_constant = 0.0;
};

struct ModelInput {
  std::filesystem::path file;
  std::string title;
  std::vector<std::string> plugins;  // as written
  GroupInput vehicle;
  std::vector<InstanceInput> analyses;
  std::vector<RotorInput> rotors;
  GlobalFrameInput global_frame;
  std::optional<SweepInput> sweep;
  std::string table_format = "csv";    // [output] format: csv, hdf5 or both (OutputFolder::set_table_format)
  std::vector<ControlInput> controls;  // [[controls]]
  AeroModel aero;                    // [[subsystems.aero]] (node indices and airloads set by the model)
  std::vector<InstanceInput> aero_airloads;  // per supercomponent: its airloads model (type "" when none)
  std::vector<InstanceInput> aero_inflow;    // per supercomponent: its inflow model (type "" when none)
  std::vector<AeroTableInput> aero_tables;   // the [[subsystems.aero]] tables in order
  std::string input_hash;            // FNV-1a 64 of the file's bytes, hex

  // All nodes / elements / constraints of the hierarchy, depth first.
  std::vector<const NodeInput*> all_nodes() const;
  std::vector<const InstanceInput*> all_elements() const;
  std::vector<const InstanceInput*> all_constraints() const;
};

// Parse and validate a model file. Libraries in its `plugins = [...]` are loaded (relative paths
// from the file's folder) before its types are looked up.
ModelInput read_model(const std::filesystem::path& file, Registry& registry, PluginLoader& loader,
                      const ParameterOverride* override_value = nullptr);
// The same from text (conformance examples, tests); `source_name` appears in messages.
ModelInput read_model_text(const std::string& text, const std::string& source_name, const std::filesystem::path& folder,
                           Registry& registry, PluginLoader& loader, const ParameterOverride* override_value = nullptr);
// The same with several parameters set, in order (the Python package's Model.set values, then a
// sweep point's value); each named as a sweep's parameter is.
ModelInput read_model_text(const std::string& text, const std::string& source_name, const std::filesystem::path& folder,
                           Registry& registry, PluginLoader& loader, const std::vector<ParameterOverride>& overrides);

// The parameters of an element or constraint instance with the controls at `values` (one per
// model control; nullptr: their own values) added to the ones they drive. Errors (a driven value
// out of its range) name the control.
Params controlled_params(const ModelInput& model, const Registry& registry, const InstanceInput& instance,
                         const std::vector<double>* values = nullptr);
// The global frame with the controls at `values` (nullptr: their own values) added to the
// attitude angles they drive ("global_frame.pitch", "global_frame.roll").
GlobalFrameInput controlled_global_frame(const ModelInput& model, const std::vector<double>* values = nullptr);

// The keys of a [[subsystems]] table of kind "rotor" beyond name/kind/nodes/elements/...
const ParamList& rotor_spec();

// The fully resolved input: every default written out (the "script file").
std::string export_model(const ModelInput& model);
// A commented TOML template of one model (used by `plugins --doc`).
std::string toml_template(const std::string& interface, const std::string& type, const ParamList& spec);
// Why a model file does not take the model yet (interference models; vortex wakes, not coupled to
// a rotor's computed loads), or "" when it does. `plugins --doc` prints no template for those.
std::string not_read_from_model_files(const std::string& interface, const std::string& type);

std::string fnv1a64_hex(const std::string& bytes);

}  // namespace rk

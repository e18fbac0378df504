#include "rotorkit/kernel/model.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <functional>
#include <map>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "aero_coupling.hpp"
#include "aero_input.hpp"
#include "rotorkit/airloads.hpp"
#include "rotorkit/inflow.hpp"
#include "rotorkit/error.hpp"
#include "rotorkit/registry.hpp"

namespace rk {

namespace {

Eigen::Matrix3d rot_z(double angle) { return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Node lookup for one instance: positions in the instance's own axes (a blade element sees the
// reference blade's geometry whichever blade it belongs to); the rotor subsystem it is in.
class ModelBuildContext final : public BuildContext {
 public:
  ModelBuildContext(const std::map<std::string, const NodeInfo*>& nodes, std::filesystem::path folder, const std::vector<RotorInput>& rotors)
      : nodes_(nodes), folder_(std::move(folder)) {
    for (const auto& r : rotors) {
      RotorInfo info{r.name, static_cast<int>(r.blades), r.omega, r.direction};
      for (const auto& [_, n] : nodes_)  // radius: the farthest node of the rotor's frame from its shaft
        if (n->frame == r.name) info.radius = std::max(info.radius, std::hypot(n->position.x(), n->position.y()));
      rotors_.push_back(std::move(info));
    }
  }
  const NodeInfo& node(const std::string& name) const override {
    const NodeInfo& n = lookup(name);
    if (axes_angle_ == 0.0) return n;
    NodeInfo& local = local_[name];
    local = n;
    local.position = rot_z(-axes_angle_) * n.position;
    return local;
  }
  const NodeInfo& lookup(const std::string& name) const {
    auto it = nodes_.find(name);
    if (it == nodes_.end()) {
      std::vector<std::string> names;
      for (const auto& [n, _] : nodes_) names.push_back(n);
      std::string near = closest_match(name, names);
      throw Error(fmt::format("node '{}' is not defined{}", name, near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
    }
    return *it->second;
  }
  std::filesystem::path resolve_path(const std::string& path) const override {
    std::filesystem::path p(path);
    return p.is_absolute() ? p : folder_ / p;
  }
  const std::string& instance_name() const override { return instance_; }
  const RotorInfo* rotor() const override { return rotor_; }
  void set_instance(const InstanceInput& in) {
    instance_ = in.name;
    axes_angle_ = in.axes_angle;
    local_.clear();
    rotor_ = nullptr;  // the instance's frame names its rotor subsystem ("global": none)
    for (const auto& r : rotors_)
      if (r.name == in.frame) rotor_ = &r;
  }

 private:
  const std::map<std::string, const NodeInfo*>& nodes_;
  mutable std::map<std::string, NodeInfo> local_;
  double axes_angle_ = 0.0;
  std::filesystem::path folder_;
  std::string instance_;
  std::vector<RotorInfo> rotors_;
  const RotorInfo* rotor_ = nullptr;
};

// Build one instance through its factory; every failure is reported with where it was declared.
template <class I>
std::unique_ptr<I> build(const Registry& registry, const InstanceInput& in, const Params& params, ModelBuildContext& ctx) {
  ctx.set_instance(in);
  const ModelInfo& info = registry.find(in.interface, in.type);
  try {
    return registry.create<I>(in.type, params, ctx);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}: {}", in.where.str(), in.describe(), e.what()), e.code());
  } catch (const std::exception& e) {
    throw Error(fmt::format("{}: {}: plugin '{}' ({}) failed to build it: {}", in.where.str(), in.describe(), info.plugin,
                            info.library, e.what()),
                ExitCode::plugin_error);
  } catch (...) {
    throw Error(fmt::format("{}: {}: plugin '{}' ({}) failed to build it: its constructor threw an exception that is not a std::exception",
                            in.where.str(), in.describe(), info.plugin, info.library),
                ExitCode::plugin_error);
  }
}

// An element's evaluate(). An exception that is not an rk::Error is a fault of the element's
// plugin: reported with the instance (file:line) and its plugin, not blamed on the analysis that
// asked for the residual. (An aerodynamic element's plugin is its airloads model's.)
void evaluate_element(const Registry& registry, const ElementInstance& inst, const ElementState& st, ElementResult& res) {
  auto fault = [&](const std::string& what) {
    const InstanceInput& in = *inst.input;
    const std::string interface = in.interface == "aerodynamics" ? "airloads" : in.interface;
    std::string plugin;
    if (registry.contains(interface, in.type)) {
      const ModelInfo& info = registry.find(interface, in.type);
      plugin = fmt::format(" (plugin '{}', {})", info.plugin, info.library);
    }
    return Error(fmt::format("{}: {}{} failed to evaluate at t = {} s: {}", in.where.str(), in.describe(), plugin, st.time, what),
                 ExitCode::plugin_error);
  };
  try {
    inst.element->evaluate(st, res);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw fault(e.what());
  } catch (...) {
    throw fault("it threw an exception that is not a std::exception");
  }
}

}  // namespace

AssembledModel::~AssembledModel() = default;

AssembledModel::AssembledModel(const ModelInput& input, const Registry& registry, const std::vector<double>* control_values)
    : input_(input), registry_(registry) {
  for (const auto& c : input.controls) control_values_.push_back(c.value);
  if (control_values) {
    if (control_values->size() != control_values_.size())
      throw Error(fmt::format("internal: {} control values for {} controls", control_values->size(), control_values_.size()),
                  ExitCode::internal_error);
    control_values_ = *control_values;
  }
  global_frame_ = controlled_global_frame(input, &control_values_);
  frames_.push_back({"global", nullptr, &global_frame_});
  for (const auto& r : input.rotors) frames_.push_back({r.name, &r, &global_frame_});
  auto frame_index = [&](const std::string& name) {
    for (std::size_t i = 0; i < frames_.size(); ++i)
      if (frames_[i].name == name) return static_cast<int>(i);
    return 0;
  };

  std::map<std::string, const NodeInfo*> by_name;
  std::map<std::string, int> node_index;
  for (const auto* n : input.all_nodes()) {
    node_index[n->info.name] = static_cast<int>(nodes_.size());
    nodes_.push_back(n->info);
    node_axes_.push_back(n->axes_angle);
    for (int k = 0; k < dof_count(n->info.kind); ++k) {
      full_blade_.push_back(n->blade);
      full_local_.push_back((n->local.empty() ? n->info.name : n->local) + "." + dof_name(n->info.kind, k));
      full_frame_.push_back(n->info.frame);
    }
  }
  for (const auto& n : nodes_) by_name[n.name] = &n;
  for (const auto& n : nodes_) {
    node_offset_.push_back(full_size_);
    for (int k = 0; k < dof_count(n.kind); ++k) full_labels_.push_back(n.name + "." + dof_name(n.kind, k));
    full_size_ += dof_count(n.kind);
  }

  std::filesystem::path folder = input.file.parent_path().empty() ? "." : input.file.parent_path();
  ModelBuildContext ctx(by_name, folder, input.rotors);
  // Map an element's nodes to full DOFs (with the axes rotations between node and element) and
  // append its internal DOFs.
  auto attach = [&](ElementInstance& inst, const std::vector<std::string>& internal_labels) {
    const InstanceInput* e = inst.input;
    bool rotate = false;
    for (const auto& name : inst.element->node_names()) {
      auto it = node_index.find(name);
      if (it == node_index.end())
        throw Error(fmt::format("{}: {}: node '{}' is not defined", e->where.str(), e->describe(), name));
      const NodeInfo& node = nodes_[it->second];
      if (node.frame != e->frame && !inst.element->traits().spans_frames)
        throw Error(fmt::format("{}: {} is in frame '{}' but its node '{}' is in frame '{}'; an element connects nodes of one frame",
                                e->where.str(), e->describe(), e->frame, name, node.frame));
      for (int k = 0; k < dof_count(node.kind); ++k) inst.dofs.push_back(node_offset_[it->second] + k);
      if (node.kind == NodeKind::six_dof) {
        const double d = node_axes_[it->second] - e->axes_angle;
        rotate = rotate || d != 0.0;
        inst.axes.push_back(rot_z(d)), inst.axes.push_back(rot_z(d));
      } else {
        inst.axes.push_back(Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN()));  // marks a scalar DOF
      }
    }
    if (!rotate) inst.axes.clear();
    for (int k = 0; k < inst.element->internal_state_count(); ++k) {
      inst.dofs.push_back(full_size_++);
      const std::string tail = k < static_cast<int>(internal_labels.size()) ? internal_labels[static_cast<std::size_t>(k)] : fmt::format("x{}", k);
      full_labels_.push_back(fmt::format("{}.{}", e->name, tail));
      // Internal DOFs of a blade ("..._bK" in the label) pair up across blades for the multiblade transform.
      int blade = e->blade;
      std::string local = blade >= 0 ? e->name.substr(0, e->name.rfind("_b")) + "." + tail : e->name + "." + tail;
      if (blade < 0 && !internal_labels.empty()) {
        const std::size_t at = tail.substr(0, tail.find('.')).rfind("_b");
        if (at != std::string::npos) {
          std::size_t end = at + 2;
          while (end < tail.size() && std::isdigit(static_cast<unsigned char>(tail[end]))) ++end;
          if (end > at + 2) blade = std::stoi(tail.substr(at + 2, end - at - 2)) - 1, local = e->name + "." + tail.substr(0, at) + tail.substr(end);
        }
      }
      full_blade_.push_back(blade);
      full_local_.push_back(local);
      full_frame_.push_back(e->frame);
    }
  };
  for (const auto* e : input.all_elements()) {
    ElementInstance inst;
    inst.input = e;
    inst.frame = frame_index(e->frame);
    inst.element = build<Element>(registry, *e, controlled_params(input, registry, *e, &control_values_), ctx);
    attach(inst, {});
    elements_.push_back(std::move(inst));
  }
  refuse_algebraic_loops();

  // The aerodynamic model: its airloads and inflow models, and one element per supercomponent with
  // an airloads model that puts its loads into the residual (aero_coupling.cpp).
  aero_ = input.aero;
  link_aero_nodes(aero_, node_index);
  for (std::size_t i = 0; i < aero_.supercomponents.size(); ++i) {
    Supercomponent& sc = aero_.supercomponents[i];
    if (!input.aero_airloads[i].type.empty()) sc.airloads_model = build<Airloads>(registry, input.aero_airloads[i], input.aero_airloads[i].params, ctx);
    if (i < input.aero_inflow.size() && !input.aero_inflow[i].type.empty())
      sc.inflow_model = build<Inflow>(registry, input.aero_inflow[i], input.aero_inflow[i].params, ctx);
    if (!sc.airloads_model) {
      if (sc.inflow_model)
        throw Error(fmt::format("{}: rotor '{}' has an inflow model but no airloads model to compute its loads", input.aero_inflow[i].where.str(),
                                sc.name));
      continue;
    }
    InstanceInput& in = aero_instances_.emplace_back();
    in.interface = "aerodynamics", in.type = sc.airloads, in.name = sc.name, in.where = input.aero_airloads[i].where, in.frame = sc.frame;
    ElementInstance inst;
    inst.input = &in;
    inst.frame = frame_index(sc.frame);
    const int fi = inst.frame;
    try {
      auto coupling = std::make_unique<AeroCoupling>(sc, nodes_, [this, fi](double t) { return frames_[static_cast<std::size_t>(fi)].at(t); });
      const std::vector<std::string> labels = coupling->internal_labels();
      inst.element = std::move(coupling);
      attach(inst, labels);
    } catch (const SolverError&) {
      throw;
    } catch (const Error& e) {
      throw Error(fmt::format("{}: supercomponent '{}': {}", in.where.str(), sc.name, e.what()), e.code());
    }
    aero_elements_.emplace_back(elements_.size(), i);
    elements_.push_back(std::move(inst));
  }

  // Constraint equations are written in their instance's axes: map terms on six-DOF nodes whose
  // DOF axes differ (a blade's root tied to the hub) back to the nodes' own axes.
  std::vector<std::pair<const InstanceInput*, std::vector<LinearConstraintEquation>>> eqs;
  for (const auto* c : input.all_constraints()) {
    auto constraint = build<Constraint>(registry, *c, controlled_params(input, registry, *c, &control_values_), ctx);
    std::vector<LinearConstraintEquation> list = constraint->equations();
    for (auto& eq : list) {
      LinearConstraintEquation out{{}, {}, eq.rhs};
      for (std::size_t k = 0; k < eq.dofs.size() && k < eq.coefficients.size(); ++k) {
        auto it = node_index.find(eq.dofs[k].node);
        const double d = it == node_index.end() || nodes_[it->second].kind != NodeKind::six_dof ? 0.0 : node_axes_[it->second] - c->axes_angle;
        if (d == 0.0 || eq.dofs[k].dof < 0 || eq.dofs[k].dof > 5) {
          out.dofs.push_back(eq.dofs[k]), out.coefficients.push_back(eq.coefficients[k]);
          continue;
        }
        const Eigen::Matrix3d G = rot_z(d);  // element-axes component = G row . node components
        const int block = eq.dofs[k].dof / 3 * 3, row = eq.dofs[k].dof % 3;
        for (int j = 0; j < 3; ++j)
          if (G(row, j) != 0.0) out.dofs.push_back({eq.dofs[k].node, block + j}), out.coefficients.push_back(eq.coefficients[k] * G(row, j));
      }
      if (eq.dofs.size() != eq.coefficients.size()) out = eq;  // reported by the elimination
      eq = std::move(out);
    }
    eqs.emplace_back(c, std::move(list));
  }
  eliminate_constraints(eqs);
}

// Direct-feedthrough pairs of the elements (rk::Feedthrough: an output DOF fixed algebraically by
// an input DOF) as a graph over full DOFs; a cycle is an algebraic loop, refused with every
// element in it.
void AssembledModel::refuse_algebraic_loops() const {
  std::map<int, std::vector<std::pair<int, std::size_t>>> follows;  // output -> (input, element)
  for (std::size_t i = 0; i < elements_.size(); ++i)
    if (const auto* f = dynamic_cast<const Feedthrough*>(elements_[i].element.get()))
      for (const FeedthroughPair& p : f->feedthrough())
        follows[elements_[i].dofs.at(static_cast<std::size_t>(p.output))].emplace_back(elements_[i].dofs.at(static_cast<std::size_t>(p.input)), i);
  std::map<int, int> colour;  // 1 on the path, 2 done
  std::vector<std::pair<int, std::size_t>> path;  // (DOF, element that fixes it from the next one)
  std::function<void(int)> visit = [&](int dof) {
    colour[dof] = 1;
    auto it = follows.find(dof);
    if (it != follows.end())
      for (const auto& [in, elem] : it->second) {
        path.emplace_back(dof, elem);
        if (colour[in] == 1) {
          std::size_t start = 0;
          while (path[start].first != in) ++start;
          std::string chain, who;
          for (std::size_t k = start; k < path.size(); ++k) {
            chain += full_labels_[static_cast<std::size_t>(path[k].first)] + " <- ";
            const InstanceInput* e = elements_[path[k].second].input;
            who += fmt::format("{}{} at {}", k == start ? "" : ", ", e->describe(), e->where.str());
          }
          const InstanceInput* first = elements_[path[start].second].input;
          throw Error(fmt::format("{}: {}: feedback with no dynamics (an algebraic loop): {}{}, each arrow a direct term of {}; "
                                  "give one of them dynamics (a lag) or no direct term",
                                  first->where.str(), first->describe(), chain, full_labels_[static_cast<std::size_t>(in)], who));
        }
        if (colour[in] == 0) visit(in);
        path.pop_back();
      }
    colour[dof] = 2;
  };
  for (const auto& [dof, _] : follows)
    if (colour[dof] == 0) visit(dof);
}

std::vector<ControlInfo> AssembledModel::controls() const {
  std::vector<ControlInfo> out;
  for (std::size_t i = 0; i < input_.controls.size(); ++i) out.push_back({input_.controls[i].name, input_.controls[i].unit, control_values_[i]});
  return out;
}

void AssembledModel::residual_at_controls(const SystemState& s, const Eigen::VectorXd& u, Eigen::VectorXd& R) const {
  if (u.size() == static_cast<Eigen::Index>(control_values_.size()) && std::equal(control_values_.begin(), control_values_.end(), u.data()))
    return residual(s, R);
  at_controls(u)->residual(s, R);
}

std::shared_ptr<const System> AssembledModel::at_controls(const Eigen::VectorXd& u) const {
  if (u.size() != static_cast<Eigen::Index>(control_values_.size()))
    throw Error(fmt::format("{} control values given for the model's {} controls", u.size(), control_values_.size()));
  const std::vector<double> values(u.data(), u.data() + u.size());
  std::lock_guard lock(at_controls_mutex_);
  auto it = at_controls_.find(values);
  if (it == at_controls_.end()) {
    if (at_controls_.size() >= 64) at_controls_.clear();
    auto model = std::make_shared<AssembledModel>(input_, registry_, &values);
    // Controls set parameters and prescribed values, never which DOFs are independent.
    if (model->dof_labels() != labels_)
      throw Error(fmt::format("the controls at other values change the model's independent DOFs ({} instead of {}); a control may set "
                              "parameters and prescribed values, not which DOFs are free",
                              model->size(), size()));
    it = at_controls_.emplace(values, std::move(model)).first;
  }
  return it->second;
}

FrameMotion AssembledModel::frame_motion(const std::string& frame, double t) const {
  for (const auto& f : frames_)
    if (f.name == frame) return f.at(t);
  throw Error(fmt::format("the model has no frame '{}'", frame));
}

// The global frame moves steadily (velocity V, angular rate w_g, gravity g, all in global axes:
// V and g turned from the heading axes they are written in by the attitude);
// a rotor frame turns with O(t) = R0 R_z(dir Omega t) about its hub h, R0 taking z to the shaft:
//   omega_F = O^T w_g + dir Omega e_z,   omega_dot_F = O^T (w_g x (O dir Omega e_z)),
//   a_F = O^T (w_g x V - g + w_g x (w_g x h)),   v_F = O^T (V + w_g x h)   (in the frame's axes).
// Gravity enters as an origin acceleration of -g.
FrameMotion AssembledModel::Frame::at(double t) const {
  FrameMotion f;
  const Eigen::Vector3d w = global->angular_rate, V = global->velocity_in_axes(), a = w.cross(V) - global->gravity_in_axes();
  if (!rotor) {
    f.omega = w, f.origin_velocity = V, f.origin_acceleration = a;
    return f;
  }
  const Eigen::Matrix3d R0 = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), rotor->shaft_axis).toRotationMatrix();
  const Eigen::Matrix3d O = R0 * rot_z(rotor->direction * rotor->omega * t);
  const Eigen::Vector3d spin(0, 0, rotor->direction * rotor->omega), h = rotor->hub_position;
  f.omega = O.transpose() * w + spin;
  f.omega_dot = O.transpose() * w.cross(O * spin);
  f.origin_velocity = O.transpose() * (V + w.cross(h));
  f.origin_acceleration = O.transpose() * (a + w.cross(w.cross(h)));
  f.azimuth = rotor->omega * t;
  f.orientation = O;
  return f;
}

std::vector<RotorInfo> AssembledModel::rotors() const {
  std::vector<RotorInfo> out;
  for (const auto& r : input_.rotors) out.push_back({r.name, static_cast<int>(r.blades), r.omega, r.direction});
  return out;
}

std::vector<BladeDof> AssembledModel::blade_dofs() const {
  std::vector<BladeDof> out;
  for (int j = 0; j < size(); ++j) {
    const int f = full_of_independent_[j];
    if (full_blade_[f] >= 0) out.push_back({j, full_frame_[f], full_blade_[f], full_local_[f]});
  }
  return out;
}

// Eliminate all linear constraints together: each equation, after substituting the DOFs already
// eliminated, makes its largest-coefficient DOF dependent. An equation that reduces to nothing is
// redundant (0 = 0) or contradictory (0 = g != 0) and is reported, never silently dropped.
void AssembledModel::eliminate_constraints(
    const std::vector<std::pair<const InstanceInput*, std::vector<LinearConstraintEquation>>>& eqs) {
  struct Expr {
    std::map<int, double> terms;
    double constant = 0.0;
  };
  std::map<std::string, int> node_index;
  for (std::size_t i = 0; i < nodes_.size(); ++i) node_index[nodes_[i].name] = static_cast<int>(i);
  std::map<int, Expr> dependent;
  for (const auto& [in, list] : eqs) {
    for (const auto& eq : list) {
      if (eq.dofs.size() != eq.coefficients.size())
        throw Error(fmt::format("{}: {}: an equation has {} DOFs but {} coefficients", in->where.str(), in->describe(), eq.dofs.size(),
                                eq.coefficients.size()));
      Expr row;
      row.constant = eq.rhs;
      double scale = 0.0;
      for (std::size_t k = 0; k < eq.dofs.size(); ++k) {
        auto it = node_index.find(eq.dofs[k].node);
        if (it == node_index.end())
          throw Error(fmt::format("{}: {}: node '{}' is not defined", in->where.str(), in->describe(), eq.dofs[k].node));
        int n = it->second;
        if (eq.dofs[k].dof < 0 || eq.dofs[k].dof >= dof_count(nodes_[n].kind))
          throw Error(fmt::format("{}: {}: node '{}' has no DOF {}", in->where.str(), in->describe(), eq.dofs[k].node, eq.dofs[k].dof));
        int g = node_offset_[n] + eq.dofs[k].dof;
        double c = eq.coefficients[k];
        scale = std::max(scale, std::abs(c));
        if (auto d = dependent.find(g); d != dependent.end()) {
          for (const auto& [j, cj] : d->second.terms) row.terms[j] += c * cj;
          row.constant -= c * d->second.constant;
        } else {
          row.terms[g] += c;
        }
      }
      int pivot = -1;
      double best = 1e-12 * std::max(scale, 1.0);
      for (const auto& [j, cj] : row.terms)
        if (std::abs(cj) > best) best = std::abs(cj), pivot = j;
      if (pivot < 0) {
        std::string dofs;
        for (const auto& d : eq.dofs) dofs += (dofs.empty() ? "" : ", ") + d.node + "." + dof_name(nodes_[node_index[d.node]].kind, d.dof);
        if (std::abs(row.constant) > 1e-12 * std::max(1.0, std::abs(eq.rhs)))
          throw Error(fmt::format("{}: {} contradicts earlier constraints on {} (it asks for a different value of the same DOFs)",
                                  in->where.str(), in->describe(), dofs));
        throw Error(fmt::format("{}: {} is redundant: earlier constraints already fix {}", in->where.str(), in->describe(), dofs));
      }
      // q_pivot = (g - sum_{j != pivot} c_j q_j) / c_pivot
      Expr e;
      double cp = row.terms[pivot];
      e.constant = row.constant / cp;
      for (const auto& [j, cj] : row.terms)
        if (j != pivot && cj != 0.0) e.terms[j] = -cj / cp;
      for (auto& [d, ex] : dependent) {
        auto it = ex.terms.find(pivot);
        if (it == ex.terms.end()) continue;
        double c = it->second;
        ex.terms.erase(it);
        for (const auto& [j, cj] : e.terms) ex.terms[j] += c * cj;
        ex.constant += c * e.constant;
      }
      dependent[pivot] = std::move(e);
    }
  }
  std::vector<int> column(full_size_, -1);
  int n_ind = 0;
  for (int i = 0; i < full_size_; ++i)
    if (!dependent.count(i)) {
      column[i] = n_ind++;
      labels_.push_back(full_labels_[i]);
    }
  std::vector<Eigen::Triplet<double>> trips;
  q0_.setZero(full_size_);
  independent_of_.assign(full_size_, -1);
  for (int i = 0; i < full_size_; ++i) {
    if (column[i] >= 0) {
      trips.emplace_back(i, column[i], 1.0);
      full_of_independent_.push_back(i);
      independent_of_[i] = column[i];
      continue;
    }
    const Expr& e = dependent.at(i);
    q0_[i] = e.constant;
    double best = 0.0;
    for (const auto& [j, cj] : e.terms) {
      if (cj == 0.0) continue;
      trips.emplace_back(i, column[j], cj);
      if (std::abs(cj) > best) best = std::abs(cj), independent_of_[i] = column[j];
    }
  }
  T_.resize(full_size_, n_ind);
  T_.setFromTriplets(trips.begin(), trips.end());
  Tt_ = T_.transpose();
  unconstrained_ = dependent.empty();
  spdlog::debug("model: {} nodes, {} elements, {} DOFs, {} independent after constraints", nodes_.size(), elements_.size(),
                full_size_, n_ind);
}

void AssembledModel::assemble_full(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, double t,
                                   double load_scale, Eigen::VectorXd& R, SystemJacobians* J) const {
  R.setZero(full_size_);
  std::vector<Eigen::Triplet<double>> tk, tc, tm;
  ElementResult res;
  Eigen::VectorXd lq, lqd, lqdd;
  std::vector<FrameMotion> frames;
  for (const auto& f : frames_) frames.push_back(f.at(t));
  for (const auto& inst : elements_) {
    const int n = static_cast<int>(inst.dofs.size());
    FrameMotion turned;
    const FrameMotion& frame = local_state(inst, q, qd, qdd, frames, lq, lqd, lqdd, turned);
    ElementState st{lq, lqd, lqdd, t, load_scale, frame};
    res.reset(n, J != nullptr);
    evaluate_element(registry_, inst, st, res);
    // R_node = G^T R_element, K_node = G^T K_element G, block by block of three DOFs.
    for_each_axes_block(inst, [&](int row, const Eigen::Matrix3d& b) {
      res.residual.segment<3>(row) = b.transpose() * res.residual.segment<3>(row);
      if (!J) return;
      for (Eigen::MatrixXd* A : {&res.K, &res.C, &res.M}) A->middleRows<3>(row) = b.transpose() * A->middleRows<3>(row);
    });
    if (J)
      for_each_axes_block(inst, [&](int col, const Eigen::Matrix3d& b) {
        for (Eigen::MatrixXd* A : {&res.K, &res.C, &res.M}) A->middleCols<3>(col) = A->middleCols<3>(col) * b;
      });
    for (int a = 0; a < n; ++a) {
      if (!std::isfinite(res.residual[a]))
        throw SolverError(fmt::format("{}: {} returned a non-finite residual at {} (t = {} s)", inst.input->where.str(), inst.input->describe(),
                                      full_labels_[inst.dofs[a]], t));
      R[inst.dofs[a]] += res.residual[a];
    }
    if (!J) continue;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        if (res.K(a, b) != 0.0) tk.emplace_back(inst.dofs[a], inst.dofs[b], res.K(a, b));
        if (res.C(a, b) != 0.0) tc.emplace_back(inst.dofs[a], inst.dofs[b], res.C(a, b));
        if (res.M(a, b) != 0.0) tm.emplace_back(inst.dofs[a], inst.dofs[b], res.M(a, b));
      }
  }
  if (!J) return;
  auto make = [&](SparseMatrix& A, const std::vector<Eigen::Triplet<double>>& t) {
    A.resize(full_size_, full_size_);
    A.setFromTriplets(t.begin(), t.end());
  };
  make(J->K, tk), make(J->C, tc), make(J->M, tm);
}

template <class F>
void AssembledModel::for_each_axes_block(const ElementInstance& inst, F&& f) {
  int row = 0;
  for (const auto& b : inst.axes) {
    if (std::isnan(b(0, 0))) {
      row += 1;
      continue;
    }
    f(row, b);
    row += 3;
  }
}

const FrameMotion& AssembledModel::local_state(const ElementInstance& inst, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                               const Eigen::VectorXd& qdd, const std::vector<FrameMotion>& frames, Eigen::VectorXd& lq,
                                               Eigen::VectorXd& lqd, Eigen::VectorXd& lqdd, FrameMotion& turned) const {
  const int n = static_cast<int>(inst.dofs.size());
  lq.resize(n), lqd.resize(n), lqdd.resize(n);
  for (int k = 0; k < n; ++k) lq[k] = q[inst.dofs[k]], lqd[k] = qd[inst.dofs[k]], lqdd[k] = qdd[inst.dofs[k]];
  // q_element = G q_node on each block of three (G block diagonal).
  for_each_axes_block(inst, [&](int row, const Eigen::Matrix3d& b) {
    lq.segment<3>(row) = b * lq.segment<3>(row);
    lqd.segment<3>(row) = b * lqd.segment<3>(row);
    lqdd.segment<3>(row) = b * lqdd.segment<3>(row);
  });
  // The frame motion in the element's own axes (a blade copy's axes are turned by its azimuth).
  const double angle = inst.input->axes_angle;
  const FrameMotion& f = frames[static_cast<std::size_t>(inst.frame)];
  if (angle == 0.0) return f;
  const Eigen::Matrix3d Rt = rot_z(-angle);
  turned = f;
  turned.omega = Rt * f.omega, turned.omega_dot = Rt * f.omega_dot;
  turned.origin_velocity = Rt * f.origin_velocity, turned.origin_acceleration = Rt * f.origin_acceleration;
  turned.orientation = f.orientation * rot_z(angle);
  return turned;
}

void AssembledModel::aero_loads(const SystemState& s, AeroLoads& out) const {
  out = {};
  if (aero_elements_.empty()) return;
  const Eigen::VectorXd q = expand(s.q, false), qd = expand(s.qd, true), qdd = expand(s.qdd, true);
  std::vector<FrameMotion> frames;
  for (const auto& f : frames_) frames.push_back(f.at(s.time));
  Eigen::VectorXd lq, lqd, lqdd;
  for (const auto& [e, sc] : aero_elements_) {
    const ElementInstance& inst = elements_[e];
    FrameMotion turned;
    const FrameMotion& frame = local_state(inst, q, qd, qdd, frames, lq, lqd, lqdd, turned);
    const ElementState st{lq, lqd, lqdd, s.time, s.load_scale, frame};
    static_cast<const AeroCoupling&>(*inst.element).report(st, static_cast<int>(sc), out);
  }
}

void AssembledModel::residual(const SystemState& s, Eigen::VectorXd& R) const {
  if (unconstrained_) {
    assemble_full(s.q, s.qd, s.qdd, s.time, s.load_scale, R, nullptr);
    return;
  }
  Eigen::VectorXd full;
  assemble_full(expand(s.q, false), expand(s.qd, true), expand(s.qdd, true), s.time, s.load_scale, full, nullptr);
  R = Tt_ * full;
}

void AssembledModel::jacobians(const SystemState& s, Eigen::VectorXd& R, SystemJacobians& J) const {
  // Without constraints T = I: skip the three sparse products (a fifth of a small model's step).
  if (unconstrained_) {
    assemble_full(s.q, s.qd, s.qdd, s.time, s.load_scale, R, &J);
    return;
  }
  Eigen::VectorXd full;
  SystemJacobians F;
  assemble_full(expand(s.q, false), expand(s.qd, true), expand(s.qdd, true), s.time, s.load_scale, full, &F);
  R = Tt_ * full;
  J.K = Tt_ * F.K * T_;
  J.C = Tt_ * F.C * T_;
  J.M = Tt_ * F.M * T_;
}

Eigen::VectorXd AssembledModel::full_residual(const SystemState& s) const {
  Eigen::VectorXd full;
  assemble_full(expand(s.q, false), expand(s.qd, true), expand(s.qdd, true), s.time, s.load_scale, full, nullptr);
  return full;
}

Eigen::VectorXd AssembledModel::expand(const Eigen::VectorXd& q_hat, bool rates) const {
  Eigen::VectorXd q = T_ * q_hat;
  if (!rates) q += q0_;
  return q;
}

std::vector<std::string> AssembledModel::elements_at(int full_dof) const {
  std::vector<std::string> out;
  for (const auto& inst : elements_)
    for (int d : inst.dofs)
      if (d == full_dof) {
        out.push_back(fmt::format("{} '{}'", inst.input->type, inst.input->name));
        break;
      }
  return out;
}

int AssembledModel::independent_of(int full_dof) const { return independent_of_.at(full_dof); }

}  // namespace rk

// Per-element residuals and the blades' nodes: what internal loads (rotorkit/numerics/blade_loads.hpp)
// are computed from. Each element is evaluated as in assembly (its local state, its frame's motion
// in its axes) and its node rows turned back into the nodes' own DOF axes, R_node = G^T R_element.
namespace rk {

std::vector<ElementResidual> AssembledModel::element_residuals(const SystemState& s) const {
  const Eigen::VectorXd q = expand(s.q, false), qd = expand(s.qd, true), qdd = expand(s.qdd, true);
  std::vector<FrameMotion> frames;
  for (const auto& f : frames_) frames.push_back(f.at(s.time));
  std::vector<ElementResidual> out;
  out.reserve(elements_.size());
  ElementResult res;
  Eigen::VectorXd lq, lqd, lqdd;
  for (const auto& inst : elements_) {
    FrameMotion turned;
    const FrameMotion& frame = local_state(inst, q, qd, qdd, frames, lq, lqd, lqdd, turned);
    const ElementState st{lq, lqd, lqdd, s.time, s.load_scale, frame};
    res.reset(static_cast<int>(inst.dofs.size()), false);
    evaluate_element(registry_, inst, st, res);
    for_each_axes_block(inst, [&](int row, const Eigen::Matrix3d& b) { res.residual.segment<3>(row) = b.transpose() * res.residual.segment<3>(row); });
    ElementResidual& e = out.emplace_back();
    e.name = inst.input->name, e.applies_loads = inst.element->traits().applies_loads;
    for (const auto& [element, sc] : aero_elements_)
      if (&elements_[element] == &inst) e.supercomponent = static_cast<int>(sc);
    // The node DOFs come first, node after node; the node of a full DOF is the last whose offset is not past it.
    const int node_dofs = static_cast<int>(inst.dofs.size()) - inst.element->internal_state_count();
    for (int k = 0; k < node_dofs;) {
      const int n = static_cast<int>(std::upper_bound(node_offset_.begin(), node_offset_.end(), inst.dofs[static_cast<std::size_t>(k)]) -
                                     node_offset_.begin()) - 1;
      e.nodes.push_back(n);
      k += dof_count(nodes_[static_cast<std::size_t>(n)].kind);
    }
    e.residual = res.residual.head(node_dofs);
  }
  return out;
}

std::vector<BladeNode> AssembledModel::blade_nodes() const {
  std::vector<BladeNode> out;
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    const auto f = static_cast<std::size_t>(node_offset_[n]);
    if (full_blade_[f] < 0) continue;
    const std::string& label = full_local_[f];  // "<name on the reference blade>.<dof>"
    out.push_back({static_cast<int>(n), nodes_[n].frame, full_blade_[f], node_axes_[n], label.substr(0, label.rfind('.'))});
  }
  return out;
}

}  // namespace rk

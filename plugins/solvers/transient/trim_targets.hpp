#pragma once
// The targets of `trim` and `initial_trim`: a rotor quantity's period mean ("ct_sigma") or a
// DOF's harmonic ("flap_b1.ry:1c"), and the rotor quantities a target may name.
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <rotorkit/aero_model.hpp>
#include <rotorkit/error.hpp>
#include <rotorkit/system.hpp>

namespace rk_time {

// The rotor quantities a target may name, and where RotorAeroLoads keeps each.
struct RotorQuantity {
  const char* name;
  double rk::RotorAeroLoads::*field;
};
inline constexpr RotorQuantity rotor_quantities[] = {
    {"thrust", &rk::RotorAeroLoads::thrust}, {"h_force", &rk::RotorAeroLoads::h_force}, {"y_force", &rk::RotorAeroLoads::y_force},
    {"roll", &rk::RotorAeroLoads::roll},     {"pitch", &rk::RotorAeroLoads::pitch},     {"torque", &rk::RotorAeroLoads::torque},
    {"power", &rk::RotorAeroLoads::power},   {"ct", &rk::RotorAeroLoads::ct},           {"cq", &rk::RotorAeroLoads::cq},
    {"cp", &rk::RotorAeroLoads::cp},         {"ct_sigma", &rk::RotorAeroLoads::ct_sigma}};

inline const RotorQuantity* rotor_quantity(const std::string& name) {
  for (const auto& q : rotor_quantities)
    if (name == q.name) return &q;
  return nullptr;
}

// "ct_sigma" (a rotor quantity), "flap_b1.ry:1c" (a DOF's harmonic: 0, 1c, 1s, 2c, ...) or
// "cg.uz:reaction" (the period mean of the reaction at a held node DOF: what a restraint of the
// airframe must supply, zero in free flight).
struct Target {
  std::string text;
  std::string quantity;  // rotor quantity, or the DOF label ("node.dof")
  bool harmonic = false;
  int order = 0;
  bool sine = false;
  bool reaction = false;
  double value = 0.0;
};

inline Target parse_target(const std::string& text, double value) {
  Target t{text, text, false, 0, false, false, value};
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) {
    if (!rotor_quantity(text)) {
      std::vector<std::string> names;
      for (const auto& q : rotor_quantities) names.push_back(q.name);
      throw rk::Error(fmt::format("trim target '{}' is neither a rotor quantity ({}) nor a DOF harmonic such as \"flap_b1.ry:1c\"", text,
                                  fmt::join(names, ", ")));
    }
    return t;
  }
  if (text.substr(colon + 1) == "reaction") {
    t.reaction = true, t.quantity = text.substr(0, colon);
    if (t.quantity.find('.') == std::string::npos)
      throw rk::Error(fmt::format("trim target '{}': expected \"<node>.<dof>:reaction\", e.g. \"cg.uz:reaction\"", text));
    return t;
  }
  t.harmonic = true, t.quantity = text.substr(0, colon);
  const std::string h = text.substr(colon + 1);
  std::size_t used = 0;
  int n = -1;
  try {
    n = std::stoi(h, &used);
  } catch (const std::exception&) {
    n = -1;
  }
  const std::string rest = used < h.size() ? h.substr(used) : "";
  if (n < 0 || t.quantity.empty() || (n == 0 && !rest.empty()) || (n > 0 && rest != "c" && rest != "s"))
    throw rk::Error(fmt::format("trim target '{}': expected a DOF and a harmonic after ':' (0, 1c, 1s, 2c, ...)", text));
  t.order = n, t.sine = rest == "s";
  return t;
}

// The controls `analysis` moves (indices into the model's `controls`): those named in `chosen`,
// or all of them; as many as there are targets. `verb`: what it does to them ("move", "set").
inline std::vector<int> moved_controls(const std::vector<rk::ControlInfo>& controls, const std::vector<std::string>& chosen, std::size_t targets,
                                       const std::string& analysis, const std::string& verb) {
  std::vector<int> moved;
  for (std::size_t i = 0; i < controls.size() && chosen.empty(); ++i) moved.push_back(static_cast<int>(i));
  for (const auto& name : chosen) {
    std::size_t i = 0;
    while (i < controls.size() && controls[i].name != name) ++i;
    if (i == controls.size()) throw rk::Error(fmt::format("{} control '{}' is not one of the model's [[controls]]", analysis, name));
    moved.push_back(static_cast<int>(i));
  }
  if (moved.empty()) throw rk::Error(fmt::format("{} needs [[controls]] to {}; the model has none", analysis, verb));
  if (moved.size() != targets)
    throw rk::Error(fmt::format("{} {}s {} controls to meet {} targets; give as many targets as controls", analysis, verb, moved.size(), targets));
  return moved;
}

}  // namespace rk_time

// Out-of-line destructors of every interface: one vtable and typeinfo per interface, in the
// kernel, so exceptions and dynamic_cast work across plugin boundaries.
#include <fmt/format.h>

#include "rotorkit/rotorkit.hpp"

namespace rk {

Error::~Error() = default;
SolverError::~SolverError() = default;
Element::~Element() = default;
Feedthrough::~Feedthrough() = default;
Constraint::~Constraint() = default;
Airloads::~Airloads() = default;
Inflow::~Inflow() = default;
Interference::~Interference() = default;
System::~System() = default;
void System::aero_loads(const SystemState&, AeroLoads& out) const { out = {}; }
OutputSink::~OutputSink() = default;
AnalysisContext::~AnalysisContext() = default;
Analysis::~Analysis() = default;
BuildContext::~BuildContext() = default;

const char* kernel_abi_tag() { return ROTORKIT_ABI_TAG; }

int dof_index(NodeKind kind, const std::string& name) {
  if (kind == NodeKind::scalar) return name == "q" ? 0 : -1;
  for (int i = 0; i < 6; ++i)
    if (name == six_dof_names[i]) return i;
  return -1;
}

int dof_of(const NodeInfo& n, const std::string& name) {
  const int d = dof_index(n.kind, name);
  if (d < 0)
    throw Error(fmt::format("node '{}' has no DOF '{}' (expected {})", n.name, name, n.kind == NodeKind::scalar ? "q" : "ux, uy, uz, rx, ry or rz"));
  return d;
}

std::string dof_name(NodeKind kind, int index) {
  if (kind == NodeKind::scalar) return "q";
  return six_dof_names.at(index);
}

}  // namespace rk

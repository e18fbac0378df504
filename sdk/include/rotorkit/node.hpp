#pragma once
// Nodes carry the structural degrees of freedom. A six-DOF node has three displacements and
// three small rotations (ux, uy, uz, rx, ry, rz) in its frame; a scalar node has one DOF
// (a hinge angle, an internal beam DOF, a drive-train angle).
#include <array>
#include <string>

#include <Eigen/Core>

namespace rk {

enum class NodeKind { six_dof, scalar };

inline int dof_count(NodeKind k) { return k == NodeKind::six_dof ? 6 : 1; }

inline constexpr std::array<const char*, 6> six_dof_names = {"ux", "uy", "uz", "rx", "ry", "rz"};

struct NodeInfo {
  std::string name;
  NodeKind kind = NodeKind::six_dof;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // reference position in its frame, m
  std::string frame = "global";
};

// Index of a DOF name within a node ("ux" -> 0, ..., "rz" -> 5; scalar nodes: "q" -> 0), or -1.
int dof_index(NodeKind kind, const std::string& dof_name);
std::string dof_name(NodeKind kind, int index);
// The same for a node, throwing rk::Error "node 'a' has no DOF 'x' (expected ...)" when it has none.
int dof_of(const NodeInfo& node, const std::string& dof_name);

}  // namespace rk

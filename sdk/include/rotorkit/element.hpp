#pragma once
// Element: the structural building block. The residual convention of the whole system is
//
//     R(t, q, q', q'') = M q'' + C q' + f_int(q) - s * f_ext(t) = 0,
//
// with K = dR/dq, C = dR/dq', M = dR/dq'' (exact tangents of R, not approximations).
// `s` is the load scale used by load stepping; elements applying external loads multiply
// them by it. An element's local DOF vector is the concatenation of its nodes' DOFs in the
// order of node_names() (6 per six-DOF node, 1 per scalar node), followed by its internal
// DOFs: the element's own unknowns that no other element sees (modal coordinates, aerodynamic
// or damper states). They enter R, K, C, M like node DOFs; first-order states have M rows = 0.
//
// Thread safety: evaluate() is const and may be called concurrently on different elements.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rotorkit/frame.hpp"

namespace rk {

struct ElementState {
  const Eigen::VectorXd& q;    // local DOFs (displacements from the reference configuration)
  const Eigen::VectorXd& qd;   // their rates
  const Eigen::VectorXd& qdd;  // their accelerations
  double time = 0.0;           // s
  double load_scale = 1.0;     // load-stepping factor on external loads
  const FrameMotion& frame;    // prescribed motion of the element's frame
};

struct ElementResult {
  Eigen::VectorXd residual;  // size n
  Eigen::MatrixXd K, C, M;   // n x n, filled only when want_jacobians
  bool want_jacobians = true;

  void reset(int n, bool jacobians) {
    want_jacobians = jacobians;
    residual.setZero(n);
    if (jacobians) { K.setZero(n, n); C.setZero(n, n); M.setZero(n, n); }
  }
};

// What the conformance kit may assume about an element.
struct ElementTraits {
  bool grounded = false;          // attaches to ground: rigid-body motion is resisted by design
  bool applies_loads = false;     // produces external loads (skip the zero-force rigid-body check)
  bool symmetric_stiffness = true;  // conservative: K symmetric at the reference state
  bool spans_frames = false;      // may connect nodes of different frames (rotating-nonrotating couplings)
};

class Element {
 public:
  virtual ~Element();
  // Names of the nodes it connects, in local DOF order.
  virtual std::vector<std::string> node_names() const = 0;
  // Number of internal DOFs (see above).
  virtual int internal_state_count() const { return 0; }
  virtual ElementTraits traits() const { return {}; }
  virtual void evaluate(const ElementState& state, ElementResult& result) const = 0;
};

// Direct feedthrough, an optional second interface of an element (derive from both): the local
// DOFs whose row fixes them algebraically, with no dynamics, from another local DOF (a transfer
// function with a direct term, y = D u + ...). The kernel follows these pairs across all elements
// and refuses a cycle of them (an algebraic loop: feedback with no dynamics) in one sentence
// naming the file:line of every element in it.
struct FeedthroughPair {
  int output = 0;  // local DOF index of the algebraic output
  int input = 0;   // local DOF index it follows
};
class Feedthrough {
 public:
  virtual ~Feedthrough();
  virtual std::vector<FeedthroughPair> feedthrough() const = 0;
};

}  // namespace rk

#pragma once
// Geometry shared by two-point connector elements (springs, dampers, their nonlinear kin): the
// row vector P with P q = relative displacement (or rotation) of node 2 with respect to node 1
// along a direction, or of one node with respect to ground. On scalar nodes P picks the DOFs.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>

#include "rotorkit/error.hpp"
#include "rotorkit/params.hpp"
#include "rotorkit/registry.hpp"

namespace rk {

struct Connector {
  std::vector<std::string> nodes;  // 1 (to ground) or 2
  Eigen::RowVectorXd P;            // relative motion = P q

  // The parameters every connector declares: nodes, kind, direction.
  static ParamList params() {
    return {
        node_names("nodes", "one node (connected to ground) or two nodes").size(1, 2),
        text("kind", "translational acts on displacements, rotational on rotations (ignored on scalar nodes)")
            .one_of({"translational", "rotational"})
            .def(std::string("translational")),
        reals("direction", "1", "line of action (translational) or axis (rotational), global axes; normalised").size(3).def(std::vector<double>{1, 0, 0}),
    };
  }

  Connector(const Params& p, const BuildContext& ctx) : nodes(p.texts("nodes")) {
    const bool ground = nodes.size() == 1;
    std::vector<NodeKind> kinds;
    for (const auto& n : nodes) kinds.push_back(ctx.node(n).kind);
    if (!ground && kinds[0] != kinds[1])
      throw Error(fmt::format("nodes '{}' and '{}' are of different kinds (six_dof and scalar)", nodes[0], nodes[1]));
    if (kinds[0] == NodeKind::scalar) {
      P.setZero(ground ? 1 : 2);
      P[ground ? 0 : 1] = 1.0;
      if (!ground) P[0] = -1.0;
      return;
    }
    Eigen::Vector3d d(p.reals("direction").data());
    if (d.norm() == 0.0) throw Error("'direction' must not be the zero vector");
    d.normalize();
    const int offset = p.text("kind") == "rotational" ? 3 : 0;
    P.setZero(ground ? 6 : 12);
    if (ground) {
      P.segment<3>(offset) = d.transpose();
    } else {
      P.segment<3>(offset) = -d.transpose();
      P.segment<3>(6 + offset) = d.transpose();
    }
  }
};

// A scalar law f(x) with its exact slope f'(x), shared by the nonlinear connectors (force of a
// relative displacement, or of a relative velocity):
//   polynomial  f = sum_{k=1..n} c_k x^k   (odd: f = sum c_k sign(x) |x|^k, e.g. c2 v|v|)
//   table       points (x_i, f_i), x strictly increasing, interpolated by the monotone piecewise
//               cubic Hermite of Fritsch & Carlson (SIAM J. Numer. Anal. 17, 1980) with the
//               weighted-harmonic-mean slopes of Fritsch & Butland (1984, the "PCHIP" choice):
//               monotone data give a monotone curve. Beyond the ends f continues linearly with
//               the end slope, so f is C1 everywhere.
// Parameters: PREFIXcoefficients, PREFIXtable, PREFIXodd; exactly one of coefficients/table given.
struct ForceLaw {
  std::vector<double> coefficients;  // c_1..c_n
  std::vector<double> x, f, slope;   // table and node slopes
  bool odd = false;

  static ParamList params(const std::string& prefix, const std::string& what, const std::string& coef_unit,
                          const std::string& table_unit) {
    return {
        reals(prefix + "coefficients", coef_unit,
              "polynomial coefficients c1, c2, ... of " + what + " = c1 x + c2 x^2 + ... (unit of ck: output unit / input unit^k)")
            .def(std::vector<double>{}),
        matrix(prefix + "table", table_unit, "rows [x, f] of " + what + " as a table, x strictly increasing (monotone cubic interpolation)")
            .def(RealMatrix{}),
        flag(prefix + "odd", "polynomial as an odd function: ck sign(x) |x|^k (e.g. quadratic damping c2 v|v|)").def(false),
    };
  }

  ForceLaw() = default;
  ForceLaw(const Params& p, const std::string& prefix) : coefficients(p.reals(prefix + "coefficients")), odd(p.flag(prefix + "odd")) {
    const RealMatrix& t = p.matrix(prefix + "table");
    if (coefficients.empty() == t.empty())
      throw Error(fmt::format("give exactly one of '{0}coefficients' and '{0}table'", prefix));
    if (t.empty()) return;
    if (t.size() < 2) throw Error(fmt::format("'{}table' needs at least 2 rows", prefix));
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i].size() != 2) throw Error(fmt::format("row {} of '{}table' has {} entries; each row is [x, f]", i + 1, prefix, t[i].size()));
      if (i > 0 && !(t[i][0] > t[i - 1][0]))
        throw Error(fmt::format("'{}table' x values must increase strictly (row {} has {} after {})", prefix, i + 1, t[i][0], t[i - 1][0]));
      x.push_back(t[i][0]), f.push_back(t[i][1]);
    }
    const std::size_t n = x.size();
    std::vector<double> h(n - 1), delta(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) h[i] = x[i + 1] - x[i], delta[i] = (f[i + 1] - f[i]) / h[i];
    slope.assign(n, 0.0);
    slope[0] = delta[0], slope[n - 1] = delta[n - 2];
    for (std::size_t i = 1; i + 1 < n; ++i) {
      if (delta[i - 1] * delta[i] <= 0.0) continue;  // local extremum: flat, keeps monotonicity
      const double w1 = 2 * h[i] + h[i - 1], w2 = h[i] + 2 * h[i - 1];
      slope[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
    }
  }

  bool tabulated() const { return !x.empty(); }

  // (f(v), f'(v))
  std::pair<double, double> operator()(double v) const {
    if (!tabulated()) {
      double value = 0.0, dvalue = 0.0;
      const double a = odd ? std::abs(v) : v, s = odd ? (v < 0 ? -1.0 : 1.0) : 1.0;
      double pk = 1.0;  // a^(k-1)
      for (std::size_t k = 1; k <= coefficients.size(); ++k) {
        dvalue += static_cast<double>(k) * coefficients[k - 1] * pk;
        pk *= a;
        value += coefficients[k - 1] * pk;
      }
      return {s * value, dvalue};
    }
    const std::size_t n = x.size();
    if (v <= x[0]) return {f[0] + slope[0] * (v - x[0]), slope[0]};
    if (v >= x[n - 1]) return {f[n - 1] + slope[n - 1] * (v - x[n - 1]), slope[n - 1]};
    std::size_t i = 0, j = n - 1;  // bisection: x[i] <= v < x[j]
    while (j - i > 1) {
      std::size_t m = (i + j) / 2;
      (v < x[m] ? j : i) = m;
    }
    const double hi = x[j] - x[i], t = (v - x[i]) / hi, t2 = t * t, t3 = t2 * t;
    const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
    const double d00 = 6 * t2 - 6 * t, d10 = 3 * t2 - 4 * t + 1, d01 = -6 * t2 + 6 * t, d11 = 3 * t2 - 2 * t;
    return {h00 * f[i] + h10 * hi * slope[i] + h01 * f[j] + h11 * hi * slope[j],
            (d00 * f[i] + d01 * f[j]) / hi + d10 * slope[i] + d11 * slope[j]};
  }
};

}  // namespace rk

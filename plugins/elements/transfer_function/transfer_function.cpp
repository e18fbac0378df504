// Transfer function G(s) = gain (b2 s^2 + b1 s + b0) / (a2 s^2 + a1 s + a0) from an input u (a
// DOF's displacement or rate, plus a constant `command` that a control drives) to an output: a
// DOF whose row is the transfer function's equation (form "dof"), or a generalised force on a
// DOF (form "force"). Realised as M, C, K rows on the output and internal DOFs, with the input
// never differentiated (see README.md):
//   G = D + (c1 s + c0)/(s^2 + al1 s + al0)   (order n = 2, monic), D + c0/(s + al0) (n = 1), D (n = 0).
#include <cmath>

#include <fmt/format.h>
#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {

const std::vector<std::string> dof_names = {"q", "ux", "uy", "uz", "rx", "ry", "rz"};

// One term of a row: coefficient x (q, q' or q'') of a local DOF.
struct Term {
  int dof;
  int level;  // 0: q (K), 1: q' (C), 2: q'' (M)
  double coefficient;
};
struct Row {
  int dof = 0;                 // local DOF of the equation
  std::vector<Term> terms;
  double constant = 0.0;       // from the command
};

class TransferFunction final : public rk::Element, public rk::Feedthrough {
 public:
  static rk::ParamList params() {
    return {
        rk::text("form", "\"dof\": the output is a DOF whose equation this is; \"force\": the output is a generalised force on a DOF")
            .one_of({"dof", "force"}).def(std::string("dof")),
        rk::node_name("output_node", "node of the output DOF (form dof) or of the DOF the force acts on (form force)"),
        rk::text("output_dof", "output DOF: q on a scalar node, ux, uy, uz, rx, ry or rz on a six-DOF node").one_of(dof_names).def(std::string("q")),
        rk::node_name("input_node", "node of the input DOF (another transfer function's output node chains them); empty: the input is `command` alone")
            .def(std::string("")),
        rk::text("input_dof", "input DOF (as output_dof)").one_of(dof_names).def(std::string("q")),
        rk::flag("input_rate", "the input is the rate q' of the input DOF rather than its displacement").def(false),
        rk::real("command", "input unit", "constant input added to the DOF input; a [[controls]] entry drives it (pilot input, command)").def(0.0),
        rk::real("gain", "output/input", "factor on the numerator (a sweep of it gives a root locus)").def(1.0),
        rk::real("b2", "s^2", "numerator coefficient of s^2").def(0.0),
        rk::real("b1", "s", "numerator coefficient of s").def(0.0),
        rk::real("b0", "1", "numerator constant").def(1.0),
        rk::real("a2", "s^2", "denominator coefficient of s^2").def(0.0),
        rk::real("a1", "s", "denominator coefficient of s").def(0.0),
        rk::real("a0", "1", "denominator constant").def(1.0),
    };
  }

  TransferFunction(const rk::Params& p, const rk::BuildContext& ctx) {
    const double a[3] = {p.real("a0"), p.real("a1"), p.real("a2")};
    const double g = p.real("gain");
    const double b[3] = {g * p.real("b0"), g * p.real("b1"), g * p.real("b2")};
    const int n = a[2] != 0.0 ? 2 : a[1] != 0.0 ? 1 : a[0] != 0.0 ? 0 : -1;
    if (n < 0) throw rk::Error("the denominator a2 s^2 + a1 s + a0 is zero (a2 = a1 = a0 = 0): give at least one nonzero coefficient");
    const int m = b[2] != 0.0 ? 2 : b[1] != 0.0 ? 1 : 0;
    if (m > n)
      throw rk::Error(fmt::format("the transfer function is improper (numerator of order {} over a denominator of order {}): its output would "
                                  "need derivatives of the input; make a{} nonzero, or feed the input's rate (input_rate = true) instead",
                                  m, n, m));
    // Monic denominator s^n + al_{n-1} s^{n-1} + ...; direct term D, strictly proper remainder c.
    double al[2] = {0.0, 0.0}, c[2] = {0.0, 0.0};
    const double D = b[n] / a[n];
    for (int k = 0; k < n; ++k) al[k] = a[k] / a[n], c[k] = b[k] / a[n] - D * al[k];

    // Nodes: the input's (if any), then the output's unless it is the same node.
    const std::string out_node = p.text("output_node"), in_node = p.text("input_node");
    const int out_dof = rk::dof_of(ctx.node(out_node), p.text("output_dof"));
    if (!in_node.empty()) {
      const int in_dof = rk::dof_of(ctx.node(in_node), p.text("input_dof"));
      nodes_.push_back(in_node);
      input_ = in_dof;
      local_ += rk::dof_count(ctx.node(in_node).kind);
    }
    int y = out_dof;
    if (out_node != in_node) {
      nodes_.push_back(out_node);
      y = local_ + out_dof;
      local_ += rk::dof_count(ctx.node(out_node).kind);
    }
    const double command = p.real("command");
    const int in_level = p.flag("input_rate") ? 1 : 0;
    // coefficient x u into a row: the DOF term and the command's constant
    auto add_u = [&](Row& r, double coefficient) {
      if (coefficient == 0.0) return;
      if (input_ >= 0) r.terms.push_back({input_, in_level, coefficient});
      r.constant += coefficient * command;
    };
    force_ = p.text("form") == "force";
    auto internal = [&]() { return local_ + internal_++; };
    if (force_) {
      // F = D u + c1 x' + c0 x, with x'' + al1 x' + al0 x = u (n = 2) or x' + al0 x = u (n = 1).
      Row f{y, {}, 0.0};
      add_u(f, -D);
      if (n >= 1) {
        Row rx{internal(), {}, 0.0};
        rx.terms = {{rx.dof, n, 1.0}, {rx.dof, 0, al[0]}};
        if (n == 2) rx.terms.push_back({rx.dof, 1, al[1]});
        add_u(rx, -1.0);
        f.terms.push_back({rx.dof, 0, -c[0]});
        if (n == 2) f.terms.push_back({rx.dof, 1, -c[1]});
        rows_.push_back(rx);
      }
      rows_.push_back(f);
    } else if (n == 2 && c[1] == 0.0 && D == 0.0) {
      // y'' + al1 y' + al0 y = c0 u: one second-order equation.
      Row r{y, {{y, 2, 1.0}, {y, 1, al[1]}, {y, 0, al[0]}}, 0.0};
      add_u(r, -c[0]);
      rows_.push_back(r);
    } else if (n >= 1) {
      // Observable form, first-order states: x1' = -al1 x1 + x2 + c1 u, x2' = -al0 x1 + c0 u (n = 2);
      // x1' = -al0 x1 + c0 u (n = 1); y = x1 + D u (y is x1 itself when D = 0).
      const int x1 = D == 0.0 ? y : internal();
      Row r1{x1, {{x1, 1, 1.0}, {x1, 0, al[n - 1]}}, 0.0};
      add_u(r1, -c[n - 1]);
      if (n == 2) {
        Row r2{internal(), {}, 0.0};
        r2.terms = {{r2.dof, 1, 1.0}, {x1, 0, al[0]}};
        add_u(r2, -c[0]);
        r1.terms.push_back({r2.dof, 0, -1.0});
        rows_.push_back(r2);
      }
      rows_.push_back(r1);
      if (D != 0.0) {
        Row ry{y, {{y, 0, 1.0}, {x1, 0, -1.0}}, 0.0};
        add_u(ry, -D);
        rows_.push_back(ry);
      }
    } else {
      Row ry{y, {{y, 0, 1.0}}, 0.0};  // y = D u
      add_u(ry, -D);
      rows_.push_back(ry);
    }
    // The output follows the input's displacement with no dynamics: an algebraic-loop edge.
    if (!force_ && D != 0.0 && input_ >= 0 && in_level == 0) feedthrough_.push_back({y, input_});
    applies_loads_ = force_ || command != 0.0;
  }

  std::vector<std::string> node_names() const override { return nodes_; }
  int internal_state_count() const override { return internal_; }
  rk::ElementTraits traits() const override {
    return {.grounded = true, .applies_loads = applies_loads_, .symmetric_stiffness = false};
  }
  std::vector<rk::FeedthroughPair> feedthrough() const override { return feedthrough_; }

  // R_row = sum of coefficient x (q, q', q'') + constant; K, C, M the coefficients.
  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    const Eigen::VectorXd* v[3] = {&s.q, &s.qd, &s.qdd};
    Eigen::MatrixXd* J[3] = {&r.K, &r.C, &r.M};
    for (const Row& row : rows_) {
      double sum = row.constant;
      for (const Term& t : row.terms) {
        sum += t.coefficient * (*v[t.level])[t.dof];
        if (r.want_jacobians) (*J[t.level])(row.dof, t.dof) += t.coefficient;
      }
      r.residual[row.dof] += sum;
    }
  }

 private:
  std::vector<std::string> nodes_;
  std::vector<Row> rows_;
  std::vector<rk::FeedthroughPair> feedthrough_;
  int local_ = 0, internal_ = 0, input_ = -1;
  bool force_ = false, applies_loads_ = false;
};

// A plant (mass-spring on x) with a first-order sensor (DOF form, output s1.q) and a second-order
// force-form controller from the sensor to x; a lead-lag with a direct term driven by a command.
const char* example = R"(
[[nodes]]
name = "x"
kind = "scalar"
[[nodes]]
name = "s1"
kind = "scalar"
[[nodes]]
name = "s2"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "x"
mass = 2.0
[[elements]]
type = "spring"
nodes = ["x"]
k = 50.0
[[elements]]
type = "transfer_function"
name = "sensor"
input_node = "x"
output_node = "s1"
a1 = 0.05
[[elements]]
type = "transfer_function"
name = "controller"
form = "force"
input_node = "s1"
output_node = "x"
gain = 3.0
b1 = 0.2
b0 = 1.0
a2 = 0.01
a1 = 0.3
a0 = 1.0
[[elements]]
type = "transfer_function"
name = "lead_lag"
input_node = "x"
input_rate = true
output_node = "s2"
command = 0.1
b2 = 1.0
b1 = 3.0
b0 = 2.0
a2 = 1.0
a1 = 0.5
a0 = 4.0
)";

}  // namespace

ROTORKIT_PLUGIN("transfer_function", "1.0.0") {
  registry.add<rk::Element, TransferFunction>(
      {"transfer_function", "transfer function (b2 s^2 + b1 s + b0)/(a2 s^2 + a1 s + a0) from a DOF, its rate or a control to a DOF or a force",
       TransferFunction::params(), example});
}

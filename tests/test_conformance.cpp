// The conformance kit against deliberately defective elements (issue 18: the kit passed a doc
// string made of blanks, and a residual that changes every 2nd call, because it compared
// evaluations eight calls apart; its failures did not say which matrix entry or which rigid-body
// mode). Each defect is one template instance, registered in-process; the kit must fail it with a
// detail that points at the defect, and pass the good one.
#include <atomic>
#include <string>

#include <catch2/catch.hpp>
#include <rotorkit/airloads.hpp>
#include <rotorkit/conformance.hpp>
#include <rotorkit/element.hpp>
#include <rotorkit/error.hpp>
#include <rotorkit/kernel/loader.hpp>
#include <rotorkit/registry.hpp>

namespace {

enum Defect {
  good,
  doc_blank,      // doc " " and unit " " for 'k'
  k_wrong,        // reported K(b.ux, b.ux) 10 % high
  mass_asym,      // M(a.ux, b.ux) without its transpose
  rigid_force,    // a hidden ground spring on b.ux, traits say not grounded
  every_2nd,      // R perturbed by 1e-14 on every 2nd call
  every_3rd,      // ... on two of every three calls
  every_4th,      // ... on every 4th call
  drift,          // R scaled by 1 + 1e-14 * (call count)
  per_instance,   // R depends on how many instances were built before
  grounded_2nd,   // as every_2nd, one node (grounded: no rigid-body check between the calls)
};

std::atomic<long> instances{0};

// A two-node axial spring-damper along x with lumped mass (one node: a spring to ground),
// R = K q + C q' + M q''; the defect `D` breaks one property.
template <Defect D>
class Defective final : public rk::Element {
 public:
  static rk::ParamList params() {
    const bool blank = D == doc_blank;
    return {rk::texts("nodes", "the nodes").size(1, 2), rk::real("k", blank ? " " : "N/m", blank ? " " : "axial stiffness").positive(),
            rk::real("c", "N s/m", "axial damping").non_negative().def(0.0), rk::real("m", "kg", "total mass").non_negative().def(0.0)};
  }
  Defective(const rk::Params& p, const rk::BuildContext&) : nodes_(p.texts("nodes")), instance_(instances++) {
    const int n = 6 * static_cast<int>(nodes_.size());
    Eigen::RowVectorXd P = Eigen::RowVectorXd::Zero(n);
    P[n - 6] = 1.0;
    if (n == 12) P[0] = -1.0;
    K_ = p.real("k") * P.transpose() * P, C_ = p.real("c") * P.transpose() * P;
    M_ = Eigen::MatrixXd::Zero(n, n);
    for (int a = 0; a < n / 6; ++a)
      for (int d = 0; d < 3; ++d) M_(6 * a + d, 6 * a + d) = 0.5 * p.real("m");
    if (D == mass_asym) M_(0, 6) = 0.1 * p.real("m");
    if (D == rigid_force) K_(6, 6) += 0.3 * p.real("k");
  }
  std::vector<std::string> node_names() const override { return nodes_; }
  rk::ElementTraits traits() const override { return {.grounded = nodes_.size() == 1}; }
  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    r.residual = K_ * s.q + C_ * s.qd + M_ * s.qdd;
    const long call = calls_++;
    if ((D == every_2nd || D == grounded_2nd) && call % 2) r.residual *= 1.0 + 1e-14;
    if (D == every_3rd && call % 3) r.residual *= 1.0 + 1e-14;
    if (D == every_4th && call % 4 == 3) r.residual *= 1.0 + 1e-14;
    if (D == drift) r.residual *= 1.0 + 1e-14 * static_cast<double>(call);
    if (D == per_instance && instance_ % 2) r.residual *= 1.0 + 1e-14;
    if (!r.want_jacobians) return;
    r.K = K_, r.C = C_, r.M = M_;
    if (D == k_wrong) r.K(6, 6) *= 1.1;
  }

 private:
  std::vector<std::string> nodes_;
  long instance_;
  Eigen::MatrixXd K_, C_, M_;
  static inline std::atomic<long> calls_{0};
};

// The example: node a, node b 1 m along x when there are two, the element on them.
std::string example_with(const std::string& nodes) {
  std::string text = "[[nodes]]\nname = \"a\"\n";
  if (nodes.find('b') != std::string::npos) text += "[[nodes]]\nname = \"b\"\nposition = [1.0, 0.0, 0.0]\n";
  return text + "[[elements]]\ntype = \"defect\"\nnodes = " + nodes + "\nk = 1000.0\nc = 2.0\nm = 3.0\n";
}
const std::string two_nodes = example_with("[\"a\", \"b\"]"), one_node = example_with("[\"a\"]");

// The kit's report on the defect, and the detail of the first failed check whose name contains `check`.
template <Defect D>
rk::conformance::Report report(const std::string& example = two_nodes) {
  rk::Registry registry;
  registry.add<rk::Element, Defective<D>>({"defect", "two-node spring-damper with one deliberate defect", Defective<D>::params(), example});
  return rk::conformance::check_model(registry, "element", "defect");
}

// First-order lagged lift, dx/dt = (a alpha - x) / tau, tau = T c / (2 U); `wrong_jacobian`
// reports -1.1 / tau for the exact -1 / tau, `flips` changes the rate on every 2nd call.
template <bool wrong_jacobian, bool flips>
class LagAirloads final : public rk::Airloads {
 public:
  static rk::ParamList params() { return {rk::real("T", "1", "lag time constant in semichords travelled").positive().def(2.0)}; }
  LagAirloads(const rk::Params& p, const rk::BuildContext&) : T_(p.real("T")) {}
  int state_count() const override { return 1; }
  std::vector<std::string> state_names() const override { return {"cl_lag"}; }
  void initialize(const rk::SectionInput& in, std::span<double> x) const override { x[0] = a_ * rk::airloads::alpha_of(in); }
  rk::StaticCoefficients static_coefficients(double alpha, double) const override { return {a_ * alpha, 0.01, 0.0}; }
  double tau(const rk::SectionInput& in) const { return T_ * in.chord / (2.0 * std::max(rk::airloads::speed_of(in), 1e-6)); }
  void evaluate(const rk::SectionInput& in, std::span<const double> x, rk::SectionOutput& out, std::span<double> dx) const override {
    out.alpha = rk::airloads::alpha_of(in);
    out.cl = x[0], out.cd = 0.01, out.cm = 0.0;
    rk::airloads::set_cn_cc(out);
    rk::airloads::finish_loads(in, rk::airloads::speed_of(in), out);
    dx[0] = (a_ * out.alpha - x[0]) / tau(in);
    if (flips && calls_++ % 2) dx[0] *= 1.0 + 1e-14;
  }
  bool state_jacobian(const rk::SectionInput& in, std::span<const double>, std::span<double> J) const override {
    J[0] = -(wrong_jacobian ? 1.1 : 1.0) / tau(in);
    return true;
  }

 private:
  double T_, a_ = 6.0;
  static inline std::atomic<long> calls_{0};
};

template <class M>
rk::conformance::Report airloads_report() {
  rk::Registry registry;
  rk::PluginLoader loader(registry);
  loader.load_default_plugins();  // the coupled check builds a rotor of beams with Pitt-Peters inflow
  registry.add<rk::Airloads, M>({"lag_defect", "first-order lagged lift with one deliberate defect", M::params(), "[[airloads]]\ntype = \"lag_defect\"\n"});
  return rk::conformance::check_model(registry, "airloads", "lag_defect");
}

std::string failed(const rk::conformance::Report& r, const std::string& check) {
  for (const auto& c : r.checks)
    if (!c.passed && c.name.find(check) != std::string::npos) return c.name + ": " + c.detail;
  return "";
}

// The failed check of defect D's report, or "" (then the whole report, to see what passed).
template <Defect D>
std::string failure(const std::string& check, const std::string& example = two_nodes) {
  const auto r = report<D>(example);
  const std::string f = failed(r, check);
  return f.empty() ? "no failed check '" + check + "' in:\n" + r.text() : f;
}

}  // namespace

TEST_CASE("conformance kit: the defect-free element passes") {
  auto r = report<good>();
  INFO(r.text());
  CHECK(r.passed());
}

TEST_CASE("conformance kit: a doc string or unit made of blanks is undocumented") {
  auto r = report<doc_blank>();
  INFO(r.text());
  CHECK_FALSE(r.passed());
  CHECK_THAT(failed(r, "parameter 'k' documented"), Catch::Contains("only blanks"));
}

TEST_CASE("conformance kit: a residual that changes every 2nd, 3rd or 4th call, drifts, or differs between instances is not deterministic") {
  CHECK_THAT(failure<every_2nd>("deterministic"), Catch::Contains("consecutive calls") && Catch::Contains("R row"));
  CHECK_THAT(failure<every_3rd>("deterministic"), Catch::Contains("differs"));
  CHECK_THAT(failure<every_4th>("deterministic"), Catch::Contains("differs"));
  CHECK_THAT(failure<drift>("deterministic"), Catch::Contains("differs"));
  CHECK_THAT(failure<grounded_2nd>("deterministic", one_node), Catch::Contains("differs"));
  CHECK_THAT(failure<per_instance>("deterministic"), Catch::Contains("a second instance built from the same parameters differs"));
}

TEST_CASE("conformance kit: failures name the matrix entry with its DOF labels and the rigid-body mode") {
  CHECK_THAT(failure<k_wrong>("Jacobian K"), Catch::Contains("entry (row 7, column 7) = (b.ux, b.ux)") && Catch::Contains("reported 1100"));
  CHECK_THAT(failure<mass_asym>("mass matrix symmetric"), Catch::Contains("a.ux") && Catch::Contains("b.ux") && Catch::Contains("transposed"));
  CHECK_THAT(failure<rigid_force>("rigid-body motion"), Catch::Contains("worst mode: translation along x") && Catch::Contains("(b.ux)"));
}

TEST_CASE("conformance kit: an airloads model's wrong state Jacobian and changing rates are named") {
  auto jac = airloads_report<LagAirloads<true, false>>();
  INFO(jac.text());
  CHECK_THAT(failed(jac, "state Jacobian vs finite differences"),
             Catch::Contains("at entry (row 1, column 1): the rate of state 1 (cl_lag) by state 1 (cl_lag)"));
  auto flip = airloads_report<LagAirloads<false, true>>();
  INFO(flip.text());
  CHECK_THAT(failed(flip, "evaluation is deterministic"), Catch::Contains("consecutive calls") && Catch::Contains("the rate of state 1 (cl_lag)"));
  auto good = airloads_report<LagAirloads<false, false>>();
  INFO(good.text());
  CHECK(failed(good, "deterministic").empty());
  CHECK(failed(good, "state Jacobian").empty());
}

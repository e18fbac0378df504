// A plugin whose models fail: factories that throw a non-Rotorkit exception (a std::exception, an
// int), and an element whose evaluate() throws once time has started.
#include <stdexcept>

#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {
struct Throws final : rk::Element {
  Throws(const rk::Params&, const rk::BuildContext&) { throw std::runtime_error("out of memory in the model's lookup table"); }
  std::vector<std::string> node_names() const override { return {}; }
  void evaluate(const rk::ElementState&, rk::ElementResult&) const override {}
};
struct ThrowsInt final : rk::Element {
  ThrowsInt(const rk::Params&, const rk::BuildContext&) { throw 42; }
  std::vector<std::string> node_names() const override { return {}; }
  void evaluate(const rk::ElementState&, rk::ElementResult&) const override {}
};
// A scalar spring (k = 1) that throws in evaluate() at t > 0: std::logic_error, or an int with `int`.
struct ThrowsInEvaluate final : rk::Element {
  ThrowsInEvaluate(const rk::Params& p, const rk::BuildContext&) : node_(p.text("node")), int_(p.flag("int")) {}
  std::vector<std::string> node_names() const override { return {node_}; }
  void evaluate(const rk::ElementState& s, rk::ElementResult& r) const override {
    if (s.time > 0.0) {
      if (int_) throw 7;
      throw std::logic_error("evaluate exploded");
    }
    r.residual = s.q;
    if (r.want_jacobians) r.K.setIdentity();
  }
  std::string node_;
  bool int_;
};
}  // namespace

ROTORKIT_PLUGIN("throwing_factory", "0.0.1") {
  registry.add<rk::Element, Throws>({"throwing_element", "an element whose constructor throws", {}});
  registry.add<rk::Element, ThrowsInt>(
      {"throwing_int_element", "an element whose constructor throws an int", {}, "[[elements]]\ntype = \"throwing_int_element\"\n"});
  registry.add<rk::Element, ThrowsInEvaluate>({"throwing_evaluate", "a scalar spring whose evaluate() throws at t > 0",
                                               {rk::text("node", "its scalar node"), rk::flag("int", "throw an int").def(false)}});
}

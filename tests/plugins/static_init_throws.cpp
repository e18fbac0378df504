// A plugin whose static initialiser throws while the library is opened (inside dlopen).
#include <stdexcept>

#include <rotorkit/element.hpp>
#include <rotorkit/plugin.hpp>

namespace {
struct Boom {
  Boom() { throw std::runtime_error("static initialiser exploded"); }
} boom;
struct Nothing final : rk::Element {
  Nothing(const rk::Params&, const rk::BuildContext&) {}
  std::vector<std::string> node_names() const override { return {}; }
  void evaluate(const rk::ElementState&, rk::ElementResult&) const override {}
};
}  // namespace

ROTORKIT_PLUGIN("static_init_throws", "0.0.1") { registry.add<rk::Element, Nothing>({"never_registered", "an element never registered", {}}); }

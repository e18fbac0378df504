#include <catch2/catch.hpp>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/testing.hpp>

TEST_CASE("load_history passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

// Issue 18: a parameter of another shape (omega with a step, duration with a harmonic) was
// silently ignored; it is refused, saying which keys the chosen shape uses.
TEST_CASE("load_history refuses a parameter that the chosen shape does not use") {
  rk::testing::Session session;
  const std::string base =
      "[[nodes]]\nname = \"a\"\nkind = \"scalar\"\n[[elements]]\ntype = \"spring\"\nnodes = [\"a\"]\nk = 10.0\n"
      "[[elements]]\ntype = \"load_history\"\nname = \"f\"\nnode = \"a\"\n";
  CHECK_THROWS_WITH(session.run(base + "shape = \"step\"\nomega = 3.0\n"),
                    Catch::Contains("element 'f' (load_history)") &&
                        Catch::Contains("'omega' does not apply to shape = \"step\", which uses 'amplitude', 'start_time'"));
  CHECK_THROWS_WITH(session.run(base + "shape = \"harmonic\"\nomega = 3.0\nduration = 2.0\n"),
                    Catch::Contains("'duration' does not apply to shape = \"harmonic\""));
  CHECK_THROWS_WITH(session.run(base + "shape = \"table\"\ntable = [[0.0, 1.0], [1.0, 2.0]]\nstart_time = 1.0\n"),
                    Catch::Contains("'start_time' does not apply to shape = \"table\", which uses 'amplitude', 'table'"));
  CHECK_NOTHROW(session.run(base + "shape = \"ramp\"\namplitude = 2.0\nduration = 0.5\n[[analyses]]\ntype = \"static\"\n"));
}

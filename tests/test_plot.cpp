// SVG plots (rk::Plot, rk::DiskMap) of any data: ticks and ranges stay finite and few for constant,
// one-ulp, huge, subnormal, NaN and empty series (issue 18: a one-ulp series looped in the tick
// generator of a periodic run's plots).
#include <cmath>
#include <limits>
#include <regex>
#include <string>

#include <catch2/catch.hpp>
#include <rotorkit/plot.hpp>

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();
constexpr double big = std::numeric_limits<double>::max();

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Every number written as an SVG attribute is finite and inside a sane page (no "nan", "inf").
void check_drawable(const std::string& svg) {
  INFO(svg.substr(0, 3000));
  CHECK(svg.find("nan") == std::string::npos);
  CHECK(svg.find("inf") == std::string::npos);
  const std::regex attribute(R"(\s(?:x1|x2|y1|y2|x|y|cx|cy)="([^"]*)\")");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), attribute); it != std::sregex_iterator(); ++it) {
    const double v = std::stod((*it)[1].str());
    CHECK(v > -1000);
    CHECK(v < 1000);
  }
  const std::regex points(R"(points="([^"]*)\")");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), points); it != std::sregex_iterator(); ++it) {
    const std::string p = (*it)[1].str();
    const std::regex number(R"(-?[0-9.]+(?:e[-+]?[0-9]+)?)");
    for (auto n = std::sregex_iterator(p.begin(), p.end(), number); n != std::sregex_iterator(); ++n) {
      const double v = std::stod(n->str());
      CHECK(v > -1000);
      CHECK(v < 1000);
    }
  }
  CHECK(svg.size() < 200000);
}

}  // namespace

TEST_CASE("Plot: ticks and ranges of constant, one-ulp, huge, subnormal, NaN and empty series are finite and few") {
  const double one_ulp = std::nextafter(30.0, inf);
  struct Case {
    const char* name;
    std::vector<double> y;
  };
  const std::vector<Case> cases = {
      {"constant", {2.5, 2.5, 2.5}},
      {"zero", {0.0, 0.0}},
      {"one ulp", {30.0, one_ulp, 30.0}},
      {"one ulp of a tiny value", {1e-300, std::nextafter(1e-300, inf)}},
      {"subnormal", {0.0, 5e-324, 1e-310}},
      {"huge", {-big, big}},
      {"huge, one side", {big, big / 3}},
      {"NaN and inf mixed in", {not_a_number, 1.0, inf, 2.0, -inf}},
      {"only NaN", {not_a_number, not_a_number}},
      {"empty", {}},
      {"a large offset", {1e6, 1e6 + 0.01, 1e6 + 0.02}},
  };
  for (const auto& c : cases) {
    SECTION(c.name) {
      rk::Plot p{"t", "x", "y", {}};
      std::vector<double> x;
      for (std::size_t i = 0; i < c.y.size(); ++i) x.push_back(static_cast<double>(i));
      p.series.push_back({"s", x, c.y});
      p.series.push_back({"markers", c.y, x, true});  // the same data along x
      const std::string svg = p.svg();
      check_drawable(svg);
      // At least one tick per axis where there is data to show, never more than a screenful.
      const std::size_t grid = count(svg, "stroke=\"#ddd\"");
      CHECK(grid >= 2);
      CHECK(grid <= 30);
    }
  }
  SECTION("ticks far from zero tell each other apart") {
    rk::Plot p{"t", "x", "y", {{"s", {0.0, 1.0}, {1e6, 1e6 + 0.05}}}};
    const std::string svg = p.svg();
    CHECK_THAT(svg, Catch::Contains(">1000000.01<") && Catch::Contains(">1000000.02<"));
  }
}

TEST_CASE("DiskMap: constant, one-ulp, huge and NaN values and cells placed at NaN or huge azimuths") {
  const double pi = std::acos(-1.0);
  const std::vector<std::pair<double, double>> values = {{5.0, 5.0},          {5.0, std::nextafter(5.0, inf)}, {-big, big},
                                                         {not_a_number, 1.0}, {not_a_number, not_a_number},    {0.0, 5e-324}};
  for (const auto& [a, b] : values) {
    rk::DiskMap d{"m", "v", {{0.5, 1.0, 0.0, pi, a}, {0.5, 1.0, pi, 2 * pi, b}}, 1};
    const std::string svg = d.svg();
    check_drawable(svg);
    CHECK(count(svg, "class=\"cell\"") == 2);
    CHECK(count(svg, "class=\"bar\"") == 64);
  }
  // A cell over 1e300 rad is drawn with a turn's steps, not 1e300 of them; one at NaN is left out.
  rk::DiskMap d{"m", "v", {{0.5, 1.0, 0.0, 1e300, 1.0}, {0.5, 1.0, not_a_number, 1.0, 2.0}, {not_a_number, 1.0, 0.0, 1.0, 2.0}, {0.5, 1.0, 0.0, 1.0, 3.0}}, 1};
  const std::string svg = d.svg();
  check_drawable(svg);
  CHECK(count(svg, "class=\"cell\"") == 2);
}

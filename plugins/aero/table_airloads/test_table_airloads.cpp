#include <cmath>
#include <fstream>
#include <numbers>

#include <catch2/catch.hpp>
#include <rotorkit/airloads.hpp>
#include <rotorkit/conformance.hpp>
#include <rotorkit/kernel/testing.hpp>

#include "airfoil_table.hpp"

namespace {
using std::numbers::pi;
const double deg = pi / 180.0;
const std::string data = std::string(ROTORKIT_SOURCE_DIR) + "/../../../examples/data/";

struct Ctx final : rk::BuildContext {
  const rk::NodeInfo& node(const std::string&) const override { throw rk::Error("no nodes"); }
  std::filesystem::path resolve_path(const std::string& p) const override { return std::filesystem::path(data) / p; }
  const std::string& instance_name() const override { return name; }
  std::string name = "test";
};

std::unique_ptr<rk::Airloads> make(rk::testing::Session& s, std::map<std::string, rk::ParamValue> v) {
  Ctx ctx;
  const auto& info = s.registry.find("airloads", "table_airloads");
  return s.registry.create<rk::Airloads>("table_airloads", rk::Params::from(info.decl.params, std::move(v)), ctx);
}

// The test's files, in one temporary folder removed when the tests end.
std::string write(const std::string& name, const std::string& text) {
  static const rk::testing::TempFolder folder("rotorkit-test-table");
  return folder.write(name, text).string();
}


// An AeroDyn (AirfoilInfo v1.01) file in the layout of OpenFAST's DU21_A17.dat, cut to a UA block
// of a few constants and a four-row table; `ua` is the UA block, `numalf` and `rows` the table.
std::string aerodyn_text(const std::string& ua, const std::string& numalf = "4", const std::string& rows = "") {
  return "! ------------ AirfoilInfo v1.01.x Input File ----------------------------------\n"
         "\"DEFAULT\"     InterpOrd         ! Interpolation order\n"
         "          1   NonDimArea        ! The non-dimensional area of the airfoil\n"
         "0    NumCoords         ! The number of coordinates in the airfoil shape file.\n"
         "\"unused\"      BL_file           ! The file name including the boundary layer characteristics\n"
         "          1   NumTabs           ! Number of airfoil tables in this file.\n"
         "       0.75   Re                ! Reynolds number in millions\n"
         "          0   UserProp          ! User property (control) setting\n"
         "True          InclUAdata        ! Is unsteady aerodynamics data included in this table?\n" +
         ua + "        " + numalf + "   NumAlf            ! Number of data lines in the following table\n"
         "!    Alpha      Cl      Cd        Cm\n" +
         (rows.empty() ? "   -180.00    0.000   0.0185   0.0000\n"
                         "    -10.00   -0.800   0.0200  -0.0300\n"
                         "     10.00    1.100   0.0200  -0.1000\n"
                         "    180.00    0.000   0.0185   0.0000\n"
                       : rows);
}
const std::string good_ua =
    "       -4.2   alpha0            ! 0-lift angle of attack, depends on airfoil.\n"
    "     6.2047   C_nalpha          ! Slope of the 2D normal force coefficient curve. (1/rad)\n"
    "          1   A5                ! Constant of the circulatory pitch-rate moment lag\n"
    "     1.4144   Cn1               ! Critical value of C0n at leading edge separation.\n"
    "\"DEFAULT\"     UACutout          ! Angle of attack above which unsteady aerodynamics are disabled (deg).\n";

std::string replaced(std::string s, const std::string& what, const std::string& by) { return s.replace(s.find(what), what.size(), by); }

// The reader's error message for the file ("" when it reads it).
std::string error_of(const std::string& path, rk::aero::AirfoilTable (*reader)(const std::string&) = rk::aero::read_c81) {
  try {
    reader(path);
  } catch (const rk::Error& e) {
    return e.what();
  }
  return "";
}
std::string aerodyn_error(const std::string& path) { return error_of(path, rk::aero::read_aerodyn); }
}  // namespace

TEST_CASE("table_airloads passes the conformance kit") {
  auto report = rk::conformance::check_library(ROTORKIT_PLUGIN_FILE);
  INFO(report.text());
  REQUIRE(report.passed());
}

// The table is the model: at breakpoints the look-up must return the file's numbers (to the
// 4 decimals printed), and between them the interpolant must be C1 (no slope jumps).
TEST_CASE("table_airloads reads the C81 NACA 0012 table and returns its values at the breakpoints") {
  rk::testing::Session s;
  auto m = make(s, {{"file", std::string("naca0012_generated.c81")}});
  // line 54 of the file: alpha 10 deg, Mach 0, 0.2, 0.3, ...: cl 1.0647 1.0826 1.1095
  REQUIRE(m->static_coefficients(10.0 * deg, 0.3).cl == Approx(1.1095).margin(1e-12));
  REQUIRE(m->static_coefficients(10.0 * deg, 0.0).cl == Approx(1.0647).margin(1e-12));
  REQUIRE(m->static_coefficients(10.0 * deg, 0.3).cd == Approx(0.0203).margin(1e-12));
  REQUIRE(m->static_coefficients(10.0 * deg, 0.5).cm == Approx(0.0103).margin(1e-12));
  REQUIRE(m->static_coefficients(10.0 * deg, 0.6).cm == Approx(-0.0552).margin(1e-12));
  // Beyond the Mach range the last table is held.
  REQUIRE(m->static_coefficients(10.0 * deg, 0.95).cl == Approx(m->static_coefficients(10.0 * deg, 0.8).cl).margin(1e-12));
  // Periodic: -180 and 180 give the same values.
  REQUIRE(m->static_coefficients(pi, 0.3).cl == Approx(m->static_coefficients(-pi, 0.3).cl).margin(1e-12));
  // Slope of the attached range equals the table's finite-difference slope (0.113/deg scaled by PG, +-5%).
  double slope = (m->static_coefficients(2.0 * deg, 0.3).cl - m->static_coefficients(-2.0 * deg, 0.3).cl) / (4.0 * deg);
  REQUIRE(slope == Approx(0.113 / deg).epsilon(0.05));
}

TEST_CASE("table_airloads interpolation is C1 in alpha and in Mach") {
  rk::testing::Session s;
  auto m = make(s, {{"file", std::string("naca0012_generated.c81")}});
  // One-sided slopes at every breakpoint agree to O(h) (h = 1e-6 rad: 1e-4 relative is generous).
  for (double a : {-20.0, -10.0, 0.0, 7.0, 13.0, 15.0, 16.0, 20.0, 30.0}) {
    const double h = 1e-6, x = a * deg;
    double left = (m->static_coefficients(x, 0.35).cl - m->static_coefficients(x - h, 0.35).cl) / h;
    double right = (m->static_coefficients(x + h, 0.35).cl - m->static_coefficients(x, 0.35).cl) / h;
    INFO("alpha " << a);
    REQUIRE(right == Approx(left).margin(1e-3 * (1.0 + std::abs(left))));
  }
  for (double mach : {0.2, 0.3, 0.4, 0.5}) {
    const double h = 1e-7, x = 9.5 * deg;
    double left = (m->static_coefficients(x, mach).cl - m->static_coefficients(x, mach - h).cl) / h;
    double right = (m->static_coefficients(x, mach + h).cl - m->static_coefficients(x, mach).cl) / h;
    INFO("mach " << mach);
    REQUIRE(right == Approx(left).margin(1e-3 * (1.0 + std::abs(left))));
  }
}

TEST_CASE("table_airloads reads an AeroDyn polar file (OpenFAST DU21_A17)") {
  rk::testing::Session s;
  auto m = make(s, {{"file", std::string("DU21_A17.dat")}});
  // Rows of the file: -180.00 0.000 0.0185 0.0000 and -175.00 0.394 0.0332 0.1978.
  REQUIRE(m->static_coefficients(-175.0 * deg, 0.1).cl == Approx(0.394).margin(1e-12));
  REQUIRE(m->static_coefficients(-175.0 * deg, 0.1).cd == Approx(0.0332).margin(1e-12));
  REQUIRE(m->static_coefficients(-175.0 * deg, 0.1).cm == Approx(0.1978).margin(1e-12));
  auto t = rk::aero::read_aerodyn(data + "DU21_A17.dat");
  REQUIRE(t.property("Cn1", 0.0) == 1.4144);
  REQUIRE(t.property("alpha0", 0.0) == -4.2);
  REQUIRE(t.cl.curves[0].x.size() == 142);
}

TEST_CASE("malformed C81 tables are refused with file and line") {
  std::string good_head = "TEST                          " " 1 2 1 2 1 2\n";
  std::string mach = "         0.300\n";
  std::string rows = "  -10.0-1.0000\n   10.0 1.0000\n";
  std::string ok = good_head + mach + rows + mach + "  -10.0 0.0100\n   10.0 0.0100\n" + mach + rows;
  REQUIRE(error_of(write("ok.c81", ok)).empty());

  auto bad_count = write("count.c81", "TEST                          " " 1 x 1 2 1 2\n");
  REQUIRE_THAT(error_of(bad_count), Catch::Contains(bad_count + ":1: columns 33-34"));

  auto bad_number = write("number.c81", good_head + mach + "  -10.0-1.0000\n   10.0 1.0a00\n");
  REQUIRE_THAT(error_of(bad_number), Catch::Contains(bad_number + ":4: column 8") && Catch::Contains("1.0a00"));

  auto order = write("order.c81", good_head + mach + "   10.0-1.0000\n  -10.0 1.0000\n");
  REQUIRE_THAT(error_of(order), Catch::Contains(order + ":4:") && Catch::Contains("must increase"));

  auto short_file = write("short.c81", good_head + mach + rows);
  REQUIRE_THAT(error_of(short_file), Catch::Contains(short_file + ":4: the file ends where the Mach numbers of the drag table"));

  auto extra = write("extra.c81", ok + "   20.0 1.0000\n");
  REQUIRE_THAT(error_of(extra), Catch::Contains(extra + ":11: unexpected text"));
}

TEST_CASE("table_airloads refuses a file and an inline table together") {
  rk::testing::Session s;
  REQUIRE_THROWS_WITH(make(s, {{"file", std::string("naca0012_generated.c81")}, {"alpha_deg", std::vector<double>{0.0, 1.0}}}),
                      Catch::Contains("not both"));
}

// Issue 18 (hand_aerodyn_*, aerodyn_unclear_noloc_303): a non-numeric UA constant was dropped
// silently, A5 = -1e308 was taken and the states blew up, NumAlf = 1e19 said "no NumAlf line", a
// two-column first row said "expected 2 numbers, found 2".
TEST_CASE("malformed AeroDyn files are refused with file and line and what is wrong") {
  auto ok = write("ok.dat", aerodyn_text(good_ua));
  REQUIRE(aerodyn_error(ok).empty());
  auto t = rk::aero::read_aerodyn(ok);
  CHECK(t.property("C_nalpha", 0.0) == 6.2047);
  CHECK(t.property("UACutout", -1.0) == -1.0);  // "DEFAULT": the model's own default
  CHECK(t.properties.back().where == ok + ":13");

  auto text = write("text.dat", aerodyn_text("\"text\"   C_nalpha          ! Slope\n"));
  CHECK_THAT(aerodyn_error(text), Catch::Equals(text + ":10: C_nalpha must be a number or \"default\", found '\"text\"'"));
  auto a5 = write("a5.dat", aerodyn_text("  -1e308   A5                ! Constant\n"));
  CHECK_THAT(aerodyn_error(a5), Catch::Equals(a5 + ":10: A5 = -1e308 is outside its range: from 0 to 1"));
  auto inf = write("inf.dat", aerodyn_text("   1e400   T_f0              ! time constant\n"));
  CHECK_THAT(aerodyn_error(inf), Catch::Contains(inf + ":10: T_f0 must be a number") && Catch::Contains("(not a finite number)"));
  auto tabs = write("tabs.dat", replaced(aerodyn_text(good_ua), "          1   NumTabs", "        1.5   NumTabs"));
  CHECK_THAT(aerodyn_error(tabs), Catch::Contains(tabs + ":6: NumTabs = 1.5 is outside its range: a whole number from 1"));
  auto incl = write("incl.dat", replaced(aerodyn_text(good_ua), "True ", "Maybe"));
  CHECK_THAT(aerodyn_error(incl), Catch::Equals(incl + ":9: InclUAdata must be True or False, found 'Maybe'"));

  auto numalf = write("numalf.dat", aerodyn_text(good_ua, "1e19"));
  CHECK_THAT(aerodyn_error(numalf), Catch::Equals(numalf + ":15: NumAlf is 1e19 but only 5 lines follow it, so the table cannot have that many rows"));
  auto few = write("few.dat", aerodyn_text(good_ua, "1"));
  CHECK_THAT(aerodyn_error(few), Catch::Contains(few + ":15: NumAlf must be an integer of at least 2, found '1'"));

  auto short_row = write("short.dat", aerodyn_text(good_ua, "4", "-180.00 0.000\n -10 -0.8 0.02\n 10 1.1 0.02\n 180 0 0.0185\n"));
  CHECK_THAT(aerodyn_error(short_row), Catch::Equals(short_row + ":17: the first table row needs 3 or 4 numbers (alpha, cl, cd[, cm]), found 2"));
  auto later = write("later.dat", aerodyn_text(good_ua, "4", "-180 0 0.0185 0\n -10 -0.8 0.02\n 10 1.1 0.02 -0.1\n 180 0 0.0185 0\n"));
  CHECK_THAT(aerodyn_error(later), Catch::Equals(later + ":18: expected 4 numbers like the first table row (line 17), found 3"));
  auto huge = write("huge.dat", aerodyn_text(good_ua, "4", "-180 0 0.0185 0\n -10 -0.8 0.02 0\n 10 1e300 0.02 -0.1\n 180 0 0.0185 0\n"));
  CHECK_THAT(aerodyn_error(huge), Catch::Equals(huge + ":19: cl 1e300 is outside -100..100"));
}

TEST_CASE("C81 Mach numbers and coefficients are range-checked") {
  std::string head = "TEST                          " " 1 2 1 2 1 2\n";
  auto mach = write("mach.c81", head + "        -0.30\n  -10.0-1.0000\n   10.0 1.0000\n");
  CHECK_THAT(error_of(mach), Catch::Contains(mach + ":2: Mach number -0.3 of the lift table is outside 0..10"));
  auto big = write("big.c81", head + "         0.300\n  -10.0-1.0000\n   10.0 1e+300\n");
  CHECK_THAT(error_of(big), Catch::Contains(big + ":4: lift coefficient 1e+300 at 10 deg is outside -100..100"));
}

#include "fitbench/io/units.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "fitbench/errors.h"
#include "../support/common.h"

namespace fitbench::io {
namespace {

using testing_support::kPi;
const char* const kSyntaxHint = " (udunits2 syntax: m, mm, m/s, m.s-1, kg/m^3, cm2, degC)";

const Units& units() { return Units::instance(); }

UnitConversion to_si(const std::string& unit, const std::string& si) {
  return units().to_si(unit, si, "test");
}

TEST(UnitsTest, InstanceIsASingleton) { EXPECT_EQ(&Units::instance(), &Units::instance()); }

TEST(UnitsTest, PrefixedLengthAndVoltage) {
  const UnitConversion mm = to_si("mm", "m");
  EXPECT_DOUBLE_EQ(mm.scale, 1e-3);
  EXPECT_EQ(mm.offset, 0.0);
  EXPECT_DOUBLE_EQ(mm(250.0), 0.25);

  const UnitConversion mv = to_si("mV", "V");
  EXPECT_DOUBLE_EQ(mv.scale, 1e-3);
  EXPECT_EQ(mv.offset, 0.0);

  const UnitConversion kn = to_si("kN", "N");
  EXPECT_DOUBLE_EQ(kn.scale, 1e3);
  EXPECT_EQ(kn.offset, 0.0);
}

TEST(UnitsTest, AreaBothSpellings) {
  EXPECT_DOUBLE_EQ(to_si("cm^2", "m^2").scale, 1e-4);
  EXPECT_DOUBLE_EQ(to_si("cm2", "m^2").scale, 1e-4);
  EXPECT_DOUBLE_EQ(to_si("cm2", "m2").scale, 1e-4);
  EXPECT_EQ(to_si("cm^2", "m^2").offset, 0.0);
}

TEST(UnitsTest, Density) {
  const UnitConversion c = to_si("g/cm^3", "kg/m^3");
  EXPECT_DOUBLE_EQ(c.scale, 1000.0);  // udunits gives 999.99999999999989: within 4 ulp
  EXPECT_EQ(c.offset, 0.0);
  EXPECT_DOUBLE_EQ(to_si("g/cm3", "kg/m^3").scale, 1000.0);
}

TEST(UnitsTest, EquivalentSpellingsOfTheSameUnit) {
  EXPECT_DOUBLE_EQ(to_si("m/s", "m.s-1").scale, 1.0);
  EXPECT_DOUBLE_EQ(to_si("m.s-1", "m/s").scale, 1.0);
  EXPECT_DOUBLE_EQ(to_si("km/h", "m/s").scale, 1000.0 / 3600.0);
  EXPECT_DOUBLE_EQ(to_si("min", "s").scale, 60.0);
}

TEST(UnitsTest, TemperatureHasAnOffset) {
  const UnitConversion c = to_si("degC", "K");
  EXPECT_DOUBLE_EQ(c.scale, 1.0);
  EXPECT_DOUBLE_EQ(c.offset, 273.15);
  EXPECT_DOUBLE_EQ(c(25.0), 298.15);
  EXPECT_DOUBLE_EQ(c.difference(2.0), 2.0);  // a difference ignores the offset

  const UnitConversion f = to_si("degF", "K");
  EXPECT_NEAR(f.scale, 5.0 / 9.0, 1e-12);
  EXPECT_NEAR(f.offset, 459.67 * 5.0 / 9.0, 1e-9);
  EXPECT_NEAR(f(32.0), 273.15, 1e-9);
}

TEST(UnitsTest, Angles) {
  EXPECT_DOUBLE_EQ(to_si("deg", "rad").scale, kPi / 180.0);
  EXPECT_DOUBLE_EQ(to_si("degree", "rad").scale, kPi / 180.0);
  EXPECT_DOUBLE_EQ(to_si("\u00b0", "rad").scale, kPi / 180.0);  // the degree sign, UTF-8
  EXPECT_DOUBLE_EQ(to_si("deg/s", "rad/s").scale, kPi / 180.0);
  EXPECT_EQ(to_si("deg", "rad").offset, 0.0);
}

TEST(UnitsTest, DimensionlessSpellings) {
  for (const char* unit : {"", "1", " 1 ", "  "}) {
    const UnitConversion c = to_si(unit, "1");
    EXPECT_EQ(c.scale, 1.0) << "'" << unit << "'";
    EXPECT_EQ(c.offset, 0.0) << "'" << unit << "'";
  }
  EXPECT_DOUBLE_EQ(to_si("%", "1").scale, 0.01);
  EXPECT_DOUBLE_EQ(to_si("ppm", "").scale, 1e-6);
}

TEST(UnitsTest, SurroundingWhitespaceIsIgnored) {
  EXPECT_DOUBLE_EQ(to_si("  mm\t", " m ").scale, 1e-3);
  EXPECT_TRUE(units().parses(" mm "));
}

TEST(UnitsTest, ParsesAndConvertible) {
  EXPECT_TRUE(units().parses("mm"));
  EXPECT_TRUE(units().parses("kg/m^3"));
  EXPECT_TRUE(units().parses(""));
  EXPECT_TRUE(units().parses("(s)"));
  EXPECT_FALSE(units().parses("wibble"));
  EXPECT_FALSE(units().parses("m/"));
  // udunits2 rejects a space next to a parenthesis, so a data-logger column name is not a unit.
  EXPECT_FALSE(units().parses("( s )"));
  EXPECT_FALSE(units().parses("Time ( s )"));

  EXPECT_TRUE(units().convertible("mm", "m"));
  EXPECT_TRUE(units().convertible("N.m", "J"));
  EXPECT_FALSE(units().convertible("mm", "N"));
  EXPECT_FALSE(units().convertible("wibble", "m"));
  EXPECT_FALSE(units().convertible("m", "wibble"));
  // A udunits2 quirk that si_unit_for() has to work around: the radian is dimensionless.
  EXPECT_TRUE(units().convertible("rad", "1"));
  EXPECT_TRUE(units().convertible("deg", ""));
}

TEST(UnitsTest, UnknownUnitMessage) {
  try {
    units().to_si("wibble", "m", "card data.json: columns.U.unit");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "card data.json: columns.U.unit");
    EXPECT_EQ(e.problem(), std::string("unknown unit 'wibble'") + kSyntaxHint);
    EXPECT_EQ(std::string(e.what()),
              std::string("card data.json: columns.U.unit: unknown unit 'wibble'") + kSyntaxHint);
  }
}

TEST(UnitsTest, UnknownUnitKeepsTheTextAsGiven) {
  try {
    units().to_si("Time ( s )", "s", "data.txt");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              std::string("data.txt: unknown unit 'Time ( s )'") + kSyntaxHint);
  }
}

TEST(UnitsTest, EmptyWhereGivesTheProblemAlone) {
  try {
    units().to_si("m/", "m", "");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "");
    EXPECT_EQ(std::string(e.what()), std::string("unknown unit 'm/'") + kSyntaxHint);
  }
}

TEST(UnitsTest, WrongDimensionMessage) {
  try {
    units().to_si("mm", "N", "card c.json: constants.F.unit");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "card c.json: constants.F.unit");
    EXPECT_EQ(e.problem(), "unit 'mm' has the wrong dimension: expected a unit convertible to 'N'");
  }
  try {
    units().to_si("mV", "1", "w");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "w: unit 'mV' has the wrong dimension: expected a unit convertible to '1'");
  }
}

TEST(UnitsTest, LogarithmicUnitIsRejected) {
  for (const char* unit : {"lg(re 1)", "ln(re 1)"}) {
    try {
      units().to_si(unit, "1", "w");
      FAIL() << "no exception for " << unit;
    } catch (const InputError& e) {
      const std::string prefix = std::string("unit '") + unit + "' is not a linear (affine) unit: ";
      EXPECT_EQ(e.problem().substr(0, prefix.size()), prefix);
      EXPECT_NE(e.problem().find("logarithmic"), std::string::npos) << e.problem();
    }
  }
  EXPECT_THROW(units().to_si("lg(re 1 mW)", "W", "w"), InputError);
}

TEST(UnitsTest, UnparseableTargetIsABugNotAnInputError) {
  EXPECT_THROW(units().to_si("m", "wibble", "w"), std::invalid_argument);
}

TEST(UnitsTest, SiUnitForCommonUnits) {
  const auto si = [](const std::string& unit) { return units().si_unit_for(unit, "w"); };
  EXPECT_EQ(si("mm"), "m");
  EXPECT_EQ(si("km"), "m");
  EXPECT_EQ(si("m"), "m");
  EXPECT_EQ(si("mV"), "V");
  EXPECT_EQ(si("uA"), "A");
  EXPECT_EQ(si("kN"), "N");
  EXPECT_EQ(si("hPa"), "Pa");
  EXPECT_EQ(si("ms"), "s");
  EXPECT_EQ(si("min"), "s");
  EXPECT_EQ(si("g"), "kg");
  EXPECT_EQ(si("km/h"), "m/s");
  EXPECT_EQ(si("m.s-1"), "m/s");
  EXPECT_EQ(si("cm/s^2"), "m/s^2");
  EXPECT_EQ(si("kN.m"), "N.m");
  EXPECT_EQ(si("J"), "N.m");  // same dimension as the torque: the first of the list wins
  EXPECT_EQ(si("mW"), "W");
  EXPECT_EQ(si("1/s"), "Hz");
  EXPECT_EQ(si("kHz"), "Hz");
  EXPECT_EQ(si("degC"), "K");
  EXPECT_EQ(si("cm2"), "m^2");
  EXPECT_EQ(si("L"), "m^3");
  EXPECT_EQ(si("g/cm3"), "kg/m^3");
  EXPECT_EQ(si("mPa.s"), "Pa.s");
  EXPECT_EQ(si("uF"), "F");
  EXPECT_EQ(si("kohm"), "ohm");
}

TEST(UnitsTest, SiUnitForTellsAnglesFromPureNumbers) {
  const auto si = [](const std::string& unit) { return units().si_unit_for(unit, "w"); };
  EXPECT_EQ(si("rad"), "rad");
  EXPECT_EQ(si("deg"), "rad");
  EXPECT_EQ(si("degree"), "rad");
  EXPECT_EQ(si("mrad"), "rad");
  EXPECT_EQ(si("rad/s"), "rad/s");
  EXPECT_EQ(si("deg/s"), "rad/s");
  EXPECT_EQ(si("rpm"), "rad/s");
  EXPECT_EQ(si("rad/s^2"), "rad/s^2");
  EXPECT_EQ(si("sr"), "sr");
  EXPECT_EQ(si("1"), "1");
  EXPECT_EQ(si(""), "1");
  EXPECT_EQ(si(" "), "1");
  EXPECT_EQ(si("%"), "1");
  EXPECT_EQ(si("ppm"), "1");
  EXPECT_EQ(si("count"), "1");
}

TEST(UnitsTest, SiUnitForWithoutACandidateReturnsTheUnit) {
  EXPECT_EQ(units().si_unit_for("N/m", "w"), "N/m");  // a stiffness: not in the list
  EXPECT_EQ(units().si_unit_for("mol", "w"), "mol");
  EXPECT_EQ(units().si_unit_for(" N/m ", "w"), " N/m ");  // returned exactly as given
  // ... and it can then be used as its own target.
  EXPECT_DOUBLE_EQ(units().to_si("N/m", "N/m", "w").scale, 1.0);
}

TEST(UnitsTest, SiUnitForLogarithmicUnitGivesItsReferenceThenToSiRejectsIt) {
  const std::string si = units().si_unit_for("lg(re 1 mW)", "w");
  EXPECT_EQ(si, "W");
  EXPECT_THROW(units().to_si("lg(re 1 mW)", si, "w"), InputError);
}

TEST(UnitsTest, SiUnitForUnknownUnit) {
  try {
    units().si_unit_for("fathom/fortnite", "card d.json: columns.y.unit");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "card d.json: columns.y.unit");
    EXPECT_EQ(e.problem(), std::string("unknown unit 'fathom/fortnite'") + kSyntaxHint);
  }
}

TEST(UnitsTest, SiUnitForResultsConvert) {
  for (const char* unit : {"mm", "mV", "deg", "degC", "g/cm3", "%", "", "rpm", "kN.m"}) {
    const std::string si = units().si_unit_for(unit, "w");
    EXPECT_NO_THROW(units().to_si(unit, si, "w")) << unit << " -> " << si;
  }
}

TEST(UnitsTest, ConcurrentUseIsSafe) {
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&failures, t] {
      for (int i = 0; i < 200; ++i) {
        const UnitConversion c =
            Units::instance().to_si(t % 2 ? "mm" : "degC", t % 2 ? "m" : "K", "");
        const double expected = t % 2 ? 1e-3 : 1.0;
        if (std::fabs(c.scale - expected) > 1e-15) ++failures;
        if (Units::instance().si_unit_for("deg", "") != "rad") ++failures;
        if (Units::instance().parses("wibble")) ++failures;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(failures.load(), 0);
}

}  // namespace
}  // namespace fitbench::io

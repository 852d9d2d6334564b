// Units at the edges: every unit of issue 2's list, bare numbers, unknown units, NaN/inf, ranges.
// References: the SI definitions of the units (written out here, not taken from the engine).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/units.hpp"

using namespace scanbound;

namespace {

struct Case {
  const char* text;
  Quantity q;
  double si;  // expected SI value (Hz for frequency)
};

// Issue 2: lengths (nm, um, µm, mm, m), velocities (um/s, mm/s, m/s, mm/min), accelerations (mm/s^2,
// m/s^2), frequencies (Hz, kHz, rad/s), times (s, ms, us, µs).
const Case kCases[] = {
    {"3nm", Quantity::length, 3e-9},
    {"80um", Quantity::length, 80e-6},
    {"80 um", Quantity::length, 80e-6},
    {"80\xC2\xB5m", Quantity::length, 80e-6},    // µm, MICRO SIGN
    {"80\xCE\xBCm", Quantity::length, 80e-6},    // μm, GREEK SMALL LETTER MU
    {"2mm", Quantity::length, 2e-3},
    {"1.5e-3 m", Quantity::length, 1.5e-3},
    {"0.25m", Quantity::length, 0.25},
    {"+4mm", Quantity::length, 4e-3},
    {"-4mm", Quantity::length, -4e-3},
    {"700um/s", Quantity::velocity, 700e-6},
    {"30mm/s", Quantity::velocity, 0.03},
    {"0.6 m/s", Quantity::velocity, 0.6},
    {"1800mm/min", Quantity::velocity, 0.03},
    {"200mm/s^2", Quantity::acceleration, 0.2},
    {"200mm/s\xC2\xB2", Quantity::acceleration, 0.2},  // mm/s²
    {"200mm/s2", Quantity::acceleration, 0.2},
    {"9.5m/s^2", Quantity::acceleration, 9.5},
    {"160Hz", Quantity::frequency, 160.0},
    {"160 Hz", Quantity::frequency, 160.0},
    {"2.5kHz", Quantity::frequency, 2500.0},
    {"1005.3rad/s", Quantity::frequency, 1005.3 / (2 * std::numbers::pi)},
    {"2s", Quantity::time, 2.0},
    {"10ms", Quantity::time, 10e-3},
    {"10us", Quantity::time, 10e-6},
    {"10\xC2\xB5s", Quantity::time, 10e-6},  // µs
    {"10\xCE\xBCs", Quantity::time, 10e-6},  // μs
};

}  // namespace

TEST(Units, EveryUnitOfTheIssueParsesToSI) {
  for (const auto& c : kCases) {
    SCOPED_TRACE(c.text);
    const double v = parse_quantity(c.text, c.q, "--test");
    EXPECT_NEAR(v, c.si, 1e-15 * std::fabs(c.si)) << c.text;
  }
}

TEST(Units, UnitFactorMatchesSIDefinitions) {
  EXPECT_DOUBLE_EQ(unit_factor("um", Quantity::length, "p"), 1e-6);
  EXPECT_DOUBLE_EQ(unit_factor("mm/min", Quantity::velocity, "p"), 1e-3 / 60);
  EXPECT_DOUBLE_EQ(unit_factor("rad/s", Quantity::frequency, "p"), 1 / (2 * std::numbers::pi));
  EXPECT_DOUBLE_EQ(unit_factor("us", Quantity::time, "p"), 1e-6);
  EXPECT_THROW((void)unit_factor("mm", Quantity::time, "p"), InputError);
}

// A bare number for a dimensional quantity: InputError naming the parameter, the value and the
// accepted units.
TEST(Units, BareNumberNamesTheAcceptedUnits) {
  struct B {
    Quantity q;
    std::vector<std::string> units;
  };
  const B bs[] = {{Quantity::length, {"nm", "um", "mm", "m"}},
                  {Quantity::velocity, {"um/s", "mm/s", "m/s", "mm/min"}},
                  {Quantity::acceleration, {"mm/s^2", "m/s^2"}},
                  {Quantity::frequency, {"Hz", "kHz", "rad/s"}},
                  {Quantity::time, {"s", "ms", "us"}}};
  for (const auto& b : bs) {
    try {
      (void)parse_quantity("42", b.q, "--spacing");
      ADD_FAILURE() << "bare number accepted for " << quantity_name(b.q);
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.parameter(), "--spacing");
      EXPECT_EQ(e.value(), "42");
      EXPECT_NE(msg.find("--spacing"), std::string::npos) << msg;
      EXPECT_NE(msg.find("42"), std::string::npos) << msg;
      EXPECT_NE(msg.find("unit"), std::string::npos) << msg;
      for (const auto& u : b.units) EXPECT_NE(msg.find(u), std::string::npos) << u << " missing in: " << msg;
    }
  }
  // µ is accepted for u and the message says so for lengths and times.
  try {
    (void)parse_quantity("5", Quantity::length, "x");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("\xC2\xB5"), std::string::npos) << e.what();
  }
}

TEST(Units, UnknownUnitsAreRejected) {
  const std::pair<const char*, Quantity> bad[] = {
      {"80 furlong", Quantity::length}, {"80 mm/s", Quantity::length},  {"2 mm", Quantity::velocity},
      {"30 mm/h", Quantity::velocity},  {"200 mm/s", Quantity::acceleration}, {"160 rpm", Quantity::frequency},
      {"160 Hz/s", Quantity::frequency}, {"10 mm", Quantity::time},      {"10 sec2", Quantity::time},
      {"2 MM", Quantity::length}};
  for (auto [text, q] : bad) {
    try {
      (void)parse_quantity(text, q, "--opt");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("--opt"), std::string::npos) << msg;
      EXPECT_NE(msg.find("unit"), std::string::npos) << msg;
    }
  }
}

TEST(Units, NaNAndInfinityAreRejected) {
  for (const char* text : {"nan mm", "NaN mm", "inf mm", "-inf mm", "infinity mm", "nanmm", "1e999 mm", "nan",
                           "inf"}) {
    try {
      (void)parse_quantity(text, Quantity::length, "--amplitude");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), "--amplitude");
      EXPECT_NE(std::string(e.what()).find("--amplitude"), std::string::npos);
    }
  }
  try {
    (void)parse_quantity("nan mm", Quantity::length, "--amplitude");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos) << e.what();
  }
}

TEST(Units, MalformedTextIsRejected) {
  for (const char* text : {"", "   ", "mm", "abc", "1..2mm", "1,5mm", "1 2 mm"}) {
    EXPECT_THROW((void)parse_quantity(text, Quantity::length, "--x"), InputError) << "'" << text << "'";
  }
}

TEST(Units, Ranges) {
  auto [lo, hi] = parse_range("2mm/s:600mm/s", Quantity::velocity, "--velocities");
  EXPECT_DOUBLE_EQ(lo, 2e-3);
  EXPECT_DOUBLE_EQ(hi, 0.6);
  auto [lo2, hi2] = parse_range("1800mm/min:1m/s", Quantity::velocity, "--velocities");
  EXPECT_DOUBLE_EQ(lo2, 0.03);
  EXPECT_DOUBLE_EQ(hi2, 1.0);
  // Zero, negative, reversed, empty ranges and bare numbers are errors naming the option.
  for (const char* text : {"0mm/s:10mm/s", "-1mm/s:10mm/s", "10mm/s:2mm/s", "5mm/s:5mm/s", "2:600",
                           "2mm/s", "2mm/s:", ":600mm/s", "nan mm/s:1m/s", "1mm/s:inf m/s"}) {
    try {
      (void)parse_range(text, Quantity::velocity, "--velocities");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--velocities"), std::string::npos) << e.what();
    }
  }
}

TEST(Units, PlainNumbers) {
  EXPECT_DOUBLE_EQ(parse_number("0.02", "damping_ratio"), 0.02);
  EXPECT_DOUBLE_EQ(parse_number(" 1e-3 ", "x"), 1e-3);
  for (const char* text : {"", "0.02x", "nan", "inf", "abc", "1 mm"})
    EXPECT_THROW((void)parse_number(text, "damping_ratio"), InputError) << text;
}

TEST(Units, ZeroIsFormattedInTheSIUnit) {
  EXPECT_EQ(format_quantity(0, Quantity::time), "0 s");
  EXPECT_EQ(format_quantity(0, Quantity::length), "0 m");
  EXPECT_EQ(format_quantity(0, Quantity::velocity), "0 m/s");
  EXPECT_EQ(format_quantity(0, Quantity::acceleration), "0 m/s^2");
  EXPECT_EQ(format_quantity(0, Quantity::frequency), "0 Hz");
  EXPECT_EQ(format_quantity(1e-9, Quantity::time), "1 ns");  // small values keep their unit
}

TEST(Units, FormatQuantityRoundTripsThroughTheParser) {
  // What the program prints must be readable back (same value to the printed digits).
  const std::pair<double, Quantity> vals[] = {{3.2e-7, Quantity::length},    {0.048, Quantity::velocity},
                                              {0.2, Quantity::acceleration}, {160.0, Quantity::frequency},
                                              {1.5e-5, Quantity::time},     {2e-3, Quantity::length}};
  for (auto [v, q] : vals) {
    const std::string s = format_quantity(v, q, 6);
    EXPECT_NEAR(parse_quantity(s, q, "x"), v, 1e-5 * v) << s;
  }
}

// ---- cm/s wherever cm is; is_known_unit; the message of a missing value (issue 9, item 8) ----

TEST(Units, CentimetresInEveryQuantityBuiltOnLength) {
  EXPECT_DOUBLE_EQ(parse_quantity("3cm", Quantity::length, "p"), 0.03);
  EXPECT_DOUBLE_EQ(parse_quantity("3cm/s", Quantity::velocity, "p"), 0.03);
  EXPECT_DOUBLE_EQ(parse_quantity("3 cm/min", Quantity::velocity, "p"), 0.03 / 60);
  EXPECT_DOUBLE_EQ(parse_quantity("20cm/s^2", Quantity::acceleration, "p"), 0.2);
  EXPECT_DOUBLE_EQ(parse_quantity("20cm/s2", Quantity::acceleration, "p"), 0.2);
  EXPECT_DOUBLE_EQ(parse_quantity("500cm/s^3", Quantity::jerk, "p"), 5.0);
  EXPECT_DOUBLE_EQ(unit_factor("cm/s", Quantity::velocity, "p"), 1e-2);
  // Accepted on input, never chosen for output: 30 mm/s stays "30 mm/s".
  EXPECT_EQ(format_quantity(0.03, Quantity::velocity), "30 mm/s");
  EXPECT_EQ(format_quantity(0.2, Quantity::acceleration), "200 mm/s^2");
  EXPECT_EQ(format_quantity(0.05, Quantity::jerk), "50 mm/s^3");
  EXPECT_NE(accepted_units(Quantity::velocity).find("cm/s"), std::string::npos);
}

TEST(Units, KnownUnitsForCsvHeaders) {
  for (const char* u : {"m", "um", "µm", "m/s", "mm/s^2", "s", "ms", "Hz", "hz", "rad", "1", "m2/Hz", "cm/s"})
    EXPECT_TRUE(is_known_unit(u)) << u;
  for (const char* u : {"local", "indicated", "true", "local/m", "", "furlong"}) EXPECT_FALSE(is_known_unit(u)) << u;
}

TEST(Units, AMissingValueIsSaidToBeRequired) {
  const InputError e("--amplitude", missing_value, "is required: give --amplitude (e.g. 40um)");
  EXPECT_STREQ(e.what(), "--amplitude is required: give --amplitude (e.g. 40um)");
  EXPECT_EQ(e.value(), "(missing)");
  const InputError given("--amplitude", "x", "is not a length");
  EXPECT_STREQ(given.what(), "--amplitude 'x' is not a length");
}

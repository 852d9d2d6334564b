// The json part (json.hpp): every result converts with `nlohmann::json j = result;`, its values are the
// struct's (null where not finite), and a per-point table's names are both the CSV columns the CLI writes
// and the JSON keys it prints.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "scanbound/json.hpp"
#include "support.hpp"

namespace sb = scanbound;

TEST(Json, CurveResultCarriesEveryPointFieldAndTheAllowableVelocity) {
  const sb::Probe p = sb::builtin_probe("paper-table1");
  sb::CurveInput in;
  in.points = 7;
  const sb::CurveResult r = sb::velocity_amplitude_curve(p, in);
  const nlohmann::json j = r;
  ASSERT_EQ(j["points"].size(), r.points.size());
  for (std::size_t k = 0; k < r.points.size(); ++k)
    for (const auto& [name, member] : sb::curve_point_fields())
      EXPECT_EQ(j["points"][k][name].get<double>(), r.points[k].*member) << name;
  EXPECT_EQ(j["allowable_velocity_m_s"].get<double>(), r.allowable.velocity_m_s);
  EXPECT_EQ(j["allowable_status"], "ok");
  EXPECT_EQ(j["stages"].size(), r.stages.size());
  EXPECT_EQ(j["resonance_velocity_m_s"].get<double>(), r.resonance_velocity_m_s);
}

TEST(Json, NonFiniteNumbersAreNull) {
  EXPECT_TRUE(sb::json_number(NAN).is_null());
  EXPECT_TRUE(sb::json_number(INFINITY).is_null());
  EXPECT_EQ(sb::json_number(0.25).get<double>(), 0.25);
  // An overdamped probe has no resonance: null, not NaN.
  sb::CurveInput in;
  in.points = 3;
  const nlohmann::json j = sb::velocity_amplitude_curve(sb::probe_from_modal(100, 2.0), in);
  EXPECT_TRUE(j["resonance_velocity_m_s"].is_null());
}

TEST(Json, SimulationSummaryHasNoSeries) {
  const sb::Probe p = sb::builtin_probe("paper-table1");
  sb::SimulationOptions o;
  o.length_m = 10e-3;
  const sb::SimulationResult r = sb::simulate(p, sb::sine_surface(40e-6, 2e-3), sb::uniform_motion(0.03), o);
  const nlohmann::json j = r;
  EXPECT_EQ(j["samples"].get<std::size_t>(), r.samples);
  EXPECT_EQ(j["max_abs_deviation_m"].get<double>(), r.max_abs_deviation_m);
  EXPECT_TRUE(j["local_max_abs_deviation_m"].is_null());  // not asked for
  EXPECT_FALSE(j.contains("series"));
}

TEST(Json, TheCliWritesTheTablesNamesAsCsvColumnsAndJsonKeys) {
  const auto dir = sb::test::temp_dir("json-tables");
  const auto csv = dir / "curve.csv";
  const auto j = sb::test::run_json("curve --amplitude 40um --spacing 2mm --points 5 --json -o " + csv.string());
  std::string header = sb::test::read_file(csv);
  header = header.substr(0, header.find('\n'));
  std::string expected;
  for (const auto& [name, member] : sb::curve_point_fields()) {
    expected += (expected.empty() ? "" : ",") + std::string(name);
    EXPECT_TRUE(j["points"][0].contains(name)) << name;
  }
  EXPECT_EQ(header, expected);
  std::filesystem::remove_all(dir);
}

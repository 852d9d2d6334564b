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

TEST(Json, PlanResultNamesItsRemediesAndBaselines) {
  const sb::Probe p = sb::builtin_probe("paper-table1");
  sb::PlanInput in;
  in.tolerance_m = 0.5e-6;
  // A 10 um step: infeasible for a point tip; the remedies say what to change.
  sb::SampledProfile prof;
  for (int i = 0; i <= 400; ++i) {
    prof.x.push_back(i * 10e-6);
    prof.z.push_back(i < 200 ? 0.0 : 10e-6);
  }
  const sb::PlanResult r = sb::plan_scan(p, sb::sampled_surface(prof), in);
  const nlohmann::json j = r;
  EXPECT_EQ(j["status"], sb::to_string(r.status));
  ASSERT_EQ(j["remedies"].size(), r.remedies.size());
  for (std::size_t k = 0; k < r.remedies.size(); ++k) EXPECT_EQ(j["remedies"][k], sb::to_string(r.remedies[k]));
  EXPECT_EQ(j["message"], r.message);  // the library's words (fields, no flags)
  EXPECT_EQ(j["knots"].get<std::size_t>(), r.x_m.size());
  const sb::PlanResult ok = sb::plan_scan(p, sb::parse_surface_spec("paper-arc"), sb::PlanInput{});
  const nlohmann::json k = ok;
  ASSERT_TRUE(ok.constant_velocity.has_value());
  EXPECT_EQ(k["baselines"]["constant_velocity"]["scan_time_s"].get<double>(), ok.constant_velocity->scan_time_s);
  EXPECT_EQ(k["segments"].size(), ok.segments.size());
}

// Issue 15 item 3: every result checked finite before it is reported (finite.hpp). Two kinds of test:
//  - the walk: for each result type that the command line prints as JSON, every number its to_json
//    writes is listed here either as a required field (set to NaN, the result's require_finite throws
//    NonFiniteResult naming exactly that field, and to_json no longer writes a number there) or as one
//    documented "not available" (null in JSON, never an error). A key to_json writes that is in
//    neither list fails the walk, so a new key cannot slip past the checks;
//  - the library's own checks on results of valid inputs whose arithmetic overflows, where the
//    command line's probe bounds cannot reach them (spectra of 1e160 m, a compare of 1e300 m ...).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "scanbound/compare.hpp"
#include "scanbound/compensate.hpp"
#include "scanbound/contact.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/identify.hpp"
#include "scanbound/json.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/roundness.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/sphere.hpp"

using namespace scanbound;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Every number leaf of j as its JSON pointer ("/stats/rms_m", "/flights/0/start_s").
void number_leaves(const nlohmann::json& j, const std::string& at, std::set<std::string>& out) {
  if (j.is_number_float())
    out.insert(at);
  else if (j.is_object())
    for (const auto& [k, v] : j.items()) number_leaves(v, at + "/" + k, out);
  else if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) number_leaves(j[i], at + "/" + std::to_string(i), out);
}

template <class R>
struct Field {
  std::string json;                   // the key's JSON pointer
  std::function<double&(R&)> member;  // the member that key writes
  std::string parameter;              // NonFiniteResult::parameter() when it is NaN; "" = not available by design
};

// The walk over one result type: `base` holds distinct finite values in every listed member.
template <class R>
void walk(const std::string& type, const R& base, const std::vector<Field<R>>& fields,
          const std::set<std::string>& derived = {}) {
  SCOPED_TRACE(type);
  const nlohmann::json j0 = base;
  std::set<std::string> leaves;
  number_leaves(j0, "", leaves);
  std::set<std::string> listed = derived;
  for (const auto& f : fields) listed.insert(f.json);
  for (const auto& key : leaves)
    EXPECT_TRUE(listed.count(key)) << type << ": to_json writes " << key << ", listed nowhere";
  EXPECT_NO_THROW(require_finite(FiniteCheck(type, {}), base)) << "the finite base passes";
  for (const auto& f : fields) {
    SCOPED_TRACE(f.json);
    ASSERT_TRUE(j0.at(nlohmann::json::json_pointer(f.json)).is_number()) << "the base writes a number at " << f.json;
    R r = base;
    f.member(r) = kNaN;
    const nlohmann::json j1 = r;
    // Through json_number it is null; written raw it is a NaN that print_json refuses: either way no
    // number passes.
    const auto& v = j1.at(nlohmann::json::json_pointer(f.json));
    EXPECT_TRUE(v.is_null() || (v.is_number_float() && !std::isfinite(v.get<double>()))) << f.json << " still a number";
    if (f.parameter.empty()) {
      EXPECT_NO_THROW(require_finite(FiniteCheck(type, {}), r)) << f.json << " is documented as not available";
      continue;
    }
    try {
      require_finite(FiniteCheck(type, [] { return std::string("the walk's inputs"); }), r);
      ADD_FAILURE() << f.json << " = NaN passed";
    } catch (const NonFiniteResult& e) {
      EXPECT_EQ(e.parameter(), f.parameter);
      EXPECT_EQ(e.value(), "nan");
      EXPECT_NE(e.rule().find("the walk's inputs"), std::string::npos) << e.rule();
    }
  }
}

#define FIELD(R, json, expr, param)                     \
  Field<R> {                                            \
    json, [](R& r) -> double& { return r.expr; }, param \
  }

}  // namespace

TEST(FiniteResults, FiniteCheckNamesTheFieldTheElementAndTheInputs) {
  int described = 0;
  const FiniteCheck c("R", [&] {
    ++described;
    return std::string("X.a = 1");
  });
  const std::vector<double> ok = {1, 2, 3}, bad = {1, 2, std::numeric_limits<double>::infinity()};
  c("a", 1.0)("b", std::optional<double>{})("c", std::optional<double>{2.0}).series("s", ok);
  EXPECT_EQ(described, 0) << "the inputs are formatted only for a message";
  try {
    c.nested("sub").series("s", bad);
    ADD_FAILURE();
  } catch (const NonFiniteResult& e) {
    EXPECT_EQ(e.parameter(), "R.sub.s[2]");
    EXPECT_EQ(e.value(), "inf");
    EXPECT_NE(e.rule().find("X.a = 1"), std::string::npos);
  }
  EXPECT_THROW(c("o", std::optional<double>{kNaN}), NonFiniteResult);
  EXPECT_EQ(described, 2);
}

TEST(FiniteResults, CompareResultEveryJsonNumberIsCheckedOrNotAvailable) {
  CompareResult r;
  r.shift_m = 1e-5, r.correlation = 0.9, r.grid_step_m = 1e-6, r.line_slope = 1e-3, r.line_offset_m = 2e-7;
  r.x_m = {0, 1e-6}, r.difference_m = {1e-7, -1e-7};
  r.stats = {2, 1e-9, 1e-7, 2e-9, 3e-9, 1e-8, 1.1e-7, 1.2e-7, 1.15e-7};
  using R = CompareResult;
  walk<R>("CompareResult", r,
          {FIELD(R, "/shift_m", shift_m, "CompareResult.shift_m"),
           FIELD(R, "/correlation", correlation, "CompareResult.correlation"),
           FIELD(R, "/grid_step_m", grid_step_m, "CompareResult.grid_step_m"),
           FIELD(R, "/line_slope", line_slope, "CompareResult.line_slope"),
           FIELD(R, "/line_offset_m", line_offset_m, "CompareResult.line_offset_m"),
           FIELD(R, "/stats/mean_m", stats.mean_m, "CompareResult.stats.mean_m"),
           FIELD(R, "/stats/mean_abs_m", stats.mean_abs_m, "CompareResult.stats.mean_abs_m"),
           FIELD(R, "/stats/median_m", stats.median_m, "CompareResult.stats.median_m"),
           FIELD(R, "/stats/mode_m", stats.mode_m, "CompareResult.stats.mode_m"),
           FIELD(R, "/stats/mode_bin_width_m", stats.mode_bin_width_m, "CompareResult.stats.mode_bin_width_m"),
           FIELD(R, "/stats/rms_m", stats.rms_m, "CompareResult.stats.rms_m"),
           FIELD(R, "/stats/max_abs_m", stats.max_abs_m, "CompareResult.stats.max_abs_m"),
           FIELD(R, "/stats/p95_m", stats.p95_m, "CompareResult.stats.p95_m")});
  // The series are not in the JSON (the CSV has them) but are checked all the same.
  CompareResult s = r;
  s.difference_m[1] = kNaN;
  try {
    require_finite(FiniteCheck("CompareResult", {}), s);
    ADD_FAILURE();
  } catch (const NonFiniteResult& e) {
    EXPECT_EQ(e.parameter(), "CompareResult.difference_m[1]");
  }
}

TEST(FiniteResults, ContactResultEveryJsonNumberIsChecked) {
  ContactResult r;
  r.min_contact_force_n = 0.05, r.min_force_position_m = 1e-3, r.min_force_time_s = 0.01, r.time_step_s = 1e-5;
  r.flights = {{0.01, 0.02, 1e-3, 2e-3, 3e-6, true}};
  using R = ContactResult;
  walk<R>("ContactResult", r,
          {FIELD(R, "/min_contact_force_n", min_contact_force_n, "ContactResult.min_contact_force_n"),
           FIELD(R, "/min_force_position_m", min_force_position_m, "ContactResult.min_force_position_m"),
           FIELD(R, "/min_force_time_s", min_force_time_s, "ContactResult.min_force_time_s"),
           FIELD(R, "/time_step_s", time_step_s, "ContactResult.time_step_s"),
           FIELD(R, "/flights/0/start_s", flights[0].start_s, "ContactResult.flights[0].start_s"),
           FIELD(R, "/flights/0/end_s", flights[0].end_s, "ContactResult.flights[0].end_s"),
           FIELD(R, "/flights/0/start_position_m", flights[0].start_position_m,
                 "ContactResult.flights[0].start_position_m"),
           FIELD(R, "/flights/0/end_position_m", flights[0].end_position_m, "ContactResult.flights[0].end_position_m"),
           FIELD(R, "/flights/0/max_gap_m", flights[0].max_gap_m, "ContactResult.flights[0].max_gap_m")});
}

TEST(FiniteResults, CompensationResultEveryJsonNumberIsChecked) {
  CompensationResult r;
  r.z_m = {1e-6, 2e-6}, r.band_m = {1e-8, 1e-8}, r.residual_m = {1e-9, -1e-9};
  r.lambda = 0.1, r.noise_rms_m = 1e-9, r.signal_band_hz = 400, r.coverage_factor = 2, r.max_abs_band_m = 1e-8;
  r.rms_residual_m = 1e-9;
  using R = CompensationResult;
  walk<R>("CompensationResult", r,
          {FIELD(R, "/lambda", lambda, "CompensationResult.lambda"),
           FIELD(R, "/noise_rms_m", noise_rms_m, "CompensationResult.noise_rms_m"),
           FIELD(R, "/signal_band_hz", signal_band_hz, "CompensationResult.signal_band_hz"),
           FIELD(R, "/coverage_factor", coverage_factor, "CompensationResult.coverage_factor"),
           FIELD(R, "/max_abs_band_m", max_abs_band_m, "CompensationResult.max_abs_band_m"),
           FIELD(R, "/rms_residual_m", rms_residual_m, "CompensationResult.rms_residual_m")});
  for (auto series : {&CompensationResult::z_m, &CompensationResult::band_m, &CompensationResult::residual_m}) {
    CompensationResult bad = r;
    (bad.*series)[1] = kNaN;
    EXPECT_THROW(require_finite(FiniteCheck("CompensationResult", {}), bad), NonFiniteResult);
  }
}

TEST(FiniteResults, ClosedPlanResultEveryJsonNumberIsChecked) {
  ClosedPlanResult r;
  r.speed_rad_s = 2, r.ront_true_m = 1e-6, r.dynamic_error_m = 1e-8, r.simulated_dynamic_error_m = 1.1e-8;
  r.run_up_s = 0.5, r.run_up_revolutions = 0.08, r.settling_s = 0.1, r.scan_time_s = 3.7;
  using R = ClosedPlanResult;
  walk<R>(
      "ClosedPlanResult", r,
      {FIELD(R, "/speed_rad_s", speed_rad_s, "ClosedPlanResult.speed_rad_s"),
       FIELD(R, "/speed_rpm", speed_rad_s, "ClosedPlanResult.speed_rad_s"),
       FIELD(R, "/ront_true_m", ront_true_m, "ClosedPlanResult.ront_true_m"),
       FIELD(R, "/dynamic_error_m", dynamic_error_m, "ClosedPlanResult.dynamic_error_m"),
       FIELD(R, "/simulated_dynamic_error_m", simulated_dynamic_error_m, "ClosedPlanResult.simulated_dynamic_error_m"),
       FIELD(R, "/run_up_s", run_up_s, "ClosedPlanResult.run_up_s"),
       FIELD(R, "/run_up_revolutions", run_up_revolutions, "ClosedPlanResult.run_up_revolutions"),
       FIELD(R, "/settling_s", settling_s, "ClosedPlanResult.settling_s"),
       FIELD(R, "/scan_time_s", scan_time_s, "ClosedPlanResult.scan_time_s")});
}

TEST(FiniteResults, RoundnessResultEveryJsonNumberIsCheckedOrAbsent) {
  RoundnessResult r;
  r.true_profile = {{1e-7, -1e-7, 5e-3}, 2e-6, 1.5e-6};
  r.indicated = {{1.1e-7, -1e-7, 5e-3}, 2.1e-6, 1.6e-6};
  r.simulated = RoundnessFigures{{1.2e-7, -1e-7, 5e-3}, 2.2e-6, 1.7e-6};
  r.dynamic_error_m = 1e-7, r.simulated_dynamic_error_m = 2e-7;
  r.simulation = SimulatedRevolution{{}, 0.5, 0.1, 1.6, 3.2, 1e-4};
  r.speed_rad_s = 3, r.tangential_velocity_m_s = 0.015;
  using R = RoundnessResult;
  auto figures = [](const std::string& key, const std::string& field, auto get) {
    std::vector<Field<R>> f;
    f.push_back({"/" + key + "/centre_x_m", [get](R& r) -> double& { return get(r).circle.centre_x_m; },
                 "RoundnessResult." + field + ".circle.centre_x_m"});
    f.push_back({"/" + key + "/centre_y_m", [get](R& r) -> double& { return get(r).circle.centre_y_m; },
                 "RoundnessResult." + field + ".circle.centre_y_m"});
    f.push_back({"/" + key + "/radius_m", [get](R& r) -> double& { return get(r).circle.radius_m; },
                 "RoundnessResult." + field + ".circle.radius_m"});
    f.push_back({"/" + key + "/ront_m", [get](R& r) -> double& { return get(r).ront_m; },
                 "RoundnessResult." + field + ".ront_m"});
    f.push_back({"/" + key + "/ront_filtered_m", [get](R& r) -> double& { return *get(r).ront_filtered_m; },
                 "RoundnessResult." + field + ".ront_filtered_m"});
    return f;
  };
  std::vector<Field<R>> fields = {
      FIELD(R, "/speed_rad_s", speed_rad_s, "RoundnessResult.speed_rad_s"),
      FIELD(R, "/speed_rpm", speed_rad_s, "RoundnessResult.speed_rad_s"),
      FIELD(R, "/tangential_velocity_m_s", tangential_velocity_m_s, "RoundnessResult.tangential_velocity_m_s"),
      FIELD(R, "/dynamic_error_m", dynamic_error_m, "RoundnessResult.dynamic_error_m"),
      FIELD(R, "/simulated_dynamic_error_m", simulated_dynamic_error_m.value(),
            "RoundnessResult.simulated_dynamic_error_m"),
      FIELD(R, "/ront_true_m", true_profile.ront_filtered_m.value(), "RoundnessResult.true_profile.ront_filtered_m"),
      FIELD(R, "/ront_indicated_m", indicated.ront_filtered_m.value(), "RoundnessResult.indicated.ront_filtered_m"),
      FIELD(R, "/ront_simulated_m", simulated->ront_filtered_m.value(), "RoundnessResult.simulated.ront_filtered_m"),
      FIELD(R, "/simulation/run_up_s", simulation->run_up_s, "RoundnessResult.simulation.run_up_s"),
      FIELD(R, "/simulation/settling_s", simulation->settling_s, "RoundnessResult.simulation.settling_s"),
      FIELD(R, "/simulation/duration_s", simulation->duration_s, "RoundnessResult.simulation.duration_s"),
      FIELD(R, "/simulation/revolutions", simulation->revolutions, "RoundnessResult.simulation.revolutions"),
      FIELD(R, "/simulation/time_step_s", simulation->time_step_s, "RoundnessResult.simulation.time_step_s")};
  for (auto&& f : figures("true", "true_profile", [](R& r) -> RoundnessFigures& { return r.true_profile; }))
    fields.push_back(f);
  for (auto&& f : figures("indicated", "indicated", [](R& r) -> RoundnessFigures& { return r.indicated; }))
    fields.push_back(f);
  for (auto&& f : figures("simulated", "simulated", [](R& r) -> RoundnessFigures& { return *r.simulated; }))
    fields.push_back(f);
  walk<R>("RoundnessResult", r, fields);
  // Without a simulation or a filter those keys are null and nothing is required of them.
  RoundnessResult plain = r;
  plain.simulated.reset(), plain.simulation.reset(), plain.simulated_dynamic_error_m.reset();
  plain.true_profile.ront_filtered_m.reset(), plain.indicated.ront_filtered_m.reset();
  EXPECT_NO_THROW(require_finite(FiniteCheck("RoundnessResult", {}), plain));
  const nlohmann::json j = plain;
  EXPECT_TRUE(j["simulated"].is_null() && j["simulation"].is_null() && j["ront_simulated_m"].is_null());
}

TEST(FiniteResults, SphereTestResultEveryJsonNumberIsCheckedOrAbsent) {
  SphereTestResult r;
  r.velocity_m_s = 0.1, r.acceleration_m_s2 = 1.0, r.sphere_diameter_m = 25e-3, r.tip_radius_m = 1.5e-3;
  r.inertial_offset_m = 1e-8, r.centre_m = {1e-9, 2e-9, 3e-9}, r.fitted_diameter_m = 25.00001e-3, r.size_error_m = 1e-8;
  r.radius_error_m = 5e-9, r.form_range_m = 2e-8, r.time_s = 4, r.time_step_s = 1e-5;
  SpherePathResult q;
  q.name = "equator", q.circle_radius_m = 12.5e-3, q.scanned_length_m = 0.078, q.run_up_length_m = 5e-3, q.time_s = 0.9;
  q.normal_acceleration_m_s2 = 0.7, q.centripetal_acceleration_m_s2 = 0.8, q.min_radial_deviation_m = -1e-8;
  q.max_radial_deviation_m = 1e-8, q.max_abs_dynamic_deviation_m = 2e-8;
  r.paths = {q};
  using R = SphereTestResult;
  walk<R>(
      "SphereTestResult", r,
      {FIELD(R, "/velocity_m_s", velocity_m_s, "SphereTestResult.velocity_m_s"),
       FIELD(R, "/acceleration_m_s2", acceleration_m_s2.value(), "SphereTestResult.acceleration_m_s2"),
       FIELD(R, "/sphere_diameter_m", sphere_diameter_m, "SphereTestResult.sphere_diameter_m"),
       FIELD(R, "/tip_radius_m", tip_radius_m, "SphereTestResult.tip_radius_m"),
       FIELD(R, "/form_range_m", form_range_m, "SphereTestResult.form_range_m"),
       FIELD(R, "/size_error_m", size_error_m, "SphereTestResult.size_error_m"),
       FIELD(R, "/radius_error_m", radius_error_m, "SphereTestResult.radius_error_m"),
       FIELD(R, "/fitted_diameter_m", fitted_diameter_m, "SphereTestResult.fitted_diameter_m"),
       FIELD(R, "/centre_m/0", centre_m[0], "SphereTestResult.centre_m[0]"),
       FIELD(R, "/centre_m/1", centre_m[1], "SphereTestResult.centre_m[1]"),
       FIELD(R, "/centre_m/2", centre_m[2], "SphereTestResult.centre_m[2]"),
       FIELD(R, "/inertial_offset_m", inertial_offset_m, "SphereTestResult.inertial_offset_m"),
       FIELD(R, "/time_s", time_s, "SphereTestResult.time_s"),
       FIELD(R, "/time_step_s", time_step_s, "SphereTestResult.time_step_s"),
       FIELD(R, "/paths/0/circle_radius_m", paths[0].circle_radius_m, "SphereTestResult.paths[0].circle_radius_m"),
       FIELD(R, "/paths/0/scanned_length_m", paths[0].scanned_length_m, "SphereTestResult.paths[0].scanned_length_m"),
       FIELD(R, "/paths/0/run_up_length_m", paths[0].run_up_length_m, "SphereTestResult.paths[0].run_up_length_m"),
       FIELD(R, "/paths/0/time_s", paths[0].time_s, "SphereTestResult.paths[0].time_s"),
       FIELD(R, "/paths/0/normal_acceleration_m_s2", paths[0].normal_acceleration_m_s2,
             "SphereTestResult.paths[0].normal_acceleration_m_s2"),
       FIELD(R, "/paths/0/centripetal_acceleration_m_s2", paths[0].centripetal_acceleration_m_s2,
             "SphereTestResult.paths[0].centripetal_acceleration_m_s2"),
       FIELD(R, "/paths/0/min_radial_deviation_m", paths[0].min_radial_deviation_m,
             "SphereTestResult.paths[0].min_radial_deviation_m"),
       FIELD(R, "/paths/0/max_radial_deviation_m", paths[0].max_radial_deviation_m,
             "SphereTestResult.paths[0].max_radial_deviation_m"),
       FIELD(R, "/paths/0/form_range_m", paths[0].max_radial_deviation_m,
             "SphereTestResult.paths[0].max_radial_deviation_m"),
       FIELD(R, "/paths/0/max_abs_dynamic_deviation_m", paths[0].max_abs_dynamic_deviation_m,
             "SphereTestResult.paths[0].max_abs_dynamic_deviation_m")});
  // No run-up: acceleration_m_s2 is absent (null), not an error.
  SphereTestResult still = r;
  still.acceleration_m_s2.reset();
  EXPECT_NO_THROW(require_finite(FiniteCheck("SphereTestResult", {}), still));
  EXPECT_TRUE(nlohmann::json(still)["acceleration_m_s2"].is_null());
}

TEST(FiniteResults, AmplitudeSpectrumAndSimulationEveryJsonNumberIsCheckedOrNotAvailable) {
  AmplitudeSpectrum s;
  s.frequency_hz = {0, 10}, s.amplitude = {1e-6, 2e-6}, s.bin_spacing_hz = 10, s.frequency_resolution_hz = 10;
  s.sample_rate_hz = 20, s.samples = 2, s.fft_length = 2, s.dominant = {10, 2e-6, 1, 0};
  using A = AmplitudeSpectrum;
  walk<A>("AmplitudeSpectrum", s,
          {FIELD(A, "/dominant_frequency_hz", dominant.frequency_hz, "AmplitudeSpectrum.dominant.frequency_hz"),
           FIELD(A, "/dominant_amplitude_m", dominant.amplitude, "AmplitudeSpectrum.dominant.amplitude"),
           FIELD(A, "/sample_rate_hz", sample_rate_hz, "AmplitudeSpectrum.sample_rate_hz"),
           FIELD(A, "/frequency_resolution_hz", frequency_resolution_hz, "AmplitudeSpectrum.frequency_resolution_hz"),
           FIELD(A, "/bin_spacing_hz", bin_spacing_hz, "AmplitudeSpectrum.bin_spacing_hz")});
  // No peak in the band (dominant.bin = 0): its NaN is "not available", null in JSON.
  AmplitudeSpectrum none = s;
  none.dominant = {};
  EXPECT_NO_THROW(require_finite(FiniteCheck("AmplitudeSpectrum", {}), none));
  EXPECT_TRUE(nlohmann::json(none)["dominant_frequency_hz"].is_null());

  SimulationResult r;
  r.duration_s = 1, r.samples = 10, r.time_step_s = 0.1, r.max_abs_deviation_m = 1e-6,
  r.max_abs_deviation_position_m = 1e-3;
  r.rms_deviation_m = 5e-7, r.local_estimate_computed = true, r.max_abs_local_deviation_m = 9e-7;
  r.max_abs_local_deviation_position_m = 2e-3, r.local_cutoff_m = 0.8e-3;
  using S = SimulationResult;
  walk<S>(
      "SimulationResult", r,
      {FIELD(S, "/rms_deviation_m", rms_deviation_m, "SimulationResult.rms_deviation_m"),
       FIELD(S, "/duration_s", duration_s, "SimulationResult.duration_s"),
       FIELD(S, "/time_step_s", time_step_s, "SimulationResult.time_step_s"),
       FIELD(S, "/max_abs_deviation_m", max_abs_deviation_m, "SimulationResult.max_abs_deviation_m"),
       FIELD(S, "/max_abs_deviation_position_m", max_abs_deviation_position_m,
             "SimulationResult.max_abs_deviation_position_m"),
       FIELD(S, "/local_max_abs_deviation_m", max_abs_local_deviation_m, "SimulationResult.max_abs_local_deviation_m"),
       FIELD(S, "/local_max_abs_deviation_position_m", max_abs_local_deviation_position_m,
             "SimulationResult.max_abs_local_deviation_position_m"),
       FIELD(S, "/local_cutoff_m", local_cutoff_m, "SimulationResult.local_cutoff_m")});
}

// Valid inputs whose arithmetic overflows, through the library: the spectra of a 1e160 m sine
// (|X_k|^2 ~ (A n / 4)^2 overflows; the spectrogram's of 1e308 m), the comparison of scans 1e300 m high (d^2 overflows), the
// compensation of a 1e200 m record.
TEST(FiniteResults, SpectraOfAnOverflowingSignalAreAnErrorNamingTheBin) {
  std::vector<double> x(256);
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = 1e160 * std::sin(2 * std::numbers::pi * 10.0 * double(j) / 256);
  auto expect = [](const std::function<void()>& f, const std::string& prefix, const std::string& largest) {
    try {
      f();
      ADD_FAILURE() << prefix << ": no error";
    } catch (const NonFiniteResult& e) {
      EXPECT_TRUE(e.parameter().starts_with(prefix)) << e.what();
      EXPECT_NE(e.rule().find("256 samples"), std::string::npos) << e.what();
      EXPECT_NE(e.rule().find(largest), std::string::npos) << e.what();
    }
  };
  expect([&] { (void)amplitude_spectrum(x, 1.0 / 256); }, "AmplitudeSpectrum.amplitude[", "1e+160");
  expect([&] { (void)welch_psd(x, 1.0 / 256); }, "PowerSpectralDensity.psd[", "1e+160");
  // The spectrogram takes |X_k| without squaring it (std::abs): its transform itself must overflow, a
  // constant 1e308 m summed over a 64-sample frame (Hann: sum w = 32, 32 x 1e308 > 1.8e308).
  const std::vector<double> flat(256, 1e308);
  StftOptions so;
  so.segment_length = 64;
  so.remove_mean = false;
  expect([&] { (void)spectrogram(flat, 1.0 / 256, 0, so); }, "Spectrogram.amplitude[", "1e+308");
  // At 1e100 m the spectrum is finite and linear in the amplitude: the 10 Hz bin of a sine of
  // amplitude A on whole periods reads A (Hann window, coherent gain corrected).
  for (double& v : x) v *= 1e-60;
  const AmplitudeSpectrum s = amplitude_spectrum(x, 1.0 / 256);
  EXPECT_NEAR(s.amplitude[10] / 1e100, 1, 1e-9);
}

TEST(FiniteResults, ScansOfOverflowingHeightsAreAnErrorNamingTheStatistic) {
  SampledProfile m;
  for (int i = 0; i < 32; ++i) {
    m.x.push_back(1e-4 * i);
    m.z.push_back(i % 2 ? 1e300 : -1e300);
  }
  CompareInput in;
  in.measured = m;
  in.reference = sine_surface(1e-6, 2e-3);
  in.options.align = false;
  try {
    (void)compare_scans(in);
    ADD_FAILURE() << "no error";
  } catch (const NonFiniteResult& e) {
    // The mean of d is finite (the signs cancel), its square is not: the RMS overflows.
    EXPECT_EQ(e.parameter(), "DifferenceStats.rms_m") << e.what();
    EXPECT_EQ(e.value(), "inf");
  }
}

// An identification or a plan is a result only with status ok; the other statuses carry NaN by design
// where they have no value (null in JSON) and are not refused.
TEST(FiniteResults, IdentifyAndPlanAreCheckedWhenTheirStatusGivesAResult) {
  IdentifyResult id;
  id.status = IdentifyStatus::ok;
  id.natural_frequency_hz = 160, id.damping_ratio = 0.02, id.damped_frequency_hz = 159.97, id.decay_rate_1_s = 20.1;
  id.quality_factor = 25, id.amplitude_m = 1e-5, id.offset_m = 0, id.drift_m_s = 0;
  EXPECT_NO_THROW(require_finite(FiniteCheck("IdentifyResult", {}), id));
  IdentifyResult bad = id;
  bad.damping_ratio = kNaN;
  try {
    require_finite(FiniteCheck("IdentifyResult", {}), bad);
    ADD_FAILURE();
  } catch (const NonFiniteResult& e) {
    EXPECT_EQ(e.parameter(), "IdentifyResult.damping_ratio");
  }
  IdentifyResult none;  // every estimate NaN
  none.status = IdentifyStatus::no_oscillation;
  EXPECT_NO_THROW(require_finite(FiniteCheck("IdentifyResult", {}), none));

  PlanResult plan;
  plan.status = PlanStatus::ok;
  plan.scan_time_s = 1, plan.max_deviation_m = 1e-7, plan.max_deviation_position_m = 1e-3;
  plan.x_m = {0, 1e-3}, plan.t_s = {0, 0.1}, plan.v_m_s = {0, 0.01}, plan.a_m_s2 = {0.2, 0}, plan.e_m = {0, 1e-7};
  plan.segments = {{0, 1e-3, 0.01, Binding::velocity}};
  EXPECT_NO_THROW(require_finite(FiniteCheck("PlanResult", {}), plan));
  PlanResult v = plan;
  v.v_m_s[1] = kNaN;
  try {
    require_finite(FiniteCheck("PlanResult", {}), v);
    ADD_FAILURE();
  } catch (const NonFiniteResult& e) {
    EXPECT_EQ(e.parameter(), "PlanResult.v_m_s[1]");
  }
  PlanResult infeasible;  // scan_time_s and the deviations NaN: there is no plan
  infeasible.status = PlanStatus::infeasible;
  EXPECT_NO_THROW(require_finite(FiniteCheck("PlanResult", {}), infeasible));
}

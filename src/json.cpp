#include "scanbound/json.hpp"

#include <cmath>
#include <numbers>

namespace scanbound {

namespace {
// Writes every field of a per-point table into j.
template <class Point>
void put_fields(nlohmann::json& j, const Point& p, const PointFields<Point>& fields) {
  for (const auto& [name, member] : fields) j[name] = json_number(p.*member);
}
}  // namespace

nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

const PointFields<CurvePoint>& curve_point_fields() {
  static const PointFields<CurvePoint> f = {{"velocity_m_s", &CurvePoint::velocity_m_s},
                                            {"frequency_hz", &CurvePoint::frequency_hz},
                                            {"indicated_amplitude_m", &CurvePoint::amplitude_m},
                                            {"amplitude_deviation_m", &CurvePoint::amplitude_deviation_m},
                                            {"form_deviation_m", &CurvePoint::form_deviation_m},
                                            {"form_lag_deviation_m", &CurvePoint::form_lag_deviation_m},
                                            {"phase_rad", &CurvePoint::phase_rad}};
  return f;
}

const PointFields<SweepPoint>& sweep_point_fields() {
  static const PointFields<SweepPoint> f = {
      {"velocity_m_s", &SweepPoint::velocity_m_s},
      {"excitation_frequency_hz", &SweepPoint::excitation_frequency_hz},
      {"dominant_frequency_hz", &SweepPoint::dominant_frequency_hz},
      {"dominant_amplitude_m", &SweepPoint::dominant_amplitude_m},
      {"steady_amplitude_m", &SweepPoint::steady_amplitude_m},
      {"deviation_dominant_frequency_hz", &SweepPoint::deviation_dominant_frequency_hz},
      {"deviation_dominant_amplitude_m", &SweepPoint::deviation_dominant_amplitude_m}};
  return f;
}

void to_json(nlohmann::json& j, const Probe& p) {
  const auto c = characteristics(p);
  j["name"] = p.name;
  j["source"] = p.source;
  j["natural_frequency_hz"] = json_number(c.natural_frequency_hz);
  j["angular_natural_frequency_rad_s"] = json_number(c.angular_natural_frequency_rad_s);
  j["damping_ratio"] = json_number(c.damping_ratio);
  j["damped_frequency_hz"] = json_number(c.damped_frequency_hz);
  j["resonance_frequency_hz"] = json_number(c.resonance_frequency_hz);
  j["peak_gain"] = json_number(c.peak_gain);
  j["static_gain"] = json_number(c.static_gain);
  j["group_delay_s"] = json_number(c.group_delay_s);
  j["quality_factor"] = json_number(c.quality_factor);
  if (p.physical) {
    const auto& ph = *p.physical;
    j["physical"] = {{"inertia_kg_m2", ph.inertia_kg_m2},
                     {"damping_n_m_s_rad", ph.damping_n_m_s_rad},
                     {"stiffness_n_m_rad", ph.stiffness_n_m_rad},
                     {"stylus_length_m", ph.stylus_length_m},
                     {"sensor_arm_m", ph.sensor_arm_m},
                     {"contact_stiffness_n_m", ph.contact_stiffness_n_m}};
  }
  if (p.uncertainty) {
    j["natural_frequency_uncertainty_hz"] = json_number(p.uncertainty->natural_frequency_hz);
    j["damping_ratio_uncertainty"] = json_number(p.uncertainty->damping_ratio);
    j["uncertainty"] = "standard uncertainty (k = 1)";
  }
  if (!p.note.empty()) j["note"] = p.note;
  if (p.channels) {
    const auto& ch = *p.channels;
    j["channels"] = {{"names", ch.names},
                     {"unit", ch.unit},
                     {"coefficients", ch.coefficients},
                     {"offset_m", json_number(ch.offset_m)}};
    // The 3 x N matrix M and the unit normal n the reduced coefficients n^T M came from (probe file
    // [channels] coefficients = three rows, normal), when the file gave a matrix.
    if (ch.matrix) j["channels"]["matrix"] = {(*ch.matrix)[0], (*ch.matrix)[1], (*ch.matrix)[2]};
    if (ch.normal) j["channels"]["normal"] = {(*ch.normal)[0], (*ch.normal)[1], (*ch.normal)[2]};
  }
}

void to_json(nlohmann::json& j, const CurvePoint& c) { put_fields(j, c, curve_point_fields()); }

void to_json(nlohmann::json& j, const Stage& s) { j = {{"stage", s.stage}, {"from_m_s", s.from_m_s}, {"to_m_s", s.to_m_s}}; }

void to_json(nlohmann::json& j, const CurveResult& r) {
  j["resonance_velocity_m_s"] = json_number(r.resonance_velocity_m_s);
  j["allowable_velocity_m_s"] = json_number(r.allowable.velocity_m_s);
  j["allowable_status"] = to_string(r.allowable.status);
  j["allowable_message"] = r.allowable.message;
  j["stages"] = r.stages;
  j["points"] = r.points;
}

void to_json(nlohmann::json& j, const PeakHeight& p) {
  j = {{"index", p.index},
       {"position_m", p.position_m},
       {"velocity_m_s", p.velocity_m_s},
       {"indicated_height_m", p.indicated_height_m}};
}

void to_json(nlohmann::json& j, const AccelPoint& p) {
  j = {{"acceleration_m_s2", p.acceleration_m_s2}, {"delta_amplitude_m", p.delta_amplitude_m}};
  j["peaks"] = p.peaks;
  j["all_peaks"] = p.all_peaks;
}

void to_json(nlohmann::json& j, const SimulationResult& r) {
  j["duration_s"] = r.duration_s;
  j["samples"] = r.samples;
  j["time_step_s"] = r.time_step_s;
  j["max_abs_deviation_m"] = r.max_abs_deviation_m;
  j["max_abs_deviation_position_m"] = r.max_abs_deviation_position_m;
  j["rms_deviation_m"] = r.rms_deviation_m;
  const bool local = r.local_estimate_computed;
  j["local_max_abs_deviation_m"] = local ? nlohmann::json(r.max_abs_local_deviation_m) : nlohmann::json();
  j["local_max_abs_deviation_position_m"] = local ? nlohmann::json(r.max_abs_local_deviation_position_m) : nlohmann::json();
  j["local_derivatives"] = r.local_derivatives;
  j["local_cutoff_m"] = r.local_cutoff_m;
}

void to_json(nlohmann::json& j, const SweepPoint& p) { put_fields(j, p, sweep_point_fields()); }

void to_json(nlohmann::json& j, const SweepResult& r) {
  j["resonance_velocity_m_s"] = json_number(r.resonance_velocity_m_s);
  j["points"] = r.points;
}

void to_json(nlohmann::json& j, const SpectralPeak& p) {
  j = {{"frequency_hz", json_number(p.frequency_hz)}, {"spectral_amplitude_m", json_number(p.amplitude)}};
}

void to_json(nlohmann::json& j, const AmplitudeSpectrum& s) {
  j["samples"] = s.samples;
  j["sample_rate_hz"] = s.sample_rate_hz;
  j["window"] = to_string(s.window);
  j["fft_length"] = s.fft_length;
  j["dominant_frequency_hz"] = json_number(s.dominant.frequency_hz);
  j["dominant_amplitude_m"] = json_number(s.dominant.amplitude);
  j["frequency_resolution_hz"] = s.frequency_resolution_hz;
  j["bin_spacing_hz"] = s.bin_spacing_hz;
}

void to_json(nlohmann::json& j, const PowerSpectralDensity& s) {
  double power = 0;  // Parseval: the mean square is sum_k P_k df
  for (double v : s.psd) power += v * s.bin_spacing_hz;
  j = {{"segments", s.segments},
       {"segment_length", s.segment_length},
       {"bin_spacing_hz", s.bin_spacing_hz},
       {"total_power_m2", power},
       {"rms_m", std::sqrt(power)}};
}

void to_json(nlohmann::json& j, const Spectrogram& s) {
  j = {{"frames", s.frames},
       {"bins", s.bins},
       {"segment_duration_s", s.segment_duration_s},
       {"hop_s", s.hop_s},
       {"frequency_resolution_hz", s.frequency_resolution_hz}};
}

void to_json(nlohmann::json& j, const Baseline& b) {
  j["velocity_m_s"] = json_number(b.velocity_m_s);
  j["scan_time_s"] = json_number(b.scan_time_s);
  j["max_deviation_m"] = json_number(b.max_deviation_m);
  j["max_deviation_position_m"] = json_number(b.max_deviation_position_m);
  j["status"] = to_string(b.status);
  j["description"] = b.description;
}

void to_json(nlohmann::json& j, const PlanSegment& s) {
  j = {{"from_m", s.from_m}, {"to_m", s.to_m}, {"max_velocity_m_s", s.max_velocity_m_s}, {"binding", to_string(s.binding)}};
}

void to_json(nlohmann::json& j, const PlanResult& r) {
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["remedies"] = nlohmann::json::array();
  for (PlanRemedy m : r.remedies) j["remedies"].push_back(to_string(m));
  j["reference"] = r.reference;
  j["verified_against"] = to_string(r.verified_against);
  j["verification_at_samples"] = r.verification_at_samples;
  j["verification_time_step_s"] = json_number(r.verification_time_step_s);
  j["tip_radius_m"] = r.tip_radius_m;
  j["plan_source"] = r.plan_source;
  j["scan_time_s"] = json_number(r.scan_time_s);
  j["max_deviation_m"] = json_number(r.max_deviation_m);
  j["max_deviation_position_m"] = json_number(r.max_deviation_position_m);
  j["tolerance_m"] = r.tolerance_m;
  j["iterations"] = r.iterations;
  j["cutoff_m"] = r.cutoff_m;
  j["knots"] = r.x_m.size();
  if (r.status == PlanStatus::infeasible) {
    j["infeasible_position_m"] = json_number(r.infeasible_position_m);
    j["infeasible_from_m"] = json_number(r.infeasible_from_m);
    j["infeasible_to_m"] = json_number(r.infeasible_to_m);
    j["smallest_deviation_m"] = json_number(r.smallest_deviation_m);
  }
  nlohmann::json b = nlohmann::json::object();
  if (r.constant_velocity) b["constant_velocity"] = *r.constant_velocity;
  if (r.paper_strategy) b["paper_strategy"] = *r.paper_strategy;
  if (r.paper_as_published) b["paper_as_published"] = *r.paper_as_published;
  j["baselines"] = b;
  j["segments"] = r.segments;
  if (r.robust) {
    const auto& c = *r.robust;
    j["robust"] = {{"coverage", c.box.coverage},
                   {"natural_frequency_range_hz", {c.box.natural_frequency_lo_hz, c.box.natural_frequency_hi_hz}},
                   {"damping_ratio_range", {c.box.damping_ratio_lo, c.box.damping_ratio_hi}},
                   {"planned_tolerance_m", json_number(c.planned_tolerance_m)},
                   {"max_deviation_m", json_number(c.max_deviation_m)},
                   {"worst_natural_frequency_hz", json_number(c.natural_frequency_hz)},
                   {"worst_damping_ratio", json_number(c.damping_ratio)},
                   {"at_corner", c.at_corner},
                   {"models", c.models},
                   {"rounds", c.rounds}};
  }
  if (r.contact) {
    const auto& c = *r.contact;
    j["contact"] = {{"min_contact_force_n", json_number(c.min_contact_force_n)},
                    {"measuring_force_n", json_number(c.measuring_force_n)},
                    {"preload_deflection_m", json_number(c.preload_deflection_m)},
                    {"deviation_limit_m", json_number(c.deviation_limit_m)},
                    {"verified_min_contact_force_n", json_number(c.verified_min_contact_force_n)},
                    {"position_m", json_number(c.position_m)},
                    {"lifted_off", c.lifted_off}};
  }
  if (r.compensation) {
    const auto& c = *r.compensation;
    j["compensation"] = {{"natural_frequency_error", json_number(c.model.natural_frequency_error)},
                         {"damping_ratio_error", json_number(c.model.damping_ratio_error)},
                         {"floor_m", json_number(c.model.floor_m)},
                         {"residual_factor", json_number(c.residual_factor)},
                         {"deviation_tolerance_m", json_number(c.deviation_tolerance_m)},
                         {"residual_bound_m", json_number(c.residual_bound_m)},
                         {"scan_time_s", json_number(r.scan_time_s)},
                         {"uncompensated_status", to_string(c.uncompensated_status)},
                         {"uncompensated_scan_time_s", json_number(c.uncompensated_scan_time_s)},
                         {"time_saved_s", json_number(c.time_saved_s)},
                         {"speedup", json_number(c.speedup)}};
  }
}

void to_json(nlohmann::json& j, const CompensationResult& r) {
  j["method"] = to_string(r.method);
  j["lambda"] = json_number(r.lambda);
  j["noise_rms_m"] = json_number(r.noise_rms_m);
  j["signal_band_hz"] = json_number(r.signal_band_hz);
  j["edge_samples"] = r.edge_samples;
  j["coverage_factor"] = json_number(r.coverage_factor);
  j["max_abs_band_m"] = json_number(r.max_abs_band_m);
  j["rms_residual_m"] = json_number(r.rms_residual_m);
  j["samples"] = r.z_m.size();
  j["status"] = to_string(r.status);
  j["message"] = r.message;
}

void to_json(nlohmann::json& j, const ContactResult& r) {
  j["status"] = to_string(r.status);
  j["min_contact_force_n"] = json_number(r.min_contact_force_n);
  j["min_force_position_m"] = json_number(r.min_force_position_m);
  j["min_force_time_s"] = json_number(r.min_force_time_s);
  j["time_step_s"] = json_number(r.time_step_s);
  nlohmann::json flights = nlohmann::json::array();
  for (const auto& f : r.flights)
    flights.push_back({{"start_s", json_number(f.start_s)}, {"end_s", json_number(f.end_s)},
                       {"start_position_m", json_number(f.start_position_m)},
                       {"end_position_m", json_number(f.end_position_m)}, {"max_gap_m", json_number(f.max_gap_m)},
                       {"landed", f.landed}});
  j["flights"] = flights;
}

void to_json(nlohmann::json& j, const IdentifyResult& r) {
  const auto& seg = r.segment;
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["natural_frequency_hz"] = json_number(r.natural_frequency_hz);
  j["natural_frequency_uncertainty_hz"] = json_number(r.natural_frequency_uncertainty_hz);
  j["damping_ratio"] = json_number(r.damping_ratio);
  j["damping_ratio_uncertainty"] = json_number(r.damping_ratio_uncertainty);
  j["damped_frequency_hz"] = json_number(r.damped_frequency_hz);
  j["damped_frequency_uncertainty_hz"] = json_number(r.damped_frequency_uncertainty_hz);
  j["decay_rate_1_s"] = json_number(r.decay_rate_1_s);
  j["quality_factor"] = json_number(r.quality_factor);
  j["quality_factor_uncertainty"] = json_number(r.quality_factor_uncertainty);
  j["decay_amplitude_m"] = json_number(r.amplitude_m);
  j["uncertainty"] = "standard uncertainty (k = 1)";
  j["offset_m"] = json_number(r.offset_m);
  j["drift_m_s"] = json_number(r.drift_m_s);
  j["release_time_s"] = json_number(seg.release_time_s);
  j["fit_start_s"] = json_number(seg.start_time_s);
  j["fit_end_s"] = json_number(seg.end_time_s);
  j["release_in_record"] = seg.release_in_record;
  j["ends_in_noise"] = seg.ends_in_noise;
  j["clipped_samples"] = seg.clipped_samples;
  j["cycles_used"] = json_number(r.cycles_used);
  j["samples_used"] = r.samples_used;
  j["residual_rms_m"] = json_number(r.residual_rms_m);
  j["snr_db"] = json_number(r.snr_db);
  j["sample_rate_hz"] = json_number(r.sample_rate_hz);
  j["fft_frequency_hz"] = json_number(r.fft_frequency_hz);
  j["envelope_decay_rate_1_s"] = json_number(r.envelope_decay_rate_1_s);
  j["envelope_damping_ratio"] = json_number(r.envelope_damping_ratio);
  j["segment"] = seg.description;
}

void to_json(nlohmann::json& j, const SpherePathResult& r) {
  j = {{"name", r.name},
       {"circle_radius_m", json_number(r.circle_radius_m)},
       {"scanned_length_m", json_number(r.scanned_length_m)},
       {"run_up_length_m", json_number(r.run_up_length_m)},
       {"time_s", json_number(r.time_s)},
       {"normal_acceleration_m_s2", json_number(r.normal_acceleration_m_s2)},
       {"centripetal_acceleration_m_s2", json_number(r.centripetal_acceleration_m_s2)},
       {"points", r.points},
       {"min_radial_deviation_m", json_number(r.min_radial_deviation_m)},
       {"max_radial_deviation_m", json_number(r.max_radial_deviation_m)},
       {"form_range_m", json_number(r.max_radial_deviation_m - r.min_radial_deviation_m)},
       {"max_abs_dynamic_deviation_m", json_number(r.max_abs_dynamic_deviation_m)}};
}

void to_json(nlohmann::json& j, const SphereTestResult& r) {
  j = {{"velocity_m_s", json_number(r.velocity_m_s)},
       {"acceleration_m_s2", r.acceleration_m_s2 ? json_number(*r.acceleration_m_s2) : nlohmann::json(nullptr)},
       {"sphere_diameter_m", json_number(r.sphere_diameter_m)},
       {"tip_radius_m", json_number(r.tip_radius_m)},
       {"form_range_m", json_number(r.form_range_m)},
       {"size_error_m", json_number(r.size_error_m)},
       {"radius_error_m", json_number(r.radius_error_m)},
       {"fitted_diameter_m", json_number(r.fitted_diameter_m)},
       {"centre_m", {json_number(r.centre_m[0]), json_number(r.centre_m[1]), json_number(r.centre_m[2])}},
       {"inertial_offset_m", json_number(r.inertial_offset_m)},
       {"time_s", json_number(r.time_s)},
       {"time_step_s", json_number(r.time_step_s)},
       {"points", r.points},
       {"paths", r.paths}};
}

void to_json(nlohmann::json& j, const SpherePlanResult& r) {
  j = {{"status", to_string(r.status)},
       {"message", r.message},
       {"binding", r.binding},
       {"velocity_m_s", json_number(r.velocity_m_s)},
       {"allowable_velocity_m_s", json_number(r.allowable_velocity_m_s)},
       {"time_optimal_velocity_m_s", json_number(r.time_optimal_velocity_m_s)},
       {"evaluations", r.evaluations},
       {"form_range_m", json_number(r.test.form_range_m)},
       {"size_error_m", json_number(r.test.size_error_m)},
       {"time_s", json_number(r.test.time_s)},
       {"test", r.test}};
}

void to_json(nlohmann::json& j, const LeastSquaresCircle& c) {
  j["centre_x_m"] = json_number(c.centre_x_m);
  j["centre_y_m"] = json_number(c.centre_y_m);
  j["radius_m"] = json_number(c.radius_m);
}

void to_json(nlohmann::json& j, const RoundnessFigures& f) {
  to_json(j, f.circle);
  j["ront_m"] = json_number(f.ront_m);
  j["ront_filtered_m"] = f.ront_filtered_m ? json_number(*f.ront_filtered_m) : nlohmann::json(nullptr);
}

namespace {
constexpr double rad_s_per_rpm = 2 * std::numbers::pi / 60;
}  // namespace

void to_json(nlohmann::json& j, const RoundnessResult& r) {
  j["speed_rad_s"] = json_number(r.speed_rad_s);
  j["speed_rpm"] = json_number(r.speed_rad_s / rad_s_per_rpm);
  j["tangential_velocity_m_s"] = json_number(r.tangential_velocity_m_s);
  j["true"] = r.true_profile;
  j["indicated"] = r.indicated;
  j["simulated"] = r.simulated ? nlohmann::json(*r.simulated) : nlohmann::json(nullptr);
  j["ront_true_m"] = json_number(r.true_profile.ront_used_m());
  j["ront_indicated_m"] = json_number(r.indicated.ront_used_m());
  j["dynamic_error_m"] = json_number(r.dynamic_error_m);
  j["ront_simulated_m"] = r.simulated ? json_number(r.simulated->ront_used_m()) : nlohmann::json(nullptr);
  j["simulated_dynamic_error_m"] =
      r.simulated_dynamic_error_m ? json_number(*r.simulated_dynamic_error_m) : nlohmann::json(nullptr);
  if (r.simulation) {
    const auto& s = *r.simulation;
    j["simulation"] = {{"run_up_s", json_number(s.run_up_s)},       {"settling_s", json_number(s.settling_s)},
                       {"duration_s", json_number(s.duration_s)},   {"revolutions", json_number(s.revolutions)},
                       {"time_step_s", json_number(s.time_step_s)}};
  } else {
    j["simulation"] = nullptr;
  }
}

void to_json(nlohmann::json& j, const ClosedPlanResult& r) {
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["speed_rad_s"] = json_number(r.speed_rad_s);
  j["speed_rpm"] = json_number(r.speed_rad_s / rad_s_per_rpm);
  j["limited_by_max_speed"] = r.limited_by_max_speed;
  j["ront_true_m"] = json_number(r.ront_true_m);
  j["dynamic_error_m"] = json_number(r.dynamic_error_m);
  j["simulated_dynamic_error_m"] = json_number(r.simulated_dynamic_error_m);
  j["run_up_s"] = json_number(r.run_up_s);
  j["run_up_revolutions"] = json_number(r.run_up_revolutions);
  j["settling_s"] = json_number(r.settling_s);
  j["scan_time_s"] = json_number(r.scan_time_s);
}

void to_json(nlohmann::json& j, const DifferenceStats& s) {
  j["count"] = s.count;
  j["mean_m"] = json_number(s.mean_m);
  j["mean_abs_m"] = json_number(s.mean_abs_m);
  j["median_m"] = json_number(s.median_m);
  j["mode_m"] = json_number(s.mode_m);
  j["mode_bin_width_m"] = json_number(s.mode_bin_width_m);
  j["rms_m"] = json_number(s.rms_m);
  j["max_abs_m"] = json_number(s.max_abs_m);
  j["p95_m"] = json_number(s.p95_m);
}

void to_json(nlohmann::json& j, const CompareResult& r) {
  j["reference"] = r.reference;
  j["shift_m"] = json_number(r.shift_m);
  j["correlation"] = json_number(r.correlation);
  j["grid_step_m"] = json_number(r.grid_step_m);
  j["line_removed"] = r.line_removed;
  j["line_slope"] = json_number(r.line_slope);
  j["line_offset_m"] = json_number(r.line_offset_m);
  j["subtracted"] = r.subtracted;
  j["stats"] = r.stats;
}

void to_json(nlohmann::json& j, const RelativeResult& r) {
  j["slow_velocity_m_s"] = r.slow_velocity_m_s > 0 ? json_number(r.slow_velocity_m_s) : nlohmann::json(nullptr);
  j["entries"] = nlohmann::json::array();
  for (const auto& e : r.entries) {
    nlohmann::json x;
    x["velocity_m_s"] = e.velocity_m_s > 0 ? json_number(e.velocity_m_s) : nlohmann::json(nullptr);
    x["measured"] = e.measured;
    x["predicted"] = e.predicted ? nlohmann::json(*e.predicted) : nlohmann::json(nullptr);
    j["entries"].push_back(std::move(x));
  }
}

}  // namespace scanbound

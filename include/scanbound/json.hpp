#pragma once
/// @file
/// The results as JSON: the optional part scanbound::json (target scanbound_json; it adds nlohmann-json
/// to a consumer's link, the core does not). Every result type has a `to_json(nlohmann::json&, const T&)`
/// found by argument-dependent lookup, so `nlohmann::json j = result;` works; the keys are the ones the
/// command line's `--json` prints (docs/cli.md), with SI units in their names. A number that is not
/// finite (NaN: not computed; inf: unbounded) is written as null, since JSON has neither.
///
/// The per-point tables (field name with its unit, member) are shared with the CSV writers, so a
/// column and a JSON key of the same quantity cannot drift apart.
#include <nlohmann/json.hpp>

#include <utility>
#include <vector>

#include "scanbound/analysis.hpp"
#include "scanbound/compare.hpp"
#include "scanbound/compensate.hpp"
#include "scanbound/contact.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/identify.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/roundness.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/sphere.hpp"

namespace scanbound {

/// A JSON number, or null when v is not finite.
[[nodiscard]] nlohmann::json json_number(double v);

/// One column / key of a per-point table: its name (unit in the name) and the member it reads.
template <class Point>
using PointFields = std::vector<std::pair<const char*, double Point::*>>;
/// velocity_m_s, frequency_hz, indicated_amplitude_m, amplitude_deviation_m, form_deviation_m,
/// form_lag_deviation_m, phase_rad: the curve's CSV columns and its points' JSON keys.
[[nodiscard]] const PointFields<CurvePoint>& curve_point_fields();
/// velocity_m_s, excitation_frequency_hz, dominant_frequency_hz, dominant_amplitude_m, steady_amplitude_m,
/// deviation_dominant_frequency_hz, deviation_dominant_amplitude_m.
[[nodiscard]] const PointFields<SweepPoint>& sweep_point_fields();

/// name, source, characteristics (natural_frequency_hz, damping_ratio, resonance_frequency_hz, ...),
/// the physical parameters when known, and the standard uncertainties when given; a [channels]
/// calibration as channels: names, unit, coefficients (the reduced row n^T M), offset_m, and with a
/// calibration matrix also matrix (its three rows x, y, z) and normal (the unit normal n).
void to_json(nlohmann::json& j, const Probe& p);
void to_json(nlohmann::json& j, const CurvePoint& c);
void to_json(nlohmann::json& j, const Stage& s);
/// resonance_velocity_m_s, allowable_velocity_m_s, allowable_status, allowable_message, stages, points.
void to_json(nlohmann::json& j, const CurveResult& r);
void to_json(nlohmann::json& j, const PeakHeight& p);
/// acceleration_m_s2, delta_amplitude_m, peaks (first and last), all_peaks.
void to_json(nlohmann::json& j, const AccelPoint& p);
/// The summary (never the series): duration_s, samples, time_step_s, max_abs_deviation_m and its
/// position, rms_deviation_m, and the local estimate's local_max_abs_deviation_m, its position,
/// local_derivatives and local_cutoff_m (null when it was not computed).
void to_json(nlohmann::json& j, const SimulationResult& r);
void to_json(nlohmann::json& j, const SweepPoint& p);
/// resonance_velocity_m_s and points.
void to_json(nlohmann::json& j, const SweepResult& r);
/// frequency_hz, spectral_amplitude_m.
void to_json(nlohmann::json& j, const SpectralPeak& p);
/// The summary (not the bins): samples, sample_rate_hz, window, fft_length, dominant_frequency_hz,
/// dominant_amplitude_m, frequency_resolution_hz, bin_spacing_hz.
void to_json(nlohmann::json& j, const AmplitudeSpectrum& s);
/// The summary: segments, segment_length, bin_spacing_hz, total_power_m2 (sum of P_k df), rms_m.
void to_json(nlohmann::json& j, const PowerSpectralDensity& s);
/// The summary: frames, bins, segment_duration_s, hop_s, frequency_resolution_hz.
void to_json(nlohmann::json& j, const Spectrogram& s);
/// status, message, the estimates with their standard uncertainties (natural_frequency_hz, damping_ratio,
/// ...; null without an estimate), the fitted decay (decay_amplitude_m, offset_m, drift_m_s), the segment
/// (release_time_s, fit_start_s, fit_end_s, release_in_record, ends_in_noise, clipped_samples, segment),
/// the fit's statistics (cycles_used, samples_used, residual_rms_m, snr_db, sample_rate_hz) and the
/// starting values (fft_frequency_hz, envelope_decay_rate_1_s, envelope_damping_ratio).
/// Summary of a compensation (the series go to CSV): method, lambda, noise_rms_m, signal_band_hz,
/// edge_samples, coverage_factor, max_abs_band_m, rms_residual_m, status, message.
void to_json(nlohmann::json& j, const CompensationResult& r);
/// status, min_contact_force_n, min_force_position_m, min_force_time_s, time_step_s, flights
/// (start_s, end_s, start_position_m, end_position_m, max_gap_m, landed); no series.
void to_json(nlohmann::json& j, const ContactResult& r);
void to_json(nlohmann::json& j, const IdentifyResult& r);
/// velocity_m_s, scan_time_s, max_deviation_m, max_deviation_position_m, status, description.
void to_json(nlohmann::json& j, const Baseline& b);
/// from_m, to_m, max_velocity_m_s, binding.
void to_json(nlohmann::json& j, const PlanSegment& s);
/// status, message, remedies, reference, verified_against, tip_radius_m, plan_source, scan_time_s,
/// max_deviation_m and its position, tolerance_m, iterations, cutoff_m, knots, baselines
/// (constant_velocity, paper_strategy, paper_as_published, each when computed), segments; and for an
/// infeasible plan infeasible_position_m, infeasible_from_m, infeasible_to_m, smallest_deviation_m.
/// The messages name PlanInput fields (rename_fields gives them a caller's names).
void to_json(nlohmann::json& j, const PlanResult& r);
/// count, mean_m, mean_abs_m, median_m, mode_m, mode_bin_width_m, rms_m, max_abs_m, p95_m.
void to_json(nlohmann::json& j, const DifferenceStats& s);
/// reference, shift_m, correlation, grid_step_m, line_removed, line_slope, line_offset_m, subtracted,
/// stats (DifferenceStats); the series x_m and difference_m are not included (the CSV has them).
void to_json(nlohmann::json& j, const CompareResult& r);
/// slow_velocity_m_s (null if not given), entries: velocity_m_s (null if not given), measured
/// (CompareResult), predicted (CompareResult or null).
void to_json(nlohmann::json& j, const RelativeResult& r);

/// name, circle_radius_m, scanned_length_m, run_up_length_m, time_s, normal_acceleration_m_s2,
/// centripetal_acceleration_m_s2, points, min_radial_deviation_m, max_radial_deviation_m,
/// form_range_m (max - min of the path's own points about the common centre), max_abs_dynamic_deviation_m.
void to_json(nlohmann::json& j, const SpherePathResult& r);
/// velocity_m_s, acceleration_m_s2 (null: no run-up), sphere_diameter_m, tip_radius_m, form_range_m,
/// size_error_m, radius_error_m, fitted_diameter_m, centre_m, inertial_offset_m, time_s, time_step_s,
/// points, paths.
void to_json(nlohmann::json& j, const SphereTestResult& r);
/// status, message, binding, velocity_m_s, allowable_velocity_m_s, time_optimal_velocity_m_s (null: no
/// run-up), evaluations, form_range_m, size_error_m, time_s, test.
void to_json(nlohmann::json& j, const SpherePlanResult& r);
/// centre_x_m, centre_y_m, radius_m.
void to_json(nlohmann::json& j, const LeastSquaresCircle& c);
/// centre_x_m, centre_y_m, radius_m (the least-squares circle), ront_m, ront_filtered_m (null without a filter).
void to_json(nlohmann::json& j, const RoundnessFigures& f);
/// speed_rad_s, speed_rpm, tangential_velocity_m_s; true, indicated (steady state) and simulated (null
/// when not simulated) RoundnessFigures; ront_true_m, ront_indicated_m, dynamic_error_m (after the filter
/// when one is given), ront_simulated_m, simulated_dynamic_error_m; simulation (run_up_s, settling_s,
/// duration_s, revolutions, time_step_s; null when not simulated).
void to_json(nlohmann::json& j, const RoundnessResult& r);
/// status, message, speed_rad_s, speed_rpm, limited_by_max_speed, ront_true_m, dynamic_error_m,
/// simulated_dynamic_error_m, run_up_s, run_up_revolutions, settling_s, scan_time_s. The message names
/// ClosedPlanInput fields.
void to_json(nlohmann::json& j, const ClosedPlanResult& r);

}  // namespace scanbound

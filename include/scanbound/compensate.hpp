#pragma once
// Dynamic compensation: the true profile z recovered from what the probe indicated, z_m = H(s) z,
// by a regularized inverse of H (docs/compensation.md). Two methods:
//   wiener: the Tikhonov / Wiener inverse in the frequency domain, Z = conj(H) Y / (|H|^2 + lambda (w/w_s)^4)
//           (lambda at the band edge w_s, rising as w^4: the stationary form of the smoother below);
//   rts:    a Kalman filter and Rauch-Tung-Striebel smoother on the probe's state-space model with
//           the surface height as an integrated-random-walk state.
// The record must be uniformly sampled in time (a scan at a constant velocity, or resampled).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "scanbound/finite.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/signal.hpp"

namespace scanbound {

enum class CompensationMethod {
  wiener,  ///< Tikhonov / Wiener inverse in the frequency domain (FFTW)
  rts,     ///< Kalman filter + Rauch-Tung-Striebel smoother on the state-space model
};
[[nodiscard]] const char* to_string(CompensationMethod m);  // "wiener", "rts"
/// "wiener" or "rts"; InputError(parameter, text, rule) otherwise.
[[nodiscard]] CompensationMethod parse_compensation_method(const std::string& text, const std::string& parameter);

enum class CompensationStatus {
  ok,                    ///< the noise floor was found above the signal band: lambda follows the stated rule
  noise_floor_not_found, ///< the record's content reaches the upper half of its band (or it has no noise),
                         ///< so the noise floor and the signal band are not separable: the result used the
                         ///< Nyquist frequency as band edge. Sample faster, or give noise_rms_m and lambda.
};
[[nodiscard]] const char* to_string(CompensationStatus s);  // "ok", "noise_floor_not_found"

struct CompensationInput {
  CompensationMethod method = CompensationMethod::wiener;
  std::optional<double> lambda;       ///< Tikhonov weight at the band edge, lambda [1], > 0 (the weight at w is
                                      ///< lambda (w/w_s)^4); none = min(1, |H(f_s)|^2) at the signal band edge f_s
  std::optional<double> noise_rms_m;  ///< RMS of the white sensor noise [m], > 0; none = estimated from the record
  double coverage_factor = 2;         ///< k of the uncertainty band [1], > 0
};

struct CompensationResult {
  std::vector<double> z_m;          ///< compensated (estimated true) height at the record's samples [m]
  std::vector<double> band_m;       ///< half-width of the uncertainty band, k times the standard uncertainty [m]
  std::vector<double> residual_m;   ///< record minus the model's indication of the estimate, y - H z_hat [m]
  double lambda = 0;                ///< the Tikhonov weight used (rts: the one its process noise is matched to) [1]
  CompensationMethod method = CompensationMethod::wiener;
  double noise_rms_m = 0;           ///< sensor noise RMS used (given or estimated) [m]
  double signal_band_hz = 0;        ///< f_s, the highest frequency with content 10x above the noise floor [Hz]
  std::size_t edge_samples = 0;     ///< samples at each end within 1/f_s of the record's ends, where the
                                    ///< estimate lacks the other side's data (max_abs_* exclude them) [1]
  double coverage_factor = 2;       ///< k of band_m [1]
  double max_abs_band_m = 0;        ///< max band_m over the interior [m]
  double rms_residual_m = 0;        ///< RMS of residual_m [m]
  CompensationStatus status = CompensationStatus::ok;
  std::string message;              ///< what the status means for this record
};

/// lambda, noise_rms_m, signal_band_hz, coverage_factor, max_abs_band_m, rms_residual_m and every sample
/// of z_m, band_m and residual_m finite (finite.hpp); compensate checks its result with it (a record of
/// 1e200 m overflows its power spectrum).
void require_finite(const FiniteCheck& check, const CompensationResult& r);

/// Compensates the indicated record y (UniformSignal values [m], time step [s]) for the probe's
/// dynamics. The band combines the noise propagated through the estimator and, when the probe carries
/// an uncertainty (Probe::uncertainty: u(f_n), u(xi)), the change of the estimate under those
/// changes of the model (first order, by re-running the estimator with f_n + u, xi + u).
/// InputError for fewer than 64 samples, a non-finite sample, or invalid CompensationInput fields.
[[nodiscard]] CompensationResult compensate(const Probe& p, const UniformSignal& indicated,
                                            const CompensationInput& in = {});

/// The white-noise level [m] of a record, from the periodogram of its detrended odd extension: the
/// median of the upper half of the band over the median of chi-squared(1) (docs/compensation.md).
[[nodiscard]] double estimate_noise_rms(const UniformSignal& indicated);

}  // namespace scanbound

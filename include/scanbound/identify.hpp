#pragma once
// Identification of a probe from a free-decay recording (paper Sec. IV-A, Fig. 9).
//
// After release from a deflected position the indicated height is the free response of the
// second-order model plus the sensor's offset and a slow drift:
//   z(t) = B e^{-xi w_n (t - t_s)} cos(w_d (t - t_s) + phi) + z_0 + z_1 (t - t_s),
//   w_d = w_n sqrt(1 - xi^2).
// identify_free_decay is a pipeline of named steps (src/identify/, one file each):
//   the decay model (decay_model.cpp): the model above on a window, scaled to tau in [0, 1), with its
//      normal equations and covariance;
//   1. the recording (recording.cpp): outliers (samples far outside the record's range) replaced for
//      the spectra and left out of the fit; scaled; clipped samples (runs at the record's extreme
//      value) left out;
//   2. starting frequencies (starting_frequencies.cpp): the spectrogram of the first differences
//      (best-scored and raw maximum) and the spectrum of its most agitated frame;
//   3. segment location (segment.cpp): the release and the end of the decay (where it sinks into the
//      noise) from the envelope of the band-passed analytic signal, or as the options give them;
//   4. fit and refinement (fit.cpp): w_d from the FFT of the decay (interpolated peak) and xi w_n from
//      a fit of the log-envelope - the paper's method, kept as the starting point; then all six
//      parameters refined together by Levenberg-Marquardt (Eigen) on the raw samples, the release
//      walked back while the samples follow the model and the end moved to where it sinks into the
//      noise, refitted each time;
//   5. statistics and classification (classify.cpp): standard uncertainties from the covariance
//      s^2 (J^T J)^{-1}, s^2 = residual sum of squares / (m - 6), propagated to f_n and xi; the
//      detection statistic; the description of what was found; the status.
// Steps 3-5 run from the best-scored starting frequency (and from the raw maximum when the two
// disagree, keeping the larger detection statistic), then from the others while none finds an oscillation.
// Outcomes that are not errors are an IdentifyStatus with a message on what to do (see the enum).
// Outliers are named in the segment's description.
// Only `ok` gives a probe model; too_few_cycles, low_snr and no_decay still report the
// (untrustworthy) estimates.
#include <cstddef>
#include <limits>
#include <optional>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/spectrum.hpp"

namespace scanbound {

/// Options of identify_free_decay; InputError names the field ("IdentifyOptions.min_cycles") when a
/// value breaks its rule.
struct IdentifyOptions {
  std::optional<double> release_time_s;  ///< start of the decay [s], finite; empty = detect
  std::optional<double> end_time_s;      ///< end of the fit [s], finite; empty = where the decay sinks into the noise
  double min_cycles = 5;                 ///< fewer cycles in the fit: too_few_cycles; > 0 [1]
  double min_snr_db = 20;                ///< lower SNR: low_snr; finite [dB]
  double max_damping_ratio = 0.3;        ///< higher xi: overdamped; in (0, 1) [1]
};

/// The outcome of identify_free_decay, each value with what to do next. Only `ok` gives a probe model.
enum class IdentifyStatus {
  ok,              ///< f_n and xi identified: use identified_probe (save_probe_file).
  too_few_cycles,  ///< fewer than IdentifyOptions.min_cycles cycles in the fit: record longer after the release
                   /// (or reduce the noise if the decay sinks into it early). Estimates reported, untrustworthy.
  low_snr,         ///< SNR below IdentifyOptions.min_snr_db: release from a larger deflection, shield or filter
                   /// the sensor, or average several releases. Estimates reported, untrustworthy.
  no_oscillation,  ///< no free oscillation stands out of the noise: check that the recording holds a release
                   /// followed by a free decay, that it is the probe's output, and sample at >= 5x f_n.
  overdamped,      ///< xi above IdentifyOptions.max_damping_ratio: identify from a frequency or step response
                   /// and enter modal values (f_n, xi) in a probe file.
  no_decay,        ///< xi not above twice its uncertainty (an oscillation that does not measurably decay, e.g.
                   /// a driven one): check that the probe was released, not driven; record longer.
                   /// Estimates reported.
  saturated,       ///< more than half of the decay window clipped, or fewer than max(30, 4 per cycle) usable
                   ///< samples (a sensor driven past its range): release from a smaller deflection or widen
                   ///< the sensor's range.
};

/// "ok", "too_few_cycles", "low_snr", "no_oscillation", "overdamped", "no_decay", "saturated".
[[nodiscard]] const char* to_string(IdentifyStatus s);

/// What was found in the recording.
struct DecaySegment {
  double release_time_s = std::numeric_limits<double>::quiet_NaN();  ///< release: the model's stationary point at the decay's start [s]
  double start_time_s = 0;        ///< first sample of the fit [s]
  double end_time_s = 0;          ///< last sample of the fit [s]
  std::size_t start_index = 0;    ///< first sample of the fit
  std::size_t end_index = 0;      ///< one past the last sample of the fit
  bool release_in_record = false; ///< a contact segment before the release was found (or the given release is after the start)
  bool ends_in_noise = false;     ///< the decay sank into the noise before the record's end
  std::size_t clipped_samples = 0;  ///< samples left out of the fit as clipped (at the record's extreme)
  std::size_t outlier_samples = 0;  ///< samples of the record outside its central range [q_0.5%, q_99.5%]
                                    /// by more than 3x its width: replaced for the spectra, left out of the fit
  std::string description;        ///< one sentence: what was found
};

struct IdentifyResult {
  IdentifyStatus status = IdentifyStatus::no_oscillation;
  std::string message;            ///< what was found, and what to do if status is not ok
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double natural_frequency_hz = nan;              ///< f_n [Hz]
  double natural_frequency_uncertainty_hz = nan;  ///< standard uncertainty u(f_n) [Hz]
  double damping_ratio = nan;                     ///< xi [1]
  double damping_ratio_uncertainty = nan;         ///< u(xi) [1]
  double damped_frequency_hz = nan;               ///< f_d = w_d / 2 pi [Hz]
  double damped_frequency_uncertainty_hz = nan;   ///< u(f_d) [Hz]
  double decay_rate_1_s = nan;                    ///< xi w_n [1/s]
  double decay_rate_uncertainty_1_s = nan;        ///< [1/s]
  double quality_factor = nan;                    ///< Q = 1 / (2 xi) [1]
  double quality_factor_uncertainty = nan;        ///< [1]
  double amplitude_m = nan;                       ///< B at the fit's start [m]
  double phase_rad = nan;                         ///< phi [rad]
  double offset_m = nan;                          ///< z_0 at the fit's start [m]
  double drift_m_s = nan;                         ///< z_1 [m/s]
  double residual_rms_m = nan;                    ///< RMS of the fit's residuals [m]
  double snr_db = nan;                            ///< 20 log10(B / residual RMS) [dB]
  double cycles_used = 0;                         ///< f_d (t_end - t_start) [1]
  std::size_t samples_used = 0;                   ///< samples in the fit
  double fft_frequency_hz = nan;                  ///< step 4: interpolated FFT peak of the decay [Hz]
  double envelope_decay_rate_1_s = nan;           ///< step 4: log-envelope fit, xi w_n [1/s]
  double envelope_damping_ratio = nan;            ///< step 4: from the two above [1]
  double detection_statistic = nan;               ///< (SSR without - SSR with the oscillation) / s^2 [1]
  int iterations = 0;                             ///< Levenberg-Marquardt iterations (all stages)
  double sample_rate_hz = nan;                    ///< [Hz]
  double start_time_s = 0;                        ///< t_s, the model's time origin [s]
  DecaySegment segment;

  bool has_estimate() const;                      ///< f_n and xi are finite
  /// The fitted model z(t) [m] at time t [s] (NaN without an estimate).
  double model(double t_s) const;
};

/// With status ok (a probe model), the estimates natural_frequency_hz, damping_ratio, damped_frequency_hz,
/// decay_rate_1_s, quality_factor, amplitude_m, offset_m and drift_m_s finite (finite.hpp). The other
/// statuses carry NaN by design where there is no estimate, as do the uncertainties and snr_db where
/// the fit cannot give them (null in JSON); they are not checked. identify_free_decay checks its result.
void require_finite(const FiniteCheck& check, const IdentifyResult& r);
/// Identifies the free decay in a uniformly sampled recording (UniformSignal values in m).
/// InputError for a recording that cannot be analysed (see make_uniform_signal; the error names the
/// UniformSignal field) or options that break their rules (naming the IdentifyOptions field, also for a
/// release or end outside the recording); an analysis that runs but cannot give a model returns a status.
[[nodiscard]] IdentifyResult identify_free_decay(const UniformSignal& recording, const IdentifyOptions& opt = {});

/// The identified probe (modal, static gain 1) with its uncertainty, ready for save_probe_file.
/// Throws InputError (naming IdentifyResult.status) when the result has no trustworthy model (status not ok).
[[nodiscard]] Probe identified_probe(const IdentifyResult& r, const std::string& name = "identified");

}  // namespace scanbound

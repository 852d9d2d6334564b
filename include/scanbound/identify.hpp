#pragma once
// Identification of a probe from a free-decay recording (paper Sec. IV-A, Fig. 9).
//
// After release from a deflected position the indicated height is the free response of the
// second-order model plus the sensor's offset and a slow drift:
//   z(t) = B e^{-xi w_n (t - t_s)} cos(w_d (t - t_s) + phi) + z_0 + z_1 (t - t_s),
//   w_d = w_n sqrt(1 - xi^2).
// Steps (identify_free_decay):
//   1. the release and the end of the decay (where it sinks into the noise) are found from the
//      envelope of the band-passed analytic signal; clipped samples (runs at the record's extreme
//      value) are left out;
//   2. w_d from the FFT of the decay (interpolated peak); xi w_n from a fit of the log-envelope
//      (analytic signal via FFT) - the paper's method, kept as the starting point;
//   3. all six parameters refined together by Levenberg-Marquardt (Eigen) on the raw samples, with
//      standard uncertainties from the covariance s^2 (J^T J)^{-1}, s^2 = residual sum of squares /
//      (m - 6), propagated to f_n and xi.
// Outcomes that are not errors are a Status with a message on what to do: too_few_cycles (< 5
// cycles in the fit), low_snr (< 20 dB), no_oscillation, overdamped (xi > 0.3), no_decay (xi not
// above twice its uncertainty: an oscillation that does not measurably decay, e.g. a driven one),
// saturated (more than half of the decay window clipped, or fewer than max(30, 4 per cycle) usable
// samples: a sensor driven past its range). Outliers (samples far outside the record's range) are
// left out and named in the segment's description.
// Only `ok` gives a probe model; too_few_cycles, low_snr and no_decay still report the
// (untrustworthy) estimates.
#include <cstddef>
#include <limits>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/spectrum.hpp"

namespace scanbound {

struct IdentifyOptions {
  double release_time_s = std::numeric_limits<double>::quiet_NaN();  // start of the decay [s]; NaN = detect
  double end_time_s = std::numeric_limits<double>::quiet_NaN();      // end of the fit [s]; NaN = detect
  double min_cycles = 5;             // fewer cycles in the fit: too_few_cycles [1]
  double min_snr_db = 20;            // lower SNR: low_snr [dB]
  double max_damping_ratio = 0.3;    // higher xi: overdamped [1]
};

// What was found in the recording.
struct DecaySegment {
  double release_time_s = std::numeric_limits<double>::quiet_NaN();  // release: the model's stationary point at the decay's start [s]
  double start_time_s = 0;        // first sample of the fit [s]
  double end_time_s = 0;          // last sample of the fit [s]
  std::size_t start_index = 0;    // first sample of the fit
  std::size_t end_index = 0;      // one past the last sample of the fit
  bool release_in_record = false; // a contact segment before the release was found (or the given release is after the start)
  bool ends_in_noise = false;     // the decay sank into the noise before the record's end
  std::size_t clipped_samples = 0;  // samples left out of the fit as clipped (at the record's extreme)
  std::size_t outlier_samples = 0;  // samples of the record outside its central range [q_0.5%, q_99.5%]
                                    // by more than 3x its width: replaced for the spectra, left out of the fit
  std::string description;        // one sentence: what was found
};

struct IdentifyResult {
  Status status = Status::no_oscillation;
  std::string message;            // what was found, and what to do if status is not ok
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double natural_frequency_hz = nan;              // f_n [Hz]
  double natural_frequency_uncertainty_hz = nan;  // standard uncertainty u(f_n) [Hz]
  double damping_ratio = nan;                     // xi [1]
  double damping_ratio_uncertainty = nan;         // u(xi) [1]
  double damped_frequency_hz = nan;               // f_d = w_d / 2 pi [Hz]
  double damped_frequency_uncertainty_hz = nan;   // u(f_d) [Hz]
  double decay_rate_1_s = nan;                    // xi w_n [1/s]
  double decay_rate_uncertainty_1_s = nan;        // [1/s]
  double quality_factor = nan;                    // Q = 1 / (2 xi) [1]
  double quality_factor_uncertainty = nan;        // [1]
  double amplitude_m = nan;                       // B at the fit's start [m]
  double phase_rad = nan;                         // phi [rad]
  double offset_m = nan;                          // z_0 at the fit's start [m]
  double drift_m_s = nan;                         // z_1 [m/s]
  double residual_rms_m = nan;                    // RMS of the fit's residuals [m]
  double snr_db = nan;                            // 20 log10(B / residual RMS) [dB]
  double cycles_used = 0;                         // f_d (t_end - t_start) [1]
  std::size_t samples_used = 0;                   // samples in the fit
  double fft_frequency_hz = nan;                  // step 2: interpolated FFT peak of the decay [Hz]
  double envelope_decay_rate_1_s = nan;           // step 2: log-envelope fit, xi w_n [1/s]
  double envelope_damping_ratio = nan;            // step 2: from the two above [1]
  double detection_statistic = nan;               // (SSR without - SSR with the oscillation) / s^2 [1]
  int iterations = 0;                             // Levenberg-Marquardt iterations (all stages)
  double sample_rate_hz = nan;                    // [Hz]
  double start_time_s = 0;                        // t_s, the model's time origin [s]
  DecaySegment segment;

  bool has_estimate() const;                      // f_n and xi are finite
  // The fitted model z(t) [m] at time t [s] (NaN without an estimate).
  double model(double t_s) const;
};

// Identifies the free decay in a uniformly sampled recording (UniformSignal values in m).
// InputError for a recording that cannot be analysed (see make_uniform_signal); an analysis that runs
// but cannot give a model returns a status.
IdentifyResult identify_free_decay(const UniformSignal& recording, const IdentifyOptions& opt = {});

// The identified probe (modal, static gain 1) with its uncertainty, ready for save_probe_file.
// Throws InputError when the result has no trustworthy model (status not ok).
Probe identified_probe(const IdentifyResult& r, const std::string& name = "identified");

}  // namespace scanbound

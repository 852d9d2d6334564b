// identify_free_decay: the pipeline of the steps in src/identify/ (steps.hpp), the candidates it is
// run from, and the result's own functions.
#include <fmt/format.h>

#include <cmath>

#include "identify/steps.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

using namespace detail::identify;

namespace {

void check_options(const IdentifyOptions& opt) {
  if (opt.release_time_s && !std::isfinite(*opt.release_time_s))
    throw InputError("IdentifyOptions.release_time_s", format_value(*opt.release_time_s),
                     "must be a finite time (leave it empty to detect the release)");
  if (opt.end_time_s && !std::isfinite(*opt.end_time_s))
    throw InputError("IdentifyOptions.end_time_s", format_value(*opt.end_time_s),
                     "must be a finite time (leave it empty to end where the decay sinks into the noise)");
  if (!(opt.min_cycles > 0) || !std::isfinite(opt.min_cycles))
    throw InputError("IdentifyOptions.min_cycles", format_value(opt.min_cycles), "must be a finite number of cycles > 0");
  if (!std::isfinite(opt.min_snr_db))
    throw InputError("IdentifyOptions.min_snr_db", format_value(opt.min_snr_db), "must be a finite level in dB");
  if (!(opt.max_damping_ratio > 0 && opt.max_damping_ratio < 1))
    throw InputError("IdentifyOptions.max_damping_ratio", format_value(opt.max_damping_ratio),
                     "must be a damping ratio in (0, 1)");
}

// Steps 3-5 from the starting frequency f1 [Hz].
IdentifyResult analyse(const Recording& r, const IdentifyOptions& opt, double f1) {
  if (!(f1 > 0) || !std::isfinite(f1))
    return result_without_estimate(IdentifyStatus::no_oscillation,
                                   "no oscillation found in the recording: check that it holds a free decay after a "
                                   "release and that the sampling rate is at least 5x the natural frequency",
                                   DecaySegment{}, r.fs, 0);
  // 3. Segment location.
  const SegmentGuess guess = locate_segment(r, opt, f1);
  // 4. Fit and refinement.
  const StartValues start = starting_values(r, guess, f1);
  const Refinement fit = fit_and_refine(r, opt, guess, start);
  // 5. Statistics and classification.
  const DecaySegment seg = decay_segment(r, opt, fit);
  if (saturated(r, seg, f1)) return saturated_result(r, seg, fit.iterations);
  IdentifyResult res;
  res.sample_rate_hz = r.fs;
  res.fft_frequency_hz = start.fft_frequency_hz;
  res.envelope_decay_rate_1_s = start.envelope_decay_rate_1_s;
  res.envelope_damping_ratio = start.envelope_damping_ratio;
  res.iterations = fit.iterations;
  res.segment = seg;
  res.start_time_s = seg.start_time_s;
  if (!fit.fit.ok) {
    res.status = IdentifyStatus::no_oscillation;
    res.message = "no free oscillation could be fitted: check that the recording holds a release followed by a "
                  "free decay, and that the sampling rate is at least 5x the natural frequency";
    return res;
  }
  decay_statistics(r, fit.fit.p, fit.i_s, fit.i_end, res);
  res.segment.description = describe_segment(r, opt, fit, res);
  return classify(r, opt, fit, std::move(res));
}

// The candidates, each analysed from its starting frequency until one finds an oscillation.
// A heavily damped, noisy decay in a long record can hide from the first estimate; if nothing
// stands out, the others are tried (raw spectrogram maximum, spectrum of the most agitated frame)
// and the outcome with the larger detection statistic is kept.
IdentifyResult analyse_candidates(const Recording& r, const IdentifyOptions& opt, const StartingFrequencies& f) {
  IdentifyResult best = analyse(r, opt, f.scored);
  std::vector<double> tried = {f.scored};
  // The score's floor (a bin's median over frames) is no floor when the decay fills half the frames
  // or more: a heavily damped decay in a short record (xi = 0.2 sampled at 5x f_n: ~180 samples,
  // 4 frames). The score is then a ratio of frames, alike in every bin, and its maximum may lie far
  // below the decay's frequency; from there the fit can still converge, but on a wrong segment
  // (a release found cycles late, or the contact segment fitted as an overdamped return). So when
  // the raw maximum disagrees, it is analysed too, and the outcome that explains more of the
  // recording (the larger detection statistic) is kept.
  if (best.status != IdentifyStatus::no_oscillation && std::isfinite(f.raw) && std::abs(f.raw / f.scored - 1) >= 0.02) {
    tried.push_back(f.raw);
    IdentifyResult other = analyse(r, opt, f.raw);
    if (other.status != IdentifyStatus::no_oscillation && other.detection_statistic > best.detection_statistic)
      best = std::move(other);
  }
  // Last: a start well below every oscillation in the record; an overdamped return is fitted from
  // there with a small w_d and a large xi (and pure noise still shows nothing).
  const double f_low = 3 / (static_cast<double>(r.n) * r.dt);
  for (double alt : {f.raw, f.agitated, f_low}) {
    if (best.status != IdentifyStatus::no_oscillation || !std::isfinite(alt)) break;
    bool seen = false;
    for (double t : tried) seen = seen || std::abs(alt / t - 1) < 0.02;
    if (seen) continue;
    tried.push_back(alt);
    IdentifyResult other = analyse(r, opt, alt);
    const double a = std::isfinite(best.detection_statistic) ? best.detection_statistic : -1;
    const double b = std::isfinite(other.detection_statistic) ? other.detection_statistic : -1;
    if (other.status != IdentifyStatus::no_oscillation || b > a) best = std::move(other);
  }
  return best;
}

}  // namespace

const char* to_string(IdentifyStatus s) {
  switch (s) {
    case IdentifyStatus::ok: return "ok";
    case IdentifyStatus::too_few_cycles: return "too_few_cycles";
    case IdentifyStatus::low_snr: return "low_snr";
    case IdentifyStatus::no_oscillation: return "no_oscillation";
    case IdentifyStatus::overdamped: return "overdamped";
    case IdentifyStatus::no_decay: return "no_decay";
    case IdentifyStatus::saturated: return "saturated";
  }
  return "unknown";
}

bool IdentifyResult::has_estimate() const { return std::isfinite(natural_frequency_hz) && std::isfinite(damping_ratio); }

double IdentifyResult::model(double t) const {
  if (!has_estimate()) return kNaN;
  const double tau = t - start_time_s;
  return amplitude_m * std::exp(-decay_rate_1_s * tau) * std::cos(2 * kPi * damped_frequency_hz * tau + phase_rad) +
         offset_m + drift_m_s * tau;
}

IdentifyResult identify_free_decay(const UniformSignal& recording, const IdentifyOptions& opt) {
  check_options(opt);
  // 1. The recording.
  const Recording r = prepare_recording(recording);
  // 2. Starting frequencies; steps 3-5 from each.
  IdentifyResult out = analyse_candidates(r, opt, starting_frequencies(r));
  require_finite(FiniteCheck("IdentifyResult",
                             [&] {
                               return fmt::format("the recording of {} samples at dt = {:g} s", recording.values.size(),
                                                  recording.time_step_s);
                             }),
                 out);
  return out;
}

void require_finite(const FiniteCheck& check, const IdentifyResult& r) {
  if (r.status != IdentifyStatus::ok) return;
  check("natural_frequency_hz", r.natural_frequency_hz)("damping_ratio", r.damping_ratio)(
      "damped_frequency_hz", r.damped_frequency_hz)("decay_rate_1_s", r.decay_rate_1_s)(
      "quality_factor", r.quality_factor)("amplitude_m", r.amplitude_m)("offset_m", r.offset_m)("drift_m_s",
                                                                                                r.drift_m_s);
}

Probe identified_probe(const IdentifyResult& r, const std::string& name) {
  if (r.status != IdentifyStatus::ok || !r.has_estimate())
    throw InputError("IdentifyResult.status", to_string(r.status), "gives no probe model: " + r.message);
  Probe p = probe_from_modal(r.natural_frequency_hz, r.damping_ratio, 1.0, name);
  ProbeUncertainty u;
  u.natural_frequency_hz = r.natural_frequency_uncertainty_hz;
  u.damping_ratio = r.damping_ratio_uncertainty;
  u.method = "free-decay fit (scanbound identify): Levenberg-Marquardt, standard uncertainties from the covariance";
  p.uncertainty = u;
  p.note = fmt::format("identified from a free decay: {:.1f} cycles, SNR {:.1f} dB, residual RMS {}; static gain "
                       "unknown from a free decay (set to 1)",
                       r.cycles_used, r.snr_db, format_quantity(r.residual_rms_m, Quantity::length));
  return p;
}

}  // namespace scanbound

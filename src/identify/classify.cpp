// Step 5 of identify_free_decay: statistics and classification. The fitted window as a
// DecaySegment, the saturated exit, the covariance and the estimates with their uncertainties,
// the description of what was found, and the status with what to do next.
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "identify/steps.hpp"
#include "scanbound/units.hpp"

namespace scanbound::detail::identify {

namespace {

std::string fmt_hz(double f) { return fmt::format("{:.6g} Hz", f); }

// SSR of offset + drift alone (c0 + c1 tau, linear least squares) over [i_s, i_end): the null model
// of the oscillation's detection statistic.
double offset_drift_ssr(const Data& d, std::size_t i_s, std::size_t i_end, double T) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  double yy = 0;
  for (std::size_t i = i_s; i < i_end; ++i) {
    if (d.w[i] == 0) continue;
    const double tau = static_cast<double>(i - i_s) * d.dt / T;
    const Eigen::Vector2d j(1.0, tau);
    A += j * j.transpose();
    r += j * d.y[i];
    yy += d.y[i] * d.y[i];
  }
  const Eigen::Vector2d c = A.ldlt().solve(r);
  return std::max(0.0, yy - c.dot(r));
}

// " The sampling rate is only ...x f_n: ..." when f_s < 5 f_n, else empty.
std::string sampling_note(const Recording& r, double natural_frequency_hz) {
  const double oversampling = r.fs / natural_frequency_hz;
  if (!(oversampling < 5)) return {};
  return fmt::format(" The sampling rate is only {:.3g}x f_n: record at >= 5x f_n ({} or more).", oversampling,
                     fmt_hz(5 * natural_frequency_hz));
}

// How the release is stated: as given (the record before it is left out, whatever it holds, never
// "already under way at the start", which reads as if the record began mid-decay), clipped, after a
// contact segment, or under way at the record's start.
std::string describe_release(const Recording& r, const IdentifyOptions& opt, const Refinement& fit,
                             const DecaySegment& seg) {
  if (opt.release_time_s) {
    const double given = *opt.release_time_s;
    const double record_start = r.time_of(0.0);
    return given > record_start + 0.5 * r.dt
               ? fmt::format("release given at {}: the {} of record before it are left out (contact)",
                             format_quantity(given, Quantity::time), format_quantity(given - record_start, Quantity::time))
               : fmt::format("release given at {}, the start of the record", format_quantity(given, Quantity::time));
  }
  if (!fit.release_in_record) return "the decay is already under way at the start of the record";
  if (fit.release_clipped)
    return fmt::format("the release is clipped: it lies at or before {} (the end of a clipped run)",
                       format_quantity(seg.release_time_s, Quantity::time));
  return fmt::format("release at {} after a contact segment", format_quantity(seg.release_time_s, Quantity::time));
}

}  // namespace

IdentifyResult result_without_estimate(IdentifyStatus status, std::string message, const DecaySegment& segment,
                                       double sample_rate_hz, int iterations, double fft_frequency_hz,
                                       double detection_statistic) {
  IdentifyResult out;
  out.status = status;
  out.message = std::move(message);
  out.segment = segment;
  out.sample_rate_hz = sample_rate_hz;
  out.iterations = iterations;
  out.fft_frequency_hz = fft_frequency_hz;
  out.detection_statistic = detection_statistic;
  return out;
}

DecaySegment decay_segment(const Recording& r, const IdentifyOptions& opt, const Refinement& fit) {
  DecaySegment seg;
  const std::size_t i_s = fit.i_s, i_end = fit.i_end;
  seg.start_index = i_s;
  seg.end_index = i_end;
  seg.start_time_s = r.time_of(static_cast<double>(i_s));
  seg.end_time_s = r.time_of(static_cast<double>(i_end - 1));
  seg.release_in_record =
      fit.release_in_record || (opt.release_time_s && *opt.release_time_s > r.time_of(0.0) + 0.5 * r.dt);
  seg.ends_in_noise = fit.ends_in_noise;
  seg.release_time_s = std::isfinite(fit.release_time_s) ? fit.release_time_s : seg.start_time_s;
  for (std::size_t i = i_s; i < i_end; ++i) seg.clipped_samples += r.d.w[i] == 0;
  for (std::size_t i : r.outliers) seg.clipped_samples -= (i >= i_s && i < i_end && r.d.w[i] == 0) ? 1 : 0;
  seg.outlier_samples = r.outliers.size();
  return seg;
}

// Saturation: when more than half of the decay window sits at the record's extreme values, or too
// few samples are left to carry the six-parameter model (30, and 4 per cycle of f1), the "fit" would
// only return its starting values (a decay clipped throughout, a square wave).
bool saturated(const Recording& r, const DecaySegment& seg, double f1) {
  const std::size_t window = seg.end_index - seg.start_index, unclipped = window - std::min(window, seg.clipped_samples);
  const double cycles = std::isfinite(f1) ? f1 * static_cast<double>(window) * r.dt : 0.0;
  return seg.clipped_samples > 0 &&
         (2 * seg.clipped_samples > window || static_cast<double>(unclipped) < std::max(30.0, 4 * cycles));
}

IdentifyResult saturated_result(const Recording& r, const DecaySegment& seg, int iterations) {
  const std::size_t window = seg.end_index - seg.start_index, unclipped = window - std::min(window, seg.clipped_samples);
  return result_without_estimate(
      IdentifyStatus::saturated,
      fmt::format("the recording is saturated: {} of the {} samples from {} to {} sit in runs at the record's extreme "
                  "values ({} and {}: the sensor's range was exceeded), leaving {} usable samples, too few to fit the "
                  "decay. Release from a smaller deflection or widen the sensor's range.",
                  seg.clipped_samples, window, format_quantity(seg.start_time_s, Quantity::time),
                  format_quantity(seg.end_time_s, Quantity::time), format_quantity(r.clip_lo, Quantity::length),
                  format_quantity(r.clip_hi, Quantity::length), unclipped),
      seg, r.fs, iterations);
}

void decay_statistics(const Recording& r, const Params& p, std::size_t i_s, std::size_t i_end, IdentifyResult& res) {
  const double dt = r.dt, S = r.S;
  // Covariance of x = [a, b, s, w, c0, c1]: C = s^2 (J^T J)^{-1}, s^2 = SSR / (m - 6); s = sigma T and
  // w = omega T.
  const double T = static_cast<double>(i_end - i_s) * dt;
  const Normal nm = accumulate(r.d, i_s, i_end, T, to_x(p, T));
  const double s2 = nm.ff / std::max(1.0, nm.m - 6);
  const Mat6 C = covariance(nm.N, s2, Mat6::Constant(kNaN));
  // Detection statistic: (SSR without - SSR with the oscillation) / s^2.
  res.detection_statistic = s2 > 0 ? (offset_drift_ssr(r.d, i_s, i_end, T) - nm.ff) / s2 : INFINITY;

  const double sigma = p.sigma, omega = p.omega;
  const double wn = std::hypot(sigma, omega);
  const double xi = sigma / wn;
  // Propagation: w_n = sqrt(sigma^2 + omega^2), xi = sigma / w_n;
  //   d w_n = (sigma d sigma + omega d omega) / w_n,  d xi = (omega^2 d sigma - sigma omega d omega) / w_n^3.
  Eigen::Matrix2d Cso;
  Cso << C(2, 2), C(2, 3), C(3, 2), C(3, 3);
  Cso /= T * T;
  Eigen::Matrix2d G;
  G << sigma / wn, omega / wn, omega * omega / (wn * wn * wn), -sigma * omega / (wn * wn * wn);
  const Eigen::Matrix2d Cwx = G * Cso * G.transpose();
  const double B = S * std::hypot(p.a, p.b);

  res.natural_frequency_hz = wn / (2 * kPi);
  res.natural_frequency_uncertainty_hz = std::sqrt(std::max(0.0, Cwx(0, 0))) / (2 * kPi);
  res.damping_ratio = xi;
  res.damping_ratio_uncertainty = std::sqrt(std::max(0.0, Cwx(1, 1)));
  res.damped_frequency_hz = omega / (2 * kPi);
  res.damped_frequency_uncertainty_hz = std::sqrt(std::max(0.0, Cso(1, 1))) / (2 * kPi);
  res.decay_rate_1_s = sigma;
  res.decay_rate_uncertainty_1_s = std::sqrt(std::max(0.0, Cso(0, 0)));
  // Numerical floor: the fit resolves parameters to ~1e-13 relative (LM tolerances, rounding), so
  // a noise-free recording gets uncertainties of 1e-12 relative rather than ~1e-16.
  auto floor_u = [](double u, double v) { return std::hypot(u, 1e-12 * std::abs(v)); };
  res.natural_frequency_uncertainty_hz = floor_u(res.natural_frequency_uncertainty_hz, res.natural_frequency_hz);
  res.damping_ratio_uncertainty = floor_u(res.damping_ratio_uncertainty, xi);
  res.damped_frequency_uncertainty_hz = floor_u(res.damped_frequency_uncertainty_hz, res.damped_frequency_hz);
  res.decay_rate_uncertainty_1_s = floor_u(res.decay_rate_uncertainty_1_s, sigma);
  // Q = 1 / (2 xi), u(Q) = u(xi) / (2 xi^2).
  res.quality_factor = 1 / (2 * xi);
  res.quality_factor_uncertainty = res.damping_ratio_uncertainty / (2 * xi * xi);
  res.amplitude_m = B;
  res.phase_rad = std::atan2(-p.b, p.a);
  res.offset_m = r.zref + S * p.c0;
  res.drift_m_s = S * p.c1;
  res.residual_rms_m = S * std::sqrt(nm.ff / std::max(1.0, nm.m));
  res.snr_db = res.residual_rms_m > 0 ? 20 * std::log10(B / res.residual_rms_m) : INFINITY;
  res.samples_used = static_cast<std::size_t>(nm.m);
  res.cycles_used = res.damped_frequency_hz * static_cast<double>(i_end - i_s) * dt;
}

std::string describe_segment(const Recording& r, const IdentifyOptions& opt, const Refinement& fit,
                             const IdentifyResult& res) {
  const DecaySegment& seg = res.segment;
  std::string text = fmt::format(
      "{}; free decay fitted from {} to {} ({} samples, {:.1f} cycles){}{}", describe_release(r, opt, fit, seg),
      format_quantity(seg.start_time_s, Quantity::time), format_quantity(seg.end_time_s, Quantity::time),
      res.samples_used, res.cycles_used, fit.ends_in_noise ? ", where it sinks into the noise" : ", up to the end of the record",
      seg.clipped_samples ? fmt::format("; {} clipped samples left out", seg.clipped_samples) : std::string());
  if (!r.outliers.empty())
    text += fmt::format(
        "; {} outlier sample{} left out (outside the record's range by more than 3x its width), the first at {} "
        "(sample {}, {})",
        r.outliers.size(), r.outliers.size() == 1 ? "" : "s",
        format_quantity(r.time_of(static_cast<double>(r.outliers[0])), Quantity::time), r.outliers[0] + 1,
        format_quantity(r.first_outlier_m, Quantity::length));
  return text;
}

IdentifyResult classify(const Recording& r, const IdentifyOptions& opt, const Refinement& fit, IdentifyResult res) {
  const double xi = res.damping_ratio, omega = fit.fit.p.omega;
  const std::string note = sampling_note(r, res.natural_frequency_hz);
  const bool finite = res.has_estimate() && std::isfinite(res.natural_frequency_uncertainty_hz) &&
                      std::isfinite(res.damping_ratio_uncertainty);
  // An oscillation at or beyond the Nyquist frequency is an alias (at omega dt = 2 pi the model's
  // samples are a pure exponential): no valid fit from this start.
  const bool aliased = omega * r.dt > 0.9 * kPi;
  if (aliased) res.detection_statistic = -1;
  if (!finite || !(omega > 0) || aliased || res.detection_statistic < 50)
    return result_without_estimate(
        IdentifyStatus::no_oscillation,
        fmt::format("no free oscillation stands out of the noise (detection statistic {:.3g} < 50): check that the "
                    "recording holds a release followed by a free decay, that the column is the probe's output, and "
                    "that the sampling rate is at least 5x the natural frequency.{}",
                    res.detection_statistic, note),
        res.segment, res.sample_rate_hz, res.iterations, res.fft_frequency_hz, res.detection_statistic);
  if (xi > opt.max_damping_ratio) {
    res.status = IdentifyStatus::overdamped;
    res.message = fmt::format(
        "damping ratio {:.3g} > {:.3g}: the free decay shows too little oscillation to identify the probe reliably. "
        "Identify it from a frequency response (sine sweep) or a step response instead, and enter the model with "
        "modal values (f_n, xi) in a probe file.",
        xi, opt.max_damping_ratio);
  } else if (!(xi > 2 * res.damping_ratio_uncertainty)) {
    // A probe model needs xi > 0 (docs/design.md section 1); an estimate within two standard
    // uncertainties of zero (or below it) does not tell a free decay from a sustained oscillation.
    res.status = IdentifyStatus::no_decay;
    res.message = fmt::format(
        "the oscillation at {} does not decay measurably over the fitted {} (xi = {:.3g} ± {:.2g}, standard uncertainty, not above "
        "twice its uncertainty): a free decay must fall visibly within the record. Check that the probe was "
        "released, not driven, and record longer after the release.",
        fmt_hz(res.natural_frequency_hz), format_quantity(res.segment.end_time_s - res.segment.start_time_s, Quantity::time),
        xi, res.damping_ratio_uncertainty);
  } else if (res.snr_db < opt.min_snr_db) {
    res.status = IdentifyStatus::low_snr;
    res.message = fmt::format(
        "signal-to-noise ratio {:.3g} dB < {:.3g} dB: the estimates are not trustworthy. Release from a larger "
        "deflection, shield or filter the sensor, or average several releases.{}",
        res.snr_db, opt.min_snr_db, note);
  } else if (res.cycles_used < opt.min_cycles) {
    res.status = IdentifyStatus::too_few_cycles;
    res.message = fmt::format(
        "only {:.2g} cycles of free decay are usable (< {:.3g}): record longer after the release{}.{}",
        res.cycles_used, opt.min_cycles,
        fit.ends_in_noise ? ", or reduce the noise so that more of the decay stands out of it" : "", note);
  } else {
    res.status = IdentifyStatus::ok;
    res.message = fmt::format("identified f_n = {} ± {:.2g} Hz, xi = {:.5g} ± {:.2g} (standard uncertainties, k = 1) from {:.1f} cycles at {:.1f} dB SNR.{}",
                              fmt_hz(res.natural_frequency_hz), res.natural_frequency_uncertainty_hz, xi,
                              res.damping_ratio_uncertainty, res.cycles_used, res.snr_db, note);
  }
  return res;
}

}  // namespace scanbound::detail::identify

#include "scanbound/spectrum.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <numeric>

#include "detail/fft.hpp"
#include "detail/huge_pages.hpp"
#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {

constexpr double kPi = std::numbers::pi;

// Cosine-sum coefficients a_m of w_j = sum_m (-1)^m a_m cos(2 pi m j / n).
std::span<const double> window_coefficients(Window w) {
  static constexpr double rect[] = {1.0};
  static constexpr double hann[] = {0.5, 0.5};
  static constexpr double flat[] = {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368};
  switch (w) {
    case Window::rectangular: return rect;
    case Window::hann: return hann;
    case Window::flat_top: return flat;
  }
  return rect;
}

// Fills out[j] = (x[j] - mean) * w_j for j < n. cos(2 pi m j / n) comes from a rotation recurrence
// (re-synchronised every 1024 samples, error ~1e-13) and Chebyshev's cos(m t) = 2 cos t cos((m-1)t)
// - cos((m-2)t): no trigonometric call per sample, so windowing costs a fraction of the FFT.
void apply_window(Window w, const double* x, std::size_t n, double mean, double* out) {
  const auto a = window_coefficients(w);
  if (a.size() == 1) {
    for (std::size_t j = 0; j < n; ++j) out[j] = x[j] - mean;
    return;
  }
  const double theta = 2 * kPi / static_cast<double>(n);
  const std::complex<double> rot(std::cos(theta), std::sin(theta));
  std::complex<double> z(1, 0);
  for (std::size_t j = 0; j < n; ++j) {
    if ((j & 1023) == 0) z = std::polar(1.0, theta * static_cast<double>(j));
    const double c = z.real();
    double wj = a[0];
    double t_prev = 1, t_cur = c, sign = -1;  // T_{m-1}(c), T_m(c)
    for (std::size_t m = 1; m < a.size(); ++m) {
      if (m > 1) {
        const double t_next = 2 * c * t_cur - t_prev;
        t_prev = t_cur;
        t_cur = t_next;
      }
      wj += sign * a[m] * t_cur;
      sign = -sign;
    }
    out[j] = (x[j] - mean) * wj;
    z *= rot;
  }
}

void check_series(std::span<const double> x, double dt, std::size_t min_n, const char* what) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError("time-step", format_value(dt), "must be a finite time > 0");
  if (x.size() < min_n)
    throw InputError(what, std::to_string(x.size()) + " samples", fmt::format("needs at least {} samples", min_n));
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw InputError(what, format_value(x[i]), fmt::format("sample {} is not finite", i));
}

// Per-thread transform buffers, reused across calls: a fresh 1e7-sample buffer costs more in page
// faults than the FFT itself (the memory is kept, like FFTW's plans, for the thread's lifetime).
struct Scratch {
  detail::RealBuffer in;
  detail::ComplexBuffer out;
};
Scratch& scratch(std::size_t n_in, std::size_t n_out) {
  thread_local Scratch s;
  if (s.in.size() < n_in) {
    s.in = detail::RealBuffer(n_in);
    detail::advise_huge_pages(s.in.data(), n_in * sizeof(double));
  }
  if (s.out.size() < n_out) {
    s.out = detail::ComplexBuffer(n_out);
    detail::advise_huge_pages(s.out.data(), n_out * sizeof(std::complex<double>));
  }
  return s;
}

// What a spectrum was made of, for a NonFiniteResult's message (finite.hpp).
std::string spectrum_inputs(const char* what, std::span<const double> x, double dt) {
  double largest = 0;
  for (double v : x) largest = std::max(largest, std::abs(v));
  return fmt::format("the {} of {} samples at dt = {:g} s whose largest |value| is {:g}", what, x.size(), dt, largest);
}

double mean_of(std::span<const double> x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

// Normalised Dirichlet kernel of length n: D(y) = (1/n) sum_j e^{2 pi i y j / n}
//   = e^{i pi y (n-1)/n} sin(pi y) / (n sin(pi y / n)),  D(0) = 1.
std::complex<double> dirichlet(double y, double n) {
  const double s = std::sin(kPi * y / n);
  const double mag = std::abs(s) < 1e-300 ? 1.0 : std::sin(kPi * y) / (n * s);
  return std::polar(mag, kPi * y * (n - 1) / n);
}

// |K(x)| / a_0 for a complex tone at x unpadded bins from the evaluation frequency, for the
// periodic cosine-sum window of length n (exact; the windowed DTFT of e^{2 pi i nu j/n} at bin k is
// n [a_0 D(nu-k) + sum_m (-1)^m a_m/2 (D(nu-k+m) + D(nu-k-m))], with x = k - nu).
double kernel_magnitude(Window w, double x, double n) {
  const auto a = window_coefficients(w);
  std::complex<double> k = a[0] * dirichlet(-x, n);
  double sign = -1;
  for (std::size_t m = 1; m < a.size(); ++m) {
    const double md = static_cast<double>(m);
    k += sign * a[m] / 2 * (dirichlet(-x + md, n) + dirichlet(-x - md, n));
    sign = -sign;
  }
  return std::abs(k) / a[0];
}

}  // namespace

Window parse_window(const std::string& name) {
  if (name == "rectangular" || name == "rect" || name == "boxcar" || name == "none") return Window::rectangular;
  if (name == "hann" || name == "hanning") return Window::hann;
  if (name == "flat-top" || name == "flattop" || name == "flat_top") return Window::flat_top;
  throw InputError("window", name, "is not a window: use rectangular, hann or flat-top");
}

const char* to_string(Window w) {
  switch (w) {
    case Window::rectangular: return "rectangular";
    case Window::hann: return "hann";
    case Window::flat_top: return "flat-top";
  }
  return "?";
}

std::vector<double> window_samples(Window w, std::size_t n) {
  std::vector<double> ones(n, 1.0), out(n);
  if (n) apply_window(w, ones.data(), n, 0.0, out.data());
  return out;
}

double coherent_gain(Window w) { return window_coefficients(w)[0]; }

double equivalent_noise_bandwidth_bins(Window w) {
  // For the periodic cosine-sum window: sum w^2 = n (a_0^2 + sum_{m>=1} a_m^2 / 2), sum w = n a_0.
  const auto a = window_coefficients(w);
  double s2 = a[0] * a[0];
  for (std::size_t m = 1; m < a.size(); ++m) s2 += a[m] * a[m] / 2;
  return s2 / (a[0] * a[0]);
}

// ---------------------------------------------------------------------------------------------
// Amplitude spectrum

AmplitudeSpectrum amplitude_spectrum(std::span<const double> x, double dt, const SpectrumOptions& opt) {
  check_series(x, dt, 2, "signal");
  if (!(opt.zero_padding >= 1) || !std::isfinite(opt.zero_padding))
    throw InputError("SpectrumOptions.zero_padding", format_value(opt.zero_padding), "must be a factor >= 1");
  const std::size_t n = x.size();
  const std::size_t N = std::max<std::size_t>(n, static_cast<std::size_t>(std::ceil(opt.zero_padding * static_cast<double>(n) - 1e-9)));
  Scratch& buf = scratch(N, N / 2 + 1);
  double* in = buf.in.data();
  const std::complex<double>* out = buf.out.data();
  apply_window(opt.window, x.data(), n, opt.remove_mean ? mean_of(x) : 0.0, in);
  std::fill(in + n, in + N, 0.0);
  detail::rfft(N, in, buf.out.data());

  AmplitudeSpectrum s;
  s.samples = n;
  s.fft_length = N;
  s.window = opt.window;
  s.sample_rate_hz = 1 / dt;
  s.bin_spacing_hz = 1 / (static_cast<double>(N) * dt);
  s.frequency_resolution_hz = 1 / (static_cast<double>(n) * dt);
  const std::size_t bins = N / 2 + 1;
  // (filled by push_back after reserve: resize would first zero 2 x 8 bytes per bin for nothing)
  s.frequency_hz.reserve(bins);
  s.amplitude.reserve(bins);
  detail::advise_huge_pages(s.frequency_hz.data(), bins * sizeof(double));
  detail::advise_huge_pages(s.amplitude.data(), bins * sizeof(double));
  // One-sided amplitude: a tone A cos(2 pi f t) gives |X_k| = A/2 sum(w) at its bin, so
  // A_k = 2 |X_k| / sum(w) with sum(w) = n a_0 (the coherent gain); DC and Nyquist are not doubled.
  const double scale = 2 / (static_cast<double>(n) * coherent_gain(opt.window));
  for (std::size_t k = 0; k < bins; ++k) {
    s.frequency_hz.push_back(static_cast<double>(k) * s.bin_spacing_hz);
    const double re = out[k].real(), im = out[k].imag();
    s.amplitude.push_back(std::sqrt(re * re + im * im) * scale);  // |X_k| without hypot's overflow care
  }
  s.amplitude[0] /= 2;
  if (N % 2 == 0 && bins > 1) s.amplitude[bins - 1] /= 2;

  // Dominant: the largest bin in the band (never bin 0), interpolated.
  std::size_t best = 0;
  double best_a = -1;
  for (std::size_t k = 1; k < bins; ++k) {
    const double f = s.frequency_hz[k];
    if (f < opt.min_frequency_hz || f > opt.max_frequency_hz) continue;
    if (s.amplitude[k] > best_a) { best_a = s.amplitude[k]; best = k; }
  }
  if (best > 0) s.dominant = interpolate_peak(s, best);
  require_finite(FiniteCheck("AmplitudeSpectrum", [&] { return spectrum_inputs("amplitude spectrum", x, dt); }), s);
  return s;
}

void require_finite(const FiniteCheck& check, const AmplitudeSpectrum& s) {
  check("sample_rate_hz", s.sample_rate_hz)("frequency_resolution_hz", s.frequency_resolution_hz)("bin_spacing_hz",
                                                                                                  s.bin_spacing_hz);
  check.series("amplitude", s.amplitude);
  if (s.dominant.bin > 0)
    check("dominant.frequency_hz", s.dominant.frequency_hz)("dominant.amplitude", s.dominant.amplitude);
}

void require_finite(const FiniteCheck& check, const PowerSpectralDensity& s) {
  check("bin_spacing_hz", s.bin_spacing_hz).series("psd", s.psd);
  double power = 0;  // Parseval, as the JSON's total_power_m2
  for (double v : s.psd) power += v * s.bin_spacing_hz;
  check("psd (total power, sum of P_k df)", power);
}

void require_finite(const FiniteCheck& check, const Spectrogram& s) {
  check("segment_duration_s", s.segment_duration_s)("hop_s", s.hop_s)("frequency_resolution_hz",
                                                                      s.frequency_resolution_hz);
  check.series("amplitude", s.amplitude);
}

SpectralPeak interpolate_peak(const AmplitudeSpectrum& s, std::size_t k) {
  SpectralPeak p;
  p.bin = k;
  p.frequency_hz = s.frequency_hz.at(k);
  p.amplitude = s.amplitude.at(k);
  const std::size_t bins = s.amplitude.size();
  if (k == 0 || k + 1 >= bins || !(s.amplitude[k] > 0)) return p;  // DC or Nyquist: no neighbours
  const double n = static_cast<double>(s.samples);
  const double h = n / static_cast<double>(s.fft_length);  // padded bin in unpadded bins
  // The bins k + j, |j| <= J (J covers one unpadded bin each side), against the kernel of a tone at
  // offset delta:  A_{k+j} = c |K(j h - delta)|.  For each delta the best c is linear, leaving
  //   r(delta) = sum A^2 - (sum A |K|)^2 / sum |K|^2,
  // minimised over |delta| <= 1.5 h (a flat-top kernel ripples, so the largest bin need not be the
  // nearest) by a grid and golden-section search. Zero for a lone tone at the true delta.
  const long J = std::max(1L, std::lround(1.0 / h));
  const long lo_j = -std::min<long>(J, static_cast<long>(k) - 0);
  const long hi_j = std::min<long>(J, static_cast<long>(bins - 1 - k));
  auto resid = [&](double delta) {
    double saa = 0, sak = 0, skk = 0;
    for (long j = lo_j; j <= hi_j; ++j) {
      const double a = s.amplitude[static_cast<std::size_t>(static_cast<long>(k) + j)];
      const double kk = kernel_magnitude(s.window, static_cast<double>(j) * h - delta, n);
      saa += a * a;
      sak += a * kk;
      skk += kk * kk;
    }
    return skk > 0 ? saa - sak * sak / skk : saa;
  };
  const double range = 1.5 * h;
  const int grid = 60;
  double best_d = 0, best_r = resid(0);
  for (int i = 0; i <= grid; ++i) {
    const double d = -range + 2 * range * i / grid;
    const double r = resid(d);
    if (r < best_r) { best_r = r; best_d = d; }
  }
  double a = std::max(-range, best_d - 2 * range / grid), b = std::min(range, best_d + 2 * range / grid);
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = resid(x1), f2 = resid(x2);
  for (int it = 0; it < 200 && b - a > 1e-13 * h; ++it) {
    if (f1 < f2) { b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = resid(x1); }
    else { a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = resid(x2); }
  }
  const double delta = (a + b) / 2;
  // The peak bin sits at x = -delta from the tone; its amplitude is A |K(-delta)|.
  const double kmag = kernel_magnitude(s.window, -delta, n);
  p.bin_offset = delta;
  p.frequency_hz = s.frequency_hz[k] + delta * s.frequency_resolution_hz;
  p.amplitude = kmag > 0 ? s.amplitude[k] / kmag : s.amplitude[k];
  return p;
}

std::vector<SpectralPeak> spectral_peaks(const AmplitudeSpectrum& s, std::size_t max_count, double threshold,
                                         double min_separation_bins) {
  const auto& a = s.amplitude;
  std::vector<std::size_t> cand;
  const double top = a.size() > 1 ? *std::max_element(a.begin() + 1, a.end()) : 0.0;
  for (std::size_t k = 1; k + 1 < a.size(); ++k)
    if (a[k] >= a[k - 1] && a[k] > a[k + 1] && a[k] >= threshold * top) cand.push_back(k);
  std::sort(cand.begin(), cand.end(), [&](std::size_t i, std::size_t j) { return a[i] > a[j]; });
  const double h = static_cast<double>(s.samples) / static_cast<double>(s.fft_length);
  std::vector<SpectralPeak> out;
  for (std::size_t k : cand) {
    if (out.size() >= max_count) break;
    bool close = false;
    for (const auto& p : out)
      close = close || std::abs(static_cast<double>(p.bin) - static_cast<double>(k)) * h < min_separation_bins;
    if (!close) out.push_back(interpolate_peak(s, k));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Welch PSD and STFT

namespace {

struct Segmentation {
  std::size_t length, hop, count;
};

Segmentation segmentation(std::size_t n, std::size_t length, double overlap, const std::string& options) {
  if (!(overlap >= 0 && overlap < 1))
    throw InputError(options + ".overlap", format_value(overlap), "must be a fraction in [0, 1)");
  if (length < 2) throw InputError(options + ".segment_length", std::to_string(length), "must be at least 2 samples");
  if (length > n)
    throw InputError(options + ".segment_length", fmt::format("{} samples", length),
                     fmt::format("is longer than the signal ({} samples): use a shorter segment", n));
  std::size_t hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(static_cast<double>(length) * (1 - overlap))));
  return {length, hop, (n - length) / hop + 1};
}

}  // namespace

PowerSpectralDensity welch_psd(std::span<const double> x, double dt, const WelchOptions& opt) {
  check_series(x, dt, 2, "signal");
  const std::size_t L = opt.segment_length.value_or(std::min<std::size_t>(x.size(), 256));
  const auto seg = segmentation(x.size(), L, opt.overlap, "WelchOptions");
  const std::vector<double> w = window_samples(opt.window, L);
  double sw2 = 0;
  for (double v : w) sw2 += v * v;
  detail::RealBuffer in(L);
  detail::ComplexBuffer out(L / 2 + 1);
  PowerSpectralDensity r;
  r.segment_length = L;
  r.segments = seg.count;
  const std::size_t bins = L / 2 + 1;
  r.psd.assign(bins, 0.0);
  r.frequency_hz.resize(bins);
  r.bin_spacing_hz = 1 / (static_cast<double>(L) * dt);
  for (std::size_t k = 0; k < bins; ++k) r.frequency_hz[k] = static_cast<double>(k) * r.bin_spacing_hz;
  for (std::size_t s = 0; s < seg.count; ++s) {
    const double* xs = x.data() + s * seg.hop;
    double m = 0;
    if (opt.remove_mean) m = mean_of(std::span<const double>(xs, L));
    for (std::size_t j = 0; j < L; ++j) in[j] = (xs[j] - m) * w[j];
    detail::rfft(L, in.data(), out.data());
    for (std::size_t k = 0; k < bins; ++k) r.psd[k] += std::norm(out[k]);
  }
  // Density: |X_k|^2 / (f_s sum w^2), doubled for 0 < k < L/2 (one-sided).
  const double fs = 1 / dt;
  for (std::size_t k = 0; k < bins; ++k) {
    const bool single = k == 0 || (L % 2 == 0 && k == bins - 1);
    r.psd[k] *= (single ? 1.0 : 2.0) / (fs * sw2 * static_cast<double>(seg.count));
  }
  require_finite(FiniteCheck("PowerSpectralDensity", [&] { return spectrum_inputs("Welch density", x, dt); }), r);
  return r;
}

Spectrogram spectrogram(std::span<const double> x, double dt, double t0, const StftOptions& opt) {
  check_series(x, dt, 2, "signal");
  if (!(opt.zero_padding >= 1) || !std::isfinite(opt.zero_padding))
    throw InputError("StftOptions.zero_padding", format_value(opt.zero_padding), "must be a factor >= 1");
  const std::size_t L = opt.segment_length;
  const auto seg = segmentation(x.size(), L, opt.overlap, "StftOptions");
  const std::size_t N = std::max<std::size_t>(L, static_cast<std::size_t>(std::ceil(opt.zero_padding * static_cast<double>(L) - 1e-9)));
  const std::vector<double> w = window_samples(opt.window, L);
  detail::RealBuffer in(N);
  detail::ComplexBuffer out(N / 2 + 1);
  std::fill(in.data(), in.data() + N, 0.0);
  Spectrogram r;
  r.frames = seg.count;
  r.bins = N / 2 + 1;
  r.segment_duration_s = static_cast<double>(L) * dt;
  r.hop_s = static_cast<double>(seg.hop) * dt;
  r.frequency_resolution_hz = 1 / r.segment_duration_s;
  r.frequency_hz.resize(r.bins);
  for (std::size_t k = 0; k < r.bins; ++k) r.frequency_hz[k] = static_cast<double>(k) / (static_cast<double>(N) * dt);
  r.time_s.resize(r.frames);
  r.amplitude.resize(r.frames * r.bins);
  const double scale = 2 / (static_cast<double>(L) * coherent_gain(opt.window));
  for (std::size_t f = 0; f < seg.count; ++f) {
    const double* xs = x.data() + f * seg.hop;
    double m = 0;
    if (opt.remove_mean) m = mean_of(std::span<const double>(xs, L));
    for (std::size_t j = 0; j < L; ++j) in[j] = (xs[j] - m) * w[j];
    detail::rfft(N, in.data(), out.data());
    r.time_s[f] = t0 + (static_cast<double>(f * seg.hop) + static_cast<double>(L) / 2) * dt;
    double* row = r.amplitude.data() + f * r.bins;
    for (std::size_t k = 0; k < r.bins; ++k) row[k] = std::abs(out[k]) * scale;
    row[0] /= 2;
    if (N % 2 == 0) row[r.bins - 1] /= 2;
  }
  require_finite(FiniteCheck("Spectrogram", [&] { return spectrum_inputs("spectrogram", x, dt); }), r);
  return r;
}

}  // namespace scanbound

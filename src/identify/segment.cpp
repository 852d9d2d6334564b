// Step 3 of identify_free_decay: where the decay lies, from the envelope of the band-passed
// analytic signal (or as the options give it): release, maximum and the end in the noise.
#include <algorithm>
#include <cmath>

#include "detail/fft.hpp"
#include "identify/steps.hpp"
#include "scanbound/units.hpp"

namespace scanbound::detail::identify {

namespace {

// Envelope |analytic signal| of y band-passed to [f/2, 2f] (raised-cosine edges down to f/3 and up
// to 3f): X_k = FFT(y - line), a = IFFT(2 H(f_k) X_k) over positive frequencies only. The line
// through the means of the first and last 2 % of the record removes the jump that offset and drift
// would leave where the FFT wraps the record around (a broadband step at both ends).
std::vector<double> band_envelope(const std::vector<double>& y, double dt, double f) {
  const std::size_t n = y.size();
  detail::ComplexBuffer buf(n);
  const std::size_t k = std::max<std::size_t>(1, n / 50);
  double m0 = 0, m1 = 0;
  for (std::size_t i = 0; i < k; ++i) {
    m0 += y[i];
    m1 += y[n - 1 - i];
  }
  m0 /= static_cast<double>(k);
  m1 /= static_cast<double>(k);
  const double c0 = static_cast<double>(k - 1) / 2, c1 = static_cast<double>(n - 1) - c0;
  const double slope = (m1 - m0) / (c1 - c0);
  for (std::size_t i = 0; i < n; ++i) buf[i] = y[i] - (m0 + slope * (static_cast<double>(i) - c0));
  detail::cfft(n, buf.data(), buf.data(), -1);
  const double df = 1 / (static_cast<double>(n) * dt);
  auto gain = [&](double fk) {
    if (fk <= f / 3 || fk >= 3 * f) return 0.0;
    if (fk < f / 2) return 0.5 - 0.5 * std::cos(kPi * (fk - f / 3) / (f / 2 - f / 3));
    if (fk > 2 * f) return 0.5 + 0.5 * std::cos(kPi * (fk - 2 * f) / f);
    return 1.0;
  };
  for (std::size_t k = 0; k < n; ++k) {
    double h = 0;
    if (k > 0 && 2 * k < n) h = 2 * gain(static_cast<double>(k) * df);
    else if (k > 0 && 2 * k == n) h = gain(static_cast<double>(k) * df);
    buf[k] *= h / static_cast<double>(n);
  }
  detail::cfft(n, buf.data(), buf.data(), +1);
  std::vector<double> env(n);
  for (std::size_t i = 0; i < n; ++i) env[i] = std::abs(buf[i]);
  return env;
}

}  // namespace

SegmentGuess locate_segment(const Recording& r, const IdentifyOptions& opt, double f1) {
  const std::size_t n = r.n;
  const auto& d = r.d;
  SegmentGuess g;
  g.env = band_envelope(d.y, r.dt, f1);
  const std::vector<double>& env = g.env;
  // The envelope's maximum (among usable samples); the release lies where it first reaches half of
  // it, the decay ends where it falls to 3x its 10th percentile (the noise floor).
  std::size_t i_max = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (d.w[i] > 0 && env[i] > env[i_max]) i_max = i;
  const double e_max = env[i_max];
  g.e_floor = percentile(env, 0.1);
  std::size_t i_r50 = i_max;
  while (i_r50 > 0 && env[i_r50 - 1] >= 0.5 * e_max) --i_r50;
  std::size_t i_end = i_max;
  while (i_end < n && env[i_end] >= std::max(3 * g.e_floor, 1e-12 * e_max)) ++i_end;
  g.cycle = r.fs / f1;  // samples per cycle
  g.cyc = static_cast<std::size_t>(std::ceil(g.cycle));
  const std::size_t cyc = g.cyc;
  // The fit starts a cycle after the half-maximum (past the release's transition), or at the
  // release given; it ends at the end given, else where the envelope sank into the noise.
  std::size_t i_s = std::min(i_r50 + cyc, n - 1);
  if (opt.release_time_s) {
    const double idx = std::ceil((*opt.release_time_s - r.t0) / r.dt - 1e-9);
    if (!(idx >= 0 && idx < static_cast<double>(n) - 16))
      throw InputError("IdentifyOptions.release_time_s", format_quantity(*opt.release_time_s, Quantity::time),
                       "is outside the recording (or leaves fewer than 16 samples)");
    i_s = static_cast<std::size_t>(idx);
  }
  if (opt.end_time_s) {
    const double idx = std::floor((*opt.end_time_s - r.t0) / r.dt + 1e-9) + 1;
    if (!(idx > static_cast<double>(i_s) + 16 && idx <= static_cast<double>(n) + 1))
      throw InputError("IdentifyOptions.end_time_s", format_quantity(*opt.end_time_s, Quantity::time),
                       "must lie inside the recording, at least 16 samples after the release");
    i_end = std::min(n, static_cast<std::size_t>(idx));
  }
  // At least 4 cycles and 16 samples (or 64 samples when that leaves too few).
  i_end = std::max(i_end, std::min(n, i_s + 4 * cyc + 16));
  if (i_end > n) i_end = n;
  if (i_end <= i_s + 16) i_end = std::min(n, i_s + 64);
  g.i_s = i_s;
  g.i_end = i_end;
  return g;
}

}  // namespace scanbound::detail::identify

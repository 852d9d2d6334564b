// Step 1 of identify_free_decay: the recording checked, its outliers replaced, scaled, and its
// clipped samples weighted 0.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "identify/steps.hpp"
#include "scanbound/units.hpp"

namespace scanbound::detail::identify {

namespace {

std::string recording_name(const UniformSignal& rec) { return rec.origin.empty() ? "recording" : rec.origin; }

void check_recording(const UniformSignal& rec) {
  const std::size_t n = rec.values.size();
  const double dt = rec.time_step_s;
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError("UniformSignal.time_step_s", format_value(dt),
                     fmt::format("of {} must be a finite time step > 0", recording_name(rec)));
  if (n < 64)
    throw InputError("UniformSignal.values", fmt::format("{} samples", n),
                     fmt::format("of {} are too short: at least 64 samples are needed (record longer or sample faster)",
                                 recording_name(rec)));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(rec.values[i]))
      throw InputError("UniformSignal.values", format_value(rec.values[i]),
                       fmt::format("of {}: sample {} is not finite", recording_name(rec), i + 1));
}

// Outliers: samples outside the record's central range [q_0.5%, q_99.5%] widened by three times
// its width W on either side. A free decay never leaves its own range by 3 W; a single absurd
// sample (a transmission error, -1e300) would otherwise set the scale and the spectrum. They are
// replaced (in z) by the line between their good neighbours for the spectral steps and left out of
// the fit (weight 0), and the result names them.
std::vector<std::size_t> replace_outliers(const std::vector<double>& values, std::vector<double>& z) {
  const std::size_t n = z.size();
  std::vector<std::size_t> outliers;
  const double q_lo = percentile(z, 0.005), q_hi = percentile(z, 0.995), W = q_hi - q_lo;
  for (std::size_t i = 0; i < n; ++i)
    if (z[i] < q_lo - 3 * W || z[i] > q_hi + 3 * W) outliers.push_back(i);
  std::vector<bool> bad(n, false);
  for (std::size_t i : outliers) bad[i] = true;
  for (std::size_t i : outliers) {
    std::size_t a = i, b = i;
    while (a > 0 && bad[a]) --a;
    while (b + 1 < n && bad[b]) ++b;
    const double za = bad[a] ? z[b] : values[a], zb = bad[b] ? za : values[b];
    z[i] = a == b ? za : za + (zb - za) * static_cast<double>(i - a) / static_cast<double>(b - a);
  }
  return outliers;
}

}  // namespace

Recording prepare_recording(const UniformSignal& rec) {
  check_recording(rec);
  Recording r;
  r.n = rec.values.size();
  r.dt = rec.time_step_s;
  r.fs = 1 / r.dt;
  r.t0 = rec.start_time_s;
  std::vector<double> z = rec.values;
  r.outliers = replace_outliers(rec.values, z);
  if (!r.outliers.empty()) r.first_outlier_m = rec.values[r.outliers[0]];

  // Scaled data: y = (z - median) / max|z - median|.
  Data& d = r.d;
  d.dt = r.dt;
  r.zref = percentile(z, 0.5);
  double S = 0;
  for (double v : z) S = std::max(S, std::abs(v - r.zref));
  if (!(S > 0))
    throw InputError("UniformSignal.values", format_value(r.zref),
                     fmt::format("of {} are a flat signal (all samples equal): nothing to analyse", recording_name(rec)));
  r.S = S;
  d.y.resize(r.n);
  for (std::size_t i = 0; i < r.n; ++i) d.y[i] = (z[i] - r.zref) / S;

  // Clipping: runs of >= 2 equal samples at the record's maximum or minimum (a saturated sensor).
  d.w.assign(r.n, 1.0);
  const auto [lo, hi] = std::minmax_element(d.y.begin(), d.y.end());
  const double vlo = *lo, vhi = *hi;
  for (std::size_t i = 0; i + 1 < r.n; ++i) {
    for (double lim : {vlo, vhi})
      if (d.y[i] == lim && d.y[i + 1] == lim) d.w[i] = d.w[i + 1] = 0;
  }
  for (std::size_t i : r.outliers) d.w[i] = 0;
  r.clip_lo = r.zref + S * vlo;
  r.clip_hi = r.zref + S * vhi;
  return r;
}

}  // namespace scanbound::detail::identify

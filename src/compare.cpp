// Comparing scans: statistics of a difference, alignment by cross-correlation, line removal, the
// relative deviation between velocities and its prediction. The math is in docs/compare.md.
#include "scanbound/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>

#include "detail/fft.hpp"
#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {

constexpr std::size_t min_profile_samples = 8;

void require_finite_series(std::span<const double> d, const std::string& parameter) {
  if (d.empty()) throw InputError(parameter, "(empty)", "must hold at least one value");
  for (std::size_t i = 0; i < d.size(); ++i)
    if (!std::isfinite(d[i]))
      throw InputError(parameter, format_value(d[i]), fmt::format("value at row {} is not finite (NaN or inf)", i + 1));
}

// Percentile of already sorted values: s at rank q (n - 1), linear between neighbours.
double sorted_percentile(const std::vector<double>& s, double q) {
  const double rank = q * static_cast<double>(s.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  const double f = rank - static_cast<double>(lo);
  return s[lo] + f * (s[hi] - s[lo]);
}

}  // namespace

double percentile(std::span<const double> values, double q) {
  require_finite_series(values, "values");
  if (!(q >= 0 && q <= 1)) throw InputError("q", format_value(q), "must be a fraction in [0, 1]");
  std::vector<double> s(values.begin(), values.end());
  std::sort(s.begin(), s.end());
  return sorted_percentile(s, q);
}

Histogram difference_histogram(std::span<const double> d, std::optional<double> bin_width_m) {
  require_finite_series(d, "difference");
  if (bin_width_m && !(std::isfinite(*bin_width_m) && *bin_width_m > 0))
    throw InputError("CompareOptions.bin_width_m", format_quantity(*bin_width_m, Quantity::length),
                     "must be a finite length > 0");
  const auto [lo_it, hi_it] = std::minmax_element(d.begin(), d.end());
  const double lo = *lo_it, hi = *hi_it, range = hi - lo;
  Histogram h;
  if (!(range > 0)) {  // all values equal: one bin of width 0 holding them all
    h.edges_m = {lo, hi};
    h.counts = {d.size()};
    return h;
  }
  // Number of bins and their width. Given h: bins [lo + k h, lo + (k+1) h), k = 0..ceil(range/h) - 1
  // (the maximum falls into the last bin when range/h is an integer). Freedman-Diaconis, as numpy's
  // histogram(bins="fd"): h_fd = 2 IQR n^(-1/3), ceil(range/h_fd) equal bins spanning [lo, hi]
  // exactly; IQR = 0 gives one bin.
  std::size_t bins = 1;
  double width = range;
  if (bin_width_m) {
    width = *bin_width_m;
    bins = static_cast<std::size_t>(std::max(1.0, std::ceil(range / width)));
  } else {
    std::vector<double> s(d.begin(), d.end());
    std::sort(s.begin(), s.end());
    const double iqr = sorted_percentile(s, 0.75) - sorted_percentile(s, 0.25);
    const double h_fd = 2 * iqr * std::pow(static_cast<double>(d.size()), -1.0 / 3.0);
    if (h_fd > 0) bins = static_cast<std::size_t>(std::ceil(range / h_fd));
    width = range / static_cast<double>(bins);
  }
  constexpr std::size_t max_bins = 10'000'000;
  if (bins > max_bins)
    throw InputError("CompareOptions.bin_width_m", format_quantity(width, Quantity::length),
                     fmt::format("gives {} bins over the range {}: give a wider bin", bins,
                                 format_quantity(range, Quantity::length)));
  h.edges_m.resize(bins + 1);
  for (std::size_t k = 0; k <= bins; ++k) h.edges_m[k] = lo + width * static_cast<double>(k);
  if (!bin_width_m) h.edges_m.back() = hi;
  h.counts.assign(bins, 0);
  for (double v : d) {
    auto k = static_cast<std::size_t>(std::floor((v - lo) / width));
    k = std::min(k, bins - 1);
    // floor() of the rounded quotient may land one bin off an edge: the edges decide.
    if (k > 0 && v < h.edges_m[k]) --k;
    else if (k + 1 < bins && v >= h.edges_m[k + 1]) ++k;
    ++h.counts[k];
  }
  return h;
}

DifferenceStats difference_stats(std::span<const double> d, std::optional<double> bin_width_m) {
  require_finite_series(d, "difference");
  const std::size_t n = d.size();
  const double nd = static_cast<double>(n);
  DifferenceStats st;
  st.count = n;
  double sum = 0, sum_abs = 0, sum_sq = 0, max_abs = 0;
  for (double v : d) {
    sum += v;
    sum_abs += std::abs(v);
    sum_sq += v * v;
    max_abs = std::max(max_abs, std::abs(v));
  }
  st.mean_m = sum / nd;
  st.mean_abs_m = sum_abs / nd;
  st.rms_m = std::sqrt(sum_sq / nd);
  st.max_abs_m = max_abs;
  std::vector<double> s(d.begin(), d.end());
  std::sort(s.begin(), s.end());
  st.median_m = sorted_percentile(s, 0.5);  // rank (n-1)/2: the middle one, or the mean of the two middle ones
  std::vector<double> a(n);
  std::transform(d.begin(), d.end(), a.begin(), [](double v) { return std::abs(v); });
  std::sort(a.begin(), a.end());
  st.p95_m = sorted_percentile(a, 0.95);
  const Histogram h = difference_histogram(d, bin_width_m);
  const auto best = static_cast<std::size_t>(std::max_element(h.counts.begin(), h.counts.end()) - h.counts.begin());
  st.mode_m = 0.5 * (h.edges_m[best] + h.edges_m[best + 1]);
  const double range = h.edges_m.back() - h.edges_m.front();
  st.mode_bin_width_m = range > 0 && bin_width_m ? *bin_width_m : range / static_cast<double>(h.counts.size());
  require_finite(FiniteCheck("DifferenceStats",
                             [&] {
                               return fmt::format("the difference of {} values whose largest |d| is {}", n,
                                                  format_quantity(max_abs, Quantity::length));
                             }),
                 st);
  return st;
}

namespace {

// z of a sampled profile at x, linear between samples (x inside [x_0, x_{n-1}]; clamped outside).
struct Linear {
  const SampledProfile& p;
  mutable std::size_t j = 0;  // the last interval, for increasing queries
  double operator()(double x) const {
    const auto& X = p.x;
    if (x <= X.front()) return p.z.front();
    if (x >= X.back()) return p.z.back();
    if (!(X[j] <= x && x <= X[j + 1])) {
      j = static_cast<std::size_t>(std::upper_bound(X.begin(), X.end(), x) - X.begin()) - 1;
      j = std::min(j, X.size() - 2);
    }
    const double u = (x - X[j]) / (X[j + 1] - X[j]);
    return p.z[j] + u * (p.z[j + 1] - p.z[j]);
  }
};

void validate_profile(const SampledProfile& p, const std::string& parameter) {
  if (p.x.size() != p.z.size())
    throw InputError(parameter, fmt::format("{} x and {} z values", p.x.size(), p.z.size()),
                     "must have as many heights as positions (mismatched lengths)");
  if (p.x.size() < min_profile_samples)
    throw InputError(parameter, fmt::format("{} samples", p.x.size()),
                     fmt::format("is too short: at least {} samples are needed", min_profile_samples));
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    if (!std::isfinite(p.x[i]))
      throw InputError(parameter, format_value(p.x[i]), fmt::format("position at row {} is not finite", i + 1));
    if (!std::isfinite(p.z[i]))
      throw InputError(parameter, format_value(p.z[i]), fmt::format("height at row {} is not finite (NaN or inf)", i + 1));
  }
  require_strictly_increasing(p.x, parameter + " x");
}

double median_spacing(const std::vector<double>& x) {
  std::vector<double> steps(x.size() - 1);
  for (std::size_t i = 1; i < x.size(); ++i) steps[i - 1] = x[i] - x[i - 1];
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  return steps[steps.size() / 2];
}

// The x span where a surface is defined: a sampled profile's samples, a surface's natural length from
// its start, or (unbounded) none.
std::optional<std::pair<double, double>> surface_span(const Surface& s) {
  if (const SampledProfile* p = s.sampled()) return std::pair{p->x.front(), p->x.back()};
  if (s.length() > 0) return std::pair{s.start(), s.start() + s.length()};
  return std::nullopt;
}

// Samples v_k = f(a + k h), k = 0..n-1.
template <class F>
std::vector<double> sample(F&& f, double a, double h, std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = f(a + h * static_cast<double>(k));
  return v;
}

std::size_t grid_count(double a, double b, double h) {
  return static_cast<std::size_t>(std::floor((b - a) / h * (1 + 1e-12))) + 1;
}

// Removes the mean, or the least-squares line when `line`, from v (samples on a uniform grid).
void detrend(std::vector<double>& v, bool line) {
  const double n = static_cast<double>(v.size());
  const double im = (n - 1) / 2;
  double mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
  double slope = 0;
  if (line && v.size() > 1) {
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double di = static_cast<double>(i) - im;
      sxy += di * (v[i] - mean);
      sxx += di * di;
    }
    slope = sxy / sxx;
  }
  for (std::size_t i = 0; i < v.size(); ++i) v[i] -= mean + slope * (static_cast<double>(i) - im);
}

// Sliding sums by FFT: for sequences a (length n_a) and b (length n_b), zero-padded to N >= n_a + n_b - 1,
//   xcorr(a, b)[k] = sum_j a_{j+k} b_j,  k = -(n_b - 1) .. n_a - 1,
// is IFFT(FFT(a) conj(FFT(b))) / N, negative lags wrapped to the end (no lag wraps onto another).
class SlidingSums {
 public:
  explicit SlidingSums(std::size_t N) : N_(N) {}
  std::vector<std::complex<double>> spectrum(const std::vector<double>& a) const {
    std::vector<double> pa(N_, 0.0);
    std::copy(a.begin(), a.end(), pa.begin());
    std::vector<std::complex<double>> f(N_ / 2 + 1);
    detail::rfft(N_, pa.data(), f.data());
    return f;
  }
  std::vector<double> xcorr(const std::vector<std::complex<double>>& fa, const std::vector<std::complex<double>>& fb) const {
    const std::size_t nb = N_ / 2 + 1;
    std::vector<std::complex<double>> full(N_);
    for (std::size_t k = 0; k < nb; ++k) full[k] = fa[k] * std::conj(fb[k]);
    for (std::size_t k = nb; k < N_; ++k) full[k] = std::conj(full[N_ - k]);  // Hermitian: a real result
    detail::cfft(N_, full.data(), full.data(), +1);
    std::vector<double> out(N_);
    for (std::size_t k = 0; k < N_; ++k) out[k] = full[k].real() / static_cast<double>(N_);
    return out;
  }

 private:
  std::size_t N_;
};

// Least-squares alignment of M_i = m(a_m + i h) and R_j = r(a_r + j h). At lag k the samples
// M_{j+k} and R_j overlap for the j where both exist; there, with a free offset, the misfit is
//   E[k] = S_MM + S_RR - 2 S_MR - (S_M - S_R)^2 / n,
// with n the overlap count, S_M = sum M, S_R = sum R, S_MM = sum M^2, S_RR = sum R^2, S_MR = sum M R over
// the overlap: all five are sliding sums, xcorr of M, M^2, 1 against 1, R, R^2 (one FFT each, zero
// padded). Among the lags whose overlap holds at least min_overlap n_M samples (or, if none does, half
// the largest overlap), the largest S_MR gives a start, and the local minimum of E[k]/n (the mean
// square difference) reached downhill from it is k*; the parabola
// through E/n at k*-1, k*, k*+1 refines it: delta = (e_- - e_+) / (2 (e_- - 2 e_0 + e_+)), |delta| <= 1/2.
// m(a_m + (j+k) h) = r(a_r + j h) means m(x) = r(x - s), so s = a_m - a_r + (k* + delta) h.
// (The maximum of S_MR alone is biased towards lags where R has more energy in the window, by several
// steps on a smooth profile; the global minimum of E/n alone may pick a shorter overlap a period away
// on a periodic one.) The means are removed first: E does not change, and the sums stay small.
struct Alignment {
  double shift_m = 0;
  double correlation = 0;
};

Alignment cross_correlate(std::vector<double> M, std::vector<double> R, double a_m, double a_r, double h,
                          std::optional<double> max_shift, double min_overlap) {
  detrend(M, false);
  detrend(R, false);
  const std::size_t nm = M.size(), nr = R.size();
  std::size_t N = 1;
  while (N < nm + nr - 1) N *= 2;
  const SlidingSums ss(N);
  auto squares = [](const std::vector<double>& v) {
    std::vector<double> q(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) q[i] = v[i] * v[i];
    return q;
  };
  const auto fM = ss.spectrum(M), fR = ss.spectrum(R), fM2 = ss.spectrum(squares(M)), fR2 = ss.spectrum(squares(R));
  const auto f1M = ss.spectrum(std::vector<double>(nm, 1.0)), f1R = ss.spectrum(std::vector<double>(nr, 1.0));
  const auto S_MR = ss.xcorr(fM, fR), S_M = ss.xcorr(fM, f1R), S_R = ss.xcorr(f1M, fR), S_MM = ss.xcorr(fM2, f1R),
             S_RR = ss.xcorr(f1M, fR2), S_n = ss.xcorr(f1M, f1R);
  const auto at = [&](long k) { return static_cast<std::size_t>(k >= 0 ? k : static_cast<long>(N) + k); };
  const auto count = [&](long k) { return std::round(S_n[at(k)]); };
  const auto mse = [&](long k) {
    const std::size_t i = at(k);
    const double n = count(k);
    const double e = S_MM[i] + S_RR[i] - 2 * S_MR[i] - (S_M[i] - S_R[i]) * (S_M[i] - S_R[i]) / n;
    return std::max(e, 0.0) / n;
  };
  const long kmin = -static_cast<long>(nr - 1), kmax = static_cast<long>(nm - 1);
  const double base = a_m - a_r;
  const auto allowed = [&](long k) {
    return !max_shift || std::abs(base + h * static_cast<double>(k)) <= *max_shift + 1e-9 * h;
  };
  double largest = 0;
  for (long k = kmin; k <= kmax; ++k)
    if (allowed(k)) largest = std::max(largest, count(k));
  if (!(largest >= 2))
    throw InputError("CompareOptions.max_shift_m", max_shift ? format_quantity(*max_shift, Quantity::length) : "(none)",
                     fmt::format("leaves no shift to search: the scans start {} apart; give a larger max shift",
                                 format_quantity(base, Quantity::length)));
  const double need = std::max(2.0, std::min(std::ceil(min_overlap * static_cast<double>(nm) * (1 - 1e-9)), std::ceil(largest / 2)));
  const double need_full = std::max(2.0, std::ceil(min_overlap * static_cast<double>(nm) * (1 - 1e-9)));
  const double threshold = largest >= need_full ? need_full : need;
  const auto candidate = [&](long k) { return k >= kmin && k <= kmax && allowed(k) && count(k) >= threshold; };
  // Coarse: the largest correlation sum S_MR (the means removed): it favours the larger overlap, so of
  // a periodic profile's near-equal minima of E/n the one nearest full overlap is taken.
  long best = 0;
  double best_c = -std::numeric_limits<double>::infinity();
  for (long k = kmin; k <= kmax; ++k) {
    if (!candidate(k)) continue;
    if (S_MR[at(k)] > best_c) {
      best_c = S_MR[at(k)];
      best = k;
    }
  }
  // Fine: downhill on E/n from there to its local minimum (removes the sum's bias).
  double best_e = mse(best);
  for (;;) {
    long next = best;
    double next_e = best_e;
    for (long k : {best - 1, best + 1})
      if (candidate(k) && mse(k) < next_e) {
        next = k;
        next_e = mse(k);
      }
    if (next == best) break;
    best = next;
    best_e = next_e;
  }
  double delta = 0;
  if (best > kmin && best < kmax && allowed(best - 1) && allowed(best + 1) && count(best - 1) >= 2 && count(best + 1) >= 2) {
    const double em = mse(best - 1), e0 = best_e, ep = mse(best + 1);
    const double den = em - 2 * e0 + ep;
    if (den > 0) delta = std::clamp(0.5 * (em - ep) / den, -0.5, 0.5);
  }
  Alignment al;
  al.shift_m = base + h * (static_cast<double>(best) + delta);
  if (max_shift) al.shift_m = std::clamp(al.shift_m, -*max_shift, *max_shift);
  // Pearson's correlation over the overlap at k*.
  const std::size_t i = at(best);
  const double n = count(best);
  const double cov = S_MR[i] - S_M[i] * S_R[i] / n, vm = S_MM[i] - S_M[i] * S_M[i] / n, vr = S_RR[i] - S_R[i] * S_R[i] / n;
  al.correlation = vm > 0 && vr > 0 ? std::clamp(cov / std::sqrt(vm * vr), -1.0, 1.0) : 0;
  return al;
}

void validate_options(const CompareOptions& o) {
  if (o.max_shift_m && !(std::isfinite(*o.max_shift_m) && *o.max_shift_m >= 0))
    throw InputError("CompareOptions.max_shift_m", format_quantity(*o.max_shift_m, Quantity::length),
                     "must be a finite length >= 0");
  if (o.bin_width_m && !(std::isfinite(*o.bin_width_m) && *o.bin_width_m > 0))
    throw InputError("CompareOptions.bin_width_m", format_quantity(*o.bin_width_m, Quantity::length),
                     "must be a finite length > 0");
  if (o.grid_step_m && !(std::isfinite(*o.grid_step_m) && *o.grid_step_m > 0))
    throw InputError("CompareOptions.grid_step_m", format_quantity(*o.grid_step_m, Quantity::length),
                     "must be a finite length > 0");
  if (!(o.min_overlap > 0 && o.min_overlap <= 1))
    throw InputError("CompareOptions.min_overlap", format_value(o.min_overlap), "must be a fraction in (0, 1]");
}

// Least-squares line a + b x through (x_k, d_k); removes it from d.
std::pair<double, double> remove_line(const std::vector<double>& x, std::vector<double>& d) {
  const double n = static_cast<double>(x.size());
  const double xm = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double dm = std::accumulate(d.begin(), d.end(), 0.0) / n;
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxy += (x[k] - xm) * (d[k] - dm);
    sxx += (x[k] - xm) * (x[k] - xm);
  }
  const double b = sxx > 0 ? sxy / sxx : 0;
  const double a = dm - b * xm;
  for (std::size_t k = 0; k < x.size(); ++k) d[k] -= a + b * x[k];
  return {a, b};
}

}  // namespace

// The pipeline: check, common grid, alignment, overlap, difference (minus the map), line, statistics.
CompareResult compare_scans(const CompareInput& in) {
  validate_profile(in.measured, "CompareInput.measured");
  validate_options(in.options);
  const CompareOptions& o = in.options;
  const SampledProfile& mp = in.measured;
  const Linear m{mp};
  const Surface& ref = in.reference;
  const double am = mp.x.front(), bm = mp.x.back();
  CompareResult r;
  r.reference = ref.description();

  // Common grid step: the measured scan's median spacing unless given.
  const double h = o.grid_step_m ? *o.grid_step_m : median_spacing(mp.x);
  r.grid_step_m = h;
  // The reference's span; an unbounded surface is taken over the measured span widened by the largest
  // shift searched.
  const double widen = o.max_shift_m ? *o.max_shift_m : 0;
  const auto span = surface_span(ref);
  const double ar = span ? span->first : am - widen, br = span ? span->second : bm + widen;
  const std::size_t nm = grid_count(am, bm, h), nr = grid_count(ar, br, h);
  constexpr std::size_t max_grid = 20'000'000;
  if (nm > max_grid || nr > max_grid)
    throw InputError("CompareOptions.grid_step_m", format_quantity(h, Quantity::length),
                     fmt::format("gives {} grid points: give a coarser grid", std::max(nm, nr)));
  if (nr < 2)
    throw InputError("CompareInput.reference", r.reference, "spans less than two grid steps: nothing to compare");

  // Alignment.
  if (o.align) {
    const auto M = sample(m, am, h, nm);
    const auto R = sample([&](double x) { return ref.height(x); }, ar, h, nr);
    // The first pass: with line removal, each profile without its own line (a start for the rounds below).
    Alignment al = [&] {
      if (!o.remove_line) return cross_correlate(M, R, am, ar, h, o.max_shift_m, o.min_overlap);
      auto M0 = M, R0 = R;
      detrend(M0, true);
      detrend(R0, true);
      return cross_correlate(M0, R0, am, ar, h, o.max_shift_m, o.min_overlap);
    }();
    // With line removal, shift and line are found together: each profile's own line differs from the
    // relative tilt when the windows differ, which biases the first shift. So: the line of the
    // difference at the current shift (least squares over the overlap) is removed from M, and the
    // shift found again from the mean-removed profiles, until it moves by less than h/1000.
    for (int round = 0; o.remove_line && round < 8; ++round) {
      std::vector<double> xs, ds;
      for (std::size_t i = 0; i < nm; ++i) {
        const double x = am + h * static_cast<double>(i);
        if (x - al.shift_m < ar || x - al.shift_m > br) continue;
        xs.push_back(x);
        ds.push_back(M[i] - ref.height(x - al.shift_m));
      }
      if (xs.size() < 2) break;
      const auto [a, b] = remove_line(xs, ds);
      std::vector<double> Mc(nm);
      for (std::size_t i = 0; i < nm; ++i) Mc[i] = M[i] - (a + b * (am + h * static_cast<double>(i)));
      const Alignment next = cross_correlate(Mc, R, am, ar, h, o.max_shift_m, o.min_overlap);
      const bool done = std::abs(next.shift_m - al.shift_m) < 1e-3 * h;
      al = next;
      if (done) break;
    }
    r.shift_m = al.shift_m;
    r.correlation = al.correlation;
  }
  const double s = r.shift_m;

  // Overlap of the measured scan and the shifted reference (and of the map).
  double lo = std::max(am, ar + s), hi = std::min(bm, br + s);
  if (in.subtract) {
    if (auto ms = surface_span(*in.subtract)) {
      lo = std::max(lo, ms->first);
      hi = std::min(hi, ms->second);
    }
  }
  const double measured_span = bm - am;
  if (!(hi > lo))
    throw InputError("CompareInput.reference", r.reference,
                     fmt::format("does not overlap the measured scan ({} to {}){}: no overlap to compare",
                                 format_quantity(am, Quantity::length), format_quantity(bm, Quantity::length),
                                 o.align ? fmt::format(" after the shift {}", format_quantity(s, Quantity::length)) : ""));
  if (hi - lo < o.min_overlap * measured_span * (1 - 1e-9))
    throw InputError("CompareInput.reference", r.reference,
                     fmt::format("overlaps the measured scan over {} of its {} ({:.3g} %){}: mismatched lengths "
                                 "(at least {:.3g} % must overlap; give scans of the same length, or lower the "
                                 "required overlap CompareOptions.min_overlap)",
                                 format_quantity(hi - lo, Quantity::length), format_quantity(measured_span, Quantity::length),
                                 100 * (hi - lo) / measured_span,
                                 in.subtract ? " (with the subtracted map)" : "", 100 * o.min_overlap));

  // Difference on x_k = lo + k h.
  const std::size_t n = grid_count(lo, hi, h);
  r.x_m = sample([](double x) { return x; }, lo, h, n);
  r.difference_m.resize(n);
  for (std::size_t k = 0; k < n; ++k) r.difference_m[k] = m(r.x_m[k]) - ref.height(r.x_m[k] - s);
  if (in.subtract) {
    r.subtracted = true;
    for (std::size_t k = 0; k < n; ++k) r.difference_m[k] -= in.subtract->height(r.x_m[k]);
  }
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(r.difference_m[k]))
      throw InputError("CompareInput.reference", r.reference,
                       fmt::format("gives a height that is not finite at x = {}", format_quantity(r.x_m[k], Quantity::length)));
  if (o.remove_line) {
    const auto [a, b] = remove_line(r.x_m, r.difference_m);
    r.line_removed = true;
    r.line_offset_m = a;
    r.line_slope = b;
  }
  r.stats = difference_stats(r.difference_m, o.bin_width_m);
  require_finite(
      FiniteCheck("CompareResult",
                  [&] {
                    double largest = 0;
                    for (double z : mp.z) largest = std::max(largest, std::abs(z));
                    return fmt::format(
                        "CompareInput.measured ({} samples, largest |z| {}) against CompareInput.reference ({})",
                        mp.z.size(), format_quantity(largest, Quantity::length), r.reference);
                  }),
      r);
  return r;
}

void require_finite(const FiniteCheck& check, const DifferenceStats& s) {
  check("mean_m", s.mean_m)("mean_abs_m", s.mean_abs_m)("median_m", s.median_m)("mode_m", s.mode_m)(
      "mode_bin_width_m", s.mode_bin_width_m)("rms_m", s.rms_m)("max_abs_m", s.max_abs_m)("p95_m", s.p95_m);
}

void require_finite(const FiniteCheck& check, const CompareResult& r) {
  check("shift_m", r.shift_m)("correlation", r.correlation)("grid_step_m", r.grid_step_m)("line_slope", r.line_slope)(
      "line_offset_m", r.line_offset_m);
  check.series("x_m", r.x_m).series("difference_m", r.difference_m);
  require_finite(check.nested("stats"), r.stats);
}

void require_finite(const FiniteCheck& check, const RelativeResult& r) {
  check("slow_velocity_m_s", r.slow_velocity_m_s);
  for (std::size_t i = 0; i < r.entries.size(); ++i) {
    const FiniteCheck c = check.nested(fmt::format("entries[{}]", i));
    c("velocity_m_s", r.entries[i].velocity_m_s);
    require_finite(c.nested("measured"), r.entries[i].measured);
    if (r.entries[i].predicted) require_finite(c.nested("predicted"), *r.entries[i].predicted);
  }
}

namespace {

// The indicated profile of a probe scanning `truth` uniformly at v: the exact simulation's (x, z_m).
SampledProfile indicated_profile(const Probe& p, const Surface& truth, double length, double v) {
  SimulationOptions so;
  so.length_m = length;
  const SimulationResult sim = simulate(p, truth, uniform_motion(v), so);
  SampledProfile out;
  out.x.reserve(sim.series.x.size());
  out.z.reserve(sim.series.x.size());
  // Keep the samples whose x increases strictly (x(t) may repeat at rounding near the end).
  for (std::size_t k = 0; k < sim.series.x.size(); ++k) {
    if (!out.x.empty() && !(sim.series.x[k] > out.x.back())) continue;
    out.x.push_back(sim.series.x[k]);
    out.z.push_back(sim.series.z_m[k]);
  }
  return out;
}

}  // namespace

RelativeResult relative_deviation(const RelativeInput& in) {
  if (in.fast.empty())
    throw InputError("RelativeInput.fast", "(none)", "must hold at least one faster scan to compare with the slow one");
  if (!in.names.empty() && in.names.size() != in.fast.size())
    throw InputError("RelativeInput.names", fmt::format("{} names", in.names.size()),
                     fmt::format("must name each of the {} fast scans, or be empty", in.fast.size()));
  if (!in.velocities_m_s.empty() && in.velocities_m_s.size() != in.fast.size() + 1)
    throw InputError("RelativeInput.velocities_m_s", fmt::format("{} velocities", in.velocities_m_s.size()),
                     fmt::format("must give one velocity per scan, the slow one first: {} for {} scans",
                                 in.fast.size() + 1, in.fast.size() + 1));
  for (double v : in.velocities_m_s)
    if (!(std::isfinite(v) && v > 0))
      throw InputError("RelativeInput.velocities_m_s", format_quantity(v, Quantity::velocity), "must be velocities > 0");
  if (in.probe && in.velocities_m_s.empty())
    throw InputError("RelativeInput.velocities_m_s", "(none)",
                     "are required for the model's prediction: one velocity per scan, the slow one first");
  validate_options(in.options);
  validate_profile(in.slow, "RelativeInput.slow");
  const Surface slow = sampled_surface(in.slow, "slow scan");
  RelativeResult out;
  if (!in.velocities_m_s.empty()) out.slow_velocity_m_s = in.velocities_m_s.front();
  // The prediction's reference: the slow scan as the probe indicates it at the slow velocity.
  std::optional<Surface> predicted_slow;
  const double length = in.slow.x.back() - in.slow.x.front();
  if (in.probe) predicted_slow = sampled_surface(indicated_profile(*in.probe, slow, length, out.slow_velocity_m_s),
                                                 "simulated slow scan");
  for (std::size_t i = 0; i < in.fast.size(); ++i) {
    RelativeEntry e;
    // Scans of one surface: their spans must agree to min_overlap either way (compare_scans alone
    // accepts a measured scan shorter than its reference).
    validate_profile(in.fast[i], fmt::format("RelativeInput.fast[{}]", i));
    const double span_fast = in.fast[i].x.back() - in.fast[i].x.front();
    if (std::min(span_fast, length) < in.options.min_overlap * std::max(span_fast, length) * (1 - 1e-9))
      throw InputError(fmt::format("RelativeInput.fast[{}]", i), in.names.empty() ? fmt::format("scan {}", i + 1) : in.names[i],
                       fmt::format("spans {}, the slow scan {}: mismatched lengths (scans of one surface at several "
                                   "velocities must cover the same length to CompareOptions.min_overlap)",
                                   format_quantity(span_fast, Quantity::length), format_quantity(length, Quantity::length)));
    CompareInput ci;
    ci.measured = in.fast[i];
    ci.reference = slow;
    ci.options = in.options;
    try {
      e.measured = compare_scans(ci);
    } catch (const InputError& err) {
      // Name the fast scan: CompareInput.measured and .reference become RelativeInput.fast[i].
      const std::string who = fmt::format("RelativeInput.fast[{}]", i);
      const std::string& param = err.parameter();
      if (param.starts_with("CompareInput.measured")) throw InputError(who + param.substr(21), err.value(), err.rule());
      if (param.starts_with("CompareInput.reference"))
        throw InputError(who, in.names.empty() ? fmt::format("scan {}", i + 1) : in.names[i],
                         "against the slow scan: " + err.rule());
      throw;
    }
    if (!in.velocities_m_s.empty()) e.velocity_m_s = in.velocities_m_s[i + 1];
    if (in.probe) {
      CompareInput pi;
      pi.measured = indicated_profile(*in.probe, slow, length, e.velocity_m_s);
      pi.reference = *predicted_slow;
      pi.options = in.options;
      e.predicted = compare_scans(pi);
    }
    out.entries.push_back(std::move(e));
  }
  return out;
}

}  // namespace scanbound

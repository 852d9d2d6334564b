#include "scanbound/filter.hpp"

#include <fftw3.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>

#include "detail/huge_pages.hpp"
#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {

// FFTW's planner is not thread-safe; plans are made and destroyed under this lock.
std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

struct FftwBuffer {
  void* p = nullptr;
  explicit FftwBuffer(std::size_t bytes) : p(fftw_malloc(bytes)) {
    if (!p) throw std::bad_alloc();
  }
  ~FftwBuffer() { fftw_free(p); }
  FftwBuffer(const FftwBuffer&) = delete;
  FftwBuffer& operator=(const FftwBuffer&) = delete;
};

// Smallest n >= m of the form 2^a 3^b 5^c (fast FFT sizes).
std::size_t good_fft_size(std::size_t m) {
  std::size_t best = 1;
  while (best < m) best <<= 1;
  for (std::size_t p5 = 1; p5 <= best; p5 *= 5)
    for (std::size_t p35 = p5; p35 <= best; p35 *= 3) {
      std::size_t n = p35;
      while (n < m) n <<= 1;
      best = std::min(best, n);
    }
  return best;
}

// Linear convolution y_i = sum_{j=-M..M} w_{j+M} z_{i-j} (z = 0 outside [0, N)), via FFTW, by
// overlap-save in blocks of B >= 4 K samples (K = 2M + 1 kernel taps), so that the buffers stay small
// and are reused instead of one transform of the whole profile. With c = z * w the full convolution
// (c_m = sum_j w_j z_{m-j}) and a block of B samples seg_t = z_{s - (K-1) + t}, the circular
// convolution r_t = sum_j w_j seg_{(t-j) mod B} equals c_{s - (K-1) + t} for t >= K - 1 (no index
// wraps), so each block yields L = B - K + 1 values c_s .. c_{s+L-1}; y_i = c_{i+M}.
std::vector<double> convolve_fft(const std::vector<double>& z, const std::vector<double>& w) {
  const std::size_t n = z.size(), K = w.size(), M = (K - 1) / 2;
  std::size_t B = 4096;
  while (B < 4 * K) B <<= 1;
  const std::size_t whole = good_fft_size(n + K - 1);
  if (B >= whole) B = whole;  // one block holds everything (L = B - K + 1 >= n)
  const std::size_t L = B - K + 1, C = B / 2 + 1;
  FftwBuffer bseg(sizeof(double) * B), bout(sizeof(double) * B);
  FftwBuffer bspec(sizeof(fftw_complex) * C), bw(sizeof(fftw_complex) * C);
  auto* seg = static_cast<double*>(bseg.p);
  auto* out = static_cast<double*>(bout.p);
  auto* spec = static_cast<fftw_complex*>(bspec.p);
  auto* wspec = static_cast<fftw_complex*>(bw.p);
  fftw_plan fwd, inv;
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    const int pn = static_cast<int>(B);
    fwd = fftw_plan_dft_r2c_1d(pn, seg, spec, FFTW_ESTIMATE);
    inv = fftw_plan_dft_c2r_1d(pn, spec, out, FFTW_ESTIMATE);
  }
  std::fill(seg, seg + B, 0.0);
  std::copy(w.begin(), w.end(), seg);
  fftw_execute(fwd);
  const double scale = 1.0 / static_cast<double>(B);  // FFTW's inverse is unnormalised
  for (std::size_t i = 0; i < C; ++i) {
    wspec[i][0] = spec[i][0] * scale;
    wspec[i][1] = spec[i][1] * scale;
  }
  std::vector<double> y;
  detail::resize_with_huge_pages(y, n);
  for (std::size_t s = M; s < n + M; s += L) {
    // seg_t = z_{s - (K-1) + t}, zero outside [0, n)
    const std::ptrdiff_t first = static_cast<std::ptrdiff_t>(s) - static_cast<std::ptrdiff_t>(K - 1);
    for (std::size_t t = 0; t < B; ++t) {
      const std::ptrdiff_t idx = first + static_cast<std::ptrdiff_t>(t);
      seg[t] = idx >= 0 && idx < static_cast<std::ptrdiff_t>(n) ? z[static_cast<std::size_t>(idx)] : 0.0;
    }
    fftw_execute(fwd);
    for (std::size_t i = 0; i < C; ++i) {
      const double re = spec[i][0] * wspec[i][0] - spec[i][1] * wspec[i][1];
      const double im = spec[i][0] * wspec[i][1] + spec[i][1] * wspec[i][0];
      spec[i][0] = re;
      spec[i][1] = im;
    }
    fftw_execute(inv);
    for (std::size_t t = K - 1; t < B; ++t) {
      const std::size_t m = s + t - (K - 1);
      if (m >= n + M) break;
      y[m - M] = out[t];
    }
  }
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fftw_destroy_plan(fwd);
    fftw_destroy_plan(inv);
  }
  return y;
}

void validate_profile(const std::vector<double>& x, const std::vector<double>& z, double cutoff,
                      double truncation) {
  if (x.size() != z.size())
    throw InputError("profile", fmt::format("{} x and {} z values", x.size(), z.size()),
                     "must have as many heights as positions");
  if (x.size() < 2) throw InputError("profile", fmt::format("{} samples", x.size()), "must have at least 2 samples");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(z[i]))
      throw InputError("profile", fmt::format("row {}", i + 1), "holds a value that is not finite");
  require_strictly_increasing(x, "profile x");
  if (!std::isfinite(cutoff) || !(cutoff > 0))
    throw InputError("cutoff", format_value(cutoff), "must be a finite length > 0 (the Gaussian filter's cutoff wavelength)");
  const double length = x.back() - x.front();
  if (cutoff > length)
    throw InputError("cutoff", format_quantity(cutoff, Quantity::length),
                     fmt::format("is longer than the profile ({}): give a cutoff shorter than the profile",
                                 format_quantity(length, Quantity::length)));
  if (!(truncation > 0) || !std::isfinite(truncation))
    throw InputError("truncation", format_value(truncation), "must be > 0");
}

}  // namespace

double gaussian_filter_alpha() { return std::sqrt(std::numbers::ln2 / std::numbers::pi); }

double gaussian_transmission(double wavelength_m, double cutoff_m) {
  const double r = gaussian_filter_alpha() * cutoff_m / wavelength_m;
  return std::exp(-std::numbers::pi * r * r);
}

std::vector<double> gaussian_filter(const std::vector<double>& x, const std::vector<double>& z,
                                    const GaussianFilterOptions& opt) {
  validate_profile(x, z, opt.cutoff_m, opt.truncation);
  const std::size_t n = x.size();
  const double ac = gaussian_filter_alpha() * opt.cutoff_m;  // alpha * lambda_c
  const double reach = opt.truncation * opt.cutoff_m;         // kernel half-width [m]
  const double mean_dx = (x.back() - x.front()) / static_cast<double>(n - 1);
  bool uniform = true;
  for (std::size_t i = 1; i < n && uniform; ++i)
    uniform = std::fabs((x[i] - x[i - 1]) - mean_dx) <= 1e-6 * mean_dx;

  if (uniform) {
    // Sampled weights w_j = exp(-pi (j dx / (alpha lambda_c))^2), j = -M..M; the factor
    // dx/(alpha lambda_c) cancels in the normalisation by the in-range weight sum.
    const std::size_t M = std::min<std::size_t>(n - 1, static_cast<std::size_t>(std::floor(reach / mean_dx)));
    std::vector<double> w(2 * M + 1);
    for (std::size_t j = 0; j <= 2 * M; ++j) {
      const double d = (static_cast<double>(j) - static_cast<double>(M)) * mean_dx / ac;
      w[j] = std::exp(-std::numbers::pi * d * d);
    }
    // cum[j] = sum of w[0..j-1]: in-range weight sum for sample i is the sum over offsets
    // j - M in [i - (n - 1), i], i.e. indices [max(0, M + i - (n-1)) .. min(2M, M + i)].
    std::vector<double> cum(w.size() + 1, 0.0);
    for (std::size_t j = 0; j < w.size(); ++j) cum[j + 1] = cum[j] + w[j];
    std::vector<double> y;
    if (M <= 48) {
      detail::resize_with_huge_pages(y, n);
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t lo = i >= M ? 0 : M - i;                       // kernel index range
        const std::size_t hi = std::min(2 * M, M + (n - 1 - i));
        double acc = 0;
        for (std::size_t j = lo; j <= hi; ++j) acc += w[j] * z[i + j - M];  // w is symmetric: w[j] = w[2M - j]
        y[i] = acc;
      }
    } else {
      // The kernel is symmetric, so convolution and correlation agree.
      y = convolve_fft(z, w);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t lo = i >= M ? 0 : M - i;
      const std::size_t hi = std::min(2 * M, M + (n - 1 - i));
      y[i] /= cum[hi + 1] - cum[lo];
    }
    return y;
  }
  std::vector<double> out;
  detail::resize_with_huge_pages(out, n);
  // Non-uniform spacing: w(x_i) = sum_j s(x_i - x_j) z_j q_j / sum_j s(x_i - x_j) q_j with the
  // trapezoidal quadrature weights q_j = (x_{j+1} - x_{j-1}) / 2 (half intervals at the ends).
  std::vector<double> q(n);
  for (std::size_t j = 0; j < n; ++j)
    q[j] = 0.5 * ((j + 1 < n ? x[j + 1] : x[j]) - (j > 0 ? x[j - 1] : x[j]));
  std::size_t first = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (x[first] < x[i] - reach) ++first;
    double num = 0, den = 0;
    for (std::size_t j = first; j < n && x[j] <= x[i] + reach; ++j) {
      const double d = (x[i] - x[j]) / ac;
      const double wj = std::exp(-std::numbers::pi * d * d) * q[j];
      num += wj * z[j];
      den += wj;
    }
    out[i] = num / den;
  }
  return out;
}

SampledProfile gaussian_filter(const SampledProfile& p, const GaussianFilterOptions& opt) {
  SampledProfile r;
  detail::resize_with_huge_pages(r.x, p.x.size());
  std::copy(p.x.begin(), p.x.end(), r.x.begin());
  r.z = gaussian_filter(p.x, p.z, opt);
  return r;
}

}  // namespace scanbound

#include "scanbound/filter.hpp"

#include <fftw3.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>

#include "detail/fft.hpp"
#include "detail/huge_pages.hpp"
#include "detail/models.hpp"
#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {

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
    const auto lock = detail::fftw_planner_lock();  // FFTW's planner is not thread-safe: the one lock of fft.cpp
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
  // y is appended block by block (reserved, huge pages for a long profile: not zeroed first); block s
  // yields y_{s-M} .. y_{s-M+L-1}, the last block fewer.
  std::vector<double> y;
  y.reserve(n);
  detail::advise_huge_pages(y.data(), n * sizeof(double));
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
    // r_t for t >= K - 1 is c_m, m = s + t - (K - 1) < n + M, i.e. y_{m - M}
    const std::size_t count = std::min(L, n + M - s);
    y.insert(y.end(), out + (K - 1), out + (K - 1) + count);
  }
  {
    const auto lock = detail::fftw_planner_lock();  // FFTW's planner is not thread-safe: the one lock of fft.cpp
    fftw_destroy_plan(fwd);
    fftw_destroy_plan(inv);
  }
  return y;
}

void validate_samples(const std::vector<double>& x, const std::vector<double>& z) {
  if (x.size() != z.size())
    throw InputError("profile", fmt::format("{} x and {} z values", x.size(), z.size()),
                     "must have as many heights as positions");
  if (x.size() < 2) throw InputError("profile", fmt::format("{} samples", x.size()), "must have at least 2 samples");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(z[i]))
      throw InputError("profile", fmt::format("row {}", i + 1), "holds a value that is not finite");
  require_strictly_increasing(x, "profile x");
}

void validate_profile(const std::vector<double>& x, const std::vector<double>& z, double cutoff,
                      double truncation) {
  validate_samples(x, z);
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
      y.reserve(n);  // appended in order: not zeroed first
      detail::advise_huge_pages(y.data(), n * sizeof(double));
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t lo = i >= M ? 0 : M - i;                       // kernel index range
        const std::size_t hi = std::min(2 * M, M + (n - 1 - i));
        double acc = 0;
        for (std::size_t j = lo; j <= hi; ++j) acc += w[j] * z[i + j - M];  // w is symmetric: w[j] = w[2M - j]
        y.push_back(acc);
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
  out.reserve(n);  // appended in order: not zeroed first
  detail::advise_huge_pages(out.data(), n * sizeof(double));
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
    out.push_back(num / den);
  }
  return out;
}

SampledProfile gaussian_filter(const SampledProfile& p, const GaussianFilterOptions& opt) {
  SampledProfile r;
  r.x.reserve(p.x.size());  // a copy of x, not zeroed first
  detail::advise_huge_pages(r.x.data(), p.x.size() * sizeof(double));
  r.x.assign(p.x.begin(), p.x.end());
  r.z = gaussian_filter(p.x, p.z, opt);
  return r;
}

// ---- Tip envelope (ISO 16610-41 disk filter) ----
//
// A ball of radius r whose centre is above x rests on the profile z at the height c(x) where it
// first touches it from above: c(x) = max over x' of z(x') + sqrt(r^2 - (x - x')^2), |x' - x| <= r;
// the stylus tip (the ball's lowest point) is then at
//   z_tip(x) = c(x) - r = max over x' of z(x') + b(x' - x),   b(d) = sqrt(r^2 - d^2) - r
//                                                                 = -d^2 / (r + sqrt(r^2 - d^2))
// (the second form has no cancellation for d << r). z is linear between samples, so the maximum is
// taken segment by segment. On segment i, x' in [x_i, x_{i+1}] with slope m_i,
//   f(x') = z_i + m_i (x' - x_i) + b(x' - x)
// is concave (linear plus a circle's lower arc, b'' < 0), with f'(x') = m_i - (x' - x)/sqrt(r^2 - (x' - x)^2)
// = 0 at x* = x + r m_i / sqrt(1 + m_i^2) (where the segment's normal passes through the centre). Its
// maximum over the segment's part inside the window [x - r, x + r] is at x* clamped to that part, so
// each segment is evaluated exactly and in closed form (a vertex is a clamped end).
// Search: not every segment of the window is evaluated. A max-tree over the segments holds, for each
// node (a range of segments spanning [x_a, x_b]), the highest vertex Z; no x' in that range gives more
// than Z + b(d_min), d_min the distance from x to [x_a, x_b]. Depth-first from the root, nearer child
// first, nodes whose bound does not exceed the best value so far (initially z(x) itself) are skipped
// (branch and bound); the result is the exact maximum, usually after O(log n) nodes.
namespace {
class EnvelopeSearch {
 public:
  EnvelopeSearch(const std::vector<double>& x, const std::vector<double>& z, double r) : x_(x), z_(z), r_(r) {
    m_ = x.size() - 1;  // segments
    leaves_ = 1;
    while (leaves_ < m_) leaves_ <<= 1;
    tree_.assign(2 * leaves_, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < m_; ++i) tree_[leaves_ + i] = std::max(z[i], z[i + 1]);
    for (std::size_t k = leaves_; k-- > 1;) tree_[k] = std::max(tree_[2 * k], tree_[2 * k + 1]);
  }

  double at(double xq) const {
    const std::size_t hi = static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), xq) - x_.begin());
    const std::size_t seg = std::clamp<std::size_t>(hi, 1, m_) - 1;
    double best = segment(seg, xq);
    // Stack of (node, first segment, segment count).
    struct Node {
      std::size_t k, a, len;
    };
    Node stack[128];
    std::size_t top = 0;
    stack[top++] = {1, 0, leaves_};
    while (top > 0) {
      const Node nd = stack[--top];
      if (nd.a >= m_) continue;
      const std::size_t b = std::min(nd.a + nd.len, m_);  // segments [a, b), spanning [x_a, x_b]
      const double d = xq < x_[nd.a] ? x_[nd.a] - xq : xq > x_[b] ? xq - x_[b] : 0.0;
      if (d >= r_ || tree_[nd.k] + drop(d) <= best) continue;
      if (nd.len == 1) {
        best = std::max(best, segment(nd.a, xq));
        continue;
      }
      const std::size_t h = nd.len / 2;
      const Node left{2 * nd.k, nd.a, h}, right{2 * nd.k + 1, nd.a + h, h};
      const bool right_nearer = nd.a + h < m_ && xq >= x_[nd.a + h];
      stack[top++] = right_nearer ? left : right;  // the nearer child is popped first
      stack[top++] = right_nearer ? right : left;
    }
    return best;
  }

 private:
  double drop(double d) const {  // b(d) = sqrt(r^2 - d^2) - r, |d| <= r
    const double q = std::max(0.0, r_ * r_ - d * d);
    return -d * d / (r_ + std::sqrt(q));
  }
  double segment(std::size_t i, double xq) const {
    const double lo = std::max(x_[i], xq - r_), hi = std::min(x_[i + 1], xq + r_);
    if (lo > hi) return -std::numeric_limits<double>::infinity();
    const double m = (z_[i + 1] - z_[i]) / (x_[i + 1] - x_[i]);
    const double xs = std::clamp(xq + r_ * m / std::sqrt(1 + m * m), lo, hi);
    return z_[i] + m * (xs - x_[i]) + drop(xs - xq);
  }
  const std::vector<double>& x_;
  const std::vector<double>& z_;
  double r_;
  std::size_t m_ = 0, leaves_ = 1;
  std::vector<double> tree_;
};

void validate_tip_radius(double r) {
  if (!std::isfinite(r) || !(r > 0))
    throw InputError("tip_radius", format_value(r), "must be a finite length > 0 (the stylus tip's radius, e.g. 1.5mm)");
}
}  // namespace

std::vector<double> tip_envelope(const std::vector<double>& x_m, const std::vector<double>& z_m, double tip_radius_m,
                                 const std::vector<double>& at_m) {
  validate_samples(x_m, z_m);
  validate_tip_radius(tip_radius_m);
  const EnvelopeSearch search(x_m, z_m, tip_radius_m);
  std::vector<double> out(at_m.size());
  for (std::size_t k = 0; k < at_m.size(); ++k) {
    if (!std::isfinite(at_m[k]) || at_m[k] < x_m.front() || at_m[k] > x_m.back())
      throw InputError("tip envelope position", format_quantity(at_m[k], Quantity::length),
                       fmt::format("must lie within the profile ({} .. {})", format_quantity(x_m.front(), Quantity::length),
                                   format_quantity(x_m.back(), Quantity::length)));
    out[k] = search.at(at_m[k]);
  }
  return out;
}

SampledProfile tip_envelope(const SampledProfile& p, double tip_radius_m, double max_spacing_m, double max_error_m) {
  validate_samples(p.x, p.z);
  if (!std::isfinite(max_spacing_m) || max_spacing_m < 0)
    throw InputError("max_spacing", format_value(max_spacing_m), "must be >= 0 (0 = evaluate at the samples only)");
  SampledProfile r;
  r.x.reserve(p.x.size());
  for (std::size_t i = 0; i + 1 < p.x.size(); ++i) {
    r.x.push_back(p.x[i]);
    const double dx = p.x[i + 1] - p.x[i];
    if (max_spacing_m > 0 && dx > max_spacing_m) {
      const auto parts = static_cast<std::size_t>(std::ceil(dx / max_spacing_m));
      for (std::size_t k = 1; k < parts; ++k) r.x.push_back(p.x[i] + dx * static_cast<double>(k) / static_cast<double>(parts));
    }
  }
  r.x.push_back(p.x.back());
  r.z = tip_envelope(p.x, p.z, tip_radius_m, r.x);
  if (!(max_error_m > 0)) return r;
  // Kink refinement: the slope change at point i, dm_i = |chord(i) - chord(i-1)|; an interval
  // [i, i+1] with max(dm_i, dm_{i+1}) h / 4 > max_error gets its midpoint, evaluated exactly.
  const EnvelopeSearch search(p.x, p.z, tip_radius_m);
  for (int pass = 0; pass < 12; ++pass) {
    const std::size_t m = r.x.size();
    auto chord = [&](std::size_t i) { return (r.z[i + 1] - r.z[i]) / (r.x[i + 1] - r.x[i]); };
    std::vector<double> dm(m, 0.0);
    for (std::size_t i = 1; i + 1 < m; ++i) dm[i] = std::fabs(chord(i) - chord(i - 1));
    SampledProfile q;
    q.x.reserve(m);
    q.z.reserve(m);
    bool split = false;
    for (std::size_t i = 0; i + 1 < m; ++i) {
      q.x.push_back(r.x[i]);
      q.z.push_back(r.z[i]);
      const double h = r.x[i + 1] - r.x[i];
      if (std::max(dm[i], dm[i + 1]) * h / 4 > max_error_m && h > 1e-12) {
        const double xm = r.x[i] + h / 2;
        q.x.push_back(xm);
        q.z.push_back(search.at(xm));
        split = true;
      }
    }
    q.x.push_back(r.x.back());
    q.z.push_back(r.z.back());
    r = std::move(q);
    if (!split) break;
  }
  return r;
}

Surface mean_line_surface(const Surface& s, double cutoff_m) {
  if (const SampledProfile* p = s.sampled()) {
    GaussianFilterOptions fo;
    fo.cutoff_m = cutoff_m;
    return detail::sampled_surface_on_checked_x(gaussian_filter(*p, fo),
                           s.description() + fmt::format(", ISO 16610-21 Gaussian mean line at cutoff {}",
                                                         format_quantity(cutoff_m, Quantity::length)));
  }
  const auto parts = s.components();
  if (parts.size() == 1 || !has_sampled_component(s)) return s;
  std::vector<Surface> smoothed;
  smoothed.reserve(parts.size());
  for (const auto& c : parts) smoothed.push_back(mean_line_surface(c, cutoff_m));
  return sum_surface(smoothed);
}

}  // namespace scanbound

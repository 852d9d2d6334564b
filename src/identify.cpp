#include "scanbound/identify.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <unsupported/Eigen/LevenbergMarquardt>
#include <vector>

#include "detail/fft.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// The recording in scaled units: y_i = (z_i - z_ref) / S, weight 0 for clipped samples.
struct Data {
  std::vector<double> y;
  std::vector<double> w;
  double dt = 0;
  std::size_t n() const { return y.size(); }
};

// Model over a window [i0, i1) with tau = (i - i0) dt / T in [0, 1):
//   m(tau) = e^{-s tau} (a cos(w tau) + b sin(w tau)) + c0 + c1 tau,   x = [a, b, s, w, c0, c1]
// (s = sigma T, w = omega T, c1 = drift T: all O(1) on the window, which keeps J^T J well scaled).
// Its Jacobian rows are
//   [e cos, e sin, -tau e (a cos + b sin), tau e (b cos - a sin), 1, tau],  e = e^{-s tau}.
// e^{(-s + i w) tau} comes from a complex recurrence, re-synchronised every 256 samples.
struct Normal {
  Mat6 N = Mat6::Zero();  // J^T W J
  Vec6 g = Vec6::Zero();  // J^T W f, f = model - data
  double ff = 0;          // f^T W f
  double m = 0;           // sum of weights (samples used)
};

template <class Visit>
void sweep_model(const Data& d, std::size_t i0, std::size_t i1, double T, const Vec6& x, Visit&& visit) {
  const double a = x[0], b = x[1], s = x[2], w = x[3], c0 = x[4], c1 = x[5];
  const double dtau = d.dt / T;
  const std::complex<double> rho = std::exp(std::complex<double>(-s * dtau, w * dtau));
  std::complex<double> u;
  for (std::size_t i = i0; i < i1; ++i) {
    const double tau = static_cast<double>(i - i0) * dtau;
    if (((i - i0) & 255) == 0) u = std::exp(std::complex<double>(-s * tau, w * tau));
    const double ec = u.real(), es = u.imag();
    const double osc = a * ec + b * es;
    visit(i, tau, ec, es, osc, osc + c0 + c1 * tau);
    u *= rho;
  }
}

Normal accumulate(const Data& d, std::size_t i0, std::size_t i1, double T, const Vec6& x) {
  const double a = x[0], b = x[1];
  double N[6][6] = {};
  double g[6] = {};
  double ff = 0, m = 0;
  sweep_model(d, i0, i1, T, x, [&](std::size_t i, double tau, double ec, double es, double osc, double model) {
    const double wi = d.w[i];
    if (wi == 0) return;
    const double f = model - d.y[i];
    const double J[6] = {ec, es, -tau * osc, tau * (b * ec - a * es), 1.0, tau};
    for (int r = 0; r < 6; ++r) {
      const double jr = wi * J[r];
      g[r] += jr * f;
      for (int c = r; c < 6; ++c) N[r][c] += jr * J[c];
    }
    ff += wi * f * f;
    m += wi;
  });
  Normal out;
  for (int r = 0; r < 6; ++r) {
    out.g[r] = g[r];
    for (int c = r; c < 6; ++c) out.N(r, c) = out.N(c, r) = N[r][c];
  }
  out.ff = ff;
  out.m = m;
  return out;
}

// Upper-triangular R with R^T R = N, via the Jacobi-scaled Cholesky factor (a tiny ridge if N is
// numerically singular). Returns false if N is unusable.
bool cholesky_upper(const Mat6& N, Mat6& R, Vec6& dscale) {
  for (int j = 0; j < 6; ++j) dscale[j] = N(j, j) > 0 && std::isfinite(N(j, j)) ? std::sqrt(N(j, j)) : 1.0;
  Mat6 Ns = dscale.asDiagonal().inverse() * N * dscale.asDiagonal().inverse();
  for (double ridge : {0.0, 1e-14, 1e-12, 1e-10, 1e-8}) {
    Eigen::LLT<Mat6> llt(Ns + ridge * Mat6::Identity());
    if (llt.info() == Eigen::Success) {
      const Mat6 U = llt.matrixU();
      R = U * dscale.asDiagonal();  // N = D L L^T D = (L^T D)^T (L^T D)
      return R.allFinite();
    }
  }
  return false;
}

// Eigen's Levenberg-Marquardt sees the m-sample problem through its square-root information form:
// residual r~ = [R^{-T} J^T f ; sqrt(f^T f - |R^{-T} J^T f|^2)] and Jacobian [R ; 0] with
// R^T R = J^T J. Then |r~| = |f|, [R;0]^T r~ = J^T f and [R;0]^T [R;0] = J^T J, so every LM step
// (which depends only on these) is the step of the full problem, while memory stays O(36) instead
// of O(6 m): a 1e6-sample fit never forms its 1e6 x 6 Jacobian.
struct DecayFunctor : Eigen::DenseFunctor<double> {
  const Data& d;
  std::size_t i0, i1;
  double T;
  struct Entry {
    Vec6 x;
    Mat6 R;
    Eigen::Matrix<double, 7, 1> r;
    bool ok;
  };
  mutable Entry cache[2];
  mutable int next = 0;
  mutable bool filled[2] = {false, false};

  DecayFunctor(const Data& data, std::size_t a, std::size_t b, double t)
      : Eigen::DenseFunctor<double>(6, 7), d(data), i0(a), i1(b), T(t) {}

  const Entry& eval(const Vec6& x) const {
    for (int k = 0; k < 2; ++k)
      if (filled[k] && cache[k].x == x) return cache[k];
    Entry& e = cache[next];
    filled[next] = true;
    next = 1 - next;
    e.x = x;
    const Normal nm = accumulate(d, i0, i1, T, x);
    Vec6 ds;
    e.ok = std::isfinite(nm.ff) && nm.g.allFinite() && cholesky_upper(nm.N, e.R, ds);
    if (e.ok) {
      const Vec6 top = e.R.transpose().triangularView<Eigen::Lower>().solve(nm.g);
      e.r.head<6>() = top;
      e.r[6] = std::sqrt(std::max(0.0, nm.ff - top.squaredNorm()));
    } else {
      // Overflowing trial (e.g. a large negative decay rate): a huge residual makes LM reject it.
      e.R = Mat6::Identity();
      e.r.setConstant(1e150);
    }
    return e;
  }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& fvec) const {
    fvec = eval(x).r;
    return 0;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& fjac) const {
    const Entry& e = eval(x);
    fjac.setZero(7, 6);
    fjac.topRows<6>() = e.R;
    return 0;
  }
};

// Physical parameters with time origin t_s (index i_s): z = S y + z_ref with
// y = e^{-sigma (t - t_s)} (a cos omega (t - t_s) + b sin omega (t - t_s)) + c0 + c1 (t - t_s).
struct Params {
  double a = 0, b = 0, sigma = 0, omega = 0, c0 = 0, c1 = 0;  // scaled units; sigma, omega [1/s]; c1 [1/s]
};

Vec6 to_x(const Params& p, double T) { return (Vec6() << p.a, p.b, p.sigma * T, p.omega * T, p.c0, p.c1 * T).finished(); }
Params from_x(const Vec6& x, double T) {
  Params p{x[0], x[1], x[2] / T, x[3] / T, x[4], x[5] / T};
  if (p.omega < 0) {  // cos is even: (omega, b) and (-omega, -b) are the same model
    p.omega = -p.omega;
    p.b = -p.b;
  }
  return p;
}
// The same model with its origin moved by delta [s].
Params shift_origin(const Params& p, double delta) {
  const double e = std::exp(-p.sigma * delta), c = std::cos(p.omega * delta), s = std::sin(p.omega * delta);
  Params q = p;
  q.a = e * (p.a * c + p.b * s);
  q.b = e * (p.b * c - p.a * s);
  q.c0 = p.c0 + p.c1 * delta;
  return q;
}
double eval_model(const Params& p, double tau_s) {
  return std::exp(-p.sigma * tau_s) * (p.a * std::cos(p.omega * tau_s) + p.b * std::sin(p.omega * tau_s)) + p.c0 +
         p.c1 * tau_s;
}

// Linear least squares for (a, b, c0, c1) with sigma, omega fixed (variable projection start).
Params linear_start(const Data& d, std::size_t i0, std::size_t i1, double sigma, double omega) {
  const double T = static_cast<double>(i1 - i0) * d.dt;
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d r = Eigen::Vector4d::Zero();
  Vec6 x;
  x << 0, 0, sigma * T, omega * T, 0, 0;
  sweep_model(d, i0, i1, T, x, [&](std::size_t i, double tau, double ec, double es, double, double) {
    if (d.w[i] == 0) return;
    const Eigen::Vector4d j(ec, es, 1.0, tau);
    A.selfadjointView<Eigen::Upper>().rankUpdate(j);
    r += j * d.y[i];
  });
  A = A.selfadjointView<Eigen::Upper>();
  const Eigen::Vector4d c = A.ldlt().solve(r);
  Params p;
  p.a = c[0];
  p.b = c[1];
  p.sigma = sigma;
  p.omega = omega;
  p.c0 = c[2];
  p.c1 = c[3] / T;
  return p;
}

struct FitOutcome {
  Params p;
  int iterations = 0;
  bool ok = false;
};

// LM on [i0, i1) from p, growing the window by 4x from `first` samples (continuation: a long,
// lightly damped record is fitted first on its start, where the FFT's frequency is close enough
// to converge, and each longer window starts from the previous solution).
FitOutcome fit_window(const Data& d, std::size_t i0, std::size_t i1, Params p, std::size_t first) {
  FitOutcome out;
  std::size_t W = std::max<std::size_t>(first, 16);
  while (true) {
    const std::size_t len = std::min(W, i1 - i0);
    const std::size_t e = i0 + len;
    const double T = static_cast<double>(len) * d.dt;
    DecayFunctor fn(d, i0, e, T);
    Eigen::LevenbergMarquardt<DecayFunctor> lm(fn);
    lm.setXtol(1e-13);
    lm.setFtol(1e-13);
    lm.setMaxfev(600);
    Eigen::VectorXd x = to_x(p, T);
    lm.minimize(x);
    out.iterations += static_cast<int>(lm.iterations());
    if (!x.allFinite()) return out;
    p = from_x(x, T);
    if (e == i1) break;
    W *= 4;
    if (W >= (i1 - i0) * 2 / 3) W = i1 - i0;  // avoid a last stage only slightly longer
  }
  out.p = p;
  out.ok = std::isfinite(p.sigma) && std::isfinite(p.omega);
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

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

std::string fmt_hz(double f) { return fmt::format("{:.6g} Hz", f); }

}  // namespace

bool IdentifyResult::has_estimate() const { return std::isfinite(natural_frequency_hz) && std::isfinite(damping_ratio); }

double IdentifyResult::model(double t) const {
  if (!has_estimate()) return kNaN;
  const double tau = t - start_time_s;
  return amplitude_m * std::exp(-decay_rate_1_s * tau) * std::cos(2 * kPi * damped_frequency_hz * tau + phase_rad) +
         offset_m + drift_m_s * tau;
}

IdentifyResult identify_free_decay(const UniformSignal& rec, const IdentifyOptions& opt) {
  const std::string origin = rec.origin.empty() ? "recording" : rec.origin;
  const std::size_t n = rec.values.size();
  const double dt = rec.time_step_s;
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError(origin, format_value(dt), "time step must be > 0");
  if (n < 64)
    throw InputError(origin, fmt::format("{} samples", n),
                     "is too short: at least 64 samples are needed (record longer or sample faster)");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(rec.values[i]))
      throw InputError(origin, format_value(rec.values[i]), fmt::format("sample {} is not finite", i + 1));
  const double fs = 1 / dt;
  const double t0 = rec.start_time_s;
  auto time_of = [&](double i) { return t0 + i * dt; };


  // Outliers: samples outside the record's central range [q_0.5%, q_99.5%] widened by three times
  // its width W on either side. A free decay never leaves its own range by 3 W; a single absurd
  // sample (a transmission error, -1e300) would otherwise set the scale and the spectrum. They are
  // replaced by the line between their good neighbours for the spectral steps and left out of the
  // fit (weight 0), and the result names them.
  std::vector<double> z = rec.values;
  std::vector<std::size_t> outliers;
  {
    const double q_lo = percentile(z, 0.005), q_hi = percentile(z, 0.995), W = q_hi - q_lo;
    for (std::size_t i = 0; i < n; ++i)
      if (z[i] < q_lo - 3 * W || z[i] > q_hi + 3 * W) outliers.push_back(i);
    std::vector<bool> bad(n, false);
    for (std::size_t i : outliers) bad[i] = true;
    for (std::size_t i : outliers) {
      std::size_t a = i, b = i;
      while (a > 0 && bad[a]) --a;
      while (b + 1 < n && bad[b]) ++b;
      const double za = bad[a] ? z[b] : rec.values[a], zb = bad[b] ? za : rec.values[b];
      z[i] = a == b ? za : za + (zb - za) * static_cast<double>(i - a) / static_cast<double>(b - a);
    }
  }

  // Scaled data: y = (z - median) / max|z - median|.
  Data d;
  d.dt = dt;
  const double zref = percentile(z, 0.5);
  double S = 0;
  for (double v : z) S = std::max(S, std::abs(v - zref));
  if (!(S > 0))
    throw InputError(origin, format_value(zref), "is a flat signal (all samples equal): nothing to analyse");
  d.y.resize(n);
  for (std::size_t i = 0; i < n; ++i) d.y[i] = (z[i] - zref) / S;

  // Clipping: runs of >= 2 equal samples at the record's maximum or minimum (a saturated sensor).
  d.w.assign(n, 1.0);
  {
    const auto [lo, hi] = std::minmax_element(d.y.begin(), d.y.end());
    const double vlo = *lo, vhi = *hi;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      for (double lim : {vlo, vhi})
        if (d.y[i] == lim && d.y[i + 1] == lim) d.w[i] = d.w[i + 1] = 0;
    }
  }
  for (std::size_t i : outliers) d.w[i] = 0;
  const double clip_lo = zref + S * *std::min_element(d.y.begin(), d.y.end());
  const double clip_hi = zref + S * *std::max_element(d.y.begin(), d.y.end());

  // Step 1: a first frequency from the strongest frame of the spectrogram of the first differences
  // (differencing removes offset, drift and the slow contact segment; the frame localises a decay
  // that fills only part of the record).
  double f1 = kNaN, f1_raw = kNaN;
  {
    std::vector<double> dy(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) dy[i] = d.y[i + 1] - d.y[i];
    std::size_t L = 64;
    while (L * 2 <= std::min<std::size_t>(4096, (n - 1) / 4)) L *= 2;
    L = std::min(L, n - 1);
    StftOptions so;
    so.segment_length = L;
    so.overlap = 0.5;
    const Spectrogram sg = spectrogram(dy, dt, 0, so);
    // Score a^2 / (median over frames of that bin): the median is the noise floor at that frequency
    // when most frames hold noise (differencing tilts it towards Nyquist), and a^2 keeps the score of
    // a decay that fills the whole record led by its amplitude. The raw maximum is the fallback, and
    // the second candidate when the two disagree (see the end of identify_free_decay).
    std::vector<double> floor_k(sg.bins, 0.0), col(sg.frames);
    for (std::size_t k = 0; k < sg.bins; ++k) {
      for (std::size_t f = 0; f < sg.frames; ++f) col[f] = sg.at(f, k);
      floor_k[k] = percentile(col, 0.5);
    }
    double top = 0;
    for (double v : sg.amplitude) top = std::max(top, v);
    double best = -1, best_raw = -1;
    std::size_t best_frame = 0, raw_frame = 0, best_bin = 2, raw_bin = 2;
    for (std::size_t f = 0; f < sg.frames; ++f)
      for (std::size_t k = 2; k < sg.bins; ++k) {
        const double a = sg.at(f, k), score = a * a / (floor_k[k] + 1e-12 * top);
        if (score > best) { best = score; best_frame = f; best_bin = k; }
        if (a > best_raw) { best_raw = a; raw_frame = f; raw_bin = k; }
      }
    const std::size_t hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(static_cast<double>(L) * 0.5)));
    auto refine = [&](std::size_t frame, std::size_t bin) {
      SpectrumOptions o;
      o.window = Window::hann;
      o.zero_padding = 4;
      o.min_frequency_hz = (static_cast<double>(bin) - 1.5) * fs / static_cast<double>(L);
      o.max_frequency_hz = (static_cast<double>(bin) + 1.5) * fs / static_cast<double>(L);
      return amplitude_spectrum(std::span<const double>(dy.data() + frame * hop, L), dt, o).dominant.frequency_hz;
    };
    f1 = refine(best_frame, best_bin);
    f1_raw = refine(raw_frame, raw_bin);
  }
  // Second estimate: the frame where the first differences vary most, and the Hann spectrum of the
  // signal itself there (its straight line removed): white noise stays white, where differencing
  // lifts it towards the Nyquist frequency.
  double f1b = kNaN;
  {
    std::size_t L = 64;
    while (L * 2 <= std::min<std::size_t>(4096, n / 4)) L *= 2;
    L = std::min(L, n);
    const std::size_t hop = std::max<std::size_t>(1, L / 2);
    double best = -1;
    std::size_t best_start = 0;
    for (std::size_t a = 0; a + L <= n; a += hop) {
      double s1 = 0, s2 = 0;
      for (std::size_t i = a + 1; i < a + L; ++i) {
        const double v = d.y[i] - d.y[i - 1];
        s1 += v;
        s2 += v * v;
      }
      const double var = s2 - s1 * s1 / static_cast<double>(L - 1);
      if (var > best) { best = var; best_start = a; }
    }
    std::vector<double> frame(d.y.begin() + static_cast<std::ptrdiff_t>(best_start),
                              d.y.begin() + static_cast<std::ptrdiff_t>(best_start + L));
    const double slope = (frame.back() - frame.front()) / static_cast<double>(L - 1);
    for (std::size_t i = 0; i < L; ++i) frame[i] -= slope * static_cast<double>(i);
    SpectrumOptions o;
    o.window = Window::hann;
    o.zero_padding = 4;
    o.min_frequency_hz = 2.5 * fs / static_cast<double>(L);
    f1b = amplitude_spectrum(frame, dt, o).dominant.frequency_hz;
  }
  // Steps 2-7 from a first frequency f1.
  auto analyse = [&](double f1) -> IdentifyResult {
    IdentifyResult res;
    res.sample_rate_hz = fs;
    if (!(f1 > 0) || !std::isfinite(f1)) {
      res.status = Status::no_oscillation;
      res.message = "no oscillation found in the recording: check that it holds a free decay after a release "
                    "and that the sampling rate is at least 5x the natural frequency";
      return res;
    }

    // Step 2-3: envelope of the band-passed analytic signal; release, maximum and end of the decay.
    const std::vector<double> env = band_envelope(d.y, dt, f1);
    std::size_t i_max = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (d.w[i] > 0 && env[i] > env[i_max]) i_max = i;
    const double e_max = env[i_max];
    const double e_floor = percentile(env, 0.1);
    std::size_t i_r50 = i_max;
    while (i_r50 > 0 && env[i_r50 - 1] >= 0.5 * e_max) --i_r50;
    std::size_t i_end = i_max;
    while (i_end < n && env[i_end] >= std::max(3 * e_floor, 1e-12 * e_max)) ++i_end;
    const double cycle = fs / f1;  // samples per cycle
    const std::size_t cyc = static_cast<std::size_t>(std::ceil(cycle));
    std::size_t i_s = std::min(i_r50 + cyc, n - 1);
    if (std::isfinite(opt.release_time_s)) {
      const double idx = std::ceil((opt.release_time_s - t0) / dt - 1e-9);
      if (!(idx >= 0 && idx < static_cast<double>(n) - 16))
        throw InputError("--release", format_quantity(opt.release_time_s, Quantity::time),
                         "is outside the recording (or leaves fewer than 16 samples)");
      i_s = static_cast<std::size_t>(idx);
    }
    if (std::isfinite(opt.end_time_s)) {
      const double idx = std::floor((opt.end_time_s - t0) / dt + 1e-9) + 1;
      if (!(idx > static_cast<double>(i_s) + 16 && idx <= static_cast<double>(n) + 1))
        throw InputError("--end", format_quantity(opt.end_time_s, Quantity::time),
                         "must lie inside the recording, at least 16 samples after the release");
      i_end = std::min(n, static_cast<std::size_t>(idx));
    }
    i_end = std::max(i_end, std::min(n, i_s + 4 * cyc + 16));
    if (i_end > n) i_end = n;
    if (i_end <= i_s + 16) i_end = std::min(n, i_s + 64);

    // Step 4: damped frequency from the FFT of the decay (rectangular window: the decay is its own
    // taper), zero-padded, interpolated peak near f1.
    double f_fft = f1;
    {
      // At most the decay's first 2^16 samples: the LM continuation starts on 20 cycles, so this
      // start needs far less than their resolution; the FFT length is a power of two >= 4x the segment.
      const std::size_t len = std::min<std::size_t>(i_end - i_s, 65536);
      if (len >= 16) {
        std::vector<double> seg(d.y.begin() + static_cast<std::ptrdiff_t>(i_s), d.y.begin() + static_cast<std::ptrdiff_t>(i_s + len));
        std::size_t nfft = 4096;
        while (nfft < 4 * len) nfft *= 2;
        SpectrumOptions o;
        o.window = Window::rectangular;
        o.zero_padding = static_cast<double>(nfft) / static_cast<double>(len);
        o.min_frequency_hz = f1 / 2;
        o.max_frequency_hz = 2 * f1;
        const auto sp = amplitude_spectrum(seg, dt, o);
        if (std::isfinite(sp.dominant.frequency_hz) && sp.dominant.frequency_hz > 0) f_fft = sp.dominant.frequency_hz;
      }
    }
    res.fft_frequency_hz = f_fft;

    // Step 5: decay rate from the log-envelope, ln E = ln B - sigma t, weighted by E^2 (the log's
    // noise is ~ noise/E), away from the edges (one cycle) and above the noise floor.
    double sigma0 = kNaN;
    {
      double sw = 0, st = 0, sl = 0, stt = 0, stl = 0;
      std::size_t cnt = 0;
      const std::size_t a = std::min(i_end, i_s + cyc), b = i_end > cyc ? i_end - cyc : 0;
      for (std::size_t i = a; i < b; ++i) {
        if (d.w[i] == 0 || !(env[i] > 3 * e_floor) || !(env[i] > 0)) continue;
        const double wgt = env[i] * env[i], t = static_cast<double>(i - i_s) * dt, l = std::log(env[i]);
        sw += wgt; st += wgt * t; sl += wgt * l; stt += wgt * t * t; stl += wgt * t * l;
        ++cnt;
      }
      const double den = sw * stt - st * st;
      if (cnt >= 4 && den > 0) sigma0 = -(sw * stl - st * sl) / den;
    }
    const double omega0 = 2 * kPi * f_fft;
    if (std::isfinite(sigma0) && sigma0 > 0) {
      res.envelope_decay_rate_1_s = sigma0;
      res.envelope_damping_ratio = sigma0 / std::hypot(sigma0, omega0);
    }
    if (!(sigma0 > 0) || !std::isfinite(sigma0)) sigma0 = 0.02 * omega0;
    sigma0 = std::min(sigma0, 0.5 * omega0);

    // Step 6: Levenberg-Marquardt, then refine the release (walk back while the data follow the
    // model) and the end (where the model's envelope falls to a tenth of the noise), refit.
    const std::size_t first = std::max<std::size_t>(32, static_cast<std::size_t>(std::ceil(20 * cycle)));
    // The release is searched with fits of the decay's start only (at most 8x the first window), so
    // a long record is fitted in full only once the start is settled, and again only if the end moves.
    const std::size_t w_rel = 8 * first;
    bool settled = std::isfinite(opt.release_time_s);
    auto fit_end = [&] { return settled ? i_end : std::min(i_end, i_s + w_rel); };
    Params p = linear_start(d, i_s, std::min(i_end, i_s + first), sigma0, omega0);
    FitOutcome fit = fit_window(d, i_s, fit_end(), p, first);
    int iterations = fit.iterations;
    bool release_in_record = false, ends_in_noise = false, release_clipped = false;
    double release_time = settled ? opt.release_time_s : kNaN;
    for (int round = 0; round < 16 && fit.ok; ++round) {
      p = fit.p;
      const std::size_t e_fit = fit_end();
      const double Tw = static_cast<double>(e_fit - i_s) * dt;
      const Vec6 xw = to_x(p, Tw);
      const Normal nm = accumulate(d, i_s, e_fit, Tw, xw);
      const double s2_res = nm.ff / std::max(1.0, nm.m - 6);
      const double s_res = std::sqrt(s2_res);
      std::size_t new_s = i_s, new_end = i_end;
      if (!settled) {
        // A sample before the window belongs to the decay while it is within 5 standard deviations
        // of the model's prediction there; the prediction's variance s^2 + j C j^T (C = s^2 N^{-1})
        // grows as the model is extrapolated back (e^{+sigma |tau|}).
        Mat6 Rw, Cx = Mat6::Zero();
        Vec6 dsw;
        if (cholesky_upper(nm.N, Rw, dsw)) {
          const Mat6 Ri = Rw.triangularView<Eigen::Upper>().solve(Mat6::Identity());
          Cx = s2_res * Ri * Ri.transpose();
        }
        std::size_t j = i_s;
        bool stopped = false;
        while (j > 0) {
          const std::size_t i = j - 1;
          const double tau = (static_cast<double>(i) - static_cast<double>(i_s)) * dt;
          const double tx = tau / Tw, e = std::exp(-xw[2] * tx), c = std::cos(xw[3] * tx), sn = std::sin(xw[3] * tx);
          const double osc = e * (xw[0] * c + xw[1] * sn);
          Vec6 jr;
          jr << e * c, e * sn, -tx * osc, tx * e * (xw[1] * c - xw[0] * sn), 1.0, tx;
          // The window grows by at most half a cycle per round and is refitted, so the prediction
          // sharpens as it grows.
          const double thr = 5 * std::sqrt(s2_res + std::max(0.0, jr.dot(Cx * jr))) + 1e-9;
          if (d.w[i] == 0 || std::abs(d.y[i] - eval_model(p, tau)) > thr) {
          stopped = true;
          release_clipped = d.w[i] == 0;
          break;
        }
          --j;
          if (i_s - j >= std::max<std::size_t>(1, cyc / 2)) break;
        }
        const bool limited = !stopped && j > 0;
        release_in_record = stopped;
        if (limited) {
          new_s = j;  // more to check in the next round
          release_in_record = true;
        } else if (stopped) {
          // Release from rest: the model's stationary point nearest to the first sample that fits,
          //   d/dt e^{-sigma tau} cos(omega tau + phi) = 0  <=>  omega tau + phi = -atan(sigma/omega) + k pi.
          const double phi = std::atan2(-p.b, p.a);
          const double tau_j = (static_cast<double>(j) - static_cast<double>(i_s)) * dt;
          const double base = -std::atan(p.sigma / p.omega) - phi;
          const double k = std::round((p.omega * tau_j - base) / kPi);
          double tau_r = (base + k * kPi) / p.omega;
          if (std::abs(tau_r - tau_j) > 0.5 * kPi / p.omega) tau_r = tau_j;
          release_time = time_of(static_cast<double>(i_s)) + tau_r;
          const double idx = std::ceil((release_time - t0) / dt - 1e-9);
          new_s = static_cast<std::size_t>(std::clamp(idx, static_cast<double>(j), static_cast<double>(i_s + cyc)));
        } else {
          new_s = 0;
          release_time = t0;
        }
        if (new_s == i_s) {
          // The start is settled: fit the whole decay from the start's solution.
          settled = true;
          fit = fit_window(d, i_s, i_end, p, e_fit - i_s);
          iterations += fit.iterations;
          continue;
        }
      }
      if (settled && !std::isfinite(opt.end_time_s)) {
        const double B = std::hypot(p.a, p.b) * std::exp(-p.sigma * (static_cast<double>(new_s) - static_cast<double>(i_s)) * dt);
        double tau_end = s_res > 0 && p.sigma > 0 ? std::log(std::max(B / (0.1 * s_res), 1.0)) / p.sigma : INFINITY;
        const double idx = static_cast<double>(new_s) + std::ceil(tau_end / dt);
        ends_in_noise = idx < static_cast<double>(n);
        new_end = ends_in_noise ? static_cast<std::size_t>(idx) : n;
        new_end = std::max(new_end, std::min(n, new_s + 64));
      }
      const double len_old = static_cast<double>(i_end - i_s);
      const bool moved_start = new_s != i_s;
      const bool moved_end = std::abs(static_cast<double>(new_end) - static_cast<double>(i_end)) > 0.05 * len_old;
      if (!moved_start && !moved_end) break;
      p = shift_origin(p, (static_cast<double>(new_s) - static_cast<double>(i_s)) * dt);
      const std::size_t old_fit = e_fit - i_s;
      i_s = new_s;
      i_end = new_end;
      const std::size_t grow_from = std::min(old_fit, fit_end() - i_s);
      fit = fit_window(d, i_s, fit_end(), p, std::max<std::size_t>(grow_from, 32));
      iterations += fit.iterations;
    }
    if (!settled && fit.ok) {  // rounds exhausted while the start still moved: fit the whole decay
      fit = fit_window(d, i_s, i_end, fit.p, fit_end() - i_s);
      iterations += fit.iterations;
    }
    res.iterations = iterations;

    DecaySegment& seg = res.segment;
    seg.start_index = i_s;
    seg.end_index = i_end;
    seg.start_time_s = time_of(static_cast<double>(i_s));
    seg.end_time_s = time_of(static_cast<double>(i_end - 1));
    seg.release_in_record = release_in_record || (settled && opt.release_time_s > time_of(0.0) + 0.5 * dt);
    seg.ends_in_noise = ends_in_noise;
    seg.release_time_s = std::isfinite(release_time) ? release_time : seg.start_time_s;
    for (std::size_t i = i_s; i < i_end; ++i) seg.clipped_samples += d.w[i] == 0;
    for (std::size_t i : outliers) seg.clipped_samples -= (i >= i_s && i < i_end && d.w[i] == 0) ? 1 : 0;
    seg.outlier_samples = outliers.size();
    res.start_time_s = seg.start_time_s;

    // Saturation: when more than half of the decay window sits at the record's extreme values, or too
    // few samples are left to carry the six-parameter model (30, and 4 per cycle), the "fit" would
    // only return its starting values (a decay clipped throughout, a square wave).
    {
      const std::size_t window = i_end - i_s, unclipped = window - std::min(window, seg.clipped_samples);
      const double cycles = std::isfinite(f1) ? f1 * static_cast<double>(window) * dt : 0.0;
      if (seg.clipped_samples > 0 &&
          (2 * seg.clipped_samples > window || static_cast<double>(unclipped) < std::max(30.0, 4 * cycles))) {
        IdentifyResult sat;
        sat.status = Status::saturated;
        sat.segment = seg;
        sat.sample_rate_hz = fs;
        sat.iterations = iterations;
        sat.message = fmt::format(
            "the recording is saturated: {} of the {} samples from {} to {} sit in runs at the record's extreme values "
            "({} and {}: the sensor's range was exceeded), leaving {} usable samples, too few to fit the decay. Release "
            "from a smaller deflection or widen the sensor's range.",
            seg.clipped_samples, window, format_quantity(seg.start_time_s, Quantity::time),
            format_quantity(seg.end_time_s, Quantity::time), format_quantity(clip_lo, Quantity::length),
            format_quantity(clip_hi, Quantity::length), unclipped);
        return sat;
      }
    }

    if (!fit.ok) {
      res.status = Status::no_oscillation;
      res.message = "no free oscillation could be fitted: check that the recording holds a release followed by a "
                    "free decay, and that the sampling rate is at least 5x the natural frequency";
      return res;
    }
    p = fit.p;

    // Step 7: statistics. Covariance of x = [a, b, s, w, c0, c1]: C = s^2 (J^T J)^{-1},
    // s^2 = SSR / (m - 6); s = sigma T and w = omega T.
    const double T = static_cast<double>(i_end - i_s) * dt;
    const Vec6 x = to_x(p, T);
    const Normal nm = accumulate(d, i_s, i_end, T, x);
    const double dof = std::max(1.0, nm.m - 6);
    const double s2 = nm.ff / dof;
    Mat6 R;
    Vec6 ds;
    Mat6 C = Mat6::Constant(kNaN);
    if (cholesky_upper(nm.N, R, ds)) {
      const Mat6 Rinv = R.triangularView<Eigen::Upper>().solve(Mat6::Identity());
      C = s2 * Rinv * Rinv.transpose();
    }
    // SSR of offset + drift alone over the same window: the oscillation's detection statistic.
    double ssr_null;
    {
      Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
      Eigen::Vector2d r = Eigen::Vector2d::Zero();
      double yy = 0;
      for (std::size_t i = i_s; i < i_end; ++i) {
        if (d.w[i] == 0) continue;
        const double tau = static_cast<double>(i - i_s) * dt / T;
        const Eigen::Vector2d j(1.0, tau);
        A += j * j.transpose();
        r += j * d.y[i];
        yy += d.y[i] * d.y[i];
      }
      const Eigen::Vector2d c = A.ldlt().solve(r);
      ssr_null = std::max(0.0, yy - c.dot(r));
    }
    res.detection_statistic = s2 > 0 ? (ssr_null - nm.ff) / s2 : INFINITY;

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
    res.quality_factor = 1 / (2 * xi);
    res.quality_factor_uncertainty = res.damping_ratio_uncertainty / (2 * xi * xi);
    res.amplitude_m = B;
    res.phase_rad = std::atan2(-p.b, p.a);
    res.offset_m = zref + S * p.c0;
    res.drift_m_s = S * p.c1;
    res.residual_rms_m = S * std::sqrt(nm.ff / std::max(1.0, nm.m));
    res.snr_db = res.residual_rms_m > 0 ? 20 * std::log10(B / res.residual_rms_m) : INFINITY;
    res.samples_used = static_cast<std::size_t>(nm.m);
    res.cycles_used = res.damped_frequency_hz * static_cast<double>(i_end - i_s) * dt;

    // A release the user gave is stated as given (the record before it is left out, whatever it holds),
    // never as "already under way at the start" (that reads as if the record began mid-decay).
    const double record_start = time_of(0.0);
    std::string given_release;
    if (settled)
      given_release = opt.release_time_s > record_start + 0.5 * dt
                          ? fmt::format("release given at {}: the {} of record before it are left out (contact)",
                                        format_quantity(opt.release_time_s, Quantity::time),
                                        format_quantity(opt.release_time_s - record_start, Quantity::time))
                          : fmt::format("release given at {}, the start of the record",
                                        format_quantity(opt.release_time_s, Quantity::time));
    seg.description = fmt::format(
        "{}; free decay fitted from {} to {} ({} samples, {:.1f} cycles){}{}",
        settled ? given_release
        : release_in_record
            ? (release_clipped ? fmt::format("the release is clipped: it lies at or before {} (the end of a clipped run)",
                                             format_quantity(seg.release_time_s, Quantity::time))
                               : fmt::format("release at {} after a contact segment",
                                             format_quantity(seg.release_time_s, Quantity::time)))
                          : "the decay is already under way at the start of the record",
        format_quantity(seg.start_time_s, Quantity::time), format_quantity(seg.end_time_s, Quantity::time), res.samples_used,
        res.cycles_used, ends_in_noise ? ", where it sinks into the noise" : ", up to the end of the record",
        seg.clipped_samples ? fmt::format("; {} clipped samples left out", seg.clipped_samples) : std::string());
    if (!outliers.empty())
      seg.description += fmt::format(
          "; {} outlier sample{} left out (outside the record's range by more than 3x its width), the first at {} "
          "(sample {}, {})",
          outliers.size(), outliers.size() == 1 ? "" : "s", format_quantity(time_of(static_cast<double>(outliers[0])), Quantity::time),
          outliers[0] + 1, format_quantity(rec.values[outliers[0]], Quantity::length));

    const double oversampling = fs / res.natural_frequency_hz;
    std::string sampling_note;
    if (oversampling < 5)
      sampling_note = fmt::format(" The sampling rate is only {:.3g}x f_n: record at >= 5x f_n ({} or more).", oversampling,
                                  fmt_hz(5 * res.natural_frequency_hz));

    const bool finite = res.has_estimate() && std::isfinite(res.natural_frequency_uncertainty_hz) &&
                        std::isfinite(res.damping_ratio_uncertainty);
    // An oscillation at or beyond the Nyquist frequency is an alias (at omega dt = 2 pi the model's
    // samples are a pure exponential): no valid fit from this start.
    const bool aliased = omega * dt > 0.9 * kPi;
    if (aliased) res.detection_statistic = -1;
    if (!finite || !(omega > 0) || aliased || res.detection_statistic < 50) {
      res.status = Status::no_oscillation;
      res.message = fmt::format(
          "no free oscillation stands out of the noise (detection statistic {:.3g} < 50): check that the recording "
          "holds a release followed by a free decay, that the column is the probe's output, and that the sampling rate "
          "is at least 5x the natural frequency.{}",
          res.detection_statistic, sampling_note);
      const double keep_release = seg.release_time_s;
      IdentifyResult empty;
      empty.status = res.status;
      empty.message = res.message;
      empty.segment = seg;
      empty.segment.release_time_s = keep_release;
      empty.sample_rate_hz = fs;
      empty.fft_frequency_hz = res.fft_frequency_hz;
      empty.detection_statistic = res.detection_statistic;
      empty.iterations = iterations;
      return empty;
    }
    if (xi > opt.max_damping_ratio) {
      res.status = Status::overdamped;
      res.message = fmt::format(
          "damping ratio {:.3g} > {:.3g}: the free decay shows too little oscillation to identify the probe reliably. "
          "Identify it from a frequency response (sine sweep) or a step response instead, and enter the model with "
          "modal values (f_n, xi) in a probe file.",
          xi, opt.max_damping_ratio);
    } else if (!(xi > 2 * res.damping_ratio_uncertainty)) {
      // A probe model needs xi > 0 (docs/design.md section 1); an estimate within two standard
      // uncertainties of zero (or below it) does not tell a free decay from a sustained oscillation.
      res.status = Status::no_decay;
      res.message = fmt::format(
          "the oscillation at {} does not decay measurably over the fitted {} (xi = {:.3g} ± {:.2g}, standard uncertainty, not above "
          "twice its uncertainty): a free decay must fall visibly within the record. Check that the probe was "
          "released, not driven, and record longer after the release.",
          fmt_hz(res.natural_frequency_hz), format_quantity(res.segment.end_time_s - res.segment.start_time_s, Quantity::time),
          xi, res.damping_ratio_uncertainty);
    } else if (res.snr_db < opt.min_snr_db) {
      res.status = Status::low_snr;
      res.message = fmt::format(
          "signal-to-noise ratio {:.3g} dB < {:.3g} dB: the estimates are not trustworthy. Release from a larger "
          "deflection, shield or filter the sensor, or average several releases.{}",
          res.snr_db, opt.min_snr_db, sampling_note);
    } else if (res.cycles_used < opt.min_cycles) {
      res.status = Status::too_few_cycles;
      res.message = fmt::format(
          "only {:.2g} cycles of free decay are usable (< {:.3g}): record longer after the release{}.{}",
          res.cycles_used, opt.min_cycles,
          ends_in_noise ? ", or reduce the noise so that more of the decay stands out of it" : "", sampling_note);
    } else {
      res.status = Status::ok;
      res.message = fmt::format("identified f_n = {} ± {:.2g} Hz, xi = {:.5g} ± {:.2g} (standard uncertainties, k = 1) from {:.1f} cycles at {:.1f} dB SNR.{}",
                                fmt_hz(res.natural_frequency_hz), res.natural_frequency_uncertainty_hz, xi,
                                res.damping_ratio_uncertainty, res.cycles_used, res.snr_db, sampling_note);
    }
    return res;
  };

  // A heavily damped, noisy decay in a long record can hide from the first estimate; if nothing
  // stands out, try the others (raw spectrogram maximum, spectrum of the most agitated frame) and
  // keep the outcome with the larger detection statistic.
  IdentifyResult best = analyse(f1);
  std::vector<double> tried = {f1};
  // The score's floor (a bin's median over frames) is no floor when the decay fills half the frames
  // or more: a heavily damped decay in a short record (xi = 0.2 sampled at 5x f_n: ~180 samples,
  // 4 frames). The score is then a ratio of frames, alike in every bin, and its maximum may lie far
  // below the decay's frequency; from there the fit can still converge, but on a wrong segment
  // (a release found cycles late, or the contact segment fitted as an overdamped return). So when
  // the raw maximum disagrees, it is analysed too, and the outcome that explains more of the
  // recording (the larger detection statistic) is kept.
  if (best.status != Status::no_oscillation && std::isfinite(f1_raw) && std::abs(f1_raw / f1 - 1) >= 0.02) {
    tried.push_back(f1_raw);
    IdentifyResult other = analyse(f1_raw);
    if (other.status != Status::no_oscillation && other.detection_statistic > best.detection_statistic)
      best = std::move(other);
  }
  // Last: a start well below every oscillation in the record; an overdamped return is fitted from
  // there with a small w_d and a large xi (and pure noise still shows nothing).
  const double f_low = 3 / (static_cast<double>(n) * dt);
  for (double alt : {f1_raw, f1b, f_low}) {
    if (best.status != Status::no_oscillation || !std::isfinite(alt)) break;
    bool seen = false;
    for (double f : tried) seen = seen || std::abs(alt / f - 1) < 0.02;
    if (seen) continue;
    tried.push_back(alt);
    IdentifyResult other = analyse(alt);
    const double a = std::isfinite(best.detection_statistic) ? best.detection_statistic : -1;
    const double b = std::isfinite(other.detection_statistic) ? other.detection_statistic : -1;
    if (other.status != Status::no_oscillation || b > a) best = std::move(other);
  }
  return best;
}

Probe identified_probe(const IdentifyResult& r, const std::string& name) {
  if (r.status != Status::ok || !r.has_estimate())
    throw InputError("identification", to_string(r.status), "gives no probe model: " + r.message);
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

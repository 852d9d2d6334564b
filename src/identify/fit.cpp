// Step 4 of identify_free_decay: fit and refinement. The paper's starting values (FFT peak and
// log-envelope), Levenberg-Marquardt of all six parameters on the raw samples, and the refinement
// of the window: the release walked back while the data follow the model, the end moved to where
// the model sinks into the noise, refitted each time.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "identify/steps.hpp"
#include "scanbound/spectrum.hpp"

namespace scanbound::detail::identify {

namespace {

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

// Damped frequency from the FFT of the decay (rectangular window: the decay is its own taper),
// zero-padded, interpolated peak within [f1/2, 2 f1]; f1 if it finds none.
double decay_fft_frequency(const Recording& r, const SegmentGuess& g, double f1) {
  // At most the decay's first 2^16 samples: the LM continuation starts on 20 cycles, so this
  // start needs far less than their resolution; the FFT length is a power of two >= 4x the segment.
  const std::size_t len = std::min<std::size_t>(g.i_end - g.i_s, 65536);
  if (len < 16) return f1;
  std::vector<double> seg(r.d.y.begin() + static_cast<std::ptrdiff_t>(g.i_s),
                          r.d.y.begin() + static_cast<std::ptrdiff_t>(g.i_s + len));
  std::size_t nfft = 4096;
  while (nfft < 4 * len) nfft *= 2;
  SpectrumOptions o;
  o.window = Window::rectangular;
  o.zero_padding = static_cast<double>(nfft) / static_cast<double>(len);
  o.min_frequency_hz = f1 / 2;
  o.max_frequency_hz = 2 * f1;
  const auto sp = amplitude_spectrum(seg, r.dt, o);
  if (std::isfinite(sp.dominant.frequency_hz) && sp.dominant.frequency_hz > 0) return sp.dominant.frequency_hz;
  return f1;
}

// Decay rate from the log-envelope, ln E = ln B - sigma t, a line fitted with weights E^2 (the log's
// noise is ~ noise/E), away from the edges (one cycle) and above the noise floor (3x):
//   sigma = -(sum w sum w t l - sum w t sum w l) / (sum w sum w t^2 - (sum w t)^2),  l = ln E.
// NaN with fewer than 4 samples.
double envelope_decay_rate(const Recording& r, const SegmentGuess& g) {
  const auto& d = r.d;
  const auto& env = g.env;
  double sw = 0, st = 0, sl = 0, stt = 0, stl = 0;
  std::size_t cnt = 0;
  const std::size_t a = std::min(g.i_end, g.i_s + g.cyc), b = g.i_end > g.cyc ? g.i_end - g.cyc : 0;
  for (std::size_t i = a; i < b; ++i) {
    if (d.w[i] == 0 || !(env[i] > 3 * g.e_floor) || !(env[i] > 0)) continue;
    const double wgt = env[i] * env[i], t = static_cast<double>(i - g.i_s) * r.dt, l = std::log(env[i]);
    sw += wgt; st += wgt * t; sl += wgt * l; stt += wgt * t * t; stl += wgt * t * l;
    ++cnt;
  }
  const double den = sw * stt - st * st;
  return cnt >= 4 && den > 0 ? -(sw * stl - st * sl) / den : kNaN;
}

// The start walked back: a sample before the window belongs to the decay while it is within 5
// standard deviations of the model's prediction there; the prediction's variance s^2 + j C j^T
// (C = s^2 N^{-1}) grows as the model is extrapolated back (e^{+sigma |tau|}). The window grows by
// at most half a cycle per round and is refitted, so the prediction sharpens as it grows. Where the
// walk stops at a sample that does not fit, the release is the model's stationary point nearest to
// the first sample that fits (released from rest); where it reaches the record's start, the decay
// was under way there. Returns the new start; sets st's release fields.
std::size_t walk_back_release(const Recording& r, const Params& p, double Tw, double s2_res, const Mat6& N,
                              std::size_t cyc, Refinement& st) {
  const auto& d = r.d;
  const std::size_t i_s = st.i_s;
  const Vec6 xw = to_x(p, Tw);
  const Mat6 Cx = covariance(N, s2_res, Mat6::Zero());
  std::size_t j = i_s;
  bool stopped = false;
  while (j > 0) {
    const std::size_t i = j - 1;
    const double tau = (static_cast<double>(i) - static_cast<double>(i_s)) * r.dt;
    const double tx = tau / Tw, e = std::exp(-xw[2] * tx), c = std::cos(xw[3] * tx), sn = std::sin(xw[3] * tx);
    const double osc = e * (xw[0] * c + xw[1] * sn);
    Vec6 jr;
    jr << e * c, e * sn, -tx * osc, tx * e * (xw[1] * c - xw[0] * sn), 1.0, tx;
    const double thr = 5 * std::sqrt(s2_res + std::max(0.0, jr.dot(Cx * jr))) + 1e-9;
    if (d.w[i] == 0 || std::abs(d.y[i] - eval_model(p, tau)) > thr) {
      stopped = true;
      st.release_clipped = d.w[i] == 0;
      break;
    }
    --j;
    if (i_s - j >= std::max<std::size_t>(1, cyc / 2)) break;
  }
  const bool limited = !stopped && j > 0;
  st.release_in_record = stopped;
  if (limited) {
    st.release_in_record = true;
    return j;  // more to check in the next round
  }
  if (!stopped) {
    st.release_time_s = r.t0;
    return 0;
  }
  // Release from rest: the model's stationary point nearest to the first sample that fits,
  //   d/dt e^{-sigma tau} cos(omega tau + phi) = 0  <=>  omega tau + phi = -atan(sigma/omega) + k pi.
  const double phi = std::atan2(-p.b, p.a);
  const double tau_j = (static_cast<double>(j) - static_cast<double>(i_s)) * r.dt;
  const double base = -std::atan(p.sigma / p.omega) - phi;
  const double k = std::round((p.omega * tau_j - base) / kPi);
  double tau_r = (base + k * kPi) / p.omega;
  if (std::abs(tau_r - tau_j) > 0.5 * kPi / p.omega) tau_r = tau_j;
  st.release_time_s = r.time_of(static_cast<double>(i_s)) + tau_r;
  const double idx = std::ceil((st.release_time_s - r.t0) / r.dt - 1e-9);
  return static_cast<std::size_t>(std::clamp(idx, static_cast<double>(j), static_cast<double>(i_s + cyc)));
}

// The end where the model's envelope B e^{-sigma tau} falls to a tenth of the residual RMS s:
//   tau_end = ln(max(B / (0.1 s), 1)) / sigma  after the start new_s
// (the record's end if that is later; at least 64 samples). Sets ends_in_noise.
std::size_t noise_end(const Recording& r, const Params& p, std::size_t i_s, std::size_t new_s, double s_res,
                      bool& ends_in_noise) {
  const std::size_t n = r.n;
  const double B = std::hypot(p.a, p.b) * std::exp(-p.sigma * (static_cast<double>(new_s) - static_cast<double>(i_s)) * r.dt);
  double tau_end = s_res > 0 && p.sigma > 0 ? std::log(std::max(B / (0.1 * s_res), 1.0)) / p.sigma : INFINITY;
  const double idx = static_cast<double>(new_s) + std::ceil(tau_end / r.dt);
  ends_in_noise = idx < static_cast<double>(n);
  std::size_t new_end = ends_in_noise ? static_cast<std::size_t>(idx) : n;
  return std::max(new_end, std::min(n, new_s + 64));
}

}  // namespace

StartValues starting_values(const Recording& r, const SegmentGuess& g, double f1) {
  StartValues sv;
  sv.fft_frequency_hz = decay_fft_frequency(r, g, f1);
  double sigma0 = envelope_decay_rate(r, g);
  sv.omega0 = 2 * kPi * sv.fft_frequency_hz;
  if (std::isfinite(sigma0) && sigma0 > 0) {
    sv.envelope_decay_rate_1_s = sigma0;
    sv.envelope_damping_ratio = sigma0 / std::hypot(sigma0, sv.omega0);
  }
  // Without a usable envelope rate the fit starts from xi = 0.02; never above xi ~ 0.45.
  if (!(sigma0 > 0) || !std::isfinite(sigma0)) sigma0 = 0.02 * sv.omega0;
  sv.sigma0 = std::min(sigma0, 0.5 * sv.omega0);
  return sv;
}

Refinement fit_and_refine(const Recording& r, const IdentifyOptions& opt, const SegmentGuess& g, const StartValues& sv) {
  const auto& d = r.d;
  Refinement st;
  st.i_s = g.i_s;
  st.i_end = g.i_end;
  st.settled = opt.release_time_s.has_value();
  st.release_time_s = st.settled ? *opt.release_time_s : kNaN;
  const std::size_t first = std::max<std::size_t>(32, static_cast<std::size_t>(std::ceil(20 * g.cycle)));
  // The release is searched with fits of the decay's start only (at most 8x the first window), so
  // a long record is fitted in full only once the start is settled, and again only if the end moves.
  const std::size_t w_rel = 8 * first;
  auto fit_end = [&] { return st.settled ? st.i_end : std::min(st.i_end, st.i_s + w_rel); };
  auto refit = [&](const Params& from, std::size_t end, std::size_t grow_from) {
    st.fit = fit_window(d, st.i_s, end, from, grow_from);
    st.iterations += st.fit.iterations;
  };
  refit(linear_start(d, st.i_s, std::min(st.i_end, st.i_s + first), sv.sigma0, sv.omega0), fit_end(), first);
  for (int round = 0; round < 16 && st.fit.ok; ++round) {
    const Params p = st.fit.p;
    const std::size_t e_fit = fit_end();
    const double Tw = static_cast<double>(e_fit - st.i_s) * r.dt;
    const Normal nm = accumulate(d, st.i_s, e_fit, Tw, to_x(p, Tw));
    const double s2_res = nm.ff / std::max(1.0, nm.m - 6);
    std::size_t new_s = st.i_s, new_end = st.i_end;
    if (!st.settled) {
      new_s = walk_back_release(r, p, Tw, s2_res, nm.N, g.cyc, st);
      if (new_s == st.i_s) {
        // The start is settled: fit the whole decay from the start's solution.
        st.settled = true;
        refit(p, st.i_end, e_fit - st.i_s);
        continue;
      }
    }
    if (st.settled && !opt.end_time_s) new_end = noise_end(r, p, st.i_s, new_s, std::sqrt(s2_res), st.ends_in_noise);
    const double len_old = static_cast<double>(st.i_end - st.i_s);
    const bool moved_start = new_s != st.i_s;
    const bool moved_end = std::abs(static_cast<double>(new_end) - static_cast<double>(st.i_end)) > 0.05 * len_old;
    if (!moved_start && !moved_end) break;
    const Params shifted = shift_origin(p, (static_cast<double>(new_s) - static_cast<double>(st.i_s)) * r.dt);
    const std::size_t old_fit = e_fit - st.i_s;
    st.i_s = new_s;
    st.i_end = new_end;
    refit(shifted, fit_end(), std::max<std::size_t>(std::min(old_fit, fit_end() - st.i_s), 32));
  }
  // Rounds exhausted while the start still moved: fit the whole decay.
  if (!st.settled && st.fit.ok) refit(st.fit.p, st.i_end, fit_end() - st.i_s);
  return st;
}

}  // namespace scanbound::detail::identify

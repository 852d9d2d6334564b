// Dynamic compensation (docs/compensation.md): a regularized inverse of H(s) = w_n^2/(s^2 + 2 xi w_n s + w_n^2).
#include "scanbound/compensate.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "detail/fft.hpp"
#include "scanbound/error.hpp"
#include "scanbound/units.hpp"

namespace scanbound {
namespace {

using cd = std::complex<double>;

// Median of chi-squared with one degree of freedom: the odd extension's transform is purely
// imaginary, so a white-noise bin's |Y_k|^2 / (m sigma^2) has this distribution.
constexpr double chi2_1_median = 0.454936423119572;
constexpr double band_snr = 10.0;  // the signal band ends where the smoothed periodogram is 10x the floor

// H(j w) for given w_n, xi (not the Probe: the model-error runs perturb them).
cd response(double wn, double xi, double w) {
  const cd s(0, w);
  return wn * wn / (s * s + 2 * xi * wn * s + wn * wn);
}

// The record prepared for the frequency domain: y = a + b t + r(t) with r(0) = r(T) = 0, and r's
// odd extension r_ext = [r_0 .. r_{n-1}, -r_{n-2} .. -r_1] of period m = 2(n-1). The extension is
// continuous with a continuous first derivative at both ends (odd derivatives are even about the
// reflection points), so the periodic transform sees no jump and no kink; only the record's second
// derivative at an end, where it is not zero, is discontinuous (docs/compensation.md, "End effects").
struct Spectrum {
  std::size_t n = 0, m = 0;
  double dt = 0, a = 0, b = 0;
  std::vector<cd> y;         // Y_k, k = 0..m/2 (the rest by Hermitian symmetry)
  std::vector<double> power; // |Y_k|^2, k = 0..m/2
};

Spectrum prepare(const UniformSignal& s) {
  Spectrum sp;
  sp.n = s.values.size();
  sp.m = 2 * (sp.n - 1);
  sp.dt = s.time_step_s;
  const double T = sp.dt * double(sp.n - 1);
  sp.a = s.values.front();
  sp.b = (s.values.back() - s.values.front()) / T;
  detail::RealBuffer ext(sp.m);
  for (std::size_t j = 0; j < sp.n; ++j) ext[j] = s.values[j] - (sp.a + sp.b * sp.dt * double(j));
  ext[0] = 0;
  ext[sp.n - 1] = 0;
  for (std::size_t j = 1; j + 1 < sp.n; ++j) ext[sp.m - j] = -ext[j];
  detail::ComplexBuffer Y(sp.m / 2 + 1);
  detail::rfft(sp.m, ext.data(), Y.data());
  sp.y.assign(Y.data(), Y.data() + sp.m / 2 + 1);
  sp.power.resize(sp.y.size());
  for (std::size_t k = 0; k < sp.y.size(); ++k) sp.power[k] = std::norm(sp.y[k]);
  return sp;
}

// sigma^2 = median(|Y_k|^2 over the upper half of the band) / (0.45494 m).
double noise_variance(const Spectrum& sp) {
  std::vector<double> upper(sp.power.begin() + std::ptrdiff_t(sp.power.size() / 2), sp.power.end());
  auto mid = upper.begin() + std::ptrdiff_t(upper.size() / 2);
  std::nth_element(upper.begin(), mid, upper.end());
  return *mid / (chi2_1_median * double(sp.m));
}

// f_s: the highest bin whose moving mean of the periodogram over 2h+1 bins (h = max(4, bins/200))
// exceeds 10 m sigma^2 (10x the white-noise floor). Returns the bin index; `found` false if that bin is
// in the upper half of the band (the floor estimate then contains signal) or there is no noise.
std::size_t band_edge_bin(const Spectrum& sp, double sigma2, bool& found) {
  const std::size_t bins = sp.power.size();
  const std::size_t h = std::max<std::size_t>(4, bins / 200);
  std::vector<double> cum(bins + 1, 0.0);
  for (std::size_t k = 0; k < bins; ++k) cum[k + 1] = cum[k] + sp.power[k];
  const double floor = band_snr * double(sp.m) * sigma2;
  std::size_t edge = 0;
  bool any = false;
  for (std::size_t k = 0; k < bins; ++k) {
    const std::size_t lo = k >= h ? k - h : 0, hi = std::min(bins - 1, k + h);
    const double mean = (cum[hi + 1] - cum[lo]) / double(hi - lo + 1);
    if (mean > floor) { edge = k; any = true; }
  }
  if (!any) edge = 1;
  found = sigma2 > 0 && edge < bins / 2;
  if (!found) edge = bins - 1;
  return edge;
}

// Back to the time domain: x_j = (1/m) sum_k X_k e^{+2 pi i j k/m}, for j < n, from the half spectrum.
std::vector<double> inverse_half(const Spectrum& sp, const std::vector<cd>& half) {
  detail::ComplexBuffer full(sp.m);
  for (std::size_t k = 0; k <= sp.m / 2; ++k) full[k] = half[k];
  for (std::size_t k = sp.m / 2 + 1; k < sp.m; ++k) full[k] = std::conj(half[sp.m - k]);
  detail::cfft(sp.m, full.data(), full.data(), +1);
  std::vector<double> out(sp.n);
  for (std::size_t j = 0; j < sp.n; ++j) out[j] = full[j].real() / double(sp.m);
  return out;
}

struct Estimate {
  std::vector<double> z, residual, variance;  // variance of the noise part [m^2] per sample
};

// Tikhonov / Wiener inverse: Z_k = conj(H_k) R_k / (|H_k|^2 + lambda_k), lambda_k = lambda (w_k/w_s)^4 (a
// weight rising as w^4: the Wiener filter of a signal prior S_z ~ w^-4, the stationary form of the RTS
// smoother below; a constant lambda = |H(w_s)|^2 >= 1 would bias all content below resonance by
// lambda/(|H|^2 + lambda), up to half of it, when f_s < sqrt(2) f_n), on the odd extension, then the
// line added back through 1/H exactly: 1/H = 1 + (2 xi/w_n) s + s^2/w_n^2 maps a + b t to
// a + b t + 2 xi b / w_n. Residual: Y - H Z = R lambda_k/(|H|^2 + lambda_k) (the line is matched exactly).
// Noise: white noise of variance sigma^2 through the filter W = conj(H)/(|H|^2 + lambda_k) has
// variance sigma^2 (1/m) sum_k |W_k|^2 (stationary approximation; the reflection at the ends is
// neglected).
Estimate wiener(const Spectrum& sp, double wn, double xi, double lambda, double sigma2, double ws) {
  std::vector<cd> z(sp.y.size()), res(sp.y.size());
  double gain2 = 0;
  for (std::size_t k = 0; k < sp.y.size(); ++k) {
    const double w = 2 * std::numbers::pi * double(k) / (double(sp.m) * sp.dt);
    const cd H = response(wn, xi, w);
    const double rw = w / ws, lam = lambda * rw * rw * rw * rw;  // lambda (w/w_s)^4
    const double d = std::norm(H) + lam;
    z[k] = std::conj(H) * sp.y[k] / d;
    res[k] = sp.y[k] * (lam / d);
    const double g = std::norm(H) / (d * d);
    gain2 += (k == 0 || 2 * k == sp.m) ? g : 2 * g;
  }
  Estimate e;
  e.z = inverse_half(sp, z);
  e.residual = inverse_half(sp, res);
  const double lag = 2 * xi / wn;
  for (std::size_t j = 0; j < sp.n; ++j) e.z[j] += sp.a + sp.b * (sp.dt * double(j) + lag);
  e.variance.assign(sp.n, sigma2 * gain2 / double(sp.m));
  return e;
}

// Kalman filter + Rauch-Tung-Striebel smoother. State (all in metres) x = [y, y'/w_n, z, z'/w_n]:
//   y'' = w_n^2 (z - y) - 2 xi w_n y',   z'' = white noise of spectral density q [m^2/s^3]
//   => dx/dt = A x + G w,  A = [[0, w_n, 0, 0], [-w_n, -2 xi w_n, w_n, 0], [0, 0, 0, w_n], [0, 0, 0, 0]],
//      G = [0, 0, 0, 1/w_n]^T;  measurement y_k = x_0 + v_k, var(v) = sigma^2.
// Exact discretization (Van Loan): E = exp([[-A, G q G^T], [0, A^T]] dt), Phi = E22^T, Q_d = Phi E12
// (Eigen's MatrixFunctions exp). The prior z'' white makes the smoother the Wiener filter of
// lambda(w) = sigma^2 dt w^4 / q; q = sigma^2 dt w_s^4 / lambda matches it to the Tikhonov weight at
// the band edge w_s.
Estimate rts(const UniformSignal& s, double wn, double xi, double lambda, double sigma2, double ws) {
  using M4 = Eigen::Matrix4d;
  using V4 = Eigen::Vector4d;
  const std::size_t n = s.values.size();
  const double dt = s.time_step_s;
  const double R = std::max(sigma2, 1e-30);
  const double q = R * dt * std::pow(ws, 4) / lambda;
  M4 A = M4::Zero();
  A(0, 1) = wn;
  A(1, 0) = -wn;
  A(1, 1) = -2 * xi * wn;
  A(1, 2) = wn;
  A(2, 3) = wn;
  Eigen::Matrix<double, 8, 8> vl = Eigen::Matrix<double, 8, 8>::Zero();
  vl.topLeftCorner<4, 4>() = -A * dt;
  vl(3, 7) = q / (wn * wn) * dt;  // G q G^T: only the (3, 3) entry
  vl.bottomRightCorner<4, 4>() = A.transpose() * dt;
  const Eigen::Matrix<double, 8, 8> E = vl.exp();
  const M4 phi = E.bottomRightCorner<4, 4>().transpose();
  M4 Qd = phi * E.topRightCorner<4, 4>();
  Qd = 0.5 * (Qd + Qd.transpose());

  // Forward pass, from a diffuse start about the first sample.
  double span = 0;
  for (double v : s.values) span = std::max(span, std::abs(v - s.values.front()));
  const double p0 = 10 * span + 10 * std::sqrt(R) + 1e-12;
  std::vector<V4> xf(n), xp(n);
  std::vector<M4> Pf(n), Pp(n);
  V4 x(s.values.front(), 0, s.values.front(), 0);
  M4 P = M4::Identity() * p0 * p0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) {
      x = phi * x;
      P = phi * P * phi.transpose() + Qd;
    }
    xp[k] = x;
    Pp[k] = P;
    const double S = P(0, 0) + R;
    const V4 K = P.col(0) / S;
    x += K * (s.values[k] - x(0));
    M4 IKH = M4::Identity();
    IKH.col(0) -= K;
    P = IKH * P * IKH.transpose() + K * R * K.transpose();  // Joseph form
    xf[k] = x;
    Pf[k] = P;
  }
  // Backward pass: C_k = Pf_k Phi^T Pp_{k+1}^{-1}, x_k = xf_k + C_k (x_{k+1} - xp_{k+1}),
  // P_k = Pf_k + C_k (P_{k+1} - Pp_{k+1}) C_k^T.
  Estimate e;
  e.z.resize(n);
  e.residual.resize(n);
  e.variance.resize(n);
  V4 xs = xf[n - 1];
  M4 Ps = Pf[n - 1];
  for (std::size_t k = n; k-- > 0;) {
    if (k + 1 < n) {
      const M4 C = Pf[k] * phi.transpose() * Pp[k + 1].inverse();
      xs = xf[k] + C * (xs - xp[k + 1]);
      Ps = Pf[k] + C * (Ps - Pp[k + 1]) * C.transpose();
    }
    e.z[k] = xs(2);
    e.residual[k] = s.values[k] - xs(0);
    e.variance[k] = std::max(Ps(2, 2), 0.0);
  }
  return e;
}

void validate(const UniformSignal& s, const CompensationInput& in) {
  if (s.values.size() < 64)
    throw InputError("indicated", fmt::format("{} samples", s.values.size()), "needs at least 64 samples");
  if (!(s.time_step_s > 0) || !std::isfinite(s.time_step_s))
    throw InputError("UniformSignal.time_step_s", fmt::format("{}", s.time_step_s), "must be > 0 and finite");
  for (std::size_t i = 0; i < s.values.size(); ++i)
    if (!std::isfinite(s.values[i]))
      throw InputError("indicated", fmt::format("sample {}", i), "must be finite");
  if (in.lambda && !(*in.lambda > 0 && std::isfinite(*in.lambda)))
    throw InputError("CompensationInput.lambda", fmt::format("{}", *in.lambda), "must be > 0 and finite");
  if (in.noise_rms_m && !(*in.noise_rms_m > 0 && std::isfinite(*in.noise_rms_m)))
    throw InputError("CompensationInput.noise_rms_m", fmt::format("{}", *in.noise_rms_m), "must be > 0 and finite");
  if (!(in.coverage_factor > 0 && std::isfinite(in.coverage_factor)))
    throw InputError("CompensationInput.coverage_factor", fmt::format("{}", in.coverage_factor), "must be > 0 and finite");
}

}  // namespace

const char* to_string(CompensationMethod m) { return m == CompensationMethod::rts ? "rts" : "wiener"; }

CompensationMethod parse_compensation_method(const std::string& text, const std::string& parameter) {
  if (text == "wiener" || text == "tikhonov") return CompensationMethod::wiener;
  if (text == "rts" || text == "smoother") return CompensationMethod::rts;
  throw InputError(parameter, text, "must be wiener or rts");
}

const char* to_string(CompensationStatus s) {
  return s == CompensationStatus::ok ? "ok" : "noise_floor_not_found";
}

double estimate_noise_rms(const UniformSignal& indicated) {
  validate(indicated, {});
  return std::sqrt(noise_variance(prepare(indicated)));
}

CompensationResult compensate(const Probe& p, const UniformSignal& indicated, const CompensationInput& in) {
  validate(p);
  validate(indicated, in);
  const Spectrum sp = prepare(indicated);
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;

  // Step 1: the noise floor and the signal band edge f_s.
  const double sigma2 = in.noise_rms_m ? *in.noise_rms_m * *in.noise_rms_m : noise_variance(sp);
  bool found = false;
  const std::size_t edge_bin = band_edge_bin(sp, sigma2, found);
  const double fs = double(edge_bin) / (double(sp.m) * sp.dt);
  const double ws = 2 * std::numbers::pi * fs;

  // Step 2: lambda = min(1, |H(j w_s)|^2) at the band edge (the weight at w is lambda (w/w_s)^4): the
  // inverse follows 1/H up to f_s and rolls off above it, where the record holds noise only. Near or
  // below resonance |H(w_s)| >= 1 and its square (up to 1/(4 xi^2) at resonance) would take a share
  // lambda (w/w_s)^4 / |H(w)|^2 of the content below f_s away; 1 is where the roll-off starts at f_s there.
  const double lambda = in.lambda ? *in.lambda : std::min(1.0, std::norm(response(wn, xi, ws)));

  // Step 3: the estimate, and the same with the model moved by its standard uncertainty.
  auto run = [&](double w, double x) {
    return in.method == CompensationMethod::rts ? rts(indicated, w, x, lambda, sigma2, ws)
                                                : wiener(sp, w, x, lambda, sigma2, ws);
  };
  const Estimate est = run(wn, xi);
  std::vector<double> model_var(sp.n, 0.0);
  if (p.uncertainty) {
    const double uf = p.uncertainty->natural_frequency_hz, ux = p.uncertainty->damping_ratio;
    if (std::isfinite(uf) && uf > 0) {
      const Estimate d = run(wn + 2 * std::numbers::pi * uf, xi);
      for (std::size_t j = 0; j < sp.n; ++j) model_var[j] += std::pow(d.z[j] - est.z[j], 2);
    }
    if (std::isfinite(ux) && ux > 0) {
      const Estimate d = run(wn, xi + ux);
      for (std::size_t j = 0; j < sp.n; ++j) model_var[j] += std::pow(d.z[j] - est.z[j], 2);
    }
  }

  // Step 4: the result; the interior excludes 1/f_s at each end.
  CompensationResult r;
  r.method = in.method;
  r.lambda = lambda;
  r.noise_rms_m = std::sqrt(sigma2);
  r.signal_band_hz = fs;
  r.coverage_factor = in.coverage_factor;
  r.edge_samples = std::min<std::size_t>(sp.n / 4, std::size_t(std::ceil(1.0 / (fs * sp.dt))));
  r.z_m = est.z;
  r.residual_m = est.residual;
  r.band_m.resize(sp.n);
  double ss = 0;
  for (std::size_t j = 0; j < sp.n; ++j) {
    r.band_m[j] = in.coverage_factor * std::sqrt(est.variance[j] + model_var[j]);
    ss += est.residual[j] * est.residual[j];
    if (j >= r.edge_samples && j + r.edge_samples < sp.n) r.max_abs_band_m = std::max(r.max_abs_band_m, r.band_m[j]);
  }
  r.rms_residual_m = std::sqrt(ss / double(sp.n));
  r.status = found ? CompensationStatus::ok : CompensationStatus::noise_floor_not_found;
  r.message = found ? fmt::format("noise floor {:.3g} m RMS; signal band up to {:.4g} Hz; lambda {:.3g}",
                                  r.noise_rms_m, fs, lambda)
                    : "the record's content reaches the upper half of its band or it has no noise: the noise "
                      "floor could not be separated from the signal, so the Nyquist frequency was taken as the "
                      "band edge; sample faster, or give CompensationInput.noise_rms_m and CompensationInput.lambda";
  require_finite(FiniteCheck("CompensationResult",
                             [&] {
                               double largest = 0;
                               for (double v : indicated.values) largest = std::max(largest, std::abs(v));
                               return fmt::format(
                                   "the record of {} samples at dt = {:g} s whose largest |value| is {} (probe {})",
                                   indicated.values.size(), indicated.time_step_s,
                                   format_quantity(largest, Quantity::length), p.name);
                             }),
                 r);
  return r;
}

void require_finite(const FiniteCheck& check, const CompensationResult& r) {
  check("lambda", r.lambda)("noise_rms_m", r.noise_rms_m)("signal_band_hz", r.signal_band_hz)(
      "coverage_factor", r.coverage_factor)("max_abs_band_m", r.max_abs_band_m)("rms_residual_m", r.rms_residual_m);
  check.series("z_m", r.z_m).series("band_m", r.band_m).series("residual_m", r.residual_m);
}

}  // namespace scanbound

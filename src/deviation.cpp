#include "scanbound/deviation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "detail/huge_pages.hpp"
#include "detail/parallel.hpp"
#include "scanbound/error.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {
constexpr double two_pi = 2 * std::numbers::pi;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

// With r = w/w_n, q = r^2 and D = |1 - r^2 + 2 j xi r|^2 = (1 - q)^2 + 4 xi^2 q:
//   |H| - 1     = (1 - D) / (sqrt(D) (1 + sqrt(D))),  1 - D = q (2 - q - 4 xi^2)   (no cancellation)
//   |H - 1|     = r sqrt(r^2 + 4 xi^2) / sqrt(D)
//   |H e^{j theta} - 1| = |e^{j theta} - (1 - r^2 + 2 j xi r)| / sqrt(D),  theta = w tau = 2 xi r
// q, D and sqrt(D) are computed once per r (Den) and shared by the three measures, so that a curve
// point costs one sqrt(D) and the single-measure functions give bit-identical values to the curve.
struct Den {
  double q, D, sD;  // r^2, |1 - r^2 + 2 j xi r|^2, sqrt(D)
};
inline Den den(double xi, double r) {
  const double q = r * r;
  const double D = (1 - q) * (1 - q) + 4 * xi * xi * q;
  return {q, D, std::sqrt(D)};
}
inline double rel_amplitude(double xi, const Den& d) {
  return d.q * (2 - d.q - 4 * xi * xi) / (d.sD * (1 + d.sD));
}
inline double rel_form(double xi, double r, const Den& d) { return r * std::sqrt(d.q + 4 * xi * xi) / d.sD; }
// sin h and cos h for |h| <= 1/2 by their Taylor series to h^17 / h^18 (remainders below 2e-20 and
// 3e-22 there: exact to rounding), a third of the cost of sincos on a curve's inner loop.
inline void small_sincos(double h, double& s, double& c) {
  const double h2 = h * h;
  s = h * (1 - h2 / 6 * (1 - h2 / 20 * (1 - h2 / 42 * (1 - h2 / 72 * (1 - h2 / 110 * (1 - h2 / 156 * (1 - h2 / 210 * (1 - h2 / 272))))))));
  c = 1 - h2 / 2 * (1 - h2 / 12 * (1 - h2 / 30 * (1 - h2 / 56 * (1 - h2 / 90 * (1 - h2 / 132 * (1 - h2 / 182 * (1 - h2 / 240 * (1 - h2 / 306))))))));
}
inline double rel_form_lag(double xi, double r, const Den& d) {
  const double th = 2 * xi * r;
  // Re: cos(th) - 1 + r^2 = r^2 - 2 sin^2(th/2);  Im: sin(th) - 2 xi r = sin(th) - th, with
  // sin(th) = 2 sin(th/2) cos(th/2) (one sincos instead of two sines).
  const double h = 0.5 * th;
  double s, c;
  if (std::fabs(h) <= 0.5) {
    small_sincos(h, s, c);
  } else {
    s = std::sin(h);
    c = std::cos(h);
  }
  const double re = d.q - 2 * s * s;
  double im;
  if (std::fabs(th) < 1e-2) {
    const double t2 = th * th;
    im = -th * t2 / 6 * (1 - t2 / 20 * (1 - t2 / 42));
  } else {
    im = 2 * s * c - th;
  }
  // |re|, |im| <= q + 2: re^2 + im^2 overflows only where D does, so no need for hypot's scaling.
  return std::sqrt(re * re + im * im) / d.sD;
}
double rel_amplitude(double xi, double r) { return rel_amplitude(xi, den(xi, r)); }
double rel_form(double xi, double r) { return rel_form(xi, r, den(xi, r)); }
double rel_form_lag(double xi, double r) { return rel_form_lag(xi, r, den(xi, r)); }
double rel_measure(DeviationMeasure m, double xi, double r) {
  switch (m) {
    case DeviationMeasure::amplitude: return rel_amplitude(xi, r);
    case DeviationMeasure::form: return rel_form(xi, r);
    case DeviationMeasure::form_lag: return rel_form_lag(xi, r);
  }
  return nan;
}

// Bisection for the root of a function that is < 0 at lo and >= 0 at hi, to machine precision.
template <class F>
double bisect(F&& f, double lo, double hi) {
  for (int i = 0; i < 400; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (f(mid) >= 0 ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

const char* to_string(AllowableStatus s) {
  switch (s) {
    case AllowableStatus::ok: return "ok";
    case AllowableStatus::unbounded: return "unbounded";
  }
  return "?";
}

double steady_deviation(const Probe& p, DeviationMeasure m, double A, double w) {
  return A * rel_measure(m, p.damping_ratio, w / p.natural_frequency_rad_s);
}

double resonance_velocity(const Probe& p, double spacing_m) {
  const auto c = characteristics(p);
  return c.resonance_frequency_hz * spacing_m;  // NaN when there is no peak
}

AllowableVelocity allowable_velocity(const Probe& p, DeviationMeasure m, double A, double l, double tol) {
  validate(p);
  require_positive(A, Quantity::length, "amplitude_m");
  require_positive(l, Quantity::length, "spacing_m");
  require_positive(tol, Quantity::length, "tolerance_m");
  const double xi = p.damping_ratio;
  const double T = tol / A;
  const double v_per_r = l * p.natural_frequency_rad_s / two_pi;  // v = r w_n l / (2 pi)
  auto g = [&](double r) { return std::fabs(rel_measure(m, xi, r)) - T; };
  AllowableVelocity out;
  auto found = [&](double r) {
    out.velocity_m_s = r * v_per_r;
    out.message = fmt::format("deviation reaches the tolerance at {} (f = {:.6g} Hz)",
                              format_quantity(out.velocity_m_s, Quantity::velocity),
                              r * p.natural_frequency_rad_s / two_pi);
    return out;
  };
  auto unbounded = [&](const std::string& why) {
    out.status = AllowableStatus::unbounded;
    out.velocity_m_s = inf;
    out.message = why;
    return out;
  };
  // The deviation starts at 0 at r = 0 and rises monotonically up to r_star, where it is largest
  // (amplitude: the resonance peak r^2 = 1 - 2 xi^2 for xi < 1/sqrt 2; form: r^2 = (1 + sqrt(1 + 8 xi^2))/2,
  // from d/dq |H - 1|^2 ∝ 2q - 2q^2 + 4 xi^2); beyond it the amplitude deviation falls to -A (|.| then
  // rises again to A) and the form deviation falls to A. So the first crossing is in (0, r_star], or
  // for the amplitude measure beyond the peak where |H| = 1 - tol/A.
  if (m == DeviationMeasure::amplitude) {
    if (xi < std::numbers::sqrt2 / 2) {
      const double r_peak = std::sqrt(1 - 2 * xi * xi);
      if (g(r_peak) >= 0) return found(bisect(g, 0.0, r_peak));
    }
    // |H| decreasing from here: |dev| = A (1 - |H|) rises monotonically to A.
    if (T >= 1)
      return unbounded(fmt::format(
          "the amplitude deviation never exceeds {}: it is at most {} (at the resonance) and tends to -{} "
          "(the amplitude) beyond it",
          format_quantity(tol, Quantity::length),
          format_quantity(xi < std::numbers::sqrt2 / 2 ? A * (rel_amplitude(xi, std::sqrt(1 - 2 * xi * xi))) : 0.0, Quantity::length),
          format_quantity(A, Quantity::length)));
    double lo = xi < std::numbers::sqrt2 / 2 ? std::sqrt(1 - 2 * xi * xi) : 0.0, hi = std::max(1.0, 2 * lo);
    auto gd = [&](double r) { return -rel_amplitude(xi, r) - T; };  // in the falling branch dev < 0
    while (gd(hi) < 0) hi *= 2;
    return found(bisect(gd, lo, hi));
  }
  if (m == DeviationMeasure::form) {
    const double r_star = std::sqrt(0.5 * (1 + std::sqrt(1 + 8 * xi * xi)));
    if (g(r_star) >= 0) return found(bisect(g, 0.0, r_star));
    return unbounded(fmt::format("the form deviation never exceeds {} at any velocity (largest {})",
                                 format_quantity(tol, Quantity::length),
                                 format_quantity(A * rel_form(xi, r_star), Quantity::length)));
  }
  // form-lag: no monotone structure beyond low frequency (e^{j w tau} winds). Scan a logarithmic
  // grid (400 points per decade, and 1e-3 xi steps around resonance) for the first grid point at or
  // above the tolerance, then bisect between it and the previous one.
  double prev = 0.0;
  const double r_min = 1e-9, r_max = 1e4;
  const double step = std::pow(10.0, 1.0 / 400);
  for (double r = r_min; r <= r_max; r *= step) {
    double next = r * step;
    // refine near resonance where the peak width is ~xi
    double sub = (r > 0.5 && r < 2) ? std::max(1.0, std::ceil((next - r) / (1e-3 * xi))) : 1.0;
    sub = std::min(sub, 1e5);
    for (double j = 0; j < sub; ++j) {
      double rr = r + (next - r) * j / sub;
      if (g(rr) >= 0) return found(bisect(g, prev, rr));
      prev = rr;
    }
  }
  return unbounded(fmt::format("the lag-corrected form deviation stays below {} up to {}",
                               format_quantity(tol, Quantity::length),
                               format_quantity(r_max * v_per_r, Quantity::velocity)));
}

namespace {
// One point of the curve from w_n [rad/s] and xi (the curve's inner loop; curve_point is the same).
//   |H| = 1/sqrt(D),  arg H = -arg(1 - r^2 + 2 j xi r) = -atan2(2 xi r, 1 - r^2)
inline CurvePoint steady_point(double wn, double xi, double A, double l, double v) {
  const double w = two_pi * v / l;
  const double r = w / wn;
  const Den d = den(xi, r);
  CurvePoint c;
  c.velocity_m_s = v;
  c.frequency_hz = v / l;
  c.amplitude_m = A / d.sD;
  c.amplitude_deviation_m = A * rel_amplitude(xi, d);
  c.form_deviation_m = A * rel_form(xi, r, d);
  c.form_lag_deviation_m = A * rel_form_lag(xi, r, d);
  c.phase_rad = -std::atan2(2 * xi * r, 1 - d.q);
  return c;
}

// A point's values finite (finite.hpp): A = 1e307 m, or l = 1e-300 m that puts v/l at 1e297 Hz
// where |H| underflows and A|H| - A is 0 - A while the form's sqrt(q + 4 xi^2)/sD is inf/inf.
// Called on each point where it is computed, on the curve's threads (a serial pass over a 1e6-point
// curve afterwards was a quarter of its time); parallel_for rethrows the lowest index's error, the
// serial loop's.
void require_finite_point(const CurveInput& in, const CurvePoint& c) {
  if (all_finite({c.frequency_hz, c.amplitude_m, c.amplitude_deviation_m, c.form_deviation_m, c.form_lag_deviation_m,
                  c.phase_rad})) [[likely]]
    return;
  FiniteCheck("CurvePoint", [&] {
    return fmt::format("CurveInput.amplitude_m = {} and CurveInput.spacing_m = {} at the velocity {} ({:g} Hz)",
                       format_quantity(in.amplitude_m, Quantity::length), format_quantity(in.spacing_m, Quantity::length),
                       format_quantity(c.velocity_m_s, Quantity::velocity), c.frequency_hz);
  })("frequency_hz", c.frequency_hz)("amplitude_m", c.amplitude_m)("amplitude_deviation_m", c.amplitude_deviation_m)(
      "form_deviation_m", c.form_deviation_m)("form_lag_deviation_m", c.form_lag_deviation_m)("phase_rad", c.phase_rad);
}

}  // namespace

CurvePoint curve_point(const Probe& p, double A, double l, double v) {
  return steady_point(p.natural_frequency_rad_s, p.damping_ratio, A, l, v);
}

void validate(const CurveInput& in) {
  require_positive(in.amplitude_m, Quantity::length, "CurveInput.amplitude_m");
  require_positive(in.spacing_m, Quantity::length, "CurveInput.spacing_m");
  require_positive(in.velocity_min_m_s, Quantity::velocity, "CurveInput.velocity_min_m_s");
  require_positive(in.velocity_max_m_s, Quantity::velocity, "CurveInput.velocity_max_m_s");
  if (!(in.velocity_max_m_s > in.velocity_min_m_s))
    throw InputError("CurveInput.velocity_max_m_s", fmt::format("{:g}:{:g} m/s", in.velocity_min_m_s, in.velocity_max_m_s),
                     "must have the high end above the low end");
  if (in.points < 2) throw InputError("CurveInput.points", std::to_string(in.points), "must be >= 2");
  require_memory(static_cast<double>(in.points) * sizeof(CurvePoint), in.limits, "CurveInput.points",
                 std::to_string(in.points), "the curve's points",
                 fmt::format("give CurveInput.points <= {:.0f}",
                             std::floor(in.limits.max_memory_bytes / sizeof(CurvePoint))));
  require_positive(in.tolerance_m, Quantity::length, "CurveInput.tolerance_m");
}

CurveResult velocity_amplitude_curve(const Probe& p, const CurveInput& in) {
  validate(p);
  validate(in);
  CurveResult r;
  const std::size_t n = in.points;
  r.points.reserve(n);
  detail::advise_huge_pages(r.points.data(), n * sizeof(CurvePoint));
  const double dv = (in.velocity_max_m_s - in.velocity_min_m_s) / static_cast<double>(n - 1);
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  auto point = [&](std::size_t i) {
    return steady_point(wn, xi, in.amplitude_m, in.spacing_m, in.velocity_min_m_s + dv * static_cast<double>(i));
  };
  // The points are independent: a large curve is split over the threads in blocks of 2^16 points
  // (a point costs ~50 ns: one task per point would cost more than it computes). Every point is
  // computed by the same code whatever the split, so the result does not depend on it.
  constexpr std::size_t block = std::size_t{1} << 16;
  const std::size_t blocks = (n + block - 1) / block;
  r.points.resize(n);  // CurvePoint's constructor writes nothing: no serial zeroing
  detail::parallel_for(blocks, in.threads, [&](std::size_t b) {
    for (std::size_t i = b * block, e = std::min(n, i + block); i < e; ++i) {
      r.points[i] = point(i);
      require_finite_point(in, r.points[i]);
    }
  }, in.progress);
  r.resonance_velocity_m_s = resonance_velocity(p, in.spacing_m);
  r.allowable = allowable_velocity(p, in.measure, in.amplitude_m, in.spacing_m, in.tolerance_m);
  // Stages, clipped to the curve's range: I [v_min, v_allow], II [v_allow, v_res], III [v_res, v_max].
  const double lo = in.velocity_min_m_s, hi = in.velocity_max_m_s;
  const double va = std::clamp(r.allowable.velocity_m_s, lo, hi);
  const double vr = std::isnan(r.resonance_velocity_m_s) ? hi : std::clamp(r.resonance_velocity_m_s, lo, hi);
  if (va > lo) r.stages.push_back({1, lo, va});
  if (vr > va) r.stages.push_back({2, va, vr});
  if (hi > std::max(vr, va) && !std::isnan(r.resonance_velocity_m_s)) r.stages.push_back({3, std::max(vr, va), hi});
  return r;
}

namespace {
// z_m(t) of sine_response_from_rest with the constants of (p, A, w) computed once (transient_max
// evaluates it at every sample of a window).
//   Steady state y_ss = A|H| sin(w t + phi); the transient y_h cancels its initial value and slope:
//   y_h(0) = -A|H| sin(phi),  y_h'(0) = -A|H| w cos(phi), and
//   y_h = e^{-sigma t} [ y0 C(t) + (v0 + sigma y0) S(t) ] with
//   xi < 1: C = cos(w_d t), S = sin(w_d t)/w_d,  w_d = w_n sqrt(1 - xi^2)
//   xi = 1: C = 1,          S = t
//   xi > 1: C = cosh(mu t), S = sinh(mu t)/mu,   mu = w_n sqrt(xi^2 - 1)
struct FromRest {
  double A, w, wn, xi, g, phi, y0, v0, sigma, wd = 0, mu = 0;
  FromRest(const Probe& p, double A_, double w_) : A(A_), w(w_), wn(p.natural_frequency_rad_s), xi(p.damping_ratio) {
    const std::complex<double> H = frequency_response(p, w);
    g = std::abs(H);
    phi = std::arg(H);
    y0 = -A * g * std::sin(phi);
    v0 = -A * g * w * std::cos(phi);
    sigma = xi * wn;
    if (xi < 1) wd = wn * std::sqrt((1 - xi) * (1 + xi));
    if (xi > 1) mu = wn * std::sqrt((xi - 1) * (xi + 1));
  }
  double at(double t) const {
    double eC, eS;  // e^{-sigma t} C(t), e^{-sigma t} S(t)
    if (xi < 1) {
      const double decay = std::exp(-sigma * t);
      eC = decay * std::cos(wd * t);
      eS = decay * std::sin(wd * t) / wd;
    } else if (xi == 1) {
      const double decay = std::exp(-sigma * t);
      eC = decay;
      eS = decay * t;
    } else if (mu * t < 20) {
      const double decay = std::exp(-sigma * t);
      eC = decay * std::cosh(mu * t);
      eS = decay * std::sinh(mu * t) / mu;
    } else {
      // sigma - mu = w_n / (xi + sqrt(xi^2 - 1)) without cancellation.
      const double slow = std::exp(-wn / (xi + std::sqrt((xi - 1) * (xi + 1))) * t);
      const double fast = std::exp(-(sigma + mu) * t);
      eC = 0.5 * (slow + fast);
      eS = 0.5 * (slow - fast) / mu;
    }
    return A * g * std::sin(w * t + phi) + y0 * eC + (v0 + sigma * y0) * eS;
  }
};
}  // namespace

namespace {
// max of sin(theta) (or of |sin(theta)| when `magnitude`) over [theta0, theta1]: 1 if the interval holds
// a crest pi/2 + 2 pi k (for |sin|: pi/2 + pi k), else the larger end value.
double max_sin_between(double theta0, double theta1, bool magnitude) {
  const double period = magnitude ? std::numbers::pi : 2 * std::numbers::pi;
  if (theta1 - theta0 >= period) return 1;
  const double crest = std::numbers::pi / 2 + period * std::ceil((theta0 - std::numbers::pi / 2) / period);
  if (crest <= theta1) return 1;
  auto f = [&](double th) { return magnitude ? std::fabs(std::sin(th)) : std::sin(th); };
  return std::max(f(theta0), f(theta1));
}
}  // namespace

namespace {
// The sampled part of transient_max's window: its steps dt, [0, t_end] sampled and the window's end T.
//   The transient decays as e^{-sigma t} (sigma = xi w_n, the slower pole w_n (xi - sqrt(xi^2 - 1)) for
// xi > 1); after t_settle = 30/sigma (e^-30 = 1e-13 of it is left) z_m is the steady state
//   z_m = A|H| sin(w t + arg H),   z_m - z = A|H - 1| sin(w t + arg(H - 1)),
// whose maxima over [t_settle, T] are closed forms (max_sin_between). So only [0, min(T, t_settle)]
// is sampled: the work is bounded by the probe's decay, not by the length of a slow scan's period.
// (Also the cost estimate of transient_maxima's schedule: n_samples per velocity.)
struct TransientGrid {
  double w, T, dt, t_end, n_samples;
};
TransientGrid transient_grid(const Probe& p, double l, double v, int periods) {
  TransientGrid g;
  g.w = two_pi * v / l;
  g.T = periods * l / v;
  g.dt = std::min(two_pi / p.natural_frequency_rad_s, two_pi / g.w) / 400;
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  const double sigma = xi < 1 ? xi * wn : wn * (xi - std::sqrt(xi * xi - 1));
  g.t_end = std::min(g.T, 30 / sigma);
  g.n_samples = std::ceil(g.t_end / g.dt) + 1;
  return g;
}
}  // namespace

TransientMax transient_max(const Probe& p, double A, double l, double v, int periods) {
  validate(p);
  require_positive(A, Quantity::length, "amplitude_m");
  require_positive(l, Quantity::length, "spacing_m");
  require_positive(v, Quantity::velocity, "velocity_m_s");
  if (periods < 1) throw InputError("periods", std::to_string(periods), "must be >= 1");
  const auto [w, T, dt, t_end, n_samples] = transient_grid(p, l, v, periods);
  const double xi = p.damping_ratio;
  // Bounded work: 1e8 closed-form samples take a few seconds.
  constexpr double max_samples = 1e8;
  if (!(n_samples <= max_samples))
    throw InputError("velocity_m_s", format_quantity(v, Quantity::velocity),
                     fmt::format("needs about {:.3g} closed-form samples for the {} the start-up from rest takes to "
                                 "decay (xi = {:g}) at steps of {}, more than the limit {:.0e}: give fewer periods "
                                 "or a probe with more damping",
                                 n_samples, format_quantity(t_end, Quantity::time), xi, format_quantity(dt, Quantity::time),
                                 max_samples));
  const std::size_t n = static_cast<std::size_t>(n_samples);
  TransientMax out{-inf, 0, 0};
  const FromRest from_rest(p, A, w);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = std::min(t_end, dt * static_cast<double>(k));
    const double zm = from_rest.at(t);
    out.max_indicated_m = std::max(out.max_indicated_m, zm);
    out.form_deviation_m = std::max(out.form_deviation_m, std::fabs(zm - A * std::sin(w * t)));
  }
  if (T > t_end) {  // the rest of the window is the steady state
    const std::complex<double> H = frequency_response(p, w);
    const double phi = std::arg(H), psi = std::arg(H - 1.0);
    out.max_indicated_m =
        std::max(out.max_indicated_m, A * std::abs(H) * max_sin_between(w * t_end + phi, w * T + phi, false));
    out.form_deviation_m =
        std::max(out.form_deviation_m, A * std::abs(H - 1.0) * max_sin_between(w * t_end + psi, w * T + psi, true));
  }
  out.amplitude_deviation_m = out.max_indicated_m - A;
  return out;
}

std::vector<TransientMax> transient_maxima(const Probe& p, double A, double l, const std::vector<double>& velocities,
                                           int periods, unsigned threads, const ProgressCallback& progress) {
  // Each velocity's maximum is its own closed-form scan (transient_max): one task per velocity, each
  // written to its slot, so the threaded result is the serial one bit for bit. The velocities start
  // the most sampled first (transient_grid's n_samples; NaN for a bad input, started first).
  std::vector<double> samples(velocities.size());
  for (std::size_t i = 0; i < samples.size(); ++i)
    samples[i] = p.natural_frequency_rad_s > 0 && l > 0 && velocities[i] > 0 ? transient_grid(p, l, velocities[i], periods).n_samples
                                                                              : std::numeric_limits<double>::quiet_NaN();
  std::vector<TransientMax> out(velocities.size());
  detail::parallel_for_costliest_first(
      samples, threads, [&](std::size_t i) { out[i] = transient_max(p, A, l, velocities[i], periods); }, progress);
  return out;
}

double sine_response_from_rest(const Probe& p, double A, double w, double t) {
  validate(p);
  return FromRest(p, A, w).at(t);
}

}  // namespace scanbound

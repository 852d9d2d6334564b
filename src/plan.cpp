// Scan planning driver: grid, ISO smoothing, planning pass (src/detail/topp.cpp), exact verification
// with local tightening, baselines. The math of each step is written where it is implemented.
#include "scanbound/plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scanbound/filter.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

std::string q_len(double v) { return format_quantity(v, Quantity::length); }
std::string q_vel(double v) { return format_quantity(v, Quantity::velocity); }

void require_finite(double v, const std::string& parameter) {
  if (!std::isfinite(v)) throw InputError(parameter, format_value(v), "must be a finite number");
}

// Deviation measured along a simulated scan: max |e| and where.
struct Verified {
  double max_abs = 0, position = nan, duration = nan;
  std::vector<double> t, x, v, e;  // series (e = the chosen measure at t)
};

// form:     e(t) = z_m(t) - z(t)
// form-lag: e(t) = z_m(t + tau) - z(t), tau = 2 xi / w_n, z_m between samples linearly interpolated;
//           defined for t <= t_end - tau.
Verified verify_motion(const Probe& p, const Surface& s, const Motion& m, double length, DeviationMeasure meas,
                       bool keep, double time_step = 0) {
  SimulationOptions opt;
  opt.length_m = length;
  opt.keep_series = true;
  opt.time_step_s = time_step;
  SimulationResult r = simulate(p, s, m, opt);
  Verified out;
  out.duration = r.duration_s;
  auto& S = r.series;
  const std::size_t n = S.t.size();
  std::vector<double> e(n);
  std::size_t count = n;
  if (meas == DeviationMeasure::form_lag) {
    const double tau = group_delay(p), dt = r.time_step_s;
    count = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double tq = S.t[k] + tau;
      const double fpos = tq / dt;
      std::size_t j = static_cast<std::size_t>(fpos);
      if (j + 1 >= n) break;
      const double f = fpos - static_cast<double>(j);
      e[k] = S.z_m[j] + f * (S.z_m[j + 1] - S.z_m[j]) - S.z[k];
      ++count;
    }
    e.resize(count);
  } else {
    e = S.e;
  }
  double mx = -1;
  for (std::size_t k = 0; k < count; ++k)
    if (std::fabs(e[k]) > mx) {
      mx = std::fabs(e[k]);
      out.position = S.x[k];
    }
  out.max_abs = std::max(mx, 0.0);
  if (keep) {
    out.t = std::move(S.t);
    out.x = std::move(S.x);
    out.v = std::move(S.v);
    out.t.resize(count);
    out.x.resize(count);
    out.v.resize(count);
    out.e = std::move(e);
  }
  return out;
}

// Smallest |e| achievable at one knot under the local model for v^2 in [s_lo, s_hi], |a| <= a_max:
//   e = -(tau G r + k C r^2 + k G a),  r = v.  Over a, |e| >= max(0, |tau G r + k C r^2| - |k| G a_max);
//   over r, |tau G r + k C r^2| is smallest at an end of [r_lo, r_hi] or at its root r = -tau G/(k C).
double smallest_knot_deviation(double tau, double k, double g, double c, double s_lo, double s_hi, double amax) {
  const double G = std::fabs(g), C = g < 0 ? -c : c;
  auto f = [&](double r) { return std::max(0.0, std::fabs(tau * G * r + k * C * r * r) - std::fabs(k) * G * amax); };
  const double rlo = std::sqrt(s_lo), rhi = std::sqrt(s_hi);
  double best = std::min(f(rlo), f(rhi));
  if (k * C != 0) {
    const double root = -tau * G / (k * C);
    if (root > rlo && root < rhi) best = std::min(best, f(root));
  }
  return best;
}

// Velocity table motion from knots in surface coordinates.
Motion table_from(const std::vector<double>& x, const std::vector<double>& v) {
  std::vector<double> xr(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) xr[i] = x[i] - x.front();
  return table_motion(std::move(xr), v);
}


}  // namespace

const char* to_string(VerifyAgainst v) {
  switch (v) {
    case VerifyAgainst::automatic: return "automatic";
    case VerifyAgainst::profile: return "profile";
    case VerifyAgainst::tip_envelope: return "tip-envelope";
    case VerifyAgainst::mean_line: return "mean-line";
  }
  return "?";
}

const char* to_string(Binding b) {
  switch (b) {
    case Binding::tolerance: return "tolerance";
    case Binding::velocity: return "velocity";
    case Binding::acceleration: return "acceleration";
    case Binding::jerk: return "jerk";
  }
  return "?";
}

PublishedStrategy paper_arc_published_strategy() { return PublishedStrategy{}; }

void validate(const PlanInput& in) {
  require_finite(in.tolerance_m, "tolerance");
  if (!(in.tolerance_m > 0)) throw InputError("tolerance", format_value(in.tolerance_m), "must be > 0 (a deviation bound, e.g. 0.08um)");
  require_finite(in.max_velocity_m_s, "max-velocity");
  if (!(in.max_velocity_m_s > 0)) throw InputError("max-velocity", format_value(in.max_velocity_m_s), "must be > 0");
  require_finite(in.min_velocity_m_s, "min-velocity");
  if (!(in.min_velocity_m_s >= 0)) throw InputError("min-velocity", format_value(in.min_velocity_m_s), "must be >= 0");
  if (in.max_velocity_m_s < in.min_velocity_m_s)
    throw InputError("max-velocity", q_vel(in.max_velocity_m_s),
                     fmt::format("must be >= the minimum velocity {}", q_vel(in.min_velocity_m_s)));
  require_finite(in.max_acceleration_m_s2, "max-acceleration");
  if (!(in.max_acceleration_m_s2 > 0)) throw InputError("max-acceleration", format_value(in.max_acceleration_m_s2), "must be > 0");
  require_finite(in.max_jerk_m_s3, "max-jerk");
  if (!(in.max_jerk_m_s3 >= 0)) throw InputError("max-jerk", format_value(in.max_jerk_m_s3), "must be > 0 (or 0 for no jerk limit)");
  for (auto [v, name] : {std::pair{in.start_velocity_m_s, "start-velocity"}, std::pair{in.end_velocity_m_s, "end-velocity"}}) {
    require_finite(v, name);
    if (!(v >= 0)) throw InputError(name, format_value(v), "must be >= 0");
    if (v > in.max_velocity_m_s)
      throw InputError(name, q_vel(v), fmt::format("must not exceed the maximum velocity {}", q_vel(in.max_velocity_m_s)));
  }
  if (in.max_jerk_m_s3 > 0 && (in.start_velocity_m_s > 0 || in.end_velocity_m_s > 0))
    throw InputError("max-jerk", format_quantity(in.max_jerk_m_s3, Quantity::jerk),
                     "is planned for scans from rest to rest: give --start-velocity 0 and --end-velocity 0, or drop --max-jerk");
  if (in.measure == DeviationMeasure::amplitude)
    throw InputError("measure", "amplitude", "cannot be planned for: use form (default) or form-lag");
  require_finite(in.cutoff_m, "cutoff");
  require_finite(in.tip_radius_m, "tip-radius");
  if (!(in.tip_radius_m >= 0))
    throw InputError("tip-radius", format_value(in.tip_radius_m), "must be > 0 (the stylus tip's radius, e.g. 1.5mm), or 0 for none");
  if (in.verify_against == VerifyAgainst::tip_envelope && !(in.tip_radius_m > 0))
    throw InputError("verify-against", "tip-envelope", "needs the stylus tip's radius: give --tip-radius (e.g. 1.5mm) or tip_radius in the probe file");
  if (in.verify_against == VerifyAgainst::mean_line && in.tip_radius_m > 0)
    throw InputError("verify-against", "mean-line",
                     "does not use the tip radius: drop --tip-radius, or verify against tip-envelope (the default with a tip radius)");
  require_finite(in.length_m, "length");
  if (!(in.length_m >= 0)) throw InputError("length", format_value(in.length_m), "must be >= 0 (0 = the surface's length)");
  if (in.grid_points == 1) throw InputError("grid-points", "1", "must be >= 2 (or 0 for automatic)");
  if (in.max_iterations < 1) throw InputError("max-iterations", std::to_string(in.max_iterations), "must be >= 1");
}

Motion plan_motion(const PlanResult& r) {
  if (r.x_m.size() < 2) throw InputError("plan", r.message, "holds no motion (the plan is not feasible)");
  return table_from(r.x_m, r.v_m_s);
}

namespace {

struct Context {
  const Probe& p;
  const PlanInput& in;
  Surface surf;             // planning surface (filtered)
  Surface vsurf;            // verification surface: what the probe meets (or the mean line, if asked)
  double x0 = 0, L = 0;     // start [m] and length [m]
  std::vector<double> x, g, c;  // grid, slope, curvature
  LocalModel mc{};  // the local model's coefficients (deviation.hpp)
  // Verification stepping of a smoothed sampled profile (verify_with); step_length_m = 0: the
  // engine's default.
  double step_length_m = 0;       // lambda_c / 300 [m]
  double max_curvature_1_m = 0;   // max |z''| over the grid [1/m]
  double max_slope = 0;           // max |z'| over the grid [1]
  double sample_dx_m = 0;         // smallest sample interval [m]
  // Verification stepping of a profile verified as samples (raw or tip envelope): the largest
  // travel per time step [m] (verify_with); 0 = the engine's default.
  double polyline_step_m = 0;
};

struct Exceedance {
  double from, to, ratio;
};

// The verification step. The engine's default for a sampled profile is one step per sample
// interval (exact for the piecewise-linear input at uniform velocity). A profile smoothed at cutoff
// lambda_c holds no content shorter than about lambda_c/3 (ISO 16610-21 transmission
// exp(-pi (alpha lambda_c/lambda)^2) = 0.2 % there), so it is stepped like an analytic surface, for
// a motion of top speed V:
//   dt <= T_n / 100,   V dt <= lambda_c / 300   (100 steps per shortest retained wavelength),
//   dt <= sqrt(8e-3 T / (V^2 C + a_max G)): the first-order hold's error, at most
//        dt^2 max|d^2 z_m/dt^2| / 8 with d^2 z_m/dt^2 = v^2 z'' + a z', stays below 1e-3 of the
//        tolerance T (C = max|z''|, G = max|z'| over the grid);
// never finer than one step per sample interval (the default). Between its samples the smoothed
// profile is linear with slope changes of order dx z'', which the same bound covers.
// A profile verified as samples (as given, or the tip envelope) is linear between its samples, with
// a kink of slope change dm_i at sample i. The engine steps uniformly in time, so its grid points
// do not fall on the samples: the first-order hold between two grid points cuts a kink it
// straddles, and max |e| is read at the grid points only, each by at most dm delta / 4 for a travel
// delta per step. The step is therefore
//   delta = clamp(4e-3 T / max dm, dx_min / 16, dx_min),   dt = min(T_n / 100, delta / V)
// (1e-3 of the tolerance T where the kinks allow, else 16 steps per smallest sample interval).
Verified verify_with(const Context& cx, const Motion& m, bool keep) {
  double dt = 0;
  const double V = m.max_velocity();
  if (cx.polyline_step_m > 0 && V > 0)
    dt = std::min(2 * std::numbers::pi / cx.p.natural_frequency_rad_s / 100, cx.polyline_step_m / V);
  if (cx.step_length_m > 0 && V > 0) {
    const double Tn = 2 * std::numbers::pi / cx.p.natural_frequency_rad_s;
    dt = std::min(Tn / 100, cx.step_length_m / V);
    const double zdd = V * V * cx.max_curvature_1_m + cx.in.max_acceleration_m_s2 * cx.max_slope;
    if (zdd > 0) dt = std::min(dt, std::sqrt(8e-3 * cx.in.tolerance_m / zdd));
    dt = std::max(dt, cx.sample_dx_m / V);
  }
  return verify_motion(cx.p, cx.vsurf, m, cx.L, cx.in.measure, keep, dt);
}

Verified verify_table(const Context& cx, const std::vector<double>& x, const std::vector<double>& v, bool keep) {
  return verify_with(cx, table_from(x, v), keep);
}

// Velocity table for "a_max and v_max over the flats, the given velocity cap on the features":
// s_i = min(cap_i, s_{i-1} + 2 a dx) forward, then s_i = min(s_i, s_{i+1} + 2 a dx) backward
// (the fastest a_max-limited profile under the caps), from rest to rest.
// A per-knot bound a_knot (optional) limits an interval to the smaller of its ends.
std::vector<double> capped_profile(const std::vector<double>& x, std::vector<double> cap2, double a,
                                   const std::vector<double>* a_knot = nullptr) {
  const std::size_t n = x.size();
  cap2.front() = 0;
  cap2.back() = 0;
  auto a_of = [&](std::size_t i) { return a_knot ? std::min({a, (*a_knot)[i], (*a_knot)[i + 1]}) : a; };
  for (std::size_t i = 1; i < n; ++i) cap2[i] = std::min(cap2[i], cap2[i - 1] + 2 * a_of(i - 1) * (x[i] - x[i - 1]));
  for (std::size_t i = n - 1; i-- > 0;) cap2[i] = std::min(cap2[i], cap2[i + 1] + 2 * a_of(i) * (x[i + 1] - x[i]));
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = std::sqrt(std::max(cap2[i], 0.0));
  return v;
}

// Discrete jerk of a velocity table at its interior knots: a_i is the constant acceleration of
// [x_i, x_{i+1}] (v^2 linear in x), j_i = (a_i - a_{i-1}) / ((t_{i+1} - t_{i-1}) / 2).
std::vector<double> discrete_jerk(const std::vector<double>& x, const std::vector<double>& v) {
  const std::size_t n = x.size();
  std::vector<double> j(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double a0 = (v[i] * v[i] - v[i - 1] * v[i - 1]) / (2 * (x[i] - x[i - 1]));
    const double a1 = (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2 * (x[i + 1] - x[i]));
    const double dt = (x[i] - x[i - 1]) / (v[i - 1] + v[i]) + (x[i + 1] - x[i]) / (v[i] + v[i + 1]);
    j[i] = (a1 - a0) / dt;
  }
  return j;
}

// Jerk limit. The planning pass gives piecewise-constant acceleration (unbounded jerk); the limit is
// imposed on its result by a time-domain moving average, the FIR jerk limiter of CNC interpolators:
//   X(t) = (1/T) int_{t-T/2}^{t+T/2} x(s) ds,   V(t) = (x(t + T/2) - x(t - T/2)) / T.
// If |a| <= A for x(t), then |dV/dt| = |v(t+T/2) - v(t-T/2)| / T <= A and
// |d^2V/dt^2| = |a(t+T/2) - a(t-T/2)| / T <= 2 A / T: T = 2 A / j_max bounds the jerk always, and
// T = A / j_max where a changes by at most A within a window (onto or off an acceleration ramp; the
// limiter starts there and lengthens T where the check finds more); v_max and v_min hold because V
// is a mean of v. The input is a set of caps (v^2 at the knots: where the plan is held by the
// tolerance or the velocity limit cap_i = s_i, elsewhere v_max^2); the fastest profile under them
// with the acceleration bounds (capped_profile) is averaged. The mean runs ahead of slow places by
// up to V_p T (V_p the top speed). With `erode` the caps are first eroded,
//   cap'(x) = min { cap(y) : |y - x| <= V_p Te },  Te >= T:
// every position the window of time t covers lies within V_p T of X(t), so V(t) <= v_cap'(x(s)) for
// s in the window, <= v_cap(X(t)): nowhere faster than the caps (the paper-strategy baseline, whose
// features must be crossed no faster than their velocity). The plan does without: the caps there are
// the local-model bound, which the verification and tightening rounds check anyway, and erosion over
// +-V_p T (millimetres) costs far more time than the local tightening it saves (paper-arc at
// 5 m/s^3: 1.538 s eroded, 1.522 s not). The profile starts and ends at rest, held before and after
// (x = 0 for s < 0, x = L after the end).
// The result is sampled back onto the knots (v^2 linear in x between them, the table convention);
// its discrete jerk is checked and both windows lengthened by the excess until it holds.
struct JerkLimited {
  std::vector<double> v;   // velocity at the knots [m/s]
  double window_s = 0;     // T [s]
  double max_jerk = 0;     // max |discrete jerk| [m/s^3]
};
// cap2: the caps (v^2 [m^2/s^2]) at the knots, v_max^2 where nothing but v_max holds; vp: a first
// guess of the top speed V_p [m/s] (raised until the eroded profile does not exceed it).
JerkLimited jerk_limited(const std::vector<double>& x, const std::vector<double>& cap2, double vp,
                         double a_max, const std::vector<double>& a_knot, double j_max, bool erode = true) {
  const std::size_t n = x.size();
  JerkLimited out;
  double factor = 1;  // lengthens both windows if sampling the mean back onto the knots added jerk
  for (int attempt = 0; attempt < 6; ++attempt) {
    // Erosion of the caps over |y - x| <= V_p Te, Te = a_max / j_max (times the factor): sliding-
    // window minimum (monotone deque), O(n); V_p must bound the speed of the eroded profile w.
    const double Te = factor * a_max / j_max;
    std::vector<double> w;
    for (int k = 0; k < 20; ++k) {
      const double reach = erode ? vp * Te : 0.0;
      std::vector<double> ero(n);
      std::vector<std::size_t> dq(n);
      std::size_t head = 0, tail = 0, next = 0;
      for (std::size_t i = 0; i < n; ++i) {
        while (next < n && x[next] <= x[i] + reach) {
          while (tail > head && cap2[dq[tail - 1]] >= cap2[next]) --tail;
          dq[tail++] = next++;
        }
        while (x[dq[head]] < x[i] - reach) ++head;
        ero[i] = cap2[dq[head]];
      }
      w = capped_profile(x, std::move(ero), a_max, a_knot.empty() ? nullptr : &a_knot);
      const double wmax = *std::max_element(w.begin(), w.end());
      if (!erode || wmax <= vp * (1 + 1e-12)) break;
      vp = wmax;
    }
    const double v_max = std::sqrt(*std::max_element(cap2.begin(), cap2.end()));
    // The window: T = A_w / j_max for the acceleration the profile reaches (A_w <= a_max, the bounds
    // may be tightened locally), no longer than the erosion window. It bounds the jerk where a
    // changes by up to A_w (onto or off a ramp); a reversal from +A_w to -A_w within T can reach
    // twice that, which the check below finds and answers with longer windows.
    double Aw = 0;
    for (std::size_t i = 0; i + 1 < n; ++i)
      Aw = std::max(Aw, std::fabs(w[i + 1] * w[i + 1] - w[i] * w[i]) / (2 * (x[i + 1] - x[i])));
    const double T = Aw > 0 ? factor * Aw / j_max : Te;
    // The motion of w: knot times t_i, interval accelerations, and the running integral
    // F(t) = int_0^t x(s) ds at the knots (x piecewise quadratic in t, F piecewise cubic).
    const double x0 = x.front(), L = x.back() - x0;
    std::vector<double> t(n, 0.0), acc(n, 0.0), F(n, 0.0);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double dx = x[i + 1] - x[i];
      const double dt = 2 * dx / (w[i] + w[i + 1]);
      acc[i] = (w[i + 1] * w[i + 1] - w[i] * w[i]) / (2 * dx);
      t[i + 1] = t[i] + dt;
      F[i + 1] = F[i] + (x[i] - x0) * dt + w[i] * dt * dt / 2 + acc[i] * dt * dt * dt / 6;
    }
    const double tend = t[n - 1];
    // x(s) and F(s) with a moving segment pointer (queries come in increasing s).
    struct Cursor {
      std::size_t i = 0;
    };
    auto eval = [&](Cursor& c, double sq, double& xs, double& Fs) {
      if (sq <= 0) {
        xs = 0;
        Fs = 0;
        return;
      }
      if (sq >= tend) {
        xs = L;
        Fs = F[n - 1] + L * (sq - tend);
        return;
      }
      while (c.i + 2 < n && t[c.i + 1] <= sq) ++c.i;
      const double d = sq - t[c.i];
      xs = (x[c.i] - x0) + w[c.i] * d + acc[c.i] * d * d / 2;
      Fs = F[c.i] + (x[c.i] - x0) * d + w[c.i] * d * d / 2 + acc[c.i] * d * d * d / 6;
    };
    // Sample the averaged motion on a uniform time grid fine enough for the knots and the window,
    // then read V off at each knot position (linear in X between samples; X is increasing).
    const double span = tend + T;
    const std::size_t K = std::max<std::size_t>(4 * n, static_cast<std::size_t>(std::ceil(span / (T / 200)))) + 1;
    const double dts = span / static_cast<double>(K - 1);
    Cursor cm, cp;
    std::vector<double> vn(n, 0.0);
    std::size_t knot = 1;
    double Xprev = 0, Vprev = 0;
    for (std::size_t k = 0; k < K && knot + 1 < n; ++k) {
      const double tc = -T / 2 + dts * static_cast<double>(k);
      double xm, Fm, xp, Fp;
      eval(cm, tc - T / 2, xm, Fm);
      eval(cp, tc + T / 2, xp, Fp);
      const double X = (Fp - Fm) / T, V = (xp - xm) / T;
      while (knot + 1 < n && x[knot] - x0 <= X) {
        const double f = X > Xprev ? (x[knot] - x0 - Xprev) / (X - Xprev) : 1.0;
        vn[knot] = std::min(v_max, Vprev + f * (V - Vprev));
        ++knot;
      }
      Xprev = X;
      Vprev = V;
    }
    // Reading V off between samples can exceed a_max by rounding (~1e-5): a last forward/backward
    // a_max pass under the sampled values (it only lowers v). Only the machine's a_max: the locally
    // tightened bounds a_knot shape the profile before the mean, which spreads them by design.
    std::vector<double> s2(n);
    for (std::size_t i = 0; i < n; ++i) s2[i] = vn[i] * vn[i];
    out.v = capped_profile(x, std::move(s2), a_max);
    out.window_s = T;
    const std::vector<double> j = discrete_jerk(x, out.v);
    out.max_jerk = 0;
    for (double ji : j) out.max_jerk = std::max(out.max_jerk, std::fabs(ji));
    if (out.max_jerk <= j_max) break;
    factor *= 1.02 * out.max_jerk / j_max;
  }
  return out;
}

// ---- Baselines ----

// Constant velocity with acceleration from and to rest at a_max (trapezoid), fastest v meeting the
// tolerance in simulation: bracket from the local-model estimate, then bisection to 0.2 %.
Baseline constant_velocity_baseline(const Context& cx) {
  const auto& in = cx.in;
  Baseline b;
  b.description = "constant velocity, accelerating from and decelerating to rest at a_max";
  double vloc = in.max_velocity_m_s;
  for (std::size_t i = 0; i < cx.x.size(); ++i)
    vloc = std::min(vloc, static_velocity_limit(cx.p, in.measure, cx.g[i], cx.c[i], in.tolerance_m));
  // With a jerk limit the baseline obeys it like the plan: the trapezoid on the planning grid
  // through the same jerk limiter (the same table representation, whose discrete jerk is what the
  // limit is checked on).
  const bool jerk = in.max_jerk_m_s3 > 0;
  auto jerk_table = [&](double v) {
    const std::vector<double> cap2(cx.x.size(), v * v);
    return jerk_limited(cx.x, cap2, v, in.max_acceleration_m_s2, {}, in.max_jerk_m_s3).v;
  };
  auto run = [&](double v) {
    return jerk ? verify_table(cx, cx.x, jerk_table(v), false)
                : verify_with(cx, trapezoid_motion(v, in.max_acceleration_m_s2, cx.L), false);
  };
  if (jerk) b.description = "constant velocity, ramps from and to rest at a_max through the jerk limiter";
  double lo = nan, hi = nan;
  Verified vlo;
  double v = std::max(vloc, 1e-9 * in.max_velocity_m_s);
  for (int k = 0; k < 60; ++k) {
    Verified r = run(v);
    if (r.max_abs <= in.tolerance_m) {
      lo = v;
      vlo = r;
      break;
    }
    hi = v;
    v *= std::clamp(0.98 * in.tolerance_m / r.max_abs, 0.1, 0.98);
    if (v < 1e-9) break;
  }
  if (!std::isfinite(lo)) {
    b.status = Status::infeasible;
    return b;
  }
  if (!std::isfinite(hi)) {
    if (lo >= in.max_velocity_m_s) {
      hi = lo;
    } else {
      Verified r = run(in.max_velocity_m_s);
      if (r.max_abs <= in.tolerance_m) {
        lo = in.max_velocity_m_s;
        vlo = r;
        hi = lo;
      } else {
        hi = in.max_velocity_m_s;
      }
    }
  }
  while (hi > lo * 1.002) {
    const double mid = std::sqrt(lo * hi);
    Verified r = run(mid);
    if (r.max_abs <= in.tolerance_m) {
      lo = mid;
      vlo = r;
    } else {
      hi = mid;
    }
  }
  b.velocity_m_s = lo;
  b.scan_time_s = vlo.duration;
  b.max_deviation_m = vlo.max_abs;
  b.max_deviation_position_m = vlo.position;
  const double d = lo * lo / (2 * in.max_acceleration_m_s2);
  if (jerk) {
    b.x_m = cx.x;
    b.v_m_s = jerk_table(lo);
  } else if (2 * d >= cx.L) {
    b.x_m = {cx.x0, cx.x0 + cx.L / 2, cx.x0 + cx.L};
    const double vp = std::sqrt(in.max_acceleration_m_s2 * cx.L);
    b.v_m_s = {0, vp, 0};
  } else {
    b.x_m = {cx.x0, cx.x0 + d, cx.x0 + cx.L - d, cx.x0 + cx.L};
    b.v_m_s = {0, lo, lo, 0};
  }
  return b;
}

// The paper's strategy: features are the runs of knots where the local model does not allow v_max at
// a = 0 (static limit < v_max, i.e. curvature/slope matter); the rest are flats. Each feature is
// crossed at its own allowable uniform velocity (the smallest static limit over the feature), flats
// at a_max up to v_max. Verified by simulation; a feature whose deviation exceeds the tolerance has
// its velocity scaled by 0.98 tol/e and the motion is verified again.
Baseline paper_strategy_baseline(const Context& cx) {
  const auto& in = cx.in;
  Baseline b;
  b.description = "paper's strategy: a_max/v_max over the flats, each feature at its allowable uniform velocity";
  const std::size_t n = cx.x.size();
  std::vector<int> feature(n, -1);
  std::vector<double> fv;
  std::vector<std::pair<double, double>> fspan;
  // A knot is flat when the local model allows v_max there at a = 0 (the static limit) and when
  // accelerating there at a_max cannot by itself exceed the tolerance: |k| |z'| a_max <= tol.
  // Otherwise it belongs to a feature. (With the static limit alone, the inflection points of a bump
  // were "flats" for a lightly damped probe, whose lag tau is small: the strategy accelerated on the
  // slope there, and slowing the features could never repair that deviation.)
  const double vmax = in.max_velocity_m_s, amax = in.max_acceleration_m_s2;
  for (std::size_t i = 0; i < n; ++i) {
    const double vs = static_velocity_limit(cx.p, in.measure, cx.g[i], cx.c[i], in.tolerance_m);
    const double accel_dev = std::fabs(cx.mc.k_s2) * std::fabs(cx.g[i]) * amax;
    if (vs < vmax || accel_dev > in.tolerance_m) {
      if (i == 0 || feature[i - 1] < 0) {
        fv.push_back(in.max_velocity_m_s);
        fspan.push_back({cx.x[i], cx.x[i]});
      }
      feature[i] = static_cast<int>(fv.size()) - 1;
      fv.back() = std::min(fv.back(), vs);
      fspan.back().second = cx.x[i];
    }
  }
  std::vector<double> v;
  Verified r;
  for (int it = 0; it < 40; ++it) {
    std::vector<double> cap(n);
    for (std::size_t i = 0; i < n; ++i)
      cap[i] = feature[i] < 0 ? in.max_velocity_m_s * in.max_velocity_m_s : fv[feature[i]] * fv[feature[i]];
    v = capped_profile(cx.x, cap, in.max_acceleration_m_s2);
    if (in.max_jerk_m_s3 > 0) {  // the same machine limits as the plan: its jerk limiter, caps = features and v_max
      v = jerk_limited(cx.x, cap, *std::max_element(v.begin(), v.end()), in.max_acceleration_m_s2, {},
                       in.max_jerk_m_s3).v;
    }
    r = verify_table(cx, cx.x, v, true);
    if (r.max_abs <= in.tolerance_m) break;
    // Scale the features over which (or nearest to which) the tolerance is exceeded.
    std::vector<double> worst(fv.size(), 0.0);
    for (std::size_t k = 0; k < r.e.size(); ++k) {
      if (std::fabs(r.e[k]) <= in.tolerance_m) continue;
      int best = -1;
      double dist = inf;
      for (std::size_t f = 0; f < fspan.size(); ++f) {
        const double d = r.x[k] < fspan[f].first ? fspan[f].first - r.x[k]
                         : r.x[k] > fspan[f].second ? r.x[k] - fspan[f].second : 0.0;
        if (d < dist) {
          dist = d;
          best = static_cast<int>(f);
        }
      }
      if (best >= 0) worst[best] = std::max(worst[best], std::fabs(r.e[k]));
    }
    bool changed = false;
    for (std::size_t f = 0; f < fv.size(); ++f)
      if (worst[f] > 0) {
        fv[f] *= 0.98 * in.tolerance_m / worst[f];
        changed = true;
      }
    // No feature to slow down (e.g. the flats' acceleration is the cause), or slowing them does not
    // help: a feature below 1e-4 v_max would take the simulation beyond any sensible length.
    if (changed && *std::min_element(fv.begin(), fv.end()) < 1e-4 * vmax) changed = false;
    if (!changed) break;
  }
  // Verified over the tolerance (its features could not be slowed enough, or the flats' acceleration
  // is the cause): the strategy's motion exceeds the tolerance.
  if (r.max_abs > in.tolerance_m) b.status = Status::exceeds;
  b.velocity_m_s = fv.empty() ? in.max_velocity_m_s : *std::min_element(fv.begin(), fv.end());
  b.scan_time_s = r.duration;
  b.max_deviation_m = r.max_abs;
  b.max_deviation_position_m = r.position;
  b.description += fmt::format(" ({} feature{})", fv.size(), fv.size() == 1 ? "" : "s");
  b.x_m = cx.x;
  b.v_m_s = std::move(v);
  return b;
}

Baseline published_baseline(const Context& cx, const PublishedStrategy& ps) {
  Baseline b;
  b.description = fmt::format("paper as published: {} over the flats, uniform {} across {}..{}",
                              format_quantity(ps.acceleration_m_s2, Quantity::acceleration),
                              q_vel(ps.feature_velocity_m_s), q_len(ps.feature_from_m), q_len(ps.feature_to_m));
  const std::size_t n = cx.x.size();
  std::vector<double> cap(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool inside = cx.x[i] >= ps.feature_from_m - 1e-12 && cx.x[i] <= ps.feature_to_m + 1e-12;
    const double vc = inside ? ps.feature_velocity_m_s : ps.max_velocity_m_s;
    cap[i] = vc * vc;
  }
  b.v_m_s = capped_profile(cx.x, cap, ps.acceleration_m_s2);
  b.x_m = cx.x;
  Verified r = verify_table(cx, cx.x, b.v_m_s, false);
  b.velocity_m_s = ps.feature_velocity_m_s;
  b.scan_time_s = r.duration;
  b.max_deviation_m = r.max_abs;
  b.max_deviation_position_m = r.position;
  b.status = r.max_abs <= cx.in.tolerance_m ? Status::ok : Status::exceeds;  // a fixed choice: verified, not adjusted
  return b;
}

// The plan's motion from a velocity table: knot times, interval accelerations (v^2 linear in x;
// the last knot repeats the last interval's) and the discrete jerk.
void fill_motion(PlanResult& res, const std::vector<double>& x, const std::vector<double>& v) {
  const std::size_t m = x.size();
  res.x_m = x;
  res.v_m_s = v;
  res.t_s.assign(m, 0.0);
  res.a_m_s2.assign(m, 0.0);
  for (std::size_t i = 0; i + 1 < m; ++i) {
    res.t_s[i + 1] = res.t_s[i] + 2 * (x[i + 1] - x[i]) / (v[i] + v[i + 1]);
    res.a_m_s2[i] = (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2 * (x[i + 1] - x[i]));
  }
  res.a_m_s2[m - 1] = m >= 2 ? res.a_m_s2[m - 2] : 0.0;
  res.jerk_m_s3 = discrete_jerk(x, v);
}

// Binding constraint of each interval: the constraint with the smallest relative slack
//   tolerance: 1 - |e_local|/T at either end,  acceleration: 1 - |u|/a_max,
//   velocity: 1 - v/v_max (or v/v_min - 1 at the minimum) at either end,
//   jerk (with a limit): where the jerk limiter held the plan below the planning pass's profile
//   s_free (by more than 0.2 % in v^2 at either end), or |j| >= 95 % of j_max.
std::vector<PlanSegment> binding_segments(const Context& cx, const std::vector<double>& s,
                                          const std::vector<double>& u, const std::vector<double>& T,
                                          const std::vector<double>& jerk, const std::vector<double>& s_free) {
  const auto& in = cx.in;
  std::vector<PlanSegment> segs;
  const double smax = in.max_velocity_m_s * in.max_velocity_m_s;
  for (std::size_t i = 0; i + 1 < cx.x.size(); ++i) {
    double slack_tol = inf;
    for (std::size_t p : {i, i + 1}) {
      const double e = local_deviation(cx.p, in.measure, cx.g[p], cx.c[p], std::sqrt(s[p]), u[i]);
      slack_tol = std::min(slack_tol, 1 - std::fabs(e) / T[p]);
    }
    const double slack_acc = 1 - std::fabs(u[i]) / in.max_acceleration_m_s2;
    double slack_vel = 1 - std::max(s[i], s[i + 1]) / smax;
    if (in.min_velocity_m_s > 0) {
      const double vm2 = in.min_velocity_m_s * in.min_velocity_m_s;
      slack_vel = std::min(slack_vel, std::min(s[i], s[i + 1]) / vm2 - 1 < 0 ? inf : std::min(s[i], s[i + 1]) / vm2 - 1);
    }
    bool jerk_active = false;
    if (in.max_jerk_m_s3 > 0) {
      jerk_active = std::max(std::fabs(jerk[i]), std::fabs(jerk[i + 1])) >= 0.95 * in.max_jerk_m_s3;
      if (!s_free.empty())
        jerk_active |= s[i] < s_free[i] * (1 - 2e-3) || s[i + 1] < s_free[i + 1] * (1 - 2e-3);
    }
    // Active constraints (slack below 1e-3), in the order tolerance, jerk, acceleration, velocity;
    // an interval with none active (e.g. where the acceleration changes sign between knots) keeps
    // the binding of the interval before it.
    constexpr double active = 1e-3;
    Binding bnd = segs.empty() ? Binding::acceleration : segs.back().binding;
    if (slack_tol < active) bnd = Binding::tolerance;
    else if (jerk_active) bnd = Binding::jerk;
    else if (slack_acc < active) bnd = Binding::acceleration;
    else if (slack_vel < active) bnd = Binding::velocity;
    const double vmaxseg = std::sqrt(std::max(s[i], s[i + 1]));
    if (!segs.empty() && segs.back().binding == bnd) {
      segs.back().to_m = cx.x[i + 1];
      segs.back().max_velocity_m_s = std::max(segs.back().max_velocity_m_s, vmaxseg);
    } else {
      segs.push_back({cx.x[i], cx.x[i + 1], vmaxseg, bnd});
    }
  }
  return segs;
}

}  // namespace

PlanResult plan_scan(const Probe& p, const Surface& surface, const PlanInput& in) {
  validate(p);
  validate(in);
  PlanResult res;
  res.tolerance_m = in.tolerance_m;
  res.measure = in.measure;
  Context cx{p, in, surface, surface, 0, 0, {}, {}, {}, {}};
  cx.mc = local_model(p, in.measure);
  cx.x0 = surface.start();
  cx.L = in.length_m > 0 ? in.length_m : surface.length();
  if (!(cx.L > 0))
    throw InputError("length", "0", "is required: the surface has no natural length; give --length (e.g. 10mm)");

  // ---- What "verified" means, and the surface to plan against ----
  // The verification is against the profile the probe meets: the surface as given (a sampled one
  // linear between its samples), or, with a tip radius, that surface as the stylus ball meets it
  // (its ISO 16610-41 upper envelope). Smoothing shapes the planning model only (its slope and
  // curvature), unless mean-line verification is asked for.
  VerifyAgainst va = in.verify_against;
  if (va == VerifyAgainst::automatic) va = in.tip_radius_m > 0 ? VerifyAgainst::tip_envelope : VerifyAgainst::profile;
  // Envelope points: the envelope consists of straight pieces and arcs of radius r; linear between
  // points h apart it is followed to h^2/(8 r) on the arcs, kept below 1e-3 of the tolerance.
  const double envelope_spacing = va == VerifyAgainst::tip_envelope ? std::sqrt(8 * in.tip_radius_m * 1e-3 * in.tolerance_m) : 0.0;
  const SampledProfile* sp = surface.sampled();
  std::string given = sp ? "the sampled profile as given, linear between its samples" : "the analytic surface";
  if (sp) {
    if (sp->x.size() < 2) throw InputError("profile", std::to_string(sp->x.size()) + " samples", "must have at least 2 samples");
    const double span = sp->x.back() - sp->x.front();
    if (cx.L > span * (1 + 1e-12))
      throw InputError("length", q_len(cx.L), fmt::format("is longer than the sampled profile ({})", q_len(span)));
    const double cutoff = in.cutoff_m < 0 ? default_plan_cutoff_m : in.cutoff_m;
    // The profile the probe meets: the samples, or their tip envelope (then planned on, smoothed, too).
    Surface met = surface;
    if (va == VerifyAgainst::tip_envelope) {
      SampledProfile env = tip_envelope(*sp, in.tip_radius_m, envelope_spacing, 1e-3 * in.tolerance_m);
      const std::size_t points = env.x.size();
      met = sampled_surface(std::move(env), surface.description() + fmt::format(", envelope for a tip of radius {}", q_len(in.tip_radius_m)));
      given = fmt::format("the profile as a stylus tip of radius {} meets it (ISO 16610-41 upper envelope of the samples, "
                          "at {} points, linear between them)", q_len(in.tip_radius_m), points);
    }
    cx.vsurf = met;
    cx.surf = met;
    if (cutoff > 0) {
      if (cutoff > span)
        throw InputError("cutoff", q_len(cutoff),
                         fmt::format("is longer than the profile ({}){}: give a shorter --cutoff, or 0 for no smoothing",
                                     q_len(span), in.cutoff_m < 0 ? " (the default cutoff)" : ""));
      GaussianFilterOptions fo;
      fo.cutoff_m = cutoff;
      cx.surf = sampled_surface(gaussian_filter(*met.sampled(), fo), met.description() + fmt::format(", Gaussian mean line at cutoff {}", q_len(cutoff)));
      res.cutoff_m = cutoff;
      if (va == VerifyAgainst::mean_line) {
        cx.vsurf = cx.surf;
        given = fmt::format("the ISO 16610-21 Gaussian mean line of the profile (cutoff {}), linearly interpolated: the "
                            "smoothed planning profile, not the profile the probe meets (--verify-against mean-line)", q_len(cutoff));
      }
    }
    if (va == VerifyAgainst::mean_line && res.cutoff_m == 0) va = VerifyAgainst::profile;  // nothing smoothed: the same
  } else if (va == VerifyAgainst::mean_line) {
    va = VerifyAgainst::profile;  // an analytic surface is not smoothed: its mean line is itself
  }
  res.verified_against = va;
  res.tip_radius_m = va == VerifyAgainst::tip_envelope ? in.tip_radius_m : 0.0;
  res.reference = given;
  res.surface = cx.surf;

  // ---- Grid ----
  // Automatic grid: 400 knots per shortest feature (an analytic surface's shortest period, a smoothed
  // profile's cutoff), at least 2001, at most 400001; an unsmoothed sampled profile, or a smoothed
  // one whose samples are coarser than that, is planned on its own samples.
  const auto auto_knots = [&](double feat) {
    const double nf = std::isfinite(feat) && feat > 0 ? std::ceil(cx.L / (feat / 400)) + 1 : 0;
    return static_cast<std::size_t>(std::clamp(nf, 2001.0, 400001.0));
  };
  std::size_t samples_in_range = 0;
  if (sp)
    for (double xv : cx.surf.sampled()->x) samples_in_range += xv <= cx.x0 + cx.L * (1 + 1e-12);
  if (sp && in.grid_points == 0 && (res.cutoff_m == 0 || auto_knots(res.cutoff_m) >= samples_in_range)) {
    for (double xv : cx.surf.sampled()->x)
      if (xv <= cx.x0 + cx.L * (1 + 1e-12)) cx.x.push_back(std::min(xv, cx.x0 + cx.L));
    if (cx.x.back() < cx.x0 + cx.L * (1 - 1e-12)) cx.x.push_back(cx.x0 + cx.L);
  } else {
    std::size_t n = in.grid_points;
    if (n == 0) n = auto_knots(sp ? res.cutoff_m : surface.shortest_feature());
    cx.x.resize(n);
    for (std::size_t i = 0; i < n; ++i) cx.x[i] = cx.x0 + cx.L * static_cast<double>(i) / static_cast<double>(n - 1);
  }
  const std::size_t n = cx.x.size();
  cx.g.resize(n);
  cx.c.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cx.g[i] = cx.surf.slope(cx.x[i]);
    cx.c[i] = cx.surf.curvature(cx.x[i]);
  }
  if (sp && res.cutoff_m > 0 && va == VerifyAgainst::mean_line) {  // stepping of a smoothed profile (verify_with)
    cx.step_length_m = res.cutoff_m / 300;
    cx.sample_dx_m = cx.surf.shortest_feature();
    for (std::size_t i = 0; i < n; ++i) {
      cx.max_curvature_1_m = std::max(cx.max_curvature_1_m, std::fabs(cx.c[i]));
      cx.max_slope = std::max(cx.max_slope, std::fabs(cx.g[i]));
    }
  }

  if (!sp && va == VerifyAgainst::tip_envelope) {
    // The envelope of an analytic surface: the surface sampled uniformly at spacing h, linear
    // between the samples (error h^2 max|z''| / 8), its envelope at the same points (error h^2/(8 r)
    // on the arcs); h keeps both below 1e-3 of the tolerance and resolves the shortest feature
    // 400-fold.
    double C = 0;
    for (double cv : cx.c) C = std::max(C, std::fabs(cv));
    double h = envelope_spacing;
    if (C > 0) h = std::min(h, std::sqrt(8e-3 * in.tolerance_m / C));
    const double feat = surface.shortest_feature();
    if (std::isfinite(feat) && feat > 0) h = std::min(h, feat / 400);
    const double count = std::ceil(cx.L / h) + 1;
    if (count > 2e7)
      throw InputError("tip-radius", q_len(in.tip_radius_m),
                       fmt::format("needs the surface's envelope at {:.3g} points ({} apart over {}), more than 2e7: "
                                   "shorten --length or raise --tolerance", count, q_len(h), q_len(cx.L)));
    const auto m = static_cast<std::size_t>(count);
    SampledProfile base;
    base.x.resize(m);
    base.z.resize(m);
    for (std::size_t i = 0; i < m; ++i) base.x[i] = cx.x0 + cx.L * static_cast<double>(i) / static_cast<double>(m - 1);
    surface.heights(base.x, base.z);
    cx.vsurf = sampled_surface(tip_envelope(base, in.tip_radius_m, 0, 1e-3 * in.tolerance_m),
                               surface.description() + fmt::format(", envelope for a tip of radius {}", q_len(in.tip_radius_m)));
    res.reference = fmt::format("the analytic surface as a stylus tip of radius {} meets it (ISO 16610-41 upper envelope, "
                                "at {} points {} apart, linear between them)", q_len(in.tip_radius_m), m, q_len(cx.L / static_cast<double>(m - 1)));
  }

  res.verification_surface = cx.vsurf;
  if (const SampledProfile* vp = cx.vsurf.sampled(); vp && va != VerifyAgainst::mean_line) {  // verify_with
    double dm = 0, dxmin = inf;
    const double xend = cx.x0 + cx.L * (1 + 1e-12);
    for (std::size_t i = 0; i + 1 < vp->x.size() && vp->x[i] <= xend; ++i) {
      const double dx = vp->x[i + 1] - vp->x[i];
      dxmin = std::min(dxmin, dx);
      if (i > 0)
        dm = std::max(dm, std::fabs((vp->z[i + 1] - vp->z[i]) / dx - (vp->z[i] - vp->z[i - 1]) / (vp->x[i] - vp->x[i - 1])));
    }
    cx.polyline_step_m = dm > 0 ? std::clamp(4e-3 * in.tolerance_m / dm, dxmin / 16, dxmin) : dxmin;
  }

  // ---- Steps: a height change over an interval that slope and curvature do not account for ----
  // Checked on the profile the deviation is verified against.
  // Hermite's rule (a smooth profile with its own slope and curvature: analytic, or the mean line):
  //   z_{i+1} - z_i = dx (z'_i + z'_{i+1})/2 - dx^2 (z''_{i+1} - z''_i)/12 + O(dx^5).
  // A remainder J is a jump; the indicated height is continuous, so |e| >= J/2 there at any speed
  // (for samples linear between them: at any speed that crosses the interval in less than about
  // 1/w_n, i.e. every usable one).
  {
    // Samples as given (or their tip envelope) have no slope of their own between samples: there the
    // rise of an interval is compared with what the chord slopes of its two neighbours predict, each
    // and their mean, and the smallest remainder counts:
    //   J_i = min(|dz_i - dx_i (m_{i-1} + m_{i+1})/2|, |dz_i - dx_i m_{i-1}|, |dz_i - dx_i m_{i+1}|)
    // (m = chord slope; the first is O(dx^3) times the third derivative for smooth data). A step
    // disagrees with both neighbours; a kink (the slope changes at a sample: a polyline, a coarse
    // profile) agrees with the neighbour on its own leg and is not a step: its deviation vanishes
    // with the speed. The first and last interval have one neighbour only, which cannot tell a kink
    // from a step; they are left to the verification.
    const SampledProfile* vp = va == VerifyAgainst::mean_line ? nullptr : cx.vsurf.sampled();
    double worst = 0, at = nan;
    if (vp) {
      const auto& X = vp->x;
      const auto& Z = vp->z;
      const double xend = cx.x0 + cx.L * (1 + 1e-12);
      auto chord = [&](std::size_t i) { return (Z[i + 1] - Z[i]) / (X[i + 1] - X[i]); };
      for (std::size_t i = 1; i + 2 < X.size() && X[i + 2] <= xend; ++i) {
        const double dx = X[i + 1] - X[i], dz = Z[i + 1] - Z[i], ml = chord(i - 1), mr = chord(i + 1);
        const double J = std::min({std::fabs(dz - dx * (ml + mr) / 2), std::fabs(dz - dx * ml), std::fabs(dz - dx * mr)});
        if (J > worst) {
          worst = J;
          at = 0.5 * (X[i] + X[i + 1]);
        }
      }
    } else {
      double zprev = cx.surf.height(cx.x[0]);
      for (std::size_t i = 0; i + 1 < n; ++i) {
        const double dx = cx.x[i + 1] - cx.x[i];
        const double zn = cx.surf.height(cx.x[i + 1]);
        const double J = std::fabs(zn - zprev - dx * (cx.g[i] + cx.g[i + 1]) / 2 + dx * dx * (cx.c[i + 1] - cx.c[i]) / 12);
        if (J > worst) {
          worst = J;
          at = 0.5 * (cx.x[i] + cx.x[i + 1]);
        }
        zprev = zn;
      }
    }
    if (worst / 2 > in.tolerance_m) {
      res.status = Status::infeasible;
      res.infeasible_position_m = res.infeasible_from_m = res.infeasible_to_m = at;
      res.smallest_deviation_m = worst / 2;
      const std::string what = va == VerifyAgainst::tip_envelope ? "the tip envelope of the profile" : "the profile";
      const std::string todo =
          va == VerifyAgainst::profile && sp
              ? "Give the stylus tip's radius (--tip-radius, or tip_radius in the probe file): a ball bridges a step "
                "with an arc, which can be followed; or raise the tolerance above " + q_len(worst / 2) + "."
              : "Raise the tolerance above " + q_len(worst / 2) + ".";
      res.message = fmt::format(
          "infeasible: {} steps by about {} at x = {} (a jump within one sample interval that its neighbours' "
          "slopes do not account for); the indicated height is continuous, so the verified deviation there is "
          "at least {} at any usable speed, above the tolerance {}. {}",
          what, q_len(worst), q_len(at), q_len(worst / 2), q_len(in.tolerance_m), todo);
      return res;
    }
  }

  // ---- Knots that no velocity in [v_min, v_max] and acceleration in [-a_max, a_max] can satisfy ----
  {
    const double s_start = in.start_velocity_m_s * in.start_velocity_m_s, s_end = in.end_velocity_m_s * in.end_velocity_m_s;
    const double vmin2 = in.min_velocity_m_s * in.min_velocity_m_s, smax = in.max_velocity_m_s * in.max_velocity_m_s;
    double worst = 0, at = nan, from = nan, to = nan;
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = cx.x[i] - cx.x0;
      const double slo = std::min({vmin2, s_start + 2 * in.max_acceleration_m_s2 * xi,
                                   s_end + 2 * in.max_acceleration_m_s2 * (cx.L - xi)});
      const double d = smallest_knot_deviation(cx.mc.tau_s, cx.mc.k_s2, cx.g[i], cx.c[i], slo, smax, in.max_acceleration_m_s2);
      if (d > in.tolerance_m) {
        if (!std::isfinite(from)) from = cx.x[i];
        to = cx.x[i];
        if (d > worst) {
          worst = d;
          at = cx.x[i];
        }
      }
    }
    if (worst > 0) {
      res.status = Status::infeasible;
      res.infeasible_position_m = at;
      res.infeasible_from_m = from;
      res.infeasible_to_m = to;
      res.smallest_deviation_m = worst;
      res.message = fmt::format(
          "infeasible: from x = {} to {} no velocity >= the minimum {} keeps the local-model deviation "
          "within {}; the worst place is x = {}, where the smallest achievable deviation is {}. Lower "
          "--min-velocity or raise --tolerance above {}.",
          q_len(from), q_len(to), q_vel(in.min_velocity_m_s), q_len(in.tolerance_m), q_len(at), q_len(worst), q_len(worst));
      return res;
    }
  }

  // ---- Plan, verify, tighten ----
  GridProblem gp;
  gp.x_m = cx.x;
  gp.slope = cx.g;
  gp.curvature_1_m = cx.c;
  std::vector<double> f(n, 1.0);  // local tightening factors: T_i = f_i tol
  GridLimits lim;
  lim.max_velocity_m_s = in.max_velocity_m_s;
  lim.min_velocity_m_s = in.min_velocity_m_s;
  lim.max_acceleration_m_s2 = in.max_acceleration_m_s2;
  lim.start_velocity_m_s = in.start_velocity_m_s;
  lim.end_velocity_m_s = in.end_velocity_m_s;
  lim.measure = in.measure;
  const double Tn = 2 * std::numbers::pi / p.natural_frequency_rad_s;
  const double feat = res.cutoff_m > 0 ? res.cutoff_m : cx.surf.shortest_feature();
  const double reach = std::isfinite(feat) ? std::min(feat, cx.L) / 8 : 0.0;
  constexpr double min_factor = 1e-3;
  GridPlan plan;
  Verified ver;
  std::vector<double> v(n);
  std::vector<double> prev_ratio(n, 1.0), prev_mult(n, 1.0);  // the last round's ratio and multiplier per knot
  // The planning pass (and jerk limiter) for the local factors fac: T_i = fac_i tol; the acceleration
  // bound stays a_max. (Until issue 9 the acceleration was tightened with the tolerance, a_i =
  // fac_i a_max, against dips and re-acceleration; with the relaxation rounds that costs time and
  // gains nothing: a_max kept, the kinks profile of the tests plans 0.920 s instead of 1.068 s, the
  // shaft 0.999 s instead of 1.256 s, paper-arc 1.444 s instead of 1.442 s.)
  // Sets plan, v (and the jerk window); false when the controllable set is empty.
  auto make_motion = [&](const std::vector<double>& fac) {
    gp.tolerance_m.resize(n);
    gp.acceleration_m_s2.clear();  // a_max everywhere
    for (std::size_t i = 0; i < n; ++i) gp.tolerance_m[i] = fac[i] * in.tolerance_m;
    plan = plan_on_grid(p, gp, lim);
    if (plan.status != Status::ok) return false;
    for (std::size_t i = 0; i < n; ++i) v[i] = std::sqrt(plan.s[i]);
    if (in.max_jerk_m_s3 > 0) {
      // The caps of the jerk limiter: knots held by the tolerance (local bound active at either
      // adjacent interval's acceleration) or by v_max; the rest are acceleration ramps.
      const double smax = in.max_velocity_m_s * in.max_velocity_m_s;
      std::vector<double> cap2(n, smax);
      for (std::size_t i = 0; i < n; ++i) {
        double e = 0;
        for (std::size_t q : {i > 0 ? i - 1 : i, std::min(i, n - 2)})
          e = std::max(e, std::fabs(local_deviation(p, in.measure, cx.g[i], cx.c[i], v[i], plan.u[q])));
        if (e >= (1 - 1e-3) * gp.tolerance_m[i] || plan.s[i] >= smax * (1 - 1e-6)) cap2[i] = plan.s[i];
      }
      const JerkLimited jl = jerk_limited(cx.x, cap2, *std::max_element(v.begin(), v.end()), in.max_acceleration_m_s2,
                                          gp.acceleration_m_s2, in.max_jerk_m_s3, /*erode=*/false);
      v = jl.v;
      res.jerk_window_s = jl.window_s;
    }
    return true;
  };
  bool done = false;
  for (int it = 1; it <= in.max_iterations; ++it) {
    res.iterations = it;
    if (!make_motion(f)) {
      res.status = Status::infeasible;
      const double at = cx.x[plan.fail_index];
      res.infeasible_position_m = res.infeasible_from_m = res.infeasible_to_m = at;
      res.message = fmt::format(
          "infeasible: no velocity profile within the limits keeps the deviation within {} (controllable "
          "set empty at x = {}{}). {}",
          q_len(in.tolerance_m), q_len(at), it > 1 ? fmt::format(", after {} tightening rounds", it - 1) : "",
          plan.fail_index == 0 && in.start_velocity_m_s > 0
              ? "The start velocity is too high to slow down in time for the first feature at a_max: lower --start-velocity."
              : "The velocity, acceleration and end-velocity limits cannot be met together there: lower --min-velocity "
                "or --end-velocity, raise --max-acceleration or the tolerance.");
      res.smallest_deviation_m = nan;
      return res;
    }
    for (std::size_t i = 1; i + 1 < n; ++i)
      if (v[i] <= 0 && v[i - 1] <= 0) {
        res.status = Status::infeasible;
        res.infeasible_position_m = res.infeasible_from_m = res.infeasible_to_m = cx.x[i];
        res.message = fmt::format("infeasible: the plan comes to rest at x = {} and cannot continue within the tolerance", q_len(cx.x[i]));
        return res;
      }
    ver = verify_table(cx, cx.x, v, true);
    if (ver.max_abs <= in.tolerance_m) {
      done = true;
      break;
    }
    if (it == in.max_iterations) break;
    // Tightening: every run of samples with |e| > tol, at ratio r = max |e|/tol over the run, scales
    // the factors of the knots from one natural period of travel (plus 1/8 of the shortest feature)
    // before the run to a quarter period (plus 1/8 feature) after it by 0.97/r (the deviation scales
    // about linearly with the local bound: v ~ T where the lag term binds, v^2 ~ T where curvature
    // binds; the 3 % margin saves rounds: on the 1e6-sample benchmark profile 5 rounds instead of 8
    // at 0.99/r, for a 0.7 % longer scan).
    std::vector<double> ratio(n, 1.0);
    bool floor_hit = false;
    for (std::size_t k = 0; k < ver.e.size();) {
      if (std::fabs(ver.e[k]) <= in.tolerance_m) {
        ++k;
        continue;
      }
      std::size_t k0 = k;
      double r = 0, vmx = 0;
      while (k < ver.e.size() && std::fabs(ver.e[k]) > in.tolerance_m) {
        r = std::max(r, std::fabs(ver.e[k]) / in.tolerance_m);
        vmx = std::max(vmx, ver.v[k]);
        ++k;
      }
      const double xa = ver.x[k0] - vmx * Tn - reach, xb = ver.x[k - 1] + 0.25 * vmx * Tn + reach;
      std::size_t ja = static_cast<std::size_t>(std::lower_bound(cx.x.begin(), cx.x.end(), xa) - cx.x.begin());
      std::size_t jb = static_cast<std::size_t>(std::upper_bound(cx.x.begin(), cx.x.end(), xb) - cx.x.begin());
      ja = ja > 0 ? ja - 1 : 0;
      jb = std::min(n - 1, jb);
      for (std::size_t j = ja; j <= jb; ++j) ratio[j] = std::max(ratio[j], r);
    }
    // The response of the deviation to the factor, learnt per knot: a knot that exceeded in the last
    // round too, whose factor was then multiplied by q < 1, has seen its ratio go from r_prev to r;
    // with |e| ~ f^p locally, p = ln(r_prev / r) / ln(1/q). Where p < 1 (content the local model
    // does not see: kinks of the profile as given, where |e| ~ v ~ sqrt(f), or a part of |e| that
    // does not shrink with the speed, such as sample-scale roughness the probe never follows) the
    // next multiplier is (0.97/r)^(1/p) instead of 0.97/r (p bounded below by 0.5, the kink's
    // exponent, the multiplier by 0.2 per round: a smaller p overshot by far on the kinks profile of
    // the tests), a secant step in log-log that converges in a few rounds where the linear rule
    // needed tens.
    double fmin = 1;
    for (std::size_t j = 0; j < n; ++j) {
      double q = 1;
      if (ratio[j] > 1) {
        double pexp = 1;
        if (prev_ratio[j] > 1 && prev_mult[j] < 1) {
          const double pe = std::log(prev_ratio[j] / ratio[j]) / std::log(1 / prev_mult[j]);
          pexp = std::clamp(pe, 0.5, 1.0);
        }
        q = std::max(0.2, std::pow(0.97 / ratio[j], 1 / pexp));
        f[j] *= q;
      }
      prev_ratio[j] = ratio[j];
      prev_mult[j] = q;
      if (f[j] < min_factor) {
        f[j] = min_factor;
        floor_hit = true;
      }
      fmin = std::min(fmin, f[j]);
    }
    res.min_tightening = fmin;
    if (floor_hit) {
      res.status = Status::infeasible;
      res.infeasible_position_m = res.infeasible_from_m = res.infeasible_to_m = ver.position;
      res.smallest_deviation_m = ver.max_abs;
      res.message = fmt::format(
          "infeasible: near x = {} the verified deviation ({}, against {}) stays above the tolerance {} although "
          "the local bound there was tightened {:g}-fold; the surface changes there faster than the probe can "
          "follow at any usable speed. Raise the tolerance{}.",
          q_len(ver.position), q_len(ver.max_abs), res.reference, q_len(in.tolerance_m), 1 / min_factor,
          sp && va == VerifyAgainst::profile ? ", or give the stylus tip's radius (--tip-radius)" : "");
      break;
    }
  }

  // ---- Relaxation: back towards the optimum where the tightening went further than needed ----
  // The tightening scales factors over windows, with a margin, and the secant step can overshoot;
  // nothing in it raises a factor again, so the verified plan is slower than necessary wherever the
  // deviation no longer binds. Here each knot's slack is the largest verified |e| among the samples
  // within w = V T_n + reach of it (V the plan's top speed: the tightening's window, taken on both
  // sides), E_j. Where f_j < 1 and E_j < 0.97 tol the factor is raised, f_j <- min(1, f_j 0.985 tol/E_j)
  // (|e| about linear in f: the same model as the tightening, here on the safe side wherever
  // |e| ~ f^p with p < 1). The new plan is verified: kept if it holds (and is not slower); if not,
  // the knots whose windows hold an exceedance go back halfway (geometric mean of the kept and the
  // tried factor), the rest keep the raise, and it is tried again; after a second failure in a row
  // the raise is halved everywhere. At most 10 rounds; stops when no factor moves by more than 0.5 %.
  if (done && res.status == Status::ok) {
    std::vector<double> f_ok = f, v_ok = v;
    GridPlan plan_ok = plan;
    Verified ver_ok = ver;
    GridProblem gp_ok = gp;
    double jw_ok = res.jerk_window_s;
    std::vector<double> f_try = f;
    bool raise = true;  // compute new raises from the kept plan's slack (else retry the halved ones)
    for (int round = 0; round < 10; ++round) {
      const double V = *std::max_element(v_ok.begin(), v_ok.end());
      const double w = V * Tn + reach;
      auto window_max = [&](const Verified& vr, double tol_only) {
        // E_j = max |e_k| over samples with |x_k - x_j| <= w (x_k non-decreasing): sliding maximum.
        std::vector<double> E(n, 0.0);
        std::vector<std::size_t> dq(vr.e.size());
        std::size_t head = 0, tail = 0, next = 0, first = 0;
        for (std::size_t j = 0; j < n; ++j) {
          while (next < vr.e.size() && vr.x[next] <= cx.x[j] + w) {
            const double a = std::fabs(vr.e[next]);
            if (a > tol_only) {
              while (tail > head && std::fabs(vr.e[dq[tail - 1]]) <= a) --tail;
              dq[tail++] = next;
            }
            ++next;
          }
          while (first < next && vr.x[first] < cx.x[j] - w) ++first;
          while (head < tail && dq[head] < first) ++head;
          E[j] = head < tail ? std::fabs(vr.e[dq[head]]) : 0.0;
        }
        return E;
      };
      if (raise) {
        const std::vector<double> E = window_max(ver_ok, -1.0);
        bool moved = false;
        for (std::size_t j = 0; j < n; ++j) {
          f_try[j] = f_ok[j];
          if (f_ok[j] < 1 && E[j] < 0.97 * in.tolerance_m) {
            f_try[j] = std::min(1.0, f_ok[j] * 0.985 * in.tolerance_m / std::max(E[j], 1e-3 * in.tolerance_m));
            moved |= f_try[j] > f_ok[j] * 1.005;
          }
        }
        if (!moved) break;
      }
      ++res.iterations;
      if (!make_motion(f_try)) break;
      bool stopped = false;
      for (std::size_t i = 1; i + 1 < n; ++i) stopped |= v[i] <= 0 && v[i - 1] <= 0;
      Verified vt = stopped ? Verified{} : verify_table(cx, cx.x, v, true);
      if (!stopped && vt.max_abs <= in.tolerance_m && vt.duration <= ver_ok.duration) {
        f_ok = f_try;
        v_ok = v;
        plan_ok = plan;
        ver_ok = std::move(vt);
        gp_ok = gp;
        jw_ok = res.jerk_window_s;
        raise = true;
        continue;
      }
      if (stopped) break;
      // Halve the raise (in log) where the tried plan exceeds and keep it elsewhere; after a
      // second failure in a row, everywhere (the cause can lie upstream of the exceedance, beyond
      // the window: ringing after a change of acceleration decays over 1/(xi w_n)).
      const std::vector<double> X = window_max(vt, in.tolerance_m);
      bool moved = false;
      for (std::size_t j = 0; j < n; ++j)
        if ((X[j] > 0 || !raise) && f_try[j] > f_ok[j]) {
          f_try[j] = std::sqrt(f_try[j] * f_ok[j]);
          moved |= f_try[j] > f_ok[j] * 1.005;
        }
      if (!moved) break;
      raise = false;
    }
    f = f_ok;
    v = v_ok;
    plan = plan_ok;
    ver = std::move(ver_ok);
    gp = gp_ok;
    res.jerk_window_s = jw_ok;
    double fmin = 1;
    for (double fj : f) fmin = std::min(fmin, fj);
    res.min_tightening = fmin;
  }

  // ---- Result ----
  fill_motion(res, cx.x, v);
  // Simulated deviation at the knots: the series sample nearest in time.
  res.e_m.assign(n, nan);
  if (!ver.t.empty()) {
    const double dt = ver.t.size() > 1 ? ver.t[1] - ver.t[0] : 1;
    for (std::size_t i = 0; i < n; ++i) {
      const double fpos = res.t_s[i] / dt;
      std::size_t j = std::min(ver.e.size() - 1, static_cast<std::size_t>(std::max(0.0, fpos)));
      if (j + 1 < ver.e.size()) {
        const double fr = fpos - static_cast<double>(j);
        res.e_m[i] = ver.e[j] + fr * (ver.e[j + 1] - ver.e[j]);
      } else {
        res.e_m[i] = ver.e[j];
      }
    }
  }
  res.scan_time_s = ver.duration;
  res.max_deviation_m = ver.max_abs;
  res.max_deviation_position_m = ver.position;
  {
    std::vector<double> s2(n);
    for (std::size_t i = 0; i < n; ++i) s2[i] = v[i] * v[i];
    res.segments = binding_segments(cx, s2, res.a_m_s2, gp.tolerance_m, res.jerk_m_s3,
                                    in.max_jerk_m_s3 > 0 ? plan.s : std::vector<double>{});
  }
  if (done) {
    res.status = Status::ok;
    res.message = fmt::format("verified: max deviation {} <= tolerance {} after {} iteration{}", q_len(ver.max_abs),
                              q_len(in.tolerance_m), res.iterations, res.iterations == 1 ? "" : "s");
  } else if (res.status == Status::ok) {
    res.status = Status::not_converged;
    res.message = fmt::format(
        "not converged: after {} iterations the simulated deviation is {} at x = {}, above the tolerance "
        "{}; raise --max-iterations or the tolerance", res.iterations, q_len(ver.max_abs), q_len(ver.position),
        q_len(in.tolerance_m));
  }

  if (in.baselines) {
    res.constant_velocity = constant_velocity_baseline(cx);
    res.paper_strategy = paper_strategy_baseline(cx);
  }
  if (in.published) res.paper_as_published = published_baseline(cx, *in.published);

  // The result is the fastest verified motion. On uniform content (a pure sine) the local model can
  // be off systematically by a few per cent (it ignores the resonance amplification 1/(1 - r^2)); the
  // local tightening then makes the plan slightly uneven, and the bisected constant velocity can be
  // faster. In that case the fastest such baseline (verified again, as a table) is returned as the
  // plan, and the message names it as the one returned motion.
  const Baseline* chosen = nullptr;
  Verified vchosen;
  for (const auto* b : {&res.constant_velocity, &res.paper_strategy}) {
    if (res.status != Status::ok || !b->has_value() || (*b)->status != Status::ok) continue;
    const Baseline& bl = **b;
    const double best = chosen ? vchosen.duration : res.scan_time_s;
    if (!(bl.scan_time_s < best) || !(bl.max_deviation_m <= in.tolerance_m)) continue;
    if (in.max_jerk_m_s3 > 0) {  // as a table it must hold the jerk limit too
      double jm = 0;
      for (double jv : discrete_jerk(bl.x_m, bl.v_m_s)) jm = std::max(jm, std::fabs(jv));
      if (jm > in.max_jerk_m_s3) continue;
    }
    Verified vb = verify_table(cx, bl.x_m, bl.v_m_s, true);
    if (vb.max_abs > in.tolerance_m || !(vb.duration < best)) continue;
    chosen = &bl;
    vchosen = std::move(vb);
  }
  if (chosen) {
    const Baseline& bl = *chosen;
    const Verified& vb = vchosen;
    const std::size_t m = bl.x_m.size();
    fill_motion(res, bl.x_m, bl.v_m_s);
    res.e_m.assign(m, nan);
    {
      const double dt = vb.t.size() > 1 ? vb.t[1] - vb.t[0] : 1;
      for (std::size_t i = 0; i < m; ++i)
        res.e_m[i] = vb.e[std::min(vb.e.size() - 1, static_cast<std::size_t>(std::lround(res.t_s[i] / dt)))];
    }
    const double plan_time = res.scan_time_s;
    res.scan_time_s = vb.duration;
    res.max_deviation_m = vb.max_abs;
    res.max_deviation_position_m = vb.position;
    res.segments.clear();
    for (std::size_t i = 0; i + 1 < m; ++i) {
      const Binding bd = std::fabs(res.a_m_s2[i]) > 0 ? Binding::acceleration
                         : bl.v_m_s[i] >= in.max_velocity_m_s * (1 - 1e-9) ? Binding::velocity : Binding::tolerance;
      if (!res.segments.empty() && res.segments.back().binding == bd) {
        res.segments.back().to_m = bl.x_m[i + 1];
        res.segments.back().max_velocity_m_s = std::max(res.segments.back().max_velocity_m_s, std::max(bl.v_m_s[i], bl.v_m_s[i + 1]));
      } else {
        res.segments.push_back({bl.x_m[i], bl.x_m[i + 1], std::max(bl.v_m_s[i], bl.v_m_s[i + 1]), bd});
      }
    }
    res.plan_source = res.constant_velocity && chosen == &*res.constant_velocity ? "constant velocity" : "paper's strategy";
    res.message = fmt::format("verified: max deviation {} <= tolerance {}; the returned plan is the {} motion ({}), "
                              "faster than the tightened TOPP-RA plan ({}) on this profile",
                              q_len(vb.max_abs), q_len(in.tolerance_m), res.plan_source, format_quantity(vb.duration, Quantity::time),
                              format_quantity(plan_time, Quantity::time));
  }
  // Jerk: the limiter (jerk_limited) bounds the discrete jerk of the plan (the constant-velocity
  // baseline ramps by the S-curve; the paper strategy is not jerk-limited). The result's jerk is checked and a violation reported, never hidden.
  if (in.max_jerk_m_s3 > 0 && res.status == Status::ok) {
    double jmax = 0, at = nan;
    for (std::size_t i = 0; i < res.jerk_m_s3.size(); ++i)
      if (std::fabs(res.jerk_m_s3[i]) > jmax) {
        jmax = std::fabs(res.jerk_m_s3[i]);
        at = res.x_m[i];
      }
    if (jmax > in.max_jerk_m_s3 * (1 + 1e-9)) {
      res.status = Status::not_converged;
      res.message = fmt::format("jerk limit not met: the plan's discrete jerk reaches {} at x = {} (limit {})",
                                format_quantity(jmax, Quantity::jerk), q_len(at),
                                format_quantity(in.max_jerk_m_s3, Quantity::jerk));
    } else {
      res.message += fmt::format("; discrete jerk <= {} (limit {}, averaging window {})",
                                 format_quantity(jmax, Quantity::jerk), format_quantity(in.max_jerk_m_s3, Quantity::jerk),
                                 format_quantity(res.jerk_window_s, Quantity::time));
    }
  }
  return res;
}

}  // namespace scanbound

// Step 4 of plan_scan: the jerk limit (a moving average in time of the planned motion), and the
// velocity-table helpers it shares with the baselines (capped profile, discrete jerk).
#include <algorithm>
#include <cmath>

#include "plan/steps.hpp"

namespace scanbound::plan_steps {

// Velocity table for "a_max and v_max over the flats, the given velocity cap on the features":
// s_i = min(cap_i, s_{i-1} + 2 a dx) forward, then s_i = min(s_i, s_{i+1} + 2 a dx) backward
// (the fastest a_max-limited profile under the caps), from rest to rest.
// A per-knot bound a_knot (optional) limits an interval to the smaller of its ends.
std::vector<double> capped_profile(const std::vector<double>& x, std::vector<double> cap2, double a,
                                   const std::vector<double>* a_knot) {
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

double max_abs(const std::vector<double>& values) {
  double m = 0;
  for (double v : values) m = std::max(m, std::fabs(v));
  return m;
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

namespace {

// The fastest a_max-limited profile w under the caps eroded over |y - x| <= V_p Te (sliding-window
// minimum, monotone deque, O(n)); V_p must bound the speed of w, so it is raised to max w until it
// does (at most 20 times). Without `erode`, the caps as they are.
std::vector<double> eroded_profile(const std::vector<double>& x, const std::vector<double>& cap2, double& vp,
                                   double Te, double a_max, const std::vector<double>& a_knot, bool erode) {
  const std::size_t n = x.size();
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
  return w;
}

// The moving average of the motion of w over a window T, read at the knots: the motion's knot
// times t_i, interval accelerations and the running integral F(t) = int_0^t x(s) ds (x piecewise
// quadratic in t, F piecewise cubic), X = (F(t + T/2) - F(t - T/2)) / T and V = (x(t + T/2) -
// x(t - T/2)) / T sampled on a uniform time grid fine enough for the knots and the window, V read
// off at each knot position (linear in X between samples; X is increasing), at most v_max.
std::vector<double> averaged_at_knots(const std::vector<double>& x, const std::vector<double>& w, double T,
                                      double v_max) {
  const std::size_t n = x.size();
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
  // x(s) and F(s) with a moving segment pointer (queries come in increasing s); at rest at x = 0
  // before the start and at x = L after the end.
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
  return vn;
}

}  // namespace

// cap2: the caps (v^2 [m^2/s^2]) at the knots, v_max^2 where nothing but v_max holds; vp: a first
// guess of the top speed V_p [m/s] (raised until the eroded profile does not exceed it).
JerkLimited jerk_limited(const std::vector<double>& x, const std::vector<double>& cap2, double vp,
                         double a_max, const std::vector<double>& a_knot, double j_max, bool erode) {
  const std::size_t n = x.size();
  JerkLimited out;
  double factor = 1;  // lengthens both windows if sampling the mean back onto the knots added jerk
  for (int attempt = 0; attempt < 6; ++attempt) {
    // Erosion window Te = a_max / j_max (times the factor).
    const double Te = factor * a_max / j_max;
    const std::vector<double> w = eroded_profile(x, cap2, vp, Te, a_max, a_knot, erode);
    const double v_max = std::sqrt(*std::max_element(cap2.begin(), cap2.end()));
    // The window: T = A_w / j_max for the acceleration the profile reaches (A_w <= a_max, the bounds
    // may be tightened locally), no longer than the erosion window. It bounds the jerk where a
    // changes by up to A_w (onto or off a ramp); a reversal from +A_w to -A_w within T can reach
    // twice that, which the check below finds and answers with longer windows.
    double Aw = 0;
    for (std::size_t i = 0; i + 1 < n; ++i)
      Aw = std::max(Aw, std::fabs(w[i + 1] * w[i + 1] - w[i] * w[i]) / (2 * (x[i + 1] - x[i])));
    const double T = Aw > 0 ? factor * Aw / j_max : Te;
    const std::vector<double> vn = averaged_at_knots(x, w, T, v_max);
    // Reading V off between samples can exceed a_max by rounding (~1e-5): a last forward/backward
    // a_max pass under the sampled values (it only lowers v). Only the machine's a_max: the locally
    // tightened bounds a_knot shape the profile before the mean, which spreads them by design.
    std::vector<double> s2(n);
    for (std::size_t i = 0; i < n; ++i) s2[i] = vn[i] * vn[i];
    out.v = capped_profile(x, std::move(s2), a_max);
    out.window_s = T;
    out.max_jerk = max_abs(discrete_jerk(x, out.v));
    if (out.max_jerk <= j_max) break;
    factor *= 1.02 * out.max_jerk / j_max;
  }
  return out;
}

}  // namespace scanbound::plan_steps

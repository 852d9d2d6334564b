#pragma once
// Independent reference for the tests: the probe ODE integrated by Boost.Odeint.
//
//   y'' + 2 xi w_n y' + w_n^2 y = w_n^2 u(t)
//
// Integrated in the dimensionless time s = w_n t with the state (y, dy/ds), so that the
// tolerances mean the same for a 1 Hz and a 100 kHz probe. Odeint's adaptive Dormand-Prince 5(4)
// stepper with absolute and relative tolerances ~1e-12 is used; the integration is restarted at
// every "break" time (kinks of a piecewise-linear input, corners of a motion profile) so that the
// error control never has to step over a discontinuity of u' or u''.
//
// Nothing here uses the engine's discretization or closed forms: only the ODE.
#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <functional>
#include <vector>

namespace scanbound::test {

struct OdeintSettings {
  double abs_tol = 1e-13;  // on y / scale and on dy/ds / scale
  double rel_tol = 1e-12;
  double scale = 1.0;      // typical amplitude of y (the tolerances are relative to it)
};

// y(t_k) for the given (increasing, t_0 >= 0) output times, starting at t = 0 from (y0, dy/dt0).
// breaks: times where u is not smooth (integration is split there).
inline std::vector<double> odeint_response(double wn, double xi, const std::function<double(double)>& u,
                                           const std::vector<double>& times, std::vector<double> breaks = {},
                                           double y0 = 0.0, double ydot0 = 0.0, OdeintSettings set = {}) {
  namespace odeint = boost::numeric::odeint;
  using State = std::vector<double>;
  const double sc = set.scale;
  // state in scaled units: (y/sc, (dy/ds)/sc)
  auto rhs = [&](const State& x, State& dx, double s) {
    const double t = s / wn;
    dx[0] = x[1];
    dx[1] = -2 * xi * x[1] - x[0] + u(t) / sc;
  };
  auto stepper = odeint::make_controlled(set.abs_tol, set.rel_tol, odeint::runge_kutta_dopri5<State>());
  std::vector<double> events = times;
  events.insert(events.end(), breaks.begin(), breaks.end());
  std::sort(events.begin(), events.end());
  events.erase(std::unique(events.begin(), events.end()), events.end());
  State x{y0 / sc, ydot0 / wn / sc};
  double s_now = 0;
  std::vector<double> out;
  out.reserve(times.size());
  std::size_t next_out = 0;
  for (double te : events) {
    const double se = te * wn;
    if (se > s_now) {
      // initial step: a small fraction of a natural period
      odeint::integrate_adaptive(stepper, rhs, x, s_now, se, std::min(0.05, se - s_now));
      s_now = se;
    }
    while (next_out < times.size() && times[next_out] <= te) {
      out.push_back(x[0] * sc);
      ++next_out;
    }
  }
  return out;
}

// Indicated peak heights A_k = max z_m over each surface period (k-1) l <= x <= k l for a scan from
// rest at constant acceleration acc up to vmax, then uniform, over z = A sin(2 pi x/l): Odeint on a
// fine uniform time grid, each maximum refined by the parabola through its neighbours.
struct ReferencePeak {
  double x, v, height;  // position [m], velocity [m/s], A_k [m]
};
inline std::vector<ReferencePeak> odeint_accel_peaks(double wn, double xi, double A, double l, double acc, double vmax,
                                                     int periods, int n = 200000) {
  const double pi = 3.14159265358979323846;
  const double t1 = vmax / acc, d = vmax * vmax / (2 * acc);
  auto xof = [&](double t) { return t < t1 ? 0.5 * acc * t * t : d + vmax * (t - t1); };
  auto vof = [&](double t) { return t < t1 ? acc * t : vmax; };
  const double L = periods * l;
  const double T = L <= d ? std::sqrt(2 * L / acc) : t1 + (L - d) / vmax;
  std::vector<double> times(n + 1);
  for (int k = 0; k <= n; ++k) times[k] = T * k / n;
  const auto y = odeint_response(wn, xi, [&](double t) { return A * std::sin(2 * pi * xof(t) / l); }, times, {t1}, 0, 0,
                                 OdeintSettings{1e-13, 1e-12, A});
  std::vector<ReferencePeak> out;
  for (int k = 1; k <= periods; ++k) {
    int best = -1;
    for (int j = 0; j <= n; ++j) {
      const double x = xof(times[j]);
      if (x < (k - 1) * l || x > k * l) continue;
      if (best < 0 || y[j] > y[best]) best = j;
    }
    ReferencePeak pk{xof(times[best]), vof(times[best]), y[best]};
    if (best > 0 && best < n) {
      const double ym = y[best - 1], y0 = y[best], yp = y[best + 1], den = ym - 2 * y0 + yp;
      if (den < 0) {
        const double delta = 0.5 * (ym - yp) / den;
        pk.height = y0 - 0.25 * (ym - yp) * delta;
        const double t = times[best] + delta * (times[1] - times[0]);
        pk.x = xof(t);
        pk.v = vof(t);
      }
    }
    out.push_back(pk);
  }
  return out;
}

}  // namespace scanbound::test

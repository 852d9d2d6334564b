#include "scanbound/bounds.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "scanbound/error.hpp"
#include "scanbound/simulate.hpp"

namespace scanbound {

ParameterBox uncertainty_box(const Probe& p, double coverage) {
  validate(p);
  if (!(coverage > 0) || !std::isfinite(coverage))
    throw InputError("coverage", format_value(coverage), "must be a finite coverage factor > 0, e.g. 2");
  if (!p.uncertainty || !std::isfinite(p.uncertainty->natural_frequency_hz) || !std::isfinite(p.uncertainty->damping_ratio) ||
      p.uncertainty->natural_frequency_hz < 0 || p.uncertainty->damping_ratio < 0)
    throw InputError("Probe.uncertainty", p.name,
                     "gives no standard uncertainties u(f_n) and u(xi) (identify writes them into the probe file's [uncertainty])");
  const double fn = p.natural_frequency_rad_s / (2 * std::numbers::pi), xi = p.damping_ratio;
  ParameterBox b;
  b.coverage = coverage;
  b.natural_frequency_lo_hz = fn - coverage * p.uncertainty->natural_frequency_hz;
  b.natural_frequency_hi_hz = fn + coverage * p.uncertainty->natural_frequency_hz;
  b.damping_ratio_lo = xi - coverage * p.uncertainty->damping_ratio;
  b.damping_ratio_hi = xi + coverage * p.uncertainty->damping_ratio;
  if (!(b.natural_frequency_lo_hz > 0) || !(b.damping_ratio_lo > 0))
    throw InputError("coverage", format_value(coverage),
                     fmt::format("makes the box reach f_n = {} Hz, xi = {}: both must stay > 0 (a smaller coverage)",
                                 format_value(b.natural_frequency_lo_hz), format_value(b.damping_ratio_lo)));
  return b;
}

Probe probe_at(const Probe& p, double fn_hz, double xi) {
  Probe q = p;
  q.natural_frequency_rad_s = 2 * std::numbers::pi * fn_hz;
  q.damping_ratio = xi;
  q.uncertainty.reset();
  return q;
}

namespace {

// max of f over [a, b]: n samples, then golden-section search on the bracket around the best sample
// (exact when f is unimodal there; the samples are kept if the refinement finds nothing larger).
template <class F>
std::pair<double, double> maximise_1d_n(F&& f, double a, double b, int n, int golden_iterations);

template <class F>
std::pair<double, double> maximise_1d(F&& f, double a, double b, int n) {
  return maximise_1d_n(f, a, b, n, 80);
}

template <class F>
std::pair<double, double> maximise_1d_n(F&& f, double a, double b, int n, int golden_iterations) {
  if (!(b > a)) return {a, f(a)};
  double best_x = a, best = -std::numeric_limits<double>::infinity();
  int best_i = 0;
  for (int i = 0; i < n; ++i) {
    const double x = a + (b - a) * i / (n - 1);
    const double y = f(x);
    if (y > best) best = y, best_x = x, best_i = i;
  }
  double lo = a + (b - a) * std::max(0, best_i - 1) / (n - 1), hi = a + (b - a) * std::min(n - 1, best_i + 1) / (n - 1);
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < golden_iterations; ++k) {
    if (f1 < f2) {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = f(x2);
    } else {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = f(x1);
    }
  }
  if (f1 > best) best = f1, best_x = x1;
  if (f2 > best) best = f2, best_x = x2;
  return {best_x, best};
}

}  // namespace

DeviationBound steady_deviation_bound(const Probe& p, const ParameterBox& box, DeviationMeasure m, double A, double w) {
  Probe q = probe_at(p, box.natural_frequency_lo_hz, box.damping_ratio_lo);  // one copy, its f_n and xi varied
  auto dev = [&](double fn, double xi) {
    q.natural_frequency_rad_s = 2 * std::numbers::pi * fn;
    q.damping_ratio = xi;
    return std::abs(steady_deviation(q, m, A, w));
  };
  DeviationBound out;
  out.deviation_m = -1;
  auto take = [&](double fn, double xi, double d) {
    if (d > out.deviation_m) out = {d, fn, xi, false};
  };
  const double flo = box.natural_frequency_lo_hz, fhi = box.natural_frequency_hi_hz;
  const double zlo = box.damping_ratio_lo, zhi = box.damping_ratio_hi;
  if (m == DeviationMeasure::form_lag) {
    // No monotonicity: a 2-D grid, then alternating 1-D refinements from its best point.
    const int n = 121;
    double bf = flo, bz = zlo, best = -1;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double fn = flo + (fhi - flo) * i / (n - 1), xi = zlo + (zhi - zlo) * j / (n - 1);
        const double d = dev(fn, xi);
        if (d > best) best = d, bf = fn, bz = xi;
      }
    take(bf, bz, best);
    for (int pass = 0; pass < 3; ++pass) {
      const auto [fz, dz] = maximise_1d([&](double xi) { return dev(out.natural_frequency_hz, xi); }, zlo, zhi, 41);
      take(out.natural_frequency_hz, fz, dz);
      const auto [ff, df] = maximise_1d([&](double fn) { return dev(fn, out.damping_ratio); }, flo, fhi, 41);
      take(ff, out.damping_ratio, df);
    }
  } else {
    // Monotone in xi at fixed f_n (docs/bounds.md), so the extreme lies on an edge xi = xi_lo or xi_hi.
    // Along an edge, with q = (w/w_n)^2 falling as f_n rises, the measure is unimodal in q with its peak at
    //   amplitude: q* = 1 - 2 xi^2 (the peak of |H|; none for xi >= 1/sqrt 2),
    //   form:      q* = (1 + sqrt(1 + 8 xi^2))/2 (the root of -2q^2 + 2q + 4 xi^2, the sign of d|H-1|^2/dq),
    // so the edge's maximum is at its ends (the corners, below) or at f_n* = f/sqrt(q*) when that is inside.
    const double f = w / (2 * std::numbers::pi);
    for (double xi : {zlo, zhi}) {
      const double qs = m == DeviationMeasure::amplitude ? 1 - 2 * xi * xi : (1 + std::sqrt(1 + 8 * xi * xi)) / 2;
      if (!(qs > 0)) continue;
      const double fs = f / std::sqrt(qs);
      if (fs > flo && fs < fhi) take(fs, xi, dev(fs, xi));
    }
  }
  for (double fn : {flo, fhi})
    for (double xi : {zlo, zhi}) {
      const double d = dev(fn, xi);
      if (d >= out.deviation_m) out = {d, fn, xi, true};
    }
  return out;
}

AllowableVelocity allowable_velocity_bound(const Probe& p, const ParameterBox& box, DeviationMeasure m, double A,
                                           double l, double tol) {
  auto v_at = [&](double fn, double xi) { return allowable_velocity(probe_at(p, fn, xi), m, A, l, tol).velocity_m_s; };
  // v = r_c(xi) f_n l: least at f_lo for the amplitude and form measures; form_lag's r_c depends on xi only
  // too (tau w = 2 xi r), so the same holds. Over xi: dense, then refined (maximise -v).
  const double flo = box.natural_frequency_lo_hz;
  const auto [xi, neg_v] = maximise_1d([&](double z) { return -v_at(flo, z); }, box.damping_ratio_lo, box.damping_ratio_hi, 201);
  AllowableVelocity out = allowable_velocity(probe_at(p, flo, xi), m, A, l, tol);
  out.message = fmt::format("{} (worst model in the box: f_n = {:.6g} Hz, xi = {:.6g})", out.message, flo, xi);
  (void)neg_v;
  return out;
}

}  // namespace scanbound

namespace scanbound {

BoxMaximum maximise_over_box(const ParameterBox& box, const std::function<double(double, double)>& f,
                             const BoxSearch& search) {
  if (search.grid_points < 2 || search.passes < 0 || search.refine_points < 3 || search.golden_iterations < 0)
    throw InputError("BoxSearch", fmt::format("{}/{}/{}/{}", search.grid_points, search.passes, search.refine_points,
                                              search.golden_iterations),
                     "needs grid_points >= 2, passes >= 0, refine_points >= 3, golden_iterations >= 0");
  const double flo = box.natural_frequency_lo_hz, fhi = box.natural_frequency_hi_hz;
  const double zlo = box.damping_ratio_lo, zhi = box.damping_ratio_hi;
  BoxMaximum out;
  out.value = -std::numeric_limits<double>::infinity();
  auto eval = [&](double fn, double xi) {
    ++out.evaluations;
    const double v = f(fn, xi);
    if (v > out.value) {
      out.value = v, out.natural_frequency_hz = fn, out.damping_ratio = xi;
      out.at_corner = (fn == flo || fn == fhi) && (xi == zlo || xi == zhi);
    }
    return v;
  };
  // 1. The grid (its first and last points are the box's edges exactly: the corners are evaluated).
  const int n = search.grid_points;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      eval(i == n - 1 ? fhi : flo + (fhi - flo) * i / (n - 1), j == n - 1 ? zhi : zlo + (zhi - zlo) * j / (n - 1));
  // 2. Refinement: along xi at the best f_n, then along f_n at the best xi (maximise_1d: samples, then
  //    golden section on the bracket around the best sample).
  for (int pass = 0; pass < search.passes; ++pass) {
    const double fb = out.natural_frequency_hz, zb = out.damping_ratio;
    if (zhi > zlo) (void)maximise_1d_n([&](double xi) { return eval(fb, xi); }, zlo, zhi, search.refine_points, search.golden_iterations);
    const double zb2 = out.damping_ratio;
    if (fhi > flo) (void)maximise_1d_n([&](double fn) { return eval(fn, zb2); }, flo, fhi, search.refine_points, search.golden_iterations);
    if (out.natural_frequency_hz == fb && out.damping_ratio == zb) break;  // nothing better: converged
  }
  return out;
}

SimulationBound simulation_deviation_bound(const Probe& p, const ParameterBox& box, const Surface& s, const Motion& m,
                                           const SimulationOptions& opt, const BoxSearch& search) {
  SimulationOptions o = opt;
  o.keep_series = false;
  o.local_estimate = false;
  // One time step for every model: the finest the box needs (T_n / 100 is smallest at f_hi).
  if (!o.time_step_s) o.time_step_s = choose_time_step(probe_at(p, box.natural_frequency_hi_hz, p.damping_ratio), s, m);
  Probe q = probe_at(p, box.natural_frequency_lo_hz, box.damping_ratio_lo);
  SimulationBound out;
  out.time_step_s = *o.time_step_s;
  const BoxMaximum mx = maximise_over_box(
      box,
      [&](double fn, double xi) {
        q.natural_frequency_rad_s = 2 * std::numbers::pi * fn;
        q.damping_ratio = xi;
        return simulate(q, s, m, o).max_abs_deviation_m;
      },
      search);
  const SimulationResult worst = simulate(probe_at(p, mx.natural_frequency_hz, mx.damping_ratio), s, m, o);
  out.max_abs_deviation_m = worst.max_abs_deviation_m;
  out.max_abs_deviation_position_m = worst.max_abs_deviation_position_m;
  out.natural_frequency_hz = mx.natural_frequency_hz;
  out.damping_ratio = mx.damping_ratio;
  out.at_corner = mx.at_corner;
  out.models = mx.evaluations;
  return out;
}

}  // namespace scanbound

// Step 5 of plan_scan: the exact verification of a motion (engine `simulate`) against the profile
// the probe meets, its time step, and the verified deviation read at the knots.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "plan/steps.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/units.hpp"

namespace scanbound::plan_steps {

namespace {

// form:     e(t) = z_m(t) - z(t)
// form-lag: e(t) = z_m(t + tau) - z(t), tau = 2 xi / w_n, z_m between samples linearly interpolated;
//           defined for t <= t_end - tau.
Verified verify_motion(const Probe& p, const Surface& s, const Motion& m, double length, DeviationMeasure meas,
                       bool keep, std::optional<double> time_step = {}) {
  SimulationOptions opt;
  opt.length_m = length;
  // The form deviation is the engine's own e = z_m - z: without a series to keep, its summary (max |e|,
  // the first sample where it is reached, and that sample's x: simulate() takes them from the same e
  // values with the same comparison) is the answer, with no series of size N allocated. The form-lag
  // deviation reads z_m between samples, so it needs the series.
  const bool summary_only = !keep && meas == DeviationMeasure::form;
  opt.keep_series = !summary_only;
  opt.time_step_s = time_step;
  SimulationResult r;
  try {
    r = simulate(p, s, m, opt);
  } catch (const InputError& e) {
    // The simulation's own limits (its step is the planner's choice, not the caller's): the plan asks
    // for a scan too slow to verify, which the caller answers through the plan's inputs.
    if (!e.parameter().starts_with("SimulationOptions.")) throw;
    throw InputError("the planned motion", format_quantity(m.time_at(length), Quantity::time) + " long",
                     fmt::format("is too long to verify by simulation ({}): loosen PlanInput.tolerance_m, or raise "
                                 "PlanInput.min_velocity_m_s or PlanInput.max_velocity_m_s",
                                 e.rule().substr(0, e.rule().find(": "))));
  }
  Verified out;
  out.duration = r.duration_s;
  if (summary_only) {
    out.max_abs = std::max(r.max_abs_deviation_m, 0.0);
    out.position = r.max_abs_deviation_position_m;
    return out;
  }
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

}  // namespace

// Velocity table motion from knots in surface coordinates.
Motion table_from(const std::vector<double>& x, const std::vector<double>& v) {
  std::vector<double> xr(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) xr[i] = x[i] - x.front();
  return table_motion(std::move(xr), v);
}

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
Verified verify_with(const PlanContext& cx, const Motion& m, bool keep) { return verify_with_probe(cx, cx.p, m, keep); }

// For another model q of the probe (the robust plan): the same steps, at q's natural period where it is shorter.
Verified verify_with_probe(const PlanContext& cx, const Probe& q, const Motion& m, bool keep) {
  double dt = 0;  // 0: the engine's own step (choose_time_step)
  const double V = m.max_velocity();
  const double Tn = std::min(cx.Tn, 2 * std::numbers::pi / q.natural_frequency_rad_s);
  if (cx.polyline_step_m > 0 && V > 0) dt = std::min(Tn / 100, cx.polyline_step_m / V);
  if (cx.step_length_m > 0 && V > 0) {
    dt = std::min(Tn / 100, cx.step_length_m / V);
    const double zdd = V * V * cx.max_curvature_1_m + cx.in.max_acceleration_m_s2 * cx.max_slope;
    if (zdd > 0) dt = std::min(dt, std::sqrt(8e-3 * cx.in.tolerance_m / zdd));
    dt = std::max(dt, cx.sample_dx_m / V);
  }
  return verify_motion(q, cx.vsurf, m, cx.L, cx.in.measure, keep, dt > 0 ? std::optional<double>(dt) : std::nullopt);
}

Verified verify_table(const PlanContext& cx, const std::vector<double>& x, const std::vector<double>& v, bool keep) {
  return verify_with(cx, table_from(x, v), keep);
}

// The simulated deviation at the knots, from the series sampled every dt: at knot time t_i,
//   interpolated: linear between the samples j = floor(t_i/dt) and j + 1 (the TOPP-RA plan);
//   nearest:      the sample j = round(t_i/dt) (a baseline returned as the plan).
// The two readings are kept as they were (they differ by up to dt |de/dt|; one rule for both would
// change the e_m column a baseline plan writes).
std::vector<double> deviation_at_knots(const Verified& ver, const std::vector<double>& t_s, KnotReading reading) {
  const std::size_t n = t_s.size();
  std::vector<double> e(n, nan);
  if (ver.t.empty() || ver.e.empty()) return e;
  const double dt = ver.t.size() > 1 ? ver.t[1] - ver.t[0] : 1;
  const std::size_t last = ver.e.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (reading == KnotReading::nearest) {
      e[i] = ver.e[std::min(last, static_cast<std::size_t>(std::lround(t_s[i] / dt)))];
      continue;
    }
    const double fpos = t_s[i] / dt;
    const std::size_t j = std::min(last, static_cast<std::size_t>(std::max(0.0, fpos)));
    if (j + 1 < ver.e.size()) {
      const double fr = fpos - static_cast<double>(j);
      e[i] = ver.e[j] + fr * (ver.e[j + 1] - ver.e[j]);
    } else {
      e[i] = ver.e[j];
    }
  }
  return e;
}

}  // namespace scanbound::plan_steps

// Stylus lift-off (docs/liftoff.md): the contact force along a scan, its steady-state minimum on a
// sine in closed form, and an event-driven simulation with free flight.
#include "scanbound/contact.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "scanbound/error.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

const char* to_string(LiftoffStatus s) { return s == LiftoffStatus::ok ? "ok" : "never"; }
const char* to_string(ContactStatus s) { return s == ContactStatus::in_contact ? "in_contact" : "lifted_off"; }

ContactModel contact_model(const Probe& p) {
  if (!p.measuring_force_n)
    throw InputError("probe.measuring_force", "(missing)",
                     "is required for the contact force: add measuring_force = \"0.1N\" (the static measuring force) "
                     "to the probe file");
  ContactModel c;
  c.measuring_force_n = *p.measuring_force_n;
  if (p.preload_deflection_m) {
    c.preload_deflection_m = *p.preload_deflection_m;
  } else if (p.physical && p.physical->contact_stiffness_n_m > 0) {
    c.preload_deflection_m = c.measuring_force_n / p.physical->contact_stiffness_n_m;  // delta0 = F0 / k_s
  } else {
    throw InputError("probe.preload_deflection", "(missing)",
                     "is required for a probe without physical parameters: add preload_deflection = \"80um\" "
                     "(the contact's static compression F0/k) to the probe file");
  }
  if (!(c.measuring_force_n > 0 && std::isfinite(c.measuring_force_n)))
    throw InputError("probe.measuring_force", format_quantity(c.measuring_force_n, Quantity::force), "must be > 0");
  if (!(c.preload_deflection_m > 0 && std::isfinite(c.preload_deflection_m)))
    throw InputError("probe.preload_deflection", format_quantity(c.preload_deflection_m, Quantity::length), "must be > 0");
  return c;
}

namespace {
void check_sine(double amplitude_m, double spacing_m) {
  if (!(amplitude_m > 0 && std::isfinite(amplitude_m)))
    throw InputError("amplitude_m", format_value(amplitude_m), "must be a length > 0");
  if (!(spacing_m > 0 && std::isfinite(spacing_m)))
    throw InputError("spacing_m", format_value(spacing_m), "must be a length > 0");
}

// The sine (and velocity) of a closed form, for a NonFiniteResult's message (finite.hpp).
std::string sine_inputs(double amplitude_m, double spacing_m, double velocity_m_s) {
  std::string s = fmt::format("amplitude_m = {} and spacing_m = {}", format_quantity(amplitude_m, Quantity::length),
                              format_quantity(spacing_m, Quantity::length));
  if (velocity_m_s > 0) s += " at the velocity " + format_quantity(velocity_m_s, Quantity::velocity);
  return s;
}
}  // namespace

// In the steady state e = z_m - z = Im{A (H - 1) e^{j w t}} = A|H - 1| sin(w t + arg(H - 1)), so the
// force F = F0 (1 - e/delta0) is smallest where e peaks: F_min = F0 (1 - A|H - 1|/delta0).
double steady_min_contact_force(const Probe& p, const ContactModel& c, double amplitude_m, double spacing_m,
                                double velocity_m_s) {
  check_sine(amplitude_m, spacing_m);
  const double w = 2 * std::numbers::pi * velocity_m_s / spacing_m;
  const double f =
      c.measuring_force_n * (1 - amplitude_m * std::abs(frequency_response(p, w) - 1.0) / c.preload_deflection_m);
  require_finite_result(f, "steady_min_contact_force",
                        [&] { return sine_inputs(amplitude_m, spacing_m, velocity_m_s); });
  return f;
}

double steady_min_force_position(const Probe& p, double spacing_m, double velocity_m_s) {
  const double w = 2 * std::numbers::pi * velocity_m_s / spacing_m;
  const double phase = std::arg(frequency_response(p, w) - 1.0);
  double x = spacing_m * (0.25 - phase / (2 * std::numbers::pi));
  x = std::fmod(x, spacing_m);
  return x < 0 ? x + spacing_m : x;
}

// H - 1 = (q - 2j xi r)/(1 - q + 2j xi r), r = w/w_n, q = r^2, so
// |H - 1|^2 = (q^2 + 4 xi^2 q) / ((1 - q)^2 + 4 xi^2 q), rising from 0 (and, for light damping, peaking
// near q = 1 before falling to 1). |H - 1| = c, c = delta0/A, multiplied out:
//   (1 - c^2) q^2 + (4 xi^2 (1 - c^2) + 2 c^2) q - c^2 = 0;
// the lift-off velocity is its smallest positive root (the first crossing from v = 0).
LiftoffVelocity liftoff_velocity(const Probe& p, const ContactModel& c, double amplitude_m, double spacing_m) {
  check_sine(amplitude_m, spacing_m);
  validate(p);
  const double xi = p.damping_ratio, cc = c.preload_deflection_m / amplitude_m, c2 = cc * cc;
  const double a = 1 - c2, b = 4 * xi * xi * (1 - c2) + 2 * c2, k = -c2;
  std::vector<double> roots;
  if (std::abs(a) < 1e-14) {
    if (b != 0) roots.push_back(-k / b);
  } else {
    const double disc = b * b - 4 * a * k;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      // the cancellation-free pair: q1 = (-b - sign(b) sq)/(2a), q2 = k/(a q1)
      const double qa = (-b - std::copysign(sq, b)) / (2 * a);
      roots.push_back(qa);
      if (qa != 0) roots.push_back(k / (a * qa));
    }
  }
  double q = std::numeric_limits<double>::infinity();
  for (double r : roots)
    if (r > 0 && r < q) q = r;
  LiftoffVelocity out;
  if (!std::isfinite(q)) {
    out.status = LiftoffStatus::never;
    out.velocity_m_s = std::numeric_limits<double>::infinity();
    return out;
  }
  out.velocity_m_s = std::sqrt(q) * p.natural_frequency_rad_s * spacing_m / (2 * std::numbers::pi);
  require_finite_result(out.velocity_m_s, "LiftoffVelocity.velocity_m_s",
                        [&] { return sine_inputs(amplitude_m, spacing_m, 0); });
  return out;
}

namespace {

struct State {
  double u = 0, v = 0;  // stylus height [m], its velocity [m/s]
};

// Flight: u'' = -g - beta u' with g = w_n^2 delta0, beta = 2 xi w_n, solved exactly:
//   v(tau) = (v0 + g/beta) e^{-beta tau} - g/beta,
//   u(tau) = u0 - (g/beta) tau + (v0 + g/beta)(1 - e^{-beta tau})/beta.
State flight_step(const State& s, double g, double beta, double tau) {
  const double vinf = g / beta, decay = -std::expm1(-beta * tau);  // 1 - e^{-beta tau}
  return {s.u - vinf * tau + (s.v + vinf) * decay / beta, (s.v + vinf) * (1 - decay) - vinf};
}

// Contact over [tau0, tau0 + len] of a step whose input runs linearly from z0 to z1 over dt: the
// exact FOH discretization for that length (simulate.hpp discretize_foh).
State contact_step(const Probe& p, const DiscreteSystem* full, const State& s, double za, double zb, double len) {
  const DiscreteSystem sys = full ? *full : discretize_foh(p, len);
  const Eigen::Vector2d x(s.u, s.v);
  const Eigen::Vector2d y = sys.phi * x + sys.gamma0 * za + sys.gamma1 * (zb - za);
  return {y(0), y(1)};
}

}  // namespace

ContactResult simulate_contact(const Probe& p, const ContactModel& c, const Surface& s, const Motion& m,
                               const ContactOptions& opt) {
  validate(p);
  // Step 1: the time grid (as simulate's: n - 1 whole steps to the scan length).
  const double length = opt.length_m.value_or(s.length());
  if (!(length > 0 && std::isfinite(length)))
    throw InputError("ContactOptions.length_m", format_value(length), "must be a length > 0 (the surface has none)");
  const double duration = m.time_at(length);
  if (!std::isfinite(duration))
    throw InputError("motion", m.description(), fmt::format("never reaches the scan length {}", format_quantity(length, Quantity::length)));
  if (opt.time_step_s && !(*opt.time_step_s > 0 && std::isfinite(*opt.time_step_s)))
    throw InputError("ContactOptions.time_step_s", format_value(*opt.time_step_s), "must be a finite time > 0");
  double dt = opt.time_step_s ? *opt.time_step_s : choose_time_step(p, s, m);
  const double steps = std::max(1.0, std::ceil(duration / dt - 1e-9));
  if (steps + 1 > double(opt.max_samples))
    throw InputError("ContactOptions.time_step_s", format_quantity(dt, Quantity::time),
                     fmt::format("gives {:.3g} samples, more than the limit {}", steps + 1, opt.max_samples));
  const std::size_t n = std::size_t(steps) + 1;
  dt = duration / double(n - 1);

  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  const double F0 = c.measuring_force_n, d0 = c.preload_deflection_m;
  const double g = wn * wn * d0, beta = 2 * xi * wn;
  const DiscreteSystem full = discretize_foh(p, dt);
  auto height_at = [&](double t) { return s.height(s.start() + m.position(t)); };

  ContactResult r;
  r.time_step_s = dt;
  r.min_contact_force_n = F0;
  if (opt.keep_series) {
    for (auto* v : {&r.series.t, &r.series.x, &r.series.z, &r.series.u, &r.series.force}) v->reserve(n);
  }
  double z_prev = height_at(0);
  State st{z_prev, 0};  // at rest in equilibrium with z(x(0))
  bool flying = false;
  auto record = [&](double t, double z, const State& x) {
    const double e = x.u - z;
    const double force = flying ? 0.0 : F0 * (1 - e / d0);
    if (opt.keep_series) {
      r.series.t.push_back(t);
      r.series.x.push_back(m.position(t));
      r.series.z.push_back(z);
      r.series.u.push_back(x.u);
      r.series.force.push_back(force);
    }
    if (flying) {
      r.flights.back().max_gap_m = std::max(r.flights.back().max_gap_m, e - d0);
    } else if (force < r.min_contact_force_n && r.flights.empty()) {
      r.min_contact_force_n = force;
      r.min_force_time_s = t;
      r.min_force_position_m = m.position(t);
    }
  };
  record(0, z_prev, st);

  // Step 2: the steps. In each step the input z is linear from z_k to z_{k+1}. The phase's exact
  // solution is taken to the step's end; if the switching function h = u - z - delta0 changed sign
  // (contact: to > 0, flight: to < 0), the switching instant is found by bisection on the exact
  // partial-step solution, the phase flips there, and the rest of the step is taken in the new phase.
  for (std::size_t k = 1; k < n; ++k) {
    const double tk = dt * double(k - 1), z1 = height_at(dt * double(k));
    double tau0 = 0, za = z_prev;
    for (int events = 0; events < 8; ++events) {
      const double len = dt - tau0;
      auto z_at = [&](double tau) { return z_prev + (z1 - z_prev) * (tau / dt); };
      auto advance = [&](double l) {
        return flying ? flight_step(st, g, beta, l)
                      : contact_step(p, (tau0 == 0 && l == dt) ? &full : nullptr, st, za, z_at(tau0 + l), l);
      };
      auto crossed = [&](const State& x, double tau) {
        const double h = x.u - z_at(tau) - d0;
        return flying ? h < 0 : h > 0;
      };
      const State end = advance(len);
      if (!crossed(end, dt) || len <= 1e-12 * dt) {
        st = end;
        break;
      }
      double lo = 0, hi = len;
      while (hi - lo > 1e-12 * dt) {
        const double mid = 0.5 * (lo + hi);
        (crossed(advance(mid), tau0 + mid) ? hi : lo) = mid;
      }
      st = advance(hi);
      tau0 += hi;
      za = z_at(tau0);
      const double te = tk + tau0;
      if (!flying) {
        FlightInterval f;
        f.start_s = te;
        f.start_position_m = m.position(te);
        f.landed = false;
        if (r.flights.empty()) {
          r.min_contact_force_n = 0;
          r.min_force_time_s = te;
          r.min_force_position_m = f.start_position_m;
        }
        r.flights.push_back(f);
        flying = true;
      } else {
        r.flights.back().end_s = te;
        r.flights.back().end_position_m = m.position(te);
        r.flights.back().landed = true;
        flying = false;
      }
    }
    z_prev = z1;
    record(dt * double(k), z1, st);
  }
  if (flying) {
    r.flights.back().end_s = duration;
    r.flights.back().end_position_m = m.position(duration);
  }
  r.status = r.flights.empty() ? ContactStatus::in_contact : ContactStatus::lifted_off;
  require_finite(FiniteCheck("ContactResult",
                             [&] {
                               return fmt::format(
                                   "the surface {} scanned by the motion {} (probe {}, F0 = {}, preload deflection {})",
                                   s.description(), m.description(), p.name, format_quantity(F0, Quantity::force),
                                   format_quantity(d0, Quantity::length));
                             }),
                 r);
  return r;
}

// ---- The lift-off velocity by simulation ----

const char* to_string(SimulatedLiftoffStatus s) { return s == SimulatedLiftoffStatus::ok ? "ok" : "not_bracketed"; }

namespace {
void check_search(const LiftoffSearch& s) {
  if (!(s.ramp_time_constants >= 0 && std::isfinite(s.ramp_time_constants)))
    throw InputError("LiftoffSearch.ramp_time_constants", format_value(s.ramp_time_constants), "must be >= 0");
  if (!(s.settle_time_constants > 0 && std::isfinite(s.settle_time_constants)))
    throw InputError("LiftoffSearch.settle_time_constants", format_value(s.settle_time_constants), "must be > 0");
  if (!(s.judged_periods >= 1 && std::isfinite(s.judged_periods)))
    throw InputError("LiftoffSearch.judged_periods", format_value(s.judged_periods), "must be >= 1");
  if (!(s.steps_per_period >= 20 && std::isfinite(s.steps_per_period)))
    throw InputError("LiftoffSearch.steps_per_period", format_value(s.steps_per_period), "must be >= 20");
  if (!(s.relative_tolerance > 0 && s.relative_tolerance < 1))
    throw InputError("LiftoffSearch.relative_tolerance", format_value(s.relative_tolerance), "must be in (0, 1)");
}
}  // namespace

// The velocity ramps up from rest at a = v / T_ramp (T_ramp = ramp_time_constants / (xi w_n): slow
// against the probe, so the stylus follows the contact steady state of the rising frequency and no
// start-up transient lifts it off), then stays at v for settle_time_constants decay times 1/(xi w_n)
// (what is left of the ramp's transient decays as e^{-xi w_n t}). Over the next judged_periods periods
// of the sine the largest e = u - z is the steady state's: >= delta0 is lift-off.
double simulated_steady_max_deviation(const Probe& p, const ContactModel& c, double amplitude_m, double spacing_m,
                                      double velocity_m_s, const LiftoffSearch& search) {
  check_sine(amplitude_m, spacing_m);
  check_search(search);
  validate(p);
  if (!(velocity_m_s > 0 && std::isfinite(velocity_m_s)))
    throw InputError("velocity_m_s", format_value(velocity_m_s), "must be a velocity > 0");
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio, tau = 1 / (xi * wn);
  const double ramp = search.ramp_time_constants * tau, settle = search.settle_time_constants * tau;
  const double period = spacing_m / velocity_m_s, judged_from = ramp + settle;
  const double duration = judged_from + search.judged_periods * period;
  ContactOptions opt;
  opt.length_m = velocity_m_s * (duration - ramp / 2);  // the ramp covers v T_ramp / 2
  opt.time_step_s = std::min(period, 2 * std::numbers::pi / wn) / search.steps_per_period;
  opt.keep_series = true;
  const Motion m = ramp > 0 ? accel_motion(velocity_m_s / ramp, velocity_m_s) : uniform_motion(velocity_m_s);
  const ContactResult r = simulate_contact(p, c, sine_surface(amplitude_m, spacing_m), m, opt);
  double e_max = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < r.series.t.size(); ++i)
    if (r.series.t[i] >= judged_from) e_max = std::max(e_max, r.series.u[i] - r.series.z[i]);
  return e_max;
}

// Bisection on the predicate "the simulated steady state lifts off" (max e >= delta0) between a
// velocity that stays in contact and one that lifts off.
SimulatedLiftoff simulated_liftoff_velocity(const Probe& p, const ContactModel& c, double amplitude_m, double spacing_m,
                                            double low_m_s, double high_m_s, const LiftoffSearch& search) {
  if (!(low_m_s > 0 && std::isfinite(low_m_s))) throw InputError("low_m_s", format_value(low_m_s), "must be a velocity > 0");
  if (!(high_m_s > low_m_s && std::isfinite(high_m_s)))
    throw InputError("high_m_s", format_value(high_m_s), "must be a finite velocity above low_m_s");
  SimulatedLiftoff out;
  auto lifts = [&](double v) {
    ++out.simulations;
    return simulated_steady_max_deviation(p, c, amplitude_m, spacing_m, v, search) >= c.preload_deflection_m;
  };
  double lo = low_m_s, hi = high_m_s;
  if (lifts(lo) || !lifts(hi)) {
    out.status = SimulatedLiftoffStatus::not_bracketed;
    out.velocity_m_s = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  while (hi - lo > search.relative_tolerance * hi) {
    const double mid = 0.5 * (lo + hi);
    (lifts(mid) ? hi : lo) = mid;
  }
  out.velocity_m_s = 0.5 * (lo + hi);
  return out;
}

// The bracket is the closed form's value x [0.8, 1.25]; for A < delta0 the steady state lifts off only in
// a band around resonance whose upper end can be nearer, so the high end is tried closer in (1.05, 1.01).
std::vector<LiftoffSweepPoint> liftoff_sweep(const Probe& p, const ContactModel& c, const std::vector<double>& amplitudes_m,
                                             double spacing_m, const LiftoffSearch& search) {
  std::vector<LiftoffSweepPoint> out;
  for (double A : amplitudes_m) {
    LiftoffSweepPoint pt;
    pt.amplitude_m = A;
    pt.closed_form = liftoff_velocity(p, c, A, spacing_m);
    pt.simulated.status = SimulatedLiftoffStatus::not_bracketed;
    pt.simulated.velocity_m_s = std::numeric_limits<double>::quiet_NaN();
    if (pt.closed_form.status == LiftoffStatus::ok) {
      const double v = pt.closed_form.velocity_m_s;
      std::size_t sims = 0;
      for (double up : {1.25, 1.05, 1.01}) {
        pt.simulated = simulated_liftoff_velocity(p, c, A, spacing_m, 0.8 * v, up * v, search);
        sims += pt.simulated.simulations;
        if (pt.simulated.status == SimulatedLiftoffStatus::ok) break;
      }
      pt.simulated.simulations = sims;
    }
    out.push_back(pt);
  }
  return out;
}

void require_finite(const FiniteCheck& check, const ContactResult& r) {
  check("min_contact_force_n", r.min_contact_force_n)("min_force_position_m", r.min_force_position_m)(
      "min_force_time_s", r.min_force_time_s)("time_step_s", r.time_step_s);
  for (std::size_t i = 0; i < r.flights.size(); ++i) {
    const FlightInterval& f = r.flights[i];
    if (!all_finite({f.start_s, f.end_s, f.start_position_m, f.end_position_m, f.max_gap_m}))
      check.nested(fmt::format("flights[{}]", i))("start_s", f.start_s)("end_s", f.end_s)(
          "start_position_m", f.start_position_m)("end_position_m", f.end_position_m)("max_gap_m", f.max_gap_m);
  }
  const ContactSeries& S = r.series;
  check.series("series.t", S.t)
      .series("series.x", S.x)
      .series("series.z", S.z)
      .series("series.u", S.u)
      .series("series.force", S.force);
}

}  // namespace scanbound

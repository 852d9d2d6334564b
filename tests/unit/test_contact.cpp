// Stylus lift-off (docs/liftoff.md) against independent references: the lift-off velocity's closed
// form against bisection on the steady deviation (deviation.hpp allowable_velocity, its own code), the
// steady minimum force against the simulated steady state, and the free flight against an
// event-driven Boost.Odeint integration (dense-output Dormand-Prince 5(4), stop at the sign change of
// the switching function, bisection on the dense output, restart with the other phase's equation).
#include <gtest/gtest.h>

#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include "scanbound/contact.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace {
using namespace scanbound;

constexpr double A = 40e-6, L = 2e-3;

ContactModel model(double delta0) { return {0.1, delta0}; }

TEST(Liftoff, VelocityClosedFormMatchesBisectionOnTheSteadyDeviation) {
  // Lift-off where A|H - 1| = delta0: the first velocity at which the form deviation reaches delta0.
  for (const char* name : {"paper-table1", "paper-prototype"}) {
    const Probe p = builtin_probe(name);
    for (double c : {0.05, 0.5, 0.999, 1.0, 1.001, 3.0, 20.0}) {
      const LiftoffVelocity v = liftoff_velocity(p, model(c * A), A, L);
      const AllowableVelocity ref = allowable_velocity(p, DeviationMeasure::form, A, L, c * A);
      ASSERT_EQ(v.status, LiftoffStatus::ok) << name << " c " << c;
      EXPECT_NEAR(v.velocity_m_s, ref.velocity_m_s, 1e-9 * ref.velocity_m_s) << name << " c " << c;
      EXPECT_NEAR(steady_min_contact_force(p, model(c * A), A, L, v.velocity_m_s), 0.0, 1e-9);
    }
  }
  // |H - 1| peaks at about 1/(2 xi) = 25: a preload of 30 A is never overcome in the steady state.
  const LiftoffVelocity never = liftoff_velocity(builtin_probe("paper-table1"), model(30 * A), A, L);
  EXPECT_EQ(never.status, LiftoffStatus::never);
  EXPECT_EQ(allowable_velocity(builtin_probe("paper-table1"), DeviationMeasure::form, A, L, 30 * A).status,
            AllowableStatus::unbounded);
}

TEST(Liftoff, SteadyMinimumForceMatchesTheSimulatedSteadyState) {
  const Probe p = builtin_probe("paper-table1");
  const ContactModel c = model(0.5 * A);
  const double v = 0.5 * liftoff_velocity(p, c, A, L).velocity_m_s;
  // 0.45 s: the transient has decayed by e^{-xi w_n t} = 1e-4; the last two periods are steady.
  const double length = 0.45 * v;
  ContactOptions opt;
  opt.length_m = length;
  const ContactResult r = simulate_contact(p, c, sine_surface(A, L), uniform_motion(v), opt);
  ASSERT_EQ(r.status, ContactStatus::in_contact);
  double fmin = 1e9, xmin = 0;
  for (std::size_t k = 0; k < r.series.t.size(); ++k)
    if (r.series.x[k] > length - 2 * L && r.series.force[k] < fmin) { fmin = r.series.force[k]; xmin = r.series.x[k]; }
  EXPECT_NEAR(fmin, steady_min_contact_force(p, c, A, L, v), 2e-4 * c.measuring_force_n);
  EXPECT_NEAR(std::fmod(xmin, L), steady_min_force_position(p, L, v), 2e-3 * L);
}

// Event-driven reference: u'' = w_n^2 (z - u) - 2 xi w_n u' in contact, u'' = -w_n^2 delta0 - 2 xi w_n u'
// in flight, switching where u - z - delta0 changes sign.
struct ReferenceRun {
  std::vector<double> switches;  // lift-off, landing, lift-off, ... times [s]
  std::vector<double> u;         // u at the requested times [m]
};
ReferenceRun odeint_flight(double wn, double xi, double d0, double v, double T, const std::vector<double>& times) {
  namespace odeint = boost::numeric::odeint;
  using S = std::array<double, 2>;  // (u/A, u'/(A w_n)), time s = w_n t
  const double w = 2 * std::numbers::pi * v / L / wn;  // dimensionless surface frequency
  bool flying = false;
  auto zs = [&](double s) { return std::sin(w * s); };
  auto rhs = [&](const S& x, S& dx, double s) {
    dx[0] = x[1];
    dx[1] = (flying ? -d0 / A : zs(s) - x[0]) - 2 * xi * x[1];
  };
  auto h = [&](const S& x, double s) { return x[0] - zs(s) - d0 / A; };
  auto stepper = odeint::make_dense_output(1e-13, 1e-12, odeint::runge_kutta_dopri5<S>());
  ReferenceRun out;
  S x{0, 0};
  double s = 0;
  const double send = T * wn;
  std::size_t next = 0;
  stepper.initialize(x, s, 0.01);
  while (s < send) {
    stepper.do_step(rhs);
    const double s1 = stepper.current_time();
    S xa;
    // outputs inside this step
    while (next < times.size() && times[next] * wn <= s1) {
      stepper.calc_state(times[next] * wn, xa);
      out.u.push_back(xa[0] * A);
      ++next;
    }
    const bool crossed = flying ? h(stepper.current_state(), s1) < 0 : h(stepper.current_state(), s1) > 0;
    if (crossed) {
      double lo = stepper.previous_time(), hi = s1;
      while (hi - lo > 1e-13) {
        const double mid = 0.5 * (lo + hi);
        stepper.calc_state(mid, xa);
        ((flying ? h(xa, mid) < 0 : h(xa, mid) > 0) ? hi : lo) = mid;
      }
      stepper.calc_state(hi, xa);
      out.switches.push_back(hi / wn);
      flying = !flying;
      // outputs computed past the switch in this step are recomputed after the restart
      while (next > 0 && times[next - 1] * wn > hi) { --next; out.u.pop_back(); }
      x = xa;
      s = hi;
      stepper.initialize(x, s, 0.001);
      continue;
    }
    s = s1;
  }
  while (next < times.size()) {
    out.u.push_back(stepper.current_state()[0] * A);
    ++next;
  }
  return out;
}

TEST(Liftoff, FreeFlightMatchesEventDrivenOdeint) {
  const Probe p = builtin_probe("paper-table1");
  const ContactModel c = model(0.5 * A);
  const double v = 1.3 * liftoff_velocity(p, c, A, L).velocity_m_s;
  ContactOptions opt;
  opt.length_m = 8e-3;
  opt.time_step_s = 2 * std::numbers::pi / p.natural_frequency_rad_s / 2000;
  const ContactResult r = simulate_contact(p, c, sine_surface(A, L), uniform_motion(v), opt);
  ASSERT_EQ(r.status, ContactStatus::lifted_off);
  ASSERT_GE(r.flights.size(), 3u);
  EXPECT_EQ(r.min_contact_force_n, 0.0);
  std::vector<double> times;
  const std::size_t stride = 50;
  for (std::size_t k = 0; k < r.series.t.size(); k += stride) times.push_back(r.series.t[k]);
  const ReferenceRun ref = odeint_flight(p.natural_frequency_rad_s, p.damping_ratio, c.preload_deflection_m, v,
                                         r.series.t.back(), times);
  std::vector<double> sw;
  for (const auto& f : r.flights) {
    sw.push_back(f.start_s);
    if (f.landed) sw.push_back(f.end_s);
  }
  ASSERT_EQ(sw.size(), ref.switches.size());
  const double Tn = 2 * std::numbers::pi / p.natural_frequency_rad_s;
  // The engine's input is the sine linear between samples: its error ~(w dt)^2/12 = 5e-7 of A here,
  // which a flight carries on as a velocity error (observed: switches within 6e-6 T_n, u within 2.4e-5 A).
  for (std::size_t i = 0; i < sw.size(); ++i) EXPECT_NEAR(sw[i], ref.switches[i], 3e-5 * Tn) << i << " of " << sw.size();
  ASSERT_EQ(ref.u.size(), times.size());
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(r.series.u[i * stride], ref.u[i], 1e-4 * A) << times[i];
  EXPECT_NEAR(r.min_force_position_m, v * ref.switches.front(), 3e-5 * Tn * v);
}

TEST(Liftoff, ContactModelFromTheProbeFile) {
  const Probe p = parse_probe_toml(
      "measuring_force = \"50mN\"\npreload_deflection = \"20um\"\n[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\n");
  const ContactModel c = contact_model(p);
  EXPECT_DOUBLE_EQ(c.measuring_force_n, 0.05);
  EXPECT_DOUBLE_EQ(c.preload_deflection_m, 20e-6);
  const Probe back = parse_probe_toml(probe_to_toml(p));
  EXPECT_DOUBLE_EQ(*back.measuring_force_n, 0.05);
  // a physical probe: delta0 = F0 / k_s (Table 1: k_s = 574 N/m)
  Probe t1 = builtin_probe("paper-table1");
  t1.measuring_force_n = 0.0574;
  EXPECT_NEAR(contact_model(t1).preload_deflection_m, 1e-4, 1e-15);
  EXPECT_THROW((void)contact_model(builtin_probe("paper-prototype")), InputError);
  Probe modal = builtin_probe("paper-prototype");
  modal.measuring_force_n = 0.1;
  EXPECT_THROW((void)contact_model(modal), InputError);
  EXPECT_THROW((void)parse_probe_toml("measuring_force = \"0.1\"\n[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\n"),
               InputError);
}

}  // namespace

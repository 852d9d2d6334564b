// plan_scan's extensions (issue 14): the robust plan over the model box (docs/bounds.md), the least
// contact force (docs/liftoff.md) and the plan for the residual after compensation (docs/compensation.md),
// each against an independent computation: the engine `simulate` at the box's corners and at random
// interior models (not the planner's verification), the closed-form lift-off velocity solved here by
// bisection on |H(j w) - 1| from complex arithmetic, and the exact inverse of the nominal model applied
// to a Boost.Odeint integration of the true model.
#include <gtest/gtest.h>

#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "scanbound/bounds.hpp"
#include "scanbound/contact.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/simulate.hpp"

using namespace scanbound;

namespace {
constexpr double two_pi = 2 * std::numbers::pi;

Probe uncertain_probe() {
  Probe p = probe_from_modal(160, 0.02);
  p.uncertainty = ProbeUncertainty{2.0, 0.003, "test"};
  return p;
}

// The scan: z = 40 um sin(2 pi x / 2 mm) over 8 mm, tolerance 1 um, v_max 200 mm/s, a_max 2 m/s^2.
PlanInput sine_input(double tol) {
  PlanInput in;
  in.tolerance_m = tol;
  in.max_velocity_m_s = 0.2;
  in.max_acceleration_m_s2 = 2;
  in.length_m = 8e-3;
  in.baselines = false;
  return in;
}
const Surface& sine() {
  static const Surface s = sine_surface(40e-6, 2e-3);
  return s;
}

// max |e| of the plan's motion for the model (f_n, xi) by the engine, at a step of T_n / 200.
double simulated_max(const Probe& p, const PlanResult& r, double fn, double xi) {
  SimulationOptions opt;
  opt.length_m = r.x_m.back() - r.x_m.front();
  opt.keep_series = false;
  opt.time_step_s = 1 / (fn * 200);
  return simulate(probe_at(p, fn, xi), r.verification_surface, plan_motion(r), opt).max_abs_deviation_m;
}
}  // namespace

// The robust plan holds the tolerance at the four corners of the box and at 16 random interior models
// (the engine at a finer step than the planner's verification), and the plan made for the nominal model
// alone does not (below resonance the lower f_n deviates more): the box changes the plan.
TEST(PlanRobust, HoldsTheToleranceAtTheCornersAndInsideTheBox) {
  const Probe p = uncertain_probe();
  const double tol = 1e-6;
  PlanInput in = sine_input(tol);
  const PlanResult nominal = plan_scan(p, sine(), in);
  in.uncertainty = uncertainty_box(p, 2);
  const PlanResult r = plan_scan(p, sine(), in);
  ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
  ASSERT_TRUE(r.robust);
  EXPECT_LE(r.robust->max_deviation_m, tol);
  EXPECT_LT(r.robust->planned_tolerance_m, tol);
  EXPECT_GT(r.scan_time_s, nominal.scan_time_s);  // holding the box costs time
  const ParameterBox& b = *in.uncertainty;
  double worst_nominal = 0;
  for (double fn : {b.natural_frequency_lo_hz, b.natural_frequency_hi_hz})
    for (double xi : {b.damping_ratio_lo, b.damping_ratio_hi}) {
      EXPECT_LE(simulated_max(p, r, fn, xi), tol * (1 + 1e-3)) << fn << " Hz, xi " << xi;
      worst_nominal = std::max(worst_nominal, simulated_max(p, nominal, fn, xi));
    }
  EXPECT_GT(worst_nominal, tol * 1.001);
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> uf(b.natural_frequency_lo_hz, b.natural_frequency_hi_hz),
      uz(b.damping_ratio_lo, b.damping_ratio_hi);
  for (int i = 0; i < 16; ++i) {
    const double fn = uf(rng), xi = uz(rng);
    EXPECT_LE(simulated_max(p, r, fn, xi), tol * (1 + 1e-3)) << fn << " Hz, xi " << xi;
  }
}

// --min-contact-force: F = F0 (1 - e/delta0) >= F_min bounds e <= delta0 (1 - F_min/F0) = 1 um here
// (F0 = 0.1 N, delta0 = 2 um, F_min = 0.05 N). On the sine the plan's top speed is then the velocity
// at which the steady contact force reaches F_min: the lift-off closed form with delta0 replaced by the
// bound, v_c, solved here by bisection on A |H(j w) - 1| = 1 um. The plan stays at or below v_c and comes
// within 15 % of it (the ringing of the start from rest, decaying with 1/(xi w_n) = 50 ms, is still there
// on the 8 mm scan and takes its share of the bound); the contact simulation (free flight modelled) finds no lift-off and F >= F_min.
TEST(PlanContact, TopSpeedIsTheClosedFormContactVelocity) {
  Probe p = probe_from_modal(160, 0.02);
  p.measuring_force_n = 0.1;
  p.preload_deflection_m = 2e-6;
  PlanInput in = sine_input(10e-6);  // a loose tolerance: the contact force binds
  in.min_contact_force_n = 0.05;
  const PlanResult r = plan_scan(p, sine(), in);
  ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
  ASSERT_TRUE(r.contact);
  EXPECT_NEAR(r.contact->deviation_limit_m, 1e-6, 1e-18);
  const double wn = two_pi * 160, A = 40e-6, l = 2e-3;
  auto dev = [&](double v) {
    const double w = two_pi * v / l;
    const std::complex<double> H = wn * wn / std::complex<double>(wn * wn - w * w, 2 * 0.02 * wn * w);
    return A * std::abs(H - 1.0);
  };
  double lo = 0, hi = 0.2;
  for (int k = 0; k < 100; ++k) ((dev(0.5 * (lo + hi)) < 1e-6) ? lo : hi) = 0.5 * (lo + hi);
  const double vc = lo;
  // The same velocity from the library's lift-off closed form with the contact model's delta0 set to the bound.
  const LiftoffVelocity lv = liftoff_velocity(p, ContactModel{0.1, 1e-6}, A, l);
  EXPECT_NEAR(lv.velocity_m_s, vc, 1e-9 * vc);
  double vmax = 0;
  for (double v : r.v_m_s) vmax = std::max(vmax, v);
  EXPECT_LE(vmax, vc * 1.005);
  EXPECT_GE(vmax, vc * 0.85);  // the start-up transient (tau = 1/(xi w_n) = 50 ms) costs the rest (11 % here)
  EXPECT_FALSE(r.contact->lifted_off);
  EXPECT_GE(r.contact->verified_min_contact_force_n, 0.05 * (1 - 1e-9));
  EXPECT_LE(r.contact->verified_min_contact_force_n, 0.06);  // the constraint is used, not idle
  // Independently: the contact simulation of the plan's motion.
  ContactOptions co;
  co.keep_series = false;
  co.length_m = 8e-3;
  const ContactResult cr = simulate_contact(p, contact_model(p), sine(), plan_motion(r), co);
  EXPECT_EQ(cr.status, ContactStatus::in_contact);
  EXPECT_GE(cr.min_contact_force_n, 0.05 * (1 - 1e-6));
}

TEST(PlanContact, NeedsTheProbesMeasuringForceAndAForceBelowIt) {
  Probe p = probe_from_modal(160, 0.02);
  PlanInput in = sine_input(1e-6);
  in.min_contact_force_n = 0.05;
  try {
    (void)plan_scan(p, sine(), in);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "probe.measuring_force");
  }
  p.measuring_force_n = 0.04;
  p.preload_deflection_m = 2e-6;
  try {
    (void)plan_scan(p, sine(), in);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "PlanInput.min_contact_force_n");
  }
}

namespace {
// The true model's response y (state y, y') to z(x(t)) along the plan's motion by Boost.Odeint, and its
// exact compensation with the nominal model: z_c = y + (2 xi_m / w_m) y' + y''/w_m^2 (1/H_m applied),
// y'' = w_t^2 (z - y) - 2 xi_t w_t y' from the true model's ODE. Returns max |z_c - z| over the scan.
double exact_compensation_residual(const PlanResult& r, double fn_true, double xi_true, double fn_model, double xi_model) {
  namespace odeint = boost::numeric::odeint;
  using State = std::array<double, 2>;
  const Motion m = plan_motion(r);
  const double L = r.x_m.back() - r.x_m.front(), T = m.time_at(L);
  const double wt = two_pi * fn_true, wm = two_pi * fn_model;
  auto z = [&](double t) { return r.verification_surface.height(r.x_m.front() + m.position(std::min(t, T))); };
  auto rhs = [&](const State& x, State& dx, double t) {
    dx[0] = x[1];
    dx[1] = wt * wt * (z(t) - x[0]) - 2 * xi_true * wt * x[1];
  };
  State x{0, 0};
  const double dt = 1 / (fn_true * 400);
  auto stepper = odeint::make_controlled(1e-14, 1e-11, odeint::runge_kutta_dopri5<State>());
  double worst = 0, t = 0;
  while (t < T) {
    const double t1 = std::min(T, t + dt);
    odeint::integrate_adaptive(stepper, rhs, x, t, t1, dt / 4);
    t = t1;
    const double ydd = wt * wt * (z(t) - x[0]) - 2 * xi_true * wt * x[1];
    const double zc = x[0] + 2 * xi_model / wm * x[1] + ydd / (wm * wm);
    worst = std::max(worst, std::abs(zc - z(t)));
  }
  return worst;
}
}  // namespace

// plan --compensated with f_n known to 0.5 % and xi to 5 %: the plan bounds |e| by (T - floor)/rho,
// rho = 3 (0.005) + 0.05 = 0.065, so it is faster than the plan at T; its motion, scanned by a probe whose
// f_n and xi are off by those errors (each sign) and compensated exactly with the nominal model, leaves a
// residual within T. The time saved is the uncompensated plan's time (made separately here) minus its own.
TEST(PlanCompensated, ResidualAfterExactCompensationStaysWithinTheTolerance) {
  const Probe p = probe_from_modal(160, 0.02);
  const double tol = 1e-6;
  PlanInput in = sine_input(tol);
  in.compensation = CompensationModel{0.005, 0.05, 0};
  const PlanResult r = plan_scan(p, sine(), in);
  ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
  ASSERT_TRUE(r.compensation);
  EXPECT_NEAR(r.compensation->residual_factor, 0.065, 1e-15);
  EXPECT_NEAR(r.compensation->deviation_tolerance_m, tol / 0.065, 1e-15);
  EXPECT_LE(r.compensation->residual_bound_m, tol);
  EXPECT_GT(r.max_deviation_m, 5 * tol);  // it scans fast: the uncompensated deviation is far above T
  const PlanResult plain = plan_scan(p, sine(), sine_input(tol));
  ASSERT_EQ(plain.status, PlanStatus::ok);
  EXPECT_DOUBLE_EQ(r.compensation->uncompensated_scan_time_s, plain.scan_time_s);
  EXPECT_NEAR(r.compensation->time_saved_s, plain.scan_time_s - r.scan_time_s, 1e-12);
  EXPECT_GT(r.compensation->time_saved_s, 0);
  EXPECT_GT(r.compensation->speedup, 1.5);
  for (double sf : {-1.0, 1.0})
    for (double sx : {-1.0, 1.0}) {
      const double res = exact_compensation_residual(r, 160 * (1 + sf * 0.005), 0.02 * (1 + sx * 0.05), 160, 0.02);
      EXPECT_LE(res, tol) << sf << " " << sx;
    }
  // With the exact model nothing is left but the integration's error.
  EXPECT_LT(exact_compensation_residual(r, 160, 0.02, 160, 0.02), 1e-9);
}

TEST(PlanCompensated, RejectsAnExactModelAndAFloorAboveTheTolerance) {
  const Probe p = probe_from_modal(160, 0.02);
  PlanInput in = sine_input(1e-6);
  in.compensation = CompensationModel{0, 0, 0};
  EXPECT_THROW((void)plan_scan(p, sine(), in), InputError);
  in.compensation = CompensationModel{0.005, 0.05, 2e-6};
  try {
    (void)plan_scan(p, sine(), in);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "PlanInput.tolerance_m");
  }
}

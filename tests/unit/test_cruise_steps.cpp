// Cruise steps (session 11; SimulationOptions::constant_velocity_shortcut, docs/stepped_threads.md
// "Cruise steps"): steps at the samples inside a stretch of constant velocity take their input from
// the profile and their coefficients linearized about a cached step. Shown here: (a) a trapezoid and
// a table with constant stretches over sampled polylines (uniform, decimal-rounded positions, and
// slightly non-uniform) against Boost.Odeint; (b) the same against the general steps
// (constant_velocity_shortcut = false, the path verified against Odeint in test_step_at_samples.cpp)
// within the stated bound; (c) random block sizes and threads 1 vs 2 to the bit; (d) motions without
// a constant-velocity stretch unchanged to the bit.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "reference/odeint_reference.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "probe_variants.hpp"

using namespace scanbound;

namespace {

// n samples 1 um apart, positions as a CSV reader parses "0.000123" (decimal text: the spacing varies
// by ~1e-10 relative, as in bench/cli_speed.py's profile), or with a relative jitter of the spacing;
// heights two sines (2 um at 2.5 mm, 0.5 um at 0.8 mm) and 50 nm of noise.
Surface cruise_profile(std::size_t n, double jitter, unsigned seed = 5) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.05e-6);
  std::uniform_real_distribution<double> jit(-jitter, jitter);
  SampledProfile sp;
  sp.x.resize(n);
  sp.z.resize(n);
  double x = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sp.x[i] = jitter > 0 ? x : std::stod(fmt::format("{:.6f}", static_cast<double>(i) * 1e-6));
    x += 1e-6 * (1 + jit(rng));
    const double xi = sp.x[i];
    sp.z[i] = 2e-6 * std::sin(2 * std::numbers::pi * xi / 2.5e-3) +
              0.5e-6 * std::sin(2 * std::numbers::pi * xi / 0.8e-3 + 1) + noise(rng);
  }
  return sampled_surface(std::move(sp), "cruise test profile");
}

// A velocity table over the profile's first `length` m: accelerate, a constant stretch, a change, a
// second constant stretch, decelerate (knots at samples and between them). The steps of 1 um stay
// below the cap T_n / 100 at 150 Hz (v > 15 mm/s): one step per sample interval.
Motion stretch_table(double length) {
  return table_motion({0, 0.1e-3, 0.4e-3, 0.55e-3, 0.7e-3, length - 0.2e-3, length},
                      {0.0, 20e-3, 20e-3, 17e-3, 17e-3, 17e-3, 0.0});
}

SimulationOptions at_samples(double length, bool shortcut) {
  SimulationOptions o;
  o.length_m = length;
  o.step_at_samples = true;
  o.constant_velocity_shortcut = shortcut;
  return o;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

// (a): z_m at every step against Odeint (dopri5, abs/rel 1e-13 / 1e-12 of the scaled state, restarted
// at the breakpoints: every step's end, which are the crossings and the knots).
double worst_against_odeint(const Probe& p, const Surface& s, const Motion& m, const SimulationResult& r) {
  const auto& S = r.series;
  std::vector<double> breaks = S.t;
  for (double tk : m.knot_times())
    if (tk < r.duration_s) breaks.push_back(tk);
  const auto ref = scanbound::test::odeint_response(
      p.natural_frequency_rad_s, p.damping_ratio, [&](double t) { return s.height(m.position(t)); }, S.t, breaks,
      S.z[0], 0, scanbound::test::OdeintSettings{1e-13, 1e-12, 1e-6});
  EXPECT_EQ(ref.size(), S.t.size());
  double worst = 0;
  for (std::size_t k = 0; k < std::min(ref.size(), S.t.size()); ++k) worst = std::max(worst, std::fabs(ref[k] - S.z_m[k]));
  return worst;
}

// (b): the shortcut against the general steps on the same motion. The times are the same (both from
// the crossings, Motion::times_at, and the knots); x differs by the rounding of x(t_k) (a few ulp),
// z by that times the slope, and the coefficients by rounding (docs/stepped_threads.md): the bound
// on e is 1e-12 of the profile's largest |z| (2.5e-18 m here; observed ~1e-20 m).
void expect_close_to_general(const Probe& p, const Surface& s, const Motion& m, double length) {
  const SimulationResult fast = simulate(p, s, m, at_samples(length, true));
  const SimulationResult general = simulate(p, s, m, at_samples(length, false));
  ASSERT_EQ(fast.samples, general.samples);
  EXPECT_GT(fast.constant_velocity_steps, 0u);
  EXPECT_EQ(general.constant_velocity_steps, 0u);
  EXPECT_EQ(fast.series.t, general.series.t);
  EXPECT_EQ(fast.duration_s, general.duration_s);
  EXPECT_EQ(fast.time_step_s, general.time_step_s);
  EXPECT_EQ(fast.series.v, general.series.v);
  const double bound = 1e-12 * max_abs(s.sampled()->z);
  double de = 0, dx = 0;
  for (std::size_t k = 0; k < fast.samples; ++k) {
    de = std::max(de, std::fabs(fast.series.e[k] - general.series.e[k]));
    dx = std::max(dx, std::fabs(fast.series.x[k] - general.series.x[k]));
  }
  EXPECT_LE(de, bound);
  EXPECT_LE(dx, 4 * std::numeric_limits<double>::epsilon() * length);
  EXPECT_NEAR(fast.max_abs_deviation_m, general.max_abs_deviation_m, bound);
  EXPECT_NEAR(fast.max_abs_deviation_position_m, general.max_abs_deviation_position_m, 1e-15);
  EXPECT_NEAR(fast.rms_deviation_m, general.rms_deviation_m, bound);
  ::testing::Test::RecordProperty("max_delta_e_m", fmt::format("{:.3g}", de));
}

}  // namespace

// (a) + (b) The trapezoid (a cruise over ~97 % of the samples) over decimal-rounded uniform samples:
// Odeint within 1e-15 m (2 um profile), and the general steps within 1e-12 max |z|; nearly every
// cruise step takes cached coefficients.
TEST(CruiseSteps, TrapezoidOverUniformSamplesMatchesOdeintAndTheGeneralSteps) {
  const Probe p = test::probe_with(150, 0.3);
  const double L = 3.5e-3;
  const Surface s = cruise_profile(3600, 0);
  const Motion m = trapezoid_motion(20e-3, 4.0, L);
  const SimulationResult r = simulate(p, s, m, at_samples(L, true));
  EXPECT_GT(r.constant_velocity_steps, 0.9 * static_cast<double>(r.samples));
  EXPECT_GT(r.cached_coefficient_steps, 0.8 * static_cast<double>(r.samples));
  EXPECT_LE(worst_against_odeint(p, s, m, r), 1e-15);
  expect_close_to_general(p, s, m, L);
}

// (a) + (b) A table with two constant stretches, over uniform and over slightly non-uniform samples
// (spacing +- 1e-6 and +- 1e-3 relative: the cached coefficients need at most 8 step lengths per
// 256 steps, so the second takes the series but still the profile's input), and the uniform motion.
TEST(CruiseSteps, TableStretchesOverUniformAndJitteredSamples) {
  const Probe p = test::probe_with(150, 0.05);
  const double L = 3.0e-3;
  for (double jitter : {0.0, 1e-6, 1e-3}) {
    SCOPED_TRACE(fmt::format("jitter {:g}", jitter));
    const Surface s = cruise_profile(3200, jitter);
    const Motion m = stretch_table(L);
    const SimulationResult r = simulate(p, s, m, at_samples(L, true));
    EXPECT_GT(r.constant_velocity_steps, 0.5 * static_cast<double>(r.samples));
    if (jitter == 0) {
      EXPECT_GT(r.cached_coefficient_steps, 0.4 * static_cast<double>(r.samples));
    }
    if (jitter == 1e-3) {
      EXPECT_EQ(r.cached_coefficient_steps, 0u);
    }
    EXPECT_LE(worst_against_odeint(p, s, m, r), 1e-15);
    expect_close_to_general(p, s, m, L);
  }
  const Surface s = cruise_profile(3200, 0);
  const Motion u = uniform_motion(15e-3);
  const SimulationResult r = simulate(p, s, u, at_samples(L, true));
  EXPECT_GE(r.constant_velocity_steps + 2, r.samples);
  EXPECT_LE(worst_against_odeint(p, s, u, r), 1e-15);
  expect_close_to_general(p, s, u, L);
}

// (c) Random block sizes, summary only, and threads 1 vs 2 (a run of > 16000 steps, so the second
// thread prepares groups): the same summary and samples, to the bit.
TEST(CruiseSteps, BlocksAndThreadsGiveTheSameSummaryToTheBit) {
  const Probe p = test::probe_with(150, 0.3);
  const double L = 39e-3;
  const Surface s = cruise_profile(40000, 0);
  const Motion m = trapezoid_motion(30e-3, 4.0, L);
  SimulationOptions o = at_samples(L, true);
  o.keep_series = false;
  std::vector<double> e1;
  o.on_block = [&](const SimulationBlock& b) { e1.insert(e1.end(), b.e.begin(), b.e.end()); };
  const SimulationResult one = simulate(p, s, m, o);
  ASSERT_GT(one.samples, 20000u);
  EXPECT_GT(one.cached_coefficient_steps, 0.9 * static_cast<double>(one.samples));
  std::mt19937 rng(17);
  std::uniform_int_distribution<std::size_t> block(1, 5000);
  for (unsigned threads : {1u, 2u})
    for (int trial = 0; trial < 2; ++trial) {
      SimulationOptions b = o;
      b.threads = threads;
      b.block_samples = block(rng);
      std::vector<double> e;
      b.on_block = [&](const SimulationBlock& blk) { e.insert(e.end(), blk.e.begin(), blk.e.end()); };
      const SimulationResult r = simulate(p, s, m, b);
      EXPECT_EQ(r.samples, one.samples);
      EXPECT_EQ(r.max_abs_deviation_m, one.max_abs_deviation_m);
      EXPECT_EQ(r.max_abs_deviation_position_m, one.max_abs_deviation_position_m);
      EXPECT_EQ(r.rms_deviation_m, one.rms_deviation_m);
      EXPECT_EQ(r.duration_s, one.duration_s);
      EXPECT_EQ(r.constant_velocity_steps, one.constant_velocity_steps);
      EXPECT_EQ(e, e1) << "threads " << threads;
    }
}

// (d) Motions without a stretch of constant velocity (a table accelerating everywhere, a jerk-limited
// S-curve, which reports none) take the general steps: the same series to the bit with the shortcut
// on or off.
TEST(CruiseSteps, VariableVelocityMotionsAreUnchangedToTheBit) {
  const Probe p = test::probe_with(150, 0.3);
  const double L = 3.0e-3;
  const Surface s = cruise_profile(3200, 0);
  const Motion table = table_motion({0, 0.5e-3, 1.2e-3, 2.0e-3, L}, {2e-3, 15e-3, 25e-3, 12e-3, 4e-3});
  const Motion scurve = scurve_motion(20e-3, 4.0, 2000.0, L);
  EXPECT_TRUE(table.constant_velocity_runs().size() == 1);  // after the last knot only
  EXPECT_TRUE(scurve.constant_velocity_runs().empty());
  for (const Motion* m : {&table, &scurve}) {
    const SimulationResult a = simulate(p, s, *m, at_samples(L, true));
    const SimulationResult b = simulate(p, s, *m, at_samples(L, false));
    EXPECT_EQ(a.constant_velocity_steps, 0u);
    EXPECT_EQ(a.series.t, b.series.t);
    EXPECT_EQ(a.series.x, b.series.x);
    EXPECT_EQ(a.series.e, b.series.e);
    EXPECT_EQ(a.max_abs_deviation_m, b.max_abs_deviation_m);
    EXPECT_EQ(a.rms_deviation_m, b.rms_deviation_m);
  }
}

// The runs a motion reports: a trapezoid's cruise between its knots (and after its end), a table's
// v_i = v_{i+1} intervals joined, the uniform motion's whole time.
TEST(CruiseSteps, ConstantVelocityRunsOfTheMotions) {
  const Motion trap = trapezoid_motion(20e-3, 4.0, 3e-3);
  const auto tr = trap.constant_velocity_runs();
  ASSERT_EQ(tr.size(), 2u);
  const double t1 = 20e-3 / 4.0;  // v / a
  EXPECT_NEAR(tr[0].t_begin_s, t1, 1e-15);
  EXPECT_NEAR(tr[0].t_end_s, t1 + (3e-3 - 2 * 0.5 * 4.0 * t1 * t1) / 20e-3, 1e-15);
  EXPECT_EQ(tr[0].velocity_m_s, 20e-3);
  EXPECT_TRUE(std::isinf(tr[1].t_end_s));
  const auto st = stretch_table(3e-3).constant_velocity_runs();
  ASSERT_EQ(st.size(), 3u);  // 0.1..0.4 mm at 20 mm/s, 0.55 mm..L - 0.2 mm at 17 mm/s (joined), after the end
  EXPECT_EQ(st[0].velocity_m_s, 20e-3);
  EXPECT_EQ(st[1].velocity_m_s, 17e-3);
  const auto un = uniform_motion(5e-3).constant_velocity_runs();
  ASSERT_EQ(un.size(), 1u);
  EXPECT_EQ(un[0].t_begin_s, 0.0);
  EXPECT_TRUE(std::isinf(un[0].t_end_s));
}

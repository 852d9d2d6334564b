// Steps at the samples on several threads (issue 11, target 5; SimulationOptions::threads): the input
// side of each group of steps is prepared by other threads while the calling one runs the recurrence,
// the summary and the observer, in the same order on the same values, so every result is the same to
// the bit as on one thread: checked here on several profiles and motions at 1, 2 and 3 threads, with
// the series kept (every column, the local estimate, the peaks) and streamed (on_block), and for a
// plan whose verifications run so. The one-thread result itself is checked against Boost.Odeint and a
// fine uniform run in test_step_at_samples.cpp; the case with 3 threads runs three preparers for two
// cores, so the groups are prepared out of order and the ring wraps.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "scanbound/motion.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"

using namespace scanbound;

namespace {

// Uneven spacing (5 .. 15 um) and random heights on a 2 um waviness: a kink at every sample.
Surface rough_profile(int samples, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dx(5e-6, 15e-6), dz(-1e-6, 1e-6);
  SampledProfile sp;
  double x = 0;
  for (int i = 0; i < samples; ++i) {
    sp.x.push_back(x);
    sp.z.push_back(dz(rng) + 2e-6 * std::sin(2 * std::numbers::pi * x / 1e-3));
    x += dx(rng);
  }
  return sampled_surface(std::move(sp), "rough test profile");
}

// Uniform 1 um spacing, two sines and 50 nm noise (bench/cli_speed.py's profile, shorter).
Surface uniform_profile(int samples) {
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0, 0.05e-6);
  SampledProfile sp;
  for (int i = 0; i < samples; ++i) {
    const double x = i * 1e-6;
    sp.x.push_back(x);
    sp.z.push_back(2e-6 * std::sin(2 * std::numbers::pi * x / 2.5e-3) + 0.5e-6 * std::sin(2 * std::numbers::pi * x / 0.8e-3 + 1) +
                   nd(rng));
  }
  return sampled_surface(std::move(sp), "uniform test profile");
}

// A velocity table on knots every `dx` over [0, L], its speed varying between vmin and vmax (the
// shape of a plan: accelerating and decelerating everywhere, knots between the samples).
Motion wavy_table(double L, double dx, double vmin, double vmax) {
  std::vector<double> x, v;
  for (double xi = 0; xi < L; xi += dx) {
    x.push_back(xi);
    v.push_back(vmin + (vmax - vmin) * (0.5 + 0.5 * std::sin(2 * std::numbers::pi * xi / 0.7e-3)));
  }
  x.push_back(L);
  v.push_back(vmin);
  return table_motion(std::move(x), std::move(v));
}

void expect_same(const SimulationResult& a, const SimulationResult& b, const std::string& what) {
  EXPECT_EQ(a.samples, b.samples) << what;
  EXPECT_EQ(a.duration_s, b.duration_s) << what;
  EXPECT_EQ(a.time_step_s, b.time_step_s) << what;
  EXPECT_EQ(a.max_abs_deviation_m, b.max_abs_deviation_m) << what;
  EXPECT_EQ(a.max_abs_deviation_position_m, b.max_abs_deviation_position_m) << what;
  EXPECT_EQ(a.rms_deviation_m, b.rms_deviation_m) << what;
  EXPECT_EQ(a.max_abs_local_deviation_m, b.max_abs_local_deviation_m) << what;
  EXPECT_EQ(a.max_abs_local_deviation_position_m, b.max_abs_local_deviation_position_m) << what;
  const auto& S = a.series;
  const auto& T = b.series;
  EXPECT_EQ(S.t, T.t) << what;
  EXPECT_EQ(S.x, T.x) << what;
  EXPECT_EQ(S.v, T.v) << what;
  EXPECT_EQ(S.a, T.a) << what;
  EXPECT_EQ(S.z, T.z) << what;
  EXPECT_EQ(S.z_m, T.z_m) << what;
  EXPECT_EQ(S.e, T.e) << what;
  EXPECT_EQ(S.e_local, T.e_local) << what;
  ASSERT_EQ(a.peaks.size(), b.peaks.size()) << what;
  for (std::size_t k = 0; k < a.peaks.size(); ++k) {
    EXPECT_EQ(a.peaks[k].position_m, b.peaks[k].position_m) << what << " peak " << k;
    EXPECT_EQ(a.peaks[k].indicated_height_m, b.peaks[k].indicated_height_m) << what << " peak " << k;
    EXPECT_EQ(a.peaks[k].velocity_m_s, b.peaks[k].velocity_m_s) << what << " peak " << k;
  }
}

struct Streamed {
  SimulationResult r;
  std::vector<double> t, v, z_m, e;  // the on_block columns
  std::size_t blocks = 0;
};
Streamed streamed(const Probe& p, const Surface& s, const Motion& m, SimulationOptions o) {
  Streamed out;
  o.keep_series = false;
  o.on_block = [&](const SimulationBlock& b) {
    EXPECT_EQ(b.first, out.t.size());
    out.t.insert(out.t.end(), b.t.begin(), b.t.end());
    out.v.insert(out.v.end(), b.v.begin(), b.v.end());
    out.z_m.insert(out.z_m.end(), b.z_m.begin(), b.z_m.end());
    out.e.insert(out.e.end(), b.e.begin(), b.e.end());
    ++out.blocks;
  };
  out.r = simulate(p, s, m, o);
  return out;
}

}  // namespace

// Kept series (every column, the local estimate, the peaks) and streamed blocks, on 1, 2 and 3
// threads: the same to the bit. The runs have 2e4 .. 1.5e5 steps (more than the 16384 below which a
// run keeps to one thread).
TEST(SteppedThreads, SameResultToTheBitOnOneTwoAndThreeThreads) {
  const Probe p = builtin_probe("paper-table1");
  struct Case {
    std::string name;
    Surface s;
    Motion m;
    double length;
  };
  const Surface rough = rough_profile(3000, 7), uniform = uniform_profile(60000);
  const std::vector<Case> cases = {
      {"rough profile, accelerating and decelerating table", rough,
       table_motion({0, 0.3e-3, 0.9e-3, 1.6e-3, 2.2e-3, 2.9e-3, 4e-3, 30e-3}, {0.0, 8e-3, 12e-3, 12e-3, 3e-3, 9e-3, 0.0, 40e-3}),
       25e-3},
      {"uniform profile, plan-like table on knots every 2.5 um", uniform, wavy_table(60e-3, 2.5e-6, 40e-3, 90e-3), 59e-3},
      {"uniform profile, constant-velocity trapezoid", uniform, trapezoid_motion(65e-3, 2.0, 60e-3), 59e-3},
      {"sine surface (no samples: steps of the cap), trapezoid", sine_surface(2e-6, 1e-3), trapezoid_motion(20e-3, 0.5, 40e-3),
       40e-3},
  };
  for (const Case& c : cases) {
    SimulationOptions o;
    o.length_m = c.length;
    o.step_at_samples = true;
    o.local_estimate = true;
    o.local_cutoff_m = 0.25e-3;
    o.peak_spacing_m = 1e-3;
    o.threads = 1;
    const SimulationResult one = simulate(p, c.s, c.m, o);
    ASSERT_GT(one.samples, 20000u) << c.name;
    const Streamed one_s = streamed(p, c.s, c.m, o);
    for (unsigned th : {2u, 3u}) {
      const std::string what = c.name + ", " + std::to_string(th) + " threads";
      o.threads = th;
      expect_same(one, simulate(p, c.s, c.m, o), what);
      const Streamed s = streamed(p, c.s, c.m, o);
      EXPECT_EQ(s.r.max_abs_deviation_m, one_s.r.max_abs_deviation_m) << what;
      EXPECT_EQ(s.r.rms_deviation_m, one_s.r.rms_deviation_m) << what;
      EXPECT_EQ(s.blocks, one_s.blocks) << what;
      EXPECT_EQ(s.t, one.series.t) << what;
      EXPECT_EQ(s.v, one.series.v) << what;
      EXPECT_EQ(s.z_m, one.series.z_m) << what;
      EXPECT_EQ(s.e, one.series.e) << what;
    }
  }
}

// A plan of a sampled profile verified at its samples (every round's verification and the baselines'
// with SimulationOptions::threads = PlanInput.threads): the same plan, deviation, knot readings and
// baselines on 1, 2 and 3 threads.
TEST(SteppedThreads, SamePlanOnOneTwoAndThreeThreads) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = uniform_profile(40000);
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  in.threads = 1;
  const PlanResult one = plan_scan(p, s, in);
  ASSERT_EQ(one.status, PlanStatus::ok) << one.message;
  ASSERT_TRUE(one.verification_at_samples);
  for (unsigned th : {2u, 3u}) {
    in.threads = th;
    const PlanResult r = plan_scan(p, s, in);
    const std::string what = std::to_string(th) + " threads";
    EXPECT_EQ(r.iterations, one.iterations) << what;
    EXPECT_EQ(r.scan_time_s, one.scan_time_s) << what;
    EXPECT_EQ(r.max_deviation_m, one.max_deviation_m) << what;
    EXPECT_EQ(r.max_deviation_position_m, one.max_deviation_position_m) << what;
    EXPECT_EQ(r.v_m_s, one.v_m_s) << what;
    EXPECT_EQ(r.e_m, one.e_m) << what;
    ASSERT_TRUE(r.constant_velocity && one.constant_velocity) << what;
    EXPECT_EQ(r.constant_velocity->velocity_m_s, one.constant_velocity->velocity_m_s) << what;
    EXPECT_EQ(r.constant_velocity->max_deviation_m, one.constant_velocity->max_deviation_m) << what;
    ASSERT_TRUE(r.paper_strategy && one.paper_strategy) << what;
    EXPECT_EQ(r.paper_strategy->v_m_s, one.paper_strategy->v_m_s) << what;
  }
}

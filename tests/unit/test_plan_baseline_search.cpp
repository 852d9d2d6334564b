// The baselines' searches and tables (src/plan/baselines.cpp, session 10; docs/plan-setup.md).
// - The paper strategy's feature search (secant step and bracket where the strategy's rule crept):
//   on the 12 mm noisy test profile at 0.3 um, where the rule ended over the tolerance (`exceeds`,
//   0.301 um after its rounds), the strategy now holds. Its motion is simulated again by the engine,
//   independently of the verification: uniformly at 1/16 of a sample spacing per step (not at the
//   samples), with the series kept and max |z_m - z| taken here.
// - A baseline's table reused by fastest_verified_motion (the paper's last round, the constant
//   velocity's table verified beside the rounds) gives what verifying it again gives, to the bit; and
//   the plan is the same on one and two threads where a baseline is the returned plan.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "../../src/plan/steps.hpp"  // internal: fastest_verified_motion and the baselines' tables
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "support.hpp"

namespace scanbound {
namespace {

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// max |z_m - z| of a velocity table simulated uniformly at `dx_step` of travel per step at its top speed.
double fine_max_deviation(const Probe& p, const Surface& s, const Baseline& b, double length, double dx_step,
                          double& duration) {
  SimulationOptions opt;
  opt.length_m = length;
  opt.time_step_s = dx_step / *std::max_element(b.v_m_s.begin(), b.v_m_s.end());
  opt.keep_series = true;
  std::vector<double> x(b.x_m.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = b.x_m[i] - b.x_m.front();
  const SimulationResult r = simulate(p, s, table_motion(x, b.v_m_s), opt);
  double emax = 0;
  for (std::size_t k = 0; k < r.series.t.size(); ++k) emax = std::max(emax, std::fabs(r.series.z_m[k] - r.series.z[k]));
  duration = r.duration_s;
  return emax;
}

TEST(PlanBaselineSearch, PaperStrategyHoldsOnTheNoisyProfileAndTheEngineAgrees) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = load_surface_csv(test::source_path("tests/reference/noisy_plan/noisy_profile.csv"));
  PlanInput in;
  in.tolerance_m = 0.3e-6;
  in.threads = 1;
  const PlanResult r = plan_scan(p, s, in);
  ASSERT_TRUE(r.paper_strategy.has_value());
  const Baseline& b = *r.paper_strategy;
  EXPECT_EQ(b.status, BaselineStatus::ok) << b.description << ": " << b.max_deviation_m;
  EXPECT_LE(b.max_deviation_m, in.tolerance_m);
  double duration = 0;
  const double emax = fine_max_deviation(p, s, b, 12e-3, 1e-6 / 16, duration);
  // The fine uniform run resolves the same samples: within 1 % of the tolerance of the verification.
  EXPECT_NEAR(emax, b.max_deviation_m, 0.01 * in.tolerance_m);
  EXPECT_LE(emax, 1.01 * in.tolerance_m);
  EXPECT_NEAR(duration, b.scan_time_s, 1e-9);
}

// fastest_verified_motion with the baselines' tables made beforehand, and without them (it verifies
// them itself): the same verification to the bit. The plan's own duration is set above both
// baselines' so that each is a candidate.
TEST(PlanBaselineSearch, ReusedTablesAreTheVerificationToTheBit) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = load_surface_csv(test::source_path("tests/reference/plan_profiles/sine-0.8mm.csv"));
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  in.threads = 1;
  const plan_steps::PlanContext cx = plan_steps::planning_surface_and_grid(p, s, in);
  PlanResult res;
  plan_steps::BaselineTables tables;
  res.constant_velocity = plan_steps::constant_velocity_baseline(cx);
  res.paper_strategy = plan_steps::paper_strategy_baseline(cx, &tables.paper_strategy);
  ASSERT_EQ(res.paper_strategy->status, BaselineStatus::ok);
  ASSERT_TRUE(tables.paper_strategy.has_value());
  plan_steps::PlanRounds rounds;
  rounds.verified = true;
  rounds.best.ver.duration = 1e9;
  for (int which = 0; which < 2; ++which) {
    plan_steps::BaselineTables made;
    PlanResult only = res;
    if (which == 0) {
      only.constant_velocity.reset();  // the paper strategy is the candidate: its last round's table
      made.paper_strategy = tables.paper_strategy;
    } else {
      only.paper_strategy.reset();  // the constant velocity: its table as baseline_tasks makes it beside the rounds
      plan_steps::VerifyWants wants;
      wants.knots = plan_steps::KnotReading::nearest;
      made.constant_velocity = plan_steps::verify_table(cx, only.constant_velocity->x_m, only.constant_velocity->v_m_s, wants);
    }
    const plan_steps::ReturnedMotion a = plan_steps::fastest_verified_motion(cx, only, rounds, made);
    const plan_steps::ReturnedMotion b = plan_steps::fastest_verified_motion(cx, only, rounds);
    ASSERT_NE(a.baseline, nullptr) << which;
    ASSERT_EQ(a.baseline, b.baseline) << which;
    EXPECT_EQ(bits(a.ver.max_abs), bits(b.ver.max_abs)) << which;
    EXPECT_EQ(bits(a.ver.position), bits(b.ver.position)) << which;
    EXPECT_EQ(bits(a.ver.duration), bits(b.ver.duration)) << which;
    EXPECT_EQ(bits(a.ver.time_step), bits(b.ver.time_step)) << which;
    ASSERT_EQ(a.ver.e_knots.size(), b.ver.e_knots.size()) << which;
    for (std::size_t i = 0; i < a.ver.e_knots.size(); ++i)
      ASSERT_EQ(bits(a.ver.e_knots[i]), bits(b.ver.e_knots[i])) << which << " knot " << i;
  }
}

// Where the constant velocity is the returned plan (its table verified beside the rounds on two
// threads, after them on one), the result is the same to the bit, and its deviation holds when the
// engine simulates the returned motion again at 1/16 of the 2 um sample spacing per step.
TEST(PlanBaselineSearch, ReturnedBaselineTheSameOnOneAndTwoThreads) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = load_surface_csv(test::source_path("tests/reference/plan_profiles/sine-0.8mm.csv"));
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  auto run = [&](unsigned t) {
    in.threads = t;
    return plan_scan(p, s, in);
  };
  const PlanResult a = run(1), b = run(2);
  ASSERT_EQ(a.status, PlanStatus::ok) << a.message;
  EXPECT_EQ(a.plan_source, "constant velocity");
  EXPECT_EQ(a.plan_source, b.plan_source);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(bits(a.scan_time_s), bits(b.scan_time_s));
  EXPECT_EQ(bits(a.max_deviation_m), bits(b.max_deviation_m));
  ASSERT_EQ(a.e_m.size(), b.e_m.size());
  for (std::size_t i = 0; i < a.e_m.size(); ++i) EXPECT_EQ(bits(a.e_m[i]), bits(b.e_m[i])) << i;
  Baseline returned;
  returned.x_m = a.x_m;
  returned.v_m_s = a.v_m_s;
  double duration = 0;
  const double emax = fine_max_deviation(p, s, returned, a.x_m.back() - a.x_m.front(), 2e-6 / 16, duration);
  EXPECT_NEAR(emax, a.max_deviation_m, 0.01 * in.tolerance_m);
  EXPECT_LE(emax, 1.01 * in.tolerance_m);
  EXPECT_NEAR(duration, a.scan_time_s, 1e-9);
}

}  // namespace
}  // namespace scanbound

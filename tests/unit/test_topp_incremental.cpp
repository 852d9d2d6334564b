// The incremental planning pass (issue 11 target 5, session 11): replan_on_grid after a change of the
// tolerance at some knots against a fresh full plan_on_grid of the changed problem, bit for bit (the
// full pass is itself checked against the pre-session-10 reference in test_topp_speed.cpp). Random
// grids; changed sets of one knot, a window, scattered knots, none and all; increases and decreases;
// chains of changes as the planner's rounds make them; infeasible outcomes and replans from them; one
// and two threads. Then the planner's rounds on a noisy profile like the 1e6-sample benchmark's (made
// here, smaller): the candidate's plan after each round and after the relaxation, every pass but the
// first incremental, is the full pass's plan of its tolerances.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../../src/plan/steps.hpp"  // internal: the planner's rounds (plan_verify_tighten, relax)
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"
#include "topp_problems.hpp"

namespace scanbound {
namespace {

using test::Problem;
using test::same_bits;

::testing::AssertionResult same_vector(const char* what, const std::vector<double>& a, const std::vector<double>& b,
                                       std::size_t from = 0) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << what << " sizes " << a.size() << " vs " << b.size();
  for (std::size_t i = from; i < a.size(); ++i)
    if (!same_bits(a[i], b[i])) return ::testing::AssertionFailure() << what << "[" << i << "] = " << a[i] << " vs " << b[i];
  return ::testing::AssertionSuccess();
}

// Equal to the bit: status, fail index, the sets (above the fail index when infeasible), s, u, dt, time.
::testing::AssertionResult identical(const GridPlan& a, const GridPlan& b) {
  if (a.status != b.status) return ::testing::AssertionFailure() << "status " << to_string(a.status) << " vs " << to_string(b.status);
  if (a.fail_index != b.fail_index) return ::testing::AssertionFailure() << "fail_index " << a.fail_index << " vs " << b.fail_index;
  const std::size_t from = a.status == GridStatus::ok ? 0 : a.fail_index + 1;
  for (auto r : {same_vector("k_lo", a.k_lo, b.k_lo, from), same_vector("k_hi", a.k_hi, b.k_hi, from)})
    if (!r) return r;
  if (a.status != GridStatus::ok) return ::testing::AssertionSuccess();
  for (auto r : {same_vector("s", a.s, b.s), same_vector("u", a.u, b.u), same_vector("dt_s", a.dt_s, b.dt_s)})
    if (!r) return r;
  if (!same_bits(a.time_s, b.time_s)) return ::testing::AssertionFailure() << "time " << a.time_s << " vs " << b.time_s;
  return ::testing::AssertionSuccess();
}

Problem random_problem(std::mt19937& rng, std::size_t n, int variant) { return test::random_problem(rng, n, variant, 50e-3); }

// The knots a change touches: 0 none, 1 one knot, 2 a window, 3 scattered, 4 all, 5 the first or the
// last knot (the grid's ends).
std::vector<std::size_t> changed_set(std::mt19937& rng, std::size_t n, int kind) {
  std::uniform_int_distribution<std::size_t> K(0, n - 1);
  std::vector<std::size_t> c;
  switch (kind) {
    case 1: c.push_back(K(rng)); break;
    case 2: {
      const std::size_t w = 1 + K(rng) % std::max<std::size_t>(1, n / 20), a = K(rng) % (n - w + 1);
      for (std::size_t i = a; i < a + w; ++i) c.push_back(i);
      break;
    }
    case 3:
      for (int j = 0; j < 12; ++j) c.push_back(K(rng));
      std::sort(c.begin(), c.end());
      c.erase(std::unique(c.begin(), c.end()), c.end());
      break;
    case 4:
      for (std::size_t i = 0; i < n; ++i) c.push_back(i);
      break;
    case 5: c.push_back(K(rng) % 2 ? n - 1 : 0); break;
    default: break;
  }
  return c;
}

// Multiplies the tolerance at the changed knots by factors in [0.3, 1) (dir < 0), (1, 2] (dir > 0) or
// either (dir = 0), or (infeasible) by 1e-4 at one of them.
void change_tolerance(std::mt19937& rng, GridProblem& gp, const std::vector<std::size_t>& c, int dir, bool infeasible) {
  std::uniform_real_distribution<double> U(0, 1);
  for (std::size_t i : c) {
    const bool up = dir > 0 || (dir == 0 && U(rng) < 0.5);
    gp.tolerance_m[i] *= up ? 1 + U(rng) : 0.3 + 0.7 * U(rng);
  }
  if (infeasible && !c.empty()) gp.tolerance_m[c[c.size() / 2]] *= 1e-4;
}

// One replan checked: against the fresh full pass, and s unchanged outside [changed_from, changed_to).
::testing::AssertionResult replan_matches(const Probe& p, const GridProblem& gp, const GridLimits& lim,
                                          const std::vector<std::size_t>& changed, GridPlan& plan) {
  const std::vector<double> old_s = plan.s;
  const bool had_plan = plan.status == GridStatus::ok;
  replan_on_grid(p, gp, lim, changed, plan);
  GridLimits one = lim;
  one.threads = 1;
  const GridPlan fresh = plan_on_grid(p, gp, one);
  if (auto r = identical(plan, fresh); !r) return r;
  if (had_plan && plan.status == GridStatus::ok)
    for (std::size_t i = 0; i < old_s.size(); ++i)
      if ((i < plan.changed_from || i >= plan.changed_to) && !same_bits(old_s[i], plan.s[i]))
        return ::testing::AssertionFailure() << "s[" << i << "] changed outside [" << plan.changed_from << ", "
                                             << plan.changed_to << ")";
  return ::testing::AssertionSuccess();
}

TEST(ToppIncremental, SameAsTheFullPassToTheBitOnRandomChanges) {
  const char* probes[] = {"paper-table1", "paper-eq10", "paper-prototype"};
  std::mt19937 rng(1117);
  int infeasible = 0, ok = 0;
  for (int variant = 0; variant < 45; ++variant) {
    const Probe p = builtin_probe(probes[variant % 3]);
    Problem pr = random_problem(rng, 500 + static_cast<std::size_t>(variant) * 37, variant);
    const std::size_t n = pr.gp.x_m.size();
    GridPlan plan = plan_on_grid(p, pr.gp, pr.lim);
    for (int kind = 0; kind <= 5; ++kind)
      for (int dir = -1; dir <= 1; ++dir) {
        const std::vector<std::size_t> c = changed_set(rng, n, kind);
        const bool make_infeasible = (variant + kind + dir) % 7 == 0;
        change_tolerance(rng, pr.gp, c, dir, make_infeasible);
        ASSERT_TRUE(replan_matches(p, pr.gp, pr.lim, c, plan))
            << "variant " << variant << " kind " << kind << " dir " << dir << " knots " << c.size();
        (plan.status == GridStatus::ok ? ok : infeasible)++;
        if (make_infeasible && !c.empty()) {  // back to a feasible tolerance: a replan from the infeasible plan
          pr.gp.tolerance_m[c[c.size() / 2]] *= 1e4;
          ASSERT_TRUE(replan_matches(p, pr.gp, pr.lim, c, plan)) << "variant " << variant << " back from infeasible";
        }
      }
  }
  EXPECT_GT(infeasible, 10);
  EXPECT_GT(ok, 200);
}

// One and two threads: on two the incremental walk runs on one thread when the change reaches less than a
// part of the split, else the split full pass runs; either way the one-thread full pass's plan to the bit.
// A one-knot change computes few knots on either.
TEST(ToppIncremental, SameOnOneAndTwoThreadsAndSmallChangesComputeFewKnots) {
  const Probe p = builtin_probe("paper-table1");
  std::mt19937 rng(23);
  std::size_t single_computed = 0, singles = 0;
  for (int variant = 0; variant < 8; ++variant) {
    Problem pr = random_problem(rng, 30000, (variant / 2) * 2);  // uniform knots, form-lag and form alternate
    pr.lim.threads = 1 + variant % 2;  // one thread: the walk has no budget; two: at most N/2 knots
    const std::size_t n = pr.gp.x_m.size();
    GridPlan plan = plan_on_grid(p, pr.gp, pr.lim);
    for (int kind : {1, 2, 3, 4, 1, 0, 1}) {
      const std::vector<std::size_t> c = changed_set(rng, n, kind);
      change_tolerance(rng, pr.gp, c, 0, false);
      ASSERT_TRUE(replan_matches(p, pr.gp, pr.lim, c, plan)) << "variant " << variant << " kind " << kind;
      if (kind == 1 && plan.status == GridStatus::ok) {
        single_computed += plan.computed_knots;
        ++singles;
      }
      if (kind == 0) {
        EXPECT_EQ(plan.computed_knots, 0u);
      }
    }
  }
  // A one-knot change is absorbed within a feature or so: far fewer knots than the 2 N of a full pass.
  ASSERT_GT(singles, 0u);
  EXPECT_LT(single_computed / singles, 30000u / 4) << "mean knots computed per one-knot change";
}

// Rounds as the planner makes them: the tolerance tightened where a (made-up) deviation exceeds, then
// relaxed elsewhere; every replan of the chain against the full pass.
TEST(ToppIncremental, ChainsOfChangesLikeTheRounds) {
  const Probe p = builtin_probe("paper-table1");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  for (int variant = 0; variant < 8; ++variant) {
    Problem pr = random_problem(rng, 4000, variant);
    const std::size_t n = pr.gp.x_m.size();
    GridPlan plan = plan_on_grid(p, pr.gp, pr.lim);
    for (int round = 0; round < 8; ++round) {
      std::vector<std::size_t> c;
      const double centre = U(rng), width = 0.002 + 0.05 * U(rng), q = round < 5 ? 0.6 + 0.35 * U(rng) : 1.2;
      for (std::size_t i = 0; i < n; ++i)
        if (std::fabs(static_cast<double>(i) / static_cast<double>(n) - centre) < width) {
          pr.gp.tolerance_m[i] *= q;
          c.push_back(i);
        }
      ASSERT_TRUE(replan_matches(p, pr.gp, pr.lim, c, plan)) << "variant " << variant << " round " << round;
    }
  }
}

TEST(ToppIncremental, RejectsUnsortedOrOutOfRangeKnots) {
  const Probe p = builtin_probe("paper-table1");
  std::mt19937 rng(3);
  Problem pr = random_problem(rng, 100, 0);
  GridPlan plan = plan_on_grid(p, pr.gp, pr.lim);
  const std::vector<std::size_t> unsorted = {5, 3}, twice = {4, 4}, outside = {100};
  for (const auto* c : {&unsorted, &twice, &outside})
    EXPECT_THROW(replan_on_grid(p, pr.gp, pr.lim, *c, plan), InputError);
}

// The planner's rounds on a noisy profile shaped like the 1e6-sample benchmark's (bench/cli_speed.py:
// two sines and 50 nm of noise, 1 um apart; here 8 mm). make_motion replans incrementally; after the
// tightening rounds and after the relaxation the candidate's plan and velocity are the full pass's for
// its tolerances, to the bit (by induction: each round planned what the full pass plans, so the rounds,
// factors and motions are the ones the full pass gave).
TEST(ToppIncremental, PlannerRoundsOnANoisyProfileKeepTheFullPassPlans) {
  const Probe p = builtin_probe("paper-table1");
  const std::size_t n = 8001;
  std::mt19937 rng(2026);
  std::normal_distribution<double> N(0, 50e-9);
  SampledProfile prof;
  prof.x.resize(n);
  prof.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = 1e-6 * static_cast<double>(i);
    prof.x[i] = x;
    prof.z[i] = 2e-6 * std::sin(2 * std::numbers::pi * x / 2.5e-3) + 0.5e-6 * std::sin(2 * std::numbers::pi * x / 0.8e-3) + N(rng);
  }
  const Surface s = sampled_surface(std::move(prof));
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  in.max_acceleration_m_s2 = 5;
  in.baselines = false;
  in.threads = 1;
  const plan_steps::PlanContext cx = plan_steps::planning_surface_and_grid(p, s, in);
  plan_steps::PlanRounds r = plan_steps::plan_verify_tighten(cx);
  ASSERT_TRUE(r.verified) << "rounds " << r.iterations;
  EXPECT_GT(r.iterations, 1);
  const auto check = [&](const plan_steps::Candidate& c, const char* when) {
    GridLimits lim;
    lim.max_velocity_m_s = in.max_velocity_m_s;
    lim.min_velocity_m_s = in.min_velocity_m_s;
    lim.max_acceleration_m_s2 = in.max_acceleration_m_s2;
    lim.measure = in.measure;
    std::vector<double> tol(cx.x.size());
    for (std::size_t i = 0; i < tol.size(); ++i) tol[i] = c.f[i] * in.tolerance_m;
    EXPECT_TRUE(same_vector("tolerance", c.gp.tolerance_m, tol)) << when;
    const GridPlan fresh = plan_on_grid(p, c.gp, lim);
    EXPECT_TRUE(identical(c.plan, fresh)) << when;
    std::vector<double> v(fresh.s.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sqrt(fresh.s[i]);
    EXPECT_TRUE(same_vector("v", c.v, v)) << when;
  };
  check(r.best, "after the tightening rounds");
  // Every round, not only the last: the rounds again, stopped after 1, 2, ... of them (PlanContext
  // reads `in` by reference).
  const int rounds = r.iterations;
  for (int it = 1; it < rounds; ++it) {
    in.max_iterations = it;
    const plan_steps::PlanRounds ri = plan_steps::plan_verify_tighten(cx);
    EXPECT_EQ(ri.iterations, it);
    check(ri.best, ("after round " + std::to_string(it)).c_str());
  }
  in.max_iterations = rounds;
  const int before = r.iterations;
  plan_steps::relax(cx, r);
  EXPECT_GT(r.iterations, before);
  check(r.best, "after the relaxation");
}

}  // namespace
}  // namespace scanbound

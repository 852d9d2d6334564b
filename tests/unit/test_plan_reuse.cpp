// Session 11 (reuse): the plan's fixed costs cut without changing a result. The sampled profile's
// slope and curvature at its samples are made at their first use (not when the profile is read),
// the filtered profile is not checked again where its x is a checked copy, a velocity table's knots
// are taken over by its motion instead of copied, and the filter's output is appended instead of
// zeroed and written. Each case compares with an independent reference: a closed form (the three-point
// differences are exact for a quadratic; a velocity table's times t_{i+1} = t_i + 2 dx / (v_i + v_{i+1}))
// or the same plan made again in the same process (whose heap then holds the first plan's freed
// blocks: a buffer read before it was written would show there).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "scanbound/filter.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"
#include "support.hpp"

namespace scanbound {
namespace {

// z = a x^2 + b x on a non-uniform grid: the three-point parabola through any three samples is z itself,
// so the slope at sample i is 2 a x_i + b and the curvature 2 a (up to rounding).
SampledProfile quadratic_profile(double a, double b, std::size_t n) {
  SampledProfile p;
  double x = 0;
  for (std::size_t i = 0; i < n; ++i) {
    p.x.push_back(x);
    p.z.push_back(a * x * x + b * x);
    x += 1e-6 * (1.0 + 0.5 * std::sin(0.37 * static_cast<double>(i)));  // 0.5 .. 1.5 um apart
  }
  return p;
}

TEST(PlanReuse, SlopeAndCurvatureMadeAtFirstUseMatchTheClosedFormOnEveryThreadAndInBlocks) {
  const double a = 3.0, b = -2e-3;
  const SampledProfile prof = quadratic_profile(a, b, 20001);
  const Surface s = sampled_surface(prof);
  // Heights first (what a verification reads): the derivatives are not needed for them.
  std::vector<double> z(prof.x.size());
  s.heights(prof.x, z);
  for (std::size_t i = 0; i < z.size(); i += 997) EXPECT_EQ(z[i], prof.z[i]) << i;
  // Then both threads ask for them at once; each sees the whole arrays.
  std::vector<double> slope_a(prof.x.size()), slope_b(prof.x.size()), curv(prof.x.size());
  std::thread other([&] {
    for (std::size_t i = 0; i < prof.x.size(); ++i) slope_b[i] = s.slope(prof.x[i]);
  });
  for (std::size_t i = 0; i < prof.x.size(); ++i) {
    slope_a[i] = s.slope(prof.x[i]);
    curv[i] = s.curvature(prof.x[i]);
  }
  other.join();
  for (std::size_t i = 0; i < prof.x.size(); ++i) {
    ASSERT_NEAR(slope_a[i], 2 * a * prof.x[i] + b, 1e-9) << i;
    ASSERT_EQ(slope_a[i], slope_b[i]) << i;
    ASSERT_NEAR(curv[i], 2 * a, 1e-3) << i;
  }
  // The block evaluation (the plan's grid) gives slope() and curvature() to the bit, at points between
  // the samples, outside the span and in decreasing order too.
  std::vector<double> q;
  for (double xq = -1e-6; xq < prof.x.back() + 2e-6; xq += 0.37e-6) q.push_back(xq);
  q.push_back(prof.x[5000]);
  q.push_back(prof.x[100] + 1e-9);
  std::vector<double> gs(q.size()), cs(q.size());
  s.slopes(q, gs);
  s.curvatures(q, cs);
  for (std::size_t i = 0; i < q.size(); ++i) {
    ASSERT_EQ(gs[i], s.slope(q[i])) << i;
    ASSERT_EQ(cs[i], s.curvature(q[i])) << i;
  }
  // Two samples: the chord's slope, no curvature.
  const Surface two = sampled_surface({{0.0, 2e-3}, {0.0, 1e-6}});
  EXPECT_DOUBLE_EQ(two.slope(1e-3), 1e-6 / 2e-3);
  EXPECT_EQ(two.curvature(1e-3), 0.0);
}

TEST(PlanReuse, MeanLineOfAProfileIsCheckedAndSmoothedAsBefore) {
  // The mean line of a quadratic is the quadratic plus the Gaussian's second moment: for the ISO
  // 16610-21 weighting s(t) = exp(-pi (t / (alpha lc))^2) / (alpha lc), int t^2 s = (alpha lc)^2 / (2 pi),
  // so w(x) = z(x) + a (alpha lc)^2 / (2 pi) away from the ends (the kernel reaches lc each way, truncation 1).
  const double a = 3.0, lc = 0.8e-3, alpha = gaussian_filter_alpha();
  SampledProfile p;
  for (std::size_t i = 0; i <= 8000; ++i) {
    p.x.push_back(1e-6 * static_cast<double>(i));
    p.z.push_back(a * p.x.back() * p.x.back());
  }
  const Surface mean = mean_line_surface(sampled_surface(p), lc);
  const SampledProfile* m = mean.sampled();
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->x, p.x);  // the x of the profile, copied
  const double shift = a * alpha * alpha * lc * lc / (2 * std::acos(-1.0));
  for (std::size_t i = 1000; i <= 7000; i += 500) EXPECT_NEAR(m->z[i], p.z[i] + shift, 1e-3 * shift) << i;
  // The slope of the mean line at its samples: 2 a x (the shift is constant).
  EXPECT_NEAR(mean.slope(4e-3), 2 * a * 4e-3, 1e-6);
}

TEST(PlanReuse, VelocityTableTakesItsKnotsOverWithTheSameTimesAndMessages) {
  // Knots from x_0 = 5 mm: t_{i+1} = t_i + 2 (x_{i+1} - x_i) / (v_i + v_{i+1}); the motion starts at 0.
  const std::vector<double> x = {5e-3, 6e-3, 8e-3, 9e-3}, v = {0.0, 0.01, 0.02, 0.0};
  const Motion m = table_motion(x, v);
  double t = 0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    t += 2 * (x[i + 1] - x[i]) / (v[i] + v[i + 1]);
    EXPECT_NEAR(m.time_at(x[i + 1] - x[0]), t, 1e-12) << i;
    EXPECT_NEAR(m.position(t), x[i + 1] - x[0], 1e-15) << i;
  }
  EXPECT_EQ(m.knot_times().size(), x.size());
  EXPECT_DOUBLE_EQ(m.max_velocity(), 0.02);
  EXPECT_NE(m.description().find("4 knots"), std::string::npos) << m.description();
  // Two consecutive rests: the message names the knots as given (not shifted to x_0 = 0).
  test::expect_input_error([] { (void)table_motion({5e-3, 6e-3, 7e-3}, {0.01, 0.0, 0.0}); },
                           {"velocity table", "0.006 m", "0.007 m", "consecutive zero velocities"});
}

PlanInput noisy_plan_input() {
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  in.max_acceleration_m_s2 = 5;
  in.threads = 1;
  return in;
}

void expect_same_plan(const PlanResult& a, const PlanResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.plan_source, b.plan_source);
  EXPECT_EQ(a.scan_time_s, b.scan_time_s);
  EXPECT_EQ(a.max_deviation_m, b.max_deviation_m);
  EXPECT_EQ(a.max_deviation_position_m, b.max_deviation_position_m);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.v_m_s, b.v_m_s);
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_EQ(a.e_m.size(), b.e_m.size());
  for (std::size_t i = 0; i < std::min(a.e_m.size(), b.e_m.size()); ++i) {
    if (std::isnan(a.e_m[i]) && std::isnan(b.e_m[i])) continue;
    ASSERT_EQ(a.e_m[i], b.e_m[i]) << i;
  }
  ASSERT_EQ(a.constant_velocity.has_value(), b.constant_velocity.has_value());
  if (a.constant_velocity) {
    EXPECT_EQ(a.constant_velocity->scan_time_s, b.constant_velocity->scan_time_s);
    EXPECT_EQ(a.constant_velocity->max_deviation_m, b.constant_velocity->max_deviation_m);
  }
  ASSERT_EQ(a.paper_strategy.has_value(), b.paper_strategy.has_value());
  if (a.paper_strategy) {
    EXPECT_EQ(a.paper_strategy->scan_time_s, b.paper_strategy->scan_time_s);
    EXPECT_EQ(a.paper_strategy->max_deviation_m, b.paper_strategy->max_deviation_m);
  }
}

TEST(PlanReuse, TwoPlansInARowGiveTheFirstPlanToTheBit) {
  // The noisy benchmark profile's shape over 12 mm (tests/reference/noisy_plan): read, filtered,
  // planned and verified three times in one process, the later two on a heap holding the freed blocks
  // of the earlier plans, the third from a surface read again; with the baselines (their
  // verifications of trapezoid and table motions) on two threads.
  const Probe p = builtin_probe("paper-table1");
  const std::string path = test::source_path("tests/reference/noisy_plan/noisy_profile.csv");
  PlanInput in = noisy_plan_input();
  const Surface s = load_surface_csv(path);
  const PlanResult first = plan_scan(p, s, in);
  ASSERT_EQ(first.status, PlanStatus::ok) << first.message;
  EXPECT_LE(first.max_deviation_m, in.tolerance_m);
  const PlanResult second = plan_scan(p, s, in);
  expect_same_plan(first, second);
  const PlanResult again = plan_scan(p, load_surface_csv(path), in);
  expect_same_plan(first, again);
  in.threads = 2;
  const PlanResult two_threads = plan_scan(p, s, in);
  expect_same_plan(first, two_threads);
}

}  // namespace
}  // namespace scanbound

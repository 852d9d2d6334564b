// The planner's acceptance of a verified deviation (max |e| <= tolerance, nothing more) and its grid
// refinement before a smooth surface is called discontinuous.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

using namespace scanbound;

namespace {

// paper-arc at v_max = 40 mm/s, a_max = 200 mm/s^2 with a loose tolerance: v_max binds everywhere, so
// the plan is the trapezoid from rest to rest, whose scan time is L/v + v/a = 90/40 + 40/200 =
// 2.45 s (closed form), whatever the tolerance as long as the local model allows v_max everywhere.
PlanInput trapezoid_input(double tolerance_m) {
  PlanInput in;
  in.tolerance_m = tolerance_m;
  in.max_velocity_m_s = 0.04;
  in.max_acceleration_m_s2 = 0.2;
  in.baselines = false;
  return in;
}

}  // namespace

// The first candidate of a plan is a fixed motion (the trapezoid) whose verified deviation M0 does not
// depend on the tolerance. With the tolerance M0 / f for f = 1.0005, 1.002, 1.005 the local model still
// allows v_max everywhere (so the first candidate is the same motion), but it exceeds the tolerance by
// the factor f: the planner must not accept it (with one round: not_converged, reporting M0; with
// rounds: tightened to within the tolerance). A planner that accepted up to 1.02 x the tolerance would
// return the trapezoid as "ok" in all three cases; one that accepted up to 1.001 x, in the first.
// (At M0 / 1.015 the local model already binds: the first candidate is no longer the trapezoid.)
TEST(PlanAcceptance, AFirstCandidateJustAboveTheToleranceIsRefused) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = parse_surface_spec("paper-arc");
  const PlanResult loose = plan_scan(p, s, trapezoid_input(1e-6));
  ASSERT_EQ(loose.status, PlanStatus::ok) << loose.message;
  ASSERT_EQ(loose.iterations, 1);
  ASSERT_NEAR(loose.scan_time_s, 0.09 / 0.04 + 0.04 / 0.2, 1e-5) << "not the trapezoid";
  const double M0 = loose.max_deviation_m;
  ASSERT_GT(M0, 1e-8);
  for (double f : {1.0005, 1.002, 1.005}) {
    SCOPED_TRACE("tolerance = M0 / " + std::to_string(f));
    PlanInput one = trapezoid_input(M0 / f);
    one.max_iterations = 1;
    const PlanResult r1 = plan_scan(p, s, one);
    EXPECT_EQ(r1.status, PlanStatus::not_converged) << r1.message;
    EXPECT_NEAR(r1.scan_time_s, loose.scan_time_s, 1e-9) << "the first candidate is not the trapezoid";
    EXPECT_NEAR(r1.max_deviation_m / one.tolerance_m, f, 1e-9);
    const PlanResult r = plan_scan(p, s, trapezoid_input(M0 / f));
    ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
    EXPECT_GE(r.iterations, 2);
    EXPECT_LE(r.max_deviation_m, M0 / f);
    EXPECT_GT(r.scan_time_s, loose.scan_time_s);
  }
  // Just below M0 the tolerance holds the trapezoid in one round.
  const PlanResult above = plan_scan(p, s, trapezoid_input(M0 * 1.0005));
  EXPECT_EQ(above.status, PlanStatus::ok);
  EXPECT_EQ(above.iterations, 1);
}

// The paper's published choice is a fixed motion too (200 mm/s^2 over the flats, 40 mm/s across the
// arc): its status is ok exactly when its verified deviation is within the tolerance.
TEST(PlanAcceptance, PublishedChoiceJustAboveTheToleranceExceeds) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = parse_surface_spec("paper-arc");
  PlanInput in;
  in.baselines = false;
  in.published = paper_arc_published_strategy();
  in.tolerance_m = 1e-6;
  const PlanResult loose = plan_scan(p, s, in);
  ASSERT_TRUE(loose.paper_as_published) << loose.message;
  const double M = loose.paper_as_published->max_deviation_m;
  for (double f : {1.0005, 1.005}) {
    SCOPED_TRACE(f);
    in.tolerance_m = M / f;
    const PlanResult r = plan_scan(p, s, in);
    ASSERT_TRUE(r.paper_as_published);
    EXPECT_EQ(r.paper_as_published->status, BaselineStatus::exceeds);
    EXPECT_NEAR(r.paper_as_published->max_deviation_m, M, 1e-6 * M);
    in.tolerance_m = M * f;
    EXPECT_EQ(plan_scan(p, s, in).paper_as_published->status, BaselineStatus::ok);
  }
}

// paper-arc's raised cosine meets its flats with a jump of curvature (z'' = (h/2)(2 pi/w)^2 = 4.39 /m at
// its ends): Hermite's remainder there is O(dx^2), 0.25 nm on the automatic grid of 2001 knots, which
// the step check took for a jump at 0.12 nm. The grid is refined instead, and the plan verifies.
TEST(PlanGrid, SmoothSurfaceIsRefinedNotCalledDiscontinuous) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = parse_surface_spec("paper-arc");
  PlanInput in;
  in.tolerance_m = 0.12e-9;
  in.measure = DeviationMeasure::form_lag;  // v ~ sqrt(tol): a scan of seconds, not minutes (form: tau z' v)
  in.baselines = false;
  const PlanResult r = plan_scan(p, s, in);
  EXPECT_EQ(r.status, PlanStatus::ok) << r.message;
  EXPECT_LE(r.max_deviation_m, in.tolerance_m);
  EXPECT_EQ(r.message.find("steps by"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("the automatic grid of 2001 did not resolve the surface"), std::string::npos) << r.message;
  EXPECT_GT(r.x_m.size(), 2001u);
  // A grid the user gave is not changed: the result says which one resolves the surface.
  in.grid_points = 2001;
  const PlanResult g = plan_scan(p, s, in);
  EXPECT_EQ(g.status, PlanStatus::infeasible);
  EXPECT_NE(g.message.find("the surface is continuous at x = 60"), std::string::npos) << g.message;
  EXPECT_NE(g.message.find("give PlanInput.grid_points >= "), std::string::npos) << g.message;
  EXPECT_NEAR(g.infeasible_position_m, 0.06, 1e-4);
}

// A true step (1 um at x = 10.013 mm in an analytic surface) is still diagnosed as one: its remainder
// does not fall when the interval is split.
TEST(PlanGrid, StepInAnAnalyticSurfaceIsStillAStep) {
  const Probe p = builtin_probe("paper-table1");
  SurfaceFunction f;
  f.height = [](double x) { return x > 10.013e-3 ? 1e-6 : 0.0; };
  f.slope = [](double) { return 0.0; };
  f.curvature = [](double) { return 0.0; };
  f.length_m = 20e-3;
  f.shortest_feature_m = 10e-3;
  PlanInput in;
  in.tolerance_m = 0.1e-6;
  in.baselines = false;
  const PlanResult r = plan_scan(p, function_surface(f), in);
  EXPECT_EQ(r.status, PlanStatus::infeasible);
  EXPECT_NE(r.message.find("steps by about 1 µm"), std::string::npos) << r.message;
  EXPECT_NEAR(r.infeasible_position_m, 10.013e-3, 20e-3 / 2000);
  EXPECT_NEAR(r.smallest_deviation_m, 0.5e-6, 1e-9);
}

// The plan rounds on a noisy sampled profile (issue 11 target 5, session 9): the benchmark profile's
// shape over 12 mm, written by tests/reference/noisy_plan/make_noisy_profile.py (2 um / 2.5 mm and
// 0.5 um / 0.8 mm sines, 50 nm of noise, 1 um apart). Planned on its mean line and verified against the
// raw samples, whose noise the probe never follows. Before session 9 (07b821b) the plan took 12 rounds
// to 0.1963 s; the relaxation now stops after three failed trials in a row (8 rounds, 0.1965 s), and a
// round that plans the motion of the last one is not simulated again.
// The returned motion is checked independently: the engine simulates it again, on the profile as read
// here, uniformly at 1/16 of a sample spacing per step (not at the samples, as the verification
// steps), with the series kept and max |z_m - z| taken here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "support.hpp"

namespace scanbound {
namespace {

TEST(PlanNoisyRounds, VerifiesWithinTheToleranceInFewerRoundsAndTheEngineAgrees) {
  const Probe p = builtin_probe("paper-table1");
  const std::string path = test::source_path("tests/reference/noisy_plan/noisy_profile.csv");
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  in.max_acceleration_m_s2 = 5;
  in.baselines = false;  // the returned motion is the TOPP-RA plan
  in.threads = 1;
  const PlanResult r = plan_scan(p, load_surface_csv(path), in);
  ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
  EXPECT_EQ(r.plan_source, "TOPP-RA plan");
  EXPECT_LE(r.iterations, 8) << "rounds: " << r.iterations << " (12 before session 9)";
  EXPECT_LE(r.max_deviation_m, in.tolerance_m);

  SimulationOptions opt;
  opt.length_m = 12e-3;
  // Uniform steps of a sixteenth of the 1 um sample spacing at the plan's top speed (the verification
  // steps at the samples, an independent stepping: session 8's rule for a profile read as samples).
  const double vmax = *std::max_element(r.v_m_s.begin(), r.v_m_s.end());
  opt.time_step_s = 1e-6 / 16 / vmax;
  opt.keep_series = true;
  const SimulationResult s = simulate(p, load_surface_csv(path), plan_motion(r), opt);
  double emax = 0;
  for (std::size_t k = 0; k < s.series.t.size(); ++k) emax = std::max(emax, std::fabs(s.series.z_m[k] - s.series.z[k]));
  // The fine uniform run resolves the same samples: within 1 % of the verification, and within the
  // tolerance but for that 1 %.
  EXPECT_NEAR(emax, r.max_deviation_m, 0.01 * in.tolerance_m);
  EXPECT_LE(emax, 1.01 * in.tolerance_m);
  EXPECT_NEAR(s.duration_s, r.scan_time_s, 1e-9);
}

}  // namespace
}  // namespace scanbound

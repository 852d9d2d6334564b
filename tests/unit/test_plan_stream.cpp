// The plan's verification streams (issue 11, targets 1 and 5): each candidate is simulated with nothing
// of the run's size held, its max |e|, the deviation at the knots and the tightening's inputs reduced
// block by block (src/plan/verification.cpp). Checked here against the held series of the same
// simulation (simulate with keep_series at the plan's verification step): the same maximum, position
// and knot readings to the last bit (a maximum and a linear reading do not depend on the order of
// the blocks), and the same plan whatever the block size (block boundaries anywhere).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "scanbound/deviation.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "support.hpp"

using namespace scanbound;

namespace {

Surface kinks_profile() {
  return load_surface_csv(scanbound::test::source_path("tests/reference/plan_profiles/kinks.csv"));
}

struct Held {
  double max_abs = -1, position = NAN;
  std::vector<double> e_knots;  // the deviation at the knot times, read as the plan reads it
};

// The plan's motion replayed by the engine with the series kept, as the plan verified it (at its
// samples for a profile verified as samples, SimulationOptions::step_at_samples; else at the
// verification's time step), and the measure computed here from the held columns (the definitions
// of docs/plan.md, for samples at any times t_k):
//   form:     e_k = z_m,k - z_k
//   form-lag: e_k = z_m(t_k + tau) - z_k, tau = 2 xi / w_n, z_m linear between the samples j and
//             j + 1 with t_j <= t_k + tau < t_{j+1}, for the k whose j + 1 exists;
// max |e_k| with the x of its first sample, and at the knot times t_i the linear reading between the
// samples k - 1 and k with t_{k-1} <= t_i < t_k (the first sample before it, the last beyond the end).
Held held_verification(const Probe& p, const PlanResult& r, double length, DeviationMeasure meas) {
  SimulationOptions opt;
  opt.length_m = length;
  opt.step_at_samples = r.verification_at_samples;
  if (!r.verification_at_samples) opt.time_step_s = r.verification_time_step_s;
  opt.keep_series = true;
  const SimulationResult s = simulate(p, r.verification_surface, plan_motion(r), opt);
  EXPECT_EQ(s.time_step_s, r.verification_time_step_s);
  const auto& S = s.series;
  const std::size_t n = S.t.size();
  const double tau = 2 * p.damping_ratio / p.natural_frequency_rad_s;
  std::vector<double> e, te;
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (meas == DeviationMeasure::form) {
      e.push_back(S.z_m[k] - S.z[k]);
      te.push_back(S.t[k]);
      continue;
    }
    const double target = S.t[k] + tau;
    while (j + 1 < n && S.t[j + 1] <= target) ++j;
    if (j + 1 >= n) break;
    const double f = (target - S.t[j]) / (S.t[j + 1] - S.t[j]);
    e.push_back(S.z_m[j] + f * (S.z_m[j + 1] - S.z_m[j]) - S.z[k]);
    te.push_back(S.t[k]);
  }
  Held h;
  for (std::size_t k = 0; k < e.size(); ++k)
    if (std::fabs(e[k]) > h.max_abs) {
      h.max_abs = std::fabs(e[k]);
      h.position = S.x[k];
    }
  for (double ti : r.t_s) {
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(te.begin(), te.end(), ti) - te.begin());
    if (k == 0) h.e_knots.push_back(e.front());
    else if (k >= e.size()) h.e_knots.push_back(e.back());
    else h.e_knots.push_back(e[k - 1] + (ti - te[k - 1]) / (te[k] - te[k - 1]) * (e[k] - e[k - 1]));
  }
  return h;
}

}  // namespace

TEST(PlanStream, VerifiedDeviationIsTheHeldSeriesMaximumToTheBit) {
  const Probe p = builtin_probe("paper-table1");
  const Surface raw = kinks_profile();
  for (const DeviationMeasure meas : {DeviationMeasure::form, DeviationMeasure::form_lag}) {
    PlanInput in;
    in.tolerance_m = 0.5e-6;
    in.measure = meas;
    in.baselines = false;
    const PlanResult r = plan_scan(p, raw, in);
    ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
    ASSERT_EQ(r.plan_source, "TOPP-RA plan");
    EXPECT_GT(r.iterations, 1) << "the case should tighten (and relax), so that the streamed ratios are used";
    const Held h = held_verification(p, r, raw.length(), meas);
    EXPECT_EQ(r.max_deviation_m, h.max_abs) << to_string(meas);
    EXPECT_EQ(r.max_deviation_position_m, h.position) << to_string(meas);
    ASSERT_EQ(r.e_m.size(), h.e_knots.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < r.e_m.size(); ++i) differ += r.e_m[i] != h.e_knots[i];
    EXPECT_EQ(differ, 0u) << to_string(meas) << ": knot readings off the held series";
  }
}

TEST(PlanStream, SamePlanForAnyBlockSize) {
  const Probe p = builtin_probe("paper-table1");
  const Surface raw = kinks_profile();
  std::mt19937 rng(20261217);
  for (const DeviationMeasure meas : {DeviationMeasure::form, DeviationMeasure::form_lag}) {
    PlanInput in;
    in.tolerance_m = 0.5e-6;
    in.measure = meas;
    const PlanResult ref = plan_scan(p, raw, in);
    ASSERT_EQ(ref.status, PlanStatus::ok) << ref.message;
    {
      // form: a prime below the group; form-lag: a random size (1 .. 3000: boundaries anywhere in the
      // group of 2048, and across the delay line)
      const std::size_t block = meas == DeviationMeasure::form ? 977 : std::uniform_int_distribution<std::size_t>(1, 3000)(rng);
      in.verification_block_samples = block;
      const PlanResult r = plan_scan(p, raw, in);
      const std::string what = std::string(to_string(meas)) + ", block " + std::to_string(block);
      EXPECT_EQ(r.iterations, ref.iterations) << what;
      EXPECT_EQ(r.scan_time_s, ref.scan_time_s) << what;
      EXPECT_EQ(r.max_deviation_m, ref.max_deviation_m) << what;
      EXPECT_EQ(r.max_deviation_position_m, ref.max_deviation_position_m) << what;
      EXPECT_EQ(r.v_m_s, ref.v_m_s) << what;
      EXPECT_EQ(r.e_m, ref.e_m) << what;
      ASSERT_TRUE(r.constant_velocity && r.paper_strategy);
      EXPECT_EQ(r.constant_velocity->velocity_m_s, ref.constant_velocity->velocity_m_s) << what;
      EXPECT_EQ(r.paper_strategy->v_m_s, ref.paper_strategy->v_m_s) << what;
    }
  }
}

TEST(PlanStream, ZeroBlockSizeIsAnInputError) {
  PlanInput in;
  in.verification_block_samples = 0;
  try {
    (void)plan_scan(builtin_probe("paper-table1"), parse_surface_spec("paper-arc"), in);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "PlanInput.verification_block_samples");
  }
}

// Streaming simulation (issue 11, targets 1 and 3): summary-only runs against kept-series runs with
// the input evaluated in blocks of random sizes, and the chunked FOH recurrence against the plain
// recursion written out here in long double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "../../src/detail/foh_chunked.hpp"  // the recurrence's chunk length is an internal parameter
#include "scanbound/analysis.hpp"
#include "scanbound/error.hpp"
#include "scanbound/local_model.hpp"
#include "scanbound/simulate.hpp"
#include "recurrence_reference.hpp"

using namespace scanbound;

namespace {

void expect_same_peaks(const std::vector<PeakHeight>& a, const std::vector<PeakHeight>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].index, b[i].index) << what << " peak " << i;
    EXPECT_EQ(a[i].position_m, b[i].position_m) << what << " peak " << i;
    EXPECT_EQ(a[i].velocity_m_s, b[i].velocity_m_s) << what << " peak " << i;
    EXPECT_EQ(a[i].indicated_height_m, b[i].indicated_height_m) << what << " peak " << i;
  }
}

}  // namespace

TEST(Stream, SummaryOnlyRunsEqualKeptRunsToTheBitWhateverTheBlocks) {
  const Probe p = probe_from_modal(160, 0.3);
  SampledProfile prof;
  for (int i = 0; i <= 3000; ++i) {
    prof.x.push_back(i * 4e-6);
    prof.z.push_back(1e-6 * std::sin(i * 0.05) + 0.2e-6 * std::cos(i * 0.31));
  }
  struct Case {
    Surface s;
    Motion m;
    std::optional<double> spacing;
  };
  const std::vector<Case> cases = {
      {sine_surface(40e-6, 2e-3), accel_motion(0.2, 0.06), 2e-3},
      {sine_surface(40e-6, 0.25e-3, 0.4), uniform_motion(0.05), 0.25e-3},
      {sum_surface({sampled_surface(prof), sine_surface(0.5e-6, 0.3e-3)}), table_motion({0, 4e-3, 10e-3}, {0.01, 0.03, 0.02}),
       std::nullopt},
      {bump_surface(200e-6, 3e-3, 2e-3, 8e-3), trapezoid_motion(0.03, 0.5, 8e-3), 1e-3},
  };
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::size_t> block(1, 3 * 2048);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto& [s, m, spacing] = cases[c];
    SimulationOptions held;
    held.length_m = c == 2 ? 10e-3 : 8e-3;
    held.time_step_s = 20e-6;
    held.local_estimate = true;
    held.peak_spacing_m = spacing;
    const SimulationResult r = simulate(p, s, m, held);
    ASSERT_GT(r.samples, 2 * 2048u);
    ASSERT_EQ(r.series.z_m.size(), r.samples);
    if (spacing) {
      ASSERT_GT(r.peaks.size(), 2u);
      // The streamed peaks against period_peaks over the kept series (analysis.cpp).
      expect_same_peaks(r.peaks, period_peaks(r, *spacing), "case " + std::to_string(c) + " period_peaks");
    }
    // The kept local estimate against deviation.hpp's scalar formula with the scalar derivatives
    // (the block sine and cosine are within 4 ulp).
    if (c != 2) {
      double worst = 0, scale = 0;
      for (std::size_t k = 0; k < r.samples; k += 7) {
        const auto& S = r.series;
        const double el = local_deviation(p, DeviationMeasure::form, s.slope(S.x[k]), s.curvature(S.x[k]), S.v[k], S.a[k]);
        worst = std::max(worst, std::fabs(el - S.e_local[k]));
        scale = std::max(scale, std::fabs(el));
      }
      EXPECT_LE(worst, 1e-13 * scale) << "case " << c;
    }
    for (int trial = 0; trial < 6; ++trial) {
      SimulationOptions streamed = held;
      streamed.keep_series = false;
      streamed.block_samples = trial == 0 ? 1 : trial == 1 ? 2047 : block(rng);
      const SimulationResult q = simulate(p, s, m, streamed);
      const std::string what = "case " + std::to_string(c) + " block " + std::to_string(*streamed.block_samples);
      EXPECT_TRUE(q.series.z_m.empty() && q.series.t.empty()) << what;
      EXPECT_EQ(q.samples, r.samples) << what;
      EXPECT_EQ(q.max_abs_deviation_m, r.max_abs_deviation_m) << what;
      EXPECT_EQ(q.max_abs_deviation_position_m, r.max_abs_deviation_position_m) << what;
      EXPECT_EQ(q.rms_deviation_m, r.rms_deviation_m) << what;
      EXPECT_EQ(q.local_estimate_computed, r.local_estimate_computed) << what;
      EXPECT_EQ(q.max_abs_local_deviation_m, r.max_abs_local_deviation_m) << what;
      EXPECT_EQ(q.max_abs_local_deviation_position_m, r.max_abs_local_deviation_position_m) << what;
      expect_same_peaks(q.peaks, r.peaks, what);
    }
  }
}

TEST(Stream, KeptSeriesCapNamesTheMemoryAndTheStreamingWayOut) {
  const Probe p = probe_from_modal(160, 0.3);
  SimulationOptions opt;
  opt.length_m = 10e-3;
  opt.time_step_s = 1e-6;  // 3.3e5 samples at 30 mm/s
  opt.max_samples = 100'000;
  try {
    (void)simulate(p, sine_surface(40e-6, 2e-3), uniform_motion(0.03), opt);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "SimulationOptions.time_step_s");
    const std::string rule = e.rule();
    EXPECT_NE(rule.find("3.33e+05 samples"), std::string::npos) << rule;
    EXPECT_NE(rule.find("21.3 MB"), std::string::npos) << rule;  // 3.33e5 x 8 columns x 8 B
    EXPECT_NE(rule.find("SimulationOptions.keep_series = false"), std::string::npos) << rule;
  }
  opt.keep_series = false;  // the cap is on what is held: a summary-only run has none
  const SimulationResult r = simulate(p, sine_surface(40e-6, 2e-3), uniform_motion(0.03), opt);
  EXPECT_EQ(r.samples, 333'335u);  // ceil(0.01 m / 0.03 m/s / 1 us) steps + 1
  EXPECT_GT(r.max_abs_deviation_m, 0);
}

TEST(Stream, ChunkedRecurrenceWithinOneE12OfTheSequentialOne) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::size_t> chunk(1, 700);
  double worst = 0;
  for (double fn : {1.0, 1e3, 1e5})
    for (double xi : {1e-4, 0.05, 0.7, 5.0})
      for (double steps_per_period : {1e4, 100.0, 0.1}) {
        const Probe p = probe_from_modal(fn, xi);
        const double wn = p.natural_frequency_rad_s, dt = 2 * std::numbers::pi / wn / steps_per_period;
        const DiscreteSystem sys = discretize_foh(p, dt);
        for (std::size_t n : {std::size_t{1}, std::size_t{2}, std::size_t{9}, std::size_t{2047}, std::size_t{2048},
                              std::size_t{6001}, std::size_t{40000}}) {
          const std::vector<double> u = test::recurrence_test_input(n, dt, wn, rng);
          const std::vector<double> ref = test::foh_sequential_reference(sys, u);
          double peak = 0;
          for (double v : ref) peak = std::max(peak, std::fabs(v));
          const std::size_t L = chunk(rng);
          detail::ChunkedFoh k(sys, u[0], L);
          std::vector<double> y(n);
          // in pieces of whole groups and a tail, as simulate() calls it
          const std::size_t G = k.group_size();
          std::size_t i = 0;
          for (; i + G <= n; i += G) k.run_group(u.data() + i, y.data() + i);
          k.run_sequential(u.data() + i, y.data() + i, n - i);
          double err = 0;
          for (std::size_t j = 0; j < n; ++j) err = std::max(err, std::fabs(y[j] - ref[j]));
          EXPECT_LE(err, 1e-12 * peak) << "f_n " << fn << " xi " << xi << " dt " << dt << " n " << n << " L " << L;
          worst = std::max(worst, err / peak);
          // chunked_filter: the same to the bit, in place too
          std::vector<double> w = u;
          detail::chunked_filter(sys, w, w, L, 1);
          for (std::size_t j = 0; j < n; ++j) ASSERT_EQ(w[j], y[j]) << "n " << n << " j " << j;
        }
      }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(Stream, ChunkedRecurrenceOnTenMillionSamplesAndTwoThreads) {
  const Probe p = probe_from_modal(5e3, 0.2);
  const double dt = 2 * std::numbers::pi / p.natural_frequency_rad_s / 50;
  const DiscreteSystem sys = discretize_foh(p, dt);
  std::mt19937_64 rng(3);
  // a 10007-sample stretch of the test input repeated (incommensurate with the chunks), to keep the
  // case short
  const std::vector<double> piece = test::recurrence_test_input(10'007, dt, p.natural_frequency_rad_s, rng);
  std::vector<double> u(10'000'000);
  for (std::size_t j = 0; j < u.size(); ++j) u[j] = piece[j % piece.size()];
  const std::vector<double> ref = test::foh_sequential_reference(sys, u);
  const std::vector<double> one = filter_foh(sys, u, 1), two = filter_foh(sys, u, 2);
  double peak = 0, err = 0;
  for (std::size_t j = 0; j < u.size(); ++j) {
    peak = std::max(peak, std::fabs(ref[j]));
    err = std::max(err, std::fabs(one[j] - ref[j]));
  }
  EXPECT_LE(err, 1e-12 * peak);
  EXPECT_TRUE(one == two) << "the thread count changed the result";
}

// The threaded path (tiles chained by decoupled look-back) forced at every length: lengths 1, 37,
// 1e6 and random ones 300 .. 1e6 (log-uniform), chunk lengths 1 .. 700 and tiles of 1 .. 4 groups, on 2 and 3 threads
// (more threads than cores, so that tiles wait on descheduled predecessors). The single-thread run is
// held within 1e-12 of the peak of the long-double sequential reference, and every threaded run is
// the single-thread run to the bit.
TEST(Stream, ChunkedRecurrenceThreadedTilesAreTheSingleThreadToTheBit) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::size_t> chunk(1, 700), tile(1, 4);
  std::uniform_real_distribution<double> log_n(2.5, 6.0);
  const Probe p = probe_from_modal(2e3, 0.05);
  const double wn = p.natural_frequency_rad_s, dt = 2 * std::numbers::pi / wn / 40;
  const DiscreteSystem sys = discretize_foh(p, dt);
  std::size_t threaded_cases = 0;
  for (int c = 0; c < 20; ++c) {
    const std::size_t n = c == 0 ? 1 : c == 1 ? 1'000'000 : c == 2 ? 37 : static_cast<std::size_t>(std::pow(10.0, log_n(rng)));
    const std::size_t L = c < 8 ? chunk(rng) : 1 + chunk(rng) % 16, T = tile(rng);
    const std::vector<double> u = test::recurrence_test_input(n, dt, wn, rng);
    const std::vector<double> ref = test::foh_sequential_reference(sys, u);
    std::vector<double> one(n);
    detail::chunked_filter(sys, u, one, L, 1);
    double peak = 0, err = 0;
    for (std::size_t j = 0; j < n; ++j) {
      peak = std::max(peak, std::fabs(ref[j]));
      err = std::max(err, std::fabs(one[j] - ref[j]));
    }
    EXPECT_LE(err, 1e-12 * peak) << "n " << n << " L " << L;
    if (n / (8 * L * T) >= 2) ++threaded_cases;
    for (unsigned threads : {2u, 3u}) {
      std::vector<double> y(n);
      detail::chunked_filter_tiled(sys, u, y, L, threads, T);
      ASSERT_TRUE(y == one) << "n " << n << " L " << L << " tile " << T << " threads " << threads;
      std::vector<double> w = u;  // in place
      detail::chunked_filter_tiled(sys, w, w, L, threads, T);
      ASSERT_TRUE(w == one) << "in place: n " << n << " L " << L << " tile " << T << " threads " << threads;
    }
  }
  EXPECT_GE(threaded_cases, 10u) << "of 20";  // most cases have at least two tiles, so the threads do run
}

// Sweeps on several threads (src/detail/parallel.hpp, issue 11 target 4): the parallel-for calls every
// index once and rethrows the serial loop's error, and every threaded sweep (curve, curve with
// transients, spectrum sweep, acceleration curve, the plan's baselines and verifications) is the
// serial one bit for bit. The reference of a threaded run is the serial run (threads = 1), which the
// other suites check against closed forms and scripts: here the property under test is the identity.
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "../../src/detail/parallel.hpp"  // internal: the facility under test
#include "scanbound/analysis.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace scanbound {
namespace {

// Bit patterns: NaN == NaN and 0.0 != -0.0, which is what "bit-identical" means.
std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }
void expect_same(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(bits(a[i]), bits(b[i])) << what << " [" << i << "]";
}

TEST(Parallel, EveryIndexOnceOnAnyThreadCount) {
  for (unsigned threads : {0u, 1u, 2u, 3u, 7u}) {
    std::vector<std::atomic<int>> calls(1001);
    detail::parallel_for(calls.size(), threads, [&](std::size_t i) { ++calls[i]; });
    for (std::size_t i = 0; i < calls.size(); ++i) ASSERT_EQ(calls[i].load(), 1) << "threads " << threads << " index " << i;
  }
  int none = 0;
  detail::parallel_for(0, 2, [&](std::size_t) { ++none; });
  EXPECT_EQ(none, 0);
}

TEST(Parallel, ThreadCountFollowsTheRequestAndTheTasks) {
  EXPECT_EQ(detail::thread_count(1, 100), 1u);
  EXPECT_EQ(detail::thread_count(4, 100), 4u);
  EXPECT_EQ(detail::thread_count(4, 3), 3u);    // never more threads than tasks
  EXPECT_EQ(detail::thread_count(4, 0), 1u);
  EXPECT_EQ(detail::thread_count(0, 1000), std::max(1u, std::thread::hardware_concurrency()));
}

// Points 40, 41 and 900 fail: the error is point 40's, as in the serial loop, whichever thread meets
// which first.
TEST(Parallel, RethrowsTheErrorOfTheLowestFailingIndex) {
  for (unsigned threads : {1u, 2u, 5u}) {
    try {
      detail::parallel_for(1000, threads, [](std::size_t i) {
        if (i == 900 || i == 41 || i == 40) throw std::runtime_error(std::to_string(i));
      });
      FAIL() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "40") << "threads " << threads;
    }
  }
}

TEST(Parallel, ProgressRisesToOne) {
  std::vector<double> seen;
  detail::parallel_for(50, 3, [](std::size_t) {}, [&](double f) { seen.push_back(f); });
  ASSERT_EQ(seen.size(), 50u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GT(seen[i], seen[i - 1]);
  EXPECT_EQ(seen.back(), 1.0);
}

// The schedule of the sweeps whose points differ in cost: decreasing cost, ties and NaN (first) in
// index order; every index still called once, and the error still the lowest failing index's though
// the indices start in another order.
TEST(Parallel, CostliestFirstStartsTheLongestPointsAndCallsEveryIndexOnce) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> costs = {1, 5, nan, 5, 2, 0};
  EXPECT_EQ(detail::costliest_first(costs), (std::vector<std::size_t>{2, 1, 3, 4, 0, 5}));
  // One thread: the order in which the points start is the recorded one.
  std::vector<std::size_t> started;
  detail::parallel_for_in_order(std::vector<std::size_t>{2, 0, 1}, 1, [&](std::size_t i) { started.push_back(i); });
  EXPECT_EQ(started, (std::vector<std::size_t>{0, 1, 2})) << "one thread runs the serial loop";
  std::vector<double> many(997);
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = static_cast<double>((i * 7919) % 101);
  for (unsigned threads : {1u, 2u, 3u}) {
    std::vector<std::atomic<int>> calls(many.size());
    detail::parallel_for_costliest_first(many, threads, [&](std::size_t i) { ++calls[i]; });
    for (std::size_t i = 0; i < calls.size(); ++i) ASSERT_EQ(calls[i].load(), 1) << "threads " << threads << " index " << i;
    // indices 40, 41 and 900 fail; 900 is the costliest, so it starts first on several threads
    std::vector<double> c(1000, 1.0);
    c[900] = 10;
    try {
      detail::parallel_for_costliest_first(c, threads, [](std::size_t i) {
        if (i == 900 || i == 41 || i == 40) throw std::runtime_error(std::to_string(i));
      });
      FAIL() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "40") << "threads " << threads;
    }
  }
}

// The accelerations in no order of cost (the lowest, the longest scan, second): the schedule starts
// 0.05 m/s^2 first, and every point is still its own acceleration's, the same on 1, 2 and 3 threads.
TEST(ThreadedSweeps, AccelerationCurveLongestFirstKeepsThePointsInTheirOrder) {
  const Probe p = builtin_probe("paper-table1");
  AccelInput in;
  in.velocity_m_s = 0.03;
  in.accelerations_m_s2 = {0.4, 0.05, 0.2, 0.1, 0.8};
  auto run = [&](unsigned t) {
    in.threads = t;
    return acceleration_amplitude_curve(p, in);
  };
  const auto a = run(1), b = run(2), c = run(3);
  ASSERT_EQ(a.size(), in.accelerations_m_s2.size());
  for (const auto* r : {&b, &c}) {
    ASSERT_EQ(r->size(), a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(bits((*r)[i].acceleration_m_s2), bits(in.accelerations_m_s2[i]));
      EXPECT_EQ(bits((*r)[i].delta_amplitude_m), bits(a[i].delta_amplitude_m));
      ASSERT_EQ((*r)[i].all_peaks.size(), a[i].all_peaks.size());
      for (std::size_t k = 0; k < a[i].all_peaks.size(); ++k)
        EXPECT_EQ(bits((*r)[i].all_peaks[k].indicated_height_m), bits(a[i].all_peaks[k].indicated_height_m));
    }
  }
}

TEST(ThreadedSweeps, CurveIdentical) {
  const Probe p = builtin_probe("paper-table1");
  CurveInput in;
  in.points = 200'000;  // four blocks of 2^16 points
  auto run = [&](unsigned t) {
    in.threads = t;
    return velocity_amplitude_curve(p, in);
  };
  const auto a = run(1), b = run(2), c = run(3);
  ASSERT_EQ(a.points.size(), in.points);
  for (const auto* r : {&b, &c}) {
    ASSERT_EQ(r->points.size(), a.points.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) {
      const CurvePoint &x = a.points[i], &y = r->points[i];
      ASSERT_EQ(bits(x.velocity_m_s), bits(y.velocity_m_s));
      ASSERT_EQ(bits(x.amplitude_m), bits(y.amplitude_m));
      ASSERT_EQ(bits(x.amplitude_deviation_m), bits(y.amplitude_deviation_m));
      ASSERT_EQ(bits(x.form_deviation_m), bits(y.form_deviation_m));
      ASSERT_EQ(bits(x.form_lag_deviation_m), bits(y.form_lag_deviation_m));
      ASSERT_EQ(bits(x.phase_rad), bits(y.phase_rad));
    }
  }
}

TEST(ThreadedSweeps, TransientMaximaIdenticalAndEqualToTransientMax) {
  const Probe p = builtin_probe("paper-table1");
  std::vector<double> v;
  for (int i = 0; i < 24; ++i) v.push_back(5e-3 + 0.15 * ((i * 7) % 24) / 23.0);  // shuffled: costliest first reorders
  const auto a = transient_maxima(p, 40e-6, 2e-3, v, 10, 1), b = transient_maxima(p, 40e-6, 2e-3, v, 10, 3);
  ASSERT_EQ(a.size(), v.size());
  ASSERT_EQ(b.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const TransientMax one = transient_max(p, 40e-6, 2e-3, v[i], 10);
    for (const auto* r : {&a[i], &b[i]}) {
      EXPECT_EQ(bits(r->max_indicated_m), bits(one.max_indicated_m));
      EXPECT_EQ(bits(r->amplitude_deviation_m), bits(one.amplitude_deviation_m));
      EXPECT_EQ(bits(r->form_deviation_m), bits(one.form_deviation_m));
    }
  }
}

TEST(ThreadedSweeps, SpectrumSweepIdentical) {
  const Probe p = builtin_probe("paper-table1");
  SweepInput in;
  // in no order of cost (the slowest velocity, the most steps, in the middle): the threads start it
  // first (costliest first); the points stay in the velocities' order
  for (int i : {3, 8, 1, 5, 2, 7, 4, 6}) in.velocities_m_s.push_back(0.05 * i);
  in.periods = 16;
  auto run = [&](unsigned t) {
    in.threads = t;
    return spectrum_sweep(p, in);
  };
  const auto a = run(1), b = run(2), c = run(3);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    EXPECT_EQ(bits(c.points[i].velocity_m_s), bits(in.velocities_m_s[i]));
    EXPECT_EQ(bits(c.points[i].dominant_amplitude_m), bits(a.points[i].dominant_amplitude_m));
    EXPECT_EQ(bits(c.points[i].deviation_dominant_amplitude_m), bits(a.points[i].deviation_dominant_amplitude_m));
  }
  ASSERT_EQ(a.points.size(), in.velocities_m_s.size());
  ASSERT_EQ(b.points.size(), a.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const SweepPoint &x = a.points[i], &y = b.points[i];
    EXPECT_EQ(bits(x.velocity_m_s), bits(y.velocity_m_s));
    EXPECT_EQ(bits(x.dominant_frequency_hz), bits(y.dominant_frequency_hz));
    EXPECT_EQ(bits(x.dominant_amplitude_m), bits(y.dominant_amplitude_m));
    EXPECT_EQ(bits(x.deviation_dominant_frequency_hz), bits(y.deviation_dominant_frequency_hz));
    EXPECT_EQ(bits(x.deviation_dominant_amplitude_m), bits(y.deviation_dominant_amplitude_m));
    EXPECT_EQ(x.samples, y.samples);
    EXPECT_EQ(bits(x.time_step_s), bits(y.time_step_s));
  }
}

TEST(ThreadedSweeps, AccelerationCurveIdentical) {
  const Probe p = builtin_probe("paper-table1");
  AccelInput in;
  in.velocity_m_s = 0.03;
  in.accelerations_m_s2 = {0.05, 0.1, 0.2, 0.4};
  auto run = [&](unsigned t) {
    in.threads = t;
    return acceleration_amplitude_curve(p, in);
  };
  const auto a = run(1), b = run(2);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(bits(a[i].delta_amplitude_m), bits(b[i].delta_amplitude_m));
    ASSERT_EQ(a[i].all_peaks.size(), b[i].all_peaks.size());
    for (std::size_t k = 0; k < a[i].all_peaks.size(); ++k) {
      EXPECT_EQ(bits(a[i].all_peaks[k].indicated_height_m), bits(b[i].all_peaks[k].indicated_height_m));
      EXPECT_EQ(bits(a[i].all_peaks[k].position_m), bits(b[i].all_peaks[k].position_m));
    }
  }
}

// An error in a threaded sweep is the serial one: the first bad acceleration's.
TEST(ThreadedSweeps, AccelerationCurveErrorIsTheSerialOne) {
  const Probe p = builtin_probe("paper-table1");
  AccelInput in;
  in.accelerations_m_s2 = {0.05, -1, 0.1, -2};
  for (unsigned t : {1u, 2u}) {
    in.threads = t;
    try {
      (void)acceleration_amplitude_curve(p, in);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), "AccelInput.accelerations_m_s2");
      EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
    }
  }
}

TEST(ThreadedSweeps, PlanWithBaselinesIdentical) {
  const Probe p = builtin_probe("paper-eq10");
  const Surface s = parse_surface_spec("paper-arc");
  PlanInput in;
  in.published = paper_arc_published_strategy();
  auto run = [&](unsigned t) {
    in.threads = t;
    return plan_scan(p, s, in);
  };
  const PlanResult a = run(1), b = run(2);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(bits(a.scan_time_s), bits(b.scan_time_s));
  EXPECT_EQ(bits(a.max_deviation_m), bits(b.max_deviation_m));
  expect_same(a.x_m, b.x_m, "x_m");
  expect_same(a.v_m_s, b.v_m_s, "v_m_s");
  for (const auto& [x, y] : {std::pair{&a.constant_velocity, &b.constant_velocity},
                             std::pair{&a.paper_strategy, &b.paper_strategy},
                             std::pair{&a.paper_as_published, &b.paper_as_published}}) {
    ASSERT_TRUE(x->has_value());
    ASSERT_TRUE(y->has_value());
    EXPECT_EQ((*x)->status, (*y)->status);
    EXPECT_EQ(bits((*x)->scan_time_s), bits((*y)->scan_time_s));
    EXPECT_EQ(bits((*x)->max_deviation_m), bits((*y)->max_deviation_m));
    expect_same((*x)->v_m_s, (*y)->v_m_s, "baseline v_m_s");
  }
}

}  // namespace
}  // namespace scanbound

// Scan planner benchmarks.
//  BM_PlanAndVerify_1e6: a 1e6-point sampled profile (planned on its ISO mean line, verified on the raw samples by
//    the engine simulation with local tightening until it holds), baselines off. Target < 1 s.
//  BM_PlanningPass/N: the TOPP-RA pass alone on N knots (1e4 .. 1e7), with the O(N) fit, one thread.
//  BM_PlanningPass2Threads/N: the same on two threads (wall time), and the knots recomputed after the cuts.
//  BM_ReplanWindow/W: replan_on_grid on 400001 knots after the tolerance changed (x 0.8, then back) on a
//    window of W knots in the middle, one thread; computed_knots per pass (a full pass computes 2 N).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "scanbound/plan.hpp"

using namespace scanbound;

namespace {
// Waviness (40 um at 4 mm, 8 um at 1.1 mm) plus 10 nm noise, sampled every dx over n points.
SampledProfile profile(std::size_t n, double dx) {
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0, 10e-9);
  SampledProfile p;
  p.x.resize(n);
  p.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i) * dx;
    p.x[i] = x;
    p.z[i] = 40e-6 * std::sin(2 * std::numbers::pi * x / 4e-3) + 8e-6 * std::sin(2 * std::numbers::pi * x / 1.1e-3 + 1) + nd(rng);
  }
  return p;
}
}  // namespace

static void BM_PlanAndVerify_1e6(benchmark::State& state) {
  const Probe p = builtin_probe("paper-table1");
  // 1e6 samples at 0.1 um over 100 mm
  const Surface surf = sampled_surface(profile(1'000'000, 0.1e-6));
  PlanInput in;
  in.tolerance_m = 0.1e-6;
  in.baselines = false;
  double t = 0, e = 0;
  int it = 0;
  for (auto _ : state) {
    const PlanResult r = plan_scan(p, surf, in);
    benchmark::DoNotOptimize(r.scan_time_s);
    t = r.scan_time_s;
    e = r.max_deviation_m;
    it = r.iterations;
    if (r.status != PlanStatus::ok) state.SkipWithError(r.message.c_str());
  }
  state.counters["scan_time_s"] = t;
  state.counters["max_dev_nm"] = e * 1e9;
  state.counters["iterations"] = it;
}
BENCHMARK(BM_PlanAndVerify_1e6)->Unit(benchmark::kMillisecond)->Iterations(3);

static void planning_pass(benchmark::State& state, unsigned threads) {
  const Probe p = builtin_probe("paper-table1");
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const double L = 100e-3;
  GridProblem gp;
  gp.x_m.resize(n);
  gp.slope.resize(n);
  gp.curvature_1_m.resize(n);
  gp.tolerance_m.assign(n, 0.1e-6);
  const double k1 = 2 * std::numbers::pi / 4e-3, k2 = 2 * std::numbers::pi / 1.1e-3;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = L * static_cast<double>(i) / static_cast<double>(n - 1);
    gp.x_m[i] = x;
    gp.slope[i] = 40e-6 * k1 * std::cos(k1 * x) + 8e-6 * k2 * std::cos(k2 * x + 1);
    gp.curvature_1_m[i] = -40e-6 * k1 * k1 * std::sin(k1 * x) - 8e-6 * k2 * k2 * std::sin(k2 * x + 1);
  }
  GridLimits lim;
  lim.threads = threads;
  double t = 0;
  std::size_t recomputed = 0;
  GridPlan g;  // reused, as the planner's rounds reuse theirs (no allocation per pass)
  for (auto _ : state) {
    plan_on_grid(p, gp, lim, g);
    const double ts = g.time_s;
    benchmark::DoNotOptimize(ts);  // const: this benchmark library's DoNotOptimize of a non-const double
                                   // lvalue ("+m,r") garbled the value under GCC 12 -O3
    t = ts;
    recomputed = g.recomputed_knots;
  }
  state.counters["scan_time_s"] = t;
  if (threads != 1) state.counters["recomputed_knots"] = static_cast<double>(recomputed);
  state.counters["ns_per_knot"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert) ;
  state.SetComplexityN(static_cast<int64_t>(n));
}
static void BM_PlanningPass(benchmark::State& state) { planning_pass(state, 1); }
BENCHMARK(BM_PlanningPass)->RangeMultiplier(10)->Range(10'000, 10'000'000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
// The same on two threads (GridLimits.threads = 2: the speculative split, the same plan to the bit);
// wall time is what it saves (UseRealTime), CPU time is the process's (both threads).
static void BM_PlanningPass2Threads(benchmark::State& state) { planning_pass(state, 2); }
BENCHMARK(BM_PlanningPass2Threads)->RangeMultiplier(10)->Range(100'000, 1'000'000)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
// The incremental pass of the planner's rounds: the same grid as BM_PlanningPass at 400001 knots (the
// 1e6 benchmark plan's grid size), the tolerance of a window of W knots in the middle multiplied by 0.8
// and set back on alternate iterations (both directions of change), replanned into the same GridPlan.
static void BM_ReplanWindow(benchmark::State& state) {
  const Probe p = builtin_probe("paper-table1");
  const std::size_t n = 400001, w = static_cast<std::size_t>(state.range(0));
  const double L = 400e-3, tol = 0.5e-6;
  GridProblem gp;
  gp.x_m.resize(n);
  gp.slope.resize(n);
  gp.curvature_1_m.resize(n);
  gp.tolerance_m.assign(n, tol);
  const double k1 = 2 * std::numbers::pi / 2.5e-3, k2 = 2 * std::numbers::pi / 0.8e-3;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = L * static_cast<double>(i) / static_cast<double>(n - 1);
    gp.x_m[i] = x;
    gp.slope[i] = 2e-6 * k1 * std::cos(k1 * x) + 0.5e-6 * k2 * std::cos(k2 * x);
    gp.curvature_1_m[i] = -2e-6 * k1 * k1 * std::sin(k1 * x) - 0.5e-6 * k2 * k2 * std::sin(k2 * x);
  }
  GridLimits lim;
  lim.max_acceleration_m_s2 = 5;
  GridPlan g;
  plan_on_grid(p, gp, lim, g);
  std::vector<std::size_t> changed(w);
  for (std::size_t j = 0; j < w; ++j) changed[j] = n / 2 - w / 2 + j;
  bool down = true;
  std::size_t computed = 0, passes = 0;
  for (auto _ : state) {
    for (std::size_t i : changed) gp.tolerance_m[i] = down ? 0.8 * tol : tol;
    down = !down;
    replan_on_grid(p, gp, lim, changed, g);
    const double ts = g.time_s;
    benchmark::DoNotOptimize(ts);
    computed += g.computed_knots;
    ++passes;
  }
  state.counters["computed_knots"] = static_cast<double>(computed) / static_cast<double>(std::max<std::size_t>(passes, 1));
}
BENCHMARK(BM_ReplanWindow)->Arg(1)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();

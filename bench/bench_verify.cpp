// One verification of a plan (issue 11, target 5; session 10): simulate with
// SimulationOptions::step_at_samples over the 1e6-sample profile of bench/cli_speed.py's write_profile
// (1 um spacing over 1 m: 2 um at 2.5 mm, 0.5 um at 0.8 mm, 50 nm noise; the noise drawn here by
// std::normal_distribution, so the heights differ from the CSV's but not their statistics), as the
// planner verifies a velocity table on its 400001 planning knots:
//  BM_VerifyConstantVelocity/T: the constant-velocity table at the returned plan's 65.2 mm/s;
//  BM_VerifyPlanned/T:          the TOPP-RA table of the first round (plan_scan, max_iterations 1);
//  BM_VerifyTrapezoid/T/C:      the constant-velocity baseline's trapezoid (66.64 mm/s, 0.2 m/s^2:
//                               97.8 % of the steps in the cruise), summary only as
//                               constant_velocity_baseline verifies it, C = 1 / 0:
//                               SimulationOptions::constant_velocity_shortcut on / off (session 11);
// T = SimulationOptions::threads (1, 2). Each with an observer that reads every sample (as the
// planner's MeasureStream does), summary only otherwise. CPU time per verification is the figure
// (the benchmark's "CPU" column is the calling thread's: use /usr/bin/time or perf for two threads).
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <random>

#include "scanbound/plan.hpp"
#include "scanbound/simulate.hpp"

using namespace scanbound;

namespace {

Surface profile_1e6() {
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0, 0.05e-6);
  const std::size_t n = 1'000'000;
  SampledProfile p;
  p.x.resize(n);
  p.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i) * 1e-6;
    p.x[i] = x;
    p.z[i] = 2e-6 * std::sin(2 * std::numbers::pi * x / 2.5e-3) + 0.5e-6 * std::sin(2 * std::numbers::pi * x / 0.8e-3 + 1) +
             nd(rng);
  }
  return sampled_surface(std::move(p), "bench profile 1e6");
}

struct Case {
  Probe p = builtin_probe("paper-table1");
  Surface surf = profile_1e6();
  PlanResult first;  // one round: its table and its verification surface
  Motion constant, planned, trapezoid;
  Case() : constant(uniform_motion(1)), planned(uniform_motion(1)), trapezoid(trapezoid_motion(66.64e-3, 0.2, surf.length())) {
    PlanInput in;
    in.tolerance_m = 0.5e-6;
    in.baselines = false;
    in.max_iterations = 1;
    in.threads = 1;
    first = plan_scan(p, surf, in);
    planned = plan_motion(first);
    std::vector<double> x(first.x_m.size()), v(first.x_m.size(), 1.0 / 15.34);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = first.x_m[i] - first.x_m.front();
    constant = table_motion(std::move(x), std::move(v));
  }
};
const Case& the_case() {
  static const Case c;
  return c;
}

void run(benchmark::State& state, const Motion& m, bool observed = true) {
  const Case& c = the_case();
  SimulationOptions o;
  o.length_m = c.surf.length();
  o.keep_series = false;
  o.step_at_samples = c.first.verification_at_samples;
  o.threads = static_cast<unsigned>(state.range(0));
  if (state.range(1) == 0) o.constant_velocity_shortcut = false;
  double worst = 0;
  if (observed)
    o.on_block = [&](const SimulationBlock& b) {
      for (double e : b.e) worst = std::max(worst, std::fabs(e));
    };
  SimulationResult r;
  for (auto _ : state) {
    worst = 0;
    r = simulate(c.p, c.first.verification_surface, m, o);
    benchmark::ClobberMemory();
  }
  state.counters["steps"] = static_cast<double>(r.samples);
  state.SetLabel(fmt::format("max |e| {:.3f} nm at {:.6f} m, observer max {:.3f} nm", r.max_abs_deviation_m * 1e9,
                             r.max_abs_deviation_position_m, worst * 1e9));
  state.counters["ns_per_step"] =
      benchmark::Counter(static_cast<double>(r.samples), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

static void BM_VerifyConstantVelocity(benchmark::State& state) { run(state, the_case().constant); }
BENCHMARK(BM_VerifyConstantVelocity)->Args({1, 1})->Args({2, 1})->Args({1, 0})->Unit(benchmark::kMillisecond)->MinTime(1.0);
static void BM_VerifyPlanned(benchmark::State& state) { run(state, the_case().planned); }
BENCHMARK(BM_VerifyPlanned)->Args({1, 1})->Args({2, 1})->Unit(benchmark::kMillisecond)->MinTime(1.0);
static void BM_VerifyTrapezoid(benchmark::State& state) { run(state, the_case().trapezoid, false); }
BENCHMARK(BM_VerifyTrapezoid)->Args({1, 1})->Args({1, 0})->Args({2, 1})->Args({2, 0})->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK_MAIN();

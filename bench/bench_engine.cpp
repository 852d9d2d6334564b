// Engine benchmarks (issue 2, "Speed"): the exact FOH simulation on 1e6 and 1e7 samples and the
// velocity-amplitude curve for 1e6 velocities (target: under 50 ms).
//
//   filter_foh  the FOH recurrence alone, on a precomputed input (the job SciPy's lfilter/lsim do;
//               bench/compare_scipy.py times those on the same system and input)
//   simulate    the whole scan: positions x(t_k) and surface z(x_k) evaluated in blocks, the
//               recurrence, and the summary (max |e|, its position, rms e), keep_series = false
//   recurrence  (issue 11, target 3) on 1e8 samples, in the same run: memcpy of the input (the
//               memory stream), the plain recursion (detail/foh.hpp, one sample after another) and
//               filter_foh's chunked recurrence on 1 and 2 threads (detail/foh_chunked.hpp);
//               recurrence/two_threads_over_one/T times a 1-thread and a 2-thread run back to back
//               in each iteration and reports their ratio (the target 1.8x) as the counter
//               `speedup`, with the per-pair spread (`speedup_min`, `speedup_max`); T = 0 is
//               filter_foh as shipped, T > 0 forces tiles of T groups (detail::chunked_filter_tiled)
//   curve       velocity_amplitude_curve: per velocity |H|, arg H and the three steady deviations,
//               plus the resonance and allowable velocity (split over the hardware threads; its
//               cpu column is the whole process's CPU time)
//
// Probe paper-table1 (f_n = 160 Hz, xi = 0.02); surface: sine A = 40 um, l = 2 mm scanned at 30 mm/s
// (15 Hz), time step 10 us (T_n / 625, much finer than the automatic T_n / 40, so that 1e7 samples
// are a 100 s scan rather than an absurdly long one; the cost per sample does not depend on dt).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "../src/detail/foh.hpp"          // the plain recursion, for the ratio
#include "../src/detail/foh_chunked.hpp"  // tile sizes of the threaded recurrence

#include "scanbound/deviation.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"

namespace {

using namespace scanbound;

constexpr double kAmplitude = 40e-6;   // [m]
constexpr double kSpacing = 2e-3;      // [m]
constexpr double kVelocity = 30e-3;    // [m/s]
constexpr double kTimeStep = 10e-6;    // [s]

const Probe& probe() {
  static const Probe p = builtin_probe("paper-table1");
  return p;
}

// u_k = A sin(2 pi v t_k / l), t_k = k dt.
std::vector<double> sine_input(std::size_t n) {
  std::vector<double> u(n);
  const double w = 2 * std::numbers::pi * kVelocity / kSpacing;
  for (std::size_t k = 0; k < n; ++k) u[k] = kAmplitude * std::sin(w * kTimeStep * static_cast<double>(k));
  return u;
}

void BM_filter(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const DiscreteSystem sys = discretize_foh(probe(), kTimeStep);
  const std::vector<double> u = sine_input(n);
  std::vector<double> y(n);
  for (auto _ : state) {
    filter_foh(sys, u, y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// The allocating overload: a fresh output vector per call (what lfilter does too).
void BM_filter_alloc(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const DiscreteSystem sys = discretize_foh(probe(), kTimeStep);
  const std::vector<double> u = sine_input(n);
  for (auto _ : state) {
    std::vector<double> y = filter_foh(sys, u);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_simulate(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const Surface s = sine_surface(kAmplitude, kSpacing);
  const Motion m = uniform_motion(kVelocity);
  SimulationOptions opt;
  opt.time_step_s = kTimeStep;
  opt.length_m = kVelocity * kTimeStep * static_cast<double>(n - 1);
  opt.keep_series = false;
  std::size_t samples = 0;
  for (auto _ : state) {
    SimulationResult r = simulate(probe(), s, m, opt);
    samples = r.samples;
    benchmark::DoNotOptimize(r.max_abs_deviation_m);
    benchmark::DoNotOptimize(r.rms_deviation_m);
  }
  state.counters["samples"] = static_cast<double>(samples);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(samples));
}

// The 1e8-sample input, made once for the four recurrence benchmarks (800 MB).
const std::vector<double>& big_input() {
  static const std::vector<double> u = sine_input(100'000'000);
  return u;
}

void BM_memcpy(benchmark::State& state) {
  const auto& u = big_input();
  std::vector<double> y(u.size());
  for (auto _ : state) {
    std::memcpy(y.data(), u.data(), u.size() * sizeof(double));
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(u.size()));
}

void BM_plain_recursion(benchmark::State& state) {
  const auto& u = big_input();
  const DiscreteSystem sys = discretize_foh(probe(), kTimeStep);
  std::vector<double> y(u.size());
  for (auto _ : state) {
    detail::run_foh(
        sys, u.size(), [&](std::size_t k) { return u[k]; }, [&](std::size_t k, double zm, double) { y[k] = zm; });
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(u.size()));
}

void BM_chunked(benchmark::State& state) {
  const auto& u = big_input();
  const DiscreteSystem sys = discretize_foh(probe(), kTimeStep);
  std::vector<double> y(u.size());
  for (auto _ : state) {
    filter_foh(sys, u, y, static_cast<unsigned>(state.range(0)));
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::to_string(state.range(0)) + " thread(s)");
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(u.size()));
}

// Session 10: the chunked recurrence with its outputs written through the caches (1) or streamed
// around them by non-temporal stores (2; what filter_foh does from detail::streaming_min_samples on),
// on 1 or 2 threads: recurrence/stores/T/S. The streamed output is not read for ownership first.
void BM_stores(benchmark::State& state) {
  const auto& u = big_input();
  const DiscreteSystem sys = discretize_foh(probe(), kTimeStep);
  std::vector<double> y(u.size());
  const auto threads = static_cast<unsigned>(state.range(0));
  const auto stores = state.range(1) == 1 ? detail::OutputStores::cached : detail::OutputStores::streaming;
  for (auto _ : state) {
    detail::chunked_filter(sys, u, y, detail::ChunkedFoh::default_chunk, threads, stores);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::to_string(threads) + (threads == 1 ? " thread, " : " threads, ") +
                 (state.range(1) == 1 ? "cached stores" : "streaming stores"));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(u.size()));
}

// The target's ratio in one benchmark: each iteration runs the 1-thread and the 2-thread filter back to
// back (alternating which goes first, so that neither always meets a warm or a cold cache), and the
// counters give sum(1-thread time) / sum(2-thread time) and the smallest and largest per-pair ratio.
void BM_two_over_one(benchmark::State& state) {
  const auto& u = big_input();
  const DiscreteSystem sys = discretize_foh(probe(), kTimeStep);
  std::vector<double> y(u.size());
  const auto tile = static_cast<std::size_t>(state.range(0));
  double one = 0, two = 0, lo = 1e300, hi = 0;
  std::size_t k = 0;
  auto timed = [&](unsigned threads) {
    const auto t0 = std::chrono::steady_clock::now();
    if (tile == 0 || threads == 1)
      filter_foh(sys, u, y, threads);
    else
      detail::chunked_filter_tiled(sys, u, y, detail::ChunkedFoh::default_chunk, threads, tile);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  for (auto _ : state) {
    double a, b;
    if (k++ % 2 == 0) {
      a = timed(1);
      b = timed(2);
    } else {
      b = timed(2);
      a = timed(1);
    }
    one += a;
    two += b;
    lo = std::min(lo, a / b);
    hi = std::max(hi, a / b);
  }
  state.counters["one_thread_ms"] = 1e3 * one / static_cast<double>(k);
  state.counters["two_threads_ms"] = 1e3 * two / static_cast<double>(k);
  state.counters["speedup"] = one / two;
  state.counters["speedup_min"] = lo;
  state.counters["speedup_max"] = hi;
  state.SetLabel(one / two >= 1.8 ? "target 1.8x met" : "target 1.8x MISSED");
  state.SetItemsProcessed(state.iterations() * 2 * static_cast<std::int64_t>(u.size()));
}

void BM_curve(benchmark::State& state) {
  CurveInput in;  // the paper's A80/2 sine: A = 40 um, l = 2 mm, 2 mm/s .. 600 mm/s, tolerance 1 um
  in.points = static_cast<std::size_t>(state.range(0));
  in.measure = static_cast<DeviationMeasure>(state.range(1));
  for (auto _ : state) {
    CurveResult r = velocity_amplitude_curve(probe(), in);
    benchmark::DoNotOptimize(r.points.data());
    benchmark::DoNotOptimize(r.allowable.velocity_m_s);
  }
  state.SetLabel(to_string(in.measure));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

}  // namespace

BENCHMARK(BM_filter)->Name("filter_foh")->Arg(1'000'000)->Arg(10'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_filter_alloc)->Name("filter_foh_alloc")->Arg(1'000'000)->Arg(10'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_memcpy)->Name("recurrence/memcpy")->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_plain_recursion)->Name("recurrence/plain")->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_chunked)->Name("recurrence/chunked")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
BENCHMARK(BM_stores)
    ->Name("recurrence/stores")
    ->ArgNames({"threads", "stores"})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->UseRealTime();
BENCHMARK(BM_two_over_one)
    ->Name("recurrence/two_threads_over_one")
    ->Arg(0)
    ->Arg(8)
    ->Arg(32)
    ->Arg(64)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10)
    ->UseRealTime();
BENCHMARK(BM_simulate)->Name("simulate")->Arg(1'000'000)->Arg(10'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_curve)
    ->Name("curve")
    ->Args({1'000'000, static_cast<int>(DeviationMeasure::amplitude)})
    ->Args({1'000'000, static_cast<int>(DeviationMeasure::form)})
    ->Args({1'000'000, static_cast<int>(DeviationMeasure::form_lag)})
    ->ArgNames({"velocities", "measure"})
    ->MeasureProcessCPUTime()  // the curve splits large runs over the hardware threads
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

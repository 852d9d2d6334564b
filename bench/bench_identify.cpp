// Identification of 1e6-sample recordings (target < 0.5 s), time next to accuracy.
//  - prototype: 144 Hz, xi = 0.0225 at 50 kHz, 20 s: a long record whose decay is a small part
//    (the usual case: the decay sinks into the noise after ~0.35 s);
//  - long decay: 2 kHz, xi = 2e-5 at 20 kHz, 50 s, noise 0.1 %: the decay fills the whole record,
//    so all 1e6 samples are in the Levenberg-Marquardt fit (the worst case).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "scanbound/identify.hpp"

namespace {

struct Case {
  double fn, xi, fs, noise_rel;
};
const Case kCases[] = {{144, 0.0225, 50'000, 3e-3}, {2000, 2e-5, 20'000, 1e-3}};

scanbound::UniformSignal recording(const Case& c) {
  const std::size_t n = 1'000'000;
  const double wn = 2 * std::numbers::pi * c.fn, s = c.xi * wn, wd = wn * std::sqrt(1 - c.xi * c.xi);
  const double d = 30e-6, tr = 0.0203;
  std::mt19937_64 g(7);
  std::normal_distribution<double> nd(0, c.noise_rel * d);
  scanbound::UniformSignal u;
  u.time_step_s = 1 / c.fs;
  u.values.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / c.fs, v = t - tr;
    const double free = v < 0 ? d : d * std::exp(-s * v) * (std::cos(wd * v) + s / wd * std::sin(wd * v));
    u.values[i] = 1e-6 + 0.5e-6 * t + free + nd(g);
  }
  return u;
}

void BM_Identify(benchmark::State& state) {
  const Case& c = kCases[state.range(0)];
  const auto u = recording(c);
  scanbound::IdentifyResult r;
  for (auto _ : state) {
    r = scanbound::identify_free_decay(u);
    // (not DoNotOptimize(r.natural_frequency_hz): with Debian's Google Benchmark 1.7.1 and g++ 12 -O3
    // its "+m,r" constraint corrupted the double in place - seen here as f_n = 19.98 Hz for 144 Hz)
    benchmark::ClobberMemory();
  }
  state.SetLabel(state.range(0) == 0 ? "prototype, decay in 2% of the record" : "long decay, all samples fitted");
  state.counters["samples_used"] = static_cast<double>(r.samples_used);
  state.counters["fn_rel_error"] = r.natural_frequency_hz / c.fn - 1;
  state.counters["fn_rel_uncertainty"] = r.natural_frequency_uncertainty_hz / c.fn;
  state.counters["xi_rel_error"] = r.damping_ratio / c.xi - 1;
  state.counters["lm_iterations"] = r.iterations;
  std::printf("case %ld: %s, %zu samples fitted, f_n error %.2e (u %.2e), xi error %.2e\n", state.range(0),
              scanbound::to_string(r.status), r.samples_used, r.natural_frequency_hz / c.fn - 1,
              r.natural_frequency_uncertainty_hz / c.fn, r.damping_ratio / c.xi - 1);
}
BENCHMARK(BM_Identify)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();

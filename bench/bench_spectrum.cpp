// Spectrum of 1e7 samples against FFTW's own execution time for that length, in the same binary.
// Target: amplitude_spectrum (window, r2c FFT, scaling, dominant peak) within 2x of fftw_execute of
// an r2c plan of the same length (FFTW_ESTIMATE, the planner scanbound uses). The ratio is printed
// as the counter `ratio_to_fftw` of BM_AmplitudeSpectrum (and on stdout). Times are wall-clock means;
// on a shared machine compare CPU times too.
#include <benchmark/benchmark.h>
#include <fftw3.h>

#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "scanbound/spectrum.hpp"

namespace {

constexpr std::size_t kN = 10'000'000;
double g_fftw_seconds = 0;

const std::vector<double>& signal() {
  static const std::vector<double> x = [] {
    std::vector<double> v(kN);
    std::mt19937_64 g(1);
    std::normal_distribution<double> nd(0, 1e-7);
    for (std::size_t i = 0; i < kN; ++i) v[i] = 1e-6 * std::sin(2 * std::numbers::pi * 0.0123457 * static_cast<double>(i)) + nd(g);
    return v;
  }();
  return x;
}

// Arg 1: the arrays advised to transparent huge pages, as scanbound does with its buffers (fewer page
// faults and TLB misses); the ratio is taken against the faster of the two baselines.
void BM_FftwExecute(benchmark::State& state) {
  const auto& x = signal();
  double* in = fftw_alloc_real(kN);
  fftw_complex* out = fftw_alloc_complex(kN / 2 + 1);
  if (state.range(0) == 1) {
    auto advise = [](void* p, std::size_t bytes) {
      constexpr std::uintptr_t huge = 2u << 20;
      const auto a = (reinterpret_cast<std::uintptr_t>(p) + huge - 1) & ~(huge - 1);
      const auto b = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(huge - 1);
      if (b > a) madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);
    };
    advise(in, kN * sizeof(double));
    advise(out, (kN / 2 + 1) * sizeof(fftw_complex));
  }
  fftw_plan p = fftw_plan_dft_r2c_1d(static_cast<int>(kN), in, out, FFTW_ESTIMATE);
  std::copy(x.begin(), x.end(), in);
  double total = 0;
  std::size_t runs = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    fftw_execute(p);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++runs;
    benchmark::ClobberMemory();  // (DoNotOptimize on a double lvalue is unsafe here: see bench_identify.cpp)
  }
  const double mean = total / static_cast<double>(runs);
  g_fftw_seconds = g_fftw_seconds > 0 ? std::min(g_fftw_seconds, mean) : mean;
  state.counters["seconds"] = mean;
  state.SetLabel(state.range(0) == 1 ? "huge pages" : "fftw_alloc");
  fftw_destroy_plan(p);
  fftw_free(in);
  fftw_free(out);
}
BENCHMARK(BM_FftwExecute)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_AmplitudeSpectrum(benchmark::State& state) {
  const auto& x = signal();
  scanbound::SpectrumOptions o;
  o.window = static_cast<scanbound::Window>(state.range(0));
  double total = 0, f = 0;
  std::size_t runs = 0;
  scanbound::amplitude_spectrum(x, 1e-4, o);  // plan once (cached), as in any repeated use
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto s = scanbound::amplitude_spectrum(x, 1e-4, o);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++runs;
    f = s.dominant.frequency_hz;
    benchmark::ClobberMemory();
  }
  const double mean = total / static_cast<double>(runs);
  state.counters["seconds"] = mean;
  state.counters["ratio_to_fftw"] = g_fftw_seconds > 0 ? mean / g_fftw_seconds : 0;
  state.counters["dominant_hz"] = f;  // accuracy next to time: the tone is at 123.457 Hz
  state.SetLabel(scanbound::to_string(o.window));
  std::printf("amplitude_spectrum(%s, 1e7): %.1f ms, FFTW execute %.1f ms, ratio %.2f (target <= 2), dominant %.6f Hz\n",
              scanbound::to_string(o.window), mean * 1e3, g_fftw_seconds * 1e3, mean / g_fftw_seconds, f);
}
BENCHMARK(BM_AmplitudeSpectrum)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_WelchPsd(benchmark::State& state) {
  const auto& x = signal();
  scanbound::WelchOptions o;
  o.segment_length = 4096;
  for (auto _ : state) benchmark::DoNotOptimize(scanbound::welch_psd(x, 1e-4, o).psd[10]);
}
BENCHMARK(BM_WelchPsd)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();

#pragma once
// FFTW3 glue (internal: FFTW stays out of the public headers). FFTW's planner is not thread-safe, so
// plans are made under one planner lock with FFTW_ESTIMATE (deterministic: no timing measurements)
// and cached by length, the cache under a lock of its own (a cached plan is found without waiting
// for a planning thread); executing a plan on new arrays (fftw_execute_dft_*) is thread-safe.
//
// Conventions (FFTW's, unnormalized):
//   forward:  X_k = sum_{j=0}^{n-1} x_j e^{-2 pi i j k / n}
//   backward: x_j = sum_{k=0}^{n-1} X_k e^{+2 pi i j k / n}   (n times the inverse)
#include <algorithm>
#include <complex>
#include <cstddef>
#include <memory>
#include <mutex>
#include <span>

namespace scanbound::detail {

// Aligned buffer from fftw_malloc (SIMD alignment, as FFTW's new-array execute requires).
template <class T>
class FftBuffer {
 public:
  FftBuffer() = default;
  explicit FftBuffer(std::size_t n);
  FftBuffer(FftBuffer&& o) noexcept : p_(o.p_), n_(o.n_) { o.p_ = nullptr; o.n_ = 0; }
  FftBuffer& operator=(FftBuffer&& o) noexcept;
  FftBuffer(const FftBuffer&) = delete;
  FftBuffer& operator=(const FftBuffer&) = delete;
  ~FftBuffer();
  T* data() { return p_; }
  const T* data() const { return p_; }
  std::size_t size() const { return n_; }
  T& operator[](std::size_t i) { return p_[i]; }
  const T& operator[](std::size_t i) const { return p_[i]; }

 private:
  T* p_ = nullptr;
  std::size_t n_ = 0;
};

using RealBuffer = FftBuffer<double>;
using ComplexBuffer = FftBuffer<std::complex<double>>;

// The lock of FFTW's planner, for code that plans FFTW transforms of its own (filter.cpp's
// overlap-save convolution): FFTW's planner, fftw_plan_* and fftw_destroy_plan, is not thread-safe,
// so every plan in the program is made and destroyed under this one lock (before session 11
// filter.cpp had a mutex of its own: a Gaussian filter and a spectrum planned on two threads at once
// could call the planner together).
std::unique_lock<std::recursive_mutex> fftw_planner_lock();

// Real-to-complex forward transform of length n: in has n values, out n/2 + 1 (bins 0..n/2).
// `in` is preserved.
void rfft(std::size_t n, const double* in, std::complex<double>* out);
// Complex transform of length n, in place allowed (in == out). sign: -1 forward, +1 backward.
void cfft(std::size_t n, std::complex<double>* in, std::complex<double>* out, int sign);

// Planning ahead, for a sweep whose transform lengths are known before its threads start: makes the
// plan of the first of `lengths` not yet planned (r2c, out of place, FFTW-aligned arrays: what rfft
// gets from FftBuffers), only if no other thread holds the planner (try-lock: it never waits), and
// at most the first 32 lengths (half the plan cache, so that planning ahead never evicts). Returns false
// once every length is planned (nothing left to do), true otherwise. Planning FFTW_ESTIMATE plans is
// deterministic, so a plan made ahead is the plan rfft would have made when it first needed it: the
// transforms are the same to the bit. The point: FFTW's planner is serialized (one mutex) and costs
// ~3 ms a length; made on demand, a thread needing a plan waits while the other one plans; made
// ahead by whichever thread finds the planner free, the planning runs beside the other thread's work.
bool plan_rfft_ahead(std::span<const std::size_t> lengths);

// The least n' >= n whose prime factors are 2, 3 and 5 only (a "5-smooth" length): FFTW plans such a
// length with its fastest codelets and few candidates, where a length with a large prime factor takes
// Rader's or Bluestein's algorithm and a long planner search (under the planner mutex, so it also
// serializes threaded sweeps). Consecutive 5-smooth numbers differ by under 7 % above 100.
inline std::size_t fft_friendly_length(std::size_t n) {
  if (n <= 1) return 1;
  std::size_t best = static_cast<std::size_t>(-1);
  for (std::size_t p5 = 1; p5 < best; p5 *= 5) {
    for (std::size_t p35 = p5; p35 < best; p35 *= 3) {
      std::size_t m = p35;
      while (m < n) m *= 2;  // the least 2^a p35 >= n
      best = std::min(best, m);
      if (p35 >= n) break;
    }
    if (p5 >= n) break;
  }
  return best;
}

}  // namespace scanbound::detail

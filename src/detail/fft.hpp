#pragma once
// FFTW3 glue (internal: FFTW stays out of the public headers). FFTW's planner is not thread-safe, so
// plans are made under one mutex with FFTW_ESTIMATE (deterministic: no timing measurements) and
// cached by length; executing a plan on new arrays (fftw_execute_dft_*) is thread-safe.
//
// Conventions (FFTW's, unnormalized):
//   forward:  X_k = sum_{j=0}^{n-1} x_j e^{-2 pi i j k / n}
//   backward: x_j = sum_{k=0}^{n-1} X_k e^{+2 pi i j k / n}   (n times the inverse)
#include <complex>
#include <cstddef>
#include <memory>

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

// Real-to-complex forward transform of length n: in has n values, out n/2 + 1 (bins 0..n/2).
// `in` is preserved.
void rfft(std::size_t n, const double* in, std::complex<double>* out);
// Complex transform of length n, in place allowed (in == out). sign: -1 forward, +1 backward.
void cfft(std::size_t n, std::complex<double>* in, std::complex<double>* out, int sign);

}  // namespace scanbound::detail

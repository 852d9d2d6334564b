#include "detail/vec_math.hpp"

#include <cmath>
#include <cstddef>

#if defined(SCANBOUND_LIBMVEC) && defined(__x86_64__)
#include <immintrin.h>

// libmvec's entry points (x86-64 vector function ABI: b = SSE2 2 lanes, d = AVX2 4 lanes; N = not
// masked, v = one vector argument). glibc's <math.h> declares them only under -ffast-math, which
// this project does not use, so they are declared here and called directly.
extern "C" {
__m128d _ZGVbN2v_sin(__m128d);
__m128d _ZGVbN2v_cos(__m128d);
__m256d _ZGVdN4v_sin(__m256d);
__m256d _ZGVdN4v_cos(__m256d);
}
#endif

namespace scanbound::detail {

namespace {

#if defined(SCANBOUND_LIBMVEC) && defined(__x86_64__)
using Block = void (*)(const double*, double*, std::size_t);

template <__m128d (*F)(__m128d)>
void run_sse2(const double* a, double* out, std::size_t n) {
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) _mm_storeu_pd(out + i, F(_mm_loadu_pd(a + i)));
  if (i < n) {
    alignas(16) double pad[2] = {a[i], 0.0};
    _mm_store_pd(pad, F(_mm_load_pd(pad)));
    out[i] = pad[0];
  }
}

template <__m256d (*F)(__m256d)>
__attribute__((target("avx2"))) void run_avx2(const double* a, double* out, std::size_t n) {
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(out + i, F(_mm256_loadu_pd(a + i)));
  if (i < n) {
    alignas(32) double pad[4] = {0.0, 0.0, 0.0, 0.0};
    for (std::size_t j = 0; i + j < n; ++j) pad[j] = a[i + j];
    _mm256_store_pd(pad, F(_mm256_load_pd(pad)));
    for (std::size_t j = 0; i + j < n; ++j) out[i + j] = pad[j];
  }
}

bool has_avx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

Block sin_kernel() {
  static const Block k = has_avx2() ? &run_avx2<_ZGVdN4v_sin> : &run_sse2<_ZGVbN2v_sin>;
  return k;
}
Block cos_kernel() {
  static const Block k = has_avx2() ? &run_avx2<_ZGVdN4v_cos> : &run_sse2<_ZGVbN2v_cos>;
  return k;
}
#endif

}  // namespace

void sin_block(std::span<const double> a, std::span<double> out) {
#if defined(SCANBOUND_LIBMVEC) && defined(__x86_64__)
  sin_kernel()(a.data(), out.data(), a.size());
#else
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = std::sin(a[i]);
#endif
}

void cos_block(std::span<const double> a, std::span<double> out) {
#if defined(SCANBOUND_LIBMVEC) && defined(__x86_64__)
  cos_kernel()(a.data(), out.data(), a.size());
#else
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = std::cos(a[i]);
#endif
}

}  // namespace scanbound::detail

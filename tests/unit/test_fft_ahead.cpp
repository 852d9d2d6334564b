// Planning FFTW plans ahead (detail::plan_rfft_ahead, session 10: the spectrum sweep's threads plan
// the next transform length while the planner is free instead of waiting for it on demand).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <complex>
#include <numbers>
#include <thread>
#include <vector>

#include "../../src/detail/fft.hpp"  // internal: the FFTW glue

using namespace scanbound;

namespace {

// X_k = sum_j x_j e^{-2 pi i j k / n}, summed directly in long double (the independent reference).
std::vector<std::complex<double>> direct_dft(const std::vector<double>& x) {
  const std::size_t n = x.size();
  std::vector<long double> c(n), s(n);  // e^{-2 pi i m / n}, m = j k mod n
  for (std::size_t m = 0; m < n; ++m) {
    const long double a = -2 * std::numbers::pi_v<long double> * static_cast<long double>(m) / static_cast<long double>(n);
    c[m] = std::cos(a);
    s[m] = std::sin(a);
  }
  std::vector<std::complex<double>> X(n / 2 + 1);
  for (std::size_t k = 0; k <= n / 2; ++k) {
    long double re = 0, im = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t m = (j * k) % n;
      re += x[j] * c[m];
      im += x[j] * s[m];
    }
    X[k] = {static_cast<double>(re), static_cast<double>(im)};
  }
  return X;
}

}  // namespace

// One length per call, while any is left; then false. Two threads calling it at once plan every
// length once between them (a try-lock: neither waits). The transforms with the plans made ahead
// match a direct DFT to rounding, and a plan made ahead is the one rfft executes (the same bits as
// a second transform of the same input).
TEST(FftAhead, PlansEachLengthOnceThenSaysDone) {
  const std::vector<std::size_t> lengths = {1000, 1080, 1152, 1215, 1250, 1296};  // 5-smooth, as the sweep's
  std::size_t calls = 0;
  auto worker = [&](std::size_t& mine) {
    for (int guard = 0; guard < 100000 && detail::plan_rfft_ahead(lengths); ++guard) ++mine;
  };
  std::size_t a = 0, b = 0;
  {
    std::jthread t1(worker, std::ref(a)), t2(worker, std::ref(b));
  }
  calls = a + b;
  EXPECT_GE(calls, lengths.size());           // at least one call per length planned
  EXPECT_FALSE(detail::plan_rfft_ahead(lengths));  // every length planned: nothing left
  for (std::size_t n : lengths) {
    std::vector<double> x(n);
    for (std::size_t j = 0; j < n; ++j)
      x[j] = std::sin(0.37 * static_cast<double>(j)) + 0.25 * std::cos(2 * std::numbers::pi * 17 * static_cast<double>(j) / n);
    detail::RealBuffer in(n);
    detail::ComplexBuffer out(n / 2 + 1), again(n / 2 + 1);
    for (std::size_t j = 0; j < n; ++j) in[j] = x[j];
    detail::rfft(n, in.data(), out.data());
    detail::rfft(n, in.data(), again.data());
    const auto ref = direct_dft(x);
    double peak = 0, err = 0;
    for (std::size_t k = 0; k <= n / 2; ++k) {
      peak = std::max(peak, std::abs(ref[k]));
      err = std::max(err, std::abs(out[k] - ref[k]));
      ASSERT_EQ(out[k], again[k]) << "n " << n << " k " << k;
    }
    EXPECT_LE(err, 1e-12 * peak) << "n " << n;
  }
}

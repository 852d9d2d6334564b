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
#include "scanbound/filter.hpp"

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

// The plan cache under concurrency (session 11: a lookup takes the cache lock alone, planning the
// planner lock, so that a thread whose plan is cached never waits while another plans). Two threads
// transform 80 lengths each (more than the cache's 64 plans: evictions while the other thread may
// execute an evicted plan), in opposite orders, every length twice; each transform matches the direct
// DFT to rounding, and both threads get the same bits for the same length.
TEST(FftAhead, ConcurrentTransformsAcrossEvictionsMatchTheDirectDft) {
  std::vector<std::size_t> lengths;
  for (std::size_t n = 40; lengths.size() < 80; n += 3) lengths.push_back(n);
  auto input = [](std::size_t n) {
    std::vector<double> x(n);
    for (std::size_t j = 0; j < n; ++j) x[j] = std::sin(0.61 * static_cast<double>(j)) + 0.1 * static_cast<double>(j % 7);
    return x;
  };
  using Spectra = std::vector<std::vector<std::complex<double>>>;
  auto worker = [&](bool reverse, Spectra& out) {
    out.assign(lengths.size(), {});
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t k = 0; k < lengths.size(); ++k) {
        const std::size_t i = reverse ? lengths.size() - 1 - k : k, n = lengths[i];
        const std::vector<double> x = input(n);
        detail::RealBuffer in(n);
        detail::ComplexBuffer spec(n / 2 + 1);
        std::copy(x.begin(), x.end(), in.data());
        detail::rfft(n, in.data(), spec.data());
        out[i].assign(spec.data(), spec.data() + n / 2 + 1);
      }
  };
  Spectra a, b;
  {
    std::jthread t1(worker, false, std::ref(a)), t2(worker, true, std::ref(b));
  }
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    const auto ref = direct_dft(input(lengths[i]));
    double peak = 0, err = 0;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      peak = std::max(peak, std::abs(ref[k]));
      err = std::max(err, std::abs(a[i][k] - ref[k]));
      ASSERT_EQ(a[i][k], b[i][k]) << "n " << lengths[i] << " k " << k;
    }
    EXPECT_LE(err, 1e-12 * peak) << "n " << lengths[i];
  }
}

// One planner lock for the whole program (session 11: filter.cpp's overlap-save convolution had a
// mutex of its own, so a Gaussian filter and a spectrum on two threads could call FFTW's planner,
// which is not thread-safe, at the same time). A thread filtering profiles (a plan pair made and
// destroyed per filter: kernels of more than 97 taps go through FFTW) beside one transforming new
// lengths: every result equals the one computed alone beforehand, to the bit.
TEST(FftAhead, GaussianFiltersAndTransformsOnTwoThreadsShareThePlannerLock) {
  const std::size_t n = 3000;
  std::vector<double> x(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 1e-6 * static_cast<double>(i);
    z[i] = 1e-6 * std::sin(2e4 * x[i]) + 2e-7 * std::cos(0.37 * static_cast<double>(i));
  }
  std::vector<double> cutoffs;
  for (int k = 0; k < 24; ++k) cutoffs.push_back((80 + 7 * k) * 1e-6);  // M ~ 80 .. 240 taps each side
  std::vector<std::size_t> lengths;
  for (std::size_t m = 997; lengths.size() < 40; m += 11) lengths.push_back(m);
  auto filter = [&](double c) {
    GaussianFilterOptions o;
    o.cutoff_m = c;
    return gaussian_filter(x, z, o);
  };
  auto transform = [&](std::size_t m) {
    detail::RealBuffer in(m);
    detail::ComplexBuffer out(m / 2 + 1);
    for (std::size_t j = 0; j < m; ++j) in[j] = z[j % n];
    detail::rfft(m, in.data(), out.data());
    return std::vector<std::complex<double>>(out.data(), out.data() + m / 2 + 1);
  };
  std::vector<std::vector<double>> lines_alone, lines;
  for (double c : cutoffs) lines_alone.push_back(filter(c));
  std::vector<std::vector<std::complex<double>>> spectra_alone, spectra;
  for (std::size_t m : lengths) spectra_alone.push_back(transform(m));
  {
    std::jthread a([&] {
      for (int pass = 0; pass < 3; ++pass)
        for (double c : cutoffs) lines.push_back(filter(c));
    });
    std::jthread b([&] {
      for (std::size_t m : lengths) spectra.push_back(transform(m + 1));  // new lengths: planned now
      for (std::size_t m : lengths) spectra.push_back(transform(m));
    });
  }
  ASSERT_EQ(lines.size(), 3 * cutoffs.size());
  for (std::size_t k = 0; k < lines.size(); ++k) ASSERT_EQ(lines[k], lines_alone[k % cutoffs.size()]) << "filter " << k;
  for (std::size_t k = 0; k < lengths.size(); ++k) ASSERT_EQ(spectra[lengths.size() + k], spectra_alone[k]) << "n " << lengths[k];
}

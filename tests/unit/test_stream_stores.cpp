// The chunked FOH recurrence with its outputs streamed around the caches (non-temporal stores,
// detail::OutputStores::streaming, issue 11 target 3): the same bits as the cached stores, on one and
// on two or three threads, at output addresses on and off the 16-byte alignment the stores need, with
// chunk lengths odd and even, in place too; and within 1e-12 of the peak of the plain recursion
// written out here in long double (the independent reference).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <span>
#include <vector>

#include "../../src/detail/foh_chunked.hpp"  // the store policy is an internal parameter
#include "scanbound/local_model.hpp"
#include "scanbound/simulate.hpp"

using namespace scanbound;

namespace {

// x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k),  z_m,k = x_k[0],  x_0 = [u_0, 0], in
// long double (the original, unshifted form of the recursion).
std::vector<double> stores_reference(const DiscreteSystem& sys, const std::vector<double>& u) {
  std::vector<double> y(u.size());
  if (u.empty()) return y;
  const long double p00 = sys.phi(0, 0), p01 = sys.phi(0, 1), p10 = sys.phi(1, 0), p11 = sys.phi(1, 1);
  const long double a0 = sys.gamma0(0), a1 = sys.gamma0(1), b0 = sys.gamma1(0), b1 = sys.gamma1(1);
  long double x0 = u[0], x1 = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    y[k] = static_cast<double>(x0);
    if (k + 1 == u.size()) break;
    const long double uk = u[k], un = u[k + 1];
    const long double n0 = p00 * x0 + p01 * x1 + a0 * uk + b0 * (un - uk);
    const long double n1 = p10 * x0 + p11 * x1 + a1 * uk + b1 * (un - uk);
    x0 = n0;
    x1 = n1;
  }
  return y;
}

// A sine near the probe's frequency, a slower one, steps and noise.
std::vector<double> stores_input(std::size_t n, double dt, double wn, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0, 0.1);
  std::vector<double> u(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    u[k] = 1.0 + std::sin(0.9 * wn * t) + 0.5 * std::cos(0.05 * wn * t + 0.3) + ((k / 977) % 2 ? 0.7 : 0.0) + noise(rng);
  }
  return u;
}

}  // namespace

// Lengths 1 .. 3e5, chunk lengths 1 .. 300 (odd ones leave a lane's last sample to a normal store),
// outputs at offset 0 and 1 double from a 16-byte boundary, on 1, 2 and 3 threads (tiles of 1 .. 4
// groups), out of place and in place.
TEST(StreamStores, StreamedOutputsAreTheCachedOnesToTheBit) {
  std::mt19937_64 rng(29);
  std::uniform_int_distribution<std::size_t> chunk(1, 300), tile(1, 4);
  std::uniform_real_distribution<double> log_n(2.0, 5.5);
  const Probe p = probe_from_modal(800.0, 0.03);
  const double wn = p.natural_frequency_rad_s, dt = 2 * std::numbers::pi / wn / 60;
  const DiscreteSystem sys = discretize_foh(p, dt);
  for (int c = 0; c < 16; ++c) {
    const std::size_t n = c == 0 ? 1 : c == 1 ? 300'000 : static_cast<std::size_t>(std::pow(10.0, log_n(rng)));
    const std::size_t L = c == 1 ? detail::ChunkedFoh::default_chunk : chunk(rng), T = tile(rng);
    const std::vector<double> u = stores_input(n, dt, wn, rng);
    const std::vector<double> ref = stores_reference(sys, u);
    std::vector<double> cached(n);
    detail::chunked_filter(sys, u, cached, L, 1, detail::OutputStores::cached);
    double peak = 0, err = 0;
    for (std::size_t j = 0; j < n; ++j) {
      peak = std::max(peak, std::fabs(ref[j]));
      err = std::max(err, std::fabs(cached[j] - ref[j]));
    }
    ASSERT_LE(err, 1e-12 * peak) << "n " << n << " L " << L;
    for (std::size_t offset : {std::size_t{0}, std::size_t{1}}) {
      std::vector<double> buffer(n + 2);
      // vector storage is 16-byte aligned (malloc): offset 1 puts every output off the boundary
      ASSERT_EQ(reinterpret_cast<std::uintptr_t>(buffer.data()) % 16, 0u);
      const std::span<double> y(buffer.data() + offset, n);
      detail::chunked_filter(sys, u, y, L, 1, detail::OutputStores::streaming);
      ASSERT_TRUE(std::equal(y.begin(), y.end(), cached.begin())) << "1 thread: n " << n << " L " << L << " offset " << offset;
      for (unsigned threads : {2u, 3u}) {
        std::fill(buffer.begin(), buffer.end(), 0.0);
        detail::chunked_filter_tiled(sys, u, y, L, threads, T, detail::OutputStores::streaming);
        ASSERT_TRUE(std::equal(y.begin(), y.end(), cached.begin()))
            << threads << " threads: n " << n << " L " << L << " tile " << T << " offset " << offset;
        std::copy(u.begin(), u.end(), y.begin());  // in place
        detail::chunked_filter_tiled(sys, y, y, L, threads, T, detail::OutputStores::streaming);
        ASSERT_TRUE(std::equal(y.begin(), y.end(), cached.begin()))
            << "in place, " << threads << " threads: n " << n << " L " << L << " tile " << T << " offset " << offset;
      }
    }
  }
}

// filter_foh from detail::streaming_min_samples on streams its outputs (automatic): an input of that
// length plus a partial group, on 1 and 2 threads, is the cached single-thread run to the bit and
// within 1e-12 of the long-double reference's peak.
TEST(StreamStores, FilterFohAboveTheThresholdIsTheCachedRunToTheBit) {
  const Probe p = probe_from_modal(3e3, 0.1);
  const double wn = p.natural_frequency_rad_s, dt = 2 * std::numbers::pi / wn / 40;
  const DiscreteSystem sys = discretize_foh(p, dt);
  std::mt19937_64 rng(5);
  const std::vector<double> piece = stores_input(10'007, dt, wn, rng);  // repeated: keeps the case short
  std::vector<double> u(detail::streaming_min_samples + 777);
  for (std::size_t j = 0; j < u.size(); ++j) u[j] = piece[j % piece.size()];
  std::vector<double> cached(u.size());
  detail::chunked_filter(sys, u, cached, detail::ChunkedFoh::default_chunk, 1, detail::OutputStores::cached);
  const std::vector<double> ref = stores_reference(sys, u);
  double peak = 0, err = 0;
  for (std::size_t j = 0; j < u.size(); ++j) {
    peak = std::max(peak, std::fabs(ref[j]));
    err = std::max(err, std::fabs(cached[j] - ref[j]));
  }
  EXPECT_LE(err, 1e-12 * peak);
  EXPECT_TRUE(filter_foh(sys, u, 1) == cached) << "1 thread";
  EXPECT_TRUE(filter_foh(sys, u, 2) == cached) << "2 threads";
}

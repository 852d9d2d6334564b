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
#include "recurrence_reference.hpp"

using namespace scanbound;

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
    const std::vector<double> u = test::recurrence_test_input(n, dt, wn, rng);
    const std::vector<double> ref = test::foh_sequential_reference(sys, u);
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
  const std::vector<double> piece = test::recurrence_test_input(10'007, dt, wn, rng);  // repeated: keeps the case short
  std::vector<double> u(detail::streaming_min_samples + 777);
  for (std::size_t j = 0; j < u.size(); ++j) u[j] = piece[j % piece.size()];
  std::vector<double> cached(u.size());
  detail::chunked_filter(sys, u, cached, detail::ChunkedFoh::default_chunk, 1, detail::OutputStores::cached);
  const std::vector<double> ref = test::foh_sequential_reference(sys, u);
  double peak = 0, err = 0;
  for (std::size_t j = 0; j < u.size(); ++j) {
    peak = std::max(peak, std::fabs(ref[j]));
    err = std::max(err, std::fabs(cached[j] - ref[j]));
  }
  EXPECT_LE(err, 1e-12 * peak);
  EXPECT_TRUE(filter_foh(sys, u, 1) == cached) << "1 thread";
  EXPECT_TRUE(filter_foh(sys, u, 2) == cached) << "2 threads";
}

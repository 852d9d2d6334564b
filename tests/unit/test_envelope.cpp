// The stylus-tip envelope (ISO 16610-41 disk filter, filter.hpp tip_envelope) against independent
// references: a brute-force envelope (the highest of densely sampled points of the ball's lower
// half-circle, placed on the profile) on random profiles, and closed forms for a step and a circle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "scanbound/error.hpp"
#include "scanbound/filter.hpp"

using namespace scanbound;

namespace {
// z linear between samples, written here.
double linear(const std::vector<double>& x, const std::vector<double>& z, double xq) {
  const auto hi = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin());
  const std::size_t i = std::min(std::max<std::size_t>(hi, 1), x.size() - 1) - 1;
  const double f = (xq - x[i]) / (x[i + 1] - x[i]);
  return z[i] + f * (z[i + 1] - z[i]);
}

// Brute force: the ball's centre above xq must clear every point of the profile within r; its
// lowest point is the tip. Ball points are taken at angles theta (offset d = r sin theta, N + 1 of
// them, dense where the half-circle is steep) and, in addition, at the offsets of the profile's
// vertices (where the maximum often is: a corner). Between those, the maximum over a segment is
// smooth in d, so the angular sampling converges quadratically.
double brute_envelope(const std::vector<double>& x, const std::vector<double>& z, double r, double xq, int N) {
  double best = -INFINITY;
  auto consider = [&](double d) {
    const double xp = xq + d;
    if (xp < x.front() || xp > x.back() || std::fabs(d) > r) return;
    best = std::max(best, linear(x, z, xp) + std::sqrt(std::max(0.0, r * r - d * d)) - r);
  };
  for (int k = 0; k <= N; ++k) consider(r * std::sin(-std::numbers::pi / 2 + std::numbers::pi * k / N));
  for (double xv : x) consider(xv - xq);
  return best;
}
}  // namespace

TEST(TipEnvelope, MatchesBruteForceOnRandomProfiles) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 12; ++trial) {
    std::uniform_real_distribution<double> spacing(2e-6, 20e-6), u(0, 1);
    std::normal_distribution<double> step(0, 3e-6);
    std::vector<double> x{0}, z{0};
    for (int i = 1; i < 150; ++i) {
      x.push_back(x.back() + spacing(rng));
      // a random walk with occasional large steps and spikes
      double dz = step(rng);
      if (u(rng) < 0.05) dz += (u(rng) < 0.5 ? -1 : 1) * 30e-6;
      z.push_back(z.back() + dz);
    }
    const double L = x.back();
    const double r = std::vector<double>{5e-6, 40e-6, 150e-6, 1.5e-3}[trial % 4];
    std::vector<double> at = x;
    for (int k = 0; k < 100; ++k) at.push_back(L * u(rng));
    const std::vector<double> env = tip_envelope(x, z, r, at);
    double worst = 0;
    for (std::size_t k = 0; k < at.size(); ++k) {
      const double ref = brute_envelope(x, z, r, at[k], 20000);
      // the brute force takes a subset of the ball's points: never above the exact envelope
      EXPECT_GE(env[k], ref - 1e-15) << "trial " << trial << " x " << at[k];
      worst = std::max(worst, env[k] - ref);
      EXPECT_GE(env[k], linear(x, z, at[k]) - 1e-18);  // the tip never sinks below the profile
    }
    // angular step pi/20000: the subset misses the maximum by at most r (pi/20000)^2 ~ 2.5e-8 r
    EXPECT_LE(worst, 3e-8 * r) << "trial " << trial << ", r = " << r;
  }
}

// A step up of height h at x_s (h < r): before it the ball rests on the corner,
//   z_tip(x) = max(0, h + sqrt(r^2 - (x_s - x)^2) - r)   for x_s - r <= x < x_s,
// 0 further away, h on the top. (Samples 1 um apart, the corner from x_s - 1 um to x_s.)
TEST(TipEnvelope, StepClosedForm) {
  const double h = 10e-6, r = 1.5e-3, xs = 5e-3;
  std::vector<double> x, z;
  for (int i = 0; i <= 10000; ++i) {
    x.push_back(i * 1e-6);
    z.push_back(x.back() >= xs - 1e-12 ? h : 0.0);
  }
  std::vector<double> at;
  for (int k = 0; k <= 400; ++k) at.push_back(xs - 0.3e-3 + k * 1e-6);
  const auto env = tip_envelope(x, z, r, at);
  for (std::size_t k = 0; k < at.size(); ++k) {
    // The corner is the segment from (xs - 1 um, 0) to (xs, h): the ball touches its upper vertex
    // (x = xs) until the segment's normal takes over, within 1 um of the corner.
    const double d = xs - at[k];
    double ref = at[k] >= xs ? h : std::max(0.0, h + std::sqrt(r * r - d * d) - r);
    if (d > 0 && d < 2e-6) continue;  // the corner segment itself (steep, 1 um wide)
    EXPECT_NEAR(env[k], ref, 1e-13) << at[k];
  }
  // where the ball bridges the step: 2 r h - h^2 = d^2 -> d = sqrt(h (2 r - h)) ~ 173 um
  const double reach = std::sqrt(h * (2 * r - h));
  const auto env2 = tip_envelope(x, z, r, {xs - reach + 5e-6, xs - reach - 5e-6});
  EXPECT_GT(env2[0], 0.0);
  EXPECT_EQ(env2[1], 0.0);
}

// A V-groove narrower than the ball: the tip rests on both rims and does not reach the bottom.
// Groove of depth D and half-width w (slopes D/w): if the ball touches the two rims (x_c -+ w, 0),
// its lowest point is at b(w) = sqrt(r^2 - w^2) - r when it does not touch the flanks, i.e. when
// the flank normal through the centre misses the flank: r m / sqrt(1 + m^2) >= w with m = D/w.
TEST(TipEnvelope, NarrowGrooveIsBridged) {
  const double r = 0.5e-3, w = 50e-6, D = 50e-6, xc = 1e-3;
  const std::vector<double> x{0, xc - w, xc, xc + w, 2e-3}, z{0, 0, -D, 0, 0};
  const auto env = tip_envelope(x, z, r, {xc});
  EXPECT_NEAR(env[0], std::sqrt(r * r - w * w) - r, 1e-15);
  EXPECT_NEAR(env[0], -2.50628e-6, 1e-11);  // 2.5 um into a 50 um groove
}

TEST(TipEnvelope, SampledProfileIsRefinedAndErrorsNameTheRule) {
  SampledProfile p{{0, 1e-3, 2e-3}, {0, 1e-6, 0}};
  const SampledProfile e = tip_envelope(p, 0.1e-3, 0.1e-3);
  EXPECT_EQ(e.x.size(), 21u);
  for (std::size_t i = 1; i < e.x.size(); ++i) EXPECT_NEAR(e.x[i] - e.x[i - 1], 0.1e-3, 1e-15);
  EXPECT_THROW(tip_envelope(p, 0.0), InputError);
  EXPECT_THROW(tip_envelope(p, -1e-3), InputError);
  EXPECT_THROW(tip_envelope(p.x, p.z, 1e-3, {3e-3}), InputError);
  try {
    (void)tip_envelope(p, NAN);
    FAIL();
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("tip_radius"), std::string::npos) << err.what();
  }
}

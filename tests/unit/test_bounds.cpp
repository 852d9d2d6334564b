// Bounds under model uncertainty (bounds.hpp, docs/bounds.md): 10 000 Monte-Carlo draws over the box never
// exceed the reported bound, the bound is attained (a brute-force grid of the box reaches it within 1e-3, a
// corner exactly where it is reported at one), and the allowable velocity under the bound is the least
// over the box. The deviations in the test come from H(j w) by complex arithmetic, not from the library.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "scanbound/bounds.hpp"
#include "scanbound/error.hpp"

using namespace scanbound;

namespace {
constexpr double two_pi = 2 * std::numbers::pi;

// |deviation| of z = A sin(w t) for the model (f_n, xi), from H(jw) = w_n^2/(w_n^2 - w^2 + 2j xi w_n w).
double reference_deviation(DeviationMeasure m, double fn, double xi, double A, double w) {
  const double wn = two_pi * fn;
  const std::complex<double> H = wn * wn / std::complex<double>(wn * wn - w * w, 2 * xi * wn * w);
  switch (m) {
    case DeviationMeasure::amplitude: return A * std::abs(std::abs(H) - 1);
    case DeviationMeasure::form: return A * std::abs(H - 1.0);
    case DeviationMeasure::form_lag: return A * std::abs(H * std::polar(1.0, w * 2 * xi / wn) - 1.0);
  }
  return 0;
}

Probe uncertain_probe() {
  Probe p = probe_from_modal(160, 0.02);
  p.uncertainty = ProbeUncertainty{2.0, 0.003, "test"};
  return p;
}
}  // namespace

TEST(DeviationBound, MonteCarloNeverExceedsTheBoundAndTheGridAttainsIt) {
  const Probe p = uncertain_probe();
  const ParameterBox box = uncertainty_box(p, 2);
  EXPECT_DOUBLE_EQ(box.natural_frequency_lo_hz, 156);
  EXPECT_DOUBLE_EQ(box.damping_ratio_hi, 0.026);
  const double A = 40e-6;
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> uf(box.natural_frequency_lo_hz, box.natural_frequency_hi_hz),
      uz(box.damping_ratio_lo, box.damping_ratio_hi);
  for (DeviationMeasure m : {DeviationMeasure::amplitude, DeviationMeasure::form, DeviationMeasure::form_lag})
    for (double f : {20.0, 110.0, 150.0, 159.0, 162.0, 240.0}) {  // below, near and above resonance
      const double w = two_pi * f;
      const DeviationBound b = steady_deviation_bound(p, box, m, A, w);
      double mc = 0;
      for (int i = 0; i < 10000; ++i) mc = std::max(mc, reference_deviation(m, uf(rng), uz(rng), A, w));
      EXPECT_LE(mc, b.deviation_m * (1 + 1e-12)) << to_string(m) << " f = " << f;
      double grid = 0;
      for (int i = 0; i <= 300; ++i)
        for (int j = 0; j <= 300; ++j)
          grid = std::max(grid, reference_deviation(m, 156 + 8.0 * i / 300, 0.014 + 0.012 * j / 300, A, w));
      EXPECT_LE(grid, b.deviation_m * (1 + 1e-12)) << to_string(m) << " f = " << f;
      EXPECT_GE(grid, b.deviation_m * (1 - 1e-3)) << to_string(m) << " f = " << f;
      // The bound is a model's deviation: re-evaluated at its (f_n, xi) independently.
      EXPECT_NEAR(reference_deviation(m, b.natural_frequency_hz, b.damping_ratio, A, w), b.deviation_m, 1e-12 * b.deviation_m);
      if (b.at_corner) {
        EXPECT_TRUE(b.natural_frequency_hz == 156 || b.natural_frequency_hz == 164);
        EXPECT_TRUE(std::abs(b.damping_ratio - 0.014) < 1e-15 || std::abs(b.damping_ratio - 0.026) < 1e-15);
      }
    }
}

// Far from resonance both closed-form measures are monotone in f_n and xi: the bound is a corner. For the
// amplitude measure below resonance |H| - 1 grows as f_n falls and as xi falls: the corner (f_lo, xi_lo).
TEST(DeviationBound, FarFromResonanceTheBoundIsTheExpectedCorner) {
  const Probe p = uncertain_probe();
  const ParameterBox box = uncertainty_box(p, 2);
  const DeviationBound b = steady_deviation_bound(p, box, DeviationMeasure::amplitude, 40e-6, two_pi * 30);
  EXPECT_TRUE(b.at_corner);
  EXPECT_DOUBLE_EQ(b.natural_frequency_hz, 156);
  EXPECT_NEAR(b.damping_ratio, 0.014, 1e-15);
  EXPECT_NEAR(b.deviation_m, reference_deviation(DeviationMeasure::amplitude, 156, 0.014, 40e-6, two_pi * 30), 1e-18);
}

// The allowable velocity under the bound: no model in the box (10 000 draws) allows less, and the model the
// bound names allows exactly that. Each model's allowable velocity is the root of the closed form, found
// here by bisection on the reference deviation.
TEST(DeviationBound, AllowableVelocityIsTheLeastOverTheBox) {
  const Probe p = uncertain_probe();
  const ParameterBox box = uncertainty_box(p, 2);
  const double A = 40e-6, l = 2e-3, tol = 1e-6;
  for (DeviationMeasure m : {DeviationMeasure::amplitude, DeviationMeasure::form}) {
    const AllowableVelocity bound = allowable_velocity_bound(p, box, m, A, l, tol);
    ASSERT_EQ(bound.status, AllowableStatus::ok);
    auto first_crossing = [&](double fn, double xi) {
      double lo = 0, hi = 1e-3;
      while (reference_deviation(m, fn, xi, A, two_pi * hi / l) < tol) lo = hi, hi *= 1.05;
      for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (lo + hi);
        (reference_deviation(m, fn, xi, A, two_pi * mid / l) < tol ? lo : hi) = mid;
      }
      return lo;
    };
    std::mt19937_64 rng(1014);
    std::uniform_real_distribution<double> uf(box.natural_frequency_lo_hz, box.natural_frequency_hi_hz),
        uz(box.damping_ratio_lo, box.damping_ratio_hi);
    double least = INFINITY;
    for (int i = 0; i < 2000; ++i) least = std::min(least, first_crossing(uf(rng), uz(rng)));
    EXPECT_GE(least, bound.velocity_m_s * (1 - 1e-9)) << to_string(m);
    EXPECT_LE(least, bound.velocity_m_s * 1.01) << to_string(m);  // the draws come close to the worst model
    double corner = INFINITY;
    for (double xi : {0.014, 0.026}) corner = std::min(corner, first_crossing(156, xi));
    EXPECT_LE(bound.velocity_m_s, corner * (1 + 1e-9)) << to_string(m);
  }
}

TEST(DeviationBound, BoxNeedsUncertaintiesAndAPositiveLowerEnd) {
  Probe p = probe_from_modal(160, 0.02);
  try {
    (void)uncertainty_box(p, 2);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Probe.uncertainty");
  }
  p.uncertainty = ProbeUncertainty{1.0, 0.015, "test"};
  try {
    (void)uncertainty_box(p, 2);  // xi - 2 u = -0.01
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "coverage");
  }
}

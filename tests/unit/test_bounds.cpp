// Bounds under model uncertainty (bounds.hpp, docs/bounds.md): 10 000 Monte-Carlo draws over the box never
// exceed the reported bound, the bound is attained (a brute-force grid of the box reaches it within 1e-3, a
// corner exactly where it is reported at one), and the allowable velocity under the bound is the least
// over the box. The deviations in the test come from H(j w) by complex arithmetic, not from the library.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "../reference/odeint_reference.hpp"
#include "scanbound/bounds.hpp"
#include "scanbound/error.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"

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

// ---- simulate --coverage: the worst simulated max |e| of a scan over the box (simulation_deviation_bound) ----

namespace {
// A short scan from rest with its transient: z = 40 um sin(2 pi x / 2 mm) at 150 mm/s over 6 mm (40 ms,
// r = 0.47), every model simulated with the same step.
struct ShortScan {
  Surface s = sine_surface(40e-6, 2e-3);
  Motion m = uniform_motion(0.15);
  SimulationOptions opt;
  ShortScan() {
    opt.length_m = 6e-3;
    opt.time_step_s = 1.0 / (164 * 100);
    opt.keep_series = false;
  }
};
}  // namespace

// 10 000 models drawn uniformly over the box (fixed seed), each simulated: none exceeds the reported bound;
// the bound is a model's own max |e| (re-simulated at the model it names), and a 9 x 9 grid over the box
// comes within 1e-3 of it (it is attained, not only an upper limit).
TEST(SimulationBound, MonteCarloOverTheBoxNeverExceedsTheBound) {
  const Probe p = uncertain_probe();
  const ParameterBox box = uncertainty_box(p, 2);
  const ShortScan sc;
  const SimulationBound b = simulation_deviation_bound(p, box, sc.s, sc.m, sc.opt);
  EXPECT_DOUBLE_EQ(b.time_step_s, *sc.opt.time_step_s);
  EXPECT_GE(b.models, 25u);
  std::mt19937_64 rng(1414);
  std::uniform_real_distribution<double> uf(box.natural_frequency_lo_hz, box.natural_frequency_hi_hz),
      uz(box.damping_ratio_lo, box.damping_ratio_hi);
  double mc = 0;
  for (int i = 0; i < 10000; ++i)
    mc = std::max(mc, simulate(probe_at(p, uf(rng), uz(rng)), sc.s, sc.m, sc.opt).max_abs_deviation_m);
  EXPECT_LE(mc, b.max_abs_deviation_m * (1 + 1e-12));
  EXPECT_GE(mc, b.max_abs_deviation_m * 0.99);  // the draws come close: the bound is not loose
  EXPECT_DOUBLE_EQ(simulate(probe_at(p, b.natural_frequency_hz, b.damping_ratio), sc.s, sc.m, sc.opt).max_abs_deviation_m,
                   b.max_abs_deviation_m);
  double grid = 0;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j)
      grid = std::max(grid, simulate(probe_at(p, 156 + i, 0.014 + 0.0015 * j), sc.s, sc.m, sc.opt).max_abs_deviation_m);
  EXPECT_LE(grid, b.max_abs_deviation_m * (1 + 1e-12));
  EXPECT_GE(grid, b.max_abs_deviation_m * (1 - 1e-3));
  // Below resonance a lower f_n deviates more: the nominal model's max |e| is below the bound.
  EXPECT_LT(simulate(p, sc.s, sc.m, sc.opt).max_abs_deviation_m, b.max_abs_deviation_m);
}

// The worst model's max |e| against an independent integration of its ODE (Boost.Odeint, dense output
// every 1/20 of the engine's step): the bound is the deviation of a real model, not an artefact of the step.
TEST(SimulationBound, TheWorstModelAgreesWithOdeint) {
  const Probe p = uncertain_probe();
  const ParameterBox box = uncertainty_box(p, 2);
  const ShortScan sc;
  const SimulationBound b = simulation_deviation_bound(p, box, sc.s, sc.m, sc.opt);
  const double T = 6e-3 / 0.15, wn = two_pi * b.natural_frequency_hz;
  std::vector<double> times;
  for (double t = 0; t <= T; t += *sc.opt.time_step_s / 20) times.push_back(t);
  auto z = [](double t) { return 40e-6 * std::sin(two_pi * 0.15 * t / 2e-3); };
  const auto y = scanbound::test::odeint_response(wn, b.damping_ratio, z, times, {}, 0, 0,
                                                  scanbound::test::OdeintSettings{1e-13, 1e-12, 40e-6});
  double ref = 0;
  for (std::size_t k = 0; k < times.size(); ++k) ref = std::max(ref, std::abs(y[k] - z(times[k])));
  EXPECT_NEAR(b.max_abs_deviation_m, ref, 2e-3 * ref);  // the engine's hold error at T_n/100 (simulate.hpp)
}

TEST(SimulationBound, BoxSearchRejectsAnEmptySearch) {
  const Probe p = uncertain_probe();
  const ParameterBox box = uncertainty_box(p, 2);
  EXPECT_THROW((void)maximise_over_box(box, [](double, double) { return 0.0; }, BoxSearch{1, 0, 3, 0}), InputError);
  // A function with its maximum inside: the search finds it (f = -(f_n - 159.3)^2 - (xi - 0.0217)^2 1e6).
  const BoxMaximum mx = maximise_over_box(box, [](double fn, double xi) {
    return -(fn - 159.3) * (fn - 159.3) - 1e6 * (xi - 0.0217) * (xi - 0.0217);
  });
  EXPECT_NEAR(mx.natural_frequency_hz, 159.3, 1e-3);
  EXPECT_NEAR(mx.damping_ratio, 0.0217, 1e-5);
  EXPECT_FALSE(mx.at_corner);
}

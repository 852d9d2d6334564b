// Steps at the samples (issue 11, target 5; SimulationOptions::step_at_samples, docs/stream.md "Steps
// of their own length"): the variable-step coefficients against Eigen's exponential of the
// augmented matrix, a scan of a sampled profile under an accelerating and decelerating velocity table
// against Boost.Odeint and against the uniform engine at a very fine step, and the stream in blocks of
// random sizes.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "reference/odeint_reference.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "probe_variants.hpp"

using namespace scanbound;

namespace {

// The reference: in the scaled state y = [z_m, (dz_m/dt)/w_n] and h = w_n dt, the augmented matrix
//   M = [[A h, B h, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]]  (5 x 5),  A = [[0, 1], [-1, -2 xi]],
// whose exponential holds e^{A h} and int_0^1 e^{A h (1 - s)} B h s^j / j! ds for j = 0, 1, 2 in its
// top rows (the input u = c0 + c1 s + c2 s^2 / 2 as the state of a chain of integrators), so
//   gamma0 = E[:, 2], gamma1 = E[:, 3], gamma2 (weight s^2 - s) = 2 E[:, 4] - E[:, 3].
struct Reference {
  Eigen::Matrix2d phi;
  Eigen::Vector2d g0, g1, g2;
};
Reference augmented_reference(double xi, double h) {
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  M(0, 1) = h;
  M(1, 0) = -h;
  M(1, 1) = -2 * xi * h;
  M(1, 2) = h;
  M(2, 3) = 1;
  M(3, 4) = 1;
  const Eigen::Matrix<double, 5, 5> E = M.exp();
  Reference r;
  r.phi = E.block<2, 2>(0, 0);
  r.g0 = E.block<2, 1>(0, 2);
  r.g1 = E.block<2, 1>(0, 3);
  r.g2 = 2 * E.block<2, 1>(0, 4) - E.block<2, 1>(0, 3);
  return r;
}

}  // namespace

// Every entry of phi, gamma0, gamma1, gamma2 (scaled back to y) within a + 1e-12 |entry| of the
// reference, a = 2e-13 for xi <= 2 and 2e-12 for xi = 5, over xi = 1e-4 .. 5 (1 and 1 +- 1e-9
// included) and w_n h = 1e-6 .. 10: the series below r w_n h = 2 (r the spectral radius of A) and the
// closed form above, whose G1, G2 lose digits as h -> 0 (~ eps |A^{-1}|^3 / h^2: 4e-13 at xi = 5,
// w_n h = 0.3, just above the series' range).
TEST(StepAtSamples, CoefficientsMatchTheAugmentedExponential) {
  const double wn = 2 * std::numbers::pi * 150;
  double worst = 0;
  for (double xi : {1e-4, 0.05, 0.3, 0.7, 1 - 1e-9, 1.0, 1 + 1e-9, 1.3, 2.0, 5.0})
    for (double h : {1e-6, 1e-4, 1e-3, 0.01, 0.0628, 0.1, 0.3, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 5.0, 10.0}) {
      const Probe p = test::probe_with(150, xi);
      const QuadraticHoldStep s = discretize_quadratic_hold(p, h / wn);
      const Reference r = augmented_reference(xi, h);
      // scaled: phi_s = S^{-1} phi S, gamma_s = S^{-1} gamma, S = diag(1, w_n)
      const double got[10] = {s.phi(0, 0), s.phi(0, 1) * wn, s.phi(1, 0) / wn, s.phi(1, 1), s.gamma0(0),
                              s.gamma0(1) / wn, s.gamma1(0), s.gamma1(1) / wn, s.gamma2(0), s.gamma2(1) / wn};
      const double want[10] = {r.phi(0, 0), r.phi(0, 1), r.phi(1, 0), r.phi(1, 1), r.g0(0),
                               r.g0(1), r.g1(0), r.g1(1), r.g2(0), r.g2(1)};
      const double a = xi <= 2 ? 2e-13 : 2e-12;
      for (int i = 0; i < 10; ++i) {
        const double err = std::fabs(got[i] - want[i]);
        worst = std::max(worst, err / (a + 1e-12 * std::fabs(want[i])));
        EXPECT_LE(err, a + 1e-12 * std::fabs(want[i])) << "xi " << xi << " w_n h " << h << " entry " << i;
      }
    }
  // phi and gamma0, gamma1 are discretize_foh's (the uniform engine's) at the same step.
  for (double xi : {0.1, 1.0, 3.0}) {
    const Probe p = test::probe_with(150, xi);
    const QuadraticHoldStep s = discretize_quadratic_hold(p, 0.3 / wn);
    const DiscreteSystem d = discretize_foh(p, 0.3 / wn);
    EXPECT_LE((s.phi - d.phi).cwiseAbs().maxCoeff(), 1e-12 * wn);
    EXPECT_LE((s.gamma0 - d.gamma0).cwiseAbs().maxCoeff(), 1e-12 * wn);
    EXPECT_LE((s.gamma1 - d.gamma1).cwiseAbs().maxCoeff(), 1e-12 * wn);
  }
  RecordProperty("worst_relative_to_bound", std::to_string(worst));
}

namespace {

// A rough sampled profile (uneven spacing, random heights: kinks at every sample) and a velocity
// table that accelerates, cruises, decelerates and accelerates again, its knots between the samples.
Surface rough_profile() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dx(5e-6, 15e-6), dz(-1e-6, 1e-6);
  SampledProfile sp;
  double x = 0;
  for (int i = 0; i < 300; ++i) {
    sp.x.push_back(x);
    sp.z.push_back(dz(rng) + 2e-6 * std::sin(2 * std::numbers::pi * x / 1e-3));
    x += dx(rng);
  }
  return sampled_surface(std::move(sp), "rough test profile");
}
Motion test_table() {
  return table_motion({0, 0.3e-3, 0.9e-3, 1.6e-3, 2.2e-3, 2.9e-3, 4e-3}, {0.0, 8e-3, 12e-3, 12e-3, 3e-3, 9e-3, 0.0});
}

}  // namespace

// The scan against Boost.Odeint (dopri5, abs/rel 1e-13 / 1e-12 on the scaled state, restarted at
// every breakpoint: the crossings by Motion::time_at, the table's knots) at every step's time, and at
// the samples' crossings: z_m within 1e-10 of the profile's amplitude (2 um); against the uniform engine
// at 2e6 steps (dt = 1 us): max |e| within 0.2 % (the uniform grid reads between kinks) and rms within
// 0.5 %.
TEST(StepAtSamples, SampledScanMatchesOdeintAndAFineUniformRun) {
  const Probe p = test::probe_with(150, 0.3);
  const Surface s = rough_profile();
  const Motion m = test_table();
  const double L = 2.8e-3;
  SimulationOptions o;
  o.length_m = L;
  o.step_at_samples = true;
  const SimulationResult r = simulate(p, s, m, o);
  const auto& S = r.series;
  ASSERT_GT(S.t.size(), 300u);
  // every sample crossed is a step's end
  std::vector<double> breaks;
  const SampledProfile* sp = s.sampled();
  for (double xs : sp->x)
    if (xs > 0 && xs < L) breaks.push_back(m.time_at(xs));
  std::size_t found = 0;
  for (double tb : breaks)
    found += std::binary_search(S.t.begin(), S.t.end(), tb) ||
             std::any_of(S.t.begin(), S.t.end(), [&](double t) { return std::fabs(t - tb) <= 1e-15; });
  EXPECT_EQ(found, breaks.size());
  for (double tk : m.knot_times())
    if (tk < r.duration_s) breaks.push_back(tk);
  // the longest step is the cap T_n / 100
  EXPECT_LE(r.time_step_s, 2 * std::numbers::pi / p.natural_frequency_rad_s / 100 * (1 + 1e-12));
  const auto ref = scanbound::test::odeint_response(
      p.natural_frequency_rad_s, p.damping_ratio, [&](double t) { return s.height(m.position(t)); }, S.t, breaks,
      S.z[0], 0, scanbound::test::OdeintSettings{1e-13, 1e-12, 1e-6});
  ASSERT_EQ(ref.size(), S.t.size());
  double worst = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) worst = std::max(worst, std::fabs(ref[k] - S.z_m[k]));
  EXPECT_LE(worst, 2e-16) << "max |z_m - odeint| over the steps";
  // the uniform engine at a very fine step
  SimulationOptions u;
  u.length_m = L;
  u.time_step_s = 1e-6;
  u.keep_series = false;
  const SimulationResult fine = simulate(p, s, m, u);
  EXPECT_NEAR(r.max_abs_deviation_m, fine.max_abs_deviation_m, 2e-3 * r.max_abs_deviation_m);
  EXPECT_NEAR(r.rms_deviation_m, fine.rms_deviation_m, 5e-3 * r.rms_deviation_m);
  EXPECT_GE(r.max_abs_deviation_m, fine.max_abs_deviation_m * (1 - 1e-9)) << "the kinks are read exactly";
  EXPECT_NEAR(r.duration_s, fine.duration_s, 1e-12);
}

// Streamed in blocks of random sizes (SimulationOptions::block_samples), summary only and with the
// caller's blocks: the same summary and the same samples, to the bit, as the kept series.
TEST(StepAtSamples, RandomBlockSizesGiveTheSameSummary) {
  const Probe p = test::probe_with(150, 0.3);
  const Surface s = rough_profile();
  const Motion m = test_table();
  SimulationOptions o;
  o.length_m = 2.8e-3;
  o.step_at_samples = true;
  const SimulationResult kept = simulate(p, s, m, o);
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::size_t> block(1, 3000);
  for (int trial = 0; trial < 6; ++trial) {
    SimulationOptions b = o;
    b.keep_series = false;
    b.block_samples = trial == 0 ? 1 : block(rng);
    std::vector<double> t, e;
    std::size_t next = 0;
    b.on_block = [&](const SimulationBlock& blk) {
      EXPECT_EQ(blk.first, next);
      next += blk.t.size();
      t.insert(t.end(), blk.t.begin(), blk.t.end());
      e.insert(e.end(), blk.e.begin(), blk.e.end());
    };
    const SimulationResult r = simulate(p, s, m, b);
    EXPECT_EQ(r.samples, kept.samples);
    EXPECT_EQ(r.max_abs_deviation_m, kept.max_abs_deviation_m);
    EXPECT_EQ(r.max_abs_deviation_position_m, kept.max_abs_deviation_position_m);
    EXPECT_EQ(r.rms_deviation_m, kept.rms_deviation_m);
    EXPECT_EQ(r.time_step_s, kept.time_step_s);
    EXPECT_EQ(t, kept.series.t);
    EXPECT_EQ(e, kept.series.e);
  }
}

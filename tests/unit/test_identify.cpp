// Free-decay identification against synthetic recordings made from the model's closed form
// (free_decay_synth.hpp), with seeded noise.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "free_decay_synth.hpp"
#include "scanbound/identify.hpp"
#include "scanbound/probe.hpp"
#include "support.hpp"

using namespace scanbound;
using scanbound::test::DecaySpec;
using scanbound::test::make_decay;

namespace {

IdentifyResult identify(const DecaySpec& p, const IdentifyOptions& opt = {}) {
  const auto r = make_decay(p);
  return identify_free_decay(make_uniform_signal(r.t, r.z), opt);
}

std::string describe(const DecaySpec& p) {
  return "f_n " + std::to_string(p.natural_frequency_hz) + " Hz, xi " + std::to_string(p.damping_ratio) + ", fs/f_n " +
         std::to_string(p.sampling_ratio) + ", noise " + std::to_string(p.noise) + ", seed " + std::to_string(p.seed);
}

// Cramér-Rao lower bound of the free-decay model, independent of src/identify.cpp.
//
// After the release (u = t - t_r >= 0) the synthetic recording is
//   y(u) = B e^{-xi w_n u} cos(w_d u + phi) + c + d u,   w_n = 2 pi f_n, w_d = w_n sqrt(1 - xi^2),
// theta = (f_n, xi, B, phi, c, d), plus white Gaussian noise of standard deviation sigma. The Fisher
// information of theta is F = J^T J / sigma^2, J_ik = dy(u_i)/d theta_k at the true theta over the
// samples after the release, and every unbiased estimator has Cov >= F^{-1}. With
// E = e^{-xi w_n u}, C = cos(w_d u + phi), S = sin(w_d u + phi):
//   dy/d(xi w_n) = -u B E C,  dy/d w_d = -u B E S,
//   d(xi w_n)/d f_n = 2 pi xi,  d w_d/d f_n = 2 pi sqrt(1 - xi^2),
//   d(xi w_n)/d xi = w_n,  d w_d/d xi = -w_n xi / sqrt(1 - xi^2),
//   dy/dB = E C,  dy/d phi = -B E S,  dy/dc = 1,  dy/dd = u.
// The columns are scaled by (f_n, xi, B, 1, B, B/u_max), so that F^{-1}(0,0) and F^{-1}(1,1) are
// the relative variances of f_n and xi and F is well conditioned.
struct DecayCrb {
  double natural_frequency_rel = 0;  // sqrt(CRB(f_n)) / f_n [1]
  double damping_ratio_rel = 0;      // sqrt(CRB(xi)) / xi [1]
  std::size_t samples = 0;           // samples after the release
  double jacobian_check = 0;         // max |analytic - central difference| / max |column|
  double correlation = 0;            // CRB correlation of f_n and xi [1]
};

DecayCrb decay_crb(DecaySpec p, double noise_sd_m) {
  p.noise = 0;
  const auto rec = make_decay(p);
  const double fn = p.natural_frequency_hz, xi = p.damping_ratio, B = rec.amplitude_m;
  const double phi0 = -std::atan(xi / std::sqrt(1 - xi * xi)) + (p.deflection_m < 0 ? std::numbers::pi : 0.0);
  const double c0 = p.offset_m + p.drift_m_s * rec.release_time_s, d0 = p.drift_m_s;
  std::vector<double> u;
  std::vector<double> z;
  for (std::size_t i = 0; i < rec.t.size(); ++i)
    if (rec.t[i] >= rec.release_time_s) {
      u.push_back(rec.t[i] - rec.release_time_s);
      z.push_back(rec.z[i]);
    }
  const std::size_t m = u.size();
  const double umax = u.back();
  using Vec = Eigen::Matrix<double, 6, 1>;
  const Vec scale = (Vec() << fn, xi, B, 1.0, B, B / umax).finished();
  const Vec theta0 = (Vec() << fn, xi, B, phi0, c0, d0).finished();
  auto model = [](const Vec& th, double uu) {
    const double wn = 2 * std::numbers::pi * th[0], wd = wn * std::sqrt(1 - th[1] * th[1]);
    return th[2] * std::exp(-th[1] * wn * uu) * std::cos(wd * uu + th[3]) + th[4] + th[5] * uu;
  };
  Eigen::MatrixXd J(m, 6), Jcd(m, 6);
  const double wn = 2 * std::numbers::pi * fn, sg = xi * wn, wd = wn * std::sqrt(1 - xi * xi);
  double model_error = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double E = std::exp(-sg * u[i]), C = std::cos(wd * u[i] + phi0), S = std::sin(wd * u[i] + phi0);
    const double dys = -u[i] * B * E * C, dyw = -u[i] * B * E * S;
    const auto r = static_cast<Eigen::Index>(i);
    J(r, 0) = dys * 2 * std::numbers::pi * xi + dyw * 2 * std::numbers::pi * std::sqrt(1 - xi * xi);
    J(r, 1) = dys * wn - dyw * wn * xi / std::sqrt(1 - xi * xi);
    J(r, 2) = E * C;
    J(r, 3) = -B * E * S;
    J(r, 4) = 1;
    J(r, 5) = u[i];
    model_error = std::max(model_error, std::abs(model(theta0, u[i]) - z[i]));
    for (int k = 0; k < 6; ++k) {
      Vec hi = theta0, lo = theta0;
      const double h = 1e-6 * scale[k];
      hi[k] += h;
      lo[k] -= h;
      Jcd(r, k) = (model(hi, u[i]) - model(lo, u[i])) / (2 * h);
    }
  }
  // The model with these theta is the recording (noise-free) after the release.
  EXPECT_LT(model_error, 1e-12 * B) << "the CRB's model is not the synthetic recording";
  const Eigen::MatrixXd Js = J * scale.asDiagonal();
  const Eigen::MatrixXd Jcds = Jcd * scale.asDiagonal();
  DecayCrb out;
  for (int k = 0; k < 6; ++k)
    out.jacobian_check = std::max(out.jacobian_check, (Js.col(k) - Jcds.col(k)).cwiseAbs().maxCoeff() / Js.col(k).cwiseAbs().maxCoeff());
  const Eigen::Matrix<double, 6, 6> F = Js.transpose() * Js / (noise_sd_m * noise_sd_m);
  const Eigen::Matrix<double, 6, 6> Cov = F.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  out.natural_frequency_rel = std::sqrt(Cov(0, 0));
  out.damping_ratio_rel = std::sqrt(Cov(1, 1));
  out.correlation = Cov(0, 1) / std::sqrt(Cov(0, 0) * Cov(1, 1));
  out.samples = m;
  return out;
}

}  // namespace

// The precision target: f_n within 0.05 % and xi within 2 % at SNR >= 40 dB (noise 1 % of B),
// over f_n 20 Hz - 2 kHz, sampling 5-20x f_n, with offset, drift and a contact segment.
// At 40 dB this holds for light damping (xi <= 0.02 here). A heavily damped decay holds only a few
// cycles, and the data themselves then do not determine f_n to 0.05 % at 40 dB: the fit's
// uncertainty (validated by the coverage test below) already exceeds the target, so those cases are
// checked at the SNR where the target is statistically reachable (70 dB), and the test asserts that
// at 40 dB it is the information, not the algorithm, that falls short.
TEST(Identify, PrecisionAcrossTheRangeAt40dB) {
  unsigned seed = 11;
  for (double fn : {20.0, 144.0, 2000.0})
    for (double q : {5.0, 10.0, 20.0})
      for (double xi : {0.002, 0.0225}) {
        DecaySpec p;
        p.natural_frequency_hz = fn;
        p.damping_ratio = xi;
        p.sampling_ratio = q;
        p.noise = 0.01;
        p.drift_m_s = 1e-7 * fn;
        p.seed = seed++;
        const auto r = identify(p);
        SCOPED_TRACE(describe(p));
        ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
        EXPECT_GE(r.snr_db, 39.0);
        EXPECT_LT(std::abs(r.natural_frequency_hz / fn - 1), 5e-4);
        EXPECT_LT(std::abs(r.damping_ratio / xi - 1), 0.02);
      }
}

TEST(Identify, HeavyDampingPrecisionWhereTheDataAllowIt) {
  unsigned seed = 101;
  for (double fn : {20.0, 2000.0})
    for (double q : {5.0, 20.0})
      for (double xi : {0.05, 0.1, 0.2}) {
        DecaySpec p;
        p.natural_frequency_hz = fn;
        p.damping_ratio = xi;
        p.sampling_ratio = q;
        p.seed = seed++;
        SCOPED_TRACE(describe(p));
        p.noise = 10e-3;  // 40 dB: the reported uncertainty is what limits
        const auto r40 = identify(p);
        ASSERT_TRUE(r40.has_estimate()) << r40.message;
        EXPECT_LT(std::abs(r40.natural_frequency_hz - fn), 4 * r40.natural_frequency_uncertainty_hz);
        EXPECT_LT(std::abs(r40.damping_ratio - xi), 4 * r40.damping_ratio_uncertainty);
        p.noise = 0.3e-3;  // 70 dB
        const auto r = identify(p);
        ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
        EXPECT_LT(std::abs(r.natural_frequency_hz / fn - 1), 5e-4);
        EXPECT_LT(std::abs(r.damping_ratio / xi - 1), 0.02);
      }
  // At 40 dB, xi = 0.2 sampled at 5x: the fit's own standard uncertainty of f_n is several times the
  // 0.05 % target, so no estimator could meet it on such data.
  DecaySpec p;
  p.damping_ratio = 0.2;
  p.sampling_ratio = 5;
  p.noise = 0.01;
  const auto r = identify(p);
  EXPECT_GT(r.natural_frequency_uncertainty_hz / r.natural_frequency_hz, 2 * 5e-4);
}

// Is the 0.05 % / 2 % target at 40 dB out of reach for heavy damping because of the data or because
// of our estimator? The Cramér-Rao bound (decay_crb above, independent of src/identify.cpp) of the
// recordings the tests above use (make_decay's defaults: the decay down to 60 dB below B but at most
// 300 cycles, then a 20-cycle tail; release 0.37 of a step after a sample; all samples after the
// release), with noise sigma = B / 100 (SNR 40 dB). It bounds every unbiased estimator from these
// samples; it scales as sigma, so the SNR at which k sqrt(CRB) equals the target is
// 40 dB + 20 log10(k max(sqrt(CRB_f)/0.05 %, sqrt(CRB_xi)/2 %)): k = 1, and k = 2 (an efficient
// estimator then meets the target in 95 % of the trials). The rows are the table in
// docs/identify.md ("Accuracy").
// The cases: damping ratio and samples per cycle (fs/f_n).
struct CrbRow {
  double damping_ratio, sampling_ratio;
};
constexpr CrbRow kCrbAt40dB[] = {
    {0.002, 5}, {0.002, 20},
    {0.02, 5}, {0.02, 20},
    {0.0225, 5}, {0.0225, 20},
    {0.05, 5}, {0.05, 20},
    {0.1, 5}, {0.1, 20},
    {0.2, 5}, {0.2, 20},
};

TEST(Identify, CramerRaoBoundSaysWhereTheTargetIsReachable) {
  const double target_f = 5e-4, target_xi = 0.02;
  std::printf("Cramer-Rao bound at 40 dB   xi   fs/f_n  sd(f_n)/f_n  sd(xi)/xi  samples  SNR for 1 sd | 2 sd = target\n");
  for (const CrbRow& row : kCrbAt40dB) {
    DecaySpec p;
    p.damping_ratio = row.damping_ratio;
    p.sampling_ratio = row.sampling_ratio;
    SCOPED_TRACE(describe(p));
    const DecayCrb c = decay_crb(p, 0.01 * make_decay(p).amplitude_m);
    EXPECT_LT(c.jacobian_check, 1e-6) << "analytic Jacobian vs central differences";
    const double excess = std::max(c.natural_frequency_rel / target_f, c.damping_ratio_rel / target_xi);
    const double snr1 = 40 + 20 * std::log10(excess), snr2 = snr1 + 20 * std::log10(2.0);
    std::printf("%28s %6.4g %5.0f %11.4f %% %9.4f %% %8zu %9.1f dB | %.1f dB\n", "", row.damping_ratio,
                row.sampling_ratio, 100 * c.natural_frequency_rel, 100 * c.damping_ratio_rel, c.samples, snr1, snr2);
    // The library against the bound: the standard uncertainties identify_free_decay reports for a
    // record at this noise level (40 dB) are the bound's (least squares with Gaussian noise is
    // efficient; s^2 (J^T J)^-1 estimates the Cramer-Rao covariance).
    {
      DecaySpec noisy = p;
      noisy.noise = 0.01;
      const auto r = identify(noisy);
      ASSERT_TRUE(r.has_estimate()) << r.message;
      std::printf("%28s library u(f_n)/f_n %.4f %%, u(xi)/xi %.4f %%: %.3f and %.3f of the bound\n", "",
                  100 * r.natural_frequency_uncertainty_hz / r.natural_frequency_hz,
                  100 * r.damping_ratio_uncertainty / r.damping_ratio,
                  r.natural_frequency_uncertainty_hz / r.natural_frequency_hz / c.natural_frequency_rel,
                  r.damping_ratio_uncertainty / r.damping_ratio / c.damping_ratio_rel);
      EXPECT_NEAR(r.natural_frequency_uncertainty_hz / r.natural_frequency_hz / c.natural_frequency_rel, 1, 0.12);
      EXPECT_NEAR(r.damping_ratio_uncertainty / r.damping_ratio / c.damping_ratio_rel, 1, 0.12);
    }
    // The same samples per cycle, the same bound relative to f_n and xi: it holds over 20 Hz - 2 kHz.
    for (double fn : {20.0, 2000.0}) {
      DecaySpec o = p;
      o.natural_frequency_hz = fn;
      const DecayCrb co = decay_crb(o, 0.01 * make_decay(o).amplitude_m);
      EXPECT_NEAR(co.natural_frequency_rel / c.natural_frequency_rel, 1, 1e-6);
      EXPECT_NEAR(co.damping_ratio_rel / c.damping_ratio_rel, 1, 1e-6);
    }
    if (row.damping_ratio <= 0.0225) {
      // Light damping (PrecisionAcrossTheRangeAt40dB asserts the target): 2 sd within it.
      EXPECT_LT(2 * c.natural_frequency_rel, target_f);
      EXPECT_LT(2 * c.damping_ratio_rel, target_xi);
    } else if (row.damping_ratio >= 0.1) {
      // The bound itself exceeds 0.05 %: every unbiased estimator misses the target in more than
      // 32 % of the trials at 40 dB.
      EXPECT_GT(c.natural_frequency_rel, target_f);
    } else {
      // xi = 0.05 is at the limit: the bound lies between half the target (20x: 95 % of trials
      // within it) and the target (5x: 68 %).
      EXPECT_GT(c.natural_frequency_rel, 0.45 * target_f);
      EXPECT_LT(c.natural_frequency_rel, 1.1 * target_f);
    }
    // HeavyDampingPrecisionWhereTheDataAllowIt checks the heavy cases to the target at 70 dB: 3 sd
    // are within it there.
    EXPECT_LT(3 * c.natural_frequency_rel * std::pow(10.0, -30.0 / 20), target_f);
    EXPECT_LT(3 * c.damping_ratio_rel * std::pow(10.0, -30.0 / 20), target_xi);
  }
}

// The propagation of the fit's covariance from (sigma, w_d) to (f_n, xi) (src/identify/classify.cpp,
// decay_statistics) against the Cramér-Rao covariance taken directly in (f_n, xi) (decay_crb, which
// never passes through sigma and w_d). The fit reports s^2 (J^T J)^-1 at its estimate, the bound is
// sigma^2 (J^T J)^-1 at the truth: on the same samples (release and end given, so the fit's window is
// the bound's) and at 100 dB, where the estimate is the truth to ~1e-5, the two differ by the factor
// s^2/sigma^2 only, which cancels in the ratio R = (u(xi)/xi) / (u(f_n)/f_n). So the library's R must be
// the bound's R to 2e-4 (it is within 2e-5).
// R depends on the sign of dxi/dw_d: with w_n^2 = sigma^2 + w_d^2 and xi = sigma/w_n,
//   dxi = (w_d^2 dsigma - sigma w_d dw_d) / w_n^3,
//   u(xi)^2 = (w_d^4 C_ss - 2 sigma w_d^3 C_sw + sigma^2 w_d^2 C_ww) / w_n^6,
// and a flipped sign changes only the cross term. The test maps the bound's covariance to
// (sigma, w_d) (M = d(sigma, w_d)/d(w_n, xi) = [[xi, w_n], [sqrt(1 - xi^2), -w_n xi/sqrt(1 - xi^2)]]),
// computes R with the flipped sign, and asserts in each case that it misses the bound's R by at
// least 5 times the tolerance the library must meet: the cases are chosen where sigma and w_d
// correlate (heavy damping, few cycles), so each one kills that mutant with margin.
TEST(IdentifyUncertainty, PropagationToDampingRatioMatchesTheBoundsCovariance) {
  constexpr double tol = 2e-4;  // |R_library / R_bound - 1|
  int cases = 0;
  for (double xi : {0.1, 0.2, 0.25})
    for (double q : {5.0, 20.0})
      for (double cycles : {6.0, 12.0}) {
        DecaySpec p;
        p.damping_ratio = xi;
        p.sampling_ratio = q;
        p.decay_cycles = cycles;
        p.tail_cycles = 0;
        p.noise = 1e-5;  // 100 dB
        p.seed = static_cast<unsigned>(500 + cases);
        SCOPED_TRACE(describe(p) + fmt::format(", {} cycles", cycles));
        const auto rec = make_decay(p);
        const DecayCrb c = decay_crb(p, p.noise * rec.amplitude_m);
        IdentifyOptions opt;
        opt.release_time_s = rec.release_time_s;
        opt.end_time_s = rec.t.back() + 0.5 * rec.time_step_s;
        opt.min_cycles = 1;
        const auto r = identify(p, opt);
        ASSERT_TRUE(r.has_estimate()) << r.message;
        const double R_lib = (r.damping_ratio_uncertainty / r.damping_ratio) /
                             (r.natural_frequency_uncertainty_hz / r.natural_frequency_hz);
        const double R_crb = c.damping_ratio_rel / c.natural_frequency_rel;
        // The bound's covariance in (sigma, w_d), and u(xi) back from it with either sign.
        const double wn = 2 * std::numbers::pi * p.natural_frequency_hz, sq = std::sqrt(1 - xi * xi);
        const double sg = xi * wn, wd = wn * sq;
        Eigen::Matrix2d Cwx;  // absolute covariance of (w_n, xi)
        const double uw = c.natural_frequency_rel * wn, ux = c.damping_ratio_rel * xi;
        Cwx << uw * uw, c.correlation * uw * ux, c.correlation * uw * ux, ux * ux;
        Eigen::Matrix2d M;
        M << xi, wn, sq, -wn * xi / sq;
        const Eigen::Matrix2d Cso = M * Cwx * M.transpose();
        auto u_xi = [&](double sign) {
          const Eigen::RowVector2d g(wd * wd / (wn * wn * wn), sign * sg * wd / (wn * wn * wn));
          return std::sqrt((g * Cso * g.transpose())(0, 0));
        };
        EXPECT_NEAR(u_xi(-1) / ux, 1, 1e-9) << "the test's own map to (sigma, w_d) and back";
        const double R_flipped = (u_xi(+1) / xi) / c.natural_frequency_rel;
        std::printf("  xi %.3g fs/f_n %2.0f cycles %4.1f: correlation(f_n, xi) %+.3f, R library/bound %.6f, flipped sign %.4f\n",
                    xi, q, cycles, c.correlation, R_lib / R_crb, R_flipped / R_crb);
        EXPECT_NEAR(R_lib / R_crb, 1, tol);
        EXPECT_GT(std::abs(R_flipped / R_crb - 1), 5 * tol) << "this case cannot tell the sign of dxi/dw_d";
        ++cases;
      }
  EXPECT_EQ(cases, 12);
}

// Our estimator against that bound, at 40 dB over the grid xi = 0.002 - 0.2, 5x and 20x, N = 40
// seeded trials per case (f_n 20, 144, 2000 Hz in turn: the relative bound does not depend on f_n).
// For an unbiased efficient estimator with Gaussian errors e_k (in units of sqrt(CRB)):
//  * Q = sum e_k^2 ~ chi^2_N, so sqrt(Q/N) (the RMS error about the truth, bias included) lies within
//    sqrt(chi^2_N(p)/N) for p = 5e-5 and 1 - 5e-5 (two-sided 1e-4, so < 0.5 % that one of the 20
//    fails by chance; Wilson-Hilferty: [0.59, 1.45] for N = 40), and the mean error within
//    +-3.89/sqrt(N). Over all 400 trials pooled the same test is sharp: [0.865, 1.14].
//  * no |e_k| > 5 (gross failure: probability 6e-7 per estimate, 5e-4 over the 800).
//  * the reported u = s sqrt((J^T J)^{-1}) at the estimate, s^2 = SSR/(m - 6) ~ sigma^2 chi^2_{m-6}/(m-6)
//    with m >= 64 samples in the fit: per trial u/sqrt(CRB) lies in [0.6, 1.5] (P(s/sigma < 0.6)
//    = 2e-6, P(> 1.5) = 2e-7 at m = 64; J at the estimate differs from J at the truth by a few %),
//    and its mean over the N trials within [0.9, 1.1] (the mean of s/sigma has sd 1.5 % at m = 64).
// Over 600 trials per case the RMS error was 0.93-1.07 sqrt(CRB) (0.99 for f_n, 0.98 for xi over all
// 6000), the mean u 0.99-1.03 sqrt(CRB): the estimator is efficient, so where the bound exceeds the
// target at 40 dB (xi >= 0.1; xi = 0.05 at the limit) no estimator could meet it. (Before the raw
// spectrogram maximum was analysed as a second start, 2 of 40 trials at xi = 0.2, 5x failed grossly:
// a release found 2 cycles late, an "overdamped" fit of the contact segment; this test failed.)
TEST(Identify, EstimatorReachesTheCramerRaoBound) {
  const int N = 40;
  const double z = 3.8906;  // standard normal quantile 1 - 5e-5
  // chi^2_k quantile (Wilson-Hilferty), z the standard normal quantile.
  auto chi2 = [](double k, double zq) { return k * std::pow(1 - 2 / (9 * k) + zq * std::sqrt(2 / (9 * k)), 3); };
  auto rms_lo = [&](double k) { return std::sqrt(chi2(k, -z) / k); };
  auto rms_hi = [&](double k) { return std::sqrt(chi2(k, z) / k); };
  double Qf_all = 0, Qx_all = 0;
  int n_all = 0;
  unsigned seed = 7000;
  std::printf("our estimate / sqrt(CRB), %d trials:  xi  fs/f_n  RMS error f_n, xi   mean error f_n, xi   mean u f_n, xi\n", N);
  for (double xi : {0.002, 0.02, 0.05, 0.1, 0.2})
    for (double q : {5.0, 20.0}) {
      DecaySpec p;
      p.damping_ratio = xi;
      p.sampling_ratio = q;
      p.noise = 0.01;
      const DecayCrb c = decay_crb(p, 0.01 * make_decay(p).amplitude_m);
      double Qf = 0, Qx = 0, mf = 0, mx = 0, uf = 0, ux = 0;
      for (int k = 0; k < N; ++k) {
        const double fn = std::array{20.0, 144.0, 2000.0}[static_cast<std::size_t>(k % 3)];
        p.natural_frequency_hz = fn;
        p.drift_m_s = 1e-7 * fn;
        p.seed = seed++;
        const auto r = identify(p);
        SCOPED_TRACE(describe(p));
        ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
        const double ef = (r.natural_frequency_hz / fn - 1) / c.natural_frequency_rel;
        const double ex = (r.damping_ratio / xi - 1) / c.damping_ratio_rel;
        EXPECT_LT(std::abs(ef), 5);
        EXPECT_LT(std::abs(ex), 5);
        const double rf = r.natural_frequency_uncertainty_hz / fn / c.natural_frequency_rel;
        const double rx = r.damping_ratio_uncertainty / xi / c.damping_ratio_rel;
        EXPECT_GT(rf, 0.6);
        EXPECT_LT(rf, 1.5);
        EXPECT_GT(rx, 0.6);
        EXPECT_LT(rx, 1.5);
        Qf += ef * ef;
        Qx += ex * ex;
        mf += ef / N;
        mx += ex / N;
        uf += rf / N;
        ux += rx / N;
      }
      std::printf("%37s %5.3g %5.0f %10.3f %5.3f %12.3f %6.3f %12.3f %6.3f\n", "", xi, q, std::sqrt(Qf / N),
                  std::sqrt(Qx / N), mf, mx, uf, ux);
      SCOPED_TRACE(describe(p));
      EXPECT_GT(std::sqrt(Qf / N), rms_lo(N));
      EXPECT_LT(std::sqrt(Qf / N), rms_hi(N));
      EXPECT_GT(std::sqrt(Qx / N), rms_lo(N));
      EXPECT_LT(std::sqrt(Qx / N), rms_hi(N));
      EXPECT_LT(std::abs(mf), z / std::sqrt(N));
      EXPECT_LT(std::abs(mx), z / std::sqrt(N));
      EXPECT_GT(uf, 0.9);
      EXPECT_LT(uf, 1.1);
      EXPECT_GT(ux, 0.9);
      EXPECT_LT(ux, 1.1);
      Qf_all += Qf;
      Qx_all += Qx;
      n_all += N;
    }
  std::printf("pooled over %d trials: RMS error f_n %.3f, xi %.3f sqrt(CRB) (bounds %.3f - %.3f)\n", n_all,
              std::sqrt(Qf_all / n_all), std::sqrt(Qx_all / n_all), rms_lo(n_all), rms_hi(n_all));
  EXPECT_GT(std::sqrt(Qf_all / n_all), rms_lo(n_all));
  EXPECT_LT(std::sqrt(Qf_all / n_all), rms_hi(n_all));
  EXPECT_GT(std::sqrt(Qx_all / n_all), rms_lo(n_all));
  EXPECT_LT(std::sqrt(Qx_all / n_all), rms_hi(n_all));
}

TEST(Identify, NoiseFreeDecayToMachinePrecision) {
  for (double xi : {0.002, 0.05, 0.2}) {
    DecaySpec p;
    p.natural_frequency_hz = 733;
    p.damping_ratio = xi;
    p.sampling_ratio = 7;
    p.noise = 0;
    const auto r = identify(p);
    SCOPED_TRACE(describe(p));
    ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
    EXPECT_NEAR(r.natural_frequency_hz, 733, 733 * 1e-10);
    EXPECT_NEAR(r.damping_ratio, xi, xi * 1e-9);
    EXPECT_NEAR(r.offset_m + r.drift_m_s * (0 - r.start_time_s), p.offset_m, 1e-12);
    EXPECT_NEAR(r.drift_m_s, p.drift_m_s, 1e-12);
    // The release between samples is found to a fraction of a step.
    const auto rec = make_decay(p);
    EXPECT_NEAR(r.segment.release_time_s, rec.release_time_s, 0.05 * rec.time_step_s);
    EXPECT_TRUE(r.segment.release_in_record);
  }
}

// The reported standard uncertainties are honest: over 200 seeded trials spanning the whole range
// (f_n 20 Hz - 2 kHz, xi 0.002 - 0.2, f_s 5-20x f_n, noise 0-5 % of B, random offset, drift, contact
// length and sign of the deflection), |error| <= 2u (k = 2, 95 % nominal) in at least 90 % of the
// trials for both f_n and xi, and |error| <= u in 55-82 % (68 % nominal: neither inflated nor
// optimistic).
TEST(Identify, UncertaintiesCoverTheTruth) {
  std::mt19937_64 g(20240611);
  std::uniform_real_distribution<double> U(0, 1);
  const int trials = 200;
  int k1f = 0, k2f = 0, k1x = 0, k2x = 0, estimates = 0;
  for (int k = 0; k < trials; ++k) {
    DecaySpec p;
    p.natural_frequency_hz = 20 * std::pow(100.0, U(g));
    p.damping_ratio = 0.002 * std::pow(100.0, U(g));
    p.sampling_ratio = 5 + 15 * U(g);
    p.noise = 0.05 * U(g);
    p.offset_m = (U(g) - 0.5) * 100e-6;
    p.drift_m_s = (U(g) - 0.5) * 2e-7 * p.natural_frequency_hz;
    p.deflection_m = (10 + 30 * U(g)) * 1e-6 * (U(g) < 0.5 ? -1 : 1);
    p.contact_cycles = 3 + 17 * U(g);
    p.release_offset_samples = U(g);
    p.seed = 1000 + static_cast<unsigned>(k);
    const auto r = identify(p);
    SCOPED_TRACE(describe(p));
    ASSERT_TRUE(r.has_estimate()) << r.message;
    ++estimates;
    const double ef = std::abs(r.natural_frequency_hz - p.natural_frequency_hz) / r.natural_frequency_uncertainty_hz;
    const double ex = std::abs(r.damping_ratio - p.damping_ratio) / r.damping_ratio_uncertainty;
    k1f += ef <= 1;
    k2f += ef <= 2;
    k1x += ex <= 1;
    k2x += ex <= 2;
  }
  EXPECT_EQ(estimates, trials);
  EXPECT_GE(k2f, 0.90 * trials) << "f_n within 2u in " << k2f << " of " << trials;
  EXPECT_GE(k2x, 0.90 * trials) << "xi within 2u in " << k2x << " of " << trials;
  EXPECT_GE(k1f, 0.55 * trials);
  EXPECT_LE(k1f, 0.82 * trials);
  EXPECT_GE(k1x, 0.55 * trials);
  EXPECT_LE(k1x, 0.82 * trials);
}

// Paper Sec. IV-A, Fig. 9: the prototype (f_n = 144 Hz, xi = 0.0225) pressed 30 um into a mirror and
// released; a decay like Fig. 9(a) sampled at 5 kHz with 0.1 um noise is identified back, and the
// identified probe file is a probe file like any other.
TEST(Identify, PaperPrototypeIdentifiedBack) {
  DecaySpec p;
  p.natural_frequency_hz = 144;
  p.damping_ratio = 0.0225;
  p.sampling_ratio = 5000.0 / 144;
  p.deflection_m = 30e-6;
  p.noise = 0.1e-6 / 30e-6;
  p.contact_cycles = 30;
  p.decay_cycles = 60;
  p.tail_cycles = 40;
  const auto r = identify(p);
  ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 5e-4);
  EXPECT_NEAR(r.damping_ratio, 0.0225, 0.0225 * 0.02);
  EXPECT_NEAR(r.decay_rate_1_s, 0.0225 * 2 * std::numbers::pi * 144, 0.02 * 0.0225 * 2 * std::numbers::pi * 144);
  // The paper's own steps (FFT peak, log-envelope fit) are reported as the starting values.
  EXPECT_NEAR(r.fft_frequency_hz, 144 * std::sqrt(1 - 0.0225 * 0.0225), 1.0);
  EXPECT_NEAR(r.envelope_damping_ratio, 0.0225, 0.0225 * 0.15);

  const Probe probe = identified_probe(r, "prototype");
  const Probe preset = builtin_probe("paper-prototype");
  EXPECT_NEAR(probe.natural_frequency_rad_s, preset.natural_frequency_rad_s, preset.natural_frequency_rad_s * 5e-4);
  EXPECT_NEAR(probe.damping_ratio, preset.damping_ratio, preset.damping_ratio * 0.02);
  const auto dir = scanbound::test::temp_dir("identify");
  const std::string path = (dir / "prototype.toml").string();
  save_probe_file(probe, path);
  const Probe back = load_probe_file(path);
  EXPECT_NEAR(back.natural_frequency_rad_s, probe.natural_frequency_rad_s, 1e-9 * probe.natural_frequency_rad_s);
  EXPECT_NEAR(back.damping_ratio, probe.damping_ratio, 1e-12);
  ASSERT_TRUE(back.uncertainty.has_value());
  EXPECT_NEAR(back.uncertainty->natural_frequency_hz, r.natural_frequency_uncertainty_hz, 1e-9);
  EXPECT_NEAR(back.uncertainty->damping_ratio, r.damping_ratio_uncertainty, 1e-12);
  std::filesystem::remove_all(dir);
}

TEST(Identify, ClippedStartIsLeftOut) {
  DecaySpec p;
  p.deflection_m = 30e-6;
  p.offset_m = 0;
  p.drift_m_s = 0;
  p.noise = 0.002;
  p.clip_m = 22e-6;  // the first peaks exceed the sensor's range
  const auto r = identify(p);
  ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
  EXPECT_GT(r.segment.clipped_samples, 0u);
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 5e-4);
  EXPECT_NEAR(r.damping_ratio, 0.0225, 0.0225 * 0.02);
}

TEST(Identify, DecayAlreadyUnderWayAtTheStart) {
  DecaySpec p;
  p.contact_cycles = 0;
  p.release_offset_samples = -3.6;  // released 3.6 samples before the record starts
  const auto r = identify(p);
  ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
  EXPECT_FALSE(r.segment.release_in_record);
  EXPECT_EQ(r.segment.start_index, 0u);
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 5e-4);
  EXPECT_NEAR(r.damping_ratio, 0.0225, 0.0225 * 0.02);
}

TEST(Identify, GivenReleaseAndEnd) {
  DecaySpec p;
  const auto rec = make_decay(p);
  IdentifyOptions opt;
  opt.release_time_s = rec.release_time_s + 0.002;
  opt.end_time_s = rec.release_time_s + 0.2;
  const auto r = identify_free_decay(make_uniform_signal(rec.t, rec.z), opt);
  ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
  EXPECT_GE(r.segment.start_time_s, *opt.release_time_s);
  EXPECT_LE(r.segment.end_time_s, *opt.end_time_s + 1e-12);
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 1e-3);
}

// Outcomes that are not errors: a status, a message that says what to do, no probe.
TEST(Identify, TooFewCycles) {
  DecaySpec p;
  p.decay_cycles = 3;
  p.tail_cycles = 0;
  const auto r = identify(p);
  EXPECT_EQ(r.status, IdentifyStatus::too_few_cycles) << r.message;
  EXPECT_LT(r.cycles_used, 5);
  EXPECT_NE(r.message.find("record longer"), std::string::npos) << r.message;
  EXPECT_THROW(identified_probe(r), InputError);
}

TEST(Identify, LowSnr) {
  DecaySpec p;
  p.noise = 0.2;  // 14 dB
  const auto r = identify(p);
  EXPECT_EQ(r.status, IdentifyStatus::low_snr) << r.message;
  EXPECT_LT(r.snr_db, 20);
  EXPECT_NE(r.message.find("average several releases"), std::string::npos) << r.message;
  EXPECT_THROW(identified_probe(r), InputError);
}

TEST(Identify, NoOscillationInNoise) {
  std::mt19937_64 g(5);
  std::normal_distribution<double> nd(0, 1e-6);
  std::vector<double> t(4000), z(4000);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = 1e-3 * static_cast<double>(i);
    z[i] = 3e-6 + nd(g);
  }
  const auto r = identify_free_decay(make_uniform_signal(t, z));
  EXPECT_EQ(r.status, IdentifyStatus::no_oscillation) << r.message;
  EXPECT_FALSE(r.has_estimate());
  EXPECT_NE(r.message.find("release"), std::string::npos);
  EXPECT_THROW(identified_probe(r), InputError);
}

// A sustained oscillation (a driven probe, not a free decay) has xi within its uncertainty of 0:
// no probe model (xi > 0 is required), status no_decay with the estimates and what to check. The
// record starts at t = 0, and the fit is reported from 0 s (not from the least-squares rounding).
TEST(Identify, SustainedOscillationIsNoDecay) {
  std::mt19937_64 g(7);
  std::normal_distribution<double> nd(0, 1e-9);
  std::vector<double> t(5000), z(5000);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = static_cast<double>(i) / 5000;
    z[i] = 1e-6 * std::sin(2 * std::numbers::pi * 100 * t[i]) + nd(g);
  }
  const auto r = identify_free_decay(make_uniform_signal(t, z));
  EXPECT_EQ(r.status, IdentifyStatus::no_decay) << r.message;
  ASSERT_TRUE(r.has_estimate());
  EXPECT_NEAR(r.natural_frequency_hz, 100, 1e-3);
  EXPECT_LE(r.damping_ratio, 2 * r.damping_ratio_uncertainty);
  EXPECT_NE(r.message.find("does not decay"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("released, not driven"), std::string::npos) << r.message;
  EXPECT_THROW(identified_probe(r), InputError);
  EXPECT_EQ(r.segment.start_time_s, 0.0);
  EXPECT_NE(r.segment.description.find("fitted from 0 s to"), std::string::npos) << r.segment.description;
  // the same oscillation decaying by half over the record is a free decay
  const double sigma = std::log(2.0);
  for (std::size_t i = 0; i < t.size(); ++i) z[i] = 1e-6 * std::exp(-sigma * t[i]) * std::sin(2 * std::numbers::pi * 100 * t[i]) + nd(g);
  const auto d = identify_free_decay(make_uniform_signal(t, z));
  EXPECT_EQ(d.status, IdentifyStatus::ok) << d.message;
  EXPECT_NEAR(d.damping_ratio, sigma / (2 * std::numbers::pi * 100), 1e-3 * sigma / (2 * std::numbers::pi * 100));
}

TEST(Identify, OverdampedDecay) {
  for (double xi : {0.5, 2.0}) {
    DecaySpec p;
    p.damping_ratio = xi;
    p.noise = 0.002;
    p.decay_cycles = 8;
    const auto r = identify(p);
    SCOPED_TRACE(describe(p));
    EXPECT_EQ(r.status, IdentifyStatus::overdamped) << r.message;
    EXPECT_NE(r.message.find("frequency response"), std::string::npos) << r.message;
    EXPECT_THROW(identified_probe(r), InputError);
  }
}

TEST(Identify, BadInputIsAnError) {
  DecaySpec p;
  auto rec = make_decay(p);
  // Fewer than 64 samples.
  std::vector<double> t(rec.t.begin(), rec.t.begin() + 40), z(rec.z.begin(), rec.z.begin() + 40);
  EXPECT_THROW(make_uniform_signal(t, z), InputError);
  // NaN.
  auto zn = rec.z;
  zn[100] = NAN;
  EXPECT_THROW(make_uniform_signal(rec.t, zn), InputError);
  // Flat.
  std::vector<double> flat(rec.z.size(), 1e-6);
  EXPECT_THROW(make_uniform_signal(rec.t, flat), InputError);
  // Repeated and decreasing time stamps.
  auto tr = rec.t;
  tr[50] = tr[49];
  EXPECT_THROW(make_uniform_signal(tr, rec.z), InputError);
  auto td = rec.t;
  std::swap(td[50], td[51]);
  EXPECT_THROW(make_uniform_signal(td, rec.z), InputError);
  // Jitter beyond 1 % of a step: an error, or resampled when asked.
  auto tj = rec.t;
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> U(-0.05, 0.05);
  for (auto& v : tj) v += U(g) * rec.time_step_s;
  try {
    (void)make_uniform_signal(tj, rec.z);
    FAIL() << "jitter accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("SignalOptions.resample"), std::string::npos) << e.what();
  }
  SignalOptions so;
  so.resample = true;
  const auto s = make_uniform_signal(tj, rec.z, so);
  EXPECT_TRUE(s.resampled);
  const auto r = identify_free_decay(s);
  ASSERT_TRUE(r.has_estimate()) << r.message;
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 2e-3);
  // Jitter within 1 % is accepted as uniform.
  auto ts = rec.t;
  for (auto& v : ts) v += 0.1 * U(g) * rec.time_step_s;
  EXPECT_NO_THROW(make_uniform_signal(ts, rec.z));
}

// Issue 15 item 2: a saturated record is not "ok"; an absurd sample is named, not fitted.
TEST(Identify, DecayClippedThroughoutIsSaturated) {
  DecaySpec p;
  p.offset_m = 0;
  p.drift_m_s = 0;
  p.noise = 2e-4;
  p.clip_m = 0.002 * p.deflection_m;  // the sensor's range: 60 um of travel clipped to +-60 nm
  const auto r = identify(p);
  EXPECT_EQ(r.status, IdentifyStatus::saturated) << r.message;
  EXPECT_NE(r.message.find("saturated"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("extreme values"), std::string::npos) << r.message;
  EXPECT_FALSE(r.has_estimate());
  EXPECT_GT(r.segment.clipped_samples, 0u);
}

TEST(Identify, ClippedSquareWaveIsSaturated) {
  // +-25 um switching at 144 Hz, 10 kHz sampling: only the two clipped levels.
  std::vector<double> t, z;
  for (int i = 0; i < 10000; ++i) {
    t.push_back(i * 1e-4);
    z.push_back(std::sin(2 * std::numbers::pi * 144 * i * 1e-4) >= 0 ? 25e-6 : -25e-6);
  }
  const auto r = identify_free_decay(make_uniform_signal(t, z));
  EXPECT_EQ(r.status, IdentifyStatus::saturated) << r.message;
}

TEST(Identify, AnAbsurdSampleIsNamedAndLeftOut) {
  DecaySpec p;
  p.natural_frequency_hz = 850;
  p.damping_ratio = 0.01;
  p.noise = 0.002;
  auto rec = make_decay(p);
  const std::size_t k = rec.z.size() / 3;
  rec.z[k] = -1e300 * 1e-6;  // -1e300 um
  const auto r = identify_free_decay(make_uniform_signal(rec.t, rec.z));
  ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
  EXPECT_NEAR(r.natural_frequency_hz, 850, 850 * 5e-4);
  EXPECT_NEAR(r.damping_ratio, 0.01, 0.01 * 0.02);
  EXPECT_EQ(r.segment.outlier_samples, 1u);
  EXPECT_NE(r.segment.description.find(fmt::format("sample {}", k + 1)), std::string::npos) << r.segment.description;
}

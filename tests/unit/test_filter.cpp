// ISO 16610-21 Gaussian profile filter against its closed-form transmission (derived here from the
// standard, not from the code's constants), its definition summed directly, and, on non-uniform
// spacing, a direct quadrature made by a committed script (tests/reference/gaussian_nonuniform.py).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "scanbound/error.hpp"
#include "scanbound/filter.hpp"
#include "support.hpp"

using namespace scanbound;

namespace {
constexpr double pi = std::numbers::pi;
// ISO 16610-21: the weighting function s(x) = 1/(alpha lc) exp(-pi (x/(alpha lc))^2) passes 50 % of a
// sine of wavelength lc: its transform exp(-pi (alpha lc/lambda)^2) = 1/2 at lambda = lc gives
// alpha = sqrt(ln 2/pi).
const double iso_alpha = std::sqrt(std::log(2.0) / pi);
double iso_transmission(double lambda, double lc) { return std::exp(-pi * std::pow(iso_alpha * lc / lambda, 2)); }

// Amplitude of the filtered sine in the middle third of the profile, fitted by least squares to
// a sin + b cos at the known wavelength.
double filtered_amplitude(double wavelength, double cutoff, double dx, bool jitter = false) {
  const double L = std::max(20 * cutoff, 20 * wavelength);
  std::vector<double> x, z;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (double xv = 0; xv <= L; xv += dx) x.push_back(xv + (jitter && xv > 0 && xv + dx <= L ? u(rng) * dx : 0));
  for (double xv : x) z.push_back(1e-6 * std::sin(2 * pi * xv / wavelength));
  GaussianFilterOptions o;
  o.cutoff_m = cutoff;
  const auto w = gaussian_filter(x, z, o);
  double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] < L / 3 || x[i] > 2 * L / 3) continue;
    const double s = std::sin(2 * pi * x[i] / wavelength), c = std::cos(2 * pi * x[i] / wavelength);
    ss += s * s; sc += s * c; cc += c * c; ys += w[i] * s; yc += w[i] * c;
  }
  const double det = ss * cc - sc * sc;
  const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
  return std::hypot(a, b) / 1e-6;
}
}  // namespace

TEST(GaussianFilter, AlphaAndFiftyPercentAtCutoff) {
  EXPECT_NEAR(iso_alpha, 0.4697, 1e-4);  // the standard's printed value
  EXPECT_NEAR(gaussian_filter_alpha(), iso_alpha, 1e-15);
  EXPECT_NEAR(gaussian_transmission(0.8e-3, 0.8e-3), 0.5, 1e-12);
  for (double ratio : {0.3, 0.5, 1.0, 2.0, 8.0})
    EXPECT_NEAR(gaussian_transmission(ratio * 0.25e-3, 0.25e-3), iso_transmission(ratio * 0.25e-3, 0.25e-3), 1e-15) << ratio;
}

// The ISO transmission a = exp(-pi (alpha lc / lambda)^2) for wavelengths around the cutoff, on the
// direct path (short kernel), the FFT path (long kernel) and non-uniform spacing.
TEST(GaussianFilter, TransmissionMatchesIsoClosedForm) {
  const double lc = 0.25e-3;
  for (double ratio : {0.5, 0.8, 1.0, 1.5, 3.0, 8.0}) {
    const double lambda = ratio * lc;
    const double expect = iso_transmission(lambda, lc);
    EXPECT_NEAR(filtered_amplitude(lambda, lc, lc / 40), expect, 2e-4) << "direct, ratio " << ratio;
    EXPECT_NEAR(filtered_amplitude(lambda, lc, lc / 400), expect, 2e-4) << "FFT, ratio " << ratio;
    EXPECT_NEAR(filtered_amplitude(lambda, lc, lc / 100, true), expect, 3e-3) << "non-uniform, ratio " << ratio;
  }
}

TEST(GaussianFilter, ConstantAndLineKeptLineInTheInterior) {
  std::vector<double> x, zc, zl;
  for (int i = 0; i <= 5000; ++i) {
    x.push_back(i * 1e-6);
    zc.push_back(3e-6);
    zl.push_back(2e-6 + 1e-3 * x.back());
  }
  GaussianFilterOptions o;
  o.cutoff_m = 0.8e-3;
  const auto wc = gaussian_filter(x, zc, o);
  for (double v : wc) EXPECT_NEAR(v, 3e-6, 1e-18);  // renormalised to the ends
  const auto wl = gaussian_filter(x, zl, o);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i] >= o.cutoff_m && x[i] <= x.back() - o.cutoff_m) {
      EXPECT_NEAR(wl[i], zl[i], 1e-15);
    }
}

TEST(GaussianFilter, NoiseIsRemoved) {
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0, 0.1e-6);
  std::vector<double> x, z;
  for (int i = 0; i <= 20000; ++i) {
    x.push_back(i * 0.5e-6);
    z.push_back(nd(rng));
  }
  GaussianFilterOptions o;
  o.cutoff_m = 0.25e-3;
  const auto w = gaussian_filter(x, z, o);
  double ss = 0;
  for (std::size_t i = 1000; i + 1000 < w.size(); ++i) ss += w[i] * w[i];
  // White noise of sigma through a Gaussian of width sigma_g = alpha lc/sqrt(2 pi): rms sigma sqrt(dx/(2 sqrt(pi) sigma_g)).
  const double sg = iso_alpha * o.cutoff_m / std::sqrt(2 * pi);
  const double expect = 0.1e-6 * std::sqrt(0.5e-6 / (2 * std::sqrt(pi) * sg));
  EXPECT_NEAR(std::sqrt(ss / static_cast<double>(w.size() - 2000)), expect, 0.25 * expect);
}

// The long-kernel path (overlap-save FFT blocks) against the filter's definition summed directly in
// the test: w_i = sum_j s_j z_{i+j} / sum_j s_j over the in-range offsets |j dx| <= lambda_c,
// s_j = exp(-pi (j dx / (alpha lambda_c))^2). 2e5 samples and 2001 taps span many blocks, with the
// end corrections at both ends.
TEST(GaussianFilter, LongKernelPathEqualsTheDirectSum) {
  const double dx = 0.25e-6, lc = 0.25e-3;
  const std::size_t n = 200'000;
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0, 1e-6);
  std::vector<double> x(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<double>(i) * dx;
    z[i] = 5e-6 * std::sin(2 * pi * x[i] / 1e-3) + nd(rng);
  }
  GaussianFilterOptions o;
  o.cutoff_m = lc;
  const auto w = gaussian_filter(x, z, o);
  const double ac = iso_alpha * lc;
  const long M = static_cast<long>(std::floor(lc / dx));
  ASSERT_GT(M, 48);  // the FFT path
  double worst = 0;
  for (std::size_t i = 0; i < n; i += (i < 3000 || i + 3000 > n) ? 1 : 97) {
    double num = 0, den = 0;
    for (long j = -M; j <= M; ++j) {
      const long k = static_cast<long>(i) + j;
      if (k < 0 || k >= static_cast<long>(n)) continue;
      const double d = static_cast<double>(j) * dx / ac;
      const double sj = std::exp(-pi * d * d);
      num += sj * z[static_cast<std::size_t>(k)];
      den += sj;
    }
    worst = std::max(worst, std::fabs(w[i] - num / den));
  }
  EXPECT_LT(worst, 1e-12 * 5e-6) << "largest difference " << worst << " m";
}

// Non-uniform spacing (1 um, then 8 um, then random 0.5-6 um, then 2 um; two sines and a tilt) against
// the filter's definition integrated over the profile linear between its samples, by the committed
// script tests/reference/gaussian_nonuniform.py (Gauss-Legendre per segment, exact to rounding). The
// filter weights each sample by its trapezoidal share q_j = (x_j+1 - x_j-1)/2; the trapezoid rule's
// error on an interval h is h^3/12 |f''|, f = s z, |s''/s| <= 2 pi/(alpha lc)^2 near the centre, so at
// h = 8 um it is at most (2 pi/12)(h/(alpha lc))^2 = 2.4e-3 of |z| (1.5 um here): 3.6 nm. Without the
// weights q_j the dense side outweighs the sparse one where the spacing changes: 0.3 um off (20 % of the
// amplitude).
TEST(GaussianFilter, NonUniformSpacingMatchesDirectQuadrature) {
  std::ifstream in(scanbound::test::source_path("tests/reference/gaussian_nonuniform.csv"));
  ASSERT_TRUE(in) << "tests/reference/gaussian_nonuniform.csv";
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "x_m,z_m,mean_line_m");
  std::vector<double> x, z, ref;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string a, b, c;
    std::getline(ss, a, ',');
    std::getline(ss, b, ',');
    std::getline(ss, c, ',');
    x.push_back(std::stod(a));
    z.push_back(std::stod(b));
    ref.push_back(std::stod(c));
  }
  ASSERT_GT(x.size(), 2000u);
  GaussianFilterOptions o;
  o.cutoff_m = 0.25e-3;
  const auto w = gaussian_filter(x, z, o);
  ASSERT_EQ(w.size(), x.size());
  double worst = 0, at = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::fabs(w[i] - ref[i]) > worst) {
      worst = std::fabs(w[i] - ref[i]);
      at = x[i];
    }
  EXPECT_LT(worst, 3.6e-9) << "at x = " << at;
  // the spacing changes at 1.5, 3 and 4.5 mm: the reference differs there from the plain weighted mean
  double plain_worst = 0;
  const double ac = iso_alpha * o.cutoff_m;
  for (std::size_t i = 0; i < x.size(); i += 7) {
    double num = 0, den = 0;
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (std::fabs(x[j] - x[i]) > o.cutoff_m) continue;
      const double d = (x[i] - x[j]) / ac, sj = std::exp(-pi * d * d);
      num += sj * z[j];
      den += sj;
    }
    plain_worst = std::max(plain_worst, std::fabs(num / den - ref[i]));
  }
  EXPECT_GT(plain_worst, 30 * 3.6e-9);  // the data tell the weights from no weights (0.3 um)
}

TEST(GaussianFilter, BadInput) {
  std::vector<double> x{0, 1e-3, 2e-3}, z{0, 0, 0};
  GaussianFilterOptions o;
  o.cutoff_m = 3e-3;
  EXPECT_THROW(gaussian_filter(x, z, o), InputError);  // cutoff longer than the profile
  o.cutoff_m = 0;
  EXPECT_THROW(gaussian_filter(x, z, o), InputError);
  o.cutoff_m = 1e-3;
  EXPECT_THROW(gaussian_filter(std::vector<double>{0}, std::vector<double>{0}, o), InputError);
  EXPECT_THROW(gaussian_filter(std::vector<double>{0, 0}, std::vector<double>{0, 1}, o), InputError);
  try {
    o.cutoff_m = 5e-3;
    (void)gaussian_filter(x, z, o);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("longer than the profile"), std::string::npos) << e.what();
  }
}

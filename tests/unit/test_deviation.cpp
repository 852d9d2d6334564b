// Deviation analysis: the three measures against direct complex arithmetic on H(jw); resonance
// velocity; allowable velocity against independent closed forms (quadratics in q = (w/w_n)^2) and
// as the inverse of the curve; seeded property sweeps; the transient maximum, period peaks and the
// acceleration-amplitude curve against Boost.Odeint; the local model against the exact simulation.
#include <gtest/gtest.h>

#include "support.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "reference/odeint_reference.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/analysis.hpp"
#include "scanbound/error.hpp"

using namespace scanbound;
using scanbound::test::odeint_response;
using scanbound::test::OdeintSettings;
using cd = std::complex<double>;

namespace {
constexpr double pi = std::numbers::pi;

// ---- independent reference: H(jw) and the measures by direct complex arithmetic ----
cd H_of(double wn, double xi, double w) {
  const cd s(0, w);
  return wn * wn / (s * s + 2 * xi * wn * s + wn * wn);
}
struct Measures {
  double amplitude, form, form_lag;  // relative to A
};
Measures direct(double xi, double r) {
  const double wn = 1.0;
  const cd H = H_of(wn, xi, r);
  const double tau = 2 * xi / wn;
  return {std::abs(H) - 1, std::abs(H - 1.0), std::abs(H * std::exp(cd(0, r * tau)) - 1.0)};
}
double direct(DeviationMeasure m, double xi, double r) {
  const Measures d = direct(xi, r);
  return m == DeviationMeasure::amplitude ? d.amplitude : m == DeviationMeasure::form ? d.form : d.form_lag;
}

// ---- independent closed forms of the allowable velocity (as r = w/w_n), T = tol/A ----
// amplitude, rising branch |H| = 1 + T:  (1 - q)^2 + 4 xi^2 q = 1/(1 + T)^2
//   q^2 - 2 b q + c = 0 with b = 1 - 2 xi^2, c = 1 - 1/(1 + T)^2;  first root q = c / (b + sqrt(b^2 - c))
// amplitude, falling branch |H| = 1 - T (T < 1): q = b + sqrt(b^2 + 1/(1 - T)^2 - 1)
// form |H - 1| = T: q (q + 4 xi^2) = T^2 ((1 - q)^2 + 4 xi^2 q)
//   (1 - T^2) q^2 + B q - T^2 = 0,  B = 4 xi^2 (1 - T^2) + 2 T^2;  smallest positive root
//   q = 2 T^2 / (B + sqrt(B^2 + 4 (1 - T^2) T^2))      (T < 1: one positive root; T > 1: the smaller
//   of two, which exist when B > 0 and B^2 >= 4 (T^2 - 1) T^2)
// Returns NaN when there is no crossing.
double closed_allowable_r(DeviationMeasure m, double xi, double T) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (m == DeviationMeasure::amplitude) {
    const double b = 1 - 2 * xi * xi, c = 1 - 1 / ((1 + T) * (1 + T));
    if (b > 0 && b * b - c >= 0) return std::sqrt(c / (b + std::sqrt(b * b - c)));
    if (T >= 1) return nan;
    return std::sqrt(b + std::sqrt(b * b + 1 / ((1 - T) * (1 - T)) - 1));
  }
  if (m == DeviationMeasure::form) {
    const double a = 1 - T * T, B = 4 * xi * xi * a + 2 * T * T, disc = B * B + 4 * a * T * T;
    if (disc < 0 || B <= 0) return nan;
    return std::sqrt(2 * T * T / (B + std::sqrt(disc)));
  }
  return nan;
}

using scanbound::test::expect_input_error;

const DeviationMeasure kMeasures[] = {DeviationMeasure::amplitude, DeviationMeasure::form, DeviationMeasure::form_lag};
}  // namespace

// ---- measures ------------------------------------------------------------------------------------

TEST(Measures, MatchDirectComplexArithmeticAtModerateFrequencies) {
  const double A = 40e-6;
  for (double fn : {20.0, 160.0, 4000.0}) {
    for (double xi : {1e-3, 0.02, 0.3, 0.7071, 1.0, 2.0, 5.0}) {
      const Probe p = probe_from_modal(fn, xi);
      const double wn = p.natural_frequency_rad_s;
      for (double r : {0.05, 0.2, 0.5, 0.9, 0.999, 1.0, 1.3, 3.0, 20.0}) {
        SCOPED_TRACE(::testing::Message() << "f_n " << fn << " xi " << xi << " r " << r);
        const Measures d = direct(xi, r);
        const double tolabs = 1e-12 * A * std::max(1.0, std::abs(H_of(1, xi, r)));
        EXPECT_NEAR(steady_deviation(p, DeviationMeasure::amplitude, A, r * wn), A * d.amplitude, tolabs);
        EXPECT_NEAR(steady_deviation(p, DeviationMeasure::form, A, r * wn), A * d.form, tolabs);
        EXPECT_NEAR(steady_deviation(p, DeviationMeasure::form_lag, A, r * wn), A * d.form_lag, tolabs);
        // curve point at v = f l
        const double l = 2e-3, v = r * wn / (2 * pi) * l;
        const CurvePoint c = curve_point(p, A, l, v);
        const cd H = H_of(wn, xi, 2 * pi * v / l);
        EXPECT_DOUBLE_EQ(c.velocity_m_s, v);
        EXPECT_NEAR(c.frequency_hz, v / l, 1e-12 * v / l);
        EXPECT_NEAR(c.amplitude_m, A * std::abs(H), tolabs);
        EXPECT_NEAR(c.amplitude_deviation_m, A * (std::abs(H) - 1), tolabs);
        EXPECT_NEAR(c.form_deviation_m, A * std::abs(H - 1.0), tolabs);
        EXPECT_NEAR(c.form_lag_deviation_m, A * d.form_lag, tolabs);
        EXPECT_NEAR(c.phase_rad, std::arg(H), 1e-12);
      }
    }
  }
}

TEST(Measures, LowFrequencyAsymptotesWithoutCancellation) {
  // Taylor expansions about r = 0 (independent of the engine's formulas):
  //   |H| - 1 = (1 - 2 xi^2) r^2 + O(r^4)
  //   |H - 1| = 2 xi r (1 + r^2/(8 xi^2) + O(r^4/xi^4) + O(r^2))
  //   |H e^{j w tau} - 1| = |1 - 2 xi^2| r^2 (1 + O(r))
  // At r = 1e-6 direct complex arithmetic has lost most digits; the engine must not.
  const double A = 1.0, r = 1e-6;
  for (double xi : {1e-3, 0.02, 0.3, 2.0}) {
    const Probe p = probe_from_modal(100, xi);
    const double w = r * p.natural_frequency_rad_s;
    EXPECT_NEAR(steady_deviation(p, DeviationMeasure::amplitude, A, w), (1 - 2 * xi * xi) * r * r,
                1e-9 * std::fabs(1 - 2 * xi * xi) * r * r);
    const double form_ref = 2 * xi * r * (1 + r * r / (8 * xi * xi));
    EXPECT_NEAR(steady_deviation(p, DeviationMeasure::form, A, w), form_ref, 1e-9 * form_ref);
    EXPECT_NEAR(steady_deviation(p, DeviationMeasure::form_lag, A, w), std::fabs(1 - 2 * xi * xi) * r * r,
                1e-4 * std::fabs(1 - 2 * xi * xi) * r * r);
  }
}

TEST(Measures, Names) {
  EXPECT_EQ(parse_measure("amplitude"), DeviationMeasure::amplitude);
  EXPECT_EQ(parse_measure("form"), DeviationMeasure::form);
  EXPECT_EQ(parse_measure("form-lag"), DeviationMeasure::form_lag);
  for (auto m : kMeasures) EXPECT_EQ(parse_measure(to_string(m)), m);
  expect_input_error([] { (void)parse_measure("peak"); }, {"measure", "peak", "amplitude, form or form-lag"});
}

// ---- resonance velocity --------------------------------------------------------------------------

TEST(Resonance, VelocityIsPeakFrequencyTimesSpacing) {
  for (double xi : {1e-4, 0.02, 0.3, 0.7}) {
    for (double fn : {1.0, 160.0, 1e5}) {
      const Probe p = probe_from_modal(fn, xi);
      const double l = 2e-3;
      const double f_peak = fn * std::sqrt(1 - 2 * xi * xi);  // d|H|^2/dq = 0 at q = 1 - 2 xi^2
      EXPECT_NEAR(resonance_velocity(p, l), f_peak * l, 1e-9 * f_peak * l);
      // and |H| does peak there: slightly off on either side it is smaller
      const double wpk = 2 * pi * f_peak;
      const double g0 = std::abs(H_of(p.natural_frequency_rad_s, xi, wpk));
      EXPECT_GT(g0, std::abs(H_of(p.natural_frequency_rad_s, xi, wpk * (1 + 1e-3 * xi))));
      EXPECT_GT(g0, std::abs(H_of(p.natural_frequency_rad_s, xi, wpk * (1 - 1e-3 * xi))));
    }
  }
  for (double xi : {0.7072, 1.0, 3.0}) EXPECT_TRUE(std::isnan(resonance_velocity(probe_from_modal(160, xi), 2e-3)));
  // The paper's A80/2 on paper-table1 (f_n = sqrt(22.234/2.2e-5)/2 pi): the peak at about 320 mm/s.
  const double fn1 = std::sqrt(22.234 / 2.2e-5) / (2 * pi);
  EXPECT_NEAR(resonance_velocity(builtin_probe("paper-table1"), 2e-3), fn1 * std::sqrt(1 - 8e-4) * 2e-3, 1e-12);
  EXPECT_NEAR(resonance_velocity(builtin_probe("paper-table1"), 2e-3), 0.320, 0.0005);
}

// ---- allowable velocity --------------------------------------------------------------------------

namespace {
// Checks an allowable velocity: closed form (amplitude, form) and residual (all measures).
void check_allowable(const Probe& p, DeviationMeasure m, double A, double l, double tol, double rel = 1e-9) {
  SCOPED_TRACE(::testing::Message() << to_string(m) << " xi " << p.damping_ratio << " f_n "
                                    << p.natural_frequency_rad_s / (2 * pi) << " T " << tol / A);
  const AllowableVelocity av = allowable_velocity(p, m, A, l, tol);
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  const double r_closed = closed_allowable_r(m, xi, tol / A);
  if (m != DeviationMeasure::form_lag && std::isnan(r_closed)) {
    EXPECT_EQ(av.status, AllowableStatus::unbounded);
    EXPECT_FALSE(std::isfinite(av.velocity_m_s));
    EXPECT_FALSE(av.message.empty());
    return;
  }
  ASSERT_EQ(av.status, AllowableStatus::ok) << av.message;
  const double r = 2 * pi * av.velocity_m_s / l / wn;
  if (m != DeviationMeasure::form_lag) {
    EXPECT_NEAR(r, r_closed, rel * r_closed);
  }
  // residual: |deviation| at the allowable velocity equals the tolerance
  EXPECT_NEAR(std::fabs(A * direct(m, xi, r)), tol, rel * tol);
  // ... and it is the first crossing: below it the deviation stays under the tolerance
  for (double f : {0.1, 0.5, 0.9, 0.99, 0.9999}) EXPECT_LT(std::fabs(A * direct(m, xi, f * r)), tol) << f;
}
}  // namespace

TEST(Allowable, AgainstClosedFormsAndResidualsForEveryMeasure) {
  const double A = 40e-6, l = 2e-3;
  for (double xi : {1e-4, 0.02, 0.3, 0.6, 0.7071, 0.8, 1.0, 2.0, 5.0})
    for (double T : {1e-4, 0.025, 0.3, 0.9, 1.0, 1.5, 5.0}) {
      const Probe p = probe_from_modal(160, xi);
      for (auto m : kMeasures) {
        if (m == DeviationMeasure::form && std::fabs(T - 1) < 1e-12) continue;  // tested below
        if (m == DeviationMeasure::form_lag && T >= 0.9) continue;
        check_allowable(p, m, A, l, T * A);
      }
    }
  // form at T = 1: |H - 1| = 1 exactly at q = 1/2 for any xi
  const Probe p = probe_from_modal(160, 0.1);
  const AllowableVelocity av = allowable_velocity(p, DeviationMeasure::form, 1e-6, 1e-3, 1e-6);
  EXPECT_NEAR(2 * pi * av.velocity_m_s / 1e-3 / p.natural_frequency_rad_s, std::sqrt(0.5), 1e-9);
}

TEST(Allowable, PaperA80Over2) {
  // A80/2 read as 40 um semi-amplitude, tolerance 1 um, paper-table1: the first crossing of
  // A(|H| - 1) = 1 um. Closed form: 50.0 mm/s (the paper reads about 48 mm/s off its Fig. 5).
  const Probe p = builtin_probe("paper-table1");
  const auto av = allowable_velocity(p, DeviationMeasure::amplitude, 40e-6, 2e-3, 1e-6);
  ASSERT_EQ(av.status, AllowableStatus::ok);
  const double r = closed_allowable_r(DeviationMeasure::amplitude, 0.02, 1.0 / 40);
  const double fn1 = std::sqrt(22.234 / 2.2e-5) / (2 * pi);
  EXPECT_NEAR(av.velocity_m_s, r * fn1 * 2e-3, 1e-9 * av.velocity_m_s);
  EXPECT_NEAR(av.velocity_m_s, 0.050, 0.0005);
}

TEST(Allowable, UnboundedAndBadInput) {
  // form with a tolerance above the largest |H - 1| (heavily damped): never exceeded
  const Probe heavy = probe_from_modal(160, 2.0);
  const auto f = allowable_velocity(heavy, DeviationMeasure::form, 1e-6, 1e-3, 5e-6);
  EXPECT_EQ(f.status, AllowableStatus::unbounded);
  // amplitude without a peak and tolerance >= amplitude
  const auto a = allowable_velocity(heavy, DeviationMeasure::amplitude, 1e-6, 1e-3, 1e-6);
  EXPECT_EQ(a.status, AllowableStatus::unbounded);
  // amplitude with a peak that stays below the tolerance: A (|H|_peak - 1) = A (1/(2 xi sqrt(1 - xi^2)) - 1)
  const Probe p1 = builtin_probe("paper-table1");
  const auto small = allowable_velocity(p1, DeviationMeasure::amplitude, 1e-9, 2e-3, 1e-6);
  EXPECT_EQ(small.status, AllowableStatus::unbounded);
  const double peak_dev = 1e-9 * (1 / (2 * 0.02 * std::sqrt(1 - 0.02 * 0.02)) - 1);  // 24.01 nm
  EXPECT_NEAR(peak_dev, 24.01e-9, 0.01e-9);
  EXPECT_NE(small.message.find("at most 24.01 nm (at the resonance)"), std::string::npos) << small.message;
  EXPECT_NE(small.message.find("-1 nm"), std::string::npos) << small.message;
  // form-lag with a huge tolerance
  const auto g = allowable_velocity(heavy, DeviationMeasure::form_lag, 1e-6, 1e-3, 1.0);
  EXPECT_EQ(g.status, AllowableStatus::unbounded);
  const Probe p = builtin_probe("paper-table1");
  for (auto m : kMeasures) {
    expect_input_error([&] { (void)allowable_velocity(p, m, 40e-6, 2e-3, 0); }, {"tolerance", "0"});
    expect_input_error([&] { (void)allowable_velocity(p, m, 40e-6, 2e-3, -1e-6); }, {"tolerance", "-1 µm", "must be a length > 0"});
    expect_input_error([&] { (void)allowable_velocity(p, m, 40e-6, 2e-3, NAN); }, {"tolerance", "nan"});
    expect_input_error([&] { (void)allowable_velocity(p, m, 40e-6, 0, 1e-6); }, {"spacing", "0"});
    expect_input_error([&] { (void)allowable_velocity(p, m, 40e-6, -2e-3, 1e-6); }, {"spacing"});
    expect_input_error([&] { (void)allowable_velocity(p, m, 0, 2e-3, 1e-6); }, {"amplitude"});
  }
}

// ---- velocity-amplitude curve -------------------------------------------------------------------

TEST(Curve, PointsStagesAndValidation) {
  const Probe p = builtin_probe("paper-table1");
  CurveInput in;  // the paper's A80/2: 40 um, 2 mm, 2..600 mm/s, 600 points, 1 um, amplitude
  for (auto m : kMeasures) {
    in.measure = m;
    const CurveResult c = velocity_amplitude_curve(p, in);
    ASSERT_EQ(c.points.size(), 600u);
    const double wn = p.natural_frequency_rad_s;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const double v = 2e-3 + (0.6 - 2e-3) * static_cast<double>(i) / 599;
      const auto& pt = c.points[i];
      EXPECT_NEAR(pt.velocity_m_s, v, 1e-15);
      const cd H = H_of(wn, 0.02, 2 * pi * v / 2e-3);
      const double tolabs = 1e-12 * 40e-6 * std::abs(H);
      EXPECT_NEAR(pt.amplitude_m, 40e-6 * std::abs(H), tolabs);
      EXPECT_NEAR(pt.amplitude_deviation_m, 40e-6 * (std::abs(H) - 1), tolabs);
      EXPECT_NEAR(pt.form_deviation_m, 40e-6 * std::abs(H - 1.0), tolabs);
      EXPECT_NEAR(pt.phase_rad, std::arg(H), 1e-12);
    }
    EXPECT_NEAR(c.resonance_velocity_m_s, resonance_velocity(p, 2e-3), 1e-15);
    ASSERT_EQ(c.allowable.status, AllowableStatus::ok);
    EXPECT_NEAR(c.allowable.velocity_m_s, allowable_velocity(p, m, 40e-6, 2e-3, 1e-6).velocity_m_s, 1e-15);
    // stages: I [2 mm/s, v_allow], II [v_allow, v_res], III [v_res, 600 mm/s]
    ASSERT_EQ(c.stages.size(), 3u);
    EXPECT_EQ(c.stages[0].stage, 1);
    EXPECT_DOUBLE_EQ(c.stages[0].from_m_s, 2e-3);
    EXPECT_DOUBLE_EQ(c.stages[0].to_m_s, c.allowable.velocity_m_s);
    EXPECT_EQ(c.stages[1].stage, 2);
    EXPECT_DOUBLE_EQ(c.stages[1].from_m_s, c.allowable.velocity_m_s);
    EXPECT_DOUBLE_EQ(c.stages[1].to_m_s, c.resonance_velocity_m_s);
    EXPECT_EQ(c.stages[2].stage, 3);
    EXPECT_DOUBLE_EQ(c.stages[2].from_m_s, c.resonance_velocity_m_s);
    EXPECT_DOUBLE_EQ(c.stages[2].to_m_s, 0.6);
  }
  auto bad = [&](auto mod, const std::string& fragment) {
    CurveInput b;
    mod(b);
    expect_input_error([&] { (void)velocity_amplitude_curve(p, b); }, {fragment});
  };
  bad([](CurveInput& b) { b.amplitude_m = 0; }, "amplitude");
  bad([](CurveInput& b) { b.amplitude_m = NAN; }, "amplitude");
  bad([](CurveInput& b) { b.spacing_m = 0; }, "spacing");
  bad([](CurveInput& b) { b.spacing_m = -1e-3; }, "spacing");
  bad([](CurveInput& b) { b.velocity_min_m_s = 0; }, "CurveInput.velocity_min_m_s");
  bad([](CurveInput& b) { b.velocity_min_m_s = -1e-3; }, "CurveInput.velocity_min_m_s");
  bad([](CurveInput& b) { b.velocity_max_m_s = 1e-3; }, "CurveInput.velocity_max_m_s");
  bad([](CurveInput& b) { b.velocity_max_m_s = INFINITY; }, "CurveInput.velocity_max_m_s");
  bad([](CurveInput& b) { b.points = 1; }, "points");
  bad([](CurveInput& b) { b.tolerance_m = 0; }, "tolerance");
  bad([](CurveInput& b) { b.tolerance_m = -1e-6; }, "tolerance");
}

TEST(Curve, LargeCurvesAreComputedPointByPoint) {
  // >= 2^17 points are split over threads: every point must still be the one of its velocity.
  const Probe p = probe_from_modal(300, 0.05);
  CurveInput in;
  in.points = (std::size_t{1} << 17) + 5;
  in.velocity_min_m_s = 1e-3;
  in.velocity_max_m_s = 2.0;
  const CurveResult c = velocity_amplitude_curve(p, in);
  ASSERT_EQ(c.points.size(), in.points);
  const double wn = p.natural_frequency_rad_s;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const double v = 1e-3 + (2.0 - 1e-3) * static_cast<double>(i) / static_cast<double>(in.points - 1);
    const auto& pt = c.points[i];
    ASSERT_NEAR(pt.velocity_m_s, v, 1e-12) << i;
    const cd H = H_of(wn, 0.05, 2 * pi * v / in.spacing_m);
    ASSERT_NEAR(pt.amplitude_m, in.amplitude_m * std::abs(H), 1e-12 * in.amplitude_m * std::abs(H)) << i;
    ASSERT_NEAR(pt.form_deviation_m, in.amplitude_m * std::abs(H - 1.0), 1e-12 * in.amplitude_m * std::abs(H)) << i;
  }
}

// ---- seeded property sweep ----------------------------------------------------------------------

TEST(Property, SeededSweepOverProbesSurfacesAndVelocities) {
  std::mt19937_64 rng(0x5ca9b0u);
  std::uniform_real_distribution<double> U(0, 1);
  auto logu = [&](double lo, double hi) { return lo * std::pow(hi / lo, U(rng)); };
  int checked_allowable = 0;
  for (int i = 0; i < 500; ++i) {
    const double fn = logu(1, 1e5), xi = logu(1e-4, 5), A = logu(1e-7, 1e-3), l = logu(1e-5, 1e-1);
    const double r = logu(1e-2, 1e2);
    const Probe p = probe_from_modal(fn, xi);
    const double wn = p.natural_frequency_rad_s, v = r * wn * l / (2 * pi);
    SCOPED_TRACE(::testing::Message() << "case " << i << ": f_n " << fn << " xi " << xi << " A " << A << " l " << l
                                      << " r " << r);
    // curve point against direct complex arithmetic
    const CurvePoint c = curve_point(p, A, l, v);
    const cd H = H_of(wn, xi, 2 * pi * v / l);
    const double tolabs = 1e-11 * A * std::max(1.0, std::abs(H));
    EXPECT_NEAR(c.frequency_hz, v / l, 1e-12 * v / l);
    EXPECT_NEAR(c.amplitude_m, A * std::abs(H), tolabs);
    EXPECT_NEAR(c.amplitude_deviation_m, A * (std::abs(H) - 1), tolabs);
    EXPECT_NEAR(c.form_deviation_m, A * std::abs(H - 1.0), tolabs);
    EXPECT_NEAR(c.form_lag_deviation_m, A * std::abs(H * std::exp(cd(0, 2 * pi * v / l * 2 * xi / wn)) - 1.0), tolabs);
    // |H|^2 (1 - q)^2 + 4 xi^2 q) = 1 and arg H in (-pi, 0)
    const double q = r * r;
    EXPECT_NEAR(std::norm(H) * ((1 - q) * (1 - q) + 4 * xi * xi * q), 1.0, 1e-12);
    EXPECT_LT(c.phase_rad, 0);
    EXPECT_GT(c.phase_rad, -pi);
    // the form deviation bounds the amplitude deviation: | |H| - 1 | <= |H - 1|
    EXPECT_LE(std::fabs(c.amplitude_deviation_m), c.form_deviation_m * (1 + 1e-12));
    // resonance velocity
    const double vr = resonance_velocity(p, l);
    if (xi < std::sqrt(0.5) - 1e-12)
      EXPECT_NEAR(vr, fn * std::sqrt(1 - 2 * xi * xi) * l, 1e-9 * vr);
    else
      EXPECT_TRUE(std::isnan(vr));
    // allowable velocity, each measure, at a random tolerance
    const double T = logu(1e-4, 0.5);
    for (auto m : kMeasures) {
      check_allowable(p, m, A, l, T * A);
      ++checked_allowable;
    }
  }
  EXPECT_GT(checked_allowable, 1000);
}

// ---- transient maximum (paper Fig. 4a) ------------------------------------------------------------

TEST(Transient, MaximumOverTheFirstPeriodsMatchesOdeint) {
  const double A = 40e-6, l = 2e-3;
  for (double xi : {0.02, 0.5, 1.5}) {
    const Probe p = probe_from_modal(160, xi);
    const double wn = p.natural_frequency_rad_s;
    for (double v : {0.03, 0.2, 0.32}) {
      SCOPED_TRACE(::testing::Message() << "xi " << xi << " v " << v);
      const int periods = 5;
      const double w = 2 * pi * v / l, T = periods * l / v;
      const int n = 40000;
      std::vector<double> times(n);
      for (int k = 0; k < n; ++k) times[k] = T * (k + 1) / n;
      const auto y = odeint_response(wn, xi, [&](double t) { return A * std::sin(w * t); }, times, {}, 0, 0,
                                     OdeintSettings{1e-13, 1e-12, A});
      double ymax = 0, form = 0;
      for (int k = 0; k < n; ++k) {
        ymax = std::max(ymax, y[k]);
        form = std::max(form, std::fabs(y[k] - A * std::sin(w * times[k])));
      }
      const TransientMax tm = transient_max(p, A, l, v, periods);
      // both sample the continuous maximum; the finer of the two grids decides the agreement
      const double tol = 2e-4 * A * std::max(1.0, std::abs(H_of(wn, xi, w)));
      EXPECT_NEAR(tm.max_indicated_m, ymax, tol);
      EXPECT_NEAR(tm.amplitude_deviation_m, ymax - A, tol);
      EXPECT_NEAR(tm.form_deviation_m, form, tol);
    }
  }
  const Probe p = builtin_probe("paper-table1");
  expect_input_error([&] { (void)transient_max(p, 40e-6, 2e-3, 0.03, 0); }, {"periods"});
  expect_input_error([&] { (void)transient_max(p, 40e-6, 2e-3, 0, 3); }, {"velocity"});
  expect_input_error([&] { (void)transient_max(p, 40e-6, 0, 0.03, 3); }, {"spacing"});
}

// ---- accelerated scans: period peaks and the acceleration-amplitude curve against Odeint ----------

TEST(Accel, PeriodPeaksAndDeltaAMatchOdeint) {
  // The paper's Fig. 6-7 setting: A = 40 um, l = 2 mm, to 60 mm/s, peaks 1 and 5.
  const double A = 40e-6, l = 2e-3, vmax = 0.06;
  for (const Probe& p : {builtin_probe("paper-table1"), probe_from_modal(60, 0.4)}) {
    AccelInput in;
    in.amplitude_m = A;
    in.spacing_m = l;
    in.velocity_m_s = vmax;
    in.accelerations_m_s2 = {0.05, 0.5, 5.0};
    in.first_peak = 1;
    in.last_peak = 5;
   // default step: the hold's error (w dt)^2/12 of A (about 1.2e-5 A at 30 Hz) plus the refined
   // sampling of the maximum; an explicit 10 us step: below 1e-6 A.
   for (double dt : {0.0, 1e-5}) {
    in.time_step_s = dt > 0 ? std::optional<double>(dt) : std::nullopt;  // 0: the automatic step
    // hold error at the final velocity for the step in use (choose_time_step's rule for dt = 0)
    const double wn = p.natural_frequency_rad_s, w = 2 * pi * vmax / l;
    const double dt_used = dt > 0 ? dt : std::min(2 * pi / wn, l / vmax) / 100;
    const double htol = 1.5 * std::pow(w * dt_used, 2) / 12 * A * std::abs(H_of(wn, p.damping_ratio, w)) + 2e-6 * A;
    const auto curve = acceleration_amplitude_curve(p, in);
    ASSERT_EQ(curve.size(), 3u);
    for (const auto& pt : curve) {
      SCOPED_TRACE(::testing::Message() << p.name << " a = " << pt.acceleration_m_s2 << " dt " << dt);
      const auto ref = scanbound::test::odeint_accel_peaks(p.natural_frequency_rad_s, p.damping_ratio, A, l,
                                                            pt.acceleration_m_s2, vmax, 5);
      ASSERT_EQ(pt.all_peaks.size(), 5u);
      for (int k = 0; k < 5; ++k) {
        const auto& pk = pt.all_peaks[k];
        EXPECT_EQ(pk.index, k + 1);
        EXPECT_NEAR(pk.indicated_height_m, ref[k].height, htol) << "peak " << k + 1;
        EXPECT_NEAR(pk.position_m, ref[k].x, 2e-3 * l) << "peak " << k + 1;
        EXPECT_NEAR(pk.velocity_m_s, ref[k].v, 2e-3 * vmax) << "peak " << k + 1;
      }
      const double dA = ref[4].height - ref[0].height;
      EXPECT_NEAR(pt.delta_amplitude_m, dA, htol);
      ASSERT_EQ(pt.peaks.size(), 2u);
      EXPECT_EQ(pt.peaks[0].index, 1);
      EXPECT_EQ(pt.peaks[1].index, 5);
      std::printf("%s a = %g m/s^2, dt %g: delta A = %.6g um (Odeint %.6g um)\n", p.name.c_str(),
                  pt.acceleration_m_s2, dt, pt.delta_amplitude_m * 1e6, dA * 1e6);
    }
   }
  }
  const Probe p = builtin_probe("paper-table1");
  auto bad = [&](auto mod, const std::string& fragment) {
    AccelInput b;
    mod(b);
    expect_input_error([&] { (void)acceleration_amplitude_curve(p, b); }, {fragment});
  };
  bad([](AccelInput& b) { b.accelerations_m_s2 = {}; }, "acceleration");
  bad([](AccelInput& b) { b.accelerations_m_s2 = {0.0}; }, "acceleration");
  bad([](AccelInput& b) { b.accelerations_m_s2 = {-1.0}; }, "acceleration");
  bad([](AccelInput& b) { b.first_peak = 5, b.last_peak = 5; }, "AccelInput.first_peak");
  bad([](AccelInput& b) { b.first_peak = 0; }, "AccelInput.first_peak");
  bad([](AccelInput& b) { b.last_peak = 9, b.length_m = 10e-3; }, "AccelInput.last_peak");
  bad([](AccelInput& b) { b.spacing_m = 0; }, "spacing");
  bad([](AccelInput& b) { b.amplitude_m = -1e-6; }, "amplitude");
  bad([](AccelInput& b) { b.velocity_m_s = 0; }, "velocity");
  SimulationResult empty;
  expect_input_error([&] { (void)period_peaks(empty, 2e-3); }, {"series"});
}

// ---- local (quasi-static) model against the exact simulation ----------------------------------

namespace {
// Max |e_exact - e_local| over one surface period after the start transient has died out, for a
// uniform scan of z = A sin(2 pi x/l) at w = r w_n. form: e = z_m - z; form_lag: z_m(t + tau) - z(t).
double local_model_error(const Probe& p, DeviationMeasure m, double A, double l, double r) {
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio, tau = 2 * xi / wn;
  const double w = r * wn, v = w * l / (2 * pi), Tp = 2 * pi / w;
  const double t_settle = 40 / (xi * wn);  // e^{-xi w_n t} = e^{-40}
  // a step that divides tau (for the lag) and resolves the surface period finely
  const int m_tau = static_cast<int>(std::ceil(tau / (Tp / 20000)));
  const double dt = tau / m_tau;
  SimulationOptions opt;
  opt.time_step_s = dt;
  // a whole number of steps, so that simulate keeps dt and tau stays m_tau steps
  opt.duration_s = dt * std::ceil((t_settle + Tp + 2 * tau) / dt);
  const SimulationResult res = simulate(p, sine_surface(A, l), uniform_motion(v), opt);
  const Surface s = sine_surface(A, l);
  double err = 0;
  for (std::size_t k = 0; k + m_tau < res.samples; ++k) {
    if (res.series.t[k] < t_settle) continue;
    const double x = res.series.x[k];
    const double e_exact = m == DeviationMeasure::form_lag ? res.series.z_m[k + m_tau] - res.series.z[k]
                                                           : res.series.z_m[k] - res.series.z[k];
    const double e_local = local_deviation(p, m, s.slope(x), s.curvature(x), v, 0.0);
    err = std::max(err, std::fabs(e_exact - e_local));
  }
  return err;
}
}  // namespace

TEST(LocalModel, ErrorShrinksLikeTheCubeOfTheFrequencyRatio) {
  const double A = 40e-6, l = 2e-3;
  for (double xi : {0.05, 0.3, 0.6}) {
    const Probe p = probe_from_modal(160, xi);
    for (auto m : {DeviationMeasure::form, DeviationMeasure::form_lag}) {
      SCOPED_TRACE(::testing::Message() << to_string(m) << " xi " << xi);
      std::vector<double> errs;
      for (double r : {0.01, 0.02, 0.04}) errs.push_back(local_model_error(p, m, A, l, r));
      std::printf("local model %s xi %.2f: error/(A r^3) = %.3g %.3g %.3g\n", to_string(m), xi,
                  errs[0] / (A * 1e-6), errs[1] / (A * 8e-6), errs[2] / (A * 64e-6));
      for (std::size_t i = 0; i + 1 < errs.size(); ++i) {
        const double ratio = errs[i + 1] / errs[i];  // doubling r: 2^3 = 8
        EXPECT_GT(ratio, 6.5) << "r step " << i;
        EXPECT_LT(ratio, 9.5) << "r step " << i;
      }
      EXPECT_LT(errs[0], 5 * A * 1e-6);  // O(r^3) with a modest constant
    }
  }
}

TEST(LocalModel, AccelerationEntersThroughTheSlope) {
  // A tilt z = s x scanned at constant acceleration from a velocity: z_dot = s v, z_ddot = s a.
  // The exact steady response to a ramp-plus-parabola input is e = -tau z_dot - (1 - 4 xi^2) z_ddot/w_n^2
  // + (terms in the third derivative, zero here) once the transient has died out.
  const Probe p = probe_from_modal(100, 0.2);
  const double wn = p.natural_frequency_rad_s, slope = 1e-2, a = 0.3;
  const Motion mo = table_motion({0.0, 40e-3}, {0.01, std::sqrt(1e-4 + 2 * a * 40e-3)});
  const SimulationResult res = simulate(p, tilt_surface(slope), mo, [] {
    SimulationOptions o;
    o.length_m = 40e-3;
    o.time_step_s = 1e-5;
    return o;
  }());
  // (the last sample sits on the table's end knot, where a(t) switches to 0)
  for (std::size_t k = 0; k + 1 < res.samples; ++k) {
    if (res.series.t[k] < 30 / (0.2 * wn)) continue;
    const double el = local_deviation(p, DeviationMeasure::form, slope, 0.0, res.series.v[k], res.series.a[k]);
    EXPECT_NEAR(res.series.e[k], el, 1e-12 + 1e-9 * std::fabs(el));
  }
}

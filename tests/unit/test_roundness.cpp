// Closed profiles (roundness, ISO 12181), each against an independent reference: the least-squares
// circle against the direct linear least-squares fits of tests/reference/roundness_lsc.py (numpy) and an
// exactly eccentric circle; RONt of harmonics against closed forms; the Gaussian filter's transmission
// against its formula by direct Fourier sums; the steady state against H(j k Omega) written out here;
// the simulated rotation against that closed form; the plan's speed against the root of |H| = h.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/roundness.hpp"
#include "scanbound/units.hpp"
#include "support.hpp"

using namespace scanbound;

namespace {
constexpr double pi = std::numbers::pi;

// H(j w) = w_n^2 / (w_n^2 - w^2 + 2 j xi w_n w), written out (not frequency_response).
std::complex<double> h_of(const Probe& p, double w) {
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  return wn * wn / std::complex<double>(wn * wn - w * w, 2 * xi * wn * w);
}

// (2/N) sum_j (r_j - R_0) e^{-i k theta_j}: the complex amplitude of harmonic k on a uniform grid.
std::complex<double> harmonic_of(const ClosedProfile& p, int k) {
  std::complex<double> s = 0;
  for (std::size_t j = 0; j < p.theta_rad.size(); ++j)
    s += (p.r_m[j] - p.nominal_radius_m) * std::exp(std::complex<double>(0, -k * p.theta_rad[j]));
  return 2.0 * s / static_cast<double>(p.theta_rad.size());
}

std::string ref(const std::string& name) { return test::source_path("tests/reference/" + name); }
}  // namespace

TEST(RoundnessCircle, MatchesDirectLeastSquaresFitsOfTheReferenceScript) {
  const ClosedProfile p = load_closed_profile_csv(ref("roundness_profile.csv"));
  ASSERT_EQ(p.theta_rad.size(), 720u);
  const CsvTable t = read_csv(ref("roundness_lsc.csv"));
  ASSERT_EQ(t.rows(), 2u);
  const auto& cx = t.column("centre_x", "ref").values;
  const auto& cy = t.column("centre_y", "ref").values;
  const auto& rr = t.column("radius", "ref").values;
  const auto& rt = t.column("ront", "ref").values;
  const LeastSquaresCircle c = least_squares_circle(p);
  // Row 0: numpy lstsq of the same linearised model: equal to rounding.
  EXPECT_NEAR(c.centre_x_m, cx[0], 1e-14);
  EXPECT_NEAR(c.centre_y_m, cy[0], 1e-14);
  EXPECT_NEAR(c.radius_m, rr[0], 1e-14);
  EXPECT_NEAR(ront(p), rt[0], 1e-13);
  // Row 1: the direct Cartesian fit x^2 + y^2 = 2 a x + 2 b y + c: the same circle to O(e^2 / R),
  // e = 3.6 um, R = 10 mm: 1.3 nm.
  const double e2r = (cx[1] * cx[1] + cy[1] * cy[1]) / rr[1];
  EXPECT_NEAR(c.centre_x_m, cx[1], e2r);
  EXPECT_NEAR(c.centre_y_m, cy[1], e2r);
  EXPECT_NEAR(c.radius_m, rr[1], e2r);
  EXPECT_NEAR(ront(p), rt[1], e2r);
  EXPECT_GT(std::fabs(c.centre_x_m - cx[1]), 1e-12) << "the two methods differ: the check compares two fits";
}

TEST(RoundnessCircle, EccentricCircleOnAUniformGridGivesItsCentreExactly) {
  // A circle of radius R whose centre is (e cos phi, e sin phi): r = e cos(theta - phi) +
  // sqrt(R^2 - e^2 sin^2(theta - phi)). The square root has only even harmonics of theta - phi, so the
  // first harmonic, which the linearised fit takes on a uniform grid, is exactly the centre.
  const double R = 5e-3, e = 20e-6, phi = 0.7;
  const std::size_t n = 1000;
  std::vector<double> th(n), r(n);
  for (std::size_t j = 0; j < n; ++j) {
    th[j] = 2 * pi * static_cast<double>(j) / n;
    const double s = std::sin(th[j] - phi);
    r[j] = e * std::cos(th[j] - phi) + std::sqrt(R * R - e * e * s * s);
  }
  const LeastSquaresCircle c = least_squares_circle(closed_profile(th, r));
  EXPECT_NEAR(c.centre_x_m, e * std::cos(phi), 1e-17);
  EXPECT_NEAR(c.centre_y_m, e * std::sin(phi), 1e-17);
  // Mean of sqrt(R^2 - x), x = e^2 sin^2: R - <x>/(2R) - <x^2>/(8R^3) - ..., <sin^2> = 1/2, <sin^4> = 3/8:
  // R - e^2/(4R) - 3 e^4/(64 R^3) + O(e^6 / R^5).
  EXPECT_NEAR(c.radius_m, R - e * e / (4 * R) - 3 * std::pow(e, 4) / (64 * std::pow(R, 3)), 1e-16);
}

TEST(Roundness, RontOfHarmonicsHasItsClosedForm) {
  const double um = 1e-6;
  // One harmonic k >= 2 with eccentricity (k = 1, removed by the circle): RONt = 2 A.
  EXPECT_NEAR(ront(parse_closed_profile_spec("roundness:radius=10mm,harmonics=1:3um/5:1um")), 2 * um, 1e-11);
  // A cos 2t + B cos 4t: the derivative -2 sin 2t (A + 4 B cos 2t) vanishes at sin 2t = 0 and, when
  // 4B > A, at cos 2t = -A/(4B): max A + B (t = 0); min -A^2/(8B) - B there, else -A + B (t = pi/2).
  // A = 1, B = 0.5: RONt = A + 2B + A^2/(8B) = 2.25; A = 1, B = 0.2: RONt = 2A = 2.
  EXPECT_NEAR(ront(parse_closed_profile_spec("roundness:radius=10mm,harmonics=2:1um/4:0.5um")), 2.25 * um, 1e-11);
  EXPECT_NEAR(ront(parse_closed_profile_spec("roundness:radius=10mm,harmonics=2:1um/4:0.2um")), 2 * um, 1e-11);
  // The phase turns the profile, not its RONt.
  EXPECT_NEAR(ront(parse_closed_profile_spec("roundness:radius=10mm,harmonics=2:1um@30deg/4:0.5um@60deg")), 2.25 * um,
              1e-11);
}

TEST(RoundnessFilter, TransmissionIsTheGaussianOfIso12181) {
  const double alpha = std::sqrt(std::log(2.0) / pi);
  const std::vector<int> ks = {2, 15, 50, 150, 500};
  std::vector<Harmonic> hs;
  for (int k : ks) hs.push_back({k, 1e-6, 0.3});
  const ClosedProfile p = harmonic_profile(10e-3, hs);
  for (int c : roundness_filter_cutoffs()) {
    EXPECT_DOUBLE_EQ(roundness_transmission(c, c), 0.5) << c;
    const ClosedProfile f = filter_closed_profile(p, c);
    for (int k : ks) {
      const double a = std::exp(-pi * std::pow(alpha * k / c, 2));
      const std::complex<double> h = harmonic_of(f, k);
      EXPECT_NEAR(std::abs(h), 1e-6 * a, 1e-17) << "cutoff " << c << ", k " << k;
      if (a > 1e-6) {
        EXPECT_NEAR(std::arg(h), 0.3, 1e-9) << "zero phase: cutoff " << c << ", k " << k;
      }
    }
    EXPECT_NEAR(std::abs(harmonic_of(f, 7)), 0, 1e-18) << "no leakage into other harmonics";
  }
  // A single harmonic's RONt scales by the transmission.
  const ClosedProfile one = parse_closed_profile_spec("roundness:radius=10mm,harmonics=16:1um");
  EXPECT_NEAR(ront(filter_closed_profile(one, 15)), 2e-6 * std::exp(-pi * std::pow(alpha * 16 / 15, 2)), 1e-12);
}

TEST(RoundnessDynamics, SteadyStateIsHTimesEachHarmonic) {
  const Probe probe = builtin_probe("paper-table1");
  const ClosedProfile p = parse_closed_profile_spec("roundness:radius=10mm,harmonics=2:1um/15:0.5um/50:0.2um@1rad");
  const double omega = 2 * pi * 2;  // 120 rpm: harmonic 50 at 100 Hz, near the 160 Hz resonance
  const ClosedProfile m = indicated_steady_state(probe, p, omega);
  ASSERT_EQ(m.theta_rad.size(), p.theta_rad.size());
  double worst = 0;
  for (std::size_t j = 0; j < m.theta_rad.size(); ++j) {
    double expect = 0;
    for (const auto& h : p.harmonics) {
      const std::complex<double> g = h_of(probe, h.upr * omega);
      expect += h.amplitude_m * std::abs(g) * std::cos(h.upr * m.theta_rad[j] + h.phase_rad + std::arg(g));
    }
    worst = std::max(worst, std::fabs(m.r_m[j] - m.nominal_radius_m - expect));
  }
  EXPECT_LT(worst, 1e-15);
}

TEST(RoundnessDynamics, DynamicErrorOfOneHarmonicIsTwoATimesGainMinusOne) {
  const Probe probe = builtin_probe("paper-table1");
  const ClosedProfile p = parse_closed_profile_spec("roundness:radius=10mm,harmonics=8:1um");
  RoundnessInput in;
  in.rotation.speed_rad_s = 2 * pi * 5;  // 300 rpm: 40 Hz
  in.simulate = false;
  in.filter_upr = 15;
  const RoundnessResult r = analyse_roundness(probe, p, in);
  const double g = std::abs(h_of(probe, 8 * in.rotation.speed_rad_s));
  const double a8 = std::exp(-pi * std::pow(std::sqrt(std::log(2.0) / pi) * 8 / 15, 2));
  EXPECT_NEAR(r.true_profile.ront_m, 2e-6, 1e-11);
  EXPECT_NEAR(r.indicated.ront_m, 2e-6 * g, 1e-11);
  ASSERT_TRUE(r.indicated.ront_filtered_m);
  EXPECT_NEAR(*r.indicated.ront_filtered_m, 2e-6 * g * a8, 1e-11);
  EXPECT_NEAR(r.dynamic_error_m, 2e-6 * a8 * (g - 1), 1e-11);
  EXPECT_FALSE(r.simulated);
}

TEST(RoundnessDynamics, SimulatedRotationSettlesOnTheHarmonicSteadyState) {
  const Probe probe = builtin_probe("paper-table1");
  const ClosedProfile p = parse_closed_profile_spec("roundness:radius=10mm,harmonics=2:1um/15:0.5um/50:0.2um@1rad");
  const double omega = 2 * pi * 2;
  for (const std::optional<double> accel : {std::optional<double>(), std::optional<double>(20.0)}) {
    SCOPED_TRACE(accel ? "run-up at 20 rad/s^2" : "at speed from t = 0");
    const SimulatedRevolution s = simulate_rotation(probe, p, {omega, accel});
    EXPECT_NEAR(s.run_up_s, accel ? omega / *accel : 0, 1e-12);
    EXPECT_NEAR(s.settling_s, std::log(1e6) / (probe.damping_ratio * probe.natural_frequency_rad_s), 1e-9);
    EXPECT_GE(s.duration_s, s.run_up_s + s.settling_s + 2 * pi / omega - 1e-9);
    // Each sample of the last revolution against sum_k A_k |H| cos(k theta + phi_k + arg H), at its own angle.
    double worst = 0;
    for (std::size_t j = 0; j < s.indicated.theta_rad.size(); ++j) {
      double expect = 0;
      for (const auto& h : p.harmonics) {
        const std::complex<double> g = h_of(probe, h.upr * omega);
        expect += h.amplitude_m * std::abs(g) * std::cos(h.upr * s.indicated.theta_rad[j] + h.phase_rad + std::arg(g));
      }
      worst = std::max(worst, std::fabs(s.indicated.r_m[j] - 10e-3 - expect));
    }
    EXPECT_LT(worst, 1e-10) << "of an indicated profile of about 2 um";
    RoundnessInput in;
    in.rotation = {omega, accel};
    in.filter_upr = 50;
    const RoundnessResult r = analyse_roundness(probe, p, in);
    ASSERT_TRUE(r.simulated && r.simulated_dynamic_error_m);
    EXPECT_NEAR(r.simulated->ront_m, r.indicated.ront_m, 2e-10);
    EXPECT_NEAR(*r.simulated_dynamic_error_m, r.dynamic_error_m, 2e-10);
    EXPECT_GT(std::fabs(r.dynamic_error_m), 1e-8) << "a dynamic error worth checking";
  }
}

TEST(RoundnessPlan, FastestSpeedIsTheRootOfTheGainForOneHarmonic) {
  // One harmonic k of amplitude A (after the filter A a_k): error 2 A a_k (|H(j k Omega)| - 1) = tol at
  // |H| = h = 1 + tol / (2 A a_k), i.e. with q = (k Omega / w_n)^2: (1 - q)^2 + 4 xi^2 q = 1 / h^2, the
  // smaller root q = (1 - 2 xi^2) - sqrt((1 - 2 xi^2)^2 - (1 - 1/h^2)).
  const Probe probe = builtin_probe("paper-table1");
  const ClosedProfile p = parse_closed_profile_spec("roundness:radius=10mm,harmonics=10:1um");
  const double xi = probe.damping_ratio, wn = probe.natural_frequency_rad_s;
  for (const std::optional<int> filter : {std::optional<int>(), std::optional<int>(15)}) {
    SCOPED_TRACE(filter ? "filter 15 UPR" : "unfiltered");
    ClosedPlanInput in;
    in.tolerance_m = 0.02e-6;
    in.max_speed_rad_s = parse_quantity("3000rpm", Quantity::angular_velocity, "test");
    in.acceleration_rad_s2 = 50;
    in.filter_upr = filter;
    const double ak = filter ? roundness_transmission(10, *filter) : 1.0;
    const double h = 1 + in.tolerance_m / (2e-6 * ak);
    const double b = 1 - 2 * xi * xi;
    const double q = b - std::sqrt(b * b - (1 - 1 / (h * h)));
    const double expect = std::sqrt(q) * wn / 10;
    const ClosedPlanResult r = plan_closed_profile(probe, p, in);
    EXPECT_EQ(r.status, ClosedPlanStatus::ok) << r.message;
    EXPECT_FALSE(r.limited_by_max_speed);
    EXPECT_LE(r.speed_rad_s, expect * (1 + 1e-3));
    EXPECT_GE(r.speed_rad_s, expect * 0.95);
    EXPECT_LE(std::fabs(r.simulated_dynamic_error_m), in.tolerance_m);
    EXPECT_NEAR(r.ront_true_m, 2e-6 * ak, 1e-11);
    EXPECT_NEAR(r.run_up_s, r.speed_rad_s / 50, 1e-12);
    EXPECT_NEAR(r.run_up_revolutions, r.speed_rad_s * r.speed_rad_s / (2 * 50) / (2 * pi), 1e-9);
  }
}

TEST(RoundnessPlan, ALooseToleranceIsLimitedByTheFastestSpeed) {
  const Probe probe = builtin_probe("paper-table1");
  const ClosedProfile p = parse_closed_profile_spec("roundness:radius=10mm,harmonics=10:1um");
  ClosedPlanInput in;
  in.tolerance_m = 0.1e-6;
  in.max_speed_rad_s = 2 * pi * 0.5;  // 30 rpm: 5 Hz, |H| - 1 = 1e-3: error 2 nm
  const ClosedPlanResult r = plan_closed_profile(probe, p, in);
  EXPECT_EQ(r.status, ClosedPlanStatus::ok);
  EXPECT_TRUE(r.limited_by_max_speed);
  EXPECT_DOUBLE_EQ(r.speed_rad_s, in.max_speed_rad_s);
}

TEST(RoundnessInput, BadProfilesAndSpecsAreRefusedNamingTheValue) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::vector<double> th, r;
  for (int i = 0; i <= 180; ++i) {
    th.push_back(i * pi / 180);
    r.push_back(1e-2);
  }
  EXPECT_NE(message([&] { (void)closed_profile(th, r); }).find("covers only 180 deg of 360 deg"), std::string::npos)
      << message([&] { (void)closed_profile(th, r); });
  std::vector<double> back = {0, 2, 1, 3, 4, 5};
  EXPECT_NE(message([&] { (void)closed_profile(back, std::vector<double>(6, 1e-2)); }).find("theta"), std::string::npos);
  // The start repeated at 360 deg closes the profile explicitly: dropped.
  std::vector<double> full, rf;
  for (int i = 0; i <= 36; ++i) {
    full.push_back(i * pi / 18);
    rf.push_back(1e-2);
  }
  EXPECT_EQ(closed_profile(full, rf).theta_rad.size(), 36u);
  EXPECT_NE(message([] { (void)filter_closed_profile(parse_closed_profile_spec("roundness:radius=1mm,harmonics=2:1um"), 40); })
                .find("cutoff_upr '40'"),
            std::string::npos);
  EXPECT_NE(message([] { (void)parse_rotation_spec("rotation:speed=30", 1e-2); }).find("bare number"), std::string::npos);
  EXPECT_NE(message([] { (void)parse_closed_profile_spec("roundness:radius=10,harmonics=2:1um"); }).find("radius '10'"),
            std::string::npos);
  EXPECT_NE(message([] { (void)parse_closed_profile_spec("roundness:radius=10mm,harmonics=2.5:1um"); }).find("2.5:1um"),
            std::string::npos);
  RoundnessInput in;
  in.rotation.speed_rad_s = 1;
  in.filter_upr = 40;
  EXPECT_NE(message([&] { (void)analyse_roundness(builtin_probe("paper-table1"),
                                                  parse_closed_profile_spec("roundness:radius=1mm,harmonics=2:1um"), in); })
                .find("RoundnessInput.filter_upr '40'"),
            std::string::npos);
}

TEST(RoundnessInput, RotationSpecsInRpmTangentialVelocityAndAcceleration) {
  EXPECT_DOUBLE_EQ(parse_quantity("30rpm", Quantity::angular_velocity, "t"), pi);
  EXPECT_DOUBLE_EQ(parse_quantity("2rev/s", Quantity::angular_velocity, "t"), 4 * pi);
  EXPECT_DOUBLE_EQ(parse_quantity("60rpm/s", Quantity::angular_acceleration, "t"), 2 * pi);
  const Rotation a = parse_rotation_spec("rotation:speed=30rpm,acceleration=10rad/s^2", 0.01);
  EXPECT_DOUBLE_EQ(a.speed_rad_s, pi);
  EXPECT_DOUBLE_EQ(*a.acceleration_rad_s2, 10);
  // Tangential: v = Omega R, a = alpha R at R = 10 mm.
  const Rotation b = parse_rotation_spec("rotation:velocity=31.4mm/s,acceleration=5mm/s^2", 0.01);
  EXPECT_DOUBLE_EQ(b.speed_rad_s, 3.14);
  EXPECT_DOUBLE_EQ(*b.acceleration_rad_s2, 0.5);
  EXPECT_FALSE(parse_rotation_spec("rotation:speed=1rad/s", 0.01).acceleration_rad_s2);
}

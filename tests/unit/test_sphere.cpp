// The ISO 10360-5 sphere test, predicted (sphere.hpp, docs/sphere.md): the inertial size error against
// its closed form, T and the size error against an independent computation (tests/reference/sphere_test.py:
// scipy lsim + numpy least squares), the centre shift of a k = 1 harmonic, the plan's fastest tau, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/sphere.hpp"
#include "support.hpp"

using namespace scanbound;

namespace {
constexpr double pi = std::numbers::pi;
}

// Issue 14's number: a_n = v^2/R = (0.1 m/s)^2 / 12.5 mm = 0.8 m/s^2, w_n = 2 pi 160 Hz, so the indicated
// radius grows by a_n/w_n^2 = 0.79 um and the diameter by twice that. A perfect sphere at uniform velocity
// is a constant input in equilibrium: the simulation must give the static offset exactly, and T = 0.
TEST(SphereTest, InertialSizeErrorIsTheClosedForm079um) {
  const Probe p = probe_from_modal(160, 0.02);
  SphereTestInput in;
  in.velocity_m_s = 0.1;
  const SphereTestResult r = sphere_test(p, in);
  const double wn = 2 * pi * 160, an = 0.1 * 0.1 / 12.5e-3;
  EXPECT_DOUBLE_EQ(an, 0.8);
  EXPECT_NEAR(an / (wn * wn), 0.79e-6, 0.005e-6);
  EXPECT_NEAR(r.radius_error_m, an / (wn * wn), 1e-13);
  EXPECT_NEAR(r.size_error_m, 2 * an / (wn * wn), 2e-13);
  EXPECT_NEAR(r.inertial_offset_m, an / (wn * wn), 1e-15);
  EXPECT_LT(r.form_range_m, 1e-13);
  for (const auto& path : r.paths) EXPECT_NEAR(path.normal_acceleration_m_s2, 0.8, 1e-12) << path.name;
  // tau: the four paths at v, no run-up: (2 pi R + 2 pi rho + 2 pi R/2 + 2 pi R/2)/v, rho = sqrt(R^2 - 8^2 mm^2).
  const double R = 12.5e-3, rho = std::sqrt(R * R - 64e-6);
  EXPECT_NEAR(r.time_s, (4 * pi * R + 2 * pi * rho) / 0.1, 1e-12);
  EXPECT_NEAR(r.paths[1].circle_radius_m, rho, 1e-15);
}

// tests/reference/sphere_test.py predicts T and the size error on its own (its own path geometry, form
// error, time grid T_n/400, scipy.signal.lsim, numpy least squares). Tolerances: the sampled extremes of
// T differ by the grids' resolution of the ringing, (pi/100)^2/2 = 5e-4 of it at the engine's T_n/100,
// so 2e-3 of T (and 1e-11 m for the perfect sphere); the size error is an average: 5e-4.
TEST(SphereTest, FormRangeAndSizeErrorMatchTheIndependentScript) {
  std::ifstream f(scanbound::test::source_path("tests/reference/sphere_test.csv"));
  ASSERT_TRUE(f) << "tests/reference/sphere_test.csv";
  std::string line;
  std::getline(f, line);
  ASSERT_EQ(line, "case,natural_frequency_hz,damping_ratio,velocity_m_s,acceleration_m_s2,form_range_m,size_error_m");
  int cases = 0;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string cell[7];
    for (auto& c : cell) std::getline(ss, c, ',');
    const std::string name = cell[0];
    const double fn = std::stod(cell[1]), xi = std::stod(cell[2]), v = std::stod(cell[3]), a = std::stod(cell[4]);
    const double T = std::stod(cell[5]), size = std::stod(cell[6]);
    SphereTestInput in;
    in.velocity_m_s = v;
    if (a > 0) in.acceleration_m_s2 = a;
    if (name.starts_with("table1_1") && name.find("perfect") == std::string::npos) in.lobing = {{3, 0.2e-6, 0.0}, {5, 0.1e-6, 0.7}};
    if (name.starts_with("table1_3")) in.lobing = {{3, 0.2e-6, 0.0}, {5, 0.1e-6, 0.7}};
    if (name.starts_with("slow40hz")) in.lobing = {{2, 0.5e-6, 0.3}, {7, 0.05e-6, 0.0}};
    const SphereTestResult r = sphere_test(probe_from_modal(fn, xi), in);
    EXPECT_NEAR(r.form_range_m, T, 2e-3 * T + 1e-11) << name;
    EXPECT_NEAR(r.size_error_m, size, 5e-4 * std::abs(size)) << name;
    ++cases;
  }
  EXPECT_EQ(cases, 4);
}

// A k = 1 "lobe" A u_x is the sphere moved by A along x (to first order in A/R): the fit must put the
// centre there and leave only the second-order residue A^2/(2R) in T. A stiff probe (2 kHz) scanning
// slowly, without the inertial input: its lag turns the pattern by 2 xi v/(w_n R) = 4e-4 rad and its start
// rings by at most (A v/R)/w_n = 6e-4 A, hence the tolerances of 2e-3 A.
TEST(SphereTest, FirstHarmonicOnlyMovesTheCentre) {
  SphereTestInput in;
  in.velocity_m_s = 0.1;
  in.inertial_gain = 0;
  const double A = 2e-6;
  in.lobing = {{1, A, 0.0}};
  const SphereTestResult r = sphere_test(probe_from_modal(2000, 0.3), in);
  EXPECT_NEAR(r.centre_m[0], A, 2e-3 * A);
  EXPECT_NEAR(r.centre_m[1], 0, 2e-3 * A);
  EXPECT_NEAR(r.centre_m[2], 0, 2e-3 * A);
  EXPECT_LT(r.form_range_m, A * A / 12.5e-3 + 2e-3 * A);
  EXPECT_NEAR(r.size_error_m, 0, 2e-3 * A);
}

// The plan: with a run-up, tau(v) = sum_p (v/a + L_p/v) is least at v* = sqrt(a sum L_p / n) (0.33 m/s
// here, below the 0.35 m/s limit); a generous MPE makes that the binding limit. A tight one makes T binding: the test at the planned velocity holds the
// MPE, and a test 3 % faster (an independent run) exceeds it.
TEST(SpherePlan, FastestTauForAnMpe) {
  const Probe p = probe_from_modal(40, 0.1);
  SphereTestInput in;
  in.acceleration_m_s2 = 2.0;
  in.lobing = {{2, 0.5e-6, 0.3}};
  SpherePlanInput plan;
  plan.min_velocity_m_s = 0.01;
  plan.max_velocity_m_s = 0.35;
  plan.grid_points = 6;
  plan.bisection_steps = 10;
  plan.mpe_m = 50e-6;
  const SpherePlanResult loose = plan_sphere_test(p, in, plan);
  ASSERT_EQ(loose.status, SpherePlanStatus::ok) << loose.message;
  const double R = 12.5e-3, rho = std::sqrt(R * R - 64e-6), L = 4 * pi * R + 2 * pi * rho;
  EXPECT_NEAR(loose.time_optimal_velocity_m_s, std::sqrt(2.0 * L / 4), 1e-12);
  EXPECT_EQ(loose.binding, "run_up");
  EXPECT_NEAR(loose.velocity_m_s, loose.time_optimal_velocity_m_s, 1e-15);
  EXPECT_NEAR(loose.test.time_s, 4 * loose.velocity_m_s / 2.0 + L / loose.velocity_m_s, 1e-9);
  // The run-up must fit the meridians' free half circle: v <= sqrt(2 a pi R) (0.125 m/s at 0.2 m/s^2), so a
  // higher machine limit is capped there rather than refused; v* = sqrt(a L/4) is always below that cap
  // (v*^2 = 0.054 a < v_cap^2 = 0.079 a), so v* binds.
  SphereTestInput slow_run_up = in;
  slow_run_up.acceleration_m_s2 = 0.2;
  plan.max_velocity_m_s = 0.5;
  const SpherePlanResult capped = plan_sphere_test(p, slow_run_up, plan);
  ASSERT_EQ(capped.status, SpherePlanStatus::ok) << capped.message;
  EXPECT_EQ(capped.binding, "run_up");
  EXPECT_NEAR(capped.velocity_m_s, std::sqrt(0.2 * L / 4), 1e-12);
  EXPECT_LT(capped.velocity_m_s, std::sqrt(2 * 0.2 * pi * R));
  plan.max_velocity_m_s = 0.35;

  plan.mpe_m = 2e-6;
  const SpherePlanResult tight = plan_sphere_test(p, in, plan);
  ASSERT_EQ(tight.status, SpherePlanStatus::ok) << tight.message;
  EXPECT_EQ(tight.binding, "mpe");
  EXPECT_LE(tight.test.form_range_m, 2e-6);
  SphereTestInput faster = in;
  faster.velocity_m_s = tight.velocity_m_s * 1.03;
  EXPECT_GT(sphere_test(p, faster).form_range_m, 2e-6);

  plan.mpe_m = 0.5e-6;  // below the sphere's own form range (about 1 um): infeasible at any velocity
  const SpherePlanResult none = plan_sphere_test(p, in, plan);
  EXPECT_EQ(none.status, SpherePlanStatus::infeasible);
  EXPECT_EQ(none.evaluations, 1);
}

TEST(SphereTest, InvalidInputNamesTheField) {
  const Probe p = probe_from_modal(160, 0.02);
  auto field_of = [&](SphereTestInput in) {
    try {
      (void)sphere_test(p, in);
    } catch (const InputError& e) {
      return e.parameter();
    }
    return std::string("(no error)");
  };
  SphereTestInput in;
  in.sphere_diameter_m = 0;
  EXPECT_EQ(field_of(in), "SphereTestInput.sphere_diameter_m");
  in = {};
  in.velocity_m_s = std::nan("");
  EXPECT_EQ(field_of(in), "SphereTestInput.velocity_m_s");
  in = {};
  in.lobing = {{0, 1e-6, 0}};
  EXPECT_EQ(field_of(in), "SphereTestInput.lobing[0].order");
  in = {};
  in.paths[2].scan_direction = {0, 0, 2};
  EXPECT_EQ(field_of(in), "SphereTestInput.paths[2].scan_direction");
  in = {};
  in.paths[1].height_m = 13e-3;
  EXPECT_EQ(field_of(in), "SphereTestInput.paths[1].height_m");
  in = {};
  in.acceleration_m_s2 = 0.05;  // run-up 0.1 m: longer than a meridian's free half circle (39 mm)
  EXPECT_EQ(field_of(in), "SphereTestInput.acceleration_m_s2");
}

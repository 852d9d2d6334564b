// Bounded work (issue 15, item 4): each request that would allocate beyond WorkLimits or loop without
// end is refused before the work, by an InputError that names the field, gives the estimate and says
// how to shrink it; what stays allowed still computes the right answer.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <numbers>
#include <vector>

#include "reference/odeint_reference.hpp"
#include "scanbound/analysis.hpp"
#include "scanbound/budget.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/io.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/x3p.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using namespace scanbound;
using scanbound::test::expect_input_error;

TEST(BoundedWork, FilesThatAreNotRegularOrTooLargeAreRefusedBeforeReading) {
  expect_input_error([] { (void)read_csv("/dev/zero"); }, {"file '/dev/zero'", "not a regular file"});
  expect_input_error([] { (void)load_probe_file("/dev/zero"); }, {"probe '/dev/zero'", "not a regular file"});
  expect_input_error([] { (void)read_x3p("/dev/zero"); }, {"file '/dev/zero'", "not a regular file"});
  // A sparse file of 1.5 GB (no disk used): refused by its size, with both sizes in the message.
  const auto dir = scanbound::test::temp_dir("bounded-work");
  const auto big = dir / "big.csv";
  { std::ofstream(big) << "x_mm,z_um\n"; }
  fs::resize_file(big, 1'500'000'000);
  expect_input_error([&] { (void)read_csv(big.string()); }, {"is 1.5 GB", "larger than the 1 GB"});
  const auto big_x3p = dir / "big.x3p";  // an X3P is read whole too
  { std::ofstream(big_x3p) << "PK"; }
  fs::resize_file(big_x3p, 1'500'000'000);  // sparse, as above
  expect_input_error([&] { (void)parse_surface_spec(big_x3p.string()); }, {"is 1.5 GB", "larger than the 1 GB"});
  fs::remove(big_x3p);
  fs::remove(big);
  // A small limit reads nothing larger.
  scanbound::test::write_text(dir / "small.csv", "x_mm,z_um\n0,1\n1,2\n");
  EXPECT_EQ(read_text_file((dir / "small.csv").string(), "file").size(), 18u);
  expect_input_error([&] { (void)read_text_file((dir / "small.csv").string(), "file", 10); }, {"is 18 B", "10 B"});
}

TEST(BoundedWork, SimulationSeriesBeyondTheMemoryLimitAreRefusedWithTheStepThatFits) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = sine_surface(40e-6, 2e-3, 0, 10e-3);
  const Motion m = uniform_motion(0.03);
  SimulationOptions opt;
  opt.time_step_s = 6.9e-9;  // 10 mm at 30 mm/s: 4.83e7 samples, 64 bytes each = 3.09 GB
  expect_input_error([&] { (void)simulate(p, s, m, opt); },
                     {"SimulationOptions.time_step_s", "about 3.09 GB", "limit 2 GB", "at least 10.67 ns"});
  // The step the message names fits: 1/3 s / 10.67 ns * 64 B <= 2 GB (checked without simulating 31e6
  // samples: the limit is lowered in proportion instead).
  opt.time_step_s = 1e-5;  // 33334 samples, 2.13 MB
  opt.limits.max_memory_bytes = 2.2e6;
  EXPECT_NO_THROW((void)simulate(p, s, m, opt));
  opt.limits.max_memory_bytes = 2.0e6;
  expect_input_error([&] { (void)simulate(p, s, m, opt); }, {"about 2.13 MB", "limit 2 MB"});
}

TEST(BoundedWork, CurvePointsAndPlanGridBeyondTheMemoryLimitAreRefused) {
  const Probe p = builtin_probe("paper-table1");
  CurveInput c;
  c.points = 100'000'000;
  const double bytes = 1e8 * sizeof(CurvePoint);
  expect_input_error([&] { (void)velocity_amplitude_curve(p, c); },
                     {"CurveInput.points '100000000'", fmt::format("about {:.3g} GB", bytes / 1e9),
                      "CurveInput.points <= " + std::to_string(static_cast<long long>(2e9 / sizeof(CurvePoint)))});
  PlanInput in;
  in.grid_points = 100'000'000;
  expect_input_error([&] { (void)plan_scan(p, parse_surface_spec("paper-arc"), in); },
                     {"PlanInput.grid_points '100000000'", "about 25.6 GB", "PlanInput.grid_points <= 7812500"});
}

TEST(BoundedWork, AJerkLimitTooSmallToScanIsRefusedWithTheSmallestThatIs) {
  // Rest to rest over L under |jerk| <= j alone takes t_min = 4 (L / (2 j))^(1/3); verified at steps
  // T_n / 100, streamed (no memory of the run's size), so WorkLimits.max_evaluations steps cover
  // t_max = max_evaluations T_n / 100, and j >= 32 L / t_max^3 (2 j (t_max/4)^3 = L).
  const Probe p = builtin_probe("paper-table1");
  const double L = 90e-3, Tn = 2 * std::numbers::pi / p.natural_frequency_rad_s;
  const double t_max = 2e10 * Tn / 100, j_min = 32 * L / (t_max * t_max * t_max);
  PlanInput in;
  in.max_jerk_m_s3 = 4.9e-324;
  expect_input_error([&] { (void)plan_scan(p, parse_surface_spec("paper-arc"), in); },
                     {"PlanInput.max_jerk_m_s3", "unbounded verification steps", "at least " + format_quantity(j_min, Quantity::jerk)});
  in.max_jerk_m_s3 = j_min / 2;  // a finite scan, still too long to verify: t_min * 2^(1/3)
  expect_input_error([&] { (void)plan_scan(p, parse_surface_spec("paper-arc"), in); },
                     {"takes at least " + format_quantity(4 * std::cbrt(L / (2 * *in.max_jerk_m_s3)), Quantity::time)});
}

// The verification streams: a slow scan whose 64-byte-per-sample series would have needed more than
// the memory limit (the estimate before session 9) is not refused, only one whose steps exceed
// max_evaluations. paper-arc (90 mm) at v_max = 1 mm/s takes >= 90 s: 1.44e6 steps of T_n/100; the
// old estimate, 92 MB, refused it under a 50 MB limit. A limit of 1e6 evaluations refuses it, naming
// the smallest v_max that fits: L / (1e6 T_n / 100).
TEST(BoundedWork, ASlowScanIsBoundedByItsVerificationStepsNotBySeriesMemory) {
  const Probe p = builtin_probe("paper-table1");
  const double L = 90e-3, Tn = 2 * std::numbers::pi / p.natural_frequency_rad_s;
  PlanInput in;
  in.max_velocity_m_s = 1e-3;
  in.limits.max_memory_bytes = 50e6;
  in.max_iterations = 1;
  in.baselines = false;
  in.grid_points = 2001;
  EXPECT_NO_THROW((void)plan_scan(p, parse_surface_spec("paper-arc"), in));
  in.limits.max_evaluations = 1e6;
  expect_input_error([&] { (void)plan_scan(p, parse_surface_spec("paper-arc"), in); },
                     {"PlanInput.max_velocity_m_s", fmt::format("about {:.3g} verification steps", L / 1e-3 / (Tn / 100)),
                      "at least " + format_quantity(L / (1e6 * Tn / 100), Quantity::velocity)});
}

TEST(BoundedWork, TheSweepCountsItsStepsBeforeSimulating) {
  const Probe p = builtin_probe("paper-table1");
  SweepInput in;
  in.amplitude_m = 1e-6;
  in.velocities_m_s = {0.01, 0.02, 0.03};
  in.limits.max_evaluations = 1000;  // far below periods * 200 per velocity
  expect_input_error([&] { (void)spectrum_sweep(p, in); }, {"SweepInput.velocities_m_s '3 velocities'", "simulation steps"});
}

// The transient-included maxima sample only the decay of the start-up and take the steady state's
// closed-form maxima for the rest (so a slow scan's long period costs nothing). Against Boost.Odeint
// integrating the same start from rest over the whole window.
TEST(BoundedWork, TransientMaximaWithTheSteadyRemainderMatchAnIndependentIntegration) {
  const Probe p = probe_from_modal(100, 0.3);  // sigma = 188/s: decayed (30/sigma) after 0.16 s
  const double wn = p.natural_frequency_rad_s, A = 1e-6, l = 1e-3;
  for (double v : {0.004, 0.01}) {             // periods of 0.25 s and 0.1 s, 6 of them: T > 30/sigma
    const int periods = 6;
    const TransientMax tm = transient_max(p, A, l, v, periods);
    const double w = 2 * std::numbers::pi * v / l, T = periods * l / v;
    std::vector<double> times;
    for (double t = 0; t <= T; t += 2e-5) times.push_back(t);
    scanbound::test::OdeintSettings set;
    set.scale = A;
    const auto y = scanbound::test::odeint_response(wn, 0.3, [&](double t) { return A * std::sin(w * t); }, times, {}, 0, 0, set);
    double ymax = -1, form = 0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      ymax = std::max(ymax, y[k]);
      form = std::max(form, std::fabs(y[k] - A * std::sin(w * times[k])));
    }
    EXPECT_NEAR(tm.max_indicated_m, ymax, 1e-5 * A) << v;
    EXPECT_NEAR(tm.form_deviation_m, form, 1e-3 * form) << v;
  }
  // A probe too lightly damped to sample its decay is refused with the figure.
  expect_input_error([] { (void)transient_max(probe_from_modal(1000, 1e-6), 1e-6, 1e-3, 1e-6, 10); },
                     {"velocity_m_s", "closed-form samples", "xi = 1e-06"});
}

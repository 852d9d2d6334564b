// Results checked finite before they are reported (finite.hpp): valid inputs whose double-precision
// arithmetic overflows give NonFiniteResult naming the result and the inputs, never a NaN value.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "scanbound/deviation.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "support.hpp"

using namespace scanbound;

TEST(Finite, RequireFiniteResultThrowsForNaNAndInfinitiesOnly) {
  int described = 0;
  auto inputs = [&] {
    ++described;
    return std::string("X.a = 1");
  };
  for (double v : {0.0, -0.0, 1e-320, -1e308, std::numeric_limits<double>::max()}) require_finite_result(v, "R.v", inputs);
  EXPECT_EQ(described, 0) << "the inputs are formatted only for the message";
  for (double v : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    try {
      require_finite_result(v, "R.v", inputs);
      ADD_FAILURE() << v << " passed";
    } catch (const NonFiniteResult& e) {
      EXPECT_EQ(e.parameter(), "R.v");
      EXPECT_EQ(e.value(), format_value(v));
      EXPECT_NE(e.rule().find("is not finite"), std::string::npos);
      EXPECT_NE(e.rule().find("X.a = 1"), std::string::npos);
    }
  }
  EXPECT_EQ(described, 3);
}

// |H(j w)| = 1/sqrt((1 - r^2)^2 + (2 xi r)^2) with r = 2 pi (v/l)/w_n: at l = 1e-300 m, r ~ 1e295 and
// r^2 overflows, |H| = 0 and the form deviation's ratio is inf/inf. A = 1e307 m then gives an amplitude
// deviation 0 - A, finite, but the form and form-lag deviations are NaN: an error naming the point.
TEST(Finite, CurveWhoseArithmeticOverflowsIsAnErrorNamingTheInputs) {
  CurveInput in;
  in.amplitude_m = 1e307;
  in.spacing_m = 1e-300;
  in.velocity_min_m_s = 2e-3;
  in.velocity_max_m_s = 0.6;
  in.points = 10;
  in.tolerance_m = 1e-6;
  const Probe p = builtin_probe("paper-table1");
  try {
    (void)velocity_amplitude_curve(p, in);
    ADD_FAILURE() << "no error";
  } catch (const NonFiniteResult& e) {
    EXPECT_TRUE(e.parameter().starts_with("CurvePoint.")) << e.what();
    EXPECT_TRUE(e.value().find("nan") != std::string::npos || e.value().find("inf") != std::string::npos) << e.what();
    EXPECT_NE(e.rule().find("CurveInput.amplitude_m"), std::string::npos) << e.what();
    EXPECT_NE(e.rule().find("CurveInput.spacing_m"), std::string::npos) << e.what();
  }
  // The same curve at the paper's scale is finite and unchanged by the check: A|H| at v/l = 1 Hz with
  // |H| = 1/sqrt((1 - r^2)^2 + (2 xi r)^2), r = 1 Hz / f_n, f_n = sqrt(k_sp/J)/(2 pi) of Table 1.
  in.amplitude_m = 40e-6;
  in.spacing_m = 2e-3;
  const CurveResult r = velocity_amplitude_curve(p, in);
  const double fn = std::sqrt(22.234 / 2.2e-5) / (2 * 3.141592653589793);
  const double rr = 1.0 / fn, H = 1 / std::sqrt(std::pow(1 - rr * rr, 2) + std::pow(2 * 0.02 * rr, 2));
  EXPECT_NEAR(r.points.front().amplitude_m, 40e-6 * H, 1e-15);
}

// A sine of 1e200 m: z and z_m are finite, e ~ 1e198 m, e^2 overflows, so the mean square deviation
// (and the RMS reported) is infinite: an error, not an "inf" value.
TEST(Finite, SimulationWhoseDeviationOverflowsIsAnError) {
  const Probe p = builtin_probe("paper-table1");
  SimulationOptions opt;
  opt.length_m = 4e-3;
  try {
    (void)simulate(p, sine_surface(1e200, 2e-3), uniform_motion(0.03), opt);
    ADD_FAILURE() << "no error";
  } catch (const NonFiniteResult& e) {
    EXPECT_EQ(e.parameter(), "SimulationResult.rms_deviation_m") << e.what();
    EXPECT_EQ(e.value(), "inf");
    EXPECT_NE(e.rule().find("sine"), std::string::npos) << e.what();
  }
  // At 1e100 m everything is finite: the deviation scales with the amplitude (the model is linear), so
  // it is 1e100 / 40e-6 times that of the 40 um sine.
  const auto big = simulate(p, sine_surface(1e100, 2e-3), uniform_motion(0.03), opt);
  const auto small = simulate(p, sine_surface(40e-6, 2e-3), uniform_motion(0.03), opt);
  EXPECT_NEAR(big.rms_deviation_m / small.rms_deviation_m / (1e100 / 40e-6), 1, 1e-9);
}

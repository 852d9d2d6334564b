// curve --coverage through the program (docs/bounds.md): the bound keys, the bound against the corners of
// the example probe's box (far below resonance it is a corner), the allowable velocity under it, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "support.hpp"

using scanbound::test::run_cli;
using scanbound::test::run_json;

// examples/data/probe-modal.toml: f_n = 144 Hz, u = 0.5 Hz; xi = 0.0225, u = 0.001. At k = 2 the box is
// [143, 145] Hz x [0.0205, 0.0245].
TEST(CliCurve, CoverageAddsTheBoundKeys) {
  const std::string probe = scanbound::test::source_path("examples/data/probe-modal.toml");
  const auto j = run_json("--probe '" + probe + "' curve --spacing 2mm --amplitude 40um --velocities 2mm/s:100mm/s --points 5 "
                          "--coverage 2 --json");
  EXPECT_EQ(j["coverage"].get<double>(), 2);
  EXPECT_NEAR(j["natural_frequency_range_hz"][0].get<double>(), 143, 1e-9);
  EXPECT_NEAR(j["damping_ratio_range"][1].get<double>(), 0.0245, 1e-12);
  ASSERT_EQ(j["points"].size(), 5u);
  for (const auto& pt : j["points"]) {
    const double w = 2 * std::numbers::pi * pt["frequency_hz"].get<double>();
    double corner = 0;  // A | |H| - 1 | at the corners, H from complex arithmetic
    for (double fn : {143.0, 145.0})
      for (double xi : {0.0205, 0.0245}) {
        const double wn = 2 * std::numbers::pi * fn;
        const std::complex<double> H = wn * wn / std::complex<double>(wn * wn - w * w, 2 * xi * wn * w);
        corner = std::max(corner, 40e-6 * std::abs(std::abs(H) - 1));
      }
    EXPECT_NEAR(pt["deviation_bound_m"].get<double>(), corner, 1e-12 * corner + 1e-20);  // f <= 50 Hz: a corner
    EXPECT_TRUE(pt["deviation_bound_at_corner"].get<bool>());
    EXPECT_GE(pt["deviation_bound_m"].get<double>(), std::abs(pt["amplitude_deviation_m"].get<double>()));
  }
  EXPECT_LT(j["allowable_velocity_bound_m_s"].get<double>(), j["allowable_velocity_m_s"].get<double>());
  EXPECT_EQ(j["allowable_bound_status"], "ok");
}

TEST(CliCurve, CoverageBadInput) {
  auto r = run_cli("--probe paper-table1 curve --spacing 2mm --amplitude 40um --coverage 2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--probe"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("uncertaint"), std::string::npos) << r.err;
  const std::string probe = scanbound::test::source_path("examples/data/probe-modal.toml");
  for (const char* k : {"abc", "0", "-1", "nan"}) {
    r = run_cli("--probe '" + probe + "' curve --spacing 2mm --amplitude 40um --coverage " + k);
    EXPECT_EQ(r.exit_code, 2) << k << r.err;
    EXPECT_NE(r.err.find("--coverage"), std::string::npos) << r.err;
  }
  r = run_cli("--probe '" + probe + "' curve --spacing 2mm --amplitude 40um --coverage 30");  // xi - 30 u < 0
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--coverage"), std::string::npos) << r.err;
}

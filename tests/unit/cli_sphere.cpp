// scanbound sphere through the program: JSON keys, the 0.79 um closed form, the sweep CSV, the plan's
// exit codes, bad input (exit 2 naming the flag, nothing written).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "support.hpp"

using scanbound::test::run_cli;
using scanbound::test::run_json;
namespace fs = std::filesystem;

// a_n = v^2/R = 0.8 m/s^2; the indicated radius grows by a_n/w_n^2 (paper-table1: w_n = 1005.30 rad/s).
TEST(CliSphere, JsonKeysAndTheInertialSizeError) {
  const auto j = run_json("--probe paper-table1 sphere --velocity 100mm/s --json");
  const double wn = std::sqrt(22.234 / 2.2e-5);
  ASSERT_TRUE(j.contains("form_range_m"));
  EXPECT_NEAR(j["size_error_m"].get<double>(), 2 * 0.8 / (wn * wn), 1e-12);
  EXPECT_NEAR(j["radius_error_m"].get<double>(), 0.79e-6, 0.005e-6);
  EXPECT_LT(j["form_range_m"].get<double>(), 1e-12);
  const double R = 12.5e-3, rho = std::sqrt(R * R - 64e-6);
  EXPECT_NEAR(j["time_s"].get<double>(), (4 * std::numbers::pi * R + 2 * std::numbers::pi * rho) / 0.1, 1e-9);
  ASSERT_EQ(j["paths"].size(), 4u);
  EXPECT_EQ(j["paths"][0]["name"], "equator");
  for (const char* k : {"circle_radius_m", "scanned_length_m", "run_up_length_m", "time_s", "normal_acceleration_m_s2",
                        "form_range_m", "min_radial_deviation_m", "max_radial_deviation_m"})
    EXPECT_TRUE(j["paths"][1].contains(k)) << k;
  EXPECT_TRUE(j["acceleration_m_s2"].is_null());
}

// The sweep: size error 2 v^2/(R w_n^2) at each velocity (perfect sphere, no run-up), and its CSV.
TEST(CliSphere, VelocitySweepAndCsv) {
  const auto dir = scanbound::test::temp_dir("cli-sphere");
  const auto csv = dir / "sweep.csv";
  const auto j = run_json("--probe paper-table1 sphere --velocities 50mm/s,100mm/s,200mm/s --json -o " + csv.string());
  const double wn = std::sqrt(22.234 / 2.2e-5);
  ASSERT_EQ(j["sweep"].size(), 3u);
  const double v[] = {0.05, 0.1, 0.2};
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(j["sweep"][i]["size_error_m"].get<double>(), 2 * v[i] * v[i] / (12.5e-3 * wn * wn), 1e-12);
  const std::string text = scanbound::test::read_file(csv);
  EXPECT_TRUE(text.starts_with("velocity_m_s,form_range_m,size_error_m,time_s")) << text.substr(0, 80);
}

TEST(CliSphere, PlanStatusAndExitCodes) {
  // Perfect sphere, T = 0 at every velocity: the machine's limit binds.
  auto j = run_json("--probe paper-table1 sphere --mpe 1um --max-velocity 200mm/s --min-velocity 50mm/s --json");
  EXPECT_EQ(j["plan"]["status"], "ok");
  EXPECT_EQ(j["plan"]["binding"], "max_velocity");
  EXPECT_NEAR(j["plan"]["velocity_m_s"].get<double>(), 0.2, 1e-12);
  // A lobed sphere whose own range (0.4 um on the equator) exceeds the MPE: infeasible, exit 3.
  j = run_json("--probe paper-table1 sphere --lobing 3:0.2um --mpe 0.1um --min-velocity 50mm/s --json", 3);
  EXPECT_EQ(j["plan"]["status"], "infeasible");
}

TEST(CliSphere, BadInputNamesTheFlagAndWritesNothing) {
  const auto dir = scanbound::test::temp_dir("cli-sphere-bad");
  const auto out = dir / "never.csv";
  struct Case {
    std::string args, flag;
  } cases[] = {{"sphere --velocity 100", "--velocity"},
               {"sphere --velocity 0mm/s", "--velocity"},
               {"sphere --lobing 3", "--lobing"},
               {"sphere --lobing x:1um", "--lobing"},
               {"sphere --lobing 0:1um", "--lobing"},
               {"sphere --diameter -3mm", "--diameter"},
               {"sphere --acceleration 10mm/s^2", "--acceleration"},
               {"sphere --velocities 10mm/s,abc", "--velocities"},
               {"sphere --mpe 0um", "--mpe"},
               {"sphere --mpe 1um --min-velocity 1m/s", "--min-velocity"},
               {"sphere --plot x.svg", "--plot"}};
  for (const auto& c : cases) {
    const auto r = run_cli(c.args + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

// Session 11 (reuse): the program's heap (cli/main.cpp tune_malloc: grown 256 MiB at once, advised for
// huge pages, one arena for every thread) and the plan's set-up without second copies and checks give
// the plan of the library on a default heap (this test process), to the bit, and a bad profile still
// gets its message, exit 2 and no output file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "scanbound/json.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"
#include "support.hpp"

namespace {

using scanbound::test::quote;
using scanbound::test::run_cli;

TEST(CliPlanReuse, PlanOnTheProgramsHeapIsTheLibraryPlanToTheBit) {
  const std::string path = scanbound::test::source_path("tests/reference/noisy_plan/noisy_profile.csv");
  scanbound::PlanInput in;
  in.tolerance_m = 0.5e-6;
  in.max_velocity_m_s = 0.2;
  in.max_acceleration_m_s2 = 5;
  in.threads = 2;
  const scanbound::PlanResult lib =
      scanbound::plan_scan(scanbound::builtin_probe("paper-table1"), scanbound::load_surface_csv(path), in);
  ASSERT_EQ(lib.status, scanbound::PlanStatus::ok) << lib.message;
  const nlohmann::json want = lib;
  for (const char* threads : {"1", "2"}) {
    const auto r = run_cli(std::string("--threads ") + threads + " plan --surface " + quote(path) +
                           " --tolerance 0.5um --max-velocity 200mm/s --max-acceleration 5m/s^2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json got = nlohmann::json::parse(r.out);
    for (const char* k : {"status", "plan_source", "scan_time_s", "max_deviation_m", "max_deviation_position_m",
                          "iterations", "knots", "cutoff_m", "verification_time_step_s", "baselines", "segments"})
      EXPECT_EQ(got[k], want[k]) << k << " on " << threads << " thread(s)";
  }
}

TEST(CliPlanReuse, BadProfileStillGetsItsMessageAndNoOutput) {
  const auto dir = scanbound::test::temp_dir("cli_plan_reuse");
  const auto out = dir / "plan.csv";
  struct Case {
    const char* name;
    const char* text;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      // x not increasing: checked once, under the column's name.
      {"back.csv", "x_mm,z_um\n0,0\n0.001,0.1\n0.003,0.2\n0.002,0.1\n0.004,0\n",
       {"column x", "2e-06 after 3e-06", "at row 4 is not strictly increasing"}},
      {"repeated.csv", "x_um,z_um\n0,0\n1,0.1\n1,0.2\n2,0.1\n", {"column x", "at row 3 is not strictly increasing"}},
      {"one.csv", "x_mm,z_um\n0,0\n", {"1 row(s)", "must have at least 2 rows of samples"}},
      {"nan.csv", "x_mm,z_um\n0,0\n0.001,nan\n0.002,0\n", {"nan", "cell is not finite"}},
  };
  for (const auto& c : cases) {
    const auto file = dir / c.name;
    scanbound::test::write_text(file, c.text);
    std::filesystem::remove(out);
    const auto r = run_cli("plan --surface " + quote(file) + " --tolerance 0.5um -o " + quote(out));
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    for (const auto& f : c.fragments) EXPECT_NE(r.err.find(f), std::string::npos) << c.name << ": '" << f << "' in " << r.err;
    EXPECT_NE(r.err.find(c.name), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
}

}  // namespace

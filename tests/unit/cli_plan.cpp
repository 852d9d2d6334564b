// scanbound plan through the CLI: default run, JSON keys, CSV, replay through simulate, errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support.hpp"

using scanbound::test::run_cli;
namespace fs = std::filesystem;

TEST(CliPlan, DefaultPlansPaperArcAndPrintsSummary) {
  const auto r = run_cli("plan");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"paper-arc", "scan time", "verified max deviation", "constant velocity", "paper's strategy",
                        "paper as published", "faster", "binding constraint"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST(CliPlan, JsonKeysCsvAndReplayAgree) {
  const auto dir = scanbound::test::temp_dir("cli-plan");
  const auto csv = (dir / "plan.csv").string();
  const auto r = run_cli("plan --json -o '" + csv + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"status", "scan_time_s", "max_deviation_m", "max_deviation_position_m", "tolerance_m",
                        "iterations", "cutoff_m", "baselines", "segments"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["status"], "ok");
  EXPECT_DOUBLE_EQ(j["tolerance_m"].get<double>(), 0.08e-6);
  EXPECT_LE(j["max_deviation_m"].get<double>(), 0.08e-6);
  for (const char* b : {"constant_velocity", "paper_strategy", "paper_as_published"}) {
    ASSERT_TRUE(j["baselines"].contains(b)) << b;
    EXPECT_GT(j["baselines"][b]["scan_time_s"].get<double>(), j["scan_time_s"].get<double>()) << b;
    EXPECT_TRUE(j["baselines"][b].contains("max_deviation_m"));
  }
  EXPECT_TRUE(j["baselines"]["constant_velocity"].contains("velocity_m_s"));
  ASSERT_FALSE(j["segments"].empty());
  for (const auto& s : j["segments"]) {
    const std::string b = s["binding"];
    EXPECT_TRUE(b == "tolerance" || b == "velocity" || b == "acceleration" || b == "jerk") << b;
    EXPECT_LT(s["from_m"].get<double>(), s["to_m"].get<double>());
  }
  // CSV header with units
  std::ifstream f(csv);
  std::string header;
  while (std::getline(f, header) && header.starts_with("#")) {}  // comment lines: what the plan was made for
  EXPECT_EQ(header, "x_m,t_s,v_m_s,a_m_s2,e_m");
  // Replay: simulate reads the plan and reproduces the verified deviation and time.
  const auto s = run_cli("simulate --surface paper-arc --motion 'plan:" + csv + "' --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_NEAR(js["max_abs_deviation_m"].get<double>(), j["max_deviation_m"].get<double>(), 1e-6 * 0.08e-6);
  EXPECT_NEAR(js["duration_s"].get<double>(), j["scan_time_s"].get<double>(), 1e-9);
}

TEST(CliPlan, JerkLimitedPlanKeysAndReplay) {
  const auto dir = scanbound::test::temp_dir("cli-plan-jerk");
  const auto csv = (dir / "plan.csv").string();
  const auto r = run_cli("plan --max-jerk 20m/s^3 --json -o '" + csv + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok") << j["message"];
  EXPECT_DOUBLE_EQ(j["max_jerk_m_s3"].get<double>(), 20.0);
  EXPECT_LE(j["plan_max_jerk_m_s3"].get<double>(), 20.0 * (1 + 1e-9));
  EXPECT_GT(j["jerk_window_s"].get<double>(), 0.0);
  bool jerk = false;
  for (const auto& sg : j["segments"]) jerk |= sg["binding"] == "jerk";
  EXPECT_TRUE(jerk);
  const auto s = run_cli("simulate --surface paper-arc --motion 'plan:" + csv + "' --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_NEAR(js["max_abs_deviation_m"].get<double>(), j["max_deviation_m"].get<double>(), 1e-6 * 0.08e-6);
  // A jerk-limited plan runs from rest to rest.
  const auto bad = run_cli("plan --max-jerk 20m/s^3 --start-velocity 10mm/s -o '" + (dir / "bad.csv").string() + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("max-jerk"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad.csv"));
}

TEST(CliPlan, SampledProfileReportsCutoffAndReplaysOnFilteredProfile) {
  const auto dir = scanbound::test::temp_dir("cli-plan-sampled");
  std::string text = "x_mm,z_um\n";
  for (int i = 0; i <= 4000; ++i) {
    const double x = i * 0.002;  // mm
    text += std::to_string(x) + "," + std::to_string(20 * std::sin(2 * 3.141592653589793 * x / 3.0) + ((i * 7919) % 13 - 6) * 0.002) + "\n";
  }
  scanbound::test::write_text(dir / "p.csv", text);
  const auto plan = (dir / "plan.csv").string(), filt = (dir / "f.csv").string();
  const auto r = run_cli("plan --surface '" + (dir / "p.csv").string() + "' --tolerance 0.1um --json --no-baselines -o '" +
                         plan + "' --filtered-output '" + filt + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["cutoff_m"].get<double>(), 0.25e-3);
  EXPECT_NE(j["reference"].get<std::string>().find("Gaussian"), std::string::npos);
  const auto s = run_cli("simulate --surface '" + filt + "' --motion 'plan:" + plan + "' --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_NEAR(js["max_abs_deviation_m"].get<double>(), j["max_deviation_m"].get<double>(), 1e-3 * 0.1e-6);
}

TEST(CliPlan, InfeasibleIsStatusExit3WithLocationAndNoFile) {
  const auto dir = scanbound::test::temp_dir("cli-plan-infeasible");
  const auto plan = (dir / "plan.csv").string();
  const auto r = run_cli("plan --min-velocity 150mm/s --json -o '" + plan + "'");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "infeasible");
  EXPECT_GT(j["infeasible_position_m"].get<double>(), 0.03);
  EXPECT_GT(j["smallest_deviation_m"].get<double>(), 0.08e-6);
  EXPECT_FALSE(fs::exists(plan));
}

TEST(CliPlan, BadInputExit2NoPartialFile) {
  const auto dir = scanbound::test::temp_dir("cli-plan-bad");
  const auto plan = (dir / "plan.csv").string();
  scanbound::test::write_text(dir / "one.csv", "x_mm,z_um\n0,0\n");
  scanbound::test::write_text(dir / "short.csv", "x_mm,z_um\n0,0\n0.1,0\n0.2,0\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--tolerance 0um", "--tolerance"},
      {"--tolerance -1um", "--tolerance"},
      {"--max-velocity 0mm/s", "--max-velocity"},
      {"--max-velocity 10mm/s --min-velocity 20mm/s", "--max-velocity"},
      {"--max-acceleration 0mm/s^2", "--max-acceleration"},
      {"--start-velocity 300mm/s", "--start-velocity"},
      {"--end-velocity 300mm/s", "--end-velocity"},
      {"--surface '" + (dir / "short.csv").string() + "' --cutoff 1mm", "--cutoff"},
      {"--surface '" + (dir / "one.csv").string() + "'", "2"},
      {"--tolerance 0.08", "--tolerance"},
  };
  for (const auto& [args, word] : cases) {
    const auto r = run_cli("plan " + args + " -o '" + plan + "'");
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(word), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(plan)) << args;
  }
  const auto r = run_cli("plan -o /nonexistent/dir/plan.csv");
  EXPECT_EQ(r.exit_code, 2);
}

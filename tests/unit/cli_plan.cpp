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

// A sampled profile is planned on its mean line and verified on the samples as given: the replay on
// the raw CSV reproduces the verified deviation. --verify-against mean-line keeps the old check,
// labelled, and replays on the filtered profile.
TEST(CliPlan, SampledProfileIsVerifiedOnTheRawSamplesOrTheMeanLineWhenAsked) {
  const auto dir = scanbound::test::temp_dir("cli-plan-sampled");
  std::string text = "x_mm,z_um\n";
  for (int i = 0; i <= 4000; ++i) {
    const double x = i * 0.002;  // mm
    text += std::to_string(x) + "," + std::to_string(20 * std::sin(2 * 3.141592653589793 * x / 3.0) + ((i * 7919) % 13 - 6) * 0.002) + "\n";
  }
  scanbound::test::write_text(dir / "p.csv", text);
  const auto plan = (dir / "plan.csv").string(), filt = (dir / "f.csv").string();
  const auto raw = (dir / "p.csv").string();
  const auto r = run_cli("plan --surface '" + raw + "' --tolerance 0.1um --json --no-baselines -o '" + plan + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["cutoff_m"].get<double>(), 0.25e-3);
  EXPECT_EQ(j["verified_against"], "profile");
  EXPECT_NE(j["reference"].get<std::string>().find("as given"), std::string::npos) << j["reference"];
  EXPECT_LE(j["max_deviation_m"].get<double>(), 0.1e-6);
  // Verified from sample to sample, no step longer than T_n/100 (paper-table1: f_n = 160 Hz).
  EXPECT_EQ(j["verification_at_samples"], true);
  EXPECT_GT(j["verification_time_step_s"].get<double>(), 0.0);
  EXPECT_LE(j["verification_time_step_s"].get<double>(), 1.0 / 160 / 100 * (1 + 1e-12));
  // An independent stepping: the engine's uniform replay at 3 us, a travel of under 1/16 of the 2 um
  // sample interval at the plan's top speed (the verification's stepping until session 8).
  const auto s = run_cli("simulate --surface '" + raw + "' --motion 'plan:" + plan + "' --time-step 3us --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_NEAR(js["max_abs_deviation_m"].get<double>(), j["max_deviation_m"].get<double>(), 0.01 * 0.1e-6);
  // The verification's own stepping, replayed: the verified figure.
  const auto sa = run_cli("simulate --surface '" + raw + "' --motion 'plan:" + plan + "' --step-at-samples --json");
  ASSERT_EQ(sa.exit_code, 0) << sa.err;
  EXPECT_NEAR(nlohmann::json::parse(sa.out)["max_abs_deviation_m"].get<double>(), j["max_deviation_m"].get<double>(),
              1e-9 * 0.1e-6);

  const auto m = run_cli("plan --surface '" + raw + "' --tolerance 0.1um --json --no-baselines --verify-against mean-line -o '" +
                         plan + "' --filtered-output '" + filt + "'");
  ASSERT_EQ(m.exit_code, 0) << m.err << m.out;
  const auto jm = nlohmann::json::parse(m.out);
  EXPECT_EQ(jm["verified_against"], "mean-line");
  EXPECT_EQ(jm["verification_at_samples"], false);  // the smoothed profile: uniform steps
  EXPECT_NE(jm["reference"].get<std::string>().find("not the profile the probe meets"), std::string::npos);
  const auto sm = run_cli("simulate --surface '" + filt + "' --motion 'plan:" + plan + "' --json");
  ASSERT_EQ(sm.exit_code, 0) << sm.err;
  EXPECT_NEAR(nlohmann::json::parse(sm.out)["max_abs_deviation_m"].get<double>(), jm["max_deviation_m"].get<double>(), 1e-3 * 0.1e-6);
}

// A step with and without the stylus tip; the status text names the returned motion; a baseline
// over the tolerance reads `exceeds`; a slower baseline comparison reads "slower".
TEST(CliPlan, TipRadiusStatusTextAndBaselineStatus) {
  const std::string step = scanbound::test::source_path("tests/reference/plan_profiles/step-10um.csv");
  const auto r = run_cli("plan --surface '" + step + "' --tolerance 0.5um");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.out.find("steps by about 10 µm at x = 3.998 mm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--tip-radius"), std::string::npos) << r.out;
  const auto t = run_cli("plan --surface '" + step + "' --tolerance 0.5um --tip-radius 1.5mm --json --no-baselines");
  ASSERT_EQ(t.exit_code, 0) << t.err << t.out;
  const auto jt = nlohmann::json::parse(t.out);
  EXPECT_EQ(jt["verified_against"], "tip-envelope");
  EXPECT_DOUBLE_EQ(jt["tip_radius_m"].get<double>(), 1.5e-3);
  EXPECT_EQ(jt["plan_source"], "TOPP-RA plan");
  // the probe file's tip_radius does the same
  const auto dir = scanbound::test::temp_dir("cli-plan-tip");
  scanbound::test::write_text(dir / "p.toml", R"(tip_radius = "1.5mm"
[modal]
natural_frequency = "160Hz"
damping_ratio = 0.02
)");
  const auto f = run_cli("plan --probe '" + (dir / "p.toml").string() + "' --surface '" + step + "' --tolerance 0.5um --json --no-baselines");
  ASSERT_EQ(f.exit_code, 0) << f.err << f.out;
  EXPECT_EQ(nlohmann::json::parse(f.out)["verified_against"], "tip-envelope");
  scanbound::test::write_text(dir / "bad.toml", R"(tip_radius = "-1mm"
[modal]
natural_frequency = "160Hz"
damping_ratio = 0.02
)");
  const auto fb = run_cli("plan --probe '" + (dir / "bad.toml").string() + "'");
  EXPECT_EQ(fb.exit_code, 2);
  EXPECT_NE(fb.err.find("tip_radius"), std::string::npos) << fb.err;
  for (const char* bad : {"--tip-radius 0.1", "--tip-radius -1mm", "--verify-against raw", "--verify-against tip-envelope"}) {
    const auto b = run_cli(std::string("plan ") + bad);
    EXPECT_EQ(b.exit_code, 2) << bad;
    EXPECT_NE(b.err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << bad << "\n" << b.err;
  }
  // paper-arc at 20 nm: the published choice (34 nm) exceeds; text names one returned plan
  const auto a = run_cli("plan --tolerance 20nm");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("paper as published     exceeds"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("returned plan: TOPP-RA plan"), std::string::npos) << a.out;
  EXPECT_EQ(a.out.find("x faster (-"), std::string::npos) << a.out;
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

// The library names PlanInput's fields; the command line names its flags (cli/plan.cpp's one
// FieldFlags table): every error and message the command prints reads as before, with the flags.
TEST(CliPlan, ErrorsAndMessagesNameTheFlagsNotTheFields) {
  const std::string step = scanbound::test::source_path("tests/reference/plan_profiles/step-10um.csv");
  const std::string kinks = scanbound::test::source_path("tests/reference/plan_profiles/kinks.csv");
  const std::vector<std::pair<std::string, std::string>> errors = {
      {"--tolerance 0um", "--tolerance '0' must be > 0 (a deviation bound, e.g. 0.08um)"},
      {"--max-velocity 10mm/s --min-velocity 20mm/s", "--max-velocity '10 mm/s' must be >= the minimum velocity 20 mm/s"},
      {"--max-acceleration 0mm/s^2", "--max-acceleration '0' must be > 0"},
      {"--start-velocity 300mm/s", "--start-velocity '300 mm/s' must not exceed the maximum velocity 200 mm/s"},
      {"--max-jerk -1m/s^3", "--max-jerk '-1' must be > 0 (or 0 for no jerk limit)"},
      {"--max-jerk 20m/s^3 --start-velocity 10mm/s",
       "--max-jerk '20 m/s^3' is planned for scans from rest to rest: give --start-velocity 0 and --end-velocity 0, or "
       "drop --max-jerk"},
      {"--measure amplitude", "--measure 'amplitude' cannot be planned for: use form (default) or form-lag"},
      {"--verify-against tip-envelope",
       "--verify-against 'tip-envelope' needs the stylus tip's radius: give --tip-radius (e.g. 1.5mm) or tip_radius in "
       "the probe file"},
      {"--verify-against mean-line --tip-radius 1mm",
       "--verify-against 'mean-line' does not use the tip radius: drop --tip-radius, or verify against tip-envelope"},
      {"--grid-points 1", "--grid-points '1' must be >= 2 (or 0 for automatic)"},
      {"--max-iterations 0", "--max-iterations '0' must be >= 1"},
      {"--surface sine:amplitude=1um,spacing=2mm",
       "--length '0' is required: the surface has no natural length; give --length (e.g. 10mm)"},
      {"--surface '" + kinks + "' --length 1m", "--length '1 m' is longer than the sampled profile (12 mm)"},
      {"--surface '" + kinks + "' --cutoff 100mm",
       "--cutoff '100 mm' is longer than the profile (12 mm): give a shorter --cutoff, or 0 for no smoothing"},
      {"--surface sine:amplitude=1um,spacing=2mm --tip-radius 1mm --tolerance 1e-6nm --length 100mm",
       "more than 2e7: shorten --length or raise --tolerance"},
  };
  for (const auto& [args, text] : errors) {
    const auto r = run_cli("plan " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(r.err.find("PlanInput"), std::string::npos) << args << "\n" << r.err;
  }
  // Infeasible and not converged: the status line and the JSON message recommend the flags.
  const std::vector<std::pair<std::string, std::string>> messages = {
      {"--min-velocity 150mm/s", "Lower --min-velocity or raise --tolerance above 123.9 nm."},
      {"--start-velocity 190mm/s", "at a_max: lower --start-velocity."},
      {"--end-velocity 195mm/s --no-baselines",
       "lower --min-velocity or --end-velocity, raise --max-acceleration or the tolerance."},
      {"--max-iterations 1 --tolerance 20nm --no-baselines", "; raise --max-iterations or the tolerance"},
      {"--surface '" + step + "' --tolerance 0.5um",
       "Give the stylus tip's radius (--tip-radius, or tip_radius in the probe file)"},
  };
  for (const auto& [args, text] : messages) {
    const auto t = run_cli("plan " + args);
    EXPECT_EQ(t.exit_code, 3) << args << "\n" << t.err;
    EXPECT_NE(t.out.find("  status: "), std::string::npos) << args << "\n" << t.out;
    EXPECT_NE(t.out.find(text), std::string::npos) << args << "\n" << t.out;
    EXPECT_EQ(t.out.find("PlanInput"), std::string::npos) << args << "\n" << t.out;
    const auto j = scanbound::test::run_json("plan " + args + " --json", 3);
    EXPECT_NE(j["message"].get<std::string>().find(text), std::string::npos) << args << "\n" << j["message"];
  }
  // The reference of a mean-line verification names the flag too.
  const auto m = scanbound::test::run_json("plan --surface '" + kinks + "' --verify-against mean-line --no-baselines --json");
  EXPECT_NE(m["reference"].get<std::string>().find("(--verify-against mean-line)"), std::string::npos) << m["reference"];
}

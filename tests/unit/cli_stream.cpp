// Stats-only runs stream (issue 11, target 1): `simulate --json` without -o or --plot holds nothing
// of the run's size, so 1e8 samples run under an address-space limit of 200 MB; a kept series is
// capped with a message that gives the memory it would need and how to shrink it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>

#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::quote;
using scanbound::test::run_cli;

TEST(CliStream, HundredMillionSampleSummaryRunsUnder200MBOfAddressSpace) {
  // ASan reserves terabytes of shadow address space: an address-space limit cannot be set under it.
  if (scanbound::test::sanitized()) GTEST_SKIP() << "no address-space limit under ASan";
  const fs::path sh = scanbound::test::temp_dir("cli-stream") / "limit.sh";
  scanbound::test::write_text(sh, "ulimit -v 200000\nexec \"$@\"\n");
  // 2000 mm at 100 mm/s with a 0.2 us step: 1e8 steps (a series would need 6.4 GB).
  const std::string args = "simulate --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=100mm/s "
                           "--length 2000mm --time-step 0.2us --json";
  const auto r = run_cli("--version >/dev/null; sh " + quote(sh) + " '" + std::string(SCANBOUND_CLI) + "' " + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"].get<double>(), 100'000'001.0);
  // 1000 complete periods; the last one's A_k is the steady amplitude A |H(j w)| of the default probe
  // paper-table1 (f_n = 160 Hz, xi = 0.02) at f = v / l = 50 Hz, r = f / f_n:
  //   |H| = 1 / sqrt((1 - r^2)^2 + (2 xi r)^2)  (the start transient has decayed: e^{-xi w_n 20 s})
  ASSERT_EQ(j["peaks"].size(), 1000u);
  const double ratio = 50.0 / 160.0, steady = 40e-6 / std::hypot(1 - ratio * ratio, 2 * 0.02 * ratio);
  EXPECT_NEAR(j["peaks"][999]["indicated_height_m"].get<double>(), steady, 1e-4 * steady);
  EXPECT_GT(j["max_abs_deviation_m"].get<double>(), 0);
}

TEST(CliStream, SummaryIsTheSameWithAndWithoutAWrittenSeries) {
  const auto dir = scanbound::test::temp_dir("cli-stream");
  const auto out = dir / "series.csv";
  const std::string args = "simulate --surface sine:amplitude=40um,spacing=2mm --motion accel:acceleration=200mm/s^2,velocity=60mm/s "
                           "--length 12mm --json";
  const auto streamed = scanbound::test::run_json(args);
  const auto kept = scanbound::test::run_json(args + " -o " + quote(out));
  ASSERT_TRUE(fs::exists(out));
  for (const char* key : {"samples", "max_abs_deviation_m", "max_abs_deviation_position_m", "rms_deviation_m",
                          "local_max_abs_deviation_m", "peaks"})
    EXPECT_EQ(streamed[key], kept[key]) << key;
  EXPECT_EQ(streamed["peaks"].size(), 6u);
}

TEST(CliStream, KeptSeriesBeyondTheCapSaysTheMemoryAndHowToShrinkIt) {
  const auto dir = scanbound::test::temp_dir("cli-stream");
  const auto out = dir / "capped.csv";
  // 1000 mm at 100 mm/s with 0.1 us: 1e8 samples, beyond the 5e7 a series may hold
  const std::string args = "simulate --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=100mm/s "
                           "--length 1000mm --time-step 0.1us -o " + quote(out);
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2);
  for (const std::string s : {"--time-step", "1e+08 samples", "6.4 GB", "--length", "no -o and no --plot"})
    EXPECT_NE(r.err.find(s), std::string::npos) << "'" << s << "' missing in\n" << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// The plan's verification streams too (issue 11, target 5): a 1e6-sample profile (a 2 um sine of
// 2.5 mm sampled every 0.1 um over 100 mm) is planned and verified under an address-space limit of
// 200 MB. Its 2.8e6-step verification held as series (7 columns, then 4 more for the tightening)
// needed about 250 MB on top of the profile and the grid before session 8.
TEST(CliStream, PlanOfAMillionSampleProfileRunsUnder200MBOfAddressSpace) {
  if (scanbound::test::sanitized()) GTEST_SKIP() << "no address-space limit under ASan";
  const auto dir = scanbound::test::temp_dir("cli-stream-plan");
  const fs::path csv = dir / "profile.csv", sh = dir / "limit.sh";
  {
    std::FILE* f = std::fopen(csv.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("x_mm,z_um\n", f);
    for (int i = 0; i < 1'000'000; ++i) {
      const double x = i * 1e-4;
      std::fprintf(f, "%.6f,%.5f\n", x, 2.0 * std::sin(2 * std::numbers::pi * x / 2.5));
    }
    std::fclose(f);
  }
  scanbound::test::write_text(sh, "ulimit -v 200000\nexec \"$@\"\n");
  const auto r = run_cli("--version >/dev/null; sh " + quote(sh) + " '" + std::string(SCANBOUND_CLI) +
                         "' --threads 2 plan --surface " + quote(csv) + " --tolerance 0.5um --no-baselines --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_LE(j["max_deviation_m"].get<double>(), 0.5e-6);
  EXPECT_GT(j["max_deviation_m"].get<double>(), 0.0);
}

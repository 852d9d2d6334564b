// scanbound compare through the program: the recovered shift and statistics in JSON, the CSV and
// figure, --relative with the model's prediction, multi-channel recordings (compare, spectrum), and
// bad input (exit 2, the argument named, nothing written).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "support.hpp"

using scanbound::test::quote;
using scanbound::test::run_cli;
namespace fs = std::filesystem;

namespace {

constexpr double pi = std::numbers::pi;

double cli_compare_shape(double x_mm) {
  return 20 * std::sin(2 * pi * x_mm / 3.1) + 7 * std::sin(2 * pi * x_mm / 0.77 + 0.4);
}

// x_mm,z_um from x0 to x1 [mm] in steps of h [mm]; z = shape(x - shift) + tilt_um_per_mm x.
fs::path cli_compare_profile(const fs::path& dir, const std::string& name, double x0, double x1, double h, double shift,
                             double tilt = 0) {
  std::string text = "x_mm,z_um\n";
  char buf[64];
  for (int i = 0; x0 + i * h <= x1 + 1e-9; ++i) {
    const double x = x0 + i * h;
    std::snprintf(buf, sizeof buf, "%.6f,%.9f\n", x, cli_compare_shape(x - shift) + tilt * x);
    text += buf;
  }
  scanbound::test::write_text(dir / name, text);
  return dir / name;
}

}  // namespace

TEST(CliCompare, RecoversTheShiftAndWritesCsvAndFigure) {
  const auto dir = scanbound::test::temp_dir("cli-compare");
  const auto ref = cli_compare_profile(dir, "ref.csv", 0, 12, 0.01, 0);
  const auto meas = cli_compare_profile(dir, "meas.csv", 1, 11, 0.01, 0.0567, 0.4);
  const auto out = dir / "d.csv";
  const auto fig = dir / "d.svg";
  const auto j = scanbound::test::run_json("compare " + quote(meas) + " " + quote(ref) + " --remove-line --json -o " +
                                           quote(out) + " --plot " + quote(fig));
  // Closed form: the measured scan is the reference displaced by 0.0567 mm and tilted by 0.4 um/mm.
  EXPECT_NEAR(j["shift_m"].get<double>(), 0.0567e-3, 0.5e-6);
  EXPECT_NEAR(j["line_slope"].get<double>(), 0.4e-3, 1e-6);
  EXPECT_LT(j["stats"]["max_abs_m"].get<double>(), 0.1e-6);
  for (const char* k : {"count", "mean_m", "mean_abs_m", "median_m", "mode_m", "mode_bin_width_m", "rms_m", "max_abs_m",
                        "p95_m"})
    EXPECT_TRUE(j["stats"].contains(k)) << k;
  EXPECT_EQ(scanbound::test::read_file(out).substr(0, 17), "x_m,difference_m\n");
  EXPECT_TRUE(fs::exists(fig));
  // Text output names the statistics.
  const auto t = run_cli("compare " + quote(meas) + " " + quote(ref));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("95th percentile"), std::string::npos) << t.out;
  fs::remove_all(dir);
}

TEST(CliCompare, AgainstASurfaceSpecWithASubtractedMap) {
  // A scan of paper-runout's spec + a sine, compared with the sine spec after subtracting the runout.
  const auto dir = scanbound::test::temp_dir("cli-compare-spec");
  std::string text = "x_mm,z_um\n";
  char buf[64];
  for (int i = 0; i <= 5000; ++i) {
    const double x = i * 0.002;  // mm
    std::snprintf(buf, sizeof buf, "%.6f,%.9f\n", x, 40 * std::sin(2 * pi * x / 2) + 1.0 * std::sin(2 * pi * x / 0.17));
    text += buf;
  }
  scanbound::test::write_text(dir / "scan.csv", text);
  const auto j = scanbound::test::run_json("compare " + quote(dir / "scan.csv") +
                                           " sine:amplitude=40um,spacing=2mm --subtract paper-runout --no-align --json");
  EXPECT_TRUE(j["subtracted"].get<bool>());
  EXPECT_LT(j["stats"]["max_abs_m"].get<double>(), 2e-9);  // the CSV's rounding and the runout's linear interpolation
  fs::remove_all(dir);
}

TEST(CliCompare, RelativeWithTheModelsPrediction) {
  // Three scans of one sine at 5, 30, 60 mm/s made by `simulate -o` (the indicated column), compared
  // with --relative: each relative deviation and the model's prediction of it agree (they are the same
  // model here, up to the slow scan standing in for the true surface).
  // A well-damped probe (xi = 0.3), so that the start-up transient, which the slow scan standing in
  // for the true surface changes, is a small part of the RMS.
  const auto dir = scanbound::test::temp_dir("cli-compare-rel");
  scanbound::test::write_text(dir / "damped.toml", "[modal]\nnatural_frequency = \"100 Hz\"\ndamping_ratio = 0.3\n");
  const std::string probe = "--probe " + quote(dir / "damped.toml");
  std::vector<std::string> files;
  for (const char* v : {"5mm/s", "30mm/s", "60mm/s"}) {
    const auto f = dir / (std::string("scan-") + std::to_string(files.size()) + ".csv");
    const auto r = run_cli("simulate " + probe + " --surface sine:amplitude=40um,spacing=2mm,length=20mm --motion uniform:velocity=" +
                           v + " --time-step 0.2ms -o " + quote(f));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    files.push_back(quote(f));
  }
  const auto j = scanbound::test::run_json("compare --relative " + files[0] + " " + files[1] + " " + files[2] +
                                           " --column z_indicated --velocities 5mm/s,30mm/s,60mm/s " + probe + " --json");
  ASSERT_EQ(j["entries"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const double m = j["entries"][i]["measured"]["stats"]["rms_m"].get<double>();
    const double p = j["entries"][i]["predicted"]["stats"]["rms_m"].get<double>();
    EXPECT_GT(m, 0);
    EXPECT_NEAR(p, m, 0.02 * m) << i;
  }
  // Deviation grows with velocity (paper Fig. 14).
  EXPECT_GT(j["entries"][1]["measured"]["stats"]["mean_abs_m"].get<double>(),
            j["entries"][0]["measured"]["stats"]["mean_abs_m"].get<double>());
  // Without --probe there is no prediction; a wrong number of velocities is an error.
  const auto n = scanbound::test::run_json("compare --relative " + files[0] + " " + files[1] + " --column z_indicated --json");
  EXPECT_TRUE(n["entries"][0]["predicted"].is_null());
  const auto bad = run_cli("compare --relative " + files[0] + " " + files[1] + " --column z_indicated --velocities 5mm/s " + probe);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--velocities"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}

TEST(CliCompare, MultiChannelRecordingsThroughTheProbesCalibration) {
  // Channels B, D, F [V] with d = 2e-5 B - 1e-5 D + 5e-6 F [m]; the recording's channels are chosen so
  // the combination is the reference profile (by hand: B = z/(2e-5), D = 0.3 V, F = 0.6 V cancel).
  const auto dir = scanbound::test::temp_dir("cli-compare-ch");
  scanbound::test::write_text(dir / "probe.toml",
                              "[modal]\nnatural_frequency = \"144 Hz\"\ndamping_ratio = 0.0225\n"
                              "[channels]\nnames = [\"B\", \"D\", \"F\"]\nunit = \"V\"\ncoefficients = [2e-5, -1e-5, 5e-6]\n");
  const auto ref = cli_compare_profile(dir, "ref.csv", 0, 10, 0.01, 0);
  std::string text = "x_mm,B_V,D_V,F_V\n";
  char buf[96];
  for (int i = 0; i <= 1000; ++i) {
    const double x = i * 0.01;
    std::snprintf(buf, sizeof buf, "%.6f,%.12f,0.3,0.6\n", x, cli_compare_shape(x) * 1e-6 / 2e-5);
    text += buf;
  }
  scanbound::test::write_text(dir / "rec.csv", text);
  const auto j = scanbound::test::run_json("compare " + quote(dir / "rec.csv") + " " + quote(ref) + " --probe " +
                                           quote(dir / "probe.toml") + " --no-align --json");
  EXPECT_LT(j["stats"]["max_abs_m"].get<double>(), 1e-12);
  // spectrum: a 50 Hz tone of 0.1 V on B and 0.2 V on F (in phase): 2e-5 * 0.1 + 5e-6 * 0.2 = 3 um.
  text = "t_s,B_V,D_V,F_V\n";
  for (int i = 0; i < 2000; ++i) {
    const double t = i / 1000.0, s = std::sin(2 * pi * 50 * t);
    std::snprintf(buf, sizeof buf, "%.6f,%.12f,1,%.12f\n", t, 0.1 * s, 0.2 * s);
    text += buf;
  }
  scanbound::test::write_text(dir / "tone.csv", text);
  const auto s = scanbound::test::run_json("spectrum " + quote(dir / "tone.csv") + " --probe " + quote(dir / "probe.toml") + " --json");
  EXPECT_NEAR(s["dominant_amplitude_m"].get<double>(), 3e-6, 3e-9);
  EXPECT_NEAR(s["dominant_frequency_hz"].get<double>(), 50, 1e-3);
  fs::remove_all(dir);
}

TEST(CliCompare, BadInputExitsTwoAndWritesNothing) {
  const auto dir = scanbound::test::temp_dir("cli-compare-bad");
  const auto ref = cli_compare_profile(dir, "ref.csv", 0, 5, 0.01, 0);
  const auto meas = cli_compare_profile(dir, "meas.csv", 0, 10, 0.01, 0);
  const auto far = cli_compare_profile(dir, "far.csv", 20, 30, 0.01, 0);
  scanbound::test::write_text(dir / "nan.csv", "x_mm,z_um\n0,1\n1,nan\n2,3\n3,1\n4,1\n5,1\n6,1\n7,1\n8,2\n");
  const auto out = dir / "o.csv";
  const auto fig = dir / "o.svg";
  const std::string outputs = " -o " + quote(out) + " --plot " + quote(fig);
  struct Case {
    std::string args;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {"compare " + quote(meas) + " " + quote(ref), {"REFERENCE", "mismatched lengths"}},
      {"compare " + quote(meas) + " " + quote(far) + " --no-align", {"REFERENCE", "no overlap"}},
      {"compare " + quote(dir / "nan.csv") + " " + quote(ref), {"MEASURED", "nan"}},
      {"compare " + quote(meas) + " " + quote(ref) + " --frobnicate", {"--frobnicate"}},
      {"compare " + quote(meas) + " " + quote(meas) + " --max-shift 3", {"--max-shift", "'3'"}},
      {"compare " + quote(meas) + " " + quote(meas) + " --bin-width 0um", {"--bin-width", "0um"}},
      {"compare " + quote(meas) + " " + quote(meas) + " --min-overlap 2", {"--min-overlap", "'2'"}},
      {"compare " + quote(meas), {"REFERENCE", "two arguments"}},
      {"compare " + quote(meas) + " " + quote(dir / "missing.csv"), {"REFERENCE", "missing.csv"}},
      {"compare --relative " + quote(meas), {"FAST1"}},
      {"compare --relative " + quote(meas) + " " + quote(ref), {"FAST1", "mismatched lengths"}},
      {"compare --relative " + quote(ref) + " " + quote(meas), {"FAST1", "mismatched lengths"}},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(c.args + outputs);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    for (const auto& f : c.fragments) EXPECT_NE(r.err.find(f), std::string::npos) << c.args << ": '" << f << "' in " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
    EXPECT_FALSE(fs::exists(fig)) << c.args;
  }
  fs::remove_all(dir);
}

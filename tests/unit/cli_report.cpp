// `report` on a sampled profile analyses the profile's own content (issue 9, item 4): its dominant
// wavelengths, the curve for the dominant one, the plan's deviation along the profile; every report
// records the version, the date, the command line, the probe's uncertainty and its one deviation measure.
#include <chrono>
#include <cmath>
#include <complex>
#include <filesystem>
#include <regex>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::quote;
using scanbound::test::run_cli;
using scanbound::test::read_file;
using scanbound::test::source_path;

namespace {


// Closed-form form deviation of a sine A sin(2 pi x/l) scanned at v by a probe (w_n, xi): A |H(jw) - 1|,
// w = 2 pi v / l, H = w_n^2 / (w_n^2 - w^2 + 2 j xi w_n w).
double form_deviation(double wn, double xi, double A, double l, double v) {
  const double w = 2 * M_PI * v / l;
  const std::complex<double> H = wn * wn / std::complex<double>(wn * wn - w * w, 2 * xi * wn * w);
  return A * std::abs(H - 1.0);
}

// The first velocity at which that deviation reaches `tol` (it grows monotonically below resonance).
double allowable_velocity(double wn, double xi, double A, double l, double tol) {
  double lo = 0, hi = wn * l / (2 * M_PI);  // the natural frequency's velocity: far above tol here
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (form_deviation(wn, xi, A, l, mid) < tol ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

TEST(CliReport, SampledProfileIsAnalysedByItsOwnContent) {
  const auto dir = scanbound::test::temp_dir("cli-report-sampled");
  const auto html = dir / "r.html";
  // examples/data/make_profiles.py: 40 um at 4 mm plus 8 um at 1.1 mm over 20 mm, every 2 um, 20 nm noise.
  const auto r = run_cli("report --probe " + quote(source_path("examples/data/probe-modal.toml")) + " --surface " +
                         quote(source_path("examples/data/profile-waviness.csv")) +
                         " --tolerance 0.5um --max-velocity 50mm/s --json -o " + quote(html));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_GE(j["dominant_wavelengths"].size(), 2u);
  EXPECT_NEAR(j["dominant_wavelengths"][0]["wavelength_m"].get<double>(), 4e-3, 0.02 * 4e-3);
  EXPECT_NEAR(j["dominant_wavelengths"][0]["amplitude_m"].get<double>(), 40e-6, 0.02 * 40e-6);
  EXPECT_NEAR(j["dominant_wavelengths"][1]["wavelength_m"].get<double>(), 1.1e-3, 0.02 * 1.1e-3);
  EXPECT_NEAR(j["dominant_wavelengths"][1]["amplitude_m"].get<double>(), 8e-6, 0.05 * 8e-6);
  // The curve is for the dominant wavelength (not the 2 um sample step): its allowable velocity is
  // the closed form's for 40 um at 4 mm on the modal probe (144 Hz, xi 0.0225), form measure.
  EXPECT_EQ(j["measure"], "form");
  const double wn = 2 * M_PI * 144, xi = 0.0225;
  const double v_ok = allowable_velocity(wn, xi, 40e-6, 4e-3, 0.5e-6);
  EXPECT_NEAR(j["allowable_velocity_m_s"].get<double>(), v_ok, 0.03 * v_ok);
  EXPECT_GT(j["plan_scan_time_s"].get<double>(), 0);

  const std::string page = read_file(html);
  // Version (from CMakeLists.txt's project(VERSION)), date (today, UTC), command line.
  std::smatch m;
  const std::string cm = read_file(source_path("CMakeLists.txt"));
  ASSERT_TRUE(std::regex_search(cm, m, std::regex(R"(project\(scanbound VERSION ([0-9.]+))")));
  EXPECT_NE(page.find("version " + m[1].str()), std::string::npos);
  const std::chrono::year_month_day ymd{std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now())};
  const std::string today = fmt::format("{:04d}-{:02d}-{:02d}", static_cast<int>(ymd.year()),
                                        static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()));
  EXPECT_NE(page.find(today), std::string::npos) << today;
  EXPECT_NE(page.find("scanbound report --probe"), std::string::npos);
  EXPECT_NE(page.find("--tolerance 0.5um"), std::string::npos);
  // The probe's uncertainty (examples/data/probe-modal.toml: 0.5 Hz, 0.001), said to be standard (k = 1).
  EXPECT_NE(page.find("u(f_n) = 0.5 Hz, u(ξ) = 0.001 (standard uncertainties, k = 1)"), std::string::npos);
  // One deviation measure, stated; the profile section with its dominant wavelength.
  EXPECT_NE(page.find("Every deviation on this page is the form deviation"), std::string::npos);
  EXPECT_NE(page.find("Profile content"), std::string::npos);
  EXPECT_NE(page.find("dominant wavelength"), std::string::npos);
  EXPECT_EQ(page.find("amplitude deviation"), std::string::npos) << "a second measure on the page";
  fs::remove_all(dir);
}

TEST(CliReport, TheMeasureIsTheOneAskedFor) {
  const auto dir = scanbound::test::temp_dir("cli-report-measure");
  const auto html = dir / "r.html";
  const auto r = run_cli("report --measure form-lag --surface paper-sine --json -o " + quote(html));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["measure"], "form-lag");
  EXPECT_TRUE(j["dominant_wavelengths"].empty());  // an analytic surface: no profile section
  const std::string page = read_file(html);
  EXPECT_NE(page.find("Every deviation on this page is the form-lag deviation"), std::string::npos);
  EXPECT_EQ(page.find("Profile content"), std::string::npos);
  EXPECT_NE(page.find("the probe file gives none"), std::string::npos);
  fs::remove_all(dir);
}

TEST(CliReport, TheAmplitudeMeasureCannotBePlannedSoItIsRefused) {
  const auto dir = scanbound::test::temp_dir("cli-report-amplitude");
  const auto r = run_cli("report --measure amplitude -o " + quote(dir / "r.html"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--measure 'amplitude'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("form"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "r.html"));
  fs::remove_all(dir);
}

// The plan's remedies are the library's field names (PlanInput.tip_radius_m); the page a command-line
// user reads names them by the flags (ReportInput::field_names), as `plan` does.
TEST(CliReport, ThePlansRemediesAreNamedByTheFlags) {
  const auto dir = scanbound::test::temp_dir("cli-report-remedy");
  const auto html = dir / "r.html";
  const auto r = run_cli("report --surface " + quote(source_path("tests/reference/plan_profiles/step-10um.csv")) +
                         " --tolerance 0.5um -o " + quote(html));
  ASSERT_EQ(r.exit_code, 3) << r.err;  // the plan is infeasible (the report is written): exit 3, as plan
  const std::string page = read_file(html);
  EXPECT_NE(page.find("--tip-radius"), std::string::npos);
  EXPECT_EQ(page.find("PlanInput."), std::string::npos);
  fs::remove_all(dir);
}

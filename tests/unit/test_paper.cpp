// The paper reproduced: the claims' model values against closed forms derived here, against the CLI's
// --json output of the command each claim names, and the index page in headless Chromium.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>

#include "browser.hpp"
#include "scanbound/paper.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using namespace scanbound;
using scanbound::test::run_cli;
using scanbound::test::slurp;

namespace {
const std::vector<paper::Claim>& claims() {
  static const std::vector<paper::Claim> c = paper::paper_claims();
  return c;
}
const paper::Claim& claim(const std::string& id) {
  for (const auto& c : claims())
    if (c.id == id) return c;
  throw std::runtime_error("no claim " + id);
}
constexpr double pi = std::numbers::pi;
}  // namespace

TEST(Paper, ProbeConstantsFromTheirDefinitions) {
  // Table 1: f_n = sqrt(k_sp/J)/2pi; the printed c gives xi = c / (2 sqrt(k_sp J)).
  EXPECT_NEAR(claim("table1-natural-frequency").model_value, std::sqrt(22.234 / 2.2e-5) / (2 * pi), 1e-9);
  EXPECT_NEAR(claim("table1-damping").model_value, 1.41e-4 / (2 * std::sqrt(22.234 * 2.2e-5)), 1e-12);
  EXPECT_EQ(claim("table1-damping").verdict, paper::Verdict::paper_fault);
  // Eq. 10: w_n = sqrt(a0/a2), xi = a1 / (2 sqrt(a0 a2)).
  EXPECT_NEAR(claim("eq10-natural-frequency").model_value, std::sqrt(222300 / 0.22) / (2 * pi), 1e-9);
  EXPECT_NEAR(claim("eq10-damping").model_value, 8.9573 / (2 * std::sqrt(222300 * 0.22)), 1e-12);
  EXPECT_EQ(claim("eq10-natural-frequency").verdict, paper::Verdict::paper_fault);
  // xi w_n = 3.204 with w_n = 2 pi 144 rad/s.
  EXPECT_NEAR(claim("identified-damping").model_value, 3.204 / (2 * pi * 144), 1e-12);
  EXPECT_EQ(claim("identified-damping").verdict, paper::Verdict::paper_fault);
}

TEST(Paper, ResonanceVelocitiesAreFpeakTimesSpacing) {
  const double fn = std::sqrt(22.234 / 2.2e-5) / (2 * pi), xi = 0.02;
  const double fpeak = fn * std::sqrt(1 - 2 * xi * xi);
  const std::map<std::string, double> l = {
      {"resonance-l2mm", 2e-3}, {"resonance-l1mm", 1e-3}, {"resonance-l0.5mm", 0.5e-3}, {"resonance-l0.2mm", 0.2e-3}};
  for (const auto& [id, sp] : l) {
    EXPECT_NEAR(claim(id).model_si, fpeak * sp, 1e-12 * fpeak * sp) << id;
    EXPECT_EQ(claim(id).verdict, paper::Verdict::agrees) << id;
  }
  const double fn10 = std::sqrt(222300 / 0.22) / (2 * pi), xi10 = 8.9573 / (2 * std::sqrt(222300 * 0.22));
  EXPECT_NEAR(claim("arc-resonance").model_si, fn10 * std::sqrt(1 - 2 * xi10 * xi10) * 0.03, 1e-9);
}

TEST(Paper, AllowableVelocityAndArcDeviationFromTheSteadyStateFormula) {
  // A(|H(r)| - 1) = tol at the claimed velocity, |H| = 1/sqrt((1 - r^2)^2 + (2 xi r)^2).
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02;
  const double v = claim("allowable-1um").model_si, r = 2 * pi * v / 2e-3 / wn;
  const double H = 1 / std::sqrt(std::pow(1 - r * r, 2) + std::pow(2 * xi * r, 2));
  EXPECT_NEAR(40e-6 * (H - 1), 1e-6, 1e-12);
  // Arc at 200 mm/s, semi-amplitude 100 um, Eq. 10's probe.
  const double wn10 = std::sqrt(222300 / 0.22), xi10 = 8.9573 / (2 * std::sqrt(222300 * 0.22));
  const double r10 = 2 * pi * 0.2 / 0.03 / wn10;
  const double H10 = 1 / std::sqrt(std::pow(1 - r10 * r10, 2) + std::pow(2 * xi10 * r10, 2));
  EXPECT_NEAR(claim("arc-200mm-s").model_si, 100e-6 * (H10 - 1), 1e-15);
}

TEST(Paper, AccelerationClaimsNearTheQuasiStaticEstimate) {
  // Quasi-steady estimate of the peak growth: A_k - A ~ A r_k^2 (1 - 2 xi^2) with r_k = v_k/(l f_n),
  // v_k^2 = 2 a x_k at the crests x_k = (k - 3/4) l. The exact simulation must be within 10 %.
  const double fn = std::sqrt(22.234 / 2.2e-5) / (2 * pi), A = 40e-6, l = 2e-3;
  for (double a : {0.05, 0.1, 0.15, 0.2}) {
    auto rise = [&](int k) {
      const double x = (k - 0.75) * l, v = std::min(0.06, std::sqrt(2 * a * x)), r = v / (l * fn);
      return A * r * r;
    };
    const double est = rise(5) - rise(1);
    const auto& c = claim("accel-60mm-s-" + fmt::format("{:g}", a * 1e3));
    EXPECT_NEAR(c.model_si, est, 0.1 * est) << c.id;
  }
}

TEST(Paper, TableValuesAreTheCliValues) {
  const auto dir = scanbound::test::temp_dir("paper-cli");
  const auto r = run_cli("paper --json -o '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["claims"].size(), claims().size());
  const std::string html = slurp(dir / "index.html");
  int compared = 0;
  for (const auto& c : j["claims"]) {
    const std::string id = c["id"];
    const double model = c["model_si"];
    // Same number as the library call made in this process, and as written in the page.
    EXPECT_DOUBLE_EQ(model, claim(id).model_si) << id;
    std::smatch m;
    const std::regex row("id=\"" + std::regex_replace(id, std::regex(R"([.])"), R"(\.)") + "\" data-model-si=\"([^\"]+)\"");
    ASSERT_TRUE(std::regex_search(html, m, row)) << id;
    EXPECT_DOUBLE_EQ(std::stod(m[1]), model) << id;
    const std::string cli = c["cli"], ptr = c["json_pointer"];
    if (cli.empty()) continue;
    const auto out = run_cli("--json " + cli);
    ASSERT_EQ(out.exit_code, 0) << cli << "\n" << out.err;
    const auto cj = nlohmann::json::parse(out.out);
    const auto& v = cj.at(nlohmann::json::json_pointer(ptr));
    ASSERT_TRUE(v.is_number()) << id << " " << ptr;
    EXPECT_NEAR(v.get<double>(), model, 1e-9 * std::fabs(model)) << id << ": " << cli;
    ++compared;
  }
  EXPECT_GE(compared, 20);
}

TEST(Paper, IndexLoadsInTheBrowser) {
  const auto dir = scanbound::test::temp_dir("paper-browser");
  const auto r = run_cli("paper -o '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"fig4a", "fig4b", "fig4cd", "fig5a", "fig5b", "fig6a", "fig6b", "fig7a", "fig7b", "fig10"}) {
    const auto p = dir / "out" / (std::string(f) + ".svg");
    ASSERT_TRUE(fs::exists(p)) << f;
    EXPECT_GT(fs::file_size(p), 10000u) << f;
  }
  const auto page = dir / "out" / "index.html";
  const std::string html = slurp(page);
  EXPECT_TRUE(scanbound::test::external_references(html).empty());
  for (const char* s : {"Fig. 4a", "Fig. 4b", "Fig. 4c", "Fig. 5a", "Fig. 5b", "Fig. 6a", "Fig. 6b", "Fig. 7a",
                        "Fig. 7b", "Fig. 10", "paper fault", "0.32 m/s", "48 mm/s", "4.784 m/s", "3.204"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  const auto shot = scanbound::test::screenshot(page, dir / "browser");
  ASSERT_TRUE(shot.ok) << shot.log;
  EXPECT_GT(shot.distinct_colours, 50u);
  EXPECT_GT(shot.non_white_fraction, 0.03);
  EXPECT_TRUE(scanbound::test::failed_loads(shot.log).empty()) << shot.log;
}

TEST(Paper, BadOutputFolder) {
  auto r = run_cli("paper");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("-o"), std::string::npos);
  const auto dir = scanbound::test::temp_dir("paper-bad");
  scanbound::test::write_text(dir / "file", "x");
  r = run_cli("paper -o '" + (dir / "file").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(slurp(dir / "file"), "x");
}

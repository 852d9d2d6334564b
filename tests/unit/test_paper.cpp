// The paper reproduced: the claims' model values against closed forms derived here, against the CLI's
// --json output of the command each claim names, and the index page in headless Chromium.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>

#include "browser.hpp"
#include "reference/odeint_reference.hpp"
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

// Eq. 7 transcribed here from the paper (x_o for F = k_s A sin(w t) from rest, w = 2 pi v/l), against
// Boost.Odeint on J x'' + c x' + k_sp x = L_s L_1 F with Table 1's J, k_sp, L_s, L_1, k_s and
// c = 2 xi sqrt(k_sp J), xi = 0.02; A = 40 um, l = 2 mm, 100 mm/s, first 10 periods. As printed
// ("(c-2)/(2J)") it is 47 % off; with the transient's bracket c/(2J) + T after a '+' it is the response.
TEST(Paper, Eq7AsPrintedAndCorrectedAgainstOdeint) {
  const double J = 2.2e-5, k = 22.234, Ls = 50e-3, L1 = 26e-3, ks = 574, xi = 0.02;
  const double c = 2 * xi * std::sqrt(k * J), wn = std::sqrt(k / J), A = 40e-6, l = 2e-3, v = 0.1;
  const double w = 2 * pi * v / l, K0 = ks * Ls * L1 / k, T = 10 * l / v;
  auto eq7 = [&](double t, bool corrected) {
    const std::complex<double> R = std::sqrt(std::complex<double>(c * c / 4 - J * k));
    const double Tt = (4 * pi * pi * v * v * J * J - k * J * l * l) / (c * J * l * l);
    const std::complex<double> Q1 =
        corrected ? std::cosh(t / J * R) + J * std::sinh(t / J * R) * (c / (2 * J) + Tt) / R
                  : std::cosh(t / J * R) - J * std::sinh(t / J * R) * ((c - 2) / (2 * J) - Tt) / R;
    const double Q2 = 4 * A * pi * pi * J * ks * Ls * L1 * l * l * v * v * std::sin(w * t) -
                      A * ks * k * Ls * L1 * std::pow(l, 4) * std::sin(w * t) +
                      2 * A * pi * c * ks * Ls * L1 * std::pow(l, 3) * v * std::cos(w * t);
    const double Q3 = 16 * std::pow(pi, 4) * J * J * std::pow(v, 4) + 4 * pi * pi * c * c * l * l * v * v -
                      8 * pi * pi * J * k * l * l * v * v + k * k * std::pow(l, 4);
    return ((2 * pi * A * c * ks * std::pow(l, 3) * Ls * L1 * v * std::exp(-c * t / (2 * J)) * Q1 - Q2) / Q3).real();
  };
  std::vector<double> times;
  for (int i = 1; i <= 4000; ++i) times.push_back(T * i / 4000);
  const auto y = scanbound::test::odeint_response(wn, xi, [&](double t) { return A * std::sin(w * t); }, times, {}, 0, 0,
                                                  scanbound::test::OdeintSettings{1e-13, 1e-12, A});
  double printed = 0, corrected = 0, peak = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double x = K0 * y[i];  // z_m -> cantilever displacement
    printed = std::max(printed, std::fabs(eq7(times[i], false) - x));
    corrected = std::max(corrected, std::fabs(eq7(times[i], true) - x));
    peak = std::max(peak, std::fabs(x));
  }
  EXPECT_LT(corrected / peak, 1e-8);  // the corrected form is the response (Odeint's tolerance)
  EXPECT_NEAR(claim("eq7-printed").model_value, 100 * printed / peak, 1e-3 * 100 * printed / peak);
  EXPECT_NEAR(claim("eq7-printed").model_value, 47.4, 0.1);
  EXPECT_EQ(claim("eq7-printed").verdict, paper::Verdict::paper_fault);
  EXPECT_LT(claim("eq7-corrected").model_value, 1e-10);  // per cent
  EXPECT_EQ(claim("eq7-corrected").verdict, paper::Verdict::agrees);
}

// Every ΔA of the table against Boost.Odeint's peaks (odeint_accel_peaks, independent of the engine),
// to 2e-5 and to the four digits the table prints (at the default time step the 100 mm/s² whole-
// acceleration value read 1.289 µm for 1.290). The paper's trend (ΔA rising as a falls, 1.15 < 1.16)
// is not the model's: its 150 mm/s² value is below its 200 mm/s² one.
TEST(Paper, AccelerationTableIsOdeintToItsPrintedDigits) {
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02, A = 40e-6, l = 2e-3;
  auto odeint_delta = [&](double v, double a, int last) {
    const auto pk = scanbound::test::odeint_accel_peaks(wn, xi, A, l, a, v, last, 400000);
    return pk[static_cast<std::size_t>(last - 1)].height - pk[0].height;
  };
  auto check = [&](const std::string& id, double v, double a, int last) {
    const double want = odeint_delta(v, a, last), got = claim(id).model_si;
    EXPECT_NEAR(got, want, 2e-5 * want) << id;
    EXPECT_EQ(fmt::format("{:.4g}", got * 1e6), fmt::format("{:.4g}", want * 1e6)) << id;
    return got;
  };
  check("accel-30mm-s", 0.03, 0.05, 5);
  double whole[4];
  const double accs[] = {0.2, 0.15, 0.1, 0.05};
  const int last[] = {5, 6, 9, 18};  // the last crest x_n = (n - 3/4) l within v^2/(2a)
  for (int i = 0; i < 4; ++i) {
    const double a = accs[i];
    EXPECT_LE((last[i] - 0.75) * l, 0.06 * 0.06 / (2 * a));
    EXPECT_GT((last[i] + 0.25) * l, 0.06 * 0.06 / (2 * a));
    check("accel-60mm-s-" + fmt::format("{:g}", a * 1e3), 0.06, a, 5);
    whole[i] = check("accel-whole-" + fmt::format("{:g}", a * 1e3), 0.06, a, last[i]);
  }
  EXPECT_LT(whole[1], whole[0]);  // not the paper's trend
  EXPECT_NEAR(claim("accel-whole-trend").model_value, whole[1] / whole[0], 1e-15);
  EXPECT_EQ(claim("accel-whole-trend").verdict, paper::Verdict::differs);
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

// scanbound simulate's local (quasi-static) estimate on sampled data, through the program: it comes
// from the slope and curvature of the ISO 16610-21 Gaussian mean line (or is not given), and says so.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "support.hpp"

using scanbound::test::run_cli;
using scanbound::test::source_path;
namespace fs = std::filesystem;

namespace {
constexpr double pi = std::numbers::pi;
}

// examples/data/profile-waviness.csv is z = 40 um sin(2 pi x/4 mm) + 8 um sin(2 pi x/1.1 mm + 1) + 20 nm noise
// (examples/data/make_profiles.py). Its local estimate at 30 mm/s (paper-table1) was 38.94 um from the raw
// samples' differences; the closed-form local model of the two sines, each passed by the mean line with
// a = exp(-pi (alpha lc/l)^2) (ISO 16610-21, alpha = sqrt(ln 2/pi), lc = 0.25 mm), has its maximum
// computed here on a fine grid over 0.25 .. 19.75 mm.
TEST(CliLocalEstimate, WavinessProfileFromItsMeanLine) {
  const std::string csv = source_path("examples/data/profile-waviness.csv");
  const auto r = run_cli("simulate --surface '" + csv + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02, tau = 2 * xi / wn, kq = (1 - 4 * xi * xi) / (wn * wn);
  const double v = 0.03, lc = 0.25e-3, alpha = std::sqrt(std::log(2.0) / pi);
  struct Sine {
    double A, l, phase;
  };
  const Sine parts[] = {{40e-6, 4e-3, 0.0}, {8e-6, 1.1e-3, 1.0}};
  double want = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double x = lc + (20e-3 - 2 * lc) * i / 200000.0;
    double zp = 0, zpp = 0;
    for (const auto& s : parts) {
      const double k = 2 * pi / s.l, a = std::exp(-pi * std::pow(alpha * lc / s.l, 2));
      zp += a * s.A * k * std::cos(k * x + s.phase);
      zpp -= a * s.A * k * k * std::sin(k * x + s.phase);
    }
    want = std::max(want, std::fabs(-tau * zp * v - kq * zpp * v * v));
  }
  EXPECT_NEAR(j["local_max_abs_deviation_m"].get<double>(), want, 0.02 * want);
  EXPECT_EQ(j["local_cutoff_m"].get<double>(), lc);
  EXPECT_NE(j["local_derivatives"].get<std::string>().find("Gaussian mean line at cutoff 250 µm"), std::string::npos);
  EXPECT_NEAR(j["max_abs_deviation_m"].get<double>(), 2.609e-6, 0.001e-6);  // the exact one, start-up ringing

  const auto t = run_cli("simulate --surface '" + csv + "'");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("local quasi-static estimate max |e_local| = 344"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("from the slope and curvature of the ISO 16610-21 Gaussian mean line at cutoff 250 µm"),
            std::string::npos) << t.out;

  // A user-set cutoff is used and named.
  const auto c = run_cli("simulate --surface '" + csv + "' --cutoff 0.8mm --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NEAR(nlohmann::json::parse(c.out)["local_cutoff_m"].get<double>(), 0.8e-3, 1e-15);
}

// --cutoff none: no local estimate (JSON null, the text says why, no e_local_m column); a cutoff
// longer than the profile is an error naming --cutoff; analytic surfaces name their own derivatives.
TEST(CliLocalEstimate, NoneAndBadCutoff) {
  const std::string csv = source_path("examples/data/profile-step.csv");
  const auto dir = scanbound::test::temp_dir("cli-local-estimate");
  const auto out = dir / "sim.csv";
  const auto r = run_cli("simulate --surface '" + csv + "' --cutoff none --json -o " + scanbound::test::quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["local_max_abs_deviation_m"].is_null());
  EXPECT_EQ(j["local_derivatives"].get<std::string>().rfind("none", 0), 0u);
  std::ifstream f(out);
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header.find("e_local"), std::string::npos) << header;
  const auto t = run_cli("simulate --surface '" + csv + "' --cutoff none");
  EXPECT_NE(t.out.find("local quasi-static estimate: not computed"), std::string::npos) << t.out;

  const auto bad = run_cli("simulate --surface '" + csv + "' --cutoff 9mm");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--cutoff"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("longer than the profile"), std::string::npos) << bad.err;
  // the same for a sampled component of a sum (the library's check, named as the option)
  const auto sum = run_cli("simulate --surface '" + csv + "+sine:amplitude=1um,spacing=1mm' --cutoff 9mm");
  EXPECT_EQ(sum.exit_code, 2);
  EXPECT_EQ(sum.err.find("--cutoff"), sum.err.find("cutoff") - 2) << sum.err;
  EXPECT_NE(sum.err.find("longer than the profile"), std::string::npos) << sum.err;

  const auto a = run_cli("simulate --surface paper-sine --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["local_derivatives"].get<std::string>(), "the surface's analytic slope and curvature");
  fs::remove_all(dir);
}

// CLI: `roundness` and `plan` for closed profiles (ISO 12181) against closed forms written here: one
// harmonic k of semi-amplitude A has RONt 2 A, after the Gaussian filter 2 A a_k, indicated
// 2 A a_k |H(j k Omega)|; bad input exits 2 naming the flag and the value, and writes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "support.hpp"

using scanbound::test::quote;
using scanbound::test::run_cli;
using scanbound::test::run_json;
namespace fs = std::filesystem;

namespace {
constexpr double pi = std::numbers::pi;
// paper-table1: w_n = sqrt(22.234 / 2.2e-5) rad/s, xi = 0.02.
const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02;
double gain(double w) { return std::abs(wn * wn / std::complex<double>(wn * wn - w * w, 2 * xi * wn * w)); }
double transmission(double k, double c) { return std::exp(-pi * std::pow(std::sqrt(std::log(2.0) / pi) * k / c, 2)); }
}  // namespace

TEST(CliRoundness, JsonHoldsTheClosedFormOfOneHarmonic) {
  const std::string base = "roundness --surface roundness:radius=10mm,harmonics=8:1um --filter 15 --json";
  const auto j = run_json(base + " --motion rotation:speed=300rpm --no-simulate");
  const double a8 = transmission(8, 15), g = gain(8 * 300 * 2 * pi / 60);
  EXPECT_NEAR(j["speed_rpm"].get<double>(), 300, 1e-9);
  EXPECT_NEAR(j["speed_rad_s"].get<double>(), 10 * pi, 1e-12);
  EXPECT_NEAR(j["tangential_velocity_m_s"].get<double>(), 10 * pi * 0.01, 1e-12);
  EXPECT_EQ(j["filter_upr"].get<int>(), 15);
  EXPECT_NEAR(j["true"]["ront_m"].get<double>(), 2e-6, 1e-11);
  EXPECT_NEAR(j["ront_true_m"].get<double>(), 2e-6 * a8, 1e-11);
  EXPECT_NEAR(j["ront_indicated_m"].get<double>(), 2e-6 * a8 * g, 1e-11);
  EXPECT_NEAR(j["dynamic_error_m"].get<double>(), 2e-6 * a8 * (g - 1), 1e-11);
  EXPECT_NEAR(j["true"]["radius_m"].get<double>(), 0.01, 1e-15);
  EXPECT_TRUE(j["simulated"].is_null());
  EXPECT_TRUE(j["simulated_dynamic_error_m"].is_null());
  // With the simulated rotation (run-up included): the same dynamic error to the hold's accuracy.
  const auto s = run_json(base + " --motion rotation:speed=300rpm,acceleration=100rad/s^2");
  EXPECT_NEAR(s["simulated_dynamic_error_m"].get<double>(), 2e-6 * a8 * (g - 1), 1e-10);
  EXPECT_NEAR(s["simulation"]["run_up_s"].get<double>(), 10 * pi / 100, 1e-12);
  // A tangential velocity is the same rotation: v = Omega R.
  const auto v = run_json("roundness --surface roundness:radius=10mm,harmonics=8:1um --motion rotation:velocity=314.159265358979mm/s --no-simulate --json");
  EXPECT_NEAR(v["speed_rpm"].get<double>(), 300, 1e-9);
}

TEST(CliRoundness, WrittenProfilesReadBackAsAClosedProfile) {
  const auto dir = scanbound::test::temp_dir("roundness-csv");
  const auto out = dir / "profile.csv";
  const auto j = run_json("roundness --surface roundness:radius=10mm,harmonics=2:1um/5:0.3um --motion rotation:speed=600rpm "
                          "--no-simulate --json -o " + quote(out));
  ASSERT_TRUE(fs::exists(out));
  // The file holds theta_rad, r_true_m, r_indicated_m: read back (as theta, r_true) it is the true profile.
  const auto b = run_json("roundness --surface " + quote(out) + " --no-simulate --json");
  EXPECT_NEAR(b["ront_true_m"].get<double>(), j["ront_true_m"].get<double>(), 1e-15);
  EXPECT_NEAR(b["nominal_radius_m"].get<double>(), 0.01, 1e-15);
  // A measured profile in degrees and micrometres (tests/reference/roundness_profile.csv) is accepted.
  const auto m = run_json("roundness --surface " + quote(scanbound::test::source_path("tests/reference/roundness_profile.csv")) +
                          " --no-simulate --json");
  // It is analysed on its uniform resampling (8 points per sample, linear between them), whose circle
  // weights the samples by the arc they span, not equally: on these random angles its centre is 45 nm
  // from the equally weighted one, so RONt is within 2 % of the samples' own, 3.0124 um
  // (tests/reference/roundness_lsc.csv, numpy), not equal to it.
  EXPECT_NEAR(m["ront_true_m"].get<double>(), 3.0124e-6, 0.06e-6);
  // A figure of the profiles.
  const auto fig = dir / "roundness.svg";
  const auto f = run_cli("roundness --surface roundness:radius=10mm,harmonics=2:1um --no-simulate --plot " + quote(fig));
  EXPECT_EQ(f.exit_code, 0) << f.err;
  EXPECT_NE(scanbound::test::read_file(fig).find("<svg"), std::string::npos);
  fs::remove_all(dir);
}

TEST(CliRoundness, PlanFindsTheSpeedWhereTheGainMeetsTheTolerance) {
  // One harmonic (k = 10, A = 1 um, unfiltered): 2 A (|H(j k Omega)| - 1) = tol at |H| = h; with
  // q = (k Omega / w_n)^2, (1 - q)^2 + 4 xi^2 q = 1/h^2, smaller root.
  const auto j = run_json("plan --surface roundness:radius=10mm,harmonics=10:1um --tolerance 0.02um --acceleration 50rad/s^2 --json");
  const double h = 1 + 0.02 / 2, b = 1 - 2 * xi * xi;
  const double expect = std::sqrt(b - std::sqrt(b * b - (1 - 1 / (h * h)))) * wn / 10;
  EXPECT_EQ(j["status"], "ok") << j["message"];
  EXPECT_LE(j["speed_rad_s"].get<double>(), expect * (1 + 1e-3));
  EXPECT_GE(j["speed_rad_s"].get<double>(), expect * 0.95);
  EXPECT_LE(std::fabs(j["simulated_dynamic_error_m"].get<double>()), 0.02e-6);
  EXPECT_NEAR(j["run_up_s"].get<double>(), j["speed_rad_s"].get<double>() / 50, 1e-12);
  EXPECT_FALSE(j["limited_by_max_speed"].get<bool>());
  // A loose tolerance for this speed: the machine's fastest speed binds (text output).
  const auto t = run_cli("plan --surface roundness:radius=10mm,harmonics=10:1um --tolerance 0.02um --max-speed 10rpm");
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("speed 10 rpm"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("the machine's fastest"), std::string::npos) << t.out;
}

TEST(CliRoundness, BadInputExitsTwoNamingTheFlagAndTheValueAndWritesNothing) {
  const auto dir = scanbound::test::temp_dir("roundness-bad");
  const auto half = dir / "half.csv", back = dir / "back.csv", out = dir / "out.csv";
  std::string text = "theta_deg,r_um\n";
  for (int i = 0; i <= 180; i += 5) text += std::to_string(i) + ",10000\n";
  scanbound::test::write_text(half, text);
  scanbound::test::write_text(back, "theta_deg,r_um\n0,10000\n90,10000\n45,10000\n180,10000\n270,10000\n");
  const std::string h2 = "roundness:radius=10mm,harmonics=2:1um";
  struct Case {
    std::string args;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {"roundness --surface " + quote(half), {half.string(), "theta", "covers only 180 deg of 360 deg"}},
      {"roundness --surface " + quote(back), {back.string(), "theta", "increase"}},
      {"roundness --surface " + h2 + " --filter 40", {"--filter '40'", "15, 50, 150 or 500"}},
      {"roundness --surface " + h2 + " --motion rotation:speed=30", {"--motion rotation.speed '30'", "bare number"}},
      {"roundness --surface " + h2 + " --motion rotation:speed=-30rpm", {"--motion rotation.speed", "> 0"}},
      {"roundness --surface roundness:radius=10,harmonics=2:1um", {"--surface roundness.radius '10'", "bare number"}},
      {"roundness --surface roundness:radius=10mm,harmonics=2:1", {"--surface roundness.harmonics amplitude '1'"}},
      {"roundness --surface paper-sine", {"--surface 'paper-sine'", "not a closed profile"}},
      {"plan --surface " + quote(half), {half.string(), "covers only"}},
      {"plan --surface " + h2 + " --filter 40", {"--filter '40'"}},
      {"plan --surface " + h2 + " --max-speed 100", {"--max-speed '100'", "bare number"}},
      {"plan --surface " + h2 + " --tolerance 0um", {"--tolerance '0um'"}},
      {"plan --surface " + h2 + " --max-velocity 3mm/s", {"--max-velocity '3mm/s'", "does not apply to a closed profile"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    // -o only for roundness (a closed-profile plan refuses -o: it writes no file).
    const auto r = run_cli(c.args + (c.args.starts_with("roundness") ? " -o " + quote(out) : std::string()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    for (const auto& f : c.fragments) EXPECT_NE(r.err.find(f), std::string::npos) << "missing '" << f << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  fs::remove_all(dir);
}

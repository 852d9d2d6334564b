// `scanbound compensate` and `scanbound contact` on the command line. References: the SciPy-made record
// and its expected values (tests/reference/compensation_reference.py), and the lift-off velocity as the
// root of |H(jw) - 1| = delta0/A found here by bisection on complex arithmetic.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "support.hpp"

namespace {
using namespace scanbound::test;
namespace fs = std::filesystem;

std::string scan() { return quote(source_path("tests/reference/compensation_scan.csv")); }
std::string contact_probe() { return quote(source_path("examples/data/probe-contact.toml")); }

nlohmann::json expected() {
  std::ifstream f(source_path("tests/reference/compensation_expected.json"));
  return nlohmann::json::parse(f);
}

TEST(CompensateCli, JsonMeetsTheTargetAndWritesTheSeries) {
  const auto dir = temp_dir("compensate");
  const auto out = dir / "comp.csv";
  const auto j = run_json("compensate " + scan() + " --probe paper-table1 --json -o " + quote(out));
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["method"], "wiener");
  const auto e = expected()["nominal"];
  EXPECT_NEAR(j["compensated_max_abs_deviation_m"].get<double>(), e["max_abs_error_m"].get<double>(),
              1e-3 * e["max_abs_error_m"].get<double>());
  EXPECT_GE(j["improvement"].get<double>(), 50.0);
  EXPECT_NEAR(j["noise_rms_m"].get<double>(), 20e-9, 2e-9);
  std::ifstream f(out);
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header, "t_s,x_m,z_indicated_m,z_compensated_m,band_m,residual_m");
  const auto r = run_json("compensate " + scan() + " --method rts --json");
  EXPECT_EQ(r["method"], "rts");
  EXPECT_GE(r["improvement"].get<double>(), 50.0);
}

TEST(CompensateCli, BadInputNamesTheFlagAndWritesNothing) {
  const auto dir = temp_dir("compensate-bad");
  const auto out = dir / "comp.csv";
  struct Case { std::string args, flag; };
  for (const Case& c : {Case{"--lambda -1", "--lambda"}, Case{"--lambda abc", "--lambda"}, Case{"--noise 20", "--noise"},
                        Case{"--method fast", "--method"}, Case{"--velocity 3", "--velocity"}}) {
    const auto r = run_cli("compensate " + scan() + " " + c.args + " -o " + quote(out));
    EXPECT_EQ(r.exit_code, 2) << c.args << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  const auto missing = run_cli("compensate " + quote(dir / "none.csv"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.csv"), std::string::npos) << missing.err;
}

// |H(jw) - 1| = c by bisection on [0, w_n] (|H - 1| rises there for xi = 0.02).
double reference_liftoff(double fn_hz, double xi, double A, double l, double d0) {
  const double wn = 2 * std::numbers::pi * fn_hz;
  auto f = [&](double w) {
    const std::complex<double> s(0, w);
    return std::abs(wn * wn / (s * s + 2 * xi * wn * s + wn * wn) - 1.0) - d0 / A;
  };
  double lo = 0, hi = wn;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi) * l / (2 * std::numbers::pi);
}

TEST(ContactCli, ReportsLiftoffVelocityMinimumForceAndFlights) {
  const double vl = reference_liftoff(160, 0.02, 40e-6, 2e-3, 20e-6);
  const auto in = run_json("contact --amplitude 40um --spacing 2mm --velocity 100mm/s --probe " + contact_probe() + " --json");
  EXPECT_EQ(in["status"], "in_contact");
  EXPECT_NEAR(in["liftoff_velocity_m_s"].get<double>(), vl, 1e-9 * vl);
  EXPECT_GT(in["min_contact_force_n"].get<double>(), 0.0);
  EXPECT_LT(in["min_contact_force_n"].get<double>(), 0.1);
  EXPECT_TRUE(in["flights"].empty());
  const auto off = run_json("contact --amplitude 40um --spacing 2mm --velocity 250mm/s --probe " + contact_probe() + " --json", 3);
  EXPECT_EQ(off["status"], "lifted_off");
  EXPECT_EQ(off["min_contact_force_n"].get<double>(), 0.0);
  EXPECT_FALSE(off["flights"].empty());
  EXPECT_LT(off["steady_min_contact_force_n"].get<double>(), 0.0);
}

TEST(ContactCli, BadInputNamesTheFlag) {
  const auto none = run_cli("contact --amplitude 40um --spacing 2mm --velocity 100mm/s --probe paper-prototype");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("measuring_force"), std::string::npos) << none.err;
  const auto bare = run_cli("contact --amplitude 40um --spacing 2 --velocity 100mm/s --probe " + contact_probe());
  EXPECT_EQ(bare.exit_code, 2);
  EXPECT_NE(bare.err.find("--spacing"), std::string::npos) << bare.err;
  const auto both = run_cli("contact --amplitude 40um --spacing 2mm --probe " + contact_probe());
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("--velocity"), std::string::npos) << both.err;
}

}  // namespace

// Issue 14 through the program: simulate --coverage, plan --coverage, plan --min-contact-force and
// plan --compensated (the time saved), against independent runs: the box's corners written as probe files
// of their own and simulated one by one, the closed-form contact velocity from complex arithmetic, and
// the plans without the option at the tolerance the option maps to.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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
// examples/data/probe-modal.toml: f_n = 144 Hz, u = 0.5 Hz; xi = 0.0225, u = 0.001: at k = 2 the box is
// [143, 145] Hz x [0.0205, 0.0245].
std::string modal_probe() { return quote(scanbound::test::source_path("examples/data/probe-modal.toml")); }

// A modal probe file for one model of the box (no uncertainty: simulated as it is).
std::string corner_probe(const fs::path& dir, double fn, double xi) {
  const fs::path f = dir / ("probe-" + std::to_string(fn) + "-" + std::to_string(xi) + ".toml");
  scanbound::test::write_text(f, "name = \"corner\"\n[modal]\nnatural_frequency = \"" + std::to_string(fn) +
                                     "Hz\"\ndamping_ratio = " + std::to_string(xi) + "\n");
  return quote(f);
}
}  // namespace

TEST(CliBeyond, SimulateCoverageIsTheWorstOfTheBoxAndHoldsAtItsCorners) {
  const auto dir = scanbound::test::temp_dir("cli-sim-coverage");
  const std::string scan = " simulate --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=150mm/s --length 6mm";
  const auto j = run_json("--probe " + modal_probe() + scan + " --coverage 2 --json");
  for (const char* k : {"coverage", "natural_frequency_range_hz", "damping_ratio_range", "max_abs_deviation_bound_m",
                        "deviation_bound_position_m", "deviation_bound_model", "models_simulated"})
    ASSERT_TRUE(j.contains(k)) << k;
  EXPECT_NEAR(j["natural_frequency_range_hz"][0].get<double>(), 143, 1e-9);
  const double bound = j["max_abs_deviation_bound_m"].get<double>(), nominal = j["max_abs_deviation_m"].get<double>();
  EXPECT_GT(bound, nominal);
  const double dt = j["time_step_s"].get<double>();
  double corners = 0;
  for (double fn : {143.0, 145.0})
    for (double xi : {0.0205, 0.0245}) {
      const auto c = run_json("--probe " + corner_probe(dir, fn, xi) + scan + " --time-step " + std::to_string(dt * 1e6) + "us --json");
      corners = std::max(corners, c["max_abs_deviation_m"].get<double>());
    }
  EXPECT_LE(corners, bound * (1 + 1e-6));
  EXPECT_GE(corners, bound * (1 - 1e-3));  // below resonance the worst model is a corner (docs/bounds.md)
  // A tolerance between the nominal deviation and the bound: exceeded under uncertainty (exit 3).
  const std::string tol = std::to_string(0.5 * (bound + nominal) * 1e6) + "um";
  EXPECT_EQ(run_cli("--probe " + modal_probe() + scan + " --tolerance " + tol).exit_code, 0);
  const auto r = run_cli("--probe " + modal_probe() + scan + " --tolerance " + tol + " --coverage 2");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.out.find("under uncertainty"), std::string::npos) << r.out;
}

TEST(CliBeyond, CoverageBadInputNamesTheFlag) {
  const std::string scan = " simulate --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=150mm/s --length 6mm";
  for (const std::string& bad : {"abc", "0", "-1", "2x"}) {
    const auto r = run_cli("--probe " + modal_probe() + scan + " --coverage " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--coverage"), std::string::npos) << r.err;
  }
  const auto none = run_cli(scan + " --coverage 2");  // paper-table1 has no [uncertainty]
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("--probe"), std::string::npos) << none.err;
  const auto plan = run_cli("plan --surface sine:amplitude=40um,spacing=2mm --length 8mm --coverage 2");
  EXPECT_EQ(plan.exit_code, 2);
  EXPECT_NE(plan.err.find("--probe"), std::string::npos) << plan.err;
}

// The robust plan, written and replayed by `simulate` with each corner's probe file: within the tolerance.
TEST(CliBeyond, PlanCoverageReplaysWithinTheToleranceAtEveryCorner) {
  const auto dir = scanbound::test::temp_dir("cli-plan-coverage");
  const auto csv = (dir / "plan.csv").string();
  const std::string surface = "--surface sine:amplitude=40um,spacing=2mm --length 8mm";
  const auto j = run_json("--probe " + modal_probe() + " plan " + surface +
                          " --tolerance 1um --max-acceleration 2m/s^2 --no-baselines --coverage 2 --json -o " + quote(csv));
  ASSERT_EQ(j["status"], "ok") << j.dump();
  ASSERT_TRUE(j.contains("robust"));
  for (const char* k : {"coverage", "planned_tolerance_m", "max_deviation_m", "worst_natural_frequency_hz",
                        "worst_damping_ratio", "at_corner", "models", "rounds"})
    EXPECT_TRUE(j["robust"].contains(k)) << k;
  EXPECT_LE(j["robust"]["max_deviation_m"].get<double>(), 1e-6);
  for (double fn : {143.0, 145.0})
    for (double xi : {0.0205, 0.0245}) {
      const auto s = run_json("--probe " + corner_probe(dir, fn, xi) + " simulate " + surface + " --motion 'plan:" + csv +
                              "' --json");
      EXPECT_LE(s["max_abs_deviation_m"].get<double>(), 1e-6 * (1 + 1e-3)) << fn << " " << xi;
    }
}

// examples/data/probe-contact.toml: 160 Hz, xi 0.02, F0 = 0.1 N, delta0 = 20 um. F >= 0.05 N means
// e <= 10 um; on a 40 um sine of 2 mm the steady force reaches 0.05 N where 40 um |H - 1| = 10 um.
TEST(CliBeyond, PlanMinContactForceHoldsTheClosedFormVelocity) {
  const std::string probe = quote(scanbound::test::source_path("examples/data/probe-contact.toml"));
  const auto j = run_json("--probe " + probe + " plan --surface sine:amplitude=40um,spacing=2mm --length 8mm --tolerance 50um "
                          "--max-acceleration 10m/s^2 --no-baselines --min-contact-force 0.05N --json");
  ASSERT_EQ(j["status"], "ok") << j.dump();
  ASSERT_TRUE(j.contains("contact"));
  EXPECT_NEAR(j["contact"]["deviation_limit_m"].get<double>(), 10e-6, 1e-15);
  EXPECT_GE(j["contact"]["verified_min_contact_force_n"].get<double>(), 0.05 * (1 - 1e-9));
  EXPECT_FALSE(j["contact"]["lifted_off"].get<bool>());
  const double wn = 2 * std::numbers::pi * 160;
  auto dev = [&](double v) {
    const double w = 2 * std::numbers::pi * v / 2e-3;
    return 40e-6 * std::abs(wn * wn / std::complex<double>(wn * wn - w * w, 2 * 0.02 * wn * w) - 1.0);
  };
  double lo = 0, hi = 0.2;
  for (int k = 0; k < 100; ++k) ((dev(0.5 * (lo + hi)) < 10e-6) ? lo : hi) = 0.5 * (lo + hi);
  double vmax = 0;
  for (const auto& s : j["segments"]) vmax = std::max(vmax, s["max_velocity_m_s"].get<double>());
  EXPECT_LE(vmax, lo * 1.005);
  EXPECT_GE(vmax, lo * 0.9);  // the start-up transient costs the rest (test_plan_beyond.cpp)
  // Bad input: a bare number, a force at F0, a probe without a measuring force.
  const std::string base = " plan --surface sine:amplitude=40um,spacing=2mm --length 8mm --no-baselines";
  for (const std::string& bad : {"0.05", "0.1N", "-1N"}) {
    const auto r = run_cli("--probe " + probe + base + " --min-contact-force " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << r.out;
    EXPECT_NE(r.err.find("--min-contact-force"), std::string::npos) << r.err;
  }
  const auto none = run_cli(base + " --min-contact-force 0.05N");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("--probe"), std::string::npos) << none.err;
}

// --compensated with f_n known to 0.5 % and xi to 5 %: rho = 3 (0.005) + 0.05 = 0.065. The compensated
// plan is the plan for |e| <= T / rho, and its time saved is against the plan at T: both made here by
// separate runs without the flag, on the paper's arc (the default surface) and on a sampled profile.
TEST(CliBeyond, PlanCompensatedStatesTheTimeSavedOnTheArcAndOnASampledProfile) {
  const std::string sampled = quote(scanbound::test::source_path("tests/reference/plan_profiles/sine-0.8mm.csv"));
  for (const std::string& surface : {std::string("paper-arc"), sampled}) {
    const std::string base = "plan --surface " + surface + " --no-baselines --tolerance 0.08um";
    const auto j = run_json(base + " --compensated --model-error 0.5%,5% --json");
    ASSERT_EQ(j["status"], "ok") << j.dump().substr(0, 400);
    ASSERT_TRUE(j.contains("compensation"));
    const auto& c = j["compensation"];
    EXPECT_NEAR(c["residual_factor"].get<double>(), 0.065, 1e-15);
    EXPECT_NEAR(c["deviation_tolerance_m"].get<double>(), 0.08e-6 / 0.065, 1e-18);
    EXPECT_LE(c["residual_bound_m"].get<double>(), 0.08e-6 * (1 + 1e-12));
    EXPECT_DOUBLE_EQ(c["tolerance_m"].get<double>(), 0.08e-6);
    const auto plain = run_json(base + " --json");
    char wide_tol[64];
    std::snprintf(wide_tol, sizeof wide_tol, "%.17gnm", 80.0 / 0.065);
    const auto wide = run_json("plan --surface " + surface + " --no-baselines --tolerance " + wide_tol + " --json");
    EXPECT_NEAR(c["uncompensated_scan_time_s"].get<double>(), plain["scan_time_s"].get<double>(), 1e-12) << surface;
    EXPECT_NEAR(j["scan_time_s"].get<double>(), wide["scan_time_s"].get<double>(), 1e-6 * wide["scan_time_s"].get<double>())
        << surface;
    EXPECT_NEAR(c["time_saved_s"].get<double>(), plain["scan_time_s"].get<double>() - j["scan_time_s"].get<double>(), 1e-9);
    EXPECT_GT(c["time_saved_s"].get<double>(), 0) << surface;
    EXPECT_GT(c["speedup"].get<double>(), 1) << surface;
  }
  const auto text = run_cli("plan --no-baselines --compensated --model-error 0.5%,5%");
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("time saved by compensating"), std::string::npos) << text.out;
}

TEST(CliBeyond, PlanCompensatedBadInputNamesTheFlag) {
  struct Case {
    std::string args, flag;
  };
  for (const Case& c : {Case{"--compensated --model-error 5%", "--model-error"},
                        Case{"--compensated --model-error 0.5%,abc", "--model-error"},
                        Case{"--model-error 0.5%,5%", "--model-error"},
                        Case{"--noise 20nm", "--noise"},
                        Case{"--compensated --model-error 0.5%,5% --noise 20", "--noise"},
                        Case{"--compensated --model-error 0.5%,5% --noise 1um", "--tolerance"},
                        Case{"--compensated --model-error 0,0", "--compensated"},
                        Case{"--compensated", "--compensated"}}) {  // paper-table1 has no [uncertainty]
    const auto r = run_cli("plan --no-baselines " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.args << ": " << r.err;
  }
}

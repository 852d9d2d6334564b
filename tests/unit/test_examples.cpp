// The numbered example programs (examples/cpp) run, and what they print agrees with independent
// values: closed forms, the numbers a synthetic record was made from, the limits' time bound.
#include <cmath>
#include <complex>
#include <map>
#include <regex>
#include <string>

#include "support.hpp"

namespace {

struct ExampleRun {
  int exit_code = -1;
  std::map<std::string, double> values;  // every "key = number" line
  std::string out;
};

ExampleRun run_example(const std::string& exe) {
  const auto dir = scanbound::test::temp_dir("examples");
  const auto out = dir / "out.txt";
  const int status = std::system(("'" + exe + "' >'" + out.string() + "' 2>&1").c_str());
  ExampleRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(out);
  std::string line;
  const std::regex kv(R"(^([a-z_0-9 ]+?) = ([-+0-9.eE]+)$)");
  while (std::getline(f, line)) {
    r.out += line + "\n";
    std::smatch m;
    if (std::regex_match(line, m, kv)) r.values[m[1]] = std::stod(m[2]);
  }
  return r;
}

}  // namespace

TEST(Examples, SimulateSettlesToTheClosedFormDeviation) {
  const ExampleRun r = run_example(EXAMPLE_01);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // paper Table 1: w_n = sqrt(k_sp / J), xi = 0.02; 40 um at 2 mm scanned at 100 mm/s.
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02, w = 2 * M_PI * 0.1 / 2e-3;
  const std::complex<double> H = wn * wn / std::complex<double>(wn * wn - w * w, 2 * xi * wn * w);
  const double expected = 40e-6 * std::abs(H - 1.0);
  ASSERT_TRUE(r.values.count("steady_form_deviation_m")) << r.out;
  EXPECT_NEAR(r.values.at("steady_form_deviation_m"), expected, 1e-4 * expected);
}

TEST(Examples, PlanHoldsTheToleranceWithinTheMachinesLimits) {
  const ExampleRun r = run_example(EXAMPLE_02);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_LE(r.values.at("max_deviation_m"), 0.08e-6);
  // No scan of 90 mm from rest to rest at a_max = v_max = 0.2 (SI) is faster than the triangle
  // profile 2 sqrt(45 mm / a_max); the constant velocity that meets the tolerance is slower.
  EXPECT_GE(r.values.at("scan_time_s"), 2 * std::sqrt(0.045 / 0.2));
  EXPECT_LT(r.values.at("scan_time_s"), r.values.at("constant_velocity_scan_time_s"));
}

TEST(Examples, IdentifyRecoversTheSyntheticProbe) {
  const ExampleRun r = run_example(EXAMPLE_03);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // The record was made from f_n = 144 Hz, xi = 0.0225.
  const double fn = r.values.at("natural_frequency_hz"), ufn = r.values.at("natural_frequency_uncertainty_hz");
  const double xi = r.values.at("damping_ratio"), uxi = r.values.at("damping_ratio_uncertainty");
  EXPECT_NEAR(fn, 144, std::max(4 * ufn, 1e-4 * 144));
  EXPECT_NEAR(xi, 0.0225, std::max(4 * uxi, 1e-3 * 0.0225));
  EXPECT_GT(ufn, 0);
  EXPECT_GT(uxi, 0);
}

TEST(Examples, SpectrumReadsBothTones) {
  const ExampleRun r = run_example(EXAMPLE_04);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // Lines "peak K frequency_hz = F amplitude_m = A": the tones 25 Hz / 5 um and 250 Hz / 0.5 um.
  const std::regex peak(R"(peak ([12]) frequency_hz = ([-+0-9.eE]+) amplitude_m = ([-+0-9.eE]+))");
  std::map<int, std::pair<double, double>> p;
  for (std::sregex_iterator it(r.out.begin(), r.out.end(), peak), end; it != end; ++it)
    p[std::stoi((*it)[1])] = {std::stod((*it)[2]), std::stod((*it)[3])};
  ASSERT_EQ(p.size(), 2u) << r.out;
  EXPECT_NEAR(p[1].first, 25, 1e-3);
  EXPECT_NEAR(p[1].second, 5e-6, 1e-3 * 5e-6);
  EXPECT_NEAR(p[2].first, 250, 1e-3);
  EXPECT_NEAR(p[2].second, 0.5e-6, 1e-3 * 0.5e-6);
}

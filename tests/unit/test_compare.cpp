// Comparing scans (compare.hpp): statistics against numpy (tests/reference/compare/, made by the
// committed script make_compare_reference.py), alignment against known shifts, line removal against a
// known tilt, the relative deviation against the closed-form steady state, and the multi-channel
// calibration against a hand-computed matrix product.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "scanbound/compare.hpp"
#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/signal.hpp"
#include "support.hpp"

namespace {

using namespace scanbound;
constexpr double pi = std::numbers::pi;

std::vector<double> difference_column(const std::string& name) {
  const CsvTable t = read_csv(test::source_path("tests/reference/compare/difference-" + name + ".csv"));
  return to_si(t.column("d", "test"), Quantity::length, "test");
}

TEST(CompareStats, MatchNumpyOnThreeSeries) {
  std::ifstream in(test::source_path("tests/reference/compare/expected.csv"));
  ASSERT_TRUE(in);
  std::string line;
  int cases = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.starts_with("case")) continue;
    std::stringstream ss(line);
    std::string name, cell;
    std::getline(ss, name, ',');
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 9u) << line;
    const auto d = difference_column(name);
    const std::optional<double> h = v[0] > 0 ? std::optional<double>(v[0]) : std::nullopt;
    const DifferenceStats s = difference_stats(d, h);
    const double tol = 1e-12 * v[7];  // relative to max |d|: the CSV's rounding only
    SCOPED_TRACE(name);
    EXPECT_EQ(s.count, d.size());
    EXPECT_NEAR(s.mean_m, v[1], tol);
    EXPECT_NEAR(s.mean_abs_m, v[2], tol);
    EXPECT_NEAR(s.median_m, v[3], tol);
    EXPECT_NEAR(s.mode_m, v[4], tol);
    EXPECT_NEAR(s.mode_bin_width_m, v[5], tol);
    EXPECT_NEAR(s.rms_m, v[6], tol);
    EXPECT_NEAR(s.max_abs_m, v[7], tol);
    EXPECT_NEAR(s.p95_m, v[8], tol);
    ++cases;
  }
  EXPECT_EQ(cases, 3);
}

TEST(CompareStats, SmallSeriesByHand) {
  // d = {3, -1, 2, 2}: mean 1.5, median (2 + 2)/2 = 2, |d| sorted {1, 2, 2, 3}: p95 at rank 2.85 =
  // 2 + 0.85 (3 - 2) = 2.85; rms sqrt(18/4). With bin 1: ceil(4/1) = 4 bins [-1,0) [0,1) [1,2) [2,3],
  // the last closed, hold 1, 0, 0, 3: mode 2.5.
  const std::vector<double> d = {3, -1, 2, 2};
  const DifferenceStats s = difference_stats(d, 1.0);
  EXPECT_DOUBLE_EQ(s.mean_m, 1.5);
  EXPECT_DOUBLE_EQ(s.median_m, 2.0);
  EXPECT_DOUBLE_EQ(s.p95_m, 2.85);
  EXPECT_DOUBLE_EQ(s.rms_m, std::sqrt(18.0 / 4));
  EXPECT_DOUBLE_EQ(s.max_abs_m, 3.0);
  EXPECT_DOUBLE_EQ(s.mode_m, 2.5);
  EXPECT_DOUBLE_EQ(s.mode_bin_width_m, 1.0);
  // All equal: one bin of width 0 at the value.
  const std::vector<double> c(5, 0.25);
  const DifferenceStats e = difference_stats(c);
  EXPECT_DOUBLE_EQ(e.mode_m, 0.25);
  EXPECT_DOUBLE_EQ(e.mode_bin_width_m, 0.0);
}

TEST(CompareStats, RejectEmptyNaNAndBadBin) {
  EXPECT_THROW((void)difference_stats(std::vector<double>{}), InputError);
  EXPECT_THROW((void)difference_stats(std::vector<double>{1, std::nan(""), 2}), InputError);
  try {
    (void)difference_stats(std::vector<double>{1, 2}, -1.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "CompareOptions.bin_width_m");
  }
}

// A smooth test profile: two sines and a bump (no period within the scan, so the correlation has one peak).
double shape(double x) {
  return 20e-6 * std::sin(2 * pi * x / 3.1e-3) + 7e-6 * std::sin(2 * pi * x / 0.77e-3 + 0.4) +
         (x > 4e-3 && x < 9e-3 ? 30e-6 * 0.5 * (1 - std::cos(2 * pi * (x - 4e-3) / 5e-3)) : 0);
}

SampledProfile sampled(double x0, double x1, double h, double shift, double tilt = 0, double offset = 0) {
  SampledProfile p;
  for (double x = x0; x <= x1 + 1e-12; x += h) {
    p.x.push_back(x);
    p.z.push_back(shape(x - shift) + offset + tilt * x);
  }
  return p;
}

TEST(CompareAlign, RecoversAKnownFractionalShift) {
  // measured(x) = shape(x - s0) on the grid of the reference: the result's shift is s0 (closed form),
  // here 12.34 grid steps; the parabola's sub-sample error is a small fraction of a step.
  const double h = 10e-6, s0 = 123.4e-6;
  CompareInput in;
  in.measured = sampled(1e-3, 11e-3, h, s0);
  in.reference = sampled_surface(sampled(0, 12e-3, h, 0));
  const CompareResult r = compare_scans(in);
  EXPECT_NEAR(r.shift_m, s0, 0.05 * h);
  EXPECT_GT(r.correlation, 0.99);
  // After the shift the difference is the linear interpolation's error only (h = 10 µm on a 0.77 mm
  // sine of 7 µm: (2 pi h / l)^2 / 8 * 7 µm = 6e-9 m), plus the residual shift times the slope.
  EXPECT_LT(r.stats.max_abs_m, 0.2e-6);
  EXPECT_DOUBLE_EQ(r.x_m.front(), in.measured.x.front());
}

TEST(CompareAlign, AgainstAModelSurfaceAndWithMaxShift) {
  // A scan of the paper's arc displaced by 0.3 mm, against the spec itself.
  const Surface arc = parse_surface_spec("paper-arc");
  SampledProfile m;
  for (double x = 0; x <= 90e-3; x += 20e-6) {
    m.x.push_back(x);
    m.z.push_back(arc.height(x - 0.3e-3));
  }
  CompareInput in;
  in.measured = m;
  in.reference = arc;
  const CompareResult r = compare_scans(in);
  EXPECT_NEAR(r.shift_m, 0.3e-3, 1e-6);
  // A max shift below it holds the shift at the bound.
  in.options.max_shift_m = 0.1e-3;
  EXPECT_LE(std::abs(compare_scans(in).shift_m), 0.1e-3 + 1e-12);
}

TEST(CompareAlign, RemovesTheLineOfATiltedScan) {
  // measured = shape + a + b x (the paper's inclined mirror): the removed line is (a, b) and the rest 0.
  const double a = 3e-6, b = 2e-3;
  CompareInput in;
  in.measured = sampled(0, 10e-3, 5e-6, 0, b, a);
  in.reference = sampled_surface(sampled(0, 10e-3, 5e-6, 0));
  in.options.remove_line = true;
  const CompareResult r = compare_scans(in);
  EXPECT_NEAR(r.shift_m, 0, 0.05 * 5e-6);
  EXPECT_NEAR(r.line_slope, b, 1e-6 * b);
  EXPECT_NEAR(r.line_offset_m, a, 1e-3 * a);
  EXPECT_LT(r.stats.max_abs_m, 0.05e-6);
  // Without line removal the difference is the line itself.
  in.options.remove_line = false;
  in.options.align = false;
  const CompareResult raw = compare_scans(in);
  EXPECT_NEAR(raw.stats.max_abs_m, a + b * 10e-3, 1e-9);
}

TEST(CompareAlign, SubtractsASystematicMap) {
  // measured = shape + runout(x); subtracting the runout leaves the interpolation error only.
  const Surface runout = parse_surface_spec("paper-runout");
  SampledProfile m = sampled(0, 5e-3, 2e-6, 0);
  for (std::size_t i = 0; i < m.x.size(); ++i) m.z[i] += runout.height(m.x[i]);
  CompareInput in;
  in.measured = m;
  in.reference = sampled_surface(sampled(0, 5e-3, 2e-6, 0));
  in.options.align = false;
  in.subtract = runout;
  const CompareResult r = compare_scans(in);
  EXPECT_TRUE(r.subtracted);
  EXPECT_LT(r.stats.max_abs_m, 1e-12);
}

TEST(CompareAlign, MismatchedLengthsAndNoOverlapAreErrors) {
  CompareInput in;
  in.measured = sampled(0, 10e-3, 10e-6, 0);
  in.reference = sampled_surface(sampled(0, 5e-3, 10e-6, 0));
  try {
    (void)compare_scans(in);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "CompareInput.reference");
    EXPECT_NE(std::string(e.what()).find("mismatched lengths"), std::string::npos) << e.what();
  }
  in.reference = sampled_surface(sampled(20e-3, 30e-3, 10e-6, 0));
  in.options.align = false;
  try {
    (void)compare_scans(in);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no overlap"), std::string::npos) << e.what();
  }
  in.measured.z[3] = std::nan("");
  try {
    (void)compare_scans(in);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "CompareInput.measured");
  }
}

TEST(CompareRelative, SteadyStateSinesAndTheModelsPrediction) {
  // A sine of spacing l scanned at v is indicated, in steady state, as A|H(jw)| sin(2 pi x/l + phi)
  // with w = 2 pi v / l (closed form). The aligned difference of two such scans is
  // A (|H1| - |H0|) sin(...): RMS A ||H1| - |H0|| / sqrt 2.
  const Probe p = probe_from_modal(50, 0.3);
  const double A = 40e-6, l = 2e-3, L = 40e-3;
  const std::vector<double> v = {5e-3, 30e-3, 60e-3};
  std::vector<SampledProfile> scans;
  std::vector<double> gain;
  for (double vi : v) {
    const auto H = frequency_response(p, 2 * pi * vi / l);
    gain.push_back(std::abs(H));
    SampledProfile s;
    for (double x = 0; x <= L + 1e-12; x += 5e-6) {
      s.x.push_back(x);
      s.z.push_back(A * std::abs(H) * std::sin(2 * pi * x / l + std::arg(H)));
    }
    scans.push_back(s);
  }
  RelativeInput in;
  in.slow = scans[0];
  in.fast = {scans[1], scans[2]};
  in.velocities_m_s = v;
  in.probe = p;
  const RelativeResult r = relative_deviation(in);
  ASSERT_EQ(r.entries.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const double expect = A * std::abs(gain[i + 1] - gain[0]);
    const auto& e = r.entries[i];
    EXPECT_NEAR(e.measured.stats.rms_m, expect / std::sqrt(2.0), 2e-3 * expect);
    EXPECT_NEAR(e.measured.stats.max_abs_m, expect, 5e-3 * expect);
    // The model: the slow scan (amplitude A|H0|) as the true surface, indicated at v_i and at v_0:
    // A |H0| (|H_i| - |H_0|) in steady state, plus the start-up transient (a few % of the RMS here).
    ASSERT_TRUE(e.predicted);
    const double model = A * gain[0] * std::abs(gain[i + 1] - gain[0]);
    EXPECT_NEAR(e.predicted->stats.rms_m, model / std::sqrt(2.0), 0.03 * model);
  }
  in.velocities_m_s = {5e-3, 30e-3};
  EXPECT_THROW((void)relative_deviation(in), InputError);
}

TEST(CompareChannels, CombineIsTheCalibrationRowTimesTheChannels) {
  // d = c_B B + c_D D + c_F F + offset, by hand: row 1 (1, 2, -1) V -> 1e-5 + 2 (-2e-6) - 3e-6 + 1e-7.
  const CsvTable t = parse_csv("t_s,B_V,D_V,F_V\n0,1,2,-1\n0.001,0.5,0,4\n", "rec");
  ChannelCalibration c;
  c.names = {"B", "D", "F"};
  c.unit = "V";
  c.coefficients = {1e-5, -2e-6, 3e-6};
  c.offset_m = 1e-7;
  ASSERT_TRUE(has_channels(t, c));
  const auto d = combine_channels(t, c, "rec");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0], 1e-5 * 1 - 2e-6 * 2 + 3e-6 * -1 + 1e-7, 1e-20);
  EXPECT_NEAR(d[1], 1e-5 * 0.5 - 2e-6 * 0 + 3e-6 * 4 + 1e-7, 1e-20);
  // Channels in a length unit are taken in m: 1 um x 0.5 + 2 um x 0.25.
  const CsvTable u = parse_csv("x_mm,B_um,D_um\n0,1,2\n", "rec");
  ChannelCalibration cu{{"B", "D"}, "um", {0.5, 0.25}, 0};
  EXPECT_NEAR(combine_channels(u, cu, "rec")[0], 0.5e-6 + 0.5e-6, 1e-20);
  // A wrong unit or a missing channel is an error naming the file.
  ChannelCalibration wrong = c;
  wrong.unit = "mV";
  EXPECT_THROW((void)combine_channels(t, wrong, "rec"), InputError);
  ChannelCalibration missing = c;
  missing.names[2] = "G";
  EXPECT_FALSE(has_channels(t, missing));
  EXPECT_THROW((void)combine_channels(t, missing, "rec"), InputError);
}

TEST(CompareChannels, ProbeFileTableRoundTrips) {
  const Probe p = parse_probe_toml(
      "[modal]\nnatural_frequency = \"144 Hz\"\ndamping_ratio = 0.0225\n"
      "[channels]\nnames = [\"B\", \"D\", \"F\"]\nunit = \"V\"\ncoefficients = [1e-5, -2e-6, 3e-6]\noffset = \"0.1um\"\n");
  ASSERT_TRUE(p.channels);
  EXPECT_EQ(p.channels->names, (std::vector<std::string>{"B", "D", "F"}));
  EXPECT_EQ(p.channels->coefficients, (std::vector<double>{1e-5, -2e-6, 3e-6}));
  EXPECT_NEAR(p.channels->offset_m, 1e-7, 1e-20);
  const Probe q = parse_probe_toml(probe_to_toml(p));
  ASSERT_TRUE(q.channels);
  EXPECT_EQ(q.channels->names, p.channels->names);
  EXPECT_EQ(q.channels->unit, "V");
  EXPECT_EQ(q.channels->coefficients, p.channels->coefficients);
  EXPECT_NEAR(q.channels->offset_m, 1e-7, 1e-20);
  EXPECT_THROW((void)parse_probe_toml("[modal]\nnatural_frequency = \"144 Hz\"\ndamping_ratio = 0.02\n"
                                      "[channels]\nnames = [\"B\", \"D\"]\nunit = \"V\"\ncoefficients = [1e-5]\n"),
               InputError);
}

}  // namespace

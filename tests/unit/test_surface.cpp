// Surfaces: analytic heights, slopes and curvatures against closed forms and finite differences; the
// paper's examples by their definitions; sums; sampled profiles (interpolation, CSV loading errors).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <random>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "support.hpp"

using namespace scanbound;
namespace fs = std::filesystem;

namespace {
constexpr double pi = std::numbers::pi;

// Central differences of order h^4 (Richardson): f'(x) and f''(x).
double d1(const std::function<double(double)>& f, double x, double h) {
  return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h);
}
double d2(const std::function<double(double)>& f, double x, double h) {
  return (-f(x + 2 * h) + 16 * f(x + h) - 30 * f(x) + 16 * f(x - h) - f(x - 2 * h)) / (12 * h * h);
}

// Checks slope and curvature of s against finite differences of its height (and of its slope) at x.
void expect_derivatives_match(const Surface& s, double x, double h, double scale_slope, double scale_curv) {
  auto z = [&](double u) { return s.height(u); };
  auto zp = [&](double u) { return s.slope(u); };
  EXPECT_NEAR(s.slope(x), d1(z, x, h), 1e-7 * scale_slope) << "x = " << x;
  EXPECT_NEAR(s.curvature(x), d1(zp, x, h), 1e-7 * scale_curv) << "x = " << x;
  EXPECT_NEAR(s.curvature(x), d2(z, x, h), 1e-5 * scale_curv) << "x = " << x;
}

using scanbound::test::expect_input_error;
}  // namespace

TEST(Surface, SineHeightSlopeCurvature) {
  const double A = 40e-6, l = 2e-3, ph = 0.7;
  const Surface s = sine_surface(A, l, ph, 10e-3);
  const double k = 2 * pi / l;
  for (double x = 0; x <= 10e-3; x += 0.37e-3) {
    EXPECT_NEAR(s.height(x), A * std::sin(k * x + ph), 1e-15 * A);
    EXPECT_NEAR(s.slope(x), A * k * std::cos(k * x + ph), 1e-13 * A * k);
    EXPECT_NEAR(s.curvature(x), -A * k * k * std::sin(k * x + ph), 1e-12 * A * k * k);
    expect_derivatives_match(s, x, 1e-5, A * k, A * k * k);
  }
  EXPECT_DOUBLE_EQ(s.length(), 10e-3);
  EXPECT_DOUBLE_EQ(s.shortest_feature(), l);
  EXPECT_DOUBLE_EQ(s.period(), l);
  EXPECT_EQ(s.start(), 0.0);
  EXPECT_EQ(s.sampled(), nullptr);
  EXPECT_EQ(sine_surface(A, l).length(), 0.0);  // unbounded
}

TEST(Surface, PaperExamplesByDefinition) {
  // paper-sine: 80 um peak-to-valley (A = 40 um), 2 mm spacing, 10 mm long
  const Surface ps = parse_surface_spec("paper-sine");
  EXPECT_DOUBLE_EQ(ps.length(), 10e-3);
  for (double x = 0; x < 10e-3; x += 0.13e-3) EXPECT_NEAR(ps.height(x), 40e-6 * std::sin(2 * pi * x / 2e-3), 1e-18);

  // paper-arc: z = 100 um (1 - cos(2 pi (x - 30 mm)/30 mm)) on [30, 60] mm, flat 0 elsewhere, 90 mm
  const Surface arc = parse_surface_spec("paper-arc");
  EXPECT_DOUBLE_EQ(arc.length(), 90e-3);
  for (double x = 0; x <= 90e-3; x += 0.1e-3) {
    const double zref = (x >= 30e-3 && x <= 60e-3) ? 100e-6 * (1 - std::cos(2 * pi * (x - 30e-3) / 30e-3)) : 0.0;
    EXPECT_NEAR(arc.height(x), zref, 1e-18) << x;
  }
  EXPECT_NEAR(arc.height(45e-3), 200e-6, 1e-18);  // 200 um high
  EXPECT_NEAR(arc.height(37.5e-3), 100e-6, 1e-17);
  EXPECT_EQ(arc.height(10e-3), 0.0);
  EXPECT_EQ(arc.height(75e-3), 0.0);
  EXPECT_EQ(arc.slope(10e-3), 0.0);
  // derivatives inside the bump, against finite differences
  const double k = 2 * pi / 30e-3;
  for (double x = 30.5e-3; x < 59.5e-3; x += 1.1e-3) expect_derivatives_match(arc, x, 1e-5, 100e-6 * k, 100e-6 * k * k);
  // slope is continuous (zero) at the ends, curvature jumps to h/2 k^2 there
  EXPECT_NEAR(arc.slope(30e-3), 0.0, 1e-15);
  EXPECT_NEAR(arc.slope(60e-3), 0.0, 1e-15);
  EXPECT_NEAR(arc.curvature(30e-3 + 1e-9), 100e-6 * k * k, 1e-6 * 100e-6 * k * k);

  // paper-runout: 1 um amplitude at 170 um pitch
  const Surface ro = parse_surface_spec("paper-runout");
  for (double x = 0; x < 1e-3; x += 7e-6) EXPECT_NEAR(ro.height(x), 1e-6 * std::sin(2 * pi * x / 170e-6), 1e-18);
  EXPECT_DOUBLE_EQ(ro.shortest_feature(), 170e-6);

  EXPECT_EQ(builtin_surface_names(), (std::vector<std::string>{"paper-sine", "paper-arc", "paper-runout"}));
}

TEST(Surface, SpecParsing) {
  const Surface a = parse_surface_spec("sine:amplitude=40um,spacing=2mm");
  const Surface b = parse_surface_spec("sine:peak-to-valley=80um,spacing=2mm");
  for (double x = 0; x < 4e-3; x += 0.3e-3) {
    EXPECT_NEAR(a.height(x), 40e-6 * std::sin(pi * x / 1e-3), 1e-18);
    EXPECT_NEAR(b.height(x), a.height(x), 1e-18);
  }
  const Surface c = parse_surface_spec("sine:amplitude=1e+1um,spacing=0.5mm,phase=0.5,length=7mm");
  EXPECT_NEAR(c.height(0.1e-3), 10e-6 * std::sin(2 * pi * 0.1e-3 / 0.5e-3 + 0.5), 1e-18);
  EXPECT_DOUBLE_EQ(c.length(), 7e-3);
  const Surface bump = parse_surface_spec("bump:height=50um,width=10mm,start=5mm,length=30mm");
  EXPECT_NEAR(bump.height(10e-3), 50e-6, 1e-18);
  EXPECT_EQ(bump.height(4e-3), 0.0);
  EXPECT_DOUBLE_EQ(bump.length(), 30e-3);
  const Surface tilt = parse_surface_spec("tilt:slope=0.01");
  EXPECT_NEAR(tilt.height(3e-3), 3e-5, 1e-18);

  // bad specs: each an InputError naming what is wrong
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40,spacing=2mm"); }, {"amplitude", "40", "unit"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um,spacing=2"); }, {"spacing", "unit"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um,spacing=0mm"); }, {"spacing", "0"});
  expect_input_error([] { (void)parse_surface_spec("paper-sine+"); }, {"paper-sine+", "empty term", "A+B"});
  expect_input_error([] { (void)parse_surface_spec("+paper-arc"); }, {"+paper-arc", "empty term"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um,spacing=-2mm"); }, {"spacing", "-2 mm", "must be a length > 0"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um,spacing=nanmm"); }, {"spacing", "finite"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um"); }, {"spacing", "required"});
  expect_input_error([] { (void)parse_surface_spec("sine:spacing=2mm"); }, {"amplitude", "peak-to-valley"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um,peak-to-valley=80um,spacing=2mm"); },
                     {"amplitude", "peak-to-valley"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um,spacing=2mm,colour=red"); }, {"colour"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um,spacing=2mm,length=-1mm"); }, {"length"});
  expect_input_error([] { (void)parse_surface_spec("square:amplitude=40um,spacing=2mm"); }, {"square", "not a known surface kind"});
  expect_input_error([] { (void)parse_surface_spec("paper-circle"); }, {"paper-circle"});
  expect_input_error([] { (void)parse_surface_spec("paper-arc:height=1um"); }, {"no parameters"});
  expect_input_error([] { (void)parse_surface_spec(""); }, {"surface"});
  expect_input_error([] { (void)parse_surface_spec("bump:height=50um,width=0mm"); }, {"width"});
  expect_input_error([] { (void)parse_surface_spec("sine:amplitude=40um,spacing=2mm+"); }, {"surface"});
}

TEST(Surface, SumsAddHeightsSlopesCurvatures) {
  const Surface s1 = sine_surface(40e-6, 2e-3, 0, 10e-3);
  const Surface s2 = sine_surface(1e-6, 0.5e-3, 0.3, 0);
  const Surface s3 = tilt_surface(2e-3);
  const Surface sum = sum_surface({s1, s2, s3});
  for (double x = 0; x < 10e-3; x += 0.23e-3) {
    EXPECT_NEAR(sum.height(x), s1.height(x) + s2.height(x) + s3.height(x), 1e-18);
    EXPECT_NEAR(sum.slope(x), s1.slope(x) + s2.slope(x) + s3.slope(x), 1e-15);
    EXPECT_NEAR(sum.curvature(x), s1.curvature(x) + s2.curvature(x) + s3.curvature(x), 1e-12);
    expect_derivatives_match(sum, x, 2e-6, 0.13, 160);
  }
  EXPECT_DOUBLE_EQ(sum.length(), 10e-3);
  EXPECT_DOUBLE_EQ(sum.shortest_feature(), 0.5e-3);
  EXPECT_EQ(sum.components().size(), 3u);
  EXPECT_EQ(sum.period(), 0.0);  // a tilt is not periodic
  EXPECT_DOUBLE_EQ(sum_surface({s1, s2}).period(), 2e-3);  // 0.5 mm divides 2 mm
  EXPECT_EQ(sum_surface({s1, sine_surface(1e-6, 0.7e-3)}).period(), 0.0);

  // the spec form "A+B"
  const Surface p = parse_surface_spec("paper-sine+paper-runout");
  for (double x = 0; x < 2e-3; x += 0.011e-3)
    EXPECT_NEAR(p.height(x), 40e-6 * std::sin(2 * pi * x / 2e-3) + 1e-6 * std::sin(2 * pi * x / 170e-6), 1e-18);
  EXPECT_EQ(p.components().size(), 2u);
  EXPECT_DOUBLE_EQ(p.length(), 10e-3);
}

TEST(Surface, SampledLinearInterpolation) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.2, 1.0), Z(-5e-6, 5e-6);
  SampledProfile prof;
  double x = 1e-3;
  for (int i = 0; i < 50; ++i) {
    prof.x.push_back(x);
    prof.z.push_back(Z(rng));
    x += U(rng) * 1e-4;
  }
  const Surface s = sampled_surface(prof);
  ASSERT_NE(s.sampled(), nullptr);
  EXPECT_DOUBLE_EQ(s.start(), 1e-3);
  EXPECT_NEAR(s.length(), prof.x.back() - prof.x.front(), 1e-18);
  double min_dx = 1;
  for (std::size_t i = 0; i + 1 < prof.x.size(); ++i) {
    min_dx = std::min(min_dx, prof.x[i + 1] - prof.x[i]);
    EXPECT_NEAR(s.height(prof.x[i]), prof.z[i], 1e-20);
    for (double f : {0.25, 0.5, 0.9}) {
      const double xq = prof.x[i] + f * (prof.x[i + 1] - prof.x[i]);
      EXPECT_NEAR(s.height(xq), prof.z[i] + f * (prof.z[i + 1] - prof.z[i]), 1e-18);
    }
  }
  EXPECT_NEAR(s.shortest_feature(), min_dx, 1e-18);
  // constant outside the span
  EXPECT_DOUBLE_EQ(s.height(0.0), prof.z.front());
  EXPECT_DOUBLE_EQ(s.height(1.0), prof.z.back());
}

TEST(Surface, SampledSlopeAndCurvatureAreExactForQuadratics) {
  // z = c0 + c1 x + c2 x^2 on a non-uniform grid: three-point differences are exact.
  const double c0 = 1e-6, c1 = 3e-3, c2 = 0.8;
  SampledProfile prof;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.5, 1.5);
  for (double x = 0; x < 5e-3; x += U(rng) * 1e-4) {
    prof.x.push_back(x);
    prof.z.push_back(c0 + c1 * x + c2 * x * x);
  }
  const Surface s = sampled_surface(prof);
  for (double xi : prof.x) {
    EXPECT_NEAR(s.slope(xi), c1 + 2 * c2 * xi, 1e-12);
    EXPECT_NEAR(s.curvature(xi), 2 * c2, 1e-7);
  }
  // slope of a finely sampled sine converges to the analytic slope
  SampledProfile sp;
  const double A = 10e-6, l = 1e-3, dx = 1e-6;
  for (double x = 0; x <= 3e-3; x += dx) {
    sp.x.push_back(x);
    sp.z.push_back(A * std::sin(2 * pi * x / l));
  }
  const Surface ss = sampled_surface(sp);
  const double k = 2 * pi / l;
  for (double x = 0.1e-3; x < 2.9e-3; x += 0.0731e-3) {
    EXPECT_NEAR(ss.slope(x), A * k * std::cos(k * x), 1e-3 * A * k);
    EXPECT_NEAR(ss.curvature(x), -A * k * k * std::sin(k * x), 1e-3 * A * k * k);
  }
}

TEST(Surface, SampledProfileRules) {
  expect_input_error([] { (void)sampled_surface({{0.0}, {0.0}}); }, {"at least 2"});
  expect_input_error([] { (void)sampled_surface({{0.0, 1e-3}, {0.0}}); }, {"profile"});
  expect_input_error([] { (void)sampled_surface({{0.0, 1e-3, 1e-3}, {0.0, 1e-6, 2e-6}}); }, {"row 3", "strictly increasing"});
  expect_input_error([] { (void)sampled_surface({{0.0, 2e-3, 1e-3}, {0.0, 1e-6, 2e-6}}); }, {"row 3", "strictly increasing"});
  expect_input_error([] { (void)sampled_surface({{0.0, 1e-3}, {0.0, NAN}}); }, {"not finite"});
}

// ---- CSV profiles ------------------------------------------------------------------------------

TEST(SurfaceCsv, LoadsWithUnits) {
  const auto dir = test::temp_dir("surface-csv");
  const auto p = (dir / "prof.csv").string();
  test::write_text(p, "x_mm,z_um\n0,0\n0.5,2\n1.5,-1\n2,0.5\n");
  const Surface s = load_surface_csv(p);
  EXPECT_NEAR(s.height(0.5e-3), 2e-6, 1e-18);
  EXPECT_NEAR(s.height(1.0e-3), 0.5e-6, 1e-18);  // halfway between 2 and -1 um
  EXPECT_NEAR(s.length(), 2e-3, 1e-18);
  // the same through the spec parser, and with bracketed units, CRLF, comments and µm
  const Surface s2 = parse_surface_spec(p);
  EXPECT_NEAR(s2.height(1.75e-3), -0.25e-6, 1e-18);
  const auto q = (dir / "prof2.csv").string();
  test::write_text(q, "# a comment\r\nx [mm],z [\xC2\xB5m]\r\n0,0\r\n1,4\r\n");
  EXPECT_NEAR(load_surface_csv(q).height(0.25e-3), 1e-6, 1e-18);
  fs::remove_all(dir);
}

TEST(SurfaceCsv, BadFiles) {
  const auto dir = test::temp_dir("surface-csv-bad");
  auto file = [&](const std::string& name, const std::string& text) {
    const auto p = (dir / name).string();
    test::write_text(p, text);
    return p;
  };
  const std::string missing = (dir / "missing.csv").string();
  expect_input_error([&] { (void)load_surface_csv(missing); }, {missing, "does not exist"});
  expect_input_error([&] { (void)parse_surface_spec(missing); }, {missing, "does not exist"});
  const auto empty = file("empty.csv", "");
  expect_input_error([&] { (void)load_surface_csv(empty); }, {empty, "empty"});
  const auto blank = file("blank.csv", "\n\n# only a comment\n");
  expect_input_error([&] { (void)load_surface_csv(blank); }, {blank, "empty"});
  const auto noheader = file("noheader.csv", "0,0\n1,2\n");
  expect_input_error([&] { (void)load_surface_csv(noheader); }, {noheader, "header"});
  const auto nounit = file("nounit.csv", "x,z\n0,0\n1,2\n");
  expect_input_error([&] { (void)load_surface_csv(nounit); }, {nounit, "unit"});
  const auto halfunit = file("halfunit.csv", "x_mm,z\n0,0\n1,2\n");
  expect_input_error([&] { (void)load_surface_csv(halfunit); }, {halfunit, "'z'", "unit"});
  const auto badunit = file("badunit.csv", "x_s,z_um\n0,0\n1,2\n");
  expect_input_error([&] { (void)load_surface_csv(badunit); }, {badunit, "unit"});
  const auto nonnum = file("nonnum.csv", "x_mm,z_um\n0,0\n1,abc\n2,1\n");
  expect_input_error([&] { (void)load_surface_csv(nonnum); }, {nonnum, "abc", "line 3", "not a number"});
  const auto nancell = file("nancell.csv", "x_mm,z_um\n0,0\n1,nan\n");
  expect_input_error([&] { (void)load_surface_csv(nancell); }, {nancell, "line 3"});
  const auto ragged = file("ragged.csv", "x_mm,z_um\n0,0\n1\n");
  expect_input_error([&] { (void)load_surface_csv(ragged); }, {ragged, "line 3"});
  const auto nonincr = file("nonincr.csv", "x_mm,z_um\n0,0\n2,1\n1,2\n");
  expect_input_error([&] { (void)load_surface_csv(nonincr); }, {nonincr, "strictly increasing"});
  const auto repeated = file("repeated.csv", "x_mm,z_um\n0,0\n1,1\n1,2\n");
  expect_input_error([&] { (void)load_surface_csv(repeated); }, {repeated, "strictly increasing"});
  const auto onerow = file("onerow.csv", "x_mm,z_um\n0,0\n");
  expect_input_error([&] { (void)load_surface_csv(onerow); }, {onerow, "at least 2 rows"});
  const auto headeronly = file("headeronly.csv", "x_mm,z_um\n");
  expect_input_error([&] { (void)load_surface_csv(headeronly); }, {headeronly, "at least 2 rows"});
  const auto onecol = file("onecol.csv", "x_mm\n0\n1\n");
  expect_input_error([&] { (void)load_surface_csv(onecol); }, {onecol, "column"});
  expect_input_error([&] { (void)load_surface_csv(dir.string()); }, {"directory"});
  fs::remove_all(dir);
}

// The sampled surface remembers where its last query fell (a scan asks for increasing x); queries in
// any order, near and far, give the interpolation of the interval found by plain bisection here.
TEST(Surface, SampledQueriesInAnyOrderMatchBisection) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> gap(0.2e-6, 3e-6), u(0, 1);
  SampledProfile p;
  double x = -1e-3;
  for (int i = 0; i < 5000; ++i) {
    p.x.push_back(x);
    p.z.push_back(1e-6 * std::sin(x * 3e3) + 1e-7 * u(rng));
    x += gap(rng);
  }
  const Surface s = sampled_surface(p);
  auto reference = [&](double q) {
    if (q <= p.x.front()) return p.z.front();
    if (q >= p.x.back()) return p.z.back();
    const std::size_t i = static_cast<std::size_t>(std::upper_bound(p.x.begin(), p.x.end(), q) - p.x.begin()) - 1;
    return p.z[i] + (q - p.x[i]) / (p.x[i + 1] - p.x[i]) * (p.z[i + 1] - p.z[i]);
  };
  const double lo = p.x.front() - 1e-4, hi = p.x.back() + 1e-4;
  std::vector<double> qs;
  for (int k = 0; k < 20000; ++k) qs.push_back(lo + (hi - lo) * u(rng));                // random jumps
  for (int k = 0; k < 20000; ++k) qs.push_back(lo + (hi - lo) * k / 20000.0);           // a forward scan
  for (int k = 0; k < 2000; ++k) qs.push_back(hi - (hi - lo) * k / 2000.0);             // a backward one
  for (std::size_t k = 0; k < 200; ++k) qs.push_back(p.x[k * 20]);                      // exactly on knots
  for (double q : qs) ASSERT_DOUBLE_EQ(s.height(q), reference(q)) << "x = " << q;
}

// ---- the user-defined surface (extension point) --------------------------------------------------

TEST(FunctionSurface, BehavesAsTheSameShapeBuiltIn) {
  const double A = 40e-6, l = 2e-3, k = 2 * std::numbers::pi / l;
  scanbound::SurfaceFunction f;
  f.height = [=](double x) { return A * std::sin(k * x); };
  f.slope = [=](double x) { return A * k * std::cos(k * x); };
  f.curvature = [=](double x) { return -A * k * k * std::sin(k * x); };
  f.length_m = 10e-3;
  f.shortest_feature_m = l;
  f.period_m = l;
  f.description = "my sine";
  const scanbound::Surface user = scanbound::function_surface(f);
  const scanbound::Surface built = scanbound::sine_surface(A, l, 0, 10e-3);
  EXPECT_EQ(user.description(), "my sine");
  EXPECT_EQ(user.period(), l);
  EXPECT_EQ(user.length(), 10e-3);
  for (double x : {0.0, 0.3e-3, 1.7e-3, 9.9e-3}) {
    EXPECT_NEAR(user.height(x), built.height(x), 1e-18);
    EXPECT_NEAR(user.slope(x), built.slope(x), 1e-14);
    EXPECT_NEAR(user.curvature(x), built.curvature(x), 1e-9);
  }
  // The engine sees the same scan: the simulated deviation agrees to rounding.
  const scanbound::Probe p = scanbound::builtin_probe("paper-table1");
  const auto a = scanbound::simulate(p, user, scanbound::uniform_motion(0.1));
  const auto b = scanbound::simulate(p, built, scanbound::uniform_motion(0.1));
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_NEAR(a.max_abs_deviation_m, b.max_abs_deviation_m, 1e-12 * b.max_abs_deviation_m + 1e-18);
}

TEST(FunctionSurface, MissingPartsAreErrorsNamingTheField) {
  scanbound::SurfaceFunction f;
  scanbound::test::expect_input_error([&] { (void)scanbound::function_surface(f); }, {"SurfaceFunction.height", "required"});
  f.height = [](double) { return 0.0; };
  scanbound::test::expect_input_error([&] { (void)scanbound::function_surface(f); }, {"SurfaceFunction.slope"});
  f.slope = [](double) { return 0.0; };
  scanbound::test::expect_input_error([&] { (void)scanbound::function_surface(f); }, {"SurfaceFunction.curvature"});
  f.curvature = [](double) { return 0.0; };
  scanbound::test::expect_input_error([&] { (void)scanbound::function_surface(f); },
                                      {"SurfaceFunction.shortest_feature_m", "0", "> 0"});
  f.shortest_feature_m = 1e-3;
  f.length_m = -1;
  scanbound::test::expect_input_error([&] { (void)scanbound::function_surface(f); }, {"SurfaceFunction.length_m"});
  f.length_m = 0;
  f.period_m = NAN;
  scanbound::test::expect_input_error([&] { (void)scanbound::function_surface(f); }, {"SurfaceFunction.period_m"});
}

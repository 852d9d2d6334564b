// CLI: `curve`, `accel` and `simulate` through the built program. Output values against closed forms
// and Boost.Odeint written here; every bad input of issue 2's list: exit 2, a message naming the
// parameter, the value and the rule, and no output file left behind.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "reference/odeint_reference.hpp"
#include "support.hpp"

using scanbound::test::quote;
using scanbound::test::run_cli;
using scanbound::test::run_json;
namespace fs = std::filesystem;
using nlohmann::json;
using cd = std::complex<double>;

namespace {
constexpr double pi = std::numbers::pi;
// paper-table1 (the default probe): w_n = sqrt(k_sp/J), xi = 0.02
const double kWn = std::sqrt(22.234 / 2.2e-5);
constexpr double kXi = 0.02;



void expect_bad_input(const std::string& args, const std::vector<std::string>& fragments) {
  SCOPED_TRACE(args);
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << "stdout: " << r.out.substr(0, 300) << "\nstderr: " << r.err;
  EXPECT_FALSE(r.err.empty());
  for (const auto& f : fragments) EXPECT_NE(r.err.find(f), std::string::npos) << "'" << f << "' missing in: " << r.err;
}

cd H_of(double wn, double xi, double w) {
  const cd s(0, w);
  return wn * wn / (s * s + 2 * xi * wn * s + wn * wn);
}

// Own CSV reader: header cells, then rows of doubles.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};
Csv read_csv_file(const fs::path& p) {
  Csv c;
  std::ifstream f(p);
  std::string line;
  bool first = true;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> row;
    while (std::getline(ss, cell, ',')) {
      if (first)
        c.header.push_back(cell);
      else
        row.push_back(std::stod(cell));
    }
    if (!first) c.rows.push_back(row);
    first = false;
  }
  return c;
}

// Allowable velocity for the amplitude measure, rising branch |H| = 1 + T (first root of a quadratic
// in q = (w/w_n)^2), and for the form measure |H - 1| = T (T < 1); both as r = w/w_n.
double r_amplitude(double xi, double T) {
  const double b = 1 - 2 * xi * xi, c = 1 - 1 / ((1 + T) * (1 + T));
  return std::sqrt(c / (b + std::sqrt(b * b - c)));
}
double r_form(double xi, double T) {
  const double a = 1 - T * T, B = 4 * xi * xi * a + 2 * T * T;
  return std::sqrt(2 * T * T / (B + std::sqrt(B * B + 4 * a * T * T)));
}

// The quantity after `label` in human-readable output, e.g. "110.5 nm" -> 1.105e-7 [SI]; NaN if absent.
double quantity_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  if (at == std::string::npos) return std::nan("");
  std::istringstream in(text.substr(at + label.size()));
  double value;
  std::string unit;
  if (!(in >> value >> unit)) return std::nan("");
  while (!unit.empty() && (unit.back() == ';' || unit.back() == ',')) unit.pop_back();
  static const std::vector<std::pair<std::string, double>> factors = {
      {"nm", 1e-9}, {"µm", 1e-6}, {"mm", 1e-3}, {"m", 1.0}, {"µm/s", 1e-6}, {"mm/s", 1e-3}, {"m/s", 1.0},
      {"µs", 1e-6}, {"ms", 1e-3}, {"s", 1.0}};
  for (const auto& [u, f] : factors)
    if (unit == u) return value * f;
  return std::nan("");
}

// The header of one acceleration's block in `accel` text output.
std::string fmt_accel(double a_m_s2) {
  std::ostringstream o;
  o << "a = " << a_m_s2 * 1e3 << " mm/s^2";
  return o.str();
}
}  // namespace

// ---- curve -------------------------------------------------------------------------------------

TEST(CliCurve, PaperA80Over2AgainstClosedForms) {
  const double A = 40e-6, l = 2e-3;
  const json j = run_json("curve --amplitude 40um --spacing 2mm --json");
  const double fn = kWn / (2 * pi);
  const double vr = fn * std::sqrt(1 - 2 * kXi * kXi) * l;
  EXPECT_NEAR(j.at("resonance_velocity_m_s").get<double>(), vr, 1e-9 * vr);
  const double va = r_amplitude(kXi, 1e-6 / A) * fn * l;
  EXPECT_NEAR(j.at("allowable_velocity_m_s").get<double>(), va, 1e-9 * va);
  EXPECT_NEAR(va, 0.050, 0.0005);  // the paper reads about 48 mm/s
  // stages I, II, III split at the allowable and the resonance velocity
  const auto& st = j.at("stages");
  ASSERT_EQ(st.size(), 3u);
  const double bounds[4] = {2e-3, va, vr, 0.6};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(st[i].at("stage").get<int>(), i + 1);
    EXPECT_NEAR(st[i].at("from_m_s").get<double>(), bounds[i], 1e-9 * bounds[i]);
    EXPECT_NEAR(st[i].at("to_m_s").get<double>(), bounds[i + 1], 1e-9 * bounds[i + 1]);
  }
  // points: 600 velocities 2..600 mm/s with the steady response from H(jw)
  const auto& pts = j.at("points");
  ASSERT_EQ(pts.size(), 600u);
  for (std::size_t i = 0; i < pts.size(); i += 7) {
    const auto& p = pts[i];
    const double v = 2e-3 + (0.6 - 2e-3) * static_cast<double>(i) / 599;
    EXPECT_NEAR(p.at("velocity_m_s").get<double>(), v, 1e-12);
    EXPECT_NEAR(p.at("frequency_hz").get<double>(), v / l, 1e-9);
    const cd H = H_of(kWn, kXi, 2 * pi * v / l);
    const double tol = 1e-12 * A * std::abs(H);
    EXPECT_NEAR(p.at("indicated_amplitude_m").get<double>(), A * std::abs(H), tol);
    EXPECT_NEAR(p.at("amplitude_deviation_m").get<double>(), A * (std::abs(H) - 1), tol);
    EXPECT_NEAR(p.at("form_deviation_m").get<double>(), A * std::abs(H - 1.0), tol);
    EXPECT_NEAR(p.at("form_lag_deviation_m").get<double>(),
                A * std::abs(H * std::exp(cd(0, 2 * pi * v / l * 2 * kXi / kWn)) - 1.0), tol);
    EXPECT_NEAR(p.at("phase_rad").get<double>(), std::arg(H), 1e-12);
  }
  // peak-to-valley 80 um is the same surface
  const json k = run_json("curve --peak-to-valley 80um --spacing 2mm --points 3 --json");
  EXPECT_NEAR(k.at("allowable_velocity_m_s").get<double>(), va, 1e-9 * va);
  EXPECT_EQ(k.at("points").size(), 3u);
}

TEST(CliCurve, MeasuresAndProbes) {
  const double A = 40e-6, l = 2e-3;
  const double fn = kWn / (2 * pi);
  // form: |H - 1| = T
  const json f = run_json("curve --amplitude 40um --spacing 2mm --measure form --tolerance 0.5um --points 2 --json");
  EXPECT_NEAR(f.at("allowable_velocity_m_s").get<double>(), r_form(kXi, 0.5e-6 / A) * fn * l, 1e-9 * 1e-3);
  EXPECT_EQ(f.at("measure"), "form");
  // form-lag: the deviation at the allowable velocity equals the tolerance
  const json g = run_json("curve --amplitude 40um --spacing 2mm --measure form-lag --tolerance 0.5um --points 2 --json");
  const double v = g.at("allowable_velocity_m_s").get<double>(), w = 2 * pi * v / l;
  EXPECT_NEAR(A * std::abs(H_of(kWn, kXi, w) * std::exp(cd(0, w * 2 * kXi / kWn)) - 1.0), 0.5e-6, 1e-9 * 0.5e-6);
  // another probe, given in rad/s, and velocities in mm/min
  const json e = run_json("--probe paper-eq10 curve --amplitude 10um --spacing 0.5mm --velocities 60mm/min:6m/min "
                          "--points 5 --tolerance 0.2um --json");
  const double wn = std::sqrt(222300 / 0.22), xi = 8.9573 / (2 * std::sqrt(222300 * 0.22));
  EXPECT_NEAR(e.at("allowable_velocity_m_s").get<double>(), r_amplitude(xi, 0.02) * wn / (2 * pi) * 0.5e-3, 1e-12);
  EXPECT_NEAR(e.at("points")[0].at("velocity_m_s").get<double>(), 1e-3, 1e-15);
  EXPECT_NEAR(e.at("points")[4].at("velocity_m_s").get<double>(), 0.1, 1e-15);
}

TEST(CliCurve, UnboundedAllowableIsNull) {
  const auto dir = scanbound::test::temp_dir("cli-curve-unb");
  scanbound::test::write_text(dir / "heavy.toml", "[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 2.0\n");
  const auto r = run_cli("--probe " + quote(dir / "heavy.toml") +
                         " curve --amplitude 1um --spacing 1mm --measure form --tolerance 5um --points 2 --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;  // an unbounded allowable velocity is an answer, not a failure
  const json j = json::parse(r.out);
  EXPECT_TRUE(j.at("allowable_velocity_m_s").is_null());
  EXPECT_EQ(j.at("allowable_status"), "unbounded");
  EXPECT_TRUE(j.at("resonance_velocity_m_s").is_null());  // no peak for xi >= 1/sqrt 2
  // the whole range is stage I: the deviation stays within the tolerance everywhere
  ASSERT_EQ(j.at("stages").size(), 1u);
  EXPECT_EQ(j.at("stages")[0].at("stage"), 1);
  EXPECT_NEAR(j.at("stages")[0].at("from_m_s").get<double>(), 2e-3, 1e-15);
  EXPECT_NEAR(j.at("stages")[0].at("to_m_s").get<double>(), 0.6, 1e-15);
  // the same in text: no nan, the reason given
  const auto t = run_cli("--probe " + quote(dir / "heavy.toml") +
                         " curve --amplitude 1um --spacing 1mm --measure form --tolerance 5um --points 2");
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_EQ(t.out.find(" nan"), std::string::npos) << t.out;
  for (const char* f : {"resonance velocity   none", "no peak", "allowable velocity   unbounded", "never exceeds 5 µm",
                        "stage I             2 mm/s .. 600 mm/s"})
    EXPECT_NE(t.out.find(f), std::string::npos) << f << " missing in:\n" << t.out;
  EXPECT_EQ(t.out.find("stage II"), std::string::npos) << t.out;
  fs::remove_all(dir);
}

TEST(CliCurve, CsvOutput) {
  const auto dir = scanbound::test::temp_dir("cli-curve-csv");
  const auto out = dir / "curve.csv";
  const auto r = run_cli("curve --amplitude 40um --spacing 2mm --points 50 -o " + quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mm/s"), std::string::npos) << r.out;  // human-readable, with units
  const Csv c = read_csv_file(out);
  EXPECT_EQ(c.header, (std::vector<std::string>{"velocity_m_s", "frequency_hz", "indicated_amplitude_m", "amplitude_deviation_m",
                                                "form_deviation_m", "form_lag_deviation_m", "phase_rad"}));
  ASSERT_EQ(c.rows.size(), 50u);
  for (const auto& row : c.rows) {
    const cd H = H_of(kWn, kXi, 2 * pi * row[0] / 2e-3);
    EXPECT_NEAR(row[1], row[0] / 2e-3, 1e-9);
    EXPECT_NEAR(row[2], 40e-6 * std::abs(H), 1e-17);
    EXPECT_NEAR(row[4], 40e-6 * std::abs(H - 1.0), 1e-17);
  }
  fs::remove_all(dir);
}

TEST(CliCurveErrors, EveryBadInput) {
  const std::string base = "curve --amplitude 40um --spacing 2mm ";
  // bare numbers, unknown units, NaN/inf
  expect_bad_input("curve --amplitude 40um --spacing 2", {"--spacing", "'2'", "unit", "mm"});
  expect_bad_input("curve --amplitude 40 --spacing 2mm", {"--amplitude", "'40'", "unit"});
  expect_bad_input("curve --peak-to-valley 80 --spacing 2mm", {"--peak-to-valley", "80", "unit"});
  expect_bad_input("curve --amplitude 40um --spacing 2furlong", {"--spacing", "furlong", "unit"});
  expect_bad_input("curve --amplitude 40um --spacing nanmm", {"--spacing", "nan", "finite"});
  expect_bad_input("curve --amplitude 40um --spacing infmm", {"--spacing", "inf", "finite"});
  expect_bad_input("curve --amplitude nanum --spacing 2mm", {"--amplitude", "finite"});
  expect_bad_input(base + "--tolerance 1", {"--tolerance", "unit"});
  expect_bad_input(base + "--tolerance nanum", {"--tolerance", "finite"});
  // zero / negative
  expect_bad_input("curve --amplitude 40um --spacing 0mm", {"--spacing", "0mm", "> 0"});
  expect_bad_input("curve --amplitude 40um --spacing -2mm", {"--spacing", "-2mm", "> 0"});
  expect_bad_input("curve --amplitude 0um --spacing 2mm", {"--amplitude", "0um", "> 0"});
  expect_bad_input("curve --amplitude -4um --spacing 2mm", {"--amplitude", "-4um", "> 0"});
  expect_bad_input(base + "--tolerance 0um", {"--tolerance", "0um", "> 0"});
  expect_bad_input(base + "--tolerance -1um", {"--tolerance", "-1um", "> 0"});
  // velocity range
  expect_bad_input(base + "--velocities 0mm/s:600mm/s", {"--velocities", "0mm/s:600mm/s", "above zero"});
  expect_bad_input(base + "--velocities -2mm/s:600mm/s", {"--velocities", "above zero"});
  expect_bad_input(base + "--velocities 600mm/s:2mm/s", {"--velocities", "upper end"});
  expect_bad_input(base + "--velocities 5mm/s:5mm/s", {"--velocities", "upper end"});
  expect_bad_input(base + "--velocities 2:600", {"--velocities", "unit"});
  expect_bad_input(base + "--velocities 2mm/s", {"--velocities", "LOW:HIGH"});
  expect_bad_input(base + "--velocities 2mm:600mm", {"--velocities", "unit"});
  // other options
  expect_bad_input(base + "--measure peak", {"--measure", "peak", "amplitude, form or form-lag"});
  // inf for every kind of quantity option
  expect_bad_input("curve --amplitude infum --spacing 2mm", {"--amplitude", "infum", "finite"});
  expect_bad_input(base + "--tolerance infum", {"--tolerance", "infum", "finite"});
  expect_bad_input(base + "--velocities 2mm/s:infmm/s", {"--velocities", "infmm/s", "finite"});
  expect_bad_input(base + "--velocities nanmm/s:600mm/s", {"--velocities", "nanmm/s", "finite"});
  expect_bad_input(base + "--points 1", {"--points"});
  expect_bad_input(base + "--points many", {"--points"});
  expect_bad_input("curve --amplitude 40um --peak-to-valley 80um --spacing 2mm", {"--amplitude", "--peak-to-valley"});
  expect_bad_input("curve --spacing 2mm", {"--amplitude", "required"});
  expect_bad_input("curve --amplitude 40um", {"--spacing"});
  expect_bad_input("--probe nope " + base, {"nope"});
  // output paths: fail before computing, leave nothing
  const auto dir = scanbound::test::temp_dir("cli-curve-bad");
  expect_bad_input(base + "-o " + quote(dir / "nofolder" / "c.csv"), {"-o", "does not exist"});
  expect_bad_input(base + "-o " + quote(dir / "c.txt"), {"-o", "c.txt", ".csv"});
  expect_bad_input(base + "--tolerance 0um -o " + quote(dir / "c.csv"), {"--tolerance"});
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

// ---- accel -------------------------------------------------------------------------------------

TEST(CliAccel, PaperFig6AgainstOdeint) {
  const double A = 40e-6, l = 2e-3, vmax = 0.06;
  const json j = run_json("accel --amplitude 40um --spacing 2mm --velocity 60mm/s --acceleration 50mm/s^2 "
                          "--acceleration 0.5m/s^2 --peaks 1,5 --json");
  const auto& pts = j.at("points");
  ASSERT_EQ(pts.size(), 2u);
  // default step's hold error, (w dt)^2/12 A |H| at the final velocity (simulate.hpp)
  const double w = 2 * pi * vmax / l, dt = std::min(2 * pi / kWn, l / vmax) / 100;
  const double tol = 1.5 * std::pow(w * dt, 2) / 12 * A * std::abs(H_of(kWn, kXi, w)) + 2e-6 * A;
  for (const auto& pt : pts) {
    const double a = pt.at("acceleration_m_s2").get<double>();
    SCOPED_TRACE(a);
    const auto ref = scanbound::test::odeint_accel_peaks(kWn, kXi, A, l, a, vmax, 5);
    EXPECT_NEAR(pt.at("delta_amplitude_m").get<double>(), ref[4].height - ref[0].height, tol);
    const auto& pk = pt.at("peaks");
    ASSERT_EQ(pk.size(), 2u);
    EXPECT_EQ(pk[0].at("index").get<int>(), 1);
    EXPECT_EQ(pk[1].at("index").get<int>(), 5);
    EXPECT_NEAR(pk[0].at("indicated_height_m").get<double>(), ref[0].height, tol);
    EXPECT_NEAR(pk[1].at("indicated_height_m").get<double>(), ref[4].height, tol);
    EXPECT_NEAR(pk[1].at("position_m").get<double>(), ref[4].x, 2e-3 * l);
    EXPECT_NEAR(pk[1].at("velocity_m_s").get<double>(), ref[4].v, 2e-3 * vmax);
  }
  EXPECT_NEAR(pts[0].at("acceleration_m_s2").get<double>(), 0.05, 1e-15);
  EXPECT_NEAR(pts[1].at("acceleration_m_s2").get<double>(), 0.5, 1e-15);
}

TEST(CliAccel, CsvOutput) {
  const auto dir = scanbound::test::temp_dir("cli-accel-csv");
  const auto out = dir / "accel.csv";
  const auto r = run_cli("accel --peak-to-valley 80um --spacing 2mm --velocity 60mm/s --acceleration 200mm/s^2 "
                         "--acceleration 2m/s^2 --peaks 2,4 -o " + quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv c = read_csv_file(out);
  EXPECT_EQ(c.header,
            (std::vector<std::string>{"acceleration_m_s2", "index_1", "position_m", "velocity_m_s", "indicated_height_m"}));
  ASSERT_EQ(c.rows.size(), 8u);  // 2 accelerations x 4 periods (length = LAST periods)
  for (const auto& row : c.rows) {
    const int k = static_cast<int>(row[1]);
    EXPECT_GE(row[2], (k - 1) * 2e-3);
    EXPECT_LE(row[2], k * 2e-3);
    // v at x for a motion from rest: sqrt(2 a x) until 60 mm/s
    EXPECT_NEAR(row[3], std::min(0.06, std::sqrt(2 * row[0] * row[2])), 1e-4);
  }
  fs::remove_all(dir);
}

TEST(CliAccelErrors, EveryBadInput) {
  const std::string base = "accel --amplitude 40um --spacing 2mm --velocity 60mm/s ";
  expect_bad_input(base + "--acceleration 50", {"--acceleration", "'50'", "unit", "mm/s^2"});
  expect_bad_input(base + "--acceleration 50mm/s", {"--acceleration", "unit"});
  expect_bad_input(base + "--acceleration 0mm/s^2", {"--acceleration", "> 0"});
  expect_bad_input(base + "--acceleration -50mm/s^2", {"--acceleration", "> 0"});
  expect_bad_input(base + "--acceleration nanmm/s^2", {"--acceleration", "nanmm/s^2", "finite"});
  expect_bad_input(base + "--acceleration infmm/s^2", {"--acceleration", "infmm/s^2", "finite"});
  expect_bad_input("accel --amplitude 40um --spacing 2mm --velocity infmm/s --acceleration 50mm/s^2", {"--velocity", "infmm/s", "finite"});
  expect_bad_input("accel --amplitude 40um --spacing 2mm --velocity -60mm/s --acceleration 50mm/s^2", {"--velocity", "-60mm/s", "> 0"});
  expect_bad_input(base, {"--acceleration"});
  expect_bad_input("accel --amplitude 40um --spacing 2mm --velocity 60 --acceleration 50mm/s^2", {"--velocity", "unit"});
  expect_bad_input("accel --amplitude 40um --spacing 2mm --velocity 0mm/s --acceleration 50mm/s^2", {"--velocity", "> 0"});
  expect_bad_input("accel --amplitude 40um --spacing 0mm --velocity 60mm/s --acceleration 50mm/s^2", {"--spacing", "> 0"});
  expect_bad_input("accel --amplitude 40um --spacing -1mm --velocity 60mm/s --acceleration 50mm/s^2", {"--spacing", "-1mm", "> 0"});
  for (auto [peaks, shown] : std::vector<std::pair<std::string, std::string>>{
           {"5,1", "5,1"}, {"0,3", "0,3"}, {"3,3", "3,3"}, {"1.5,3", "1.5,3"}, {"x,2", "'x'"}, {"1", "'1'"}})
    expect_bad_input(base + "--acceleration 50mm/s^2 --peaks " + peaks, {"--peaks", shown});
  expect_bad_input(base + "--acceleration 50mm/s^2 --peaks 1,5 --length 4mm", {"peaks", "5", "beyond"});
  expect_bad_input(base + "--acceleration 50mm/s^2 --time-step 0us", {"--time-step", "> 0"});
  expect_bad_input(base + "--acceleration 50mm/s^2 --time-step 10", {"--time-step", "unit"});
  expect_bad_input(base + "--acceleration 50mm/s^2 --length -3mm", {"--length", "-3mm", "> 0"});
  const auto dir = scanbound::test::temp_dir("cli-accel-bad");
  expect_bad_input(base + "--acceleration 50 -o " + quote(dir / "a.csv"), {"--acceleration"});
  expect_bad_input(base + "--acceleration 50mm/s^2 -o " + quote(dir / "nofolder" / "a.csv"), {"-o", "does not exist"});
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

// ---- simulate ----------------------------------------------------------------------------------

TEST(CliSimulate, SineAtUniformVelocityAgainstTheClosedForm) {
  const double A = 40e-6, l = 2e-3, v = 0.03, L = 10e-3, w = 2 * pi * v / l;
  const auto dir = scanbound::test::temp_dir("cli-sim-sine");
  const auto out = dir / "series.csv";
  const json j = run_json("simulate --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=30mm/s "
                          "--length 10mm --time-step 10us --json -o " + quote(out));
  EXPECT_NEAR(j.at("duration_s").get<double>(), L / v, 1e-12);
  const std::size_t samples = static_cast<std::size_t>(std::ceil(L / v / 1e-5 - 1e-9)) + 1;
  EXPECT_EQ(j.at("samples").get<std::size_t>(), samples);
  const Csv c = read_csv_file(out);
  EXPECT_EQ(c.header, (std::vector<std::string>{"t_s", "x_m", "v_m_s", "a_m_s2", "z_true_m", "z_indicated_m", "e_m", "e_local_m"}));
  ASSERT_EQ(c.rows.size(), samples);
  // Independent reference: the probe ODE from rest by Odeint at the series' times.
  std::vector<double> times;
  for (const auto& row : c.rows) times.push_back(row[0]);
  const auto ref = scanbound::test::odeint_response(kWn, kXi, [&](double t) { return A * std::sin(w * t); }, times);
  double mx = 0, ss = 0, local_mx = 0;
  for (std::size_t k = 0; k < c.rows.size(); ++k) {
    const auto& row = c.rows[k];
    EXPECT_NEAR(row[1], v * row[0], 1e-12);
    EXPECT_NEAR(row[2], v, 1e-15);
    EXPECT_EQ(row[3], 0.0);
    EXPECT_NEAR(row[4], A * std::sin(w * row[0]), 1e-15);
    EXPECT_NEAR(row[5], ref[k], 1e-6 * A);
    EXPECT_NEAR(row[6], row[5] - row[4], 1e-18);
    // the local estimate -tau z' v - (1 - 4 xi^2) z'' v^2 / w_n^2 (docs/design.md section 3, 2nd-order coefficient)
    const double local = -2 * kXi / kWn * A * w * std::cos(w * row[0]) + (1 - 4 * kXi * kXi) * A * w * w * std::sin(w * row[0]) / (kWn * kWn);
    EXPECT_NEAR(row[7], local, 1e-12 * A);
    local_mx = std::max(local_mx, std::fabs(local));
    mx = std::max(mx, std::fabs(ref[k] - A * std::sin(w * row[0])));
    ss += std::pow(ref[k] - A * std::sin(w * row[0]), 2);
  }
  EXPECT_NEAR(j.at("max_abs_deviation_m").get<double>(), mx, 1e-6 * A);
  EXPECT_NEAR(j.at("rms_deviation_m").get<double>(), std::sqrt(ss / static_cast<double>(samples)), 1e-6 * A);
  EXPECT_NEAR(j.at("local_max_abs_deviation_m").get<double>(), local_mx, 1e-12 * A);
  // one peak per 2 mm period: the maximum of the reference over each period
  const auto& pk = j.at("peaks");
  ASSERT_EQ(pk.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    double best = -1;
    for (std::size_t i = 0; i < c.rows.size(); ++i)
      if (c.rows[i][1] >= k * l && c.rows[i][1] <= (k + 1) * l) best = std::max(best, ref[i]);
    EXPECT_EQ(pk[k].at("index").get<int>(), k + 1);
    EXPECT_NEAR(pk[k].at("indicated_height_m").get<double>(), best, 2e-6 * A);
  }
  fs::remove_all(dir);
}

TEST(CliSimulate, PaperArcAgainstOdeint) {
  // 200 um raised-cosine bump over [30, 60] mm at 100 mm/s: the input is smooth except at the bump's
  // ends (z'' jumps), where Odeint is restarted.
  const double v = 0.1;
  const auto dir = scanbound::test::temp_dir("cli-sim-arc");
  const auto out = dir / "arc.csv";
  const json j = run_json("simulate --surface paper-arc --motion uniform:velocity=100mm/s --json -o " + quote(out));
  EXPECT_NEAR(j.at("length_m").get<double>(), 0.09, 1e-15);
  EXPECT_NEAR(j.at("duration_s").get<double>(), 0.9, 1e-12);
  EXPECT_TRUE(j.at("peaks").empty());
  const Csv c = read_csv_file(out);
  auto z = [](double x) { return (x >= 0.03 && x <= 0.06) ? 100e-6 * (1 - std::cos(2 * pi * (x - 0.03) / 0.03)) : 0.0; };
  std::vector<double> times;
  for (std::size_t k = 0; k < c.rows.size(); k += 10) times.push_back(c.rows[k][0]);
  const auto ref = scanbound::test::odeint_response(kWn, kXi, [&](double t) { return z(v * t); }, times, {0.3, 0.6});
  double mx = 0;
  for (std::size_t i = 0; i < times.size(); ++i) mx = std::max(mx, std::fabs(ref[i] - z(v * times[i])));
  const double reported = j.at("max_abs_deviation_m").get<double>();
  // hold error about (w_n dt)^2/12 = 3e-4 of the deviation at the default step; sampling of the max
  EXPECT_NEAR(reported, mx, 2e-3 * mx);
  EXPECT_GT(reported, 0.1e-6);  // order 0.3 um (the paper's A200/30 figure), not zero
  std::printf("paper-arc at 100 mm/s: max |e| = %.5g um (Odeint %.5g um)\n", reported * 1e6, mx * 1e6);
  fs::remove_all(dir);
}

// The human-readable output carries the same numbers as the JSON, with units (4 significant digits).
TEST(CliSimulate, HumanReadableOutputHasUnits) {
  const std::string args = "simulate --surface paper-arc --motion trapezoid:velocity=100mm/s,acceleration=200mm/s^2 --tolerance 0.08um";
  const json j = run_json(args + " --json", 3);  // the tolerance is exceeded: exit code 3
  const auto r = run_cli(args);
  ASSERT_EQ(r.exit_code, 3) << r.err;
  auto near = [&](const std::string& label, double want) {
    const double got = quantity_after(r.out, label);
    EXPECT_NEAR(got, want, 1e-3 * std::fabs(want)) << label << " in:\n" << r.out;
  };
  near("max |e| = max |z_indicated - z_true| = ", j.at("max_abs_deviation_m").get<double>());
  near("at x = ", j.at("max_abs_deviation_position_m").get<double>());
  near("; rms ", j.at("rms_deviation_m").get<double>());
  near("local quasi-static estimate max |e_local| = ", j.at("local_max_abs_deviation_m").get<double>());
  near("duration ", j.at("duration_s").get<double>());
  near("length ", 0.09);
  EXPECT_NE(r.out.find("tolerance 80 nm: EXCEEDED"), std::string::npos) << r.out;
  EXPECT_FALSE(j.at("within_tolerance").get<bool>());
  // a sine: the indicated peak height of each period, with units
  const json s = run_json("simulate --surface paper-sine --motion uniform:velocity=30mm/s --json");
  const auto t = run_cli("simulate --surface paper-sine --motion uniform:velocity=30mm/s");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("indicated peak height per period"), std::string::npos) << t.out;
  const double a1 = quantity_after(t.out, "A_1    = ");
  EXPECT_NEAR(a1, s.at("peaks")[0].at("indicated_height_m").get<double>(), 1e-7 * a1) << t.out;  // 8 digits
}

TEST(CliAccel, HumanReadableOutputHasUnits) {
  const std::string args =
      "accel --peak-to-valley 80um --spacing 2mm --velocity 60mm/s --acceleration 50mm/s^2 --acceleration 200mm/s^2";
  const json j = run_json(args + " --json");
  const auto r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto& pts = j.at("points");
  ASSERT_EQ(pts.size(), 2u);
  // one block per acceleration: "a = 50 mm/s^2    dA = A_5 - A_1 = 315.1 nm", then its two peaks
  std::size_t from = 0;
  for (const auto& pt : pts) {
    const std::string head = fmt_accel(pt.at("acceleration_m_s2").get<double>());
    from = r.out.find(head, from);
    ASSERT_NE(from, std::string::npos) << head << " missing in:\n" << r.out;
    const std::string block = r.out.substr(from);
    const double dA = quantity_after(block, "dA = A_5 - A_1 = ");
    EXPECT_NEAR(dA, pt.at("delta_amplitude_m").get<double>(), 1e-3 * std::fabs(dA)) << block;
    for (const auto& pk : pt.at("peaks")) {
      const std::string label = "peak   " + std::to_string(pk.at("index").get<int>()) + " at x = ";
      EXPECT_NEAR(quantity_after(block, label), pk.at("position_m").get<double>(), 1e-3 * pk.at("position_m").get<double>()) << label;
      const auto at = block.find(label);
      ASSERT_NE(at, std::string::npos);
      const std::string line = block.substr(at, block.find('\n', at) - at);
      EXPECT_NEAR(quantity_after(line, "v = "), pk.at("velocity_m_s").get<double>(), 1e-3 * pk.at("velocity_m_s").get<double>()) << line;
      EXPECT_NEAR(quantity_after(line, "indicated height "), pk.at("indicated_height_m").get<double>(), 1e-7 * 4e-5) << line;
    }
  }
}

TEST(CliSimulate, MotionsAndSampledProfiles) {
  // trapezoid over paper-sine's 10 mm: 60 mm/s at 200 mm/s^2 needs 18 mm, so a triangle, 2 sqrt(L/a)
  const json t = run_json("simulate --surface paper-sine --motion trapezoid:velocity=60mm/s,acceleration=200mm/s^2 --json");
  EXPECT_NEAR(t.at("duration_s").get<double>(), 2 * std::sqrt(0.01 / 0.2), 1e-9);
  // accel: v/a + (L - v^2/2a)/v
  const json a = run_json("simulate --surface paper-sine --motion accel:acceleration=1m/s^2,velocity=60mm/s --json");
  EXPECT_NEAR(a.at("duration_s").get<double>(), 0.06 + (0.01 - 0.0018) / 0.06, 1e-9);
  // a sampled profile: its own span, linear interpolation in the z column
  const auto dir = scanbound::test::temp_dir("cli-sim-csv");
  scanbound::test::write_text(dir / "p.csv", "x_mm,z_um\n0,0\n1,2\n3,-2\n4,0\n");
  const auto out = dir / "s.csv";
  const json s = run_json("simulate --surface " + quote(dir / "p.csv") + " --motion uniform:velocity=10mm/s --json -o " +
                          quote(out));
  EXPECT_NEAR(s.at("duration_s").get<double>(), 0.4, 1e-12);
  const Csv c = read_csv_file(out);
  for (const auto& row : c.rows) {
    const double x = row[1] * 1e3;  // mm
    const double zref = x <= 1 ? 2 * x : x <= 3 ? 2 - 2 * (x - 1) : -2 + 2 * (x - 3);
    EXPECT_NEAR(row[4], zref * 1e-6, 1e-15);
  }
  fs::remove_all(dir);
}

TEST(CliSimulateErrors, EveryBadInput) {
  const auto dir = scanbound::test::temp_dir("cli-sim-bad");
  const std::string o = " -o " + quote(dir / "out.csv");
  const std::string sine = "simulate --surface sine:amplitude=40um,spacing=2mm --length 10mm ";
  // unknown kinds, bare numbers, unknown units, NaN, zero/negative
  expect_bad_input("simulate --surface square:amplitude=40um,spacing=2mm --length 10mm" + o, {"--surface", "square", "kind"});
  expect_bad_input("simulate --surface paper-circle" + o, {"--surface", "paper-circle"});
  expect_bad_input(sine + "--motion jerk:velocity=30mm/s" + o, {"--motion", "jerk", "kind"});
  expect_bad_input(sine + "--motion uniform:velocity=30" + o, {"velocity", "'30'", "unit"});
  expect_bad_input(sine + "--motion uniform:velocity=30mm" + o, {"velocity", "unit"});
  expect_bad_input(sine + "--motion uniform:velocity=0mm/s" + o, {"--motion", "velocity '0 m/s'", "must be a velocity > 0"});
  expect_bad_input(sine + "--motion uniform:velocity=nanmm/s" + o, {"velocity", "finite"});
  expect_bad_input(sine + "--motion uniform:velocity=infmm/s" + o, {"velocity", "inf", "finite"});
  expect_bad_input(sine + "--motion uniform:velocity=-30mm/s" + o, {"--motion", "velocity", "-30 mm/s", "must be a velocity > 0"});
  expect_bad_input(sine + "--motion accel:acceleration=-1m/s^2,velocity=30mm/s" + o,
                   {"--motion", "acceleration", "-1 m/s^2", "must be an acceleration > 0"});
  expect_bad_input(sine + "--motion trapezoid:velocity=30mm/s,acceleration=0mm/s^2" + o,
                   {"--motion", "acceleration '0 m/s^2'", "> 0"});
  expect_bad_input("simulate --surface bump:height=1um,width=-1mm --length 10mm" + o, {"--surface", "width", "-1 mm", "must be a length > 0"});
  expect_bad_input(sine + "--tolerance 0um" + o, {"--tolerance", "0um", "> 0"});
  expect_bad_input(sine + "--tolerance -1um" + o, {"--tolerance", "-1um", "> 0"});
  expect_bad_input(sine + "--tolerance 1" + o, {"--tolerance", "'1'", "unit"});
  expect_bad_input(sine + "--tolerance infum" + o, {"--tolerance", "infum", "finite"});
  expect_bad_input(sine.substr(0, sine.find("--length")) + "--length infmm" + o, {"--length", "infmm", "finite"});
  expect_bad_input(sine + "--motion accel:velocity=30mm/s" + o, {"acceleration", "required"});
  expect_bad_input("simulate --surface sine:amplitude=40um,spacing=2" + o, {"spacing", "unit"});
  expect_bad_input("simulate --surface sine:amplitude=40um,spacing=0mm --length 1mm" + o, {"--surface", "spacing '0 m'", "must be a length > 0"});
  expect_bad_input("simulate --surface sine:amplitude=40um,spacing=-2mm --length 1mm" + o, {"spacing", "-2 mm", "must be a length > 0"});
  expect_bad_input("simulate --surface sine:amplitude=40um,spacing=2mm" + o, {"--length"});  // no natural length
  expect_bad_input(sine.substr(0, sine.find("--length")) + "--length 0mm" + o, {"--length", "> 0"});
  expect_bad_input(sine.substr(0, sine.find("--length")) + "--length -1mm" + o, {"--length", "> 0"});
  expect_bad_input(sine.substr(0, sine.find("--length")) + "--length 10" + o, {"--length", "unit"});
  expect_bad_input(sine + "--time-step 0us" + o, {"--time-step", "> 0"});
  expect_bad_input(sine + "--time-step 10" + o, {"--time-step", "unit"});
  expect_bad_input(sine + "--time-step nanus" + o, {"--time-step", "finite"});
  expect_bad_input(sine + "--time-step 1e-15s" + o, {"time-step", "samples"});
  expect_bad_input(sine + "--motion trapezoid:velocity=60mm/s,acceleration=1m/s^2,length=5mm" + o, {"never reaches"});
  expect_bad_input("--probe nope " + sine + o, {"nope"});
  // CSV profiles: missing, empty, no unit header, non-numeric, non-increasing x, < 2 rows
  auto csv = [&](const std::string& name, const std::string& text) {
    const auto p = dir / "in" / name;
    fs::create_directories(p.parent_path());
    scanbound::test::write_text(p, text);
    return p;
  };
  const auto missing = dir / "in" / "missing.csv";
  expect_bad_input("simulate --surface " + quote(missing) + o, {"--surface", "missing.csv", "does not exist"});
  expect_bad_input("simulate --surface " + quote(csv("empty.csv", "")) + o, {"empty.csv", "empty"});
  expect_bad_input("simulate --surface " + quote(csv("noheader.csv", "0,0\n1,2\n")) + o, {"noheader.csv", "header"});
  expect_bad_input("simulate --surface " + quote(csv("nounit.csv", "x,z\n0,0\n1,2\n")) + o, {"nounit.csv", "unit"});
  expect_bad_input("simulate --surface " + quote(csv("nonnum.csv", "x_mm,z_um\n0,0\n1,two\n")) + o,
                   {"nonnum.csv", "two", "line 3", "not a number"});
  expect_bad_input("simulate --surface " + quote(csv("nonincr.csv", "x_mm,z_um\n0,0\n2,1\n1,0\n")) + o,
                   {"nonincr.csv", "strictly increasing"});
  expect_bad_input("simulate --surface " + quote(csv("onerow.csv", "x_mm,z_um\n0,0\n")) + o, {"onerow.csv", "2 rows"});
  expect_bad_input("simulate --surface " + quote(csv("equalx.csv", "x_mm,z_um\n0,0\n1,1\n1,2\n")) + o,
                   {"equalx.csv", "strictly increasing"});
  expect_bad_input("simulate --surface " + quote(csv("nanz.csv", "x_mm,z_um\n0,0\n1,nan\n")) + o, {"nanz.csv", "nan"});
  expect_bad_input("simulate --surface " + quote(csv("headeronly.csv", "x_mm,z_um\n")) + o, {"headeronly.csv", "2 rows"});
  // a velocity table that is not one
  expect_bad_input(sine + "--motion plan:" + quote(csv("notaplan.csv", "x_mm,z_um\n0,0\n1,1\n")) + o,
                   {"--motion", "notaplan.csv", "'x_mm,z_um'", "columns x and v", "x_mm,v_mm_s"});
  expect_bad_input(sine + "--motion plan:" + quote(csv("stopplan.csv", "x_mm,v_mm_s\n0,0\n1,0\n2,5\n")) + o,
                   {"--motion", "two consecutive zero velocities"});
  expect_bad_input("simulate --surface " + quote(csv("ok.csv", "x_mm,z_um\n0,0\n1,1\n")) + " --length 2mm" + o,
                   {"--length", "longer than the sampled profile"});
  // output path
  expect_bad_input(sine + "-o " + quote(dir / "nofolder" / "s.csv"), {"-o", "does not exist"});
  expect_bad_input(sine + "-o " + quote(dir / "s.json"), {"-o", ".csv"});
  // no output file was left by any of the failed runs
  EXPECT_FALSE(fs::exists(dir / "out.csv"));
  EXPECT_FALSE(fs::exists(dir / "nofolder"));
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename() != "in";
  EXPECT_EQ(n, 0u);
  fs::remove_all(dir);
}

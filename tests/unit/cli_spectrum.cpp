// scanbound spectrum through the program: JSON keys, CSV outputs, sweep, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "support.hpp"

using scanbound::test::run_cli;
namespace fs = std::filesystem;

namespace {

// Two tones: 3 um at 87.3 Hz and 0.5 um at 310 Hz, sampled at 2 kHz for 2 s, as t_s,z_um.
std::string two_tones(const fs::path& dir) {
  std::string text = "t_s,z_um\n";
  char buf[64];
  for (int i = 0; i < 4000; ++i) {
    const double t = i / 2000.0;
    const double z = 3.0 * std::sin(2 * std::numbers::pi * 87.3 * t) + 0.5 * std::cos(2 * std::numbers::pi * 310 * t) + 10;
    std::snprintf(buf, sizeof buf, "%.7f,%.9g\n", t, z);
    text += buf;
  }
  scanbound::test::write_text(dir / "tones.csv", text);
  return (dir / "tones.csv").string();
}

std::size_t count_lines(const fs::path& p) {
  std::ifstream f(p);
  std::size_t n = 0;
  std::string line;
  while (std::getline(f, line)) ++n;
  return n;
}

std::string first_line(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  return line;
}

}  // namespace

TEST(CliSpectrum, RecordingDominantAndCsv) {
  const auto dir = scanbound::test::temp_dir("cli-spectrum");
  const auto csv = two_tones(dir);
  for (const char* w : {"hann", "flat-top"}) {
    const auto out = dir / (std::string(w) + ".csv");
    const auto r = run_cli("spectrum " + csv + " --window " + w + " --json -o " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["dominant_frequency_hz"].get<double>(), 87.3, 1e-3 * 0.5);  // < 1e-3 of a 0.5 Hz bin
    EXPECT_NEAR(j["dominant_amplitude_m"].get<double>(), 3e-6, 3e-6 * 1e-3);
    EXPECT_DOUBLE_EQ(j["frequency_resolution_hz"].get<double>(), 0.5);
    ASSERT_GE(j["peaks"].size(), 2u);
    EXPECT_NEAR(j["peaks"][1]["frequency_hz"].get<double>(), 310, 1e-3);
    EXPECT_NEAR(j["peaks"][1]["spectral_amplitude_m"].get<double>(), 0.5e-6, 0.5e-6 * 2e-3);
    EXPECT_EQ(first_line(out), "frequency_hz,spectral_amplitude_m");
    EXPECT_EQ(count_lines(out), 1u + 2001u);
  }
  // text: no note for resolved tones
  const auto t = run_cli("spectrum " + csv);
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_EQ(t.out.find("note:"), std::string::npos) << t.out;
  // A free-decay record: its largest component is the release step, within two resolutions of
  // 0 Hz; the text says so and names the decay's oscillation (the prototype's 144 Hz).
  const auto d = run_cli("spectrum " + scanbound::test::source_path("examples/data/decay-prototype.csv"));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_NE(d.out.find("note: the dominant component lies within two resolutions of 0 Hz"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("strongest oscillation: 143."), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("scanbound identify"), std::string::npos) << d.out;
  // Zero padding refines the bin spacing, not the resolution.
  const auto r = run_cli("spectrum " + csv + " --zero-pad 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["bin_spacing_hz"].get<double>(), 0.125);
  EXPECT_DOUBLE_EQ(j["frequency_resolution_hz"].get<double>(), 0.5);
  fs::remove_all(dir);
}

TEST(CliSpectrum, PsdAndSpectrogram) {
  const auto dir = scanbound::test::temp_dir("cli-spectrum-psd");
  const auto csv = two_tones(dir);
  const auto psd = dir / "psd.csv";
  auto r = run_cli("spectrum " + csv + " --psd --segment 0.5s --overlap 0.5 --json -o " + psd.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["psd"]["segment_length"], 1000);
  EXPECT_EQ(j["psd"]["segments"], 7);
  // Parseval: the two tones' power (3^2 + 0.5^2)/2 um^2.
  EXPECT_NEAR(j["psd"]["total_power_m2"].get<double>(), (9 + 0.25) / 2 * 1e-12, 0.01 * 4.625e-12);
  EXPECT_EQ(first_line(psd), "frequency_hz,psd_m2_Hz");

  const auto sg = dir / "sg.csv";
  r = run_cli("spectrum " + csv + " --spectrogram --segment 100ms --overlap 0.5 --json -o " + sg.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  const std::size_t frames = j["spectrogram"]["frames"], bins = j["spectrogram"]["bins"];
  EXPECT_EQ(frames, (4000u - 200u) / 100u + 1u);
  EXPECT_EQ(bins, 101u);
  EXPECT_EQ(first_line(sg), "t_s,frequency_hz,spectral_amplitude_m");
  EXPECT_EQ(count_lines(sg), 1 + frames * bins);
  for (const auto& pt : j["spectrogram"]["ridge"]) EXPECT_NEAR(pt["dominant_frequency_hz"].get<double>(), 90, 10.0);
  // Default frame: the power of two nearest below n/16 = 4000/16 = 250 samples, i.e. 128.
  r = run_cli("spectrum " + csv + " --spectrogram --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["spectrogram"]["segment_duration_s"].get<double>(), 128 * 0.5e-3, 1e-12);
  EXPECT_EQ(j["spectrogram"]["frames"], (4000u - 128u) / 64u + 1u);
  fs::remove_all(dir);
}

TEST(CliSpectrum, SimulatedScanPeaksAtVOverL) {
  const auto r = run_cli("spectrum --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=30mm/s "
                         "--length 60mm --window flat-top --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["dominant_frequency_hz"].get<double>(), 15.0, 15.0 * 1e-3);
  const auto d = run_cli("spectrum --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=30mm/s "
                         "--length 60mm --signal deviation --json");
  ASSERT_EQ(d.exit_code, 0) << d.err;
}

TEST(CliSpectrum, Sweep) {
  const auto dir = scanbound::test::temp_dir("cli-spectrum-sweep");
  const auto out = dir / "sweep.csv";
  const auto r = run_cli("spectrum --sweep --amplitude 40um --spacing 2mm --velocities 20mm/s:400mm/s --points 5 "
                         "--probe paper-table1 --json -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["points"].size(), 5u);
  for (const auto& pt : j["points"]) {
    ASSERT_TRUE(pt.contains("velocity_m_s") && pt.contains("dominant_frequency_hz") && pt.contains("dominant_amplitude_m"));
    const double v = pt["velocity_m_s"];
    EXPECT_NEAR(pt["dominant_frequency_hz"].get<double>(), v / 2e-3, 1e-4 * v / 2e-3);
    EXPECT_NEAR(pt["dominant_amplitude_m"].get<double>(), pt["steady_amplitude_m"].get<double>(),
                2e-3 * pt["steady_amplitude_m"].get<double>());
  }
  EXPECT_NEAR(j["points"][0]["velocity_m_s"].get<double>(), 0.02, 1e-15);
  EXPECT_NEAR(j["points"][4]["velocity_m_s"].get<double>(), 0.4, 1e-15);
  EXPECT_EQ(count_lines(out), 6u);
  EXPECT_EQ(first_line(out), "velocity_m_s,excitation_frequency_hz,dominant_frequency_hz,dominant_amplitude_m,"
                             "steady_amplitude_m,deviation_dominant_frequency_hz,deviation_dominant_amplitude_m");
  fs::remove_all(dir);
}

// The sweep's deviation column (JSON and CSV) against the closed form A|H(j w) - 1|, w = 2 pi v/l,
// with H = 1/(1 - r^2 + 2 j xi r) from paper-table1's w_n = sqrt(k_sp/J) and xi = 0.02, to 0.5 % over
// 1-600 mm/s (it was 12 % high at 2 mm/s).
TEST(CliSpectrum, SweepDeviationColumnIsTheClosedForm) {
  const auto dir = scanbound::test::temp_dir("cli-spectrum-sweep-dev");
  const auto out = dir / "sweep.csv";
  const auto r = run_cli("spectrum --sweep --amplitude 40um --spacing 2mm --velocities 1mm/s:600mm/s --points 7 "
                         "--probe paper-table1 --json -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["points"].size(), 7u);
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02, A = 40e-6, l = 2e-3;
  auto closed = [&](double v) {
    const double rr = 2 * std::numbers::pi * v / l / wn;
    return A * std::abs(1.0 / std::complex<double>(1 - rr * rr, 2 * xi * rr) - 1.0);
  };
  for (const auto& pt : j["points"]) {
    const double v = pt["velocity_m_s"], dev = closed(v);
    EXPECT_NEAR(pt["deviation_dominant_amplitude_m"].get<double>(), dev, 5e-3 * dev) << v;
  }
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<double> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(std::stod(cell));
    ASSERT_EQ(f.size(), 7u) << line;
    EXPECT_NEAR(f[6], closed(f[0]), 5e-3 * closed(f[0])) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 7);
  fs::remove_all(dir);
}

TEST(CliSpectrum, BadInput) {
  const auto dir = scanbound::test::temp_dir("cli-spectrum-bad");
  const auto csv = two_tones(dir);
  const auto out = dir / "out.csv";
  auto expect_bad = [&](const std::string& args, const std::string& words) {
    const auto r = run_cli("spectrum " + args + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(words), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  };
  expect_bad(csv + " --window kaiser", "not a window");
  expect_bad(csv + " --zero-pad 0.5", "--zero-pad");
  expect_bad(csv + " --psd --overlap 1", "--overlap");
  expect_bad(csv + " --psd --segment 10s", "longer than the signal");
  expect_bad(csv + " --psd --spectrogram", "cannot be combined");
  scanbound::test::write_text(dir / "notcsv.csv", "this is not a table\n1 2 3\n");
  expect_bad((dir / "notcsv.csv").string(), "unit");
  expect_bad("", "FILE");
  expect_bad("--sweep --spacing 2mm --velocities 2mm/s:10mm/s", "--amplitude");
  fs::remove_all(dir);
}

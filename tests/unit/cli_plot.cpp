// --plot on every command (spectrum in each mode, identify included), gnuplot's exit status and
// stderr recorded for each figure, --keep-plot-script, bad plot paths, gnuplot missing or warning at
// run time, and the HTML report opened in headless Chromium.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <regex>

#include "browser.hpp"
#include "scanbound/plot.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::run_cli;
using scanbound::test::slurp;

namespace {

struct Case {
  std::string name;
  std::string args;                  // before --plot
  std::vector<std::string> texts;    // must be in the SVG (axis labels, legend entries, titles)
};

// Built by appending: `"'" + p.string() + "'"` here makes GCC 12 warn a false -Wrestrict
// (memcpy "may overlap") once it is inlined into the tests below.
std::string quoted(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

const std::string decay_prototype = quoted(fs::path(scanbound::test::source_path("examples/data/decay-prototype.csv")));
const std::string decay_clipped = quoted(fs::path(scanbound::test::source_path("examples/data/decay-clipped.csv")));

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"probe", "--probe paper-eq10 probe",
       {"Bode diagram of probe paper-eq10", "frequency f [Hz]", "|H| [dB]", "arg H [deg]",
        "paper-eq10 (f_n = ", "peak "}},
      {"curve", "curve --peak-to-valley 80um --spacing 2mm --tolerance 1um",
       {"scan velocity v [mm/s]", "indicated amplitude A_m [µm]", "|amplitude deviation| [µm]", "tolerance 1 µm",
        "true amplitude A = 40 µm", "stage I", "stage II", "stage III", "resonance ", "allowable "}},
      {"curve-transient", "curve --peak-to-valley 80um --spacing 2mm --velocities 5mm/s:160mm/s --transient",
       {"Start-up oscillation from rest", "position x [mm]", "e = z_indicated - z_true [µm]", "v = 5 mm/s", "v = 160 mm/s",
        "with the start-up transient (first 10 periods)", "steady state A(|H| - 1)", "max z_indicated - A [µm]"}},
      {"accel",
       "accel --peak-to-valley 80um --spacing 2mm --velocity 60mm/s --acceleration 50mm/s^2 --acceleration 200mm/s^2",
       {"z_indicated [µm]", "A_k - A [µm]", "acceleration a [mm/s²]", "ΔA [µm]", "a = 50 mm/s², ΔA = ",
        "chosen peaks 1, 5", "ΔA (exact simulation)"}},
      {"simulate", "simulate --surface paper-arc --motion uniform:velocity=40mm/s --tolerance 0.08um",
       {"true profile z_true", "indicated z_indicated", "deviation e [µm]", "local quasi-static estimate e_local", "height [µm]", "tolerance ±0.08 µm",
        "position x [mm]"}},
      {"plan", "plan",
       {"Scan plan: probe paper-table1, surface paper-arc", "velocity v [mm/s]", "plan (", "constant velocity (",
        "paper's strategy (", "paper as published (", "tolerance ±0.08 µm", "deviation e [µm]"}},
      // spectrum: the amplitude spectrum (a 30 mm/s scan of the 2 mm sine: 15 Hz, and the probe's
      // own 160 Hz ring as a second peak), the Welch PSD, the sweep (Fig. 4c-d, 13, 15) and the
      // spectrogram as a heat map (Fig. 16) of an accelerated scan and of a recording.
      {"spectrum", "spectrum --surface paper-sine --motion uniform:velocity=30mm/s",
       {"Amplitude spectrum of simulated response (probe paper-table1", "amplitude spectrum (hann window, resolution 3 Hz)",
        "frequency f [Hz]", "amplitude [µm]", "simulated response z_indicated", "dominant ", "peak "}},
      {"spectrum-psd", "spectrum --surface paper-sine --motion uniform:velocity=30mm/s --psd",
       {"Power spectral density of simulated response", "Welch power spectral density (40 segments of 256 samples",
        "frequency f [Hz]", "PSD [µm²/Hz]", "simulated response z_indicated"}},
      {"spectrum-sweep", "spectrum --sweep --amplitude 40um --spacing 2mm --velocities 10mm/s:400mm/s --points 5",
       {"Spectrum against velocity: probe paper-table1, sine A = 40 µm, l = 2 mm", "scan velocity v [mm/s]",
        "dominant frequency of z_indicated", "dominant frequency [Hz]", "amplitude at the dominant frequency", "amplitude [µm]",
        "FFT of the simulated scan", "f = v/l", "closed form A|H(j 2π v/l)|", "resonance "}},
      {"spectrum-spectrogram",
       "spectrum --surface paper-sine --motion accel:acceleration=200mm/s^2,velocity=200mm/s --spectrogram --segment 50ms "
       "--overlap 0.75",
       {"Spectrogram of simulated response (probe paper-table1", "spectrogram (frames 0.05 s, hop 0.0125 s, resolution 20 Hz)",
        "time t [s]", "frequency f [Hz]", "amplitude [µm]", "<image"}},
      {"spectrum-spectrogram-recording", "spectrum " + decay_prototype + " --spectrogram",
       {"Spectrogram of ", "decay-prototype.csv", "spectrogram (frames 0.0256 s, hop 0.0128 s", "time t [s]",
        "frequency f [Hz]", "amplitude [µm]", "<image"}},
      // identify (Fig. 9): the decay with the fit and its envelope, and the spectrum of the fitted segment.
      {"identify", "identify " + decay_prototype,
       {"Free-decay identification of ", "decay-prototype.csv: ok", "free decay: f_n = ", "time t [s]", "z [µm]",
        "recording", "fitted model", "envelope: offset + drift ± B exp(-ξ ω_n t)", "release 0.1003 s",
        "amplitude spectrum of the fitted segment (hann window", "frequency f [Hz]", "amplitude [µm]",
        "recording, fitted segment", "f_d = "}},
      {"identify-clipped", "identify " + decay_clipped,
       {"decay-clipped.csv: ok", "free decay: f_n = ", "fitted model", "envelope: offset + drift",
        "amplitude spectrum of the fitted segment", "f_d = "}},
  };
  return c;
}

// The numbers in the figures' labels, each against an independent value: a closed form of the model
// computed here, or the parameters a committed recording was made with (examples/data/make_decay.py).
//   paper-eq10, b0/(a2 s^2 + a1 s + a0) = 13/(0.22 s^2 + 8.9573 s + 222300): w_n = sqrt(a0/a2),
//     xi = a1/(2 sqrt(a0 a2)); |H| peaks at f_r = f_n sqrt(1 - 2 xi^2).
//   paper-table1: w_n = sqrt(k_sp/J) = sqrt(22.234/2.2e-5), xi = 0.02. On a sine of spacing l = 2 mm
//     the excitation is f = v/l, so the resonance velocity is l f_r. The allowable velocity of the
//     amplitude measure, A(|H| - 1) = tol with A = 40 um, tol = 1 um, is |H| = 1 + tol/A, i.e. with
//     u = r^2: u^2 - (2 - 4 xi^2) u + 1 - 1/|H|^2 = 0, the smaller root, v = l f_n sqrt(u).
//   The uniform 30 mm/s scan of paper-sine (A = 40 um, l = 2 mm): the dominant line at f = v/l = 15 Hz
//     with amplitude A|H(j 2 pi 15 Hz)|; the start-up transient rings at f_d = f_n sqrt(1 - xi^2) and
//     decays, which the stationary sub-bin interpolation places within a tenth of the 3 Hz bin.
//   The recordings: decay-prototype.csv made with f_n = 144 Hz, xi = 0.0225 and decay-clipped.csv with
//     850 Hz, 0.01: the identified f_n and f_d within 4 of the standard uncertainty the label states.
struct LabelNumbers {
  std::string pattern;            // regex with the number(s) as groups
  std::vector<double> expected;   // one per group
  std::vector<double> tolerance;  // one per group (at least the label's rounding)
};

double u_of(const std::string& svg, const std::string& pattern) {
  std::smatch m;
  return std::regex_search(svg, m, std::regex(pattern)) ? std::stod(m[1].str()) : NAN;
}

std::vector<LabelNumbers> label_numbers(const std::string& name, const std::string& svg) {
  const double two_pi = 2 * std::numbers::pi;
  const double wn10 = std::sqrt(222300 / 0.22), xi10 = 8.9573 / (2 * std::sqrt(222300 * 0.22)), fn10 = wn10 / two_pi;
  const double fn1 = std::sqrt(22.234 / 2.2e-5) / two_pi, xi1 = 0.02, l = 2e-3;
  const double fr1 = fn1 * std::sqrt(1 - 2 * xi1 * xi1);
  const double H = 1 + 1e-6 / 40e-6, b = 2 - 4 * xi1 * xi1, u = (b - std::sqrt(b * b - 4 * (1 - 1 / (H * H)))) / 2;
  const double r15 = 15 / fn1, H15 = 1 / std::sqrt(std::pow(1 - r15 * r15, 2) + std::pow(2 * xi1 * r15, 2));
  if (name == "probe")
    return {{R"(f_n = ([0-9.]+) Hz, ξ = ([0-9.]+)\))", {fn10, xi10}, {0.006, 6e-6}},
            {R"(peak ([0-9.]+) Hz)", {fn10 * std::sqrt(1 - 2 * xi10 * xi10)}, {0.006}}};
  if (name == "curve")
    return {{R"(resonance ([0-9.]+) mm/s)", {1e3 * l * fr1}, {0.06}},
            {R"(allowable ([0-9.]+) mm/s)", {1e3 * l * fn1 * std::sqrt(u)}, {0.006}}};
  if (name == "spectrum-sweep") return {{R"(resonance ([0-9.]+) mm/s)", {1e3 * l * fr1}, {0.06}}};
  if (name == "spectrum")
    return {{R"(dominant ([0-9.]+) Hz, ([0-9.]+) µm)", {15, 40 * H15}, {0.0006, 0.006}},
            {R"(peak ([0-9.]+) Hz)", {fn1 * std::sqrt(1 - xi1 * xi1)}, {0.3}}};
  auto decay = [&](double fn, double xi) {
    const double uf = u_of(svg, R"(f_n = [0-9.]+ Hz ± ([0-9.e+-]+) Hz)");
    return std::vector<LabelNumbers>{{R"(free decay: f_n = ([0-9.]+) Hz)", {fn}, {4 * uf}},
                                     {R"(f_d = ([0-9.]+) Hz)", {fn * std::sqrt(1 - xi * xi)}, {4 * uf}}};
  };
  if (name == "identify") return decay(144, 0.0225);
  if (name == "identify-clipped") return decay(850, 0.01);
  return {};
}

void expect_label_numbers(const std::string& name, const std::string& svg) {
  for (const auto& n : label_numbers(name, svg)) {
    std::smatch m;
    if (!std::regex_search(svg, m, std::regex(n.pattern))) {
      ADD_FAILURE() << name << ": no label matches " << n.pattern;
      continue;
    }
    for (std::size_t k = 0; k < n.expected.size(); ++k) {
      ASSERT_TRUE(std::isfinite(n.tolerance[k])) << name << ": " << n.pattern;
      EXPECT_NEAR(std::stod(m[k + 1].str()), n.expected[k], n.tolerance[k]) << name << ": " << m[0].str();
    }
  }
}

}  // namespace

// A stand-in gnuplot that runs the real one and records its stderr and exit status in `rec`
// (stderr is passed on, so scanbound still sees it).
static fs::path recording_gnuplot(const fs::path& rec) {
  const fs::path p = rec / "gnuplot-recorded";
  const std::string r = rec.string();
  scanbound::test::write_text(p, "#!/bin/sh\n'" + scanbound::plot::find_gnuplot() + "' \"$@\" 2>'" + r +
                                     "/stderr'\nrc=$?\ncat '" + r + "/stderr' >&2\necho $rc >'" + r +
                                     "/status'\nexit $rc\n");
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

TEST(CliPlot, EveryCommandDrawsItsFigure) {
  const auto dir = scanbound::test::temp_dir("cli-plot");
  const auto rec = scanbound::test::temp_dir("cli-plot-gnuplot");
  ::setenv("SCANBOUND_GNUPLOT", recording_gnuplot(rec).c_str(), 1);
  struct Unset {  // also when an ASSERT below returns early: later tests must find the real gnuplot
    ~Unset() { ::unsetenv("SCANBOUND_GNUPLOT"); }
  } unset;
  for (const auto& c : cases()) {
    const auto fig = dir / (c.name + ".svg");
    fs::remove(rec / "stderr");
    fs::remove(rec / "status");
    const auto r = run_cli(c.args + " --plot " + quoted(fig));
    ASSERT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
    EXPECT_EQ(r.err, "") << c.name;
    // Every --plot says where it wrote the figure.
    EXPECT_NE(r.out.find("figure written to " + fig.string()), std::string::npos) << c.name << ":\n" << r.out;
    // gnuplot itself: it ran, exited 0 and printed nothing on stderr (no warning).
    ASSERT_TRUE(fs::exists(rec / "status")) << c.name << ": gnuplot did not run";
    EXPECT_EQ(slurp(rec / "status"), "0\n") << c.name;
    EXPECT_EQ(slurp(rec / "stderr"), "") << c.name;
    ASSERT_TRUE(fs::exists(fig)) << c.name;
    const std::string svg = slurp(fig);
    EXPECT_GT(svg.size(), 5000u) << c.name;
    for (const auto& t : c.texts) EXPECT_NE(svg.find(t), std::string::npos) << c.name << ": '" << t << "' missing";
    expect_label_numbers(c.name, svg);
    // The accelerated scan's label shows the ΔA the analysis computed (its JSON; ΔA itself is checked
    // against Boost.Odeint in test_deviation's accelerated-scan test).
    if (c.name == "accel") {
      const auto j = scanbound::test::run_json(c.args + " --json");
      const double dA = j["points"][0]["delta_amplitude_m"].get<double>();
      char label[64];
      std::snprintf(label, sizeof label, "a = 50 mm/s², ΔA = %.3g µm", dA * 1e6);
      EXPECT_NE(svg.find(label), std::string::npos) << label;
    }
  }
  // Nothing else in the folder: no temporary files, no script unless asked.
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".svg" ? 0 : 1;
  EXPECT_EQ(n, 0u);
}

TEST(CliPlot, PngAndPdfByExtension) {
  const auto dir = scanbound::test::temp_dir("cli-plot-formats");
  ASSERT_EQ(run_cli("probe --plot " + quoted(dir / "b.png")).exit_code, 0);
  ASSERT_EQ(run_cli("probe --plot " + quoted(dir / "b.pdf")).exit_code, 0);
  EXPECT_EQ(slurp(dir / "b.png").substr(1, 3), "PNG");
  EXPECT_EQ(slurp(dir / "b.pdf").substr(0, 5), "%PDF-");
}

// The fraction of a PNG's pixels in the columns [from, to) (fractions of its width) whose colour is
// strong (max - min channel > 80): the heat map's palette, not the grey and black of axes and text.
static double coloured_fraction(const fs::path& png, double from, double to) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, png.c_str())) return -1;
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> buf(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, buf.data(), 0, nullptr)) return -1;
  const std::size_t w = img.width, x0 = static_cast<std::size_t>(from * w), x1 = static_cast<std::size_t>(to * w);
  std::size_t k = 0, n = 0;
  for (std::size_t y = 0; y < img.height; ++y)
    for (std::size_t x = x0; x < x1; ++x, ++n) {
      const unsigned char* p = &buf[3 * (y * w + x)];
      k += std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 80 ? 1 : 0;
    }
  return n ? static_cast<double>(k) / static_cast<double>(n) : -1;
}

TEST(CliPlot, SpectrogramPngIsAHeatMap) {
  // The accelerated scan of Fig. 16: its band, rising from 0 to 100 Hz, fills much of the map.
  const auto dir = scanbound::test::temp_dir("cli-plot-spectrogram");
  const auto png = dir / "sg.png";
  const auto r = run_cli(
      "spectrum --surface paper-sine --motion accel:acceleration=200mm/s^2,velocity=200mm/s --spectrogram --segment 50ms "
      "--overlap 0.75 --plot " + quoted(png));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::string bytes = slurp(png);
  ASSERT_GT(bytes.size(), 8000u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  scanbound::test::Screenshot s;
  ASSERT_TRUE(scanbound::test::decode_png(png.string(), s));
  EXPECT_EQ(s.width, 900);
  EXPECT_GT(s.distinct_colours, 100u) << "a colour gradient, not a few line colours";
  // Painted in the palette's oranges and reds: the map (left 80 % of the figure; a figure of curves
  // has about 1 % there, this one 8 %) and the colour box (right 20 %; 11 %).
  EXPECT_GT(coloured_fraction(png, 0, 0.8), 0.04);
  EXPECT_GT(coloured_fraction(png, 0.8, 1), 0.05);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1) << "only the figure";
}

TEST(CliPlot, SpectrogramOfOneFrameIsAnInputError) {
  // A 0.3 s segment of a 0.33 s scan gives one frame: nothing to draw as a map. Nothing is written,
  // not even the -o table (the figure is built before it).
  const auto dir = scanbound::test::temp_dir("cli-plot-one-frame");
  const auto r = run_cli("spectrum --surface paper-sine --motion uniform:velocity=30mm/s --spectrogram --segment 300ms -o " +
                         quoted(dir / "sg.csv") + " --plot " + quoted(dir / "sg.svg"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("at least 2 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--segment"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(CliPlot, KeepPlotScriptRedraws) {
  const auto dir = scanbound::test::temp_dir("cli-plot-keep");
  const auto r = run_cli("curve --amplitude 40um --spacing 2mm --keep-plot-script --plot " + quoted(dir / "c.svg"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir / "c.gp"));
  ASSERT_TRUE(fs::exists(dir / "c.dat"));
  const std::string gp = slurp(dir / "c.gp");
  EXPECT_NE(gp.find("set terminal svg"), std::string::npos);
  EXPECT_NE(gp.find("'c.dat'"), std::string::npos);
  fs::remove(dir / "c.svg");
  const std::string cmd = "cd " + quoted(dir) + " && gnuplot c.gp 2>err.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp(dir / "err.txt"), "");
  EXPECT_NE(slurp(dir / "c.svg").find("stage III"), std::string::npos);
}

TEST(CliPlot, UnknownExtensionFailsBeforeWork) {
  const auto dir = scanbound::test::temp_dir("cli-plot-ext");
  const std::vector<std::pair<std::string, std::string>> cmds = {
      {"probe", "out.toml"}, {"curve --amplitude 40um --spacing 2mm", "out.csv"}, {"plan", "out.csv"}};
  for (const auto& [cmd, out] : cmds) {
    const auto r = run_cli(cmd + " -o " + quoted(dir / out) + " --plot " + quoted(dir / "f.jpg"));
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_NE(r.err.find("f.jpg"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(".svg, .png or .pdf"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(dir)) << cmd << ": nothing written";
  }
}

TEST(CliPlot, UnwritablePath) {
  const auto r = run_cli("curve --amplitude 40um --spacing 2mm --plot /nonexistent-folder/f.svg");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists("/nonexistent-folder"));
}

TEST(CliPlot, GnuplotMissingAtRunTime) {
  const auto dir = scanbound::test::temp_dir("cli-plot-missing");
  // 1. SCANBOUND_GNUPLOT points to a missing program.
  ::setenv("SCANBOUND_GNUPLOT", (dir / "no-gnuplot").c_str(), 1);
  auto r = run_cli("accel --amplitude 40um --spacing 2mm --velocity 30mm/s --acceleration 50mm/s^2 --plot " +
                   quoted(dir / "a.svg"));
  ::unsetenv("SCANBOUND_GNUPLOT");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("apt-get install gnuplot-nox"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "") << "the check comes before the analysis";
  // 2. No gnuplot in PATH.
  const std::string old_path = std::getenv("PATH");
  ::setenv("PATH", (dir / "empty-bin").c_str(), 1);
  r = run_cli("probe --plot " + quoted(dir / "b.svg"));
  ::setenv("PATH", old_path.c_str(), 1);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not found in PATH"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("make deps"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir)) << "no partial figure";
}

TEST(CliPlot, GnuplotWarningFailsTheCommand) {
  // A gnuplot that draws the figure, exits 0 and warns on stderr: every command fails (exit 1,
  // gnuplot quoted) and leaves no figure.
  const auto dir = scanbound::test::temp_dir("cli-plot-warn");
  const auto fake = dir / "gnuplot-warns";
  scanbound::test::write_text(fake, "#!/bin/sh\ngnuplot \"$@\"\necho 'warning: injected' >&2\n");
  fs::permissions(fake, fs::perms::owner_all);
  ::setenv("SCANBOUND_GNUPLOT", fake.c_str(), 1);
  const std::vector<std::pair<std::string, std::string>> cmds = {
      {"probe.svg", "probe"},
      {"spectrum.svg", "spectrum --surface paper-sine --motion uniform:velocity=30mm/s"},
      {"sweep.svg", "spectrum --sweep --amplitude 40um --spacing 2mm --velocities 10mm/s:400mm/s --points 3"},
      {"spectrogram.svg", "spectrum " + decay_prototype + " --spectrogram"},
      {"identify.svg", "identify " + decay_prototype}};
  for (const auto& [name, cmd] : cmds) {
    const auto fig = dir / name;
    const auto r = run_cli(cmd + " --plot " + quoted(fig));
    EXPECT_EQ(r.exit_code, 1) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("gnuplot warned"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("warning: injected"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_FALSE(fs::exists(fig)) << cmd;
  }
  ::unsetenv("SCANBOUND_GNUPLOT");
}

TEST(CliReport, SelfContainedPageInTheBrowser) {
  const auto dir = scanbound::test::temp_dir("cli-report");
  const auto page = dir / "report.html";
  const auto r = run_cli("report --json -o " + quoted(page));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"figures\": 5"), std::string::npos) << r.out;
  const std::string html = slurp(page);
  for (const char* s : {"1. Probe", "2. Velocity-amplitude analysis", "3. Acceleration analysis", "4. Spectra",
                        "5. Scan plan", "baseline: constant velocity", "paper as published", "<svg"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  // Each figure has a caption with numbers.
  const std::regex caption(R"(<figcaption><b>Figure \d\.</b>[^<]*\d[^<]*</figcaption>)");
  EXPECT_EQ(std::distance(std::sregex_iterator(html.begin(), html.end(), caption), std::sregex_iterator()), 5);
  EXPECT_TRUE(scanbound::test::external_references(html).empty());
  // Only the page itself in the folder: nothing else to load.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  const auto shot = scanbound::test::screenshot(page, dir / "browser");
  ASSERT_TRUE(shot.ok) << shot.log;
  EXPECT_EQ(shot.width, 1200);
  EXPECT_GT(shot.distinct_colours, 100u);
  EXPECT_GT(shot.non_white_fraction, 0.03);
  EXPECT_TRUE(scanbound::test::failed_loads(shot.log).empty()) << shot.log;
}

TEST(CliReport, BadOutput) {
  auto r = run_cli("report -o /nonexistent-folder/r.html");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  r = run_cli("report");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("-o"), std::string::npos) << r.err;
  const auto dir = scanbound::test::temp_dir("cli-report-bad");
  r = run_cli("report -o " + quoted(dir / "r.txt"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(fs::is_empty(dir));
}

// Figures through gnuplot: output formats, labels and legends in the SVG, kept scripts that re-run,
// warnings and failures of gnuplot as errors, a missing gnuplot, no partial files; the spectrogram
// heat map, the spectrum's zoom and the identification figure checked against what they draw.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>

#include "browser.hpp"
#include "free_decay_synth.hpp"
#include "scanbound/error.hpp"
#include "scanbound/plot.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using namespace scanbound;
using namespace scanbound::plot;
using scanbound::test::expect_input_error;
using scanbound::test::slurp;

namespace {

Figure sample_figure() {
  Figure f;
  f.title = "Sample figure µm";
  Panel a;
  a.title = "first panel";
  a.x_label = "scan velocity v [mm/s]";
  a.y_label = "deviation [µm]";
  Series s;
  s.label = "curve one";
  for (int i = 0; i < 50; ++i) {
    s.x.push_back(i);
    s.y.push_back(i * i * 0.01);
  }
  a.series.push_back(s);
  s.label = "curve two";
  s.dashed = true;
  for (auto& y : s.y) y *= 0.5;
  s.y[10] = NAN;  // a gap: the line breaks, no warning
  a.series.push_back(s);
  a.hlines.push_back({10, "tolerance 10 µm"});
  a.bands.push_back({5, 20, "stage I"});
  a.markers.push_back({30, "resonance 30 mm/s"});
  Panel b;
  b.title = "heat map";
  b.x_label = "time t [s]";
  b.y_label = "frequency f [Hz]";
  b.legend = "off";
  HeatMap h;
  h.z_label = "amplitude [µm]";
  for (int i = 0; i < 8; ++i) h.x.push_back(i * 0.1);
  for (int j = 0; j < 6; ++j) h.y.push_back(j * 10.0);
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 8; ++i) h.z.push_back(i + j);
  b.heatmaps.push_back(h);
  f.panels = {a, b};
  return f;
}

// Files in a folder (to check that nothing temporary is left behind).
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

struct EnvGuard {
  std::string name;
  std::string old;
  bool had;
  EnvGuard(std::string n, const std::string& value) : name(std::move(n)) {
    const char* o = std::getenv(name.c_str());
    had = o != nullptr;
    if (had) old = o;
    ::setenv(name.c_str(), value.c_str(), 1);
  }
  ~EnvGuard() {
    if (had) ::setenv(name.c_str(), old.c_str(), 1);
    else ::unsetenv(name.c_str());
  }
};

// A stand-in gnuplot that runs the real one, then adds a warning on stderr (exit status 0).
fs::path warning_gnuplot(const fs::path& dir) {
  const fs::path p = dir / "gnuplot-warns";
  scanbound::test::write_text(p, "#!/bin/sh\n" + find_gnuplot() + " \"$@\"\necho 'warning: injected by the test' >&2\n");
  fs::permissions(p, fs::perms::owner_all);
  return p;
}
fs::path failing_gnuplot(const fs::path& dir) {
  const fs::path p = dir / "gnuplot-fails";
  scanbound::test::write_text(p, "#!/bin/sh\necho 'line 1: simulated failure' >&2\nexit 1\n");
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

}  // namespace

TEST(Plot, FormatFromExtension) {
  EXPECT_EQ(format_from_path("a/b.svg"), Format::svg);
  EXPECT_EQ(format_from_path("b.png"), Format::png);
  EXPECT_EQ(format_from_path("b.pdf"), Format::pdf);
  for (const std::string bad : {"b.jpg", "b", "b.SVG", "b.svg.txt"}) {
    try {
      (void)format_from_path(bad);
      FAIL() << bad;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(bad), std::string::npos) << m;
      EXPECT_NE(m.find(".svg, .png or .pdf"), std::string::npos) << m;
    }
  }
}

TEST(Plot, SvgHoldsLabelsLegendAndTitle) {
  const auto dir = scanbound::test::temp_dir("plot-svg");
  const auto path = dir / "fig.svg";
  render(sample_figure(), path.string());
  const std::string svg = slurp(path);
  ASSERT_GT(svg.size(), 1000u);
  for (const char* text : {"Sample figure µm", "first panel", "scan velocity v [mm/s]", "deviation [µm]", "curve one",
                           "curve two", "tolerance 10 µm", "stage I", "resonance 30 mm/s", "time t [s]",
                           "frequency f [Hz]", "amplitude [µm]"})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  EXPECT_NE(svg.find("<image"), std::string::npos) << "heat map drawn as an image";
  EXPECT_EQ(listing(dir), (std::set<std::string>{"fig.svg"})) << "no temporary file left";
}

TEST(Plot, PngAndPdfAreReal) {
  const auto dir = scanbound::test::temp_dir("plot-formats");
  render(sample_figure(), (dir / "f.png").string());
  render(sample_figure(), (dir / "f.pdf").string());
  const std::string png = slurp(dir / "f.png"), pdf = slurp(dir / "f.pdf");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  scanbound::test::Screenshot s;
  ASSERT_TRUE(scanbound::test::decode_png((dir / "f.png").string(), s));
  EXPECT_EQ(s.width, 900);
  EXPECT_GT(s.distinct_colours, 20u);
  EXPECT_GT(s.non_white_fraction, 0.02);
}

TEST(Plot, KeptScriptRedrawsWithoutWarnings) {
  const auto dir = scanbound::test::temp_dir("plot-keep");
  render(sample_figure(), (dir / "fig.svg").string(), {true});
  ASSERT_TRUE(fs::exists(dir / "fig.gp"));
  ASSERT_TRUE(fs::exists(dir / "fig.dat"));
  fs::remove(dir / "fig.svg");
  // The user's way: from the folder, `gnuplot fig.gp`; exit 0 and nothing on stderr.
  const std::string cmd = "cd '" + dir.string() + "' && '" + find_gnuplot() + "' fig.gp 2>stderr.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp(dir / "stderr.txt"), "");
  EXPECT_NE(slurp(dir / "fig.svg").find("curve one"), std::string::npos);
}

TEST(Plot, GnuplotWarningIsAnErrorAndLeavesTheOldFile) {
  const auto dir = scanbound::test::temp_dir("plot-warn");
  const auto path = dir / "fig.svg";
  scanbound::test::write_text(path, "old");
  EnvGuard g("SCANBOUND_GNUPLOT", warning_gnuplot(dir).string());
  try {
    render(sample_figure(), path.string());
    FAIL() << "a gnuplot warning must fail";
  } catch (const PlotError& e) {
    EXPECT_NE(std::string(e.what()).find("warning: injected"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(path), "old") << "the figure is replaced only when gnuplot succeeded";
  EXPECT_EQ(listing(dir), (std::set<std::string>{"fig.svg", "gnuplot-warns"}));
}

TEST(Plot, GnuplotFailureIsAnError) {
  const auto dir = scanbound::test::temp_dir("plot-fail");
  EnvGuard g("SCANBOUND_GNUPLOT", failing_gnuplot(dir).string());
  try {
    render(sample_figure(), (dir / "fig.png").string());
    FAIL();
  } catch (const PlotError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("exit status 1"), std::string::npos) << m;
    EXPECT_NE(m.find("simulated failure"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(dir / "fig.png"));
}

TEST(Plot, MissingGnuplotSaysWhatToInstall) {
  const auto dir = scanbound::test::temp_dir("plot-missing");
  {
    EnvGuard g("SCANBOUND_GNUPLOT", (dir / "no-such-gnuplot").string());
    try {
      check_plot_path((dir / "f.svg").string());
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("apt-get install gnuplot-nox"), std::string::npos) << e.what();
    }
  }
  {
    EnvGuard g("PATH", (dir / "empty").string());
    ::unsetenv("SCANBOUND_GNUPLOT");
    try {
      render(sample_figure(), (dir / "f.svg").string());
      FAIL();
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("not found in PATH"), std::string::npos) << m;
      EXPECT_NE(m.find("make deps"), std::string::npos) << m;
    }
  }
  EXPECT_TRUE(listing(dir).empty());
}

TEST(Plot, UnwritableFolder) {
  EXPECT_THROW(check_plot_path("/nonexistent-folder/f.svg"), InputError);
  const auto dir = scanbound::test::temp_dir("plot-dir");
  EXPECT_THROW(check_plot_path(dir.string() + ".svg/"), InputError);
  fs::create_directories(dir / "d.svg");
  EXPECT_THROW(check_plot_path((dir / "d.svg").string()), InputError);
}

TEST(Plot, DecimationKeepsEveryExtreme) {
  // Independent reference: the min and max of every bucket-sized window survive.
  std::vector<double> x, y;
  for (int i = 0; i < 100000; ++i) {
    x.push_back(i);
    y.push_back(std::sin(i * 0.001) + ((i % 997) == 0 ? 5.0 : 0.0) - ((i % 1511) == 0 ? 7.0 : 0.0));
  }
  std::vector<double> xo, yo;
  decimate_minmax(x, y, 500, xo, yo);
  EXPECT_LE(xo.size(), 4 * 500u + 4);
  EXPECT_DOUBLE_EQ(*std::max_element(yo.begin(), yo.end()), *std::max_element(y.begin(), y.end()));
  EXPECT_DOUBLE_EQ(*std::min_element(yo.begin(), yo.end()), *std::min_element(y.begin(), y.end()));
  for (std::size_t i = 0; i < x.size(); i += 997) {  // every spike is kept
    if (i % 1511 == 0) continue;
    EXPECT_NE(std::find(xo.begin(), xo.end(), x[i]), xo.end()) << i;
  }
  EXPECT_TRUE(std::is_sorted(xo.begin(), xo.end()));
  EXPECT_EQ(xo.front(), 0);
  EXPECT_EQ(xo.back(), 99999);
}

TEST(Plot, BodeFigureOfThePaperProbe) {
  // The magnitude drawn at the peak equals the closed-form peak gain 1/(2 xi sqrt(1 - xi^2)).
  const Probe p = builtin_probe("paper-eq10");
  const Figure f = probe_bode_figure({p});
  ASSERT_EQ(f.panels.size(), 2u);
  const auto& mag = f.panels[0].series.at(0);
  const double xi = p.damping_ratio;
  const double peak_db = 20 * std::log10(1 / (2 * xi * std::sqrt(1 - xi * xi)));
  EXPECT_NEAR(*std::max_element(mag.y.begin(), mag.y.end()), peak_db, 1e-3);
  const auto& ph = f.panels[1].series.at(0);
  EXPECT_NEAR(ph.y.front(), 0, 1.0);
  EXPECT_NEAR(ph.y.back(), -180, 2.0);
}

TEST(Plot, SpectrogramFigureIsTheStftAsAHeatMap) {
  // 2 um at 50 Hz for the first second, then 1 um at 120 Hz; 2 kHz for 2 s.
  const double dt = 1 / 2000.0;
  std::vector<double> x(4000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) * dt;
    x[i] = t < 1 ? 2e-6 * std::sin(2 * std::numbers::pi * 50 * t) : 1e-6 * std::sin(2 * std::numbers::pi * 120 * t);
  }
  StftOptions so;
  so.segment_length = 200;  // 10 Hz resolution
  const Spectrogram sg = spectrogram(x, dt, 0, so);
  const Figure f = spectrogram_figure(sg, "two tones");
  ASSERT_EQ(f.panels.size(), 1u);
  const Panel& p = f.panels[0];
  EXPECT_EQ(p.x_label, "time t [s]");
  EXPECT_EQ(p.y_label, "frequency f [Hz]");
  ASSERT_EQ(p.heatmaps.size(), 1u);
  const HeatMap& h = p.heatmaps[0];
  EXPECT_EQ(h.z_label, "amplitude [µm]");
  ASSERT_EQ(h.x, sg.time_s);
  // Automatic frequency range: nothing above it reaches 1 % of the largest amplitude, and it ends
  // within 1.5x the highest frequency that does (the frame across the switch at 1 s splatters past
  // 120 Hz), far below Nyquist (1 kHz).
  const double peak = *std::max_element(sg.amplitude.begin(), sg.amplitude.end());
  double top = 0;
  for (std::size_t b = 0; b < sg.bins; ++b)
    for (std::size_t t = 0; t < sg.frames; ++t)
      if (sg.at(t, b) >= 0.01 * peak) top = std::max(top, sg.frequency_hz[b]);
  ASSERT_GE(h.y.size(), 13u);
  EXPECT_GE(h.y.back(), 120.0);
  EXPECT_GE(h.y.back(), top);
  EXPECT_LE(h.y.back(), 1.5 * top);
  EXPECT_LT(h.y.back(), 400.0);
  // Every cell is the STFT amplitude in µm; each frame's largest cell is its tone.
  for (std::size_t t = 0; t < sg.frames; ++t) {
    std::size_t best = 0;
    for (std::size_t b = 0; b < h.y.size(); ++b) {
      ASSERT_DOUBLE_EQ(h.z[b * h.x.size() + t], sg.at(t, b) * 1e6);
      if (h.z[b * h.x.size() + t] > h.z[best * h.x.size() + t]) best = b;
    }
    const double tc = sg.time_s[t];
    if (tc + sg.segment_duration_s / 2 < 1) {
      EXPECT_DOUBLE_EQ(h.y[best], 50.0) << tc;
    } else if (tc - sg.segment_duration_s / 2 > 1) {
      EXPECT_DOUBLE_EQ(h.y[best], 120.0) << tc;
    }
  }
  // An explicit limit.
  const Figure g = spectrogram_figure(sg, "two tones", 60);
  EXPECT_LE(g.panels[0].heatmaps[0].y.back(), 60.0);
  // gnuplot: an image with a labelled colour box, axes fitted to the map (no 5 % margin).
  const std::string gp = gnuplot_script(f, Format::svg, "f.dat", "f.svg");
  EXPECT_NE(gp.find("with image"), std::string::npos);
  EXPECT_NE(gp.find("set cblabel 'amplitude [µm]'"), std::string::npos);
  EXPECT_NE(gp.find("set offsets 0, 0, 0, 0"), std::string::npos);
  const auto dir = scanbound::test::temp_dir("plot-spectrogram");
  render(f, (dir / "sg.svg").string());
  const std::string svg = slurp(dir / "sg.svg");
  for (const char* text : {"two tones", "time t [s]", "frequency f [Hz]", "amplitude [µm]", "<image"})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  // One frame is no map.
  so.segment_length = 4000;
  expect_input_error([&] { (void)spectrogram_figure(spectrogram(x, dt, 0, so), "one frame"); },
                     {"spectrogram", "1 frame", "at least 2 frames", "StftOptions.segment_length"});
}

TEST(Plot, SpectrumFigureZoomsToItsPeaks) {
  // 3 um at 40 Hz and 0.2 um at 400 Hz: the axis reaches past the small peak, which is drawn as a point.
  const double dt = 1 / 4000.0;
  std::vector<double> x(8000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) * dt;
    x[i] = 3e-6 * std::sin(2 * std::numbers::pi * 40 * t) + 0.2e-6 * std::sin(2 * std::numbers::pi * 400 * t);
  }
  const AmplitudeSpectrum s = amplitude_spectrum(x, dt);
  const Figure f = spectrum_figure(s, "two tones", "signal");
  const Panel& p = f.panels.at(0);
  EXPECT_EQ(p.x_label, "frequency f [Hz]");
  EXPECT_EQ(p.y_label, "amplitude [µm]");
  ASSERT_EQ(p.markers.size(), 1u);
  EXPECT_NEAR(p.markers[0].x, 40, 1e-3);
  ASSERT_EQ(p.series.size(), 2u);
  ASSERT_EQ(p.series[1].x.size(), 1u);
  EXPECT_NEAR(p.series[1].x[0], 400, 1e-2);
  EXPECT_NEAR(p.series[1].y[0], 0.2, 0.2 * 0.02);
  EXPECT_GE(p.x_max, 400);
  EXPECT_LE(p.x_max, 600 + 1e-9);
}

TEST(Plot, IdentifyFigureShowsDecayFitEnvelopeAndSpectrum) {
  scanbound::test::DecaySpec spec;  // the prototype: 144 Hz, xi = 0.0225, 1 % noise
  const auto rec = scanbound::test::make_decay(spec);
  const UniformSignal s = make_uniform_signal(rec.t, rec.z);
  const IdentifyResult r = identify_free_decay(s);
  ASSERT_EQ(r.status, IdentifyStatus::ok) << r.message;
  const Figure f = identify_figure(s, r, "decay");
  ASSERT_EQ(f.panels.size(), 2u);
  const Panel& d = f.panels[0];
  EXPECT_EQ(d.x_label, "time t [s]");
  EXPECT_EQ(d.y_label, "z [µm]");
  ASSERT_EQ(d.series.size(), 4u);
  EXPECT_EQ(d.series[0].label, "recording");
  EXPECT_EQ(d.series[1].label, "fitted model");
  EXPECT_EQ(d.series[2].label.rfind("envelope", 0), 0u);
  // The model lies inside its envelope: |z - (offset + drift)| <= B e^{-sigma t} (cos of the model).
  const auto& m = d.series[1];
  const auto& up = d.series[2];
  const auto& lo = d.series[3];
  ASSERT_EQ(m.x.size(), up.x.size());
  for (std::size_t i = 0; i < m.x.size(); ++i) {
    ASSERT_LE(m.y[i], up.y[i] + 1e-9) << i;
    ASSERT_GE(m.y[i], lo.y[i] - 1e-9) << i;
  }
  ASSERT_EQ(d.markers.size(), 1u);
  EXPECT_NEAR(d.markers[0].x, rec.release_time_s, 2 * rec.time_step_s);
  // The spectrum of the fitted segment peaks at f_d, recording and model alike.
  const Panel& sp = f.panels[1];
  EXPECT_EQ(sp.x_label, "frequency f [Hz]");
  EXPECT_EQ(sp.y_label, "amplitude [µm]");
  ASSERT_EQ(sp.series.size(), 2u);
  for (const auto& sr : sp.series) {
    const auto k = std::max_element(sr.y.begin(), sr.y.end()) - sr.y.begin();
    EXPECT_NEAR(sr.x[static_cast<std::size_t>(k)], r.damped_frequency_hz, 1.0) << sr.label;
  }
  ASSERT_EQ(sp.markers.size(), 1u);
  EXPECT_DOUBLE_EQ(sp.markers[0].x, r.damped_frequency_hz);
  EXPECT_GE(sp.x_max, 2 * r.damped_frequency_hz);
  const auto dir = scanbound::test::temp_dir("plot-identify");
  render(f, (dir / "id.svg").string());
  const std::string svg = slurp(dir / "id.svg");
  for (const char* text : {"decay", "recording", "fitted model", "envelope", "recording, fitted segment", "f_d = "})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
}

TEST(Plot, IdentifyFigureWithoutAModel) {
  // Noise only: no model, so the recording and its spectrum alone, and the figure still draws.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd(0, 1e-6);
  std::vector<double> t(2000), z(2000);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = static_cast<double>(i) / 5000;
    z[i] = nd(rng);
  }
  const UniformSignal s = make_uniform_signal(t, z);
  const IdentifyResult r = identify_free_decay(s);
  ASSERT_FALSE(r.has_estimate()) << r.message;
  const Figure f = identify_figure(s, r, "noise");
  ASSERT_EQ(f.panels.size(), 2u);
  EXPECT_EQ(f.panels[0].title, "recording (no model identified)");
  ASSERT_EQ(f.panels[0].series.size(), 1u);
  EXPECT_TRUE(f.panels[0].markers.empty());
  ASSERT_EQ(f.panels[1].series.size(), 1u);
  EXPECT_EQ(f.panels[1].series[0].label, "recording");
  const auto dir = scanbound::test::temp_dir("plot-identify-none");
  render(f, (dir / "id.svg").string());
  EXPECT_NE(slurp(dir / "id.svg").find("amplitude spectrum of the recording"), std::string::npos);
}

// The sphere figure's T panel starts at 0, and a sweep whose T is rounding noise (a sphere without form
// error: T ~ 1e-12 um) is drawn on a 1 um axis (the MPE's, when given), not on gnuplot's automatic range
// that would show the noise as a curve.
TEST(PlotFigures, SphereFigureDoesNotZoomIntoRoundingNoise) {
  std::vector<scanbound::SphereTestResult> sweep(3);
  for (int i = 0; i < 3; ++i) {
    sweep[i].velocity_m_s = 0.05 * (i + 1);
    sweep[i].form_range_m = 5.2e-18;
    sweep[i].size_error_m = 1e-6 * (i + 1);
  }
  const scanbound::plot::Figure f = scanbound::plot::sphere_figure(sweep, 0, "t");
  ASSERT_EQ(f.panels.size(), 2u);
  EXPECT_EQ(f.panels[0].y_min, 0);
  EXPECT_EQ(f.panels[0].y_max, 1.0);
  EXPECT_NEAR(scanbound::plot::sphere_figure(sweep, 2e-6, "t").panels[0].y_max, 2.2, 1e-12);
  sweep[1].form_range_m = 0.5e-6;  // a real form range: the automatic upper end
  EXPECT_TRUE(std::isnan(scanbound::plot::sphere_figure(sweep, 0, "t").panels[0].y_max));
}

// --plot on every command, --keep-plot-script, bad plot paths, gnuplot missing at run time, and the
// HTML report opened in headless Chromium.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>

#include "browser.hpp"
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

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"probe", "--probe paper-eq10 probe",
       {"Bode diagram of probe paper-eq10", "frequency f [Hz]", "|H| [dB]", "arg H [deg]",
        "paper-eq10 (f_n = 159.98 Hz, ξ = 0.02025)", "peak 159.92 Hz"}},
      {"curve", "curve --peak-to-valley 80um --spacing 2mm --tolerance 1um",
       {"scan velocity v [mm/s]", "indicated amplitude A_m [µm]", "|amplitude deviation| [µm]", "tolerance 1 µm",
        "true amplitude A = 40 µm", "stage I", "stage II", "stage III", "resonance 319.9 mm/s", "allowable 50 mm/s"}},
      {"curve-transient", "curve --peak-to-valley 80um --spacing 2mm --velocities 5mm/s:160mm/s --transient",
       {"Start-up oscillation from rest", "position x [mm]", "z_m - z [µm]", "v = 5 mm/s", "v = 160 mm/s",
        "with the start-up transient (first 10 periods)", "steady state A(|H| - 1)", "max z_m - A [µm]"}},
      {"accel",
       "accel --peak-to-valley 80um --spacing 2mm --velocity 60mm/s --acceleration 50mm/s^2 --acceleration 200mm/s^2",
       {"z_m [µm]", "A_k - A [µm]", "acceleration a [mm/s²]", "ΔA [µm]", "a = 50 mm/s², ΔA = 0.315 µm",
        "chosen peaks 1, 5", "ΔA (exact simulation)"}},
      {"simulate", "simulate --surface paper-arc --motion uniform:velocity=40mm/s --tolerance 0.08um",
       {"true profile z", "indicated z_m", "deviation e [µm]", "height [µm]", "tolerance ±0.08 µm", "position x [mm]"}},
      {"plan", "plan",
       {"Scan plan: probe paper-table1, surface paper-arc", "velocity v [mm/s]", "plan (", "constant velocity (",
        "paper's strategy (", "paper as published (", "tolerance ±0.08 µm", "deviation e [µm]"}},
  };
  return c;
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

TEST(CliPlot, EveryCommandDrawsItsFigure) {
  const auto dir = scanbound::test::temp_dir("cli-plot");
  for (const auto& c : cases()) {
    const auto fig = dir / (c.name + ".svg");
    const auto r = run_cli(c.args + " --plot " + quoted(fig));
    ASSERT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
    EXPECT_EQ(r.err, "") << c.name;
    ASSERT_TRUE(fs::exists(fig)) << c.name;
    const std::string svg = slurp(fig);
    EXPECT_GT(svg.size(), 5000u) << c.name;
    for (const auto& t : c.texts) EXPECT_NE(svg.find(t), std::string::npos) << c.name << ": '" << t << "' missing";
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
  const auto dir = scanbound::test::temp_dir("cli-plot-warn");
  const auto fake = dir / "gnuplot-warns";
  scanbound::test::write_text(fake, "#!/bin/sh\ngnuplot \"$@\"\necho 'warning: injected' >&2\n");
  fs::permissions(fake, fs::perms::owner_all);
  ::setenv("SCANBOUND_GNUPLOT", fake.c_str(), 1);
  const auto r = run_cli("probe --plot " + quoted(dir / "b.svg"));
  ::unsetenv("SCANBOUND_GNUPLOT");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("warning: injected"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "b.svg"));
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

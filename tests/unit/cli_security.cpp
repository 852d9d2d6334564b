// No input runs code (issue 15, item 1): text from user data (probe names and notes, file names)
// reaches gnuplot only as data. Each case carries a payload that would run `touch MARKER` if it
// became script text: after a line break (a new gnuplot command) or in backquotes (gnuplot's command
// substitution inside double-quoted strings). The marker files must never appear, and the figures
// must still be drawn, with the text as given.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::quote;
using scanbound::test::run_cli;
using scanbound::test::read_file;
using scanbound::test::write_text;

namespace {


// A TOML basic string (\n and \" escaped) holding both kinds of payload for marker files in `dir`.
std::string toml_payload(const fs::path& dir, const std::string& tag) {
  const std::string line = "\\nsystem(\\\"touch " + (dir / ("PWNED-line-" + tag)).string() + "\\\")\\n#";
  const std::string tick = "`touch " + (dir / ("PWNED-tick-" + tag)).string() + "`";
  return "p7" + line + " " + tick + " it's \\\\";
}

std::vector<fs::path> markers(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("PWNED", 0) == 0) found.push_back(e.path());
  return found;
}

}  // namespace

TEST(CliSecurity, ProbeNameAndNoteNeverRunAsGnuplotCommands) {
  const auto dir = scanbound::test::temp_dir("cli-security");
  const auto probe = dir / "probe.toml";
  write_text(probe, "name = \"" + toml_payload(dir, "name") + "\"\nnote = \"" + toml_payload(dir, "note") +
                        "\"\n[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\n");
  const std::string p = " --probe " + quote(probe);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"probe", "probe" + p + " --plot " + quote(dir / "probe.svg")},
      {"simulate", "simulate" + p + " --surface paper-sine --motion uniform:velocity=30mm/s --plot " + quote(dir / "sim.svg")},
      {"plan", "plan" + p + " --plot " + quote(dir / "plan.svg")},
      {"report", "report" + p + " -o " + quote(dir / "report.html")},
  };
  for (const auto& [name, args] : cases) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_TRUE(markers(dir).empty()) << name << ": a payload in the probe's name ran as a command";
  }
  // The figures were drawn with the name as given (its words on the page, its line break honoured).
  for (const char* f : {"probe.svg", "sim.svg", "plan.svg"}) {
    ASSERT_TRUE(fs::exists(dir / f)) << f;
    EXPECT_NE(read_file(dir / f).find("PWNED-tick-name"), std::string::npos) << f << ": the name is not drawn as text";
  }
  EXPECT_TRUE(markers(dir).empty());
  fs::remove_all(dir);
}

TEST(CliSecurity, FileNamesNeverRunAsGnuplotCommands) {
  const auto dir = scanbound::test::temp_dir("cli-security-files");
  // A profile and a figure whose names hold a line break and a backquoted command (no '/': a file
  // name). The commands would run in gnuplot's working folder, the test's own.
  const fs::path cwd = fs::current_path();
  const std::string evil = "a\nsystem(\"touch PWNED-line\")\n# `touch PWNED-tick` end";
  const auto profile = dir / (evil + ".csv");
  std::string csv = "x_mm,z_um\n";
  for (int i = 0; i <= 400; ++i) csv += std::to_string(i * 0.05) + "," + std::to_string(2.0 * std::sin(i * 0.05 * 3.14159265358979 / 2)) + "\n";
  write_text(profile, csv);
  const auto fig = dir / (evil + ".svg");
  const auto r = run_cli("simulate --probe paper-table1 --surface " + quote(profile) +
                         " --motion uniform:velocity=20mm/s --plot " + quote(fig));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(fig));
  EXPECT_TRUE(markers(cwd).empty()) << "a payload in a file name ran as a command";
  for (const auto& m : markers(cwd)) fs::remove(m);
  // No temporary file is left next to the figure.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".scanbound-tmp"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

TEST(CliSecurity, ProbeFileIsWrittenOnlyWhenItsFigureIsDrawn) {
  const auto dir = scanbound::test::temp_dir("cli-security-order");
  // A gnuplot that fails: the probe file asked for beside the figure must not be written.
  ::setenv("SCANBOUND_GNUPLOT", "/bin/false", 1);
  struct Unset {
    ~Unset() { ::unsetenv("SCANBOUND_GNUPLOT"); }
  } unset;
  const auto r = run_cli("probe --probe paper-table1 -o " + quote(dir / "p.toml") + " --plot " + quote(dir / "p.svg"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "p.toml"));
  EXPECT_FALSE(fs::exists(dir / "p.svg"));
  fs::remove_all(dir);
}

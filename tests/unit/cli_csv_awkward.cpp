// The CSV reader's errors on the command line (issue 11 target 5, session 9): a malformed profile
// given to `plan --surface` (and to `simulate`) is refused with exit 2, the message naming the flag,
// the file, the bad cell, its line (every line end counted: LF, CRLF, lone CR) and its column, and no
// output file is written. The awkward but valid file of tests/reference/csv_awkward is planned (exit
// 0 or 3: read, whatever the plan's status).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::quote;
using scanbound::test::run_cli;

namespace {

struct BadCsv {
  std::string text;
  std::vector<std::string> says;
};

TEST(CliCsvAwkward, MalformedCellsNameTheLineAndColumnExit2AndWriteNothing) {
  const auto dir = scanbound::test::temp_dir("cli-csv-awkward");
  const auto out = dir / "out.csv";
  const std::vector<BadCsv> cases = {
      {"x_mm,z_um\r\n0,1\r\n0.001,1.5e\r\n", {"'1.5e'", "line 3, column 'z': cell is not a number"}},
      {"x_mm,z_um\n0,1\r0.001, 2 3\n", {"'2 3'", "line 3, column 'z'"}},
      {"x_mm,z_um\n# c\n\n0,1\n++1,2\n", {"'++1'", "line 5, column 'x'"}},
      {"x_mm,z_um\n0,1\n0.001,nan\n", {"'nan'", "line 3, column 'z': cell is not finite"}},
      {"x_mm,z_um\n0,1\n0.001,1,7\n", {"line 3 has 3 cells; the header has 2 columns"}},
  };
  int k = 0;
  for (const auto& c : cases) {
    const auto file = dir / ("bad" + std::to_string(k++) + ".csv");
    scanbound::test::write_text(file, c.text);
    for (const std::string cmd : {"plan", "simulate"}) {
      const auto r = run_cli(cmd + " --surface " + quote(file) + " -o " + quote(out));
      EXPECT_EQ(r.exit_code, 2) << cmd << " " << c.text << "\n" << r.err;
      EXPECT_NE(r.err.find("--surface"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(file.filename().string()), std::string::npos) << r.err;
      for (const auto& s : c.says) EXPECT_NE(r.err.find(s), std::string::npos) << "'" << s << "' missing in\n" << r.err;
      EXPECT_FALSE(fs::exists(out)) << cmd << ": an output was written";
    }
  }
}

TEST(CliCsvAwkward, TheAwkwardValidFileIsRead) {
  const auto r = run_cli("simulate --surface " + quote(scanbound::test::source_path("tests/reference/csv_awkward/awkward.csv")) +
                         " --length 0.3mm --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace

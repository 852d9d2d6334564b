// The CSV reader (src/io.cpp parse_csv, read_csv_header) on a file in awkward but valid shapes, against
// Python's own float() of the same cells: tests/reference/csv_awkward/make_awkward_csv.py writes the
// file (exponents e/E of both signs, leading '+' and '-', blanks and tabs around cells, CRLF, LF and
// lone-CR line ends, comments and blank lines between rows, a byte-order mark, no final line end) and
// the values Python reads (repr, exact), which are read here by strtod, not by the reader under test.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "support.hpp"

namespace scanbound {
namespace {

std::vector<std::pair<double, double>> python_values() {
  std::ifstream f(test::source_path("tests/reference/csv_awkward/expected.txt"));
  std::vector<std::pair<double, double>> rows;
  std::string a, b;
  while (f >> a >> b) rows.emplace_back(std::strtod(a.c_str(), nullptr), std::strtod(b.c_str(), nullptr));
  return rows;
}

TEST(CsvAwkward, EveryCellReadsAsPythonReadsItToTheBit) {
  const auto expected = python_values();
  ASSERT_EQ(expected.size(), 400u);
  const CsvTable t = read_csv(test::source_path("tests/reference/csv_awkward/awkward.csv"));
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[0].header, "x_mm");
  EXPECT_EQ(t.columns[1].unit, "um");
  EXPECT_EQ(t.comment_value("origin"), "make_awkward_csv.py");
  ASSERT_EQ(t.columns[0].values.size(), expected.size());
  ASSERT_EQ(t.columns[1].values.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    // Bit for bit: -0.0 (a cell "-0.00000") and the last ulp of 17-digit cells included.
    EXPECT_EQ(std::bit_cast<std::uint64_t>(t.columns[0].values[i]), std::bit_cast<std::uint64_t>(expected[i].first))
        << "row " << i << ": " << t.columns[0].values[i] << " vs " << expected[i].first;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(t.columns[1].values[i]), std::bit_cast<std::uint64_t>(expected[i].second))
        << "row " << i << ": " << t.columns[1].values[i] << " vs " << expected[i].second;
  }
}

// read_csv_header reads up to the header only: the same columns and leading comments as read_csv,
// no values; a header beyond its first 64 kB chunk (a long comment block) is found; the rows after
// it are not parsed (a malformed row there is not an error for it, while read_csv names it).
TEST(CsvAwkward, TheHeaderAloneIsReadWithoutTheRows) {
  const std::string path = test::source_path("tests/reference/csv_awkward/awkward.csv");
  const CsvTable h = read_csv_header(path), t = read_csv(path);
  ASSERT_EQ(h.columns.size(), t.columns.size());
  for (std::size_t i = 0; i < h.columns.size(); ++i) {
    EXPECT_EQ(h.columns[i].header, t.columns[i].header);
    EXPECT_TRUE(h.columns[i].values.empty());
  }
  EXPECT_TRUE(h.comments.empty());  // awkward.csv's comment follows its header: not read
  const auto dir = test::temp_dir("csv-header");
  const auto file = dir / "long.csv";
  {
    std::ofstream f(file, std::ios::binary);
    for (int i = 0; i < 3000; ++i) f << "# a comment line of forty characters....\r\n";
    f << "theta_rad,r_mm\r\n0,1\r\n1,not a number\r\n";
  }
  const CsvTable lh = read_csv_header(file.string());
  EXPECT_TRUE(lh.has("theta"));
  EXPECT_TRUE(lh.has("r_mm"));
  EXPECT_EQ(lh.comments.size(), 3000u);
  try {
    (void)read_csv(file.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3003, column 'r'"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)read_csv_header((dir / "missing.csv").string()), InputError);
}

}  // namespace
}  // namespace scanbound

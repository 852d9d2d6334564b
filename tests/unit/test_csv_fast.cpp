// The CSV reader's fast paths (src/io.cpp, session 10): a plain data row parsed in place
// (fast_csv_row) and a plain decimal converted without std::from_chars (plain_decimal, Clinger's
// fast path), and read_csv parsing the file mapped in place. The reference for every value is glibc's
// strtod of the same cell text (correctly rounded; not the code under test), compared bit for bit;
// the rows that leave the fast path (exponents, blanks, comments, "5.", ".5", 16 and more digits) and
// the errors (with their line numbers) must read as the general path reads them.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"

namespace scanbound {
namespace {

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// Deterministic cells: plain decimals of 1 to 18 significant digits with 0 to 24 digits after the
// point (leading zeros, trailing zeros, both signs, -0), and awkward ones between them.
std::vector<std::string> cells() {
  std::vector<std::string> out;
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&] {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return state;
  };
  for (int k = 0; k < 6000; ++k) {
    const int ndig = 1 + static_cast<int>(next() % 18), point = static_cast<int>(next() % 25);
    std::string d;
    for (int i = 0; i < ndig; ++i) d += static_cast<char>('0' + next() % 10);
    std::string cell = next() % 3 == 0 ? "-" : "";
    if (point == 0) {
      cell += d;
    } else if (point >= ndig) {
      cell += "0." + std::string(static_cast<std::size_t>(point - ndig), '0') + d;
    } else {
      cell += d.substr(0, static_cast<std::size_t>(ndig - point)) + "." + d.substr(static_cast<std::size_t>(ndig - point));
    }
    out.push_back(cell);
  }
  for (const char* c : {"0", "-0", "-0.000000", "0.001000", "1e-3", "+2.5", "+-2.5", "5.", ".5", "-.25", "1E+2", "123456789012345",
                        "1234567890123456", "9007199254740993", "0.1000000000000000055511151231257827", "1e22", "1e-22",
                        "1.7976931348623157e308", "0.0000000000000000000001", "0.00000000000000000000001"})
    out.emplace_back(c);
  return out;
}

// Two columns, the cells in turn, rows in the shapes a file may have: mostly plain, some with blanks
// or tabs, CRLF and lone CR, a comment and a blank line between rows.
std::string table_text(const std::vector<std::string>& c, std::vector<double>& x, std::vector<double>& z) {
  std::string text = "x_mm,z_um\n";
  for (std::size_t i = 0; i + 1 < c.size(); i += 2) {
    const std::size_t shape = (i / 2) % 17;
    if (shape == 3) text += " " + c[i] + " ,\t" + c[i + 1] + "\t\r\n";
    else if (shape == 7) text += c[i] + "," + c[i + 1] + "\r";
    else if (shape == 11) text += "# a comment\n\n" + c[i] + "," + c[i + 1] + "\n";
    else text += c[i] + "," + c[i + 1] + "\n";
    x.push_back(std::strtod(c[i].c_str() + (c[i][0] == '+' ? 1 : 0), nullptr));
    z.push_back(std::strtod(c[i + 1].c_str() + (c[i + 1][0] == '+' ? 1 : 0), nullptr));
  }
  return text;
}

TEST(CsvFast, EveryCellReadsAsStrtodReadsItToTheBit) {
  std::vector<double> x, z;
  const std::string text = table_text(cells(), x, z);
  const CsvTable t = parse_csv(text, "t.csv");
  ASSERT_EQ(t.columns.size(), 2u);
  ASSERT_EQ(t.columns[0].values.size(), x.size());
  ASSERT_EQ(t.columns[1].values.size(), z.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(bits(t.columns[0].values[i]), bits(x[i])) << "row " << i + 1;
    ASSERT_EQ(bits(t.columns[1].values[i]), bits(z[i])) << "row " << i + 1;
  }
  EXPECT_EQ(t.comments.size(), static_cast<std::size_t>(std::count(text.begin(), text.end(), '#')));
}

// read_csv maps the file and parses it in place: the same table as parse_csv of the same text.
TEST(CsvFast, TheMappedFileReadsAsItsText) {
  std::vector<double> x, z;
  const std::string text = table_text(cells(), x, z);
  const std::string path = ::testing::TempDir() + "scanbound_csv_fast.csv";
  std::ofstream(path, std::ios::binary) << text;
  const CsvTable a = read_csv(path), b = parse_csv(text, path);
  std::remove(path.c_str());
  ASSERT_EQ(a.columns.size(), b.columns.size());
  for (std::size_t c = 0; c < a.columns.size(); ++c) {
    ASSERT_EQ(a.columns[c].values.size(), b.columns[c].values.size());
    for (std::size_t i = 0; i < a.columns[c].values.size(); ++i)
      ASSERT_EQ(bits(a.columns[c].values[i]), bits(b.columns[c].values[i]));
  }
  EXPECT_EQ(a.comments, b.comments);
}

// A row that leaves the fast path is read, and refused, by the general path with its line number.
TEST(CsvFast, BadRowsAfterPlainOnesNameTheirLine) {
  struct Case {
    const char* row;
    const char* value;
    const char* says;
  };
  for (const Case& c : {Case{"1,2,3", "1,2,3", "line 4 has 3 cells"}, Case{"1", "1", "line 4 has 1 cells"},
                        Case{"1,1e999", "1e999", "line 4, column 'z': cell is not a number"},
                        Case{"1,nan", "nan", "line 4, column 'z': cell is not finite"},
                        Case{"1,inf", "inf", "line 4, column 'z': cell is not finite"},
                        Case{"1.2.3,4", "1.2.3", "line 4, column 'x': cell is not a number"},
                        Case{"1,,", "1,,", "line 4 has 3 cells"}, Case{"1,2x", "2x", "line 4, column 'z': cell is not a number"},
                        Case{"1, 2 3", "2 3", "line 4, column 'z': cell is not a number"},
                        Case{"0.5,-", "-", "line 4, column 'z': cell is not a number"}}) {
    const std::string text = std::string("x_mm,z_um\n0.1,0.2\n0.3,0.4\n") + c.row + "\n0.7,0.8\n";
    try {
      (void)parse_csv(text, "t.csv");
      ADD_FAILURE() << c.row << ": no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.value(), c.value) << c.row;
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << c.row << ": " << e.what();
    }
  }
  // A vertical tab is white space for the general path's trim, not for the fast path: the same value.
  const CsvTable t = parse_csv("x_mm,z_um\n1,2\n\v3,4\v\n", "t.csv");
  ASSERT_EQ(t.columns[0].values.size(), 2u);
  EXPECT_EQ(t.columns[0].values[1], 3.0);
  EXPECT_EQ(t.columns[1].values[1], 4.0);
}

}  // namespace
}  // namespace scanbound

// The one-pass CSV reader (src/io.cpp parse_csv, issue 11 target 5) on the text shapes a file may
// have: LF, CRLF and lone-CR line ends mixed, a byte-order mark, blanks around cells, a leading '+',
// comments, blank lines, and the line numbers its messages give. The expected values are written out
// by hand from the text.
#include <gtest/gtest.h>

#include <string>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"

namespace scanbound {
namespace {

TEST(CsvReading, LineEndsBomBlanksAndComments) {
  const std::string text = "\xEF\xBB\xBF x_mm , z_um \r\n# probe = a\r0.5,+1e-3\n\n  \t\r\n1.25 ,\t-2\r3,4";
  const CsvTable t = parse_csv(text, "t.csv");
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[0].name, "x");
  EXPECT_EQ(t.columns[0].unit, "mm");
  EXPECT_EQ(t.columns[1].header, "z_um");
  ASSERT_EQ(t.comments.size(), 1u);
  EXPECT_EQ(t.comment_value("probe"), "a");
  ASSERT_EQ(t.columns[0].values.size(), 3u);
  EXPECT_EQ(t.columns[0].values[0], 0.5);
  EXPECT_EQ(t.columns[1].values[0], 1e-3);
  EXPECT_EQ(t.columns[0].values[1], 1.25);
  EXPECT_EQ(t.columns[1].values[1], -2.0);
  EXPECT_EQ(t.columns[0].values[2], 3.0);
  EXPECT_EQ(t.columns[1].values[2], 4.0);
}

// Line numbers count every line end (LF, CRLF, lone CR) and blank lines.
TEST(CsvReading, MessagesNameTheLineAndTheCell) {
  try {
    (void)parse_csv("x_mm,z_um\r\n1,2\r\n\r3,4x\n", "t.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.value(), "4x");
    EXPECT_NE(std::string(e.what()).find("line 4, column 'z'"), std::string::npos) << e.what();
  }
  try {
    (void)parse_csv("x_mm,z_um\n1,2\n1,2,3\n", "t.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3 has 3 cells; the header has 2 columns"), std::string::npos) << e.what();
  }
  try {
    (void)parse_csv("x_mm,z_um\n1,\n", "t.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2, column 'z': cell is not a number"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace scanbound

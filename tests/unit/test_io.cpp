// Files: CSV with units in the header, SI conversion, atomic writes (no partial file on failure).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "support.hpp"

using namespace scanbound;
namespace fs = std::filesystem;

namespace {
using scanbound::test::expect_input_error;
}  // namespace

TEST(Io, HeaderUnits) {
  EXPECT_EQ(header_unit_to_unit("mm"), "mm");
  EXPECT_EQ(header_unit_to_unit("um"), "um");
  EXPECT_EQ(header_unit_to_unit("mm_s"), "mm/s");
  EXPECT_EQ(header_unit_to_unit("mm_s2"), "mm/s^2");
  EXPECT_EQ(header_unit_to_unit("m_s3"), "m/s^3");
  EXPECT_EQ(header_unit_to_unit("mm_min"), "mm/min");
  const CsvTable t = parse_csv("t_s,x_mm,v_mm_s,a_m_s2,z_um\n1,2,3,4,5\n", "mem");
  ASSERT_EQ(t.columns.size(), 5u);
  EXPECT_EQ(t.columns[0].name, "t");
  EXPECT_EQ(t.columns[2].name, "v");
  EXPECT_EQ(t.columns[2].unit, "mm/s");
  EXPECT_EQ(t.columns[3].unit, "m/s^2");
  EXPECT_EQ(t.rows(), 1u);
  EXPECT_DOUBLE_EQ(to_si(t.column("t", "mem"), Quantity::time, "mem")[0], 1.0);
  EXPECT_DOUBLE_EQ(to_si(t.column("x", "mem"), Quantity::length, "mem")[0], 2e-3);
  EXPECT_DOUBLE_EQ(to_si(t.column("v", "mem"), Quantity::velocity, "mem")[0], 3e-3);
  EXPECT_DOUBLE_EQ(to_si(t.column("a", "mem"), Quantity::acceleration, "mem")[0], 4.0);
  EXPECT_DOUBLE_EQ(to_si(t.column("z", "mem"), Quantity::length, "mem")[0], 5e-6);
  EXPECT_TRUE(t.has("z"));
  EXPECT_FALSE(t.has("y"));
  expect_input_error([&] { t.column("y", "mem"); }, {"mem", "'y'", "t_s, x_mm, v_mm_s, a_m_s2, z_um"});
  expect_input_error([&] { (void)to_si(t.column("x", "mem"), Quantity::time, "mem"); }, {"mem", "'x'", "unit"});
}

TEST(Io, CsvErrorsNameTheFileAndLine) {
  expect_input_error([] { (void)parse_csv("", "f.csv"); }, {"f.csv", "empty"});
  expect_input_error([] { (void)parse_csv("1,2\n3,4\n", "f.csv"); }, {"f.csv", "no header"});
  expect_input_error([] { (void)parse_csv("x,z\n1,2\n", "f.csv"); }, {"f.csv", "without a unit"});
  expect_input_error([] { (void)parse_csv("x_mm,z_um\n1,2\n3,four\n", "f.csv"); }, {"f.csv", "four", "line 3", "'z'"});
  expect_input_error([] { (void)parse_csv("x_mm,z_um\n1,2\n3,\n", "f.csv"); }, {"f.csv", "line 3"});
  expect_input_error([] { (void)parse_csv("x_mm,z_um\n1,2\n3,inf\n", "f.csv"); }, {"f.csv", "line 3", "finite"});
  expect_input_error([] { (void)parse_csv("x_mm,z_um\n1,2,3\n", "f.csv"); }, {"f.csv", "line 2", "3 cells"});
  expect_input_error([] { (void)parse_csv("x_mm,z_um\n1 2,3\n", "f.csv"); }, {"f.csv"});
  expect_input_error([] { (void)parse_csv("x_mm;z_um\n1;2\n", "f.csv"); }, {"f.csv", "x_mm;z_um", "semicolons", "commas"});
  expect_input_error([] { (void)parse_csv("x_mm\tz_um\n1\t2\n", "f.csv"); }, {"f.csv", "tabs", "commas"});
  // what is accepted: CRLF line ends, a byte-order mark, comment and blank lines, spaces around cells
  const CsvTable ok = parse_csv("\xEF\xBB\xBF# scan 3\r\nx_mm, z_um\r\n0, 1\r\n\r\n2, +3\r\n", "f.csv");
  ASSERT_EQ(ok.columns.size(), 2u);
  EXPECT_EQ(ok.columns[0].name, "x");
  EXPECT_EQ(ok.columns[1].unit, "um");
  EXPECT_EQ(ok.columns[1].values, (std::vector<double>{1, 3}));
  expect_input_error([] { (void)read_csv("/nonexistent-dir/x.csv"); }, {"/nonexistent-dir/x.csv", "does not exist"});
  const auto dir = test::temp_dir("io-bin");
  const auto bin = (dir / "bin.csv").string();
  test::write_text(bin, std::string("x_mm,z_um\n1,\0\n", 14));
  expect_input_error([&] { (void)read_csv(bin); }, {bin});
  fs::remove_all(dir);
}

TEST(Io, StrictlyIncreasing) {
  EXPECT_NO_THROW(require_strictly_increasing({0, 1, 2}, "x"));
  EXPECT_NO_THROW(require_strictly_increasing({}, "x"));
  expect_input_error([] { require_strictly_increasing({0, 1, 1}, "profile x"); }, {"profile x", "row 3"});
  expect_input_error([] { require_strictly_increasing({0, 2, 1, 3}, "profile x"); }, {"profile x", "row 3"});
  expect_input_error([] { require_strictly_increasing({0, NAN}, "profile x"); }, {"row 2"});
}

TEST(Io, FormattedCsvReadsBackExactly) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> a(100), b(100);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = U(rng) * std::pow(10.0, static_cast<int>(i % 20) - 10);
    b[i] = static_cast<double>(i) * 1e-4;
  }
  const std::string text = format_csv({"x_m", "e_m"}, {&b, &a});
  EXPECT_EQ(text.substr(0, 8), "x_m,e_m\n");
  const CsvTable t = parse_csv(text, "mem");
  ASSERT_EQ(t.rows(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(t.column("e", "mem").values[i], a[i]);  // shortest round-trip representation
    EXPECT_EQ(t.column("x", "mem").values[i], b[i]);
  }
}

TEST(Io, AtomicWrite) {
  const auto dir = test::temp_dir("io-atomic");
  const auto p = (dir / "out.csv").string();
  write_file_atomic(p, "hello\n");
  {
    std::ifstream f(p);
    std::string s;
    std::getline(f, s);
    EXPECT_EQ(s, "hello");
  }
  // overwrite replaces the whole content
  write_file_atomic(p, "x");
  EXPECT_EQ(fs::file_size(p), 1u);
  // a missing folder: InputError naming the path, and nothing is created
  const auto bad = (dir / "no-such-folder" / "out.csv").string();
  expect_input_error([&] { write_file_atomic(bad, "data"); }, {bad, "does not exist"});
  EXPECT_FALSE(fs::exists(dir / "no-such-folder"));
  // no temporary file is left behind
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++n;
  }
  EXPECT_EQ(n, 1u);
  fs::remove_all(dir);
}

// ---- header names with underscores, whole-name column selection, comments (issue 9, item 6) ----

TEST(Io, HeaderUnitIsTheLongestKnownTailSoNamesMayHoldUnderscores) {
  const CsvTable t = parse_csv(
      "t_s,x_m,v_m_s,a_m_s2,z_true_m,z_indicated_m,e_m,e_local_m,psd_m2_Hz,index_1,excitation_frequency_hz,w [mm]\n"
      "1,2,3,4,5,6,7,8,9,10,11,12\n",
      "series");
  const std::vector<std::pair<std::string, std::string>> want = {
      {"t", "s"},        {"x", "m"},           {"v", "m/s"}, {"a", "m/s^2"},   {"z_true", "m"},
      {"z_indicated", "m"}, {"e", "m"},        {"e_local", "m"}, {"psd", "m2/Hz"}, {"index", "1"},
      {"excitation_frequency", "hz"}, {"w", "mm"}};
  ASSERT_EQ(t.columns.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(t.columns[i].name, want[i].first) << t.columns[i].header;
    EXPECT_EQ(t.columns[i].unit, want[i].second) << t.columns[i].header;
    EXPECT_EQ(t.columns[i].values.at(0), static_cast<double>(i + 1));
  }
  EXPECT_EQ(t.columns[7].header, "e_local_m");
  // An unknown unit stays the tail after the first underscore, so converting names it.
  const CsvTable u = parse_csv("x_furlong,z_um\n1,2\n", "u");
  EXPECT_EQ(u.columns[0].name, "x");
  EXPECT_EQ(u.columns[0].unit, "furlong");
  expect_input_error([&] { (void)to_si(u.columns[0], Quantity::length, "u"); }, {"furlong", "unknown length unit"});
}

TEST(Io, ColumnsAreSelectedByWholeNameWithOrWithoutTheUnit) {
  const CsvTable t = parse_csv("t_s,e_local_m,z_indicated_m\n0,1,2\n1,3,4\n", "sim.csv");
  EXPECT_EQ(t.column("z_indicated", "sim.csv").values.at(1), 4);
  EXPECT_EQ(t.column("z_indicated_m", "sim.csv").values.at(1), 4);
  EXPECT_EQ(t.column("e_local", "sim.csv").values.at(0), 1);
  EXPECT_EQ(t.column("e_local_m", "sim.csv").values.at(0), 1);
  // "e" is no column here: e_local is one name, not a second "e"; nor is a prefix a name.
  EXPECT_FALSE(t.has("e"));
  EXPECT_FALSE(t.has("z"));
  EXPECT_FALSE(t.has("z_ind"));
  expect_input_error([&] { t.column("e", "sim.csv"); }, {"sim.csv", "no column 'e'", "t_s, e_local_m, z_indicated_m"});
  // A name given twice is an error, not a silent choice of one of them.
  expect_input_error([&] { (void)parse_csv("x_mm,z_um,z_nm\n1,2,3\n", "twice.csv"); },
                     {"twice.csv", "names the column 'z' twice", "z_um", "z_nm"});
}

TEST(Io, CommentLinesAreKeptAndWrittenBack) {
  const std::vector<double> x = {0, 1e-3}, v = {0.5, 0.25};
  const std::string text = format_csv({"x_m", "v_m_s"}, {&x, &v}, {"scanbound plan", "probe = paper-table1", "length_m = 0.001"});
  EXPECT_TRUE(text.starts_with("# scanbound plan\n# probe = paper-table1\n# length_m = 0.001\nx_m,v_m_s\n")) << text;
  const CsvTable t = parse_csv(text, "plan.csv");
  EXPECT_EQ(t.comments, (std::vector<std::string>{"scanbound plan", "probe = paper-table1", "length_m = 0.001"}));
  EXPECT_EQ(t.comment_value("probe"), "paper-table1");
  EXPECT_EQ(t.comment_value("length_m"), "0.001");
  EXPECT_EQ(t.comment_value("surface"), "");
  EXPECT_EQ(t.column("v", "plan.csv").values, v);
}

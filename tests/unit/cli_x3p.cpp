// X3P through the program (docs/x3p.md): convert between CSV and X3P, --surface FILE.x3p with --row/
// --column, the gaps (--fill-gaps, --max-gap), recordings as X3P, and bad files (exit 2, nothing written).
// X3P inputs are built here with libzip (tests/x3p_support.hpp); outputs are checked with libzip,
// pugixml and nettle's MD5 against the format.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <pugixml.hpp>
#include <string>
#include <vector>

#include "support.hpp"
#include "x3p_support.hpp"

using scanbound::test::run_cli;
namespace fs = std::filesystem;

namespace {

std::string datums(const std::vector<double>& z) {
  std::string s = "<DataList>";
  char buf[40];
  for (double v : z) {
    if (std::isnan(v)) {
      s += "<Datum/>";
      continue;
    }
    std::snprintf(buf, sizeof buf, "%.17g", v);
    s += std::string("<Datum>") + buf + "</Datum>";
  }
  return s + "</DataList>";
}

// A SUR of nx x ny points (x increment 1 um, y 2 um) holding z(i, j); written to dir/name.
fs::path write_surface(const fs::path& dir, const std::string& name, std::size_t nx, std::size_t ny,
                       const std::function<double(std::size_t, std::size_t)>& z) {
  std::vector<double> v;
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) v.push_back(z(i, j));
  const fs::path p = dir / name;
  scanbound::test::write_bytes(p, scanbound::test::x3p_archive(scanbound::test::x3p_main_xml("SUR", nx, ny, "D", datums(v))));
  return p;
}

double sine_z(std::size_t i, std::size_t j) {
  return 1e-6 * std::sin(2 * std::numbers::pi * static_cast<double>(i) / 100.0) + 1e-7 * static_cast<double>(j);
}

std::vector<std::vector<double>> csv_columns(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);  // header
  std::vector<std::vector<double>> cols(2);
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    char* end = nullptr;
    cols[0].push_back(std::strtod(line.c_str(), &end));
    cols[1].push_back(std::strtod(end + 1, nullptr));
  }
  return cols;
}

}  // namespace

TEST(CliX3P, ConvertCsvToX3PAndBackIsBitExact) {
  const auto dir = scanbound::test::temp_dir("cli-x3p-convert");
  std::string text = "x_m,z_m\n";
  std::vector<double> z;
  char buf[80];
  for (int i = 0; i < 200; ++i) {
    z.push_back(3.3e-6 * std::sin(0.1 * i) + 1e-9 / 3);
    std::snprintf(buf, sizeof buf, "%.17g,%.17g\n", 0.5e-6 * i, z.back());
    text += buf;
  }
  scanbound::test::write_text(dir / "p.csv", text);
  auto r = run_cli("convert " + (dir / "p.csv").string() + " " + (dir / "p.x3p").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The written archive, against the format.
  const std::string main_xml = *scanbound::test::zip_entry(dir / "p.x3p", "main.xml");
  const std::string data = *scanbound::test::zip_entry(dir / "p.x3p", "bindata/data.bin");
  EXPECT_EQ(*scanbound::test::zip_entry(dir / "p.x3p", "md5checksum.hex"), scanbound::test::nettle_md5(main_xml) + " *main.xml\n");
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(main_xml.c_str()));
  const pugi::xml_node root = doc.child("p:ISO5436_2");
  EXPECT_STREQ(root.child("Record1").child_value("FeatureType"), "PRF");
  EXPECT_STREQ(root.child("Record2").child("ProbingSystem").child_value("Type"), "Contacting");  // a user's CSV
  EXPECT_STREQ(root.child("Record3").child("MatrixDimension").child_value("SizeX"), "200");
  EXPECT_EQ(std::string(root.child("Record3").child("DataLink").child_value("MD5ChecksumPointData")),
            scanbound::test::nettle_md5(data));
  ASSERT_EQ(data.size(), 200u * 8);
  for (std::size_t i = 0; i < 200; ++i) {
    double v;
    std::memcpy(&v, data.data() + 8 * i, 8);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(v), std::bit_cast<std::uint64_t>(z[i])) << i;
  }
  // And back: the same numbers.
  r = run_cli("convert " + (dir / "p.x3p").string() + " " + (dir / "back.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto cols = csv_columns(dir / "back.csv");
  ASSERT_EQ(cols[1].size(), 200u);
  for (std::size_t i = 0; i < 200; ++i) {
    EXPECT_EQ(cols[1][i], z[i]) << i;
    EXPECT_EQ(cols[0][i], 0.5e-6 * static_cast<double>(i)) << i;  // on the grid: read back exactly
  }
  fs::remove_all(dir);
}

TEST(CliX3P, SimulatedSeriesIsWrittenAsSoftware) {
  const auto dir = scanbound::test::temp_dir("cli-x3p-software");
  auto r = run_cli("simulate --surface paper-sine -o " + (dir / "s.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // simulate's x is not uniform in general (time steps); uniform motion gives a uniform grid.
  r = run_cli("convert " + (dir / "s.csv").string() + " " + (dir / "s.x3p").string());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  pugi::xml_document doc;
  const std::string main_xml = *scanbound::test::zip_entry(dir / "s.x3p", "main.xml");
  ASSERT_TRUE(doc.load_string(main_xml.c_str()));
  EXPECT_STREQ(doc.child("p:ISO5436_2").child("Record2").child("ProbingSystem").child_value("Type"), "Software");
  EXPECT_NE(std::string(doc.child("p:ISO5436_2").child("Record2").child("Instrument").child_value("Version")).find("scanbound "),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(CliX3P, SurfaceRowAndColumnAreTheProfilesOfTheMatrix) {
  const auto dir = scanbound::test::temp_dir("cli-x3p-row");
  const auto x3p = write_surface(dir, "s.x3p", 300, 3, sine_z);
  auto r = run_cli("convert " + x3p.string() + " " + (dir / "row2.csv").string() + " --row 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto cols = csv_columns(dir / "row2.csv");
  ASSERT_EQ(cols[0].size(), 300u);
  for (std::size_t i = 0; i < 300; i += 37) {
    EXPECT_EQ(cols[1][i], sine_z(i, 2)) << i;
    EXPECT_DOUBLE_EQ(cols[0][i], 1e-6 * static_cast<double>(i));  // CX Increment 1e-6, Offset 0
  }
  r = run_cli("convert " + x3p.string() + " " + (dir / "col7.csv").string() + " --column 7");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cols = csv_columns(dir / "col7.csv");
  ASSERT_EQ(cols[0].size(), 3u);
  EXPECT_EQ(cols[1][2], sine_z(7, 2));
  EXPECT_DOUBLE_EQ(cols[0][2], 4e-6);  // CY Increment 2e-6
  // simulate takes the row as its surface: the same result as the row's CSV.
  const auto a = scanbound::test::run_json("simulate --json --surface " + x3p.string() + " --row 2 --motion uniform:velocity=1mm/s");
  const auto b = scanbound::test::run_json("simulate --json --surface " + (dir / "row2.csv").string() + " --motion uniform:velocity=1mm/s");
  EXPECT_EQ(a["max_abs_deviation_m"], b["max_abs_deviation_m"]);
  EXPECT_NE(a["surface"].get<std::string>().find("row 2 of 3"), std::string::npos) << a["surface"];
  fs::remove_all(dir);
}

TEST(CliX3P, SurfaceWithoutOrOutsideARowIsExit2NamingTheFlag) {
  const auto dir = scanbound::test::temp_dir("cli-x3p-norow");
  const auto x3p = write_surface(dir, "s.x3p", 50, 3, sine_z);
  const std::string s = " --motion uniform:velocity=1mm/s --surface " + x3p.string();
  auto r = run_cli("simulate" + s);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--row"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("50 x 3 points"), std::string::npos) << r.err;
  r = run_cli("simulate" + s + " --row 3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--row '3'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rows 0..2 (0-based)"), std::string::npos) << r.err;
  r = run_cli("simulate" + s + " --row -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--row"), std::string::npos) << r.err;
  r = run_cli("simulate" + s + " --row 1 --column 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--row"), std::string::npos) << r.err;
  r = run_cli("simulate --surface paper-sine --row 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--row '1'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("X3P"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(CliX3P, GapsTrimmedSaidRefusedOrBridged) {
  const auto dir = scanbound::test::temp_dir("cli-x3p-gaps");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Row 0: 2 missing points at the start, 1 at the end; row 1: 3 missing inside, from index 40.
  const auto x3p = write_surface(dir, "g.x3p", 200, 2, [&](std::size_t i, std::size_t j) {
    if (j == 0 && (i < 2 || i == 199)) return nan;
    if (j == 1 && i >= 40 && i < 43) return nan;
    return sine_z(i, j);
  });
  const std::string sim = "simulate --motion uniform:velocity=1mm/s --surface " + x3p.string();
  auto r = run_cli(sim + " --row 0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2 missing points trimmed at the start, 1 at the end"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("2 missing points trimmed at the start, 1 at the end"), std::string::npos) << r.out;
  r = run_cli(sim + " --row 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("3 missing points from index 40"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a gap of 0.004 mm"), std::string::npos) << r.err;  // x = 39 um to 43 um
  EXPECT_NE(r.err.find("--fill-gaps"), std::string::npos) << r.err;
  r = run_cli(sim + " --row 1 --fill-gaps linear");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 interior gap (3 points"), std::string::npos) << r.err;
  r = run_cli(sim + " --row 1 --fill-gaps linear --max-gap 3um");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--max-gap"), std::string::npos) << r.err;
  r = run_cli(sim + " --row 1 --fill-gaps linear --max-gap 5um");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_cli(sim + " --row 1 --fill-gaps cubic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--fill-gaps 'cubic'"), std::string::npos) << r.err;
  r = run_cli(sim + " --row 1 --max-gap 5um");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--max-gap"), std::string::npos) << r.err;
  // The bridged row as CSV: the line between x = 39 um and 43 um.
  r = run_cli("convert " + x3p.string() + " " + (dir / "b.csv").string() + " --row 1 --fill-gaps linear");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto cols = csv_columns(dir / "b.csv");
  const double za = sine_z(39, 1), zb = sine_z(43, 1);
  EXPECT_NEAR(cols[1][41], za + (zb - za) * 2.0 / 4.0, 1e-20);
  fs::remove_all(dir);
}

TEST(CliX3P, BadFilesAreExit2AndWriteNothing) {
  const auto dir = scanbound::test::temp_dir("cli-x3p-bad");
  const std::string xml = scanbound::test::x3p_main_xml("PRF", 3, 1, "D", datums({1e-6, 2e-6, 3e-6}));
  scanbound::test::write_bytes(dir / "md5.x3p", scanbound::test::make_zip({{"main.xml", xml}, {"md5checksum.hex", std::string(32, '0')}}));
  scanbound::test::write_bytes(dir / "trunc.x3p", scanbound::test::x3p_archive(xml).substr(0, 100));
  std::string pcl = scanbound::test::x3p_main_xml("PCL", 2, 1, "D", "<DataList><Datum>0;0;1</Datum><Datum>1;0;2</Datum></DataList>");
  for (const std::string axis : {"<CX><AxisType>I", "<CY><AxisType>I"}) pcl.replace(pcl.find(axis), axis.size(), axis.substr(0, 14) + "A");
  scanbound::test::write_bytes(dir / "pcl.x3p", scanbound::test::x3p_archive(pcl));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"md5.x3p", "fails its MD5 check"}, {"trunc.x3p", "not a complete zip archive"}, {"pcl.x3p", "not a profile"},
      {"none.x3p", "does not exist"}};
  for (const auto& [file, msg] : cases) {
    const auto out = dir / "out.csv";
    auto r = run_cli("convert " + (dir / file).string() + " " + out.string());
    EXPECT_EQ(r.exit_code, 2) << file;
    EXPECT_NE(r.err.find(msg), std::string::npos) << file << ": " << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << file << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << file;
    r = run_cli("simulate --surface " + (dir / file).string() + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 2) << file;
    EXPECT_NE(r.err.find("--surface"), std::string::npos) << file << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << file;
  }
  // A CSV with non-uniform x cannot be an X3P profile.
  scanbound::test::write_text(dir / "nu.csv", "x_mm,z_um\n0,1\n1,2\n3,1\n");
  auto r = run_cli("convert " + (dir / "nu.csv").string() + " " + (dir / "nu.x3p").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("uniform"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "nu.x3p"));
  r = run_cli("convert " + (dir / "nu.csv").string() + " " + (dir / "nu.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("OUT"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(CliX3P, RecordingAsX3P) {
  // A 50 Hz tone of 2 um sampled at 1 kHz, stored as a profile whose axis is time [s].
  const auto dir = scanbound::test::temp_dir("cli-x3p-rec");
  std::string text = "x_m,z_m\n";
  char buf[80];
  for (int i = 0; i < 1000; ++i) {
    std::snprintf(buf, sizeof buf, "%.17g,%.17g\n", i * 1e-3, 2e-6 * std::sin(2 * std::numbers::pi * 50 * i * 1e-3));
    text += buf;
  }
  scanbound::test::write_text(dir / "r.csv", text);
  auto r = run_cli("convert " + (dir / "r.csv").string() + " " + (dir / "r.x3p").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = scanbound::test::run_json("spectrum --json " + (dir / "r.x3p").string());
  EXPECT_NEAR(j["dominant_frequency_hz"].get<double>(), 50.0, 1e-6);  // an exact bin: 50 periods in 1 s
  EXPECT_NEAR(j["dominant_amplitude_m"].get<double>(), 2e-6, 2e-9);
  r = run_cli("identify " + (dir / "r.x3p").string() + " --time-column t");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--time-column"), std::string::npos) << r.err;
  r = run_cli("spectrum " + (dir / "r.csv").string() + " --row 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--row"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

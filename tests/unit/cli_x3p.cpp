// X3P through the program (docs/x3p.md): convert between CSV and X3P, --surface FILE.x3p with --row/
// --column, the gaps (--fill-gaps, --max-gap), recordings as X3P, and bad files (exit 2, nothing written).
// X3P inputs are built here with libzip (tests/x3p_support.hpp); outputs are checked with libzip,
// pugixml and nettle's MD5 against the format.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <pugixml.hpp>
#include <random>
#include <string>
#include <tuple>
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

// ---- every command that takes a --surface or a recording, through the one helper in cli/common ----

namespace {

// A SUR of two rows in bindata/data.bin (float64): row 0 flat, row 1 z1; CX Increment `dx` and Offset
// `x0` [m] (the profile axis; a recording's time axis), CY Increment 2e-6 m.
fs::path write_two_rows(const fs::path& dir, const std::string& name, const std::vector<double>& z1, double dx, double x0) {
  std::vector<double> v(z1.size(), 0.0);
  v.insert(v.end(), z1.begin(), z1.end());
  const std::string data = scanbound::test::le_bytes(v);
  std::string xml = scanbound::test::x3p_main_xml(
      "SUR", z1.size(), 2, "D",
      "<DataLink><PointDataLink>bindata/data.bin</PointDataLink><MD5ChecksumPointData>" + scanbound::test::nettle_md5(data) +
          "</MD5ChecksumPointData></DataLink>");
  char cx[160];
  std::snprintf(cx, sizeof cx, "<Increment>%.17g</Increment><Offset>%.17g</Offset>", dx, x0);
  const std::string old = "<Increment>1e-6</Increment><Offset>0</Offset>";  // CX's, the first axis
  xml.replace(xml.find(old), old.size(), cx);
  const fs::path p = dir / name;
  scanbound::test::write_bytes(p, scanbound::test::x3p_archive(xml, {{"bindata/data.bin", data}}));
  return p;
}

// The same row as a CSV `header` (e.g. "x_m,z_m"), positions x0 + i dx as the reader computes them.
fs::path write_row_csv(const fs::path& dir, const std::string& name, const std::string& header, const std::vector<double>& z,
                       double dx, double x0) {
  std::string text = header + "\n";
  char buf[96];
  for (std::size_t i = 0; i < z.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g,%.17g\n", x0 + static_cast<double>(i) * dx, z[i]);
    text += buf;
  }
  scanbound::test::write_text(dir / name, text);
  return dir / name;
}

// Every number of a and b (at any depth) equal; strings are skipped (they name the input files).
// Returns how many numbers were compared.
std::size_t expect_same_numbers(const nlohmann::json& a, const nlohmann::json& b, const std::string& where = "") {
  std::size_t n = 0;
  if (a.is_number() && b.is_number()) {
    EXPECT_EQ(a.get<double>(), b.get<double>()) << where;
    return 1;
  }
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it)
      if (b.contains(it.key())) n += expect_same_numbers(it.value(), b.at(it.key()), where + "." + it.key());
    return n;
  }
  if (a.is_array() && b.is_array()) {
    EXPECT_EQ(a.size(), b.size()) << where;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) n += expect_same_numbers(a[i], b[i], where + "[" + std::to_string(i) + "]");
    return n;
  }
  EXPECT_EQ(a.type(), b.type()) << where;
  return 0;
}

// Row 1 of the surface: a 2 um sine of spacing 1 mm over 4 mm (401 points 10 um apart).
std::vector<double> row_sine() {
  std::vector<double> z(401);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = 2e-6 * std::sin(2 * std::numbers::pi * static_cast<double>(i) * 1e-5 / 1e-3);
  return z;
}

struct RowFiles {
  fs::path dir, x3p, csv;
};
RowFiles row_files(const std::string& tag) {
  RowFiles f;
  f.dir = scanbound::test::temp_dir("cli-x3p-" + tag);
  f.x3p = write_two_rows(f.dir, "s.x3p", row_sine(), 1e-5, 0);
  f.csv = write_row_csv(f.dir, "row1.csv", "x_m,z_m", row_sine(), 1e-5, 0);
  return f;
}

// `command` with ARG replaced by "FILE.x3p --row 1" and by the row's CSV: the same numbers; without
// --row: exit 2 naming --row.
void expect_row_as_csv(const RowFiles& f, const std::string& command, std::size_t min_numbers = 1) {
  auto with = [&](const std::string& arg) {
    std::string c = command;
    c.replace(c.find("ARG"), 3, arg);
    return c;
  };
  const auto a = scanbound::test::run_json(with(scanbound::test::quote(f.x3p) + " --row 1"));
  const auto b = scanbound::test::run_json(with(scanbound::test::quote(f.csv)));
  EXPECT_GE(expect_same_numbers(a, b), min_numbers) << command;
  const auto bad = run_cli(with(scanbound::test::quote(f.x3p)));
  EXPECT_EQ(bad.exit_code, 2) << command << ": " << bad.err;
  EXPECT_NE(bad.err.find("--row"), std::string::npos) << command << ": " << bad.err;
}

}  // namespace

TEST(CliX3P, PlanTakesAnX3PRow) {
  const RowFiles f = row_files("plan");
  expect_row_as_csv(f, "plan --surface ARG --tolerance 0.2um --no-baselines --json", 3);
  fs::remove_all(f.dir);
}

TEST(CliX3P, ReportTakesAnX3PRowWithTheSameFlags) {
  const RowFiles f = row_files("report");
  const std::string page = scanbound::test::quote(f.dir / "r.html");
  // One report (gnuplot makes it slow): the row's content is the 2 um sine of spacing 1 mm it was
  // written with (the spectrum's peak read at the profile's resolution: 0.2 % on the wavelength).
  const auto j = scanbound::test::run_json("report --surface " + scanbound::test::quote(f.x3p) + " --row 1 --tolerance 0.2um --json -o " + page);
  ASSERT_FALSE(j["dominant_wavelengths"].empty());
  EXPECT_NEAR(j["dominant_wavelengths"][0]["wavelength_m"].get<double>(), 1e-3, 2e-6);
  EXPECT_NEAR(j["dominant_wavelengths"][0]["amplitude_m"].get<double>(), 2e-6, 2e-8);
  EXPECT_EQ(j["plan_status"], "ok");
  auto norow = run_cli("report --surface " + scanbound::test::quote(f.x3p) + " -o " + scanbound::test::quote(f.dir / "n.html"));
  EXPECT_EQ(norow.exit_code, 2);
  EXPECT_NE(norow.err.find("--row"), std::string::npos) << norow.err;
  EXPECT_FALSE(fs::exists(f.dir / "n.html"));
  // --fill-gaps and --max-gap are taken too (a value other than none/linear names the flag).
  const auto bad = run_cli("report --surface " + scanbound::test::quote(f.x3p) + " --row 1 --fill-gaps cubic -o " + page);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--fill-gaps"), std::string::npos) << bad.err;
  fs::remove_all(f.dir);
}

TEST(CliX3P, ContactTakesAnX3PRow) {
  const RowFiles f = row_files("contact");
  expect_row_as_csv(f, "contact --surface ARG --velocity 20mm/s --probe " +
                           scanbound::test::quote(scanbound::test::source_path("examples/data/probe-contact.toml")) + " --json", 3);
  fs::remove_all(f.dir);
}

TEST(CliX3P, SpectrumTakesAnX3PRowAsSurface) {
  const RowFiles f = row_files("spectrum");
  expect_row_as_csv(f, "spectrum --surface ARG --motion uniform:velocity=10mm/s --json", 2);
  fs::remove_all(f.dir);
}

TEST(CliX3P, CompareTakesX3PScansAndSubtract) {
  // The row against its own CSV: a zero difference, either way round, and as --subtract.
  const RowFiles f = row_files("compare");
  const std::string x3p = scanbound::test::quote(f.x3p), csv = scanbound::test::quote(f.csv);
  // (zero up to the rounding of the common grid's interpolation: 1e-18 m against heights of 2e-6 m)
  auto j = scanbound::test::run_json("compare " + x3p + " " + csv + " --row 1 --no-align --json");
  EXPECT_LT(j["stats"]["max_abs_m"].get<double>(), 1e-18);
  j = scanbound::test::run_json("compare " + csv + " " + x3p + " --row 1 --no-align --json");
  EXPECT_LT(j["stats"]["max_abs_m"].get<double>(), 1e-18);
  j = scanbound::test::run_json("compare " + csv + " sine:amplitude=1um,spacing=3mm --subtract " + x3p + " --row 1 --no-align --json");
  ASSERT_EQ(j.count("stats"), 1u);
  auto bad = run_cli("compare " + x3p + " " + csv + " --no-align");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--row"), std::string::npos) << bad.err;
  bad = run_cli("compare " + csv + " " + csv + " --row 1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--row '1'"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("X3P files only"), std::string::npos) << bad.err;
  fs::remove_all(f.dir);
}

TEST(CliX3P, CompensateTakesAnX3PRowWithVelocity) {
  const RowFiles f = row_files("compensate");
  expect_row_as_csv(f, "compensate ARG --velocity 10mm/s --probe paper-table1 --json", 3);
  const auto bad = run_cli("compensate " + scanbound::test::quote(f.csv) + " --velocity 10mm/s --max-gap 1um");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--max-gap"), std::string::npos) << bad.err;
  fs::remove_all(f.dir);
}

TEST(CliX3P, IdentifyTakesAnX3PRowAsTheRecording) {
  // A free decay (tests/unit/free_decay_synth.hpp's closed form) as row 1 of a surface whose x axis is
  // time: the same identification as its CSV t_s,z_m, and f_n, xi of the synthesis.
  const auto dir = scanbound::test::temp_dir("cli-x3p-identify");
  std::vector<double> z;
  const double dt = 1 / (10 * 144.0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 3e-9);  // 80 dB below the 30 um decay
  for (int i = 0; i < 1000; ++i) {
    const double t = i * dt, wn = 2 * std::numbers::pi * 144, s = 0.0225 * wn, wd = wn * std::sqrt(1 - 0.0225 * 0.0225);
    z.push_back(noise(rng) +
                (t < 0.05 ? 30e-6 : 30e-6 * std::exp(-s * (t - 0.05)) * (std::cos(wd * (t - 0.05)) + s / wd * std::sin(wd * (t - 0.05)))));
  }
  const RowFiles f{dir, write_two_rows(dir, "d.x3p", z, dt, 0), write_row_csv(dir, "d.csv", "t_s,z_m", z, dt, 0)};
  expect_row_as_csv(f, "identify ARG --json", 4);
  const auto j = scanbound::test::run_json("identify " + scanbound::test::quote(f.x3p) + " --row 1 --json");
  EXPECT_NEAR(j["natural_frequency_hz"].get<double>(), 144, 0.144);
  EXPECT_NEAR(j["damping_ratio"].get<double>(), 0.0225, 0.0225 * 0.01);
  fs::remove_all(dir);
}

// roundness takes an X3P profile (PRF: CX the angle, z the radius deviation; tests/unit/cli_roundness_x3p.cpp),
// and refuses a surface (SUR) saying why, and any X3P file without --nominal-radius.
TEST(CliX3P, RoundnessRefusesAnX3PSurfaceSayingWhy) {
  const RowFiles f = row_files("roundness");
  auto r = run_cli("roundness --surface " + scanbound::test::quote(f.x3p) + " --nominal-radius 10mm --no-simulate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--surface"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("FeatureType SUR"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is not a profile"), std::string::npos) << r.err;
  r = run_cli("roundness --surface " + scanbound::test::quote(f.x3p) + " --no-simulate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--nominal-radius"), std::string::npos) << r.err;
  fs::remove_all(f.dir);
}

TEST(CliX3P, ChannelMatrixFeedsIdentifySpectrumAndCompare) {
  // [channels] with M = [[1e-5, 0, -2e-6], [0, 3e-6, 0], [2e-6, 4e-6, 1e-6]] m/V and n = [0, 3, 4]:
  // by hand n/|n| . M = (0.8 * 2e-6, 0.6 * 3e-6 + 0.8 * 4e-6, 0.8 * 1e-6) = (1.6e-6, 5e-6, 8e-7) m/V.
  // With D = 0.2 V and F = -1.25 V held, D and F add 5e-6 * 0.2 - 8e-7 * 1.25 = 0, so B = d / 1.6e-6
  // carries the deflection d alone.
  const auto dir = scanbound::test::temp_dir("cli-x3p-matrix");
  const std::string probe = scanbound::test::quote(dir / "probe.toml");
  scanbound::test::write_text(dir / "probe.toml",
                              "[modal]\nnatural_frequency = \"144 Hz\"\ndamping_ratio = 0.0225\n"
                              "[channels]\nnames = [\"B\", \"D\", \"F\"]\nunit = \"V\"\n"
                              "coefficients = [[1e-5, 0, -2e-6], [0, 3e-6, 0], [2e-6, 4e-6, 1e-6]]\nnormal = [0, 3, 4]\n");
  char buf[128];
  // identify: a free decay (f_n 144 Hz, xi 0.0225) on the channels, and the same d as one channel.
  std::string ch = "t_s,B_V,D_V,F_V\n", one = "t_s,z_m\n";
  const double dt = 1 / 1440.0, wn = 2 * std::numbers::pi * 144, sg = 0.0225 * wn, wd = wn * std::sqrt(1 - 0.0225 * 0.0225);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 3e-9);
  for (int i = 0; i < 1000; ++i) {
    const double t = i * dt, u = t - 0.05;
    const double d = noise(rng) + (u < 0 ? 30e-6 : 30e-6 * std::exp(-sg * u) * (std::cos(wd * u) + sg / wd * std::sin(wd * u)));
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,0.2,-1.25\n", t, d / 1.6e-6);
    ch += buf;
    std::snprintf(buf, sizeof buf, "%.17g,%.17g\n", t, d);
    one += buf;
  }
  scanbound::test::write_text(dir / "decay_ch.csv", ch);
  scanbound::test::write_text(dir / "decay.csv", one);
  const auto a = scanbound::test::run_json("identify " + scanbound::test::quote(dir / "decay_ch.csv") + " --probe " + probe + " --json");
  const auto b = scanbound::test::run_json("identify " + scanbound::test::quote(dir / "decay.csv") + " --json");
  EXPECT_NEAR(a["natural_frequency_hz"].get<double>(), b["natural_frequency_hz"].get<double>(), 1e-6);
  EXPECT_NEAR(a["damping_ratio"].get<double>(), b["damping_ratio"].get<double>(), 1e-8);
  EXPECT_NEAR(a["natural_frequency_hz"].get<double>(), 144, 0.144);
  // spectrum: 0.1 V on B and 0.2 V on F at 50 Hz, in phase: 1.6e-6 * 0.1 + 8e-7 * 0.2 = 0.32 um.
  std::string tone = "t_s,B_V,D_V,F_V\n";
  for (int i = 0; i < 2000; ++i) {
    const double t = i / 1000.0, s = std::sin(2 * std::numbers::pi * 50 * t);
    std::snprintf(buf, sizeof buf, "%.6f,%.12f,0.2,%.12f\n", t, 0.1 * s, 0.2 * s);
    tone += buf;
  }
  scanbound::test::write_text(dir / "tone.csv", tone);
  const auto s = scanbound::test::run_json("spectrum " + scanbound::test::quote(dir / "tone.csv") + " --probe " + probe + " --json");
  EXPECT_NEAR(s["dominant_amplitude_m"].get<double>(), 0.32e-6, 0.32e-9);
  EXPECT_NEAR(s["dominant_frequency_hz"].get<double>(), 50, 1e-3);
  // compare: a profile on the channels against the same heights as x_m,z_m.
  std::string prof = "x_mm,B_V,D_V,F_V\n";
  const auto z = row_sine();
  for (std::size_t i = 0; i < z.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,0.2,-1.25\n", static_cast<double>(i) * 1e-2, z[i] / 1.6e-6);
    prof += buf;
  }
  scanbound::test::write_text(dir / "prof_ch.csv", prof);
  const auto ref = write_row_csv(dir, "ref.csv", "x_m,z_m", z, 1e-5, 0);
  const auto c = scanbound::test::run_json("compare " + scanbound::test::quote(dir / "prof_ch.csv") + " " +
                                           scanbound::test::quote(ref) + " --probe " + probe + " --no-align --json");
  EXPECT_LT(c["stats"]["max_abs_m"].get<double>(), 1e-15);
  fs::remove_all(dir);
}

TEST(CliX3P, EveryMalformedFileIsExit2AndWritesNothing) {
  // The list through the program: missing data.bin, a link outside the container, a data.bin
  // of the wrong size, an unknown DataType, an entity bomb, deep nesting, and a tilting Rotation.
  const auto dir = scanbound::test::temp_dir("cli-x3p-malformed");
  namespace t = scanbound::test;
  const std::string data = t::le_bytes(std::vector<double>{1e-6, 2e-6, 3e-6});
  auto link = [&](const std::string& target) {
    return t::x3p_main_xml("PRF", 3, 1, "D", "<DataLink><PointDataLink>" + target + "</PointDataLink></DataLink>");
  };
  const std::string list = datums({1e-6, 2e-6, 3e-6});
  std::string bomb = t::x3p_main_xml("PRF", 3, 1, "D", list);
  bomb.insert(bomb.find('\n') + 1, "<!DOCTYPE z [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\">]>\n");
  std::string deep = t::x3p_main_xml("PRF", 3, 1, "D", list);
  std::string nest;
  for (int i = 0; i < 100; ++i) nest = "<a>" + nest + "</a>";
  deep.insert(deep.find("<Record4>"), nest);
  std::string tilt = t::x3p_main_xml("PRF", 3, 1, "D", list);
  tilt.insert(tilt.find("</Axes>"), "<Rotation><r11>0.8</r11><r12>0</r12><r13>0.6</r13><r21>0</r21><r22>1</r22><r23>0</r23>"
                                    "<r31>-0.6</r31><r32>0</r32><r33>0.8</r33></Rotation>");
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"nodata.x3p", t::x3p_archive(link("bindata/data.bin")), "is missing from the archive"},
      {"outside.x3p", t::x3p_archive(link("../data.bin"), {{"../data.bin", data}}), "inside the container"},
      {"size.x3p", t::x3p_archive(link("bindata/data.bin"), {{"bindata/data.bin", data.substr(0, 16)}}), "disagrees with main.xml"},
      {"type.x3p", t::x3p_archive(t::x3p_main_xml("PRF", 3, 1, "Z", list)), "not a known DataType"},
      {"bomb.x3p", t::x3p_archive(bomb), "has a DOCTYPE"},
      {"deep.x3p", t::x3p_archive(deep), "deeper than 64 levels"},
      {"tilt.x3p", t::x3p_archive(tilt), "tilts the heights"}};
  for (const auto& [name, bytes, msg] : cases) {
    t::write_bytes(dir / name, bytes);
    const auto out = dir / "out.csv";
    const auto r = run_cli("convert " + (dir / name).string() + " " + out.string());
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find(msg), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << name;
  }
  fs::remove_all(dir);
}

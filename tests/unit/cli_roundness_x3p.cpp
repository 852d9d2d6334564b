// `roundness --surface FILE.x3p`: an X3P profile (PRF) read as a closed profile, CX the angle (rad or
// deg, recognised when the profile covers one revolution within one increment, or --x3p-angle) and z
// the radius deviation from --nominal-radius (docs/roundness.md). The reference is the CSV path on the
// same samples (theta, r = R_0 + z written here with 17 digits): the same LS circle, RONt and dynamic
// error. Files: written by the library's X3P writer (write_x3p_profile), and by hand with libzip
// (tests/x3p_support.hpp) as a DataList in the 2020 schema's form.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <numbers>
#include <string>
#include <vector>

#include "scanbound/x3p.hpp"
#include "support.hpp"
#include "x3p_support.hpp"

namespace {
using namespace scanbound::test;
namespace fs = std::filesystem;
constexpr double pi = std::numbers::pi;
constexpr double R0 = 10e-3;

// r - R_0 = 1 um cos(8 theta) + 0.3 um cos(3 theta + 0.5) on n uniform angles of one revolution.
std::vector<double> deviation(std::size_t n) {
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 2 * pi * static_cast<double>(i) / static_cast<double>(n);
    z[i] = 1e-6 * std::cos(8 * t) + 0.3e-6 * std::cos(3 * t + 0.5);
  }
  return z;
}

// The CSV of the same samples: theta in the given unit (angles as the X3P file holds them), r = R_0 + z.
fs::path write_csv(const fs::path& dir, const std::string& name, const std::vector<double>& theta, const std::string& unit,
                   const std::vector<double>& z) {
  std::string s = "theta_" + unit + ",r_m\n";
  for (std::size_t i = 0; i < theta.size(); ++i) s += fmt::format("{:.17g},{:.17g}\n", theta[i], R0 + z[i]);
  write_text(dir / name, s);
  return dir / name;
}

const std::string rotation = " --motion rotation:speed=300rpm --filter 50 --no-simulate --json";

void expect_same_roundness(const nlohmann::json& a, const nlohmann::json& b, const std::string& what) {
  for (const char* k : {"ront_true_m", "ront_indicated_m", "dynamic_error_m"})
    EXPECT_NEAR(a[k].get<double>(), b[k].get<double>(), 1e-14) << what << " " << k;
  EXPECT_NEAR(a["true"]["radius_m"].get<double>(), b["true"]["radius_m"].get<double>(), 1e-14) << what;
  EXPECT_NEAR(a["true"]["ront_m"].get<double>(), b["true"]["ront_m"].get<double>(), 1e-14) << what;
}
}  // namespace

TEST(CliRoundnessX3P, WrittenProfileInRadOrDegMatchesTheCsvPath) {
  const auto dir = temp_dir("roundness-x3p");
  const std::size_t n = 720;
  const std::vector<double> z = deviation(n);
  std::vector<double> rad(n), deg(n);
  for (std::size_t i = 0; i < n; ++i) {
    rad[i] = 2 * pi * static_cast<double>(i) / static_cast<double>(n);
    deg[i] = 360.0 * static_cast<double>(i) / static_cast<double>(n);
  }
  // CX in rad: N x increment = 2 pi, recognised without --x3p-angle.
  scanbound::write_x3p_profile((dir / "rad.x3p").string(), rad, z);
  const auto ref = run_json("roundness --surface " + quote(write_csv(dir, "rad.csv", rad, "rad", z)) + rotation);
  const auto x = run_json("roundness --surface " + quote(dir / "rad.x3p") + " --nominal-radius 10mm" + rotation);
  expect_same_roundness(x, ref, "rad");
  EXPECT_NEAR(x["nominal_radius_m"].get<double>(), R0, 1e-18);
  // The reading is the harmonics': RONt of the true profile about the LS circle is within the sampled
  // peak-to-valley of the two harmonics, 2.6 um at most.
  EXPECT_GT(x["true"]["ront_m"].get<double>(), 2.0e-6);
  EXPECT_LT(x["true"]["ront_m"].get<double>(), 2.6e-6 + 1e-12);
  expect_same_roundness(run_json("roundness --surface " + quote(dir / "rad.x3p") + " --nominal-radius 10mm --x3p-angle rad" +
                                 rotation),
                        ref, "rad explicit");
  // CX in deg: N x increment = 360, recognised as well.
  scanbound::write_x3p_profile((dir / "deg.x3p").string(), deg, z);
  const auto xd = run_json("roundness --surface " + quote(dir / "deg.x3p") + " --nominal-radius 10mm" + rotation);
  expect_same_roundness(xd, run_json("roundness --surface " + quote(write_csv(dir, "deg.csv", deg, "deg", z)) + rotation), "deg");
  expect_same_roundness(xd, ref, "deg against rad");
}

TEST(CliRoundnessX3P, HandMade2020DataListWithExplicitAngleUnit) {
  // 90 points at 4 deg as a DataList, every axis with DataType and Increment (the 2020 schema's rule),
  // no CalibrationDate, and a VendorSpecificID: --x3p-angle deg.
  const auto dir = temp_dir("roundness-x3p-hand");
  const std::size_t n = 90;
  const std::vector<double> z = deviation(n);
  std::string list = "<DataList>";
  std::vector<double> deg(n);
  for (std::size_t i = 0; i < n; ++i) {
    list += fmt::format("<Datum>{:.17g}</Datum>", z[i]);
    deg[i] = 4.0 * static_cast<double>(i);
  }
  list += "</DataList>";
  const std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<p:ISO5436_2 xmlns:p=\"http://www.opengps.eu/2008/ISO5436_2\">\n"
      "<Record1><Revision>ISO25178-72:2017/Amd1:2020</Revision><FeatureType>PRF</FeatureType><Axes>"
      "<CX><AxisType>I</AxisType><DataType>D</DataType><Increment>4</Increment><Offset>0</Offset></CX>"
      "<CY><AxisType>I</AxisType><DataType>D</DataType><Increment>1</Increment></CY>"
      "<CZ><AxisType>A</AxisType><DataType>D</DataType><Increment>1</Increment></CZ></Axes></Record1>\n"
      "<Record2><Date>2020-01-20T10:00:00Z</Date><Instrument><Manufacturer>M</Manufacturer><Model>R</Model>"
      "<Serial>1</Serial><Version>1</Version></Instrument><ProbingSystem><Type>Contacting</Type>"
      "<Identification>roundness tester</Identification></ProbingSystem></Record2>\n"
      "<Record3><MatrixDimension><SizeX>90</SizeX><SizeY>1</SizeY><SizeZ>1</SizeZ></MatrixDimension>" + list +
      "</Record3>\n<Record4><ChecksumFile>md5checksum.hex</ChecksumFile></Record4>\n"
      "<VendorSpecificID>http://example.org/roundness</VendorSpecificID>\n</p:ISO5436_2>\n";
  write_bytes(dir / "hand.x3p", x3p_archive(xml));
  const auto x = run_json("roundness --surface " + quote(dir / "hand.x3p") + " --nominal-radius 10mm --x3p-angle deg" + rotation);
  expect_same_roundness(x, run_json("roundness --surface " + quote(write_csv(dir, "hand.csv", deg, "deg", z)) + rotation), "hand");
}

TEST(CliRoundnessX3P, BadInputNamesTheFlagAndWritesNothing) {
  const auto dir = temp_dir("roundness-x3p-bad");
  const std::size_t n = 64;
  std::vector<double> rad(n), mm(n);
  for (std::size_t i = 0; i < n; ++i) {
    rad[i] = 2 * pi * static_cast<double>(i) / static_cast<double>(n);
    mm[i] = 1e-5 * static_cast<double>(i);  // an ordinary profile: 0.64 mm of CX in metres
  }
  const auto z = deviation(n);
  scanbound::write_x3p_profile((dir / "rad.x3p").string(), rad, z);
  scanbound::write_x3p_profile((dir / "open.x3p").string(), mm, z);
  const auto out = dir / "out.csv";
  struct Case {
    std::string args, flag, words;
  };
  const std::string rad_file = quote(dir / "rad.x3p"), open_file = quote(dir / "open.x3p");
  for (const Case& c : {Case{"--surface " + rad_file, "--nominal-radius", "required"},
                        Case{"--surface " + rad_file + " --nominal-radius 10", "--nominal-radius", "10"},
                        Case{"--surface " + rad_file + " --nominal-radius -1mm", "--nominal-radius", "> 0"},
                        Case{"--surface " + rad_file + " --nominal-radius 10mm --x3p-angle grad", "--x3p-angle", "rad or deg"},
                        Case{"--surface " + open_file + " --nominal-radius 10mm", "--x3p-angle", "neither 2 pi (rad) nor 360 (deg)"},
                        Case{"--surface " + open_file + " --nominal-radius 10mm --x3p-angle rad", "--surface", "360 deg"},
                        Case{"--nominal-radius 10mm", "--nominal-radius", "X3P closed profile only"},
                        Case{"--x3p-angle deg", "--x3p-angle", "X3P closed profile only"}}) {
    const auto r = run_cli("roundness " + c.args + " --no-simulate -o " + quote(out));
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // A surface (SUR) is not a profile.
  write_bytes(dir / "sur.x3p", x3p_archive(x3p_main_xml("SUR", 2, 2, "D", "<DataList><Datum>0</Datum><Datum>1e-6</Datum>"
                                                                           "<Datum>2e-6</Datum><Datum>3e-6</Datum></DataList>")));
  const auto s = run_cli("roundness --surface " + quote(dir / "sur.x3p") + " --nominal-radius 10mm --no-simulate");
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.err.find("SUR"), std::string::npos) << s.err;
}

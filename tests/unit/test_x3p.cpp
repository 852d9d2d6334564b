// X3P reading and writing, and the gaps of a profile (docs/x3p.md). The archives are built here with
// libzip (tests/x3p_support.hpp), the written ones checked with pugixml and nettle's MD5, so the
// expectations come from the format, not from the library's own output.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <fmt/format.h>
#include <pugixml.hpp>
#include <unistd.h>

#include "scanbound/error.hpp"
#include "scanbound/gaps.hpp"
#include "scanbound/signal.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/version.hpp"
#include "scanbound/x3p.hpp"
#include "x3p_support.hpp"

namespace scanbound {
namespace {

using test::x3p_archive;
using test::x3p_main_xml;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

std::span<const std::uint8_t> span_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// The message of the InputError that parse_x3p throws for `bytes` ("" and a failure if none).
std::string x3p_error(const std::string& bytes) {
  try {
    (void)parse_x3p(span_of(bytes), "bad.x3p");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

std::string datum_list(const std::vector<std::string>& v) {
  std::string s = "<DataList>";
  for (const auto& d : v) s += d.empty() ? "<Datum/>" : "<Datum>" + d + "</Datum>";
  return s + "</DataList>";
}

// ---- gaps ----

TEST(Gaps, EndsAreTrimmedAndCounted) {
  const std::vector<double> x = {0, 1, 2, 3, 4, 5};
  const std::vector<double> z = {nan, inf, 1, 2, 3, -inf};
  const GapResult r = close_gaps(x, z, {}, "p");
  EXPECT_EQ(r.report.trimmed_start, 2u);
  EXPECT_EQ(r.report.trimmed_end, 1u);
  EXPECT_EQ(r.x, (std::vector<double>{2, 3, 4}));
  EXPECT_EQ(r.z, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(r.report.summary(), "2 missing points trimmed at the start, 1 at the end");
}

TEST(Gaps, InteriorGapIsAnErrorNamingItsPositionAndLength) {
  const std::vector<double> x = {0, 1e-3, 2e-3, 3e-3, 4e-3};
  const std::vector<double> z = {0, 1, nan, nan, 4};
  try {
    (void)close_gaps(x, z, {}, "p");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("2 missing points from index 2"), std::string::npos) << m;
    EXPECT_NE(m.find("x = 2 mm"), std::string::npos) << m;
    EXPECT_NE(m.find("a gap of 3 mm"), std::string::npos) << m;  // between the valid x = 1 mm and 4 mm
    EXPECT_NE(m.find("GapOptions.fill"), std::string::npos) << m;
  }
}

TEST(Gaps, LinearBridgeIsTheLineBetweenTheNeighboursUpToMaxGap) {
  const std::vector<double> x = {0, 1, 2, 3, 5, 6};
  const std::vector<double> z = {7, 1, nan, nan, 9, 0};
  GapOptions o;
  o.fill = GapFill::linear;
  const GapResult r = close_gaps(x, z, o, "p");
  // the line through (1, 1) and (5, 9): z = 1 + 2 (x - 1)
  EXPECT_DOUBLE_EQ(r.z[2], 3.0);
  EXPECT_DOUBLE_EQ(r.z[3], 5.0);
  EXPECT_EQ(r.report.bridged_gaps, 1u);
  EXPECT_EQ(r.report.bridged_points, 2u);
  EXPECT_DOUBLE_EQ(r.report.longest_bridge_m, 4.0);
  o.max_gap_m = 3.9;
  EXPECT_THROW((void)close_gaps(x, z, o, "p"), InputError);
  o.max_gap_m = 4.0;
  EXPECT_NO_THROW((void)close_gaps(x, z, o, "p"));
  o.max_gap_m = -1;
  EXPECT_THROW((void)close_gaps(x, z, o, "p"), InputError);
}

TEST(Gaps, FewerThanTwoValidPointsIsAnError) {
  EXPECT_THROW((void)close_gaps({0, 1, 2}, {nan, 1, nan}, {}, "p"), InputError);
}

// ---- reading what real files do ----

TEST(X3P, ToleratesBomCrlfCommentsOtherPrefixOrderAndNumberSpellings) {
  // Records out of order (Record3 before Record1), CRLF, a comment, a byte-order mark, prefix "iso:",
  // Datum texts with blanks, "2.e-06", "+3E-7", and the checksum in upper case with " *main.xml".
  std::string xml =
      "\xEF\xBB\xBF<?xml version=\"1.0\" encoding=\"UTF-8\"?>\r\n<!-- a comment -->\r\n"
      "<iso:ISO5436_2 xmlns:iso=\"http://www.opengps.eu/2008/ISO5436_2\">\r\n"
      "<Record3><MatrixDimension><SizeX>3</SizeX><SizeY>1</SizeY><SizeZ>1</SizeZ></MatrixDimension>\r\n"
      "<DataList><Datum>  2.e-06  </Datum><!-- c --><Datum>+3E-7</Datum><Datum>\r\n-1e-6\r\n</Datum></DataList></Record3>\r\n"
      "<Record4><ChecksumFile>md5checksum.hex</ChecksumFile></Record4>\r\n"
      "<Record1><Revision>ISO5436 - 2000</Revision><FeatureType>PRF</FeatureType><Axes>"
      "<CX><AxisType>I</AxisType><DataType>D</DataType><Increment>0.5e-6</Increment><Offset>1e-3</Offset></CX>"
      "<CY><AxisType>I</AxisType><DataType>D</DataType><Increment>1</Increment><Offset>0</Offset></CY>"
      "<CZ><AxisType>A</AxisType><DataType>D</DataType></CZ></Axes></Record1>\r\n"
      "</iso:ISO5436_2>\r\n";
  std::string md5 = test::nettle_md5(xml);
  for (char& c : md5) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::string bytes = test::make_zip({{"main.xml", xml}, {"md5checksum.hex", md5 + " *main.xml\r\n"}});
  const X3PFile f = parse_x3p(span_of(bytes), "ok.x3p");
  EXPECT_EQ(f.feature, X3PFeature::profile);
  ASSERT_EQ(f.z_m.size(), 3u);
  EXPECT_EQ(f.z_m[0], 2e-6);
  EXPECT_EQ(f.z_m[1], 3e-7);
  EXPECT_EQ(f.z_m[2], -1e-6);
  EXPECT_EQ(f.x.increment_m, 0.5e-6);
  const X3PProfile p = x3p_profile(f, {}, "ok.x3p");
  EXPECT_EQ(p.x[2], 1e-3 + 2 * 0.5e-6);
}

TEST(X3P, ReadsTheNewerSchemaWithADefaultNamespace) {
  // ISO 25178-72 files (the 2020 schema generation) may use a default namespace and another Revision.
  std::string xml = x3p_main_xml("SUR", 2, 2, "D", datum_list({"1e-6", "", "3e-6", "4e-6"}), "");
  xml.replace(xml.find("ISO5436 - 2000"), 14, "ISO25178-72:2017");
  const X3PFile f = parse_x3p(span_of(x3p_archive(xml)), "new.x3p");
  EXPECT_EQ(f.revision, "ISO25178-72:2017");
  EXPECT_EQ(f.size_x, 2u);
  EXPECT_EQ(f.size_y, 2u);
  EXPECT_TRUE(std::isnan(f.z_m[1]));
  EXPECT_EQ(f.missing_points, 1u);
  EXPECT_EQ(f.probing_system, "Contacting");
  // column 0 runs along y: heights z[0], z[2] at y = 0, 2 um
  const X3PProfile c = x3p_profile(f, {.row = std::nullopt, .column = 0}, "new.x3p");
  EXPECT_EQ(c.z, (std::vector<double>{1e-6, 3e-6}));
  EXPECT_EQ(c.x, (std::vector<double>{0, 2e-6}));
}

// A main.xml of the 2020 generation (openGPS schema second revision, ISO 25178-72): the same target
// namespace and unqualified children as the 2007 one, a schemaLocation naming the newer schema, a
// Revision other than "ISO5436 - 2000", and elements the reader does not know (an extension in each
// record and after Record4), which must be read past. `axes` is the CX/CY/CZ text.
std::string x3p_2020_main_xml(const std::string& feature, const std::string& axes, const std::string& record3) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n"
         "<p:ISO5436_2 xmlns:p=\"http://www.opengps.eu/2008/ISO5436_2\" "
         "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:schemaLocation=\"http://www.opengps.eu/2008/ISO5436_2 http://www.opengps.eu/2008/ISO5436_2/ISO5436_2.xsd\">\n"
         "  <Record1>\n    <Revision>ISO25178-72:2017/Amd1:2020</Revision>\n    <FeatureType>" + feature +
         "</FeatureType>\n    <Axes>" + axes + "</Axes>\n    <Extension2020><Note>unknown to the reader</Note></Extension2020>\n"
         "  </Record1>\n"
         "  <Record2>\n    <Date>2020-01-20T10:00:00+01:00</Date>\n    <Instrument><Manufacturer>M</Manufacturer>"
         "<Model>X</Model><Serial>1</Serial><Version>2</Version></Instrument>\n    <CalibrationDate>2020-01-01T00:00:00"
         "</CalibrationDate>\n    <ProbingSystem><Type>NonContacting</Type><Identification>CSI</Identification></ProbingSystem>\n"
         "    <Comment>2020 generation</Comment>\n    <Extension2020/>\n  </Record2>\n"
         "  <Record3>\n" + record3 + "\n    <Extension2020><Mask>ignored</Mask></Extension2020>\n  </Record3>\n"
         "  <Record4>\n    <ChecksumFile>md5checksum.hex</ChecksumFile>\n  </Record4>\n"
         "  <VendorSpecificID>http://example.org/vendor</VendorSpecificID>\n</p:ISO5436_2>\n";
}

const char* axes_incremental =
    "<CX><AxisType>I</AxisType><DataType>D</DataType><Increment>5e-7</Increment><Offset>1e-6</Offset></CX>"
    "<CY><AxisType>I</AxisType><DataType>D</DataType><Increment>2e-6</Increment><Offset>0</Offset></CY>"
    "<CZ><AxisType>A</AxisType><DataType>D</DataType><Increment>1</Increment><Offset>0</Offset></CZ>";

TEST(X3P, Reads2020GenerationProfile) {
  // PRF of 3 points in bindata/data.bin (float64): x = 1e-6 + i 5e-7 [m], z as written.
  const std::string data = test::le_bytes(std::vector<double>{1e-7, -2e-7, 3e-7});
  const std::string r3 = "<MatrixDimension><SizeX>3</SizeX><SizeY>1</SizeY><SizeZ>1</SizeZ></MatrixDimension>"
                         "<DataLink><PointDataLink>bindata/data.bin</PointDataLink><MD5ChecksumPointData>" +
                         test::nettle_md5(data) + "</MD5ChecksumPointData></DataLink>";
  const X3PFile f = parse_x3p(span_of(x3p_archive(x3p_2020_main_xml("PRF", axes_incremental, r3), {{"bindata/data.bin", data}})), "prf2020.x3p");
  EXPECT_EQ(f.revision, "ISO25178-72:2017/Amd1:2020");
  EXPECT_EQ(f.probing_system, "NonContacting");
  EXPECT_EQ(f.comment, "2020 generation");
  const X3PProfile p = x3p_profile(f, {}, "prf2020.x3p");
  EXPECT_EQ(p.z, (std::vector<double>{1e-7, -2e-7, 3e-7}));
  EXPECT_EQ(p.x, (std::vector<double>{1e-6, 1e-6 + 5e-7, 1e-6 + 2 * 5e-7}));
}

TEST(X3P, Reads2020GenerationSurface) {
  // SUR 2 x 2 as a DataList, one empty Datum: row 1 = points 2, 3.
  const std::string r3 = "<MatrixDimension><SizeX>2</SizeX><SizeY>2</SizeY><SizeZ>1</SizeZ></MatrixDimension>" +
                         datum_list({"1e-6", "2e-6", "", "4e-6"});
  const X3PFile f = parse_x3p(span_of(x3p_archive(x3p_2020_main_xml("SUR", axes_incremental, r3))), "sur2020.x3p");
  EXPECT_EQ(f.feature, X3PFeature::surface);
  EXPECT_EQ(f.missing_points, 1u);
  const X3PProfile r = x3p_profile(f, {.row = 1, .column = std::nullopt}, "sur2020.x3p");
  EXPECT_TRUE(std::isnan(r.z[0]));
  EXPECT_EQ(r.z[1], 4e-6);
  const X3PProfile c = x3p_profile(f, {.row = std::nullopt, .column = 1}, "sur2020.x3p");
  EXPECT_EQ(c.z, (std::vector<double>{2e-6, 4e-6}));
  EXPECT_EQ(c.x, (std::vector<double>{0, 2e-6}));  // along y: the CY increment
}

TEST(X3P, Reads2020GenerationPointCloud) {
  // PCL: absolute x, y, z per point (ListDimension), read, then refused as a profile.
  const std::string axes =
      "<CX><AxisType>A</AxisType><DataType>D</DataType></CX><CY><AxisType>A</AxisType><DataType>D</DataType></CY>"
      "<CZ><AxisType>A</AxisType><DataType>D</DataType></CZ>";
  const std::string r3 = "<ListDimension>2</ListDimension>" + datum_list({"1e-6;2e-6;3e-7", "4e-6;5e-6;6e-7"});
  const X3PFile f = parse_x3p(span_of(x3p_archive(x3p_2020_main_xml("PCL", axes, r3))), "pcl2020.x3p");
  EXPECT_EQ(f.feature, X3PFeature::point_cloud);
  EXPECT_EQ(f.x_m, (std::vector<double>{1e-6, 4e-6}));
  EXPECT_EQ(f.y_m, (std::vector<double>{2e-6, 5e-6}));
  EXPECT_EQ(f.z_m, (std::vector<double>{3e-7, 6e-7}));
  EXPECT_THROW((void)x3p_profile(f, {}, "pcl2020.x3p"), InputError);
}

// A PRF of 3 points with the given Rotation r11..r33.
X3PFile rotated_profile(const std::array<double, 9>& r) {
  std::string rot = "<Rotation>";
  const char* names[] = {"r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"};
  for (int i = 0; i < 9; ++i) rot += fmt::format("<{0}>{1:.17g}</{0}>", names[i], r[i]);
  rot += "</Rotation>";
  std::string xml = x3p_main_xml("PRF", 3, 1, "D", datum_list({"1e-6", "2e-6", "3e-6"}));
  xml.insert(xml.find("</Axes>"), rot);
  return parse_x3p(span_of(x3p_archive(xml)), "rot.x3p");
}

TEST(X3P, RotationAboutZKeepsTheProfileATiltIsRefused) {
  // Identity and a rotation by 30 deg about z: distances along the line and heights unchanged, so
  // the profile is the file's own (x = i 1e-6 m, z as written).
  const double c = std::cos(std::numbers::pi / 6), s = std::sin(std::numbers::pi / 6);
  for (const auto& r : {std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1}, std::array<double, 9>{c, -s, 0, s, c, 0, 0, 0, 1}}) {
    const X3PFile f = rotated_profile(r);
    ASSERT_TRUE(f.rotation);
    EXPECT_EQ((*f.rotation)[1], r[1]);
    const X3PProfile p = x3p_profile(f, {}, "rot.x3p");
    EXPECT_EQ(p.z, (std::vector<double>{1e-6, 2e-6, 3e-6}));
    EXPECT_EQ(p.x, (std::vector<double>{0, 1e-6, 2e-6}));
  }
  // A tilt of 1 deg about y (z' = -sin(a) x + cos(a) z): refused, naming the matrix.
  const double a = std::numbers::pi / 180;
  const X3PFile tilted = rotated_profile({std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)});
  try {
    (void)x3p_profile(tilted, {}, "rot.x3p");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("rot.x3p"), std::string::npos) << m;
    EXPECT_NE(m.find("Rotation ["), std::string::npos) << m;
    EXPECT_NE(m.find("tilts the heights"), std::string::npos) << m;
  }
  // Not a rotation at all (a scaling): refused as such.
  try {
    (void)x3p_profile(rotated_profile({2, 0, 0, 0, 1, 0, 0, 0, 1}), {}, "rot.x3p");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a rotation matrix"), std::string::npos) << e.what();
  }
}

TEST(X3P, BinaryInt16WithScaleAndValidBits) {
  // z = offset + increment * s for int16 s; valid.bin bit i (LSB first) cleared = point i missing.
  const std::vector<std::int16_t> s = {100, -200, 300, 400, 500, 600, 700, 800, 900};
  const std::string data = test::le_bytes(s);
  const std::string valid = std::string("\xFD\x00", 2);  // 0b11111101: point 1 missing; point 8 (bit 0 of byte 1) missing
  const std::string link = "<DataLink><PointDataLink>bindata/data.bin</PointDataLink><MD5ChecksumPointData>" +
                           test::nettle_md5(data) + "</MD5ChecksumPointData><ValidPointsLink>bindata/valid.bin</ValidPointsLink>"
                           "<MD5ChecksumValidPoints>" + test::nettle_md5(valid) + "</MD5ChecksumValidPoints></DataLink>";
  const std::string xml = x3p_main_xml("SUR", 3, 3, "I", link, "p:", "<Increment>1e-9</Increment><Offset>-1e-6</Offset>");
  const X3PFile f = parse_x3p(span_of(x3p_archive(xml, {{"bindata/data.bin", data}, {"bindata/valid.bin", valid}})), "i.x3p");
  EXPECT_TRUE(f.binary);
  EXPECT_DOUBLE_EQ(f.z_m[0], -1e-6 + 1e-9 * 100);
  EXPECT_TRUE(std::isnan(f.z_m[1]));
  EXPECT_DOUBLE_EQ(f.z_m[7], -1e-6 + 1e-9 * 800);
  EXPECT_TRUE(std::isnan(f.z_m[8]));
  EXPECT_EQ(f.missing_points, 2u);
}

TEST(X3P, BinaryFloat32InfinityIsMissing) {
  const std::vector<float> z = {std::numeric_limits<float>::infinity(), 1.5e-6f, 2.5e-6f, std::nanf("")};
  const std::string data = test::le_bytes(z);
  const std::string link = "<DataLink><PointDataLink>bindata/data.bin</PointDataLink></DataLink>";
  const X3PFile f = parse_x3p(span_of(x3p_archive(x3p_main_xml("PRF", 4, 1, "F", link), {{"bindata/data.bin", data}})), "f.x3p");
  EXPECT_TRUE(std::isnan(f.z_m[0]));
  EXPECT_EQ(f.z_m[1], static_cast<double>(1.5e-6f));
  EXPECT_TRUE(std::isnan(f.z_m[3]));
  const X3PLoadedProfile p = [&] {
    const auto dir = std::filesystem::temp_directory_path() / ("x3p-f-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    test::write_bytes(dir / "f.x3p", x3p_archive(x3p_main_xml("PRF", 4, 1, "F", link), {{"bindata/data.bin", data}}));
    auto r = load_x3p_profile((dir / "f.x3p").string());
    std::filesystem::remove_all(dir);
    return r;
  }();
  EXPECT_EQ(p.gaps.trimmed_start, 1u);
  EXPECT_EQ(p.gaps.trimmed_end, 1u);
  EXPECT_EQ(p.x, (std::vector<double>{1e-6, 2e-6}));
}

// ---- bad input: each a clear error ----

struct BadCase {
  const char* name;
  std::string bytes;
  const char* expect;  // part of the message
};

std::vector<BadCase> bad_cases() {
  const std::string good_list = datum_list({"1e-6", "2e-6"});
  const std::string xml = x3p_main_xml("PRF", 2, 1, "D", good_list);
  const std::string data = test::le_bytes(std::vector<double>{1e-6, 2e-6});
  auto link_xml = [&](const std::string& target, const std::string& md5) {
    return x3p_main_xml("PRF", 2, 1, "D", "<DataLink><PointDataLink>" + target + "</PointDataLink><MD5ChecksumPointData>" +
                                               md5 + "</MD5ChecksumPointData></DataLink>");
  };
  std::vector<BadCase> v;
  v.push_back({"wrong md5 of main.xml", test::make_zip({{"main.xml", xml}, {"md5checksum.hex", std::string(32, 'a') + " *main.xml"}}),
               "main.xml' fails its MD5 check"});
  v.push_back({"no checksum file", test::make_zip({{"main.xml", xml}}), "md5checksum.hex' is missing"});
  v.push_back({"wrong md5 of data.bin", x3p_archive(link_xml("bindata/data.bin", std::string(32, 'b')), {{"bindata/data.bin", data}}),
               "data.bin' fails its MD5 check"});
  v.push_back({"missing data.bin", x3p_archive(link_xml("bindata/data.bin", test::nettle_md5(data))), "data.bin' is missing"});
  v.push_back({"link outside", x3p_archive(link_xml("../data.bin", test::nettle_md5(data)), {{"../data.bin", data}}),
               "inside the container"});
  v.push_back({"absolute link", x3p_archive(link_xml("/etc/passwd", "")), "inside the container"});
  v.push_back({"data.bin too short", x3p_archive(link_xml("bindata/data.bin", ""), {{"bindata/data.bin", data.substr(0, 12)}}),
               "disagrees with main.xml"});
  v.push_back({"too few Datum", x3p_archive(x3p_main_xml("PRF", 3, 1, "D", good_list)), "disagree with MatrixDimension"});
  v.push_back({"too many Datum", x3p_archive(x3p_main_xml("PRF", 1, 1, "D", good_list)), "than MatrixDimension"});
  v.push_back({"unknown DataType", x3p_archive(x3p_main_xml("PRF", 2, 1, "Q", good_list)), "not a known DataType"});
  v.push_back({"unknown FeatureType", x3p_archive(x3p_main_xml("XYZ", 2, 1, "D", good_list)), "not a known FeatureType"});
  v.push_back({"Datum not a number", x3p_archive(x3p_main_xml("PRF", 2, 1, "D", datum_list({"1e-6", "12abc"}))), "is not a number"});
  v.push_back({"PRF with SizeY 2", x3p_archive(x3p_main_xml("PRF", 1, 2, "D", good_list)), "a profile has SizeY 1"});
  // An entity bomb: refused at the DOCTYPE, nothing is expanded.
  std::string bomb = "<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [<!ENTITY lol \"lol\">"
                     "<!ENTITY lol2 \"&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;\">"
                     "<!ENTITY lol3 \"&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;\">]>\n" +
                     xml.substr(xml.find('\n') + 1);
  bomb.replace(bomb.find("<Datum>1e-6</Datum>"), 19, "<Datum>&lol3;</Datum>");
  v.push_back({"entity bomb", x3p_archive(bomb), "has a DOCTYPE"});
  std::string deep = xml;
  std::string open, close;
  for (int i = 0; i < 200; ++i) {
    open += "<a>";
    close += "</a>";
  }
  deep.insert(deep.find("<Record4>"), open + close);
  v.push_back({"deep nesting", x3p_archive(deep), "deeper than 64 levels"});
  const std::string whole = x3p_archive(xml);
  v.push_back({"truncated archive", whole.substr(0, whole.size() / 2), "not a complete zip archive"});
  v.push_back({"not a zip", std::string("x_mm,z_um\n0,1\n"), "not a complete zip archive"});
  v.push_back({"malformed xml", x3p_archive("<p:ISO5436_2><Record1>"), "not well-formed XML"});
  return v;
}

TEST(X3P, EveryMalformedFileIsAClearError) {
  for (const auto& c : bad_cases()) {
    const std::string m = x3p_error(c.bytes);
    EXPECT_NE(m.find(c.expect), std::string::npos) << c.name << ": " << m;
    EXPECT_EQ(m.rfind("bad.x3p", 0), 0u) << c.name << ": the message names the file: " << m;
  }
}

TEST(X3P, PointCloudIsSaidNotToBeAProfile) {
  std::string xml = x3p_main_xml("PCL", 2, 1, "D", datum_list({"0;0;1e-6", "1e-6;0;2e-6"}));
  for (const std::string axis : {"<CX><AxisType>I", "<CY><AxisType>I"}) xml.replace(xml.find(axis), axis.size(), axis.substr(0, 14) + "A");
  const X3PFile f = parse_x3p(span_of(x3p_archive(xml)), "pcl.x3p");
  EXPECT_EQ(f.feature, X3PFeature::point_cloud);
  EXPECT_EQ(f.x_m[1], 1e-6 * 1e-6);  // stored 1e-6 times the CX Increment 1e-6 of this main.xml
  try {
    (void)x3p_profile(f, {}, "pcl.x3p");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a point cloud"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not a profile"), std::string::npos);
  }
}

TEST(X3P, SurfaceNeedsARowOrColumnInRange) {
  const X3PFile f = parse_x3p(span_of(x3p_archive(x3p_main_xml("SUR", 2, 3, "D", datum_list({"1", "2", "3", "4", "5", "6"})))), "s.x3p");
  EXPECT_THROW((void)x3p_profile(f, {}, "s.x3p"), InputError);
  EXPECT_THROW((void)x3p_profile(f, {.row = 3, .column = std::nullopt}, "s.x3p"), InputError);
  EXPECT_THROW((void)x3p_profile(f, {.row = std::nullopt, .column = 2}, "s.x3p"), InputError);
  EXPECT_THROW((void)x3p_profile(f, {.row = 0, .column = 0}, "s.x3p"), InputError);
  const X3PProfile r = x3p_profile(f, {.row = 2, .column = std::nullopt}, "s.x3p");
  EXPECT_EQ(r.z, (std::vector<double>{5, 6}));
  EXPECT_EQ(r.x, (std::vector<double>{0, 1e-6}));
}

// ---- writing: checked against the format ----

TEST(X3P, WrittenProfileFollowsTheFormatAndReadsBackBitExactly) {
  std::vector<double> x(50), z(50);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = 2e-3 + static_cast<double>(i) * 0.7e-6;
    z[i] = std::sin(0.3 * static_cast<double>(i)) * 1.234567890123e-6;
  }
  z[0] = -0.0;
  z[17] = nan;
  X3PWriteOptions w;
  w.comment = "test";
  const std::string bytes = format_x3p_profile(x, z, w);
  const auto dir = std::filesystem::temp_directory_path() / ("x3p-w-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "w.x3p";
  test::write_bytes(path, bytes);
  const std::string main_xml = *test::zip_entry(path, "main.xml");
  const std::string data = *test::zip_entry(path, "bindata/data.bin");
  const std::string valid = *test::zip_entry(path, "bindata/valid.bin");
  const std::string sum = *test::zip_entry(path, "md5checksum.hex");
  EXPECT_EQ(sum, test::nettle_md5(main_xml) + " *main.xml\n");
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(main_xml.c_str()));
  const pugi::xml_node root = doc.child("p:ISO5436_2");
  ASSERT_TRUE(root);
  EXPECT_STREQ(root.attribute("xmlns:p").value(), "http://www.opengps.eu/2008/ISO5436_2");
  EXPECT_STREQ(root.child("Record1").child_value("FeatureType"), "PRF");
  const pugi::xml_node cx = root.child("Record1").child("Axes").child("CX");
  EXPECT_STREQ(cx.child_value("AxisType"), "I");
  EXPECT_NEAR(std::stod(cx.child_value("Increment")), 0.7e-6, 1e-18);
  EXPECT_EQ(std::stod(cx.child_value("Offset")), 2e-3);
  const pugi::xml_node r2 = root.child("Record2");
  EXPECT_STREQ(r2.child("ProbingSystem").child_value("Type"), "Software");
  EXPECT_EQ(std::string(r2.child("Instrument").child_value("Version")), std::string("scanbound ") + version_string);
  const pugi::xml_node r3 = root.child("Record3");
  EXPECT_STREQ(r3.child("MatrixDimension").child_value("SizeX"), "50");
  EXPECT_STREQ(r3.child("MatrixDimension").child_value("SizeY"), "1");
  EXPECT_EQ(std::string(r3.child("DataLink").child_value("MD5ChecksumPointData")), test::nettle_md5(data));
  EXPECT_EQ(std::string(r3.child("DataLink").child_value("MD5ChecksumValidPoints")), test::nettle_md5(valid));
  EXPECT_STREQ(root.child("Record4").child_value("ChecksumFile"), "md5checksum.hex");
  // data.bin: 50 little-endian float64; valid.bin: 7 bytes, bit 17 (byte 2, bit 1) cleared, the rest set.
  ASSERT_EQ(data.size(), 400u);
  for (std::size_t i = 0; i < 50; ++i) {
    std::uint64_t u = 0;
    for (int b = 0; b < 8; ++b) u |= std::uint64_t{static_cast<unsigned char>(data[i * 8 + b])} << (8 * b);
    if (i != 17) EXPECT_EQ(u, std::bit_cast<std::uint64_t>(z[i])) << i;
  }
  ASSERT_EQ(valid.size(), 7u);
  EXPECT_EQ(static_cast<unsigned char>(valid[2]), 0xFDu);
  EXPECT_EQ(static_cast<unsigned char>(valid[6]), 0x03u);  // points 48, 49; the padding bits are 0
  // Read back: z bit for bit; x to rounding (x_0 = 2 mm is far from 0: (x_last - x_0)/49 is not 0.7 um
  // to the last bit).
  const X3PFile f = read_x3p(path.string());
  for (std::size_t i = 0; i < 50; ++i) {
    if (i == 17) {
      EXPECT_TRUE(std::isnan(f.z_m[i]));
      continue;
    }
    EXPECT_EQ(std::bit_cast<std::uint64_t>(f.z_m[i]), std::bit_cast<std::uint64_t>(z[i])) << i;
  }
  const X3PProfile p = x3p_profile(f, {}, "w.x3p");
  for (std::size_t i = 0; i < 50; ++i) EXPECT_NEAR(p.x[i], x[i], 1e-15) << i;
  std::filesystem::remove_all(dir);
}

TEST(X3P, WriterRefusesNonUniformX) {
  EXPECT_THROW((void)format_x3p_profile({0, 1e-6, 3e-6}, {0, 0, 0}), InputError);
  X3PWriteOptions w;
  w.probing_system = "Laser";
  EXPECT_THROW((void)format_x3p_profile({0, 1e-6}, {0, 0}, w), InputError);
}

TEST(X3P, SurfaceAndSignalFromAnX3PFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("x3p-s-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = (dir / "p.x3p").string();
  std::vector<double> x(100), z(100);
  for (std::size_t i = 0; i < 100; ++i) {
    x[i] = static_cast<double>(i) * 1e-4;
    z[i] = std::sin(0.5 * static_cast<double>(i)) * 1e-6;
  }
  z[0] = inf;
  write_x3p_profile(path, x, z);
  const Surface s = parse_surface_spec(path);
  ASSERT_TRUE(s.sampled());
  EXPECT_EQ(s.sampled()->x.size(), 99u);
  EXPECT_EQ(s.start(), 1e-4);
  EXPECT_NE(s.description().find("1 missing point trimmed at the start"), std::string::npos) << s.description();
  const LoadedSurface l = load_surface_x3p(path);
  EXPECT_EQ(l.gaps.trimmed_start, 1u);
  EXPECT_THROW((void)parse_surface_spec("paper-sine", X3PReadOptions{.selection = {.row = 1, .column = std::nullopt}, .gaps = {}}),
               InputError);
  // A recording: the axis read as time [s].
  SignalOptions so;
  so.min_samples = 8;
  const UniformSignal sig = load_signal_x3p(path, so);
  EXPECT_EQ(sig.values.size(), 99u);
  EXPECT_DOUBLE_EQ(sig.time_step_s, 1e-4);
  EXPECT_EQ(sig.values[0], z[1]);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace scanbound

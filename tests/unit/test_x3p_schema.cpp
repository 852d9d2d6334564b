// The element-level differences between the two generations of the X3P main.xml schema (docs/x3p.md
// "Schema generations"): the 2007 openGPS schema (ISO5436_2.xsd, "04-Apr-2007") and its second revision
// of 20 January 2020 (ISO 25178-72:2017/Amd 1:2020). Compared from their XSD bodies, no element is new
// or renamed; four occurrence constraints changed:
//   1. ISO5436_2Type/VendorSpecificID: maxOccurs 1 (2007) -> unbounded (2020);
//   2. Record2Type/CalibrationDate: minOccurs 1 -> 0 (optional in 2020);
//   3. AxisDescriptionType/DataType: minOccurs 0 -> 1 (every axis, incremental ones too, in 2020);
//   4. AxisDescriptionType/Increment: minOccurs 0 -> 1 (every axis, CZ too, in 2020).
// The reader must take files that use the 2020 freedoms (several VendorSpecificID, no CalibrationDate)
// and the 2007 ones (an incremental axis without DataType or Increment); the writer must emit what both
// require (CalibrationDate for 2007; DataType and Increment on every axis for 2020; one VendorSpecificID
// at most: none). The files are built here with libzip and the MD5 from nettle (tests/x3p_support.hpp).
#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "scanbound/x3p.hpp"
#include "x3p_support.hpp"

namespace {
using namespace scanbound;
namespace test = scanbound::test;

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// A PRF of three points as a DataList; `record2` and `tail` (after Record4) and the axes as given.
std::string prf_xml(const std::string& axes, const std::string& record2, const std::string& tail) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<p:ISO5436_2 xmlns:p=\"http://www.opengps.eu/2008/ISO5436_2\">\n"
         "<Record1><Revision>ISO5436 - 2000</Revision><FeatureType>PRF</FeatureType><Axes>" + axes + "</Axes></Record1>\n" +
         record2 +
         "<Record3><MatrixDimension><SizeX>3</SizeX><SizeY>1</SizeY><SizeZ>1</SizeZ></MatrixDimension>"
         "<DataList><Datum>1e-6</Datum><Datum>-2e-6</Datum><Datum>3e-6</Datum></DataList></Record3>\n"
         "<Record4><ChecksumFile>md5checksum.hex</ChecksumFile></Record4>\n" + tail + "</p:ISO5436_2>\n";
}
}  // namespace

TEST(X3PSchema, Reads2020FileWithSeveralVendorIdsAndNoCalibrationDate) {
  // The 2020 form: DataType and Increment on every axis (CZ included), Record2 without CalibrationDate,
  // and two VendorSpecificID elements (both allowed only by the 2020 schema).
  const std::string axes =
      "<CX><AxisType>I</AxisType><DataType>D</DataType><Increment>1e-6</Increment><Offset>0</Offset></CX>"
      "<CY><AxisType>I</AxisType><DataType>D</DataType><Increment>1e-6</Increment></CY>"
      "<CZ><AxisType>A</AxisType><DataType>D</DataType><Increment>1</Increment></CZ>";
  const std::string record2 =
      "<Record2><Date>2020-01-20T10:00:00Z</Date><Instrument><Manufacturer>M</Manufacturer><Model>X</Model>"
      "<Serial>1</Serial><Version>2</Version></Instrument>"
      "<ProbingSystem><Type>Contacting</Type><Identification>tip 2um</Identification></ProbingSystem></Record2>\n";
  const std::string tail = "<VendorSpecificID>http://example.org/a</VendorSpecificID>\n"
                           "<VendorSpecificID>http://example.org/b</VendorSpecificID>\n";
  const X3PFile f = parse_x3p(bytes_of(test::x3p_archive(prf_xml(axes, record2, tail))), "v2020.x3p");
  EXPECT_EQ(f.probing_system, "Contacting");
  EXPECT_EQ(f.identification, "tip 2um");
  EXPECT_EQ(f.z_m, (std::vector<double>{1e-6, -2e-6, 3e-6}));
  EXPECT_EQ(f.z.increment_m, 1.0);
  const X3PProfile p = x3p_profile(f, {}, "v2020.x3p");
  EXPECT_EQ(p.x, (std::vector<double>{0, 1e-6, 2e-6}));
}

TEST(X3PSchema, Reads2007FileWithoutDataTypeOrIncrementOnIncrementalAxes) {
  // The 2007 form: an incremental CY without DataType and Increment (1 when absent), CZ without Increment.
  const std::string axes = "<CX><AxisType>I</AxisType><Increment>2e-6</Increment></CX><CY><AxisType>I</AxisType></CY>"
                           "<CZ><AxisType>A</AxisType><DataType>D</DataType></CZ>";
  const std::string record2 =
      "<Record2><Date>2007-04-04T10:00:00Z</Date><Instrument><Manufacturer>M</Manufacturer><Model>X</Model>"
      "<Serial>1</Serial><Version>2</Version></Instrument><CalibrationDate>2007-01-01T00:00:00Z</CalibrationDate>"
      "<ProbingSystem><Type>Software</Type><Identification>sim</Identification></ProbingSystem></Record2>\n";
  const X3PFile f = parse_x3p(bytes_of(test::x3p_archive(prf_xml(axes, record2, ""))), "v2007.x3p");
  EXPECT_EQ(f.z_m, (std::vector<double>{1e-6, -2e-6, 3e-6}));
  EXPECT_EQ(x3p_profile(f, {}, "v2007.x3p").x, (std::vector<double>{0, 2e-6, 4e-6}));
}

TEST(X3PSchema, WrittenFileHasWhatBothGenerationsRequire) {
  const std::string zip = format_x3p_profile({0, 1e-6, 2e-6, 3e-6}, {1e-7, 2e-7, -1e-7, 0});
  const auto dir = std::filesystem::temp_directory_path() / "scanbound-x3p-schema";
  std::filesystem::create_directories(dir);
  test::write_bytes(dir / "w.x3p", zip);
  const auto xml = test::zip_entry(dir / "w.x3p", "main.xml");
  ASSERT_TRUE(xml);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(xml->c_str()));
  const pugi::xml_node root = doc.first_child();
  ASSERT_STREQ(root.name(), "p:ISO5436_2");
  const pugi::xml_node axes = root.child("Record1").child("Axes");
  for (const char* axis : {"CX", "CY", "CZ"}) {  // 2020: DataType and Increment on every axis
    EXPECT_TRUE(axes.child(axis).child("DataType")) << axis;
    EXPECT_TRUE(axes.child(axis).child("Increment")) << axis;
  }
  EXPECT_TRUE(root.child("Record2").child("CalibrationDate"));  // 2007: required
  EXPECT_FALSE(root.child("VendorSpecificID"));                  // 2007: at most one; none written
  // And it reads back as written (CZ's Increment 1 keeps the heights).
  const X3PFile f = parse_x3p(bytes_of(zip), "w.x3p");
  EXPECT_EQ(f.z_m, (std::vector<double>{1e-7, 2e-7, -1e-7, 0}));
  std::filesystem::remove_all(dir);
}

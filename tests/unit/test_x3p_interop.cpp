// Interop: X3P files written by another implementation (the openGPS reference library's sample files,
// in x3p_samples_dir(), README there). The expected values come from each file itself: main.xml read
// here with libzip and pugixml (sizes, increments, Datum texts) and bindata/data.bin decoded here as
// little-endian numbers of the stated type. Skipped when the folder is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <pugixml.hpp>

#include "scanbound/error.hpp"
#include "scanbound/gaps.hpp"
#include "scanbound/x3p.hpp"
#include "support.hpp"
#include "x3p_support.hpp"

namespace scanbound {
namespace {

namespace fs = std::filesystem;

fs::path sample(const std::string& name) {
  const fs::path p = scanbound::test::x3p_samples_dir() / name;
  if (!fs::exists(p)) return {};
  return p;
}

#define X3P_SAMPLE(var, name)                                                        \
  const fs::path var = sample(name);                                                 \
  if (var.empty()) GTEST_SKIP() << "no " << name << " in " << scanbound::test::x3p_samples_dir().string();

// main.xml of the file, parsed here (the elements carry the prefix p:).
struct MainXml {
  pugi::xml_document doc;
  pugi::xml_node root, r1, r3;
  explicit MainXml(const fs::path& p) {
    const std::string text = *test::zip_entry(p, "main.xml");
    EXPECT_TRUE(doc.load_buffer(text.data(), text.size()));
    root = doc.child("p:ISO5436_2");
    r1 = root.child("Record1");
    r3 = root.child("Record3");
  }
  double axis(const char* a, const char* field) const {
    return std::strtod(r1.child("Axes").child(a).child_value(field), nullptr);
  }
  std::size_t size(const char* field) const {
    return std::strtoul(r3.child("MatrixDimension").child_value(field), nullptr, 10);
  }
  std::vector<std::string> datums() const {
    std::vector<std::string> v;
    for (pugi::xml_node d : r3.child("DataList").children("Datum")) v.emplace_back(d.child_value());
    return v;
  }
};

TEST(X3PInterop, Sample1DataListSurfaceWithAnEmptyDatum) {
  X3P_SAMPLE(path, "ISO5436-sample1.x3p");
  const MainXml m(path);
  const X3PFile f = read_x3p(path.string());
  EXPECT_EQ(f.feature, X3PFeature::surface);
  EXPECT_EQ(f.size_x, m.size("SizeX"));
  EXPECT_EQ(f.size_y, m.size("SizeY"));
  EXPECT_EQ(f.x.increment_m, m.axis("CX", "Increment"));
  EXPECT_EQ(f.y.increment_m, m.axis("CY", "Increment"));
  ASSERT_TRUE(f.rotation.has_value());
  EXPECT_EQ((*f.rotation)[0], 1.0);
  const auto d = m.datums();
  ASSERT_EQ(d.size(), f.z_m.size());
  std::size_t empty = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i].empty()) {
      EXPECT_TRUE(std::isnan(f.z_m[i])) << i;
      ++empty;
    } else {
      EXPECT_EQ(f.z_m[i], std::strtod(d[i].c_str(), nullptr)) << i;
    }
  }
  EXPECT_EQ(empty, 1u);
  EXPECT_EQ(f.missing_points, 1u);
  EXPECT_EQ(f.probing_system, "NonContacting");
  // Row 1 has its missing point at its end: trimmed, and said.
  const X3PLoadedProfile p = load_x3p_profile(path.string(), {.selection = {.row = 1, .column = std::nullopt}, .gaps = {}});
  EXPECT_EQ(p.gaps.trimmed_end, 1u);
  EXPECT_EQ(p.x.size(), 3u);
  EXPECT_EQ(p.x[2], 2 * m.axis("CX", "Increment"));
  // Column 3 has it inside: an error without --fill-gaps, bridged with it.
  EXPECT_THROW((void)load_x3p_profile(path.string(), {.selection = {.row = std::nullopt, .column = 3}, .gaps = {}}), InputError);
  const X3PLoadedProfile c =
      load_x3p_profile(path.string(), {.selection = {.row = std::nullopt, .column = 3}, .gaps = {.fill = GapFill::linear, .max_gap_m = {}}});
  EXPECT_EQ(c.gaps.bridged_points, 1u);
  const double z3 = std::strtod(d[3].c_str(), nullptr), z11 = std::strtod(d[11].c_str(), nullptr);
  EXPECT_DOUBLE_EQ(c.z[1], 0.5 * (z3 + z11));  // midway between its neighbours on a uniform grid
}

TEST(X3PInterop, Sample1BinaryWithValidBits) {
  X3P_SAMPLE(path, "ISO5436-sample1_bin.x3p");
  const MainXml m(path);
  const X3PFile f = read_x3p(path.string());
  EXPECT_TRUE(f.binary);
  EXPECT_EQ(f.size_x * f.size_y, m.size("SizeX") * m.size("SizeY"));
  const std::string data = *test::zip_entry(path, "bindata/data.bin");
  const std::string valid = *test::zip_entry(path, "bindata/valid.bin");
  ASSERT_EQ(data.size(), 8 * f.z_m.size());
  EXPECT_EQ(test::nettle_md5(data), std::string(m.r3.child("DataLink").child_value("MD5ChecksumPointData")));
  for (std::size_t i = 0; i < f.z_m.size(); ++i) {
    double v;
    std::memcpy(&v, data.data() + 8 * i, 8);  // little-endian host
    const bool ok = (static_cast<unsigned char>(valid[i / 8]) >> (i % 8)) & 1;
    if (ok) EXPECT_EQ(f.z_m[i], v) << i;
    else EXPECT_TRUE(std::isnan(f.z_m[i])) << i;
  }
  EXPECT_EQ(f.missing_points, 1u);
  // The same surface as sample1's DataList.
  X3P_SAMPLE(text_path, "ISO5436-sample1.x3p");
  const auto d = MainXml(text_path).datums();
  for (std::size_t i = 0; i < d.size(); ++i)
    if (!d[i].empty()) EXPECT_EQ(f.z_m[i], std::strtod(d[i].c_str(), nullptr)) << i;
}

TEST(X3PInterop, Sample2PointCloudIsNotAProfile) {
  X3P_SAMPLE(path, "ISO5436-sample2.x3p");
  const MainXml m(path);
  const X3PFile f = read_x3p(path.string());
  EXPECT_EQ(f.feature, X3PFeature::point_cloud);
  EXPECT_EQ(f.size_x, std::strtoul(m.r3.child_value("ListDimension"), nullptr, 10));
  const auto d = m.datums();
  ASSERT_EQ(d.size(), f.size_x);
  // "x;y;z": value = offset + increment * stored (Increment 1 here) for each absolute axis.
  for (std::size_t i = 0; i < d.size(); ++i) {
    char* end = nullptr;
    const double xs = std::strtod(d[i].c_str(), &end);
    const double ys = std::strtod(end + 1, &end);
    const double zs = std::strtod(end + 1, nullptr);
    EXPECT_DOUBLE_EQ(f.x_m[i], m.axis("CX", "Offset") + m.axis("CX", "Increment") * xs) << i;
    EXPECT_DOUBLE_EQ(f.y_m[i], m.axis("CY", "Offset") + m.axis("CY", "Increment") * ys) << i;
    EXPECT_DOUBLE_EQ(f.z_m[i], m.axis("CZ", "Offset") + zs) << i;
  }
  try {
    (void)load_x3p_profile(path.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("point cloud"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a profile"), std::string::npos) << e.what();
  }
}

TEST(X3PInterop, Sample3AbsoluteIntegerYAxis) {
  X3P_SAMPLE(path, "ISO5436-sample3.x3p");
  const MainXml m(path);
  const X3PFile f = read_x3p(path.string());
  EXPECT_FALSE(f.y.incremental);
  EXPECT_EQ(f.y.data_type, X3PDataType::int16);
  const auto d = m.datums();
  ASSERT_EQ(d.size(), f.z_m.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i].empty()) {
      EXPECT_TRUE(std::isnan(f.z_m[i]));
      continue;
    }
    char* end = nullptr;
    const double ys = std::strtod(d[i].c_str(), &end);
    const double zs = std::strtod(end + 1, nullptr);
    EXPECT_DOUBLE_EQ(f.y_m[i], m.axis("CY", "Offset") + m.axis("CY", "Increment") * ys) << i;
    EXPECT_DOUBLE_EQ(f.z_m[i], m.axis("CZ", "Offset") + zs) << i;
  }
  // A row runs along the incremental x axis: x = Offset + i Increment.
  const X3PProfile p = x3p_profile(f, {.row = 0, .column = std::nullopt}, path.string());
  EXPECT_DOUBLE_EQ(p.x[3], m.axis("CX", "Offset") + 3 * m.axis("CX", "Increment"));
}

TEST(X3PInterop, Sample4Int16HeightsScaledByIncrement) {
  X3P_SAMPLE(path, "ISO5436-sample4.x3p");
  const MainXml m(path);
  const X3PFile f = read_x3p(path.string());
  EXPECT_EQ(f.z.data_type, X3PDataType::int16);
  const auto d = m.datums();
  ASSERT_EQ(d.size(), f.z_m.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i].empty()) EXPECT_TRUE(std::isnan(f.z_m[i]));
    else EXPECT_DOUBLE_EQ(f.z_m[i], m.axis("CZ", "Offset") + m.axis("CZ", "Increment") * std::strtod(d[i].c_str(), nullptr)) << i;
  }
}

TEST(X3PInterop, FocusVariationFloat32WithInfinity) {
  X3P_SAMPLE(path, "KautschukInfiniteFocus.x3p");
  const MainXml m(path);
  const X3PFile f = read_x3p(path.string());
  EXPECT_EQ(f.size_x, m.size("SizeX"));
  EXPECT_EQ(f.size_y, m.size("SizeY"));
  EXPECT_EQ(f.size_x, 860u);
  EXPECT_EQ(f.size_y, 634u);
  EXPECT_EQ(f.x.increment_m, m.axis("CX", "Increment"));
  EXPECT_EQ(f.x.increment_m, 2.279984215e-6);
  EXPECT_EQ(f.z.data_type, X3PDataType::float32);
  const std::string data = *test::zip_entry(path, "bindata/data.bin");
  ASSERT_EQ(data.size(), 4 * f.z_m.size());
  std::size_t infinite = 0;
  for (std::size_t i = 0; i < f.z_m.size(); ++i) {
    float v;
    std::memcpy(&v, data.data() + 4 * i, 4);
    if (!std::isfinite(v)) {
      ++infinite;
      EXPECT_TRUE(std::isnan(f.z_m[i]));
    } else {
      EXPECT_EQ(f.z_m[i], static_cast<double>(v));
    }
  }
  EXPECT_EQ(infinite, 5296u);  // README: invalid points stored as +inf
  EXPECT_EQ(f.missing_points, infinite);
  // Each row's invalid points (counted here from data.bin) are at its ends: trimmed, no interior gap;
  // a row with no valid point (rows 0, 632, 633 of this file) is an error.
  std::size_t empty_rows = 0;
  for (std::size_t row = 0; row < f.size_y; ++row) {
    std::size_t row_inf = 0;
    for (std::size_t i = 0; i < f.size_x; ++i) {
      float v;
      std::memcpy(&v, data.data() + 4 * (row * f.size_x + i), 4);
      row_inf += std::isfinite(v) ? 0 : 1;
    }
    const X3PProfile p = x3p_profile(f, {.row = row, .column = std::nullopt}, path.string());
    if (row_inf == f.size_x) {
      EXPECT_THROW((void)close_gaps(p.x, p.z, {}, "row"), InputError) << row;
      ++empty_rows;
      continue;
    }
    const GapResult g = close_gaps(p.x, p.z, {}, "row");
    EXPECT_EQ(g.report.trimmed_start + g.report.trimmed_end, row_inf) << row;
    EXPECT_EQ(g.x.size(), f.size_x - row_inf) << row;
    EXPECT_DOUBLE_EQ(g.x[0], static_cast<double>(g.report.trimmed_start) * m.axis("CX", "Increment"));
  }
  EXPECT_EQ(empty_rows, 3u);
  const X3PLoadedProfile p = load_x3p_profile(path.string(), {.selection = {.row = 317, .column = std::nullopt}, .gaps = {}});
  EXPECT_GT(p.gaps.trimmed_start + p.gaps.trimmed_end, 0u);
}

}  // namespace
}  // namespace scanbound

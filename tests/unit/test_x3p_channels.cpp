// [channels] with a 3 x N calibration matrix and a surface normal (docs/compare.md): the deflection
// along the normal is d = n . (M s) + offset, checked against the matrix product worked by hand.
#include <gtest/gtest.h>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/json.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/signal.hpp"

namespace scanbound {
namespace {

// M = [[1e-5, 0, -2e-6], [0, 3e-6, 0], [2e-6, 4e-6, 1e-6]] m/V, channels B, D, F.
const char* channel_matrix_probe(const std::string& normal_line) {
  static std::string text;
  text = "[modal]\nnatural_frequency = \"144 Hz\"\ndamping_ratio = 0.0225\n"
         "[channels]\nnames = [\"B\", \"D\", \"F\"]\nunit = \"V\"\n"
         "coefficients = [[1e-5, 0, -2e-6], [0, 3e-6, 0], [2e-6, 4e-6, 1e-6]]\n" + normal_line + "offset = \"0.1um\"\n";
  return text.c_str();
}

TEST(ChannelMatrix, NormalDeflectionIsTheNormalTimesTheMatrixProduct) {
  // n = [0, 3, 4] / 5 = [0, 0.6, 0.8]. For s = (1, 2, -1) V by hand:
  //   M s = (1e-5 + 2e-6, 6e-6, 2e-6 + 8e-6 - 1e-6) = (1.2e-5, 6e-6, 9e-6) m
  //   n . (M s) = 0.6 * 6e-6 + 0.8 * 9e-6 = 1.08e-5 m, plus the offset 1e-7 m.
  // The row n^T M = (0.8 * 2e-6, 0.6 * 3e-6 + 0.8 * 4e-6, 0.8 * 1e-6) = (1.6e-6, 5e-6, 8e-7).
  const Probe p = parse_probe_toml(channel_matrix_probe("normal = [0, 3, 4]\n"));
  ASSERT_TRUE(p.channels && p.channels->matrix && p.channels->normal);
  EXPECT_NEAR((*p.channels->normal)[1], 0.6, 1e-15);
  EXPECT_NEAR((*p.channels->normal)[2], 0.8, 1e-15);
  ASSERT_EQ(p.channels->coefficients.size(), 3u);
  EXPECT_NEAR(p.channels->coefficients[0], 1.6e-6, 1e-21);
  EXPECT_NEAR(p.channels->coefficients[1], 5e-6, 1e-21);
  EXPECT_NEAR(p.channels->coefficients[2], 8e-7, 1e-21);
  const CsvTable t = parse_csv("t_s,B_V,D_V,F_V\n0,1,2,-1\n0.001,0,0,0\n", "rec");
  const auto d = combine_channels(t, *p.channels, "rec");
  EXPECT_NEAR(d[0], 1.08e-5 + 1e-7, 1e-20);
  EXPECT_NEAR(d[1], 1e-7, 1e-20);
}

TEST(ChannelMatrix, DefaultNormalIsTheThirdRow) {
  // Without `normal` the normal is z, so d = row 3 . s: for s = (1, 2, -1) V, 2e-6 + 8e-6 - 1e-6 = 9e-6 m.
  const Probe p = parse_probe_toml(channel_matrix_probe(""));
  ASSERT_TRUE(p.channels && p.channels->normal);
  EXPECT_EQ(*p.channels->normal, (std::array<double, 3>{0, 0, 1}));
  EXPECT_EQ(p.channels->coefficients, (std::vector<double>{2e-6, 4e-6, 1e-6}));
  const CsvTable t = parse_csv("t_s,B_V,D_V,F_V\n0,1,2,-1\n", "rec");
  EXPECT_NEAR(combine_channels(t, *p.channels, "rec")[0], 9e-6 + 1e-7, 1e-20);
}

TEST(ChannelMatrix, ProbeFileRoundTripsTheMatrixAndNormal) {
  const Probe p = parse_probe_toml(channel_matrix_probe("normal = [0, 3, 4]\n"));
  const Probe q = parse_probe_toml(probe_to_toml(p));
  ASSERT_TRUE(q.channels && q.channels->matrix);
  EXPECT_EQ(*q.channels->matrix, *p.channels->matrix);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR((*q.channels->normal)[k], (*p.channels->normal)[k], 1e-15);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(q.channels->coefficients[j], p.channels->coefficients[j], 1e-21);
}

TEST(ChannelMatrix, MalformedMatrixOrNormalIsAnErrorNamingTheKey) {
  auto message = [](const std::string& channels) {
    try {
      (void)parse_probe_toml("[modal]\nnatural_frequency = \"144 Hz\"\ndamping_ratio = 0.02\n"
                             "[channels]\nnames = [\"B\", \"D\"]\nunit = \"V\"\n" + channels);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message("coefficients = [[1, 2], [3, 4]]\n").find("has 2 rows"), std::string::npos);
  EXPECT_NE(message("coefficients = [[1, 2], [3, 4], [5]]\n").find("row 3"), std::string::npos);
  EXPECT_NE(message("coefficients = [[1, 2], [3, 4], [5, 6]]\nnormal = [0, 0, 0]\n").find("zero vector"), std::string::npos);
  EXPECT_NE(message("coefficients = [[1, 2], [3, 4], [5, 6]]\nnormal = [0, 1]\n").find("channels.normal"), std::string::npos);
  EXPECT_NE(message("coefficients = [1, 2]\nnormal = [0, 0, 1]\n").find("applies to a calibration matrix only"),
            std::string::npos);
}

// The probe's JSON (probe --json, and every command's "probe" part) carries the calibration as the file
// gave it: the matrix's three rows and the normal (normalized: [0, 3, 4] / 5), next to the reduced row
// n^T M worked by hand above, (1.6e-6, 5e-6, 8e-7).
TEST(ChannelMatrix, JsonPrintsTheMatrixAndTheNormalBesideTheReducedRow) {
  const nlohmann::json j = parse_probe_toml(channel_matrix_probe("normal = [0, 3, 4]\n"));
  const auto& c = j.at("channels");
  const std::vector<std::vector<double>> M = {{1e-5, 0, -2e-6}, {0, 3e-6, 0}, {2e-6, 4e-6, 1e-6}};
  EXPECT_EQ(c.at("matrix").get<std::vector<std::vector<double>>>(), M);
  const auto n = c.at("normal").get<std::vector<double>>();
  ASSERT_EQ(n.size(), 3u);
  EXPECT_EQ(n[0], 0);
  EXPECT_NEAR(n[1], 0.6, 1e-15);
  EXPECT_NEAR(n[2], 0.8, 1e-15);
  const auto row = c.at("coefficients").get<std::vector<double>>();
  ASSERT_EQ(row.size(), 3u);
  EXPECT_NEAR(row[0], 1.6e-6, 1e-21);
  EXPECT_NEAR(row[1], 5e-6, 1e-21);
  EXPECT_NEAR(row[2], 8e-7, 1e-21);
  EXPECT_EQ(c.at("names"), nlohmann::json({"B", "D", "F"}));
  EXPECT_NEAR(c.at("offset_m").get<double>(), 1e-7, 1e-22);
  // Without `normal` the default z is printed; a one-row calibration has neither key.
  const nlohmann::json z = parse_probe_toml(channel_matrix_probe(""));
  EXPECT_EQ(z.at("channels").at("normal").get<std::vector<double>>(), (std::vector<double>{0, 0, 1}));
  const nlohmann::json one = parse_probe_toml(
      "[modal]\nnatural_frequency = \"144 Hz\"\ndamping_ratio = 0.02\n"
      "[channels]\nnames = [\"B\", \"D\"]\nunit = \"V\"\ncoefficients = [1e-5, 2e-6]\n");
  EXPECT_FALSE(one.at("channels").contains("matrix"));
  EXPECT_FALSE(one.at("channels").contains("normal"));
}

}  // namespace
}  // namespace scanbound

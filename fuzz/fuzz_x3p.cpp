// Fuzz target: X3P files (parse_x3p), then every profile the file offers (x3p_profile) and its gaps
// (close_gaps, bridged). The first byte picks what the rest is:
//   'X'  main.xml text, packed here into an archive with its correct md5checksum.hex and a
//        bindata/data.bin of 16 float64 and a bindata/valid.bin of 2 bytes (so the XML parser and the
//        record readers are reached instead of the checksum);
//   else the whole input is the archive's bytes (the zip reader, the checksums).
#include <cstring>
#include <span>
#include <vector>

#include "../tests/zip_support.hpp"
#include "fuzz_target.hpp"
#include "scanbound/gaps.hpp"
#include "scanbound/x3p.hpp"

namespace {

std::string pack(const std::string& main_xml) {
  static const std::string data = [] {
    std::string d(16 * 8, '\0');
    for (int i = 0; i < 16; ++i) {
      const double v = 1e-6 * i;
      std::memcpy(d.data() + 8 * i, &v, 8);
    }
    return d;
  }();
  static const std::string valid = "\xFF\x7F";
  const std::string sum = scanbound::md5_hex({reinterpret_cast<const std::uint8_t*>(main_xml.data()), main_xml.size()}) +
                          " *main.xml\n";
  // One zip helper with the tests (tests/zip_support.hpp), stored uncompressed: a run stays fast.
  return scanbound::test::make_zip({{"main.xml", main_xml}, {"md5checksum.hex", sum}, {"bindata/data.bin", data},
                                    {"bindata/valid.bin", valid}},
                                   true);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scanbound;
  std::string bytes = fuzz::text_of(data, size);
  if (!bytes.empty() && bytes.front() == 'X') bytes = pack(bytes.substr(1));
  X3PLimits limits;
  limits.max_points = 1 << 16;  // keeps a run fast; the limit's own check is exercised the same way
  fuzz::expect_only_input_errors([&] {
    const X3PFile f = parse_x3p({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "fuzz.x3p", limits);
    std::vector<X3PProfileSelection> sel = {{}, {.row = 0, .column = std::nullopt}, {.row = std::nullopt, .column = 0},
                                            {.row = f.size_y - 1, .column = std::nullopt}};
    for (const auto& s : sel)
      fuzz::expect_only_input_errors([&] {
        const X3PProfile p = x3p_profile(f, s, "fuzz.x3p");
        GapOptions g;
        g.fill = GapFill::linear;
        (void)close_gaps(p.x, p.z, g, "fuzz.x3p");
        (void)close_gaps(p.x, p.z, {}, "fuzz.x3p");
      });
  });
  return 0;
}

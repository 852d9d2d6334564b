// Fuzz target: CSV text with units in the header, each column converted to SI as a length.
#include "fuzz_target.hpp"
#include "scanbound/io.hpp"
#include "scanbound/units.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scanbound;
  const std::string text = fuzz::text_of(data, size);
  fuzz::expect_only_input_errors([&] {
    const CsvTable t = parse_csv(text, "fuzz.csv");
    for (const auto& c : t.columns) fuzz::expect_only_input_errors([&] { (void)to_si(c, Quantity::length, "fuzz.csv"); });
  });
  return 0;
}

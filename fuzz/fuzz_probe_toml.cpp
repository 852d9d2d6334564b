// Fuzz target: TOML probe files. A file that parses must write back to a file that parses to the
// same model (probe_to_toml round trip).
#include <cmath>
#include <cstdlib>

#include "fuzz_target.hpp"
#include "scanbound/probe.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scanbound;
  const std::string text = fuzz::text_of(data, size);
  fuzz::expect_only_input_errors([&] {
    const Probe p = parse_probe_toml(text, "fuzz.toml");
    const Probe back = parse_probe_toml(probe_to_toml(p), "round trip");
    const double dw = std::abs(back.natural_frequency_rad_s / p.natural_frequency_rad_s - 1);
    const double dx = std::abs(back.damping_ratio / p.damping_ratio - 1);
    if (!(dw < 1e-9) || !(dx < 1e-9)) std::abort();  // the written file is not the model that was read
  });
  return 0;
}

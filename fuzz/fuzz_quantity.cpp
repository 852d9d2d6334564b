// Fuzz target: quantities with units ("80um", "2mm/s:600mm/s") for every kind of quantity.
#include "fuzz_target.hpp"
#include "scanbound/units.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scanbound;
  const std::string text = fuzz::text_of(data, size);
  for (Quantity q : {Quantity::length, Quantity::velocity, Quantity::acceleration, Quantity::jerk, Quantity::frequency,
                     Quantity::time, Quantity::inertia, Quantity::rotational_stiffness, Quantity::linear_stiffness,
                     Quantity::rotational_damping, Quantity::angle, Quantity::angular_velocity,
                     Quantity::angular_acceleration}) {
    fuzz::expect_only_input_errors([&] { (void)parse_quantity(text, q, "fuzz"); });
    fuzz::expect_only_input_errors([&] { (void)parse_range(text, q, "fuzz"); });
    fuzz::expect_only_input_errors([&] { (void)unit_factor(text, q, "fuzz"); });
  }
  fuzz::expect_only_input_errors([&] { (void)parse_number(text, "fuzz"); });
  return 0;
}

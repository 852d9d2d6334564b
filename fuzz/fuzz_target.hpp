#pragma once
// What a fuzz target may see from the library: InputError (std::invalid_argument) for bad input.
// Anything else escaping (another exception, a crash, a sanitizer report, a hang) is a defect.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scanbound/error.hpp"

namespace scanbound::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs f, accepting InputError only.
template <class F>
void expect_only_input_errors(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  }
}

}  // namespace scanbound::fuzz

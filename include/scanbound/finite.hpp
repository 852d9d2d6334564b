#pragma once
// A result is checked finite before it is reported: a NaN or an infinity never passes as a value.
// The probe's values are bounded to where the model's arithmetic holds (probe.hpp validate), and
// inputs are checked finite where they enter; what is left is a combination of valid inputs whose
// double-precision arithmetic overflows (a 1e307 m amplitude times a gain > 1) or turns into 0/0
// (inf - inf). Each engine checks its results once, where they are made (simulate: the deviation's
// mean square, which is finite only when every sample is; velocity_amplitude_curve: each point), and
// the command line checks once more what it prints as JSON (cli/main.cpp print_json) or writes as
// CSV (cli/common.cpp write_series_csv). Quantities that may legitimately be absent (a resonance of
// a probe damped past 1/sqrt 2) are NaN by design and written as null through json_number; those
// are not results of this kind and are not checked here.
#include <cmath>
#include <string>
#include <string_view>

#include "scanbound/error.hpp"

namespace scanbound {

/// A result of valid input that is not finite. An InputError: the inputs, together, lie outside the
/// range where double precision holds the model's arithmetic. parameter() names the result's field
/// ("CurvePoint.form_deviation_m"), value() is "nan" or "inf", rule() names the inputs it came from.
class NonFiniteResult : public InputError {
 public:
  using InputError::InputError;
};

/// The rule of a NonFiniteResult: "is not finite: the arithmetic overflowed for INPUTS; ...".
[[nodiscard]] inline std::string non_finite_rule(const std::string& inputs) {
  return "is not finite: the model's double-precision arithmetic overflowed (or gave 0/0) for " + inputs +
         "; give values within the model's range (docs/bad-input.md)";
}

/// Throws NonFiniteResult(field, value, non_finite_rule(inputs())) unless v is finite. `inputs` is
/// called only then (it formats the inputs for the message). `field` is a view: a check of every
/// point of a 1e6-point curve must not build a string per value (a `const std::string&` made the
/// curve 5x slower, one heap allocation per long field name).
template <class Inputs>
void require_finite_result(double v, std::string_view field, Inputs&& inputs) {
  if (!std::isfinite(v)) [[unlikely]]
    throw NonFiniteResult(std::string(field), format_value(v), non_finite_rule(inputs()));
}

}  // namespace scanbound

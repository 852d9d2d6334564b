#pragma once
// A result is checked finite before it is reported: a NaN or an infinity never passes as a value.
// The probe's values are bounded to where the model's arithmetic holds (probe.hpp validate), and
// inputs are checked finite where they enter; what is left is a combination of valid inputs whose
// double-precision arithmetic overflows (a 1e307 m amplitude times a gain > 1) or turns into 0/0
// (inf - inf). Each engine checks its results once, where they are made (simulate: the deviation's
// mean square, which is finite only when every sample is; velocity_amplitude_curve: each point), and
// the command line checks once more what it prints as JSON (cli/main.cpp print_json) or writes as
// CSV (cli/common.cpp write_series_csv). Every other analysis checks its result with one
// `require_finite(const XResult&, inputs)` declared next to the result (spectrum.hpp, compare.hpp,
// contact.hpp, ...), called at the end of the function that makes it, so the command line's text,
// its JSON, its CSV and the Python module all get the same error. Quantities that may legitimately be
// absent are std::optional, or NaN by design where the result's documentation says so (a resonance
// of a probe damped past 1/sqrt 2, an identification without an estimate) and written as null
// through json_number; those are left out of the checks (docs/bad-input.md lists them).
#include <cmath>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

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

/// True when every value is finite: a guard that keeps a loop's per-element names (FiniteCheck::nested
/// with an index) from being formatted unless an element fails.
[[nodiscard]] inline bool all_finite(std::initializer_list<double> values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

/// The checks of one result, its numbers named "Result.field" (FiniteCheck("CompareResult", ...)
/// ("shift_m", r.shift_m).series("difference_m", r.difference_m)): the first that is not finite throws
/// NonFiniteResult with that name (a series' element as "Result.field[i]"). `inputs` describes what
/// produced the result; it is called only for the message.
class FiniteCheck {
 public:
  FiniteCheck(std::string result, std::function<std::string()> inputs)
      : prefix_(std::move(result)), inputs_(std::move(inputs)) {}
  /// A sub-result's checks, named "Result.field." ahead of its own fields.
  [[nodiscard]] FiniteCheck nested(std::string_view field) const {
    return {prefix_ + "." + std::string(field), inputs_};
  }
  const FiniteCheck& operator()(std::string_view field, double v) const {
    if (!std::isfinite(v)) fail(prefix_ + "." + std::string(field), v);
    return *this;
  }
  /// An optional number is checked when present (absent is "not available", never an error).
  const FiniteCheck& operator()(std::string_view field, const std::optional<double>& v) const {
    return v ? (*this)(field, *v) : *this;
  }
  const FiniteCheck& series(std::string_view field, std::span<const double> v) const {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i])) fail(prefix_ + "." + std::string(field) + "[" + std::to_string(i) + "]", v[i]);
    return *this;
  }

 private:
  [[noreturn]] void fail(const std::string& field, double v) const {
    throw NonFiniteResult(field, format_value(v), non_finite_rule(inputs_ ? inputs_() : std::string("these inputs")));
  }
  std::string prefix_;
  std::function<std::string()> inputs_;
};

}  // namespace scanbound

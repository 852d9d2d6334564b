#pragma once
// The deviation measures (docs/design.md section 3): what "the deviation" of a scan means.
#include <string>

namespace scanbound {

enum class DeviationMeasure {
  amplitude,  ///< A_m - A: indicated amplitude minus true amplitude (the paper's); steady A(|H| - 1)
  form,       ///< max |z_m - z|; steady A |H - 1|
  form_lag,   ///< max |z_m(t + tau) - z(t)|, tau = 2 xi/w_n; steady A |H e^{j w tau} - 1|
};
[[nodiscard]] DeviationMeasure parse_measure(const std::string& name);  // "amplitude" | "form" | "form-lag"
[[nodiscard]] const char* to_string(DeviationMeasure m);

}  // namespace scanbound

#include "scanbound/measure.hpp"

#include "scanbound/error.hpp"

namespace scanbound {

DeviationMeasure parse_measure(const std::string& name) {
  if (name == "amplitude") return DeviationMeasure::amplitude;
  if (name == "form") return DeviationMeasure::form;
  if (name == "form-lag" || name == "form_lag") return DeviationMeasure::form_lag;
  throw InputError("measure", name, "is not a deviation measure: use amplitude, form or form-lag");
}

const char* to_string(DeviationMeasure m) {
  switch (m) {
    case DeviationMeasure::amplitude: return "amplitude";
    case DeviationMeasure::form: return "form";
    case DeviationMeasure::form_lag: return "form-lag";
  }
  return "?";
}

}  // namespace scanbound

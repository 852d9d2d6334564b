#pragma once
// Error classes. Invalid input throws InputError (a std::invalid_argument) whose message names the
// parameter, the bad value and the rule. Expected numerical outcomes (infeasible, did not converge)
// are never thrown: they are a Status in the result.
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace scanbound {

/// The value of an InputError for a parameter that was not given: the message then reads
/// "SurfaceFunction.height is required: ..." (no quoted value).
inline constexpr const char* missing_value = "(missing)";

/// Bad input: a malformed value, a missing or malformed file, a violated rule.
class InputError : public std::invalid_argument {
 public:
  InputError(std::string parameter, std::string value, std::string rule)
      : std::invalid_argument(value == missing_value ? parameter + " " + rule : parameter + " '" + value + "' " + rule),
        parameter_(std::move(parameter)), value_(std::move(value)), rule_(std::move(rule)) {}
  const std::string& parameter() const { return parameter_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

 private:
  std::string parameter_, value_, rule_;
};

// Each analysis has its own status enum in its header (AllowableStatus, IdentifyStatus, PlanStatus,
// BaselineStatus, GridStatus): each value says what to do next.

/// The library's messages name its fields ("PlanInput.tip_radius_m"). A caller with other names for them
/// (the command line's flags) renames them here: every whole occurrence of an identifier-like field (one
/// with a '.' or '_'; a plain word is also English) is replaced by its name, longest field first.
[[nodiscard]] std::string rename_fields(std::string text, const std::vector<std::pair<std::string, std::string>>& names);

/// Formats a double for messages ("nan", "1e-06", "0.02").
[[nodiscard]] std::string format_value(double v);

}  // namespace scanbound

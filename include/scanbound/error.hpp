#pragma once
// Error classes. Invalid input throws InputError (a std::invalid_argument) whose message names the
// parameter, the bad value and the rule. Expected numerical outcomes (infeasible, did not converge)
// are never thrown: they are a Status in the result.
#include <stdexcept>
#include <string>

namespace scanbound {

// The value of an InputError for a parameter that was not given: the message then reads
// "--amplitude is required: ..." (no quoted value).
inline constexpr const char* missing_value = "(missing)";

// Bad input: a malformed value, a missing or malformed file, a violated rule.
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

// Outcome of an analysis that can fail for expected numerical reasons.
enum class Status { ok, unbounded, infeasible, not_converged, too_few_cycles, low_snr, no_oscillation, overdamped, no_decay, saturated, exceeds };

const char* to_string(Status s);

// Formats a double for messages ("nan", "1e-06", "0.02").
std::string format_value(double v);

}  // namespace scanbound

#include "scanbound/budget.hpp"

#include <fmt/format.h>

#include <cmath>

#include "scanbound/error.hpp"

namespace scanbound {

std::string format_bytes(double bytes) {
  if (!std::isfinite(bytes)) return "unbounded";
  if (bytes >= 1e9) return fmt::format("{:.3g} GB", bytes / 1e9);
  if (bytes >= 1e6) return fmt::format("{:.3g} MB", bytes / 1e6);
  if (bytes >= 1e3) return fmt::format("{:.3g} kB", bytes / 1e3);
  return fmt::format("{:.0f} B", bytes);
}

void require_memory(double bytes, const WorkLimits& limits, const std::string& parameter, const std::string& value,
                    const std::string& what, const std::string& hint) {
  if (std::isfinite(bytes) && bytes <= limits.max_memory_bytes) return;
  const std::string need = std::isfinite(bytes) ? "about " + format_bytes(bytes) + " of" : std::string("unbounded");
  throw InputError(parameter, value,
                   fmt::format("needs {} memory for {}, more than the limit {} (WorkLimits.max_memory_bytes): {}",
                               need, what, format_bytes(limits.max_memory_bytes), hint));
}

void require_evaluations(double count, const WorkLimits& limits, const std::string& parameter,
                         const std::string& value, const std::string& what, const std::string& hint) {
  if (std::isfinite(count) && count <= limits.max_evaluations) return;
  const std::string need = std::isfinite(count) ? fmt::format("about {:.3g}", count) : std::string("unbounded");
  throw InputError(parameter, value,
                   fmt::format("needs {} {}, more than the limit {:.3g} (WorkLimits.max_evaluations, "
                               "about a minute of computing): {}",
                               need, what, limits.max_evaluations, hint));
}

}  // namespace scanbound

#pragma once
// Bounded work. Before a large allocation or a long loop the library estimates what a request needs
// (bytes, model evaluations) and refuses one beyond its limits with an InputError that gives the
// estimate, the limit and how to shrink the request: a user never meets std::bad_alloc or a run that
// does not end. Inputs that can ask for much work carry a WorkLimits (SimulationOptions, CurveInput,
// SweepInput, PlanInput); raise its fields for larger runs on a larger machine.
#include <functional>
#include <string>

namespace scanbound {

/// Limits on the work of one analysis call.
struct WorkLimits {
  double max_memory_bytes = 2e9;  ///< memory for the result and the working arrays [B]
  double max_evaluations = 2e10;  ///< model evaluations (simulation steps, closed-form samples) [1];
                                  ///< about a minute at the engine's speed on one core
};

/// Progress of a long analysis: called with the fraction of its work done, 0 to 1 [1], from the
/// analysis' threads one call at a time. The library never prints; the command line shows it (on a
/// terminal only). An empty function: no reports.
using ProgressCallback = std::function<void(double fraction)>;

/// The largest input file read whole [B] (1 GB): larger files, and files that are not regular files
/// (/dev/zero, a pipe), are refused before reading (io.hpp read_text_file).
inline constexpr double max_input_file_bytes = 1e9;

/// "2.1 GB", "340 MB", "12 kB", "512 B" (decimal units).
[[nodiscard]] std::string format_bytes(double bytes);

/// Throws InputError(parameter, value, "needs about B of memory for WHAT, more than the limit L
/// (WorkLimits.max_memory_bytes): HINT") when bytes > limits.max_memory_bytes (or is not finite).
void require_memory(double bytes, const WorkLimits& limits, const std::string& parameter, const std::string& value,
                    const std::string& what, const std::string& hint);
/// The same for a count of model evaluations against limits.max_evaluations.
void require_evaluations(double count, const WorkLimits& limits, const std::string& parameter,
                         const std::string& value, const std::string& what, const std::string& hint);

}  // namespace scanbound

#pragma once
// Missing points in a sampled profile (an instrument's invalid points: an empty X3P Datum, a cleared
// valid bit, NaN or +-inf in the data): trimmed at the ends, refused or bridged in the interior.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace scanbound {

/// What to do with an interior gap (a run of missing points between two valid ones).
enum class GapFill {
  none,    ///< an interior gap is an error naming its position and length
  linear,  ///< bridged by the straight line between the valid points on either side
};

/// How missing points are handled. A missing point is a height that is not finite.
struct GapOptions {
  GapFill fill = GapFill::none;    ///< interior gaps: error (none) or bridged (linear)
  /// Longest interior gap that `linear` bridges [m]: the distance between the valid points on either
  /// side of it. A longer gap is an error. Not given: no limit.
  std::optional<double> max_gap_m;
};

/// What was done with the missing points.
struct GapReport {
  std::size_t trimmed_start = 0;   ///< missing points removed before the first valid one [count]
  std::size_t trimmed_end = 0;     ///< missing points removed after the last valid one [count]
  std::size_t bridged_gaps = 0;    ///< interior gaps bridged [count]
  std::size_t bridged_points = 0;  ///< missing points filled in by the bridges [count]
  double longest_bridge_m = 0;     ///< longest bridged gap, between its valid neighbours [m]; 0 if none
  /// "" when nothing was missing, else e.g. "3 missing points trimmed at the start, 2 at the end".
  [[nodiscard]] std::string summary() const;
};

/// A profile (x_i, z_i) [m] without missing points, and what was done to get it.
struct GapResult {
  std::vector<double> x;  ///< positions [m]
  std::vector<double> z;  ///< heights [m], all finite
  GapReport report;
};

/// Removes the missing points (z not finite) of a profile at its ends and handles those inside it as
/// `opt` says: x [m] finite and strictly increasing, z [m] the same size. Bridging sets
/// z = z_a + (z_b - z_a) (x - x_a)/(x_b - x_a) between the valid neighbours a and b.
/// InputError (parameter `origin`): fewer than 2 valid points; an interior gap without fill
/// (naming the 0-based index of its first missing point, its count, x and length, and GapOptions.fill);
/// a gap longer than GapOptions.max_gap_m; a max_gap_m that is not a finite length > 0.
[[nodiscard]] GapResult close_gaps(const std::vector<double>& x, const std::vector<double>& z, const GapOptions& opt,
                                   const std::string& origin);

}  // namespace scanbound

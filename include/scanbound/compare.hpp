#pragma once
// Comparing scans (docs/compare.md): a measured profile against a reference (another scan or any
// surface, e.g. a model), aligned by cross-correlation, optionally with a systematic map subtracted
// and a least-squares line removed, and the statistics of the difference. Also the relative deviation
// between scans of one surface at several velocities (paper Fig. 14) and the model's prediction of it.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scanbound/finite.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace scanbound {

/// Statistics of a difference series d_1..d_n [m] (docs/compare.md, "Statistics").
struct DifferenceStats {
  std::size_t count = 0;         ///< n, the number of samples [1]
  double mean_m = 0;             ///< (1/n) sum d_i [m]
  double mean_abs_m = 0;         ///< (1/n) sum |d_i| [m] (the paper's "average of relative deviation")
  double median_m = 0;           ///< middle order statistic (mean of the two middle ones for even n) [m]
  double mode_m = 0;             ///< centre of the fullest histogram bin (the first on a tie) [m]
  double mode_bin_width_m = 0;   ///< width of the histogram's bins [m]; 0 when all d_i are equal
  double rms_m = 0;              ///< sqrt((1/n) sum d_i^2) [m]
  double max_abs_m = 0;          ///< max |d_i| [m]
  double p95_m = 0;              ///< 95th percentile of |d_i|, linear between order statistics at rank
                                 ///< 0.95 (n - 1) (numpy's default) [m]
};

/// Every statistic finite (finite.hpp): a difference of 1e300 m has a finite mean but its square,
/// and so the RMS, overflows.
void require_finite(const FiniteCheck& check, const DifferenceStats& s);

/// The percentile of `values` at fraction q in [0, 1]: the sorted values s_0..s_{n-1} linear between
/// ranks, s at rank q (n - 1) (numpy.percentile's default "linear"). InputError for an empty series or
/// q outside [0, 1].
[[nodiscard]] double percentile(std::span<const double> values, double q);

/// The statistics of d. Histogram for the mode: with bin_width_m given (> 0), bins [min + k h,
/// min + (k + 1) h) with h = bin_width_m; without it, the Freedman-Diaconis rule as numpy's
/// histogram(bins="fd") applies it: h_fd = 2 IQR n^(-1/3), ceil((max - min)/h_fd) equal bins over
/// [min, max] (one bin when IQR = 0), the last bin closed. InputError for an empty series, a
/// non-finite value or a bin width that is not a finite length > 0.
[[nodiscard]] DifferenceStats difference_stats(std::span<const double> d, std::optional<double> bin_width_m = {});

/// A histogram of d as difference_stats builds it for the mode.
struct Histogram {
  std::vector<double> edges_m;       ///< bin edges [m], counts.size() + 1 of them
  std::vector<std::size_t> counts;   ///< samples per bin [1]
};
[[nodiscard]] Histogram difference_histogram(std::span<const double> d, std::optional<double> bin_width_m = {});

struct CompareOptions {
  bool align = true;                     ///< shift the reference by cross-correlation
  std::optional<double> max_shift_m;     ///< largest |shift| searched [m], > 0; none = any shift with overlap
  bool remove_line = false;              ///< remove the least-squares line a + b x from the difference
  std::optional<double> bin_width_m;     ///< histogram bin for the mode [m], > 0; none = Freedman-Diaconis
  std::optional<double> grid_step_m;     ///< common grid step [m], > 0; none = the measured scan's median
                                         ///< sample spacing
  /// The overlap of the aligned profiles must cover at least this fraction of the measured scan's
  /// span [1], in (0, 1]; less is the error "mismatched lengths" (InputError naming CompareInput.reference).
  double min_overlap = 0.9;
};

struct CompareInput {
  SampledProfile measured;               ///< the scan [m], x strictly increasing, >= 8 samples
  Surface reference;                     ///< a sampled profile or any surface (a model) [m]
  std::optional<Surface> subtract;       ///< systematic map s(x) [m] in the measured scan's x, subtracted
                                         ///< from the difference (e.g. the guide's runout); none = nothing
  CompareOptions options;
};

struct CompareResult {
  double shift_m = 0;            ///< s: the measured scan matches the reference at x - s [m]
                                 ///< (d(x) = z_measured(x) - z_reference(x - s))
  double correlation = 0;        ///< Pearson's correlation of the two over the overlap at the shift [1]
  double grid_step_m = 0;        ///< common grid step h [m]
  bool line_removed = false;     ///< true if the least-squares line was removed
  double line_slope = 0;         ///< b of the removed line a + b x [1] (0 when not removed)
  double line_offset_m = 0;      ///< a of the removed line, its value at x = 0 [m]
  bool subtracted = false;       ///< true if a systematic map was subtracted
  std::vector<double> x_m;       ///< positions of the difference, the measured scan's x [m]
  std::vector<double> difference_m;  ///< d(x) after subtraction and line removal [m]
  DifferenceStats stats;         ///< statistics of d
  std::string reference;         ///< description of the reference, for messages
};

/// shift_m, correlation, grid_step_m, line_slope, line_offset_m, every x_m and difference_m, and the
/// stats finite (finite.hpp); compare_scans checks its result with it.
void require_finite(const FiniteCheck& check, const CompareResult& r);
/// Aligns, subtracts and removes the line as CompareOptions says, and the statistics (docs/compare.md,
/// "Alignment"). The measured scan and the reference are sampled by linear interpolation on one
/// uniform grid of step h; the shift minimises their mean square difference (with a free offset) over
/// the overlap, from sliding sums computed by zero-padded FFT cross-correlations, started at the
/// correlation peak and refined to a fraction of h by a parabola; the difference is taken on the
/// grid x_k = lo + k h over the overlap [lo, hi] of the measured scan and the shifted reference (and of
/// the map, when one is subtracted). InputError naming CompareInput.<field> or CompareOptions.<field>
/// for bad input, no overlap or an overlap shorter than min_overlap of the measured span.
[[nodiscard]] CompareResult compare_scans(const CompareInput& in);

/// Relative deviation between scans of one surface at several velocities (paper Fig. 14): each fast
/// scan compared with the slow one (CompareInput.measured = fast, reference = the slow scan).
struct RelativeInput {
  SampledProfile slow;                   ///< the slowest scan [m], the reference
  std::vector<SampledProfile> fast;      ///< the faster scans [m], one or more
  std::vector<std::string> names;        ///< optional names of the fast scans (for messages), same size or empty
  /// Scan velocities [m/s], > 0: empty, or one per scan, the slow one first (1 + fast.size()); with a
  /// probe they give the model's prediction.
  std::vector<double> velocities_m_s;
  std::optional<Probe> probe;            ///< the probe for the prediction; none = no prediction
  CompareOptions options;
};

struct RelativeEntry {
  CompareResult measured;                ///< the fast scan against the slow one
  std::optional<CompareResult> predicted;  ///< the model's: the slow scan taken as the true surface,
                                           ///< simulated at this velocity and at the slow one, compared alike
  double velocity_m_s = 0;               ///< this scan's velocity [m/s] (0 if not given)
};

struct RelativeResult {
  double slow_velocity_m_s = 0;          ///< [m/s] (0 if not given)
  std::vector<RelativeEntry> entries;    ///< one per fast scan, in order
};

/// Each entry's measured and predicted comparison (require_finite of CompareResult); slow_velocity_m_s
/// and velocity_m_s are 0 when not given (null in JSON).
void require_finite(const FiniteCheck& check, const RelativeResult& r);
/// Each fast scan against the slow one with compare_scans; with velocities and a probe, the prediction:
/// the slow profile as the true surface, simulated exactly (simulate, uniform motion) at v_i and at
/// v_slow, the two indicated profiles compared with the same options. InputError naming
/// RelativeInput.<field> for a wrong number of velocities or no fast scan.
[[nodiscard]] RelativeResult relative_deviation(const RelativeInput& in);

}  // namespace scanbound

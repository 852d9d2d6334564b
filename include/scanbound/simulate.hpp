#pragma once
// Exact simulation of the indicated height z_m for a surface scanned with a motion.
// The probe H(s) = w_n^2/(s^2 + 2 xi w_n s + w_n^2) is LTI, so for an input z(t) that is linear
// between samples (first-order hold) its discretization through the matrix exponential of the
// augmented system is exact (docs/design.md section 3).
#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scanbound/budget.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace scanbound {

/// Exact FOH discretization of the state x = [z_m, dz_m/dt]:
///   x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k)
struct DiscreteSystem {
  Eigen::Matrix2d phi;      ///< e^{A dt}
  Eigen::Vector2d gamma0;   ///< int_0^dt e^{A s} ds B           (zero-order part)
  Eigen::Vector2d gamma1;   ///< int_0^dt e^{A (dt - s)} B s/dt ds  (first-order part)
  double time_step_s = 0;   ///< dt [s]
};
[[nodiscard]] DiscreteSystem discretize_foh(const Probe& p, double time_step_s);

/// Exact discretization of one step of duration h for an input quadratic over the step,
///   u(s) = u_k + (u_{k+1} - u_k) sigma + q sigma (sigma - 1),   sigma = s / h in [0, 1]:
///   x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k) + gamma2 q
/// (phi, gamma0, gamma1 those of discretize_foh; q = 2 (u_k + u_{k+1}) - 4 u(h/2) [m]). The closed
/// form and its series for small w_n h are derived in docs/stream.md ("Steps of their own length");
/// simulate's SimulationOptions::step_at_samples uses the same coefficients.
struct QuadraticHoldStep {
  Eigen::Matrix2d phi;     ///< e^{A h}
  Eigen::Vector2d gamma0;  ///< int_0^h e^{A (h - s)} B ds                       [1, 1/s]
  Eigen::Vector2d gamma1;  ///< int_0^h e^{A (h - s)} B sigma ds                 [1, 1/s]
  Eigen::Vector2d gamma2;  ///< int_0^h e^{A (h - s)} B sigma (sigma - 1) ds     [1, 1/s]
  double time_step_s = 0;  ///< h [s]
};
[[nodiscard]] QuadraticHoldStep discretize_quadratic_hold(const Probe& p, double time_step_s);

/// Runs the discrete system over a uniformly sampled input u [m] (linear between samples), from the
/// equilibrium state x_0 = [u_0, 0]. Returns z_m at the same samples [m]. The recurrence runs in
/// chunks whose zero-state responses are independent (docs/stream.md): the same values as the
/// sample-by-sample recursion to rounding (1e-12 of the peak), and as simulate()'s z_m to the bit.
/// threads [1]: 0 = the hardware's; the result does not depend on it.
[[nodiscard]] std::vector<double> filter_foh(const DiscreteSystem& sys, std::span<const double> input,
                                             unsigned threads = 1);
/// The same, writing into `output` (same size as input; may alias input).
void filter_foh(const DiscreteSystem& sys, std::span<const double> input, std::span<double> output,
                unsigned threads = 1);

/// The indicated height of one surface period (analysis.hpp period_peaks; simulate() with
/// SimulationOptions::peak_spacing_m finds them while streaming).
struct PeakHeight {
  int index;                  ///< k, 1-based surface period
  double position_m;          ///< x of the maximum of z_m within (k-1) l <= x <= k l [m]
  double velocity_m_s;        ///< v there [m/s]
  double indicated_height_m;  ///< A_k = max z_m over the period [m]
};

/// A block of consecutive samples as simulate() computes them (SimulationOptions::on_block): spans
/// valid during the call only, all of the same size.
struct SimulationBlock {
  std::size_t first = 0;           ///< index of the block's first sample [1]
  std::span<const double> t;       ///< time [s]
  std::span<const double> x;       ///< position [m]
  std::span<const double> v;       ///< velocity [m/s]
  std::span<const double> z;       ///< true height [m]
  std::span<const double> z_m;     ///< indicated height [m]
  std::span<const double> e;       ///< deviation z_m - z [m]
};

struct SimulationOptions {
  std::optional<double> length_m;     ///< scan length [m], > 0; none = the surface's natural length
  std::optional<double> time_step_s;  ///< dt [s], > 0; none = chosen by choose_time_step
  std::optional<double> duration_s;   ///< simulated time [s], > 0; none = until x reaches the length
  /// Keep t, x, v, a, z, z_m, e (8 bytes per sample and column). false: only the summary (and the
  /// peaks), computed a block at a time in memory that does not grow with the run.
  bool keep_series = true;
  /// Spacing l [m] of a periodic surface (> 0): also find the indicated height A_k of every complete
  /// period (SimulationResult::peaks, the values of analysis.hpp period_peaks on the kept series, to
  /// the bit); none = no peaks.
  std::optional<double> peak_spacing_m;
  /// Step at the samples (a sampled profile, Surface::sampled): the steps run from breakpoint to
  /// breakpoint, the times the motion crosses the profile's samples merged with its own knots
  /// (Motion::knot_times), each step of its own duration, and a
  /// piece longer than the cap (time_step_s if given, else T_n / 100) is cut into equal steps of at
  /// most the cap. Each step holds the input quadratic in time through its ends and its midpoint
  /// (discretize_quadratic_hold): exact for a profile linear between its samples scanned at constant
  /// acceleration between breakpoints (a velocity table, a trapezoid, a uniform motion), so
  /// e is read exactly at every sample, where a polyline's |e| has its kinks. Then time_step_s of the
  /// result is the longest step [s], rms_deviation_m the time-weighted (trapezoidal) rms, and
  /// on_block's blocks have non-uniform t. A surface without samples: uniform steps of the cap (the
  /// given time_step_s, else choose_time_step), with the same quadratic hold. false: uniform steps.
  bool step_at_samples = false;
  /// Threads [1] of a run with step_at_samples: 1 = this thread only (the default); n > 1: n - 1 more
  /// threads prepare the input side of the next groups of steps (times, positions, heights, the steps'
  /// coefficients) while this one runs the recurrence, the summary and on_block, in the same order on
  /// the same values: the result is the same to the bit for any count; 0 = the hardware's. A run of
  /// fewer than about 16000 steps uses one thread. Uniform steps (step_at_samples false) ignore it.
  unsigned threads = 1;
  /// With step_at_samples: a step from one sample's crossing to the next's inside a stretch of the
  /// motion at constant velocity (Motion::constant_velocity_runs: a trapezoid's cruise, a table's
  /// v_i = v_{i+1}) takes its input straight from the profile (the hold linear in t) and, where a
  /// sub-block of 256 such steps has durations within 2^-29 of one, its coefficients linearized about
  /// that one's (docs/stepped_threads.md, "Cruise steps"): the same result as the general steps within rounding (|delta e| below 1e-12 of the
  /// profile's largest |z|; tests/unit/test_cruise_steps.cpp), still independent of threads and
  /// block_samples to the bit. false = every step the general way (the reference).
  bool constant_velocity_shortcut = true;
  /// Samples per block of the input's evaluation and the summary [1] (> 0); none = the recurrence's
  /// group. The results do not depend on it (a test sets it at random).
  std::optional<std::size_t> block_samples;
  /// Called with every block of samples, in order (first = 0, then each block after the last), from
  /// the thread that runs simulate(): a caller reduces the run to what it needs without a kept
  /// series (the planner's verification, docs/stream.md). Empty: not called.
  std::function<void(const SimulationBlock&)> on_block;
  /// Fraction of the samples done [1], reported about 200 times over the run (after a group of
  /// samples), for a progress display (cli/progress.hpp); empty = none.
  ProgressCallback progress;
  bool local_estimate = false;  ///< also evaluate the local quasi-static estimate e_local (form measure,
                                /// deviation.hpp local_deviation) at every sample, next to the exact e
  /// Cutoff [m] of the ISO 16610-21 Gaussian mean line whose slope and curvature the local estimate
  /// uses for a sampled profile (filter.hpp mean_line_surface; analytic surfaces use their own
  /// derivatives): none = the default, GaussianFilterOptions' 0.25 mm, which is the planner's
  /// default_plan_cutoff_m (plan.hpp; a test holds them equal), and no estimate when the
  /// profile is shorter than that; 0 = no smoothing: a sampled profile then gets no local estimate (the
  /// raw samples' finite differences are noise); > 0 = this cutoff (InputError naming cutoff if it is
  /// longer than the profile).
  std::optional<double> local_cutoff_m;
  /// Refuse a kept series of more samples [1] (InputError naming time_step_s with the memory it would
  /// need); a summary-only run (keep_series = false) holds nothing of the run's size and has no cap
  /// but limits.max_evaluations on its steps (about a minute), as every run.
  std::size_t max_samples = 50'000'000;
  /// Memory bound [B]: a kept series (8 columns of 8 bytes per sample) must fit in
  /// limits.max_memory_bytes, else InputError naming time_step_s with the estimate, before anything is
  /// allocated.
  WorkLimits limits;
};

struct SimulationSeries {
  std::vector<double> t;    ///< time [s]
  std::vector<double> x;    ///< position [m]
  std::vector<double> v;    ///< velocity [m/s]
  std::vector<double> a;    ///< acceleration [m/s^2]
  std::vector<double> z;    ///< true height [m]
  std::vector<double> z_m;  ///< indicated height [m]
  std::vector<double> e;    ///< deviation z_m - z [m]
  std::vector<double> e_local;  ///< local quasi-static estimate of e [m] (only with local_estimate)
};

struct SimulationResult {
  SimulationSeries series;               ///< empty unless keep_series
  double duration_s = 0;                 ///< simulated time [s]
  std::size_t samples = 0;               ///< number of samples
  double time_step_s = 0;                ///< dt used [s] (SimulationOptions::step_at_samples: the longest step)
  double max_abs_deviation_m = 0;        ///< max |e| [m]
  double max_abs_deviation_position_m = 0;  ///< x where it occurs [m]
  double rms_deviation_m = 0;            ///< sqrt(mean e^2) [m]
  /// Only with SimulationOptions::local_estimate (else 0, and the series' e_local is empty):
  bool local_estimate_computed = false;           ///< false: not computed, local_derivatives says why
  double max_abs_local_deviation_m = 0;           ///< max |e_local| [m]; for a sampled profile over the x
                                                  /// more than the filter's reach (the cutoff) from its ends
  double max_abs_local_deviation_position_m = 0;  ///< x where it occurs [m]
  double local_cutoff_m = 0;                      ///< cutoff of the mean line its derivatives came from [m];
                                                  /// 0 = the surface's own (analytic) derivatives
  std::string local_derivatives;                  ///< which slope and curvature it used, or why it has none
  std::vector<PeakHeight> peaks;  ///< with SimulationOptions::peak_spacing_m: A_k of every complete period
  /// With SimulationOptions::step_at_samples: the steps [1] whose input came straight from the profile
  /// (SimulationOptions::constant_velocity_shortcut), and those of them whose coefficients came from
  /// the linearized cache [1]; 0 otherwise.
  std::size_t constant_velocity_steps = 0;
  std::size_t cached_coefficient_steps = 0;
};

/// Accuracy: the simulation is exact for the piecewise-linear input through the samples. For smooth
/// analytic input of angular frequency w, the hold's interpolation error is about (w dt)^2/12 of the
/// amplitude; at the default step that is about (w_n dt)^2/12 = 3e-4 of the deviation itself (for
/// w < w_n). Set SimulationOptions::time_step_s for more.
/// dt = min(T_n / 100, shortest_feature / v_max / 100) with T_n = 2 pi / w_n [s]; for a sampled
/// profile the second term is sample spacing / v_max (one step per sample interval).
[[nodiscard]] double choose_time_step(const Probe& p, const Surface& s, const Motion& m);
/// rms_deviation_m first (finite only when every sample's e and its square are: one check for the
/// series), then duration_s, time_step_s, max_abs_deviation_m and its position, local_cutoff_m, and the local
/// estimate's figures when computed, finite (finite.hpp); simulate checks its result with it.
void require_finite(const FiniteCheck& check, const SimulationResult& r);
[[nodiscard]] SimulationResult simulate(const Probe& p, const Surface& s, const Motion& m,
                          const SimulationOptions& opt = {});

}  // namespace scanbound

#pragma once
// Closed forms of the deviation (docs/design.md section 3): steady-state deviation of a sine scan,
// velocity-amplitude curves with their stages, allowable velocity, and the response from rest. All
// deviations in surface units [m]. Nothing here simulates: the simulation-based analyses (period
// peaks, accelerated scans, spectrum sweep) are in analysis.hpp.
#include <string>
#include <vector>

#include "scanbound/budget.hpp"
#include "scanbound/error.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/local_model.hpp"  // the local model, for the planner and its users
#include "scanbound/measure.hpp"

namespace scanbound {


/// Steady-state deviation for z = A sin(omega t) [m]. amplitude: signed A(|H| - 1); form, form_lag: >= 0.
[[nodiscard]] double steady_deviation(const Probe& p, DeviationMeasure m, double amplitude_m, double omega_rad_s);

/// Velocity at which the excitation v/l hits the peak of |H|: f_peak * l [m/s]; NaN if no peak
/// (xi >= 1/sqrt 2).
[[nodiscard]] double resonance_velocity(const Probe& p, double spacing_m);

/// Outcome of allowable_velocity.
enum class AllowableStatus {
  ok,         ///< velocity_m_s is the first velocity at which the deviation reaches the tolerance: scan below it
  unbounded,  ///< the deviation stays below the tolerance at every velocity (velocity_m_s = inf): the
              ///< machine's velocity limit, not the probe, bounds the scan
};
[[nodiscard]] const char* to_string(AllowableStatus s);  // "ok", "unbounded"

struct AllowableVelocity {
  AllowableStatus status = AllowableStatus::ok;
  double velocity_m_s = 0;      ///< first velocity where |deviation| reaches the tolerance [m/s]
  std::string message;
};
/// Root of |steady_deviation(v)| = tolerance: the first crossing from v = 0 (bracketed on a
/// logarithmic grid, then bisection to machine precision).
[[nodiscard]] AllowableVelocity allowable_velocity(const Probe& p, DeviationMeasure m, double amplitude_m,
                                     double spacing_m, double tolerance_m);

/// One point of a velocity-amplitude curve. Filled in whole by curve_point / the curve; its default
/// constructor leaves the fields unset on purpose, so that a curve of 1e6 points is not zeroed
/// serially before the threads write it (velocity_amplitude_curve's resize costs nothing).
struct CurvePoint {
  CurvePoint() noexcept {}  // NOLINT: fields are written by the producer, never read unset
  double velocity_m_s;            ///< v [m/s]
  double frequency_hz;            ///< excitation f = v/l [Hz]
  double amplitude_m;             ///< steady indicated amplitude A|H| [m]
  double amplitude_deviation_m;   ///< A(|H| - 1) [m]
  double form_deviation_m;        ///< A|H - 1| [m]
  double form_lag_deviation_m;    ///< A|H e^{j w tau} - 1| [m]
  double phase_rad;               ///< arg H [rad]
};
[[nodiscard]] CurvePoint curve_point(const Probe& p, double amplitude_m, double spacing_m, double velocity_m_s);

struct Stage {
  int stage;         ///< 1, 2 or 3 (paper's I, II, III)
  double from_m_s;   ///< [m/s]
  double to_m_s;     ///< [m/s]
};

struct CurveInput {
  double amplitude_m = 40e-6;        ///< semi-amplitude A [m]
  double spacing_m = 2e-3;           ///< l [m]
  double velocity_min_m_s = 2e-3;    ///< [m/s]
  double velocity_max_m_s = 0.6;     ///< [m/s]
  std::size_t points = 600;          ///< number of velocities (linear spacing)
  double tolerance_m = 1e-6;         ///< [m]
  DeviationMeasure measure = DeviationMeasure::amplitude;
  WorkLimits limits;                 ///< points * sizeof(CurvePoint) must fit limits.max_memory_bytes
  unsigned threads = 0;               ///< threads [1] over which the points are split: 0 = the hardware
                                      ///< concurrency, 1 = serial; the result does not depend on it (bit-identical)
  ProgressCallback progress;          ///< fraction of the points done [1], for a progress display; empty = none
};
struct CurveResult {
  std::vector<CurvePoint> points;
  double resonance_velocity_m_s;     ///< [m/s]; NaN if none
  AllowableVelocity allowable;
  std::vector<Stage> stages;         ///< I: up to the allowable velocity, II: to resonance, III: beyond
};
[[nodiscard]] CurveResult velocity_amplitude_curve(const Probe& p, const CurveInput& in);
/// Validates a CurveInput (InputError on a violated rule).
void validate(const CurveInput& in);

/// Transient-included maximum of |z_m| - A and max |z_m - z| over the first `periods` periods of a
/// uniform scan of z = A sin(2 pi x/l) started from rest (paper Fig. 4a), from the closed form.
struct TransientMax {
  double max_indicated_m;     ///< max z_m over the window [m]
  double amplitude_deviation_m;  ///< max z_m - A [m]
  double form_deviation_m;    ///< max |z_m - z| [m]
};
[[nodiscard]] TransientMax transient_max(const Probe& p, double amplitude_m, double spacing_m, double velocity_m_s,
                           int periods);

/// transient_max at each of `velocities_m_s` [m/s] (the curve with transients, `curve --transient`),
/// split over `threads` threads (0 = hardware concurrency, 1 = serial; bit-identical either way).
[[nodiscard]] std::vector<TransientMax> transient_maxima(const Probe& p, double amplitude_m, double spacing_m,
                                                         const std::vector<double>& velocities_m_s, int periods,
                                                         unsigned threads = 0, const ProgressCallback& progress = {});

/// Closed form: indicated height z_m(t) [m] for z(t) = A sin(omega t) from rest (z_m(0) = 0,
/// dz_m/dt(0) = 0), any damping (under-, critically, over-damped):
///   z_m = A|H| sin(omega t + phi) + transient
[[nodiscard]] double sine_response_from_rest(const Probe& p, double amplitude_m, double omega_rad_s, double t_s);

}  // namespace scanbound

#pragma once
// Deviation measures (docs/design.md section 3), velocity-amplitude curves, allowable velocity,
// accelerated scans and the local quasi-static model. All deviations in surface units [m].
#include <string>
#include <vector>

#include "scanbound/error.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"

namespace scanbound {

enum class DeviationMeasure {
  amplitude,  // A_m - A: indicated amplitude minus true amplitude (the paper's); steady A(|H| - 1)
  form,       // max |z_m - z|; steady A |H - 1|
  form_lag,   // max |z_m(t + tau) - z(t)|, tau = 2 xi/w_n; steady A |H e^{j w tau} - 1|
};
DeviationMeasure parse_measure(const std::string& name);  // "amplitude" | "form" | "form-lag"
const char* to_string(DeviationMeasure m);

// Steady-state deviation for z = A sin(omega t) [m]. amplitude: signed A(|H| - 1); form, form_lag: >= 0.
double steady_deviation(const Probe& p, DeviationMeasure m, double amplitude_m, double omega_rad_s);

// Velocity at which the excitation v/l hits the peak of |H|: f_peak * l [m/s]; NaN if no peak
// (xi >= 1/sqrt 2).
double resonance_velocity(const Probe& p, double spacing_m);

struct AllowableVelocity {
  Status status = Status::ok;   // ok; unbounded if the tolerance is never exceeded
  double velocity_m_s = 0;      // first velocity where |deviation| reaches the tolerance [m/s]
  std::string message;
};
// Root of |steady_deviation(v)| = tolerance: the first crossing from v = 0 (bracketed on a
// logarithmic grid, then bisection to machine precision).
AllowableVelocity allowable_velocity(const Probe& p, DeviationMeasure m, double amplitude_m,
                                     double spacing_m, double tolerance_m);

// One point of a velocity-amplitude curve. Filled in whole by curve_point / the curve; its default
// constructor leaves the fields unset on purpose, so that a curve of 1e6 points is not zeroed
// serially before the threads write it (velocity_amplitude_curve's resize costs nothing).
struct CurvePoint {
  CurvePoint() noexcept {}  // NOLINT: fields are written by the producer, never read unset
  double velocity_m_s;            // v [m/s]
  double frequency_hz;            // excitation f = v/l [Hz]
  double amplitude_m;             // steady indicated amplitude A|H| [m]
  double amplitude_deviation_m;   // A(|H| - 1) [m]
  double form_deviation_m;        // A|H - 1| [m]
  double form_lag_deviation_m;    // A|H e^{j w tau} - 1| [m]
  double phase_rad;               // arg H [rad]
};
CurvePoint curve_point(const Probe& p, double amplitude_m, double spacing_m, double velocity_m_s);

struct Stage {
  int stage;         // 1, 2 or 3 (paper's I, II, III)
  double from_m_s;   // [m/s]
  double to_m_s;     // [m/s]
};

struct CurveInput {
  double amplitude_m = 40e-6;        // semi-amplitude A [m]
  double spacing_m = 2e-3;           // l [m]
  double velocity_min_m_s = 2e-3;    // [m/s]
  double velocity_max_m_s = 0.6;     // [m/s]
  std::size_t points = 600;          // number of velocities (linear spacing)
  double tolerance_m = 1e-6;         // [m]
  DeviationMeasure measure = DeviationMeasure::amplitude;
};
struct CurveResult {
  std::vector<CurvePoint> points;
  double resonance_velocity_m_s;     // [m/s]; NaN if none
  AllowableVelocity allowable;
  std::vector<Stage> stages;         // I: up to the allowable velocity, II: to resonance, III: beyond
};
CurveResult velocity_amplitude_curve(const Probe& p, const CurveInput& in);
// Validates a CurveInput (InputError on a violated rule).
void validate(const CurveInput& in);

// Transient-included maximum of |z_m| - A and max |z_m - z| over the first `periods` periods of a
// uniform scan of z = A sin(2 pi x/l) started from rest (paper Fig. 4a), from the closed form.
struct TransientMax {
  double max_indicated_m;     // max z_m over the window [m]
  double amplitude_deviation_m;  // max z_m - A [m]
  double form_deviation_m;    // max |z_m - z| [m]
};
TransientMax transient_max(const Probe& p, double amplitude_m, double spacing_m, double velocity_m_s,
                           int periods);

// Accelerated scans (paper Fig. 6-7).
struct PeakHeight {
  int index;                  // k, 1-based surface period
  double position_m;          // x of the maximum of z_m within (k-1) l <= x <= k l [m]
  double velocity_m_s;        // v there [m/s]
  double indicated_height_m;  // A_k = max z_m over the period [m]
};
// A_k for every complete period of a simulated scan over a periodic surface of spacing l; the
// sampled maximum is refined by a parabola through its two neighbours.
std::vector<PeakHeight> period_peaks(const SimulationResult& r, double spacing_m);

struct AccelInput {
  double amplitude_m = 40e-6;     // [m]
  double spacing_m = 2e-3;        // [m]
  double velocity_m_s = 0.06;     // final velocity [m/s]
  std::vector<double> accelerations_m_s2 = {0.05};  // [m/s^2]
  int first_peak = 1;             // ΔA = A_last - A_first
  int last_peak = 5;
  double length_m = 0;            // scan length [m]; 0 = until last_peak periods are covered
  double time_step_s = 0;         // [s]; 0 = automatic
};
struct AccelPoint {
  double acceleration_m_s2;       // [m/s^2]
  double delta_amplitude_m;       // A_last - A_first [m]
  std::vector<PeakHeight> peaks;  // the chosen peaks (first, last)
  std::vector<PeakHeight> all_peaks;  // every period's peak
};
std::vector<AccelPoint> acceleration_amplitude_curve(const Probe& p, const AccelInput& in);

// Local (quasi-static) model, valid well below w_n. With dz/dt = z' v, d2z/dt2 = z'' v^2 + z' a,
// the expansion H = 1 - tau s + (tau^2 - 1/w_n^2) s^2 + O(s^3) gives
//   form:      e ~ -tau dz/dt - (1 - 4 xi^2) d2z/dt2 / w_n^2
//   form_lag:  e(t + tau) - lag ~ -(1 - 2 xi^2) d2z/dt2 / w_n^2
//              (e^{s tau} H = 1 + (tau^2/2 - 1/w_n^2) s^2 + O(s^3): the tau^2 terms do not cancel)
// (amplitude is treated as form).
// The model's two coefficients, e = -tau dz/dt - k d2z/dt2:
struct LocalModel {
  double tau_s = 0;   // first-order (lag) coefficient [s]: 2 xi/w_n for form, 0 for form_lag
  double k_s2 = 0;    // second-order coefficient [s^2]: (1 - 4 xi^2)/w_n^2, or (1 - 2 xi^2)/w_n^2 for form_lag
};
LocalModel local_model(const Probe& p, DeviationMeasure m);
// The signed estimate [m] at slope z' [1], curvature z'' [1/m], velocity v [m/s], acceleration a [m/s^2].
double local_deviation(const Probe& p, DeviationMeasure m, double slope, double curvature_1_m,
                       double velocity_m_s, double acceleration_m_s2);

}  // namespace scanbound

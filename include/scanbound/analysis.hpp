#pragma once
// Analyses built on simulated scans, above the simulation (simulate.hpp) and the spectra
// (spectrum.hpp): the indicated height of every surface period, the amplitude change of
// accelerated scans (paper Fig. 6-7) and the spectrum against velocity (paper Fig. 4c-d, 13, 15:
// f = v/l, and the amplitude peak at resonance).
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "scanbound/budget.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/spectrum.hpp"

namespace scanbound {

/// Accelerated scans (paper Fig. 6-7). PeakHeight is in simulate.hpp.
/// A_k for every complete period of a simulated scan over a periodic surface of spacing l; the
/// sampled maximum is refined by a parabola through its two neighbours.
[[nodiscard]] std::vector<PeakHeight> period_peaks(const SimulationResult& r, double spacing_m);

struct AccelInput {
  double amplitude_m = 40e-6;     ///< [m]
  double spacing_m = 2e-3;        ///< [m]
  double velocity_m_s = 0.06;     ///< final velocity [m/s]
  std::vector<double> accelerations_m_s2 = {0.05};  ///< [m/s^2]
  int first_peak = 1;             ///< ΔA = A_last - A_first
  int last_peak = 5;
  std::optional<double> length_m;     ///< scan length [m]; none = until last_peak periods are covered
  std::optional<double> time_step_s;  ///< [s]; none = automatic (choose_time_step)
  unsigned threads = 0;               ///< threads [1] over which the accelerations are split: 0 = the hardware
                                      ///< concurrency, 1 = serial; the result does not depend on it (bit-identical)
  ProgressCallback progress;          ///< fraction of the accelerations done [1], for a progress display; empty = none
};
struct AccelPoint {
  double acceleration_m_s2;       ///< [m/s^2]
  double delta_amplitude_m;       ///< A_last - A_first [m]
  std::vector<PeakHeight> peaks;  ///< the chosen peaks (first, last)
  std::vector<PeakHeight> all_peaks;  ///< every period's peak
};
/// delta_amplitude_m and every peak's position, velocity and height finite (finite.hpp); the curve
/// checks each point with it.
void require_finite(const FiniteCheck& check, const AccelPoint& p);
[[nodiscard]] std::vector<AccelPoint> acceleration_amplitude_curve(const Probe& p, const AccelInput& in);

/// Spectrum against velocity for z = A sin(2 pi x / l) scanned at uniform velocities v.
struct SweepInput {
  double amplitude_m = 40e-6;          ///< A, semi-amplitude [m]
  double spacing_m = 2e-3;             ///< l [m]
  std::vector<double> velocities_m_s;  ///< [m/s], each > 0
  int periods = 32;                    ///< surface periods analysed per velocity
  bool skip_transient = true;          ///< analyse only after the start transient decayed (7/(xi w_n))
  Window window = Window::hann;
  int samples_per_period = 200;        ///< least simulation steps N per excitation period (and per T_n if the transient
                                       ///< is kept). The piecewise-linear input loses (pi/N)^2/3 of the amplitude
                                       ///< (8e-5 at 200); where that would exceed 1e-3 of the deviation A|H - 1|
                                       ///< (low speeds), N is raised to pi / sqrt(3e-3 |H - 1|/|H|)
  WorkLimits limits;                   ///< the simulated steps over all velocities must fit limits.max_evaluations
  unsigned threads = 0;               ///< threads [1] over which the velocities are split: 0 = the hardware
                                      ///< concurrency, 1 = serial; the result does not depend on it (bit-identical)
  ProgressCallback progress;          ///< fraction of the velocities done [1], for a progress display; empty = none
};
struct SweepPoint {
  double velocity_m_s = 0;                   ///< v [m/s]
  double excitation_frequency_hz = 0;        ///< v / l [Hz]
  double dominant_frequency_hz = 0;          ///< of the indicated height z_m [Hz]
  double dominant_amplitude_m = 0;           ///< [m]
  double steady_amplitude_m = 0;             ///< closed form A |H(j 2 pi v/l)| [m], for comparison
  double deviation_dominant_frequency_hz = 0;  ///< of e = z_m - z [Hz]
  double deviation_dominant_amplitude_m = 0;   ///< [m]
  double analysed_duration_s = 0;            ///< [s]
  std::size_t samples = 0;                   ///< samples analysed
  std::size_t steps_per_period = 0;          ///< simulation steps per excitation period [1]
  double time_step_s = 0;                    ///< simulation time step [s]
};
struct SweepResult {
  std::vector<SweepPoint> points;
  double resonance_velocity_m_s = std::numeric_limits<double>::quiet_NaN();  ///< f_peak l [m/s]; NaN if none
};
/// Every point's numbers finite (resonance_velocity_m_s is NaN by design when the probe has no
/// resonance, null in JSON); spectrum_sweep checks its result with it.
void require_finite(const FiniteCheck& check, const SweepResult& r);
/// Simulates each scan exactly (simulate()) and takes the dominant peak of z_m and of e.
[[nodiscard]] SweepResult spectrum_sweep(const Probe& p, const SweepInput& in);

}  // namespace scanbound

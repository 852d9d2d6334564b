#pragma once
// The local (quasi-static) model of the deviation: below the simulation, used by it (the local
// estimate next to the exact deviation) and by the planner (its constraint at every knot).
#include "scanbound/measure.hpp"
#include "scanbound/probe.hpp"

namespace scanbound {

/// Local (quasi-static) model, valid well below w_n. With dz/dt = z' v, d2z/dt2 = z'' v^2 + z' a,
/// the expansion H = 1 - tau s + (tau^2 - 1/w_n^2) s^2 + O(s^3) gives
///   form:      e ~ -tau dz/dt - (1 - 4 xi^2) d2z/dt2 / w_n^2
///   form_lag:  e(t + tau) - lag ~ -(1 - 2 xi^2) d2z/dt2 / w_n^2
///              (e^{s tau} H = 1 + (tau^2/2 - 1/w_n^2) s^2 + O(s^3): the tau^2 terms do not cancel)
/// (amplitude is treated as form).
/// The model's two coefficients, e = -tau dz/dt - k d2z/dt2:
struct LocalModel {
  double tau_s = 0;   ///< first-order (lag) coefficient [s]: 2 xi/w_n for form, 0 for form_lag
  double k_s2 = 0;    ///< second-order coefficient [s^2]: (1 - 4 xi^2)/w_n^2, or (1 - 2 xi^2)/w_n^2 for form_lag
};
[[nodiscard]] LocalModel local_model(const Probe& p, DeviationMeasure m);
/// The signed estimate [m] at slope z' [1], curvature z'' [1/m], velocity v [m/s], acceleration a [m/s^2].
[[nodiscard]] double local_deviation(const Probe& p, DeviationMeasure m, double slope, double curvature_1_m,
                       double velocity_m_s, double acceleration_m_s2);

}  // namespace scanbound

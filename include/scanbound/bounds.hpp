#pragma once
// Bounds under model uncertainty (docs/bounds.md): the probe's identified f_n and xi carry standard
// uncertainties u(f_n), u(xi) (probe.hpp ProbeUncertainty); at a coverage factor k the model lies in the
// box [f_n - k u_f, f_n + k u_f] x [xi - k u_xi, xi + k u_xi]. The deviation bound is the worst case of
// the steady-state sine deviation over that box, found from its monotonicity:
//   - at fixed f_n, |H| - 1 is decreasing in xi, and |H - 1| is increasing in xi for r = w/w_n < 1/sqrt 2
//     and decreasing above: both measures take their extreme on the box's edges xi = xi_lo, xi = xi_hi;
//   - along such an edge (f_n varying) each measure is unimodal in q = (w/w_n)^2 with a closed-form peak
//     (amplitude q* = 1 - 2 xi^2, form q* = (1 + sqrt(1 + 8 xi^2))/2), so the worst case is the largest of
//     the four corners and the edges' peaks where they lie inside: exact, no search.
// The form-lag measure has no such property (tau = 2 xi/w_n moves with both): the box is searched on a
// dense 2-D grid, refined around its maximum.
#include <string>
#include <vector>

#include "scanbound/deviation.hpp"
#include "scanbound/measure.hpp"
#include "scanbound/probe.hpp"

namespace scanbound {

/// The uncertainty box of a probe's modal parameters.
struct ParameterBox {
  double natural_frequency_lo_hz = 0;  ///< f_n - k u(f_n) [Hz], > 0
  double natural_frequency_hi_hz = 0;  ///< f_n + k u(f_n) [Hz]
  double damping_ratio_lo = 0;         ///< xi - k u(xi) [1], > 0
  double damping_ratio_hi = 0;         ///< xi + k u(xi) [1]
  double coverage = 0;                 ///< k [1]
};
/// The box at coverage k > 0 from p.uncertainty (InputError naming Probe.uncertainty when the probe has
/// none or a NaN one, and coverage when the box reaches f_n <= 0 or xi <= 0).
[[nodiscard]] ParameterBox uncertainty_box(const Probe& p, double coverage);
/// The probe with f_n and xi replaced (the rest kept, the uncertainty dropped).
[[nodiscard]] Probe probe_at(const Probe& p, double natural_frequency_hz, double damping_ratio);

/// The worst case of |steady_deviation| over the box.
struct DeviationBound {
  double deviation_m = 0;          ///< max over the box of |deviation| [m]
  double natural_frequency_hz = 0;  ///< where it is attained [Hz]
  double damping_ratio = 0;        ///< where it is attained [1]
  bool at_corner = false;          ///< attained at a corner of the box (else inside an edge or the box)
};
/// For z = A sin(omega t): the bound of |steady_deviation(p', m, A, omega)| over p' in the box.
[[nodiscard]] DeviationBound steady_deviation_bound(const Probe& p, const ParameterBox& box, DeviationMeasure m,
                                                    double amplitude_m, double omega_rad_s);

/// The allowable velocity under the bound: the first velocity at which the bound reaches the tolerance,
/// which is the least over the box of each model's allowable velocity (allowable_velocity). Since that
/// velocity is f_n times a function of xi (v = r_c(xi) f_n l for a crossing at r = r_c), it is taken at
/// f_n = f_lo, searched densely over xi (and refined). Unbounded when every model's is.
[[nodiscard]] AllowableVelocity allowable_velocity_bound(const Probe& p, const ParameterBox& box, DeviationMeasure m,
                                                         double amplitude_m, double spacing_m, double tolerance_m);

}  // namespace scanbound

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
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "scanbound/deviation.hpp"
#include "scanbound/measure.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"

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

/// ---- Any scan: the worst case found by search (no closed form, no proved monotonicity) ----

/// How maximise_over_box searches: a grid_points x grid_points grid over the box (corners included),
/// then `passes` rounds of 1-D refinement along xi and along f_n from the best point (refine_points
/// samples on the bracket around the best, then golden_iterations golden-section steps).
struct BoxSearch {
  int grid_points = 5;         ///< per axis [1], >= 2
  int passes = 2;              ///< refinement rounds [1], >= 0
  int refine_points = 7;       ///< samples per 1-D refinement [1], >= 3
  int golden_iterations = 25;  ///< golden-section steps per 1-D refinement [1], >= 0
};
struct BoxMaximum {
  double value = 0;                 ///< the largest f found [unit of f]
  double natural_frequency_hz = 0;  ///< where [Hz]
  double damping_ratio = 0;         ///< where [1]
  bool at_corner = false;           ///< attained at a corner of the box
  std::size_t evaluations = 0;      ///< models evaluated [1]
};
/// The largest f(f_n [Hz], xi) over the box by the search above (exact when the maximum is at a corner
/// or f is unimodal along the refinement lines; the tests check it by Monte-Carlo draws).
[[nodiscard]] BoxMaximum maximise_over_box(const ParameterBox& box, const std::function<double(double, double)>& f,
                                           const BoxSearch& search = {});

/// The worst simulated max |e| of one scan over the box.
struct SimulationBound {
  double max_abs_deviation_m = 0;           ///< max over the box of the scan's max |e| [m]
  double max_abs_deviation_position_m = 0;  ///< x where the worst model's max |e| occurs [m]
  double natural_frequency_hz = 0;          ///< the worst model's f_n [Hz]
  double damping_ratio = 0;                 ///< the worst model's xi [1]
  bool at_corner = false;                   ///< the worst model is a corner of the box
  double time_step_s = 0;                   ///< the one dt every model was simulated with [s]
  std::size_t models = 0;                   ///< models simulated [1]
};
/// The scan (surface s, motion m, opt's length) simulated for the models of the box (maximise_over_box),
/// every model with the same time step: opt.time_step_s, else choose_time_step for the box's highest
/// f_n (the finest any model needs). The series are not kept.
[[nodiscard]] SimulationBound simulation_deviation_bound(const Probe& p, const ParameterBox& box, const Surface& s,
                                                         const Motion& m, const SimulationOptions& opt = {},
                                                         const BoxSearch& search = {});

}  // namespace scanbound

#pragma once
// The scan plan (docs/design.md section 4): the fastest velocity profile v(x) over [0, L] whose verified
// deviation stays inside a tolerance, under the machine's limits.
//
// Method: plan_scan (src/plan/plan_scan.cpp) is a pipeline of named steps (declared in the internal
// src/plan/steps.hpp); each step's file holds its math:
//  1. Planning surface and grid (src/plan/grid.cpp): what "verified" means (the profile the probe meets:
//     a sampled profile as given, linear between samples, or its stylus-tip envelope; the smoothed
//     mean line only when VerifyAgainst::mean_line asks for it), the planning surface (a sampled
//     profile's ISO 16610-21 mean line), the grid x_0 < ... < x_{N-1} with slope and curvature, and
//     the verification's time step.
//  2. Feasibility (src/plan/feasibility.cpp): steps in the profile (a jump no speed can follow) and
//     knots that no velocity in [v_min, v_max] with |a| <= a_max keeps within the tolerance.
//  3. TOPP pass (src/plan/topp.cpp, plan_on_grid): s = v^2 at the knots, u = a = (s_{i+1} - s_i)/(2 dx)
//     constant on each interval (the table_motion convention), constraints at both ends of every
//     interval (v_min <= v <= v_max, |u| <= a_max, |e_local| <= tolerance), solved exactly by
//     reachability analysis (TOPP-RA: backward controllable sets, forward greedy pass; every stage is a
//     2-variable LP solved in closed form by Fourier-Motzkin elimination).
//  4. Jerk limit (src/plan/jerk_limit.cpp, with PlanInput::max_jerk_m_s3): a time-domain moving
//     average of the planned motion.
//  5. Verification (src/plan/verification.cpp): the motion is simulated exactly (engine `simulate`,
//     table_motion) and the chosen deviation measure computed along the whole scan, against the profile
//     of step 1.
//  6. Tightening (src/plan/tightening.cpp): where the verified deviation exceeds the tolerance the bound
//     is tightened locally and steps 3-5 run again, until it holds; then relaxation rounds raise the
//     bound again where the verified deviation has slack, keeping each raise only if the plan still
//     verifies (PlanResult::iterations counts all rounds).
//  7. Baselines (src/plan/baselines.cpp), verified the same way: fastest constant velocity, the paper's
//     strategy, and (when given) the paper's published choice; the fastest verified motion is returned.
//  8. Binding segments (src/plan/segments.cpp): the constraint that limits the returned motion along
//     the scan.
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scanbound/bounds.hpp"
#include "scanbound/budget.hpp"
#include "scanbound/contact.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/error.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace scanbound {

/// Default ISO 16610-21 cutoff for sampled profiles [m] (0.25 mm: a standard cutoff of the ISO series
/// 0.08/0.25/0.8/2.5/8 mm that keeps 98.9 % of a 2 mm waviness and removes sample-scale noise).
inline constexpr double default_plan_cutoff_m = 0.25e-3;

/// The paper's as-published strategy: a_max over the flats, one uniform velocity across a feature.
struct PublishedStrategy {
  double feature_from_m = 30e-3;        ///< start of the feature [m] (surface coordinates)
  double feature_to_m = 60e-3;          ///< end of the feature [m]
  double feature_velocity_m_s = 0.04;   ///< uniform velocity across the feature [m/s]
  double acceleration_m_s2 = 0.2;       ///< acceleration over the flats [m/s^2]
  double max_velocity_m_s = 0.2;        ///< top speed on the flats [m/s]
};
/// The paper's choice for `paper-arc` (Sec. IV-C): 200 mm/s^2 over the flats, 40 mm/s across the arc.
[[nodiscard]] PublishedStrategy paper_arc_published_strategy();

/// What the verification measures the deviation e = z_m - z against (z the height the probe meets).
enum class VerifyAgainst {
  automatic,     ///< profile, or tip_envelope when a tip radius is given (the default)
  profile,       ///< the surface as given: analytic, or the samples linear between them
  tip_envelope,  ///< the surface as a stylus ball of PlanInput::tip_radius_m meets it (filter.hpp
                 /// tip_envelope, ISO 16610-41 disk), sampled so that its arcs are followed to 1e-3 of
                 /// the tolerance
  mean_line,     ///< the smoothed planning profile (ISO 16610-21 mean line; what earlier versions did,
                 ///< not the profile the probe meets: labelled as such)
};
[[nodiscard]] const char* to_string(VerifyAgainst v);  // "automatic", "profile", "tip-envelope", "mean-line"

/// What compensation (compensate.hpp) leaves of the deviation e = z_m - z, for planning a fast scan that
/// is compensated afterwards (docs/compensation.md, "Planning for the residual"). With the model's
/// relative errors e_f = |df_n|/f_n and e_xi = |dxi|/xi, the compensated residual is, to first order,
///   r = G e,  G(S) = -e_f (1 + S/(S + 2 xi)) + e_xi 2 xi/(S + 2 xi),  S = s/w_n,
/// whose impulse response has an L1 norm of at most 3 e_f + e_xi, so max|r| <= (3 e_f + e_xi) max|e| + floor.
struct CompensationModel {
  double natural_frequency_error = 0;  ///< e_f = |f_n,true - f_n,model| / f_n, bound [1], >= 0
  double damping_ratio_error = 0;      ///< e_xi = |xi_true - xi_model| / xi, bound [1], >= 0
  double floor_m = 0;                  ///< residual not proportional to e [m], >= 0: the compensated noise
                                       ///< band k sigma (below resonance |1/H| <= 1), and the regularization's bias
};
/// rho = 3 e_f + e_xi [1]: the factor of the residual bound.
[[nodiscard]] double compensation_residual_factor(const CompensationModel& c);
/// The model errors of a box (bounds.hpp): e_f = k u(f_n)/f_n, e_xi = k u(xi)/xi (the box's half-widths).
[[nodiscard]] CompensationModel compensation_model_from_box(const Probe& p, const ParameterBox& box, double floor_m = 0);

struct PlanInput {
  double tolerance_m = 0.08e-6;          ///< deviation bound [m], > 0
  double max_velocity_m_s = 0.2;         ///< v_max [m/s], > 0
  double min_velocity_m_s = 0;           ///< v_min [m/s], 0 <= v_min <= v_max; relaxed only where the
                                         /// start/end velocity cannot reach it at a_max
  double max_acceleration_m_s2 = 0.2;    ///< a_max [m/s^2], > 0
  std::optional<double> max_jerk_m_s3;   ///< jerk limit [m/s^3], > 0; none = no jerk limit. Bounds the
                                         /// plan's discrete jerk (PlanResult::jerk_m_s3) by a time-domain
                                         /// moving average of the planned motion (src/plan/jerk_limit.cpp);
                                         /// needs start and end at rest. The constant-velocity baseline
                                         /// then ramps by the S-curve; the paper strategy is not jerk-limited.
  double start_velocity_m_s = 0;         ///< v(0) [m/s], <= v_max
  double end_velocity_m_s = 0;           ///< v(L) [m/s], <= v_max
  DeviationMeasure measure = DeviationMeasure::form;  ///< form (default) or form-lag
  /// ISO 16610-21 cutoff for sampled profiles [m], >= 0: none = default_plan_cutoff_m, 0 = no smoothing.
  /// Ignored for analytic surfaces (their slope and curvature are exact).
  std::optional<double> cutoff_m;
  VerifyAgainst verify_against = VerifyAgainst::automatic;  ///< what "verified" means (see VerifyAgainst)
  std::optional<double> tip_radius_m;    ///< stylus tip radius [m], > 0; none = a point tip. Given, it
                                         /// makes the automatic choice the tip envelope
  std::optional<double> length_m;        ///< scan length [m], > 0; none = the surface's natural length
  std::optional<std::size_t> grid_points;  ///< planning grid knots, >= 2; none = automatic (the samples of
                                         /// a sampled profile; >= 2001 points resolving the shortest feature)
  /// Bounded work: the planning grid (about 256 bytes per knot) must fit limits.max_memory_bytes, and
  /// the verification's steps (at most T_n/100 apart; the verification streams its samples and holds
  /// nothing of the run's size) of the shortest scan the limits allow must fit limits.max_evaluations:
  /// the scan takes at least L / max_velocity_m_s, and rest to rest under PlanInput.max_jerk_m_s3 at
  /// least 4 (L / (2 j))^(1/3). Else InputError naming the field, with the estimate.
  WorkLimits limits;
  int max_iterations = 40;               ///< verification/tightening rounds, >= 1
  bool baselines = true;                 ///< compute the constant-velocity and paper baselines
  unsigned threads = 0;               ///< threads [1] over which the baselines and verifications are split: 0 = the hardware
                                      ///< concurrency, 1 = serial; the result does not depend on it (bit-identical)
  ProgressCallback progress;          ///< fraction of the baselines and verifications done [1], for a progress display; empty = none
  /// Samples per block of the verification's stream [1] (> 0; SimulationOptions::block_samples); none =
  /// the engine's group. The result does not depend on it (a test sets it at random).
  std::optional<std::size_t> verification_block_samples;
  std::optional<PublishedStrategy> published;  ///< also verify the paper's published choice
  /// Robust plan: the tolerance must hold for every model of this box (bounds.hpp uncertainty_box).
  /// The plan is made for the nominal probe with a tolerance tightened until the box's worst verified
  /// deviation (maximise_over_box over the planner's own verification) is within the tolerance.
  std::optional<ParameterBox> uncertainty;
  /// Least contact force allowed along the scan [N], >= 0 and < F0; needs the probe's contact model
  /// (contact.hpp contact_model). Since F = F0 (1 - e/delta0), it bounds e <= delta0 (1 - F_min/F0),
  /// which the plan takes as a further bound on |e|; the plan is then checked by simulate_contact.
  std::optional<double> min_contact_force_n;
  /// Plan a scan that is compensated afterwards: tolerance_m bounds the residual after compensation,
  /// rho max|e| + floor (CompensationModel), so |e| is planned for (tolerance_m - floor)/rho; the
  /// uncompensated plan at the same tolerance is made too, for the time saved.
  std::optional<CompensationModel> compensation;
};
/// InputError naming the field ("PlanInput.tolerance_m") for a violated rule: tolerance <= 0,
/// v_max <= 0 or < v_min, a_max <= 0, jerk <= 0 or with a start/end velocity, start/end velocity < 0 or
/// > v_max, cutoff < 0, tip radius <= 0 (or missing for tip-envelope verification), length <= 0,
/// grid points < 2, max_iterations < 1, a measure that cannot be planned for.
void validate(const PlanInput& in);

/// The outcome of plan_scan; each value says what to do next.
enum class PlanStatus {
  ok,             ///< the plan is verified within the tolerance: use PlanResult's motion (plan_motion)
  infeasible,     ///< no motion within the limits meets the tolerance (where: PlanResult::infeasible_*):
                  /// change the input as PlanResult::remedies recommend; there is no plan to use
  not_converged,  ///< the verification rounds ended above the tolerance (or the jerk limit is not met):
                  ///< do not use the motion as verified; act on PlanResult::remedies (more rounds, a
                  ///< larger tolerance)
};
[[nodiscard]] const char* to_string(PlanStatus s);  // "ok", "infeasible", "not_converged"

/// What PlanResult::message recommends, as data a caller can act on (the CLI prints each as its flag).
enum class PlanRemedy {
  raise_tolerance,         ///< a larger PlanInput::tolerance_m
  lower_min_velocity,      ///< a smaller PlanInput::min_velocity_m_s
  lower_start_velocity,    ///< a smaller PlanInput::start_velocity_m_s
  lower_end_velocity,      ///< a smaller PlanInput::end_velocity_m_s
  raise_max_acceleration,  ///< a larger PlanInput::max_acceleration_m_s2
  raise_max_iterations,    ///< a larger PlanInput::max_iterations
  give_tip_radius,         ///< give PlanInput::tip_radius_m (a ball bridges a step with an arc)
};
[[nodiscard]] const char* to_string(PlanRemedy r);  // the value's name: "raise_tolerance", ...

enum class Binding { tolerance, velocity, acceleration, jerk };
[[nodiscard]] const char* to_string(Binding b);

struct PlanSegment {
  double from_m = 0;                     ///< [m] surface coordinates
  double to_m = 0;                       ///< [m]
  double max_velocity_m_s = 0;           ///< largest v over the segment [m/s]
  Binding binding = Binding::velocity;   ///< the constraint that limits the plan there
};

/// The outcome of one baseline; each value says what it means for the comparison.
enum class BaselineStatus {
  ok,          ///< verified within the tolerance: a fair comparison with the plan
  exceeds,     ///< its verified deviation is above the tolerance (a fixed strategy, or one whose
               /// adjustment did not reach it): faster or not, it is no alternative at this tolerance
  infeasible,  ///< no velocity meets the tolerance (constant velocity): nothing to compare with
};
[[nodiscard]] const char* to_string(BaselineStatus s);  // "ok", "exceeds", "infeasible"

struct Baseline {
  BaselineStatus status = BaselineStatus::ok;
  double velocity_m_s = std::numeric_limits<double>::quiet_NaN();  ///< constant / feature velocity [m/s]
  double scan_time_s = std::numeric_limits<double>::quiet_NaN();   ///< [s]
  double max_deviation_m = std::numeric_limits<double>::quiet_NaN();           ///< verified [m]
  double max_deviation_position_m = std::numeric_limits<double>::quiet_NaN();  ///< [m]
  std::string description;
  std::vector<double> x_m, v_m_s;        ///< the motion as a velocity table (x surface coordinates)
};

struct PlanResult {
  PlanStatus status = PlanStatus::ok;
  /// What happened and, if not ok, what to do, in words; it names PlanInput fields
  /// ("PlanInput.min_velocity_m_s"), never a command-line flag.
  std::string message;
  std::vector<PlanRemedy> remedies;      ///< what the message recommends, as data (empty when ok)
  /// The plan at the grid knots (surface coordinates). a_m_s2[i] is the constant acceleration on
  /// [x_i, x_{i+1}] (the last knot repeats the last interval's); e_m[i] the simulated deviation at the
  /// moment the stylus passes x_i; jerk_m_s3[i] the discrete jerk (a_i - a_{i-1}) / ((t_{i+1} - t_{i-1})/2).
  std::vector<double> x_m, t_s, v_m_s, a_m_s2, e_m, jerk_m_s3;
  double scan_time_s = std::numeric_limits<double>::quiet_NaN();             ///< [s]
  double max_deviation_m = std::numeric_limits<double>::quiet_NaN();         ///< verified max |e| [m]
  double max_deviation_position_m = std::numeric_limits<double>::quiet_NaN();  ///< x of it [m]
  double tolerance_m = 0;                ///< [m]
  int iterations = 0;                    ///< planning + verification rounds
  /// Time step of the returned motion's verification [s] (simulate's SimulationOptions::time_step_s
  /// replays it); with verification_at_samples, its longest step (the steps run from sample to
  /// sample, capped at T_n / 100: simulate with SimulationOptions::step_at_samples and no
  /// time_step_s replays it); NaN without a motion.
  double verification_time_step_s = std::numeric_limits<double>::quiet_NaN();
  /// The verification stepped at the samples of verification_surface (a profile verified as samples:
  /// as given or its tip envelope; SimulationOptions::step_at_samples), else uniformly.
  bool verification_at_samples = false;
  DeviationMeasure measure = DeviationMeasure::form;
  double cutoff_m = 0;                   ///< ISO cutoff used [m]; 0 = none (analytic or unfiltered)
  std::string reference;                 ///< what the deviation is measured against, in words
  VerifyAgainst verified_against = VerifyAgainst::profile;  ///< the same, resolved (never automatic)
  double tip_radius_m = 0;               ///< tip radius of the envelope verified against [m]; 0 = none
  Surface surface;                       ///< the surface planned on (the filtered profile for a sampled one)
  Surface verification_surface;          ///< the surface the deviation is verified against
  /// Which motion is returned as the plan: "TOPP-RA plan", or a baseline's name ("constant velocity",
  /// "paper's strategy") when that verified motion was faster.
  std::string plan_source = "TOPP-RA plan";
  std::vector<PlanSegment> segments;     ///< binding constraint along the scan
  double min_tightening = 1;             ///< smallest local factor applied to the tolerance [1] (after relaxation)
  double jerk_window_s = 0;              ///< averaging window of the jerk limiter [s]; 0 = no jerk limit
  /// Infeasible: where, and the smallest deviation achievable there.
  double infeasible_position_m = std::numeric_limits<double>::quiet_NaN();  ///< [m]
  double infeasible_from_m = std::numeric_limits<double>::quiet_NaN();      ///< [m]
  double infeasible_to_m = std::numeric_limits<double>::quiet_NaN();        ///< [m]
  double smallest_deviation_m = std::numeric_limits<double>::quiet_NaN();   ///< [m]
  std::optional<Baseline> constant_velocity, paper_strategy, paper_as_published;
  /// With PlanInput::uncertainty: the plan verified over the box.
  struct RobustCheck {
    ParameterBox box;                   ///< the box [Hz], [1]
    double planned_tolerance_m = 0;     ///< the tightened tolerance the nominal plan was made for [m]
    double max_deviation_m = 0;         ///< worst verified max |e| over the box [m]
    double natural_frequency_hz = 0;    ///< the worst model's f_n [Hz]
    double damping_ratio = 0;           ///< the worst model's xi [1]
    bool at_corner = false;             ///< the worst model is a corner
    std::size_t models = 0;             ///< models verified in the last round [1]
    int rounds = 0;                     ///< plan + box verification rounds [1]
  };
  std::optional<RobustCheck> robust;
  /// With PlanInput::min_contact_force_n: the contact constraint and its check by simulation.
  struct ContactCheck {
    double min_contact_force_n = 0;     ///< the least force allowed [N]
    double measuring_force_n = 0;       ///< F0 [N]
    double preload_deflection_m = 0;    ///< delta0 [m]
    double deviation_limit_m = 0;       ///< delta0 (1 - F_min/F0), the bound on e it implies [m]
    double verified_min_contact_force_n = 0;  ///< min F along the plan, simulate_contact (nominal probe) [N]
    double position_m = 0;              ///< x of it [m]
    bool lifted_off = false;            ///< the simulation found a free flight
  };
  std::optional<ContactCheck> contact;
  /// With PlanInput::compensation: the plan for the residual, against the uncompensated plan.
  struct CompensationPlan {
    CompensationModel model;
    double residual_factor = 0;               ///< rho = 3 e_f + e_xi [1]
    double deviation_tolerance_m = 0;         ///< (tolerance - floor)/rho: what |e| was planned for [m]
    double residual_bound_m = 0;              ///< rho max|e| + floor of the returned plan [m]
    PlanStatus uncompensated_status = PlanStatus::ok;  ///< the plan without compensation at the same tolerance
    double uncompensated_scan_time_s = std::numeric_limits<double>::quiet_NaN();  ///< its scan time [s]
    double time_saved_s = std::numeric_limits<double>::quiet_NaN();  ///< uncompensated minus compensated [s]
    double speedup = std::numeric_limits<double>::quiet_NaN();       ///< their ratio [1]
  };
  std::optional<CompensationPlan> compensation;
};

/// With status ok (a plan to use), scan_time_s, max_deviation_m and its position, the motion's x_m, t_s,
/// v_m_s, a_m_s2 and e_m, and the segments finite (finite.hpp). An infeasible or not-converged plan
/// keeps NaN by design where it has no value (scan_time_s, the infeasible_* of the other status), as do
/// the compensation's uncompensated figures when that plan is not ok (null in JSON). plan_scan checks
/// its result with it.
void require_finite(const FiniteCheck& check, const PlanResult& r);
/// Plans, verifies and compares. Invalid input throws InputError; infeasible problems are a status.
[[nodiscard]] PlanResult plan_scan(const Probe& p, const Surface& s, const PlanInput& in);

/// The plan as a motion (table_motion over x - x_0), what `simulate --motion plan:FILE` replays.
[[nodiscard]] Motion plan_motion(const PlanResult& r);

/// ---- The planning pass alone, on a given grid (for tests and benchmarks) ----
struct GridProblem {
  std::vector<double> x_m;               ///< knots [m], strictly increasing, >= 2
  std::vector<double> slope;             ///< z'(x_i) [1]
  std::vector<double> curvature_1_m;     ///< z''(x_i) [1/m]
  std::vector<double> tolerance_m;       ///< bound at each knot [m] (tightened tolerance)
  std::vector<double> acceleration_m_s2; ///< |a| bound at each knot [m/s^2] (an interval takes the
                                         ///< smaller of its ends); empty = the limit's a_max everywhere
};
struct GridLimits {
  double max_velocity_m_s = 0.2, min_velocity_m_s = 0, max_acceleration_m_s2 = 0.2;  ///< [m/s], [m/s^2]
  double start_velocity_m_s = 0, end_velocity_m_s = 0;                                ///< [m/s]
  DeviationMeasure measure = DeviationMeasure::form;
  /// threads [1] the pass may use (0 = the hardware's); the plan is the one-thread plan to the bit
  /// whatever the count (a speculative split of both scans, src/plan/topp.cpp). Parts of fewer than
  /// 4096 knots are not split off.
  unsigned threads = 1;
};
/// The outcome of the planning pass on a grid; each value says what to do next.
enum class GridStatus {
  ok,          ///< s and u hold the time-optimal plan on the grid: use them
  infeasible,  ///< the controllable set is empty at fail_index (the limits and the bound there cannot
               ///< be met together): loosen the tolerance or the limits near that knot
};
[[nodiscard]] const char* to_string(GridStatus s);  // "ok", "infeasible"

struct GridPlan {
  GridStatus status = GridStatus::ok;
  std::size_t fail_index = 0;            ///< knot where the controllable set became empty
  std::vector<double> s;                 ///< v^2 at the knots [m^2/s^2]
  std::vector<double> u;                 ///< acceleration on each interval [m/s^2] (N-1 values)
  double time_s = 0;                     ///< sum 2 dx / (v_i + v_{i+1}) [s], summed in the order of the intervals
  std::vector<double> dt_s;              ///< time of each interval, 2 dx_i / (v_i + v_{i+1}) [s] (N-1 values)
  std::size_t recomputed_knots = 0;      ///< knots [1] the split scans computed again from a cut (0 on one
                                         ///< thread and in an incremental replan_on_grid)
  std::size_t computed_knots = 0;        ///< knots [1] whose set or forward step this call computed (both scans)
  /// The knots [changed_from, changed_to) [1] outside which s (and v = sqrt s) is, bit for bit, the one
  /// `out` held before the call: the whole grid after a full pass, none (from = to) when nothing changed.
  std::size_t changed_from = 0, changed_to = 0;
  std::vector<double> k_lo, k_hi;        ///< the controllable sets K_i = [k_lo_i, k_hi_i] [m^2/s^2] (infeasible:
                                         ///< only those above fail_index are set)
};
/// TOPP-RA on the grid with the local model. For `form`, the lag term tau |z'| sqrt(s) is handled
/// conservatively: where it increases |e| by a tangent sqrt(s) <= sqrt(r)/2 + s/(2 sqrt(r)), where it
/// decreases |e| by a chord sqrt(s) >= s/sqrt(S), with r and S placed where the bound binds (exact
/// there; src/plan/topp.cpp). Every plan it returns satisfies the exact nonlinear bound at every
/// knot with the interval's acceleration.
[[nodiscard]] GridPlan plan_on_grid(const Probe& p, const GridProblem& g, const GridLimits& lim);
/// The same into `out`, reusing the storage of its vectors (the planner's rounds: no allocation and no
/// page faults per round).
void plan_on_grid(const Probe& p, const GridProblem& g, const GridLimits& lim, GridPlan& out);
/// The same plan again after a change of tolerance_m at the knots `changed` (strictly increasing
/// indices, else InputError): `out` must hold the plan of a problem that differs from `g` only there
/// (the same probe, limits, knots, slopes, curvatures and accelerations). The result is
/// plan_on_grid(p, g, lim)'s to the bit (status, fail_index, s, u, dt_s, time_s, the sets above
/// fail_index), but only the knots the change reaches are computed: each scan recomputes from a
/// changed knot until its value equals the old one bit for bit (docs/topp.md, "Incremental pass").
/// When `out` holds no feasible plan of N knots, or (threads > 1) the change reaches more knots than
/// a thread's part of the split pass, it runs the full pass.
void replan_on_grid(const Probe& p, const GridProblem& g, const GridLimits& lim, std::span<const std::size_t> changed,
                    GridPlan& out);

/// Static velocity limit at a knot: the largest v with |e_local(v, a = 0)| <= tol for all v' <= v [m/s].
[[nodiscard]] double static_velocity_limit(const Probe& p, DeviationMeasure m, double slope, double curvature_1_m,
                             double tolerance_m);

}  // namespace scanbound

#pragma once
// The steps of plan_scan (src/plan/plan_scan.cpp runs them in this order; include/scanbound/plan.hpp
// lists the method) and the context they share. Internal: not installed, not part of the API.
//   1. planning surface and grid    grid.cpp
//   2. feasibility                  feasibility.cpp
//   3. TOPP pass                    topp.cpp (plan_on_grid, public)
//   4. jerk limit                   jerk_limit.cpp
//   5. verification                 verification.cpp
//   6. tightening and relaxation    tightening.cpp
//   7. baselines, returned motion   baselines.cpp
//   8. binding segments             segments.cpp
#include <atomic>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scanbound/deviation.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace scanbound::plan_steps {

inline constexpr double nan = std::numeric_limits<double>::quiet_NaN();
inline constexpr double inf = std::numeric_limits<double>::infinity();

std::string q_len(double v);  // "0.08 µm"
std::string q_vel(double v);  // "200 mm/s"

// ---- 1. Planning surface and grid (grid.cpp) ----

// What every step reads: the input, the surfaces, the grid and the verification's stepping.
struct PlanContext {
  const Probe& p;
  const PlanInput& in;
  const Surface& given;         // the surface as passed to plan_scan
  Surface surf;                 // planning surface (a sampled profile's mean line)
  Surface vsurf;                // verification surface: what the probe meets (or the mean line, if asked)
  bool sampled = false;         // the given surface is a sampled profile
  VerifyAgainst va = VerifyAgainst::profile;  // what "verified" means, resolved (never automatic)
  double cutoff_m = 0;          // ISO cutoff the planning surface is smoothed at [m]; 0 = none
  std::string reference{};      // what the deviation is measured against, in words
  double x0 = 0, L = 0;         // start [m] and length [m]
  std::vector<double> x{}, g{}, c{};  // grid [m], slope [1], curvature [1/m]
  LocalModel mc{};              // the local model's coefficients (deviation.hpp)
  double Tn = 0;                // natural period 2 pi / w_n [s]
  // Verification stepping of a smoothed sampled profile (verify_with); step_length_m = 0: the
  // engine's default.
  double step_length_m = 0;       // lambda_c / 300 [m]
  double max_curvature_1_m = 0;   // max |z''| over the grid [1/m]
  double max_slope = 0;           // max |z'| over the grid [1]
  double sample_dx_m = 0;         // smallest sample interval [m]
  // A profile verified as samples (raw or tip envelope): the verification steps at the samples
  // (SimulationOptions::step_at_samples), exact for the polyline (verification.cpp).
  bool verify_at_samples = false;
  // While the rounds and the baselines run side by side (plan_scan.cpp plan_in_context): the tasks
  // not yet finished, which share PlanInput.threads (inner_threads); nullptr: none run side by side.
  const std::atomic<unsigned>* open_tasks = nullptr;
};

// The threads a TOPP pass or a verification may use now: PlanInput.threads (0 = the hardware's)
// shared among the open side-by-side tasks, at least 1. Both are the one-thread computation to the
// bit on any count (topp.cpp, docs/stepped_threads.md), so the count changes the time, never a result.
unsigned inner_threads(const PlanContext& cx);

// The context for planning `surface` under `in` (throws InputError naming PlanInput fields).
PlanContext planning_surface_and_grid(const Probe& p, const Surface& surface, const PlanInput& in);

// ---- 2. Feasibility (feasibility.cpp) ----

// Why no plan meets the tolerance: where, the smallest deviation achievable there, in words and as
// remedies. motion_kept: the last motion tried is reported with it (the tightening's floor).
struct Infeasibility {
  double position_m = nan, from_m = nan, to_m = nan;
  double smallest_deviation_m = nan;
  std::string message;
  std::vector<PlanRemedy> remedies;
  bool motion_kept = false;
};

// A step of the profile the deviation is verified against (a jump the indicated height cannot follow).
std::optional<Infeasibility> find_step(const PlanContext& cx);
// A smooth surface whose remainder on this grid exceeds twice the tolerance, but falls as the grid is
// refined: not a step, a grid too coarse (grid_refinement: the knots that resolve it; none when the
// grid is fine enough, or when the remainder does not fall: a step).
struct GridRefinement {
  double position_m = nan;          // the worst interval's middle [m]
  double remainder_m = nan;         // Hermite's remainder of the worst interval on this grid [m]
  double order = nan;               // its observed order in the interval's length [1]
  double grid_points_needed = nan;  // knots whose remainder is about the tolerance [1]
};
std::optional<GridRefinement> grid_refinement(const PlanContext& cx);
// Knots that no velocity in [v_min, v_max] and acceleration in [-a_max, a_max] can satisfy.
std::optional<Infeasibility> find_unreachable_knots(const PlanContext& cx);

// ---- 4. Jerk limit (jerk_limit.cpp) ----

// Velocity table for "a_max and v_max over the flats, the given velocity cap on the features".
std::vector<double> capped_profile(const std::vector<double>& x, std::vector<double> cap2, double a,
                                   const std::vector<double>* a_knot = nullptr);
// Discrete jerk of a velocity table at its interior knots [m/s^3].
std::vector<double> discrete_jerk(const std::vector<double>& x, const std::vector<double>& v);
double max_abs(const std::vector<double>& values);

struct JerkLimited {
  std::vector<double> v;   // velocity at the knots [m/s]
  double window_s = 0;     // T [s]
  double max_jerk = 0;     // max |discrete jerk| [m/s^3]
};
JerkLimited jerk_limited(const std::vector<double>& x, const std::vector<double>& cap2, double vp,
                         double a_max, const std::vector<double>& a_knot, double j_max, bool erode = true);

// ---- 5. Verification (verification.cpp) ----

// 1/8 of the shortest feature (a smoothed profile's cutoff), at most L/8: the tightening's and the
// relaxation's windows reach this far beyond the places they act on [m] (tightening.cpp).
double feature_reach(const PlanContext& cx);

// How the deviation at a knot is read off the verified samples (see VerifyWants::knots).
enum class KnotReading { interpolated, nearest };

// What a verification reduces its samples to, beyond max |e| and where: each in the same single pass
// over the samples as the simulation streams them (nothing of the run's size is held).
struct VerifyWants {
  // The deviation at the knot times of the verified table (verify_table only; the times as
  // fill_motion computes them), read from the samples every dt at t_i:
  //   interpolated: linear between the samples j = floor(t_i/dt) and j + 1 (the TOPP-RA plan);
  //   nearest:      the sample j = round(t_i/dt) (a baseline returned as the plan);
  // j at most the last sample. (The two readings differ by up to dt |de/dt|; one rule for both would
  // change the e_m column a baseline plan writes.)
  std::optional<KnotReading> knots;
  bool exceedance = false;        // Verified::ratio: the tightening's exceedance ratios at the planning knots
  double slack_window_m = -1;     // >= 0: Verified::slack, E_j = max |e_k| over |x_k - x_j| <= w, at cx.x
  double exceed_window_m = -1;    // >= 0: Verified::exceed, the same over the samples with |e_k| > tol (else 0)
  // Verified::feature_worst: per feature (disjoint x spans, increasing), the largest |e_k| > tol among
  // the samples for which it is the nearest feature (the first of equally near ones); 0 = none.
  const std::vector<std::pair<double, double>>* features = nullptr;
};

// Deviation measured along a simulated scan: max |e| and where, and what VerifyWants asked for.
struct Verified {
  double max_abs = 0, position = nan, duration = nan;
  double time_step = nan;          // dt of the verification [s]
  std::vector<double> e_knots;     // VerifyWants::knots: one value per knot, nan without samples
  std::vector<double> ratio;       // VerifyWants::exceedance: r per planning knot (1 where nothing exceeds)
  std::vector<double> slack;       // VerifyWants::slack_window_m
  std::vector<double> exceed;      // VerifyWants::exceed_window_m
  std::vector<double> feature_worst;  // VerifyWants::features
};
Motion table_from(const std::vector<double>& x, const std::vector<double>& v);
// The knot times of a velocity table (v^2 linear in x between knots): t_0 = 0,
// t_{i+1} = t_i + 2 (x_{i+1} - x_i)/(v_i + v_{i+1}) [s].
std::vector<double> knot_times(const std::vector<double>& x, const std::vector<double>& v);
Verified verify_with(const PlanContext& cx, const Motion& m, const VerifyWants& wants = {});
// The same verification for another model of the probe (the robust plan's box, extensions.cpp).
Verified verify_with_probe(const PlanContext& cx, const Probe& q, const Motion& m, const VerifyWants& wants = {});
Verified verify_table(const PlanContext& cx, const std::vector<double>& x, const std::vector<double>& v,
                      const VerifyWants& wants = {});

// ---- 3 to 6. The plan rounds: TOPP pass, jerk limit, verification, tightening (tightening.cpp) ----

// One motion tried: the local factors T_i = f_i tol, the planning problem and its TOPP pass, the
// motion after the jerk limit and its verification.
struct Candidate {
  std::vector<double> f;        // local tightening factors [1]
  GridProblem gp;
  GridPlan plan;                // the TOPP pass for gp (make_motion replans it incrementally)
  std::vector<std::size_t> changed;  // knots whose gp.tolerance_m the last make_motion changed (fewer than N/2) [1]
  std::vector<double> cap2;     // the jerk limiter's caps of the last make_motion [m^2/s^2]
  std::vector<double> v;        // velocity at the knots [m/s]
  double jerk_window_s = 0;     // [s]; 0 = no jerk limit
  Verified ver;
};
struct PlanRounds {
  Candidate best;                          // the motion the rounds ended with
  int iterations = 0;                      // planning + verification rounds
  double min_tightening = 1;               // min f [1]
  bool verified = false;                   // best.ver is within the tolerance
  std::optional<Infeasibility> infeasible; // why the rounds stopped without a plan
};
// Steps 3 to 6 until the motion verifies, max_iterations is reached or the problem is infeasible.
PlanRounds plan_verify_tighten(const PlanContext& cx);
// Relaxation rounds on a verified plan (raises the factors where the deviation has slack).
void relax(const PlanContext& cx, PlanRounds& r);

// ---- 7. Baselines and the returned motion (baselines.cpp) ----

// A baseline's motion verified as the table it returns, with VerifyWants::knots nearest: what
// fastest_verified_motion needs of a baseline that may be returned as the plan, made beforehand
// (the paper strategy's last round is that verification; the constant velocity's is made beside the
// rounds, on a thread of its own), only for a baseline that is ok and within the jerk limit.
struct BaselineTables {
  std::optional<Verified> constant_velocity, paper_strategy;
};

Baseline constant_velocity_baseline(const PlanContext& cx);
// table: the verification of the returned motion as fastest_verified_motion makes it (its rounds then
// read the deviation at the knots too), when the baseline is ok.
Baseline paper_strategy_baseline(const PlanContext& cx, std::optional<Verified>* table = nullptr);
Baseline published_baseline(const PlanContext& cx, const PublishedStrategy& ps);
// The baselines PlanInput asks for (baselines: constant velocity and paper strategy; published), into
// res, computed concurrently on up to PlanInput.threads threads (each baseline is its own task writing
// its own field: the same result as one after the other), with the tables of those that may be returned.
void compute_baselines(const PlanContext& cx, PlanResult& res, BaselineTables& tables);
// The same as tasks, one per baseline, each writing its own field of res and tables (run them in any
// order, on any thread). beside_rounds: the tasks run beside the plan's rounds, so the constant
// velocity's table is verified at once (else, only if fastest_verified_motion needs it).
std::vector<std::function<void()>> baseline_tasks(const PlanContext& cx, PlanResult& res, BaselineTables& tables,
                                                  bool beside_rounds);

// The motion a PlanResult returns: the TOPP-RA plan, or a faster verified baseline.
struct ReturnedMotion {
  const Baseline* baseline = nullptr;  // null: the TOPP-RA plan (PlanRounds::best)
  Verified ver;                        // the baseline's verification as a table (with a baseline)
};
// The fastest verified motion among the plan and the baselines of res (only for a verified plan);
// a table of `tables` is taken instead of verifying that baseline again (the same verification).
ReturnedMotion fastest_verified_motion(const PlanContext& cx, const PlanResult& res, const PlanRounds& r,
                                       const BaselineTables& tables = {});
// The plan's motion from a velocity table: knot times, interval accelerations, discrete jerk.
void fill_motion(PlanResult& res, const std::vector<double>& x, const std::vector<double>& v);

// ---- 8. Binding segments (segments.cpp) ----

// The binding constraint along the returned motion (res.x_m, v_m_s, a_m_s2, jerk_m_s3).
std::vector<PlanSegment> binding_segments(const PlanContext& cx, const PlanResult& res, const PlanRounds& r,
                                          const ReturnedMotion& m);

// ---- The planner without the extensions (plan_scan.cpp), and the extensions' rules (extensions.cpp) ----

// Steps 1 to 8 for the nominal probe; plan_scan (extensions.cpp) adds the robust plan, the contact
// constraint and compensation around it.
PlanResult plan_scan_nominal(const Probe& p, const Surface& surface, const PlanInput& in);
// The rules of PlanInput::uncertainty, min_contact_force_n, compensation (validate calls it).
void validate_extensions(const PlanInput& in);

}  // namespace scanbound::plan_steps

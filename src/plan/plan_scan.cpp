// plan_scan: the pipeline of the steps declared in src/plan/steps.hpp (the method is listed in
// include/scanbound/plan.hpp), the input's rules, the result's one infeasible exit, and the
// vocabulary (to_string) of the plan module.
#include <fmt/format.h>

#include <cmath>
#include <exception>
#include <limits>

#include "detail/parallel.hpp"
#include "plan/steps.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

using namespace plan_steps;

const char* to_string(VerifyAgainst v) {
  switch (v) {
    case VerifyAgainst::automatic: return "automatic";
    case VerifyAgainst::profile: return "profile";
    case VerifyAgainst::tip_envelope: return "tip-envelope";
    case VerifyAgainst::mean_line: return "mean-line";
  }
  return "?";
}

const char* to_string(Binding b) {
  switch (b) {
    case Binding::tolerance: return "tolerance";
    case Binding::velocity: return "velocity";
    case Binding::acceleration: return "acceleration";
    case Binding::jerk: return "jerk";
  }
  return "?";
}

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::ok: return "ok";
    case PlanStatus::infeasible: return "infeasible";
    case PlanStatus::not_converged: return "not_converged";
  }
  return "?";
}

const char* to_string(BaselineStatus s) {
  switch (s) {
    case BaselineStatus::ok: return "ok";
    case BaselineStatus::exceeds: return "exceeds";
    case BaselineStatus::infeasible: return "infeasible";
  }
  return "?";
}

const char* to_string(GridStatus s) {
  switch (s) {
    case GridStatus::ok: return "ok";
    case GridStatus::infeasible: return "infeasible";
  }
  return "?";
}

const char* to_string(PlanRemedy r) {
  switch (r) {
    case PlanRemedy::raise_tolerance: return "raise_tolerance";
    case PlanRemedy::lower_min_velocity: return "lower_min_velocity";
    case PlanRemedy::lower_start_velocity: return "lower_start_velocity";
    case PlanRemedy::lower_end_velocity: return "lower_end_velocity";
    case PlanRemedy::raise_max_acceleration: return "raise_max_acceleration";
    case PlanRemedy::raise_max_iterations: return "raise_max_iterations";
    case PlanRemedy::give_tip_radius: return "give_tip_radius";
  }
  return "?";
}

PublishedStrategy paper_arc_published_strategy() { return PublishedStrategy{}; }

unsigned plan_steps::inner_threads(const PlanContext& cx) {
  const unsigned t = detail::thread_count(cx.in.threads, std::numeric_limits<std::size_t>::max());
  const unsigned open = cx.open_tasks ? std::max(1u, cx.open_tasks->load()) : 1u;
  return std::max(1u, t / open);
}

namespace {

void require_finite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw InputError(field, format_value(v), "must be a finite number");
}

void validate_velocities(const PlanInput& in) {
  require_finite(in.max_velocity_m_s, "PlanInput.max_velocity_m_s");
  if (!(in.max_velocity_m_s > 0)) throw InputError("PlanInput.max_velocity_m_s", format_value(in.max_velocity_m_s), "must be > 0");
  require_finite(in.min_velocity_m_s, "PlanInput.min_velocity_m_s");
  if (!(in.min_velocity_m_s >= 0)) throw InputError("PlanInput.min_velocity_m_s", format_value(in.min_velocity_m_s), "must be >= 0");
  if (in.max_velocity_m_s < in.min_velocity_m_s)
    throw InputError("PlanInput.max_velocity_m_s", q_vel(in.max_velocity_m_s),
                     fmt::format("must be >= the minimum velocity {}", q_vel(in.min_velocity_m_s)));
  for (auto [v, field] : {std::pair{in.start_velocity_m_s, "PlanInput.start_velocity_m_s"},
                          std::pair{in.end_velocity_m_s, "PlanInput.end_velocity_m_s"}}) {
    require_finite(v, field);
    if (!(v >= 0)) throw InputError(field, format_value(v), "must be >= 0");
    if (v > in.max_velocity_m_s)
      throw InputError(field, q_vel(v), fmt::format("must not exceed the maximum velocity {}", q_vel(in.max_velocity_m_s)));
  }
}

void validate_verification(const PlanInput& in) {
  if (in.cutoff_m) {
    require_finite(*in.cutoff_m, "PlanInput.cutoff_m");
    if (!(*in.cutoff_m >= 0))
      throw InputError("PlanInput.cutoff_m", format_value(*in.cutoff_m), "must be >= 0 (0 for no smoothing; no value for the default)");
  }
  if (in.tip_radius_m) {
    require_finite(*in.tip_radius_m, "PlanInput.tip_radius_m");
    if (!(*in.tip_radius_m > 0))
      throw InputError("PlanInput.tip_radius_m", format_value(*in.tip_radius_m),
                       "must be > 0 (the stylus tip's radius, e.g. 1.5mm); no value for a point tip");
  }
  if (in.verify_against == VerifyAgainst::tip_envelope && !in.tip_radius_m)
    throw InputError("PlanInput.verify_against", "tip-envelope",
                     "needs the stylus tip's radius: give PlanInput.tip_radius_m (e.g. 1.5mm) or tip_radius in the probe file");
  if (in.verify_against == VerifyAgainst::mean_line && in.tip_radius_m)
    throw InputError("PlanInput.verify_against", "mean-line",
                     "does not use the tip radius: drop PlanInput.tip_radius_m, or verify against tip-envelope (the "
                     "default with a tip radius)");
}

}  // namespace

void validate(const PlanInput& in) {
  require_finite(in.tolerance_m, "PlanInput.tolerance_m");
  if (!(in.tolerance_m > 0))
    throw InputError("PlanInput.tolerance_m", format_value(in.tolerance_m), "must be > 0 (a deviation bound, e.g. 0.08um)");
  validate_velocities(in);
  require_finite(in.max_acceleration_m_s2, "PlanInput.max_acceleration_m_s2");
  if (!(in.max_acceleration_m_s2 > 0))
    throw InputError("PlanInput.max_acceleration_m_s2", format_value(in.max_acceleration_m_s2), "must be > 0");
  if (in.max_jerk_m_s3) {
    require_finite(*in.max_jerk_m_s3, "PlanInput.max_jerk_m_s3");
    if (!(*in.max_jerk_m_s3 > 0))
      throw InputError("PlanInput.max_jerk_m_s3", format_value(*in.max_jerk_m_s3), "must be > 0 (no value for no jerk limit)");
    if (in.start_velocity_m_s > 0 || in.end_velocity_m_s > 0)
      throw InputError("PlanInput.max_jerk_m_s3", format_quantity(*in.max_jerk_m_s3, Quantity::jerk),
                       "is planned for scans from rest to rest: give PlanInput.start_velocity_m_s 0 and "
                       "PlanInput.end_velocity_m_s 0, or drop PlanInput.max_jerk_m_s3");
  }
  if (in.measure == DeviationMeasure::amplitude)
    throw InputError("PlanInput.measure", "amplitude", "cannot be planned for: use form (default) or form-lag");
  validate_verification(in);
  if (in.length_m) {
    require_finite(*in.length_m, "PlanInput.length_m");
    if (!(*in.length_m > 0))
      throw InputError("PlanInput.length_m", format_value(*in.length_m), "must be > 0 (no value for the surface's length)");
  }
  if (in.grid_points && *in.grid_points < 2)
    throw InputError("PlanInput.grid_points", std::to_string(*in.grid_points), "must be >= 2 (no value for automatic)");
  if (in.verification_block_samples && *in.verification_block_samples == 0)
    throw InputError("PlanInput.verification_block_samples", "0", "must be at least 1 sample (no value for the engine's group)");
  if (in.max_iterations < 1)
    throw InputError("PlanInput.max_iterations", std::to_string(in.max_iterations), "must be >= 1");
  validate_extensions(in);
}

Motion plan_motion(const PlanResult& r) {
  if (r.x_m.size() < 2) throw InputError("PlanResult.x_m", r.message, "holds no motion (the plan is not feasible)");
  return table_from(r.x_m, r.v_m_s);
}

namespace {

// What the result says before any planning: the input echoed, the surfaces and what is verified.
PlanResult described(const PlanContext& cx) {
  PlanResult res;
  res.tolerance_m = cx.in.tolerance_m;
  res.measure = cx.in.measure;
  res.cutoff_m = cx.cutoff_m;
  res.verified_against = cx.va;
  res.tip_radius_m = cx.va == VerifyAgainst::tip_envelope ? *cx.in.tip_radius_m : 0.0;
  res.reference = cx.reference;
  res.surface = cx.surf;
  res.verification_surface = cx.vsurf;
  return res;
}

// The one infeasible exit: where, the smallest deviation achievable there, the message and the
// remedies; the motion (if one was kept: the tightening's floor) stays for comparison.
PlanResult infeasible_result(PlanResult res, const Infeasibility& why) {
  res.status = PlanStatus::infeasible;
  res.infeasible_position_m = why.position_m;
  res.infeasible_from_m = why.from_m;
  res.infeasible_to_m = why.to_m;
  res.smallest_deviation_m = why.smallest_deviation_m;
  res.message = why.message;
  res.remedies = why.remedies;
  return res;
}

// The returned motion into the result: its table, the verified deviation at its knots and overall.
void write_motion(const PlanContext& cx, PlanResult& res, const PlanRounds& r, const ReturnedMotion& m) {
  if (m.baseline) {
    fill_motion(res, m.baseline->x_m, m.baseline->v_m_s);
  } else {
    fill_motion(res, cx.x, r.best.v);
  }
  // The deviation at the knots, read in the verification's stream (VerifyWants::knots: the
  // TOPP-RA plan's interpolated, a baseline's at the nearest sample).
  const Verified& ver = m.baseline ? m.ver : r.best.ver;
  res.e_m = ver.e_knots;
  if (res.e_m.size() != res.x_m.size()) res.e_m.assign(res.x_m.size(), nan);
  res.verification_time_step_s = ver.time_step;
  res.verification_at_samples = cx.verify_at_samples;  // verify_motion's SimulationOptions::step_at_samples
  res.scan_time_s = ver.duration;
  res.max_deviation_m = ver.max_abs;
  res.max_deviation_position_m = ver.position;
}

// Status and message of a feasible result: verified (by the plan or a faster baseline), or not
// converged within max_iterations.
void conclude(const PlanContext& cx, PlanResult& res, const PlanRounds& r, const ReturnedMotion& m) {
  const double tol = cx.in.tolerance_m;
  if (!r.verified) {
    res.status = PlanStatus::not_converged;
    res.remedies = {PlanRemedy::raise_max_iterations, PlanRemedy::raise_tolerance};
    res.message = fmt::format(
        "not converged: after {} iterations the simulated deviation is {} at x = {}, above the tolerance "
        "{}; raise PlanInput.max_iterations or the tolerance", res.iterations, q_len(res.max_deviation_m),
        q_len(res.max_deviation_position_m), q_len(tol));
  } else if (m.baseline) {
    const bool constant = res.constant_velocity && m.baseline == &*res.constant_velocity;
    res.plan_source = constant ? "constant velocity" : "paper's strategy";
    res.message = fmt::format("verified: max deviation {} <= tolerance {}; the returned plan is the {} motion ({}), "
                              "faster than the tightened TOPP-RA plan ({}) on this profile",
                              q_len(res.max_deviation_m), q_len(tol), res.plan_source,
                              format_quantity(res.scan_time_s, Quantity::time),
                              format_quantity(r.best.ver.duration, Quantity::time));
  } else {
    res.message = fmt::format("verified: max deviation {} <= tolerance {} after {} iteration{}", q_len(res.max_deviation_m),
                              q_len(tol), res.iterations, res.iterations == 1 ? "" : "s");
  }
}

// Jerk: the limiter (jerk_limited) bounds the discrete jerk of the plan (the constant-velocity
// baseline ramps by the S-curve; the paper strategy is not jerk-limited). The result's jerk is
// checked and a violation reported, never hidden.
void check_jerk(const PlanInput& in, PlanResult& res) {
  if (!in.max_jerk_m_s3 || res.status != PlanStatus::ok) return;
  const double limit = *in.max_jerk_m_s3;
  double jmax = 0, at = nan;
  for (std::size_t i = 0; i < res.jerk_m_s3.size(); ++i)
    if (std::fabs(res.jerk_m_s3[i]) > jmax) {
      jmax = std::fabs(res.jerk_m_s3[i]);
      at = res.x_m[i];
    }
  if (jmax > limit * (1 + 1e-9)) {
    res.status = PlanStatus::not_converged;
    res.message = fmt::format("jerk limit not met: the plan's discrete jerk reaches {} at x = {} (limit {})",
                              format_quantity(jmax, Quantity::jerk), q_len(at), format_quantity(limit, Quantity::jerk));
  } else {
    res.message += fmt::format("; discrete jerk <= {} (limit {}, averaging window {})", format_quantity(jmax, Quantity::jerk),
                               format_quantity(limit, Quantity::jerk), format_quantity(res.jerk_window_s, Quantity::time));
  }
}


// Steps 2 to 8 on the context of step 1.
PlanResult plan_in_context(PlanContext& cx) {
  const PlanInput& in = cx.in;
  // Progress at the ends of the steps, by their usual shares of the time (the rounds' verifications
  // and the baselines' dominate).
  double reported = 0;  // the fractions reported only rise (the parallel part reports its own)
  auto progress = [&](double f) {
    if (in.progress && f > reported) in.progress(reported = f);
  };
  progress(0.1);
  PlanResult res = described(cx);
  std::optional<Infeasibility> why = find_step(cx);                    // 2
  if (!why) why = find_unreachable_knots(cx);
  PlanRounds rounds;
  auto run_rounds = [&] {
    rounds = plan_verify_tighten(cx);                                  // 3-6
    if (rounds.verified) relax(cx, rounds);                            // 6
  };
  bool baselines_done = false;
  BaselineTables tables;  // the baselines' motions verified as tables (fastest_verified_motion)
  if (!why) {
    // The rounds and the baselines (7) are independent: on two or more threads they run side by side,
    // the baselines into a result of their own, taken only when a motion is reported (an error of
    // theirs is raised only then, as when they ran after the rounds); the same result as in turn.
    PlanResult side;
    BaselineTables side_tables;
    const bool beside = in.baselines && detail::thread_count(in.threads, 2) > 1;
    const std::vector<std::function<void()>> tasks = baseline_tasks(cx, side, side_tables, beside);
    if (!tasks.empty() && detail::thread_count(in.threads, tasks.size() + 1) > 1) {
      std::vector<std::exception_ptr> errors(tasks.size());
      // The tasks share the threads: while r of them are open each TOPP pass and verification takes
      // threads / r of them (inner_threads), so the passes do not crowd the cores while the baselines
      // run, and the last task left (the rounds, on a long profile) gets them all.
      std::atomic<unsigned> open{static_cast<unsigned>(tasks.size() + 1)};
      cx.open_tasks = &open;
      detail::parallel_for(
          tasks.size() + 1, in.threads,
          [&](std::size_t i) {
            struct Close {
              std::atomic<unsigned>& n;
              ~Close() { n.fetch_sub(1); }
            } close{open};
            if (i == 0) return run_rounds();
            try {
              tasks[i - 1]();
            } catch (...) {
              errors[i - 1] = std::current_exception();
            }
          },
          [&](double f) { progress(0.1 + 0.8 * f); });
      cx.open_tasks = nullptr;
      if (!rounds.infeasible || rounds.infeasible->motion_kept) {
        for (const auto& e : errors)
          if (e) std::rethrow_exception(e);
        res.constant_velocity = std::move(side.constant_velocity);
        res.paper_strategy = std::move(side.paper_strategy);
        res.paper_as_published = std::move(side.paper_as_published);
        tables = std::move(side_tables);
        baselines_done = true;
      }
    } else {
      run_rounds();
    }
    why = rounds.infeasible;
    res.iterations = rounds.iterations;
    res.min_tightening = rounds.min_tightening;
    res.jerk_window_s = rounds.best.jerk_window_s;
  }
  progress(0.5);
  // A motion to report (a plan, or the last one tried when the tightening reached its floor): the
  // baselines to compare it with, the fastest verified motion returned, its binding constraints.
  ReturnedMotion returned;
  if (!why || why->motion_kept) {
    if (!baselines_done) compute_baselines(cx, res, tables);           // 7
    progress(0.9);
    returned = fastest_verified_motion(cx, res, rounds, tables);
    write_motion(cx, res, rounds, returned);
    res.segments = binding_segments(cx, res, rounds, returned);       // 8
  }
  if (why) return infeasible_result(std::move(res), *why);  // the one infeasible exit
  conclude(cx, res, rounds, returned);
  check_jerk(in, res);
  progress(1.0);
  return res;
}

// A grid too coarse for a smooth surface at this tolerance (grid_refinement, feasibility.cpp) is
// refined, automatically, when the grid is automatic and the finer one fits the work limits (and the
// automatic grid's 400001 knots), at most three times; otherwise the result says which grid would
// resolve it.
std::optional<std::size_t> refined_grid(const PlanContext& cx, const GridRefinement& g, bool automatic, std::string& why_not) {
  constexpr double kBytesPerKnot = 256, kMaxAutomatic = 400001;  // grid.cpp bounded_work, grid
  const double fits = std::min(kMaxAutomatic, std::floor(cx.in.limits.max_memory_bytes / kBytesPerKnot));
  const double n = std::max(std::ceil(g.grid_points_needed), 1.5 * static_cast<double>(cx.x.size()));
  const std::string resolve = fmt::format(
      "the surface is continuous at x = {} (the remainder of Hermite's rule there, {}, falls as the interval shrinks, at "
      "order {:.2g}: not a step) but the grid of {} knots is too coarse for the tolerance {}; about {:.0f} knots resolve it",
      q_len(g.position_m), q_len(g.remainder_m), g.order, cx.x.size(), q_len(cx.in.tolerance_m), n);
  if (!automatic) {
    why_not = "infeasible on this grid: " + resolve + fmt::format(": give PlanInput.grid_points >= {:.0f} (or none, for the "
                                                                  "automatic grid, refined as needed)", n);
    return std::nullopt;
  }
  if (n > fits) {
    why_not = "infeasible on the finest grid the work limits allow: " + resolve + fmt::format(
        ", more than {:.0f} (the automatic grid's most, and PlanInput.limits.max_memory_bytes at 256 bytes per knot): raise "
        "PlanInput.tolerance_m or shorten PlanInput.length_m", fits);
    return std::nullopt;
  }
  return static_cast<std::size_t>(n);
}

// Steps 1 to 8 with the grid refinement of step 1: `automatic` the grid is the planner's choice,
// `coarsest` the automatic grid's knots before any refinement (0: none yet).
PlanResult plan_refined(const Probe& p, const Surface& surface, const PlanInput& in, bool automatic, std::size_t coarsest,
                        int refinements) {
  PlanContext cx = planning_surface_and_grid(p, surface, in);  // 1
  if (const auto g = grid_refinement(cx); g && refinements < 3) {
    std::string why_not;
    if (const auto n = refined_grid(cx, *g, automatic, why_not)) {
      PlanInput fine = in;
      fine.grid_points = *n;
      return plan_refined(p, surface, fine, automatic, coarsest ? coarsest : cx.x.size(), refinements + 1);
    }
    Infeasibility coarse;
    coarse.position_m = coarse.from_m = coarse.to_m = g->position_m;
    coarse.smallest_deviation_m = g->remainder_m / 2;
    coarse.message = why_not;
    if (automatic) coarse.remedies = {PlanRemedy::raise_tolerance};
    return infeasible_result(described(cx), coarse);
  }
  PlanResult res = plan_in_context(cx);
  if (refinements > 0)
    res.message += fmt::format(" (planned on {} knots: the automatic grid of {} did not resolve the surface to the tolerance)",
                               cx.x.size(), coarsest);
  return res;
}

}  // namespace

// The plan without issue 14's extensions (extensions.cpp plan_scan adds them around it).
PlanResult plan_steps::plan_scan_nominal(const Probe& p, const Surface& surface, const PlanInput& in) {
  validate(p);
  validate(in);
  return plan_refined(p, surface, in, !in.grid_points.has_value(), 0, 0);
}

}  // namespace scanbound

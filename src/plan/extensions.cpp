// plan_scan with its extensions (issue 14): the robust plan over a model box, the least contact force
// as a further bound, and planning for the residual after compensation. Each wraps the nominal
// pipeline (plan_scan_nominal, plan_scan.cpp); the derivations are in docs/bounds.md ("The robust
// plan"), docs/liftoff.md ("plan --min-contact-force") and docs/compensation.md ("Planning for the residual").
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "plan/steps.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

using namespace plan_steps;

double compensation_residual_factor(const CompensationModel& c) {
  // G(S) = -e_f (1 + S/(S + 2 xi)) + e_xi 2 xi/(S + 2 xi) (PlanInput docs, docs/compensation.md):
  // ||delta||_1 = 1, ||S/(S + 2 xi)||_1 = ||delta - 2 xi w_n e^{-2 xi w_n t}||_1 = 2, ||2 xi/(S + 2 xi)||_1 = 1,
  // so ||g||_1 <= 3 e_f + e_xi.
  return 3 * c.natural_frequency_error + c.damping_ratio_error;
}

CompensationModel compensation_model_from_box(const Probe& p, const ParameterBox& box, double floor_m) {
  const double fn = p.natural_frequency_rad_s / (2 * std::numbers::pi), xi = p.damping_ratio;
  CompensationModel c;
  c.natural_frequency_error = std::max(box.natural_frequency_hi_hz - fn, fn - box.natural_frequency_lo_hz) / fn;
  c.damping_ratio_error = std::max(box.damping_ratio_hi - xi, xi - box.damping_ratio_lo) / xi;
  c.floor_m = floor_m;
  return c;
}

namespace plan_steps {

void validate_extensions(const PlanInput& in) {
  if (in.uncertainty) {
    const ParameterBox& b = *in.uncertainty;
    if (!(b.natural_frequency_lo_hz > 0) || !(b.natural_frequency_hi_hz >= b.natural_frequency_lo_hz) ||
        !(b.damping_ratio_lo > 0) || !(b.damping_ratio_hi >= b.damping_ratio_lo) || !std::isfinite(b.natural_frequency_hi_hz) ||
        !std::isfinite(b.damping_ratio_hi))
      throw InputError("PlanInput.uncertainty",
                       fmt::format("f_n [{}, {}] Hz, xi [{}, {}]", format_value(b.natural_frequency_lo_hz),
                                   format_value(b.natural_frequency_hi_hz), format_value(b.damping_ratio_lo),
                                   format_value(b.damping_ratio_hi)),
                       "must be a box with 0 < lo <= hi for both (uncertainty_box)");
  }
  if (in.min_contact_force_n && !(*in.min_contact_force_n >= 0 && std::isfinite(*in.min_contact_force_n)))
    throw InputError("PlanInput.min_contact_force_n", format_value(*in.min_contact_force_n), "must be a force >= 0, e.g. 0.05N");
  if (in.compensation) {
    const CompensationModel& c = *in.compensation;
    for (auto [v, field] : {std::pair{c.natural_frequency_error, "PlanInput.compensation.natural_frequency_error"},
                            std::pair{c.damping_ratio_error, "PlanInput.compensation.damping_ratio_error"},
                            std::pair{c.floor_m, "PlanInput.compensation.floor_m"}})
      if (!(v >= 0) || !std::isfinite(v)) throw InputError(field, format_value(v), "must be finite and >= 0");
    if (!(compensation_residual_factor(c) > 0))
      throw InputError("PlanInput.compensation", "no model error",
                       "needs a model error > 0 (natural_frequency_error, damping_ratio_error): an exact model has no "
                       "first-order residual to plan for");
    if (!(in.tolerance_m > c.floor_m))
      throw InputError("PlanInput.tolerance_m", q_len(in.tolerance_m),
                       fmt::format("must exceed the compensation's floor {} (its noise band): nothing is left for the deviation",
                                   q_len(c.floor_m)));
  }
}

}  // namespace plan_steps

namespace {

// The bound on |e| that the contact force implies: F = F0 (1 - e/delta0) >= F_min  <=>  e <= delta0 (1 - F_min/F0).
PlanResult::ContactCheck contact_limit(const Probe& p, double min_force) {
  const ContactModel cm = contact_model(p);
  if (!(min_force < cm.measuring_force_n))
    throw InputError("PlanInput.min_contact_force_n", format_quantity(min_force, Quantity::force),
                     fmt::format("must be below the probe's measuring force F0 = {}", format_quantity(cm.measuring_force_n, Quantity::force)));
  PlanResult::ContactCheck c;
  c.min_contact_force_n = min_force;
  c.measuring_force_n = cm.measuring_force_n;
  c.preload_deflection_m = cm.preload_deflection_m;
  c.deviation_limit_m = cm.preload_deflection_m * (1 - min_force / cm.measuring_force_n);
  return c;
}

// The robust plan: the nominal plan at a tolerance T' <= T, verified over the box by the planner's own
// verification (verify_with_probe) at the models of maximise_over_box; while the worst exceeds T, T' is
// lowered by the ratio (T' <- 0.98 T' T / worst) and the plan made again. Each round verifies the 3 x 3
// grid of the box (corners, edge midpoints, centre); the round that passes is searched further (a 5 x 5
// grid and one refinement pass), and lowered again if that search finds more.
PlanResult robust_plan(const Probe& p, const Surface& s, PlanInput q, const ParameterBox& box) {
  const double T = q.tolerance_m;
  PlanResult r;
  PlanResult::RobustCheck rc;
  rc.box = box;
  constexpr int max_rounds = 8;
  for (int round = 1; round <= max_rounds; ++round) {
    r = plan_scan_nominal(p, s, q);
    rc.rounds = round;
    rc.planned_tolerance_m = q.tolerance_m;
    if (r.status != PlanStatus::ok) break;
    const PlanContext cx = planning_surface_and_grid(p, s, q);
    const Motion m = plan_motion(r);
    auto worst_at = [&](double fn, double xi) { return verify_with_probe(cx, probe_at(p, fn, xi), m).max_abs; };
    BoxMaximum mx = maximise_over_box(box, worst_at, BoxSearch{3, 0, 3, 0});
    if (mx.value <= T) mx = maximise_over_box(box, worst_at, BoxSearch{5, 1, 5, 12});
    rc.max_deviation_m = mx.value;
    rc.natural_frequency_hz = mx.natural_frequency_hz;
    rc.damping_ratio = mx.damping_ratio;
    rc.at_corner = mx.at_corner;
    rc.models = mx.evaluations;
    if (mx.value <= T) break;
    q.tolerance_m *= 0.98 * T / mx.value;
  }
  r.tolerance_m = T;
  if (r.status == PlanStatus::ok && !(rc.max_deviation_m <= T)) {
    r.status = PlanStatus::not_converged;
    r.remedies = {PlanRemedy::raise_tolerance};
    r.message = fmt::format("not converged over the model box: after {} rounds the worst model (f_n = {:.6g} Hz, xi = {:.4g}) "
                            "deviates {}, above the tolerance {}; raise PlanInput.tolerance_m or narrow PlanInput.uncertainty",
                            rc.rounds, rc.natural_frequency_hz, rc.damping_ratio, q_len(rc.max_deviation_m), q_len(T));
  } else if (r.status == PlanStatus::ok) {
    r.message = fmt::format("verified over the model box: worst max deviation {} <= tolerance {} (worst model f_n = {:.6g} Hz, "
                            "xi = {:.4g}; nominal {}; planned for {} in {} round{})",
                            q_len(rc.max_deviation_m), q_len(T), rc.natural_frequency_hz, rc.damping_ratio,
                            q_len(r.max_deviation_m), q_len(rc.planned_tolerance_m), rc.rounds, rc.rounds == 1 ? "" : "s");
  }
  r.robust = rc;
  return r;
}

// The plan for a bound T on |e|: robust over the box when one is given, else nominal.
PlanResult plan_for(const Probe& p, const Surface& s, PlanInput q, double T) {
  q.tolerance_m = T;
  const std::optional<ParameterBox> box = q.uncertainty;
  q.uncertainty.reset();
  q.min_contact_force_n.reset();
  q.compensation.reset();
  return box ? robust_plan(p, s, q, *box) : plan_scan_nominal(p, s, q);
}

// The contact check of a plan: simulate_contact on the surface it was verified against.
void check_contact(const Probe& p, PlanResult& r, PlanResult::ContactCheck c) {
  if (r.x_m.size() >= 2) {
    ContactOptions opt;
    opt.keep_series = false;
    opt.length_m = r.x_m.back() - r.x_m.front();
    const ContactResult cr = simulate_contact(p, contact_model(p), r.verification_surface, plan_motion(r), opt);
    c.verified_min_contact_force_n = cr.min_contact_force_n;
    c.position_m = cr.min_force_position_m;
    c.lifted_off = cr.status == ContactStatus::lifted_off;
    if (r.status == PlanStatus::ok && (c.lifted_off || cr.min_contact_force_n < c.min_contact_force_n * (1 - 1e-9))) {
      r.status = PlanStatus::not_converged;
      r.remedies = {PlanRemedy::raise_tolerance};
      r.message = fmt::format("contact force not met: the simulated contact force reaches {} at x = {} (least allowed {})",
                              format_quantity(cr.min_contact_force_n, Quantity::force), q_len(cr.min_force_position_m),
                              format_quantity(c.min_contact_force_n, Quantity::force));
    }
  }
  if (r.status == PlanStatus::ok)
    r.message += fmt::format("; contact force >= {} (least {} at x = {}, from the bound e <= {})",
                             format_quantity(c.min_contact_force_n, Quantity::force),
                             format_quantity(c.verified_min_contact_force_n, Quantity::force), q_len(c.position_m),
                             q_len(c.deviation_limit_m));
  r.contact = c;
}

}  // namespace

namespace {
PlanResult plan_with_extensions(const Probe& p, const Surface& surface, const PlanInput& in) {
  validate(p);
  validate(in);
  if (!in.uncertainty && !in.min_contact_force_n && !in.compensation) return plan_scan_nominal(p, surface, in);
  // 1. The bound on |e|: the tolerance, or what compensation leaves of it; and the contact force's bound.
  const double T = in.tolerance_m;
  double Te = T;
  PlanResult::CompensationPlan cp;
  if (in.compensation) {
    cp.model = *in.compensation;
    cp.residual_factor = compensation_residual_factor(cp.model);
    cp.deviation_tolerance_m = (T - cp.model.floor_m) / cp.residual_factor;
    Te = cp.deviation_tolerance_m;
  }
  std::optional<PlanResult::ContactCheck> contact;
  if (in.min_contact_force_n) {
    contact = contact_limit(p, *in.min_contact_force_n);
    Te = std::min(Te, contact->deviation_limit_m);
  }
  // 2. The plan (robust over the box if asked), 3. its contact check.
  PlanResult r = plan_for(p, surface, in, Te);
  if (contact) check_contact(p, r, *contact);
  // 4. Compensation: the residual bound, and the plan without compensation at the same tolerance.
  if (in.compensation) {
    if (r.status == PlanStatus::ok) {
      cp.residual_bound_m = cp.residual_factor * (r.robust ? r.robust->max_deviation_m : r.max_deviation_m) + cp.model.floor_m;
      r.message += fmt::format("; compensated: residual <= {} x {} + {} = {} <= tolerance {}", cp.residual_factor,
                               q_len(r.robust ? r.robust->max_deviation_m : r.max_deviation_m), q_len(cp.model.floor_m),
                               q_len(cp.residual_bound_m), q_len(T));
    }
    PlanInput plain = in;
    plain.compensation.reset();
    PlanResult u = plan_for(p, surface, plain, std::min(T, contact ? contact->deviation_limit_m : T));
    if (contact) check_contact(p, u, *contact);
    cp.uncompensated_status = u.status;
    cp.uncompensated_scan_time_s = u.status == PlanStatus::ok ? u.scan_time_s : nan;
    if (r.status == PlanStatus::ok && u.status == PlanStatus::ok) {
      cp.time_saved_s = u.scan_time_s - r.scan_time_s;
      cp.speedup = u.scan_time_s / r.scan_time_s;
    }
    r.compensation = cp;
  }
  r.tolerance_m = Te;  // what the verified max |e| is held to
  return r;
}
}  // namespace

PlanResult plan_scan(const Probe& p, const Surface& surface, const PlanInput& in) {
  PlanResult r = plan_with_extensions(p, surface, in);
  require_finite(FiniteCheck("PlanResult",
                             [&] {
                               return fmt::format("the surface {} at PlanInput.tolerance_m = {} (probe {})",
                                                  surface.description(), q_len(in.tolerance_m), p.name);
                             }),
                 r);
  return r;
}

void require_finite(const FiniteCheck& check, const PlanResult& r) {
  if (r.status != PlanStatus::ok) return;
  check("scan_time_s", r.scan_time_s)("max_deviation_m", r.max_deviation_m)("max_deviation_position_m",
                                                                            r.max_deviation_position_m);
  check.series("x_m", r.x_m)
      .series("t_s", r.t_s)
      .series("v_m_s", r.v_m_s)
      .series("a_m_s2", r.a_m_s2)
      .series("e_m", r.e_m);
  for (std::size_t i = 0; i < r.segments.size(); ++i)
    if (!all_finite({r.segments[i].from_m, r.segments[i].to_m, r.segments[i].max_velocity_m_s}))
      check.nested(fmt::format("segments[{}]", i))("from_m", r.segments[i].from_m)("to_m", r.segments[i].to_m)(
          "max_velocity_m_s", r.segments[i].max_velocity_m_s);
}

}  // namespace scanbound

// Step 8 of plan_scan: the binding constraint along the returned motion, as segments.
#include <algorithm>
#include <cmath>

#include "plan/steps.hpp"

namespace scanbound::plan_steps {

namespace {

// Binding constraint of each interval: the constraint with the smallest relative slack
//   tolerance: 1 - |e_local|/T at either end,  acceleration: 1 - |u|/a_max,
//   velocity: 1 - v/v_max (or v/v_min - 1 at the minimum) at either end,
//   jerk (with a limit): where the jerk limiter held the plan below the planning pass's profile
//   s_free (by more than 0.2 % in v^2 at either end), or |j| >= 95 % of j_max.
std::vector<PlanSegment> plan_segments(const PlanContext& cx, const std::vector<double>& s,
                                          const std::vector<double>& u, const std::vector<double>& T,
                                          const std::vector<double>& jerk, const std::vector<double>& s_free) {
  const auto& in = cx.in;
  std::vector<PlanSegment> segs;
  const double smax = in.max_velocity_m_s * in.max_velocity_m_s;
  for (std::size_t i = 0; i + 1 < cx.x.size(); ++i) {
    double slack_tol = inf;
    for (std::size_t p : {i, i + 1}) {
      const double e = local_deviation(cx.p, in.measure, cx.g[p], cx.c[p], std::sqrt(s[p]), u[i]);
      slack_tol = std::min(slack_tol, 1 - std::fabs(e) / T[p]);
    }
    const double slack_acc = 1 - std::fabs(u[i]) / in.max_acceleration_m_s2;
    double slack_vel = 1 - std::max(s[i], s[i + 1]) / smax;
    if (in.min_velocity_m_s > 0) {
      const double vm2 = in.min_velocity_m_s * in.min_velocity_m_s;
      slack_vel = std::min(slack_vel, std::min(s[i], s[i + 1]) / vm2 - 1 < 0 ? inf : std::min(s[i], s[i + 1]) / vm2 - 1);
    }
    bool jerk_active = false;
    if (in.max_jerk_m_s3) {
      jerk_active = std::max(std::fabs(jerk[i]), std::fabs(jerk[i + 1])) >= 0.95 * *in.max_jerk_m_s3;
      if (!s_free.empty())
        jerk_active |= s[i] < s_free[i] * (1 - 2e-3) || s[i + 1] < s_free[i + 1] * (1 - 2e-3);
    }
    // Active constraints (slack below 1e-3), in the order tolerance, jerk, acceleration, velocity;
    // an interval with none active (e.g. where the acceleration changes sign between knots) keeps
    // the binding of the interval before it.
    constexpr double active = 1e-3;
    Binding bnd = segs.empty() ? Binding::acceleration : segs.back().binding;
    if (slack_tol < active) bnd = Binding::tolerance;
    else if (jerk_active) bnd = Binding::jerk;
    else if (slack_acc < active) bnd = Binding::acceleration;
    else if (slack_vel < active) bnd = Binding::velocity;
    const double vmaxseg = std::sqrt(std::max(s[i], s[i + 1]));
    if (!segs.empty() && segs.back().binding == bnd) {
      segs.back().to_m = cx.x[i + 1];
      segs.back().max_velocity_m_s = std::max(segs.back().max_velocity_m_s, vmaxseg);
    } else {
      segs.push_back({cx.x[i], cx.x[i + 1], vmaxseg, bnd});
    }
  }
  return segs;
}

// A baseline returned as the plan has no planning pass to compare with: an interval is bound by
// the acceleration where it accelerates, by the velocity at v_max, else by the tolerance (the
// baselines' velocities are chosen by the verified deviation).
std::vector<PlanSegment> baseline_segments(const PlanInput& in, const PlanResult& res) {
  std::vector<PlanSegment> segs;
  const auto& x = res.x_m;
  const auto& v = res.v_m_s;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const Binding bd = std::fabs(res.a_m_s2[i]) > 0 ? Binding::acceleration
                       : v[i] >= in.max_velocity_m_s * (1 - 1e-9) ? Binding::velocity : Binding::tolerance;
    if (!segs.empty() && segs.back().binding == bd) {
      segs.back().to_m = x[i + 1];
      segs.back().max_velocity_m_s = std::max(segs.back().max_velocity_m_s, std::max(v[i], v[i + 1]));
    } else {
      segs.push_back({x[i], x[i + 1], std::max(v[i], v[i + 1]), bd});
    }
  }
  return segs;
}

}  // namespace

std::vector<PlanSegment> binding_segments(const PlanContext& cx, const PlanResult& res, const PlanRounds& r,
                                          const ReturnedMotion& m) {
  if (m.baseline) return baseline_segments(cx.in, res);
  const std::size_t n = res.v_m_s.size();
  std::vector<double> s2(n);
  for (std::size_t i = 0; i < n; ++i) s2[i] = res.v_m_s[i] * res.v_m_s[i];
  return plan_segments(cx, s2, res.a_m_s2, r.best.gp.tolerance_m, res.jerk_m_s3,
                       cx.in.max_jerk_m_s3 ? r.best.plan.s : std::vector<double>{});
}

}  // namespace scanbound::plan_steps

// Step 7 of plan_scan: the baselines the plan is compared with (verified like the plan), and the
// returned motion: the plan, or a baseline whose verified motion is faster.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "detail/parallel.hpp"
#include "plan/steps.hpp"
#include "scanbound/units.hpp"

namespace scanbound::plan_steps {

// Constant velocity with acceleration from and to rest at a_max (trapezoid), fastest v meeting the
// tolerance in simulation: bracket from the local-model estimate, then a safeguarded secant to 0.2 %.
Baseline constant_velocity_baseline(const PlanContext& cx) {
  const auto& in = cx.in;
  Baseline b;
  b.description = "constant velocity, accelerating from and decelerating to rest at a_max";
  double vloc = in.max_velocity_m_s;
  for (std::size_t i = 0; i < cx.x.size(); ++i)
    vloc = std::min(vloc, static_velocity_limit(cx.p, in.measure, cx.g[i], cx.c[i], in.tolerance_m));
  // With a jerk limit the baseline obeys it like the plan: the trapezoid on the planning grid
  // through the same jerk limiter (the same table representation, whose discrete jerk is what the
  // limit is checked on).
  const bool jerk = in.max_jerk_m_s3.has_value();
  auto jerk_table = [&](double v) {
    const std::vector<double> cap2(cx.x.size(), v * v);
    return jerk_limited(cx.x, cap2, v, in.max_acceleration_m_s2, {}, *in.max_jerk_m_s3).v;
  };
  auto run = [&](double v) {
    return jerk ? verify_table(cx, cx.x, jerk_table(v)) : verify_with(cx, trapezoid_motion(v, in.max_acceleration_m_s2, cx.L));
  };
  if (jerk) b.description = "constant velocity, ramps from and to rest at a_max through the jerk limiter";
  double lo = nan, hi = nan, ehi = nan;  // ehi: |e| at hi [m]
  Verified vlo;
  double v = std::max(vloc, 1e-9 * in.max_velocity_m_s);
  for (int k = 0; k < 60; ++k) {
    Verified r = run(v);
    if (r.max_abs <= in.tolerance_m) {
      lo = v;
      vlo = r;
      break;
    }
    hi = v;
    ehi = r.max_abs;
    v *= std::clamp(0.98 * in.tolerance_m / r.max_abs, 0.1, 0.98);
    if (v < 1e-9) break;
  }
  if (!std::isfinite(lo)) {
    b.status = BaselineStatus::infeasible;
    return b;
  }
  if (!std::isfinite(hi)) {
    if (lo >= in.max_velocity_m_s) {
      hi = lo;
    } else {
      Verified r = run(in.max_velocity_m_s);
      if (r.max_abs <= in.tolerance_m) {
        lo = in.max_velocity_m_s;
        vlo = r;
        hi = lo;
      } else {
        hi = in.max_velocity_m_s;
        ehi = r.max_abs;
      }
    }
  }
  // The bracket [lo, hi] (lo verified, hi exceeding, |e| at both) is shrunk to 0.2 % by a
  // safeguarded regula falsi in log-log (Illinois): |e| ~ v^p locally (p = 1 where the lag binds, 2
  // where the curvature does, more near the probe's resonance), so g = ln(|e|/tol) is about linear in
  // ln v and its root is estimated at ln v* = ln lo + t ln(hi/lo), t = g_lo / (g_lo - g_hi). Where the
  // same end moves twice in a row (g is convex: roughness the probe never follows puts a floor under
  // |e| at low v) the other end's g is halved (Illinois), which keeps the convergence superlinear.
  // The point tried is v* just above (1.0009 v*) after a verified trial and just below (v*/1.0009)
  // after an exceeding one, so that where the estimate is good two trials bracket the root within
  // 0.18 %; it is kept at least a tenth of the bracket (in log) from either end, so the bracket shrinks
  // by at least that per trial (a bisection, sqrt(lo hi), where |e| is 0 at lo). The result is, as
  // with the bisection before, the fastest verified velocity within 0.2 % of one that exceeds.
  double glo = vlo.max_abs > 0 ? std::log(vlo.max_abs / in.tolerance_m) : -inf;
  double ghi = std::isfinite(ehi) ? std::log(ehi / in.tolerance_m) : nan;
  int moved = 0;  // +1: lo moved last, -1: hi moved last
  while (hi > lo * 1.002) {
    const double span = std::log(hi / lo);
    double mid = std::sqrt(lo * hi);
    if (std::isfinite(glo) && ghi > 0) {
      const double t = glo / (glo - ghi);
      const double est = std::log(lo) + t * span + (moved >= 0 ? 1 : -1) * std::log(1.0009);
      mid = std::exp(std::clamp(est, std::log(lo) + 0.1 * span, std::log(hi) - 0.1 * span));
    }
    Verified r = run(mid);
    if (r.max_abs <= in.tolerance_m) {
      lo = mid;
      vlo = r;
      glo = r.max_abs > 0 ? std::log(r.max_abs / in.tolerance_m) : -inf;
      if (moved == 1) ghi /= 2;
      moved = 1;
    } else {
      hi = mid;
      ghi = std::log(r.max_abs / in.tolerance_m);
      if (moved == -1) glo /= 2;
      moved = -1;
    }
  }
  b.velocity_m_s = lo;
  b.scan_time_s = vlo.duration;
  b.max_deviation_m = vlo.max_abs;
  b.max_deviation_position_m = vlo.position;
  const double d = lo * lo / (2 * in.max_acceleration_m_s2);
  if (jerk) {
    b.x_m = cx.x;
    b.v_m_s = jerk_table(lo);
  } else if (2 * d >= cx.L) {
    b.x_m = {cx.x0, cx.x0 + cx.L / 2, cx.x0 + cx.L};
    const double vp = std::sqrt(in.max_acceleration_m_s2 * cx.L);
    b.v_m_s = {0, vp, 0};
  } else {
    b.x_m = {cx.x0, cx.x0 + d, cx.x0 + cx.L - d, cx.x0 + cx.L};
    b.v_m_s = {0, lo, lo, 0};
  }
  return b;
}

namespace {
// A baseline that fastest_verified_motion may return, whatever the plan's scan time: ok, within the
// tolerance and within the jerk limit (as a table).
bool may_be_returned(const PlanContext& cx, const Baseline& b) {
  if (b.status != BaselineStatus::ok || !(b.max_deviation_m <= cx.in.tolerance_m)) return false;
  return !(cx.in.max_jerk_m_s3 && max_abs(discrete_jerk(b.x_m, b.v_m_s)) > *cx.in.max_jerk_m_s3);
}

VerifyWants table_wants() {
  VerifyWants wants;
  wants.knots = KnotReading::nearest;
  return wants;
}
}  // namespace

// The paper's strategy: features are the runs of knots where the local model does not allow v_max at
// a = 0 (static limit < v_max, i.e. curvature/slope matter); the rest are flats. Each feature is
// crossed at its own allowable uniform velocity (the smallest static limit over the feature), flats
// at a_max up to v_max. Verified by simulation; a feature whose deviation exceeds the tolerance is
// slowed and the motion verified again (paper_feature_step: the search of one feature's velocity).
namespace {

// The search of one feature's velocity v over the rounds of paper_strategy_baseline. A feature that
// holds the tolerance at its allowable velocity keeps it (it is never raised above). One that exceeds
// (worst |e| = w > tol) is slowed, first by the rule of the strategy, v <- v 0.98 tol / w (|e| about
// linear in v or steeper, so the next trial holds, about 2 % below the threshold). Where that did not
// hold (|e| falls slower than v: roughness the probe never follows, or an exceedance the feature's
// velocity hardly moves: the linear rule crept down by 2 % a round, 18 rounds on the 1e6-sample
// benchmark profile), the next step is the secant in log-log, |e| ~ v^p with p = ln(w'/w) / ln(v'/v)
// from the last two exceeding trials: v <- v (0.98 tol / w)^(1/p), p >= 0.05 and the step in
// [0.5, 0.98]. A feature that holds after such a step is bracketed, [lo, hi] = [holds, exceeds], and
// bisected in log (v = sqrt(lo hi)) until hi / lo <= 1 / 0.98, the linear rule's own resolution: so
// it ends as close below its threshold as the linear rule would, in fewer rounds.
struct FeatureSearch {
  double v = 0;                    // the velocity of the next trial [m/s]
  double hi = inf, w_hi = 0;       // the slowest exceeding trial and its worst |e| [m/s], [m]
  double hi_prev = nan, w_prev = 0;  // the exceeding trial before it
  double lo = nan;                 // the fastest trial that held after exceeding [m/s]
  bool secant = false;             // a secant step was taken: bisect the bracket once it holds
};

constexpr double kPaperResolution = 1 / 0.98;  // hi / lo at which a bracketed feature settles

void paper_feature_step(FeatureSearch& s, double worst, double tol) {
  const double at = s.v;  // the velocity just verified
  if (worst > 0) {        // exceeds there
    s.hi_prev = s.hi;
    s.w_prev = s.w_hi;
    s.hi = at;
    s.w_hi = worst;
    if (std::isfinite(s.lo) && s.lo < at) {  // a trial inside the bracket
      s.v = s.hi / s.lo > kPaperResolution ? std::sqrt(s.lo * s.hi) : s.lo;
      return;
    }
    s.lo = nan;  // the velocity that held exceeds now (beside a neighbour that changed): step down again
    if (std::isfinite(s.hi_prev) && s.hi_prev > s.hi && s.w_prev > 0) {
      double p = std::log(s.w_prev / worst) / std::log(s.hi_prev / s.hi);
      if (!std::isfinite(p)) p = 0.05;
      p = std::clamp(p, 0.05, 1.0);
      s.v = s.hi * std::clamp(std::pow(0.98 * tol / worst, 1 / p), 0.5, 0.98);
      s.secant = true;
    } else {
      s.v = s.hi * (0.98 * tol / worst);  // the strategy's rule (as written before: the same bits)
    }
    return;
  }
  if (!std::isfinite(s.hi)) return;  // holds at its allowable velocity: kept
  if (!std::isfinite(s.lo) || at > s.lo) s.lo = at;
  s.v = s.secant && s.hi / s.lo > kPaperResolution ? std::sqrt(s.lo * s.hi) : s.lo;  // bisect, or settled
}

}  // namespace

Baseline paper_strategy_baseline(const PlanContext& cx, std::optional<Verified>* table) {
  const auto& in = cx.in;
  Baseline b;
  b.description = "paper's strategy: a_max/v_max over the flats, each feature at its allowable uniform velocity";
  const std::size_t n = cx.x.size();
  std::vector<int> feature(n, -1);
  std::vector<FeatureSearch> fs;
  std::vector<std::pair<double, double>> fspan;
  // A knot is flat when the local model allows v_max there at a = 0 (the static limit) and when
  // accelerating there at a_max cannot by itself exceed the tolerance: |k| |z'| a_max <= tol.
  // Otherwise it belongs to a feature. (With the static limit alone, the inflection points of a bump
  // were "flats" for a lightly damped probe, whose lag tau is small: the strategy accelerated on the
  // slope there, and slowing the features could never repair that deviation.)
  const double vmax = in.max_velocity_m_s, amax = in.max_acceleration_m_s2, tol = in.tolerance_m;
  for (std::size_t i = 0; i < n; ++i) {
    const double vs = static_velocity_limit(cx.p, in.measure, cx.g[i], cx.c[i], tol);
    const double accel_dev = std::fabs(cx.mc.k_s2) * std::fabs(cx.g[i]) * amax;
    if (vs < vmax || accel_dev > tol) {
      if (i == 0 || feature[i - 1] < 0) {
        fs.push_back({.v = vmax});
        fspan.push_back({cx.x[i], cx.x[i]});
      }
      feature[i] = static_cast<int>(fs.size()) - 1;
      fs.back().v = std::min(fs.back().v, vs);
      fspan.back().second = cx.x[i];
    }
  }
  auto motion = [&] {
    std::vector<double> cap(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double vc = feature[i] < 0 ? vmax : fs[static_cast<std::size_t>(feature[i])].v;
      cap[i] = vc * vc;
    }
    std::vector<double> v = capped_profile(cx.x, cap, amax);
    if (in.max_jerk_m_s3)  // the same machine limits as the plan: its jerk limiter, caps = features and v_max
      v = jerk_limited(cx.x, cap, *std::max_element(v.begin(), v.end()), amax, {}, *in.max_jerk_m_s3).v;
    return v;
  };
  // Rounds of verify, then each feature's step; the worst |e| > tol per feature nearest to it (over
  // which, or nearest to which, the tolerance is exceeded), from the verification's stream. The
  // rounds end when no feature moves, after 40 verifications, or when a feature would fall below
  // 1e-4 v_max (beyond any sensible length of the simulation). The result is the fastest motion that
  // held (the last one, unless a bisection's trial held faster before), else the last one tried.
  std::vector<double> v, best_v, tried, best_tried;  // tried: the features' velocities of v
  Verified r, best;
  VerifyWants wants = table ? table_wants() : VerifyWants{};  // the returned motion's table verification, too
  wants.features = &fspan;
  for (int it = 0; it < 40; ++it) {
    v = motion();
    tried.resize(fs.size());
    for (std::size_t f = 0; f < fs.size(); ++f) tried[f] = fs[f].v;
    r = verify_table(cx, cx.x, v, wants);
    if (r.max_abs <= tol && !(best.duration <= r.duration)) {
      best = r;
      best_v = v;
      best_tried = tried;
    }
    bool changed = false;
    for (std::size_t f = 0; f < fs.size(); ++f) {
      const double before = fs[f].v;
      paper_feature_step(fs[f], r.feature_worst[f], tol);
      changed |= fs[f].v != before;
    }
    if (!changed) break;  // verified (or nothing left to slow: e.g. the flats' acceleration is the cause)
    double slowest = vmax;
    for (const auto& s : fs) slowest = std::min(slowest, s.v);
    if (slowest < 1e-4 * vmax) break;
  }
  if (!best_v.empty()) {
    r = std::move(best);
    v = std::move(best_v);
    tried = std::move(best_tried);
  }
  // Verified over the tolerance (its features could not be slowed enough, or the flats' acceleration
  // is the cause): the strategy's motion exceeds the tolerance.
  if (r.max_abs > tol) b.status = BaselineStatus::exceeds;
  b.velocity_m_s = tried.empty() ? vmax : *std::min_element(tried.begin(), tried.end());
  b.scan_time_s = r.duration;
  b.max_deviation_m = r.max_abs;
  b.max_deviation_position_m = r.position;
  b.description += fmt::format(" ({} feature{})", fs.size(), fs.size() == 1 ? "" : "s");
  b.x_m = cx.x;
  b.v_m_s = std::move(v);
  if (table && may_be_returned(cx, b)) {
    r.feature_worst.clear();  // what fastest_verified_motion's own verification holds: the rest is the same
    *table = std::move(r);
  }
  return b;
}

Baseline published_baseline(const PlanContext& cx, const PublishedStrategy& ps) {
  Baseline b;
  b.description = fmt::format("paper as published: {} over the flats, uniform {} across {}..{}",
                              format_quantity(ps.acceleration_m_s2, Quantity::acceleration),
                              q_vel(ps.feature_velocity_m_s), q_len(ps.feature_from_m), q_len(ps.feature_to_m));
  const std::size_t n = cx.x.size();
  std::vector<double> cap(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool inside = cx.x[i] >= ps.feature_from_m - 1e-12 && cx.x[i] <= ps.feature_to_m + 1e-12;
    const double vc = inside ? ps.feature_velocity_m_s : ps.max_velocity_m_s;
    cap[i] = vc * vc;
  }
  b.v_m_s = capped_profile(cx.x, cap, ps.acceleration_m_s2);
  b.x_m = cx.x;
  Verified r = verify_table(cx, cx.x, b.v_m_s);
  b.velocity_m_s = ps.feature_velocity_m_s;
  b.scan_time_s = r.duration;
  b.max_deviation_m = r.max_abs;
  b.max_deviation_position_m = r.position;
  b.status = r.max_abs <= cx.in.tolerance_m ? BaselineStatus::ok : BaselineStatus::exceeds;  // a fixed choice: verified, not adjusted
  return b;
}

std::vector<std::function<void()>> baseline_tasks(const PlanContext& cx, PlanResult& res, BaselineTables& tables,
                                                  bool beside_rounds) {
  const auto& in = cx.in;
  std::vector<std::function<void()>> tasks;
  if (in.baselines) {
    tasks.emplace_back([&cx, &res, &tables, beside_rounds] {
      res.constant_velocity = constant_velocity_baseline(cx);
      // Its search verified the trapezoid as a motion of its own; the table it returns is verified
      // here, while the rounds run (a thread the rounds do not use), instead of after them.
      if (beside_rounds && may_be_returned(cx, *res.constant_velocity))
        tables.constant_velocity = verify_table(cx, res.constant_velocity->x_m, res.constant_velocity->v_m_s, table_wants());
    });
    tasks.emplace_back([&cx, &res, &tables] { res.paper_strategy = paper_strategy_baseline(cx, &tables.paper_strategy); });
  }
  if (in.published) tasks.emplace_back([&cx, &res, &in] { res.paper_as_published = published_baseline(cx, *in.published); });
  return tasks;
}

void compute_baselines(const PlanContext& cx, PlanResult& res, BaselineTables& tables) {
  const std::vector<std::function<void()>> tasks = baseline_tasks(cx, res, tables, false);
  detail::parallel_for(tasks.size(), cx.in.threads, [&](std::size_t i) { tasks[i](); });
}

// The plan's motion from a velocity table: knot times, interval accelerations (v^2 linear in x;
// the last knot repeats the last interval's) and the discrete jerk.
void fill_motion(PlanResult& res, const std::vector<double>& x, const std::vector<double>& v) {
  const std::size_t m = x.size();
  res.x_m = x;
  res.v_m_s = v;
  res.t_s = knot_times(x, v);  // the times the verification reads e_m at (verify_table)
  res.a_m_s2.assign(m, 0.0);
  for (std::size_t i = 0; i + 1 < m; ++i) {
    res.a_m_s2[i] = (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2 * (x[i + 1] - x[i]));
  }
  res.a_m_s2[m - 1] = m >= 2 ? res.a_m_s2[m - 2] : 0.0;
  res.jerk_m_s3 = discrete_jerk(x, v);
}

// The result is the fastest verified motion. On uniform content (a pure sine) the local model can
// be off systematically by a few per cent (it ignores the resonance amplification 1/(1 - r^2)); the
// local tightening then makes the plan slightly uneven, and the bisected constant velocity can be
// faster. In that case the fastest such baseline (verified again, as a table, and holding the jerk
// limit as a table) is returned as the plan.
ReturnedMotion fastest_verified_motion(const PlanContext& cx, const PlanResult& res, const PlanRounds& r,
                                       const BaselineTables& tables) {
  const auto& in = cx.in;
  ReturnedMotion chosen;
  if (!r.verified) return chosen;
  // The candidates that could beat the plan are verified concurrently (their verifications are
  // independent), then chosen in the serial order: `best` only falls along the loop, so a candidate it
  // admits was admitted against the plan's duration too, and the choice is the serial one.
  const std::optional<Baseline>* const candidates[] = {&res.constant_velocity, &res.paper_strategy};
  auto admissible = [&](const std::optional<Baseline>& b, double best) {
    return b.has_value() && b->scan_time_s < best && may_be_returned(cx, *b);
  };
  const std::optional<Verified>* const made[] = {&tables.constant_velocity, &tables.paper_strategy};
  std::optional<Verified> ver[2];
  detail::parallel_for(2, in.threads, [&](std::size_t k) {
    const auto& b = *candidates[k];
    if (!admissible(b, r.best.ver.duration)) return;
    ver[k] = made[k]->has_value() ? **made[k] : verify_table(cx, b->x_m, b->v_m_s, table_wants());
  });
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& b = *candidates[k];
    const double best = chosen.baseline ? chosen.ver.duration : r.best.ver.duration;
    if (!ver[k] || !admissible(b, best)) continue;
    if (ver[k]->max_abs > in.tolerance_m || !(ver[k]->duration < best)) continue;
    chosen.baseline = &*b;
    chosen.ver = std::move(*ver[k]);
  }
  return chosen;
}

}  // namespace scanbound::plan_steps

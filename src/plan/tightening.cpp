// Steps 3 to 6 of plan_scan, as rounds: the TOPP pass on the locally tightened bound (topp.cpp),
// the jerk limit (jerk_limit.cpp), the exact verification (verification.cpp) and the tightening of
// the bound where the verified deviation exceeds the tolerance; then the relaxation rounds.
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "plan/steps.hpp"

namespace scanbound::plan_steps {

double feature_reach(const PlanContext& cx) {
  const double feat = cx.cutoff_m > 0 ? cx.cutoff_m : cx.surf.shortest_feature();
  return std::isfinite(feat) ? std::min(feat, cx.L) / 8 : 0.0;
}

namespace {

constexpr double min_factor = 1e-3;  // the tightening's floor: T_i >= 1e-3 tol

GridLimits grid_limits(const PlanContext& cx) {
  const PlanInput& in = cx.in;
  GridLimits lim;
  lim.max_velocity_m_s = in.max_velocity_m_s;
  lim.min_velocity_m_s = in.min_velocity_m_s;
  lim.max_acceleration_m_s2 = in.max_acceleration_m_s2;
  lim.start_velocity_m_s = in.start_velocity_m_s;
  lim.end_velocity_m_s = in.end_velocity_m_s;
  lim.measure = in.measure;
  lim.threads = inner_threads(cx);  // the pass is the one-thread pass to the bit on any count (topp.cpp)
  return lim;
}

// The planning pass (and jerk limiter) for the local factors c.f: T_i = f_i tol; the acceleration
// bound stays a_max. (Until issue 9 the acceleration was tightened with the tolerance, a_i =
// f_i a_max, against dips and re-acceleration; with the relaxation rounds that costs time and
// gains nothing: a_max kept, the kinks profile of the tests plans 0.920 s instead of 1.068 s, the
// shaft 0.999 s instead of 1.256 s, paper-arc 1.444 s instead of 1.442 s.)
// Sets c.gp, c.plan, c.v (and the jerk window); false when the controllable set is empty. The pass
// is incremental (replan_on_grid): it recomputes only what the knots whose T_i changed since c.plan
// was made can reach, with the full pass's result to the bit; c.v is then recomputed only where s
// changed. v_changed: c.v differs from what it was before the call.
bool make_motion(const PlanContext& cx, Candidate& c, bool& v_changed) {
  const auto& in = cx.in;
  const std::size_t n = cx.x.size();
  const bool fresh = c.gp.tolerance_m.size() != n || c.v.size() != n;
  c.gp.acceleration_m_s2.clear();  // a_max everywhere
  c.changed.clear();
  if (fresh) {
    c.gp.tolerance_m.resize(n);
    for (std::size_t i = 0; i < n; ++i) c.gp.tolerance_m[i] = c.f[i] * in.tolerance_m;
    c.v.assign(n, 0.0);
    plan_on_grid(cx.p, c.gp, grid_limits(cx), c.plan);  // reuses c.plan's storage from the last round
  } else {
    // The changed knots, as long as they are fewer than half of them: beyond, the walk computes about
    // as many knots as the full pass (the 1e6 profile's round 2 and relaxation trials change 96 %),
    // which then runs (split over the threads) without the list.
    const std::size_t most = n / 2;
    c.changed.reserve(most);
    bool many = false;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = c.f[i] * in.tolerance_m;
      if (std::bit_cast<std::uint64_t>(t) != std::bit_cast<std::uint64_t>(c.gp.tolerance_m[i])) {
        c.gp.tolerance_m[i] = t;
        if (c.changed.size() < most) c.changed.push_back(i);
        else many = true;
      }
    }
    if (many) plan_on_grid(cx.p, c.gp, grid_limits(cx), c.plan);
    else replan_on_grid(cx.p, c.gp, grid_limits(cx), c.changed, c.plan);
  }
  v_changed = fresh;
  if (c.plan.status != GridStatus::ok) return false;
  if (!in.max_jerk_m_s3) {
    // c.v = sqrt(c.plan.s) outside [changed_from, changed_to) already (the last call's, or a full pass's range).
    for (std::size_t i = c.plan.changed_from; i < c.plan.changed_to; ++i) {
      const double v = std::sqrt(c.plan.s[i]);
      v_changed |= std::bit_cast<std::uint64_t>(v) != std::bit_cast<std::uint64_t>(c.v[i]);
      c.v[i] = v;
    }
    return true;
  }
  // The caps of the jerk limiter: knots held by the tolerance (local bound active at either
  // adjacent interval's acceleration) or by v_max; the rest are acceleration ramps.
  const double smax = in.max_velocity_m_s * in.max_velocity_m_s;
  c.cap2.assign(n, smax);
  for (std::size_t i = 0; i < n; ++i) {
    const double vi = std::sqrt(c.plan.s[i]);
    double e = 0;
    for (std::size_t q : {i > 0 ? i - 1 : i, std::min(i, n - 2)})
      e = std::max(e, std::fabs(local_deviation(cx.p, in.measure, cx.g[i], cx.c[i], vi, c.plan.u[q])));
    if (e >= (1 - 1e-3) * c.gp.tolerance_m[i] || c.plan.s[i] >= smax * (1 - 1e-6)) c.cap2[i] = c.plan.s[i];
  }
  // max sqrt(s_i) = sqrt(max s_i) bit for bit: sqrt is correctly rounded, hence monotone.
  const double vp = std::sqrt(*std::max_element(c.plan.s.begin(), c.plan.s.end()));
  JerkLimited jl = jerk_limited(cx.x, c.cap2, vp, in.max_acceleration_m_s2, c.gp.acceleration_m_s2,
                                *in.max_jerk_m_s3, /*erode=*/false);
  v_changed = fresh || jl.v != c.v;
  c.v = std::move(jl.v);
  c.jerk_window_s = jl.window_s;
  return true;
}

// The first interior knot where the motion comes to rest (v = 0 there and at the knot before).
std::optional<std::size_t> rest_knot(const std::vector<double>& v) {
  for (std::size_t i = 1; i + 1 < v.size(); ++i)
    if (v[i] <= 0 && v[i - 1] <= 0) return i;
  return std::nullopt;
}

Infeasibility empty_controllable_set(const PlanContext& cx, const Candidate& c, int round) {
  const auto& in = cx.in;
  Infeasibility r;
  const double at = cx.x[c.plan.fail_index];
  r.position_m = r.from_m = r.to_m = at;
  const bool start = c.plan.fail_index == 0 && in.start_velocity_m_s > 0;
  if (start) r.remedies = {PlanRemedy::lower_start_velocity};
  else r.remedies = {PlanRemedy::lower_min_velocity, PlanRemedy::lower_end_velocity, PlanRemedy::raise_max_acceleration,
                     PlanRemedy::raise_tolerance};
  r.message = fmt::format(
      "infeasible: no velocity profile within the limits keeps the deviation within {} (controllable "
      "set empty at x = {}{}). {}",
      q_len(in.tolerance_m), q_len(at), round > 1 ? fmt::format(", after {} tightening rounds", round - 1) : "",
      start ? "The start velocity is too high to slow down in time for the first feature at a_max: lower "
              "PlanInput.start_velocity_m_s."
            : "The velocity, acceleration and end-velocity limits cannot be met together there: lower "
              "PlanInput.min_velocity_m_s or PlanInput.end_velocity_m_s, raise PlanInput.max_acceleration_m_s2 "
              "or the tolerance.");
  return r;
}

Infeasibility comes_to_rest(const PlanContext& cx, std::size_t i) {
  Infeasibility r;
  r.position_m = r.from_m = r.to_m = cx.x[i];
  r.message = fmt::format("infeasible: the plan comes to rest at x = {} and cannot continue within the tolerance", q_len(cx.x[i]));
  return r;
}

Infeasibility tightening_floor(const PlanContext& cx, const Verified& ver) {
  const auto& in = cx.in;
  Infeasibility r;
  r.position_m = r.from_m = r.to_m = ver.position;
  r.smallest_deviation_m = ver.max_abs;
  r.motion_kept = true;
  const bool tip_helps = cx.sampled && cx.va == VerifyAgainst::profile;
  r.remedies = {PlanRemedy::raise_tolerance};
  if (tip_helps) r.remedies.push_back(PlanRemedy::give_tip_radius);
  r.message = fmt::format(
      "infeasible: near x = {} the verified deviation ({}, against {}) stays above the tolerance {} although "
      "the local bound there was tightened {:g}-fold; the surface changes there faster than the probe can "
      "follow at any usable speed. Raise the tolerance{}.",
      q_len(ver.position), q_len(ver.max_abs), cx.reference, q_len(in.tolerance_m), 1 / min_factor,
      tip_helps ? ", or give the stylus tip's radius (PlanInput.tip_radius_m)" : "");
  return r;
}

// Tightening: every run of samples with |e| > tol, at ratio r = max |e|/tol over the run, scales
// the factors of the knots from one natural period of travel (plus 1/8 of the shortest feature)
// before the run to a quarter period (plus 1/8 feature) after it by 0.97/r (the deviation scales
// about linearly with the local bound: v ~ T where the lag term binds, v^2 ~ T where curvature
// binds; the 3 % margin saves rounds: on the 1e6-sample benchmark profile 5 rounds instead of 8
// at 0.99/r, for a 0.7 % longer scan). The ratios r per knot (1 where nothing exceeds) come from the
// verification's stream (VerifyWants::exceedance, verification.cpp ExceedanceStream).

// The response of the deviation to the factor, learnt per knot: a knot that exceeded in the last
// round too, whose factor was then multiplied by q < 1, has seen its ratio go from r_prev to r;
// with |e| ~ f^p locally, p = ln(r_prev / r) / ln(1/q). Where p < 1 (content the local model
// does not see: kinks of the profile as given, where |e| ~ v ~ sqrt(f), or a part of |e| that
// does not shrink with the speed, such as sample-scale roughness the probe never follows) the
// next multiplier is (0.97/r)^(1/p) instead of 0.97/r (p bounded below by 0.5, the kink's
// exponent, the multiplier by 0.2 per round: a smaller p overshot by far on the kinks profile of
// the tests), a secant step in log-log that converges in a few rounds where the linear rule
// needed tens. Sets min f; returns false when a factor hit the floor min_factor.
bool tighten_factors(const std::vector<double>& ratio, std::vector<double>& prev_ratio, std::vector<double>& prev_mult,
                     std::vector<double>& f, double& fmin) {
  bool floor_hit = false;
  fmin = 1;
  for (std::size_t j = 0; j < f.size(); ++j) {
    double q = 1;
    if (ratio[j] > 1) {
      double pexp = 1;
      if (prev_ratio[j] > 1 && prev_mult[j] < 1) {
        const double pe = std::log(prev_ratio[j] / ratio[j]) / std::log(1 / prev_mult[j]);
        pexp = std::clamp(pe, 0.5, 1.0);
      }
      q = std::max(0.2, std::pow(0.97 / ratio[j], 1 / pexp));
      f[j] *= q;
    }
    prev_ratio[j] = ratio[j];
    prev_mult[j] = q;
    if (f[j] < min_factor) {
      f[j] = min_factor;
      floor_hit = true;
    }
    fmin = std::min(fmin, f[j]);
  }
  return !floor_hit;
}

// What a candidate's verification reduces its samples to: the exceedance ratios (tightening), the
// slack E_j over its own relaxation window w = V T_n + reach (V its top speed: the window relax()
// uses once it is the kept plan), the exceedances X_j over the kept plan's window (relaxation
// trials: exceed_window_m >= 0), and the deviation at its knots (the returned plan's e_m).
VerifyWants candidate_wants(const PlanContext& cx, const std::vector<double>& v, double exceed_window_m = -1) {
  VerifyWants w;
  w.knots = KnotReading::interpolated;
  w.exceedance = true;
  w.slack_window_m = *std::max_element(v.begin(), v.end()) * cx.Tn + feature_reach(cx);
  w.exceed_window_m = exceed_window_m;
  return w;
}

}  // namespace

PlanRounds plan_verify_tighten(const PlanContext& cx) {
  const auto& in = cx.in;
  const std::size_t n = cx.x.size();
  PlanRounds r;
  Candidate& c = r.best;
  c.f.assign(n, 1.0);  // local tightening factors: T_i = f_i tol
  c.v.assign(n, 0.0);
  c.gp.x_m = cx.x;
  c.gp.slope = cx.g;
  c.gp.curvature_1_m = cx.c;
  std::vector<double> prev_ratio(n, 1.0), prev_mult(n, 1.0);  // the last round's ratio and multiplier per knot
  for (int it = 1; it <= in.max_iterations; ++it) {
    r.iterations = it;
    bool v_changed = false;
    if (!make_motion(cx, c, v_changed)) {
      r.infeasible = empty_controllable_set(cx, c, it);
      return r;
    }
    if (const auto i = rest_knot(c.v)) {
      r.infeasible = comes_to_rest(cx, *i);
      return r;
    }
    // A round whose factors moved only where the tolerance does not bind (the velocity there is held
    // by a_max or v_max) plans the same motion to the bit: its verification is the last one, and the
    // tightening goes on from it (the same result as verifying again, without the simulation).
    if (v_changed) c.ver = verify_table(cx, cx.x, c.v, candidate_wants(cx, c.v));
    if (c.ver.max_abs <= in.tolerance_m) {
      r.verified = true;
      break;
    }
    if (it == in.max_iterations) break;
    if (!tighten_factors(c.ver.ratio, prev_ratio, prev_mult, c.f, r.min_tightening)) {
      r.infeasible = tightening_floor(cx, c.ver);
      break;
    }
  }
  return r;
}

// Relaxation: back towards the optimum where the tightening went further than needed.
// The tightening scales factors over windows, with a margin, and the secant step can overshoot;
// nothing in it raises a factor again, so the verified plan is slower than necessary wherever the
// deviation no longer binds. Here each knot's slack is the largest verified |e| among the samples
// within w = V T_n + reach of it (V the plan's top speed: the tightening's window, taken on both
// sides), E_j. Where f_j < 1 and E_j < 0.97 tol the factor is raised, f_j <- min(1, f_j 0.985 tol/E_j)
// (|e| about linear in f: the same model as the tightening, here on the safe side wherever
// |e| ~ f^p with p < 1). The new plan is verified: kept if it holds (and is not slower); if not,
// the knots whose windows hold an exceedance go back halfway (geometric mean of the kept and the
// tried factor), the rest keep the raise, and it is tried again; after a second failure in a row
// the raise is halved everywhere. At most 10 rounds; stops when no factor moves by more than 0.5 %,
// or after three failures in a row: the raise is then within a quarter (in log) of the kept factors,
// and on a profile whose samples carry roughness the plan cannot follow (noise that exceeds the
// tolerance wherever the model's part grows at all) every further trial failed too (the 1e6-sample
// benchmark profile: 9 trials, all failing, 9 verifications of 18; now 3).
void relax(const PlanContext& cx, PlanRounds& r) {
  const double tol = cx.in.tolerance_m, reach = feature_reach(cx);
  const std::size_t n = cx.x.size();
  Candidate& ok = r.best;  // the kept plan
  Candidate trial = ok;    // the plan tried
  bool raise = true;       // compute new raises from the kept plan's slack (else retry the halved ones)
  int failures = 0;        // tried plans in a row that did not verify (or were slower)
  for (int round = 0; round < 10 && failures < 3; ++round) {
    const double V = *std::max_element(ok.v.begin(), ok.v.end());
    const double w = V * cx.Tn + reach;
    if (raise) {
      const std::vector<double>& E = ok.ver.slack;  // window w: candidate_wants
      bool moved = false;
      for (std::size_t j = 0; j < n; ++j) {
        trial.f[j] = ok.f[j];
        if (ok.f[j] < 1 && E[j] < 0.97 * tol) {
          trial.f[j] = std::min(1.0, ok.f[j] * 0.985 * tol / std::max(E[j], 1e-3 * tol));
          moved |= trial.f[j] > ok.f[j] * 1.005;
        }
      }
      if (!moved) break;
    }
    ++r.iterations;
    bool v_changed = false;
    if (!make_motion(cx, trial, v_changed) || rest_knot(trial.v)) break;
    trial.ver = verify_table(cx, cx.x, trial.v, candidate_wants(cx, trial.v, w));
    if (trial.ver.max_abs <= tol && trial.ver.duration <= ok.ver.duration) {
      std::swap(ok, trial);  // trial's factors are set from the kept ones in the next round
      raise = true;
      failures = 0;
      continue;
    }
    ++failures;
    // Halve the raise (in log) where the tried plan exceeds and keep it elsewhere; after a
    // second failure in a row, everywhere (the cause can lie upstream of the exceedance, beyond
    // the window: ringing after a change of acceleration decays over 1/(xi w_n)).
    const std::vector<double>& X = trial.ver.exceed;
    bool moved = false;
    for (std::size_t j = 0; j < n; ++j)
      if ((X[j] > 0 || !raise) && trial.f[j] > ok.f[j]) {
        trial.f[j] = std::sqrt(trial.f[j] * ok.f[j]);
        moved |= trial.f[j] > ok.f[j] * 1.005;
      }
    if (!moved) break;
    raise = false;
  }
  double fmin = 1;
  for (double fj : ok.f) fmin = std::min(fmin, fj);
  r.min_tightening = fmin;
}

}  // namespace scanbound::plan_steps

// Step 5 of plan_scan: the exact verification of a motion (engine `simulate`) against the profile
// the probe meets, its time step, and the verified deviation read at the knots.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>

#include "plan/steps.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/units.hpp"

namespace scanbound::plan_steps {

namespace {

// E_j = max |e_k| over the samples with x_j - w <= x_k <= x_j + w (counting only |e_k| > tol_only),
// for the knots x_j (non-decreasing), as the samples stream by in order of x: a sliding-window
// maximum whose both ends only advance. The counted samples wait in a monotone deque (decreasing
// |e|: a sample followed by one at least as large is never the maximum of a window that is still
// open, since every such window that holds it reaches the later one too); knot j is final once a
// sample with x_k > x_j + w arrives (before it enters the deque), and its E_j is the deque's front
// after the samples with x_k < x_j - w have left it (0 when none is left). O(samples + knots) time,
// memory O(knots) and the samples of one window, and the same maxima as a sliding window over the
// held samples (a maximum does not depend on the order; the bounds are the same doubles x_j -+ w).
class WindowMaxStream {
 public:
  WindowMaxStream(const std::vector<double>& knots, double w, double tol_only)
      : x_(knots), w_(w), tol_only_(tol_only), out_(knots.size(), 0.0), dq_(1024) {
    next_hi_ = x_.empty() ? inf : x_[0] + w_;
  }
  void add(double x, double ae) { add_block(&x, &ae, 1); }
  // The deque is dq_[head_, tail_), its state in locals through the loop.
  void add_block(const double* xs, const double* aes, std::size_t n) {
    const double tol_only = tol_only_;
    double next_hi = next_hi_;
    Held* d = dq_.data();
    std::size_t head = head_, tail = tail_;
    for (std::size_t q = 0; q < n; ++q) {
      const double x = xs[q], ae = aes[q];
      if (next_hi < x) {
        tail_ = tail;
        finalize_below_x(x);
        next_hi = next_hi_, d = dq_.data(), head = head_, tail = tail_;
      }
      if (!(ae > tol_only)) continue;
      while (tail > head && d[tail - 1].ae <= ae) --tail;
      if (tail == dq_.size()) {
        tail_ = tail;
        make_room();
        d = dq_.data(), head = head_, tail = tail_;
      }
      d[tail++] = {x, ae};
    }
    tail_ = tail;
  }
  std::vector<double> finish() {
    while (done_ < x_.size()) finalize_next();
    return std::move(out_);
  }

 private:
  struct Held {
    double x, ae;
  };
  // The knots with x_j + w < x are final (no later sample reaches them).
  void finalize_below_x(double x) {
    do finalize_next();
    while (next_hi_ < x);
  }
  void finalize_next() {
    const double lo = x_[done_] - w_;
    while (head_ < tail_ && dq_[head_].x < lo) ++head_;
    out_[done_] = head_ < tail_ ? dq_[head_].ae : 0.0;
    ++done_;
    next_hi_ = done_ < x_.size() ? x_[done_] + w_ : inf;
  }
  // A full buffer: the consumed front moved out, or the buffer doubled.
  void make_room() {
    if (head_ * 2 >= tail_) {
      std::copy(dq_.begin() + static_cast<std::ptrdiff_t>(head_), dq_.begin() + static_cast<std::ptrdiff_t>(tail_),
                dq_.begin());
      tail_ -= head_;
      head_ = 0;
    } else {
      dq_.resize(2 * dq_.size());
    }
  }
  const std::vector<double>& x_;
  double w_, tol_only_;
  std::vector<double> out_;
  std::vector<Held> dq_;  // the deque: [head_, tail_)
  std::size_t head_ = 0, tail_ = 0, done_ = 0;
  double next_hi_ = inf;  // x_j + w of the next knot to finalize
};

// The deviation at the knot times t_i (non-decreasing) from the samples (t_k, e_k), streamed in
// order of t (VerifyWants::knots), uniform in time or not (SimulationOptions::step_at_samples): a knot
// with t_{k-1} <= t_i < t_k is read between the two samples, interpolated,
//   e(t_i) = e_{k-1} + (t_i - t_{k-1}) / (t_k - t_{k-1}) (e_k - e_{k-1}),
// or the nearer of the two (the later at a tie); a knot at or before the first sample reads it, one
// at or after the last sample reads the last. For uniform samples t_k = k dt this is floor(t_i/dt)
// and round(t_i/dt), and at steps at the samples a knot at a sample reads that sample.
class KnotReadingStream {
 public:
  // t: the knot times, held by the caller through the run (verify_table).
  KnotReadingStream(std::span<const double> t, KnotReading reading) : t_(t), reading_(reading), out_(t_.size(), nan) {}
  void add(double t, double e) {
    if (count_ == 0) {
      for (; i_ < t_.size() && t_[i_] <= t; ++i_) out_[i_] = e;
    } else {
      for (; i_ < t_.size() && t_[i_] < t; ++i_) {
        if (reading_ == KnotReading::nearest) out_[i_] = t_[i_] - prev_t_ < t - t_[i_] ? prev_ : e;
        else out_[i_] = prev_ + (t_[i_] - prev_t_) / (t - prev_t_) * (e - prev_);
      }
    }
    prev_ = e;
    prev_t_ = t;
    ++count_;
  }
  // The same for samples (t[q], e[q]), q < n: each knot is read at the first sample after it.
  void add_block(const double* t, const double* e, std::size_t n) {
    if (n == 0) return;
    std::size_t q = 0, first = 0;
    if (count_ == 0) {
      add(t[0], e[0]);
      q = first = 1;
    }
    const std::size_t nk = t_.size();
    while (i_ < nk) {
      const double ti = t_[i_];
      while (q < n && !(ti < t[q])) ++q;
      if (q == n) break;
      const double pt = q > 0 ? t[q - 1] : prev_t_, pe = q > 0 ? e[q - 1] : prev_;
      if (reading_ == KnotReading::nearest) out_[i_] = ti - pt < t[q] - ti ? pe : e[q];
      else out_[i_] = pe + (ti - pt) / (t[q] - pt) * (e[q] - pe);
      ++i_;
    }
    count_ += n - first;  // add() counted the first sample
    prev_ = e[n - 1];
    prev_t_ = t[n - 1];
  }
  std::vector<double> finish() {
    if (count_ > 0)
      for (; i_ < t_.size(); ++i_) out_[i_] = prev_;
    return std::move(out_);
  }

 private:
  std::span<const double> t_;
  KnotReading reading_;
  std::vector<double> out_;
  std::size_t i_ = 0, count_ = 0;
  double prev_ = 0, prev_t_ = 0;
};

// Where the verified deviation exceeds tol: every run of samples with |e| > tol, at ratio
// r = max |e|/tol over the run, marks the planning knots from one natural period of travel (at the
// run's top speed, plus `reach`) before the run to a quarter period (plus `reach`) after it with r
// (the largest such r per knot; 1 where none): the tightening's exceedance ratios (tightening.cpp).
class ExceedanceStream {
 public:
  ExceedanceStream(const std::vector<double>& knots, double tol, double Tn, double reach)
      : x_(knots), tol_(tol), Tn_(Tn), reach_(reach), ratio_(knots.size(), 1.0) {}
  void add(double x, double v, double ae) {
    if (ae <= tol_) {
      if (in_run_) end_run();
      return;
    }
    if (!in_run_) {
      in_run_ = true;
      x0_ = x;
      r_ = 0;
      vmx_ = 0;
    }
    r_ = std::max(r_, ae / tol_);
    vmx_ = std::max(vmx_, v);
    x1_ = x;
  }
  std::vector<double> finish() {
    if (in_run_) end_run();
    return std::move(ratio_);
  }

 private:
  void end_run() {
    in_run_ = false;
    const std::size_t n = x_.size();
    const double xa = x0_ - vmx_ * Tn_ - reach_, xb = x1_ + 0.25 * vmx_ * Tn_ + reach_;
    std::size_t ja = static_cast<std::size_t>(std::lower_bound(x_.begin(), x_.end(), xa) - x_.begin());
    std::size_t jb = static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), xb) - x_.begin());
    ja = ja > 0 ? ja - 1 : 0;
    jb = std::min(n - 1, jb);
    for (std::size_t j = ja; j <= jb; ++j) ratio_[j] = std::max(ratio_[j], r_);
  }
  const std::vector<double>& x_;
  double tol_, Tn_, reach_;
  std::vector<double> ratio_;
  bool in_run_ = false;
  double x0_ = 0, x1_ = 0, r_ = 0, vmx_ = 0;
};

// The largest |e| > tol per nearest feature (VerifyWants::features): the paper strategy's rule.
class FeatureWorstStream {
 public:
  FeatureWorstStream(const std::vector<std::pair<double, double>>& spans, double tol)
      : spans_(spans), tol_(tol), worst_(spans.size(), 0.0) {}
  // The spans are disjoint and increasing, so the nearest one is the last span starting at or before
  // x (distance 0 inside it, x - its end after it) or the first starting after x (its start - x); the
  // spans further away are strictly farther. At equal distances the first wins. O(log F) per sample.
  void add(double x, double ae) {
    if (ae <= tol_ || spans_.empty()) return;
    const auto after = std::upper_bound(spans_.begin(), spans_.end(), x,
                                        [](double v, const std::pair<double, double>& s) { return v < s.first; });
    std::size_t best = static_cast<std::size_t>(after - spans_.begin());
    if (after == spans_.end()) {
      best -= 1;
    } else if (after != spans_.begin()) {
      const auto& before = *(after - 1);
      const double d_before = x <= before.second ? 0.0 : x - before.second;
      if (d_before <= after->first - x) best -= 1;
    }
    worst_[best] = std::max(worst_[best], ae);
  }
  std::vector<double> finish() { return std::move(worst_); }

 private:
  const std::vector<std::pair<double, double>>& spans_;
  double tol_;
  std::vector<double> worst_;
};

// The measured samples (t, x, v and the deviation e of the measure) in order, into every reduction
// asked for. The samples' times need not be uniform (SimulationOptions::step_at_samples):
//   form:     e_k = z_m,k - z_k
//   form-lag: e_k = z_m(t_k + tau) - z_k, tau = 2 xi / w_n, z_m linearly interpolated between the
//             samples j and j + 1 with t_j <= t_k + tau < t_{j+1}; defined while sample j + 1
//             exists (the last samples, within tau of the end, have none). Sample k waits in a delay
//             line until a sample after t_k + tau has arrived; the z_m samples before the oldest
//             waiting one's j are dropped, so the line holds about tau / dt samples, not the run.
class MeasureStream {
 public:
  MeasureStream(const PlanContext& cx, const Probe& p, const VerifyWants& wants, std::span<const double> knot_t)
      : lag_(cx.in.measure == DeviationMeasure::form_lag), tau_(group_delay(p)) {
    const double tol = cx.in.tolerance_m;
    if (wants.knots) knots_.emplace(knot_t, *wants.knots);
    if (wants.exceedance) {
      exceed_runs_.emplace(cx.x, tol, cx.Tn, feature_reach(cx));
    }
    if (wants.slack_window_m >= 0) slack_.emplace(cx.x, wants.slack_window_m, -1.0);
    if (wants.exceed_window_m >= 0) exceed_.emplace(cx.x, wants.exceed_window_m, tol);
    if (wants.features) features_.emplace(*wants.features, tol);
  }

  void add_block(const SimulationBlock& b) {
    const std::size_t len = b.t.size();
    if (!lag_) {
      measured_block(b.t.data(), b.x.data(), b.v.data(), b.e.data(), len);
      return;
    }
    for (std::size_t q = 0; q < len; ++q) {
      zm_.push_back({b.t[q], b.z_m[q]});
      waiting_.push_back({b.t[q], b.x[q], b.v[q], b.z[q]});
      drain();
    }
  }

  void finish(Verified& out) {
    out.max_abs = std::max(max_abs_, 0.0);
    out.position = position_;
    if (knots_) out.e_knots = knots_->finish();
    if (exceed_runs_) out.ratio = exceed_runs_->finish();
    if (slack_) out.slack = slack_->finish();
    if (exceed_) out.exceed = exceed_->finish();
    if (features_) out.feature_worst = features_->finish();
  }

 private:
  struct Waiting {
    double t, x, v, z;
  };
  struct Held {
    double t, zm;
  };
  // The waiting samples whose z_m(t + tau) the held samples determine (zm_[0] is sample j or before:
  // j does not decrease along k, so the samples before it are dropped).
  void drain() {
    while (!waiting_.empty()) {
      const Waiting& w = waiting_.front();
      const double target = w.t + tau_;
      std::size_t j = 0;
      while (j + 1 < zm_.size() && zm_[j + 1].t <= target) ++j;
      if (j + 1 >= zm_.size()) break;  // sample j + 1 is still to come
      const Held& a = zm_[j];
      const Held& b = zm_[j + 1];
      const double f = (target - a.t) / (b.t - a.t);
      measured(w.t, w.x, w.v, a.zm + f * (b.zm - a.zm) - w.z);
      waiting_.pop_front();
      for (; j > 0; --j) zm_.pop_front();
    }
  }

  // measured() for the samples q < n, one reduction at a time over the block (each sees the samples
  // in the same order, so the same result).
  void measured_block(const double* t, const double* x, const double* v, const double* e, std::size_t n) {
    ae_.resize(n);
    double* ae = ae_.data();
    for (std::size_t q = 0; q < n; ++q) ae[q] = std::fabs(e[q]);
    for (std::size_t q = 0; q < n; ++q)
      if (ae[q] > max_abs_) {
        max_abs_ = ae[q];
        position_ = x[q];
      }
    if (knots_) knots_->add_block(t, e, n);
    if (exceed_runs_)
      for (std::size_t q = 0; q < n; ++q) exceed_runs_->add(x[q], v[q], ae[q]);
    if (slack_) slack_->add_block(x, ae, n);
    if (exceed_) exceed_->add_block(x, ae, n);
    if (features_)
      for (std::size_t q = 0; q < n; ++q) features_->add(x[q], ae[q]);
  }

  void measured(double t, double x, double v, double e) {
    const double ae = std::fabs(e);
    if (ae > max_abs_) {
      max_abs_ = ae;
      position_ = x;
    }
    if (knots_) knots_->add(t, e);
    if (exceed_runs_) exceed_runs_->add(x, v, ae);
    if (slack_) slack_->add(x, ae);
    if (exceed_) exceed_->add(x, ae);
    if (features_) features_->add(x, ae);
  }

  bool lag_;
  double tau_;
  std::deque<Held> zm_;          // (t, z_m) from the oldest waiting sample's j on (form-lag)
  std::deque<Waiting> waiting_;  // samples whose z_m(t + tau) is still to come (form-lag)
  double max_abs_ = -1, position_ = nan;
  std::optional<KnotReadingStream> knots_;
  std::optional<ExceedanceStream> exceed_runs_;
  std::optional<WindowMaxStream> slack_, exceed_;
  std::optional<FeatureWorstStream> features_;
  std::vector<double> ae_;  // |e| of a block
};

bool wants_samples(const VerifyWants& w) {
  return w.knots || w.exceedance || w.slack_window_m >= 0 || w.exceed_window_m >= 0 || w.features;
}

// The simulation of motion m with probe p at step time_step (none: the engine's), reduced as `wants`
// asks. A profile verified as samples (cx.verify_at_samples: as given or its tip envelope) is
// stepped at its samples (SimulationOptions::step_at_samples: exact for the polyline under a velocity
// table, its steps capped at T_n / 100 of p). Without a reduction the form deviation is the engine's own summary (max |e| = max |z_m - z|,
// the first sample where it is reached, and that sample's x); anything else streams the samples
// through MeasureStream. Nothing of the run's size is allocated.
Verified verify_motion(const PlanContext& cx, const Probe& p, const Motion& m, const VerifyWants& wants,
                       std::span<const double> knot_t, std::optional<double> time_step) {
  SimulationOptions opt;
  opt.length_m = cx.L;
  opt.keep_series = false;
  opt.time_step_s = time_step;
  opt.step_at_samples = cx.verify_at_samples;
  opt.block_samples = cx.in.verification_block_samples;
  opt.threads = inner_threads(cx);  // the input side of the steps beside the recurrence: the same result
  const bool summary_only = !wants_samples(wants) && cx.in.measure == DeviationMeasure::form;
  std::optional<MeasureStream> stream;
  if (!summary_only) {
    stream.emplace(cx, p, wants, knot_t);
    opt.on_block = [&](const SimulationBlock& b) { stream->add_block(b); };
  }
  SimulationResult r;
  try {
    r = simulate(p, cx.vsurf, m, opt);
  } catch (const InputError& e) {
    // The simulation's own limits (its step is the planner's choice, not the caller's): the plan asks
    // for a scan too slow to verify, which the caller answers through the plan's inputs.
    if (!e.parameter().starts_with("SimulationOptions.")) throw;
    throw InputError("the planned motion", format_quantity(m.time_at(cx.L), Quantity::time) + " long",
                     fmt::format("is too long to verify by simulation ({}): loosen PlanInput.tolerance_m, or raise "
                                 "PlanInput.min_velocity_m_s or PlanInput.max_velocity_m_s",
                                 e.rule().substr(0, e.rule().find(": "))));
  }
  Verified out;
  out.duration = r.duration_s;
  out.time_step = r.time_step_s;
  if (summary_only) {
    out.max_abs = std::max(r.max_abs_deviation_m, 0.0);
    out.position = r.max_abs_deviation_position_m;
    return out;
  }
  stream->finish(out);
  return out;
}

}  // namespace

// Velocity table motion from knots in surface coordinates: x_i - x_0 in a copy taken over by the motion
// (reserved and appended, not zeroed first; table_motion's x_i - x_0 of it subtracts 0, the same values).
Motion table_from(const std::vector<double>& x, const std::vector<double>& v) {
  std::vector<double> xr;
  xr.reserve(x.size());
  const double x0 = x.empty() ? 0.0 : x.front();
  for (const double xv : x) xr.push_back(xv - x0);
  return table_motion(std::move(xr), v);
}

// The verification step. The engine's default for a sampled profile is one step per sample
// interval (exact for the piecewise-linear input at uniform velocity). A profile smoothed at cutoff
// lambda_c holds no content shorter than about lambda_c/3 (ISO 16610-21 transmission
// exp(-pi (alpha lambda_c/lambda)^2) = 0.2 % there), so it is stepped like an analytic surface, for
// a motion of top speed V:
//   dt <= T_n / 100,   V dt <= lambda_c / 300   (100 steps per shortest retained wavelength),
//   dt <= sqrt(8e-3 T / (V^2 C + a_max G)): the first-order hold's error, at most
//        dt^2 max|d^2 z_m/dt^2| / 8 with d^2 z_m/dt^2 = v^2 z'' + a z', stays below 1e-3 of the
//        tolerance T (C = max|z''|, G = max|z'| over the grid);
// never finer than one step per sample interval (the default). Between its samples the smoothed
// profile is linear with slope changes of order dx z'', which the same bound covers.
// A profile verified as samples (as given, or the tip envelope) is linear between its samples, with
// a kink of slope change dm_i at sample i. Stepped uniformly in time, the grid points would not fall
// on the samples (the first-order hold cuts a kink it straddles, and max |e| is read between
// kinks), which needed a travel per step of clamp(4e-3 T / max dm, dx_min / 16, dx_min) at the top
// speed (session 8). It is instead stepped at its samples (SimulationOptions::step_at_samples): the
// breakpoints are the times the motion crosses the samples, each step holds the input quadratic in
// time (exact for the polyline under a velocity table whose knots are samples), and a step is at
// most T_n / 100; e is read exactly at every sample, where |e| has its kinks.
Verified verify_with(const PlanContext& cx, const Motion& m, const VerifyWants& wants) {
  return verify_with_probe(cx, cx.p, m, wants);
}

namespace {

// The verification step for motion m of probe q (see above); 0: the engine's own (choose_time_step).
double verification_step(const PlanContext& cx, const Probe& q, const Motion& m) {
  double dt = 0;
  const double V = m.max_velocity();
  const double Tn = std::min(cx.Tn, 2 * std::numbers::pi / q.natural_frequency_rad_s);
  // A profile verified as samples is stepped at them (verify_motion): the engine's cap T_n / 100.
  if (cx.verify_at_samples) return 0;
  if (cx.step_length_m > 0 && V > 0) {
    dt = std::min(Tn / 100, cx.step_length_m / V);
    const double zdd = V * V * cx.max_curvature_1_m + cx.in.max_acceleration_m_s2 * cx.max_slope;
    if (zdd > 0) dt = std::min(dt, std::sqrt(8e-3 * cx.in.tolerance_m / zdd));
    dt = std::max(dt, cx.sample_dx_m / V);
  }
  return dt;
}

}  // namespace

// For another model q of the probe (the robust plan): the same steps, at q's natural period where it is shorter.
Verified verify_with_probe(const PlanContext& cx, const Probe& q, const Motion& m, const VerifyWants& wants) {
  if (wants.knots) throw std::logic_error("verify_with: knot readings need the table (verify_table)");
  const double dt = verification_step(cx, q, m);
  return verify_motion(cx, q, m, wants, {}, dt > 0 ? std::optional<double>(dt) : std::nullopt);
}

std::vector<double> knot_times(const std::vector<double>& x, const std::vector<double>& v) {
  std::vector<double> t(x.size(), 0.0);
  for (std::size_t i = 0; i + 1 < x.size(); ++i) t[i + 1] = t[i] + 2 * (x[i + 1] - x[i]) / (v[i] + v[i + 1]);
  return t;
}

Verified verify_table(const PlanContext& cx, const std::vector<double>& x, const std::vector<double>& v,
                      const VerifyWants& wants) {
  const Motion m = table_from(x, v);
  const double dt = verification_step(cx, cx.p, m);
  // The knot times: with x_0 = 0 the motion's own (from_velocity_table runs knot_times' recurrence on
  // the same doubles, x_i - 0 = x_i: the same values, not computed and stored again), else knot_times.
  std::vector<double> own_t;
  std::span<const double> knot_t;
  if (wants.knots) {
    if (!x.empty() && x.front() == 0 && m.knot_times().size() == x.size()) {
      knot_t = m.knot_times();
    } else {
      own_t = knot_times(x, v);
      knot_t = own_t;
    }
  }
  return verify_motion(cx, cx.p, m, wants, knot_t, dt > 0 ? std::optional<double>(dt) : std::nullopt);
}

}  // namespace scanbound::plan_steps

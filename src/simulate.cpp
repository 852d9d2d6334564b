#include "scanbound/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <type_traits>
#include <unsupported/Eigen/MatrixFunctions>

#include "detail/foh_chunked.hpp"
#include "detail/huge_pages.hpp"
#include "scanbound/local_model.hpp"
#include "scanbound/error.hpp"
#include "scanbound/filter.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

DiscreteSystem discretize_foh(const Probe& p, double dt) {
  validate(p);
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError("time_step_s", format_value(dt), "must be a finite time > 0");
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  // State x = [z_m, dz_m/dt]:  x' = A x + B u,  A = [[0, 1], [-w_n^2, -2 xi w_n]],  B = [0, w_n^2].
  // Augmented matrix for an input linear over the step, u(s) = u_k + (u_{k+1} - u_k) s/dt:
  //   M = [[A dt, B dt, 0], [0, 0, 1], [0, 0, 0]],
  //   expm(M) = [[phi, gamma0, gamma1], [0, 1, 1], [0, 0, 1]]
  // with phi = e^{A dt}, gamma0 = int_0^dt e^{A s} ds B, gamma1 = int_0^dt e^{A (dt - s)} B s/dt ds.
  // A dt mixes entries dt and w_n^2 dt, whose ratio w_n^2 can be 1e11: the exponential is accurate
  // relative to its norm, so the small entries (phi_01 ~ dt) would lose up to 11 digits at high w_n
  // (a 48 kHz probe at dt = 1e-3/w_n drifted by 1.6e-5 of the amplitude). It is therefore taken in the
  // scaled state y = S^{-1} x, S = diag(1, w_n), where every entry of the matrix is O(h), h = w_n dt:
  //   A_s dt = [[0, h], [-h, -2 xi h]],  B_s dt = [0, h],
  // and transformed back: phi = S phi_s S^{-1}, gamma = S gamma_s.
  const double h = wn * dt;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 1) = h;
  M(1, 0) = -h;
  M(1, 1) = -2 * xi * h;
  M(1, 2) = h;
  M(2, 3) = 1.0;
  const Eigen::Matrix4d E = M.exp();
  DiscreteSystem s;
  s.phi << E(0, 0), E(0, 1) / wn, wn * E(1, 0), E(1, 1);
  s.gamma0 << E(0, 2), wn * E(1, 2);
  s.gamma1 << E(0, 3), wn * E(1, 3);
  s.time_step_s = dt;
  return s;
}

void filter_foh(const DiscreteSystem& sys, std::span<const double> input, std::span<double> output,
                unsigned threads) {
  if (output.size() != input.size())
    throw InputError("output", std::to_string(output.size()), "must have the size of the input");
  // The chunked recurrence (detail/foh_chunked.hpp) with simulate()'s chunks, so that the two agree
  // to the bit; it reads a group's inputs before writing its outputs, so output may alias input.
  detail::chunked_filter(sys, input, output, detail::ChunkedFoh::default_chunk, threads);
}

std::vector<double> filter_foh(const DiscreteSystem& sys, std::span<const double> input, unsigned threads) {
  // A large output buffer gets huge pages before its first touch (detail/huge_pages.hpp).
  std::vector<double> out;
  detail::resize_with_huge_pages(out, input.size());
  filter_foh(sys, input, out, threads);
  return out;
}

double choose_time_step(const Probe& p, const Surface& s, const Motion& m) {
  validate(p);
  const double tn = 2 * std::numbers::pi / p.natural_frequency_rad_s;
  double dt = tn / 100;
  const double feature = s.shortest_feature();
  const double vmax = m.max_velocity();
  if (std::isfinite(feature) && vmax > 0) {
    // Analytic content: 100 steps per shortest period (the sampled maximum of a sine then lies
    // within 5e-4 of the true one). A sampled profile is linear between its samples, so one step per
    // sample interval resolves it (exact at uniform velocity when aligned).
    const double per = s.sampled() ? 1.0 : 100.0;
    dt = std::min(dt, feature / vmax / per);
  }
  return dt;
}

namespace {
// The x range [from, to] [m] common to the sampled components of a surface (the whole line if none).
std::pair<double, double> sampled_range(const Surface& s) {
  if (const SampledProfile* p = s.sampled()) return {p->x.front(), p->x.back()};
  std::pair<double, double> r{-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const auto parts = s.components();
  if (parts.size() > 1)
    for (const auto& c : parts) {
      const auto [a, b] = sampled_range(c);
      r = {std::max(r.first, a), std::min(r.second, b)};
    }
  return r;
}
}  // namespace

namespace {

// Step 1: the time grid. The scan runs for the given duration, else until x reaches the length (the
// given one, else the surface's); the step is the given one, else choose_time_step's, then shrunk so
// that n - 1 whole steps cover the duration exactly.
struct TimeGrid {
  double length = 0;    // [m]
  double duration = 0;  // [s]
  double dt = 0;        // [s]
  std::size_t n = 0;    // samples
};
TimeGrid time_grid(const Probe& p, const Surface& s, const Motion& m, const SimulationOptions& opt) {
  if (opt.length_m && !(*opt.length_m > 0 && std::isfinite(*opt.length_m)))
    throw InputError("SimulationOptions.length_m", format_value(*opt.length_m), "must be a finite length > 0");
  TimeGrid g;
  g.length = opt.length_m.value_or(s.length());
  if (opt.duration_s && !(*opt.duration_s > 0 && std::isfinite(*opt.duration_s)))
    throw InputError("SimulationOptions.duration_s", format_value(*opt.duration_s), "must be a finite time > 0");
  g.duration = opt.duration_s.value_or(0);
  if (!opt.duration_s) {
    if (!(g.length > 0))
      throw InputError("SimulationOptions.length_m", "0",
                       "is required: the surface has no natural length; give SimulationOptions.length_m (e.g. 10mm)");
    g.duration = m.time_at(g.length);
    if (!std::isfinite(g.duration))
      throw InputError("motion", m.description(),
                       fmt::format("never reaches the scan length {}", format_quantity(g.length, Quantity::length)));
  }
  if (opt.time_step_s && !(*opt.time_step_s > 0 && std::isfinite(*opt.time_step_s)))
    throw InputError("SimulationOptions.time_step_s", format_value(*opt.time_step_s), "must be a finite time > 0");
  g.dt = opt.time_step_s ? *opt.time_step_s : choose_time_step(p, s, m);
  const double steps = std::ceil(g.duration / g.dt - 1e-9);
  // Only a kept series is held in memory: 7 or 8 columns (t, x, v, a, z, z_m, e, e_local) of doubles.
  // A summary-only run holds a few blocks, whatever its length.
  if (opt.keep_series) {
    constexpr double series_bytes_per_sample = 8 * sizeof(double);
    const double needed = (steps + 1) * series_bytes_per_sample;
    const std::string hint = "or SimulationOptions.keep_series = false (the summary alone streams in constant memory)";
    if (steps + 1 > static_cast<double>(opt.max_samples))
      throw InputError("SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                       fmt::format("gives {:.3g} samples over {}, more than the limit {} of a kept series (it would need "
                                   "about {} of memory): use a larger SimulationOptions.time_step_s, a shorter "
                                   "SimulationOptions.length_m, {}",
                                   steps + 1, format_quantity(g.duration, Quantity::time), opt.max_samples,
                                   format_bytes(needed), hint));
    const double max_samples_in_memory = opt.limits.max_memory_bytes / series_bytes_per_sample;
    require_memory(needed, opt.limits, "SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                   fmt::format("a series of {:.3g} samples over {}", steps + 1, format_quantity(g.duration, Quantity::time)),
                   fmt::format("give a SimulationOptions.time_step_s of at least {}, a shorter SimulationOptions.length_m, {}",
                               format_quantity(g.duration / std::max(1.0, max_samples_in_memory - 1), Quantity::time),
                               hint));
  }
  // Every run is bounded in time: its steps are model evaluations (WorkLimits.max_evaluations, about
  // a minute), kept or not.
  require_evaluations(steps + 1, opt.limits, "SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                      fmt::format("simulation steps over {}", format_quantity(g.duration, Quantity::time)),
                      "use a larger SimulationOptions.time_step_s or a shorter SimulationOptions.length_m");
  if (!(steps + 1 < 9e15))  // the sample index stays an exact integer in a double
    throw InputError("SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                     fmt::format("gives {:.3g} samples over {}: use a larger SimulationOptions.time_step_s", steps + 1,
                                 format_quantity(g.duration, Quantity::time)));
  g.n = static_cast<std::size_t>(std::max(1.0, steps)) + 1;
  if (g.duration > 0) g.dt = g.duration / static_cast<double>(g.n - 1);
  return g;
}

// Step 2: the derivatives of the local estimate: the surface's own, or for sampled data those of its
// Gaussian mean line (the same smoothing the planner applies); without one, no estimate. Records in
// r which derivatives were used, or why there is no estimate.
struct LocalSetup {
  bool on = false;
  Surface deriv;  // the surface whose slope and curvature the estimate uses
  double from = -std::numeric_limits<double>::infinity(), to = std::numeric_limits<double>::infinity();  // [m]
};
LocalSetup local_setup(const Surface& s, const SimulationOptions& opt, SimulationResult& r) {
  LocalSetup ls{opt.local_estimate, s};
  if (!ls.on) return ls;
  if (opt.local_cutoff_m && !(*opt.local_cutoff_m >= 0 && std::isfinite(*opt.local_cutoff_m)))
    throw InputError("SimulationOptions.local_cutoff_m", format_value(*opt.local_cutoff_m),
                     "must be a finite length >= 0 (0 for none; not given for the default)");
  r.local_derivatives = "the surface's analytic slope and curvature";
  if (has_sampled_component(s)) {
    // The filter's default cutoff, the planner's default_plan_cutoff_m (plan.hpp is a layer above this
    // one; test_simulate.cpp holds the two equal).
    const double cutoff = opt.local_cutoff_m.value_or(GaussianFilterOptions{}.cutoff_m);
    const auto [from, to] = sampled_range(s);
    const double span = to - from;
    if (cutoff == 0) {
      ls.on = false;
      r.local_derivatives = "none: a sampled profile's slope and curvature need a smoothing cutoff (the raw "
                            "samples' differences are dominated by their noise and steps); give one, e.g. 0.25 mm";
    } else if (cutoff > span && !opt.local_cutoff_m) {
      ls.on = false;
      r.local_derivatives = fmt::format("none: the profile ({}) is shorter than the default cutoff {} of the "
                                        "mean line its slope and curvature would come from; give a shorter cutoff",
                                        format_quantity(span, Quantity::length), format_quantity(cutoff, Quantity::length));
    } else {
      ls.deriv = mean_line_surface(s, cutoff);
      r.local_cutoff_m = cutoff;
      // Within the kernel's reach (truncation x cutoff) of an end the filter's weights are cut and
      // renormalised: the mean line keeps the local mean there, not the slope and curvature (on a
      // 40 um / 4 mm waviness at 30 mm/s its e_local was 0.5 um off within 0.2 mm of the ends, against
      // 0.34 um of signal). The maximum is taken where the kernel is whole.
      const double reach = GaussianFilterOptions{}.truncation * cutoff;
      ls.from = from + reach;
      ls.to = to - reach;
      r.local_derivatives = fmt::format("the slope and curvature of the ISO 16610-21 Gaussian mean line at cutoff {} "
                                        "(three-point differences; wavelengths below the cutoff are not in the "
                                        "estimate); its maximum is taken over x = {} .. {}, where the filter's kernel "
                                        "is not cut by the profile's ends",
                                        format_quantity(cutoff, Quantity::length), format_quantity(ls.from, Quantity::length),
                                        format_quantity(ls.to, Quantity::length));
      if (!(ls.to > ls.from)) {
        ls.on = false;
        r.local_cutoff_m = 0;
        r.local_derivatives = fmt::format("none: the profile ({}) is shorter than twice the cutoff {}, so its mean "
                                          "line is cut by the ends everywhere; give a shorter cutoff",
                                          format_quantity(span, Quantity::length), format_quantity(cutoff, Quantity::length));
      }
    }
  }
  r.local_estimate_computed = ls.on;
  return ls;
}

}  // namespace

namespace {

// Step 4 (with SimulationOptions::peak_spacing_m): the indicated height of every complete period,
// found while the samples stream by, with the values of analysis.cpp period_peaks on the kept
// series to the bit. Period k (a = (k-1) l, b = k l) takes the samples from the first with x >= a
// up to the last before the first with x > b; x does not decrease, so a sample at x = b belongs to
// periods k and k + 1: two periods are open at once (`cur`, k, and `nxt`, k + 1). Each remembers its
// largest z_m (the first of equals) with the samples on either side of it, for the parabola.
class PeakStream {
 public:
  PeakStream(const Motion& m, double spacing, double x_end)
      : m_(m), l_(spacing), complete_(static_cast<int>(std::floor(x_end / spacing * (1 + 1e-12)))) {}

  // Sample j (in order, from 0): position x [m], indicated height zm [m], time t [s].
  void add(std::size_t j, double x, double zm, double t) {
    for (Candidate* c : {&cur_, &nxt_})
      if (c->want_next && j == c->j + 1) {
        c->next = {x, zm, t};
        c->has_next = true;
        c->want_next = false;
      }
    while (k_ <= complete_ && x > b(k_)) {  // period k is over (or had no samples)
      close(cur_, k_);
      cur_ = nxt_;
      nxt_ = {};
      ++k_;
    }
    if (k_ <= complete_) {
      if (x >= a(k_)) feed(cur_, j, x, zm, t);
      if (k_ + 1 <= complete_ && x >= a(k_ + 1)) feed(nxt_, j, x, zm, t);
    }
    prev_ = {x, zm, t};
    have_prev_ = true;
  }

  // Samples j0 .. j0 + count - 1. Fast path: a run of samples strictly inside the open period
  // (a <= x < b, so in no other period) with no neighbour pending is only a running maximum.
  void add_block(std::size_t j0, const double* x, const double* zm, const double* t, std::size_t count) {
    std::size_t q = 0;
    while (q < count) {
      if (k_ <= complete_ && !cur_.want_next && !nxt_.want_next && x[q] >= a(k_) && x[q] < b(k_)) {
        const double bk = b(k_);
        double best = cur_.best;
        std::size_t e = q, qb = count;
        for (; e < count && x[e] < bk; ++e)  // x does not decrease: every x[e] >= a
          if (zm[e] > best) {
            best = zm[e];
            qb = e;
          }
        if (qb < count) {
          cur_.best = best;
          cur_.j = j0 + qb;
          cur_.at = {x[qb], zm[qb], t[qb]};
          cur_.has_prev = qb > 0 || have_prev_;
          if (qb > 0) cur_.prev = {x[qb - 1], zm[qb - 1], t[qb - 1]};
          else cur_.prev = prev_;
          cur_.has_next = qb + 1 < e;
          cur_.want_next = !cur_.has_next;
          if (cur_.has_next) cur_.next = {x[qb + 1], zm[qb + 1], t[qb + 1]};
        }
        prev_ = {x[e - 1], zm[e - 1], t[e - 1]};
        have_prev_ = true;
        q = e;
        continue;
      }
      add(j0 + q, x[q], zm[q], t[q]);
      ++q;
    }
  }

  std::vector<PeakHeight> finish() {
    if (k_ <= complete_) close(cur_, k_);
    if (k_ + 1 <= complete_) close(nxt_, k_ + 1);
    return std::move(out_);
  }

 private:
  struct Sample {
    double x = 0, zm = 0, t = 0;
  };
  struct Candidate {
    double best = -std::numeric_limits<double>::infinity();
    std::size_t j = 0;
    Sample at, prev, next;
    bool has_prev = false, has_next = false, want_next = false;
  };
  double a(int k) const { return (k - 1) * l_; }
  double b(int k) const { return k * l_; }
  void feed(Candidate& c, std::size_t j, double x, double zm, double t) {
    if (zm > c.best) {
      c.best = zm;
      c.j = j;
      c.at = {x, zm, t};
      c.prev = prev_;
      c.has_prev = have_prev_;
      c.has_next = false;
      c.want_next = true;
    }
  }
  // As period_peaks: the sampled maximum, refined by the parabola through its neighbours when both
  // lie in the period.
  void close(const Candidate& c, int k) {
    if (!(c.best > -std::numeric_limits<double>::infinity())) return;
    PeakHeight best{k, c.at.x, m_.velocity(c.at.t), c.at.zm};
    if (c.has_prev && c.has_next && c.prev.x >= a(k) && c.next.x <= b(k)) {
      const double ym = c.prev.zm, y0 = c.at.zm, yp = c.next.zm;
      const double den = ym - 2 * y0 + yp;
      if (den < 0) {
        const double delta = 0.5 * (ym - yp) / den;
        best.indicated_height_m = y0 - 0.25 * (ym - yp) * delta;
        const Sample& side = delta < 0 ? c.prev : c.next;
        const double f = std::fabs(delta);
        best.position_m = c.at.x + f * (side.x - c.at.x);
        const double v0 = best.velocity_m_s;
        best.velocity_m_s = v0 + f * (m_.velocity(side.t) - v0);
      }
    }
    if (std::isfinite(best.indicated_height_m)) out_.push_back(best);
  }

  const Motion& m_;
  double l_;
  int complete_;
  int k_ = 1;
  Candidate cur_, nxt_;
  Sample prev_;
  bool have_prev_ = false;
  std::vector<PeakHeight> out_;
};

}  // namespace

// The pipeline: time grid (step 1), local-estimate setup (step 2), then step 3, the loop over groups
// of samples (each: the input a block at a time, the chunked recurrence over the group, the summary
// of e, then a block at a time the local estimate, the peaks (step 4) and the kept series), and the
// summary. Nothing in it grows with the run unless the series is kept.
SimulationResult simulate(const Probe& p, const Surface& s, const Motion& m, const SimulationOptions& opt) {
  validate(p);
  const TimeGrid g = time_grid(p, s, m, opt);
  if (opt.peak_spacing_m && !(*opt.peak_spacing_m > 0 && std::isfinite(*opt.peak_spacing_m)))
    throw InputError("SimulationOptions.peak_spacing_m", format_value(*opt.peak_spacing_m),
                     "must be a finite length > 0 (the surface's period)");
  if (opt.block_samples && *opt.block_samples == 0)
    throw InputError("SimulationOptions.block_samples", "0", "must be at least 1 sample");
  const std::size_t n = g.n;
  const double dt = g.dt;
  const DiscreteSystem sys = discretize_foh(p, dt);
  const double x0 = s.start();

  SimulationResult r;
  const LocalSetup ls = local_setup(s, opt, r);
  const bool local = ls.on, keep = opt.keep_series, observed = static_cast<bool>(opt.on_block);
  r.samples = n;
  r.duration_s = dt * static_cast<double>(n - 1);
  r.time_step_s = dt;
  auto& S = r.series;
  if (keep) {
    for (auto* v : {&S.t, &S.x, &S.v, &S.a, &S.z, &S.z_m, &S.e}) detail::resize_with_huge_pages(*v, n);
    if (local) detail::resize_with_huge_pages(S.e_local, n);
  }
  // t_k = k dt (k as a signed integer: the same double for k < 2^53, converted without unsigned
  // fix-ups), x_k = x0 + x(t_k).
  const auto time_of = [dt](std::size_t k) { return dt * static_cast<double>(static_cast<std::int64_t>(k)); };
  std::optional<PeakStream> peaks;
  if (opt.peak_spacing_m) peaks.emplace(m, *opt.peak_spacing_m, x0 + m.position(time_of(n - 1)));
  const LocalModel lm = local_model(p, DeviationMeasure::form);

  constexpr std::size_t chunk = detail::ChunkedFoh::default_chunk;
  const std::size_t G = detail::ChunkedFoh::lanes * chunk;
  const std::size_t B = std::min(G, opt.block_samples.value_or(G));
  std::vector<double> tb(G), xb(G), ub(G), zb(G), eb(G);  // one group: t, x, z, z_m, e
  std::vector<double> iota(G);
  for (std::size_t i = 0; i < G; ++i) iota[i] = static_cast<double>(i);
  std::vector<double> vb, ab, sb, cb, lb;                 // one block: v, a, z', z'', e_local
  if (keep || local || observed) vb.resize(B), ab.resize(B);
  if (local) sb.resize(B), cb.resize(B), lb.resize(B);
  std::optional<detail::ChunkedFoh> foh;
  double sum_sq = 0, max_abs = -1, max_local = -1, max_local_pos = 0;
  std::size_t max_k = n;
  // Progress about 200 times over the run, after a group (nothing per sample).
  const std::size_t groups = (n + G - 1) / G, report_every = std::max<std::size_t>(1, groups / 200);
  for (std::size_t s0 = 0; s0 < n; s0 += G) {
    if (opt.progress && s0 > 0 && (s0 / G) % report_every == 0) opt.progress(static_cast<double>(s0) / static_cast<double>(n));
    const std::size_t len = std::min(G, n - s0);
    // (a) the input, a block at a time: one virtual call per block and column (and the sine's
    // vector form), none per sample.
    for (std::size_t o = 0; o < len; o += B) {
      const std::size_t bl = std::min(B, len - o);
      const std::span<double> tt(tb.data() + o, bl), xx(xb.data() + o, bl), uu(ub.data() + o, bl);
      // k = (s0 + o) + i as a double sum of two integers (exact below 2^53, so the same double as
      // time_of's conversion), which vectorizes where the integer conversion does not
      const double base = static_cast<double>(static_cast<std::int64_t>(s0 + o));
      for (std::size_t i = 0; i < bl; ++i) tt[i] = dt * (base + iota[i]);
      m.positions(tt, xx);
      for (double& x : xx) x = x0 + x;
      s.heights(xx, uu);
    }
    // (b) the recurrence: whole groups chunked (detail/foh_chunked.hpp), the last part sequentially.
    if (!foh) foh.emplace(sys, ub[0], chunk);
    if (len == G)
      foh->run_group(ub.data(), zb.data());
    else
      foh->run_sequential(ub.data(), zb.data(), len);
    // (c) e = z_m - z, its sum of squares in four interleaved partial sums per group (added in a
    // fixed order: the result depends on the sample index only), and its largest magnitude, the
    // first of equals.
    double acc[4] = {0, 0, 0, 0}, gmax[4] = {-1, -1, -1, -1};
    std::size_t i = 0;
    for (; i + 4 <= len; i += 4)
      for (std::size_t q = 0; q < 4; ++q) {
        const double e = zb[i + q] - ub[i + q];
        eb[i + q] = e;
        acc[q] += e * e;
        const double ae = std::fabs(e);
        gmax[q] = ae > gmax[q] ? ae : gmax[q];
      }
    for (std::size_t q = 0; i < len; ++i, ++q) {
      const double e = zb[i] - ub[i];
      eb[i] = e;
      acc[q] += e * e;
      const double ae = std::fabs(e);
      gmax[q] = ae > gmax[q] ? ae : gmax[q];
    }
    sum_sq += (acc[0] + acc[1]) + (acc[2] + acc[3]);
    const double group_max = std::max(std::max(gmax[0], gmax[1]), std::max(gmax[2], gmax[3]));
    if (group_max > max_abs) {
      std::size_t j = 0;
      while (!(std::fabs(eb[j]) == group_max)) ++j;
      max_abs = group_max;
      max_k = s0 + j;
    }
    // (d) a block at a time: v and a, the local estimate, the peaks, the kept series.
    if (!(keep || local || peaks || observed)) continue;
    for (std::size_t o = 0; o < len; o += B) {
      const std::size_t bl = std::min(B, len - o);
      const std::span<const double> tt(tb.data() + o, bl), xx(xb.data() + o, bl);
      const std::span<double> vv(vb.data(), keep || local || observed ? bl : 0), aa(ab.data(), keep || local ? bl : 0);
      m.velocities(tt.first(vv.size()), vv);
      m.accelerations(tt.first(aa.size()), aa);
      if (local) {
        // e ~ -tau z' v - (1 - 4 xi^2)(z'' v^2 + z' a)/w_n^2 at the tip's position (deviation.hpp
        // local_deviation, the same products), with the derivatives a block at a time.
        ls.deriv.slopes(xx, {sb.data(), bl});
        ls.deriv.curvatures(xx, {cb.data(), bl});
        for (std::size_t q = 0; q < bl; ++q) {
          const double zdot = sb[q] * vv[q], zddot = cb[q] * vv[q] * vv[q] + sb[q] * aa[q];
          lb[q] = -lm.tau_s * zdot - lm.k_s2 * zddot;
        }
        for (std::size_t q = 0; q < bl; ++q)
          if (std::fabs(lb[q]) > max_local && xx[q] >= ls.from && xx[q] <= ls.to) {
            max_local = std::fabs(lb[q]);
            max_local_pos = xx[q];
          }
      }
      if (peaks) peaks->add_block(s0 + o, xx.data(), zb.data() + o, tt.data(), bl);
      if (observed)
        opt.on_block(SimulationBlock{s0 + o, tt, xx, {vb.data(), bl}, {ub.data() + o, bl}, {zb.data() + o, bl},
                                     {eb.data() + o, bl}});
      if (keep) {
        const auto put = [&](std::vector<double>& col, const double* from) {
          std::copy(from, from + bl, col.begin() + static_cast<std::ptrdiff_t>(s0 + o));
        };
        put(S.t, tb.data() + o);
        put(S.x, xb.data() + o);
        put(S.v, vb.data());
        put(S.a, ab.data());
        put(S.z, ub.data() + o);
        put(S.z_m, zb.data() + o);
        put(S.e, eb.data() + o);
        if (local) put(S.e_local, lb.data());
      }
    }
  }
  // max |e| remembers its sample index only; its position x0 + x(t_k) is evaluated once here (the
  // motion is deterministic, so this is the same value).
  if (local) {
    r.max_abs_local_deviation_m = max_local;
    r.max_abs_local_deviation_position_m = max_local_pos;
  }
  r.max_abs_deviation_m = max_abs;
  r.max_abs_deviation_position_m = max_k < n ? x0 + m.position(time_of(max_k)) : 0.0;
  r.rms_deviation_m = std::sqrt(sum_sq / static_cast<double>(n));
  if (peaks) r.peaks = peaks->finish();
  // The mean square is finite only when every sample's deviation is (and its square does not
  // overflow): one check for the whole series (finite.hpp).
  require_finite(FiniteCheck("SimulationResult",
                             [&] {
                               return fmt::format(
                                   "the surface {} scanned by the motion {} (probe {}, f_n = {:g} Hz, xi = {:g})",
                                   s.description(), m.description(), p.name,
                                   p.natural_frequency_rad_s / (2 * std::numbers::pi), p.damping_ratio);
                             }),
                 r);
  return r;
}

void require_finite(const FiniteCheck& check, const SimulationResult& r) {
  check("rms_deviation_m", r.rms_deviation_m)("duration_s", r.duration_s)("time_step_s", r.time_step_s)(
      "max_abs_deviation_m", r.max_abs_deviation_m)("max_abs_deviation_position_m", r.max_abs_deviation_position_m)(
      "local_cutoff_m", r.local_cutoff_m);
  if (r.local_estimate_computed)
    check("max_abs_local_deviation_m", r.max_abs_local_deviation_m)("max_abs_local_deviation_position_m",
                                                                    r.max_abs_local_deviation_position_m);
}

}  // namespace scanbound

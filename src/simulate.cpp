#include "scanbound/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <type_traits>
#include <unsupported/Eigen/MatrixFunctions>

#include "detail/foh.hpp"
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

void filter_foh(const DiscreteSystem& sys, std::span<const double> input, std::span<double> output) {
  if (output.size() != input.size())
    throw InputError("output", std::to_string(output.size()), "must have the size of the input");
  // Reading u_{k+1} happens before writing output k, so output may alias input.
  detail::run_foh(
      sys, input.size(), [&](std::size_t k) { return input[k]; },
      [&](std::size_t k, double zm, double) { output[k] = zm; });
}

std::vector<double> filter_foh(const DiscreteSystem& sys, std::span<const double> input) {
  // A large output buffer gets huge pages before its first touch (detail/huge_pages.hpp).
  std::vector<double> out;
  detail::resize_with_huge_pages(out, input.size());
  filter_foh(sys, input, out);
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
  if (steps + 1 > static_cast<double>(opt.max_samples))
    throw InputError("SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                     fmt::format("gives {:.3g} samples over {}, more than the limit {}: use a larger "
                                 "SimulationOptions.time_step_s or a shorter SimulationOptions.length_m",
                                 steps + 1, format_quantity(g.duration, Quantity::time), opt.max_samples));
  // The series hold at most 8 columns (t, x, v, a, z, z_m, e, e_local) of doubles.
  constexpr double series_bytes_per_sample = 8 * sizeof(double);
  const double max_samples_in_memory = opt.limits.max_memory_bytes / series_bytes_per_sample;
  require_memory((steps + 1) * series_bytes_per_sample, opt.limits, "SimulationOptions.time_step_s",
                 format_quantity(g.dt, Quantity::time),
                 fmt::format("{:.3g} samples over {}", steps + 1, format_quantity(g.duration, Quantity::time)),
                 fmt::format("give a SimulationOptions.time_step_s of at least {} or a shorter SimulationOptions.length_m",
                             format_quantity(g.duration / std::max(1.0, max_samples_in_memory - 1), Quantity::time)));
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

// The pipeline: time grid (step 1), local-estimate setup (step 2), then step 3, the block loop, and
// the summary. The loop stays in this function on purpose (about 90 lines): its sink is a lambda over
// the loop's locals with compile-time keep/local flags, which keeps the accumulators in registers and
// the summary-only loop free of calls; split across functions they would go through memory.
SimulationResult simulate(const Probe& p, const Surface& s, const Motion& m, const SimulationOptions& opt) {
  validate(p);
  const TimeGrid g = time_grid(p, s, m, opt);
  const std::size_t n = g.n;
  const double dt = g.dt;
  const DiscreteSystem sys = discretize_foh(p, dt);
  const double x0 = s.start();

  SimulationResult r;
  const LocalSetup ls = local_setup(s, opt, r);
  const bool local = ls.on;
  const Surface& deriv = ls.deriv;
  const double local_from = ls.from, local_to = ls.to;
  r.samples = n;
  r.duration_s = dt * static_cast<double>(n - 1);
  r.time_step_s = dt;
  auto& S = r.series;
  if (opt.keep_series) {
    for (auto* v : {&S.t, &S.x, &S.v, &S.a, &S.z, &S.z_m, &S.e}) detail::resize_with_huge_pages(*v, n);
    if (local) detail::resize_with_huge_pages(S.e_local, n);
  }
  // The input is evaluated a block at a time: t_k = k dt, x_k = x0 + x(t_k) by Motion::positions,
  // u_k = z(x_k) by Surface::heights (one virtual call per block instead of two per sample, and the
  // sine's vector form), then the recurrence runs over the block with no call in its loop. The
  // buffers are a ring of two blocks: the recurrence reads u_{k+1} before it hands over sample k, so
  // sample k may lie in the block before the newest one, whose t_k and x_k are still in the other half.
  constexpr std::size_t block = 1024, mask = 2 * block - 1;  // block even: see FohKernel
  std::vector<double> tb(2 * block), xb(2 * block), zb(2 * block);
  std::size_t next = 0;  // first sample not evaluated yet
  auto fill = [&] {
    const std::size_t len = std::min(block, n - next), off = next & mask;
    const std::span<double> tt(tb.data() + off, len), xx(xb.data() + off, len), zz(zb.data() + off, len);
    // k as a signed integer: the same double (k < 2^53), converted without unsigned fix-ups
    for (std::size_t i = 0; i < len; ++i) tt[i] = dt * static_cast<double>(static_cast<std::int64_t>(next + i));
    m.positions(tt, xx);
    for (double& x : xx) x = x0 + x;
    s.heights(xx, zz);
    next += len;
  };
  const auto input = [&](std::size_t k) { return zb[k & mask]; };
  // Summary: max |e| remembers its sample index only; its position x0 + x(t_k) is evaluated once at
  // the end (the motion is deterministic, so this is the same value).
  double max_abs_out = -1, sum_sq_out = 0, max_local = -1, max_local_pos = 0;
  std::size_t max_k_out = n;
  // keep_series and local_estimate are compile-time flags of the sink, so that the summary-only
  // loop has no calls in it (a call clobbers every vector register: the state would live on the
  // stack). The accumulators are locals of the loop's function, kept in registers.
  auto run = [&](auto keep, auto local) {
    double max_abs = -1, sum_sq = 0;
    std::size_t max_k = n;
    const auto sink = [&](std::size_t k, double zm, double z) {
      const double e = zm - z;
      sum_sq += e * e;
      if (std::fabs(e) > max_abs) {
        max_abs = std::fabs(e);
        max_k = k;
      }
      if constexpr (keep) {
        const double t = tb[k & mask];
        S.t[k] = t;
        S.x[k] = xb[k & mask];
        S.v[k] = m.velocity(t);
        S.a[k] = m.acceleration(t);
        S.z[k] = z;
        S.z_m[k] = zm;
        S.e[k] = e;
      }
      if constexpr (local) {
        // e ~ -tau z' v - (1 - 4 xi^2)(z'' v^2 + z' a)/w_n^2 at the tip's position (deviation.hpp)
        const double t = tb[k & mask], x = xb[k & mask];
        const double el = local_deviation(p, DeviationMeasure::form, deriv.slope(x), deriv.curvature(x), m.velocity(t),
                                          m.acceleration(t));
        if (std::fabs(el) > max_local && x >= local_from && x <= local_to) {
          max_local = std::fabs(el);
          max_local_pos = x;
        }
        if constexpr (keep) S.e_local[k] = el;
      }
    };
    // advance() stops at an even k with k + 2 > next - 1; the next block is evaluated when the next
    // two-step needs u_{k+2}. When the loop ends every input up to u_{n-1} has been evaluated (k is
    // even and blocks end at multiples of the even block size), as finish's one-step tail needs.
    fill();
    detail::FohKernel foh(sys, input(0));
    while (foh.index() + 2 <= n - 1) {
      if (foh.index() + 2 >= next) fill();
      foh.advance(next - 1, input, sink);
    }
    foh.finish(n, input, sink);
    max_abs_out = max_abs;
    sum_sq_out = sum_sq;
    max_k_out = max_k;
  };
  using yes = std::true_type;
  using no = std::false_type;
  if (opt.keep_series)
    local ? run(yes{}, yes{}) : run(yes{}, no{});
  else
    local ? run(no{}, yes{}) : run(no{}, no{});
  const double max_pos = max_k_out < n ? x0 + m.position(dt * static_cast<double>(max_k_out)) : 0.0;
  if (local) {
    r.max_abs_local_deviation_m = max_local;
    r.max_abs_local_deviation_position_m = max_local_pos;
  }
  r.max_abs_deviation_m = max_abs_out;
  r.max_abs_deviation_position_m = max_pos;
  r.rms_deviation_m = std::sqrt(sum_sq_out / static_cast<double>(n));
  // The mean square is finite only when every sample's deviation is (and its square does not
  // overflow): one check for the whole series (finite.hpp).
  require_finite_result(r.rms_deviation_m, "SimulationResult.rms_deviation_m", [&] {
    return fmt::format("the surface {} scanned by the motion {} (probe {}, f_n = {:g} Hz, xi = {:g})", s.description(),
                       m.description(), p.name, p.natural_frequency_rad_s / (2 * std::numbers::pi), p.damping_ratio);
  });
  return r;
}

}  // namespace scanbound

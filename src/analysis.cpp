#include "scanbound/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <limits>
#include <mutex>
#include <numbers>

#include "detail/fft.hpp"
#include "detail/parallel.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/error.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();
}  // namespace

std::vector<PeakHeight> period_peaks(const SimulationResult& r, double l) {
  require_positive(l, Quantity::length, "spacing_m");
  const auto& S = r.series;
  if (S.x.empty()) throw InputError("simulation", "no series", "must keep its series to find peaks");
  std::vector<PeakHeight> out;
  const double x_end = S.x.back();
  const int complete = static_cast<int>(std::floor(x_end / l * (1 + 1e-12)));
  out.reserve(static_cast<std::size_t>(std::max(0, complete)));
  std::size_t i = 0;
  for (int k = 1; k <= complete; ++k) {
    const double a = (k - 1) * l, b = k * l;
    PeakHeight best{k, nan, nan, -inf};
    while (i < S.x.size() && S.x[i] < a) ++i;
    std::size_t j = i;
    std::size_t jbest = S.x.size();
    for (; j < S.x.size() && S.x[j] <= b; ++j)
      if (S.z_m[j] > best.indicated_height_m) {
        best = {k, S.x[j], S.v[j], S.z_m[j]};
        jbest = j;
      }
    // Refine an interior maximum by the parabola through the three samples around it:
    //   delta = (y_- - y_+) / (2 (y_- - 2 y_0 + y_+)),  y_max = y_0 - (y_- - y_+) delta / 4.
    if (jbest > 0 && jbest + 1 < S.x.size() && S.x[jbest - 1] >= a && S.x[jbest + 1] <= b) {
      const double ym = S.z_m[jbest - 1], y0 = S.z_m[jbest], yp = S.z_m[jbest + 1];
      const double den = ym - 2 * y0 + yp;
      if (den < 0) {
        const double delta = 0.5 * (ym - yp) / den;
        best.indicated_height_m = y0 - 0.25 * (ym - yp) * delta;
        const std::size_t side = delta < 0 ? jbest - 1 : jbest + 1;
        const double f = std::fabs(delta);
        best.position_m = S.x[jbest] + f * (S.x[side] - S.x[jbest]);
        best.velocity_m_s = S.v[jbest] + f * (S.v[side] - S.v[jbest]);
      }
    }
    if (std::isfinite(best.indicated_height_m)) out.push_back(best);
  }
  return out;
}

std::vector<AccelPoint> acceleration_amplitude_curve(const Probe& p, const AccelInput& in) {
  validate(p);
  require_positive(in.amplitude_m, Quantity::length, "AccelInput.amplitude_m");
  require_positive(in.spacing_m, Quantity::length, "AccelInput.spacing_m");
  require_positive(in.velocity_m_s, Quantity::velocity, "AccelInput.velocity_m_s");
  if (in.accelerations_m_s2.empty()) throw InputError("AccelInput.accelerations_m_s2", "(none)", "give at least one acceleration");
  if (in.first_peak < 1 || in.last_peak <= in.first_peak)
    throw InputError("AccelInput.first_peak", fmt::format("{},{}", in.first_peak, in.last_peak),
                     "must be two period indices FIRST,LAST with 1 <= FIRST < LAST");
  const Surface surf = sine_surface(in.amplitude_m, in.spacing_m);
  const double length = in.length_m.value_or(in.last_peak * in.spacing_m);
  // One simulated scan per acceleration, each written to its own slot (detail/parallel.hpp): the
  // threaded curve is the serial one bit for bit, and an error is the one of the first acceleration
  // that fails, as in the serial loop. The scans start longest first (their steps are their
  // durations: from rest at a to v over d = v^2/(2a), then uniform, t = length/v + v/(2a); or
  // sqrt(2 length/a) if the ramp is longer than the scan), so that the lowest accelerations' long
  // scans do not run alone at the end.
  std::vector<double> duration(in.accelerations_m_s2.size());
  for (std::size_t ia = 0; ia < duration.size(); ++ia) {
    const double a = in.accelerations_m_s2[ia], v = in.velocity_m_s;  // a <= 0 or NaN: NaN, started first
    duration[ia] = !(a > 0) ? nan : length >= v * v / (2 * a) ? length / v + v / (2 * a) : std::sqrt(2 * length / a);
  }
  std::vector<AccelPoint> out(in.accelerations_m_s2.size());
  detail::parallel_for_costliest_first(duration, in.threads, [&](std::size_t ia) {
    const double a = in.accelerations_m_s2[ia];
    require_positive(a, Quantity::acceleration, "AccelInput.accelerations_m_s2");
    Motion m = accel_motion(a, in.velocity_m_s);
    SimulationOptions opt;
    opt.length_m = length;
    opt.time_step_s = in.time_step_s;
    opt.keep_series = false;  // the peaks stream (SimulationOptions::peak_spacing_m): nothing of the run's size
    opt.peak_spacing_m = in.spacing_m;
    SimulationResult r = simulate(p, surf, m, opt);
    AccelPoint pt;
    pt.acceleration_m_s2 = a;
    pt.all_peaks = std::move(r.peaks);
    if (static_cast<int>(pt.all_peaks.size()) < in.last_peak)
      throw InputError("AccelInput.last_peak", std::to_string(in.last_peak),
                       fmt::format("is beyond the scan: only {} complete periods in {}", pt.all_peaks.size(),
                                   format_quantity(length, Quantity::length)));
    const auto& f = pt.all_peaks[static_cast<std::size_t>(in.first_peak - 1)];
    const auto& l = pt.all_peaks[static_cast<std::size_t>(in.last_peak - 1)];
    pt.peaks = {f, l};
    pt.delta_amplitude_m = l.indicated_height_m - f.indicated_height_m;
    require_finite(FiniteCheck(fmt::format("AccelPoint[{}]", ia),
                               [&] {
                                 return fmt::format(
                                     "AccelInput.amplitude_m = {}, AccelInput.spacing_m = {} at the acceleration {}",
                                     format_quantity(in.amplitude_m, Quantity::length),
                                     format_quantity(in.spacing_m, Quantity::length),
                                     format_quantity(a, Quantity::acceleration));
                               }),
                   pt);
    out[ia] = std::move(pt);
  }, in.progress);
  return out;
}

void require_finite(const FiniteCheck& check, const AccelPoint& p) {
  check("delta_amplitude_m", p.delta_amplitude_m);
  for (std::size_t i = 0; i < p.all_peaks.size(); ++i) {
    const auto& k = p.all_peaks[i];
    if (!all_finite({k.position_m, k.velocity_m_s, k.indicated_height_m}))
      check.nested(fmt::format("all_peaks[{}]", i))("position_m", k.position_m)("velocity_m_s", k.velocity_m_s)(
          "indicated_height_m", k.indicated_height_m);
  }
}

void require_finite(const FiniteCheck& check, const SweepResult& r) {
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const SweepPoint& p = r.points[i];
    if (all_finite({p.velocity_m_s, p.excitation_frequency_hz, p.dominant_frequency_hz, p.dominant_amplitude_m,
                    p.steady_amplitude_m, p.deviation_dominant_frequency_hz, p.deviation_dominant_amplitude_m}))
      continue;
    const FiniteCheck c = check.nested(fmt::format("points[{}]", i));
    c("velocity_m_s", p.velocity_m_s)("excitation_frequency_hz", p.excitation_frequency_hz)(
        "dominant_frequency_hz", p.dominant_frequency_hz)("dominant_amplitude_m", p.dominant_amplitude_m)(
        "steady_amplitude_m", p.steady_amplitude_m)(
        "deviation_dominant_frequency_hz", p.deviation_dominant_frequency_hz)("deviation_dominant_amplitude_m",
                                                                              p.deviation_dominant_amplitude_m);
  }
}

// ---------------------------------------------------------------------------------------------
// Spectrum against velocity

SweepResult spectrum_sweep(const Probe& p, const SweepInput& in) {
  validate(p);
  if (!(in.amplitude_m > 0) || !std::isfinite(in.amplitude_m))
    throw InputError("SweepInput.amplitude_m", format_value(in.amplitude_m), "must be a length > 0");
  if (!(in.spacing_m > 0) || !std::isfinite(in.spacing_m))
    throw InputError("SweepInput.spacing_m", format_value(in.spacing_m), "must be a length > 0");
  if (in.velocities_m_s.empty()) throw InputError("SweepInput.velocities_m_s", "(none)", "needs at least one velocity");
  if (in.periods < 4) throw InputError("SweepInput.periods", std::to_string(in.periods), "must be >= 4");
  if (in.samples_per_period < 8)
    throw InputError("SweepInput.samples_per_period", std::to_string(in.samples_per_period), "must be >= 8");
  SweepResult r;
  r.resonance_velocity_m_s = resonance_velocity(p, in.spacing_m);
  const Surface surf = sine_surface(in.amplitude_m, in.spacing_m);
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  const double tn = 2 * kPi / wn;
  // The start transient decays as e^{-xi w_n t} (for xi < 1; the slower pole for xi > 1).
  const double slow = xi < 1 ? xi * wn : wn * (xi - std::sqrt(xi * xi - 1));
  const double t_skip = in.skip_transient ? 7 / slow : 0.0;
  // Per velocity: the step and the samples skipped (while the transient decays) and analysed. The FOH
  // discretization is exact at any step for the piecewise-linear input, so the step only has to
  // resolve what is analysed: the excitation, and T_n while the transient is kept. Each excitation
  // period has a whole number N of steps, so that the window covers exactly `periods` periods.
  //
  // The simulated input is the sine's piecewise-linear interpolant, whose component at w is the sine
  // times S = sinc^2(w dt/2) (the hat kernel's transform; no phase), S = 1 - (pi/N)^2/3 + O(N^-4) with
  // w dt = 2 pi/N. The deviation's phasor is then A (S H - 1) instead of A (H - 1): off by at most
  // (1 - S)|H| A. At low speed the deviation A|H - 1| ~ A 2 xi w/w_n is far smaller than A|H|, so
  // N = 200 (1 - S = 8e-5) put +12 % on it at 2 mm/s (paper-table1, l = 2 mm). N is therefore also at
  // least pi / sqrt(3 eps |H - 1|/|H|), which holds (1 - S)|H| <= eps |H - 1|, eps = 1e-3.
  constexpr double hold_share = 1e-3;  // eps: the hold's share of the deviation
  struct Steps {
    double dt;
    std::size_t skip, window;
    double per_period;
  };
  const SimulationOptions limits;
  auto steps_for = [&](double v) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError("SweepInput.velocities_m_s", format_value(v), "must be velocities > 0");
    const double period = in.spacing_m / v;
    const std::complex<double> H = frequency_response(p, 2 * kPi / period);
    const double hold = std::ceil(kPi / std::sqrt(3 * hold_share * std::abs(H - 1.0) / std::abs(H)));
    // N is then rounded up to a 5-smooth number (detail/fft.hpp): the window's length is N times
    // `periods`, and a length with a large prime factor made FFTW's planning, serialized under its
    // mutex, the larger part of a threaded sweep. The excitation still falls on bin `periods` exactly.
    const double least = std::max(hold, static_cast<double>(in.samples_per_period) *
                                            (in.skip_transient ? 1.0 : std::max(1.0, std::ceil(period / tn))));
    const double per_period =
        least < 1e15 ? static_cast<double>(detail::fft_friendly_length(static_cast<std::size_t>(least))) : least;
    const double window = static_cast<double>(in.periods) * per_period;
    const double dt = period / per_period;
    const double skip = std::ceil(t_skip / dt);
    if (skip + window > static_cast<double>(limits.max_samples))
      throw InputError("SweepInput.velocities_m_s", format_quantity(v, Quantity::velocity),
                       fmt::format("needs {:.3g} simulated samples: the probe's start transient (time constant {}) "
                                   "is simulated for {} before the analysis, at {:.0f} steps per excitation period, "
                                   "more than the limit {}; for a probe this slow or lightly damped use "
                                   "`scanbound curve`, whose steady amplitude is the closed form",
                                   skip + window, format_quantity(1 / slow, Quantity::time),
                                   format_quantity(t_skip, Quantity::time), per_period, limits.max_samples));
    return Steps{dt, static_cast<std::size_t>(skip), static_cast<std::size_t>(window), per_period};
  };
  std::vector<Steps> plan;  // every velocity checked before the first simulation
  for (double v : in.velocities_m_s) plan.push_back(steps_for(v));
  double total_steps = 0;
  for (const Steps& st : plan) total_steps += static_cast<double>(st.skip + st.window);
  require_evaluations(total_steps, in.limits, "SweepInput.velocities_m_s",
                      fmt::format("{} velocities", in.velocities_m_s.size()), "simulation steps",
                      "give fewer velocities, fewer SweepInput.periods or higher velocities");
  // One simulated scan and two spectra per velocity, each written to its own slot (detail/parallel.hpp):
  // the threaded sweep is the serial one bit for bit. The progress counts simulated steps, not points
  // (a slow velocity's scan is many times a fast one's).
  // The velocities start costliest first (the most simulated steps: the slowest velocities'), so that
  // no long scan runs alone at the end; each point's slot is its own, the order does not change it.
  r.points.resize(plan.size());
  std::vector<double> steps(plan.size());
  for (std::size_t iv = 0; iv < plan.size(); ++iv) steps[iv] = static_cast<double>(plan[iv].skip + plan[iv].window);
  double steps_done = 0;  // under progress_mutex
  std::mutex progress_mutex;
  // Each point keeps only what it analyses, z_m and e from sample `skip` on, in buffers reused from
  // point to point (a pool: a thread takes a pair, fills it and gives it back): no kept series of
  // seven columns, allocated, zeroed and freed per point (session 10: 8 bytes x 7 columns x (skip +
  // window) per point, which made malloc, memset and the copies ~15 % of the sweep, and its memory
  // traffic what the two threads shared). The blocks carry the same z_m and e as a kept series
  // (simulate.hpp, SimulationBlock), so the spectra and the point are the same to the bit.
  struct Analysed {
    std::vector<double> zm, e;
  };
  std::vector<Analysed> pool;  // under pool_mutex
  std::mutex pool_mutex;
  // The transform lengths (the windows: zero_padding 1) in the order the points start. On two or more
  // threads each point first plans the next length not yet planned if FFTW's planner is free
  // (detail::plan_rfft_ahead: a try-lock, never a wait): FFTW_ESTIMATE planning is ~3 ms a length
  // under one mutex (37 lengths, ~110 ms of CPU, for cli_speed.py's 2000 velocities: 18 % of the
  // sweep), and made on demand it had a thread wait while the other planned. The same plans, the same
  // bits (fft.hpp).
  const std::vector<std::size_t> order = detail::costliest_first(steps);
  std::vector<std::size_t> lengths;
  for (std::size_t iv : order)
    if (std::find(lengths.begin(), lengths.end(), plan[iv].window) == lengths.end()) lengths.push_back(plan[iv].window);
  std::atomic<bool> all_planned{detail::thread_count(in.threads, plan.size()) < 2};
  detail::parallel_for_in_order(order, in.threads, [&](std::size_t iv) {
    if (!all_planned.load(std::memory_order_relaxed)) {
      try {
        if (!detail::plan_rfft_ahead(lengths)) all_planned.store(true, std::memory_order_relaxed);
      } catch (...) {  // (no plan: the point that needs it fails on demand, as without planning ahead)
        all_planned.store(true, std::memory_order_relaxed);
      }
    }
    const double v = in.velocities_m_s[iv], f = v / in.spacing_m;
    const auto [dt, skip, steps_per_window, per_period] = plan[iv];
    Analysed kept;
    {
      std::lock_guard lock(pool_mutex);
      if (!pool.empty()) {
        kept = std::move(pool.back());
        pool.pop_back();
      }
    }
    kept.zm.clear();
    kept.e.clear();
    kept.zm.reserve(steps_per_window + 1);
    kept.e.reserve(steps_per_window + 1);
    double last_zm = 0, last_e = 0;
    SimulationOptions so;
    so.time_step_s = dt;
    so.duration_s = dt * static_cast<double>(skip + steps_per_window - 1);
    so.keep_series = false;
    so.on_block = [&](const SimulationBlock& b) {  // the samples from index `skip` on
      const std::size_t n = b.z_m.size();
      if (n == 0) return;
      last_zm = b.z_m[n - 1];
      last_e = b.e[n - 1];
      if (b.first + n <= skip) return;
      const std::size_t from = skip > b.first ? skip - b.first : 0;
      kept.zm.insert(kept.zm.end(), b.z_m.begin() + static_cast<std::ptrdiff_t>(from), b.z_m.end());
      kept.e.insert(kept.e.end(), b.e.begin() + static_cast<std::ptrdiff_t>(from), b.e.end());
    };
    // (simulate runs on one thread: the velocities are the parallel unit.)
    const SimulationResult sim = simulate(p, surf, uniform_motion(v), so);
    if (kept.zm.empty()) {  // fewer samples than skipped: the last one, as S[min(skip, size - 1)] was
      kept.zm.push_back(last_zm);
      kept.e.push_back(last_e);
    }
    std::span<const double> zm(kept.zm), e(kept.e);
    SpectrumOptions o;
    o.window = in.window;
    const auto sz = amplitude_spectrum(zm, sim.time_step_s, o);
    const auto se = amplitude_spectrum(e, sim.time_step_s, o);
    SweepPoint pt;
    pt.velocity_m_s = v;
    pt.excitation_frequency_hz = f;
    pt.dominant_frequency_hz = sz.dominant.frequency_hz;
    pt.dominant_amplitude_m = sz.dominant.amplitude;
    pt.steady_amplitude_m = in.amplitude_m * std::abs(frequency_response(p, 2 * kPi * f));
    pt.deviation_dominant_frequency_hz = se.dominant.frequency_hz;
    pt.deviation_dominant_amplitude_m = se.dominant.amplitude;
    pt.analysed_duration_s = static_cast<double>(zm.size()) * sim.time_step_s;
    pt.samples = zm.size();
    pt.steps_per_period = static_cast<std::size_t>(per_period);
    pt.time_step_s = sim.time_step_s;
    r.points[iv] = pt;
    {
      std::lock_guard lock(pool_mutex);
      pool.push_back(std::move(kept));
    }
    if (in.progress) {  // under the lock: the fractions reported rise
      std::lock_guard lock(progress_mutex);
      steps_done += static_cast<double>(skip + steps_per_window);
      in.progress(std::min(1.0, steps_done / total_steps));
    }
  });
  require_finite(FiniteCheck("SweepResult",
                             [&] {
                               return fmt::format("SweepInput.amplitude_m = {} and SweepInput.spacing_m = {}",
                                                  format_quantity(in.amplitude_m, Quantity::length),
                                                  format_quantity(in.spacing_m, Quantity::length));
                             }),
                 r);
  return r;
}

}  // namespace scanbound

// The scan planner: verified deviation, limits, baselines, optimality against an exhaustive dynamic
// program, infeasibility. References: the engine simulation at a finer time step (not the planner's
// own verification run), an independent Boost.Odeint integration of the probe ODE, and a dynamic
// program over a fine velocity grid written here.
#include <gtest/gtest.h>

#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "scanbound/deviation.hpp"
#include "scanbound/filter.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/simulate.hpp"
#include "reference/odeint_reference.hpp"
#include "support.hpp"

using namespace scanbound;

namespace {
constexpr double pi = std::numbers::pi;

Probe probe() { return builtin_probe("paper-table1"); }

struct Case {
  std::string name;
  Surface surface;
  double tolerance;
  bool uniform;  // uniform content (one sine): the plan need not be strictly faster than the baselines
};

Surface random_smooth(unsigned seed, double length) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> sp(1.5e-3, 12e-3), amp(2e-6, 30e-6), ph(0, 2 * pi);
  std::vector<Surface> parts;
  for (int k = 0; k < 5; ++k) parts.push_back(sine_surface(amp(rng), sp(rng), ph(rng), length));
  return sum_surface(parts);
}

// Two waves a1 sin(2 pi x/l1) + a2 sin(2 pi x/l2 + phase) sampled every dx (n intervals), with
// white noise of the given deviation (seeded).
SampledProfile two_waves(int n, double dx, double a1, double l1, double a2, double l2, double phase, double noise,
                         unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0, noise);
  SampledProfile p;
  for (int i = 0; i <= n; ++i) {
    const double x = i * dx;
    p.x.push_back(x);
    p.z.push_back(a1 * std::sin(2 * pi * x / l1) + a2 * std::sin(2 * pi * x / l2 + phase) + nd(rng));
  }
  return p;
}

Surface noisy_sampled() {
  // 40 um semi-amplitude waviness at 4 mm plus a 10 um harmonic at 1.3 mm, sampled every 1 um over
  // 12 mm, with 5 nm white noise; the planner smooths it at the default cutoff and verifies on the
  // samples. (With 20 nm noise and 0.1 um the raw profile is infeasible, physically: wherever v/f_n
  // is a few sample spacings the noise drives the lightly damped probe at resonance, ~200 nm at
  // 0.6 mm/s, and slowing down only moves that band.)
  return sampled_surface(two_waves(12000, 1e-6, 40e-6, 4e-3, 10e-6, 1.3e-3, 0.4, 5e-9, 11), "noisy sampled waviness");
}

std::vector<Case> corpus() {
  return {
      {"sine 2mm", sine_surface(40e-6, 2e-3, 0, 10e-3), 0.2e-6, true},
      {"sine 5mm", sine_surface(40e-6, 5e-3, 0, 20e-3), 0.1e-6, false},
      {"sine 0.5mm", sine_surface(2e-6, 0.5e-3, 0, 4e-3), 0.1e-6, true},
      {"paper-sine", parse_surface_spec("paper-sine"), 0.5e-6, false},
      {"paper-arc", parse_surface_spec("paper-arc"), 0.08e-6, false},
      {"paper-runout", sine_surface(1e-6, 170e-6, 0, 2e-3), 0.02e-6, true},
      {"harmonics", parse_surface_spec("sine:amplitude=30um,spacing=6mm,length=18mm+sine:amplitude=6um,spacing=2mm+sine:amplitude=1um,spacing=1mm"), 0.1e-6, false},
      {"random 1", random_smooth(1, 20e-3), 0.1e-6, false},
      {"random 2", random_smooth(2, 20e-3), 0.1e-6, false},
      {"noisy sampled", noisy_sampled(), 0.1e-6, false},
  };
}

// Independent replay of a motion given as a velocity table (v^2 linear in x between knots, as the
// plan defines it) on a surface z(x): the probe ODE integrated by Boost.Odeint
// (tests/reference/odeint_reference.hpp), from rest in equilibrium with z(x(0)), with the motion's
// x(t) computed here from the knots, the integration restarted at every knot time and at every time
// the stylus crosses a sample of a sampled profile (the kinks of z(x(t))). The measure is computed
// here on a uniform output grid of T_n / 400 joined by the knot and sample-crossing times (|e| peaks
// at the kinks of a noisy profile: between grid points alone it was missed by up to |de/dt| T_n/800,
// 1.2 % of the tolerance on the noisy corpus profile):
//   form:     max |y(t) - z(x(t))|
//   form-lag: max |y(t + tau) - z(x(t))|, tau = 2 xi / w_n, y linear between output times.
// Nothing of the engine is used but Surface::height (and the samples' positions).
double odeint_replay(const Probe& p, const std::vector<double>& X, const std::vector<double>& V, const Surface& surf,
                     DeviationMeasure m) {
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  const std::size_t n = X.size();
  std::vector<double> T(n, 0.0), A(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    T[i + 1] = T[i] + 2 * (X[i + 1] - X[i]) / (V[i] + V[i + 1]);
    A[i] = (V[i + 1] * V[i + 1] - V[i] * V[i]) / (2 * (X[i + 1] - X[i]));
  }
  auto pos = [&](double t) {
    std::size_t i = static_cast<std::size_t>(std::upper_bound(T.begin(), T.end(), t) - T.begin());
    i = i == 0 ? 0 : std::min(i - 1, n - 2);
    const double tau = std::min(t, T.back()) - T[i];
    return std::min(X.back(), X[i] + V[i] * tau + 0.5 * A[i] * tau * tau);
  };
  auto u = [&](double t) { return surf.height(pos(t)); };
  std::vector<double> breaks(T.begin(), T.end());
  if (const SampledProfile* sp = surf.sampled()) {
    for (double xs : sp->x) {
      if (xs <= X.front() || xs >= X.back()) continue;
      const std::size_t i = static_cast<std::size_t>(std::upper_bound(X.begin(), X.end(), xs) - X.begin()) - 1;
      const double dx = xs - X[i];
      breaks.push_back(T[i] + 2 * dx / (V[i] + std::sqrt(std::max(0.0, V[i] * V[i] + 2 * A[i] * dx))));
    }
  }
  const double h = 2 * pi / wn / 400;
  std::vector<double> times;
  for (double t = 0; t <= T.back(); t += h) times.push_back(t);
  for (double tb : breaks)
    if (tb > 0 && tb < T.back()) times.push_back(tb);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  double scale = 0;
  for (double t : times) scale = std::max(scale, std::fabs(u(t)));
  scanbound::test::OdeintSettings set{1e-11, 1e-11, std::max(scale, 1e-9)};
  const std::vector<double> y = scanbound::test::odeint_response(wn, xi, u, times, breaks, u(0), 0.0, set);
  double mx = 0;
  const double lag = m == DeviationMeasure::form_lag ? group_delay(p) : 0.0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (lag == 0) {
      mx = std::max(mx, std::fabs(y[k] - u(times[k])));
      continue;
    }
    const double tl = times[k] + lag;
    const std::size_t j1 = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), tl) - times.begin());
    if (j1 >= y.size()) continue;
    const std::size_t j = j1 - 1;
    const double yl = y[j] + (tl - times[j]) / (times[j1] - times[j]) * (y[j1] - y[j]);
    mx = std::max(mx, std::fabs(yl - u(times[k])));
  }
  return mx;
}
double odeint_replay(const Probe& p, const PlanResult& r, const Surface& surf, DeviationMeasure m) {
  return odeint_replay(p, r.x_m, r.v_m_s, surf, m);
}

void check_limits(const PlanResult& r, const PlanInput& in, const std::string& name) {
  const std::size_t n = r.x_m.size();
  ASSERT_GE(n, 2u);
  EXPECT_NEAR(r.v_m_s.front(), in.start_velocity_m_s, 1e-12) << name;
  EXPECT_NEAR(r.v_m_s.back(), in.end_velocity_m_s, 1e-12) << name;
  double vmax = 0, amax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    vmax = std::max(vmax, r.v_m_s[i]);
    EXPECT_GE(r.v_m_s[i], 0) << name;
    if (i + 1 < n) {
      // acceleration from the knots themselves: v^2 linear in x
      const double a = (r.v_m_s[i + 1] * r.v_m_s[i + 1] - r.v_m_s[i] * r.v_m_s[i]) / (2 * (r.x_m[i + 1] - r.x_m[i]));
      amax = std::max(amax, std::fabs(a));
    }
  }
  EXPECT_LE(vmax, in.max_velocity_m_s * (1 + 1e-9)) << name;
  EXPECT_LE(amax, in.max_acceleration_m_s2 * (1 + 1e-6)) << name;
}
}  // namespace

TEST(Plan, CorpusVerifiedWithinToleranceAndLimitsAndFasterThanBaselines) {
  const Probe p = probe();
  for (const auto& c : corpus()) {
    for (DeviationMeasure m : {DeviationMeasure::form, DeviationMeasure::form_lag}) {
      if (m == DeviationMeasure::form_lag && c.name != "paper-arc" && c.name != "sine 2mm" && c.name != "noisy sampled") continue;
      PlanInput in;
      in.tolerance_m = c.tolerance;
      in.measure = m;
      const std::string name = c.name + " / " + to_string(m);
      const PlanResult r = plan_scan(p, c.surface, in);
      ASSERT_EQ(r.status, PlanStatus::ok) << name << ": " << r.message;
      EXPECT_LE(r.max_deviation_m, c.tolerance) << name;
      // Odeint on the surface as given (for the sampled case: the raw samples, not the mean line)
      const double re = odeint_replay(p, r, c.surface, m);
      EXPECT_LE(re, c.tolerance * 1.01) << name << " (Odeint replay)";
      EXPECT_NEAR(re, r.max_deviation_m, 0.01 * c.tolerance) << name << " (Odeint replay)";
      check_limits(r, in, name);
      ASSERT_TRUE(r.constant_velocity && r.paper_strategy);
      // Each baseline carries its own verified status: ok within the tolerance, exceeds above it.
      for (const auto* b : {&*r.constant_velocity, &*r.paper_strategy}) {
        ASSERT_TRUE(b->status == BaselineStatus::ok || b->status == BaselineStatus::exceeds) << name << ": " << b->description;
        EXPECT_EQ(b->status == BaselineStatus::ok, b->max_deviation_m <= c.tolerance) << name << ": " << b->description;
        if (b->status != BaselineStatus::ok) continue;
        EXPECT_LE(r.scan_time_s, b->scan_time_s) << name;
        if (!c.uniform) {
          EXPECT_LT(r.scan_time_s, b->scan_time_s * (1 - 1e-3)) << name << ": " << b->description;
        }
      }
      std::cout << name << ": plan " << r.scan_time_s << " s, constant " << r.constant_velocity->scan_time_s
                << " s, paper strategy " << r.paper_strategy->scan_time_s << " s, iterations " << r.iterations
                << ", max dev " << r.max_deviation_m << " m\n";
    }
  }
}

TEST(Plan, StartAndEndVelocitiesAndMinimumVelocity) {
  const Probe p = probe();
  PlanInput in;
  // On a flat start and end (paper-arc): a moving start from the probe's equilibrium state is a
  // transient only where the surface has slope.
  in.tolerance_m = 0.08e-6;
  in.start_velocity_m_s = 0.05;
  in.end_velocity_m_s = 0.03;
  in.min_velocity_m_s = 0.02;
  const PlanResult r = plan_scan(p, parse_surface_spec("paper-arc"), in);
  ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
  check_limits(r, in, "start/end");
  for (double v : r.v_m_s) EXPECT_GE(v, in.min_velocity_m_s * (1 - 1e-9));
  EXPECT_LE(odeint_replay(p, r, parse_surface_spec("paper-arc"), in.measure), in.tolerance_m * 1.01);
}

// Discrete jerk of a velocity table, recomputed here from the knots (v^2 linear in x between them):
// j_i = (a_i - a_{i-1}) / ((t_{i+1} - t_{i-1}) / 2), t from dx / mean velocity.
double max_discrete_jerk(const std::vector<double>& x, const std::vector<double>& v) {
  double jm = 0;
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    const double a0 = (v[i] * v[i] - v[i - 1] * v[i - 1]) / (2 * (x[i] - x[i - 1]));
    const double a1 = (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2 * (x[i + 1] - x[i]));
    const double t0 = 2 * (x[i] - x[i - 1]) / (v[i - 1] + v[i]), t1 = 2 * (x[i + 1] - x[i]) / (v[i] + v[i + 1]);
    jm = std::max(jm, std::fabs(a1 - a0) / ((t0 + t1) / 2));
  }
  return jm;
}
double max_discrete_jerk(const PlanResult& r) { return max_discrete_jerk(r.x_m, r.v_m_s); }

// A jerk limit is planned: the verified plan keeps the discrete jerk within the limit at every knot,
// with the velocity and acceleration limits, rest to rest, within the tolerance (also at a finer
// time step), no faster than the plan without the limit, and says where the jerk binds.
TEST(Plan, JerkLimitIsPlannedAndHeldAtEveryKnot) {
  const Probe p = probe();
  struct JCase {
    std::string name;
    Surface s;
    double tol, jerk;
  };
  const std::vector<JCase> cases = {
      {"paper-arc", parse_surface_spec("paper-arc"), 0.08e-6, 20},
      {"paper-arc, 5 m/s^3", parse_surface_spec("paper-arc"), 0.08e-6, 5},
      {"random 1", random_smooth(1, 20e-3), 0.1e-6, 10},
      {"noisy sampled", noisy_sampled(), 0.1e-6, 10},
  };
  for (const auto& c : cases) {
    PlanInput in;
    in.tolerance_m = c.tol;
    in.baselines = false;
    const PlanResult free = plan_scan(p, c.s, in);
    ASSERT_EQ(free.status, PlanStatus::ok) << c.name << ": " << free.message;
    ASSERT_GT(max_discrete_jerk(free), c.jerk) << c.name << ": the case must need the limit";
    in.max_jerk_m_s3 = c.jerk;
    in.baselines = true;
    const PlanResult r = plan_scan(p, c.s, in);
    ASSERT_EQ(r.status, PlanStatus::ok) << c.name << ": " << r.message;
    EXPECT_LE(max_discrete_jerk(r), c.jerk * (1 + 1e-9)) << c.name;
    EXPECT_LE(r.max_deviation_m, c.tol) << c.name;
    EXPECT_LE(odeint_replay(p, r, c.s, in.measure), c.tol * 1.01) << c.name << " (Odeint replay)";
    check_limits(r, in, c.name);
    // A jerk limit cannot make the optimum faster; both plans are tightened and relaxed by
    // verification, not exact optima, so they may differ by the adjustment's resolution (1 %).
    EXPECT_GE(r.scan_time_s, free.scan_time_s * (1 - 1e-2)) << c.name;
    // The averaging window lies between a_max/j (a step of a_max) and about 2 a_max/j (a reversal).
    EXPECT_GE(r.jerk_window_s, 0.5 * in.max_acceleration_m_s2 / c.jerk) << c.name;
    EXPECT_LE(r.jerk_window_s, 2.5 * in.max_acceleration_m_s2 / c.jerk) << c.name;
    // The baselines under the same limits (both through the jerk limiter): verified, within the
    // jerk limit, and not faster.
    ASSERT_TRUE(r.constant_velocity && r.paper_strategy);
    for (const auto* b : {&*r.constant_velocity, &*r.paper_strategy}) {
      EXPECT_EQ(b->status == BaselineStatus::ok, b->max_deviation_m <= c.tol) << c.name << ": " << b->description;
      EXPECT_LE(max_discrete_jerk(b->x_m, b->v_m_s), c.jerk * (1 + 1e-9)) << c.name << ": " << b->description;
    }
    EXPECT_LE(r.scan_time_s, r.constant_velocity->scan_time_s) << c.name;
    EXPECT_LE(r.scan_time_s, r.paper_strategy->scan_time_s) << c.name;
    bool jerk_binds = false;
    for (const auto& sg : r.segments) jerk_binds |= sg.binding == Binding::jerk;
    EXPECT_TRUE(jerk_binds) << c.name;
    std::cout << c.name << ": jerk limit " << c.jerk << " m/s^3: plan " << r.scan_time_s << " s (without "
              << free.scan_time_s << " s), max jerk " << max_discrete_jerk(r) << " m/s^3, iterations " << r.iterations
              << ", max dev " << r.max_deviation_m << " m\n";
  }
}

// A profile sampled finer than the planning grid (0.1 um samples, lc = 0.25 mm: 400 knots per
// cutoff) is planned on a uniform grid and verified at the coarser step of a smoothed profile; an
// independent simulation at a quarter of the engine's per-sample step agrees with the tolerance.
TEST(Plan, FineSampledProfileOnACoarserGridAndStep) {
  const Probe p = probe();
  const SampledProfile sp = two_waves(40000, 0.1e-6, 20e-6, 2e-3, 4e-6, 0.7e-3, 1, 10e-9, 4);
  PlanInput in;
  in.tolerance_m = 0.1e-6;
  const PlanResult r = plan_scan(p, sampled_surface(sp), in);
  ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
  EXPECT_EQ(r.x_m.size(), 6401u);  // 4 mm / (0.25 mm / 400) + 1
  EXPECT_LE(r.max_deviation_m, in.tolerance_m);
  EXPECT_LE(odeint_replay(p, r, sampled_surface(sp), in.measure), in.tolerance_m * 1.01);
  check_limits(r, in, "fine sampled");
  ASSERT_TRUE(r.constant_velocity && r.paper_strategy);
  EXPECT_LT(r.scan_time_s, r.constant_velocity->scan_time_s);
  EXPECT_LE(r.scan_time_s, r.paper_strategy->scan_time_s);
}

// Paper-arc with the paper's limits and 0.08 um: the plan beats the paper's strategy and the
// published choice; all three verified by an independent Boost.Odeint integration.
// Probes across the range on paper-arc, the paper's limits: the plan and both baselines converge,
// verified within the tolerance. A lightly damped slow probe (20 Hz, xi = 1e-4) has a tiny lag, so
// the local model allows v_max at a = 0 at the bump's inflection points; accelerating there at a_max
// would exceed the tolerance through the slope term, so the paper strategy must count them as part
// of the feature (it used to slow its features down to 5 um/s without converging).
TEST(Plan, ProbesAcrossTheRangeGiveConvergedBaselines) {
  const Surface s = parse_surface_spec("paper-arc");
  struct C {
    double fn, xi;
  };
  for (C c : {C{20, 1e-4}, C{20, 0.7}, C{2000, 0.3}, C{160, 2.0}}) {
    const std::string name = "f_n " + std::to_string(c.fn) + " Hz, xi " + std::to_string(c.xi);
    const Probe p = probe_from_modal(c.fn, c.xi);
    PlanInput in;
    const PlanResult r = plan_scan(p, s, in);
    ASSERT_EQ(r.status, PlanStatus::ok) << name << ": " << r.message;
    EXPECT_LE(odeint_replay(p, r, s, in.measure), in.tolerance_m * 1.01) << name;
    check_limits(r, in, name);
    ASSERT_TRUE(r.constant_velocity && r.paper_strategy);
    for (const auto* b : {&*r.constant_velocity, &*r.paper_strategy}) {
      EXPECT_EQ(b->status, BaselineStatus::ok) << name << ": " << b->description;
      EXPECT_LE(b->max_deviation_m, in.tolerance_m) << name << ": " << b->description;
      EXPECT_LE(r.scan_time_s, b->scan_time_s) << name << ": " << b->description;
    }
    std::cout << name << ": plan " << r.scan_time_s << " s, constant " << r.constant_velocity->scan_time_s
              << " s, paper strategy " << r.paper_strategy->scan_time_s << " s\n";
  }
}

TEST(Plan, PaperArcBeatsPaperStrategy) {
  const Probe p = probe();
  PlanInput in;  // defaults: 0.08 um, 200 mm/s, 200 mm/s^2, form
  in.published = paper_arc_published_strategy();
  const Surface s = parse_surface_spec("paper-arc");
  const PlanResult r = plan_scan(p, s, in);
  ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
  ASSERT_TRUE(r.paper_strategy && r.paper_as_published && r.constant_velocity);
  EXPECT_LT(r.scan_time_s, r.paper_strategy->scan_time_s);
  EXPECT_LT(r.scan_time_s, r.paper_as_published->scan_time_s);
  std::cout << "paper-arc: plan " << r.scan_time_s << " s; paper strategy " << r.paper_strategy->scan_time_s
            << " s (plan " << 100 * (1 - r.scan_time_s / r.paper_strategy->scan_time_s) << " % shorter); published "
            << r.paper_as_published->scan_time_s << " s (" << 100 * (1 - r.scan_time_s / r.paper_as_published->scan_time_s)
            << " % shorter); constant " << r.constant_velocity->scan_time_s << " s\n";
  // Odeint: z_m'' + 2 xi w_n z_m' + w_n^2 z_m = w_n^2 z(x(t)) with the plan's x(t) computed here from
  // its knots (constant acceleration between them).
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  const auto& X = r.x_m;
  const auto& V = r.v_m_s;
  std::vector<double> T(X.size(), 0.0);
  for (std::size_t i = 0; i + 1 < X.size(); ++i) T[i + 1] = T[i] + 2 * (X[i + 1] - X[i]) / (V[i] + V[i + 1]);
  auto pos = [&](double t) {
    std::size_t i = static_cast<std::size_t>(std::upper_bound(T.begin(), T.end(), t) - T.begin());
    i = i == 0 ? 0 : std::min(i - 1, T.size() - 2);
    const double a = (V[i + 1] * V[i + 1] - V[i] * V[i]) / (2 * (X[i + 1] - X[i]));
    const double tau = t - T[i];
    return X[i] + V[i] * tau + 0.5 * a * tau * tau;
  };
  using State = std::array<double, 2>;
  State st{0.0, 0.0};
  double maxe = 0;
  auto rhs = [&](const State& y, State& dy, double t) {
    dy[0] = y[1];
    dy[1] = wn * wn * (s.height(pos(t)) - y[0]) - 2 * xi * wn * y[1];
  };
  namespace ode = boost::numeric::odeint;
  auto stepper = ode::make_dense_output(1e-14, 1e-10, ode::runge_kutta_dopri5<State>());
  const double dt = 2e-5;
  ode::integrate_const(stepper, rhs, st, 0.0, T.back(), dt, [&](const State& y, double t) {
    maxe = std::max(maxe, std::fabs(y[0] - s.height(pos(t))));
  });
  EXPECT_LE(maxe, in.tolerance_m * 1.01);
  EXPECT_NEAR(maxe, r.max_deviation_m, 0.02 * in.tolerance_m);
}

// ---- Optimality against an exhaustive dynamic program ----
namespace {
// DP over knots i and velocity levels v_j = j dv (j = 0..M): from (i, v_j) to (i+1, v_k) when
// a = (v_k^2 - v_j^2)/(2 dx) satisfies |a| <= a_max and the exact local model |e| <= tol holds at both
// knots with that a; cost 2 dx/(v_j + v_k). Start and end levels are the start/end velocities.
// For `form` the model e = -(tau z' v + k z'' v^2 + k z' a) can cancel at isolated knots (lag against
// curvature), which opens a second, faster speed band that exists only at those knots and not between
// them (the simulation rejects it). The DP therefore requires the bound for every speed v' in [0, v]
// at that knot (the band reached from rest), which is the set the planner's interval K_i describes.
bool ok_at(const Probe& p, DeviationMeasure m, double g, double c, double v, double a, double tol) {
  if (std::fabs(local_deviation(p, m, g, c, v, a)) > tol) return false;
  if (m == DeviationMeasure::form_lag) return true;
  // quadratic in v': check v' = 0 and the vertex
  const double tau = -local_deviation(p, m, 1, 0, 1, 0), k = -local_deviation(p, m, 0, 1, 1, 0);
  if (std::fabs(local_deviation(p, m, g, c, 0, a)) > tol) return false;
  if (k * c != 0) {
    const double vv = -tau * g / (2 * k * c);
    if (vv > 0 && vv < v && std::fabs(local_deviation(p, m, g, c, vv, a)) > tol) return false;
  }
  return true;
}
double dp_time(const Probe& p, DeviationMeasure m, const std::vector<double>& x, const std::vector<double>& g,
               const std::vector<double>& c, double tol, double vmax, double amax, int M) {
  const std::size_t n = x.size();
  const double dv = vmax / M;
  std::vector<double> cost(M + 1, INFINITY), next(M + 1);
  cost[0] = 0;
  std::vector<char> ok_here(M + 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    std::fill(next.begin(), next.end(), INFINITY);
    const double dx = x[i + 1] - x[i];
    for (int j = 0; j <= M; ++j) {
      if (!std::isfinite(cost[j])) continue;
      const double vj = j * dv;
      const double klo = std::sqrt(std::max(0.0, vj * vj - 2 * amax * dx)) / dv;
      const double khi = std::sqrt(vj * vj + 2 * amax * dx) / dv;
      for (int k = std::max(0, static_cast<int>(std::ceil(klo - 1e-9))); k <= std::min(M, static_cast<int>(khi + 1e-9)); ++k) {
        if (i + 2 == n && k != 0) continue;
        const double vk = k * dv;
        if (vj + vk <= 0) continue;
        const double a = (vk * vk - vj * vj) / (2 * dx);
        if (std::fabs(a) > amax * (1 + 1e-12)) continue;
        if (!ok_at(p, m, g[i], c[i], vj, a, tol)) continue;
        if (!ok_at(p, m, g[i + 1], c[i + 1], vk, a, tol)) continue;
        next[k] = std::min(next[k], cost[j] + 2 * dx / (vj + vk));
      }
    }
    std::swap(cost, next);
  }
  return cost[0];
}
}  // namespace

TEST(Plan, OptimalWithinHalfPercentOfExhaustiveDynamicProgram) {
  const Probe p = probe();
  struct Grid {
    std::string name;
    Surface s;
    double L, tol, vmax, amax;
    std::size_t n;
  };
  const std::vector<Grid> grids = {
      {"paper-arc", parse_surface_spec("paper-arc"), 90e-3, 0.08e-6, 0.2, 0.2, 61},
      {"sine 4mm", sine_surface(40e-6, 4e-3, 0.3, 12e-3), 12e-3, 0.1e-6, 0.2, 0.5, 121},
      {"harmonics", parse_surface_spec("sine:amplitude=20um,spacing=6mm,length=12mm+sine:amplitude=3um,spacing=2mm"), 12e-3, 0.05e-6, 0.2, 1.0, 121},
  };
  for (const auto& gr : grids) {
    for (DeviationMeasure m : {DeviationMeasure::form, DeviationMeasure::form_lag}) {
      GridProblem gp;
      for (std::size_t i = 0; i < gr.n; ++i) {
        const double x = gr.L * i / (gr.n - 1);
        gp.x_m.push_back(x);
        gp.slope.push_back(gr.s.slope(x));
        gp.curvature_1_m.push_back(gr.s.curvature(x));
        gp.tolerance_m.push_back(gr.tol);
      }
      GridLimits lim;
      lim.max_velocity_m_s = gr.vmax;
      lim.max_acceleration_m_s2 = gr.amax;
      lim.measure = m;
      GridPlan plan = plan_on_grid(p, gp, lim);
      ASSERT_EQ(plan.status, GridStatus::ok);
      // Every knot satisfies the exact (nonlinear) model with the interval's acceleration.
      for (std::size_t i = 0; i + 1 < gr.n; ++i)
        for (std::size_t q : {i, i + 1})
          EXPECT_LE(std::fabs(local_deviation(p, m, gp.slope[q], gp.curvature_1_m[q], std::sqrt(plan.s[q]), plan.u[i])),
                    gr.tol * (1 + 1e-9));
      const double dp = dp_time(p, m, gp.x_m, gp.slope, gp.curvature_1_m, gr.tol, gr.vmax, gr.amax, 2000);
      std::cout << gr.name << " / " << to_string(m) << ": TOPP-RA " << plan.time_s << " s, DP " << dp << " s ("
                << 100 * (plan.time_s / dp - 1) << " %)\n";
      EXPECT_LE(std::fabs(plan.time_s / dp - 1), 0.005) << gr.name << " " << to_string(m);
    }
  }
}

// ---- Infeasible problems ----
TEST(Plan, StepInProfileIsInfeasibleWithLocation) {
  SampledProfile sp;
  for (int i = 0; i <= 2000; ++i) {
    sp.x.push_back(i * 5e-6);
    sp.z.push_back(i * 5e-6 >= 4e-3 ? 20e-6 : 0.0);  // a 20 um step at x = 4 mm
  }
  PlanInput in;
  in.cutoff_m = 0;  // unsmoothed: the step stays a step
  const PlanResult r = plan_scan(probe(), sampled_surface(sp), in);
  EXPECT_EQ(r.status, PlanStatus::infeasible);
  EXPECT_NEAR(r.infeasible_position_m, 4e-3, 10e-6);
  // the indicated height is continuous: at least half the 20 um jump at any speed
  EXPECT_NEAR(r.smallest_deviation_m, 10e-6, 1e-9);
  EXPECT_NE(r.message.find("step"), std::string::npos) << r.message;
  EXPECT_TRUE(r.x_m.empty());
}

// A polyline is not a step: a coarse, unsmoothed triangle wave (legs of 4 samples 0.25 mm apart,
// 2 um high) has a kink at every apex, where the slope changes sign; its deviation vanishes with the
// speed, so it is planned and verified, not called a step (the neighbours' mean chord slope alone
// would have flagged every apex). A step between such kinks still is one.
TEST(Plan, KinksOfAPolylineAreNotSteps) {
  SampledProfile sp;
  for (int i = 0; i <= 80; ++i) {
    const int phase = i % 8;
    sp.x.push_back(i * 0.25e-3);
    sp.z.push_back(0.5e-6 * (phase <= 4 ? phase : 8 - phase));
  }
  PlanInput in;
  in.cutoff_m = 0;
  const Probe p = probe();
  const PlanResult r = plan_scan(p, sampled_surface(sp), in);
  ASSERT_EQ(r.status, PlanStatus::ok) << r.message;
  EXPECT_LE(r.max_deviation_m, in.tolerance_m);
  EXPECT_LE(odeint_replay(p, r, sampled_surface(sp), in.measure), in.tolerance_m * 1.01);
  // the same with a 5 um step inside a leg
  for (std::size_t i = 0; i < sp.z.size(); ++i)
    if (sp.x[i] > 10.1e-3) sp.z[i] += 5e-6;
  const PlanResult s = plan_scan(p, sampled_surface(sp), in);
  EXPECT_EQ(s.status, PlanStatus::infeasible);
  EXPECT_NEAR(s.infeasible_position_m, 10.125e-3, 1e-9);
  EXPECT_NE(s.message.find("step"), std::string::npos) << s.message;
}

TEST(Plan, OverTightToleranceIsInfeasibleWithLocation) {
  PlanInput in;
  in.tolerance_m = 0.08e-6;
  in.min_velocity_m_s = 0.15;  // the arc needs < 0.1 m/s in places
  const PlanResult r = plan_scan(probe(), parse_surface_spec("paper-arc"), in);
  ASSERT_EQ(r.status, PlanStatus::infeasible);
  EXPECT_GE(r.infeasible_position_m, 30e-3);
  EXPECT_LE(r.infeasible_position_m, 60e-3);
  // Smallest achievable deviation at the worst knot, by brute force over v in [v_min, v_max] with the
  // best acceleration: min_v max(0, |e(v, a = 0)| - |e(v = 0, a_max)|) (the a-term is k z' a).
  const Probe p = probe();
  const Surface s = parse_surface_spec("paper-arc");
  const double x = r.infeasible_position_m;
  const double g = s.slope(x), c = s.curvature(x);
  const double ea = std::fabs(local_deviation(p, in.measure, g, 0, 0, in.max_acceleration_m_s2));
  double best = INFINITY;
  // v_min is relaxed where it cannot be reached from rest at a_max (here the arc begins 30 mm in)
  const double vlo = std::min({in.min_velocity_m_s, std::sqrt(2 * in.max_acceleration_m_s2 * x),
                               std::sqrt(2 * in.max_acceleration_m_s2 * (90e-3 - x))});
  for (int k = 0; k <= 200000; ++k) {
    const double v = vlo + (in.max_velocity_m_s - vlo) * k / 200000.0;
    best = std::min(best, std::max(0.0, std::fabs(local_deviation(p, in.measure, g, c, v, 0)) - ea));
  }
  EXPECT_NEAR(r.smallest_deviation_m, best, 1e-4 * best);
  EXPECT_GT(r.smallest_deviation_m, in.tolerance_m);
}

TEST(Plan, BadInputThrows) {
  const Surface s = parse_surface_spec("paper-arc");
  auto bad = [&](auto edit) {
    PlanInput in;
    edit(in);
    EXPECT_THROW((void)plan_scan(probe(), s, in), InputError);
  };
  bad([](PlanInput& in) { in.tolerance_m = 0; });
  bad([](PlanInput& in) { in.tolerance_m = -1e-6; });
  bad([](PlanInput& in) { in.max_velocity_m_s = 0; });
  bad([](PlanInput& in) { in.min_velocity_m_s = 0.3; });
  bad([](PlanInput& in) { in.max_acceleration_m_s2 = 0; });
  bad([](PlanInput& in) { in.start_velocity_m_s = 0.3; });
  bad([](PlanInput& in) { in.end_velocity_m_s = 0.3; });
  bad([](PlanInput& in) { in.max_jerk_m_s3 = -1; });
  bad([](PlanInput& in) {  // a jerk-limited plan runs from rest to rest
    in.max_jerk_m_s3 = 10;
    in.start_velocity_m_s = 0.01;
  });
  SampledProfile sp{{0, 1e-3, 2e-3}, {0, 1e-6, 0}};
  PlanInput in;
  in.cutoff_m = 5e-3;
  EXPECT_THROW(plan_scan(probe(), sampled_surface(sp), in), InputError);
}

// ---- Sampled profiles: verified against the profile the probe meets (issue 9) ----
// Profiles made by tests/reference/make_plan_profiles.py (committed with the data). Every plan's
// reported deviation must equal an independent Odeint replay on the raw samples, and be within the
// tolerance, or the status is not ok.
namespace {
std::string profile_path(const std::string& name) {
  return scanbound::test::source_path("tests/reference/plan_profiles/" + name);
}

struct RawCheck {
  PlanResult r;
  double replay = NAN;  // Odeint on the raw samples [m]
};
RawCheck plan_and_replay_raw(const Probe& p, const Surface& raw, const PlanInput& in, const std::string& name) {
  RawCheck c;
  c.r = plan_scan(p, raw, in);
  EXPECT_EQ(c.r.verified_against, VerifyAgainst::profile) << name;
  EXPECT_NE(c.r.reference.find("as given"), std::string::npos) << name << ": " << c.r.reference;
  if (c.r.x_m.size() >= 2) {
    c.replay = odeint_replay(p, c.r, raw, in.measure);
    EXPECT_NEAR(c.replay, c.r.max_deviation_m, 0.01 * in.tolerance_m) << name << ": reported vs Odeint on the raw profile";
  }
  if (c.r.status == PlanStatus::ok) {
    EXPECT_LE(c.r.max_deviation_m, in.tolerance_m) << name;
    EXPECT_LE(c.replay, in.tolerance_m * 1.01) << name;
  }
  // Each baseline's status is its own verified outcome: replayed here too.
  for (const auto* b : {&c.r.constant_velocity, &c.r.paper_strategy}) {
    if (!b->has_value() || (*b)->x_m.size() < 2) continue;
    const double rb = odeint_replay(p, (*b)->x_m, (*b)->v_m_s, raw, in.measure);
    EXPECT_NEAR(rb, (*b)->max_deviation_m, 0.01 * in.tolerance_m) << name << ": " << (*b)->description;
    EXPECT_EQ((*b)->status == BaselineStatus::ok, rb <= in.tolerance_m * (1 + 1e-2)) << name << ": " << (*b)->description;
  }
  std::cout << name << ": " << to_string(c.r.status) << ", plan " << c.r.scan_time_s << " s (" << c.r.plan_source
            << "), reported " << c.r.max_deviation_m << " m, Odeint on the raw profile " << c.replay << " m, "
            << c.r.iterations << " iterations\n";
  return c;
}
}  // namespace

TEST(PlanSampled, StepIsInfeasibleWithHeightAndPlaceUnlessVerifiedAgainstTheMeanLine) {
  const Probe p = probe();
  const Surface raw = load_surface_csv(profile_path("step-10um.csv"));
  PlanInput in;
  in.tolerance_m = 0.5e-6;  // default cutoff: planned on the mean line, verified on the samples
  const RawCheck c = plan_and_replay_raw(p, raw, in, "step 10 um");
  EXPECT_EQ(c.r.status, PlanStatus::infeasible);
  EXPECT_NEAR(c.r.infeasible_position_m, 4e-3, 5e-6);
  EXPECT_NEAR(c.r.smallest_deviation_m, 5e-6, 1e-12);  // half the 10 um jump
  EXPECT_NE(c.r.message.find("steps by about 10 µm"), std::string::npos) << c.r.message;
  EXPECT_NE(c.r.message.find("x = 3.998 mm"), std::string::npos) << c.r.message;

  // --verify-against mean-line: today's behaviour, labelled; on the raw profile it is far out.
  in.verify_against = VerifyAgainst::mean_line;
  const PlanResult m = plan_scan(p, raw, in);
  ASSERT_EQ(m.status, PlanStatus::ok) << m.message;
  EXPECT_EQ(m.verified_against, VerifyAgainst::mean_line);
  EXPECT_NE(m.reference.find("not the profile the probe meets"), std::string::npos) << m.reference;
  EXPECT_GT(odeint_replay(p, m, raw, in.measure), 10 * in.tolerance_m);
}

// With the stylus tip given, the step is met as the ball meets it: an arc of radius r from the
// corner, z_tip = max(0, h + sqrt(r^2 - (x_s - x)^2) - r) before the step (closed form, written
// here), h after it. The plan is verified on that envelope and replayed on the closed form.
TEST(PlanSampled, StepWithTipRadiusIsVerifiedOnTheEnvelope) {
  const Probe p = probe();
  const Surface raw = load_surface_csv(profile_path("step-10um.csv"));
  const double h = 10e-6, r = 1.5e-3, xs = 4e-3;
  SampledProfile env;
  for (int i = 0; i <= 80000; ++i) {  // the closed form every 0.1 um
    const double x = i * 0.1e-6, d = xs - x;
    env.x.push_back(x);
    env.z.push_back(x >= xs ? h : std::max(0.0, h + std::sqrt(std::max(0.0, r * r - d * d)) - r));
  }
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  in.tip_radius_m = r;
  in.baselines = false;
  const PlanResult res = plan_scan(p, raw, in);
  ASSERT_EQ(res.status, PlanStatus::ok) << res.message;
  EXPECT_EQ(res.verified_against, VerifyAgainst::tip_envelope);
  EXPECT_DOUBLE_EQ(res.tip_radius_m, r);
  EXPECT_NE(res.reference.find("stylus tip of radius 1.5 mm"), std::string::npos) << res.reference;
  const double rep = odeint_replay(p, res, sampled_surface(env), in.measure);
  EXPECT_NEAR(rep, res.max_deviation_m, 0.01 * in.tolerance_m);
  EXPECT_LE(rep, in.tolerance_m * 1.01);
  std::cout << "step with a 1.5 mm tip: plan " << res.scan_time_s << " s, reported " << res.max_deviation_m
            << " m, Odeint on the closed-form envelope " << rep << " m\n";
  // Without a tip radius, tip-envelope verification is refused with the parameter named.
  in.tip_radius_m.reset();
  in.verify_against = VerifyAgainst::tip_envelope;
  EXPECT_THROW(plan_scan(p, raw, in), InputError);
}

TEST(PlanSampled, TurnedShaftWithFeedMarksAndGroove) {
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  plan_and_replay_raw(probe(), load_surface_csv(profile_path("shaft.csv")), in, "shaft");
}

TEST(PlanSampled, SineGivenAsSamples) {
  PlanInput in;
  in.tolerance_m = 0.2e-6;
  plan_and_replay_raw(probe(), load_surface_csv(profile_path("sine-0.8mm.csv")), in, "sine 5 um / 0.8 mm as CSV");
}

TEST(PlanSampled, LongCutoffPlansSmoothVerifiesRaw) {
  PlanInput in;
  in.tolerance_m = 0.5e-6;
  in.cutoff_m = 2.5e-3;  // the README's example cutoff
  const std::string waviness = scanbound::test::source_path("examples/data/profile-waviness.csv");
  for (const auto& [file, name] : {std::pair{waviness, std::string("waviness, cutoff 2.5 mm")},
                                   std::pair{profile_path("kinks.csv"), std::string("kinks, cutoff 2.5 mm")}}) {
    const RawCheck c = plan_and_replay_raw(probe(), load_surface_csv(file), in, name);
    EXPECT_DOUBLE_EQ(c.r.cutoff_m, 2.5e-3);
  }
}

// A fixed strategy over the tolerance is `exceeds`, never ok: the paper's published choice for
// paper-arc (40 mm/s across the arc) at a 20 nm tolerance.
TEST(PlanSampled, PublishedBaselineOverTheToleranceExceeds) {
  const Probe p = probe();
  const Surface s = parse_surface_spec("paper-arc");
  PlanInput in;
  in.tolerance_m = 20e-9;
  in.published = paper_arc_published_strategy();
  const PlanResult r = plan_scan(p, s, in);
  ASSERT_TRUE(r.paper_as_published);
  const Baseline& b = *r.paper_as_published;
  const double rep = odeint_replay(p, b.x_m, b.v_m_s, s, in.measure);
  EXPECT_NEAR(rep, b.max_deviation_m, 0.01 * in.tolerance_m);
  EXPECT_GT(rep, in.tolerance_m);
  EXPECT_EQ(b.status, BaselineStatus::exceeds);
  EXPECT_STREQ(to_string(b.status), "exceeds");
}

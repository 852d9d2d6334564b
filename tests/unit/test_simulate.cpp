// Simulation: the closed form for a sine from rest against Boost.Odeint (all damping regimes); the
// exact FOH simulation against the closed form, against Odeint on accelerated scans and sampled
// profiles, and its exactness for piecewise-linear input; series and summary; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "reference/odeint_reference.hpp"
#include "scanbound/error.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/simulate.hpp"
#include "support.hpp"

using namespace scanbound;
using scanbound::test::odeint_response;
using scanbound::test::OdeintSettings;

namespace {
constexpr double pi = std::numbers::pi;

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

std::vector<double> linspace_times(double T, int n) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = T * (i + 1) / n;
  return t;
}

// |H(jw)| directly from the polynomial.
double gain(double wn, double xi, double w) {
  const std::complex<double> s(0, w);
  return std::abs(wn * wn / (s * s + 2 * xi * wn * s + wn * wn));
}
}  // namespace

// ---- closed form (sine from rest) against Odeint -----------------------------------------------

TEST(ClosedForm, MatchesOdeintInEveryDampingRegime) {
  const double A = 1e-5;
  const std::vector<double> xis = {1e-3,     0.02, 0.3, 0.7071, 0.999, 1 - 1e-6, 1 - 1e-10, 1.0,
                                   1 + 1e-10, 1 + 1e-6, 1.001, 1.5, 5.0};
  const std::vector<double> rs = {0.05, 0.5, 0.97, 1.0, 1.6, 7.0};
  double worst = 0;
  for (double fn : {160.0, 3000.0}) {
    const double wn = 2 * pi * fn;
    for (double xi : xis) {
      const Probe p = probe_from_modal(fn, xi);
      for (double r : rs) {
        SCOPED_TRACE(::testing::Message() << "f_n " << fn << " xi " << xi << " r " << r);
        const double w = r * wn;
        const double T = std::max(12 * 2 * pi / wn, 2.5 * 2 * pi / w);
        const auto times = linspace_times(T, 240);
        const auto ref = odeint_response(wn, xi, [&](double t) { return A * std::sin(w * t); }, times, {}, 0, 0,
                                         OdeintSettings{1e-14, 1e-13, A});
        const double scale = max_abs(ref);
        double err = 0;
        for (std::size_t k = 0; k < times.size(); ++k)
          err = std::max(err, std::fabs(sine_response_from_rest(p, A, w, times[k]) - ref[k]));
        EXPECT_LE(err, 1e-8 * scale);
        worst = std::max(worst, err / scale);
      }
    }
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("closed form vs Odeint: worst |delta| / max|y| = %.3g\n", worst);
}

TEST(ClosedForm, ContinuousAcrossCriticalDamping) {
  // The three branches (cos/sin, polynomial, cosh/sinh) must join: xi = 1 -+ 1e-9 vs xi = 1.
  const double A = 1.0, fn = 100.0, wn = 2 * pi * fn;
  const Probe below = probe_from_modal(fn, 1 - 1e-9), crit = probe_from_modal(fn, 1.0), above = probe_from_modal(fn, 1 + 1e-9);
  for (double r : {0.1, 1.0, 3.0})
    for (double t = 0; t < 50 / wn; t += 0.37 / wn) {
      const double c = sine_response_from_rest(crit, A, r * wn, t);
      EXPECT_NEAR(sine_response_from_rest(below, A, r * wn, t), c, 1e-8);
      EXPECT_NEAR(sine_response_from_rest(above, A, r * wn, t), c, 1e-8);
    }
  // From rest: y(0) = 0; and it tends to the steady state A|H| sin(w t + arg H).
  for (double xi : {0.05, 1.0, 4.0}) {
    const Probe p = probe_from_modal(fn, xi);
    const double w = 0.7 * wn;
    EXPECT_NEAR(sine_response_from_rest(p, A, w, 0.0), 0.0, 1e-15);
    const double h = 1e-7 / wn;
    EXPECT_NEAR(sine_response_from_rest(p, A, w, h) / h, 0.0, 1e-5 * wn);  // y'(0) = 0
    const double tl = 60 * 2 * xi / wn + 400 / (xi * wn);                  // transients gone
    const auto H = wn * wn / std::complex<double>(wn * wn - w * w, 2 * xi * wn * w);
    EXPECT_NEAR(sine_response_from_rest(p, A, w, tl), A * std::abs(H) * std::sin(w * tl + std::arg(H)), 1e-9);
  }
}

// ---- FOH simulation against the closed form ----------------------------------------------------

namespace {
// Max |z_m - closed form| over a uniform scan of z = A sin(2 pi x/l) from x = 0 (z(0) = 0).
double foh_vs_closed_form(const Probe& p, double A, double l, double r, double periods, double dt,
                          std::size_t* samples = nullptr) {
  const double wn = p.natural_frequency_rad_s, w = r * wn, v = w * l / (2 * pi);
  const double T = std::max(periods * 2 * pi / w, 6 * 2 * pi / wn);
  SimulationOptions opt;
  opt.length_m = v * T;
  if (dt > 0) opt.time_step_s = dt;  // 0: the default step
  const SimulationResult res = simulate(p, sine_surface(A, l), uniform_motion(v), opt);
  if (samples) *samples = res.samples;
  double err = 0;
  for (std::size_t k = 0; k < res.samples; ++k)
    err = std::max(err, std::fabs(res.series.z_m[k] - sine_response_from_rest(p, A, w, res.series.t[k])));
  return err;
}
}  // namespace

TEST(Foh, MatchesClosedFormToOneMillionthOfTheAmplitude) {
  const double A = 40e-6, l = 2e-3;
  struct C {
    double fn, xi;
  };
  for (C c : {C{160, 0.02}, C{160, 0.2}, C{160, 1.0}, C{50, 2.5}, C{5000, 0.3}, C{1.0, 0.7}}) {
    const Probe p = probe_from_modal(c.fn, c.xi);
    const double wn = p.natural_frequency_rad_s;
    for (double r : {0.2, 0.9, 2.0}) {
      SCOPED_TRACE(::testing::Message() << "f_n " << c.fn << " xi " << c.xi << " r " << r);
      const double dt = 1e-3 / std::max(r, 1.0) / wn;  // hold error (w dt)^2/12 |H| < 1e-7 |H|
      const double err = foh_vs_closed_form(p, A, l, r, 3, dt);
      EXPECT_LE(err, 1e-6 * A);
    }
  }
}

TEST(Foh, DefaultStepErrorIsTheDocumentedHoldErrorAndSecondOrder) {
  // The hold's error for smooth input is about (w dt)^2/12 |H| of the amplitude (simulate.hpp), and
  // halves the step -> a quarter of the error (a zero-order hold would be first order).
  const double A = 40e-6, l = 2e-3;
  for (double xi : {0.02, 0.5, 2.0}) {
    const Probe p = probe_from_modal(160, xi);
    const double wn = p.natural_frequency_rad_s;
    for (double r : {0.3, 1.5}) {
      SCOPED_TRACE(::testing::Message() << "xi " << xi << " r " << r);
      const double w = r * wn, v = w * l / (2 * pi);
      const double dt = choose_time_step(p, sine_surface(A, l), uniform_motion(v));
      EXPECT_NEAR(dt, std::min(2 * pi / wn, l / v) / 100, 1e-12 * dt);
      const double e1 = foh_vs_closed_form(p, A, l, r, 4, 0);
      const double e2 = foh_vs_closed_form(p, A, l, r, 4, dt / 2);
      // (the hold error also excites the natural mode at the start, hence the factor 3)
      const double bound = std::pow(w * dt, 2) / 12 * std::max(1.0, gain(wn, xi, w)) * A;
      EXPECT_LE(e1, 3 * bound);
      EXPECT_GT(e1 / e2, 3.5);
      EXPECT_LT(e1 / e2, 4.5);
    }
  }
}

TEST(Foh, SeededRandomCasesMatchTheClosedForm) {
  std::mt19937_64 rng(20260611);
  std::uniform_real_distribution<double> U(0, 1);
  auto logu = [&](double lo, double hi) { return lo * std::pow(hi / lo, U(rng)); };
  for (int i = 0; i < 24; ++i) {
    const double fn = logu(1, 1e5), xi = logu(1e-4, 5), r = logu(0.05, 5), A = logu(1e-7, 1e-3), l = logu(1e-5, 1e-1);
    SCOPED_TRACE(::testing::Message() << "f_n " << fn << " xi " << xi << " r " << r << " A " << A << " l " << l);
    const Probe p = probe_from_modal(fn, xi);
    const double dt = 1e-3 / std::max(r, 1.0) / p.natural_frequency_rad_s;
    const double err = foh_vs_closed_form(p, A, l, r, 2, dt);
    std::printf("f_n %9.4g  xi %9.3g  r %6.3f  |delta|/A %.2e\n", fn, xi, r, err / A);
    EXPECT_LE(err, 1e-6 * A);
  }
}

// ---- exactness of the discretization for piecewise-linear input --------------------------------

TEST(Foh, ExactForPiecewiseLinearInputAtAnyStep) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> N(0, 1e-5);
  for (double xi : {0.02, 1.0, 3.0}) {
    const Probe p = probe_from_modal(160, xi);
    const double wn = p.natural_frequency_rad_s;
    for (double dt_tn : {0.01, 0.37, 2.0}) {  // steps of 1 %, 37 % and 200 % of the natural period
      SCOPED_TRACE(::testing::Message() << "xi " << xi << " dt/T_n " << dt_tn);
      const double dt = dt_tn * 2 * pi / wn;
      std::vector<double> u(151);
      for (auto& x : u) x = N(rng);
      const DiscreteSystem sys = discretize_foh(p, dt);
      EXPECT_DOUBLE_EQ(sys.time_step_s, dt);
      const auto y = filter_foh(sys, u);
      ASSERT_EQ(y.size(), u.size());
      // Odeint on the same piecewise-linear input, restarted at every sample.
      std::vector<double> times(u.size());
      for (std::size_t k = 0; k < u.size(); ++k) times[k] = dt * static_cast<double>(k);
      auto uin = [&](double t) {
        const double s = t / dt;
        std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(s), u.size() - 2);
        const double f = s - static_cast<double>(k);
        return u[k] + f * (u[k + 1] - u[k]);
      };
      const auto ref = odeint_response(wn, xi, uin, times, times, u[0], 0.0, OdeintSettings{1e-14, 1e-13, 1e-5});
      double err = 0;
      for (std::size_t k = 0; k < u.size(); ++k) err = std::max(err, std::fabs(y[k] - ref[k]));
      EXPECT_LE(err, 1e-9 * max_abs(u));
      // causal: any prefix (odd and even lengths, 1, 2, 3 samples) gives the same values
      for (std::size_t n : {1u, 2u, 3u, 4u, 5u, 150u}) {
        const auto yp = filter_foh(sys, std::span<const double>(u.data(), n));
        ASSERT_EQ(yp.size(), n);
        for (std::size_t k = 0; k < n; ++k) EXPECT_NEAR(yp[k], ref[k], 1e-9 * max_abs(u)) << "n " << n << " k " << k;
      }
      // in place (output aliases input)
      std::vector<double> w = u;
      filter_foh(sys, w, w);
      for (std::size_t k = 0; k < u.size(); ++k) EXPECT_EQ(w[k], y[k]);
    }
  }
  // a constant input stays at equilibrium; a step has the DC gain 1
  const Probe p = probe_from_modal(160, 0.3);
  const auto sys = discretize_foh(p, 1e-4);
  const auto y = filter_foh(sys, std::vector<double>(100, 2e-6));
  for (double v : y) EXPECT_NEAR(v, 2e-6, 1e-13 * 2e-6);  // phi + gamma0 reproduce the DC gain to rounding
  EXPECT_THROW(discretize_foh(p, 0), InputError);
  EXPECT_THROW(discretize_foh(p, -1e-3), InputError);
  EXPECT_THROW(discretize_foh(p, NAN), InputError);
  std::vector<double> in(3), out(2);
  EXPECT_THROW(filter_foh(sys, in, out), InputError);
  EXPECT_TRUE(filter_foh(sys, std::vector<double>{}).empty());
}

// ---- accelerated scans against Odeint -----------------------------------------------------------

namespace {
// Own kinematics, independent of the engine's motion models.
struct Profile {
  // piecewise constant acceleration (or jerk, if j is given): segment start times, positions,
  // velocities, accelerations, jerks
  std::vector<double> t0, x0, v0, a, j;
  double x(double t) const {
    std::size_t i = 0;
    while (i + 1 < t0.size() && t >= t0[i + 1]) ++i;
    const double u = t - t0[i];
    return x0[i] + v0[i] * u + 0.5 * a[i] * u * u + (j.empty() ? 0.0 : j[i] * u * u * u / 6);
  }
};
// S-curve with a cruise, integrated here segment by segment: jerk +J, hold, -J (acceleration phase),
// cruise, then the mirror image. a_max reached when V J >= A^2 (Tj = A/J), else Tj = sqrt(V/J).
Profile scurve_profile(double V, double A, double J, double L) {
  const double Tj = V * J >= A * A ? A / J : std::sqrt(V / J), Ta = V * J >= A * A ? V / A - A / J : 0.0;
  const double Tc = (L - V * (2 * Tj + Ta)) / V;
  Profile p;
  double t = 0, x = 0, v = 0, a = 0;
  for (auto [T, Jk] : {std::pair{Tj, J}, {Ta, 0.0}, {Tj, -J}, {Tc, 0.0}, {Tj, -J}, {Ta, 0.0}, {Tj, J}, {1.0, 0.0}}) {
    p.t0.push_back(t);
    p.x0.push_back(x);
    p.v0.push_back(v);
    p.a.push_back(a);
    p.j.push_back(Jk);
    x += v * T + a * T * T / 2 + Jk * T * T * T / 6;
    v += a * T + Jk * T * T / 2;
    a += Jk * T;
    t += T;
  }
  p.v0.back() = 0;  // at rest after the end (rounding)
  p.a.back() = 0;
  return p;
}
Profile accel_profile(double acc, double v) {
  const double t1 = v / acc;
  return {{0, t1}, {0, v * v / (2 * acc)}, {0, v}, {acc, 0}, {}};
}
Profile trapezoid_profile(double v, double acc, double L) {
  const double t1 = v / acc, d = v * v / (2 * acc);
  if (2 * d >= L) {
    const double vp = std::sqrt(acc * L), th = vp / acc;
    return {{0, th, 2 * th}, {0, L / 2, L}, {0, vp, 0}, {acc, -acc, 0}, {}};
  }
  const double tc = (L - 2 * d) / v;
  return {{0, t1, t1 + tc, 2 * t1 + tc}, {0, d, L - d, L}, {0, v, v, 0}, {acc, 0, -acc, 0}, {}};
}

struct ScanCase {
  const char* name;
  Motion motion;
  Profile prof;
  double length;
};

// Max |z_m(FOH) - z_m(Odeint)| for z = A sin(2 pi x/l) along the profile.
double scan_error(const Probe& p, const ScanCase& c, double A, double l, double dt, double* used_dt = nullptr) {
  SimulationOptions opt;
  opt.length_m = c.length;
  if (dt > 0) opt.time_step_s = dt;  // 0: the default step
  const SimulationResult res = simulate(p, sine_surface(A, l), c.motion, opt);
  if (used_dt) *used_dt = res.time_step_s;
  // subsample the series for the reference (every k-th sample, and the last)
  std::vector<double> times;
  std::vector<std::size_t> idx;
  const std::size_t stride = std::max<std::size_t>(1, res.samples / 3000);
  for (std::size_t k = 0; k < res.samples; k += stride) {
    times.push_back(res.series.t[k]);
    idx.push_back(k);
  }
  const auto ref = odeint_response(p.natural_frequency_rad_s, p.damping_ratio,
                                   [&](double t) { return A * std::sin(2 * pi * c.prof.x(t) / l); }, times,
                                   c.prof.t0, 0.0, 0.0, OdeintSettings{1e-14, 1e-13, A});
  double err = 0;
  for (std::size_t j = 0; j < idx.size(); ++j) {
    err = std::max(err, std::fabs(res.series.z_m[idx[j]] - ref[j]));
    EXPECT_NEAR(res.series.x[idx[j]], c.prof.x(times[j]), 1e-12) << c.name;
  }
  return err;
}
}  // namespace

TEST(Foh, AcceleratedScansMatchOdeint) {
  const double A = 40e-6, l = 2e-3;
  const std::vector<ScanCase> cases = {
      {"accel 200mm/s^2 to 60mm/s", accel_motion(0.2, 0.06), accel_profile(0.2, 0.06), 12e-3},
      {"accel 2m/s^2 to 250mm/s", accel_motion(2.0, 0.25), accel_profile(2.0, 0.25), 30e-3},
      {"trapezoid 100mm/s 2m/s^2 20mm", trapezoid_motion(0.1, 2.0, 20e-3), trapezoid_profile(0.1, 2.0, 20e-3), 20e-3},
      {"triangle 100mm/s 0.5m/s^2 10mm", trapezoid_motion(0.1, 0.5, 10e-3), trapezoid_profile(0.1, 0.5, 10e-3), 10e-3},
      {"S-curve 100mm/s 2m/s^2 100m/s^3 20mm", scurve_motion(0.1, 2.0, 100, 20e-3), scurve_profile(0.1, 2.0, 100, 20e-3), 20e-3},
      {"S-curve 100mm/s, 2m/s^2 not reached at 20m/s^3, 20mm", scurve_motion(0.1, 2.0, 20, 20e-3),
       scurve_profile(0.1, 2.0, 20, 20e-3), 20e-3},
  };
  for (const Probe& p : {builtin_probe("paper-table1"), probe_from_modal(50, 1.3), probe_from_modal(300, 1.0)}) {
    for (const auto& c : cases) {
      SCOPED_TRACE(::testing::Message() << p.name << " xi " << p.damping_ratio << ": " << c.name);
      const double w_max = std::max(2 * pi * c.motion.max_velocity() / l, p.natural_frequency_rad_s);
      // explicit fine step: the hold error (w dt)^2/12 |H| is below 1e-7 A
      EXPECT_LE(scan_error(p, c, A, l, 1e-3 / w_max), 1e-6 * A);
      // default step: the documented hold error, (w dt)^2/12 |H| of the amplitude
      double dt = 0;
      const double e = scan_error(p, c, A, l, 0, &dt);
      const double w = 2 * pi * c.motion.max_velocity() / l;
      const double peak = p.damping_ratio < 0.7 ? characteristics(p).peak_gain : 1.0;
      EXPECT_LE(e, 1.5 * std::pow(w * dt, 2) / 12 * peak * A + 1e-9 * A);
    }
  }
}

// ---- sampled profiles against Odeint on the same interpolated input ----------------------------

namespace {
SampledProfile random_profile(std::mt19937_64& rng, double length, double mean_dx, bool uniform) {
  std::uniform_real_distribution<double> U(0.3, 1.7);
  std::normal_distribution<double> N(0, 0.5e-6);
  SampledProfile s;
  for (double x = 0; x <= length + 1e-15;) {
    s.x.push_back(x);
    s.z.push_back(10e-6 * std::sin(2 * pi * x / 2.5e-3) + 3e-6 * std::sin(2 * pi * x / 0.7e-3 + 1) + N(rng));
    x = uniform ? mean_dx * static_cast<double>(s.x.size()) : x + mean_dx * U(rng);
  }
  return s;
}
// Own linear interpolation (clamped), independent of the engine.
double lerp_profile(const SampledProfile& s, double x) {
  if (x <= s.x.front()) return s.z.front();
  if (x >= s.x.back()) return s.z.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(s.x.begin(), s.x.end(), x) - s.x.begin()) - 1;
  return s.z[i] + (x - s.x[i]) / (s.x[i + 1] - s.x[i]) * (s.z[i + 1] - s.z[i]);
}
// Times at which a profile's knot is passed, for a motion given by own kinematics.
double time_at(const Profile& pr, double x) {
  double lo = 0, hi = 1;
  while (pr.x(hi) < x) hi *= 2;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (lo + hi);
    (pr.x(m) < x ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

double sampled_error(const Probe& p, const SampledProfile& prof, const Motion& m, const Profile& pr, double dt,
                     double* used_dt = nullptr) {
  SimulationOptions opt;
  if (dt > 0) opt.time_step_s = dt;  // 0: the default step
  const SimulationResult res = simulate(p, sampled_surface(prof), m, opt);
  if (used_dt) *used_dt = res.time_step_s;
  std::vector<double> times, breaks(pr.t0);
  std::vector<std::size_t> idx;
  const std::size_t stride = std::max<std::size_t>(1, res.samples / 3000);
  for (std::size_t k = 0; k < res.samples; k += stride) {
    times.push_back(res.series.t[k]);
    idx.push_back(k);
  }
  for (double xk : prof.x) breaks.push_back(time_at(pr, xk));
  const auto ref = odeint_response(p.natural_frequency_rad_s, p.damping_ratio,
                                   [&](double t) { return lerp_profile(prof, pr.x(t)); }, times, breaks,
                                   prof.z.front(), 0.0, OdeintSettings{1e-14, 1e-13, 1e-5});
  double err = 0;
  for (std::size_t j = 0; j < idx.size(); ++j) err = std::max(err, std::fabs(res.series.z_m[idx[j]] - ref[j]));
  return err;
}
}  // namespace

TEST(Foh, SampledProfileMatchesOdeint) {
  std::mt19937_64 rng(99);
  const Probe p = builtin_probe("paper-table1");
  const double zscale = 10e-6;
  // (a) uniform grid at uniform velocity, default step: the steps land on the knots -> exact
  {
    const SampledProfile prof = random_profile(rng, 8e-3, 10e-6, true);
    const double v = 0.2;  // dx/v = 50 us < T_n/100 = 62 us: one step per sample interval
    double dt = 0;
    const double e = sampled_error(p, prof, uniform_motion(v), Profile{{0}, {0}, {v}, {0}, {}}, 0, &dt);
    EXPECT_NEAR(dt, 10e-6 / v, 1e-9 * dt);
    EXPECT_LE(e, 1e-9 * zscale);
    // slower, so that T_n/100 < dx/v: the default step no longer lands on every knot
    const double v2 = 0.02;
    const double e2 = sampled_error(p, prof, uniform_motion(v2), Profile{{0}, {0}, {v2}, {0}, {}}, 0, &dt);
    std::printf("uniform grid, dx/v = %.3g s, default dt %.3g s: error %.3g m (%.2g of the height scale)\n",
                10e-6 / v2, dt, e2, e2 / zscale);
    EXPECT_LE(e2, 1e-6 * zscale);
  }
  // (b) non-uniform grid, uniform and accelerated motion, explicit steps: converges to the reference
  const SampledProfile prof = random_profile(rng, 8e-3, 40e-6, false);
  struct M {
    const char* name;
    Motion m;
    Profile pr;
  };
  for (const M& c : {M{"uniform 15mm/s", uniform_motion(0.015), Profile{{0}, {0}, {0.015}, {0}, {}}},
                     M{"accel 0.1m/s^2 to 30mm/s", accel_motion(0.1, 0.03), accel_profile(0.1, 0.03)}}) {
    SCOPED_TRACE(c.name);
    const double e1 = sampled_error(p, prof, c.m, c.pr, 2e-5);
    const double e2 = sampled_error(p, prof, c.m, c.pr, 2e-6);
    EXPECT_LE(e2, 1e-6 * zscale);
    EXPECT_LT(e2, e1);
    // default step
    double dt = 0;
    const double e0 = sampled_error(p, prof, c.m, c.pr, 0, &dt);
    std::printf("sampled profile, %s: default dt %.3g s error %.3g m (%.2g of the height scale); "
                "dt 2e-5: %.3g m, dt 2e-6: %.3g m\n",
                c.name, dt, e0, e0 / zscale, e1, e2);
    // Not exact: the time steps do not land on the (non-uniform) knots, and the hold's chord cuts
    // each kink. Measured: about 2e-4 of the height scale (2 nm on 10 um) at the default step.
    EXPECT_LE(e0, 5e-4 * zscale);
  }
}

TEST(Simulate, SampledProfileStartsAtItsFirstSample) {
  SampledProfile prof{{3e-3, 4e-3, 6e-3}, {1e-6, 3e-6, -1e-6}};
  const Probe p = probe_from_modal(500, 0.5);
  const SimulationResult r = simulate(p, sampled_surface(prof), uniform_motion(0.01));
  EXPECT_DOUBLE_EQ(r.series.x.front(), 3e-3);
  EXPECT_NEAR(r.series.x.back(), 6e-3, 1e-15);
  EXPECT_NEAR(r.duration_s, 3e-3 / 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(r.series.z.front(), 1e-6);
  EXPECT_DOUBLE_EQ(r.series.z_m.front(), 1e-6);  // starts at equilibrium with z(x(0))
}

TEST(Simulate, SumWithASampledProfileStartsAtTheProfile) {
  // profile on [5, 15] mm plus a small sine: the scan covers the profile, not [0, 10] mm
  SampledProfile prof{{5e-3, 10e-3, 15e-3}, {0.0, 4e-6, 0.0}};
  const Surface sum = sum_surface({sampled_surface(prof), sine_surface(0.1e-6, 1e-3)});
  EXPECT_DOUBLE_EQ(sum.start(), 5e-3);
  EXPECT_DOUBLE_EQ(sum.length(), 10e-3);
  const SimulationResult r = simulate(probe_from_modal(500, 0.5), sum, uniform_motion(0.01));
  EXPECT_DOUBLE_EQ(r.series.x.front(), 5e-3);
  EXPECT_NEAR(r.series.x.back(), 15e-3, 1e-15);
  EXPECT_NEAR(r.series.z.front(), 0.1e-6 * std::sin(2 * pi * 5.0), 1e-15);
  const std::size_t mid = r.samples / 2;  // x = 10 mm: the profile's peak
  EXPECT_NEAR(r.series.z[mid], 4e-6 + 0.1e-6 * std::sin(2 * pi * r.series.x[mid] / 1e-3), 1e-9);
}

// ---- series and summary --------------------------------------------------------------------------

TEST(Simulate, SeriesAndSummary) {
  const Probe p = builtin_probe("paper-table1");
  const double A = 40e-6, l = 2e-3, a = 0.2, v = 0.06, L = 12e-3;
  SimulationOptions opt;
  opt.length_m = L;
  const SimulationResult r = simulate(p, sine_surface(A, l), accel_motion(a, v), opt);
  const Profile pr = accel_profile(a, v);
  const double T = v / a + (L - v * v / (2 * a)) / v;
  EXPECT_NEAR(r.duration_s, T, 1e-12);
  ASSERT_EQ(r.series.t.size(), r.samples);
  EXPECT_NEAR(r.time_step_s * static_cast<double>(r.samples - 1), T, 1e-12);
  EXPECT_LE(r.time_step_s, 2 * pi / p.natural_frequency_rad_s / 100 * (1 + 1e-9));
  double mx = 0, mxpos = 0, ss = 0;
  for (std::size_t k = 0; k < r.samples; ++k) {
    const double t = r.series.t[k];
    EXPECT_NEAR(t, r.time_step_s * static_cast<double>(k), 1e-12);
    EXPECT_NEAR(r.series.x[k], pr.x(t), 1e-12);
    EXPECT_NEAR(r.series.v[k], t < v / a ? a * t : v, 1e-12);
    EXPECT_NEAR(r.series.a[k], t < v / a ? a : 0, 1e-12);
    EXPECT_NEAR(r.series.z[k], A * std::sin(2 * pi * r.series.x[k] / l), 1e-15);
    EXPECT_DOUBLE_EQ(r.series.e[k], r.series.z_m[k] - r.series.z[k]);
    if (std::fabs(r.series.e[k]) > mx) {
      mx = std::fabs(r.series.e[k]);
      mxpos = r.series.x[k];
    }
    ss += r.series.e[k] * r.series.e[k];
  }
  EXPECT_DOUBLE_EQ(r.max_abs_deviation_m, mx);
  EXPECT_DOUBLE_EQ(r.max_abs_deviation_position_m, mxpos);
  EXPECT_NEAR(r.rms_deviation_m, std::sqrt(ss / static_cast<double>(r.samples)), 1e-15);
  // summary only
  opt.keep_series = false;
  const SimulationResult s = simulate(p, sine_surface(A, l), accel_motion(a, v), opt);
  EXPECT_TRUE(s.series.t.empty());
  EXPECT_TRUE(s.series.z_m.empty());
  EXPECT_EQ(s.samples, r.samples);
  EXPECT_DOUBLE_EQ(s.max_abs_deviation_m, r.max_abs_deviation_m);
  EXPECT_DOUBLE_EQ(s.rms_deviation_m, r.rms_deviation_m);
  // duration instead of length
  SimulationOptions od;
  od.duration_s = 0.05;
  od.time_step_s = 1e-4;
  const SimulationResult d = simulate(p, sine_surface(A, l), uniform_motion(0.01), od);
  EXPECT_EQ(d.samples, 501u);
  EXPECT_NEAR(d.duration_s, 0.05, 1e-15);
}

// The local quasi-static estimate next to the exact deviation. A sine at uniform velocity, with
// damping heavy enough that the start-up transient has gone after 0.1 s. The estimate is the
// expansion of H(s) - 1 to second order, L(s) = -tau s - (1 - 4 xi^2) s^2/w_n^2, so in the steady state
// e - e_local = A Im[(H(jw) - 1 - L(jw)) e^{jwt}]: its maximum is A |H(jw) - 1 - L(jw)|, about
// A |4 xi - 8 xi^3| r^3 (r = w/w_n; the next term of 1/(1 + 2 xi u + u^2) = 1 - 2 xi u + (4 xi^2 - 1) u^2 + ...).
TEST(Simulate, LocalEstimateNextToTheExactDeviation) {
  const double fn = 160, xi = 0.3, A = 40e-6, l = 2e-3;
  const Probe p = probe_from_modal(fn, xi);
  const double wn = 2 * pi * fn, tau = 2 * xi / wn, k = 2 * pi / l;
  for (double v : {0.01, 0.02, 0.04}) {
    SCOPED_TRACE(::testing::Message() << "v " << v);
    SimulationOptions opt;
    opt.length_m = 20e-3;
    opt.local_estimate = true;
    const SimulationResult r = simulate(p, sine_surface(A, l), uniform_motion(v), opt);
    ASSERT_EQ(r.series.e_local.size(), r.samples);
    const double w = k * v, rr = w / wn;
    const std::complex<double> jw(0, w);
    const std::complex<double> H = wn * wn / (jw * jw + 2 * xi * wn * jw + wn * wn);
    const double residual = A * std::abs(H - 1.0 + tau * jw + (1 - 4 * xi * xi) * jw * jw / (wn * wn));
    double worst = 0, mx = 0;
    for (std::size_t i = 0; i < r.samples; ++i) {
      const double x = r.series.x[i];
      // the estimate from z' = A k cos(k x), z'' = -A k^2 sin(k x), a = 0
      const double want = -tau * A * k * std::cos(k * x) * v - (1 - 4 * xi * xi) * (-A * k * k * std::sin(k * x)) * v * v / (wn * wn);
      ASSERT_NEAR(r.series.e_local[i], want, 1e-12 * A);
      mx = std::max(mx, std::fabs(want));
      if (r.series.t[i] > 0.1) worst = std::max(worst, std::fabs(r.series.e[i] - r.series.e_local[i]));
    }
    EXPECT_NEAR(r.max_abs_local_deviation_m, mx, 1e-15);
    EXPECT_NEAR(worst, residual, 2e-3 * residual);
    EXPECT_NEAR(residual, A * std::fabs(4 * xi - 8 * xi * xi * xi) * rr * rr * rr, 0.2 * residual);  // third order
    EXPECT_LT(worst, 0.05 * mx);  // a good estimate at r <= 0.125
  }
  // off by default
  SimulationOptions off;
  off.length_m = 4e-3;
  const SimulationResult r = simulate(p, sine_surface(A, l), uniform_motion(0.01), off);
  EXPECT_TRUE(r.series.e_local.empty());
  EXPECT_EQ(r.max_abs_local_deviation_m, 0);
}

// ISO 16610-21 (derived here, not taken from the code): weighting function
// s(x) = 1/(alpha lc) exp(-pi (x/(alpha lc))^2), alpha = sqrt(ln 2/pi); it passes a sine of wavelength l
// with the factor exp(-pi (alpha lc/l)^2), and turns a step of height h at x_s into
// h Phi((x - x_s)/sigma), sigma = alpha lc/sqrt(2 pi) (s is the normal density of that sigma).
namespace {
const double iso_alpha = std::sqrt(std::log(2.0) / pi);
double iso_transmission(double l, double lc) { return std::exp(-pi * std::pow(iso_alpha * lc / l, 2)); }

SampledProfile sampled(double length, double dx, const std::function<double(double)>& z, double noise = 0) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  SampledProfile p;
  const int count = static_cast<int>(std::lround(length / dx));
  for (int i = 0; i <= count; ++i) {
    p.x.push_back(i * dx);
    p.z.push_back(z(i * dx) + noise * n(rng));
  }
  return p;
}
}  // namespace

// The local estimate of a sampled profile comes from the slope and curvature of its Gaussian mean line
// (default cutoff 0.25 mm, the planner's), not from the raw samples (a 50 nm noise at 2 um spacing gave
// 145.7 mm). Reference: the closed-form local model of the analytic sine the samples were made from,
// e_ref = a (-tau z' v - (1 - 4 xi^2) z'' v^2 / w_n^2), z = A sin(k x), a its ISO transmission, pointwise
// where the kernel is whole (more than the cutoff from the ends) and in the reported maximum.
TEST(Simulate, LocalEstimateOfASampledSineIsTheClosedFormOfItsMeanLine) {
  const Probe p = builtin_probe("paper-table1");
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02, tau = 2 * xi / wn, kq = (1 - 4 * xi * xi) / (wn * wn);
  const double A = 5e-6, l = 0.8e-3, k = 2 * pi / l, v = 0.03, lc = 0.25e-3, L = 8e-3;
  for (double noise : {0.0, 50e-9}) {
    SCOPED_TRACE(noise);
    const Surface s = sampled_surface(sampled(L, 2e-6, [&](double x) { return A * std::sin(k * x); }, noise));
    SimulationOptions opt;
    opt.local_estimate = true;
    const SimulationResult r = simulate(p, s, uniform_motion(v), opt);
    ASSERT_TRUE(r.local_estimate_computed);
    EXPECT_EQ(r.local_cutoff_m, lc);
    EXPECT_EQ(r.local_cutoff_m, default_plan_cutoff_m);  // the planner's smoothing
    EXPECT_NE(r.local_derivatives.find("Gaussian mean line at cutoff 250 µm"), std::string::npos) << r.local_derivatives;
    ASSERT_EQ(r.series.e_local.size(), r.samples);
    const double a = iso_transmission(l, lc);
    const double peak = a * A * std::hypot(tau * k * v, kq * k * k * v * v);
    double worst = 0;
    for (std::size_t i = 0; i < r.samples; ++i) {
      const double x = r.series.x[i];
      if (x < lc || x > L - lc) continue;
      const double want = a * (-tau * A * k * std::cos(k * x) * v + kq * A * k * k * std::sin(k * x) * v * v);
      worst = std::max(worst, std::fabs(r.series.e_local[i] - want));
    }
    // The mean line keeps about 50 nm sqrt(dx/(sqrt(2) alpha lc)) = 5.5 nm of the noise, smooth on the scale
    // alpha lc: pointwise a few nm of e_local (2 % of the peak), far from the raw samples' 1e5-fold.
    EXPECT_LT(worst, (noise > 0 ? 0.04 : 2e-3) * peak);
    EXPECT_NEAR(r.max_abs_local_deviation_m, peak, (noise > 0 ? 0.02 : 2e-3) * peak);
    EXPECT_GE(r.max_abs_local_deviation_position_m, lc);
    EXPECT_LE(r.max_abs_local_deviation_position_m, L - lc);
  }
  // A user-set cutoff: 0.08 mm passes the 0.8 mm sine with a = exp(-pi (alpha 0.1)^2).
  const Surface s = sampled_surface(sampled(L, 2e-6, [&](double x) { return A * std::sin(k * x); }));
  SimulationOptions opt;
  opt.local_estimate = true;
  opt.local_cutoff_m = 0.08e-3;
  const SimulationResult r = simulate(p, s, uniform_motion(v), opt);
  const double peak = iso_transmission(l, 0.08e-3) * A * std::hypot(tau * k * v, kq * k * k * v * v);
  EXPECT_NEAR(r.max_abs_local_deviation_m, peak, 2e-3 * peak);
  EXPECT_EQ(r.local_cutoff_m, 0.08e-3);
}

// A 10 um step sampled every 5 um (it gave 1.698 mm): the mean line is h Phi((x - x_s)/sigma), with the
// sampled step's edge at x_s = 4 mm - dx/2 (midway between the samples the ramp joins), so
// z' = h g(x - x_s), z'' = -h (x - x_s)/sigma^2 g(x - x_s), g the normal density; the estimate's maximum
// is found on a fine grid here.
TEST(Simulate, LocalEstimateOfASampledStepIsThatOfItsMeanLine) {
  const Probe p = builtin_probe("paper-table1");
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02, tau = 2 * xi / wn, kq = (1 - 4 * xi * xi) / (wn * wn);
  const double h = 10e-6, dx = 5e-6, xs = 4e-3 - dx / 2, lc = 0.25e-3, sigma = iso_alpha * lc / std::sqrt(2 * pi);
  const Surface s = sampled_surface(sampled(8e-3, dx, [&](double x) { return x >= 4e-3 - 1e-12 ? h : 0.0; }));
  for (double v : {0.005, 0.03}) {
    SCOPED_TRACE(v);
    SimulationOptions opt;
    opt.local_estimate = true;
    const SimulationResult r = simulate(p, s, uniform_motion(v), opt);
    ASSERT_TRUE(r.local_estimate_computed);
    double want = 0;
    for (int i = -20000; i <= 20000; ++i) {
      const double u = 6 * sigma * i / 20000.0, g = std::exp(-u * u / (2 * sigma * sigma)) / (sigma * std::sqrt(2 * pi));
      want = std::max(want, std::fabs(-tau * h * g * v + kq * h * u / (sigma * sigma) * g * v * v));
    }
    EXPECT_NEAR(r.max_abs_local_deviation_m, want, 0.01 * want);
    EXPECT_NEAR(r.max_abs_local_deviation_position_m, xs, 2 * sigma);
  }
}

// Without a cutoff a sampled profile gets no local estimate (and says why); nor does a profile shorter
// than the default cutoff; a set cutoff longer than the profile is an error naming it. Analytic
// surfaces keep their own derivatives whatever the cutoff.
TEST(Simulate, LocalEstimateOfASampledProfileNeedsACutoff) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = sampled_surface(sampled(2e-3, 2e-6, [](double x) { return 1e-6 * std::sin(2 * pi * x / 1e-3); }));
  SimulationOptions opt;
  opt.local_estimate = true;
  opt.local_cutoff_m = 0;
  SimulationResult r = simulate(p, s, uniform_motion(0.01), opt);
  EXPECT_FALSE(r.local_estimate_computed);
  EXPECT_TRUE(r.series.e_local.empty());
  EXPECT_EQ(r.max_abs_local_deviation_m, 0);
  EXPECT_NE(r.local_derivatives.find("none"), std::string::npos);
  EXPECT_GT(r.max_abs_deviation_m, 0);  // the exact simulation still runs
  const Surface short_one = sampled_surface(sampled(0.2e-3, 2e-6, [](double x) { return 1e-6 * x / 1e-3; }));
  opt.local_cutoff_m.reset();  // the default
  r = simulate(p, short_one, uniform_motion(0.01), opt);
  EXPECT_FALSE(r.local_estimate_computed);
  EXPECT_NE(r.local_derivatives.find("shorter than the default cutoff"), std::string::npos) << r.local_derivatives;
  opt.local_cutoff_m = 3e-3;
  scanbound::test::expect_input_error([&] { (void)simulate(p, s, uniform_motion(0.01), opt); }, {"cutoff", "3 mm", "longer than the profile"});
  opt.local_cutoff_m = 0;
  opt.length_m = 4e-3;
  r = simulate(p, sine_surface(1e-6, 1e-3), uniform_motion(0.01), opt);
  EXPECT_TRUE(r.local_estimate_computed);
  EXPECT_EQ(r.local_cutoff_m, 0);
  EXPECT_EQ(r.local_derivatives, "the surface's analytic slope and curvature");
}

TEST(Simulate, BadInput) {
  const Probe p = builtin_probe("paper-table1");
  const Surface s = sine_surface(40e-6, 2e-3);  // unbounded: no natural length
  const Motion m = uniform_motion(0.03);
  auto opts = [](double L, double dt) {  // 0: not given
    SimulationOptions o;
    if (L != 0) o.length_m = L;
    if (dt != 0) o.time_step_s = dt;
    return o;
  };
  auto expect_error = [&](const SimulationOptions& o, const Motion& mm, const std::string& fragment) {
    try {
      (void)simulate(p, s, mm, o);
      ADD_FAILURE() << "no InputError for " << fragment;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error(opts(0, 0), m, "length");  // no length at all
  expect_error(opts(-1e-3, 0), m, "length");
  expect_error(opts(NAN, 0), m, "length");
  expect_error(opts(10e-3, -1e-5), m, "SimulationOptions.time_step_s");
  expect_error(opts(10e-3, NAN), m, "SimulationOptions.time_step_s");
  expect_error(opts(10e-3, INFINITY), m, "SimulationOptions.time_step_s");
  expect_error(opts(10e-3, 1e-12), m, "SimulationOptions.time_step_s");  // too many samples
  expect_error(opts(30e-3, 0), trapezoid_motion(0.05, 1.0, 20e-3), "never reaches");
  SimulationOptions o = opts(10e-3, 0);
  o.duration_s = -1;
  expect_error(o, m, "duration");
  Probe bad = p;
  bad.damping_ratio = 0;
  EXPECT_THROW(simulate(bad, s, m, opts(10e-3, 0)), InputError);
  EXPECT_THROW((void)sine_response_from_rest(bad, 1e-6, 100, 0.1), InputError);
}

// Surface::heights and Motion::positions (the block forms simulate() evaluates its input with)
// against height() and position() for every kind, over spans that start, end and cross the models'
// pieces and the blocks' internal chunks, in increasing and in scrambled order, and in place.
TEST(Simulate, BlockEvaluationAgreesWithTheScalarOne) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unif(0, 1);
  SampledProfile prof;
  for (double x = 1e-3; x < 12e-3; x += 0.5e-6 + 20e-6 * unif(rng)) {
    prof.x.push_back(x);
    prof.z.push_back(1e-6 * std::sin(x * 3e3) + 0.2e-6 * unif(rng));
  }
  struct SurfaceCase {
    const char* name;
    Surface s;
    double scale;  // largest |z| [m]; the vector sine/cosine are within 4 ulp, the rest is exact
    bool exact;
  };
  const std::vector<SurfaceCase> surfaces = {
      {"flat", Surface(), 0, true},
      {"sine", sine_surface(40e-6, 2e-3, 0.5), 40e-6, false},
      {"bump", bump_surface(200e-6, 3e-3, 2e-3, 8e-3), 200e-6, false},
      {"tilt", tilt_surface(0.01), 0, true},
      {"sampled", sampled_surface(prof), 0, true},
      {"sum", sum_surface({sine_surface(1e-6, 0.17e-3), bump_surface(5e-6, 2e-3, 1e-3, 6e-3), tilt_surface(-0.002),
                           sampled_surface(prof)}),
       1e-6 + 5e-6, false},
  };
  std::vector<double> xs;
  for (double x = -1e-3; x < 14e-3; x += 0.3e-6 + 13e-6 * unif(rng)) xs.push_back(x);
  std::vector<double> scrambled = xs;
  std::shuffle(scrambled.begin(), scrambled.end(), rng);
  const double eps = std::numeric_limits<double>::epsilon();
  for (const auto& c : surfaces) {
    for (const auto* in : {&xs, &scrambled}) {
      for (std::size_t block : {std::size_t{1}, std::size_t{3}, std::size_t{255}, std::size_t{256}, std::size_t{257},
                                std::size_t{1024}, in->size()}) {
        std::vector<double> z(in->size());
        for (std::size_t b = 0; b < in->size(); b += block) {
          const std::size_t len = std::min(block, in->size() - b);
          c.s.heights(std::span<const double>(in->data() + b, len), std::span<double>(z.data() + b, len));
        }
        double worst = 0;
        for (std::size_t i = 0; i < in->size(); ++i) {
          const double ref = c.s.height((*in)[i]);
          if (c.exact) {
            ASSERT_EQ(z[i], ref) << c.name << " at x = " << (*in)[i] << ", block " << block;
          }
          worst = std::max(worst, std::fabs(z[i] - ref));
        }
        EXPECT_LE(worst, 8 * eps * c.scale) << c.name << ", block " << block;
      }
    }
    std::vector<double> inplace = xs;  // z aliasing x
    c.s.heights(inplace, inplace);
    for (std::size_t i = 0; i < xs.size(); ++i)
      ASSERT_NEAR(inplace[i], c.s.height(xs[i]), 8 * eps * c.scale) << c.name << " in place at x = " << xs[i];
    std::vector<double> short_out(xs.size() - 1);
    EXPECT_THROW(c.s.heights(xs, short_out), InputError);
  }

  struct MotionCase {
    const char* name;
    Motion m;
  };
  const std::vector<MotionCase> motions = {
      {"uniform", uniform_motion(0.03)},
      {"accel", accel_motion(0.2, 0.06)},
      {"trapezoid", trapezoid_motion(0.06, 0.2, 10e-3)},
      {"triangle", trapezoid_motion(0.06, 0.2, 5e-3)},
      {"scurve", scurve_motion(0.06, 0.2, 5, 10e-3)},
      {"table", table_motion({0, 1e-3, 1.5e-3, 4e-3, 7e-3, 10e-3}, {0, 0.02, 0.05, 0.05, 0.01, 0})},
  };
  for (const auto& c : motions) {
    const double T = c.m.time_at(10e-3);
    std::vector<double> ts;
    for (double t = -0.05 * T; t < 1.2 * T; t += T * (1e-5 + 2e-4 * unif(rng))) ts.push_back(t);
    ts.push_back(0);
    std::sort(ts.begin(), ts.end());
    std::vector<double> tscr = ts;
    std::shuffle(tscr.begin(), tscr.end(), rng);
    for (const auto* in : {&ts, &tscr}) {
      for (std::size_t block : {std::size_t{1}, std::size_t{2}, std::size_t{1000}, std::size_t{1024}, in->size()}) {
        std::vector<double> x(in->size());
        for (std::size_t b = 0; b < in->size(); b += block) {
          const std::size_t len = std::min(block, in->size() - b);
          c.m.positions(std::span<const double>(in->data() + b, len), std::span<double>(x.data() + b, len));
        }
        for (std::size_t i = 0; i < in->size(); ++i)
          ASSERT_EQ(x[i], c.m.position((*in)[i])) << c.name << " at t = " << (*in)[i] << ", block " << block;
      }
    }
    std::vector<double> inplace = ts;  // x aliasing t
    c.m.positions(inplace, inplace);
    for (std::size_t i = 0; i < ts.size(); ++i) ASSERT_EQ(inplace[i], c.m.position(ts[i])) << c.name << " in place";
    std::vector<double> short_out(ts.size() - 1);
    EXPECT_THROW(c.m.positions(ts, short_out), InputError);
  }
}

// simulate() evaluates its input in blocks and runs the recurrence block by block: its series must
// be t_k = k dt, x_k = x0 + x(t_k), z_k = z(x_k) (to the vector sine's rounding), and z_m exactly
// filter_foh of that z (the same recurrence in one piece), across several block boundaries, with an
// odd and an even number of samples (the latter ends with the recurrence's one-step tail); the
// summary must be the max |e|, its position and the rms of the series.
TEST(Simulate, BlockwiseEngineEqualsTheRecurrenceOnItsSeries) {
  const Probe p = probe_from_modal(160, 0.02);
  SampledProfile prof;
  for (int i = 0; i <= 400; ++i) {
    prof.x.push_back(2e-3 + 25e-6 * i);
    prof.z.push_back(1e-6 * std::cos(0.07 * i * i));
  }
  const std::vector<std::pair<Surface, Motion>> cases = {
      {sine_surface(40e-6, 2e-3, 0.5, 10e-3), trapezoid_motion(0.06, 0.2, 10e-3)},
      {sum_surface({sampled_surface(prof), sine_surface(0.5e-6, 0.3e-3)}), table_motion({0, 4e-3, 10e-3}, {0.01, 0.03, 0.02})},
  };
  bool parity[2] = {false, false};
  for (const auto& [s, m] : cases) {
    for (int steps : {5000, 5001}) {
      SimulationOptions opt;
      opt.time_step_s = 40e-6;
      opt.duration_s = 40e-6 * steps;
      const SimulationResult r = simulate(p, s, m, opt);
      ASSERT_GT(r.samples, 4 * 1024u);
      parity[r.samples % 2] = true;
      const auto& S = r.series;
      const double dt = r.time_step_s, x0 = s.start();
      double zmax = 0;
      for (double z : S.z) zmax = std::max(zmax, std::fabs(z));
      for (std::size_t k = 0; k < r.samples; ++k) {
        ASSERT_EQ(S.t[k], dt * static_cast<double>(k));
        ASSERT_EQ(S.x[k], x0 + m.position(S.t[k]));
        ASSERT_NEAR(S.z[k], s.height(S.x[k]), 1e-14 * zmax);
        ASSERT_EQ(S.e[k], S.z_m[k] - S.z[k]);
      }
      const std::vector<double> zm = filter_foh(discretize_foh(p, dt), S.z);
      for (std::size_t k = 0; k < r.samples; ++k) ASSERT_EQ(S.z_m[k], zm[k]) << "sample " << k;
      std::size_t kmax = 0;
      double sum_sq = 0;
      for (std::size_t k = 0; k < r.samples; ++k) {
        if (std::fabs(S.e[k]) > std::fabs(S.e[kmax])) kmax = k;
        sum_sq += S.e[k] * S.e[k];
      }
      EXPECT_EQ(r.max_abs_deviation_m, std::fabs(S.e[kmax]));
      EXPECT_EQ(r.max_abs_deviation_position_m, S.x[kmax]);
      // the sum of squares is taken in four interleaved partial sums per group (simulate.cpp): the
      // same to rounding as this one-by-one sum
      EXPECT_NEAR(r.rms_deviation_m, std::sqrt(sum_sq / static_cast<double>(r.samples)), 1e-14 * r.rms_deviation_m);
      SimulationOptions summary = opt;
      summary.keep_series = false;
      const SimulationResult q = simulate(p, s, m, summary);
      EXPECT_EQ(q.max_abs_deviation_m, r.max_abs_deviation_m);
      EXPECT_EQ(q.max_abs_deviation_position_m, r.max_abs_deviation_position_m);
      EXPECT_EQ(q.rms_deviation_m, r.rms_deviation_m);
    }
  }
  EXPECT_TRUE(parity[0] && parity[1]) << "the durations should give an odd and an even sample count";
}

// Motions: uniform, accel (paper Eq. 8), trapezoid/triangle and velocity tables against their
// closed-form kinematics; time_at as the inverse of position; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "support.hpp"

using namespace scanbound;
namespace fs = std::filesystem;

namespace {
struct Kin {
  double x, v, a;
};

void expect_kinematics(const Motion& m, double t, Kin ref, double L) {
  EXPECT_NEAR(m.position(t), ref.x, 1e-12 * L) << "t = " << t;
  EXPECT_NEAR(m.velocity(t), ref.v, 1e-12 * std::max(1.0, std::fabs(ref.v))) << "t = " << t;
  EXPECT_NEAR(m.acceleration(t), ref.a, 1e-12 * std::max(1.0, std::fabs(ref.a))) << "t = " << t;
}

using scanbound::test::expect_input_error;

// position(time_at(x)) = x, and time_at(position(t)) = t while moving.
void expect_inverse(const Motion& m, double L, double T) {
  for (int i = 0; i <= 200; ++i) {
    const double x = L * i / 200.0;
    const double t = m.time_at(x);
    ASSERT_TRUE(std::isfinite(t)) << x;
    EXPECT_NEAR(m.position(t), x, 1e-12 * L) << x;
  }
  for (int i = 1; i < 200; ++i) {
    const double t = T * i / 200.0;
    if (m.velocity(t) <= 0) continue;
    EXPECT_NEAR(m.time_at(m.position(t)), t, 1e-9 * T) << t;
  }
}
}  // namespace

TEST(Motion, Uniform) {
  const Motion m = uniform_motion(0.03);
  for (double t : {0.0, 0.1, 1.7}) expect_kinematics(m, t, {0.03 * t, 0.03, 0.0}, 1.0);
  EXPECT_NEAR(m.time_at(0.01), 0.01 / 0.03, 1e-15);
  EXPECT_DOUBLE_EQ(m.max_velocity(), 0.03);
  EXPECT_FALSE(m.is_table());
  expect_inverse(m, 0.05, 0.05 / 0.03);
}

TEST(Motion, AccelThenUniformIsPaperEq8) {
  const double a = 0.2, v = 0.06;
  const Motion m = accel_motion(a, v);
  const double t1 = v / a, d = v * v / (2 * a);
  for (double t = 0; t < 1.0; t += 0.0123) {
    const Kin ref = t < t1 ? Kin{0.5 * a * t * t, a * t, a} : Kin{d + v * (t - t1), v, 0.0};
    expect_kinematics(m, t, ref, 0.1);
  }
  // time_at: sqrt(2x/a) while accelerating, then t1 + (x - d)/v
  for (double x : {1e-6, 1e-3, d, d + 1e-3, 0.05}) {
    const double tref = x <= d ? std::sqrt(2 * x / a) : t1 + (x - d) / v;
    EXPECT_NEAR(m.time_at(x), tref, 1e-12) << x;
  }
  EXPECT_DOUBLE_EQ(m.max_velocity(), v);
  expect_inverse(m, 0.05, 1.0);
}

TEST(Motion, Trapezoid) {
  const double v = 0.1, a = 2.0, L = 20e-3;
  const Motion m = trapezoid_motion(v, a, L);
  const double t1 = v / a, d = v * v / (2 * a), tc = (L - 2 * d) / v, T = 2 * t1 + tc;
  for (double t = 0; t < T + 0.05; t += T / 97) {
    Kin ref;
    if (t < t1)
      ref = {0.5 * a * t * t, a * t, a};
    else if (t < t1 + tc)
      ref = {d + v * (t - t1), v, 0};
    else if (t < T) {
      const double u = t - t1 - tc;
      ref = {L - d + v * u - 0.5 * a * u * u, v - a * u, -a};
    } else
      ref = {L, 0, 0};
    expect_kinematics(m, t, ref, L);
  }
  EXPECT_NEAR(m.time_at(L), T, 1e-12);
  EXPECT_NEAR(m.time_at(L - d / 2), T - std::sqrt(d / a), 1e-12);  // from rest at L backwards: x = a u^2/2
  EXPECT_FALSE(std::isfinite(m.time_at(L * 1.01)));  // it stops at L
  expect_inverse(m, L, T);
}

TEST(Motion, TrapezoidTooShortIsATriangle) {
  const double v = 0.1, a = 0.5, L = 10e-3;  // v^2/a = 20 mm > L
  const Motion m = trapezoid_motion(v, a, L);
  const double vp = std::sqrt(a * L), th = vp / a, T = 2 * th;
  EXPECT_NEAR(m.max_velocity(), vp, 1e-12);
  for (double t = 0; t < T; t += T / 41) {
    const Kin ref = t < th ? Kin{0.5 * a * t * t, a * t, a}
                           : Kin{L / 2 + vp * (t - th) - 0.5 * a * (t - th) * (t - th), vp - a * (t - th), -a};
    expect_kinematics(m, t, ref, L);
  }
  EXPECT_NEAR(m.time_at(L), 2 * std::sqrt(L / a), 1e-12);
  expect_inverse(m, L, T);
}

TEST(Motion, VelocityTableHasVSquaredLinearInX) {
  const std::vector<double> xs = {0.0, 2e-3, 5e-3, 6e-3, 10e-3};
  const std::vector<double> vs = {0.0, 0.04, 0.01, 0.03, 0.0};
  const Motion m = table_motion(xs, vs);
  EXPECT_TRUE(m.is_table());
  EXPECT_DOUBLE_EQ(m.max_velocity(), 0.04);
  // segment times 2 dx / (v_i + v_{i+1}) and, inside a segment, v(x)^2 = v_i^2 + (v_{i+1}^2 - v_i^2)(x - x_i)/dx
  double t = 0;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double dx = xs[i + 1] - xs[i];
    const double ai = (vs[i + 1] * vs[i + 1] - vs[i] * vs[i]) / (2 * dx);
    EXPECT_NEAR(m.time_at(xs[i]), t, 1e-12);
    for (double f : {0.1, 0.5, 0.77}) {
      const double x = xs[i] + f * dx;
      const double vx = std::sqrt(vs[i] * vs[i] + (vs[i + 1] * vs[i + 1] - vs[i] * vs[i]) * f);
      const double tx = t + 2 * (x - xs[i]) / (vs[i] + vx);
      EXPECT_NEAR(m.time_at(x), tx, 1e-12) << x;
      EXPECT_NEAR(m.velocity(tx), vx, 1e-12) << x;
      EXPECT_NEAR(m.acceleration(tx), ai, 1e-12) << x;
      EXPECT_NEAR(m.position(tx), x, 1e-15) << x;
    }
    t += 2 * dx / (vs[i] + vs[i + 1]);
  }
  EXPECT_NEAR(m.time_at(10e-3), t, 1e-12);
  EXPECT_NEAR(m.position(t + 1), 10e-3, 1e-15);
  expect_inverse(m, 10e-3, t);

  // a table starting at x_0 != 0 is shifted so that the motion starts at x = 0
  const Motion s = table_motion({5e-3, 7e-3}, {0.02, 0.02});
  EXPECT_NEAR(s.time_at(2e-3), 0.1, 1e-12);
  // a table ending with a positive velocity continues uniformly
  EXPECT_NEAR(s.time_at(4e-3), 0.2, 1e-12);
}

TEST(Motion, RandomTablesInvertExactly) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.1, 1.0);
  for (int rep = 0; rep < 20; ++rep) {
    std::vector<double> xs{0.0}, vs{U(rng) * 0.05};
    for (int i = 0; i < 30; ++i) {
      xs.push_back(xs.back() + U(rng) * 1e-3);
      vs.push_back(U(rng) * 0.05);
    }
    const Motion m = table_motion(xs, vs);
    expect_inverse(m, xs.back(), m.time_at(xs.back()));
  }
}

TEST(Motion, BadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_input_error([] { (void)uniform_motion(0); }, {"velocity", "0"});
  expect_input_error([] { (void)uniform_motion(-0.01); }, {"velocity", "-10 mm/s", "must be a velocity > 0"});
  expect_input_error([&] { (void)uniform_motion(nan); }, {"velocity", "nan"});
  expect_input_error([] { (void)accel_motion(0, 0.1); }, {"acceleration"});
  expect_input_error([] { (void)accel_motion(0.1, -1); }, {"velocity"});
  expect_input_error([] { (void)trapezoid_motion(0.1, 0.2, 0); }, {"length"});
  expect_input_error([] { (void)trapezoid_motion(0.1, -0.2, 1); }, {"acceleration"});
  expect_input_error([] { (void)table_motion({0, 1e-3}, {0.1}); }, {"velocity table"});
  expect_input_error([] { (void)table_motion({0}, {0.1}); }, {"at least 2"});
  expect_input_error([] { (void)table_motion({0, 1e-3, 1e-3}, {0.1, 0.1, 0.1}); }, {"strictly increasing"});
  expect_input_error([] { (void)table_motion({0, 1e-3}, {0.1, -0.1}); }, {"velocity table v", "-0.1"});
  expect_input_error([] { (void)table_motion({0, 1e-3, 2e-3}, {0.1, 0, 0}); }, {"zero velocities"});

  // specs
  EXPECT_NEAR(parse_motion_spec("uniform:velocity=30mm/s", 0).velocity(1), 0.03, 1e-15);
  EXPECT_NEAR(parse_motion_spec("accel:acceleration=200mm/s^2,velocity=60mm/s", 0).time_at(9e-3), 0.3, 1e-12);
  EXPECT_NEAR(parse_motion_spec("trapezoid:velocity=60mm/s,acceleration=200mm/s^2", 20e-3).time_at(20e-3),
              2 * 0.3 + (20e-3 - 18e-3) / 0.06, 1e-12);
  EXPECT_NEAR(parse_motion_spec("trapezoid:velocity=60mm/s,acceleration=200mm/s^2,length=20mm", 0).time_at(20e-3),
              2 * 0.3 + (20e-3 - 18e-3) / 0.06, 1e-12);
  expect_input_error([] { (void)parse_motion_spec("uniform:velocity=30", 0); }, {"velocity", "30", "unit"});
  expect_input_error([] { (void)parse_motion_spec("uniform:velocity=30mm", 0); }, {"velocity", "unit"});
  expect_input_error([] { (void)parse_motion_spec("uniform:velocity=0mm/s", 0); }, {"velocity", "0"});
  expect_input_error([] { (void)parse_motion_spec("uniform:velocity=inf mm/s", 0); }, {"velocity", "finite"});
  expect_input_error([] { (void)parse_motion_spec("uniform", 0); }, {"velocity", "required"});
  expect_input_error([] { (void)parse_motion_spec("uniform:speed=3mm/s", 0); }, {"speed"});
  expect_input_error([] { (void)parse_motion_spec("jerk:velocity=3mm/s", 0); }, {"jerk", "not a known motion kind"});
  expect_input_error([] { (void)parse_motion_spec("accel:velocity=60mm/s", 0); }, {"acceleration", "required"});
  expect_input_error([] { (void)parse_motion_spec("trapezoid:velocity=60mm/s,acceleration=200mm/s^2", 0); }, {"length"});
}

TEST(Motion, TableFromCsv) {
  const auto dir = test::temp_dir("motion-csv");
  const auto p = (dir / "plan.csv").string();
  test::write_text(p, "x_mm,v_mm_s\n0,10\n2,30\n4,30\n");
  const Motion m = load_motion_table_csv(p);
  // 0 -> 2 mm: v^2 linear from 10 to 30 mm/s, time 2 dx/(v0 + v1) = 4 mm / 40 mm/s = 0.1 s
  EXPECT_NEAR(m.time_at(2e-3), 0.1, 1e-12);
  EXPECT_NEAR(m.time_at(4e-3), 0.1 + 2e-3 / 0.03, 1e-12);
  EXPECT_NEAR(parse_motion_spec("plan:" + p, 0).time_at(4e-3), 0.1 + 2e-3 / 0.03, 1e-12);
  const auto q = (dir / "bad.csv").string();
  test::write_text(q, "x_mm,speed_mm_s\n0,10\n2,30\n");
  expect_input_error([&] { (void)load_motion_table_csv(q); }, {q, "x and v"});
  const auto r = (dir / "badunit.csv").string();
  test::write_text(r, "x_mm,v_mm\n0,10\n2,30\n");
  expect_input_error([&] { (void)load_motion_table_csv(r); }, {r, "unit"});
  fs::remove_all(dir);
}

// A velocity table remembers the segment of its last query (a simulation asks for increasing t);
// queries in any order give the position and velocity computed here from the knots by bisection.
TEST(Motion, TableQueriesInAnyOrderMatchBisection) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> dxd(1e-6, 20e-6), vd(0.001, 0.2), u(0, 1);
  std::vector<double> xs{0}, vs{0.05};
  for (int i = 1; i < 3000; ++i) {
    xs.push_back(xs.back() + dxd(rng));
    vs.push_back(vd(rng));
  }
  const Motion m = table_motion(xs, vs);
  // Knot times and accelerations: v^2 linear in x, t_{i+1} = t_i + 2 dx / (v_i + v_{i+1}).
  std::vector<double> t{0}, a;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    a.push_back((vs[i + 1] * vs[i + 1] - vs[i] * vs[i]) / (2 * (xs[i + 1] - xs[i])));
    t.push_back(t.back() + 2 * (xs[i + 1] - xs[i]) / (vs[i] + vs[i + 1]));
  }
  auto ref = [&](double q, double& x, double& v) {
    const std::size_t i = std::min(t.size() - 2, static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), q) - t.begin()) - 1);
    const double d = q - t[i];
    x = xs[i] + vs[i] * d + a[i] * d * d / 2;
    v = vs[i] + a[i] * d;
  };
  const double T = t.back();
  std::vector<double> qs;
  for (int k = 0; k < 20000; ++k) qs.push_back(T * u(rng) * 0.999999);
  for (int k = 1; k < 20000; ++k) qs.push_back(T * k / 20000.0);
  for (int k = 1; k < 2000; ++k) qs.push_back(T * (1 - k / 2000.0));
  for (double q : qs) {
    double x, v;
    ref(q, x, v);
    ASSERT_NEAR(m.position(q), x, 1e-15 + 1e-12 * x) << "t = " << q;
    ASSERT_NEAR(m.velocity(q), v, 1e-12) << "t = " << q;
  }
}

// A table's stretches at one velocity (a = 0): the time at a position x in interval i is
// t_i + (x - x_i)/v_i, the closed form, to the bit (session 11: the zero-acceleration case skips the
// square root of the general tau = 2 d / (v + sqrt(v^2 + 2 a d)), whose value it is exactly), and the
// general form's value to the bit as well; accelerating intervals beside them keep the general form.
TEST(Motion, ConstantVelocityIntervalsInvertByTheClosedFormToTheBit) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> dxd(1e-6, 40e-6), vd(0.001, 0.3), u(0, 1);
  std::vector<double> xs{0}, vs{0.05};
  for (int i = 1; i < 2000; ++i) {
    xs.push_back(xs.back() + dxd(rng));
    vs.push_back(i % 3 == 0 ? vd(rng) : vs.back());  // two of three intervals at constant velocity
  }
  const Motion m = table_motion(xs, vs);
  const auto kt = m.knot_times();
  std::vector<double> q, t(1);
  std::vector<std::size_t> in;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i)
    if (vs[i] == vs[i + 1])
      for (int k = 0; k < 5; ++k) {
        q.push_back(xs[i] + (xs[i + 1] - xs[i]) * u(rng));
        in.push_back(i);
      }
  t.resize(q.size());
  m.times_at(q, t);
  ASSERT_GT(q.size(), 5000u);
  for (std::size_t k = 0; k < q.size(); ++k) {
    const std::size_t i = in[k];
    const double d = q[k] - xs[i], v = vs[i];
    const double general = 2 * d / (v + std::sqrt(v * v + 2 * 0.0 * d));
    if (q[k] == xs[i]) continue;  // at the knot itself (the interval before may own it)
    ASSERT_EQ(t[k], kt[i] + std::min(d / v, kt[i + 1] - kt[i])) << "x = " << q[k];
    ASSERT_EQ(d / v, general) << "x = " << q[k];
  }
  expect_inverse(m, xs.back(), m.time_at(xs.back()));
}

// The S-curve: ends at rest at L, at most v, |a| <= a_max and |da/dt| <= J everywhere (checked on a
// fine grid), position the integral of velocity, and the scan time of the closed forms
//   a_max reached:  T = L/V + V/A + A/J;   not reached (V J < A^2):  T = L/V + 2 sqrt(V/J);
// with no room for cruise, the velocity that fits (peak below v).
TEST(Motion, SCurveKinematicsAndClosedFormTime) {
  struct C {
    double v, a, J, L, T;  // T < 0: no closed form (no cruise)
  };
  const std::vector<C> cases = {
      {0.1, 2.0, 100, 20e-3, 20e-3 / 0.1 + 0.1 / 2.0 + 2.0 / 100},
      {0.1, 2.0, 20, 20e-3, 20e-3 / 0.1 + 2 * std::sqrt(0.1 / 20)},
      {0.2, 0.2, 5, 300e-3, 300e-3 / 0.2 + 0.2 / 0.2 + 0.2 / 5},
      {0.2, 0.2, 5, 10e-3, -1},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(::testing::Message() << c.v << " m/s, " << c.a << " m/s^2, " << c.J << " m/s^3, " << c.L << " m");
    const Motion m = scurve_motion(c.v, c.a, c.J, c.L);
    const double T = m.time_at(c.L);
    if (c.T > 0) {
      EXPECT_NEAR(T, c.T, 1e-12 * c.T);
    }
    EXPECT_NEAR(m.position(T), c.L, 1e-12 * c.L);
    EXPECT_NEAR(m.velocity(T), 0, 1e-9 * c.v);
    EXPECT_LE(m.max_velocity(), c.v * (1 + 1e-12));
    const int n = 200000;
    const double h = T / n;
    double integral = 0, vmax = 0;
    for (int k = 0; k < n; ++k) {
      const double t0 = k * h, t1 = t0 + h;
      const double v0 = m.velocity(t0), v1 = m.velocity(t1), vm = m.velocity(t0 + h / 2);
      integral += h * (v0 + 4 * vm + v1) / 6;  // Simpson: exact for the quadratic v of a piece
      vmax = std::max(vmax, v1);
      ASSERT_LE(std::fabs(m.acceleration(t0)), c.a * (1 + 1e-12));
      ASSERT_LE(std::fabs(m.acceleration(t1) - m.acceleration(t0)), c.J * h * (1 + 1e-9) + 1e-15);
      ASSERT_LE(std::fabs(v1 - v0), c.a * h * (1 + 1e-9));
      if (k % 1000 == 0) {
        ASSERT_NEAR(m.time_at(m.position(t0 + h / 2)), t0 + h / 2, 1e-9 * T);
      }
    }
    EXPECT_NEAR(integral, c.L, 1e-6 * c.L);  // pieces do not align with the grid: O(h^2) there
    if (c.T < 0) {
      EXPECT_LT(vmax, c.v);
    }
  }
  EXPECT_THROW(scurve_motion(0.1, 2.0, 0, 20e-3), InputError);
  EXPECT_THROW(parse_motion_spec("scurve:velocity=100mm/s,acceleration=2m/s^2", 20e-3), InputError);  // no jerk
  EXPECT_THROW(parse_motion_spec("scurve:velocity=100mm/s,acceleration=2m/s^2,jerk=100", 20e-3), InputError);
  const Motion p = parse_motion_spec("scurve:velocity=100mm/s,acceleration=2m/s^2,jerk=100m/s^3", 20e-3);
  EXPECT_NEAR(p.time_at(20e-3), cases[0].T, 1e-12);
}

// ---- logged motions (issue 9, item 7) -----------------------------------------------------------

namespace {
// Sample times from t0 with steps drawn uniformly in [0.5, 1.5] h (non-uniform, no gap).
std::vector<double> jittered_times(double t0, double h, std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  std::vector<double> t = {t0};
  while (t.size() < n) t.push_back(t.back() + h * u(rng));
  return t;
}
}  // namespace

TEST(MotionLog, UniformLogReplaysTheUniformMotion) {
  // A log starting at t = 2 s, x = 5 mm (shifted to 0, 0), x = x0 + v (t - t0): exactly uniform.
  const double v = 0.037, t0 = 2, x0 = 5e-3;
  const auto t = jittered_times(t0, 1e-3, 400, 1);
  std::vector<double> x;
  for (double ti : t) x.push_back(x0 + v * (ti - t0));
  const Motion m = log_motion(t, x);
  const double T = t.back() - t0, L = v * T;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, T);
  for (int k = 0; k < 2000; ++k) {
    const double tq = u(rng);
    EXPECT_NEAR(m.position(tq), v * tq, 1e-12 * L) << tq;
    EXPECT_NEAR(m.velocity(tq), v, 1e-12) << tq;
    // a = (2 c2 + 6 c3 s)/h: t_i - t_0 (t_0 = 2 s) carries ~4e-16 s of rounding, 4e-13 of a 1 ms
    // step, so the secants d_i ~ 1.5e-14 m/s and a ~ 6 d_i/h ~ 1e-10 m/s^2 (v/h = 37 m/s^2).
    EXPECT_NEAR(m.acceleration(tq), 0, 1e-9) << tq;
  }
  EXPECT_NEAR(m.max_velocity(), v, 1e-12);
  EXPECT_NEAR(m.time_at(0.5 * L), 0.5 * L / v, 1e-12);
  EXPECT_EQ(m.position(T + 1), m.position(T));  // rests after the last sample
  EXPECT_EQ(m.velocity(T + 1), 0);
}

TEST(MotionLog, ConstantAccelerationLogReplaysTheClosedForm) {
  // x = v0 tau + a tau^2 / 2 sampled at non-uniform times: the three-point quadratic slopes are exact,
  // so x, v = v0 + a tau and a are reproduced between the samples, not only at them.
  const double v0 = 0.01, a = 0.5;
  const auto t = jittered_times(0, 2e-3, 300, 3);
  std::vector<double> x;
  for (double ti : t) x.push_back(v0 * ti + 0.5 * a * ti * ti);
  const Motion m = log_motion(t, x);
  const double T = t.back(), L = x.back();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0, T);
  for (int k = 0; k < 2000; ++k) {
    const double tq = u(rng);
    EXPECT_NEAR(m.position(tq), v0 * tq + 0.5 * a * tq * tq, 1e-13 * L) << tq;
    EXPECT_NEAR(m.velocity(tq), v0 + a * tq, 1e-11 * (v0 + a * T)) << tq;
    EXPECT_NEAR(m.acceleration(tq), a, 1e-7 * a) << tq;
    EXPECT_NEAR(m.time_at(v0 * tq + 0.5 * a * tq * tq), tq, 1e-12 * T) << tq;
  }
  EXPECT_NEAR(m.max_velocity(), v0 + a * T, 1e-11);
  // From rest (x = a t^2/2, the paper's Eq. 8): the first slope is 0 as it should be.
  std::vector<double> xr;
  for (double ti : t) xr.push_back(0.5 * a * ti * ti);
  const Motion r = log_motion(t, xr);
  EXPECT_NEAR(r.velocity(0), 0, 1e-15);
  EXPECT_NEAR(r.velocity(0.3 * T), a * 0.3 * T, 1e-12);
}

TEST(MotionLog, ReplayedAccelerationLogSimulatesLikeTheAnalyticMotion) {
  // The logged acceleration phase of accel_motion (a = 200 mm/s^2 to 200 mm/s: 1 s, 100 mm) over
  // paper-sine: the simulated indications agree sample by sample.
  const double a = 0.2;
  const auto t = jittered_times(0, 1e-3, 600, 5);
  std::vector<double> x;
  for (double ti : t) x.push_back(0.5 * a * ti * ti);
  const Probe p = resolve_probe("paper-table1");
  const Surface s = parse_surface_spec("paper-sine");
  SimulationOptions opt;
  opt.length_m = 0.5 * x.back();
  opt.time_step_s = 1e-4;
  const SimulationResult logged = simulate(p, s, log_motion(t, x), opt);
  const SimulationResult analytic = simulate(p, s, accel_motion(a, 0.2), opt);
  ASSERT_EQ(logged.samples, analytic.samples);
  double worst = 0;
  for (std::size_t k = 0; k < logged.samples; ++k)
    worst = std::max(worst, std::fabs(logged.series.z_m[k] - analytic.series.z_m[k]));
  EXPECT_LT(worst, 1e-12 * 40e-6);
  EXPECT_NEAR(logged.max_abs_deviation_m, analytic.max_abs_deviation_m, 1e-12 * 40e-6);
}

TEST(MotionLog, StopAndGoStaysMonotoneThroughTheSamples) {
  // Flat stretches next to moves: the Fritsch-Carlson limiter keeps x(t) non-decreasing, v >= 0.
  const std::vector<double> t = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  const std::vector<double> xu = {0, 0, 0, 1, 2, 2, 2, 5, 5, 6};
  std::vector<double> x;
  for (double v : xu) x.push_back(v * 1e-6);
  const Motion m = log_motion(t, x);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(m.position(t[i]), x[i], 1e-20) << i;
  double prev = 0;
  for (int k = 0; k <= 9000; ++k) {
    const double tq = k * 1e-3;
    const double xq = m.position(tq);
    EXPECT_GE(xq, prev - 1e-21) << tq;
    EXPECT_GE(m.velocity(tq), -1e-18) << tq;
    prev = xq;
  }
  EXPECT_EQ(m.position(1.5), 0);  // a stop stays a stop
}

TEST(MotionLog, BackwardsRepeatsGapsAndTooShortAreErrorsNamingTheRow) {
  const std::vector<double> t = {0, 1e-3, 2e-3, 3e-3, 4e-3}, x = {0, 1e-5, 2e-5, 3e-5, 4e-5};
  auto with = [](std::vector<double> v, std::size_t i, double val) {
    v[i] = val;
    return v;
  };
  expect_input_error([&] { (void)log_motion(with(t, 3, 2e-3), x, "log.csv"); },
                     {"log.csv", "t = 2 ms after t = 2 ms", "data row 4", "goes backwards or repeats"});
  expect_input_error([&] { (void)log_motion(with(t, 3, 1.5e-3), x, "log.csv"); }, {"t = 1.5 ms after t = 2 ms", "data row 4"});
  expect_input_error([&] { (void)log_motion(t, with(x, 3, 1.5e-5), "log.csv"); },
                     {"x = 15 µm after x = 20 µm", "data row 4", "t = 3 ms", "goes backwards"});
  // Gap: a step over 10 times the median (1 ms) is an error; 9 times is not.
  expect_input_error([&] { (void)log_motion(with(t, 4, 3e-3 + 10.5e-3), x, "log.csv"); },
                     {"data row 5", "gap", "10.5 times the median step 1 ms", "limit 10 times"});
  EXPECT_NO_THROW(log_motion(with(t, 4, 3e-3 + 9e-3), x, "log.csv"));
  expect_input_error([&] { (void)log_motion({0}, {0}, "log.csv"); }, {"log.csv", "at least 2 rows"});
  expect_input_error([&] { (void)log_motion(t, {1e-3, 1e-3, 1e-3, 1e-3, 1e-3}, "log.csv"); }, {"log.csv", "does not move"});
}

TEST(MotionLog, FromCsvWithUnitsInTheHeader) {
  const auto dir = scanbound::test::temp_dir("motion-log");
  const auto f = dir / "log.csv";
  // t in ms, x in um: a uniform 20 mm/s (20 um per ms).
  scanbound::test::write_text(f, "# machine log\nt_ms,x_um,feed_mm_min\n0,100,0\n1,120,0\n2,140,0\n3,160,0\n");
  const Motion m = parse_motion_spec("log:" + f.string(), 0);
  EXPECT_NEAR(m.position(1.5e-3), 30e-6, 1e-18);
  EXPECT_NEAR(m.velocity(2.2e-3), 0.02, 1e-15);
  EXPECT_NE(m.description().find("shifted from t = 0 s, x = 100 µm"), std::string::npos) << m.description();
  scanbound::test::write_text(f, "t_s,v_mm_s\n0,1\n1,2\n");
  expect_input_error([&] { (void)load_motion_log_csv(f.string()); }, {f.string(), "t_s,v_mm_s", "must have columns t and x"});
  fs::remove_all(dir);
}

TEST(MotionLog, APlanIsReplayedOnlyOverTheLengthItWasMadeFor) {
  const auto dir = scanbound::test::temp_dir("motion-plan-length");
  const auto f = dir / "plan.csv";
  scanbound::test::write_text(f, "# surface = paper-sine\n# length_m = 0.01\nx_m,v_m_s\n0,0\n0.005,0.02\n0.01,0\n");
  EXPECT_NO_THROW(parse_motion_spec("plan:" + f.string(), 0.01));
  expect_input_error([&] { (void)parse_motion_spec("plan:" + f.string(), 0.012); },
                     {"plan:" + f.string(), "made for a length of 10 mm", "12 mm long", "surface paper-sine"});
  // A velocity table without the comment (written by hand) is not checked.
  scanbound::test::write_text(f, "x_m,v_m_s\n0,0\n0.005,0.02\n0.01,0\n");
  EXPECT_NO_THROW(parse_motion_spec("plan:" + f.string(), 0.012));
  fs::remove_all(dir);
}

#include "scanbound/motion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "detail/models.hpp"
#include "detail/search.hpp"
#include "detail/spec.hpp"
#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();


// Distance d covered from velocity v0 at constant acceleration a: time tau solving
// v0 tau + a tau^2 / 2 = d, in the cancellation-free form tau = 2 d / (v0 + sqrt(v0^2 + 2 a d)).
double time_for_distance(double v0, double a, double d) {
  // At a = 0 the general form is d / v0 to the bit (sqrt(fl(v0^2)) = v0 exactly, and 2d / (2 v0) =
  // d / v0: scaling by 2 is exact), without the square root: a cruise's samples (times_at) take this.
  if (a == 0) return v0 > 0 ? d / v0 : (d == 0 ? 0 : inf);
  const double disc = v0 * v0 + 2 * a * d;
  if (disc < 0) return inf;
  const double den = v0 + std::sqrt(disc);
  return den > 0 ? 2 * d / den : (d == 0 ? 0 : inf);
}

struct UniformModel final : detail::MotionModel {
  double v;
  explicit UniformModel(double vv) : v(vv) {}
  double position(double t) const override { return v * t; }
  void positions(std::span<const double> t, std::span<double> x) const override {
    for (std::size_t i = 0; i < t.size(); ++i) x[i] = v * t[i];
  }
  double velocity(double) const override { return v; }
  double acceleration(double) const override { return 0; }
  void velocities(std::span<const double>, std::span<double> out) const override { std::fill(out.begin(), out.end(), v); }
  void accelerations(std::span<const double>, std::span<double> out) const override {
    std::fill(out.begin(), out.end(), 0.0);
  }
  double time_at(double x) const override { return x / v; }
  double max_velocity() const override { return v; }
  std::vector<ConstantVelocityRun> constant_velocity_runs() const override {
    return {{0.0, std::numeric_limits<double>::infinity(), v}};
  }
  std::string description() const override {
    return "uniform " + format_quantity(v, Quantity::velocity);
  }
};

// Piecewise-constant acceleration, given by knots (t_i, x_i, v_i) and segment accelerations a_i.
// Covers accel (2 pieces), trapezoid (3 pieces) and velocity tables; after the last knot the motion
// continues at the last velocity.
struct PiecewiseModel final : detail::MotionModel {
  std::vector<double> t, x, v, a;  // knots; a[i] applies on [t_i, t_{i+1})
  std::string desc;
  bool table = false;
  // Last segment found: a simulation asks for increasing times, so the answer is almost always this
  // segment or the next. Only a guess, checked before use (relaxed atomic: safe to share).
  mutable std::atomic<size_t> hint{0};
  // From a hint h, updated to the segment found.
  size_t segment_from(double tq, size_t& h) const {
    if (tq <= t.front()) return 0;
    if (t.size() < 2 || tq >= t.back()) return t.size() - 1;
    h = detail::interval_near(t, tq, h);
    return h;
  }
  size_t segment_by_time(double tq) const {
    size_t h = hint.load(std::memory_order_relaxed);
    const size_t i = segment_from(tq, h);
    hint.store(h, std::memory_order_relaxed);
    return i;
  }
  double position_in(double tq, size_t i) const {
    double tau = tq - t[i];
    double ai = i + 1 < t.size() ? a[i] : 0;
    return x[i] + v[i] * tau + 0.5 * ai * tau * tau;
  }
  double position(double tq) const override {
    if (tq <= 0) return 0;
    return position_in(tq, segment_by_time(tq));
  }
  // A block's segment i (the values of segment_from: the unique i with t_i <= tq < t_{i+1} inside the
  // knots, 0 before, the last after), walked forward from the previous sample's for increasing times
  // (a decrease, or a bad hint, restarts by interval_from). Raw pointers: the loops keep the knots in
  // registers.
  size_t walk_segment(const double* T, size_t n, double tq, size_t& h) const {
    if (tq <= T[0]) return 0;
    if (n < 2 || tq >= T[n - 1]) return n - 1;
    if (h > n - 2 || !(T[h] <= tq)) h = detail::interval_from(t, tq, h);
    while (T[h + 1] <= tq) ++h;  // ends below n - 1: tq < t_{n-1}
    return h;
  }
  void positions(std::span<const double> ts, std::span<double> xs) const override {
    size_t h = hint.load(std::memory_order_relaxed);
    const double *T = t.data(), *X = x.data(), *V = v.data(), *A = a.data();
    const size_t n = t.size();
    for (size_t k = 0; k < ts.size(); ++k) {
      const double tq = ts[k];
      if (tq <= 0) {
        xs[k] = 0.0;
        continue;
      }
      const size_t i = walk_segment(T, n, tq, h);
      // position_in(tq, i), the same operations
      const double tau = tq - T[i];
      const double ai = i + 1 < n ? A[i] : 0;
      xs[k] = X[i] + V[i] * tau + 0.5 * ai * tau * tau;
    }
    hint.store(h, std::memory_order_relaxed);
  }
  double velocity_in(double tq, size_t i) const {
    double ai = i + 1 < t.size() ? a[i] : 0;
    return v[i] + ai * (tq - t[i]);
  }
  double velocity(double tq) const override {
    if (tq <= 0) return v.front();
    return velocity_in(tq, segment_by_time(tq));
  }
  // A block: one walk of the segments from the previous sample's (the values of velocity()).
  void velocities(std::span<const double> ts, std::span<double> out) const override {
    size_t h = hint.load(std::memory_order_relaxed);
    const double *T = t.data(), *V = v.data(), *A = a.data();
    const size_t n = t.size();
    for (size_t k = 0; k < ts.size(); ++k) {
      const double tq = ts[k];
      if (tq <= 0) {
        out[k] = V[0];
        continue;
      }
      const size_t i = walk_segment(T, n, tq, h);
      const double ai = i + 1 < n ? A[i] : 0;  // velocity_in(tq, i)
      out[k] = V[i] + ai * (tq - T[i]);
    }
    hint.store(h, std::memory_order_relaxed);
  }
  double acceleration(double tq) const override {
    if (tq < 0) return 0;
    size_t i = segment_by_time(tq);
    return i + 1 < t.size() ? a[i] : 0;
  }
  double time_at(double xq) const override {
    if (xq <= 0) return 0;
    if (xq > x.back()) return time_after_end(xq);
    size_t i = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin());
    return time_in(xq, i == 0 ? 0 : i - 1);
  }
  double time_after_end(double xq) const {
    if (v.back() <= 0) return xq - x.back() < 1e-12 * std::max(1.0, x.back()) ? t.back() : inf;
    return t.back() + (xq - x.back()) / v.back();
  }
  // Knot interval i = the last knot with x_i <= xq (as upper_bound - 1 finds it).
  double time_in(double xq, size_t i) const {
    if (i + 1 >= x.size()) return t.back();
    return t[i] + std::min(time_for_distance(v[i], a[i], xq - x[i]), t[i + 1] - t[i]);
  }
  // The same values, the knot interval found by walking forward from the previous position's (and
  // the previous block's: the hint, checked before use); a position below the interval's start
  // restarts by bisection.
  void times_at(std::span<const double> xs, std::span<double> ts) const override {
    size_t i = std::min(x_hint.load(std::memory_order_relaxed), x.size() - 1);
    for (size_t k = 0; k < xs.size(); ++k) {
      const double xq = xs[k];
      if (xq <= 0) {
        ts[k] = 0;
      } else if (xq > x.back()) {
        ts[k] = time_after_end(xq);
      } else {
        if (x[i] > xq) {
          const size_t u = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin());
          i = u == 0 ? 0 : u - 1;
        }
        while (i + 1 < x.size() && x[i + 1] <= xq) ++i;  // upper_bound - 1: the last x_i <= xq
        ts[k] = time_in(xq, i);
      }
    }
    x_hint.store(i, std::memory_order_relaxed);
  }
  mutable std::atomic<size_t> x_hint{0};  // times_at's last knot interval (a guess, checked)
  double max_velocity() const override { return *std::max_element(v.begin(), v.end()); }
  std::span<const double> knot_times() const override { return t; }
  std::string description() const override { return desc; }
  bool is_table() const override { return table; }
  // The segments with a_i = 0 (and after the last knot, where the motion goes on at the last
  // velocity), joined where they meet at the same velocity: velocity() is v_i there, to the bit.
  std::vector<ConstantVelocityRun> constant_velocity_runs() const override {
    std::vector<ConstantVelocityRun> runs;
    const size_t n = t.size();
    for (size_t i = 0; i < n; ++i) {
      const bool last = i + 1 >= n;
      if (!last && a[i] != 0) continue;
      const double te = last ? std::numeric_limits<double>::infinity() : t[i + 1];
      if (!runs.empty() && runs.back().t_end_s == t[i] && runs.back().velocity_m_s == v[i]) runs.back().t_end_s = te;
      else runs.push_back({t[i], te, v[i]});
    }
    return runs;
  }
};

// x(t) at each time of a block for a model piecewise in time on knots t: 0 before the start, the last
// position after the end, else position_in(t, i) in segment i. The segment search starts from the
// previous sample's segment (model.segment(t, hint)), so a block costs one walk, not one search per sample.
template <class Model>
void block_positions(const Model& model, std::span<const double> ts, std::span<double> xs) {
  size_t h = model.hint.load(std::memory_order_relaxed);
  for (size_t k = 0; k < ts.size(); ++k) {
    const double tq = ts[k];
    if (tq <= 0) {
      xs[k] = 0;
    } else if (tq >= model.t.back()) {
      xs[k] = model.x.back();
    } else {
      h = model.segment(tq, h);
      xs[k] = model.position_in(tq, h);
    }
  }
  model.hint.store(h, std::memory_order_relaxed);
}

// Piecewise-constant jerk: knots (t_i, x_i, v_i, a_i) and segment jerks j_i, exact cubics
//   x = x_i + v_i tau + a_i tau^2/2 + j_i tau^3/6,  v = v_i + a_i tau + j_i tau^2/2,  a = a_i + j_i tau.
// After the last knot the motion rests at its last position (the S-curve ends at rest).
struct JerkModel final : detail::MotionModel {
  std::vector<double> t, x, v, a, j;  // j[i] applies on [t_i, t_{i+1})
  std::string desc;
  mutable std::atomic<size_t> hint{0};
  size_t segment(double tq, size_t h) const { return detail::interval_from(t, tq, h); }
  size_t segment(double tq) const {
    const size_t i = segment(tq, hint.load(std::memory_order_relaxed));
    hint.store(i, std::memory_order_relaxed);
    return i;
  }
  // x(tq) in segment i (t_i <= tq < t_{i+1}).
  double position_in(double tq, size_t i) const {
    const double d = tq - t[i];
    return x[i] + d * (v[i] + d * (a[i] / 2 + d * j[i] / 6));
  }
  double position(double tq) const override {
    if (tq <= 0) return 0;
    if (tq >= t.back()) return x.back();
    return position_in(tq, segment(tq));
  }
  void positions(std::span<const double> ts, std::span<double> xs) const override { block_positions(*this, ts, xs); }
  double velocity(double tq) const override {
    if (tq <= 0 || tq >= t.back()) return 0;
    const size_t i = segment(tq);
    const double d = tq - t[i];
    return std::max(0.0, v[i] + d * (a[i] + d * j[i] / 2));
  }
  double acceleration(double tq) const override {
    if (tq < 0 || tq >= t.back()) return 0;
    const size_t i = segment(tq);
    return a[i] + j[i] * (tq - t[i]);
  }
  // x(t) is nondecreasing (v >= 0): the segment by x, then bisection of the cubic in it.
  double time_at(double xq) const override {
    if (xq <= 0) return 0;
    // The end is ill-conditioned (x(t_end) - x(t) ~ J tau^3 / 6): the end position answers t_end.
    if (xq >= x.back()) return xq - x.back() < 1e-12 * std::max(1.0, x.back()) ? t.back() : inf;
    size_t i = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin());
    i = i == 0 ? 0 : std::min(i - 1, x.size() - 2);
    double lo = 0, hi = t[i + 1] - t[i];
    for (int k = 0; k < 200 && hi - lo > 1e-15 * (t[i] + hi); ++k) {
      const double m = 0.5 * (lo + hi);
      (x[i] + m * (v[i] + m * (a[i] / 2 + m * j[i] / 6)) < xq ? lo : hi) = m;
    }
    return t[i] + 0.5 * (lo + hi);
  }
  double max_velocity() const override { return *std::max_element(v.begin(), v.end()); }
  std::span<const double> knot_times() const override { return t; }
  std::string description() const override { return desc; }
};

// A logged motion: samples (t_i, x_i), shifted so that the first is t = 0, x = 0.
// x(t) is the monotone cubic Hermite interpolant of the samples, and v, a are its derivatives:
//   slopes m_i: the derivative at t_i of the quadratic through the samples i-1, i, i+1
//     m_i = (h_i d_{i-1} + h_{i-1} d_i) / (h_{i-1} + h_i),   h_i = t_{i+1} - t_i,  d_i = (x_{i+1} - x_i) / h_i,
//   at the ends the one-sided quadratic through the first (last) three samples
//     m_0 = ((2 h_0 + h_1) d_0 - h_0 d_1) / (h_0 + h_1)   (mirror image at the end; d_0 with two samples),
//   then the Fritsch-Carlson limiter, which keeps x(t) non-decreasing between samples: on an interval
//   with d_i = 0 both slopes are 0, a negative slope becomes 0, and where alpha = m_i/d_i,
//   beta = m_{i+1}/d_i have alpha^2 + beta^2 > 9 both are scaled by 3/sqrt(alpha^2 + beta^2);
//   on [t_i, t_{i+1}] with s = (t - t_i)/h_i:
//     x = x_i + h_i (m_i s + c2 s^2 + c3 s^3),  c2 = 3 d_i - 2 m_i - m_{i+1},  c3 = m_i + m_{i+1} - 2 d_i,
//     v = m_i + 2 c2 s + 3 c3 s^2,   a = (2 c2 + 6 c3 s) / h_i.
// The quadratic slopes are exact for x quadratic in t, so a log of a uniform or constant-acceleration
// motion replays that motion exactly (the limiter leaves such slopes alone: alpha^2 + beta^2 <= 4).
// v is continuous, a is piecewise linear. After the last sample the motion rests at its last position.
struct LogModel final : detail::MotionModel {
  std::vector<double> t, x, m, c2, c3;  // c2, c3 per interval [t_i, t_{i+1})
  std::string desc;
  mutable std::atomic<size_t> hint{0};
  size_t segment(double tq, size_t h) const { return std::min(detail::interval_from(t, tq, h), t.size() - 2); }
  double position_in(double tq, size_t i) const {
    const double h = t[i + 1] - t[i], u = (tq - t[i]) / h;
    return x[i] + h * u * (m[i] + u * (c2[i] + u * c3[i]));
  }
  double position(double tq) const override {
    if (tq <= 0) return 0;
    if (tq >= t.back()) return x.back();
    const size_t i = segment(tq, hint.load(std::memory_order_relaxed));
    hint.store(i, std::memory_order_relaxed);
    return position_in(tq, i);
  }
  void positions(std::span<const double> ts, std::span<double> xs) const override { block_positions(*this, ts, xs); }
  double velocity(double tq) const override {
    if (tq < 0 || tq > t.back()) return 0;
    const size_t i = segment(tq, hint.load(std::memory_order_relaxed));
    const double u = (tq - t[i]) / (t[i + 1] - t[i]);
    return m[i] + u * (2 * c2[i] + 3 * c3[i] * u);
  }
  double acceleration(double tq) const override {
    if (tq < 0 || tq >= t.back()) return 0;
    const size_t i = segment(tq, hint.load(std::memory_order_relaxed));
    const double h = t[i + 1] - t[i], u = (tq - t[i]) / h;
    return (2 * c2[i] + 6 * c3[i] * u) / h;
  }
  // x(t) is non-decreasing: the first interval that reaches xq, then bisection of the cubic in it.
  double time_at(double xq) const override {
    if (xq <= 0) return 0;
    if (xq >= x.back()) return xq - x.back() <= 1e-12 * std::max(1.0, x.back()) ? t.back() : inf;
    size_t i = static_cast<size_t>(std::lower_bound(x.begin(), x.end(), xq) - x.begin());
    i = std::min(i == 0 ? 0 : i - 1, x.size() - 2);
    double lo = t[i], hi = t[i + 1];
    for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      (position_in(mid, i) < xq ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  // v is quadratic in s on each interval: its maximum is at an end or at the vertex s = -c2/(3 c3).
  double max_velocity() const override {
    double best = *std::max_element(m.begin(), m.end());
    for (size_t i = 0; i + 1 < t.size(); ++i)
      if (c3[i] < 0) {
        const double u = -c2[i] / (3 * c3[i]);
        if (u > 0 && u < 1) best = std::max(best, m[i] + u * (2 * c2[i] + 3 * c3[i] * u));
      }
    return best;
  }
  std::string description() const override { return desc; }
};

// Builds knots from (x_i, v_i) with v^2 linear in x between knots.
// The knots taken over (no copies): x_i - x_0 in place, the times and accelerations appended (not
// zeroed first).
std::shared_ptr<PiecewiseModel> from_velocity_table(std::vector<double> xs, std::vector<double> vs) {
  auto m = std::make_shared<PiecewiseModel>();
  const size_t n = xs.size();
  const double x0 = xs[0];
  const std::vector<double>& v = vs;
  std::vector<double>& t = m->t;
  std::vector<double>& a = m->a;
  t.reserve(n);
  a.reserve(n);
  t.push_back(0.0);
  double given = xs[0];  // knot i as given, and relative to x_0
  xs[0] = given - x0;
  for (size_t i = 0; i + 1 < n; ++i) {
    const double next_given = xs[i + 1];
    xs[i + 1] = next_given - x0;
    const double dx = xs[i + 1] - xs[i];
    const double v0 = v[i], v1 = v[i + 1];
    if (v0 + v1 <= 0)
      throw InputError("velocity table", fmt::format("v = 0 at x = {:g} m and {:g} m", given, next_given),
                       "has two consecutive zero velocities: the motion would never get past them");
    a.push_back((v1 * v1 - v0 * v0) / (2 * dx));
    t.push_back(t[i] + 2 * dx / (v0 + v1));
    given = next_given;
  }
  a.push_back(0.0);
  m->x = std::move(xs);
  m->v = std::move(vs);
  return m;
}
}  // namespace

Motion::Motion(std::shared_ptr<const detail::MotionModel> m) : model_(std::move(m)) {}
double Motion::position(double t) const { return model_->position(t); }
void Motion::positions(std::span<const double> t, std::span<double> x) const {
  if (x.size() != t.size())
    throw InputError("positions", fmt::format("{} times, {} positions", t.size(), x.size()),
                     "must have one position per time");
  model_->positions(t, x);
}
double Motion::velocity(double t) const { return model_->velocity(t); }
double Motion::acceleration(double t) const { return model_->acceleration(t); }
void Motion::velocities(std::span<const double> t, std::span<double> v) const {
  if (v.size() != t.size())
    throw InputError("velocities", fmt::format("{} times, {} velocities", t.size(), v.size()),
                     "must have one velocity per time");
  model_->velocities(t, v);
}
void Motion::accelerations(std::span<const double> t, std::span<double> a) const {
  if (a.size() != t.size())
    throw InputError("accelerations", fmt::format("{} times, {} accelerations", t.size(), a.size()),
                     "must have one acceleration per time");
  model_->accelerations(t, a);
}
double Motion::time_at(double x) const { return model_->time_at(x); }
void Motion::times_at(std::span<const double> x, std::span<double> t) const {
  if (x.size() != t.size())
    throw InputError("times_at", fmt::format("{} positions, {} times", x.size(), t.size()),
                     "must have one time per position");
  model_->times_at(x, t);
}
double Motion::max_velocity() const { return model_->max_velocity(); }
std::span<const double> Motion::knot_times() const { return model_->knot_times(); }
std::string Motion::description() const { return model_->description(); }
bool Motion::is_table() const { return model_->is_table(); }
std::vector<ConstantVelocityRun> Motion::constant_velocity_runs() const { return model_->constant_velocity_runs(); }

Motion uniform_motion(double v) {
  require_positive(v, Quantity::velocity, "velocity");
  return Motion(std::make_shared<UniformModel>(v));
}

Motion accel_motion(double a, double v) {
  require_positive(a, Quantity::acceleration, "acceleration");
  require_positive(v, Quantity::velocity, "velocity");
  const double d = v * v / (2 * a);
  auto m = from_velocity_table({0.0, d}, {0.0, v});
  m->desc = fmt::format("from rest at {} to {}, then uniform", format_quantity(a, Quantity::acceleration),
                        format_quantity(v, Quantity::velocity));
  return Motion(m);
}

Motion trapezoid_motion(double v, double a, double L) {
  require_positive(v, Quantity::velocity, "velocity");
  require_positive(a, Quantity::acceleration, "acceleration");
  require_positive(L, Quantity::length, "length");
  const double d = v * v / (2 * a);
  std::shared_ptr<PiecewiseModel> m;
  if (2 * d >= L) {
    const double vp = std::sqrt(a * L);
    m = from_velocity_table({0.0, L / 2, L}, {0.0, vp, 0.0});
  } else {
    m = from_velocity_table({0.0, d, L - d, L}, {0.0, v, v, 0.0});
  }
  m->desc = fmt::format("trapezoid to {} at {} over {}", format_quantity(v, Quantity::velocity),
                        format_quantity(a, Quantity::acceleration), format_quantity(L, Quantity::length));
  return Motion(m);
}

Motion scurve_motion(double v, double a, double jerk, double L) {
  require_positive(v, Quantity::velocity, "velocity");
  require_positive(a, Quantity::acceleration, "acceleration");
  require_positive(jerk, Quantity::jerk, "jerk");
  require_positive(L, Quantity::length, "length");
  // Acceleration from rest to V: jerk +J for Tj, hold A' for Ta, jerk -J for Tj, with
  //   V J >= A^2: Tj = A/J, Ta = V/A - A/J, A' = A;   otherwise Tj = sqrt(V/J), Ta = 0, A' = J Tj.
  // By symmetry the mean velocity of the phase is V/2: d(V) = V (2 Tj + Ta) / 2, increasing in V.
  auto phases = [&](double V, double& Tj, double& Ta, double& Ap) {
    if (V * jerk >= a * a) {
      Tj = a / jerk;
      Ta = V / a - a / jerk;
      Ap = a;
    } else {
      Tj = std::sqrt(V / jerk);
      Ta = 0;
      Ap = jerk * Tj;
    }
    return V * (2 * Tj + Ta) / 2;
  };
  double Tj, Ta, Ap;
  double V = v;
  if (2 * phases(V, Tj, Ta, Ap) > L) {  // no cruise: the largest V whose two phases fit in L
    double lo = 0, hi = v;
    for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
      const double m = 0.5 * (lo + hi);
      (2 * phases(m, Tj, Ta, Ap) > L ? hi : lo) = m;
    }
    V = lo;
  }
  const double d = phases(V, Tj, Ta, Ap);
  const double Tc = std::max(0.0, (L - 2 * d) / V);
  auto m = std::make_shared<JerkModel>();
  m->t = {0};
  m->x = {0};
  m->v = {0};
  m->a = {0};
  // Segments (duration, jerk); the state is integrated exactly along them.
  const std::pair<double, double> segs[] = {{Tj, jerk}, {Ta, 0}, {Tj, -jerk}, {Tc, 0}, {Tj, -jerk}, {Ta, 0}, {Tj, jerk}};
  for (auto [T, J] : segs) {
    if (!(T > 0)) continue;
    m->j.push_back(J);
    const double x0 = m->x.back(), v0 = m->v.back(), a0 = m->a.back();
    m->t.push_back(m->t.back() + T);
    m->x.push_back(x0 + T * (v0 + T * (a0 / 2 + T * J / 6)));
    m->v.push_back(std::max(0.0, v0 + T * (a0 + T * J / 2)));
    m->a.push_back(a0 + J * T);
  }
  m->j.push_back(0);
  m->x.back() = L;  // the integration ends at L up to rounding
  m->v.back() = 0;
  m->a.back() = 0;
  m->desc = fmt::format("S-curve to {} at {}, jerk {} over {}", format_quantity(V, Quantity::velocity),
                        format_quantity(Ap, Quantity::acceleration), format_quantity(jerk, Quantity::jerk),
                        format_quantity(L, Quantity::length));
  return Motion(m);
}

Motion table_motion(std::vector<double> x, std::vector<double> v) {
  if (x.size() != v.size())
    throw InputError("velocity table", fmt::format("{} positions, {} velocities", x.size(), v.size()),
                     "must have one velocity per position");
  if (x.size() < 2) throw InputError("velocity table", fmt::format("{} rows", x.size()), "must have at least 2 rows");
  require_strictly_increasing(x, "velocity table x");
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || v[i] < 0)
      throw InputError("velocity table v", format_value(v[i]), fmt::format("at row {} must be finite and >= 0", i + 1));
  std::string desc = fmt::format("velocity table, {} knots over {}", x.size(),
                                 format_quantity(x.back() - x.front(), Quantity::length));
  auto m = from_velocity_table(std::move(x), std::move(v));
  m->table = true;
  m->desc = std::move(desc);
  return Motion(m);
}

namespace {
Motion motion_table_from(const CsvTable& t, const std::string& path);
}

Motion load_motion_table_csv(const std::string& path) { return motion_table_from(read_csv(path), path); }

namespace {
// A plan records the scan length it was made for in a comment line "length_m = L" (cli/plan.cpp);
// replaying it over another length would scan a different surface at the wrong places.
Motion load_plan_for_length(const std::string& path, double length_m) {
  const CsvTable t = read_csv(path);
  const std::string made = t.comment_value("length_m");
  if (!made.empty() && length_m > 0) {
    const double L = parse_number(made, path + " comment length_m");
    if (std::fabs(L - length_m) > 1e-9 * std::max(L, length_m)) {
      const std::string surface = t.comment_value("surface");
      throw InputError("plan:" + path, fmt::format("made for a length of {}", format_quantity(L, Quantity::length, 8)),
                       fmt::format("cannot replay a scan {} long{}: a plan holds only for the surface and length it was "
                                   "made for; plan this surface again for this length",
                                   format_quantity(length_m, Quantity::length, 8),
                                   surface.empty() ? std::string() : fmt::format(" (the plan is for surface {})", surface)));
    }
  }
  return motion_table_from(t, path);
}

Motion motion_table_from(const CsvTable& t, const std::string& path) {
  if (!t.has("x") || !t.has("v")) {
    std::string present;
    for (const auto& c : t.columns) present += (present.empty() ? "" : ",") + c.header;
    throw InputError(path, present, "must have columns x and v with units, e.g. x_mm,v_mm_s (a plan written by scanbound plan -o)");
  }
  auto x = to_si(t.column("x", path), Quantity::length, path);
  auto v = to_si(t.column("v", path), Quantity::velocity, path);
  require_strictly_increasing(x, path + " column x");
  Motion m = table_motion(std::move(x), std::move(v));
  return m;
}
}  // namespace

Motion log_motion(std::vector<double> t, std::vector<double> x, const std::string& origin, double max_gap_ratio) {
  if (t.size() != x.size())
    throw InputError(origin, fmt::format("{} times, {} positions", t.size(), x.size()), "must have one position per time");
  const size_t n = t.size();
  if (n < 2) throw InputError(origin, fmt::format("{} row(s)", n), "must have at least 2 rows (t, x)");
  for (size_t i = 1; i < n; ++i) {
    if (!(t[i] > t[i - 1]))
      throw InputError(origin, fmt::format("t = {} after t = {}", format_quantity(t[i], Quantity::time, 8),
                                           format_quantity(t[i - 1], Quantity::time, 8)),
                       fmt::format("at data row {} goes backwards or repeats a time: the time column must increase "
                                   "from row to row", i + 1));
    if (x[i] < x[i - 1])
      throw InputError(origin, fmt::format("x = {} after x = {}", format_quantity(x[i], Quantity::length, 8),
                                           format_quantity(x[i - 1], Quantity::length, 8)),
                       fmt::format("at data row {} (t = {}) goes backwards: a scan is replayed in one direction, x must "
                                   "not decrease (cut the log at the reversal)",
                                   i + 1, format_quantity(t[i], Quantity::time, 8)));
  }
  if (!(x.back() > x.front()))
    throw InputError(origin, format_quantity(x.front(), Quantity::length), "does not move: x is the same in every row");
  // A gap: a time step longer than max_gap_ratio times the median step (the log's sampling period).
  std::vector<double> steps(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) steps[i] = t[i + 1] - t[i];
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (size_t i = 0; i + 1 < n; ++i)
    if (steps[i] > max_gap_ratio * median)
      throw InputError(origin, fmt::format("t = {} after t = {}", format_quantity(t[i + 1], Quantity::time, 8),
                                           format_quantity(t[i], Quantity::time, 8)),
                       fmt::format("at data row {} leaves a gap: the step {} is {:.3g} times the median step {} (limit {:g} "
                                   "times); samples are missing there: fill them or cut the log",
                                   i + 2, format_quantity(steps[i], Quantity::time), steps[i] / median,
                                   format_quantity(median, Quantity::time), max_gap_ratio));
  auto mdl = std::make_shared<LogModel>();
  const double t0 = t.front(), x0 = x.front();
  for (size_t i = 0; i < n; ++i) {
    t[i] -= t0;
    x[i] -= x0;
  }
  std::vector<double> d(n - 1), m(n);
  for (size_t i = 0; i + 1 < n; ++i) d[i] = (x[i + 1] - x[i]) / steps[i];
  if (n == 2) {
    m = {d[0], d[0]};
  } else {
    for (size_t i = 1; i + 1 < n; ++i) m[i] = (steps[i] * d[i - 1] + steps[i - 1] * d[i]) / (steps[i - 1] + steps[i]);
    m[0] = ((2 * steps[0] + steps[1]) * d[0] - steps[0] * d[1]) / (steps[0] + steps[1]);
    const size_t k = n - 2;  // last interval
    m[n - 1] = ((2 * steps[k] + steps[k - 1]) * d[k] - steps[k] * d[k - 1]) / (steps[k] + steps[k - 1]);
  }
  for (size_t i = 0; i + 1 < n; ++i) {  // Fritsch-Carlson
    if (d[i] == 0) {
      m[i] = m[i + 1] = 0;
      continue;
    }
    m[i] = std::max(0.0, m[i]);
    m[i + 1] = std::max(0.0, m[i + 1]);
    const double al = m[i] / d[i], be = m[i + 1] / d[i], r2 = al * al + be * be;
    if (r2 > 9) {
      const double tau = 3 / std::sqrt(r2);
      m[i] = tau * al * d[i];
      m[i + 1] = tau * be * d[i];
    }
  }
  mdl->c2.resize(n - 1);
  mdl->c3.resize(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    mdl->c2[i] = 3 * d[i] - 2 * m[i] - m[i + 1];
    mdl->c3[i] = m[i] + m[i + 1] - 2 * d[i];
  }
  mdl->t = std::move(t);
  mdl->x = std::move(x);
  mdl->m = std::move(m);
  mdl->desc = fmt::format("logged motion {}: {} samples over {}, {} covered{}", origin, n,
                          format_quantity(mdl->t.back(), Quantity::time), format_quantity(mdl->x.back(), Quantity::length),
                          t0 != 0 || x0 != 0 ? fmt::format(" (shifted from t = {}, x = {} to 0)", format_quantity(t0, Quantity::time),
                                                           format_quantity(x0, Quantity::length))
                                             : std::string());
  return Motion(mdl);
}

Motion load_motion_log_csv(const std::string& path, double max_gap_ratio) {
  const CsvTable tab = read_csv(path);
  if (!tab.has("t") || !tab.has("x")) {
    std::string present;
    for (const auto& c : tab.columns) present += (present.empty() ? "" : ",") + c.header;
    throw InputError(path, present, "must have columns t and x with units, e.g. t_s,x_mm or t_ms,x_um (a logged motion)");
  }
  return log_motion(to_si(tab.column("t", path), Quantity::time, path), to_si(tab.column("x", path), Quantity::length, path),
                    path, max_gap_ratio);
}

Motion parse_motion_spec(const std::string& text, double length_m) {
  if (text.starts_with("plan:")) return load_plan_for_length(text.substr(5), length_m);
  if (text.starts_with("log:")) return load_motion_log_csv(text.substr(4));
  auto spec = detail::parse_spec(text, "motion");
  if (spec.kind == "uniform") {
    spec.allow({"velocity"});
    return uniform_motion(spec.quantity("velocity", Quantity::velocity));
  }
  if (spec.kind == "accel") {
    spec.allow({"acceleration", "velocity"});
    return accel_motion(spec.quantity("acceleration", Quantity::acceleration),
                        spec.quantity("velocity", Quantity::velocity));
  }
  if (spec.kind == "trapezoid") {
    spec.allow({"acceleration", "velocity", "length"});
    double L = spec.has("length") ? spec.quantity("length", Quantity::length) : length_m;
    if (!(L > 0))
      throw InputError("motion trapezoid.length", format_value(L),
                       "must be > 0: give the scan length (SimulationOptions.length_m) or length=.. in the spec");
    return trapezoid_motion(spec.quantity("velocity", Quantity::velocity),
                            spec.quantity("acceleration", Quantity::acceleration), L);
  }
  if (spec.kind == "scurve") {
    spec.allow({"acceleration", "velocity", "jerk", "length"});
    double L = spec.has("length") ? spec.quantity("length", Quantity::length) : length_m;
    if (!(L > 0))
      throw InputError("motion scurve.length", format_value(L), "must be > 0: give the scan length (SimulationOptions.length_m) or length=.. in the spec");
    return scurve_motion(spec.quantity("velocity", Quantity::velocity),
                         spec.quantity("acceleration", Quantity::acceleration), spec.quantity("jerk", Quantity::jerk), L);
  }
  throw InputError("motion", spec.kind,
                   "is not a known motion kind: use uniform:velocity=.., accel:acceleration=..,velocity=.., "
                   "trapezoid:velocity=..,acceleration=.., scurve:velocity=..,acceleration=..,jerk=.., plan:FILE.csv or "
                   "log:FILE.csv");
}

}  // namespace scanbound

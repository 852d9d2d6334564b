#include "scanbound/motion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>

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
  double time_at(double x) const override { return x / v; }
  double max_velocity() const override { return v; }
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
    h = detail::interval_from(t, tq, h);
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
  void positions(std::span<const double> ts, std::span<double> xs) const override {
    size_t h = hint.load(std::memory_order_relaxed);
    for (size_t k = 0; k < ts.size(); ++k) {
      const double tq = ts[k];
      xs[k] = tq <= 0 ? 0.0 : position_in(tq, segment_from(tq, h));
    }
    hint.store(h, std::memory_order_relaxed);
  }
  double velocity(double tq) const override {
    if (tq <= 0) return v.front();
    size_t i = segment_by_time(tq);
    double ai = i + 1 < t.size() ? a[i] : 0;
    return v[i] + ai * (tq - t[i]);
  }
  double acceleration(double tq) const override {
    if (tq < 0) return 0;
    size_t i = segment_by_time(tq);
    return i + 1 < t.size() ? a[i] : 0;
  }
  double time_at(double xq) const override {
    if (xq <= 0) return 0;
    if (xq > x.back()) {
      if (v.back() <= 0) return xq - x.back() < 1e-12 * std::max(1.0, x.back()) ? t.back() : inf;
      return t.back() + (xq - x.back()) / v.back();
    }
    size_t i = static_cast<size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin());
    i = i == 0 ? 0 : i - 1;
    if (i + 1 >= x.size()) return t.back();
    return t[i] + std::min(time_for_distance(v[i], a[i], xq - x[i]), t[i + 1] - t[i]);
  }
  double max_velocity() const override { return *std::max_element(v.begin(), v.end()); }
  std::string description() const override { return desc; }
  bool is_table() const override { return table; }
};

// Piecewise-constant jerk: knots (t_i, x_i, v_i, a_i) and segment jerks j_i, exact cubics
//   x = x_i + v_i tau + a_i tau^2/2 + j_i tau^3/6,  v = v_i + a_i tau + j_i tau^2/2,  a = a_i + j_i tau.
// After the last knot the motion rests at its last position (the S-curve ends at rest).
struct JerkModel final : detail::MotionModel {
  std::vector<double> t, x, v, a, j;  // j[i] applies on [t_i, t_{i+1})
  std::string desc;
  mutable std::atomic<size_t> hint{0};
  size_t segment(double tq) const {
    const size_t i = detail::interval_from(t, tq, hint.load(std::memory_order_relaxed));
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
  void positions(std::span<const double> ts, std::span<double> xs) const override {
    size_t h = hint.load(std::memory_order_relaxed);
    for (size_t k = 0; k < ts.size(); ++k) {
      const double tq = ts[k];
      if (tq <= 0) {
        xs[k] = 0;
      } else if (tq >= t.back()) {
        xs[k] = x.back();
      } else {
        h = detail::interval_from(t, tq, h);
        xs[k] = position_in(tq, h);
      }
    }
    hint.store(h, std::memory_order_relaxed);
  }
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
  std::string description() const override { return desc; }
};

// Builds knots from (x_i, v_i) with v^2 linear in x between knots.
std::shared_ptr<PiecewiseModel> from_velocity_table(const std::vector<double>& xs,
                                                    const std::vector<double>& vs) {
  auto m = std::make_shared<PiecewiseModel>();
  const size_t n = xs.size();
  m->x.resize(n);
  m->v = vs;
  m->t.assign(n, 0.0);
  m->a.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) m->x[i] = xs[i] - xs[0];
  for (size_t i = 0; i + 1 < n; ++i) {
    const double dx = m->x[i + 1] - m->x[i];
    const double v0 = vs[i], v1 = vs[i + 1];
    if (v0 + v1 <= 0)
      throw InputError("velocity table", fmt::format("v = 0 at x = {:g} m and {:g} m", xs[i], xs[i + 1]),
                       "has two consecutive zero velocities: the motion would never get past them");
    m->a[i] = (v1 * v1 - v0 * v0) / (2 * dx);
    m->t[i + 1] = m->t[i] + 2 * dx / (v0 + v1);
  }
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
double Motion::time_at(double x) const { return model_->time_at(x); }
double Motion::max_velocity() const { return model_->max_velocity(); }
std::string Motion::description() const { return model_->description(); }
bool Motion::is_table() const { return model_->is_table(); }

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
  auto m = from_velocity_table(x, v);
  m->table = true;
  m->desc = fmt::format("velocity table, {} knots over {}", x.size(),
                        format_quantity(x.back() - x.front(), Quantity::length));
  return Motion(m);
}

Motion load_motion_table_csv(const std::string& path) {
  CsvTable t = read_csv(path);
  if (!t.has("x") || !t.has("v")) {
    std::string present;
    for (const auto& c : t.columns) present += (present.empty() ? "" : ",") + c.name + "_" + c.unit;
    throw InputError(path, present, "must have columns x and v with units, e.g. x_mm,v_mm_s (a plan written by scanbound plan -o)");
  }
  auto x = to_si(t.column("x", path), Quantity::length, path);
  auto v = to_si(t.column("v", path), Quantity::velocity, path);
  require_strictly_increasing(x, path + " column x");
  Motion m = table_motion(std::move(x), std::move(v));
  return m;
}

Motion parse_motion_spec(const std::string& text, double length_m) {
  if (text.starts_with("plan:")) return load_motion_table_csv(text.substr(5));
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
                       "must be > 0: give --length or length=.. in the spec");
    return trapezoid_motion(spec.quantity("velocity", Quantity::velocity),
                            spec.quantity("acceleration", Quantity::acceleration), L);
  }
  if (spec.kind == "scurve") {
    spec.allow({"acceleration", "velocity", "jerk", "length"});
    double L = spec.has("length") ? spec.quantity("length", Quantity::length) : length_m;
    if (!(L > 0))
      throw InputError("motion scurve.length", format_value(L), "must be > 0: give --length or length=.. in the spec");
    return scurve_motion(spec.quantity("velocity", Quantity::velocity),
                         spec.quantity("acceleration", Quantity::acceleration), spec.quantity("jerk", Quantity::jerk), L);
  }
  throw InputError("motion", spec.kind,
                   "is not a known motion kind: use uniform:velocity=.., accel:acceleration=..,velocity=.., "
                   "trapezoid:velocity=..,acceleration=.., scurve:velocity=..,acceleration=..,jerk=.., or plan:FILE.csv");
}

}  // namespace scanbound

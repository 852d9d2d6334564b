#include "scanbound/surface.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include "detail/huge_pages.hpp"
#include "detail/models.hpp"
#include "detail/search.hpp"
#include "detail/spec.hpp"
#include "detail/vec_math.hpp"
#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {
constexpr double two_pi = 2 * std::numbers::pi;
// Block evaluations that need their input after writing part of the output go through chunks of
// this many samples on the stack, so that z may alias x.
constexpr std::size_t chunk = 256;

struct FlatModel final : detail::SurfaceModel {
  double height(double) const override { return 0; }
  void heights(std::span<const double>, std::span<double> z) const override { std::fill(z.begin(), z.end(), 0.0); }
  double slope(double) const override { return 0; }
  double curvature(double) const override { return 0; }
  double length() const override { return 0; }
  double shortest_feature() const override { return std::numeric_limits<double>::infinity(); }
  std::string description() const override { return "flat"; }
};

struct SineModel final : detail::SurfaceModel {
  double A, l, phase, len, k;
  SineModel(double a, double sp, double ph, double ln) : A(a), l(sp), phase(ph), len(ln), k(two_pi / sp) {}
  double height(double x) const override { return A * std::sin(k * x + phase); }
  // z_i = A sin(k x_i + phase): the arguments in one pass (the same products as height()), their
  // sines by the block sine (detail/vec_math.hpp, within 4 ulp of std::sin), then the scaling.
  void heights(std::span<const double> x, std::span<double> z) const override {
    for (std::size_t i = 0; i < x.size(); ++i) z[i] = k * x[i] + phase;
    detail::sin_block(z, z);
    for (double& v : z) v = A * v;
  }
  double slope(double x) const override { return A * k * std::cos(k * x + phase); }
  double curvature(double x) const override { return -A * k * k * std::sin(k * x + phase); }
  // As heights(): the arguments, their block cosine/sine, the scaling (the products of slope() and
  // curvature()).
  void slopes(std::span<const double> x, std::span<double> out) const override {
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = k * x[i] + phase;
    detail::cos_block(out, out);
    for (double& v : out) v = A * k * v;
  }
  void curvatures(std::span<const double> x, std::span<double> out) const override {
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = k * x[i] + phase;
    detail::sin_block(out, out);
    for (double& v : out) v = -A * k * k * v;
  }
  double length() const override { return len; }
  double shortest_feature() const override { return l; }
  double period() const override { return l; }
  std::string description() const override {
    return fmt::format("sine, amplitude {} ({} peak-to-valley), spacing {}{}",
                       format_quantity(A, Quantity::length), format_quantity(2 * A, Quantity::length),
                       format_quantity(l, Quantity::length),
                       phase != 0 ? fmt::format(", phase {:g} rad", phase) : "");
  }
};

struct BumpModel final : detail::SurfaceModel {
  double h, w, x0, total;
  BumpModel(double hh, double ww, double xx, double tt) : h(hh), w(ww), x0(xx), total(tt) {}
  bool inside(double x) const { return x >= x0 && x <= x0 + w; }
  double height(double x) const override {
    return inside(x) ? 0.5 * h * (1 - std::cos(two_pi * (x - x0) / w)) : 0;
  }
  // The same formula with the cosines of a chunk by the block cosine (detail/vec_math.hpp).
  void heights(std::span<const double> x, std::span<double> z) const override {
    double c[chunk];
    for (std::size_t b = 0; b < x.size(); b += chunk) {
      const std::size_t len = std::min(chunk, x.size() - b);
      for (std::size_t i = 0; i < len; ++i) c[i] = two_pi * (x[b + i] - x0) / w;
      detail::cos_block({c, len}, {c, len});
      for (std::size_t i = 0; i < len; ++i) z[b + i] = inside(x[b + i]) ? 0.5 * h * (1 - c[i]) : 0;
    }
  }
  double slope(double x) const override {
    return inside(x) ? 0.5 * h * (two_pi / w) * std::sin(two_pi * (x - x0) / w) : 0;
  }
  double curvature(double x) const override {
    // One-sided at the ends: the curvature jumps from 0 to h/2 (2 pi/w)^2 at x0 and x0 + w.
    return inside(x) ? 0.5 * h * (two_pi / w) * (two_pi / w) * std::cos(two_pi * (x - x0) / w) : 0;
  }
  double length() const override { return total; }
  double shortest_feature() const override { return w; }
  std::string description() const override {
    return fmt::format("raised-cosine bump {} high over {} from x = {} ({} long)",
                       format_quantity(h, Quantity::length), format_quantity(w, Quantity::length),
                       format_quantity(x0, Quantity::length), format_quantity(total, Quantity::length));
  }
};

struct TiltModel final : detail::SurfaceModel {
  double m;
  explicit TiltModel(double s) : m(s) {}
  double height(double x) const override { return m * x; }
  void heights(std::span<const double> x, std::span<double> z) const override {
    for (std::size_t i = 0; i < x.size(); ++i) z[i] = m * x[i];
  }
  double slope(double) const override { return m; }
  double curvature(double) const override { return 0; }
  double length() const override { return 0; }
  double shortest_feature() const override { return std::numeric_limits<double>::infinity(); }
  std::string description() const override { return fmt::format("tilt, slope {:g}", m); }
};

struct SumModel final : detail::SurfaceModel {
  std::vector<Surface> parts;
  std::string name;
  explicit SumModel(std::vector<Surface> p, std::string n = "") : parts(std::move(p)), name(std::move(n)) {}
  double height(double x) const override {
    double s = 0;
    for (const auto& p : parts) s += p.height(x);
    return s;
  }
  // Per chunk: the parts' block heights added in the order height() adds them.
  void heights(std::span<const double> x, std::span<double> z) const override {
    double part[chunk], sum[chunk];
    for (std::size_t b = 0; b < x.size(); b += chunk) {
      const std::size_t len = std::min(chunk, x.size() - b);
      std::fill(sum, sum + len, 0.0);
      for (const auto& p : parts) {
        p.heights(x.subspan(b, len), {part, len});
        for (std::size_t i = 0; i < len; ++i) sum[i] += part[i];
      }
      std::copy(sum, sum + len, z.begin() + static_cast<std::ptrdiff_t>(b));
    }
  }
  double slope(double x) const override {
    double s = 0;
    for (const auto& p : parts) s += p.slope(x);
    return s;
  }
  double curvature(double x) const override {
    double s = 0;
    for (const auto& p : parts) s += p.curvature(x);
    return s;
  }
  // Per chunk, the parts' block values added in the order slope() and curvature() add them.
  template <class Eval>
  void sum_blocks(std::span<const double> x, std::span<double> z, Eval eval) const {
    double part[chunk], sum[chunk];
    for (std::size_t b = 0; b < x.size(); b += chunk) {
      const std::size_t len = std::min(chunk, x.size() - b);
      std::fill(sum, sum + len, 0.0);
      for (const auto& p : parts) {
        eval(p, x.subspan(b, len), std::span<double>(part, len));
        for (std::size_t i = 0; i < len; ++i) sum[i] += part[i];
      }
      std::copy(sum, sum + len, z.begin() + static_cast<std::ptrdiff_t>(b));
    }
  }
  void slopes(std::span<const double> x, std::span<double> z) const override {
    sum_blocks(x, z, [](const Surface& p, std::span<const double> a, std::span<double> b) { p.slopes(a, b); });
  }
  void curvatures(std::span<const double> x, std::span<double> z) const override {
    sum_blocks(x, z, [](const Surface& p, std::span<const double> a, std::span<double> b) { p.curvatures(a, b); });
  }
  double length() const override {
    double l = 0;
    for (const auto& p : parts) l = std::max(l, p.length());
    return l;
  }
  double shortest_feature() const override {
    double l = std::numeric_limits<double>::infinity();
    for (const auto& p : parts) l = std::min(l, p.shortest_feature());
    return l;
  }
  std::string description() const override {
    if (!name.empty()) return name;
    std::string d;
    for (const auto& p : parts) d += (d.empty() ? "" : " + ") + p.description();
    return d;
  }
  std::vector<Surface> components() const override { return parts; }
  // A sampled component fixes where the scan starts (analytic parts start at 0).
  double start() const override {
    double s = 0;
    for (const auto& p : parts) s = std::max(s, p.start());
    return s;
  }
  double period() const override {
    double P = 0;
    for (const auto& p : parts) P = std::max(P, p.period());
    for (const auto& p : parts) {
      const double q = p.period();
      if (q <= 0) return 0;
      const double ratio = P / q;
      if (std::fabs(ratio - std::round(ratio)) > 1e-9 * ratio) return 0;
    }
    return P;
  }
};

struct SampledModel final : detail::SurfaceModel {
  SampledProfile prof;
  std::string desc;
  double min_dx = 0;
  SampledModel(SampledProfile p, std::string d) : prof(std::move(p)), desc(std::move(d)) {
    const auto& x = prof.x;
    min_dx = std::numeric_limits<double>::infinity();
    for (size_t i = 1; i < x.size(); ++i) min_dx = std::min(min_dx, x[i] - x[i - 1]);
  }
  // The finite-difference slope and curvature at the samples, made at the first slope() or
  // curvature() (once, under a lock; then read without one): a profile only verified against (its
  // heights) never needs them, and they are two more arrays of its size (16 MB for 1e6 samples).
  const std::vector<double>& slopes_at_samples() const {
    if (!derivatives_ready.load(std::memory_order_acquire)) make_derivatives();
    return d1;
  }
  const std::vector<double>& curvatures_at_samples() const {
    if (!derivatives_ready.load(std::memory_order_acquire)) make_derivatives();
    return d2;
  }
  void make_derivatives() const {
    const std::lock_guard<std::mutex> lock(derivatives_mutex);
    if (derivatives_ready.load(std::memory_order_relaxed)) return;
    const auto& x = prof.x;
    const auto& z = prof.z;
    const size_t n = x.size();
    // Reserved (huge pages for a long profile) and appended: no zeroed arrays written twice.
    d1.reserve(n);
    d2.reserve(n);
    detail::advise_huge_pages(d1.data(), n * sizeof(double));
    detail::advise_huge_pages(d2.data(), n * sizeof(double));
    // Three-point differences on a non-uniform grid (exact for quadratics).
    for (size_t i = 0; i < n; ++i) {
      if (n == 2) {
        d1.push_back((z[1] - z[0]) / (x[1] - x[0]));
        d2.push_back(0.0);
        continue;
      }
      size_t j = std::clamp<size_t>(i, 1, n - 2);
      const double h0 = x[j] - x[j - 1], h1 = x[j + 1] - x[j];
      const double s0 = (z[j] - z[j - 1]) / h0, s1 = (z[j + 1] - z[j]) / h1;
      const double curv = 2 * (s1 - s0) / (h0 + h1);
      // slope of the interpolating parabola through j-1, j, j+1 evaluated at x[i]
      d1.push_back((s0 * h1 + s1 * h0) / (h0 + h1) + curv * (x[i] - x[j]));
      d2.push_back(curv);
    }
    derivatives_ready.store(true, std::memory_order_release);
  }
  mutable std::vector<double> d1, d2;  // finite-difference slope and curvature at the samples
  mutable std::mutex derivatives_mutex;
  mutable std::atomic<bool> derivatives_ready{false};
  // Segment index and fraction, clamped to the span.
  // Last interval found (a scan asks for increasing x): a guess, checked before use (relaxed atomic).
  mutable std::atomic<size_t> hint{0};
  // From a hint h, updated to the interval found.
  std::pair<size_t, double> locate_from(double xq, size_t& h) const {
    const auto& x = prof.x;
    if (xq <= x.front()) return {0, 0.0};
    if (xq >= x.back()) return {x.size() - 2, 1.0};
    const size_t i = detail::interval_near(x, xq, h);
    h = i;
    return {i, (xq - x[i]) / (x[i + 1] - x[i])};
  }
  std::pair<size_t, double> locate(double xq) const {
    size_t h = hint.load(std::memory_order_relaxed);
    const auto r = locate_from(xq, h);
    hint.store(h, std::memory_order_relaxed);
    return r;
  }
  static double lerp(const std::vector<double>& v, size_t i, double f) { return v[i] + f * (v[i + 1] - v[i]); }
  double height(double xq) const override {
    auto [i, f] = locate(xq);
    return lerp(prof.z, i, f);
  }
  // The values of locate_from and lerp of `values` (the heights, slopes or curvatures at the samples),
  // the interval walked forward from the previous sample's for increasing x (a decrease, or a bad
  // hint, restarts by interval_from), on raw pointers.
  void interpolate(const std::vector<double>& values, std::span<const double> xs, std::span<double> out) const {
    size_t h = hint.load(std::memory_order_relaxed);
    const double *X = prof.x.data(), *Z = values.data();
    const size_t n = prof.x.size();
    for (size_t k = 0; k < xs.size(); ++k) {
      const double xq = xs[k];
      size_t i;
      double f;
      if (xq <= X[0]) {
        i = 0, f = 0.0;
      } else if (xq >= X[n - 1]) {
        i = n - 2, f = 1.0;
      } else {
        if (h > n - 2 || !(X[h] <= xq)) h = detail::interval_from(prof.x, xq, h);
        while (X[h + 1] <= xq) ++h;  // ends below n - 1: xq < x_{n-1}
        i = h;
        f = (xq - X[i]) / (X[i + 1] - X[i]);
      }
      out[k] = Z[i] + f * (Z[i + 1] - Z[i]);
    }
    hint.store(h, std::memory_order_relaxed);
  }
  void heights(std::span<const double> xs, std::span<double> z) const override { interpolate(prof.z, xs, z); }
  // slope() and curvature() at each x (the same values: one walk instead of a hinted search each).
  void slopes(std::span<const double> xs, std::span<double> out) const override {
    interpolate(slopes_at_samples(), xs, out);
  }
  void curvatures(std::span<const double> xs, std::span<double> out) const override {
    interpolate(curvatures_at_samples(), xs, out);
  }
  double slope(double xq) const override {
    const auto& s = slopes_at_samples();
    auto [i, f] = locate(xq);
    return lerp(s, i, f);
  }
  double curvature(double xq) const override {
    const auto& c = curvatures_at_samples();
    auto [i, f] = locate(xq);
    return lerp(c, i, f);
  }
  double length() const override { return prof.x.back() - prof.x.front(); }
  double start() const override { return prof.x.front(); }
  double shortest_feature() const override { return min_dx; }
  std::string description() const override { return desc; }
  const SampledProfile* sampled() const override { return &prof; }
};


// A user's SurfaceFunction.
struct FunctionModel final : detail::SurfaceModel {
  SurfaceFunction f;
  explicit FunctionModel(SurfaceFunction fn) : f(std::move(fn)) {}
  double height(double x) const override { return f.height(x); }
  double slope(double x) const override { return f.slope(x); }
  double curvature(double x) const override { return f.curvature(x); }
  double length() const override { return f.length_m; }
  double shortest_feature() const override { return f.shortest_feature_m; }
  double period() const override { return f.period_m; }
  std::string description() const override { return f.description; }
};

}  // namespace

namespace detail {
struct SurfaceAccess {
  static Surface make(std::shared_ptr<const SurfaceModel> m) { return Surface(std::move(m)); }
};
}  // namespace detail

namespace {
template <class Model, class... Args>
Surface make_surface(Args&&... args) {
  return detail::SurfaceAccess::make(std::make_shared<Model>(std::forward<Args>(args)...));
}
}  // namespace

Surface::Surface() : model_(std::make_shared<FlatModel>()) {}
Surface::Surface(std::shared_ptr<const detail::SurfaceModel> m) : model_(std::move(m)) {}
double Surface::height(double x) const { return model_->height(x); }
void Surface::heights(std::span<const double> x, std::span<double> z) const {
  if (z.size() != x.size())
    throw InputError("heights", fmt::format("{} positions, {} heights", x.size(), z.size()),
                     "must have one height per position");
  model_->heights(x, z);
}
double Surface::slope(double x) const { return model_->slope(x); }
double Surface::curvature(double x) const { return model_->curvature(x); }
void Surface::slopes(std::span<const double> x, std::span<double> out) const {
  if (out.size() != x.size())
    throw InputError("slopes", fmt::format("{} positions, {} slopes", x.size(), out.size()),
                     "must have one slope per position");
  model_->slopes(x, out);
}
void Surface::curvatures(std::span<const double> x, std::span<double> out) const {
  if (out.size() != x.size())
    throw InputError("curvatures", fmt::format("{} positions, {} curvatures", x.size(), out.size()),
                     "must have one curvature per position");
  model_->curvatures(x, out);
}
double Surface::length() const { return model_->length(); }
double Surface::shortest_feature() const { return model_->shortest_feature(); }
double Surface::start() const { return model_->start(); }
double Surface::period() const { return model_->period(); }
std::string Surface::description() const { return model_->description(); }
const SampledProfile* Surface::sampled() const { return model_->sampled(); }
std::vector<Surface> Surface::components() const {
  auto c = model_->components();
  if (c.empty()) return {*this};
  return c;
}

Surface sine_surface(double amplitude_m, double spacing_m, double phase_rad, double length_m) {
  if (!std::isfinite(amplitude_m)) throw InputError("amplitude", format_value(amplitude_m), "must be finite");
  require_positive(spacing_m, Quantity::length, "spacing", "the sine's period along x");
  if (!std::isfinite(phase_rad)) throw InputError("phase", format_value(phase_rad), "must be finite");
  if (!(length_m >= 0)) throw InputError("length", format_value(length_m), "must be >= 0");
  return make_surface<SineModel>(amplitude_m, spacing_m, phase_rad, length_m);
}

Surface bump_surface(double height_m, double width_m, double start_m, double total_length_m) {
  if (!std::isfinite(height_m)) throw InputError("height", format_value(height_m), "must be finite");
  require_positive(width_m, Quantity::length, "width");
  if (!(start_m >= 0) || !std::isfinite(start_m)) throw InputError("start", format_value(start_m), "must be >= 0");
  if (total_length_m == 0) total_length_m = start_m + width_m + start_m;
  if (!(total_length_m >= start_m + width_m))
    throw InputError("length", format_value(total_length_m), "must be at least start + width");
  return make_surface<BumpModel>(height_m, width_m, start_m, total_length_m);
}

Surface tilt_surface(double slope) {
  if (!std::isfinite(slope)) throw InputError("slope", format_value(slope), "must be finite");
  return make_surface<TiltModel>(slope);
}

Surface sum_surface(const std::vector<Surface>& parts) {
  if (parts.empty()) return Surface();
  if (parts.size() == 1) return parts.front();
  return make_surface<SumModel>(parts);
}

namespace {
void require_sampled_sizes(const SampledProfile& p) {
  if (p.x.size() != p.z.size())
    throw InputError("profile", fmt::format("{} x and {} z values", p.x.size(), p.z.size()),
                     "must have as many heights as positions");
  if (p.x.size() < 2)
    throw InputError("profile", fmt::format("{} rows", p.x.size()), "must have at least 2 samples");
}
}  // namespace

Surface sampled_surface(SampledProfile p, std::string description) {
  require_sampled_sizes(p);
  for (size_t i = 0; i < p.x.size(); ++i)
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.z[i]))
      throw InputError("profile", fmt::format("row {}", i + 1), "holds a value that is not finite");
  require_strictly_increasing(p.x, "profile x");
  return make_surface<SampledModel>(std::move(p), std::move(description));
}

// sampled_surface's checks and messages for a profile whose x is known to be finite and strictly
// increasing (a copy of a checked profile's x): the rows' finiteness is read in z only, and x is
// not walked again.
Surface detail::sampled_surface_on_checked_x(SampledProfile p, std::string description) {
  require_sampled_sizes(p);
  for (size_t i = 0; i < p.z.size(); ++i)
    if (!std::isfinite(p.z[i])) throw InputError("profile", fmt::format("row {}", i + 1), "holds a value that is not finite");
  return make_surface<SampledModel>(std::move(p), std::move(description));
}

Surface function_surface(SurfaceFunction f) {
  if (!f.height) throw InputError("SurfaceFunction.height", missing_value, "is required: the surface's z(x) [m]");
  if (!f.slope) throw InputError("SurfaceFunction.slope", missing_value, "is required: dz/dx [1] (the planner needs it)");
  if (!f.curvature)
    throw InputError("SurfaceFunction.curvature", missing_value, "is required: d2z/dx2 [1/m] (the planner needs it)");
  if (!(f.shortest_feature_m > 0) || !std::isfinite(f.shortest_feature_m))
    throw InputError("SurfaceFunction.shortest_feature_m", format_value(f.shortest_feature_m),
                     "must be a finite length > 0: the shortest length scale of the shape sets the steps");
  if (!(f.length_m >= 0) || !std::isfinite(f.length_m))
    throw InputError("SurfaceFunction.length_m", format_value(f.length_m), "must be a finite length >= 0 (0 = unbounded)");
  if (!(f.period_m >= 0) || !std::isfinite(f.period_m))
    throw InputError("SurfaceFunction.period_m", format_value(f.period_m), "must be a finite length >= 0 (0 = not periodic)");
  return make_surface<FunctionModel>(std::move(f));
}

bool has_sampled_component(const Surface& s) {
  if (s.sampled()) return true;
  const auto parts = s.components();
  if (parts.size() == 1) return false;  // not a sum: its own single component
  for (const auto& c : parts)
    if (has_sampled_component(c)) return true;
  return false;
}

std::vector<std::string> builtin_surface_names() { return {"paper-sine", "paper-arc", "paper-runout"}; }

namespace {
Surface builtin_surface(const std::string& name) {
  if (name == "paper-sine") return sine_surface(40e-6, 2e-3, 0, 10e-3);
  if (name == "paper-arc") return bump_surface(200e-6, 30e-3, 30e-3, 90e-3);
  if (name == "paper-runout") return sine_surface(1e-6, 170e-6, 0, 0);
  throw InputError("surface", name, "is not a known surface");
}

Surface parse_component(const std::string& spec_text) {
  auto spec = detail::parse_spec(spec_text, "surface");
  const std::string& kind = spec.kind;
  for (const auto& n : builtin_surface_names())
    if (kind == n) {
      spec.require_no_params();
      return builtin_surface(n);
    }
  if (kind == "sine") {
    spec.allow({"amplitude", "peak-to-valley", "spacing", "phase", "length"});
    double A;
    if (spec.has("amplitude") == spec.has("peak-to-valley"))
      throw InputError("surface", spec_text,
                       "needs exactly one of amplitude=.. (semi-amplitude) or peak-to-valley=..");
    if (spec.has("amplitude"))
      A = spec.quantity("amplitude", Quantity::length);
    else
      A = spec.quantity("peak-to-valley", Quantity::length) / 2;
    double l = spec.quantity("spacing", Quantity::length);
    double phase = spec.has("phase") ? spec.number("phase") : 0.0;
    double len = spec.has("length") ? spec.quantity("length", Quantity::length) : 0.0;
    return sine_surface(A, l, phase, len);
  }
  if (kind == "bump") {
    spec.allow({"height", "width", "start", "length"});
    double h = spec.quantity("height", Quantity::length);
    double w = spec.quantity("width", Quantity::length);
    double x0 = spec.has("start") ? spec.quantity("start", Quantity::length) : w;
    double len = spec.has("length") ? spec.quantity("length", Quantity::length) : 0;
    return bump_surface(h, w, x0, len);
  }
  if (kind == "tilt") {
    spec.allow({"slope"});
    return tilt_surface(spec.number("slope"));
  }
  if (kind.ends_with(".x3p")) return load_surface_x3p(spec_text).surface;
  if (kind.ends_with(".csv") || kind.find('/') != std::string::npos) return load_surface_csv(spec_text);
  throw InputError("surface", kind,
                   "is not a known surface kind: use sine:amplitude=..,spacing=.., bump:height=..,width=.., "
                   "tilt:slope=.., paper-sine, paper-arc, paper-runout, a sum A+B, a FILE.csv or a FILE.x3p");
}
}  // namespace

Surface parse_surface_spec(const std::string& spec) {
  if (spec.ends_with(".csv")) return load_surface_csv(spec);
  if (spec.ends_with(".x3p")) return load_surface_x3p(spec).surface;
  std::vector<Surface> parts;
  size_t start = 0;
  while (true) {
    size_t plus = spec.find('+', start);
    // A '+' inside an exponent ("1e+3um") is not a separator.
    while (plus != std::string::npos && plus > 0 && (spec[plus - 1] == 'e' || spec[plus - 1] == 'E') &&
           plus + 1 < spec.size() && std::isdigit(static_cast<unsigned char>(spec[plus + 1])))
      plus = spec.find('+', plus + 1);
    const std::string term = spec.substr(start, plus == std::string::npos ? std::string::npos : plus - start);
    if (term.find_first_not_of(" \t") == std::string::npos && spec.find('+') != std::string::npos)
      throw InputError("surface", spec, "has an empty term in its sum: write A+B with a surface on each side of '+'");
    parts.push_back(parse_component(term));
    if (plus == std::string::npos) break;
    start = plus + 1;
  }
  return sum_surface(parts);
}

Surface load_surface_csv(const std::string& path) {
  CsvTable t = read_csv(path);
  if (t.columns.size() < 2)
    throw InputError(path, fmt::format("{} column(s)", t.columns.size()),
                     "must have an x column and a z column, e.g. header x_mm,z_um");
  // x and z by name (z_true: a series from `scanbound simulate -o`); a file of two columns may name
  // them otherwise (position, height). With more columns and no such names, guessing would misread.
  const bool two = t.columns.size() == 2;
  const char* z_name = t.has("z") ? "z" : t.has("z_true") ? "z_true" : nullptr;
  if ((!t.has("x") || !z_name) && !two) {
    std::string present;
    for (const auto& c : t.columns) present += (present.empty() ? "" : ",") + c.header;
    throw InputError(path, present,
                     "has no columns named x and z (or z_true): a profile needs them, e.g. header x_mm,z_um");
  }
  const CsvColumn& xc = t.has("x") ? t.column("x", path) : t.columns[0];
  const CsvColumn& zc = z_name ? t.column(z_name, path) : t.columns[1];
  if (t.rows() < 2)
    throw InputError(path, fmt::format("{} row(s)", t.rows()), "must have at least 2 rows of samples");
  // The columns converted in place and moved into the profile (t is not used after this), unless
  // one column is both.
  auto own = [&](const CsvColumn& c) -> CsvColumn& { return t.columns[static_cast<std::size_t>(&c - t.columns.data())]; };
  SampledProfile p;
  p.x = &xc == &zc ? to_si(xc, Quantity::length, path) : to_si(std::move(own(xc)), Quantity::length, path);
  p.z = to_si(std::move(own(zc)), Quantity::length, path);
  // sampled_surface's checks, x's order checked once (under the column's name). The cells were
  // finite and a length unit's factor is at most 1, so the finiteness check cannot fail today: kept,
  // at a read of the columns, as sampled_surface's guarantee.
  require_strictly_increasing(p.x, path + " column x");
  require_sampled_sizes(p);
  for (size_t i = 0; i < p.x.size(); ++i)
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.z[i]))
      throw InputError("profile", fmt::format("row {}", i + 1), "holds a value that is not finite");
  return make_surface<SampledModel>(std::move(p), "sampled profile " + path);
}

LoadedSurface load_surface_x3p(const std::string& path, const X3PReadOptions& opt) {
  X3PLoadedProfile p = load_x3p_profile(path, opt);
  const GapReport gaps = p.gaps;
  return {sampled_surface({std::move(p.x), std::move(p.z)}, std::move(p.description)), gaps};
}

LoadedSurface parse_surface_spec(const std::string& spec, const X3PReadOptions& opt) {
  if (spec.ends_with(".x3p")) return load_surface_x3p(spec, opt);
  if (opt.selection.row || opt.selection.column)
    throw InputError(opt.selection.row ? "X3PReadOptions.selection.row" : "X3PReadOptions.selection.column",
                     std::to_string(opt.selection.row ? *opt.selection.row : *opt.selection.column),
                     fmt::format("applies to X3P surfaces only, not to '{}'", spec));
  if (opt.gaps.fill != GapFill::none || opt.gaps.max_gap_m)
    throw InputError("X3PReadOptions.gaps", spec, "applies to X3P files only (a CSV profile has no missing points)");
  return {parse_surface_spec(spec), {}};
}

}  // namespace scanbound

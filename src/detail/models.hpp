#pragma once
// Internal polymorphic models behind the value types Surface and Motion.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "scanbound/motion.hpp"
#include "scanbound/surface.hpp"

namespace scanbound::detail {

struct SurfaceModel {
  virtual ~SurfaceModel() = default;
  virtual double height(double x) const = 0;
  // z[i] = height(x[i]) (sizes equal; z may alias x). The default loops over height(); models
  // override it with a loop free of per-sample virtual calls (the simulation evaluates its input in
  // blocks through this).
  virtual void heights(std::span<const double> x, std::span<double> z) const {
    for (std::size_t i = 0; i < x.size(); ++i) z[i] = height(x[i]);
  }
  virtual double slope(double x) const = 0;
  virtual double curvature(double x) const = 0;
  // The same for slope() and curvature() (out may alias x); the default loops.
  virtual void slopes(std::span<const double> x, std::span<double> out) const {
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = slope(x[i]);
  }
  virtual void curvatures(std::span<const double> x, std::span<double> out) const {
    for (std::size_t i = 0; i < x.size(); ++i) out[i] = curvature(x[i]);
  }
  virtual double length() const = 0;
  virtual double shortest_feature() const = 0;
  virtual double start() const { return 0; }
  virtual double period() const { return 0; }
  virtual std::string description() const = 0;
  virtual const SampledProfile* sampled() const { return nullptr; }
  virtual std::vector<Surface> components() const { return {}; }
};

// sampled_surface (surface.hpp) for a profile whose x the caller has checked to be finite and strictly
// increasing (a filtered copy of a checked profile): the same checks and messages for the rest, x not
// walked again (surface.cpp).
Surface sampled_surface_on_checked_x(SampledProfile profile, std::string description);

struct MotionModel {
  virtual ~MotionModel() = default;
  virtual double position(double t) const = 0;
  // x[i] = position(t[i]) (sizes equal; x may alias t), to the bit. The default loops over
  // position(); models override it with a tight loop.
  virtual void positions(std::span<const double> t, std::span<double> x) const {
    for (std::size_t i = 0; i < t.size(); ++i) x[i] = position(t[i]);
  }
  virtual double velocity(double t) const = 0;
  virtual double acceleration(double t) const = 0;
  // v[i] = velocity(t[i]), a[i] = acceleration(t[i]) (out may alias t), to the bit; the default loops.
  virtual void velocities(std::span<const double> t, std::span<double> v) const {
    for (std::size_t i = 0; i < t.size(); ++i) v[i] = velocity(t[i]);
  }
  virtual void accelerations(std::span<const double> t, std::span<double> a) const {
    for (std::size_t i = 0; i < t.size(); ++i) a[i] = acceleration(t[i]);
  }
  virtual double time_at(double x) const = 0;
  // t[i] = time_at(x[i]) for non-decreasing x (t may alias x), to the bit; the default loops.
  virtual void times_at(std::span<const double> x, std::span<double> t) const {
    for (std::size_t i = 0; i < x.size(); ++i) t[i] = time_at(x[i]);
  }
  virtual double max_velocity() const = 0;
  // The knots' times, increasing (Motion::knot_times); none by default.
  virtual std::span<const double> knot_times() const { return {}; }
  virtual std::string description() const = 0;
  virtual bool is_table() const { return false; }
  // Motion::constant_velocity_runs; none by default.
  virtual std::vector<ConstantVelocityRun> constant_velocity_runs() const { return {}; }
};

}  // namespace scanbound::detail

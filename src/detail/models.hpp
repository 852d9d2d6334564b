#pragma once
// Internal polymorphic models behind the value types Surface and Motion.
#include <string>
#include <vector>

#include "scanbound/surface.hpp"

namespace scanbound::detail {

struct SurfaceModel {
  virtual ~SurfaceModel() = default;
  virtual double height(double x) const = 0;
  virtual double slope(double x) const = 0;
  virtual double curvature(double x) const = 0;
  virtual double length() const = 0;
  virtual double shortest_feature() const = 0;
  virtual double start() const { return 0; }
  virtual double period() const { return 0; }
  virtual std::string description() const = 0;
  virtual const SampledProfile* sampled() const { return nullptr; }
  virtual std::vector<Surface> components() const { return {}; }
};

struct MotionModel {
  virtual ~MotionModel() = default;
  virtual double position(double t) const = 0;
  virtual double velocity(double t) const = 0;
  virtual double acceleration(double t) const = 0;
  virtual double time_at(double x) const = 0;
  virtual double max_velocity() const = 0;
  virtual std::string description() const = 0;
  virtual bool is_table() const { return false; }
};

}  // namespace scanbound::detail

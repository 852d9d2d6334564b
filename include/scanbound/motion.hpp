#pragma once
// Motions along the scan: position x(t) [m], velocity v(t) [m/s], acceleration a(t) [m/s^2], t [s].
// Every motion starts at x = 0 at t = 0.
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace scanbound {

namespace detail { struct MotionModel; }

/// A stretch of a motion at one constant velocity (zero acceleration) over t in [t_begin_s, t_end_s].
struct ConstantVelocityRun {
  double t_begin_s = 0;     ///< start [s]
  double t_end_s = 0;       ///< end [s] (+inf: to the end of the motion)
  double velocity_m_s = 0;  ///< v over the run [m/s], the value velocity() returns there
};

class Motion {
 public:
  explicit Motion(std::shared_ptr<const detail::MotionModel> model);
  double position(double t_s) const;       ///< x(t) [m]
  /// x_m[i] = position(t_s[i]) for a block of times [s] (same sizes, else InputError; x_m may alias
  /// t_s), bit-identical to position(), without a virtual call per sample.
  void positions(std::span<const double> t_s, std::span<double> x_m) const;
  double velocity(double t_s) const;       ///< v(t) [m/s]
  double acceleration(double t_s) const;   ///< a(t) [m/s^2]
  /// v_m_s[i] = velocity(t_s[i]) [m/s] for a block of times [s] (same sizes, else InputError; may
  /// alias), bit-identical to velocity().
  void velocities(std::span<const double> t_s, std::span<double> v_m_s) const;
  /// a_m_s2[i] = acceleration(t_s[i]) [m/s^2], likewise.
  void accelerations(std::span<const double> t_s, std::span<double> a_m_s2) const;
  /// Time at which x first reaches x_m [s]; +inf if never.
  double time_at(double x_m) const;
  /// t_s[i] = time_at(x_m[i]) [s] for a block of non-decreasing positions [m] (same sizes, else
  /// InputError; may alias), bit-identical to time_at(), a table's knots found by one walk, not a
  /// search per position (simulate's stepping at the samples).
  void times_at(std::span<const double> x_m, std::span<double> t_s) const;
  /// The times [s] where the motion's pieces join (a table's or trapezoid's knots, where the
  /// acceleration may jump; a jerk-limited or logged motion's knots), increasing; empty for a motion of
  /// one piece. Valid while the motion lives.
  std::span<const double> knot_times() const;
  double max_velocity() const;             ///< largest v over the motion [m/s]
  std::string description() const;
  /// True for the piecewise-constant-acceleration table (plan) motion.
  bool is_table() const;
  /// The stretches where the acceleration is zero, increasing and disjoint (a trapezoid's cruise, a
  /// table's knot intervals with v_i = v_{i+1}, merged where they join, the uniform motion's whole
  /// time): simulate's steps at the samples read their input straight from the profile there. Empty
  /// where the motion does not say (a jerk-limited or logged motion).
  std::vector<ConstantVelocityRun> constant_velocity_runs() const;

 private:
  std::shared_ptr<const detail::MotionModel> model_;
};

/// Uniform velocity v [m/s] from t = 0.
[[nodiscard]] Motion uniform_motion(double velocity_m_s);
/// From rest at constant acceleration a [m/s^2] up to v [m/s], then uniform (paper Eq. 8: x = a t^2/2).
[[nodiscard]] Motion accel_motion(double acceleration_m_s2, double velocity_m_s);
/// Trapezoid over length L [m]: accelerate at a from rest to v, cruise, decelerate at a to rest at L.
/// If L is too short to reach v, a triangle with the peak velocity sqrt(a L).
[[nodiscard]] Motion trapezoid_motion(double velocity_m_s, double acceleration_m_s2, double length_m);
/// Jerk-limited trapezoid (S-curve) over length L [m]: from rest with jerk J [m/s^3] up to the
/// acceleration a [m/s^2], to the velocity v [m/s], cruise, and the mirror image down to rest at L
/// (x cubic in t on each of up to 7 pieces). If v is not reachable within a at jerk J the
/// acceleration peaks lower; if L is too short for v, the largest velocity that fits is used.
[[nodiscard]] Motion scurve_motion(double velocity_m_s, double acceleration_m_s2, double jerk_m_s3, double length_m);
/// Velocity table v_i [m/s] at positions x_i [m] (x_0 = 0, strictly increasing); between knots v^2 is
/// linear in x (constant acceleration), the planner's convention. v_i >= 0; only v_0 and the last
/// may be 0.
[[nodiscard]] Motion table_motion(std::vector<double> x_m, std::vector<double> v_m_s);

/// A logged motion: times t_i [s] and positions x_i [m] (as many; t strictly increasing, x
/// non-decreasing, at least 2 rows), shifted so that the first row is t = 0, x = 0. x(t) is the
/// monotone cubic Hermite interpolant of the samples with slopes from the three-point quadratic fit
/// (exact for a uniform or constant-acceleration motion); v and a are its derivatives (src/motion.cpp
/// states the scheme). A time step longer than max_gap_ratio times the median step is a gap. Errors
/// (InputError, parameter = origin) name the row and its values. After the last row the motion rests.
[[nodiscard]] Motion log_motion(std::vector<double> t_s, std::vector<double> x_m, const std::string& origin = "motion log",
                  double max_gap_ratio = 10);
/// Loads a logged motion from CSV with columns t and x (units in the header, e.g. t_s,x_mm or t_ms,x_um).
[[nodiscard]] Motion load_motion_log_csv(const std::string& path, double max_gap_ratio = 10);

/// Parses a motion spec:
///   uniform:velocity=30mm/s
///   accel:acceleration=200mm/s^2,velocity=60mm/s
///   trapezoid:velocity=60mm/s,acceleration=200mm/s^2   (length taken from the scan length)
///   scurve:velocity=60mm/s,acceleration=200mm/s^2,jerk=5m/s^3   (jerk-limited trapezoid, same length)
///   plan:FILE.csv                                       (a plan written by `scanbound plan -o`)
///   log:FILE.csv                                        (a logged motion, columns t and x: log_motion)
[[nodiscard]] Motion parse_motion_spec(const std::string& spec, double length_m);
/// Loads a velocity table from CSV with columns x and v (units in the header, e.g. x_mm,v_mm_s).
[[nodiscard]] Motion load_motion_table_csv(const std::string& path);

}  // namespace scanbound

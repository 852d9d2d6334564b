#pragma once
// Quantities with units, parsed at the edges of the program. Inside scanbound everything is SI:
// m, s, m/s, m/s^2, rad/s (angular frequency), Hz only where a name says _hz.
#include <string>
#include <string_view>
#include <utility>

namespace scanbound {

enum class Quantity {
  length,                ///< m      (nm, um, µm, mm, cm, m)
  velocity,              ///< m/s    (um/s, mm/s, cm/s, m/s, mm/min, cm/min, m/min)
  acceleration,          ///< m/s^2  (um/s^2, mm/s^2, cm/s^2, m/s^2, g)
  jerk,                  ///< m/s^3  (mm/s^3, cm/s^3, m/s^3)
  frequency,             ///< Hz     (Hz, kHz, MHz, rad/s -> converted to Hz)
  time,                  ///< s      (s, ms, us, µs, ns, min)
  inertia,               ///< kg*m^2 (kg*m^2, g*mm^2, kg*mm^2; also the paper's "N*m^2"? no: rejected)
  rotational_stiffness,  ///< N*m/rad (N*m/rad, N*mm/rad)
  linear_stiffness,      ///< N/m    (N/m, N/mm, N/um)
  rotational_damping,    ///< N*m*s/rad (N*m*s/rad, N*mm*s/rad)
  angle,                 ///< rad    (rad, deg, mrad)
  angular_velocity,      ///< rad/s  (rad/s, rpm, rev/s, deg/s): a rotation's speed (roundness.hpp)
  angular_acceleration,  ///< rad/s^2 (rad/s^2, rpm/s, rev/s^2, deg/s^2): a rotation's run-up
  force,                 ///< N      (uN, mN, N)
};

/// Name of the quantity for messages ("length").
[[nodiscard]] const char* quantity_name(Quantity q);
/// The units accepted for q, for messages ("nm, um, µm, mm, cm, m").
[[nodiscard]] std::string accepted_units(Quantity q);

/// Parses "80um", "2 mm", "30mm/s", "1.5e-3 m", "160Hz", "1005 rad/s" into SI (Hz for frequency).
/// A bare number, an unknown unit, NaN or inf throws InputError naming `parameter`.
[[nodiscard]] double parse_quantity(std::string_view text, Quantity q, std::string_view parameter);

/// Parses a range "2mm/s:600mm/s" into (low, high) in SI; requires low < high (both > 0 if positive_only).
[[nodiscard]] std::pair<double, double> parse_range(std::string_view text, Quantity q, std::string_view parameter,
                                      bool positive_only = true);

/// Converts a value given in `unit` to SI for quantity q ("um" -> 1e-6 for length). Throws InputError
/// (parameter named) if the unit does not belong to q.
[[nodiscard]] double unit_factor(std::string_view unit, Quantity q, std::string_view parameter);

/// True if `unit` (any spelling unit_factor takes) is a unit of some quantity, or one of the units that
/// only files carry: "1" (a count), "m2/Hz" and its kin (a power spectral density), "1/s".
[[nodiscard]] bool is_known_unit(std::string_view unit);

/// Human-readable formatting with a unit chosen for the magnitude ("0.3 µm", "48.1 mm/s").
[[nodiscard]] std::string format_quantity(double value_si, Quantity q, int significant = 4);

/// Checks that value_si is a finite q > 0. Otherwise throws InputError naming `parameter`, the value
/// with its unit and the rule ("velocity '-30 mm/s' must be a velocity > 0"); `note` says why, if given.
void require_positive(double value_si, Quantity q, std::string_view parameter, std::string_view note = {});

/// Parses a plain finite number (no unit) for a dimensionless parameter; throws InputError.
[[nodiscard]] double parse_number(std::string_view text, std::string_view parameter);

}  // namespace scanbound

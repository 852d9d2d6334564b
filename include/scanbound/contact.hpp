#pragma once
// Stylus lift-off (docs/liftoff.md). The tip is pressed on the surface by the static measuring force
// F0 through a contact of stiffness k = F0 / delta0 (delta0 the preload deflection). In surface units,
// u the stylus' indicated height and e = u - z:
//   contact (e < delta0):  u'' = w_n^2 (z - u) - 2 xi w_n u'      (the project's H(s), unchanged)
//   flight  (e >= delta0): u'' = -w_n^2 delta0 - 2 xi w_n u'      (only the preload, no contact force)
//   contact force F = F0 (1 - e / delta0) in contact, 0 in flight.
// Steady state on z = A sin(2 pi x / l) at velocity v: F_min = F0 (1 - A |H(j w) - 1| / delta0), w = 2 pi v / l.
#include <optional>
#include <string>
#include <vector>

#include "scanbound/finite.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace scanbound {

/// The contact's static load: F0 and delta0.
struct ContactModel {
  double measuring_force_n = 0;      ///< F0 [N], > 0
  double preload_deflection_m = 0;   ///< delta0 = F0 / k [m], > 0
};
/// From the probe: F0 = Probe::measuring_force_n; delta0 = Probe::preload_deflection_m, else F0 / k_s
/// of a physical probe. InputError naming probe.measuring_force or probe.preload_deflection otherwise.
[[nodiscard]] ContactModel contact_model(const Probe& p);

/// Steady-state minimum contact force on z = A sin(2 pi x/l) at velocity v: F0 (1 - A|H(jw) - 1|/delta0)
/// [N] (negative: the steady state would need a pulling force, i.e. the tip lifts off).
[[nodiscard]] double steady_min_contact_force(const Probe& p, const ContactModel& c, double amplitude_m,
                                              double spacing_m, double velocity_m_s);
/// Position within the period [0, l) where that minimum occurs in the steady state [m]: where
/// e = A|H - 1| sin(w t + arg(H - 1)) peaks, x = l (1/4 - arg(H - 1)/(2 pi)) mod l.
[[nodiscard]] double steady_min_force_position(const Probe& p, double spacing_m, double velocity_m_s);

enum class LiftoffStatus {
  ok,     ///< velocity_m_s is the lowest velocity at which the steady contact force reaches zero
  never,  ///< A|H - 1| < delta0 at every velocity: this sine never lifts the stylus off in the steady state
};
[[nodiscard]] const char* to_string(LiftoffStatus s);  // "ok", "never"

struct LiftoffVelocity {
  LiftoffStatus status = LiftoffStatus::ok;
  double velocity_m_s = 0;  ///< lift-off velocity [m/s]; inf when never
};
/// Closed form: the smallest positive root q = (w/w_n)^2 of (1 - c^2) q^2 + (4 xi^2 (1 - c^2) + 2 c^2) q - c^2 = 0,
/// c = delta0/A (|H - 1|^2 = (q^2 + 4 xi^2 q)/((1 - q)^2 + 4 xi^2 q) = c^2), v = sqrt(q) w_n l/(2 pi).
[[nodiscard]] LiftoffVelocity liftoff_velocity(const Probe& p, const ContactModel& c, double amplitude_m,
                                               double spacing_m);

struct ContactOptions {
  std::optional<double> length_m;     ///< scan length [m], > 0; none = the surface's natural length
  std::optional<double> time_step_s;  ///< dt [s], > 0; none = choose_time_step (simulate.hpp)
  bool keep_series = true;            ///< keep t, x, z, u, force
  std::size_t max_samples = 20'000'000;  ///< refuse larger runs (InputError naming time_step_s)
};

/// One interval of free flight (the tip off the surface).
struct FlightInterval {
  double start_s = 0;       ///< lift-off time [s]
  double end_s = 0;         ///< landing time [s] (the scan's end if it has not landed)
  double start_position_m = 0;  ///< x at lift-off [m]
  double end_position_m = 0;    ///< x at landing [m]
  double max_gap_m = 0;     ///< max height of the tip above the surface, e - delta0 [m]
  bool landed = true;       ///< false if the scan ended in flight
};

enum class ContactStatus {
  in_contact,  ///< the tip stayed on the surface: min_contact_force_n > 0
  lifted_off,  ///< the tip left the surface (flights lists where): the readings there are not the surface
};
[[nodiscard]] const char* to_string(ContactStatus s);  // "in_contact", "lifted_off"

struct ContactSeries {
  std::vector<double> t;      ///< time [s]
  std::vector<double> x;      ///< position [m]
  std::vector<double> z;      ///< surface height [m]
  std::vector<double> u;      ///< stylus (indicated) height [m]
  std::vector<double> force;  ///< contact force [N] (0 in flight)
};

struct ContactResult {
  ContactStatus status = ContactStatus::in_contact;
  double min_contact_force_n = 0;     ///< min F over the scan [N] (0 if it lifted off)
  double min_force_position_m = 0;    ///< x where it occurs (the first lift-off when it lifted off) [m]
  double min_force_time_s = 0;        ///< t where it occurs [s]
  std::vector<FlightInterval> flights;
  double time_step_s = 0;             ///< dt [s]
  ContactSeries series;               ///< empty unless keep_series
};

/// Event-driven simulation with free flight: exact per step in each phase (contact: the FOH
/// discretization of simulate.hpp; flight: the closed form of u'' = -w_n^2 delta0 - 2 xi w_n u'), the
/// switching instants found by bisection on the exact partial-step solution (to 1e-12 of a step).
/// The scalars, every flight's times, positions and gap, and the kept series finite (finite.hpp);
/// simulate_contact checks its result with it (a sine of 1e300 m overflows the contact force).
/// steady_min_contact_force and liftoff_velocity (status ok) check their values the same way.
void require_finite(const FiniteCheck& check, const ContactResult& r);
[[nodiscard]] ContactResult simulate_contact(const Probe& p, const ContactModel& c, const Surface& s, const Motion& m,
                                             const ContactOptions& opt = {});

}  // namespace scanbound

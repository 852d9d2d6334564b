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

/// ---- The lift-off velocity found by simulation (the closed form's independent check) ----

/// How simulated_liftoff_velocity judges one velocity: a scan of the sine simulated by simulate_contact
/// whose velocity ramps up from rest at constant acceleration over ramp_time_constants decay times
/// 1/(xi w_n), then stays at v for settle_time_constants more (the transient decays as e^{-xi w_n t}),
/// then judged_periods periods of the sine; the steady state lifts off when the largest deviation
/// e = u - z over the judged periods reaches delta0 (the force F0 (1 - e/delta0) = 0). The slow ramp
/// matters: started at v from rest, the start-up transient can lift the stylus off below the closed-form
/// velocity, and it then stays on a periodic orbit with flights (it does not return to contact), so a
/// scan from rest would not find the contact steady state's lift-off (docs/liftoff.md).
struct LiftoffSearch {
  double ramp_time_constants = 24;     ///< duration of the ramp from rest to v in decay times [1], >= 0
  double settle_time_constants = 12;   ///< decay times at v before judging [1], > 0
  double judged_periods = 3;           ///< sine periods judged [1], >= 1
  double steps_per_period = 200;       ///< time steps per period of the sine or of the probe, the shorter [1], >= 20
  double relative_tolerance = 1e-4;    ///< bisection ends when the bracket is narrower than this fraction of it [1], > 0
};

enum class SimulatedLiftoffStatus {
  ok,             ///< velocity_m_s is where the simulated steady state starts to lift off
  not_bracketed,  ///< the low end already lifts off or the high end stays in contact: no crossing found
};
[[nodiscard]] const char* to_string(SimulatedLiftoffStatus s);  // "ok", "not_bracketed"

struct SimulatedLiftoff {
  SimulatedLiftoffStatus status = SimulatedLiftoffStatus::ok;
  double velocity_m_s = 0;              ///< lift-off velocity by simulation [m/s]; NaN when not bracketed
  std::size_t simulations = 0;          ///< scans simulated [1]
};
/// Simulated steady-state largest deviation max e = max(u - z) over the judged periods of a uniform scan
/// at velocity_m_s from rest (see LiftoffSearch) [m]; >= delta0 means the steady state lifts off.
[[nodiscard]] double simulated_steady_max_deviation(const Probe& p, const ContactModel& c, double amplitude_m,
                                                    double spacing_m, double velocity_m_s, const LiftoffSearch& search = {});
/// The lift-off velocity by bisection on the simulated steady state between low_m_s (must stay in
/// contact) and high_m_s (must lift off): no closed form used. Status not_bracketed otherwise.
[[nodiscard]] SimulatedLiftoff simulated_liftoff_velocity(const Probe& p, const ContactModel& c, double amplitude_m,
                                                          double spacing_m, double low_m_s, double high_m_s,
                                                          const LiftoffSearch& search = {});

/// One amplitude of a lift-off sweep: the closed form and, where it exists, the simulated check.
struct LiftoffSweepPoint {
  double amplitude_m = 0;               ///< sine semi-amplitude A [m]
  LiftoffVelocity closed_form;          ///< liftoff_velocity
  SimulatedLiftoff simulated;           ///< simulated_liftoff_velocity on [0.8, 1.25] x the closed form (not_bracketed when never)
};
/// The lift-off velocity against amplitude on a sine of spacing l: closed form and simulated for each A.
[[nodiscard]] std::vector<LiftoffSweepPoint> liftoff_sweep(const Probe& p, const ContactModel& c,
                                                           const std::vector<double>& amplitudes_m, double spacing_m,
                                                           const LiftoffSearch& search = {});

}  // namespace scanbound

#pragma once
// Closed profiles (roundness, ISO 12181): radius r(theta) [m] against angle theta [rad] over one
// revolution, scanned by a probe while the part rotates (docs/roundness.md).
//
//   least-squares circle (linearised, the limacon of ISO 12181-1 / ISO 4291):
//       r(theta) ~ R + a cos(theta) + b sin(theta),  centre (a, b), radius R
//   RONt = max(r - r_ref) - min(r - r_ref),  r_ref(theta) = R + a cos(theta) + b sin(theta)
//   closed-profile Gaussian filter (ISO 12181-2, ISO 16610-21 on the circle): harmonic k passes with
//       a_k = exp(-pi (alpha k / UPR_c)^2),  alpha = sqrt(ln 2 / pi)   (a = 1/2 at k = UPR_c)
//   the probe on a rotation at constant speed Omega [rad/s], in periodic steady state:
//       indicated harmonic k = H(j k Omega) * true harmonic k
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "scanbound/finite.hpp"
#include "scanbound/probe.hpp"

namespace scanbound {

/// One harmonic of a closed profile: r(theta) contains A cos(k theta + phi).
struct Harmonic {
  int upr = 0;              ///< k, undulations per revolution [1], >= 1
  double amplitude_m = 0;   ///< A, semi-amplitude [m], >= 0
  double phase_rad = 0;     ///< phi [rad]
};

/// A closed profile: samples (theta_i, r_i) over one revolution. theta strictly increasing, the span
/// theta_last - theta_0 < 2 pi, and the gap that closes the circle (theta_0 + 2 pi - theta_last) no
/// wider than twice the widest step between samples (else the profile does not go round: InputError).
struct ClosedProfile {
  std::vector<double> theta_rad;     ///< angles [rad]
  std::vector<double> r_m;           ///< radius at each angle [m]
  double nominal_radius_m = 0;       ///< R_0 [m]: the spec's radius, or the mean radius of a measured profile
  /// For a profile made from harmonics, r(theta) = R_0 + sum A cos(k theta + phi) exactly (the samples
  /// are that function on a uniform grid); empty for a measured profile (linear between its samples).
  std::vector<Harmonic> harmonics;
  std::string description;           ///< free text for outputs
};

/// A measured closed profile from samples (angles [rad], radii [m]); checks closure (see ClosedProfile).
/// A last sample at theta_0 + 2 pi (the start repeated) is dropped. InputError names `origin`.
[[nodiscard]] ClosedProfile closed_profile(std::vector<double> theta_rad, std::vector<double> r_m,
                                           std::string description = "closed profile",
                                           const std::string& origin = "ClosedProfile");
/// r(theta) = R_0 + sum A_k cos(k theta + phi_k) on `samples` uniform angles (0 = automatic: a power
/// of 2, at least 8192 and 128 per undulation of the highest harmonic).
[[nodiscard]] ClosedProfile harmonic_profile(double nominal_radius_m, std::vector<Harmonic> harmonics,
                                             std::size_t samples = 0);
/// CSV with a theta and an r (or r_true) column, units in the header (theta_deg,r_um or theta_rad,r_m, ...).
[[nodiscard]] ClosedProfile load_closed_profile_csv(const std::string& path);
/// How an X3P profile's CX axis is read as the angle of a closed profile.
enum class X3PAngleUnit { rad, deg };
/// A closed profile from an X3P profile file (docs/roundness.md "X3P"). ISO 25178-72 has no polar axis,
/// so the file is read as: a PRF whose CX positions are the angle theta (in angle_unit: rad or deg;
/// not given: recognised when its N points at increment d cover one revolution, N d = 2 pi (rad) or
/// N d = 360 (deg) within one increment d) and whose z is the radius deviation r - R_0 [m], with
/// r = nominal_radius_m + z. InputError (parameter = path, angle_unit or nominal_radius_m): not a PRF
/// (SUR, PCL), missing points, CX not recognisable as one revolution without angle_unit, nominal
/// radius not > 0, and closed_profile's closure checks.
[[nodiscard]] ClosedProfile load_closed_profile_x3p(const std::string& path, double nominal_radius_m,
                                                    std::optional<X3PAngleUnit> angle_unit = std::nullopt);
/// True for "roundness:..." and for a .csv file whose header has a column named theta.
[[nodiscard]] bool is_closed_profile_spec(const std::string& spec);
/// Parses a closed-profile spec:
///   roundness:radius=10mm,harmonics=2:1um/15:0.5um/50:0.2um   (K:AMPLITUDE[@PHASE], e.g. 3:1um@90deg)
///   FILE.csv                                                   (load_closed_profile_csv)
[[nodiscard]] ClosedProfile parse_closed_profile_spec(const std::string& spec);

/// A rotation of the part: the probe sees r(theta(t)). From rest at acceleration alpha up to Omega,
/// or at Omega from t = 0 (the probe in equilibrium with r(theta(0)) at rest either way).
struct Rotation {
  double speed_rad_s = 0;                      ///< Omega [rad/s], > 0 (n = Omega / 2 pi rev/s)
  std::optional<double> acceleration_rad_s2;   ///< alpha [rad/s^2], > 0; none = at speed from t = 0
};
/// Parses rotation:speed=30rpm[,acceleration=10rad/s^2] or rotation:velocity=30mm/s[,acceleration=..]
/// (tangential velocity v = Omega R and, for an acceleration with linear units, a = alpha R, at the
/// radius R [m] given).
[[nodiscard]] Rotation parse_rotation_spec(const std::string& spec, double radius_m);

/// The least-squares circle.
struct LeastSquaresCircle {
  double centre_x_m = 0;   ///< a [m], in the frame theta = 0 along x
  double centre_y_m = 0;   ///< b [m]
  double radius_m = 0;     ///< R [m]
};
/// The linearised least-squares circle of the samples: (R, a, b) minimising
/// sum_i (r_i - R - a cos theta_i - b sin theta_i)^2 (each sample weighted equally). InputError for
/// fewer than 3 samples or sizes that differ.
[[nodiscard]] LeastSquaresCircle least_squares_circle(const std::vector<double>& theta_rad, const std::vector<double>& r_m);
[[nodiscard]] LeastSquaresCircle least_squares_circle(const ClosedProfile& p);
/// RONt [m]: peak-to-valley of the samples about their least-squares circle.
[[nodiscard]] double ront(const ClosedProfile& p);

/// The cutoffs ISO 12181-2 lists [UPR]: 15, 50, 150, 500.
[[nodiscard]] const std::vector<int>& roundness_filter_cutoffs();
/// Transmission a_k = exp(-pi (alpha k / UPR_c)^2), alpha = sqrt(ln 2 / pi), of harmonic k [1].
[[nodiscard]] double roundness_transmission(double upr, double cutoff_upr);
/// The profile on a uniform grid (as is when it is one already, else linear between its samples, periodic,
/// on a power-of-2 grid of at least 8 points per sample and 4096), filtered by the closed-profile Gaussian
/// filter at `cutoff_upr` (one of roundness_filter_cutoffs(), else InputError naming cutoff_upr).
[[nodiscard]] ClosedProfile filter_closed_profile(const ClosedProfile& p, int cutoff_upr);
/// The uniform grid the analysis works on (see filter_closed_profile); a harmonic profile is its own.
[[nodiscard]] ClosedProfile uniform_closed_profile(const ClosedProfile& p);

/// The periodic steady state of the probe on a rotation at constant speed: harmonic k of the profile
/// (on its uniform grid) times H(j k Omega). The indicated radius is in surface units (K0 divided out).
[[nodiscard]] ClosedProfile indicated_steady_state(const Probe& probe, const ClosedProfile& p, double speed_rad_s);

/// Time for the probe's transient to decay to 1e-6 of its start [s]: ln(1e6)/sigma with sigma the
/// slowest pole's decay rate (xi w_n for xi < 1, w_n (xi - sqrt(xi^2 - 1)) otherwise).
[[nodiscard]] double settling_time(const Probe& probe);

/// What the probe indicates when the part rotates with `rotation`: simulated exactly (simulate.hpp) on
/// the arc length s = R_0 theta (a periodic surface of period 2 pi R_0, height r - R_0, motion of
/// tangential velocity R_0 Omega), for the run-up (Omega / alpha) plus settling_time plus one
/// revolution; returns the last whole revolution as a closed profile (theta = s / R_0 mod 2 pi).
struct SimulatedRevolution {
  ClosedProfile indicated;   ///< the indicated profile of the last revolution (r in m)
  double run_up_s = 0;       ///< time to reach speed [s] (0 without acceleration)
  double settling_s = 0;     ///< settling_time(probe) [s]
  double duration_s = 0;     ///< simulated time [s]
  double revolutions = 0;    ///< revolutions simulated [1]
  double time_step_s = 0;    ///< dt [s]
};
[[nodiscard]] SimulatedRevolution simulate_rotation(const Probe& probe, const ClosedProfile& p, const Rotation& rotation);

/// Roundness of one profile, unfiltered and (when a filter is given) filtered.
struct RoundnessFigures {
  LeastSquaresCircle circle;         ///< of the unfiltered profile
  double ront_m = 0;                 ///< RONt of the unfiltered profile [m]
  std::optional<double> ront_filtered_m;  ///< RONt after the filter [m]; none without a filter
  /// RONt that the comparison uses [m]: filtered when a filter is given, else unfiltered.
  double ront_used_m() const { return ront_filtered_m ? *ront_filtered_m : ront_m; }
};

struct RoundnessInput {
  Rotation rotation;                 ///< the part's rotation
  std::optional<int> filter_upr;     ///< Gaussian cutoff [UPR], one of roundness_filter_cutoffs(); none = unfiltered
  bool simulate = true;              ///< also simulate the rotation (run-up and transient included)
};

struct RoundnessResult {
  RoundnessFigures true_profile;           ///< the profile as it is
  RoundnessFigures indicated;              ///< periodic steady state (closed form)
  std::optional<RoundnessFigures> simulated;  ///< last revolution of the simulation (RoundnessInput.simulate)
  double dynamic_error_m = 0;              ///< indicated.ront_used_m() - true_profile.ront_used_m() [m]
  std::optional<double> simulated_dynamic_error_m;  ///< simulated.ront_used_m() - true_profile.ront_used_m() [m]
  std::optional<SimulatedRevolution> simulation;    ///< the simulation's figures and indicated profile
  double speed_rad_s = 0;                  ///< Omega [rad/s]
  double tangential_velocity_m_s = 0;      ///< Omega R_0 [m/s]
  ClosedProfile true_grid;                 ///< the true profile on the analysis grid [m]
  ClosedProfile indicated_grid;            ///< the steady-state indicated profile on that grid [m]
};
/// The circles, RONt values and dynamic errors (the filtered ones and the simulation's when present),
/// the speeds, the simulation's figures and both grids' radii finite (finite.hpp); analyse_roundness
/// checks its result with it.
void require_finite(const FiniteCheck& check, const RoundnessResult& r);
/// Checks the input (InputError naming RoundnessInput.<field>) and analyses the profile.
[[nodiscard]] RoundnessResult analyse_roundness(const Probe& probe, const ClosedProfile& p, const RoundnessInput& in);

/// Plan for a closed profile: the fastest speed whose |RONt_indicated - RONt_true| (after the filter)
/// stays within the tolerance at every speed up to it, in periodic steady state (closed form, found by
/// a log-spaced scan and bisection of the first crossing), then verified by simulate_rotation with the
/// run-up at the given acceleration (the speed lowered by 0.2 % until the simulation agrees, at most 50 times).
struct ClosedPlanInput {
  double tolerance_m = 0;                    ///< bound on |RONt_indicated - RONt_true| [m], > 0
  double max_speed_rad_s = 0;                ///< the machine's fastest speed [rad/s], > 0
  std::optional<double> acceleration_rad_s2; ///< run-up acceleration [rad/s^2], > 0; none = at speed from t = 0
  std::optional<int> filter_upr;             ///< Gaussian cutoff [UPR]; none = unfiltered
};
enum class ClosedPlanStatus {
  ok,            ///< speed_rad_s found and verified by simulation
  infeasible,    ///< even at 1e-6 of the fastest speed the error exceeds the tolerance: loosen it
  not_verified,  ///< the simulation exceeds the tolerance at every speed tried: loosen the tolerance
};
[[nodiscard]] const char* to_string(ClosedPlanStatus s);
struct ClosedPlanResult {
  ClosedPlanStatus status = ClosedPlanStatus::ok;
  std::string message;                      ///< what was found, or what to do next
  double speed_rad_s = 0;                   ///< the planned speed [rad/s]
  bool limited_by_max_speed = false;        ///< true: the tolerance holds up to max_speed_rad_s
  double ront_true_m = 0;                   ///< RONt of the true profile (after the filter) [m]
  double dynamic_error_m = 0;               ///< steady-state RONt_indicated - RONt_true at the speed [m]
  double simulated_dynamic_error_m = 0;     ///< the same from the simulation with the run-up [m]
  double run_up_s = 0;                      ///< time to reach the speed [s]
  double run_up_revolutions = 0;            ///< revolutions turned while reaching it [1]
  double settling_s = 0;                    ///< settling_time [s]
  double scan_time_s = 0;                   ///< run-up + settling + one revolution [s]
};
/// Every number finite (an infeasible plan's speed and times are 0); plan_closed_profile checks its result with it.
void require_finite(const FiniteCheck& check, const ClosedPlanResult& r);
[[nodiscard]] ClosedPlanResult plan_closed_profile(const Probe& probe, const ClosedProfile& p, const ClosedPlanInput& in);

}  // namespace scanbound

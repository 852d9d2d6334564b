#pragma once
// The ISO 10360-5 scanning test on a reference sphere, predicted (docs/sphere.md): the probe scans the
// sphere along circles at a velocity, each path simulated exactly (simulate.hpp) with the sphere's form
// error and the inertial input of the curved path as the surface it meets; the indicated points are fitted
// with the least-squares sphere, giving the form range T, the size error and the test time tau.
//
// The inertial input: the probe housing moves on a circle, so it accelerates towards the centre of
// curvature; along the sphere's normal that is a_n = v^2/R_c (Meusnier: every curve on a sphere of radius
// R_c has normal curvature 1/R_c). In the housing's frame the stylus mass feels the d'Alembert force
// +m a_n outwards, the direction a higher surface deflects it:
//   z_m'' + 2 xi w_n z_m' + w_n^2 z_m = w_n^2 (z + g a_n / w_n^2),
// so the probe indicates the radius larger by g a_n / w_n^2 in steady state (g = inertial_gain, 1 for
// the modal model whose coordinate is the tip's). It enters the simulation as a surface offset.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "scanbound/finite.hpp"
#include "scanbound/probe.hpp"

namespace scanbound {

/// One lobing harmonic of the sphere's form error, a sectoral spherical harmonic of degree k:
///   delta_r(u) = A Re[e^{i phase} (u_x + i u_y)^k]   (u the unit direction from the sphere's centre),
/// which is A cos(k theta + phase) around the equator, (rho/R)^k times that around a parallel of
/// radius rho, and A cos^k(theta) (times Re e^{i phase} i^k on the y-z meridian) along a meridian.
struct LobingHarmonic {
  int order = 3;             ///< k [1], >= 1 (k = 1 only moves the centre: the fit removes it)
  double amplitude_m = 0;    ///< A, semi-amplitude on the equator [m], finite
  double phase_rad = 0;      ///< phase [rad]
};

/// A scan path: the circle p(theta) = h n + rho (cos theta e1 + sin theta e2) on the sphere, with
/// n = e1 x e2 and rho = sqrt(R^2 - h^2), scanned from theta = 0 over span_rad. The run-up (from rest
/// at the acceleration) is the arc before theta = 0 on the same circle.
struct SpherePath {
  std::string name;                         ///< free text, e.g. "equator"
  std::array<double, 3> start_direction{1, 0, 0};  ///< e1 [1], unit vector
  std::array<double, 3> scan_direction{0, 1, 0};   ///< e2 [1], unit vector orthogonal to e1
  double height_m = 0;                      ///< h, offset of the circle's plane from the centre along n [m], |h| < R
  double span_rad = 6.283185307179586;      ///< scanned angle [rad], in (0, 2 pi]
};

/// The four ISO 10360-5 paths for a sphere of radius R (z up, the stem below): the equator (z = 0,
/// full circle), a parallel 8 mm above it (full circle of radius sqrt(R^2 - (8 mm)^2)), and two
/// orthogonal meridians over the pole, each a half circle from the equator to the equator (x-z plane
/// from +x, y-z plane from +y).
[[nodiscard]] std::vector<SpherePath> iso10360_5_paths();

struct SphereTestInput {
  double sphere_diameter_m = 25e-3;        ///< nominal (calibrated) diameter 2R [m], > 0
  double velocity_m_s = 0.1;               ///< scanning velocity v along each path [m/s], > 0
  /// Run-up acceleration along the path [m/s^2], > 0: each path starts from rest and accelerates to v
  /// over the arc before the scanned one (v^2/(2a) long), then scans it at v. None = every path is
  /// scanned at v from its start, the probe in equilibrium with the surface there.
  std::optional<double> acceleration_m_s2;
  std::vector<LobingHarmonic> lobing;      ///< the sphere's form error (none = a perfect sphere)
  std::vector<SpherePath> paths = iso10360_5_paths();  ///< at least one; the fit needs points off one circle
  double inertial_gain = 1;                ///< g [1], >= 0: the inertial offset is g a_n / w_n^2 (docs/sphere.md)
  std::optional<double> time_step_s;       ///< simulation step [s], > 0; none = choose_time_step's
  bool keep_points = false;                ///< keep the indicated points in the result
};

struct SpherePathResult {
  std::string name;                  ///< the path's name
  double circle_radius_m = 0;        ///< rho [m]
  double scanned_length_m = 0;       ///< rho span [m]
  double run_up_length_m = 0;        ///< v^2/(2a), 0 without a run-up [m]
  double time_s = 0;                 ///< run-up time v/a plus scan time rho span / v [s]
  double normal_acceleration_m_s2 = 0;  ///< a_n = v^2/R_c along the sphere's normal [m/s^2]
  double centripetal_acceleration_m_s2 = 0;  ///< v^2/rho_c towards the circle's centre [m/s^2] (the
                                             ///< part in the tangent plane is across the scan: not sensed)
  std::size_t points = 0;            ///< indicated points on the scanned arc
  double min_radial_deviation_m = 0;  ///< min of |p - c| - r_fit over the path's points [m]
  double max_radial_deviation_m = 0;  ///< max of |p - c| - r_fit [m]
  double max_abs_dynamic_deviation_m = 0;  ///< max |z_m - z| on the scanned arc, z including the inertial input [m]
};

struct SphereTestResult {
  double velocity_m_s = 0;           ///< v [m/s]
  std::optional<double> acceleration_m_s2;  ///< run-up acceleration [m/s^2]; none = no run-up
  double sphere_diameter_m = 0;      ///< nominal diameter [m]
  double tip_radius_m = 0;           ///< stylus tip radius (the probe's, else 0) [m]
  double inertial_offset_m = 0;      ///< closed form g v^2 / (R_c w_n^2), R_c = R + r_tip [m]
  std::array<double, 3> centre_m{};  ///< least-squares centre [m]
  double fitted_diameter_m = 0;      ///< 2 r_fit [m]
  double size_error_m = 0;           ///< fitted diameter - nominal diameter [m] (ISO 10360-5's size error)
  double radius_error_m = 0;         ///< r_fit - R [m] (half the size error)
  double form_range_m = 0;           ///< T = max - min of |p - c| over all points [m]
  double time_s = 0;                 ///< tau: sum of the paths' times (run-ups included; moves between paths not) [s]
  double time_step_s = 0;            ///< simulation step used [s]
  std::size_t points = 0;            ///< points in the fit
  std::vector<SpherePathResult> paths;
  std::vector<std::array<double, 3>> indicated_points_m;  ///< only with keep_points [m]
};

/// Every number of the test, its paths and its kept points finite (acceleration_m_s2 when given);
/// sphere_test checks its result with it (finite.hpp).
void require_finite(const FiniteCheck& check, const SphereTestResult& r);
/// Validates the input (InputError naming SphereTestInput.<field>).
void validate(const SphereTestInput& in);
/// Predicts the test: simulates every path (simulate()), fits the least-squares sphere to all indicated
/// points, reports T, the size error and tau.
[[nodiscard]] SphereTestResult sphere_test(const Probe& p, const SphereTestInput& in);
/// The test at each velocity (in.velocity_m_s is replaced).
[[nodiscard]] std::vector<SphereTestResult> sphere_test_sweep(const Probe& p, const SphereTestInput& in,
                                                              const std::vector<double>& velocities_m_s);

/// The plan of the sphere test: the fastest tau with T <= MPE.
struct SpherePlanInput {
  double mpe_m = 1e-6;                 ///< maximum permissible form range T [m], > 0
  double max_velocity_m_s = 0.5;       ///< the machine's velocity limit [m/s], > 0
  double min_velocity_m_s = 1e-3;      ///< lowest velocity tried [m/s], in (0, max_velocity_m_s)
  int grid_points = 12;                ///< log-spaced velocities searched for the first crossing [1], >= 2
  int bisection_steps = 20;            ///< halvings of the bracket after it [1], >= 1
};
enum class SpherePlanStatus {
  ok,          ///< velocity_m_s gives the fastest tau found with T <= MPE (binding says what limits it)
  infeasible,  ///< T > MPE even at min_velocity_m_s: the sphere's form (or the probe) exceeds the MPE;
               ///< lower the velocity floor or raise the MPE
};
[[nodiscard]] const char* to_string(SpherePlanStatus s);  // "ok", "infeasible"
struct SpherePlanResult {
  SpherePlanStatus status = SpherePlanStatus::ok;
  std::string message;
  std::string binding;                 ///< "mpe", "max_velocity" (the machine's, or the largest whose run-up fits
                                       ///< the partial paths: message_note says so) or "run_up" (tau's minimum over v)
  std::string message_note;            ///< why the velocity limit is lower than max_velocity_m_s, if it is
  double velocity_m_s = 0;             ///< the planned velocity [m/s]
  double allowable_velocity_m_s = 0;   ///< largest velocity found with T <= MPE (bisection bracket's low end) [m/s]
  double time_optimal_velocity_m_s = 0;  ///< sqrt(a L / n), where tau(v) = n v/a + L/v is least; inf without a run-up [m/s]
  int evaluations = 0;                 ///< simulated tests
  SphereTestResult test;               ///< the test at velocity_m_s (T <= MPE verified by it when ok)
};
/// velocity_m_s, allowable_velocity_m_s, time_optimal_velocity_m_s (inf by design without a run-up, null
/// in JSON) and the test finite; plan_sphere_test checks its result with it.
void require_finite(const FiniteCheck& check, const SpherePlanResult& r);
/// The velocity limit is max_velocity_m_s, lowered to the largest whose run-up fits every partial path's
/// free arc. Grid of log-spaced velocities from min to that limit, first one with T > MPE, bisection below it; then
/// the velocity is the least of that, the machine limit and the velocity minimising tau (with a run-up
/// tau(v) = sum over paths of v/a + L_p/v). Every T it reports comes from a simulated test.
[[nodiscard]] SpherePlanResult plan_sphere_test(const Probe& p, const SphereTestInput& in, const SpherePlanInput& plan);

}  // namespace scanbound

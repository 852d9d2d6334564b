#pragma once
// The probe: a second-order mass-spring-damper (docs/design.md section 1).
//   J*gamma'' + c*gamma' + k_sp*gamma = F*L_s,  v = L_1*gamma,  F = k_s*z
// A calibrated probe indicates z_m = v/K0, so z_m = H(s) z with
//   H(s) = w_n^2 / (s^2 + 2 xi w_n s + w_n^2),  w_n = sqrt(k_sp/J),  xi = c/(2 sqrt(k_sp J)),
//   K0 = k_s L_s L_1 / k_sp.
#include <array>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace scanbound {

/// Physical parameters of the stylus suspension (paper Eq. 1-3, Table 1).
struct PhysicalParameters {
  double inertia_kg_m2 = 0;            ///< J, equivalent moment of inertia [kg*m^2]
  double damping_n_m_s_rad = 0;        ///< c, viscous damping [N*m*s/rad]
  double stiffness_n_m_rad = 0;        ///< k_sp, rotational stiffness [N*m/rad]
  double stylus_length_m = 0;          ///< L_s, effective stylus length [m]
  double sensor_arm_m = 0;             ///< L_1, sensor monitoring point to centre O [m]
  double contact_stiffness_n_m = 0;    ///< k_s, contact (touch) stiffness [N/m]
};

/// Input for probe_from_physical: give exactly one of damping_n_m_s_rad or damping_ratio, or both
/// when they agree to 1 % (otherwise InputError: contradictory).
struct PhysicalInput {
  double inertia_kg_m2 = 0;            ///< J [kg*m^2]
  std::optional<double> damping_n_m_s_rad;  ///< c [N*m*s/rad]; none = not given
  std::optional<double> damping_ratio;      ///< xi [1]; none = not given
  double stiffness_n_m_rad = 0;        ///< k_sp [N*m/rad]
  double stylus_length_m = 0;          ///< L_s [m]
  double sensor_arm_m = 0;             ///< L_1 [m]
  double contact_stiffness_n_m = 0;    ///< k_s [N/m]
};

/// Force-to-output transfer function b0 / (a2 s^2 + a1 s + a0) (paper Eq. 10), SI coefficients.
struct TransferFunction {
  double b0 = 0;  ///< numerator [m/N or as given]
  double a2 = 0;  ///< s^2 coefficient
  double a1 = 0;  ///< s coefficient
  double a0 = 0;  ///< constant coefficient
};

/// Standard uncertainties filled by identification (NaN where unknown).
struct ProbeUncertainty {
  double natural_frequency_hz = std::numeric_limits<double>::quiet_NaN();  ///< u(f_n) [Hz]
  double damping_ratio = std::numeric_limits<double>::quiet_NaN();         ///< u(xi) [1]
  std::string method;                                                      ///< e.g. "free-decay fit"
};

/// Calibration of a multi-channel recording (probe file table [channels], docs/compare.md): the
/// deflection along the surface normal is d = sum_i c_i s_i + offset, s_i the channel signals.
/// With a 3 x N matrix M (the deflection vector delta = M s, in the probe's x, y, z) and the unit
/// surface normal n, the row is c = n^T M, so d = n . (M s) + offset.
struct ChannelCalibration {
  std::vector<std::string> names;     ///< column names of the channels in a recording, without unit ("B")
  std::string unit;                   ///< the channels' unit as the header writes it ("V", "um"); a length
                                      ///< unit means the signals are taken in m
  std::vector<double> coefficients;   ///< c_i [m per unit of the channel; 1 (m/m) for a length unit]; n^T M
                                      ///< when `matrix` is given
  double offset_m = 0;                ///< offset along the normal [m]
  /// The 3 x N matrix M, rows x, y, z of the deflection vector [m per unit of the channel], when the
  /// probe file gives `coefficients` as three rows; none = a one-row calibration.
  std::optional<std::array<std::vector<double>, 3>> matrix;
  /// The unit surface normal n in the probe's x, y, z [1] (probe file `normal`, normalized; default
  /// [0, 0, 1], the third row), when `matrix` is given.
  std::optional<std::array<double, 3>> normal;
};

struct Probe {
  std::string name;                       ///< preset or file name, free text
  double natural_frequency_rad_s = 0;     ///< w_n [rad/s]
  double damping_ratio = 0;               ///< xi [1], > 0
  double static_gain = 1;                 ///< K0, surface height to sensor output [m/m]
  std::string source = "modal";           ///< "modal", "physical" or "transfer_function"
  std::optional<PhysicalParameters> physical;       ///< when given physically
  std::optional<TransferFunction> transfer_function;  ///< when given as a transfer function
  std::optional<ProbeUncertainty> uncertainty;       ///< when identified
  std::string note;                       ///< provenance, e.g. the paper's fault that concerns a preset
  std::optional<double> tip_radius_m;     ///< stylus tip radius [m] (probe file: tip_radius = "1.5mm"); none =
                                          ///< not given. The planner verifies against the profile's envelope for it
  std::optional<ChannelCalibration> channels;  ///< multi-channel calibration (probe file [channels]); none = one channel
  std::optional<double> measuring_force_n;  ///< static measuring force F0 pressing the tip on the surface [N]
                                            ///< (probe file: measuring_force = "0.1N"); none = not given (contact.hpp)
  std::optional<double> preload_deflection_m;  ///< static compression of the contact, delta0 = F0 / k [m] (probe file:
                                               ///< preload_deflection = "80um"); none = F0 / k_s of a physical probe
};

/// Builds a probe from modal values. Throws InputError outside validate's bounds (below).
[[nodiscard]] Probe probe_from_modal(double natural_frequency_hz, double damping_ratio, double static_gain = 1.0,
                       std::string name = "modal");
/// From physical parameters; derives w_n, xi (or c) and K0.
[[nodiscard]] Probe probe_from_physical(const PhysicalInput& in, std::string name = "physical");
/// From b0 / (a2 s^2 + a1 s + a0): w_n = sqrt(a0/a2), xi = a1/(2 sqrt(a0 a2)). The surface-to-output
/// gain cannot be known without k_s, so static_gain is 1 (indicated height = true height at DC).
[[nodiscard]] Probe probe_from_transfer_function(const TransferFunction& tf, std::string name = "transfer_function");
/// Checks the bounds where the model's double-precision arithmetic holds, throwing InputError (parameter,
/// value, the range) outside them: f_n in [1 mHz, 10 MHz] (the step T_n/100, the sample counts of a scan and
/// w_n^2 dt^2 of the discretization neither overflow nor underflow), xi in [1e-6, 1e3] (the poles
/// -xi w_n +- w_n sqrt(xi^2 - 1) stay finite and distinct: xi = 1e308 made xi^2 infinite and every
/// deviation 0), K0 in [1e-9, 1e9] m/m; every value finite. docs/design.md section 1 states them.
void validate(const Probe& p);

/// Derived quantities (NaN where a quantity does not exist for this damping).
struct ProbeCharacteristics {
  double natural_frequency_hz;            ///< f_n [Hz]
  double angular_natural_frequency_rad_s; ///< w_n [rad/s]
  double damping_ratio;                   ///< xi [1]
  double damped_frequency_hz;             ///< f_d = f_n sqrt(1 - xi^2) [Hz]; NaN for xi >= 1
  double resonance_frequency_hz;          ///< peak of |H|: f_n sqrt(1 - 2 xi^2) [Hz]; NaN for xi >= 1/sqrt 2
  double peak_gain;                       ///< |H| at the peak = 1/(2 xi sqrt(1 - xi^2)) [1]; NaN if none
  double static_gain;                     ///< K0 [m/m]
  double group_delay_s;                   ///< low-frequency group delay tau = 2 xi / w_n [s]
  double quality_factor;                  ///< Q = 1/(2 xi) [1]
};
[[nodiscard]] ProbeCharacteristics characteristics(const Probe& p);

/// Normalised frequency response H(j omega) of indicated to true height [1]; omega in rad/s.
[[nodiscard]] std::complex<double> frequency_response(const Probe& p, double omega_rad_s);
/// Low-frequency group delay tau = 2 xi / w_n [s].
[[nodiscard]] double group_delay(const Probe& p);

/// Built-in presets from the paper (docs/design.md table): "paper-table1", "paper-eq10", "paper-prototype".
[[nodiscard]] std::vector<std::string> builtin_probe_names();
[[nodiscard]] Probe builtin_probe(const std::string& name);  // throws InputError for an unknown name
/// A preset name or a path to a .toml probe file.
[[nodiscard]] Probe resolve_probe(const std::string& name_or_file);

/// Probe files (TOML): exactly one of [modal], [physical], [transfer_function]; optional top-level
/// name and [uncertainty]. See examples/data/probe-*.toml.
[[nodiscard]] Probe load_probe_file(const std::string& path);
[[nodiscard]] Probe parse_probe_toml(const std::string& text, const std::string& origin = "probe file");
[[nodiscard]] std::string probe_to_toml(const Probe& p);
void save_probe_file(const Probe& p, const std::string& path);  // written atomically

}  // namespace scanbound

#pragma once
// One self-contained HTML report (docs/plots.md): what it was made from (scanbound version, date,
// command line, probe with its uncertainty), for a sampled profile its content (amplitude spectrum
// and dominant wavelengths), the velocity-amplitude analysis, acceleration analysis, spectra and the
// scan plan with its baselines, all in one deviation measure. Figures are inline SVG drawn by
// gnuplot; the page loads nothing else (no network, no external file).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scanbound/deviation.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace scanbound {

struct ReportInput {
  Probe probe;
  std::string surface_spec = "paper-arc";  ///< what the plan is made for (as for `plan --surface`); names it on the page
  /// The surface of surface_spec, already loaded (a caller that reads FILE.x3p with a row, column or
  /// gap options); none = parse_surface_spec(surface_spec).
  std::optional<Surface> surface;
  double tolerance_m = 0.08e-6;            ///< deviation bound of the plan and the curve [m]
  double max_velocity_m_s = 0.2;           ///< v_max [m/s]
  double max_acceleration_m_s2 = 0.2;      ///< a_max [m/s^2]
  /// The sine analysed by the velocity-amplitude, acceleration and spectrum sections: semi-amplitude
  /// and spacing [m]; none = taken from the surface (a sampled profile: its dominant wavelength; else
  /// half its height range, and its period or shortest feature).
  std::optional<double> sine_amplitude_m;
  std::optional<double> sine_spacing_m;
  /// The one deviation measure of the curve and the plan (stated on the page).
  DeviationMeasure measure = DeviationMeasure::form;
  std::string command_line;                ///< how the report was asked for, recorded on the page
  std::string date;                        ///< recorded on the page; "" = today (UTC, YYYY-MM-DD)
  /// How the page names the library's fields in the plan's messages (field -> name): the library's
  /// messages say "PlanInput.tip_radius_m"; a command-line caller passes its flags ("--tip-radius").
  /// Fields not listed keep their library names.
  std::vector<std::pair<std::string, std::string>> field_names;
  unsigned threads = 0;                    ///< threads [1] for the sweeps and the plan: 0 = the hardware
                                           ///< concurrency, 1 = serial; the page does not depend on it
  ProgressCallback progress;               ///< fraction of the report done [1], for a progress display
};

/// A wavelength found in a sampled profile's amplitude spectrum.
struct ProfileWavelength {
  double wavelength_m = 0;                 ///< 1 / spatial frequency [m]
  double amplitude_m = 0;                  ///< semi-amplitude of that component [m]
};
/// The dominant wavelengths of a sampled profile, largest amplitude first (at most `max_count`): the
/// profile is interpolated linearly onto a uniform grid at its median sample spacing, and the Hann
/// amplitude spectrum's peaks (src/spectrum.cpp, interpolated) between 2 / length (two periods in the
/// profile) and the Nyquist frequency are read as sines of semi-amplitude A at wavelength 1/f.
[[nodiscard]] std::vector<ProfileWavelength> dominant_wavelengths(const SampledProfile& profile, std::size_t max_count = 5);

struct ReportSummary {
  std::string html;            ///< the page
  int figures = 0;             ///< inline figures
  double allowable_velocity_m_s = 0;  ///< of the analysed sine [m/s]
  double plan_time_s = 0;      ///< [s]
  PlanStatus plan_status = PlanStatus::ok;  ///< the plan section's status (not ok: the command exits 3, as plan does)
  double analysed_amplitude_m = 0;  ///< semi-amplitude of the sine analysed by the curve sections [m]
  double analysed_spacing_m = 0;    ///< its spacing [m]
  std::vector<ProfileWavelength> wavelengths;  ///< a sampled profile's dominant wavelengths (else empty)
};

/// Runs the analyses and builds the page.
[[nodiscard]] ReportSummary build_report(const ReportInput& in);

}  // namespace scanbound

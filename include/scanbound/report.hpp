#pragma once
// One self-contained HTML report (docs/plots.md): probe summary, velocity-amplitude analysis,
// acceleration analysis, spectra and the scan plan with its baselines. Figures are inline SVG drawn by
// gnuplot; the page loads nothing else (no network, no external file).
#include <string>

#include "scanbound/probe.hpp"
#include "scanbound/surface.hpp"

namespace scanbound {

struct ReportInput {
  Probe probe;
  std::string surface_spec = "paper-arc";  // what the plan is made for (as for `plan --surface`)
  double tolerance_m = 0.08e-6;            // deviation bound of the plan and the curve [m]
  double max_velocity_m_s = 0.2;           // v_max [m/s]
  double max_acceleration_m_s2 = 0.2;      // a_max [m/s^2]
  // The sine analysed by the velocity-amplitude, acceleration and spectrum sections: semi-amplitude
  // and spacing [m]; 0 = taken from the surface (half its height range; its period, else its shortest
  // feature).
  double sine_amplitude_m = 0;
  double sine_spacing_m = 0;
};

struct ReportSummary {
  std::string html;            // the page
  int figures = 0;             // inline figures
  double allowable_velocity_m_s = 0;  // of the analysed sine [m/s]
  double plan_time_s = 0;      // [s]
};

// Runs the analyses and builds the page.
ReportSummary build_report(const ReportInput& in);

}  // namespace scanbound

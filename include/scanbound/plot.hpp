#pragma once
// Figures drawn by gnuplot (docs/plots.md). A Figure is a plain description (panels of x/y series
// with labels, shaded bands, vertical markers, horizontal tolerance lines, heat maps); render()
// writes it as a gnuplot script plus a data file and runs gnuplot's cairo/SVG terminal on them.
// scanbound draws nothing itself: gnuplot does, so a user can restyle the kept script.
//
// Values in a Figure are DISPLAY values (already converted to µm, mm/s, Hz by the plot builders in
// plot_builders below); the axis labels say which unit.
//
// Terminal by the file's extension: .svg (svg), .png (pngcairo), .pdf (pdfcairo). The figure is
// rendered to a temporary file next to the target and renamed into place, so a failure never leaves
// a partial figure. gnuplot is looked up as $SCANBOUND_GNUPLOT if set (a path or a name), else
// `gnuplot` in PATH; missing -> InputError saying what to install. Anything gnuplot writes on stderr
// (a warning included) is an error (PlotError): a figure with a warning is a figure with a fault.
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "scanbound/deviation.hpp"
#include "scanbound/analysis.hpp"
#include "scanbound/bounds.hpp"
#include "scanbound/compare.hpp"
#include "scanbound/contact.hpp"
#include "scanbound/identify.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/sphere.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"

namespace scanbound::plot {

/// gnuplot ran but failed or warned; the message holds gnuplot's stderr.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Style { lines, points, linespoints, impulses, steps };

struct Series {
  std::string label;          ///< legend entry ("" = no entry)
  std::vector<double> x;      ///< display units
  std::vector<double> y;      ///< display units; non-finite values break the line
  Style style = Style::lines;
  std::string color;          ///< "#rrggbb" or "" for gnuplot's default cycle
  double width = 1.5;         ///< line width [gnuplot lw]
  bool dashed = false;
  double point_size = 0.8;    ///< for points / linespoints
};

/// A shaded vertical band from x_from to x_to (e.g. a stage of the velocity-amplitude curve).
struct Band {
  double x_from = 0, x_to = 0;  ///< display units
  std::string label;            ///< written at the top of the band
  std::string color = "#88cc88";
  double opacity = 0.18;        ///< 0..1
};

/// A vertical line at x (resonance, allowable velocity, a chosen peak).
struct Marker {
  double x = 0;            ///< display units
  std::string label;       ///< written next to the line
  std::string color = "#cc0000";
};

/// A horizontal line at y drawn as a dashed curve with a legend entry (a tolerance).
struct HLine {
  double y = 0;            ///< display units
  std::string label;       ///< legend entry
  std::string color = "#d62728";
};

/// A heat map on a uniform grid: z[iy * x.size() + ix] at (x[ix], y[iy]).
struct HeatMap {
  std::vector<double> x;   ///< display units, uniform
  std::vector<double> y;   ///< display units, uniform
  std::vector<double> z;   ///< row-major by y
  std::string z_label;     ///< colour-box label with unit
};

struct Panel {
  std::string title;
  std::string x_label;     ///< with unit, e.g. "velocity v [mm/s]"
  std::string y_label;
  std::vector<Series> series;
  std::vector<Band> bands;
  std::vector<Marker> markers;
  std::vector<HLine> hlines;
  std::vector<HeatMap> heatmaps;  ///< at most one used
  bool log_x = false, log_y = false;
  double x_min = std::numeric_limits<double>::quiet_NaN();  ///< NaN = automatic
  double x_max = std::numeric_limits<double>::quiet_NaN();
  double y_min = std::numeric_limits<double>::quiet_NaN();
  double y_max = std::numeric_limits<double>::quiet_NaN();
  std::string legend = "top left";  ///< gnuplot key position, "off" = none
};

struct Figure {
  std::string title;
  std::vector<Panel> panels;
  int columns = 1;         ///< panels laid out in rows of `columns`
  int width_px = 900;      ///< size (PDF: converted at 100 px per inch)
  int height_px = 0;       ///< 0 = 330 px per row of panels + title
};

enum class Format { svg, png, pdf };
/// Format from the file's extension; InputError (parameter = `option`) naming the path and the
/// accepted extensions otherwise.
[[nodiscard]] Format format_from_path(const std::string& path, const std::string& option = "figure file");

/// Checks, before any computation, that `path` can take a figure: accepted extension, an existing
/// writable folder, and a gnuplot to draw it (InputError otherwise). Empty path: nothing to check.
void check_plot_path(const std::string& path, const std::string& option = "figure file");

/// The gnuplot executable to run: $SCANBOUND_GNUPLOT if set, else "gnuplot" found in PATH.
/// Throws InputError when it cannot be found, saying `apt-get install gnuplot-nox` (or `make deps`).
[[nodiscard]] std::string find_gnuplot();

struct RenderOptions {
  bool keep_script = false;  ///< also write STEM.gp and STEM.dat next to the figure
};

/// The gnuplot script for a figure. It reads the variables `datafile` and `outfile`, with defaults
/// `default_data` and `default_out`, so the kept script runs as is with `gnuplot STEM.gp`.
[[nodiscard]] std::string gnuplot_script(const Figure& f, Format format, const std::string& default_data,
                           const std::string& default_out);
/// The data file the script reads (one gnuplot `index` block per series / heat map).
[[nodiscard]] std::string gnuplot_data(const Figure& f);

/// Renders the figure to `path` (format by extension), atomically. With keep_script, STEM.gp and
/// STEM.dat are written next to it (STEM = path without its extension).
void render(const Figure& f, const std::string& path, const RenderOptions& opt = {});

/// Renders to SVG and returns the SVG element (XML declaration and DOCTYPE stripped) for inlining
/// in HTML.
[[nodiscard]] std::string render_svg_inline(const Figure& f);

/// Display-unit helpers used in labels.
inline constexpr double to_um = 1e6;    // m -> µm
inline constexpr double to_mm = 1e3;    // m -> mm; m/s -> mm/s; m/s^2 -> mm/s^2

// ---- Plot builders: one figure per analysis, from the engine's result structs. ----

/// Keeps at most ~2*buckets points of a long series: per bucket of x its first, min, max and last
/// samples in order, so the envelope (and every extreme) of the curve survives.
void decimate_minmax(const std::vector<double>& x, const std::vector<double>& y, std::size_t buckets,
                     std::vector<double>& x_out, std::vector<double>& y_out);

/// Bode diagram of H(s) = z_m/z for each probe (paper Fig. 10): magnitude [dB] and phase [deg] against
/// frequency [Hz] (log axis), resonance peaks marked. f range 0 = automatic (f_n/100 .. 10 f_n).
[[nodiscard]] Figure probe_bode_figure(const std::vector<Probe>& probes, double f_min_hz = 0, double f_max_hz = 0);

/// Velocity-amplitude curve (paper Fig. 4b / 5): steady indicated amplitude against velocity with the
/// stages shaded and the resonance and allowable velocities marked, and |deviation| of the chosen
/// measure against the tolerance.
[[nodiscard]] Figure curve_figure(const Probe& p, const CurveInput& in, const CurveResult& r);

/// Several velocity-amplitude curves on one panel (paper Fig. 5a/5b): labels[i] names curves[i].
[[nodiscard]] Figure curve_family_figure(const Probe& p, const std::vector<CurveInput>& inputs,
                           const std::vector<CurveResult>& curves, const std::vector<std::string>& labels,
                           const std::string& title);

/// Start-up oscillation (paper Fig. 4a): the indicated height from rest over the first `periods`
/// periods for `shown` velocities (closed form, sine_response_from_rest), and the transient-included
/// maximum amplitude deviation (transient_max) next to the steady-state one against velocity.
struct TransientCurve {
  std::vector<double> velocity_m_s;           ///< [m/s]
  std::vector<TransientMax> transient;        ///< per velocity
  std::vector<double> steady_deviation_m;     ///< A(|H| - 1) [m]
};
[[nodiscard]] TransientCurve transient_curve(const Probe& p, double amplitude_m, double spacing_m, double v_min_m_s,
                               double v_max_m_s, std::size_t points, int periods, unsigned threads = 0,
                               const ProgressCallback& progress = {});  ///< threads: as transient_maxima
[[nodiscard]] Figure transient_figure(const Probe& p, double amplitude_m, double spacing_m,
                        const std::vector<double>& shown_velocities_m_s, int periods,
                        const TransientCurve& curve, double tolerance_m);

/// Accelerated scans (paper Fig. 6-7): the indicated profile of each acceleration (re-simulated with
/// the same simulate() call as acceleration_amplitude_curve) with the envelope of its period peaks and
/// the chosen peaks marked, and ΔA against acceleration.
[[nodiscard]] Figure accel_figure(const Probe& p, const AccelInput& in, const std::vector<AccelPoint>& points);
/// ΔA against acceleration for several cases (paper Fig. 7a/b): labels[i] names points[i].
[[nodiscard]] Figure accel_family_figure(const std::vector<std::vector<AccelPoint>>& points,
                           const std::vector<std::string>& labels, const std::string& title);

/// Simulation: true and indicated profile against x, and the deviation against ±tolerance
/// (tolerance_m NaN or <= 0: no tolerance lines).
[[nodiscard]] Figure simulation_figure(const SimulationResult& r, double tolerance_m, const std::string& title);

/// Spectrum against velocity (paper Fig. 4c-d, 13, 15): dominant frequency of z_m against velocity
/// with f = v/l, and its amplitude with the closed form A|H|.
[[nodiscard]] Figure sweep_figure(const Probe& p, const SweepInput& in, const SweepResult& r, const std::string& title);

/// Amplitude spectrum [µm against Hz] of a height signal [m]: the dominant peak marked, the other
/// peaks of spectral_peaks (up to 4, above 1e-3 of the dominant) as points; the frequency axis ends
/// at 1.5x the highest of them (at least 4x the dominant, 10 bins; at most Nyquist).
[[nodiscard]] Figure spectrum_figure(const AmplitudeSpectrum& s, const std::string& title, const std::string& signal_label);
/// Welch power spectral density [µm²/Hz, log axis] against frequency [Hz] of a height signal [m].
[[nodiscard]] Figure psd_figure(const PowerSpectralDensity& s, const std::string& title, const std::string& signal_label);
/// Spectrogram as a heat map (paper Fig. 16): time [s] x frequency [Hz], colour = amplitude [µm]
/// (colour box labelled). max_frequency_hz <= 0: automatic, 1.5x the highest frequency where some
/// frame reaches 1 % of the largest amplitude (at least 10 bins, at most Nyquist). InputError when the
/// spectrogram has fewer than 2 frames (nothing to draw as a map: a shorter segment gives more).
[[nodiscard]] Figure spectrogram_figure(const Spectrogram& s, const std::string& title, double max_frequency_hz = 0);

/// Free-decay identification (paper Fig. 9): the recording with the fitted model and its envelope
/// (offset + drift ± B e^{-xi w_n t}) and the release marked; and the amplitude spectrum of the
/// fitted segment, recording and model, with the identified damped frequency f_d marked. Without an
/// estimate: the recording and its spectrum only. `s` is the recording identify_free_decay was given.
[[nodiscard]] Figure identify_figure(const UniformSignal& s, const IdentifyResult& r, const std::string& title);

/// The scan plan: the profile it is verified against, v(x) of the plan and the baselines, the binding
/// constraint shaded, and the simulated deviation against ±tolerance.
[[nodiscard]] Figure plan_figure(const PlanResult& r, const std::string& title);
/// The predicted ISO 10360-5 sphere test against velocity (docs/sphere.md): the form range T with the
/// MPE when given (mpe_m > 0), and the size error with its closed form 2 g v^2/(R_c w_n^2).
[[nodiscard]] Figure sphere_figure(const std::vector<SphereTestResult>& sweep, double mpe_m, const std::string& title);

/// Comparing scans (docs/compare.md): the difference d against x, and its histogram (the bins
/// difference_histogram makes for the mode) with the mean, median and mode marked.
[[nodiscard]] Figure compare_figure(const CompareResult& r, const std::string& title);
/// Relative deviations (paper Fig. 14): each fast scan's difference to the slow one against x, and
/// the model's predicted difference dashed next to it when computed; labels[i] names entry i.
[[nodiscard]] Figure relative_figure(const RelativeResult& r, const std::vector<std::string>& labels,
                                     const std::string& title);

/// Stylus lift-off (docs/liftoff.md): the contact force [mN] along the scan with F0 and F = 0 marked,
/// the free flights shaded (at most max_bands of them; the legend says when more), the minimum force
/// (or, when it lifted off, the first lift-off) marked; steady_min_force_n, when finite, the closed-form
/// steady-state minimum on a sine as a dashed line. Second panel: z_true and the stylus height.
[[nodiscard]] Figure contact_figure(const ContactResult& r, const ContactModel& c, const std::string& title,
                                    double steady_min_force_n = std::numeric_limits<double>::quiet_NaN(),
                                    std::size_t max_bands = 400);
/// The lift-off velocity against the sine's amplitude A at spacing l (docs/liftoff.md): the closed form
/// (liftoff_velocity) as a curve over the sweep's amplitude range (log amplitude axis), the simulated lift-off
/// velocities (simulated_liftoff_velocity) as points, A = delta0 marked.
[[nodiscard]] Figure liftoff_sweep_figure(const Probe& p, const ContactModel& c, double spacing_m,
                                          const std::vector<LiftoffSweepPoint>& sweep, const std::string& title);

/// The velocity-amplitude curve under model uncertainty (docs/bounds.md): curve_figure's panels with,
/// on the deviation panel, the bound over the box (steady_deviation_bound at each point) next to the
/// nominal |deviation|, and the nominal allowable velocity and the one under the bound
/// (allowable_velocity_bound) both marked.
[[nodiscard]] Figure curve_bound_figure(const Probe& p, const CurveInput& in, const CurveResult& r, const ParameterBox& box,
                                        const std::vector<DeviationBound>& bounds, const AllowableVelocity& allowable_bound);
/// simulate --coverage: simulation_figure of the nominal run with the worst model's deviation (its
/// series, `worst`) dashed next to the nominal one, and the bound over the box as +-max |e| lines.
[[nodiscard]] Figure simulation_bound_figure(const SimulationResult& nominal, const SimulationResult& worst,
                                             const ParameterBox& box, const SimulationBound& bound, double tolerance_m,
                                             const std::string& title);

}  // namespace scanbound::plot

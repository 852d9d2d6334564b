// The HTML report: every analysis of one probe/surface/tolerance/limits with its figure inline.
#include "scanbound/report.hpp"
#include "scanbound/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "scanbound/deviation.hpp"
#include "scanbound/paper.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/plot.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/units.hpp"
#include "scanbound/version.hpp"

namespace scanbound {

namespace {
using paper::html_escape;

std::string L(double v) { return std::isfinite(v) ? format_quantity(v, Quantity::length) : "none"; }
std::string V(double v) { return std::isfinite(v) ? format_quantity(v, Quantity::velocity) : "none"; }
std::string T(double v) { return std::isfinite(v) ? format_quantity(v, Quantity::time) : "none"; }

const char* measure_definition(DeviationMeasure m) {
  switch (m) {
    case DeviationMeasure::amplitude: return "A_m - A, the indicated amplitude less the true one";
    case DeviationMeasure::form: return "max |e| = max |z_indicated - z_true|, indicated less true height";
    case DeviationMeasure::form_lag: return "max |z_indicated - z_true| after the pure lag tau = 2 xi / w_n is removed";
  }
  return "";
}

struct Page {
  std::string body;
  int figures = 0;
  void h2(const std::string& t) { body += "<h2>" + html_escape(t) + "</h2>\n"; }
  void p(const std::string& t) { body += "<p>" + html_escape(t) + "</p>\n"; }
  void figure(const plot::Figure& f, const std::string& caption) {
    ++figures;
    body += fmt::format("<figure id=\"figure-{}\">\n{}\n<figcaption><b>Figure {}.</b> {}</figcaption>\n</figure>\n",
                        figures, plot::render_svg_inline(f), figures, html_escape(caption));
  }
  void table(const std::vector<std::pair<std::string, std::string>>& rows) {
    body += "<table>\n";
    for (const auto& [k, v] : rows) body += "<tr><th>" + html_escape(k) + "</th><td>" + html_escape(v) + "</td></tr>\n";
    body += "</table>\n";
  }
};

std::string today_utc() {
  const auto days = std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
  const std::chrono::year_month_day ymd{days};
  return fmt::format("{:04d}-{:02d}-{:02d}", static_cast<int>(ymd.year()), static_cast<unsigned>(ymd.month()),
                     static_cast<unsigned>(ymd.day()));
}

// The sine that the curve, acceleration and spectrum sections analyse.
struct AnalysedSine {
  double amplitude_m = 0, spacing_m = 0;  // [m]
  std::string origin;                     // where it comes from, for the page
};

AnalysedSine analysed_sine(const Surface& surf, const ReportInput& in, const std::vector<ProfileWavelength>& wl) {
  AnalysedSine a{in.sine_amplitude_m.value_or(0), in.sine_spacing_m.value_or(0), "given"};
  const bool both_given = in.sine_amplitude_m && in.sine_spacing_m;
  if (!wl.empty()) {
    // A sampled profile: its dominant wavelength (sample-to-sample spacing is no "spacing").
    if (!(a.amplitude_m > 0)) a.amplitude_m = wl.front().amplitude_m;
    if (!(a.spacing_m > 0)) a.spacing_m = wl.front().wavelength_m;
    if (!both_given) a.origin = "the profile's dominant wavelength";
  } else {
    if (!(a.amplitude_m > 0)) {
      // Half the surface's height range.
      const double len = surf.length() > 0 ? surf.length() : 10 * surf.shortest_feature();
      double lo = INFINITY, hi = -INFINITY;
      for (int i = 0; i <= 4000; ++i) {
        const double z = surf.height(surf.start() + len * i / 4000.0);
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
      a.amplitude_m = 0.5 * (hi - lo);
    }
    if (!(a.spacing_m > 0)) a.spacing_m = surf.period() > 0 ? surf.period() : surf.shortest_feature();
    if (!both_given) a.origin = "the surface (half its height range; its period or shortest feature)";
  }
  if (!(a.amplitude_m > 0) || !(a.spacing_m > 0) || !std::isfinite(a.spacing_m))
    throw InputError("ReportInput.surface_spec", in.surface_spec,
                     "has no height or length scale to analyse: give sine_amplitude_m and sine_spacing_m");
  return a;
}

// The profile's amplitude spectrum against wavelength, with its dominant wavelengths marked.
plot::Figure wavelength_figure(const SampledProfile& prof, const AmplitudeSpectrum& sp,
                               const std::vector<ProfileWavelength>& wl) {
  plot::Figure f;
  f.title = "Amplitude spectrum of the profile";
  plot::Panel pn;
  pn.title = "semi-amplitude of each wavelength (Hann window, least-squares line removed)";
  pn.x_label = "wavelength [mm]";
  pn.y_label = "amplitude [µm]";
  pn.log_x = true;
  pn.log_y = true;
  pn.legend = "top left";
  plot::Series s;
  s.label = "profile";
  const double length = prof.x.back() - prof.x.front();
  for (std::size_t k = 1; k < sp.frequency_hz.size(); ++k) {
    const double w = 1 / sp.frequency_hz[k];
    if (w > length) continue;
    s.x.push_back(w * plot::to_mm);
    s.y.push_back(sp.amplitude[k] * plot::to_um);
  }
  s.color = "#1f77b4";
  pn.series.push_back(s);
  for (const auto& w : wl) {
    plot::Marker m;
    m.x = w.wavelength_m * plot::to_mm;
    m.label = fmt::format("{} ({})", L(w.wavelength_m), L(w.amplitude_m));
    pn.markers.push_back(m);
  }
  f.panels.push_back(pn);
  return f;
}

// The profile on a uniform grid at its median spacing (linear between samples; at most 2^22 points),
// least-squares line removed: what its amplitude spectrum is taken of. Returns the grid step [m].
double uniform_profile(const SampledProfile& prof, std::vector<double>& z) {
  const std::size_t n = prof.x.size();
  std::vector<double> dx(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) dx[i] = prof.x[i + 1] - prof.x[i];
  std::nth_element(dx.begin(), dx.begin() + dx.size() / 2, dx.end());
  const double length = prof.x.back() - prof.x.front();
  const double step = std::max(dx[dx.size() / 2], length / double(1 << 22));
  const std::size_t m = static_cast<std::size_t>(std::floor(length / step)) + 1;
  z.resize(m);
  std::size_t j = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double x = prof.x.front() + i * step;
    while (j + 2 < n && prof.x[j + 1] < x) ++j;
    const double w = std::clamp((x - prof.x[j]) / (prof.x[j + 1] - prof.x[j]), 0.0, 1.0);
    z[i] = prof.z[j] + w * (prof.z[j + 1] - prof.z[j]);
  }
  // Least-squares line z = c0 + c1 (i - mean i) removed (a tilt would leak into every wavelength).
  const double im = 0.5 * double(m - 1);
  double szz = 0, siz = 0, sii = 0;
  for (std::size_t i = 0; i < m; ++i) {
    szz += z[i];
    siz += (i - im) * z[i];
    sii += (i - im) * (i - im);
  }
  const double c0 = szz / double(m), c1 = sii > 0 ? siz / sii : 0;
  for (std::size_t i = 0; i < m; ++i) z[i] -= c0 + c1 * (i - im);
  return step;
}

AmplitudeSpectrum profile_spectrum(const SampledProfile& prof) {
  std::vector<double> z;
  const double step = uniform_profile(prof, z);
  if (z.size() < 8)
    throw InputError("ReportInput.surface_spec", fmt::format("{} samples", prof.x.size()),
                     "is too short for a spectrum: give a profile with at least 8 samples");
  SpectrumOptions so;
  so.window = Window::hann;
  return amplitude_spectrum(z, step, so);
}

std::vector<ProfileWavelength> wavelengths_of(const SampledProfile& prof, const AmplitudeSpectrum& sp,
                                              std::size_t max_count) {
  const double length = prof.x.back() - prof.x.front();
  std::vector<ProfileWavelength> out;
  for (const auto& pk : spectral_peaks(sp, 4 * max_count + 8)) {
    if (out.size() >= max_count) break;
    if (!(pk.frequency_hz >= 2 / length) || !(pk.amplitude > 0)) continue;  // two periods at least
    out.push_back({1 / pk.frequency_hz, pk.amplitude});
  }
  return out;
}

}  // namespace

std::vector<ProfileWavelength> dominant_wavelengths(const SampledProfile& profile, std::size_t max_count) {
  return wavelengths_of(profile, profile_spectrum(profile), max_count);
}

// The page, section by section in the order it is read (probe, profile content, curve, accelerated
// scans, spectrum, plan): long because the page is; each section is a short block under its heading.
ReportSummary build_report(const ReportInput& in) {
  const Probe& p = in.probe;
  validate(p);
  if (in.measure == DeviationMeasure::amplitude)
    throw InputError("ReportInput.measure", to_string(in.measure),
                     "cannot be planned for, and the report keeps one measure throughout: use form or form_lag");
  const Surface surf = in.surface ? *in.surface : parse_surface_spec(in.surface_spec);
  const SampledProfile* prof = surf.sampled();
  std::optional<AmplitudeSpectrum> prof_spectrum;
  std::vector<ProfileWavelength> wl;
  if (prof) {
    prof_spectrum = profile_spectrum(*prof);
    wl = wavelengths_of(*prof, *prof_spectrum, 5);
  }
  const AnalysedSine sine = analysed_sine(surf, in, wl);
  const double A = sine.amplitude_m, l = sine.spacing_m;
  const std::string measure = to_string(in.measure);

  Page pg;
  const auto c = characteristics(p);
  // 1. Probe
  pg.h2("1. Probe");
  pg.table({{"name", p.name + " (" + p.source + ")"},
            {"natural frequency f_n", fmt::format("{:.6g} Hz (w_n = {:.6g} rad/s)", c.natural_frequency_hz, c.angular_natural_frequency_rad_s)},
            {"damping ratio ξ", fmt::format("{:.5g}", c.damping_ratio)},
            {"resonance (peak of |H|)", std::isfinite(c.resonance_frequency_hz) ? fmt::format("{:.6g} Hz, gain {:.4g}", c.resonance_frequency_hz, c.peak_gain) : "none (ξ ≥ 0.707)"},
            {"group delay τ = 2ξ/w_n", T(c.group_delay_s)},
            {"quality factor Q", fmt::format("{:.4g}", c.quality_factor)},
            {"uncertainty", p.uncertainty ? fmt::format("u(f_n) = {:.3g} Hz, u(ξ) = {:.3g} (standard uncertainties, k = 1){}",
                                                        p.uncertainty->natural_frequency_hz, p.uncertainty->damping_ratio,
                                                        p.uncertainty->method.empty() ? "" : "; " + p.uncertainty->method)
                                          : "— (the probe file gives none)"},
            {"note", p.note.empty() ? "—" : p.note}});
  pg.figure(plot::probe_bode_figure({p}),
            fmt::format("Bode diagram of H(s) = z_indicated/z_true: peak {:.5g} Hz at {:.3g} dB, phase -90° at f_n = {:.5g} Hz.",
                        c.resonance_frequency_hz, 20 * std::log10(c.peak_gain), c.natural_frequency_hz));

  // The profile's own content (sampled profiles).
  int section = 2;
  if (prof) {
    pg.h2(fmt::format("{}. Profile content", section++));
    std::vector<std::pair<std::string, std::string>> rows;
    rows.push_back({"samples", fmt::format("{} over {} (from {} to {})", prof->x.size(), L(prof->x.back() - prof->x.front()),
                                           L(prof->x.front()), L(prof->x.back()))});
    for (std::size_t i = 0; i < wl.size(); ++i)
      rows.push_back({fmt::format("wavelength {}", i + 1), fmt::format("{}, semi-amplitude {}", L(wl[i].wavelength_m), L(wl[i].amplitude_m))});
    if (wl.empty()) rows.push_back({"wavelengths", "none with two periods in the profile"});
    pg.table(rows);
    pg.figure(wavelength_figure(*prof, *prof_spectrum, wl),
              wl.empty() ? std::string("Amplitude spectrum of the profile.")
                         : fmt::format("Amplitude spectrum of the profile: dominant wavelength {} (semi-amplitude {}); "
                                       "the next sections analyse a sine of that wavelength and amplitude.",
                                       L(wl.front().wavelength_m), L(wl.front().amplitude_m)));
  }

  // Velocity-amplitude
  pg.h2(fmt::format("{}. Velocity-amplitude analysis", section++));
  CurveInput ci;
  ci.amplitude_m = A;
  ci.spacing_m = l;
  ci.tolerance_m = in.tolerance_m;
  const double vres = resonance_velocity(p, l);
  ci.velocity_min_m_s = std::min(in.max_velocity_m_s, std::isfinite(vres) ? vres : in.max_velocity_m_s) / 300;
  ci.velocity_max_m_s = std::max(in.max_velocity_m_s, std::isfinite(vres) ? 1.6 * vres : in.max_velocity_m_s);
  ci.points = 1500;
  ci.measure = in.measure;
  ci.threads = in.threads;
  // Progress: the sections' shares of a typical report's time (the spectra and the plan dominate).
  auto stage_progress = [&](double from, double to) -> ProgressCallback {
    if (!in.progress) return {};
    return [&in, from, to](double f) { in.progress(from + (to - from) * f); };
  };
  const auto cr = velocity_amplitude_curve(p, ci);
  pg.p(fmt::format("Sine of semi-amplitude {} and spacing {} (from {}), tolerance {} on the {} deviation.", L(A), L(l),
                   sine.origin, L(in.tolerance_m), measure));
  pg.figure(plot::curve_figure(p, ci, cr),
            fmt::format("Steady-state velocity-amplitude curve: allowable velocity {} (stage I), resonance at {}; the "
                        "machine's v_max is {}.",
                        std::isfinite(cr.allowable.velocity_m_s) ? V(cr.allowable.velocity_m_s) : std::string("unbounded"), V(cr.resonance_velocity_m_s), V(in.max_velocity_m_s)));

  // 3. Acceleration
  pg.h2(fmt::format("{}. Acceleration analysis", section++));
  AccelInput ai;
  ai.amplitude_m = A;
  ai.spacing_m = l;
  ai.velocity_m_s = std::min(in.max_velocity_m_s, std::isfinite(cr.allowable.velocity_m_s) ? cr.allowable.velocity_m_s : in.max_velocity_m_s);
  ai.accelerations_m_s2 = {in.max_acceleration_m_s2 / 4, in.max_acceleration_m_s2 / 2, 3 * in.max_acceleration_m_s2 / 4,
                           in.max_acceleration_m_s2};
  // The scans run at the allowable velocity: a tolerance so tight that they would be too long to
  // simulate (bounded work) leaves this section without its figure, not the report without its plan.
  ai.threads = in.threads;
  ai.progress = stage_progress(0.02, 0.25);
  std::vector<AccelPoint> ap;
  std::string accel_refused;
  try {
    ap = acceleration_amplitude_curve(p, ai);
  } catch (const InputError& e) {
    accel_refused = e.what();
  }
  if (accel_refused.empty()) {
    std::string numbers;
    for (const auto& pt : ap)
      numbers += fmt::format("{}{} at {}", numbers.empty() ? "" : ", ", L(pt.delta_amplitude_m),
                             format_quantity(pt.acceleration_m_s2, Quantity::acceleration));
    pg.figure(plot::accel_figure(p, ai, ap),
              fmt::format("Scans accelerated from rest to {} over the sine: ΔA = A_5 - A_1 = {} (the change of the "
                          "indicated peak height between periods 1 and 5, not a deviation).",
                          V(ai.velocity_m_s), numbers));
  } else {
    pg.p(fmt::format("Not simulated: scans accelerated to the allowable velocity {} would be too long to simulate ({}).",
                     V(ai.velocity_m_s), accel_refused));
  }

  // 4. Spectra
  pg.h2(fmt::format("{}. Spectra", section++));
  SweepInput si;
  si.amplitude_m = A;
  si.spacing_m = l;
  for (int i = 0; i < 40; ++i) si.velocities_m_s.push_back(ci.velocity_max_m_s * (i + 1) / 40.0);
  si.threads = in.threads;
  si.progress = stage_progress(0.25, 0.6);
  const auto sw = spectrum_sweep(p, si);
  pg.figure(plot::sweep_figure(p, si, sw, "Spectrum against velocity"),
            fmt::format("Dominant frequency of the simulated response follows v/l ({:.4g} Hz at {}); its amplitude peaks "
                        "at the resonance velocity {}.",
                        sw.points.back().dominant_frequency_hz, V(sw.points.back().velocity_m_s), V(sw.resonance_velocity_m_s)));

  // 5. Plan
  pg.h2(fmt::format("{}. Scan plan", section++));
  PlanInput pi;
  pi.measure = in.measure;
  pi.tolerance_m = in.tolerance_m;
  pi.max_velocity_m_s = in.max_velocity_m_s;
  pi.max_acceleration_m_s2 = in.max_acceleration_m_s2;
  if (in.surface_spec == "paper-arc") pi.published = paper_arc_published_strategy();
  pi.threads = in.threads;
  pi.progress = stage_progress(0.6, 0.98);
  const PlanResult pr = plan_scan(p, surf, pi);
  auto named = [&](const std::string& text) { return rename_fields(text, in.field_names); };
  auto bl = [](const std::optional<Baseline>& b) {
    return b ? fmt::format("{} (max |e| {}, {})", T(b->scan_time_s), L(b->max_deviation_m), to_string(b->status)) : std::string("—");
  };
  pg.table({{"status", std::string(to_string(pr.status)) + (pr.message.empty() ? "" : ": " + named(pr.message))},
            {"scan time", T(pr.scan_time_s)},
            {"verified max deviation", fmt::format("{} at x = {} (tolerance {})", L(pr.max_deviation_m), L(pr.max_deviation_position_m), L(pr.tolerance_m))},
            {"iterations", std::to_string(pr.iterations)},
            {"baseline: constant velocity", bl(pr.constant_velocity)},
            {"baseline: paper's strategy", bl(pr.paper_strategy)},
            {"paper as published", bl(pr.paper_as_published)}});
  if (pr.x_m.size() >= 2) {
    double cv = pr.constant_velocity ? pr.constant_velocity->scan_time_s : NAN;
    double ps = pr.paper_strategy ? pr.paper_strategy->scan_time_s : NAN;
    pg.figure(plot::plan_figure(pr, "Scan plan for " + in.surface_spec),
              fmt::format("Plan: {} with max |e| = {} ({} deviation, tolerance {}); constant velocity {}, paper's strategy {} "
                          "(speed-up {:.3g}x and {:.3g}x). The lowest panel is the verified deviation along the {}.",
                          T(pr.scan_time_s), L(pr.max_deviation_m), measure, L(pr.tolerance_m), T(cv), T(ps),
                          cv / pr.scan_time_s, ps / pr.scan_time_s, prof ? "profile" : "surface"));
  } else {
    pg.p("No plan to draw: " + named(pr.message));
  }

  const std::string provenance =
      "<table class=\"provenance\">\n<tr><th>scanbound</th><td>" + html_escape(std::string("version ") + version_string) +
      "</td></tr>\n<tr><th>date</th><td>" + html_escape(in.date.empty() ? today_utc() : in.date) +
      "</td></tr>\n<tr><th>command</th><td><code>" + html_escape(in.command_line.empty() ? "(library call)" : in.command_line) +
      "</code></td></tr>\n</table>\n";
  ReportSummary out;
  out.figures = pg.figures;
  out.allowable_velocity_m_s = cr.allowable.velocity_m_s;
  out.plan_time_s = pr.scan_time_s;
  out.plan_status = pr.status;
  out.analysed_amplitude_m = A;
  out.analysed_spacing_m = l;
  out.wavelengths = wl;
  out.html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>scanbound report</title>\n"
             "<style>body{font-family:sans-serif;margin:2em;max-width:1100px;color:#222}"
             "table{border-collapse:collapse;font-size:14px}td,th{border:1px solid #bbb;padding:4px 8px;text-align:left;vertical-align:top}"
             "th{background:#eee}figure{margin:1.5em 0}figcaption{font-size:14px}svg{max-width:100%;height:auto}</style>\n"
             "</head><body>\n<h1>scanbound report: probe " +
             html_escape(p.name) + ", surface " + html_escape(in.surface_spec) + "</h1>\n" +
             "<p>" + html_escape(fmt::format("Tolerance {}, v_max {}, a_max {}. Every deviation on this page is the {} "
                                             "deviation ({}), in surface units; figures drawn by gnuplot.",
                                             L(in.tolerance_m), V(in.max_velocity_m_s),
                                             format_quantity(in.max_acceleration_m_s2, Quantity::acceleration), measure,
                                             measure_definition(in.measure))) +
             "</p>\n" + provenance + pg.body + "</body></html>\n";
  return out;
}

}  // namespace scanbound

// The HTML report: every analysis of one probe/surface/tolerance/limits with its figure inline.
#include "scanbound/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "scanbound/deviation.hpp"
#include "scanbound/paper.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/plot.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {
using paper::html_escape;

std::string L(double v) { return std::isfinite(v) ? format_quantity(v, Quantity::length) : "none"; }
std::string V(double v) { return std::isfinite(v) ? format_quantity(v, Quantity::velocity) : "none"; }
std::string T(double v) { return std::isfinite(v) ? format_quantity(v, Quantity::time) : "none"; }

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
}  // namespace

ReportSummary build_report(const ReportInput& in) {
  const Probe& p = in.probe;
  validate(p);
  const Surface surf = parse_surface_spec(in.surface_spec);
  // The sine analysed: given, or from the surface (half its height range; its period or shortest feature).
  double A = in.sine_amplitude_m, l = in.sine_spacing_m;
  if (!(A > 0)) {
    const double len = surf.length() > 0 ? surf.length() : 10 * surf.shortest_feature();
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i <= 4000; ++i) {
      const double z = surf.height(surf.start() + len * i / 4000.0);
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
    A = 0.5 * (hi - lo);
  }
  if (!(l > 0)) l = surf.period() > 0 ? surf.period() : surf.shortest_feature();
  if (!(A > 0) || !(l > 0) || !std::isfinite(l))
    throw InputError("--surface", in.surface_spec, "has no height or length scale to analyse: give --amplitude and --spacing");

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
            {"note", p.note.empty() ? "—" : p.note}});
  pg.figure(plot::probe_bode_figure({p}),
            fmt::format("Bode diagram of H(s) = z_m/z: peak {:.5g} Hz at {:.3g} dB, phase -90° at f_n = {:.5g} Hz.",
                        c.resonance_frequency_hz, 20 * std::log10(c.peak_gain), c.natural_frequency_hz));

  // 2. Velocity-amplitude
  pg.h2("2. Velocity-amplitude analysis");
  CurveInput ci;
  ci.amplitude_m = A;
  ci.spacing_m = l;
  ci.tolerance_m = in.tolerance_m;
  const double vres = resonance_velocity(p, l);
  ci.velocity_min_m_s = std::min(in.max_velocity_m_s, std::isfinite(vres) ? vres : in.max_velocity_m_s) / 300;
  ci.velocity_max_m_s = std::max(in.max_velocity_m_s, std::isfinite(vres) ? 1.6 * vres : in.max_velocity_m_s);
  ci.points = 1500;
  const auto cr = velocity_amplitude_curve(p, ci);
  pg.p(fmt::format("Sine of semi-amplitude {} and spacing {} (from the surface '{}' unless given), tolerance {} on the "
                   "amplitude deviation.",
                   L(A), L(l), in.surface_spec, L(in.tolerance_m)));
  pg.figure(plot::curve_figure(p, ci, cr),
            fmt::format("Steady-state velocity-amplitude curve: allowable velocity {} (stage I), resonance at {}; the "
                        "machine's v_max is {}.",
                        V(cr.allowable.velocity_m_s), V(cr.resonance_velocity_m_s), V(in.max_velocity_m_s)));

  // 3. Acceleration
  pg.h2("3. Acceleration analysis");
  AccelInput ai;
  ai.amplitude_m = A;
  ai.spacing_m = l;
  ai.velocity_m_s = std::min(in.max_velocity_m_s, std::isfinite(cr.allowable.velocity_m_s) ? cr.allowable.velocity_m_s : in.max_velocity_m_s);
  ai.accelerations_m_s2 = {in.max_acceleration_m_s2 / 4, in.max_acceleration_m_s2 / 2, 3 * in.max_acceleration_m_s2 / 4,
                           in.max_acceleration_m_s2};
  const auto ap = acceleration_amplitude_curve(p, ai);
  std::string numbers;
  for (const auto& pt : ap)
    numbers += fmt::format("{}{} at {}", numbers.empty() ? "" : ", ", L(pt.delta_amplitude_m),
                           format_quantity(pt.acceleration_m_s2, Quantity::acceleration));
  pg.figure(plot::accel_figure(p, ai, ap),
            fmt::format("Scans accelerated from rest to {} over the sine: ΔA = A_5 - A_1 = {}.", V(ai.velocity_m_s), numbers));

  // 4. Spectra
  pg.h2("4. Spectra");
  SweepInput si;
  si.amplitude_m = A;
  si.spacing_m = l;
  for (int i = 0; i < 40; ++i) si.velocities_m_s.push_back(ci.velocity_max_m_s * (i + 1) / 40.0);
  const auto sw = spectrum_sweep(p, si);
  pg.figure(plot::sweep_figure(p, si, sw, "Spectrum against velocity"),
            fmt::format("Dominant frequency of the simulated response follows v/l ({:.4g} Hz at {}); its amplitude peaks "
                        "at the resonance velocity {}.",
                        sw.points.back().dominant_frequency_hz, V(sw.points.back().velocity_m_s), V(sw.resonance_velocity_m_s)));

  // 5. Plan
  pg.h2("5. Scan plan");
  PlanInput pi;
  pi.tolerance_m = in.tolerance_m;
  pi.max_velocity_m_s = in.max_velocity_m_s;
  pi.max_acceleration_m_s2 = in.max_acceleration_m_s2;
  if (in.surface_spec == "paper-arc") pi.published = paper_arc_published_strategy();
  const PlanResult pr = plan_scan(p, surf, pi);
  auto bl = [](const std::optional<Baseline>& b) {
    return b ? fmt::format("{} (max |e| {}, {})", T(b->scan_time_s), L(b->max_deviation_m), to_string(b->status)) : std::string("—");
  };
  pg.table({{"status", std::string(to_string(pr.status)) + (pr.message.empty() ? "" : ": " + pr.message)},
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
              fmt::format("Plan: {} with max |e| = {} (tolerance {}); constant velocity {}, paper's strategy {} "
                          "(speed-up {:.3g}x and {:.3g}x).",
                          T(pr.scan_time_s), L(pr.max_deviation_m), L(pr.tolerance_m), T(cv), T(ps), cv / pr.scan_time_s,
                          ps / pr.scan_time_s));
  } else {
    pg.p("No plan to draw: " + pr.message);
  }

  ReportSummary out;
  out.figures = pg.figures;
  out.allowable_velocity_m_s = cr.allowable.velocity_m_s;
  out.plan_time_s = pr.scan_time_s;
  out.html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>scanbound report</title>\n"
             "<style>body{font-family:sans-serif;margin:2em;max-width:1100px;color:#222}"
             "table{border-collapse:collapse;font-size:14px}td,th{border:1px solid #bbb;padding:4px 8px;text-align:left;vertical-align:top}"
             "th{background:#eee}figure{margin:1.5em 0}figcaption{font-size:14px}svg{max-width:100%;height:auto}</style>\n"
             "</head><body>\n<h1>scanbound report: probe " +
             html_escape(p.name) + ", surface " + html_escape(in.surface_spec) + "</h1>\n" +
             "<p>" + html_escape(fmt::format("Tolerance {}, v_max {}, a_max {}. Deviations are in surface units; "
                                             "figures drawn by gnuplot.",
                                             L(in.tolerance_m), V(in.max_velocity_m_s),
                                             format_quantity(in.max_acceleration_m_s2, Quantity::acceleration))) +
             "</p>\n" + pg.body + "</body></html>\n";
  return out;
}

}  // namespace scanbound

// scanbound curve: the velocity-amplitude curve of a sine surface (paper Fig. 4b, 5), its stages,
// resonance and allowable velocity.
#include <numbers>
#include <optional>

#include "scanbound/bounds.hpp"
#include "scanbound/deviation.hpp"

#include "common.hpp"
#include "progress.hpp"
#include "scanbound/plot.hpp"

namespace scanbound::cli {
namespace {

struct CurveOptions {
  std::string amplitude, peak_to_valley, spacing, velocities = "2mm/s:600mm/s", tolerance = "1um",
                                                  measure = "amplitude";
  long long points = 600;  // signed: "-1" is an error, not 2^64 - 1
  bool transient = false;     // --transient: start-up oscillation from rest (paper Fig. 4a)
  int transient_periods = 10;  // --transient-periods
  std::string coverage;        // --coverage: bounds over the probe's uncertainty box (docs/bounds.md)
};

const char* roman(int s) { return s == 1 ? "I" : s == 2 ? "II" : "III"; }

// The library's fields as this command's flags (cli/common.hpp with_fields).
FieldFlags field_flags(const CurveOptions& o) {
  const std::string& a = o.amplitude.empty() ? o.peak_to_valley : o.amplitude;
  const std::string a_flag = amplitude_flag(o.amplitude, o.peak_to_valley);
  return {{"CurveInput.amplitude_m", a_flag, a},
          {"CurveInput.spacing_m", "--spacing", o.spacing},
          {"CurveInput.velocity_min_m_s", "--velocities", o.velocities},
          {"CurveInput.velocity_max_m_s", "--velocities", o.velocities},
          {"CurveInput.points", "--points"},
          {"CurveInput.tolerance_m", "--tolerance", o.tolerance},
          {"amplitude_m", a_flag, a},  // transient_max's arguments (--transient)
          {"spacing_m", "--spacing", o.spacing},
          {"periods", "--transient-periods"},
          {"velocity_m_s", "--velocities"},
          {"measure", "--measure", o.measure},
          {"coverage", "--coverage", o.coverage},
          {"Probe.uncertainty", "--probe"},
          {"tolerance_m", "--tolerance", o.tolerance}};
}

void run(const GlobalOptions& g, const CurveOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  CurveInput in;
  in.amplitude_m = amplitude_option(o.amplitude, o.peak_to_valley);
  in.spacing_m = positive_quantity_option(o.spacing, Quantity::length, "--spacing");
  auto [lo, hi] = parse_range(o.velocities, Quantity::velocity, "--velocities");
  in.velocity_min_m_s = lo;
  in.velocity_max_m_s = hi;
  in.points = static_cast<std::size_t>(o.points);
  in.tolerance_m = positive_quantity_option(o.tolerance, Quantity::length, "--tolerance");
  in.measure = parse_measure(o.measure);
  in.threads = g.threads;
  const Probe p = g.load_probe();
  ProgressLine progress("curve");
  in.progress = progress.callback(0, o.transient ? 0.05 : 1);
  const CurveResult r = velocity_amplitude_curve(p, in);
  // --coverage k: the worst case over the box [f_n +- k u(f_n)] x [xi +- k u(xi)] (bounds.hpp).
  std::optional<ParameterBox> box;
  std::vector<DeviationBound> bounds;
  std::optional<AllowableVelocity> allowable_bound;
  if (!o.coverage.empty()) {
    double k = 0;
    std::size_t used = 0;
    try {
      k = std::stod(o.coverage, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != o.coverage.size() || !(k > 0) || !std::isfinite(k))
      throw InputError("--coverage", o.coverage, "must be a coverage factor > 0 (a plain number), e.g. 2");
    box = uncertainty_box(p, k);
    for (const auto& c : r.points)
      bounds.push_back(steady_deviation_bound(p, *box, in.measure, in.amplitude_m, 2 * std::numbers::pi * c.frequency_hz));
    allowable_bound = allowable_velocity_bound(p, *box, in.measure, in.amplitude_m, in.spacing_m, in.tolerance_m);
  }
  // --transient: transient-included maxima over the first periods from rest (closed form).
  plot::TransientCurve tr;
  if (o.transient)
    tr = plot::transient_curve(p, in.amplitude_m, in.spacing_m, lo, hi, std::min<std::size_t>(in.points, 80),
                               o.transient_periods, g.threads, progress.callback(0.05, 1));
  progress.finish();
  if (!g.plot.empty()) {
    const auto fig = o.transient ? plot::transient_figure(p, in.amplitude_m, in.spacing_m,
                                                          {lo, lo + (hi - lo) / 3, lo + 2 * (hi - lo) / 3, hi},
                                                          o.transient_periods, tr, in.tolerance_m)
                     : box ? plot::curve_bound_figure(p, in, r, *box, bounds, *allowable_bound)
                                 : plot::curve_figure(p, in, r);
    plot::render(fig, g.plot, {g.keep_plot_script});
  }

  if (!g.output.empty()) {
    write_points_csv<CurvePoint>(g.output, r.points, curve_point_fields());
  }
  if (g.json) {
    nlohmann::json j = r;
    j["probe"] = p.name;
    j["surface_amplitude_m"] = in.amplitude_m;
    j["spacing_m"] = in.spacing_m;
    j["tolerance_m"] = in.tolerance_m;
    j["measure"] = to_string(in.measure);
    if (box) {
      j["coverage"] = box->coverage;
      j["natural_frequency_range_hz"] = {box->natural_frequency_lo_hz, box->natural_frequency_hi_hz};
      j["damping_ratio_range"] = {box->damping_ratio_lo, box->damping_ratio_hi};
      j["allowable_velocity_bound_m_s"] = json_number(allowable_bound->velocity_m_s);
      j["allowable_bound_status"] = to_string(allowable_bound->status);
      for (std::size_t i = 0; i < bounds.size(); ++i) {
        j["points"][i]["deviation_bound_m"] = json_number(bounds[i].deviation_m);
        j["points"][i]["deviation_bound_at_corner"] = bounds[i].at_corner;
      }
    }
    if (o.transient) {
      j["transient_periods"] = o.transient_periods;
      j["transient"] = nlohmann::json::array();
      for (std::size_t i = 0; i < tr.velocity_m_s.size(); ++i)
        j["transient"].push_back({{"velocity_m_s", tr.velocity_m_s[i]},
                                  {"max_indicated_height_m", tr.transient[i].max_indicated_m},
                                  {"amplitude_deviation_m", tr.transient[i].amplitude_deviation_m},
                                  {"form_deviation_m", tr.transient[i].form_deviation_m},
                                  {"steady_amplitude_deviation_m", tr.steady_deviation_m[i]}});
    }
    if (!g.plot.empty()) j["plot_file"] = g.plot;
    print_json(j);
    return;
  }
  auto L = [](double v) { return format_quantity(v, Quantity::length); };
  auto V = [](double v) { return std::isfinite(v) ? format_quantity(v, Quantity::velocity) : std::string("unbounded"); };
  fmt::print("velocity-amplitude curve: probe {}, sine amplitude {} ({} peak-to-valley), spacing {}\n", p.name,
             L(in.amplitude_m), L(2 * in.amplitude_m), L(in.spacing_m));
  if (std::isfinite(r.resonance_velocity_m_s))
    fmt::print("  resonance velocity   {}  (f = {:.6g} Hz)\n", V(r.resonance_velocity_m_s),
               r.resonance_velocity_m_s / in.spacing_m);
  else
    fmt::print("  resonance velocity   none  (|H| has no peak: xi = {:.4g} >= 1/sqrt 2)\n", p.damping_ratio);
  fmt::print("  allowable velocity   {}  for |{} deviation| <= {}{}\n", V(r.allowable.velocity_m_s),
             to_string(in.measure), L(in.tolerance_m),
             r.allowable.status == AllowableStatus::ok ? "" : " (" + r.allowable.message + ")");
  if (box)
    fmt::print("  under uncertainty    coverage k = {}: f_n in [{:.6g}, {:.6g}] Hz, xi in [{:.4g}, {:.4g}]: allowable velocity {}\n",
               box->coverage, box->natural_frequency_lo_hz, box->natural_frequency_hi_hz, box->damping_ratio_lo,
               box->damping_ratio_hi, V(allowable_bound->velocity_m_s));
  for (const auto& s : r.stages)
    fmt::print("  stage {:<3}           {} .. {}\n", roman(s.stage), V(s.from_m_s), V(s.to_m_s));
  fmt::print("  {:>12} {:>10} {:>14} {:>14} {:>14} {:>14}\n", "v [mm/s]", "f [Hz]", "A_m [um]", "A_m-A [um]",
             "form [um]", "form-lag [um]");
  const std::size_t step = std::max<std::size_t>(1, r.points.size() / 12);
  for (std::size_t i = 0; i < r.points.size(); i += step) {
    const auto& c = r.points[i];
    fmt::print("  {:>12.5g} {:>10.5g} {:>14.6g} {:>14.6g} {:>14.6g} {:>14.6g}\n", c.velocity_m_s * 1e3, c.frequency_hz,
               c.amplitude_m * 1e6, c.amplitude_deviation_m * 1e6, c.form_deviation_m * 1e6, c.form_lag_deviation_m * 1e6);
  }
  if (o.transient) {
    fmt::print("  start-up from rest, first {} periods: {:>12} {:>22} {:>18}\n", o.transient_periods, "v [mm/s]",
               "max z_indicated - A [um]", "steady [um]");
    const std::size_t ts = std::max<std::size_t>(1, tr.velocity_m_s.size() / 8);
    for (std::size_t i = 0; i < tr.velocity_m_s.size(); i += ts)
      fmt::print("  {:>50.5g} {:>22.6g} {:>18.6g}\n", tr.velocity_m_s[i] * 1e3,
                 tr.transient[i].amplitude_deviation_m * 1e6, tr.steady_deviation_m[i] * 1e6);
  }
  if (!g.output.empty()) fmt::print("  {} points written to {}\n", r.points.size(), g.output);
  if (!g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
}

const CommandRegistration reg_curve(20, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<CurveOptions>();
  auto* sub = app.add_subcommand("curve", "Velocity-amplitude curve of a sine surface: stages, resonance, allowable velocity");
  sub->add_option("--amplitude", o->amplitude, "Sine semi-amplitude A, e.g. 40um");
  sub->add_option("--peak-to-valley", o->peak_to_valley, "Sine peak-to-valley height 2A, e.g. 80um");
  sub->add_option("--spacing", o->spacing, "Sine spacing (period) l, e.g. 2mm")->required();
  sub->add_option("--velocities", o->velocities, "Velocity range LOW:HIGH, e.g. 2mm/s:600mm/s")->capture_default_str();
  sub->add_option("--points", o->points, "Number of velocities (linearly spaced)")->capture_default_str()->check(CLI::Range(2, 100000000));
  sub->add_option("--tolerance", o->tolerance, "Deviation tolerance, e.g. 1um")->capture_default_str();
  sub->add_option("--measure", o->measure, "Deviation measure: amplitude (the paper's), form or form-lag")->capture_default_str();
  sub->add_option("--coverage", o->coverage,
                  "Coverage factor k: also the deviation bound over the probe's uncertainty box f_n +- k u(f_n), xi +- k u(xi) "
                  "(the probe file's [uncertainty], from identify), and the allowable velocity under it");
  sub->add_flag("--transient", o->transient,
                "Also the start-up oscillation from rest (paper Fig. 4a): transient-included maxima, and the figure");
  sub->add_option("--transient-periods", o->transient_periods, "Periods from rest for --transient")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  sub->callback([&g, o] { with_fields(field_flags(*o), [&] { run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

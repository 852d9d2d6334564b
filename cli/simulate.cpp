// scanbound simulate: exact simulation of what the probe indicates for a surface scanned with a motion.
#include "scanbound/deviation.hpp"
#include "scanbound/analysis.hpp"
#include "scanbound/bounds.hpp"
#include "scanbound/simulate.hpp"

#include "common.hpp"
#include "progress.hpp"
#include "scanbound/plot.hpp"

namespace scanbound::cli {
namespace {

struct SimulateOptions {
  std::string surface = "paper-sine", motion = "uniform:velocity=30mm/s", length, time_step, tolerance, cutoff;
  std::string coverage;  // --coverage k: the worst case over the probe's uncertainty box (bounds.hpp)
  bool step_at_samples = false;  // --step-at-samples: SimulationOptions::step_at_samples
  ProfileFileFlags profile;  // --row, --column, --fill-gaps, --max-gap (X3P files)
};

// The library's fields as this command's flags (cli/common.hpp with_fields).
FieldFlags field_flags(const SimulateOptions& o) {
  return {{"SimulationOptions.length_m", "--length", o.length},
          {"SimulationOptions.time_step_s", "--time-step", o.time_step},
          {"SimulationOptions.step_at_samples", "--step-at-samples"},
          {"SimulationOptions.local_cutoff_m", "--cutoff", o.cutoff},
          {"cutoff", "--cutoff", o.cutoff},  // mean_line_surface's argument
          {"SimulationOptions.keep_series = false", "no -o and no --plot"},
          {"measure", "--measure"},
          {"coverage", "--coverage", o.coverage},
          {"Probe.uncertainty", "--probe"}};
}

// --cutoff and --time-step as the simulation's options (the local estimate is always asked for).
SimulationOptions simulation_options(const SimulateOptions& o, const Surface& s, double length) {
  SimulationOptions opt;
  opt.length_m = length;
  opt.local_estimate = true;
  if (!o.cutoff.empty()) {
    if (o.cutoff == "0" || o.cutoff == "none") {
      opt.local_cutoff_m = 0;
    } else {
      opt.local_cutoff_m = positive_quantity_option(o.cutoff, Quantity::length, "--cutoff");
      const SampledProfile* sp = s.sampled();
      if (sp && opt.local_cutoff_m > s.length())
        throw InputError("--cutoff", format_quantity(*opt.local_cutoff_m, Quantity::length),
                         fmt::format("is longer than the profile ({}): give a shorter cutoff, or none",
                                     format_quantity(s.length(), Quantity::length)));
    }
  }
  if (!o.time_step.empty()) opt.time_step_s = positive_quantity_option(o.time_step, Quantity::time, "--time-step");
  opt.step_at_samples = o.step_at_samples;
  return opt;
}

// A plan records the probe and surface it was made for (its length is checked by the motion parser):
// name a difference, since the verified deviation holds only for those.
std::vector<std::string> plan_notes(const SimulateOptions& o, const Probe& p) {
  std::vector<std::string> notes;
  if (o.motion.starts_with("plan:")) {
    const CsvTable plan = read_csv(o.motion.substr(5));
    const std::string made_probe = plan.comment_value("probe"), made_surface = plan.comment_value("surface");
    if (!made_probe.empty() && made_probe != p.name)
      notes.push_back(fmt::format("the plan was made for probe {}, this is probe {}", made_probe, p.name));
    if (!made_surface.empty() && made_surface != o.surface)
      notes.push_back(fmt::format("the plan was made for surface {}, this is surface {}", made_surface, o.surface));
  }
  return notes;
}

void print_text(const Probe& p, const Surface& s, const Motion& m, double length, const SimulationResult& r,
                double tolerance, const std::vector<std::string>& notes, const std::vector<PeakHeight>& peaks,
                const GlobalOptions& g, const std::optional<ParameterBox>& box, const std::optional<SimulationBound>& bound,
                bool at_samples) {
  const double checked = bound ? bound->max_abs_deviation_m : r.max_abs_deviation_m;
  const bool exceeded = tolerance > 0 && !(checked <= tolerance);
  fmt::print("simulation: probe {}\n  surface  {}\n  motion   {}\n", p.name, s.description(), m.description());
  // Steps at the samples have lengths of their own: time_step_s is then the longest.
  fmt::print("  length {}, duration {}, {} {} {}\n", format_quantity(length, Quantity::length),
             format_quantity(r.duration_s, Quantity::time), r.samples,
             at_samples ? "samples, stepped at the profile's samples, the longest step" : "samples at dt =",
             format_quantity(r.time_step_s, Quantity::time));
  fmt::print("  max |e| = max |z_indicated - z_true| = {} at x = {}; rms {}\n", format_quantity(r.max_abs_deviation_m, Quantity::length),
             format_quantity(r.max_abs_deviation_position_m, Quantity::length),
             format_quantity(r.rms_deviation_m, Quantity::length));
  if (r.local_estimate_computed)
    fmt::print("  local quasi-static estimate max |e_local| = {} at x = {} (no ringing; valid well below f_n)\n"
               "    from {}\n",
               format_quantity(r.max_abs_local_deviation_m, Quantity::length),
               format_quantity(r.max_abs_local_deviation_position_m, Quantity::length), r.local_derivatives);
  else
    fmt::print("  local quasi-static estimate: not computed; derivatives {}\n", r.local_derivatives);
  if (box && bound)
    fmt::print("  under uncertainty (coverage k = {}: f_n in [{:.6g}, {:.6g}] Hz, xi in [{:.4g}, {:.4g}]): max |e| <= {} "
               "(worst model f_n = {:.6g} Hz, xi = {:.4g}{}, at x = {}; {} models simulated at dt = {})\n",
               box->coverage, box->natural_frequency_lo_hz, box->natural_frequency_hi_hz, box->damping_ratio_lo,
               box->damping_ratio_hi, format_quantity(bound->max_abs_deviation_m, Quantity::length),
               bound->natural_frequency_hz, bound->damping_ratio, bound->at_corner ? ", a corner" : "",
               format_quantity(bound->max_abs_deviation_position_m, Quantity::length), bound->models,
               format_quantity(bound->time_step_s, Quantity::time));
  if (tolerance > 0)
    fmt::print("  tolerance {}{}: {}\n", format_quantity(tolerance, Quantity::length),
               bound ? " (against the bound over the box)" : "", exceeded ? "EXCEEDED (exit code 3)" : "within");
  for (const auto& n : notes) fmt::print("  note: {}\n", n);
  if (!peaks.empty()) {
    fmt::print("  indicated peak height per period:\n");
    const std::size_t step = std::max<std::size_t>(1, peaks.size() / 10);
    for (std::size_t i = 0; i < peaks.size(); i += step)
      fmt::print("    A_{:<4} = {} at x = {}, v = {}\n", peaks[i].index,
                 format_quantity(peaks[i].indicated_height_m, Quantity::length, 8),
                 format_quantity(peaks[i].position_m, Quantity::length),
                 format_quantity(peaks[i].velocity_m_s, Quantity::velocity));
  }
  if (!g.output.empty()) fmt::print("  series written to {}\n", g.output);
  if (!g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
}

void run(GlobalOptions& g, const SimulateOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  const Surface s = load_surface_option(o.surface, o.profile);
  double length = o.length.empty() ? s.length() : positive_quantity_option(o.length, Quantity::length, "--length");
  if (!(length > 0))
    throw InputError("--length", o.length.empty() ? "(missing)" : o.length,
                     "is required for a surface without a natural length: give e.g. --length 10mm");
  if (s.sampled() && length > s.length() * (1 + 1e-12))
    throw InputError("--length", format_quantity(length, Quantity::length),
                     fmt::format("is longer than the sampled profile ({})", format_quantity(s.length(), Quantity::length)));
  const Motion m = with_option("--motion", [&] { return parse_motion_spec(o.motion, length); });
  SimulationOptions opt = simulation_options(o, s, length);
  // Only a written or plotted series is kept; the summary and the peaks stream (O(1) memory).
  opt.keep_series = !g.output.empty() || !g.plot.empty();
  opt.threads = g.threads;  // --threads: a run stepped at the samples prepares its steps on them (the same result)
  // The peaks are listed per period: a list of more than cli_listed_peaks_max would itself grow with
  // the run (and flood the output), so beyond that a note says so instead.
  constexpr double cli_listed_peaks_max = 20000;
  const double period = s.period();
  const bool list_peaks = period > 0 && length / period <= cli_listed_peaks_max;
  if (list_peaks) opt.peak_spacing_m = period;
  double tolerance = 0;
  if (!o.tolerance.empty()) tolerance = positive_quantity_option(o.tolerance, Quantity::length, "--tolerance");
  const Probe p = g.load_probe();
  std::vector<std::string> notes = plan_notes(o, p);
  if (period > 0 && !list_peaks)
    notes.push_back(fmt::format("the peak height per period is not listed: {:.3g} periods, more than {:g}; give a "
                                "--length of at most {} to list them",
                                length / period, cli_listed_peaks_max,
                                format_quantity(cli_listed_peaks_max * period, Quantity::length)));
  // A long run (1e8 samples: several seconds) shows its progress on a terminal's stderr (progress.hpp);
  // the coverage runs below do not report.
  ProgressLine progress("simulate");
  opt.progress = progress.callback();
  const SimulationResult r = simulate(p, s, m, opt);
  opt.progress = {};
  progress.finish();
  // --coverage k: the same scan simulated over the model box (bounds.hpp simulation_deviation_bound);
  // the tolerance is then checked against the bound.
  std::optional<ParameterBox> box;
  std::optional<SimulationBound> bound;
  if (!o.coverage.empty()) {
    box = uncertainty_box(p, coverage_option(o.coverage, "--coverage"));
    SimulationOptions bo = opt;
    bo.time_step_s = r.time_step_s;  // the nominal run's step (or --time-step) for every model
    bo.keep_series = false;          // only their summaries: each model's run streams
    bo.peak_spacing_m.reset();
    bound = simulation_deviation_bound(p, *box, s, m, bo);
  }
  const bool exceeded = tolerance > 0 && !((bound ? bound->max_abs_deviation_m : r.max_abs_deviation_m) <= tolerance);
  if (exceeded) g.exit_code = exit_status;
  const std::vector<PeakHeight>& peaks = r.peaks;
  if (!g.plot.empty()) {
    const std::string title = fmt::format("Simulation: probe {}, {}, {}", p.name, s.description(), m.description());
    if (box && bound) {
      // The worst model of the box simulated once more, with its series, at the bound's time step.
      SimulationOptions wo = opt;
      wo.time_step_s = bound->time_step_s;
      wo.peak_spacing_m.reset();
      const SimulationResult worst = simulate(probe_at(p, bound->natural_frequency_hz, bound->damping_ratio), s, m, wo);
      plot::render(plot::simulation_bound_figure(r, worst, *box, *bound, tolerance, title), g.plot, {g.keep_plot_script});
    } else {
      plot::render(plot::simulation_figure(r, tolerance, title), g.plot, {g.keep_plot_script});
    }
  }

  if (!g.output.empty()) {
    const auto& S = r.series;
    // z_true: the surface height under the tip; z_indicated: what the probe indicates (H(s) z_true);
    // e = z_indicated - z_true; e_local: the local quasi-static estimate of e.
    std::vector<std::string> header = {"t_s", "x_m", "v_m_s", "a_m_s2", "z_true_m", "z_indicated_m", "e_m", "e_local_m"};
    std::vector<const std::vector<double>*> columns = {&S.t, &S.x, &S.v, &S.a, &S.z, &S.z_m, &S.e, &S.e_local};
    if (!r.local_estimate_computed) {  // no local estimate (a sampled profile without a cutoff): no column
      header.pop_back();
      columns.pop_back();
    }
    write_series_csv(g.output, header, columns);
  }
  if (g.json) {
    nlohmann::json j = r;
    j["probe"] = p.name;
    j["surface"] = s.description();
    j["motion"] = m.description();
    j["length_m"] = length;
    if (box && bound) {
      j["coverage"] = box->coverage;
      j["natural_frequency_range_hz"] = {box->natural_frequency_lo_hz, box->natural_frequency_hi_hz};
      j["damping_ratio_range"] = {box->damping_ratio_lo, box->damping_ratio_hi};
      j["max_abs_deviation_bound_m"] = json_number(bound->max_abs_deviation_m);
      j["deviation_bound_position_m"] = json_number(bound->max_abs_deviation_position_m);
      j["deviation_bound_model"] = {{"natural_frequency_hz", bound->natural_frequency_hz},
                                    {"damping_ratio", bound->damping_ratio},
                                    {"at_corner", bound->at_corner}};
      j["models_simulated"] = bound->models;
    }
    if (tolerance > 0) {
      j["tolerance_m"] = tolerance;
      j["within_tolerance"] = !exceeded;
    }
    if (!g.output.empty()) j["series_file"] = g.output;
    if (!g.plot.empty()) j["plot_file"] = g.plot;
    if (!notes.empty()) j["notes"] = notes;
    // The key is always there: the list per period (empty for a surface without a period), or null
    // when there are too many periods to list (the note says so).
    j["peaks"] = (list_peaks || period <= 0) ? nlohmann::json(peaks) : nlohmann::json(nullptr);
    print_json(j);
    return;
  }
  print_text(p, s, m, length, r, tolerance, notes, peaks, g, box, bound, o.step_at_samples);
}

const CommandRegistration reg_simulate(40, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<SimulateOptions>();
  auto* sub = app.add_subcommand("simulate", "Exact simulation of the indicated profile for a surface and a motion");
  sub->add_option("--surface", o->surface,
                  "Surface: sine:amplitude=40um,spacing=2mm | bump:height=..,width=.. | paper-sine | paper-arc | "
                  "paper-runout | A+B | FILE.csv (header with units, e.g. x_mm,z_um) | FILE.x3p")
      ->capture_default_str();
  sub->add_option("--motion", o->motion,
                  "Motion: uniform:velocity=30mm/s | accel:acceleration=200mm/s^2,velocity=60mm/s | "
                  "trapezoid:velocity=..,acceleration=.. | scurve:velocity=..,acceleration=..,jerk=5m/s^3 | plan:FILE.csv | "
                  "log:FILE.csv (a logged motion, columns t and x with units, e.g. t_s,x_mm)")
      ->capture_default_str();
  add_profile_file_flags(sub, o->profile);
  sub->add_option("--length", o->length, "Scan length (default: the surface's own length)");
  sub->add_option("--time-step", o->time_step, "Time step (default: from w_n and the surface content)");
  sub->add_flag("--step-at-samples", o->step_at_samples,
               "Step from sample to sample of a sampled profile (each step its own length, at most --time-step or "
               "T_n/100): exact for the polyline, as plan verifies a sampled profile (docs/stream.md)");
  sub->add_option("--tolerance", o->tolerance,
                  "Tolerance to compare the deviation with, e.g. 1um (exceeded: exit code 3, the result still printed)");
  sub->add_option("--cutoff", o->cutoff,
                  "Sampled profiles: ISO 16610-21 Gaussian cutoff of the mean line whose slope and curvature the "
                  "local estimate uses (default 0.25 mm, as plan; none: no local estimate)");
  sub->add_option("--coverage", o->coverage,
                  "Coverage factor k, e.g. 2: also simulate the scan over the probe's uncertainty box f_n +- k u(f_n), "
                  "xi +- k u(xi) (the probe file's [uncertainty]) and report the worst max |e| (docs/bounds.md)");
  sub->callback([&g, o] { with_fields(field_flags(*o), [&] { run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

// scanbound compare: a measured scan against a reference (a scan or a surface spec), aligned by
// cross-correlation, and the statistics of the difference; --relative: scans of one surface at
// several velocities against the slowest (paper Fig. 14), with the model's prediction (docs/compare.md).
#include <algorithm>
#include <filesystem>

#include "common.hpp"
#include "scanbound/compare.hpp"
#include "scanbound/plot.hpp"
#include "scanbound/signal.hpp"
#include "scanbound/surface.hpp"

namespace scanbound::cli {
namespace {

struct CompareCliOptions {
  std::vector<std::string> files;
  bool relative = false, no_align = false, remove_line = false;
  std::string subtract, max_shift, bin_width, grid_step, min_overlap, velocities, column;
  ProfileFileFlags profile;  // --row, --fill-gaps, --max-gap (and --column as the x index) for FILE.x3p scans
  const CLI::Option* probe_option = nullptr;  // the global --probe, to know whether it was given
};

// Runs f(); an InputError it throws is named after the positional argument ("MEASURED a.csv ...").
template <class F>
auto compare_argument(const std::string& name, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    if (e.parameter().starts_with("--")) throw;  // an X3P flag (--row ...) names itself
    throw InputError(name + " " + e.parameter(), e.value(), e.rule());
  }
}

// The library's fields as this command's flags.
FieldFlags compare_field_flags(const CompareCliOptions& o) {
  return {{"CompareOptions.max_shift_m", "--max-shift", o.max_shift},
          {"CompareOptions.bin_width_m", "--bin-width", o.bin_width},
          {"CompareOptions.grid_step_m", "--grid-step", o.grid_step},
          {"CompareOptions.min_overlap", "--min-overlap", o.min_overlap},
          {"RelativeInput.velocities_m_s", "--velocities", o.velocities}};
}

// A scan: a multi-channel CSV when the probe has [channels] and the file has those columns (x column
// "x", else the first), a CSV column chosen by --column, else any surface file the surface loaders read.
SampledProfile compare_load_profile(const std::string& path, const Probe& probe, const std::string& column,
                                    const ProfileFileFlags& x3p) {
  if (is_x3p_file(path)) return load_scan_option(path, x3p_flags_with_column(x3p, column), path);
  if (path.ends_with(".csv") || path.ends_with(".CSV")) {
    const CsvTable tab = read_csv(path);
    const bool channels = column.empty() && probe.channels && has_channels(tab, *probe.channels);
    if (channels || !column.empty()) {
      const CsvColumn& xc = tab.has("x") ? tab.column("x", path) : tab.columns.front();
      SampledProfile p;
      p.x = to_si(xc, Quantity::length, path);
      p.z = channels ? combine_channels(tab, *probe.channels, path) : to_si(tab.column(column, path), Quantity::length, path);
      require_strictly_increasing(p.x, path + " column x");
      return p;
    }
  }
  const Surface s = parse_surface_spec(path);
  if (!s.sampled())
    throw InputError(path, s.description(), "is no measured scan: give a profile file (CSV x_mm,z_um)");
  return *s.sampled();
}

// The reference: a scan file like the measured one, or any surface spec (paper-arc, sine:...).
Surface compare_load_reference(const std::string& spec, const Probe& probe, const std::string& column,
                               const ProfileFileFlags& x3p) {
  const bool file = spec.ends_with(".csv") || spec.ends_with(".CSV") || std::filesystem::exists(spec);
  if (file) return sampled_surface(compare_load_profile(spec, probe, column, x3p), "scan " + spec);
  return parse_surface_spec(spec);
}

CompareOptions compare_options(const CompareCliOptions& o) {
  CompareOptions c;
  c.align = !o.no_align;
  c.remove_line = o.remove_line;
  if (!o.max_shift.empty()) c.max_shift_m = quantity_option(o.max_shift, Quantity::length, "--max-shift");
  if (!o.bin_width.empty()) c.bin_width_m = positive_quantity_option(o.bin_width, Quantity::length, "--bin-width");
  if (!o.grid_step.empty()) c.grid_step_m = positive_quantity_option(o.grid_step, Quantity::length, "--grid-step");
  if (!o.min_overlap.empty()) c.min_overlap = parse_number(o.min_overlap, "--min-overlap");
  return c;
}

std::string compare_stats_text(const DifferenceStats& s) {
  auto q = [](double v) { return format_quantity(v, Quantity::length, 4); };
  return fmt::format(
      "    mean {}, mean |d| {}, median {}, mode {} (bin {})\n    RMS {}, max |d| {}, 95th percentile of |d| {}, {} samples\n",
      q(s.mean_m), q(s.mean_abs_m), q(s.median_m), q(s.mode_m), q(s.mode_bin_width_m), q(s.rms_m), q(s.max_abs_m),
      q(s.p95_m), s.count);
}

std::string compare_alignment_text(const CompareResult& r) {
  std::string t = fmt::format("    shift {} (correlation {:.4f}), grid step {}", format_quantity(r.shift_m, Quantity::length, 5),
                              r.correlation, format_quantity(r.grid_step_m, Quantity::length));
  if (r.line_removed)
    t += fmt::format(", line removed (slope {:.4g}, offset {})", r.line_slope, format_quantity(r.line_offset_m, Quantity::length));
  if (r.subtracted) t += ", systematic map subtracted";
  return t + "\n";
}

// --row, --fill-gaps, --max-gap apply to the X3P arguments; without one they are an error.
void compare_check_x3p_flags(const CompareCliOptions& o, const std::vector<std::string>& args) {
  if (std::none_of(args.begin(), args.end(), [](const std::string& a) { return is_x3p_file(a); }))
    require_no_profile_file_flags(x3p_flags_with_column(o.profile, ""), "CSV scans or surface specs");
}

void run_pair(const GlobalOptions& g, const CompareCliOptions& o) {
  if (o.files.size() != 2)
    throw InputError(o.files.empty() ? "MEASURED" : "REFERENCE", fmt::format("{} file(s)", o.files.size()),
                     "compare takes MEASURED REFERENCE (two arguments); for scans at several velocities use --relative "
                     "SLOW FAST1 ...");
  if (!o.velocities.empty()) throw InputError("--velocities", o.velocities, "belongs to --relative SLOW FAST1 ...");
  const Probe probe = g.load_probe();
  compare_check_x3p_flags(o, {o.files[0], o.files[1], o.subtract});
  CompareInput in;
  in.options = compare_options(o);
  in.measured = compare_argument("MEASURED", [&] { return compare_load_profile(o.files[0], probe, o.column, o.profile); });
  in.reference = compare_argument("REFERENCE", [&] { return compare_load_reference(o.files[1], probe, o.column, o.profile); });
  if (!o.subtract.empty())
    in.subtract = is_x3p_file(o.subtract)
                      ? load_surface_option(o.subtract, x3p_flags_with_column(o.profile, o.column), "--subtract")
                      : with_option("--subtract", [&] { return parse_surface_spec(o.subtract); });
  const FieldFlags flags = [&] {
    FieldFlags f = compare_field_flags(o);
    f.push_back({"CompareInput.measured", "MEASURED", o.files[0]});
    f.push_back({"CompareInput.reference", "REFERENCE", o.files[1]});
    return f;
  }();
  const CompareResult r = with_fields(flags, [&] { return compare_scans(in); });

  // The figure is built before -o is written, so a figure that cannot be drawn leaves no output.
  finish_command(g, {.figure =
                         [&] {
                           plot::render(plot::compare_figure(r, fmt::format("{} against {}", o.files[0], o.files[1])),
                                        g.plot, {g.keep_plot_script});
                         },
                     .csv =
                         [&] {
                           write_series_csv(g.output, {"x_m", "difference_m"}, {&r.x_m, &r.difference_m});
                         },
                     .json =
                         [&] {
                           nlohmann::json j = r;
                           j["measured"] = o.files[0];
                           if (!o.subtract.empty()) j["subtract"] = o.subtract;
                           return j;
                         },
                     .text =
                         [&] {
                           fmt::print("{} against {} ({}):\n", o.files[0], o.files[1], r.reference);
                           fmt::print("{}", compare_alignment_text(r));
                           fmt::print("  difference d = measured - reference{}:\n",
                                      r.subtracted ? " - systematic map" : "");
                           fmt::print("{}", compare_stats_text(r.stats));
                         },
                     .output_key = "output_file",
                     .output_what = "difference"});
}

std::vector<double> compare_velocities(const std::string& text) {
  std::vector<double> v;
  std::size_t from = 0;
  while (from <= text.size()) {
    const std::size_t comma = std::min(text.find(',', from), text.size());
    v.push_back(positive_quantity_option(text.substr(from, comma - from), Quantity::velocity, "--velocities"));
    from = comma + 1;
  }
  return v;
}

void run_relative(const GlobalOptions& g, const CompareCliOptions& o) {
  if (o.files.size() < 2)
    throw InputError(o.files.empty() ? "SLOW" : "FAST1", "(missing)",
                     "--relative takes SLOW FAST1 [FAST2 ...]: the slowest scan, then one or more faster scans");
  if (!o.subtract.empty())
    throw InputError("--subtract", o.subtract, "is for MEASURED REFERENCE: scans of one surface share their systematic error");
  const Probe probe = g.load_probe();
  RelativeInput in;
  in.options = compare_options(o);
  compare_check_x3p_flags(o, o.files);
  in.slow = compare_argument("SLOW", [&] { return compare_load_profile(o.files[0], probe, o.column, o.profile); });
  for (std::size_t i = 1; i < o.files.size(); ++i) {
    in.fast.push_back(compare_argument(fmt::format("FAST{}", i),
                                       [&] { return compare_load_profile(o.files[i], probe, o.column, o.profile); }));
    in.names.push_back(o.files[i]);
  }
  if (!o.velocities.empty()) in.velocities_m_s = compare_velocities(o.velocities);
  const bool probe_given = o.probe_option && o.probe_option->count() > 0;
  if (probe_given) {
    if (o.velocities.empty())
      throw InputError("--velocities", "(missing)",
                       fmt::format("is required with --probe: one velocity per scan, the slow one first ({} values, e.g. "
                                   "5mm/s,30mm/s,60mm/s)", o.files.size()));
    in.probe = probe;
  }
  FieldFlags flags = compare_field_flags(o);
  flags.push_back({"RelativeInput.slow", "SLOW", o.files[0]});
  for (std::size_t i = 1; i < o.files.size(); ++i)
    flags.push_back({fmt::format("RelativeInput.fast[{}]", i - 1), fmt::format("FAST{}", i), o.files[i]});
  const RelativeResult r = with_fields(flags, [&] { return relative_deviation(in); });

  const auto csv = [&] {
    std::vector<double> scan, predicted, x, d;
    for (std::size_t i = 0; i < r.entries.size(); ++i) {
      const auto add = [&](const CompareResult& c, double pred) {
        for (std::size_t k = 0; k < c.x_m.size(); ++k) {
          scan.push_back(static_cast<double>(i + 1));
          predicted.push_back(pred);
          x.push_back(c.x_m[k]);
          d.push_back(c.difference_m[k]);
        }
      };
      add(r.entries[i].measured, 0);
      if (r.entries[i].predicted) add(*r.entries[i].predicted, 1);
    }
    write_series_csv(g.output, {"scan_1", "predicted_1", "x_m", "difference_m"}, {&scan, &predicted, &x, &d});
  };
  const auto json = [&] {
    nlohmann::json j = r;
    j["slow"] = o.files[0];
    for (std::size_t i = 0; i < r.entries.size(); ++i) j["entries"][i]["file"] = o.files[i + 1];
    j["probe"] = probe_given ? nlohmann::json(probe.name) : nlohmann::json(nullptr);
    return j;
  };
  const auto text = [&] {
    fmt::print("relative deviation against the slow scan {}{}:\n", o.files[0],
               r.slow_velocity_m_s > 0 ? " at " + format_quantity(r.slow_velocity_m_s, Quantity::velocity) : "");
    for (std::size_t i = 0; i < r.entries.size(); ++i) {
      const auto& e = r.entries[i];
      fmt::print("  {}{}:\n", o.files[i + 1],
                 e.velocity_m_s > 0 ? " at " + format_quantity(e.velocity_m_s, Quantity::velocity) : "");
      fmt::print("{}", compare_alignment_text(e.measured));
      fmt::print("{}", compare_stats_text(e.measured.stats));
      if (e.predicted) {
        fmt::print("    model (probe {}), the slow scan simulated at both velocities:\n", probe.name);
        fmt::print("{}", compare_stats_text(e.predicted->stats));
      }
    }
  };
  finish_command(g, {.figure =
                         [&] {
                           plot::render(plot::relative_figure(r, in.names,
                                                              fmt::format("Relative deviation against {}", o.files[0])),
                                        g.plot, {g.keep_plot_script});
                         },
                     .csv = csv,
                     .json = json,
                     .text = text,
                     .output_key = "output_file",
                     .output_what = "differences"});
}

void run(const GlobalOptions& g, const CompareCliOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  if (o.relative) return run_relative(g, o);
  run_pair(g, o);
}

const CommandRegistration reg_compare(75, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<CompareCliOptions>();
  o->probe_option = app.get_option("--probe");
  auto* sub = app.add_subcommand(
      "compare",
      "Compare a measured scan with a reference (a scan or a surface spec): align, subtract, statistics of the "
      "difference; --relative SLOW FAST1 ...: scans at several velocities against the slowest (paper Fig. 14)");
  sub->add_option("FILES", o->files,
                  "MEASURED REFERENCE (profiles x_mm,z_um; the reference may be a surface spec such as paper-arc), or with "
                  "--relative SLOW FAST1 [FAST2 ...]");
  sub->add_flag("--relative", o->relative, "Scans of one surface at several velocities: each against the first (slowest)");
  sub->add_flag("--no-align", o->no_align, "Do not shift the reference by cross-correlation");
  sub->add_option("--max-shift", o->max_shift, "Largest shift searched, e.g. 1mm (default: any with overlap)");
  sub->add_flag("--remove-line", o->remove_line, "Remove the least-squares line from the difference (an inclined scan)");
  sub->add_option("--subtract", o->subtract, "Systematic map subtracted from the difference (a profile file, or a spec such as paper-runout)");
  sub->add_option("--bin-width", o->bin_width, "Histogram bin of the mode, e.g. 0.05um (default: Freedman-Diaconis)");
  sub->add_option("--grid-step", o->grid_step, "Common grid step (default: the measured scan's median spacing)");
  sub->add_option("--min-overlap", o->min_overlap, "Fraction of the measured scan the aligned reference must cover (default 0.9)");
  sub->add_option("--velocities", o->velocities,
                  "--relative: the scans' velocities, the slow one first, e.g. 5mm/s,30mm/s,60mm/s; with --probe the "
                  "model's prediction is shown next to each");
  sub->add_option("--column", o->column,
                  "Height column of CSV scans (default z, else z_true; e.g. z_indicated); of an X3P surface: the x index");
  add_profile_file_flags(sub, o->profile, false);  // X3P: --column N is the x index
  sub->callback([&g, o] { with_fields(compare_field_flags(*o), [&] { run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

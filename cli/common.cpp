#include "common.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>

namespace scanbound::cli {

Probe GlobalOptions::load_probe() const {
  return with_option("--probe", [&] { return resolve_probe(probe); });
}

std::string with_flags(std::string text, const FieldFlags& flags) {
  std::vector<std::pair<std::string, std::string>> names;
  for (const auto& f : flags) names.emplace_back(f.field, f.flag);
  return rename_fields(std::move(text), names);
}

InputError with_flags(const InputError& e, const FieldFlags& flags) {
  const std::string& p = e.parameter();
  for (const auto& f : flags) {
    if (f.field.empty()) continue;
    const bool whole = p == f.field;
    const bool prefix = p.size() > f.field.size() && p.starts_with(f.field) &&
                        (p[f.field.size()] == ' ' || p[f.field.size()] == '.' || p[f.field.size()] == '[');
    if (!whole && !prefix) continue;
    const std::string parameter = f.flag + p.substr(f.field.size());
    const std::string value = whole && !f.text.empty() && e.value() != missing_value ? f.text : e.value();
    return InputError(parameter, value, with_flags(e.rule(), flags));
  }
  return InputError(p, e.value(), with_flags(e.rule(), flags));
}

void check_output_path(const std::string& path, const std::string& option,
                       const std::vector<std::string>& extensions) {
  if (path.empty()) return;
  namespace fs = std::filesystem;
  fs::path p(path);
  if (!extensions.empty()) {
    std::string ext = p.extension().string();
    bool ok = false;
    std::string list;
    for (const auto& e : extensions) {
      ok = ok || ext == e;
      list += (list.empty() ? "" : ", ") + e;
    }
    if (!ok) throw InputError(option, path, "has an unsupported extension: use " + list);
  }
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(option, path, fmt::format("cannot be written: folder '{}' does not exist", dir.string()));
  if (fs::is_directory(p, ec)) throw InputError(option, path, "is a directory: give a file name");
}

void write_series_csv(const std::string& path, const std::vector<std::string>& header,
                      const std::vector<const std::vector<double>*>& columns) {
  // The last check before a file (finite.hpp): the engines check their results where they are made,
  // so a NaN here is a series no engine check covers; it is refused, not written as "nan".
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::vector<double>& col = *columns[c];
    for (std::size_t r = 0; r < col.size(); ++r)
      if (!std::isfinite(col[r]))
        require_finite_result(col[r], fmt::format("-o column {} at row {}", c < header.size() ? header[c] : "?", r + 1),
                              [] { return std::string("these inputs"); });
  }
  write_csv_atomic(path, header, columns);
}

void finish_command(const GlobalOptions& g, const CommandOutputs& out) {
  const bool plot = !g.plot.empty() && out.figure, csv = !g.output.empty() && out.csv;
  nlohmann::json j;
  if (g.json) {
    j = out.json();
    if (!g.output.empty() && !out.output_key.empty()) j[out.output_key] = g.output;
    if (plot) j["plot_file"] = g.plot;
    check_json_finite(j);
  }
  if (plot) out.figure();
  if (csv) out.csv();
  if (g.json) {
    print_json(j);
    return;
  }
  out.text();
  if (csv) fmt::print("  {}written to {}\n", out.output_what.empty() ? "" : out.output_what + " ", g.output);
  if (plot) fmt::print("  figure written to {}\n", g.plot);
}

double amplitude_option(const std::string& amplitude, const std::string& peak_to_valley) {
  if (!amplitude.empty() && !peak_to_valley.empty())
    throw InputError("--amplitude", amplitude,
                     "and --peak-to-valley " + peak_to_valley + " are both given: give one of them");
  if (amplitude.empty() && peak_to_valley.empty())
    throw InputError("--amplitude", "(missing)",
                     "is required: give --amplitude (semi-amplitude, e.g. 40um) or --peak-to-valley (e.g. 80um)");
  double a = amplitude.empty() ? parse_quantity(peak_to_valley, Quantity::length, "--peak-to-valley") / 2
                               : parse_quantity(amplitude, Quantity::length, "--amplitude");
  if (!(a > 0))
    throw InputError(amplitude.empty() ? "--peak-to-valley" : "--amplitude",
                     amplitude.empty() ? peak_to_valley : amplitude, "must be > 0");
  return a;
}

namespace {
// The library's fields of X3PReadOptions as the flags that set them.
FieldFlags profile_file_field_flags(const ProfileFileFlags& f) {
  return {{"X3PProfileSelection.row", "--row", f.row},
          {"X3PProfileSelection.column", "--column", f.column},
          {"X3PReadOptions.selection.row", "--row", f.row},
          {"X3PReadOptions.selection.column", "--column", f.column},
          {"X3PReadOptions.gaps", "--fill-gaps", f.fill_gaps},
          {"GapOptions.fill", "--fill-gaps"},
          {"GapOptions.max_gap_m", "--max-gap", f.max_gap}};
}

std::optional<std::size_t> profile_index_option(const std::string& text, const std::string& option) {
  if (text.empty()) return std::nullopt;
  std::size_t v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size())
    throw InputError(option, text, "must be a 0-based index: a whole number >= 0 (the first row or column is 0)");
  return v;
}

void profile_note_gaps(const std::string& file, const GapReport& r) {
  if (const std::string s = r.summary(); !s.empty()) fmt::print(stderr, "note: {}: {}\n", file, s);
}
}  // namespace

void add_profile_file_flags(CLI::App* sub, ProfileFileFlags& f, bool with_column) {
  sub->add_option("--row", f.row, "X3P surface: the profile along x at this row (y index, 0-based)");
  if (with_column) sub->add_option("--column", f.column, "X3P surface: the profile along y at this column (x index, 0-based)");
  sub->add_option("--fill-gaps", f.fill_gaps,
                  "X3P missing points inside the profile: none (an error naming the gap; default) or linear (bridged)");
  sub->add_option("--max-gap", f.max_gap, "With --fill-gaps linear: the longest gap bridged, e.g. 20um (default: no limit)");
}

X3PReadOptions x3p_read_options(const ProfileFileFlags& f) {
  X3PReadOptions o;
  o.selection.row = profile_index_option(f.row, "--row");
  o.selection.column = profile_index_option(f.column, "--column");
  if (f.fill_gaps == "linear") o.gaps.fill = GapFill::linear;
  else if (!f.fill_gaps.empty() && f.fill_gaps != "none")
    throw InputError("--fill-gaps", f.fill_gaps, "must be none or linear");
  if (!f.max_gap.empty()) {
    if (o.gaps.fill != GapFill::linear)
      throw InputError("--max-gap", f.max_gap, "applies with --fill-gaps linear only (it limits the bridged gaps)");
    o.gaps.max_gap_m = positive_quantity_option(f.max_gap, Quantity::length, "--max-gap");
  }
  return o;
}

Surface load_surface_option(const std::string& spec, const ProfileFileFlags& f, const std::string& option) {
  const X3PReadOptions opt = x3p_read_options(f);
  const LoadedSurface s = with_option(option, [&] {
    return with_fields(profile_file_field_flags(f), [&] { return parse_surface_spec(spec, opt); });
  });
  profile_note_gaps(spec, s.gaps);
  return s.surface;
}

bool is_x3p_file(const std::string& file) { return file.ends_with(".x3p"); }

std::optional<std::pair<std::string, std::string>> given_profile_file_flag(const ProfileFileFlags& f) {
  if (!f.row.empty()) return std::pair<std::string, std::string>{"--row", f.row};
  if (!f.column.empty()) return std::pair<std::string, std::string>{"--column", f.column};
  if (!f.fill_gaps.empty()) return std::pair<std::string, std::string>{"--fill-gaps", f.fill_gaps};
  if (!f.max_gap.empty()) return std::pair<std::string, std::string>{"--max-gap", f.max_gap};
  return std::nullopt;
}

void require_no_profile_file_flags(const ProfileFileFlags& f, const std::string& what) {
  if (const auto given = given_profile_file_flag(f))
    throw InputError(given->first, given->second, fmt::format("applies to X3P files only, not to {}", what));
}

ProfileFileFlags x3p_flags_with_column(const ProfileFileFlags& f, const std::string& column) {
  ProfileFileFlags g = f;
  g.column = column;
  return g;
}

X3PLoadedProfile load_x3p_profile_option(const std::string& file, const ProfileFileFlags& f) {
  const X3PReadOptions opt = x3p_read_options(f);
  X3PLoadedProfile p = with_fields(profile_file_field_flags(f), [&] { return load_x3p_profile(file, opt); });
  profile_note_gaps(file, p.gaps);
  return p;
}

SampledProfile load_scan_option(const std::string& file, const ProfileFileFlags& f, const std::string& option) {
  const Surface s = load_surface_option(file, f, option);
  if (!s.sampled())
    throw InputError(option, file, fmt::format("is {}, not a measured scan: give a profile file (CSV x_mm,z_um or FILE.x3p)",
                                               s.description()));
  return *s.sampled();
}

ClosedProfile load_closed_profile_option(const std::string& spec, const ClosedX3PFlags& x3p, const std::string& option) {
  if (!is_x3p_file(spec)) {
    for (const auto& [flag, text] : {std::pair<const char*, const std::string&>{"--nominal-radius", x3p.nominal_radius},
                                     {"--x3p-angle", x3p.angle}})
      if (!text.empty()) throw InputError(flag, text, fmt::format("applies to an X3P closed profile only, not to '{}'", spec));
    return with_option(option, [&] { return parse_closed_profile_spec(spec); });
  }
  if (x3p.nominal_radius.empty())
    throw InputError("--nominal-radius", "(missing)",
                     fmt::format("is required for the X3P closed profile '{}': its z is the radius deviation r - R_0 from the "
                                 "nominal radius R_0, e.g. --nominal-radius 10mm",
                                 spec));
  const double r0 = parse_quantity(x3p.nominal_radius, Quantity::length, "--nominal-radius");
  if (!(r0 > 0)) throw InputError("--nominal-radius", x3p.nominal_radius, "must be a radius > 0");
  std::optional<X3PAngleUnit> unit;
  if (x3p.angle == "rad") unit = X3PAngleUnit::rad;
  else if (x3p.angle == "deg") unit = X3PAngleUnit::deg;
  else if (!x3p.angle.empty())
    throw InputError("--x3p-angle", x3p.angle, "must be rad or deg (how the file's CX positions are read as the angle)");
  try {
    return load_closed_profile_x3p(spec, r0, unit);
  } catch (const InputError& e) {
    if (e.parameter() == "angle_unit") throw InputError("--x3p-angle", "(not given)", e.rule());
    if (e.parameter() == "nominal_radius_m") throw InputError("--nominal-radius", x3p.nominal_radius, e.rule());
    if (e.parameter().starts_with(spec)) throw InputError(option + " " + e.parameter(), e.value(), e.rule());
    throw;
  }
}

UniformSignal load_recording(const GlobalOptions& global, const std::string& file, const SignalOptions& so,
                             const std::string& column, const std::string& time_column, const ProfileFileFlags& f) {
  if (!is_x3p_file(file)) {
    require_no_profile_file_flags(x3p_flags_with_column(f, ""), fmt::format("'{}'", file));
    // A multi-channel CSV combined by the probe's [channels] calibration (docs/compare.md).
    if (column.empty()) {
      const Probe p = global.load_probe();
      if (p.channels && has_channels(read_csv(file), *p.channels))
        return load_channel_signal_csv(file, *p.channels, so, time_column);
    }
    return load_signal_csv(file, so, column, time_column);
  }
  if (!time_column.empty())
    throw InputError("--time-column", time_column, "does not apply to an X3P file: its profile axis is the time axis");
  // signal.hpp load_signal_x3p, with the gap report said: the profile's axis is time [s].
  const X3PLoadedProfile p = load_x3p_profile_option(file, x3p_flags_with_column(f, column));
  return make_uniform_signal(p.x, p.z, so, p.description);
}

}  // namespace scanbound::cli


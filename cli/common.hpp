#pragma once
// Helpers shared by the subcommands: option values with units, JSON numbers, CSV output.
#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "command.hpp"
#include "scanbound/error.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/io.hpp"
#include "scanbound/json.hpp"
#include "scanbound/roundness.hpp"
#include "scanbound/signal.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/units.hpp"

namespace scanbound::cli {


// Parses a required option with units; the parameter is named as the user wrote it ("--spacing").
inline double quantity_option(const std::string& text, Quantity q, const std::string& option) {
  if (text.empty())
    throw InputError(option, "(missing)",
                     fmt::format("is required: give a {} with units ({})", quantity_name(q), accepted_units(q)));
  return parse_quantity(text, q, option);
}

// Same, and the value must be > 0.
inline double positive_quantity_option(const std::string& text, Quantity q, const std::string& option) {
  const double v = quantity_option(text, q, option);
  if (!(v > 0)) throw InputError(option, text, fmt::format("must be a {} > 0", quantity_name(q)));
  return v;
}

// A coverage factor k (a plain number > 0, e.g. 2: the model box f_n +- k u(f_n), xi +- k u(xi); bounds.hpp).
inline double coverage_option(const std::string& text, const std::string& option) {
  double k = 0;
  std::size_t used = 0;
  try {
    k = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size() || !(k > 0) || !std::isfinite(k))
    throw InputError(option, text.empty() ? "(missing)" : text, "must be a coverage factor > 0 (a plain number), e.g. 2");
  return k;
}

// Runs f(); an InputError it throws is re-thrown with the option's name in front of its parameter,
// so "file 'x.csv' does not exist" reads "--surface file 'x.csv' does not exist".
template <class F>
auto with_option(const std::string& option, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    if (e.parameter().starts_with("--")) throw;
    const std::string word = option.starts_with("--") ? option.substr(2) : option;  // "--motion" -> "motion"
    if (e.parameter().starts_with(word))
      throw InputError(option + e.parameter().substr(word.size()), e.value(), e.rule());
    throw InputError(option + " " + e.parameter(), e.value(), e.rule());
  }
}

// One command's map from the library's field names, as its errors name them
// ("PlanInput.max_velocity_m_s"), to the flag that sets the field ("--max-velocity") and the text the
// user gave for it (shown instead of the library's SI value; empty = keep the library's value).
// This is the one place where a command maps fields to flags: the library never names a flag.
struct FieldFlag {
  std::string field;
  std::string flag;
  std::string text = {};
};
using FieldFlags = std::vector<FieldFlag>;

// The error re-worded for the command line: a parameter that is one of the fields (or starts with
// "field ", "field." or "field[") is named by its flag, and every field named in the rule is replaced
// by its flag. Errors naming no listed field come back unchanged.
InputError with_flags(const InputError& e, const FieldFlags& flags);
// The same for a message the library wrote (PlanResult::message, ...): field names become flags.
std::string with_flags(std::string text, const FieldFlags& flags);

// PlanInput's fields as `plan`'s flags (cli/plan.cpp); `report` names the plan's fields the same way.
const FieldFlags& plan_flags();

// Runs f(); an InputError it throws is re-thrown through with_flags.
template <class F>
auto with_fields(const FieldFlags& flags, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    throw with_flags(e, flags);
  }
}

// Checks, before any work, that an output path can be written (folder exists) so a failure comes
// before the computation; the file itself is written atomically afterwards.
void check_output_path(const std::string& path, const std::string& option,
                       const std::vector<std::string>& extensions);

// Writes series columns (header cells carry their units, values SI) to `path` atomically.
void write_series_csv(const std::string& path, const std::vector<std::string>& header,
                      const std::vector<const std::vector<double>*>& columns);

// The end of a command that draws a figure (--plot), writes a CSV (-o) and prints JSON (--json) or
// text (compare, contact, spectrum). In this order: the JSON is made and checked finite (a refused
// result writes nothing), the figure is rendered, the CSV written, and the JSON printed, or the text
// followed by a line per file written ("  difference written to F", "  figure written to F").
struct CommandOutputs {
  std::function<void()> figure;          // renders --plot; empty = the command draws none
  std::function<void()> csv;             // writes -o
  std::function<nlohmann::json()> json;  // the JSON object, without the file keys
  std::function<void()> text;            // the text, without the file lines
  std::string output_key;                // the JSON key naming the -o file ("" = none)
  std::string output_what;               // what -o holds, for its line ("" = "  written to F")
};
void finish_command(const GlobalOptions& g, const CommandOutputs& out);

// Rows of result structs as CSV, one column per member of the json part's shared table
// (json.hpp curve_point_fields, ...), so a column and its JSON key are the same name.
template <class Point>
void write_points_csv(const std::string& path, const std::vector<Point>& points, const PointFields<Point>& columns) {
  std::vector<std::vector<double>> values(columns.size());
  std::vector<std::string> header;
  std::vector<const std::vector<double>*> refs;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    values[k].reserve(points.size());
    for (const auto& pt : points) values[k].push_back(pt.*(columns[k].second));
    header.push_back(columns[k].first);
    refs.push_back(&values[k]);
  }
  write_series_csv(path, header, refs);
}

// "amplitude" / "peak-to-valley" pair: exactly one must be given; returns the semi-amplitude [m].
double amplitude_option(const std::string& amplitude, const std::string& peak_to_valley);
// The flag of that pair the user gave (--peak-to-valley only when it alone was given), for FieldFlags.
inline const char* amplitude_flag(const std::string& amplitude, const std::string& peak_to_valley) {
  return amplitude.empty() && !peak_to_valley.empty() ? "--peak-to-valley" : "--amplitude";
}

// --row, --column, --fill-gaps, --max-gap: which profile of an X3P file, and what to do with its
// missing points (docs/x3p.md). The texts as given; parsed by x3p_read_options.
struct ProfileFileFlags {
  std::string row, column, fill_gaps, max_gap;
};
// Declares the flags on a command. with_column = false for a command whose --column already names a
// CSV column (identify, spectrum): there --column N selects the X3P column too (load_recording).
void add_profile_file_flags(CLI::App* sub, ProfileFileFlags& f, bool with_column = true);
// The flags as the library's options; a bad value names its flag.
X3PReadOptions x3p_read_options(const ProfileFileFlags& f);
// The surface of a --surface spec: FILE.x3p through the flags, anything else through
// parse_surface_spec (then a given --row/--column/--fill-gaps is an error). Missing points that were
// trimmed or bridged are said on stderr ("note: ...") and in the surface's description.
Surface load_surface_option(const std::string& spec, const ProfileFileFlags& f, const std::string& option = "--surface");
// True for a FILE.x3p argument (the extension the surface and signal loaders read as X3P).
bool is_x3p_file(const std::string& file);
// The first of --row, --column, --fill-gaps, --max-gap that was given, as (flag, text); none if none.
std::optional<std::pair<std::string, std::string>> given_profile_file_flag(const ProfileFileFlags& f);
// Refuses X3P flags for a run in which no argument is an X3P file: "--row '3' applies to X3P files only".
void require_no_profile_file_flags(const ProfileFileFlags& f, const std::string& what);
// For a command whose --column names a CSV column (identify, spectrum, compare, compensate): the flags
// with that --column as the X3P column index (x index of a surface, 0-based).
ProfileFileFlags x3p_flags_with_column(const ProfileFileFlags& f, const std::string& column);
// The profile of FILE.x3p through the flags (x3p.hpp load_x3p_profile): a bad flag value or a row,
// column or gap the file refuses names its flag; trimmed or bridged points are said on stderr.
X3PLoadedProfile load_x3p_profile_option(const std::string& file, const ProfileFileFlags& f);
// A scan file as a sampled profile: FILE.x3p through the flags, any other through parse_surface_spec
// (a profile file); `option` names the argument in errors ("MEASURED", "--subtract").
SampledProfile load_scan_option(const std::string& file, const ProfileFileFlags& f, const std::string& option);
// --nominal-radius and --x3p-angle: how an X3P profile is read as a closed profile (roundness.hpp
// load_closed_profile_x3p: CX the angle, z the radius deviation from the nominal radius).
struct ClosedX3PFlags {
  std::string nominal_radius, angle;
};
// A closed profile (roundness): FILE.x3p through load_closed_profile_x3p with the flags (a bad value
// names its flag), anything else through parse_closed_profile_spec (then a given flag is an error).
ClosedProfile load_closed_profile_option(const std::string& spec, const ClosedX3PFlags& x3p = {},
                                         const std::string& option = "--surface");
// A recording: FILE.x3p (--column is then the X3P column index, --time-column does not apply) or a CSV;
// a multi-channel CSV is combined by the probe's [channels] calibration when the probe (--probe) has
// one, no --column is given and the file has every channel column (docs/compare.md).
UniformSignal load_recording(const GlobalOptions& global, const std::string& file, const SignalOptions& so,
                             const std::string& column, const std::string& time_column, const ProfileFileFlags& f);

}  // namespace scanbound::cli


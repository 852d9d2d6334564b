#include "common.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace scanbound::cli {

Probe GlobalOptions::load_probe() const {
  return with_option("--probe", [&] { return resolve_probe(probe); });
}

UniformSignal load_recording(const GlobalOptions& g, const std::string& path, const SignalOptions& opt,
                             const std::string& column, const std::string& time_column) {
  if (column.empty()) {
    const Probe p = g.load_probe();
    if (p.channels && has_channels(read_csv(path), *p.channels))
      return load_channel_signal_csv(path, *p.channels, opt, time_column);
  }
  return load_signal_csv(path, opt, column, time_column);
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
  write_csv_atomic(path, header, columns);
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

}  // namespace scanbound::cli

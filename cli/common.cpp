#include "common.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace scanbound::cli {

Probe GlobalOptions::load_probe() const {
  return with_option("--probe", [&] { return resolve_probe(probe); });
}

namespace {
// Replaces every whole occurrence of `field` in `text` by `flag` (a field name followed by a letter,
// digit or '_' is another field).
std::string replace_field(std::string text, const std::string& field, const std::string& flag) {
  if (field.empty()) return text;
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t at = text.find(field); at != std::string::npos; at = text.find(field, at)) {
    const std::size_t end = at + field.size();
    if ((at > 0 && (word(text[at - 1]) || text[at - 1] == '.')) || (end < text.size() && word(text[end]))) {
      at = end;
      continue;
    }
    text.replace(at, field.size(), flag);
    at += flag.size();
  }
  return text;
}
}  // namespace

std::string with_flags(std::string text, const FieldFlags& flags) {
  // Longest field first, so "PlanInput.max_velocity_m_s" is not taken for a shorter one it contains.
  std::vector<const FieldFlag*> order;
  for (const auto& f : flags) order.push_back(&f);
  std::stable_sort(order.begin(), order.end(),
                   [](const FieldFlag* a, const FieldFlag* b) { return a->field.size() > b->field.size(); });
  // Only identifier-like fields ("PlanInput.tolerance_m", "spacing_m") are replaced in prose: a plain
  // word such as "window" or "measure" is also an English word there.
  for (const FieldFlag* f : order)
    if (f->field.find_first_of("._") != std::string::npos) text = replace_field(std::move(text), f->field, f->flag);
  return text;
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
  write_file_atomic(path, format_csv(header, columns));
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

#include "scanbound/units.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "scanbound/error.hpp"

namespace scanbound {

namespace {

struct UnitEntry {
  const char* name;
  double factor;  // SI value of one unit
};

const std::vector<UnitEntry>& units_of(Quantity q) {
  static const std::vector<UnitEntry> length = {
      {"nm", 1e-9}, {"um", 1e-6}, {"mm", 1e-3}, {"cm", 1e-2}, {"m", 1.0}};
  static const std::vector<UnitEntry> velocity = {
      {"um/s", 1e-6}, {"mm/s", 1e-3}, {"cm/s", 1e-2}, {"m/s", 1.0},
      {"mm/min", 1e-3 / 60}, {"cm/min", 1e-2 / 60}, {"m/min", 1.0 / 60}};
  static const std::vector<UnitEntry> acceleration = {
      {"um/s^2", 1e-6}, {"mm/s^2", 1e-3}, {"cm/s^2", 1e-2}, {"m/s^2", 1.0}, {"g", 9.80665}};
  static const std::vector<UnitEntry> jerk = {{"mm/s^3", 1e-3}, {"m/s^3", 1.0}, {"cm/s^3", 1e-2}};  // [1] is the example in messages
  static const std::vector<UnitEntry> frequency = {
      {"Hz", 1.0}, {"kHz", 1e3}, {"MHz", 1e6}, {"rad/s", 1.0 / (2 * std::numbers::pi)}};
  static const std::vector<UnitEntry> time = {
      {"ns", 1e-9}, {"us", 1e-6}, {"ms", 1e-3}, {"s", 1.0}, {"min", 60.0}};
  static const std::vector<UnitEntry> inertia = {
      {"kg*m^2", 1.0}, {"kg*mm^2", 1e-6}, {"g*mm^2", 1e-9}, {"g*cm^2", 1e-7}};
  static const std::vector<UnitEntry> rot_stiff = {
      {"N*m/rad", 1.0}, {"N*mm/rad", 1e-3}, {"mN*m/rad", 1e-3}};
  static const std::vector<UnitEntry> lin_stiff = {
      {"N/m", 1.0}, {"N/mm", 1e3}, {"N/um", 1e6}, {"mN/mm", 1.0}};
  static const std::vector<UnitEntry> rot_damp = {
      {"N*m*s/rad", 1.0}, {"N*mm*s/rad", 1e-3}, {"mN*m*s/rad", 1e-3}};
  static const std::vector<UnitEntry> angle = {
      {"rad", 1.0}, {"mrad", 1e-3}, {"deg", std::numbers::pi / 180}};
  // A rotation's speed n: 1 rpm = 2 pi / 60 rad/s, 1 rev/s = 2 pi rad/s. [1] is the example in messages.
  static const std::vector<UnitEntry> angular_velocity = {
      {"rad/s", 1.0}, {"rpm", 2 * std::numbers::pi / 60}, {"rev/s", 2 * std::numbers::pi},
      {"deg/s", std::numbers::pi / 180}};
  static const std::vector<UnitEntry> angular_acceleration = {
      {"rad/s^2", 1.0}, {"rpm/s", 2 * std::numbers::pi / 60}, {"rev/s^2", 2 * std::numbers::pi},
      {"deg/s^2", std::numbers::pi / 180}};
  static const std::vector<UnitEntry> force = {{"uN", 1e-6}, {"mN", 1e-3}, {"N", 1.0}};
  switch (q) {
    case Quantity::length: return length;
    case Quantity::velocity: return velocity;
    case Quantity::acceleration: return acceleration;
    case Quantity::jerk: return jerk;
    case Quantity::frequency: return frequency;
    case Quantity::time: return time;
    case Quantity::inertia: return inertia;
    case Quantity::rotational_stiffness: return rot_stiff;
    case Quantity::linear_stiffness: return lin_stiff;
    case Quantity::rotational_damping: return rot_damp;
    case Quantity::angle: return angle;
    case Quantity::angular_velocity: return angular_velocity;
    case Quantity::angular_acceleration: return angular_acceleration;
    case Quantity::force: return force;
  }
  return length;
}

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

// Canonical spelling: µ/μ -> u, '·' and ' ' -> '*' or removed, "²" -> "^2", "s2" -> "s^2".
std::string normalize_unit(std::string u) {
  auto replace_all = [&](const std::string& from, const std::string& to) {
    size_t pos = 0;
    while ((pos = u.find(from, pos)) != std::string::npos) {
      u.replace(pos, from.size(), to);
      pos += to.size();
    }
  };
  replace_all("\xC2\xB5", "u");   // µ MICRO SIGN
  replace_all("\xCE\xBC", "u");   // μ GREEK SMALL LETTER MU
  replace_all("\xC2\xB7", "*");   // · MIDDLE DOT
  replace_all("\xC2\xB2", "^2");  // ²
  replace_all("\xC2\xB3", "^3");  // ³
  replace_all(" ", "");
  replace_all("**", "^");
  if (u.size() >= 2 && (u.ends_with("s2") || u.ends_with("s3")) && !u.ends_with("^2") &&
      u.find('/') != std::string::npos)
    u.insert(u.end() - 1, '^');  // (an iterator and a char: g++ 12 warns falsely on insert(pos, "^"))
  if (u.ends_with("m2") && u.find('*') != std::string::npos) u.insert(u.end() - 1, '^');
  if (u == "hz" || u == "HZ") u = "Hz";
  if (u == "khz") u = "kHz";
  if (u == "sec") u = "s";
  return u;
}

}  // namespace

const char* quantity_name(Quantity q) {
  switch (q) {
    case Quantity::length: return "length";
    case Quantity::velocity: return "velocity";
    case Quantity::acceleration: return "acceleration";
    case Quantity::jerk: return "jerk";
    case Quantity::frequency: return "frequency";
    case Quantity::time: return "time";
    case Quantity::inertia: return "moment of inertia";
    case Quantity::rotational_stiffness: return "rotational stiffness";
    case Quantity::linear_stiffness: return "stiffness";
    case Quantity::rotational_damping: return "rotational damping";
    case Quantity::angle: return "angle";
    case Quantity::angular_velocity: return "angular velocity";
    case Quantity::angular_acceleration: return "angular acceleration";
    case Quantity::force: return "force";
  }
  return "quantity";
}

std::string accepted_units(Quantity q) {
  std::string s;
  for (const auto& u : units_of(q)) {
    if (!s.empty()) s += ", ";
    s += u.name;
  }
  if (q == Quantity::length || q == Quantity::velocity || q == Quantity::acceleration ||
      q == Quantity::time)
    s += " (µ may be written for u)";
  return s;
}

double unit_factor(std::string_view unit, Quantity q, std::string_view parameter) {
  std::string u = normalize_unit(trim(unit));
  for (const auto& e : units_of(q))
    if (u == e.name) return e.factor;
  throw InputError(std::string(parameter), std::string(unit),
                   fmt::format("has an unknown {} unit: use one of {}", quantity_name(q),
                               accepted_units(q)));
}

bool is_known_unit(std::string_view unit) {
  const std::string u = normalize_unit(trim(unit));
  for (const char* extra : {"1", "1/s", "m2/Hz", "m^2/Hz", "um2/Hz", "um^2/Hz"})
    if (u == extra) return true;
  for (Quantity q : {Quantity::length, Quantity::velocity, Quantity::acceleration, Quantity::jerk,
                     Quantity::frequency, Quantity::time, Quantity::inertia, Quantity::rotational_stiffness,
                     Quantity::linear_stiffness, Quantity::rotational_damping, Quantity::angle,
                     Quantity::angular_velocity, Quantity::angular_acceleration, Quantity::force})
    for (const auto& e : units_of(q))
      if (u == e.name) return true;
  return false;
}

double parse_quantity(std::string_view text_in, Quantity q, std::string_view parameter) {
  std::string text = trim(text_in);
  const std::string param(parameter);
  if (text.empty())
    throw InputError(param, text, fmt::format("is empty: give a {} with a unit, e.g. 1{}",
                                              quantity_name(q), units_of(q)[1].name));
  // Longest numeric prefix.
  double value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (*begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin) {
    // from_chars does not accept "nan"/"inf" with a unit reliably on every library: detect them.
    std::string lower;
    for (char c : text) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower.starts_with("nan") || lower.starts_with("inf") || lower.starts_with("-inf"))
      throw InputError(param, text, "is not a finite number");
    throw InputError(param, text,
                     fmt::format("is not a {} (a number followed by a unit: {})", quantity_name(q),
                                 accepted_units(q)));
  }
  if (!std::isfinite(value)) throw InputError(param, text, "is not a finite number");
  std::string unit = trim(std::string_view(ptr, static_cast<size_t>(end - ptr)));
  if (unit.empty())
    throw InputError(param, text,
                     fmt::format("is a bare number: a {} needs a unit, one of {}", quantity_name(q),
                                 accepted_units(q)));
  return value * unit_factor(unit, q, parameter);
}

std::pair<double, double> parse_range(std::string_view text, Quantity q, std::string_view parameter,
                                      bool positive_only) {
  std::string t = trim(text);
  auto colon = t.find(':');
  if (colon == std::string::npos)
    throw InputError(std::string(parameter), t,
                     fmt::format("is not a range: write LOW:HIGH with units, e.g. 2{0}:600{0}",
                                 units_of(q)[1].name));
  double lo = parse_quantity(std::string_view(t).substr(0, colon), q, parameter);
  double hi = parse_quantity(std::string_view(t).substr(colon + 1), q, parameter);
  if (positive_only && lo <= 0)
    throw InputError(std::string(parameter), t, "must start above zero");
  if (!(hi > lo))
    throw InputError(std::string(parameter), t, "must have its upper end above its lower end");
  return {lo, hi};
}

double parse_number(std::string_view text_in, std::string_view parameter) {
  std::string text = trim(text_in);
  double value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || text.empty())
    throw InputError(std::string(parameter), text, "is not a number");
  if (!std::isfinite(value)) throw InputError(std::string(parameter), text, "is not a finite number");
  return value;
}

void require_positive(double v, Quantity q, std::string_view parameter, std::string_view note) {
  if (v > 0 && std::isfinite(v)) return;
  const std::string why = note.empty() ? std::string() : fmt::format(" ({})", note);
  const std::string name = quantity_name(q);
  const char* article = name.find_first_of("aeiou") == 0 ? "an" : "a";
  if (!std::isfinite(v))
    throw InputError(std::string(parameter), format_value(v), fmt::format("must be a finite {} > 0{}", name, why));
  throw InputError(std::string(parameter), format_quantity(v, q),
                   fmt::format("must be {} {} > 0{}", article, name, why));
}

std::string format_quantity(double v, Quantity q, int significant) {
  if (!std::isfinite(v)) return fmt::format("{}", v);
  const auto& table = units_of(q);
  // Pick the largest unit (by factor) that keeps |v|/factor >= 1; the time/length tables are in
  // increasing order of factor. Frequencies are shown in Hz (or kHz).
  const UnitEntry* best = nullptr;
  for (const auto& e : table) {
    if (q == Quantity::frequency && std::string(e.name) == "rad/s") continue;
    if (q == Quantity::velocity && std::string(e.name).find("min") != std::string::npos) continue;
    if (q == Quantity::acceleration && std::string(e.name) == "g") continue;
    if (q == Quantity::time && std::string(e.name) == "min") continue;
    if (std::string(e.name).starts_with("cm")) continue;  // accepted on input, never chosen for output
    if (!best) best = &e;
    if (std::fabs(v) >= e.factor * 0.9999) best = &e;
  }
  if (!best) best = &table.front();
  if (q == Quantity::angular_velocity) best = &table[1];      // a rotation's speed reads in rpm
  if (q == Quantity::angular_acceleration) best = &table[0];  // its run-up in rad/s^2
  if (v == 0 && q != Quantity::angular_velocity)  // zero in the SI unit ("0 s", "0 m"), not in the smallest one ("0 ns")
    for (const auto& e : table)
      if (e.factor == 1) best = &e;
  std::string name = best->name;
  if (name.starts_with("u")) name = "\xC2\xB5" + name.substr(1);
  return fmt::format("{:.{}g} {}", v / best->factor, significant, name);
}

std::string format_value(double v) { return fmt::format("{:g}", v); }

std::string rename_fields(std::string text, const std::vector<std::pair<std::string, std::string>>& names) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::vector<const std::pair<std::string, std::string>*> order;
  for (const auto& n : names)
    if (n.first.find_first_of("._") != std::string::npos) order.push_back(&n);
  std::stable_sort(order.begin(), order.end(), [](auto* a, auto* b) { return a->first.size() > b->first.size(); });
  for (const auto* n : order) {
    const std::string& field = n->first;
    for (std::size_t at = text.find(field); at != std::string::npos; at = text.find(field, at)) {
      const std::size_t end = at + field.size();
      // A field preceded by a letter, digit, '_' or '.', or followed by a letter, digit or '_', is
      // part of another name.
      if ((at > 0 && (word(text[at - 1]) || text[at - 1] == '.')) || (end < text.size() && word(text[end]))) {
        at = end;
        continue;
      }
      text.replace(at, field.size(), n->second);
      at += n->second.size();
    }
  }
  return text;
}

}  // namespace scanbound

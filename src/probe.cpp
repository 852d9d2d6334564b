#include "scanbound/probe.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

namespace {
constexpr double two_pi = 2 * std::numbers::pi;

// The model's own values (w_n in rad/s, the dimensionless xi and K0); inputs with units go through
// units.hpp's require_positive, which prints their unit.
void require_positive_value(double v, const std::string& parameter, const std::string& what) {
  if (!std::isfinite(v)) throw InputError(parameter, format_value(v), "must be a finite number");
  if (!(v > 0)) throw InputError(parameter, format_value(v), "must be > 0 (" + what + ")");
}

// The range where the model's arithmetic holds. f_n in [1 mHz, 10 MHz]: the default step T_n/100
// and the sample counts of a scan stay representable, and w_n^2 neither under- nor overflows in the
// discretization. xi in [1e-6, 1e3]: the poles -xi w_n +- w_n sqrt(xi^2 - 1) and the slow time
// constant ~2 xi / w_n stay finite and distinct in double precision (xi = 1e308 made xi^2 infinite
// and every deviation 0). K0 in [1e-9, 1e9] m/m.
constexpr double min_natural_frequency_hz = 1e-3, max_natural_frequency_hz = 1e7;
constexpr double min_damping_ratio = 1e-6, max_damping_ratio = 1e3;
constexpr double min_static_gain = 1e-9, max_static_gain = 1e9;

void require_within(double v, double lo, double hi, const std::string& parameter, const std::string& shown,
                    const std::string& what) {
  if (!(v >= lo && v <= hi))
    throw InputError(parameter, shown,
                     fmt::format("is outside the model's range [{:g}, {:g}] {}", lo, hi, what));
}
}  // namespace

void validate(const Probe& p) {
  require_positive_value(p.natural_frequency_rad_s, "natural frequency w_n [rad/s]",
                   "a probe needs a positive natural frequency");
  require_positive_value(p.damping_ratio, "damping ratio",
                   "xi <= 0 is an undamped or unstable probe; give xi > 0");
  require_positive_value(p.static_gain, "static gain", "the indicated height must follow the surface");
  const double fn = p.natural_frequency_rad_s / two_pi;
  require_within(fn, min_natural_frequency_hz, max_natural_frequency_hz, "natural frequency f_n",
                 fmt::format("{:g} Hz", fn), "Hz: give a probe between 1 mHz and 10 MHz");
  require_within(p.damping_ratio, min_damping_ratio, max_damping_ratio, "damping ratio", format_value(p.damping_ratio),
                 "(xi = 1e-6 rings for 10^5 periods, xi = 1e3 is a first-order lag): give a xi in that range");
  require_within(p.static_gain, min_static_gain, max_static_gain, "static gain", format_value(p.static_gain),
                 "m/m: K0 is the indicated height per true height at DC, near 1 for a calibrated probe");
}

Probe probe_from_modal(double natural_frequency_hz, double damping_ratio, double static_gain,
                       std::string name) {
  require_positive(natural_frequency_hz, Quantity::frequency, "natural_frequency");
  Probe p;
  p.name = std::move(name);
  p.natural_frequency_rad_s = two_pi * natural_frequency_hz;
  p.damping_ratio = damping_ratio;
  p.static_gain = static_gain;
  p.source = "modal";
  validate(p);
  return p;
}

Probe probe_from_physical(const PhysicalInput& in, std::string name) {
  require_positive(in.inertia_kg_m2, Quantity::inertia, "inertia", "J");
  require_positive(in.stiffness_n_m_rad, Quantity::rotational_stiffness, "stiffness", "k_sp");
  require_positive(in.stylus_length_m, Quantity::length, "stylus_length", "L_s");
  require_positive(in.sensor_arm_m, Quantity::length, "sensor_arm", "L_1");
  require_positive(in.contact_stiffness_n_m, Quantity::linear_stiffness, "contact_stiffness", "k_s");
  const bool has_c = in.damping_n_m_s_rad.has_value();
  const bool has_xi = in.damping_ratio.has_value();
  if (!has_c && !has_xi)
    throw InputError("damping", "(missing)",
                     "is required: give damping (c, e.g. \"8.85e-4 N*m*s/rad\") or damping_ratio");
  // c = 2 xi sqrt(k_sp J)
  const double c_crit = 2 * std::sqrt(in.stiffness_n_m_rad * in.inertia_kg_m2);
  double xi = 0, c = 0;
  if (has_c) {
    require_positive(*in.damping_n_m_s_rad, Quantity::rotational_damping, "damping", "c");
    c = *in.damping_n_m_s_rad;
    xi = c / c_crit;
  }
  if (has_xi) {
    require_positive_value(*in.damping_ratio, "damping_ratio", "xi");
    if (has_c && std::fabs(*in.damping_ratio - xi) > 0.01 * *in.damping_ratio)
      throw InputError(
          "damping", fmt::format("{:g} N*m*s/rad", c),
          fmt::format("contradicts damping_ratio {:g}: with J = {:g} kg*m^2 and k_sp = {:g} N*m/rad "
                      "it means xi = {:.4g}, and xi = {:g} needs c = {:.4g} N*m*s/rad; give one of "
                      "the two, or values that agree to 1 %",
                      *in.damping_ratio, in.inertia_kg_m2, in.stiffness_n_m_rad, xi,
                      *in.damping_ratio, *in.damping_ratio * c_crit));
    xi = *in.damping_ratio;
    c = xi * c_crit;
  }
  Probe p;
  p.name = std::move(name);
  p.natural_frequency_rad_s = std::sqrt(in.stiffness_n_m_rad / in.inertia_kg_m2);
  p.damping_ratio = xi;
  p.static_gain = in.contact_stiffness_n_m * in.stylus_length_m * in.sensor_arm_m / in.stiffness_n_m_rad;
  p.source = "physical";
  p.physical = PhysicalParameters{in.inertia_kg_m2, c, in.stiffness_n_m_rad, in.stylus_length_m,
                                  in.sensor_arm_m, in.contact_stiffness_n_m};
  validate(p);
  return p;
}

Probe probe_from_transfer_function(const TransferFunction& tf, std::string name) {
  for (auto [v, n] : {std::pair{tf.b0, "numerator"}, {tf.a2, "denominator[0] (s^2)"},
                      {tf.a1, "denominator[1] (s)"}, {tf.a0, "denominator[2] (1)"}})
    if (!std::isfinite(v)) throw InputError(n, format_value(v), "must be a finite number");
  if (tf.b0 == 0) throw InputError("numerator", "0", "must be non-zero");
  if (tf.a2 == 0)
    throw InputError("denominator", fmt::format("[{:g}, {:g}, {:g}]", tf.a2, tf.a1, tf.a0),
                     "must have a2 != 0: the probe is second order, b0 / (a2 s^2 + a1 s + a0)");
  if (!(tf.a2 > 0 && tf.a0 > 0) && !(tf.a2 < 0 && tf.a0 < 0))
    throw InputError("denominator", fmt::format("[{:g}, {:g}, {:g}]", tf.a2, tf.a1, tf.a0),
                     "must have a2 and a0 of the same sign (w_n^2 = a0/a2 > 0)");
  Probe p;
  p.name = std::move(name);
  p.natural_frequency_rad_s = std::sqrt(tf.a0 / tf.a2);
  p.damping_ratio = tf.a1 / (2 * std::sqrt(tf.a0 * tf.a2)) * (tf.a2 < 0 ? -1 : 1);
  p.static_gain = 1.0;
  p.source = "transfer_function";
  p.transfer_function = tf;
  if (!(p.damping_ratio > 0))
    throw InputError("denominator[1] (s)", format_value(tf.a1),
                     fmt::format("gives damping ratio {:g}: xi must be > 0 (a1 of the same sign as a2)",
                                 p.damping_ratio));
  validate(p);
  return p;
}

ProbeCharacteristics characteristics(const Probe& p) {
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ProbeCharacteristics c{};
  c.natural_frequency_hz = wn / two_pi;
  c.angular_natural_frequency_rad_s = wn;
  c.damping_ratio = xi;
  c.damped_frequency_hz = xi < 1 ? c.natural_frequency_hz * std::sqrt(1 - xi * xi) : nan;
  // |H|^2 = 1/((1 - r^2)^2 + 4 xi^2 r^2) has its maximum at r^2 = 1 - 2 xi^2 when xi < 1/sqrt 2.
  const bool peak = xi < std::numbers::sqrt2 / 2;
  c.resonance_frequency_hz = peak ? c.natural_frequency_hz * std::sqrt(1 - 2 * xi * xi) : nan;
  c.peak_gain = peak ? 1 / (2 * xi * std::sqrt(1 - xi * xi)) : nan;
  c.static_gain = p.static_gain;
  c.group_delay_s = group_delay(p);
  c.quality_factor = 1 / (2 * xi);
  return c;
}

std::complex<double> frequency_response(const Probe& p, double w) {
  const double wn = p.natural_frequency_rad_s;
  return wn * wn / std::complex<double>(wn * wn - w * w, 2 * p.damping_ratio * wn * w);
}

double group_delay(const Probe& p) { return 2 * p.damping_ratio / p.natural_frequency_rad_s; }

std::vector<std::string> builtin_probe_names() {
  return {"paper-table1", "paper-eq10", "paper-prototype"};
}

Probe builtin_probe(const std::string& name) {
  if (name == "paper-table1") {
    PhysicalInput in;
    in.inertia_kg_m2 = 2.2e-5;
    in.damping_ratio = 0.02;
    in.stiffness_n_m_rad = 22.234;
    in.stylus_length_m = 50e-3;
    in.sensor_arm_m = 26e-3;
    in.contact_stiffness_n_m = 574;
    Probe p = probe_from_physical(in, name);
    p.note =
        "Paper Table 1 (FEA). Fault: Table 1 prints c = 1.41e-4, which is 2*xi*w_n*J with w_n = 160 "
        "taken as rad/s; with w_n = 1005.3 rad/s, xi = 0.02 needs c = 8.85e-4 N*m*s/rad (the printed "
        "c would mean xi = 0.0032). Its 'w_n = 160 Hz' is f_n; J's unit is kg*m^2, not N*m^2.";
    return p;
  }
  if (name == "paper-eq10") {
    Probe p = probe_from_transfer_function({13.0, 0.22, 8.9573, 222300.0}, name);
    p.note =
        "Paper Eq. 10, G(s) = 13/(0.22 s^2 + 8.9573 s + 222300). Fault: it gives f_n = 159.98 Hz and "
        "xi = 0.02025, not the 144 Hz / 0.0225 identified in Sec. IV-A ('xi*w_n = 3.204' gives 0.0225 "
        "only with w_n in Hz, 3.204/144; in rad/s it would be 0.0035).";
    return p;
  }
  if (name == "paper-prototype") {
    Probe p = probe_from_modal(144.0, 0.0225, 1.0, name);
    p.note =
        "Paper Sec. IV-A: identified from the free decay of Fig. 9, f_n = 144 Hz, xi = 0.0225. Fault: "
        "the paper's 'xi*w_n = 3.204' is consistent with 0.0225 only if w_n is taken in Hz; Eq. 10, "
        "said to be this probe's model, is a 160 Hz probe.";
    return p;
  }
  std::string names;
  for (const auto& n : builtin_probe_names()) names += (names.empty() ? "" : ", ") + n;
  throw InputError("probe", name, "is not a built-in probe (" + names + ") nor a .toml probe file");
}

Probe resolve_probe(const std::string& name_or_file) {
  if (name_or_file.ends_with(".toml") || name_or_file.find('/') != std::string::npos)
    return load_probe_file(name_or_file);
  return builtin_probe(name_or_file);
}

namespace {

std::string node_text(const toml::node& n) {
  if (auto s = n.as_string()) return s->get();
  std::ostringstream ss;
  n.visit([&](const auto& v) { ss << v; });
  return ss.str();
}

// A dimensional value given as a string with units.
double get_quantity(const toml::table& t, const std::string& key, Quantity q, const std::string& where,
                    bool required = true, double fallback = -1) {
  const toml::node* n = t.get(key);
  const std::string param = where + "." + key;
  if (!n) {
    if (required)
      throw InputError(param, "(missing)",
                       fmt::format("is required: give it as a string with units ({})", accepted_units(q)));
    return fallback;
  }
  if (!n->is_string())
    throw InputError(param, node_text(*n),
                     fmt::format("must be a string with units, e.g. \"{}\" (units: {})",
                                 key == "inertia" ? "2.2e-5 kg*m^2" : "1 " + accepted_units(q).substr(0, accepted_units(q).find(',')),
                                 accepted_units(q)));
  return parse_quantity(n->as_string()->get(), q, param);
}

double get_number(const toml::table& t, const std::string& key, const std::string& where,
                  bool required, double fallback) {
  const toml::node* n = t.get(key);
  const std::string param = where + "." + key;
  if (!n) {
    if (required) throw InputError(param, "(missing)", "is required: give a number");
    return fallback;
  }
  if (auto v = n->value<double>()) {
    if (!std::isfinite(*v)) throw InputError(param, node_text(*n), "must be a finite number");
    return *v;
  }
  throw InputError(param, node_text(*n), "must be a plain number (dimensionless)");
}

void reject_unknown(const toml::table& t, const std::set<std::string>& known, const std::string& where) {
  for (const auto& [k, v] : t) {
    std::string key(k.str());
    if (!known.count(key)) {
      std::string list;
      for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
      throw InputError(where, key, "is not a known key here (expected: " + list + ")");
    }
  }
}

std::vector<double> get_array(const toml::table& t, const std::string& key, const std::string& where) {
  const toml::node* n = t.get(key);
  const std::string param = where + "." + key;
  if (!n) throw InputError(param, "(missing)", "is required: an array of numbers (SI)");
  std::vector<double> out;
  if (auto a = n->as_array()) {
    for (const auto& e : *a) {
      auto v = e.value<double>();
      if (!v || !std::isfinite(*v)) throw InputError(param, node_text(*n), "must hold finite numbers only");
      out.push_back(*v);
    }
    return out;
  }
  if (auto v = n->value<double>()) return {*v};
  throw InputError(param, node_text(*n), "must be an array of numbers");
}

// [channels] coefficients as three rows [[x...], [y...], [z...]] of N numbers each: the matrix M of
// delta = M s, and the normal n (key `normal`, default [0, 0, 1]) normalized to unit length. The row
// used for the normal deflection is c_j = sum_k n_k M_kj, so d = n . (M s) + offset.
void parse_channel_matrix(const toml::table& t, ChannelCalibration& c) {
  const toml::array& rows = *t.get("coefficients")->as_array();
  const std::string param = "channels.coefficients";
  if (rows.size() != 3)
    throw InputError(param, node_text(*t.get("coefficients")),
                     fmt::format("has {} rows: a calibration matrix has 3 rows (deflection along x, y, z) of one "
                                 "coefficient per channel, or give one row [c_1, ...] for the normal alone", rows.size()));
  std::array<std::vector<double>, 3> m;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto* row = rows[k].as_array();
    if (!row) throw InputError(param, node_text(rows[k]), "mixes rows and numbers: give 3 rows of numbers");
    for (const auto& e : *row) {
      auto v = e.value<double>();
      if (!v || !std::isfinite(*v)) throw InputError(fmt::format("{} row {}", param, k + 1), node_text(*row), "must hold finite numbers only");
      m[k].push_back(*v);
    }
    if (m[k].size() != c.names.size())
      throw InputError(fmt::format("{} row {}", param, k + 1), fmt::format("{} coefficients", m[k].size()),
                       fmt::format("must hold one coefficient per channel ({} names)", c.names.size()));
  }
  std::array<double, 3> n{0, 0, 1};
  if (t.get("normal")) {
    const std::vector<double> v = get_array(t, "normal", "channels");
    if (v.size() != 3) throw InputError("channels.normal", node_text(*t.get("normal")), "must be [nx, ny, nz]: three numbers");
    const double len = std::hypot(v[0], v[1], v[2]);
    if (!(len > 0)) throw InputError("channels.normal", node_text(*t.get("normal")), "must not be the zero vector");
    n = {v[0] / len, v[1] / len, v[2] / len};
  }
  c.coefficients.assign(c.names.size(), 0.0);
  for (std::size_t j = 0; j < c.names.size(); ++j)
    for (std::size_t k = 0; k < 3; ++k) c.coefficients[j] += n[k] * m[k][j];
  c.matrix = m;
  c.normal = n;
}

// [channels]: names = ["B", "D", "F"], unit = "V", coefficients = [c_B, c_D, c_F] (m per unit, or 1 per
// metre for a length unit) or three rows of a matrix with an optional normal, optional offset = "0um".
// d = sum c_i s_i + offset.
ChannelCalibration parse_channels(const toml::node* n) {
  const auto* t = n->as_table();
  if (!t)
    throw InputError("channels", node_text(*n), "must be a table: write [channels] on a line of its own, then its keys");
  reject_unknown(*t, {"names", "unit", "coefficients", "normal", "offset"}, "channels");
  ChannelCalibration c;
  const toml::node* names = t->get("names");
  const auto* arr = names ? names->as_array() : nullptr;
  if (!arr || arr->empty())
    throw InputError("channels.names", names ? node_text(*names) : "(missing)",
                     "is required: an array of the channels' column names, e.g. [\"B\", \"D\", \"F\"]");
  for (const auto& e : *arr) {
    auto v = e.value<std::string>();
    if (!v || v->empty()) throw InputError("channels.names", node_text(*names), "must hold non-empty strings only");
    if (std::find(c.names.begin(), c.names.end(), *v) != c.names.end())
      throw InputError("channels.names", *v, "is named twice: each channel once");
    c.names.push_back(*v);
  }
  const toml::node* unit = t->get("unit");
  if (!unit || !unit->is_string() || unit->as_string()->get().empty())
    throw InputError("channels.unit", unit ? node_text(*unit) : "(missing)",
                     "is required: the channels' unit as the recording's header writes it, e.g. \"V\" for B_V");
  c.unit = unit->as_string()->get();
  const toml::node* coef = t->get("coefficients");
  const auto* coef_rows = coef ? coef->as_array() : nullptr;
  if (coef_rows && !coef_rows->empty() && (*coef_rows)[0].is_array()) {
    parse_channel_matrix(*t, c);
  } else {
    if (t->get("normal"))
      throw InputError("channels.normal", node_text(*t->get("normal")),
                       "applies to a calibration matrix only: give coefficients as 3 rows [[x...], [y...], [z...]]");
    c.coefficients = get_array(*t, "coefficients", "channels");
  }
  if (c.coefficients.size() != c.names.size())
    throw InputError("channels.coefficients", fmt::format("{} coefficients", c.coefficients.size()),
                     fmt::format("must hold one coefficient per channel ({} names)", c.names.size()));
  if (t->get("offset")) c.offset_m = get_quantity(*t, "offset", Quantity::length, "channels");
  return c;
}

}  // namespace

Probe parse_probe_toml(const std::string& text, const std::string& origin) {
  toml::table doc;
  try {
    doc = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw InputError(origin, fmt::format("line {}", e.source().begin.line),
                     fmt::format("is not valid TOML: {}", e.description()));
  }
  reject_unknown(doc, {"name", "modal", "physical", "transfer_function", "uncertainty", "note", "tip_radius", "channels",
                       "measuring_force", "preload_deflection"},
                 origin);
  int tables = 0;
  for (const char* k : {"modal", "physical", "transfer_function"})
    if (doc.get(k)) ++tables;
  if (tables != 1)
    throw InputError(origin, fmt::format("{} model tables", tables),
                     "must hold exactly one of the tables [modal], [physical], [transfer_function]");
  for (const char* k : {"modal", "physical", "transfer_function"})
    if (auto n = doc.get(k); n && !n->is_table())
      throw InputError(k, node_text(*n),
                       fmt::format("must be a table: write [{}] on a line of its own, then its keys (examples/data/probe-*.toml)", k));
  for (const char* key : {"name", "note"})
    if (auto n = doc.get(key); n && !n->is_string())
      throw InputError(key, node_text(*n), "must be a string, e.g. name = \"my-probe\"");
  std::string name = doc["name"].value_or(std::filesystem::path(origin).stem().string());
  Probe p;
  if (auto t = doc["modal"].as_table()) {
    reject_unknown(*t, {"natural_frequency", "damping_ratio", "static_gain"}, "modal");
    double fn = get_quantity(*t, "natural_frequency", Quantity::frequency, "modal");
    double xi = get_number(*t, "damping_ratio", "modal", true, 0);
    double k0 = get_number(*t, "static_gain", "modal", false, 1.0);
    p = probe_from_modal(fn, xi, k0, name);
  } else if (auto t = doc["physical"].as_table()) {
    reject_unknown(*t, {"inertia", "damping", "damping_ratio", "stiffness", "stylus_length", "sensor_arm",
                        "contact_stiffness"},
                   "physical");
    PhysicalInput in;
    in.inertia_kg_m2 = get_quantity(*t, "inertia", Quantity::inertia, "physical");
    if (t->get("damping")) {
      in.damping_n_m_s_rad = get_quantity(*t, "damping", Quantity::rotational_damping, "physical", false, -1);
      if (*in.damping_n_m_s_rad < 0)
        throw InputError("physical.damping", format_value(*in.damping_n_m_s_rad), "must be > 0");
    }
    if (t->get("damping_ratio")) {
      in.damping_ratio = get_number(*t, "damping_ratio", "physical", false, -1);
      if (*in.damping_ratio < 0)
        throw InputError("physical.damping_ratio", format_value(*in.damping_ratio), "must be > 0");
    }
    in.stiffness_n_m_rad = get_quantity(*t, "stiffness", Quantity::rotational_stiffness, "physical");
    in.stylus_length_m = get_quantity(*t, "stylus_length", Quantity::length, "physical");
    in.sensor_arm_m = get_quantity(*t, "sensor_arm", Quantity::length, "physical");
    in.contact_stiffness_n_m = get_quantity(*t, "contact_stiffness", Quantity::linear_stiffness, "physical");
    p = probe_from_physical(in, name);
  } else if (auto t = doc["transfer_function"].as_table()) {
    reject_unknown(*t, {"numerator", "denominator"}, "transfer_function");
    auto num = get_array(*t, "numerator", "transfer_function");
    auto den = get_array(*t, "denominator", "transfer_function");
    if (num.size() != 1)
      throw InputError("transfer_function.numerator", fmt::format("{} coefficients", num.size()),
                       "must hold one coefficient b0 (the model is b0 / (a2 s^2 + a1 s + a0))");
    if (den.size() != 3)
      throw InputError("transfer_function.denominator", fmt::format("{} coefficients", den.size()),
                       "must hold three coefficients [a2, a1, a0] (highest power first)");
    p = probe_from_transfer_function({num[0], den[0], den[1], den[2]}, name);
  }
  if (auto u = doc["uncertainty"].as_table()) {
    reject_unknown(*u, {"natural_frequency", "damping_ratio", "method"}, "uncertainty");
    ProbeUncertainty pu;
    pu.natural_frequency_hz =
        get_quantity(*u, "natural_frequency", Quantity::frequency, "uncertainty", false, pu.natural_frequency_hz);
    pu.damping_ratio = get_number(*u, "damping_ratio", "uncertainty", false, pu.damping_ratio);
    pu.method = (*u)["method"].value_or(std::string());
    p.uncertainty = pu;
  }
  if (auto n = doc["note"].value<std::string>()) p.note = *n;
  if (doc.get("tip_radius")) {
    p.tip_radius_m = get_quantity(doc, "tip_radius", Quantity::length, "probe", false, 0.0);
    if (!(*p.tip_radius_m > 0))
      throw InputError("probe.tip_radius", format_quantity(*p.tip_radius_m, Quantity::length),
                       "must be a length > 0 (the stylus tip's radius, e.g. \"1.5mm\")");
  }
  if (auto n = doc.get("channels")) p.channels = parse_channels(n);
  if (doc.get("measuring_force")) {
    p.measuring_force_n = get_quantity(doc, "measuring_force", Quantity::force, "probe", false, 0.0);
    if (!(*p.measuring_force_n > 0))
      throw InputError("probe.measuring_force", format_quantity(*p.measuring_force_n, Quantity::force),
                       "must be a force > 0 (the static measuring force, e.g. \"0.1N\")");
  }
  if (doc.get("preload_deflection")) {
    p.preload_deflection_m = get_quantity(doc, "preload_deflection", Quantity::length, "probe", false, 0.0);
    if (!(*p.preload_deflection_m > 0))
      throw InputError("probe.preload_deflection", format_quantity(*p.preload_deflection_m, Quantity::length),
                       "must be a length > 0 (the contact's static compression F0/k, e.g. \"80um\")");
  }
  return p;
}

Probe load_probe_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError("probe", path,
                     "does not exist: give a built-in probe (paper-table1, paper-eq10, paper-prototype) "
                     "or the path of a .toml probe file");
  return parse_probe_toml(read_text_file(path, "probe"), path);
}

std::string probe_to_toml(const Probe& p) {
  toml::table doc;
  doc.insert("name", p.name);
  auto q = [](double v, const char* unit) { return fmt::format("{:.17g} {}", v, unit); };
  if (p.source == "physical" && p.physical) {
    const auto& ph = *p.physical;
    doc.insert("physical", toml::table{{"inertia", q(ph.inertia_kg_m2, "kg*m^2")},
                                       {"damping_ratio", p.damping_ratio},
                                       {"stiffness", q(ph.stiffness_n_m_rad, "N*m/rad")},
                                       {"stylus_length", q(ph.stylus_length_m, "m")},
                                       {"sensor_arm", q(ph.sensor_arm_m, "m")},
                                       {"contact_stiffness", q(ph.contact_stiffness_n_m, "N/m")}});
  } else if (p.source == "transfer_function" && p.transfer_function) {
    const auto& tf = *p.transfer_function;
    doc.insert("transfer_function", toml::table{{"numerator", toml::array{tf.b0}},
                                                {"denominator", toml::array{tf.a2, tf.a1, tf.a0}}});
  } else {
    toml::table m{{"natural_frequency", q(p.natural_frequency_rad_s / two_pi, "Hz")},
                  {"damping_ratio", p.damping_ratio}};
    if (p.static_gain != 1.0) m.insert("static_gain", p.static_gain);
    doc.insert("modal", std::move(m));
  }
  if (p.uncertainty) {
    toml::table u;
    if (std::isfinite(p.uncertainty->natural_frequency_hz))
      u.insert("natural_frequency", q(p.uncertainty->natural_frequency_hz, "Hz"));
    if (std::isfinite(p.uncertainty->damping_ratio)) u.insert("damping_ratio", p.uncertainty->damping_ratio);
    if (!p.uncertainty->method.empty()) u.insert("method", p.uncertainty->method);
    doc.insert("uncertainty", std::move(u));
  }
  if (!p.note.empty()) doc.insert("note", p.note);
  if (p.tip_radius_m) doc.insert("tip_radius", q(*p.tip_radius_m, "m"));
  if (p.channels) {
    toml::array names, coefficients;
    for (const auto& nm : p.channels->names) names.push_back(nm);
    if (p.channels->matrix) {
      for (const auto& row : *p.channels->matrix) {
        toml::array r;
        for (double c : row) r.push_back(c);
        coefficients.push_back(std::move(r));
      }
    } else {
      for (double c : p.channels->coefficients) coefficients.push_back(c);
    }
    toml::table ch{{"names", std::move(names)}, {"unit", p.channels->unit}, {"coefficients", std::move(coefficients)}};
    if (p.channels->normal) {
      const auto& nv = *p.channels->normal;
      ch.insert("normal", toml::array{nv[0], nv[1], nv[2]});
    }
    if (p.channels->offset_m != 0) ch.insert("offset", q(p.channels->offset_m, "m"));
    doc.insert("channels", std::move(ch));
  }
  if (p.measuring_force_n) doc.insert("measuring_force", q(*p.measuring_force_n, "N"));
  if (p.preload_deflection_m) doc.insert("preload_deflection", q(*p.preload_deflection_m, "m"));
  std::ostringstream ss;
  ss << "# scanbound probe file (see examples/data/probe-*.toml)\n" << doc << '\n';
  return ss.str();
}

void save_probe_file(const Probe& p, const std::string& path) { write_file_atomic(path, probe_to_toml(p)); }

}  // namespace scanbound

// scanbound probe: the probe's derived quantities.
#include <iostream>

#include "common.hpp"
#include "scanbound/plot.hpp"

namespace scanbound::cli {
namespace {

void print_text(const Probe& p) {
  const auto c = characteristics(p);
  auto hz = [](double v) { return std::isfinite(v) ? fmt::format("{:.6g} Hz", v) : std::string("none"); };
  fmt::print("probe {} ({})\n", p.name, p.source);
  fmt::print("  natural frequency     f_n = {}  (w_n = {:.6g} rad/s)\n", hz(c.natural_frequency_hz),
             c.angular_natural_frequency_rad_s);
  fmt::print("  damping ratio         xi  = {:.6g}\n", c.damping_ratio);
  fmt::print("  damped frequency      f_d = {}\n", hz(c.damped_frequency_hz));
  fmt::print("  resonance (peak)      f_r = {}{}\n", hz(c.resonance_frequency_hz),
             std::isfinite(c.peak_gain) ? fmt::format(", peak gain {:.6g}", c.peak_gain) : std::string(" (no peak: xi >= 0.707)"));
  fmt::print("  static gain           K0  = {:.6g} m/m\n", c.static_gain);
  fmt::print("  group delay           tau = {}\n", format_quantity(c.group_delay_s, Quantity::time));
  fmt::print("  quality factor        Q   = {:.6g}\n", c.quality_factor);
  if (p.physical) {
    const auto& ph = *p.physical;
    fmt::print("  physical: J = {:.6g} kg*m^2, c = {:.6g} N*m*s/rad, k_sp = {:.6g} N*m/rad, L_s = {}, L_1 = {}, k_s = {:.6g} N/m\n",
               ph.inertia_kg_m2, ph.damping_n_m_s_rad, ph.stiffness_n_m_rad,
               format_quantity(ph.stylus_length_m, Quantity::length), format_quantity(ph.sensor_arm_m, Quantity::length),
               ph.contact_stiffness_n_m);
  }
  if (p.uncertainty)
    fmt::print("  standard uncertainty (k = 1): u(f_n) = {:.3g} Hz, u(xi) = {:.3g}\n", p.uncertainty->natural_frequency_hz,
               p.uncertainty->damping_ratio);
  if (!p.note.empty()) fmt::print("  note: {}\n", p.note);
}

const CommandRegistration reg_probe(10, [](CLI::App& app, GlobalOptions& g) {
  auto* sub = app.add_subcommand("probe", "Show the probe's derived quantities (-o FILE.toml saves it as a probe file)");
  sub->callback([&g] {
    check_output_path(g.output, "-o", {".toml"});
    plot::check_plot_path(g.plot);
    const Probe p = g.load_probe();
    // The figure first: a probe file is written only when everything asked for could be made.
    if (!g.plot.empty()) plot::render(plot::probe_bode_figure({p}), g.plot, {g.keep_plot_script});
    if (!g.output.empty()) save_probe_file(p, g.output);
    if (g.json) {
      nlohmann::json j = p;
      if (!g.output.empty()) j["probe_file"] = g.output;
      if (!g.plot.empty()) j["plot_file"] = g.plot;
      print_json(j);
    } else {
      print_text(p);
      if (!g.output.empty()) fmt::print("  probe written to {}\n", g.output);
      if (!g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
    }
  });
});

}  // namespace
}  // namespace scanbound::cli

// scanbound roundness: a closed profile (ISO 12181) on a rotating part: the least-squares circle, RONt of
// the true and the indicated profile (unfiltered and filtered) and the dynamic error of RONt
// (docs/roundness.md).
#include <numbers>

#include "common.hpp"
#include "plan_closed.hpp"
#include "scanbound/plot.hpp"
#include "scanbound/roundness.hpp"

namespace scanbound::cli {
namespace {

struct RoundnessOptions {
  std::string surface = "roundness:radius=10mm,harmonics=2:1um/15:0.5um/50:0.2um";
  std::string motion = "rotation:speed=30rpm";
  std::string filter = "none";
  bool no_simulate = false;
  ClosedX3PFlags x3p;  // --nominal-radius, --x3p-angle for --surface FILE.x3p
};

// The library's fields as this command's flags (cli/common.hpp with_fields).
FieldFlags roundness_field_flags(const RoundnessOptions& o) {
  return {{"RoundnessInput.rotation.speed_rad_s", "--motion speed", o.motion},
          {"RoundnessInput.rotation.acceleration_rad_s2", "--motion acceleration", o.motion},
          {"RoundnessInput.filter_upr", "--filter", o.filter}};
}

// Deviations from the nominal radius [µm] against the angle [deg]: true, steady-state indicated, simulated.
plot::Figure roundness_figure(const RoundnessResult& r, const std::string& title) {
  plot::Panel panel;
  panel.title = "radius deviation from the nominal radius";
  panel.x_label = "angle theta [deg]";
  panel.y_label = "r - R_0 [µm]";
  auto series = [](const ClosedProfile& p, const std::string& label, const std::string& color) {
    plot::Series s;
    s.label = label;
    s.color = color;
    for (std::size_t i = 0; i < p.theta_rad.size(); ++i) {
      s.x.push_back(p.theta_rad[i] * 180 / std::numbers::pi);
      s.y.push_back((p.r_m[i] - p.nominal_radius_m) * plot::to_um);
    }
    return s;
  };
  panel.series.push_back(series(r.true_grid, "r_true", "#1f77b4"));
  panel.series.push_back(series(r.indicated_grid, "r_indicated (steady state)", "#d62728"));
  if (r.simulation) panel.series.push_back(series(r.simulation->indicated, "r_indicated (simulated, last revolution)", "#2ca02c"));
  panel.x_min = 0;
  panel.x_max = 360;
  plot::Figure f;
  f.title = title;
  f.panels.push_back(std::move(panel));
  return f;
}

void print_text(const Probe& p, const ClosedProfile& c, const RoundnessInput& in, const RoundnessResult& r,
                const GlobalOptions& g) {
  const auto ql = [](double v) { return format_quantity(v, Quantity::length); };
  fmt::print("roundness: probe {} (f_n = {:.5g} Hz, xi = {:.4g})\n  surface {} (nominal radius {})\n", p.name,
             p.natural_frequency_rad_s / (2 * std::numbers::pi), p.damping_ratio, c.description, ql(c.nominal_radius_m));
  fmt::print("  rotation {} ({:.6g} rad/s, tangential {}){}\n", format_quantity(r.speed_rad_s, Quantity::angular_velocity),
             r.speed_rad_s, format_quantity(r.tangential_velocity_m_s, Quantity::velocity),
             in.rotation.acceleration_rad_s2
                 ? ", run-up at " + format_quantity(*in.rotation.acceleration_rad_s2, Quantity::angular_acceleration)
                 : std::string());
  const std::string filter = in.filter_upr ? fmt::format("Gaussian {} UPR", *in.filter_upr) : std::string("unfiltered");
  auto row = [&](const char* name, const RoundnessFigures& f) {
    // A centre below 1 fm is rounding (a profile without eccentricity): shown as 0.
    const auto qc = [&](double v) { return ql(std::fabs(v) < 1e-15 ? 0.0 : v); };
    fmt::print("  {:<22} LS centre ({}, {}), radius {}; RONt {}{}\n", name, qc(f.circle.centre_x_m), qc(f.circle.centre_y_m),
               format_quantity(f.circle.radius_m, Quantity::length, 9), ql(f.ront_m),
               f.ront_filtered_m ? fmt::format(", filtered ({}) {}", filter, ql(*f.ront_filtered_m)) : std::string());
  };
  row("true", r.true_profile);
  row("indicated (steady)", r.indicated);
  if (r.simulated) row("indicated (simulated)", *r.simulated);
  fmt::print("  dynamic error of RONt ({}): {} in steady state", filter, ql(r.dynamic_error_m));
  if (r.simulated_dynamic_error_m) fmt::print(", {} simulated", ql(*r.simulated_dynamic_error_m));
  fmt::print("\n");
  if (r.simulation)
    fmt::print("  simulation: run-up {}, settling {}, {:.4g} revolutions in {} at dt = {}; the last revolution analysed\n",
               format_quantity(r.simulation->run_up_s, Quantity::time), format_quantity(r.simulation->settling_s, Quantity::time),
               r.simulation->revolutions, format_quantity(r.simulation->duration_s, Quantity::time),
               format_quantity(r.simulation->time_step_s, Quantity::time));
  if (!g.output.empty()) fmt::print("  profiles written to {}\n", g.output);
  if (!g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
}

void run(GlobalOptions& g, const RoundnessOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  const ClosedProfile c = load_closed_profile_option(o.surface, o.x3p);
  RoundnessInput in;
  in.rotation = with_option("--motion", [&] { return parse_rotation_spec(o.motion, c.nominal_radius_m); });
  in.filter_upr = roundness_filter_option(o.filter);
  in.simulate = !o.no_simulate;
  const Probe p = g.load_probe();
  const RoundnessResult r = analyse_roundness(p, c, in);
  if (!g.plot.empty())
    plot::render(roundness_figure(r, fmt::format("Roundness: probe {}, {}, {}", p.name, o.surface, o.motion)), g.plot,
                 {g.keep_plot_script});
  if (!g.output.empty())  // r_true and r_indicated on one grid: readable back as a closed profile (theta, r_true)
    write_series_csv(g.output, {"theta_rad", "r_true_m", "r_indicated_m"},
                     {&r.true_grid.theta_rad, &r.true_grid.r_m, &r.indicated_grid.r_m});
  if (g.json) {
    nlohmann::json j = r;
    j["probe"] = p.name;
    j["surface"] = o.surface;
    j["motion"] = o.motion;
    j["nominal_radius_m"] = json_number(c.nominal_radius_m);
    j["filter_upr"] = in.filter_upr ? nlohmann::json(*in.filter_upr) : nlohmann::json(nullptr);
    if (!g.output.empty()) j["series_file"] = g.output;
    if (!g.plot.empty()) j["plot_file"] = g.plot;
    print_json(j);
    return;
  }
  print_text(p, c, in, r, g);
}

const CommandRegistration reg_roundness(45, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<RoundnessOptions>();
  auto* sub = app.add_subcommand("roundness",
                                 "Closed profile on a rotating part (ISO 12181): LS circle, RONt true and indicated, dynamic error");
  sub->add_option("--surface", o->surface,
                  "Closed profile: roundness:radius=10mm,harmonics=K:AMPLITUDE[@PHASE]/... | FILE.csv (theta_deg,r_um or "
                  "theta_rad,r_m, one revolution) | FILE.x3p (a profile: CX the angle, z the radius deviation; --nominal-radius)")
      ->capture_default_str();
  sub->add_option("--nominal-radius", o->x3p.nominal_radius,
                  "X3P closed profile: the nominal radius R_0, r = R_0 + z (required for --surface FILE.x3p), e.g. 10mm");
  sub->add_option("--x3p-angle", o->x3p.angle,
                  "X3P closed profile: CX positions are the angle in rad or deg (default: recognised when the profile covers "
                  "2 pi or 360 within one increment)");
  sub->add_option("--motion", o->motion,
                  "Rotation: rotation:speed=30rpm[,acceleration=10rad/s^2] | rotation:velocity=30mm/s (tangential)")
      ->capture_default_str();
  sub->add_option("--filter", o->filter, "Gaussian filter cutoff 15, 50, 150 or 500 (UPR), or none")->capture_default_str();
  sub->add_flag("--no-simulate", o->no_simulate, "Only the periodic steady state (closed form), no simulated run-up");
  sub->callback([&g, o] { with_fields(roundness_field_flags(*o), [&] { run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

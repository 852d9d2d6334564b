// scanbound contact: the contact force along a scan, where it is smallest, the lift-off velocity on a
// sine (closed form) and the free flights of a simulated scan (docs/liftoff.md).
#include <cmath>

#include "common.hpp"
#include "scanbound/contact.hpp"
#include "scanbound/plot.hpp"

namespace scanbound::cli {
namespace {

struct ContactCliOptions {
  std::string surface, motion, velocity, amplitude, peak_to_valley, spacing, length, time_step;
  std::string amplitudes;   // --amplitudes LOW:HIGH: the lift-off velocity against amplitude (a sweep)
  long long points = 8;     // --points: amplitudes of the sweep (log-spaced)
  ProfileFileFlags profile;  // --row, --column, --fill-gaps, --max-gap for --surface FILE.x3p
};

FieldFlags contact_field_flags(const ContactCliOptions& o) {
  return {{"ContactOptions.length_m", "--length", o.length},
          {"ContactOptions.time_step_s", "--time-step", o.time_step},
          {"amplitude_m", amplitude_flag(o.amplitude, o.peak_to_valley)},
          {"spacing_m", "--spacing", o.spacing},
          {"amplitudes_m", "--amplitudes", o.amplitudes}};
}

// --amplitudes LOW:HIGH: the closed-form lift-off velocity at each of --points log-spaced amplitudes
// and its simulated check (contact.hpp liftoff_sweep); the figure is v_lift against A.
void contact_sweep_run(GlobalOptions& g, const ContactCliOptions& o) {
  for (const auto& [flag, text] : {std::pair<const char*, const std::string&>{"--amplitude", o.amplitude},
                                   {"--peak-to-valley", o.peak_to_valley}, {"--velocity", o.velocity},
                                   {"--motion", o.motion}, {"--surface", o.surface}, {"--length", o.length},
                                   {"--time-step", o.time_step}})
    if (!text.empty())
      throw InputError(flag, text, "does not apply to the --amplitudes sweep (each amplitude is a steady-state scan of the sine)");
  require_no_profile_file_flags(o.profile, "the --amplitudes sweep");
  const auto [lo, hi] = parse_range(o.amplitudes, Quantity::length, "--amplitudes");
  if (!(lo > 0)) throw InputError("--amplitudes", o.amplitudes, "must be a range of amplitudes > 0, e.g. 5um:200um");
  if (o.points < 1 || o.points > 200) throw InputError("--points", std::to_string(o.points), "must be 1 .. 200");
  const double l = positive_quantity_option(o.spacing, Quantity::length, "--spacing");
  const Probe p = g.load_probe();
  const ContactModel c = with_option("--probe", [&] { return contact_model(p); });
  std::vector<double> amplitudes;
  const auto n = static_cast<std::size_t>(o.points);
  for (std::size_t i = 0; i < n; ++i)
    amplitudes.push_back(n == 1 ? lo : lo * std::pow(hi / lo, static_cast<double>(i) / static_cast<double>(n - 1)));
  const std::vector<LiftoffSweepPoint> sweep = liftoff_sweep(p, c, amplitudes, l);
  if (!g.plot.empty())
    plot::render(plot::liftoff_sweep_figure(p, c, l, sweep,
                                            fmt::format("Lift-off velocity against amplitude: probe {}, F0 = {}, δ0 = {}, l = {}", p.name,
                                                        format_quantity(c.measuring_force_n, Quantity::force),
                                                        format_quantity(c.preload_deflection_m, Quantity::length),
                                                        format_quantity(l, Quantity::length))),
                 g.plot, {g.keep_plot_script});
  if (!g.output.empty()) {
    std::vector<double> a, vc, vs;
    for (const auto& pt : sweep) {
      a.push_back(pt.amplitude_m);
      vc.push_back(pt.closed_form.velocity_m_s);
      vs.push_back(pt.simulated.velocity_m_s);
    }
    write_series_csv(g.output, {"surface_amplitude_m", "liftoff_velocity_m_s", "simulated_liftoff_velocity_m_s"}, {&a, &vc, &vs});
  }
  if (g.json) {
    nlohmann::json j;
    j["probe"] = p.name;
    j["measuring_force_n"] = c.measuring_force_n;
    j["preload_deflection_m"] = c.preload_deflection_m;
    j["spacing_m"] = l;
    j["liftoff_sweep"] = nlohmann::json::array();
    for (const auto& pt : sweep)
      j["liftoff_sweep"].push_back({{"surface_amplitude_m", pt.amplitude_m},
                                    {"liftoff_status", to_string(pt.closed_form.status)},
                                    {"liftoff_velocity_m_s", json_number(pt.closed_form.velocity_m_s)},
                                    {"simulated_status", to_string(pt.simulated.status)},
                                    {"simulated_liftoff_velocity_m_s", json_number(pt.simulated.velocity_m_s)},
                                    {"simulations", pt.simulated.simulations}});
    if (!g.output.empty()) j["series_file"] = g.output;
    if (!g.plot.empty()) j["plot_file"] = g.plot;
    print_json(j);
    return;
  }
  fmt::print("lift-off velocity against amplitude: probe {}, F0 = {}, preload deflection {}, sine spacing {}\n", p.name,
             format_quantity(c.measuring_force_n, Quantity::force), format_quantity(c.preload_deflection_m, Quantity::length),
             format_quantity(l, Quantity::length));
  fmt::print("  {:>14} {:>24} {:>24}\n", "A", "closed form", "simulated steady state");
  auto V = [](double v) { return std::isfinite(v) ? format_quantity(v, Quantity::velocity) : std::string("-"); };
  for (const auto& pt : sweep)
    fmt::print("  {:>14} {:>24} {:>24}\n", format_quantity(pt.amplitude_m, Quantity::length),
               pt.closed_form.status == LiftoffStatus::ok ? V(pt.closed_form.velocity_m_s) : std::string("never"),
               V(pt.simulated.velocity_m_s));
  if (!g.output.empty()) fmt::print("  {} amplitudes written to {}\n", sweep.size(), g.output);
  if (!g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
}

void contact_run(GlobalOptions& g, const ContactCliOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  if (!o.amplitudes.empty()) return contact_sweep_run(g, o);
  // The sine of the closed form: --amplitude (or --peak-to-valley) and --spacing; it is also the
  // surface unless --surface is given.
  const bool sine = !o.amplitude.empty() || !o.peak_to_valley.empty() || !o.spacing.empty();
  double A = 0, l = 0;
  if (sine) {
    A = amplitude_option(o.amplitude, o.peak_to_valley);
    l = positive_quantity_option(o.spacing, Quantity::length, "--spacing");
  }
  if (!sine && o.surface.empty())
    throw InputError("--surface", "(missing)",
                     "is required: give --surface SPEC, or the sine as --amplitude 40um --spacing 2mm");
  if (o.velocity.empty() == o.motion.empty())
    throw InputError("--velocity", o.velocity.empty() ? "(missing)" : o.velocity,
                     "give exactly one of --velocity (a uniform scan) and --motion");
  if (o.surface.empty()) require_no_profile_file_flags(o.profile, "the sine of --amplitude and --spacing");
  const Surface s = !o.surface.empty() ? load_surface_option(o.surface, o.profile) : sine_surface(A, l);
  ContactOptions opt;
  opt.keep_series = !g.output.empty() || !g.plot.empty();
  if (!o.length.empty()) opt.length_m = positive_quantity_option(o.length, Quantity::length, "--length");
  else if (!(s.length() > 0) && sine) opt.length_m = 10 * l;
  if (!o.time_step.empty()) opt.time_step_s = positive_quantity_option(o.time_step, Quantity::time, "--time-step");
  const double length = opt.length_m.value_or(s.length());
  if (!(length > 0))
    throw InputError("--length", "(missing)", "is required for a surface without a natural length: give e.g. --length 10mm");
  double v = 0;
  Motion m = uniform_motion(1.0);
  if (!o.velocity.empty()) {
    v = positive_quantity_option(o.velocity, Quantity::velocity, "--velocity");
    m = uniform_motion(v);
  } else {
    m = with_option("--motion", [&] { return parse_motion_spec(o.motion, length); });
  }
  const Probe p = g.load_probe();
  const ContactModel c = with_option("--probe", [&] { return contact_model(p); });
  const ContactResult r = simulate_contact(p, c, s, m, opt);
  if (r.status != ContactStatus::in_contact) g.exit_code = exit_status;
  LiftoffVelocity lift;
  double steady_force = 0, steady_pos = 0;
  if (sine) {
    lift = liftoff_velocity(p, c, A, l);
    if (v > 0) {
      steady_force = steady_min_contact_force(p, c, A, l, v);
      steady_pos = steady_min_force_position(p, l, v);
    }
  }
  const auto json = [&] {
    nlohmann::json j = r;
    j["probe"] = p.name;
    j["surface"] = s.description();
    j["motion"] = m.description();
    j["measuring_force_n"] = c.measuring_force_n;
    j["preload_deflection_m"] = c.preload_deflection_m;
    if (sine) {
      j["liftoff_status"] = to_string(lift.status);
      j["liftoff_velocity_m_s"] = json_number(lift.velocity_m_s);
      if (v > 0) {
        j["steady_min_contact_force_n"] = json_number(steady_force);
        j["steady_min_force_position_m"] = json_number(steady_pos);
      }
    }
    return j;
  };
  const auto text = [&] {
    fmt::print("contact force: probe {}, F0 = {}, preload deflection {}\n  surface {}\n  motion  {}\n", p.name,
               format_quantity(c.measuring_force_n, Quantity::force),
               format_quantity(c.preload_deflection_m, Quantity::length), s.description(), m.description());
    if (sine) {
      if (lift.status == LiftoffStatus::ok)
        fmt::print("  lift-off velocity on this sine (steady state, closed form): {}\n",
                   format_quantity(lift.velocity_m_s, Quantity::velocity));
      else
        fmt::print("  lift-off velocity on this sine: never (A|H - 1| stays below the preload deflection)\n");
      if (v > 0)
        fmt::print("  steady-state minimum force at {}: {} at x = {} within each period\n",
                   format_quantity(v, Quantity::velocity), format_quantity(steady_force, Quantity::force),
                   format_quantity(steady_pos, Quantity::length));
    }
    fmt::print("  simulated from rest: minimum contact force {} at x = {} (t = {})\n",
               format_quantity(r.min_contact_force_n, Quantity::force),
               format_quantity(r.min_force_position_m, Quantity::length),
               format_quantity(r.min_force_time_s, Quantity::time));
    if (r.flights.empty()) {
      fmt::print("  status in_contact: the tip stays on the surface\n");
    } else {
      fmt::print("  status lifted_off (exit code 3): {} flight(s); the readings there are not the surface\n",
                 r.flights.size());
      const std::size_t shown = std::min<std::size_t>(r.flights.size(), 10);
      for (std::size_t i = 0; i < shown; ++i) {
        const auto& f = r.flights[i];
        fmt::print("    x = {} .. {}{}, max gap {}\n", format_quantity(f.start_position_m, Quantity::length),
                   format_quantity(f.end_position_m, Quantity::length), f.landed ? "" : " (scan ended in flight)",
                   format_quantity(f.max_gap_m, Quantity::length));
      }
    }
  };
  finish_command(g, {.figure =
                         [&] {
                           plot::render(
                               plot::contact_figure(
                                   r, c,
                                   fmt::format("Contact force: probe {}, F0 = {}, δ0 = {}, {}, {}", p.name,
                                               format_quantity(c.measuring_force_n, Quantity::force),
                                               format_quantity(c.preload_deflection_m, Quantity::length),
                                               s.description(), m.description()),
                                   sine && v > 0 ? steady_force : std::numeric_limits<double>::quiet_NaN()),
                               g.plot, {g.keep_plot_script});
                         },
                     .csv =
                         [&] {
                           const auto& S = r.series;
                           write_series_csv(g.output, {"t_s", "x_m", "z_true_m", "z_indicated_m", "force_N"},
                                            {&S.t, &S.x, &S.z, &S.u, &S.force});
                         },
                     .json = json,
                     .text = text,
                     .output_key = "series_file",
                     .output_what = "series"});
}

const CommandRegistration reg_contact(45, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<ContactCliOptions>();
  auto* sub = app.add_subcommand("contact",
                                 "Contact force along a scan, lift-off velocity on a sine, and free flights (stylus lift-off)");
  sub->add_option("--surface", o->surface, "Surface spec as for simulate (default: the sine of --amplitude and --spacing)");
  add_profile_file_flags(sub, o->profile);
  sub->add_option("--amplitude", o->amplitude, "Sine semi-amplitude for the closed-form lift-off velocity, e.g. 40um");
  sub->add_option("--peak-to-valley", o->peak_to_valley, "The sine's height as peak-to-valley instead of --amplitude");
  sub->add_option("--spacing", o->spacing, "Sine spacing (wavelength), e.g. 2mm");
  sub->add_option("--velocity", o->velocity, "Uniform scan velocity, e.g. 250mm/s");
  sub->add_option("--motion", o->motion, "Motion spec as for simulate, instead of --velocity");
  sub->add_option("--length", o->length, "Scan length (default: the surface's, or 10 periods of the sine)");
  sub->add_option("--time-step", o->time_step, "Time step (default: from w_n and the surface content)");
  sub->add_option("--amplitudes", o->amplitudes,
                  "Instead of one scan: the lift-off velocity against amplitude LOW:HIGH on the sine of --spacing, closed "
                  "form and simulated steady state (the figure of --plot), e.g. 5um:200um");
  sub->add_option("--points", o->points, "Amplitudes of --amplitudes (log-spaced)")->capture_default_str();
  sub->callback([&g, o] { with_fields(contact_field_flags(*o), [&] { contact_run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

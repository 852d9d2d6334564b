// scanbound sphere: the ISO 10360-5 scanning test on a reference sphere, predicted (docs/sphere.md):
// form range T, size error and test time tau at a velocity, against velocity (--velocities, --plot),
// and the plan of the test: the fastest tau with T <= MPE (--mpe).
#include "scanbound/sphere.hpp"

#include "common.hpp"
#include "scanbound/plot.hpp"

namespace scanbound::cli {
namespace {

struct SphereOptions {
  std::string velocity = "100mm/s", acceleration, diameter = "25mm", lobing, velocities, mpe,
              max_velocity = "500mm/s", min_velocity = "1mm/s", time_step;
  double inertial_gain = 1;
};

FieldFlags sphere_field_flags(const SphereOptions& o) {
  return {{"SphereTestInput.sphere_diameter_m", "--diameter", o.diameter},
          {"SphereTestInput.velocity_m_s", "--velocity", o.velocity},
          {"SphereTestInput.acceleration_m_s2", "--acceleration", o.acceleration},
          {"SphereTestInput.lobing", "--lobing", o.lobing},
          {"SphereTestInput.time_step_s", "--time-step", o.time_step},
          {"SphereTestInput.inertial_gain", "--inertial-gain"},
          {"SimulationOptions.time_step_s", "--time-step", o.time_step},
          {"velocities_m_s", "--velocities", o.velocities},
          {"SpherePlanInput.mpe_m", "--mpe", o.mpe},
          {"SpherePlanInput.max_velocity_m_s", "--max-velocity", o.max_velocity},
          {"SpherePlanInput.min_velocity_m_s", "--min-velocity", o.min_velocity}};
}

// --lobing K:AMPLITUDE[:PHASE_RAD]/K:AMPLITUDE/...  e.g. 3:0.2um/5:0.1um:1.57
std::vector<LobingHarmonic> sphere_parse_lobing(const std::string& text) {
  std::vector<LobingHarmonic> out;
  if (text.empty()) return out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('/', start), text.size());
    const std::string item = text.substr(start, end - start);
    const auto bad = [&](const std::string& why) {
      return InputError("--lobing", item, why + ": give K:AMPLITUDE[:PHASE_RAD] items separated by '/', e.g. 3:0.2um/5:0.1um");
    };
    const std::size_t c1 = item.find(':');
    if (c1 == std::string::npos) throw bad("has no ':'");
    const std::size_t c2 = item.find(':', c1 + 1);
    LobingHarmonic h;
    const std::string k = item.substr(0, c1);
    std::size_t used = 0;
    try {
      h.order = std::stoi(k, &used);
    } catch (const std::exception&) {
      throw bad("has no integer order K");
    }
    if (used != k.size() || h.order < 1) throw bad("has an order K that is not an integer >= 1");
    h.amplitude_m = parse_quantity(item.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1),
                                   Quantity::length, "--lobing");
    if (c2 != std::string::npos) {
      const std::string ph = item.substr(c2 + 1);
      try {
        h.phase_rad = std::stod(ph, &used);
      } catch (const std::exception&) {
        throw bad("has a phase that is not a number (radians)");
      }
      if (used != ph.size() || !std::isfinite(h.phase_rad)) throw bad("has a phase that is not a finite number (radians)");
    }
    out.push_back(h);
    start = end + 1;
  }
  return out;
}

// --velocities 10mm/s,20mm/s,...
std::vector<double> sphere_parse_velocities(const std::string& text) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    out.push_back(positive_quantity_option(text.substr(start, end - start), Quantity::velocity, "--velocities"));
    start = end + 1;
  }
  return out;
}

SphereTestInput sphere_input(const SphereOptions& o) {
  SphereTestInput in;
  in.sphere_diameter_m = positive_quantity_option(o.diameter, Quantity::length, "--diameter");
  in.velocity_m_s = positive_quantity_option(o.velocity, Quantity::velocity, "--velocity");
  if (!o.acceleration.empty())
    in.acceleration_m_s2 = positive_quantity_option(o.acceleration, Quantity::acceleration, "--acceleration");
  if (!o.time_step.empty()) in.time_step_s = positive_quantity_option(o.time_step, Quantity::time, "--time-step");
  in.lobing = sphere_parse_lobing(o.lobing);
  in.inertial_gain = o.inertial_gain;
  validate(in);
  return in;
}

void sphere_print_test(const SphereTestResult& r) {
  auto L = [](double v) { return format_quantity(v, Quantity::length); };
  fmt::print("  velocity {}, run-up {}\n", format_quantity(r.velocity_m_s, Quantity::velocity),
             r.acceleration_m_s2 ? "at " + format_quantity(*r.acceleration_m_s2, Quantity::acceleration) : std::string("none"));
  fmt::print("  form range T     {}  (about the least-squares centre, {} points)\n", L(r.form_range_m), r.points);
  fmt::print("  size error       {}  (fitted diameter {}; closed-form inertial part 2 a_n/w_n^2 = {})\n", L(r.size_error_m),
             format_quantity(r.fitted_diameter_m, Quantity::length, 8), L(2 * r.inertial_offset_m));
  fmt::print("  time tau         {}\n", format_quantity(r.time_s, Quantity::time));
  fmt::print("  {:<16} {:>10} {:>10} {:>12} {:>12} {:>12}\n", "path", "rho [mm]", "time [s]", "a_n [m/s^2]", "min [um]", "max [um]");
  for (const auto& p : r.paths)
    fmt::print("  {:<16} {:>10.4g} {:>10.4g} {:>12.4g} {:>12.4g} {:>12.4g}\n", p.name, p.circle_radius_m * 1e3, p.time_s,
               p.normal_acceleration_m_s2, p.min_radial_deviation_m * 1e6, p.max_radial_deviation_m * 1e6);
}

void sphere_run(GlobalOptions& g, const SphereOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  if (!g.plot.empty() && o.velocities.empty())
    throw InputError("--plot", g.plot, "needs --velocities (the figure is T and the size error against velocity)");
  SphereTestInput in = sphere_input(o);
  std::vector<double> velocities;
  if (!o.velocities.empty()) velocities = sphere_parse_velocities(o.velocities);
  std::optional<SpherePlanInput> plan;
  if (!o.mpe.empty()) {
    plan.emplace();
    plan->mpe_m = positive_quantity_option(o.mpe, Quantity::length, "--mpe");
    plan->max_velocity_m_s = positive_quantity_option(o.max_velocity, Quantity::velocity, "--max-velocity");
    plan->min_velocity_m_s = positive_quantity_option(o.min_velocity, Quantity::velocity, "--min-velocity");
    if (!(plan->min_velocity_m_s < plan->max_velocity_m_s))
      throw InputError("--min-velocity", o.min_velocity, fmt::format("must be below --max-velocity ({})", o.max_velocity));
  }
  const Probe p = g.load_probe();

  const SphereTestResult test = sphere_test(p, in);
  const std::vector<SphereTestResult> sweep = velocities.empty() ? std::vector<SphereTestResult>{} : sphere_test_sweep(p, in, velocities);
  std::optional<SpherePlanResult> planned;
  if (plan) {
    planned = plan_sphere_test(p, in, *plan);
    if (planned->status != SpherePlanStatus::ok) g.exit_code = exit_status;
  }
  if (!g.plot.empty())
    plot::render(plot::sphere_figure(sweep, plan ? plan->mpe_m : 0,
                                     fmt::format("ISO 10360-5 sphere test, predicted: probe {}, sphere {}", p.name,
                                                 format_quantity(in.sphere_diameter_m, Quantity::length))),
                 g.plot, {g.keep_plot_script});
  if (!g.output.empty()) {
    if (!sweep.empty()) {
      std::vector<double> v, t, s, tau;
      for (const auto& r : sweep) {
        v.push_back(r.velocity_m_s);
        t.push_back(r.form_range_m);
        s.push_back(r.size_error_m);
        tau.push_back(r.time_s);
      }
      write_series_csv(g.output, {"velocity_m_s", "form_range_m", "size_error_m", "time_s"}, {&v, &t, &s, &tau});
    } else {
      SphereTestInput keep = in;
      keep.keep_points = true;
      const SphereTestResult r = sphere_test(p, keep);
      std::vector<double> x, y, z;
      for (const auto& q : r.indicated_points_m) {
        x.push_back(q[0]);
        y.push_back(q[1]);
        z.push_back(q[2]);
      }
      write_series_csv(g.output, {"x_m", "y_m", "z_m"}, {&x, &y, &z});
    }
  }
  if (g.json) {
    nlohmann::json j = test;
    j["probe"] = p.name;
    j["inertial_gain"] = in.inertial_gain;
    j["lobing"] = nlohmann::json::array();
    for (const auto& h : in.lobing)
      j["lobing"].push_back({{"order", h.order}, {"amplitude_m", json_number(h.amplitude_m)}, {"phase_rad", json_number(h.phase_rad)}});
    if (!sweep.empty()) j["sweep"] = sweep;
    if (planned) {
      j["plan"] = *planned;
      j["plan"]["mpe_m"] = plan->mpe_m;
      j["plan"]["max_velocity_m_s"] = plan->max_velocity_m_s;
    }
    if (!g.output.empty()) j["output_file"] = g.output;
    if (!g.plot.empty()) j["plot_file"] = g.plot;
    print_json(j);
    return;
  }
  fmt::print("ISO 10360-5 sphere test, predicted: probe {}, sphere {}\n", p.name, format_quantity(in.sphere_diameter_m, Quantity::length));
  sphere_print_test(test);
  if (!sweep.empty()) {
    fmt::print("  {:>12} {:>12} {:>16} {:>10}\n", "v [mm/s]", "T [um]", "size error [um]", "tau [s]");
    for (const auto& r : sweep)
      fmt::print("  {:>12.5g} {:>12.5g} {:>16.5g} {:>10.4g}\n", r.velocity_m_s * 1e3, r.form_range_m * 1e6, r.size_error_m * 1e6, r.time_s);
  }
  if (planned) {
    fmt::print("plan (fastest tau with T <= MPE {}): {}\n", format_quantity(plan->mpe_m, Quantity::length), to_string(planned->status));
    fmt::print("  {}\n", with_flags(planned->message, sphere_field_flags(o)));
    if (planned->status == SpherePlanStatus::ok) {
      fmt::print("  largest velocity with T <= MPE found: {}\n", format_quantity(planned->allowable_velocity_m_s, Quantity::velocity));
      sphere_print_test(planned->test);
    }
  }
  if (!g.output.empty()) fmt::print("  written to {}\n", g.output);
  if (!g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
}

const CommandRegistration reg_sphere(75, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<SphereOptions>();
  auto* sub = app.add_subcommand("sphere", "The ISO 10360-5 scanning test on a reference sphere, predicted: form range T, size "
                                           "error, time; against velocity; the fastest test for an MPE on T");
  sub->add_option("--velocity", o->velocity, "Scanning velocity, e.g. 100mm/s")->capture_default_str();
  sub->add_option("--acceleration", o->acceleration,
                  "Run-up acceleration along each path from rest, e.g. 2m/s^2 (default: no run-up, scanned at the velocity throughout)");
  sub->add_option("--diameter", o->diameter, "Reference sphere diameter")->capture_default_str();
  sub->add_option("--lobing", o->lobing, "Form error: lobing harmonics K:AMPLITUDE[:PHASE_RAD]/..., e.g. 3:0.2um/5:0.1um");
  sub->add_option("--velocities", o->velocities, "Also the test at each velocity, e.g. 10mm/s,50mm/s,100mm/s (the figure of --plot)");
  sub->add_option("--mpe", o->mpe, "Plan: the fastest test whose form range T stays within this MPE, e.g. 1um");
  sub->add_option("--max-velocity", o->max_velocity, "Plan: the machine's velocity limit")->capture_default_str();
  sub->add_option("--min-velocity", o->min_velocity, "Plan: the lowest velocity tried")->capture_default_str();
  sub->add_option("--time-step", o->time_step, "Simulation time step (default: from w_n and the lobing)");
  sub->add_option("--inertial-gain", o->inertial_gain, "Factor g of the inertial offset g a_n/w_n^2 (docs/sphere.md)")
      ->capture_default_str()->check(CLI::Range(0.0, 1e6));
  sub->callback([&g, o] { with_fields(sphere_field_flags(*o), [&] { sphere_run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

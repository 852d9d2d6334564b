// scanbound accel: indicated peak heights of an accelerated scan over a sine and ΔA between two
// peaks, for one or more accelerations (paper Fig. 6-7).
#include "scanbound/deviation.hpp"
#include "scanbound/analysis.hpp"

#include "common.hpp"
#include "progress.hpp"
#include "scanbound/plot.hpp"

namespace scanbound::cli {
namespace {

struct AccelOptions {
  std::string amplitude, peak_to_valley, spacing, velocity, peaks = "1,5", length, time_step;
  std::vector<std::string> accelerations;
};

std::pair<int, int> parse_peaks(const std::string& text) {
  auto comma = text.find(',');
  if (comma == std::string::npos)
    throw InputError("--peaks", text, "must be two period indices FIRST,LAST, e.g. 1,5");
  double a = parse_number(text.substr(0, comma), "--peaks");
  double b = parse_number(text.substr(comma + 1), "--peaks");
  if (a != std::floor(a) || b != std::floor(b) || a < 1 || b <= a)
    throw InputError("--peaks", text, "must be two whole period indices FIRST,LAST with 1 <= FIRST < LAST");
  return {static_cast<int>(a), static_cast<int>(b)};
}

// The library's fields as this command's flags (cli/common.hpp with_fields).
FieldFlags field_flags(const AccelOptions& o) {
  const std::string& a = o.amplitude.empty() ? o.peak_to_valley : o.amplitude;
  const std::string a_flag = amplitude_flag(o.amplitude, o.peak_to_valley);
  return {{"AccelInput.amplitude_m", a_flag, a},
          {"AccelInput.spacing_m", "--spacing", o.spacing},
          {"AccelInput.velocity_m_s", "--velocity", o.velocity},
          {"AccelInput.accelerations_m_s2", "--acceleration"},
          {"AccelInput.first_peak", "--peaks", o.peaks},
          {"AccelInput.last_peak", "--peaks"},
          {"AccelInput.length_m", "--length", o.length},
          {"AccelInput.time_step_s", "--time-step", o.time_step},
          {"SimulationOptions.length_m", "--length", o.length},  // the scans it simulates
          {"SimulationOptions.time_step_s", "--time-step", o.time_step}};
}

void run(const GlobalOptions& g, const AccelOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  AccelInput in;
  in.amplitude_m = amplitude_option(o.amplitude, o.peak_to_valley);
  in.spacing_m = positive_quantity_option(o.spacing, Quantity::length, "--spacing");
  in.velocity_m_s = positive_quantity_option(o.velocity, Quantity::velocity, "--velocity");
  in.accelerations_m_s2.clear();
  if (o.accelerations.empty())
    throw InputError("--acceleration", "(missing)", "is required: give one or more, e.g. --acceleration 50mm/s^2");
  for (const auto& a : o.accelerations) in.accelerations_m_s2.push_back(positive_quantity_option(a, Quantity::acceleration, "--acceleration"));
  std::tie(in.first_peak, in.last_peak) = parse_peaks(o.peaks);
  if (!o.length.empty()) in.length_m = positive_quantity_option(o.length, Quantity::length, "--length");
  if (!o.time_step.empty()) in.time_step_s = positive_quantity_option(o.time_step, Quantity::time, "--time-step");
  in.threads = g.threads;
  const Probe p = g.load_probe();
  ProgressLine progress("accel");
  in.progress = progress.callback();
  const auto pts = acceleration_amplitude_curve(p, in);
  progress.finish();
  if (!g.plot.empty()) plot::render(plot::accel_figure(p, in, pts), g.plot, {g.keep_plot_script});

  if (!g.output.empty()) {
    std::vector<double> acc, k, x, v, h;
    for (const auto& pt : pts)
      for (const auto& pk : pt.all_peaks) {
        acc.push_back(pt.acceleration_m_s2);
        k.push_back(pk.index);
        x.push_back(pk.position_m);
        v.push_back(pk.velocity_m_s);
        h.push_back(pk.indicated_height_m);
      }
    // index_1: the period index k of A_k, a count (unit 1).
    write_series_csv(g.output, {"acceleration_m_s2", "index_1", "position_m", "velocity_m_s", "indicated_height_m"},
                     {&acc, &k, &x, &v, &h});
  }
  if (g.json) {
    nlohmann::json j;
    j["probe"] = p.name;
    j["surface_amplitude_m"] = in.amplitude_m;
    j["spacing_m"] = in.spacing_m;
    j["velocity_m_s"] = in.velocity_m_s;
    if (!g.plot.empty()) j["plot_file"] = g.plot;
    // "points": every acceleration's peaks, converted and dumped on the sweep's threads
    print_json_with_array(std::move(j), "points", pts.size(), [&](std::size_t i) { return nlohmann::json(pts[i]); },
                          g.threads);
    return;
  }
  fmt::print("accelerated scan: probe {}, sine amplitude {} ({} peak-to-valley), spacing {}, up to {}\n", p.name,
             format_quantity(in.amplitude_m, Quantity::length), format_quantity(2 * in.amplitude_m, Quantity::length),
             format_quantity(in.spacing_m, Quantity::length), format_quantity(in.velocity_m_s, Quantity::velocity));
  for (const auto& pt : pts) {
    fmt::print("  a = {:<12} dA = A_{} - A_{} = {}\n", format_quantity(pt.acceleration_m_s2, Quantity::acceleration),
               in.last_peak, in.first_peak, format_quantity(pt.delta_amplitude_m, Quantity::length));
    for (const auto& pk : pt.peaks)
      fmt::print("      peak {:>3} at x = {:<10} v = {:<12} indicated height {}\n", pk.index,
                 format_quantity(pk.position_m, Quantity::length), format_quantity(pk.velocity_m_s, Quantity::velocity),
                 format_quantity(pk.indicated_height_m, Quantity::length, 8));
  }
  if (!g.output.empty()) fmt::print("  peaks written to {}\n", g.output);
  if (!g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
}

const CommandRegistration reg_accel(30, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<AccelOptions>();
  auto* sub = app.add_subcommand("accel", "Peak heights and ΔA of scans accelerated from rest over a sine");
  sub->add_option("--amplitude", o->amplitude, "Sine semi-amplitude A, e.g. 40um");
  sub->add_option("--peak-to-valley", o->peak_to_valley, "Sine peak-to-valley height 2A, e.g. 80um");
  sub->add_option("--spacing", o->spacing, "Sine spacing l, e.g. 2mm")->required();
  sub->add_option("--velocity", o->velocity, "Velocity reached after the acceleration, e.g. 60mm/s")->required();
  sub->add_option("--acceleration", o->accelerations, "Acceleration from rest (repeat, or a comma list, for a curve), e.g. 50mm/s^2,200mm/s^2")
      ->delimiter(',')
      ->required();
  sub->add_option("--peaks", o->peaks, "Periods FIRST,LAST compared by ΔA = A_LAST - A_FIRST")->capture_default_str();
  sub->add_option("--length", o->length, "Scan length (default: LAST periods)");
  sub->add_option("--time-step", o->time_step, "Simulation time step (default: automatic)");
  sub->callback([&g, o] { with_fields(field_flags(*o), [&] { run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

// scanbound plan for a closed profile (roundness, ISO 12181): the fastest rotation speed whose indicated
// RONt (after the chosen filter) stays within the tolerance of the true one (docs/roundness.md).
#include "plan_closed.hpp"

#include <cctype>
#include <numbers>

#include "common.hpp"
#include "scanbound/roundness.hpp"

namespace scanbound::cli {

std::optional<int> roundness_filter_option(const std::string& text, const std::string& option) {
  std::string t;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (t == "none" || t == "0") return std::nullopt;
  if (t.ends_with("upr")) t.resize(t.size() - 3);
  for (int c : roundness_filter_cutoffs())
    if (t == std::to_string(c)) return c;
  throw InputError(option, text, "is not a cutoff of ISO 12181-2: use 15, 50, 150 or 500 (UPR), or none");
}

bool plan_surface_is_closed(const std::string& surface) { return is_closed_profile_spec(surface); }

std::shared_ptr<PlanClosedOptions> add_plan_closed_options(CLI::App& plan) {
  auto o = std::make_shared<PlanClosedOptions>();
  o->command = &plan;
  plan.add_option("--max-speed", o->max_speed,
                  "Closed profiles (--surface roundness:radius=10mm,harmonics=2:1um/15:0.5um or a CSV theta,r): the "
                  "fastest rotation speed, e.g. 600rpm")
      ->capture_default_str();
  plan.add_option("--acceleration", o->acceleration,
                  "Closed profiles: run-up from rest, e.g. 10rad/s^2 or 5mm/s^2 tangential (default: at speed from the start)");
  plan.add_option("--filter", o->filter, "Closed profiles: Gaussian filter cutoff 15, 50, 150 or 500 (UPR), or none")
      ->capture_default_str();
  return o;
}

namespace {

// The library's fields as this command's flags (cli/common.hpp with_fields).
FieldFlags plan_closed_flags(const PlanClosedOptions& o, const std::string& tolerance) {
  return {{"ClosedPlanInput.tolerance_m", "--tolerance", tolerance},
          {"ClosedPlanInput.max_speed_rad_s", "--max-speed", o.max_speed},
          {"ClosedPlanInput.acceleration_rad_s2", "--acceleration", o.acceleration},
          {"ClosedPlanInput.filter_upr", "--filter", o.filter}};
}

// plan's options for open profiles do not apply to a closed one: refuse them rather than ignore them.
void plan_closed_refuse_open_options(const PlanClosedOptions& o, const GlobalOptions& g) {
  for (const char* name : {"--max-velocity", "--max-acceleration", "--max-jerk", "--min-velocity", "--start-velocity",
                           "--end-velocity", "--measure", "--cutoff", "--length", "--grid-points", "--verify-against",
                           "--tip-radius", "--filtered-output", "--no-baselines", "--max-iterations"})
    if (o.command && o.command->count(name) > 0)
      throw InputError(name, o.command->get_option(name)->results().empty() ? "" : o.command->get_option(name)->results().front(),
                       "does not apply to a closed profile: its plan takes --tolerance, --max-speed, --acceleration and --filter");
  if (!g.output.empty()) throw InputError("-o", g.output, "does not apply to a closed-profile plan (it writes no plan file)");
  if (!g.plot.empty()) throw InputError("--plot", g.plot, "does not apply to a closed-profile plan");
}

double plan_closed_acceleration(const std::string& text, double radius_m) {
  try {
    return parse_quantity(text, Quantity::angular_acceleration, "--acceleration");
  } catch (const InputError&) {
    try {
      return parse_quantity(text, Quantity::acceleration, "--acceleration") / radius_m;
    } catch (const InputError&) {
      (void)parse_quantity(text, Quantity::angular_acceleration, "--acceleration");  // the angular message
      throw;
    }
  }
}

}  // namespace

void run_plan_closed(GlobalOptions& g, const PlanClosedOptions& o, const std::string& surface, const std::string& tolerance) {
  plan_closed_refuse_open_options(o, g);
  const ClosedProfile p = with_option("--surface", [&] { return parse_closed_profile_spec(surface); });
  ClosedPlanInput in;
  in.tolerance_m = positive_quantity_option(tolerance, Quantity::length, "--tolerance");
  in.max_speed_rad_s = positive_quantity_option(o.max_speed, Quantity::angular_velocity, "--max-speed");
  if (!o.acceleration.empty()) {
    const double a = plan_closed_acceleration(o.acceleration, p.nominal_radius_m);
    if (!(a > 0)) throw InputError("--acceleration", o.acceleration, "must be an acceleration > 0");
    in.acceleration_rad_s2 = a;
  }
  in.filter_upr = roundness_filter_option(o.filter);
  const Probe probe = g.load_probe();
  const FieldFlags flags = plan_closed_flags(o, tolerance);
  const ClosedPlanResult r = with_fields(flags, [&] { return plan_closed_profile(probe, p, in); });
  if (r.status != ClosedPlanStatus::ok) g.exit_code = exit_status;
  const std::string message = with_flags(r.message, flags);
  if (g.json) {
    nlohmann::json j = r;
    j["message"] = message;
    j["probe"] = probe.name;
    j["surface"] = surface;
    j["nominal_radius_m"] = json_number(p.nominal_radius_m);
    j["tangential_velocity_m_s"] = json_number(r.speed_rad_s * p.nominal_radius_m);
    j["tolerance_m"] = json_number(in.tolerance_m);
    j["max_speed_rad_s"] = json_number(in.max_speed_rad_s);
    j["acceleration_rad_s2"] = in.acceleration_rad_s2 ? json_number(*in.acceleration_rad_s2) : nlohmann::json(nullptr);
    j["filter_upr"] = in.filter_upr ? nlohmann::json(*in.filter_upr) : nlohmann::json(nullptr);
    print_json(j);
    return;
  }
  const auto ql = [](double v) { return format_quantity(v, Quantity::length); };
  fmt::print("closed-profile plan: probe {} (f_n = {:.5g} Hz, xi = {:.4g}), surface {}\n", probe.name,
             probe.natural_frequency_rad_s / (2 * std::numbers::pi), probe.damping_ratio, surface);
  fmt::print("  tolerance |RONt_indicated - RONt_true| <= {} ({}), max speed {}\n", ql(in.tolerance_m),
             in.filter_upr ? fmt::format("Gaussian filter {} UPR", *in.filter_upr) : std::string("unfiltered"),
             format_quantity(in.max_speed_rad_s, Quantity::angular_velocity));
  fmt::print("  status: {}\n", message);
  if (r.status == ClosedPlanStatus::infeasible) return;
  fmt::print("  speed {} ({:.6g} rad/s, tangential {}){}\n", format_quantity(r.speed_rad_s, Quantity::angular_velocity),
             r.speed_rad_s, format_quantity(r.speed_rad_s * p.nominal_radius_m, Quantity::velocity),
             r.limited_by_max_speed ? ", the machine's fastest: the tolerance holds up to it" : "");
  fmt::print("  RONt true {}; dynamic error {} in steady state, {} simulated with the run-up\n", ql(r.ront_true_m),
             ql(r.dynamic_error_m), ql(r.simulated_dynamic_error_m));
  if (in.acceleration_rad_s2)
    fmt::print("  run-up {} ({:.3g} revolutions at {}), then settling {}; scan time {} with one revolution measured\n",
               format_quantity(r.run_up_s, Quantity::time), r.run_up_revolutions,
               format_quantity(*in.acceleration_rad_s2, Quantity::angular_acceleration),
               format_quantity(r.settling_s, Quantity::time), format_quantity(r.scan_time_s, Quantity::time));
  else
    fmt::print("  at speed from the start: settling {}; scan time {} with one revolution measured\n",
               format_quantity(r.settling_s, Quantity::time), format_quantity(r.scan_time_s, Quantity::time));
}

}  // namespace scanbound::cli

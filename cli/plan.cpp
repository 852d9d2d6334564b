// scanbound plan: the fastest velocity profile whose verified deviation stays inside a tolerance.
#include <filesystem>

#include "common.hpp"
#include "progress.hpp"
#include "plan_closed.hpp"
#include "scanbound/plot.hpp"
#include "scanbound/filter.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/version.hpp"

namespace scanbound::cli {

// The one map from PlanInput's fields, as the library names them in errors and messages, to this
// command's flags. The texts stay empty: the library's values are what this command has always
// printed ("--tolerance '0' must be > 0").
const FieldFlags& plan_flags() {
  static const FieldFlags flags = {
      {"PlanInput.tolerance_m", "--tolerance"},
      {"PlanInput.max_velocity_m_s", "--max-velocity"},
      {"PlanInput.min_velocity_m_s", "--min-velocity"},
      {"PlanInput.max_acceleration_m_s2", "--max-acceleration"},
      {"PlanInput.max_jerk_m_s3", "--max-jerk"},
      {"PlanInput.start_velocity_m_s", "--start-velocity"},
      {"PlanInput.end_velocity_m_s", "--end-velocity"},
      {"PlanInput.measure", "--measure"},
      {"PlanInput.cutoff_m", "--cutoff"},
      {"PlanInput.verify_against", "--verify-against"},
      {"PlanInput.tip_radius_m", "--tip-radius"},
      {"PlanInput.length_m", "--length"},
      {"PlanInput.grid_points", "--grid-points"},
      {"PlanInput.max_iterations", "--max-iterations"},
      {"PlanInput.min_contact_force_n", "--min-contact-force"},
      {"PlanInput.uncertainty", "--coverage"},
      {"PlanInput.compensation.natural_frequency_error", "--model-error"},
      {"PlanInput.compensation.damping_ratio_error", "--model-error"},
      {"PlanInput.compensation.floor_m", "--noise"},
      {"PlanInput.compensation", "--compensated"},
      {"coverage", "--coverage"},
      {"Probe.uncertainty", "--probe"},
      {"probe.measuring_force", "--probe"},
      {"probe.preload_deflection", "--probe"},
  };
  return flags;
}

namespace {

struct PlanOptions {
  std::string surface = "paper-arc";
  ProfileFileFlags profile;  // --row, --column, --fill-gaps, --max-gap (X3P files)
  std::string tolerance = "0.08um", max_velocity = "200mm/s", max_acceleration = "200mm/s^2";
  std::string max_jerk, min_velocity, start_velocity, end_velocity, cutoff, length;
  std::string measure = "form";
  std::string verify_against = "auto", tip_radius;
  std::string filtered_output;
  long long grid_points = 0;  // signed: "-1" is an error, not 2^64 - 1
  int max_iterations = 40;
  bool no_baselines = false;
  std::string coverage;            // --coverage k: the robust plan over the probe's uncertainty box
  std::string min_contact_force;   // --min-contact-force F: a further bound (contact.hpp)
  bool compensated = false;        // --compensated: plan for the residual after compensation
  std::string model_error, noise;  // --model-error e_f,e_xi and --noise sigma of the compensation model
};

// A relative error: "0.5%" or a plain fraction "0.005", >= 0.
double plan_relative_error(const std::string& text, const std::string& flag) {
  std::string t = text;
  double scale = 1;
  if (!t.empty() && t.back() == '%') t.pop_back(), scale = 0.01;
  double v = 0;
  std::size_t used = 0;
  try {
    v = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (t.empty() || used != t.size() || !(v >= 0) || !std::isfinite(v))
    throw InputError(flag, text, "must be a relative error >= 0: a percentage (0.5%) or a fraction (0.005)");
  return v * scale;
}

// --compensated: the model errors from --model-error e_f,e_xi, else the probe's uncertainty box at the
// coverage (--coverage, else k = 2); the floor k sigma from --noise (below resonance |1/H| <= 1, so the
// compensated noise band is at most k sigma; docs/compensation.md).
std::optional<CompensationModel> plan_compensation_model(const PlanOptions& o, const Probe& p) {
  if (!o.compensated) {
    if (!o.model_error.empty()) throw InputError("--model-error", o.model_error, "applies with --compensated only");
    if (!o.noise.empty()) throw InputError("--noise", o.noise, "applies with --compensated only");
    return std::nullopt;
  }
  const double k = o.coverage.empty() ? 2.0 : coverage_option(o.coverage, "--coverage");
  double floor = 0;
  if (!o.noise.empty()) floor = k * quantity_option(o.noise, Quantity::length, "--noise");
  if (!(floor >= 0)) throw InputError("--noise", o.noise, "must be a length >= 0 (the sensor noise RMS, e.g. 20nm)");
  if (!o.model_error.empty()) {
    const auto comma = o.model_error.find(',');
    if (comma == std::string::npos)
      throw InputError("--model-error", o.model_error, "must be two relative errors, of f_n and of xi, e.g. 0.5%,5%");
    CompensationModel c;
    c.natural_frequency_error = plan_relative_error(o.model_error.substr(0, comma), "--model-error");
    c.damping_ratio_error = plan_relative_error(o.model_error.substr(comma + 1), "--model-error");
    c.floor_m = floor;
    return c;
  }
  if (!p.uncertainty)
    throw InputError("--compensated", p.name,
                     "needs the model's error: give --model-error (e.g. 0.5%,5%) or a probe file with [uncertainty] (identify writes it)");
  return with_fields(plan_flags(), [&] { return compensation_model_from_box(p, uncertainty_box(p, k), floor); });
}

// The plan against a baseline, in plain words: "plan 23.5 % shorter (1.31x faster)" or
// "plan 12.5x slower (+1151.9 % time)".
std::string comparison(double base, double plan) {
  if (!(std::isfinite(base) && std::isfinite(plan) && base > 0 && plan > 0)) return "no comparison";
  if (plan < base) return fmt::format("plan {:.1f} % shorter ({:.3g}x faster)", 100 * (1 - plan / base), base / plan);
  if (plan == base) return "plan as long";
  return fmt::format("plan {:.3g}x slower (+{:.1f} % time)", plan / base, 100 * (plan / base - 1));
}

std::string ql(double v) { return format_quantity(v, Quantity::length); }
std::string qv(double v) { return format_quantity(v, Quantity::velocity); }
std::string qt(double v) { return format_quantity(v, Quantity::time); }

void print_text(const Probe& p, const std::string& probe_option, const std::string& spec, const PlanInput& in,
                const PlanResult& r, const std::string& output, const std::string& filtered) {
  fmt::print("scan plan: probe {} (f_n = {:.5g} Hz, xi = {:.4g}), surface {}\n", p.name,
             p.natural_frequency_rad_s / (2 * std::numbers::pi), p.damping_ratio, spec);
  fmt::print("  limits: tolerance {} ({} measure), v_max {}, a_max {}{}{}\n", ql(in.tolerance_m), to_string(in.measure),
             qv(in.max_velocity_m_s), format_quantity(in.max_acceleration_m_s2, Quantity::acceleration),
             in.min_velocity_m_s > 0 ? ", v_min " + qv(in.min_velocity_m_s) : std::string(),
             in.max_jerk_m_s3 ? ", jerk " + format_quantity(*in.max_jerk_m_s3, Quantity::jerk) : std::string());
  fmt::print("  verified against ({}): {}\n", to_string(r.verified_against), with_flags(r.reference, plan_flags()));
  if (r.cutoff_m > 0 && r.verified_against != VerifyAgainst::mean_line)
    fmt::print("  planned on the ISO 16610-21 mean line (cutoff {}); smoothing shapes the plan, not the check\n", ql(r.cutoff_m));
  const std::string message = with_flags(r.message, plan_flags());
  fmt::print("  status: {}\n", message.starts_with(to_string(r.status))
                                  ? message
                                  : std::string(to_string(r.status)) + ": " + message);
  if (r.status == PlanStatus::infeasible) {
    if (std::isfinite(r.infeasible_position_m)) fmt::print("  infeasible at x = {}\n", ql(r.infeasible_position_m));
    if (std::isfinite(r.smallest_deviation_m))
      fmt::print("  smallest achievable deviation there: {}\n", ql(r.smallest_deviation_m));
    return;
  }
  fmt::print("  scan time {} over {} ({} knots, {} iteration{})\n", qt(r.scan_time_s),
             ql(r.x_m.back() - r.x_m.front()), r.x_m.size(), r.iterations, r.iterations == 1 ? "" : "s");
  fmt::print("  returned plan: {}\n", r.plan_source);
  fmt::print("  verified max deviation {} at x = {} (tolerance {}, against the {})\n", ql(r.max_deviation_m),
             ql(r.max_deviation_position_m), ql(r.tolerance_m), to_string(r.verified_against));
  auto base = [&](const char* name, const std::optional<Baseline>& b) {
    if (!b) return;
    if (b->status == BaselineStatus::infeasible) {
      fmt::print("  {:<22} infeasible (no velocity meets the tolerance)\n", name);
      return;
    }
    const bool returned = r.plan_source == name;
    fmt::print("  {:<22} {:<8} {}{}, max deviation {}{}  -> {}\n", name, to_string(b->status), qt(b->scan_time_s),
               std::isfinite(b->velocity_m_s) ? fmt::format(" at {}", qv(b->velocity_m_s)) : std::string(),
               ql(b->max_deviation_m),
               b->status == BaselineStatus::exceeds ? fmt::format(" > tolerance {}", ql(r.tolerance_m)) : std::string(),
               returned ? "returned as the plan" : comparison(b->scan_time_s, r.scan_time_s));
  };
  if (r.robust) {
    const auto& c = *r.robust;
    fmt::print("  robust over the model box (coverage k = {}: f_n in [{:.6g}, {:.6g}] Hz, xi in [{:.4g}, {:.4g}]): worst max "
               "deviation {} (f_n = {:.6g} Hz, xi = {:.4g}{}), planned for {} in {} round{}, {} models in the last\n",
               c.box.coverage, c.box.natural_frequency_lo_hz, c.box.natural_frequency_hi_hz, c.box.damping_ratio_lo,
               c.box.damping_ratio_hi, ql(c.max_deviation_m), c.natural_frequency_hz, c.damping_ratio,
               c.at_corner ? ", a corner" : "", ql(c.planned_tolerance_m), c.rounds, c.rounds == 1 ? "" : "s", c.models);
  }
  if (r.contact) {
    const auto& c = *r.contact;
    fmt::print("  contact force: at least {} asked (F0 = {}, preload {}: e <= {}); simulated minimum {} at x = {}{}\n",
               format_quantity(c.min_contact_force_n, Quantity::force), format_quantity(c.measuring_force_n, Quantity::force),
               ql(c.preload_deflection_m), ql(c.deviation_limit_m),
               format_quantity(c.verified_min_contact_force_n, Quantity::force), ql(c.position_m),
               c.lifted_off ? " (LIFTED OFF)" : "");
  }
  if (r.compensation) {
    const auto& c = *r.compensation;
    fmt::print("  compensated scan: model error f_n {:.3g} %, xi {:.3g} % -> residual <= {:.4g} max|e| + {}; |e| planned for {}, "
               "residual bound {}\n",
               100 * c.model.natural_frequency_error, 100 * c.model.damping_ratio_error, c.residual_factor,
               ql(c.model.floor_m), ql(c.deviation_tolerance_m), ql(c.residual_bound_m));
    if (std::isfinite(c.time_saved_s))
      fmt::print("  time saved by compensating: {} ({} compensated against {} uncompensated at the same verified deviation {}, "
                 "{:.3g}x faster)\n",
                 qt(c.time_saved_s), qt(r.scan_time_s), qt(c.uncompensated_scan_time_s), ql(in.tolerance_m), c.speedup);
    else
      fmt::print("  time saved by compensating: no comparison (the uncompensated plan at {} is {})\n", ql(in.tolerance_m),
                 to_string(c.uncompensated_status));
  }
  fmt::print("  baselines (each verified by simulation against the same profile; status ok, or exceeds the tolerance):\n");
  base("constant velocity", r.constant_velocity);
  base("paper's strategy", r.paper_strategy);
  base("paper as published", r.paper_as_published);
  fmt::print("  binding constraint along the scan:\n");
  const std::size_t shown = std::min<std::size_t>(r.segments.size(), 24);
  for (std::size_t i = 0; i < shown; ++i) {
    const auto& s = r.segments[i];
    fmt::print("    {:>10} .. {:<10} {:<12} v up to {}\n", ql(s.from_m), ql(s.to_m), to_string(s.binding), qv(s.max_velocity_m_s));
  }
  if (shown < r.segments.size()) {
    double len[4] = {0, 0, 0, 0};
    for (const auto& s : r.segments) len[static_cast<int>(s.binding)] += s.to_m - s.from_m;
    const double L = r.x_m.back() - r.x_m.front();
    fmt::print("    ... {} segments in all: tolerance {:.0f} %, velocity {:.0f} %, acceleration {:.0f} %, jerk {:.0f} % of the length\n",
               r.segments.size(), 100 * len[0] / L, 100 * len[1] / L, 100 * len[2] / L, 100 * len[3] / L);
  }
  // The replay hint names only what exists: the surface as given (a spec or the user's file), the
  // plan just written, and the filtered profile only when --filtered-output wrote it. The profile
  // the plan was verified against is the one to replay on: the raw one by default, the filtered one
  // for --verify-against mean-line; the tip envelope is no file (simulate replays on the raw profile).
  const std::string probe_arg = probe_option == "paper-table1" ? std::string() : " --probe " + probe_option;
  const bool on_filtered = r.verified_against == VerifyAgainst::mean_line && !filtered.empty();
  if (!output.empty())
    fmt::print("  plan written to {} (replay: scanbound{} simulate --surface {} --motion plan:{}){}\n", output, probe_arg,
               on_filtered ? filtered : spec, output,
               r.verified_against == VerifyAgainst::tip_envelope
                   ? "; it was verified on the tip envelope, the replay runs on the raw profile"
                   : std::string());
  if (!filtered.empty())
    fmt::print("  filtered profile written to {}{}\n", filtered,
               output.empty() || on_filtered
                   ? std::string()
                   : fmt::format(" (replay on it: scanbound{} simulate --surface {} --motion plan:{})", probe_arg,
                                 filtered, output));
}

// The options as a PlanInput (the command line's conventions: 0 = no jerk limit, none = no
// smoothing or tip, grid points 0 = automatic); the library's rules are checked by validate.
PlanInput plan_input(const PlanOptions& o) {
  PlanInput in;
  in.tolerance_m = quantity_option(o.tolerance, Quantity::length, "--tolerance");
  in.max_velocity_m_s = quantity_option(o.max_velocity, Quantity::velocity, "--max-velocity");
  in.max_acceleration_m_s2 = quantity_option(o.max_acceleration, Quantity::acceleration, "--max-acceleration");
  if (!o.max_jerk.empty()) {  // on the command line 0 means no jerk limit
    const double j = quantity_option(o.max_jerk, Quantity::jerk, "--max-jerk");
    if (j < 0) throw InputError("--max-jerk", format_value(j), "must be > 0 (or 0 for no jerk limit)");
    if (j != 0) in.max_jerk_m_s3 = j;
  }
  if (!o.min_velocity.empty()) in.min_velocity_m_s = quantity_option(o.min_velocity, Quantity::velocity, "--min-velocity");
  if (!o.start_velocity.empty()) in.start_velocity_m_s = quantity_option(o.start_velocity, Quantity::velocity, "--start-velocity");
  if (!o.end_velocity.empty()) in.end_velocity_m_s = quantity_option(o.end_velocity, Quantity::velocity, "--end-velocity");
  if (!o.length.empty()) in.length_m = positive_quantity_option(o.length, Quantity::length, "--length");
  if (!o.cutoff.empty()) {
    if (o.cutoff == "0" || o.cutoff == "none") {
      in.cutoff_m = 0;
    } else {
      in.cutoff_m = quantity_option(o.cutoff, Quantity::length, "--cutoff");
      if (!(*in.cutoff_m > 0)) throw InputError("--cutoff", o.cutoff, "must be a length > 0 (or none for no smoothing)");
    }
  }
  in.measure = parse_measure(o.measure);
  if (o.verify_against == "auto") in.verify_against = VerifyAgainst::automatic;
  else if (o.verify_against == "profile") in.verify_against = VerifyAgainst::profile;
  else if (o.verify_against == "tip-envelope") in.verify_against = VerifyAgainst::tip_envelope;
  else if (o.verify_against == "mean-line") in.verify_against = VerifyAgainst::mean_line;
  else throw InputError("--verify-against", o.verify_against, "must be one of auto, profile, tip-envelope, mean-line");
  if (!o.tip_radius.empty() && o.tip_radius != "none" && o.tip_radius != "0")
    in.tip_radius_m = positive_quantity_option(o.tip_radius, Quantity::length, "--tip-radius");
  // On the command line --grid-points 0 means automatic.
  if (o.grid_points == 1 || o.grid_points < 0)
    throw InputError("--grid-points", std::to_string(o.grid_points), "must be >= 2 (or 0 for automatic)");
  if (o.grid_points > 0) in.grid_points = static_cast<std::size_t>(o.grid_points);
  in.max_iterations = o.max_iterations;
  in.baselines = !o.no_baselines;
  if (o.surface == "paper-arc") in.published = paper_arc_published_strategy();
  return in;
}

// The plan as CSV, with what it was made for in comment lines (read back by `simulate --motion
// plan:FILE`, which refuses a scan of another length).
void write_plan_csv(const std::string& path, const Probe& p, const std::string& surface, const PlanInput& in,
                    const PlanResult& r) {
  std::vector<std::string> made_for = {
    fmt::format("scanbound {} plan", version_string),
    "probe = " + p.name,
    fmt::format("probe_natural_frequency_hz = {}", p.natural_frequency_rad_s / (2 * std::numbers::pi)),
    fmt::format("probe_damping_ratio = {}", p.damping_ratio),
    "surface = " + surface,
    fmt::format("length_m = {}", r.x_m.back() - r.x_m.front()),
    fmt::format("tolerance_m = {}", r.tolerance_m),
    "measure = " + std::string(to_string(in.measure)),
    fmt::format("max_velocity_m_s = {}", in.max_velocity_m_s),
    fmt::format("max_acceleration_m_s2 = {}", in.max_acceleration_m_s2)};
  if (in.max_jerk_m_s3) made_for.push_back(fmt::format("max_jerk_m_s3 = {}", *in.max_jerk_m_s3));
  if (in.min_velocity_m_s > 0) made_for.push_back(fmt::format("min_velocity_m_s = {}", in.min_velocity_m_s));
  made_for.push_back(fmt::format("cutoff_m = {}", r.cutoff_m));
  made_for.push_back("status = " + std::string(to_string(r.status)));
  made_for.push_back(fmt::format("max_deviation_m = {}", r.max_deviation_m));
  write_csv_atomic(path, {"x_m", "t_s", "v_m_s", "a_m_s2", "e_m"}, {&r.x_m, &r.t_s, &r.v_m_s, &r.a_m_s2, &r.e_m},
                   made_for);
}

// The result (json.hpp to_json) with its messages in the flags' words, and what it was asked for.
nlohmann::json plan_json(const Probe& p, const std::string& surface, const PlanInput& in, const PlanResult& r) {
  nlohmann::json j = r;
  j["message"] = with_flags(r.message, plan_flags());  // the library's words, its fields as the flags
  j["reference"] = with_flags(r.reference, plan_flags());
  j["probe"] = p.name;
  j["surface"] = surface;
  j["measure"] = to_string(in.measure);
  j["max_velocity_m_s"] = in.max_velocity_m_s;
  j["max_acceleration_m_s2"] = in.max_acceleration_m_s2;
  if (r.compensation) j["compensation"]["tolerance_m"] = in.tolerance_m;  // what the residual is held to
  if (in.max_jerk_m_s3) {
    double jm = 0;
    for (double v : r.jerk_m_s3) jm = std::max(jm, std::fabs(v));
    j["max_jerk_m_s3"] = *in.max_jerk_m_s3;
    j["plan_max_jerk_m_s3"] = jm;
    j["jerk_window_s"] = r.jerk_window_s;
  }
  return j;
}

void run(const GlobalOptions& g, const PlanOptions& o, GlobalOptions& gm) {
  check_output_path(g.output, "-o", {".csv"});
  check_output_path(o.filtered_output, "--filtered-output", {".csv"});
  plot::check_plot_path(g.plot);
  PlanInput in = plan_input(o);
  with_fields(plan_flags(), [&] { validate(in); });
  const Surface s = load_surface_option(o.surface, o.profile);
  const Probe p = g.load_probe();
  if (o.tip_radius.empty() && p.tip_radius_m) in.tip_radius_m = p.tip_radius_m;  // the probe file's tip_radius, if any
  in.threads = g.threads;
  ProgressLine progress("plan");
  in.progress = progress.callback();
  // Issue 14's extensions: the robust plan, the contact force, compensation.
  if (!o.coverage.empty())
    in.uncertainty = with_fields(plan_flags(), [&] { return uncertainty_box(p, coverage_option(o.coverage, "--coverage")); });
  if (!o.min_contact_force.empty()) {
    const double f = quantity_option(o.min_contact_force, Quantity::force, "--min-contact-force");
    if (!(f >= 0)) throw InputError("--min-contact-force", o.min_contact_force, "must be a force >= 0, e.g. 0.05N");
    in.min_contact_force_n = f;
  }
  in.compensation = plan_compensation_model(o, p);
  with_fields(plan_flags(), [&] { validate(in); });
  const PlanResult r = with_fields(plan_flags(), [&] { return plan_scan(p, s, in); });
  progress.finish();
  const bool have_plan = r.status != PlanStatus::infeasible && r.x_m.size() >= 2;
  if (have_plan && !g.output.empty()) write_plan_csv(g.output, p, o.surface, in, r);
  if (!o.filtered_output.empty() && r.surface.sampled()) {
    const auto* fp = r.surface.sampled();
    write_series_csv(o.filtered_output, {"x_m", "z_m"}, {&fp->x, &fp->z});
  }
  if (r.status != PlanStatus::ok) gm.exit_code = exit_status;
  if (have_plan && !g.plot.empty())
    plot::render(plot::plan_figure(r, fmt::format("Scan plan: probe {}, surface {}, tolerance {}", p.name, o.surface,
                                                  format_quantity(r.tolerance_m, Quantity::length))),
                 g.plot, {g.keep_plot_script});
  if (g.json) {
    nlohmann::json j = plan_json(p, o.surface, in, r);
    if (have_plan && !g.output.empty()) j["plan_file"] = g.output;
    if (have_plan && !g.plot.empty()) j["plot_file"] = g.plot;
    print_json(j);
  } else {
    print_text(p, g.probe, o.surface, in, r, have_plan ? g.output : std::string(), o.filtered_output);
    if (have_plan && !g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
    else if (!g.plot.empty()) fmt::print("  no figure written: there is no plan to draw\n");
  }
}

const CommandRegistration reg(60, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<PlanOptions>();
  auto* sub = app.add_subcommand(
      "plan", "Fastest velocity profile v(x) whose simulated deviation stays inside a tolerance (default: paper-arc with the paper's limits)");
  sub->add_option("--surface", o->surface,
                  "Surface: paper-arc | paper-sine | sine:amplitude=..,spacing=.. | bump:.. | A+B | FILE.csv (sampled profile) | FILE.x3p")
      ->capture_default_str();
  sub->add_option("--tolerance", o->tolerance, "Deviation bound, e.g. 0.08um")->capture_default_str();
  sub->add_option("--max-velocity", o->max_velocity, "Machine's maximum velocity")->capture_default_str();
  sub->add_option("--max-acceleration", o->max_acceleration, "Machine's maximum acceleration")->capture_default_str();
  sub->add_option("--max-jerk", o->max_jerk, "Jerk limit, e.g. 5m/s^3 (default: none)");
  sub->add_option("--min-velocity", o->min_velocity, "Smallest scan velocity (default 0)");
  sub->add_option("--start-velocity", o->start_velocity, "Velocity at x = 0 (default 0)");
  sub->add_option("--end-velocity", o->end_velocity, "Velocity at x = L (default 0)");
  sub->add_option("--measure", o->measure, "Deviation measure: form (z_m - z) or form-lag (after the lag tau)")->capture_default_str();
  sub->add_option("--cutoff", o->cutoff,
                  "ISO 16610-21 Gaussian cutoff for sampled profiles (default 0.25mm; none = no smoothing)");
  add_profile_file_flags(sub, o->profile);
  sub->add_option("--length", o->length, "Scan length (default: the surface's length)");
  sub->add_option("--grid-points", o->grid_points, "Planning grid knots (default: the samples, or automatic)");
  sub->add_option("--max-iterations", o->max_iterations, "Verification/tightening rounds")->capture_default_str();
  sub->add_option("--verify-against", o->verify_against,
                  "What the deviation is verified against: auto (the profile as given, or its tip envelope with a tip "
                  "radius), profile, tip-envelope, mean-line (the smoothed planning profile: not what the probe meets)")
      ->capture_default_str();
  sub->add_option("--tip-radius", o->tip_radius,
                  "Stylus tip radius, e.g. 1.5mm: verify against the profile as the ball meets it (ISO 16610-41 "
                  "envelope; default: the probe file's tip_radius, else none)");
  sub->add_flag("--no-baselines", o->no_baselines, "Skip the baselines");
  sub->add_option("--filtered-output", o->filtered_output, "Write the smoothed profile the plan is made on (ISO 16610-21 mean line) as CSV");
  sub->add_option("--coverage", o->coverage,
                  "Coverage factor k, e.g. 2: the robust plan, holding the tolerance for every model of the probe's "
                  "uncertainty box f_n +- k u(f_n), xi +- k u(xi) (the probe file's [uncertainty]; docs/bounds.md)");
  sub->add_option("--min-contact-force", o->min_contact_force,
                  "Least contact force along the scan, e.g. 0.05N (needs measuring_force in the probe file; docs/liftoff.md)");
  sub->add_flag("--compensated", o->compensated,
                "Plan a scan to be compensated afterwards (scanbound compensate): the tolerance bounds the residual "
                "after compensation; reports the time saved against the uncompensated plan (docs/compensation.md)");
  sub->add_option("--model-error", o->model_error,
                  "With --compensated: relative errors of the model's f_n and xi, e.g. 0.5%,5% (default: the probe's "
                  "uncertainty box at --coverage, else k = 2)");
  sub->add_option("--noise", o->noise, "With --compensated: the sensor noise RMS, e.g. 20nm (a floor of k sigma)");
  auto closed = add_plan_closed_options(*sub);  // closed profiles (roundness): cli/plan_closed.cpp
  sub->callback([&g, o, closed] {
    if (plan_surface_is_closed(o->surface)) {
      for (auto [flag, given] : {std::pair{"--coverage", !o->coverage.empty()},
                                 std::pair{"--min-contact-force", !o->min_contact_force.empty()},
                                 std::pair{"--compensated", o->compensated}})
        if (given) throw InputError(flag, o->surface, "applies to open profiles only, not to a closed profile (roundness)");
      return run_plan_closed(g, *closed, o->surface, o->tolerance);
    }
    run(g, *o, g);
  });
});

}  // namespace
}  // namespace scanbound::cli

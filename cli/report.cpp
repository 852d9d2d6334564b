// scanbound report -o report.html: one self-contained HTML page with every analysis (src/report.cpp).
#include "common.hpp"
#include "progress.hpp"
#include <filesystem>

#include "scanbound/plot.hpp"
#include "scanbound/report.hpp"

namespace scanbound::cli {
namespace {

struct ReportOptions {
  std::string surface = "paper-arc", tolerance = "0.08um", max_velocity = "200mm/s", max_acceleration = "200mm/s^2",
              amplitude, spacing, measure = "form";
  ProfileFileFlags profile;  // --row, --column, --fill-gaps, --max-gap for --surface FILE.x3p
};

const CommandRegistration reg_report(95, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<ReportOptions>();
  auto* sub = app.add_subcommand("report", "One self-contained HTML report of every analysis (-o report.html)");
  sub->add_option("--surface", o->surface, "Surface to plan (as for plan/simulate)")->capture_default_str();
  add_profile_file_flags(sub, o->profile);
  sub->add_option("--tolerance", o->tolerance, "Deviation tolerance")->capture_default_str();
  sub->add_option("--max-velocity", o->max_velocity, "Machine's maximum velocity")->capture_default_str();
  sub->add_option("--max-acceleration", o->max_acceleration, "Machine's maximum acceleration")->capture_default_str();
  sub->add_option("--amplitude", o->amplitude, "Sine semi-amplitude for the curve/accel/spectrum sections (default: from the surface)");
  sub->add_option("--spacing", o->spacing, "Sine spacing for those sections (default: the surface's period or shortest feature)");
  sub->add_option("--measure", o->measure, "The one deviation measure of the whole report: amplitude, form or form-lag")
      ->capture_default_str();
  sub->callback([&g, o] {
    if (g.output.empty()) throw InputError("-o", "(missing)", "is required: give the HTML file to write, e.g. -o report.html");
    check_output_path(g.output, "-o", {".html", ".htm"});
    plot::check_plot_path((std::filesystem::path(g.output).parent_path() / "figure.svg").string(), "-o");
    ReportInput in;
    in.surface_spec = o->surface;
    in.surface = load_surface_option(o->surface, o->profile);
    in.tolerance_m = positive_quantity_option(o->tolerance, Quantity::length, "--tolerance");
    in.max_velocity_m_s = positive_quantity_option(o->max_velocity, Quantity::velocity, "--max-velocity");
    in.max_acceleration_m_s2 = positive_quantity_option(o->max_acceleration, Quantity::acceleration, "--max-acceleration");
    if (!o->amplitude.empty()) in.sine_amplitude_m = positive_quantity_option(o->amplitude, Quantity::length, "--amplitude");
    if (!o->spacing.empty()) in.sine_spacing_m = positive_quantity_option(o->spacing, Quantity::length, "--spacing");
    in.measure = parse_measure(o->measure);
    if (in.measure == DeviationMeasure::amplitude)
      throw InputError("--measure", o->measure,
                       "cannot be planned for, and the report keeps one measure throughout: use form (default) or form-lag");
    in.command_line = g.command_line;
    for (const auto& f : plan_flags()) in.field_names.emplace_back(f.field, f.flag);
    in.probe = g.load_probe();
    in.threads = g.threads;
    ProgressLine progress("report");
    in.progress = progress.callback();
    const auto r = build_report(in);
    progress.finish();
    write_file_atomic(g.output, r.html);
    if (r.plan_status != PlanStatus::ok) g.exit_code = exit_status;  // as plan: the report is written, the plan is not ok
    if (g.json) {
      nlohmann::json wl = nlohmann::json::array();
      for (const auto& w : r.wavelengths) wl.push_back({{"wavelength_m", json_number(w.wavelength_m)}, {"amplitude_m", json_number(w.amplitude_m)}});
      print_json({{"report", g.output}, {"figures", r.figures}, {"measure", to_string(in.measure)},
                  {"analysed_amplitude_m", json_number(r.analysed_amplitude_m)}, {"analysed_spacing_m", json_number(r.analysed_spacing_m)},
                  {"dominant_wavelengths", wl}, {"allowable_velocity_m_s", json_number(r.allowable_velocity_m_s)},
                  {"plan_scan_time_s", json_number(r.plan_time_s)}, {"plan_status", to_string(r.plan_status)}});
      return;
    }
    fmt::print("report written to {} ({} figures){}\n", g.output, r.figures,
               r.plan_status == PlanStatus::ok ? "" : fmt::format("; the plan is {} (exit code 3)", to_string(r.plan_status)));
  });
});

}  // namespace
}  // namespace scanbound::cli

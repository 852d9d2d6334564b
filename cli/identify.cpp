// scanbound identify: a probe model (f_n, xi with uncertainties) from a free-decay recording.
#include <filesystem>

#include "common.hpp"
#include "scanbound/identify.hpp"
#include "scanbound/plot.hpp"

namespace scanbound::cli {
namespace {

struct IdentifyCliOptions {
  std::string file, column, time_column, release, end, name;
  ProfileFileFlags profile;  // --row, --fill-gaps, --max-gap (X3P files; --column is the one above)
  bool resample = false;
};

void run(GlobalOptions& g, const IdentifyCliOptions& o) {
  check_output_path(g.output, "-o", {".toml"});
  plot::check_plot_path(g.plot);
  if (o.file.empty())
    throw InputError("FILE", "(missing)", "is required: give the free-decay recording, a CSV like t_s,z_um");
  IdentifyOptions opt;
  if (!o.release.empty()) opt.release_time_s = quantity_option(o.release, Quantity::time, "--release");
  if (!o.end.empty()) opt.end_time_s = quantity_option(o.end, Quantity::time, "--end");
  // The options' fields as this command sets them. The library's value (its SI time, formatted) is
  // kept in the message, as this command has always printed it ('--release '100 s' is outside ...').
  const FieldFlags flags = {{"IdentifyOptions.release_time_s", "--release"}, {"IdentifyOptions.end_time_s", "--end"}};
  SignalOptions so;
  so.resample = o.resample;
  so.min_samples = 64;
  const UniformSignal s = load_recording(g, o.file, so, o.column, o.time_column, o.profile);
  const IdentifyResult r = with_fields(flags, [&] { return identify_free_decay(s, opt); });
  if (r.status != IdentifyStatus::ok) g.exit_code = exit_status;
  std::string name = o.name.empty() ? std::filesystem::path(o.file).stem().string() : o.name;
  const bool write = !g.output.empty() && r.status == IdentifyStatus::ok;
  if (write) save_probe_file(identified_probe(r, name), g.output);
  if (!g.plot.empty())
    plot::render(plot::identify_figure(s, r, fmt::format("Free-decay identification of {}: {}", o.file, to_string(r.status))),
                 g.plot, {g.keep_plot_script});

  if (g.json) {
    nlohmann::json j = r;
    j["file"] = o.file;
    j["resampled"] = s.resampled;
    j["probe_file"] = write ? nlohmann::json(g.output) : nlohmann::json(nullptr);
    if (!g.plot.empty()) j["plot_file"] = g.plot;
    print_json(j);
    return;
  }
  fmt::print("free-decay identification of {} ({} samples at {:.6g} Hz{})\n", o.file, s.values.size(), s.sample_rate_hz(),
             s.resampled ? ", resampled" : "");
  if (!r.segment.description.empty()) fmt::print("  found: {}\n", r.segment.description);
  if (std::isfinite(r.fft_frequency_hz)) {
    fmt::print("  FFT peak {:.6g} Hz", r.fft_frequency_hz);
    if (std::isfinite(r.envelope_damping_ratio))
      fmt::print(", log-envelope xi w_n = {:.5g} 1/s (xi = {:.4g})", r.envelope_decay_rate_1_s, r.envelope_damping_ratio);
    fmt::print("  (starting values)\n");
  }
  if (r.has_estimate()) {
    fmt::print("  (± is a standard uncertainty, k = 1)\n");
    fmt::print("  natural frequency  f_n = {:.8g} Hz ± {:.3g} Hz\n", r.natural_frequency_hz, r.natural_frequency_uncertainty_hz);
    fmt::print("  damping ratio      xi  = {:.6g} ± {:.3g}\n", r.damping_ratio, r.damping_ratio_uncertainty);
    fmt::print("  damped frequency   f_d = {:.8g} Hz ± {:.3g} Hz, Q = {:.5g} ± {:.3g}\n", r.damped_frequency_hz,
               r.damped_frequency_uncertainty_hz, r.quality_factor, r.quality_factor_uncertainty);
    fmt::print("  decay amplitude B = {}, offset {}, drift {}\n", format_quantity(r.amplitude_m, Quantity::length),
               format_quantity(r.offset_m, Quantity::length), format_quantity(r.drift_m_s, Quantity::velocity));
    fmt::print("  residual RMS {}, SNR {:.1f} dB, {:.1f} cycles, {} samples\n",
               format_quantity(r.residual_rms_m, Quantity::length), r.snr_db, r.cycles_used, r.samples_used);
  }
  fmt::print("  status {}: {}\n", to_string(r.status), r.message);
  if (write) fmt::print("  probe written to {} (use --probe {})\n", g.output, g.output);
  else if (!g.output.empty()) fmt::print("  no probe file written: no trustworthy model\n");
  if (!g.plot.empty()) fmt::print("  figure written to {}\n", g.plot);
}

const CommandRegistration reg_identify(70, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<IdentifyCliOptions>();
  auto* sub = app.add_subcommand(
      "identify", "Identify the probe (f_n, xi with uncertainties) from a free-decay recording; -o FILE.toml saves it");
  sub->add_option("FILE", o->file, "Recording: CSV with a time and a height column, units in the header (t_s,z_um), "
                                    "or FILE.x3p (its axis read as time in s)");
  sub->add_option("--column", o->column,
                  "Signal column, its whole name with or without the unit (default z, else z_indicated, else the "
                  "first non-time column)");
  sub->add_option("--time-column", o->time_column, "Time column name (default t, else the first column)");
  add_profile_file_flags(sub, o->profile, false);  // X3P: --column N is the x index
  sub->add_flag("--resample", o->resample, "Interpolate a non-uniformly sampled recording onto a uniform grid");
  sub->add_option("--release", o->release, "Start of the free decay (default: detected), e.g. 12ms");
  sub->add_option("--end", o->end, "End of the fit (default: where the decay sinks into the noise)");
  sub->add_option("--name", o->name, "Name of the identified probe (default: the file's stem)");
  sub->callback([&g, o] { run(g, *o); });
});

}  // namespace
}  // namespace scanbound::cli

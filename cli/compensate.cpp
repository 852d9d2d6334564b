// scanbound compensate: the true profile recovered from a fast scan by a regularized inverse of H
// (docs/compensation.md).
#include "common.hpp"
#include "scanbound/compensate.hpp"
#include "scanbound/signal.hpp"

namespace scanbound::cli {
namespace {

struct CompensateCliOptions {
  std::string file, method = "wiener", lambda, noise, column, velocity;
  ProfileFileFlags profile;  // --row, --fill-gaps, --max-gap (and --column as the x index) for FILE.x3p
};

FieldFlags compensate_field_flags(const CompensateCliOptions& o) {
  return {{"CompensationInput.lambda", "--lambda", o.lambda},
          {"CompensationInput.noise_rms_m", "--noise", o.noise},
          {"method", "--method", o.method}};
}

// The record: a time column t (a `scanbound simulate -o` series, or a recording t_s,z_um), or a
// position column x with --velocity (t = x / v). Signal: --column, else z_indicated, else z.
struct CompensateRecord {
  UniformSignal y;
  std::vector<double> x, z_true;
};

// FILE.x3p: its profile's axis is time [s], or with --velocity the position x [m] (t = x / v); its
// heights are the indicated signal (no z_true).
CompensateRecord compensate_read_x3p(const CompensateCliOptions& o) {
  const X3PLoadedProfile p = load_x3p_profile_option(o.file, x3p_flags_with_column(o.profile, o.column));
  CompensateRecord rec;
  std::vector<double> t = p.x;
  if (!o.velocity.empty()) {
    const double v = positive_quantity_option(o.velocity, Quantity::velocity, "--velocity");
    rec.x = p.x;
    for (double& ti : t) ti = (ti - p.x.front()) / v;
  }
  rec.y = make_uniform_signal(t, p.z, {}, p.description);
  return rec;
}

CompensateRecord compensate_read(const CompensateCliOptions& o) {
  if (is_x3p_file(o.file)) return compensate_read_x3p(o);
  require_no_profile_file_flags(x3p_flags_with_column(o.profile, ""), fmt::format("'{}'", o.file));
  const CsvTable tab = read_csv(o.file);
  const std::string& f = o.file;
  CompensateRecord rec;
  std::vector<double> t;
  if (tab.has("x")) rec.x = to_si(tab.column("x", f), Quantity::length, f);
  if (!o.velocity.empty()) {
    const double v = positive_quantity_option(o.velocity, Quantity::velocity, "--velocity");
    if (rec.x.empty())
      throw InputError("--velocity", o.velocity, fmt::format("needs a position column x in {} (e.g. x_mm)", f));
    for (double xi : rec.x) t.push_back((xi - rec.x.front()) / v);
  } else if (tab.has("t")) {
    t = to_si(tab.column("t", f), Quantity::time, f);
  } else {
    throw InputError("--velocity", "(missing)",
                     fmt::format("is required: {} has no time column t; give the scan velocity, e.g. --velocity 50mm/s", f));
  }
  const std::string col = !o.column.empty() ? o.column : tab.has("z_indicated") ? "z_indicated" : "z";
  const std::vector<double> y = with_option("--column", [&] { return to_si(tab.column(col, f), Quantity::length, f); });
  if (tab.has("z_true")) rec.z_true = to_si(tab.column("z_true", f), Quantity::length, f);
  rec.y = make_uniform_signal(t, y, {}, f);
  return rec;
}

double compensate_max_interior(const std::vector<double>& a, const std::vector<double>& b, std::size_t edge) {
  double m = 0;
  for (std::size_t j = edge; j + edge < a.size(); ++j) m = std::max(m, std::abs(a[j] - b[j]));
  return m;
}

void compensate_run(GlobalOptions& g, const CompensateCliOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  if (o.file.empty()) throw InputError("FILE", "(missing)", "is required: give the scan, a CSV like t_s,z_indicated_m");
  CompensationInput in;
  in.method = parse_compensation_method(o.method, "method");
  if (!o.lambda.empty()) {
    double v = 0;
    std::size_t used = 0;
    try { v = std::stod(o.lambda, &used); } catch (const std::exception&) { used = 0; }
    if (used != o.lambda.size() || !(v > 0) || !std::isfinite(v))
      throw InputError("--lambda", o.lambda, "must be a number > 0 (dimensionless Tikhonov weight, e.g. 1e-3)");
    in.lambda = v;
  }
  if (!o.noise.empty()) in.noise_rms_m = positive_quantity_option(o.noise, Quantity::length, "--noise");
  const CompensateRecord rec = compensate_read(o);
  const Probe p = g.load_probe();
  const CompensationResult r = compensate(p, rec.y, in);
  if (r.status != CompensationStatus::ok) g.exit_code = exit_status;
  std::vector<double> t(r.z_m.size());
  for (std::size_t j = 0; j < t.size(); ++j) t[j] = rec.y.start_time_s + double(j) * rec.y.time_step_s;
  if (!g.output.empty()) {
    std::vector<std::string> header = {"t_s", "z_indicated_m", "z_compensated_m", "band_m", "residual_m"};
    std::vector<const std::vector<double>*> cols = {&t, &rec.y.values, &r.z_m, &r.band_m, &r.residual_m};
    if (rec.x.size() == t.size()) {
      header.insert(header.begin() + 1, "x_m");
      cols.insert(cols.begin() + 1, &rec.x);
    }
    write_series_csv(g.output, header, cols);
  }
  const bool truth = rec.z_true.size() == r.z_m.size();
  const double unc = truth ? compensate_max_interior(rec.y.values, rec.z_true, r.edge_samples) : 0;
  const double comp = truth ? compensate_max_interior(r.z_m, rec.z_true, r.edge_samples) : 0;
  if (g.json) {
    nlohmann::json j = r;
    j["file"] = o.file;
    j["probe"] = p.name;
    if (truth) {
      j["uncompensated_max_abs_deviation_m"] = json_number(unc);
      j["compensated_max_abs_deviation_m"] = json_number(comp);
      j["improvement"] = json_number(unc / comp);
    }
    if (!g.output.empty()) j["series_file"] = g.output;
    print_json(j);
    return;
  }
  fmt::print("compensation of {} ({} samples at {:.6g} Hz), probe {}, method {}\n", o.file, r.z_m.size(),
             rec.y.sample_rate_hz(), p.name, to_string(r.method));
  fmt::print("  noise floor {} RMS{}, signal band up to {:.5g} Hz, lambda {:.4g}\n",
             format_quantity(r.noise_rms_m, Quantity::length), in.noise_rms_m ? " (given)" : " (estimated)",
             r.signal_band_hz, r.lambda);
  fmt::print("  uncertainty band (k = {:g}) up to {} over the interior ({} samples at each end not assessed)\n",
             r.coverage_factor, format_quantity(r.max_abs_band_m, Quantity::length), r.edge_samples);
  fmt::print("  residual against the model: {} RMS\n", format_quantity(r.rms_residual_m, Quantity::length));
  if (truth)
    fmt::print("  against the file's z_true: max |e| {} uncompensated, {} compensated ({:.1f}x smaller)\n",
               format_quantity(unc, Quantity::length), format_quantity(comp, Quantity::length), unc / comp);
  fmt::print("  status {}: {}\n", to_string(r.status), r.message);
  if (!g.output.empty()) fmt::print("  series written to {}\n", g.output);
}

const CommandRegistration reg_compensate(75, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<CompensateCliOptions>();
  auto* sub = app.add_subcommand("compensate",
                                 "Recover the true profile from a fast scan by inverting the probe's H with regularization");
  sub->add_option("FILE", o->file,
                  "Scan: CSV with t and z_indicated (as `simulate -o` writes) or t,z / x,z with --velocity; units in the header");
  sub->add_option("--method", o->method, "wiener (Tikhonov inverse, FFT) or rts (Kalman + RTS smoother)")->capture_default_str();
  sub->add_option("--lambda", o->lambda, "Tikhonov weight (default: |H|^2 at the band edge where the record meets 10x its noise floor)");
  sub->add_option("--noise", o->noise, "Sensor noise RMS, e.g. 20nm (default: estimated from the record's upper band)");
  sub->add_option("--column", o->column, "Indicated height column (default z_indicated, else z); of an X3P surface: the x index");
  add_profile_file_flags(sub, o->profile, false);  // X3P: --column N is the x index
  sub->add_option("--velocity", o->velocity, "Scan velocity for a file with x but no t column, e.g. 250mm/s");
  sub->callback([&g, o] { with_fields(compensate_field_flags(*o), [&] { compensate_run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

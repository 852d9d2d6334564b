// scanbound spectrum: amplitude spectrum, Welch PSD or spectrogram of a recording or a simulated scan,
// and the spectrum against velocity (--sweep) for a sine surface.
#include <algorithm>
#include <cmath>

#include "common.hpp"
#include "progress.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/analysis.hpp"
#include "scanbound/plot.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/surface.hpp"

namespace scanbound::cli {
namespace {

struct SpectrumCliOptions {
  std::string file;
  std::string surface, motion, length, time_step, signal = "response";
  std::string window = "hann", zero_pad = "1", segment, overlap = "0.5";
  std::string column, time_column;
  ProfileFileFlags profile;  // --row, --fill-gaps, --max-gap (X3P files; --column is the one above)
  bool resample = false, keep_mean = false, psd = false, spectrogram = false, sweep = false;
  std::string amplitude, peak_to_valley, spacing, velocities, periods = "32";
  long long points = 20;  // signed: "-1" is an error, not 2^64 - 1
};

double fraction_option(const std::string& text, const std::string& option, double lo, double hi, bool hi_open) {
  const double v = parse_number(text, option);
  if (!(v >= lo) || (hi_open ? !(v < hi) : !(v <= hi)))
    throw InputError(option, text, fmt::format("must be in [{}, {}{}", lo, hi, hi_open ? ")" : "]"));
  return v;
}

// The signal to analyse: a recording or a simulated scan.
struct Signal {
  UniformSignal s;
  std::string source;
  std::string label;  // legend entry of its spectrum
};

Signal load_signal(const GlobalOptions& g, const SpectrumCliOptions& o) {
  const bool sim = !o.surface.empty() || !o.motion.empty();
  if (!o.file.empty() && sim)
    throw InputError("FILE", o.file, "and --surface/--motion are both given: analyse a file or a simulated scan");
  Signal out;
  if (!o.file.empty()) {
    SignalOptions so;
    so.resample = o.resample;
    so.min_samples = 8;
    out.s = load_recording(g, o.file, so, o.column, o.time_column, o.profile);
    out.source = o.file;
    out.label = "recording";
    return out;
  }
  if (!sim)
    throw InputError("FILE", "(missing)",
                     "is required: give a recording (CSV t_s,z_um), or --surface and --motion for a simulated "
                     "scan, or --sweep");
  if (o.surface.empty() || o.motion.empty())
    throw InputError(o.surface.empty() ? "--surface" : "--motion", "(missing)",
                     "is required with --surface/--motion: give both, e.g. --surface paper-sine "
                     "--motion uniform:velocity=30mm/s");
  const Surface s = load_surface_option(o.surface, x3p_flags_with_column(o.profile, o.column));
  double length = o.length.empty() ? s.length() : positive_quantity_option(o.length, Quantity::length, "--length");
  if (!(length > 0))
    throw InputError("--length", o.length.empty() ? "(missing)" : o.length,
                     "is required for a surface without a natural length: give e.g. --length 10mm");
  const Motion m = with_option("--motion", [&] { return parse_motion_spec(o.motion, length); });
  SimulationOptions so;
  so.length_m = length;
  if (!o.time_step.empty()) so.time_step_s = positive_quantity_option(o.time_step, Quantity::time, "--time-step");
  const Probe p = g.load_probe();
  const SimulationResult r = simulate(p, s, m, so);
  const auto& S = r.series;
  out.s.time_step_s = r.time_step_s;
  out.s.origin = "simulation";
  if (o.signal == "response") {
    out.s.values = S.z_m;
    out.label = "simulated response z_indicated";
  } else if (o.signal == "deviation") {
    out.s.values = S.e;
    out.label = "simulated deviation e = z_indicated - z_true";
  } else if (o.signal == "height") {
    out.s.values = S.z;
    out.label = "simulated height z_true";
  } else {
    throw InputError("--signal", o.signal, "must be response, deviation or height");
  }
  out.source = fmt::format("simulated {} (probe {}, {}, {})", o.signal, p.name, s.description(), m.description());
  return out;
}

// Default spectrogram frame: the power of two nearest below n/16 samples, 64 to 8192 (about 30
// frames at the default 50 % overlap, so that a scan's sweep through the band shows as a ridge; a
// fixed 256 samples gave 2-bin-wide bands on long simulated scans).
std::size_t default_spectrogram_segment(std::size_t n) {
  std::size_t L = 64;
  while (L * 2 <= n / 16 && L < 8192) L *= 2;
  return L;
}

std::size_t segment_samples(const SpectrumCliOptions& o, const UniformSignal& s, std::size_t fallback) {
  if (o.segment.empty()) return std::min(fallback, s.values.size());
  const double d = positive_quantity_option(o.segment, Quantity::time, "--segment");
  const double k = std::round(d / s.time_step_s);
  if (k < 8)
    throw InputError("--segment", o.segment,
                     fmt::format("is shorter than 8 samples at dt = {}: use a longer segment",
                                 format_quantity(s.time_step_s, Quantity::time)));
  if (k > static_cast<double>(s.values.size()))
    throw InputError("--segment", o.segment,
                     fmt::format("is longer than the signal ({}): use a shorter segment",
                                 format_quantity(s.time_step_s * static_cast<double>(s.values.size()), Quantity::time)));
  return static_cast<std::size_t>(k);
}

// The library's fields as this command's flags (cli/common.hpp with_fields). The library's own values
// are kept in these messages (they say the segment in samples, the velocity with its unit).
FieldFlags field_flags(const SpectrumCliOptions& o) {
  const std::string a_flag = amplitude_flag(o.amplitude, o.peak_to_valley);
  return {{"window", "--window"},
          {"SpectrumOptions.zero_padding", "--zero-pad"},
          {"StftOptions.zero_padding", "--zero-pad"},
          {"WelchOptions.segment_length", "--segment"},
          {"StftOptions.segment_length", "--segment"},
          {"WelchOptions.overlap", "--overlap"},
          {"StftOptions.overlap", "--overlap"},
          {"SweepInput.amplitude_m", a_flag},
          {"SweepInput.spacing_m", "--spacing"},
          {"SweepInput.velocities_m_s", "--velocities"},
          {"SweepInput.periods", "--periods"},
          {"SimulationOptions.length_m", "--length", o.length},
          {"SimulationOptions.time_step_s", "--time-step", o.time_step}};
}

void run_sweep(const GlobalOptions& g, const SpectrumCliOptions& o) {
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  SweepInput in;
  in.amplitude_m = amplitude_option(o.amplitude, o.peak_to_valley);
  in.spacing_m = positive_quantity_option(o.spacing, Quantity::length, "--spacing");
  if (o.velocities.empty())
    throw InputError("--velocities", "(missing)", "is required with --sweep: give a range, e.g. 2mm/s:600mm/s");
  const auto [vlo, vhi] = parse_range(o.velocities, Quantity::velocity, "--velocities");
  if (o.points < 1) throw InputError("--points", std::to_string(o.points), "must be >= 1");
  in.periods = static_cast<int>(fraction_option(o.periods, "--periods", 4, 1e6, false));
  // Bounded work before the velocity table is built: each velocity simulates at least periods x
  // samples_per_period steps (spectrum_sweep checks the exact count once the table exists).
  const double least_per_velocity = static_cast<double>(in.periods) * in.samples_per_period;
  require_evaluations(static_cast<double>(o.points) * least_per_velocity, in.limits, "--points",
                      std::to_string(o.points), "simulation steps (at least --periods x 200 per velocity)",
                      fmt::format("give --points <= {:.0f}", std::floor(in.limits.max_evaluations / least_per_velocity)));
  const auto points = static_cast<std::size_t>(o.points);
  for (std::size_t i = 0; i < points; ++i)
    in.velocities_m_s.push_back(points == 1 ? vlo : vlo + (vhi - vlo) * static_cast<double>(i) / static_cast<double>(points - 1));
  in.window = parse_window(o.window);
  in.threads = g.threads;
  const Probe p = g.load_probe();
  ProgressLine progress("spectrum");
  in.progress = progress.callback();
  const SweepResult r = spectrum_sweep(p, in);
  progress.finish();

  finish_command(
      g, {.figure =
              [&] {
                plot::render(plot::sweep_figure(p, in, r,
                                                fmt::format("Spectrum against velocity: probe {}, sine A = {}, l = {}",
                                                            p.name, format_quantity(in.amplitude_m, Quantity::length),
                                                            format_quantity(in.spacing_m, Quantity::length))),
                             g.plot, {g.keep_plot_script});
              },
          .csv = [&] { write_points_csv<SweepPoint>(g.output, r.points, sweep_point_fields()); },
          .json =
              [&] {
                nlohmann::json j = r;
                j["probe"] = p.name;
                j["surface_amplitude_m"] = in.amplitude_m;
                j["spacing_m"] = in.spacing_m;
                j["periods"] = in.periods;
                j["window"] = to_string(in.window);
                return j;
              },
          .text =
              [&] {
                fmt::print(
                    "spectrum against velocity: probe {}, sine A = {}, l = {} ({} periods analysed per velocity, {} "
                    "window)\n",
                    p.name, format_quantity(in.amplitude_m, Quantity::length),
                    format_quantity(in.spacing_m, Quantity::length), in.periods, to_string(in.window));
                if (std::isfinite(r.resonance_velocity_m_s))
                  fmt::print("  resonance velocity {}\n",
                             format_quantity(r.resonance_velocity_m_s, Quantity::velocity));
                fmt::print("  {:>12} {:>12} {:>12} {:>14} {:>14} {:>14}\n", "v", "v/l [Hz]", "f_dom [Hz]", "A_dom",
                           "A|H|", "e_dom");
                for (const auto& pt : r.points)
                  fmt::print("  {:>12} {:>12.6g} {:>12.6g} {:>14} {:>14} {:>14}\n",
                             format_quantity(pt.velocity_m_s, Quantity::velocity), pt.excitation_frequency_hz,
                             pt.dominant_frequency_hz, format_quantity(pt.dominant_amplitude_m, Quantity::length),
                             format_quantity(pt.steady_amplitude_m, Quantity::length),
                             format_quantity(pt.deviation_dominant_amplitude_m, Quantity::length));
              },
          .output_what = "points"});
}

// --psd: the Welch density into psd and j["psd"], and its figure; returns the text line.
std::string welch_part(const GlobalOptions& g, const SpectrumCliOptions& o, const Signal& sig, Window window,
                       double overlap, nlohmann::json& j, plot::Figure& fig, PowerSpectralDensity& psd) {
  const UniformSignal& s = sig.s;
  const double dt = s.time_step_s;
  WelchOptions wo;
  wo.window = window;
  wo.overlap = overlap;
  wo.remove_mean = !o.keep_mean;
  wo.segment_length = segment_samples(o, s, 256);
  psd = welch_psd(s.values, dt, wo);
  j["psd"] = psd;
  j["psd"]["segment_duration_s"] = dt * static_cast<double>(psd.segment_length);
  j["psd"]["overlap"] = overlap;
  if (!g.plot.empty()) fig = plot::psd_figure(psd, "Power spectral density of " + sig.source, sig.label);
  return fmt::format("Welch PSD of {}: {} segments of {} ({} samples, {} window, overlap {}), total power {} rms\n",
                     sig.source, psd.segments,
                     format_quantity(dt * static_cast<double>(psd.segment_length), Quantity::time), psd.segment_length,
                     to_string(window), overlap, format_quantity(j["psd"]["rms_m"].get<double>(), Quantity::length));
}

// --spectrogram: the STFT into sg and j["spectrogram"] (with the ridge of dominant frequencies), and its
// figure; returns the text line.
std::string spectrogram_part(const GlobalOptions& g, const SpectrumCliOptions& o, const Signal& sig, Window window,
                             double overlap, double pad, nlohmann::json& j, plot::Figure& fig, Spectrogram& sg) {
  const UniformSignal& s = sig.s;
  const double dt = s.time_step_s;
  StftOptions st;
  st.window = window;
  st.overlap = overlap;
  st.zero_padding = pad;
  st.remove_mean = !o.keep_mean;
  st.segment_length = segment_samples(o, s, default_spectrogram_segment(s.values.size()));
  sg = spectrogram(s.values, dt, s.start_time_s, st);
  nlohmann::json ridge = nlohmann::json::array();
  for (std::size_t f = 0; f < sg.frames; ++f) {
    std::size_t best = 1;
    for (std::size_t k = 1; k < sg.bins; ++k)
      if (sg.at(f, k) > sg.at(f, best)) best = k;
    ridge.push_back({{"time_s", sg.time_s[f]}, {"dominant_frequency_hz", sg.frequency_hz[best]}, {"dominant_amplitude_m", sg.at(f, best)}});
  }
  j["spectrogram"] = sg;
  j["spectrogram"]["overlap"] = overlap;
  j["spectrogram"]["ridge"] = ridge;
  if (!g.plot.empty()) fig = plot::spectrogram_figure(sg, "Spectrogram of " + sig.source);
  return fmt::format("spectrogram of {}: {} frames of {} every {} ({} window), resolution {:.6g} Hz\n", sig.source,
                     sg.frames, format_quantity(sg.segment_duration_s, Quantity::time),
                     format_quantity(sg.hop_s, Quantity::time), to_string(window), sg.frequency_resolution_hz);
}

// The spectrogram's -o: one row per frame and bin, t_s,frequency_hz,spectral_amplitude_m.
void spectrogram_write_csv(const std::string& path, const Spectrogram& sg) {
  std::vector<double> tt, ff, aa;
  tt.reserve(sg.amplitude.size());
  ff.reserve(sg.amplitude.size());
  for (std::size_t f = 0; f < sg.frames; ++f)
    for (std::size_t k = 0; k < sg.bins; ++k) {
      tt.push_back(sg.time_s[f]);
      ff.push_back(sg.frequency_hz[k]);
    }
  aa = sg.amplitude;
  write_series_csv(path, {"t_s", "frequency_hz", "spectral_amplitude_m"}, {&tt, &ff, &aa});
}

void run(const GlobalOptions& g, const SpectrumCliOptions& o) {
  if (o.sweep) return run_sweep(g, o);
  if (o.psd && o.spectrogram) throw InputError("--psd", "--spectrogram", "cannot be combined: choose one");
  check_output_path(g.output, "-o", {".csv"});
  plot::check_plot_path(g.plot);
  const Window window = parse_window(o.window);
  const double pad = fraction_option(o.zero_pad, "--zero-pad", 1, 1024, false);
  const double overlap = fraction_option(o.overlap, "--overlap", 0, 1, true);
  const Signal sig = load_signal(g, o);
  const UniformSignal& s = sig.s;
  const double dt = s.time_step_s;

  SpectrumOptions so;
  so.window = window;
  so.zero_padding = pad;
  so.remove_mean = !o.keep_mean;
  const AmplitudeSpectrum sp = amplitude_spectrum(s.values, dt, so);
  const auto peaks = spectral_peaks(sp, 5, 1e-3);

  nlohmann::json j = sp;
  j["source"] = sig.source;
  j["duration_s"] = dt * static_cast<double>(sp.samples);
  j["resampled"] = s.resampled;
  j["peaks"] = peaks;

  // The figure is built before -o is written, so a figure that cannot be drawn leaves no output.
  const bool plot = !g.plot.empty();
  plot::Figure fig;
  PowerSpectralDensity psd;
  Spectrogram sg;
  std::string part_text;
  std::function<void()> csv;
  if (o.psd) {
    part_text = welch_part(g, o, sig, window, overlap, j, fig, psd);
    csv = [&] { write_series_csv(g.output, {"frequency_hz", "psd_m2_Hz"}, {&psd.frequency_hz, &psd.psd}); };
  } else if (o.spectrogram) {
    part_text = spectrogram_part(g, o, sig, window, overlap, pad, j, fig, sg);
    csv = [&] { spectrogram_write_csv(g.output, sg); };
  } else {
    if (plot) fig = plot::spectrum_figure(sp, "Amplitude spectrum of " + sig.source, sig.label);
    csv = [&] {
      write_series_csv(g.output, {"frequency_hz", "spectral_amplitude_m"}, {&sp.frequency_hz, &sp.amplitude});
    };
  }
  const auto text = [&] {
    fmt::print("{}", part_text);
    fmt::print("spectrum of {}: {} samples at {:.6g} Hz, {} window, FFT length {}\n", sig.source, sp.samples,
               sp.sample_rate_hz, to_string(window), sp.fft_length);
    fmt::print("  dominant frequency {:.8g} Hz, amplitude {} (resolution {:.4g} Hz, interpolated)\n",
               sp.dominant.frequency_hz, format_quantity(sp.dominant.amplitude, Quantity::length, 6),
               sp.frequency_resolution_hz);
    for (std::size_t i = 1; i < peaks.size(); ++i)
      fmt::print("  peak {:.8g} Hz, amplitude {}\n", peaks[i].frequency_hz,
                 format_quantity(peaks[i].amplitude, Quantity::length, 6));
    // A dominant "frequency" within two resolutions of 0 Hz is no oscillation the record resolves: a
    // step (the release of a free decay), a drift or the record's own length. Say so, and name the
    // strongest peak above it.
    if (sp.dominant.frequency_hz < 2 * sp.frequency_resolution_hz) {
      const auto above = std::find_if(peaks.begin(), peaks.end(), [&](const SpectralPeak& pk) {
        return pk.frequency_hz >= 2 * sp.frequency_resolution_hz;
      });
      fmt::print(
          "  note: the dominant component lies within two resolutions of 0 Hz: a step, a drift or the record's length, "
          "not an oscillation it resolves{}; for a free-decay recording use `scanbound identify`\n",
          above == peaks.end() ? std::string()
                               : fmt::format(" (strongest oscillation: {:.8g} Hz, {})", above->frequency_hz,
                                             format_quantity(above->amplitude, Quantity::length, 6)));
    }
  };
  finish_command(g, {.figure = [&] { plot::render(fig, g.plot, {g.keep_plot_script}); },
                     .csv = csv,
                     .json = [&] { return j; },
                     .text = text});
}

const CommandRegistration reg_spectrum(60, [](CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<SpectrumCliOptions>();
  auto* sub = app.add_subcommand(
      "spectrum",
      "Amplitude spectrum (dominant frequency and amplitude), Welch PSD or spectrogram of a recording or a simulated "
      "scan; --sweep: spectrum against velocity for a sine surface");
  sub->add_option("FILE", o->file, "Recording: CSV with a time and a height column, units in the header (t_s,z_um), "
                                    "or FILE.x3p (its axis read as time in s)");
  sub->add_option("--column", o->column,
                  "Signal column, its whole name with or without the unit (z_indicated or z_indicated_m; default z, "
                  "else z_indicated, else the first non-time column)");
  sub->add_option("--time-column", o->time_column, "Time column name (default t, else the first column)");
  add_profile_file_flags(sub, o->profile, false);  // X3P: --column N is the x index
  sub->add_flag("--resample", o->resample, "Interpolate a non-uniformly sampled recording onto a uniform grid");
  sub->add_option("--surface", o->surface, "Simulated scan: surface spec (as for simulate)");
  sub->add_option("--motion", o->motion, "Simulated scan: motion spec (as for simulate)");
  sub->add_option("--length", o->length, "Simulated scan: length (default: the surface's own)");
  sub->add_option("--time-step", o->time_step, "Simulated scan: time step (default: automatic)");
  sub->add_option("--signal", o->signal,
                  "Simulated scan: response (z_indicated), deviation (e = z_indicated - z_true) or height (z_true)")
      ->capture_default_str();
  sub->add_option("--window", o->window, "Window: rectangular, hann or flat-top")->capture_default_str();
  sub->add_option("--zero-pad", o->zero_pad, "Zero-padding factor (FFT length = factor x samples)")->capture_default_str();
  sub->add_flag("--keep-mean", o->keep_mean, "Do not subtract the mean before the transform");
  sub->add_flag("--psd", o->psd, "Welch power spectral density (-o writes frequency_hz,psd_m2_Hz)");
  sub->add_flag("--spectrogram", o->spectrogram,
                "Short-time Fourier transform (-o writes t_s,frequency_hz,spectral_amplitude_m)");
  sub->add_option("--segment", o->segment, "Segment length for --psd/--spectrogram, a time (default: 256 samples for --psd; for --spectrogram "
                  "the power of two nearest below 1/16 of the signal, 64 to 8192 samples)");
  sub->add_option("--overlap", o->overlap, "Overlap of segments, a fraction in [0, 1)")->capture_default_str();
  sub->add_flag("--sweep", o->sweep, "Spectrum against velocity for a sine surface (simulated scans)");
  sub->add_option("--amplitude", o->amplitude, "--sweep: sine semi-amplitude, e.g. 40um");
  sub->add_option("--peak-to-valley", o->peak_to_valley, "--sweep: sine peak-to-valley height, e.g. 80um");
  sub->add_option("--spacing", o->spacing, "--sweep: sine spacing l, e.g. 2mm");
  sub->add_option("--velocities", o->velocities, "--sweep: velocity range, e.g. 2mm/s:600mm/s");
  sub->add_option("--points", o->points, "--sweep: number of velocities")->capture_default_str();
  sub->add_option("--periods", o->periods, "--sweep: surface periods analysed per velocity")->capture_default_str();
  sub->callback([&g, o] { with_fields(field_flags(*o), [&] { run(g, *o); }); });
});

}  // namespace
}  // namespace scanbound::cli

// Plot builders: the engine's results as figures (display units: µm, mm, mm/s, mm/s², Hz, dB, deg).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scanbound/error.hpp"
#include "scanbound/plot.hpp"
#include "scanbound/units.hpp"

namespace scanbound::plot {

namespace {
constexpr double two_pi = 2 * std::numbers::pi;

std::string um(double m, int sig = 3) { return fmt::format("{:.{}g} µm", m * to_um, sig); }
std::string mm_s(double v, int sig = 4) { return fmt::format("{:.{}g} mm/s", v * to_mm, sig); }

std::vector<double> scaled(const std::vector<double>& v, double k) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] * k;
  return out;
}

Series line(std::string label, std::vector<double> x, std::vector<double> y, std::string color = "",
            bool dashed = false, double width = 1.5) {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = std::move(color);
  s.dashed = dashed;
  s.width = width;
  return s;
}

const char* roman(int stage) { return stage == 1 ? "I" : stage == 2 ? "II" : "III"; }
const char* stage_color(int stage) { return stage == 1 ? "#55aa55" : stage == 2 ? "#ddaa33" : "#cc5555"; }

void add_stages_and_markers(Panel& pn, const CurveResult& r) {
  for (const auto& st : r.stages) {
    Band b;
    b.x_from = st.from_m_s * to_mm;
    b.x_to = st.to_m_s * to_mm;
    b.label = std::string("stage ") + roman(st.stage);
    b.color = stage_color(st.stage);
    pn.bands.push_back(b);
  }
  if (std::isfinite(r.resonance_velocity_m_s))
    pn.markers.push_back({r.resonance_velocity_m_s * to_mm, "resonance " + mm_s(r.resonance_velocity_m_s), "#cc0000"});
  if (r.allowable.status == AllowableStatus::ok && std::isfinite(r.allowable.velocity_m_s))
    pn.markers.push_back({r.allowable.velocity_m_s * to_mm, "allowable " + mm_s(r.allowable.velocity_m_s), "#1f5fbf"});
}

double measure_value(const CurvePoint& c, DeviationMeasure m) {
  switch (m) {
    case DeviationMeasure::amplitude: return c.amplitude_deviation_m;
    case DeviationMeasure::form: return c.form_deviation_m;
    case DeviationMeasure::form_lag: return c.form_lag_deviation_m;
  }
  return 0;
}
}  // namespace

void decimate_minmax(const std::vector<double>& x, const std::vector<double>& y, std::size_t buckets,
                     std::vector<double>& xo, std::vector<double>& yo) {
  const std::size_t n = std::min(x.size(), y.size());
  xo.clear();
  yo.clear();
  if (n <= 4 * buckets || buckets == 0) {
    xo.assign(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(n));
    yo.assign(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n));
    return;
  }
  const std::size_t per = (n + buckets - 1) / buckets;
  for (std::size_t b = 0; b < n; b += per) {
    const std::size_t e = std::min(n, b + per);
    std::size_t imin = b, imax = b;
    for (std::size_t i = b; i < e; ++i) {
      if (y[i] < y[imin]) imin = i;
      if (y[i] > y[imax]) imax = i;
    }
    std::size_t idx[4] = {b, std::min(imin, imax), std::max(imin, imax), e - 1};
    std::size_t last = static_cast<std::size_t>(-1);
    for (std::size_t i : idx) {
      if (i == last) continue;
      xo.push_back(x[i]);
      yo.push_back(y[i]);
      last = i;
    }
  }
}

Figure probe_bode_figure(const std::vector<Probe>& probes, double f_min, double f_max) {
  if (probes.empty()) throw InputError("probes", "(none)", "give at least one probe to draw");
  double fn_lo = INFINITY, fn_hi = 0;
  for (const auto& p : probes) {
    validate(p);
    const double fn = p.natural_frequency_rad_s / two_pi;
    fn_lo = std::min(fn_lo, fn);
    fn_hi = std::max(fn_hi, fn);
  }
  if (!(f_min > 0)) f_min = fn_lo / 100;
  if (!(f_max > f_min)) f_max = fn_hi * 10;
  Figure f;
  f.title = probes.size() == 1 ? "Bode diagram of probe " + probes[0].name + ", H(s) = z_indicated/z_true"
                               : "Bode diagram, H(s) = z_indicated/z_true";
  Panel mag, ph;
  mag.title = "magnitude";
  mag.x_label = "frequency f [Hz]";
  mag.y_label = "|H| [dB]";
  mag.log_x = true;
  mag.legend = "bottom left";
  ph.title = "phase";
  ph.x_label = "frequency f [Hz]";
  ph.y_label = "arg H [deg]";
  ph.log_x = true;
  ph.legend = "bottom left";
  const std::size_t n = 1200;
  for (const auto& p : probes) {
    const auto c = characteristics(p);
    std::vector<double> fx(n), db(n), deg(n);
    // Log grid plus points clustered at the peak so its height is drawn right.
    for (std::size_t i = 0; i < n; ++i) fx[i] = f_min * std::pow(f_max / f_min, static_cast<double>(i) / (n - 1));
    if (std::isfinite(c.resonance_frequency_hz)) {
      for (int k = -200; k <= 200; ++k) {
        const double fr = c.resonance_frequency_hz * (1 + 4 * c.damping_ratio * k / 200.0);
        if (fr > f_min && fr < f_max) fx.push_back(fr);
      }
      std::sort(fx.begin(), fx.end());
    }
    db.resize(fx.size());
    deg.resize(fx.size());
    for (std::size_t i = 0; i < fx.size(); ++i) {
      const auto H = frequency_response(p, two_pi * fx[i]);
      db[i] = 20 * std::log10(std::abs(H));
      deg[i] = std::arg(H) * 180 / std::numbers::pi;
    }
    const std::string label = fmt::format("{} (f_n = {:.5g} Hz, ξ = {:.4g})", p.name, c.natural_frequency_hz, c.damping_ratio);
    mag.series.push_back(line(label, fx, db));
    ph.series.push_back(line(label, fx, deg));
    if (std::isfinite(c.resonance_frequency_hz)) {
      const std::string m = fmt::format("peak {:.5g} Hz, {:.3g} dB", c.resonance_frequency_hz, 20 * std::log10(c.peak_gain));
      mag.markers.push_back({c.resonance_frequency_hz, probes.size() == 1 ? m : "", "#cc0000"});
    }
  }
  ph.y_min = -185;
  ph.y_max = 5;
  f.panels = {mag, ph};
  return f;
}

Figure curve_figure(const Probe& p, const CurveInput& in, const CurveResult& r) {
  Figure f;
  f.title = fmt::format("Velocity-amplitude curve: {}, sine A = {} (peak-to-valley {}), l = {} mm", p.name,
                        um(in.amplitude_m), um(2 * in.amplitude_m), in.spacing_m * to_mm);
  std::vector<double> v, am, dev;
  for (const auto& c : r.points) {
    v.push_back(c.velocity_m_s * to_mm);
    am.push_back(c.amplitude_m * to_um);
    dev.push_back(std::fabs(measure_value(c, in.measure)) * to_um);
  }
  Panel a;
  a.title = "steady-state indicated amplitude";
  a.x_label = "scan velocity v [mm/s]";
  a.y_label = "indicated amplitude A_m [µm]";
  a.series.push_back(line("A_m = A |H(j 2π v/l)|", v, am, "#1f77b4", false, 2));
  a.legend = "center right";
  a.hlines.push_back({in.amplitude_m * to_um, "true amplitude A = " + um(in.amplitude_m), "#555555"});
  add_stages_and_markers(a, r);
  Panel d;
  d.title = fmt::format("{} deviation against the tolerance", to_string(in.measure));
  d.x_label = "scan velocity v [mm/s]";
  d.y_label = fmt::format("|{} deviation| [µm]", to_string(in.measure));
  d.log_y = true;
  d.series.push_back(line(fmt::format("|{} deviation|", to_string(in.measure)), v, dev, "#ff7f0e", false, 2));
  d.hlines.push_back({in.tolerance_m * to_um, "tolerance " + um(in.tolerance_m), "#d62728"});
  add_stages_and_markers(d, r);
  d.legend = "bottom right";
  f.panels = {a, d};
  return f;
}

Figure curve_family_figure(const Probe& p, const std::vector<CurveInput>& inputs,
                           const std::vector<CurveResult>& curves, const std::vector<std::string>& labels,
                           const std::string& title) {
  Figure f;
  f.title = title.empty() ? "Velocity-amplitude curves, probe " + p.name : title;
  Panel a;
  a.title = "steady-state indicated amplitude";
  a.x_label = "scan velocity v [mm/s]";
  a.y_label = "indicated amplitude A_m [µm]";
  a.legend = "top right";
  Panel d;
  d.title = "amplitude deviation A_m - A";
  d.x_label = "scan velocity v [mm/s]";
  d.y_label = "|A_m - A| [µm]";
  d.log_y = true;
  d.legend = "bottom right";
  for (std::size_t k = 0; k < curves.size(); ++k) {
    std::vector<double> v, am, dev;
    for (const auto& c : curves[k].points) {
      v.push_back(c.velocity_m_s * to_mm);
      am.push_back(c.amplitude_m * to_um);
      dev.push_back(std::fabs(c.amplitude_deviation_m) * to_um);
    }
    const std::string lab = k < labels.size() ? labels[k] : fmt::format("curve {}", k + 1);
    a.series.push_back(line(lab, v, am));
    d.series.push_back(line(lab, v, dev));
    if (std::isfinite(curves[k].resonance_velocity_m_s))
      a.markers.push_back({curves[k].resonance_velocity_m_s * to_mm, "", "#cc0000"});
  }
  if (!inputs.empty()) d.hlines.push_back({inputs[0].tolerance_m * to_um, "tolerance " + um(inputs[0].tolerance_m)});
  f.panels = {a, d};
  return f;
}

TransientCurve transient_curve(const Probe& p, double A, double l, double v0, double v1, std::size_t points,
                               int periods, unsigned threads, const ProgressCallback& progress) {
  if (points < 2) throw InputError("points", std::to_string(points), "must be >= 2");
  TransientCurve c;
  for (std::size_t i = 0; i < points; ++i) {
    const double v = v0 + (v1 - v0) * static_cast<double>(i) / static_cast<double>(points - 1);
    c.velocity_m_s.push_back(v);
    c.steady_deviation_m.push_back(steady_deviation(p, DeviationMeasure::amplitude, A, two_pi * v / l));
  }
  c.transient = transient_maxima(p, A, l, c.velocity_m_s, periods, threads, progress);  // the costly part, threaded
  return c;
}

Figure transient_figure(const Probe& p, double A, double l, const std::vector<double>& shown, int periods,
                        const TransientCurve& c, double tol) {
  Figure f;
  f.title = fmt::format("Start-up oscillation from rest: {}, sine A = {}, l = {} mm, first {} periods", p.name,
                        um(A), l * to_mm, periods);
  Panel z;
  z.title = "deviation of the indicated height from rest (closed form)";
  z.x_label = "position x [mm]";
  z.y_label = "e = z_indicated - z_true [µm]";
  z.legend = "top right";
  const int per_period = 400;
  const std::size_t n = static_cast<std::size_t>(periods * per_period) + 1;
  for (double v : shown) {
    const double w = two_pi * v / l;
    std::vector<double> x(n), e(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = l * periods * static_cast<double>(i) / static_cast<double>(n - 1);
      const double t = xi / v;
      x[i] = xi * to_mm;
      e[i] = (sine_response_from_rest(p, A, w, t) - A * std::sin(w * t)) * to_um;
    }
    z.series.push_back(line("v = " + mm_s(v), x, e));
  }
  Panel m;
  m.title = "maximum amplitude deviation: with the transient and steady state";
  m.x_label = "scan velocity v [mm/s]";
  m.y_label = "max z_indicated - A [µm]";
  std::vector<double> v, tr, st;
  for (std::size_t i = 0; i < c.velocity_m_s.size(); ++i) {
    v.push_back(c.velocity_m_s[i] * to_mm);
    tr.push_back(c.transient[i].amplitude_deviation_m * to_um);
    st.push_back(c.steady_deviation_m[i] * to_um);
  }
  m.series.push_back(line(fmt::format("with the start-up transient (first {} periods)", periods), v, tr, "#ff7f0e", false, 2));
  m.series.push_back(line("steady state A(|H| - 1)", v, st, "#1f77b4", true, 2));
  if (tol > 0) m.hlines.push_back({tol * to_um, "tolerance " + um(tol)});
  f.panels = {z, m};
  return f;
}

Figure accel_figure(const Probe& p, const AccelInput& in, const std::vector<AccelPoint>& points) {
  Figure f;
  f.title = fmt::format("Accelerated scan from rest to {}: {}, sine A = {}, l = {} mm", mm_s(in.velocity_m_s), p.name,
                        um(in.amplitude_m), in.spacing_m * to_mm);
  Panel z, env, da;
  z.title = "indicated profile z_indicated";
  z.x_label = "position x [mm]";
  z.y_label = "z_indicated [µm]";
  z.legend = "bottom right";
  env.title = fmt::format("envelope: period peaks A_k - A, chosen peaks {} and {}", in.first_peak, in.last_peak);
  env.x_label = "position of the peak x_k [mm]";
  env.y_label = "A_k - A [µm]";
  da.title = fmt::format("ΔA = A_{} - A_{} against acceleration", in.last_peak, in.first_peak);
  da.x_label = "acceleration a [mm/s²]";
  da.y_label = "ΔA [µm]";
  const Surface surf = sine_surface(in.amplitude_m, in.spacing_m);
  const double length = in.length_m.value_or(in.last_peak * in.spacing_m);
  std::vector<double> ax, dy;
  std::vector<Series> chosen;
  int k = 0;
  static const char* const colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"};
  for (const auto& pt : points) {
    const std::string color = colors[k++ % 6];
    const std::string lab = fmt::format("a = {:.4g} mm/s², ΔA = {}", pt.acceleration_m_s2 * to_mm, um(pt.delta_amplitude_m));
    SimulationOptions opt;
    opt.length_m = length;
    opt.time_step_s = in.time_step_s;
    const SimulationResult r = simulate(p, surf, accel_motion(pt.acceleration_m_s2, in.velocity_m_s), opt);
    std::vector<double> xd, zd;
    decimate_minmax(r.series.x, r.series.z_m, 3000, xd, zd);
    z.series.push_back(line(lab, scaled(xd, to_mm), scaled(zd, to_um), color, false, 1.0));
    std::vector<double> px, py;
    for (const auto& pk : pt.all_peaks) {
      px.push_back(pk.position_m * to_mm);
      py.push_back((pk.indicated_height_m - in.amplitude_m) * to_um);
    }
    Series e = line(lab, px, py, color, true, 1.5);
    e.style = Style::linespoints;
    e.point_size = 0.5;
    env.series.push_back(e);
    std::vector<double> cx, cy;
    for (const auto& pk : pt.peaks) {
      cx.push_back(pk.position_m * to_mm);
      cy.push_back((pk.indicated_height_m - in.amplitude_m) * to_um);
    }
    Series c = line("", cx, cy, "#000000");
    c.style = Style::points;
    c.point_size = 1.3;
    chosen.push_back(c);
    ax.push_back(pt.acceleration_m_s2 * to_mm);
    dy.push_back(pt.delta_amplitude_m * to_um);
  }
  if (!chosen.empty()) chosen.front().label = fmt::format("chosen peaks {}, {}", in.first_peak, in.last_peak);
  env.series.insert(env.series.end(), chosen.begin(), chosen.end());
  Series s = line("ΔA (exact simulation)", ax, dy, "#d62728", false, 2);
  s.style = Style::linespoints;
  da.series.push_back(s);
  f.panels = {z, env, da};
  f.columns = 1;
  return f;
}

Figure accel_family_figure(const std::vector<std::vector<AccelPoint>>& points, const std::vector<std::string>& labels,
                           const std::string& title) {
  Figure f;
  f.title = title;
  Panel da;
  da.title = "peak deviation ΔA against acceleration";
  da.x_label = "acceleration a [mm/s²]";
  da.y_label = "ΔA [µm]";
  for (std::size_t k = 0; k < points.size(); ++k) {
    std::vector<double> ax, dy;
    for (const auto& pt : points[k]) {
      ax.push_back(pt.acceleration_m_s2 * to_mm);
      dy.push_back(pt.delta_amplitude_m * to_um);
    }
    Series s = line(k < labels.size() ? labels[k] : fmt::format("case {}", k + 1), ax, dy);
    s.style = Style::linespoints;
    da.series.push_back(s);
  }
  f.panels = {da};
  return f;
}

Figure simulation_figure(const SimulationResult& r, double tol, const std::string& title) {
  const auto& S = r.series;
  if (S.x.empty()) throw InputError("simulation", "no series", "must keep its series to be drawn");
  Figure f;
  f.title = title;
  Panel pr, dv;
  pr.title = "true and indicated profile";
  pr.x_label = "position x [mm]";
  pr.y_label = "height [µm]";
  pr.legend = "top right";
  std::vector<double> xd, yd;
  decimate_minmax(S.x, S.z, 4000, xd, yd);
  pr.series.push_back(line("true profile z_true", scaled(xd, to_mm), scaled(yd, to_um), "#555555", false, 2.5));
  decimate_minmax(S.x, S.z_m, 4000, xd, yd);
  pr.series.push_back(line("indicated z_indicated", scaled(xd, to_mm), scaled(yd, to_um), "#1f77b4", true, 1.5));
  dv.title = fmt::format("deviation e = z_indicated - z_true (max |e| = {} at x = {:.4g} mm)", um(r.max_abs_deviation_m),
                         r.max_abs_deviation_position_m * to_mm);
  dv.x_label = "position x [mm]";
  dv.y_label = "deviation e [µm]";
  dv.legend = "top right";
  decimate_minmax(S.x, S.e, 4000, xd, yd);
  dv.series.push_back(line("deviation e", scaled(xd, to_mm), scaled(yd, to_um), "#ff7f0e", false, 1.5));
  if (S.e_local.size() == S.x.size()) {
    decimate_minmax(S.x, S.e_local, 4000, xd, yd);
    dv.series.push_back(line("local quasi-static estimate e_local", scaled(xd, to_mm), scaled(yd, to_um), "#2ca02c", true, 1.2));
  }
  if (tol > 0 && std::isfinite(tol)) {
    dv.hlines.push_back({tol * to_um, "tolerance ±" + um(tol), "#d62728"});
    dv.hlines.push_back({-tol * to_um, "", "#d62728"});
  }
  f.panels = {pr, dv};
  return f;
}

Figure sweep_figure(const Probe& p, const SweepInput& in, const SweepResult& sw, const std::string& title) {
  Figure f;
  f.title = title;
  Panel c, d;
  c.title = "dominant frequency of z_indicated (FFT of simulated scans)";
  c.x_label = "scan velocity v [mm/s]";
  c.y_label = "dominant frequency [Hz]";
  d.title = "amplitude at the dominant frequency";
  d.x_label = "scan velocity v [mm/s]";
  d.y_label = "amplitude [µm]";
  d.legend = "top left";  // the resonance peak and its label are on the right
  Series fs, fl, as, ac;
  fs.label = "FFT of the simulated scan";
  fs.style = Style::points;
  fs.color = "#1f77b4";
  fl.label = "f = v/l";
  fl.dashed = true;
  fl.color = "#555555";
  as.label = "FFT of the simulated scan";
  as.style = Style::points;
  as.color = "#1f77b4";
  ac.label = "closed form A|H(j 2π v/l)|";
  ac.dashed = true;
  ac.color = "#555555";
  double vmin = INFINITY, vmax = 0;
  for (const auto& pt : sw.points) {
    fs.x.push_back(pt.velocity_m_s * to_mm);
    fs.y.push_back(pt.dominant_frequency_hz);
    fl.x.push_back(pt.velocity_m_s * to_mm);
    fl.y.push_back(pt.excitation_frequency_hz);
    as.x.push_back(pt.velocity_m_s * to_mm);
    as.y.push_back(pt.dominant_amplitude_m * to_um);
    vmin = std::min(vmin, pt.velocity_m_s);
    vmax = std::max(vmax, pt.velocity_m_s);
  }
  for (int i = 0; i <= 800 && vmax > vmin; ++i) {
    const double v = vmin + (vmax - vmin) * i / 800.0;
    ac.x.push_back(v * to_mm);
    ac.y.push_back(curve_point(p, in.amplitude_m, in.spacing_m, v).amplitude_m * to_um);
  }
  c.series = {fs, fl};
  d.series = {as, ac};
  if (std::isfinite(sw.resonance_velocity_m_s) && sw.resonance_velocity_m_s < vmax) {
    d.markers.push_back({sw.resonance_velocity_m_s * to_mm, "resonance " + mm_s(sw.resonance_velocity_m_s)});
  }
  f.panels = {c, d};
  return f;
}

Figure spectrum_figure(const AmplitudeSpectrum& s, const std::string& title, const std::string& signal_label) {
  Figure f;
  f.title = title;
  Panel pn;
  pn.title = fmt::format("amplitude spectrum ({} window, resolution {:.3g} Hz)", to_string(s.window), s.frequency_resolution_hz);
  pn.x_label = "frequency f [Hz]";
  pn.y_label = "amplitude [µm]";
  pn.legend = "top right";
  Series sr = line(signal_label, s.frequency_hz, scaled(s.amplitude, to_um), "#1f77b4", false, 1.2);
  pn.series.push_back(sr);
  if (std::isfinite(s.dominant.frequency_hz)) {
    pn.markers.push_back({s.dominant.frequency_hz,
                          fmt::format("dominant {:.5g} Hz, {}", s.dominant.frequency_hz, um(s.dominant.amplitude, 4))});
    // The other peaks as points; zoom to the part that holds them all.
    double highest = s.dominant.frequency_hz;
    Series others = line("", {}, {}, "#d62728");
    others.style = Style::points;
    others.point_size = 1.1;
    for (const auto& pk : spectral_peaks(s, 5, 1e-3)) {
      if (!std::isfinite(pk.frequency_hz) || std::fabs(pk.frequency_hz - s.dominant.frequency_hz) < 0.5 * s.bin_spacing_hz)
        continue;
      others.x.push_back(pk.frequency_hz);
      others.y.push_back(pk.amplitude * to_um);
      highest = std::max(highest, pk.frequency_hz);
    }
    if (!others.x.empty()) {
      others.label = others.x.size() == 1 ? fmt::format("peak {:.5g} Hz, {}", others.x[0], um(others.y[0] / to_um, 3))
                                          : fmt::format("{} other peaks", others.x.size());
      pn.series.push_back(others);
    }
    pn.x_max = std::min(s.frequency_hz.empty() ? 0.0 : s.frequency_hz.back(),
                        std::max({4 * s.dominant.frequency_hz, 1.5 * highest, 10 * s.bin_spacing_hz}));
    pn.x_min = 0;
  }
  f.panels = {pn};
  return f;
}

Figure psd_figure(const PowerSpectralDensity& s, const std::string& title, const std::string& signal_label) {
  Figure f;
  f.title = title;
  Panel pn;
  pn.title = fmt::format("Welch power spectral density ({} segments of {} samples, bin spacing {:.3g} Hz)", s.segments,
                         s.segment_length, s.bin_spacing_hz);
  pn.x_label = "frequency f [Hz]";
  pn.y_label = "PSD [µm²/Hz]";
  pn.log_y = true;  // zeros and negative values are left out (a log axis cannot show them)
  pn.legend = "top right";
  pn.series.push_back(line(signal_label, s.frequency_hz, scaled(s.psd, to_um * to_um), "#1f77b4", false, 1.2));
  f.panels = {pn};
  return f;
}

Figure spectrogram_figure(const Spectrogram& s, const std::string& title, double fmax) {
  if (s.frames < 2 || s.bins < 2)
    throw InputError("spectrogram", fmt::format("{} frame(s) of {} bins", s.frames, s.bins),
                     "needs at least 2 frames and 2 bins to be drawn as a heat map: use a shorter StftOptions.segment_length or a "
                     "larger StftOptions.overlap");
  Figure f;
  f.title = title;
  Panel pn;
  pn.title = fmt::format("spectrogram (frames {:.3g} s, hop {:.3g} s, resolution {:.3g} Hz)", s.segment_duration_s,
                         s.hop_s, s.frequency_resolution_hz);
  pn.x_label = "time t [s]";
  pn.y_label = "frequency f [Hz]";
  pn.legend = "off";
  std::size_t nb = s.bins;
  if (!(fmax > 0)) {
    // Automatic: up to 1.5x the highest frequency where some frame reaches 1 % of the largest amplitude.
    double peak = 0;
    for (double a : s.amplitude) peak = std::max(peak, a);
    std::size_t top = 1;
    for (std::size_t b = 1; b < s.bins; ++b)
      for (std::size_t t = 0; t < s.frames; ++t)
        if (s.at(t, b) >= 0.01 * peak) {
          top = b;
          break;
        }
    const double df = s.frequency_hz[1] - s.frequency_hz[0];
    fmax = std::max(1.5 * s.frequency_hz[top], 10 * df);
  }
  while (nb > 2 && s.frequency_hz[nb - 1] > fmax) --nb;
  HeatMap h;
  h.z_label = "amplitude [µm]";
  h.x = s.time_s;
  h.y.assign(s.frequency_hz.begin(), s.frequency_hz.begin() + static_cast<std::ptrdiff_t>(nb));
  h.z.resize(h.x.size() * nb);
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t t = 0; t < s.frames; ++t) h.z[b * s.frames + t] = s.at(t, b) * to_um;
  pn.heatmaps.push_back(h);
  f.panels = {pn};
  return f;
}

Figure identify_figure(const UniformSignal& s, const IdentifyResult& r, const std::string& title) {
  if (s.values.empty()) throw InputError("recording", "no samples", "must hold samples to be drawn");
  Figure f;
  f.title = title;
  const bool est = r.has_estimate();
  const auto& seg = r.segment;
  const std::size_t n = s.values.size();
  std::vector<double> t(n), zu(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = s.start_time_s + s.time_step_s * static_cast<double>(i);
    zu[i] = s.values[i] * to_um;
  }

  Panel d;
  d.title = est ? fmt::format("free decay: f_n = {:.6g} Hz ± {:.2g} Hz, ξ = {:.5g} ± {:.2g}", r.natural_frequency_hz,
                              r.natural_frequency_uncertainty_hz, r.damping_ratio, r.damping_ratio_uncertainty)
                : std::string("recording (no model identified)");
  d.x_label = "time t [s]";
  d.y_label = "z [µm]";
  d.legend = "top right";
  Series data = line("recording", {}, {}, "#888888", false, 1.0);
  decimate_minmax(t, zu, 4000, data.x, data.y);
  d.series.push_back(data);
  if (est) {
    Series model = line("fitted model", {}, {}, "#d62728", false, 1.2);
    Series up = line("envelope: offset + drift ± B exp(-ξ ω_n t)", {}, {}, "#1f77b4", true, 1.5);
    Series lo = line("", {}, {}, "#1f77b4", true, 1.5);
    const std::size_t stride = std::max<std::size_t>(1, (seg.end_index - seg.start_index) / 20000);
    for (std::size_t i = seg.start_index; i < seg.end_index && i < n; i += stride) {
      const double ti = t[i], tau = ti - r.start_time_s;
      model.x.push_back(ti);
      model.y.push_back(r.model(ti) * to_um);
      const double base = r.offset_m + r.drift_m_s * tau, env = r.amplitude_m * std::exp(-r.decay_rate_1_s * tau);
      up.x.push_back(ti);
      up.y.push_back((base + env) * to_um);
      lo.x.push_back(ti);
      lo.y.push_back((base - env) * to_um);
    }
    d.series.push_back(model);
    d.series.push_back(up);
    d.series.push_back(lo);
    if (std::isfinite(seg.release_time_s))
      d.markers.push_back({seg.release_time_s, fmt::format("release {:.4g} s", seg.release_time_s)});
  }

  // Spectrum of the fitted segment (the whole record without one), zero-padded 4x for a smooth curve.
  std::size_t i0 = 0, i1 = n;
  if (est && seg.end_index > seg.start_index + 8 && seg.end_index <= n) {
    i0 = seg.start_index;
    i1 = seg.end_index;
  }
  SpectrumOptions so;
  so.zero_padding = 4;
  const std::vector<double> part(s.values.begin() + static_cast<std::ptrdiff_t>(i0),
                                 s.values.begin() + static_cast<std::ptrdiff_t>(i1));
  const AmplitudeSpectrum sp = amplitude_spectrum(part, s.time_step_s, so);
  Panel fp;
  fp.title = fmt::format("amplitude spectrum of the {} ({} window, resolution {:.3g} Hz)",
                         est ? "fitted segment" : "recording", to_string(sp.window), sp.frequency_resolution_hz);
  fp.x_label = "frequency f [Hz]";
  fp.y_label = "amplitude [µm]";
  fp.legend = "top right";
  fp.series.push_back(line(est ? "recording, fitted segment" : "recording", sp.frequency_hz, scaled(sp.amplitude, to_um),
                           "#888888", false, 1.5));
  double f_mark = sp.dominant.frequency_hz;
  if (est) {
    std::vector<double> m(i1 - i0);
    for (std::size_t i = i0; i < i1; ++i) m[i - i0] = r.model(t[i]);
    const AmplitudeSpectrum ms = amplitude_spectrum(m, s.time_step_s, so);
    fp.series.push_back(line("fitted model", ms.frequency_hz, scaled(ms.amplitude, to_um), "#d62728", true, 1.5));
    f_mark = r.damped_frequency_hz;
    fp.markers.push_back({r.damped_frequency_hz, fmt::format("f_d = {:.6g} Hz (fit)", r.damped_frequency_hz)});
  } else if (std::isfinite(sp.dominant.frequency_hz)) {
    fp.markers.push_back({sp.dominant.frequency_hz, fmt::format("FFT peak {:.5g} Hz", sp.dominant.frequency_hz)});
  }
  if (std::isfinite(f_mark) && !sp.frequency_hz.empty()) {
    fp.x_min = 0;
    fp.x_max = std::min(sp.frequency_hz.back(), std::max(3 * f_mark, 10 * sp.frequency_resolution_hz));
  }
  f.panels = {d, fp};
  return f;
}

Figure plan_figure(const PlanResult& r, const std::string& title) {
  Figure f;
  f.title = title;
  Panel pr, vp, dv;
  // The profile drawn is the one the deviation is verified against (the samples, their tip envelope,
  // or the mean line when asked for); the title says which, and what the plan was made on.
  const bool smoothed = r.cutoff_m > 0;
  const std::string verified =
      r.verified_against == VerifyAgainst::mean_line
          ? fmt::format("the ISO 16610-21 mean line (cutoff {:.3g} mm), not the profile the probe meets", r.cutoff_m * to_mm)
      : r.verified_against == VerifyAgainst::tip_envelope
          ? fmt::format("the profile as a {:.3g} mm stylus tip meets it (ISO 16610-41 envelope)", r.tip_radius_m * to_mm)
          : std::string(smoothed ? "the samples as given" : "the surface");
  pr.title = "profile the plan is verified against: " + verified +
             (smoothed && r.verified_against != VerifyAgainst::mean_line
                  ? fmt::format("; planned on its ISO 16610-21 mean line (cutoff {:.3g} mm)", r.cutoff_m * to_mm)
                  : std::string());
  pr.x_label = "position x [mm]";
  pr.y_label = "height z [µm]";
  pr.legend = "top right";
  const double x0 = r.x_m.empty() ? 0 : r.x_m.front(), x1 = r.x_m.empty() ? 0 : r.x_m.back();
  {
    std::vector<double> x, z;
    for (int i = 0; i <= 2000; ++i) {
      const double xi = x0 + (x1 - x0) * i / 2000.0;
      x.push_back(xi * to_mm);
      z.push_back(r.verification_surface.height(xi) * to_um);
    }
    pr.series.push_back(line("surface z(x)", x, z, "#555555", false, 2));
  }
  vp.title = fmt::format("velocity along the scan: plan {:.4g} s", r.scan_time_s);
  vp.x_label = "position x [mm]";
  vp.y_label = "velocity v [mm/s]";
  vp.legend = "top right";
  vp.series.push_back(line(fmt::format("plan ({:.4g} s)", r.scan_time_s), scaled(r.x_m, to_mm), scaled(r.v_m_s, to_mm), "#1f77b4", false, 2.2));
  auto add_baseline = [&](const std::optional<Baseline>& b, const std::string& name, const std::string& color) {
    if (!b || b->x_m.size() < 2) return;
    vp.series.push_back(line(fmt::format("{} ({:.4g} s, max |e| {})", name, b->scan_time_s, um(b->max_deviation_m)),
                             scaled(b->x_m, to_mm), scaled(b->v_m_s, to_mm), color, true, 1.5));
  };
  add_baseline(r.constant_velocity, "constant velocity", "#ff7f0e");
  add_baseline(r.paper_strategy, "paper's strategy", "#2ca02c");
  add_baseline(r.paper_as_published, "paper as published", "#9467bd");
  for (const auto& sg : r.segments) {
    if (sg.binding != Binding::tolerance) continue;
    Band b;
    b.x_from = sg.from_m * to_mm;
    b.x_to = sg.to_m * to_mm;
    b.color = "#d62728";
    b.opacity = 0.10;
    vp.bands.push_back(b);
  }
  if (!vp.bands.empty()) vp.bands.front().label = "tolerance binding";
  dv.title = fmt::format("simulated deviation: max |e| = {} at x = {:.4g} mm", um(r.max_deviation_m), r.max_deviation_position_m * to_mm);
  dv.x_label = "position x [mm]";
  dv.y_label = "deviation e [µm]";
  dv.legend = "top right";
  dv.series.push_back(line("plan, exact simulation", scaled(r.x_m, to_mm), scaled(r.e_m, to_um), "#1f77b4", false, 1.2));
  dv.hlines.push_back({r.tolerance_m * to_um, "tolerance ±" + um(r.tolerance_m), "#d62728"});
  dv.hlines.push_back({-r.tolerance_m * to_um, "", "#d62728"});
  f.panels = {pr, vp, dv};
  return f;
}

Figure sphere_figure(const std::vector<SphereTestResult>& sweep, double mpe_m, const std::string& title) {
  Figure f;
  f.title = title;
  Panel t, e;
  t.title = "form range T about the least-squares centre";
  t.x_label = "scan velocity v [mm/s]";
  t.y_label = "T [µm]";
  e.title = "size error (fitted diameter - nominal)";
  e.x_label = "scan velocity v [mm/s]";
  e.y_label = "size error [µm]";
  Series ts, es, ec;
  ts.label = "simulated test";
  ts.style = Style::linespoints;
  ts.color = "#1f77b4";
  es = ts;
  ec.label = "closed form 2 a_n/w_n^2, a_n = v^2/R";
  ec.dashed = true;
  ec.color = "#555555";
  for (const auto& r : sweep) {
    ts.x.push_back(r.velocity_m_s * to_mm);
    ts.y.push_back(r.form_range_m * to_um);
    es.x.push_back(r.velocity_m_s * to_mm);
    es.y.push_back(r.size_error_m * to_um);
    ec.x.push_back(r.velocity_m_s * to_mm);
    ec.y.push_back(2 * r.inertial_offset_m * to_um);
  }
  t.series = {ts};
  if (mpe_m > 0) t.hlines.push_back({mpe_m * to_um, "MPE"});
  // T >= 0: the axis starts at 0. A sphere without form error has T at the rounding level (1e-12 um);
  // drawn on gnuplot's automatic range that noise would look like a result, so the axis then spans 1 um
  // (or the MPE line).
  t.y_min = 0;
  double t_max = 0;
  for (double v : ts.y) t_max = std::max(t_max, v);
  if (t_max < 1e-6) t.y_max = mpe_m > 0 ? 1.1 * mpe_m * to_um : 1.0;
  e.series = {es, ec};
  f.panels = {t, e};
  f.columns = 2;
  return f;
}

Figure compare_figure(const CompareResult& r, const std::string& title) {
  if (r.x_m.empty()) throw InputError("comparison", "no series", "must hold its difference to be drawn");
  const DifferenceStats& st = r.stats;
  Figure f;
  f.title = title;
  Panel dv, hist;
  dv.title = fmt::format("difference d = measured - reference (shift {:.4g} mm{})", r.shift_m * to_mm,
                         r.line_removed ? ", line removed" : "");
  dv.x_label = "position x [mm]";
  dv.y_label = "difference d [µm]";
  dv.legend = "top right";
  std::vector<double> xd, yd;
  decimate_minmax(r.x_m, r.difference_m, 4000, xd, yd);
  dv.series.push_back(line("difference d", scaled(xd, to_mm), scaled(yd, to_um), "#1f77b4", false, 1.2));
  dv.hlines.push_back({st.mean_m * to_um, "mean " + um(st.mean_m), "#d62728"});
  hist.title = fmt::format("histogram (bin {}): mean {}, median {}, mode {}", um(st.mode_bin_width_m), um(st.mean_m),
                           um(st.median_m), um(st.mode_m));
  hist.x_label = "difference d [µm]";
  hist.y_label = "samples";
  hist.legend = "off";
  // The bins of the mode (its width; Freedman-Diaconis bins come back to rounding).
  const Histogram h = difference_histogram(
      r.difference_m, st.mode_bin_width_m > 0 ? std::optional<double>{st.mode_bin_width_m} : std::nullopt);
  Series bars;
  bars.label = "";
  bars.style = Style::steps;
  bars.color = "#555555";
  for (std::size_t k = 0; k < h.counts.size(); ++k) {
    bars.x.push_back(h.edges_m[k] * to_um);
    bars.y.push_back(static_cast<double>(h.counts[k]));
  }
  bars.x.push_back(h.edges_m.back() * to_um);
  bars.y.push_back(h.counts.empty() ? 0.0 : static_cast<double>(h.counts.back()));
  hist.series.push_back(std::move(bars));
  hist.markers.push_back({st.mean_m * to_um, "mean", "#d62728"});
  hist.markers.push_back({st.median_m * to_um, "median", "#2ca02c"});
  hist.markers.push_back({st.mode_m * to_um, "mode", "#9467bd"});
  hist.y_min = 0;
  f.panels = {dv, hist};
  return f;
}

Figure relative_figure(const RelativeResult& r, const std::vector<std::string>& labels, const std::string& title) {
  static const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
  Figure f;
  f.title = title;
  Panel p;
  p.title = "relative deviation: each scan minus the slow scan, after alignment";
  p.x_label = "position x [mm]";
  p.y_label = "relative deviation [µm]";
  p.legend = "top right";
  std::vector<double> xd, yd;
  for (std::size_t i = 0; i < r.entries.size(); ++i) {
    const auto& e = r.entries[i];
    const std::string name = i < labels.size() ? labels[i] : fmt::format("scan {}", i + 1);
    const std::string color = colors[i % std::size(colors)];
    decimate_minmax(e.measured.x_m, e.measured.difference_m, 4000, xd, yd);
    p.series.push_back(line(fmt::format("{} (mean |d| {})", name, um(e.measured.stats.mean_abs_m)), scaled(xd, to_mm),
                            scaled(yd, to_um), color, false, 1.2));
    if (e.predicted) {
      decimate_minmax(e.predicted->x_m, e.predicted->difference_m, 4000, xd, yd);
      p.series.push_back(line(fmt::format("{} model (mean |d| {})", name, um(e.predicted->stats.mean_abs_m)),
                              scaled(xd, to_mm), scaled(yd, to_um), color, true, 1.5));
    }
  }
  f.panels = {p};
  return f;
}

}  // namespace scanbound::plot

// ---- Stylus lift-off and bounds under model uncertainty (issue 14) ----

namespace scanbound::plot {

namespace {
constexpr double to_mn = 1e3;  // N -> mN
std::string mn(double f, int sig = 4) { return fmt::format("{:.{}g} mN", f * to_mn, sig); }

// The flights as shaded bands (the first labelled), at most max_bands of them.
void add_flight_bands(Panel& pn, const std::vector<FlightInterval>& flights, std::size_t max_bands) {
  for (std::size_t i = 0; i < flights.size() && i < max_bands; ++i) {
    Band b;
    b.x_from = flights[i].start_position_m * to_mm;
    b.x_to = flights[i].end_position_m * to_mm;
    b.color = "#d62728";
    b.opacity = 0.22;
    b.label = i == 0 ? "free flight" : "";
    pn.bands.push_back(b);
  }
}
}  // namespace

Figure contact_figure(const ContactResult& r, const ContactModel& c, const std::string& title, double steady_min_force_n,
                      std::size_t max_bands) {
  const auto& S = r.series;
  if (S.x.empty()) throw InputError("contact", "no series", "must keep its series (ContactOptions.keep_series) to be drawn");
  Figure f;
  f.title = title;
  const bool lifted = !r.flights.empty();
  const double x_min = r.min_force_position_m * to_mm;
  Panel fp;
  fp.title = lifted ? fmt::format("contact force: lifted off, {} free flight(s){}", r.flights.size(),
                                  r.flights.size() > max_bands ? fmt::format(" (the first {} shaded)", max_bands) : std::string())
                    : std::string("contact force: the tip stays on the surface");
  fp.x_label = "position x [mm]";
  fp.y_label = "contact force F [mN]";
  fp.legend = "bottom right";
  std::vector<double> xd, yd;
  decimate_minmax(S.x, S.force, 4000, xd, yd);
  fp.series.push_back(line("contact force F", scaled(xd, to_mm), scaled(yd, to_mn), "#1f77b4", false, 1.5));
  Series at = line(lifted ? fmt::format("first lift-off at x = {:.5g} mm", x_min)
                          : fmt::format("min F = {} at x = {:.5g} mm", mn(r.min_contact_force_n), x_min),
                   {x_min}, {r.min_contact_force_n * to_mn}, "#000000");
  at.style = Style::points;
  at.point_size = 1.4;
  fp.series.push_back(at);
  fp.markers.push_back({x_min, "", "#000000"});
  fp.hlines.push_back({c.measuring_force_n * to_mn, "F0 = " + mn(c.measuring_force_n), "#555555"});
  fp.hlines.push_back({0, "F = 0: contact lost", "#d62728"});
  if (std::isfinite(steady_min_force_n))
    fp.hlines.push_back({steady_min_force_n * to_mn, "steady state F_min = " + mn(steady_min_force_n) + " (closed form)", "#2ca02c"});
  add_flight_bands(fp, r.flights, max_bands);

  Panel hp;
  hp.title = lifted ? "surface z_true and stylus height z_indicated (free flights shaded)"
                    : "surface z_true and stylus height z_indicated";
  hp.x_label = "position x [mm]";
  hp.y_label = "height [µm]";
  hp.legend = "top right";
  decimate_minmax(S.x, S.z, 4000, xd, yd);
  hp.series.push_back(line("surface z_true", scaled(xd, to_mm), scaled(yd, to_um), "#555555", false, 2.0));
  decimate_minmax(S.x, S.u, 4000, xd, yd);
  hp.series.push_back(line("stylus z_indicated", scaled(xd, to_mm), scaled(yd, to_um), "#1f77b4", true, 1.5));
  add_flight_bands(hp, r.flights, max_bands);
  f.panels = {fp, hp};
  return f;
}

Figure liftoff_sweep_figure(const Probe& p, const ContactModel& c, double spacing_m, const std::vector<LiftoffSweepPoint>& sweep,
                            const std::string& title) {
  if (sweep.empty()) throw InputError("sweep", "(empty)", "must hold at least one amplitude to be drawn");
  Figure f;
  f.title = title;
  Panel pn;
  double a_lo = INFINITY, a_hi = 0;
  for (const auto& pt : sweep) a_lo = std::min(a_lo, pt.amplitude_m), a_hi = std::max(a_hi, pt.amplitude_m);
  if (!(a_hi > a_lo)) a_lo /= 1.5, a_hi *= 1.5;
  // The closed form on a dense log grid (never: a gap in the line).
  Series cf = line("closed form: A |H(j 2π v/l) - 1| = δ0", {}, {}, "#1f77b4", false, 2);
  for (int i = 0; i <= 300; ++i) {
    const double A = a_lo * std::pow(a_hi / a_lo, i / 300.0);
    const LiftoffVelocity v = liftoff_velocity(p, c, A, spacing_m);
    cf.x.push_back(A * to_um);
    cf.y.push_back(v.status == LiftoffStatus::ok ? v.velocity_m_s * to_mm : NAN);
  }
  Series sim = line("", {}, {}, "#d62728");
  sim.style = Style::points;
  sim.point_size = 1.3;
  double worst = 0;
  for (const auto& pt : sweep) {
    if (pt.simulated.status != SimulatedLiftoffStatus::ok) continue;
    sim.x.push_back(pt.amplitude_m * to_um);
    sim.y.push_back(pt.simulated.velocity_m_s * to_mm);
    if (pt.closed_form.status == LiftoffStatus::ok)
      worst = std::max(worst, std::fabs(pt.simulated.velocity_m_s / pt.closed_form.velocity_m_s - 1));
  }
  sim.label = fmt::format("simulated steady state ({} points; largest difference {:.2g} %)", sim.x.size(), 100 * worst);
  pn.series = {cf, sim};
  const LiftoffSweepPoint& last = sweep.back();
  pn.title = last.closed_form.status == LiftoffStatus::ok && last.simulated.status == SimulatedLiftoffStatus::ok
                 ? fmt::format("at A = {}: v_lift = {} closed form, {} simulated", um(last.amplitude_m, 4),
                               mm_s(last.closed_form.velocity_m_s, 6), mm_s(last.simulated.velocity_m_s, 6))
                 : std::string("lift-off velocity of the steady state");
  pn.x_label = "sine amplitude A [µm]";
  pn.y_label = "lift-off velocity v_lift [mm/s]";
  pn.log_x = true;  // the velocity on a linear axis: a log one would show a single decade label
  pn.legend = "bottom left";
  // The velocity axis from 0 to 15 % above the highest value.
  double v_lo = INFINITY, v_hi = 0;
  for (const auto* sr : {&cf, &sim})
    for (double v : sr->y)
      if (std::isfinite(v) && v > 0) v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
  if (v_hi > 0) pn.y_min = 0, pn.y_max = v_hi * 1.15;
  const double d0 = c.preload_deflection_m;
  if (d0 >= a_lo && d0 <= a_hi) pn.markers.push_back({d0 * to_um, "A = δ0 = " + um(d0, 4), "#555555"});
  f.panels = {pn};
  return f;
}

Figure curve_bound_figure(const Probe& p, const CurveInput& in, const CurveResult& r, const ParameterBox& box,
                          const std::vector<DeviationBound>& bounds, const AllowableVelocity& allowable_bound) {
  Figure f = curve_figure(p, in, r);
  const std::string box_text = fmt::format("f_n in [{:.6g}, {:.6g}] Hz, ξ in [{:.5g}, {:.5g}] (coverage k = {:g})",
                                           box.natural_frequency_lo_hz, box.natural_frequency_hi_hz, box.damping_ratio_lo,
                                           box.damping_ratio_hi, box.coverage);
  f.title += "; under model uncertainty " + box_text;
  Panel& d = f.panels[1];
  d.title = fmt::format("{} deviation: nominal and the worst case over the box", to_string(in.measure));
  std::vector<double> v, b;
  for (std::size_t i = 0; i < r.points.size() && i < bounds.size(); ++i) {
    v.push_back(r.points[i].velocity_m_s * to_mm);
    b.push_back(bounds[i].deviation_m * to_um);
  }
  d.series.push_back(line(fmt::format("worst case over the box (k = {:g})", box.coverage), v, b, "#9467bd", true, 2));
  if (allowable_bound.status == AllowableStatus::ok && std::isfinite(allowable_bound.velocity_m_s))
    for (Panel& pn : f.panels)
      pn.markers.push_back({allowable_bound.velocity_m_s * to_mm, "allowable under the bound " + mm_s(allowable_bound.velocity_m_s),
                            "#9467bd"});
  return f;
}

Figure simulation_bound_figure(const SimulationResult& nominal, const SimulationResult& worst, const ParameterBox& box,
                               const SimulationBound& bound, double tolerance_m, const std::string& title) {
  Figure f = simulation_figure(nominal, tolerance_m, title);
  f.title += fmt::format("; under model uncertainty f_n in [{:.6g}, {:.6g}] Hz, ξ in [{:.5g}, {:.5g}] (coverage k = {:g})",
                         box.natural_frequency_lo_hz, box.natural_frequency_hi_hz, box.damping_ratio_lo, box.damping_ratio_hi,
                         box.coverage);
  Panel& dv = f.panels[1];
  dv.title = fmt::format("deviation e: nominal max |e| = {}, bound over the box max |e| ≤ {}", um(nominal.max_abs_deviation_m, 4),
                         um(bound.max_abs_deviation_m, 4));
  if (!worst.series.x.empty()) {
    std::vector<double> xd, yd;
    decimate_minmax(worst.series.x, worst.series.e, 4000, xd, yd);
    dv.series.push_back(line(fmt::format("worst model f_n = {:.6g} Hz, ξ = {:.5g}{}", bound.natural_frequency_hz,
                                         bound.damping_ratio, bound.at_corner ? " (a corner)" : ""),
                             scaled(xd, to_mm), scaled(yd, to_um), "#9467bd", true, 1.3));
  }
  dv.hlines.push_back({bound.max_abs_deviation_m * to_um, "bound ±" + um(bound.max_abs_deviation_m, 4), "#9467bd"});
  dv.hlines.push_back({-bound.max_abs_deviation_m * to_um, "", "#9467bd"});
  return f;
}

}  // namespace scanbound::plot

#include "scanbound/signal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/units.hpp"

namespace scanbound {


UniformSignal make_uniform_signal(const std::vector<double>& t, const std::vector<double>& v,
                                  const SignalOptions& opt, const std::string& origin) {
  if (t.size() != v.size())
    throw InputError(origin, fmt::format("{} times, {} values", t.size(), v.size()),
                     "must have as many time stamps as values");
  const std::size_t n = t.size();
  if (n < std::max<std::size_t>(opt.min_samples, 2))
    throw InputError(origin, fmt::format("{} samples", n),
                     fmt::format("is too short: at least {} samples are needed (record longer or sample faster)",
                                 std::max<std::size_t>(opt.min_samples, 2)));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(t[i]))
      throw InputError(origin, format_value(t[i]), fmt::format("time stamp at row {} is not finite", i + 1));
    if (!std::isfinite(v[i]))
      throw InputError(origin, format_value(v[i]), fmt::format("value at row {} is not finite (NaN or inf)", i + 1));
  }
  for (std::size_t i = 1; i < n; ++i) {
    if (t[i] == t[i - 1])
      throw InputError(origin, format_value(t[i]) + " s",
                       fmt::format("time stamp at row {} repeats row {}: times must increase strictly", i + 1, i));
    if (t[i] < t[i - 1])
      throw InputError(origin, format_value(t[i]) + " s",
                       fmt::format("time stamp at row {} is smaller than row {} ({} s): times must increase "
                                   "strictly (is the file sorted?)",
                                   i + 1, i, format_value(t[i - 1])));
  }
  // Nominal grid by least squares t_i ~ t_0 + i dt; the jitter is the largest deviation from it.
  const double nd = static_cast<double>(n);
  const double im = (nd - 1) / 2;
  double st = 0, sit = 0, sii = 0;
  for (std::size_t i = 0; i < n; ++i) st += t[i];
  const double tm = st / nd;
  for (std::size_t i = 0; i < n; ++i) {
    const double di = static_cast<double>(i) - im;
    sit += di * (t[i] - tm);
    sii += di * di;
  }
  const double dt = sit / sii;
  double t0 = tm - dt * im;
  // The fitted start differs from the first time stamp by rounding only (5.6e-17 s for a record
  // from t = 0): the time stamp, which is what the user wrote, is kept then.
  if (std::abs(t0 - t.front()) <= 1e-6 * dt) t0 = t.front();
  double jitter = 0;
  std::size_t worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::abs(t[i] - (t0 + dt * static_cast<double>(i))) / dt;
    if (d > jitter) { jitter = d; worst = i; }
  }
  UniformSignal s;
  s.origin = origin;
  s.jitter = jitter;
  if (jitter <= opt.max_jitter) {
    s.start_time_s = t0;
    s.time_step_s = dt;
    s.values = v;
  } else if (opt.resample) {
    // Linear interpolation onto t_0 + i dt', dt' = the median step (a low-pass of the data between
    // samples; say so when it matters).
    std::vector<double> steps(n - 1);
    for (std::size_t i = 1; i < n; ++i) steps[i - 1] = t[i] - t[i - 1];
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    const double h = steps[steps.size() / 2];
    const std::size_t m = static_cast<std::size_t>(std::floor((t.back() - t.front()) / h * (1 + 1e-12))) + 1;
    if (m < opt.min_samples)
      throw InputError(origin, fmt::format("{} samples after resampling", m),
                       fmt::format("is too short: at least {} are needed", opt.min_samples));
    s.values.resize(m);
    std::size_t j = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double ti = t.front() + h * static_cast<double>(i);
      while (j + 2 < n && t[j + 1] < ti) ++j;
      const double u = std::clamp((ti - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0);
      s.values[i] = v[j] + u * (v[j + 1] - v[j]);
    }
    s.start_time_s = t.front();
    s.time_step_s = h;
    s.resampled = true;
  } else {
    throw InputError(origin, fmt::format("jitter {:.3g} %", 100 * jitter),
                     fmt::format("is not uniformly sampled: the time stamp at row {} is {:.3g} % of a step "
                                 "off the uniform grid (limit {:.3g} %); give SignalOptions.resample to interpolate onto a "
                                 "uniform grid, or fix the recording",
                                 worst + 1, 100 * jitter, 100 * opt.max_jitter));
  }
  if (!opt.allow_flat) {
    const auto [lo, hi] = std::minmax_element(s.values.begin(), s.values.end());
    if (*hi - *lo <= 1e-12 * std::max(std::abs(*hi), std::abs(*lo)) || *hi == *lo)
      throw InputError(origin, format_value(*lo),
                       "is a flat signal (all samples equal): nothing to analyse; check the column and the "
                       "recording");
  }
  return s;
}

UniformSignal load_signal_csv(const std::string& path, const SignalOptions& opt, const std::string& column,
                              const std::string& time_column) {
  const CsvTable tab = read_csv(path);
  if (tab.columns.size() < 2)
    throw InputError(path, tab.columns.empty() ? std::string() : tab.columns.front().name,
                     "needs a time column and a signal column, e.g. t_s,z_um");
  const CsvColumn* tc = nullptr;
  if (!time_column.empty()) tc = &tab.column(time_column, path);
  else if (tab.has("t")) tc = &tab.column("t", path);
  else tc = &tab.columns.front();
  const CsvColumn* zc = nullptr;
  if (!column.empty()) zc = &tab.column(column, path);
  else if (tab.has("z")) zc = &tab.column("z", path);
  else if (tab.has("z_indicated")) zc = &tab.column("z_indicated", path);  // a series from `scanbound simulate -o`
  else
    for (const auto& c : tab.columns)
      if (&c != tc) { zc = &c; break; }
  if (zc == tc) throw InputError(path, zc->name, "is used as both time and signal column");
  auto t = to_si(*tc, Quantity::time, path);
  auto z = to_si(*zc, Quantity::length, path);
  return make_uniform_signal(t, z, opt, path);
}

namespace {

bool channel_unit_is_length(const ChannelCalibration& cal) {
  return is_known_unit(cal.unit) && [&] {
    try {
      (void)unit_factor(cal.unit, Quantity::length, "unit");
      return true;
    } catch (const InputError&) {
      return false;
    }
  }();
}

const CsvColumn* find_channel(const CsvTable& table, const std::string& name) {
  for (const auto& c : table.columns)
    if (c.name == name) return &c;
  return nullptr;
}

}  // namespace

bool has_channels(const CsvTable& table, const ChannelCalibration& cal) {
  if (cal.names.empty()) return false;
  for (const auto& n : cal.names)
    if (!find_channel(table, n)) return false;
  return true;
}

std::vector<double> combine_channels(const CsvTable& table, const ChannelCalibration& cal, const std::string& origin) {
  if (cal.names.empty() || cal.names.size() != cal.coefficients.size())
    throw InputError("ChannelCalibration.coefficients", fmt::format("{} coefficients", cal.coefficients.size()),
                     fmt::format("must hold one coefficient per channel ({} names)", cal.names.size()));
  const bool length = channel_unit_is_length(cal);
  std::vector<double> d(table.rows(), cal.offset_m);
  for (std::size_t i = 0; i < cal.names.size(); ++i) {
    const CsvColumn* c = find_channel(table, cal.names[i]);
    if (!c) {
      std::string cols;
      for (const auto& col : table.columns) cols += (cols.empty() ? "" : ", ") + col.header;
      throw InputError(origin, cal.names[i],
                       fmt::format("is a channel of the probe's [channels] but no column of the file (columns: {})", cols));
    }
    if (!length && c->unit != cal.unit && c->unit != header_unit_to_unit(cal.unit))
      throw InputError(origin, c->header,
                       fmt::format("has unit '{}', the probe's [channels] unit is '{}': record the channels in it, or "
                                   "change the calibration", c->unit, cal.unit));
    const std::vector<double> v = length ? to_si(*c, Quantity::length, origin) : c->values;
    // d_row = sum_i c_i s_i(row) + offset
    for (std::size_t r = 0; r < v.size(); ++r) d[r] += cal.coefficients[i] * v[r];
  }
  return d;
}

UniformSignal load_channel_signal_csv(const std::string& path, const ChannelCalibration& cal, const SignalOptions& opt,
                                      const std::string& time_column) {
  const CsvTable tab = read_csv(path);
  const CsvColumn* tc = nullptr;
  if (!time_column.empty()) tc = &tab.column(time_column, path);
  else if (tab.has("t")) tc = &tab.column("t", path);
  else tc = &tab.columns.front();
  for (const auto& n : cal.names)
    if (tc->name == n) throw InputError(path, tc->header, "is used as both time and channel column");
  return make_uniform_signal(to_si(*tc, Quantity::time, path), combine_channels(tab, cal, path), opt, path);
}

UniformSignal load_signal_x3p(const std::string& path, const SignalOptions& opt, const X3PReadOptions& x3p) {
  X3PLoadedProfile p = load_x3p_profile(path, x3p);
  return make_uniform_signal(p.x, p.z, opt, p.description);
}

}  // namespace scanbound

#pragma once
// Recordings: uniformly sampled signals (time stamps checked, jitter measured, optionally resampled)
// and their CSV loading. Used by the spectra (spectrum.hpp) and by identification (identify.hpp).
#include <cstddef>
#include <string>
#include <vector>

#include "scanbound/io.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/x3p.hpp"

namespace scanbound {

/// A uniformly sampled signal.
struct UniformSignal {
  double start_time_s = 0;      ///< t_0 [s]
  double time_step_s = 0;       ///< dt [s]
  std::vector<double> values;   ///< samples, SI units of the quantity (m for heights)
  bool resampled = false;       ///< true if interpolated onto a uniform grid
  double jitter = 0;            ///< max |t_i - (t_0 + i dt)| / dt of the original time stamps [1]
  std::string origin;           ///< file name or "signal", for messages
  double sample_rate_hz() const { return 1.0 / time_step_s; }
};

struct SignalOptions {
  bool resample = false;          ///< interpolate linearly onto a uniform grid if the jitter is too large
  double max_jitter = 0.01;       ///< allowed max |t_i - (t_0 + i dt)| / dt [1]
  std::size_t min_samples = 64;   ///< fewer samples is an error
  bool allow_flat = false;        ///< a constant signal is an error unless allowed
};

/// Checks time stamps t [s] and values (same size): strictly increasing times (a repeated or
/// decreasing stamp is an error naming the row), finite values, at least min_samples, jitter within
/// max_jitter (else an error unless resample), and a signal that is not flat. InputError otherwise.
[[nodiscard]] UniformSignal make_uniform_signal(const std::vector<double>& t_s, const std::vector<double>& values,
                                  const SignalOptions& opt = {}, const std::string& origin = "signal");
/// Reads a CSV with a time column (named `time_column`, else "t", else the first) and a length column
/// (named `column`, else "z", else the first other column), units in the header (e.g. t_s,z_um).
[[nodiscard]] UniformSignal load_signal_csv(const std::string& path, const SignalOptions& opt = {},
                              const std::string& column = "", const std::string& time_column = "");

/// Multi-channel recordings (docs/compare.md): true if the table has a column for every channel of
/// the calibration (by name, with the calibration's unit).
[[nodiscard]] bool has_channels(const CsvTable& table, const ChannelCalibration& cal);
/// The deflection along the surface normal of each row [m]: d = sum_i c_i s_i + offset, s_i the
/// channel columns, in SI (m) when the calibration's unit is a length, else as written. InputError
/// naming `origin` for a missing channel column or a column whose unit is not the calibration's.
[[nodiscard]] std::vector<double> combine_channels(const CsvTable& table, const ChannelCalibration& cal,
                                                   const std::string& origin);
/// load_signal_csv for a multi-channel recording: the time column (named `time_column`, else "t",
/// else the first) and the channels combined by combine_channels.
[[nodiscard]] UniformSignal load_channel_signal_csv(const std::string& path, const ChannelCalibration& cal,
                                                    const SignalOptions& opt = {}, const std::string& time_column = "");
/// A recording stored as an X3P profile (a PRF, or a row or column of a SUR; x3p.hpp load_x3p_profile):
/// the profile's axis is read as the time axis, its positions as times [s] (X3P has no unit field; its
/// axes are lengths, so a recording written as X3P stores t [s] where a profile stores x [m]), and
/// the heights [m] as the signal. Missing points at the ends are trimmed; interior ones are refused or
/// bridged (opt.gaps). The signal's origin is the profile's description, with the gap summary.
[[nodiscard]] UniformSignal load_signal_x3p(const std::string& path, const SignalOptions& opt = {},
                                            const X3PReadOptions& x3p = {});

}  // namespace scanbound


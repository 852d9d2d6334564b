#pragma once
// Spectra of uniformly sampled signals (FFTW3 inside; FFTW stays out of this header):
//   - one-sided amplitude spectrum in the signal's units, corrected for the window's coherent gain
//     (a sine of amplitude A reads A at its frequency whatever the window), with zero-padding;
//   - the dominant peak with sub-bin interpolation (exact for one tone: the window's kernel is fitted);
//   - Welch power spectral density; short-time Fourier transform (spectrogram).
// The spectrum against velocity (simulated scans) is in analysis.hpp, above the simulation.
// Frequencies in Hz (names say _hz), times in s, amplitudes in the signal's unit (SI: m for heights).
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scanbound/finite.hpp"
#include "scanbound/signal.hpp"  // the recordings analysed here (UniformSignal)

namespace scanbound {

/// Cosine-sum windows in their periodic (DFT-even) form, w_j = sum_m (-1)^m a_m cos(2 pi m j / n):
///   rectangular a = {1}; Hann a = {0.5, 0.5};
///   flat-top a = {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368} (SciPy/MATLAB
///   "flattop": scalloping loss < 0.01 dB, so an off-bin sine still reads within 0.1 % of its amplitude).
enum class Window { rectangular, hann, flat_top };
/// "rectangular" (or "rect", "boxcar", "none"), "hann" (or "hanning"), "flat-top" (or "flattop").
[[nodiscard]] Window parse_window(const std::string& name);
[[nodiscard]] const char* to_string(Window w);
[[nodiscard]] std::vector<double> window_samples(Window w, std::size_t n);
[[nodiscard]] double coherent_gain(Window w);                  // mean of the window, a_0 [1]
[[nodiscard]] double equivalent_noise_bandwidth_bins(Window w);  // ENBW = n sum w^2 / (sum w)^2 [bins]

struct SpectrumOptions {
  Window window = Window::hann;
  double zero_padding = 1;       ///< FFT length N = ceil(zero_padding * n) [1], >= 1
  bool remove_mean = true;       ///< subtract the mean before windowing
  double min_frequency_hz = 0;   ///< the dominant-peak search starts here [Hz] (bin 0 is never dominant)
  double max_frequency_hz = std::numeric_limits<double>::infinity();  ///< and ends here [Hz]
};

struct SpectralPeak {
  double frequency_hz = std::numeric_limits<double>::quiet_NaN();  ///< interpolated frequency [Hz]
  double amplitude = std::numeric_limits<double>::quiet_NaN();     ///< interpolated amplitude [signal unit]
  std::size_t bin = 0;          ///< FFT bin of the local maximum
  double bin_offset = 0;        ///< interpolated offset from that bin, in bins of the unpadded length [1]
};

struct AmplitudeSpectrum {
  std::vector<double> frequency_hz;  ///< f_k = k / (N dt), k = 0..N/2 [Hz]
  std::vector<double> amplitude;     ///< one-sided amplitude |X_k| c_k / sum(w), c_k = 2 (1 at DC, Nyquist) [signal unit]
  double bin_spacing_hz = 0;         ///< 1 / (N dt) [Hz]
  double frequency_resolution_hz = 0;  ///< 1 / (n dt), the resolution without padding [Hz]
  double sample_rate_hz = 0;         ///< 1 / dt [Hz]
  std::size_t samples = 0;           ///< n
  std::size_t fft_length = 0;        ///< N
  Window window = Window::hann;
  SpectralPeak dominant;             ///< the largest peak in [min_frequency_hz, max_frequency_hz]
};

/// The rates, every amplitude finite, and the dominant peak's frequency and amplitude when one was found
/// (dominant.bin > 0; none in the band: NaN by design, null in JSON). NonFiniteResult otherwise
/// (finite.hpp); amplitude_spectrum checks its result with it (a signal of 1e160 m overflows |X_k|^2).
void require_finite(const FiniteCheck& check, const AmplitudeSpectrum& s);
/// Amplitude spectrum of x sampled at time_step_s [s]. InputError if x has < 2 samples, non-finite
/// values, dt <= 0 or zero_padding < 1.
[[nodiscard]] AmplitudeSpectrum amplitude_spectrum(std::span<const double> x, double time_step_s,
                                     const SpectrumOptions& opt = {});

/// Sub-bin interpolation of the local maximum at `bin`: the window's exact finite-length kernel K
/// (Dirichlet sums) is fitted to the bins within one unpadded bin of it, A_{k+j} = c |K(j h - delta)|
/// (h = n/N, the padded bin in unpadded bins), by least squares in (c, delta); the amplitude is
/// A_k / |K(-delta)|. Exact for one tone (up to its negative-frequency image and the leakage of
/// other tones).
[[nodiscard]] SpectralPeak interpolate_peak(const AmplitudeSpectrum& s, std::size_t bin);
/// Up to max_count local maxima above threshold * (largest), largest first, each interpolated; peaks
/// closer than `min_separation_bins` (unpadded bins) to a larger one are dropped.
[[nodiscard]] std::vector<SpectralPeak> spectral_peaks(const AmplitudeSpectrum& s, std::size_t max_count,
                                         double threshold = 1e-3, double min_separation_bins = 3);

struct WelchOptions {
  Window window = Window::hann;
  std::optional<std::size_t> segment_length;  ///< L samples; none = min(n, 256)
  double overlap = 0.5;            ///< fraction of L shared by neighbouring segments, in [0, 1)
  bool remove_mean = true;         ///< subtract each segment's mean
};
struct PowerSpectralDensity {
  std::vector<double> frequency_hz;  ///< [Hz]
  std::vector<double> psd;           ///< one-sided density [signal unit^2 / Hz]
  double bin_spacing_hz = 0;         ///< [Hz]
  std::size_t segments = 0;
  std::size_t segment_length = 0;
};
/// bin_spacing_hz, every density value finite, and their sum sum_k P_k df (the total power JSON reports).
void require_finite(const FiniteCheck& check, const PowerSpectralDensity& s);
/// Welch: P_k = mean over segments of c_k |X_k|^2 / (f_s sum w^2), c_k = 2 (1 at DC, Nyquist), so
/// sum_k P_k df = mean of sum (w x)^2 / sum w^2 (Parseval; the mean square for the rectangular window).
[[nodiscard]] PowerSpectralDensity welch_psd(std::span<const double> x, double time_step_s, const WelchOptions& opt = {});

struct StftOptions {
  Window window = Window::hann;
  std::size_t segment_length = 256;  ///< L samples per frame
  double overlap = 0.5;              ///< fraction of L shared by neighbouring frames, in [0, 1)
  double zero_padding = 1;           ///< FFT length per frame = ceil(zero_padding * L)
  bool remove_mean = true;           ///< subtract each frame's mean
};
struct Spectrogram {
  std::vector<double> time_s;        ///< centre of each frame [s]
  std::vector<double> frequency_hz;  ///< [Hz]
  std::vector<double> amplitude;     ///< frames x bins, row-major; amplitude as in amplitude_spectrum [signal unit]
  std::size_t frames = 0, bins = 0;
  double segment_duration_s = 0;     ///< L dt [s]
  double hop_s = 0;                  ///< time between frames [s]
  double frequency_resolution_hz = 0;  ///< 1 / (L dt) [Hz]
  double at(std::size_t frame, std::size_t bin) const { return amplitude[frame * bins + bin]; }
};
/// segment_duration_s, hop_s, frequency_resolution_hz and every amplitude finite.
void require_finite(const FiniteCheck& check, const Spectrogram& s);
/// Each function checks its result with require_finite before it returns it.
[[nodiscard]] Spectrogram spectrogram(std::span<const double> x, double time_step_s, double start_time_s = 0,
                        const StftOptions& opt = {});

}  // namespace scanbound

#pragma once
// Spectra of uniformly sampled signals (FFTW3 inside; FFTW stays out of this header):
//   - one-sided amplitude spectrum in the signal's units, corrected for the window's coherent gain
//     (a sine of amplitude A reads A at its frequency whatever the window), with zero-padding;
//   - the dominant peak with sub-bin interpolation (exact for one tone: the window's kernel is fitted);
//   - Welch power spectral density; short-time Fourier transform (spectrogram);
//   - spectrum against velocity: dominant frequency and amplitude of simulated sine scans
//     (paper Fig. 4c-d, 13, 15: f = v/l, and the amplitude peak at resonance).
// Frequencies in Hz (names say _hz), times in s, amplitudes in the signal's unit (SI: m for heights).
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "scanbound/probe.hpp"

namespace scanbound {

// Cosine-sum windows in their periodic (DFT-even) form, w_j = sum_m (-1)^m a_m cos(2 pi m j / n):
//   rectangular a = {1}; Hann a = {0.5, 0.5};
//   flat-top a = {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368} (SciPy/MATLAB
//   "flattop": scalloping loss < 0.01 dB, so an off-bin sine still reads within 0.1 % of its amplitude).
enum class Window { rectangular, hann, flat_top };
// "rectangular" (or "rect", "boxcar", "none"), "hann" (or "hanning"), "flat-top" (or "flattop").
Window parse_window(const std::string& name);
const char* to_string(Window w);
std::vector<double> window_samples(Window w, std::size_t n);
double coherent_gain(Window w);                  // mean of the window, a_0 [1]
double equivalent_noise_bandwidth_bins(Window w);  // ENBW = n sum w^2 / (sum w)^2 [bins]

// A uniformly sampled signal.
struct UniformSignal {
  double start_time_s = 0;      // t_0 [s]
  double time_step_s = 0;       // dt [s]
  std::vector<double> values;   // samples, SI units of the quantity (m for heights)
  bool resampled = false;       // true if interpolated onto a uniform grid
  double jitter = 0;            // max |t_i - (t_0 + i dt)| / dt of the original time stamps [1]
  std::string origin;           // file name or "signal", for messages
  double sample_rate_hz() const { return 1.0 / time_step_s; }
};

struct SignalOptions {
  bool resample = false;          // interpolate linearly onto a uniform grid if the jitter is too large
  double max_jitter = 0.01;       // allowed max |t_i - (t_0 + i dt)| / dt [1]
  std::size_t min_samples = 64;   // fewer samples is an error
  bool allow_flat = false;        // a constant signal is an error unless allowed
};

// Checks time stamps t [s] and values (same size): strictly increasing times (a repeated or
// decreasing stamp is an error naming the row), finite values, at least min_samples, jitter within
// max_jitter (else an error unless resample), and a signal that is not flat. InputError otherwise.
UniformSignal make_uniform_signal(const std::vector<double>& t_s, const std::vector<double>& values,
                                  const SignalOptions& opt = {}, const std::string& origin = "signal");
// Reads a CSV with a time column (named `time_column`, else "t", else the first) and a length column
// (named `column`, else "z", else the first other column), units in the header (e.g. t_s,z_um).
UniformSignal load_signal_csv(const std::string& path, const SignalOptions& opt = {},
                              const std::string& column = "", const std::string& time_column = "");

struct SpectrumOptions {
  Window window = Window::hann;
  double zero_padding = 1;       // FFT length N = ceil(zero_padding * n) [1], >= 1
  bool remove_mean = true;       // subtract the mean before windowing
  double min_frequency_hz = 0;   // the dominant-peak search starts here [Hz] (bin 0 is never dominant)
  double max_frequency_hz = std::numeric_limits<double>::infinity();  // and ends here [Hz]
};

struct SpectralPeak {
  double frequency_hz = std::numeric_limits<double>::quiet_NaN();  // interpolated frequency [Hz]
  double amplitude = std::numeric_limits<double>::quiet_NaN();     // interpolated amplitude [signal unit]
  std::size_t bin = 0;          // FFT bin of the local maximum
  double bin_offset = 0;        // interpolated offset from that bin, in bins of the unpadded length [1]
};

struct AmplitudeSpectrum {
  std::vector<double> frequency_hz;  // f_k = k / (N dt), k = 0..N/2 [Hz]
  std::vector<double> amplitude;     // one-sided amplitude |X_k| c_k / sum(w), c_k = 2 (1 at DC, Nyquist) [signal unit]
  double bin_spacing_hz = 0;         // 1 / (N dt) [Hz]
  double frequency_resolution_hz = 0;  // 1 / (n dt), the resolution without padding [Hz]
  double sample_rate_hz = 0;         // 1 / dt [Hz]
  std::size_t samples = 0;           // n
  std::size_t fft_length = 0;        // N
  Window window = Window::hann;
  SpectralPeak dominant;             // the largest peak in [min_frequency_hz, max_frequency_hz]
};

// Amplitude spectrum of x sampled at time_step_s [s]. InputError if x has < 2 samples, non-finite
// values, dt <= 0 or zero_padding < 1.
AmplitudeSpectrum amplitude_spectrum(std::span<const double> x, double time_step_s,
                                     const SpectrumOptions& opt = {});

// Sub-bin interpolation of the local maximum at `bin`: the window's exact finite-length kernel K
// (Dirichlet sums) is fitted to the bins within one unpadded bin of it, A_{k+j} = c |K(j h - delta)|
// (h = n/N, the padded bin in unpadded bins), by least squares in (c, delta); the amplitude is
// A_k / |K(-delta)|. Exact for one tone (up to its negative-frequency image and the leakage of
// other tones).
SpectralPeak interpolate_peak(const AmplitudeSpectrum& s, std::size_t bin);
// Up to max_count local maxima above threshold * (largest), largest first, each interpolated; peaks
// closer than `min_separation_bins` (unpadded bins) to a larger one are dropped.
std::vector<SpectralPeak> spectral_peaks(const AmplitudeSpectrum& s, std::size_t max_count,
                                         double threshold = 1e-3, double min_separation_bins = 3);

struct WelchOptions {
  Window window = Window::hann;
  std::size_t segment_length = 0;  // L samples; 0 = min(n, 256)
  double overlap = 0.5;            // fraction of L shared by neighbouring segments, in [0, 1)
  bool remove_mean = true;         // subtract each segment's mean
};
struct PowerSpectralDensity {
  std::vector<double> frequency_hz;  // [Hz]
  std::vector<double> psd;           // one-sided density [signal unit^2 / Hz]
  double bin_spacing_hz = 0;         // [Hz]
  std::size_t segments = 0;
  std::size_t segment_length = 0;
};
// Welch: P_k = mean over segments of c_k |X_k|^2 / (f_s sum w^2), c_k = 2 (1 at DC, Nyquist), so
// sum_k P_k df = mean of sum (w x)^2 / sum w^2 (Parseval; the mean square for the rectangular window).
PowerSpectralDensity welch_psd(std::span<const double> x, double time_step_s, const WelchOptions& opt = {});

struct StftOptions {
  Window window = Window::hann;
  std::size_t segment_length = 256;  // L samples per frame
  double overlap = 0.5;              // fraction of L shared by neighbouring frames, in [0, 1)
  double zero_padding = 1;           // FFT length per frame = ceil(zero_padding * L)
  bool remove_mean = true;           // subtract each frame's mean
};
struct Spectrogram {
  std::vector<double> time_s;        // centre of each frame [s]
  std::vector<double> frequency_hz;  // [Hz]
  std::vector<double> amplitude;     // frames x bins, row-major; amplitude as in amplitude_spectrum [signal unit]
  std::size_t frames = 0, bins = 0;
  double segment_duration_s = 0;     // L dt [s]
  double hop_s = 0;                  // time between frames [s]
  double frequency_resolution_hz = 0;  // 1 / (L dt) [Hz]
  double at(std::size_t frame, std::size_t bin) const { return amplitude[frame * bins + bin]; }
};
Spectrogram spectrogram(std::span<const double> x, double time_step_s, double start_time_s = 0,
                        const StftOptions& opt = {});

// Spectrum against velocity for z = A sin(2 pi x / l) scanned at uniform velocities v.
struct SweepInput {
  double amplitude_m = 40e-6;          // A, semi-amplitude [m]
  double spacing_m = 2e-3;             // l [m]
  std::vector<double> velocities_m_s;  // [m/s], each > 0
  int periods = 32;                    // surface periods analysed per velocity
  bool skip_transient = true;          // analyse only after the start transient decayed (7/(xi w_n))
  Window window = Window::hann;
  int samples_per_period = 200;        // least simulation steps N per excitation period (and per T_n if the transient
                                       // is kept). The piecewise-linear input loses (pi/N)^2/3 of the amplitude
                                       // (8e-5 at 200); where that would exceed 1e-3 of the deviation A|H - 1|
                                       // (low speeds), N is raised to pi / sqrt(3e-3 |H - 1|/|H|)
};
struct SweepPoint {
  double velocity_m_s = 0;                   // v [m/s]
  double excitation_frequency_hz = 0;        // v / l [Hz]
  double dominant_frequency_hz = 0;          // of the indicated height z_m [Hz]
  double dominant_amplitude_m = 0;           // [m]
  double steady_amplitude_m = 0;             // closed form A |H(j 2 pi v/l)| [m], for comparison
  double deviation_dominant_frequency_hz = 0;  // of e = z_m - z [Hz]
  double deviation_dominant_amplitude_m = 0;   // [m]
  double analysed_duration_s = 0;            // [s]
  std::size_t samples = 0;                   // samples analysed
  std::size_t steps_per_period = 0;          // simulation steps per excitation period [1]
  double time_step_s = 0;                    // simulation time step [s]
};
struct SweepResult {
  std::vector<SweepPoint> points;
  double resonance_velocity_m_s = std::numeric_limits<double>::quiet_NaN();  // f_peak l [m/s]; NaN if none
};
// Simulates each scan exactly (simulate()) and takes the dominant peak of z_m and of e.
SweepResult spectrum_sweep(const Probe& p, const SweepInput& in);

}  // namespace scanbound

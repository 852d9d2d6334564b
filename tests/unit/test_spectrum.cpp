// Spectra against closed forms: known tones, Parseval, the frequency response of the probe.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "scanbound/deviation.hpp"
#include "scanbound/analysis.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/spectrum.hpp"
#include "support.hpp"

using namespace scanbound;
constexpr double kPi = std::numbers::pi;

namespace {

struct Tone {
  double frequency_hz, amplitude, phase;
};

std::vector<double> tones(const std::vector<Tone>& ts, std::size_t n, double fs, double dc = 0) {
  std::vector<double> x(n, dc);
  for (std::size_t i = 0; i < n; ++i)
    for (const auto& t : ts) x[i] += t.amplitude * std::cos(2 * kPi * t.frequency_hz * static_cast<double>(i) / fs + t.phase);
  return x;
}

const SpectralPeak* nearest(const std::vector<SpectralPeak>& ps, double f) {
  const SpectralPeak* best = nullptr;
  for (const auto& p : ps)
    if (!best || std::abs(p.frequency_hz - f) < std::abs(best->frequency_hz - f)) best = &p;
  return best;
}

}  // namespace

TEST(Spectrum, WindowsAreTheClosedForms) {
  const std::size_t n = 3000;
  const auto h = window_samples(Window::hann, n);
  const auto f = window_samples(Window::flat_top, n);
  const double a[] = {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368};
  for (std::size_t j = 0; j < n; ++j) {
    const double t = 2 * kPi * static_cast<double>(j) / static_cast<double>(n);
    EXPECT_NEAR(h[j], 0.5 - 0.5 * std::cos(t), 1e-12);
    const double ft = a[0] - a[1] * std::cos(t) + a[2] * std::cos(2 * t) - a[3] * std::cos(3 * t) + a[4] * std::cos(4 * t);
    EXPECT_NEAR(f[j], ft, 1e-12);
  }
  EXPECT_DOUBLE_EQ(equivalent_noise_bandwidth_bins(Window::rectangular), 1.0);
  EXPECT_NEAR(equivalent_noise_bandwidth_bins(Window::hann), 1.5, 1e-12);
  EXPECT_NEAR(equivalent_noise_bandwidth_bins(Window::flat_top), 3.77, 0.01);  // SciPy flattop: 3.77 bins
}

// Coherent-gain correction: an on-bin sine of amplitude A reads A whatever the window.
TEST(Spectrum, OnBinSineReadsItsAmplitude) {
  const double fs = 1000;
  const std::size_t n = 1000;
  const auto x = tones({{125, 2.5e-6, 0.3}}, n, fs, 7e-6);
  for (Window w : {Window::rectangular, Window::hann, Window::flat_top}) {
    SpectrumOptions o;
    o.window = w;
    const auto s = amplitude_spectrum(x, 1 / fs, o);
    EXPECT_NEAR(s.amplitude[125], 2.5e-6, 2.5e-6 * 1e-12) << to_string(w);
    EXPECT_NEAR(s.dominant.frequency_hz, 125, 1e-6) << to_string(w);
    EXPECT_NEAR(s.dominant.amplitude, 2.5e-6, 2.5e-6 * 1e-9) << to_string(w);
    EXPECT_DOUBLE_EQ(s.frequency_resolution_hz, 1.0);
  }
  // With the mean kept, DC reads the mean (not doubled).
  SpectrumOptions o;
  o.remove_mean = false;
  o.window = Window::rectangular;
  EXPECT_NEAR(amplitude_spectrum(x, 1 / fs, o).amplitude[0], 7e-6, 1e-18);
}

// Multi-tone, off-bin: frequencies to < 1e-3 bin with interpolation; amplitudes to < 0.1 % with
// the flat-top window (even the raw bin: its scalloping is < 0.1 %) and < 2 % with Hann.
TEST(Spectrum, MultiToneRecovery) {
  const double fs = 2000;
  const std::size_t n = 4096;
  const double bin = fs / static_cast<double>(n);
  const std::vector<Tone> ts = {{100.37 * bin, 1.0, 0.1}, {251.5 * bin, 0.3, 1.3}, {613.81 * bin, 0.05, -2.0},
                                {1400.02 * bin, 0.01, 0.7}};
  const auto x = tones(ts, n, fs, 0.2);
  for (double pad : {1.0, 4.0}) {
    for (Window w : {Window::hann, Window::flat_top}) {
      SpectrumOptions o;
      o.window = w;
      o.zero_padding = pad;
      const auto s = amplitude_spectrum(x, 1 / fs, o);
      const auto peaks = spectral_peaks(s, 4, 1e-3, 8);
      ASSERT_EQ(peaks.size(), 4u);
      for (const auto& t : ts) {
        const SpectralPeak* p = nearest(peaks, t.frequency_hz);
        SCOPED_TRACE(std::string(to_string(w)) + " pad " + std::to_string(pad) + " f " + std::to_string(t.frequency_hz));
        EXPECT_LT(std::abs(p->frequency_hz - t.frequency_hz) / bin, 1e-3);
        const double rel = std::abs(p->amplitude / t.amplitude - 1);
        EXPECT_LT(rel, w == Window::flat_top ? 1e-3 : 2e-2);
        if (w == Window::flat_top) {
          // The raw largest bin near the tone, without interpolation: the window's scalloping loss
          // (0.0097 dB = 0.11 % at half a bin for SciPy's flat-top).
          EXPECT_LT(std::abs(s.amplitude[p->bin] / t.amplitude - 1), 1.2e-3);
        }
      }
      EXPECT_NEAR(s.dominant.frequency_hz, ts[0].frequency_hz, 1e-3 * bin);
    }
  }
  // Without interpolation, Hann at half a bin is off by its scalloping loss (~15 %): the
  // interpolation is what brings it within 2 %.
  SpectrumOptions o;
  const auto s = amplitude_spectrum(x, 1 / fs, o);
  const auto hann_peaks = spectral_peaks(s, 4, 1e-3, 8);
  const auto* p = nearest(hann_peaks, ts[1].frequency_hz);
  EXPECT_GT(std::abs(s.amplitude[p->bin] / 0.3 - 1), 0.1);
}

TEST(Spectrum, RectangularSingleToneInterpolation) {
  const double fs = 1000;
  const std::size_t n = 10000;
  const double bin = fs / static_cast<double>(n);
  for (double off : {0.1, 0.25, 0.5, 0.77}) {
    const double f = (2000 + off) * bin;
    SpectrumOptions o;
    o.window = Window::rectangular;
    const auto s = amplitude_spectrum(tones({{f, 1.0, 0.4}}, n, fs), 1 / fs, o);
    // Limited by the negative-frequency image's leakage (~1/(pi * 4000) for the rectangular window).
    EXPECT_NEAR(s.dominant.frequency_hz, f, 2e-3 * bin) << off;
    EXPECT_NEAR(s.dominant.amplitude, 1.0, 2e-3) << off;
  }
}

// Parseval: sum_k P_k df equals the mean square (rectangular window, one segment) exactly, and the
// windowed, overlapped Welch estimate of white noise integrates to its variance; a sine integrates
// to A^2/2.
TEST(Spectrum, WelchParseval) {
  std::mt19937_64 g(42);
  std::normal_distribution<double> nd(0, 3e-6);
  const double fs = 5000;
  std::vector<double> x(8192);
  for (auto& v : x) v = nd(g);
  double mean = 0, ms = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  for (double v : x) ms += (v - mean) * (v - mean);
  ms /= static_cast<double>(x.size());
  WelchOptions one;
  one.window = Window::rectangular;
  one.segment_length = x.size();
  const auto p1 = welch_psd(x, 1 / fs, one);
  double sum = 0;
  for (double v : p1.psd) sum += v * p1.bin_spacing_hz;
  EXPECT_NEAR(sum, ms, ms * 1e-12);
  // Odd length: no Nyquist bin.
  one.segment_length = x.size() - 1;
  const auto p2 = welch_psd(std::span<const double>(x.data(), x.size() - 1), 1 / fs, one);
  double ms2 = 0, m2 = 0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) m2 += x[i];
  m2 /= static_cast<double>(x.size() - 1);
  for (std::size_t i = 0; i + 1 < x.size(); ++i) ms2 += (x[i] - m2) * (x[i] - m2);
  ms2 /= static_cast<double>(x.size() - 1);
  sum = 0;
  for (double v : p2.psd) sum += v * p2.bin_spacing_hz;
  EXPECT_NEAR(sum, ms2, ms2 * 1e-12);

  WelchOptions w;
  w.window = Window::hann;
  w.segment_length = 512;
  w.overlap = 0.5;
  const auto pw = welch_psd(x, 1 / fs, w);
  EXPECT_EQ(pw.segments, 31u);
  sum = 0;
  double level = 0;
  for (std::size_t k = 0; k < pw.psd.size(); ++k) {
    sum += pw.psd[k] * pw.bin_spacing_hz;
    if (k > 2) level += pw.psd[k];
  }
  level /= static_cast<double>(pw.psd.size() - 3);
  EXPECT_NEAR(sum, 9e-12, 9e-12 * 0.05);
  EXPECT_NEAR(level, 9e-12 / (fs / 2), 9e-12 / (fs / 2) * 0.05);  // white: sigma^2 / (f_s / 2)

  const auto sine = tones({{733.3, 2e-6, 0.2}}, 8192, fs);
  const auto ps = welch_psd(sine, 1 / fs, w);
  sum = 0;
  for (double v : ps.psd) sum += v * ps.bin_spacing_hz;
  EXPECT_NEAR(sum, 2e-12, 2e-12 * 0.01);
}

TEST(Spectrum, SpectrogramFollowsAFrequencyStep) {
  const double fs = 4000;
  const std::size_t n = 16000;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    x[i] = i < n / 2 ? 1e-6 * std::sin(2 * kPi * 200 * t) : 3e-6 * std::sin(2 * kPi * 700 * t);
  }
  StftOptions o;
  o.segment_length = 400;
  o.overlap = 0.75;
  o.window = Window::flat_top;
  const auto sg = spectrogram(x, 1 / fs, 0.5, o);
  EXPECT_EQ(sg.frames, (n - 400) / 100 + 1);
  EXPECT_DOUBLE_EQ(sg.frequency_resolution_hz, 10.0);
  EXPECT_NEAR(sg.hop_s, 0.025, 1e-15);
  for (std::size_t f = 0; f < sg.frames; ++f) {
    const double tc = sg.time_s[f] - 0.5;  // record starts at 0.5 s
    std::size_t best = 1;
    for (std::size_t k = 1; k < sg.bins; ++k)
      if (sg.at(f, k) > sg.at(f, best)) best = k;
    if (tc + 0.05 < 2.0) {  // frame entirely in the first half
      EXPECT_NEAR(sg.frequency_hz[best], 200, 1e-9);
      EXPECT_NEAR(sg.at(f, best), 1e-6, 1e-9);
    }
    if (tc - 0.05 > 2.0) {
      EXPECT_NEAR(sg.frequency_hz[best], 700, 1e-9);
      EXPECT_NEAR(sg.at(f, best), 3e-6, 3e-9);
    }
  }
}

// The spectrum of a simulated uniform sine scan peaks at v/l with the steady amplitude A|H(j w)| of
// the closed-form frequency response, for the response and for the deviation A|H - 1|; the
// amplitude against velocity peaks at the resonance velocity (paper Fig. 4c-d, 13).
TEST(Spectrum, SimulatedSineScanPeaksAtVOverL) {
  const Probe p = builtin_probe("paper-table1");
  SweepInput in;
  in.amplitude_m = 40e-6;
  in.spacing_m = 2e-3;
  const double vr = resonance_velocity(p, in.spacing_m);
  in.velocities_m_s = {0.01, 0.06, 0.2, vr, 0.45};
  const auto r = spectrum_sweep(p, in);
  ASSERT_EQ(r.points.size(), in.velocities_m_s.size());
  EXPECT_NEAR(r.resonance_velocity_m_s, vr, 1e-12);
  for (const auto& pt : r.points) {
    const double f = pt.velocity_m_s / in.spacing_m;
    const auto H = frequency_response(p, 2 * kPi * f);
    SCOPED_TRACE(pt.velocity_m_s);
    EXPECT_NEAR(pt.dominant_frequency_hz, f, 1e-4 * f);
    EXPECT_NEAR(pt.dominant_amplitude_m, in.amplitude_m * std::abs(H), 2e-3 * in.amplitude_m * std::abs(H));
    EXPECT_NEAR(pt.deviation_dominant_frequency_hz, f, 1e-4 * f);
    const double dev = in.amplitude_m * std::abs(H - 1.0);
    EXPECT_NEAR(pt.deviation_dominant_amplitude_m, dev, 2e-3 * std::max(in.amplitude_m, dev));
  }
  // Largest amplitude at the resonance velocity.
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    if (i != 3) {
      EXPECT_LT(r.points[i].dominant_amplitude_m, r.points[3].dominant_amplitude_m);
    }
  }

  // The same through simulate() and amplitude_spectrum() directly, transient included.
  SimulationOptions so;
  so.length_m = 40e-3;
  const auto sim = simulate(p, sine_surface(40e-6, 2e-3), uniform_motion(0.03), so);
  SpectrumOptions o;
  o.window = Window::flat_top;
  const auto s = amplitude_spectrum(sim.series.z_m, sim.time_step_s, o);
  EXPECT_NEAR(s.dominant.frequency_hz, 15.0, 15.0 * 1e-3);
}

// The sweep's deviation column against the closed form A|H(j w) - 1|, w = 2 pi v/l, with H derived
// here from w_n and xi (H = 1/(1 - r^2 + 2 j xi r), r = w/w_n), to 0.5 % at every velocity from 1 to
// 600 mm/s, and the response column against A|H|. At 200 steps per period the piecewise-linear input's
// amplitude loss put +12 % on the deviation at 2 mm/s.
TEST(Spectrum, SweepDeviationIsTheClosedFormFrom1To600MmPerS) {
  const Probe p = builtin_probe("paper-table1");
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02;
  SweepInput in;
  in.amplitude_m = 40e-6;
  in.spacing_m = 2e-3;
  in.velocities_m_s = {1e-3, 2e-3, 3e-3, 5e-3, 10e-3, 20e-3, 48e-3, 100e-3, 200e-3, 280e-3, 319.7e-3,
                       340e-3, 400e-3, 500e-3, 600e-3};
  const auto r = spectrum_sweep(p, in);
  ASSERT_EQ(r.points.size(), in.velocities_m_s.size());
  for (const auto& pt : r.points) {
    SCOPED_TRACE(pt.velocity_m_s);
    const double rr = 2 * kPi * pt.velocity_m_s / in.spacing_m / wn;
    const std::complex<double> H = 1.0 / std::complex<double>(1 - rr * rr, 2 * xi * rr);
    const double dev = in.amplitude_m * std::abs(H - 1.0), resp = in.amplitude_m * std::abs(H);
    EXPECT_NEAR(pt.deviation_dominant_amplitude_m, dev, 5e-3 * dev);
    EXPECT_NEAR(pt.dominant_amplitude_m, resp, 5e-3 * resp);
  }
}

// The sweep's sampling: periods x N analysed samples after the transient, N a whole number of steps
// per excitation period, at least samples_per_period and at least the hold bound
// pi / sqrt(3e-3 |H - 1|/|H|) (the piecewise-linear input's loss (pi/N)^2/3 |H| is then <= 1e-3 of
// |H - 1|), rounded up to the next number with no prime factor above 5 (found here by trial
// division, counting up: the FFT's length is then fast to plan); with the transient kept (skip_transient = false) every step also resolves T_n; a probe
// whose transient would need more samples than the simulation's limit is refused before any
// simulation, naming the velocity.
TEST(Spectrum, SweepSamplingAndItsLimit) {
  const Probe p = builtin_probe("paper-table1");  // T_n = 6.25 ms
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02;
  SweepInput in;
  in.velocities_m_s = {0.01, 0.2};  // excitation periods 200 ms and 10 ms
  in.periods = 4;
  auto hold_bound = [&](double v) {
    const double rr = 2 * kPi * v / in.spacing_m / wn;
    const std::complex<double> H = 1.0 / std::complex<double>(1 - rr * rr, 2 * xi * rr);
    return kPi / std::sqrt(3e-3 * std::abs(H - 1.0) / std::abs(H));
  };
  auto five_smooth = [](std::size_t m) {
    for (std::size_t q : {2, 3, 5})
      while (m % q == 0) m /= q;
    return m == 1;
  };
  auto next_five_smooth = [&](double least) {
    auto m = static_cast<std::size_t>(std::ceil(least));
    while (!five_smooth(m)) ++m;
    return static_cast<double>(m);
  };
  const auto r = spectrum_sweep(p, in);
  for (const auto& pt : r.points) {
    SCOPED_TRACE(pt.velocity_m_s);
    const double period = in.spacing_m / pt.velocity_m_s;
    EXPECT_EQ(static_cast<double>(pt.steps_per_period), next_five_smooth(std::max(200.0, hold_bound(pt.velocity_m_s))));
    EXPECT_EQ(pt.samples, 4u * pt.steps_per_period);
    EXPECT_NEAR(pt.analysed_duration_s, 4 * period, 1e-9 * period);
    EXPECT_NEAR(pt.time_step_s * static_cast<double>(pt.steps_per_period), period, 1e-12 * period);
  }
  EXPECT_GT(r.points[0].steps_per_period, 1000u);  // 10 mm/s: the hold bound (1.6e3) governs
  EXPECT_EQ(r.points[1].steps_per_period, 200u);   // 200 mm/s: |H - 1| is large, 200 suffices
  in.skip_transient = false;
  const auto k = spectrum_sweep(p, in);
  const double tn = 2 * kPi / p.natural_frequency_rad_s;
  for (const auto& pt : k.points) {
    const double period = in.spacing_m / pt.velocity_m_s;
    EXPECT_GE(static_cast<double>(pt.steps_per_period), std::max(200 * std::ceil(period / tn), hold_bound(pt.velocity_m_s)));
    EXPECT_TRUE(five_smooth(pt.steps_per_period)) << pt.steps_per_period;
    EXPECT_EQ(pt.samples, 4u * pt.steps_per_period) << pt.velocity_m_s;
    EXPECT_LE(pt.analysed_duration_s / static_cast<double>(pt.samples), tn / 200 * (1 + 1e-12));
    EXPECT_NEAR(pt.analysed_duration_s, 4 * period, 1e-9 * period);
  }
  // 1 Hz, xi = 1e-4: the transient's 7 time constants are 1.1e4 s
  SweepInput slow;
  slow.velocities_m_s = {0.01, 0.2};
  scanbound::test::expect_input_error([&] { (void)spectrum_sweep(probe_from_modal(1.0, 1e-4), slow); },
                     {"SweepInput.velocities_m_s", "200 mm/s", "samples", "transient", "1592 s", "scanbound curve"});
}

TEST(Spectrum, SignalChecks) {
  std::vector<double> t(100), z(100);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = 1e-3 * static_cast<double>(i);
    z[i] = std::sin(0.3 * static_cast<double>(i));
  }
  const auto s = make_uniform_signal(t, z);
  EXPECT_NEAR(s.time_step_s, 1e-3, 1e-15);
  EXPECT_FALSE(s.resampled);
  SignalOptions few;
  few.min_samples = 200;
  EXPECT_THROW(make_uniform_signal(t, z, few), InputError);
  EXPECT_THROW(amplitude_spectrum(std::vector<double>{1.0}, 1e-3), InputError);
  EXPECT_THROW(amplitude_spectrum(z, 0.0), InputError);
  SpectrumOptions bad;
  bad.zero_padding = 0.5;
  EXPECT_THROW(amplitude_spectrum(z, 1e-3, bad), InputError);
  WelchOptions w;
  w.segment_length = 1000;
  EXPECT_THROW(welch_psd(z, 1e-3, w), InputError);
  w.segment_length = 50;
  w.overlap = 1.0;
  EXPECT_THROW(welch_psd(z, 1e-3, w), InputError);
  EXPECT_THROW((void)parse_window("kaiser"), InputError);
  EXPECT_EQ(parse_window("flattop"), Window::flat_top);
  // Resampling interpolates linearly onto the median step.
  std::vector<double> tj = t;
  for (std::size_t i = 1; i < tj.size(); i += 2) tj[i] += 0.3e-3;
  EXPECT_THROW(make_uniform_signal(tj, z), InputError);
  SignalOptions rs;
  rs.resample = true;
  const auto u = make_uniform_signal(tj, z, rs);
  EXPECT_TRUE(u.resampled);
  EXPECT_GT(u.jitter, 0.1);
}

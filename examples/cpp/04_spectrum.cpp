// 04: the amplitude spectrum of a recording. A profile read by the probe at 50 mm/s over a surface
// with 2 mm waviness (25 Hz at that speed, 5 um) and 0.2 mm roughness (250 Hz, 0.5 um), sampled at
// 10 kHz for 2 s; the flat-top window reads each tone's amplitude within 0.1 %, the interpolated
// peaks give their frequencies.
#include <cmath>
#include <cstdio>
#include <vector>

#include <scanbound/scanbound.hpp>

int main() {
  using namespace scanbound;
  const double fs = 10000;
  std::vector<double> z;
  for (int i = 0; i < 20000; ++i) {
    const double t = i / fs;
    z.push_back(5e-6 * std::sin(2 * M_PI * 25 * t) + 0.5e-6 * std::sin(2 * M_PI * 250 * t + 1));
  }
  SpectrumOptions opt;
  opt.window = Window::flat_top;
  const AmplitudeSpectrum s = amplitude_spectrum(z, 1 / fs, opt);
  const auto peaks = spectral_peaks(s, 2);
  for (std::size_t k = 0; k < peaks.size(); ++k)
    std::printf("peak %zu frequency_hz = %.6f amplitude_m = %.6e\n", k + 1, peaks[k].frequency_hz, peaks[k].amplitude);
  return peaks.size() == 2 ? 0 : 1;
}

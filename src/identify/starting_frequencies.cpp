// Step 2 of identify_free_decay: the starting frequencies, before anything is known of the decay.
#include <algorithm>
#include <cmath>
#include <span>

#include "identify/steps.hpp"
#include "scanbound/spectrum.hpp"

namespace scanbound::detail::identify {

namespace {

// A frame length for m samples: a power of two from 64 up to min(4096, m / 4) (at least 4 frames),
// at most m.
std::size_t frame_length(std::size_t m) {
  std::size_t L = 64;
  while (L * 2 <= std::min<std::size_t>(4096, m / 4)) L *= 2;
  return std::min(L, m);
}

// The first frequency from the strongest frame of the spectrogram of the first differences
// (differencing removes offset, drift and the slow contact segment; the frame localises a decay
// that fills only part of the record). Sets out.scored and out.raw.
void spectrogram_frequencies(const Recording& r, StartingFrequencies& out) {
  const std::size_t n = r.n;
  const double dt = r.dt, fs = r.fs;
  const auto& y = r.d.y;
  std::vector<double> dy(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) dy[i] = y[i + 1] - y[i];
  const std::size_t L = frame_length(n - 1);
  StftOptions so;
  so.segment_length = L;
  so.overlap = 0.5;
  const Spectrogram sg = spectrogram(dy, dt, 0, so);
  // Score a^2 / (median over frames of that bin): the median is the noise floor at that frequency
  // when most frames hold noise (differencing tilts it towards Nyquist), and a^2 keeps the score of
  // a decay that fills the whole record led by its amplitude. The raw maximum is the fallback, and
  // the second candidate when the two disagree (see identify_free_decay's candidates).
  std::vector<double> floor_k(sg.bins, 0.0), col(sg.frames);
  for (std::size_t k = 0; k < sg.bins; ++k) {
    for (std::size_t f = 0; f < sg.frames; ++f) col[f] = sg.at(f, k);
    floor_k[k] = percentile(col, 0.5);
  }
  double top = 0;
  for (double v : sg.amplitude) top = std::max(top, v);
  double best = -1, best_raw = -1;
  std::size_t best_frame = 0, raw_frame = 0, best_bin = 2, raw_bin = 2;
  for (std::size_t f = 0; f < sg.frames; ++f)
    for (std::size_t k = 2; k < sg.bins; ++k) {
      const double a = sg.at(f, k), score = a * a / (floor_k[k] + 1e-12 * top);
      if (score > best) { best = score; best_frame = f; best_bin = k; }
      if (a > best_raw) { best_raw = a; raw_frame = f; raw_bin = k; }
    }
  const std::size_t hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(static_cast<double>(L) * 0.5)));
  // The bin refined by the zero-padded Hann spectrum of its frame, within 1.5 bins.
  auto refine = [&](std::size_t frame, std::size_t bin) {
    SpectrumOptions o;
    o.window = Window::hann;
    o.zero_padding = 4;
    o.min_frequency_hz = (static_cast<double>(bin) - 1.5) * fs / static_cast<double>(L);
    o.max_frequency_hz = (static_cast<double>(bin) + 1.5) * fs / static_cast<double>(L);
    return amplitude_spectrum(std::span<const double>(dy.data() + frame * hop, L), dt, o).dominant.frequency_hz;
  };
  out.scored = refine(best_frame, best_bin);
  out.raw = refine(raw_frame, raw_bin);
}

// A second estimate: the frame where the first differences vary most, and the Hann spectrum of the
// signal itself there (its straight line removed): white noise stays white, where differencing
// lifts it towards the Nyquist frequency.
double agitated_frame_frequency(const Recording& r) {
  const std::size_t n = r.n;
  const auto& y = r.d.y;
  const std::size_t L = frame_length(n);
  const std::size_t hop = std::max<std::size_t>(1, L / 2);
  double best = -1;
  std::size_t best_start = 0;
  for (std::size_t a = 0; a + L <= n; a += hop) {
    double s1 = 0, s2 = 0;
    for (std::size_t i = a + 1; i < a + L; ++i) {
      const double v = y[i] - y[i - 1];
      s1 += v;
      s2 += v * v;
    }
    const double var = s2 - s1 * s1 / static_cast<double>(L - 1);
    if (var > best) { best = var; best_start = a; }
  }
  std::vector<double> frame(y.begin() + static_cast<std::ptrdiff_t>(best_start),
                            y.begin() + static_cast<std::ptrdiff_t>(best_start + L));
  const double slope = (frame.back() - frame.front()) / static_cast<double>(L - 1);
  for (std::size_t i = 0; i < L; ++i) frame[i] -= slope * static_cast<double>(i);
  SpectrumOptions o;
  o.window = Window::hann;
  o.zero_padding = 4;
  o.min_frequency_hz = 2.5 * r.fs / static_cast<double>(L);
  return amplitude_spectrum(frame, r.dt, o).dominant.frequency_hz;
}

}  // namespace

StartingFrequencies starting_frequencies(const Recording& r) {
  StartingFrequencies out;
  spectrogram_frequencies(r, out);
  out.agitated = agitated_frame_frequency(r);
  return out;
}

}  // namespace scanbound::detail::identify

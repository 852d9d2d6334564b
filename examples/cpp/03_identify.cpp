// 03: identify a probe from a free-decay recording. The recording is made here: the free response
// of a 144 Hz, xi = 0.0225 probe (the paper's prototype) released from 20 um at t = 50 ms, sampled
// at 20 kHz for 1 s, with a 0.1 um offset and 20 nm of deterministic pseudo-random noise.
// identify_free_decay then recovers f_n and xi with their standard uncertainties.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <scanbound/scanbound.hpp>

int main() {
  using namespace scanbound;
  const double fn = 144, xi = 0.0225, wn = 2 * M_PI * fn, wd = wn * std::sqrt(1 - xi * xi);
  const double fs = 20000, t_release = 0.05, z0 = 20e-6, offset = 0.1e-6, noise = 20e-9;
  std::vector<double> t, z;
  std::uint64_t state = 12345;  // a 64-bit LCG: the same record on every machine
  auto uniform = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;  // [0, 1)
  };
  for (int i = 0; i < static_cast<int>(fs); ++i) {
    const double ti = i / fs, s = ti - t_release;
    // In contact (deflected, at rest) before the release; the free response after it.
    const double free = s < 0 ? z0 : z0 * std::exp(-xi * wn * s) * (std::cos(wd * s) + xi * wn / wd * std::sin(wd * s));
    t.push_back(ti);
    z.push_back(free + offset + noise * std::sqrt(3.0) * (2 * uniform() - 1));
  }
  const UniformSignal rec = make_uniform_signal(t, z, {}, "synthetic free decay");
  const IdentifyResult r = identify_free_decay(rec);
  std::printf("status = %s\n", to_string(r.status));
  std::printf("natural_frequency_hz = %.6f\n", r.natural_frequency_hz);
  std::printf("natural_frequency_uncertainty_hz = %.3e\n", r.natural_frequency_uncertainty_hz);
  std::printf("damping_ratio = %.6f\n", r.damping_ratio);
  std::printf("damping_ratio_uncertainty = %.3e\n", r.damping_ratio_uncertainty);
  return r.status == IdentifyStatus::ok ? 0 : 3;
}

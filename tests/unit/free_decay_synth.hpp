#pragma once
// Synthetic free-decay recordings for the identification tests, from the closed form of the
// second-order model (independent of the code under test):
//   contact (t < t_r):  z = z_0 + z_1 t + d                      (held at deflection d)
//   free (t >= t_r):    z = z_0 + z_1 t + d e^{-sigma u} (cos w_d u + sigma/w_d sin w_d u),  u = t - t_r
// (the free response released from rest at d: z(t_r) = d, z'(t_r) = 0), sigma = xi w_n,
// w_d = w_n sqrt(1 - xi^2), B = d sqrt(1 + (sigma/w_d)^2) its cosine amplitude, plus Gaussian
// noise of standard deviation noise * B (seeded std::mt19937_64).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace scanbound::test {

struct DecaySpec {
  double natural_frequency_hz = 144;
  double damping_ratio = 0.0225;
  double sampling_ratio = 10;       // f_s / f_n
  double noise = 0.01;              // noise standard deviation / B
  double offset_m = 5e-6;
  double drift_m_s = 2e-6;
  double deflection_m = 30e-6;      // d
  double contact_cycles = 10;       // contact segment before the release [cycles of f_d]
  double decay_cycles = -1;         // after the release; < 0: to 60 dB below B, at most 300
  double tail_cycles = 20;          // noise tail after that
  double clip_m = INFINITY;         // sensor range: |z| clipped here
  double release_offset_samples = 0.37;  // release between samples
  unsigned seed = 1;
};

struct DecayRecording {
  std::vector<double> t, z;
  double release_time_s = 0;
  double amplitude_m = 0;  // B
  double time_step_s = 0;
};

inline DecayRecording make_decay(const DecaySpec& p) {
  const double wn = 2 * std::numbers::pi * p.natural_frequency_hz;
  const double xi = p.damping_ratio;
  const double s = xi * wn;
  const double fs = p.sampling_ratio * p.natural_frequency_hz, dt = 1 / fs;
  const bool under = xi < 1;
  const double wd = under ? wn * std::sqrt(1 - xi * xi) : 0;
  const double fd = under ? wd / (2 * std::numbers::pi) : p.natural_frequency_hz;
  const double B = under ? p.deflection_m * std::sqrt(1 + (s / wd) * (s / wd)) : std::abs(p.deflection_m);
  const double dec = p.decay_cycles > 0 ? p.decay_cycles
                                        : std::min(std::log(1e3) / (2 * std::numbers::pi * std::min(xi, 0.9)), 300.0);
  DecayRecording r;
  r.time_step_s = dt;
  r.release_time_s = (std::floor(p.contact_cycles / fd * fs) + p.release_offset_samples) * dt;
  r.amplitude_m = std::abs(B);
  const double T = r.release_time_s + (dec + p.tail_cycles) / fd;
  std::mt19937_64 rng(p.seed);
  std::normal_distribution<double> nd(0, p.noise * std::abs(B));
  const std::size_t n = static_cast<std::size_t>(std::ceil(T / dt));
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    double free_part = p.deflection_m;
    if (t >= r.release_time_s) {
      const double u = t - r.release_time_s;
      if (under) {
        free_part *= std::exp(-s * u) * (std::cos(wd * u) + s / wd * std::sin(wd * u));
      } else if (xi == 1) {
        free_part *= std::exp(-wn * u) * (1 + wn * u);
      } else {
        // Overdamped, from rest: poles p1,2 = -w_n (xi -+ sqrt(xi^2 - 1)).
        const double q = wn * std::sqrt(xi * xi - 1), p1 = -s + q, p2 = -s - q;
        free_part *= (p1 * std::exp(p2 * u) - p2 * std::exp(p1 * u)) / (p1 - p2);
      }
    }
    double z = p.offset_m + p.drift_m_s * t + free_part + (p.noise > 0 ? nd(rng) : 0.0);
    z = std::clamp(z, -p.clip_m, p.clip_m);
    r.t.push_back(t);
    r.z.push_back(z);
  }
  return r;
}

}  // namespace scanbound::test

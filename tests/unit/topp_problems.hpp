#pragma once
// The random planning problems the TOPP pass is tested on (test_topp_speed.cpp against the reference
// pass kept there, test_topp_incremental.cpp the incremental pass against the full one), and the
// bitwise comparison both use.
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "scanbound/deviation.hpp"
#include "scanbound/plan.hpp"

namespace scanbound::test {

inline bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

struct Problem {
  GridProblem gp;
  GridLimits lim;
};

// A random problem of n knots over length L in [5 mm, max_length_m]: waviness of random amplitudes
// and wavelengths, noise on
// slope and curvature, uneven knots, a tolerance varying along x (as the tightening's factors make it),
// and random limits (some with v_min, start and end velocities, per-knot accelerations).
inline Problem random_problem(std::mt19937& rng, std::size_t n, int variant, double max_length_m = 100e-3) {
  std::uniform_real_distribution<double> U(0, 1);
  Problem pr;
  const double L = 5e-3 + (max_length_m - 5e-3) * U(rng);
  const double a1 = 40e-6 * U(rng), a2 = 8e-6 * U(rng), w1 = 1e-3 + 6e-3 * U(rng), w2 = 0.3e-3 + 1.5e-3 * U(rng);
  const double k1 = 2 * std::numbers::pi / w1, k2 = 2 * std::numbers::pi / w2, ph = 6 * U(rng);
  const double tol = (0.03 + 0.5 * U(rng)) * 1e-6, noise = variant % 3 == 0 ? 0.3 : 0.0;
  std::normal_distribution<double> N(0, 1);
  auto& gp = pr.gp;
  double x = 0;
  for (std::size_t i = 0; i < n; ++i) {
    gp.x_m.push_back(x);
    x += L / static_cast<double>(n - 1) * (variant % 2 ? 0.5 + U(rng) : 1.0);
    const double xi = gp.x_m.back();
    const double g = a1 * k1 * std::cos(k1 * xi) + a2 * k2 * std::cos(k2 * xi + ph);
    const double c = -a1 * k1 * k1 * std::sin(k1 * xi) - a2 * k2 * k2 * std::sin(k2 * xi + ph);
    gp.slope.push_back(g * (1 + noise * N(rng)));
    gp.curvature_1_m.push_back(c * (1 + noise * N(rng)));
    gp.tolerance_m.push_back(tol * (variant % 4 == 1 ? 0.2 + 0.8 * U(rng) : 1.0));
  }
  if (variant % 5 == 2) gp.slope[n / 3] = gp.curvature_1_m[n / 3] = 0;  // a flat knot: rows with beta = 0
  auto& lim = pr.lim;
  lim.max_velocity_m_s = 0.02 + 0.3 * U(rng);
  lim.max_acceleration_m_s2 = 0.05 + 2 * U(rng);
  lim.measure = variant % 2 ? DeviationMeasure::form : DeviationMeasure::form_lag;
  if (variant % 7 == 3) lim.min_velocity_m_s = 0.002 * U(rng);
  if (variant % 6 == 4) {
    lim.start_velocity_m_s = 0.01 * U(rng);
    lim.end_velocity_m_s = 0.01 * U(rng);
  }
  if (variant % 9 == 7) {  // infeasible, mostly: v_min or the start velocity cannot hold at a feature
    lim.min_velocity_m_s = 0.5 * lim.max_velocity_m_s * U(rng);
    gp.curvature_1_m[n / 2] *= 1e3;
  }
  if (variant % 11 == 8) lim.start_velocity_m_s = lim.max_velocity_m_s;
  if (variant % 8 == 5)
    for (std::size_t i = 0; i < n; ++i) gp.acceleration_m_s2.push_back(lim.max_acceleration_m_s2 * (0.3 + U(rng)));
  return pr;
}

}  // namespace scanbound::test

#pragma once
// The references the chunked recurrence is tested against (test_stream.cpp, test_stream_stores.cpp):
// the plain FOH recursion in long double and a test input.
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "scanbound/simulate.hpp"

namespace scanbound::test {

// The plain FOH recursion in long double, in its original form
//   x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k),  z_m,k = x_k[0],  x_0 = [u_0, 0]
// (not the shifted state of the chunked form).
inline std::vector<double> foh_sequential_reference(const DiscreteSystem& sys, const std::vector<double>& u) {
  std::vector<double> y(u.size());
  if (u.empty()) return y;
  const long double p00 = sys.phi(0, 0), p01 = sys.phi(0, 1), p10 = sys.phi(1, 0), p11 = sys.phi(1, 1);
  const long double a0 = sys.gamma0(0), a1 = sys.gamma0(1), b0 = sys.gamma1(0), b1 = sys.gamma1(1);
  long double x0 = u[0], x1 = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    y[k] = static_cast<double>(x0);
    if (k + 1 == u.size()) break;
    const long double uk = u[k], un = u[k + 1];
    const long double n0 = p00 * x0 + p01 * x1 + a0 * uk + b0 * (un - uk);
    const long double n1 = p10 * x0 + p11 * x1 + a1 * uk + b1 * (un - uk);
    x0 = n0;
    x1 = n1;
  }
  return y;
}

// A test input: a sine near the probe's frequency, a slower one, steps and noise.
inline std::vector<double> recurrence_test_input(std::size_t n, double dt, double wn, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0, 0.1);
  std::vector<double> u(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    u[k] = 1.0 + std::sin(0.9 * wn * t) + 0.5 * std::cos(0.05 * wn * t + 0.3) + ((k / 977) % 2 ? 0.7 : 0.0) + noise(rng);
  }
  return u;
}

}  // namespace scanbound::test

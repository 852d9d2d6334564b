#pragma once
// The FOH recurrence, written once and used by every simulation path.
//   x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k),   z_m,k = x_k[0]
// input(k) yields u_k, sink(k, z_m_k, u_k) consumes the output. Starts at equilibrium [u_0, 0].
#include <cstddef>

#include "scanbound/simulate.hpp"

namespace scanbound::detail {

template <class Input, class Sink>
inline void run_foh(const DiscreteSystem& sys, std::size_t n, Input&& input, Sink&& sink) {
  if (n == 0) return;
  const double p00 = sys.phi(0, 0), p01 = sys.phi(0, 1), p10 = sys.phi(1, 0), p11 = sys.phi(1, 1);
  const double g00 = sys.gamma0(0), g01 = sys.gamma0(1), g10 = sys.gamma1(0), g11 = sys.gamma1(1);
  // Zero- and first-order parts combined: gamma0 u_k + gamma1 (u_{k+1} - u_k)
  //   = (gamma0 - gamma1) u_k + gamma1 u_{k+1}.
  const double c00 = g00 - g10, c01 = g01 - g11;
  double u = input(std::size_t{0});
  double x0 = u, x1 = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double un = input(k + 1);
    sink(k, x0, u);
    const double y0 = p00 * x0 + p01 * x1 + c00 * u + g10 * un;
    const double y1 = p10 * x0 + p11 * x1 + c01 * u + g11 * un;
    x0 = y0;
    x1 = y1;
    u = un;
  }
  sink(n - 1, x0, u);
}

}  // namespace scanbound::detail

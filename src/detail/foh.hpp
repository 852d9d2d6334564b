#pragma once
// The FOH recurrence, written once and used by every simulation path.
//   x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k),   z_m,k = x_k[0]
// input(k) yields u_k, sink(k, z_m_k, u_k) consumes the output. Starts at equilibrium [u_0, 0].
// input is called for k = 0, 1, ... in order, sink likewise, and input(k + 1) always before
// sink(k, ...), so that an output buffer may alias the input.
#include <cstddef>

#include "scanbound/simulate.hpp"

namespace scanbound::detail {

template <class Input, class Sink>
inline void run_foh(const DiscreteSystem& sys, std::size_t n, Input&& input, Sink&& sink) {
  if (n == 0) return;
  const double p00 = sys.phi(0, 0), p01 = sys.phi(0, 1), p10 = sys.phi(1, 0), p11 = sys.phi(1, 1);
  const double g00 = sys.gamma0(0), g01 = sys.gamma0(1), g10 = sys.gamma1(0), g11 = sys.gamma1(1);
  // Zero- and first-order parts combined: gamma0 u_k + gamma1 (u_{k+1} - u_k)
  //   = (gamma0 - gamma1) u_k + gamma1 u_{k+1} =: c u_k + g u_{k+1} =: w_k.
  const double c00 = g00 - g10, c01 = g01 - g11;
  // Two steps per iteration. The state recursion is the only serial dependency, so it is taken two
  // samples at a time, x_{k+2} = phi^2 x_k + (phi w_k + w_{k+1}), while x_{k+1} = phi x_k + w_k is
  // computed beside it for the output only. The bracket does not depend on the state, so the
  // dependency chain per two samples is one 2x2 product and one addition (the same math; the
  // rounding differs from one step at a time at the 1e-16 level).
  const double q00 = p00 * p00 + p01 * p10, q01 = p00 * p01 + p01 * p11;  // phi^2
  const double q10 = p10 * p00 + p11 * p10, q11 = p10 * p01 + p11 * p11;
  double u = input(std::size_t{0});
  double x0 = u, x1 = 0.0;
  std::size_t k = 0;
  for (; k + 2 < n; k += 2) {
    const double u1 = input(k + 1), u2 = input(k + 2);
    const double w0 = c00 * u + g10 * u1, w1 = c01 * u + g11 * u1;       // w_k
    const double v0 = c00 * u1 + g10 * u2, v1 = c01 * u1 + g11 * u2;     // w_{k+1}
    const double b0 = (p00 * w0 + p01 * w1) + v0, b1 = (p10 * w0 + p11 * w1) + v1;
    const double y0 = (p00 * x0 + p01 * x1) + w0;  // z_m of x_{k+1} (its velocity is not needed)
    sink(k, x0, u);
    sink(k + 1, y0, u1);
    const double z0 = (q00 * x0 + q01 * x1) + b0, z1 = (q10 * x0 + q11 * x1) + b1;  // x_{k+2}
    x0 = z0;
    x1 = z1;
    u = u2;
  }
  for (; k + 1 < n; ++k) {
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

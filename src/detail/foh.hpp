#pragma once
// The FOH recurrence, written once and used by every simulation path.
//   x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k),   z_m,k = x_k[0]
// input(k) yields u_k, sink(k, z_m_k, u_k) consumes the output. Starts at equilibrium [u_0, 0].
// input is called for k = 0, 1, ... in order, sink likewise, and input(k + 1) always before
// sink(k, ...), so that an output buffer may alias the input.
#include <cstddef>

#include "scanbound/simulate.hpp"

namespace scanbound::detail {

// The recurrence with its state, advanced in pieces: run_foh runs it in one piece; simulate() in
// blocks, evaluating the input of each block before the loop over it, so that the loop has no calls
// in it. Advancing in pieces performs exactly the operations of one piece (the same two-step
// iterations from k = 0, the one-step remainder only in finish), so the results are bit-identical.
class FohKernel {
 public:
  // State x_0 = [u_0, 0] (equilibrium for the input u_0).
  FohKernel(const DiscreteSystem& sys, double u0)
      : p00(sys.phi(0, 0)), p01(sys.phi(0, 1)), p10(sys.phi(1, 0)), p11(sys.phi(1, 1)),
        g10(sys.gamma1(0)), g11(sys.gamma1(1)),
        // Zero- and first-order parts combined: gamma0 u_k + gamma1 (u_{k+1} - u_k)
        //   = (gamma0 - gamma1) u_k + gamma1 u_{k+1} =: c u_k + g u_{k+1} =: w_k.
        c00(sys.gamma0(0) - g10), c01(sys.gamma0(1) - g11),
        // phi^2, for two steps at a time
        q00(p00 * p00 + p01 * p10), q01(p00 * p01 + p01 * p11),
        q10(p10 * p00 + p11 * p10), q11(p10 * p01 + p11 * p11),
        u(u0), x0(u0) {}

  std::size_t index() const { return k; }  // the current sample k (state x_k, input u_k)

  // Two steps per iteration while k + 2 <= last: input(k + 1), input(k + 2), then sink(k), sink(k + 1).
  // Stops at k = last or last - 1. The state recursion is the only serial dependency, so it is
  // taken two samples at a time, x_{k+2} = phi^2 x_k + (phi w_k + w_{k+1}), while x_{k+1} = phi x_k +
  // w_k is computed beside it for the output only. The bracket does not depend on the state, so the
  // dependency chain per two samples is one 2x2 product and one addition (the same math; the
  // rounding differs from one step at a time at the 1e-16 level).
  template <class Input, class Sink>
  void advance(std::size_t last, Input&& input, Sink&& sink) {
    double xa = x0, xb = x1, uk = u;  // locals: the loop keeps them in registers
    std::size_t i = k;
    for (; i + 2 <= last; i += 2) {
      const double u1 = input(i + 1), u2 = input(i + 2);
      const double w0 = c00 * uk + g10 * u1, w1 = c01 * uk + g11 * u1;    // w_k
      const double v0 = c00 * u1 + g10 * u2, v1 = c01 * u1 + g11 * u2;    // w_{k+1}
      const double b0 = (p00 * w0 + p01 * w1) + v0, b1 = (p10 * w0 + p11 * w1) + v1;
      const double y0 = (p00 * xa + p01 * xb) + w0;  // z_m of x_{k+1} (its velocity is not needed)
      sink(i, xa, uk);
      sink(i + 1, y0, u1);
      const double z0 = (q00 * xa + q01 * xb) + b0, z1 = (q10 * xa + q11 * xb) + b1;  // x_{k+2}
      xa = z0;
      xb = z1;
      uk = u2;
    }
    x0 = xa;
    x1 = xb;
    u = uk;
    k = i;
  }

  // From the current k to the end: one step at a time up to n - 1, then sink(n - 1).
  template <class Input, class Sink>
  void finish(std::size_t n, Input&& input, Sink&& sink) {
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

 private:
  double p00, p01, p10, p11, g10, g11, c00, c01, q00, q01, q10, q11;
  double u, x0, x1 = 0.0;
  std::size_t k = 0;
};

template <class Input, class Sink>
inline void run_foh(const DiscreteSystem& sys, std::size_t n, Input&& input, Sink&& sink) {
  if (n == 0) return;
  FohKernel f(sys, input(std::size_t{0}));
  f.advance(n - 1, input, sink);
  f.finish(n, input, sink);
}

}  // namespace scanbound::detail

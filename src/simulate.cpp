#include "scanbound/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <limits>
#include <numbers>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#include <type_traits>
#include <unsupported/Eigen/MatrixFunctions>

#include "detail/foh_chunked.hpp"
#include "detail/huge_pages.hpp"
#include "scanbound/local_model.hpp"
#include "scanbound/error.hpp"
#include "scanbound/filter.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

DiscreteSystem discretize_foh(const Probe& p, double dt) {
  validate(p);
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError("time_step_s", format_value(dt), "must be a finite time > 0");
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  // State x = [z_m, dz_m/dt]:  x' = A x + B u,  A = [[0, 1], [-w_n^2, -2 xi w_n]],  B = [0, w_n^2].
  // Augmented matrix for an input linear over the step, u(s) = u_k + (u_{k+1} - u_k) s/dt:
  //   M = [[A dt, B dt, 0], [0, 0, 1], [0, 0, 0]],
  //   expm(M) = [[phi, gamma0, gamma1], [0, 1, 1], [0, 0, 1]]
  // with phi = e^{A dt}, gamma0 = int_0^dt e^{A s} ds B, gamma1 = int_0^dt e^{A (dt - s)} B s/dt ds.
  // A dt mixes entries dt and w_n^2 dt, whose ratio w_n^2 can be 1e11: the exponential is accurate
  // relative to its norm, so the small entries (phi_01 ~ dt) would lose up to 11 digits at high w_n
  // (a 48 kHz probe at dt = 1e-3/w_n drifted by 1.6e-5 of the amplitude). It is therefore taken in the
  // scaled state y = S^{-1} x, S = diag(1, w_n), where every entry of the matrix is O(h), h = w_n dt:
  //   A_s dt = [[0, h], [-h, -2 xi h]],  B_s dt = [0, h],
  // and transformed back: phi = S phi_s S^{-1}, gamma = S gamma_s.
  const double h = wn * dt;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 1) = h;
  M(1, 0) = -h;
  M(1, 1) = -2 * xi * h;
  M(1, 2) = h;
  M(2, 3) = 1.0;
  const Eigen::Matrix4d E = M.exp();
  DiscreteSystem s;
  s.phi << E(0, 0), E(0, 1) / wn, wn * E(1, 0), E(1, 1);
  s.gamma0 << E(0, 2), wn * E(1, 2);
  s.gamma1 << E(0, 3), wn * E(1, 3);
  s.time_step_s = dt;
  return s;
}

namespace {

// ---- Steps of their own length (SimulationOptions::step_at_samples; docs/stream.md) ----
//
// In the scaled state y = [z_m, (dz_m/dt)/w_n] and time tau = w_n t, a step of h = w_n dt is
//   y' = A y + B u,  A = [[0, 1], [-1, -2 xi]],  B = [0, 1],
// with the input quadratic over the step, u = u_k + du sigma + q sigma (sigma - 1), sigma in [0, 1]:
//   y_{k+1} = Phi y_k + G0 u_k + G1 du + G2 q,
//   Phi = e^{A h},  Gj = int_0^1 e^{A h (1 - sigma)} B h w_j(sigma) dsigma,  w = 1, sigma, sigma^2 - sigma.
// Series (used for rho = r h <= 2, r = max(1, xi + sqrt(xi^2 - 1)) the spectral radius of A):
// A^2 = -2 xi A - I (Cayley-Hamilton), so A^k = -q_{k-1} I + q_k A with the scalar sequence
//   q_0 = 0, q_1 = 1, q_{k+1} = -q_{k-1} - 2 xi q_k,   and A^k B = [q_k, q_{k+1}].
// With int_0^1 (1 - sigma)^k sigma^j dsigma = k! j! / (k + j + 1)!:
//   Phi = [[1 - sum_{k>=1} q_{k-1} h^k/k!, sum q_k h^k/k!], [-(the same), sum q_{k+1} h^k/k!]],
//   G0 = h sum_k [q_k, q_{k+1}] h^k/(k+1)!,   G1 = h sum_k [q_k, q_{k+1}] h^k/(k+2)!,
//   G2 = h sum_k [q_k, q_{k+1}] h^k (2/(k+3)! - 1/(k+2)!) = -h sum_k [q_k, q_{k+1}] h^k (k+1)/(k+3)!.
// |q_k| <= k r^{k-1}, so the terms after the K-th sum to at most max(1, h) e^rho rho^K / K!: K is
// the smallest with that below 1e-17 for the block's largest rho. No term cancels the others badly
// (the closed form's G1, G2 below lose digits as h -> 0: ~eps/h and eps/h^2).
// Closed form (rho > 2): Phi = e^{-xi h} (C I + S (A + xi I)) with, for xi < 1, w = sqrt(1 - xi^2),
// C = cos(w h), S = sin(w h)/w; xi = 1: C = 1, S = h; xi > 1, b = sqrt(xi^2 - 1): C = cosh(b h),
// S = sinh(b h)/b (for b h >= 20, e^{-xi h} cosh and sinh taken as exponentials of (b - xi) h =
// -h/(xi + b) and -(xi + b) h, which do not overflow). sin(w h)/w and sinh(b h)/b have no
// cancellation for w, b -> 0 (xi -> 1): the three cases join continuously. By parts, with A^{-1} = [[-2 xi, -1], [1, 0]]:
//   G0 = A^{-1} (Phi - I) B,  G1' = A^{-1} (G0/h - B),  G2' = A^{-1} (2 G1'/h - B),  G1 = G1', G2 = G2' - G1'
// (G2' the weight sigma^2). Back to x = [z_m, dz_m/dt]: phi = S Phi S^{-1}, gamma = S G, S = diag(1, w_n).
// The series part of QuadraticHold::steps_block for the steps dt[0..n), n <= 256: Horner of order K
// for the six sums of G0, G1, G2 (coefficients a[m][k], m = 0..5), then Phi from G0 and the scaling
// back to x. Compiled twice on x86-64 (function multi-versioning, chosen once at load by the CPU): for
// AVX2 (four steps per instruction) and the baseline. Both do the same IEEE multiplications and
// additions in the same order (the avx2 target does not enable FMA, so nothing is contracted): the
// same bits on any machine.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
void series_block(const std::array<double, 41>* a, int K, double wn, double xi, const double* dt, std::size_t n,
                  double* const* out) {
  // Eight steps at a time, their six sums held in registers through the K Horner steps (each sum
  // acc <- acc h + a_k in the order of k, as one step alone would be summed).
  constexpr std::size_t L = 8;
  alignas(64) double hh[256 + L];
  for (std::size_t i = 0; i < n; ++i) hh[i] = wn * dt[i];
  for (std::size_t i = n; i < (n + L - 1) / L * L; ++i) hh[i] = 0;
  const double xi2 = 2 * xi;
  double *__restrict p00 = out[0], *__restrict p01 = out[1], *__restrict p10 = out[2], *__restrict p11 = out[3],
         *__restrict g00 = out[4], *__restrict g01 = out[5], *__restrict g10 = out[6], *__restrict g11 = out[7],
         *__restrict g20 = out[8], *__restrict g21 = out[9];
  for (std::size_t i0 = 0; i0 < n; i0 += L) {
    double acc[6][L];
    const double* h = hh + i0;
    for (int m = 0; m < 6; ++m)
      for (std::size_t j = 0; j < L; ++j) acc[m][j] = a[m][K];
    for (int k = K - 1; k >= 0; --k)
      for (int m = 0; m < 6; ++m) {
        const double cm = a[m][k];
        for (std::size_t j = 0; j < L; ++j) acc[m][j] = acc[m][j] * h[j] + cm;
      }
    const std::size_t len = std::min(L, n - i0);  // L but in the last chunk
    for (std::size_t j = 0; j < len; ++j) {
      const std::size_t i = i0 + j;
      const double G00 = acc[0][j] * h[j], G01 = acc[1][j] * h[j];
      p00[i] = 1 - G00;
      p01[i] = G01 / wn;
      p10[i] = -G01 * wn;
      p11[i] = (1 - G00) - xi2 * G01;
      g00[i] = G00;
      g01[i] = G01 * wn;
      g10[i] = acc[2][j] * h[j];
      g11[i] = acc[3][j] * h[j] * wn;
      g20[i] = acc[4][j] * h[j];
      g21[i] = acc[5][j] * h[j] * wn;
    }
  }
}

class QuadraticHold {
 public:
  static constexpr int kmax = 40;  // series_block's arrays hold kmax + 1 terms
  // The coefficients of steps dt[0..n) [s], one array per entry (each of size >= n).
  struct Out {
    double *p00, *p01, *p10, *p11, *g00, *g01, *g10, *g11, *g20, *g21;
  };

  QuadraticHold(double wn, double xi) : wn_(wn), xi_(xi) {
    r_ = std::max(1.0, xi > 1 ? xi + std::sqrt((xi - 1) * (xi + 1)) : 1.0);
    std::array<double, kmax + 3> q{};
    q[0] = 0;
    q[1] = 1;
    for (int k = 1; k + 1 < kmax + 3; ++k) q[k + 1] = -q[k - 1] - 2 * xi * q[k];
    double fact = 1;  // k!
    for (int k = 0; k <= kmax; ++k) {
      if (k > 0) fact *= k;
      const double f1 = fact * (k + 1), f2 = f1 * (k + 2), f3 = f2 * (k + 3);  // (k+1)!, (k+2)!, (k+3)!
      a_[0][k] = k == 0 ? 1.0 : -q[k - 1] / fact;
      a_[1][k] = q[k] / fact;
      a_[2][k] = q[k + 1] / fact;
      a_[3][k] = q[k] / f1;
      a_[4][k] = q[k + 1] / f1;
      a_[5][k] = q[k] / f2;
      a_[6][k] = q[k + 1] / f2;
      a_[7][k] = -q[k] * (k + 1) / f3;
      a_[8][k] = -q[k + 1] * (k + 1) / f3;
    }
  }

  // In sub-blocks of 256 steps, whose nine accumulators (18 kB) stay in the L1 cache.
  void steps(const double* dt, std::size_t n, const Out& o) const {
    constexpr std::size_t sub = 256;
    for (std::size_t i0 = 0; i0 < n; i0 += sub) {
      const std::size_t len = std::min(sub, n - i0);
      steps_block(dt + i0, len, {o.p00 + i0, o.p01 + i0, o.p10 + i0, o.p11 + i0, o.g00 + i0, o.g01 + i0, o.g10 + i0,
                                 o.g11 + i0, o.g20 + i0, o.g21 + i0});
    }
  }
  // One of steps()'s sub-blocks (n <= 256): steps() is this on dt[0..256), dt[256..512), ...
  void steps_block(const double* dt, std::size_t n, const Out& o) const {
    // The series' order for the block's largest rho among the steps it serves.
    double hs = 0;
    bool any_closed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const double h = wn_ * dt[i];
      if (r_ * h <= 2) hs = std::max(hs, h);
      else any_closed = true;
    }
    const int K = order(hs);
    // Horner on local arrays (no aliasing: the loop over the steps vectorizes), for G0, G1, G2 only:
    // Phi follows from G0 = A^{-1} (Phi - I) B, i.e. Phi B = B + A G0 and Phi = [[P, Q], [-Q, P - 2 xi Q]]:
    //   Phi01 = G0[1],  Phi11 = 1 - G0[0] - 2 xi G0[1],  Phi00 = Phi11 + 2 xi Phi01 = 1 - G0[0]
    // (no cancellation beyond the rounding of 1).
    double* const out[10] = {o.p00, o.p01, o.p10, o.p11, o.g00, o.g01, o.g10, o.g11, o.g20, o.g21};
    series_block(a_.data() + 3, K, wn_, xi_, dt, n, out);
    const double wn = wn_;
    if (any_closed)
      for (std::size_t i = 0; i < n; ++i)
        if (r_ * wn * dt[i] > 2) closed_form(wn * dt[i], o, i);
  }
  double spectral_radius() const { return r_; }

 private:
  // The smallest K with max(1, h) e^rho rho^K / K! <= 1e-17 (rho = r h <= 2), at most kmax.
  int order(double h) const {
    const double rho = r_ * h;
    double term = std::max(1.0, h) * std::exp(rho);
    for (int K = 1; K <= kmax; ++K) {
      term *= rho / K;
      if (term <= 1e-17) return K;
    }
    return kmax;
  }
  void closed_form(double h, const Out& o, std::size_t i) const {
    const double xi = xi_;
    double EC, ES;  // e^{-xi h} C, e^{-xi h} S
    if (xi < 1) {
      const double w = std::sqrt((1 - xi) * (1 + xi)), E = std::exp(-xi * h);
      EC = E * std::cos(w * h);
      ES = E * std::sin(w * h) / w;
    } else if (xi == 1) {
      const double E = std::exp(-h);
      EC = E;
      ES = E * h;
    } else {
      const double b = std::sqrt((xi - 1) * (xi + 1));
      if (b * h < 20) {  // sinh(b h)/b has no cancellation as b -> 0 (xi -> 1)
        const double E = std::exp(-xi * h);
        EC = E * std::cosh(b * h);
        ES = E * std::sinh(b * h) / b;
      } else {  // large b h: the exponentials, which do not overflow (and do not cancel there)
        const double ep = std::exp(-h / (xi + b)), em = std::exp(-(xi + b) * h);
        EC = 0.5 * (ep + em);
        ES = 0.5 * (ep - em) / b;
      }
    }
    const double P00 = EC + xi * ES, P01 = ES, P11 = EC - xi * ES;
    const auto ainv = [xi](double a, double b) { return std::array<double, 2>{-2 * xi * a - b, a}; };
    const auto G0 = ainv(P01, P11 - 1);
    const auto G1 = ainv(G0[0] / h, G0[1] / h - 1);
    const auto G2s = ainv(2 * G1[0] / h, 2 * G1[1] / h - 1);
    const double wn = wn_;
    o.p00[i] = P00;
    o.p01[i] = P01 / wn;
    o.p10[i] = -P01 * wn;
    o.p11[i] = P11;
    o.g00[i] = G0[0];
    o.g01[i] = G0[1] * wn;
    o.g10[i] = G1[0];
    o.g11[i] = G1[1] * wn;
    o.g20[i] = G2s[0] - G1[0];
    o.g21[i] = (G2s[1] - G1[1]) * wn;
  }
  double wn_, xi_, r_ = 1;
  std::array<std::array<double, kmax + 1>, 9> a_{};
  static_assert(kmax + 1 == 41, "series_block takes rows of 41 terms");
};

// ---- Cruise steps (SimulationOptions::constant_velocity_shortcut; docs/stepped_threads.md) ----
//
// Where the motion runs at constant velocity over uniformly spaced samples every step has nearly the
// same dt (the samples' positions are rounded: x_i = i 1e-6 parsed from text varies its spacing by
// ~2e-10). The coefficients C(dt) (phi, gamma0, gamma1, gamma2, as QuadraticHold gives them) of a
// sub-block of such steps are then linearized about one key dt_q (the sub-block's first dt rounded
// to 29 fraction bits), for every step with |dt - dt_q| <= 2^-29 dt_q:
//   C(dt) = C(dt_q) + (dt - dt_q) C'(dt_q),
// C(dt_q) by QuadraticHold (a sub-block of that one step: its series order is dt_q's own) and the
// derivative in closed form, in the unscaled state x = [z_m, dz_m/dt] with A = [[0, 1], [-w_n^2,
// -2 xi w_n]], B = [0, w_n^2]:
//   gamma0 = int_0^dt e^{A s} B ds                                  -> gamma0' = B + A gamma0 (= phi B)
//   gamma1 = F1/dt,  F1 = int_0^dt e^{A (dt - s)} B s ds,  F1' = B dt + A F1
//                                                                   -> gamma1' = B + A gamma1 - gamma1/dt
//   gamma2 = F2/dt^2 - gamma1,  F2 = int_0^dt e^{A (dt - s)} B s^2 ds,  F2' = B dt^2 + A F2
//                                                                   -> gamma2' = A gamma2 - (2 gamma2 + gamma1)/dt
//   phi' = A phi.
// The remainder is (dt - dt_q)^2/2 C''(dt*), C'' = O(|A|^2) C relative to each coefficient's scale,
// i.e. below 2^-59 rho^2 <= 2^-57 (rho = r w_n dt <= 2, where only this is used): far below the
// rounding of the series itself (~1e-16), so the values agree with QuadraticHold's to rounding. The
// sub-blocks are fixed by the run (256 steps at a time from its first), so the values depend on the
// steps alone (not on block_samples, the thread or the memo of keys below).
class CruiseCoefficients {
 public:
  CruiseCoefficients(const QuadraticHold& qh, double wn, double xi) : qh_(qh), wn_(wn), xi_(xi) {}
  // The coefficients of the sub-block dt[0..n) (n <= 256) into o, linearized about one key dt_q, that
  // of the sub-block's first step; false (o untouched) when a step is not within 2^-29 dt_q of it or
  // has rho > 2 (the caller then uses QuadraticHold on the sub-block). The sub-blocks are the run's
  // steps 256 at a time from the first, whatever thread prepares them or block_samples: the values
  // depend on the steps alone. From step `from` on (0 or 1) it writes
  // w = gamma0 u_{k-1} + gamma1 (u_k - u_{k-1}) + gamma2 q into o.g00, o.g01 instead of gamma0 (and no
  // gamma1, gamma2), as SteppedInput::forced_terms would from the stored values (the same operations in
  // the same order: the same doubles); u, um: the sub-block's inputs and midpoints, u[-1] readable for
  // every step from `from` on.
  bool steps_block(const double* dt, std::size_t n, const QuadraticHold::Out& o, const double* u, const double* um,
                   std::size_t from) {
    if (n == 0) return true;
    const double rmax = 2 / (qh_.spectral_radius() * wn_);  // rho <= 2 <=> dt <= rmax
    if (!(dt[0] > 0 && dt[0] <= rmax)) return false;
    const std::uint64_t key = key_of(dt[0]);
    const double dq = std::bit_cast<double>(key << 23), tol = std::ldexp(dq, -29);
    bool ok = true;
    for (std::size_t i = 0; i < n; ++i) ok &= std::fabs(dt[i] - dq) <= tol && dt[i] <= rmax;
    if (!ok) return false;
    const Entry& e = entry(key);
    double c[10], dd[10];
    for (int m = 0; m < 10; ++m) c[m] = e.c[m], dd[m] = e.d[m];
    for (std::size_t i = 0; i < from; ++i) {
      const double d = dt[i] - dq;  // exact (Sterbenz: dt_q / 2 <= dt <= 2 dt_q)
      o.p00[i] = c[0] + d * dd[0];
      o.p01[i] = c[1] + d * dd[1];
      o.p10[i] = c[2] + d * dd[2];
      o.p11[i] = c[3] + d * dd[3];
      o.g00[i] = c[4] + d * dd[4];
      o.g01[i] = c[5] + d * dd[5];
      o.g10[i] = c[6] + d * dd[6];
      o.g11[i] = c[7] + d * dd[7];
      o.g20[i] = c[8] + d * dd[8];
      o.g21[i] = c[9] + d * dd[9];
    }
    double *__restrict p00 = o.p00, *__restrict p01 = o.p01, *__restrict p10 = o.p10, *__restrict p11 = o.p11,
           *__restrict w0 = o.g00, *__restrict w1 = o.g01;
    for (std::size_t i = from; i < n; ++i) {
      const double d = dt[i] - dq;
      p00[i] = c[0] + d * dd[0];
      p01[i] = c[1] + d * dd[1];
      p10[i] = c[2] + d * dd[2];
      p11[i] = c[3] + d * dd[3];
      const double g00 = c[4] + d * dd[4], g01 = c[5] + d * dd[5], g10 = c[6] + d * dd[6], g11 = c[7] + d * dd[7],
                   g20 = c[8] + d * dd[8], g21 = c[9] + d * dd[9];
      const double ua = u[i - 1], du = u[i] - ua, q = 2 * (ua + u[i]) - 4 * um[i];
      w0[i] = g00 * ua + g10 * du + g20 * q;
      w1[i] = g01 * ua + g11 * du + g21 * q;
    }
    return true;
  }

 private:
  struct Entry {
    std::uint64_t key = 0;
    double dtq = 0;
    double c[10] = {}, d[10] = {};
  };
  // dt (> 0, finite) rounded to 29 fraction bits, as the bits' top 41 (round half up in magnitude).
  static std::uint64_t key_of(double dt) { return (std::bit_cast<std::uint64_t>(dt) + (std::uint64_t{1} << 22)) >> 23; }
  const Entry& entry(std::uint64_t key) {
    for (std::size_t j = 0; j < used_; ++j)
      if (memo_[j].key == key) return memo_[j];
    Entry& e = memo_[used_ < memo_.size() ? used_++ : (next_++ % memo_.size())];
    e.key = key;
    e.dtq = std::bit_cast<double>(key << 23);
    double* c = e.c;
    qh_.steps_block(&e.dtq, 1, {c, c + 1, c + 2, c + 3, c + 4, c + 5, c + 6, c + 7, c + 8, c + 9});
    const double w2 = wn_ * wn_, c2 = 2 * xi_ * wn_, inv = 1 / e.dtq;
    const double p00 = c[0], p01 = c[1], p10 = c[2], p11 = c[3], g00 = c[4], g01 = c[5], g10 = c[6], g11 = c[7],
                 g20 = c[8], g21 = c[9];
    double* d = e.d;
    d[0] = p10;  // A phi, column by column
    d[2] = -w2 * p00 - c2 * p10;
    d[1] = p11;
    d[3] = -w2 * p01 - c2 * p11;
    d[4] = g01;  // B + A gamma0
    d[5] = w2 * (1 - g00) - c2 * g01;
    d[6] = g11 - g10 * inv;  // B + A gamma1 - gamma1/dt
    d[7] = w2 * (1 - g10) - c2 * g11 - g11 * inv;
    d[8] = g21 - (2 * g20 + g10) * inv;  // A gamma2 - (2 gamma2 + gamma1)/dt
    d[9] = -w2 * g20 - c2 * g21 - (2 * g21 + g11) * inv;
    return e;
  }
  const QuadraticHold& qh_;
  double wn_, xi_;
  std::array<Entry, 16> memo_{};
  std::size_t used_ = 0, next_ = 0;
};

}  // namespace

QuadraticHoldStep discretize_quadratic_hold(const Probe& p, double dt) {
  validate(p);
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError("time_step_s", format_value(dt), "must be a finite time > 0");
  const QuadraticHold qh(p.natural_frequency_rad_s, p.damping_ratio);
  double v[10];
  qh.steps(&dt, 1, {v, v + 1, v + 2, v + 3, v + 4, v + 5, v + 6, v + 7, v + 8, v + 9});
  QuadraticHoldStep s;
  s.phi << v[0], v[1], v[2], v[3];
  s.gamma0 << v[4], v[5];
  s.gamma1 << v[6], v[7];
  s.gamma2 << v[8], v[9];
  s.time_step_s = dt;
  return s;
}

void filter_foh(const DiscreteSystem& sys, std::span<const double> input, std::span<double> output,
                unsigned threads) {
  if (output.size() != input.size())
    throw InputError("output", std::to_string(output.size()), "must have the size of the input");
  // The chunked recurrence (detail/foh_chunked.hpp) with simulate()'s chunks, so that the two agree
  // to the bit; it reads a group's inputs before writing its outputs, so output may alias input.
  detail::chunked_filter(sys, input, output, detail::ChunkedFoh::default_chunk, threads);
}

std::vector<double> filter_foh(const DiscreteSystem& sys, std::span<const double> input, unsigned threads) {
  // A large output buffer gets huge pages before its first touch (detail/huge_pages.hpp).
  std::vector<double> out;
  detail::resize_with_huge_pages(out, input.size());
  filter_foh(sys, input, out, threads);
  return out;
}

double choose_time_step(const Probe& p, const Surface& s, const Motion& m) {
  validate(p);
  const double tn = 2 * std::numbers::pi / p.natural_frequency_rad_s;
  double dt = tn / 100;
  const double feature = s.shortest_feature();
  const double vmax = m.max_velocity();
  if (std::isfinite(feature) && vmax > 0) {
    // Analytic content: 100 steps per shortest period (the sampled maximum of a sine then lies
    // within 5e-4 of the true one). A sampled profile is linear between its samples, so one step per
    // sample interval resolves it (exact at uniform velocity when aligned).
    const double per = s.sampled() ? 1.0 : 100.0;
    dt = std::min(dt, feature / vmax / per);
  }
  return dt;
}

namespace {
// The x range [from, to] [m] common to the sampled components of a surface (the whole line if none).
std::pair<double, double> sampled_range(const Surface& s) {
  if (const SampledProfile* p = s.sampled()) return {p->x.front(), p->x.back()};
  std::pair<double, double> r{-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const auto parts = s.components();
  if (parts.size() > 1)
    for (const auto& c : parts) {
      const auto [a, b] = sampled_range(c);
      r = {std::max(r.first, a), std::min(r.second, b)};
    }
  return r;
}
}  // namespace

namespace {

// Step 1: the time grid. The scan runs for the given duration, else until x reaches the length (the
// given one, else the surface's); the step is the given one, else choose_time_step's, then shrunk so
// that n - 1 whole steps cover the duration exactly.
struct TimeGrid {
  double length = 0;    // [m]
  double duration = 0;  // [s]
  double dt = 0;        // [s]
  std::size_t n = 0;    // samples
};
TimeGrid time_grid(const Probe& p, const Surface& s, const Motion& m, const SimulationOptions& opt) {
  if (opt.length_m && !(*opt.length_m > 0 && std::isfinite(*opt.length_m)))
    throw InputError("SimulationOptions.length_m", format_value(*opt.length_m), "must be a finite length > 0");
  TimeGrid g;
  g.length = opt.length_m.value_or(s.length());
  if (opt.duration_s && !(*opt.duration_s > 0 && std::isfinite(*opt.duration_s)))
    throw InputError("SimulationOptions.duration_s", format_value(*opt.duration_s), "must be a finite time > 0");
  g.duration = opt.duration_s.value_or(0);
  if (!opt.duration_s) {
    if (!(g.length > 0))
      throw InputError("SimulationOptions.length_m", "0",
                       "is required: the surface has no natural length; give SimulationOptions.length_m (e.g. 10mm)");
    g.duration = m.time_at(g.length);
    if (!std::isfinite(g.duration))
      throw InputError("motion", m.description(),
                       fmt::format("never reaches the scan length {}", format_quantity(g.length, Quantity::length)));
  }
  if (opt.time_step_s && !(*opt.time_step_s > 0 && std::isfinite(*opt.time_step_s)))
    throw InputError("SimulationOptions.time_step_s", format_value(*opt.time_step_s), "must be a finite time > 0");
  g.dt = opt.time_step_s ? *opt.time_step_s : choose_time_step(p, s, m);
  const double steps = std::ceil(g.duration / g.dt - 1e-9);
  // Only a kept series is held in memory: 7 or 8 columns (t, x, v, a, z, z_m, e, e_local) of doubles.
  // A summary-only run holds a few blocks, whatever its length.
  if (opt.keep_series) {
    constexpr double series_bytes_per_sample = 8 * sizeof(double);
    const double needed = (steps + 1) * series_bytes_per_sample;
    const std::string hint = "or SimulationOptions.keep_series = false (the summary alone streams in constant memory)";
    if (steps + 1 > static_cast<double>(opt.max_samples))
      throw InputError("SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                       fmt::format("gives {:.3g} samples over {}, more than the limit {} of a kept series (it would need "
                                   "about {} of memory): use a larger SimulationOptions.time_step_s, a shorter "
                                   "SimulationOptions.length_m, {}",
                                   steps + 1, format_quantity(g.duration, Quantity::time), opt.max_samples,
                                   format_bytes(needed), hint));
    const double max_samples_in_memory = opt.limits.max_memory_bytes / series_bytes_per_sample;
    require_memory(needed, opt.limits, "SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                   fmt::format("a series of {:.3g} samples over {}", steps + 1, format_quantity(g.duration, Quantity::time)),
                   fmt::format("give a SimulationOptions.time_step_s of at least {}, a shorter SimulationOptions.length_m, {}",
                               format_quantity(g.duration / std::max(1.0, max_samples_in_memory - 1), Quantity::time),
                               hint));
  }
  // Every run is bounded in time: its steps are model evaluations (WorkLimits.max_evaluations, about
  // a minute), kept or not.
  require_evaluations(steps + 1, opt.limits, "SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                      fmt::format("simulation steps over {}", format_quantity(g.duration, Quantity::time)),
                      "use a larger SimulationOptions.time_step_s or a shorter SimulationOptions.length_m");
  if (!(steps + 1 < 9e15))  // the sample index stays an exact integer in a double
    throw InputError("SimulationOptions.time_step_s", format_quantity(g.dt, Quantity::time),
                     fmt::format("gives {:.3g} samples over {}: use a larger SimulationOptions.time_step_s", steps + 1,
                                 format_quantity(g.duration, Quantity::time)));
  g.n = static_cast<std::size_t>(std::max(1.0, steps)) + 1;
  if (g.duration > 0) g.dt = g.duration / static_cast<double>(g.n - 1);
  return g;
}

// Step 2: the derivatives of the local estimate: the surface's own, or for sampled data those of its
// Gaussian mean line (the same smoothing the planner applies); without one, no estimate. Records in
// r which derivatives were used, or why there is no estimate.
struct LocalSetup {
  bool on = false;
  Surface deriv;  // the surface whose slope and curvature the estimate uses
  double from = -std::numeric_limits<double>::infinity(), to = std::numeric_limits<double>::infinity();  // [m]
};
LocalSetup local_setup(const Surface& s, const SimulationOptions& opt, SimulationResult& r) {
  LocalSetup ls{opt.local_estimate, s};
  if (!ls.on) return ls;
  if (opt.local_cutoff_m && !(*opt.local_cutoff_m >= 0 && std::isfinite(*opt.local_cutoff_m)))
    throw InputError("SimulationOptions.local_cutoff_m", format_value(*opt.local_cutoff_m),
                     "must be a finite length >= 0 (0 for none; not given for the default)");
  r.local_derivatives = "the surface's analytic slope and curvature";
  if (has_sampled_component(s)) {
    // The filter's default cutoff, the planner's default_plan_cutoff_m (plan.hpp is a layer above this
    // one; test_simulate.cpp holds the two equal).
    const double cutoff = opt.local_cutoff_m.value_or(GaussianFilterOptions{}.cutoff_m);
    const auto [from, to] = sampled_range(s);
    const double span = to - from;
    if (cutoff == 0) {
      ls.on = false;
      r.local_derivatives = "none: a sampled profile's slope and curvature need a smoothing cutoff (the raw "
                            "samples' differences are dominated by their noise and steps); give one, e.g. 0.25 mm";
    } else if (cutoff > span && !opt.local_cutoff_m) {
      ls.on = false;
      r.local_derivatives = fmt::format("none: the profile ({}) is shorter than the default cutoff {} of the "
                                        "mean line its slope and curvature would come from; give a shorter cutoff",
                                        format_quantity(span, Quantity::length), format_quantity(cutoff, Quantity::length));
    } else {
      ls.deriv = mean_line_surface(s, cutoff);
      r.local_cutoff_m = cutoff;
      // Within the kernel's reach (truncation x cutoff) of an end the filter's weights are cut and
      // renormalised: the mean line keeps the local mean there, not the slope and curvature (on a
      // 40 um / 4 mm waviness at 30 mm/s its e_local was 0.5 um off within 0.2 mm of the ends, against
      // 0.34 um of signal). The maximum is taken where the kernel is whole.
      const double reach = GaussianFilterOptions{}.truncation * cutoff;
      ls.from = from + reach;
      ls.to = to - reach;
      r.local_derivatives = fmt::format("the slope and curvature of the ISO 16610-21 Gaussian mean line at cutoff {} "
                                        "(three-point differences; wavelengths below the cutoff are not in the "
                                        "estimate); its maximum is taken over x = {} .. {}, where the filter's kernel "
                                        "is not cut by the profile's ends",
                                        format_quantity(cutoff, Quantity::length), format_quantity(ls.from, Quantity::length),
                                        format_quantity(ls.to, Quantity::length));
      if (!(ls.to > ls.from)) {
        ls.on = false;
        r.local_cutoff_m = 0;
        r.local_derivatives = fmt::format("none: the profile ({}) is shorter than twice the cutoff {}, so its mean "
                                          "line is cut by the ends everywhere; give a shorter cutoff",
                                          format_quantity(span, Quantity::length), format_quantity(cutoff, Quantity::length));
      }
    }
  }
  r.local_estimate_computed = ls.on;
  return ls;
}

}  // namespace

namespace {

// Step 4 (with SimulationOptions::peak_spacing_m): the indicated height of every complete period,
// found while the samples stream by, with the values of analysis.cpp period_peaks on the kept
// series to the bit. Period k (a = (k-1) l, b = k l) takes the samples from the first with x >= a
// up to the last before the first with x > b; x does not decrease, so a sample at x = b belongs to
// periods k and k + 1: two periods are open at once (`cur`, k, and `nxt`, k + 1). Each remembers its
// largest z_m (the first of equals) with the samples on either side of it, for the parabola.
class PeakStream {
 public:
  PeakStream(const Motion& m, double spacing, double x_end)
      : m_(m), l_(spacing), complete_(static_cast<int>(std::floor(x_end / spacing * (1 + 1e-12)))) {}

  // Sample j (in order, from 0): position x [m], indicated height zm [m], time t [s].
  void add(std::size_t j, double x, double zm, double t) {
    for (Candidate* c : {&cur_, &nxt_})
      if (c->want_next && j == c->j + 1) {
        c->next = {x, zm, t};
        c->has_next = true;
        c->want_next = false;
      }
    while (k_ <= complete_ && x > b(k_)) {  // period k is over (or had no samples)
      close(cur_, k_);
      cur_ = nxt_;
      nxt_ = {};
      ++k_;
    }
    if (k_ <= complete_) {
      if (x >= a(k_)) feed(cur_, j, x, zm, t);
      if (k_ + 1 <= complete_ && x >= a(k_ + 1)) feed(nxt_, j, x, zm, t);
    }
    prev_ = {x, zm, t};
    have_prev_ = true;
  }

  // Samples j0 .. j0 + count - 1. Fast path: a run of samples strictly inside the open period
  // (a <= x < b, so in no other period) with no neighbour pending is only a running maximum.
  void add_block(std::size_t j0, const double* x, const double* zm, const double* t, std::size_t count) {
    std::size_t q = 0;
    while (q < count) {
      if (k_ <= complete_ && !cur_.want_next && !nxt_.want_next && x[q] >= a(k_) && x[q] < b(k_)) {
        const double bk = b(k_);
        double best = cur_.best;
        std::size_t e = q, qb = count;
        for (; e < count && x[e] < bk; ++e)  // x does not decrease: every x[e] >= a
          if (zm[e] > best) {
            best = zm[e];
            qb = e;
          }
        if (qb < count) {
          cur_.best = best;
          cur_.j = j0 + qb;
          cur_.at = {x[qb], zm[qb], t[qb]};
          cur_.has_prev = qb > 0 || have_prev_;
          if (qb > 0) cur_.prev = {x[qb - 1], zm[qb - 1], t[qb - 1]};
          else cur_.prev = prev_;
          cur_.has_next = qb + 1 < e;
          cur_.want_next = !cur_.has_next;
          if (cur_.has_next) cur_.next = {x[qb + 1], zm[qb + 1], t[qb + 1]};
        }
        prev_ = {x[e - 1], zm[e - 1], t[e - 1]};
        have_prev_ = true;
        q = e;
        continue;
      }
      add(j0 + q, x[q], zm[q], t[q]);
      ++q;
    }
  }

  std::vector<PeakHeight> finish() {
    if (k_ <= complete_) close(cur_, k_);
    if (k_ + 1 <= complete_) close(nxt_, k_ + 1);
    return std::move(out_);
  }

 private:
  struct Sample {
    double x = 0, zm = 0, t = 0;
  };
  struct Candidate {
    double best = -std::numeric_limits<double>::infinity();
    std::size_t j = 0;
    Sample at, prev, next;
    bool has_prev = false, has_next = false, want_next = false;
  };
  double a(int k) const { return (k - 1) * l_; }
  double b(int k) const { return k * l_; }
  void feed(Candidate& c, std::size_t j, double x, double zm, double t) {
    if (zm > c.best) {
      c.best = zm;
      c.j = j;
      c.at = {x, zm, t};
      c.prev = prev_;
      c.has_prev = have_prev_;
      c.has_next = false;
      c.want_next = true;
    }
  }
  // As period_peaks: the sampled maximum, refined by the parabola through its neighbours when both
  // lie in the period.
  void close(const Candidate& c, int k) {
    if (!(c.best > -std::numeric_limits<double>::infinity())) return;
    PeakHeight best{k, c.at.x, m_.velocity(c.at.t), c.at.zm};
    if (c.has_prev && c.has_next && c.prev.x >= a(k) && c.next.x <= b(k)) {
      const double ym = c.prev.zm, y0 = c.at.zm, yp = c.next.zm;
      const double den = ym - 2 * y0 + yp;
      if (den < 0) {
        const double delta = 0.5 * (ym - yp) / den;
        best.indicated_height_m = y0 - 0.25 * (ym - yp) * delta;
        const Sample& side = delta < 0 ? c.prev : c.next;
        const double f = std::fabs(delta);
        best.position_m = c.at.x + f * (side.x - c.at.x);
        const double v0 = best.velocity_m_s;
        best.velocity_m_s = v0 + f * (m_.velocity(side.t) - v0);
      }
    }
    if (std::isfinite(best.indicated_height_m)) out_.push_back(best);
  }

  const Motion& m_;
  double l_;
  int complete_;
  int k_ = 1;
  Candidate cur_, nxt_;
  Sample prev_;
  bool have_prev_ = false;
  std::vector<PeakHeight> out_;
};

}  // namespace

namespace {

// Step (d) of a group: a block at a time, v and a, the local estimate, the peaks, the caller's
// blocks and the kept series, for the group's samples s0 .. s0 + len - 1 (t, x, z, z_m, e in the
// group's buffers). The same for uniform steps and steps at the samples.
class GroupObserver {
 public:
  GroupObserver(const Motion& m, const LocalSetup& ls, const LocalModel& lm, const SimulationOptions& opt,
                std::optional<PeakStream>& peaks, SimulationSeries& S, std::size_t block)
      : m_(m), ls_(ls), lm_(lm), opt_(opt), peaks_(peaks), S_(S), B_(block),
        local_(ls.on), keep_(opt.keep_series), observed_(static_cast<bool>(opt.on_block)) {
    if (keep_ || local_ || observed_) vb_.resize(B_), ab_.resize(B_);
    if (local_) sb_.resize(B_), cb_.resize(B_), lb_.resize(B_);
  }
  bool wanted() const { return keep_ || local_ || peaks_ || observed_; }
  // Whether group() needs the velocities at the samples (which a caller may compute beforehand).
  bool wants_velocities() const { return keep_ || local_ || observed_; }
  // append: the kept series grows with the group (steps at the samples, whose count is not known in
  // advance); else it was sized for the run. vg: the velocities at the group's times, m.velocities(tb)
  // computed by the caller (steps at the samples: on the thread that prepares the group), or null.
  void group(std::size_t s0, std::size_t len, const double* tb, const double* xb, const double* ub, const double* zb,
             const double* eb, bool append, const double* vg = nullptr) {
    if (!wanted()) return;
    for (std::size_t o = 0; o < len; o += B_) {
      const std::size_t bl = std::min(B_, len - o);
      const std::span<const double> tt(tb + o, bl), xx(xb + o, bl);
      const std::span<double> aa(ab_.data(), keep_ || local_ ? bl : 0);
      const double* vp = vg ? vg + o : vb_.data();
      if (!vg) m_.velocities(tt.first(wants_velocities() ? bl : 0), {vb_.data(), wants_velocities() ? bl : 0});
      const std::span<const double> vv(vp, wants_velocities() ? bl : 0);
      m_.accelerations(tt.first(aa.size()), aa);
      if (local_) {
        // e ~ -tau z' v - (1 - 4 xi^2)(z'' v^2 + z' a)/w_n^2 at the tip's position (deviation.hpp
        // local_deviation, the same products), with the derivatives a block at a time.
        ls_.deriv.slopes(xx, {sb_.data(), bl});
        ls_.deriv.curvatures(xx, {cb_.data(), bl});
        for (std::size_t q = 0; q < bl; ++q) {
          const double zdot = sb_[q] * vv[q], zddot = cb_[q] * vv[q] * vv[q] + sb_[q] * aa[q];
          lb_[q] = -lm_.tau_s * zdot - lm_.k_s2 * zddot;
        }
        for (std::size_t q = 0; q < bl; ++q)
          if (std::fabs(lb_[q]) > max_local && xx[q] >= ls_.from && xx[q] <= ls_.to) {
            max_local = std::fabs(lb_[q]);
            max_local_pos = xx[q];
          }
      }
      if (peaks_) peaks_->add_block(s0 + o, xx.data(), zb + o, tt.data(), bl);
      if (observed_)
        opt_.on_block(SimulationBlock{s0 + o, tt, xx, {vp, bl}, {ub + o, bl}, {zb + o, bl}, {eb + o, bl}});
      if (keep_) {
        const auto put = [&](std::vector<double>& col, const double* from) {
          if (append) col.insert(col.end(), from, from + bl);
          else std::copy(from, from + bl, col.begin() + static_cast<std::ptrdiff_t>(s0 + o));
        };
        put(S_.t, tb + o);
        put(S_.x, xb + o);
        put(S_.v, vp);
        put(S_.a, ab_.data());
        put(S_.z, ub + o);
        put(S_.z_m, zb + o);
        put(S_.e, eb + o);
        if (local_) put(S_.e_local, lb_.data());
      }
    }
  }
  double max_local = -1, max_local_pos = 0;

 private:
  const Motion& m_;
  const LocalSetup& ls_;
  const LocalModel& lm_;
  const SimulationOptions& opt_;
  std::optional<PeakStream>& peaks_;
  SimulationSeries& S_;
  std::size_t B_;
  bool local_, keep_, observed_;
  std::vector<double> vb_, ab_, sb_, cb_, lb_;  // one block: v, a, z', z'', e_local
};

// The times of steps at the samples (SimulationOptions::step_at_samples), in order: t = 0, then the
// breakpoints, the times the motion crosses the samples x_i > x_0 (found a chunk at a time by
// Motion::times_at, one walk of a table's knots) merged with the motion's own knots
// (Motion::knot_times, where the acceleration jumps), up to t_end, which ends the run; each interval
// between breakpoints cut into the fewest equal steps of at most `cap`. Between two breakpoints a
// sampled profile is linear in x and a table's x quadratic in t, so the input is quadratic in t.
class BreakpointSteps {
 public:
  static constexpr std::size_t no_sample = std::numeric_limits<std::size_t>::max();
  BreakpointSteps(const SampledProfile* sp, const Motion& m, double x0, double t_end, double cap)
      : sp_(sp), m_(m), kt_(m.knot_times()), x0_(x0), t_end_(t_end), cap_(cap) {}
  // Writes up to `count` next times into out and, for each, its anchor: the index of the last sample
  // the motion crossed at or before it into anchor (no_sample before the first; t = 0 is sample 0
  // when the profile starts at x0) and that crossing's time into anchor_t (equal to the time itself
  // exactly when the time is that crossing); returns how many (0: the run is over).
  std::size_t next(double* out, std::size_t* anchor, double* anchor_t, std::size_t count) {
    std::size_t c = 0;
    if (!started_ && count > 0) {
      if (sp_ && !sp_->x.empty() && sp_->x.front() == x0_) anchor_ = 0, anchor_t_ = 0;
      anchor[c] = anchor_;
      anchor_t[c] = anchor_t_;
      out[c++] = 0.0;
      started_ = true;
    }
    // The piece's state in locals (the stores to out do not alias them), written back at the end.
    double ta = ta_, tb = tb_;
    std::size_t j = j_, parts = parts_;
    const double t_end = t_end_, cap = cap_;
    while (c < count) {
      if (j < parts) {
        ++j;
        if (j == parts && tb_sample_ != no_sample) anchor_ = tb_sample_, anchor_t_ = tb;
        anchor[c] = anchor_;
        anchor_t[c] = anchor_t_;
        out[c++] = j == parts ? tb : ta + (tb - ta) * static_cast<double>(j) / static_cast<double>(parts);
        continue;
      }
      if (tb >= t_end) break;
      ta = tb;
      ta_ = ta;  // next_break's lower bound
      tb = next_break();
      // max(1, ceil((tb - ta) / cap (1 - 1e-12))), which is 1 for tb - ta <= cap / 2: the common piece
      // (a step between two crossings), taken without the division and the ceil (a library call on
      // baseline x86-64)
      if (tb - ta <= 0.5 * cap) {
        parts = 1;
      } else {
        const double pieces = (tb - ta) / cap * (1 - 1e-12);
        parts = pieces <= 1 ? 1 : static_cast<std::size_t>(std::max(1.0, std::ceil(pieces)));
      }
      j = 0;
    }
    ta_ = ta;
    tb_ = tb;
    j_ = j;
    parts_ = parts;
    return c;
  }

 private:
  // The next breakpoint after ta: the earlier of the next crossing and the next knot, or t_end (and
  // tb_sample_, the sample crossed then, or no_sample).
  double next_break() {
    std::size_t sample = no_sample;
    const double tc = next_crossing(sample), tk = next_knot();
    tb_sample_ = tc <= tk ? sample : no_sample;
    if (tb_sample_ != no_sample) ++pos_;  // consumed (the next call would skip it: not after ta)
    return std::min(tc, tk);
  }
  // The next crossing time after ta (not consumed) and its sample, or t_end (sample untouched).
  double next_crossing(std::size_t& sample) {
    for (;;) {
      if (pos_ == len_ && !refill()) return t_end_;
      const double t = bt_[pos_];
      if (!(t < t_end_)) {
        exhausted_ = true;
        return t_end_;
      }
      if (t > ta_) {
        sample = i_ - len_ + pos_;
        return t;
      }
      ++pos_;
    }
  }
  double next_knot() {
    const auto kt = kt_;
    while (kpos_ < kt.size() && !(kt[kpos_] > ta_)) ++kpos_;
    return kpos_ < kt.size() && kt[kpos_] < t_end_ ? kt[kpos_] : t_end_;
  }
  bool refill() {
    if (exhausted_ || !sp_ || i_ >= sp_->x.size()) return false;
    const std::size_t c = std::min(bx_.size(), sp_->x.size() - i_);
    for (std::size_t q = 0; q < c; ++q) bx_[q] = sp_->x[i_ + q] - x0_;
    m_.times_at({bx_.data(), c}, {bt_.data(), c});
    i_ += c;
    pos_ = 0;
    len_ = c;
    return true;
  }
  const SampledProfile* sp_;
  const Motion& m_;
  std::span<const double> kt_;  // the motion's knot times (its own storage: the motion outlives the run)
  double x0_, t_end_, cap_;
  std::array<double, 1024> bx_{}, bt_{};
  std::size_t i_ = 0, pos_ = 0, len_ = 0, kpos_ = 0;
  bool exhausted_ = false, started_ = false;
  double ta_ = 0, tb_ = 0;
  std::size_t parts_ = 0, j_ = 0, tb_sample_ = no_sample;
  std::size_t anchor_ = no_sample;  // the last sample crossed, and when
  double anchor_t_ = -std::numeric_limits<double>::infinity();
};

// Step 1 for steps at the samples: the duration (as time_grid), the cap on a step, and an upper bound
// on the number of steps for the run's limits.
struct SteppedGrid {
  double length = 0, duration = 0, cap = 0;
  double samples_bound = 0;
};
SteppedGrid stepped_grid(const Probe& p, const Surface& s, const Motion& m, const SimulationOptions& opt) {
  SimulationOptions probe_opt = opt;  // time_grid's checks of the length and duration, at one step
  probe_opt.keep_series = false;
  probe_opt.time_step_s.reset();
  probe_opt.limits.max_evaluations = std::numeric_limits<double>::infinity();
  const SampledProfile* sp = s.sampled();
  SteppedGrid g;
  {
    SimulationOptions o = probe_opt;
    o.time_step_s = std::numeric_limits<double>::max();  // one step: only the length and duration
    const TimeGrid tg = time_grid(p, s, m, o);
    g.length = tg.length;
    g.duration = tg.duration;
  }
  const double tn = 2 * std::numbers::pi / p.natural_frequency_rad_s;
  g.cap = opt.time_step_s ? *opt.time_step_s : sp ? tn / 100 : choose_time_step(p, s, m);
  if (opt.time_step_s && !(*opt.time_step_s > 0 && std::isfinite(*opt.time_step_s)))
    throw InputError("SimulationOptions.time_step_s", format_value(*opt.time_step_s), "must be a finite time > 0");
  double crossings = 0;
  if (sp) {
    const double xend = s.start() + g.length;
    crossings = static_cast<double>(std::upper_bound(sp->x.begin(), sp->x.end(), xend) - sp->x.begin());
  }
  g.samples_bound = crossings + std::ceil(g.duration / g.cap) + 2;
  if (opt.keep_series) {
    constexpr double series_bytes_per_sample = 8 * sizeof(double);
    const double needed = g.samples_bound * series_bytes_per_sample;
    if (g.samples_bound > static_cast<double>(opt.max_samples))
      throw InputError("SimulationOptions.time_step_s", format_quantity(g.cap, Quantity::time),
                       fmt::format("gives up to {:.3g} samples over {}, more than the limit {} of a kept series: use "
                                   "SimulationOptions.keep_series = false (the summary alone streams in constant memory)",
                                   g.samples_bound, format_quantity(g.duration, Quantity::time), opt.max_samples));
    require_memory(needed, opt.limits, "SimulationOptions.time_step_s", format_quantity(g.cap, Quantity::time),
                   fmt::format("a series of up to {:.3g} samples over {}", g.samples_bound,
                               format_quantity(g.duration, Quantity::time)),
                   "use SimulationOptions.keep_series = false or a shorter SimulationOptions.length_m");
  }
  require_evaluations(g.samples_bound, opt.limits, "SimulationOptions.time_step_s", format_quantity(g.cap, Quantity::time),
                      fmt::format("simulation steps over {}", format_quantity(g.duration, Quantity::time)),
                      "use a larger SimulationOptions.time_step_s or a shorter SimulationOptions.length_m");
  return g;
}

// Step 3 for steps at the samples, in two parts per group of steps:
//  the input side (SteppedInput::prepare), which depends on the group's times alone: the steps
//   h_k = t_k - t_{k-1}, the input at the times and at the midpoints of the steps (one block of
//   positions and heights, interleaved so that x does not decrease), the steps' coefficients
//   (QuadraticHold, a block at a time), the velocities the observer needs, and
//     w_k = gamma0_k u_{k-1} + gamma1_k (u_k - u_{k-1}) + gamma2_k q_k,  q_k = 2 (u_{k-1} + u_k) - 4 u(t_k - h_k/2)
//   for every step but the group's first (whose u_{k-1} is the previous group's last input);
//  the serial part (run_stepped's consume): that first w, the recurrence x_k = phi_k x_{k-1} + w_k, e,
//   the summary of e (its trapezoidal mean square over time, its largest magnitude, the first of
//   equals) and step (d), the observer.
// The times come from one BreakpointSteps in order (under a lock when several threads prepare). With
// SimulationOptions::threads > 1 the other threads prepare the next groups in a ring of buffers while
// this one runs the serial part (and prepares too when the next group is not ready): the same
// arithmetic on the same values in the same order as one thread, so the same result to the bit.
struct SteppedGroup {
  static constexpr std::size_t size = 2048;  // steps per group (a multiple of QuadraticHold's sub-block)
  std::size_t index = 0, len = 0;
  bool ready = false;
  double t_before = 0;  // the previous group's last time (the run's first group: its own first)
  double max_step = 0;  // the longest of its steps [s]
  std::size_t anchor_before = 0;  // the previous group's last time's anchor (BreakpointSteps::next)
  double anchor_t_before = 0;
  std::size_t cruise = 0, cached = 0;  // its cruise steps, and those with cached coefficients
  std::array<bool, size / 256> w_done{};  // per sub-block of 256: w formed with the cached coefficients
  std::vector<double> t, x, u, um, h, v;
  std::vector<std::size_t> anchor;   // each time's anchor (BreakpointSteps::next)
  std::vector<double> anchor_t;      // and its crossing time [s]
  std::vector<unsigned char> fast;   // a cruise step (SteppedInput::cruise_steps)
  std::vector<std::size_t> general;  // the indices of the other steps
  std::array<std::vector<double>, 10> c;  // phi, gamma0 (c[4], c[5]: w from the second step on), gamma1, gamma2
  explicit SteppedGroup(bool velocities)
      : t(size), x(size), u(size), um(size), h(size), v(velocities ? size : 0), anchor(size), anchor_t(size), fast(size),
        general(size) {
    for (auto& col : c) col.resize(size);
  }
};

class SteppedInput {
 public:
  SteppedInput(const Probe& p, const Surface& s, const Motion& m, const SteppedGrid& g, bool velocities, bool cruise)
      : s_(s), m_(m), sp_(s.sampled()), x0_(s.start()), wn_(p.natural_frequency_rad_s), xi_(p.damping_ratio),
        qh_(p.natural_frequency_rad_s, p.damping_ratio), steps_(s.sampled(), m, s.start(), g.duration, g.cap),
        velocities_(velocities) {
    if (cruise && sp_) runs_ = m.constant_velocity_runs();
  }
  bool velocities() const { return velocities_; }
  // The next group's times into g (the caller serializes this): false when the run is over.
  bool next_times(SteppedGroup& g) {
    g.len = steps_.next(g.t.data(), g.anchor.data(), g.anchor_t.data(), SteppedGroup::size);
    if (g.len == 0) return false;
    g.t_before = started_ ? last_t_ : g.t[0];
    g.anchor_before = started_ ? last_anchor_ : BreakpointSteps::no_sample;
    g.anchor_t_before = started_ ? last_anchor_t_ : 0;
    started_ = true;
    last_t_ = g.t[g.len - 1];
    last_anchor_ = g.anchor[g.len - 1];
    last_anchor_t_ = g.anchor_t[g.len - 1];
    return true;
  }
  // Everything else of the input side (any thread; scratch: 8 size doubles of its own), in steps:
  // the steps h_k and which are cruise steps, the input of the others (positions and heights at
  // their midpoints and ends), the coefficients, w.
  void prepare(SteppedGroup& g, std::vector<double>& scratch) const {
    step_lengths(g);
    const std::size_t general = cruise_steps(g);
    g.cruise = g.len - general;
    general_input(g, general, scratch);
    coefficients(g);
    forced_terms(g);
  }

 private:
  void step_lengths(SteppedGroup& g) const {
    const std::size_t len = g.len;
    const double* tb = g.t.data();
    double* dtb = g.h.data();
    dtb[0] = tb[0] - g.t_before;
    for (std::size_t i = 1; i < len; ++i) dtb[i] = tb[i] - tb[i - 1];
    // the longest, in four running maxima (exact in any order: the same value)
    double mx[4] = {0, 0, 0, 0};
    std::size_t i = 0;
    for (; i + 4 <= len; i += 4)
      for (std::size_t q = 0; q < 4; ++q) mx[q] = std::max(mx[q], dtb[i + q]);
    for (; i < len; ++i) mx[0] = std::max(mx[0], dtb[i]);
    g.max_step = std::max(std::max(mx[0], mx[1]), std::max(mx[2], mx[3]));
  }
  // Cruise steps (SimulationOptions::constant_velocity_shortcut): a step inside one sample interval
  // [x_a, x_{a+1}] (a = the anchor of its start: from a crossing, a knot or a cut of a long piece, to
  // the next such time before or at the crossing of a + 1), inside a run of the motion at constant
  // velocity v that holds the crossing of a too. The profile is linear there and x linear in t, so the input is linear in t
  // over the step: at its end, the crossing of a + 1: x = x_{a+1}, u = z_{a+1}; another time t:
  // x = x_a + v (t - t_a) (t_a the crossing of a), u = z_a + (x - x_a)/(x_{a+1} - x_a) (z_{a+1} - z_a);
  // the midpoint's um = (ua + ub)/2, which makes q = 2 (ua + ub) - 4 um = 0 to the bit when the step
  // before was one too; v_k = v (velocity()'s value there, to the bit). No positions or heights of the
  // motion and profile (whose values differ from these by the rounding of x(t): a few ulp of x times
  // the slope). Marks them in g.fast; the others' indices into g.general, whose count it returns.
  std::size_t cruise_steps(SteppedGroup& g) const {
    const std::size_t len = g.len;
    std::size_t n_general = 0;
    std::size_t r = runs_.size();
    if (!runs_.empty()) {
      const double t0 = g.t_before;
      r = static_cast<std::size_t>(std::partition_point(runs_.begin(), runs_.end(),
                                                        [t0](const ConstantVelocityRun& c) { return c.t_end_s < t0; }) -
                                   runs_.begin());
    }
    const std::size_t ns = sp_ ? sp_->x.size() : 0;
    const double *X = sp_ ? sp_->x.data() : nullptr, *Z = sp_ ? sp_->z.data() : nullptr;
    const double *tb = g.t.data(), *at = g.anchor_t.data();
    const std::size_t* an = g.anchor.data();
    double *__restrict gx = g.x.data(), *__restrict gu = g.u.data(), *__restrict gum = g.um.data(),
           *__restrict gv = velocities_ ? g.v.data() : nullptr;
    unsigned char* __restrict fastp = g.fast.data();
    std::size_t* __restrict general = g.general.data();
    constexpr std::size_t none = BreakpointSteps::no_sample;
    const ConstantVelocityRun* runs = runs_.data();
    const std::size_t nr = runs_.size();
    // the current run's bounds in locals (+inf past the last)
    constexpr double inf = std::numeric_limits<double>::infinity();
    double r_begin = r < nr ? runs[r].t_begin_s : inf, r_end = r < nr ? runs[r].t_end_s : inf,
           r_v = r < nr ? runs[r].velocity_m_s : 0;
    // The input at time t of anchor a (crossed at ta) in a run at velocity v (a + 1 < ns).
    const auto input_at = [X, Z](double t, std::size_t a, double ta, double v, double& x, double& u) {
      if (t == ta) {
        x = X[a];
        u = Z[a];
        return;
      }
      x = X[a] + v * (t - ta);
      u = Z[a] + (x - X[a]) / (X[a + 1] - X[a]) * (Z[a + 1] - Z[a]);
    };
    double ta = g.t_before, t_a = g.anchor_t_before;
    std::size_t a = g.anchor_before;
    for (std::size_t i = 0; i < len; ++i) {
      const double t = tb[i], t_b = at[i];
      const std::size_t b = an[i];
      bool fast = false;
      if (r < nr && a != none && a + 1 < ns && ((b == a + 1 && t_b == t) || b == a)) {
        // ends in the interval of a, or at the crossing of a + 1; and the run holds the crossing of a
        // (so x = x_a + v (t - t_a)) up to t
        while (r < nr && r_end < t) {
          ++r;
          r_begin = r < nr ? runs[r].t_begin_s : inf;
          r_end = r < nr ? runs[r].t_end_s : inf;
          r_v = r < nr ? runs[r].velocity_m_s : 0;
        }
        fast = r < nr && r_begin <= t_a;
      }
      fastp[i] = fast;
      if (fast) {
        double xa, ua, xb, ub;
        input_at(ta, a, t_a, r_v, xa, ua);
        if (b == a + 1) xb = X[b], ub = Z[b];
        else input_at(t, a, t_a, r_v, xb, ub);
        gx[i] = xb;
        gu[i] = ub;
        gum[i] = 0.5 * (ua + ub);
        if (gv) gv[i] = r_v;
      } else {
        general[n_general++] = i;
      }
      ta = t;
      t_a = t_b;
      a = b;
    }
    return n_general;
  }
  // The other steps: the motion's positions at their midpoints and ends (one block, interleaved so
  // that x does not decrease), the profile's heights there, the velocities at the ends.
  void general_input(SteppedGroup& g, std::size_t n, std::vector<double>& scratch) const {
    if (n == 0) return;
    const std::size_t G = SteppedGroup::size;
    scratch.resize(8 * G);
    double *ti = scratch.data(), *xi = ti + 2 * G, *ui = xi + 2 * G, *te = ui + 2 * G, *ve = te + G;
    const double* tb = g.t.data();
    const std::size_t* idx = g.general.data();
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = idx[k];
      const double ta = i == 0 ? g.t_before : tb[i - 1];
      ti[2 * k] = 0.5 * (ta + tb[i]);
      ti[2 * k + 1] = tb[i];
      te[k] = tb[i];
    }
    m_.positions({ti, 2 * n}, {xi, 2 * n});
    for (std::size_t k = 0; k < 2 * n; ++k) xi[k] = x0_ + xi[k];
    s_.heights({xi, 2 * n}, {ui, 2 * n});
    if (velocities_) m_.velocities({te, n}, {ve, n});
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = idx[k];
      g.x[i] = xi[2 * k + 1];
      g.u[i] = ui[2 * k + 1];
      g.um[i] = ui[2 * k];
      if (velocities_) g.v[i] = ve[k];
    }
  }
  // The steps' coefficients a sub-block of 256 at a time (QuadraticHold::steps' sub-blocks): one of
  // cruise steps alone from CruiseCoefficients (at most 8 keys), any other from QuadraticHold.
  void coefficients(SteppedGroup& g) const {
    auto& c = g.c;
    std::optional<CruiseCoefficients> cc;
    constexpr std::size_t sub = 256;
    g.cached = 0;
    for (std::size_t i0 = 0; i0 < g.len; i0 += sub) {
      const std::size_t n = std::min(sub, g.len - i0);
      const QuadraticHold::Out o{c[0].data() + i0, c[1].data() + i0, c[2].data() + i0, c[3].data() + i0,
                                 c[4].data() + i0, c[5].data() + i0, c[6].data() + i0, c[7].data() + i0,
                                 c[8].data() + i0, c[9].data() + i0};
      bool all_fast = !runs_.empty();
      for (std::size_t i = i0; all_fast && i < i0 + n; ++i) all_fast = g.fast[i];
      if (all_fast) {
        if (!cc) cc.emplace(qh_, wn_, xi_);
        if (cc->steps_block(g.h.data() + i0, n, o, g.u.data() + i0, g.um.data() + i0, i0 == 0 ? 1 : 0)) {
          g.cached += n;
          g.w_done[i0 / sub] = true;
          continue;
        }
      }
      g.w_done[i0 / sub] = false;
      qh_.steps_block(g.h.data() + i0, n, o);
    }
  }
  // w_k into c[4], c[5] from the second step on (gamma0 no longer needed once w is formed).
  static void forced_terms(SteppedGroup& g) {
    auto& c = g.c;
    const std::size_t len = g.len;
    const double *__restrict ub = g.u.data(), *__restrict um = g.um.data(), *__restrict g10 = c[6].data(),
                 *__restrict g11 = c[7].data(), *__restrict g20 = c[8].data(), *__restrict g21 = c[9].data();
    double *__restrict w0 = c[4].data(), *__restrict w1 = c[5].data();  // gamma0 in, w out
    constexpr std::size_t sub = 256;
    for (std::size_t i0 = 0; i0 < len; i0 += sub) {
      if (g.w_done[i0 / sub]) continue;  // formed with the cached coefficients
      for (std::size_t i = std::max<std::size_t>(i0, 1); i < std::min(len, i0 + sub); ++i) {
        const double ua = ub[i - 1], du = ub[i] - ua, q = 2 * (ua + ub[i]) - 4 * um[i];
        const double a0 = w0[i] * ua + g10[i] * du + g20[i] * q;
        const double a1 = w1[i] * ua + g11[i] * du + g21[i] * q;
        w0[i] = a0;
        w1[i] = a1;
      }
    }
  }

  const Surface& s_;
  const Motion& m_;
  const SampledProfile* sp_;
  double x0_, wn_, xi_;
  QuadraticHold qh_;
  BreakpointSteps steps_;
  bool velocities_;
  std::vector<ConstantVelocityRun> runs_;  // with the shortcut and a sampled profile; else empty
  bool started_ = false;
  double last_t_ = 0;
  std::size_t last_anchor_ = BreakpointSteps::no_sample;
  double last_anchor_t_ = 0;
};

// The groups in order, prepared by `threads` threads (this one included) in a ring of buffers.
class SteppedRing {
 public:
  SteppedRing(SteppedInput& in, unsigned threads) : in_(in) {
    const std::size_t ring = 2 * static_cast<std::size_t>(threads) + 2;
    for (std::size_t k = 0; k < ring; ++k) slots_.emplace_back(in.velocities());
    try {
      for (unsigned k = 1; k < threads; ++k) workers_.emplace_back([this] { work(); });
    } catch (const std::system_error&) {  // no more threads: the ones started and this one do the work
    }
  }
  ~SteppedRing() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    for (auto& w : workers_) w.join();
  }
  // Group `index` (the next after the last released), prepared; null when the run is over. A worker's
  // exception is rethrown here, at the group it failed on.
  SteppedGroup* get(std::size_t index) {
    std::unique_lock lock(mu_);
    SteppedGroup& g = slots_[index % slots_.size()];
    for (;;) {
      if (g.ready && g.index == index) return &g;
      if (failed_ && failed_index_ <= index) std::rethrow_exception(error_);
      if (done_ && index >= total_) return nullptr;
      if (!claim_and_prepare(lock)) cv_.wait(lock);
    }
  }
  void release(std::size_t index) {
    {
      std::lock_guard lock(mu_);
      slots_[index % slots_.size()].ready = false;
      released_ = index + 1;
    }
    cv_.notify_all();
  }

 private:
  void work() {
    std::unique_lock lock(mu_);
    while (!stop_) {
      if (!claim_and_prepare(lock)) cv_.wait(lock);
    }
  }
  // Under the lock: takes the next group's times when a buffer is free, prepares it unlocked, marks it
  // ready. false: nothing to do now.
  bool claim_and_prepare(std::unique_lock<std::mutex>& lock) {
    if (stop_ || done_ || failed_ || claimed_ >= released_ + slots_.size()) return false;
    const std::size_t index = claimed_;
    SteppedGroup& g = slots_[index % slots_.size()];
    bool more = false;
    try {
      more = in_.next_times(g);
    } catch (...) {
      failed_ = true;
      failed_index_ = index;
      error_ = std::current_exception();
      cv_.notify_all();
      return true;
    }
    if (!more) {
      done_ = true;
      total_ = index;
      cv_.notify_all();
      return true;
    }
    ++claimed_;
    g.index = index;
    lock.unlock();
    std::exception_ptr err;
    try {
      in_.prepare(g, scratch());
    } catch (...) {
      err = std::current_exception();
    }
    lock.lock();
    if (err) {
      if (!failed_) failed_index_ = index, error_ = err;
      failed_ = true;
    } else {
      g.ready = true;
    }
    cv_.notify_all();
    return true;
  }
  static std::vector<double>& scratch() {
    thread_local std::vector<double> s;
    return s;
  }
  SteppedInput& in_;
  std::deque<SteppedGroup> slots_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::size_t claimed_ = 0, released_ = 0, total_ = 0, failed_index_ = 0;
  bool done_ = false, stop_ = false, failed_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> workers_;
};

// Threads for a run of about `steps` steps: SimulationOptions::threads (0 = the hardware's), one for
// a run of a few groups (a thread's start costs more than it saves there).
unsigned stepped_threads(unsigned threads, double steps) {
  if (steps < 8.0 * SteppedGroup::size) return 1;
  return threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads;
}

void run_stepped(const Probe& p, const Surface& s, const Motion& m, const SimulationOptions& opt, const SteppedGrid& g,
                 GroupObserver& obs, SimulationResult& r) {
  SteppedInput input(p, s, m, g, obs.wanted() && obs.wants_velocities(), opt.constant_velocity_shortcut);
  SteppedRing ring(input, stepped_threads(opt.threads, g.samples_bound));
  double t_prev = 0, u_prev = 0, e_prev = 0, y0 = 0, y1 = 0;
  double sum_sq = 0, max_abs = -1, max_pos = 0, max_step = 0, next_report = 0.005;
  std::vector<double> zb(SteppedGroup::size), eb(SteppedGroup::size);
  std::size_t n = 0, cruise = 0, cached = 0;
  for (std::size_t gi = 0;; ++gi) {
    SteppedGroup* gp = ring.get(gi);
    if (!gp) break;
    SteppedGroup& grp = *gp;
    const std::size_t len = grp.len;
    const double *tb = grp.t.data(), *xb = grp.x.data(), *ub = grp.u.data(), *dtb = grp.h.data();
    auto& c = grp.c;
    if (n == 0) {  // equilibrium for the first input; its "step" has h = 0
      t_prev = tb[0];
      y0 = ub[0];
      u_prev = ub[0];
    }
    max_step = std::max(max_step, grp.max_step);
    cruise += grp.cruise;
    cached += grp.cached;
    {  // the group's first w, from the previous group's last input
      const double ua = u_prev, du = ub[0] - ua, q = 2 * (ua + ub[0]) - 4 * grp.um[0];
      const double w0 = c[4][0] * ua + c[6][0] * du + c[8][0] * q;
      const double w1 = c[5][0] * ua + c[7][0] * du + c[9][0] * q;
      c[4][0] = w0;
      c[5][0] = w1;
    }
    {
      const double *p00 = c[0].data(), *p01 = c[1].data(), *p10 = c[2].data(), *p11 = c[3].data(),
                   *w0 = c[4].data(), *w1 = c[5].data();
      double a = y0, b = y1;
      for (std::size_t i = 0; i < len; ++i) {
        const double na = p00[i] * a + p01[i] * b + w0[i], nb = p10[i] * a + p11[i] * b + w1[i];
        a = na;
        b = nb;
        zb[i] = a;
      }
      y0 = a;
      y1 = b;
    }
    for (std::size_t i = 0; i < len; ++i) {
      const double e = zb[i] - ub[i];
      eb[i] = e;
      const double ep = i == 0 ? e_prev : eb[i - 1];
      sum_sq += 0.5 * (ep * ep + e * e) * dtb[i];
      const double ae = std::fabs(e);
      if (ae > max_abs) {
        max_abs = ae;
        max_pos = xb[i];
      }
    }
    obs.group(n, len, tb, xb, ub, zb.data(), eb.data(), true, input.velocities() ? grp.v.data() : nullptr);
    t_prev = tb[len - 1];
    u_prev = ub[len - 1];
    e_prev = eb[len - 1];
    n += len;
    ring.release(gi);
    if (opt.progress && t_prev < g.duration && t_prev >= next_report * g.duration) {
      opt.progress(t_prev / g.duration);
      next_report = std::floor(t_prev / g.duration * 200 + 1) / 200;
    }
  }
  r.samples = n;
  r.constant_velocity_steps = cruise;
  r.cached_coefficient_steps = cached;
  r.duration_s = t_prev;
  r.time_step_s = max_step;
  r.max_abs_deviation_m = max_abs;
  r.max_abs_deviation_position_m = max_pos;
  r.rms_deviation_m = t_prev > 0 ? std::sqrt(sum_sq / t_prev) : std::fabs(e_prev);
}

}  // namespace

// The pipeline: time grid (step 1), local-estimate setup (step 2), then step 3, the loop over groups
// of samples (each: the input a block at a time, the chunked recurrence over the group, the summary
// of e, then a block at a time the local estimate, the peaks (step 4) and the kept series), and the
// summary. Nothing in it grows with the run unless the series is kept. With
// SimulationOptions::step_at_samples, step 1 and 3 are stepped_grid and run_stepped.
SimulationResult simulate(const Probe& p, const Surface& s, const Motion& m, const SimulationOptions& opt) {
  validate(p);
  if (opt.peak_spacing_m && !(*opt.peak_spacing_m > 0 && std::isfinite(*opt.peak_spacing_m)))
    throw InputError("SimulationOptions.peak_spacing_m", format_value(*opt.peak_spacing_m),
                     "must be a finite length > 0 (the surface's period)");
  if (opt.block_samples && *opt.block_samples == 0)
    throw InputError("SimulationOptions.block_samples", "0", "must be at least 1 sample");
  const double x0 = s.start();
  const auto check = [&](SimulationResult& r) {
    // The mean square is finite only when every sample's deviation is (and its square does not
    // overflow): one check for the whole series (finite.hpp).
    require_finite(FiniteCheck("SimulationResult",
                               [&] {
                                 return fmt::format(
                                     "the surface {} scanned by the motion {} (probe {}, f_n = {:g} Hz, xi = {:g})",
                                     s.description(), m.description(), p.name,
                                     p.natural_frequency_rad_s / (2 * std::numbers::pi), p.damping_ratio);
                               }),
                   r);
  };
  const LocalModel lm = local_model(p, DeviationMeasure::form);
  constexpr std::size_t chunk = detail::ChunkedFoh::default_chunk;
  const std::size_t G = detail::ChunkedFoh::lanes * chunk;
  const std::size_t B = std::min(G, opt.block_samples.value_or(G));

  if (opt.step_at_samples) {
    const SteppedGrid g = stepped_grid(p, s, m, opt);
    SimulationResult r;
    const LocalSetup ls = local_setup(s, opt, r);
    std::optional<PeakStream> peaks;
    if (opt.peak_spacing_m) peaks.emplace(m, *opt.peak_spacing_m, x0 + m.position(g.duration));
    auto& S = r.series;
    if (opt.keep_series) {
      const auto reserve = static_cast<std::size_t>(g.samples_bound);
      for (auto* v : {&S.t, &S.x, &S.v, &S.a, &S.z, &S.z_m, &S.e}) v->reserve(reserve);
      if (ls.on) S.e_local.reserve(reserve);
    }
    GroupObserver obs(m, ls, lm, opt, peaks, S, std::min<std::size_t>(2048, B));
    run_stepped(p, s, m, opt, g, obs, r);
    if (ls.on) {
      r.max_abs_local_deviation_m = obs.max_local;
      r.max_abs_local_deviation_position_m = obs.max_local_pos;
    }
    if (peaks) r.peaks = peaks->finish();
    check(r);
    return r;
  }

  const TimeGrid g = time_grid(p, s, m, opt);
  const std::size_t n = g.n;
  const double dt = g.dt;
  const DiscreteSystem sys = discretize_foh(p, dt);

  SimulationResult r;
  const LocalSetup ls = local_setup(s, opt, r);
  const bool local = ls.on, keep = opt.keep_series;
  r.samples = n;
  r.duration_s = dt * static_cast<double>(n - 1);
  r.time_step_s = dt;
  auto& S = r.series;
  if (keep) {
    for (auto* v : {&S.t, &S.x, &S.v, &S.a, &S.z, &S.z_m, &S.e}) detail::resize_with_huge_pages(*v, n);
    if (local) detail::resize_with_huge_pages(S.e_local, n);
  }
  // t_k = k dt (k as a signed integer: the same double for k < 2^53, converted without unsigned
  // fix-ups), x_k = x0 + x(t_k).
  const auto time_of = [dt](std::size_t k) { return dt * static_cast<double>(static_cast<std::int64_t>(k)); };
  std::optional<PeakStream> peaks;
  if (opt.peak_spacing_m) peaks.emplace(m, *opt.peak_spacing_m, x0 + m.position(time_of(n - 1)));

  std::vector<double> tb(G), xb(G), ub(G), zb(G), eb(G);  // one group: t, x, z, z_m, e
  std::vector<double> iota(G);
  for (std::size_t i = 0; i < G; ++i) iota[i] = static_cast<double>(i);
  GroupObserver obs(m, ls, lm, opt, peaks, S, B);
  std::optional<detail::ChunkedFoh> foh;
  double sum_sq = 0, max_abs = -1;
  std::size_t max_k = n;
  // Progress about 200 times over the run, after a group (nothing per sample).
  const std::size_t groups = (n + G - 1) / G, report_every = std::max<std::size_t>(1, groups / 200);
  for (std::size_t s0 = 0; s0 < n; s0 += G) {
    if (opt.progress && s0 > 0 && (s0 / G) % report_every == 0) opt.progress(static_cast<double>(s0) / static_cast<double>(n));
    const std::size_t len = std::min(G, n - s0);
    // (a) the input, a block at a time: one virtual call per block and column (and the sine's
    // vector form), none per sample.
    for (std::size_t o = 0; o < len; o += B) {
      const std::size_t bl = std::min(B, len - o);
      const std::span<double> tt(tb.data() + o, bl), xx(xb.data() + o, bl), uu(ub.data() + o, bl);
      // k = (s0 + o) + i as a double sum of two integers (exact below 2^53, so the same double as
      // time_of's conversion), which vectorizes where the integer conversion does not
      const double base = static_cast<double>(static_cast<std::int64_t>(s0 + o));
      for (std::size_t i = 0; i < bl; ++i) tt[i] = dt * (base + iota[i]);
      m.positions(tt, xx);
      for (double& x : xx) x = x0 + x;
      s.heights(xx, uu);
    }
    // (b) the recurrence: whole groups chunked (detail/foh_chunked.hpp), the last part sequentially.
    if (!foh) foh.emplace(sys, ub[0], chunk);
    if (len == G)
      foh->run_group(ub.data(), zb.data());
    else
      foh->run_sequential(ub.data(), zb.data(), len);
    // (c) e = z_m - z, its sum of squares in four interleaved partial sums per group (added in a
    // fixed order: the result depends on the sample index only), and its largest magnitude, the
    // first of equals.
    double acc[4] = {0, 0, 0, 0}, gmax[4] = {-1, -1, -1, -1};
    std::size_t i = 0;
    for (; i + 4 <= len; i += 4)
      for (std::size_t q = 0; q < 4; ++q) {
        const double e = zb[i + q] - ub[i + q];
        eb[i + q] = e;
        acc[q] += e * e;
        const double ae = std::fabs(e);
        gmax[q] = ae > gmax[q] ? ae : gmax[q];
      }
    for (std::size_t q = 0; i < len; ++i, ++q) {
      const double e = zb[i] - ub[i];
      eb[i] = e;
      acc[q] += e * e;
      const double ae = std::fabs(e);
      gmax[q] = ae > gmax[q] ? ae : gmax[q];
    }
    sum_sq += (acc[0] + acc[1]) + (acc[2] + acc[3]);
    const double group_max = std::max(std::max(gmax[0], gmax[1]), std::max(gmax[2], gmax[3]));
    if (group_max > max_abs) {
      std::size_t j = 0;
      while (!(std::fabs(eb[j]) == group_max)) ++j;
      max_abs = group_max;
      max_k = s0 + j;
    }
    // (d) a block at a time: v and a, the local estimate, the peaks, the kept series.
    obs.group(s0, len, tb.data(), xb.data(), ub.data(), zb.data(), eb.data(), false);
  }
  // max |e| remembers its sample index only; its position x0 + x(t_k) is evaluated once here (the
  // motion is deterministic, so this is the same value).
  if (local) {
    r.max_abs_local_deviation_m = obs.max_local;
    r.max_abs_local_deviation_position_m = obs.max_local_pos;
  }
  r.max_abs_deviation_m = max_abs;
  r.max_abs_deviation_position_m = max_k < n ? x0 + m.position(time_of(max_k)) : 0.0;
  r.rms_deviation_m = std::sqrt(sum_sq / static_cast<double>(n));
  if (peaks) r.peaks = peaks->finish();
  check(r);
  return r;
}

void require_finite(const FiniteCheck& check, const SimulationResult& r) {
  check("rms_deviation_m", r.rms_deviation_m)("duration_s", r.duration_s)("time_step_s", r.time_step_s)(
      "max_abs_deviation_m", r.max_abs_deviation_m)("max_abs_deviation_position_m", r.max_abs_deviation_position_m)(
      "local_cutoff_m", r.local_cutoff_m);
  if (r.local_estimate_computed)
    check("max_abs_local_deviation_m", r.max_abs_local_deviation_m)("max_abs_local_deviation_position_m",
                                                                    r.max_abs_local_deviation_position_m);
}

}  // namespace scanbound

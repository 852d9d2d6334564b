// Step 3 of plan_scan, the planning pass (public: plan_on_grid, static_velocity_limit in plan.hpp):
// time-optimal path parameterisation by reachability analysis (TOPP-RA,
// Pham & Pham 2018) for the scan x in [0, L] under the local deviation model.
//
// Discretisation. Knots x_0 < ... < x_{N-1}, D_i = 2 (x_{i+1} - x_i). State s_i = v_i^2, control
// u_i = a on [x_i, x_{i+1}] (constant acceleration: v^2 linear in x, exactly table_motion), so
//   s_{i+1} = s_i + D_i u_i.
// Constraints of stage i, all on (s_i, u_i):
//   s_lo_i <= s_i <= s_hi_i                                  (v_min, v_max)
//   -a_max <= u_i <= a_max
//   |e(x_p, s_p, u_i)| <= T_p  for p = i (s_p = s_i) and p = i+1 (s_p = s_i + D_i u_i)
// with the local model (include/scanbound/deviation.hpp, G = |z'|, C = sign(z') z''):
//   e = -(tau G sqrt(s) + k C s + k G u),   form: tau = 2 xi/w_n, k = (1 - 4 xi^2)/w_n^2;
//                                           form-lag: tau = 0, k = (1 - 2 xi^2)/w_n^2
//   (the coefficients are the engine's local_model).
// For form-lag every constraint is linear in (s, u). For form the term tau G sqrt(s) is replaced by
// linear bounds that make the stage set smaller, never larger (conservative):
//   where it adds to |e|  (e >= -T):  sqrt(s) <= sqrt(r)/2 + s/(2 sqrt(r))  (tangent at r, exact at s = r)
//   where it reduces |e| (e <= T):   sqrt(s) >= s/sqrt(S) for s <= S      (chord, exact at 0 and S)
// The points are chosen where the bound matters, so the approximation is exact where it binds:
//   backward pass, upper end of K_i: r = S = min(v_max^2, hi_{i+1} + D a_max) >= every s_i that can
//     reach K_{i+1} (knot i), r = S = hi_{i+1} (knot i+1);
//   backward pass, lower end (only when v_min or a positive end velocity make it > 0): r at
//     max(lo_{i+1} - D a_max, s_lo_i) and lo_{i+1};
//   forward pass: r = S = s_i at knot i (exact); at knot i+1 the chord over [s_i - D a_max, s_i + D a_max]
//     and the tangent first at the largest reachable s_{i+1}, then twice at the resulting s_{i+1}.
// Each K_i end point and each forward step is thus certified feasible for the exact nonlinear bound.
//
// Backward pass: K_{N-1} = {s_end}; K_i = {s : exists u with (s, u) in stage i and s + D_i u in K_{i+1}}.
// Each K_i is an interval [lo, hi]: the projection onto s of a 2-variable polyhedron. It is computed
// in closed form by Fourier-Motzkin elimination of u: rows alpha s + beta u <= gamma with beta > 0
// bound u from above by P - Q s (P = gamma/beta, Q = alpha/beta), rows with beta < 0 from below;
// every (lower, upper) pair gives (Q_up - Q_low) s <= P_up - P_low, rows with beta = 0 bound s.
// Forward pass: s_0 = s_start (must lie in K_0); at each stage the greedy choice is the largest u
// that keeps s_{i+1} in K_{i+1}: u = min over upper rows (P - Q s_i). This is time-optimal on the grid
// for the (linearised) constraints (TOPP-RA, Theorem 1: the greedy forward pass through the
// controllable sets maximises every s_i).
//
// Implementation (session 10, issue 11 target 5): the same arithmetic as the generic Fourier-Motzkin
// projection over the ten rows (kept as the reference in tests/unit/test_topp_speed.cpp), to the
// bit, with the work that cannot change a result left out:
//   - the rows' structure is fixed: |u| <= a_i (beta = +-1), s_lo_i <= s <= v_max^2 (beta = 0),
//     s + D u in K_{i+1} (beta = +-D), four deviation rows. A division by +-1 is exact, so those rows'
//     P, Q are their coefficients; the K_{i+1} rows' P = khi/D, klo/D and Q = 1/D (-x/-D = x/D in
//     IEEE arithmetic) are computed once per knot, not once per projection;
//   - a pair's bound q = X/A (X = B + scale) is divided out only when it can move the current bound:
//     for A > 0 it lowers hi only if X < hi A, so where X > p + (|p| 2^-50 + 2^-1000), p = fl(hi A),
//     X/A > hi holds exactly (fl(hi A) is within 2^-53 of hi A, the margin covers that and the
//     rounding of the margin's sum) and fl(X/A) >= hi: min(hi, fl(X/A)) = hi without the division.
//     The same for lo with A < 0, and for u_range's bounds (c - a s)/b. Min and max are exact and
//     commutative, so the result does not depend on the order of the pairs or on what was skipped;
//   - a square root or a row that two projections share is computed once (the chords over [0, rh]
//     and [0, hi_{i+1}] of the upper end's first projection and of the lower end's; sqrt(hi_{i+1}),
//     carried from knot i+1; the forward pass's rows of knot i and the chord of knot i+1 over its
//     three refinement passes), and a forward refinement pass whose tangent point did not move (it
//     would compute the same u) is not run.
//
// Two threads (GridLimits.threads), exact. Both passes are serial scans that forget where they came
// from: K_i is a function of K_{i+1} (and of the knot's data) only, s_{i+1} a function of s_i only.
// The knots are cut into parts; every part but the first one's scan starts from a guessed boundary
// value (backward: K_M = [s_lo_M, min(v_max^2, the static limit^2)]; forward: s_M = hi_M) on its own
// thread. Then, part after part in the scan's order, the true value at the cut is known and the scan
// is run again from the cut with it, knot after knot, until the set (or s) it computes equals the
// speculative one bit for bit: from there on the speculative values are the ones the serial scan
// computes (the same function of the same value). A part that never merges is recomputed entirely:
// never wrong, at worst serial. A speculative scan that meets an empty set stops there; the rerun
// passes that knot only if its true set is not empty. So the plan is the one-thread plan to the bit,
// whatever the thread count (tests/unit/test_topp_speed.cpp).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <thread>
#include <vector>

#include "scanbound/deviation.hpp"
#include "scanbound/error.hpp"
#include "scanbound/plan.hpp"

namespace scanbound {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

inline bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// True when fl(x / a) cannot pass the bound t (x >= t a exactly: see the header comment).
inline bool cannot_cross(double x, double t, double a) {
  const double p = t * a;
  return x > p + (std::fabs(p) * 0x1p-50 + 0x1p-1000);
}

// Largest v such that |tau G v + k C v^2| <= T for all v' in [0, v].
double static_limit(const LocalModel& mc, double g, double c, double T) {
  const double G = std::fabs(g), C = g < 0 ? -c : c;
  const double b = mc.tau_s * G, q = mc.k_s2 * C;  // f(v) = b v + q v^2
  if (q == 0) return b > 0 ? T / b : inf;
  if (q > 0) return 2 * T / (b + std::sqrt(b * b + 4 * q * T));
  // q < 0: f rises to b^2/(4|q|) at v = b/(2|q|), then falls through -T.
  const double aq = -q;
  if (b * b > 4 * aq * T) return 2 * T / (b + std::sqrt(b * b - 4 * aq * T));
  return (b + std::sqrt(b * b + 4 * aq * T)) / (2 * aq);
}

// The local model's coefficients at a knot: tau G, k C, k G (G = |z'|, C = sign(z') z'') and T.
struct KnotCoef {
  double tauG, kC, kG, T;
};

// A row a s + b u <= c, classified: kind 1: u <= P - Q s (b > 0), kind -1: u >= P - Q s (b < 0),
// kind 0: a s <= c (b = 0). P = c/b, Q = a/b.
struct Row {
  double a, b, c;
  double P = 0, Q = 0;
  int kind = 0;
};
// Written in place, member by member (a row copied as a whole went through 16-byte moves of values
// just stored 8 bytes at a time: a store-forwarding stall per copy). with_pq = false: P and Q are not
// computed (u_range alone needs only a, b, c).
inline void set_row(Row& r, double a, double b, double c, bool with_pq = true) {
  r.a = a;
  r.b = b;
  r.c = c;
  r.kind = b > 0 ? 1 : b < 0 ? -1 : 0;
  if (with_pq && r.kind != 0) {
    r.P = c / b;
    r.Q = a / b;
  }
}

// The deviation rows of a knot in (s_p, u) (the reference's knot_rows, term by term):
//   tangent at r (sr = sqrt(r), r > 0): (tau G/(2 sr) + k C) s + k G u <= T - tau G sr/2
//   chord over [S1, S2] (q1 = sqrt S1, q2 = sqrt S2), m = 1/(q1 + q2), b = q1 q2 m:
//     (-tau G m - k C) s - k G u <= T + tau G b
// For knot i+1 of stage i, s_{i+1} = s + D u: a (s + D u) + b u <= c, i.e. beta = a D + b.
struct RowPair {
  double a, b, c;
};
inline RowPair tangent(const KnotCoef& k, bool lag, double sr) {
  return {(lag ? k.tauG / (2 * sr) : 0.0) + k.kC, k.kG, k.T - (lag ? k.tauG * sr / 2 : 0.0)};
}
inline RowPair chord(const KnotCoef& k, bool lag, double q1, double q2) {
  const double m = q1 + q2 > 0 ? 1 / (q1 + q2) : 0.0, b = q1 * q2 * m;
  return {-(lag ? k.tauG * m : 0.0) - k.kC, -k.kG, k.T + (lag ? k.tauG * b : 0.0)};
}
inline void at_knot(Row& out, const RowPair& r, bool with_pq = true) { set_row(out, r.a, r.b, r.c, with_pq); }
inline void at_next(Row& out, const RowPair& r, double d, bool with_pq = true) {
  set_row(out, r.a, r.a * d + r.b, r.c, with_pq);
}
using DevRows = const Row* [4];  // the four deviation rows of a stage, by pointer (no copies)

// The fixed rows of stage i: |u| <= ai, s in [slo, smax], s + d u in [klo1, khi1].
struct StageFixed {
  double d, ai, smax, slo, klo1, khi1;
  double Phi, Plo, Qk;  // khi1/d, klo1/d, 1/d
};

// One (upper, lower) pair of u-bounds: (Qu - Ql) s <= Pu - Pl (+ the reference's 1e-12 slack).
// False when the pair proves the set empty.
inline bool pair(double Pu, double Qu, double Pl, double Ql, double& lo, double& hi) {
  const double A = Qu - Ql, B = Pu - Pl;
  const double scale = 1e-12 * (std::fabs(Pu) + std::fabs(Pl));
  if (A > 0) {
    const double X = B + scale;
    if (!cannot_cross(X, hi, A)) hi = std::min(hi, X / A);
  } else if (A < 0) {
    const double X = B + scale;
    if (!cannot_cross(X, lo, A)) lo = std::max(lo, X / A);
  } else if (B < -scale) {
    return false;
  }
  return true;
}

// The interval of s for which some u satisfies the fixed rows, the four deviation rows and
// s >= extra_lo (0: none, lo >= 0 anyway): Fourier-Motzkin elimination of u. False if it is empty.
bool project(const StageFixed& f, const DevRows& dev, double extra_lo, double& lo, double& hi) {
  lo = 0;
  hi = inf;
  hi = std::min(hi, f.smax);  // s <= smax (alpha = 1, beta = 0)
  lo = std::max(lo, f.slo);   // -s <= -slo
  lo = std::max(lo, extra_lo);  // (-hi)/(-1) = hi; with 0, max(lo, 0) = lo bit for bit (lo >= 0)
  double Pu[6] = {f.ai, f.Phi}, Qu[6] = {0.0, f.Qk}, Pl[6] = {-f.ai, f.Plo}, Ql[6] = {-0.0, f.Qk};
  int nu = 2, nl = 2;
  for (int j = 0; j < 4; ++j) {
    const Row& r = *dev[j];
    if (r.kind > 0) {
      Pu[nu] = r.P;
      Qu[nu++] = r.Q;
    } else if (r.kind < 0) {
      Pl[nl] = r.P;
      Ql[nl++] = r.Q;
    } else if (r.a > 0) {
      hi = std::min(hi, r.c / r.a);
    } else if (r.a < 0) {
      lo = std::max(lo, r.c / r.a);
    } else if (r.c < 0) {
      return false;
    }
  }
  // The deviation rows' pairs first: they are the ones that bind, and the others then pass
  // cannot_cross without a division.
  for (int j = nl; j-- > 0;)
    for (int m = nu; m-- > 0;)
      if (!pair(Pu[m], Qu[m], Pl[j], Ql[j], lo, hi)) return false;
  return lo <= hi * (1 + 1e-12) + 1e-300;
}

// Range of u at fixed s over the fixed rows and the four deviation rows.
void u_range(const StageFixed& f, const DevRows& dev, double s, double& ulo, double& uhi) {
  uhi = f.ai;   // (ai - 0 s)/1
  ulo = -f.ai;  // (ai - 0 s)/(-1)
  {
    const double x = f.khi1 - s;  // (khi1 - 1 s)/d
    if (!cannot_cross(x, uhi, f.d)) uhi = std::min(uhi, x / f.d);
    const double y = s - f.klo1;  // (-klo1 + s)/(-d)
    if (!cannot_cross(y, ulo, -f.d)) ulo = std::max(ulo, y / -f.d);
  }
  for (int j = 0; j < 4; ++j) {
    const Row& r = *dev[j];
    if (r.kind == 0) continue;
    const double x = r.c - r.a * s;
    if (r.kind > 0) {
      if (!cannot_cross(x, uhi, r.b)) uhi = std::min(uhi, x / r.b);
    } else {
      if (!cannot_cross(x, ulo, r.b)) ulo = std::max(ulo, x / r.b);
    }
  }
}

}  // namespace

double static_velocity_limit(const Probe& p, DeviationMeasure m, double slope, double curvature, double tol) {
  return static_limit(local_model(p, m), slope, curvature, tol);
}

namespace {

// The limits and the grid problem's knots.
struct Stages {
  const GridProblem& gp;
  LocalModel mc;
  std::size_t n;
  double smax, vmin2, amax, s_start, s_end, x0, L, rfloor;
  bool per_knot_a, lag;

  Stages(const Probe& p, const GridProblem& g, const GridLimits& lim)
      : gp(g), mc(local_model(p, lim.measure)), n(g.x_m.size()),
        smax(lim.max_velocity_m_s * lim.max_velocity_m_s),
        vmin2(lim.min_velocity_m_s * lim.min_velocity_m_s),
        amax(lim.max_acceleration_m_s2),
        s_start(lim.start_velocity_m_s * lim.start_velocity_m_s),
        s_end(lim.end_velocity_m_s * lim.end_velocity_m_s),
        x0(g.x_m.front()), L(g.x_m.back() - g.x_m.front()), rfloor(1e-14 * smax),
        per_knot_a(!g.acceleration_m_s2.empty()), lag(mc.tau_s > 0) {}

  double D(std::size_t i) const { return 2 * (gp.x_m[i + 1] - gp.x_m[i]); }
  // v_min holds except where the start/end velocity cannot reach it at a_max.
  double s_lo_at(std::size_t i) const {
    const double xi = gp.x_m[i] - x0;
    return std::min({vmin2, s_start + 2 * amax * xi, s_end + 2 * amax * (L - xi)});
  }
  double a_of(std::size_t i) const {
    return per_knot_a ? std::min({amax, gp.acceleration_m_s2[i], gp.acceleration_m_s2[i + 1]}) : amax;
  }
  KnotCoef coef(std::size_t i) const {
    const double g = gp.slope[i], c = gp.curvature_1_m[i];
    const double G = std::fabs(g), C = g < 0 ? -c : c;
    return {mc.tau_s * G, mc.k_s2 * C, mc.k_s2 * G, gp.tolerance_m[i]};
  }
  // sqrt(max(r, rfloor)) given sqrt(r) (the tangent point's floor).
  double sqrt_floored(double r, double sr) const { return r >= rfloor ? sr : std::sqrt(rfloor); }
  StageFixed fixed(std::size_t i, double klo1, double khi1, bool with_pq = true) const {
    const double d = D(i);
    if (!with_pq) return {d, a_of(i), smax, s_lo_at(i), klo1, khi1, 0, 0, 0};
    return {d, a_of(i), smax, s_lo_at(i), klo1, khi1, khi1 / d, klo1 / d, 1 / d};
  }
};

// K_i = [lo, hi] from K_{i+1} = [klo1, khi1] (sq_khi1 = sqrt(max(khi1, 0))); false when it is empty.
bool controllable_set(const Stages& sg, std::size_t i, double klo1, double khi1, double sq_khi1, double& klo,
                      double& khi) {
  const KnotCoef ci = sg.coef(i), cn = sg.coef(i + 1);
  const bool lag = sg.lag;
  const StageFixed f = sg.fixed(i, klo1, khi1);
  const double D = f.d;
  const double rh = std::min(sg.smax, khi1 + D * sg.amax);
  const double sq_rh = std::sqrt(std::max(rh, 0.0));
  // The chords of knot i over [0, rh] and of knot i+1 over [0, hi_{i+1}]: the same in the upper end's
  // first projection (every tangent point r) and in the lower end's.
  Row ch_i, ch_n, t_i, t_n, rc_i, rc_n;  // chords over [0, .], tangents, refined chords
  at_knot(ch_i, chord(ci, lag, 0.0, sq_rh));
  at_next(ch_n, chord(cn, lag, 0.0, sq_khi1), D);
  const DevRows first = {&t_i, &ch_i, &t_n, &ch_n}, refined = {&t_i, &rc_i, &t_n, &rc_n};
  // Upper end: first with r = S = rh (valid for every s_i), then twice with the tangent at the
  // found end point and the chords over [hi, rh] (the rows s >= hi keep them valid; hi is feasible
  // for the refined rows, so the end point can only grow).
  // The tangent at r lies above sqrt(s) for every s >= 0 (sqrt is concave), so the rows are valid
  // for any r; r = rh is tight near the top but overstates the lag near s = 0 by tau G sqrt(rh)/2.
  // Where that alone exceeds the tolerance (a large lag, tau G v_max >> T: a slow, heavily damped
  // probe) the set comes out empty although slow motion is feasible, so the tangent point is moved
  // down (r / 16 at a time) until the set is not empty; the passes below then refine it at hi.
  double lo = 0, hi = 0;
  bool found = false;
  for (double r = rh; !found && r >= sg.rfloor; r /= 16) {
    const double ri = std::max(r, sg.rfloor);
    const double rn = std::max(std::min(r, khi1), sg.rfloor);
    at_knot(t_i, tangent(ci, lag, r == rh && ri == rh ? sq_rh : std::sqrt(ri)));
    at_next(t_n, tangent(cn, lag, rn == khi1 ? sq_khi1 : std::sqrt(rn)), D);
    found = project(f, first, 0.0, lo, hi);
    if (!lag) break;  // form-lag: the rows do not depend on r
  }
  if (!found) return false;
  if (lag) {
    for (int pass = 0; pass < 2 && hi > 0; ++pass) {
      double ulo, uhi;
      u_range(f, pass == 0 ? first : refined, hi, ulo, uhi);
      const double s1 = std::clamp(hi + D * std::max(uhi, ulo), klo1, khi1);
      const double n1lo = std::max(klo1, hi - D * sg.amax);
      const double sq_hi = std::sqrt(hi);
      const double ri = std::max(hi, sg.rfloor), rn = std::max(s1, sg.rfloor);
      at_knot(t_i, tangent(ci, lag, ri == hi ? sq_hi : std::sqrt(ri)));
      at_knot(rc_i, chord(ci, lag, sq_hi, sq_rh));
      const double sq_s1 = std::sqrt(rn);
      at_next(t_n, tangent(cn, lag, sq_s1), D);
      const double sq_n1lo = n1lo == rn ? sq_s1 : std::sqrt(std::max(n1lo, 0.0));
      at_next(rc_n, chord(cn, lag, sq_n1lo, sq_khi1), D);
      double lo2, hi2;
      if (!project(f, refined, hi, lo2, hi2) || hi2 < hi) break;
      const bool moved = hi2 > hi * (1 + 1e-12);
      hi = hi2;
      if (!moved) break;  // the refined rows did not move the end point: a second pass cannot either
    }
  }
  if (klo1 > 0 || f.slo > 0) {
    const double rl = std::max(f.slo, klo1 - D * sg.amax);
    const double ri = std::max(rl, sg.rfloor), rn = std::max(klo1, sg.rfloor);
    at_knot(t_i, tangent(ci, lag, std::sqrt(ri)));
    at_next(t_n, tangent(cn, lag, rn == khi1 ? sq_khi1 : std::sqrt(rn)), D);
    double lo2, hi2;
    if (!project(f, first, 0.0, lo2, hi2)) return false;
    lo = lo2;
  } else {
    lo = 0;  // s = 0, u = 0 is feasible (e = 0) and reaches 0 in K_{i+1}
  }
  if (lo > hi * (1 + 1e-12) + 1e-300) return false;
  klo = lo;
  khi = std::max(lo, hi);
  return true;
}

// The backward scan over knots [end, top) from K_top = [lo_top, hi_top] (top < n): K_i for
// i = top-1 down to end. Stops early, at the knot whose set came out empty (returned), or, with
// merge = true, at the first knot whose new set equals the stored one bit for bit (the stored sets
// below it are then this scan's too). Returns the empty set's knot, or none.
struct BackResult {
  std::optional<std::size_t> empty_at;
  std::size_t computed = 0;  // knots computed
  bool merged = false;
};
BackResult backward_scan(const Stages& sg, std::size_t top, std::size_t end, double lo_top, double hi_top,
                         std::vector<double>& klo, std::vector<double>& khi, bool merge, std::size_t merge_end) {
  BackResult res;
  double lo1 = lo_top, hi1 = hi_top, sq1 = std::sqrt(std::max(hi_top, 0.0));
  for (std::size_t i = top; i-- > end;) {
    double lo, hi;
    ++res.computed;
    if (!controllable_set(sg, i, lo1, hi1, sq1, lo, hi)) {
      res.empty_at = i;
      return res;
    }
    if (merge && i >= merge_end && same_bits(lo, klo[i]) && same_bits(hi, khi[i])) {
      res.merged = true;
      return res;
    }
    klo[i] = lo;
    khi[i] = hi;
    lo1 = lo;
    hi1 = hi;
    sq1 = std::sqrt(std::max(hi, 0.0));
  }
  return res;
}

// One forward step: s_{i+1} from s_i through K_{i+1}, the greedy largest u (sq_si = sqrt(s_i)).
double forward_step(const Stages& sg, std::size_t i, double si, double sq_si, double klo1, double khi1) {
  const bool lag = sg.lag;
  const StageFixed f = sg.fixed(i, klo1, khi1, false);  // u_range only: no P, Q
  const double D = f.d;
  // Knot i exactly (tangent and chord at s_i); knot i+1 with the chord over the s_{i+1} that
  // |u| <= a_max allows and the tangent refined at the resulting s_{i+1}.
  const KnotCoef ci = sg.coef(i), cn = sg.coef(i + 1);
  const double ri = std::max(si, sg.rfloor);
  const double sq_ri = ri == si ? sq_si : std::sqrt(ri);
  Row t_i, c_i, none, c_n;
  at_knot(t_i, tangent(ci, lag, sq_ri), false);
  at_knot(c_i, chord(ci, lag, sq_si, sq_ri), false);
  const double n1lo = std::max(0.0, si - D * sg.amax), n1hi = std::min(sg.smax, si + D * sg.amax);
  at_next(c_n, chord(cn, lag, std::sqrt(n1lo), std::sqrt(std::max(n1hi, 0.0))), D, false);
  set_row(none, 0, 0, 0, false);
  // The u-bounds of the rows that stay (all but the tangent of knot i+1).
  double ulo_f, uhi_f;
  const DevRows fixed_rows = {&t_i, &c_i, &none, &c_n};
  u_range(f, fixed_rows, si, ulo_f, uhi_f);
  double r1 = std::min(n1hi, khi1), u = 0;
  const int passes = lag ? 3 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    Row t;
    at_next(t, tangent(cn, lag, std::sqrt(std::max(r1, sg.rfloor))), D, false);
    double ulo = ulo_f, uhi = uhi_f;
    if (t.kind != 0) {
      const double x = t.c - t.a * si;
      if (t.kind > 0) {
        if (!cannot_cross(x, uhi, t.b)) uhi = std::min(uhi, x / t.b);
      } else if (!cannot_cross(x, ulo, t.b)) {
        ulo = std::max(ulo, x / t.b);
      }
    }
    u = std::max(uhi, ulo);  // uhi >= ulo up to rounding when s_i lies in K_i
    const double r1n = std::max(si + D * u, 0.0);
    if (same_bits(r1n, r1)) break;  // the next pass would compute the same u
    r1 = r1n;
  }
  double sn = std::clamp(si + D * u, klo1, khi1);
  if (i + 2 == sg.n) sn = sg.s_end;
  return std::max(sn, 0.0);
}

// The forward scan from s_begin at knot begin up to knot end (end < n): s[begin + 1 .. end] (s[begin]
// is not written); with merge = true it stops at the first knot whose new s equals the stored one bit
// for bit. Returns the knots computed.
std::size_t forward_scan(const Stages& sg, std::size_t begin, std::size_t end, double s_begin,
                         const std::vector<double>& klo, const std::vector<double>& khi, std::vector<double>& s,
                         bool merge) {
  std::size_t computed = 0;
  double si = s_begin, sq = std::sqrt(si);
  for (std::size_t i = begin; i < end; ++i) {
    const double sn = forward_step(sg, i, si, sq, klo[i + 1], khi[i + 1]);
    ++computed;
    if (merge && same_bits(sn, s[i + 1])) break;
    s[i + 1] = sn;
    si = sn;
    sq = std::sqrt(sn);
  }
  return computed;
}

// Runs body(k) for k = 1 .. parts-1 on threads of their own and body(0) on this one; joins.
template <class F>
void run_parts(std::size_t parts, F&& body) {
  std::vector<std::jthread> pool;
  pool.reserve(parts - 1);
  for (std::size_t k = 1; k < parts; ++k) pool.emplace_back([&body, k] { body(k); });
  body(0);
}


// ---- The passes over the whole grid (split over threads) ----

// The knots' parts: [cut[k], cut[k+1]) on thread k. Below 2 * min_part knots per thread the threads'
// start costs more than they save.
std::vector<std::size_t> grid_cuts(std::size_t n, unsigned threads) {
  constexpr std::size_t min_part = 4096;
  const unsigned want = threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads;
  const std::size_t parts = std::clamp<std::size_t>(std::min<std::size_t>(want, n / min_part), 1, 64);
  std::vector<std::size_t> cut(parts + 1);
  for (std::size_t k = 0; k <= parts; ++k) cut[k] = k == parts ? n - 1 : (n - 1) * k / parts;
  return cut;
}

// Backward pass: K_{N-1} = {s_end}, then K_i from K_{i+1}; empty: infeasible at knot i (returned).
// Part k's scan covers K_i for i in [cut[k], cut[k+1]); all but the top part's start from a guess
// of K_{cut[k+1]}. (The vectors' old values are never read: every set is written before it is
// compared with.) Adds the knots computed to `computed`, those computed again to `recomputed`.
std::optional<std::size_t> full_backward(const Stages& sg, const std::vector<std::size_t>& cut, std::vector<double>& klo,
                                         std::vector<double>& khi, std::size_t& computed, std::size_t& recomputed) {
  const std::size_t n = sg.n, parts = cut.size() - 1;
  const GridProblem& gp = sg.gp;
  klo[n - 1] = khi[n - 1] = sg.s_end;
  std::vector<BackResult> back(parts);
  run_parts(parts, [&](std::size_t k) {
    const std::size_t top = cut[k + 1];
    const bool last = k + 1 == parts;
    double lo = sg.s_end, hi = sg.s_end;
    if (!last) {
      const double vs = static_limit(sg.mc, gp.slope[top], gp.curvature_1_m[top], gp.tolerance_m[top]);
      lo = std::max(sg.s_lo_at(top), 0.0);
      hi = std::max(lo, std::min(sg.smax, vs * vs));
    }
    back[k] = backward_scan(sg, last ? n - 1 : top, cut[k], lo, hi, klo, khi, false, 0);
  });
  for (const BackResult& b : back) computed += b.computed;
  // The true sets, part after part from the top: rerun each speculative part from its true top set
  // until it merges.
  std::optional<std::size_t> empty_at = back[parts - 1].empty_at;
  for (std::size_t k = parts - 1; !empty_at && k-- > 0;) {
    const std::size_t top = cut[k + 1];
    // The speculative scan stopped at an empty set (or not): below it nothing is stored, so the rerun
    // may merge only above that knot.
    const std::size_t stored_from = back[k].empty_at ? *back[k].empty_at + 1 : cut[k];
    const BackResult r = backward_scan(sg, top, cut[k], klo[top], khi[top], klo, khi, true, stored_from);
    recomputed += r.computed;
    if (r.empty_at) empty_at = r.empty_at;
    else if (r.merged) empty_at = back[k].empty_at;  // the speculative scan's sets (and its empty one) are true
  }
  computed += recomputed;
  return empty_at;
}

// Forward pass from s_0 = s_start through the controllable sets: the greedy largest u per stage.
// Part k covers s_i for i in (cut[k], cut[k+1]]; all but the first start from s_{cut[k]} = hi.
void full_forward(const Stages& sg, const std::vector<std::size_t>& cut, const std::vector<double>& klo,
                  const std::vector<double>& khi, std::vector<double>& s, std::size_t& computed, std::size_t& recomputed) {
  const std::size_t parts = cut.size() - 1;
  s[0] = sg.s_start;
  run_parts(parts, [&](std::size_t k) {
    const std::size_t b = cut[k];
    (void)forward_scan(sg, b, cut[k + 1], k == 0 ? sg.s_start : khi[b], klo, khi, s, false);
  });
  computed += sg.n - 1;
  for (std::size_t k = 1; k < parts; ++k) {
    // s at the cut as the scan below computed it (stored by the part below); rerun until it merges.
    const std::size_t b = cut[k];
    const std::size_t r = forward_scan(sg, b, cut[k + 1], s[b], klo, khi, s, true);
    recomputed += r;
    computed += r;
  }
}

bool start_outside(const Stages& sg, const std::vector<double>& klo, const std::vector<double>& khi) {
  return sg.s_start > khi[0] * (1 + 1e-9) + 1e-18 || sg.s_start < klo[0] * (1 - 1e-9) - 1e-18;
}

void set_infeasible(GridPlan& out, std::size_t at) {
  out.status = GridStatus::infeasible;
  out.fail_index = at;
  out.s.clear();
  out.u.clear();
  out.dt_s.clear();
  out.time_s = 0;
}

// u_i = (s_{i+1} - s_i)/D_i and dt_i = 2 dx_i/(v_i + v_{i+1}) on the intervals [from, to).
void interval_values(const Stages& sg, std::size_t from, std::size_t to, GridPlan& out) {
  const auto& x = sg.gp.x_m;
  double sq = std::sqrt(out.s[from]);
  for (std::size_t i = from; i < to; ++i) {
    const double D = sg.D(i), sq1 = std::sqrt(out.s[i + 1]);
    out.u[i] = (out.s[i + 1] - out.s[i]) / D;
    const double vs = sq + sq1;
    out.dt_s[i] = vs > 0 ? 2 * (x[i + 1] - x[i]) / vs : inf;
    sq = sq1;
  }
}
// time = dt_0 + dt_1 + ... in this order (the sum's bits depend on it).
double total_time(const std::vector<double>& dt) {
  double t = 0;
  for (double d : dt) t += d;
  return t;
}

void check_problem(const GridProblem& gp) {
  const std::size_t n = gp.x_m.size();
  if (n < 2 || gp.slope.size() != n || gp.curvature_1_m.size() != n || gp.tolerance_m.size() != n)
    throw InputError("GridProblem.x_m", std::to_string(n) + " knots",
                     "needs >= 2 knots and one GridProblem.slope, GridProblem.curvature_1_m and GridProblem.tolerance_m per knot");
  if (!gp.acceleration_m_s2.empty() && gp.acceleration_m_s2.size() != n)
    throw InputError("GridProblem.acceleration_m_s2", std::to_string(gp.acceleration_m_s2.size()) + " accelerations",
                     "needs one per knot of GridProblem.x_m (or none)");
}

void full_pass(const Stages& sg, unsigned threads, GridPlan& out) {
  const std::size_t n = sg.n;
  out.status = GridStatus::ok;
  out.fail_index = 0;
  out.recomputed_knots = 0;
  out.computed_knots = 0;
  out.changed_from = 0;
  out.changed_to = n;
  out.time_s = 0;
  const std::vector<std::size_t> cut = grid_cuts(n, threads);
  out.k_lo.resize(n);
  out.k_hi.resize(n);
  std::size_t recomputed = 0;
  const std::optional<std::size_t> empty_at = full_backward(sg, cut, out.k_lo, out.k_hi, out.computed_knots, recomputed);
  out.recomputed_knots = recomputed;
  if (empty_at || start_outside(sg, out.k_lo, out.k_hi)) return set_infeasible(out, empty_at ? *empty_at : 0);
  out.s.resize(n);
  out.u.resize(n - 1);
  out.dt_s.resize(n - 1);
  full_forward(sg, cut, out.k_lo, out.k_hi, out.s, out.computed_knots, recomputed);
  out.recomputed_knots = recomputed;
  interval_values(sg, 0, n - 1, out);
  out.time_s = total_time(out.dt_s);
}

// ---- The incremental pass (replan_on_grid) ----
//
// The old plan in `out` is the plan of a problem that differs from the new one only in T at the
// knots `changed`. Stage i's data (its rows and limits) are those of knots i and i+1, so the stage
// functions K_i = F_i(K_{i+1}) and s_{i+1} = g_i(s_i; K_{i+1}) changed only for i in {c-1, c}, c in
// changed (the dirty stages). Both scans forget where their input came from (docs/topp.md, "Two
// threads"), so:
//   backward: K_i is the old K_i for every i above the highest dirty stage; from there down the sets
//     are recomputed, and as soon as a set equals the old one bit for bit and the stage below is not
//     dirty, every set below is the old one too (the same function of the same input) until the next
//     dirty stage, where the walk resumes from the stored (true) set above it;
//   forward: g_i changed where stage i is dirty or K_{i+1} changed; s is the old s up to the first
//     such stage, recomputed from there until an s_{i+1} equals the old one bit for bit with stage
//     i+1 not changed, and the same again from the next changed stage.
// Empty sets are found as the full pass finds them: the sets above the walk's are the old (non-empty)
// ones, so the walk's first empty set is the highest one, the full pass's fail_index.

// Inclusive index runs [lo, hi], sorted, disjoint and not adjacent.
struct Run {
  std::size_t lo, hi;
};
void add_run(std::vector<Run>& runs, std::size_t lo, std::size_t hi) {
  if (!runs.empty() && lo <= runs.back().hi + 1) runs.back().hi = std::max(runs.back().hi, hi);
  else runs.push_back({lo, hi});
}
// Merges a list of runs sorted by lo (overlapping allowed) into disjoint, non-adjacent runs.
std::vector<Run> merge_runs(std::vector<Run> in) {
  std::sort(in.begin(), in.end(), [](const Run& a, const Run& b) { return a.lo < b.lo; });
  std::vector<Run> out;
  for (const Run& r : in) add_run(out, r.lo, r.hi);
  return out;
}

struct WalkResult {
  bool completed = true;                // false: the budget of knots ran out (the sets are then garbage)
  std::optional<std::size_t> empty_at;  // the highest empty set
  std::vector<Run> k_changed;           // runs of knots whose K may differ from the old one
};

// The backward walk over the dirty stages `dirty` (ascending), within `budget` knots computed.
WalkResult backward_walk(const Stages& sg, const std::vector<Run>& dirty, std::vector<double>& klo,
                         std::vector<double>& khi, std::size_t budget, std::size_t& computed) {
  WalkResult res;
  std::vector<Run> changed;  // collected top-down, reversed at the end
  for (std::size_t r = dirty.size(); r-- > 0;) {
    std::size_t lo_run = dirty[r].lo;  // the lowest dirty stage of the stretch being walked
    std::size_t i = dirty[r].hi;
    std::size_t diff_lo = 0, diff_hi = 0;
    bool any_diff = false;
    for (;;) {
      if (computed++ >= budget) {
        res.completed = false;
        return res;
      }
      double lo, hi;
      if (!controllable_set(sg, i, klo[i + 1], khi[i + 1], std::sqrt(std::max(khi[i + 1], 0.0)), lo, hi)) {
        res.empty_at = i;
        return res;  // (the changed runs do not matter: the plan is infeasible)
      }
      const bool same = same_bits(lo, klo[i]) && same_bits(hi, khi[i]);
      if (!same) {
        klo[i] = lo;
        khi[i] = hi;
        if (!any_diff) diff_hi = i;
        diff_lo = i;
        any_diff = true;
      }
      if (i == 0) break;
      if (i - 1 >= lo_run) {  // the stage below is dirty: go on
        --i;
        continue;
      }
      if (r > 0 && i - 1 <= dirty[r - 1].hi) {  // the next dirty stretch begins right below
        lo_run = dirty[--r].lo;
        --i;
        continue;
      }
      if (same) break;  // K_i is the old set and the stages below are not dirty: the old sets hold
      --i;
    }
    if (any_diff) changed.push_back({diff_lo, diff_hi});
  }
  std::reverse(changed.begin(), changed.end());
  res.k_changed = std::move(changed);
  return res;
}

// The forward walk over the stages `dirty` (ascending): s from the stored s at each run's start.
// Returns the knots whose s changed as [from, to) (from = to: none), or false if the budget ran out.
bool forward_walk(const Stages& sg, const std::vector<Run>& dirty, const std::vector<double>& klo,
                  const std::vector<double>& khi, std::vector<double>& s, std::size_t budget, std::size_t& computed,
                  std::size_t& from, std::size_t& to) {
  from = to = 0;
  bool any = false;
  const std::size_t last_stage = sg.n - 2;
  for (std::size_t r = 0; r < dirty.size(); ++r) {
    std::size_t hi_run = dirty[r].hi, i = dirty[r].lo;
    for (;;) {
      if (computed++ >= budget) return false;
      const double sn = forward_step(sg, i, s[i], std::sqrt(s[i]), klo[i + 1], khi[i + 1]);
      const bool same = same_bits(sn, s[i + 1]);
      if (!same) {
        s[i + 1] = sn;
        if (!any) from = i + 1;
        to = i + 2;
        any = true;
      }
      if (i == last_stage) break;
      if (i + 1 <= hi_run) {  // the next stage is dirty
        ++i;
        continue;
      }
      if (r + 1 < dirty.size() && i + 1 >= dirty[r + 1].lo) {  // the next dirty run begins there
        hi_run = dirty[++r].hi;
        ++i;
        continue;
      }
      if (same) break;  // s_{i+1} is the old one and stage i+1 is not dirty
      ++i;
    }
  }
  return true;
}

bool incremental_pass(const Stages& sg, std::span<const std::size_t> changed, unsigned threads, GridPlan& out) {
  const std::size_t n = sg.n;
  // With several threads the full pass splits; the incremental walk runs on one thread, and is
  // abandoned (the full pass then runs) once it has computed as many knots as a part of the split.
  const std::size_t parts = grid_cuts(n, threads).size() - 1;
  const std::size_t budget = parts > 1 ? (n - 1) / parts : std::numeric_limits<std::size_t>::max();
  std::vector<Run> dirty;  // stages i whose data changed: i = c - 1 and c (stage n-1 does not exist)
  for (std::size_t j = 0; j < changed.size(); ++j) {
    const std::size_t c = changed[j];
    if (c >= n || (j > 0 && c <= changed[j - 1]))
      throw InputError("changed", std::to_string(c),
                       "strictly increasing knot indices below the grid's " + std::to_string(n) + " knots");
    add_run(dirty, c > 0 ? c - 1 : 0, std::min(c, n - 2));
  }
  out.recomputed_knots = 0;
  out.computed_knots = 0;
  out.changed_from = out.changed_to = 0;
  if (dirty.empty()) return true;
  // Every dirty stage is computed: when they alone exceed the budget, the split full pass is faster.
  std::size_t dirty_stages = 0;
  for (const Run& d : dirty) dirty_stages += d.hi - d.lo + 1;
  if (dirty_stages >= budget) return false;
  const WalkResult back = backward_walk(sg, dirty, out.k_lo, out.k_hi, budget, out.computed_knots);
  if (!back.completed) return false;
  if (back.empty_at || start_outside(sg, out.k_lo, out.k_hi)) {
    set_infeasible(out, back.empty_at ? *back.empty_at : 0);
    return true;
  }
  std::vector<Run> fdirty = dirty;
  for (const Run& k : back.k_changed)  // K_j feeds g_{j-1} (K_0 only the start's check)
    if (k.hi > 0) fdirty.push_back({k.lo > 0 ? k.lo - 1 : 0, k.hi - 1});
  fdirty = merge_runs(std::move(fdirty));
  std::size_t from = 0, to = 0;
  // The forward walk's budget: as many knots again (saturating: no budget on one thread).
  const std::size_t fbudget = budget > std::numeric_limits<std::size_t>::max() - out.computed_knots
                                  ? budget
                                  : budget + out.computed_knots;
  if (!forward_walk(sg, fdirty, out.k_lo, out.k_hi, out.s, fbudget, out.computed_knots, from, to)) {
    // The sets are final; only the forward pass runs again, whole (split).
    const std::vector<std::size_t> cut = grid_cuts(n, threads);
    std::size_t recomputed = 0;
    full_forward(sg, cut, out.k_lo, out.k_hi, out.s, out.computed_knots, recomputed);
    out.recomputed_knots = recomputed;
    from = 0;
    to = n;
  }
  out.changed_from = from;
  out.changed_to = to;
  if (from < to) {
    interval_values(sg, from > 0 ? from - 1 : 0, std::min(to, n - 1), out);
    out.time_s = total_time(out.dt_s);
  }
  return true;
}

}  // namespace

GridPlan plan_on_grid(const Probe& p, const GridProblem& gp, const GridLimits& lim) {
  GridPlan out;
  plan_on_grid(p, gp, lim, out);
  return out;
}

void plan_on_grid(const Probe& p, const GridProblem& gp, const GridLimits& lim, GridPlan& out) {
  check_problem(gp);
  full_pass(Stages(p, gp, lim), lim.threads, out);
}

void replan_on_grid(const Probe& p, const GridProblem& gp, const GridLimits& lim, std::span<const std::size_t> changed,
                    GridPlan& out) {
  check_problem(gp);
  const std::size_t n = gp.x_m.size();
  const Stages sg(p, gp, lim);
  const bool have_old = out.status == GridStatus::ok && out.s.size() == n && out.k_lo.size() == n &&
                        out.k_hi.size() == n && out.u.size() == n - 1 && out.dt_s.size() == n - 1;
  if (have_old && incremental_pass(sg, changed, lim.threads, out)) return;
  full_pass(sg, lim.threads, out);
}

}  // namespace scanbound

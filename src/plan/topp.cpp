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
#include <algorithm>
#include <cmath>
#include <limits>

#include "scanbound/deviation.hpp"
#include "scanbound/error.hpp"
#include "scanbound/plan.hpp"

namespace scanbound {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

struct Row {
  double alpha, beta, gamma;  // alpha s + beta u <= gamma
};

// The two deviation rows of knot p in the variables (s_p, u): a s_p + b u <= c.
struct KnotRows {
  double a1, b1, c1;  // e >= -T side (tangent)
  double a2, b2, c2;  // e <= T side (chord)
};
KnotRows knot_rows(const LocalModel& mc, double g, double c, double T, double r, double S1, double S2) {
  // r: tangent point (> 0); [S1, S2]: the range of s at this knot, for the chord (S2 > 0).
  const double G = std::fabs(g), C = g < 0 ? -c : c;
  KnotRows k{};
  const double sr = std::sqrt(r);
  // tau G sqrt(s) + k C s + k G u <= T, tangent: (tau G/(2 sqrt r) + k C) s + k G u <= T - tau G sqrt(r)/2
  k.a1 = (mc.tau_s > 0 ? mc.tau_s * G / (2 * sr) : 0.0) + mc.k_s2 * C;
  k.b1 = mc.k_s2 * G;
  k.c1 = T - (mc.tau_s > 0 ? mc.tau_s * G * sr / 2 : 0.0);
  // -(tau G sqrt(s) + k C s + k G u) <= T with the chord sqrt(s) >= b + m s on [S1, S2],
  // m = 1/(sqrt S1 + sqrt S2), b = sqrt(S1 S2) m:  (-tau G m - k C) s - k G u <= T + tau G b
  const double q1 = std::sqrt(std::max(S1, 0.0)), q2 = std::sqrt(std::max(S2, 0.0));
  const double m = q1 + q2 > 0 ? 1 / (q1 + q2) : 0.0, b = q1 * q2 * m;
  k.a2 = -(mc.tau_s > 0 ? mc.tau_s * G * m : 0.0) - mc.k_s2 * C;
  k.b2 = -mc.k_s2 * G;
  k.c2 = T + (mc.tau_s > 0 ? mc.tau_s * G * b : 0.0);
  return k;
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

struct StageRows {
  Row rows[12];
  int n = 0;
  void add(double a, double b, double c) { rows[n++] = {a, b, c}; }
};

// Interval of s for which some u satisfies all rows (Fourier-Motzkin). Returns false if empty.
bool project(const StageRows& st, double& lo, double& hi) {
  lo = 0;
  hi = inf;
  for (int j = 0; j < st.n; ++j) {
    const Row& r = st.rows[j];
    if (r.beta != 0) continue;
    if (r.alpha > 0) hi = std::min(hi, r.gamma / r.alpha);
    else if (r.alpha < 0) lo = std::max(lo, r.gamma / r.alpha);
    else if (r.gamma < 0) return false;
  }
  // Each row with beta != 0 as a bound u <= P - Q s (beta > 0) or u >= P - Q s (beta < 0).
  double Pu[12], Qu[12], Pl[12], Ql[12];
  int nu = 0, nl = 0;
  for (int j = 0; j < st.n; ++j) {
    const Row& r = st.rows[j];
    if (r.beta > 0) {
      Pu[nu] = r.gamma / r.beta;
      Qu[nu++] = r.alpha / r.beta;
    } else if (r.beta < 0) {
      Pl[nl] = r.gamma / r.beta;
      Ql[nl++] = r.alpha / r.beta;
    }
  }
  for (int j = 0; j < nl; ++j) {
    for (int m = 0; m < nu; ++m) {
      // Pl - Ql s <= Pu - Qu s  <=>  (Qu - Ql) s <= Pu - Pl
      const double A = Qu[m] - Ql[j], B = Pu[m] - Pl[j];
      const double scale = 1e-12 * (std::fabs(Pu[m]) + std::fabs(Pl[j]));
      if (A > 0) hi = std::min(hi, (B + scale) / A);
      else if (A < 0) lo = std::max(lo, (B + scale) / A);
      else if (B < -scale) return false;
    }
  }
  return lo <= hi * (1 + 1e-12) + 1e-300;
}

// Range of u at fixed s.
void u_range(const StageRows& st, double s, double& ulo, double& uhi) {
  ulo = -inf;
  uhi = inf;
  for (int j = 0; j < st.n; ++j) {
    const Row& r = st.rows[j];
    if (r.beta > 0) uhi = std::min(uhi, (r.gamma - r.alpha * s) / r.beta);
    else if (r.beta < 0) ulo = std::max(ulo, (r.gamma - r.alpha * s) / r.beta);
  }
}

}  // namespace

double static_velocity_limit(const Probe& p, DeviationMeasure m, double slope, double curvature, double tol) {
  return static_limit(local_model(p, m), slope, curvature, tol);
}

namespace {

// The stages of a grid problem: the limits and, per stage i (the interval [x_i, x_{i+1}]), the
// rows of its polyhedron in (s_i, u_i).
struct Stages {
  const GridProblem& gp;
  LocalModel mc;
  std::size_t n;
  double smax, vmin2, amax, s_start, s_end, x0, L, rfloor;
  bool per_knot_a;

  Stages(const Probe& p, const GridProblem& g, const GridLimits& lim)
      : gp(g), mc(local_model(p, lim.measure)), n(g.x_m.size()),
        smax(lim.max_velocity_m_s * lim.max_velocity_m_s),
        vmin2(lim.min_velocity_m_s * lim.min_velocity_m_s),
        amax(lim.max_acceleration_m_s2),
        s_start(lim.start_velocity_m_s * lim.start_velocity_m_s),
        s_end(lim.end_velocity_m_s * lim.end_velocity_m_s),
        x0(g.x_m.front()), L(g.x_m.back() - g.x_m.front()), rfloor(1e-14 * smax),
        per_knot_a(!g.acceleration_m_s2.empty()) {}

  double D(std::size_t i) const { return 2 * (gp.x_m[i + 1] - gp.x_m[i]); }
  // v_min holds except where the start/end velocity cannot reach it at a_max.
  double s_lo_at(std::size_t i) const {
    const double xi = gp.x_m[i] - x0;
    return std::min({vmin2, s_start + 2 * amax * xi, s_end + 2 * amax * (L - xi)});
  }
  KnotRows rows_at(std::size_t i, double r, double S1, double S2) const {
    return knot_rows(mc, gp.slope[i], gp.curvature_1_m[i], gp.tolerance_m[i], std::max(r, rfloor), S1, S2);
  }
  double a_of(std::size_t i) const {
    return per_knot_a ? std::min({amax, gp.acceleration_m_s2[i], gp.acceleration_m_s2[i + 1]}) : amax;
  }
  // Stage i with the rows ki of knot i, kn of knot i+1 and s_{i+1} = s + D u in [klo, khi].
  void build(std::size_t i, const KnotRows& ki, const KnotRows& kn, double klo, double khi, StageRows& st) const {
    const double d = D(i);
    const double ai = a_of(i);
    st.n = 0;
    st.add(0, 1, ai);
    st.add(0, -1, ai);
    st.add(1, 0, smax);
    st.add(-1, 0, -s_lo_at(i));
    st.add(1, d, khi);
    st.add(-1, -d, -klo);
    st.add(ki.a1, ki.b1, ki.c1);
    st.add(ki.a2, ki.b2, ki.c2);
    // knot i+1 with s_{i+1} = s + D u:  a (s + D u) + b u <= c
    st.add(kn.a1, kn.a1 * d + kn.b1, kn.c1);
    st.add(kn.a2, kn.a2 * d + kn.b2, kn.c2);
  }
};

// K_i = [klo_i, khi_i] from K_{i+1}; false when it is empty.
bool controllable_set(const Stages& sg, std::size_t i, std::vector<double>& klo, std::vector<double>& khi) {
  StageRows st;
  const double D = sg.D(i);
  const double rh = std::min(sg.smax, khi[i + 1] + D * sg.amax);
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
    sg.build(i, sg.rows_at(i, r, 0, rh), sg.rows_at(i + 1, std::min(r, khi[i + 1]), 0, khi[i + 1]), klo[i + 1], khi[i + 1], st);
    found = project(st, lo, hi);
    if (sg.mc.tau_s == 0) break;  // form-lag: the rows do not depend on r
  }
  if (!found) return false;
  if (sg.mc.tau_s > 0) {
    for (int pass = 0; pass < 2 && hi > 0; ++pass) {
      double ulo, uhi;
      u_range(st, hi, ulo, uhi);
      const double s1 = std::clamp(hi + D * std::max(uhi, ulo), klo[i + 1], khi[i + 1]);
      const double n1lo = std::max(klo[i + 1], hi - D * sg.amax);
      sg.build(i, sg.rows_at(i, hi, hi, rh), sg.rows_at(i + 1, s1, n1lo, khi[i + 1]), klo[i + 1], khi[i + 1], st);
      st.add(-1, 0, -hi);
      double lo2, hi2;
      if (!project(st, lo2, hi2) || hi2 < hi) break;
      const bool moved = hi2 > hi * (1 + 1e-12);
      hi = hi2;
      if (!moved) break;  // the refined rows did not move the end point: a second pass cannot either
    }
  }
  const double slo = sg.s_lo_at(i);
  if (klo[i + 1] > 0 || slo > 0) {
    const double rl = std::max(slo, klo[i + 1] - D * sg.amax);
    sg.build(i, sg.rows_at(i, rl, 0, rh), sg.rows_at(i + 1, klo[i + 1], 0, khi[i + 1]), klo[i + 1], khi[i + 1], st);
    double lo2, hi2;
    if (!project(st, lo2, hi2)) return false;
    lo = lo2;
  } else {
    lo = 0;  // s = 0, u = 0 is feasible (e = 0) and reaches 0 in K_{i+1}
  }
  if (lo > hi * (1 + 1e-12) + 1e-300) return false;
  klo[i] = lo;
  khi[i] = std::max(lo, hi);
  return true;
}

// Forward pass from s_0 = s_start through the controllable sets: the greedy largest u per stage.
void forward_pass(const Stages& sg, const std::vector<double>& klo, const std::vector<double>& khi, GridPlan& out) {
  const std::size_t n = sg.n;
  StageRows st;
  out.s.resize(n);
  out.u.resize(n - 1);
  out.s[0] = sg.s_start;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double si = out.s[i];
    const double D = sg.D(i);
    // Knot i exactly (tangent and chord at s_i); knot i+1 with the chord over the s_{i+1} that
    // |u| <= a_max allows and the tangent refined at the resulting s_{i+1}.
    const KnotRows ki = sg.rows_at(i, si, si, std::max(si, sg.rfloor));
    const double n1lo = std::max(0.0, si - D * sg.amax), n1hi = std::min(sg.smax, si + D * sg.amax);
    double r1 = std::min(n1hi, khi[i + 1]), u = 0;
    for (int pass = 0; pass < (sg.mc.tau_s > 0 ? 3 : 1); ++pass) {
      sg.build(i, ki, sg.rows_at(i + 1, r1, n1lo, n1hi), klo[i + 1], khi[i + 1], st);
      double ulo, uhi;
      u_range(st, si, ulo, uhi);
      u = std::max(uhi, ulo);  // uhi >= ulo up to rounding when s_i lies in K_i
      r1 = std::max(si + D * u, 0.0);
    }
    double sn = std::clamp(si + D * u, klo[i + 1], khi[i + 1]);
    if (i + 2 == n) sn = sg.s_end;
    sn = std::max(sn, 0.0);
    out.s[i + 1] = sn;
    out.u[i] = (sn - si) / D;
  }
  double t = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double vs = std::sqrt(out.s[i]) + std::sqrt(out.s[i + 1]);
    t += vs > 0 ? 2 * (sg.gp.x_m[i + 1] - sg.gp.x_m[i]) / vs : inf;
  }
  out.time_s = t;
}

}  // namespace

GridPlan plan_on_grid(const Probe& p, const GridProblem& gp, const GridLimits& lim) {
  const std::size_t n = gp.x_m.size();
  GridPlan out;
  if (n < 2 || gp.slope.size() != n || gp.curvature_1_m.size() != n || gp.tolerance_m.size() != n)
    throw InputError("GridProblem.x_m", std::to_string(n) + " knots",
                     "needs >= 2 knots and one GridProblem.slope, GridProblem.curvature_1_m and GridProblem.tolerance_m per knot");
  if (!gp.acceleration_m_s2.empty() && gp.acceleration_m_s2.size() != n)
    throw InputError("GridProblem.acceleration_m_s2", std::to_string(gp.acceleration_m_s2.size()) + " accelerations",
                     "needs one per knot of GridProblem.x_m (or none)");
  const Stages sg(p, gp, lim);
  // Backward pass: K_{N-1} = {s_end}, then K_i from K_{i+1}; empty: infeasible at knot i.
  std::vector<double> klo(n), khi(n);
  klo[n - 1] = khi[n - 1] = sg.s_end;
  for (std::size_t i = n - 1; i-- > 0;)
    if (!controllable_set(sg, i, klo, khi)) {
      out.status = GridStatus::infeasible;
      out.fail_index = i;
      return out;
    }
  if (sg.s_start > khi[0] * (1 + 1e-9) + 1e-18 || sg.s_start < klo[0] * (1 - 1e-9) - 1e-18) {
    out.status = GridStatus::infeasible;
    out.fail_index = 0;
    return out;
  }
  forward_pass(sg, klo, khi, out);
  return out;
}

}  // namespace scanbound

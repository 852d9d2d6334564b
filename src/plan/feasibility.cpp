// Step 2 of plan_scan: what no plan can meet, found before planning: steps in the profile and knots
// that no admissible velocity and acceleration keep within the tolerance.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plan/steps.hpp"

namespace scanbound::plan_steps {

namespace {

struct Step {
  double height = 0, at = nan;  // remainder J [m] and where [m]
};

// Samples as given (or their tip envelope) have no slope of their own between samples: there the
// rise of an interval is compared with what the chord slopes of its two neighbours predict, each
// and their mean, and the smallest remainder counts:
//   J_i = min(|dz_i - dx_i (m_{i-1} + m_{i+1})/2|, |dz_i - dx_i m_{i-1}|, |dz_i - dx_i m_{i+1}|)
// (m = chord slope; the first is O(dx^3) times the third derivative for smooth data). A step
// disagrees with both neighbours; a kink (the slope changes at a sample: a polyline, a coarse
// profile) agrees with the neighbour on its own leg and is not a step: its deviation vanishes
// with the speed. The first and last interval have one neighbour only, which cannot tell a kink
// from a step; they are left to the verification.
Step largest_sample_step(const PlanContext& cx, const SampledProfile& vp) {
  Step worst;
  const auto& X = vp.x;
  const auto& Z = vp.z;
  const double xend = cx.x0 + cx.L * (1 + 1e-12);
  auto chord = [&](std::size_t i) { return (Z[i + 1] - Z[i]) / (X[i + 1] - X[i]); };
  for (std::size_t i = 1; i + 2 < X.size() && X[i + 2] <= xend; ++i) {
    const double dx = X[i + 1] - X[i], dz = Z[i + 1] - Z[i], ml = chord(i - 1), mr = chord(i + 1);
    const double J = std::min({std::fabs(dz - dx * (ml + mr) / 2), std::fabs(dz - dx * ml), std::fabs(dz - dx * mr)});
    if (J > worst.height) worst = {J, 0.5 * (X[i] + X[i + 1])};
  }
  return worst;
}

// Hermite's rule (a smooth profile with its own slope and curvature: analytic, or the mean line):
//   z_{i+1} - z_i = dx (z'_i + z'_{i+1})/2 - dx^2 (z''_{i+1} - z''_i)/12 + O(dx^5).
Step largest_smooth_step(const PlanContext& cx) {
  Step worst;
  double zprev = cx.surf.height(cx.x[0]);
  for (std::size_t i = 0; i + 1 < cx.x.size(); ++i) {
    const double dx = cx.x[i + 1] - cx.x[i];
    const double zn = cx.surf.height(cx.x[i + 1]);
    const double J = std::fabs(zn - zprev - dx * (cx.g[i] + cx.g[i + 1]) / 2 + dx * dx * (cx.c[i + 1] - cx.c[i]) / 12);
    if (J > worst.height) worst = {J, 0.5 * (cx.x[i] + cx.x[i + 1])};
    zprev = zn;
  }
  return worst;
}

// Hermite's remainder of one interval [a, b] split into `parts` equal parts, the largest part's, from
// the surface's own height, slope and curvature.
double largest_part_remainder(const Surface& s, double a, double b, int parts) {
  double worst = 0, x0 = a, z0 = s.height(a), g0 = s.slope(a), c0 = s.curvature(a);
  for (int k = 1; k <= parts; ++k) {
    const double x1 = k == parts ? b : a + (b - a) * k / parts, dx = x1 - x0;
    const double z1 = s.height(x1), g1 = s.slope(x1), c1 = s.curvature(x1);
    worst = std::max(worst, std::fabs(z1 - z0 - dx * (g0 + g1) / 2 + dx * dx * (c1 - c0) / 12));
    x0 = x1, z0 = z1, g0 = g1, c0 = c1;
  }
  return worst;
}

// Smallest |e| achievable at one knot under the local model for v^2 in [s_lo, s_hi], |a| <= a_max:
//   e = -(tau G r + k C r^2 + k G a),  r = v.  Over a, |e| >= max(0, |tau G r + k C r^2| - |k| G a_max);
//   over r, |tau G r + k C r^2| is smallest at an end of [r_lo, r_hi] or at its root r = -tau G/(k C).
double smallest_knot_deviation(double tau, double k, double g, double c, double s_lo, double s_hi, double amax) {
  const double G = std::fabs(g), C = g < 0 ? -c : c;
  auto f = [&](double r) { return std::max(0.0, std::fabs(tau * G * r + k * C * r * r) - std::fabs(k) * G * amax); };
  const double rlo = std::sqrt(s_lo), rhi = std::sqrt(s_hi);
  double best = std::min(f(rlo), f(rhi));
  if (k * C != 0) {
    const double root = -tau * G / (k * C);
    if (root > rlo && root < rhi) best = std::min(best, f(root));
  }
  return best;
}

}  // namespace

// A height change over an interval that slope and curvature do not account for, checked on the
// profile the deviation is verified against. A remainder J is a jump; the indicated height is
// continuous, so |e| >= J/2 there at any speed (for samples linear between them: at any speed that
// crosses the interval in less than about 1/w_n, i.e. every usable one).
std::optional<Infeasibility> find_step(const PlanContext& cx) {
  const auto& in = cx.in;
  const SampledProfile* vp = cx.va == VerifyAgainst::mean_line ? nullptr : cx.vsurf.sampled();
  const Step worst = vp ? largest_sample_step(cx, *vp) : largest_smooth_step(cx);
  if (!(worst.height / 2 > in.tolerance_m)) return std::nullopt;
  Infeasibility r;
  r.position_m = r.from_m = r.to_m = worst.at;
  r.smallest_deviation_m = worst.height / 2;
  const std::string what = cx.va == VerifyAgainst::tip_envelope ? "the tip envelope of the profile" : "the profile";
  const bool tip_helps = cx.va == VerifyAgainst::profile && cx.sampled;
  const std::string todo =
      tip_helps ? "Give the stylus tip's radius (PlanInput.tip_radius_m, or tip_radius in the probe file): a ball bridges a step "
                  "with an arc, which can be followed; or raise the tolerance above " + q_len(worst.height / 2) + "."
                : "Raise the tolerance above " + q_len(worst.height / 2) + ".";
  if (tip_helps) r.remedies.push_back(PlanRemedy::give_tip_radius);
  r.remedies.push_back(PlanRemedy::raise_tolerance);
  r.message = fmt::format(
      "infeasible: {} steps by about {} at x = {} (a jump within one sample interval that its neighbours' "
      "slopes do not account for); the indicated height is continuous, so the verified deviation there is "
      "at least {} at any usable speed, above the tolerance {}. {}",
      what, q_len(worst.height), q_len(worst.at), q_len(worst.height / 2), q_len(in.tolerance_m), todo);
  return r;
}

// Before a smooth surface (analytic, or the mean line) is called discontinuous, the grid is refined.
// Hermite's remainder J of an interval is O(dx^5) where the profile is smooth, O(dx^2) where its
// curvature jumps (the ends of paper-arc's raised cosine), O(dx) at a kink, and stays about the jump
// at a step. The worst interval is split into 32 parts (J_32: the largest part's remainder): J_32 <
// J/4 means the surface is continuous there and only the grid too coarse for the tolerance. The
// observed order p = log(J/J_32)/log 32, clamped to [1, 5], gives the knots whose remainder is the
// tolerance (half of what find_step refuses): n' - 1 = 1.2 (n - 1) (J/tol)^(1/p).
std::optional<GridRefinement> grid_refinement(const PlanContext& cx) {
  if (cx.va != VerifyAgainst::mean_line && cx.vsurf.sampled()) return std::nullopt;  // samples: find_step's own test
  const Step worst = largest_smooth_step(cx);
  const double tol = cx.in.tolerance_m;
  if (!(worst.height / 2 > tol)) return std::nullopt;
  const auto it = std::upper_bound(cx.x.begin(), cx.x.end(), worst.at);
  if (it == cx.x.begin() || it == cx.x.end()) return std::nullopt;
  const double a = *(it - 1), b = *it;
  constexpr int parts = 32;
  const double J32 = largest_part_remainder(cx.surf, a, b, parts);
  if (!(J32 < worst.height / 4)) return std::nullopt;  // a step: find_step says so
  GridRefinement g;
  g.position_m = worst.at;
  g.remainder_m = worst.height;
  g.order = std::clamp(std::log(worst.height / std::max(J32, 1e-300)) / std::log(double(parts)), 1.0, 5.0);
  const double n = static_cast<double>(cx.x.size());
  g.grid_points_needed = 1.2 * (n - 1) * std::pow(worst.height / tol, 1 / g.order) + 1;
  return g;
}

std::optional<Infeasibility> find_unreachable_knots(const PlanContext& cx) {
  const auto& in = cx.in;
  const double s_start = in.start_velocity_m_s * in.start_velocity_m_s, s_end = in.end_velocity_m_s * in.end_velocity_m_s;
  const double vmin2 = in.min_velocity_m_s * in.min_velocity_m_s, smax = in.max_velocity_m_s * in.max_velocity_m_s;
  double worst = 0, at = nan, from = nan, to = nan;
  for (std::size_t i = 0; i < cx.x.size(); ++i) {
    // v_min holds except where the start/end velocity cannot reach it at a_max (as in the TOPP pass).
    const double xi = cx.x[i] - cx.x0;
    const double slo = std::min({vmin2, s_start + 2 * in.max_acceleration_m_s2 * xi,
                                 s_end + 2 * in.max_acceleration_m_s2 * (cx.L - xi)});
    const double d = smallest_knot_deviation(cx.mc.tau_s, cx.mc.k_s2, cx.g[i], cx.c[i], slo, smax, in.max_acceleration_m_s2);
    if (d > in.tolerance_m) {
      if (!std::isfinite(from)) from = cx.x[i];
      to = cx.x[i];
      if (d > worst) {
        worst = d;
        at = cx.x[i];
      }
    }
  }
  if (!(worst > 0)) return std::nullopt;
  Infeasibility r;
  r.position_m = at;
  r.from_m = from;
  r.to_m = to;
  r.smallest_deviation_m = worst;
  r.remedies = {PlanRemedy::lower_min_velocity, PlanRemedy::raise_tolerance};
  r.message = fmt::format(
      "infeasible: from x = {} to {} no velocity >= the minimum {} keeps the local-model deviation "
      "within {}; the worst place is x = {}, where the smallest achievable deviation is {}. Lower "
      "PlanInput.min_velocity_m_s or raise PlanInput.tolerance_m above {}.",
      q_len(from), q_len(to), q_vel(in.min_velocity_m_s), q_len(in.tolerance_m), q_len(at), q_len(worst), q_len(worst));
  return r;
}

}  // namespace scanbound::plan_steps

// Step 1 of plan_scan: what "verified" means, the surface to plan against, the grid and the
// verification's time stepping. The math of each part is written where it is implemented.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/models.hpp"
#include "plan/steps.hpp"
#include "scanbound/budget.hpp"
#include "scanbound/filter.hpp"
#include "scanbound/units.hpp"

namespace scanbound::plan_steps {

std::string q_len(double v) { return format_quantity(v, Quantity::length); }
std::string q_vel(double v) { return format_quantity(v, Quantity::velocity); }

namespace {

// The verification is against the profile the probe meets: the surface as given (a sampled one
// linear between its samples), or, with a tip radius, that surface as the stylus ball meets it
// (its ISO 16610-41 upper envelope). Smoothing shapes the planning model only (its slope and
// curvature), unless mean-line verification is asked for.
VerifyAgainst requested_reference(const PlanInput& in) {
  if (in.verify_against != VerifyAgainst::automatic) return in.verify_against;
  return in.tip_radius_m ? VerifyAgainst::tip_envelope : VerifyAgainst::profile;
}

// Envelope points: the envelope consists of straight pieces and arcs of radius r; linear between
// points h apart it is followed to h^2/(8 r) on the arcs, kept below 1e-3 of the tolerance.
double envelope_spacing(const PlanContext& cx) {
  return cx.va == VerifyAgainst::tip_envelope ? std::sqrt(8 * *cx.in.tip_radius_m * 1e-3 * cx.in.tolerance_m) : 0.0;
}

// A sampled profile: the profile the probe meets (the samples, or their tip envelope) is verified
// against and, smoothed at the cutoff (ISO 16610-21 Gaussian mean line), planned on.
void sampled_surfaces(PlanContext& cx) {
  const auto& in = cx.in;
  const Surface& surface = cx.given;
  const SampledProfile* sp = surface.sampled();
  if (sp->x.size() < 2) throw InputError("SampledProfile.x", std::to_string(sp->x.size()) + " samples", "must have at least 2 samples");
  const double span = sp->x.back() - sp->x.front();
  if (cx.L > span * (1 + 1e-12))
    throw InputError("PlanInput.length_m", q_len(cx.L), fmt::format("is longer than the sampled profile ({})", q_len(span)));
  const double cutoff = in.cutoff_m.value_or(default_plan_cutoff_m);
  // The profile the probe meets: the samples, or their tip envelope (then planned on, smoothed, too).
  Surface met = surface;
  if (cx.va == VerifyAgainst::tip_envelope) {
    SampledProfile env = tip_envelope(*sp, *in.tip_radius_m, envelope_spacing(cx), 1e-3 * in.tolerance_m);
    const std::size_t points = env.x.size();
    met = sampled_surface(std::move(env), surface.description() + fmt::format(", envelope for a tip of radius {}", q_len(*in.tip_radius_m)));
    cx.reference = fmt::format("the profile as a stylus tip of radius {} meets it (ISO 16610-41 upper envelope of the samples, "
                               "at {} points, linear between them)", q_len(*in.tip_radius_m), points);
  }
  cx.vsurf = met;
  cx.surf = met;
  if (cutoff > 0) {
    if (cutoff > span)
      throw InputError("PlanInput.cutoff_m", q_len(cutoff),
                       fmt::format("is longer than the profile ({}){}: give a shorter PlanInput.cutoff_m, or 0 for no smoothing",
                                   q_len(span), in.cutoff_m ? "" : " (the default cutoff)"));
    GaussianFilterOptions fo;
    fo.cutoff_m = cutoff;
    cx.surf = detail::sampled_surface_on_checked_x(gaussian_filter(*met.sampled(), fo), met.description() + fmt::format(", Gaussian mean line at cutoff {}", q_len(cutoff)));
    cx.cutoff_m = cutoff;
    if (cx.va == VerifyAgainst::mean_line) {
      cx.vsurf = cx.surf;
      cx.reference = fmt::format("the ISO 16610-21 Gaussian mean line of the profile (cutoff {}), linearly interpolated: the "
                                 "smoothed planning profile, not the profile the probe meets (PlanInput.verify_against mean-line)", q_len(cutoff));
    }
  }
  if (cx.va == VerifyAgainst::mean_line && cx.cutoff_m == 0) cx.va = VerifyAgainst::profile;  // nothing smoothed: the same
}

// Automatic grid: 400 knots per shortest feature (an analytic surface's shortest period, a smoothed
// profile's cutoff), at least 2001, at most 400001; an unsmoothed sampled profile, or a smoothed
// one whose samples are coarser than that, is planned on its own samples.
void grid(PlanContext& cx) {
  const auto auto_knots = [&](double feat) {
    const double nf = std::isfinite(feat) && feat > 0 ? std::ceil(cx.L / (feat / 400)) + 1 : 0;
    return static_cast<std::size_t>(std::clamp(nf, 2001.0, 400001.0));
  };
  std::size_t samples_in_range = 0;
  if (cx.sampled)
    for (double xv : cx.surf.sampled()->x) samples_in_range += xv <= cx.x0 + cx.L * (1 + 1e-12);
  // The samples are the knots unless they are too few for a scan from rest to rest (two samples
  // would leave no interior knot to move at) or more than the smoothed profile needs.
  if (cx.sampled && !cx.in.grid_points && samples_in_range >= 3 &&
      (cx.cutoff_m == 0 || auto_knots(cx.cutoff_m) >= samples_in_range)) {
    for (double xv : cx.surf.sampled()->x)
      if (xv <= cx.x0 + cx.L * (1 + 1e-12)) cx.x.push_back(std::min(xv, cx.x0 + cx.L));
    if (cx.x.back() < cx.x0 + cx.L * (1 - 1e-12)) cx.x.push_back(cx.x0 + cx.L);
  } else {
    const std::size_t n = cx.in.grid_points ? *cx.in.grid_points
                                            : auto_knots(cx.sampled ? cx.cutoff_m : cx.given.shortest_feature());
    cx.x.resize(n);
    for (std::size_t i = 0; i < n; ++i) cx.x[i] = cx.x0 + cx.L * static_cast<double>(i) / static_cast<double>(n - 1);
  }
  const std::size_t n = cx.x.size();
  cx.g.resize(n);
  cx.c.resize(n);
  if (cx.surf.sampled()) {
    // A sampled surface's block slopes and curvatures are its slope() and curvature() to the bit
    // (one walk of the samples, surface.cpp); an analytic one's block sines may differ by ulps.
    cx.surf.slopes(cx.x, cx.g);
    cx.surf.curvatures(cx.x, cx.c);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      cx.g[i] = cx.surf.slope(cx.x[i]);
      cx.c[i] = cx.surf.curvature(cx.x[i]);
    }
  }
  if (cx.sampled && cx.cutoff_m > 0 && cx.va == VerifyAgainst::mean_line) {  // stepping of a smoothed profile (verify_with)
    cx.step_length_m = cx.cutoff_m / 300;
    cx.sample_dx_m = cx.surf.shortest_feature();
    for (std::size_t i = 0; i < n; ++i) {
      cx.max_curvature_1_m = std::max(cx.max_curvature_1_m, std::fabs(cx.c[i]));
      cx.max_slope = std::max(cx.max_slope, std::fabs(cx.g[i]));
    }
  }
}

// The envelope of an analytic surface: the surface sampled uniformly at spacing h, linear between
// the samples (error h^2 max|z''| / 8), its envelope at the same points (error h^2/(8 r) on the
// arcs); h keeps both below 1e-3 of the tolerance and resolves the shortest feature 400-fold.
void analytic_envelope(PlanContext& cx) {
  const auto& in = cx.in;
  const double r = *in.tip_radius_m;
  double C = 0;
  for (double cv : cx.c) C = std::max(C, std::fabs(cv));
  double h = envelope_spacing(cx);
  if (C > 0) h = std::min(h, std::sqrt(8e-3 * in.tolerance_m / C));
  const double feat = cx.given.shortest_feature();
  if (std::isfinite(feat) && feat > 0) h = std::min(h, feat / 400);
  const double count = std::ceil(cx.L / h) + 1;
  if (count > 2e7)
    throw InputError("PlanInput.tip_radius_m", q_len(r),
                     fmt::format("needs the surface's envelope at {:.3g} points ({} apart over {}), more than 2e7: "
                                 "shorten PlanInput.length_m or raise PlanInput.tolerance_m", count, q_len(h), q_len(cx.L)));
  const auto m = static_cast<std::size_t>(count);
  SampledProfile base;
  base.x.resize(m);
  base.z.resize(m);
  for (std::size_t i = 0; i < m; ++i) base.x[i] = cx.x0 + cx.L * static_cast<double>(i) / static_cast<double>(m - 1);
  cx.given.heights(base.x, base.z);
  cx.vsurf = sampled_surface(tip_envelope(base, r, 0, 1e-3 * in.tolerance_m),
                             cx.given.description() + fmt::format(", envelope for a tip of radius {}", q_len(r)));
  cx.reference = fmt::format("the analytic surface as a stylus tip of radius {} meets it (ISO 16610-41 upper envelope, "
                             "at {} points {} apart, linear between them)", q_len(r), m, q_len(cx.L / static_cast<double>(m - 1)));
}

// A profile verified as samples (as given or its tip envelope) is verified by stepping at its samples
// (verification.cpp): the polyline's kinks fall on step ends, so no step length bounds a hold error.
void polyline_stepping(PlanContext& cx) {
  const SampledProfile* vp = cx.vsurf.sampled();
  cx.verify_at_samples = vp != nullptr && cx.va != VerifyAgainst::mean_line;
}

}  // namespace

// Bounded work, before anything is allocated: the grid's memory (kBytesPerKnot measured as the peak
// resident size of `plan --grid-points 1e6` on paper-arc, 218 MB, rounded up), and the verification's
// work. The verification streams its samples (nothing of the run's size is held, since session 8), so
// what bounds it is its count of steps against limits.max_evaluations, not memory: the shortest scan
// the limits allow is simulated at steps of at most T_n / 100. The scan takes at least L / v_max, and
// with a jerk limit at least 4 tau with 2 j tau^3 = L (bang-bang jerk +j, -j, -j, +j for tau each, rest
// to rest over L with nothing else limiting), t_min = 4 (L / (2 j))^(1/3); so a scan is refused when
// t_min / (T_n / 100) > max_evaluations, i.e. j < 32 L / t_max^3 or v_max < L / t_max with
// t_max = max_evaluations T_n / 100.
void bounded_work(const PlanContext& cx) {
  constexpr double kBytesPerKnot = 256;
  const PlanInput& in = cx.in;
  if (in.grid_points)
    require_memory(static_cast<double>(*in.grid_points) * kBytesPerKnot, in.limits, "PlanInput.grid_points",
                   std::to_string(*in.grid_points), "the planning grid and its verification",
                   fmt::format("give PlanInput.grid_points <= {:.0f}", std::floor(in.limits.max_memory_bytes / kBytesPerKnot)));
  const double dt_max = cx.Tn / 100, t_max = in.limits.max_evaluations * dt_max;
  {
    const double t_min = cx.L / in.max_velocity_m_s, steps = t_min / dt_max;
    require_evaluations(steps, in.limits, "PlanInput.max_velocity_m_s", format_quantity(in.max_velocity_m_s, Quantity::velocity),
                        fmt::format("verification steps for the scan of {}, which takes at least {} at that velocity",
                                    format_quantity(cx.L, Quantity::length), format_quantity(t_min, Quantity::time)),
                        fmt::format("give a PlanInput.max_velocity_m_s of at least {}, or a shorter PlanInput.length_m",
                                    format_quantity(cx.L / t_max, Quantity::velocity)));
  }
  if (in.max_jerk_m_s3) {
    const double j = *in.max_jerk_m_s3;
    const double t_min = 4 * std::cbrt(cx.L / (2 * j)), steps = t_min / dt_max;
    require_evaluations(steps, in.limits, "PlanInput.max_jerk_m_s3", format_quantity(j, Quantity::jerk),
                        fmt::format("verification steps for the scan of {}, which takes at least {} from rest to rest at "
                                    "that jerk",
                                    format_quantity(cx.L, Quantity::length), format_quantity(t_min, Quantity::time)),
                        fmt::format("give a PlanInput.max_jerk_m_s3 of at least {}",
                                    format_quantity(32 * cx.L / (t_max * t_max * t_max), Quantity::jerk)));
  }
}

PlanContext planning_surface_and_grid(const Probe& p, const Surface& surface, const PlanInput& in) {
  PlanContext cx{.p = p, .in = in, .given = surface, .surf = surface, .vsurf = surface};
  cx.mc = local_model(p, in.measure);
  cx.Tn = 2 * std::numbers::pi / p.natural_frequency_rad_s;
  cx.x0 = surface.start();
  cx.L = in.length_m.value_or(surface.length());
  if (!(cx.L > 0))
    throw InputError("PlanInput.length_m", format_value(cx.L),
                     "is required: the surface has no natural length; give PlanInput.length_m (e.g. 10mm)");
  bounded_work(cx);
  cx.va = requested_reference(in);
  cx.sampled = surface.sampled() != nullptr;
  cx.reference = cx.sampled ? "the sampled profile as given, linear between its samples" : "the analytic surface";
  if (cx.sampled) sampled_surfaces(cx);
  else if (cx.va == VerifyAgainst::mean_line) cx.va = VerifyAgainst::profile;  // an analytic surface is its own mean line
  grid(cx);
  if (!cx.sampled && cx.va == VerifyAgainst::tip_envelope) analytic_envelope(cx);
  polyline_stepping(cx);
  return cx;
}

}  // namespace scanbound::plan_steps

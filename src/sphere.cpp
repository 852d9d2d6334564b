#include "scanbound/sphere.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "scanbound/error.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

std::vector<SpherePath> iso10360_5_paths() {
  const double two_pi = 2 * std::numbers::pi, pi = std::numbers::pi;
  return {{"equator", {1, 0, 0}, {0, 1, 0}, 0.0, two_pi},
          {"parallel +8 mm", {1, 0, 0}, {0, 1, 0}, 8e-3, two_pi},
          {"meridian x-z", {1, 0, 0}, {0, 0, 1}, 0.0, pi},
          {"meridian y-z", {0, 1, 0}, {0, 0, 1}, 0.0, pi}};
}

const char* to_string(SpherePlanStatus s) { return s == SpherePlanStatus::ok ? "ok" : "infeasible"; }

namespace {

using Vec3 = std::array<double, 3>;
using cplx = std::complex<double>;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

cplx ipow(cplx w, int k) {
  cplx r = 1;
  for (int i = 0; i < k; ++i) r *= w;
  return r;
}

// The test's inputs, for a NonFiniteResult's message (finite.hpp).
std::string sphere_inputs(const Probe& p, const SphereTestInput& in) {
  return fmt::format(
      "SphereTestInput.sphere_diameter_m = {} at SphereTestInput.velocity_m_s = {} (probe {}, f_n = {:g} Hz)",
      format_quantity(in.sphere_diameter_m, Quantity::length), format_quantity(in.velocity_m_s, Quantity::velocity),
      p.name, p.natural_frequency_rad_s / (2 * std::numbers::pi));
}

void check_finite_positive(double v, const std::string& field, const char* what) {
  if (!(v > 0) || !std::isfinite(v)) throw InputError(field, format_value(v), fmt::format("must be a finite {} > 0", what));
}

// The circle of a path on the sphere of radius R: p(theta) = h n + rho (cos theta e1 + sin theta e2).
struct PathGeometry {
  Vec3 e1, e2, n;
  double h = 0, rho = 0, R = 0;
  Vec3 point(double theta) const {  // on the nominal sphere [m]
    const double c = std::cos(theta), s = std::sin(theta);
    return {h * n[0] + rho * (c * e1[0] + s * e2[0]), h * n[1] + rho * (c * e1[1] + s * e2[1]),
            h * n[2] + rho * (c * e1[2] + s * e2[2])};
  }
};

// The form error along a path as a function of theta, with its first two theta-derivatives:
//   f = sum_k A_k Re[e^{i phi_k} w^k],  w(theta) = u_x + i u_y = (p_x + i p_y)/R,
//   f' = sum A Re[e^{i phi} k w^{k-1} w'],  f'' = sum A Re[e^{i phi} (k(k-1) w^{k-2} w'^2 + k w^{k-1} w'')],
//   w' = rho(-sin theta E1 + cos theta E2)/R,  w'' = -rho(cos theta E1 + sin theta E2)/R,  Ej = ej_x + i ej_y.
struct FormAlongPath {
  PathGeometry g;
  std::vector<LobingHarmonic> lobing;
  std::array<double, 3> at(double theta) const {
    const cplx E1(g.e1[0], g.e1[1]), E2(g.e2[0], g.e2[1]);
    const double c = std::cos(theta), s = std::sin(theta);
    const cplx w = (cplx(g.h * g.n[0], g.h * g.n[1]) + g.rho * (c * E1 + s * E2)) / g.R;
    const cplx w1 = g.rho * (-s * E1 + c * E2) / g.R;
    const cplx w2 = -g.rho * (c * E1 + s * E2) / g.R;
    std::array<double, 3> r{0, 0, 0};
    for (const auto& L : lobing) {
      const int k = L.order;
      const cplx ph = std::polar(1.0, L.phase_rad);
      const cplx wk1 = ipow(w, k - 1);
      r[0] += L.amplitude_m * std::real(ph * wk1 * w);
      r[1] += L.amplitude_m * std::real(ph * double(k) * wk1 * w1);
      const cplx second = (k >= 2 ? double(k) * (k - 1) * ipow(w, k - 2) * w1 * w1 : cplx(0)) + double(k) * wk1 * w2;
      r[2] += L.amplitude_m * std::real(ph * second);
    }
    return r;
  }
};

void validate_path(const SpherePath& p, std::size_t i, double R) {
  const std::string f = fmt::format("SphereTestInput.paths[{}]", i);
  for (const auto* d : {&p.start_direction, &p.scan_direction})
    for (double c : *d)
      if (!std::isfinite(c)) throw InputError(f + (d == &p.start_direction ? ".start_direction" : ".scan_direction"),
                                              format_value(c), "must be finite");
  auto unit = [&](const Vec3& v, const char* name) {
    if (std::abs(dot(v, v) - 1) > 1e-9)
      throw InputError(f + "." + name, format_value(std::sqrt(dot(v, v))), "must be a unit vector (its length is shown)");
  };
  unit(p.start_direction, "start_direction");
  unit(p.scan_direction, "scan_direction");
  if (std::abs(dot(p.start_direction, p.scan_direction)) > 1e-9)
    throw InputError(f + ".scan_direction", format_value(dot(p.start_direction, p.scan_direction)),
                     "must be orthogonal to start_direction (their dot product is shown)");
  if (!(std::abs(p.height_m) < R) || !std::isfinite(p.height_m))
    throw InputError(f + ".height_m", format_value(p.height_m),
                     fmt::format("must be a finite offset with |h| < R = {}", format_value(R)));
  if (!(p.span_rad > 0 && p.span_rad <= 2 * std::numbers::pi * (1 + 1e-12)))
    throw InputError(f + ".span_rad", format_value(p.span_rad), "must be in (0, 2 pi]");
}

// The result of one simulated path: its points and summary.
struct PathRun {
  SpherePathResult summary;
  std::vector<Vec3> points;
};

PathRun run_path(const Probe& p, const SphereTestInput& in, const SpherePath& path, double tip_radius, double& dt_used) {
  // Step 1: geometry. The tip centre moves on a circle of radius rho_c = rho R_c/R (R_c = R + r_tip) at v;
  // theta(x) = (x - s_run)/rho_c with x the motion's arc length, so the run-up is theta < 0.
  PathGeometry g;
  g.R = in.sphere_diameter_m / 2;
  g.e1 = path.start_direction;
  g.e2 = path.scan_direction;
  g.n = cross(g.e1, g.e2);
  g.h = path.height_m;
  g.rho = std::sqrt(g.R * g.R - g.h * g.h);
  const double Rc = g.R + tip_radius, rho_c = g.rho * Rc / g.R;
  const double v = in.velocity_m_s, wn = p.natural_frequency_rad_s;
  const double s_run = in.acceleration_m_s2 ? v * v / (2 * *in.acceleration_m_s2) : 0.0;
  const double scanned = rho_c * path.span_rad;
  if (path.span_rad < 2 * std::numbers::pi * (1 - 1e-12) && s_run > rho_c * (2 * std::numbers::pi - path.span_rad))
    throw InputError("SphereTestInput.acceleration_m_s2", format_value(*in.acceleration_m_s2),
                     fmt::format("makes the run-up v^2/(2a) = {} longer than the arc of path '{}' outside its scan ({}): "
                                 "give a larger acceleration or a lower velocity",
                                 format_quantity(s_run, Quantity::length), path.name,
                                 format_quantity(rho_c * (2 * std::numbers::pi - path.span_rad), Quantity::length)));

  // Step 2: the surface the probe meets along x: the form error plus the inertial input
  //   z_in(x) = g v(x)^2 / (R_c w_n^2),  v(x)^2 = min(2 a x, v^2) (run-up), v^2 (uniform),
  // exact as a height because the motion is monotone, so v is a function of x (docs/sphere.md).
  const double gain = in.inertial_gain / (Rc * wn * wn);
  const std::optional<double> acc = in.acceleration_m_s2;
  auto v2 = [=](double x) { return acc ? std::min(2 * *acc * std::max(x, 0.0), v * v) : v * v; };
  auto dv2 = [=](double x) { return acc && x < s_run ? 2 * *acc : 0.0; };
  auto form = std::make_shared<FormAlongPath>(FormAlongPath{g, in.lobing});
  auto theta = [=](double x) { return (x - s_run) / rho_c; };
  int kmax = 0;
  for (const auto& L : in.lobing) kmax = std::max(kmax, L.order);
  SurfaceFunction f;
  f.height = [=](double x) { return form->at(theta(x))[0] + gain * v2(x); };
  f.slope = [=](double x) { return form->at(theta(x))[1] / rho_c + gain * dv2(x); };
  f.curvature = [=](double x) { return form->at(theta(x))[2] / (rho_c * rho_c); };
  f.length_m = s_run + scanned;
  f.shortest_feature_m = kmax > 0 ? 2 * std::numbers::pi * rho_c / kmax : rho_c;
  f.description = fmt::format("sphere path '{}'", path.name);
  const Surface surface = function_surface(std::move(f));
  const Motion motion = acc ? accel_motion(*acc, v) : uniform_motion(v);

  // Step 3: the exact simulation of the whole path (run-up included).
  SimulationOptions opt;
  opt.length_m = s_run + scanned;
  opt.time_step_s = in.time_step_s;
  const SimulationResult r = simulate(p, surface, motion, opt);
  dt_used = r.time_step_s;

  // Step 4: the indicated points on the scanned arc: p = (R + z_m) u(theta) (u the unit direction).
  PathRun out;
  auto& s = out.summary;
  s.name = path.name;
  s.circle_radius_m = g.rho;
  s.scanned_length_m = scanned;
  s.run_up_length_m = s_run;
  s.time_s = (acc ? v / *acc : 0.0) + scanned / v;
  s.normal_acceleration_m_s2 = v * v / Rc;
  s.centripetal_acceleration_m_s2 = v * v / rho_c;
  const auto& S = r.series;
  const double eps = 1e-12 * (s_run + scanned);
  for (std::size_t i = 0; i < S.t.size(); ++i) {
    if (S.x[i] < s_run - eps) continue;
    const Vec3 u0 = g.point(theta(S.x[i]));
    const double scale = (g.R + S.z_m[i]) / g.R;
    out.points.push_back({u0[0] * scale, u0[1] * scale, u0[2] * scale});
    s.max_abs_dynamic_deviation_m = std::max(s.max_abs_dynamic_deviation_m, std::abs(S.e[i]));
  }
  s.points = out.points.size();
  return out;
}

// Least-squares sphere, linear in (a, c): |p|^2 = 2 a.p + c for every point, c = r^2 - |a|^2. Solved for
// c' = c - R^2 against |p|^2 - R^2 (both small: no cancellation), then r^2 - R^2 = c' + |a|^2.
struct SphereFit {
  Vec3 centre;
  double radius_error = 0;  // r - R [m]
};
SphereFit fit_sphere(const std::vector<Vec3>& pts, double R) {
  Eigen::MatrixXd A(pts.size(), 4);
  Eigen::VectorXd b(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& q = pts[i];
    A.row(i) << 2 * q[0], 2 * q[1], 2 * q[2], 1.0;
    b(i) = (dot(q, q) - R * R);
  }
  const Eigen::Vector4d x = A.colPivHouseholderQr().solve(b);
  SphereFit f;
  f.centre = {x(0), x(1), x(2)};
  const double r2_minus_R2 = x(3) + dot(f.centre, f.centre);
  const double r = std::sqrt(R * R + r2_minus_R2);
  f.radius_error = r2_minus_R2 / (r + R);
  return f;
}

}  // namespace

void validate(const SphereTestInput& in) {
  check_finite_positive(in.sphere_diameter_m, "SphereTestInput.sphere_diameter_m", "diameter");
  check_finite_positive(in.velocity_m_s, "SphereTestInput.velocity_m_s", "velocity");
  if (in.acceleration_m_s2) check_finite_positive(*in.acceleration_m_s2, "SphereTestInput.acceleration_m_s2", "acceleration");
  if (in.time_step_s) check_finite_positive(*in.time_step_s, "SphereTestInput.time_step_s", "time");
  if (!(in.inertial_gain >= 0) || !std::isfinite(in.inertial_gain))
    throw InputError("SphereTestInput.inertial_gain", format_value(in.inertial_gain), "must be finite and >= 0");
  for (std::size_t i = 0; i < in.lobing.size(); ++i) {
    const auto& L = in.lobing[i];
    if (L.order < 1 || L.order > 1000)
      throw InputError(fmt::format("SphereTestInput.lobing[{}].order", i), std::to_string(L.order), "must be an integer in 1..1000");
    if (!std::isfinite(L.amplitude_m))
      throw InputError(fmt::format("SphereTestInput.lobing[{}].amplitude_m", i), format_value(L.amplitude_m), "must be finite");
    if (!std::isfinite(L.phase_rad))
      throw InputError(fmt::format("SphereTestInput.lobing[{}].phase_rad", i), format_value(L.phase_rad), "must be finite");
  }
  if (in.paths.empty()) throw InputError("SphereTestInput.paths", "(none)", "must hold at least one path");
  for (std::size_t i = 0; i < in.paths.size(); ++i) validate_path(in.paths[i], i, in.sphere_diameter_m / 2);
}

SphereTestResult sphere_test(const Probe& p, const SphereTestInput& in) {
  validate(p);
  validate(in);
  const double R = in.sphere_diameter_m / 2;
  SphereTestResult res;
  res.velocity_m_s = in.velocity_m_s;
  res.acceleration_m_s2 = in.acceleration_m_s2;
  res.sphere_diameter_m = in.sphere_diameter_m;
  res.tip_radius_m = p.tip_radius_m.value_or(0.0);
  const double wn = p.natural_frequency_rad_s;
  res.inertial_offset_m = in.inertial_gain * in.velocity_m_s * in.velocity_m_s / ((R + res.tip_radius_m) * wn * wn);
  std::vector<Vec3> all;
  std::vector<std::pair<std::size_t, std::size_t>> ranges;  // each path's points in `all`
  for (const auto& path : in.paths) {
    double dt = 0;
    PathRun run = run_path(p, in, path, res.tip_radius_m, dt);
    res.time_step_s = res.time_step_s > 0 ? std::min(res.time_step_s, dt) : dt;
    ranges.emplace_back(all.size(), all.size() + run.points.size());
    all.insert(all.end(), run.points.begin(), run.points.end());
    res.paths.push_back(std::move(run.summary));
    res.time_s += res.paths.back().time_s;
  }
  if (all.size() < 4) throw InputError("SphereTestInput.paths", std::to_string(all.size()), "give fewer than 4 points: the fit needs 4");
  // The fit, then T = max - min of the radial distances about its centre.
  const SphereFit fit = fit_sphere(all, R);
  res.centre_m = fit.centre;
  res.radius_error_m = fit.radius_error;
  res.size_error_m = 2 * fit.radius_error;
  res.fitted_diameter_m = in.sphere_diameter_m + res.size_error_m;
  const double r_fit = R + fit.radius_error;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    double plo = std::numeric_limits<double>::infinity(), phi = -plo;
    for (std::size_t i = ranges[k].first; i < ranges[k].second; ++i) {
      const Vec3 d{all[i][0] - fit.centre[0], all[i][1] - fit.centre[1], all[i][2] - fit.centre[2]};
      const double dev = std::sqrt(dot(d, d)) - r_fit;
      plo = std::min(plo, dev);
      phi = std::max(phi, dev);
    }
    res.paths[k].min_radial_deviation_m = plo;
    res.paths[k].max_radial_deviation_m = phi;
    lo = std::min(lo, plo);
    hi = std::max(hi, phi);
  }
  res.form_range_m = hi - lo;
  res.points = all.size();
  if (in.keep_points) res.indicated_points_m = std::move(all);
  require_finite(FiniteCheck("SphereTestResult", [&] { return sphere_inputs(p, in); }), res);
  return res;
}

void require_finite(const FiniteCheck& check, const SphereTestResult& r) {
  check("velocity_m_s", r.velocity_m_s)("acceleration_m_s2", r.acceleration_m_s2)(
      "sphere_diameter_m", r.sphere_diameter_m)("tip_radius_m", r.tip_radius_m)(
      "inertial_offset_m", r.inertial_offset_m)("centre_m[0]", r.centre_m[0])("centre_m[1]", r.centre_m[1])(
      "centre_m[2]", r.centre_m[2])("fitted_diameter_m", r.fitted_diameter_m)("size_error_m", r.size_error_m)(
      "radius_error_m", r.radius_error_m)("form_range_m", r.form_range_m)("time_s", r.time_s)("time_step_s",
                                                                                              r.time_step_s);
  for (std::size_t i = 0; i < r.paths.size(); ++i) {
    const SpherePathResult& q = r.paths[i];
    check.nested(fmt::format("paths[{}]", i))("circle_radius_m", q.circle_radius_m)(
        "scanned_length_m", q.scanned_length_m)("run_up_length_m", q.run_up_length_m)("time_s", q.time_s)(
        "normal_acceleration_m_s2", q.normal_acceleration_m_s2)("centripetal_acceleration_m_s2",
                                                                q.centripetal_acceleration_m_s2)(
        "min_radial_deviation_m", q.min_radial_deviation_m)("max_radial_deviation_m", q.max_radial_deviation_m)(
        "max_abs_dynamic_deviation_m", q.max_abs_dynamic_deviation_m);
  }
  for (std::size_t i = 0; i < r.indicated_points_m.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k)
      if (!std::isfinite(r.indicated_points_m[i][k]))
        check(fmt::format("indicated_points_m[{}][{}]", i, k), r.indicated_points_m[i][k]);
}

void require_finite(const FiniteCheck& check, const SpherePlanResult& r) {
  check("velocity_m_s", r.velocity_m_s)("allowable_velocity_m_s", r.allowable_velocity_m_s);
  if (r.test.acceleration_m_s2) check("time_optimal_velocity_m_s", r.time_optimal_velocity_m_s);
  require_finite(check.nested("test"), r.test);
}

std::vector<SphereTestResult> sphere_test_sweep(const Probe& p, const SphereTestInput& in,
                                                const std::vector<double>& velocities_m_s) {
  std::vector<SphereTestResult> out;
  for (std::size_t i = 0; i < velocities_m_s.size(); ++i) {
    SphereTestInput one = in;
    one.velocity_m_s = velocities_m_s[i];
    check_finite_positive(one.velocity_m_s, fmt::format("velocities_m_s[{}]", i), "velocity");
    out.push_back(sphere_test(p, one));
  }
  return out;
}

SpherePlanResult plan_sphere_test(const Probe& p, const SphereTestInput& in, const SpherePlanInput& plan) {
  check_finite_positive(plan.mpe_m, "SpherePlanInput.mpe_m", "length");
  check_finite_positive(plan.max_velocity_m_s, "SpherePlanInput.max_velocity_m_s", "velocity");
  if (!(plan.min_velocity_m_s > 0 && plan.min_velocity_m_s < plan.max_velocity_m_s))
    throw InputError("SpherePlanInput.min_velocity_m_s", format_value(plan.min_velocity_m_s),
                     "must be > 0 and below SpherePlanInput.max_velocity_m_s");
  if (plan.grid_points < 2) throw InputError("SpherePlanInput.grid_points", std::to_string(plan.grid_points), "must be >= 2");
  if (plan.bisection_steps < 1)
    throw InputError("SpherePlanInput.bisection_steps", std::to_string(plan.bisection_steps), "must be >= 1");
  SpherePlanResult out;
  // The run-up v^2/(2a) must fit each partial path's free arc rho_c (2 pi - span): cap v there.
  double v_max = plan.max_velocity_m_s;
  bool capped_by_run_up = false;
  if (in.acceleration_m_s2) {
    const double R = in.sphere_diameter_m / 2, Rc = R + p.tip_radius_m.value_or(0.0);
    for (const auto& path : in.paths) {
      if (path.span_rad >= 2 * std::numbers::pi * (1 - 1e-12)) continue;
      const double rho_c = std::sqrt(std::max(0.0, R * R - path.height_m * path.height_m)) * Rc / R;
      const double v_fit = std::sqrt(2 * *in.acceleration_m_s2 * rho_c * (2 * std::numbers::pi - path.span_rad)) * (1 - 1e-12);
      if (v_fit < v_max) v_max = v_fit, capped_by_run_up = true;
    }
  }
  if (!(plan.min_velocity_m_s < v_max))
    throw InputError("SpherePlanInput.min_velocity_m_s", format_value(plan.min_velocity_m_s),
                     fmt::format("is not below the largest velocity whose run-up fits the paths ({}): a larger "
                                 "SphereTestInput.acceleration_m_s2 or a lower velocity floor",
                                 format_quantity(v_max, Quantity::velocity)));
  auto test_at = [&](double v) {
    SphereTestInput one = in;
    one.velocity_m_s = v;
    ++out.evaluations;
    return sphere_test(p, one);
  };
  // Step 1: the first log-grid velocity whose T exceeds the MPE.
  const double ratio = v_max / plan.min_velocity_m_s;
  double lo = 0, hi = 0;
  SphereTestResult lo_test;
  bool crossed = false;
  for (int i = 0; i < plan.grid_points; ++i) {
    const double v = i + 1 == plan.grid_points ? v_max
                                                : plan.min_velocity_m_s * std::pow(ratio, double(i) / (plan.grid_points - 1));
    SphereTestResult t = test_at(v);
    if (!(t.form_range_m <= plan.mpe_m)) {
      if (i == 0) {
        out.status = SpherePlanStatus::infeasible;
        out.velocity_m_s = v;
        out.message = fmt::format("T = {} exceeds the MPE {} already at SpherePlanInput.min_velocity_m_s = {}: the "
                                  "sphere's form or the probe exceeds the MPE; raise it or lower the velocity floor",
                                  format_quantity(t.form_range_m, Quantity::length), format_quantity(plan.mpe_m, Quantity::length),
                                  format_quantity(v, Quantity::velocity));
        out.test = std::move(t);
        return out;
      }
      hi = v;
      crossed = true;
      break;
    }
    lo = v;
    lo_test = std::move(t);
  }
  // Step 2: bisection of [lo, hi] (lo holds, hi does not), keeping the verified low end.
  if (crossed)
    for (int k = 0; k < plan.bisection_steps; ++k) {
      const double mid = 0.5 * (lo + hi);
      SphereTestResult t = test_at(mid);
      if (t.form_range_m <= plan.mpe_m) {
        lo = mid;
        lo_test = std::move(t);
      } else {
        hi = mid;
      }
    }
  out.allowable_velocity_m_s = lo;
  out.binding = crossed ? "mpe" : "max_velocity";
  if (!crossed && capped_by_run_up) out.message_note = "the velocity limit is the largest whose run-up fits the meridians";
  // Step 3: with a run-up, tau(v) = sum_p (v/a + L_p/v) is least at v* = sqrt(a sum L_p / n).
  out.time_optimal_velocity_m_s = std::numeric_limits<double>::infinity();
  if (in.acceleration_m_s2) {
    double L = 0;
    for (const auto& pr : lo_test.paths) L += pr.scanned_length_m;
    out.time_optimal_velocity_m_s = std::sqrt(*in.acceleration_m_s2 * L / double(lo_test.paths.size()));
  }
  out.velocity_m_s = lo;
  out.test = std::move(lo_test);
  if (out.time_optimal_velocity_m_s < lo) {
    SphereTestResult t = test_at(out.time_optimal_velocity_m_s);
    if (t.form_range_m <= plan.mpe_m) {  // T need not be monotone in v: keep it only when verified
      out.velocity_m_s = out.time_optimal_velocity_m_s;
      out.binding = "run_up";
      out.test = std::move(t);
    }
  }
  out.message = fmt::format("v = {}: tau = {}, T = {} <= MPE {} (binding: {}{})", format_quantity(out.velocity_m_s, Quantity::velocity),
                            format_quantity(out.test.time_s, Quantity::time), format_quantity(out.test.form_range_m, Quantity::length),
                            format_quantity(plan.mpe_m, Quantity::length), out.binding,
                            out.message_note.empty() ? "" : "; " + out.message_note);
  require_finite(FiniteCheck("SpherePlanResult", [&] { return sphere_inputs(p, in); }), out);
  return out;
}

}  // namespace scanbound

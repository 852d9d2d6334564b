// Closed profiles (roundness, ISO 12181): loading, the least-squares circle, RONt, the closed-profile
// Gaussian filter, the probe's periodic steady state and the simulated rotation, and the plan of the
// fastest speed (docs/roundness.md has the derivations).
#include "scanbound/roundness.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <memory>
#include <numbers>

#include "detail/fft.hpp"
#include "detail/spec.hpp"
#include "scanbound/error.hpp"
#include "scanbound/filter.hpp"
#include "scanbound/io.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/units.hpp"
#include "scanbound/x3p.hpp"

namespace scanbound {

namespace {

constexpr double two_pi = 2 * std::numbers::pi;

double deg(double rad) { return rad * 180 / std::numbers::pi; }

std::size_t next_pow2(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// True when theta_i = theta_0 + 2 pi i / M to 1e-9 of a step.
bool is_uniform(const std::vector<double>& theta) {
  const double step = two_pi / static_cast<double>(theta.size());
  for (std::size_t i = 0; i < theta.size(); ++i)
    if (std::fabs(theta[i] - theta[0] - step * static_cast<double>(i)) > 1e-9 * step) return false;
  return true;
}

// r(theta) of a measured profile: linear between its samples, periodic (the gap closes the circle).
double interpolate_periodic(const ClosedProfile& p, double theta) {
  const auto& t = p.theta_rad;
  const auto& r = p.r_m;
  double u = std::fmod(theta - t.front(), two_pi);
  if (u < 0) u += two_pi;
  u += t.front();
  const auto it = std::upper_bound(t.begin(), t.end(), u);
  if (it == t.end()) {  // in the closing gap, from the last sample to the first one turned once round
    const double t0 = t.back(), t1 = t.front() + two_pi;
    const double w = (u - t0) / (t1 - t0);
    return r.back() + w * (r.front() - r.back());
  }
  const std::size_t j = static_cast<std::size_t>(it - t.begin());  // >= 1: u >= t.front()
  const double w = (u - t[j - 1]) / (t[j] - t[j - 1]);
  return r[j - 1] + w * (r[j] - r[j - 1]);
}

// The real DFT of uniform samples: X_k = sum_j r_j e^{-2 pi i j k / N}, k = 0..N/2 (FFTW).
std::vector<std::complex<double>> spectrum_of(const std::vector<double>& r) {
  const std::size_t n = r.size();
  detail::RealBuffer in(n);
  detail::ComplexBuffer out(n / 2 + 1);
  std::copy(r.begin(), r.end(), in.data());
  detail::rfft(n, in.data(), out.data());
  return {out.data(), out.data() + n / 2 + 1};
}

// The real samples of a Hermitian spectrum X_k, k = 0..N/2: r_j = (1/N) sum_{k=0}^{N-1} X_k e^{+2 pi i j k/N}
// with X_{N-k} = conj(X_k); the Nyquist bin (k = N/2, N even) must be real in a real signal: its real part.
std::vector<double> samples_of(const std::vector<std::complex<double>>& x, std::size_t n) {
  detail::ComplexBuffer full(n);
  for (std::size_t k = 0; k < n; ++k) full[k] = 0;
  for (std::size_t k = 0; k <= n / 2; ++k) {
    full[k] = x[k];
    if (k > 0 && n - k != k) full[n - k] = std::conj(x[k]);
  }
  if (n % 2 == 0) full[n / 2] = full[n / 2].real();
  detail::cfft(n, full.data(), full.data(), +1);
  std::vector<double> r(n);
  for (std::size_t j = 0; j < n; ++j) r[j] = full[j].real() / static_cast<double>(n);
  return r;
}

// The same grid with other radii (a filtered or indicated version of a uniform profile).
ClosedProfile with_radii(const ClosedProfile& grid, std::vector<double> r, std::string description) {
  ClosedProfile q;
  q.theta_rad = grid.theta_rad;
  q.r_m = std::move(r);
  q.nominal_radius_m = grid.nominal_radius_m;
  q.description = std::move(description);
  return q;
}

void require_filter(int cutoff_upr, const std::string& parameter) {
  const auto& c = roundness_filter_cutoffs();
  if (std::find(c.begin(), c.end(), cutoff_upr) == c.end())
    throw InputError(parameter, std::to_string(cutoff_upr), "is not a cutoff of ISO 12181-2: use 15, 50, 150 or 500 (UPR)");
}

// Harmonic k of a uniform profile times g(k), back to samples.
template <class Gain>
std::vector<double> shaped(const ClosedProfile& grid, Gain g) {
  auto x = spectrum_of(grid.r_m);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] *= g(static_cast<double>(k));
  return samples_of(x, grid.r_m.size());
}

std::vector<double> filtered_radii(const ClosedProfile& grid, int cutoff_upr) {
  return shaped(grid, [&](double k) { return std::complex<double>(roundness_transmission(k, cutoff_upr), 0); });
}

// RONt of a uniform profile, unfiltered and filtered; the circle of the unfiltered one.
RoundnessFigures figures_of(const ClosedProfile& grid, std::optional<int> filter_upr) {
  RoundnessFigures f;
  f.circle = least_squares_circle(grid);
  f.ront_m = ront(grid);
  if (filter_upr) f.ront_filtered_m = ront(with_radii(grid, filtered_radii(grid, *filter_upr), grid.description));
  return f;
}

int highest_harmonic(const ClosedProfile& p) {
  int k = 0;
  for (const auto& h : p.harmonics) k = std::max(k, h.upr);
  return k;
}

void require_speed(double speed_rad_s, const std::string& parameter) {
  if (!(speed_rad_s > 0) || !std::isfinite(speed_rad_s))
    throw InputError(parameter, format_value(speed_rad_s), "must be a finite angular velocity > 0 [rad/s]");
}

void require_acceleration(const std::optional<double>& a, const std::string& parameter) {
  if (a && (!(*a > 0) || !std::isfinite(*a)))
    throw InputError(parameter, format_value(*a), "must be a finite angular acceleration > 0 [rad/s^2] (or not given)");
}

}  // namespace

// ---- profiles ----

ClosedProfile closed_profile(std::vector<double> theta, std::vector<double> r, std::string description,
                             const std::string& origin) {
  if (theta.size() != r.size())
    throw InputError(origin, fmt::format("{} angles, {} radii", theta.size(), r.size()), "must have as many angles as radii");
  for (std::size_t i = 0; i < theta.size(); ++i)
    if (!std::isfinite(theta[i]) || !std::isfinite(r[i]))
      throw InputError(origin + " row " + std::to_string(i + 1), fmt::format("{}, {}", theta[i], r[i]),
                       "is not finite: every angle and radius must be a number");
  require_strictly_increasing(theta, origin + " column theta");
  // The start repeated one revolution later closes the profile explicitly: drop it.
  if (theta.size() >= 2 && std::fabs(theta.back() - theta.front() - two_pi) <= 1e-9 * two_pi) {
    theta.pop_back();
    r.pop_back();
  }
  if (theta.size() < 3)
    throw InputError(origin, fmt::format("{} sample(s)", theta.size()), "must have at least 3 samples round the circle");
  const double span = theta.back() - theta.front();
  if (span >= two_pi)
    throw InputError(origin + " column theta", fmt::format("{:g}..{:g} deg", deg(theta.front()), deg(theta.back())),
                     fmt::format("spans {:g} deg, more than one revolution: a closed profile covers 360 deg once", deg(span)));
  double widest = 0;
  for (std::size_t i = 1; i < theta.size(); ++i) widest = std::max(widest, theta[i] - theta[i - 1]);
  const double gap = two_pi - span;
  if (gap > 2 * widest)
    throw InputError(origin + " column theta", fmt::format("{:g}..{:g} deg", deg(theta.front()), deg(theta.back())),
                     fmt::format("covers only {:.4g} deg of 360 deg: a closed profile goes all the way round (the gap "
                                 "of {:.4g} deg that closes it may be at most twice the widest step, {:.4g} deg)",
                                 deg(span), deg(gap), deg(2 * widest)));
  for (double v : r)
    if (!(v > 0)) throw InputError(origin + " column r", format_value(v), "must be a radius > 0");
  ClosedProfile p;
  double sum = 0;
  for (double v : r) sum += v;
  p.nominal_radius_m = sum / static_cast<double>(r.size());
  p.theta_rad = std::move(theta);
  p.r_m = std::move(r);
  p.description = std::move(description);
  return p;
}

ClosedProfile harmonic_profile(double nominal_radius_m, std::vector<Harmonic> harmonics, std::size_t samples) {
  if (!(nominal_radius_m > 0) || !std::isfinite(nominal_radius_m))
    throw InputError("nominal_radius_m", format_value(nominal_radius_m), "must be a finite radius > 0");
  if (harmonics.empty()) throw InputError("harmonics", "(none)", "must list at least one harmonic K:AMPLITUDE");
  double total = 0;
  int k_max = 0;
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    const auto& h = harmonics[i];
    const std::string name = fmt::format("harmonics[{}]", i);
    if (h.upr < 1) throw InputError(name + ".upr", std::to_string(h.upr), "must be an integer >= 1 (undulations per revolution)");
    if (!(h.amplitude_m >= 0) || !std::isfinite(h.amplitude_m))
      throw InputError(name + ".amplitude_m", format_value(h.amplitude_m), "must be a finite length >= 0");
    if (!std::isfinite(h.phase_rad)) throw InputError(name + ".phase_rad", format_value(h.phase_rad), "must be finite");
    total += h.amplitude_m;
    k_max = std::max(k_max, h.upr);
  }
  if (!(total < nominal_radius_m))
    throw InputError("harmonics", format_quantity(total, Quantity::length),
                     fmt::format("(the sum of the amplitudes) must be below the radius {}",
                                 format_quantity(nominal_radius_m, Quantity::length)));
  const std::size_t n = samples ? samples : next_pow2(std::max<std::size_t>(8192, 128 * static_cast<std::size_t>(k_max)));
  if (n <= 2 * static_cast<std::size_t>(k_max))
    throw InputError("samples", std::to_string(n), fmt::format("must exceed twice the highest harmonic ({})", 2 * k_max));
  ClosedProfile p;
  p.nominal_radius_m = nominal_radius_m;
  p.theta_rad.resize(n);
  p.r_m.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double t = two_pi * static_cast<double>(j) / static_cast<double>(n);
    double r = nominal_radius_m;
    for (const auto& h : harmonics) r += h.amplitude_m * std::cos(h.upr * t + h.phase_rad);
    p.theta_rad[j] = t;
    p.r_m[j] = r;
  }
  std::string d = fmt::format("roundness: radius {}, harmonics", format_quantity(nominal_radius_m, Quantity::length));
  for (const auto& h : harmonics) d += fmt::format(" {}:{}", h.upr, format_quantity(h.amplitude_m, Quantity::length));
  p.description = d;
  p.harmonics = std::move(harmonics);
  return p;
}

ClosedProfile load_closed_profile_csv(const std::string& path) {
  const CsvTable t = read_csv(path);
  // r, or r_true (the true profile `scanbound roundness -o` writes next to r_indicated).
  const char* r_name = t.has("r") ? "r" : t.has("r_true") ? "r_true" : nullptr;
  if (!t.has("theta") || !r_name) {
    std::string present;
    for (const auto& c : t.columns) present += (present.empty() ? "" : ",") + c.header;
    throw InputError(path, present, "has no columns named theta and r: a closed profile needs them, e.g. header theta_deg,r_um");
  }
  std::vector<double> theta = to_si(t.column("theta", path), Quantity::angle, path + " column theta");
  std::vector<double> r = to_si(t.column(r_name, path), Quantity::length, path + " column " + r_name);
  return closed_profile(std::move(theta), std::move(r), path, path);
}

// An X3P profile as a closed profile: theta = CX position x scale (1 for rad, pi/180 for deg), r = R_0 + z.
// Without a unit, CX is one revolution when N points at increment d span N d = 2 pi or 360 within d
// (an incremental axis's last point is one increment short of closing the circle).
ClosedProfile load_closed_profile_x3p(const std::string& path, double nominal_radius_m, std::optional<X3PAngleUnit> unit) {
  if (!(nominal_radius_m > 0 && std::isfinite(nominal_radius_m)))
    throw InputError("nominal_radius_m", nominal_radius_m == 0 ? std::string("(missing)") : format_value(nominal_radius_m),
                     "is required for an X3P closed profile, a radius > 0: the file's z is the radius deviation r - R_0");
  const X3PFile f = read_x3p(path);
  if (f.feature != X3PFeature::profile)
    throw InputError(path, f.feature == X3PFeature::surface ? "FeatureType SUR" : "FeatureType PCL",
                     "is not a profile: a closed profile is an X3P PRF whose CX is the angle and z the radius deviation");
  const X3PProfile prof = x3p_profile(f, {}, path);
  const std::size_t n = prof.x.size();
  std::size_t missing = 0;
  for (double z : prof.z) missing += std::isfinite(z) ? 0 : 1;
  if (missing > 0)
    throw InputError(path, fmt::format("{} missing point(s)", missing),
                     "has missing points: a closed profile needs every point of the revolution");
  if (n < 3) throw InputError(path, fmt::format("{} point(s)", n), "must have at least 3 points round the circle");
  const double step = (prof.x.back() - prof.x.front()) / static_cast<double>(n - 1), cover = step * static_cast<double>(n);
  if (!unit) {
    if (std::fabs(cover - two_pi) <= step) unit = X3PAngleUnit::rad;
    else if (std::fabs(cover - 360) <= step) unit = X3PAngleUnit::deg;
    else
      throw InputError("angle_unit", "(not given)",
                       fmt::format("is needed for {}: its {} CX positions at increment {:.6g} cover {:.6g}, neither 2 pi (rad) nor "
                                   "360 (deg) within one increment; say how CX is to be read (rad or deg)",
                                   path, n, step, cover));
  }
  const double scale = *unit == X3PAngleUnit::rad ? 1.0 : std::numbers::pi / 180;
  std::vector<double> theta(n), r(n);
  for (std::size_t i = 0; i < n; ++i) {
    theta[i] = prof.x[i] * scale;
    r[i] = nominal_radius_m + prof.z[i];
  }
  ClosedProfile p = closed_profile(std::move(theta), std::move(r),
                                   fmt::format("{} (CX as the angle in {}, z as r - {:.6g} mm)", prof.description,
                                               *unit == X3PAngleUnit::rad ? "rad" : "deg", nominal_radius_m * 1e3),
                                   path);
  p.nominal_radius_m = nominal_radius_m;
  return p;
}

bool is_closed_profile_spec(const std::string& spec) {
  if (spec.starts_with("roundness:") || spec == "roundness") return true;
  if (!spec.ends_with(".csv")) return false;
  try {
    return read_csv_header(spec).has("theta");  // the header only: the file is read whole by its loader
  } catch (const InputError&) {
    return false;  // an unreadable file is reported by whoever loads it
  }
}

ClosedProfile parse_closed_profile_spec(const std::string& spec) {
  if (spec.ends_with(".csv")) return load_closed_profile_csv(spec);
  const detail::Spec s = detail::parse_spec(spec, "surface");
  if (s.kind != "roundness")
    throw InputError("surface", spec, "is not a closed profile: write roundness:radius=10mm,harmonics=2:1um/15:0.5um or a CSV with theta and r");
  s.allow({"radius", "harmonics"});
  const double radius = s.quantity("radius", Quantity::length);
  require_positive(radius, Quantity::length, s.param_name("radius"));
  if (!s.has("harmonics"))
    throw InputError(s.param_name("harmonics"), missing_value, "is required: write harmonics=K:AMPLITUDE/K:AMPLITUDE, e.g. 2:1um/15:0.5um");
  // harmonics=K:A[@PHASE]/K:A[@PHASE]/...
  std::vector<Harmonic> hs;
  const std::string list = s.params.at("harmonics");
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t slash = list.find('/', start);
    const std::string item = list.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    const std::string name = s.param_name("harmonics");
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos)
      throw InputError(name, item, "is not K:AMPLITUDE (K the undulations per revolution, e.g. 15:0.5um)");
    Harmonic h;
    const double k = parse_number(item.substr(0, colon), name + " K");
    if (!(k >= 1) || k != std::floor(k) || k > 1e6)
      throw InputError(name, item, "needs an integer K >= 1 before ':' (undulations per revolution)");
    h.upr = static_cast<int>(k);
    std::string amp = item.substr(colon + 1);
    const std::size_t at = amp.find('@');
    if (at != std::string::npos) {
      h.phase_rad = parse_quantity(amp.substr(at + 1), Quantity::angle, name + " phase");
      amp = amp.substr(0, at);
    }
    h.amplitude_m = parse_quantity(amp, Quantity::length, name + " amplitude");
    if (!(h.amplitude_m >= 0)) throw InputError(name, item, "needs an amplitude >= 0");
    hs.push_back(h);
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  ClosedProfile p = harmonic_profile(radius, std::move(hs));
  p.description = spec;
  return p;
}

Rotation parse_rotation_spec(const std::string& spec, double radius_m) {
  const detail::Spec s = detail::parse_spec(spec, "motion");
  if (s.kind != "rotation")
    throw InputError("motion", spec, "is not a rotation: write rotation:speed=30rpm[,acceleration=10rad/s^2] or rotation:velocity=30mm/s");
  s.allow({"speed", "velocity", "acceleration"});
  if (s.has("speed") == s.has("velocity"))
    throw InputError("motion", spec, "needs exactly one of speed (e.g. 30rpm) and velocity (tangential, e.g. 30mm/s)");
  Rotation r;
  r.speed_rad_s = s.has("speed") ? s.quantity("speed", Quantity::angular_velocity)
                                 : s.quantity("velocity", Quantity::velocity) / radius_m;
  require_positive(r.speed_rad_s, Quantity::angular_velocity, s.param_name(s.has("speed") ? "speed" : "velocity"));
  if (s.has("acceleration")) {
    const std::string& text = s.params.at("acceleration");
    double a = 0;
    try {
      a = parse_quantity(text, Quantity::angular_acceleration, s.param_name("acceleration"));
    } catch (const InputError&) {  // a tangential acceleration (mm/s^2) at the radius, else the angular message
      try {
        a = parse_quantity(text, Quantity::acceleration, s.param_name("acceleration")) / radius_m;
      } catch (const InputError&) {
        (void)parse_quantity(text, Quantity::angular_acceleration, s.param_name("acceleration"));
        throw;
      }
    }
    require_positive(a, Quantity::angular_acceleration, s.param_name("acceleration"));
    r.acceleration_rad_s2 = a;
  }
  return r;
}

// ---- the least-squares circle and RONt ----

// The linearised (limacon) least-squares circle: the model r_i ~ R + a cos(theta_i) + b sin(theta_i) is
// linear in (R, a, b); the least-squares solution of the N x 3 system A [R a b]^T = r, with rows
// [1, cos theta_i, sin theta_i], by Householder QR with column pivoting (no normal equations). It is
// the circle of centre (a, b) and radius R to first order in the eccentricity e = |(a, b)|: the
// exact circle through the centre (a, b) has r = a cos + b sin + sqrt(R^2 - (a sin - b cos)^2), which
// differs by at most e^2 / (2 R). On a uniform grid it is the Fourier coefficients: R = mean r,
// a = (2/N) sum r cos, b = (2/N) sum r sin.
LeastSquaresCircle least_squares_circle(const std::vector<double>& theta, const std::vector<double>& r) {
  if (theta.size() != r.size())
    throw InputError("theta_rad", fmt::format("{} angles, {} radii", theta.size(), r.size()), "must have as many angles as radii");
  if (theta.size() < 3) throw InputError("theta_rad", fmt::format("{} sample(s)", theta.size()), "must have at least 3 samples");
  const Eigen::Index n = static_cast<Eigen::Index>(theta.size());
  Eigen::MatrixX3d a(n, 3);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = theta[static_cast<std::size_t>(i)];
    a(i, 0) = 1;
    a(i, 1) = std::cos(t);
    a(i, 2) = std::sin(t);
    y(i) = r[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(y);
  return {c(1), c(2), c(0)};
}

LeastSquaresCircle least_squares_circle(const ClosedProfile& p) { return least_squares_circle(p.theta_rad, p.r_m); }

// RONt = max_i (r_i - r_ref(theta_i)) - min_i (...), r_ref(theta) = R + a cos theta + b sin theta (ISO 12181-1
// peak-to-valley roundness deviation about the least-squares reference circle).
double ront(const ClosedProfile& p) {
  const LeastSquaresCircle c = least_squares_circle(p);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < p.r_m.size(); ++i) {
    const double t = p.theta_rad[i];
    const double d = p.r_m[i] - (c.radius_m + c.centre_x_m * std::cos(t) + c.centre_y_m * std::sin(t));
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return hi - lo;
}

// ---- the filter ----

const std::vector<int>& roundness_filter_cutoffs() {
  static const std::vector<int> c = {15, 50, 150, 500};
  return c;
}

// The Gaussian weighting function of ISO 16610-21 on the circle: its transmission for a profile of k
// undulations per revolution at the cutoff UPR_c is a_k = exp(-pi (alpha k / UPR_c)^2),
// alpha = sqrt(ln 2 / pi), so a = exp(-ln 2) = 1/2 at k = UPR_c (the mean line; ISO 12181-2). That is
// the open profile's transmission (filter.hpp) with the wavelength 1/k and the cutoff 1/UPR_c in
// revolutions: one formula, one implementation (k = 0, the mean radius, has wavelength inf: a = 1).
double roundness_transmission(double upr, double cutoff_upr) { return gaussian_transmission(1 / upr, 1 / cutoff_upr); }

ClosedProfile uniform_closed_profile(const ClosedProfile& p) {
  if (is_uniform(p.theta_rad)) return p;
  const std::size_t n = next_pow2(std::max<std::size_t>(4096, 8 * p.theta_rad.size()));
  ClosedProfile q;
  q.nominal_radius_m = p.nominal_radius_m;
  q.description = p.description;
  q.theta_rad.resize(n);
  q.r_m.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    q.theta_rad[j] = p.theta_rad.front() + two_pi * static_cast<double>(j) / static_cast<double>(n);
    q.r_m[j] = interpolate_periodic(p, q.theta_rad[j]);
  }
  return q;
}

// On a uniform grid theta_j = theta_0 + 2 pi j / N the profile is the trigonometric sum
// r_j = (1/N) sum_k X_k e^{i k (theta_j - theta_0)}; filtering multiplies harmonic k by a_k (a periodic
// convolution with the Gaussian weighting function wrapped round the circle: no end effects).
ClosedProfile filter_closed_profile(const ClosedProfile& p, int cutoff_upr) {
  require_filter(cutoff_upr, "cutoff_upr");
  const ClosedProfile grid = uniform_closed_profile(p);
  return with_radii(grid, filtered_radii(grid, cutoff_upr), p.description + fmt::format(" (Gaussian {} UPR)", cutoff_upr));
}

// ---- the probe ----

// At constant speed Omega the probe sees r(Omega t), a periodic input with harmonics of angular
// frequency k Omega: in periodic steady state the LTI probe multiplies each by H(j k Omega)
// (the DC term R by H(0) = 1), so indicated X_k = H(j k Omega) X_k.
ClosedProfile indicated_steady_state(const Probe& probe, const ClosedProfile& p, double speed_rad_s) {
  require_speed(speed_rad_s, "speed_rad_s");
  validate(probe);
  const ClosedProfile grid = uniform_closed_profile(p);
  return with_radii(grid, shaped(grid, [&](double k) { return frequency_response(probe, k * speed_rad_s); }),
                    p.description + " (indicated, steady state)");
}

// The free response is a sum of e^{s_i t} over the poles s = -xi w_n +- w_n sqrt(xi^2 - 1); the slowest
// decays at sigma = xi w_n (xi < 1) or w_n (xi - sqrt(xi^2 - 1)) (xi >= 1). e^{-sigma t} = 1e-6 at
// t = ln(1e6) / sigma.
double settling_time(const Probe& probe) {
  validate(probe);
  const double w = probe.natural_frequency_rad_s, xi = probe.damping_ratio;
  const double sigma = xi < 1 ? xi * w : w * (xi - std::sqrt(xi * xi - 1));
  return std::log(1e6) / sigma;
}

SimulatedRevolution simulate_rotation(const Probe& probe, const ClosedProfile& p, const Rotation& rotation) {
  require_speed(rotation.speed_rad_s, "Rotation.speed_rad_s");
  require_acceleration(rotation.acceleration_rad_s2, "Rotation.acceleration_rad_s2");
  validate(probe);
  const double r0 = p.nominal_radius_m, omega = rotation.speed_rad_s;
  // Step 1: the surface on the arc length s = R_0 theta: z(s) = r(s / R_0) - R_0, period 2 pi R_0.
  SurfaceFunction f;
  if (!p.harmonics.empty()) {
    const auto hs = p.harmonics;
    f.height = [hs, r0](double s_m) {
      double z = 0;
      for (const auto& h : hs) z += h.amplitude_m * std::cos(h.upr * s_m / r0 + h.phase_rad);
      return z;
    };
    f.slope = [hs, r0](double s_m) {
      double d = 0;
      for (const auto& h : hs) d -= h.amplitude_m * h.upr / r0 * std::sin(h.upr * s_m / r0 + h.phase_rad);
      return d;
    };
    f.curvature = [hs, r0](double s_m) {
      double c = 0;
      for (const auto& h : hs) c -= h.amplitude_m * (h.upr / r0) * (h.upr / r0) * std::cos(h.upr * s_m / r0 + h.phase_rad);
      return c;
    };
    f.shortest_feature_m = two_pi * r0 / highest_harmonic(p);
  } else {
    // A measured profile: linear between samples; the slope of the segment, no curvature (the
    // simulation uses only the heights).
    const auto shared = std::make_shared<const ClosedProfile>(p);
    f.height = [shared, r0](double s_m) { return interpolate_periodic(*shared, s_m / r0) - r0; };
    f.slope = [shared, r0](double s_m) {
      const double h = 1e-7;
      return (interpolate_periodic(*shared, s_m / r0 + h) - interpolate_periodic(*shared, s_m / r0 - h)) / (2 * h * r0);
    };
    f.curvature = [](double) { return 0.0; };
    f.shortest_feature_m = two_pi * r0 / static_cast<double>(p.theta_rad.size());
  }
  f.period_m = two_pi * r0;
  f.description = p.description + " (on the arc length)";
  const Surface surface = function_surface(std::move(f));
  // Step 2: the motion along the arc: v = R_0 Omega, a = R_0 alpha (from rest).
  const Motion motion = rotation.acceleration_rad_s2 ? accel_motion(r0 * *rotation.acceleration_rad_s2, r0 * omega)
                                                     : uniform_motion(r0 * omega);
  // Step 3: the time grid: dt = min(T_n / 100, T_rev / M), M = 200 steps per undulation of the
  // highest harmonic (the hold's error (2 pi / 200)^2 / 12 ~ 1e-4 of it) or 2 per sample, at least
  // 2048 per revolution, and whole steps per revolution; the run-up, the settling time rounded up to
  // whole revolutions, then the revolution that is analysed.
  SimulatedRevolution out;
  const double t_rev = two_pi / omega;
  const double t_n = two_pi / probe.natural_frequency_rad_s;
  const std::size_t m_per_rev = p.harmonics.empty() ? std::max<std::size_t>(2048, 2 * p.theta_rad.size())
                                                    : std::max<std::size_t>(2048, 200 * static_cast<std::size_t>(highest_harmonic(p)));
  const double steps_per_rev = std::ceil(std::max(static_cast<double>(m_per_rev), 100 * t_rev / t_n));
  const double dt = t_rev / steps_per_rev;
  out.run_up_s = rotation.acceleration_rad_s2 ? omega / *rotation.acceleration_rad_s2 : 0;
  out.settling_s = settling_time(probe);
  const double before = std::ceil((out.run_up_s + out.settling_s) / t_rev) * t_rev;  // whole revolutions of T_rev
  const double steps_before = std::ceil(before / dt - 1e-9);
  const double steps_total = steps_before + steps_per_rev;
  SimulationOptions opt;
  opt.time_step_s = dt;
  opt.duration_s = steps_total * dt;
  opt.keep_series = true;
  const SimulationResult sim = simulate(probe, surface, motion, opt);
  out.duration_s = sim.duration_s;
  out.time_step_s = sim.time_step_s;
  out.revolutions = sim.series.x.back() / (two_pi * r0);
  // Step 4: the last revolution (its last M samples, the final one excluded: it repeats the first
  // angle) as a closed profile of theta = s / R_0 mod 2 pi, sorted by angle.
  const std::size_t n = sim.series.x.size();
  const std::size_t m = static_cast<std::size_t>(steps_per_rev);
  std::vector<std::pair<double, double>> rev;
  rev.reserve(m);
  for (std::size_t i = n - 1 - m; i < n - 1; ++i) {
    double t = std::fmod(sim.series.x[i] / r0, two_pi);
    if (t < 0) t += two_pi;
    rev.emplace_back(t, sim.series.z_m[i] + r0);
  }
  std::sort(rev.begin(), rev.end());
  std::vector<double> theta, r;
  theta.reserve(m);
  r.reserve(m);
  for (const auto& [t, v] : rev) {
    if (!theta.empty() && !(t > theta.back())) continue;  // the same angle twice (rounding): keep one
    theta.push_back(t);
    r.push_back(v);
  }
  out.indicated = closed_profile(std::move(theta), std::move(r), p.description + " (indicated, simulated)", "simulated revolution");
  out.indicated.nominal_radius_m = r0;
  return out;
}

// ---- the analysis ----

namespace {
// The profile and the speed, for a NonFiniteResult's message (finite.hpp).
std::string roundness_inputs(const ClosedProfile& p, double speed_rad_s, const char* speed_field) {
  double largest = 0;
  for (double r : p.r_m) largest = std::max(largest, std::abs(r - p.nominal_radius_m));
  return fmt::format("the closed profile of {} points (R_0 = {}, largest |r - R_0| {}) at {} = {}", p.r_m.size(),
                     format_quantity(p.nominal_radius_m, Quantity::length), format_quantity(largest, Quantity::length),
                     speed_field, format_quantity(speed_rad_s, Quantity::angular_velocity));
}
}  // namespace

RoundnessResult analyse_roundness(const Probe& probe, const ClosedProfile& p, const RoundnessInput& in) {
  require_speed(in.rotation.speed_rad_s, "RoundnessInput.rotation.speed_rad_s");
  require_acceleration(in.rotation.acceleration_rad_s2, "RoundnessInput.rotation.acceleration_rad_s2");
  if (in.filter_upr) require_filter(*in.filter_upr, "RoundnessInput.filter_upr");
  validate(probe);
  RoundnessResult r;
  r.speed_rad_s = in.rotation.speed_rad_s;
  r.tangential_velocity_m_s = in.rotation.speed_rad_s * p.nominal_radius_m;
  // Step 1: the true profile on its uniform grid; step 2: the steady state on the same grid.
  r.true_grid = uniform_closed_profile(p);
  r.indicated_grid = indicated_steady_state(probe, r.true_grid, in.rotation.speed_rad_s);
  r.true_profile = figures_of(r.true_grid, in.filter_upr);
  r.indicated = figures_of(r.indicated_grid, in.filter_upr);
  r.dynamic_error_m = r.indicated.ront_used_m() - r.true_profile.ront_used_m();
  // Step 3: the simulated rotation, run-up and transient included.
  if (in.simulate) {
    r.simulation = simulate_rotation(probe, p, in.rotation);
    r.simulated = figures_of(uniform_closed_profile(r.simulation->indicated), in.filter_upr);
    r.simulated_dynamic_error_m = r.simulated->ront_used_m() - r.true_profile.ront_used_m();
  }
  require_finite(
      FiniteCheck("RoundnessResult",
                  [&] { return roundness_inputs(p, in.rotation.speed_rad_s, "RoundnessInput.rotation.speed_rad_s"); }),
      r);
  return r;
}

namespace {
void require_finite_figures(const FiniteCheck& c, const RoundnessFigures& f) {
  c("circle.centre_x_m", f.circle.centre_x_m)("circle.centre_y_m", f.circle.centre_y_m)(
      "circle.radius_m", f.circle.radius_m)("ront_m", f.ront_m)("ront_filtered_m", f.ront_filtered_m);
}
}  // namespace

void require_finite(const FiniteCheck& check, const RoundnessResult& r) {
  require_finite_figures(check.nested("true_profile"), r.true_profile);
  require_finite_figures(check.nested("indicated"), r.indicated);
  if (r.simulated) require_finite_figures(check.nested("simulated"), *r.simulated);
  check("dynamic_error_m", r.dynamic_error_m)("simulated_dynamic_error_m", r.simulated_dynamic_error_m)(
      "speed_rad_s", r.speed_rad_s)("tangential_velocity_m_s", r.tangential_velocity_m_s);
  if (r.simulation) {
    const SimulatedRevolution& s = *r.simulation;
    check.nested("simulation")("run_up_s", s.run_up_s)("settling_s", s.settling_s)("duration_s", s.duration_s)(
        "revolutions", s.revolutions)("time_step_s", s.time_step_s);
    check.series("simulation.indicated.r_m", s.indicated.r_m);
  }
  check.series("true_grid.r_m", r.true_grid.r_m).series("indicated_grid.r_m", r.indicated_grid.r_m);
}

// ---- the plan ----

const char* to_string(ClosedPlanStatus s) {
  switch (s) {
    case ClosedPlanStatus::ok: return "ok";
    case ClosedPlanStatus::infeasible: return "infeasible";
    case ClosedPlanStatus::not_verified: return "not_verified";
  }
  return "unknown";
}

namespace {
ClosedPlanResult closed_plan(const Probe& probe, const ClosedProfile& p, const ClosedPlanInput& in) {
  if (!(in.tolerance_m > 0) || !std::isfinite(in.tolerance_m))
    throw InputError("ClosedPlanInput.tolerance_m", format_value(in.tolerance_m), "must be a finite length > 0");
  require_speed(in.max_speed_rad_s, "ClosedPlanInput.max_speed_rad_s");
  require_acceleration(in.acceleration_rad_s2, "ClosedPlanInput.acceleration_rad_s2");
  if (in.filter_upr) require_filter(*in.filter_upr, "ClosedPlanInput.filter_upr");
  validate(probe);
  ClosedPlanResult out;
  // Step 1: the true profile's RONt and spectrum, once.
  const ClosedProfile grid = uniform_closed_profile(p);
  const std::size_t n = grid.r_m.size();
  const auto x = spectrum_of(grid.r_m);
  // On a uniform grid 1, cos and sin are orthogonal to every other harmonic, so the least-squares
  // circle is harmonics 0 and 1 and the profile about it is the spectrum without them: RONt is the
  // peak-to-valley of that (no trigonometric calls per speed).
  std::vector<double> weight(x.size(), 1.0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (k < 2) weight[k] = 0;
    else if (in.filter_upr) weight[k] = roundness_transmission(static_cast<double>(k), *in.filter_upr);
  }
  auto used = [&](const std::vector<std::complex<double>>& spec) {
    auto s = spec;
    for (std::size_t k = 0; k < s.size(); ++k) s[k] *= weight[k];
    const auto r = samples_of(s, n);
    const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
    return *hi - *lo;
  };
  out.ront_true_m = used(x);
  // Step 2: the steady-state error at a speed: RONt of H(j k Omega) X_k (after the filter) - RONt_true.
  auto error_at = [&](double omega) {
    auto s = x;
    for (std::size_t k = 0; k < s.size(); ++k) s[k] *= frequency_response(probe, static_cast<double>(k) * omega);
    return used(s) - out.ront_true_m;
  };
  auto within = [&](double omega) { return std::fabs(error_at(omega)) <= in.tolerance_m; };
  // Step 3: the first speed where the error leaves the tolerance, on a log-spaced scan from 1e-6 of the
  // fastest speed (the error need not grow monotonically past a resonance: every speed up to the
  // result must be within), then bisection between the last speed within and the first outside.
  constexpr int scan = 241;
  double ok = 0, bad = 0;
  for (int i = 0; i < scan; ++i) {
    const double omega = in.max_speed_rad_s * std::pow(10.0, -6.0 + 6.0 * i / (scan - 1));
    if (within(omega)) {
      ok = omega;
      continue;
    }
    bad = omega;
    break;
  }
  if (ok == 0) {
    out.status = ClosedPlanStatus::infeasible;
    out.speed_rad_s = 0;
    out.dynamic_error_m = error_at(in.max_speed_rad_s * 1e-6);
    out.message = fmt::format("the RONt error is {} at {} already, beyond ClosedPlanInput.tolerance_m {}: loosen the tolerance",
                              format_quantity(out.dynamic_error_m, Quantity::length),
                              format_quantity(in.max_speed_rad_s * 1e-6, Quantity::angular_velocity),
                              format_quantity(in.tolerance_m, Quantity::length));
    return out;
  }
  double speed = ok;
  if (bad > 0) {
    for (int it = 0; it < 60 && bad - ok > 1e-12 * bad; ++it) {
      const double mid = 0.5 * (ok + bad);
      (within(mid) ? ok : bad) = mid;
    }
    speed = ok;
  } else {
    out.limited_by_max_speed = true;
  }
  // Step 4: verification by simulation with the run-up; 0.2 % slower while the simulation exceeds
  // (at the bound the steady state meets the tolerance exactly; the simulation differs by its hold's
  // error, ~1e-4 of the profile), at most 50 times (~10 %).
  const double steady_speed = speed;
  for (int attempt = 0; attempt < 50; ++attempt) {
    const SimulatedRevolution sim = simulate_rotation(probe, p, {speed, in.acceleration_rad_s2});
    const RoundnessFigures f = figures_of(uniform_closed_profile(sim.indicated), in.filter_upr);
    out.speed_rad_s = speed;
    out.dynamic_error_m = error_at(speed);
    out.simulated_dynamic_error_m = f.ront_used_m() - out.ront_true_m;
    out.run_up_s = sim.run_up_s;
    out.run_up_revolutions = in.acceleration_rad_s2 ? speed * speed / (2 * *in.acceleration_rad_s2) / two_pi : 0;
    out.settling_s = sim.settling_s;
    out.scan_time_s = sim.run_up_s + sim.settling_s + two_pi / speed;
    if (std::fabs(out.simulated_dynamic_error_m) <= in.tolerance_m) {
      out.status = ClosedPlanStatus::ok;
      out.message = fmt::format("ok: {} ({}), RONt error {} (simulated {}) within {}{}",
                                format_quantity(speed, Quantity::angular_velocity),
                                out.limited_by_max_speed ? "ClosedPlanInput.max_speed_rad_s" : "the tolerance binds",
                                format_quantity(out.dynamic_error_m, Quantity::length),
                                format_quantity(out.simulated_dynamic_error_m, Quantity::length),
                                format_quantity(in.tolerance_m, Quantity::length),
                                attempt ? fmt::format(", {:.2g} % below the steady-state bound after verification",
                                                      100 * (1 - speed / steady_speed))
                                        : "");
      return out;
    }
    speed *= 0.998;
  }
  out.status = ClosedPlanStatus::not_verified;
  out.message = fmt::format("the simulated RONt error {} exceeds ClosedPlanInput.tolerance_m {} at every speed tried "
                            "down to {}: loosen the tolerance",
                            format_quantity(out.simulated_dynamic_error_m, Quantity::length),
                            format_quantity(in.tolerance_m, Quantity::length),
                            format_quantity(out.speed_rad_s, Quantity::angular_velocity));
  return out;
}

}  // namespace

ClosedPlanResult plan_closed_profile(const Probe& probe, const ClosedProfile& p, const ClosedPlanInput& in) {
  ClosedPlanResult out = closed_plan(probe, p, in);
  require_finite(
      FiniteCheck("ClosedPlanResult",
                  [&] { return roundness_inputs(p, in.max_speed_rad_s, "ClosedPlanInput.max_speed_rad_s"); }),
      out);
  return out;
}

void require_finite(const FiniteCheck& check, const ClosedPlanResult& r) {
  check("speed_rad_s", r.speed_rad_s)("ront_true_m", r.ront_true_m)("dynamic_error_m", r.dynamic_error_m)(
      "simulated_dynamic_error_m", r.simulated_dynamic_error_m)("run_up_s", r.run_up_s)(
      "run_up_revolutions", r.run_up_revolutions)("settling_s", r.settling_s)("scan_time_s", r.scan_time_s);
}

}  // namespace scanbound

#pragma once
// ISO 16610-21 Gaussian profile filter (linear profile filter, mean line of the long-wave component).
//
// Weighting function (ISO 16610-21 eq. 1), cutoff wavelength lambda_c [m]:
//   s(x) = 1/(alpha lambda_c) exp(-pi (x/(alpha lambda_c))^2),   alpha = sqrt(ln 2 / pi) ~ 0.4697
// Amplitude transmission of the mean line for a sine of wavelength lambda:
//   a(lambda) = exp(-pi (alpha lambda_c / lambda)^2)   (50 % at lambda = lambda_c)
// The filtered profile is the mean line w(x) = integral s(x - t) z(t) dt; what the planner calls
// "the filtered profile" is that mean line (it keeps the form and waviness longer than lambda_c and
// removes the short-wave content, i.e. the noise whose curvature would otherwise dominate).
#include <vector>

#include "scanbound/surface.hpp"

namespace scanbound {

/// alpha = sqrt(ln 2 / pi) [1].
[[nodiscard]] double gaussian_filter_alpha();

/// Transmission a(lambda) of the mean line for wavelength lambda [m] at cutoff lambda_c [m] [1].
[[nodiscard]] double gaussian_transmission(double wavelength_m, double cutoff_m);

struct GaussianFilterOptions {
  double cutoff_m = 0.25e-3;  ///< lambda_c [m]
  /// Truncation of the weighting function at +-truncation * lambda_c [1]. ISO 16610-21 allows the
  /// truncation constant to be chosen; at 1.0 the discarded tail weight is below 1e-6.
  double truncation = 1.0;
};

/// Mean line of a sampled profile (x_i, z_i), returned at the same positions [m].
/// Uniformly sampled profiles (spacing constant to 1e-6 relative) are convolved with the sampled
/// weighting function (FFT for long kernels, direct sum otherwise); non-uniform ones with the
/// weighting function integrated by the trapezoidal rule over the actual spacing.
/// End effects: near the ends the kernel is cut by the profile's extent; the weights that remain are
/// renormalised to sum 1 (zero-order end correction, ISO 16610-28 style), so a constant profile stays
/// constant up to the ends.
/// Errors (InputError): fewer than 2 samples, x not strictly increasing, non-finite values, cutoff
/// not > 0, cutoff longer than the profile.
[[nodiscard]] std::vector<double> gaussian_filter(const std::vector<double>& x_m, const std::vector<double>& z_m,
                                    const GaussianFilterOptions& opt = {});

/// The same for a SampledProfile; returns the filtered profile on the same positions.
[[nodiscard]] SampledProfile gaussian_filter(const SampledProfile& p, const GaussianFilterOptions& opt = {});

/// ---- Stylus tip: the morphological upper envelope (ISO 16610-41 disk filter, closing by a disk) ----
/// The profile as a ball of radius r [m] meets it: the lowest point of the ball that rests on the
/// profile z (linear between the samples) with its centre above x,
///   z_tip(x) = max over x' in [x - r, x + r] of  z(x') + sqrt(r^2 - (x - x')^2) - r,
/// x' restricted to the profile's extent [x_0, x_{n-1}] (the ball does not hang over the ends).
/// z_tip >= z everywhere (x' = x), with equality where the profile's curvature radius is >= r and no
/// neighbour within r is higher; it is continuous and bridges steps and grooves narrower than the ball.
/// Computed exactly for the piecewise-linear profile (src/filter.cpp has the math). Errors
/// (InputError): fewer than 2 samples, x not strictly increasing, non-finite values, r not > 0.
/// at_m: where to evaluate [m] (any order, inside or outside the profile's extent).
[[nodiscard]] std::vector<double> tip_envelope(const std::vector<double>& x_m, const std::vector<double>& z_m, double tip_radius_m,
                                 const std::vector<double>& at_m);
/// The envelope as a sampled profile: evaluated at the samples and, where two samples are more than
/// max_spacing_m apart (> 0; 0 = no refinement), at evenly spaced points between them, so that the
/// envelope's arcs (radius r) are followed, linear between the points, to within max_spacing^2/(8 r).
/// Where arcs meet a flank or each other the envelope has kinks that need not fall on a point; a
/// chord of length h across a kink of slope change dm is off by up to dm h / 4. With max_error_m > 0
/// the intervals next to such a point are halved (up to 12 times) until dm h / 4 <= max_error_m [m].
[[nodiscard]] SampledProfile tip_envelope(const SampledProfile& p, double tip_radius_m, double max_spacing_m = 0,
                            double max_error_m = 0);


/// The surface whose slope and curvature a local (quasi-static) estimate uses: every sampled component
/// replaced by its ISO 16610-21 Gaussian mean line at cutoff_m [m] (filter.hpp gaussian_filter, on
/// the same positions, linear between them; slope and curvature are then the three-point differences
/// of the mean line), the analytic components as they are. The raw samples' differences amplify their
/// noise by 1/dx^2 (50 nm of noise at 2 um spacing is a curvature of order 1e4 1/m, a 10 um step one
/// of 1e3 1/m per sample); the mean line keeps the wavelengths longer than the cutoff (50 % at the
/// cutoff). Heights of the result are the mean line's: use it for derivatives, not for simulation.
/// InputError (naming cutoff) for cutoff_m not > 0 or longer than a sampled component.
[[nodiscard]] Surface mean_line_surface(const Surface& s, double cutoff_m);

}  // namespace scanbound

#pragma once
// Surfaces z(x) along the scan direction [m], with slope dz/dx [1] and curvature d2z/dx2 [1/m].
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "scanbound/gaps.hpp"
#include "scanbound/x3p.hpp"

namespace scanbound {

namespace detail {
struct SurfaceModel;
struct SurfaceAccess;  // builds a Surface from a model (the library's own surface kinds)
}  // namespace detail

/// A sampled profile (x_i, z_i) [m], x strictly increasing, >= 2 samples.
struct SampledProfile {
  std::vector<double> x;  ///< positions [m]
  std::vector<double> z;  ///< heights [m]
};

/// A surface: cheap to copy (shared immutable model).
class Surface {
 public:
  Surface();                                   ///< flat zero surface

  double height(double x_m) const;             ///< z(x) [m]
  /// z_m[i] = height(x_m[i]) for a block of positions [m] (same sizes, else InputError; z_m may alias
  /// x_m), without a virtual call per sample. Equal to height() to rounding: the sine and bump use
  /// the vector sine/cosine of glibc's libmvec (within 4 ulp), everything else is bit-identical.
  void heights(std::span<const double> x_m, std::span<double> z_m) const;
  double slope(double x_m) const;              ///< dz/dx [1]
  double curvature(double x_m) const;          ///< d2z/dx2 [1/m]
  /// slope_1[i] = slope(x_m[i]) [1] for a block of positions [m], as heights() (same sizes, else
  /// InputError; may alias): the sine and bump through the vector sine/cosine (within 4 ulp of
  /// slope()), everything else bit-identical.
  void slopes(std::span<const double> x_m, std::span<double> slope_1) const;
  /// curvature_1_m[i] = curvature(x_m[i]) [1/m], likewise.
  void curvatures(std::span<const double> x_m, std::span<double> curvature_1_m) const;
  /// Natural length of the surface [m]: the sampled span, the paper examples' length; 0 if unbounded.
  double length() const;
  /// Shortest length scale of its content [m] (sine spacing, bump width, sample spacing); used to
  /// choose simulation steps and grids.
  double shortest_feature() const;
  /// Period [m] of a periodic surface (a sine, or a sum of sines whose spacings divide the longest);
  /// 0 if not periodic.
  double period() const;
  /// Start of the surface [m] (first sample for sampled profiles, else 0).
  double start() const;
  std::string description() const;
  /// The samples if this is a sampled profile, else nullptr.
  const SampledProfile* sampled() const;

  /// Components, for sums (a surface that is not a sum is its own single component).
  std::vector<Surface> components() const;

 private:
  friend struct detail::SurfaceAccess;
  explicit Surface(std::shared_ptr<const detail::SurfaceModel> model);
  std::shared_ptr<const detail::SurfaceModel> model_;
};

/// z = A sin(2 pi x / l + phase); A the semi-amplitude [m], l the spacing [m], phase [rad].
/// length [m]: natural length (0 = unbounded).
[[nodiscard]] Surface sine_surface(double amplitude_m, double spacing_m, double phase_rad = 0, double length_m = 0);
/// Raised-cosine bump of height h [m] over width w [m] starting at x0 [m]:
///   z = h/2 (1 - cos(2 pi (x - x0)/w)) for x0 <= x <= x0 + w, 0 elsewhere. total_length [m].
[[nodiscard]] Surface bump_surface(double height_m, double width_m, double start_m, double total_length_m);
/// Constant slope z = slope * x (a tilt), e.g. the inclined line of the paper's Fig. 12.
[[nodiscard]] Surface tilt_surface(double slope);
/// Sum of components; the length is the largest, the shortest feature the smallest.
[[nodiscard]] Surface sum_surface(const std::vector<Surface>& parts);
/// Sampled profile, linear interpolation. Height is linear between samples; slope and curvature are
/// the three-point finite differences at the samples, linearly interpolated (slope of a sampled profile
/// is only as good as its samples: the planner smooths it first, ISO 16610-21).
[[nodiscard]] Surface sampled_surface(SampledProfile profile, std::string description = "sampled profile");

/// A user-defined surface (the extension point for shapes the library has no kind for): its height
/// z(x) [m], slope dz/dx [1] and curvature d2z/dx2 [1/m] as functions of x [m]. All three are needed:
/// the simulation uses the heights, the local model and the planner the slope and curvature (give them
/// exactly: a finite difference of z in them is what the planner would then trust).
struct SurfaceFunction {
  std::function<double(double)> height;     ///< z(x) [m]
  std::function<double(double)> slope;      ///< dz/dx [1]
  std::function<double(double)> curvature;  ///< d2z/dx2 [1/m]
  double length_m = 0;                      ///< natural length [m]; 0 = unbounded (the scan length is then given)
  double shortest_feature_m = 0;            ///< shortest length scale of the shape [m], > 0: sets the
                                            ///< simulation step and the planning grid
  double period_m = 0;                      ///< period [m] if the shape is periodic, else 0
  std::string description = "user-defined surface";
};
/// The surface of a SurfaceFunction. InputError naming SurfaceFunction.<field> for a missing function,
/// a shortest feature that is not a finite length > 0, a negative or non-finite length or period.
/// The functions are called from the simulation and the planner (possibly from several threads at
/// once): they must not change shared state.
[[nodiscard]] Surface function_surface(SurfaceFunction f);

/// True if the surface is a sampled profile or a sum with a sampled component.
[[nodiscard]] bool has_sampled_component(const Surface& s);

/// The paper's examples:
///  "paper-sine":   80 um peak-to-valley (A = 40 um), 2 mm spacing, 10 mm long
///  "paper-arc":    raised-cosine bump 200 um high over 30 mm between two 30 mm flats, 90 mm
///  "paper-runout": the guide's axial runout, 1 um amplitude at 170 um pitch
[[nodiscard]] std::vector<std::string> builtin_surface_names();

/// Parses a surface spec:
///   sine:amplitude=40um,spacing=2mm[,phase=0.5][,length=10mm]   or peak-to-valley=80um instead of amplitude
///   bump:height=200um,width=30mm[,start=30mm][,length=90mm]
///   paper-sine | paper-arc | paper-runout
///   SPEC+SPEC+...      sum of components
///   FILE.csv           sampled profile (see load_surface_csv)
///   FILE.x3p           an X3P profile (PRF); a surface (SUR) needs load_surface_x3p's row or column
[[nodiscard]] Surface parse_surface_spec(const std::string& spec);
/// CSV with a header naming columns and units, e.g. "x_mm,z_um"; x must increase strictly; >= 2 rows.
[[nodiscard]] Surface load_surface_csv(const std::string& path);

/// A profile read from a file, and what was done with its missing points.
struct LoadedSurface {
  Surface surface;  ///< the sampled profile (its description names the file, row/column and the gaps)
  GapReport gaps;   ///< missing points trimmed at the ends, interior gaps bridged
};
/// The sampled profile of an X3P file (x3p.hpp load_x3p_profile): a profile (PRF), or a row or column
/// of a surface (SUR); missing points handled by opt.gaps.
[[nodiscard]] LoadedSurface load_surface_x3p(const std::string& path, const X3PReadOptions& opt = {});
/// parse_surface_spec, with `opt` for a FILE.x3p spec (for any other spec a row, column or gap
/// option is an InputError naming X3PReadOptions.selection or .gaps: they apply to X3P files only).
[[nodiscard]] LoadedSurface parse_surface_spec(const std::string& spec, const X3PReadOptions& opt);

}  // namespace scanbound

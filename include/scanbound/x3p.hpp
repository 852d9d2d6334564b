#pragma once
// X3P files (ISO 25178-72, formerly ISO 5436-2 XML): a zip container holding main.xml (the axes, the
// instrument, the points or a link to them), md5checksum.hex, and optionally bindata/data.bin
// (little-endian points) and bindata/valid.bin (one bit per point, LSB first). Both schema
// generations (2007/2008 "ISO5436 - 2000" and 2020 ISO 25178-72, one target namespace) are read; files
// are written in the 2007 form, which the 2020 schema also accepts (docs/x3p.md). Profiles for the rest of the library come from x3p_profile (docs/x3p.md).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scanbound/gaps.hpp"

namespace scanbound {

/// Record1 FeatureType.
enum class X3PFeature {
  profile,      ///< PRF: one row of points along x
  surface,      ///< SUR: a matrix of points, x fastest
  point_cloud,  ///< PCL: a list of points with absolute x, y, z (not a profile)
};

/// An axis's DataType: how its values are stored.
enum class X3PDataType {
  int16,    ///< "I"
  int32,    ///< "L"
  float32,  ///< "F"
  float64,  ///< "D"
};

/// One axis of Record1 (CX, CY or CZ). A stored value s means offset_m + increment_m * s [m];
/// an incremental axis's i-th position is offset_m + i * increment_m [m].
struct X3PAxis {
  bool incremental = true;                       ///< AxisType I (true) or A (absolute, false)
  X3PDataType data_type = X3PDataType::float64;  ///< DataType
  double increment_m = 1;                        ///< Increment [m] (1 when absent)
  double offset_m = 0;                           ///< Offset [m] (0 when absent)
};

/// The contents of an X3P file, in SI units.
struct X3PFile {
  X3PFeature feature = X3PFeature::profile;  ///< Record1 FeatureType
  std::string revision;                      ///< Record1 Revision as written ("ISO5436 - 2000")
  X3PAxis x, y, z;                           ///< Record1 Axes CX, CY, CZ
  /// Record1 Axes Rotation r11..r33 (row-major) [1], if given; x3p_profile accepts a rotation about z
  /// alone (it keeps the profile) and refuses any other (docs/x3p.md).
  std::optional<std::array<double, 9>> rotation;
  std::size_t size_x = 0;  ///< MatrixDimension SizeX (PCL: ListDimension) [count]
  std::size_t size_y = 1;  ///< MatrixDimension SizeY (1 for PRF and PCL) [count]
  /// Heights [m], size_x * size_y, x fastest; a missing point (empty Datum, cleared valid bit, NaN or
  /// +-inf stored) is NaN.
  std::vector<double> z_m;
  /// Per point x [m] when CX is absolute (PCL), else empty; likewise y_m for CY.
  std::vector<double> x_m, y_m;
  std::size_t missing_points = 0;  ///< points that are NaN in z_m [count]
  bool binary = false;             ///< read from bindata/data.bin (DataLink), else from DataList
  // Record2 (optional in the file; "" when absent).
  std::string date;                ///< Date (ISO 8601 text)
  std::string creator;             ///< Creator
  std::string manufacturer;        ///< Instrument Manufacturer
  std::string model;               ///< Instrument Model
  std::string serial;              ///< Instrument Serial
  std::string instrument_version;  ///< Instrument Version
  std::string probing_system;      ///< ProbingSystem Type: Contacting, NonContacting or Software
  std::string identification;      ///< ProbingSystem Identification
  std::string comment;             ///< Comment
};

/// Limits that keep a hostile file from exhausting memory.
struct X3PLimits {
  std::size_t max_points = std::size_t{1} << 27;      ///< size_x * size_y at most [count]
  std::size_t max_xml_bytes = std::size_t{1} << 28;   ///< main.xml's size at most [bytes]
  std::size_t max_xml_depth = 64;                     ///< element nesting of main.xml at most [count]
};

/// Reads an X3P file. InputError (parameter = the path) with a message saying what is wrong: not a zip
/// archive or truncated; no main.xml; malformed XML, a DOCTYPE (no DTDs or entities), nesting deeper
/// than the limit; a missing or unknown FeatureType, AxisType or DataType; an MD5 of main.xml or of
/// a data link that disagrees with the checksum; a link that leaves the container ("..", an absolute
/// path); a linked file that is missing; a data size that disagrees with MatrixDimension; a Datum
/// that is not a number; an axis Increment that is not finite and > 0.
[[nodiscard]] X3PFile read_x3p(const std::string& path, const X3PLimits& limits = {});
/// The same from the bytes of an X3P file (origin names it in messages).
[[nodiscard]] X3PFile parse_x3p(std::span<const std::uint8_t> bytes, const std::string& origin,
                                const X3PLimits& limits = {});

/// Which profile of a file: a surface (SUR) needs a row or a column (0-based indices); a profile
/// (PRF) is its own single row (row 0 may be named).
struct X3PProfileSelection {
  std::optional<std::size_t> row;     ///< y index: the profile along x at that y [0-based]
  std::optional<std::size_t> column;  ///< x index: the profile along y at that x [0-based]
};

/// A profile taken out of an X3P file: positions and heights [m], missing points NaN.
struct X3PProfile {
  std::vector<double> x;  ///< positions along the profile [m]
  std::vector<double> z;  ///< heights [m]; NaN where a point is missing
  std::string description;  ///< e.g. "X3P surface FILE, row 3 of 634 (along x)"
};

/// The profile `sel` names. InputError (parameter X3PProfileSelection.row/.column or `origin`): a
/// point cloud (PCL: not a profile); a surface without a row or column, with both, or with an index
/// outside the matrix; a row other than 0 or a column of a profile; a direction whose axis is
/// absolute with positions that do not increase; a Rotation that is not a rotation matrix or tilts
/// the heights (anything but a rotation about the z axis, which leaves a profile unchanged).
[[nodiscard]] X3PProfile x3p_profile(const X3PFile& file, const X3PProfileSelection& sel, const std::string& origin);

/// Which profile of an X3P file, and what to do with its missing points.
struct X3PReadOptions {
  X3PProfileSelection selection;  ///< row or column of a surface
  GapOptions gaps;                ///< missing points: trimmed at the ends; interior ones refused or bridged
};

/// A profile read from an X3P file without missing points.
struct X3PLoadedProfile {
  std::vector<double> x;    ///< positions [m]
  std::vector<double> z;    ///< heights [m], all finite
  GapReport gaps;           ///< what was done with the missing points
  std::string description;  ///< x3p_profile's description, with the gap summary in parentheses if any
};

/// read_x3p, x3p_profile and close_gaps (gaps.hpp) in one: the profile a caller can use.
[[nodiscard]] X3PLoadedProfile load_x3p_profile(const std::string& path, const X3PReadOptions& opt = {});

/// What a written file says about its data.
struct X3PWriteOptions {
  std::string probing_system = "Software";  ///< ProbingSystem Type: Software for simulated data
  std::string comment;                      ///< Record2 Comment (e.g. where the data came from)
  std::string date;                         ///< Record2 Date; "" = now (UTC)
};

/// A profile (PRF) as an X3P file: x [m] uniformly spaced (increment = (x_last - x_0)/(n - 1); a
/// deviation from that grid of more than 1e-6 increments is an InputError naming the sample), z [m]
/// (NaN = missing: a cleared bit in valid.bin). z is stored as float64 in bindata/data.bin, so it reads
/// back bit for bit; Increment and Offset are written with 17 significant digits. Returns the bytes
/// of the zip archive. Record2 names scanbound and its version.
[[nodiscard]] std::string format_x3p_profile(const std::vector<double>& x_m, const std::vector<double>& z_m,
                                             const X3PWriteOptions& opt = {});
/// Writes format_x3p_profile's bytes to `path` atomically (io.hpp write_file_atomic).
void write_x3p_profile(const std::string& path, const std::vector<double>& x_m, const std::vector<double>& z_m,
                       const X3PWriteOptions& opt = {});

/// MD5 digest of bytes as 32 lower-case hex digits (libmd).
[[nodiscard]] std::string md5_hex(std::span<const std::uint8_t> bytes);

}  // namespace scanbound

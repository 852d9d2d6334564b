#pragma once
// Files: CSV tables with units in the header ("x_mm,z_um", "t_s,z_um", "v_mm_s"), and atomic writes
// (a temporary file renamed into place, so a failed run never leaves a half-written output).
#include <string>
#include <vector>

#include "scanbound/budget.hpp"
#include "scanbound/units.hpp"

namespace scanbound {

struct CsvColumn {
  std::string name;         ///< the column's name without its unit ("x", "z_indicated", "e_local")
  std::string unit;         ///< the unit ("mm", "um", "mm_s" -> "mm/s", "1" for a count)
  std::vector<double> values;  ///< in the file's units; to_si() converts
  std::string header;       ///< the header cell as written ("z_indicated_m", "x [mm]")
};

struct CsvTable {
  std::vector<CsvColumn> columns;
  /// The text of the comment lines ('#' and the blank after it removed), in file order: files written
  /// by scanbound record what they were made for there ("probe = paper-table1").
  std::vector<std::string> comments;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().values.size(); }
  /// Column by whole name, with or without its unit suffix ("z_indicated" or "z_indicated_m"; never
  /// a prefix: "e" is not "e_local"); throws InputError (parameter = origin) listing the columns.
  const CsvColumn& column(const std::string& name, const std::string& origin) const;
  bool has(const std::string& name) const;
  /// The value of a comment line "KEY = VALUE"; "" if there is none.
  std::string comment_value(const std::string& key) const;
};

/// Reads a whole text file after checking that it is a regular file (not a directory, device, pipe or
/// socket: /dev/zero would read forever) of at most max_bytes [B]. InputError(parameter, path, rule)
/// for a missing, unreadable, irregular or too large file.
[[nodiscard]] std::string read_text_file(const std::string& path, const std::string& parameter = "file",
                                         double max_bytes = max_input_file_bytes);

/// Reads a CSV file with a header. Each header cell is NAME_UNIT ("x_mm", "t_s", "v_mm_s",
/// "a_m_s2", "z_indicated_m", "e_local_m") or NAME [UNIT]: the unit is the longest tail after an
/// underscore that is a known unit (so a name may hold underscores), else everything after the first
/// underscore (then converting it names the unknown unit). A dimensionless count says "_1"
/// ("index_1"). Values are parsed as doubles; '#' lines are comments (kept in CsvTable::comments).
/// Errors (InputError naming the file, row and column): a missing or empty file, no header, a header
/// without units, a non-numeric or non-finite cell, a ragged row. Values stay in the file's units;
/// use to_si() to convert.
[[nodiscard]] CsvTable read_csv(const std::string& path);
/// The header of a CSV file (its columns, without values, and the comments before it), read line by
/// line up to the header only: what a caller that only asks which columns a file has reads (a 1e7-row
/// profile is not parsed to find its header). Errors as read_csv for the lines it reads.
[[nodiscard]] CsvTable read_csv_header(const std::string& path);
/// Parses CSV text (origin names the source in messages).
[[nodiscard]] CsvTable parse_csv(const std::string& text, const std::string& origin);
/// Converts a column to SI for the quantity q; the header unit must belong to q.
[[nodiscard]] std::vector<double> to_si(const CsvColumn& c, Quantity q, const std::string& origin);
/// The same, converting the column's own values in place and moving them out (no copy of a long
/// column); `c.values` is left empty.
[[nodiscard]] std::vector<double> to_si(CsvColumn&& c, Quantity q, const std::string& origin);
/// Header unit spelling to unit: "mm_s" -> "mm/s", "mm_s2" -> "mm/s^2", "um" -> "um".
[[nodiscard]] std::string header_unit_to_unit(const std::string& header_unit);

/// Writes `content` to `path` atomically (temp file + rename). Throws InputError naming the path when
/// the folder does not exist or is not writable.
void write_file_atomic(const std::string& path, const std::string& content);

/// Writes a CSV file atomically like write_file_atomic, streaming the rows (constant memory for any
/// number of rows); the text is format_csv's.
void write_csv_atomic(const std::string& path, const std::vector<std::string>& header,
                      const std::vector<const std::vector<double>*>& columns,
                      const std::vector<std::string>& comments = {});

/// CSV writer: header cells are given with their unit already ("x_m", "v_m_s"), values in SI.
/// Each of `comments` becomes a line "# TEXT" before the header.
[[nodiscard]] std::string format_csv(const std::vector<std::string>& header,
                       const std::vector<const std::vector<double>*>& columns,
                       const std::vector<std::string>& comments = {});

/// Checks that a strictly increasing axis is strictly increasing; InputError names the first bad row.
void require_strictly_increasing(const std::vector<double>& axis, const std::string& parameter);

}  // namespace scanbound

#pragma once
// Files: CSV tables with units in the header ("x_mm,z_um", "t_s,z_um", "v_mm_s"), and atomic writes
// (a temporary file renamed into place, so a failed run never leaves a half-written output).
#include <string>
#include <vector>

#include "scanbound/units.hpp"

namespace scanbound {

struct CsvColumn {
  std::string name;         // the column's name without its unit ("x")
  std::string unit;         // the unit as written ("mm", "um", "mm_s" -> "mm/s"); "" if none
  std::vector<double> values;  // converted to SI when read through read_csv_columns
};

struct CsvTable {
  std::vector<CsvColumn> columns;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().values.size(); }
  // Column by name; throws InputError (parameter = origin) listing the names present.
  const CsvColumn& column(const std::string& name, const std::string& origin) const;
  bool has(const std::string& name) const;
};

// Reads a CSV file with a header. Each header cell is NAME_UNIT ("x_mm", "t_s", "v_mm_s",
// "a_m_s2"); values are parsed as doubles. Errors (InputError naming the file, row and column): a
// missing or empty file, no header, a header without units, a non-numeric or non-finite cell, a
// ragged row. Values stay in the file's units; use to_si() to convert.
CsvTable read_csv(const std::string& path);
// Parses CSV text (origin names the source in messages).
CsvTable parse_csv(const std::string& text, const std::string& origin);
// Converts a column to SI for the quantity q; the header unit must belong to q.
std::vector<double> to_si(const CsvColumn& c, Quantity q, const std::string& origin);
// Header unit spelling to unit: "mm_s" -> "mm/s", "mm_s2" -> "mm/s^2", "um" -> "um".
std::string header_unit_to_unit(const std::string& header_unit);

// Writes `content` to `path` atomically (temp file + rename). Throws InputError naming the path when
// the folder does not exist or is not writable.
void write_file_atomic(const std::string& path, const std::string& content);

// CSV writer: header cells are given with their unit already ("x_m", "v_m_s"), values in SI.
std::string format_csv(const std::vector<std::string>& header,
                       const std::vector<const std::vector<double>*>& columns);

// Checks that a strictly increasing axis is strictly increasing; InputError names the first bad row.
void require_strictly_increasing(const std::vector<double>& axis, const std::string& parameter);

}  // namespace scanbound

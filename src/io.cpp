#include "scanbound/io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <span>
#include <sstream>
#include <unistd.h>

#if defined(__linux__)
#include <fcntl.h>
#include <sys/mman.h>
#endif

#include "scanbound/error.hpp"

#include "detail/huge_pages.hpp"
#include "detail/temp_files.hpp"

namespace scanbound {

namespace {
std::string_view trim_view(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}
std::string trim(std::string_view s) { return std::string(trim_view(s)); }

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, sep)) out.push_back(trim(cell));
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

// "x_mm" -> ("x", "mm"); "x [mm]" / "x (mm)" -> ("x", "mm"); "x" -> ("x", "").
// Without brackets the unit is the longest tail after an underscore that is a known unit, so names
// may hold underscores: "v_m_s" -> ("v", "m/s"), "e_local_m" -> ("e_local", "m"), "z_indicated_m" ->
// ("z_indicated", "m"). If no tail is a known unit, everything after the first underscore is taken
// as the unit ("x_furlong" -> ("x", "furlong")), so that converting the column names it.
std::pair<std::string, std::string> split_header(const std::string& cell) {
  auto open = cell.find_first_of("[(");
  if (open != std::string::npos) {
    auto close = cell.find_first_of("])", open);
    std::string unit = cell.substr(open + 1, close == std::string::npos ? std::string::npos
                                                                        : close - open - 1);
    return {trim(cell.substr(0, open)), trim(unit)};
  }
  const auto first = cell.find('_');
  if (first == std::string::npos) return {cell, ""};
  for (auto us = first; us != std::string::npos; us = cell.find('_', us + 1)) {
    const std::string unit = header_unit_to_unit(cell.substr(us + 1));
    if (us > 0 && is_known_unit(unit)) return {cell.substr(0, us), unit};
  }
  return {cell.substr(0, first), header_unit_to_unit(cell.substr(first + 1))};
}

bool names_column(const CsvColumn& c, const std::string& name) { return c.name == name || c.header == name; }
}  // namespace

std::string header_unit_to_unit(const std::string& hu) {
  // mm_s -> mm/s, mm_s2 -> mm/s^2, m_s3 -> m/s^3, mm_min -> mm/min
  std::string u = hu;
  auto us = u.find('_');
  if (us == std::string::npos) return u;
  std::string num = u.substr(0, us), den = u.substr(us + 1);
  if (den == "s2") den = "s^2";
  if (den == "s3") den = "s^3";
  return num + "/" + den;
}

const CsvColumn& CsvTable::column(const std::string& name, const std::string& origin) const {
  for (const auto& c : columns)
    if (names_column(c, name)) return c;
  std::string present;
  for (const auto& c : columns) present += (present.empty() ? "" : ", ") + c.header;
  throw InputError(origin, present,
                   fmt::format("has no column '{}' (columns present: {}; give a whole name, with or without its "
                               "unit)", name, present));
}

bool CsvTable::has(const std::string& name) const {
  for (const auto& c : columns)
    if (names_column(c, name)) return true;
  return false;
}

std::string CsvTable::comment_value(const std::string& key) const {
  for (const auto& line : comments) {
    const auto eq = line.find('=');
    if (eq != std::string::npos && trim(line.substr(0, eq)) == key) return trim(line.substr(eq + 1));
  }
  return {};
}

namespace {
bool csv_blank(char ch) { return ch == ' ' || ch == '\t'; }

// A plain decimal "[-]digits[.digits]" of at most 15 significant digits and no exponent, as
// profiles are written ("0.001000", "-0.42245"), without std::from_chars' general machinery: the
// digits as an integer D < 10^15 < 2^53 and the count k <= 22 of digits after the point, both exact
// in double, and v = D / 10^k is one correctly rounded IEEE division, so v is the double nearest to
// the decimal, as std::from_chars gives it (Clinger's fast path; tests/unit/test_csv_fast.cpp checks
// it against std::from_chars). Returns the end of the number, or null for anything else (more
// digits, an exponent, no digit before or after the point, "inf", "nan": std::from_chars reads those).
const char* plain_decimal(const char* p, const char* end, double& out) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const bool negative = p < end && *p == '-';
  if (negative) ++p;
  const char* const first = p;
  std::uint64_t digits = 0;  // wraps past 19 digits: such a number is left to std::from_chars
  auto is_digit = [](char ch) { return static_cast<unsigned char>(ch - '0') <= 9; };
  while (p < end && is_digit(*p)) digits = digits * 10 + static_cast<unsigned char>(*p++ - '0');
  const auto whole = p - first;
  if (whole == 0) return nullptr;  // ".5": std::from_chars
  std::ptrdiff_t after_point = 0;
  if (p < end && *p == '.') {
    const char* const point = ++p;
    while (p < end && is_digit(*p)) digits = digits * 10 + static_cast<unsigned char>(*p++ - '0');
    after_point = p - point;
    if (after_point == 0) return nullptr;  // "5.": std::from_chars
  }
  if (after_point > 22 || whole + after_point > 19) return nullptr;
  if (whole + after_point > 15) {  // more than 15 digits: count the significant ones (after leading zeros)
    std::ptrdiff_t leading = 0;
    for (const char* q = first; q < p && (*q == '0' || *q == '.'); ++q) leading += *q == '0';
    if (whole + after_point - leading > 15) return nullptr;
  }
  if (p < end && (is_digit(*p) || *p == '.' || *p == 'e' || *p == 'E')) return nullptr;
  const double v = static_cast<double>(digits) / kPow10[after_point];
  out = negative ? -v : v;
  return p;
}

// A data row as scanbound and most tools write it: numbers separated by commas, blanks (space, tab)
// around them, ended by a line break or the end of the text. Parsed straight from the text: each
// cell by std::from_chars from where the previous one ended (a number cannot run into a comma,
// blank or line break, so it reads exactly what the general path reads from the trimmed cell; a
// plain decimal by plain_decimal, which gives the same double), the values into `row`. Returns the end of the row's text, or null for anything else (a comment, a
// blank line, a cell that is not a finite number, a ragged row, other white space): the general
// path then reads the line and words the error.
const char* fast_csv_row(const char* p, const char* end, std::span<double> row) {
  for (std::size_t i = 0; i < row.size(); ++i) {
    while (p < end && csv_blank(*p)) ++p;
    if (p < end && *p == '+') ++p;
    double v = 0;
    if (const char* q = plain_decimal(p, end, v)) {
      p = q;
    } else {
      const auto [r, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || r == p || !std::isfinite(v)) return nullptr;
      p = r;
    }
    while (p < end && csv_blank(*p)) ++p;
    if (i + 1 < row.size()) {
      if (p == end || *p != ',') return nullptr;
      ++p;
    } else if (p < end && *p != '\n' && *p != '\r') {
      return nullptr;
    }
    row[i] = v;
  }
  return p;
}

// One pass over the text with string views: no copy of the text, no string per line or per cell
// (a 1e7-row profile is 2e7 cells); numbers by std::from_chars, a plain data row (fast_csv_row)
// without looking at it twice. The column vectors are reserved for the number of line breaks (an
// upper bound of the rows), with huge pages for long ones.
CsvTable parse_csv_text(std::string_view text, const std::string& origin) {
  CsvTable table;
  bool have_header = false;
  const std::size_t line_breaks = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  const char* pos = text.data();
  const char* const end = text.data() + text.size();
  size_t lineno = 0;
  std::vector<double> row;  // the values of one data row (fast_csv_row)
  while (pos < end) {
    ++lineno;
    if (have_header && !row.empty()) {  // a plain data row, read in place (else the general path below)
      if (const char* eol = fast_csv_row(pos, end, row)) {
        for (std::size_t i = 0; i < row.size(); ++i) table.columns[i].values.push_back(row[i]);
        pos = eol;
        if (pos < end && *pos++ == '\r' && pos < end && *pos == '\n') ++pos;  // past LF, CR or CRLF
        continue;
      }
    }
    // Line endings: LF, CRLF, and the CR alone of old Mac files (a CR not followed by LF ends a line).
    const char* eol = pos;
    while (eol < end && *eol != '\n' && *eol != '\r') ++eol;
    std::string_view line(pos, static_cast<std::size_t>(eol - pos));
    pos = eol;
    if (pos < end && *pos++ == '\r' && pos < end && *pos == '\n') ++pos;  // past LF, CR or CRLF
    if (lineno == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);  // UTF-8 byte-order mark
    const std::string_view t = trim_view(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      table.comments.push_back(trim(t.substr(1)));
      continue;
    }
    if (!have_header) {
      const auto cells = split(std::string(t), ',');
      if (const auto sep = t.find_first_of(";\t"); sep != std::string::npos && cells.size() == 1)
        throw InputError(origin, std::string(t),
                         fmt::format("has its columns separated by {}: separate them by commas, e.g. x_mm,z_um",
                                     t[sep] == ';' ? "semicolons" : "tabs"));
      // The header must name every column with a unit.
      for (const auto& c : cells) {
        double dummy;
        auto [p, ec] = std::from_chars(c.data(), c.data() + c.size(), dummy);
        if (ec == std::errc() && !c.empty())
          throw InputError(origin, std::string(t),
                           "has no header: the first line must name the columns with units, e.g. "
                           "x_mm,z_um or t_s,z_um");
        auto [name, unit] = split_header(c);
        if (name.empty() || unit.empty())
          throw InputError(origin, std::string(t),
                           fmt::format("has a header cell '{}' without a unit: name each column "
                                       "with its unit, e.g. x_mm,z_um or t_s,z_um",
                                       c));
        for (const auto& prev : table.columns)
          if (prev.name == name)
            throw InputError(origin, std::string(t),
                             fmt::format("names the column '{}' twice ('{}' and '{}'): give each column its own name",
                                         name, prev.header, c));
        table.columns.push_back({name, unit, {}, c});
        table.columns.back().values.reserve(line_breaks);
        detail::advise_huge_pages(table.columns.back().values.data(), line_breaks * sizeof(double));
      }
      have_header = true;
      row.assign(table.columns.size(), 0.0);
      continue;
    }
    const std::size_t cells = static_cast<std::size_t>(std::count(t.begin(), t.end(), ',')) + 1;
    if (cells != table.columns.size())
      throw InputError(origin, std::string(t),
                       fmt::format("line {} has {} cells; the header has {} columns", lineno, cells,
                                   table.columns.size()));
    std::size_t from = 0;
    for (size_t i = 0; i < cells; ++i) {
      const std::size_t comma = std::min(t.find(',', from), t.size());
      const std::string_view c = trim_view(t.substr(from, comma - from));
      from = comma + 1;
      double v = 0;
      const char* b = c.data();
      const char* e = c.data() + c.size();
      if (b != e && *b == '+') ++b;
      auto [p, ec] = std::from_chars(b, e, v);
      if (ec != std::errc() || p != e || c.empty())
        throw InputError(origin, std::string(c),
                         fmt::format("line {}, column '{}': cell is not a number", lineno,
                                     table.columns[i].name));
      if (!std::isfinite(v))
        throw InputError(origin, std::string(c),
                         fmt::format("line {}, column '{}': cell is not finite (NaN or inf)", lineno,
                                     table.columns[i].name));
      table.columns[i].values.push_back(v);
    }
  }
  if (!have_header)
    throw InputError(origin, "", "is empty: expected a header with units (e.g. x_mm,z_um) and rows");
  return table;
}

}  // namespace

CsvTable parse_csv(const std::string& text, const std::string& origin) { return parse_csv_text(text, origin); }

namespace {
// The checks before a file is read: it exists, is a regular file, its size (returned) is known.
std::uintmax_t readable_file_size(const std::string& path, const std::string& parameter) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw InputError(parameter, path, "does not exist");
  if (fs::is_directory(st)) throw InputError(parameter, path, "is a directory, not a file");
  if (!fs::is_regular_file(st))
    throw InputError(parameter, path, "is not a regular file (a device, pipe or socket): give a file on disk");
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(parameter, path, "cannot be read: " + ec.message());
  return size;
}

// The end of the header line in `text` (the first line neither blank nor a '#' comment), if it is
// complete there (ended by a line break, or `whole`: the text is the whole file).
std::optional<std::size_t> header_end(std::string_view text, bool whole) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t eol = std::min(text.find_first_of("\r\n", pos), text.size());
    if (eol == text.size() && !whole) return std::nullopt;
    std::string_view line = trim_view(text.substr(pos, eol - pos));
    if (pos == 0 && line.starts_with("\xEF\xBB\xBF")) line = trim_view(line.substr(3));
    if (!line.empty() && line[0] != '#') return eol;
    pos = eol + 1;
  }
  return std::nullopt;
}
}  // namespace

CsvTable read_csv_header(const std::string& path) {
  const auto size = readable_file_size(path, "file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError("file", path, "cannot be read");
  std::string text;
  for (std::size_t chunk = 1 << 16; static_cast<std::uintmax_t>(text.size()) < size; chunk *= 2) {
    const std::size_t old = text.size();
    text.resize(old + chunk);
    f.read(text.data() + old, static_cast<std::streamsize>(chunk));
    text.resize(old + static_cast<std::size_t>(f.gcount()));
    const bool whole = !f || static_cast<std::uintmax_t>(text.size()) >= size;
    if (const auto end = header_end(text, whole)) {
      text.resize(*end);
      break;
    }
    if (whole || text.size() == old) break;
  }
  if (text.find('\0') != std::string::npos)
    throw InputError("file", path, "is not a text CSV file (it holds NUL bytes)");
  return parse_csv(text, path);
}

namespace {
// The size rule of read_text_file, before anything is read.
std::uintmax_t checked_input_size(const std::string& path, const std::string& parameter, double max_bytes) {
  const auto size = readable_file_size(path, parameter);
  if (static_cast<double>(size) > max_bytes)
    throw InputError(parameter, path,
                     fmt::format("is {}, larger than the {} an input file may have: give a shorter file "
                                 "(every row is held in memory)",
                                 format_bytes(static_cast<double>(size)), format_bytes(max_bytes)));
  return size;
}

// A regular file's bytes mapped read-only (the page cache itself: no copy, no zeroed buffer; the
// pages mapped at once, MAP_POPULATE, not faulted in one by one). Empty when the file is empty or
// cannot be mapped: then it is read as text.
struct MappedFile {
  const char* data = nullptr;
  std::size_t size = 0;
  MappedFile(const std::string& path, std::size_t bytes) {
#if defined(__linux__)
    if (bytes == 0) return;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    void* p = ::mmap(nullptr, bytes, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    ::close(fd);
    if (p == MAP_FAILED) return;
    data = static_cast<const char*>(p);
    size = bytes;
#else
    (void)path, (void)bytes;
#endif
  }
  ~MappedFile() {
#if defined(__linux__)
    if (data) ::munmap(const_cast<char*>(data), size);
#endif
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
};
}  // namespace

// Read in blocks into a reserved string: no zeroed buffer of the file's size (std::string(size, 0)
// wrote every byte once before the read wrote it again).
std::string read_text_file(const std::string& path, const std::string& parameter, double max_bytes) {
  const auto size = checked_input_size(path, parameter, max_bytes);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(parameter, path, "cannot be read");
  std::string text;
  text.reserve(static_cast<std::size_t>(size));
  detail::advise_huge_pages(text.data(), static_cast<std::size_t>(size));
  char block[1 << 16];
  while (static_cast<std::uintmax_t>(text.size()) < size && f) {
    const auto want = std::min<std::uintmax_t>(sizeof block, size - text.size());
    f.read(block, static_cast<std::streamsize>(want));
    if (f.gcount() <= 0) break;
    text.append(block, static_cast<std::size_t>(f.gcount()));
  }
  return text;
}

// The file mapped and parsed in place (the same rules and messages as read_text_file + parse_csv).
CsvTable read_csv(const std::string& path) {
  const auto size = checked_input_size(path, "file", max_input_file_bytes);
  const MappedFile m(path, static_cast<std::size_t>(size));
  std::string read;  // the text, where the file could not be mapped
  if (!m.data) read = read_text_file(path, "file");
  const std::string_view text = m.data ? std::string_view(m.data, m.size) : std::string_view(read);
  if (text.find('\0') != std::string_view::npos)
    throw InputError("file", path, "is not a text CSV file (it holds NUL bytes)");
  return parse_csv_text(text, path);
}

std::vector<double> to_si(const CsvColumn& c, Quantity q, const std::string& origin) {
  double f = unit_factor(c.unit, q, origin + " column '" + c.name + "' unit");
  // Reserved (huge pages for a long column) and appended: no zeroed vector written twice.
  std::vector<double> out;
  out.reserve(c.values.size());
  detail::advise_huge_pages(out.data(), c.values.size() * sizeof(double));
  for (const double v : c.values) out.push_back(v * f);
  return out;
}

std::vector<double> to_si(CsvColumn&& c, Quantity q, const std::string& origin) {
  const double f = unit_factor(c.unit, q, origin + " column '" + c.name + "' unit");
  std::vector<double> out = std::move(c.values);
  c.values.clear();
  if (f != 1)
    for (double& v : out) v *= f;  // the same product as the copying to_si
  return out;
}

namespace {
// The one atomic write: `write` fills a temporary file next to the target, which then replaces it by
// rename(2). A write that fails part-way (a full disk) or is interrupted (detail::TempGuard) leaves
// the old file as it was and no temporary behind. A symbolic link is followed, so the link stays a link.
void write_atomic_with(const std::string& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  const fs::path p = detail::output_target(path, "output file");
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError("output file", path, fmt::format("cannot be written: folder '{}' does not exist", dir.string()));
  fs::path tmp = dir / (".scanbound-tmp-" + std::to_string(::getpid()) + "-" + p.filename().string());
  detail::TempGuard guard(tmp);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError("output file", path, "cannot be written: the folder is not writable");
    write(f);
    f.close();  // flushes: a full disk shows here
    if (!f) {
      fs::remove(tmp, ec);
      throw InputError("output file", path, "could not be written completely (disk full?)");
    }
  }
  fs::rename(tmp, p, ec);
  if (ec) {
    fs::remove(tmp);
    throw InputError("output file", path, "cannot be written: " + ec.message());
  }
}

// CSV text: the comment lines and the header, then the rows, shortest round-trip decimal of each
// value (std::to_chars). Rows go to `sink` in blocks of about 1 MB, so a file of any length is
// written in constant memory.
void emit_csv(const std::vector<std::string>& header, const std::vector<const std::vector<double>*>& columns,
              const std::vector<std::string>& comments, const std::function<void(const std::string&)>& sink) {
  std::string out;
  for (const auto& c : comments) out += "# " + c + '\n';
  for (size_t i = 0; i < header.size(); ++i) out += (i ? "," : "") + header[i];
  out += '\n';
  const size_t n = columns.empty() ? 0 : columns.front()->size();
  constexpr size_t block = size_t{1} << 20;
  out.reserve(std::min(block + 1024, out.size() + n * columns.size() * 16));
  char buf[32];
  for (size_t r = 0; r < n; ++r) {
    for (size_t c = 0; c < columns.size(); ++c) {
      if (c) out += ',';
      auto [p, ec] = std::to_chars(buf, buf + sizeof buf, (*columns[c])[r]);
      out.append(buf, p);
    }
    out += '\n';
    if (out.size() >= block) {
      sink(out);
      out.clear();
    }
  }
  sink(out);
}
}  // namespace

void write_file_atomic(const std::string& path, const std::string& content) {
  write_atomic_with(path, [&](std::ostream& f) { f << content; });
}

void write_csv_atomic(const std::string& path, const std::vector<std::string>& header,
                      const std::vector<const std::vector<double>*>& columns, const std::vector<std::string>& comments) {
  write_atomic_with(path, [&](std::ostream& f) {
    emit_csv(header, columns, comments, [&](const std::string& text) { f.write(text.data(), static_cast<std::streamsize>(text.size())); });
  });
}

std::string format_csv(const std::vector<std::string>& header,
                       const std::vector<const std::vector<double>*>& columns,
                       const std::vector<std::string>& comments) {
  std::string out;
  emit_csv(header, columns, comments, [&](const std::string& text) { out += text; });
  return out;
}

void require_strictly_increasing(const std::vector<double>& axis, const std::string& parameter) {
  for (size_t i = 1; i < axis.size(); ++i)
    if (!(axis[i] > axis[i - 1]))
      throw InputError(parameter, fmt::format("{:g} after {:g}", axis[i], axis[i - 1]),
                       fmt::format("at row {} is not strictly increasing: the axis must increase "
                                   "from row to row (sort it and remove repeated values)",
                                   i + 1));
}

}  // namespace scanbound

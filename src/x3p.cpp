// X3P reading and writing (docs/x3p.md): libzip for the container, pugixml for main.xml, libmd for MD5.
#include "scanbound/x3p.hpp"

#include <fmt/format.h>
#include <md5.h>
#include <zip.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <pugixml.hpp>
#include <sstream>

#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/version.hpp"

namespace scanbound {

std::string md5_hex(std::span<const std::uint8_t> bytes) {
  MD5_CTX ctx;
  MD5Init(&ctx);
  MD5Update(&ctx, bytes.data(), bytes.size());
  std::uint8_t digest[MD5_DIGEST_LENGTH];
  MD5Final(digest, &ctx);
  std::string hex;
  for (std::uint8_t b : digest) hex += fmt::format("{:02x}", b);
  return hex;
}

namespace {

constexpr const char* x3p_namespace = "http://www.opengps.eu/2008/ISO5436_2";
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(std::string_view s) {
  const char* ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(ws);
  return std::string(s.substr(b, e - b + 1));
}

// ---- the container (libzip) ----

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};
using Zip = std::unique_ptr<zip_t, ZipCloser>;

Zip open_archive(std::span<const std::uint8_t> bytes, const std::string& origin) {
  zip_error_t err;
  zip_error_init(&err);
  zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &err);
  if (!src) {
    const std::string msg = zip_error_strerror(&err);
    zip_error_fini(&err);
    throw InputError(origin, "(archive)", "cannot be read: " + msg);
  }
  zip_t* za = zip_open_from_source(src, ZIP_RDONLY | ZIP_CHECKCONS, &err);
  if (!za) {
    const std::string msg = zip_error_strerror(&err);
    zip_source_free(src);
    zip_error_fini(&err);
    throw InputError(origin, fmt::format("{} bytes", bytes.size()),
                     "is not an X3P file: not a complete zip archive (truncated or damaged?): " + msg);
  }
  zip_error_fini(&err);
  return Zip(za);
}

// A link inside the container: relative, no "..", no drive or scheme, no backslash.
void require_inside(const std::string& link, const std::string& origin, const std::string& what) {
  bool bad = link.empty() || link.front() == '/' || link.find('\\') != std::string::npos ||
             link.find(':') != std::string::npos || link.find('\0') != std::string::npos;
  std::size_t start = 0;
  while (!bad && start <= link.size()) {
    const std::size_t slash = std::min(link.find('/', start), link.size());
    if (link.compare(start, slash - start, "..") == 0) bad = true;
    start = slash + 1;
  }
  if (bad)
    throw InputError(origin, link,
                     fmt::format("is refused as {}: a link must name a file inside the container "
                                 "(a relative path without '..', e.g. bindata/data.bin)", what));
}

// The entry `name` (nullopt if absent when !required); its size must be at most max_size and, when
// given, exactly expected_size.
std::optional<std::string> read_entry(zip_t* za, const std::string& name, const std::string& origin, bool required,
                                      std::size_t max_size, std::optional<std::size_t> expected_size = {}) {
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat(za, name.c_str(), 0, &st) != 0) {
    if (!required) return std::nullopt;
    throw InputError(origin, name, "is missing from the archive (main.xml names it)");
  }
  if (!(st.valid & ZIP_STAT_SIZE)) throw InputError(origin, name, "has no size in the archive");
  if (expected_size && st.size != *expected_size)
    throw InputError(origin, fmt::format("{} of {} bytes", name, st.size),
                     fmt::format("disagrees with main.xml: MatrixDimension and DataType need {} bytes", *expected_size));
  if (st.size > max_size)
    throw InputError(origin, fmt::format("{} of {} bytes", name, st.size),
                     fmt::format("is larger than the limit of {} bytes", max_size));
  zip_file_t* f = zip_fopen(za, name.c_str(), 0);
  if (!f) throw InputError(origin, name, std::string("cannot be opened in the archive: ") + zip_strerror(za));
  std::string data(static_cast<std::size_t>(st.size), '\0');
  std::size_t got = 0;
  while (got < data.size()) {
    const zip_int64_t n = zip_fread(f, data.data() + got, data.size() - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  // One more read reaches the end, where libzip checks the CRC.
  char extra;
  const zip_int64_t tail = got == data.size() ? zip_fread(f, &extra, 1) : -1;
  const std::string err = zip_file_strerror(f);
  zip_fclose(f);
  if (got != data.size() || tail != 0)
    throw InputError(origin, name, "cannot be read completely from the archive (truncated or damaged?): " + err);
  return data;
}

// ---- main.xml (pugixml) ----

// The element's name without its namespace prefix ("p:ISO5436_2" -> "ISO5436_2").
std::string_view local_name(const pugi::xml_node& n) {
  std::string_view s = n.name();
  const auto colon = s.find(':');
  return colon == std::string_view::npos ? s : s.substr(colon + 1);
}

pugi::xml_node child(const pugi::xml_node& n, std::string_view name) {
  for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling())
    if (c.type() == pugi::node_element && local_name(c) == name) return c;
  return {};
}

struct Xml {
  std::string origin;
  std::string text_of(const pugi::xml_node& n) const { return trim(n.child_value()); }
  pugi::xml_node need(const pugi::xml_node& n, std::string_view name, const std::string& where) const {
    pugi::xml_node c = child(n, name);
    if (!c) throw InputError(origin, fmt::format("main.xml {}", where), fmt::format("has no element {}", name));
    return c;
  }
  std::string need_text(const pugi::xml_node& n, std::string_view name, const std::string& where) const {
    return text_of(need(n, name, where));
  }
};

// A number as X3P files write it: surrounding blanks, a leading '+', "2.e-06", "1.6E-0002".
std::optional<double> parse_number(std::string_view text) {
  std::string t = trim(text);
  std::string_view s = t;
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '-' || s.front() == '+')) return std::nullopt;  // "+-3"
  }
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

double number(const Xml& x, const std::string& text, const std::string& where) {
  const auto v = parse_number(text);
  if (!v || !std::isfinite(*v))
    throw InputError(x.origin, text, fmt::format("in main.xml {} is not a finite number", where));
  return *v;
}

std::size_t count(const Xml& x, const std::string& text, const std::string& where) {
  std::size_t v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size())
    throw InputError(x.origin, text, fmt::format("in main.xml {} is not a count (a whole number >= 0)", where));
  return v;
}

struct DepthWalker : pugi::xml_tree_walker {
  std::size_t limit;
  explicit DepthWalker(std::size_t l) : limit(l) {}
  bool for_each(pugi::xml_node&) override { return static_cast<std::size_t>(depth()) < limit; }
};

pugi::xml_document parse_main_xml(const std::string& text, const std::string& origin, const X3PLimits& limits) {
  pugi::xml_document doc;
  // parse_doctype keeps a DOCTYPE as a node so that it can be refused: X3P has no DTD, and no entity
  // beyond XML's five is ever expanded (pugixml does not expand them; a DTD is refused outright).
  const pugi::xml_parse_result res =
      doc.load_buffer(text.data(), text.size(), pugi::parse_default | pugi::parse_doctype, pugi::encoding_auto);
  if (!res)
    throw InputError(origin, fmt::format("main.xml at byte {}", res.offset),
                     fmt::format("is not well-formed XML: {}", res.description()));
  for (pugi::xml_node n = doc.first_child(); n; n = n.next_sibling())
    if (n.type() == pugi::node_doctype)
      throw InputError(origin, "main.xml", "has a DOCTYPE: X3P files have no DTD, and entities are not expanded");
  DepthWalker walker(limits.max_xml_depth);
  if (!doc.traverse(walker))
    throw InputError(origin, "main.xml",
                     fmt::format("nests elements deeper than {} levels (X3P needs 5)", limits.max_xml_depth));
  return doc;
}

X3PDataType data_type(const Xml& x, const std::string& t, const std::string& axis) {
  if (t == "I") return X3PDataType::int16;
  if (t == "L") return X3PDataType::int32;
  if (t == "F") return X3PDataType::float32;
  if (t == "D") return X3PDataType::float64;
  throw InputError(x.origin, t,
                   fmt::format("is not a known DataType of axis {}: use I (int16), L (int32), F (float32) or D (float64)", axis));
}

std::size_t type_size(X3PDataType t) {
  switch (t) {
    case X3PDataType::int16: return 2;
    case X3PDataType::int32: return 4;
    case X3PDataType::float32: return 4;
    case X3PDataType::float64: return 8;
  }
  return 8;
}

X3PAxis parse_axis(const Xml& x, const pugi::xml_node& axes, const char* name) {
  const std::string where = fmt::format("Record1/Axes/{}", name);
  const pugi::xml_node n = x.need(axes, name, "Record1/Axes");
  X3PAxis a;
  const std::string type = x.need_text(n, "AxisType", where);
  if (type == "I") a.incremental = true;
  else if (type == "A") a.incremental = false;
  else throw InputError(x.origin, type, fmt::format("is not a known AxisType of axis {}: use I (incremental) or A (absolute)", name));
  if (pugi::xml_node d = child(n, "DataType")) a.data_type = data_type(x, x.text_of(d), name);
  else if (!a.incremental)
    throw InputError(x.origin, fmt::format("main.xml {}", where), "has no DataType (an absolute axis needs one)");
  if (pugi::xml_node inc = child(n, "Increment")) a.increment_m = number(x, x.text_of(inc), where + "/Increment");
  if (pugi::xml_node off = child(n, "Offset")) a.offset_m = number(x, x.text_of(off), where + "/Offset");
  if (!(a.increment_m > 0) && (a.incremental || a.data_type == X3PDataType::int16 || a.data_type == X3PDataType::int32))
    throw InputError(x.origin, format_value(a.increment_m), fmt::format("is not an Increment > 0 of axis {}", name));
  if (a.increment_m == 0)
    throw InputError(x.origin, "0", fmt::format("is not a valid Increment of axis {}: it must not be 0", name));
  return a;
}

// The value an axis stores as s: offset + increment s (an increment of 1 and an offset of 0 leave s as
// it is, bit for bit).
double scaled(const X3PAxis& a, double s) {
  if (!std::isfinite(s)) return nan;
  if (a.increment_m != 1) s *= a.increment_m;
  if (a.offset_m != 0) s += a.offset_m;
  return s;
}

void parse_record1(const Xml& x, const pugi::xml_node& root, X3PFile& f) {
  const pugi::xml_node r1 = x.need(root, "Record1", "root element");
  if (pugi::xml_node rev = child(r1, "Revision")) f.revision = x.text_of(rev);
  const std::string feature = x.need_text(r1, "FeatureType", "Record1");
  if (feature == "PRF") f.feature = X3PFeature::profile;
  else if (feature == "SUR") f.feature = X3PFeature::surface;
  else if (feature == "PCL") f.feature = X3PFeature::point_cloud;
  else throw InputError(x.origin, feature, "is not a known FeatureType: use PRF (profile), SUR (surface) or PCL (point cloud)");
  const pugi::xml_node axes = x.need(r1, "Axes", "Record1");
  f.x = parse_axis(x, axes, "CX");
  f.y = parse_axis(x, axes, "CY");
  f.z = parse_axis(x, axes, "CZ");
  if (f.z.incremental) throw InputError(x.origin, "I", "is not allowed as the AxisType of CZ: heights are absolute (A)");
  if (f.feature == X3PFeature::point_cloud && (f.x.incremental || f.y.incremental))
    throw InputError(x.origin, "PCL", "needs absolute CX and CY axes (AxisType A)");
  if (pugi::xml_node rot = child(axes, "Rotation")) {
    std::array<double, 9> r{};
    const char* names[] = {"r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33"};
    for (int i = 0; i < 9; ++i)
      r[i] = number(x, x.need_text(rot, names[i], "Record1/Axes/Rotation"), std::string("Rotation/") + names[i]);
    f.rotation = r;
  }
}

void parse_record2(const Xml& x, const pugi::xml_node& root, X3PFile& f) {
  const pugi::xml_node r2 = child(root, "Record2");
  if (!r2) return;
  auto text = [&](const pugi::xml_node& n, const char* name) { return x.text_of(child(n, name)); };
  f.date = text(r2, "Date");
  f.creator = text(r2, "Creator");
  f.comment = text(r2, "Comment");
  const pugi::xml_node ins = child(r2, "Instrument");
  f.manufacturer = text(ins, "Manufacturer");
  f.model = text(ins, "Model");
  f.serial = text(ins, "Serial");
  f.instrument_version = text(ins, "Version");
  const pugi::xml_node ps = child(r2, "ProbingSystem");
  f.probing_system = text(ps, "Type");
  f.identification = text(ps, "Identification");
}

// The absolute axes, in the order their values are stored per point (x, y, z).
std::vector<const X3PAxis*> stored_axes(const X3PFile& f) {
  std::vector<const X3PAxis*> axes;
  if (!f.x.incremental) axes.push_back(&f.x);
  if (!f.y.incremental) axes.push_back(&f.y);
  axes.push_back(&f.z);
  return axes;
}

// Stores point i's values (one per stored axis; NaN = missing) in the file's vectors.
void store_point(X3PFile& f, std::size_t i, const std::vector<double>& v) {
  std::size_t k = 0;
  if (!f.x.incremental) f.x_m[i] = scaled(f.x, v[k++]);
  if (!f.y.incremental) f.y_m[i] = scaled(f.y, v[k++]);
  f.z_m[i] = scaled(f.z, v[k]);
}

std::optional<double> integral(double v, X3PDataType t) {
  if (t == X3PDataType::float32 || t == X3PDataType::float64) return v;
  const double lo = t == X3PDataType::int16 ? -32768.0 : -2147483648.0;
  const double hi = t == X3PDataType::int16 ? 32767.0 : 2147483647.0;
  if (v != std::floor(v) || v < lo || v > hi) return std::nullopt;
  return v;
}

void read_data_list(const Xml& x, const pugi::xml_node& list, X3PFile& f) {
  const auto axes = stored_axes(f);
  const std::size_t n = f.z_m.size();
  std::size_t i = 0;
  std::vector<double> v(axes.size());
  for (pugi::xml_node d = list.first_child(); d; d = d.next_sibling()) {
    if (d.type() != pugi::node_element || local_name(d) != "Datum") continue;
    if (i >= n)
      throw InputError(x.origin, "more Datum elements", fmt::format("than MatrixDimension's {} points", n));
    const std::string text = x.text_of(d);
    std::fill(v.begin(), v.end(), nan);
    if (!text.empty()) {  // an empty <Datum/> is a missing point
      std::size_t start = 0;
      for (std::size_t k = 0; k < axes.size(); ++k) {
        const std::size_t semi = text.find(';', start);
        if (k + 1 < axes.size() && semi == std::string::npos)
          throw InputError(x.origin, text, fmt::format("at Datum {} has fewer than the {} values ';'-separated the absolute axes need",
                                                       i, axes.size()));
        const std::string part = trim(text.substr(start, k + 1 < axes.size() ? semi - start : std::string::npos));
        start = semi == std::string::npos ? text.size() : semi + 1;
        if (part.empty()) continue;  // a missing value
        const auto num = parse_number(part);
        if (!num) throw InputError(x.origin, part, fmt::format("at Datum {} (0-based) is not a number", i));
        if (std::isfinite(*num)) {
          const auto ok = integral(*num, axes[k]->data_type);
          if (!ok) throw InputError(x.origin, part, fmt::format("at Datum {} is not a value of the axis's integer DataType", i));
          v[k] = *ok;
        }
      }
    }
    store_point(f, i, v);
    ++i;
  }
  if (i != n)
    throw InputError(x.origin, fmt::format("{} Datum elements", i),
                     fmt::format("disagree with MatrixDimension: {} points", n));
}

double decode(const std::uint8_t* p, X3PDataType t) {
  std::uint64_t u = 0;
  const std::size_t size = type_size(t);
  for (std::size_t b = 0; b < size; ++b) u |= std::uint64_t{p[b]} << (8 * b);  // little-endian
  switch (t) {
    case X3PDataType::int16: return static_cast<std::int16_t>(static_cast<std::uint16_t>(u));
    case X3PDataType::int32: return static_cast<std::int32_t>(static_cast<std::uint32_t>(u));
    case X3PDataType::float32: return std::bit_cast<float>(static_cast<std::uint32_t>(u));
    case X3PDataType::float64: return std::bit_cast<double>(u);
  }
  return nan;
}

void verify_md5(const Xml& x, const std::string& data, const std::string& expected, const std::string& name) {
  if (expected.empty()) return;
  const std::string got = md5_hex(bytes_of(data));
  if (lower(expected) != got)
    throw InputError(x.origin, name, fmt::format("fails its MD5 check: main.xml says {}, the data has {}", expected, got));
}

void read_data_link(const Xml& x, zip_t* za, const pugi::xml_node& link, X3PFile& f) {
  const auto axes = stored_axes(f);
  const std::size_t n = f.z_m.size();
  std::size_t point_size = 0;
  for (const auto* a : axes) point_size += type_size(a->data_type);
  const std::string data_name = x.need_text(link, "PointDataLink", "Record3/DataLink");
  require_inside(data_name, x.origin, "PointDataLink");
  const std::string data = *read_entry(za, data_name, x.origin, true, n * point_size, n * point_size);
  verify_md5(x, data, x.text_of(child(link, "MD5ChecksumPointData")), data_name);
  std::string valid;
  if (pugi::xml_node vl = child(link, "ValidPointsLink")) {
    const std::string valid_name = x.text_of(vl);
    require_inside(valid_name, x.origin, "ValidPointsLink");
    valid = *read_entry(za, valid_name, x.origin, true, (n + 7) / 8, (n + 7) / 8);
    verify_md5(x, valid, x.text_of(child(link, "MD5ChecksumValidPoints")), valid_name);
  }
  const auto* p = reinterpret_cast<const std::uint8_t*>(data.data());
  std::vector<double> v(axes.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < axes.size(); ++k) {
      v[k] = decode(p, axes[k]->data_type);
      p += type_size(axes[k]->data_type);
    }
    // valid.bin: bit i % 8 (LSB first) of byte i / 8; a cleared bit is a missing point.
    if (!valid.empty() && !((static_cast<unsigned char>(valid[i / 8]) >> (i % 8)) & 1u)) std::fill(v.begin(), v.end(), nan);
    store_point(f, i, v);
  }
  f.binary = true;
}

void parse_record3(const Xml& x, zip_t* za, const pugi::xml_node& root, X3PFile& f, const X3PLimits& limits) {
  const pugi::xml_node r3 = x.need(root, "Record3", "root element");
  if (pugi::xml_node md = child(r3, "MatrixDimension")) {
    f.size_x = count(x, x.need_text(md, "SizeX", "MatrixDimension"), "MatrixDimension/SizeX");
    f.size_y = count(x, x.need_text(md, "SizeY", "MatrixDimension"), "MatrixDimension/SizeY");
    const std::size_t size_z = count(x, x.need_text(md, "SizeZ", "MatrixDimension"), "MatrixDimension/SizeZ");
    if (size_z != 1)
      throw InputError(x.origin, fmt::format("SizeZ {}", size_z), "is not supported: scanbound reads one layer (SizeZ 1)");
  } else if (pugi::xml_node ld = child(r3, "ListDimension")) {
    f.size_x = count(x, x.text_of(ld), "ListDimension");
    f.size_y = 1;
  } else {
    throw InputError(x.origin, "main.xml Record3", "has neither MatrixDimension nor ListDimension");
  }
  if (f.size_x == 0 || f.size_y == 0)
    throw InputError(x.origin, fmt::format("{} x {} points", f.size_x, f.size_y), "has no points");
  if (f.size_x > limits.max_points / f.size_y)
    throw InputError(x.origin, fmt::format("{} x {} points", f.size_x, f.size_y),
                     fmt::format("is more than the limit of {} points", limits.max_points));
  if (f.feature == X3PFeature::profile && f.size_y != 1)
    throw InputError(x.origin, fmt::format("SizeY {}", f.size_y), "disagrees with FeatureType PRF: a profile has SizeY 1");
  const std::size_t n = f.size_x * f.size_y;
  f.z_m.assign(n, nan);
  if (!f.x.incremental) f.x_m.assign(n, nan);
  if (!f.y.incremental) f.y_m.assign(n, nan);
  if (pugi::xml_node link = child(r3, "DataLink")) read_data_link(x, za, link, f);
  else if (pugi::xml_node list = child(r3, "DataList")) read_data_list(x, list, f);
  else throw InputError(x.origin, "main.xml Record3", "has neither DataLink nor DataList: there are no points");
  f.missing_points = static_cast<std::size_t>(std::count_if(f.z_m.begin(), f.z_m.end(), [](double v) { return std::isnan(v); }));
}

// md5checksum.hex: "DIGEST *main.xml" (or "DIGEST  main.xml", or the digest alone), any case.
void verify_main_md5(const Xml& x, zip_t* za, const pugi::xml_node& root, const std::string& main_xml) {
  std::string name = "md5checksum.hex";
  if (pugi::xml_node r4 = child(root, "Record4"))
    if (pugi::xml_node cf = child(r4, "ChecksumFile"); cf && !x.text_of(cf).empty()) name = x.text_of(cf);
  require_inside(name, x.origin, "ChecksumFile");
  const std::string text = *read_entry(za, name, x.origin, true, 4096);
  std::string digest = trim(text);
  digest = digest.substr(0, digest.find_first_of(" \t\r\n*"));
  if (digest.size() != 32 || digest.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    throw InputError(x.origin, fmt::format("{} '{}'", name, trim(text).substr(0, 80)),
                     "does not hold an MD5 digest (32 hex digits, e.g. \"DIGEST *main.xml\")");
  verify_md5(x, main_xml, digest, "main.xml");
}

}  // namespace

X3PFile parse_x3p(std::span<const std::uint8_t> bytes, const std::string& origin, const X3PLimits& limits) {
  const Zip za = open_archive(bytes, origin);
  const std::string main_xml = *read_entry(za.get(), "main.xml", origin, true, limits.max_xml_bytes);
  const pugi::xml_document doc = parse_main_xml(main_xml, origin, limits);
  const Xml x{origin};
  const pugi::xml_node root = doc.document_element();
  if (local_name(root) != "ISO5436_2")
    throw InputError(origin, std::string(root.name()), "is not an X3P main.xml: its root element must be ISO5436_2");
  verify_main_md5(x, za.get(), root, main_xml);
  X3PFile f;
  parse_record1(x, root, f);
  parse_record2(x, root, f);
  parse_record3(x, za.get(), root, f, limits);
  return f;
}

X3PFile read_x3p(const std::string& path, const X3PLimits& limits) {
  // A regular file of a sane size (io.hpp read_text_file: /dev/zero or a pipe would read forever).
  const std::string bytes = read_text_file(path, "file");
  return parse_x3p(bytes_of(bytes), path, limits);
}

// ---- profiles ----

namespace {
// Positions along one direction: offset + i increment for an incremental axis, the stored values
// (which must increase strictly) for an absolute one.
std::vector<double> positions(const X3PAxis& axis, const std::vector<double>& absolute, std::size_t first,
                              std::size_t stride, std::size_t n, const std::string& origin, const char* name) {
  std::vector<double> p(n);
  for (std::size_t i = 0; i < n; ++i)
    p[i] = axis.incremental ? axis.offset_m + static_cast<double>(i) * axis.increment_m : absolute[first + i * stride];
  if (!axis.incremental)
    for (std::size_t i = 1; i < n; ++i)
      if (!(p[i] > p[i - 1]))
        throw InputError(origin, fmt::format("{} at index {}", name, i),
                         fmt::format("is an absolute axis whose positions along the profile do not increase strictly"));
  return p;
}
// Record1 Rotation R (r11..r33, row-major) maps a point p of the instrument's axes to R p. A profile is
// the heights z along a straight line of the x-y plane, with x the distance along it. A rotation about
// the z axis alone (r13 = r23 = r31 = r32 = 0, r33 = 1; the upper-left 2x2 block a plane rotation)
// moves that line in the plane but keeps every distance along it and every height: the profile is the
// same, so it is applied by leaving the profile as it is. Any other rotation tilts the heights
// (z' = r31 x + r32 y + r33 z): the rotated points no longer lie on the profile's uniform grid nor
// in one vertical plane, and a profile would need the surface resampled in 3-D, which scanbound does
// not do; such a file is refused with a clear message (docs/x3p.md).
void check_profile_rotation(const std::array<double, 9>& r, const std::string& origin) {
  const std::string text = fmt::format("Rotation [{}; {}; {}]", fmt::format("{:.6g} {:.6g} {:.6g}", r[0], r[1], r[2]),
                                       fmt::format("{:.6g} {:.6g} {:.6g}", r[3], r[4], r[5]),
                                       fmt::format("{:.6g} {:.6g} {:.6g}", r[6], r[7], r[8]));
  // R^T R = I (to 1e-6): a rotation, not a scaling or shear.
  constexpr double tol = 1e-6;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += r[3 * k + i] * r[3 * k + j];
      if (std::fabs(d - (i == j ? 1.0 : 0.0)) > tol)
        throw InputError(origin, text, "is not a rotation matrix (its columns must be orthonormal, R^T R = I)");
    }
  const bool about_z = std::fabs(r[2]) <= tol && std::fabs(r[5]) <= tol && std::fabs(r[6]) <= tol &&
                       std::fabs(r[7]) <= tol && std::fabs(r[8] - 1) <= tol;
  if (!about_z)
    throw InputError(origin, text,
                     "tilts the heights (it is not a rotation about the z axis alone): a profile taken from rotated "
                     "points would need the surface resampled in 3-D, which scanbound does not do; level the data "
                     "in the instrument's software and write it without Rotation (or with the identity)");
}

}  // namespace

X3PProfile x3p_profile(const X3PFile& f, const X3PProfileSelection& sel, const std::string& origin) {
  if (f.feature == X3PFeature::point_cloud)
    throw InputError(origin, "FeatureType PCL",
                     "is a point cloud (a list of points with absolute x, y, z), not a profile: scanbound reads "
                     "profiles (PRF) and surfaces (SUR)");
  if (f.rotation) check_profile_rotation(*f.rotation, origin);
  if (sel.row && sel.column)
    throw InputError("X3PProfileSelection.row", std::to_string(*sel.row),
                     "and X3PProfileSelection.column are both given: choose one profile");
  X3PProfile p;
  if (f.feature == X3PFeature::profile) {
    if (sel.column)
      throw InputError("X3PProfileSelection.column", std::to_string(*sel.column),
                       fmt::format("does not apply: {} is a profile (PRF), not a surface", origin));
    if (sel.row && *sel.row != 0)
      throw InputError("X3PProfileSelection.row", std::to_string(*sel.row),
                       fmt::format("is outside the profile {}: a profile (PRF) has only row 0", origin));
  } else if (!sel.row && !sel.column) {
    throw InputError("X3PProfileSelection.row", missing_value,
                     fmt::format("or X3PProfileSelection.column is required: {} is a surface of {} x {} points; "
                                 "choose row 0..{} (along x) or column 0..{} (along y), 0-based",
                                 origin, f.size_x, f.size_y, f.size_y - 1, f.size_x - 1));
  }
  if (sel.column) {
    if (*sel.column >= f.size_x)
      throw InputError("X3PProfileSelection.column", std::to_string(*sel.column),
                       fmt::format("is outside the surface: {} has columns 0..{} (0-based)", origin, f.size_x - 1));
    const std::size_t c = *sel.column;
    p.x = positions(f.y, f.y_m, c, f.size_x, f.size_y, origin, "CY");
    p.z.resize(f.size_y);
    for (std::size_t j = 0; j < f.size_y; ++j) p.z[j] = f.z_m[j * f.size_x + c];
    p.description = fmt::format("X3P surface {}, column {} of {} (along y)", origin, c, f.size_x);
    return p;
  }
  const std::size_t r = sel.row.value_or(0);
  if (r >= f.size_y)
    throw InputError("X3PProfileSelection.row", std::to_string(r),
                     fmt::format("is outside the surface: {} has rows 0..{} (0-based)", origin, f.size_y - 1));
  p.x = positions(f.x, f.x_m, r * f.size_x, 1, f.size_x, origin, "CX");
  p.z.assign(f.z_m.begin() + static_cast<std::ptrdiff_t>(r * f.size_x),
             f.z_m.begin() + static_cast<std::ptrdiff_t>((r + 1) * f.size_x));
  p.description = f.feature == X3PFeature::profile ? fmt::format("X3P profile {}", origin)
                                                   : fmt::format("X3P surface {}, row {} of {} (along x)", origin, r, f.size_y);
  return p;
}

X3PLoadedProfile load_x3p_profile(const std::string& path, const X3PReadOptions& opt) {
  const X3PFile f = read_x3p(path);
  X3PProfile p = x3p_profile(f, opt.selection, path);
  GapResult g = close_gaps(p.x, p.z, opt.gaps, p.description);
  X3PLoadedProfile r{std::move(g.x), std::move(g.z), g.report, std::move(p.description)};
  if (const std::string s = r.gaps.summary(); !s.empty()) r.description += " (" + s + ")";
  return r;
}

// ---- writing ----

namespace {
std::string now_iso8601() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void add_text(pugi::xml_node parent, const char* name, const std::string& text) {
  parent.append_child(name).text().set(text.c_str());
}

void add_axis(pugi::xml_node axes, const char* name, const char* type, const std::string& increment,
              const std::string& offset) {
  pugi::xml_node a = axes.append_child(name);
  add_text(a, "AxisType", type);
  add_text(a, "DataType", "D");
  add_text(a, "Increment", increment);
  add_text(a, "Offset", offset);
}

struct ZipSourceCloser {
  void operator()(zip_source_t* s) const { zip_source_free(s); }
};

// The zip archive of the named entries, in memory.
std::string zip_bytes(const std::vector<std::pair<std::string, const std::string*>>& entries) {
  zip_error_t err;
  zip_error_init(&err);
  std::unique_ptr<zip_source_t, ZipSourceCloser> src(zip_source_buffer_create(nullptr, 0, 0, &err));
  if (!src) throw std::runtime_error("libzip: cannot create a buffer");
  zip_t* za = zip_open_from_source(src.get(), ZIP_TRUNCATE, &err);
  if (!za) throw std::runtime_error(std::string("libzip: ") + zip_error_strerror(&err));
  zip_source_keep(src.get());
  for (const auto& [name, data] : entries) {
    zip_source_t* s = zip_source_buffer(za, data->data(), data->size(), 0);
    if (!s || zip_file_add(za, name.c_str(), s, ZIP_FL_ENC_UTF_8) < 0) {
      if (s) zip_source_free(s);
      zip_discard(za);
      throw std::runtime_error(std::string("libzip: cannot add ") + name);
    }
  }
  if (zip_close(za) != 0) {
    const std::string msg = zip_strerror(za);
    zip_discard(za);
    throw std::runtime_error("libzip: " + msg);
  }
  zip_error_fini(&err);
  zip_stat_t st;
  if (zip_source_stat(src.get(), &st) != 0 || zip_source_open(src.get()) != 0)
    throw std::runtime_error("libzip: cannot read the archive back");
  std::string out(static_cast<std::size_t>(st.size), '\0');
  const zip_int64_t got = zip_source_read(src.get(), out.data(), out.size());
  zip_source_close(src.get());
  if (got != static_cast<zip_int64_t>(out.size())) throw std::runtime_error("libzip: short read of the archive");
  return out;
}
}  // namespace

std::string format_x3p_profile(const std::vector<double>& x, const std::vector<double>& z, const X3PWriteOptions& opt) {
  if (x.size() != z.size())
    throw InputError("profile", fmt::format("{} x and {} z values", x.size(), z.size()),
                     "must have as many heights as positions");
  if (x.size() < 2) throw InputError("profile", fmt::format("{} points", x.size()), "must have at least 2 points");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i])) throw InputError("profile x", fmt::format("row {}", i + 1), "is not finite");
  const std::size_t n = x.size();
  double inc = (x.back() - x.front()) / static_cast<double>(n - 1);
  if (!(inc > 0)) throw InputError("profile x", format_value(inc), "must increase: the spacing must be > 0");
  // x on the grid x_0 + i inc exactly when one of the increments a few ulp around the estimate gives
  // it (a profile read from an X3P file): then the positions read back bit for bit.
  auto on_grid = [&](double d) {
    for (std::size_t i = 0; i < n; ++i)
      if (x[i] != x.front() + static_cast<double>(i) * d) return false;
    return true;
  };
  double inc_lo = inc, inc_hi = inc;
  for (int k = 0; k < 4 && !on_grid(inc); ++k) {
    inc_lo = std::nextafter(inc_lo, 0.0);
    inc_hi = std::nextafter(inc_hi, 1.0);
    if (on_grid(inc_lo)) inc = inc_lo;
    else if (on_grid(inc_hi)) inc = inc_hi;
  }
  // X3P profiles are uniformly spaced (an incremental CX axis): x_i = x_0 + i increment.
  for (std::size_t i = 0; i < n; ++i)
    if (std::fabs(x[i] - (x.front() + static_cast<double>(i) * inc)) > 1e-6 * inc)
      throw InputError("profile x", fmt::format("row {} (x = {:.9g} mm)", i + 1, x[i] * 1e3),
                       fmt::format("is off the uniform grid of spacing {:.9g} mm: X3P profiles need uniformly spaced x",
                                   inc * 1e3));
  if (opt.probing_system != "Software" && opt.probing_system != "Contacting" && opt.probing_system != "NonContacting")
    throw InputError("X3PWriteOptions.probing_system", opt.probing_system, "must be Software, Contacting or NonContacting");
  // bindata/data.bin: z as little-endian float64; valid.bin: bit i set when point i is valid.
  std::string data(n * 8, '\0'), valid((n + 7) / 8, '\0');
  bool any_missing = false;
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = std::isfinite(z[i]);
    const std::uint64_t u = std::bit_cast<std::uint64_t>(ok ? z[i] : nan);
    for (int b = 0; b < 8; ++b) data[i * 8 + b] = static_cast<char>((u >> (8 * b)) & 0xffu);
    if (ok) valid[i / 8] = static_cast<char>(static_cast<unsigned char>(valid[i / 8]) | (1u << (i % 8)));
    any_missing = any_missing || !ok;
  }
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("p:ISO5436_2");
  root.append_attribute("xmlns:p") = x3p_namespace;
  root.append_attribute("xmlns:xsi") = "http://www.w3.org/2001/XMLSchema-instance";
  root.append_attribute("xsi:schemaLocation") =
      "http://www.opengps.eu/2008/ISO5436_2 http://www.opengps.eu/2008/ISO5436_2/ISO5436_2.xsd";
  pugi::xml_node r1 = root.append_child("Record1");
  add_text(r1, "Revision", "ISO5436 - 2000");
  add_text(r1, "FeatureType", "PRF");
  pugi::xml_node axes = r1.append_child("Axes");
  const std::string inc_text = fmt::format("{:.17g}", inc);
  add_axis(axes, "CX", "I", inc_text, fmt::format("{:.17g}", x.front()));
  add_axis(axes, "CY", "I", inc_text, "0");
  pugi::xml_node cz = axes.append_child("CZ");
  add_text(cz, "AxisType", "A");
  add_text(cz, "DataType", "D");
  // The 2020 schema requires DataType and Increment on every axis (the 2007 one leaves both optional):
  // Increment 1 keeps the stored float64 heights as they are (z = Offset + Increment s, Offset 0).
  add_text(cz, "Increment", "1");
  pugi::xml_node r2 = root.append_child("Record2");
  const std::string date = opt.date.empty() ? now_iso8601() : opt.date;
  add_text(r2, "Date", date);
  add_text(r2, "Creator", "scanbound");
  pugi::xml_node ins = r2.append_child("Instrument");
  add_text(ins, "Manufacturer", "scanbound");
  add_text(ins, "Model", "scanbound");
  add_text(ins, "Serial", "not applicable");
  add_text(ins, "Version", std::string("scanbound ") + version_string);
  add_text(r2, "CalibrationDate", date);
  pugi::xml_node ps = r2.append_child("ProbingSystem");
  add_text(ps, "Type", opt.probing_system);
  add_text(ps, "Identification", std::string("scanbound ") + version_string);
  if (!opt.comment.empty()) add_text(r2, "Comment", opt.comment);
  pugi::xml_node r3 = root.append_child("Record3");
  pugi::xml_node md = r3.append_child("MatrixDimension");
  add_text(md, "SizeX", std::to_string(n));
  add_text(md, "SizeY", "1");
  add_text(md, "SizeZ", "1");
  pugi::xml_node link = r3.append_child("DataLink");
  add_text(link, "PointDataLink", "bindata/data.bin");
  add_text(link, "MD5ChecksumPointData", md5_hex(bytes_of(data)));
  if (any_missing) {
    add_text(link, "ValidPointsLink", "bindata/valid.bin");
    add_text(link, "MD5ChecksumValidPoints", md5_hex(bytes_of(valid)));
  }
  pugi::xml_node r4 = root.append_child("Record4");
  add_text(r4, "ChecksumFile", "md5checksum.hex");
  std::ostringstream xml;
  doc.save(xml, "  ", pugi::format_default, pugi::encoding_utf8);
  const std::string main_xml = xml.str();
  const std::string checksum = md5_hex(bytes_of(main_xml)) + " *main.xml\n";
  std::vector<std::pair<std::string, const std::string*>> entries = {
      {"main.xml", &main_xml}, {"md5checksum.hex", &checksum}, {"bindata/data.bin", &data}};
  if (any_missing) entries.emplace_back("bindata/valid.bin", &valid);
  return zip_bytes(entries);
}

void write_x3p_profile(const std::string& path, const std::vector<double>& x, const std::vector<double>& z,
                       const X3PWriteOptions& opt) {
  write_file_atomic(path, format_x3p_profile(x, z, opt));
}

}  // namespace scanbound

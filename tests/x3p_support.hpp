#pragma once
// Test helpers for X3P: zip archives built with libzip (zip_support.hpp) (to make well- and ill-formed files),
// entries read back with libzip, and MD5 from nettle (independent of the library's libmd).
#include <nettle/md5.h>
#include <zip.h>

#include "zip_support.hpp"  // make_zip, ZipEntries

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace scanbound::test {

// The entry `name` of the archive at `path` (nullopt when it is absent).
inline std::optional<std::string> zip_entry(const std::filesystem::path& path, const std::string& name) {
  int e = 0;
  zip_t* za = zip_open(path.c_str(), ZIP_RDONLY, &e);
  if (!za) throw std::runtime_error("zip_open " + path.string());
  zip_stat_t st;
  std::optional<std::string> out;
  if (zip_stat(za, name.c_str(), 0, &st) == 0) {
    zip_file_t* f = zip_fopen(za, name.c_str(), 0);
    std::string data(st.size, '\0');
    zip_fread(f, data.data(), data.size());
    zip_fclose(f);
    out = data;
  }
  zip_discard(za);
  return out;
}

inline std::string nettle_md5(const std::string& data) {
  md5_ctx ctx;
  md5_init(&ctx);
  md5_update(&ctx, data.size(), reinterpret_cast<const std::uint8_t*>(data.data()));
  std::uint8_t d[MD5_DIGEST_SIZE];
  md5_digest(&ctx, MD5_DIGEST_SIZE, d);
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : d) {
    s += hex[b >> 4];
    s += hex[b & 15];
  }
  return s;
}

inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

// Little-endian bytes of doubles / floats / int16.
template <class T>
std::string le_bytes(const std::vector<T>& v) {
  std::string s;
  for (T x : v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &x, sizeof(T));  // the test machines are little-endian (x86-64)
    s.append(reinterpret_cast<const char*>(b), sizeof(T));
  }
  return s;
}

// main.xml of a matrix with incremental x and y and the given Record3 body; `prefix` the namespace
// prefix ("p:"; "" for a default namespace).
inline std::string x3p_main_xml(const std::string& feature, std::size_t nx, std::size_t ny, const std::string& z_type,
                                const std::string& record3_data, const std::string& prefix = "p:",
                                const std::string& z_scale = "") {
  const std::string ns = prefix.empty() ? "xmlns" : "xmlns:" + prefix.substr(0, prefix.size() - 1);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<" + prefix + "ISO5436_2 " + ns +
         "=\"http://www.opengps.eu/2008/ISO5436_2\">\n"
         "<Record1><Revision>ISO5436 - 2000</Revision><FeatureType>" + feature + "</FeatureType><Axes>"
         "<CX><AxisType>I</AxisType><DataType>D</DataType><Increment>1e-6</Increment><Offset>0</Offset></CX>"
         "<CY><AxisType>I</AxisType><DataType>D</DataType><Increment>2e-6</Increment><Offset>0</Offset></CY>"
         "<CZ><AxisType>A</AxisType><DataType>" + z_type + "</DataType>" + z_scale + "</CZ></Axes></Record1>\n"
         "<Record2><ProbingSystem><Type>Contacting</Type></ProbingSystem></Record2>\n"
         "<Record3><MatrixDimension><SizeX>" + std::to_string(nx) + "</SizeX><SizeY>" + std::to_string(ny) +
         "</SizeY><SizeZ>1</SizeZ></MatrixDimension>" + record3_data + "</Record3>\n"
         "<Record4><ChecksumFile>md5checksum.hex</ChecksumFile></Record4>\n</" + prefix + "ISO5436_2>\n";
}

// An archive of main.xml, its checksum file and the other entries.
inline std::string x3p_archive(const std::string& main_xml, ZipEntries more = {}) {
  ZipEntries e = {{"main.xml", main_xml}, {"md5checksum.hex", nettle_md5(main_xml) + " *main.xml\n"}};
  for (auto& m : more) e.push_back(std::move(m));
  return make_zip(e);
}

}  // namespace scanbound::test

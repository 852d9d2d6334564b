#pragma once
// A zip archive built in memory with libzip: the one helper the X3P tests (tests/x3p_support.hpp) and
// the X3P fuzz target (fuzz/fuzz_x3p.cpp) use to pack entries (independent of the library's writer).
#include <zip.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace scanbound::test {

using ZipEntries = std::vector<std::pair<std::string, std::string>>;

// The archive of the entries, as bytes. store = true: no compression (the fuzz target's speed).
inline std::string make_zip(const ZipEntries& entries, bool store = false) {
  zip_error_t err;
  zip_error_init(&err);
  zip_source_t* src = zip_source_buffer_create(nullptr, 0, 0, &err);
  zip_t* za = zip_open_from_source(src, ZIP_TRUNCATE, &err);
  zip_source_keep(src);
  for (const auto& [name, data] : entries) {
    zip_source_t* s = zip_source_buffer(za, data.data(), data.size(), 0);
    const zip_int64_t i = zip_file_add(za, name.c_str(), s, ZIP_FL_ENC_UTF_8);
    if (i < 0) throw std::runtime_error("zip_file_add " + name);
    if (store) zip_set_file_compression(za, static_cast<zip_uint64_t>(i), ZIP_CM_STORE, 0);
  }
  if (zip_close(za) != 0) throw std::runtime_error("zip_close");
  zip_stat_t st;
  zip_source_stat(src, &st);
  zip_source_open(src);
  std::string out(st.size, '\0');
  zip_source_read(src, out.data(), out.size());
  zip_source_close(src);
  zip_source_free(src);
  return out;
}

}  // namespace scanbound::test

#pragma once
// Test helpers for figures and pages: open a page in headless Chromium, take a screenshot, decode it
// with libpng and count what is on it; check that an HTML page references no external resource.
#include <png.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support.hpp"

namespace scanbound::test {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Screenshot {
  bool ok = false;             // chromium ran and wrote a decodable PNG
  int width = 0, height = 0;
  std::size_t distinct_colours = 0;
  double non_white_fraction = 0;  // pixels that are not (near) white
  std::string log;             // chromium's stderr (--enable-logging=stderr --v=0)
  int exit_code = -1;
};

// Decodes an RGB(A) PNG with libpng; counts distinct colours and non-white pixels.
inline bool decode_png(const std::string& path, Screenshot& s) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return false;
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> buf(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, buf.data(), 0, nullptr)) return false;
  s.width = static_cast<int>(img.width);
  s.height = static_cast<int>(img.height);
  std::set<unsigned> colours;
  std::size_t non_white = 0, n = static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned r = buf[3 * i], g = buf[3 * i + 1], b = buf[3 * i + 2];
    colours.insert((r << 16) | (g << 8) | b);
    if (r < 240 || g < 240 || b < 240) ++non_white;
  }
  s.distinct_colours = colours.size();
  s.non_white_fraction = n ? static_cast<double>(non_white) / static_cast<double>(n) : 0;
  return true;
}

// Opens file://`page` in headless Chromium with a fresh profile and screenshots it.
inline Screenshot screenshot(const std::filesystem::path& page, const std::filesystem::path& work) {
  Screenshot s;
  std::filesystem::create_directories(work);
  const auto png = work / "screenshot.png";
  const auto log = work / "chromium.log";
  const auto profile = work / "profile";
  std::filesystem::remove_all(profile);
  std::filesystem::remove(png);
  const std::string cmd =
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update --disable-sync --no-first-run --disable-quic --enable-logging=stderr --v=0 "
      "--user-data-dir='" + profile.string() + "' --screenshot='" + png.string() +
      "' --window-size=1200,900 'file://" + std::filesystem::absolute(page).string() + "' >'" + log.string() +
      "' 2>&1";
  const int rc = std::system(cmd.c_str());
  s.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  s.log = slurp(log);
  s.ok = s.exit_code == 0 && std::filesystem::exists(png) && decode_png(png.string(), s);
  return s;
}

// Lines of chromium's log that tell of a resource that failed to load.
inline std::vector<std::string> failed_loads(const std::string& log) {
  std::vector<std::string> out;
  std::istringstream in(log);
  std::string line;
  // "404" only as an HTTP status word: chromium's log lines start with a time stamp such as
  // 1214/082404.642521, which holds the digits 404 (a CI run failed on exactly that).
  static const std::regex bad(
      R"(net::ERR_|Failed to load|ERR_FILE_NOT_FOUND|Not allowed to load local resource|(^|[^0-9.])404([^0-9.]|$))");
  while (std::getline(in, line))
    if (std::regex_search(line, bad)) out.push_back(line);
  return out;
}

// References in an HTML page that would load something: src=/href=/url( values that are neither
// in-page anchors (#...) nor data: URIs, plus <link>, <script src>, <iframe>, @import.
inline std::vector<std::string> external_references(const std::string& html) {
  std::vector<std::string> out;
  static const std::regex attr(R"re((?:src|href|xlink:href)\s*=\s*["']([^"']*)["'])re", std::regex::icase);
  for (auto it = std::sregex_iterator(html.begin(), html.end(), attr); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[1];
    if (v.rfind("#", 0) == 0 || v.rfind("data:", 0) == 0) continue;
    out.push_back(v);
  }
  static const std::regex url(R"re(url\(\s*["']?([^)"']*))re", std::regex::icase);
  for (auto it = std::sregex_iterator(html.begin(), html.end(), url); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[1];
    if (v.rfind("#", 0) == 0 || v.rfind("data:", 0) == 0) continue;
    out.push_back("url(" + v + ")");
  }
  static const std::regex tags(R"re(<(link|iframe|object|embed)\b|@import)re", std::regex::icase);
  for (auto it = std::sregex_iterator(html.begin(), html.end(), tags); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[0]);
  return out;
}

}  // namespace scanbound::test

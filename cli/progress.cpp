// The progress line of long runs (cli/progress.hpp).
#include "progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace scanbound::cli {

std::string progress_time_left(double s) {
  if (!std::isfinite(s) || s < 0) return "";
  if (s < 1) return "less than 1 s left";
  if (s < 90) return fmt::format("about {:.0f} s left", std::ceil(s));
  if (s < 90 * 60) return fmt::format("about {:.0f} min left", std::ceil(s / 60));
  return fmt::format("about {:.1f} h left", s / 3600);
}

ProgressLine::ProgressLine(std::string label) : label_(std::move(label)) {
  active_ = isatty(STDERR_FILENO) == 1;
  if (const char* env = std::getenv("SCANBOUND_PROGRESS_AFTER_S")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && v >= 0 && std::isfinite(v)) {
      after_s_ = v;
      estimate_rule_ = false;
    }
  }
  start_ = last_ = clock::now();
}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::finish() {
  std::lock_guard lock(mutex_);
  if (shown_) {
    std::fprintf(stderr, "\r%s\r", std::string(width_, ' ').c_str());
    std::fflush(stderr);
  }
  shown_ = false;
  active_ = false;
}

ProgressCallback ProgressLine::callback() { return callback(0, 1); }

ProgressCallback ProgressLine::callback(double from, double to) {
  if (!active_) return {};
  return [this, from, to](double f) { update(from + (to - from) * std::clamp(f, 0.0, 1.0)); };
}

void ProgressLine::update(double fraction) {
  const auto now = clock::now();
  std::lock_guard lock(mutex_);
  if (!active_) return;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (elapsed < after_s_ || !(fraction > 0)) return;
  if (shown_ && std::chrono::duration<double>(now - last_).count() < 0.2) return;  // ~5 Hz
  const double total = elapsed / std::min(fraction, 1.0);
  if (!shown_ && estimate_rule_ && total < 2) return;
  std::string text = fmt::format("{}: {:.0f} %", label_, 100 * std::min(fraction, 1.0));
  const std::string left = fraction < 1 ? progress_time_left(total - elapsed) : std::string();
  if (!left.empty()) text += " (" + left + ")";
  const std::size_t w = text.size();
  if (w < width_) text += std::string(width_ - w, ' ');  // cover the longer line before
  std::fprintf(stderr, "\r%s", text.c_str());
  std::fflush(stderr);
  width_ = std::max(width_, w);
  shown_ = true;
  last_ = now;
}

}  // namespace scanbound::cli

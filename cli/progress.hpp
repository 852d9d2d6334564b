#pragma once
// Progress of a long run on the terminal (issue 11, target 6): "spectrum: 42 % (about 3 s left)" on
// stderr, rewritten in place with \r at most 5 times a second and erased when the run ends. Shown
// only when stderr is a terminal (nothing in a pipe or a file, so logs and scripts see no change) and
// only for runs expected to take more than about 2 s: it appears once 0.5 s have passed and the
// estimate elapsed / fraction exceeds 2 s. stdout (the --json document, tables) is never touched.
//
// The library reports fractions through the ProgressCallback of its input structs (budget.hpp); the
// printer turns them into the line. SCANBOUND_PROGRESS_AFTER_S (seconds, default 0.5) moves the time
// before the first line and drops the 2 s estimate rule when set (for the tests, which must be fast).
#include <chrono>
#include <mutex>
#include <string>

#include "scanbound/budget.hpp"

namespace scanbound::cli {

class ProgressLine {
 public:
  // label: the command's name ("spectrum"). Active when stderr is a terminal.
  explicit ProgressLine(std::string label);
  ~ProgressLine();  // finish()
  void finish();    // erases the line if one was shown; no more lines after it (call before printing results)
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // The callback for the library's input structs; empty when inactive (the library then skips its
  // reports). Valid while this object lives.
  [[nodiscard]] ProgressCallback callback();
  // The same, for a part [from, to] of the run (a command running several analyses in turn).
  [[nodiscard]] ProgressCallback callback(double from, double to);
  // Reports a fraction directly (thread-safe).
  void update(double fraction);
  [[nodiscard]] bool active() const { return active_; }

 private:
  using clock = std::chrono::steady_clock;
  std::string label_;
  bool active_ = false;
  bool shown_ = false;
  double after_s_ = 0.5;       // the least elapsed time before the first line [s]
  bool estimate_rule_ = true;  // show only when the expected total exceeds 2 s
  std::size_t width_ = 0;      // characters of the last line (to erase it)
  clock::time_point start_, last_;
  std::mutex mutex_;
};

// "about 3 s left", "about 2 min left" (the text after the percentage).
std::string progress_time_left(double seconds);

}  // namespace scanbound::cli

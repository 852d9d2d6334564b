#pragma once
// Temporary files of the atomic writes (write_file_atomic, the figures), removed when the program is
// interrupted (SIGINT, SIGTERM, SIGHUP) while one exists: an interrupted write leaves neither a
// partial output nor a hidden temporary next to it.
//
// The handler is async-signal-safe: it walks a fixed table of paths held in static storage, calls
// unlink(2) on the files and rmdir(2) on the folders, restores the default action and re-raises the
// signal (the exit status still says which signal ended the program).
#include <filesystem>
#include <string>

namespace scanbound::detail {

// The file that writing `path` replaces: a symbolic link is followed to its final target (the link
// stays a link; a dangling link's target is created); a folder, a device, a FIFO or a socket is
// refused with an InputError naming `parameter`.
std::filesystem::path output_target(const std::string& path, const std::string& parameter);

// Registers `path` for removal on interruption while the guard lives (a folder: its registered
// files first, then the folder itself). Paths longer than the table's slot (4095 bytes) or beyond its
// 16 slots are not guarded (the write still works).
class TempGuard {
 public:
  explicit TempGuard(const std::filesystem::path& path, bool is_directory = false);
  ~TempGuard();
  TempGuard(const TempGuard&) = delete;
  TempGuard& operator=(const TempGuard&) = delete;

 private:
  int slot_ = -1;
};

}  // namespace scanbound::detail

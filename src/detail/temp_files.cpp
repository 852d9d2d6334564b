// The interruption handler of the atomic writes (temp_files.hpp).
#include "detail/temp_files.hpp"

#include <atomic>
#include <csignal>
#include <cstring>
#include <mutex>
#include <unistd.h>

#include "scanbound/error.hpp"

namespace scanbound::detail {

namespace {

constexpr int slots = 16;
constexpr std::size_t slot_size = 4096;

// state: 0 free, 1 being written, 2 a file to remove, 3 a folder to remove.
std::atomic<int> state[slots];
char paths[slots][slot_size];
std::once_flag installed;

extern "C" void remove_temporaries(int sig) {
  for (int pass = 0; pass < 2; ++pass)  // files first, then the folders that held them
    for (int i = 0; i < slots; ++i) {
      const int s = state[i].load();
      if (pass == 0 && s == 2) ::unlink(paths[i]);
      if (pass == 1 && s == 3) ::rmdir(paths[i]);
    }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_handler() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    ::sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // e.g. SIGHUP under nohup: keep it ignored
    struct sigaction sa {};
    sa.sa_handler = remove_temporaries;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace

std::filesystem::path output_target(const std::string& path, const std::string& parameter) {
  namespace fs = std::filesystem;
  fs::path p(path);
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops == 40) throw InputError(parameter, path, "is a chain of more than 40 symbolic links: give a file");
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) throw InputError(parameter, path, "is a symbolic link that cannot be read: " + ec.message());
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  const auto st = fs::status(p, ec);
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw InputError(parameter, path,
                     fs::is_directory(st) ? "is a folder: give a file name"
                                          : "is not a regular file (a device, a FIFO or a socket): give the path of a file");
  return p;
}

TempGuard::TempGuard(const std::filesystem::path& path, bool is_directory) {
  const std::string p = path.string();
  if (p.size() >= slot_size) return;
  std::call_once(installed, install_handler);
  for (int i = 0; i < slots; ++i) {
    int expected = 0;
    if (state[i].compare_exchange_strong(expected, 1)) {
      std::memcpy(paths[i], p.c_str(), p.size() + 1);
      state[i].store(is_directory ? 3 : 2);
      slot_ = i;
      return;
    }
  }
}

TempGuard::~TempGuard() {
  if (slot_ >= 0) state[slot_].store(0);
}

}  // namespace scanbound::detail

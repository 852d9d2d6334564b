// scanbound: command-line entry point. Subcommands register themselves (cli/command.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <thread>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <new>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>
#endif

#include "command.hpp"
#include "common.hpp"
#include "scanbound/error.hpp"
#include "scanbound/finite.hpp"
#include "scanbound/version.hpp"

namespace scanbound::cli {
namespace {
std::vector<std::pair<int, CommandSetup>>& registry() {
  static std::vector<std::pair<int, CommandSetup>> r;
  return r;
}
}  // namespace

// An error message as the terminal gets it: control characters from the data (an escape sequence in a
// file's cell, a line break in a name) are shown as \xNN, never sent raw, and a message longer than
// 2000 characters (a 10 MB cell quoted whole) keeps its start and end with the count left out.
std::string terminal_safe(const std::string& message) {
  std::string out;
  for (unsigned char c : message) {
    if ((c < 0x20 && c != '\t') || c == 0x7f) out += fmt::format("\\x{:02x}", c);
    else out += static_cast<char>(c);
  }
  constexpr std::size_t keep_head = 1500, keep_tail = 400;
  if (out.size() > keep_head + keep_tail + 100) {
    // Cut at UTF-8 character boundaries (not inside a multi-byte sequence).
    std::size_t head = keep_head, tail = out.size() - keep_tail;
    while (head > 0 && (static_cast<unsigned char>(out[head]) & 0xC0) == 0x80) --head;
    while (tail < out.size() && (static_cast<unsigned char>(out[tail]) & 0xC0) == 0x80) ++tail;
    out = out.substr(0, head) + fmt::format(" [... {} characters left out ...] ", tail - head) + out.substr(tail);
  }
  return out;
}

CommandRegistration::CommandRegistration(int order, CommandSetup setup) {
  registry().emplace_back(order, std::move(setup));
}

namespace {
// True when every number in j is finite: the walk without the key paths, which are built (a string
// per value) only when a value fails. (spectrum --sweep's 2000 points: the paths were most of the
// JSON's ~40 ms on the main thread, and finish_command checks the document before print_json does.)
bool json_all_finite(const nlohmann::json& j) {
  if (j.is_number_float()) return std::isfinite(j.get_ref<const double&>());
  if (j.is_object() || j.is_array())
    for (const auto& value : j)
      if (!json_all_finite(value)) return false;
  return true;
}

void report_non_finite_json(const nlohmann::json& j, const std::string& path);

// The JSON's numbers, checked before anything is printed (scanbound/finite.hpp): a value that may be
// absent is written as null by json_number, so a NaN or an infinity still in the document is a result
// that overflowed. Its key path names it ("points[3].form_deviation_m").
void require_finite_json(const nlohmann::json& j, const std::string& path) {
  if (!json_all_finite(j)) [[unlikely]]
    report_non_finite_json(j, path);
}

// The first non-finite number in key order, named by its path.
void report_non_finite_json(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float()) {
    require_finite_result(j.get<double>(), path.empty() ? "result" : path, [] { return std::string("these inputs"); });
  } else if (j.is_object()) {
    for (const auto& [key, value] : j.items()) report_non_finite_json(value, path.empty() ? key : path + "." + key);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) report_non_finite_json(j[i], path + "[" + std::to_string(i) + "]");
  }
}
}  // namespace

void check_json_finite(const nlohmann::json& j) { require_finite_json(j, ""); }

void print_json(const nlohmann::json& j) {
  check_json_finite(j);
  std::cout << j.dump(2) << '\n';
}

// print_json(j) with j[key] the array [element(0), ..., element(count - 1)], to the byte, the
// elements converted, checked and dumped on `threads` threads: for `accel` (200 000 peaks, 35 MB of
// JSON) building and dumping the document on one thread was half the command's time.
//   The text is nlohmann's pretty printer's: in a top-level object an array value is
// "[\n" + (4 spaces + element dumped at indent 4) joined by ",\n" + "\n  ]" ("[]" if empty), and an
// element dumped at indent 4 is its own dump(2) with 4 spaces before every line (the printer only
// ever adds indentation after a line break, and strings carry their line breaks escaped). The array
// goes in the place of a null at key, found as the line "\n  \"key\": null" (the one line of
// the top level with that key: deeper keys have deeper indentation).
//   Errors are print_json's: the finiteness check runs in the document's key order (the keys before
// key, then the elements' lowest failing index, then the keys after), all before any output.
void print_json_with_array(nlohmann::json j, const std::string& key, std::size_t count,
                           const std::function<nlohmann::json(std::size_t)>& element, unsigned threads) {
  j[key] = nullptr;
  std::vector<std::string> text(count);
  std::vector<std::exception_ptr> failed(count);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < count;) {
      try {
        const nlohmann::json e = element(i);
        require_finite_json(e, key + "[" + std::to_string(i) + "]");
        const std::string d = e.dump(2);
        std::string& t = text[i];
        t.reserve(d.size() + 4 * (static_cast<std::size_t>(std::count(d.begin(), d.end(), '\n')) + 1));
        t += "    ";
        std::size_t from = 0;  // a line at a time (memchr), not a character at a time
        for (std::size_t at; (at = d.find('\n', from)) != std::string::npos; from = at + 1) {
          t.append(d, from, at + 1 - from);
          t += "    ";
        }
        t.append(d, from);
      } catch (...) {
        failed[i] = std::current_exception();
      }
    }
  };
  {
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const auto t = static_cast<std::size_t>(std::min<std::size_t>(threads == 0 ? hw : threads, std::max<std::size_t>(count, 1)));
    std::vector<std::jthread> pool;
    try {
      for (std::size_t k = 1; k < t; ++k) pool.emplace_back(work);
    } catch (const std::system_error&) {  // no more threads: the ones started and this one share the work
    }
    work();
  }
  for (const auto& [k, value] : j.items()) {  // key order, as check_json_finite walks it
    if (k != key) {
      require_finite_json(value, k);
      continue;
    }
    for (const auto& f : failed)
      if (f) std::rethrow_exception(f);
  }
  const std::string doc = j.dump(2), marker = "\n  \"" + key + "\": null";
  const std::size_t at = doc.find(marker);
  if (at == std::string::npos) throw std::logic_error("print_json_with_array: no top-level key " + key);
  const std::size_t value_at = at + marker.size() - 4;  // where "null" starts
  std::cout.write(doc.data(), static_cast<std::streamsize>(value_at));
  if (count == 0) std::cout << "[]";
  else std::cout << "[\n";
  for (std::size_t i = 0; i < count; ++i) {  // each element's text written where it is, not copied again
    std::cout.write(text[i].data(), static_cast<std::streamsize>(text[i].size()));
    std::cout << (i + 1 < count ? ",\n" : "\n  ]");
  }
  std::cout << std::string_view(doc).substr(value_at + 4) << '\n';
}

}  // namespace scanbound::cli

// glibc's malloc, by default, gives freed memory at the top of the heap back to the kernel (trim) and
// maps blocks over a moving threshold afresh: a sweep that simulates one scan after another (spectrum
// --sweep, curve --transient, accel, the plan's verifications) then faults every page of every scan's
// series in again, on every thread. Measured on `spectrum --sweep --points 2000`: 131 000 page faults
// and a third of the time in the kernel and memset; with the settings below 2 700, and 1.7x faster.
// A process-wide setting, so the program makes it, not the library: blocks up to 32 MiB come from the
// heap (larger ones, a long series, are still mapped and unmapped), and the heap is trimmed only above
// 1 GiB free.
// The heap is also backed by transparent huge pages (session 11). On this kind of virtual machine the
// first touch of a 4 KiB page costs a fault of several microseconds, and the 1e6-sample plan's set-up
// and first verification touch ~90 MB of fresh heap: 23 000 faults, half its CPU time before the
// rounds (docs/fixed-costs.md). So the heap is grown by 256 MiB once, at the start (M_TOP_PAD for one
// block, then back to glibc's default 128 KiB: address space only, a page is resident once touched;
// the trim threshold keeps it), and that range is advised MADV_HUGEPAGE (THP mode "madvise", Debian's
// default: a fault then maps 2 MiB). The other threads keep arenas of their own, mapped by glibc
// without the advice (their first touches fault 4 KiB pages: the 2-thread 1e6 plan ~9 000 faults
// against ~1 300, for the same time). One arena for every thread (M_ARENA_MAX 1, tried in session
// 11) made the threads of accel and spectrum --sweep wait on its lock: accel on two threads 1.2-1.4 s
// and 1.9-2.2 s CPU against 0.6-0.7 s and 1.1-1.3 s. Not under a limit of the address space or the data
// segment (ulimit -v, -d): the reservation would take a share of it. Addresses only: no value
// computed changes. Where the system refuses (no THP, no room), the heap is as before.
namespace {
#if defined(__GLIBC__)
bool address_space_unlimited() {
  for (const int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    rlimit r{};
    if (getrlimit(resource, &r) != 0 || r.rlim_cur != RLIM_INFINITY) return false;
  }
  return true;
}

void heap_on_huge_pages() {
#if defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
  mallopt(M_TOP_PAD, 256 << 20);
  // A block the heap's top cannot hold grows it by the pad; the whole 2 MiB pages from that block to
  // the break are advised. Only when the block lies in that grown heap, at most the pad below the
  // break (an allocator of its own, a sanitizer's, places it elsewhere: nothing is advised then).
  constexpr std::uintptr_t reach = (std::uintptr_t{256} << 20) + (std::uintptr_t{4} << 20);
  void* block = std::malloc(std::size_t{1} << 20);
  const void* brk_end = sbrk(0);
  if (block != nullptr && brk_end != reinterpret_cast<void*>(-1)) {
    const auto start = reinterpret_cast<std::uintptr_t>(block), end = reinterpret_cast<std::uintptr_t>(brk_end);
    const std::uintptr_t lo = (start + huge - 1) & ~(huge - 1), hi = end & ~(huge - 1);
    if (end > start && end - start <= reach && hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
  }
  std::free(block);
  mallopt(M_TOP_PAD, 128 << 10);
#endif
}
#endif

void tune_malloc() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (address_space_unlimited()) heap_on_huge_pages();
#endif
}
}  // namespace

int main(int argc, char** argv) {
  using namespace scanbound::cli;
  tune_malloc();
  CLI::App app{
      "scanbound: dynamic deviation of contact scanning probes, and the fastest scan within a "
      "tolerance"};
  app.require_subcommand(1);
  app.fallthrough();
  GlobalOptions global;
  // The command as typed, each word shell-quoted when it needs it (the report records it).
  global.command_line = "scanbound";
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    const bool plain = !w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                         "0123456789-_=+:,./^%@") == std::string::npos;
    std::string quoted = "'";
    for (char c : w) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    global.command_line += " " + (plain ? w : quoted + "'");
  }
  app.add_option("--probe", global.probe,
                 "Probe: a preset (paper-table1, paper-eq10, paper-prototype) or a .toml probe file")
      ->capture_default_str();
  app.add_flag("--json", global.json, "Print one JSON object (SI units, unit in each key)");
  app.add_option("-o,--output", global.output, "Output file (CSV series, probe or plan)");
  app.add_option("--plot", global.plot, "Write a figure (.svg, .png or .pdf)");
  app.add_flag("--keep-plot-script", global.keep_plot_script,
               "Keep the gnuplot script and data next to the figure");
  app.add_option("--threads", global.threads,
                 "Threads for sweeps, plans and long simulations (default: all cores; 1 = serial, for reproducible "
                 "timing). Results do not depend on it")
      ->check(CLI::Range(1u, 1024u));
  app.set_version_flag("--version", std::string("scanbound ") + scanbound::version_string);

  // An empty output name is an error, not "no output" (CLI11 would take "" as a value and the
  // command would then behave as if -o had not been given).
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    const bool empty_value = ((w == "-o" || w == "--output" || w == "--plot") && i + 1 < argc && argv[i + 1][0] == '\0') ||
                             w == "--output=" || w == "--plot=";
    if (empty_value) {
      const std::string flag = w.ends_with("=") ? w.substr(0, w.size() - 1) : w;
      std::cerr << "scanbound: error: " << flag << " '' is empty: give a file name (or leave " << flag << " out)\n";
      return exit_input;
    }
  }
  auto& reg = registry();
  std::stable_sort(reg.begin(), reg.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [order, setup] : reg) setup(app, global);
  // A subcommand's --help lists its own options only; the global ones (given before or after the
  // subcommand: fallthrough) are listed in its footer.
  std::string globals = "Global options (before or after the command):\n";
  for (const CLI::Option* opt : app.get_options()) {
    if (opt->get_name() == "--help") continue;
    std::string names = opt->get_name(false, true);
    if (!opt->get_type_name().empty()) names += " " + opt->get_type_name();  // flags have none
    const std::string def = opt->get_default_str().empty() ? std::string() : " (default " + opt->get_default_str() + ")";
    globals += fmt::format("  {:<28} {}{}\n", names, opt->get_description(), def);
  }
  for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) sub->footer(globals);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // A word that is no command: CLI11 reports only that a subcommand is required; name the word
    // and the commands instead.
    if (app.get_subcommands().empty() && !app.remaining().empty()) {
      std::string names;
      for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      std::cerr << "scanbound: error: '" << app.remaining().front() << "' is not a command: give one of " << names
                << " (scanbound --help lists them)\n";
      return exit_input;
    }
    std::cerr << "scanbound: error: " << terminal_safe(e.what()) << "\nRun with --help for more information.\n";
    return exit_input;
  } catch (const scanbound::InputError& e) {
    // The global options' fields, and the recording options that every command reading a recording
    // (spectrum, identify) spells the same way; a command's own are mapped in its file (cli/common.hpp
    // with_fields).
    const scanbound::cli::FieldFlags global_flags = {{"figure file", "--plot", global.plot},
                                                     {"output file", "-o", global.output},
                                                     {"SignalOptions.resample", "--resample"}};
    std::cerr << "scanbound: error: " << terminal_safe(scanbound::cli::with_flags(e, global_flags).what()) << '\n';
    return exit_input;
  } catch (const std::invalid_argument& e) {
    std::cerr << "scanbound: error: " << terminal_safe(e.what()) << '\n';
    return exit_input;
  } catch (const std::bad_alloc&) {
    // The library estimates its large allocations first (budget.hpp); this is the last resort when the
    // machine gives the process less memory than those limits assume.
    std::cerr << "scanbound: error: out of memory: this run needs more memory than the process may have; shrink "
                 "the request (fewer points, a larger --time-step, a shorter --length)\n";
    return exit_input;
  } catch (const std::exception& e) {
    std::cerr << "scanbound: internal error: " << terminal_safe(e.what()) << '\n';
    return exit_internal;
  }
  return global.exit_code;
}

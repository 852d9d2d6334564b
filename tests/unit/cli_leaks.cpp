// LeakSanitizer on the program: tests/variant.cpp turns the exit-time leak scan off for the sanitized
// twin's CLI calls (it was a third of their time); this test turns it back on and runs every command
// once, a successful run and, where it takes another path, a refused one. In the product build it
// checks the same calls' exit codes.
#include <cstdlib>
#include <string>
#include <vector>

#include "support.hpp"

namespace {

using scanbound::test::quote;
using scanbound::test::run_cli;

// ASAN_OPTIONS with detect_leaks=1 appended (the last setting wins), restored at the end of the scope.
struct LeakCheckedChildren {
  std::string saved;
  bool had = false;
  LeakCheckedChildren() {
    const char* o = std::getenv("ASAN_OPTIONS");
    had = o != nullptr;
    saved = had ? o : "";
    const std::string on = saved + (saved.empty() ? "" : ":") + "detect_leaks=1";
    ::setenv("ASAN_OPTIONS", on.c_str(), 1);
  }
  ~LeakCheckedChildren() {
    if (had)
      ::setenv("ASAN_OPTIONS", saved.c_str(), 1);
    else
      ::unsetenv("ASAN_OPTIONS");
  }
};

TEST(CliLeakCheck, EveryCommandExitsWithoutALeak) {
  LeakCheckedChildren on;
  const auto dir = scanbound::test::temp_dir("cli-leaks");
  const auto rec = dir / "rec.csv";
  struct Case {
    std::string args;
    int exit_code;
  };
  const std::string probe_contact = quote(scanbound::test::source_path("examples/data/probe-contact.toml"));
  const std::string decay = quote(scanbound::test::source_path("examples/data/decay-prototype.csv"));
  const std::string x3p = quote(dir / "rec.x3p"), q = quote(rec);
  const std::vector<Case> cases = {
      {"--probe paper-eq10 probe", 0},
      {"curve --peak-to-valley 80um --spacing 2mm --tolerance 1um --json", 0},
      {"curve --peak-to-valley 80um --spacing 2mm --velocities 5mm/s:160mm/s --points 5 --transient", 0},
      {"accel --amplitude 40um --spacing 2mm --velocity 60mm/s --acceleration 50mm/s^2 --json", 0},
      {"simulate --surface paper-arc --motion uniform:velocity=40mm/s --tolerance 0.08um -o " + q, 0},
      {"simulate --surface paper-arc --motion uniform:velocity=40 --tolerance 0.08um", 2},
      {"plan --json", 0},
      {"spectrum --surface paper-sine --motion uniform:velocity=30mm/s --json", 0},
      {"spectrum --sweep --amplitude 40um --spacing 2mm --velocities 10mm/s:400mm/s --points 5 --json", 0},
      {"identify " + decay + " --json", 0},
      {"sphere --json", 0},
      {"roundness --surface roundness:radius=10mm,harmonics=2:1um/15:0.5um --motion rotation:speed=30rpm --json", 0},
      {"--probe " + probe_contact + " contact --amplitude 40um --spacing 2mm --velocity 100mm/s --json", 0},
      {"compensate " + q + " --json", 0},
      {"compare " + q + " paper-arc --json", 0},
      {"convert " + q + " " + x3p, 0},
      {"simulate --surface " + x3p + " --motion uniform:velocity=40mm/s --json", 0},
      {"no-such-command", 2},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(c.args);
    // LeakSanitizer reports on stderr and exits with its own code (23) when it finds a leak.
    EXPECT_EQ(r.err.find("LeakSanitizer"), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.exit_code, c.exit_code) << c.args << "\n" << r.err.substr(0, 2000);
  }
}

}  // namespace

// Bounded work on the command line (issue 15, item 4): each request of the issue is refused with the
// flag, its value, the estimate and how to shrink it (exit 2), before any large allocation: every case
// runs under an address-space limit of 1.5 GB (ulimit -v), which a run that allocated first would
// exceed (bad_alloc, exit 1), and no output file appears.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::quote;
using scanbound::test::run_cli;

namespace {

// run_cli under `ulimit -v` (KiB) outside the sanitizer build; the command as given inside it.
scanbound::test::CliResult run_limited(const std::string& args) {
  // ASan reserves terabytes of shadow address space: an address-space limit cannot be set under it.
  if (scanbound::test::sanitized()) return run_cli(args);
  const fs::path sh = scanbound::test::temp_dir("bounded-work-cli") / "limit.sh";
  scanbound::test::write_text(sh, "ulimit -v 1500000\nexec \"$@\"\n");
  // run_cli prefixes the program: run it through the script, which applies the limit first.
  return run_cli("--version >/dev/null; sh " + quote(sh) + " '" + std::string(SCANBOUND_CLI) + "' " + args);
}

struct Case {
  std::string args;
  std::vector<std::string> says;  // fragments of the message: the flag and value, the estimate, the remedy
};

}  // namespace

TEST(CliBoundedWork, EachRequestOfTheIssueIsRefusedWithItsEstimateBeforeAllocating) {
  const auto dir = scanbound::test::temp_dir("bounded-work-cli");
  const auto out = dir / "out.csv";
  const std::vector<Case> cases = {
      {"simulate --surface /dev/zero -o " + quote(out), {"--surface", "'/dev/zero'", "not a regular file"}},
      {"spectrum --sweep --points 1000000000 --amplitude 1um --spacing 2mm --velocities 2mm/s:600mm/s -o " + quote(out),
       {"--points '1000000000'", "6.4e+12 simulation steps", "--points <= 3125000"}},
      {"spectrum --sweep --points -1 --amplitude 1um --spacing 2mm --velocities 2mm/s:600mm/s", {"--points '-1'", ">= 1"}},
      {"plan --grid-points 100000000 -o " + quote(out), {"--grid-points '100000000'", "about 25.6 GB", "--grid-points <= 7812500"}},
      {"plan --grid-points -1", {"--grid-points '-1'", ">= 2"}},
      {"curve --spacing 1mm --amplitude 1um --points 100000000 -o " + quote(out), {"--points '100000000'", "GB of memory", "--points <="}},
      {"simulate --time-step 6.9ns -o " + quote(out), {"--time-step '6.9ns'", "about 3.09 GB", "--time-step of at least 10.67 ns"}},
      {"plan --max-jerk 4.9e-324m/s^3 -o " + quote(out), {"--max-jerk", "unbounded verification steps", "give a --max-jerk of at least"}},
  };
  for (const auto& c : cases) {
    const auto r = run_limited(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    for (const auto& s : c.says) EXPECT_NE(r.err.find(s), std::string::npos) << c.args << ": '" << s << "' missing in\n" << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << c.args;
    EXPECT_FALSE(fs::exists(out)) << c.args << ": an output was written";
  }
}

// The slow transient that took over 100 s is now bounded by the probe's decay: it completes (the
// remainder of each window is the steady state, in closed form; test_bounded_work.cpp checks the
// values against Boost.Odeint).
TEST(CliBoundedWork, TheSlowTransientCurveCompletes) {
  const auto r = run_limited("curve --spacing 1mm --amplitude 1um --transient --velocities 1e-3mm/s:1mm/s --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"transient\""), std::string::npos);
}

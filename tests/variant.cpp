// Which variant a test executable is (tests/CMakeLists.txt): the product, or the sanitized twin of the
// library and the program. The test files are compiled once for both; this file is compiled into each
// executable with its own definitions, and tests read it through support.hpp.
#include <cstdlib>
#include <string>

#ifndef SCANBOUND_VARIANT_SANITIZED
#define SCANBOUND_VARIANT_SANITIZED 0
#endif
extern const char* const scanbound_test_cli;
extern const bool scanbound_test_sanitized;
extern const char* const scanbound_test_source_dir;
extern const char* const scanbound_test_x3p_samples;
const char* const scanbound_test_cli = SCANBOUND_VARIANT_CLI;  // the program the CLI tests run
// The only absolute paths the tests are compiled with: here, not in every test file (tests/CMakeLists.txt).
const char* const scanbound_test_source_dir = SCANBOUND_VARIANT_SOURCE_DIR;    // the source tree
const char* const scanbound_test_x3p_samples = SCANBOUND_VARIANT_X3P_SAMPLES;  // the openGPS X3P samples
const bool scanbound_test_sanitized = SCANBOUND_VARIANT_SANITIZED != 0;  // ASan + UBSan library and program

namespace {
// The twin's CLI calls run without LeakSanitizer's exit-time scan. That scan cost 40-80 ms of CPU per
// process on the 2-core VM, against ~15 ms for a whole product run, and the suite makes a few
// thousand such calls: about a third of the sanitized CLI tests' time. ASan and UBSan stay on in
// them; the test processes themselves keep the leak check (ASan read ASAN_OPTIONS when this one
// started, so the change below reaches only the children); and one test,
// CliLeakCheck.EveryCommandExitsWithoutALeak (tests/unit/cli_leaks.cpp), turns it back on for a call
// of every command. SCANBOUND_CLI_LEAK_CHECK=1 keeps it on for every call.
const bool children_skip_leak_check = [] {
  if (!SCANBOUND_VARIANT_SANITIZED) return false;
  const char* keep = std::getenv("SCANBOUND_CLI_LEAK_CHECK");
  if (keep != nullptr && std::string(keep) == "1") return false;
  const char* old = std::getenv("ASAN_OPTIONS");
  std::string options = old != nullptr ? old : "";
  options += options.empty() ? "detect_leaks=0" : ":detect_leaks=0";  // the last setting of a flag wins
  ::setenv("ASAN_OPTIONS", options.c_str(), 1);
  return true;
}();
}  // namespace

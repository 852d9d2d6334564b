// Which variant a test executable is (tests/CMakeLists.txt): the product, or the sanitized twin of the
// library and the program. The test files are compiled once for both; this file is compiled into each
// executable with its own definitions, and tests read it through support.hpp.
#ifndef SCANBOUND_VARIANT_SANITIZED
#define SCANBOUND_VARIANT_SANITIZED 0
#endif
extern const char* const scanbound_test_cli;
extern const bool scanbound_test_sanitized;
const char* const scanbound_test_cli = SCANBOUND_VARIANT_CLI;  // the program the CLI tests run
const bool scanbound_test_sanitized = SCANBOUND_VARIANT_SANITIZED != 0;  // ASan + UBSan library and program

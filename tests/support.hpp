#pragma once
// Test helpers: run the built scanbound program and capture its output.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <functional>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <vector>

#include "scanbound/error.hpp"
#include <unistd.h>

// The variant of the executable (tests/variant.cpp): SCANBOUND_CLI names scanbound_test_cli, the path
// of the program the CLI tests run (the product's, or the sanitized twin's).
extern const char* const scanbound_test_cli;
extern const bool scanbound_test_sanitized;
// The source tree and the openGPS X3P sample folder (tests/variant.cpp; not compile definitions of the
// test files, so that their compile lines hold no absolute path).
extern const char* const scanbound_test_source_dir;
extern const char* const scanbound_test_x3p_samples;

namespace scanbound::test {

// True when the library and the program under test carry ASan + UBSan (the twin's tests, "San.*").
inline bool sanitized() { return scanbound_test_sanitized; }

struct CliResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `scanbound ARGS` (ARGS passed to /bin/sh as written) and captures stdout and stderr.
inline CliResult run_cli(const std::string& args) {
  static int counter = 0;
  auto dir = std::filesystem::temp_directory_path() / ("scanbound-cli-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto out_path = dir / ("out" + std::to_string(counter) + ".txt");
  auto err_path = dir / ("err" + std::to_string(counter++) + ".txt");
  std::string cmd = std::string("'") + SCANBOUND_CLI + "' " + args + " >'" + out_path.string() +
                    "' 2>'" + err_path.string() + "' </dev/null";
  int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return r;
}

// The whole content of a file ("" if it cannot be read).
inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Runs `scanbound ARGS`, expects the exit code, and parses stdout as one JSON object (an empty object,
// with a test failure, when it is not).
inline nlohmann::json run_json(const std::string& args, int expected_exit = 0) {
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, expected_exit) << args << "\n" << r.err;
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << args << ": stdout is not one JSON object: " << e.what() << "\n" << r.out.substr(0, 500) << r.err;
    return nlohmann::json::object();
  }
}

// A path in single quotes for run_cli's shell command line.
inline std::string quote(const std::filesystem::path& p) {
  std::string q = "'";  // appended, not "'" + s + "'": g++ 12 warns falsely (-Wrestrict) on that form
  q += p.string();
  q += '\'';
  return q;
}

// A file of the source tree, from its path relative to the top ("tests/reference/...").
inline std::string source_path(const std::string& rel) { return std::string(scanbound_test_source_dir) + "/" + rel; }
// The folder of the openGPS X3P sample files (may not exist: the interop tests then skip).
inline std::filesystem::path x3p_samples_dir() { return scanbound_test_x3p_samples; }

// A fresh temporary directory for a test's files.
inline std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("scanbound-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

// Expects f() to throw InputError whose message holds every fragment (parameter, value, rule).
inline void expect_input_error(const std::function<void()>& f, const std::vector<std::string>& fragments) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const scanbound::InputError& e) {
    const std::string msg = e.what();
    for (const auto& s : fragments) EXPECT_NE(msg.find(s), std::string::npos) << "'" << s << "' missing in: " << msg;
  }
}

}  // namespace scanbound::test

// --threads and the progress line through the program (issue 11, targets 4 and 6): a sweep's JSON is
// the same byte for byte on 1 and 2 threads; progress appears on stderr when it is a terminal (a
// pseudo-terminal, tests/reference/run_with_pty_stderr.py), never when it is a pipe or a file, and
// never on stdout (the --json document is the one of a run without a terminal).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "support.hpp"

namespace {
using scanbound::test::quote;
using scanbound::test::run_cli;

const char* const kSweep =
    "spectrum --sweep --amplitude 40um --spacing 2mm --velocities 20mm/s:400mm/s --points 6 --json";

void expect_same_on_one_and_two_threads(const std::string& args) {
  const auto one = run_cli("--threads 1 " + args);
  const auto two = run_cli("--threads 2 " + args);
  ASSERT_EQ(one.exit_code, 0) << args << "\n" << one.err;
  ASSERT_EQ(two.exit_code, 0) << args << "\n" << two.err;
  EXPECT_FALSE(one.out.empty());
  EXPECT_EQ(one.out, two.out) << args;
}

TEST(CliThreads, SpectrumSweepSameJsonOnOneAndTwoThreads) { expect_same_on_one_and_two_threads(kSweep); }

TEST(CliThreads, AccelSameJsonOnOneAndTwoThreads) {
  expect_same_on_one_and_two_threads(
      "accel --amplitude 40um --spacing 2mm --velocity 30mm/s --acceleration 50mm/s^2,100mm/s^2,200mm/s^2 --json");
}

// accel prints its points with print_json_with_array (cli/main.cpp: the elements dumped on the
// threads and spliced into the document). The reference is nlohmann's own pretty printer: the output
// parsed and dumped again must be the same text, to the byte, with and without --plot's extra key.
TEST(CliThreads, AccelJsonIsTheJsonLibrarysOwnPrettyPrint) {
  for (const char* threads : {"1", "3"}) {
    const auto r = run_cli(std::string("--threads ") + threads +
                           " accel --amplitude 40um --spacing 2mm --velocity 30mm/s"
                           " --acceleration 200mm/s^2,50mm/s^2,100mm/s^2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j.at("points").size(), 3u);
    EXPECT_EQ(j["points"][1].at("acceleration_m_s2").get<double>(), 0.05);
    EXPECT_EQ(r.out, j.dump(2) + "\n") << "threads " << threads;
  }
}

TEST(CliThreads, CurveWithTransientsSameJsonOnOneAndTwoThreads) {
  expect_same_on_one_and_two_threads(
      "curve --amplitude 40um --spacing 2mm --velocities 5mm/s:160mm/s --points 40 --transient --json");
}

TEST(CliThreads, PlanSameJsonOnOneAndTwoThreads) {
  expect_same_on_one_and_two_threads("--probe paper-eq10 plan --surface paper-arc --json");
}

// A run stepped at the profile's samples (~2e4 steps: above the size at which the steps' input side
// is prepared on other threads, docs/stepped_threads.md) passes --threads to SimulationOptions.threads.
TEST(CliThreads, SimulateAtTheSamplesSameJsonOnOneAndTwoThreads) {
  expect_same_on_one_and_two_threads("simulate --surface " + quote(scanbound::test::source_path("examples/data/profile-waviness.csv")) +
                                     " --motion uniform:velocity=20mm/s --step-at-samples --json");
}

TEST(CliThreads, BadThreadCountIsAnInputError) {
  for (const char* bad : {"0", "-2", "two", "100000"}) {
    const auto r = run_cli(std::string("--threads ") + bad + " " + kSweep);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

struct PtyRun {
  int exit_code = -1;
  std::string out, err;
};

// stderr on a pseudo-terminal, stdout on a pipe; the progress line is asked for from the first report
// on (SCANBOUND_PROGRESS_AFTER_S=0), so that a sweep of a second shows it.
PtyRun run_with_terminal_stderr(const std::string& args) {
  const auto dir = scanbound::test::temp_dir("cli-progress-pty");
  const auto out = dir / "out.txt", err = dir / "err.txt";
  const std::string cmd = "SCANBOUND_PROGRESS_AFTER_S=0 /usr/bin/python3 " +
                          quote(scanbound::test::source_path("tests/reference/run_with_pty_stderr.py")) + " " +
                          quote(out) + " " + quote(err) + " '" + SCANBOUND_CLI + "' " + args + " </dev/null";
  const int status = std::system(cmd.c_str());
  PtyRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = scanbound::test::read_file(out);
  r.err = scanbound::test::read_file(err);
  return r;
}

TEST(CliProgress, ShownOnATerminalAndErasedAtTheEnd) {
  const PtyRun r = run_with_terminal_stderr(kSweep);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("\rspectrum: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" %"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("left)"), std::string::npos) << r.err;  // "(about 3 s left)"
  // Erased: the last thing on the terminal is a carriage return after blanks.
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.back(), '\r');
  // stdout is the JSON document of a run without a terminal, byte for byte.
  const auto plain = run_cli(kSweep);
  EXPECT_EQ(r.out, plain.out);
  EXPECT_NO_THROW((void)nlohmann::json::parse(r.out));
}

// A long stats-only simulation (1e8 samples take seconds) reports its progress too; here 2e7 samples
// (0.2 s) with the line asked for from the first report (SCANBOUND_PROGRESS_AFTER_S=0).
TEST(CliProgress, SimulateShowsProgressOnATerminal) {
  const std::string args = "simulate --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=100mm/s "
                           "--length 400mm --time-step 0.2us --json";
  const PtyRun r = run_with_terminal_stderr(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("\rsimulate: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("left)"), std::string::npos) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.back(), '\r');  // erased at the end
  const auto j = nlohmann::json::parse(r.out);  // stdout: the JSON document alone
  EXPECT_EQ(j["samples"].get<double>(), 20'000'001.0);
  // stderr a file: nothing on it, and the same document
  setenv("SCANBOUND_PROGRESS_AFTER_S", "0", 1);
  const auto plain = run_cli(args);
  unsetenv("SCANBOUND_PROGRESS_AFTER_S");
  EXPECT_EQ(plain.err, "");
  EXPECT_EQ(plain.out, r.out);
}

TEST(CliProgress, NothingWhenStderrIsAFileOrAPipe) {
  const auto dir = scanbound::test::temp_dir("cli-progress-pipe");
  const auto out = dir / "out.txt", err = dir / "err.txt";
  const std::string cmd = std::string("SCANBOUND_PROGRESS_AFTER_S=0 '") + SCANBOUND_CLI + "' " + kSweep + " 2>&1 >" +
                          quote(out) + " | cat >" + quote(err);
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(scanbound::test::read_file(err), "");  // stderr a pipe: no progress
  const std::string cmd2 = std::string("SCANBOUND_PROGRESS_AFTER_S=0 '") + SCANBOUND_CLI + "' " + kSweep + " >" +
                           quote(out) + " 2>" + quote(err);
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  EXPECT_EQ(scanbound::test::read_file(err), "");  // stderr a file: no progress
  EXPECT_NO_THROW((void)nlohmann::json::parse(scanbound::test::read_file(out)));
}

}  // namespace

// Diagnoses a user can act on (issue 15, item 6): each message names what the user gave, never an
// option the command does not have; the same request gets the same exit code from plan and report;
// what reaches the terminal from data is bounded and carries no raw control characters.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::quote;
using scanbound::test::run_cli;
using scanbound::test::write_text;

TEST(CliDiagnoses, ASlowPlanNamesTheVelocityNotATimeStep) {
  // 90 mm at 1e-9 mm/s = 9e10 s, verified at T_n/100 = 62.5 us: 1.44e15 samples of 64 bytes.
  const auto r = run_cli("plan --max-velocity 1e-9mm/s");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--max-velocity"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("9e+10 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("give a --max-velocity of at least"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("time-step"), std::string::npos) << "plan has no --time-step: " << r.err;
  EXPECT_EQ(r.err.find("time_step"), std::string::npos) << r.err;
}

TEST(CliDiagnoses, ReportExitsAsPlanDoesOnAnImpossibleTolerance) {
  const auto dir = scanbound::test::temp_dir("diagnoses");
  const auto plan = run_cli("plan --tolerance 1e-6nm");
  const auto report = run_cli("report --tolerance 1e-6nm -o " + quote(dir / "r.html"));
  EXPECT_EQ(plan.exit_code, 3) << plan.err;
  EXPECT_EQ(report.exit_code, 3) << report.err;
  EXPECT_TRUE(fs::exists(dir / "r.html"));  // the report is written, its plan section says why
  EXPECT_NE(scanbound::test::read_file(dir / "r.html").find("infeasible"), std::string::npos);
  EXPECT_NE(report.out.find("the plan is infeasible (exit code 3)"), std::string::npos) << report.out;
}

TEST(CliDiagnoses, ATwoRowProfileIsPlannedNotBlamedOnAVelocityTable) {
  const auto dir = scanbound::test::temp_dir("diagnoses");
  write_text(dir / "two.csv", "x_mm,z_um\n0,0\n1,1\n");
  const auto r = run_cli("plan --surface " + quote(dir / "two.csv"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("velocity table"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("scan time"), std::string::npos) << r.out;
}

TEST(CliDiagnoses, CarriageReturnOnlyLineEndingsAreLines) {
  const auto dir = scanbound::test::temp_dir("diagnoses");
  write_text(dir / "cr.csv", "x_mm,z_um\r0,0\r1,1\r2,0\r3,1\r");
  write_text(dir / "lf.csv", "x_mm,z_um\n0,0\n1,1\n2,0\n3,1\n");
  const auto cr = scanbound::test::run_json("simulate --json --surface " + quote(dir / "cr.csv"));
  const auto lf = scanbound::test::run_json("simulate --json --surface " + quote(dir / "lf.csv"));
  EXPECT_DOUBLE_EQ(cr["length_m"].get<double>(), 3e-3);
  // The same result as the LF file, but for the file's name.
  std::string a = cr.dump();
  for (auto at = a.find("cr.csv"); at != std::string::npos; at = a.find("cr.csv")) a.replace(at, 6, "lf.csv");
  EXPECT_EQ(a, lf.dump());
}

TEST(CliDiagnoses, MessagesFromDataAreBoundedAndCarryNoControlCharacters) {
  const auto dir = scanbound::test::temp_dir("diagnoses");
  write_text(dir / "esc.csv", "x_mm,z_um\n0,0\n1,\x1b[31mred\n");
  const auto esc = run_cli("simulate --surface " + quote(dir / "esc.csv"));
  EXPECT_EQ(esc.exit_code, 2);
  EXPECT_EQ(esc.err.find('\x1b'), std::string::npos) << "a raw escape reached the terminal";
  EXPECT_NE(esc.err.find("\\x1b[31mred"), std::string::npos) << esc.err;
  {
    std::ofstream f(dir / "big.csv");
    f << "x_mm,z_um\n0,0\n1," << std::string(10'000'000, '9') << "x\n";
  }
  const auto big = run_cli("simulate --surface " + quote(dir / "big.csv"));
  EXPECT_EQ(big.exit_code, 2);
  EXPECT_LT(big.err.size(), 3000u) << "a 10 MB cell gave a " << big.err.size() << "-byte message";
  EXPECT_NE(big.err.find("characters left out"), std::string::npos);
  EXPECT_NE(big.err.find("big.csv"), std::string::npos);  // the start (the file) is kept
}

TEST(CliDiagnoses, CommandLineParserErrorsCarryTheSamePrefix) {
  const auto r = run_cli("simulate --frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("scanbound: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("--frobnicate"), std::string::npos);
  const auto missing = run_cli("curve");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err.rfind("scanbound: error: ", 0), 0u) << missing.err;
  EXPECT_NE(missing.err.find("--spacing"), std::string::npos);
}

TEST(CliDiagnoses, OptionsThatWouldBeIgnoredAreErrors) {
  const auto dir = scanbound::test::temp_dir("diagnoses");
  const auto paper = run_cli("paper --probe paper-eq10 -o " + quote(dir / "paper"));
  EXPECT_EQ(paper.exit_code, 2);
  EXPECT_NE(paper.err.find("--probe 'paper-eq10' is not used by paper"), std::string::npos) << paper.err;
  EXPECT_FALSE(fs::exists(dir / "paper"));
  for (const char* args : {"simulate -o ''", "simulate --output=", "simulate --plot ''", "simulate --plot="}) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find("'' is empty: give a file name"), std::string::npos) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args << ": the command ran";
  }
}

TEST(CliDiagnoses, AFigureOfASingleAccelerationIsDrawn) {
  // One acceleration: the x data span one value; gnuplot's "empty x range" warning was an internal error.
  const auto dir = scanbound::test::temp_dir("diagnoses");
  const auto r = run_cli("accel --spacing 2mm --amplitude 40um --velocity 60mm/s --acceleration 200mm/s^2 --plot " +
                         quote(dir / "a.svg"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "a.svg"));
}

TEST(CliDiagnoses, AccelerationsAsACommaListAreTheRepeatedFlag) {
  // "--acceleration 50mm/s^2,200mm/s^2" was read as 50 with the unit "mm/s^2,200mm/s^2".
  const std::string base = "accel --json --spacing 2mm --amplitude 40um --velocity 60mm/s ";
  const auto list = scanbound::test::run_json(base + "--acceleration 50mm/s^2,200mm/s^2");
  const auto repeated = scanbound::test::run_json(base + "--acceleration 50mm/s^2 --acceleration 200mm/s^2");
  ASSERT_EQ(list["points"].size(), 2u);
  EXPECT_DOUBLE_EQ(list["points"][0]["acceleration_m_s2"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(list["points"][1]["acceleration_m_s2"].get<double>(), 0.2);
  EXPECT_EQ(list.dump(), repeated.dump());
}

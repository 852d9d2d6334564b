// CLI: the `probe` command and the global options (--probe, --json, -o), through the built program.
// Values are checked against closed forms written here; every bad input must exit 2 with a message
// naming the parameter, the value and the rule, and leave no output file behind.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "support.hpp"

using scanbound::test::quote;
using scanbound::test::run_cli;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr double pi = std::numbers::pi;


json parse_json(const scanbound::test::CliResult& r) {
  try {
    return json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "stdout is not one JSON object: " << e.what() << "\n" << r.out;
    return json::object();
  }
}

// Runs a command that must fail with exit 2 and a message holding every fragment.
void expect_bad_input(const std::string& args, const std::vector<std::string>& fragments) {
  SCOPED_TRACE(args);
  const auto r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << "stdout: " << r.out << "\nstderr: " << r.err;
  EXPECT_FALSE(r.err.empty());
  for (const auto& f : fragments) EXPECT_NE(r.err.find(f), std::string::npos) << "'" << f << "' missing in: " << r.err;
}

// Closed-form derived quantities of a second-order probe with w_n [rad/s], xi.
void expect_derived(const json& j, double wn, double xi, double k0) {
  const double fn = wn / (2 * pi);
  EXPECT_NEAR(j.at("natural_frequency_hz").get<double>(), fn, 1e-9 * fn);
  EXPECT_NEAR(j.at("angular_natural_frequency_rad_s").get<double>(), wn, 1e-9 * wn);
  EXPECT_NEAR(j.at("damping_ratio").get<double>(), xi, 1e-12);
  if (xi < 1)
    EXPECT_NEAR(j.at("damped_frequency_hz").get<double>(), fn * std::sqrt(1 - xi * xi), 1e-9 * fn);
  else
    EXPECT_TRUE(j.at("damped_frequency_hz").is_null());
  if (xi < std::sqrt(0.5)) {
    EXPECT_NEAR(j.at("resonance_frequency_hz").get<double>(), fn * std::sqrt(1 - 2 * xi * xi), 1e-9 * fn);
    EXPECT_NEAR(j.at("peak_gain").get<double>(), 1 / (2 * xi * std::sqrt(1 - xi * xi)), 1e-9 / xi);
  } else {
    EXPECT_TRUE(j.at("resonance_frequency_hz").is_null());
    EXPECT_TRUE(j.at("peak_gain").is_null());
  }
  EXPECT_NEAR(j.at("static_gain").get<double>(), k0, 1e-12 * k0);
  EXPECT_NEAR(j.at("group_delay_s").get<double>(), 2 * xi / wn, 1e-12 * 2 * xi / wn);
  EXPECT_NEAR(j.at("quality_factor").get<double>(), 1 / (2 * xi), 1e-9 / xi);
}
}  // namespace

TEST(CliProbe, DefaultIsPaperTable1WithCorrectedDamping) {
  const auto r = run_cli("probe --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const json j = parse_json(r);
  EXPECT_EQ(j.at("name"), "paper-table1");
  expect_derived(j, std::sqrt(22.234 / 2.2e-5), 0.02, 574 * 0.05 * 0.026 / 22.234);
  EXPECT_NEAR(j.at("natural_frequency_hz").get<double>(), 160.0, 0.01);
  // the physical parameters with c = 2 xi sqrt(k_sp J) = 8.85e-4, not the printed 1.41e-4
  EXPECT_NEAR(j.at("physical").at("damping_n_m_s_rad").get<double>(), 2 * 0.02 * std::sqrt(22.234 * 2.2e-5), 1e-12);
  EXPECT_NE(j.at("note").get<std::string>().find("1.41e-4"), std::string::npos);
}

TEST(CliProbe, PresetsAndFiles) {
  {
    const auto r = run_cli("--probe paper-eq10 probe --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = parse_json(r);
    expect_derived(j, std::sqrt(222300 / 0.22), 8.9573 / (2 * std::sqrt(222300 * 0.22)), 1.0);
    EXPECT_NEAR(j.at("natural_frequency_hz").get<double>(), 159.98, 0.005);
  }
  {
    const auto r = run_cli("probe --probe paper-prototype --json");  // options after the subcommand too
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_derived(parse_json(r), 2 * pi * 144, 0.0225, 1.0);
  }
  for (const char* ex : {"examples/data/probe-modal.toml", "examples/data/probe-physical.toml", "examples/data/probe-transfer-function.toml"}) {
    const auto r = run_cli("--probe '" + scanbound::test::source_path(ex) + "' probe --json");
    EXPECT_EQ(r.exit_code, 0) << ex << ": " << r.err;
    EXPECT_TRUE(parse_json(r).contains("natural_frequency_hz")) << ex;
  }
  // an over-damped probe: the quantities that do not exist are null
  const auto dir = scanbound::test::temp_dir("cli-probe-files");
  scanbound::test::write_text(dir / "slow.toml", "[modal]\nnatural_frequency = \"6283.185307179586 rad/s\"\ndamping_ratio = 1.5\nstatic_gain = 0.7\n");
  const auto r = run_cli("--probe " + quote(dir / "slow.toml") + " --json probe");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json(r);
  expect_derived(j, 6283.185307179586, 1.5, 0.7);
  EXPECT_EQ(j.at("name"), "slow");
  fs::remove_all(dir);
}

TEST(CliProbe, HumanReadableOutputHasUnits) {
  const auto r = run_cli("probe");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"paper-table1", "160", "Hz", "rad/s", "0.02", "damping", "group delay", "quality factor"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << " missing in:\n" << r.out;
  EXPECT_THROW(json::parse(r.out), json::exception);  // not JSON without --json
}

TEST(CliProbe, SavesAProbeFileThatLoadsBack) {
  const auto dir = scanbound::test::temp_dir("cli-probe-save");
  const auto out = dir / "eq10.toml";
  const auto r = run_cli("--probe paper-eq10 -o " + quote(out) + " probe");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  const auto back = run_cli("--probe " + quote(out) + " probe --json");
  ASSERT_EQ(back.exit_code, 0) << back.err;
  expect_derived(parse_json(back), std::sqrt(222300 / 0.22), 8.9573 / (2 * std::sqrt(222300 * 0.22)), 1.0);
  fs::remove_all(dir);
}

// ---- bad input ------------------------------------------------------------------------------------

TEST(CliProbeErrors, UnknownPresetOrMissingFile) {
  expect_bad_input("--probe paper-table9 probe", {"probe", "paper-table9", "paper-table1", "paper-eq10", "paper-prototype"});
  expect_bad_input("--probe /nonexistent/probe.toml probe", {"/nonexistent/probe.toml", "does not exist"});
  expect_bad_input("--probe missing.toml probe", {"missing.toml", "does not exist"});
  expect_bad_input("--probe '' probe", {"--probe", "''", "not a built-in probe", "paper-table1", ".toml"});
}

TEST(CliProbeErrors, BadProbeFiles) {
  const auto dir = scanbound::test::temp_dir("cli-probe-bad");
  struct Bad {
    const char* name;
    const char* text;
    std::vector<std::string> fragments;
  };
  const std::vector<Bad> bad = {
      {"contradictory.toml",
       "[physical]\ninertia = \"2.2e-5 kg*m^2\"\ndamping = \"1.41e-4 N*m*s/rad\"\ndamping_ratio = 0.02\n"
       "stiffness = \"22.234 N*m/rad\"\nstylus_length = \"50mm\"\nsensor_arm = \"26mm\"\ncontact_stiffness = \"574 N/m\"\n",
       {"damping", "contradicts", "damping_ratio", "0.02"}},
      {"nodamping.toml",
       "[physical]\ninertia = \"2.2e-5 kg*m^2\"\nstiffness = \"22.234 N*m/rad\"\nstylus_length = \"50mm\"\n"
       "sensor_arm = \"26mm\"\ncontact_stiffness = \"574 N/m\"\n",
       {"damping", "required"}},
      {"missingfn.toml", "[modal]\ndamping_ratio = 0.02\n", {"modal.natural_frequency", "required"}},
      {"barefn.toml", "[modal]\nnatural_frequency = 160\ndamping_ratio = 0.02\n", {"modal.natural_frequency", "160", "units"}},
      {"barestring.toml", "[modal]\nnatural_frequency = \"160\"\ndamping_ratio = 0.02\n", {"natural_frequency", "bare number"}},
      {"badunit.toml", "[modal]\nnatural_frequency = \"160 furlong\"\ndamping_ratio = 0.02\n", {"natural_frequency", "furlong", "unit"}},
      {"nanfn.toml", "[modal]\nnatural_frequency = \"nan Hz\"\ndamping_ratio = 0.02\n", {"natural_frequency", "finite"}},
      {"zeroxi.toml", "[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0\n", {"damping ratio", "'0'", "must be > 0", "xi > 0"}},
      {"negxi.toml", "[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = -0.02\n", {"damping ratio", "-0.02", "must be > 0"}},
      {"zerofn.toml", "[modal]\nnatural_frequency = \"0Hz\"\ndamping_ratio = 0.02\n", {"natural_frequency", "'0 Hz'", "must be a frequency > 0"}},
      {"negfn.toml", "[modal]\nnatural_frequency = \"-160Hz\"\ndamping_ratio = 0.02\n", {"natural_frequency", "-160 Hz", "must be a frequency > 0"}},
      {"infxi.toml", "[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = inf\n", {"damping", "inf", "finite"}},
      {"noinertia.toml",
       "[physical]\ndamping_ratio = 0.02\nstiffness = \"22.234 N*m/rad\"\nstylus_length = \"50mm\"\n"
       "sensor_arm = \"26mm\"\ncontact_stiffness = \"574 N/m\"\n",
       {"physical.inertia", "required", "kg*m^2"}},
      {"noarm.toml",
       "[physical]\ninertia = \"2.2e-5 kg*m^2\"\ndamping_ratio = 0.02\nstiffness = \"22.234 N*m/rad\"\n"
       "stylus_length = \"50mm\"\ncontact_stiffness = \"574 N/m\"\n",
       {"physical.sensor_arm", "required"}},
      {"nocontact.toml",
       "[physical]\ninertia = \"2.2e-5 kg*m^2\"\ndamping_ratio = 0.02\nstiffness = \"22.234 N*m/rad\"\n"
       "stylus_length = \"50mm\"\nsensor_arm = \"26mm\"\n",
       {"physical.contact_stiffness", "required"}},
      {"negstylus.toml",
       "[physical]\ninertia = \"2.2e-5 kg*m^2\"\ndamping_ratio = 0.02\nstiffness = \"22.234 N*m/rad\"\n"
       "stylus_length = \"-50mm\"\nsensor_arm = \"26mm\"\ncontact_stiffness = \"574 N/m\"\n",
       {"stylus_length", "-50 mm", "must be a length > 0"}},
      {"barestiffness.toml",
       "[physical]\ninertia = \"2.2e-5 kg*m^2\"\ndamping_ratio = 0.02\nstiffness = \"22.234\"\n"
       "stylus_length = \"50mm\"\nsensor_arm = \"26mm\"\ncontact_stiffness = \"574 N/m\"\n",
       {"stiffness", "22.234", "bare number", "N*m/rad"}},
      {"negwn.toml", "[transfer_function]\nnumerator = [13.0]\ndenominator = [0.22, 8.9573, -222300.0]\n",
       {"denominator", "-222300", "same sign", "w_n^2 = a0/a2 > 0"}},
      {"firstorder.toml", "[transfer_function]\nnumerator = [13.0]\ndenominator = [0.0, 8.9573, 222300.0]\n",
       {"denominator", "a2 != 0", "second order"}},
      {"numbername.toml", "name = 5\n[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\n",
       {"name", "'5'", "must be a string"}},
      {"negxitf.toml", "[transfer_function]\nnumerator = [13.0]\ndenominator = [0.22, -8.9573, 222300.0]\n", {"denominator", "-8.9573"}},
      {"twotables.toml",
       "[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\n[transfer_function]\nnumerator = [13.0]\n"
       "denominator = [0.22, 8.9573, 222300.0]\n",
       {"exactly one"}},
      {"notables.toml", "name = \"x\"\n", {"exactly one"}},
      {"unknownkey.toml", "[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\nmass = \"1kg\"\n", {"mass", "not a known key"}},
      {"syntax.toml", "[modal\n", {"TOML"}},
  };
  for (const auto& b : bad) {
    const auto p = dir / b.name;
    scanbound::test::write_text(p, b.text);
    std::vector<std::string> frags = b.fragments;
    // file-level errors name the file; field-level ones name the field (modal.natural_frequency, ...)
    const std::string n = b.name;
    if (n == "twotables.toml" || n == "notables.toml" || n == "syntax.toml") frags.push_back(n);
    expect_bad_input("--probe " + quote(p) + " probe", frags);
  }
  fs::remove_all(dir);
}

TEST(CliProbeErrors, OutputPathsFailEarlyAndLeaveNoFile) {
  const auto dir = scanbound::test::temp_dir("cli-probe-out");
  // a folder that does not exist
  const auto missing = dir / "no-such-folder" / "p.toml";
  expect_bad_input("-o " + quote(missing) + " probe", {"-o", missing.string(), "does not exist"});
  EXPECT_FALSE(fs::exists(dir / "no-such-folder"));
  // the wrong extension for a probe file
  expect_bad_input("-o " + quote(dir / "p.csv") + " probe", {"-o", "p.csv", ".toml"});
  EXPECT_FALSE(fs::exists(dir / "p.csv"));
  // a directory
  expect_bad_input("-o " + quote(dir) + " probe", {"-o"});
  // a bad probe with a good output path: no file is written
  expect_bad_input("--probe nope -o " + quote(dir / "p.toml") + " probe", {"nope"});
  EXPECT_FALSE(fs::exists(dir / "p.toml"));
  // nothing else was left in the folder (no temporary files)
  EXPECT_TRUE(fs::is_empty(dir));
  // --plot with an unsupported extension or a missing folder
  expect_bad_input("--plot " + quote(dir / "fig.bmp") + " probe", {"--plot", "fig.bmp"});
  expect_bad_input("--plot " + quote(dir / "no-such-folder" / "fig.svg") + " probe", {"--plot", "does not exist"});
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(CliGlobal, UsageErrorsExitTwo) {
  expect_bad_input("", {});                          // a subcommand is required
  expect_bad_input("frobnicate", {});                // unknown subcommand (CLI11 says "A subcommand is required")
  expect_bad_input("probe --colour red", {"colour"});  // unknown option
  expect_bad_input("frobnicate", {"'frobnicate'", "not a command", "probe", "curve", "plan", "identify"});  // unknown command
  expect_bad_input("probe extra", {"extra", "not expected"});
  expect_bad_input("--probe", {"probe"});            // option without its value
  const auto h = run_cli("--help");
  EXPECT_EQ(h.exit_code, 0);
  for (const char* s : {"probe", "curve", "accel", "simulate", "--json", "--probe"}) EXPECT_NE(h.out.find(s), std::string::npos) << s;
}

// A write that fails part-way (a file-size limit, as a full disk would: EFBIG with SIGXFSZ ignored)
// leaves neither a half-written file nor a temporary one, and an existing file is kept as it was.
TEST(CliGlobal, WriteThatFailsPartWayLeavesNoFile) {
  const auto dir = scanbound::test::temp_dir("cli-write-fails");
  const auto script = dir / "run.sh";
  for (bool existing : {false, true}) {
    SCOPED_TRACE(existing ? "over an existing file" : "new file");
    const auto out = dir / "series.csv";
    if (existing) scanbound::test::write_text(out, "old\n");
    // the series of paper-arc at 10 mm/s is about 10 MB; the limit is 64 KiB
    scanbound::test::write_text(script, std::string("trap '' XFSZ\nulimit -f 64\n'") + SCANBOUND_CLI +
                                            "' simulate --surface paper-arc --motion uniform:velocity=10mm/s -o " +
                                            quote(out) + " 2>" + quote(dir / "err.txt") + "\n");
    const int status = std::system(("sh " + quote(script)).c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_NE(WEXITSTATUS(status), 0);
    std::ifstream e(dir / "err.txt");
    const std::string err((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
    EXPECT_NE(err.find(out.string()), std::string::npos) << err;
    EXPECT_NE(err.find("could not be written"), std::string::npos) << err;
    if (existing) {
      std::ifstream f(out);
      const std::string kept((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      EXPECT_EQ(kept, "old\n");
    } else {
      EXPECT_FALSE(fs::exists(out));
    }
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      EXPECT_TRUE(name == "run.sh" || name == "err.txt" || name == "series.csv") << "left behind: " << name;
    }
    fs::remove(out);
  }
  fs::remove_all(dir);
}

// ---- issue 9, item 8: the smaller things ----------------------------------------------------------

TEST(CliGlobal, VersionAndGlobalOptionsInEverySubcommandHelp) {
  const auto v = run_cli("--version");
  EXPECT_EQ(v.exit_code, 0) << v.err;
  EXPECT_TRUE(v.out.starts_with("scanbound 0.")) << v.out;
  for (const char* cmd : {"probe", "curve", "accel", "simulate", "plan", "spectrum", "identify", "paper", "report"}) {
    const auto h = run_cli(std::string(cmd) + " --help");
    EXPECT_EQ(h.exit_code, 0) << cmd;
    for (const char* opt : {"Global options", "--probe", "--json", "-o,--output", "--plot", "--keep-plot-script"})
      EXPECT_NE(h.out.find(opt), std::string::npos) << cmd << ": '" << opt << "' missing in\n" << h.out;
  }
}

TEST(CliGlobal, AMissingValueIsSaidToBeRequired) {
  for (const std::string args : {"curve --spacing 2mm", "accel --spacing 2mm --velocity 60mm/s --acceleration 1m/s^2",
                                  "spectrum --sweep --spacing 2mm --velocities 1mm/s:2mm/s"}) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find("--amplitude is required"), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.err.find("(missing)"), std::string::npos) << args << ": " << r.err;
  }
  const auto s = run_cli("simulate --surface bump:height=1um --length 1mm");
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_EQ(s.err.find("(missing)"), std::string::npos) << s.err;
  EXPECT_NE(s.err.find("is required"), std::string::npos) << s.err;
}

TEST(CliGlobal, CentimetresPerSecondWhereverCentimetres) {
  // The same curve with velocities in cm/s and in mm/s.
  const auto a = run_cli("curve --amplitude 40um --spacing 2cm --velocities 1cm/s:30cm/s --points 5 --json");
  const auto b = run_cli("curve --amplitude 40um --spacing 20mm --velocities 10mm/s:300mm/s --points 5 --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(parse_json(a).at("points"), parse_json(b).at("points"));
  const auto m = run_cli("simulate --surface paper-sine --length 4mm --motion accel:acceleration=20cm/s^2,velocity=3cm/s --json");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_NE(parse_json(m).at("motion").get<std::string>().find("200 mm/s^2 to 30 mm/s"), std::string::npos);
}

TEST(CliSimulate, ToleranceExceededExitsThreeWithinExitsZero) {
  const std::string base = "simulate --surface paper-sine --motion uniform:velocity=30mm/s --length 4mm";
  const auto over = run_cli(base + " --tolerance 10nm");
  EXPECT_EQ(over.exit_code, 3) << over.err;
  EXPECT_NE(over.out.find("EXCEEDED"), std::string::npos);  // the result is still printed
  const auto over_json = run_cli(base + " --tolerance 10nm --json");
  EXPECT_EQ(over_json.exit_code, 3);
  EXPECT_FALSE(parse_json(over_json).at("within_tolerance").get<bool>());
  const auto within = run_cli(base + " --tolerance 10um");
  EXPECT_EQ(within.exit_code, 0) << within.err;
  EXPECT_EQ(run_cli(base).exit_code, 0);
}

TEST(CliCurve, AllowableVelocityWithoutBoundReadsUnbounded) {
  const auto r = run_cli("curve --amplitude 0.1um --spacing 2mm --tolerance 5um --measure form");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("allowable velocity   unbounded"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("none  for"), std::string::npos) << r.out;
}

TEST(CliPlan, ReplayHintNamesOnlyFilesThatExist) {
  const auto dir = scanbound::test::temp_dir("cli-plan-hint");
  const auto plan = dir / "plan.csv";
  const std::string profile = scanbound::test::source_path("examples/data/profile-waviness.csv");
  const auto r = run_cli("--probe paper-eq10 plan --surface " + quote(profile) + " --tolerance 0.5um --no-baselines -o " +
                         quote(plan));
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  const auto at = r.out.find("replay: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string hint = r.out.substr(at, r.out.find('\n', at) - at);
  EXPECT_EQ(hint.find("FILTERED"), std::string::npos) << hint;
  EXPECT_NE(hint.find("--probe paper-eq10"), std::string::npos) << hint;
  // Every file the hint names exists: the surface as given and the plan just written.
  EXPECT_NE(hint.find("--surface " + profile), std::string::npos) << hint;
  EXPECT_NE(hint.find("plan:" + plan.string()), std::string::npos) << hint;
  EXPECT_TRUE(fs::exists(plan));
  // The filtered profile is named only when it was written.
  const auto filtered = dir / "filtered.csv";
  const auto f = run_cli("plan --surface " + quote(profile) + " --tolerance 0.5um --no-baselines -o " + quote(plan) +
                         " --filtered-output " + quote(filtered));
  EXPECT_TRUE(fs::exists(filtered));
  EXPECT_NE(f.out.find("filtered profile written to " + filtered.string()), std::string::npos) << f.out;
  fs::remove_all(dir);
}

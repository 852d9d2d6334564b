// CLI: every CSV that scanbound writes is read back by every command that takes a CSV (issue 9,
// items 6-8). Each written file parses (its header names every column with a unit); a command that
// finds the columns it needs uses them (checked against the run that wrote the file, or a closed
// form), and one that does not says which columns it needs and which the file has (exit 2), never
// misreads other columns as its own, never fails internally (exit 1).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "support.hpp"

using scanbound::test::quote;
using scanbound::test::run_cli;
using scanbound::test::run_json;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {


std::string first_data_line(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  while (std::getline(f, line))
    if (!line.starts_with("#")) return line;
  return {};
}

// The files, written once for the whole suite.
class CsvRoundTrip : public ::testing::Test {
 protected:
  static fs::path dir;
  static std::map<std::string, fs::path> files;  // writer -> file
  static json sim, plan;                        // the writers' own JSON results

  static void SetUpTestSuite() {
    dir = scanbound::test::temp_dir("csv-round-trip");
    auto f = [&](const std::string& name) { return files[name] = dir / (name + ".csv"); };
    auto must = [](const std::string& args, int code = 0) {
      const auto r = run_cli(args);
      if (code >= 0 && r.exit_code != code) ADD_FAILURE() << args << " exited " << r.exit_code << "\n" << r.err;
      return r;
    };
    sim = json::parse(must("simulate --surface paper-sine --motion uniform:velocity=30mm/s --length 10mm --json -o " +
                           quote(f("simulate")))
                          .out);
    must("curve --amplitude 40um --spacing 2mm --points 50 -o " + quote(f("curve")));
    must("accel --amplitude 40um --spacing 2mm --velocity 60mm/s --acceleration 200mm/s^2 -o " + quote(f("accel")));
    must("spectrum " + quote(files["simulate"]) + " -o " + quote(f("spectrum")));
    must("spectrum " + quote(files["simulate"]) + " --psd -o " + quote(f("spectrum-psd")));
    must("spectrum " + quote(files["simulate"]) + " --spectrogram -o " + quote(f("spectrum-spectrogram")));
    must("spectrum --sweep --amplitude 40um --spacing 2mm --velocities 10mm/s:100mm/s --points 3 -o " +
         quote(f("spectrum-sweep")));
    plan = json::parse(must("plan --surface sine:amplitude=2um,spacing=2mm,length=10mm --tolerance 0.1um --no-baselines "
                            "--json -o " + quote(f("plan")))
                           .out);
    must("plan --surface " + quote(scanbound::test::source_path("examples/data/profile-waviness.csv")) +
             " --tolerance 0.5um --no-baselines --filtered-output " + quote(f("plan-filtered")),
         -1 /* any */);
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }
};
fs::path CsvRoundTrip::dir;
std::map<std::string, fs::path> CsvRoundTrip::files;
json CsvRoundTrip::sim, CsvRoundTrip::plan;

TEST_F(CsvRoundTrip, EveryWrittenCsvIsReadByEveryCommandThatTakesOne) {
  ASSERT_EQ(files.size(), 9u);
  // Commands that take a CSV, with FILE in place of the file.
  const std::vector<std::string> readers = {
      "simulate --surface FILE --motion uniform:velocity=30mm/s --length 2mm",
      "simulate --surface paper-sine --motion plan:FILE",
      "simulate --surface paper-sine --motion log:FILE --length 1mm",
      "spectrum FILE",
      "identify FILE",
      "plan --surface FILE --tolerance 1um --no-baselines --length 2mm",
      "report --surface FILE -o " + quote(dir / "report.html"),
  };
  for (const auto& [writer, file] : files) {
    ASSERT_TRUE(fs::exists(file)) << writer;
    for (const auto& reader : readers) {
      std::string args = reader;
      args.replace(args.find("FILE"), 4, quote(file));
      SCOPED_TRACE(writer + " -> " + args);
      const auto r = run_cli(args);
      // Read (0), read with a status that is not ok (3), or refused with the columns named (2).
      EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2 || r.exit_code == 3) << r.exit_code << "\n" << r.err;
      for (const char* parse_failure : {"without a unit", "has no header", "is not a number", "cells; the header has",
                                        "twice", "internal error"})
        EXPECT_EQ(r.err.find(parse_failure), std::string::npos) << r.err;
      if (r.exit_code == 2) {
        EXPECT_NE(r.err.find(file.string()), std::string::npos) << "names the file: " << r.err;
      }
    }
  }
}

TEST_F(CsvRoundTrip, SimulateSeriesHasUnambiguousColumnsAndEachIsSelectable) {
  const auto& f = files["simulate"];
  EXPECT_EQ(first_data_line(f), "t_s,x_m,v_m_s,a_m_s2,z_true_m,z_indicated_m,e_m,e_local_m");
  // The dominant line of paper-sine at 30 mm/s is v/l = 15 Hz; z_indicated reads A|H| there.
  const double wn = std::sqrt(22.234 / 2.2e-5), xi = 0.02, w = 2 * std::numbers::pi * 15;
  const double r2 = (w / wn) * (w / wn), H = 1 / std::sqrt((1 - r2) * (1 - r2) + 4 * xi * xi * r2);
  const json zi = run_json("spectrum " + quote(f) + " --column z_indicated --json");
  EXPECT_NEAR(zi.at("dominant_frequency_hz").get<double>(), 15, 1e-3);
  EXPECT_NEAR(zi.at("dominant_amplitude_m").get<double>(), 40e-6 * H, 2e-3 * 40e-6);
  // With the unit suffix, and by default (z, else z_indicated): the same column.
  EXPECT_EQ(run_json("spectrum " + quote(f) + " --column z_indicated_m --json").at("dominant_amplitude_m"),
            zi.at("dominant_amplitude_m"));
  EXPECT_EQ(run_json("spectrum " + quote(f) + " --json").at("dominant_amplitude_m"), zi.at("dominant_amplitude_m"));
  // z_true: the surface itself, 40 um at 15 Hz.
  EXPECT_NEAR(run_json("spectrum " + quote(f) + " --column z_true --json").at("dominant_amplitude_m").get<double>(), 40e-6,
              2e-3 * 40e-6);
  // e and e_local are two columns: the deviation and its local estimate differ (the estimate has no ringing).
  const double e = run_json("spectrum " + quote(f) + " --column e --json").at("peaks")[1].at("frequency_hz").get<double>();
  const json el = run_json("spectrum " + quote(f) + " --column e_local --json");
  EXPECT_GT(e, 100);  // the deviation rings near f_n = 160 Hz
  for (const auto& pk : el.at("peaks")) EXPECT_LT(pk.at("frequency_hz").get<double>(), 100) << el.dump();
  EXPECT_EQ(run_json("spectrum " + quote(f) + " --column e_local_m --json").at("dominant_amplitude_m"),
            el.at("dominant_amplitude_m"));
  // A prefix is no name.
  const auto bad = run_cli("spectrum " + quote(f) + " --column z_ind");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("no column 'z_ind'"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("z_indicated_m"), std::string::npos) << bad.err;
}

TEST_F(CsvRoundTrip, SimulateSeriesReplaysAsSurfaceAsVelocityTableAndAsLog) {
  const auto& f = files["simulate"];
  const double dev = sim.at("max_abs_deviation_m").get<double>();
  // As a log (t, x): the motion was uniform, so the replay is the same scan.
  const json log = run_json("simulate --surface paper-sine --length 10mm --json --motion log:" + quote(f));
  EXPECT_NEAR(log.at("duration_s").get<double>(), sim.at("duration_s").get<double>(), 1e-12);
  EXPECT_NEAR(log.at("max_abs_deviation_m").get<double>(), dev, 1e-9 * dev);
  EXPECT_NE(log.at("motion").get<std::string>().find("logged motion"), std::string::npos);
  // As a velocity table (x, v): uniform 30 mm/s again.
  const json table = run_json("simulate --surface paper-sine --length 10mm --json --motion plan:" + quote(f));
  EXPECT_NEAR(table.at("max_abs_deviation_m").get<double>(), dev, 1e-9 * dev);
  // As a surface (x, z_true): the sine sampled every 1.9 um, linear between the samples.
  const json surf = run_json("simulate --json --motion uniform:velocity=30mm/s --surface " + quote(f));
  EXPECT_NEAR(surf.at("length_m").get<double>(), 10e-3, 1e-9);
  EXPECT_NEAR(surf.at("max_abs_deviation_m").get<double>(), dev, 1e-3 * dev);
}

TEST_F(CsvRoundTrip, PlanCsvRecordsWhatItWasMadeForAndReplays) {
  const auto& f = files["plan"];
  std::ifstream in(f);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* line : {"# probe = paper-table1\n", "# surface = sine:amplitude=2um,spacing=2mm,length=10mm\n",
                           "# length_m = 0.01\n", "# tolerance_m = 1e-07\n", "# measure = form\n",
                           "# max_velocity_m_s = 0.2\n", "# max_acceleration_m_s2 = 0.2\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << text.substr(0, 600);
  EXPECT_EQ(first_data_line(f), "x_m,t_s,v_m_s,a_m_s2,e_m");
  const std::string surface = " --surface sine:amplitude=2um,spacing=2mm,length=10mm";
  const json replay = run_json("simulate --json --motion plan:" + quote(f) + surface);
  EXPECT_NEAR(replay.at("duration_s").get<double>(), plan.at("scan_time_s").get<double>(), 1e-9);
  EXPECT_NEAR(replay.at("max_abs_deviation_m").get<double>(), plan.at("max_deviation_m").get<double>(), 1e-3 * 1e-7);
  EXPECT_FALSE(replay.contains("notes"));
  // As a log (t, x): a plan is sampled in x, so from rest its first time step (sqrt(2 dx / a)) is
  // far longer than the median: a log with such a step has lost samples, and is refused naming it.
  const auto log = run_cli("simulate --motion log:" + quote(f) + surface);
  EXPECT_EQ(log.exit_code, 2);
  for (const char* frag : {"data row 2", "leaves a gap", "times the median step"})
    EXPECT_NE(log.err.find(frag), std::string::npos) << frag << "\n" << log.err;
  // Another length: refused, naming the plan's length and surface.
  const auto longer = run_cli("simulate --motion plan:" + quote(f) + " --surface sine:amplitude=2um,spacing=2mm,length=12mm");
  EXPECT_EQ(longer.exit_code, 2);
  for (const char* frag : {"made for a length of 10 mm", "12 mm long", "sine:amplitude=2um,spacing=2mm,length=10mm"})
    EXPECT_NE(longer.err.find(frag), std::string::npos) << frag << "\n" << longer.err;
  // Another surface of the same length: replayed, with a note.
  const json other = run_json("simulate --json --motion plan:" + quote(f) + " --surface sine:amplitude=3um,spacing=2mm,length=10mm");
  ASSERT_TRUE(other.contains("notes"));
  EXPECT_NE(other.at("notes")[0].get<std::string>().find("made for surface sine:amplitude=2um"), std::string::npos);
}

TEST_F(CsvRoundTrip, FilteredProfileIsASurface) {
  const auto& f = files["plan-filtered"];
  ASSERT_TRUE(fs::exists(f));
  EXPECT_EQ(first_data_line(f), "x_m,z_m");
  const json s = run_json("simulate --json --motion uniform:velocity=5mm/s --surface " + quote(f));
  EXPECT_GT(s.at("samples").get<int>(), 10);
}

TEST_F(CsvRoundTrip, FilesWithoutTheNeededColumnsAreRefusedNamingThem) {
  // A plan as a surface: x but no z; with more than two columns nothing is guessed.
  const auto r = run_cli("simulate --motion uniform:velocity=1mm/s --surface " + quote(files["plan"]));
  EXPECT_EQ(r.exit_code, 2);
  for (const char* frag : {"x_m,t_s,v_m_s,a_m_s2,e_m", "no columns named x and z"})
    EXPECT_NE(r.err.find(frag), std::string::npos) << r.err;
  // A curve as a log: no t, no x.
  const auto c = run_cli("simulate --surface paper-sine --motion log:" + quote(files["curve"]));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("must have columns t and x"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("indicated_amplitude_m"), std::string::npos) << c.err;
}

}  // namespace

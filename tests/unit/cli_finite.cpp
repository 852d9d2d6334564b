// Issue 15 item 3 on the command line: no NaN ever passes as a result. A probe outside the model's
// range is exit 2 naming the key, the value and the range; a result of valid inputs that overflows is
// exit 2 naming the result and the flags; nothing is written or replaced in either case.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "support.hpp"

namespace fs = std::filesystem;
using scanbound::test::quote;
using scanbound::test::read_file;
using scanbound::test::run_cli;
using scanbound::test::write_text;

namespace {

// Runs ARGS with `-o OUT` where OUT already holds "old": exit 2, every fragment in the message, no
// output on stdout, OUT unchanged and no other file beside it.
void expect_refused_and_nothing_written(const std::string& name, const std::string& args, const std::string& ext,
                                        const std::vector<std::string>& fragments) {
  SCOPED_TRACE(name + ": " + args);
  const auto dir = scanbound::test::temp_dir("cli-finite-" + name);
  const fs::path out = dir / ("out" + ext);
  write_text(out, "old");
  const auto r = run_cli(args + " -o " + quote(out));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  for (const auto& f : fragments) EXPECT_NE(r.err.find(f), std::string::npos) << "'" << f << "' missing in: " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("ok"), std::string::npos) << r.out;
  EXPECT_EQ(read_file(out), "old");
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path() != out;
  EXPECT_EQ(files, 0u);
}

}  // namespace

// The three probe files: damping_ratio = 1e308 (it gave "ok: verified: max deviation 0 m"),
// f_n = 1e-300 Hz (curve printed -nan columns with exit 0), modal = 5 (accepted with f_n = 0 Hz and
// written back as a file scanbound rejects).
TEST(CliFinite, ProbesOutsideTheModelsRangeAreExit2AndWriteNothing) {
  const auto dir = scanbound::test::temp_dir("cli-finite-probes");
  const fs::path xi = dir / "xi.toml", fn = dir / "fn.toml", m5 = dir / "m5.toml";
  write_text(xi, "[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 1e308\n");
  write_text(fn, "[modal]\nnatural_frequency = \"1e-300Hz\"\ndamping_ratio = 0.02\n");
  write_text(m5, "modal = 5\n");
  expect_refused_and_nothing_written("xi-plan", "plan --probe " + quote(xi), ".csv",
                                     {"--probe", "damping ratio '1e+308'", "outside the model's range [1e-06, 1000]"});
  expect_refused_and_nothing_written("xi-probe", "probe --probe " + quote(xi), ".toml",
                                     {"damping ratio '1e+308'", "[1e-06, 1000]"});
  expect_refused_and_nothing_written("fn-curve", "curve --amplitude 40um --spacing 2mm --probe " + quote(fn), ".csv",
                                     {"--probe", "natural frequency f_n '1e-300 Hz'", "[0.001, 1e+07] Hz"});
  expect_refused_and_nothing_written("m5-probe", "probe --probe " + quote(m5), ".toml",
                                     {"modal '5'", "must be a table", "[modal]"});
  expect_refused_and_nothing_written("m5-simulate", "simulate --probe " + quote(m5), ".csv", {"modal '5'", "must be a table"});
}

// Valid inputs whose arithmetic overflows: a 1e307 m sine at a 1e-300 m spacing (|H| underflows, the
// form deviation is inf/inf) and a 1e200 m sine (its deviation's square overflows). Each result is
// named with the flags that gave it; --json prints nothing, -o writes nothing.
TEST(CliFinite, ResultsThatOverflowAreExit2NamingTheResultAndTheFlags) {
  expect_refused_and_nothing_written("curve", "curve --amplitude 1e307m --spacing 1e-300m", ".csv",
                                     {"CurvePoint.", "is not finite", "--amplitude", "--spacing"});
  expect_refused_and_nothing_written("curve-json", "curve --amplitude 1e307m --spacing 1e-300m --json", ".csv",
                                     {"CurvePoint.", "is not finite"});
  expect_refused_and_nothing_written("simulate",
                                     "simulate --surface sine:amplitude=1e200m,spacing=2mm --motion uniform:velocity=30mm/s --length 4mm",
                                     ".csv", {"SimulationResult.rms_deviation_m 'inf' is not finite", "sine"});
  const auto r = run_cli("curve --amplitude 1e307m --spacing 1e-300m");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
}

// The plan of the item 6 at the size of a test: --grid-points given and too coarse for the
// smooth paper-arc at 0.12 nm is no longer "a discontinuity ... at any speed" but says the surface is
// continuous and which grid resolves it (exit 3: the analysis ran).
TEST(CliFinite, CoarseGridOnASmoothSurfaceNamesTheGridNotAStep) {
  const auto r = run_cli("plan --surface paper-arc --tolerance 0.12nm --grid-points 2001 --no-baselines");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(r.out.find("steps by"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the surface is continuous at x = 60"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("give --grid-points >= "), std::string::npos) << r.out;
}

namespace {

// CSV text of a sine z = A sin(2 pi f t) sampled at fs, n samples: header "t_s,z_m".
std::string finite_sine_csv(double amplitude_m, double f_hz, double fs_hz, int n, const char* header = "t_s,z_m") {
  std::string s = std::string(header) + "\n";
  for (int j = 0; j < n; ++j)
    s += fmt::format("{},{:.9e}\n", j / fs_hz, amplitude_m * std::sin(2 * 3.141592653589793 * f_hz * j / fs_hz));
  return s;
}

}  // namespace

// Every command's result is checked where the library makes it (one require_finite per result type,
// finite.hpp): valid inputs whose arithmetic overflows are exit 2 naming the result's field, with
// nothing printed on stdout and no -o file written or replaced (an existing one is kept).
//  - spectrum: a 1e160 m sine; |X_k| ~ A n / 4 = 1.3e163 at its bin, |X_k|^2 overflows (the amplitude,
//    the Welch density and the spectrogram all square it);
//  - compare: heights of +-1e300 m; the mean of d is finite, d^2 = 1e600 overflows the RMS;
//  - compensate: a 1e200 m record; its periodogram (|Y_k|^2 ~ 1e400) overflows the noise floor;
//  - contact: a 1e307 m sine; A |H - 1| / delta0 (~1e311) overflows the steady force and the flight's gap;
//  - roundness: R_0 = 1e300 m at 1e300 rpm; the tangential velocity Omega R_0 = 1e299 x 1e300 overflows.
TEST(CliFinite, EachCommandRefusesAResultThatOverflowsAndWritesNothing) {
  const auto dir = scanbound::test::temp_dir("cli-finite-commands");
  const fs::path rec = dir / "rec.csv", big = dir / "big.csv", ref = dir / "ref.csv", cmp = dir / "cmp.csv",
                 probe = dir / "force.toml";
  write_text(rec, finite_sine_csv(1e160, 50, 1000, 512));
  std::string b = "x_mm,z_m\n", r = "x_mm,z_um\n";
  for (int j = 0; j < 64; ++j) {
    b += fmt::format("{},{}\n", 0.1 * j, j % 2 ? "1e300" : "-1e300");
    r += fmt::format("{},{:.6f}\n", 0.1 * j, std::sin(j / 3.0));
  }
  write_text(big, b);
  write_text(ref, r);
  write_text(cmp, finite_sine_csv(1e200, 30, 10000, 1024));
  write_text(probe,
             "measuring_force = \"0.1N\"\npreload_deflection = \"80um\"\n[modal]\nnatural_frequency = \"160Hz\"\n"
             "damping_ratio = 0.02\n");
  const std::vector<std::string> not_finite = {"is not finite", "overflowed"};
  auto with = [&](std::vector<std::string> v) {
    v.insert(v.end(), not_finite.begin(), not_finite.end());
    return v;
  };
  expect_refused_and_nothing_written("spectrum", "spectrum " + quote(rec), ".csv",
                                     with({"AmplitudeSpectrum.amplitude[", "512 samples", "1e+160"}));
  expect_refused_and_nothing_written("spectrum-json", "spectrum --json " + quote(rec), ".csv",
                                     with({"AmplitudeSpectrum."}));
  expect_refused_and_nothing_written("spectrum-psd", "spectrum --psd " + quote(rec), ".csv",
                                     with({"AmplitudeSpectrum."}));
  expect_refused_and_nothing_written(
      "spectrum-sweep", "spectrum --sweep --amplitude 1e200m --spacing 2mm --velocities 10mm/s:30mm/s --points 2",
      ".csv", with({"SimulationResult.rms_deviation_m"}));
  expect_refused_and_nothing_written("compare", "compare " + quote(big) + " " + quote(ref), ".csv",
                                     with({"DifferenceStats.rms_m 'inf'"}));
  expect_refused_and_nothing_written("compare-json", "compare --json --no-align " + quote(big) + " " + quote(ref),
                                     ".csv", with({"DifferenceStats.rms_m 'inf'"}));
  expect_refused_and_nothing_written("compensate", "compensate " + quote(cmp), ".csv",
                                     with({"CompensationResult.", "1024 samples"}));
  expect_refused_and_nothing_written(
      "contact", "contact --probe " + quote(probe) + " --amplitude 1e307m --spacing 2mm --velocity 30mm/s", ".csv",
      with({"ContactResult.", "sine, amplitude 1e+307 m"}));
  expect_refused_and_nothing_written(
      "roundness",
      "roundness --surface roundness:radius=1e300m,harmonics=2:1um --motion rotation:speed=1e300rpm "
      "--no-simulate",
      ".csv", with({"RoundnessResult.tangential_velocity_m_s 'inf'", "--motion"}));
  // sphere and accel simulate each path or acceleration: the simulation's own check refuses them.
  expect_refused_and_nothing_written("sphere", "sphere --velocity 1e200m/s --time-step 1ms", ".csv",
                                     with({"SimulationResult.rms_deviation_m", "sphere path"}));
  expect_refused_and_nothing_written("accel",
                                     "accel --amplitude 1e200m --spacing 2mm --velocity 60mm/s --acceleration 50mm/s^2",
                                     ".csv", with({"SimulationResult.rms_deviation_m"}));
}

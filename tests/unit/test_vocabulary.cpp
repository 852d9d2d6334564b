// One vocabulary (docs/design.md, "Errors and vocabulary"): the library names its own fields in errors
// ("SweepInput.velocities_m_s"), never a command-line flag; the command line names the flag. Each case
// here is a library error driven directly, then the same mistake made through the CLI. The plan and
// identify modules have their own cases in test_plan.cpp and test_identify.cpp; the static check
// scripts/check_layering.py (ctest Layering.*) holds that no library string names a flag at all.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "scanbound/analysis.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/error.hpp"
#include "scanbound/plot.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/signal.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/surface.hpp"
#include "support.hpp"

namespace sb = scanbound;
using scanbound::test::run_cli;

namespace {

// f() throws an InputError whose parameter is `field` and whose message holds no flag ("--").
void expect_field_error(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << field;
  } catch (const sb::InputError& e) {
    EXPECT_EQ(e.parameter(), field) << e.what();
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << "a flag in a library error: " << e.what();
  }
}

const sb::Probe probe = sb::builtin_probe("paper-table1");

}  // namespace

TEST(Vocabulary, LibraryErrorsNameFieldsNotFlags) {
  const std::vector<double> x(64, 0.0);
  std::vector<double> ramp(64);
  for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = std::sin(0.3 * static_cast<double>(i));
  expect_field_error([] { (void)sb::parse_measure("peak"); }, "measure");
  expect_field_error([] { (void)sb::parse_window("kaiser"); }, "window");
  expect_field_error([&] { sb::SpectrumOptions o; o.zero_padding = 0.5; (void)sb::amplitude_spectrum(ramp, 1e-3, o); },
                     "SpectrumOptions.zero_padding");
  expect_field_error([&] { sb::WelchOptions o; o.overlap = 1; (void)sb::welch_psd(ramp, 1e-3, o); }, "WelchOptions.overlap");
  expect_field_error([&] { sb::WelchOptions o; o.segment_length = 65; (void)sb::welch_psd(ramp, 1e-3, o); },
                     "WelchOptions.segment_length");
  expect_field_error([&] { sb::StftOptions o; o.overlap = -0.1; (void)sb::spectrogram(ramp, 1e-3, 0, o); }, "StftOptions.overlap");
  expect_field_error([&] { sb::StftOptions o; o.zero_padding = 0; (void)sb::spectrogram(ramp, 1e-3, 0, o); },
                     "StftOptions.zero_padding");

  const sb::Surface sine = sb::sine_surface(40e-6, 2e-3);
  const sb::Motion slow = sb::uniform_motion(0.03);
  expect_field_error([&] { sb::SimulationOptions o; o.length_m = NAN; (void)sb::simulate(probe, sine, slow, o); },
                     "SimulationOptions.length_m");
  expect_field_error([&] { sb::SimulationOptions o; o.length_m = 10e-3; o.time_step_s = -1; (void)sb::simulate(probe, sine, slow, o); },
                     "SimulationOptions.time_step_s");
  expect_field_error([&] { sb::SimulationOptions o; o.length_m = 10e-3; o.time_step_s = 1e-12; (void)sb::simulate(probe, sine, slow, o); },
                     "SimulationOptions.time_step_s");
  expect_field_error([&] { sb::SimulationOptions o; o.length_m = 10e-3; o.local_estimate = true; o.local_cutoff_m = NAN;
                           (void)sb::simulate(probe, sine, slow, o); },
                     "SimulationOptions.local_cutoff_m");
  expect_field_error([&] { (void)sb::simulate(probe, sb::tilt_surface(1e-3), slow, {}); }, "SimulationOptions.length_m");

  expect_field_error([] { sb::CurveInput in; in.amplitude_m = 0; (void)sb::velocity_amplitude_curve(probe, in); },
                     "CurveInput.amplitude_m");
  expect_field_error([] { sb::CurveInput in; in.velocity_max_m_s = 1e-3; (void)sb::velocity_amplitude_curve(probe, in); },
                     "CurveInput.velocity_max_m_s");
  expect_field_error([] { sb::CurveInput in; in.points = 1; (void)sb::velocity_amplitude_curve(probe, in); }, "CurveInput.points");
  expect_field_error([] { (void)sb::allowable_velocity(probe, sb::DeviationMeasure::form, 40e-6, 2e-3, 0); }, "tolerance_m");

  expect_field_error([] { sb::AccelInput in; in.first_peak = 3; in.last_peak = 2; (void)sb::acceleration_amplitude_curve(probe, in); },
                     "AccelInput.first_peak");
  expect_field_error([] { sb::AccelInput in; in.accelerations_m_s2 = {-1}; (void)sb::acceleration_amplitude_curve(probe, in); },
                     "AccelInput.accelerations_m_s2");
  expect_field_error([] { sb::SweepInput in; in.velocities_m_s = {0.01}; in.periods = 2; (void)sb::spectrum_sweep(probe, in); },
                     "SweepInput.periods");
  expect_field_error([] { sb::SweepInput in; (void)sb::spectrum_sweep(probe, in); }, "SweepInput.velocities_m_s");

  // A recording off its grid: the remedy names the option field.
  std::vector<double> t(64), z(64);
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = 1e-3 * static_cast<double>(i) + (i == 30 ? 3e-4 : 0.0), z[i] = ramp[i];
  try {
    (void)sb::make_uniform_signal(t, z);
    ADD_FAILURE() << "jitter accepted";
  } catch (const sb::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("SignalOptions.resample"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
  }
  // The figure layer names its argument.
  expect_field_error([] { sb::plot::check_plot_path("figure.txt"); }, "figure file");
}

TEST(Vocabulary, TheCommandLineNamesTheFlag) {
  auto expect_flag = [](const std::string& args, const std::vector<std::string>& words) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    for (const auto& w : words) EXPECT_NE(r.err.find(w), std::string::npos) << args << ": '" << w << "' missing in " << r.err;
    EXPECT_EQ(r.err.find("Options."), std::string::npos) << args << ": a library field in a CLI error: " << r.err;
    EXPECT_EQ(r.err.find("Input."), std::string::npos) << args << ": a library field in a CLI error: " << r.err;
  };
  // Errors that only the library can find (the CLI checks nothing of them itself).
  expect_flag("simulate --surface paper-sine --length 10mm --time-step 0.001ns",
              {"--time-step '0.001ns'", "use a larger --time-step or a shorter --length"});
  expect_flag("accel --amplitude 40um --spacing 2mm --velocity 30mm/s --acceleration 50mm/s^2 --peaks 1,9 --length 10mm",
              {"--peaks '9'", "beyond the scan"});
  // A 1 Hz probe with xi = 1e-4: its start transient would need 2e8 samples at 200 mm/s.
  const auto dir = scanbound::test::temp_dir("vocabulary");
  scanbound::test::write_text(dir / "slow.toml", "name = \"slow\"\n[modal]\nnatural_frequency = \"1Hz\"\ndamping_ratio = 1e-4\n");
  expect_flag("spectrum --sweep --probe " + (dir / "slow.toml").string() +
                  " --amplitude 40um --spacing 2mm --velocities 100mm/s:200mm/s --points 2",
              {"--velocities '100 mm/s'", "samples"});
  expect_flag("simulate --plot figure.txt", {"--plot 'figure.txt'"});
  expect_flag("curve --amplitude 40um --spacing 2mm --measure peak", {"measure 'peak'", "amplitude, form or form-lag"});
  std::filesystem::remove_all(dir);
}

// The figures of issue 14's stylus lift-off (`contact --plot`, `contact --amplitudes ... --plot`) and
// bounds under model uncertainty (`curve --coverage --plot`, `simulate --coverage --plot`). Each figure
// is written, and the numbers in its labels are checked against independent values:
//   - the lift-off velocity and the steady-state minimum force: |H(jw) - 1| from complex arithmetic here,
//     the lift-off velocity by bisection on it (as cli_compensate.cpp's reference);
//   - the allowable velocity, nominal and under the bound: for the amplitude measure A(|H| - 1) = tol,
//     |H| = 1 + tol/A, u = (w/w_n)^2 the smaller root of u^2 - (2 - 4 xi^2) u + 1 - 1/|H|^2 = 0,
//     v = l f_n sqrt(u); under the bound the model of the box that crosses first is the corner
//     (f_lo, xi_lo) (|H| falls with xi, v scales with f_n: docs/bounds.md);
//   - the simulation's bound: the worst corner written as a probe file of its own and simulated alone.
// And no figure is left when the run fails.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <regex>
#include <string>

#include "support.hpp"

namespace {
using namespace scanbound::test;
namespace fs = std::filesystem;

std::string contact_probe() { return quote(source_path("examples/data/probe-contact.toml")); }
// examples/data/probe-modal.toml: 144 Hz +- 0.5 Hz, xi = 0.0225 +- 0.001: at k = 2 the box is
// [143, 145] Hz x [0.0205, 0.0245].
std::string modal_probe() { return quote(source_path("examples/data/probe-modal.toml")); }

constexpr double two_pi = 2 * std::numbers::pi;

std::complex<double> H(double fn_hz, double xi, double w) {
  const double wn = two_pi * fn_hz;
  const std::complex<double> s(0, w);
  return wn * wn / (s * s + 2 * xi * wn * s + wn * wn);
}

// The lift-off velocity: |H(jw) - 1| = d0/A by bisection on [0, w_n] (|H - 1| rises there for xi = 0.02
// and A > d0; for A < d0 the first crossing is below the peak near w_n, found on [0, 1.2 w_n] after a scan).
double reference_liftoff(double fn_hz, double xi, double A, double l, double d0) {
  auto f = [&](double w) { return std::abs(H(fn_hz, xi, w) - 1.0) - d0 / A; };
  const double wn = two_pi * fn_hz;
  double hi = 0;
  for (int i = 1; i <= 12000 && hi == 0; ++i)
    if (f(1.2 * wn * i / 12000) > 0) hi = 1.2 * wn * i / 12000;
  if (hi == 0) return NAN;
  double lo = hi - 1.2 * wn / 12000;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi) * l / two_pi;
}

// The allowable velocity of the amplitude measure (closed form above).
double reference_allowable(double fn_hz, double xi, double A, double l, double tol) {
  const double h = 1 + tol / A, b = 2 - 4 * xi * xi;
  const double u = (b - std::sqrt(b * b - 4 * (1 - 1 / (h * h)))) / 2;
  return l * fn_hz * std::sqrt(u);
}

double label_number(const std::string& svg, const std::string& pattern, int group = 1) {
  std::smatch m;
  if (!std::regex_search(svg, m, std::regex(pattern))) {
    ADD_FAILURE() << "no label matches " << pattern;
    return NAN;
  }
  return std::stod(m[group].str());
}

std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST(CliFigures, ContactFigureMarksTheForceF0AndTheFlights) {
  const auto dir = temp_dir("cli-fig-contact");
  // 1. In contact at 100 mm/s on the 40 um / 2 mm sine: F0 = 0.1 N (the probe file), the steady-state
  //    minimum F0 (1 - A|H - 1|/d0) (closed form here), and the scan's minimum, which includes the
  //    start-up transient, at or below it (the 40 mm scan reaches the steady state).
  const auto fig = dir / "in-contact.svg";
  const std::string args = "contact --amplitude 40um --spacing 2mm --velocity 100mm/s --length 40mm --probe " + contact_probe();
  const auto j = run_json(args + " --json --plot " + quote(fig));
  ASSERT_EQ(j["status"], "in_contact");
  EXPECT_EQ(j["plot_file"], fig.string());
  const std::string svg = read_file(fig);
  for (const char* t : {"contact force F [mN]", "position x [mm]", "F = 0: contact lost", "surface z_true", "stylus z_indicated",
                        "the tip stays on the surface"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
  EXPECT_EQ(svg.find("free flight"), std::string::npos);
  EXPECT_NEAR(label_number(svg, R"(F0 = ([0-9.]+) mN)"), 100, 1e-9);
  const double steady = 0.1 * (1 - 40e-6 * std::abs(H(160, 0.02, two_pi * 0.1 / 2e-3) - 1.0) / 20e-6);
  EXPECT_NEAR(label_number(svg, R"(steady state F_min = ([0-9.]+) mN \(closed form\))"), steady * 1e3, 6e-4 * steady * 1e3);
  const double min_label = label_number(svg, R"(min F = ([0-9.]+) mN at x = [0-9.]+ mm)");  // 4 digits
  EXPECT_LE(min_label, steady * 1e3 * (1 + 1e-3));
  EXPECT_NEAR(min_label, j["min_contact_force_n"].get<double>() * 1e3, 6e-4 * min_label);
  EXPECT_NEAR(label_number(svg, R"(min F = [0-9.]+ mN at x = ([0-9.]+) mm)"), j["min_force_position_m"].get<double>() * 1e3,
              1e-4 * 40);

  // 2. Lifted off at 250 mm/s (above the closed-form lift-off velocity): exit 3, and still the figure,
  //    with the flights shaded and the first lift-off marked where the JSON has it.
  const double vl = reference_liftoff(160, 0.02, 40e-6, 2e-3, 20e-6);
  ASSERT_LT(vl, 0.25);
  const auto off = dir / "lifted.svg";
  const auto k = run_json("contact --amplitude 40um --spacing 2mm --velocity 250mm/s --probe " + contact_probe() + " --json --plot " +
                              quote(off),
                          3);
  ASSERT_EQ(k["status"], "lifted_off");
  const std::string s2 = read_file(off);
  EXPECT_NE(s2.find("free flight"), std::string::npos);
  EXPECT_EQ(label_number(s2, R"(lifted off, ([0-9]+) free flight)"), static_cast<double>(k["flights"].size()));
  EXPECT_NEAR(label_number(s2, R"(first lift-off at x = ([0-9.]+) mm)"), k["flights"][0]["start_position_m"].get<double>() * 1e3,
              1e-4 * 20);
  // The steady state at 250 mm/s needs a pulling force: its closed-form line is below zero.
  const double steady_off = 0.1 * (1 - 40e-6 * std::abs(H(160, 0.02, two_pi * 0.25 / 2e-3) - 1.0) / 20e-6);
  ASSERT_LT(steady_off, 0);
  EXPECT_NEAR(label_number(s2, R"(steady state F_min = (-[0-9.]+) mN)"), steady_off * 1e3, 5e-4 * std::fabs(steady_off) * 1e3);
  EXPECT_EQ(entries(dir), 2u) << "the two figures only: no temporary file";
}

TEST(CliFigures, LiftoffSweepPutsTheSimulatedPointsOnTheClosedForm) {
  const auto dir = temp_dir("cli-fig-sweep");
  const auto fig = dir / "sweep.svg";
  const auto csv = dir / "sweep.csv";
  // F0 = 0.1 N, d0 = 20 um: below A = d0 the tip lifts off only near resonance, above it below resonance.
  const auto j = run_json("contact --spacing 2mm --amplitudes 8um:80um --points 4 --probe " + contact_probe() + " --json -o " +
                          quote(csv) + " --plot " + quote(fig));
  ASSERT_EQ(j["liftoff_sweep"].size(), 4u);
  for (const auto& pt : j["liftoff_sweep"]) {
    const double A = pt["surface_amplitude_m"].get<double>();
    const double ref = reference_liftoff(160, 0.02, A, 2e-3, 20e-6);
    EXPECT_EQ(pt["liftoff_status"], "ok") << A;
    EXPECT_NEAR(pt["liftoff_velocity_m_s"].get<double>(), ref, 1e-9 * ref) << A;
    EXPECT_EQ(pt["simulated_status"], "ok") << A;
    EXPECT_NEAR(pt["simulated_liftoff_velocity_m_s"].get<double>(), ref, 1e-3 * ref) << A;
  }
  EXPECT_NEAR(j["liftoff_sweep"][0]["surface_amplitude_m"].get<double>(), 8e-6, 1e-15);
  EXPECT_NEAR(j["liftoff_sweep"][3]["surface_amplitude_m"].get<double>(), 80e-6, 1e-15);
  const std::string svg = read_file(fig);
  for (const char* t : {"sine amplitude A [µm]", "lift-off velocity v_lift [mm/s]", "closed form: A |H(j 2π v/l) - 1| = δ0",
                        "simulated steady state (4 points"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
  EXPECT_NEAR(label_number(svg, R"(A = δ0 = ([0-9.]+) µm)"), 20, 1e-9);
  const double ref80 = reference_liftoff(160, 0.02, 80e-6, 2e-3, 20e-6) * 1e3;
  EXPECT_NEAR(label_number(svg, R"(at A = 80 µm: v_lift = ([0-9.]+) mm/s closed form)"), ref80, 1e-5 * ref80);
  EXPECT_NEAR(label_number(svg, R"(closed form, ([0-9.]+) mm/s simulated)"), ref80, 1e-3 * ref80);
  EXPECT_LT(label_number(svg, R"(largest difference ([0-9.e-]+) %)"), 0.1);
  const std::string table = read_file(csv);
  EXPECT_NE(table.find("surface_amplitude_m,liftoff_velocity_m_s,simulated_liftoff_velocity_m_s\n"), std::string::npos) << table;
}

TEST(CliFigures, CurveCoverageFigureMarksTheBoundAndBothAllowableVelocities) {
  const auto dir = temp_dir("cli-fig-curve");
  const auto fig = dir / "curve.svg";
  const auto j = run_json("--probe " + modal_probe() +
                          " curve --peak-to-valley 80um --spacing 2mm --tolerance 1um --coverage 2 --json --plot " + quote(fig));
  const std::string svg = read_file(fig);
  for (const char* t : {"worst case over the box (k = 2)", "nominal and the worst case over the box", "tolerance 1 µm",
                        "|amplitude deviation| [µm]", "stage I"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
  const std::string box = R"(f_n in \[([0-9.]+), ([0-9.]+)\] Hz, ξ in \[([0-9.]+), ([0-9.]+)\] \(coverage k = 2\))";
  EXPECT_NEAR(label_number(svg, box, 1), 143, 1e-9);
  EXPECT_NEAR(label_number(svg, box, 2), 145, 1e-9);
  EXPECT_NEAR(label_number(svg, box, 3), 0.0205, 1e-9);
  EXPECT_NEAR(label_number(svg, box, 4), 0.0245, 1e-9);
  const double nominal = reference_allowable(144, 0.0225, 40e-6, 2e-3, 1e-6) * 1e3;
  const double robust = reference_allowable(143, 0.0205, 40e-6, 2e-3, 1e-6) * 1e3;
  ASSERT_LT(robust, nominal);
  EXPECT_NEAR(label_number(svg, R"(allowable ([0-9.]+) mm/s)"), nominal, 6e-4 * nominal);  // 4 digits
  EXPECT_NEAR(label_number(svg, R"(allowable under the bound ([0-9.]+) mm/s)"), robust, 6e-4 * robust);
  EXPECT_NEAR(j["allowable_velocity_bound_m_s"].get<double>() * 1e3, robust, 1e-5 * robust);
  EXPECT_EQ(entries(dir), 1u);
}

TEST(CliFigures, SimulateCoverageFigureShowsTheBoundAndTheWorstModel) {
  const auto dir = temp_dir("cli-fig-simulate");
  const auto fig = dir / "sim.svg";
  const std::string scan = " simulate --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=150mm/s --length 6mm";
  const auto j = run_json("--probe " + modal_probe() + scan + " --coverage 2 --tolerance 50um --json --plot " + quote(fig));
  const std::string svg = read_file(fig);
  for (const char* t : {"true profile z_true", "deviation e [µm]", "tolerance ±50 µm", "(a corner)"}) EXPECT_NE(svg.find(t), std::string::npos) << t;
  // Far below resonance the worst model is the corner of lowest f_n (docs/bounds.md): simulated alone,
  // as a probe file of its own at the same time step, its max |e| is the bound the figure states.
  EXPECT_NEAR(label_number(svg, R"(worst model f_n = ([0-9.]+) Hz)"), 143, 1e-9);
  const auto corner = dir / "corner.toml";
  write_text(corner, "name = \"corner\"\n[modal]\nnatural_frequency = \"143Hz\"\ndamping_ratio = " +
                         std::to_string(j["deviation_bound_model"]["damping_ratio"].get<double>()) + "\n");
  const auto c = run_json("--probe " + quote(corner) + scan + " --time-step " +
                          std::to_string(j["time_step_s"].get<double>() * 1e6) + "us --json");
  const double worst_um = c["max_abs_deviation_m"].get<double>() * 1e6;
  EXPECT_NEAR(label_number(svg, R"(bound ±([0-9.]+) µm)"), worst_um, 1e-3 * worst_um);
  EXPECT_NEAR(label_number(svg, R"(bound over the box max \|e\| ≤ ([0-9.]+) µm)"), worst_um, 1e-3 * worst_um);
  const double nominal_um = j["max_abs_deviation_m"].get<double>() * 1e6;
  EXPECT_LT(nominal_um, worst_um);
  EXPECT_NEAR(label_number(svg, R"(nominal max \|e\| = ([0-9.]+) µm)"), nominal_um, 1e-3 * nominal_um);
  fs::remove(corner);
  EXPECT_EQ(entries(dir), 1u);
}

TEST(CliFigures, NoFigureWhenTheRunFails) {
  const auto dir = temp_dir("cli-fig-fail");
  const auto fig = quote(dir / "f.svg");
  struct Case {
    std::string args, flag;
  };
  const std::string cp = " --probe " + contact_probe();
  for (const Case& c : {Case{"contact --amplitude 40um --spacing 2 --velocity 100mm/s" + cp, "--spacing"},
                        Case{"contact --spacing 2mm --amplitudes 8um:80um --velocity 100mm/s" + cp, "--velocity"},
                        Case{"contact --spacing 2mm --amplitudes 8um" + cp, "--amplitudes"},
                        Case{"contact --spacing 2mm --amplitudes 0um:80um" + cp, "--amplitudes"},
                        Case{"contact --amplitude 40um --spacing 2mm --velocity 100mm/s --probe paper-prototype", "measuring_force"},
                        Case{"--probe " + modal_probe() + " curve --amplitude 40um --spacing 2mm --coverage abc", "--coverage"},
                        Case{"curve --amplitude 40um --spacing 2mm --coverage 2", "--probe"},
                        Case{"--probe " + modal_probe() + " simulate --coverage 0", "--coverage"}}) {
    const auto r = run_cli(c.args + " --plot " + fig);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(fs::is_empty(dir)) << c.args;
  }
  // A bad figure path fails before the simulation.
  const auto r = run_cli("contact --amplitude 40um --spacing 2mm --velocity 100mm/s" + cp + " --plot " + quote(dir / "f.jpg"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(".svg, .png or .pdf"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  // gnuplot warns: the command fails (exit 1) and no figure is left.
  const auto bin = temp_dir("cli-fig-fail-gnuplot");
  const auto fake = bin / "gnuplot-warns";
  write_text(fake, "#!/bin/sh\ngnuplot \"$@\"\necho 'warning: injected' >&2\n");
  fs::permissions(fake, fs::perms::owner_all);
  ::setenv("SCANBOUND_GNUPLOT", fake.c_str(), 1);
  const auto w = run_cli("contact --amplitude 40um --spacing 2mm --velocity 100mm/s --length 4mm" + cp + " --plot " + fig);
  const auto w2 = run_cli("--probe " + modal_probe() + " curve --amplitude 40um --spacing 2mm --coverage 2 --points 50 --plot " + fig);
  ::unsetenv("SCANBOUND_GNUPLOT");
  EXPECT_EQ(w.exit_code, 1) << w.err;
  EXPECT_NE(w.err.find("warning: injected"), std::string::npos) << w.err;
  EXPECT_EQ(w2.exit_code, 1) << w2.err;
  EXPECT_TRUE(fs::is_empty(dir));
}

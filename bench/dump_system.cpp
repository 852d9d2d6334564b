// Helper for bench/compare_scipy.py: writes the exactly discretised system, the input and
// scanbound's output, and times scanbound on the same job in-process (best of --reps, wall clock by
// std::chrono::steady_clock and process CPU time by CLOCK_PROCESS_CPUTIME_ID).
//
//   dump_system --out DIR [--samples 1000000,10000000] [--reps 5]
//
// For the largest N it writes DIR/input.f64 (u_k, N little-endian doubles; smaller runs use its
// first samples) and DIR/output_<N>.f64 (z_m,k from filter_foh on the first N samples), and prints
// one JSON object: the probe, dt, phi/gamma0/gamma1 of discretize_foh and per N the best times
// (wall *_s and CPU *_cpu_s) of
//   filter_s    filter_foh(sys, u) on the precomputed input (allocates its output, as lfilter does)
//   simulate_s  simulate() of the same scan with keep_series = false, end to end: the positions
//               x(t_k) and heights z(x_k) evaluated in blocks, the recurrence and the summary
//               (max |e|, its position, rms e; also written, for compare_scipy's agreement check)
// Input: u_k = A sin(2 pi v t_k / l + phase), t_k = k dt, A = 40 um, l = 2 mm, v = 30 mm/s,
// phase = 0.5 rad (so that u_0 != 0 and the initial equilibrium matters), dt = 10 us, probe
// paper-table1 (the same as bench_engine).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <time.h>

#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"

namespace {

using namespace scanbound;

constexpr double kAmplitude = 40e-6;  // [m]
constexpr double kSpacing = 2e-3;     // [m]
constexpr double kVelocity = 30e-3;   // [m/s]
constexpr double kPhase = 0.5;        // [rad]
constexpr double kTimeStep = 10e-6;   // [s]

void write_f64(const std::string& path, const std::vector<double>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
  if (!f) throw std::runtime_error("cannot write " + path);
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Times {
  double wall_s = std::numeric_limits<double>::infinity();  // best wall-clock time [s]
  double cpu_s = std::numeric_limits<double>::infinity();   // best process CPU time [s]
};

template <class F>
Times best_time(int reps, F&& f) {
  Times best;
  for (int i = 0; i < reps; ++i) {
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best.wall_s = std::min(best.wall_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    best.cpu_s = std::min(best.cpu_s, cpu_seconds() - c0);
  }
  return best;
}

int usage() {
  std::cerr << "usage: dump_system --out DIR [--samples N1,N2,...] [--reps R]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir;
  std::vector<std::size_t> sizes = {1'000'000, 10'000'000};
  int reps = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage();
    const std::string v = argv[++i];
    if (a == "--out") {
      out_dir = v;
    } else if (a == "--samples") {
      sizes.clear();
      std::stringstream ss(v);
      for (std::string item; std::getline(ss, item, ',');) sizes.push_back(std::stoull(item));
    } else if (a == "--reps") {
      reps = std::stoi(v);
    } else {
      return usage();
    }
  }
  if (out_dir.empty() || sizes.empty() || reps < 1) return usage();
  std::sort(sizes.begin(), sizes.end());

  try {
    const Probe p = builtin_probe("paper-table1");
    const DiscreteSystem sys = discretize_foh(p, kTimeStep);
    const std::size_t n_max = sizes.back();
    std::vector<double> u(n_max);
    const double w = 2 * std::numbers::pi * kVelocity / kSpacing;
    for (std::size_t k = 0; k < n_max; ++k)
      u[k] = kAmplitude * std::sin(w * kTimeStep * static_cast<double>(k) + kPhase);
    write_f64(out_dir + "/input.f64", u);

    nlohmann::json j;
    j["probe"] = p.name;
    j["natural_frequency_rad_s"] = p.natural_frequency_rad_s;
    j["damping_ratio"] = p.damping_ratio;
    j["time_step_s"] = sys.time_step_s;
    j["phi"] = {{sys.phi(0, 0), sys.phi(0, 1)}, {sys.phi(1, 0), sys.phi(1, 1)}};
    j["gamma0"] = {sys.gamma0(0), sys.gamma0(1)};
    j["gamma1"] = {sys.gamma1(0), sys.gamma1(1)};
    j["input"] = {{"amplitude_m", kAmplitude}, {"spacing_m", kSpacing}, {"velocity_m_s", kVelocity},
                  {"phase_rad", kPhase}, {"file", "input.f64"}, {"samples", n_max}};
    j["reps"] = reps;

    const Surface surf = sine_surface(kAmplitude, kSpacing, kPhase);
    const Motion motion = uniform_motion(kVelocity);
    for (std::size_t n : sizes) {
      const std::span<const double> in(u.data(), n);
      std::vector<double> y;
      const Times t_filter = best_time(reps, [&] { y = filter_foh(sys, in); });
      write_f64(out_dir + "/output_" + std::to_string(n) + ".f64", y);

      SimulationOptions opt;
      opt.time_step_s = kTimeStep;
      opt.length_m = kVelocity * kTimeStep * static_cast<double>(n - 1);
      opt.keep_series = false;
      SimulationResult r;
      const Times t_sim = best_time(reps, [&] { r = simulate(p, surf, motion, opt); });

      j["runs"].push_back({{"samples", n},
                           {"output_file", "output_" + std::to_string(n) + ".f64"},
                           {"filter_s", t_filter.wall_s},
                           {"filter_cpu_s", t_filter.cpu_s},
                           {"simulate_s", t_sim.wall_s},
                           {"simulate_cpu_s", t_sim.cpu_s},
                           {"simulate_samples", r.samples},
                           {"simulate_max_abs_deviation_m", r.max_abs_deviation_m},
                           {"simulate_max_abs_deviation_position_m", r.max_abs_deviation_position_m},
                           {"simulate_rms_deviation_m", r.rms_deviation_m}});
    }
    std::cout << j.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "dump_system: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

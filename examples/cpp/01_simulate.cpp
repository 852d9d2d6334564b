// 01: simulate what a probe indicates when it scans a sine at a uniform velocity.
// The paper's Table 1 probe (160 Hz, xi = 0.02) scans z = A sin(2 pi x / l), A = 40 um, l = 2 mm,
// at 100 mm/s (50 Hz excitation). After the start transient the deviation e = z_m - z settles to the
// steady-state form deviation A |H(j w) - 1| (docs/design.md), which tests/unit/test_examples.cpp
// checks against that closed form.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <scanbound/scanbound.hpp>

int main() {
  using namespace scanbound;
  const Probe probe = builtin_probe("paper-table1");
  const double amplitude_m = 40e-6, spacing_m = 2e-3, velocity_m_s = 0.1;
  const Surface surface = sine_surface(amplitude_m, spacing_m, 0, 0.4);  // 400 mm: 200 periods
  const Motion motion = uniform_motion(velocity_m_s);
  SimulationOptions opt;
  opt.time_step_s = 2e-6;  // 1/10000 of the excitation period: hold error ~4e-7 of the amplitude
  const SimulationResult r = simulate(probe, surface, motion, opt);

  // The steady state: the last 50 periods (the transient, time constant 1/(xi w_n) = 50 ms, is gone
  // after 4 s).
  const double t_from = r.duration_s - 50 * spacing_m / velocity_m_s;
  double steady = 0;
  for (std::size_t i = 0; i < r.series.t.size(); ++i)
    if (r.series.t[i] >= t_from) steady = std::max(steady, std::abs(r.series.e[i]));
  std::printf("probe = %s\n", probe.name.c_str());
  std::printf("samples = %zu\n", r.samples);
  std::printf("max_abs_deviation_m = %.9e\n", r.max_abs_deviation_m);
  std::printf("steady_form_deviation_m = %.9e\n", steady);
  return 0;
}

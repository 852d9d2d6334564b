// spectrum_sweep keeps only the analysed part of each point's scan (z_m and e from the skipped
// transient on, through SimulationOptions::on_block, in buffers reused from point to point; session
// 10, issue 11 target 4). Its points must be those of the code it replaced, which kept the whole
// series and analysed its tail: each point is recomputed here that way (simulate with keep_series,
// the last `samples` samples of z_m and e, amplitude_spectrum) and compared to the bit, on one and two
// threads. The steady amplitude of the dominant bin is also held near the closed form A|H| (the
// spectrum tests check it closely; here only as a sanity bound on the recomputation itself).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "scanbound/analysis.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/surface.hpp"

using namespace scanbound;

namespace {

// The point as the session-9 sweep computed it, from the kept series.
SweepPoint kept_series_point(const Probe& p, const SweepInput& in, const SweepPoint& pt) {
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  const double slow = xi < 1 ? xi * wn : wn * (xi - std::sqrt(xi * xi - 1));
  const double dt = pt.time_step_s;
  const auto skip = static_cast<std::size_t>(in.skip_transient ? std::ceil(7 / slow / dt) : 0.0);
  const std::size_t window = static_cast<std::size_t>(in.periods) * pt.steps_per_period;
  SimulationOptions so;
  so.time_step_s = dt;
  so.duration_s = dt * static_cast<double>(skip + window - 1);
  const SimulationResult sim = simulate(p, sine_surface(in.amplitude_m, in.spacing_m), uniform_motion(pt.velocity_m_s), so);
  const auto& S = sim.series;
  const std::size_t n0 = std::min(skip, S.z_m.size() - 1);
  SpectrumOptions o;
  o.window = in.window;
  const auto sz = amplitude_spectrum(std::span<const double>(S.z_m).subspan(n0), sim.time_step_s, o);
  const auto se = amplitude_spectrum(std::span<const double>(S.e).subspan(n0), sim.time_step_s, o);
  SweepPoint r = pt;
  r.dominant_frequency_hz = sz.dominant.frequency_hz;
  r.dominant_amplitude_m = sz.dominant.amplitude;
  r.deviation_dominant_frequency_hz = se.dominant.frequency_hz;
  r.deviation_dominant_amplitude_m = se.dominant.amplitude;
  r.samples = S.z_m.size() - n0;
  r.analysed_duration_s = static_cast<double>(r.samples) * sim.time_step_s;
  return r;
}

void expect_points_equal(const SweepPoint& a, const SweepPoint& b, const std::string& what) {
  EXPECT_EQ(a.dominant_frequency_hz, b.dominant_frequency_hz) << what;
  EXPECT_EQ(a.dominant_amplitude_m, b.dominant_amplitude_m) << what;
  EXPECT_EQ(a.deviation_dominant_frequency_hz, b.deviation_dominant_frequency_hz) << what;
  EXPECT_EQ(a.deviation_dominant_amplitude_m, b.deviation_dominant_amplitude_m) << what;
  EXPECT_EQ(a.samples, b.samples) << what;
  EXPECT_EQ(a.analysed_duration_s, b.analysed_duration_s) << what;
}

}  // namespace

TEST(SweepBuffers, SpectrumSweepPointsAreTheKeptSeriesOnesToTheBit) {
  const Probe p = builtin_probe("paper-table1");
  for (bool skip : {true, false}) {
    SweepInput in;
    in.skip_transient = skip;
    in.periods = skip ? 32 : 8;
    // slow (long scans, many blocks) to fast (a short window after a long skipped transient)
    in.velocities_m_s = {0.004, 0.02, 0.0731, 0.15, 0.3201, 0.6};
    for (unsigned threads : {1u, 2u}) {
      in.threads = threads;
      const SweepResult r = spectrum_sweep(p, in);
      ASSERT_EQ(r.points.size(), in.velocities_m_s.size());
      for (std::size_t i = 0; i < r.points.size(); ++i) {
        const SweepPoint& pt = r.points[i];
        const std::string what = "skip " + std::to_string(skip) + " threads " + std::to_string(threads) + " v " +
                                 std::to_string(pt.velocity_m_s);
        expect_points_equal(pt, kept_series_point(p, in, pt), what);
        // the recomputation itself analyses the steady response: |dominant| near A|H| (window and
        // interpolation errors are well under 1 %)
        const double steady = in.amplitude_m * std::abs(frequency_response(p, 2 * std::numbers::pi * pt.excitation_frequency_hz));
        if (skip) EXPECT_NEAR(pt.dominant_amplitude_m, steady, 0.01 * steady) << what;
      }
    }
  }
}

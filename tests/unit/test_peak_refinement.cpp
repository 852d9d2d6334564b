// period_peaks (analysis.hpp): the sampled maximum of each period refined by the parabola through
// it and its two neighbours, checked against a series that is an exact parabola around each peak,
// so the refined position, height and velocity are known in closed form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "scanbound/analysis.hpp"

using namespace scanbound;

namespace {

// Samples x_j = j h of a series whose indicated height in period k is the parabola
//   z_m(x) = H_k - K (x - x*_k)^2,   x*_k = (k - 1/2) l + d_k h,
// with the period's middle on a sample and |d_k| < 1/2, so the sampled maximum is the sample
// nearest x*_k. The three samples around it lie on the parabola, whose vertex is (x*_k, H_k): with
// y_-, y_0, y_+ at x_0 - h, x_0, x_0 + h and x* = x_0 + d h,
//   y_- - y_+ = -4 K h^2 d,  y_- - 2 y_0 + y_+ = -2 K h^2,
// so an exact refinement gives delta = d and y_max = H. v is linear in x: v(x*) = v_0 + g x*.
struct Parabolas {
  SimulationResult r;
  std::vector<double> x_peak, height;
  double h = 0, K = 0, v0 = 0, g = 0;
};

Parabolas parabolas(double l, int per_period, const std::vector<double>& d) {
  Parabolas p;
  p.h = l / per_period;
  p.K = 4e-6 / (p.h * p.h);  // the parabola falls 4 um one sample from its vertex
  p.v0 = 0.02;
  p.g = 3.0;  // [1/s]
  const int periods = static_cast<int>(d.size());
  for (int k = 1; k <= periods; ++k) {
    p.x_peak.push_back((k - 0.5) * l + d[static_cast<std::size_t>(k - 1)] * p.h);
    p.height.push_back(40e-6 + 1e-6 * k);
  }
  auto& S = p.r.series;
  for (int j = 0; j <= periods * per_period; ++j) {
    const double x = j * p.h;
    const auto k = static_cast<std::size_t>(std::min(periods - 1, static_cast<int>(std::floor(x / l))));
    S.x.push_back(x);
    S.t.push_back(x / p.v0);
    S.v.push_back(p.v0 + p.g * x);
    S.a.push_back(0);
    S.z.push_back(0);
    S.z_m.push_back(p.height[k] - p.K * (x - p.x_peak[k]) * (x - p.x_peak[k]));
    S.e.push_back(S.z_m.back());
  }
  return p;
}

}  // namespace

// Offsets on both sides of the sampled maximum, near the half-way point and near zero: a refinement
// off by a factor (the vertex at delta/2: position off by d h / 2 = 0.2 h at d = 0.4, height off by
// K h^2 d^2 / 4 = 0.16 um) misses by 10^5 times the tolerance asserted here.
TEST(PeakRefinement, PositionHeightAndVelocityAreTheParabolasVertex) {
  const double l = 2e-3;
  const std::vector<double> d = {0.4, -0.4, 0.25, -0.1, 0.03, -0.49, 0.0};
  const Parabolas p = parabolas(l, 40, d);
  const auto peaks = period_peaks(p.r, l);
  ASSERT_EQ(peaks.size(), d.size());
  for (std::size_t k = 0; k < d.size(); ++k) {
    SCOPED_TRACE("period " + std::to_string(k + 1) + ", d = " + std::to_string(d[k]));
    EXPECT_EQ(peaks[k].index, static_cast<int>(k + 1));
    EXPECT_NEAR(peaks[k].position_m, p.x_peak[k], 1e-6 * p.h);
    EXPECT_NEAR(peaks[k].indicated_height_m, p.height[k], 1e-6 * p.K * p.h * p.h * 0.01);
    EXPECT_NEAR(peaks[k].velocity_m_s, p.v0 + p.g * p.x_peak[k], 1e-6 * p.g * p.h);
    // The refinement moved the peak where the vertex lies off the sample.
    if (std::abs(d[k]) > 0.01) {
      EXPECT_GT(std::abs(peaks[k].position_m - std::round(p.x_peak[k] / p.h) * p.h), 0.5 * std::abs(d[k]) * p.h);
      EXPECT_GT(peaks[k].indicated_height_m - (p.height[k] - p.K * d[k] * d[k] * p.h * p.h), 0.5 * p.K * d[k] * d[k] * p.h * p.h);
    }
  }
}

#include "scanbound/local_model.hpp"

namespace scanbound {

LocalModel local_model(const Probe& p, DeviationMeasure m) {
  const double wn = p.natural_frequency_rad_s, xi = p.damping_ratio;
  // form_lag: e^{s tau} H = (1 + tau s + tau^2 s^2/2)(1 - tau s + (tau^2 - 1/w_n^2) s^2) + O(s^3)
  //                     = 1 + (tau^2/2 - 1/w_n^2) s^2 + O(s^3),  tau^2/2 = 2 xi^2/w_n^2
  if (m == DeviationMeasure::form_lag) return {0.0, (1 - 2 * xi * xi) / (wn * wn)};
  return {group_delay(p), (1 - 4 * xi * xi) / (wn * wn)};
}

double local_deviation(const Probe& p, DeviationMeasure m, double slope, double curv, double v, double a) {
  const LocalModel lm = local_model(p, m);
  const double zdot = slope * v;                    // dz/dt
  const double zddot = curv * v * v + slope * a;    // d2z/dt2
  return -lm.tau_s * zdot - lm.k_s2 * zddot;
}

}  // namespace scanbound

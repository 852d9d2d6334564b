#pragma once
// The probe of paper-table1 with another natural frequency and damping ratio: the probes the stepped
// simulation is tested over (test_step_at_samples.cpp, test_cruise_steps.cpp).
#include <numbers>

#include "scanbound/probe.hpp"

namespace scanbound::test {

inline Probe probe_with(double fn_hz, double xi) {
  Probe p = builtin_probe("paper-table1");
  p.natural_frequency_rad_s = 2 * std::numbers::pi * fn_hz;
  p.damping_ratio = xi;
  return p;
}

}  // namespace scanbound::test

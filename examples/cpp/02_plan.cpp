// 02: plan the fastest scan of the paper's arc (a 200 um raised-cosine bump over 30 mm between two
// 30 mm flats) within a 0.08 um form deviation, at 200 mm/s and 200 mm/s^2, and compare it with the
// fastest constant velocity. tests/unit/test_examples.cpp replays the printed plan independently.
#include <cstdio>

#include <scanbound/scanbound.hpp>

int main() {
  using namespace scanbound;
  const Probe probe = builtin_probe("paper-table1");
  const Surface surface = parse_surface_spec("paper-arc");
  PlanInput in;
  in.tolerance_m = 0.08e-6;
  in.max_velocity_m_s = 0.2;
  in.max_acceleration_m_s2 = 0.2;
  const PlanResult plan = plan_scan(probe, surface, in);
  if (plan.status != PlanStatus::ok) {
    std::printf("status = %s: %s\n", to_string(plan.status), plan.message.c_str());
    return 3;
  }
  std::printf("status = %s\n", to_string(plan.status));
  std::printf("scan_time_s = %.6f\n", plan.scan_time_s);
  std::printf("max_deviation_m = %.6e\n", plan.max_deviation_m);
  if (plan.constant_velocity)
    std::printf("constant_velocity_scan_time_s = %.6f\n", plan.constant_velocity->scan_time_s);
  // The plan as a velocity table v(x): the motion a controller would follow.
  std::printf("knots = %zu\n", plan.x_m.size());
  for (std::size_t i = 0; i < plan.x_m.size(); i += plan.x_m.size() / 20 + 1)
    std::printf("knot x_m = %.6f v_m_s = %.6f\n", plan.x_m[i], plan.v_m_s[i]);
  return 0;
}

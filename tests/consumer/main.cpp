// Plans the default scan (the paper's arc with the paper's Table 1 probe, default limits and
// tolerance) through the installed or embedded library, and checks what a plan promises: status ok,
// the verified deviation within the tolerance, and a scan no slower than the fastest constant velocity.
#include <cstdio>

#include <scanbound/scanbound.hpp>

int main() {
  const scanbound::Probe probe = scanbound::builtin_probe("paper-table1");
  const scanbound::Surface surface = scanbound::parse_surface_spec("paper-arc");
  const scanbound::PlanInput input;  // the defaults
  const scanbound::PlanResult plan = scanbound::plan_scan(probe, surface, input);
  std::printf("scanbound %s: plan %s, %.4g s, max deviation %.4g m (tolerance %.4g m)\n", scanbound::version_string,
              scanbound::to_string(plan.status), plan.scan_time_s, plan.max_deviation_m, plan.tolerance_m);
  const bool ok = plan.status == scanbound::PlanStatus::ok && plan.max_deviation_m <= plan.tolerance_m &&
                  plan.constant_velocity && plan.scan_time_s <= plan.constant_velocity->scan_time_s;
  return ok ? 0 : 1;
}

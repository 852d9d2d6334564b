"""10: roundness (roundness.hpp): a part with 15 undulations per revolution turned at 4 rev/s under the probe;
the indicated RONt against the true one, in the steady state and simulated with the run-up, and the
fastest speed for a 50 nm RONt error."""
import numpy as np

import scanbound as sb

probe = sb.probe_from_modal(160, 0.02)
part = sb.harmonic_profile(10e-3, [sb.Harmonic(15, 1e-6), sb.Harmonic(2, 2e-6)])
omega = 2 * np.pi * 4.0
r = sb.analyse_roundness(probe, part, speed_rad_s=omega, acceleration_rad_s2=50.0, filter_upr=50)
true, indicated = r
print(f"ront_true_m = {true.ront_used_m():.9e}")
print(f"ront_indicated_m = {indicated.ront_used_m():.9e}")
print(f"ront_simulated_m = {r.simulated.ront_used_m():.9e}")
print(f"dynamic_error_m = {r.dynamic_error_m:.9e}")
plan = sb.plan_closed_profile(probe, part, tolerance_m=50e-9, max_speed_rad_s=100.0, filter_upr=50)
print(f"plan_status = {plan.status.name}")
print(f"plan_speed_rad_s = {plan.speed_rad_s:.9e}")
print(f"plan_dynamic_error_m = {plan.dynamic_error_m:.9e}")

"""07: the fastest scan of the paper's 40 um sine within a 1 um form deviation, verified by the exact
simulation, and the same plan replayed through simulate."""
import scanbound as sb

probe = sb.builtin_probe("paper-table1")
surface = sb.parse_surface_spec("paper-sine")
plan = sb.plan_scan(probe, surface, tolerance_m=1e-6, max_velocity_m_s=0.2, max_acceleration_m_s2=0.2)
x, v = plan
print(f"status = {plan.status.name}")
print(f"scan_time_s = {plan.scan_time_s:.9g}")
print(f"max_deviation_m = {plan.max_deviation_m:.9e}")
if plan.constant_velocity is not None:
    print(f"constant_velocity_scan_time_s = {plan.constant_velocity.scan_time_s:.9g}")
replay = sb.simulate(probe, surface, plan.motion())
print(f"replayed_max_abs_deviation_m = {replay.max_abs_deviation_m:.9e}")
print(f"knots = {x.size}, top_speed_m_s = {v.max():.6g}")

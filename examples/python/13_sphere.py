"""13: the ISO 10360-5 scanning test on a 25 mm sphere with lobing, predicted (sphere.hpp): form range T and
size error at 100 mm/s, and the fastest test whose T stays within a 1 um MPE."""
import scanbound as sb

probe = sb.builtin_probe("paper-table1")
test = sb.SphereTestInput(velocity_m_s=0.1, acceleration_m_s2=2.0,
                          lobing=[sb.LobingHarmonic(3, 0.2e-6), sb.LobingHarmonic(5, 0.1e-6, 0.7)])
r = sb.sphere_test(probe, test)
T, size_error = r
print(f"form_range_m = {T:.6e}")
print(f"size_error_m = {size_error:.6e}")
print(f"inertial_offset_m = {r.inertial_offset_m:.9e}")
print(f"time_s = {r.time_s:.6e}")
plan = sb.plan_sphere_test(probe, test, mpe_m=1e-6, max_velocity_m_s=0.5, grid_points=6, bisection_steps=6)
print(f"plan_status = {plan.status.name}, binding = {plan.binding}")
print(f"plan_velocity_m_s = {plan.velocity_m_s:.6e}, plan_form_range_m = {plan.test.form_range_m:.6e}")

"""11: dynamic compensation (compensate.hpp): the indicated record of a fast scan, with sensor noise, turned
back into the true profile by the regularised inverse of H (wiener) and by the RTS smoother (rts)."""
import numpy as np

import scanbound as sb

probe = sb.builtin_probe("paper-table1")
surface = sb.sine_surface(10e-6, 2e-3) + sb.sine_surface(2e-6, 0.6e-3)
sim = sb.simulate(probe, surface, sb.uniform_motion(0.15), length_m=40e-3, time_step_s=5e-5)
y = sim.z_m + np.random.default_rng(3).normal(0, 10e-9, sim.samples)
print(f"uncompensated_max_abs_m = {np.max(np.abs(y - sim.z)):.6e}")
for method in ("wiener", "rts"):
    r = sb.compensate(probe, sim.t, y, method=method)
    e = r.edge_samples
    print(f"{method}: status = {r.status.name}, max_abs_error_m = {np.max(np.abs(r.z_m - sim.z)[e:-e]):.6e}, "
          f"max_abs_band_m = {r.max_abs_band_m:.6e}")

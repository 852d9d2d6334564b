"""03: the velocity-amplitude curve of a 40 um, 2 mm sine and the allowable velocity for a 1 um tolerance
(paper Fig. 3-4): the first velocity at which A (|H| - 1) reaches the tolerance."""
import numpy as np

import scanbound as sb

probe = sb.builtin_probe("paper-table1")
curve = sb.velocity_amplitude_curve(probe, amplitude_m=40e-6, spacing_m=2e-3, tolerance_m=1e-6)
v, amplitude = curve
a = curve.allowable
print(f"points = {len(curve)}")
print(f"allowable_status = {a.status.name}")
print(f"allowable_velocity_m_s = {a.velocity_m_s:.9e}")
print(f"resonance_velocity_m_s = {curve.resonance_velocity_m_s:.9e}")
print(f"peak_amplitude_m = {np.max(amplitude):.9e}")
for s in curve.stages:
    stage, lo, hi = s
    print(f"stage {stage}: {lo * 1e3:.4g} to {hi * 1e3:.4g} mm/s")

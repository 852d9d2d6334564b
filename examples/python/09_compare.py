"""09: a measured scan compared with its model (compare.hpp): the scan is the model shifted by 0.3 mm,
inclined and noisy; compare_scans aligns it, removes the line and gives the statistics of the difference."""
import numpy as np

import scanbound as sb

model = sb.sine_surface(20e-6, 2e-3) + sb.sine_surface(3e-6, 0.5e-3)
x = np.linspace(0, 40e-3, 4001)
noise = np.random.default_rng(7).normal(0, 50e-9, x.size)
measured = model.heights(x - 0.3e-3) + 2e-5 * x + noise
r = sb.compare_scans((x, measured), model, max_shift_m=1e-3, remove_line=True)
print(f"shift_m = {r.shift_m:.6e}")
print(f"line_slope = {r.line_slope:.6e}")
print(f"rms_m = {r.stats.rms_m:.6e}")
print(f"p95_m = {r.stats.p95_m:.6e}")
print(f"noise_rms_m = {np.std(noise):.6e}")

"""08: a simulated scan written as an X3P file (ISO 25178-72) and read back as a profile, with a missing
point bridged (gaps): what an instrument's export looks like to the rest of the library.
Usage: 08_x3p.py [OUTPUT_DIR]"""
import os
import sys
import tempfile

import numpy as np

import scanbound as sb

out_dir = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp()
probe = sb.builtin_probe("paper-table1")
r = sb.simulate(probe, sb.sine_surface(40e-6, 2e-3), sb.uniform_motion(0.1), length_m=10e-3, time_step_s=1e-4)
x, z_m = r.x.copy(), r.z_m.copy()
z_m[40] = np.nan  # an invalid point, as an instrument marks it
path = os.path.join(out_dir, "scan.x3p")
sb.write_x3p_profile(path, x, z_m, comment="simulated with scanbound")
f = sb.read_x3p(path)
print(f"feature = {f.feature.name}, points = {f.size_x}, missing_points = {f.missing_points}")
loaded = sb.load_x3p_profile(path, fill="linear")
print(f"bridged_points = {loaded.gaps.bridged_points}")
print(f"max_abs_readback_error_m = {np.nanmax(np.abs(f.z_m - z_m)):.3e}")
print(f"bridged_value_m = {loaded.z[40]:.9e}")
print(f"neighbour_mean_m = {(z_m[39] + z_m[41]) / 2:.9e}")

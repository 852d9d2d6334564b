"""02: simulate what the paper's Table 1 probe indicates for a 40 um sine of 2 mm spacing scanned at
100 mm/s; after the transient the deviation settles to the closed form A |H(j w) - 1|. With matplotlib
(Debian's python3-matplotlib) it writes simulate.png (to the folder given as the first argument, else
the current one)."""
import os
import sys

import numpy as np

import scanbound as sb

probe = sb.builtin_probe("paper-table1")
A, l, v = 40e-6, 2e-3, 0.1
# 150 mm (75 periods, 1.5 s): the transient (time constant 1/(xi w_n) = 50 ms) is gone (e^-20) in the last 25.
# dt = 10 us: the hold error (w dt)^2/12 is 1e-6 of the amplitude.
r = sb.simulate(probe, sb.sine_surface(A, l, length_m=0.15), sb.uniform_motion(v), time_step_s=1e-5)
t, z_m = r  # like python-control: t, y = response
steady = np.max(np.abs(r.e[t >= r.duration_s - 25 * l / v]))  # the last 25 periods (from t = 1 s)
closed_form = sb.steady_deviation(probe, "form", A, 2 * np.pi * v / l)
print(f"samples = {r.samples}")
print(f"max_abs_deviation_m = {r.max_abs_deviation_m:.9e}")
print(f"steady_form_deviation_m = {steady:.9e}")
print(f"closed_form_deviation_m = {closed_form:.9e}")

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no figure")
    sys.exit(0)
out = os.path.join(sys.argv[1] if len(sys.argv) > 1 else ".", "simulate.png")
keep = t <= 0.1
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(t[keep] * 1e3, r.e[keep] * 1e6, lw=0.8)
ax.axhline(closed_form * 1e6, color="k", ls="--", lw=0.8, label="steady A|H - 1|")
ax.set_xlabel("t [ms]")
ax.set_ylabel("e = z_m - z [um]")
ax.legend()
fig.tight_layout()
fig.savefig(out, dpi=100)
print(f"figure = {out}")

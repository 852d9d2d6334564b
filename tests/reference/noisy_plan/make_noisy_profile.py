#!/usr/bin/python3
"""Writes noisy_profile.csv: a short version of bench/cli_speed.py's write_profile, the 1e6-sample
benchmark of issue 11 target 5 (2 um / 2.5 mm and 0.5 um / 0.8 mm sines and 50 nm of Gaussian noise,
sampled every 1 um), over 12 mm (12001 samples), with its own seed. The planner plans on the mean
line and verifies against these raw samples: the noise is the part of the deviation no speed removes.
tests/unit/test_plan_noisy_rounds.cpp plans it. Run: /usr/bin/python3 make_noisy_profile.py."""
import numpy as np

n = 12001
rng = np.random.default_rng(9)
x = np.arange(n) * 1e-3  # mm
z = 2.0 * np.sin(2 * np.pi * x / 2.5) + 0.5 * np.sin(2 * np.pi * x / 0.8 + 1) + 0.05 * rng.standard_normal(n)
with open("noisy_profile.csv", "w") as f:
    f.write("x_mm,z_um\n")
    np.savetxt(f, np.column_stack([x, z]), fmt="%.6f,%.5f")

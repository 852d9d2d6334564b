#!/usr/bin/env python3
"""Sampled profiles for `scanbound plan` (regenerate with: /usr/bin/python3 examples/data/make_profiles.py).

profile-waviness.csv: 40 um semi-amplitude waviness at 4 mm plus 8 um at 1.1 mm, 20 mm long, sampled
  every 2 um, with 20 nm white noise (seed 1): plan it with the default ISO cutoff (0.25 mm).
profile-step.csv: a 20 um step at x = 4 mm on a flat 8 mm profile, sampled every 5 um: with
  --cutoff none the plan is infeasible at the step; with the default cutoff it is smoothed.
"""
import numpy as np
from pathlib import Path

here = Path(__file__).resolve().parent
rng = np.random.default_rng(1)
x = np.arange(0, 20.0 + 1e-9, 0.002)  # mm
z = 40 * np.sin(2 * np.pi * x / 4.0) + 8 * np.sin(2 * np.pi * x / 1.1 + 1.0) + rng.normal(0, 0.02, x.size)  # um
np.savetxt(here / "profile-waviness.csv", np.column_stack([x, z]), delimiter=",", header="x_mm,z_um", comments="", fmt="%.6f")
x = np.arange(0, 8.0 + 1e-9, 0.005)
z = np.where(x >= 4.0, 20.0, 0.0)
np.savetxt(here / "profile-step.csv", np.column_stack([x, z]), delimiter=",", header="x_mm,z_um", comments="", fmt="%.6f")

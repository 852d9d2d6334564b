#!/usr/bin/python3
"""Reference for the least-squares circle and RONt of a closed profile (tests/unit/test_roundness.cpp).

Writes roundness_profile.csv: a measured-like closed profile (theta_deg, r_um) at 720 random,
non-uniform angles over one revolution: a circle of radius 10 mm whose centre is (3 um, -2 um) from
the rotation axis (the exact polar equation of the offset circle), plus 1 um at 2 UPR, 0.4 um at
7 UPR (phase 1 rad), 0.1 um at 40 UPR, and 20 nm of Gaussian noise.

Writes roundness_lsc.csv, one row per method, computed here independently with numpy:
  method 1: the linearised (limacon) least-squares fit r_i = R + a cos(theta_i) + b sin(theta_i), by
            numpy.linalg.lstsq on the N x 3 design matrix; RONt = peak-to-valley of the residuals;
  method 2: the direct linear least-squares circle on the Cartesian points (x_i, y_i) =
            r_i (cos theta_i, sin theta_i): x^2 + y^2 = 2 a x + 2 b y + c (Kasa), R = sqrt(c + a^2 + b^2);
            RONt = peak-to-valley of the radial distances |p_i - (a, b)| - R.
The two circles agree to O(e^2 / R) with e the eccentricity (here e = 3.6 um, e^2/R = 1.3 nm).
"""
import numpy as np

rng = np.random.default_rng(12181)
n = 720
theta = np.sort(rng.uniform(0.0, 2 * np.pi, n))
R0, cx, cy = 10e-3, 3e-6, -2e-6
e, phi = np.hypot(cx, cy), np.arctan2(cy, cx)
r = e * np.cos(theta - phi) + np.sqrt(R0**2 - (e * np.sin(theta - phi))**2)
r += 1e-6 * np.cos(2 * theta) + 0.4e-6 * np.cos(7 * theta + 1.0) + 0.1e-6 * np.cos(40 * theta)
r += 20e-9 * rng.standard_normal(n)

with open("roundness_profile.csv", "w") as f:
    f.write("# made by roundness_lsc.py (see its docstring)\n")
    f.write("theta_deg,r_um\n")
    for t, v in zip(np.degrees(theta), r * 1e6):
        f.write(f"{t:.17g},{v:.17g}\n")

# Read back what was written (the test reads the same decimal text).
data = np.loadtxt("roundness_profile.csv", delimiter=",", skiprows=2)
theta, r = np.radians(data[:, 0]), data[:, 1] * 1e-6

A = np.column_stack([np.ones_like(theta), np.cos(theta), np.sin(theta)])
(R1, a1, b1), *_ = np.linalg.lstsq(A, r, rcond=None)
ront1 = np.ptp(r - A @ np.array([R1, a1, b1]))

x, y = r * np.cos(theta), r * np.sin(theta)
B = np.column_stack([2 * x, 2 * y, np.ones_like(x)])
(a2, b2, c2), *_ = np.linalg.lstsq(B, x**2 + y**2, rcond=None)
R2 = np.sqrt(c2 + a2**2 + b2**2)
ront2 = np.ptp(np.hypot(x - a2, y - b2) - R2)

with open("roundness_lsc.csv", "w") as f:
    f.write("# made by roundness_lsc.py: 1 = limacon lstsq, 2 = Cartesian (Kasa) lstsq\n")
    f.write("method_1,centre_x_m,centre_y_m,radius_m,ront_m\n")
    for m, (a, b, R, q) in enumerate([(a1, b1, R1, ront1), (a2, b2, R2, ront2)], start=1):
        f.write(f"{m},{a:.17g},{b:.17g},{R:.17g},{q:.17g}\n")
print(f"limacon: a={a1:.6e} b={b1:.6e} R={R1:.9e} RONt={ront1:.6e}")
print(f"kasa:    a={a2:.6e} b={b2:.6e} R={R2:.9e} RONt={ront2:.6e}")

#!/usr/bin/python3
"""Independent prediction of the ISO 10360-5 sphere test (docs/sphere.md) for test_sphere.cpp.

Writes sphere_test.csv: for each case, the form range T and the size error of the least-squares sphere
through the points the probe indicates on the four paths. Nothing of the engine is used:

- the paths (equator, parallel 8 mm above, two meridian half circles over the pole) as 3-D circles;
- the form error delta_r(u) = sum A_k Re[e^{i phi_k} (u_x + i u_y)^k] evaluated at the points;
- the inertial input: u_in(t) = g v(t)^2 / (R w_n^2), v(t) = min(a t, v) (run-up) or v;
- the probe H(s) = w_n^2/(s^2 + 2 xi w_n s + w_n^2) through scipy.signal.lsim (linear interpolation of
  the input between samples) from the equilibrium state [u(0), 0], on its own time grid (T_n/400);
- the sphere |p - c| = r fitted by numpy least squares on the algebraic form x^2+y^2+z^2 = 2 c.p + d;
- T = max - min of |p - c| over all points; size error = 2 r - D.

Run: /usr/bin/python3 tests/reference/sphere_test.py  (writes tests/reference/sphere_test.csv)
"""
import math
import pathlib

import numpy as np
from scipy import signal

R = 12.5e-3
CASES = [
    # name, f_n [Hz], xi, v [m/s], a [m/s^2] or None, lobing [(k, A, phase)]
    ("table1_100mm_s_runup", 160.0, 0.02, 0.100, 2.0, [(3, 0.2e-6, 0.0), (5, 0.1e-6, 0.7)]),
    ("table1_300mm_s_uniform", 160.0, 0.02, 0.300, None, [(3, 0.2e-6, 0.0), (5, 0.1e-6, 0.7)]),
    ("slow40hz_150mm_s_runup", 40.0, 0.1, 0.150, 5.0, [(2, 0.5e-6, 0.3), (7, 0.05e-6, 0.0)]),
    ("table1_100mm_s_perfect", 160.0, 0.02, 0.100, None, []),
]
PATHS = [  # e1, e2, h, span
    ((1, 0, 0), (0, 1, 0), 0.0, 2 * math.pi),
    ((1, 0, 0), (0, 1, 0), 8e-3, 2 * math.pi),
    ((1, 0, 0), (0, 0, 1), 0.0, math.pi),
    ((0, 1, 0), (0, 0, 1), 0.0, math.pi),
]


def form_error(u, lobing):
    w = u[:, 0] + 1j * u[:, 1]
    out = np.zeros(len(u))
    for k, A, ph in lobing:
        out += A * np.real(np.exp(1j * ph) * w ** k)
    return out


def path_points(fn, xi, v, a, lobing, e1, e2, h, span):
    wn = 2 * math.pi * fn
    e1, e2 = np.array(e1, float), np.array(e2, float)
    n = np.cross(e1, e2)
    rho = math.sqrt(R * R - h * h)
    s_run = v * v / (2 * a) if a else 0.0
    t_run = v / a if a else 0.0
    t_end = t_run + rho * span / v
    dt = (2 * math.pi / wn) / 400
    t = np.linspace(0.0, t_end, int(math.ceil(t_end / dt)) + 1)
    if a:
        x = np.where(t < t_run, 0.5 * a * t * t, s_run + v * (t - t_run))
        vel = np.minimum(a * t, v)
    else:
        x = v * t
        vel = np.full_like(t, v)
    theta = (x - s_run) / rho
    pts = h * n[None, :] + rho * (np.cos(theta)[:, None] * e1[None, :] + np.sin(theta)[:, None] * e2[None, :])
    u = pts / R
    z = form_error(u, lobing) + vel ** 2 / (R * wn * wn)
    sys = signal.StateSpace([[0, 1], [-wn * wn, -2 * xi * wn]], [[0], [wn * wn]], [[1, 0]], [[0]])
    _, zm, _ = signal.lsim(sys, z, t, X0=[z[0], 0.0])
    keep = x >= s_run - 1e-12 * (s_run + rho * span)
    return (u[keep] * (R + zm[keep])[:, None])


def fit_sphere(p):
    A = np.column_stack([2 * p, np.ones(len(p))])
    b = np.sum(p * p, axis=1) - R * R
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    c = sol[:3]
    r = math.sqrt(R * R + sol[3] + c @ c)
    return c, r


def main():
    rows = ["case,natural_frequency_hz,damping_ratio,velocity_m_s,acceleration_m_s2,form_range_m,size_error_m"]
    for name, fn, xi, v, a, lobing in CASES:
        pts = np.vstack([path_points(fn, xi, v, a, lobing, *p) for p in PATHS])
        c, r = fit_sphere(pts)
        d = np.linalg.norm(pts - c[None, :], axis=1)
        T = d.max() - d.min()
        size = 2 * r - 2 * R
        rows.append(f"{name},{fn},{xi},{v},{a if a else 0},{T:.6e},{size:.6e}")
        print(name, "T =", T, "size error =", size)
    out = pathlib.Path(__file__).with_name("sphere_test.csv")
    out.write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Reference for the ISO 16610-21 Gaussian filter on non-uniform spacing (tests/unit/test_filter.cpp).

Writes gaussian_nonuniform.csv next to this script: a profile whose sample spacing changes (1 um, then
8 um, then random 0.5-6 um, then 2 um), and its Gaussian mean line at cutoff lc = 0.25 mm computed by
direct quadrature of the filter's definition, independent of scanbound:

    w(x) = int_a^b s(x - t) z(t) dt / int_a^b s(x - t) dt,   s(u) = exp(-pi (u / (alpha lc))^2),
    alpha = sqrt(ln 2 / pi),  a = max(x_0, x - lc),  b = min(x_N, x + lc)  (kernel cut at +-lc and
    renormalised at the ends),

with z(t) the samples joined by straight lines (the profile as scanbound interpolates it). Each
segment [t_k, t_k+1] clipped to [a, b] is integrated by 10-point Gauss-Legendre; the integrand is a
Gaussian of width alpha lc = 117 um times a line over at most 8 um, so the rule is exact to rounding.

Run: /usr/bin/python3 tests/reference/gaussian_nonuniform.py   (numpy only; seed fixed)
"""
from pathlib import Path

import numpy as np

LC = 0.25e-3
ALPHA = np.sqrt(np.log(2.0) / np.pi)


def profile():
    rng = np.random.default_rng(20261216)
    parts = [np.arange(0.0, 1.5e-3, 1e-6), np.arange(1.5e-3, 3.0e-3, 8e-6)]
    x = 3.0e-3
    rnd = []
    while x < 4.5e-3:
        rnd.append(x)
        x += rng.uniform(0.5e-6, 6e-6)
    parts.append(np.array(rnd))
    parts.append(np.arange(4.5e-3, 6.0e-3 + 1e-12, 2e-6))
    x = np.concatenate(parts)
    z = 1e-6 * np.sin(2 * np.pi * x / 0.6e-3) + 0.5e-6 * np.sin(2 * np.pi * x / 0.25e-3 + 0.3) + 0.2e-3 * x
    return x, z


def mean_line(x, z):
    g, wg = np.polynomial.legendre.leggauss(10)
    ac = ALPHA * LC
    out = np.empty_like(x)
    for i, xi in enumerate(x):
        a, b = max(x[0], xi - LC), min(x[-1], xi + LC)
        lo = max(np.searchsorted(x, a, side="right") - 1, 0)
        hi = min(np.searchsorted(x, b, side="left"), len(x) - 1)
        t0, t1 = x[lo:hi], x[lo + 1:hi + 1]
        z0, z1 = z[lo:hi], z[lo + 1:hi + 1]
        c0, c1 = np.maximum(t0, a), np.minimum(t1, b)
        keep = c1 > c0
        t0, t1, z0, z1, c0, c1 = t0[keep], t1[keep], z0[keep], z1[keep], c0[keep], c1[keep]
        half, mid = (c1 - c0) / 2, (c1 + c0) / 2
        t = mid[:, None] + half[:, None] * g[None, :]            # nodes per segment
        zt = z0[:, None] + (z1 - z0)[:, None] * (t - t0[:, None]) / (t1 - t0)[:, None]
        s = np.exp(-np.pi * ((xi - t) / ac) ** 2) * (half[:, None] * wg[None, :])
        out[i] = np.sum(s * zt) / np.sum(s)
    return out


def main():
    x, z = profile()
    w = mean_line(x, z)
    here = Path(__file__).resolve().parent
    np.savetxt(here / "gaussian_nonuniform.csv", np.column_stack([x, z, w]), delimiter=",",
               header="x_m,z_m,mean_line_m", comments="", fmt="%.17g")
    print(f"{len(x)} samples written to {here / 'gaussian_nonuniform.csv'}")


if __name__ == "__main__":
    main()

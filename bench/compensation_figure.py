#!/usr/bin/python3
"""Figure for docs/compensation.md: compensated error against speed, noise level and model error.

Uses the independent numpy/scipy implementation of tests/reference/compensation_reference.py (the
same formula the C++ code implements; the tests hold the two equal on the committed record): scans of
the sine A = 40 um, l = 2 mm on paper-table1 over 20 mm, simulated with scipy.signal.lsim, noise seed
14, max |error| over the interior (edge samples excluded) before and after compensation.

Run: /usr/bin/python3 bench/compensation_figure.py   (writes docs/figures/compensation.svg)
"""
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy import signal

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "reference"))
import compensation_reference as cr  # noqa: E402


def scan(v, noise, seed=14):
    dt = (2 * np.pi / cr.WN) / 100
    n = int(np.floor(cr.LENGTH / v / dt + 1e-9)) + 1
    t = np.arange(n) * dt
    z = cr.A * np.sin(2 * np.pi * v * t / cr.L)
    sys_ = signal.lti([cr.WN**2], [1, 2 * cr.XI * cr.WN, cr.WN**2])
    _, y, _ = signal.lsim(sys_, z, t, X0=[0, 0], interp=True)
    return t, z, y + noise * np.random.default_rng(seed).standard_normal(n)


def errors(v, noise, fn_factor=1.0, xi_factor=1.0):
    t, z, y = scan(v, noise)
    zhat, lam, s2, fs, edge = cr.compensate(t, y, cr.WN * fn_factor, cr.XI * xi_factor)
    sl = slice(edge, len(t) - edge)
    return np.max(np.abs(y - z)[sl]), np.max(np.abs(zhat - z)[sl])


def main():
    v1 = cr.allowable_velocity()
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    ks = np.array([0.5, 1, 2, 3, 4, 5, 6, 7, 8])
    for noise, style in [(5e-9, "-"), (20e-9, "--"), (100e-9, ":")]:
        res = np.array([errors(k * v1, noise) for k in ks])
        if noise == 20e-9:
            ax[0].semilogy(ks, res[:, 0] * 1e6, "k-o", label="uncompensated")
        ax[0].semilogy(ks, res[:, 1] * 1e6, "b" + style + "s", label=f"compensated, noise {noise * 1e9:.0f} nm")
    ax[0].axhline(1.0, color="gray", lw=0.8)
    ax[0].set_xlabel("velocity / v_1 (v_1 = %.1f mm/s: 1 um uncompensated)" % (v1 * 1e3))
    ax[0].set_ylabel("max |error| [um]")
    ax[0].set_title("against speed (nominal model)")
    ax[0].legend(fontsize=8)
    noises = np.array([1, 2, 5, 10, 20, 50, 100, 200, 500]) * 1e-9
    res = np.array([errors(5 * v1, s) for s in noises])
    ax[1].loglog(noises * 1e9, res[:, 1] * 1e6, "b-s", label="compensated")
    ax[1].loglog(noises * 1e9, res[:, 0] * 1e6, "k-o", label="uncompensated")
    ax[1].set_xlabel("sensor noise RMS [nm]")
    ax[1].set_title("against noise (5 v_1)")
    ax[1].legend(fontsize=8)
    errs = np.array([0, 0.1, 0.2, 0.5, 1.0, 2.0]) / 100
    r_fn = np.array([errors(5 * v1, 20e-9, 1 + e, 1) for e in errs])
    r_xi = np.array([errors(5 * v1, 20e-9, 1, 1 + 10 * e) for e in errs])
    ax[2].semilogy(errs * 100, r_fn[:, 1] * 1e6, "b-s", label="f_n off by x %")
    ax[2].semilogy(errs * 100, r_xi[:, 1] * 1e6, "r-^", label="xi off by 10x %")
    ax[2].semilogy(errs * 100, r_fn[:, 0] * 1e6 / 10, "k:", label="uncompensated / 10")
    ax[2].set_xlabel("model error x [%]")
    ax[2].set_title("against model error (5 v_1, 20 nm)")
    ax[2].legend(fontsize=8)
    fig.suptitle("Dynamic compensation (Tikhonov, noise-floor lambda): paper-table1, sine 40 um / 2 mm")
    fig.tight_layout()
    out = ROOT / "docs" / "figures" / "compensation.svg"
    fig.savefig(out)
    print(out)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Synthetic free-decay recordings for `scanbound identify` (examples/data/decay-*.csv).

The free response of the second-order probe model released from rest at deflection d (docs/design.md
section 1), with a contact segment before the release, an offset, a slow drift and Gaussian noise:

    t <  t_r:  z = z0 + z1 t + d
    t >= t_r:  z = z0 + z1 t + d exp(-s u) (cos(w_d u) + s/w_d sin(w_d u)),  u = t - t_r,
               s = xi w_n, w_d = w_n sqrt(1 - xi^2)

Run: /usr/bin/python3 examples/data/make_decay.py   (numpy; seeded, so the files are reproducible)
"""
import os
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def decay(fn, xi, fs, duration, t_release, d, noise, z0, z1, seed, clip=None):
    wn = 2 * np.pi * fn
    s = xi * wn
    wd = wn * np.sqrt(1 - xi * xi)
    t = np.arange(int(round(duration * fs))) / fs
    u = t - t_release
    z = np.where(u < 0, d, d * np.exp(-s * np.maximum(u, 0)) * (np.cos(wd * u) + s / wd * np.sin(wd * u)))
    z = z + z0 + z1 * t + np.random.default_rng(seed).normal(0, noise, t.size)
    if clip is not None:
        z = np.clip(z, -clip, clip)
    return t, z


def write(name, t, z, comment):
    path = os.path.join(HERE, name)
    with open(path, "w") as f:
        f.write("# " + comment + "\n")
        f.write("t_s,z_um\n")
        for ti, zi in zip(t, z):
            f.write(f"{ti:.7f},{zi * 1e6:.5f}\n")
    print("wrote", path, len(t), "samples")


# The paper's prototype (Sec. IV-A, Fig. 9): f_n = 144 Hz, xi = 0.0225, pressed 30 um into a mirror
# and released; 5 kHz sampling, 0.1 um noise, 2 um offset, 1 um/s drift.
t, z = decay(144, 0.0225, 5000, 0.8, 0.1003, 30e-6, 0.1e-6, 2e-6, 1e-6, seed=9)
write("decay-prototype.csv", t, z,
      "synthetic free decay of the paper's prototype: f_n = 144 Hz, xi = 0.0225, release at 0.1003 s "
      "(examples/data/make_decay.py)")

# A stiffer probe whose first swings exceed the sensor's +-25 um range (clipped samples).
t, z = decay(850, 0.01, 12000, 0.5, 0.05004, 32e-6, 0.05e-6, 0.0, -4e-6, seed=4, clip=25e-6)
write("decay-clipped.csv", t, z,
      "synthetic free decay, f_n = 850 Hz, xi = 0.01, clipped at +-25 um, release at 0.05004 s "
      "(examples/data/make_decay.py)")

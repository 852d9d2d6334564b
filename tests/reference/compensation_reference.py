#!/usr/bin/python3
"""Independent reference for dynamic compensation (tests/unit/test_compensate.cpp, docs/compensation.md).

Independent of scanbound: numpy and scipy only. It

1. finds v_1, the velocity at which the steady form deviation A|H(jw) - 1| of the sine A = 40 um,
   l = 2 mm reaches 1 um on probe paper-table1 (f_n = sqrt(k_sp/J)/2pi, xi = 0.02), by brentq;
2. simulates a uniform scan at 5 v_1 over 20 mm, from rest in equilibrium with z(0) = 0, with
   scipy.signal.lsim (first-order hold between samples, dt = T_n/100), and adds 20 nm RMS Gaussian
   noise (numpy default_rng, seed 14);
3. writes that record (t_s, x_m, z_true_m, z_indicated_m: the noisy indicated height) to
   compensation_scan.csv, so the C++ test compensates the very same samples;
4. compensates it with numpy's FFT by the formula of docs/compensation.md (Tikhonov inverse, lambda (w/w_s)^4 with lambda = min(1, |H(f_s)|^2) at the
   signal band edge f_s where the periodogram meets 10x the noise floor, itself from the median of the periodogram's upper half),
   with the nominal model and with f_n + 0.5 %, xi + 5 %, and writes the values the test compares
   with to compensation_expected.json.

Run: /usr/bin/python3 tests/reference/compensation_reference.py
"""
import json
from pathlib import Path

import numpy as np
from scipy import optimize, signal

HERE = Path(__file__).resolve().parent

J, KSP = 2.2e-5, 22.234
WN = np.sqrt(KSP / J)
XI = 0.02
A, L, TOL = 40e-6, 2e-3, 1e-6
LENGTH = 20e-3
NOISE = 20e-9
SEED = 14


def H(w, wn=WN, xi=XI):
    s = 1j * w
    return wn**2 / (s**2 + 2 * xi * wn * s + wn**2)


def allowable_velocity():
    f = lambda v: A * abs(H(2 * np.pi * v / L) - 1) - TOL
    return optimize.brentq(f, 1e-4, 0.3 * WN / (2 * np.pi) * L, xtol=1e-15, rtol=1e-15)


def simulate(v):
    dt = (2 * np.pi / WN) / 100
    n = int(np.floor(LENGTH / v / dt + 1e-9)) + 1
    t = np.arange(n) * dt
    x = v * t
    z = A * np.sin(2 * np.pi * x / L)
    sys = signal.lti([WN**2], [1, 2 * XI * WN, WN**2])
    _, y, _ = signal.lsim(sys, z, t, X0=[0, 0], interp=True)
    rng = np.random.default_rng(SEED)
    return t, x, z, y + NOISE * rng.standard_normal(n)


def noise_floor(P, m):
    """sigma^2 of the white noise from the periodogram P = |FFT(odd extension)|^2 (bins 0..m/2).

    The odd extension's transform is purely imaginary, so for white noise |Y_k|^2 / (m sigma^2) is
    chi-squared with one degree of freedom, whose median is 0.45494: sigma^2 = median(upper half) /
    (0.45494 m)."""
    return np.median(P[len(P) // 2:]) / (0.454936423119572 * m)


def signal_band(P, m, dt, sigma2):
    """Highest frequency [Hz] at which the periodogram, smoothed by a moving mean of 2h+1 bins
    (h = max(4, len/200)), is 10x above the noise floor m sigma^2."""
    h = max(4, len(P) // 200)
    c = np.concatenate([[0.0], np.cumsum(P)])
    k = np.arange(len(P))
    lo = np.maximum(k - h, 0)
    hi = np.minimum(k + h, len(P) - 1)
    Ps = (c[hi + 1] - c[lo]) / (hi - lo + 1)
    above = np.nonzero(Ps > 10.0 * m * sigma2)[0]
    return (above.max() if len(above) else 1) / (m * dt)


def compensate(t, y, wn, xi):
    n = len(y)
    dt = t[1] - t[0]
    T = t[-1] - t[0]
    slope = (y[-1] - y[0]) / T
    trend = y[0] + slope * (t - t[0])
    r = y - trend
    ext = np.concatenate([r, -r[-2:0:-1]])  # odd extension, period m = 2(n-1)
    m = len(ext)
    Y = np.fft.fft(ext)
    w = 2 * np.pi * np.fft.fftfreq(m, dt)
    Hk = H(w, wn, xi)
    P = np.abs(Y[: m // 2 + 1]) ** 2
    sigma2 = noise_floor(P, m)
    fs = signal_band(P, m, dt, sigma2)
    lam = min(1.0, abs(H(2 * np.pi * fs, wn, xi)) ** 2)  # at most 1: |H(f_s)| >= 1 near and below resonance
    lam_k = lam * (w / (2 * np.pi * fs)) ** 4  # the weight rises as w^4 from lam at the band edge
    Z = np.conj(Hk) * Y / (np.abs(Hk) ** 2 + lam_k)
    zr = np.real(np.fft.ifft(Z))[:n]
    # 1/H applied to the line a + b t is a + b (t + 2 xi / w_n)
    zhat = zr + trend + slope * 2 * xi / wn
    edge = int(np.ceil(1.0 / (fs * dt)))
    return zhat, lam, sigma2, fs, edge


def main():
    v1 = allowable_velocity()
    v = 5 * v1
    t, x, z, y = simulate(v)
    dt = t[1] - t[0]
    header = "t_s,x_m,z_true_m,z_indicated_m"
    rows = np.column_stack([t, x, z, y])
    with open(HERE / "compensation_scan.csv", "w") as f:
        f.write(f"# made by compensation_reference.py: probe paper-table1, sine A=40um l=2mm, "
                f"uniform velocity {v:.12g} m/s, 20 nm RMS noise seed {SEED}\n")
        f.write(f"# velocity_m_s = {v:.17g}\n")
        f.write(header + "\n")
        for row in rows:
            f.write(",".join(f"{val:.17g}" for val in row) + "\n")
    # re-read the values as written so the comparison uses the same data as the C++ side
    data = np.loadtxt(HERE / "compensation_scan.csv", delimiter=",", comments="#", skiprows=3)
    t, x, z, y = data.T
    n = len(t)
    out = {"allowable_velocity_m_s": v1, "velocity_m_s": v, "samples": n}
    for name, wn, xi in [("nominal", WN, XI), ("model_error", WN * 1.005, XI * 1.05)]:
        zhat, lam, s2, fs, edge = compensate(t, y, wn, xi)
        # both deviations over the interior: the edge samples at each end are not assessed
        unc = np.max(np.abs(y - z)[edge:n - edge])
        err = np.max(np.abs(zhat - z)[edge:n - edge])
        out[name] = {"lambda": lam, "noise_rms_m": np.sqrt(s2), "signal_band_hz": fs, "edge_samples": edge,
                     "uncompensated_max_abs_m": unc, "max_abs_error_m": err, "ratio": unc / err}
    with open(HERE / "compensation_expected.json", "w") as f:
        json.dump(out, f, indent=2)
        f.write("\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

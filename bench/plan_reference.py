#!/usr/bin/env python3
"""Independent verify-and-adjust planner, to measure `scanbound plan` against (issue 9, item 9).

Nothing of scanbound is used but its command line (for its own plan, via --json). The reference:
  * velocity caps c_j on M segments of the scan; the motion is the fastest a_max-limited profile
    under the caps (forward pass s_i = min(cap_i, s_{i-1} + 2 a dx), backward pass likewise, v^2
    linear in x between the points of a fine grid, from rest to rest), t(x) = sum 2 dx/(v_i + v_{i+1});
  * its own simulation: the probe H(s) = w_n^2 / (s^2 + 2 xi w_n s + w_n^2) discretised by
    scipy.signal.cont2discrete (first-order hold) at a uniform dt, run with scipy.signal.lfilter from
    the equilibrium with z(x(0)); x(t) interpolated from t(x); z(x) the analytic surface or the samples
    linear between them (numpy.interp); e = z_m - z (form measure);
  * adjustment: per segment the largest |e| of the samples inside it, E_j; where E_j > tol,
    c_j <- c_j 0.99 tol / E_j (and the segment before it, where ringing starts, by the square root of
    that); where E_j < 0.98 tol, c_j <- c_j min(1.08, sqrt(0.99 tol / E_j)). The fastest motion seen
    with max |e| <= tol is kept; 160 rounds.
scanbound's figure is the motion it returns (its plan, or a faster verified baseline).
Usage: plan_reference.py SCANBOUND_EXE   (prints a table: case, scanbound time, reference time, ratio)
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy import signal

here = Path(__file__).resolve().parent
root = here.parent

# paper-table1: f_n = 160 Hz, xi = 0.02
WN, XI = 2 * np.pi * 160.0, 0.02


def load_csv(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    names = d.dtype.names
    sx = {"x_mm": 1e-3, "x_m": 1.0, "x_um": 1e-6}[names[0]]
    sz = {"z_um": 1e-6, "z_m": 1.0, "z_mm": 1e-3, "z_nm": 1e-9}[names[1]]
    return d[names[0]] * sx, d[names[1]] * sz


def paper_arc(x):
    # raised-cosine bump 200 um high over 30 mm between two 30 mm flats
    u = np.clip((x - 30e-3) / 30e-3, 0, 1)
    return np.where((x >= 30e-3) & (x <= 60e-3), 100e-6 * (1 - np.cos(2 * np.pi * u)), 0.0)


def profile_motion(xf, cap, amax):
    s = np.minimum(cap ** 2, np.inf)
    s[0] = s[-1] = 0.0
    dx = np.diff(xf)
    for i in range(1, len(s)):
        s[i] = min(s[i], s[i - 1] + 2 * amax * dx[i - 1])
    for i in range(len(s) - 2, -1, -1):
        s[i] = min(s[i], s[i + 1] + 2 * amax * dx[i])
    v = np.sqrt(np.maximum(s, 0))
    t = np.concatenate([[0], np.cumsum(2 * dx / (v[:-1] + v[1:]))])
    return v, t


def simulate(zfun, xf, t, dt):
    n = int(np.ceil(t[-1] / dt)) + 1
    tt = np.arange(n) * dt
    xt = np.interp(tt, t, xf)
    z = zfun(xt)
    A = np.array([[0, 1], [-WN * WN, -2 * XI * WN]])
    B = np.array([[0], [WN * WN]])
    Ad, Bd, Cd, Dd, _ = signal.cont2discrete((A, B, np.array([[1, 0]]), np.array([[0]])), dt, method="foh")
    b, a = signal.ss2tf(Ad, Bd, Cd, Dd)
    b = b[0]
    zi = signal.lfilter_zi(b, a) * z[0]
    zm, _ = signal.lfilter(b, a, z, zi=zi)
    return xt, zm - z


def reference_plan(zfun, L, tol, vmax, amax, dt, segments=240, rounds=160, dxf=5e-6, kink_dx=None):
    xf = np.linspace(0, L, int(L / dxf) + 1)
    edges = np.linspace(0, L, segments + 1)
    seg_of = np.minimum(np.searchsorted(edges, xf, side="right") - 1, segments - 1)
    c = np.full(segments, vmax * 0.5)
    best = (np.inf, None)
    for _ in range(rounds):
        v, t = profile_motion(xf, np.minimum(c[seg_of], vmax), amax)
        step = dt if kink_dx is None else min(dt, kink_dx / max(v.max(), 1e-9))
        xt, e = simulate(zfun, xf, t, step)
        E = np.zeros(segments)
        np.maximum.at(E, np.minimum(np.searchsorted(edges, xt, side="right") - 1, segments - 1), np.abs(e))
        if np.abs(e).max() <= tol and t[-1] < best[0]:
            best = (t[-1], np.abs(e).max())
        over = E > tol
        f = np.where(over, 0.99 * tol / np.maximum(E, 1e-30), 1.0)
        up = np.where(~over & (E < 0.98 * tol), np.minimum(1.08, np.sqrt(0.99 * tol / np.maximum(E, 1e-3 * tol))), 1.0)
        g = f.copy()
        g[:-1] = np.minimum(g[:-1], np.sqrt(f[1:]))  # the segment before an exceedance
        c = np.minimum(vmax, c * np.where(over | (g < 1), g, up))
    return best


def scanbound_time(exe, args):
    out = subprocess.run([exe, "plan", "--json"] + args, capture_output=True, text=True)
    j = json.loads(out.stdout)
    return j["scan_time_s"], j["max_deviation_m"], j["status"] + ", " + j.get("plan_source", "?")


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else str(root / "build" / "scanbound")
    Tn = 2 * np.pi / WN
    cases = []
    cases.append(("paper-arc, 80 nm", ["--surface", "paper-arc"], paper_arc, 90e-3, 80e-9, None))
    for name, path, tol in [("sampled part (waviness CSV), 0.5 um", root / "examples" / "data" / "profile-waviness.csv", 0.5e-6),
                            ("sharp kinks (kinks.csv), 0.5 um", root / "tests" / "reference" / "plan_profiles" / "kinks.csv", 0.5e-6)]:
        xs, zs = load_csv(path)
        cases.append((name, ["--surface", str(path), "--tolerance", f"{tol * 1e6}um"],
                      (lambda xs, zs: (lambda x: np.interp(x + xs[0], xs, zs)))(xs, zs), xs[-1] - xs[0], tol,
                      np.min(np.diff(xs)) / 16))
    print(f"{'case':<40} {'scanbound':>10} {'reference':>10} {'scanbound/ref':>14}")
    for name, args, zfun, L, tol, kink_dx in cases:
        ts, es, st = scanbound_time(exe, args)
        tr, er = reference_plan(zfun, L, tol, 0.2, 0.2, Tn / 100, kink_dx=kink_dx)
        print(f"{name:<40} {ts:9.4f}s {tr:9.4f}s {ts / tr:13.4f}  (scanbound {st}, {es * 1e9:.1f} nm; "
              f"reference {er * 1e9:.1f} nm)  target <= 1.01: {'met' if ts / tr <= 1.01 else 'MISSED'}")


if __name__ == "__main__":
    main()

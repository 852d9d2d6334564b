#!/usr/bin/env python3
"""The whole command-line job against its NumPy/SciPy peer (issue 11, target 2), timed in one run.

  scanbound simulate --surface sine:amplitude=40um,spacing=2mm --motion uniform:velocity=100mm/s
                     --length 625000mm --json
  (1e8 samples at the automatic step T_n/100 = 62.5 us of the default probe), process start to exit:
  its CPU time (user + sys, from wait4) and its peak resident memory;
against
  NumPy/SciPy on the same samples: t_k = k dt, z_k = A sin(2 pi v t_k / l), scipy.signal.lfilter with
  the FOH recurrence's transfer function (bench/compare_scipy.py tf_from_foh; phi and gamma from the
  augmented matrix exponential here, scipy.linalg.expm) from the equilibrium, then max |e| and rms e,
  e = z_m - z: CPU time of this process (time.process_time) for that job alone.

The ratio of the CPU times is the figure (target: >= 5); on a loaded machine the wall times are
noisier, the CPU times less so. The peak |e| of the two must agree (to 1e-6: the block sine of
libmvec and NumPy's sine differ by ulps, and the two recurrences by rounding).
Usage: bench/cli_stream.py BUILD_DIR [--samples N]
"""
import json
import os
import subprocess
import sys
import time

import numpy as np
from scipy import linalg, signal

A, L, V = 40e-6, 2e-3, 0.1  # the surface and the motion of the command [m, m, m/s]


def foh(wn, xi, dt):
    """phi, gamma0, gamma1 of the FOH discretization (simulate.hpp DiscreteSystem)."""
    M = np.zeros((4, 4))
    M[0, 1], M[1, 0], M[1, 1], M[1, 2], M[2, 3] = dt, -wn * wn * dt, -2 * xi * wn * dt, wn * wn * dt, 1.0
    E = linalg.expm(M)
    return E[:2, :2], E[:2, 2], E[:2, 3]


def tf_from_foh(phi, gamma0, gamma1):
    c, g = gamma0 - gamma1, gamma1
    b = np.array([g[0], c[0] - phi[1, 1] * g[0] + phi[0, 1] * g[1], phi[0, 1] * c[1] - phi[1, 1] * c[0]])
    a = np.array([1.0, -(phi[0, 0] + phi[1, 1]), phi[0, 0] * phi[1, 1] - phi[0, 1] * phi[1, 0]])
    return b, a


def run_measured(cmd):
    """(stdout, wall s, cpu s, peak RSS bytes) of a child process."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"cli_stream.py: {' '.join(cmd)} failed ({status})")
    return out, wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss * 1024


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    samples = int(sys.argv[sys.argv.index("--samples") + 1]) if "--samples" in sys.argv else 100_000_000
    exe = os.path.join(build, "scanbound")
    probe = json.loads(subprocess.run([exe, "probe", "--json"], capture_output=True, check=True).stdout)
    wn, xi = probe["angular_natural_frequency_rad_s"], probe["damping_ratio"]
    dt_auto = 2 * np.pi / wn / 100  # choose_time_step: T_n / 100 (the sine's l / v / 100 is longer)
    length_mm = (samples - 1) * dt_auto * V * 1e3
    cmd = [exe, "simulate", "--surface", f"sine:amplitude={A * 1e6:g}um,spacing={L * 1e3:g}mm",
           "--motion", f"uniform:velocity={V * 1e3:g}mm/s", "--length", f"{length_mm:.6f}mm", "--json"]
    out, wall_cli, cpu_cli, rss_cli = run_measured(cmd)
    r = json.loads(out)
    n, dt = int(r["samples"]), r["time_step_s"]

    b, a = tf_from_foh(*foh(wn, xi, dt))
    zi = signal.lfilter_zi(b, a)
    c0, w0 = time.process_time(), time.perf_counter()
    z = A * np.sin((2 * np.pi * V / L) * (dt * np.arange(n)))
    zm = signal.lfilter(b, a, z, zi=zi * z[0])[0]
    e = zm - z
    max_np, rms_np = float(np.max(np.abs(e))), float(np.sqrt(np.mean(e * e)))
    cpu_np, wall_np = time.process_time() - c0, time.perf_counter() - w0
    del z, zm, e

    agree = abs(max_np - r["max_abs_deviation_m"]) <= 1e-6 * max_np
    load = open("/proc/loadavg").read().split()[:3]
    print(f"  command: {' '.join(os.path.basename(c) if i == 0 else c for i, c in enumerate(cmd))}")
    print(f"  {n:.3g} samples at dt = {dt * 1e6:.4g} us; load average {' '.join(load)} on {os.cpu_count()} cores")
    print(f"  scanbound CLI  cpu {cpu_cli:7.2f} s  wall {wall_cli:7.2f} s  ({n / cpu_cli / 1e6:6.0f} M samples/s cpu)"
          f"  peak RSS {rss_cli / 2**20:6.1f} MiB   max|e| {r['max_abs_deviation_m']:.9e}")
    print(f"  NumPy/SciPy    cpu {cpu_np:7.2f} s  wall {wall_np:7.2f} s  ({n / cpu_np / 1e6:6.0f} M samples/s cpu)"
          f"                      max|e| {max_np:.9e}  rms {rms_np:.3e}")
    ratio = cpu_np / cpu_cli
    print(f"  CLI job against NumPy/SciPy: {ratio:.2f}x (cpu; wall {wall_np / wall_cli:.2f}x), target >= 5x: "
          f"{'met' if ratio >= 5 else 'MISSED'}; peaks agree: {'yes' if agree else 'NO'}")
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())

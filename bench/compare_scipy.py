#!/usr/bin/python3
"""scanbound's exact FOH simulation against SciPy on the same system and input, timed in one run.

Usage: /usr/bin/python3 bench/compare_scipy.py BUILD_DIR [--quick]

BUILD_DIR/bench/dump_system writes the input u (1e7 samples), scanbound's output for the first 1e6
and all 1e7 samples, the discrete system (phi, gamma0, gamma1 of discretize_foh) and scanbound's own
best times, measured in-process with std::chrono. This script then times on the same input
  scipy.signal.lfilter  1e7 samples, with (b, a) derived below from phi and gamma
  scipy.signal.lsim     1e6 samples, the continuous system with interp=True (SciPy discretises it
                        itself by the same augmented-matrix exponential: first-order hold)
checks that both outputs equal scanbound's to 1e-9 of the output's peak (so all three compute the
same thing), and prints the speed ratios against the targets (issue 2): scanbound >= 2x lfilter
(1e7 samples) and >= 500x lsim (1e6 samples). Exit 1 if an output disagrees, 0 otherwise (a missed
speed target is reported, not an error: machines are noisy).

End to end (no target, reported): scanbound's simulate() of the 1e7-sample scan (positions, heights,
recurrence and summary, keep_series = false, best of 5 in dump_system) against numpy/SciPy doing the
same scan: x_k = v t_k, z_k = A sin(2 pi x_k / l + phase), then lfilter from the equilibrium (best of
3; the summary max |e|, rms e is left out of SciPy's time, which favours SciPy). The agreement of the
two summaries is checked too (limit TOL_SUMMARY of max |e|: max |e| is ~8 % of the amplitude here,
so the ~2e-12 agreement of the outputs becomes a few 1e-11 of max |e| at most).

Transfer function of the FOH recurrence (what lfilter needs). With c = gamma0 - gamma1, g = gamma1:
  x_{k+1} = phi x_k + c u_k + g u_{k+1},   y_k = x_k[0]
Z-transform from rest: z X = phi X + (c + g z) U, so Y/U = e1' (zI - phi)^-1 (c + g z), and with
e1' adj(zI - phi) = [z - phi11, phi01] and det(zI - phi) = z^2 - tr(phi) z + det(phi):
  N(z) = (z - phi11)(c0 + g0 z) + phi01 (c1 + g1 z)
       = g0 z^2 + (c0 - phi11 g0 + phi01 g1) z + (phi01 c1 - phi11 c0)
  b = [g0, c0 - phi11 g0 + phi01 g1, phi01 c1 - phi11 c0],   a = [1, -(phi00 + phi11), det(phi)]
(in powers of z^-1). scanbound starts from the equilibrium x_0 = [u_0, 0], which is the fixed point
of the recurrence for the constant input u_0 (unit static gain), so lfilter starts from the steady
state of its own realisation for u_0: zi = lfilter_zi(b, a) * u_0; lsim gets X0 = [u_0, 0].
"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy
import scipy.signal as signal

N_LFILTER = 10_000_000
N_LSIM = 1_000_000
TOL = 1e-9
TARGET_LFILTER = 2.0
TARGET_LSIM = 500.0
TOL_SUMMARY = 1e-8


def best_of(reps, f):
    """Best wall-clock and best process CPU time [s] of reps calls, and the last result."""
    wall, cpu, out = float("inf"), float("inf"), None
    for _ in range(reps):
        c0, t0 = time.process_time(), time.perf_counter()
        out = f()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return (wall, cpu), out


def tf_from_foh(phi, gamma0, gamma1):
    c = gamma0 - gamma1
    g = gamma1
    b = np.array([g[0], c[0] - phi[1, 1] * g[0] + phi[0, 1] * g[1], phi[0, 1] * c[1] - phi[1, 1] * c[0]])
    a = np.array([1.0, -(phi[0, 0] + phi[1, 1]), phi[0, 0] * phi[1, 1] - phi[0, 1] * phi[1, 0]])
    return b, a


def rel_diff(y, ref):
    return float(np.max(np.abs(y - ref)) / np.max(np.abs(ref)))


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quick = "--quick" in sys.argv
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    build = args[0]
    helper = os.path.join(build, "bench", "dump_system")
    if not os.access(helper, os.X_OK):
        print(f"compare_scipy: {helper} not found: build first (make bench)", file=sys.stderr)
        return 2
    n_lfilter, n_lsim = (N_LFILTER // 10, N_LSIM // 10) if quick else (N_LFILTER, N_LSIM)
    reps = 5

    with tempfile.TemporaryDirectory(prefix="scanbound-bench-") as tmp:
        res = subprocess.run([helper, "--out", tmp, "--samples", f"{n_lsim},{n_lfilter}", "--reps", str(reps)],
                             check=True, capture_output=True, text=True)
        info = json.loads(res.stdout)
        u = np.fromfile(os.path.join(tmp, "input.f64"), dtype="<f8")
        runs = {r["samples"]: r for r in info["runs"]}
        y_sb = {n: np.fromfile(os.path.join(tmp, runs[n]["output_file"]), dtype="<f8") for n in runs}

    phi = np.array(info["phi"])
    gamma0 = np.array(info["gamma0"])
    gamma1 = np.array(info["gamma1"])
    dt = info["time_step_s"]
    wn, xi = info["natural_frequency_rad_s"], info["damping_ratio"]
    b, a = tf_from_foh(phi, gamma0, gamma1)

    print(f"scanbound against SciPy {scipy.__version__} / numpy {np.__version__}: probe {info['probe']} "
          f"(w_n = {wn:.6g} rad/s, xi = {xi:g}), dt = {dt:g} s, FOH; input sine "
          f"A = {info['input']['amplitude_m']:g} m at {info['input']['velocity_m_s'] / info['input']['spacing_m']:g} Hz")
    print(f"  b = {np.array2string(b, precision=17)}\n  a = {np.array2string(a, precision=17)}"
          f"   static gain sum(b)/sum(a) - 1 = {b.sum() / a.sum() - 1:.2e}")

    ok = True
    # lfilter, 1e7 samples
    u_lf = u[:n_lfilter]
    zi = signal.lfilter_zi(b, a)
    t_lfilter, (y_lf, _) = best_of(3, lambda: signal.lfilter(b, a, u_lf, zi=zi * u_lf[0]))
    d_lf = rel_diff(y_lf, y_sb[n_lfilter])
    ok &= d_lf <= TOL

    # lsim, 1e6 samples (a Python loop over the samples: slow, timed once)
    u_ls = u[:n_lsim]
    A = np.array([[0.0, 1.0], [-wn * wn, -2 * xi * wn]])
    B = np.array([[0.0], [wn * wn]])
    C = np.array([[1.0, 0.0]])
    D = np.array([[0.0]])
    T = dt * np.arange(n_lsim)
    t_lsim, (_, y_ls, _) = best_of(1, lambda: signal.lsim((A, B, C, D), u_ls, T, X0=[u_ls[0], 0.0], interp=True))
    d_ls = rel_diff(y_ls, y_sb[n_lsim])
    ok &= d_ls <= TOL

    # end to end, the same scan as scanbound's simulate(): positions x_k = v t_k, heights
    # z_k = A sin(2 pi x_k / l + phase), then lfilter from the equilibrium
    inp = info["input"]
    k_wave = 2 * np.pi / inp["spacing_m"]

    def numpy_job():
        x = inp["velocity_m_s"] * (dt * np.arange(n_lfilter))
        z = inp["amplitude_m"] * np.sin(k_wave * x + inp["phase_rad"])
        return z, signal.lfilter(b, a, z, zi=zi * z[0])[0]

    t_np_job, (z_np, y_np) = best_of(3, numpy_job)
    e_np = y_np - z_np
    run_e2e = runs[n_lfilter]
    d_max = abs(float(np.max(np.abs(e_np))) - run_e2e["simulate_max_abs_deviation_m"]) / run_e2e["simulate_max_abs_deviation_m"]
    d_rms = abs(float(np.sqrt(np.mean(e_np * e_np))) - run_e2e["simulate_rms_deviation_m"]) / run_e2e["simulate_max_abs_deviation_m"]
    ok &= d_max <= TOL_SUMMARY and d_rms <= TOL_SUMMARY

    def sb(n, what):
        return runs[n][what + "_s"], runs[n][what + "_cpu_s"]

    def verdict(ratios, target):
        wall, cpu = ratios
        if wall >= target:
            return "meets"
        return "MISSES" + (" in wall time, meets in cpu time: the machine was busy" if cpu >= target else "")

    def row(label, n, mine, theirs_label, theirs, target):
        ratios = (theirs[0] / mine[0], theirs[1] / mine[1])
        goal = f"target >= {target:g}x: {verdict(ratios, target)}" if target else "no target"
        print(f"  {n:>8.0e} samples  scanbound {label:<11} {mine[0] * 1e3:9.2f} ms ({mine[1] * 1e3:8.2f} cpu)"
              f"   {theirs_label:<19} {theirs[0] * 1e3:9.2f} ms ({theirs[1] * 1e3:8.2f} cpu)"
              f"   ratio {ratios[0]:7.4g}x wall, {ratios[1]:7.4g}x cpu  ({goal})")

    print(f"  agreement: lfilter {d_lf:.2e}, lsim {d_ls:.2e} of the peak output (limit {TOL:g}); end to end "
          f"max |e| {d_max:.2e}, rms e {d_rms:.2e} of max |e| (limit {TOL_SUMMARY:g})")
    row("filter_foh", n_lfilter, sb(n_lfilter, "filter"), "scipy lfilter", t_lfilter, TARGET_LFILTER)
    row("filter_foh", n_lsim, sb(n_lsim, "filter"), "scipy lsim", t_lsim, TARGET_LSIM)
    row("simulate", n_lfilter, sb(n_lfilter, "simulate"), "numpy z(x) + lfilter", t_np_job, None)
    e2e = (t_np_job[0] / runs[n_lfilter]["simulate_s"], t_np_job[1] / runs[n_lfilter]["simulate_cpu_s"])
    print(f"  end-to-end ratio, {n_lfilter:.0e}-sample scan: scanbound simulate {e2e[0]:.3g}x wall, {e2e[1]:.3g}x cpu"
          f" as fast as numpy x, z + scipy lfilter")
    print(f"  (scanbound: best of {reps} in-process runs of dump_system, filter_foh on the precomputed input"
          f" into a new array; simulate = the whole scan, input evaluated in blocks, keep_series = false;"
          f" lfilter and numpy: best of 3; lsim: one run)")
    if not ok:
        print("compare_scipy: FAILED: SciPy's output differs from scanbound's", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Command-line speed of issue 11, targets 4 and 5, end to end (process start to exit).

usage: cli_speed.py BUILD_DIR [--quick] [--plans-only]

--plans-only skips the sweeps (target 4) and runs target 5 alone.

Target 4, sweeps on both cores: each sweep command (curve with transients, spectrum sweep,
acceleration curve, plan with its baselines) is run with --threads 1 and --threads 2; the speed-up is
the ratio of their real times (target >= 1.8 on 2 cores), and the JSON outputs must be identical byte
for byte. Every child's stdout is a file in a temporary folder (not a pipe to this script: see OUT_DIR). Beside it, the machine's ceiling: two --threads 1 copies run at once ("2 copies"), and
2 x (1-thread time) / (their time) ("machine"), the speed-up of work that shares nothing. CPU time (user + system) is printed next to the real time: on a machine shared with other
work, real time on 2 threads shows the load, CPU time the work.

Target 5, plan of a sampled profile: a CSV profile of 1e6 and 1e7 samples (a sum of sines sampled
every 1 um, with noise, x_mm,z_um) is generated in a temporary folder and planned end to end
(`scanbound plan --surface FILE --json`); targets 1 s and 10 s. The peer in the same run is
`cat FILE > /dev/null` (reading the file), and the peak resident memory is reported.
Exit status 1 if a command fails or the thread counts disagree; missed targets are reported, not
failed (machines are noisy).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np


# Where the children's stdout goes: a file in a temporary folder, read back after the child has
# exited. (Session 10: through a pipe, this script's os.read loop was the consumer, and at 35 MB (the
# accel sweep's JSON) it drained the pipe slower than the program wrote it: the program's exit waited
# for Python, a serial part of the measurement that was not the program's, and "2 copies", whose stdout
# was /dev/null, did not pay it. Now every run, the pair's too, writes its own file.)
OUT_DIR = tempfile.mkdtemp(prefix="scanbound-cli-speed-")


def run_measured(cmd, out_path=None):
    """Real time, CPU time and peak RSS of one child, by fork/exec and wait4; stdout to a file."""
    out_path = out_path or os.path.join(OUT_DIR, "stdout")
    fd = os.open(out_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        os.dup2(fd, 1)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.execv(cmd[0], cmd)
    _, status, ru = os.wait4(pid, 0)
    real = time.perf_counter() - t0
    os.close(fd)
    with open(out_path, "rb") as f:
        out = f.read()
    return {
        "real": real,
        "cpu": ru.ru_utime + ru.ru_stime,
        "rss": ru.ru_maxrss * 1024,
        "out": out,
        "code": os.waitstatus_to_exitcode(status),
    }


def run_pair(cmd):
    """Two copies of cmd at once: the real time of the pair, from the start of both to the end of both."""
    files = [open(os.path.join(OUT_DIR, f"pair{k}"), "wb") for k in range(2)]
    t0 = time.perf_counter()
    procs = [subprocess.Popen(cmd, stdout=f, stderr=subprocess.DEVNULL) for f in files]
    codes = [p.wait() for p in procs]
    real = time.perf_counter() - t0
    for f in files:
        f.close()
    return real, codes


def best_of(cmd, repeat):
    runs = [run_measured(cmd) for _ in range(repeat)]
    return min(runs, key=lambda r: r["real"])


def sweeps(exe, quick):
    print("Target 4: sweeps, --threads 1 against --threads 2 (real time; best of 2)")
    # The machine's own ceiling, measured in the same run: two --threads 1 copies at once do twice the
    # work with no shared state and no serial part; 2 x (1-thread time) / (their time) is what the two
    # cores give (2.0 on two free cores; less if the vCPUs share a physical core or memory bandwidth).
    print(f"  {'sweep':<26} {'1 thread':>18} {'2 threads':>18} {'speed-up':>9}  {'target':>7}  identical"
          f"  {'2 copies':>9} {'machine':>8}")
    # Sizes: each sweep takes a second or more on one thread, so that the process start (~10 ms) and
    # the serial set-up do not hide the speed-up; --quick shrinks them for a check of the script.
    plan_profile = os.path.join(OUT_DIR, "profile_2e5.csv")
    write_profile(plan_profile, 200_000 if not quick else 20_000)
    accels = ",".join(f"{a}mm/s^2" for a in range(20, 2020, 20 if not quick else 200))
    cases = [
        ("curve --transient", ["curve", "--amplitude", "40um", "--spacing", "2mm", "--velocities", "5mm/s:160mm/s",
                               "--points", "80", "--transient", "--transient-periods", "1000" if not quick else "10"]),
        ("spectrum --sweep", ["spectrum", "--sweep", "--amplitude", "40um", "--spacing", "2mm", "--velocities",
                              "20mm/s:600mm/s", "--points", "2000" if not quick else "8"]),
        ("accel", ["accel", "--amplitude", "40um", "--spacing", "2mm", "--velocity", "60mm/s", "--acceleration",
                   accels, "--peaks", "1,50", "--length", "4000mm" if not quick else "200mm"]),
        # The plan's baselines beside its rounds, and its verifications' threads: a sampled profile
        # of 2e5 samples (target 5's kind, 0.2 m; paper-arc, the case before session 11, planned in
        # 0.04 s: the process start and set-up hid any ratio).
        ("plan (2e5-sample CSV)", ["plan", "--surface", plan_profile, "--tolerance", "0.5um"]),
    ]
    ok = True
    for name, args in cases:
        r1 = best_of([exe, "--threads", "1"] + args + ["--json"], 2)
        r2 = best_of([exe, "--threads", "2"] + args + ["--json"], 2)
        same = r1["out"] == r2["out"] and r1["code"] == 0 and r2["code"] == 0
        ok = ok and same
        sp = r1["real"] / r2["real"]
        pair, codes = min((run_pair([exe, "--threads", "1"] + args + ["--json"]) for _ in range(2)), key=lambda p: p[0])
        ok = ok and codes == [0, 0]
        machine = 2 * r1["real"] / pair
        print(f"  {name:<26} {r1['real']:6.2f} s (cpu {r1['cpu']:5.2f}) {r2['real']:6.2f} s (cpu {r2['cpu']:5.2f}) "
              f"{sp:8.2f}x  {'met' if sp >= 1.8 else 'MISSED':>7}  {'yes' if same else 'NO':>9}"
              f"  {pair:7.2f} s {machine:7.2f}x")
    return ok


def write_profile(path, n):
    rng = np.random.default_rng(11)
    x = np.arange(n) * 1e-3  # mm: 1 um spacing
    z = 2.0 * np.sin(2 * np.pi * x / 2.5) + 0.5 * np.sin(2 * np.pi * x / 0.8 + 1) + 0.05 * rng.standard_normal(n)
    with open(path, "w") as f:
        f.write("x_mm,z_um\n")
        block = 1_000_000
        for a in range(0, n, block):
            b = min(n, a + block)
            np.savetxt(f, np.column_stack([x[a:b], z[a:b]]), fmt="%.6f,%.5f")


def plans(exe, quick):
    print("Target 5: plan of a sampled CSV profile, end to end (best of 2 for 1e6, one run for 1e7)")
    print(f"  {'samples':>8} {'file':>9} {'cat':>8} {'plan':>9} {'cpu':>8} {'plan/cat':>9} {'peak RSS':>10} {'target':>7}  status")
    ok = True
    with tempfile.TemporaryDirectory(prefix="scanbound-bench-plan-") as d:
        for n, target, repeat in ((1_000_000, 1.0, 2), (10_000_000, 10.0, 1)):
            if quick and n > 1_000_000:
                continue
            path = os.path.join(d, f"profile_{n}.csv")
            write_profile(path, n)
            t0 = time.perf_counter()
            subprocess.run(["cat", path], stdout=subprocess.DEVNULL, check=True)
            cat = time.perf_counter() - t0
            r = best_of([exe, "--threads", "2", "plan", "--surface", path, "--tolerance", "0.5um", "--json"], repeat)
            status = "exit %d" % r["code"]
            if r["code"] in (0, 3):
                status = json.loads(r["out"]).get("status", "?")
            else:
                ok = False
            print(f"  {n:>8.0e} {os.path.getsize(path) / 1e6:7.0f}MB {cat:7.3f}s {r['real']:8.2f}s {r['cpu']:7.2f}s "
                  f"{r['real'] / cat:8.0f}x {r['rss'] / 2**20:8.0f}MiB {'met' if r['real'] < target else 'MISSED':>7}  {status}")
    return ok


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    quick = "--quick" in sys.argv
    exe = os.path.abspath(os.path.join(build, "scanbound"))
    print(f"machine: {os.cpu_count()} cores, load average {' '.join(open('/proc/loadavg').read().split()[:3])}")
    ok = True if "--plans-only" in sys.argv else sweeps(exe, quick)
    ok = plans(exe, quick) and ok
    print(f"load average after: {' '.join(open('/proc/loadavg').read().split()[:3])}")
    shutil.rmtree(OUT_DIR, ignore_errors=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""The overhead of calling scanbound through Python (issue 13): a 1e7-sample simulate and filter_foh
through the module against the same C++ calls in bench_engine (simulate/10000000, filter_foh/10000000,
whose Google Benchmark results bench/run.sh wrote to BUILD/bench-results/bench_engine.json just before).
Same system and input as bench_engine.cpp: paper-table1, sine A = 40 um, l = 2 mm at 30 mm/s,
dt = 10 us, keep_series = false. Target: Python within 5 % of the C++ call (reported, not asserted:
machines are noisy), judged on the median CPU time (the process's, Python's time.process_time against Google
Benchmark's cpu_time), which a machine shared with other work does not distort; wall times are printed too. Usage: bench/python_overhead.py BUILD_DIR
"""
import json
import os
import sys
import time

build = sys.argv[1] if len(sys.argv) > 1 else "build"
sys.path.insert(0, os.path.join(build, "python"))
import numpy as np  # noqa: E402

import scanbound as sb  # noqa: E402

N, DT, V, A, L = 10_000_000, 10e-6, 30e-3, 40e-6, 2e-3
REPEATS = int(os.environ.get("PYTHON_OVERHEAD_REPEATS", "7"))


def best_of(f):
    """Best and median wall time and median CPU time of the process [ms]. On a machine shared with other work
    the wall time measures the share of a core the process got; the CPU time measures the call."""
    times, cpu = [], []
    for _ in range(REPEATS):
        t0, c0 = time.perf_counter(), time.process_time()
        f()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return min(times) * 1e3, float(np.median(times)) * 1e3, float(np.median(cpu)) * 1e3


def cpp_times():
    path = os.path.join(build, "bench-results", "bench_engine.json")
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError):
        return {}
    k = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    # over the repetitions (--benchmark_repetitions=N gives N iteration entries per name): the least wall time
    # (against the best Python call) and the median CPU time (against the median Python call)
    runs = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration":
            continue
        unit = k[b.get("time_unit", "ns")]
        runs.setdefault(b.get("run_name", b["name"]), []).append((b["real_time"] * unit, b["cpu_time"] * unit))
    return {name: (min(r for r, _ in v), float(np.median([c for _, c in v]))) for name, v in runs.items()}


probe = sb.builtin_probe("paper-table1")
surface, motion = sb.sine_surface(A, L), sb.uniform_motion(V)
run_sim = lambda: sb.simulate(probe, surface, motion, time_step_s=DT, length_m=V * DT * (N - 1),  # noqa: E731
                              keep_series=False)
assert run_sim().samples == N
system = sb.discretize_foh(probe, DT)
u = A * np.sin(2 * np.pi * V / L * DT * np.arange(N))
y = np.empty_like(u)
run_filter = lambda: sb.filter_foh(system, u, out=y)  # noqa: E731

cpp = cpp_times()
print(f"python_overhead.py: {N:.0e} samples, {REPEATS} calls (bench_engine: --benchmark_repetitions)")
for label, f, key in (("simulate", run_sim, "simulate/10000000"), ("filter_foh", run_filter, "filter_foh/10000000")):
    best, median, best_cpu = best_of(f)
    line = f"  {label:<11} through Python {best:9.2f} ms (median {median:.2f} ms, median CPU {best_cpu:.2f} ms)"
    if key in cpp:
        real, cpu_ms = cpp[key]
        ratio, cpu_ratio = best / real, best_cpu / cpu_ms
        verdict = "meets" if cpu_ratio <= 1.05 else "MISSES"
        line += (f"; C++ {real:9.2f} ms (median CPU {cpu_ms:.2f} ms); ratio {ratio:.3f} wall, {cpu_ratio:.3f} CPU"
                 f" (target <= 1.05: {verdict})")
    else:
        line += "; no C++ time (bench_engine.json missing: run bench/run.sh)"
    print(line)
print(f"  load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (wall ratios are meaningful only on an idle machine)")

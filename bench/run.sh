#!/usr/bin/env bash
# Runs every benchmark executable BUILD/bench/bench_* (Google Benchmark), then bench/compare_scipy.py
# (scanbound against SciPy's lsim and lfilter on the same system and input), and prints a summary.
# Usage: bench/run.sh [BUILD_DIR]   (default: build; `make bench` passes $(BUILD))
# Environment: BENCH_ARGS   extra arguments for every bench_* (e.g. --benchmark_filter=curve)
#              BENCH_QUICK=1  compare_scipy.py on 1/10 of the samples (a quick check, not the figures)
# Results: BUILD/bench-results/<name>.json (Google Benchmark JSON) and compare_scipy.txt.
# Exit status: 1 if any benchmark or the comparison fails (a crash, or SciPy's output disagreeing);
# speed targets that are missed are reported in the summary, not as a failure (machines are noisy).
set -uo pipefail

build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
bench_dir=$build/bench
results=$build/bench-results
python=/usr/bin/python3

if [ ! -d "$bench_dir" ]; then
  echo "bench/run.sh: $bench_dir does not exist: build first (make bench)" >&2
  exit 2
fi
mkdir -p "$results"

echo "== scanbound benchmarks, $(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "== machine: $(nproc) cores, $(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1), load average $(cut -d' ' -f1-3 /proc/loadavg)"

failed=()
ran=()
shopt -s nullglob
for exe in "$bench_dir"/bench_*; do
  [ -f "$exe" ] && [ -x "$exe" ] || continue
  name=$(basename "$exe")
  echo
  echo "== $name"
  # shellcheck disable=SC2086
  if "$exe" --benchmark_out="$results/$name.json" --benchmark_out_format=json ${BENCH_ARGS:-}; then
    ran+=("$name")
  else
    echo "bench/run.sh: $name FAILED (exit $?)" >&2
    failed+=("$name")
  fi
done
if [ ${#ran[@]} -eq 0 ] && [ ${#failed[@]} -eq 0 ]; then
  echo "bench/run.sh: no bench_* executable in $bench_dir" >&2
  failed+=("(no benchmarks)")
fi

echo
echo "== compare_scipy.py"
quick=()
[ "${BENCH_QUICK:-0}" = 1 ] && quick=(--quick)
if "$python" "$here/compare_scipy.py" "$build" "${quick[@]}" | tee "$results/compare_scipy.txt"; then
  :
else
  echo "bench/run.sh: compare_scipy.py FAILED" >&2
  failed+=("compare_scipy.py")
fi

echo
echo "== plan_reference.py (scanbound plan against an independent verify-and-adjust planner)"
if "$python" "$here/plan_reference.py" "$build/scanbound" | tee "$results/plan_reference.txt"; then
  :
else
  echo "bench/run.sh: plan_reference.py FAILED" >&2
  failed+=("plan_reference.py")
fi

echo
echo "== python_overhead.py (a 1e7-sample simulate through the Python module against the C++ call)"
if [ -d "$build/python/scanbound" ]; then
  if "$python" "$here/python_overhead.py" "$build" | tee "$results/python_overhead.txt"; then
    :
  else
    echo "bench/run.sh: python_overhead.py FAILED" >&2
    failed+=("python_overhead.py")
  fi
else
  echo "(no Python module in $build: SCANBOUND_BUILD_PYTHON is off)"
fi

echo
echo "== cli_speed.py (issue 11: sweeps on 1 and 2 threads; plan of a 1e6- and 1e7-sample CSV profile)"
if "$python" "$here/cli_speed.py" "$build" "${quick[@]}" | tee "$results/cli_speed.txt"; then
  :
else
  echo "bench/run.sh: cli_speed.py FAILED" >&2
  failed+=("cli_speed.py")
fi

echo
echo "== cli_stream.py (issue 11: the whole simulate --json job of 1e8 samples against NumPy/SciPy)"
if "$python" "$here/cli_stream.py" "$build" | tee "$results/cli_stream.txt"; then
  :
else
  echo "bench/run.sh: cli_stream.py FAILED" >&2
  failed+=("cli_stream.py")
fi

echo
echo "================================ summary ================================"
"$python" - "$results" "${ran[@]}" <<'EOF'
import json, os, sys
results, names = sys.argv[1], sys.argv[2:]
to_ms = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
for name in names:
    path = os.path.join(results, name + ".json")
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        print(f"{name}: no readable results ({e})")
        continue
    print(f"{name}:")
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") not in ("mean", "median"):
            continue
        k = to_ms.get(b.get("time_unit", "ns"), 1e-6)
        wall, cpu = b["real_time"] * k, b["cpu_time"] * k
        line = f"  {b['name']:<44} {wall:10.3f} ms wall {cpu:10.3f} ms cpu"
        ips = b.get("items_per_second")
        if ips:
            line += f"  {1e9 / ips:8.2f} ns/item"
        if b.get("label"):
            line += f"  {b['label']}"
        print(line)
        # issue 2: the velocity-amplitude curve for 1e6 velocities in under 50 ms, for each measure
        # (0 amplitude, 1 form, 2 form-lag)
        if b["name"].startswith("curve/velocities:1000000/measure:"):
            measure = b["name"].split("measure:")[1].split("/")[0].split("_")[0]
            if wall < 50:
                verdict = "meets"
            elif cpu < 50:
                verdict = "MISSES in wall time, meets in cpu time: the machine was busy"
            else:
                verdict = "MISSES"
            print(f"  -> curve of 1e6 velocities, measure {measure} ({b.get('label', '')}): {wall:.1f} ms wall, "
                  f"{cpu:.1f} ms cpu (target < 50 ms: {verdict})")
EOF
if [ -f "$results/compare_scipy.txt" ]; then
  echo "compare_scipy.py:"
  grep -E "agreement|ratio" "$results/compare_scipy.txt" | sed 's/^ */  /'
fi
if [ -f "$results/plan_reference.txt" ]; then
  echo "plan_reference.py (target: scanbound within 1 % of the reference):"
  grep -E "target" "$results/plan_reference.txt" | sed 's/^ */  /'
fi
if [ -f "$results/python_overhead.txt" ]; then
  echo "python_overhead.py (target: Python within 5 % of the C++ call):"
  grep -E "ratio|no C\+\+" "$results/python_overhead.txt" | sed 's/^ */  /'
fi
if [ -f "$results/cli_speed.txt" ]; then
  echo "cli_speed.py (targets: sweeps >= 1.8x on 2 threads; plan of 1e6 samples < 1 s, 1e7 < 10 s):"
  grep -E "met|MISSED" "$results/cli_speed.txt" | sed 's/^ */  /'
fi
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
if [ ${#failed[@]} -gt 0 ]; then
  echo "FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "all benchmarks ran"

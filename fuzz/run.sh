#!/usr/bin/env bash
# make fuzz: runs every libFuzzer target of BUILD_DIR (configured with SCANBOUND_BUILD_FUZZ) for
# SECONDS each, starting from the committed seed corpus (fuzz/corpus/TARGET, read only) and a working
# corpus in BUILD_DIR/fuzz-corpus/TARGET. A crash leaves its input in BUILD_DIR/fuzz-artifacts/ and
# fails the run: copy it to fuzz/regressions/TARGET/ (make test then replays it) and fix the defect.
set -euo pipefail
build=${1:-build-fuzz}
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
status=0
for exe in "$build"/fuzz/fuzz_*; do
  [ -x "$exe" ] || continue
  t=$(basename "$exe"); t=${t#fuzz_}
  mkdir -p "$build/fuzz-corpus/$t" "$build/fuzz-artifacts"
  seeds=("$here/corpus/$t")
  [ -d "$here/regressions/$t" ] && seeds+=("$here/regressions/$t")
  echo "== fuzz $t for ${seconds} s"
  if ! "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/fuzz-artifacts/$t-" "$build/fuzz-corpus/$t" "${seeds[@]}" 2>"$build/fuzz-$t.log"; then
    echo "fuzz $t: a defect was found (see $build/fuzz-$t.log and $build/fuzz-artifacts/)" >&2
    tail -30 "$build/fuzz-$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|Done" "$build/fuzz-$t.log" | tail -2
  fi
done
exit $status

#!/usr/bin/env bash
# Builds and runs tests/consumer as a user's project would take scanbound:
#   run.sh install  BUILD_DIR SOURCE_DIR   cmake --install BUILD_DIR to a temporary prefix, then find_package
#   run.sh subdir   BUILD_DIR SOURCE_DIR   add_subdirectory(SOURCE_DIR)
set -euo pipefail
mode=$1 build=$2 src=$3
# A fixed folder inside the build tree, emptied first: its paths are the same in every clone, so ccache
# (CCACHE_BASEDIR, set by the Makefile) finds the subproject's objects again; a mktemp folder defeated it.
work=$build/consumer-$mode
rm -rf "$work"
mkdir -p "$work"
gen=()
if command -v ninja >/dev/null; then gen=(-G Ninja); fi
case "$mode" in
  install)
    cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
    test -f "$work/prefix/lib/cmake/scanbound/scanboundConfig.cmake"
    test -f "$work/prefix/include/scanbound/version.hpp"
    cmake -S "$src/tests/consumer" -B "$work/build" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log"
    ;;
  subdir)
    # No optimization: this builds scanbound's core anew, and what it checks is that it builds and
    # links as a subproject (-O0 compiles in about half the time of -O2).
    cmake -S "$src/tests/consumer" -B "$work/build" "${gen[@]}" -DCMAKE_BUILD_TYPE= -DCMAKE_CXX_FLAGS=-O0 \
      -DSCANBOUND_SOURCE="$src" >"$work/configure.log"
    # scanbound as a subproject builds no tests, CLI, examples or benchmarks.
    if grep -q "gtest\|benchmark" "$work/build/build.ninja" 2>/dev/null; then
      echo "consumer: the subproject build pulls in test or benchmark targets" >&2; exit 1
    fi
    ;;
  *) echo "run.sh: mode '$mode' is not install or subdir" >&2; exit 2 ;;
esac
# Only what the consumer links (scanbound::core and the program), not the subproject's other targets.
cmake --build "$work/build" -j "$(nproc)" --target consumer >"$work/build.log" || { cat "$work/build.log" >&2; exit 1; }
"$work/build/consumer"

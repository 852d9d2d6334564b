#!/usr/bin/env bash
# Installs the Debian packages scanbound needs, only those that are missing (idempotent).
# Usage: scripts/install-deps.sh [build|test|bench|fuzz|all]   (default: build)
set -euo pipefail
group=${1:-build}

build_pkgs=(cmake ninja-build g++ make pkg-config
  libeigen3-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev libboost-dev libfftw3-dev gnuplot-nox libpng-dev
  libzip-dev libpugixml-dev libmd-dev nettle-dev
  pybind11-dev python3-pybind11 python3-dev python3-numpy
  ccache)  # ccache: optional, the Makefile uses it when installed (a clean clone recompiles only what changed)
# The Python module's tests: pytest, SciPy (lsim, the reference), matplotlib (the example that writes a PNG;
# optional: that test is skipped without it).
test_pkgs=(chromium fonts-dejavu-core python3-pytest python3-scipy python3-matplotlib)
bench_pkgs=(python3-numpy python3-scipy)
fuzz_pkgs=(clang libclang-rt-14-dev)

pkgs=("${build_pkgs[@]}")
case "$group" in
  build) ;;
  test) pkgs+=("${test_pkgs[@]}") ;;
  bench) pkgs+=("${bench_pkgs[@]}") ;;
  fuzz) pkgs+=("${fuzz_pkgs[@]}") ;;
  all) pkgs+=("${test_pkgs[@]}" "${bench_pkgs[@]}" "${fuzz_pkgs[@]}") ;;
  *) echo "install-deps.sh: unknown group '$group' (expected build, test, bench, fuzz or all)" >&2; exit 2 ;;
esac

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps.sh: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null

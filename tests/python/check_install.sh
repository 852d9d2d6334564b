#!/usr/bin/env bash
# cmake --install of the Python component into a temporary prefix, then import scanbound from
# PREFIX/SCANBOUND_PYTHON_INSTALL_DIR (what Debian's python3 finds for the prefix /usr/local) and run a
# simulation there. Usage: check_install.sh BUILD_DIR INSTALL_DIR PYTHON
set -euo pipefail
build=$1 dir=$2 python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" --component python >"$work/install.log"
case "$dir" in /*) site=$dir ;; *) site=$work/prefix/$dir ;; esac
cd "$work"
PYTHONPATH=$site "$python" - "$site" <<'PY'
import os, sys
import scanbound as sb
assert os.path.realpath(sb.__file__).startswith(os.path.realpath(sys.argv[1])), sb.__file__
r = sb.simulate(sb.builtin_probe("paper-table1"), sb.parse_surface_spec("paper-sine"), sb.uniform_motion(0.03))
assert r.samples > 1000 and sb.units.length("2mm") == 0.002
print("installed scanbound", sb.__version__, "imports from", os.path.dirname(sb.__file__))
PY

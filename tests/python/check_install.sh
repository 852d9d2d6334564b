#!/usr/bin/env bash
# cmake --install of the Python component into a temporary prefix, then Debian's python3 finds the package
# there the way it finds /usr/local's: the install dir (SCANBOUND_PYTHON_INSTALL_DIR) is one of the
# site-packages directories python3 computes for that prefix (site.getsitepackages([PREFIX]), the same rule
# that gives /usr/local/lib/python3.X/dist-packages for the default prefix), added with site.addsitedir
# (no PYTHONPATH); then a simulation runs from the installed package.
# Usage: check_install.sh BUILD_DIR INSTALL_DIR PYTHON
set -euo pipefail
build=$1 dir=$2 python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" --component python >"$work/install.log"
case "$dir" in /*) site=$dir ;; *) site=$work/prefix/$dir ;; esac
cd "$work"
env -u PYTHONPATH "$python" - "$work/prefix" "$site" "$dir" <<'PY'
import os, site, sys
prefix, installed, rel = sys.argv[1:4]
if not os.path.isabs(rel):
    # for the default prefix /usr/local, python3 searches /usr/local/<rel>: `cmake --install build` is found
    assert "/usr/local/" + rel in site.getsitepackages(), (rel, site.getsitepackages())
    dirs = site.getsitepackages([prefix])
    assert os.path.realpath(installed) in map(os.path.realpath, dirs), (installed, dirs)
for d in site.getsitepackages([prefix]) if not os.path.isabs(rel) else [installed]:
    site.addsitedir(d)
import scanbound as sb
assert os.path.realpath(sb.__file__).startswith(os.path.realpath(installed)), sb.__file__
r = sb.simulate(sb.builtin_probe("paper-table1"), sb.parse_surface_spec("paper-sine"), sb.uniform_motion(0.03))
assert r.samples > 1000 and sb.units.length("2mm") == 0.002
print("installed scanbound", sb.__version__, "imports from", os.path.dirname(sb.__file__))
PY

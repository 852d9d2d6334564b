"""Shared by test_pip_install.py and test_pip_scratch.py: runs `/usr/bin/python3 -m pip install
--no-build-isolation` offline (no index, no build isolation, no dependencies: nothing is downloaded; Debian's
setuptools, wheel and pybind11 build it) into a --target folder and checks the installed package there."""
import os
import shutil
import subprocess

import scanbound

SOURCE = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
# the build tree's package is BUILD/python/scanbound/__init__.py
BUILD = os.path.abspath(os.path.join(os.path.dirname(scanbound.__file__), "..", ".."))

CHECK = """import os, scanbound as sb
assert os.path.realpath(sb.__file__).startswith(os.path.realpath(os.getcwd())), sb.__file__
r = sb.simulate(sb.builtin_probe('paper-table1'), sb.parse_surface_spec('paper-sine'), sb.uniform_motion(0.03))
assert r.samples > 1000 and sb.units.length('2mm') == 0.002 and sb.WorkLimits().max_memory_bytes == 2e9
print(sb.__version__)
"""


def copy_source(dest):
    """The source tree without build folders, synchronised into dest (file times kept, so a build folder
    inside dest is incremental); pip then writes its build-python/ and egg-info there, not in the tree."""
    ignore = shutil.ignore_patterns("build", "build-*", ".git", "__pycache__", "*.egg-info", "out")
    shutil.copytree(SOURCE, dest, ignore=ignore, symlinks=True, dirs_exist_ok=True)


def pip_install(src, target, env_extra):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PIP_INDEX_URL", "PIP_EXTRA_INDEX_URL")}
    env.update(env_extra)
    env["PIP_NO_INDEX"] = "1"
    cmd = ["/usr/bin/python3", "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--no-index",
           "--disable-pip-version-check", "--target", str(target), src]
    out = subprocess.run(cmd, cwd=target.parent, env=env, capture_output=True, text=True, timeout=3000)
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-4000:]
    run = subprocess.run(["/usr/bin/python3", "-c", CHECK], cwd=target, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == scanbound.__version__
    return out.stdout

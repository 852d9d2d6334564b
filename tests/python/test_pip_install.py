"""`/usr/bin/python3 -m pip install --no-build-isolation .` offline (issue 13), reusing this build: pip's
front end, setuptools' build backend and setup.py's build_ext run as for any install, with
SCANBOUND_PIP_BUILD_DIR = this (configured) build folder, which setup.py then only builds (the extension is
up to date: nothing is compiled). Takes ~10 s. The install from scratch, which compiles everything, is
test_pip_scratch.py (label `slow`)."""
import os
import shutil

import pytest

from piputil import BUILD, SOURCE, pip_install


def test_pip_install_reusing_the_build(tmp_path):
    if shutil.which("cmake") is None:
        pytest.skip("cmake is not installed")
    target = tmp_path / "site"
    target.mkdir()
    # pip builds in the source tree: run it on a copy without build folders so the tree stays clean
    src = tmp_path / "src"
    shutil.copytree(SOURCE, src, ignore=shutil.ignore_patterns("build", "build-*", ".git", "__pycache__", "*.egg-info"))
    log = pip_install(str(src), target, {"SCANBOUND_PIP_BUILD_DIR": BUILD})
    assert "Successfully installed scanbound" in log
    assert os.path.exists(os.path.join(target, "scanbound", "units.py"))

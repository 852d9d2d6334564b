"""`/usr/bin/python3 -m pip install --no-build-isolation --target DIR .` from scratch, offline (issue 13):
setup.py configures and builds the library and the extension with CMake in its own folder
(BUILD/pip-src/build-pip, next to a synchronised copy of the source tree so that the tree stays clean).

Cost: the first run compiles the whole library and the module (several minutes on two cores; ~2 s of
ccache lookups per file when ccache has them); the folder is kept, so a rerun only checks and relinks
(~15 s). ctest labels `pip;slow` (tests/CMakeLists.txt): `ctest -LE slow` leaves it out."""
import os
import shutil

import pytest

from piputil import BUILD, copy_source, pip_install


def test_pip_install_from_scratch(tmp_path):
    if shutil.which("cmake") is None:
        pytest.skip("cmake is not installed")
    src = os.path.join(BUILD, "pip-src")
    copy_source(src)
    env = {}
    if shutil.which("ccache"):
        env["CMAKE_ARGS"] = os.environ.get("CMAKE_ARGS", "") + " -DCMAKE_CXX_COMPILER_LAUNCHER=ccache"
    target = tmp_path / "site"
    target.mkdir()
    pip_install(src, target, env)
    assert os.path.exists(os.path.join(src, "build-pip", "CMakeCache.txt"))

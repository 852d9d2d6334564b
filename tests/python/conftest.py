"""pytest set-up for the Python module's tests (tests/python, run by ctest: tests/CMakeLists.txt).

ctest puts the build tree's package first on PYTHONPATH (BUILD/python) and gives the command-line
program's path in SCANBOUND_CLI, whose --json output is the C++ library's result the Python values are
compared with.
"""
import json
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("SCANBOUND_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


@pytest.fixture(scope="session")
def cli():
    """Runs the scanbound program with arguments and returns its --json output as a dict."""
    exe = os.environ.get("SCANBOUND_CLI")
    if not exe or not os.path.exists(exe):
        pytest.skip("SCANBOUND_CLI is not set to the built scanbound program")

    def run(*args):
        out = subprocess.run([exe, *args, "--json"], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)

    return run


@pytest.fixture(scope="session")
def source_dir():
    return os.path.abspath(SOURCE_DIR)

"""Builds the Python package scanbound with CMake (docs/python.md).

    /usr/bin/python3 -m pip install --no-build-isolation .            # into Debian's python3
    /usr/bin/python3 -m pip install --no-build-isolation --no-deps --target DIR .

The extension is CMake's target scanbound_python (python/CMakeLists.txt) in a configure of its own with
the tests, the command-line program and the examples off; CMAKE_ARGS (environment) adds CMake arguments,
e.g. CMAKE_ARGS=-DCMAKE_CXX_COMPILER_LAUNCHER=ccache. SCANBOUND_PIP_BUILD_DIR names the CMake build folder
(default build-pip/); when it is an already configured one (the normal build/), it is only built, not
reconfigured, so its objects are reused. Offline: nothing is downloaded.
"""
import glob
import os
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))


def version():
    with open(os.path.join(HERE, "CMakeLists.txt"), encoding="utf-8") as f:
        return re.search(r"project\(scanbound VERSION ([0-9.]+)", f.read()).group(1)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        # A CMake build folder next to build/ (same depth: ccache's CCACHE_BASEDIR then finds the same
        # relative paths and reuses the objects of the normal build); SCANBOUND_PIP_BUILD_DIR overrides it.
        build = os.path.abspath(os.environ.get("SCANBOUND_PIP_BUILD_DIR", os.path.join(HERE, "build-pip")))
        cmd = ["cmake", "-S", HERE, "-B", build, "-DCMAKE_BUILD_TYPE=Release", f"-DPython3_EXECUTABLE={sys.executable}",
               "-DSCANBOUND_BUILD_PYTHON=ON", "-DSCANBOUND_BUILD_TESTS=OFF", "-DSCANBOUND_BUILD_CLI=OFF",
               "-DSCANBOUND_BUILD_EXAMPLES=OFF", "-DSCANBOUND_INSTALL=OFF"]
        try:  # Debian's python3-pybind11 knows where pybind11-dev's CMake package is
            import pybind11
            cmd.append(f"-Dpybind11_DIR={pybind11.get_cmake_dir()}")
        except ImportError:
            pass
        if shutil.which("ninja"):
            cmd += ["-G", "Ninja"]
        cmd += shlex.split(os.environ.get("CMAKE_ARGS", ""))
        # An existing configured build folder (SCANBOUND_PIP_BUILD_DIR=build, the normal build) is only built:
        # configuring it with the options above would turn its tests and CLI off.
        reuse = "SCANBOUND_PIP_BUILD_DIR" in os.environ and os.path.exists(os.path.join(build, "CMakeCache.txt"))
        if not reuse:
            subprocess.check_call(cmd)
        subprocess.check_call(["cmake", "--build", build, "--target", "scanbound_python", "-j", str(os.cpu_count() or 1)])
        built = glob.glob(os.path.join(build, "python", "scanbound", "_scanbound*.so"))
        if len(built) != 1:
            raise RuntimeError(f"setup.py: expected one built module in {build}/python/scanbound, found {built}")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built[0], target)


setup(
    name="scanbound",
    version=version(),
    description="Dynamic deviation of contact scanning probes and the fastest scan within a tolerance",
    license="MIT",
    packages=["scanbound"],
    package_dir={"scanbound": "python/scanbound"},
    ext_modules=[CMakeExtension("scanbound._scanbound")],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    install_requires=["numpy"],
    options={"build": {"build_base": "build-python"}},
    zip_safe=False,
)

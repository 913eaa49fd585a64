"""pip's build of the package mdem: the pure-Python layer from python/mdem/, and the _core
extension module built by CMake (python/CMakeLists.txt, Debian's pybind11) for the
interpreter that runs pip. Nothing is downloaded: build with --no-build-isolation, so that
pip uses Debian's setuptools and wheel (pyproject.toml has the commands)."""

import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(mdem VERSION ([0-9.]+)", text).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                        "-DMDEM_BUILD_TESTS=OFF", "-DMDEM_BUILD_BENCH=OFF",
                        "-DMDEM_BUILD_PYTHON=ON", f"-DPython_EXECUTABLE={sys.executable}"],
                       check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "mdem_python", "-j",
                        str(os.cpu_count() or 1)], check=True)
        built = next((build / "python" / "mdem").glob("_core*.so"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)


setup(
    version=project_version(),
    package_dir={"": "python"},
    packages=["mdem"],
    ext_modules=[Extension("mdem._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
)

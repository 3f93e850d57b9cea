"""Builds formtune._formtune with the project's CMake (pyproject.toml has the metadata).

The version is project(formtune VERSION ...) of CMakeLists.txt, the one place
it is written (the program, the CMake package and formtune.__version__ read it).

The extension is the CMake target _formtune (python/CMakeLists.txt), configured
without tests, benchmarks or MPI for the interpreter running this build, and
copied where setuptools puts extensions. FORMTUNE_CMAKE_ARGS adds configure
arguments; FORMTUNE_BUILD_JOBS sets the parallel build (default: all cores).
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def cmake_version():
    """The VERSION of CMakeLists.txt's project(formtune ...)."""
    text = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r"^project\(formtune VERSION ([0-9]+\.[0-9]+\.[0-9]+)\b", text, re.MULTILINE)
    if not match:
        raise RuntimeError("CMakeLists.txt: no project(formtune VERSION x.y.z)")
    return match.group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = Path(self.build_temp).resolve() / "cmake"
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
            "-DFORMTUNE_BUILD_TESTS=OFF", "-DFORMTUNE_BUILD_BENCHMARKS=OFF", "-DFORMTUNE_WITH_MPI=OFF",
            "-DFORMTUNE_BUILD_PYTHON=ON", f"-DPython3_EXECUTABLE={sys.executable}",
        ]
        if shutil.which("ccache"):
            configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        configure += shlex.split(os.environ.get("FORMTUNE_CMAKE_ARGS", ""))
        subprocess.run(configure, check=True)
        jobs = os.environ.get("FORMTUNE_BUILD_JOBS", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "_formtune", "-j", jobs], check=True)
        built = sorted((build_dir / "python" / "formtune").glob("_formtune*.so"))
        if not built:
            raise RuntimeError(f"the CMake build made no _formtune module in {build_dir}")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


setup(version=cmake_version(), ext_modules=[Extension("formtune._formtune", sources=[])],
      cmdclass={"build_ext": CMakeBuild})

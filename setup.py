"""Builds the toothprep Python package: CMake builds the pybind11 module toothprep._toothprep (python/)
for the interpreter running this file; setuptools packages it with python/toothprep/ (the pure-Python
part, type stubs, py.typed). `pip install --no-build-isolation .` is the documented way (docs: README).

Environment: TOOTHPREP_JOBS (parallel compile jobs), TOOTHPREP_CMAKE_ARGS (extra configure arguments),
TOOTHPREP_PYTHON_BUILD_DIR (reuse a configured CMake build folder instead of a fresh one)."""
import os
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(ROOT, "python"))
from toothprep_build import missing_build_tool  # noqa: E402


def project_version() -> str:
    text = open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8").read()
    m = re.search(r"project\(toothprep\s+VERSION\s+([0-9.]+)", text)
    if not m:
        raise SystemExit("toothprep: no project(toothprep VERSION x.y.z) in CMakeLists.txt")
    return m.group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        problem = missing_build_tool()
        if problem:
            raise SystemExit(problem)
        target = os.path.abspath(self.get_ext_fullpath(ext.name))
        reuse = os.environ.get("TOOTHPREP_PYTHON_BUILD_DIR")
        build = os.path.abspath(reuse) if reuse else os.path.join(os.path.abspath(self.build_temp), "cmake")
        jobs = os.environ.get("TOOTHPREP_JOBS", str(os.cpu_count() or 1))
        if not reuse:
            args = [
                "cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                "-DTOOTHPREP_BUILD_TESTS=OFF", "-DTOOTHPREP_BUILD_APPS=OFF", "-DTOOTHPREP_BUILD_EXAMPLES=OFF",
                "-DTOOTHPREP_BUILD_BENCHMARKS=OFF", "-DTOOTHPREP_BUILD_PYTHON=ON", f"-DPython_EXECUTABLE={sys.executable}",
            ]
            if shutil.which("ccache"):
                args.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
            args += shlex.split(os.environ.get("TOOTHPREP_CMAKE_ARGS", ""))
            subprocess.check_call(args)
        subprocess.check_call(["cmake", "--build", build, "--target", "toothprep_python", "-j", jobs])
        built = os.path.join(build, "python", "toothprep", os.path.basename(target))
        if not os.path.isfile(built):
            raise SystemExit(f"toothprep: the build did not produce {built} (was {build} configured for {sys.executable}?)")
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built, target)


setup(
    version=project_version(),
    packages=["toothprep"],
    package_dir={"toothprep": "python/toothprep"},
    package_data={"toothprep": ["py.typed", "*.pyi"]},
    ext_modules=[Extension("toothprep._toothprep", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)

"""The in-tree PEP 517 build backend of the toothprep Python package: setuptools' own backend, taken from
the interpreter's site-packages when pip's isolated build environment has none (an offline machine
cannot download it), plus the checks of what the build needs, each failing with one line that names the
Debian package to install."""
from __future__ import annotations

import glob
import os
import shutil
import sys
import sysconfig
from typing import Callable, Optional


def _system_site_dirs() -> list[str]:
    """The interpreter's own site-packages (outside pip's isolated environment), Debian's included."""
    base = sys.base_prefix
    ver = f"{sys.version_info.major}.{sys.version_info.minor}"
    dirs = [
        sysconfig.get_path("purelib", vars={"base": base, "platbase": base}),
        os.path.join(base, "lib", "python3", "dist-packages"),
        os.path.join(base, "local", "lib", f"python{ver}", "dist-packages"),
        os.path.join(base, "lib", f"python{ver}", "site-packages"),
    ]
    return [d for d in dirs if d and os.path.isdir(d)]


try:
    from setuptools import build_meta as _backend
except ImportError:  # pip's build isolation without network: use the interpreter's setuptools
    sys.path.extend(d for d in _system_site_dirs() if d not in sys.path)
    try:
        from setuptools import build_meta as _backend
    except ImportError:
        raise SystemExit("toothprep: setuptools is missing: install Debian's python3-setuptools (apt-get install python3-setuptools)")


def missing_build_tool(
    which: Callable[[str], Optional[str]] = shutil.which,
    python_include: Optional[str] = None,
    pybind11_dirs: Optional[list[str]] = None,
) -> Optional[str]:
    """None when the build can run, else one line naming the Debian package to install."""
    if os.environ.get("TOOTHPREP_PYTHON_BUILD_DIR"):
        return None  # a configured CMake build is reused: it had everything
    if which("cmake") is None:
        return "toothprep: CMake is missing: install Debian's cmake (apt-get install cmake)"
    if which("c++") is None and which("g++") is None and which("clang++") is None and not os.environ.get("CXX"):
        return "toothprep: no C++ compiler: install Debian's build-essential (apt-get install build-essential)"
    include = python_include if python_include is not None else sysconfig.get_paths()["include"]
    if not os.path.isfile(os.path.join(include, "Python.h")):
        return f"toothprep: Python.h is missing for {sys.executable}: install Debian's python3-dev (apt-get install python3-dev)"
    if pybind11_dirs is None:
        pybind11_dirs = glob.glob("/usr/lib/cmake/pybind11") + glob.glob("/usr/share/cmake/pybind11") + glob.glob("/usr/local/lib/cmake/pybind11")
        if os.environ.get("pybind11_DIR"):
            pybind11_dirs.append(os.environ["pybind11_DIR"])
        try:
            import pybind11  # type: ignore[import]

            pybind11_dirs.append(pybind11.get_cmake_dir())
        except ImportError:
            pass
    if not any(os.path.isfile(os.path.join(d, "pybind11Config.cmake")) for d in pybind11_dirs):
        return "toothprep: pybind11 is missing: install Debian's pybind11-dev (apt-get install pybind11-dev)"
    try:
        import numpy  # noqa: F401
    except ImportError:
        return f"toothprep: NumPy is missing for {sys.executable}: install Debian's python3-numpy (apt-get install python3-numpy)"
    return None


def _check() -> None:
    problem = missing_build_tool()
    if problem:
        raise SystemExit(problem)


def get_requires_for_build_wheel(config_settings=None):  # type: ignore[no-untyped-def]
    return []


def get_requires_for_build_sdist(config_settings=None):  # type: ignore[no-untyped-def]
    return []


def get_requires_for_build_editable(config_settings=None):  # type: ignore[no-untyped-def]
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):  # type: ignore[no-untyped-def]
    return _backend.prepare_metadata_for_build_wheel(metadata_directory, config_settings)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):  # type: ignore[no-untyped-def]
    _check()
    return _backend.build_wheel(wheel_directory, config_settings, metadata_directory)


def build_sdist(sdist_directory, config_settings=None):  # type: ignore[no-untyped-def]
    return _backend.build_sdist(sdist_directory, config_settings)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):  # type: ignore[no-untyped-def]
    _check()
    return _backend.build_editable(wheel_directory, config_settings, metadata_directory)

"""The installed package: type stubs shipped and right (mypy's stubtest against the compiled module,
stubgen's names all in the stub, mypy accepting typical use and rejecting wrong types), py.typed, and the
one-line messages of the build when a Debian package is missing."""
import os
import pathlib
import subprocess
import sys
import tempfile

import pytest

import toothprep as tp

PKG = pathlib.Path(tp.__file__).resolve().parent
SOURCE = pathlib.Path(__file__).resolve().parents[2]


def run(*args, cwd=None):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=cwd)


def test_the_tests_see_the_installed_package():
    if os.environ.get("TOOTHPREP_EXPECT_INSTALLED"):
        assert "site-packages" in str(PKG), f"toothprep was imported from {PKG}, not from the installed package"


def test_stubs_and_py_typed_are_shipped():
    assert (PKG / "py.typed").is_file()
    assert (PKG / "_toothprep.pyi").is_file()


def test_stubtest_finds_the_stubs_match_the_module():
    with tempfile.TemporaryDirectory() as d:
        r = run("-m", "mypy.stubtest", "toothprep._toothprep", "--ignore-missing-stub",
                "--allowlist", str(SOURCE / "python" / "stubtest-allowlist.txt"), cwd=d)
    assert r.returncode == 0, r.stdout + r.stderr


def test_every_name_stubgen_sees_is_in_the_stub():
    with tempfile.TemporaryDirectory() as d:
        # Debian's mypy is compiled (mypyc): `python -m mypy.stubgen` has no code object, so call its main.
        r = run("-c", "import sys; from mypy.stubgen import main; main(sys.argv[1:])", "-m", "toothprep._toothprep", "-o", d, cwd=d)
        assert r.returncode == 0, r.stdout + r.stderr
        generated = (pathlib.Path(d) / "toothprep" / "_toothprep.pyi").read_text()
    shipped = (PKG / "_toothprep.pyi").read_text()
    import re

    names = set(re.findall(r"^(?:def|class) (\w+)", generated, re.M))
    assert names, generated[:400]
    missing = sorted(n for n in names if not re.search(rf"^(?:def|class) {n}\b", shipped, re.M))
    assert not missing, f"names the module has but the shipped stub lacks: {missing}"


GOOD = '''
import pathlib
import numpy as np
import numpy.typing as npt
import toothprep as tp

def run(path: pathlib.Path) -> float:
    V, F = tp.read_mesh(path)
    c: tp.Cutter = tp.Cutter("856-016")
    hits: npt.NDArray[np.bool_] = tp.drop_cutter(c, tp.ContactMesh(V, F), np.zeros((2, 2)))["hit"]
    p: tp.Plan = tp.plan(V, F, tooth=36, outward=[0.0, 1.0, 0.0])
    s: tp.PlanSafety = tp.check_plan(p, V, F)
    ok: bool = s.safe and bool(hits.all())
    return p.total_time_s + float(p.points.sum()) + (1.0 if ok else 0.0)
'''

BAD = '''
import toothprep as tp
V, F = tp.read_mesh(3.5)
tp.plan(V, F, tooth=36, outward=[0, 1, 0]).no_such_attribute
'''


def mypy(code):
    with tempfile.TemporaryDirectory() as d:
        f = pathlib.Path(d) / "use.py"
        f.write_text(code)
        return run("-m", "mypy", "--strict", "--no-incremental", "--cache-dir", os.path.join(d, "cache"), str(f), cwd=d)


def test_mypy_accepts_typical_use():
    r = mypy(GOOD)
    assert r.returncode == 0, r.stdout + r.stderr


def test_mypy_rejects_wrong_types():
    r = mypy(BAD)
    assert r.returncode == 1
    assert 'Argument 1 to "read_mesh" has incompatible type "float"' in r.stdout
    assert '"Plan" has no attribute "no_such_attribute"' in r.stdout


def build_support():
    sys.path.insert(0, str(SOURCE / "python"))
    try:
        import toothprep_build
    finally:
        sys.path.pop(0)
    return toothprep_build


@pytest.mark.parametrize(
    "missing, message",
    [
        ("cmake", "toothprep: CMake is missing: install Debian's cmake (apt-get install cmake)"),
        ("pybind11", "toothprep: pybind11 is missing: install Debian's pybind11-dev (apt-get install pybind11-dev)"),
        ("python-dev", "install Debian's python3-dev (apt-get install python3-dev)"),
        ("compiler", "toothprep: no C++ compiler: install Debian's build-essential (apt-get install build-essential)"),
    ],
)
def test_build_names_the_debian_package_that_is_missing(missing, message, monkeypatch, tmp_path):
    b = build_support()
    monkeypatch.delenv("TOOTHPREP_PYTHON_BUILD_DIR", raising=False)
    monkeypatch.delenv("CXX", raising=False)
    tools = {"cmake": "/usr/bin/cmake", "c++": "/usr/bin/c++"}
    if missing == "cmake":
        del tools["cmake"]
    if missing == "compiler":
        del tools["c++"]
    include = str(tmp_path) if missing == "python-dev" else None
    pyb = [str(tmp_path)] if missing == "pybind11" else None
    if missing != "pybind11":
        (tmp_path / "pybind11Config.cmake").write_text("")
        pyb = [str(tmp_path)]
    got = b.missing_build_tool(which=tools.get, python_include=include, pybind11_dirs=pyb)
    assert got is not None and message in got
    assert "\n" not in got  # one line


def test_build_finds_everything_on_this_machine():
    b = build_support()
    assert b.missing_build_tool() is None

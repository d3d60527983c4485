"""The wheel as a user gets it (``make wheel`` builds it into ``dist/``; ``make test`` builds it
first): its file list is the package, the extension, the scenario and study files and the 3D
player's three.js bundle with its licence, and nothing else from the repository; installed into
a fresh virtual environment with no Rust toolchain on the PATH, it imports, computes, writes a
3D player and a report section (``wheel/smoke.py``)."""

import glob
import os
import subprocess
import sys
import tomllib
import zipfile

import pytest

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
with open(os.path.join(ROOT, "Cargo.toml"), "rb") as _f:
    VERSION = tomllib.load(_f)["workspace"]["package"]["version"]  # the one version (test_version.py)


def _wheel() -> str:
    wheels = glob.glob(os.path.join(ROOT, "dist", "xjoint-*.whl"))
    if len(wheels) != 1:
        pytest.fail(f"expected one wheel in dist/ (make wheel builds it), found {wheels}")
    return wheels[0]


def _expected_package_files() -> set[str]:
    """The package's files in the checkout, as the wheel names them, and the example files."""
    names = set()
    for dirpath, dirnames, filenames in os.walk(os.path.join(ROOT, "python", "xjoint")):
        dirnames[:] = [d for d in dirnames if d not in ("__pycache__", "examples")]
        for f in filenames:
            if f.endswith((".py", ".pyi")) or f == "py.typed":
                names.add(os.path.relpath(os.path.join(dirpath, f), os.path.join(ROOT, "python")))
    for pattern in ("*.toml", "studies/*.toml"):
        for path in glob.glob(os.path.join(ROOT, "examples", pattern)):
            names.add("xjoint/examples/" + os.path.relpath(path, os.path.join(ROOT, "examples")))
    names |= {"xjoint/_vendor/xjoint-three.js", "xjoint/_vendor/three-LICENSE"}  # the 3D player's three.js (make vendor)
    return names


@pytest.mark.wheel
def test_the_wheel_holds_the_package_and_the_examples_only():
    path = _wheel()
    name = os.path.basename(path)
    assert name.startswith(f"xjoint-{VERSION}-cp311-abi3-") and name.endswith(".whl"), name  # one wheel for CPython >= 3.11
    with zipfile.ZipFile(path) as zf:
        files = set(zf.namelist())
        metadata = zf.read(f"xjoint-{VERSION}.dist-info/METADATA").decode()
        entry_points = zf.read(f"xjoint-{VERSION}.dist-info/entry_points.txt").decode()
    info = {f for f in files if f.startswith(f"xjoint-{VERSION}.dist-info/")}
    extension = {f for f in files if f.startswith("xjoint/_native") and f.endswith(".so")}
    assert extension == {"xjoint/_native.abi3.so"}, extension
    assert files - info - extension == _expected_package_files()
    dist_info = f"xjoint-{VERSION}.dist-info"
    assert {f"{dist_info}/licenses/LICENSE-MIT", f"{dist_info}/licenses/LICENSE-APACHE",
            f"{dist_info}/METADATA", f"{dist_info}/WHEEL", f"{dist_info}/RECORD"} <= info
    assert all(f.endswith((".json", "METADATA", "WHEEL", "RECORD", ".txt")) or "/licenses/" in f for f in info), info
    assert "Requires-Python: >=3.11" in metadata and "License-Expression: MIT OR Apache-2.0" in metadata
    assert "xjoint=xjoint.cli:main" in entry_points.replace(" ", "")


@pytest.mark.wheel
def test_the_wheel_runs_in_a_fresh_environment_without_rust(tmp_path):
    path = _wheel()
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = str(venv / "bin" / "python")
    # only the environment and the system's folders: no ~/.cargo/bin, no .venv of the checkout
    env = {"PATH": f"{venv / 'bin'}:/usr/local/bin:/usr/bin:/bin", "HOME": os.environ.get("HOME", str(tmp_path)),
           "MUJOCO_GL": "egl", "MPLBACKEND": "Agg", "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    # the wheel's dependencies at the versions the development lock pins (the day's newest could differ)
    constraints = tmp_path / "constraints.txt"
    constraints.write_text(subprocess.run([sys.executable, os.path.join(ROOT, "tools", "lock.py"), "constraints"],
                                          check=True, capture_output=True, text=True).stdout)
    subprocess.run([python, "-m", "pip", "install", "--quiet", "-c", str(constraints), path], check=True, env=env, cwd=tmp_path)
    smoke = subprocess.run([python, "-u", os.path.join(os.path.dirname(__file__), "wheel", "smoke.py"), str(tmp_path)],
                           env=env, cwd=tmp_path, capture_output=True, text=True)
    assert smoke.returncode == 0, smoke.stdout + smoke.stderr
    lines = smoke.stdout.splitlines()
    assert [line.split(":")[0] for line in lines if not line.startswith("wrote ")] == [
        "import", "examples", "preset", "equilibrium", "controller step", "simulation", "3d player", "report"], smoke.stdout
    assert str(venv) in lines[0]

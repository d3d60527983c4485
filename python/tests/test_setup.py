"""The set-up a fresh clone runs: the Python lock agrees with pyproject.toml (and says so clearly
when it does not), the README's table of pins is the lock's, and every cargo call of the Makefile
and of CI runs the pinned toolchain with Cargo.lock as committed (--locked), and the 3D player's
JavaScript comes from its npm lock (web/package-lock.json)."""

import os
import re
import shutil
import subprocess
import sys
import tomllib

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
LOCK_TOOL = os.path.join(ROOT, "tools", "lock.py")


def _pins() -> dict[str, str]:
    """name -> version of the lock, for Python 3.11 (the first pin of a name locked under markers
    is the one for the oldest Python, as uv writes them)."""
    out = subprocess.run([sys.executable, LOCK_TOOL, "constraints"], check=True, capture_output=True, text=True).stdout
    pins: dict[str, str] = {}
    for line in out.splitlines():
        name, rest = line.split("==", 1)
        version, _, marker = rest.partition(";")
        if not marker or "< '3.12'" in marker or "== '3.11" in marker:
            pins.setdefault(name, version.strip())
    return pins


def test_the_lock_agrees_with_pyproject():
    result = subprocess.run([sys.executable, LOCK_TOOL, "check"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_a_dependency_added_without_make_lock_is_refused_with_the_fix(tmp_path):
    """A copy of the project's set-up files with one dependency more in pyproject.toml."""
    (tmp_path / "tools").mkdir()
    shutil.copy(LOCK_TOOL, tmp_path / "tools" / "lock.py")
    shutil.copy(os.path.join(ROOT, "requirements.lock"), tmp_path / "requirements.lock")
    text = open(os.path.join(ROOT, "pyproject.toml")).read()
    assert 'dependencies = ["numpy' in text
    (tmp_path / "pyproject.toml").write_text(text.replace('dependencies = ["numpy', 'dependencies = ["rich>=13", "numpy', 1))
    result = subprocess.run([sys.executable, str(tmp_path / "tools" / "lock.py"), "check"], capture_output=True, text=True)
    assert result.returncode == 1
    assert "requirements.lock does not match pyproject.toml (rich is in pyproject.toml but not in the lock)" in result.stderr
    assert "make lock" in result.stderr


def test_the_readme_names_the_versions_the_lock_pins():
    readme = open(os.path.join(ROOT, "README.md")).read()
    table = readme.split("<!-- pins: begin -->")[1].split("<!-- pins: end -->")[0]
    rows = dict(re.findall(r"^\| ([^|]+?) \| ([^|]+?) \|$", table, re.M)[2:])  # past the header and the rule
    with open(os.path.join(ROOT, "rust-toolchain.toml"), "rb") as f:
        assert rows.pop("Rust toolchain") == tomllib.load(f)["toolchain"]["channel"]
    pins = _pins()
    assert {name: pins.get(name) for name in rows} == rows
    assert {"numpy", "mujoco", "dask", "matplotlib", "mypy", "ruff"} <= set(rows)


def test_every_cargo_call_is_locked_to_cargo_lock():
    with open(os.path.join(ROOT, "rust-toolchain.toml"), "rb") as f:
        toolchain = tomllib.load(f)["toolchain"]
    assert re.fullmatch(r"\d+\.\d+\.\d+", toolchain["channel"]), "an explicit release, not a channel such as stable"
    assert {"rustfmt", "clippy"} <= set(toolchain["components"])
    calls = []
    for name in ("Makefile", os.path.join(".ci", "run")):
        for line in open(os.path.join(ROOT, name)).read().splitlines():
            if line.lstrip().startswith("#") or (name == "Makefile" and not line.startswith("\t")):
                continue  # comments, and the Makefile's rules and help texts (its commands start with a tab)
            # cargo fmt resolves no dependency and takes no --locked
            for call in re.finditer(r"\bcargo (?!fmt\b)[a-z-]+\b[^;&|]*", line):
                calls.append(call.group(0))
                assert "--locked" in call.group(0), f"{name}: {line.strip()}"
    assert len(calls) >= 5, calls
    assert "--locked" in open(os.path.join(ROOT, "Makefile")).read().split("$(MATURIN) build")[1].splitlines()[0]


def test_the_players_javascript_is_pinned_by_its_lock():
    """web/: three.js and esbuild at exact versions, each with its integrity hash in the committed
    lock, installed by `npm ci` (the lock as it is, no install scripts) into an ignored folder."""
    import json

    with open(os.path.join(ROOT, "web", "package.json")) as f:
        wanted = json.load(f)["devDependencies"]
    with open(os.path.join(ROOT, "web", "package-lock.json")) as f:
        packages = json.load(f)["packages"]
    assert set(wanted) == {"three", "esbuild"} and all(re.fullmatch(r"\d+\.\d+\.\d+", v) for v in wanted.values()), wanted
    for name, version in wanted.items():
        assert packages[f"node_modules/{name}"]["version"] == version
    assert all(p["integrity"].startswith("sha512-") for key, p in packages.items() if key), "a package without its hash"
    makefile = open(os.path.join(ROOT, "Makefile")).read()
    npm = [line for line in makefile.splitlines() if line.startswith("\t") and re.search(r"\bnpm\b", line)]
    assert npm and all("cd $(WEB) && npm ci --ignore-scripts" in line for line in npm), npm
    assert "\nWEB := target/web\n" in makefile  # under target/, which git ignores

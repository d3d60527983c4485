"""The Python lock of the development environment: requirements.lock.

pyproject.toml keeps version ranges (the package is a library: its users' environments decide);
what `make` installs into .venv for building, linting, tests, docs and the demo comes from
requirements.lock, with exact versions and hashes, compiled by uv from pyproject.toml's runtime
dependencies, extras and dependency groups. The lock's header holds a digest of those inputs, so
that a change to pyproject.toml's dependencies without `make lock` is caught before anything is
installed.

    python tools/lock.py write [--uv PATH]   compile requirements.lock again (make lock)
    python tools/lock.py check               exit 1 with the reason if pyproject.toml and the lock disagree
    python tools/lock.py pin NAME            print NAME's locked requirement with its hashes (bootstraps uv)
    python tools/lock.py constraints         print name==version for every locked package

Runs on the interpreter that makes the venv (stdlib only: tomllib, hashlib).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tomllib

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
PYPROJECT = os.path.join(ROOT, "pyproject.toml")
LOCK = os.path.join(ROOT, "requirements.lock")
DIGEST_LINE = "# pyproject-digest: sha256:"
FIX = "run `make lock` (compiles requirements.lock from pyproject.toml), then `make test`, and commit both files"


def _canonical(name: str) -> str:
    """PEP 503's normalised name."""
    return re.sub(r"[-_.]+", "-", name).lower()


def _inputs() -> dict:
    """What the lock is compiled from: the parts of pyproject.toml that name dependencies."""
    with open(PYPROJECT, "rb") as f:
        project = tomllib.load(f)
    meta = project.get("project", {})
    return {"requires-python": meta.get("requires-python"), "dependencies": meta.get("dependencies", []),
            "optional-dependencies": meta.get("optional-dependencies", {}),
            "dependency-groups": project.get("dependency-groups", {})}


def _digest(inputs: dict) -> str:
    return hashlib.sha256(json.dumps(inputs, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _requirement_names(inputs: dict) -> set[str]:
    """Every distribution pyproject.toml names (extras such as dask[distributed] name dask)."""
    specs = list(inputs["dependencies"])
    for group in (inputs["optional-dependencies"], inputs["dependency-groups"]):
        for items in group.values():
            specs += [s for s in items if isinstance(s, str)]  # an include-group entry is a table
    return {_canonical(re.match(r"\s*([A-Za-z0-9][A-Za-z0-9._-]*)", s).group(1)) for s in specs}


def _locked() -> dict[str, list[str]]:
    """The lock's requirement blocks (the pin line and its hashes) by name; a package locked at two
    versions under environment markers has two blocks."""
    blocks: dict[str, list[list[str]]] = {}
    current: list[str] | None = None
    with open(LOCK) as f:
        for line in f.read().splitlines():
            first = re.match(r"([A-Za-z0-9][A-Za-z0-9._-]*)", line)
            if first:
                current = [line]
                blocks.setdefault(_canonical(first.group(1)), []).append(current)
            elif current is not None and line.lstrip().startswith("--hash="):
                current.append(line)
            else:
                current = None
    return {name: ["\n".join(block) for block in entries] for name, entries in blocks.items()}


def check() -> int:
    if not os.path.exists(LOCK):
        print(f"error: requirements.lock is missing: {FIX}", file=sys.stderr)
        return 1
    inputs = _inputs()
    with open(LOCK) as f:
        recorded = next((line[len(DIGEST_LINE):].strip() for line in f if line.startswith(DIGEST_LINE)), None)
    if recorded == _digest(inputs):
        return 0
    missing = sorted(_requirement_names(inputs) - set(_locked()))
    reason = (f"{', '.join(missing)} {'is' if len(missing) == 1 else 'are'} in pyproject.toml but not in the lock" if missing
              else "pyproject.toml's dependencies, extras or dependency groups changed since the lock was compiled")
    print(f"error: requirements.lock does not match pyproject.toml ({reason}): {FIX}.", file=sys.stderr)
    return 1


def write(uv: str) -> int:
    inputs = _inputs()
    groups = [a for g in inputs["dependency-groups"] for a in ("--group", f"pyproject.toml:{g}")]
    command = [uv, "pip", "compile", "pyproject.toml", "--all-extras", *groups, "--universal", "--generate-hashes",
               "--no-header", "--quiet"]
    body = subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    version = subprocess.run([uv, "--version"], check=True, capture_output=True, text=True).stdout.split()[1]
    header = ("# requirements.lock: the exact versions and hashes that `make` installs into .venv (build, lint, tests,\n"
              f"# docs, demo). Compiled by `make lock` (uv {version} pip compile --universal --generate-hashes) from\n"
              "# pyproject.toml's dependencies, extras and dependency groups: do not edit by hand.\n"
              f"{DIGEST_LINE}{_digest(inputs)}\n")
    with open(LOCK + ".tmp", "w") as f:
        f.write(header + body)
    os.replace(LOCK + ".tmp", LOCK)
    print(f"wrote requirements.lock ({sum(len(v) for v in _locked().values())} pins)")
    return 0


def pin(name: str) -> int:
    blocks = _locked().get(_canonical(name))
    if not blocks or len(blocks) != 1:
        print(f"error: requirements.lock has {len(blocks or [])} pins of {name}, expected one: {FIX}", file=sys.stderr)
        return 1
    print(re.sub(r" ;.*? \\$", " \\\\", blocks[0], count=1, flags=re.M))
    return 0


def constraints() -> int:
    for blocks in _locked().values():
        for block in blocks:
            print(block.splitlines()[0].rstrip(" \\"))
    return 0


def main(argv: list[str]) -> int:
    if argv[:1] == ["check"]:
        return check()
    if argv[:1] == ["write"]:
        uv = argv[argv.index("--uv") + 1] if "--uv" in argv else shutil.which("uv")
        if uv is None:
            print("error: uv not found (make lock installs it into .venv first)", file=sys.stderr)
            return 1
        return write(uv)
    if argv[:1] == ["pin"] and len(argv) == 2:
        return pin(argv[1])
    if argv[:1] == ["constraints"]:
        return constraints()
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

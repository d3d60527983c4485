"""One version number: the workspace Cargo.toml's. maturin gives it to the wheel's metadata, the
extension compiles it in (``xjoint.__version__``, ``xjoint --version``); the C header's
``XJ_VERSION`` and CITATION.cff are checked against it here, and no other tracked file may write
it out (a second copy would drift)."""

import importlib.metadata
import os
import re
import subprocess
import sys
import tomllib

import xjoint

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))


def _workspace_version() -> str:
    with open(os.path.join(ROOT, "Cargo.toml"), "rb") as f:
        return tomllib.load(f)["workspace"]["package"]["version"]


def test_the_package_and_the_cli_report_the_workspace_version():
    version = _workspace_version()
    assert xjoint.__version__ == version
    assert importlib.metadata.version("xjoint") == version
    cli = subprocess.run([sys.executable, "-m", "xjoint.cli", "--version"], capture_output=True, text=True, check=True)
    assert cli.stdout.strip() == f"xjoint {version}"


def test_the_c_header_and_the_citation_carry_the_workspace_version():
    version = _workspace_version()
    with open(os.path.join(ROOT, "crates", "xjoint-c", "include", "xjoint.h")) as f:
        assert re.search(r'^#define XJ_VERSION "([^"]+)"$', f.read(), re.M).group(1) == version
    with open(os.path.join(ROOT, "CITATION.cff")) as f:
        assert re.search(r"^version: (\S+)$", f.read(), re.M).group(1) == version


def test_no_other_tracked_file_writes_the_version_out():
    version = _workspace_version()
    # the locks pin other packages (one may be at the same number); the CHANGELOG's headings are history
    allowed = {"Cargo.toml", "Cargo.lock", "requirements.lock", "CHANGELOG.md", "CITATION.cff",
               "crates/xjoint-c/include/xjoint.h"}
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    pattern = re.compile(rf"(?<![\d.]){re.escape(version)}(?![\d.])")
    copies = []
    for name in sorted(set(files) - allowed):
        path = os.path.join(ROOT, name)
        if not os.path.isfile(path):
            continue
        with open(path, "rb") as f:
            text = f.read().decode("utf-8", errors="replace")
        copies += [f"{name}:{text.count(chr(10), 0, m.start()) + 1}" for m in pattern.finditer(text)]
    assert copies == [], f"the version {version} is written out in {copies}: derive it from Cargo.toml instead"

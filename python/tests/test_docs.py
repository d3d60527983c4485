"""The API reference as Sphinx builds it (``make docs``): its pages show public modules only and
readable types. ``docs/generate.py --check`` runs :func:`check_pages` on the whole site after
``make docs``; here a small site of the pages that had each problem (NumPy's ArrayLike and
NDArray expanded, an alias's forward reference, an attribute's prose read as its type, a default
written as ``<class '_native.XjointError'>``, a private base class, a dict of functions written as
reprs) is built with the same ``docs/conf.py`` and checked; the checker itself fails on each."""

import os
import shutil
import subprocess
import sys

import pytest

DOCS = os.path.join(os.path.dirname(__file__), "..", "..", "docs")
sys.path.insert(0, DOCS)

import generate  # noqa: E402  (docs/generate.py)

#: the modules whose pages showed the problems (one of each kind at least)
PAGES = ("xjoint.robot", "xjoint.control", "xjoint.stability", "xjoint.errors", "xjoint.cli")


def test_the_checker_finds_each_problem(tmp_path):
    """check_pages: a page of a private module, an expanded ArrayLike or NDArray, a forward
    reference, a repr as a default, an attribute's prose as its type, a private name documented,
    in a signature or as a base class; a clean page passes."""
    api = tmp_path / "_generated" / "api"
    api.mkdir(parents=True)

    def page(name, body):
        (api / name).write_text(f"<html><body><article>{body}</article></body></html>")

    sig = '<dt class="sig sig-object py" id="{}">{}</dt>'
    page("00-xjoint.clean.html", sig.format("xjoint.clean.f", "f(alpha: ArrayLike) -&gt; NDArray[float64]")
         + "<p>Bases: <code>object</code></p><p>Runs in xjoint._native (prose may name it).</p>")
    page("01-xjoint._native.html", "<p>the extension</p>")
    page("02-xjoint.a.html", "<dd>alpha (_Buffer | _SupportsArray[dtype[Any]])</dd>")
    page("03-xjoint.b.html", "<dd>ndarray[tuple[Any, ...], <em>dtype</em>[float64]]</dd>")
    page("04-xjoint.c.html", "<dd>TypeAliasForwardRef('ArrayLike') | None</dd>")
    page("05-xjoint.d.html", sig.format("xjoint.d.g", "g(error=&lt;class '_native.XjointError'&gt;)"))
    page("06-xjoint.e.html", '<dl><dt class="field-odd">Type<span class="colon">:</span></dt><dd>prose</dd></dl>')
    page("07-xjoint.f.html", sig.format("xjoint.f._helper", "_helper()") + "<p>Bases: <code>_Controller</code></p>")
    page("08-xjoint.g.html", sig.format("xjoint.g.T", "T: dict[str, Union[int, str]]"))
    problems = generate.check_pages(str(tmp_path))
    assert not [p for p in problems if p.startswith("00-")], problems
    for prefix, what in (("01-", "a page of a private module"), ("02-", "ArrayLike expanded"),
                         ("03-", "NDArray expanded"), ("04-", "forward reference"), ("05-", "a default written as its repr"),
                         ("05-", "a private name in a signature"), ("06-", "prose read as its type"),
                         ("07-", "a private name documented"), ("07-", "a private base class"),
                         ("08-", "typing's long forms")):
        assert any(p.startswith(prefix) and what in p for p in problems), (prefix, what, problems)


@pytest.mark.slow
def test_the_api_pages_have_readable_types_and_no_private_names(tmp_path):
    """Sphinx with docs/conf.py on the generated pages of PAGES: check_pages finds nothing, and the
    types read as the source writes them (ArrayLike, NDArray[float64] | None, PerCoordinate)."""
    src = tmp_path / "src"
    (src / "_generated").mkdir(parents=True)
    shutil.copy(os.path.join(DOCS, "conf.py"), src / "conf.py")
    generate.write_api(str(src / "_generated"))
    api = src / "_generated" / "api"
    for path in api.iterdir():
        if path.suffix == ".rst" and path.stem.split("-", 1)[1] not in PAGES:
            path.unlink()
    assert len(list(api.glob("*.rst"))) == len(PAGES)
    (src / "index.rst").write_text("API\n===\n\n.. toctree::\n   :glob:\n\n   _generated/api/*\n")
    html = tmp_path / "html"
    build = subprocess.run([sys.executable, "-m", "sphinx", "-q", "-b", "html", str(src), str(html)],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    assert generate.check_pages(str(html)) == []
    def text(name):
        import html as html_lib
        import re

        page = (html / "_generated" / "api" / name).read_text()
        return " ".join(html_lib.unescape(re.sub(r"<[^>]+>", "", page)).split())

    robot = text("01-xjoint.robot.html")
    assert "alpha_dot (ArrayLike | None)" in robot and "out (NDArray[float64] | None)" in robot
    control = text("04-xjoint.control.html")
    assert "kp (PerCoordinate | None)" in control and "alias of float | ArrayLike" in control
    assert "Bases: _" not in control and "Its keys: task-ctc, pctc" in control
    assert "error=XjointError" in text("17-xjoint.errors.html")

"""Sphinx configuration of xjoint's documentation (``make docs``; warnings are errors).

The API pages (``_generated/api/``) and the TOML format pages (``_generated/*.rst.inc``) are
written by ``generate.py`` and the tutorials' pictures by ``tutorials/*.py`` before Sphinx runs;
autodoc imports the installed package (the wheel ``make install`` puts into ``.venv``)."""

import re

import xjoint

project = "xjoint"
author = "the xjoint authors"
copyright = "the xjoint authors, MIT OR Apache-2.0"
release = version = xjoint.__version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax"]
exclude_patterns = ["_build", "tutorials/*.py", "**/*.rst.inc", "formats/generated/*"]
templates_path: list[str] = []

autodoc_default_options = {"members": True, "show-inheritance": True, "member-order": "bysource"}
autodoc_typehints = "description"
autodoc_class_signature = "separated"
napoleon_google_docstring = True
napoleon_numpy_docstring = True

try:
    import furo  # noqa: F401

    html_theme = "furo"
except ImportError:  # the Makefile installs furo; a plain Sphinx still builds the pages
    html_theme = "alabaster"
html_title = f"xjoint {release}"
html_static_path: list[str] = []


def _absolute_values(app, what, name, obj, options, lines):
    """The docstrings write absolute values and norms as ``|x|`` and use no RST substitutions:
    a bar outside inline literals and doctest lines is escaped (read as text, not as a
    substitution reference)."""
    for i, line in enumerate(lines):
        if line.lstrip().startswith((">>>", "...")):
            continue
        parts = re.split(r"(``.*?``)", line)
        lines[i] = "".join(p if p.startswith("``") else p.replace("|", "\\|") for p in parts)


def setup(app):
    app.connect("autodoc-process-docstring", _absolute_values)

"""Sphinx configuration of xjoint's documentation (``make docs``; warnings are errors).

The API pages (``_generated/api/``) and the TOML format pages (``_generated/*.rst.inc``) are
written by ``generate.py`` and the tutorials' pictures by ``tutorials/*.py`` before Sphinx runs;
autodoc imports the installed package (the wheel ``make install`` puts into ``.venv``)."""

import xjoint

project = "xjoint"
author = "the xjoint authors"
copyright = "the xjoint authors, MIT OR Apache-2.0"
release = version = xjoint.__version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax"]
exclude_patterns = ["_build", "tutorials/*.py", "**/*.rst.inc"]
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

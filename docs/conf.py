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
# Readable types: the package's aliases by their names, not expanded (NumPy's ArrayLike is a union
# of eight private protocols, NDArray[np.float64] an ndarray[tuple[Any, ...], dtype[float64]]),
# the classes without their module, the defaults as written (``XjointError``, not
# ``<class '_native.XjointError'>``). generate.py --check fails on a page that still has them.
autodoc_type_aliases = {"ArrayLike": "ArrayLike", "NDArray": "NDArray", "Array": "NDArray[float64]",
                        # the package's own aliases (their pages say what they are)
                        "PerCoordinate": "PerCoordinate", "MapStar": "MapStar", "Progress": "Progress",
                        # a private class in a public signature, by what it is
                        "_PolesAttribute": "poles"}
python_use_unqualified_type_names = True
autodoc_preserve_defaults = True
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


def _alias_names() -> None:
    """Sphinx (9.0) evaluates an annotation with the aliases above as ``TypeAliasForwardRef``
    objects, which it writes by name alone, but ``Alias | None`` as
    ``TypeAliasForwardRef('Alias') | None`` (its repr) and ``NDArray[np.bool_]`` not at all (not
    subscriptable: the whole signature falls back to the source's strings): the alias written as
    its name, and subscripted into a new name (``NDArray[bool]``)."""
    from sphinx.util.inspect import TypeAliasForwardRef

    def subscript(alias, item):
        items = item if isinstance(item, tuple) else (item,)
        names = [getattr(i, "name", None) or getattr(i, "__name__", None) or str(i) for i in items]
        return TypeAliasForwardRef(f"{alias.name}[{', '.join(n.removeprefix('numpy.') for n in names)}]")

    TypeAliasForwardRef.__repr__ = lambda alias: alias.name
    TypeAliasForwardRef.__getitem__ = subscript


_alias_names()


def _napoleon_but_not_attributes(app):
    """Napoleon reads an attribute's docstring as "type: description"; the package's attribute,
    data and property docstrings are prose ("Equilibrium joint angles at each grid point [rad]
    (NaN where ...): ..."), whose words before a colon it showed as a type: napoleon runs on
    every other docstring."""
    from sphinx.ext.napoleon import _process_docstring

    for listener in list(app.events.listeners["autodoc-process-docstring"]):
        if listener.handler is _process_docstring:
            app.disconnect(listener.id)

    def napoleon(app, what, name, obj, options, lines):
        if what not in ("attribute", "data", "property"):
            _process_docstring(app, what, name, obj, options, lines)

    app.connect("autodoc-process-docstring", napoleon)


def _public_bases(app, name, obj, options, bases):
    """A class's bases as the page shows them: a private one (``_Controller``) by its nearest
    public ancestor."""
    for i, base in enumerate(bases):
        if getattr(base, "__name__", "").startswith("_"):
            bases[i] = next(c for c in base.__mro__ if not c.__name__.startswith("_"))


def setup(app):
    _napoleon_but_not_attributes(app)
    app.connect("autodoc-process-bases", _public_bases)
    app.connect("autodoc-process-docstring", _absolute_values)

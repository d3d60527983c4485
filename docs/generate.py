"""Writes the generated parts of the documentation into OUT (``make docs``: ``target/docs/src/_generated``,
in the copy of ``docs/`` that Sphinx builds from, so that nothing is written into the checkout; the
four format tables are also kept in the checkout, ``docs/formats/generated/*.rst``, so that they
read in the repository: the build fails when those copies are stale, and ``generate.py --formats``
rewrites them):

- ``api/*.rst``: one page per public module of the installed ``xjoint`` (autodoc), and
  ``api/exports.rst.inc``, the table of what ``import xjoint`` exports and where it is documented;
- ``robot.rst.inc``: the robot description, from the serde structs the core reads it into
  (``crates/xjoint/src/model/spec.rs``: fields, doc comments, defaults; unknown keys are refused);
- ``controller.rst.inc``: a scenario's ``[controller]`` table, from the core's parser
  (``crates/xjoint/src/control/config.rs``: the settings schema ``SETTINGS``, through ``xjoint.controller_settings``);
- ``scenario.rst.inc``: the other tables of a scenario, recorded from the reader itself
  (:mod:`xjoint.scenario`) while it reads every example file and a few snippets; every key the
  reader's source names must have been recorded, or this script fails naming it;
- ``study.rst.inc``: a study file, from :func:`xjoint.study.load`'s accepted keys, the
  :class:`xjoint.study.Parameter` fields, :data:`xjoint.study.METRICS` and
  :data:`xjoint.study.DEFAULT_SETTINGS` (with the comments of its source).

Every check fails loudly (SystemExit with the reason): a page that no longer matches the code
is an error of the build, not a stale page. After Sphinx, ``generate.py --check HTML`` checks the
site: every public function and class in it, and the API pages without private modules or names
and without types spelled out (:func:`check_pages`); a module's type aliases and its dicts of
functions are written from the source (:func:`type_aliases`, :func:`opaque_tables`), not as
autodoc expands them.
"""

from __future__ import annotations

import ast
import dataclasses
import glob
import importlib
import inspect
import os
import re
import sys
import tomllib
from typing import Any

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

#: the order of the API pages; every other public module of the package follows, alphabetically
ORDER = [
    "xjoint", "xjoint.robot", "xjoint.spatial", "xjoint.statics", "xjoint.control", "xjoint.stability", "xjoint.workspace",
    "xjoint.sim", "xjoint.trajectory", "xjoint.scenario", "xjoint.ident", "xjoint.study", "xjoint.optimize",
    "xjoint.mujoco", "xjoint.view", "xjoint.view3d", "xjoint.plots", "xjoint.errors", "xjoint.papers", "xjoint.report",
    "xjoint.cli",
]


def _modules() -> list[str]:
    """Every public module of the installed package (no part of its dotted name starts with _)."""
    import pkgutil

    import xjoint

    found = {"xjoint"} | {m.name for m in pkgutil.walk_packages(xjoint.__path__, "xjoint.")
                          if not any(part.startswith("_") for part in m.name.split("."))}
    return [m for m in ORDER if m in found] + sorted(found - set(ORDER))


MODULES = _modules()


def fail(message: str) -> None:
    raise SystemExit(f"docs/generate.py: {message}")


def table(header: list[str], rows: list[list[str]]) -> str:
    """An RST list-table."""
    out = [".. list-table::", "   :header-rows: 1", "   :widths: " + " ".join(["20"] + ["30"] * (len(header) - 1)), ""]
    for row in [header] + rows:
        out.append("   * - " + (row[0] or " "))
        out.extend("     - " + (cell or " ") for cell in row[1:])
    return "\n".join(out) + "\n"


def rst_text(text: str) -> str:
    """Plain text from a doc comment, safe in RST (code spans kept, stars and pipes escaped)."""
    parts = re.split(r"(`[^`]+`)", " ".join(text.split()))
    return "".join("`" + p + "`" if p.startswith("`") else re.sub(r"(\w)_(?=\W|$)", r"\1\\_", p.replace("\\", "\\\\")
                   .replace("*", "\\*").replace("|", "\\|")) for p in parts)


# --- the API -----------------------------------------------------------------------------------------------------------


def public_names(module: Any) -> list[str]:
    """What a module makes public: its ``__all__``, else the functions and classes it defines."""
    names = getattr(module, "__all__", None)
    if names is not None:
        return list(names)
    return [n for n, v in vars(module).items() if not n.startswith("_") and (inspect.isfunction(v) or inspect.isclass(v))
            and getattr(v, "__module__", None) == module.__name__]


def type_aliases(module: Any) -> dict[str, tuple[str, str]]:
    """The type aliases a module makes public (``PerCoordinate = float | ArrayLike``), each as
    (its definition as the source writes it, its docstring): autodoc would write the alias
    expanded ("alias of float | _Buffer | _SupportsArray[dtype[Any]] | ..."), so the page gives
    the source's text instead."""
    import typing

    names = [n for n in public_names(module) if not inspect.isclass(getattr(module, n, None))
             and typing.get_origin(getattr(module, n, None)) is not None]
    found: dict[str, tuple[str, str]] = {}
    # where each is assigned: this module, or the one of the package it re-exports it from
    homes = [module] + [importlib.import_module(m) for m in MODULES if m != module.__name__]
    for name in names:
        for home in homes:
            if getattr(home, name, None) is not getattr(module, name):
                continue
            source = inspect.getsource(home)
            body = ast.parse(source).body
            for k, node in enumerate(body):
                target = node.targets[0] if isinstance(node, ast.Assign) and len(node.targets) == 1 else \
                    node.target if isinstance(node, ast.AnnAssign) else None
                if isinstance(target, ast.Name) and target.id == name and node.value is not None:
                    after = body[k + 1] if k + 1 < len(body) else None
                    doc = after.value.value if isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant) \
                        and isinstance(after.value.value, str) else ""
                    found[name] = (ast.get_source_segment(source, node.value) or "", inspect.cleandoc(doc))
            if name in found:
                break
    missing = sorted(set(names) - set(found))
    if missing:
        fail(f"{module.__name__}: no assignment found for the type alias(es) {missing}")
    return found


def opaque_tables(module: Any) -> list[str]:
    """The public dicts of a module whose values are functions or classes (``CONTROLLERS``,
    ``METRICS``, ``COMMANDS``): autodoc writes their value as a repr ("<function _draw_command>"),
    so their pages give their keys instead."""
    names = []
    # autodoc's default options document a module's public data even where the page lists its members
    candidates = public_names(module) if hasattr(module, "__all__") else [n for n in vars(module) if not n.startswith("_")]
    for n in candidates:
        value = getattr(module, n, None)
        if isinstance(value, dict) and value and all(callable(v) for v in value.values()):
            names.append(n)
    return names


def write_api(out: str) -> None:
    api = os.path.join(out, "api")
    os.makedirs(api, exist_ok=True)
    import xjoint

    for i, name in enumerate(MODULES):
        module = importlib.import_module(name)
        if not (module.__doc__ or "").strip():
            fail(f"module {name} has no docstring")
        title = f"``{name}``"
        options = ["   :no-members:"] if name == "xjoint" else ["   :members:"]
        if name != "xjoint" and getattr(module, "__all__", None) is None:
            options.append("   :members: " + ", ".join(public_names(module)))
            options.remove("   :members:")
        aliases = type_aliases(module) if name != "xjoint" else {}
        tables = opaque_tables(module) if name != "xjoint" else []
        if aliases or tables:
            options.append("   :exclude-members: " + ", ".join([*aliases, *tables]))
        with open(os.path.join(api, f"{i:02d}-{name}.rst"), "w", encoding="utf-8") as fh:
            fh.write(f"{title}\n{'=' * len(title)}\n\n.. automodule:: {name}\n" + "\n".join(options) + "\n")
            for table_name in tables:
                table_value = getattr(module, table_name)
                keys = ", ".join(f"``{k}``" for k in table_value)
                kind = "type" if all(inspect.isclass(v) for v in table_value.values()) else "Callable"
                fh.write(f"\n.. autodata:: {name}.{table_name}\n   :annotation: : dict[str, {kind}]\n\n"
                         f"   Its keys: {keys}.\n")
            for alias, (definition, doc) in aliases.items():
                text = "\n".join("   " + line if line else "" for line in doc.splitlines())
                fh.write(f"\n.. py:data:: {alias}\n   :module: {name}\n\n{text}\n\n   alias of ``{definition}``\n")
            if name == "xjoint":
                fh.write("\n.. include:: exports.rst.inc\n")
    # the package's exports, each linked to the page that documents it
    rows = []
    for export in xjoint.__all__:
        obj = getattr(xjoint, export)
        if inspect.ismodule(obj):
            if obj.__name__ not in MODULES:
                fail(f"xjoint.{export} is a module without a page")
            rows.append([f":mod:`{obj.__name__}`", "module"])
        elif inspect.isclass(obj) or inspect.isfunction(obj):
            # documented where it is defined, or (defined in the extension) where a module exports it
            homes = [m for m in MODULES[1:] if export in public_names(importlib.import_module(m))
                     and getattr(importlib.import_module(m), export) is obj]
            home = obj.__module__ if obj.__module__ in homes else homes[0] if homes else None
            if home is None:
                fail(f"xjoint.{export} (defined in {obj.__module__}) is documented by no module page")
            role = "class" if inspect.isclass(obj) else "func"
            rows.append([f":{role}:`{home}.{export}`", "class" if role == "class" else "function"])
        else:
            rows.append([f"``xjoint.{export}``", f"``{obj!r}``"])
    with open(os.path.join(api, "exports.rst.inc"), "w", encoding="utf-8") as fh:
        fh.write("``import xjoint`` exports (each documented in its module):\n\n" + table(["name", "kind"], rows))


# --- the robot description (serde structs of spec.rs) ------------------------------------------------------------------

STRUCT_RE = re.compile(r"((?:\s*///[^\n]*\n)*)\s*#\[derive[^\n]*\n(\s*#\[serde[^\n]*\n)*\s*pub struct (\w+) \{(.*?)\n\}", re.S)
FIELD_RE = re.compile(r"((?:[ \t]*///[^\n]*\n)*)((?:[ \t]*#\[serde\([^\n]*\)\]\n)*)[ \t]*pub (\w+): ([^\n]+),")


def rust_fields(body: str) -> list[dict[str, Any]]:
    fields = []
    for m in FIELD_RE.finditer(body):
        doc = " ".join(line.strip()[3:].strip() for line in m.group(1).splitlines() if line.strip())
        serde = " ".join(m.group(2).split())
        fields.append({"name": m.group(3), "type": m.group(4).strip(), "doc": doc, "serde": serde})
    return fields


def rust_structs(path: str) -> dict[str, tuple[str, list[dict[str, Any]]]]:
    text = open(path, encoding="utf-8").read()
    out = {}
    for m in STRUCT_RE.finditer(text):
        doc = " ".join(line.strip()[3:].strip() for line in m.group(1).splitlines() if line.strip())
        out[m.group(3)] = (doc, rust_fields(m.group(4)))
    return out


def rust_default(text: str, function: str) -> str:
    m = re.search(rf"fn {function}\(\) -> [^{{]+\{{\s*(.*?)\s*\}}", text, re.S)
    if m is None:
        fail(f"spec.rs: the default function {function} is not found")
    value = m.group(1).removesuffix(".into()")
    return {"PerItem::Same(0.0)": "0"}.get(value, value)


TYPES = {"f64": "number", "usize": "integer", "String": "string", "PerItem": "number, or a list with one value per item",
         "Vec<String>": "list of strings", "[f64; 2]": "[x, y]", "bool": "true or false", "Vec<f64>": "[x, y, z]"}


def write_robot(out: str) -> None:
    path = os.path.join(ROOT, "crates", "xjoint", "src", "model", "spec.rs")
    text = open(path, encoding="utf-8").read()
    structs = rust_structs(path)
    if "RobotSpec" not in structs:
        fail("spec.rs: RobotSpec not found")
    type_defaults = {"f64": "0", "String": '""', "PerItem": "0"}

    def rows_of(struct: str) -> list[list[str]]:
        rows = []
        for f in structs[struct][1]:
            typ, optional = f["type"], False
            if typ.startswith("Option<"):
                typ, optional = typ[len("Option<"):-1], True
            if typ not in TYPES:
                continue  # a table of its own
            m = re.search(r'default = "(\w+)"', f["serde"])
            if m:
                need = f"default ``{rust_default(text, m.group(1))}``"
            elif "default" in f["serde"]:
                need = "optional (absent)" if optional else f"default ``{type_defaults.get(typ, 'empty')}``"
            else:
                need = "optional (absent)" if optional else "**required**"
            rows.append([f"``{f['name']}``", TYPES[typ], need, rst_text(f["doc"])])
        return rows

    header = ["key", "value", "required / default", "meaning"]
    title = f"Top-level keys (``RobotSpec``: {rst_text(structs['RobotSpec'][0])})"
    parts = [f"{title}\n{'-' * len(title)}\n\n" + table(header, rows_of("RobotSpec"))]
    documented = {"RobotSpec"}
    # keys[path] = the keys of the table at path ("" the top level, "spatial.base" a nested table)
    keys: dict[str, set[str]] = {"": {f["name"] for f in structs["RobotSpec"][1]}}

    def tables_of(struct: str, prefix: str) -> None:
        """A section per table reached from `struct` (nested tables too, as [spatial.base])."""
        for f in structs[struct][1]:
            typ = f["type"]
            inner = re.sub(r"^(Option|Vec)<(.*)>$", r"\2", typ)
            if inner not in structs:
                continue
            documented.add(inner)
            path = f"{prefix}{f['name']}"
            keys[path] = {g["name"] for g in structs[inner][1]}
            heading = f"[[{path}]]" if typ.startswith("Vec<") else f"[{path}]"
            if typ.startswith("Option<"):
                presence = "optional table"
            elif "default" in f["serde"]:
                presence = "optional table (every key at its default)"
            else:
                presence = "**required** table" if not typ.startswith("Vec<") else "**required**: one table per cable"
            doc = " ".join(x for x in (f["doc"], structs[inner][0]) if x)
            title = f"``{heading}`` ({inner})"
            parts.append(f"{title}\n{'-' * len(title)}\n\n{presence}. {rst_text(doc)}\n\n" + table(header, rows_of(inner)))
            tables_of(inner, f"{path}.")

    tables_of("RobotSpec", "")
    missing = set(structs) - documented - {"RobotSpec"}
    if any(s.endswith("Spec") for s in missing):
        fail(f"spec.rs: structs not reached from RobotSpec: {sorted(missing)}")

    # every key of every preset is a documented key (the page is the format the presets use)
    def check_keys(preset: str, path: str, value: Any) -> None:
        is_list = isinstance(value, list) and value and isinstance(value[0], dict)
        items = value if is_list else [value] if isinstance(value, dict) else []
        for item in items:
            bad = set(item) - keys[path]
            if bad:
                fail(f"{preset}: [{path}] keys {sorted(bad)} are not in the page")
            for k, v in item.items():
                if f"{path}.{k}" in keys:
                    check_keys(preset, f"{path}.{k}", v)

    for preset in glob.glob(os.path.join(ROOT, "robots", "*.toml")):
        data = tomllib.load(open(preset, "rb"))
        for k, v in data.items():
            if k not in keys[""]:
                fail(f"{preset}: key {k} is not in the page")
            if k in keys:
                check_keys(preset, k, v)
    with open(os.path.join(out, "robot.rst.inc"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(parts))


# --- the [controller] table (the core's settings schema, control/config.rs SETTINGS) --------------------------------------

_VALUE_TYPES = {"number": "number", "numbers": "number, or a list with one value per coordinate", "word": "word in quotes",
                "flag": "true or false"}


def _default_text(value: object) -> str:
    if value is None:
        return "unset"
    if value == "robot":
        return "from the robot's cables"
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"``{value!r}``" if isinstance(value, str) else f"{value:g}"


def write_controller(out: str) -> None:
    from xjoint import control

    rows = []
    for s in control.controller_settings():
        by_default: dict[str, list[str]] = {}
        for kind, value in s["defaults"].items():
            by_default.setdefault(_default_text(value), []).append(kind)
        defaults = "; ".join(f"{d} ({', '.join(kinds)})" for d, kinds in by_default.items())
        rows.append([f"``{s['name']}``", _VALUE_TYPES[s["type"]], f"{rst_text(s['doc'])}; default: {defaults}"])
        # the Python classes take the same keywords (test_conventions checks their defaults)
        for kind in s["defaults"]:
            if s["name"] not in inspect.signature(control.CONTROLLERS[kind]).parameters:
                fail(f"{control.CONTROLLERS[kind].__name__} does not take the setting {s['name']}")
    kinds = ", ".join(f"``{k}``" for k in control.CONTROLLERS)
    with open(os.path.join(out, "controller.rst.inc"), "w", encoding="utf-8") as fh:
        fh.write(f"``kind`` is one of {kinds}. What is left out takes the default of its kind (listed with the "
                 "kinds that take each key); the core refuses any other key (``controller.KEY: unknown key``) "
                 "and a key of another kind (``controller.KEY: not a setting of ...``). The same keys, with the "
                 "same defaults, are the keyword arguments of the controller classes of :mod:`xjoint.control`, "
                 "and the schema is :func:`xjoint.controller_settings`.\n\n"
                 + table(["key", "value", "meaning and default (kinds)"], rows))


# --- the other tables of a scenario (recorded from xjoint.scenario's reader) -------------------------------------------

SNIPPETS = [  # branches no example file takes: a hand, a user force, joint stops, sensor options
    """
[robot]
preset = "4j3c-force"
start = "rest"
[controller]
kind = "admittance"
[trajectory]
start = [-0.2, 0.25]
moves = [{pause = 0.1}]
[environment]
user_force = [0.5, 0.0]
[environment.hand]
stiffness = 100.0
damping = 1.0
[environment.hand.path]
start_deg = [0.0, 0.0]
moves = [{to_deg = [1.0, 0.0], duration = 0.2, profile = "quintic"}]
[plant]
joint_stops = [{joint = 1, lower_deg = -30.0, upper = 0.5, stiffness = 100.0, damping = 1.0}]
f_max = 80.0
[simulation]
duration = 0.1
""",
]


class _Recorder:
    """Wraps the reader's table methods: records (table path, key, method, default, options)."""

    def __init__(self) -> None:
        self.keys: dict[tuple[str, str], dict[str, Any]] = {}
        self.files: dict[tuple[str, str], set[str]] = {}
        self.current = ""

    def install(self, table_class: Any) -> None:
        for method in ("number", "vector", "string", "boolean", "table", "get", "has"):
            original = getattr(table_class, method)
            setattr(table_class, method, self._wrap(method, original))

    def _wrap(self, method: str, original: Any) -> Any:
        recorder = self

        def wrapped(table: Any, key: str, *args: Any, **kwargs: Any) -> Any:
            path = re.sub(r"\[\d+\]", "[]", table.path)
            entry = recorder.keys.setdefault((path, key), {"methods": [], "default": None, "options": {}})
            if method not in entry["methods"]:
                entry["methods"].append(method)
            given = args[1:2] if method == "vector" else args[:1]  # vector(key, length, default)
            if method in ("number", "string", "boolean", "vector") and given and given[0] is not None:
                entry["default"] = given[0]
            if method in ("number", "string", "boolean", "vector") and "default" in kwargs and kwargs["default"] is not None:
                entry["default"] = kwargs["default"]
            if method == "get" and args and args[0] is not None and entry["default"] is None:
                entry["default"] = args[0]
            for k in ("positive", "non_negative", "choices"):
                if kwargs.get(k):
                    entry["options"][k] = kwargs[k]
            if method == "vector" and args:
                entry["options"]["length"] = True
            if isinstance(table.data, dict) and key in table.data:
                recorder.files.setdefault((path, key), set()).add(recorder.current)
            return original(table, key, *args, **kwargs)

        return wrapped


def write_scenario(out: str) -> None:
    from xjoint import scenario

    recorder = _Recorder()
    recorder.install(scenario._Table)
    examples = sorted(glob.glob(os.path.join(ROOT, "examples", "*.toml")))
    for path in examples:
        recorder.current = os.path.basename(path)
        s = scenario.load(path)
        for _label, data in s.variants():
            s.build(data)
    for i, text in enumerate(SNIPPETS):
        recorder.current = f"snippet {i}"
        s = scenario.loads(text)
        for _label, data in s.variants():
            s.build(data)
    # completeness: every key the reader's source names (a string given to a table method) was recorded
    source = inspect.getsource(scenario)
    named = set(re.findall(r"\.(?:number|vector|string|boolean|table|get|has|opt_number)\(\s*\"(\w+)\"", source))
    named |= set(re.findall(r"_degrees\(\w+, \"(\w+)\"", source))
    named |= {k + "_bits" for k in re.findall(r"res\(\"(\w+)\"\)", source)}
    recorded = {key for (_path, key) in recorder.keys} | {key.removesuffix("_deg") for (_p, key) in recorder.keys}
    # not keys of the tables below: [controller] kind and model (controller.rst.inc), the robot
    # description's [actuation] (read for [plant] f_max = "robot") and [spatial] (read to tell a
    # spatial robot file), variants (Scenario.variants)
    missing = sorted(named - recorded - {"kind", "model", "actuation", "spatial", "variants"})
    if missing:
        fail(f"scenario keys the reader names but no example or snippet reads: {missing} (add a snippet)")
    by_table: dict[str, list[list[str]]] = {}
    for (path, key), entry in sorted(recorder.keys.items()):
        if path.startswith("controller") or (path == "" and key not in scenario._SECTIONS):
            continue
        degrees = recorder.keys.get((path, key + "_deg"))
        if key.endswith("_deg") and (path, key.removesuffix("_deg")) in recorder.keys:
            continue  # in the row of the key in radians
        name = f"``{key}``"
        if degrees is not None:  # key in radians, or key_deg in degrees (not both)
            entry = {"methods": entry["methods"] + degrees["methods"], "default": entry["default"],
                     "options": {**degrees["options"], **entry["options"]}}
            name = f"``{key}`` [rad] or ``{key}_deg`` [deg]"
        if "table" in entry["methods"]:
            continue  # a sub-table: a section of its own
        if "has" in entry["methods"] and len(entry["methods"]) == 1:
            continue  # only tested, read under another name (key_deg)
        kind = next((m for m in ("number", "vector", "string", "boolean") if m in entry["methods"]), "value")
        value = {"number": "number", "vector": "list of numbers", "string": "string", "boolean": "true or false",
                 "value": "as in the example files"}[kind]
        opts = entry["options"]
        if "positive" in opts:
            value += ", > 0"
        if "non_negative" in opts:
            value += ", >= 0"
        if "choices" in opts:
            value += ": one of " + ", ".join(f"``{c}``" for c in sorted(opts["choices"]))
        default = "" if entry["default"] is None else f"``{entry['default']!r}``"
        files = recorder.files.get((path, key), set()) | recorder.files.get((path, key + "_deg"), set())
        used = ", ".join(sorted(f.removesuffix(".toml") for f in files if not f.startswith("snippet")))
        by_table.setdefault(path, []).append([name, value, default, used])
    sections = sorted(scenario._SECTIONS)
    parts = ["Top-level keys (any other is refused): " + ", ".join(f"``{k}``" for k in sections) + ". ``[[variants]]``: "
             "tables with a ``label`` and any of the other top-level tables, merged over them (one run each).\n"]
    for path, rows in by_table.items():
        title = "top level" if path == "" else f"[{path}]" if "[]" not in path else f"{path} (array of tables)"
        parts.append(f"``{title}``\n" + "-" * (len(title) + 4) + "\n\n"
                     + table(["key", "value", "default", "in the example files"], rows))
    with open(os.path.join(out, "scenario.rst.inc"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(parts))


# --- a study file (xjoint.study.load) -----------------------------------------------------------------------------------


def _commented_dict(source: str, name: str) -> dict[str, str]:
    """The comments of each key of the dict literal ``name = {...}`` in ``source``: the full-line
    comments above the key and the comment at the end of its line."""
    lines = source[source.index(f"{name}:"):].splitlines()[1:]
    comments: dict[str, str] = {}
    pending: list[str] = []
    for line in lines:
        if line.startswith("}"):
            break
        m = re.match(r'\s*"(\w+)":[^#]*(?:#\s*(.*))?$', line)
        if m:
            comments[m.group(1)] = " ".join(pending + [m.group(2) or ""]).strip()
            pending = []
        elif line.strip().startswith("#"):
            pending.append(line.strip().lstrip("#").strip())
    return comments


def write_study(out: str) -> None:
    from xjoint import study

    source = inspect.getsource(study)
    load_source = inspect.getsource(study.load)
    known = re.search(r"known = (\{[^}]*\})", load_source)
    routing = re.search(r"set\(spec\) - (\{[^}]*\})", load_source)
    sampling = re.search(r"set\(sampling\) - (\{[^}]*\})", load_source)
    if not (known and routing and sampling):
        fail("xjoint.study.load: the sets of accepted keys are not found")
    top = sorted(ast.literal_eval(known.group(1)))
    params = [[f"``{f.name}``", str(f.type), "**required**" if f.default is dataclasses.MISSING else f"``{f.default!r}``"]
              for f in dataclasses.fields(study.Parameter)]
    comments = _commented_dict(source, "DEFAULT_SETTINGS")
    settings = [[f"``{k}``", f"``{v!r}``", rst_text(comments.get(k, ""))] for k, v in study.DEFAULT_SETTINGS.items()]
    missing = [k for k in study.DEFAULT_SETTINGS if k not in comments]
    if missing:
        fail(f"DEFAULT_SETTINGS: keys not found in the source: {missing}")
    metrics = ", ".join(f"``{m}``" for m in study.METRICS)
    text = (
        "Top-level keys (any other is refused): " + ", ".join(f"``{k}``" for k in top) + ". ``robot`` is "
        "**required** (a preset name, or a robot file relative to the study file).\n\n"
        "``[[parameters]]``: one table per design parameter (:class:`xjoint.study.Parameter`; ``name`` is a key of "
        ":meth:`xjoint.Robot.replaceable`):\n\n" + table(["key", "type", "default"], params) + "\n"
        "``[metrics]``: ``names`` (**required**: some of " + metrics + ") and the settings of the metrics "
        "(:data:`xjoint.study.DEFAULT_SETTINGS`; any other key is refused):\n\n"
        + table(["setting", "default", "meaning"], settings) + "\n"
        "``[sampling]``: " + ", ".join(f"``{k}``" for k in sorted(ast.literal_eval(sampling.group(1))))
        + " (``method`` one of ``grid``, ``lhs``, ``sobol``; default ``grid``, 16 samples, seed 0).\n\n"
        "``[routing]``: " + ", ".join(f"``{k}``" for k in sorted(ast.literal_eval(routing.group(1))))
        + " (generated routings, :func:`xjoint.study.generated_routings`); ``[[routings]]``: routings written out "
        "(:attr:`xjoint.study.Study.routings`).\n"
    )
    from xjoint import Robot, SpatialRobot

    for path in sorted(glob.glob(os.path.join(ROOT, "examples", "studies", "*.toml"))):
        data = tomllib.load(open(path, "rb"))
        if "joints" in data:  # a base robot of a study (a robot description; spatial with a [spatial] table)
            (SpatialRobot if "spatial" in data else Robot).from_toml(path)
            continue
        if set(data) - set(top):
            fail(f"{path}: keys {sorted(set(data) - set(top))} are not in the page")
        study.load(path)
    with open(os.path.join(out, "study.rst.inc"), "w", encoding="utf-8") as fh:
        fh.write(text)


#: what an API page must not show: a type autodoc expanded or could not name, a private name
UNREADABLE = {
    "NumPy's ArrayLike expanded": r"_SupportsArray|_NestedSequence|_Buffer\b",
    "NDArray expanded": r"ndarray\[tuple|dtype\[",
    "an alias's forward reference": r"TypeAliasForwardRef",
    "typing's long forms": r"\b(?:typing\.|Union\[|Optional\[)",
    "a default written as its repr": r"<class '",
    "an attribute's prose read as its type": r"<dt class=\"field-[a-z]+\">Type<span",
}
#: a private module or name in a documented object's name or signature
PRIVATE = r"(?:^|[.\s(\[,])_(?!_)\w+|\b_native\b"


def check_pages(html: str) -> list[str]:
    """After Sphinx: the API pages (``_generated/api/*.html``) show public modules only, and
    readable types; returns a line per problem (page, what, an excerpt of the text)."""
    import html as html_lib

    problems = []
    for path in sorted(glob.glob(os.path.join(html, "_generated", "api", "*.html"))):
        page = os.path.basename(path)
        if any(part.startswith("_") for part in page.split("-", 1)[-1].removesuffix(".html").split(".")):
            problems.append(f"{page}: a page of a private module")
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
        start = text.find("<article")
        body = text[start:text.find("</article>", start)] if start >= 0 else text
        plain = " ".join(html_lib.unescape(re.sub(r"<[^>]+>", "", body)).split())
        for what, pattern in UNREADABLE.items():
            markup = what.startswith("an attribute")  # a field's name: in the markup, not in the text
            found = re.search(pattern, body if markup else plain)
            if found:
                excerpt = html_lib.unescape(re.sub(r"<[^>]+>", "", body[found.start():found.end() + 300])) if markup \
                    else plain[max(0, found.start() - 100):found.end() + 100]
                problems.append(f"{page}: {what}: ...{' '.join(excerpt.split())[:220]}...")
        # the documented objects: their anchors and signatures
        for anchor in re.findall(r'<dt class="sig sig-object py" id="([^"]+)"', body):
            if re.search(PRIVATE, anchor):
                problems.append(f"{page}: a private name documented: {anchor}")
        for bases in re.findall(r"<p>Bases: (.*?)</p>", body, re.S):
            shown = html_lib.unescape(re.sub(r"<[^>]+>", "", bases))
            if re.search(PRIVATE, " " + shown):
                problems.append(f"{page}: a private base class shown: Bases: {shown}")
        for signature in re.findall(r'<dt class="sig sig-object py"[^>]*>(.*?)</dt>', body, re.S):
            shown = " ".join(html_lib.unescape(re.sub(r"<[^>]+>", "", signature)).split()).replace("¶", "")
            if re.search(PRIVATE, shown.split("(", 1)[-1] if "(" in shown else shown):
                problems.append(f"{page}: a private name in a signature: {shown[:200]}")
    return problems


def check_site(html: str) -> int:
    """After Sphinx: every public function and class of every module page is in the site's
    inventory (objects.inv), with a docstring; the API pages pass :func:`check_pages`."""
    from sphinx.util.inventory import InventoryFile

    with open(os.path.join(html, "objects.inv"), "rb") as fh:
        inventory = InventoryFile.load(fh, "", os.path.join)
    documented = {name for kind, entries in inventory.items() if kind.startswith("py:") for name in entries}
    missing, undocumented, count = [], [], 0
    for name in MODULES[1:]:
        module = importlib.import_module(name)
        for export in public_names(module):
            obj = getattr(module, export)
            if not (inspect.isclass(obj) or inspect.isfunction(obj) or inspect.isbuiltin(obj)):
                continue
            count += 1
            if f"{name}.{export}" not in documented:
                missing.append(f"{name}.{export}")
            elif not (obj.__doc__ or "").strip():
                undocumented.append(f"{name}.{export}")
    if missing or undocumented:
        fail(f"not in the site: {missing}; without a docstring: {undocumented}")
    problems = check_pages(html)
    if problems:
        fail("the API pages show private names or unreadable types:\n" + "\n".join(problems))
    print(f"the site documents all {count} public functions and classes of {len(MODULES) - 1} modules, with readable "
          "types and no private names")
    return 0


#: the file-format tables, kept in the checkout (``docs/formats/generated/``) so that they read in
#: the repository too; a build whose tables differ from the checkout's fails (``--formats`` writes them)
FORMATS = os.path.join(ROOT, "docs", "formats", "generated")
FORMAT_PAGES = ["robot", "controller", "scenario", "study"]


def compare_formats(out: str, update: bool) -> None:
    """The format tables just generated into ``out`` against the checkout's copies: written
    there with ``update``, else a stale copy fails the build, naming the command that mends it."""
    for name in FORMAT_PAGES:
        with open(os.path.join(out, f"{name}.rst.inc"), encoding="utf-8") as fh:
            text = fh.read()
        kept = os.path.join(FORMATS, f"{name}.rst")
        if update:
            os.makedirs(FORMATS, exist_ok=True)
            with open(kept, "w", encoding="utf-8") as fh:
                fh.write(text)
            continue
        old = open(kept, encoding="utf-8").read() if os.path.exists(kept) else None
        if old != text:
            fail(f"docs/formats/generated/{name}.rst is not what the code says now: run "
                 "`.venv/bin/python docs/generate.py --formats` and commit it")


def main(argv: list[str]) -> int:
    if len(argv) > 2 and argv[1] == "--check":
        return check_site(argv[2])
    update = len(argv) == 2 and argv[1] == "--formats"
    if len(argv) != 2:
        print("usage: generate.py OUT (the _generated folder of a copy of docs/) | generate.py --formats "
              "(the format tables into docs/formats/generated/) | generate.py --check HTML", file=sys.stderr)
        return 2
    if update:
        import tempfile

        with tempfile.TemporaryDirectory() as out:
            for write in (write_robot, write_controller, write_scenario, write_study):
                write(out)
            compare_formats(out, update=True)
        print(f"wrote {len(FORMAT_PAGES)} format tables into {FORMATS}")
        return 0
    out = argv[1]
    os.makedirs(out, exist_ok=True)
    write_api(out)
    write_robot(out)
    write_controller(out)
    write_scenario(out)
    write_study(out)
    compare_formats(out, update=False)
    print(f"generated {len(MODULES)} API pages and 4 format pages into {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

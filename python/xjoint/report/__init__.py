"""The report written by ``make demo`` and ``xjoint report``: :func:`write_report` writes the
index page, with one section per preset (drawings, summary, routing table, Z in the straight
configuration), then the sections of :mod:`.statics`, :mod:`.stability`, :mod:`.sim` and
:mod:`.ident`. The report only assembles: the studies are computed by :mod:`xjoint.papers`
and drawn by :mod:`xjoint.plots`.
"""

from __future__ import annotations

import html
import os

import numpy as np

from ..papers.seed003 import IDENTIFICATION_SCENARIO
from ..plots import save_drawing
from ..robot import Robot, presets
from ..scenario import Run
from .ident import ident_section
from .sim import sim_section
from .stability import stability_section
from .statics import statics_section
from .study import study_section

# Example bent configurations for the drawings (degrees), one value per joint.
_EXAMPLE_DEG = {
    "2j2c": [30, 30],
    "3j3c-degenerate": [25, 25, -35],
    "3j3c-prototype": [20, 10, -30],
    "6j4c": [15, 15, -20, -20, 25, 25],
    "6j4c-degenerate": [15, 15, -20, -20, 25, 25],
    "4j3c-force": [15, 15, 20, 20],
    "3x-fully-actuated": [30, 20, -25],
}


def _matrix_html(m: np.ndarray) -> str:
    rows = "".join("<tr>" + "".join(f"<td>{v:+.5f}</td>" for v in row) + "</tr>" for row in m)
    return f"<table class='m'>{rows}</table>"


def write_report(folder: str = "report", *, quick: bool = False, full: bool = False) -> str:
    """Writes the report into ``folder`` and returns the path of its index page.
    ``quick`` uses coarse stability grids (for tests); ``full`` runs the design studies at
    full size (hours on two cores: see ``examples/studies/``)."""
    import matplotlib

    matplotlib.use("Agg")
    os.makedirs(folder, exist_ok=True)
    sections = []
    for name in presets():
        robot = Robot.preset(name)
        straight = np.zeros(robot.n_joints)
        bent = np.radians(_EXAMPLE_DEG.get(name, [20.0] * robot.n_joints))
        files = []
        for tag, alpha in (("straight", straight), ("bent", bent)):
            for ext in ("png", "svg"):
                save_drawing(robot, alpha, os.path.join(folder, f"{name}-{tag}.{ext}"))
            files.append(f"{name}-{tag}.png")
        z = robot.cable_matrix(straight)
        ee = robot.end_effector(bent)
        sections.append(
            f"<section id='{name}'><h2>{html.escape(name)}</h2>"
            + "".join(f"<img src='{f}' alt='{f}'>" for f in files)
            + f"<pre>{html.escape(robot.summary())}</pre>"
            + "<p>Z at alpha = 0 (rows: joints, columns: cables):</p>"
            + _matrix_html(z)
            + f"<p>End effector at the bent pose: x = {ee[0]:.4f} m, y = {ee[1]:.4f} m, "
            f"gamma = {np.degrees(ee[2]):.2f} deg.</p></section>"
        )
    statics = statics_section(folder)
    statics += stability_section(folder, map_points=31 if quick else 181, quick=quick)
    runs_by_name: dict[str, list[Run]] = {}
    statics += sim_section(folder, runs_by_name=runs_by_name)
    ident_runs = runs_by_name.get(IDENTIFICATION_SCENARIO, [])
    identified = bool(ident_runs) and ident_runs[0].result.stopped is None
    if identified:
        statics += ident_section(folder, ident_runs[0].robot, ident_runs[0].result)
    statics += study_section(folder, quick=quick, full=full)
    toc = "".join(f"<li><a href='#{n}'>{n}</a></li>" for n in presets()) + (
        "<li><a href='#statics'>statics</a></li><li><a href='#stability'>stability</a></li>"
        "<li><a href='#simulation'>simulation</a></li>"
        + ("<li><a href='#identification'>identification</a></li>" if identified else "")
        + "<li><a href='#studies'>design studies</a></li>"
    )
    page = (
        "<!doctype html><html><head><meta charset='utf-8'><title>xjoint report</title>"
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}img{height:420px;margin:4px}"
        "pre{background:#f6f6f6;padding:8px;overflow-x:auto}table.m td{padding:2px 8px;font-family:monospace}"
        "</style></head><body><h1>xjoint report</h1>"
        "<p>The built-in robots of the papers (seeds 000, 001, 003), drawn straight and bent, with their "
        "descriptions as read from <code>robots/*.toml</code>.</p>"
        f"<h2>Contents</h2><ul>{toc}</ul>{''.join(sections)}{statics}</body></html>"
    )
    index = os.path.join(folder, "index.html")
    with open(index, "w", encoding="utf-8") as f:
        f.write(page)
    return index

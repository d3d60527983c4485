"""The report written by ``make demo`` and ``xjoint report``: :func:`write_report` writes the
index page: the summary of findings (:mod:`.document`), the sections of :mod:`.statics`,
:mod:`.stability`, :mod:`.sim`, :mod:`.ident`, :mod:`.spatial` and :mod:`.study`, and an appendix with one
part per preset (drawings, summary, routing table, Z in the straight configuration). The
report only assembles: the studies are computed by :mod:`xjoint.papers` and drawn by
:mod:`xjoint.plots` (the figures of the API's data) and :mod:`.figures` (those of the papers'
items); the sections save them (:func:`._output.save_figure`: a PNG, and an SVG beside it where
the section asks for one or everywhere with ``svg=True``) and the runs' logs
(:func:`._output.write_log`: Parquet, every 5th control period), so that ``make demo``'s report
stays under 25 MB.
"""

from __future__ import annotations

import html
import os
from collections.abc import Sequence

import numpy as np

from ..errors import XjointError
from ..papers.seed003 import IDENTIFICATION_SCENARIO
from ..plots import robot_figure
from ..robot import Robot, presets
from ..scenario import Run
from ._output import save_figure, svg_everywhere
from .c_abi import c_abi_section
from .cables import cables_section
from .discussion import discussion_section
from .document import Findings, assemble
from .ident import ident_section
from .mujoco import mujoco_section
from .orientation import SCENARIO as ORIENTATION_SCENARIO
from .orientation import orientation_section
from .plan import plan_section
from .sim import sim_section
from .spatial import spatial_section
from .stability import stability_section
from .statics import statics_section
from .study import study_section

# Example bent configurations for the drawings (degrees), one value per joint.
_EXAMPLE_DEG = {
    "2j2c": [30, 30],
    "3j3c-degenerate": [25, 25, -35],
    "3j3c-prototype": [20, 10, -30],
    "3j3c-prototype-calibrated": [20, 10, -30],
    "6j4c": [15, 15, -20, -20, 25, 25],
    "6j4c-degenerate": [15, 15, -20, -20, 25, 25],
    "4j3c-force": [15, 15, 20, 20],
    "3x-fully-actuated": [30, 20, -25],
    "4j4c-orientation": [5, 5, 30, 20],
}


def _matrix_html(m: np.ndarray) -> str:
    rows = "".join("<tr>" + "".join(f"<td>{v:+.5f}</td>" for v in row) + "</tr>" for row in m)
    return f"<table class='m'>{rows}</table>"


#: the sections of the report, in its order (``xjoint report --section NAME``); ``simulation``
#: holds the identification too (it identifies the 3-X robot from that section's run), and the
#: discussion links to it only when both are written
SECTIONS = ("statics", "stability", "simulation", "discussion", "cables", "spatial", "plan", "studies", "mujoco", "c-abi",
            "orientation", "presets")


def write_report(folder: str = "report", *, quick: bool = False, full: bool = False,
                 sections: Sequence[str] | None = None, svg: bool = False) -> str:
    """Writes the report into ``folder`` and returns the path of its index page.
    ``quick`` uses coarse stability grids (for tests); ``full`` runs the design studies at
    full size (hours on two cores: see ``examples/studies/``); ``sections`` (names of
    :data:`SECTIONS`, default all) writes only those, and the summary of their findings;
    ``svg``: an SVG beside every figure (default: beside the stability maps and sweeps only).

    Raises:
        XjointError: a name in ``sections`` that is not one of :data:`SECTIONS`.
    """
    chosen = SECTIONS if sections is None else tuple(sections)
    unknown = [s for s in chosen if s not in SECTIONS]
    if unknown or not chosen:
        raise XjointError(f"unknown report section(s) {unknown}: expected some of {', '.join(SECTIONS)}")
    import matplotlib

    matplotlib.use("Agg")
    os.makedirs(folder, exist_ok=True)
    with svg_everywhere(svg):
        return _write(folder, quick=quick, full=full, chosen=chosen, all_sections=sections is None)


def _write(folder: str, *, quick: bool, full: bool, chosen: Sequence[str], all_sections: bool) -> str:
    findings = Findings()
    appendix = []
    for name in presets() if "presets" in chosen else []:
        robot = Robot.preset(name)
        straight = np.zeros(robot.n_joints)
        bent = np.radians(_EXAMPLE_DEG.get(name, [20.0] * robot.n_joints))
        files = []
        for tag, alpha in (("straight", straight), ("bent", bent)):
            save_figure(robot_figure(robot, alpha), os.path.join(folder, f"{name}-{tag}.png"), dpi=150)
            files.append((f"{name}-{tag}.png", tag, alpha))
        z = robot.cable_matrix(straight)
        ee = robot.end_effector(bent)
        pictures = "".join(
            f"<img src='{f}' alt='{html.escape(name, quote=True)} {tag} (alpha = "
            f"[{', '.join(f'{v:.0f}' for v in np.degrees(a))}] deg): bars, springs and cables in their colours'>"
            for f, tag, a in files)
        appendix.append(
            f"<h3 id='{name}'>{html.escape(name)}</h3>" + pictures
            + f"<pre>{html.escape(robot.summary())}</pre>"
            + "<p>Z at alpha = 0 (rows: joints, columns: cables):</p>"
            + _matrix_html(z)
            + f"<p>End effector at the bent pose: x = {ee[0]:.4f} m, y = {ee[1]:.4f} m, "
            f"gamma = {np.degrees(ee[2]):.2f} deg.</p>"
        )
    body = ""
    if "statics" in chosen:
        body += statics_section(folder, findings)
    if "stability" in chosen:
        body += stability_section(folder, map_points=31 if quick else 181, quick=quick, findings=findings)
    identified = False
    runs_by_name: dict[str, list[Run]] = {}
    if "simulation" in chosen:
        body += sim_section(folder, runs_by_name=runs_by_name, findings=findings, quick=quick)
        ident_runs = runs_by_name.get(IDENTIFICATION_SCENARIO, [])
        identified = bool(ident_runs) and ident_runs[0].result.stopped is None
        if identified:
            body += ident_section(folder, ident_runs[0].robot, ident_runs[0].result, findings)
    if "discussion" in chosen:
        body += discussion_section(folder, findings, identification=identified)
    if "cables" in chosen:
        body += cables_section(folder, quick=quick)
    if "spatial" in chosen:
        body += spatial_section(folder, quick=quick)
    if "orientation" in chosen:
        # the simulation section's run of the scenario and its figure, when it has them
        name = os.path.splitext(ORIENTATION_SCENARIO)[0]
        picture = f"sim-{name}.png"
        reused = runs_by_name.get(name)
        body += orientation_section(folder, quick=quick, runs=reused,
                                    run_picture=picture if reused and os.path.exists(os.path.join(folder, picture)) else None)
    if "plan" in chosen:
        body += plan_section(folder, quick=quick)
    if "studies" in chosen:
        body += study_section(folder, quick=quick, full=full)
    if "mujoco" in chosen:
        body += mujoco_section(folder, quick=quick)
    if "c-abi" in chosen:
        body += c_abi_section(folder)
    intro = (
        "<p>What xjoint reproduces of the three papers it implements, computed by <code>make demo</code> "
        "(<code>xjoint report</code>"
        + (", quick grids" if quick else "") + (", the design studies at full size" if full else "")
        + ("" if all_sections else ", sections " + ", ".join(chosen))
        + ") from the built-in robots (<code>robots/*.toml</code>, described in the appendix) and the scenario and "
        "study files of <code>examples/</code>. Every number below is computed when the report is written; the "
        "papers' values are quoted from them.</p>"
    )
    page = assemble("xjoint: the papers reproduced", intro, body, findings, "".join(appendix))
    index = os.path.join(folder, "index.html")
    with open(index, "w", encoding="utf-8") as f:
        f.write(page)
    return index

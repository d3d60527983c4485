"""The report's design-study section: the seed 001 spring study of the 3J3C degenerate
robot, run on a local Dask cluster (:mod:`xjoint.study`), computed by
:func:`xjoint.papers.seed001.spring_study` and drawn by :func:`xjoint.plots.plot_spring_study`."""

from __future__ import annotations

import os
import time

from ..papers import seed001
from ..plots import plot_spring_study


def study_section(folder: str, quick: bool = False) -> str:
    points, grid = (3, 21) if quick else (5, 61)
    start = time.perf_counter()
    rows = seed001.spring_study(os.path.join(folder, "study-3j3c-springs"), points=points, grid=grid, workers=2)
    seconds = time.perf_counter() - start
    ok = [r for r in rows if r["error"] is None]
    picture = plot_spring_study(folder, rows)
    pctc = [100.0 * r["pctc_unstable_share"] for r in ok]
    ctc = [100.0 * r["ctc_unstable_share"] for r in ok]
    ws = [100.0 * r["workspace_share"] for r in ok]
    return (
        "<section id='studies'><h2>Design studies</h2>"
        f"<p>Seed 001: the 3J3C degenerate robot with {points} x {points} spring designs (k_left and k_right in "
        f"[200, 1000] N/m on every joint), each with a {grid} x {grid} stability map of CTC and PCTC and its "
        f"tension-feasible workspace (f_min = 10 N, f_max = 60 N), on a local Dask cluster of two workers "
        f"({len(ok)} of {len(rows)} designs computed, {seconds:.1f} s; rows in <code>study-3j3c-springs/</code>, "
        "Parquet). The PCTC unstable share moves only between "
        f"{min(pctc):.2f} and {max(pctc):.2f} %, and the CTC share between {min(ctc):.2f} and {max(ctc):.2f} %: on the "
        "degenerate robot the unstable bands are set by the geometry far more than by the springs. The "
        f"tension-feasible workspace shrinks as the springs stiffen, from {max(ws):.1f} % to {min(ws):.1f} % of the "
        "grid: stiffer springs "
        "need larger tensions to bend the joints.</p>"
        f"<img src='{picture}' alt='spring study' style='height:auto;width:100%'></section>"
    )

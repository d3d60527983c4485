"""The report's design-study section, each study run on a local Dask cluster
(:mod:`xjoint.study`): the seed 001 spring study of the 3J3C degenerate robot
(:func:`xjoint.papers.seed001.spring_study`), the seed 003 §8 routing study of the ten-joint,
four-cable robot and the seed 003 §2.2 cable-count study of the 3-X robot
(:func:`xjoint.papers.seed003.routing_study`, :func:`~xjoint.papers.seed003.cable_count_study`);
drawn by :mod:`xjoint.plots`. ``full``: the example studies at the sizes of their files (the
seed 001 study at 20 x 20 designs with 101 x 101 maps)."""

from __future__ import annotations

import html
import json
import os
import time
from collections import Counter
from typing import Any

from .. import study
from ..papers import EXAMPLES, seed001, seed003
from ..plots import cable_count_study_figure, routing_study_figure, spring_study_figure
from ..study import pareto_front
from ._output import save_figure


def study_section(folder: str, quick: bool = False, full: bool = False) -> str:
    """The design studies' HTML: the seed 001 spring study, the seed 003 routing and cable-count
    studies (small with ``quick``, full size with ``full``); their figures go into ``folder``."""
    return ("<section id='studies'><h2>Design studies</h2>" + _spring_study(folder, quick, full)
            + _routing_study(folder, quick, full) + _cable_count_study(folder, quick, full) + "</section>")


def _spring_study(folder: str, quick: bool, full: bool) -> str:
    points, grid = (20, 101) if full else (3, 21) if quick else (5, 61)
    start = time.perf_counter()
    rows = seed001.spring_study(os.path.join(folder, "study-3j3c-springs"), points=points, grid=grid, workers=2)
    seconds = time.perf_counter() - start
    ok = [r for r in rows if r["error"] is None]
    picture = "study-3j3c-springs.png"
    save_figure(spring_study_figure(rows), os.path.join(folder, picture), dpi=110)
    pctc = [100.0 * r["pctc_unstable_share"] for r in ok]
    ctc = [100.0 * r["ctc_unstable_share"] for r in ok]
    ws = [100.0 * r["workspace_share"] for r in ok]
    return (
        "<h3>Seed 001: the springs of the 3J3C degenerate robot</h3>"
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
        f"<img src='{picture}' alt='Seed 001 spring study: the PCTC unstable share and the tension-feasible share of the "
        "3J3C degenerate robot over the spring stiffnesses k_left, k_right'>"
    )


def _strategy(row: dict[str, Any]) -> str:
    return str(json.loads(row["parameters"])["routing"]["strategy"])


def _split(row: dict[str, Any]) -> str:
    return "-".join(map(str, json.loads(row["parameters"])["routing"]["split"]))


def _routing_study(folder: str, quick: bool, full: bool) -> str:
    grid = None if full else 3 if quick else 5
    start = time.perf_counter()
    rows = seed003.routing_study(os.path.join(folder, "study-10j4c-routing"), grid=grid, workers=2)
    seconds = time.perf_counter() - start
    front = pareto_front(rows, {"workspace_share": "max", "pctc_unstable_share": "min"})
    settings = study.load(os.path.join(EXAMPLES, "studies", "seed003-10j4c-routing.toml")).settings
    dx, dy, _ = settings["motion"]
    start_deg = ", ".join(f"{a:g}" for a in settings["motion_start_deg"])
    picture = "study-10j4c-routing.png"
    save_figure(routing_study_figure(rows, front, title="Ten X-joints, four cables: routing strategies and splits into "
                                     "metamodules"), os.path.join(folder, picture), dpi=110)
    table = ["<table class='m'><tr><th>strategy</th><th>designs</th><th>tension-feasible share [%]</th>"
             "<th>PCTC unstable share [%]</th><th>motion completed</th><th>why the others did not</th></tr>"]
    for strategy in ("side-routed", "hybrid", "strut-routed"):
        mine = [r for r in rows if _strategy(r) == strategy]
        ws = [100 * r["workspace_share"] for r in mine if r["workspace_share"] is not None]
        un = [100 * r["pctc_unstable_share"] for r in mine if r["pctc_unstable_share"] is not None]
        done = [r for r in mine if r["motion_max_tension"] is not None]
        reasons = Counter(_reason(r["error"]) for r in mine if r["motion_max_tension"] is None)
        table.append(
            f"<tr><td>{strategy}</td><td>{len(mine)}</td><td>{min(ws):.1f} to {max(ws):.1f}</td>"
            f"<td>{min(un):.1f} to {max(un):.1f}</td><td>{len(done)}"
            + "".join(f" ({_split(r)}: {r['motion_max_tension']:.0f} N)" for r in done)
            + f"</td><td>{html.escape('; '.join(f'{n} x {why}' for why, n in reasons.most_common()))}</td></tr>")
    table.append("</table>")
    best_ws = max((r for r in rows if r["workspace_share"] is not None), key=lambda r: r["workspace_share"])
    best_un = min((r for r in rows if r["pctc_unstable_share"] is not None), key=lambda r: r["pctc_unstable_share"])
    size = "the grid of the study file" if grid is None else f"{grid} points per reduced angle"
    return (
        "<h3>Seed 003 §8: ten X-joints, four cables, three routing strategies</h3>"
        "<p>The ten-joint robot of <code>examples/studies/10j4c-neck.toml</code> (the 3-X robot's bars, springs "
        "and pulleys; f_v = 0.1 N m s/rad) with each routing strategy of <code>Robot.with_routing</code> "
        "(side-routed: every cable along the sides; hybrid, as on the 3-X robot: the long left cable along the "
        "sides, each right cable along the diagonal bars below its metamodule; strut-routed: every cable along the "
        "diagonal bars below the joints it pulls) and each split of the joints into three metamodules of at least "
        f"two joints ({len(rows)} designs, {seconds:.1f} s on two workers; {size}, +-{settings['range_deg']:g} deg; rows "
        "in <code>study-10j4c-routing/</code>). Metrics: the tension-feasible share of the reduced-angle grid (tensions "
        f"in the robot's [f_min, f_max]), the PCTC unstable share of its stability map (q = [x, y, gamma], omega = "
        f"{settings['omega']:g}), and the largest tension of a bird-neck-like motion under PCTC (from the reduced angles "
        f"({start_deg}) deg, which every routing holds: the head forward by {dx:g} of the neck length and down by "
        f"{-dy:g} of it in {settings['motion_duration']:g} s, back after a pause; a run held at f_max for a tenth of the "
        "motion fails).</p>"
        + "".join(table)
        + f"<p>The {_strategy(best_ws)} routing gives the largest tension-feasible workspace (best: {_split(best_ws)}, "
        f"{100 * best_ws['workspace_share']:.1f} %), the {_strategy(best_un)} one the smallest PCTC unstable share (best: "
        f"{_split(best_un)}, {100 * best_un['pctc_unstable_share']:.1f} %); the Pareto front has {len(front)} designs: "
        + ", ".join(f"{_strategy(r)} {_split(r)}" for r in front) + ". "
        + _routing_verdict(rows) + "</p>"
        f"<img src='{picture}' alt='Seed 003 §8 routing study: tension-feasible share against PCTC unstable share of "
        "each ten-joint design, by routing strategy, with the Pareto front labelled by its splits'>"
    )


def _routing_verdict(rows: list[dict[str, Any]]) -> str:
    """What the rows say about controlling the robot, from the numbers."""
    shares = [r["pctc_unstable_share"] for r in rows if r["pctc_unstable_share"] is not None]
    done = sum(r["motion_max_tension"] is not None for r in rows)
    no_null = sum(_reason(r["error"]).startswith("tension map") for r in rows if r["motion_max_tension"] is None)
    text = (f"The PCTC is unstable over {100 * min(shares):.0f} to {100 * max(shares):.0f} % of the maps "
            f"(median {100 * sorted(shares)[len(shares) // 2]:.0f} %), and {done} of {len(rows)} designs complete "
            "the motion")
    if no_null:
        text += (f"; {no_null} cannot even start it: at the start the null vector of their tension map has a negative "
                 "entry, so no internal tension keeps every cable taut (seed 001 Eq. 5)")
    if done < len(rows) / 2:
        text += (". With the 3-X robot's springs on ten joints, none of these designs is a robot that a PCTC drives over "
                 "most of its workspace")
    return text + "."


def _reason(error: str | None) -> str:
    if error is None:
        return "none"
    if "null vector" in error:
        return "tension map without a positive null vector at the start"
    if "left the workspace" in error:
        return "diverged (a joint left its range)"
    if "no equilibrium" in error:
        return "no equilibrium at the start"
    if "saturated" in error:
        return "tensions held at f_max"
    return error.split(":")[0]


def _cable_count_study(folder: str, quick: bool, full: bool) -> str:
    grid = None if full else 7 if quick else 13
    start = time.perf_counter()
    rows = seed003.cable_count_study(os.path.join(folder, "study-3x-cables"), grid=grid, workers=2)
    seconds = time.perf_counter() - start
    picture = "study-3x-cables.png"
    save_figure(cable_count_study_figure(rows, title="The 3-X robot with 3 to 6 cables (tensions >= 2 N, a +-3 N force "
                                         "box)"), os.path.join(folder, picture), dpi=110)
    share = {(json.loads(r["parameters"])["routing"]["name"].split()[0], json.loads(r["parameters"])["f_max"]):
             100 * (r["workspace_share"] or 0.0) for r in rows}
    return (
        "<h3>Seed 003 §2.2: the 3-X robot with 3 to 6 cables</h3>"
        "<p>Seed 003 chooses four cables for three joints because \"at least one more cable is required to produce a "
        "sufficiently large wrench-feasible workspace\". The 3-X robot (<code>examples/studies/3x-rigid.toml</code>) "
        "with 3 cables (one right cable per joint), 4 (the 3-X robot), 5 (and a left cable on joint 1) and 6 (a left "
        "and a right cable per joint), its wrench-feasible share of the joint grid (+-60 deg"
        + ("" if grid is None else f", {grid} points per joint")
        + f"): tensions in [2 N, f_max] holding gravity, the springs and every force of a +-3 N box ({len(rows)} designs, "
        f"{seconds:.1f} s; rows in <code>study-3x-cables/</code>). With three cables no pose holds the box "
        f"({share.get(('3', 100.0), 0.0):.1f} % at f_max = 100 N): the springs are the only antagonists. The fourth cable "
        f"gives {share.get(('4', 60.0), 0.0):.1f} % at f_max = 60 N and {share.get(('4', 100.0), 0.0):.1f} % at 100 N; a fifth "
        f"adds {share.get(('5', 60.0), 0.0) - share.get(('4', 60.0), 0.0):.1f} points at 60 N and a sixth "
        f"{share.get(('6', 60.0), 0.0) - share.get(('5', 60.0), 0.0):.1f} more (at 100 N: "
        f"{share.get(('5', 100.0), 0.0) - share.get(('4', 100.0), 0.0):.1f} and "
        f"{share.get(('6', 100.0), 0.0) - share.get(('5', 100.0), 0.0):.1f}).</p>"
        f"<img src='{picture}' alt='Seed 003 §2.2 cable-count study: wrench-feasible share of the 3-X robot with 3 to 6 "
        "cables, for two motor tension limits'>"
    )

"""Simulation section of the report: every scenario of ``examples/`` run and drawn
(paper-style panels), with the numbers the papers give beside ours, and the
seed 003 Table 3 style comparison of the 3-X joint CTC tests 1-3."""

from __future__ import annotations

import copy
import glob
import html
import os
import time
from typing import Any

import numpy as np

from ..scenario import Run, Scenario, load
from ..sim import SimResult

EXAMPLES = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "..", "examples"))

_PANELS = {
    "q": "end effector [m]",
    "tensions": "tensions [N]",
    "alpha": "alpha [deg]",
    "force": "force on the EE [N]",
    "alpha_d": "alpha, alpha_d [deg]",
    "estimate": "alpha_hat - alpha [deg]",
}


def plot_runs(scenario: Scenario, runs: list[Run], path: str) -> str:
    """One row of panels per run (the scenario's ``output.panels``), written to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = list(scenario.output.get("panels", ["q", "tensions", "alpha"]))
    bad = [p for p in panels if p not in _PANELS]
    if bad:
        raise ValueError(f"{scenario.origin}: output.panels: unknown panel {bad[0]!r} (known: {sorted(_PANELS)})")
    coords = str(scenario.output.get("coordinates", "xy"))
    fig, axes = plt.subplots(len(runs), len(panels), figsize=(4.3 * len(panels), 2.9 * len(runs)), squeeze=False)
    for row, run in enumerate(runs):
        r, robot = run.result, run.robot
        for col, panel in enumerate(panels):
            ax = axes[row][col]
            if panel == "q":
                for c in coords:
                    k = "xyg".index(c)
                    line = ax.plot(r.t, r.ee[:, k], label=c)[0]
                    outs = getattr(run.controller, "outputs", "")
                    if c in outs and r.q_d.shape[1] == len(outs):
                        ax.plot(r.t, r.q_d[:, outs.index(c)], "--", color=line.get_color(), label=f"{c}_d")
            elif panel == "tensions":
                for j, cable in enumerate(robot.cables):
                    ax.plot(r.t, r.tensions[:, j], color=cable.color, label=cable.name)
            elif panel in ("alpha", "alpha_d"):
                for i in range(robot.n_joints):
                    line = ax.plot(r.t, np.degrees(r.alpha[:, i]), label=f"alpha{i + 1}")[0]
                    if panel == "alpha_d" and r.q_d.shape[1] == robot.n_joints:
                        ax.plot(r.t, np.degrees(r.q_d[:, i]), "--", color=line.get_color(), lw=0.8)
            elif panel == "force":
                ax.plot(r.t, r.f_measured[:, 0], label="f_x (sensor)")
                ax.plot(r.t, r.f_measured[:, 1], label="f_y (sensor)")
                ax.plot(r.t, r.f_ext[:, 0], "k:", lw=0.8, label="f_x (true)")
            elif panel == "estimate":
                for i in range(robot.n_joints):
                    ax.plot(r.t, np.degrees(r.alpha_measured[:, i] - r.alpha[:, i]), label=f"joint {i + 1}")
            ax.set_ylabel(_PANELS[panel])
            ax.set_xlabel("t [s]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=6)
        stop = "" if r.stopped is None else f" - stopped at {r.stopped[0]:.2f} s"
        axes[row][0].set_title(run.label + stop, fontsize=9, loc="left")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _summary(scenario: Scenario, run: Run) -> str:
    r = run.result
    parts = []
    if r.stopped is not None:
        parts.append(f"stopped at {r.stopped[0]:.2f} s: {html.escape(r.stopped[1])}")
    outs = getattr(run.controller, "outputs", "")
    if outs and r.q_d.shape[1] == len(outs):
        err = np.abs(np.column_stack([r.ee[:, "xyg".index(c)] for c in outs]) - r.q_d)
        parts.append(f"EE error mean {err.mean():.2e} m, max {err.max():.2e} m")
    if r.saturated.any():
        first = np.argmax(r.saturated)
        parts.append(f"first saturation at t = {r.t[first]:.2f} s, alpha = "
                     f"[{', '.join(f'{v:.1f}' for v in np.degrees(r.alpha[first]))}] deg")
    contact = r.f_ext[:, 0] != 0
    if contact.any():
        fx = r.f_ext[contact, 0]
        parts.append(f"wall/user force x: median {np.median(fx):.2f} N, range [{fx.min():.2f}, {fx.max():.2f}] N "
                     f"over {contact.mean() * 100:.0f} % of the run")
    return "; ".join(parts) or "completed"


def _estimation_and_tracking(r: SimResult) -> tuple[float, float]:
    """Seed 003 Table 3's errors [deg]: e_alpha = mean |alpha - alpha_hat|, e = mean |alpha_d - alpha_hat|."""
    return (float(np.degrees(np.abs(r.alpha - r.alpha_measured)).mean()),
            float(np.degrees(np.abs(r.q_d - r.alpha_measured)).mean()))


def _table3(folder: str) -> str:
    """Seed 003 Table 3 style: tests 1-3 on a rigid-cable and an elastic-cable plant."""
    path = os.path.join(EXAMPLES, "seed003-sec7-3x-joint-ctc.toml")
    if not os.path.exists(path):
        return ""
    sc = load(path)
    paper = sc.paper
    rows = []
    for plant in ("rigid", "elastic"):
        over: dict[str, Any] = {"plant": {"cables": plant}}
        if plant == "rigid":
            over["simulation"] = {"substeps": 10}
        data = dict(sc.data)
        data["variants"] = [{**v, **{k: {**v.get(k, {}), **val} for k, val in over.items()}} for v in sc.data["variants"]]
        for run in Scenario(data, sc.origin, sc.base_dir).run():
            r = run.result
            e_alpha, e = _estimation_and_tracking(r)
            e_true = np.degrees(np.abs(r.q_d - r.alpha)).mean()
            rows.append((plant, run.label, e_alpha, e, e_true, r.stopped))
    out = ["<table border='1' cellpadding='4'><tr><th>control</th><th>rigid-cable plant: e_alpha, e [deg]</th>"
           "<th>elastic-cable plant (Table 2): e_alpha, e [deg]</th><th>paper, experiment (§7): e_alpha, e [deg]</th></tr>"]
    tests = [lbl for p, lbl, *_ in rows if p == "rigid"]
    for k, label in enumerate(tests):
        cells = []
        for plant in ("rigid", "elastic"):
            _, _, ea, e, et, stopped = [row for row in rows if row[0] == plant][k]
            cells.append(f"{ea:.2f}, {e:.2f} (true {et:.2f})" + (" stopped" if stopped else ""))
        pe = (f"{paper['estimation_deg'][k]:.2f}, {paper['tracking_deg'][k]:.2f}"
              if k < len(paper.get("estimation_deg", [])) else "-")
        out.append(f"<tr><td>{html.escape(label)}</td><td>{cells[0]}</td><td>{cells[1]}</td><td>{pe}</td></tr>")
    out.append("</table>")
    return ("<h3>Seed 003 Table 3 style: 3-X joint CTC, tests 1-3</h3><p>e_alpha = mean |alpha - alpha_hat| "
            "(estimation from the motor encoders, Eq. 35), e = mean |alpha_d - alpha_hat| (tracking as the "
            "controller sees it); 'true' = mean |alpha_d - alpha|. Seed 003 Table 3 gives, for the test 1 "
            "control with pulleys on the identification trajectory: rigid-cable simulation e_alpha = 0.35, "
            "e = 0.08 deg; identified-cable simulation 1.68, 0.11 deg; experiment 2.69, 0.64 deg. The §7 "
            "experiments give the right-hand column. Our trajectory timing, I_a and encoder resolution are "
            "assumptions (see the scenario file), so only the trends compare. The last row is not in the paper: "
            "Eq. 58 with its stiffness at the cable tension t_c = f - friction (Eq. 54's) instead of the motor "
            "force f.</p>" + "".join(out))


# seed 003 Table 3: (e_alpha, e) [deg] of the control with and without pulleys, simulated on the
# identification trajectory with the rigid and the identified cable model
PAPER_TABLE3 = {("with pulleys", "rigid"): (0.35, 0.08), ("with pulleys", "elastic"): (1.68, 0.11),
                ("without pulleys", "rigid"): (2.00, 0.21), ("without pulleys", "elastic"): (2.88, 0.26)}


def _table3_identification_trajectory(examples: str = EXAMPLES) -> str:
    """Seed 003 Table 3 itself: the identification trajectory under a control that compensates the
    friction and estimates alpha by Eq. 35 without elasticity, its model with the pulleys or
    with r = 0, on the plant with rigid or with elastic cables (Table 2)."""
    path = os.path.join(examples, "seed003-sec5-identification.toml")
    if not os.path.exists(path):
        return ""
    sc = load(path)
    cells = {}
    for model_label, model in (("with pulleys", None), ("without pulleys", {"pulley_radius": 0.0})):
        for plant in ("rigid", "elastic"):
            data = copy.deepcopy(sc.data)
            data["plant"]["cables"] = plant
            data["controller"]["friction_compensation"] = True
            data["sensors"]["estimator_elastic"] = False
            if plant == "rigid":
                data["simulation"]["substeps"] = 10
            if model:
                data["controller"]["model"] = model
            r = Scenario(data, sc.origin, sc.base_dir).run()[0].result
            e_alpha, e = _estimation_and_tracking(r)
            cells[(model_label, plant)] = f"{e_alpha:.2f}, {e:.2f}" + (" (stopped)" if r.stopped else "")
    rows = "".join(
        f"<tr><td>{m}</td>" + "".join(
            f"<td>{cells[(m, p)]}</td><td>{PAPER_TABLE3[(m, p)][0]:.2f}, {PAPER_TABLE3[(m, p)][1]:.2f}</td>"
            for p in ("rigid", "elastic")) + "</tr>"
        for m in ("with pulleys", "without pulleys"))
    return ("<h3>Seed 003 Table 3: pulleys in the control model, on the identification trajectory</h3>"
            "<p>e_alpha = mean |alpha - alpha_hat|, e = mean |alpha_d - alpha_hat| [deg]. The run of "
            "<code>examples/seed003-sec5-identification.toml</code> under the joint CTC with friction compensation "
            "and alpha from the motor encoders by Eq. 35 without elasticity (§5.6: 'the two controls consider the "
            "friction model ... neglecting cable elasticity'); the control's model (and its estimator's, "
            "<code>[controller] model</code>) has the pulleys or r = 0; the plant has the pulleys, the friction, and "
            "rigid or elastic (Table 2) cables. The trajectory's timing and f_max are assumptions (see the "
            "scenario file).</p><table border='1' cellpadding='4'><tr><th>control</th><th>rigid cables: xjoint</th>"
            f"<th>seed 003</th><th>identified cable model: xjoint</th><th>seed 003</th></tr>{rows}</table>")


def sim_section(folder: str, examples: str = EXAMPLES, runs_by_name: dict[str, list[Run]] | None = None) -> str:
    """Runs every scenario of ``examples`` and writes its figure and CSV logs into ``folder``;
    ``runs_by_name`` (if given) receives the runs of each scenario, by its name."""
    os.makedirs(folder, exist_ok=True)
    parts = ["<section id='simulation'><h2>Simulation</h2><p>Every scenario file of <code>examples/</code> "
             "(reproduce one with <code>xjoint simulate examples/NAME.toml -o out/</code>). Plant RK4 at "
             "the scenario's substeps, controller at its period with zero-order hold.</p>"]
    for path in sorted(glob.glob(os.path.join(examples, "*.toml"))):
        sc = load(path)
        t0 = time.perf_counter()
        runs = sc.run()
        elapsed = time.perf_counter() - t0
        if runs_by_name is not None:
            runs_by_name[sc.name] = runs
        fig = plot_runs(sc, runs, os.path.join(folder, f"sim-{sc.name}.png"))
        for k, run in enumerate(runs):
            run.result.to_csv(os.path.join(folder, f"sim-{sc.name}-{k}.csv"))
        simulated = sum(float(r.result.t[-1]) if len(r.result.t) else 0.0 for r in runs)
        items = "".join(f"<li>{html.escape(r.label)}: {_summary(sc, r)}</li>" for r in runs)
        parts.append(f"<h3>{html.escape(sc.name)}</h3><p>{html.escape(sc.description)} "
                     f"({html.escape(str(sc.data.get('source', '')))}; {simulated:.0f} s simulated in "
                     f"{elapsed:.1f} s)</p><ul>{items}</ul><img src='{os.path.basename(fig)}' style='width:100%;height:auto'>")
    parts.append(_table3(folder))
    parts.append(_table3_identification_trajectory(examples))
    parts.append("</section>")
    return "".join(parts)

"""The figures of xjoint.plots follow Matplotlib's conventions: every function returns the Figure,
one that draws on given axes draws there and returns their figure; the package imports the API
only (not the papers, not the report); the former names warn, naming their successor, and still
write their files."""

from __future__ import annotations

import ast
import glob
import os
import subprocess
import sys
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import xjoint  # noqa: E402
from xjoint import plots, scenario  # noqa: E402
from xjoint.workspace import feasible_workspace  # noqa: E402

SCENARIO = """
name = "t"
[robot]
preset = "2j2c"
[controller]
kind = "pctc"
outputs = "x"
[trajectory]
moves = [{ to_pose_deg = [10.0, 10.0], duration = 0.2 }]
[simulation]
duration = 0.3
"""


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def map_2d():
    robot = xjoint.Robot.preset("3j3c-degenerate")
    axis = np.linspace(-60.0, 60.0, 7)
    return robot, xjoint.stability_map(robot, xjoint.Pctc(robot, outputs="xy"), axes=np.radians([axis, axis]))


@pytest.fixture(scope="module")
def runs():
    sc = scenario.loads(SCENARIO)
    return sc, sc.run()


def _workspace():
    robot = xjoint.Robot.preset("3j3c-degenerate")
    axis = np.linspace(-40.0, 40.0, 5)
    return feasible_workspace(robot, axes=np.radians([axis, axis]), f_min=5.0, f_max=100.0)


def _study_rows():
    import json

    springs = [{"parameters": json.dumps({"k_left": [kl] * 3, "k_right": [kr] * 3}), "error": None,
                "pctc_unstable_share": 0.01 * kl / 100, "workspace_share": 0.5} for kl in (200.0, 600.0) for kr in (200.0, 600.0)]
    routing = [{"parameters": json.dumps({"routing": {"strategy": s, "split": [2, 2, 6]}}), "workspace_share": w,
                "pctc_unstable_share": u, "motion_max_tension": t}
               for s, w, u, t in (("hybrid", 0.4, 0.2, 50.0), ("side-routed", 0.6, 0.5, None), ("strut-routed", 0.3, 0.1, None))]
    counts = [{"parameters": json.dumps({"routing": {"name": f"{n} cables"}, "f_max": f}), "workspace_share": 0.1 * n}
              for n in (3, 4) for f in (60.0, 100.0)]
    return springs, routing, counts


def _latency_csv(path):
    rows = ["timing,case,bin_low_us,bin_high_us,count"]
    for timing in ("step", "sensors+step"):
        for k, count in enumerate((5, 50, 3)):
            rows.append(f"{timing},pctc,{10 ** (k / 10):.4f},{10 ** ((k + 1) / 10):.4f},{count}")
    path.write_text("\n".join(rows) + "\n")
    return str(path)


def _spatial_figures() -> dict[str, Figure]:
    robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    ctrl = xjoint.SpatialController(robot, outputs=("x", "y", "z"))
    q0 = np.r_[0.0, robot.rest_pose()]
    start = ctrl.task_values(q0, np.zeros(5))[0]
    run = xjoint.simulate_spatial(robot, ctrl, xjoint.trajectory.cycloidal(start, start + [0.01, 0.0, -0.02], 0.2))
    turning = xjoint.SpatialController(robot, outputs=("psi", "xl", "yl"))
    y = turning.task_values(q0, np.zeros(5))[0]
    return {
        "spatial_robot_figure": plots.spatial_robot_figure(robot, np.r_[0.3, robot.rest_pose()]),
        "spatial_run_figure": plots.spatial_run_figure(run),
        "omega_map_figure": plots.omega_map_figure(xjoint.omega_map(robot, turning, [0.0, y[1], y[2]], [0.0, 2.0, 4.0])),
        "target_map_figure": plots.target_map_figure(xjoint.target_map(robot, turning, [0.0, y[1], y[2]],
                                                                       {"xl": y[1] + np.array([-0.01, 0.0, 0.01]),
                                                                        "yl": y[2] + np.array([0.0, 0.01])})),
    }


def _plan_figures() -> dict[str, Figure]:
    """The planning figures on a made-up plan and run (arrays of the right shapes; no solver)."""
    from xjoint.strike import Plan, Tracking

    robot = xjoint.Robot.preset("4j3c-force")
    t = np.linspace(0.0, 0.2, 9)
    alpha = np.outer(t, [0.1, 0.1, -0.1, 0.2])
    ee = np.array([robot.end_effector(a) for a in alpha])
    plan = Plan(t=t, alpha=alpha, alpha_dot=np.zeros_like(alpha), alpha_ddot=np.zeros_like(alpha),
                tensions=np.full((9, 3), 20.0), ee=ee, ee_velocity=np.ones((9, 2)), duration=0.2, phase_ends=(0.1, 0.2),
                hit=4, robot=robot, t_bounds=(np.full(3, 10.0), np.full(3, 90.0)))
    run = Tracking(t=t, alpha=alpha, alpha_dot=alpha, ee=ee, ee_velocity=np.ones((9, 2)), q_d=ee[:, :2],
                   tensions=np.full((9, 3), 25.0), state=np.zeros((9, 2)), error=np.zeros(9),
                   saturated=np.zeros(9, dtype=bool))
    topp = xjoint.time_optimal(xjoint.Robot.preset("3x-fully-actuated"), [[0.0, 0.0, 0.0], [0.2, -0.1, 0.1]],
                               t_max=60.0, grid=50)
    return {
        "velocity_profile_figure": plots.velocity_profile_figure({"3-X": topp}),
        "strike_figure": plots.strike_figure(plan, {"PCTC": run}),
        "tracking_tensions_figure": plots.tracking_tensions_figure(plan, {"PCTC": run}),
        "stability_along_figure": plots.stability_along_figure({"PCTC": (t, -t, -10.0)}, plan.phase_ends),
    }


def test_every_figure_function_returns_a_figure(map_2d, runs, tmp_path):
    robot, m = map_2d
    sc, rs = runs
    two = xjoint.Robot.preset("2j2c")
    line = xjoint.stability_map(two, xjoint.Pctc(two, outputs="x"), axes=np.radians([np.linspace(-60.0, 60.0, 9)]))
    six = xjoint.Robot.preset("6j4c-degenerate")
    cube = np.linspace(-30.0, 30.0, 3)
    sections = xjoint.stability_map(six, xjoint.Pctc(six, outputs="xyg"),
                                    axes=[np.radians(a) for a in (np.array([0.0, 20.0]), cube, cube)])
    springs, routing, counts = _study_rows()
    n = 40
    samples = SimpleNamespace(t=np.linspace(0.0, 1.0, n))
    series = np.ones((n, 3))
    run = SimpleNamespace(t=np.linspace(0, 1, 5), ee=np.zeros((5, 3)), f_ext=np.zeros((5, 2)))
    figures = {
        "robot_figure": plots.robot_figure(robot, [0.2, 0.1, -0.3]),
        "configurations_figure": plots.configurations_figure(robot, {"1": np.zeros(3), "2": np.array([0.2, 0.2, -0.2])},
                                                             paths=[("1", "2")], title="two", wall_x=-0.1),
        "runs_figure": plots.runs_figure(sc, rs),
        "two_plants_figure": plots.two_plants_figure(run, run),
        "map_figure": plots.map_figure(robot, {"PCTC": m}, stars=[("rest", 0.0, 0.0, "black")]),
        "map_line_figure": plots.map_line_figure(line, title="2J2C"),
        "map_sections_figure": plots.map_sections_figure({"PCTC": sections}),
        "workspace_figure": plots.workspace_figure(_workspace(), title="3J3C"),
        "spring_study_figure": plots.spring_study_figure(springs),
        "routing_study_figure": plots.routing_study_figure(routing, routing[:1], title="routings"),
        "cable_count_study_figure": plots.cable_count_study_figure(counts, title="cables"),
        "identification_figure": plots.identification_figure(samples, (series, series, series), (series, series),
                                                             (series, series), title="identification"),
        "latency_figure": plots.latency_figure(_latency_csv(tmp_path / "hist.csv")),
        **_spatial_figures(),
        **_plan_figures(),
    }
    assert set(figures) == {n for n in plots.__all__ if n.endswith("_figure")}
    for name, fig in figures.items():
        assert isinstance(fig, Figure), name
        assert fig.axes and any(ax.lines or ax.collections or ax.patches or ax.images for ax in fig.axes), name
    assert len(figures["map_figure"].axes) == 2 and len(figures["map_sections_figure"].axes) == 2


def test_given_axes_are_drawn_into_and_their_figure_returned(map_2d):
    robot, m = map_2d
    two = xjoint.Robot.preset("2j2c")
    line = xjoint.stability_map(two, xjoint.Pctc(two, outputs="x"), axes=np.radians([np.linspace(-60.0, 60.0, 9)]))
    _, routing, counts = _study_rows()
    fig, axes = plt.subplots(2, 4)
    drawn = [
        (plots.robot_figure(robot, [0.2, 0.1, -0.3], ax=axes[0, 0]), [axes[0, 0]]),
        (plots.map_line_figure(line, ax=axes[0, 1]), [axes[0, 1]]),
        (plots.map_figure(robot, {"PCTC": m}, ax=[axes[0, 2], axes[0, 3]]), [axes[0, 2], axes[0, 3]]),
        (plots.workspace_figure(_workspace(), title="given", ax=[axes[1, 0], axes[1, 1]]), [axes[1, 0], axes[1, 1]]),
        (plots.routing_study_figure(routing, routing[:1], ax=axes[1, 2]), [axes[1, 2]]),
        (plots.cable_count_study_figure(counts, ax=axes[1, 3]), [axes[1, 3]]),
    ]
    for returned, used in drawn:
        assert returned is fig
        for ax in used:
            assert ax.lines or ax.collections or ax.patches, ax
    assert plt.get_fignums() == [fig.number]  # no other figure was made
    assert axes[0, 0].get_legend() is not None and "3j3c-degenerate" in axes[0, 0].get_title()
    assert axes[1, 0].get_title().startswith("given")
    with pytest.raises(xjoint.XjointError, match="ax: expected 2 axes"):
        plots.map_figure(robot, {"PCTC": m}, ax=axes[0, 2])


def test_plots_import_the_api_only():
    code = ("import sys, xjoint.plots; "
            "print(sorted(m for m in sys.modules if m.startswith(('xjoint.papers', 'xjoint.report', 'xjoint.cli'))))")
    env = dict(os.environ, MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout
    assert out.strip() == "[]"
    # nor does any module of the package name them at its top level (the deprecated wrappers
    # import the report or the papers when called)
    for path in glob.glob(os.path.join(os.path.dirname(plots.__file__), "*.py")):
        tree = ast.parse(open(path).read())
        for node in tree.body:
            if isinstance(node, ast.ImportFrom):
                assert not (node.module or "").startswith(("papers", "report", "cli")), (path, node.module)
                assert "xjoint.papers" not in (node.module or "") and "xjoint.report" not in (node.module or "")


def test_former_names_warn_and_still_write(map_2d, runs, tmp_path):
    robot, m = map_2d
    sc, rs = runs
    with pytest.warns(DeprecationWarning, match=r"save_drawing.*xjoint\.plots\.robot_figure"):
        assert plots.save_drawing(robot, [0.1, 0.1, 0.1], str(tmp_path / "robot.png")) is None
    assert (tmp_path / "robot.png").stat().st_size > 0
    with pytest.warns(DeprecationWarning, match=r"draw_robot.*xjoint\.plots\.robot_figure"):
        ax = plots.draw_robot(robot, [0.1, 0.1, 0.1])
    assert ax.lines
    with pytest.warns(DeprecationWarning, match=r"plot_runs.*xjoint\.plots\.runs_figure"):
        path = plots.plot_runs(sc, rs, str(tmp_path / "runs.png"))
    assert path == str(tmp_path / "runs.png") and os.path.exists(path) and os.path.exists(tmp_path / "runs.svg")
    with pytest.warns(DeprecationWarning, match=r"map_figure\(folder, robot, maps, name, \.\.\.\).*map_figure\(robot, maps"):
        name = plots.map_figure(str(tmp_path), robot, {"PCTC": m}, "map.png")
    assert name == "map.png" and os.path.exists(tmp_path / "map.png") and os.path.exists(tmp_path / "map.svg")
    # a figure of the papers' items: now the report's
    steps = {5.0: (np.linspace(0, 1, 5), np.zeros(5), np.zeros(5))}
    with pytest.warns(DeprecationWarning, match=r"plot_cobot_steps.*xjoint\.report\.figures\.cobot_steps_figure"):
        name = plots.plot_cobot_steps(str(tmp_path), steps)
    assert os.path.exists(tmp_path / name) and os.path.exists(tmp_path / name.replace(".png", ".svg"))
    with pytest.warns(DeprecationWarning, match=r"xjoint\.papers\.det_jc_at_equilibria"):
        det = plots.det_jc_at_equilibria(robot, m)
    assert det.shape == m.max_real.shape
    assert plt.get_fignums() == [ax.figure.number]  # every deprecated writer closed its figure


def test_the_report_figures_return_figures():
    from xjoint.report import figures

    steps = {5.0: (np.linspace(0, 1, 5), np.zeros(5), np.zeros(5)), 40.0: (np.linspace(0, 1, 5), np.ones(5), np.zeros(5))}
    fig = figures.cobot_steps_figure(steps)
    assert isinstance(fig, Figure) and len(fig.axes[0].lines) == 3


def test_star_labels_overlap_neither_each_other_nor_other_stars() -> None:
    """Two stars a few degrees apart (the prototype's rest pose and the paper's, the CTC onset) get
    labels that overlap no other label and no other star, in the joint and the task panel; the
    colour key of a narrow figure wraps instead of running off its sides."""
    robot = xjoint.Robot.preset("3j3c-prototype")
    axis = np.radians(np.linspace(-60.0, 60.0, 13))
    m = xjoint.stability_map(robot, xjoint.Pctc(robot, outputs="xy"), axes=[axis, axis])
    stars = [("rest", 0.0, 0.0, "black"), ("rest, seed 001", 4.0, 3.0, "white"), ("CTC onset", 8.0, 8.0, "green"),
             ("1", 12.0, 0.0, "red")]
    fig = plots.map_figure(robot, {"PCTC": m}, stars=stars)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for ax in fig.axes:
        labels = [t for t in ax.texts if t.get_text() in {s[0] for s in stars}]
        assert len(labels) == len(stars)
        boxes = [t.get_window_extent(renderer) for t in labels]
        for i in range(len(boxes)):
            for j in range(i + 1, len(boxes)):
                assert not boxes[i].overlaps(boxes[j]), (labels[i].get_text(), labels[j].get_text())
        half = 13 * fig.dpi / 72 / 2
        for t, box in zip(labels, boxes, strict=True):
            for other in labels:
                if other is t:
                    continue
                x, y = ax.transData.transform(other.xy)
                assert not (box.x0 < x + half and x - half < box.x1 and box.y0 < y + half and y - half < box.y1), \
                    (t.get_text(), "covers the star of", other.get_text())
    plt.close(fig)
    six = xjoint.Robot.preset("6j4c-degenerate")
    cube = np.linspace(-30.0, 30.0, 3)
    narrow = plots.map_sections_figure({"PCTC": xjoint.stability_map(six, xjoint.Pctc(six, outputs="xyg"), axes=[
        np.radians(a) for a in (np.array([0.0]), cube, cube)])})
    narrow.canvas.draw()
    key = narrow.legends[0].get_window_extent(narrow.canvas.get_renderer())  # type: ignore[attr-defined]
    assert key.x0 >= 0.0 and key.x1 <= narrow.bbox.width
    plt.close(narrow)

"""The former names of :mod:`xjoint.plots`, kept for one release: each warns
(:class:`DeprecationWarning`, naming its successor), draws with the successor and writes the
file(s) it wrote before, and returns what it returned. The figures of the papers' items moved to
:mod:`xjoint.report.figures`, and ``det_jc_at_equilibria`` is :mod:`xjoint.papers`'s: their
wrappers import those when called, never when :mod:`xjoint.plots` is imported."""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .ident import identification_figure
from .latency import latency_figure
from .maps import MapStar, map_figure, map_line_figure, map_sections_figure
from .robot import configurations_figure, robot_figure
from .runs import runs_figure, two_plants_figure
from .studies import cable_count_study_figure, routing_study_figure, spring_study_figure
from .workspace import workspace_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..ident import Samples
    from ..robot import Robot
    from ..scenario import Run, Scenario
    from ..stability import StabilityMap
    from ..workspace import FeasibleWorkspace


def _deprecated(old: str, new: str, *, stacklevel: int = 3) -> None:
    warnings.warn(f"xjoint.plots.{old} is deprecated and will be removed in the next release: use {new}, which returns "
                  "the Matplotlib Figure (save it with Figure.savefig)", DeprecationWarning, stacklevel=stacklevel)


def _write(fig: Figure, path: str, *, dpi: int, svg: bool = True, **options: Any) -> None:
    """What the former functions wrote: ``path`` and, for a PNG with ``svg``, an SVG beside it;
    then the figure is closed."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi, **options)
    if svg and path.endswith(".png"):
        fig.savefig(path[:-4] + ".svg", **options)
    plt.close(fig)


def _axes_as_before(ax: Axes | None) -> Axes:
    import matplotlib.pyplot as plt

    return ax if ax is not None else plt.subplots(figsize=(4.5, 6.0))[1]


def draw_robot(robot: Robot, alpha: ArrayLike, *, ax: Axes | None = None, title: str | None = None,
               show_springs: bool = True, show_cables: bool = True, **_: Any) -> Axes:
    """Deprecated: :func:`xjoint.plots.robot_figure` (which returns the figure). Draws the robot at
    joint angles ``alpha`` [rad] on ``ax`` (a new figure if None) and returns the axes."""
    _deprecated("draw_robot", "xjoint.plots.robot_figure")
    ax = _axes_as_before(ax)
    robot_figure(robot, alpha, ax=ax, title=title, show_springs=show_springs, show_cables=show_cables)
    return ax


def save_drawing(robot: Robot, alpha: ArrayLike, path: str, **kwargs: Any) -> None:
    """Deprecated: :func:`xjoint.plots.robot_figure`, then ``Figure.savefig``. Draws the robot and
    writes the picture (PNG, SVG, PDF by extension, 150 dpi)."""
    _deprecated("save_drawing", "xjoint.plots.robot_figure")
    options = {k: kwargs[k] for k in ("title", "show_springs", "show_cables") if k in kwargs}
    ax = _axes_as_before(None)
    fig = robot_figure(robot, alpha, ax=ax, **options)
    fig.tight_layout()
    _write(fig, path, dpi=150, svg=False)


def plot_runs(scenario: Scenario, runs: list[Run], path: str, *, columns: int = 3) -> str:
    """Deprecated: :func:`xjoint.plots.runs_figure`. Writes the runs' panels to ``path`` (PNG) and
    beside it as SVG; returns ``path``."""
    import matplotlib

    _deprecated("plot_runs", "xjoint.plots.runs_figure")
    matplotlib.use("Agg")
    _write(runs_figure(scenario, runs, columns=columns), path, dpi=100)
    return path


def _det_at_equilibria(robot: Robot, maps: Mapping[str, StabilityMap], outputs: str) -> dict[str, np.ndarray]:
    from ..papers import det_jc_at_equilibria

    return {law: det_jc_at_equilibria(robot, m, outputs) for law, m in maps.items()}


def map_figure_to_file(folder: str, robot: Robot, maps: Mapping[str, StabilityMap], name: str,
                       labels: tuple[str, str] = ("alpha_I", "alpha_II"), *, outputs: str = "xy",
                       stars: Sequence[MapStar] | None = None) -> str:
    """The former ``map_figure(folder, robot, maps, name, ...)``: the maps with the singularity
    curve at their equilibria (for ``outputs``), written to ``folder/name`` and as SVG; returns
    ``name``."""
    _deprecated("map_figure(folder, robot, maps, name, ...)", "xjoint.plots.map_figure(robot, maps, singular=...)",
                stacklevel=4)
    fig = map_figure(robot, maps, singular=_det_at_equilibria(robot, maps, outputs), labels=labels, stars=stars)
    _write(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_map_line(path: str, axis_deg: np.ndarray, m: StabilityMap, title: str) -> str:
    """Deprecated: :func:`xjoint.plots.map_line_figure`. A map over one reduced angle written to
    ``path``, returned (drawn over the map's own ``axes[0]`` in degrees, which ``axis_deg`` was)."""
    _deprecated("plot_map_line", "xjoint.plots.map_line_figure")
    _write(map_line_figure(m, title=title), path, dpi=130, svg=False)
    return path


def plot_map_sections(folder: str, axis_deg: np.ndarray, maps: dict[str, StabilityMap], sections: list[float],
                      name: str, robot: Robot | None = None, outputs: str = "xyg") -> str:
    """Deprecated: :func:`xjoint.plots.map_sections_figure`. The sections of maps over three
    angles (drawn over the maps' own axes, which ``axis_deg`` and ``sections`` were), with the
    singularity curve at the equilibria given ``robot``, written to ``folder/name`` and as SVG;
    returns ``name``."""
    _deprecated("plot_map_sections", "xjoint.plots.map_sections_figure")
    singular = {} if robot is None else _det_at_equilibria(robot, maps, outputs)
    _write(map_sections_figure(maps, singular=singular), os.path.join(folder, name), dpi=100)
    return name


def plot_workspace(path: str, ws: FeasibleWorkspace, title: str) -> str:
    """Deprecated: :func:`xjoint.plots.workspace_figure`. The feasible workspace written to
    ``path``, returned."""
    _deprecated("plot_workspace", "xjoint.plots.workspace_figure")
    _write(workspace_figure(ws, title=title), path, dpi=110, svg=False)
    return path


def plot_identification(folder: str, s: Samples, reconstruction: tuple[Any, ...], noise: float) -> str:
    """Deprecated: :func:`xjoint.plots.identification_figure`. ``reconstruction`` = (Gamma_m,
    Gamma_rf, Gamma_r, tensions with constant stiffness, with model 2); written to
    ``folder/ident-3x.png`` and as SVG; returns the file name."""
    _deprecated("plot_identification", "xjoint.plots.identification_figure")
    gm, grf, gr, lin, var = reconstruction
    fig = identification_figure(s, (gm, grf, gr), lin, var, title=f"seed 003 Fig. 4 style, camera noise {noise:g} deg")
    fig.axes[1].set_title("Fig. 5 style: constant stiffness", fontsize=9)
    fig.axes[2].set_title("Fig. 7 style: stiffness growing with tension", fontsize=9)
    _write(fig, os.path.join(folder, "ident-3x.png"), dpi=110)
    return "ident-3x.png"


def plot_latency(hist_csv: str, out: str) -> str:
    """Deprecated: :func:`xjoint.plots.latency_figure`. The latency histograms written to ``out``,
    returned."""
    _deprecated("plot_latency", "xjoint.plots.latency_figure")
    _write(latency_figure(hist_csv), out, dpi=110, svg=False)
    return out


def plot_configurations(folder: str, robot: Robot, configurations: dict[str, np.ndarray],
                        paths: list[tuple[str, str]], name: str, title: str,
                        extra: dict[str, np.ndarray] | None = None, *, wall_x: float | None = None,
                        trace: np.ndarray | None = None, prefix: str = "configuration ") -> str:
    """Deprecated: :func:`xjoint.plots.configurations_figure`. Written to ``folder/name`` and as
    SVG; returns ``name``."""
    _deprecated("plot_configurations", "xjoint.plots.configurations_figure")
    fig = configurations_figure(robot, configurations, paths=paths, title=title, extra=extra, wall_x=wall_x, trace=trace,
                                prefix=prefix)
    _write(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_two_plants(folder: str, ours: Any, theirs: Any, name: str = "mujoco-fig11-two-plants.png") -> str:
    """Deprecated: :func:`xjoint.plots.two_plants_figure`. Written to ``folder/name`` and as SVG;
    returns ``name``."""
    _deprecated("plot_two_plants", "xjoint.plots.two_plants_figure")
    _write(two_plants_figure(ours, theirs), os.path.join(folder, name), dpi=110)
    return name


def plot_spring_study(folder: str, rows: list[dict[str, Any]], name: str = "study-3j3c-springs.png") -> str:
    """Deprecated: :func:`xjoint.plots.spring_study_figure`. Written to ``folder/name`` and as
    SVG; returns ``name``."""
    _deprecated("plot_spring_study", "xjoint.plots.spring_study_figure")
    _write(spring_study_figure(rows), os.path.join(folder, name), dpi=110)
    return name


def plot_routing_study(folder: str, rows: list[dict[str, Any]], front: list[dict[str, Any]],
                       name: str = "study-10j4c-routing.png") -> str:
    """Deprecated: :func:`xjoint.plots.routing_study_figure`. The seed 003 §8 routing study written
    to ``folder/name`` and as SVG; returns ``name``."""
    _deprecated("plot_routing_study", "xjoint.plots.routing_study_figure")
    fig = routing_study_figure(rows, front, title="Ten X-joints, four cables: routing strategies and splits into metamodules")
    _write(fig, os.path.join(folder, name), dpi=110)
    return name


def plot_cable_count_study(folder: str, rows: list[dict[str, Any]], name: str = "study-3x-cables.png") -> str:
    """Deprecated: :func:`xjoint.plots.cable_count_study_figure`. The seed 003 §2.2 study written
    to ``folder/name`` and as SVG; returns ``name``."""
    _deprecated("plot_cable_count_study", "xjoint.plots.cable_count_study_figure")
    fig = cable_count_study_figure(rows, title="The 3-X robot with 3 to 6 cables (tensions >= 2 N, a +-3 N force box)")
    _write(fig, os.path.join(folder, name), dpi=110)
    return name


# --- the figures of the papers' items, now the report's ------------------------------------------------------------


def plot_fmin_sweep(folder: str, sweep: dict[str, np.ndarray], robot: Robot) -> list[str]:
    """Deprecated: :func:`xjoint.report.figures.fmin_sweep_figure` and
    :func:`~xjoint.report.figures.fmin_poses_figure`. Seed 001 Figs. 3-4 written into ``folder``
    (and as SVG); returns the two file names."""
    from ..report import figures

    _deprecated("plot_fmin_sweep", "xjoint.report.figures.fmin_sweep_figure and fmin_poses_figure")
    names = ["statics-6j4c-angles.png", "statics-6j4c-poses.png"]
    _write(figures.fmin_sweep_figure(sweep, robot), os.path.join(folder, names[0]), dpi=130)
    _write(figures.fmin_poses_figure(sweep, robot), os.path.join(folder, names[1]), dpi=130)
    return names


def plot_sweep_2j2c(folder: str, s: dict[str, np.ndarray], paper_deg: dict[str, tuple[float, float]],
                    clip: float = 12.0) -> str:
    """Deprecated: :func:`xjoint.report.figures.sweep_2j2c_figure`. Seed 001 Figs. 6-7 and 12-13
    written to ``folder/stability-2j2c.png`` and as SVG; returns the file name."""
    from ..report import figures

    _deprecated("plot_sweep_2j2c", "xjoint.report.figures.sweep_2j2c_figure")
    _write(figures.sweep_2j2c_figure(s, paper_deg, clip=clip), os.path.join(folder, "stability-2j2c.png"), dpi=120)
    return "stability-2j2c.png"


def plot_friction_map(folder: str, fv: dict[str, np.ndarray], paper_deg: tuple[float, float]) -> str:
    """Deprecated: :func:`xjoint.report.figures.friction_map_figure`. Seed 001 Fig. 12 written to
    ``folder/stability-2j2c-friction.png`` and as SVG; returns the file name."""
    from ..report import figures

    _deprecated("plot_friction_map", "xjoint.report.figures.friction_map_figure")
    _write(figures.friction_map_figure(fv, paper_deg), os.path.join(folder, "stability-2j2c-friction.png"), dpi=120)
    return "stability-2j2c-friction.png"


def plot_wall_paths(folder: str, ys: np.ndarray, curves: dict[str, np.ndarray], wall_x: float,
                    clip: float = 15.0) -> str:
    """Deprecated: :func:`xjoint.report.figures.wall_paths_figure`. Seed 000 Figs. 5 and 7 written
    to ``folder/stability-4j3c-wall.png`` and as SVG; returns the file name."""
    from ..report import figures

    _deprecated("plot_wall_paths", "xjoint.report.figures.wall_paths_figure")
    _write(figures.wall_paths_figure(ys, curves, wall_x, clip=clip), os.path.join(folder, "stability-4j3c-wall.png"),
           dpi=110)
    return "stability-4j3c-wall.png"


def plot_contact_spikes(folder: str, rows: list[dict[str, Any]], name: str = "discussion-contact-spike.png") -> str:
    """Deprecated: :func:`xjoint.report.figures.contact_spikes_figure`. Written to ``folder/name``
    and as SVG; returns ``name``."""
    from ..report import figures

    _deprecated("plot_contact_spikes", "xjoint.report.figures.contact_spikes_figure")
    _write(figures.contact_spikes_figure(rows), os.path.join(folder, name), dpi=110)
    return name


def plot_cobot_steps(folder: str, steps: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]],
                     name: str = "discussion-cobot-oscillation.png") -> str:
    """Deprecated: :func:`xjoint.report.figures.cobot_steps_figure`. Written to ``folder/name``
    and as SVG; returns ``name``."""
    from ..report import figures

    _deprecated("plot_cobot_steps", "xjoint.report.figures.cobot_steps_figure")
    _write(figures.cobot_steps_figure(steps), os.path.join(folder, name), dpi=110)
    return name


def det_jc_at_equilibria(robot: Robot, m: StabilityMap, outputs: str = "xy") -> np.ndarray:
    """Deprecated here: :func:`xjoint.papers.det_jc_at_equilibria` (the same function)."""
    from .. import papers

    warnings.warn("xjoint.plots.det_jc_at_equilibria is deprecated and will be removed in the next release: use "
                  "xjoint.papers.det_jc_at_equilibria", DeprecationWarning, stacklevel=2)
    return papers.det_jc_at_equilibria(robot, m, outputs)


"""The report's orientation section (beyond the papers: seed 000 §VII's "extra tendon for
end-effector orientation control"): the 4J4C robot (``robots/4j4c-orientation.toml``), why its
fourth tendon is routed as it is (the rank of PZ and the sign and balance of the tension
distribution's null vector over a grid of its reduced angles, against the alternative that keeps
the 4J3C's three cables), the wall scenario ``examples/seed000-sec7-4j4c-orientation.toml``
(PHFMC on x, PCTC's law on y and gamma) and its stability: the PHFMC loop in contact over the
wall's (y, gamma) (:func:`xjoint.stability_path` over a grid: :func:`xjoint.stability_map` is for
motion controllers in free motion) and PCTC's map over the three reduced angles."""

from __future__ import annotations

import html
import itertools
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import scenario
from ..control import Pctc, Phfmc
from ..errors import XjointError
from ..papers import EXAMPLES
from ..plots import map_sections_figure, runs_figure
from ..plots.maps import STABLE, UNSTABLE
from ..robot import Robot, preset_toml
from ..stability import linearize, stability_map
from ._output import save_figure

PRESET = "4j4c-orientation"
SCENARIO = "seed000-sec7-4j4c-orientation.toml"
#: the fourth cable added to the unchanged 4J3C (splitting its upper metamodule): the routing the
#: preset's comments reject
_ALTERNATIVE_CABLE = '[[cables]]\nname = "orange"\nroute = ["diagonal", "diagonal", "diagonal", "right"]\n\n'


def alternative_robot() -> Robot:
    """The 4J3C with its three cables unchanged and a fourth cable pulling joint 4 on the right
    (through joints 1-3 along the diagonal bar): the routing the preset does not take."""
    text = preset_toml("4j3c-force").replace('name = "4j3c-force"', 'name = "4j3c-plus-one"')
    return Robot.from_toml_string(text.replace("[actuation]", _ALTERNATIVE_CABLE + "[actuation]"), "4j3c plus one cable")


@dataclass(frozen=True)
class RoutingCheck:
    """A routing over a grid of reduced angles (one axis per metamodule): at each equilibrium
    with minimum tension, the rank of PZ, the null vector n_PZ and the regularity of J on x, y, gamma."""

    points: int
    """Grid points."""
    equilibria: int
    """Points with an equilibrium with every tension >= f_min."""
    rank3: int
    """Equilibria where PZ has rank 3 (smallest singular value > 1e-2 of the largest)."""
    positive: int
    """Equilibria where every component of n_PZ is > 0."""
    preload_within: int
    """Equilibria where the preload alone, f_min max(n_PZ) / min(n_PZ), is within f_max."""
    regular: int
    """Equilibria where J on x, y, gamma has rank 3 (smallest singular value > 1e-6 of the largest;
    the maps call a point singular below 1e-9)."""
    static_within: int
    """Equilibria whose tensions are all within f_max."""
    smallest_share: float
    """The smallest component of the normalised n_PZ over the equilibria (the new cable's, in practice)."""
    jacobian_ratio: float
    """The smallest singular value ratio of J on x, y, gamma over the equilibria (gamma in rad, x and y in m)."""


def routing_check(robot: Robot, degrees: float = 40.0, points: int = 9) -> RoutingCheck:
    """:class:`RoutingCheck` of ``robot`` over ``points`` values per reduced angle in [-degrees, degrees]."""
    axis = np.radians(np.linspace(-degrees, degrees, points))
    groups = len(robot.metamodules()[0])
    limits = robot.parameters()
    f_min, f_max = limits.f_min, limits.f_max if limits.f_max is not None else np.inf
    counts = dict(equilibria=0, rank3=0, positive=0, preload_within=0, regular=0, static_within=0)
    smallest, ratio = 1.0, 1.0
    for reduced in itertools.product(axis, repeat=groups):
        try:
            eq = robot.equilibrium({f"reduced{g}": float(v) for g, v in enumerate(reduced)}, f_min=f_min)
        except XjointError:
            continue
        counts["equilibria"] += 1
        p = robot.projection(eq.alpha)
        sv = np.linalg.svd(p.PZ, compute_uv=False)
        n = p.n_pz / np.linalg.norm(p.n_pz)
        sj = np.linalg.svd(robot.jacobian(eq.alpha, "xyg"), compute_uv=False)
        counts["rank3"] += int(sv[-1] > 1e-2 * sv[0])
        counts["positive"] += int(n.min() > 0.0)
        counts["preload_within"] += int(n.min() > 0.0 and f_min * n.max() / n.min() <= f_max)
        counts["regular"] += int(sj[-1] > 1e-6 * sj[0])
        counts["static_within"] += int(eq.tensions.max() <= f_max)
        smallest, ratio = min(smallest, float(n.min())), min(ratio, float(sj[-1] / sj[0]))
    return RoutingCheck(points=points ** groups, smallest_share=smallest, jacobian_ratio=ratio, **counts)


@dataclass(frozen=True)
class WallMap:
    """The largest real part of the closed-loop poles of a force controller pushing a wall, over
    a grid of the two other coordinates' equilibrium targets (y, gamma)."""

    ys: np.ndarray
    """Targets y [m]."""
    gammas: np.ndarray
    """Targets gamma [rad]."""
    max_real: np.ndarray
    """(len(ys), len(gammas)); NaN where no equilibrium with tensions >= f_min was found."""
    over_f_max: np.ndarray
    """True where the equilibrium needs more than the robot's f_max."""
    alpha: np.ndarray
    """Equilibrium joint angles, (len(ys), len(gammas), n) [rad]; NaN without one."""

    @property
    def feasible(self) -> np.ndarray:
        return np.isfinite(self.max_real)

    @property
    def held(self) -> np.ndarray:
        """Feasible and within f_max."""
        return self.feasible & ~self.over_f_max


def wall_map(robot: Robot, controller: Any, x_wall: float, force: float, ys: np.ndarray, gammas: np.ndarray, *,
             f_min: float = 10.0) -> WallMap:
    """The stability of ``controller`` pushing the wall x = ``x_wall`` with ``force`` [N] (along
    +x): at each target {x: x_wall, y, g} of the grid, the equilibrium with minimum tension under
    that force (warm-started along gamma) and the closed loop linearised on the rigid wall
    (:func:`xjoint.linearize` with ``contact="x"``, as :func:`xjoint.stability_path` does)."""
    max_real = np.full((len(ys), len(gammas)), np.nan)
    over = np.zeros(max_real.shape, dtype=bool)
    alpha = np.full(max_real.shape + (robot.n_joints,), np.nan)
    for i, y in enumerate(ys):
        previous = None
        for j, g in enumerate(gammas):
            try:
                eq = robot.equilibrium({"x": x_wall, "y": float(y), "g": float(g)}, f_min=f_min,
                                       f_ext=[force, 0.0], start=previous)
                max_real[i, j] = linearize(robot, controller, eq, contact="x").max_real
            except XjointError:
                previous = None
                continue
            previous = eq
            over[i, j] = eq.over_f_max is not None
            alpha[i, j] = eq.alpha
    return WallMap(ys=np.asarray(ys, dtype=float), gammas=np.asarray(gammas, dtype=float), max_real=max_real,
                   over_f_max=over, alpha=alpha)


@dataclass(frozen=True)
class PushMetrics:
    """A wall run while it pushes: from ``settle`` after the first contact to the end of the
    reference's pushing part (the force-controlled coordinate's reference at its value beyond
    the wall)."""

    window: tuple[float, float]
    """[s]"""
    force_error: float
    """Largest abs(f - f_d) / f_d of the true contact force over the window."""
    force_error_measured: float
    """The same of the measured (noisy, filtered) force."""
    tracking_error: dict[str, float]
    """Largest abs(q_d - q) of each position-controlled coordinate over the window [m, rad]."""
    tension_range: tuple[float, float]
    """Lowest and highest motor tension over the whole run [N]."""


def push_metrics(run: Any, outputs: str, force_outputs: str, f_desired: float, settle: float = 1.0) -> PushMetrics:
    """:class:`PushMetrics` of a scenario :class:`~xjoint.scenario.Run` (its ``result``)."""
    r = run.result
    t, contact = r.t, r.in_contact
    if not contact.any():
        raise ValueError("push_metrics: the run never touches the wall")
    k = outputs.index(force_outputs)
    pushing = np.isclose(r.q_d[:, k], r.q_d[contact, k].min() if f_desired > 0 else r.q_d[contact, k].max())
    window = contact & pushing & (t >= t[contact][0] + settle)
    if not window.any():
        raise ValueError("push_metrics: no pushing time after the settling time")
    axis = "xy".index(force_outputs)
    true = r.f_ext[window, axis]
    measured = r.f_measured[window, axis]
    ee = {"x": r.ee[:, 0], "y": r.ee[:, 1], "g": r.ee[:, 2]}
    tracking = {c: float(np.abs(r.q_d[window, i] - ee[c][window]).max()) for i, c in enumerate(outputs) if i != k}
    return PushMetrics(window=(float(t[window][0]), float(t[window][-1])),
                       force_error=float(np.abs(true - f_desired).max() / abs(f_desired)),
                       force_error_measured=float(np.abs(measured - f_desired).max() / abs(f_desired)),
                       tracking_error=tracking, tension_range=(float(r.tensions.min()), float(r.tensions.max())))


def next_to_sign_change(values: np.ndarray) -> np.ndarray:
    """True at the grid points whose value and that of a neighbour along some axis have opposite
    signs (or one is zero): the cells a zero level of ``values`` crosses. NaN compares as no change."""
    v = np.asarray(values, dtype=float)
    near = np.zeros(v.shape, dtype=bool)
    for axis in range(v.ndim):
        a, b = np.moveaxis(v, axis, 0)[:-1], np.moveaxis(v, axis, 0)[1:]
        crossing = a * b <= 0.0  # False where either is NaN
        view = np.moveaxis(near, axis, 0)
        view[:-1] |= crossing
        view[1:] |= crossing
    return near


def _wall_map_figure(m: WallMap, path: tuple[np.ndarray, np.ndarray] | None, title: str) -> Any:
    """The wall map: stable cells yellow, unstable dark blue (the maps' colours), grey levels of
    the largest real part of the poles, cells over f_max hatched, white without equilibrium;
    ``path``: the scenario's (y, gamma) reference while it pushes."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    g, y = np.degrees(m.gammas), m.ys * 1e3
    stable = np.where(m.feasible, (m.max_real < -1e-9).astype(float), np.nan)
    ax.pcolormesh(g, y, stable, cmap=ListedColormap([UNSTABLE, STABLE]).with_extremes(bad="white"), vmin=0, vmax=1,
                  shading="nearest", rasterized=True)
    levels: np.ndarray = (np.unique(np.round(np.nanpercentile(m.max_real, [10, 50, 90]), 1)) if m.feasible.any()
                          else np.zeros(0))
    if len(levels):
        lines = ax.contour(g, y, np.where(m.feasible, m.max_real, np.nan), levels=levels, colors="0.3", linewidths=0.8)
        ax.clabel(lines, fontsize=9, fmt="%.1f")
    if m.over_f_max.any():
        ax.contourf(g, y, m.over_f_max.astype(float), levels=[0.5, 1.5], colors="none", hatches=["///"])
    if path is not None:
        ax.plot(np.degrees(path[1]), path[0] * 1e3, color="tab:red", lw=1.6, label="the scenario's push")
        ax.legend(fontsize=9, loc="upper right")
    ax.set_xlabel("gamma [deg]", fontsize=10)
    ax.set_ylabel("y on the wall [mm]", fontsize=10)
    ax.set_title(title, fontsize=10)
    ax.tick_params(labelsize=9)
    fig.tight_layout()
    return fig


def _check_row(name: str, c: RoutingCheck) -> str:
    def share(v: int) -> str:
        return f"{v} ({100 * v / max(c.equilibria, 1):.0f} %)"

    return (f"<tr><th>{html.escape(name)}</th><td>{c.equilibria} of {c.points}</td><td>{share(c.rank3)}</td>"
            f"<td>{share(c.positive)}</td><td>{c.smallest_share:.3f}</td><td>{share(c.preload_within)}</td>"
            f"<td>{share(c.regular)} (ratio &gt;= {c.jacobian_ratio:.1e})</td><td>{share(c.static_within)}</td></tr>")


def orientation_section(folder: str, quick: bool = False, runs: list[scenario.Run] | None = None,
                        run_picture: str | None = None) -> str:
    """The orientation section's HTML; its figures go into ``folder``. ``runs``: the scenario's
    runs if the simulation section has them (else it is run here), ``run_picture``: that
    section's figure of them, a file in ``folder`` (else it is drawn here)."""
    robot = Robot.preset(PRESET)
    f_max = robot.parameters().f_max
    per_axis = 5 if quick else 9
    mine, other = routing_check(robot, points=per_axis), routing_check(alternative_robot(), points=per_axis)
    parts = [
        "<section id='orientation'><h2>Orientation control with a fourth tendon (beyond the papers: seed 000 §VII)</h2>"
        "<p>Seed 000 §VII plans \"the addition of an extra tendon for end-effector orientation control\". "
        f"<code>{PRESET}</code> is its 4J3C robot with a fourth tendon; the paper gives none, so its routing is an "
        "assumption: green stops at joint 3 and the new tendon (orange) crosses joints 1-3 along the right diagonal "
        "bar and pulls joint 4 on the right. Blue (the left of every joint) and one right tendon per metamodule "
        "({1, 2}: red, {3}: green, {4}: orange) make n_c - 1 = 3 metamodules whose tension null vector is near "
        "(1, 1, 1, 1). The alternative that keeps the 4J3C's three tendons as they are and adds orange to joint 4 "
        "splits the upper metamodule into two halves that hold the same 4J3C tendons: their balances differ by "
        "orange's tension alone, which the null vector then leaves near zero, so that keeping orange at f_min "
        "drives the others past f_max. Over a grid of the reduced angles "
        f"({per_axis} values from -40 to 40 deg on each), at the equilibria with minimum tension:</p>"
        "<table><tr><th>routing</th><th>equilibria</th><th>PZ of rank 3</th><th>n_PZ &gt; 0</th>"
        "<th>smallest component of n_PZ</th><th>preload f_min max(n)/min(n) within f_max</th>"
        "<th>J on (x, y, gamma) regular</th><th>static tensions within f_max</th></tr>"
        + _check_row(PRESET, mine) + _check_row("4J3C unchanged + orange on joint 4", other) + "</table>"
        f"<p>f_max = {f_max} N (seed 000 §V-A). The last column is the share of the grid this robot's motors hold at "
        "rest: its stiff springs (seed 000 §III-C) make the rest of the grid need more.</p>"]
    sc = scenario.load(os.path.join(EXAMPLES, SCENARIO))
    runs = sc.run() if runs is None else runs
    run = runs[0]
    ctrl_table = sc.data["controller"]
    outputs, force_outputs = ctrl_table["outputs"], ctrl_table["force_outputs"]
    f_d = float(ctrl_table["f_desired"][0])
    pm = push_metrics(run, outputs, force_outputs, f_d)
    picture = run_picture if run_picture is not None else "orientation-run.png"
    if run_picture is None:
        save_figure(runs_figure(sc, runs), os.path.join(folder, picture), dpi=90)
    wall = sc.data["environment"]["wall"]
    tracking = ", ".join(f"{c}: {v * 1e3:.2f} mm" if c != "g" else f"gamma: {np.degrees(v):.2f} deg"
                         for c, v in pm.tracking_error.items())
    parts.append(
        f"<h3>Pushing a wall while turning the end effector</h3><p><code>examples/{SCENARIO}</code>: the contact "
        f"supervisor brings the end effector to the wall x = {wall['position']} m by PCTC on (x, y, gamma), then "
        f"PHFMC pushes it with {f_d:g} N along x while PCTC's law tracks y and gamma. The wall is seed 000's "
        "vertical one (§III-C: q_f = x, q_p = y), with gamma added to the position-controlled coordinates: the force "
        "is along the wall's normal, so x is the force-controlled coordinate and cannot also be tracked; pushing "
        "along y instead (PCTC on x and gamma) would need a horizontal surface, which the simulator's wall (x = const) "
        "is not. Gamma turns by "
        f"{np.degrees(np.ptp(run.result.q_d[:, 2])):.0f} deg as the end effector slides "
        f"{np.ptp(run.result.q_d[:, 1]) * 1e3:.0f} mm down the wall, then back (19-bit encoders, 30 Hz filters, force "
        "noise, Coulomb friction on the wall). From 1 s after the contact to the end of the push "
        f"({pm.window[0]:.2f} to {pm.window[1]:.2f} s):</p><table>"
        f"<tr><th>force error, largest (true / measured force)</th><td>{100 * pm.force_error:.1f} % / "
        f"{100 * pm.force_error_measured:.1f} % of {f_d:g} N</td></tr>"
        f"<tr><th>tracking error, largest</th><td>{html.escape(tracking)}</td></tr>"
        f"<tr><th>tensions over the run</th><td>{pm.tension_range[0]:.1f} to {pm.tension_range[1]:.1f} N "
        f"(limits {robot.parameters().f_min:g} to {f_max} N)</td></tr></table>"
        f"<figure><img src='{picture}' alt='the wall run: x, y, gamma, tracking errors, tensions, joint angles, "
        "force'><figcaption>The run: coordinates against their references, tracking errors, the four tensions, the "
        "joint angles and the force on the wall.</figcaption></figure>")
    # stability on the wall: PHFMC as the scenario's, over the wall's (y, gamma)
    phfmc = Phfmc(robot, outputs=outputs, force_outputs=force_outputs, omega=ctrl_table["omega"],
                  kp_force=ctrl_table["kp_force"], ki_force=ctrl_table["ki_force"], f_desired=[f_d])
    count = 9 if quick else 29
    ys = np.linspace(0.32, 0.39, count)
    gammas = np.radians(np.linspace(35.0, 80.0, count))
    wm = wall_map(robot, phfmc, wall["position"], f_d, ys, gammas)
    push = run.result.in_contact & (run.result.q_d[:, 0] < wall["position"])
    held = wm.held
    unstable_held = int(np.sum(held & (wm.max_real >= -1e-9)))
    unstable_feasible = int(np.sum(wm.feasible & (wm.max_real >= -1e-9)))
    picture = "orientation-wall-map.png"
    save_figure(_wall_map_figure(wm, (run.result.q_d[push, 1], run.result.q_d[push, 2]),
                                 f"PHFMC on the wall x = {wall['position']} m, {f_d:g} N"),
                os.path.join(folder, picture), dpi=110, svg=True)
    worst = float(np.nanmax(np.where(held, wm.max_real, np.nan))) if held.any() else float("nan")
    parts.append(
        "<h3>Stability on the wall</h3><p>The scenario's PHFMC linearised on the rigid wall (the contact force "
        "solved with the tensions) at the equilibria pushing it with the desired force, over a grid of (y, gamma) "
        f"targets ({count} x {count}): {int(wm.feasible.sum())} points with an equilibrium with tensions &gt;= f_min, "
        f"{int(held.sum())} of them within f_max. Unstable: {unstable_feasible} of the {int(wm.feasible.sum())}, "
        f"{unstable_held} of the {int(held.sum())} held (their largest real part {worst:.2f} 1/s). The band of held "
        "equilibria is narrow in gamma at a fixed y (the stiff springs): the scenario's push runs along it.</p>"
        f"<figure><img src='{picture}' alt='PHFMC stability over the wall (y, gamma)'><figcaption>PHFMC on the wall: "
        "yellow stable, dark blue unstable, white no equilibrium with tensions &gt;= f_min, hatched above f_max; the "
        "grey lines are levels of the largest real part [1/s]; red: the scenario's reference while it pushes."
        "</figcaption></figure>")
    # PCTC in free motion (the approach) over the three reduced angles
    pctc = Pctc(robot, outputs="xyg", omega=ctrl_table["omega"])
    sections = np.radians([-20.0, 0.0, 20.0])
    other_axis = np.radians(np.linspace(-40.0, 40.0, 9 if quick else 41))
    pm_map = stability_map(robot, pctc, axes=[sections, other_axis, other_axis])
    picture = "orientation-pctc-map.png"
    save_figure(map_sections_figure({"PCTC": pm_map}, labels=("alpha_I", "alpha_II", "alpha_III")),
                os.path.join(folder, picture), dpi=100, svg=True)
    counts = pm_map.status_counts()
    unstable = int(np.sum(pm_map.feasible & (pm_map.stable == 0.0)))
    near = int(np.sum(pm_map.feasible & (pm_map.stable == 0.0) & next_to_sign_change(pm_map.det_jc)))
    parts.append(
        "<h3>Stability of the approach (PCTC on x, y, gamma in free motion)</h3>"
        "<p>xjoint's stability map over the three reduced angles (closed-form linearisation), three sections of "
        f"alpha_I (joints 1-2): {100 * pm_map.unstable_share:.1f} % of the feasible points unstable "
        f"({', '.join(f'{k}: {v}' for k, v in counts.items() if v)}), stable on "
        f"{100 * (1 - pm_map.unstable_share):.1f} %. {near} of the {unstable} unstable points have det(J_c) (J_c = "
        "J_q T, seed 001 §4.3.2, at the grid's reduced angles as the maps draw it) changing sign between them and a "
        "grid neighbour"
        + (f": the instability lies {'mostly ' if near < unstable else ''}along the singularity curve, as seed 001 "
           "§4.3.2 finds on its robots." if unstable and near >= 0.75 * unstable else ".") + "</p>"
        f"<figure><img src='{picture}' alt='PCTC stability map of the 4J4C over its reduced angles'><figcaption>PCTC "
        "on (x, y, gamma) of the 4J4C: sections of its map over (alpha_I, alpha_II, alpha_III).</figcaption></figure>"
        "</section>")
    return "".join(parts)

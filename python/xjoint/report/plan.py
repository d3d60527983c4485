"""The report's planning section: the time-optimal path of the fully actuated 3-X robot
(:func:`xjoint.time_optimal`), and the strike of seed 000's 4J3C robot planned on its full
dynamics (:func:`xjoint.strike.strike`), run in closed loop with PCTC (:func:`xjoint.strike.track`)
and linearised along the run (:func:`xjoint.strike.frozen_time_poles`), drawn by
:mod:`xjoint.plots.plan`. :func:`strike_study` computes the numbers (``python -c "from
xjoint.report.plan import strike_study; print(strike_study().summary())"``)."""

from __future__ import annotations

import html
import os
from dataclasses import dataclass

import numpy as np

from .. import strike as planner
from ..control import Pctc
from ..plan import JointPath, TimeOptimal, time_optimal, toppra_reference
from ..plots import stability_along_figure, strike_figure, tracking_tensions_figure, velocity_profile_figure
from ..robot import Robot
from ..stability import linearize
from ._output import save_figure

PRESET = "4j3c-force"
#: seed 000 Fig. 11's start (x, y) [m], and the strike's target: 9 cm away, forward and down
START, TARGET = (-0.19, 0.34), (-0.26, 0.28)
#: the plan's tension bounds [N]: inside the robot's [10, 92.3] N, leaving the controller a margin
PLAN_BOUNDS = (15.0, 85.0)
#: each phase's duration bound [s] (an assumption; the strike's speed depends on it)
PHASE_BOUNDS = ((0.05, 0.5), (0.05, 0.5))
#: collocation intervals per phase (the quick report: half; the 10 + 10 plan stops at IPOPT's cap)
NODES = (20, 20)
#: PCTC's triple pole [rad/s]: seed 000's 12, and a faster loop
OMEGAS = (12.0, 30.0)


@dataclass(frozen=True)
class StrikeRun:
    omega: float
    run: planner.Tracking
    hit_speed: float
    """End-effector speed in the run at the plan's hit time [m/s]."""
    miss: float
    """|end effector - target| in the run at the plan's hit time [m]."""
    mean_error: float
    max_error: float
    tension_range: tuple[float, float]
    saturated_share: float
    t_poles: np.ndarray
    max_real: np.ndarray
    at_rest: float
    """Largest real part of xjoint.linearize at the start equilibrium [1/s]."""


@dataclass(frozen=True)
class StrikeStudy:
    plan: planner.Plan
    full_range: planner.Plan
    """The same strike planned on the robot's whole tension range [f_min, f_max]."""
    rk4_error: np.ndarray
    runs: list[StrikeRun]

    def summary(self) -> str:
        p = self.plan
        lines = [f"plan: hit speed {p.hit_speed:.3f} m/s at t = {p.phase_ends[0]:.3f} s, at rest at {p.duration:.3f} s, "
                 f"tensions {p.tensions.min():.1f}..{p.tensions.max():.1f} N, IPOPT {p.status} ({p.iterations} it, "
                 f"{p.solve_time:.1f} s); RK4 check per interval: {self.rk4_error[:, 0].max():.2e} rad, "
                 f"{self.rk4_error[:, 1].max():.2e} rad/s",
                 f"full range: hit speed {self.full_range.hit_speed:.3f} m/s ({self.full_range.status})"]
        for r in self.runs:
            lines.append(f"PCTC omega {r.omega:g}: speed at the hit {r.hit_speed:.3f} m/s, miss {r.miss * 1e3:.1f} mm, "
                         f"error mean/max {r.mean_error * 1e3:.2f}/{r.max_error * 1e3:.2f} mm, tensions "
                         f"{r.tension_range[0]:.1f}..{r.tension_range[1]:.1f} N, saturated {r.saturated_share:.0%}, "
                         f"largest real part at rest {r.at_rest:+.2f}, along the run max {r.max_real.max():+.1f} 1/s "
                         f"(positive over {np.mean(r.max_real > 1e-6):.0%} of the samples)"
                         + ("" if r.run.stopped is None else f"; stopped at {r.run.stopped[0]:.3f} s: {r.run.stopped[1]}"))
        return "\n".join(lines)


def strike_study(quick: bool = False) -> StrikeStudy:
    """The strike of 4j3c-force from START through TARGET, planned within PLAN_BOUNDS and run with
    PCTC (outputs x, y; limits the robot's [f_min, f_max]) at each of OMEGAS."""
    robot = Robot.preset(PRESET)
    params = robot.parameters()
    iters = {"max_iter": 150 if quick else 400}
    nodes = (NODES[0] // 2, NODES[1] // 2) if quick else NODES
    plan = planner.strike(robot, START, TARGET, t_min=PLAN_BOUNDS[0], t_max=PLAN_BOUNDS[1], nodes=nodes,
                          duration_bounds=PHASE_BOUNDS, ipopt=iters)
    full = planner.strike(robot, START, TARGET, nodes=nodes, duration_bounds=PHASE_BOUNDS, ipopt=iters)
    eq = robot.equilibrium({"x": START[0], "y": START[1]}, f_min=params.f_min)
    runs = []
    hit_row = int(round(plan.phase_ends[0] / 1e-3))
    for omega in OMEGAS:
        ctrl = Pctc(robot, outputs="xy", omega=omega, f_min=params.f_min, f_max=params.f_max)
        run = planner.track(robot, ctrl, plan)
        t, re = planner.frozen_time_poles(robot, ctrl, run, plan, every=20 if quick else 10)
        rest = float(linearize(robot, Pctc(robot, outputs="xy", omega=omega, f_min=params.f_min, f_max=params.f_max),
                               eq).poles().real.max())
        at = min(hit_row, len(run.t) - 1)  # a run stopped before the hit: its last row
        runs.append(StrikeRun(
            omega=omega, run=run, hit_speed=float(np.linalg.norm(run.ee_velocity[at])),
            miss=float(np.linalg.norm(run.ee[at, :2] - np.asarray(TARGET))),
            mean_error=float(run.error.mean()), max_error=float(run.error.max()),
            tension_range=(float(run.tensions.min()), float(run.tensions.max())),
            saturated_share=float(run.saturated.mean()), t_poles=t, max_real=re, at_rest=rest))
    return StrikeStudy(plan=plan, full_range=full, rk4_error=planner.rk4_check(plan), runs=runs)


def _at_bounds(plan: planner.Plan) -> float:
    """The share of the plan's node tensions at one of its bounds (within 0.1 N)."""
    lo, hi = plan.t_bounds
    f = plan.tensions[::2]
    return float(np.mean((np.abs(f - lo) < 0.1) | (np.abs(f - hi) < 0.1)))


def _windows(t: np.ndarray, re: np.ndarray) -> list[tuple[float, float]]:
    """The time windows where the frozen-time largest real part is positive (above 1e-6)."""
    out: list[tuple[float, float]] = []
    for ti, pos in zip(t, re > 1e-6):
        if pos and out and abs(out[-1][1] - ti) < 1.5 * (t[1] - t[0]):
            out[-1] = (out[-1][0], float(ti))
        elif pos:
            out.append((float(ti), float(ti)))
    return out


def _windows_text(runs: list[StrikeRun], plan: planner.Plan) -> str:
    parts = []
    for r in runs:
        rows = np.searchsorted(r.run.t, r.t_poles)
        positive = r.max_real > 1e-6
        clamped = int(np.sum(positive & r.run.saturated[rows]))
        w = _windows(r.t_poles, r.max_real)
        where = ", ".join(f"{a:.2f}-{b:.2f} s" for a, b in w[:6]) + (" ..." if len(w) > 6 else "")
        peak = int(np.argmax(r.max_real))
        parts.append(f"with omega {r.omega:g}, stable at rest ({r.at_rest:+.1f} 1/s, equal to <code>xjoint.linearize"
                     f"</code>), the frozen loop has right-half-plane eigenvalues at {where or 'no sample'}, the largest "
                     f"{r.max_real[peak]:+.0f} 1/s at t = {r.t_poles[peak]:.2f} s, where the planned end-effector "
                     f"speed is {np.linalg.norm(plan.reference('xy')(r.t_poles[peak])[1]):.2f} m/s (its largest: "
                     f"{np.linalg.norm(plan.ee_velocity, axis=1).max():.2f} m/s); {clamped} of its "
                     f"{int(positive.sum())} positive samples have a tension clamped")
    return "; ".join(parts) + "."


def _topp_profiles() -> tuple[dict[str, TimeOptimal], dict[str, tuple[np.ndarray, np.ndarray, float] | None]]:
    """The core's time-optimal profiles of the 3-X path for two tension limits, and toppra's on
    the same grid and constraints (s, s_dot, duration; None without toppra or when it fails)."""
    robot = Robot.preset("3x-fully-actuated")
    path = JointPath.from_waypoints([[0.0, 0.0, 0.0], [0.3, -0.2, 0.25]], 400)
    ours = {f"t_max {hi:g} N": time_optimal(robot, path, t_min=2.0, t_max=hi) for hi in (30.0, 60.0)}
    theirs: dict[str, tuple[np.ndarray, np.ndarray, float] | None] = {}
    for hi in (30.0, 60.0):
        try:
            out = toppra_reference(robot, path, t_min=2.0, t_max=hi)
        except ImportError:  # toppra is in the extra 'plan'
            out = None
        theirs[f"t_max {hi:g} N"] = None if out is None else (path.s, out[0], out[1])
    return ours, theirs


def plan_section(folder: str, quick: bool = False) -> str:
    """The planning section's HTML; its figures go into ``folder``."""
    parts = ["<section id='plan'><h2>Fast motions (seed 003 §8: explosive motions; seed 000 §VI: stability at high "
             "velocities)</h2>"]
    profiles, references = _topp_profiles()
    picture = "plan-topp-3x.png"
    fig = velocity_profile_figure(profiles)
    ax = fig.axes[0]
    for label, ref in references.items():
        if ref is not None:
            ax.plot(ref[0][::8], ref[1][::8], "k.", ms=3,
                    label="toppra" if label == next(iter(references)) else None)
    ax.legend(fontsize=9)
    save_figure(fig, os.path.join(folder, picture), dpi=110)
    rows = ""
    for label, topp in profiles.items():
        ref = references[label]
        theirs = ("<td>toppra not installed or no solution</td><td></td>" if ref is None else
                  f"<td>{ref[2]:.6f}</td><td>{topp.duration / ref[2] - 1:+.1e}</td>")
        rows += f"<tr><td>{html.escape(label)}</td><td>{topp.duration:.6f}</td>{theirs}</tr>"
    parts.append(
        "<h3>The time-optimal path of the fully actuated 3-X robot</h3><p>TOPP-RA in the core along the straight joint "
        "path from the straight pose to (0.3, -0.2, 0.25) rad on 400 grid points, rest to rest, tensions in "
        "[2, t_max] N (no rate limits), beside toppra on the same grid and constraints, fed only by xjoint's public "
        "inverse dynamics and cable matrix with tension facets built in NumPy (<code>xjoint.plan.toppra_reference"
        "</code>; <code>python/tests/test_plan.py</code> asserts the agreement on three paths at 1,000 points).</p>"
        "<table><tr><th>tension limit</th><th>xjoint [s]</th><th>toppra [s]</th><th>relative difference</th></tr>"
        f"{rows}</table>"
        f"<figure><img src='{picture}' alt='ds/dt over s for two tension limits, xjoint and toppra'><figcaption>ds/dt "
        "over s: xjoint's lines, toppra's dots (every 8th grid point); the durations in the legend.</figcaption>"
        "</figure>")
    study = strike_study(quick=quick)
    p = study.plan
    runs = {f"PCTC omega {r.omega:g}": r.run for r in study.runs}
    picture = "plan-strike.png"
    save_figure(strike_figure(p, runs), os.path.join(folder, picture), dpi=110)
    tensions = "plan-strike-tensions.png"
    save_figure(tracking_tensions_figure(p, runs), os.path.join(folder, tensions), dpi=110)
    stab = "plan-strike-stability.png"
    save_figure(stability_along_figure({f"PCTC omega {r.omega:g}": (r.t_poles, r.max_real, r.at_rest)
                                        for r in study.runs}, p.phase_ends), os.path.join(folder, stab), dpi=110)
    rows = "".join(
        f"<tr><td>{r.omega:g}</td><td>{r.hit_speed:.2f}</td><td>{r.miss * 1e3:.1f}</td>"
        f"<td>{r.mean_error * 1e3:.1f} / {r.max_error * 1e3:.1f}</td><td>{r.tension_range[0]:.1f} to "
        f"{r.tension_range[1]:.1f}</td><td>{r.saturated_share:.0%}</td><td>{r.at_rest:+.1f}</td>"
        f"<td>{r.max_real.max():+.1f} ({np.mean(r.max_real > 1e-6):.0%})"
        + ("" if r.run.stopped is None else f"; stopped at {r.run.stopped[0]:.3f} s: {html.escape(r.run.stopped[1])}")
        + "</td></tr>" for r in study.runs)
    assert p.hit is not None  # a strike
    status = "a local optimum" if p.converged else f"not proven optimal (IPOPT: {html.escape(p.status)})"
    parts.append(
        "<h3>A strike of the 4J3C robot, planned on the full dynamics</h3>"
        f"<p>{PRESET} from rest at the equilibrium of seed 000 Fig. 11's start ({START[0]}, {START[1]}) m through "
        f"({TARGET[0]}, {TARGET[1]}) m with the largest end-effector speed there along the start-to-target direction, "
        f"then to rest anywhere. Hermite-Simpson collocation on {p.hit // 2} + {(len(p.t) - 1) // 2 - p.hit // 2} "
        "intervals (run-up + stop; CasADi + IPOPT, the core's forward "
        "dynamics with central-difference Jacobians, L-BFGS Hessian), tensions piecewise linear in "
        f"[{PLAN_BOUNDS[0]:g}, {PLAN_BOUNDS[1]:g}] N (a margin inside the motors' [10, 92.3] N for the feedback), each "
        f"phase at most {PHASE_BOUNDS[0][1]:g} s; warm start: the equilibria along the segment.</p>"
        f"<ul><li>Planned: {p.hit_speed:.2f} m/s at the target at t = {p.phase_ends[0]:.3f} s, at rest at "
        f"{p.duration:.3f} s; {status}, {p.iterations} iterations, {p.solve_time:.1f} s. On the whole range [10, "
        f"92.3] N: {study.full_range.hit_speed:.2f} m/s"
        + f"; {_at_bounds(p):.0%} of the planned node tensions are at a bound of the plan"
        + ("" if study.full_range.converged else f" (not proven optimal: {html.escape(study.full_range.status)})")
        + "." + (f" The run-up took its whole bound ({PHASE_BOUNDS[0][1]:g} s): a longer one may be faster."
                 if p.phase_ends[0] > PHASE_BOUNDS[0][1] - 1e-3 else "") + "</li>"
        f"<li>Independent check: RK4 (0.2 ms steps) of the core's dynamics with the planned tensions from each node "
        f"lands within {study.rk4_error[:, 0].max() * 1e3:.2f} mrad and {study.rk4_error[:, 1].max():.2f} rad/s of "
        "the next node (the collocation's error on this stiff robot, whose fastest open-loop mode is near -1000 1/s: "
        "more intervals reduce it).</li></ul>"
        "<p>Run in closed loop: PCTC on (x, y), limits [10, 92.3] N, following the plan's end-effector motion (position, "
        "velocity, acceleration), the rigid plant of <code>xjoint.simulate</code> (RK4 at 0.1 ms, control at 1 ms, "
        "exact sensors).</p>"
        "<table><tr><th>omega [rad/s]</th><th>speed at the hit [m/s]</th><th>miss [mm]</th><th>tracking error mean / "
        "max [mm]</th><th>tensions [N]</th><th>time saturated</th><th>largest real part at rest [1/s]</th><th>along the "
        f"run: largest (share positive)</th></tr>{rows}</table>"
        f"<figure><img src='{picture}' alt='the strike: path and speed, planned and tracked'><figcaption>The strike: "
        "end-effector path (the target crossed) and speed, planned and in closed loop.</figcaption></figure>"
        f"<figure><img src='{tensions}' alt='tensions planned and commanded'><figcaption>Tensions: planned (bounds "
        "dashed) and commanded by PCTC.</figcaption></figure>"
        f"<figure><img src='{stab}' alt='largest real part along the strike'><figcaption>Stability along the strike: "
        "the largest real part of the closed loop linearised at the run's state with the reference frozen at that "
        "time (dotted: at rest at the start; dashed: the hit and the stop).</figcaption></figure>"
        f"<p>What it says: {_windows_text(study.runs, p)} A frozen-time eigenvalue is a local indication, not a proof "
        "for a time-varying loop (nor is a stable frozen spectrum a proof of stability): the tracking error says what "
        "the loop actually does. Zero real parts mark steps where a tension is clamped (that cable then gives no "
        "feedback)."
        + (" The stop phase took its whole bound (its duration is free and nothing is asked of it but to end at rest)."
           if p.phase_ends[1] - p.phase_ends[0] > PHASE_BOUNDS[1][1] - 1e-3 else "")
        + "</p></section>")
    return "".join(parts)

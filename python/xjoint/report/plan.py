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
from typing import Any

import numpy as np

from .. import strike as planner
from ..control import Pctc
from ..errors import XjointError
from ..plan import JointPath, TimeOptimal, time_optimal, toppra_reference
from ..plots import stability_along_figure, strike_figure, tracking_tensions_figure, velocity_profile_figure
from ..robot import Robot
from ..stability import linearize
from ._output import save_figure

PRESET = "4j3c-force"
#: seed 000 Fig. 11's start (x, y) [m], and the strike's target: 9 cm away, forward and down
START, TARGET = (-0.19, 0.34), (-0.26, 0.28)
#: the planning margins (xjoint.strike.tracking_margins): the share of the motors' tension range
#: left to the feedback on each side, and the PCTC pole the tension-rate limit is derived for
MARGIN_SHARE, MARGIN_OMEGA = 0.1, 30.0
#: the trade-off table's other margins (share, omega [rad/s]; the full report only)
OTHER_MARGINS = ((0.05, 30.0), (0.1, 12.0), (0.15, 30.0))
#: each phase's duration bound [s] (an assumption; the strike's speed depends on it)
PHASE_BOUNDS = ((0.05, 0.5), (0.05, 0.5))
#: the first mesh (intervals per phase), refined by interval doubling to REFINE (relative change
#: of the hit speed) within MAX_NODES intervals in all
NODES, REFINE, MAX_NODES = (10, 10), 0.005, 160
#: the quick report's single mesh (the first mesh's plan is too coarse for PCTC to follow)
QUICK_NODES = (20, 20)
#: the plan without margins (the full report only): the motors' whole range, no rate limit
UNLIMITED_NODES = (20, 20)
#: the shortest-time strike's least speed at the target [m/s] (within the same margins)
SHORTEST_SPEED = 2.0
#: PCTC's triple pole [rad/s]: seed 000's 12, and the pole the margins are planned for
OMEGAS = (12.0, 30.0)
#: the plant step of the runs with elastic cables [s] (seed 001's report runs use the same)
ELASTIC_STEP = 2e-5


def plant_variants() -> list[tuple[str, str, dict[str, Any]]]:
    """The plants the margin plan is run on (PCTC at MARGIN_OMEGA, xjoint.simulate on
    :meth:`xjoint.strike.Plan.trajectory`): (label, where the parameters come from, keywords of
    ``simulate`` plus ``robot_changes``). 4j3c-force's paper (seed 000) gives neither its cables'
    stiffness nor its motors' friction: those are seed 003's, identified on the 3-X robot of the
    same laboratory, and stated here as assumptions."""
    from ..papers.seed003 import PAPER_TABLE1
    from ..sim import PlantOptions, SensorOptions

    elastic = PlantOptions(cables="elastic-constant", k=list(PAPER_TABLE1["k"][:3]), c_a=[3000.0] * 3)
    fine = {"substeps": int(round(1e-3 / ELASTIC_STEP))}
    friction: dict[str, Any] = {"f_s": list(PAPER_TABLE1["f_s"][0][:3]), "c_s": 0.5}
    encoders = SensorOptions(joints="encoders", joint_resolution=2 * np.pi / 2 ** 19, velocity_filter_hz=30.0)
    return [
        ("rigid cables, exact sensors (the plan's model)", "xjoint.simulate on the plan's sampled reference", {}),
        ("joint encoders, filtered rates", "19 bits a turn, a third-order Butterworth at 30 Hz on the differenced "
         "angles (seed 000 §V-A; the resolution assumed)", {"sensors": encoders}),
        ("elastic cables", "constant stiffness of seed 003 Table 1's first three cables ("
         + ", ".join(f"{k:g}" for k in PAPER_TABLE1["k"][:3]) + " N/m), damping 3000 N s/m (seed 003 §5.3): "
         "assumed", {"plant": elastic, **fine}),
        ("motor dry friction", "seed 003 Eq. 37 with Table 1's f_s (" + ", ".join(f"{f:g}" for f in friction["f_s"])
         + " N) and c_s = 0.5: assumed, not compensated", {"plant": PlantOptions(motor_friction=True),
                                                            "robot_changes": friction}),
        ("all together", "encoders, elastic cables and dry friction at once",
         {"sensors": encoders, "plant": PlantOptions(cables="elastic-constant", k=list(PAPER_TABLE1["k"][:3]),
                                                      c_a=[3000.0] * 3, motor_friction=True),
          "robot_changes": friction, **fine}),
    ]


@dataclass(frozen=True)
class Hit:
    """How a closed-loop run of the strike went."""

    hit_speed: float
    """End-effector speed in the run at the plan's hit time [m/s]."""
    miss: float
    """|end effector - target| in the run at the plan's hit time [m]."""
    mean_error: float
    max_error: float
    tension_range: tuple[float, float]
    saturated_share: float


@dataclass(frozen=True)
class PlantRun(Hit):
    label: str
    source: str
    stopped: tuple[float, str] | None


@dataclass(frozen=True)
class StrikeRun(Hit):
    omega: float
    run: planner.Tracking
    t_poles: np.ndarray
    max_real: np.ndarray
    at_rest: float
    """Largest real part of xjoint.linearize at the start equilibrium [1/s]."""


@dataclass(frozen=True)
class StrikeStudy:
    plan: planner.Plan
    """The strike within the tracking margins, refined (the quick report: the first mesh)."""
    rk4_error: np.ndarray
    runs: list[StrikeRun]
    """PCTC at each of OMEGAS on ``plan``, with the frozen-time poles along the run."""
    unlimited: planner.Plan | None
    """The same strike on the motors' whole range without a rate limit (None in the quick report)."""
    unlimited_runs: list[StrikeRun]
    trade_off: list[tuple[float, float, planner.Plan | str, StrikeRun | None]]
    """(share, omega, the refined plan or the error that refused it, PCTC at that omega) for OTHER_MARGINS."""
    mesh_miss: list[float]
    """PCTC's miss [m] at MARGIN_OMEGA on each mesh's plan of the refinement (empty in the quick report)."""
    shortest: planner.Plan
    """The shortest-time strike with at least SHORTEST_SPEED at the target, on ``plan``'s mesh and margins."""
    plants: list[PlantRun]
    """PCTC at MARGIN_OMEGA on ``plan`` on each of :func:`plant_variants`."""

    def summary(self) -> str:
        p = self.plan
        lines = [f"plan: hit speed {p.hit_speed:.3f} m/s at t = {p.phase_ends[0]:.3f} s, at rest at {p.duration:.3f} s, "
                 f"tensions {p.tensions.min():.1f}..{p.tensions.max():.1f} N, IPOPT {p.status} ({p.iterations} it, "
                 f"{p.solve_time:.1f} s); RK4 check per interval: {self.rk4_error[:, 0].max():.2e} rad, "
                 f"{self.rk4_error[:, 1].max():.2e} rad/s"]
        lines += [f"  mesh {m.nodes[0]} + {m.nodes[1]}: {m.value:.4f} m/s along the strike (change {m.change:.2%}), "
                  f"RK4 {m.rk4_error[0]:.2e} rad, {m.rk4_error[1]:.2e} rad/s, {m.status}; PCTC omega {MARGIN_OMEGA:g} "
                  f"misses by {miss * 1e3:.2f} mm" for m, miss in zip(p.mesh, self.mesh_miss)]
        lines += [_run_line(r) for r in self.runs]
        q, err = self.shortest, planner.rk4_check(self.shortest).max(axis=0)
        lines.append(f"shortest time with >= {SHORTEST_SPEED:g} m/s: the hit at {q.phase_ends[0]:.4f} s, "
                     f"{q.hit_speed:.3f} m/s, {q.status}; RK4 check {err[0]:.2e} rad, {err[1]:.2e} rad/s")
        if self.unlimited is not None:
            lines.append(f"without margins: hit speed {self.unlimited.hit_speed:.3f} m/s ({self.unlimited.status})")
            lines += ["  " + _run_line(r) for r in self.unlimited_runs]
        lines += [f"{r.label}: speed at the hit {r.hit_speed:.3f} m/s, miss {r.miss * 1e3:.2f} mm, error mean/max "
                  f"{r.mean_error * 1e3:.2f}/{r.max_error * 1e3:.2f} mm, tensions {r.tension_range[0]:.1f}.."
                  f"{r.tension_range[1]:.1f} N, saturated {r.saturated_share:.0%}"
                  + ("" if r.stopped is None else f"; stopped at {r.stopped[0]:.3f} s") for r in self.plants]
        for share, omega, plan, run in self.trade_off:
            lines.append(f"share {share:g}, omega {omega:g}: " + (plan if isinstance(plan, str) else
                                                                  f"hit speed {plan.hit_speed:.3f} m/s; " + _run_line(run)))
        return "\n".join(lines)


def _run_line(r: StrikeRun | None) -> str:
    if r is None:
        return ""
    return (f"PCTC omega {r.omega:g}: speed at the hit {r.hit_speed:.3f} m/s, miss {r.miss * 1e3:.1f} mm, "
            f"error mean/max {r.mean_error * 1e3:.2f}/{r.max_error * 1e3:.2f} mm, tensions "
            f"{r.tension_range[0]:.1f}..{r.tension_range[1]:.1f} N, saturated {r.saturated_share:.0%}"
            + ("" if not r.t_poles.size else f", largest real part at rest {r.at_rest:+.2f}, along the run max "
               f"{r.max_real.max():+.1f} 1/s (positive over {np.mean(r.max_real > 1e-6):.0%} of the samples)")
            + ("" if r.run.stopped is None else f"; stopped at {r.run.stopped[0]:.3f} s: {r.run.stopped[1]}"))


def _pctc_run(robot: Robot, plan: planner.Plan, omega: float, poles_every: int | None) -> StrikeRun:
    """PCTC on (x, y) with the motors' limits along ``plan``, and (``poles_every``) the frozen-time
    poles at every that many rows of the run."""
    params = robot.parameters()
    ctrl = Pctc(robot, outputs="xy", omega=omega, f_min=params.f_min, f_max=params.f_max)
    run = planner.track(robot, ctrl, plan)
    t, re = (np.zeros(0), np.zeros(0)) if poles_every is None else planner.frozen_time_poles(robot, ctrl, run, plan,
                                                                                            every=poles_every)
    eq = robot.equilibrium({"x": START[0], "y": START[1]}, f_min=params.f_min)
    rest = float(linearize(robot, Pctc(robot, outputs="xy", omega=omega, f_min=params.f_min, f_max=params.f_max),
                           eq).poles().real.max())
    at = min(int(round(plan.phase_ends[0] / 1e-3)), len(run.t) - 1)  # a run stopped before the hit: its last row
    return StrikeRun(omega=omega, run=run, hit_speed=float(np.linalg.norm(run.ee_velocity[at])),
                     miss=float(np.linalg.norm(run.ee[at, :2] - np.asarray(TARGET))),
                     mean_error=float(run.error.mean()), max_error=float(run.error.max()),
                     tension_range=(float(run.tensions.min()), float(run.tensions.max())),
                     saturated_share=float(run.saturated.mean()), t_poles=t, max_real=re, at_rest=rest)


def _plant_run(robot: Robot, plan: planner.Plan, label: str, source: str, options: dict[str, Any]) -> PlantRun:
    """PCTC at MARGIN_OMEGA on ``plan`` through xjoint.simulate on one plant of :func:`plant_variants`."""
    from ..sim import simulate

    options = dict(options)
    plant_robot = robot.replace(**options.pop("robot_changes", {}))
    params = robot.parameters()
    ctrl = Pctc(robot, outputs="xy", omega=MARGIN_OMEGA, f_min=params.f_min, f_max=params.f_max)
    run = simulate(plant_robot, ctrl, plan.trajectory("xy"), duration=plan.duration + 0.2, alpha0=plan.alpha[0],
                   sensor_model=robot, **options)
    at = min(int(round(plan.phase_ends[0] / 1e-3)), len(run.t) - 1)
    velocity = np.linalg.norm(np.gradient(run.ee[:, :2], run.t, axis=0), axis=1)
    error = np.linalg.norm(run.ee[:, :2] - run.q_d, axis=1)
    return PlantRun(label=label, source=source, hit_speed=float(velocity[at]),
                    miss=float(np.linalg.norm(run.ee[at, :2] - np.asarray(TARGET))), mean_error=float(error.mean()),
                    max_error=float(error.max()), tension_range=(float(run.tensions.min()), float(run.tensions.max())),
                    saturated_share=float(np.mean(run.saturated)), stopped=run.stopped)


def _margin_plan(robot: Robot, share: float, omega: float, quick: bool) -> planner.Plan:
    margins = planner.tracking_margins(robot, omega, share)
    return planner.strike(robot, START, TARGET, nodes=QUICK_NODES if quick else NODES, duration_bounds=PHASE_BOUNDS,
                          refine=None if quick else REFINE, max_nodes=MAX_NODES, **margins.as_kwargs())


def strike_study(quick: bool = False) -> StrikeStudy:
    """The strike of 4j3c-force from START through TARGET planned within the tracking margins
    (MARGIN_SHARE, MARGIN_OMEGA), refined, and run with PCTC (outputs x, y; limits the robot's
    [f_min, f_max]) at each of OMEGAS; the full report adds the plan without margins and the
    trade-off over OTHER_SHARES."""
    robot = Robot.preset(PRESET)
    plan = _margin_plan(robot, MARGIN_SHARE, MARGIN_OMEGA, quick)
    runs = [_pctc_run(robot, plan, omega, 20 if quick else 10) for omega in OMEGAS]
    unlimited, unlimited_runs = None, []
    trade_off: list[tuple[float, float, planner.Plan | str, StrikeRun | None]] = []
    if not quick:
        unlimited = planner.strike(robot, START, TARGET, nodes=UNLIMITED_NODES, duration_bounds=PHASE_BOUNDS,
                                   ipopt={"max_iter": 400})
        unlimited_runs = [_pctc_run(robot, unlimited, omega, None) for omega in OMEGAS]
        for share, omega in OTHER_MARGINS:
            try:
                other = _margin_plan(robot, share, omega, quick)
            except XjointError as e:  # the margins leave no feasible strike: the error names the constraint
                trade_off.append((share, omega, str(e), None))
                continue
            trade_off.append((share, omega, other, _pctc_run(robot, other, omega, None)))
    margins = planner.tracking_margins(robot, MARGIN_OMEGA, MARGIN_SHARE)
    assert plan.hit is not None  # a strike
    K = (plan.hit // 2, (len(plan.t) - 1) // 2 - plan.hit // 2)  # the plan's (refined) mesh
    shortest = planner.strike(robot, START, TARGET, nodes=K, duration_bounds=PHASE_BOUNDS, speed=SHORTEST_SPEED,
                              warm_start=plan, **margins.as_kwargs())
    main = next(r for r in runs if r.omega == MARGIN_OMEGA)
    mesh_miss = [_pctc_run(robot, m.plan, MARGIN_OMEGA, None).miss for m in plan.mesh[:-1]] + ([main.miss] if plan.mesh else [])
    plants = [_plant_run(robot, plan, label, source, options) for label, source, options in plant_variants()]
    return StrikeStudy(plan=plan, rk4_error=planner.rk4_check(plan), runs=runs, unlimited=unlimited,
                       unlimited_runs=unlimited_runs, trade_off=trade_off, mesh_miss=mesh_miss, shortest=shortest,
                       plants=plants)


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
        speed = np.linalg.norm(plan.reference("xy")(r.t_poles[peak])[1])
        head = f"with omega {r.omega:g}, stable at rest ({r.at_rest:+.1f} 1/s, equal to <code>xjoint.linearize</code>), "
        if not w:
            parts.append(head + f"the frozen loop stays in the left half plane along the whole run (its largest real "
                         f"part {r.max_real[peak]:+.1f} 1/s at t = {r.t_poles[peak]:.2f} s, planned speed {speed:.2f} "
                         "m/s there)")
            continue
        parts.append(head + f"the frozen loop has right-half-plane eigenvalues at {where}, the largest "
                     f"{r.max_real[peak]:+.1f} 1/s at t = {r.t_poles[peak]:.2f} s, where the planned end-effector "
                     f"speed is {speed:.2f} m/s (its largest: {np.linalg.norm(plan.ee_velocity, axis=1).max():.2f} "
                     f"m/s); {clamped} of its {int(positive.sum())} positive samples have a tension clamped")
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
    assert p.hit is not None  # a strike
    lo, hi = p.t_bounds
    rate = planner.tracking_margins(p.robot, MARGIN_OMEGA, MARGIN_SHARE).tension_rate[0]
    status = "a local optimum" if p.converged else f"not proven optimal (IPOPT: {html.escape(p.status)})"
    mesh_rows = "".join(
        f"<tr><td>{m.nodes[0]} + {m.nodes[1]}</td><td>{m.value:.3f}</td><td>"
        + ("" if not np.isfinite(m.change) else f"{m.change:.1%}")
        + f"</td><td>{m.rk4_error[0] * 1e3:.3f}</td><td>{m.rk4_error[1]:.3f}</td><td>{html.escape(m.status)}, "
        f"{m.iterations} it, {m.solve_time:.1f} s</td><td>{miss * 1e3:.1f}</td></tr>"
        for m, miss in zip(p.mesh, study.mesh_miss))
    mesh = (f"<p>The quick report solves one mesh ({p.hit // 2} + {(len(p.t) - 1) // 2 - p.hit // 2} "
            "intervals), not refined.</p>" if not p.mesh else
            "<table><tr><th>intervals (run-up + stop)</th><th>speed along the strike [m/s]</th><th>change</th>"
            "<th>RK4 check, largest per interval [mrad]</th><th>[rad/s]</th><th>IPOPT</th>"
            f"<th>PCTC omega {MARGIN_OMEGA:g}: miss [mm]</th></tr>"
            f"{mesh_rows}</table>")
    parts.append(
        "<h3>A strike of the 4J3C robot, planned on the full dynamics</h3>"
        f"<p>{PRESET} from rest at the equilibrium of seed 000 Fig. 11's start ({START[0]}, {START[1]}) m through "
        f"({TARGET[0]}, {TARGET[1]}) m with the largest end-effector speed there along the start-to-target direction, "
        "then to rest anywhere, each phase at most "
        f"{PHASE_BOUNDS[0][1]:g} s. Hermite-Simpson collocation (CasADi + IPOPT, the core's forward dynamics with "
        "central-difference Jacobians, L-BFGS Hessian), tensions piecewise linear, warm start: the equilibria along "
        "the segment. The plan leaves PCTC room by the rule of <code>xjoint.strike.tracking_margins</code>: "
        f"{MARGIN_SHARE:.0%} of the motors' range on each side (tensions in [{lo[0]:.1f}, {hi[0]:.1f}] N of [10, "
        f"92.3] N) and, within one time constant 1/omega of the loop it is planned for (omega {MARGIN_OMEGA:g} rad/s), "
        f"no more change than that margin: |df/dt| &lt;= {rate:.0f} N/s. The mesh is refined by doubling the "
        f"intervals (each solve warm-started from the previous plan) until the hit speed changes by at most "
        f"{REFINE:.0%}; each mesh's plan is checked by an independent RK4 integration (0.2 ms steps) of the core's "
        "dynamics with the planned tensions from each node to the next.</p>"
        f"{mesh}"
        f"<ul><li>Planned: {p.hit_speed:.2f} m/s at the target at t = {p.phase_ends[0]:.3f} s, at rest at "
        f"{p.duration:.3f} s; {status}; {_at_bounds(p):.0%} of the planned node tensions at a bound of the plan; RK4 "
        f"check within {study.rk4_error[:, 0].max() * 1e3:.3f} mrad and {study.rk4_error[:, 1].max():.3f} rad/s."
        + (f" The run-up took its whole bound ({PHASE_BOUNDS[0][1]:g} s): a longer one may be faster."
           if p.phase_ends[0] > PHASE_BOUNDS[0][1] - 1e-3 else "") + "</li>"
        + _shortest_text(study) + _unlimited_text(study) + "</ul>"
        "<p>Run in closed loop: PCTC on (x, y), limits [10, 92.3] N, following the plan's end-effector motion (position, "
        "velocity, acceleration), the rigid plant of <code>xjoint.simulate</code> (RK4 at 0.1 ms, control at 1 ms, "
        "exact sensors).</p>"
        + _runs_table(study.runs, poles=True)
        + _plants_table(study)
        + _trade_off_table(study)
        + f"<figure><img src='{picture}' alt='the strike: path and speed, planned and tracked'><figcaption>The strike: "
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


def _plants_table(study: StrikeStudy) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(r.label)}</td><td>{r.hit_speed:.2f}</td><td>{r.miss * 1e3:.2f}</td>"
        f"<td>{r.mean_error * 1e3:.2f} / {r.max_error * 1e3:.2f}</td><td>{r.tension_range[0]:.1f} to "
        f"{r.tension_range[1]:.1f}</td><td>{r.saturated_share:.0%}"
        + ("" if r.stopped is None else f"; stopped at {r.stopped[0]:.3f} s: {html.escape(r.stopped[1])}")
        + f"</td><td>{html.escape(r.source)}</td></tr>" for r in study.plants)
    return (f"<p>The same plan with PCTC (omega {MARGIN_OMEGA:g}) on what a real robot adds, one effect at a time "
            "(<code>xjoint.simulate</code> on <code>Plan.trajectory</code>, the plan's end-effector motion sampled "
            "every millisecond and at its collocation points, followed by quintic Hermite interpolation; the "
            "controller's model stays the rigid, frictionless robot; speed at the hit from the logged positions):</p>"
            "<table><tr><th>plant</th><th>speed at the hit [m/s]</th><th>miss [mm]</th><th>tracking error mean / max "
            "[mm]</th><th>tensions [N]</th><th>time saturated</th><th>parameters</th></tr>" + rows + "</table>")


def _runs_table(runs: list[StrikeRun], poles: bool) -> str:
    head = ("<table><tr><th>omega [rad/s]</th><th>speed at the hit [m/s]</th><th>miss [mm]</th><th>tracking error "
            "mean / max [mm]</th><th>tensions [N]</th><th>time saturated</th>"
            + ("<th>largest real part at rest [1/s]</th><th>along the run: largest (share positive)</th>" if poles
               else "") + "</tr>")
    rows = "".join(
        f"<tr><td>{r.omega:g}</td><td>{r.hit_speed:.2f}</td><td>{r.miss * 1e3:.1f}</td>"
        f"<td>{r.mean_error * 1e3:.1f} / {r.max_error * 1e3:.1f}</td><td>{r.tension_range[0]:.1f} to "
        f"{r.tension_range[1]:.1f}</td><td>{r.saturated_share:.0%}"
        + ("" if r.run.stopped is None else f"; stopped at {r.run.stopped[0]:.3f} s: {html.escape(r.run.stopped[1])}")
        + "</td>"
        + (f"<td>{r.at_rest:+.1f}</td><td>{r.max_real.max():+.1f} ({np.mean(r.max_real > 1e-6):.0%})</td>" if poles
           else "") + "</tr>" for r in runs)
    return head + rows + "</table>"


def _shortest_text(study: StrikeStudy) -> str:
    q, p = study.shortest, study.plan
    err = planner.rk4_check(q).max(axis=0)
    return (f"<li>The shortest-time strike (<code>strike(..., speed={SHORTEST_SPEED:g})</code>: the earliest hit "
            f"with at least {SHORTEST_SPEED:g} m/s along the strike, the same margins and mesh, warm-started from the "
            f"fastest plan): the target at t = {q.phase_ends[0]:.3f} s with {q.hit_speed:.2f} m/s, where the fastest "
            f"strike takes {p.phase_ends[0]:.3f} s for {p.hit_speed:.2f} m/s; "
            + ("a local optimum" if q.converged else f"not proven optimal (IPOPT: {html.escape(q.status)})")
            + f"; RK4 check within {err[0] * 1e3:.3f} mrad and {err[1]:.3f} rad/s.</li>")


def _unlimited_text(study: StrikeStudy) -> str:
    u = study.unlimited
    if u is None:
        return ""
    worst = max(study.unlimited_runs, key=lambda r: r.miss)
    return (f"<li>Without margins (the motors' whole range, no rate limit, {UNLIMITED_NODES[0]} + "
            f"{UNLIMITED_NODES[1]} intervals): {u.hit_speed:.2f} m/s planned ({html.escape(u.status)}); PCTC "
            + ", ".join(f"at omega {r.omega:g} misses by {r.miss * 1e3:.0f} mm, saturated {r.saturated_share:.0%}"
                        + ("" if r.run.stopped is None else f" (stopped at {r.run.stopped[0]:.2f} s)")
                        for r in study.unlimited_runs)
            + f": a plan at the motors' limits leaves the feedback nothing (the worst miss {worst.miss * 1e3:.0f} mm)."
            "</li>")


def _trade_off_table(study: StrikeStudy) -> str:
    if not study.trade_off:
        return ""
    rows = []
    main = next(r for r in study.runs if r.omega == MARGIN_OMEGA)
    entries: list[tuple[float, float, planner.Plan | str, StrikeRun | None]] = [
        *study.trade_off, (MARGIN_SHARE, MARGIN_OMEGA, study.plan, main)]
    for share, omega, plan, run in sorted(entries, key=lambda e: (e[0], e[1])):
        if isinstance(plan, str) or run is None:
            rows.append(f"<tr><td>{share:.0%}</td><td>{omega:g}</td><td colspan='6'>no strike: "
                        f"{html.escape(str(plan))}</td></tr>")
            continue
        m = planner.tracking_margins(plan.robot, omega, share)
        rows.append(f"<tr><td>{share:.0%}</td><td>{omega:g}</td><td>{m.t_min[0]:.1f} to {m.t_max[0]:.1f}</td>"
                    f"<td>{m.tension_rate[0]:.0f}</td><td>{plan.hit_speed:.2f}</td><td>{run.hit_speed:.2f}</td>"
                    f"<td>{run.miss * 1e3:.1f}</td><td>{run.max_error * 1e3:.1f}</td></tr>")
    return ("<p>The trade-off: the hit speed against the margin (the same rule, refined the same way, PCTC at the "
            "rule's omega). Under this rule a larger share also allows a faster change (share D omega) and a slower "
            "loop a slower one; the hit speed follows the rate limit. The start pose needs nearly the motors' whole "
            "range, which bounds the share.</p><table><tr><th>share</th><th>omega [rad/s]</th>"
            "<th>plan's tensions [N]</th><th>|df/dt| limit [N/s]</th>"
            "<th>planned speed [m/s]</th><th>PCTC: speed at the hit [m/s]</th><th>miss [mm]</th><th>largest error "
            "[mm]</th></tr>" + "".join(rows) + "</table>")

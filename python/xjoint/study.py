"""Design studies on Dask: many candidate robots, each a modified copy of a base robot
(:meth:`xjoint.Robot.replace` over any of :meth:`xjoint.Robot.replaceable`), evaluated by a
list of metrics on the workers of a Dask cluster (a :class:`distributed.LocalCluster` with one
worker process per core by default, or an existing cluster by its scheduler address), the
results streamed into a Parquet dataset, one row per design. A spatial base robot
(:func:`is_spatial`) varies its joint planes and tendons (:data:`SPATIAL_PARAMETERS`,
:func:`spatial_design`) and is scored by :data:`SPATIAL_METRICS`.

A study is resumable: each design is keyed by a hash of its robot description and of the
metric settings, and a study restarted on the same output evaluates only the designs not
stored yet. A design that fails (an invalid description, no equilibrium) is a row with its
error message; the others complete.

>>> from xjoint import study
>>> s = study.Study(robot="2j2c", parameters=[study.Parameter("k_left", values=[300.0, 500.0])],
...                 metrics=["workspace_share"], settings={"grid": 9, "f_max": 60.0})
>>> [d["k_left"] for d in s.designs()]
[300.0, 500.0]
>>> rows = [study.evaluate_design(s.base(), d, s.metrics, s.settings) for d in s.designs()]
>>> [r["error"] for r in rows], all(0.0 <= r["workspace_share"] <= 1.0 for r in rows)
([None, None], True)
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import os
import time
import tomllib
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._deprecation import warn_renamed
from .errors import PythonLayerError, XjointError, read_text_file
from .robot import Robot
from .spatial import SPATIAL_OUTPUTS, SpatialController, SpatialRobot, spatial_presets


class StudyError(PythonLayerError):
    """A study description that cannot be used; the message names the field."""


#: The settings of the metrics and their defaults (a study's ``[metrics]`` table).
DEFAULT_SETTINGS: dict[str, Any] = {
    "grid": 41,  # points per axis of the workspace and stability maps
    "range_deg": 90.0,  # each axis over [-range_deg, range_deg]
    "f_min": None,  # tension bounds [N] of the metrics; None: the design's own (its [actuation] table;
    "f_max": None,  # f_max 100 N when the robot has none)
    "force_box": None,  # [f_x, f_y]: hold every force of the box
    "outputs": "auto",  # controlled coordinates of the maps and the motion ("auto": x, y, gamma, one per metamodule)
    "omega": 10.0,  # gains of the stability maps' and the motion's controllers
    # the bird-neck-like motion (metrics motion_*): from the straight pose (every reduced angle 0),
    # the end effector moves by motion[0:2] times the neck length forward/down (and turns by
    # motion[2] degrees when gamma is controlled) in motion_duration seconds, pauses, and returns
    "motion": [0.25, -0.15, 0.0],
    "motion_start_deg": None,  # the reduced angles of the start [deg] (default all 0: the straight pose)
    "motion_duration": 1.0,
    "strike_grid": 400,  # grid points of the strike_time metric's time-optimal path
    # spatial robots (metrics spatial_*): the controller's law and outputs ("auto": psi and the
    # end effector in the turning frame, xl, yl, zl, as many as the robot controls with its base
    # motor; x, y, z without a base), held at the targets of their values at rest_targets
    "spatial_law": "pctc",
    "spatial_outputs": "auto",
    # the pose whose end effector the loop holds, as targets of SpatialRobot.equilibrium ({} : the rest pose)
    "rest_targets": {},
    # the map over targets spans +-spatial_target_range [m] about that point along the first two position outputs
    "spatial_target_range": 0.02,
    # the map over the base rate: grid rates in [0, spatial_omega_max] rad/s
    "spatial_omega_max": 20.0,
}


def _axes(robot: Robot, settings: dict[str, Any], fully_actuated: bool) -> list[Any]:
    n_axes = robot.n_joints if fully_actuated else len(robot.metamodules()[0])
    axis = np.linspace(-settings["range_deg"], settings["range_deg"], int(settings["grid"]))
    return [axis] * n_axes


def _f_min(robot: Robot, settings: dict[str, Any]) -> float:
    given = settings["f_min"]
    return float(robot.parameters().f_min if given is None else given)


def _f_max(robot: Robot, settings: dict[str, Any]) -> float:
    given = settings["f_max"]
    if given is not None:
        return float(given)
    f_max = robot.parameters().f_max
    return 100.0 if f_max is None else float(f_max)


def _outputs(robot: Robot, settings: dict[str, Any]) -> str:
    """The controlled coordinates: as given, or "auto": x, y, gamma, as many as the robot
    controls (n_cables - 1)."""
    if settings["outputs"] != "auto":
        return str(settings["outputs"])
    k = robot.n_cables - 1
    if not 1 <= k <= 3:
        raise StudyError(f"metrics.outputs: 'auto' needs 2 to 4 cables (x, y, gamma); this robot has {robot.n_cables}")
    return "xyg"[:k] if k > 1 else "y"


def _pieces(n: int, chunks: int, overlap: int = 0) -> list[tuple[int, int]]:
    """Index ranges [lo, hi) of an axis of n points cut into ``chunks`` contiguous pieces (at
    most n); with ``overlap`` = 1 each piece after the first also takes the row before it."""
    edges = np.linspace(0, n, max(1, min(chunks, n)) + 1).round().astype(int)
    return [(max(0, int(lo) - (overlap if k else 0)), int(hi)) for k, (lo, hi) in enumerate(zip(edges[:-1], edges[1:]))]


def _run_pieces(function: Callable[..., Any], arguments: list[tuple[Any, ...]]) -> list[Any]:
    """``function`` over each argument tuple: as tasks of the cluster when called inside a Dask
    task (a design split across the workers: Dask's tasks launching tasks, which secede from the
    worker's thread while they wait), else one after the other here."""
    if len(arguments) > 1:
        try:
            from distributed import get_worker, worker_client

            get_worker()
        except (ImportError, ValueError):
            pass
        else:
            with worker_client() as client:
                return list(client.gather([client.submit(function, *a, pure=False) for a in arguments]))
    return [function(*a) for a in arguments]


def _workspace_piece(robot: Robot, axes: list[Any], f_min: float, f_max: float, forces: Any) -> tuple[Any, Any]:
    from .workspace import feasible_workspace

    ws = feasible_workspace(robot, axes=[np.radians(a) for a in axes], f_min=f_min, f_max=f_max, forces=forces,
                            threads=1)  # the study grid is in degrees
    return ws.feasible, ws.area


def _workspace(robot: Robot, settings: dict[str, Any], context: dict[str, Any]) -> dict[str, Any]:
    """The workspace map's share and area, computed once per design (for both metrics); its
    first axis cut into ``context["chunks"]`` pieces overlapping by one row, so that every grid
    cell of the area lies in one piece (the rows of a map are independent: the pieces give the
    whole map's values)."""
    from .workspace import box_forces

    if "workspace" not in context:
        forces = None if settings["force_box"] is None else box_forces(*settings["force_box"])
        axes = _axes(robot, settings, robot.workspace_kind() == "wrench-feasible")
        pieces = _pieces(len(axes[0]), context.get("chunks", 1), overlap=1)
        parts = _run_pieces(_workspace_piece, [(robot, [axes[0][lo:hi], *axes[1:]], _f_min(robot, settings),
                                                _f_max(robot, settings), forces) for lo, hi in pieces])
        feasible = np.concatenate([f[(1 if k else 0):] for k, (f, _) in enumerate(parts)])
        areas = [a for _, a in parts]
        context["workspace"] = {"share": float(feasible.mean()),
                                "area": None if any(a is None for a in areas) else float(sum(areas))}
    return context["workspace"]


def _stability_piece(robot: Robot, kind: str, outputs: str, omega: float, f_min: float, axes: list[Any]) -> tuple[Any, Any]:
    from .control import CONTROLLERS
    from .stability import stability_map

    ctrl = CONTROLLERS[kind](robot, outputs=outputs, omega=omega, f_min=f_min)
    m = stability_map(robot, ctrl, axes=[np.radians(a) for a in axes], f_min=f_min, threads=1)  # the study grid is in degrees
    return m.max_real, m.feasible


def _unstable_share(kind: str) -> Callable[[Robot, dict[str, Any], dict[str, Any]], float]:
    def metric(robot: Robot, settings: dict[str, Any], context: dict[str, Any]) -> float:
        from .stability import unstable_share

        axes = _axes(robot, settings, False)
        outputs, f_min = _outputs(robot, settings), _f_min(robot, settings)
        pieces = _pieces(len(axes[0]), context.get("chunks", 1)) if len(axes) > 1 else [(0, len(axes[0]))]
        parts = _run_pieces(_stability_piece, [(robot, kind, outputs, settings["omega"], f_min, [axes[0][lo:hi], *axes[1:]])
                                               for lo, hi in pieces])
        return unstable_share(np.concatenate([m for m, _ in parts]), np.concatenate([f for _, f in parts]))

    return metric


def _rest_pose_max_deg(robot: Robot, settings: dict[str, Any], context: dict[str, Any]) -> float:
    return float(np.degrees(np.abs(robot.rest_pose()).max()))


def motion_reference(robot: Robot, settings: dict[str, Any]) -> tuple[Any, Any]:
    """The bird-neck-like motion of the ``motion_*`` metrics, for a robot: the start (the
    equilibrium with minimum tension f_min at the reduced angles ``motion_start_deg``, default
    all 0) and the trajectory of the controlled coordinates (out in ``motion_duration`` s, a
    pause of half of it, and back)."""
    from .trajectory import Trajectory

    outputs = _outputs(robot, settings)
    n_groups = len(robot.metamodules()[0])
    start_deg = settings["motion_start_deg"] or [0.0] * n_groups
    if len(start_deg) != n_groups:
        raise StudyError(f"metrics.motion_start_deg: {len(start_deg)} angles for a robot of {n_groups} metamodules")
    targets = {f"reduced{g}": float(np.radians(a)) for g, a in enumerate(start_deg)}
    start = robot.equilibrium(targets, f_min=_f_min(robot, settings))
    f_max, highest = _f_max(robot, settings), int(np.argmax(start.tensions))
    if start.tensions[highest] > f_max:  # the motors of the study cannot hold the start pose
        raise StudyError(f"metrics.motion_start_deg: the start pose needs {start.tensions[highest]:.1f} N on cable "
                         f"{robot.cables[highest].name}, above f_max = {f_max:.1f} N")
    ee0 = robot.end_effector(start.alpha)
    length = float(np.hypot(*robot.end_effector(np.zeros(robot.n_joints))[:2]))  # the straight neck, from the base
    dx, dy, dgamma_deg = (float(v) for v in settings["motion"])
    index = {"x": 0, "y": 1, "g": 2}
    q0 = np.array([ee0[index[c]] for c in outputs])
    step = {"x": dx * length, "y": dy * length, "g": np.radians(dgamma_deg)}
    q1 = q0 + np.array([step[c] for c in outputs])
    T = float(settings["motion_duration"])
    return start, Trajectory(q0).then(q1, T, "quintic").pause(0.5 * T).then(q0, T, "quintic")


def _motion(robot: Robot, settings: dict[str, Any], context: dict[str, Any]) -> Any:
    """The PCTC run of the motion (tensions in [f_min, f_max], a rigid-cable plant, no sensors),
    computed once per design; a run that diverges or stays saturated fails the metric."""
    if "motion" not in context:
        from .control import Pctc
        from .sim import simulate

        start, reference = motion_reference(robot, settings)
        ctrl = Pctc(robot, outputs=_outputs(robot, settings), omega=settings["omega"], f_min=_f_min(robot, settings),
                    f_max=_f_max(robot, settings))
        # the motors saturate at f_max; a run held at f_max for a tenth of the motion has failed
        run = simulate(robot, ctrl, reference, duration=reference.duration + 0.5, alpha0=start.alpha,
                       max_saturated_time=0.1 * reference.duration)
        context["motion"] = run
    run = context["motion"]
    if run.stopped is not None:  # every motion metric fails with the run
        raise StudyError(f"the motion stopped at t = {run.stopped[0]:.3f} s: {run.stopped[1]}")
    return run


def _motion_max_tension(robot: Robot, settings: dict[str, Any], context: dict[str, Any]) -> float:
    return float(_motion(robot, settings, context).cable_tensions.max())


def _motion_max_error(robot: Robot, settings: dict[str, Any], context: dict[str, Any]) -> float:
    run = _motion(robot, settings, context)
    index = {"x": 0, "y": 1}
    errors = [np.abs(run.ee[:, index[c]] - run.q_d[:, k]) for k, c in enumerate(_outputs(robot, settings)) if c in index]
    return float(np.max(errors))


def _strike_time(robot: Robot, settings: dict[str, Any], context: dict[str, Any]) -> float:
    """[s] How fast the design strikes: the time-optimal duration (TOPP-RA in the core, tensions
    in [f_min, f_max], from rest to rest) of the straight joint path from the motion's start to
    the pose that puts the end effector at the motion's target (its first leg). Fully actuated
    designs only (a cable-driven robot's free coordinates cannot follow a given path); the
    strike of an underactuated one is :func:`xjoint.strike.strike`, too slow for a study."""
    from .errors import XjointError
    from .plan import time_optimal

    if robot.workspace_kind() != "wrench-feasible":
        raise StudyError(f"metrics.strike_time: the design ({robot.n_joints} joints, {robot.n_cables} cables) is not fully "
                         "actuated: its free coordinates cannot follow a given path (xjoint.strike.strike plans its strike)")
    start, reference = motion_reference(robot, settings)
    q1, _, _ = reference(float(settings["motion_duration"]))
    outputs = _outputs(robot, settings)
    targets = {c: float(v) for c, v in zip(outputs, np.atleast_1d(q1))}
    try:
        goal = robot.equilibrium(targets, f_min=_f_min(robot, settings), start=start.alpha)
    except XjointError as e:
        raise StudyError(f"metrics.strike_time: no equilibrium at the motion's target {targets}: {e}") from None
    try:
        plan = time_optimal(robot, [start.alpha, goal.alpha], t_min=_f_min(robot, settings),
                            t_max=_f_max(robot, settings), grid=int(settings["strike_grid"]))
    except XjointError as e:
        raise StudyError(f"metrics.strike_time: {e}") from None
    return float(plan.duration)


#: The metrics a study can ask for: name -> (robot, settings, context) -> value; the context (one
#: per design) holds the run's ``chunks`` and what several metrics share (the workspace, the motion's run).
METRICS: dict[str, Callable[[Any, dict[str, Any], dict[str, Any]], Any]] = {
    "workspace_share": lambda robot, settings, context: _workspace(robot, settings, context)["share"],
    "workspace_area": lambda robot, settings, context: _workspace(robot, settings, context)["area"],
    "pctc_unstable_share": _unstable_share("pctc"),
    "ctc_unstable_share": _unstable_share("task-ctc"),
    "rest_pose_max_deg": _rest_pose_max_deg,
    "motion_max_tension": _motion_max_tension,  # [N], the largest cable tension of the motion
    "motion_max_error": _motion_max_error,  # [m], the largest position error of the motion
    "strike_time": _strike_time,  # [s], the time-optimal duration of the motion's first leg (fully actuated)
}

#: The metrics of spatial robots' designs (a study whose robot is spatial takes these only).
SPATIAL_METRICS: dict[str, Callable[[Any, dict[str, Any], dict[str, Any]], Any]] = {
    # [N], f_max minus the largest tension of the closed loop's equilibrium holding the point
    "spatial_tension_margin": lambda robot, settings, context: _spatial_hold(robot, settings, context)["margin"],
    # the largest real part of its poles there, at rest
    "spatial_max_real_part": lambda robot, settings, context: _spatial_hold(robot, settings, context)["max_real"],
    # the unstable share of the map over the targets about the point (grid x grid, at rest)
    "spatial_target_unstable_share": lambda robot, settings, context: _spatial_target_share(robot, settings, context),
    # the unstable share of the base rates in [0, spatial_omega_max] (grid rates), the point held in the turning frame
    "spatial_omega_unstable_share": lambda robot, settings, context: _spatial_omega(robot, settings, context)[0],
    # [rad/s], the smallest of those rates where the loop is unstable or cannot hold the point (None: none)
    "spatial_first_unstable_omega": lambda robot, settings, context: _spatial_omega(robot, settings, context)[1],
}
METRICS.update(SPATIAL_METRICS)



# --- spatial robots: their designs (joint planes, tendons) and metrics ---------------------------------------------

#: The parameters of a spatial robot's designs: the joint planes phi_i = i step (a helix; 0: every
#: joint in one plane) plus ``joint_plane_alternate_deg`` on every other joint (90: alternating
#: 0 / 90 degrees), every tendon turned about the axis by ``tendon_angle_offset_deg``, every
#: tendon's radius [m] (``tendon_radius``).
SPATIAL_PARAMETERS = ("joint_plane_step_deg", "joint_plane_alternate_deg", "tendon_angle_offset_deg", "tendon_radius")

#: The settings only the spatial metrics read (left out of the key of a planar study's designs).
_SPATIAL_SETTINGS = ("spatial_law", "spatial_outputs", "rest_targets", "spatial_target_range", "spatial_omega_max")


def is_spatial(robot: str | os.PathLike[str]) -> bool:
    """Whether a study's ``robot`` (a preset name or a robot file) is a spatial robot (a spatial
    preset, or a file with a ``[spatial]`` table)."""
    if os.path.exists(robot):
        try:
            return isinstance(tomllib.loads(read_text_file(robot, "robot", StudyError)).get("spatial"), dict)
        except tomllib.TOMLDecodeError:
            return False  # the robot's reader says what is wrong
    return str(robot) in spatial_presets()


def spatial_design(base: SpatialRobot, changes: dict[str, Any]) -> SpatialRobot:
    """The spatial robot of a design: ``base`` with the changes of :data:`SPATIAL_PARAMETERS`
    applied to its description, validated again by the core (errors name the field)."""
    from . import _native

    unknown = sorted(set(changes) - set(SPATIAL_PARAMETERS))
    if unknown:
        raise StudyError(f"{unknown[0]}: not a parameter of spatial designs (one of {', '.join(SPATIAL_PARAMETERS)})")
    d = base.description()
    n = base.n_joints
    if "joint_plane_step_deg" in changes or "joint_plane_alternate_deg" in changes:
        step = float(changes.get("joint_plane_step_deg", 0.0))
        alternate = float(changes.get("joint_plane_alternate_deg", 0.0))
        d.setdefault("spatial", {})["joint_planes_deg"] = [i * step + (alternate if i % 2 else 0.0) for i in range(n)]
    tendons = [c for c in d["cables"] if "around" in c]
    if ("tendon_angle_offset_deg" in changes or "tendon_radius" in changes) and not tendons:
        raise StudyError("tendon_angle_offset_deg, tendon_radius: this robot has no tendon around its axis")
    for c in tendons:
        c["around"]["angle_deg"] = float(c["around"]["angle_deg"]) + float(changes.get("tendon_angle_offset_deg", 0.0))
        if "tendon_radius" in changes:
            c["around"]["radius"] = float(changes["tendon_radius"])
    return SpatialRobot(_native._spatial_robot_from_state(json.dumps(d).encode()))


def _spatial_outputs(robot: SpatialRobot, settings: dict[str, Any]) -> list[str]:
    """As given, or "auto": psi and xl, yl, zl (x, y, z without a base), as many as the robot controls."""
    if settings["spatial_outputs"] != "auto":
        return list(settings["spatial_outputs"])
    k = robot.n_cables - (0 if robot.has_base else 1)
    # a chain bending in one plane moves its end in that plane (x, y); else the horizontal x, z first
    planes = robot.parameters().joint_planes
    positions = ["x", "y", "z"] if np.ptp(planes) == 0.0 else ["x", "z", "y"]
    chosen = ["psi", *(p + "l" for p in positions)] if robot.has_base else positions
    if not 1 <= k <= len(chosen):
        raise StudyError(f"metrics.spatial_outputs: 'auto' cannot choose {k} outputs for this robot; give them")
    return chosen[:k]


def _spatial_controller(robot: SpatialRobot, settings: dict[str, Any]) -> SpatialController:
    f_min, f_max = settings["f_min"], settings["f_max"]
    return SpatialController(robot, law=settings["spatial_law"], outputs=_spatial_outputs(robot, settings),
                             omega=float(settings["omega"]), f_min=None if f_min is None else float(f_min),
                             f_max=None if f_max is None else float(f_max))


def _infeasible(robot: SpatialRobot, law: str, error: Exception) -> StudyError:
    """The error of a design the controller cannot hold, naming it and the law."""
    return StudyError(f"infeasible for {law}: design {robot.name}: {error}")


def _spatial_point(robot: SpatialRobot, settings: dict[str, Any], context: dict[str, Any]) -> dict[str, Any]:
    """The held point (computed once per design): the controller, the pose (the equilibrium of
    ``rest_targets``, or the rest pose) and the outputs' targets there (psi's: 0)."""
    if "spatial_point" not in context:
        ctrl = _spatial_controller(robot, settings)
        if settings["rest_targets"]:
            try:
                q = robot.equilibrium(dict(settings["rest_targets"])).q
            except XjointError as e:
                raise StudyError(f"metrics.rest_targets: no equilibrium of design {robot.name} holds them: {e}") from None
        else:
            q = np.r_[[0.0] * int(robot.has_base), robot.rest_pose()]
        targets = ctrl.task_values(q, np.zeros(robot.n_dof))[0]
        targets[[k for k, o in enumerate(ctrl.outputs) if o == "psi"]] = 0.0
        context["spatial_point"] = {"controller": ctrl, "q": q, "targets": targets}
    return context["spatial_point"]


def _spatial_hold(robot: SpatialRobot, settings: dict[str, Any], context: dict[str, Any]) -> dict[str, float]:
    """The closed loop's equilibrium at the point, at rest: its tension margin and largest real part."""
    from .spatial import linearize_spatial

    if "spatial_hold" not in context:
        point = _spatial_point(robot, settings, context)
        nb = int(robot.has_base)
        try:
            lin = linearize_spatial(robot, point["controller"], point["targets"], start=point["q"][nb:])
        except XjointError as e:
            raise _infeasible(robot, settings["spatial_law"], e) from None
        f_max = _spatial_f_max(robot, settings)
        context["spatial_hold"] = {"margin": float(f_max - lin.tensions.max()), "max_real": lin.max_real_part}
    return context["spatial_hold"]


def _spatial_f_max(robot: SpatialRobot, settings: dict[str, Any]) -> float:
    given = settings["f_max"]
    if given is not None:
        return float(given)
    f_max = robot.parameters().planar.f_max
    return 100.0 if f_max is None else float(f_max)


def _spatial_target_share(robot: SpatialRobot, settings: dict[str, Any], context: dict[str, Any]) -> float:
    """The unstable share of the map over the first two position outputs' targets about the point."""
    from .spatial import spatial_stability_map

    point = _spatial_point(robot, settings, context)
    ctrl, targets = point["controller"], point["targets"]
    positions = [k for k, o in enumerate(ctrl.outputs) if o != "psi"][:2]
    if len(positions) < 2:
        raise StudyError(f"metrics.spatial_outputs: a map over targets needs two position outputs, got {ctrl.outputs}")
    span = float(settings["spatial_target_range"]) * np.linspace(-1.0, 1.0, int(settings["grid"]))
    axes = {ctrl.outputs[k]: targets[k] + span for k in positions}
    m = spatial_stability_map(robot, ctrl, axes, targets=targets, threads=1)
    if not m.has_result.any():
        raise _infeasible(robot, settings["spatial_law"], XjointError(f"no cell of the map has an equilibrium: "
                                                                       f"{m.reasons[0][0]}"))
    return m.unstable_share


def _spatial_omega(robot: SpatialRobot, settings: dict[str, Any], context: dict[str, Any]) -> tuple[float, float | None]:
    """Over grid base rates in [0, spatial_omega_max]: the unstable share (of the rates with an
    equilibrium) and the first rate unstable or without an equilibrium (None: none)."""
    from .spatial import omega_map

    if "spatial_omega" not in context:
        if not robot.has_base:
            raise StudyError(f"design {robot.name}: no base joint: no map over the base rate")
        point = _spatial_point(robot, settings, context)
        omegas = np.linspace(0.0, float(settings["spatial_omega_max"]), int(settings["grid"]))
        try:
            m = omega_map(robot, point["controller"], point["targets"], omegas)
        except XjointError as e:
            raise _infeasible(robot, settings["spatial_law"], e) from None
        ok = ~np.isnan(m.max_real_part)
        if not ok[0]:
            raise _infeasible(robot, settings["spatial_law"], XjointError(f"at rest: {m.reasons[0]}"))
        bad = [w for w, r in zip(m.omegas, m.max_real_part) if not r < -1e-9]  # unstable, or NaN: no equilibrium
        context["spatial_omega"] = (float(np.mean(m.max_real_part[ok] > -1e-9)), float(bad[0]) if bad else None)
    return context["spatial_omega"]


def _number(field: str, value: Any) -> float:
    """A finite number (not a bool), else an error naming the field."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise StudyError(f"{field}: expected a finite number, got {value!r}")
    return float(value)


def _integer(field: str, value: Any, low: int) -> int:
    """An integer >= low (not a bool, not 2.5), else an error naming the field."""
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise StudyError(f"{field}: expected an integer >= {low}, got {value!r}")
    return value


def _check_settings(settings: dict[str, Any]) -> None:
    """The metric settings checked once at load, each by its field (``metrics.<key>``), instead
    of failing in every design's row."""
    def numbers(key: str, count: int | None) -> None:
        v = settings[key]
        if isinstance(v, (str, bytes)) or not isinstance(v, Sequence) or (count is not None and len(v) != count):
            raise StudyError(f"metrics.{key}: expected {count or 'a list of'} numbers, got {v!r}")
        for i, x in enumerate(v):
            _number(f"metrics.{key}[{i}]", x)

    _integer("metrics.grid", settings["grid"], 2)
    range_deg = _number("metrics.range_deg", settings["range_deg"])
    if not 0.0 < range_deg <= 180.0:
        raise StudyError(f"metrics.range_deg: each axis spans [-range_deg, range_deg]: expected 0 < range_deg <= 180, "
                         f"got {range_deg}")
    for key in ("f_min", "f_max"):
        if settings[key] is not None and _number(f"metrics.{key}", settings[key]) < 0.0:
            raise StudyError(f"metrics.{key}: a tension bound must be >= 0 N, got {settings[key]}")
    if settings["f_min"] is not None and settings["f_max"] is not None and not settings["f_min"] < settings["f_max"]:
        raise StudyError(f"metrics.f_min: must be below metrics.f_max, got f_min = {settings['f_min']}, "
                         f"f_max = {settings['f_max']}")
    if settings["force_box"] is not None:
        numbers("force_box", 2)
    if not isinstance(settings["outputs"], str) or not settings["outputs"]:
        raise StudyError(f"metrics.outputs: expected 'auto' or controlled coordinates such as 'xy', got {settings['outputs']!r}")
    if not _number("metrics.omega", settings["omega"]) > 0.0:
        raise StudyError(f"metrics.omega: must be > 0, got {settings['omega']}")
    numbers("motion", 3)
    if settings["motion_start_deg"] is not None:
        numbers("motion_start_deg", None)
    if not _number("metrics.motion_duration", settings["motion_duration"]) > 0.0:
        raise StudyError(f"metrics.motion_duration: must be > 0 s, got {settings['motion_duration']}")
    _integer("metrics.strike_grid", settings["strike_grid"], 2)
    if settings["spatial_law"] not in ("pctc", "task-ctc"):
        raise StudyError(f"metrics.spatial_law: expected 'pctc' or 'task-ctc', got {settings['spatial_law']!r}")
    outputs = settings["spatial_outputs"]
    if outputs != "auto" and (not isinstance(outputs, list) or not all(o in SPATIAL_OUTPUTS for o in outputs)):
        raise StudyError(f"metrics.spatial_outputs: expected 'auto' or a list of {', '.join(SPATIAL_OUTPUTS)}, got {outputs!r}")
    if not isinstance(settings["rest_targets"], dict):
        raise StudyError(f"metrics.rest_targets: expected a table of targets, got {settings['rest_targets']!r}")
    for key, value in settings["rest_targets"].items():
        if key not in SPATIAL_OUTPUTS:
            raise StudyError(f"metrics.rest_targets.{key}: not a spatial output (one of {', '.join(SPATIAL_OUTPUTS)})")
        _number(f"metrics.rest_targets.{key}", value)
    for key in ("spatial_target_range", "spatial_omega_max"):
        if not _number(f"metrics.{key}", settings[key]) > 0.0:
            raise StudyError(f"metrics.{key}: must be > 0, got {settings[key]}")


@dataclass(frozen=True)
class Parameter:
    """A design parameter: a :meth:`xjoint.Robot.replaceable` key, with explicit ``values``,
    or a range [``low``, ``high``] sampled (``count`` grid points, or by Latin hypercube or
    Sobol sampling). ``per_joint``: the value is given to every joint (one value per joint)."""

    name: str
    values: Sequence[float] | None = None
    low: float | None = None
    high: float | None = None
    count: int = 5
    per_joint: bool = False


@dataclass(frozen=True)
class Study:
    """A design study: the base ``robot`` (a preset name or a robot file), the ``parameters``,
    the ``metrics`` (names of :data:`METRICS`) with their ``settings`` (see
    :data:`DEFAULT_SETTINGS`), and the sampling: ``"grid"`` (the product of every
    parameter's values), ``"lhs"`` or ``"sobol"`` (``samples`` points of the ranges, ``seed``)."""

    robot: str
    parameters: Sequence[Parameter]
    metrics: Sequence[str]
    settings: dict[str, Any] = field(default_factory=dict)
    sampling: str = "grid"
    samples: int = 16
    seed: int = 0
    name: str = "study"
    routings: Sequence[dict[str, Any]] = ()
    """Cable routings to compare (each design is every routing with every parameter point):
    ``{"strategy": "hybrid", "split": [3, 3, 4]}`` (:meth:`xjoint.Robot.with_routing`) or
    ``{"name": ..., "cables": [{"name": ..., "route": [...]}, ...]}`` (written out,
    :meth:`xjoint.Robot.with_cables`); see :func:`generated_routings`."""

    def __post_init__(self) -> None:
        if not isinstance(self.robot, (str, os.PathLike)) or not str(self.robot):
            raise StudyError(f"robot: expected a preset name or the path of a robot file, got {self.robot!r}")
        if isinstance(self.metrics, str) or not isinstance(self.metrics, Sequence) or not self.metrics:
            raise StudyError(f"metrics.names: expected a list of metric names, got {self.metrics!r}")
        unknown = [m for m in self.metrics if not isinstance(m, str) or m not in METRICS]
        if unknown:
            raise StudyError(f"metrics.names: unknown {unknown[0]!r}; known: {', '.join(METRICS)}")
        twice = sorted({m for m in self.metrics if list(self.metrics).count(m) > 1})
        if twice:
            raise StudyError(f"metrics.names: {twice[0]!r} is given twice")
        if not isinstance(self.settings, dict):
            raise StudyError(f"metrics: expected a table of settings, got {self.settings!r}")
        bad = sorted(set(self.settings) - set(DEFAULT_SETTINGS))
        if bad:
            raise StudyError(f"metrics.{bad[0]}: unknown setting; known: {', '.join(DEFAULT_SETTINGS)}")
        if self.sampling not in ("grid", "lhs", "sobol"):
            raise StudyError(f"sampling.method: expected 'grid', 'lhs' or 'sobol', got {self.sampling!r}")
        _integer("sampling.samples", self.samples, 1)
        _integer("sampling.seed", self.seed, 0)
        spatial = is_spatial(self.robot)
        wrong = [m for m in self.metrics if (m in SPATIAL_METRICS) != spatial]
        if wrong:
            planar = [m for m in METRICS if m not in SPATIAL_METRICS]
            kind, takes = ("a spatial", list(SPATIAL_METRICS)) if spatial else ("a planar", planar)
            raise StudyError(f"metrics.names: {wrong[0]!r} is not a metric of {kind} robot; it takes: {', '.join(takes)}")
        if spatial and self.routings:
            raise StudyError("routings: generated routings are for planar robots (a spatial design varies its tendons)")
        known = set(SPATIAL_PARAMETERS) if spatial else set(Robot.replaceable())
        names: set[str] = set()
        for k, p in enumerate(self.parameters):
            where = f"parameters[{k}]"
            if not isinstance(p, Parameter):
                raise StudyError(f"{where}: expected a parameter (name with values, or low and high), got {p!r}")
            if not isinstance(p.name, str) or p.name not in known:
                what = "a parameter of spatial designs" if spatial else "a replaceable parameter"
                raise StudyError(f"{where}.name: {p.name!r} is not {what}; known: {', '.join(sorted(known))}")
            if spatial and p.per_joint:
                raise StudyError(f"{where}.per_joint: the parameters of spatial designs are single numbers")
            if p.name in names:
                raise StudyError(f"{where}.name: {p.name!r} is given twice (one [[parameters]] block per parameter)")
            names.add(p.name)
            if not isinstance(p.per_joint, bool):
                raise StudyError(f"{where}.per_joint: expected true or false, got {p.per_joint!r}")
            if p.values is not None:
                if isinstance(p.values, (str, bytes)) or not isinstance(p.values, Sequence) or not p.values:
                    raise StudyError(f"{where}.values: expected a list of numbers, got {p.values!r}")
                for i, v in enumerate(p.values):
                    _number(f"{where}.values[{i}]", v)
            elif p.low is None or p.high is None:
                raise StudyError(f"{where}: give values, or low and high")
            else:
                low, high = _number(f"{where}.low", p.low), _number(f"{where}.high", p.high)
                if not low < high:
                    raise StudyError(f"{where}: low must be below high, got low = {low}, high = {high}")
                _integer(f"{where}.count", p.count, 1)
        for k, r in enumerate(self.routings):
            if not isinstance(r, dict) or not ({"strategy", "split"} == set(r) or {"name", "cables"} == set(r)):
                raise StudyError(f"routings[{k}]: give strategy and split, or name and cables; got {r!r}")
        settings = {**DEFAULT_SETTINGS, **self.settings}
        _check_settings(settings)
        object.__setattr__(self, "settings", settings)

    def base(self) -> Robot | SpatialRobot:
        """The base robot: a :class:`xjoint.Robot`, or a :class:`xjoint.SpatialRobot` (:func:`is_spatial`)."""
        if is_spatial(self.robot):
            return SpatialRobot.from_toml(self.robot) if os.path.exists(self.robot) else SpatialRobot.preset(self.robot)
        if os.path.exists(self.robot):
            return Robot.from_toml(self.robot)
        return Robot.preset(self.robot)

    def base_toml(self) -> str:
        return self.base().to_toml()

    def designs(self) -> list[dict[str, Any]]:
        """The parameter values of every design, in a fixed order."""
        n_joints = self.base().n_joints
        if self.sampling == "grid":
            grids: list[list[float]] = []
            for p in self.parameters:
                if p.values is not None:
                    grids.append([float(v) for v in p.values])
                else:
                    assert p.low is not None and p.high is not None  # checked in __post_init__
                    grids.append(np.linspace(p.low, p.high, p.count).tolist())
            points = [list(c) for c in itertools.product(*grids)]
        else:
            from scipy.stats import qmc

            if any(p.low is None or p.high is None for p in self.parameters):
                raise StudyError("parameters: Latin hypercube and Sobol sampling need low and high for every parameter")
            d = len(self.parameters)
            sampler = qmc.LatinHypercube(d=d, seed=self.seed) if self.sampling == "lhs" else qmc.Sobol(d=d, seed=self.seed)
            unit = sampler.random(self.samples)
            lows = [float(p.low) for p in self.parameters]  # type: ignore[arg-type]
            highs = [float(p.high) for p in self.parameters]  # type: ignore[arg-type]
            points = qmc.scale(unit, lows, highs).tolist()
        def design(point: Sequence[float], n: int) -> dict[str, Any]:
            return {p.name: ([float(v)] * n if p.per_joint else float(v)) for p, v in zip(self.parameters, point)}

        if not self.routings:
            return [design(point, n_joints) for point in points]
        # a generated routing sets the number of joints: per-joint values follow it
        return [{"routing": dict(r), **design(point, sum(r["split"]) if "split" in r else n_joints)}
                for r in self.routings for point in points]


def generated_routings(strategies: Sequence[str], n_joints: int, groups: int, min_size: int = 1,
                       splits: Sequence[Sequence[int]] | None = None) -> list[dict[str, Any]]:
    """Every strategy with every split of ``n_joints`` joints into ``groups`` metamodules of at
    least ``min_size`` joints (or with the ``splits`` given), as :attr:`Study.routings`.

    >>> [(r["strategy"], r["split"]) for r in generated_routings(["hybrid"], 3, 2)]
    [('hybrid', [1, 2]), ('hybrid', [2, 1])]
    """
    from .robot import metamodule_splits, routing_strategies

    known = routing_strategies()
    for k, name in enumerate(strategies):
        if name not in known:
            raise StudyError(f"routing.strategies[{k}]: unknown {name!r}; known: {', '.join(known)}")
    chosen = [list(map(int, sp)) for sp in splits] if splits is not None else metamodule_splits(n_joints, groups, min_size)
    return [{"strategy": str(name), "split": split} for name in strategies for split in chosen]


def _base_robot(base: Robot | SpatialRobot | str) -> Robot | SpatialRobot:
    """The base robot of a study: a :class:`Robot` or :class:`SpatialRobot` as it is (it pickles
    to the workers without TOML text); TOML text, the former form, is parsed (deprecated)."""
    if isinstance(base, (Robot, SpatialRobot)):
        return base
    warn_renamed("the base robot as TOML text", "the Robot itself (Study.base())", stacklevel=4)
    return Robot.from_toml_string(base)


def build_design(base: Robot | SpatialRobot | str, changes: dict[str, Any]) -> Robot | SpatialRobot:
    """The robot of a design: the base with its routing (if any) and the other changes
    (:meth:`xjoint.Robot.replace`; a spatial robot's: :func:`spatial_design`), validated once."""
    robot = _base_robot(base)
    if isinstance(robot, SpatialRobot):
        return spatial_design(robot, changes)
    params = dict(changes)
    routing = params.pop("routing", None)
    if routing is None:
        return robot.replace(**params) if params else robot
    if "strategy" in routing:  # the routing and the other changes validated together (the joint count may change)
        return robot.with_routing(routing["strategy"], routing["split"], **params)
    return robot.with_cables(routing["cables"], **params)


def _built(base: Robot | SpatialRobot, changes: dict[str, Any]) -> tuple[Robot | SpatialRobot | None, str, str | None]:
    """The design's robot (None if invalid), the description it is keyed by (the robot's, or for
    an invalid design what was asked and why it failed) and the error of an invalid design."""
    try:
        robot = build_design(base, changes)
    except Exception as e:  # an invalid design: keyed by what was asked
        return None, f"invalid: {json.dumps(changes, sort_keys=True)}: {e}", f"{type(e).__name__}: {e}"
    return robot, robot.to_toml(), None


def _key(description: str, metrics: Sequence[str], settings: dict[str, Any]) -> str:
    if not any(m in SPATIAL_METRICS for m in metrics):  # a planar study's keys as before the spatial settings
        settings = {k: v for k, v in settings.items() if k not in _SPATIAL_SETTINGS}
    if "strike_time" not in metrics:  # the same keys as before that metric existed
        settings = {k: v for k, v in settings.items() if k != "strike_grid"}
    text = description + json.dumps({"metrics": list(metrics), "settings": settings}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def design_key(base: Robot | SpatialRobot | str, changes: dict[str, Any], metrics: Sequence[str],
               settings: dict[str, Any]) -> str:
    """The hash a design is stored under: its robot description (after the changes, validated)
    and the metric settings; an invalid design is keyed by its changes."""
    return _key(_built(_base_robot(base), changes)[1], metrics, settings)


def evaluate_design(base: Robot | SpatialRobot | str, changes: dict[str, Any], metrics: Sequence[str], settings: dict[str, Any],
                    chunks: int = 1) -> dict[str, Any]:
    """One design, as a row: its key, parameters (JSON), each metric, the error (None when
    every metric was computed; else the messages, each naming its metric, of the metrics left
    None) and the seconds it took. Runs on a worker; never raises for a bad design: an invalid
    design has every metric None, a metric that fails (no equilibrium, a motion that stopped)
    leaves the others computed. ``chunks`` > 1: each map of the design is cut into that many
    pieces along its first axis, run as tasks of the cluster when this runs inside one (the
    values do not depend on it)."""
    start = time.perf_counter()
    robot, description, invalid = _built(_base_robot(base), changes)  # built once, for the key and the metrics
    row: dict[str, Any] = {"design": _key(description, metrics, settings), "parameters": json.dumps(changes),
                           "error": None}
    for m in metrics:
        row[m] = None
    errors: list[str] = []
    if robot is None:
        errors.append(f"design: {invalid}")
    else:
        context: dict[str, Any] = {"chunks": int(chunks)}
        for m in metrics:
            try:
                value = METRICS[m](robot, settings, context)
                row[m] = None if value is None or not np.isfinite(value) else float(value)
            except Exception as e:
                errors.append(f"{m}: {type(e).__name__}: {e}")
    row["error"] = "; ".join(errors) if errors else None
    row["seconds"] = time.perf_counter() - start
    return row


def _columns(metrics: Sequence[str]) -> list[str]:
    return ["design", "parameters", *metrics, "error", "seconds"]


def read_results(output: str) -> list[dict[str, Any]]:
    """The rows stored in a study's Parquet dataset (empty if there is none), as written: per
    design its ``design`` key, its ``parameters`` (the changes of the base robot, JSON text),
    every metric (None where it failed), the ``error`` (None, or the failed metrics' messages)
    and the ``seconds`` it took. :func:`results_table` gives the same rows with one column per
    parameter."""
    import pyarrow.parquet as pq

    if not os.path.isdir(output) or not any(f.endswith(".parquet") for f in os.listdir(output)):
        return []
    return pq.read_table(output).to_pylist()


def _flat_parameters(changes: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """{"k_left": [200.0, 300.0], "routing": {"name": "hybrid"}} -> {"k_left[0]": 200.0,
    "k_left[1]": 300.0, "routing.name": "hybrid"}."""
    flat: dict[str, Any] = {}
    for key, value in changes.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(_flat_parameters(value, name + "."))
        elif isinstance(value, list) and all(isinstance(v, int | float | str | bool) for v in value):
            flat.update({f"{name}[{i}]": v for i, v in enumerate(value)})
        elif isinstance(value, list):
            flat[name] = json.dumps(value)
        else:
            flat[name] = value
    return flat


def results_table(output: str) -> Any:
    """A study's results as a flat ``pyarrow.Table`` (``.to_pandas()`` for a DataFrame): one row
    per design, the columns ``design``, one per parameter (a per-joint parameter one per joint,
    ``k_left[0]``, ``k_left[1]``, ...; a table's fields ``name.field``), every metric, ``error``
    and ``seconds``. A parameter a design does not change is null in its row."""
    import pyarrow as pa

    rows = read_results(output)
    flat = [{"design": r["design"], **_flat_parameters(json.loads(r["parameters"] or "{}")),
             **{k: v for k, v in r.items() if k not in ("design", "parameters")}} for r in rows]
    if not flat:
        return pa.table({})
    names = list(dict.fromkeys(k for row in flat for k in row))
    return pa.Table.from_pylist([{k: row.get(k) for k in names} for row in flat])


def _write_part(output: str, rows: list[dict[str, Any]], metrics: Sequence[str]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    fields = [pa.field("design", pa.string()), pa.field("parameters", pa.string())]
    fields += [pa.field(m, pa.float64()) for m in metrics]
    fields += [pa.field("error", pa.string()), pa.field("seconds", pa.float64())]
    table = pa.Table.from_pylist([{c: r.get(c) for c in _columns(metrics)} for r in rows], schema=pa.schema(fields))
    name = f"part-{time.time_ns()}-{os.getpid()}.parquet"
    pq.write_table(table, os.path.join(output, name + ".tmp"))
    os.replace(os.path.join(output, name + ".tmp"), os.path.join(output, name))  # a part is whole or absent


def evaluate_on_cluster(client: Any, base: Robot | SpatialRobot, todo: dict[str, dict[str, Any]], metrics: Sequence[str],
                        settings: dict[str, Any], output: str, *, on_row: Callable[[str, dict[str, Any]], None],
                        chunks: int = 1, batch: int = 8) -> None:
    """Evaluates the designs of ``todo`` (key -> changes of ``base``) on the cluster of ``client``
    and streams their rows into the Parquet dataset ``output`` in parts of ``batch`` rows,
    calling ``on_row(key, row)`` as each design finishes. A design lost with a worker runs again
    (three times at most). However the loop ends (the last design, Ctrl-C, a SIGTERM turned into
    an exception, a lost scheduler, an error), every row that came is on disk before it returns
    or the exception goes on, so a run on the same output resumes with the designs not stored."""
    from distributed import as_completed

    if not todo:
        return
    futures = {client.submit(evaluate_design, base, changes, metrics, settings, chunks, key=f"design-{key}",
                             pure=False): key for key, changes in todo.items()}
    retries = dict.fromkeys(todo, 0)
    pending: list[dict[str, Any]] = []
    try:
        queue = as_completed(futures, with_results=True, raise_errors=False)
        for future, row in queue:
            key = futures.pop(future)
            if not isinstance(row, dict):
                # the task or its result was lost (a worker died while holding it): run it again
                retries[key] += 1
                if retries[key] > 3:
                    raise StudyError(f"design {key}: lost 3 times on the cluster: {row!r}")
                again = client.submit(evaluate_design, base, todo[key], metrics, settings, chunks,
                                      key=f"design-{key}-{retries[key]}", pure=False)
                futures[again] = key
                queue.add(again)
                continue
            pending.append(row)
            if len(pending) >= batch:
                _write_part(output, pending, metrics)
                pending = []
            on_row(key, row)
    finally:
        if pending:
            _write_part(output, pending, metrics)


@dataclass(frozen=True)
class StudyRun:
    """What :func:`run` did: the rows of the study (stored and new) and the number of designs
    it evaluated in this run."""

    rows: list[dict[str, Any]]
    evaluated: int
    dashboard: str | None


@contextlib.contextmanager
def _workers_ignore_ctrl_c() -> Iterator[None]:
    """The worker processes started inside ignore SIGINT: Ctrl-C in a terminal reaches every
    process of the group, and it is this process that stops the study (keeping its rows) and
    then closes the cluster, instead of each worker dying with a traceback of its own. (An
    ignored signal stays ignored in a child process, and Python then installs no handler.)"""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _quiet_logging() -> Iterator[None]:
    """No log records while inside (distributed sets levels per logger, asyncio logs lost tasks)."""
    import logging

    previous = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        yield
    finally:
        logging.disable(previous)


#: How long a client waits for an existing scheduler [s] before saying it cannot reach it.
SCHEDULER_TIMEOUT = 10


@contextlib.contextmanager
def dask_client(scheduler: str | None, workers: int | None) -> Iterator[Any]:
    """A Dask client of the cluster at ``scheduler`` ("tcp://host:8786"), else of a new
    :class:`distributed.LocalCluster` of ``workers`` worker processes (default one per core) of
    one thread each; closed (and the local cluster with it) on leaving."""
    from distributed import Client, LocalCluster

    if workers is not None:
        _integer("workers", workers, 1)
    cluster = None
    if scheduler is None:
        with _workers_ignore_ctrl_c():
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
        client = Client(cluster)
    else:
        if workers is not None:
            raise StudyError("workers: give workers for a local cluster, or the scheduler of an existing one, not both")
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as e:
            raise StudyError(f"scheduler: cannot reach {scheduler!r} within {SCHEDULER_TIMEOUT} s "
                             f"({type(e).__name__}: {e})") from None
    stopped = False
    try:
        yield client
    except BaseException:
        stopped = True
        raise
    finally:
        # after a stop (Ctrl-C, SIGTERM, an error), closing logs the connections it cuts, with
        # tracebacks that say nothing to the user: quiet while it closes
        quiet = contextlib.ExitStack()
        if stopped:
            quiet.enter_context(_quiet_logging())
        with quiet:
            client.close()
            if cluster is not None:
                cluster.close()


def run(study: Study, output: str, *, scheduler: str | None = None, workers: int | None = None,
        progress: bool = False, batch: int = 8, chunks: int = 1) -> StudyRun:
    """Runs the study on Dask and streams its rows into the Parquet dataset ``output`` (a
    folder). ``scheduler``: the address of an existing cluster ("tcp://host:8786"); else a
    :class:`distributed.LocalCluster` with ``workers`` worker processes (default one per core)
    of one thread each. Designs already stored in ``output`` are not evaluated again.
    ``chunks`` > 1 splits each design's maps into that many tasks (for studies of few designs
    with large maps: the values are the same)."""
    _integer("chunks", chunks, 1)
    _integer("batch", batch, 1)
    os.makedirs(output, exist_ok=True)
    base = study.base()  # a Robot or SpatialRobot: each task gets it pickled (its validated description, no TOML text)
    metrics, settings = list(study.metrics), dict(study.settings)
    stored = {r["design"] for r in read_results(output)}
    todo: dict[str, dict[str, Any]] = {}
    for changes in study.designs():
        key = design_key(base, changes, metrics, settings)
        if key not in stored:
            todo.setdefault(key, changes)
    with dask_client(scheduler, workers) as client:
        dashboard = client.dashboard_link
        if progress:
            print(f"study {study.name}: {len(todo)} designs to evaluate, {len(stored)} stored; dashboard {dashboard}")
        done = 0

        def show(key: str, row: dict[str, Any]) -> None:
            nonlocal done
            done += 1
            if progress:
                print(f"\r{done}/{len(todo)} designs", end="", flush=True)

        try:
            evaluate_on_cluster(client, base, todo, metrics, settings, output, on_row=show, chunks=chunks, batch=batch)
        except BaseException as stop:  # Ctrl-C, SIGTERM (the CLI turns it into KeyboardInterrupt), a lost scheduler
            if progress:
                print()
            now = len({r["design"] for r in read_results(output)} - stored)
            stop.add_note(f"{len(stored) + now} of {len(stored) + len(todo)} designs are stored in {output} ({now} from this "
                          f"run); the same command again evaluates only the {len(todo) - now} others")
            raise
        if progress:
            print()
    return StudyRun(rows=read_results(output), evaluated=len(todo), dashboard=dashboard)


def _tables(data: dict[str, Any], key: str) -> list[dict[str, Any]]:
    """An array of tables (``[[key]]``), else an error naming the key."""
    items = data.get(key, [])
    if not isinstance(items, list) or not all(isinstance(t, dict) for t in items):
        raise StudyError(f"{key}: expected an array of tables ([[{key}]] blocks), got {items!r}")
    return items


def load(path: str) -> Study:
    """A study from its TOML file (see ``examples/studies/``)."""
    try:
        data = tomllib.loads(read_text_file(path, "study", StudyError))
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise StudyError(f"{path}: {e}") from None
    known = {"name", "robot", "parameters", "metrics", "sampling", "routing", "routings"}
    extra = sorted(set(data) - known)
    if extra:
        raise StudyError(f"{extra[0]}: unknown key; known: {', '.join(sorted(known))}")
    if "robot" not in data:
        raise StudyError("robot: missing: a preset name or a robot file")
    robot = data["robot"]
    if not isinstance(robot, str):
        raise StudyError(f"robot: expected a preset name or a robot file in quotes, got {robot!r}")
    if robot.endswith(".toml") and not os.path.isabs(robot):
        robot = os.path.join(os.path.dirname(os.path.abspath(path)), robot)
    parameters = []
    for k, p in enumerate(_tables(data, "parameters")):
        try:
            parameters.append(Parameter(**p))
        except TypeError as e:
            raise StudyError(f"parameters[{k}]: {e}") from None
    if not isinstance(data.get("metrics", {}), dict):
        raise StudyError(f"metrics: expected a table ([metrics] with names = [...]), got {data['metrics']!r}")
    metrics = dict(data.get("metrics", {}))
    names = metrics.pop("names", None)
    if not names:
        raise StudyError("metrics.names: give the metrics to compute")
    routings = [dict(r) for r in _tables(data, "routings")]
    if "routing" in data:
        if not isinstance(data["routing"], dict):
            raise StudyError(f"routing: expected a table ([routing]), got {data['routing']!r}")
        spec = dict(data["routing"])
        extra = sorted(set(spec) - {"strategies", "groups", "min_size", "joints", "splits"})
        if extra:
            raise StudyError(f"routing.{extra[0]}: unknown key; known: strategies, groups, min_size, joints, splits")
        if "strategies" not in spec or ("groups" not in spec and "splits" not in spec):
            raise StudyError("routing: give strategies, and groups (with min_size, joints) or splits")
        joints = spec.get("joints", Study(robot=robot, parameters=[], metrics=["rest_pose_max_deg"]).base().n_joints)
        for n in (joints if isinstance(joints, list) else [joints]):  # one count, or several
            routings += generated_routings(spec["strategies"], _integer("routing.joints", n, 1),
                                           _integer("routing.groups", spec.get("groups", 1), 1),
                                           _integer("routing.min_size", spec.get("min_size", 1), 1), spec.get("splits"))
    if not isinstance(data.get("sampling", {}), dict):
        raise StudyError(f"sampling: expected a table ([sampling]), got {data['sampling']!r}")
    sampling = dict(data.get("sampling", {}))
    extra = sorted(set(sampling) - {"method", "samples", "seed"})
    if extra:
        raise StudyError(f"sampling.{extra[0]}: unknown key")
    return Study(robot=robot, parameters=parameters, metrics=names, settings=metrics,
                 sampling=sampling.get("method", "grid"), samples=sampling.get("samples", 16),
                 seed=sampling.get("seed", 0), name=str(data.get("name", os.path.splitext(os.path.basename(path))[0])),
                 routings=routings)


def pareto_front(rows: Iterable[dict[str, Any]], objectives: dict[str, str]) -> list[dict[str, Any]]:
    """The rows no other row dominates for ``objectives`` ({metric: "max" or "min"}); rows
    missing one of these metrics are left out."""
    ok = [r for r in rows if all(r.get(m) is not None for m in objectives)]
    sign = {m: (1.0 if d == "max" else -1.0) for m, d in objectives.items()}

    def dominates(a: dict[str, Any], b: dict[str, Any]) -> bool:
        better = [sign[m] * a[m] >= sign[m] * b[m] for m in objectives]
        strictly = [sign[m] * a[m] > sign[m] * b[m] for m in objectives]
        return all(better) and any(strictly)

    return [r for r in ok if not any(dominates(o, r) for o in ok)]


__all__ = ["StudyError", "Parameter", "Study", "StudyRun", "METRICS", "SPATIAL_METRICS", "SPATIAL_PARAMETERS",
           "DEFAULT_SETTINGS", "design_key", "evaluate_design", "is_spatial", "spatial_design",
           "build_design", "generated_routings", "motion_reference", "dask_client",
           "run", "read_results", "results_table", "load", "pareto_front"]

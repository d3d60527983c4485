"""Simulation scenarios as TOML files (``examples/*.toml``): robot and start pose,
controller (``kind``: one of :data:`xjoint.control.CONTROLLERS`) and gains, trajectory,
environment (wall, user force, user's hand), plant, sensors, duration, and optional
variants (overrides, one run each). :func:`load` / :func:`loads` parse and check a file
(:class:`ScenarioError` names the field), :meth:`Scenario.run` simulates every variant.
A spatial robot's scenario (:attr:`Scenario.spatial`: a spatial preset or a robot file with a
``[spatial]`` table; ``examples/spatial-*.toml``) runs with :meth:`Scenario.run_spatial`
(:func:`xjoint.simulate_spatial`, one :class:`SpatialScenarioRun` per variant).

>>> import xjoint.scenario as sc
>>> s = sc.loads('''
... name = "demo"
... [robot]
... preset = "2j2c"
... [controller]
... kind = "pctc"
... outputs = "x"
... [trajectory]
... moves = [{to_pose_deg = [20.0, 20.0], duration = 1.0}]
... [simulation]
... duration = 1.2
... ''')
>>> run = s.run()[0]
>>> run.result.stopped is None
True
"""

from __future__ import annotations

import copy
import math
import os
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _native, control, trajectory
from .errors import PythonLayerError, XjointError, read_text_file
from .robot import Robot
from .sim import Hand, JointStop, PlantOptions, SensorOptions, SimResult, Wall, simulate
from .spatial import SPATIAL_OUTPUTS, SpatialController, SpatialRobot, SpatialRun, simulate_spatial, spatial_presets


class ScenarioError(PythonLayerError):
    """A scenario file that cannot be used; the message names the field (an
    :class:`xjoint.XjointError`, so a ``ValueError``)."""


_SECTIONS = {"name", "description", "source", "robot", "controller", "trajectory", "environment", "plant", "sensors",
             "simulation", "output", "variants", "paper"}
#: former names of controller kinds, refused with the name to use
#: The plants a scenario can run on (``[plant] engine``).
ENGINES = ("xjoint", "mujoco")


def _check_mujoco_plant(origin: str, kw: dict[str, Any]) -> None:
    """What the MuJoCo plant does not model is refused by name (it has rigid cables, ideal
    sensors and MuJoCo's own contact with the wall)."""
    plant, sensors = kw["plant"], kw["sensors"]
    unsupported = [
        ("plant.cables", plant.cables != "rigid", f"'{plant.cables}' (the MuJoCo plant has rigid cables)"),
        ("plant.motor_friction", plant.motor_friction, "true (not modelled on the MuJoCo plant)"),
        ("plant.joint_stops", bool(plant.joint_stops), "given (not modelled on the MuJoCo plant)"),
        ("sensors", sensors != SensorOptions(), "not exact (the MuJoCo plant has ideal sensors)"),
        ("environment.user_force", "user_force" in kw, "given (not on the MuJoCo plant)"),
        ("environment.hand", "hand" in kw, "given (not on the MuJoCo plant)"),
        ("simulation.max_saturated_time", "max_saturated_time" in kw, "given (not on the MuJoCo plant)"),
    ]
    for field_name, bad, why in unsupported:
        if bad:
            raise ScenarioError(f"{origin}: {field_name}: {why}; with plant.engine = 'mujoco'")


def _finite_number(v: int | float) -> bool:
    """Finite as a float (an integer of any size from TOML too: beyond 1e308 it is not)."""
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


_RENAMED_KINDS = {"ctc": "task-ctc", "supervisor": "contact-supervisor"}


def _check_integers(value: Any, path: str, origin: str) -> None:
    """Whole numbers the core's TOML values hold (64 bits), else an error naming the field
    (TOML's integers are 64-bit; Python's reader takes any size)."""
    if isinstance(value, dict):
        for k, v in value.items():
            _check_integers(v, f"{path}.{k}", origin)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_integers(v, f"{path}[{i}]", origin)
    elif isinstance(value, int) and not isinstance(value, bool) and not -(2**63) <= value < 2**63:
        raise ScenarioError(f"{origin}: {path}: {value} is beyond the 64-bit integers of TOML", field=path,
                            reason=f"{value} is beyond the 64-bit integers of TOML")


class _Table:
    """Reads one TOML table, naming the field in every error, rejecting unknown keys."""

    def __init__(self, data: Any, path: str, origin: str):
        if not isinstance(data, dict):
            raise ScenarioError(f"{origin}: {path}: expected a table, got {type(data).__name__}")
        self.data, self.path, self.origin = data, path, origin
        self.used: set[str] = set()

    def _name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, reason: str) -> ScenarioError:
        return ScenarioError(f"{self.origin}: {self._name(key)}: {reason}", field=self._name(key), reason=reason)

    def has(self, key: str) -> bool:
        return key in self.data

    def get(self, key: str, default: Any = None) -> Any:
        self.used.add(key)
        return self.data.get(key, default)

    def number(self, key: str, default: float | None = None, *, positive: bool = False,
               non_negative: bool = False) -> float:
        v = self.get(key, default)
        if v is None:
            raise self.fail(key, "is required")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not _finite_number(v):
            raise self.fail(key, f"must be a finite number, got {v!r}")
        if positive and v <= 0:
            raise self.fail(key, f"must be > 0, got {v}")
        if non_negative and v < 0:
            raise self.fail(key, f"must be >= 0, got {v}")
        return float(v)

    def opt_number(self, key: str, **kw: Any) -> float | None:
        return None if self.get(key) is None else self.number(key, **kw)

    def vector(self, key: str, length: int | None = None, default: Any = None) -> list[float]:
        v = self.get(key, default)
        if v is None:
            raise self.fail(key, "is required")
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            v = [v]
        if not isinstance(v, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            raise self.fail(key, f"must be a list of numbers, got {v!r}")
        if length is not None and len(v) != length:
            raise self.fail(key, f"needs {length} values, got {len(v)}")
        if not all(_finite_number(x) for x in v):
            raise self.fail(key, f"must be finite numbers, got {v!r}")
        return [float(x) for x in v]

    def string(self, key: str, default: str | None = None, choices: Any = None) -> str:
        v = self.get(key, default)
        if not isinstance(v, str):
            raise self.fail(key, f"must be a string, got {v!r}" if v is not None else "is required")
        if choices is not None and v not in choices:
            raise self.fail(key, f"must be one of {sorted(choices)}, got {v!r}")
        return v

    def boolean(self, key: str, default: bool) -> bool:
        v = self.get(key, default)
        if not isinstance(v, bool):
            raise self.fail(key, f"must be true or false, got {v!r}")
        return v

    def table(self, key: str) -> _Table:
        return _Table(self.get(key, {}), self._name(key), self.origin)

    def done(self) -> None:
        extra = sorted(set(self.data) - self.used)
        if extra:
            raise self.fail(extra[0], "unknown key")


@dataclass
class Run:
    """One run of a scenario (a variant)."""

    label: str
    robot: Robot
    controller: Any
    reference: trajectory.Trajectory
    result: SimResult
    settings: dict[str, Any] = field(default_factory=dict)


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _degrees(t: _Table, key: str, length: int | None = None) -> list[float] | None:
    """`key` in radians or `key_deg` in degrees (not both)."""
    if t.has(key) and t.has(key + "_deg"):
        raise t.fail(key, f"give {key} or {key}_deg, not both")
    if t.has(key):
        return t.vector(key, length)
    if t.has(key + "_deg"):
        return np.radians(t.vector(key + "_deg", length)).tolist()
    return None


@dataclass
class Scenario:
    """A parsed scenario; :meth:`run` simulates every variant."""

    data: dict[str, Any]
    origin: str = "<string>"
    base_dir: str = "."

    @property
    def name(self) -> str:
        return str(self.data.get("name", os.path.splitext(os.path.basename(self.origin))[0]))

    @property
    def description(self) -> str:
        return str(self.data.get("description", ""))

    @property
    def output(self) -> dict[str, Any]:
        return dict(self.data.get("output", {}))

    @property
    def paper(self) -> dict[str, Any]:
        return dict(self.data.get("paper", {}))

    @property
    def spatial(self) -> bool:
        """Whether the robot is spatial (a spatial preset, or a robot file with a ``[spatial]``
        table): :meth:`run_spatial` runs it."""
        robot = self.data.get("robot")
        return isinstance(robot, dict) and self._spatial_robot(_Table(robot, "robot", self.origin)) is not None

    def variants(self) -> list[tuple[str, dict[str, Any]]]:
        base = {k: v for k, v in self.data.items() if k != "variants"}
        var = self.data.get("variants")
        if var is None:
            return [(self.name, base)]
        if not isinstance(var, list) or not var:
            raise ScenarioError(f"{self.origin}: variants: must be a non-empty array of tables")
        out = []
        for i, v in enumerate(var):
            if not isinstance(v, dict):
                raise ScenarioError(f"{self.origin}: variants[{i}]: must be a table")
            v = dict(v)
            label = v.pop("label", f"variant {i}")
            bad = sorted(set(v) - _SECTIONS)
            if bad:
                raise ScenarioError(f"{self.origin}: variants[{i}].{bad[0]}: unknown key")
            out.append((str(label), _merge(base, v)))
        return out

    def build(self, data: dict[str, Any]) -> tuple[Any, Any, trajectory.Trajectory, dict[str, Any]]:
        """Robot, controller, reference and the keyword arguments of :func:`xjoint.simulate`;
        for a spatial robot (:attr:`spatial`), a :class:`xjoint.SpatialRobot`, a
        :class:`xjoint.SpatialController` and those of :func:`xjoint.simulate_spatial`."""
        top = _Table(data, "", self.origin)
        bad = sorted(set(data) - _SECTIONS)
        if bad:
            raise top.fail(bad[0], "unknown key")
        for key in ("name", "description", "source", "output", "paper"):
            top.get(key)
        # the plant's robot ([robot]: preset or file, with its changes of Robot.replaceable()
        # parameters, e.g. the pulleys' capstan_mu) and the controller's own model of it
        # ([controller.model]; seed 003 Table 3: no pulleys), which its sensors estimate with too
        # (simulate's default): read by the core's scenario reader, the one of the C ABI
        rt = top.table("robot")
        ct = top.table("controller")
        spatial_robot = self._spatial_robot(rt)
        if spatial_robot is not None:  # a spatial robot: its own controller, trajectory and plant
            return self._build_spatial(top, rt, ct, spatial_robot)
        if isinstance(ct.get("kind"), str) and ct.get("kind") in _RENAMED_KINDS:
            old = ct.get("kind")
            raise ct.fail("kind", f"'{old}' is now called '{_RENAMED_KINDS[old]}': write kind = \"{_RENAMED_KINDS[old]}\"")
        kind = ct.string("kind", choices=control.CONTROLLERS)
        _check_integers(rt.data, "robot", self.origin)
        _check_integers(ct.data, "controller", self.origin)
        try:
            native_robot, native_model = _native.scenario_robots({"robot": rt.data, "controller": ct.data}, self.base_dir)
        except XjointError as e:
            field = getattr(e, "field", "robot")
            raise ScenarioError(f"{self.origin}: {field}: {getattr(e, 'reason', str(e))}", field=field,
                                reason=getattr(e, "reason", str(e))) from None
        robot, model_robot = Robot(native_robot), Robot(native_model)
        for key in ("preset", "file", "changes"):
            rt.get(key)
        n = robot.n_joints
        alpha0 = _degrees(rt, "alpha0", n)
        start_f_min = rt.number("start_f_min", 10.0, non_negative=True)
        if rt.get("start") == "rest":
            if alpha0 is not None:
                raise rt.fail("start", "give alpha0 or start, not both")
            alpha0 = robot.rest_pose().tolist()
        elif rt.has("start"):
            if alpha0 is not None:
                raise rt.fail("start", "give alpha0 or start, not both")
            st = rt.table("start")
            targets = {k: st.number(k) for k in list(st.data)}
            st.done()
            try:
                start = robot.equilibrium(targets, f_min=start_f_min)
            except Exception as e:
                raise rt.fail("start", f"no equilibrium: {e}") from None
            if start.over_f_max is not None:
                over = start.over_f_max
                raise rt.fail("start", f"the equilibrium needs {over.tension:.1f} N on cable {robot.cables[over.cable].name}, "
                                       f"above the robot's f_max = {over.f_max:.1f} N")
            alpha0 = start.alpha.tolist()
        if alpha0 is None:
            alpha0 = [0.0] * n
        rt.done()
        # controller
        joint_space = kind == "joint-ctc"
        ct.get("model")
        # the rest of the table goes to the core's parser (xjoint::ControllerConfig), which
        # checks every key and holds the defaults
        settings = {key: ct.get(key) for key in ct.data if key not in ("kind", "model")}
        ct.done()
        try:
            ctrl = control.CONTROLLERS[kind](model_robot, **settings)
        except Exception as e:
            field = getattr(e, "field", "controller.kind")
            raise ct.fail(field.removeprefix("controller."), getattr(e, "reason", str(e))) from None
        outputs = "" if joint_space else ctrl.outputs
        reference = self._trajectory(top.table("trajectory"), robot, alpha0, outputs, joint_space)
        sim_kw = self._environment(top.table("environment"), robot, alpha0)
        sim_kw["plant"] = self._plant(top.table("plant"), robot)
        sim_kw["sensors"] = self._sensors(top.table("sensors"))
        st = top.table("simulation")
        sim_kw["duration"] = st.number("duration", reference.duration + 0.5, positive=True)
        sim_kw["control_period"] = st.number("control_period", 1e-3, positive=True)
        substeps = st.get("substeps", 10)
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise st.fail("substeps", f"must be an integer >= 1, got {substeps!r}")
        sim_kw["substeps"] = substeps
        sim_kw["integrator"] = st.string("integrator", "rk4", choices=("rk4", "semi-implicit-euler"))
        if st.has("max_saturated_time"):
            sim_kw["max_saturated_time"] = st.number("max_saturated_time", positive=True)
        st.done()
        sim_kw["alpha0"] = alpha0
        top.done()
        if self.engine(data) == "mujoco":
            _check_mujoco_plant(self.origin, sim_kw)
        return robot, ctrl, reference, sim_kw

    def engine(self, data: dict[str, Any]) -> str:
        """The plant's engine of a variant's data: "xjoint" (the core's plant) or "mujoco"
        (:func:`xjoint.mujoco.simulate`: MuJoCo's model of the robot, its contacts with the wall)."""
        plant = data.get("plant", {})
        return str(plant.get("engine", "xjoint")) if isinstance(plant, dict) else "xjoint"

    def _trajectory(self, t: _Table, robot: Robot, alpha0: list[float], outputs: str,
                    joint_space: bool) -> trajectory.Trajectory:
        def coords(alpha: list[float]) -> list[float]:
            if joint_space:
                return list(alpha)
            ee = robot.end_effector(np.asarray(alpha))
            return [float(ee["xyg".index(c)]) for c in outputs]

        dim = robot.n_joints if joint_space else len(outputs)
        start = _degrees(t, "start", dim)
        return self._moves(t, coords(alpha0) if start is None else start, robot.n_joints,
                           lambda pose, _table, _key: coords(pose), lambda table, key: _degrees(table, key, dim),
                           "to, to_deg, to_pose, to_pose_deg")

    def _moves(self, t: _Table, start: list[float], pose_size: int,
               coords: Callable[[list[float], _Table, str], list[float]],
               values: Callable[[_Table, str], list[float] | None], keys: str) -> trajectory.Trajectory:
        """The reference from ``start`` through the ``moves`` of ``t`` (planar and spatial
        scenarios alike): to values of the coordinates (``to``, read by ``values``), to a pose
        (``to_pose``, ``pose_size`` angles, turned into coordinates by ``coords``), pauses."""
        tr = trajectory.Trajectory(start)
        moves = t.get("moves", [])
        if not isinstance(moves, list):
            raise t.fail("moves", "must be an array of tables")
        for i, m in enumerate(moves):
            mt = _Table(m, f"{t.path}.moves[{i}]", self.origin)
            if mt.has("pause"):
                tr = tr.pause(mt.number("pause", positive=True))
                mt.done()
                continue
            pose = _degrees(mt, "to_pose", pose_size)
            target = values(mt, "to")
            if (pose is None) == (target is None):
                raise mt.fail("to", f"give one of {keys} (or pause)")
            if pose is not None:
                target = coords(pose, mt, "to_pose")
            assert target is not None
            profile = mt.string("profile", "cycloidal", choices={"cycloidal", "quintic"})
            tr = tr.then(target, mt.number("duration", positive=True), profile)
            mt.done()
        t.done()
        return tr

    def _environment(self, e: _Table, robot: Robot, alpha0: list[float]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        if e.has("wall"):
            w = e.table("wall")
            out["wall"] = Wall(position=w.number("position"), normal_sign=w.number("normal_sign", 1.0),
                               stiffness=w.number("stiffness", 1e5, non_negative=True),
                               damping=w.number("damping", 100.0, non_negative=True),
                               friction=w.number("friction", 0.0, non_negative=True))
            if out["wall"].normal_sign not in (1.0, -1.0):
                raise w.fail("normal_sign", f"must be +1 or -1, got {out['wall'].normal_sign}")
            w.done()
        if e.has("user_force"):
            out["user_force"] = e.vector("user_force", 2)
        if e.has("hand"):
            h = e.table("hand")
            path = self._trajectory(h.table("path"), robot, alpha0, "xy", False)
            out["hand"] = Hand(path=path, stiffness=h.number("stiffness", non_negative=True),
                               damping=h.number("damping", 0.0, non_negative=True))
            h.done()
        e.done()
        return out

    def _plant(self, p: _Table, robot: Robot | SpatialRobot) -> PlantOptions:
        stops = []
        raw = p.get("joint_stops", [])
        if not isinstance(raw, list):
            raise p.fail("joint_stops", "must be an array of tables")
        for i, s in enumerate(raw):
            st = _Table(s, f"{p.path}.joint_stops[{i}]", self.origin)
            joint = st.get("joint")
            if isinstance(joint, bool) or not isinstance(joint, int) or not 1 <= joint <= robot.n_joints:
                raise st.fail("joint", f"must be a joint number 1..{robot.n_joints} (as in the papers), got {joint!r}")
            lo = _degrees(st, "lower", 1)
            hi = _degrees(st, "upper", 1)
            stops.append(JointStop(joint=joint - 1, lower=-np.inf if lo is None else lo[0],
                                   upper=np.inf if hi is None else hi[0],
                                   stiffness=st.number("stiffness", 100.0, positive=True),
                                   damping=st.number("damping", 1.0, non_negative=True)))
            st.done()

        def vec(key: str) -> tuple[float, ...] | None:
            return tuple(p.vector(key, robot.n_cables)) if p.has(key) else None

        p.string("engine", "xjoint", choices=ENGINES)  # read by Scenario.engine; checked with the others in build
        f_max = p.get("f_max", "robot")
        if f_max == "robot":  # the actuators' limit of the robot description, if it has one
            f_max = robot.parameters().planar.f_max if isinstance(robot, SpatialRobot) else robot.parameters().f_max
        elif f_max is not None:
            f_max = p.number("f_max", positive=True)
        opts = PlantOptions(cables=p.string("cables", "rigid", choices={"rigid", "elastic", "elastic-constant"}),
                            k=vec("k"), lambda_=vec("lambda"), c_a=vec("c_a"),
                            motor_friction=p.boolean("motor_friction", False), f_max=f_max,
                            joint_stops=tuple(stops))
        p.done()
        return opts

    def _sensors(self, s: _Table) -> SensorOptions:
        def res(key: str) -> float:
            if s.has(key + "_bits"):
                bits = s.number(key + "_bits", positive=True)
                return float(2 * np.pi / 2**bits)
            return s.number(key, 0.0, non_negative=True)

        seed = s.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise s.fail("seed", f"must be an integer >= 0, got {seed!r}")
        opts = SensorOptions(joints=s.string("joints", "exact", choices={"exact", "encoders", "motor-encoders"}),
                             joint_resolution=res("joint_resolution"), motor_resolution=res("motor_resolution"),
                             velocity_filter_hz=s.opt_number("velocity_filter_hz", positive=True),
                             force_noise=s.number("force_noise", 0.0, non_negative=True),
                             force_filter_hz=s.opt_number("force_filter_hz", positive=True),
                             estimator_elastic=s.boolean("estimator_elastic", False),
                             estimator_stiffness_at_tension=s.boolean("estimator_stiffness_at_tension", False),
                             seed=seed)
        s.done()
        return opts

    # --- spatial robots: a spatial preset or a robot file with a [spatial] table ---------------------------------

    def _spatial_robot(self, rt: _Table) -> SpatialRobot | None:
        """The spatial robot of ``[robot]``, or None for a planar one (whose reader names what is wrong)."""
        preset, file = rt.data.get("preset"), rt.data.get("file")
        if isinstance(preset, str) and file is None:
            return SpatialRobot.preset(preset) if preset in spatial_presets() else None
        if isinstance(file, str) and preset is None:
            path = os.path.join(self.base_dir, file)
            try:
                text = read_text_file(path, "robot.file", ScenarioError)
                spatial = isinstance(tomllib.loads(text).get("spatial"), dict)
            except (XjointError, tomllib.TOMLDecodeError):
                return None
            if spatial:
                try:
                    return SpatialRobot.from_toml_string(text, origin=path)
                except XjointError as e:
                    raise rt.fail("file", str(e)) from None
        return None

    def _build_spatial(self, top: _Table, rt: _Table, ct: _Table,
                       robot: SpatialRobot) -> tuple[SpatialRobot, SpatialController, trajectory.Trajectory, dict[str, Any]]:
        for key in ("preset", "file"):
            rt.get(key)
        if rt.has("changes"):
            raise rt.fail("changes", "parameter changes are for planar robots; for a spatial robot, edit its file")
        q0 = self._spatial_start(rt, robot)
        rt.done()
        ctrl = self._spatial_controller(ct, robot)
        reference = self._spatial_trajectory(top.table("trajectory"), robot, ctrl, q0)
        environment = top.table("environment")
        for key in environment.data:
            raise environment.fail(key, "not available for spatial robots (their scenario files have no wall, user "
                                        "force or hand yet; xjoint.simulate_spatial takes a SpatialWall)")
        pt = top.table("plant")
        if pt.get("engine", "xjoint") != "xjoint":
            raise pt.fail("engine", "a spatial robot runs on the core's plant (\"xjoint\"); MuJoCo is its reference "
                                    "through xjoint.mujoco, not a scenario plant")
        plant = self._plant(pt, robot)  # joint stops number the X-joints 1..n (the base is not one)
        sensors = self._sensors(top.table("sensors"))
        st = top.table("simulation")
        for key in ("substeps", "integrator", "max_saturated_time"):
            if st.has(key):
                raise st.fail(key, "not available for spatial robots (their plant: RK4 at plant_step, no saturation stop)")
        kw: dict[str, Any] = {
            "q0": q0,
            "duration": st.number("duration", reference.duration + 0.5, positive=True),
            "control_period": st.number("control_period", 1e-3, positive=True),
            "plant_step": st.number("plant_step", 2e-4, positive=True),
            "spin": st.number("spin", 0.0),
            "plant": plant,
            "sensors": sensors,
        }
        if kw["plant_step"] > kw["control_period"]:
            raise st.fail("plant_step", f"must be <= control_period ({kw['control_period']} s), got {kw['plant_step']}")
        if kw["spin"] != 0.0 and not robot.has_base:
            raise st.fail("spin", "this robot has no base joint to turn")
        st.done()
        top.done()
        return robot, ctrl, reference, kw

    def _spatial_start(self, rt: _Table, robot: SpatialRobot) -> list[float]:
        """q0 = (psi, alpha) (alpha without a base): ``alpha0`` and ``psi0``, the ``start`` of
        targets (the equilibrium with minimum total tension), or the rest pose (default)."""
        n, base = robot.n_joints, robot.has_base
        alpha0 = _degrees(rt, "alpha0", n)
        psi = _degrees(rt, "psi0", 1)
        if psi is not None and not base:
            raise rt.fail("psi0", "this robot has no base joint")
        start_f_min = rt.opt_number("start_f_min", non_negative=True)
        start = rt.get("start")
        if start is not None and alpha0 is not None:
            raise rt.fail("start", "give alpha0 or start, not both")
        if isinstance(start, dict):
            st = rt.table("start")
            targets = {k: st.number(k) for k in list(st.data)}
            st.done()
            bad = sorted(set(targets) - set(SPATIAL_OUTPUTS))
            if bad:
                raise st.fail(bad[0], f"not a spatial output (one of {', '.join(SPATIAL_OUTPUTS)})")
            if psi is not None and "psi" in targets:
                raise rt.fail("psi0", "give psi0 or start.psi, not both")
            if psi is not None:
                targets["psi"] = psi[0]
            try:
                eq = robot.equilibrium(targets, f_min=start_f_min)
            except XjointError as e:
                raise rt.fail("start", f"no equilibrium: {e}") from None
            return eq.q.tolist()
        if start is not None and start != "rest":
            raise rt.fail("start", f"must be \"rest\" or a table of targets, got {start!r}")
        if alpha0 is None:
            alpha0 = robot.rest_pose().tolist()
        return ([psi[0] if psi is not None else 0.0] if base else []) + alpha0

    def _spatial_controller(self, ct: _Table, robot: SpatialRobot) -> SpatialController:
        """``[controller]`` of a spatial robot: kind (the law), outputs, omega or kp, kd, ki, f_min, f_max."""
        kind = ct.get("kind")
        if kind not in SPATIAL_KINDS:
            raise ct.fail("kind", f"a spatial robot takes one of {', '.join(SPATIAL_KINDS)}, got {kind!r}")
        outputs = ct.get("outputs", ["x", "y", "z"])
        if not isinstance(outputs, list) or not all(isinstance(o, str) for o in outputs):
            raise ct.fail("outputs", f"must be a list of output names (among {', '.join(SPATIAL_OUTPUTS)}), got {outputs!r}")
        unknown = [o for o in outputs if o not in SPATIAL_OUTPUTS]
        if unknown:
            raise ct.fail("outputs", f"{unknown[0]!r} is not a spatial output (one of {', '.join(SPATIAL_OUTPUTS)})")
        settings: dict[str, Any] = {"omega": ct.number("omega", 10.0, positive=True)}
        for key in ("kp", "kd", "ki"):
            if ct.has(key):
                gains = ct.vector(key)
                if len(gains) not in (1, len(outputs)):
                    raise ct.fail(key, f"one gain, or one per output ({len(outputs)}), got {len(gains)}")
                settings[key] = gains
        settings["f_min"] = ct.opt_number("f_min", non_negative=True)
        settings["f_max"] = ct.opt_number("f_max", positive=True)
        for key in sorted(set(ct.data) - ct.used):
            planar = key == "model" or key in {s["name"] for s in control.controller_settings()}
            raise ct.fail(key, "a setting of the planar controllers, not of spatial ones (they take kind, outputs, "
                               "omega, kp, kd, ki, f_min, f_max)" if planar else "unknown key")
        try:
            return SpatialController(robot, law=kind, outputs=outputs, **settings)
        except XjointError as e:
            field = str(getattr(e, "field", "outputs") or "outputs").removeprefix("controller.")
            raise ct.fail(field if field in ct.data or field in ("outputs", "kind") else "outputs",
                          str(getattr(e, "reason", e))) from None

    def _spatial_trajectory(self, t: _Table, robot: SpatialRobot, ctrl: SpatialController,
                            q0: list[float]) -> trajectory.Trajectory:
        """The reference of the controller's outputs: ``start`` (default: their values at q0),
        ``moves`` to output values (``to``), to a pose q (``to_pose``: psi first with a base), pauses."""
        outputs, dim = ctrl.outputs, len(ctrl.outputs)

        def coords(q: list[float], where: _Table = t, key: str = "start") -> list[float]:
            try:
                return ctrl.task_values(q, np.zeros(robot.n_dof))[0].tolist()
            except XjointError as e:
                raise where.fail(key, f"the outputs at q = {q}: {getattr(e, 'reason', e)}") from None

        def values(table: _Table, key: str) -> list[float] | None:
            if table.has(key + "_deg") and any(o != "psi" for o in outputs):
                raise table.fail(key + "_deg", f"the outputs {outputs} are not all angles: give {key} in m and rad")
            return _degrees(table, key, dim)

        start = values(t, "start")
        return self._moves(t, coords(q0) if start is None else start, robot.n_dof, coords, values,
                           "to, to_pose, to_pose_deg")

    def run_spatial(self) -> list[SpatialScenarioRun]:
        """Simulates every variant of a spatial robot's scenario (in order) with
        :func:`xjoint.simulate_spatial`."""
        runs = []
        for i, (label, data) in enumerate(self.variants()):
            robot, ctrl, ref, kw = self.build(data)
            if not isinstance(robot, SpatialRobot):
                where = "robot" if "variants" not in self.data else f"variants[{i}].robot"
                raise ScenarioError(f"{self.origin}: {where}: a planar robot: run it with Scenario.run()")
            try:
                result = simulate_spatial(robot, ctrl, ref, **kw)
            except Exception as e:
                raise ScenarioError(f"{self.origin}: {label}: {e}") from None
            runs.append(SpatialScenarioRun(label, robot, ctrl, ref, result, kw))
        return runs

    def run(self) -> list[Run]:
        """Simulates every variant (in order), on the plant of its ``[plant] engine`` (a spatial
        robot's scenario: :meth:`run_spatial`)."""
        if self.spatial:
            raise ScenarioError(f"{self.origin}: robot: a spatial robot: run it with Scenario.run_spatial()",
                                field="robot", reason="a spatial robot: run it with Scenario.run_spatial()")
        runs = []
        for label, data in self.variants():
            robot, ctrl, ref, kw = self.build(data)
            if isinstance(robot, SpatialRobot):
                raise ScenarioError(f"{self.origin}: {label}: robot: a spatial robot in a planar scenario's variant")
            try:
                if self.engine(data) == "mujoco":
                    from . import mujoco

                    wall = kw.get("wall")
                    run = mujoco.simulate(robot, ctrl, ref, duration=kw["duration"], alpha0=kw["alpha0"],
                                          control_period=kw["control_period"], **({} if wall is None else {"wall": wall}))
                    result = run.to_sim_result(robot, kw["plant"].f_max)
                else:
                    result = simulate(robot, ctrl, ref, **kw)
            except Exception as e:
                raise ScenarioError(f"{self.origin}: {label}: {e}") from None
            runs.append(Run(label, robot, ctrl, ref, result, kw))
        return runs


#: The controllers of spatial robots (``[controller] kind``): the laws of :class:`xjoint.SpatialController`.
SPATIAL_KINDS = ("pctc", "task-ctc")


@dataclass
class SpatialScenarioRun:
    """One run of a spatial robot's scenario (a variant)."""

    label: str
    robot: SpatialRobot
    controller: SpatialController
    reference: trajectory.Trajectory
    result: SpatialRun
    settings: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The run in numbers: the tracking error (the norm of outputs - reference over the
        outputs, mean and max, and each output's largest |error|), the tension range against
        the robot's limits, the base torque's largest |value|, the share of saturated periods."""
        r = self.result
        err = r.outputs - r.reference
        norm = np.linalg.norm(err, axis=1)
        p = self.robot.parameters()
        return {
            "label": self.label,
            "outputs": list(self.controller.outputs),
            "duration": float(r.t[-1]) if len(r.t) else 0.0,
            "tracking_error_mean": float(norm.mean()),
            "tracking_error_max": float(norm.max()),
            "output_error_max": {o: float(np.abs(err[:, k]).max()) for k, o in enumerate(self.controller.outputs)},
            "tension_min": float(r.tensions.min()),
            "tension_max": float(r.tensions.max()),
            "f_min": p.planar.f_min,
            "f_max": p.planar.f_max,
            "base_torque_max": float(np.abs(r.base_torque).max()),
            "saturated_share": float(np.mean(r.saturated)),
        }

    def columns(self) -> tuple[list[str], np.ndarray]:
        """Column names and the table written by :meth:`to_csv`: t, q (psi, alpha0 ..), q_dot,
        each output (``out_NAME``) and its reference (``ref_NAME``), the tensions f0 .., the base
        torque, the end effector (ee_x, ee_y, ee_z), saturated (1 or 0)."""
        return spatial_run_columns(self.robot, self.controller.outputs, self.result)

    def to_csv(self, path: str) -> None:
        """Writes the log as CSV (one row per control period, a header line of column names)."""
        names, table = self.columns()
        np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def spatial_run_columns(robot: SpatialRobot, outputs: list[str], run: SpatialRun) -> tuple[list[str], np.ndarray]:
    """The columns of a spatial run's log (see :meth:`SpatialScenarioRun.columns`)."""
    joints = [f"alpha{i}" for i in range(robot.n_joints)]
    q = (["psi"] if robot.has_base else []) + joints
    names = (["t"] + q + [f"{c}_dot" for c in q] + [f"out_{o}" for o in outputs] + [f"ref_{o}" for o in outputs]
             + [f"f{j}" for j in range(robot.n_cables)] + ["base_torque", "ee_x", "ee_y", "ee_z", "saturated"])
    table = np.hstack([run.t[:, None], run.q, run.q_dot, run.outputs, run.reference, run.tensions,
                       run.base_torque[:, None], run.ee, run.saturated[:, None].astype(float)])
    return names, table


def read_spatial_csv(path: str, robot: SpatialRobot) -> tuple[SpatialRun, list[str]]:
    """A spatial run's log written by :meth:`SpatialScenarioRun.to_csv` (``xjoint simulate``)
    read back for ``robot``: the run and its outputs' names. A file of another robot, or not
    such a log, is a :class:`ScenarioError` naming the column."""
    text = read_text_file(path, "run", ScenarioError)
    header = text.splitlines()[0].split(",") if text else []
    col = {name: k for k, name in enumerate(header)}
    joints = (["psi"] if robot.has_base else []) + [f"alpha{i}" for i in range(robot.n_joints)]
    needed = ["t", *joints, *(f"{c}_dot" for c in joints), *(f"f{j}" for j in range(robot.n_cables)),
              "base_torque", "ee_x", "ee_y", "ee_z", "saturated"]
    missing = [c for c in needed if c not in col]
    if missing:
        raise ScenarioError(f"{path}: column {missing[0]}: missing (not the log of a spatial run of {robot.name})")
    outputs = [h[4:] for h in header if h.startswith("out_")]
    try:
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as e:
        raise ScenarioError(f"{path}: not a table of numbers: {e}") from None
    if table.shape[1] != len(header) or not np.isfinite(table).all():
        raise ScenarioError(f"{path}: rows must have {len(header)} finite numbers")

    def cols(names: list[str]) -> np.ndarray:
        return table[:, [col[c] for c in names]]

    run = SpatialRun(t=table[:, col["t"]], q=cols(joints), q_dot=cols([f"{c}_dot" for c in joints]),
                     outputs=cols([f"out_{o}" for o in outputs]), reference=cols([f"ref_{o}" for o in outputs]),
                     tensions=cols([f"f{j}" for j in range(robot.n_cables)]), base_torque=table[:, col["base_torque"]],
                     ee=cols(["ee_x", "ee_y", "ee_z"]), saturated=table[:, col["saturated"]] != 0.0)
    return run, outputs


def loads(text: str, origin: str = "<string>", base_dir: str = ".") -> Scenario:
    """Parses scenario TOML text (checked fully when run or built)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{origin}: not valid TOML: {e}") from None
    s = Scenario(data, origin, base_dir)
    for _, d in s.variants():
        s.build(d)  # validate every variant now, before any long run
    return s


def load(path: str) -> Scenario:
    """Reads a scenario file (UTF-8 text, a regular file: the rules of robot files)."""
    text = read_text_file(path, "scenario", ScenarioError)
    return loads(text, origin=path, base_dir=os.path.dirname(os.path.abspath(path)))


__all__ = ["Scenario", "ScenarioError", "Run", "SpatialScenarioRun", "SPATIAL_KINDS", "load", "loads", "read_spatial_csv",
           "spatial_run_columns"]

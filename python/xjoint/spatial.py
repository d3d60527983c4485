"""Spatial robots (:class:`SpatialRobot`): X-joints bending in planes turned about the chain's
axis, an optional revolute base, tendons placed around the axis, in 3D; their task control
(:class:`SpatialController`: PCTC and task CTC, the base motor as one more input), joint control
(:class:`SpatialJointController`: the joint CTC with the base motor), force control against a
plane of any orientation with a 3D force sensor (:class:`SpatialPhfmc`, :class:`SpatialAdmittance`,
:class:`SpatialWall`), closed-loop simulation (:func:`simulate_spatial`) and stability at rest, in
steady rotation (:func:`linearize_spatial`, :func:`omega_map`) and in contact
(:func:`linearize_spatial_contact`). The conventions are
on the docs' page "Spatial robots: conventions" (``docs/spatial.rst``): the state is
q = (psi, alpha_1 .. alpha_n) with a base, q = alpha without; SI units and radians.

Every computation runs in the Rust core; the planar laws (joint geometry, cable lengths and Z,
springs, motors, friction) are shared with :class:`xjoint.Robot`, which is the special case
(:meth:`SpatialRobot.from_planar`).

>>> import numpy as np, xjoint
>>> robot = xjoint.SpatialRobot.preset("neck-6j4c-spatial")
>>> robot.n_dof, robot.n_cables, robot.has_base
(7, 4, True)
>>> ev = robot.evaluate(np.zeros(7))
>>> ev.ee_position.round(4).tolist()  # straight: six times sqrt(L^2 - b^2) up the axis
[0.0, 0.5196, 0.0]
>>> ev.z[0].tolist()  # the base's row: cables do not turn the base
[0.0, 0.0, 0.0, 0.0]
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._native import PlantOptions, SensorOptions
from .errors import PythonLayerError, count
from .robot import Cable, Robot, RobotParameters, read_description
from .trajectory import Trajectory

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BaseJoint:
    """The base revolute joint and its motor."""

    axis: Array
    """Unit axis in the base frame (through the base bar's centre)."""
    inertia: float
    """Inertia about the axis of what turns below joint 1 [kg m^2]."""
    viscous: float
    """Viscous friction [N m s/rad]."""
    torque_max: float | None
    """Torque limit of the base motor [N m] (None: unlimited)."""


@dataclass(frozen=True)
class Tendon:
    """A tendon placed around the axis: its guides at ``radius`` [m] and ``angle`` [rad] (0: +x)."""

    angle: float
    radius: float


@dataclass(frozen=True)
class SpatialParameters:
    """Every parameter of a spatial robot as the core resolved it (for exporters)."""

    planar: RobotParameters
    """The in-plane part's parameters (bars, masses, springs, motors), as :meth:`xjoint.Robot.parameters`."""
    joint_planes: Array
    """phi_i [rad]: joint i bends in the chain's local plane turned by phi_i about the local axis."""
    gravity: Array
    """[g_x, g_y, g_z] in the base frame [m/s^2]."""
    base: BaseJoint | None
    tendons: list[Tendon | None]
    """Per cable: its place around the axis, or None for a side-routed cable."""


@dataclass(frozen=True)
class SpatialEvaluation:
    """Everything one evaluation of a spatial robot gives at (q, q_dot)."""

    mass: Array
    """M (n_dof, n_dof): bars, end effector, motors reflected on the cables, the base."""
    bias: Array
    """d in M q_ddot + d = [tau_psi; Z f]: velocity products (centrifugal, gyroscopic), gravity, springs, friction."""
    z: Array
    """Z (n_dof, n_cables), Z[i, j] = -d l_j / d q_i; the base's row is zero."""
    lengths: Array
    """Variable cable lengths [m]."""
    z_dot_t_q_dot: Array
    """Z_dot^T q_dot, the velocity part of the cable-length accelerations, negated."""
    ee_position: Array
    """End-effector position (3,) [m]."""
    ee_rotation: Array
    """Rotation of the last link (3, 3): the end effector's orientation."""
    jacobian: Array
    """(6, n_dof): linear velocity rows, then angular velocity rows."""
    jacobian_dot_q_dot: Array
    """J_dot q_dot (6,)."""
    potential_energy: float
    kinetic_energy: float


@dataclass(frozen=True)
class RelativeEquilibrium:
    """The tension-free relative equilibrium under a steady base rotation (the rest pose at 0)."""

    alpha: Array
    omega: float
    """The base rate [rad/s]."""
    residual: float
    """Largest residual torque [N m]."""
    iterations: int


@dataclass(frozen=True)
class SpatialEquilibrium:
    """An equilibrium with minimum total tension (see :meth:`SpatialRobot.equilibrium`)."""

    q: Array
    """(psi, alpha) [rad]."""
    tensions: Array
    """[N]."""
    base_torque: float
    """The base motor's torque holding psi [N m]."""
    residual: float
    iterations: int


class SpatialRobot:
    """A validated, immutable spatial X-joint robot. ``==`` compares every parameter; a pickle
    holds the validated description; copies are the robot itself."""

    __slots__ = ("_native",)

    def __init__(self, native: _native.SpatialRobot):
        self._native = native

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SpatialRobot):
            return NotImplemented
        return self._native == other._native

    def __hash__(self) -> int:
        return hash(self._native)

    def __reduce__(self) -> tuple[Any, ...]:
        return (SpatialRobot, (self._native,))

    def __copy__(self) -> SpatialRobot:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> SpatialRobot:
        return self

    @classmethod
    def preset(cls, name: str) -> SpatialRobot:
        """A built-in spatial robot (see :func:`spatial_presets`)."""
        return cls(_native.SpatialRobot.preset(name))

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> SpatialRobot:
        """Reads a robot description file with a ``[spatial]`` table; errors name the field."""
        return cls(_native.SpatialRobot.from_toml(read_description(path), str(path)))

    @classmethod
    def from_toml_string(cls, text: str, origin: str = "<string>") -> SpatialRobot:
        """Reads a robot description from TOML text."""
        return cls(_native.SpatialRobot.from_toml(text, origin))

    @classmethod
    def from_planar(cls, robot: Robot) -> SpatialRobot:
        """A planar robot as the special case of a spatial one (every plane 0, no base)."""
        return cls(_native.SpatialRobot.from_planar(robot._native))

    def to_toml(self) -> str:
        """The description as TOML text."""
        return self._native.to_toml()

    def description(self) -> dict[str, Any]:
        """The description as a nested dict (as read from TOML)."""
        return tomllib.loads(self._native.to_toml())

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def n_joints(self) -> int:
        return self._native.n_joints

    @property
    def n_cables(self) -> int:
        return self._native.n_cables

    @property
    def n_dof(self) -> int:
        """Length of the state q: n_joints, plus 1 with a base (psi comes first)."""
        return self._native.n_dof

    @property
    def has_base(self) -> bool:
        return self._native.has_base

    @property
    def cables(self) -> list[Cable]:
        """The cables (as :attr:`xjoint.Robot.cables`; a tendon around the axis has side "around")."""
        return [Cable(n, c, s, a, tuple(cs), tuple(rt)) for (n, c, s, a, cs, rt) in self._native.cables()]

    def parameters(self) -> SpatialParameters:
        """Every parameter the model computes with, defaults applied by the core.

        >>> p = SpatialRobot.preset("4j3c-spatial").parameters()
        >>> p.base.axis.tolist(), p.planar.n_joints
        ([0.0, 1.0, 0.0], 4)
        """
        raw = self._native.parameters()
        planar = dict(raw["planar"])
        for value in planar.values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
        base = raw["base"]
        return SpatialParameters(
            planar=RobotParameters(**planar),
            joint_planes=raw["joint_planes"],
            gravity=raw["gravity"],
            base=None if base is None else BaseJoint(**base),
            tendons=[None if t is None else Tendon(**t) for t in raw["tendons"]],
        )

    def joint_geometry(self, alpha: ArrayLike) -> list[dict[str, Array]]:
        """Per joint, (value, d/dalpha, d2/dalpha2) of h, l_left, l_right, phi, psi (as :meth:`xjoint.Robot.joint_geometry`)."""
        return [{k: np.array(v) for k, v in g.items()} for g in self._native.joint_geometry(alpha)]

    def cable_lengths(self, alpha: ArrayLike) -> Array:
        """The variable part of every cable length at the joint angles alpha [m] (no base angle: lengths do not depend on it)."""
        return self._native.cable_lengths(alpha)

    def evaluate(self, q: ArrayLike, q_dot: ArrayLike | None = None) -> SpatialEvaluation:
        """M, d, Z, the end effector's pose, Jacobian and J_dot q_dot, the energies at (q, q_dot)
        (q_dot None: at rest)."""
        return SpatialEvaluation(**self._native.evaluate(q, q_dot))

    def end_effector(self, q: ArrayLike) -> Array:
        """End-effector position (3,) [m]."""
        return self.evaluate(q).ee_position

    def mass_matrix(self, q: ArrayLike) -> Array:
        return self.evaluate(q).mass

    def cable_matrix(self, q: ArrayLike) -> Array:
        """Z (n_dof, n_cables)."""
        return self.evaluate(q).z

    def energy(self, q: ArrayLike, q_dot: ArrayLike) -> float:
        """Kinetic plus potential energy [J]."""
        ev = self.evaluate(q, q_dot)
        return ev.kinetic_energy + ev.potential_energy

    def forward_dynamics(self, q: ArrayLike, q_dot: ArrayLike, tensions: ArrayLike, base_torque: float = 0.0) -> Array:
        """q_ddot under the cable tensions [N] and the base motor's torque [N m] (ignored without a base)."""
        return self._native.forward_dynamics(q, q_dot, tensions, float(base_torque))

    def link_frames(self, q: ArrayLike) -> Array:
        """Homogeneous transforms (n_joints + 1, 4, 4) of the links in the base frame: link 0
        is the base bar, link k the top bar of joint k (origin at the bar's centre, y along the
        chain's local axis)."""
        return self._native.link_frames(q)

    def relative_equilibrium(
        self, omega: float = 0.0, *, psi: float = 0.0, start: ArrayLike | None = None
    ) -> RelativeEquilibrium:
        """The tension-free relative equilibrium with the base turning steadily at ``omega``
        [rad/s] (the centrifugal load balanced by the springs and gravity); at 0, the rest pose.

        >>> robot = SpatialRobot.preset("4j3c-spatial")
        >>> rest, spin = robot.relative_equilibrium(0.0), robot.relative_equilibrium(2.0)
        >>> bool(spin.residual < 1e-9)
        True
        """
        alpha, residual, iterations = self._native.relative_equilibrium(float(omega), float(psi), start)
        return RelativeEquilibrium(alpha=alpha, omega=float(omega), residual=residual, iterations=iterations)

    def equilibrium(self, targets: dict[str, float], *, f_min: float | None = None, f_max: float | None = None,
                    omega: float = 0.0, start: ArrayLike | None = None) -> SpatialEquilibrium:
        """The equilibrium with the least total tension that holds ``targets`` (outputs of
        :data:`SPATIAL_OUTPUTS` and their values), tensions in [f_min, f_max] (default: the
        robot's limits; ``f_max=math.inf``: unbounded), at rest or with the base turning at
        ``omega``, for any number of free tensions (several cables may end at a bound).

        >>> robot = SpatialRobot.preset("neck-6j4c-spatial")
        >>> eq = robot.equilibrium({"xl": 0.06, "zl": -0.04}, f_max=math.inf)
        >>> int((abs(eq.tensions - 10.0) < 1e-6).sum()) >= 2  # two free tensions: two cables at f_min
        True
        """
        p = self.parameters().planar
        raw = self._native.equilibrium([(k, float(v)) for k, v in targets.items()],
                                       p.f_min if f_min is None else float(f_min), _upper(p.f_max if f_max is None else f_max),
                                       float(omega), start)
        return SpatialEquilibrium(**raw)

    def rest_pose(self, start: ArrayLike | None = None) -> Array:
        """The rest pose (no tension, base at rest)."""
        return self.relative_equilibrium(0.0, start=start).alpha

    def __repr__(self) -> str:
        return self._native.__repr__()


def spatial_presets() -> list[str]:
    """Names of the built-in spatial robots."""
    return _native.spatial_presets()


def spatial_preset_toml(name: str) -> str:
    """The TOML text of a built-in spatial robot."""
    return _native.spatial_preset_toml(name)


def _upper(f_max: float | None) -> float | None:
    """The core's f_max: None for no upper limit (math.inf or None)."""
    return None if f_max is None or math.isinf(f_max) else float(f_max)


SPATIAL_OUTPUTS = ("x", "y", "z", "psi", "xl", "yl", "zl")
"""The coordinates a :class:`SpatialController` can control: the end effector's x, y, z in the
base frame, the base angle psi, and xl, yl, zl, the end effector in the frame turning with the
base (constant in a steady rotation)."""


class SpatialController:
    """Task-space PCTC (``law="pctc"``, seed 001 Eqs. 30-32) or CTC (``law="task-ctc"``, seed 001
    Eq. 11) on a spatial robot, with a PID per output (K_p = 3 omega^2, K_d = 3 omega,
    K_i = omega^3 unless given). The robot's base motor is one more input: the robot controls
    n_cables outputs with a base (n_cables - 1 without). ``f_min``, ``f_max``: the tension limits
    [N] (default: the robot's ``[actuation]``)."""

    def __init__(self, robot: SpatialRobot, *, law: str = "pctc", outputs: tuple[str, ...] | list[str] = ("x", "y", "z"),
                 omega: float = 10.0, kp: ArrayLike | None = None, kd: ArrayLike | None = None, ki: ArrayLike | None = None,
                 f_min: float | None = None, f_max: float | None = None):
        m = len(outputs)
        p = robot.parameters().planar

        def gain(value: ArrayLike | None, default: float) -> list[float]:
            return [default] * m if value is None else np.broadcast_to(np.asarray(value, dtype=float), (m,)).tolist()

        self.robot = robot
        self._native = _native.SpatialController(
            robot._native, law, list(outputs), gain(kp, 3 * omega**2), gain(kd, 3 * omega), gain(ki, omega**3),
            p.f_min if f_min is None else float(f_min), _upper(p.f_max if f_max is None else f_max))

    @property
    def outputs(self) -> list[str]:
        return self._native.outputs

    @property
    def state(self) -> Array:
        """The integral of the task error."""
        return self._native.state

    @state.setter
    def state(self, value: ArrayLike) -> None:
        self._native.state = np.asarray(value, dtype=float).tolist()

    def task_values(self, q: ArrayLike, q_dot: ArrayLike) -> tuple[Array, Array]:
        """The outputs' values and rates at (q, q_dot)."""
        return self._native.task_values(q, q_dot)

    def step(self, q: ArrayLike, q_dot: ArrayLike, reference: tuple[ArrayLike, ArrayLike, ArrayLike],
             dt: float = 1e-3) -> tuple[Array, float]:
        """One control period: (tensions [N], base torque [N m]) for the reference (q, q_dot, q_ddot) of the outputs."""
        r_q, r_qd, r_qdd = reference
        return self._native.step(q, q_dot, r_q, r_qd, r_qdd, float(dt))


def _gains(m: int, omega: float, kp: ArrayLike | None, kd: ArrayLike | None,
           ki: ArrayLike | None) -> tuple[list[float], list[float], list[float]]:
    """PID gains per coordinate: K_p = 3 omega^2, K_d = 3 omega, K_i = omega^3 unless given."""

    def gain(value: ArrayLike | None, default: float) -> list[float]:
        return [default] * m if value is None else np.broadcast_to(np.asarray(value, dtype=float), (m,)).tolist()

    return gain(kp, 3 * omega**2), gain(kd, 3 * omega), gain(ki, omega**3)


class SpatialJointController:
    """Joint-space CTC on a fully actuated spatial robot (n_cables = n_joints + 1): a PID per
    coordinate of q = (psi, alpha) (seed 003 Eq. 59), Gamma = M w + d with the spatial model's M
    and d (Eq. 66; ``coriolis``: Eq. 61), the base row given by the base motor, the joint rows
    by the cables as the planar :class:`xjoint.JointCtc` (``friction_compensation`` of the
    motors' dry friction, ``t_min`` of Eq. 64 [N]). ``f_min``, ``f_max``: the tension limits [N]
    (default: the robot's ``[actuation]``)."""

    def __init__(self, robot: SpatialRobot, *, omega: float = 10.0, kp: ArrayLike | None = None,
                 kd: ArrayLike | None = None, ki: ArrayLike | None = None, f_min: float | None = None,
                 f_max: float | None = None, friction_compensation: bool = False, coriolis: bool = False,
                 t_min: float = 0.0):
        p = robot.parameters().planar
        self.robot = robot
        self._native = _native.SpatialJointController(
            robot._native, *_gains(robot.n_dof, omega, kp, kd, ki), p.f_min if f_min is None else float(f_min),
            _upper(p.f_max if f_max is None else f_max), friction_compensation=bool(friction_compensation),
            coriolis=bool(coriolis), t_min=float(t_min))

    @property
    def state(self) -> Array:
        """The integral of the joint errors."""
        return self._native.state

    @state.setter
    def state(self, value: ArrayLike) -> None:
        self._native.state = np.asarray(value, dtype=float).tolist()

    def designed_poles(self) -> NDArray[np.complex128]:
        """The poles the gains design (q_dd = w on every coordinate: the roots of
        s^3 + K_d s^2 + K_p s + K_i), with which the loop's on the exact model agree."""
        return np.linalg.eigvals(self._native.designed_state_matrix()).astype(np.complex128)

    def step(self, q: ArrayLike, q_dot: ArrayLike, reference: tuple[ArrayLike, ArrayLike, ArrayLike],
             dt: float = 1e-3) -> tuple[Array, float]:
        """One control period: (tensions [N], base torque [N m]) for the reference (q, q_dot, q_ddot) of q."""
        r_q, r_qd, r_qdd = reference
        return self._native.step(q, q_dot, r_q, r_qd, r_qdd, float(dt))


class SpatialWall:
    """A compliant plane wall at the end effector: through ``point``, its ``normal`` pointing out
    of the wall towards the robot; ``tangent`` gives the frame's first tangent t1 (its part in
    the plane; default: the part of the base axis y, or of x when y is along the normal), t2 =
    n x t1. The wall pushes along n with max(k e - c p_dot . n, 0) where the end effector is a
    distance e behind the plane (frictionless; ``stiffness`` k [N/m], ``damping`` c [N s/m])."""

    def __init__(self, point: ArrayLike, normal: ArrayLike, *, tangent: ArrayLike | None = None,
                 stiffness: float = 1e5, damping: float = 200.0):
        n = np.asarray(normal, dtype=float)
        if tangent is None:
            unit = n / np.linalg.norm(n) if np.linalg.norm(n) > 0 else n
            tangent = [0.0, 1.0, 0.0] if abs(unit[1]) < 0.9 else [1.0, 0.0, 0.0]
        self._native = _native.SpatialWall(np.asarray(point, dtype=float), n, np.asarray(tangent, dtype=float),
                                           float(stiffness), float(damping))

    @property
    def point(self) -> Array:
        return self._native.point

    @property
    def rotation(self) -> Array:
        """Columns t1, t2, n."""
        return self._native.rotation

    @property
    def normal(self) -> Array:
        return self._native.rotation[:, 2]

    @property
    def stiffness(self) -> float:
        return self._native.stiffness

    @property
    def damping(self) -> float:
        return self._native.damping

    def penetration(self, p: ArrayLike) -> float:
        """How far the point p is behind the plane [m] (negative in front)."""
        return self._native.penetration(np.asarray(p, dtype=float))

    def force(self, p: ArrayLike, p_dot: ArrayLike) -> Array:
        """The wall's force on the end effector at p moving at p_dot [N]."""
        return self._native.force(np.asarray(p, dtype=float), np.asarray(p_dot, dtype=float))


class _SpatialForceLaw:
    """What the spatial force laws share: the wall, the state, the coordinates in the wall's frame."""

    _native: _native.SpatialForceController

    def __init__(self, robot: SpatialRobot, wall: SpatialWall, extra: tuple[str, ...] | list[str]):
        self.robot = robot
        self.wall = wall
        self.extra = tuple(extra)

    @property
    def state(self) -> Array:
        return self._native.state

    @state.setter
    def state(self, value: ArrayLike) -> None:
        self._native.state = np.asarray(value, dtype=float).tolist()

    def coordinates(self, q: ArrayLike, q_dot: ArrayLike | None = None) -> Array:
        """The end effector in the wall's frame (s_1, s_2 along the tangents, s_3 the distance
        from the plane), then the extra outputs: the coordinates its reference gives."""
        q = np.asarray(q, dtype=float)
        return self._native.coordinates(q, np.zeros_like(q) if q_dot is None else q_dot)

    def step(self, q: ArrayLike, q_dot: ArrayLike, reference: tuple[ArrayLike, ArrayLike, ArrayLike],
             dt: float = 1e-3, *, force: ArrayLike | None = None,
             desired_force: float | None = None) -> tuple[Array, float]:
        """One control period with the 3D sensor's ``force`` (on the end effector, base frame [N]):
        (tensions [N], base torque [N m])."""
        r_q, r_qd, r_qdd = reference
        f = None if force is None else np.asarray(force, dtype=float)
        fd = None if desired_force is None else [float(desired_force)]
        return self._native.step(q, q_dot, r_q, r_qd, r_qdd, float(dt), force=f, desired_force=fd)


class SpatialPhfmc(_SpatialForceLaw):
    """Pseudo hybrid force/motion control against a plane of any orientation (seed 000 Eqs. 7-12
    with a 3D force sensor): the end effector's coordinates s_1, s_2 in the wall's plane and the
    ``extra`` outputs under PID (``omega`` or ``kp``, ``kd``, ``ki``: len(extra) + 2 values), the
    force along the normal under the PI of Eq. 9 (``kp_force``, ``ki_force``, seed 000 Fig. 11's
    0.1 and 10 by default), on the spatial PCTC. ``tangential_force``: feed the measured
    tangential force forward (friction along the wall). The desired normal force is
    ``desired_force`` of :func:`simulate_spatial`."""

    def __init__(self, robot: SpatialRobot, wall: SpatialWall, *, extra: tuple[str, ...] | list[str] = (),
                 omega: float = 12.0, kp: ArrayLike | None = None, kd: ArrayLike | None = None,
                 ki: ArrayLike | None = None, kp_force: float = 0.1, ki_force: float = 10.0,
                 tangential_force: bool = False, f_min: float | None = None, f_max: float | None = None):
        super().__init__(robot, wall, extra)
        p = robot.parameters().planar
        self._native = _native.SpatialForceController(
            robot._native, "phfmc", wall._native, list(extra), *_gains(len(extra) + 2, omega, kp, kd, ki),
            p.f_min if f_min is None else float(f_min), _upper(p.f_max if f_max is None else f_max),
            kp_force=float(kp_force), ki_force=float(ki_force), tangential_force=bool(tangential_force))


class SpatialAdmittance(_SpatialForceLaw):
    """Admittance control on the spatial PCTC against a plane of any orientation (seed 000
    Eqs. 32-35 with a 3D force sensor): the PCTC (``omega`` or ``kp``, ``kd``, ``ki`` on x, y, z
    and the ``extra`` outputs) follows q_r, driven by the measured force in the wall's frame
    through M_d (q_r'' - q_d'') + D_d (q_r' - q_d') + K_d (q_r - q_d) = f per coordinate (s_1,
    s_2, s_3, extras; ``m_d``, ``d_d``, ``k_d`` scalars or one per coordinate). A desired point a
    distance delta behind the wall presses with about K_d delta."""

    def __init__(self, robot: SpatialRobot, wall: SpatialWall, *, extra: tuple[str, ...] | list[str] = (),
                 omega: float = 12.0, kp: ArrayLike | None = None, kd: ArrayLike | None = None,
                 ki: ArrayLike | None = None, m_d: ArrayLike = 2.0, d_d: ArrayLike = 20.0, k_d: ArrayLike = 100.0,
                 f_min: float | None = None, f_max: float | None = None):
        super().__init__(robot, wall, extra)
        m = 3 + len(extra)
        p = robot.parameters().planar

        def per_coordinate(v: ArrayLike) -> list[float]:
            return np.broadcast_to(np.asarray(v, dtype=float), (m,)).tolist()

        self._native = _native.SpatialForceController(
            robot._native, "admittance", wall._native, list(extra), *_gains(m, omega, kp, kd, ki),
            p.f_min if f_min is None else float(f_min), _upper(p.f_max if f_max is None else f_max),
            m_d=per_coordinate(m_d), d_d=per_coordinate(d_d), k_d=per_coordinate(k_d))


AnySpatialController = SpatialController | SpatialJointController | SpatialPhfmc | SpatialAdmittance
"""Every controller :func:`simulate_spatial` runs."""


@dataclass(frozen=True)
class SpatialRun:
    """A closed-loop run of a spatial robot, one row per control period."""

    t: Array
    q: Array
    """(psi, alpha) [rad]."""
    q_dot: Array
    outputs: Array
    """The controlled coordinates."""
    reference: Array
    tensions: Array
    base_torque: Array
    ee: Array
    """End-effector position (x, y, z) [m]."""
    saturated: NDArray[np.bool_]
    ee_velocity: Array = field(default_factory=lambda: np.zeros((0, 3)))
    """End-effector velocity [m/s]."""
    force: Array = field(default_factory=lambda: np.zeros((0, 3)))
    """The wall's force on the end effector (the 3D force sensor), base frame [N]; zero without a wall."""
    cable_tensions: Array = field(default_factory=lambda: np.zeros((0, 0)))
    """The tensions in the plant's cables [N] (elastic: seed 003 Eq. 54; rigid: the commands less the motors' friction)."""
    elongation: Array = field(default_factory=lambda: np.zeros((0, 0)))
    """The cables' elongations [m] (zero for rigid cables)."""
    clamped: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))
    """Some command clamped by the plant's actuator limit (``PlantOptions.f_max``)."""
    q_measured: Array = field(default_factory=lambda: np.zeros((0, 0)))
    """q as the controller measured it (the sensors)."""
    q_dot_measured: Array = field(default_factory=lambda: np.zeros((0, 0)))
    """q_dot as the controller measured it."""
    force_measured: Array = field(default_factory=lambda: np.zeros((0, 3)))
    """The force as the force sensor measured it (noise, low-pass) [N]."""

    @property
    def tracking_error(self) -> Array:
        """|outputs - reference| per row, over the position outputs (psi excluded)."""
        return np.linalg.norm(self.outputs - self.reference, axis=1)


def simulate_spatial(robot: SpatialRobot, controller: AnySpatialController, trajectory: Trajectory, *,
                     q0: ArrayLike | None = None, q_dot0: ArrayLike | None = None, duration: float | None = None,
                     control_period: float = 1e-3, plant_step: float = 2e-4, spin: float = 0.0,
                     wall: SpatialWall | None = None, desired_force: float | None = None,
                     plant: PlantOptions | None = None, sensors: SensorOptions | None = None) -> SpatialRun:
    """The closed loop from (q0, q_dot0) (default: at rest in the rest pose, psi = 0) following
    ``trajectory`` (one coordinate per controlled coordinate: the outputs, q for the joint
    controller, the wall's frame then the extras for the force laws) for ``duration`` (default:
    the trajectory's): the plant by RK4 at ``plant_step``, the controller every
    ``control_period``, ``spin`` [rad/s] a steady rotation added to psi's reference. ``wall``: a
    plane at the end effector, whose force the 3D force sensor reads; ``desired_force``: the
    :class:`SpatialPhfmc`'s normal force [N]. ``plant``: the planar plant's
    :class:`xjoint.PlantOptions` (rigid or elastic cables with the motors as states, the motors'
    friction in the robot's law, ``f_max``, joint stops; capstan friction when the description
    has it), default rigid cables without motor friction; ``sensors``: the planar
    :class:`xjoint.SensorOptions` (encoders, filtered rates, force noise and filter; the base
    angle has an encoder of ``joint_resolution`` when the joints have encoders), default ideal.

    >>> import xjoint
    >>> robot = xjoint.SpatialRobot.preset("4j3c-spatial")
    >>> ctrl = SpatialController(robot, outputs=("x", "y", "z"))
    >>> start = ctrl.task_values([0.0, *robot.rest_pose()], [0.0] * 5)[0]
    >>> run = simulate_spatial(robot, ctrl, xjoint.trajectory.Trajectory(start).pause(0.2))
    >>> bool(run.tracking_error.max() < 1e-3)
    True
    """
    if q0 is None:
        q0 = np.r_[[0.0] * int(robot.has_base), robot.rest_pose()]
    q0 = np.asarray(q0, dtype=float)
    q_dot0 = np.zeros_like(q0) if q_dot0 is None else np.asarray(q_dot0, dtype=float)
    raw = _native.simulate_spatial(robot._native, controller._native, trajectory._native, q0, q_dot0,
                                   duration=trajectory.duration if duration is None else float(duration),
                                   control_period=float(control_period), plant_step=float(plant_step), spin=float(spin),
                                   wall=None if wall is None else wall._native,
                                   desired_force=None if desired_force is None else [float(desired_force)],
                                   plant=plant, sensors=sensors)
    return SpatialRun(**raw)


@dataclass(frozen=True)
class SpatialLinearModel:
    """The closed loop's equilibrium and its linearisation s_dot = A s, s = (q, q_dot, integral)."""

    omega: float
    """Base rate [rad/s] (0: at rest)."""
    q: Array
    integral: Array
    tensions: Array
    base_torque: float
    a: Array
    poles: NDArray[np.complex128]

    @property
    def max_real_part(self) -> float:
        return float(self.poles.real.max())

    @property
    def stable(self) -> bool:
        return self.max_real_part < 0.0


def _linear_model(raw: dict[str, Any]) -> SpatialLinearModel:
    poles = raw.pop("poles")
    return SpatialLinearModel(poles=poles[:, 0] + 1j * poles[:, 1], **raw)


def linearize_spatial(robot: SpatialRobot, controller: SpatialController | SpatialJointController, targets: ArrayLike,
                      omega: float = 0.0, *, start: ArrayLike | None = None) -> SpatialLinearModel:
    """The equilibrium of the closed loop holding its outputs at ``targets`` (psi's target 0)
    with the base turning steadily at ``omega`` [rad/s], and its linearisation (in the
    coordinates turning with the reference: steady rotation needs psi among the outputs, the
    others among xl, yl, zl and y, and gravity along the base axis)."""
    return _linear_model(_native.linearize_spatial(robot._native, controller._native, targets, float(omega), start))


def linearize_spatial_contact(robot: SpatialRobot, controller: SpatialPhfmc | SpatialAdmittance, wall: SpatialWall,
                              targets: ArrayLike, start: ArrayLike, *,
                              desired_force: float | None = None) -> SpatialLinearModel:
    """The equilibrium of a force law's loop against ``wall`` (the reference ``targets`` in the
    wall's frame, the PHFMC's ``desired_force`` [N]) found by Newton's method on the whole
    closed-loop vector field from ``start`` = (q, q_dot, the controller's state), the end of a
    run say, and its linearisation there (the contact's spring-damper in it)."""
    fd = [] if desired_force is None else [float(desired_force)]
    raw = _native.linearize_spatial_contact(robot._native, controller._native, wall._native,
                                            np.asarray(targets, dtype=float), fd, np.asarray(start, dtype=float))
    return _linear_model(raw)


@dataclass(frozen=True)
class OmegaMap:
    """The closed loop's stability over the base rate (see :func:`omega_map`)."""

    omegas: Array
    max_real_part: Array
    """NaN where no equilibrium was found."""
    models: list[SpatialLinearModel | None]
    reasons: list[str | None]
    """Why no equilibrium was found (None where one was)."""

    @property
    def first_unstable(self) -> float | None:
        """The smallest base rate of the map where the loop is unstable (None: stable throughout)."""
        bad = [w for w, r in zip(self.omegas, self.max_real_part) if r >= 0.0]
        return float(bad[0]) if bad else None


def omega_map(robot: SpatialRobot, controller: SpatialController, targets: ArrayLike, omegas: ArrayLike) -> OmegaMap:
    """The largest real part of the closed loop's poles at each base rate (warm-started from one
    rate to the next), at the targets of :func:`linearize_spatial`."""
    w = np.asarray(omegas, dtype=float)
    raw = _native.omega_map(robot._native, controller._native, targets, w.tolist())
    models = [None if isinstance(r, str) else _linear_model(r) for r in raw]
    return OmegaMap(omegas=w, max_real_part=np.array([np.nan if m is None else m.max_real_part for m in models]),
                    models=models, reasons=[r if isinstance(r, str) else None for r in raw])


@dataclass(frozen=True)
class TargetMap:
    """The closed loop's stability over a grid of two outputs' targets (see :func:`target_map`)."""

    names: tuple[str, str]
    """The two outputs of the axes."""
    axes: tuple[Array, Array]
    max_real_part: Array
    """(len(first axis), len(second axis)); NaN where no equilibrium was found."""
    reasons: list[list[str | None]]
    omega: float

    @property
    def stable_share(self) -> float:
        """The share of the grid's cells with a stable equilibrium."""
        return float(np.mean(self.max_real_part < 0.0))


def target_map(robot: SpatialRobot, controller: SpatialController, targets: ArrayLike, axes: dict[str, ArrayLike],
               omega: float = 0.0) -> TargetMap:
    """The largest real part of the closed loop's poles over a grid of the targets of two of the
    controller's outputs (``axes``: {output: values}, two entries), the other outputs held at
    ``targets``, the base turning at ``omega``: the task-space stability map of a spatial robot.

    >>> import numpy as np
    >>> robot = SpatialRobot.preset("4j3c-spatial")
    >>> ctrl = SpatialController(robot, outputs=("psi", "xl", "yl"))
    >>> y = ctrl.task_values(np.r_[0.0, robot.rest_pose()], np.zeros(5))[0]
    >>> m = target_map(robot, ctrl, [0.0, y[1], y[2]], {"xl": y[1] + np.array([-0.01, 0.01]), "yl": [y[2]]})
    >>> m.max_real_part.shape, m.stable_share
    ((2, 1), 1.0)
    """
    if len(axes) != 2:
        raise PythonLayerError(f"axes: expected two outputs with their values, got {list(axes)}")
    names = tuple(axes)
    index = [controller.outputs.index(n) if n in controller.outputs else -1 for n in names]
    if min(index) < 0:
        raise PythonLayerError(f"axes: {names} must be among the controller's outputs {controller.outputs}")
    values = [np.asarray(axes[n], dtype=float) for n in names]
    rows = _native.target_map(robot._native, controller._native, targets, index[0], values[0].tolist(), index[1],
                              values[1].tolist(), float(omega))
    grid = np.array([[c if isinstance(c, float) else np.nan for c in row] for row in rows], dtype=float)
    return TargetMap(names=(names[0], names[1]), axes=(values[0], values[1]), max_real_part=grid,
                     reasons=[[c if isinstance(c, str) else None for c in row] for row in rows], omega=float(omega))


# --- maps: the closed loop's stability over a grid of targets or joint angles, in parallel -----

SPATIAL_MAP_STATUS: tuple[str, ...] = tuple(_native.spatial_map_status_names())
"""The names of :attr:`SpatialStabilityMap.status`'s codes, in the order of the codes."""


@dataclass(frozen=True)
class SpatialStabilityMap:
    """The closed loop's stability over a grid (see :func:`spatial_stability_map`): cell (i, j)
    is :func:`linearize_spatial` at the i-th value of the first axis and the j-th of the second."""

    kind: str
    """"targets" (two outputs' targets) or "joints" (two joint angles)."""
    names: tuple[str, str]
    """The axes: two outputs, or two of alpha0 .. alpha(n-1) (0-based joints)."""
    axes: tuple[Array, Array]
    omega: float
    """The base rate [rad/s]."""
    max_real_part: Array
    """(len(first axis), len(second axis)); NaN where the cell has no result."""
    targets: Array
    """(..., n_outputs): the targets of every output at each cell."""
    q: Array
    """(..., n_dof): the equilibrium (psi, alpha) at each cell (NaN without one)."""
    tensions: Array
    """(..., n_cables) [N] (NaN without an equilibrium)."""
    status: NDArray[np.uint8]
    """Codes into :data:`SPATIAL_MAP_STATUS` (0: a result)."""
    reasons: list[list[str | None]]
    """Why a cell has no result (None where it has one)."""

    @property
    def has_result(self) -> NDArray[np.bool_]:
        return np.asarray(self.status == 0)

    @property
    def unstable_share(self) -> float:
        """The share of the cells with a result whose largest real part is > -1e-9 (NaN: no result at all)."""
        ok = self.max_real_part[self.has_result]
        return float(np.mean(ok > -1e-9)) if ok.size else math.nan

    def status_counts(self) -> dict[str, int]:
        """How many cells have each status."""
        return {name: int((self.status == k).sum()) for k, name in enumerate(SPATIAL_MAP_STATUS)}


def spatial_stability_map(robot: SpatialRobot, controller: SpatialController, axes: dict[str, ArrayLike], *,
                          targets: ArrayLike | None = None, alpha: ArrayLike | None = None, omega: float = 0.0,
                          threads: int = 0) -> SpatialStabilityMap:
    """The largest real part of the closed loop's poles over a grid, in parallel over rows
    (``threads``: 0, one per core), at rest or with the base turning at ``omega`` [rad/s].

    ``axes`` has two entries, either two of the controller's outputs with their target values
    (the other outputs held at ``targets``: the task-space map), or two joints ``"alpha0"`` ..
    (0-based) with their angles [rad] (the other joints at ``alpha``, default the rest pose;
    each cell's targets are the outputs at that pose, psi = 0, and the search starts from it).

    >>> import numpy as np
    >>> robot = SpatialRobot.preset("4j3c-spatial")
    >>> ctrl = SpatialController(robot, outputs=("psi", "xl", "yl"))
    >>> rest = robot.rest_pose()
    >>> m = spatial_stability_map(robot, ctrl, {"alpha0": rest[0] + np.array([-0.1, 0.1]), "alpha2": [rest[2]]})
    >>> m.max_real_part.shape, m.status_counts()["ok"]
    ((2, 1), 2)
    """
    if len(axes) != 2:
        raise PythonLayerError(f"axes: expected two entries (outputs or alpha0 ..), got {list(axes)}")
    names = tuple(str(n) for n in axes)
    joints = [n.startswith("alpha") and n[5:].isdigit() for n in names]
    values = [np.asarray(axes[n], dtype=float).ravel() for n in names]
    if all(joints):
        kind = "joints"
        index = [int(n[5:]) for n in names]
        if targets is not None:
            raise PythonLayerError("targets: not used by a map over joint angles (give alpha)")
        base = robot.rest_pose() if alpha is None else np.asarray(alpha, dtype=float)
    elif not any(joints):
        kind = "targets"
        outputs = controller.outputs
        unknown = [n for n in names if n not in outputs]
        if unknown:
            raise PythonLayerError(f"axes: {unknown[0]!r} is not among the controller's outputs {outputs} (nor alpha0 ..)")
        index = [outputs.index(n) for n in names]
        if targets is None:
            raise PythonLayerError("targets: a map over targets needs the targets of every output")
        base = np.asarray(targets, dtype=float)
    else:
        raise PythonLayerError(f"axes: two outputs or two joints, not one of each: {list(names)}")
    raw = _native.spatial_stability_map(robot._native, controller._native, kind, base, index[0], values[0], index[1],
                                        values[1], omega=float(omega), threads=count("threads", threads))
    shape = tuple(raw["shape"])
    reasons = list(raw["reasons"])
    return SpatialStabilityMap(
        kind=kind, names=(names[0], names[1]), axes=(values[0], values[1]), omega=float(raw["omega"]),
        max_real_part=raw["max_real"].reshape(shape), targets=raw["targets"].reshape(*shape, -1),
        q=raw["q"].reshape(*shape, robot.n_dof), tensions=raw["tensions"].reshape(*shape, robot.n_cables),
        status=raw["status"].reshape(shape), reasons=[reasons[i * shape[1]:(i + 1) * shape[1]] for i in range(shape[0])])

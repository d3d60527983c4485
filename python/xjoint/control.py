"""Controllers: NumPy wrappers over the core's allocation-free laws, one class per kind
(:data:`CONTROLLERS`: "task-ctc" :class:`TaskCtc`, "pctc" :class:`Pctc`, "phfmc"
:class:`Phfmc`, "admittance" :class:`Admittance`, "contact-supervisor"
:class:`ContactSupervisor`, "joint-ctc" :class:`JointCtc`). Their constructors hold the
default gains and limits; scenario files and the command line pass on only what they are given.

Every controller is built as ``Cls(robot, *, outputs=None, omega=10.0,
f_min=10.0, f_max=None, ...)`` (keywords only, each listed with its default in the class's
signature; ``outputs=None``: one coordinate fewer than the robot has cables) and stepped with
``ctrl.step(alpha, alpha_dot, reference, *, f_ext=None, dt=1e-3)``, which
returns the cable tensions; the diagnostics of the last step are on
``ctrl.last``. ``reference`` is the desired position of the controlled
coordinates (then zero velocity and acceleration), a tuple
``(q, q_dot, q_ddot)``, or a dict with keys ``q``, ``q_dot``, ``q_ddot`` and,
for force control, ``force``. ``f_ext`` is the force measured on the robot at
the end effector, [f_x, f_y] in the base frame.

A controller carries state (integrals, filters, ``ctrl.last``) and belongs to one thread at a
time: while one thread steps, simulates or linearises it, a call from another thread raises
:class:`xjoint.XjointError` naming the controller ("in use by another thread"). Give each
thread its own controller; the robot it was built for may be shared.

>>> import numpy as np, xjoint
>>> robot = xjoint.Robot.preset("4j3c-force")
>>> eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
>>> ctrl = xjoint.Pctc(robot, outputs="xy", omega=12.0)
>>> f = ctrl.step(eq.alpha, np.zeros(4), robot.end_effector(eq.alpha)[:2])
>>> bool(np.allclose(f, eq.tensions, atol=1e-9))
True
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from .robot import Robot

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Diagnostics:
    """What the last step computed."""

    tensions: Array
    gamma: Array
    """Torque vector given to the tension distribution."""
    w: Array
    """Corrected acceleration of the (position-)controlled coordinates."""
    lam: float
    """Internal tension lambda_F along the null vector."""
    min_cable: int | None
    saturated: NDArray[np.bool_]
    """Cables clamped at f_max."""
    in_contact: bool


def _plain(value: Any) -> Any:
    """A setting as plain data for the core (NumPy arrays to lists, NumPy scalars to numbers)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


PerCoordinate = float | ArrayLike
"""A setting given per controlled coordinate: one number for all of them, or one each."""


class _Controller:
    """The common interface. The keyword settings are the keys of a scenario file's
    ``[controller]`` table, with the same defaults: one schema, the core's
    (``xjoint::control::config::SETTINGS``, :func:`controller_settings`), which builds the law;
    a test checks that every class's signature lists its kind's settings with their defaults."""

    _kind = ""

    def __init__(self, robot: Robot, settings: dict[str, Any]):
        self.robot = robot
        config = {"kind": self._kind, **{key: _plain(v) for key, v in settings.items() if v is not None}}
        self._native = _native.Controller(robot._native, config)
        self.outputs = self._native.outputs
        """The controlled coordinates ("" for the joint CTC, which controls the joints)."""
        self._f_desired: Array | None = None
        self._last: Diagnostics | None = None
        self._last_stale = False
        self._zeros = np.zeros(self._native.dim)

    @staticmethod
    def _vector(x: ArrayLike) -> Array:
        """A reference coordinate as a 1-D float array (an array is passed on as it is: the core
        reads it in place)."""
        a = np.asarray(x, dtype=float)
        return a if a.ndim == 1 else a.ravel()

    def _reference(self, reference: Any) -> tuple:
        """(q, q_dot, q_ddot, force) of a reference: a position, a tuple of three, or a dict."""
        force = self._f_desired
        if type(reference) is np.ndarray and reference.ndim == 1:  # a position held still, the loops' case
            return reference, self._zeros, self._zeros, force
        if isinstance(reference, Mapping):
            q = self._vector(reference["q"])
            qd = self._vector(reference.get("q_dot", self._zeros))
            qdd = self._vector(reference.get("q_ddot", self._zeros))
            if "force" in reference:
                force = np.atleast_1d(np.asarray(reference["force"], dtype=float))
            return q, qd, qdd, force
        if isinstance(reference, tuple):
            q, qd, qdd = (self._vector(x) for x in reference)
            return q, qd, qdd, force
        return self._vector(reference), self._zeros, self._zeros, force  # a position held still

    def step(self, alpha: ArrayLike, alpha_dot: ArrayLike, reference: Any, *, f_ext: ArrayLike | None = None,
             dt: float = 1e-3, out: Array | None = None) -> Array:
        """One control period: integrates the internal state over dt and returns the tensions [N]
        (written into ``out``, a float64 array of one value per cable, when given)."""
        q, qd, qdd, force = self._reference(reference)
        self._last, self._last_stale = None, False  # None if this step fails
        f = self._native.step(alpha, alpha_dot, q, qd, qdd, force=force, f_ext=f_ext, dt=dt, out=out)
        self._last_stale = True  # read from the core only when asked for (it costs more than the step)
        return f

    @property
    def last(self) -> Diagnostics | None:
        """Diagnostics of the last :meth:`step`: None before the first one or after a step that failed."""
        self._freeze_last()
        return self._last

    def _freeze_last(self) -> None:
        """Reads the last step's diagnostics from the core before anything else changes them."""
        if self._last_stale:
            self._last, self._last_stale = self.diagnostics(), False

    def output(self, alpha: ArrayLike, alpha_dot: ArrayLike, reference: Any, *, f_ext: ArrayLike | None = None,
               out: Array | None = None) -> Array:
        """Tensions from the current state, without integrating it (used by the analysis)."""
        self._freeze_last()
        q, qd, qdd, force = self._reference(reference)
        return self._native.output(alpha, alpha_dot, q, qd, qdd, force=force, f_ext=f_ext, out=out)

    def state_derivative(self, alpha: ArrayLike, alpha_dot: ArrayLike, reference: Any, *,
                         f_ext: ArrayLike | None = None) -> Array:
        """Continuous-time derivative of the internal state."""
        self._freeze_last()
        q, qd, qdd, force = self._reference(reference)
        return self._native.state_derivative(alpha, alpha_dot, q, qd, qdd, force=force, f_ext=f_ext)

    @property
    def state(self) -> Array:
        """Internal state (PID integrals; admittance reference q_r, q_r_dot then the integral)."""
        return np.asarray(self._native.state())

    @state.setter
    def state(self, value: ArrayLike) -> None:
        self._freeze_last()
        self._native.set_state(value)

    def reset(self) -> None:
        """Zero the integrators (and restart the admittance reference)."""
        self._freeze_last()
        self._native.reset()

    def diagnostics(self) -> Diagnostics:
        d = self._native.diagnostics()
        return Diagnostics(np.asarray(d["tensions"]), np.asarray(d["gamma"]), np.asarray(d["w"]), d["lam"],
                           d["min_cable"], np.asarray(d["saturated"], dtype=bool), d["in_contact"])

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.robot.name!r}, outputs={self.outputs!r})"


_COMMON = """
    The keywords are the keys of a scenario's ``[controller]`` table.

    Args:
        robot: the robot the law is computed on (its model).
        outputs: the controlled coordinates, letters among "x", "y", "g"; None: one fewer than the
            robot has cables ("x", "xy" or "xyg").
        omega: the PID from a triple pole at -omega [rad/s].
        kp, kd, ki: explicit PID gains, one per controlled coordinate (a number: the same for
            all); they replace omega's.
        f_min: the lowest cable tension [N].
        f_max: the highest cable tension [N]; None: not clamped."""

_FORCE = """
        force_outputs: the force-controlled coordinates (E_f), among the outputs; the others are
            position-controlled (E_p).
        kp_force, ki_force: the PI gains on the measured force error (seed 000 §V: 0.1 and 10).
        tangential_force: compensate the measured force along the position coordinates
            (friction along the wall).
        f_desired: the desired force on the robot along each force coordinate [N], the
            reference of the steps that give none; None: each step's reference gives it."""


class TaskCtc(_Controller):
    __doc__ = "Computed torque control in task space (seed 001 Eqs. 10-11).\n" + _COMMON

    _kind = "task-ctc"

    def __init__(self, robot: Robot, *, outputs: str | None = None, omega: float = 10.0, kp: PerCoordinate | None = None,
                 kd: PerCoordinate | None = None, ki: PerCoordinate | None = None, f_min: float = 10.0,
                 f_max: float | None = None):
        super().__init__(robot, dict(outputs=outputs, omega=omega, kp=kp, kd=kd, ki=ki, f_min=f_min, f_max=f_max))


class Pctc(_Controller):
    __doc__ = ("Pseudo computed torque control (seed 001 Eqs. 30-32); f_ext is compensated when given "
               "(seed 000 Eq. 34).\n" + _COMMON)

    _kind = "pctc"

    def __init__(self, robot: Robot, *, outputs: str | None = None, omega: float = 10.0, kp: PerCoordinate | None = None,
                 kd: PerCoordinate | None = None, ki: PerCoordinate | None = None, f_min: float = 10.0,
                 f_max: float | None = None):
        super().__init__(robot, dict(outputs=outputs, omega=omega, kp=kp, kd=kd, ki=ki, f_min=f_min, f_max=f_max))


class _ForceController(_Controller):
    """A controller with force-controlled coordinates: the desired force of the steps that give none."""

    def _keep_desired_force(self, force_outputs: str, f_desired: PerCoordinate | None) -> None:
        if f_desired is None:
            return
        f = np.atleast_1d(np.asarray(f_desired, dtype=float))
        self._f_desired = np.full(len(force_outputs), f[0]) if f.size == 1 else f  # the core checked its size

    @property
    def f_desired(self) -> Array | None:
        """The desired force along each force coordinate [N] of the steps whose reference gives
        none; None: each step's reference gives it."""
        return None if self._f_desired is None else self._f_desired.copy()


class Phfmc(_ForceController):
    __doc__ = ("Pseudo hybrid force/motion control (seed 000 Eqs. 7-12): PID on the position "
               "coordinates, PI on the measured force along the force coordinates.\n" + _COMMON + _FORCE)

    _kind = "phfmc"

    def __init__(self, robot: Robot, *, outputs: str | None = None, omega: float = 12.0, kp: PerCoordinate | None = None,
                 kd: PerCoordinate | None = None, ki: PerCoordinate | None = None, f_min: float = 10.0,
                 f_max: float | None = None,
                 force_outputs: str = "x", kp_force: PerCoordinate = 0.1, ki_force: PerCoordinate = 10.0,
                 tangential_force: bool = False, f_desired: PerCoordinate | None = None):
        super().__init__(robot, dict(outputs=outputs, omega=omega, kp=kp, kd=kd, ki=ki, f_min=f_min, f_max=f_max,
                                     force_outputs=force_outputs, kp_force=kp_force, ki_force=ki_force,
                                     tangential_force=tangential_force, f_desired=f_desired))
        self._keep_desired_force(force_outputs, f_desired)


class ContactSupervisor(_ForceController):
    __doc__ = ("PCTC until the measured force along the wall normal exceeds ``contact_threshold``, "
               "then PHFMC; back to PCTC when the desired position leaves the wall (seed 000 §V-B). "
               "The gains are one per controlled coordinate (its PCTC's); its PHFMC takes those of "
               "the position-controlled coordinates.\n" + _COMMON + _FORCE + """
        contact_threshold: contact when the measured normal force exceeds this [N].
        wall_normal_sign: +1 when the robot is on the + side of the wall (a wall on its left).""")

    _kind = "contact-supervisor"

    def __init__(self, robot: Robot, *, outputs: str | None = None, omega: float = 12.0, kp: PerCoordinate | None = None,
                 kd: PerCoordinate | None = None, ki: PerCoordinate | None = None, f_min: float = 10.0,
                 f_max: float | None = None,
                 force_outputs: str = "x", kp_force: PerCoordinate = 0.1, ki_force: PerCoordinate = 10.0,
                 tangential_force: bool = False, f_desired: PerCoordinate | None = None, contact_threshold: float = 0.5,
                 wall_normal_sign: float = 1.0):
        super().__init__(robot, dict(outputs=outputs, omega=omega, kp=kp, kd=kd, ki=ki, f_min=f_min, f_max=f_max,
                                     force_outputs=force_outputs, kp_force=kp_force, ki_force=ki_force,
                                     tangential_force=tangential_force, f_desired=f_desired,
                                     contact_threshold=contact_threshold, wall_normal_sign=wall_normal_sign))
        self._keep_desired_force(force_outputs, f_desired)

    @property
    def in_contact(self) -> bool:
        return bool(self._native.diagnostics()["in_contact"])


class Admittance(_Controller):
    __doc__ = ("Admittance control on PCTC (seed 000 Eqs. 32-35) with diagonal M_d, D_d, K_d. Wall "
               "mode: a desired position beyond the wall; cobot mode (:meth:`cobot`): ``k_d=0`` and a "
               "constant desired position.\n" + _COMMON + """
        m_d, d_d, k_d: the desired inertia [kg], damping [N s/m] and stiffness [N/m], a number or
            one per coordinate.""")

    _kind = "admittance"

    def __init__(self, robot: Robot, *, outputs: str | None = None, omega: float = 10.0, kp: PerCoordinate | None = None,
                 kd: PerCoordinate | None = None, ki: PerCoordinate | None = None, f_min: float = 10.0,
                 f_max: float | None = None,
                 m_d: PerCoordinate = 1.0, d_d: PerCoordinate = 40.0, k_d: PerCoordinate = 100.0):
        super().__init__(robot, dict(outputs=outputs, omega=omega, kp=kp, kd=kd, ki=ki, f_min=f_min, f_max=f_max,
                                     m_d=m_d, d_d=d_d, k_d=k_d))
        params = self._native.admittance
        assert params is not None  # an admittance has them
        self.m_d, self.d_d, self.k_d = (np.asarray(v, dtype=float) for v in params)
        """M_d, D_d, K_d per coordinate, as the core resolved them."""

    @classmethod
    def cobot(cls, robot: Robot, *, m_d: PerCoordinate = 2.0, d_d: PerCoordinate = 40.0,
              **settings: Any) -> Admittance:
        """Cobot mode (seed 000 §IV-B-2): K_d = 0, the end effector follows the user's force with
        the desired inertia M_d and damping D_d (2 I and 40 I in seed 000 Fig. 8); the other
        settings as for the constructor."""
        return cls(robot, m_d=m_d, d_d=d_d, k_d=0.0, **settings)


class JointCtc(_Controller):
    """Joint-space CTC of the fully actuated robot (seed 003 Eqs. 59-66): the reference is the
    desired joint motion.

    The keywords are the keys of a scenario's ``[controller]`` table.

    Args:
        robot: the robot the law is computed on (its model).
        omega: the PID from a triple pole at -omega [rad/s] (seed 003 §7: 11).
        kp, kd, ki: explicit PID gains, one per joint (a number: the same for all).
        f_min: the lowest cable tension [N] (seed 003 §6.2: 2).
        f_max: the highest cable tension [N]; None: not clamped.
        friction_compensation: compensate the motors' dry friction (seed 003 tests 2-3).
        coriolis: the Coriolis terms in the computed torque (seed 003 Eq. 66).
        t_min: t_min of the friction-aware minimum tension (seed 003 Eq. 64) [N]."""

    _kind = "joint-ctc"

    def __init__(self, robot: Robot, *, omega: float = 11.0, kp: PerCoordinate | None = None, kd: PerCoordinate | None = None,
                 ki: PerCoordinate | None = None,
                 f_min: float = 2.0, f_max: float | None = None, friction_compensation: bool = True,
                 coriolis: bool = False, t_min: float = 8.5):
        super().__init__(robot, dict(omega=omega, kp=kp, kd=kd, ki=ki, f_min=f_min, f_max=f_max,
                                     friction_compensation=friction_compensation, coriolis=coriolis, t_min=t_min))


def controller_settings() -> list[dict[str, Any]]:
    """The schema of a controller's settings, the core's (shared by these classes, the scenario
    files' ``[controller]`` tables, the command line and the C ABI): one dict per setting with
    ``name``, ``type`` ("number", "numbers": one or one per coordinate, "word", "flag"), ``doc``
    and ``defaults`` (controller kind -> default: None is unset, "robot" for the outputs, which
    follow the robot's cable count), for the kinds that take it.

    >>> s = {d["name"]: d for d in controller_settings()}
    >>> s["omega"]["defaults"]["phfmc"], s["f_min"]["defaults"]["joint-ctc"]
    (12.0, 2.0)
    """
    return _native.controller_settings()


#: The controllers by kind, the one name each has in Python, scenario files and the command line
#: (each class takes its kind's settings as keywords).
CONTROLLERS: dict[str, Callable[..., _Controller]] = {
    cls._kind: cls for cls in (TaskCtc, Pctc, Phfmc, Admittance, ContactSupervisor, JointCtc)
}

__all__ = ["controller_settings", "Diagnostics", "PerCoordinate", "TaskCtc", "Pctc", "Phfmc", "ContactSupervisor",
"Admittance", "JointCtc", "CONTROLLERS"]

"""Controllers: NumPy wrappers over the core's allocation-free laws, one class per kind
(:data:`CONTROLLERS`: "task-ctc" :class:`TaskCtc`, "pctc" :class:`Pctc`, "phfmc"
:class:`Phfmc`, "admittance" :class:`Admittance`, "contact-supervisor"
:class:`ContactSupervisor`, "joint-ctc" :class:`JointCtc`). Their constructors hold the
default gains and limits; scenario files and the command line pass on only what they are given.

Every controller is built as ``Cls(robot, *, outputs="xy", omega=10.0,
f_min=10.0, f_max=None, ...)`` and stepped with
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

from collections.abc import Mapping, Sequence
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


class _Controller:
    """The common interface. The keyword settings are the keys of a scenario file's
    ``[controller]`` table and go to the core's parser (``xjoint::ControllerConfig``): what is
    left out, or None, takes the core's default for the kind (listed in each class's doc)."""

    _kind = ""

    def __init__(self, robot: Robot, **settings: Any):
        self.robot = robot
        config = {"kind": self._kind, **{key: _plain(v) for key, v in settings.items() if v is not None}}
        self._native = _native.Controller(robot._native, config)
        self.outputs = self._native.outputs
        """The controlled coordinates ("" for the joint CTC, which controls the joints)."""
        self._f_desired: list[float] | None = None
        self._last: Diagnostics | None = None
        self._last_stale = False
        self._zeros = [0.0] * self._native.dim

    def _reference(self, reference: ArrayLike | Sequence[ArrayLike] | Mapping[str, ArrayLike]) -> tuple:
        dim = self._native.dim
        force = self._f_desired
        if isinstance(reference, Mapping):
            q = np.asarray(reference["q"], dtype=float)
            qd = np.asarray(reference.get("q_dot", np.zeros(dim)), dtype=float)
            qdd = np.asarray(reference.get("q_ddot", np.zeros(dim)), dtype=float)
            if "force" in reference:
                force = np.atleast_1d(np.asarray(reference["force"], dtype=float)).tolist()
        elif isinstance(reference, tuple):
            q, qd, qdd = (np.asarray(x, dtype=float) for x in reference)
        else:  # a position held still: no arrays built for its zero rates
            return np.asarray(reference, dtype=float).ravel().tolist(), self._zeros, self._zeros, force
        return q.ravel().tolist(), qd.ravel().tolist(), qdd.ravel().tolist(), force

    def step(self, alpha: ArrayLike, alpha_dot: ArrayLike, reference: Any, *, f_ext: ArrayLike | None = None,
             dt: float = 1e-3) -> Array:
        """One control period: integrates the internal state over dt and returns the tensions [N]."""
        q, qd, qdd, force = self._reference(reference)
        fe = None if f_ext is None else np.asarray(f_ext, dtype=float).tolist()
        self._last, self._last_stale = None, False  # None if this step fails
        f = self._native.step(np.asarray(alpha, float).tolist(), np.asarray(alpha_dot, float).tolist(), q, qd, qdd,
                              force=force, f_ext=fe, dt=dt)
        self._last_stale = True  # read from the core only when asked for (it costs more than the step)
        return np.asarray(f)

    @property
    def last(self) -> Diagnostics | None:
        """Diagnostics of the last :meth:`step`: None before the first one or after a step that failed."""
        self._freeze_last()
        return self._last

    def _freeze_last(self) -> None:
        """Reads the last step's diagnostics from the core before anything else changes them."""
        if self._last_stale:
            self._last, self._last_stale = self.diagnostics(), False

    def output(self, alpha: ArrayLike, alpha_dot: ArrayLike, reference: Any, *, f_ext: ArrayLike | None = None) -> Array:
        """Tensions from the current state, without integrating it (used by the analysis)."""
        self._freeze_last()
        q, qd, qdd, force = self._reference(reference)
        fe = None if f_ext is None else np.asarray(f_ext, dtype=float).tolist()
        return np.asarray(self._native.output(np.asarray(alpha, float).tolist(), np.asarray(alpha_dot, float).tolist(),
                                              q, qd, qdd, force=force, f_ext=fe))

    def state_derivative(self, alpha: ArrayLike, alpha_dot: ArrayLike, reference: Any, *,
                         f_ext: ArrayLike | None = None) -> Array:
        """Continuous-time derivative of the internal state."""
        self._freeze_last()
        q, qd, qdd, force = self._reference(reference)
        fe = None if f_ext is None else np.asarray(f_ext, dtype=float).tolist()
        return np.asarray(self._native.state_derivative(np.asarray(alpha, float).tolist(),
                                                        np.asarray(alpha_dot, float).tolist(), q, qd, qdd,
                                                        force=force, f_ext=fe))

    @property
    def state(self) -> Array:
        """Internal state (PID integrals; admittance reference q_r, q_r_dot then the integral)."""
        return np.asarray(self._native.state())

    @state.setter
    def state(self, value: ArrayLike) -> None:
        self._freeze_last()
        self._native.set_state(np.asarray(value, dtype=float).tolist())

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


_COMMON = """``outputs``: the controlled coordinates, letters among "x", "y", "g" (default "xy");
    ``omega``: the PID from a triple pole at -omega (default 10 rad/s), or explicit ``kp``, ``kd``,
    ``ki`` (one per coordinate); ``f_min`` (default 10 N) and ``f_max`` (default none) bound the tensions."""


class TaskCtc(_Controller):
    __doc__ = "Computed torque control in task space (seed 001 Eqs. 10-11).\n\n    " + _COMMON

    _kind = "task-ctc"


class Pctc(_Controller):
    __doc__ = ("Pseudo computed torque control (seed 001 Eqs. 30-32); f_ext is compensated when given "
               "(seed 000 Eq. 34).\n\n    " + _COMMON)

    _kind = "pctc"


class Phfmc(_Controller):
    """Pseudo hybrid force/motion control (seed 000 Eqs. 7-12).

    ``force_outputs``: the force-controlled coordinates (E_f, default "x"), the others of
    ``outputs`` are position-controlled (E_p, PID from ``omega``, default 12 rad/s); PI on the
    measured force with ``kp_force`` and ``ki_force`` (default 0.1 and 10, seed 000 §V).
    ``f_desired``: desired force on the robot along each force coordinate, used when the
    reference gives none. ``tangential_force=True`` compensates the measured force along the
    position coordinates (friction along the wall). ``f_min``, ``f_max`` as for :class:`Pctc`.
    """

    _kind = "phfmc"

    def __init__(self, robot: Robot, *, f_desired: float | ArrayLike | None = None, **settings: Any):
        super().__init__(robot, **settings)
        if f_desired is not None:
            self._f_desired = np.atleast_1d(np.asarray(f_desired, dtype=float)).tolist()


class ContactSupervisor(Phfmc):
    """PCTC until the measured force along the wall normal exceeds ``contact_threshold``
    (default 0.5 N), then PHFMC; back to PCTC when the desired position leaves the wall
    (seed 000 §V-B). ``wall_normal_sign`` = +1 (default) when the workspace is on the + side of
    the wall (a wall on the left). Settings as for :class:`Phfmc`; explicit gains ``kp``, ``kd``,
    ``ki``: one per controlled coordinate (its PCTC); its PHFMC takes those of the
    position-controlled coordinates."""

    _kind = "contact-supervisor"

    @property
    def in_contact(self) -> bool:
        return bool(self._native.diagnostics()["in_contact"])


class Admittance(_Controller):
    """Admittance control on PCTC (seed 000 Eqs. 32-35) with diagonal M_d, D_d, K_d (``m_d``,
    ``d_d``, ``k_d``: a number or one per coordinate; default 1, 40, 100). Wall mode: a desired
    position beyond the wall; cobot mode (:meth:`cobot`): ``k_d=0`` and a constant desired
    position. Other settings as for :class:`Pctc`."""

    _kind = "admittance"

    def __init__(self, robot: Robot, **settings: Any):
        super().__init__(robot, **settings)
        params = self._native.admittance
        assert params is not None  # an admittance has them
        self.m_d, self.d_d, self.k_d = (np.asarray(v, dtype=float) for v in params)
        """M_d, D_d, K_d per coordinate, as the core resolved them."""

    @classmethod
    def cobot(cls, robot: Robot, *, m_d: float | ArrayLike = 2.0, d_d: float | ArrayLike = 40.0,
              **settings: Any) -> Admittance:
        """Cobot mode (seed 000 §IV-B-2): K_d = 0, the end effector follows the user's force with
        the desired inertia M_d and damping D_d (2 I and 40 I in seed 000 Fig. 8)."""
        return cls(robot, m_d=m_d, d_d=d_d, k_d=0.0, **settings)


class JointCtc(_Controller):
    """Joint-space CTC of the fully actuated robot (seed 003 Eqs. 59-66): the reference is the
    desired joint motion. ``omega`` (default 11 rad/s) or ``kp``, ``kd``, ``ki`` per joint;
    ``friction_compensation`` of the motor dry friction (default true, tests 2-3); ``coriolis``
    terms (default false, Eq. 66); the friction-aware minimum tension of Eq. 65 with ``t_min``
    (default 8.5 N); ``f_min`` (default 2 N) and the ``f_max`` clamp."""

    _kind = "joint-ctc"


#: The controllers by kind, the one name each has in Python, scenario files and the command line.
CONTROLLERS: dict[str, type[_Controller]] = {
    cls._kind: cls for cls in (TaskCtc, Pctc, Phfmc, Admittance, ContactSupervisor, JointCtc)
}

__all__ = ["Diagnostics", "TaskCtc", "Pctc", "Phfmc", "ContactSupervisor", "Admittance", "JointCtc", "CONTROLLERS"]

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


def _opt_list(v: float | ArrayLike | None, n: int) -> list[float] | None:
    if v is None:
        return None
    a = np.asarray(v, dtype=float)
    return [float(a)] * n if a.ndim == 0 else a.tolist()


class _Controller:
    _kind = ""

    def __init__(self, robot: Robot, *, outputs: str = "xy", omega: float = 10.0, f_min: float = 10.0,
                 f_max: float | None = None, kp: ArrayLike | None = None, kd: ArrayLike | None = None,
                 ki: ArrayLike | None = None, **law: Any):
        self.robot = robot
        self.outputs = outputs
        dim = robot.n_joints if self._kind == "joint-ctc" else len(outputs)
        # a PHFMC has gains on its position-controlled coordinates; a supervisor one per controlled
        # coordinate (its PHFMC takes those of the position-controlled ones)
        gain_dim = dim - len(law.get("force_outputs", "")) if self._kind == "phfmc" else dim
        self._native = _native.Controller(
            robot._native, self._kind, outputs=outputs, omega=omega, f_min=f_min, f_max=f_max,
            kp=_opt_list(kp, gain_dim), kd=_opt_list(kd, gain_dim), ki=_opt_list(ki, gain_dim), **law,
        )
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


class TaskCtc(_Controller):
    """Computed torque control in task space (seed 001 Eqs. 10-11) on any of "x", "y", "g"."""

    _kind = "task-ctc"


class Pctc(_Controller):
    """Pseudo computed torque control (seed 001 Eqs. 30-32); f_ext is compensated when given (seed 000 Eq. 34)."""

    _kind = "pctc"


class Phfmc(_Controller):
    """Pseudo hybrid force/motion control (seed 000 Eqs. 7-12).

    ``force_outputs``: the force-controlled coordinates (E_f), the others of
    ``outputs`` are position-controlled (E_p, PID from ``omega``); PI on the
    measured force with ``kp_force`` and ``ki_force`` (seed 000: 0.1 and 10).
    ``f_desired``: desired force on the robot along each force coordinate, used
    when the reference gives none. ``tangential_force=True`` compensates the
    measured force along the position coordinates (friction along the wall).
    """

    _kind = "phfmc"

    def __init__(self, robot: Robot, *, outputs: str = "xy", force_outputs: str = "x", omega: float = 12.0,
                 kp_force: float | ArrayLike = 0.1, ki_force: float | ArrayLike = 10.0,
                 f_desired: float | ArrayLike | None = None, tangential_force: bool = False, **kwargs: Any):
        nf = len(force_outputs)
        super().__init__(robot, outputs=outputs, omega=omega, force_outputs=force_outputs,
                         kp_force=_opt_list(kp_force, nf), ki_force=_opt_list(ki_force, nf),
                         tangential_force=tangential_force, **kwargs)
        self._f_desired = _opt_list(f_desired, nf)


class ContactSupervisor(Phfmc):
    """PCTC until the measured force along the wall normal exceeds ``contact_threshold``,
    then PHFMC; back to PCTC when the desired position leaves the wall (seed 000 §V-B).
    ``wall_normal_sign`` = +1 when the workspace is on the + side of the wall (a wall on the left).
    Explicit gains ``kp``, ``kd``, ``ki``: one per controlled coordinate (its PCTC); its PHFMC takes
    those of the position-controlled coordinates."""

    _kind = "contact-supervisor"

    def __init__(self, robot: Robot, *, contact_threshold: float = 0.5, wall_normal_sign: float = 1.0, **kwargs: Any):
        super().__init__(robot, contact_threshold=contact_threshold, wall_normal_sign=wall_normal_sign, **kwargs)

    @property
    def in_contact(self) -> bool:
        return bool(self._native.diagnostics()["in_contact"])


class Admittance(_Controller):
    """Admittance control on PCTC (seed 000 Eqs. 32-35) with diagonal M_d, D_d, K_d.
    Wall mode: a desired position beyond the wall; cobot mode: ``k_d=0`` and a constant desired position."""

    _kind = "admittance"

    def __init__(self, robot: Robot, *, outputs: str = "xy", m_d: float | ArrayLike = 1.0, d_d: float | ArrayLike = 40.0,
                 k_d: float | ArrayLike = 100.0, **kwargs: Any):
        n = len(outputs)
        super().__init__(robot, outputs=outputs, m_d=_opt_list(m_d, n), d_d=_opt_list(d_d, n), k_d=_opt_list(k_d, n),
                         **kwargs)
        self.m_d, self.d_d, self.k_d = (np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy() for v in (m_d, d_d, k_d))

    @classmethod
    def cobot(cls, robot: Robot, *, m_d: float | ArrayLike = 2.0, d_d: float | ArrayLike = 40.0,
              **kwargs: Any) -> Admittance:
        """Cobot mode (seed 000 §IV-B-2): K_d = 0, the end effector follows the user's force with
        the desired inertia M_d and damping D_d (default 2 I and 40 I, seed 000 Fig. 8)."""
        return cls(robot, m_d=m_d, d_d=d_d, k_d=0.0, **kwargs)


class JointCtc(_Controller):
    """Joint-space CTC of the fully actuated robot (seed 003 Eqs. 59-66): the reference is the
    desired joint motion; friction compensation (tests 2-3), the friction-aware minimum tension
    of Eq. 65 with ``t_min`` and the f_max clamp."""

    _kind = "joint-ctc"

    def __init__(self, robot: Robot, *, omega: float = 11.0, f_min: float = 2.0, friction_compensation: bool = True,
                 coriolis: bool = False, t_min: float = 8.5, **kwargs: Any):
        super().__init__(robot, outputs="", omega=omega, f_min=f_min, friction_compensation=friction_compensation,
                         coriolis=coriolis, t_min=t_min, **kwargs)


#: The controllers by kind, the one name each has in Python, scenario files and the command line.
CONTROLLERS: dict[str, type[_Controller]] = {
    cls._kind: cls for cls in (TaskCtc, Pctc, Phfmc, Admittance, ContactSupervisor, JointCtc)
}

__all__ = ["Diagnostics", "TaskCtc", "Pctc", "Phfmc", "ContactSupervisor", "Admittance", "JointCtc", "CONTROLLERS"]

"""Contact along the body: obstacles, the robot's bodies as capsules, the contacts of a pose
(gaps, points, normals, Jacobians, the compliant law's forces), the rest pose with bodies
resting on obstacles, the minimum tensions with supports, a passive plant run that logs
the contact forces, and the closed loop linearised at a supported equilibrium. The model
and its limits are on the docs' page ``contact``.

Obstacles are the ``[[obstacles]]`` tables of a robot file, or the same tables as dicts:
``{"shape": "circle", "center": [x, y], "radius": r}``, ``"half-plane"`` (``point``,
``normal``), ``"capsule"`` (``a``, ``b``, ``radius``), ``"segment"`` (``a``, ``b``), ``"box"``
(``center``, ``half_extents``, ``angle_deg``).

>>> import xjoint
>>> from xjoint import contact
>>> robot = xjoint.Robot.preset("2j2c")
>>> disc = [{"shape": "circle", "center": [0.05, 0.05], "radius": 0.01}]
>>> pose = contact.supported_pose(robot, obstacles=disc)
>>> bool(pose.residual < 1e-9 and pose.min_gap > -1e-12)
True
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from .control import _Controller
from .stability import _reference_at

if TYPE_CHECKING:
    from .robot import Robot

Array = NDArray[np.float64]
Obstacles = Sequence[Mapping[str, Any]] | None


@dataclass(frozen=True)
class ContactParams:
    """The contact law and the bodies' shapes. Per contact of gap g < 0, normal velocity
    v_n and tangential velocity v_t: f_n = max(0, k (-g) - c v_n), f_t = -mu f_n tanh(v_t / v_eps)."""

    stiffness: float = 2e4
    """Normal stiffness k [N/m]."""
    damping: float = 20.0
    """Normal damping c [N s/m]."""
    friction: float = 0.3
    """Coulomb coefficient mu."""
    slip_velocity: float = 1e-3
    """v_eps [m/s]: below it friction is a viscous damping mu f_n / v_eps (it holds nothing still)."""
    bar_radius: float = 0.004
    """Radius of the bars' capsules [m]."""
    ee_radius: float = 0.01
    """Radius of the end effector's circle [m] (0: none)."""
    pulleys: bool = True
    """The top-bar pulleys as circles of the robot's pulley radius."""


def _params(params: ContactParams | None) -> dict[str, Any] | None:
    return None if params is None else asdict(params)


def _obstacles(obstacles: Obstacles) -> list[dict[str, Any]] | None:
    return None if obstacles is None else [dict(o) for o in obstacles]


@dataclass(frozen=True)
class Contact:
    """One contact (or near contact) of a body with an obstacle."""

    body: int
    label: str
    obstacle: int
    feature: int
    gap: float
    normal: Array
    point: Array
    normal_velocity: float
    tangential_velocity: float
    normal_force: float
    tangential_force: float
    force: Array
    jacobian: Array
    """2 x n: the Jacobian of the contact point on the body's surface."""
    normal_jacobian: Array
    """n: the gradient of the gap in alpha (n^T J)."""


@dataclass(frozen=True)
class Support:
    """The normal force of one support on the robot."""

    body: int
    label: str
    obstacle: int
    feature: int
    gap: float
    point: Array
    normal: Array
    force: float


@dataclass(frozen=True)
class SupportedPose:
    """A rest pose on supports: the pose, the candidate contacts with their forces, the force
    balance residual [N m], the complementarity ``max |lambda g|`` and the smallest gap [m]."""

    alpha: Array
    supports: list[Support]
    residual: float
    complementarity: float
    min_gap: float
    iterations: int


@dataclass(frozen=True)
class SupportedTensions:
    """The minimum tensions holding a supported pose, the supports' forces and the residual [N m]."""

    tensions: Array
    supports: list[Support]
    residual: float


@dataclass(frozen=True)
class ContactRun:
    """A passive plant run with body contacts: per logged step the time, the joint angles and
    rates, the force of each obstacle on the robot (f_x, f_y per obstacle), the number of
    penetrating contacts and the plant substeps taken; ``stopped``: why it stopped early."""

    t: Array
    alpha: Array
    alpha_dot: Array
    obstacle_forces: Array
    contacts: NDArray[np.int64]
    substeps: NDArray[np.int64]
    stopped: str | None


def bodies(robot: Robot, params: ContactParams | None = None) -> list[dict[str, Any]]:
    """The robot's bodies for contact, in the order contacts name them: label, radius, circle."""
    return _native.contact_bodies(robot._native, contact=_params(params))


def contacts(
    robot: Robot,
    alpha: ArrayLike,
    alpha_dot: ArrayLike | None = None,
    *,
    obstacles: Obstacles = None,
    params: ContactParams | None = None,
    margin: float = 0.0,
) -> list[Contact]:
    """The contacts with a gap below ``margin`` [m] at (alpha, alpha_dot); ``obstacles``:
    the robot's ``[[obstacles]]`` when None."""
    raw = _native.contact_points(
        robot._native, alpha, alpha_dot, obstacles=_obstacles(obstacles), contact=_params(params), margin=margin
    )
    return [Contact(**c) for c in raw]


def supported_pose(
    robot: Robot,
    tensions: ArrayLike | None = None,
    start: ArrayLike | None = None,
    *,
    obstacles: Obstacles = None,
    params: ContactParams | None = None,
    margin: float | None = None,
) -> SupportedPose:
    """The rest pose under constant tensions (default none) with bodies resting on the
    obstacles: min Phi subject to every gap >= 0, the supports' forces its multipliers."""
    raw = _native.supported_pose(
        robot._native, tensions, start, obstacles=_obstacles(obstacles), contact=_params(params), margin=margin
    )
    raw["supports"] = [Support(**s) for s in raw["supports"]]
    return SupportedPose(**raw)


def supported_tensions(
    robot: Robot,
    alpha: ArrayLike,
    pushes: Sequence[tuple[int, int, float]] = (),
    *,
    obstacles: Obstacles = None,
    params: ContactParams | None = None,
    f_min: float | None = None,
    f_max: float | None = None,
    touch_tolerance: float | None = None,
) -> SupportedTensions:
    """The minimum tensions (least squares) holding ``alpha`` with the touching contacts as
    supports; ``pushes``: (body, obstacle, normal force [N]) set on some contacts."""
    raw = _native.supported_tensions(
        robot._native,
        alpha,
        list(pushes),
        obstacles=_obstacles(obstacles),
        contact=_params(params),
        f_min=f_min,
        f_max=f_max,
        touch_tolerance=touch_tolerance,
    )
    raw["supports"] = [Support(**s) for s in raw["supports"]]
    return SupportedTensions(**raw)


def simulate_contact(
    robot: Robot,
    alpha0: ArrayLike,
    alpha_dot0: ArrayLike | None = None,
    tensions: ArrayLike | None = None,
    *,
    duration: float,
    step: float = 1e-3,
    obstacles: Obstacles = None,
    params: ContactParams | None = None,
) -> ContactRun:
    """The rigid-cable plant (RK4 with the contact step control) from (alpha0, alpha_dot0)
    under constant tensions, logged every ``step`` [s]."""
    raw = _native.simulate_contact(
        robot._native,
        alpha0,
        alpha_dot0,
        tensions,
        duration=duration,
        step=step,
        obstacles=_obstacles(obstacles),
        contact=_params(params),
    )
    return ContactRun(**raw)


@dataclass(frozen=True)
class SupportedLinearization:
    """The closed loop linearised at a supported equilibrium (:func:`linearize_supported`):
    dx/dt = A x for small deviations of x = [q, q_dot, controller state], q the joint angles
    (``model="compliant"``) or the reduced coordinates xi on the active contacts' manifold
    (``"constrained"``, alpha = alpha* + tangent xi to first order); the equilibrium (joint
    angles, controller state), its active contacts with their normal forces, the largest state
    rate left there and the Newton steps taken."""

    A: Array
    states: list[str]
    alpha: Array
    state: Array
    supports: list[Support]
    tangent: Array
    residual: float
    iterations: int
    model: str

    @property
    def poles(self) -> NDArray[np.complex128]:
        """The eigenvalues of A [1/s]."""
        return np.linalg.eigvals(self.A).astype(np.complex128)

    @property
    def max_real(self) -> float:
        """The largest real part of the poles (< 0: the supported pose is stable)."""
        return float(np.max(self.poles.real))


def linearize_supported(
    robot: Robot,
    controller: _Controller,
    alpha: ArrayLike,
    *,
    reference: Any = None,
    state: ArrayLike | None = None,
    model: str = "compliant",
    obstacles: Obstacles = None,
    params: ContactParams | None = None,
    force_sensor: Sequence[int] | None = None,
    obstacle_sensor: int | None = None,
    force_reference: ArrayLike | None = None,
    touch: float = 1e-4,
    eps: float = 1e-6,
) -> SupportedLinearization:
    """The closed loop of ``controller`` on ``robot`` with its bodies resting on obstacles,
    linearised at its supported equilibrium (the analogue of :func:`xjoint.linearize` with body
    contacts). The equilibrium is found by Newton's method from ``alpha`` and the controller
    ``state`` (default zeros) under ``reference`` (held; default: the joint angles ``alpha`` for a
    joint-space law, else the end-effector coordinates there) and ``force_reference`` (default the
    controller's ``f_desired``).

    ``model="compliant"``: the active contacts as the plant's contact law (``params``);
    ``"constrained"``: as holonomic constraints, the contacts with a gap below ``touch`` [m] at
    ``alpha`` held closed (reduced coordinates), their forces Lagrange multipliers (an error when
    one would pull). The controller's force sensor measures ``obstacle_sensor``'s force or the
    contacts of the bodies ``force_sensor``, else nothing (no end-effector contact here).
    ``obstacles``: the robot's ``[[obstacles]]`` when None."""
    alpha0 = np.asarray(alpha, dtype=float)
    nat = controller._native
    controller._freeze_last()  # the linearisation runs the controller's own code
    if reference is None:
        reference = _reference_at(robot, controller, alpha0)
    q, qd, qdd, force = controller._reference(reference)
    if force_reference is not None:
        force = np.atleast_1d(np.asarray(force_reference, dtype=float))
    state0 = np.zeros(nat.n_state) if state is None else np.asarray(state, dtype=float)
    raw = _native.linearize_supported(
        robot._native, nat, alpha0, state0, q, qd, qdd, force=force, model=model, obstacles=_obstacles(obstacles),
        contact=_params(params), force_sensor=None if force_sensor is None else [int(b) for b in force_sensor],
        obstacle_sensor=obstacle_sensor, touch=touch, eps=eps)
    return SupportedLinearization(
        A=np.asarray(raw["a"]), states=list(raw["states"]), alpha=raw["alpha"], state=raw["state"],
        supports=[Support(**s) for s in raw["supports"]], tangent=np.asarray(raw["tangent"]),
        residual=float(raw["residual"]), iterations=int(raw["iterations"]), model=model)


class LinkAdmittance(_Controller):
    """Admittance control of a link's contact force (seed 000 Eq. 33 along the contact normal)
    on top of the joint-space CTC of a fully actuated robot (seed 003 Eqs. 59-66): the link
    pushes an obstacle with a set force. Core: ``xjoint::control::LinkAdmittance``.

    The coordinate is u = n . p(alpha), p the point at ``s`` along the core segment of ``body``
    (an index into :func:`bodies`) and n the contact ``normal`` from the obstacle to the link.
    The reference of :func:`xjoint.simulate` is the desired joint motion alpha_d; its
    ``force_reference`` (or ``f_desired``) the desired force [N] of the obstacle on the link
    along n (the push). The admittance offset e of u follows M_d e'' + D_d e' + K_d e =
    n . f - f_d, f the measured force on the link (run with ``obstacle_sensor=k``, the pushed
    obstacle's force on the robot, or ``force_sensor=[body, ...]``), and moves the joint reference
    by J_u^+ e; with ``k_d=0`` a rest holds n . f = f_d.

    Args:
        robot: a fully actuated robot (n_cables = n_joints + 1).
        body, s, normal: the link point and the direction the obstacle pushes it.
        m_d, d_d, k_d: the admittance's inertia [kg], damping [N s/m], stiffness [N/m].
        omega: the joint CTC's PID from a triple pole at -omega [rad/s].
        f_min, f_max, t_min: the tension bounds of the joint CTC [N].
        coriolis, friction_compensation: the joint CTC's Coriolis and friction terms.
        f_desired: the set push [N] used when the run gives no ``force_reference``.
        params: the bodies' shapes (:class:`ContactParams`), as in the run's contact model."""

    def __init__(self, robot: Robot, body: int, normal: ArrayLike, *, s: float = 1.0, m_d: float = 5.0,
                 d_d: float = 400.0, k_d: float = 0.0, omega: float = 30.0, f_min: float = 2.0,
                 f_max: float | None = None, t_min: float = 0.0, coriolis: bool = True,
                 friction_compensation: bool = False, f_desired: float | None = None,
                 params: ContactParams | None = None):
        nx, ny = (float(v) for v in np.ravel(np.asarray(normal, dtype=float)))
        self.robot = robot
        self._native = _native.link_admittance(
            robot._native, int(body), (nx, ny), s=s, m_d=m_d, d_d=d_d, k_d=k_d, omega=omega, f_min=f_min,
            f_max=f_max, t_min=t_min, friction_compensation=friction_compensation, coriolis=coriolis,
            contact=_params(params))
        self.outputs = ""
        self._f_desired = None if f_desired is None else np.array([float(f_desired)])
        self._last = None
        self._last_stale = False
        self._zeros = np.zeros(self._native.dim)


__all__: Sequence[str] = [
    "LinkAdmittance",
    "ContactParams",
    "Contact",
    "Support",
    "SupportedPose",
    "SupportedTensions",
    "ContactRun",
    "SupportedLinearization",
    "bodies",
    "contacts",
    "supported_pose",
    "supported_tensions",
    "simulate_contact",
    "linearize_supported",
]

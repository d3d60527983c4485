"""The :class:`Robot` of the Python API: NumPy in and out, radians, SI units.

Every computation runs in the Rust core (``xjoint._native``); this module only
converts arrays and names outputs.

>>> import xjoint
>>> robot = xjoint.Robot.preset("3j3c-prototype")
>>> robot.n_joints, robot.n_cables
(3, 3)
>>> robot.cable_matrix([0.1, 0.2, -0.3]).shape
(3, 3)
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._progress import Progress, reporter
from .errors import count, read_text_file
from .statics import Equilibrium, Projection, RestPose, equilibrium_from_native, parse_target

Array = NDArray[np.float64]

Evaluation = _native.Evaluation
"""Everything one evaluation of the model gives at (alpha, alpha_dot) (see :meth:`Robot.evaluate`):
``mass`` (M: bars, end effector and reflected motor inertia), ``bias`` (d in M alpha_ddot + d =
Z f + J^T f_q: ``coriolis`` + ``potential_gradient`` + ``friction``), ``potential_energy``,
``lengths``, ``z``, ``z_dot_t_alpha_dot``, ``ee``, ``jacobian`` (rows x, y, gamma) and
``jacobian_dot_alpha_dot``, NumPy arrays made by the core's bindings; ``evaluate(..., out=ev)``
writes a new evaluation into the same arrays."""


@dataclass(frozen=True)
class RobotParameters:
    """Every parameter of a robot as the core resolved it (defaults applied), for exporters
    (:meth:`Robot.parameters`). SI units and radians; the arrays are read-only, one value per
    joint from the base (per cable for ``f_s`` and ``capstan_mu``)."""

    n_joints: int
    n_cables: int
    diagonal_length: float
    short_length: float
    pulley_radius: float
    base_angle: float
    """Orientation of the base bar [rad] (from ``base_angle`` or ``base_angle_deg``; default 0)."""
    gravity: Array
    """[g_x, g_y] in the base frame [m/s^2]."""
    alpha_limit: float
    """Joint range |alpha| <= alpha_limit [rad]."""
    left_diagonal_mass: Array
    right_diagonal_mass: Array
    short_bar_mass: float
    inertia_model: str
    """ "rod" (uniform slender bars) or "point" (masses at the bar centres)."""
    ee_offset: float
    ee_mass: float
    ee_inertia: float
    k_left: Array
    k_right: Array
    free_length_left: Array
    free_length_right: Array
    f_v: float
    """Viscous friction of the pivots [N m s/rad]."""
    motor_inertia: float
    gear_ratio: float
    drum_radius: float
    reflected_inertia: float
    """The motor inertia reflected on each cable, motor_inertia (gear_ratio / drum_radius)^2 [kg]."""
    f_min: float
    f_max: float | None
    """The motors' tension limit [N]; None when unbounded."""
    f_s: Array
    c_s: float
    capstan_mu: Array


@dataclass(frozen=True)
class Cable:
    """One cable: its name, drawing colour, side and routing through every joint."""

    name: str
    color: str
    side: str
    attach: int
    """Index (0-based) of the joint whose top bar the cable is attached to."""
    cases: tuple[str, ...]
    """Seed 003 Fig. 3 case per joint: a, b, c, d, their mirrors a', ..., or '-' (not crossed)."""
    route: tuple[str, ...]
    """Route word per joint: none, left, right, diagonal-left, diagonal-right."""


@dataclass(frozen=True)
class PulleyContact:
    """Which pulleys one cable touches at one pose (see :meth:`Robot.pulley_contact`)."""

    cable: Cable
    pulleys: list[tuple[int, str]]
    """(level, side) of each pulley from the base: level k is the top bar of joint k (0: the base bar)."""
    touched: NDArray[np.bool_]
    """Whether a taut cable touches each pulley."""
    wrapped_angles: Array
    """Wrap angle of each pulley in the papers' model, every pulley in contact [rad]; negative
    where that model assumes an arc the cable cannot have."""

    @property
    def all_touched(self) -> bool:
        return bool(self.touched.all())


def read_description(path: str | os.PathLike[str]) -> str:
    """The text of a robot description file, or an error saying why it cannot be read as text
    (:func:`xjoint.errors.read_text_file`)."""
    return read_text_file(path, "robot description")


def _plain(value: Any) -> Any:
    """Converts a replace() value to plain data for the core (NumPy to lists, numbers as floats)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return value


class Robot:
    """A validated, immutable X-joint robot.

    Build one with :meth:`preset`, :meth:`from_toml` or :meth:`from_toml_string`;
    :meth:`replace` gives a modified copy. Angles are radians, lengths metres.
    Immutable, it may be shared between threads (its long calls release the GIL).
    Two robots are ``==`` when every parameter is equal (the core's comparison), and hash
    alike then: a robot may key a dict. A pickle holds the validated description (no TOML
    text: unpickling validates it again, cheaply); copies are the robot itself.
    """

    __slots__ = ("_native",)

    def __init__(self, native: _native.Robot):
        self._native = native

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Robot):
            return NotImplemented
        return self._native == other._native

    def __hash__(self) -> int:
        return hash(self._native)

    def __reduce__(self) -> tuple[Any, ...]:
        return (Robot, (self._native,))

    def __copy__(self) -> Robot:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> Robot:
        return self

    # ---- construction -------------------------------------------------
    @classmethod
    def preset(cls, name: str) -> Robot:
        """A built-in robot of the papers (see :func:`xjoint.presets`)."""
        return cls(_native.Robot.preset(name))

    @classmethod
    def chain(cls, n_joints: int, n_cables: int) -> Robot:
        """A generated chain: one cable on the left of every joint and ``n_cables - 1``
        right cables, each pulling a metamodule of consecutive joints (bars and
        motors of the 3J3C prototype, 600 N/m springs), for scaling studies.

        >>> Robot.chain(26, 4)
        Robot('chain-26j4c', n_joints=26, n_cables=4)
        """
        return cls(_native.Robot.chain(count("n_joints", n_joints, 1), count("n_cables", n_cables, 1)))

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Robot:
        """Reads a robot description file (TOML); errors name the field and the reason."""
        return cls(_native.Robot.from_toml(read_description(path), str(path)))

    @classmethod
    def from_toml_string(cls, text: str, origin: str = "<string>") -> Robot:
        """Reads a robot description from TOML text."""
        return cls(_native.Robot.from_toml(text, origin))

    def to_toml(self) -> str:
        """The description of this robot as TOML text."""
        return self._native.to_toml()

    def description(self) -> dict[str, Any]:
        """The description as a nested dict (as read from TOML)."""
        return tomllib.loads(self._native.to_toml())

    def parameters(self) -> RobotParameters:
        """Every parameter the model computes with, defaults applied by the core (what an
        exporter needs: geometry, masses, springs, friction, actuation), without reading the
        description again.

        >>> p = Robot.preset("2j2c").parameters()
        >>> p.n_joints, p.k_left.shape
        (2, (2,))
        """
        raw = self._native.parameters()
        for value in raw.values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
        return RobotParameters(**raw)

    def replace(self, **changes: Any) -> Robot:
        """A modified copy, validated again. Keywords: ``f_v``, ``gravity``,
        ``pulley_radius``, ``base_angle``, ``k_left``, ``motor_inertia``, ... (see
        ``Robot.replaceable()``).

        >>> r = Robot.preset("4j3c-force").replace(f_v=0.0, gravity=(0.0, 0.0))
        >>> r.description()["friction"]["f_v"]
        0.0
        """
        plain = {key: _plain(value) for key, value in changes.items()}
        return Robot(self._native.replace(plain))

    def with_routing(self, strategy: str, split: Sequence[int], **changes: Any) -> Robot:
        """A copy with generated cables: ``strategy`` one of :func:`routing_strategies`
        ("side-routed", "hybrid" as on the 3-X robot, "strut-routed"; see
        ``crates/xjoint/src/model/routing.rs``), ``split`` the number of joints of each
        metamodule from the base (one right cable each, and one left cable). The robot has
        ``sum(split)`` joints: per-joint lists in the description must have that length, or be
        given anew in ``changes`` (as :meth:`replace`), applied with the routing and validated once.

        >>> r = Robot.preset("6j4c").with_routing("side-routed", [2, 2, 2])
        >>> [c.route for c in r.cables][3]
        ('right', 'right', 'right', 'right', 'right', 'right')
        """
        plain = {key: _plain(value) for key, value in changes.items()}
        sizes = [count(f"split[{k}]", s) for k, s in enumerate(split)]
        return Robot(self._native.with_routing(str(strategy), sizes, plain))

    def with_cables(self, cables: Sequence[Mapping[str, Any]], **changes: Any) -> Robot:
        """A copy with other cables, each a mapping as a robot file's ``[[cables]]`` table
        (``name``, ``route``, optional ``color`` and ``attach_joint``), and the parameters
        ``changes`` (as :meth:`replace`), validated once.

        >>> r = Robot.preset("2j2c").with_cables([{"name": "a", "route": ["left", "left"]},
        ...                                       {"name": "b", "route": ["right", "none"]}])
        >>> r.metamodules()[0]
        [[0], [1]]
        """
        plain = {key: _plain(value) for key, value in changes.items()}
        return Robot(self._native.with_cables([dict(c) for c in cables], plain))

    def workspace_kind(self) -> str:
        """ "wrench-feasible" when every joint has cables of its own (at least as many
        cables as joints, one metamodule per joint), else "tension-feasible"."""
        return _native.workspace_kind(self._native)

    @staticmethod
    def replaceable() -> list[str]:
        """Parameter names accepted by :meth:`replace`."""
        return _native.replaceable()

    # ---- description --------------------------------------------------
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
    def cables(self) -> list[Cable]:
        return [Cable(n, c, s, a, tuple(cs), tuple(rt)) for (n, c, s, a, cs, rt) in self._native.cables()]

    def summary(self) -> str:
        """A plain-text summary: name and source, geometry, masses, actuation,
        friction, elasticity, and the table of springs and cable routing per joint
        (what ``xjoint info`` prints)."""
        from ._summary import summary

        return summary(self)

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, n_joints={self.n_joints}, n_cables={self.n_cables})"

    # ---- evaluation ---------------------------------------------------
    # Vectors go to the core as they are: a float64 array is read in place, a list or an array
    # of another type is converted there; a wrong shape or length is an XjointError naming it.
    # ``out=``: a C-contiguous float64 array of the result's shape, written and returned.
    def evaluate(self, alpha: ArrayLike, alpha_dot: ArrayLike | None = None, *,
                 out: Evaluation | None = None) -> Evaluation:
        """Kinematics, cables and dynamics in one call (``alpha_dot`` None: at rest). With
        ``out`` (an earlier :class:`Evaluation` of this robot) its arrays are rewritten in
        place and it is returned: a loop allocates nothing."""
        return self._native.evaluate(alpha, alpha_dot, out=out)

    def end_effector(self, alpha: ArrayLike, *, out: Array | None = None) -> Array:
        """End-effector pose [x, y, gamma] (m, m, rad), offset h_o included."""
        return self._native.end_effector(alpha, out=out)

    def jacobian(self, alpha: ArrayLike, outputs: str = "xy", *, out: Array | None = None) -> Array:
        """Jacobian of the chosen coordinates ("x", "y", "g" for gamma), rows in that order."""
        return self._native.jacobian(alpha, outputs, out=out)

    def jacobian_dot_times(self, alpha: ArrayLike, alpha_dot: ArrayLike, outputs: str = "xy") -> Array:
        """dJ/dt * alpha_dot for the chosen coordinates."""
        return self._native.jacobian_dot_times(alpha, alpha_dot, outputs)

    def cable_lengths(self, alpha: ArrayLike, *, out: Array | None = None) -> Array:
        """Variable part of every cable length (m), seed 003 Eqs. 8-19."""
        return self._native.cable_lengths(alpha, out=out)

    @property
    def pulley_contact_model(self) -> str:
        """Which pulleys the cables are taken to touch: ``"wrapped"`` (every pulley on the
        route, for both bending directions: seed 003 Eqs. 3-6, the default) or ``"taut"``
        (only those a taut cable touches; set ``geometry.pulley_contact`` or
        ``replace(pulley_contact="taut")``)."""
        return self._native.pulley_contact_model

    def pulley_contact(self, alpha: ArrayLike) -> list[PulleyContact]:
        """Which pulleys each cable touches at ``alpha`` when it is taut.

        A cable passes one pulley per joint below its attachment, on the pivots it runs
        along, from the base bar (level 0) up. The papers' model (seed 003 Eqs. 3-6)
        takes every one in contact; where its wrap angle is negative (a pulley on the
        inside of a bend) a taut cable leaves it. This holds whatever
        :attr:`pulley_contact_model` the robot uses: it reports where the wrapped model's
        assumption is violated.
        """
        out = []
        for cable, (pulleys, touched, wraps) in zip(self.cables, self._native.pulley_contact(alpha), strict=True):
            out.append(PulleyContact(cable, [(int(level), side) for level, side in pulleys], touched, wraps))
        return out

    def cable_matrix(self, alpha: ArrayLike) -> Array:
        """Z[i, j] = -d l_j / d alpha_i, shape (n_joints, n_cables)."""
        return self.evaluate(alpha).z

    def motor_angles(self, alpha: ArrayLike) -> Array:
        """Motor angles of inextensible cables, zero at alpha = 0 (seed 003 Eq. 20)."""
        return self._native.motor_angles(alpha)

    def mass_matrix(self, alpha: ArrayLike) -> Array:
        """Inertia matrix M(alpha), reflected motor inertia included (seed 003 Eq. 24)."""
        return self.evaluate(alpha).mass

    def bias(self, alpha: ArrayLike, alpha_dot: ArrayLike) -> Array:
        """d(alpha, alpha_dot) in M alpha_ddot + d = Z f + J^T f_q."""
        return self.evaluate(alpha, alpha_dot).bias

    def potential_energy(self, alpha: ArrayLike) -> float:
        """Gravity and spring potential energy (J)."""
        return self._native.potential_energy(alpha)

    def kinetic_energy(self, alpha: ArrayLike, alpha_dot: ArrayLike) -> float:
        """1/2 alpha_dot^T M alpha_dot, motors included (J)."""
        return self._native.kinetic_energy(alpha, alpha_dot)

    def forward_dynamics(
        self, alpha: ArrayLike, alpha_dot: ArrayLike, tensions: ArrayLike, f_ext: ArrayLike | None = None, *,
        out: Array | None = None,
    ) -> Array:
        """alpha_ddot = M^-1 (Z f + J^T f_q - d); f_ext = [f_x, f_y] or [f_x, f_y, m_z] at the end effector."""
        return self._native.forward_dynamics(alpha, alpha_dot, tensions, f_ext, out=out)

    def inverse_dynamics(self, alpha: ArrayLike, alpha_dot: ArrayLike, alpha_ddot: ArrayLike, *,
                         out: Array | None = None) -> Array:
        """Joint torques M alpha_ddot + d that the cables (and external force) must supply."""
        return self._native.inverse_dynamics(alpha, alpha_dot, alpha_ddot, out=out)

    def joint_geometry(self, alpha: ArrayLike) -> list[dict[str, Array]]:
        """Per joint: h, l_left, l_right, phi, psi as arrays [value, d/dalpha, d2/dalpha2]."""
        return [{k: np.asarray(v) for k, v in g.items()} for g in self._native.joint_geometry(alpha)]

    def joint_points(self, alpha: ArrayLike) -> Array:
        """World coordinates of the bar tips, shape (n_joints, 4, 2): A, B (base), C, D (top)."""
        return self._native.joint_points(alpha)

    # ---- statics ------------------------------------------------------
    def rest_pose(self, start: ArrayLike | None = None, *, progress: Progress = None) -> Array:
        """Joint angles [rad] at rest (no tension: springs and gravity only), a stable
        equilibrium reached from ``start`` (default straight). See :meth:`rest_pose_info`."""
        return self.rest_pose_info(start, progress=progress).alpha

    def rest_pose_info(self, start: ArrayLike | None = None, *, progress: Progress = None) -> RestPose:
        """The rest pose with its residual, iterations and smallest stiffness eigenvalue.
        Ctrl-C stops it (KeyboardInterrupt); ``progress`` (True for a bar on stderr, or
        ``progress(done, total)``) follows its iterations against their cap of 300, which
        it usually stops short of (a 200-joint chain takes about 0.15 s per iteration)."""
        with reporter(progress, "rest pose") as report:
            alpha, residual, iterations, kmin = self._native.rest_pose(start, progress=report)
        return RestPose(alpha, residual, iterations, kmin)

    def equilibrium(
        self,
        target: Mapping[str, float],
        *,
        f_min: float = 10.0,
        f_ext: ArrayLike | None = None,
        start: ArrayLike | Equilibrium | None = None,
        max_iterations: int = 100,
        tolerance: float = 1e-10,
        progress: Progress = None,
    ) -> Equilibrium:
        """Static equilibrium with minimum tension (seed 001 Eqs. 2, 39; seed 000 Eq. 29).

        ``target`` maps names to values: ``"x"``, ``"y"`` [m], ``"g"`` (gamma) [rad],
        ``"alpha<i>"`` (joint i, 0-based) [rad], ``"reduced<i>"`` (reduced angle of
        metamodule i: the angle of its first joint) [rad]; n_cables - 1 of them.
        One cable is held at ``f_min``, every other tension is >= f_min, and
        ``f_ext`` = [f_x, f_y] (or with m_z) acts at the end effector.
        ``start``: joint angles, or a previous :class:`Equilibrium` (warm start,
        for maps and trajectories). Raises :class:`xjoint.XjointError` when the
        target cannot be reached with tensions >= f_min. An equilibrium whose highest
        tension is above the robot's motor limit ``f_max`` is returned with
        ``over_f_max`` set (the cable, its tension, the limit): check it before using the
        pose on these motors. Ctrl-C stops it; ``progress``
        (True or ``progress(done, total)``) follows its Newton iterations against their cap,
        n_cables x ``max_iterations``.
        """
        kwargs: dict[str, object] = {}
        if isinstance(start, Equilibrium):
            kwargs = dict(start_alpha=start.alpha, start_tensions=start.tensions, start_min_cable=start.min_cable)
        elif start is not None:
            kwargs = dict(start_alpha=start)
        with reporter(progress, "equilibrium") as report:
            raw = self._native.equilibrium(
                parse_target(target),
                f_min=float(f_min),
                f_ext=f_ext,
                max_iterations=max_iterations,
                tolerance=tolerance,
                progress=report,
                **kwargs,  # type: ignore[arg-type]
            )
        eq = equilibrium_from_native(raw)
        if f_ext is not None:
            eq = dataclasses.replace(eq, f_ext=np.asarray(f_ext, dtype=float))
        return eq

    def projection(self, alpha: ArrayLike) -> Projection:
        """P (the N_c - 1 dominant left singular vectors of Z, as rows), PZ, n_PZ > 0 and
        the singular values of Z (seed 001 §4.1)."""
        raw = self._native.projection(alpha)
        return Projection(raw["p"], raw["pz"], raw["n_pz"], raw["singular_values"])

    def stiffness(self, alpha: ArrayLike, tensions: ArrayLike, f_ext: ArrayLike | None = None) -> Array:
        """Exact K = d/dalpha (d(alpha, 0) - Z f - J^T f_q) at constant f and f_q (seed 001 Eq. 12);
        tensions >= 0 (a cable can only pull)."""
        return self._native.stiffness(alpha, tensions, f_ext)

    def static_residual(self, alpha: ArrayLike, tensions: ArrayLike, f_ext: ArrayLike | None = None) -> Array:
        """d(alpha, 0) - Z f - J^T f_q [N m]; tensions >= 0 (a cable can only pull)."""
        return self._native.static_residual(alpha, tensions, f_ext)

    @property
    def capstan_mu(self) -> Array:
        """Friction coefficient between each cable and its pulleys (``friction.capstan_mu``; 0: none)."""
        return self._native.capstan_mu

    def capstan_transmission(self, alpha: ArrayLike, alpha_dot: ArrayLike, sliding: str = "velocity") -> Array:
        """The transmission Z_mu with capstan friction on the pulleys, tau = Z_mu f for the
        motor tensions f (shape (n_joints, n_cables); Z where a cable has no friction).

        Over each pulley it wraps by theta the tension drops as exp(-mu theta) in the
        direction the cable slides: ``"velocity"`` takes it from ``alpha_dot`` over each
        pulley (sign regularised by ``friction.capstan_velocity``, as in the simulation),
        ``"reeling-in"`` and ``"paying-out"`` fix it for every pulley (the statics)."""
        return self._native.capstan_transmission(alpha, alpha_dot, sliding)

    def motor_friction(self, t: ArrayLike, theta_dot: ArrayLike) -> Array:
        """The motors' friction forces [N] along a motion, as the plant applies them
        (``friction.motor_model``: seed 003 Eq. 37's atan law, Stribeck or LuGre): ``t`` [s]
        (K non-decreasing times) and ``theta_dot`` [rad/s at the motor] (K x n_cables); returns
        K x n_cables forces, signed with the rate (the force the motor loses to friction). The
        static laws depend on the rate alone (a constant-rate sweep gives the steady curve; the
        Stribeck law's, g(v) tanh(v / v_eps) + f_visc v, is LuGre's steady state g(v) sign(v) +
        f_visc v for |v| >= 10 v_eps, ``friction.stribeck_regularisation``); LuGre's bristles
        are integrated along the times from rest. To plot the Stribeck curve:
        ``robot.motor_friction(np.zeros(k), rates[:, None] * np.ones(robot.n_cables))``."""
        return np.asarray(self._native.motor_friction_along(np.asarray(t, dtype=float).tolist(),
                                                            np.asarray(theta_dot, dtype=float).tolist()))

    def static_residual_with_friction(self, alpha: ArrayLike, tensions: ArrayLike, sliding: str,
                                      f_ext: ArrayLike | None = None) -> Array:
        """d(alpha, 0) - Z_mu f - J^T f_q [N m], every cable sliding as ``sliding`` says
        (``"reeling-in"`` or ``"paying-out"``)."""
        return self._native.static_residual_with_friction(alpha, tensions, sliding, f_ext)

    def pose_under_tensions(self, tensions: ArrayLike, *, sliding: str = "reeling-in", f_ext: ArrayLike | None = None,
                            start: ArrayLike | None = None, tolerance: float = 1e-10,
                            max_iterations: int = 100) -> Array:
        """The joint angles [rad] where the motor tensions ``tensions`` [N] hold the robot
        (with ``f_ext`` on the end effector). With capstan friction the pose depends on the
        direction the cables last slid: ``"reeling-in"`` and ``"paying-out"`` give the two
        ends of the static hysteresis. Newton's method from ``start`` (default straight).
        Every tension is >= 0: a cable that would push is refused by its index (it would buckle)."""
        alpha, _, _ = self._native.pose_under_tensions(tensions, sliding, f_ext, start, tolerance,
                                                       count("max_iterations", max_iterations, 1))
        return alpha

    def metamodules(self) -> tuple[list[list[int]], Array]:
        """Groups of joints sharing the same side-routed cables, and T with alpha = T alpha_R (seed 001 Eq. 3)."""
        return self._native.metamodules()

    def alpha_from_encoder(self, angle: float, *, on_left_bar: bool) -> float:
        """Joint angle from an encoder on a diagonal bar (seed 001 Eq. 38)."""
        p = self._native.parameters()
        return _native.alpha_from_encoder(
            angle, on_left_bar=on_left_bar, diagonal_length=p["diagonal_length"], short_length=p["short_length"]
        )


def routing_strategies() -> list[str]:
    """Names of the generated routing strategies of :meth:`Robot.with_routing`."""
    return list(_native.routing_strategies())


def metamodule_splits(n_joints: int, groups: int, min_size: int = 1) -> list[list[int]]:
    """Every split of ``n_joints`` joints into ``groups`` metamodules of at least
    ``min_size`` joints, from the base (e.g. for :meth:`Robot.with_routing`).

    >>> metamodule_splits(4, 2)
    [[1, 3], [2, 2], [3, 1]]
    """
    return [list(s) for s in _native.metamodule_splits(count("n_joints", n_joints), count("groups", groups),
                                                      count("min_size", min_size))]


def presets() -> list[str]:
    """Names of the built-in robots."""
    return list(_native.presets())


def preset_toml(name: str) -> str:
    """The TOML description of a built-in robot, with its comments."""
    return _native.preset_toml(name)


__all__: Sequence[str] = ["Robot", "RobotParameters", "Cable", "PulleyContact", "Evaluation", "presets", "preset_toml",
                          "routing_strategies", "metamodule_splits"]

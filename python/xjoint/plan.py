"""Time-optimal path parameterisation of fully actuated robots (TOPP-RA, Pham & Pham 2018),
solved in the Rust core (``crates/xjoint/src/plan/``): the fastest motion along a given joint
path, from rest to rest, with every cable tension in [t_min, t_max] (the generalised forces in
the zonotope Z [t_min, t_max]^m), under joint-rate and motor-speed limits and the joint limits.
Radians and SI units; the path parameter s has the unit of the waypoints' knots (default: s in
[0, 1]). ``docs/plan.rst`` says what the solver assumes.

>>> import numpy as np, xjoint
>>> robot = xjoint.Robot.preset("3x-fully-actuated")
>>> plan = xjoint.time_optimal(robot, [[0.0, 0.0, 0.0], [0.3, -0.2, 0.25]], t_max=60.0, grid=200)
>>> bool(0.0 < plan.duration < 1.0), plan.tensions.shape
(True, (200, 4))
>>> bool(plan.tensions.min() >= 2.0 and plan.tensions.max() <= 60.0)
True
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from .errors import PythonLayerError, count
from .robot import Robot

Array = NDArray[np.float64]


@dataclass(frozen=True)
class JointPath:
    """A joint path sampled on a grid: q(s), dq/ds and d2q/ds2 at the grid points s."""

    s: Array
    """Path parameter at the grid points, strictly increasing."""
    q: Array
    """Joint angles [rad], shape (len(s), n_joints)."""
    q_s: Array
    """dq/ds [rad per unit of s]."""
    q_ss: Array
    """d2q/ds2."""

    @classmethod
    def from_waypoints(cls, waypoints: ArrayLike, grid: int | ArrayLike = 1000, knots: ArrayLike | None = None) -> JointPath:
        """The natural cubic spline (q'' = 0 at both ends, scipy's ``CubicSpline(bc_type="natural")``)
        through ``waypoints`` (K x n_joints) at ``knots`` (K values, strictly increasing; default
        uniform on [0, 1]); sampled at ``grid`` (a number of uniform points over the knots' range,
        or the values of s). Two waypoints give the straight line."""
        w = np.atleast_2d(np.asarray(waypoints, dtype=float))
        k = None if knots is None else np.asarray(knots, dtype=float)
        lo, hi = (0.0, 1.0) if k is None or k.size == 0 else (float(k[0]), float(k[-1]))
        s = _grid(grid, lo, hi)
        q, q_s, q_ss = _native.spline_path(w, s, k)
        return cls(s, q, q_s, q_ss)

    @classmethod
    def given(cls, s: ArrayLike, q: ArrayLike, q_s: ArrayLike, q_ss: ArrayLike) -> JointPath:
        """A path given directly at its grid points (checked by the core when solved)."""
        arrays = [np.asarray(v, dtype=float) for v in (q, q_s, q_ss)]
        return cls(np.asarray(s, dtype=float), *(np.atleast_2d(a) for a in arrays))


@dataclass(frozen=True)
class TimeOptimal:
    """A time-optimal parameterisation, every array at the path's grid points."""

    s: Array
    """Path parameter."""
    s_dot: Array
    """ds/dt."""
    s_ddot: Array
    """d2s/dt2 on the stage that starts at each point (constant over the stage)."""
    t: Array
    """Time stamps [s], from 0."""
    duration: float
    """Total duration [s]."""
    tensions: Array
    """Cable tensions [N], shape (len(s), n_cables): the project's tension distribution of the
    generalised forces the motion needs (minimum tension with one degree of redundancy)."""
    q: Array
    """Joint angles [rad], shape (len(s), n_joints)."""
    q_dot: Array
    """Joint rates [rad/s]."""
    q_ddot: Array
    """Joint accelerations [rad/s^2]."""


def _grid(grid: int | ArrayLike, lo: float, hi: float) -> Array:
    if isinstance(grid, int | np.integer) and not isinstance(grid, bool):
        return np.linspace(lo, hi, count("grid", grid, 2))
    return np.asarray(grid, dtype=float)


def _per_item(name: str, value: float | ArrayLike | None, size: int) -> Array | None:
    if value is None:
        return None
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        return np.full(size, float(v))
    if v.shape != (size,):
        raise PythonLayerError(f"{name}: expected one value or {size} values, got shape {v.shape}")
    return v


def time_optimal(robot: Robot, path: JointPath | ArrayLike, *, t_min: float | ArrayLike | None = None,
                 t_max: float | ArrayLike | None = None, velocity_limit: float | ArrayLike | None = None,
                 motor_speed_limit: float | ArrayLike | None = None, grid: int | ArrayLike = 1000) -> TimeOptimal:
    """The fastest motion along ``path`` from rest to rest (TOPP-RA in the core).

    ``path``: a :class:`JointPath`, or waypoints (K x n_joints, [rad]) joined by the natural cubic
    spline over s in [0, 1] and sampled at ``grid`` (a number of points or the values of s;
    ignored for a :class:`JointPath`). ``t_min``, ``t_max``: tension bounds [N] (one value or one
    per cable; defaults: the robot's ``f_min`` and ``f_max``, which must then be set; a motor
    torque limit tau_max is t_max = tau_max gear_ratio / drum_radius). ``velocity_limit``: joint
    rate limits [rad/s] (one or one per joint); ``motor_speed_limit``: motor shaft speeds [rad/s]
    (one or one per motor, theta_dot = (gear_ratio / drum_radius) Z^T q_dot).

    An infeasible path raises :class:`~xjoint.XjointError` with ``field`` "path" and the grid
    points and the binding tension facet (which cables at which bound) in ``reason``; a path
    beyond the joint limit names the joint."""
    if not isinstance(path, JointPath):
        path = JointPath.from_waypoints(path, grid)
    m, n = robot.n_cables, robot.n_joints
    params = robot.parameters() if t_min is None or t_max is None else None
    lower = _per_item("t_min", params.f_min if params is not None and t_min is None else t_min, m)
    upper = _per_item("t_max", params.f_max if params is not None and t_max is None else t_max, m)
    if lower is None or upper is None:
        raise PythonLayerError("t_max: the robot has no f_max: give the upper tension bound "
                               "(without one, internal tension makes any motion feasible)")
    raw = _native.time_optimal(robot._native, path.s, path.q, path.q_s, path.q_ss, t_min=lower, t_max=upper,
                               velocity_limit=_per_item("velocity_limit", velocity_limit, n),
                               motor_speed_limit=_per_item("motor_speed_limit", motor_speed_limit, m))
    return TimeOptimal(s=raw["s"], s_dot=raw["s_dot"], s_ddot=raw["s_ddot"], t=raw["t"], duration=float(raw["duration"]),
                       tensions=raw["tensions"], q=raw["q"], q_dot=raw["q_dot"], q_ddot=raw["q_ddot"])


def tension_facets(z: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> tuple[Array, Array]:
    """The zonotope Z [lower, upper]^m of the generalised forces as facets F tau <= g, computed
    in NumPy apart from the core's solver (an independent reference): per (n - 1)-subset of Z's
    columns the normal orthogonal to them (cofactors), both signs, the offsets from the support
    function. Subsets of dependent columns give no facet."""
    z, lo, hi = (np.asarray(v, dtype=float) for v in (z, lower, upper))
    n, m = z.shape
    centre, half = z @ (0.5 * (lo + hi)), z * (0.5 * (hi - lo))
    rows, offsets = [], []
    for subset in itertools.combinations(range(m), n - 1):
        g = z[:, subset]
        nu = np.array([(-1) ** r * np.linalg.det(np.delete(g, r, axis=0)) for r in range(n)])
        if np.linalg.norm(nu) < 1e-12:
            continue
        nu /= np.linalg.norm(nu)
        for sign in (1.0, -1.0):
            rows.append(sign * nu)
            offsets.append(sign * nu @ centre + np.abs(sign * nu @ half).sum())
    return np.array(rows), np.array(offsets)


def toppra_reference(robot: Robot, path: JointPath, *, t_min: float, t_max: float,
                     velocity_limit: float | None = None) -> tuple[Array, float] | None:
    """toppra's solution of the same problem, for comparison (needs ``toppra``, the extra
    ``plan``): s_dot at the path's grid points and the duration, or None when toppra finds no
    parameterisation. Built from the public API only: the inverse dynamics
    (:meth:`Robot.inverse_dynamics`), the facets of :func:`tension_facets` from
    :meth:`Robot.cable_matrix`, collocated constraints at the same grid points, toppra's Seidel
    solver; rest to rest."""
    import toppra  # type: ignore[import-untyped]

    m, n = robot.n_cables, robot.n_joints
    lower, upper = np.full(m, float(t_min)), np.full(m, float(t_max))

    class GivenPath(toppra.interpolator.AbstractGeometricPath):
        """The path known at its grid points only (q, q', q'' given)."""

        def __call__(self, s: Any, order: int = 0) -> Any:
            return [path.q, path.q_s, path.q_ss][order][np.searchsorted(path.s, s)]

        @property
        def dof(self) -> int:
            return n

        @property
        def path_interval(self) -> Array:
            return np.array([path.s[0], path.s[-1]])

    tension = toppra.constraint.SecondOrderConstraint(
        lambda q, qd, qdd: robot.inverse_dynamics(q, qd, qdd),
        lambda q: tension_facets(robot.cable_matrix(q), lower, upper)[0],
        lambda q: tension_facets(robot.cable_matrix(q), lower, upper)[1],
        dof=n, discretization_scheme=toppra.constraint.DiscretizationType.Collocation)
    constraints = [tension]
    if velocity_limit is not None:
        constraints.append(toppra.constraint.JointVelocityConstraint(np.tile([-velocity_limit, velocity_limit], (n, 1))))
    algo = toppra.algorithm.TOPPRA(constraints, GivenPath(), gridpoints=path.s, solver_wrapper="seidel")
    _, sd, _ = algo.compute_parameterization(0.0, 0.0)
    if sd is None:
        return None
    return np.asarray(sd, dtype=float), float(np.sum(2.0 * np.diff(path.s) / (sd[:-1] + sd[1:])))


__all__ = ["JointPath", "TimeOptimal", "time_optimal", "tension_facets", "toppra_reference"]

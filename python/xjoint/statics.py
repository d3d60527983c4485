"""Statics and tension distribution: the result types of the rest pose, the equilibrium
with minimum tension and the projection P / n_PZ (computed by :class:`xjoint.Robot`), the
parsing of equilibrium targets, the tension distribution algorithm, and the distinct rest
poses of a robot (:func:`rest_poses`).

>>> import xjoint
>>> robot = xjoint.Robot.preset("6j4c")
>>> eq = robot.equilibrium({"x": -0.26, "y": 0.36, "g": 0.7853981633974483}, f_min=10.0)
>>> bool(abs(eq.tensions[eq.min_cable] - 10.0) < 1e-9)
True
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from .errors import PythonLayerError

if TYPE_CHECKING:
    from .robot import Robot

Array = NDArray[np.float64]

_TARGET = re.compile(r"^(x|y|g|gamma|alpha(\d+)|reduced(\d+))$")


def parse_target(target: Mapping[str, float]) -> list[tuple[str, int, float]]:
    """{"x": .., "y": .., "g": .., "alpha0": .., "reduced1": ..} -> native target triples."""
    out: list[tuple[str, int, float]] = []
    for key, value in target.items():
        m = _TARGET.match(key)
        if m is None:
            raise PythonLayerError(
                f"target: unknown key {key!r}; use 'x', 'y', 'g' (gamma), 'alpha<i>' (joint i, 0-based) or 'reduced<i>'"
            )
        if m.group(2) is not None:
            row = ("alpha", int(m.group(2)))
        elif m.group(3) is not None:
            row = ("reduced", int(m.group(3)))
        else:
            row = ("gamma" if key in ("g", "gamma") else key, 0)
        # one coordinate under two names ("g" and "gamma", "alpha1" and "alpha01"): which value holds?
        same = [k for k, (name, index, _) in zip(target, out) if (name, index) == row]
        if same:
            raise PythonLayerError(f"target: {key!r} and {same[0]!r} name the same coordinate; give it once")
        out.append((row[0], row[1], float(value)))
    return out


@dataclass(frozen=True)
class Equilibrium:
    """A static equilibrium with minimum tension."""

    alpha: Array
    """Joint angles [rad]."""
    tensions: Array
    """Cable tensions [N]."""
    min_cable: int
    """Index of the cable held at f_min."""
    residual: float
    """Largest torque residual of d(alpha, 0) - Z f - J^T f_q [N m]."""
    iterations: int
    f_ext: Array | None = None
    """The force on the end effector the equilibrium was solved with [N], if any."""
    over_f_max: OverLimit | None = None
    """The most loaded cable when its tension is above the robot's motor limit ``f_max``: an
    equilibrium of the model that these motors cannot hold. ``None`` when every tension is
    within ``f_max`` (or the robot states none)."""


@dataclass(frozen=True)
class OverLimit:
    """A cable whose tension exceeds the motors' limit."""

    cable: int
    """The cable (0-based)."""
    tension: float
    """Its tension [N]."""
    f_max: float
    """The limit it exceeds [N]."""


@dataclass(frozen=True)
class RestPose:
    alpha: Array
    residual: float
    iterations: int
    min_stiffness: float
    """Smallest eigenvalue of the stiffness at the rest pose (> 0: stable) [N m/rad]."""


@dataclass(frozen=True)
class Projection:
    """P (dominant left singular vectors of Z, as rows), PZ, n_PZ > 0 and the singular values of Z."""

    P: Array
    PZ: Array
    n_pz: Array
    singular_values: Array


@dataclass(frozen=True)
class Distribution:
    """Result of :func:`distribute_tensions`."""

    tensions: Array
    lam: float | None
    """Internal tension along the null vector (closed form only)."""
    min_cable: int | None
    saturated: NDArray[np.bool_]
    null_vector: Array
    method: str


def _bounds(value: float | ArrayLike, n: int, name: str) -> Array:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise PythonLayerError(f"{name}: expected a scalar or {n} values, got shape {a.shape}")
    return a


def distribute_tensions(
    A: ArrayLike,
    gamma: ArrayLike,
    *,
    lower: float | ArrayLike = 10.0,
    upper: float | ArrayLike | None = None,
    saturate: bool = False,
    method: str = "auto",
) -> Distribution:
    """Tensions f with A f = gamma, lower <= f (<= upper) of least norm.

    ``A`` is PZ (or Z for a fully actuated robot). With one degree of
    redundancy the closed form f = A^+ gamma + lam n_A is used (seed 000 Eq. 11):
    one cable ends exactly at its lower bound. ``lower`` may be a vector, e.g.
    the friction-aware bound of seed 003 Eq. 65. Above ``upper`` the closed form
    raises :class:`xjoint.XjointError` naming the cable, or clamps and flags the
    cable when ``saturate=True``. With more redundancy, with a null vector of
    mixed signs (internal tension cannot tighten every cable, yet tensions
    within bounds may exist for this ``gamma``), or with ``method="qp"``, a
    quadratic programme is solved (Clarabel); its tensions are projected onto
    the bounds, so that every one is within them exactly. The controllers keep
    seed 000's closed form, which refuses a null vector of mixed signs.

    >>> d = distribute_tensions([[0.03, -0.03, 0.0], [0.03, 0.0, -0.03]], [0.1, -0.2], lower=10.0)
    >>> float(d.tensions.min())
    10.0
    """
    a = np.asarray(A, dtype=float)
    if a.ndim != 2:
        raise PythonLayerError(f"A: expected a 2-D matrix, got shape {a.shape}")
    nc = a.shape[1]
    up = None if upper is None else _bounds(upper, nc, "upper")
    raw = _native.distribute_tensions(a, np.ravel(gamma), _bounds(lower, nc, "lower"), up, saturate=saturate, method=method)
    return Distribution(tensions=raw["tensions"], lam=raw["lam"], min_cable=raw["min_cable"], saturated=raw["saturated"],
                        null_vector=raw["null_vector"], method=raw["method"])


def equilibrium_from_native(raw: dict) -> Equilibrium:
    return Equilibrium(
        alpha=raw["alpha"],
        tensions=raw["tensions"],
        min_cable=int(raw["min_cable"]),
        residual=float(raw["residual"]),
        iterations=int(raw["iterations"]),
        over_f_max=None if raw.get("over_f_max") is None else OverLimit(*raw["over_f_max"]),
    )


def rest_poses(robot: Robot) -> list[Array]:
    """The distinct stable rest poses reached from the straight pose and from
    uniform bends of +-0.5 rad (some presets are bistable under gravity)."""
    poses: list[Array] = []
    for start in (None, np.full(robot.n_joints, 0.5), np.full(robot.n_joints, -0.5)):
        a = robot.rest_pose(start)
        if not any(np.allclose(a, p, atol=1e-6) for p in poses):
            poses.append(a)
    return poses


__all__: Sequence[str] = ["Equilibrium", "OverLimit", "RestPose", "Projection", "Distribution", "distribute_tensions",
                          "parse_target", "rest_poses"]

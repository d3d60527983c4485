"""Point-to-point trajectories: cycloidal and quintic motions chained with pauses.

>>> from xjoint import trajectory
>>> tr = trajectory.cycloidal([0.0, 0.0], [0.5, -0.5], 2.0).pause(0.5).then([0.0, 0.0], 1.0, "quintic")
>>> tr.duration
3.5
>>> q, q_dot, q_ddot = tr(1.0)
>>> q.round(6).tolist()
[0.25, -0.25]
"""

from __future__ import annotations

import copy

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native

Array = NDArray[np.float64]


class Trajectory:
    """A chain of motions; call it with a time (or an array of times) for (q, q_dot, q_ddot)."""

    def __init__(self, start: ArrayLike):
        self._native = _native.Trajectory(np.atleast_1d(np.asarray(start, dtype=float)))

    def then(self, target: ArrayLike, duration: float, profile: str = "cycloidal") -> Trajectory:
        """A copy with a motion to ``target`` in ``duration`` seconds appended."""
        out = copy.deepcopy(self)
        out._native.move_to(np.atleast_1d(np.asarray(target, dtype=float)), float(duration), profile)
        return out

    def pause(self, duration: float) -> Trajectory:
        """A copy with a pause appended."""
        out = copy.deepcopy(self)
        out._native.pause(float(duration))
        return out

    @property
    def duration(self) -> float:
        return self._native.duration

    def __call__(self, t: float | ArrayLike) -> tuple[Array, Array, Array]:
        q, qd, qdd = self._native.evaluate(np.atleast_1d(np.asarray(t, dtype=float)))
        if np.ndim(t) == 0:
            return q[0], qd[0], qdd[0]
        return q, qd, qdd

    def __deepcopy__(self, memo: dict) -> Trajectory:
        out = Trajectory.__new__(Trajectory)
        out._native = self._native.copy()
        return out


def cycloidal(start: ArrayLike, end: ArrayLike, duration: float) -> Trajectory:
    """A cycloidal motion from ``start`` to ``end`` (seed 001 §5.2, seed 003 §5.2)."""
    return Trajectory(start).then(end, duration, "cycloidal")


def quintic(start: ArrayLike, end: ArrayLike, duration: float) -> Trajectory:
    """A quintic (minimum-jerk) motion from ``start`` to ``end``."""
    return Trajectory(start).then(end, duration, "quintic")


__all__ = ["Trajectory", "cycloidal", "quintic"]

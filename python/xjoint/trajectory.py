"""Trajectories: cycloidal and quintic motions chained with pauses, and sampled motions (a
planner's output) followed through their samples.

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

    def then_samples(self, t: ArrayLike, q: ArrayLike, q_dot: ArrayLike, q_ddot: ArrayLike) -> Trajectory:
        """A copy with a sampled motion appended: at the times ``t`` [s] from the end so far
        (``t[0] = 0``, strictly increasing), positions ``q``, velocities ``q_dot`` and
        accelerations ``q_ddot`` (each of shape (len(t), dim)), followed between the samples by
        quintic Hermite interpolation (position, velocity and acceleration continuous; exact for
        a motion that is a quintic between samples). The first row of ``q`` must be where the
        trajectory is; after the last time it holds the last position at rest. This is how a
        planned motion (:meth:`xjoint.strike.Plan.trajectory`) runs in :func:`xjoint.simulate`
        with every plant option."""
        out = copy.deepcopy(self)
        out._native.follow_samples(np.atleast_1d(np.asarray(t, dtype=float)), np.asarray(q, dtype=float),
                                   np.asarray(q_dot, dtype=float), np.asarray(q_ddot, dtype=float))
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


def sampled(t: ArrayLike, q: ArrayLike, q_dot: ArrayLike, q_ddot: ArrayLike) -> Trajectory:
    """A sampled motion from its first sample (see :meth:`Trajectory.then_samples`)."""
    q_ = np.asarray(q, dtype=float)
    if q_.ndim != 2 or len(q_) == 0:
        return Trajectory(np.zeros(1)).then_samples(t, q, q_dot, q_ddot)  # the core names the bad shape
    return Trajectory(q_[0]).then_samples(t, q_, q_dot, q_ddot)


__all__ = ["Trajectory", "cycloidal", "quintic", "sampled"]

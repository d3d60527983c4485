"""Reproductions of the three papers that specify xjoint, one module per paper, each
computing from the presets (and the scenario files of ``examples/``) as the paper states
them, with the paper's numbers beside them; nothing is tuned to match. They return
NumPy arrays, numbers and models; :mod:`xjoint.plots` draws them and :mod:`xjoint.report`
assembles them into the report.

- :mod:`xjoint.papers.seed000`: Testard et al. 2026, force control (PHFMC, admittance, cobot).
- :mod:`xjoint.papers.seed001`: Testard et al. 2024, underactuated robots, CTC and PCTC, statics
  and stability maps.
- :mod:`xjoint.papers.seed003`: Fasquelle et al. 2022, the 3-X robot: identification and the
  joint-space CTC with joint angles from the motor encoders.
- :mod:`xjoint.papers.spatial`: the spatial motion seed 000 §VII plans (its 4J3C robot on a
  revolute base): a 3D pick-and-place, and stability in steady rotation (no paper number).
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..robot import Robot
    from ..stability import StabilityMap

_PACKAGED = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "examples"))
_CHECKOUT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "..", "examples"))
#: the scenario and study files (one per experiment of the papers): the wheel's copy
#: (``xjoint/examples/``, put there by ``make wheel``), or the checkout's ``examples/`` when
#: the package runs from the source tree (``make dev``)
EXAMPLES = _PACKAGED if os.path.isdir(_PACKAGED) else _CHECKOUT

def det_jc_at_equilibria(robot: Robot, m: StabilityMap, outputs: str = "xy") -> np.ndarray:
    """det(J_c), J_c = J_q(alpha) T (seed 001 §4.3.2), at each map point's equilibrium alpha (NaN
    where there is none). For a degenerate robot alpha = T alpha_R; for the others (alpha_2 of the
    3J3C prototype from seed 001 Eq. 39, the cobot's alpha_2, alpha_4 from seed 000 Eq. 52) the
    equilibrium differs from T alpha_R, and so does the singularity curve."""
    if m.alpha is None:
        return np.asarray(m.det_jc, dtype=float)
    _, T = robot.metamodules()
    flat = m.alpha.reshape(-1, m.alpha.shape[-1])
    out = np.full(len(flat), np.nan)
    for i, a in enumerate(flat):
        if np.all(np.isfinite(a)):
            out[i] = float(np.linalg.det(robot.jacobian(a, outputs) @ T))
    return out.reshape(m.alpha.shape[:-1])


def unstable_near_singularity(m: StabilityMap, det: np.ndarray, cells: int = 2) -> float:
    """The share of a map's unstable points within ``cells`` grid cells of a sign change of
    ``det`` (the singularity curve det(J_c) = 0): how much of the instability lies "around the
    singularities" (seed 000 §IV-B-2, seed 001 §4.3.2)."""
    sign = np.sign(det)
    near = np.zeros(det.shape, dtype=bool)
    for axis in range(det.ndim):
        change = np.diff(sign, axis=axis) != 0
        pad = [(0, 0)] * det.ndim
        pad[axis] = (1, 0)
        near |= np.pad(change, pad)
        pad[axis] = (0, 1)
        near |= np.pad(change, pad)
    for _ in range(cells - 1):
        grown = near.copy()
        for axis in range(det.ndim):
            grown |= np.roll(near, 1, axis) | np.roll(near, -1, axis)
        near = grown
    unstable = m.feasible & (m.max_real > -1e-9)
    return float(near[unstable].mean()) if unstable.any() else float("nan")


__all__ = ["EXAMPLES", "det_jc_at_equilibria", "unstable_near_singularity"]

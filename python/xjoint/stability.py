"""Closed-loop stability: linearisation of plant + controller around an
equilibrium, poles, and the indicators of seed 001 (B_q, K_q, B_q').

The state matrix comes from central differences of the controller's own
``output`` and ``state_derivative`` (the code that runs in simulation and in a
real-time loop), with the tension active set held.

>>> import numpy as np, xjoint
>>> robot = xjoint.Robot.preset("2j2c")
>>> a = np.radians([60.0, 60.0])
>>> eq = robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)
>>> xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="x"), eq).stable
False
>>> xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), eq).stable
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .robot import Robot
from .statics import Equilibrium

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LinearModel:
    """dx/dt = A x (continuous time) or x_{k+1} = A x_k (sampled at ``period``) around an
    equilibrium, x = [alpha, alpha_dot, controller state] (deviations)."""

    A: Array
    poles: NDArray[np.complex128]
    state_names: list[str]
    period: float | None = None
    """None for continuous time; the control period of a sampled model."""

    @property
    def max_real(self) -> float:
        """Largest real part of the poles (continuous time), or log(max |pole|) / period (sampled)."""
        if self.period is None:
            return float(self.poles.real.max())
        return float(np.log(self.max_modulus) / self.period)

    @property
    def max_modulus(self) -> float:
        """Largest modulus of the poles (the stability measure of a sampled model)."""
        return float(np.abs(self.poles).max())

    @property
    def stable(self) -> bool:
        """All poles strictly in the left half-plane (continuous) or inside the unit circle
        (sampled), with a margin of 1e-9 for the differencing noise."""
        return self.max_real < -1e-9


def linearize(robot: Robot, controller: Any, equilibrium: Equilibrium | ArrayLike, *, reference: Any = None,
              f_ext: ArrayLike | None = None, eps: float | None = None, period: float | None = None,
              substeps: int = 4) -> LinearModel:
    """Linearises the closed loop of ``controller`` (any xjoint controller) on ``robot``
    around ``equilibrium`` (an :class:`Equilibrium` or joint angles) with zero velocity and
    zero controller state. The reference defaults to the end-effector coordinates of the
    equilibrium (or its joint angles for :class:`xjoint.JointCtc`), held constant.
    With ``period``, the sampled closed loop over one control period: the controller's
    discrete step and the plant integrated with the tensions held (zero-order hold)."""
    alpha0 = equilibrium.alpha if isinstance(equilibrium, Equilibrium) else np.asarray(equilibrium, dtype=float)
    nat = controller._native
    if reference is None:
        if nat.dim == robot.n_joints and controller.outputs == "":
            reference = alpha0
        else:
            rows = ["xyg".index(c) for c in controller.outputs]
            reference = robot.end_effector(alpha0)[rows]
    q, qd, qdd, force = controller._reference(reference)
    state0 = [0.0] * nat.n_state
    if type(controller).__name__ == "Admittance":
        state0 = list(q) + list(qd) + [0.0] * len(q)  # the reference starts at the desired position
    fe = None if f_ext is None else np.asarray(f_ext, dtype=float).tolist()
    if period is None:
        A = np.asarray(nat.linearize(robot._native, alpha0.tolist(), state0, q, qd, qdd, force=force, f_ext=fe,
                                     eps=1e-6 if eps is None else eps))
    else:
        A = np.asarray(nat.linearize_discrete(robot._native, alpha0.tolist(), state0, q, qd, qdd, period=period,
                                              substeps=substeps, force=force, f_ext=fe, eps=1e-7 if eps is None else eps))
    n = robot.n_joints
    names = [f"alpha{i}" for i in range(n)] + [f"alpha_dot{i}" for i in range(n)] + [f"z{i}" for i in range(nat.n_state)]
    return LinearModel(A=A, poles=np.linalg.eigvals(A), state_names=names, period=period)


def indicators(robot: Robot, alpha: ArrayLike, outputs: str = "x") -> dict[str, Array]:
    """B_q = J_q M^-1 T (seed 001 Eq. 27), K_q = J_q K^-1 T (Eq. 29) and
    B_q' = (P M J_q^+)^-1 P T (§4.3.1) at alpha, K at zero tension (degenerate robots)."""
    a = np.asarray(alpha, dtype=float)
    _, T = robot.metamodules()
    J = robot.jacobian(a, outputs)
    M = robot.mass_matrix(a)
    K = robot.stiffness(a, np.zeros(robot.n_cables))
    P = robot.projection(a).P
    return {
        "B_q": J @ np.linalg.solve(M, T),
        "K_q": J @ np.linalg.solve(K, T),
        "B_q_prime": np.linalg.solve(P @ M @ np.linalg.pinv(J), P @ T),
    }





@dataclass(frozen=True)
class StabilityMap:
    """Max real part of the closed-loop poles over a grid of reduced angles."""

    axes_deg: list[Array]
    """Grid values of each reduced angle [deg]."""
    max_real: Array
    """Largest real part of the poles at each grid point; NaN where ``feasible`` is False."""
    feasible: NDArray[np.bool_]
    """False where no equilibrium with tensions >= f_min exists, or the controller cannot keep
    every cable taut there (mixed-sign null vector): those points are not stability results."""
    det_jc: Array
    """det(J_c), J_c = J_q T (seed 001 §4.3.2), for the singularity curve."""

    @property
    def unstable_share(self) -> float:
        """Share of the feasible grid points that are unstable."""
        ok = self.feasible
        return float(np.mean(self.max_real[ok] > -1e-9)) if ok.any() else float("nan")


def stability_map(robot: Robot, make_controller: Any, axes_deg: list[ArrayLike], *, outputs: str = "xy",
                  f_min: float = 10.0) -> StabilityMap:
    """Stability over a grid of reduced angles alpha_R (one axis per metamodule):
    alpha = T alpha_R for degenerate robots; for others the first joint of each
    metamodule is fixed and the rest comes from the statics (seed 001 Eq. 39).
    ``make_controller(robot)`` builds a fresh controller for each point."""
    axes = [np.asarray(a, dtype=float) for a in axes_deg]
    groups, T = robot.metamodules()
    if len(axes) != len(groups):
        raise ValueError(f"axes_deg: the robot has {len(groups)} metamodules, got {len(axes)} axes")
    shape = tuple(len(a) for a in axes)
    max_real = np.full(shape, np.nan)
    feasible = np.zeros(shape, dtype=bool)
    det_jc = np.full(shape, np.nan)
    from . import XjointError

    for index in np.ndindex(*shape):
        reduced = np.radians([axes[k][i] for k, i in enumerate(index)])
        start = T @ reduced
        det_jc[index] = np.linalg.det(robot.jacobian(start, outputs) @ T)
        try:
            eq = robot.equilibrium({f"reduced{k}": v for k, v in enumerate(reduced)}, f_min=f_min, start=start)
            model = linearize(robot, make_controller(robot), eq)
        except XjointError:
            continue
        feasible[index] = True
        max_real[index] = model.max_real
    return StabilityMap(axes_deg=axes, max_real=max_real, feasible=feasible, det_jc=det_jc)
__all__ = ["LinearModel", "StabilityMap", "linearize", "indicators", "stability_map"]

"""Reproductions of the papers' results, with the paper's number next to ours.

Each function computes from the presets as the papers state them; nothing is
tuned to match. Where a paper's number does not reproduce, the function also
returns what would explain the difference.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..robot import Robot

#: seed 001 §5.1: "without tension cable the prototype joint angles are alpha ~ [12.5, 17.9, -26.7] deg"
REST_3J3C_PAPER_DEG = np.array([12.5, 17.9, -26.7])

#: seed 001 §2.3, Figs. 3-4: the 6J4C target
TARGET_6J4C = {"x": -0.26, "y": 0.36, "g": np.pi / 4}


def _rest_deg(robot: Robot, start: np.ndarray | None = None) -> np.ndarray:
    return np.degrees(robot.rest_pose(start))


def _with_tensions_deg(robot: Robot, tensions: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Equilibrium with given constant tensions (Newton on the static residual, exact K)."""
    a = np.array(start, dtype=float)
    for _ in range(60):
        g = robot.static_residual(a, tensions)
        if np.abs(g).max() < 1e-12:
            break
        a = a - np.linalg.solve(robot.stiffness(a, tensions), g)
    return np.degrees(a)


def rest_pose_3j3c_study() -> dict[str, Any]:
    """The 3J3C prototype at rest (seed 001 §5.1), ours beside the paper's, with
    the sensitivity of the pose to the parameters the paper leaves unstated
    and the smallest change of two of them that explains the paper's value."""
    robot = Robot.preset("3j3c-prototype")
    ours = _rest_deg(robot)
    start = np.radians(ours)

    def rest(**changes: Any) -> np.ndarray:
        return _rest_deg(robot.replace(**changes), start)

    g = float(np.hypot(*robot.description()["geometry"]["gravity"]))
    sensitivities = {
        "base lean +1 deg (counter-clockwise) [deg/deg]": (rest(base_angle=np.radians(1)) - rest(base_angle=np.radians(-1))) / 2,
        "spring free length +1 mm [deg/mm]": (rest(free_length=0.047) - rest(free_length=0.045)) / 2,
        "gravity turned by +1 deg [deg/deg]": (
            rest(gravity=(g * np.sin(np.radians(1)), -g * np.cos(np.radians(1))))
            - rest(gravity=(g * np.sin(np.radians(-1)), -g * np.cos(np.radians(-1))))
        )
        / 2,
        "joint-3 springs x1.1 [deg]": rest(k_left=[600, 600, 110], k_right=[600, 400, 440]) - ours,
    }
    cases = {
        "without gravity": rest(gravity=(0.0, 0.0)),
        "every cable at 5 N": _with_tensions_deg(robot, np.full(3, 5.0), start),
        "every cable at 10 N": _with_tensions_deg(robot, np.full(3, 10.0), start),
    }
    # two unstated parameters (base lean, spring free length) that reproduce the paper's pose
    best = (np.inf, 0.0, 0.0, ours)
    for lean in np.arange(0.0, 6.01, 0.25):
        for l0 in np.arange(0.040, 0.0701, 0.001):
            a = rest(base_angle=np.radians(lean), free_length=l0)
            err = float(np.linalg.norm(a - REST_3J3C_PAPER_DEG))
            if err < best[0]:
                best = (err, float(lean), float(l0), a)
    return {
        "paper_deg": REST_3J3C_PAPER_DEG,
        "ours_deg": ours,
        "difference_deg": ours - REST_3J3C_PAPER_DEG,
        "sensitivities": sensitivities,
        "cases": cases,
        "explanation": {"base_lean_deg": best[1], "free_length_m": best[2], "alpha_deg": best[3], "error_deg": best[0]},
    }


def fmin_sweep_6j4c(f_min: np.ndarray | None = None, *, robot: Robot | None = None) -> dict[str, np.ndarray]:
    """Seed 001 Figs. 3-4: equilibria of the 6J4C at [x, y] = [-0.26, 0.36] m,
    gamma = pi/4, for f_min from 0 to 1000 N (warm-started continuation)."""
    robot = robot or Robot.preset("6j4c")
    f_values = np.linspace(0.0, 1000.0, 101) if f_min is None else np.asarray(f_min, dtype=float)
    alphas, tensions, sv_min, sv_ratio, min_cable = [], [], [], [], []
    previous = None
    for f in f_values:
        eq = robot.equilibrium(TARGET_6J4C, f_min=float(f), start=previous)
        previous = eq
        sv = robot.projection(eq.alpha).singular_values
        alphas.append(eq.alpha)
        tensions.append(eq.tensions)
        sv_min.append(sv[-1])
        sv_ratio.append(sv[-1] / sv[0])
        min_cable.append(eq.min_cable)
    return {
        "f_min": f_values,
        "alpha": np.array(alphas),
        "tensions": np.array(tensions),
        "sigma_min": np.array(sv_min),
        "sigma_ratio": np.array(sv_ratio),
        "min_cable": np.array(min_cable),
    }


def rest_poses(robot: Robot) -> list[np.ndarray]:
    """The distinct stable rest poses reached from the straight pose and from
    uniform bends of +-0.5 rad (some presets are bistable under gravity)."""
    poses: list[np.ndarray] = []
    for start in (None, np.full(robot.n_joints, 0.5), np.full(robot.n_joints, -0.5)):
        a = robot.rest_pose(start)
        if not any(np.allclose(a, p, atol=1e-6) for p in poses):
            poses.append(a)
    return poses

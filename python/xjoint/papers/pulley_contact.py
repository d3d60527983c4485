"""Where the papers' pulley model holds: which pulleys a taut cable touches over random poses
and over a map of two joints, and what the taut model changes in the lengths and in Z.

Seed 003 Eqs. 3-6 take every cable in contact with every pulley on its route, for both
bending directions (the ``"wrapped"`` model, the default); a taut cable leaves a pulley on the
inside of a bend (:meth:`xjoint.Robot.pulley_contact`, the ``"taut"`` model). Seed 003 §2.2
says its routing was adjusted so that its cables never lose contact (its green cable makes a
full turn on the two intermediate pulleys), which a model cannot know from the routing words.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._native import XjointError
from ..robot import Robot


@dataclass(frozen=True)
class ContactShares:
    """Contact over random poses of one robot."""

    robot: str
    poses: int
    """Poses drawn uniformly in |alpha_i| <= bound."""
    bound: float
    undefined: int
    """Poses where the taut path is not defined (the chain curls back on a pulley)."""
    cables: list[str]
    touched: list[np.ndarray]
    """Per cable, the share of the defined poses where a taut cable touches each pulley (base first)."""
    lost: np.ndarray
    """Per cable, the share of the defined poses where it leaves at least one pulley."""
    max_shortening: np.ndarray
    """Per cable, the largest amount [m] by which the taut path is shorter than the wrapped one (same zero)."""
    max_z_change: np.ndarray
    """Per cable, the largest |Z_taut - Z_wrapped| over the poses and joints [m]."""


def contact_shares(robot: Robot, poses: int = 400, bound: float = 1.2, seed: int = 0) -> ContactShares:
    """Which pulleys each cable touches over ``poses`` random poses (seeded), and what the taut
    model changes there. Every pose is within the joint range if ``bound`` is."""
    rng = np.random.default_rng(seed)
    taut = robot.replace(pulley_contact="taut")
    zero = np.zeros(robot.n_joints)
    nc = robot.n_cables
    counts: list[np.ndarray] | None = None
    lost = np.zeros(nc)
    shortening = np.zeros(nc)
    z_change = np.zeros(nc)
    undefined = 0
    for alpha in rng.uniform(-bound, bound, size=(poses, robot.n_joints)):
        try:
            contact = robot.pulley_contact(alpha)
        except XjointError:
            undefined += 1
            continue
        touched = [c.touched.astype(float) for c in contact]
        counts = touched if counts is None else [a + b for a, b in zip(counts, touched, strict=True)]
        lost += [0.0 if c.all_touched else 1.0 for c in contact]
        wrapped = robot.cable_lengths(alpha) - robot.cable_lengths(zero)
        taut_l = taut.cable_lengths(alpha) - taut.cable_lengths(zero)
        shortening = np.maximum(shortening, wrapped - taut_l)
        z_change = np.maximum(z_change, np.abs(taut.cable_matrix(alpha) - robot.cable_matrix(alpha)).max(axis=0))
    defined = poses - undefined
    if counts is None:
        raise XjointError(f"{robot.name}: the taut path is defined at none of the {poses} poses")
    return ContactShares(robot.name, poses, bound, undefined, [c.name for c in robot.cables],
                         [c / defined for c in counts], lost / defined, shortening, z_change)


@dataclass(frozen=True)
class ContactMap:
    """Which pulleys one cable touches over a grid of two joint angles, the others fixed."""

    robot: str
    cable: str
    joints: tuple[int, int]
    """The two joints swept (0-based)."""
    angles: np.ndarray
    """Grid values of both swept angles [rad]."""
    pulleys: list[tuple[int, str]]
    touched: np.ndarray
    """touched[a, b, k]: pulley k touched at (angles[a], angles[b]); False where undefined."""
    defined: np.ndarray
    """defined[a, b]: the taut path is defined there."""


def contact_map(robot: Robot, cable: int, joints: tuple[int, int] = (0, 1), points: int = 61,
                bound: float = 1.2, fixed: np.ndarray | None = None) -> ContactMap:
    """Which pulleys cable ``cable`` touches over ``points`` x ``points`` values of the two
    ``joints`` in [-bound, bound], the other joints at ``fixed`` (zero by default)."""
    base = np.zeros(robot.n_joints) if fixed is None else np.asarray(fixed, dtype=float).copy()
    angles = np.linspace(-bound, bound, points)
    contact0 = robot.pulley_contact(base)[cable]
    m = len(contact0.pulleys)
    touched = np.zeros((points, points, m), dtype=bool)
    defined = np.zeros((points, points), dtype=bool)
    for a, x in enumerate(angles):
        for b, y in enumerate(angles):
            alpha = base.copy()
            alpha[joints[0]], alpha[joints[1]] = x, y
            try:
                touched[a, b] = robot.pulley_contact(alpha)[cable].touched
                defined[a, b] = True
            except XjointError:
                pass
    return ContactMap(robot.name, robot.cables[cable].name, joints, angles, contact0.pulleys, touched, defined)

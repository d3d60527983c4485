"""Physics invariants over random inputs, checked through the public API against independent
references: every tension distribution returns tensions within their bounds that meet
A f = gamma, and finds them whenever SciPy's linear programme says they exist; every
controller's tensions stay within [f_min, f_max] at random states of every preset. (The
energy and power invariants of the model and the plant are in the core's tests:
``crates/xjoint/tests/integration/invariants.rs`` and the capstan's power balance.)"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

import xjoint


def _margin(a: np.ndarray, gamma: np.ndarray, lower: float, upper: float | None) -> float:
    """The largest s with A f = gamma, lower + s <= f <= upper - s (SciPy's HiGHS): > 0 strictly
    feasible, < 0 infeasible."""
    m, n = a.shape
    c = np.zeros(n + 1)
    c[-1] = -1.0  # maximise s
    rows = [np.hstack([-np.eye(n), np.ones((n, 1))])]  # lower + s <= f
    rhs = [np.full(n, -lower)]
    if upper is not None:
        rows.append(np.hstack([np.eye(n), np.ones((n, 1))]))  # f + s <= upper
        rhs.append(np.full(n, upper))
    res = linprog(c, A_ub=np.vstack(rows), b_ub=np.concatenate(rhs), A_eq=np.hstack([a, np.zeros((m, 1))]), b_eq=gamma,
                  bounds=[(None, None)] * n + [(None, 1.0)], method="highs")
    if res.status == 2:
        return -np.inf
    assert res.status == 0, res.message
    return float(res.x[-1])


def test_every_tension_distribution_is_within_bounds_and_found_when_one_exists() -> None:
    rng = np.random.default_rng(7)
    counts = {"found": 0, "infeasible": 0, "borderline": 0}
    for _ in range(2000):
        n = int(rng.integers(2, 7))
        rows = int(rng.integers(1, n))
        a = rng.normal(size=(rows, n)) * 0.03
        gamma = rng.normal(size=rows) * rng.choice([0.1, 1.0, 5.0])
        lower = float(rng.choice([0.0, 5.0, 10.0]))
        upper = [None, 40.0, 100.0, 1000.0][int(rng.integers(4))]
        margin = _margin(a, gamma, lower, upper)
        if abs(margin) < 1e-6:  # feasible or not within rounding: either answer is right
            counts["borderline"] += 1
            continue
        try:
            d = xjoint.distribute_tensions(a, gamma, lower=lower, upper=upper)
        except xjoint.XjointError as e:
            assert margin < 0, f"refused ({e}) although tensions with a margin of {margin:.3g} N exist"
            counts["infeasible"] += 1
            continue
        assert margin > 0, f"{d.tensions} returned for an infeasible problem (margin {margin:.3g} N)"
        f = d.tensions
        assert np.all(f >= lower) and (upper is None or np.all(f <= upper)), (f, lower, upper, d.method)
        assert np.abs(a @ f - gamma).max() <= 1e-7 * (1.0 + np.abs(gamma).max() + np.abs(a).max() * f.max())
        counts["found"] += 1
    assert min(counts["found"], counts["infeasible"]) > 300, counts


CONTROLLED = [(name, kind) for name in xjoint.presets() for kind in ("pctc", "task-ctc", "joint-ctc")]


@pytest.mark.parametrize(("name", "kind"), CONTROLLED)
def test_controller_tensions_stay_within_bounds_at_random_states(name: str, kind: str) -> None:
    robot = xjoint.Robot.preset(name)
    f_max = robot.parameters().f_max
    f_max = 200.0 if f_max is None or not np.isfinite(f_max) else float(f_max)
    try:
        ctrl = xjoint.control.CONTROLLERS[kind](robot, f_min=10.0, f_max=f_max)
    except xjoint.XjointError:
        return  # this law does not apply to this robot (e.g. joint CTC on an underactuated one)
    rng = np.random.default_rng(3)
    rest = robot.rest_pose()
    outputs = ctrl.outputs
    stepped = 0
    for _ in range(200):
        alpha = rest + rng.normal(scale=0.05, size=robot.n_joints)
        alpha_dot = rng.normal(scale=0.3, size=robot.n_joints)
        if outputs:
            ee = robot.end_effector(alpha)
            q = np.array([ee[{"x": 0, "y": 1, "g": 2}[c]] for c in outputs]) + rng.normal(scale=0.005, size=len(outputs))
        else:
            q = alpha + rng.normal(scale=0.02, size=robot.n_joints)
        ctrl.reset()
        try:
            f = ctrl.step(alpha, alpha_dot, q, dt=1e-3)
        except xjoint.XjointError:
            continue  # a pose where this controller has no tensions (named error), not a wrong result
        assert np.all(np.isfinite(f))
        assert np.all(f >= 10.0 - 1e-9) and np.all(f <= f_max + 1e-9), (alpha, f)
        stepped += 1
    assert stepped >= 20, f"only {stepped} of 200 random states near the rest pose had tensions"

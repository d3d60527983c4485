"""The strike refined and made trackable (xjoint.strike, issue 30): mesh refinement by interval
doubling checked by an independent RK4 re-integration, the tracking margins (tension bounds and
a tension-rate limit) and PCTC following the margin plan in closed loop, the shortest-time
strike, and the errors of the new options."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import xjoint
from xjoint import strike

pytest.importorskip("casadi")

START, TARGET = (-0.19, 0.34), (-0.26, 0.28)
PHASES = ((0.05, 0.5), (0.05, 0.5))
OMEGA = 30.0  # the PCTC pole the margins are planned for


@pytest.fixture(scope="module")
def robot() -> xjoint.Robot:
    return xjoint.Robot.preset("4j3c-force")


@pytest.fixture(scope="module")
def margins(robot: xjoint.Robot) -> strike.Margins:
    return strike.tracking_margins(robot, OMEGA, 0.1)


@pytest.fixture(scope="module")
def coarse(robot: xjoint.Robot, margins: strike.Margins) -> strike.Plan:
    return strike.strike(robot, START, TARGET, nodes=(10, 10), duration_bounds=PHASES, **margins.as_kwargs())


@pytest.fixture(scope="module")
def refined(robot: xjoint.Robot, margins: strike.Margins) -> strike.Plan:
    return strike.strike(robot, START, TARGET, nodes=(10, 10), duration_bounds=PHASES, refine=0.02, max_nodes=40,
                         **margins.as_kwargs())


def _direction() -> np.ndarray:
    d = np.subtract(TARGET, START)
    return d / np.linalg.norm(d)


def _rates(plan: strike.Plan) -> np.ndarray:
    """|df/dt| of the planned tensions on every interval (node to node)."""
    nodes_t, nodes_f = plan.t[::2], plan.tensions[::2]
    return np.abs(np.diff(nodes_f, axis=0)) / np.diff(nodes_t)[:, None]


def test_tracking_margins_follow_the_stated_rule(robot: xjoint.Robot, margins: strike.Margins) -> None:
    p = robot.parameters()
    assert p.f_max is not None
    span = p.f_max - p.f_min
    np.testing.assert_allclose(margins.t_min, p.f_min + 0.1 * span)
    np.testing.assert_allclose(margins.t_max, p.f_max - 0.1 * span)
    np.testing.assert_allclose(margins.tension_rate, 0.1 * span * OMEGA)


def test_the_margin_plan_holds_its_bounds_and_rate_limit_at_every_node(coarse: strike.Plan,
                                                                       margins: strike.Margins) -> None:
    assert coarse.converged, coarse.status
    assert coarse.tensions.min() >= margins.t_min.min() - 1e-6
    assert coarse.tensions.max() <= margins.t_max.max() + 1e-6
    assert _rates(coarse).max() <= margins.tension_rate.max() * (1 + 1e-6) + 1e-6
    # the limit binds: the plan uses the rate it is allowed
    assert _rates(coarse).max() > 0.9 * margins.tension_rate.max()
    np.testing.assert_allclose(coarse.ee[coarse.hit, :2], TARGET, atol=1e-6)


def test_refinement_converges_and_its_plan_passes_the_rk4_check(refined: strike.Plan) -> None:
    """Interval doubling from 10 + 10: the hit speed converges to 2 % and the collocation error,
    measured by an independent RK4 integration of the core's dynamics from each node with the
    planned tensions, falls with the mesh; the refined plan lands within the stated bound."""
    mesh = refined.mesh
    assert len(mesh) >= 2 and mesh[0].nodes == (10, 10) and mesh[1].nodes == (20, 20)
    assert refined.mesh_converged and mesh[-1].change <= 0.02
    np.testing.assert_array_equal(mesh[-1].plan.alpha, refined.alpha)  # the last mesh's plan is the result
    assert mesh[-1].value == pytest.approx(float(refined.ee_velocity[refined.hit] @ _direction()), rel=1e-12)
    assert mesh[-1].rk4_error[1] < 0.5 * mesh[0].rk4_error[1]
    err = strike.rk4_check(refined)
    assert tuple(err.max(axis=0)) == pytest.approx(mesh[-1].rk4_error, rel=1e-12)
    # the stated bound: 1 mrad per interval, and 2 % of the plan's largest joint rate
    assert err[:, 0].max() < 1e-3
    assert err[:, 1].max() < 0.02 * np.abs(refined.alpha_dot).max()


def test_pctc_tracks_the_margin_plan(robot: xjoint.Robot, refined: strike.Plan) -> None:
    """PCTC (the pole the margins are planned for, limits the motors' [f_min, f_max]) follows the
    refined margin plan: a miss at the hit below 2 mm, never saturated, the hit speed the plan's."""
    p = robot.parameters()
    ctrl = xjoint.Pctc(robot, outputs="xy", omega=OMEGA, f_min=p.f_min, f_max=p.f_max)
    run = strike.track(robot, ctrl, refined)
    assert run.stopped is None
    at = int(round(refined.phase_ends[0] / 1e-3))
    miss = float(np.linalg.norm(run.ee[at, :2] - np.asarray(TARGET)))
    assert miss < 2e-3, miss
    assert not run.saturated.any()
    assert p.f_max is not None
    assert run.tensions.min() >= p.f_min - 1e-9 and run.tensions.max() <= p.f_max + 1e-9
    assert np.linalg.norm(run.ee_velocity[at]) == pytest.approx(refined.hit_speed, rel=0.02)


def test_the_shortest_time_strike_is_no_later_than_the_fastest(robot: xjoint.Robot, coarse: strike.Plan,
                                                               margins: strike.Margins) -> None:
    """The earliest hit with at least 80 % of the fastest strike's speed: no later than the fastest
    strike's hit (that plan is feasible for it), its speed bound held, its tensions within the
    bounds and rate limit at every node, and the RK4 re-integration as close as the fastest's."""
    d = _direction()
    v = 0.8 * float(coarse.ee_velocity[coarse.hit] @ d)
    quick = strike.strike(robot, START, TARGET, nodes=(10, 10), duration_bounds=PHASES, speed=v, warm_start=coarse,
                          **margins.as_kwargs())
    assert quick.converged, quick.status
    assert quick.phase_ends[0] <= coarse.phase_ends[0] + 1e-6
    assert float(quick.ee_velocity[quick.hit] @ d) >= v - 1e-6
    np.testing.assert_allclose(quick.ee[quick.hit, :2], TARGET, atol=1e-6)
    assert quick.tensions.min() >= margins.t_min.min() - 1e-6
    assert quick.tensions.max() <= margins.t_max.max() + 1e-6
    assert _rates(quick).max() <= margins.tension_rate.max() * (1 + 1e-6) + 1e-6
    assert np.abs(quick.alpha_dot[-1]).max() == 0.0 and np.abs(quick.alpha_ddot[-1]).max() < 1e-4
    err, ref = strike.rk4_check(quick), strike.rk4_check(coarse)
    assert err[:, 0].max() < 2 * ref[:, 0].max() + 1e-4
    assert err[:, 1].max() < 2 * ref[:, 1].max() + 1e-2


def test_the_new_options_refuse_bad_values(robot: xjoint.Robot) -> None:
    with pytest.raises(xjoint.XjointError, match="tension_rate") as e:
        strike.strike(robot, START, TARGET, tension_rate=-1.0)
    assert e.value.field == "tension_rate"
    with pytest.raises(xjoint.XjointError, match="tension_rate: expected one value or one per cable"):
        strike.strike(robot, START, TARGET, tension_rate=[1.0, 2.0])
    for kwargs, name in (({"speed": -1.0}, "speed"), ({"speed": float("nan")}, "speed"), ({"refine": 0.0}, "refine"),
                         ({"max_nodes": 10}, "max_nodes"), ({"direction": [0.0, 0.0]}, "direction")):
        with pytest.raises(xjoint.XjointError, match=name) as e:
            strike.strike(robot, START, TARGET, **kwargs)
        assert e.value.field == name
    with pytest.raises(xjoint.XjointError, match="share"):
        strike.tracking_margins(robot, OMEGA, 0.5)
    with pytest.raises(xjoint.XjointError, match="omega"):
        strike.tracking_margins(robot, float("inf"))


def test_an_unreachable_speed_names_the_binding_constraint(robot: xjoint.Robot, margins: strike.Margins) -> None:
    with pytest.raises(xjoint.XjointError, match="binding constraint is") as e:
        strike.strike(robot, START, TARGET, nodes=(4, 4), duration_bounds=PHASES, speed=50.0,
                      ipopt={"max_iter": 80}, **margins.as_kwargs())
    assert "no feasible motion found" in str(e.value)


def test_the_cli_plans_the_shortest_time_strike(tmp_path: Path, robot: xjoint.Robot, margins: strike.Margins) -> None:
    from xjoint.cli import main

    out = tmp_path / "quick"
    args = ["plan", "strike", "4j3c-force", "--start=-0.19,0.34", "--target=-0.26,0.28", "--nodes", "6",
            f"--t-min={margins.t_min[0]}", f"--t-max={margins.t_max[0]}", f"--tension-rate={margins.tension_rate[0]}"]
    assert main([*args, "--shortest-time", "--speed", "1.0", "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["objective"] == "shortest time"
    assert summary["hit_speed"] >= 1.0 - 1e-6
    api = strike.strike(robot, START, TARGET, nodes=(6, 6), speed=1.0, **margins.as_kwargs())
    assert summary["phase_ends"][0] == pytest.approx(api.phase_ends[0], rel=1e-9)
    assert main([*args, "--speed", "1.0", "-o", str(tmp_path / "bad")]) == 2


def test_a_four_cable_robot_keeps_the_start_orientation_at_the_target() -> None:
    """The 10j4c neck needs three targets for an equilibrium (n_cables - 1): the strike's target
    pose keeps the start's head orientation gamma, and holds the end effector at the point."""
    import os

    from xjoint.cli import load_robot

    neck = load_robot(os.path.join(os.path.dirname(__file__), "..", "..", "examples", "studies", "10j4c-neck.toml"))
    start = neck.equilibrium({f"reduced{g}": float(np.radians(a)) for g, a in enumerate((15.0, 0.0, 30.0))}, f_min=2.0)
    ee0 = neck.end_effector(start.alpha)
    point = ee0[:2] + [0.03, -0.02]
    target = strike._point(neck, point, 2.0, start=start.alpha)
    ee = neck.end_effector(target.alpha)
    np.testing.assert_allclose(ee[:2], point, atol=1e-7)
    assert ee[2] == pytest.approx(ee0[2], abs=1e-7)
    assert target.tensions.min() == pytest.approx(2.0, abs=1e-6)


def test_the_cli_refines_the_mesh(tmp_path: Path, robot: xjoint.Robot, margins: strike.Margins) -> None:
    from xjoint.cli import main

    out = tmp_path / "refined"
    assert main(["plan", "strike", "4j3c-force", "--start=-0.19,0.34", "--target=-0.26,0.28", "--nodes", "4",
                 f"--t-min={margins.t_min[0]}", f"--t-max={margins.t_max[0]}",
                 f"--tension-rate={margins.tension_rate[0]}", "--refine", "1e-9", "--max-nodes", "16",
                 "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [m["nodes"] for m in summary["mesh"]] == [[4, 4], [8, 8]]
    assert summary["mesh_converged"] is False  # a tolerance no mesh within 16 intervals meets
    table = np.loadtxt(out / "plan.csv", delimiter=",", skiprows=1)
    assert table.shape[0] == 2 * 16 + 1  # the refined plan's collocation points

"""The closed loop at a supported equilibrium through the Python API
(``xjoint.contact.linearize_supported``): the 3-X robot's middle link pushing a box under the
link admittance, its state matrix against central differences of a closed loop written here
from the public API (the contacts' forces and Jacobians, the controller's output and state
derivative, the forward dynamics), the constrained model as the stiff limit of the compliant
one, and errors that name the field."""

import numpy as np
import pytest

import xjoint
from xjoint import contact

ALPHA = np.array([0.2, -0.1, 0.15])


def _scene(stiffness: float = 2e4):
    """The 3-X robot, a box touching the right tip of joint 2's top bar from the right, the
    link admittance of that tip pushing it with 5 N (measured by the box's sensor)."""
    robot = xjoint.Robot.preset("3x-fully-actuated")
    params = contact.ContactParams(stiffness=stiffness, pulleys=False)
    bodies = contact.bodies(robot, params)
    top = [b["label"] for b in bodies].index("joint 2 top bar")
    far = [{"shape": "half-plane", "point": [0.0, 10.0], "normal": [0.0, -1.0]}]
    ends = sorted((c for c in contact.contacts(robot, ALPHA, obstacles=far, params=params, margin=np.inf) if c.body == top),
                  key=lambda c: c.feature)
    tip = ends[1].point + params.bar_radius * np.array([0.0, 1.0])  # the core point D
    half = np.array([0.01, 0.03])
    box = [{"shape": "box", "center": (tip + np.array([params.bar_radius + half[0], 0.0])).tolist(),
            "half_extents": half.tolist()}]
    law = contact.LinkAdmittance(robot, top, (-1.0, 0.0), f_min=2.0, f_max=200.0, f_desired=5.0, params=params)
    return robot, params, box, law


def _closed_loop(robot, params, box, law, reference):
    """dx/dt of x = [alpha, alpha_dot, z] with compliant body contacts, from the public API."""
    n = robot.n_joints

    def rate(x):
        alpha, alpha_dot, z = x[:n], x[n:2 * n], x[2 * n:]
        found = contact.contacts(robot, alpha, alpha_dot, obstacles=box, params=params)
        sensed = sum((c.force for c in found if c.obstacle == 0), np.zeros(2))
        law.state = z
        tensions = law.output(alpha, alpha_dot, reference, f_ext=sensed)
        dz = law.state_derivative(alpha, alpha_dot, reference, f_ext=sensed)
        torque = sum((c.jacobian.T @ c.force for c in found), np.zeros(n))
        acc = robot.forward_dynamics(alpha, alpha_dot, tensions) + np.linalg.solve(robot.mass_matrix(alpha), torque)
        return np.concatenate([alpha_dot, acc, dz])

    return rate


def test_the_supported_state_matrix_matches_central_differences_of_the_closed_loop():
    robot, params, box, law = _scene()
    lin = contact.linearize_supported(robot, law, ALPHA, obstacles=box, params=params, obstacle_sensor=0)
    n = robot.n_joints
    assert lin.states[:n] == [f"alpha{i}" for i in range(n)] and lin.A.shape == (3 * n + 2, 3 * n + 2)
    assert lin.residual < 1e-9 and len(lin.supports) == 1
    assert lin.supports[0].force == pytest.approx(5.0, rel=1e-9)  # the admittance rests at the set push
    reference = {"q": ALPHA, "force": [5.0]}
    rate = _closed_loop(robot, params, box, law, reference)
    x0 = np.concatenate([lin.alpha, np.zeros(n), lin.state])
    assert np.max(np.abs(rate(x0))) < 1e-8
    h = 1e-6 * (1.0 + np.abs(x0))
    columns = [(rate(x0 + h[j] * e) - rate(x0 - h[j] * e)) / (2.0 * h[j]) for j, e in enumerate(np.eye(len(x0)))]
    reference_a = np.array(columns).T
    scale = np.max(np.abs(reference_a))
    assert np.max(np.abs(lin.A - reference_a)) < 1e-6 * scale
    assert lin.max_real < 0.0


def test_the_constrained_model_is_the_stiff_limit_of_the_compliant_one():
    robot, params, box, law = _scene(1e7)
    stiff = contact.linearize_supported(robot, law, ALPHA, obstacles=box, params=params, obstacle_sensor=0)
    rigid = contact.linearize_supported(robot, law, ALPHA, obstacles=box, params=params, obstacle_sensor=0,
                                        model="constrained")
    n = robot.n_joints
    assert rigid.states[0] == "xi0" and rigid.A.shape == (3 * n, 3 * n) and rigid.tangent.shape == (n, n - 1)
    # the tangent basis is orthonormal and along the contact: the gap's gradient annihilates it
    np.testing.assert_allclose(rigid.tangent.T @ rigid.tangent, np.eye(n - 1), atol=1e-12)
    found = contact.contacts(robot, rigid.alpha, obstacles=box, params=params, margin=1e-6)
    assert len(found) == 1 and abs(found[0].gap) < 1e-12
    assert np.max(np.abs(found[0].normal_jacobian @ rigid.tangent)) < 1e-9
    assert rigid.supports[0].force == pytest.approx(5.0, rel=1e-9)
    for p in rigid.poles:
        assert np.min(np.abs(stiff.poles - p)) < 1e-3 * (1.0 + abs(p))


def test_errors_name_the_field():
    robot, params, box, law = _scene()
    with pytest.raises(xjoint.XjointError) as err:
        contact.linearize_supported(robot, law, ALPHA, obstacles=box, params=params, model="rigid")
    assert err.value.field == "model"
    far = [{"shape": "circle", "center": [1.0, 1.0], "radius": 0.01}]
    with pytest.raises(xjoint.XjointError) as err:
        contact.linearize_supported(robot, law, ALPHA, obstacles=far, params=params, model="constrained")
    assert err.value.field == "alpha0"
    with pytest.raises(xjoint.XjointError) as err:
        contact.linearize_supported(robot, law, ALPHA, obstacles=box, params=params, obstacle_sensor=3)
    assert err.value.field == "force_sensor"
    with pytest.raises(xjoint.XjointError) as err:
        contact.linearize_supported(robot, law, ALPHA, obstacles=box, params=params, force_sensor=[0], obstacle_sensor=0)
    assert err.value.field == "force_sensor"
    with pytest.raises(xjoint.XjointError) as err:
        contact.linearize_supported(robot, law, ALPHA, obstacles=far, params=params)
    assert err.value.field == "supported equilibrium"

"""Physics invariants over random inputs, checked through the public API against independent
references: every tension distribution returns tensions within their bounds that meet
A f = gamma, and finds them whenever SciPy's linear programme says they exist; every
controller's tensions stay within [f_min, f_max] at random states of every preset. (The
energy and power invariants of the model and the plant are in the core's tests:
``crates/xjoint/tests/integration/invariants.rs`` and the capstan's power balance.) At body
contacts, the generalised force sum J_c^T F_c agrees with Jacobians by finite differences of the
bar tips, and every force is within the law and its friction cone."""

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


# ---- force balance at body contacts ---------------------------------------------------------

def _rotate(v: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _angle(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0]))


def _contact_point_fd_jacobian(robot: xjoint.Robot, alpha: np.ndarray, c: xjoint.contact.Contact, radius: float,
                               h: float = 1e-6) -> np.ndarray:
    """The Jacobian (2 x n) of the material point of the body at the contact, by central
    differences of the bar tips (``Robot.joint_points``), independent of the contact code: a bar
    A-D, B-C or C-D is rigid (the point at its parameter s on the core plus the radius along -n,
    turning with the bar); a pulley or the end effector's circle is fixed in its joint's top bar C-D."""
    label = c.label
    joint = robot.n_joints - 1 if label == "end effector" else int(label.split()[1]) - 1
    tips = {"A": 0, "B": 1, "C": 2, "D": 3}
    core = c.point + radius * c.normal  # the normal points from the obstacle into the body

    def segment(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if "diagonal" in label:
            p, q = label.split()[-1].split("-")
        else:  # a top bar, a pulley or the end effector: carried by the top bar C-D
            p, q = "C", "D"
        return points[joint, tips[p]], points[joint, tips[q]]

    p0, q0 = segment(robot.joint_points(alpha))
    theta0 = _angle(q0 - p0)
    rigid = label.endswith("top bar") or "diagonal" in label
    s = float(np.dot(core - p0, q0 - p0) / np.dot(q0 - p0, q0 - p0)) if rigid else 0.0
    local = c.point - p0  # a circle's surface point, fixed in the top bar's frame

    def position(a: np.ndarray) -> np.ndarray:
        p, q = segment(robot.joint_points(a))
        turn = _angle(q - p) - theta0
        if rigid:
            return p + s * (q - p) - radius * _rotate(c.normal, turn)
        return p + _rotate(local, turn)

    n = robot.n_joints
    jac = np.zeros((2, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        jac[:, k] = (position(alpha + e) - position(alpha - e)) / (2 * h)
    return jac


CONTACT_PRESETS = list(xjoint.presets())


@pytest.mark.parametrize("name", CONTACT_PRESETS)
def test_contact_forces_balance_with_independent_jacobians_at_random_states(name: str) -> None:
    """At random states of every preset with obstacles pressed into its bodies: the generalised
    contact force the plant adds, sum J_c^T F_c over the contacts (their Jacobians as the model
    gives them), equals the same sum with the Jacobians by finite differences of the bar tips;
    each force is f_n n + f_t t with f_n >= 0 and |f_t| <= mu f_n, f_n is the compliant law's
    max(0, k (-g) - c v_n); the contact velocities are J alpha_dot (finite differences too)."""
    from xjoint import contact

    robot = xjoint.Robot.preset(name)
    params = contact.ContactParams(friction=0.4, slip_velocity=1e-3)
    radius = {b_i: b["radius"] for b_i, b in enumerate(contact.bodies(robot, params))}
    rng = np.random.default_rng(11)
    n = robot.n_joints
    states = contacts_seen = 0
    worst_torque = worst_jacobian = 0.0
    for _ in range(60):
        alpha = rng.uniform(-0.5, 0.5, size=n)
        alpha_dot = rng.normal(scale=0.3, size=n)
        points = robot.joint_points(alpha)
        # two discs of 1-3 cm pressed 0.5-3 mm into random bar tips, and a half-plane cutting the top
        obstacles = []
        for _disc in range(2):
            j, tip = int(rng.integers(n)), int(rng.integers(4))
            direction = _rotate(np.array([1.0, 0.0]), rng.uniform(0, 2 * np.pi))
            r_obs = rng.uniform(0.01, 0.03)
            centre = points[j, tip] + direction * (r_obs + 0.004 - rng.uniform(5e-4, 3e-3))
            obstacles.append({"shape": "circle", "center": centre.tolist(), "radius": r_obs})
        top = points[-1, 2:].mean(axis=0)
        normal = _rotate(np.array([0.0, -1.0]), rng.uniform(-0.5, 0.5))
        obstacles.append({"shape": "half-plane", "point": (top - 2e-3 * normal).tolist(), "normal": normal.tolist()})
        found = contact.contacts(robot, alpha, alpha_dot, obstacles=obstacles, params=params)
        if not found:
            continue
        states += 1
        tau_model = np.zeros(n)
        tau_fd = np.zeros(n)
        for c in found:
            contacts_seen += 1
            t = np.array([-c.normal[1], c.normal[0]])
            assert c.normal_force >= 0.0, (name, c)
            assert abs(c.tangential_force) <= params.friction * c.normal_force * (1 + 1e-12) + 1e-12, (name, c)
            law = max(0.0, params.stiffness * (-c.gap) - params.damping * c.normal_velocity) if c.gap < 0 else 0.0
            assert c.normal_force == pytest.approx(law, rel=1e-9, abs=1e-9), (name, c)
            np.testing.assert_allclose(c.force, c.normal_force * c.normal + c.tangential_force * t, rtol=0, atol=1e-9)
            jac_fd = _contact_point_fd_jacobian(robot, alpha, c, radius[c.body])
            worst_jacobian = max(worst_jacobian, float(np.abs(jac_fd - c.jacobian).max()))
            v = jac_fd @ alpha_dot
            assert c.normal_velocity == pytest.approx(float(c.normal @ v), abs=1e-6), (name, c.label)
            assert c.tangential_velocity == pytest.approx(float(t @ v), abs=1e-6), (name, c.label)
            tau_model += c.jacobian.T @ c.force
            tau_fd += jac_fd.T @ c.force
        scale = 1.0 + sum(abs(c.normal_force) for c in found) * 0.5
        worst_torque = max(worst_torque, float(np.abs(tau_model - tau_fd).max()) / scale)
    print(f"{name}: {states} states with contacts ({contacts_seen} contacts), worst |J - J_fd| {worst_jacobian:.2e} m, "
          f"worst |sum J^T F - sum J_fd^T F| {worst_torque:.2e} N m per N of force")
    assert states >= 20 and contacts_seen >= 40, (states, contacts_seen)
    assert worst_jacobian < 1e-6, worst_jacobian
    assert worst_torque < 1e-6, worst_torque


# ---- the taut pulley model's choice of path ---------------------------------------------------

def _max_link_turn(robot: xjoint.Robot, alpha: np.ndarray) -> float:
    """The largest turn of a top bar (C to D) from the base's orientation [rad], in [0, pi]."""
    top = robot.joint_points(alpha)
    d = top[:, 3] - top[:, 2]
    return float(np.abs(np.arctan2(d[:, 1], d[:, 0])).max())


@pytest.mark.parametrize("name", list(xjoint.presets()))
def test_taut_path_is_deterministic_and_continuous_while_no_link_turns_past_a_quarter_turn(name: str) -> None:
    """The taut model's path (README, "Pulley contact"): the scan from the guide's ray below the
    base. Along random straight sweeps of the joint angles, wherever every link stays within a
    quarter turn of the base, each cable length changes by -Z^T d_alpha to second order (no
    switch of path jumps, the contact changes are tangent); the same pose gives the same
    lengths and Z to the bit, whatever was evaluated before. Past a quarter turn (the chain
    curling back below its base) the model may switch to another taut path and the length
    jumps: the documented limit, counted here."""
    robot = xjoint.Robot.preset(name).replace(pulley_contact="taut")
    n = robot.n_joints
    rng = np.random.default_rng(5)
    checked = jumps_beyond = 0
    worst = 0.0
    first = rng.uniform(-0.8, 0.8, n)
    lengths_first, z_first = robot.cable_lengths(first), robot.cable_matrix(first)
    for _ in range(8):
        a0, a1 = rng.uniform(-1.3, 1.3, n), rng.uniform(-1.3, 1.3, n)
        prev: tuple[np.ndarray, np.ndarray, float] | None = None
        for s in np.linspace(0.0, 1.0, 300):
            alpha = a0 + s * (a1 - a0)
            try:
                lengths = robot.cable_lengths(alpha)
            except xjoint.XjointError as e:  # the README's refused curled poses, by name
                assert "curls back" in str(e), e
                prev = None
                continue
            turn = _max_link_turn(robot, alpha)
            if prev is not None:
                step = alpha - prev[0]
                error = float(np.abs(lengths - (prev[1] - robot.cable_matrix(alpha).T @ step)).max())
                if max(turn, prev[2]) < np.pi / 2:
                    checked += 1
                    worst = max(worst, error / float(step @ step))
                elif error > 1e-4:
                    jumps_beyond += 1
            prev = (alpha, lengths, turn)
    assert np.array_equal(robot.cable_lengths(first), lengths_first)
    assert np.array_equal(robot.cable_matrix(first), z_first)
    print(f"{name}: {checked} steps within a quarter turn, worst second-order term {worst:.3g} m/rad^2; "
          f"{jumps_beyond} path switches past it")
    assert checked >= 300, checked
    assert worst < 1.0, worst  # |l - l_prev + Z^T d_alpha| <= C |d_alpha|^2: no jump within the range


def test_taut_path_switch_past_a_quarter_turn_is_the_documented_one() -> None:
    """The README's example of the limit: the 6J4C bent by the same angle at every joint curls
    below its base; near 0.698 rad its cable 'blue' switches from the path over the top-level
    pulley to the one over the level below, and its taut length jumps by about 0.135 m."""
    robot = xjoint.Robot.preset("6j4c").replace(pulley_contact="taut")
    bends = np.linspace(0.6975, 0.6990, 16)
    lengths = np.array([robot.cable_lengths(np.full(6, b))[0] for b in bends])
    steps = np.diff(lengths)
    k = int(np.argmax(np.abs(steps)))
    assert steps[k] == pytest.approx(0.135, abs=0.005), steps
    assert np.abs(np.delete(steps, k)).max() < 1e-3  # one switch, the rest smooth
    assert _max_link_turn(robot, np.full(6, bends[k])) > np.pi / 2
    touched = [robot.pulley_contact(np.full(6, b))[0].touched for b in (bends[k], bends[k + 1])]
    assert touched[0].tolist() != touched[1].tolist()


def test_every_generated_routing_changes_sides_only_along_diagonals() -> None:
    """The README's rule for routes: the generated routings (``Robot.chain``, ``with_routing``
    with each strategy) are continuous paths over the pivots, which the taut model accepts; a
    hand-written side change between joints is accepted by the wrapped model only, and named."""
    generated = [xjoint.Robot.chain(n, m) for n in range(2, 11) for m in range(2, min(n + 1, 6) + 1)]
    base = xjoint.Robot.preset("6j4c")
    for strategy in xjoint.routing_strategies():
        for split in ([2, 2, 2], [1, 2, 3], [3, 2, 1], [1, 1, 1, 1, 1, 1], [4, 2], [6]):
            generated.append(base.with_routing(strategy, split))
    for robot in generated:
        taut = robot.replace(pulley_contact="taut")  # raises, naming the route, for a side change
        assert taut.cable_lengths(np.zeros(robot.n_joints)).shape == (robot.n_cables,)
    jumping = xjoint.Robot.preset("2j2c").with_cables([{"name": "a", "route": ["left", "right"]},
                                                       {"name": "b", "route": ["right", "none"]}])
    assert np.all(np.isfinite(jumping.cable_matrix([0.1, 0.2])))
    with pytest.raises(xjoint.XjointError, match=r"route\[0\].*joint 1.*only along a diagonal bar"):
        jumping.pulley_contact([0.1, 0.2])
    print(f"{len(generated)} generated routings, every one a continuous path")


@pytest.mark.parametrize("name", list(xjoint.presets()))
def test_every_equilibrium_holds_its_pose_with_every_tension_at_least_f_min(name: str) -> None:
    """No cable pushes: at random reachable targets of every preset (end-effector coordinates
    of random poses, or joint angles), with f_min in {0, 1, 10} N, with and without a force on the
    end effector and with warm starts, every equilibrium returned has all tensions >= f_min and
    a static residual d - Z f - J^T f_q below 1e-8 N m (checked with ``static_residual``); the
    others are refused by an error that names, for each cable tried at f_min, why."""
    robot = xjoint.Robot.preset(name)
    n, nc = robot.n_joints, robot.n_cables
    rng = np.random.default_rng(17)
    found = refused = 0
    previous = None
    worst = 0.0
    for _ in range(60):
        alpha = rng.uniform(-0.6, 0.6, n)
        ee = robot.end_effector(alpha)
        if nc - 1 <= 3:
            target = {key: float(ee[i]) for i, key in enumerate(["x", "y", "g"][: nc - 1])}
        else:
            target = {f"alpha{i}": float(alpha[i]) for i in range(nc - 1)}
        f_min = float(rng.choice([0.0, 1.0, 10.0]))
        f_ext = None if rng.random() < 0.5 else rng.normal(size=2) * 3.0
        start = previous if previous is not None and rng.random() < 0.5 else None
        try:
            eq = robot.equilibrium(target, f_min=f_min, f_ext=f_ext, start=start)
        except xjoint.XjointError as e:
            assert "f_min" in str(e) or "equilibrium" in str(e), e
            refused += 1
            continue
        previous = eq
        found += 1
        assert eq.tensions.min() >= f_min - 1e-9, (target, f_min, eq.tensions)
        residual = float(np.abs(robot.static_residual(eq.alpha, eq.tensions, f_ext)).max())
        worst = max(worst, residual)
    print(f"{name}: {found} equilibria (worst residual {worst:.2e} N m), {refused} refused")
    assert found >= 20, (found, refused)
    assert worst < 1e-8, worst


def test_the_statics_refuse_a_cable_that_would_push() -> None:
    """A pose held by a negative tension is no pose (the cable would buckle, slack): the pose
    under tensions, the static residual and the stiffness refuse it, naming the cable's index,
    as the forward dynamics do; zero tension (a slack cable, the rest pose) is accepted."""
    robot = xjoint.Robot.preset("3j3c-prototype")
    pushing = [10.0, -5.0, 10.0]
    calls = {
        "pose_under_tensions": lambda f: robot.pose_under_tensions(f),
        "static_residual": lambda f: robot.static_residual(np.zeros(3), f),
        "stiffness": lambda f: robot.stiffness(np.zeros(3), f),
        "static_residual_with_friction": lambda f: robot.static_residual_with_friction(np.zeros(3), f, "reeling-in"),
        "forward_dynamics": lambda f: robot.forward_dynamics(np.zeros(3), np.zeros(3), f),
    }
    for name, call in calls.items():
        with pytest.raises(xjoint.XjointError, match=r"tensions\[1\].*can only pull.*-5"):
            call(pushing)
        assert np.all(np.isfinite(call([10.0, 0.0, 10.0]))), name

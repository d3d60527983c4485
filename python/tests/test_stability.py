"""Closed-loop linearisation through the Python API."""

import os
import tempfile

import numpy as np
import pytest

import xjoint
from xjoint.papers.seed001 import PAPER_2J2C_DEG, sweep_2j2c, unstable_interval


def _eq(robot, deg):
    a = np.radians([deg, deg])
    return robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)


def test_ctc_has_the_designed_poles_and_the_paper_instability():
    robot = xjoint.Robot.preset("2j2c")
    model = xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="x", omega=10.0), _eq(robot, 20.0))
    assert model.A.shape == (5, 5) and model.stable
    assert np.sum(np.abs(model.poles() + 10.0) < 0.05) == 3
    assert not xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="x"), _eq(robot, 60.0)).stable
    assert xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), _eq(robot, 60.0)).stable
    assert not xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), _eq(robot, 74.0)).stable


def test_2j2c_intervals_beside_the_paper():
    s = sweep_2j2c(step_deg=0.5)
    ctc = unstable_interval(s["alpha_deg"], s["CTC"])
    pctc = unstable_interval(s["alpha_deg"], s["PCTC"])
    assert abs(ctc[0] - PAPER_2J2C_DEG["CTC"][0]) <= 1.0 and abs(ctc[1] - PAPER_2J2C_DEG["CTC"][1]) <= 1.0
    assert 70.0 < pctc[0] < pctc[1] < 78.0
    # the CTC boundaries are the sign changes of B_q and K_q (seed 001 Fig. 7)
    a = s["alpha_deg"]
    for key, bound in (("B_q", ctc[0]), ("K_q", ctc[1])):
        change = a[np.nonzero(np.diff(np.sign(s[key])))[0]]
        assert np.min(np.abs(change - bound)) <= 1.0


def test_admittance_and_joint_ctc_linearise():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0)
    m = xjoint.linearize(robot, xjoint.Admittance(robot, m_d=1.0, d_d=40.0, k_d=100.0), eq)
    assert m.A.shape == (14, 14) and np.all(np.isfinite(m.poles()))
    robot = xjoint.Robot.preset("3x-fully-actuated")
    eq = robot.equilibrium({"alpha0": 0.3, "alpha1": -0.2, "alpha2": 0.4}, f_min=8.5)
    m = xjoint.linearize(robot, xjoint.JointCtc(robot, omega=11.0, friction_compensation=False), eq)
    assert m.stable, "the joint CTC of a fully actuated robot is stable"
    assert np.sum(np.abs(m.poles() + 11.0) < 0.1) >= 6


def test_stability_map_of_the_degenerate_3j3c():
    robot = xjoint.Robot.preset("3j3c-degenerate")
    ax = np.linspace(-80, 80, 9)
    ctc = xjoint.stability_map(robot, lambda r: xjoint.TaskCtc(r, outputs="xy", omega=10.0), axes=np.radians([ax, ax]))
    pctc = xjoint.stability_map(robot, lambda r: xjoint.Pctc(r, outputs="xy", omega=10.0), axes=np.radians([ax, ax]))
    assert ctc.max_real.shape == (9, 9) and ctc.feasible.mean() > 0.95  # the straight pose is singular
    # seed 001 §3.3.2 and §4.3.2: CTC unstable on a large part, PCTC mostly stable
    assert ctc.unstable_share > 0.2 and pctc.unstable_share < 0.15
    # central symmetry of the joint-space map (seed 001 §3.3.2)
    both = ctc.feasible & ctc.feasible[::-1, ::-1]
    unstable = ctc.max_real > -1e-9
    np.testing.assert_array_equal(unstable[both], unstable[::-1, ::-1][both])
    # CTC is stable where alpha_I and alpha_II have opposite signs, far from the axes
    assert ctc.max_real[1, 7] < 0 and ctc.max_real[7, 1] < 0


def test_2j2c_y_and_gamma_are_stable_everywhere():
    from xjoint.papers.seed001 import worst_pole_other_outputs

    worst = worst_pole_other_outputs(step_deg=10.0)
    assert len(worst) == 4 and max(worst.values()) < 0, worst


def test_sampled_model_at_the_control_period():
    robot = xjoint.Robot.preset("2j2c")
    eq = _eq(robot, 20.0)
    cont = xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), eq)
    for period in (1e-3, 1e-4):
        disc = xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), eq, dt=period)
        assert disc.stable and disc.max_modulus < 1.0
    assert abs(disc.max_real - cont.max_real) < 0.02 * abs(cont.max_real)
    # a coarse period destabilises the loop the continuous analysis calls stable
    assert not xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x", omega=10.0), eq, dt=0.05).stable


def _wall_equilibrium(robot, y, force=5.0):
    # seed 000 Eq. 29: the end effector on the wall x = -0.22 m, the wall pushing with `force`
    return robot.equilibrium({"x": -0.22, "y": y}, f_min=10.0, f_ext=[force, 0.0])


def test_dc_gain_identities_of_seed000_at_random_equilibria():
    robot = xjoint.Robot.preset("4j3c-force")
    rng = np.random.default_rng(3)
    for y in rng.uniform(0.12, 0.33, 3):
        eq = _wall_equilibrium(robot, y)
        # Eq. 30: PHFMC, [q_p, f_qf] / [q_p^d, f_qf^d] = I at s = 0
        phfmc = xjoint.Phfmc(robot, outputs="xy", force_outputs="x", omega=12.0, f_desired=5.0)
        m = xjoint.linearize(robot, phfmc, eq, contact="x")
        assert m.A.shape == (8, 8)  # 3 tangent coordinates on the wall, their rates, 2 integrals
        assert np.allclose(m.dc_gain(["q_d1", "f_d0"], ["y", "f_contact"]), np.eye(2), atol=1e-6)
        # Eq. 43: admittance on the wall, desired x = 5 N / K_d behind it
        k_d = rng.uniform(50.0, 200.0)
        adm = xjoint.Admittance(robot, outputs="xy", m_d=1.0, d_d=20.0, k_d=k_d, omega=12.0)
        x, yy = robot.end_effector(eq.alpha)[:2]
        ma = xjoint.linearize(robot, adm, eq, contact="x", reference=[x - 5.0 / k_d, yy])
        g = ma.dc_gain(["q_d1", "q_d0"], ["y", "f_contact"])
        assert np.allclose(g, [[1.0, 0.0], [0.0, -k_d]], atol=1e-6 * k_d), g
    # cobot (after Eq. 53): velocity per unit force = D_d^-1, with the two structural zero poles
    for reduced in rng.uniform(-0.6, 0.6, (3, 2)):
        eq = robot.equilibrium({"reduced0": reduced[0], "reduced1": reduced[1]}, f_min=10.0)
        d_d = rng.uniform(5.0, 100.0, 2)
        cobot = xjoint.Admittance(robot, outputs="xy", m_d=2.0, d_d=d_d, k_d=0.0, omega=12.0)
        mc = xjoint.linearize(robot, cobot, eq, contact="cobot")
        assert mc.structural_zeros == 2 and np.sort(np.abs(mc.poles()))[1] < 1e-6
        assert np.allclose(mc.dc_gain(["f_ext_x", "f_ext_y"], ["x_dot", "y_dot"]), np.diag(1.0 / d_d), atol=1e-6)


def test_poles_agree_with_python_control():
    control = pytest.importorskip("control")
    robot = xjoint.Robot.preset("3j3c-degenerate")
    rng = np.random.default_rng(5)
    for reduced in rng.uniform(-1.2, 1.2, (4, 2)):
        eq = robot.equilibrium({"reduced0": reduced[0], "reduced1": reduced[1]}, f_min=10.0)
        for cls in (xjoint.TaskCtc, xjoint.Pctc):
            m = xjoint.linearize(robot, cls(robot, outputs="xy", omega=12.0), eq)
            sys = m.to_control()
            assert sys.ninputs == len(m.input_labels) and sys.noutputs == len(m.output_labels)
            theirs = np.sort_complex(control.poles(sys))
            assert np.allclose(np.sort_complex(m.poles()), theirs, atol=1e-8 * (1 + np.abs(theirs).max()))
            assert np.allclose(control.evalfr(sys, 2.0j)[:3], m.transfer(2.0j, fold_reference=False)[:3], atol=1e-9)


def test_task_ctc_poles_are_the_designed_ones_plus_the_zeros_of_h_q():
    """seed 001 Eqs. 21-25: G = H_q^-1, so the closed-loop poles are (s + w)^3 per coordinate and the
    transmission zeros of H_q(s) = J_q K_D(s)^-1 T, K_D = M s^2 + D s + K. The zeros are computed from
    the exact (hyper-dual) stiffness, independently of the finite-difference linearisation."""
    from scipy.linalg import eig

    robot = xjoint.Robot.preset("3j3c-degenerate")
    _, T = robot.metamodules()
    rng = np.random.default_rng(11)
    omega = 30.0  # away from the zeros of H_q here, so that the root clusters stay apart
    for reduced in rng.uniform(-1.2, 1.2, (4, 2)):
        eq = robot.equilibrium({"reduced0": reduced[0], "reduced1": reduced[1]}, f_min=10.0)
        model = xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="xy", omega=omega), eq)
        n = robot.n_joints
        M = robot.mass_matrix(eq.alpha)
        K = robot.stiffness(eq.alpha, eq.tensions)
        # viscous part of d(alpha, alpha_dot): central differences cancel the quadratic Coriolis terms
        D = np.column_stack([(robot.bias(eq.alpha, e) - robot.bias(eq.alpha, -e)) / 2.0 for e in np.eye(robot.n_joints)])
        J = robot.jacobian(eq.alpha, "xy")
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
        b = np.vstack([np.zeros((n, 2)), np.linalg.solve(M, T)])
        c = np.hstack([J, np.zeros((2, n))])
        pencil = np.block([[a, b], [c, np.zeros((2, 2))]])
        mass = np.block([[np.eye(2 * n), np.zeros((2 * n, 2))], [np.zeros((2, 2 * n + 2))]])
        w = eig(pencil, mass, right=False)
        zeros = w[np.abs(w) < 1e5]  # the infinite eigenvalues come out as huge or inf
        got = model.poles()
        assert len(zeros) == 2 and len(got) == 8
        for z in zeros:
            assert np.min(np.abs(got - z)) < 2e-4 * (1 + abs(z)), (z, got)
        # the six others form (s + w)^3 per coordinate: differencing noise splits a multiple root by
        # ~ eps^(1/3), while their mean stays at -w
        designed = got[np.argsort(np.abs(got + omega))[:6]]
        assert np.max(np.abs(designed + omega)) < 2e-2 * omega
        assert abs(designed.mean() + omega) < 1e-5 * omega


def test_map_closed_form_agrees_with_the_differenced_controller_and_python_control():
    control = pytest.importorskip("control")
    ax = np.linspace(-85, 85, 7)
    for name in ("3j3c-degenerate", "3j3c-prototype"):
        robot = xjoint.Robot.preset(name)
        for cls in (xjoint.TaskCtc, xjoint.Pctc):
            ctrl = cls(robot, outputs="xy", omega=12.0)
            fast = xjoint.stability_map(robot, ctrl, axes=np.radians([ax, ax]))
            slow = xjoint.stability_map(robot, ctrl, axes=np.radians([ax, ax]), closed_form=False, threads=1)
            np.testing.assert_array_equal(fast.feasible, slow.feasible)
            np.testing.assert_array_equal(fast.status, slow.status)
            np.testing.assert_array_equal(fast.feasible, fast.status == 0)
            ok = fast.feasible  # the straight pose (a singularity of y) is not a feasible point
            if name == "3j3c-degenerate":
                assert fast.status[3, 3] == 2 and fast.status_counts()["singular coordinates"] == 1
            elif cls is xjoint.TaskCtc:
                # a taut model equilibrium exists at (28.3, 0) deg, but CTC's tension distribution fails there
                assert fast.status[4, 3] == 3 and fast.status_counts()["no equilibrium"] > 0
            assert ok.sum() > 20
            assert np.array_equal(fast.max_real[ok] > -1e-9, slow.max_real[ok] > -1e-9)
            # differencing noise splits the designed multiple pole at -omega by ~ eps^(1/3)
            np.testing.assert_allclose(fast.max_real[ok], slow.max_real[ok], rtol=2e-2)
            # the map's eigenvalues (nalgebra, in Rust) against python-control's from the same closed loop
            for i, j in zip(*np.nonzero(ok)[:2]):
                if (i + j) % 5:
                    continue
                reduced = np.radians([ax[i], ax[j]])
                eq = robot.equilibrium({"reduced0": reduced[0], "reduced1": reduced[1]}, f_min=10.0, start=fast.alpha[i, j])
                assert np.allclose(eq.alpha, fast.alpha[i, j], atol=1e-9)
                model = xjoint.linearize(robot, cls(robot, outputs="xy", omega=12.0), eq, closed_form=True)
                theirs = np.max(control.poles(model.to_control()).real)
                # the designed triple pole at -omega is ill-conditioned in any eigensolver (~ 1e-16^(1/3))
                tol = 2e-3 if abs(theirs + 12.0) < 0.5 else 1e-8
                assert abs(theirs - fast.max_real[i, j]) < tol * (1 + abs(theirs)), (theirs, fast.max_real[i, j])
    # a saved map reads back
    path = os.path.join(tempfile.mkdtemp(), "map.npz")
    fast.save(path)
    data = np.load(path)
    np.testing.assert_array_equal(data["feasible"], fast.feasible)
    np.testing.assert_array_equal(data["status"], fast.status)
    assert data["alpha"].shape == (7, 7, 3) and np.allclose(data["axes1"], np.radians(ax))


def test_pctc_needs_a_minimal_viscous_friction():
    """seed 001 §4.3.1 (Fig. 12): PCTC needs f_v above a minimum; CTC is insensitive to it."""
    from xjoint.papers.seed001 import pctc_over_friction

    s = pctc_over_friction(step_deg=5.0, n_friction=5)  # f_v = 1e-4 ... 1
    unstable_share = (s["max_real"] > -1e-9).mean(axis=1)
    assert unstable_share[0] > 0.5 and unstable_share[-1] < 0.1
    robot = xjoint.Robot.preset("2j2c")
    for f_v in (1e-4, 0.1):
        r = robot.replace(f_v=f_v)
        assert xjoint.linearize(r, xjoint.TaskCtc(r, outputs="x"), _eq(r, 30.0)).stable
        assert not xjoint.linearize(r, xjoint.TaskCtc(r, outputs="x"), _eq(r, 60.0)).stable


def test_controlled_coordinates_converge_to_the_reference_at_dc():
    """seed 001 after Eq. 37: H_q(0) G_2(0) = I (and G = H_q^-1 for CTC): a step on q_d is followed."""
    rng = np.random.default_rng(8)
    for name in ("3j3c-degenerate", "3j3c-prototype"):
        robot = xjoint.Robot.preset(name)
        for reduced in rng.uniform(-0.7, 0.7, (2, 2)):
            eq = robot.equilibrium({"reduced0": reduced[0], "reduced1": reduced[1]}, f_min=10.0)
            for cls in (xjoint.TaskCtc, xjoint.Pctc):
                m = xjoint.linearize(robot, cls(robot, outputs="xy", omega=12.0), eq)
                if m.stable:
                    assert np.allclose(m.dc_gain(["q_d0", "q_d1"], ["x", "y"]), np.eye(2), atol=1e-6)
                # G(s) = H_q^-1(s) exactly for CTC: q follows q_d at every s, not only at s = 0
                if cls is xjoint.TaskCtc:
                    assert np.allclose(m.transfer(3.0j, ["q_d0", "q_d1"], ["x", "y"]), np.eye(2), atol=1e-6)


def test_sampled_cobot_sees_the_discrete_admittance_limit():
    """At T = 10 ms the Eq. 33 integration of seed 000 has the pole 1 - D_d T / M_d: unstable for
    M_d < D_d T / 2, stable in continuous time and at 1 ms."""
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"reduced0": 0.3, "reduced1": -0.4}, f_min=10.0)

    def model(m_d, period):
        ctrl = xjoint.Admittance(robot, outputs="xy", m_d=m_d, d_d=40.0, k_d=0.0, omega=12.0)
        return xjoint.linearize(robot, ctrl, eq, contact="cobot", dt=period)

    assert model(0.1, None).stable and model(0.1, 1e-3).stable and not model(0.1, 1e-2).stable
    assert model(0.5, 1e-2).stable
    # the admittance pole itself: |1 - D_d T / M_d| = 3 for M_d = 0.1
    assert np.isclose(model(0.1, 1e-2).max_modulus, 3.0, rtol=1e-3)


def test_stability_along_the_wall_path():
    """seed 000 Fig. 5: PHFMC stable along the wall x = -0.22 m; admittance with M_d = 1 too (Fig. 7b)."""
    robot = xjoint.Robot.preset("4j3c-force")
    targets = [{"x": -0.22, "y": y} for y in np.linspace(0.12, 0.33, 6)]
    path = xjoint.stability_path(robot, xjoint.Phfmc(robot, force_outputs="x", omega=12.0, f_desired=5.0), targets,
                                 f_ext=[5.0, 0.0], contact="x")
    assert path.feasible.all() and path.unstable_share == 0.0 and path.alpha.shape == (6, 4)
    assert np.allclose([robot.end_effector(a)[0] for a in path.alpha], -0.22)


def test_stability_map_rejects_bad_settings():
    robot = xjoint.Robot.preset("3j3c-degenerate")
    ax = np.linspace(-30, 30, 3)
    with pytest.raises(ValueError, match="outputs"):
        xjoint.stability_map(robot, xjoint.Pctc(robot, outputs="xy"), axes=np.radians([ax, ax]), outputs="xg")
    with pytest.raises(ValueError, match="f_min"):
        xjoint.stability_map(robot, xjoint.Pctc(robot, outputs="xy"), axes=np.radians([ax, ax]), f_min=-1.0)
    with pytest.raises(ValueError, match="axes"):
        xjoint.stability_map(robot, xjoint.Pctc(robot, outputs="xy"), axes=np.radians([ax]))


def test_sampled_models_have_inputs_outputs_and_the_same_dc_gains():
    control = pytest.importorskip("control")
    robot = xjoint.Robot.preset("3j3c-prototype")
    eq = robot.equilibrium({"reduced0": 0.6, "reduced1": -0.5}, f_min=10.0)
    m = xjoint.linearize(robot, xjoint.Pctc(robot, outputs="xy", omega=12.0), eq, dt=1e-3)
    assert m.stable and m.B.shape == (8, 8) and m.output_labels[:2] == ["x", "y"]
    assert np.allclose(m.dc_gain(["q_d0", "q_d1"], ["x", "y"]), np.eye(2), atol=1e-6)
    sys = m.to_control()
    z = np.exp(2j * 1e-3)
    assert sys.dt == 1e-3 and np.allclose(control.evalfr(sys, z), m.transfer(z), atol=1e-9)
    r4 = xjoint.Robot.preset("4j3c-force")
    eq4 = r4.equilibrium({"reduced0": 0.3, "reduced1": -0.4}, f_min=10.0)
    cobot = xjoint.Admittance(r4, outputs="xy", m_d=2.0, d_d=40.0, k_d=0.0, omega=12.0)
    md = xjoint.linearize(r4, cobot, eq4, contact="cobot", dt=1e-3)
    assert np.allclose(md.dc_gain(["f_ext_x", "f_ext_y"], ["x_dot", "y_dot"]), np.eye(2) / 40.0, atol=1e-5)


def test_singular_points_are_not_stability_results():
    robot = xjoint.Robot.preset("3j3c-degenerate")
    ax = np.linspace(-20, 20, 5)  # the straight pose (0, 0) is a singularity of y
    m = xjoint.stability_map(robot, xjoint.TaskCtc(robot, outputs="xy"), axes=np.radians([ax, ax]))
    assert not m.feasible[2, 2] and m.feasible.sum() == 24 and np.isnan(m.max_real[2, 2])


def test_linearisation_refuses_what_it_cannot_model():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = _wall_equilibrium(robot, 0.25)
    sup = xjoint.ContactSupervisor(robot, f_desired=5.0)
    for period in (None, 1e-3):  # its contact mode is hidden state: an error, not a wrong model or a panic
        with pytest.raises(xjoint.XjointError, match="supervisor"):
            xjoint.linearize(robot, sup, eq, contact=None if period else "x", dt=period)
    # not an equilibrium of the closed loop (a tangential force the PHFMC does not compensate)
    with pytest.raises(xjoint.XjointError, match="not at rest"):
        xjoint.linearize(robot, xjoint.Phfmc(robot, force_outputs="x", f_desired=5.0), eq, contact="x", f_ext=[5.0, 2.0])
    with pytest.raises(ValueError, match="wall"):
        xjoint.linearize(robot, xjoint.Phfmc(robot, force_outputs="x", f_desired=5.0), eq,
                         contact=xjoint.Wall(position=-0.5))
    free = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0, f_ext=[1.0, -0.5])
    with pytest.raises(ValueError, match="external force"):
        xjoint.linearize(robot, xjoint.Pctc(robot), free, closed_form=True)
    with pytest.raises(ValueError, match="motion controllers"):
        xjoint.stability_map(robot, xjoint.Phfmc(robot, force_outputs="x"), axes=np.radians([np.zeros(1), np.zeros(1)]))


def test_linearisation_with_a_wrench_and_an_admittance_under_a_user_force():
    robot = xjoint.Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": -0.12, "y": 0.33}, f_min=10.0, f_ext=[1.0, -0.5, 0.02])  # with a moment m_z
    assert xjoint.linearize(robot, xjoint.Pctc(robot, omega=12.0), eq).stable
    # the admittance at rest under the user's force: q_d = q - f / K_d by default (seed 000 Eq. 32)
    m = xjoint.linearize(robot, xjoint.Admittance(robot, m_d=1.0, d_d=40.0, k_d=100.0, omega=12.0), eq, contact="cobot")
    assert m.stable and m.structural_zeros == 0


def test_ctrl_c_stops_a_long_map_a_workspace_map_and_a_simulation(capfd):
    """A map or a run goes on in the core without the GIL, yet a SIGINT (Ctrl-C)
    raises KeyboardInterrupt, the core stops (the map's progress bar ends short of its
    points), and the next call works."""
    import _thread
    import re
    import signal
    import threading

    robot = xjoint.Robot.preset("3j3c-prototype")
    ctrl = xjoint.Pctc(robot)
    big = [np.linspace(-90, 90, 801)] * 2  # several seconds on this machine
    eq = robot.equilibrium({"x": -0.05, "y": 0.25}, f_min=10.0)
    long_run = xjoint.trajectory.cycloidal(robot.end_effector(eq.alpha)[:2], [-0.05, 0.25], 60.0)
    # Python's own SIGINT handler, as in a terminal: a process started in the background by a
    # shell without job control inherits SIGINT ignored, and interrupt_main then does nothing
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        for run in (lambda: xjoint.stability_map(robot, ctrl, axes=np.radians(big), progress=True),
                    lambda: xjoint.feasible_workspace(robot, axes=np.radians(big), f_max=60.0),
                    lambda: xjoint.simulate(robot, ctrl, long_run, duration=60.0, substeps=100, alpha0=eq.alpha)):
            timer = threading.Timer(0.2, lambda: _thread.interrupt_main(signal.SIGINT))
            timer.start()
            with pytest.raises(KeyboardInterrupt):
                run()
            timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    counts = re.findall(r"(\d+)/(\d+)", capfd.readouterr().err)
    done, total = (int(v) for v in counts[-1])
    assert 0 < done < total, f"the map stopped at {done} of {total} points"
    small = xjoint.stability_map(robot, ctrl, axes=np.radians([np.linspace(-30, 30, 5)] * 2))
    assert small.feasible.shape == (5, 5)

"""Motor friction beyond seed 003 Eq. 37: Stribeck and LuGre plants, their identification, and
the low-velocity torque reconstruction with and without them (the laws are tested in
crates/xjoint/src/model/friction.rs)."""

import copy
import dataclasses
import os

import numpy as np
import pytest

import xjoint
from xjoint import ident
from xjoint.scenario import Scenario, load

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
STRIBECK = {"motor_friction_model": "stribeck", "f_breakaway": [18.0, 22.0, 24.0, 20.0], "stribeck_velocity": 3.0,
            "motor_viscous": 0.05}
LUGRE = {**STRIBECK, "motor_friction_model": "lugre", "lugre_sigma0": 300.0, "lugre_sigma1": 2.0}


def _identification_run(changes: dict, substeps: int = 10) -> xjoint.scenario.Run:
    # seed 003 §5's identification trajectory on a rigid-cable plant with the motors' friction law
    sc = load(os.path.join(EXAMPLES, "seed003-sec5-identification.toml"))
    data = copy.deepcopy(sc.data)
    data["plant"]["cables"] = "rigid"
    data["simulation"]["substeps"] = substeps
    data["robot"]["changes"] = changes
    run = Scenario(data, sc.origin, sc.base_dir).run()[0]
    assert run.result.stopped is None
    return run


def _first(s: ident.Samples, seconds: float) -> ident.Samples:
    keep = s.t < s.t[0] + seconds
    return dataclasses.replace(s, **{f.name: getattr(s, f.name)[keep] for f in dataclasses.fields(s)})


def test_bad_friction_laws_are_named():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    with pytest.raises(xjoint.XjointError, match=r"friction.motor_model.*lugre"):
        robot.replace(motor_friction_model="coulomb")
    with pytest.raises(xjoint.XjointError, match="friction.lugre_sigma0"):
        robot.replace(motor_friction_model="lugre")
    with pytest.raises(xjoint.XjointError, match="friction.stribeck_velocity"):
        robot.replace(motor_friction_model="stribeck", stribeck_velocity=0.0)
    with pytest.raises(xjoint.XjointError, match="friction.stribeck_regularisation"):
        robot.replace(motor_friction_model="stribeck", stribeck_regularisation=-1e-3)
    lugre = robot.replace(**LUGRE)
    with pytest.raises(xjoint.XjointError, match="theta_dot"):
        lugre._native.motor_friction_along([0.0, 1.0], [[0.0] * 4])


def test_the_default_law_is_seed_003_eq_37_along_any_motion():
    robot = xjoint.Robot.preset("3x-fully-actuated")
    t = np.linspace(0.0, 1.0, 50)
    rates = np.column_stack([np.sin(5 * t + j) * 10 for j in range(4)])
    along = np.asarray(robot._native.motor_friction_along(t.tolist(), rates.tolist()))
    f_s = np.asarray(robot.description()["friction"]["f_s"])
    assert np.allclose(along, (2 / np.pi) * np.arctan(0.5 * rates) * f_s, rtol=1e-14, atol=0.0)


def test_the_stribeck_law_is_lugres_steady_state_with_its_breakaway_peak_at_low_speed():
    # through the public call, both laws: v_eps = v_s / 100 = 0.03 rad/s by default
    robot = xjoint.Robot.preset("3x-fully-actuated")
    stribeck, lugre = robot.replace(**STRIBECK), robot.replace(**LUGRE)
    v_s, v_eps, f_b = 3.0, 0.03, np.asarray(STRIBECK["f_breakaway"])
    f_s = np.asarray(robot.description()["friction"]["f_s"])
    speeds = np.array([-30.0, -3.0, -10 * v_eps, 10 * v_eps, 0.5, 1.0, 3.0, 10.0, 30.0])
    curve = stribeck.motor_friction(np.zeros(speeds.size), speeds[:, None] * np.ones(4))
    # LuGre at a constant rate, held long past its bristles' time constant g / (sigma_0 |v|)
    steady = np.array([lugre.motor_friction([0.0, 1e3 / abs(v)], [[v] * 4] * 2)[-1] for v in speeds])
    # |v| >= 10 v_eps: g(v) (1 - tanh(10)) = 4e-9 g(v) apart, 1e-7 N here
    assert np.abs(curve - steady).max() < 1e-6, np.abs(curve - steady).max()
    # the Stribeck curve: a peak within 1 % of (f_b - f_s) of f_b below v_s / 10, falling to the
    # Coulomb level f_s (plus f_visc v) at a few v_s
    v = np.geomspace(1e-4, v_s, 20001)
    f = stribeck.motor_friction(np.zeros(v.size), v[:, None] * np.ones(4))
    assert np.all(f.max(axis=0) <= f_b) and np.all(f_b - f.max(axis=0) < 0.01 * (f_b - f_s)), f.max(axis=0)
    assert np.all(v[f.argmax(axis=0)] < v_s / 10), v[f.argmax(axis=0)]
    fast = stribeck.motor_friction([0.0], [[3 * v_s] * 4])[0]
    assert np.allclose(fast, f_s + (f_b - f_s) * np.exp(-9.0) + 0.05 * 3 * v_s, rtol=1e-12)
    # the regularisation is a field of its own, not Eq. 37's c_s
    wide = robot.replace(**STRIBECK, stribeck_regularisation=0.3)
    assert np.allclose(wide.motor_friction([0.0], [[0.3] * 4])[0], (f_b + (f_s - f_b) * (1 - np.exp(-0.01))) * np.tanh(1.0)
                       + 0.015, rtol=1e-12)
    assert np.array_equal(stribeck.replace(c_s=5.0).motor_friction([0.0], [[0.1] * 4]),
                          stribeck.motor_friction([0.0], [[0.1] * 4]))


def test_a_stribeck_plant_too_stiff_for_its_step_is_refused_by_name():
    # the regularised slope f_b / v_eps = 800 N s/rad at rest acts on the motors: at 10 substeps
    # of the 2 ms control period the rigid plant's semi-implicit Euler step is too long
    with pytest.raises(xjoint.XjointError, match=r"substeps.*motors' friction.*stribeck_regularisation.*substeps >= \d+"):
        _identification_run(STRIBECK)


def test_a_stribeck_plant_is_identified():
    # the rigid plant needs 80 substeps for the law's regularised slope (the test above). The
    # law's sign turns over v_eps = 0.03 rad/s at the motor, below what seed 003's data resolve
    # (12-bit encoders at 31.25 Hz: 0.05 rad/s); from exact sensors at 125 Hz it is recovered
    run = _identification_run(STRIBECK, substeps=80)
    m = ident.measurements_from_simulation(run.result, camera_rate=125.0, motor_resolution_bits=None, seed=1)
    s = ident.prepare(run.robot, m, rate=125.0, cutoff_hz=30.0)
    fit = ident.identify_motor_friction(run.robot, s, "stribeck")
    f = run.robot.description()["friction"]
    assert np.all(np.abs(fit.group("f_s") - f["f_s"]) / np.asarray(f["f_s"]) < 0.05)
    assert np.all(np.abs(fit.group("f_breakaway") - f["f_breakaway"]) / np.asarray(f["f_breakaway"]) < 0.05)
    assert abs(fit["stribeck_velocity"] - 3.0) < 0.3


def test_a_lugre_plant_is_identified_from_fast_data_and_reconstructed_better_at_low_speed():
    run = _identification_run(LUGRE)
    # seed 003's rates: 31.25 Hz, a 30 Hz camera, 12-bit encoders; Eq. 37 against the LuGre fit
    s = ident.prepare(run.robot, ident.measurements_from_simulation(run.result, seed=1))
    atan = ident.identify_friction(run.robot, s)
    lugre = ident.identify_motor_friction(run.robot, s, "lugre")
    eq37 = ident.friction_reconstruction(run.robot.replace(motor_friction_model="atan", f_s=atan.values.tolist()), s)
    ours = ident.friction_reconstruction(ident.with_motor_friction(run.robot, "lugre", lugre), s)
    assert ours[1] < 0.5 * eq37[1]  # the slow samples: what Eq. 37 misses
    # exact sensors at 125 Hz: the bristles' stiffness and the static parameters are recovered
    fast = ident.prepare(run.robot, ident.measurements_from_simulation(run.result, camera_rate=125.0, motor_resolution_bits=None,
                                                                      seed=1), rate=125.0, cutoff_hz=30.0)
    fit = ident.identify_motor_friction(run.robot, _first(fast, 25.0), "lugre")
    f = run.robot.description()["friction"]
    for key, tolerance in (("f_s", 0.05), ("f_breakaway", 0.05), ("lugre_sigma0", 0.10)):
        truth = np.broadcast_to(np.asarray(f[key], dtype=float), (4,))
        assert np.all(np.abs(fit.group(key) - truth) / truth < tolerance), (key, fit.group(key))


@pytest.mark.parametrize("law", ["atan", "stribeck", "lugre"])
def test_motor_friction_never_gives_power(law: str) -> None:
    """Dissipation of every motor friction law through the public call: a static law's force has
    the sign of the rate at every random rate (f v >= 0); LuGre's, over whole periods of random
    sinusoidal motions, takes energy (the work of f over a cycle, where the bristles' stored energy
    returns to its value, is >= 0)."""
    robot = xjoint.Robot.preset("3x-fully-actuated")
    if law != "atan":
        robot = robot.replace(**(STRIBECK if law == "stribeck" else LUGRE))
    rng = np.random.default_rng(11)
    if law != "lugre":
        rates = rng.normal(scale=rng.choice([0.1, 1.0, 10.0], size=(2000, 1)), size=(2000, 4))
        f = robot.motor_friction(np.zeros(2000), rates)
        assert np.all(f * rates >= 0.0), (f * rates).min()
        return
    for _ in range(20):
        omega, amplitude = rng.uniform(1.0, 20.0), rng.uniform(0.05, 20.0)
        t = np.linspace(0.0, 6 * 2 * np.pi / omega, 6001)
        rates = amplitude * np.sin(omega * t[:, None] + rng.uniform(0, 2 * np.pi, size=4))
        f = robot.motor_friction(t, rates)
        last = t >= t[-1] - 2 * np.pi / omega  # the last period, past the start from rest
        work = np.trapezoid((f * rates)[last], t[last], axis=0)
        assert np.all(work >= -1e-6 * np.abs(f * rates)[last].max()), work

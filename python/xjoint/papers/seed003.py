"""Seed 003 (Fasquelle et al. 2022, the 3-X fully actuated robot): the identification of the
motor friction and the cable stiffness (§5, Tables 1-2, Figs. 4-7) from a simulated run of the
identification trajectory, the joint angles from the motor encoders with the identified cable
models (§5.5, Fig. 8), and the joint-space CTC tests of Table 3 (§7, and on the identification
trajectory with and without pulleys in the control model).
"""

from __future__ import annotations

import copy
import os
from typing import Any

import numpy as np

from .. import ident
from ..robot import Robot
from ..scenario import Scenario, load
from ..sim import SimResult
from . import EXAMPLES

# seed 003 Table 1 (identification with Eqs. 44-45, and with Eqs. 46-47) and Table 2
PAPER_TABLE1: dict[str, Any] = {
    "f_s": ([14.42, 17.65, 18.77, 16.18], [14.13, 17.70, 18.97, 16.29]),
    "k": [10454.0, 9256.0, 8319.0, 5336.0],
    "c_a": [805.0, 333.0, -218.0, 370.0],
}
PAPER_TABLE2: dict[str, list[float]] = {"k": [5378.0, 5364.0, 6231.0, 1908.0], "lambda": [103.3, 88.7, 53.2, 120.9],
                                        "c_a": [516.8, 185.9, -273.3, 241.5]}
#: seed 003 Fig. 8: mean ``|alpha_hat - alpha_camera|`` [deg] by Eq. 33 and by Eq. 35, per cable model
PAPER_FIG8 = {"inelastic (x_c = 0)": (7.87, 2.79), "model 1 (k of Table 1 style, lambda = 0)": (1.67, 1.84),
              "model 2 (k, lambda of Table 2 style)": (1.51, 1.36)}
# seed 003 Table 3: (e_alpha, e) [deg] of the control with and without pulleys, simulated on the
# identification trajectory with the rigid and the identified cable model
PAPER_TABLE3 = {("with pulleys", "rigid"): (0.35, 0.08), ("with pulleys", "elastic"): (1.68, 0.11),
                ("without pulleys", "rigid"): (2.00, 0.21), ("without pulleys", "elastic"): (2.88, 0.26)}
#: seed 003 §5.3: the mean torque reconstruction error with and without the friction model (printed
#: "0.18 Nm rad^-1" and "0.55": read as N m)
PAPER_TORQUE_ERROR = (0.18, 0.55)
#: seed 003 §5.4: the mean tension reconstruction error with constant stiffness and with model 2 [N]
PAPER_TENSION_ERROR = (6.88, 4.75)
#: the scenario of examples/ whose run is identified
IDENTIFICATION_SCENARIO = "seed003-sec5-identification"
#: the camera of the identification: exact, then with Gaussian noise [deg]
CAMERA_NOISE_DEG = (0.0, 1.0)
CUTOFF_HZ = ident.CUTOFF_HZ
#: §5.3: the damping of every cable in the elongation prediction of Eq. 58 [N s/m]
ESTIMATOR_DAMPING = 3000.0


def plant_parameters(robot: Robot) -> dict[str, list[float]]:
    """What the simulated plant really has: f_s, and k, lambda, c_a of its cable model 2."""
    desc = robot.description()
    el = desc["elasticity"]
    c_a = el["c_a"] if isinstance(el["c_a"], list) else [el["c_a"]] * robot.n_cables
    return {"f_s": desc["friction"]["f_s"], "k": el["k"], "lambda": el["lambda"], "c_a": c_a}


def identify_run(robot: Robot, result: SimResult) -> dict[str, Any]:
    """The three identifications of §5 from ``result`` (a run of the identification scenario),
    for each camera of :data:`CAMERA_NOISE_DEG`: ``measured[noise]`` (the measurements),
    ``fits[noise]`` = (samples, friction alone, constant stiffness, stiffness growing with tension),
    ``reconstructions[noise]`` = (torques Gamma_m, Gamma_rf, Gamma_r; tensions (from the forces, from
    the model) with constant stiffness; the same with model 2) and ``errors``: (noise, mean torque
    error with and without friction, mean tension error with constant stiffness and with model 2)."""
    fits: dict[float, tuple[ident.Samples, ident.Identification, ident.Identification, ident.Identification]] = {}
    measured: dict[float, ident.Measurements] = {}
    reconstructions: dict[float, tuple[Any, ...]] = {}
    errors = []
    for noise in CAMERA_NOISE_DEG:
        data = measured[noise] = ident.measurements_from_simulation(result, camera_noise=np.radians(noise), seed=1)
        s = ident.prepare(robot, data, cutoff_hz=CUTOFF_HZ)
        friction = ident.identify_friction(robot, s)
        linear = ident.identify_linear_cables(robot, s)
        variable = ident.identify_variable_stiffness(robot, s, friction.values)
        fits[noise] = (s, friction, linear, variable)
    for noise in CAMERA_NOISE_DEG:
        s, friction, linear, variable = fits[noise]
        gm, grf, gr = ident.torque_reconstruction(robot, s, friction.values)
        lin = ident.tension_reconstruction(robot, s, linear.group("f_s"), linear)
        var = ident.tension_reconstruction(robot, s, friction.values, variable)
        reconstructions[noise] = (gm, grf, gr, lin, var)
        errors.append((noise, np.abs(gm - grf).mean(), np.abs(gm - gr).mean(), np.abs(lin[0] - lin[1]).mean(),
                       np.abs(var[0] - var[1]).mean()))
    return {"measured": measured, "fits": fits, "reconstructions": reconstructions, "errors": errors}


def recovery(robot: Robot, fits: dict[float, Any]) -> dict[float, dict[str, float]]:
    """Largest relative error [%] against the plant of f_s from the friction-alone fit (rigid cables,
    Eqs. 46-47: Table 1's second number), ``f_s_joint``: f_s from the joint fit with a constant cable
    stiffness (Eqs. 44-45: Table 1's first number; the plant's cables follow model 2, so a constant
    k is a wrong model and biases f_s), and of model 2's k, lambda, c_a."""
    truth = plant_parameters(robot)

    def rel(got: Any, want: Any) -> float:
        return float(100.0 * np.max(np.abs(np.asarray(got) - want) / np.abs(want)))

    out = {}
    for noise, (_, friction, linear, variable) in fits.items():
        out[noise] = {"f_s": rel(friction.values, truth["f_s"]), "f_s_joint": rel(linear.group("f_s"), truth["f_s"]),
                      "k": rel(variable.group("k"), truth["k"]),
                      "lambda": rel(variable.group("lambda"), truth["lambda"]), "c_a": rel(variable.group("c_a"), truth["c_a"])}
    return out


def encoder_estimates(robot: Robot, result: SimResult, data: ident.Measurements,
                      fit: tuple[Any, ...]) -> list[tuple[str, float, float, float, float]]:
    """§5.5, Fig. 8: alpha from the motor encoders, the elongations predicted by Eq. 58 from the
    forces with the cable models of ``fit`` (c_a = 3000 N s/m for all, §5.3), against the camera of
    ``data`` and against the plant: (model, Eq. 33 error, its true error, Eq. 35 error, its true error) [deg]."""
    _, friction, linear, variable = fit
    camera = np.column_stack([np.interp(data.t, data.t_camera, a) for a in data.alpha_camera.T])
    every = np.arange(0, len(data.t), 16)  # Eq. 33 at 31.25 Hz
    models: dict[str, dict[str, Any] | None] = {
        "inelastic (x_c = 0)": None,
        "model 1 (k of Table 1 style, lambda = 0)": dict(k=linear.group("k"), lambda_=0.0),
        "model 2 (k, lambda of Table 2 style)": dict(k=variable.group("k"), lambda_=variable.group("lambda")),
        "model 2, stiffness at t_c instead of f in Eq. 58": dict(k=variable.group("k"), lambda_=variable.group("lambda"),
                                                                 stiffness_at_tension=True),
    }
    out = []
    for label, kw in models.items():
        x = None if kw is None else ident.predicted_elongation(robot, data.t, data.theta, data.f, c_a=ESTIMATOR_DAMPING,
                                                               f_s=friction.values, **kw)
        tri = ident.reconstruct_alpha(robot, data.theta[every], None if x is None else x[every], method="triangular")
        pinv = ident.reconstruct_alpha(robot, data.theta, x)
        out.append((label, float(np.degrees(np.abs(tri - camera[every])).mean()),
                    float(np.degrees(np.abs(tri - result.alpha[every])).mean()),
                    float(np.degrees(np.abs(pinv - camera)).mean()), float(np.degrees(np.abs(pinv - result.alpha)).mean())))
    return out


def estimation_and_tracking(r: SimResult) -> tuple[float, float]:
    """Seed 003 Table 3's errors [deg]: e_alpha = mean ``|alpha - alpha_hat|``, e = mean ``|alpha_d - alpha_hat|``."""
    return (float(np.degrees(np.abs(r.alpha - r.alpha_measured)).mean()),
            float(np.degrees(np.abs(r.q_d - r.alpha_measured)).mean()))


def table3_tests(examples: str = EXAMPLES) -> dict[str, Any] | None:
    """Table 3 style: the tests 1-3 of ``seed003-sec7-3x-joint-ctc.toml`` on a rigid-cable and an
    elastic-cable plant. ``rows``: (plant, test, e_alpha, e, true e = mean ``|alpha_d - alpha|``,
    stopped); ``paper``: the scenario's [paper] table. None without the scenario file."""
    path = os.path.join(examples, "seed003-sec7-3x-joint-ctc.toml")
    if not os.path.exists(path):
        return None
    sc = load(path)
    rows = []
    for plant in ("rigid", "elastic"):
        over: dict[str, Any] = {"plant": {"cables": plant}}
        if plant == "rigid":
            over["simulation"] = {"substeps": 10}
        data = dict(sc.data)
        data["variants"] = [{**v, **{k: {**v.get(k, {}), **val} for k, val in over.items()}} for v in sc.data["variants"]]
        for run in Scenario(data, sc.origin, sc.base_dir).run():
            r = run.result
            e_alpha, e = estimation_and_tracking(r)
            e_true = np.degrees(np.abs(r.q_d - r.alpha)).mean()
            rows.append((plant, run.label, e_alpha, e, e_true, r.stopped))
    return {"rows": rows, "paper": sc.paper}


def table3_identification_trajectory(examples: str = EXAMPLES) -> dict[tuple[str, str], tuple[float, float, bool]] | None:
    """Seed 003 Table 3 itself: the identification trajectory under a control that compensates the
    friction and estimates alpha by Eq. 35 without elasticity, its model with the pulleys or
    with r = 0, on the plant with rigid or with elastic cables (Table 2): (e_alpha, e, stopped)
    by (model, plant). None without the scenario file."""
    path = os.path.join(examples, "seed003-sec5-identification.toml")
    if not os.path.exists(path):
        return None
    sc = load(path)
    cells = {}
    for model_label, model in (("with pulleys", None), ("without pulleys", {"pulley_radius": 0.0})):
        for plant in ("rigid", "elastic"):
            data = copy.deepcopy(sc.data)
            data["plant"]["cables"] = plant
            data["controller"]["friction_compensation"] = True
            data["sensors"]["estimator_elastic"] = False
            if plant == "rigid":
                data["simulation"]["substeps"] = 10
            if model:
                data["controller"]["model"] = model
            r = Scenario(data, sc.origin, sc.base_dir).run()[0].result
            e_alpha, e = estimation_and_tracking(r)
            cells[(model_label, plant)] = (e_alpha, e, r.stopped is not None)
    return cells


def _example_study(name: str, **settings: Any) -> Any:
    import dataclasses

    from .. import study

    s = study.load(os.path.join(EXAMPLES, "studies", name))
    return dataclasses.replace(s, settings={**s.settings, **settings})


def routing_study(output: str, *, grid: int | None = None, workers: int | None = None) -> list[dict[str, Any]]:
    """Seed 003 §8: the ten-joint, four-cable robot with each routing strategy and each split
    of its joints into three metamodules (``examples/studies/seed003-10j4c-routing.toml``; its
    ``grid`` unless given), run on Dask; the rows are stored in ``output`` (Parquet)."""
    from .. import study

    s = _example_study("seed003-10j4c-routing.toml", **({} if grid is None else {"grid": grid}))
    return study.run(s, output, workers=workers).rows


def cable_count_study(output: str, *, grid: int | None = None, workers: int | None = None) -> list[dict[str, Any]]:
    """Seed 003 §2.2: the 3-X robot with 3, 4, 5 and 6 cables, its wrench-feasible workspace
    (``examples/studies/seed003-3x-cables.toml``; its ``grid`` unless given), run on Dask."""
    from .. import study

    s = _example_study("seed003-3x-cables.toml", **({} if grid is None else {"grid": grid}))
    return study.run(s, output, workers=workers).rows


#: seed 003 §5.6: the pulleys' coupling, "in average, we obtain a difference of 16 %" on the joint
#: torques and "a variation of 13 % on average" on alpha(t + dt) - alpha(t) from Eq. 35
PAPER_PULLEY_COUPLING = {"torque": 16.0, "alpha_step": 13.0}


def pulley_coupling(samples: int = 2000, f_max: float = 60.0, seed: int = 0) -> dict[str, float]:
    """Seed 003 §5.6's first two indicators of the pulleys' effect, on the preset with its pulleys
    against the same robot with r = 0: (1) the mean of |Z f - Z_0 f| / |Z f| over random joint
    angles in (-90, 90) deg and motor forces uniform in [f_min, f_max] (f_max is not stated: the §7
    scenario's 60 N); (2) the mean of |d_alpha - d_alpha_0| / |d_alpha| where d_alpha = (Z^T)^+ d_l is
    Eq. 35's step for a random motor displacement (normal, every motor alike) at a random pose.
    Percent."""
    robot = Robot.preset("3x-fully-actuated")
    flat = robot.replace(pulley_radius=0.0)
    f_min = robot.parameters().f_min
    rng = np.random.default_rng(seed)
    torque, step = [], []
    for _ in range(samples):
        a = rng.uniform(-np.pi / 2, np.pi / 2, robot.n_joints)
        f = rng.uniform(f_min, f_max, robot.n_cables)
        z, z0 = robot.cable_matrix(a), flat.cable_matrix(a)
        torque.append(np.linalg.norm(z @ f - z0 @ f) / np.linalg.norm(z @ f))
        dl = rng.normal(size=robot.n_cables)
        d, d0 = np.linalg.pinv(z.T) @ dl, np.linalg.pinv(z0.T) @ dl
        step.append(np.linalg.norm(d - d0) / np.linalg.norm(d))
    return {"torque": 100.0 * float(np.mean(torque)), "alpha_step": 100.0 * float(np.mean(step)),
            "samples": float(samples), "f_min": f_min, "f_max": f_max}


def tension_error_by_tension(forces: np.ndarray, model: np.ndarray) -> dict[str, float]:
    """Seed 003 Fig. 6: a cable model's tension error against the tension (from the forces, Eq. 42's
    right-hand side), all cables together: the mean |error| [N] over the lowest tenth of the
    tensions (below ``t_low``), the middle half (from ``t_mid_low`` to ``t_mid_high``) and the highest tenth (above
    ``t_high``)."""
    t, e = np.asarray(forces).ravel(), np.abs(np.asarray(model) - np.asarray(forces)).ravel()
    q10, q25, q75, q90 = np.quantile(t, [0.1, 0.25, 0.75, 0.9])
    return {"low": float(e[t <= q10].mean()), "mid": float(e[(t >= q25) & (t <= q75)].mean()),
            "high": float(e[t >= q90].mean()), "t_low": float(q10), "t_mid_low": float(q25),
            "t_mid_high": float(q75), "t_high": float(q90)}


#: the §7 test the effects of :func:`sec7_effects` are run on (the control with no friction or elasticity in it)
SEC7_TEST = "test 1: no friction, no elasticity in the control"


def sec7_effects(examples: str = EXAMPLES, *, all_together: Any = None, elastic_alone: bool = True) -> dict[str, Any] | None:
    """Seed 003 §7's test 1 (:data:`SEC7_TEST`) on the ideal plant (rigid cables, no motor friction,
    exact motor encoders), with each effect the scenario's plant has alone (the encoders'
    quantisation, the motor dry friction of Table 1, the elastic cables of Table 2), then all
    together (the scenario itself; ``all_together``: its run, if already computed).
    ``elastic_alone``: also the elastic cables alone (the costly run: the scenario's 9.1e-6 s RK4 step).
    Returns ``rows`` (effect -> (e_alpha, e) [deg] by :func:`estimation_and_tracking`, None if the
    run stopped), ``sources`` (effect -> where its parameters come from) and ``paper`` (test 1's
    experiment: (estimation, tracking) [deg]); None without the scenario file."""
    path = os.path.join(examples, "seed003-sec7-3x-joint-ctc.toml")
    if not os.path.exists(path):
        return None
    sc = load(path)
    variant = next(v for v in sc.data["variants"] if v["label"] == SEC7_TEST)
    base = {k: v for k, v in sc.data.items() if k != "variants"}
    sensors = {"joints": "motor-encoders", "estimator_elastic": False}
    rigid = {"cables": "rigid", "motor_friction": False, "f_max": base["plant"]["f_max"]}
    sim = {**base["simulation"], "substeps": 10}
    bits = base["sensors"]["motor_resolution_bits"]
    cases: dict[str, tuple[str, dict[str, Any]]] = {
        "ideal plant": ("rigid cables, no motor friction, exact motor encoders; control at 500 Hz (stated, §2)",
                        {"plant": rigid, "sensors": sensors, "simulation": sim}),
        "motor encoders": (f"{2 ** bits} counts per motor turn (assumption of the scenario file: not stated)",
                           {"plant": rigid, "sensors": {**sensors, "motor_resolution_bits": bits}, "simulation": sim}),
        "motor dry friction": ("Eq. 37 with Table 1's f_s and c_s = 0.5 (§5.1.1), not compensated by test 1",
                               {"plant": {**rigid, "motor_friction": True}, "sensors": sensors, "simulation": sim}),
    }
    if elastic_alone:
        cases["cable elasticity"] = ("Table 2's cable model 2 (Eq. 54) with c_a = 3000 N s/m (§5.3)",
                                     {"plant": {**rigid, "cables": "elastic"}, "sensors": sensors,
                                      "simulation": base["simulation"]})
    rows: dict[str, tuple[float, float] | None] = {}
    sources = {k: v[0] for k, v in cases.items()}
    for name, (_, tables) in cases.items():
        data = {**base, **tables, "controller": {**base["controller"], **variant.get("controller", {})}}
        data.pop("variants", None)
        run = Scenario(data, sc.origin, sc.base_dir).run()[0]
        rows[name] = None if run.result.stopped else estimation_and_tracking(run.result)
    if all_together is None:
        data = {**base, "variants": [variant]}
        all_together = Scenario(data, sc.origin, sc.base_dir).run()[0]
    rows["all together"] = None if all_together.result.stopped else estimation_and_tracking(all_together.result)
    sources["all together"] = "the scenario's plant: the three effects at once (elastic cables at a 9.1e-6 s step)"
    k = [v["label"] for v in sc.data["variants"]].index(SEC7_TEST)
    paper = (sc.paper["estimation_deg"][k], sc.paper["tracking_deg"][k])
    return {"rows": rows, "sources": sources, "paper": paper}

__all__ = ["pulley_coupling", "PAPER_PULLEY_COUPLING", "tension_error_by_tension", "routing_study", "cable_count_study",
           "PAPER_TABLE1", "PAPER_TABLE2", "PAPER_TABLE3", "PAPER_FIG8", "IDENTIFICATION_SCENARIO", "CAMERA_NOISE_DEG",
           "CUTOFF_HZ", "plant_parameters", "identify_run", "recovery", "encoder_estimates", "estimation_and_tracking",
           "table3_tests", "table3_identification_trajectory", "SEC7_TEST", "sec7_effects"]

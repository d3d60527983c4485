"""Capstan friction of the 3-X robot's cables on its pulleys (not in the papers): the static
hysteresis it makes, what it does to seed 003 Table 3's tracking when the plant has it and the
controller does not, and its identification from seed 003 §5's trajectory.

Seed 003 §5 notes that f_s(3) > f_s(2) > f_s(1) "is due to pulley friction": the cables that
meet more pulleys show a larger motor friction. With capstan friction in the plant, a fit of
the motor friction alone reproduces that pattern (:func:`identification`).
"""

from __future__ import annotations

import copy
import os
from typing import Any

import numpy as np

from .. import ident
from ..robot import Robot
from ..scenario import Scenario, load
from .seed003 import EXAMPLES, estimation_and_tracking


def hysteresis_sweep(robot: Robot, cable: int, tensions: np.ndarray, others: np.ndarray) -> dict[str, np.ndarray]:
    """The poses where the motor tensions hold the robot as the tension of ``cable`` goes over
    ``tensions`` [N] (the other cables at ``others``, one value per cable), reeling in and paying
    out (the two ends of the static hysteresis), and for the same robot without capstan friction."""
    plain = robot.replace(capstan_mu=0.0)
    out: dict[str, list[np.ndarray]] = {"reeling-in": [], "paying-out": [], "without": []}
    starts: dict[str, np.ndarray | None] = {k: None for k in out}
    for t in tensions:
        f = np.array(others, dtype=float)
        f[cable] = t
        for key in out:
            r, sliding = (plain, "reeling-in") if key == "without" else (robot, key)
            pose = r.pose_under_tensions(f, sliding=sliding, start=starts[key])
            starts[key] = pose
            out[key].append(pose)
    return {"tension": np.asarray(tensions, dtype=float), **{k: np.array(v) for k, v in out.items()}}


def _scenario(name: str, changes: dict[str, Any], model: dict[str, Any] | None, examples: str,
              edit: dict[str, Any] | None = None) -> Scenario:
    sc = load(os.path.join(examples, name))
    data = copy.deepcopy(sc.data)
    data["robot"]["changes"] = changes
    data["plant"]["cables"] = "rigid"
    data["simulation"]["substeps"] = 10
    if model is not None:
        data["controller"]["model"] = model
    for section, values in (edit or {}).items():
        data[section].update(values)
    return Scenario(data, sc.origin, sc.base_dir)


def table3_with_capstan(mus: tuple[float, ...] = (0.0, 0.05, 0.1, 0.2), examples: str = EXAMPLES) -> list[tuple[Any, ...]] | None:
    """Seed 003 Table 3's control (the identification trajectory, friction compensated, alpha
    from the motor encoders by Eq. 35, the model with the pulleys) on a rigid-cable plant whose
    pulleys have capstan friction ``mu``: rows (mu, controller, e_alpha, e, true e = mean
    |alpha_d - alpha| [deg], stopped), the controller's model without the friction (its Z) or
    with it (Z_mu at the desired velocities). None without the scenario file."""
    name = "seed003-sec5-identification.toml"
    if not os.path.exists(os.path.join(examples, name)):
        return None
    edit = {"controller": {"friction_compensation": True}, "sensors": {"estimator_elastic": False}}
    rows = []
    for mu in mus:
        for label, model in (("model without it", {"capstan_mu": 0.0}), ("model with it", None)):
            if mu == 0.0 and model is None:
                continue
            label = "no friction anywhere" if mu == 0.0 else label
            r = _scenario(name, {"capstan_mu": mu}, model, examples, edit).run()[0].result
            e_alpha, e = estimation_and_tracking(r)
            rows.append((mu, label, e_alpha, e, float(np.degrees(np.abs(r.q_d - r.alpha)).mean()), r.stopped))
    return rows


def identification(truth: tuple[float, ...] = (0.05, 0.1, 0.15, 0.2), noises: tuple[float, ...] = (0.0, 1.0),
                   examples: str = EXAMPLES) -> dict[str, Any] | None:
    """mu identified (:func:`xjoint.ident.identify_capstan`) from seed 003 §5's identification
    trajectory simulated on a rigid-cable plant with the preset's motor friction and capstan
    friction ``truth`` per cable, then with one mu = ``truth[1]`` for all cables; the camera
    exact or with Gaussian noise [deg], 12-bit motor encoders. Also the motor friction a fit
    without capstan friction finds (seed 003 Table 1's second column)."""
    name = "seed003-sec5-identification.toml"
    if not os.path.exists(os.path.join(examples, name)):
        return None
    out: dict[str, Any] = {"truth": np.array(truth), "per_cable": {}, "shared": {}, "friction_alone": {}}
    run = _scenario(name, {"capstan_mu": list(truth)}, None, examples).run()[0]
    shared_run = _scenario(name, {"capstan_mu": truth[1]}, None, examples).run()[0]
    out["f_s"] = run.robot.parameters().f_s.copy()
    for noise in noises:
        s = ident.prepare(run.robot, ident.measurements_from_simulation(run.result, camera_noise=np.radians(noise), seed=1))
        out["per_cable"][noise] = ident.identify_capstan(run.robot, s)
        out["friction_alone"][noise] = ident.identify_friction(run.robot, s)
        shared = ident.measurements_from_simulation(shared_run.result, camera_noise=np.radians(noise), seed=1)
        s = ident.prepare(shared_run.robot, shared)
        out["shared"][noise] = ident.identify_capstan(shared_run.robot, s, per_cable=False)
    return out

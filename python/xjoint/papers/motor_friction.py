"""Low-velocity motor friction (not in the papers): seed 003 §5 finds its friction law (Eq. 37)
"not efficient" at low velocities and points to more precise models. Here the identification of
§5 is rerun on a plant whose motors follow the LuGre law, to compare how Eq. 37, a Stribeck law
and LuGre reconstruct the joint torques, over all samples and over the slow ones."""

from __future__ import annotations

import copy
import dataclasses
import os
from typing import Any

import numpy as np

from .. import ident
from ..scenario import Scenario, load
from .seed003 import EXAMPLES

#: The plant's motor friction beyond the preset's f_s (assumed values: a breakaway 25-30 % above
#: f_s, a Stribeck speed of 3 rad/s at the motor, bristles of 300 N/rad).
LUGRE_PLANT = {"motor_friction_model": "lugre", "f_breakaway": [18.0, 22.0, 24.0, 20.0], "stribeck_velocity": 3.0,
               "motor_viscous": 0.05, "lugre_sigma0": 300.0, "lugre_sigma1": 2.0}


def lugre_study(*, fast: bool = True, examples: str = EXAMPLES, slow_below: float = 2.0) -> dict[str, Any] | None:
    """The identification trajectory of seed 003 §5 on a rigid-cable plant with :data:`LUGRE_PLANT`
    friction. ``rows``: (law, reconstruction error over all samples, over the samples where a
    motor is slower than ``slow_below`` rad/s) [N m] for the fits of Eq. 37, Stribeck and LuGre
    from seed 003's data (31.25 Hz, a 30 Hz camera, 12-bit encoders), and for the plant's own law.
    With ``fast``, ``recovered``: the LuGre parameters identified from 125 Hz exact data (its
    first 25 s), against the plant's."""
    name = "seed003-sec5-identification.toml"
    if not os.path.exists(os.path.join(examples, name)):
        return None
    sc = load(os.path.join(examples, name))
    data = copy.deepcopy(sc.data)
    data["plant"]["cables"] = "rigid"
    data["simulation"]["substeps"] = 10
    data["robot"]["changes"] = LUGRE_PLANT
    run = Scenario(data, sc.origin, sc.base_dir).run()[0]
    robot, result = run.robot, run.result
    s = ident.prepare(robot, ident.measurements_from_simulation(result, seed=1))
    atan = ident.identify_friction(robot, s)
    stribeck = ident.identify_motor_friction(robot, s, "stribeck")
    lugre = ident.identify_motor_friction(robot, s, "lugre", start=stribeck)
    laws = [("seed 003 Eq. 37 (atan), fitted", robot.replace(motor_friction_model="atan", f_s=atan.values.tolist())),
            ("Stribeck, fitted", ident.with_motor_friction(robot, "stribeck", stribeck)),
            ("LuGre, fitted", ident.with_motor_friction(robot, "lugre", lugre)),
            ("LuGre, the plant's parameters", robot)]
    rows = [(label, *ident.friction_reconstruction(r, s, slow_below=slow_below)) for label, r in laws]
    slow_share = float(np.mean(np.abs(s.theta_dot).min(axis=1) < slow_below))
    out: dict[str, Any] = {"rows": rows, "slow_share": slow_share, "truth": robot.description()["friction"],
                           "slow_below": slow_below}
    if fast:
        m = ident.measurements_from_simulation(result, camera_rate=125.0, motor_resolution_bits=None, seed=1)
        f = ident.prepare(robot, m, rate=125.0, cutoff_hz=30.0)
        keep = f.t < f.t[0] + 25.0
        f = dataclasses.replace(f, **{k.name: getattr(f, k.name)[keep] for k in dataclasses.fields(f)})
        out["recovered"] = ident.identify_motor_friction(robot, f, "lugre")
    return out

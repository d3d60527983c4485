"""The cases the MEX gateway is compared with, computed by the Python API.

Writes ``OUT.json`` (every input and every result as the hex of its IEEE 754 bits, big-endian,
16 digits: what Octave's ``hex2num`` reads back exactly) and ``OUT.f64`` (the long series of
the closed-loop runs as little-endian float64, row-major, their offsets and shapes in the
JSON). ``matlab/tests/test_gateway.m`` runs the same inputs through ``xjoint_mex`` and compares
every value bit for bit (NaN equal to NaN).

    python matlab/tests/make_cases.py target/matlab/cases
"""

from __future__ import annotations

import json
import os
import struct
import sys
from typing import Any

import numpy as np

import xjoint
import xjoint.scenario as scenario
from xjoint import Robot
from xjoint.control import CONTROLLERS as LAWS
from xjoint.trajectory import Trajectory

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def hexes(values: Any) -> list[str]:
    """Row-major values as the hex of their bits (big-endian)."""
    return [struct.pack(">d", float(v)).hex() for v in np.ravel(np.asarray(values, dtype=float))]


def arr(values: Any) -> dict[str, Any]:
    a = np.asarray(values, dtype=float)
    return {"shape": list(a.shape) if a.ndim else [1], "hex": hexes(a)}


class Writer:
    def __init__(self) -> None:
        self.cases: list[dict[str, Any]] = []
        self.blob: list[np.ndarray] = []
        self.offset = 0

    def series(self, values: Any) -> dict[str, Any]:
        """A long array into the binary file: its offset (in values) and shape."""
        a = np.ascontiguousarray(np.asarray(values, dtype="<f8"))
        if a.ndim == 1:
            a = a.reshape(-1, 1)
        out = {"offset": self.offset, "shape": list(a.shape)}
        self.blob.append(a.ravel())
        self.offset += a.size
        return out

    def add(self, **case: Any) -> None:
        self.cases.append(case)


def settings_fields(settings: dict[str, Any]) -> tuple[dict[str, str], dict[str, Any]]:
    """The words of a controller's settings, and its numbers as hex (exact in both)."""
    words = {k: v for k, v in settings.items() if isinstance(v, str)}
    numbers = {k: arr(v) for k, v in settings.items() if not isinstance(v, str)}
    return words, numbers


CONTROLLERS = [
    ("4j3c-force", {"kind": "pctc", "outputs": "xy", "omega": 12.0, "f_min": 10.0, "f_max": 92.3}),
    ("4j3c-force", {"kind": "task-ctc", "outputs": "xy", "omega": 11.0, "f_min": 10.0}),
    ("4j3c-force", {"kind": "phfmc", "outputs": "xy", "force_outputs": "x", "omega": 12.0, "kp_force": 0.1,
                    "ki_force": 10.0, "f_desired": [3.0], "f_min": 10.0, "f_max": 92.3}),
    ("4j3c-force", {"kind": "contact-supervisor", "outputs": "xy", "force_outputs": "x", "omega": 12.0,
                    "kp_force": 0.1, "ki_force": 10.0, "f_desired": [3.0], "f_min": 10.0, "f_max": 92.3}),
    ("4j3c-force", {"kind": "admittance", "outputs": "xy", "omega": 10.0, "m_d": [2.0, 2.0], "d_d": [40.0, 40.0],
                    "k_d": [200.0, 200.0], "f_min": 10.0}),
    ("3x-fully-actuated", {"kind": "joint-ctc", "omega": 11.0, "f_min": 5.0}),
]


def fig8_summary(run: Any) -> dict[str, float]:
    """Where the run first saturates (time [s], alpha [deg]; NaN if never: the report's Fig. 8
    finding against the paper's [47.2, 47.1] deg), its largest tension."""
    k = int(np.argmax(run.saturated)) if run.saturated.any() else None
    deg = np.degrees(run.alpha[k]) if k is not None else [np.nan, np.nan]
    out = {"t_saturation": float(np.nan if k is None else run.t[k]), "alpha1_deg": float(deg[0]), "alpha2_deg": float(deg[1]),
           "max_tension": float(run.tensions.max())}
    return {key: None if np.isnan(v) else v for key, v in out.items()}  # JSON has no NaN: null


def fig11_summary(run: Any) -> dict[str, float]:
    """The numbers the report gives for this run (xjoint/report/sim.py: the tracking error of y
    along the wall, the wall force where it is not 0 and the share of the run), and those of
    examples/c/fig11_loop.c: contact, the wall force at the pauses, tensions, end;
    examples/matlab/seed000_fig11.m computes the same from the gateway's run."""
    contact = np.flatnonzero(run.in_contact)
    pauses = ((run.t >= 5.5) & (run.t < 6.0)) | ((run.t >= 9.5) & (run.t < 10.0))
    err_y = np.abs(run.ee[:, 1] - run.q_d[:, 1])
    touching = run.f_ext[:, 0] != 0
    fx = run.f_ext[touching, 0]
    return {"err_y_mean_mm": float(1e3 * err_y.mean()), "err_y_max_mm": float(1e3 * err_y.max()),
            "wall_median": float(np.median(fx)), "wall_min": float(fx.min()), "wall_max": float(fx.max()),
            "wall_share": float(100 * touching.mean()),
            "t_contact": float(run.t[contact[0]]), "contact_s": float(len(contact) * 1e-3),
            "wall_force": float(run.f_ext[pauses, 0].mean()), "f_low": float(run.tensions.min()),
            "f_high": float(run.tensions.max()), "x_end": float(run.ee[-1, 0]), "y_end": float(run.ee[-1, 1])}


def main(out: str) -> int:
    w = Writer()
    rng = np.random.default_rng(2026)
    # evaluation and forward dynamics
    for name in ["4j3c-force", "2j2c", "3j3c-prototype", "6j4c", "3x-fully-actuated"]:
        r = Robot.preset(name)
        n, nc = r.n_joints, r.n_cables
        a = rng.uniform(-0.4, 0.4, n)
        ad = rng.uniform(-1.0, 1.0, n)
        e = r.evaluate(a, ad)
        w.add(op="evaluate", robot=name, alpha=arr(a), alpha_dot=arr(ad),
              ee=arr(e.ee), J=arr(e.jacobian), Z=arr(e.z), M=arr(e.mass), d=arr(e.bias))
        f = rng.uniform(10.0, 40.0, nc)
        fe = rng.uniform(-2.0, 2.0, 2)
        w.add(op="forward_dynamics", robot=name, alpha=arr(a), alpha_dot=arr(ad), tensions=arr(f), f_ext=arr(fe),
              alpha_ddot=arr(r.forward_dynamics(a, ad, f, fe)))
        w.add(op="rest_pose", robot=name, alpha=arr(r.rest_pose()))
    # equilibria
    for name, target, f_ext in [("4j3c-force", {"x": -0.2, "y": 0.25}, None), ("4j3c-force", {"x": -0.19, "y": 0.34}, [0.5, -1.0]),
                                ("2j2c", {"x": -0.05}, None), ("3j3c-prototype", {"x": -0.05, "y": 0.25}, None)]:
        r = Robot.preset(name)
        eq = r.equilibrium(target, f_min=10.0, f_ext=f_ext)
        w.add(op="equilibrium", robot=name, target={k: arr(v) for k, v in target.items()},
              f_ext=arr([] if f_ext is None else f_ext), alpha=arr(eq.alpha), tensions=arr(eq.tensions),
              min_cable=eq.min_cable + 1, residual=arr(eq.residual))
    # tension distribution
    for method, rows, cols, upper in [("closed-form", 2, 3, None), ("auto", 2, 3, 80.0), ("qp", 2, 4, None)]:
        A = rng.uniform(-0.05, 0.05, (rows, cols))
        null = rng.uniform(0.5, 1.5, cols)  # a positive null vector: internal tension keeps every cable taut
        A = A - np.outer(A @ null, null) / (null @ null)
        gamma = rng.uniform(-0.5, 0.5, rows)
        d = xjoint.distribute_tensions(A, gamma, lower=10.0, upper=upper, method=method)
        w.add(op="distribute_tensions", A=arr(A), gamma=arr(gamma), lower=arr(np.full(cols, 10.0)),
              upper=arr([] if upper is None else np.full(cols, upper)), method=method, tensions=arr(d.tensions),
              lam=arr(np.nan if d.lam is None else d.lam))
    # every controller: steps from an equilibrium, with a moving reference and a force
    for name, settings in CONTROLLERS:
        r = Robot.preset(name)
        kind = settings["kind"]
        kw = {k: v for k, v in settings.items() if k != "kind"}
        c = LAWS[kind](r, **kw)
        n = r.n_joints
        if kind == "joint-ctc":
            a0 = r.rest_pose()
            q0 = a0.copy()
        else:
            eq = r.equilibrium({"x": -0.19, "y": 0.34}, f_min=10.0)
            a0 = eq.alpha
            q0 = r.end_effector(a0)[[0, 1]]
        steps = []
        for k in range(5):
            a = a0 + rng.uniform(-0.01, 0.01, n)
            ad = rng.uniform(-0.1, 0.1, n)
            q = q0 + rng.uniform(-0.005, 0.005, q0.size)
            qd = rng.uniform(-0.01, 0.01, q0.size)
            qdd = rng.uniform(-0.1, 0.1, q0.size)
            fe = np.array([2.5 + 0.1 * k, -0.2])
            f = c.step(a, ad, (q, qd, qdd), f_ext=fe, dt=1e-3)
            steps.append({"alpha": arr(a), "alpha_dot": arr(ad), "q": arr(q), "q_dot": arr(qd), "q_ddot": arr(qdd),
                          "f_ext": arr(fe), "tensions": arr(f)})
        words, numbers = settings_fields(settings)
        w.add(op="step", robot=name, words=words, numbers=numbers, steps=steps, state=arr(c.state))
    # linearisations at an equilibrium: differenced (pctc, task-ctc, admittance) and closed form
    r = Robot.preset("4j3c-force")
    eq = r.equilibrium({"x": -0.2, "y": 0.25}, f_min=10.0)
    pushed = r.equilibrium({"x": -0.2, "y": 0.25}, f_min=10.0, f_ext=[0.5, -1.0])
    for settings, at, f_ext in [({"kind": "pctc", "outputs": "xy", "omega": 12.0, "f_min": 10.0}, eq, []),
                                (CONTROLLERS[1][1], eq, []), (CONTROLLERS[4][1], eq, []),
                                (CONTROLLERS[4][1], pushed, [0.5, -1.0])]:
        kind = settings["kind"]
        c = LAWS[kind](r, **{k: v for k, v in settings.items() if k != "kind"})
        words, numbers = settings_fields(settings)
        lin = xjoint.linearize(r, c, at)
        closed = xjoint.linearize(r, c, at, closed_form=True).A if kind != "admittance" else []
        w.add(op="linearize", robot="4j3c-force", target={"x": arr(-0.2), "y": arr(0.25)}, f_ext=arr(f_ext), words=words,
              numbers=numbers, A=arr(lin.A), A_closed=arr(closed), poles_real=arr(np.sort(lin.poles().real)))
    # stability maps (2J2C: one metamodule; 4J3C: two)
    for name, settings, axes in [("2j2c", {"kind": "task-ctc", "outputs": "x", "omega": 10.0, "f_min": 10.0},
                                  [np.linspace(-1.2, 1.2, 13)]),
                                 ("4j3c-force", {"kind": "pctc", "outputs": "xy", "omega": 12.0, "f_min": 10.0},
                                  [np.linspace(-0.6, 0.6, 5), np.linspace(-0.5, 0.5, 4)])]:
        r = Robot.preset(name)
        c = LAWS[settings["kind"]](r, **{k: v for k, v in settings.items() if k != "kind"})
        m = xjoint.stability_map(r, c, axes=axes, threads=1)
        words, numbers = settings_fields(settings)
        w.add(op="stability_map", robot=name, words=words, numbers=numbers, axes=[arr(a) for a in axes],
              max_real=arr(m.max_real), feasible=arr(m.feasible), det_jc=arr(m.det_jc), status=arr(m.status),
              alpha=arr(m.alpha))
    # closed-loop runs: seed 001 Fig. 8 (2J2C, CTC and PCTC) as xjoint.simulate runs it
    r = Robot.preset("2j2c")
    end = r.end_effector(np.radians([60.0, 60.0]))[0]
    for kind in ["task-ctc", "pctc"]:
        settings = {"kind": kind, "outputs": "x", "omega": 10.0, "f_min": 10.0, "f_max": 140.0}
        c = LAWS[kind](r, **{k: v for k, v in settings.items() if k != "kind"})
        start = r.end_effector(np.zeros(2))[[0]]
        traj = Trajectory(start).then([end], 6.0)
        run = xjoint.simulate(r, c, traj, duration=8.0, alpha0=np.zeros(2), plant=xjoint.PlantOptions(f_max=140.0))
        words, numbers = settings_fields(settings)
        w.add(op="simulate", robot="2j2c", words=words, numbers=numbers, start=arr(start), to=arr([end]),
              duration=arr(8.0), f_max=arr(140.0),
              t=w.series(run.t), alpha=w.series(run.alpha), tensions=w.series(run.tensions), ee=w.series(run.ee),
              f_ext=w.series(run.f_ext), q_d=w.series(run.q_d), stopped_at=arr(np.nan if run.stopped is None else run.stopped[0]),
              summary=fig8_summary(run))
    # seed 000 Fig. 11 from its scenario file, as `xjoint simulate` runs it
    path = os.path.join(ROOT, "examples", "seed000-fig11-phfmc-wall.toml")
    run = scenario.load(path).run()[0].result
    w.add(op="fig11", scenario="examples/seed000-fig11-phfmc-wall.toml",
          **{k: w.series(getattr(run, k)) for k in ["t", "alpha", "alpha_measured", "tensions", "ee", "f_ext", "f_measured",
                                                    "q_d", "lam"]},
          in_contact=w.series(run.in_contact.astype(float)), summary=fig11_summary(run))
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out + ".json", "w") as f:
        json.dump({"cases": w.cases}, f, allow_nan=False)
    np.concatenate(w.blob).astype("<f8").tofile(out + ".f64")
    print(f"make_cases: {len(w.cases)} cases, {w.offset} series values into {out}.json and {out}.f64")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))

"""Seed 000 (Testard et al. 2026, force control of the 4J3C): the stability of PHFMC and
of the admittance on PCTC along the wall (Figs. 5 and 7, the wall of Eq. 29), the DC-gain
identities (Eqs. 30, 43 and after Eq. 53), the cobot map (Fig. 8) and the cobot sampled at
the control period (what continuous time cannot see).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..control import Admittance, Phfmc
from ..robot import Robot
from ..stability import StabilityMap, linearize, stability_map, stability_path
from ..statics import Equilibrium

#: seed 000 Eq. 29: the wall x = -0.22 m pushing the end effector with 5 N
WALL_X = -0.22
WALL_FORCE = 5.0

#: what seed 000 says of each curve of Figs. 5 and 7
PAPER_WALL = {"PHFMC (Fig. 5)": "stable everywhere", "admittance, M_d = 0.1 (Fig. 7)": "instabilities (M_d too small)",
              "admittance, M_d = 1 (Fig. 7)": "stable", "admittance, M_d = 10 (Fig. 7)": "instabilities (M_d too large)"}

#: seed 000 Fig. 8: the cobot's D_d [N s/m] (the first is the experiments' value; the others show the trend)
COBOT_DAMPINGS = (40.0, 5.0, 100.0)


def wall_phfmc(robot: Robot) -> Phfmc:
    """The PHFMC of the wall experiments: omega = 12, K_p2 = 0.1, K_i2 = 10, 5 N desired."""
    return Phfmc(robot, outputs="xy", force_outputs="x", omega=12.0, kp_force=0.1, ki_force=10.0, f_desired=WALL_FORCE)


def wall_admittance(robot: Robot, m_d: float = 1.0) -> Admittance:
    """The admittance of the wall experiments: K_d = 100, D_d = 20, omega = 12."""
    return Admittance(robot, outputs="xy", m_d=m_d, d_d=20.0, k_d=100.0, omega=12.0)


def cobot(robot: Robot, m_d: float = 2.0, d_d: float = 40.0) -> Admittance:
    """The admittance in cobot mode (K_d = 0) of seed 000 §IV-B-2, omega = 12."""
    return Admittance.cobot(robot, outputs="xy", m_d=m_d, d_d=d_d, omega=12.0)


def wall_paths(points: int = 500) -> dict[str, Any]:
    """Figs. 5 and 7: the largest real part of the poles along the wall for PHFMC and for the
    admittance with M_d = 0.1, 1, 10 (the desired x 0.05 m behind the wall, K_d delta = 5 N),
    over ``points`` values of y_EE in [0.1, 0.35] m; and the equilibrium in the middle."""
    robot = Robot.preset("4j3c-force")
    ys = np.linspace(0.1, 0.35, points)
    wall_targets = [{"x": WALL_X, "y": float(y)} for y in ys]
    curves: dict[str, np.ndarray] = {}
    path = stability_path(robot, wall_phfmc(robot), wall_targets, f_ext=[WALL_FORCE, 0.0], contact="x")
    curves["PHFMC (Fig. 5)"] = path.max_real

    def behind_the_wall(r: Robot, e: Any) -> list[float]:
        x, y = r.end_effector(e.alpha)[:2]
        return [x - WALL_FORCE / 100.0, y]  # K_d delta = 5 N

    for m_d in (0.1, 1.0, 10.0):
        curves[f"admittance, M_d = {m_d:g} (Fig. 7)"] = stability_path(
            robot, wall_admittance(robot, m_d), wall_targets, f_ext=[WALL_FORCE, 0.0], contact="x",
            reference=behind_the_wall).max_real
    middle = robot.equilibrium(wall_targets[len(ys) // 2], f_min=10.0, f_ext=[WALL_FORCE, 0.0])
    return {"y": ys, "curves": curves, "middle": middle}


def wall_verdict(ys: np.ndarray, max_real: np.ndarray) -> str:
    """'stable everywhere' or where along the wall a curve of :func:`wall_paths` is unstable."""
    ok = np.isfinite(max_real)
    unstable = ok & (max_real > -1e-9)
    if not unstable.any():
        return "stable everywhere"
    # each run of consecutive unstable points is one interval
    edges = np.flatnonzero(np.diff(np.concatenate([[0], unstable.astype(int), [0]])))
    spans = " and ".join(f"[{ys[a]:.3f}, {ys[b - 1]:.3f}]" for a, b in zip(edges[::2], edges[1::2]))
    return f"unstable for y in {spans} m ({100 * unstable.sum() / ok.sum():.0f} % of the path)"


def dc_gains(middle: Equilibrium) -> dict[str, Any]:
    """At an equilibrium on the wall: PHFMC [y; f_contact] / [y_d; f_d] (Eq. 30: I) and admittance
    [y; f_contact] / [y_d; x_d] (Eq. 43: [1, 0; 0, -K_d]); ``y``: the end effector's height."""
    robot = Robot.preset("4j3c-force")
    x, y = robot.end_effector(middle.alpha)[:2]
    g30 = linearize(robot, wall_phfmc(robot), middle, contact="x").dc_gain(["q_d1", "f_d0"], ["y", "f_contact"])
    g43 = linearize(robot, wall_admittance(robot), middle, contact="x", reference=[x - 0.05, y]).dc_gain(
        ["q_d1", "q_d0"], ["y", "f_contact"])
    return {"y": float(y), "phfmc": g30, "admittance": g43}


def cobot_maps(points: int = 100) -> dict[str, Any]:
    """Fig. 8: the cobot (M_d = 2) over (alpha_1, alpha_3) in [-90, 90] deg, alpha_2 and alpha_4 from
    Eq. 52, for each D_d of :data:`COBOT_DAMPINGS` (the first on ``points`` x ``points``, the others
    on every third point); the seconds for the three maps."""
    robot = Robot.preset("4j3c-force")
    grid = np.linspace(-90.0, 90.0, points)
    coarse = grid[::3]
    maps: dict[float, StabilityMap] = {}
    t0 = time.perf_counter()
    for d_d in COBOT_DAMPINGS:
        axis = grid if d_d == COBOT_DAMPINGS[0] else coarse
        maps[d_d] = stability_map(robot, cobot(robot, d_d=d_d), axes=[np.radians(axis)] * 2)
    return {"grid": grid, "coarse": coarse, "maps": maps, "seconds": time.perf_counter() - t0}


def cobot_equilibrium() -> Equilibrium:
    """The cobot's pose of the DC gain and the sampled models (reduced angles 0.3, -0.4 rad)."""
    return Robot.preset("4j3c-force").equilibrium({"reduced0": 0.3, "reduced1": -0.4}, f_min=10.0)


def cobot_dc_gain(eq: Equilibrium) -> np.ndarray:
    """[x_dot; y_dot] / [f_x; f_y] of the cobot (after Eq. 53: D_d^-1 = 0.025 I)."""
    robot = Robot.preset("4j3c-force")
    return linearize(robot, cobot(robot), eq, contact="cobot").dc_gain(["f_ext_x", "f_ext_y"], ["x_dot", "y_dot"])


def sampled_cobot(eq: Equilibrium, masses: tuple[float, ...] = (0.05, 0.1, 0.5, 2.0),
                  periods: tuple[float | None, ...] = (None, 1e-3, 1e-2)) -> list[tuple[float, list[float]]]:
    """The cobot (D_d = 40) in continuous time and sampled at the control period: the decay rate
    (``max Re(s)``, or ``ln(max |z|) / T``) per M_d and period."""
    robot = Robot.preset("4j3c-force")
    out = []
    for m_d in masses:
        out.append((m_d, [linearize(robot, cobot(robot, m_d=m_d), eq, contact="cobot", dt=p).max_real for p in periods]))
    return out


def wall_unstable_poles(ys: np.ndarray, curves: dict[str, np.ndarray]) -> dict[str, dict[str, Any]]:
    """For each admittance curve of :func:`wall_paths` with an unstable interval: the pole of
    largest real part at its worst point (real, or a complex pair), and the fastest pole at the
    stable grid point just before the interval: when it is large and negative, the unstable pole
    entered through infinity (the leading coefficient of the characteristic polynomial, an
    apparent inertia, changed sign), which is why the curve jumps to 1e3-1e6 1/s."""
    robot = Robot.preset("4j3c-force")
    out: dict[str, dict[str, Any]] = {}
    for label, v in curves.items():
        if not label.startswith("admittance"):
            continue
        m_d = float(label.split("M_d = ")[1].split()[0])
        unstable = np.isfinite(v) & (v > -1e-9)
        if not unstable.any():
            continue

        def poles(i: int, m_d: float = m_d) -> np.ndarray:
            eq = robot.equilibrium({"x": WALL_X, "y": float(ys[i])}, f_min=10.0, f_ext=[WALL_FORCE, 0.0])
            x, y = robot.end_effector(eq.alpha)[:2]
            return linearize(robot, wall_admittance(robot, m_d), eq, contact="x",
                             reference=[x - WALL_FORCE / 100.0, y]).poles()

        edges = np.flatnonzero(np.diff(np.concatenate([[0], unstable.astype(int), [0]])))
        intervals = []
        for a, b in zip(edges[::2], edges[1::2]):
            worst = a + int(np.nanargmax(v[a:b]))
            p, start = poles(worst), poles(a)
            before = poles(a - 1) if a > 0 else None
            intervals.append({"y": (float(ys[a]), float(ys[b - 1])), "y_worst": float(ys[worst]),
                              "worst": complex(p[np.argmax(p.real)]), "at_start": complex(start[np.argmax(start.real)]),
                              "fastest_before": None if before is None else complex(before[np.argmin(before.real)])})
        out[label] = {"intervals": intervals}
    return out


def _scenario_variant(path: str, duration: float | None, changes: dict[str, Any]) -> Any:
    """The first run of the scenario file at ``path`` with ``changes`` ("section.key" or
    "section.sub.key" -> value) and the given duration, its variants dropped."""
    import copy

    from ..scenario import Scenario, load

    sc = load(path)
    data = copy.deepcopy(sc.data)
    data.pop("variants", None)
    if duration is not None:
        data["simulation"]["duration"] = duration
    for key, value in changes.items():
        *parents, last = key.split(".")
        table = data
        for part in parents:
            table = table.setdefault(part, {})
        table[last] = value
    return Scenario(data, sc.origin, sc.base_dir).run()[0]


#: the scenario files of seed 000 §V-B (PHFMC) and §V-C1 (admittance) on the wall
WALL_SCENARIOS = {"PHFMC": "seed000-fig11-phfmc-wall.toml", "admittance": "seed000-fig12-13-admittance-wall.toml"}


def contact_spike(run: Any) -> dict[str, float]:
    """At the first contact of a wall run: the time, the end effector's speed towards the wall
    [m/s], the largest wall force over the next 0.5 s [N] (the spike) and the peak-to-peak of the
    tensions over that window [N]."""
    r = run.result
    contact = r.f_ext[:, 0] != 0
    if not contact.any():
        return {"t": float("nan"), "speed": float("nan"), "spike": float("nan"), "tension_swing": float("nan")}
    i = int(np.argmax(contact))
    v = np.gradient(r.ee[:, 0], r.t)
    w = (r.t >= r.t[i]) & (r.t <= r.t[i] + 0.5)
    return {"t": float(r.t[i]), "speed": float(abs(v[max(i - 1, 0)])), "spike": float(r.f_ext[w, 0].max()),
            "tension_swing": float(np.ptp(r.tensions[w], axis=0).max())}


def contact_spike_study(examples: str | None = None) -> list[dict[str, Any]]:
    """Seed 000 §V-C1 finds the admittance's contact 'less impact' than PHFMC's; what sets our
    spike: each wall scenario as it is, then the same first move (to x = -0.25 m, 3 cm behind the
    wall) over 1 to 3 s for both laws, the wall stiffness (1e4, 1e6 N/m) and, for the admittance,
    M_d (0.5, 1, 5). Each run is 3 s long (the first contact is within it). Rows: law, what was
    changed, and :func:`contact_spike`."""
    import os
    import tomllib

    from . import EXAMPLES

    folder = examples or EXAMPLES
    rows: list[dict[str, Any]] = []
    for law, name in WALL_SCENARIOS.items():
        path = os.path.join(folder, name)
        with open(path, "rb") as f:
            moves = tomllib.load(f)["trajectory"]["moves"]
        x0, y0 = moves[0]["to"]
        with open(path, "rb") as f:
            wall_x = float(tomllib.load(f)["environment"]["wall"]["position"])
        rows.append({"law": law, "setting": f"as in the scenario (first move to x = {x0:g} m in "
                     f"{moves[0]['duration']:g} s)", "x_first": float(x0), "t_first": float(moves[0]["duration"]),
                     "wall": wall_x, **contact_spike(_scenario_variant(path, 3.0, {}))})
        for duration in (1.0, 1.5, 2.0, 3.0):
            first = [{"to": [-0.25, y0], "duration": duration}] + moves[1:]
            rows.append({"law": law, "setting": f"first move to x = -0.25 m in {duration:g} s", "duration": duration,
                         **contact_spike(_scenario_variant(path, duration + 2.0, {"trajectory.moves": first}))})
        for k in (1e4, 1e6):
            rows.append({"law": law, "setting": f"wall stiffness {k:.0e} N/m", **contact_spike(
                _scenario_variant(path, 3.0, {"environment.wall.stiffness": k}))})
        if law == "admittance":
            for m_d in (0.5, 1.0, 5.0):
                rows.append({"law": law, "setting": f"M_d = {m_d:g}", **contact_spike(
                    _scenario_variant(path, 3.0, {"controller.m_d": m_d}))})
    return rows


def cobot_oscillation_study(examples: str | None = None, d_ds: tuple[float, ...] = (5.0, 40.0, 100.0)) -> dict[str, Any]:
    """Seed 000 Figs. 15-17: with D_d = 5 the end effector 'oscillates significantly in the user
    hand'. Our hand is a spring-damper on an assumed smooth path. For each D_d: the largest distance
    between the end effector and the hand's anchor on the scenario's path [mm]; and, with the hand
    moved 2 cm in 0.15 s (a quick jerk of the hand) and then held, the overshoot past the anchor's
    final position [mm] and the number of half-swings larger than 0.2 mm, for the scenario's hand
    (300 N/m, 5 N s/m) and for a stiffer one (1000 N/m). ``zeta``: the damping ratio of M_d s^2 +
    (D_d + c_hand) s + k_hand (the end effector on the hand, the robot taken as the ideal admittance)."""
    import os

    from . import EXAMPLES

    path = os.path.join(examples or EXAMPLES, "seed000-fig15-17-cobot.toml")
    out: dict[str, Any] = {"rows": [], "steps": {}, "jerk_m": 0.02, "jerk_s": 0.15, "stiff_hand": 1000.0}
    jerk = [{"pause": 0.5}, {"to": [-0.21, 0.34], "duration": 0.15}, {"pause": 3.0}]
    for d_d in d_ds:
        run = _scenario_variant(path, None, {"controller.d_d": d_d})
        r, hand = run.result, run.settings["hand"]
        anchor = hand.path(r.t)[0]
        m_d = float(np.asarray(run.controller.m_d).ravel()[0])
        out.update(hand_k=hand.stiffness, hand_c=hand.damping, m_d=m_d,
                   f_n=float(np.sqrt(hand.stiffness / m_d) / (2 * np.pi)))
        row: dict[str, Any] = {"d_d": d_d, "path_gap_mm": float(1e3 * np.abs(r.ee[:, :2] - anchor).max()),
                               "zeta": float((d_d + hand.damping) / (2.0 * np.sqrt(hand.stiffness * float(np.asarray(
                                   run.controller.m_d).ravel()[0]))))}
        for label, k_h in (("", hand.stiffness), ("_stiff", 1000.0)):
            step = _scenario_variant(path, 3.5, {"controller.d_d": d_d, "environment.hand.path.moves": jerk,
                                                 "environment.hand.stiffness": k_h})
            rs = step.result
            after = rs.t > 0.65
            e = 1e3 * (rs.ee[after, 0] + 0.21)
            turns = np.flatnonzero(np.diff(np.sign(np.diff(e))))
            row["overshoot_mm" + label] = float(max(-e.min(), 0.0))
            row["swings" + label] = int(np.sum(np.abs(e[turns + 1]) > 0.2))
            if not label:
                out["steps"][d_d] = (rs.t, rs.ee[:, 0], step.settings["hand"].path(rs.t)[0][:, 0])
        out["rows"].append(row)
    return out


def friction_error(run: Any) -> dict[str, Any]:
    """Seed 000 Fig. 13: under the admittance on the wall, the error y_d - y of the vertical position
    against the friction force f_y along the wall (a constant f_y leaves y_d - y_r = -f_y / K_d). Over
    the contact: the time, the error [m], the sensor's f_y [N], the least-squares slope of the error
    on f_y [m/N] against -1/K_d, and their correlation. y stands for the admittance's reference y_r,
    which PCTC tracks (not logged)."""
    r = run.result
    contact = r.f_ext[:, 0] != 0
    e = r.q_d[contact, 1] - r.ee[contact, 1]
    fy = r.f_measured[contact, 1]
    slope = float(np.polyfit(fy, e, 1)[0])
    k_d = float(np.asarray(run.controller.k_d).ravel()[1])
    return {"t": r.t[contact], "error": e, "f_y": fy, "slope": slope, "expected": -1.0 / k_d,
            "correlation": float(np.corrcoef(fy, e)[0, 1]), "k_d": k_d}


def wall_end_poses(ends: tuple[float, float] = (0.1, 0.35)) -> dict[str, Any]:
    """Seed 000 Fig. 4: the 4J3C pressing the wall x = -0.22 m with 5 N at the two ends of the path,
    y_EE = 0.1 and 0.35 m (Eq. 29, f_min = 10 N): each pose's angles [rad] and tensions [N]."""
    robot = Robot.preset("4j3c-force")
    out: dict[str, Any] = {"robot": robot, "poses": {}}
    for y in ends:
        eq = robot.equilibrium({"x": WALL_X, "y": y}, f_min=10.0, f_ext=[WALL_FORCE, 0.0])
        out["poses"][y] = {"alpha": eq.alpha, "tensions": np.asarray(eq.tensions)}
    return out


#: seed 000 §VI: "the PHFMC is computed in approximately 40 us and the admittance control in 60 us,
#: including about 30 us required for the computation of the dynamic terms" (MATLAB, Core Ultra 7 165H)
PAPER_STEP_US = {"PHFMC": 40.0, "admittance": 60.0, "dynamic terms": 30.0}


def step_timings(repeats: int = 3000) -> dict[str, float]:
    """Seed 000 §VI: the median time of one control step of the wall PHFMC and admittance, and of
    the dynamic terms (M, d, Z, J, J_dot alpha_dot: ``Robot.evaluate``), called from Python at the
    middle of the wall [us] (the Python binding's cost included; the README gives the core alone)."""
    import time as _time

    robot = Robot.preset("4j3c-force")
    eq = robot.equilibrium({"x": WALL_X, "y": 0.225}, f_min=10.0, f_ext=[WALL_FORCE, 0.0])
    x, y = robot.end_effector(eq.alpha)[:2]
    zero = np.zeros(robot.n_joints)
    force = [WALL_FORCE, 0.0]
    out: dict[str, float] = {}
    cases: dict[str, Any] = {
        "PHFMC": (wall_phfmc(robot), [x, y]),
        "admittance": (wall_admittance(robot, 2.0), [x - 0.03, y]),
    }
    for label, (ctrl, ref) in cases.items():
        times = []
        for _ in range(repeats):
            t0 = _time.perf_counter()
            ctrl.step(eq.alpha, zero, ref, f_ext=force)
            times.append(_time.perf_counter() - t0)
        out[label] = 1e6 * float(np.median(times))
    times = []
    for _ in range(repeats):
        t0 = _time.perf_counter()
        robot.evaluate(eq.alpha, zero)
        times.append(_time.perf_counter() - t0)
    out["dynamic terms"] = 1e6 * float(np.median(times))
    return out


__all__ = ["PAPER_STEP_US", "step_timings",
           "friction_error", "wall_end_poses", "contact_spike", "contact_spike_study", "cobot_oscillation_study",
           "WALL_SCENARIOS",
           "wall_unstable_poles",
           "WALL_X", "WALL_FORCE", "PAPER_WALL", "COBOT_DAMPINGS", "wall_phfmc", "wall_admittance", "cobot", "wall_paths",
           "wall_verdict", "dc_gains", "cobot_maps", "cobot_equilibrium", "cobot_dc_gain", "sampled_cobot"]

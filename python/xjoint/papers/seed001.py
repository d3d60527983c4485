"""Seed 001 (Testard et al. 2024, underactuated X-joint robots, CTC and PCTC): the
3J3C prototype at rest (§5.1), the 6J4C equilibria against f_min (Figs. 3-4), the 2J2C
under CTC and PCTC with q = x (§3.3.1, §4.3.1, Figs. 6-7, 12-13), the stability maps of
the 3J3C and 6J4C (Figs. 9, 10, 14, 15, 18, 19) and their sensitivity to the unstated gains.

Each function computes from the presets as the paper states them; nothing is tuned to
match. Where a paper's number does not reproduce, the function also returns what would
explain the difference.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ..control import Pctc, TaskCtc
from ..ident import RestPoseFit, fit_rest_pose
from ..robot import Robot
from ..stability import StabilityMap, indicators, linearize, stability_map

#: seed 001 §5.1: "without tension cable the prototype joint angles are alpha ~ [12.5, 17.9, -26.7] deg"
REST_3J3C_PAPER_DEG = np.array([12.5, 17.9, -26.7])

#: seed 001 §2.3, Figs. 3-4: the 6J4C target
TARGET_6J4C = {"x": -0.26, "y": 0.36, "g": np.pi / 4}


def _rest_deg(robot: Robot, start: np.ndarray | None = None) -> np.ndarray:
    return np.degrees(robot.rest_pose(start))


def _with_tensions_deg(robot: Robot, tensions: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Equilibrium with given constant tensions (Newton on the static residual, exact K)."""
    a = np.array(start, dtype=float)
    for _ in range(60):
        g = robot.static_residual(a, tensions)
        if np.abs(g).max() < 1e-12:
            break
        a = a - np.linalg.solve(robot.stiffness(a, tensions), g)
    return np.degrees(a)


def rest_pose_3j3c_study() -> dict[str, Any]:
    """The 3J3C prototype at rest (seed 001 §5.1), ours beside the paper's, with
    the sensitivity of the pose to the parameters the paper leaves unstated
    and the smallest change of two of them that explains the paper's value."""
    robot = Robot.preset("3j3c-prototype")
    ours = _rest_deg(robot)
    start = np.radians(ours)

    def rest(**changes: Any) -> np.ndarray:
        return _rest_deg(robot.replace(**changes), start)

    g = float(np.hypot(*robot.parameters().gravity))
    sensitivities = {
        "base lean +1 deg (counter-clockwise) [deg/deg]": (rest(base_angle=np.radians(1)) - rest(base_angle=np.radians(-1))) / 2,
        "spring free length +1 mm [deg/mm]": (rest(free_length=0.047) - rest(free_length=0.045)) / 2,
        "gravity turned by +1 deg [deg/deg]": (
            rest(gravity=(g * np.sin(np.radians(1)), -g * np.cos(np.radians(1))))
            - rest(gravity=(g * np.sin(np.radians(-1)), -g * np.cos(np.radians(-1))))
        )
        / 2,
        "joint-3 springs x1.1 [deg]": rest(k_left=[600, 600, 110], k_right=[600, 400, 440]) - ours,
    }
    cases = {
        "without gravity": rest(gravity=(0.0, 0.0)),
        "every cable at 5 N": _with_tensions_deg(robot, np.full(3, 5.0), start),
        "every cable at 10 N": _with_tensions_deg(robot, np.full(3, 10.0), start),
    }
    # two unstated parameters (base lean, spring free length) that reproduce the paper's pose: the fit
    fit = calibrate_prototype()
    calibrated = Robot.preset(CALIBRATED_PRESET)
    return {
        "paper_deg": REST_3J3C_PAPER_DEG,
        "ours_deg": ours,
        "difference_deg": ours - REST_3J3C_PAPER_DEG,
        "sensitivities": sensitivities,
        "cases": cases,
        "fit": fit,
        "calibrated_deg": _rest_deg(calibrated, np.radians(REST_3J3C_PAPER_DEG)),
        "explanation": {"base_lean_deg": float(np.degrees(fit["base_angle"])), "free_length_m": fit["free_length"],
                        "alpha_deg": np.degrees(fit.fitted), "error_deg": float(np.degrees(np.linalg.norm(fit.residual)))},
    }


#: the calibrated prototype (``robots/3j3c-prototype-calibrated.toml``): :func:`calibrate_prototype`'s values
CALIBRATED_PRESET = "3j3c-prototype-calibrated"
#: the noise of one angle of seed 001 §5.1's rest pose assumed by the calibration [deg]: the pose is printed to
#: 0.1 deg, a uniform rounding error of standard deviation 0.1 / sqrt(12)
REST_NOISE_DEG = 0.1 / np.sqrt(12.0)
#: the parameters the calibration fits and their bounds (SI): the base bar's lean within +-10 deg, the
#: springs' effective free length within 30-80 mm
CALIBRATION_BOUNDS = {"base_angle": (np.radians(-10.0), np.radians(10.0)), "free_length": (0.030, 0.080)}


def calibrate_prototype() -> RestPoseFit:
    """The calibrated prototype: the base lean and the springs' free length of ``3j3c-prototype``
    (the preset as seed 001 states it) fitted to the measured rest pose of §5.1 by
    :func:`xjoint.ident.fit_rest_pose`, the noise of each angle :data:`REST_NOISE_DEG`.
    ``robots/3j3c-prototype-calibrated.toml`` holds its values (:func:`calibration_text` prints them)."""
    return fit_rest_pose(Robot.preset("3j3c-prototype"), np.radians(REST_3J3C_PAPER_DEG), CALIBRATION_BOUNDS,
                         noise=float(np.radians(REST_NOISE_DEG)))


def calibration_text(fit: RestPoseFit | None = None) -> str:
    """The calibration as text: the data, the fitted values with their standard deviations, the
    correlation and the residual, and the two lines of ``robots/3j3c-prototype-calibrated.toml``
    that hold the values (``python -c "import xjoint.papers.seed001 as s; print(s.calibration_text())"``)."""
    fit = fit or calibrate_prototype()
    lean, l0 = fit["base_angle"], fit["free_length"]
    s_lean, s_l0 = fit.sigma
    return "\n".join([
        f"data: seed 001 §5.1 rest pose {REST_3J3C_PAPER_DEG.tolist()} deg, noise {REST_NOISE_DEG:.4f} deg per angle "
        "(printed precision)",
        f"base_angle = {np.degrees(lean):.6f} +- {np.degrees(s_lean):.6f} deg",
        f"free_length = {1e3 * l0:.5f} +- {1e3 * s_l0:.5f} mm",
        f"correlation = {fit.correlation[0, 1]:+.4f}",
        f"fitted rest pose = {np.round(np.degrees(fit.fitted), 4).tolist()} deg, residual "
        f"{np.round(np.degrees(fit.residual), 4).tolist()} deg",
        "# robots/3j3c-prototype-calibrated.toml:",
        f"base_angle_deg = {np.degrees(lean):.6f}",
        f"free_length = {l0:.8f}",
    ])


def fmin_sweep_6j4c(f_min: np.ndarray | None = None, *, robot: Robot | None = None) -> dict[str, np.ndarray]:
    """Seed 001 Figs. 3-4: equilibria of the 6J4C at [x, y] = [-0.26, 0.36] m,
    gamma = pi/4, for f_min from 0 to 1000 N (warm-started continuation)."""
    robot = robot or Robot.preset("6j4c")
    f_values = np.linspace(0.0, 1000.0, 101) if f_min is None else np.asarray(f_min, dtype=float)
    alphas, tensions, sv_min, sv_ratio, min_cable = [], [], [], [], []
    previous = None
    for f in f_values:
        eq = robot.equilibrium(TARGET_6J4C, f_min=float(f), start=previous)
        previous = eq
        sv = robot.projection(eq.alpha).singular_values
        alphas.append(eq.alpha)
        tensions.append(eq.tensions)
        sv_min.append(sv[-1])
        sv_ratio.append(sv[-1] / sv[0])
        min_cable.append(eq.min_cable)
    return {
        "f_min": f_values,
        "alpha": np.array(alphas),
        "tensions": np.array(tensions),
        "sigma_min": np.array(sv_min),
        "sigma_ratio": np.array(sv_ratio),
        "min_cable": np.array(min_cable),
    }


#: seed 001 §3.3.1 and §4.3.1: unstable intervals of alpha_l for q = x [deg]
PAPER_2J2C_DEG = {"CTC": (45.8, 73.4), "PCTC": (71.6, 77.1)}
#: seed 001 §3.3.1: the angles at which the CTC's tensions diverge in Fig. 8 ("approximately") [deg]
PAPER_FIG8_DIVERGENCE_DEG = (47.2, 47.1)
#: seed 001 §4.3.2-4.3.3: the unstable shares of the joint space [%] of the 3J3C (q = [x, y], Figs. 9a
#: and 14) and of the 6J4C (q = [x, y, gamma], Figs. 10 and 15, "approximately"), printed to 0.1 %;
#: the prototype's maps (Figs. 18-19) have no printed share
PAPER_SHARES = {"3J3C": {"CTC": 41.8, "PCTC": 3.1}, "6J4C": {"CTC": 94.2, "PCTC": 6.7}}
#: seed 001 §5.2: mean and maximum end-effector position errors [mm] of the experiments from
#: configuration 1 to 2, CTC (Fig. 20) and PCTC (Fig. 22), printed as 4.0e-4 and 2.0e-3 m, 5.0e-4 and 1.9e-3 m
PAPER_EE_ERRORS_MM = {"CTC": (0.4, 2.0), "PCTC": (0.5, 1.9)}


def fig8_divergence(result: Any) -> dict[str, Any] | None:
    """How the CTC run of seed 001 Fig. 8 ends, from its log: the first saturation (time, alpha
    [deg], index) and, before it, the alternation of the tensions from one control period to the
    next (a divergence at half the control frequency): where it starts (the longest run of
    step-to-step changes of alternating sign ending at the saturation, on the cable that
    saturates), the tension there and the growth of the swing per period. None if it never
    saturates."""
    if not result.saturated.any():
        return None
    i = int(np.argmax(result.saturated))
    cable = int(np.argmax(result.tensions[i]))
    f = result.tensions[: i + 1, cable]
    d = np.diff(f)
    k = len(d) - 1
    while k > 0 and d[k] * d[k - 1] < 0:
        k -= 1
    start = k  # d[start:] alternate in sign: f[start] is the last value before the swing
    swings = np.abs(d[start:])
    periods = len(swings)
    growth = float((swings[-1] / swings[0]) ** (1.0 / max(periods - 1, 1))) if periods > 1 and swings[0] > 0 else float("nan")
    return {"t": float(result.t[i]), "alpha_deg": np.degrees(result.alpha[i]), "index": i, "cable": cable,
            "t_start": float(result.t[start]), "alpha_start_deg": np.degrees(result.alpha[start]),
            "f_start": float(f[start]), "f_end": float(f[-1]), "periods": periods, "growth": growth}


def ee_errors_mm(result: Any) -> tuple[float, float]:
    """Mean and maximum end-effector position error [mm] of a run controlling q = [x, y]: the
    distance from (x, y) to (x_d, y_d) over the run."""
    gap = np.hypot(result.ee[:, 0] - result.q_d[:, 0], result.ee[:, 1] - result.q_d[:, 1])
    return float(1e3 * gap.mean()), float(1e3 * gap.max())


def fig8_control_periods(scenario: Any, periods: tuple[float, ...] = (2e-3, 1e-3, 0.5e-3, 0.25e-3, 0.1e-3)
                         ) -> list[tuple[float, np.ndarray | None]]:
    """The CTC run of seed 001 Fig. 8 (the scenario's first variant) at other control periods
    [s]: alpha [deg] at its first saturation (None: none), per period."""
    from ..sim import simulate

    _, data = scenario.variants()[0]
    out: list[tuple[float, np.ndarray | None]] = []
    for period in periods:
        robot, ctrl, ref, kw = scenario.build(data)
        r = simulate(robot, ctrl, ref, **{**kw, "control_period": period})
        out.append((period, np.degrees(r.alpha[int(np.argmax(r.saturated))]) if r.saturated.any() else None))
    return out


def sweep_2j2c(step_deg: float = 0.1, omega: float = 10.0, robot: Robot | None = None) -> dict[str, np.ndarray]:
    """Max real part of the closed-loop poles and the indicators along alpha_1 = alpha_2."""
    robot = robot or Robot.preset("2j2c")
    angles = np.arange(step_deg, 90.0, step_deg)
    out: dict[str, list[float]] = {"CTC": [], "PCTC": [], "B_q": [], "K_q": [], "B_q_prime": []}
    for deg in angles:
        a = np.radians([deg, deg])
        x = robot.end_effector(a)[0]
        # start at the pose itself: beyond dx/dalpha = 0 (73.3 deg) the same x has two poses
        eq = robot.equilibrium({"x": x}, f_min=10.0, start=a)
        for name, cls in (("CTC", TaskCtc), ("PCTC", Pctc)):
            out[name].append(linearize(robot, cls(robot, outputs="x", omega=omega), eq).max_real)
        ind = indicators(robot, eq.alpha, "x")
        for k in ("B_q", "K_q", "B_q_prime"):
            out[k].append(float(ind[k][0, 0]))
    return {"alpha_deg": angles, **{k: np.array(v) for k, v in out.items()}}


def worst_pole_other_outputs(step_deg: float = 1.0, omega: float = 10.0) -> dict[str, float]:
    """Largest real part of the poles of the 2J2C for q = y and q = gamma over alpha_l in
    [-89, 89] deg (alpha = 0 skipped for y: dy/dalpha = 0 there, a singularity)."""
    robot = Robot.preset("2j2c")
    out: dict[str, float] = {}
    for coord in ("y", "g"):
        for law, cls in (("CTC", TaskCtc), ("PCTC", Pctc)):
            worst = -np.inf
            for deg in np.arange(-89.0, 89.01, step_deg):
                if coord == "y" and abs(deg) < 1e-9:
                    continue
                a = np.radians([deg, deg])
                eq = robot.equilibrium({coord: robot.end_effector(a)["xyg".index(coord)]}, f_min=10.0, start=a)
                worst = max(worst, linearize(robot, cls(robot, outputs=coord, omega=omega), eq).max_real)
            out[f"{law}, q = {'gamma' if coord == 'g' else coord}"] = worst
    return out


def pctc_over_friction(step_deg: float = 0.5, n_friction: int = 41, omega: float = 10.0) -> dict[str, np.ndarray]:
    """Seed 001 Fig. 12: the largest real part of the PCTC poles of the 2J2C (q = x) over alpha_l
    and the viscous friction f_v (log grid from 1e-4 to 1 N m s/rad), closed-form linearisation."""
    base = Robot.preset("2j2c")
    angles = np.arange(step_deg, 90.0, step_deg)
    frictions = np.logspace(-4.0, 0.0, n_friction)
    out = np.full((len(frictions), len(angles)), np.nan)
    for i, f_v in enumerate(frictions):
        robot = base.replace(f_v=float(f_v))
        for j, deg in enumerate(angles):
            a = np.radians([deg, deg])
            eq = robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)
            out[i, j] = linearize(robot, Pctc(robot, outputs="x", omega=omega), eq, closed_form=True).max_real
    return {"alpha_deg": angles, "f_v": frictions, "max_real": out}


def pctc_interval_2j2c(robot: Robot, lo: float = 60.0, hi: float = 89.9, step_deg: float = 0.1,
                       omega: float = 10.0) -> tuple[float, float] | None:
    """The unstable interval of PCTC on q = x along alpha_1 = alpha_2 (closed-form linearisation)."""
    angles = np.arange(lo, hi, step_deg)
    worst = []
    for deg in angles:
        a = np.radians([deg, deg])
        eq = robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)
        worst.append(linearize(robot, Pctc(robot, outputs="x", omega=omega), eq, closed_form=True).max_real)
    return unstable_interval(angles, np.array(worst))


def unstable_interval(alpha_deg: np.ndarray, max_real: np.ndarray) -> tuple[float, float] | None:
    """First and last angle with a pole in the right half-plane, None if there is none."""
    bad = alpha_deg[max_real > 1e-9]
    return (float(bad[0]), float(bad[-1])) if bad.size else None


#: the two laws of the maps, omega = 10 (the gains of Fig. 8; the maps' gains are not stated)
MAP_LAWS: dict[str, Callable[..., Any]] = {
    "CTC": lambda r, o="xy", w=10.0: TaskCtc(r, outputs=o, omega=w),
    "PCTC": lambda r, o="xy", w=10.0: Pctc(r, outputs=o, omega=w),
}

#: seed 001 §5.2: on the way from configuration 1 to 3 the CTC became unstable at (alpha_1, alpha_3) [deg]
PROTOTYPE_CTC_UNSTABLE_DEG = (19.0, -15.1)

#: the sections of alpha_I of the 6J4C maps (Figs. 10 and 15) [deg]; the paper's are not legible in our copy
SECTIONS_6J4C_DEG = [-60.0, -30.0, 0.0, 30.0, 60.0]


def timed_maps(robot: Robot, laws: dict[str, Callable[..., Any]], axes: list[Any], outputs: str,
               **kw: Any) -> tuple[dict[str, StabilityMap], float]:
    """One stability map per law over ``axes`` (reduced angles, degrees) and the seconds they took."""
    t0 = time.perf_counter()
    grid = [np.radians(a) for a in axes]
    maps = {law: stability_map(robot, make(robot), axes=grid, outputs=outputs, **kw) for law, make in laws.items()}
    return maps, time.perf_counter() - t0


def maps_3j3c(name: str, points: int = 181) -> tuple[dict[str, StabilityMap], float]:
    """Figs. 9/14 (``3j3c-degenerate``) or 18/19 (``3j3c-prototype``): CTC and PCTC on q = [x, y]
    over a ``points`` x ``points`` grid of (alpha_I, alpha_II) in [-90, 90] deg, and the seconds."""
    axis = np.linspace(-90.0, 90.0, points)
    return timed_maps(Robot.preset(name), MAP_LAWS, [axis, axis], "xy")


def prototype_ctc_boundary(ctc: StabilityMap) -> dict[str, Any]:
    """Seed 001 §5.2's CTC instability point on our prototype CTC map: the largest real part
    there and the nearest unstable grid point [deg]."""
    axis = np.degrees(ctc.axes[0])
    a1, a3 = PROTOTYPE_CTC_UNSTABLE_DEG
    g1, g2 = np.meshgrid(axis, axis, indexing="ij")
    bad = ctc.feasible & (ctc.max_real > -1e-9)
    d = np.where(bad, np.hypot(g1 - a1, g2 - a3), np.inf)
    i, j = np.unravel_index(np.argmin(d), d.shape)
    k1, k2 = np.argmin(np.abs(axis - a1)), np.argmin(np.abs(axis - a3))
    return {"max_real": float(ctc.max_real[k1, k2]), "nearest_unstable_deg": (float(axis[i]), float(axis[j]))}


def gain_sensitivity_3j3c(points: int = 61) -> list[tuple[str, float, float]]:
    """How the unstable shares of the 3J3C degenerate maps move with omega and f_v (the gains of
    the maps are not stated in seed 001): (setting, CTC share, PCTC share)."""
    coarse = np.linspace(-90.0, 90.0, points)
    robot = Robot.preset("3j3c-degenerate")
    out = []
    for omega in (5.0, 10.0, 20.0):
        ms = {law: stability_map(robot, make(robot, "xy", omega), axes=[np.radians(coarse)] * 2) for law,
                                 make in MAP_LAWS.items()}
        out.append((f"omega = {omega:g}, f_v = 0.1", ms["CTC"].unstable_share, ms["PCTC"].unstable_share))
    for f_v in (0.02, 0.5):
        rv = robot.replace(f_v=f_v)
        ms = {law: stability_map(rv, make(rv), axes=[np.radians(coarse)] * 2) for law, make in MAP_LAWS.items()}
        out.append((f"omega = 10, f_v = {f_v:g}", ms["CTC"].unstable_share, ms["PCTC"].unstable_share))
    return out


def maps_6j4c(axes: list[Any]) -> tuple[dict[str, StabilityMap], float]:
    """CTC and PCTC maps of the 6J4C degenerate on q = [x, y, gamma] over ``axes`` (three axes of
    reduced angles, degrees: sections of Figs. 10 and 15, or a cube) and the seconds."""
    laws = {law: (lambda r, mk=make: mk(r, "xyg")) for law, make in MAP_LAWS.items()}
    return timed_maps(Robot.preset("6j4c-degenerate"), laws, axes, "xyg")


def spring_study(output: str, *, points: int = 5, grid: int = 61, f_max: float = 60.0,
                 workers: int | None = None) -> list[dict[str, Any]]:
    """Seed 001 shows the PCTC instability band depending on the design: the 3J3C degenerate
    robot's spring stiffness on each side (``points`` x ``points`` designs of k_left, k_right in
    [200, 1000] N/m, the same on every joint) against the CTC and PCTC unstable shares of a
    ``grid`` x ``grid`` map and the tension-feasible workspace with f_max, as a design study on
    Dask (its rows are stored in ``output``, a Parquet dataset; a rerun reuses them)."""
    from .. import study

    s = study.Study(robot="3j3c-degenerate", name="seed001-3j3c-springs",
                    parameters=[study.Parameter("k_left", low=200.0, high=1000.0, count=points, per_joint=True),
                                study.Parameter("k_right", low=200.0, high=1000.0, count=points, per_joint=True)],
                    metrics=["pctc_unstable_share", "ctc_unstable_share", "workspace_share"],
                    settings={"grid": grid, "f_max": f_max})
    return study.run(s, output, workers=workers).rows


def rest_near_singularity(robot: Robot, within_deg: float = 2.0) -> tuple[float, bool]:
    """det(J_c) = det(J_xy(alpha) T) [m^2] at the robot's rest pose, and whether it changes sign within
    ``within_deg`` of it in the reduced angles (alpha = rest + T d, each |d_i| <= within_deg): the rest pose
    on the singularity curve of the maps (seed 001 §4.3.2)."""
    rest = robot.rest_pose()
    _, T = robot.metamodules()
    det0 = float(np.linalg.det(robot.jacobian(rest, "xy") @ T))
    h = np.radians(within_deg)
    signs = {np.sign(np.linalg.det(robot.jacobian(rest + T @ np.array([u, v]), "xy") @ T))
             for u in (-h, 0.0, h) for v in (-h, 0.0, h)}
    return det0, len(signs - {0.0}) > 1


def prototype_configurations(examples: str | None = None, preset: str = "3j3c-prototype") -> dict[str, Any]:
    """The numbered configurations of seed 001 Figs. 17 and 25 as our scenario files state them
    (Fig. 17 gives no numbers; the files say how they were chosen): configuration 1 is the start of
    ``seed001-fig20-23-3j3c.toml``, 2 the target of its Fig. 20 run, 3 and 4 the first two targets
    of its Fig. 23 run, 5 the target of ``seed001-fig26-obstacle-3j3c.toml``. Each target is an
    end-effector point; its joint angles are the taut equilibrium there (f_min = 10 N, Eq. 39),
    started from configuration 1. Returns, per configuration, ``alpha`` [rad], ``reduced_deg``
    (alpha_1, alpha_3), ``ee`` [m]; ``rest`` (the rest pose, the black star of Figs. 18-19), with
    ``rest_det_jc`` and ``rest_on_singularity`` (:func:`rest_near_singularity`); and the straight
    task-space paths of Fig. 17 (1->2, 1->3, 3->4, 4->1) and of Fig. 25 (1->5). ``preset``: the
    robot (the same scenario points on the calibrated prototype)."""
    import tomllib

    from . import EXAMPLES

    folder = examples or EXAMPLES
    robot = Robot.preset(preset)
    with open(os.path.join(folder, "seed001-fig20-23-3j3c.toml"), "rb") as f:
        sc = tomllib.load(f)
    with open(os.path.join(folder, "seed001-fig26-obstacle-3j3c.toml"), "rb") as f:
        obstacle = tomllib.load(f)
    start = sc["robot"]["start"]
    eq1 = robot.equilibrium({"reduced0": start["reduced0"], "reduced1": start["reduced1"]}, f_min=10.0)
    fig23 = [v for v in sc["variants"] if v["label"].startswith("Fig. 23")][0]["trajectory"]["moves"]
    targets = [m["to"] for m in fig23 if "to" in m]
    points = {"2": sc["trajectory"]["moves"][0]["to"], "3": targets[0], "4": targets[1],
              "5": obstacle["trajectory"]["moves"][0]["to"]}
    configs: dict[str, dict[str, Any]] = {"1": {"alpha": eq1.alpha}}
    for key, (x, y) in points.items():
        configs[key] = {"alpha": robot.equilibrium({"x": x, "y": y}, f_min=10.0, start=eq1.alpha).alpha}
    for c in configs.values():
        c["reduced_deg"] = (float(np.degrees(c["alpha"][0])), float(np.degrees(c["alpha"][2])))
        c["ee"] = robot.end_effector(c["alpha"])[:2]
    rest = robot.rest_pose()
    det_rest, on_curve = rest_near_singularity(robot)
    return {"robot": robot, "configurations": configs, "rest": rest, "rest_det_jc": det_rest,
            "rest_on_singularity": on_curve,
            "rest_reduced_deg": (float(np.degrees(rest[0])), float(np.degrees(rest[2]))),
            "fig17_paths": [("1", "2"), ("1", "3"), ("3", "4"), ("4", "1")], "fig25_paths": [("1", "5")]}


# --- the experiments of §5.2 on a plant with what a real robot adds ------------------------------

#: the control period of the ideal plant of :func:`experiment_effects` [s]: 5 kHz, five times the prototype's
IDEAL_CONTROL_PERIOD = 2e-4
#: the plant's step where the cables are elastic [s] (their damping sets the RK4 stability limit, 3.3e-5 s)
ELASTIC_STEP = 2e-5
_EXACT = {"joints": "exact"}


def _merged(data: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """A scenario's data with the tables of ``over`` merged into its own, one level deep."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    for key, table in over.items():
        out[key] = {**out.get(key, {}), **table}
    return out


def real_robot_effects() -> dict[str, dict[str, Any]]:
    """The effects a real robot adds to the plant of seed 001 §5.2's runs, each alone on the
    ideal plant, then together: per effect, ``source`` (where its parameters come from, or
    "assumption"), ``changes`` (the scenario tables it sets) and ``modelled`` (False: the plant
    has no such option, the row says so). Seed 001 gives the encoders' model (Table I: Heidenhain
    ECI 1119) and the 1 kHz control; the cables' stiffness and the motors' dry friction are
    seed 003's, identified on the 3-X robot of the same laboratory (other motors: geared Maxon,
    where the prototype's are gearless), so they are assumptions for this robot."""
    from .seed003 import PAPER_TABLE1

    elastic = {"cables": "elastic-constant", "k": PAPER_TABLE1["k"][:3], "c_a": [3000.0] * 3}
    friction_changes = {"f_s": PAPER_TABLE1["f_s"][0][:3], "c_s": 0.5}
    fine = {"control_period": IDEAL_CONTROL_PERIOD, "substeps": 1}
    return {
        "ideal plant": {"source": f"rigid cables, no dry friction, exact joint angles and velocities, control at "
                        f"{1 / IDEAL_CONTROL_PERIOD:.0f} Hz", "changes": {"sensors": _EXACT, "simulation": fine},
                        "modelled": True},
        "1 kHz sampling": {"source": "stated: 1 kHz control (seed 001 §5, seed 000 §V-A), zero-order hold",
                           "changes": {"sensors": _EXACT}, "modelled": True},
        "encoders": {"source": "19-bit joint encoders (assumption: the ECI 1119's single-turn resolution; seed 001 "
                     "Table I names the model, not the resolution), velocities differentiated and filtered by a "
                     "third-order Butterworth at 30 Hz (seed 000 §V-A, same laboratory)",
                     "changes": {"simulation": fine}, "modelled": True},
        "cable elasticity": {"source": "constant stiffness of seed 003 Table 1 (cable model 1, its first three cables: "
                             f"{', '.join(f'{k:g}' for k in elastic['k'])} N/m) and damping 3000 N s/m (seed 003 "
                             "§5.3): the 3-X robot's cables, assumed alike",
                             "changes": {"sensors": _EXACT, "plant": elastic,
                                         "simulation": {"control_period": IDEAL_CONTROL_PERIOD,
                                                        "substeps": int(round(IDEAL_CONTROL_PERIOD / ELASTIC_STEP))}},
                             "modelled": True},
        "motor dry friction": {"source": "seed 003 Eq. 37 with Table 1's f_s (its first three motors: "
                               f"{', '.join(f'{f:g}' for f in friction_changes['f_s'])} N) and c_s = 0.5 (§5.1.1): "
                               "the 3-X robot's geared motors, assumed for the prototype's gearless ones (not "
                               "compensated by CTC or PCTC)",
                               "changes": {"sensors": _EXACT, "plant": {"motor_friction": True},
                                           "simulation": fine},
                               "robot_changes": friction_changes, "modelled": True},
        "sensor noise": {"source": "not in the plant: the core's joint sensors have no noise beyond the encoders' "
                         "quantisation (force noise only, which CTC and PCTC do not read)", "changes": {},
                         "modelled": False},
        "control delay": {"source": "not in the plant: the simulated controller acts within its control period "
                          "(zero-order hold, no computation or bus delay)", "changes": {}, "modelled": False},
        "all together": {"source": "1 kHz, encoders, cable elasticity and motor dry friction at once",
                         "changes": {"plant": {**elastic, "motor_friction": True},
                                     "simulation": {"substeps": int(round(1e-3 / ELASTIC_STEP))}},
                         "robot_changes": friction_changes, "modelled": True},
    }


def experiment_runs(preset: str = CALIBRATED_PRESET, labels: tuple[str, ...] = ("Fig. 20: CTC 1 -> 2",
                    "Fig. 22: PCTC 1 -> 2"), over: dict[str, Any] | None = None,
                    robot_changes: dict[str, Any] | None = None, examples: str | None = None) -> dict[str, Any]:
    """The runs ``labels`` of ``seed001-fig20-23-3j3c.toml`` on the robot ``preset`` (the scenario's
    start and targets, end-effector points, unchanged), with the scenario tables ``over`` merged
    in and ``robot_changes`` (replaceable parameters) on the robot: per label, its
    :class:`xjoint.scenario.Run`."""
    from ..scenario import Scenario, load
    from . import EXAMPLES

    folder = examples or EXAMPLES
    sc = load(os.path.join(folder, "seed001-fig20-23-3j3c.toml"))
    data = {k: v for k, v in sc.data.items() if k != "variants"}
    data["robot"] = {**data["robot"], "preset": preset, **({"changes": robot_changes} if robot_changes else {})}
    data = _merged(data, over or {})
    data["variants"] = [v for v in sc.data["variants"] if v["label"] in labels]
    out: dict[str, Any] = {}
    for run in Scenario(data, sc.origin, sc.base_dir).run():
        out[run.label] = run
    return out


def experiment_effects(preset: str = CALIBRATED_PRESET, examples: str | None = None, *,
                       laws: tuple[str, ...] = ("CTC", "PCTC"), only: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Seed 001 §5.2's runs from configuration 1 to 2 (Fig. 20: CTC, Fig. 22: PCTC; ``laws``) on
    ``preset`` with each effect of :func:`real_robot_effects` alone, then all together (``only``:
    those effects): ``rows`` (effect -> {law: (mean, max) end-effector error [mm] or None if the
    run stopped, "stopped": the reasons}), ``effects`` (their descriptions) and ``paper``
    (:data:`PAPER_EE_ERRORS_MM`)."""
    effects = real_robot_effects()
    labels = {law: label for law, label in (("CTC", "Fig. 20: CTC 1 -> 2"), ("PCTC", "Fig. 22: PCTC 1 -> 2"))
              if law in laws}
    rows: dict[str, dict[str, Any]] = {}
    for name, e in effects.items():
        if not e["modelled"] or (only is not None and name not in only):
            continue
        runs = experiment_runs(preset, tuple(labels.values()), e["changes"], e.get("robot_changes"), examples)
        row: dict[str, Any] = {"stopped": {}}
        for law, label in labels.items():
            r = runs[label].result
            row[law] = None if r.stopped else ee_errors_mm(r)
            if r.stopped:
                row["stopped"][law] = r.stopped
        rows[name] = row
    return {"rows": rows, "effects": effects, "paper": PAPER_EE_ERRORS_MM}

"""The ``xjoint`` command line: presets, info, draw, report.

Angles on the command line are in degrees (``--alpha-deg``); everything
inside is SI and radians.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

import numpy as np

from . import XjointError
from .ident import IdentificationError
from .robot import Robot, presets
from .scenario import ScenarioError


def load_robot(name_or_path: str) -> Robot:
    """A preset name or the path of a TOML description."""
    if name_or_path in presets():
        return Robot.preset(name_or_path)
    if name_or_path.endswith(".toml"):
        return Robot.from_toml(name_or_path)
    raise XjointError(f"'{name_or_path}' is neither a preset ({', '.join(presets())}) nor a .toml file")


def parse_angles_deg(text: str, n: int) -> np.ndarray:
    """"20,10,-30" -> radians; a single value is used for every joint."""
    try:
        values = [float(v) for v in text.replace(" ", "").split(",") if v]
    except ValueError:
        raise XjointError(f"--alpha-deg: expected comma-separated numbers, got {text!r}") from None
    if len(values) == 1:
        values *= n
    if len(values) != n:
        raise XjointError(f"--alpha-deg: the robot has {n} joints, got {len(values)} angles")
    return np.radians(values)


def _deg_list(alpha: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.3f}" for v in np.degrees(alpha)) + "]"


def _target_from_args(args: argparse.Namespace) -> dict[str, float]:
    target: dict[str, float] = {}
    if args.x is not None:
        target["x"] = args.x
    if args.y is not None:
        target["y"] = args.y
    if args.gamma_deg is not None:
        target["g"] = float(np.radians(args.gamma_deg))
    for option, prefix in ((args.joint_deg, "alpha"), (args.reduced_deg, "reduced")):
        for item in option:
            index, sep, value = item.partition("=")
            if not sep or not index.strip().isdigit():
                raise XjointError(f"--{prefix.replace('alpha', 'joint')}-deg: expected I=DEG, got {item!r}")
            target[f"{prefix}{int(index)}"] = float(np.radians(float(value)))
    if not target:
        raise XjointError("give a target: --x, --y, --gamma-deg, --joint-deg I=DEG or --reduced-deg I=DEG")
    return target


def info_text(robot: Robot) -> str:
    """A readable summary: joints, springs, masses, routing table."""
    d = robot.description()
    g, m, s, act, fr = d["geometry"], d["mass"], d["springs"], d["actuation"], d.get("friction", {})
    n = robot.n_joints

    def per_joint(v: object) -> list[float]:
        return list(v) if isinstance(v, list) else [float(v)] * n  # type: ignore[arg-type]

    lines = [
        f"{robot.name}: {d.get('description', '')}",
        f"source: {d.get('source', '')}",
        f"{n} joints, {robot.n_cables} cables; L = {g['diagonal_length']} m, b = {g['short_length']} m, "
        f"pulley radius {g.get('pulley_radius', 0.0)} m",
        f"base angle {g.get('base_angle_deg', np.degrees(g.get('base_angle', 0.0)))} deg, gravity {g['gravity']} m/s^2",
        f"masses: short bar {m['short_bar']} kg, diagonal bars left {m['left_diagonal_bar']} / right "
        f"{m['right_diagonal_bar']} kg, inertia model '{m.get('inertia', 'rod')}'",
    ]
    ee = d.get("end_effector", {})
    if ee:
        lines.append(f"end effector: offset {ee.get('offset', 0.0)} m, mass {ee.get('mass', 0.0)} kg")
    lines.append(
        f"actuation: drum {act['drum_radius']} m, gear ratio {act.get('gear_ratio', 1.0)}, motor inertia "
        f"{act.get('motor_inertia', 0.0)} kg m^2, f_min {act.get('f_min', 0.0)} N, f_max {act.get('f_max', 'none')}"
    )
    lines.append(f"friction: f_v {fr.get('f_v', 0.0)} N m s/rad, f_s {fr.get('f_s', 'none')} N, c_s {fr.get('c_s', 0.5)}")
    if "elasticity" in d:
        e = d["elasticity"]
        lines.append(f"elastic cables: k {e['k']} N/m, lambda {e.get('lambda', 0)} 1/m, c_a {e.get('c_a', 0)} N s/m")
    kl, kr = per_joint(s["k_left"]), per_joint(s["k_right"])
    fl = per_joint(s.get("free_length_left", s["free_length"]))
    frr = per_joint(s.get("free_length_right", s["free_length"]))
    cables = robot.cables
    header = f"{'joint':>5} {'k_left':>8} {'k_right':>8} {'l0_l':>6} {'l0_r':>6}  " + " ".join(f"{c.name:>15}" for c in cables)
    lines += ["", "springs [N/m, m] and routing (seed 003 Fig. 3 case in brackets):", header]
    for i in range(n):
        route = " ".join(f"{c.route[i] + ' (' + c.cases[i] + ')':>15}" for c in cables)
        lines.append(f"{i + 1:>5} {kl[i]:>8.1f} {kr[i]:>8.1f} {fl[i]:>6.3f} {frr[i]:>6.3f}  {route}")
    lines.append("attached to joint: " + ", ".join(f"{c.name} {c.attach + 1} ({c.side})" for c in cables))
    return "\n".join(lines)


def _stability_command(args: argparse.Namespace) -> None:
    import os

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .control import Admittance, Pctc, TaskCtc
    from .report.stability import _map_figure
    from .stability import stability_map

    robot = load_robot(args.robot)
    groups, _ = robot.metamodules()
    if args.controller == "cobot":
        # seed 000 §IV-B-2: admittance on PCTC with K_d = 0
        ctrl = Admittance(robot, outputs=args.outputs, m_d=args.m_d, d_d=args.d_d, k_d=0.0, omega=args.omega,
                          f_min=args.f_min)
    else:
        cls = Pctc if args.controller == "pctc" else TaskCtc
        ctrl = cls(robot, outputs=args.outputs, omega=args.omega, f_min=args.f_min)
    axis = np.linspace(-90.0, 90.0, args.grid)
    m = stability_map(robot, ctrl, [axis] * len(groups), f_min=args.f_min, progress=not args.quiet)
    os.makedirs(args.output, exist_ok=True)
    stem = os.path.join(args.output, f"{robot.name}-{args.controller}-{args.outputs}")
    m.save(stem + ".npz")
    picture = None
    if len(groups) == 1:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(axis, m.max_real)
        ax.axhline(0.0, color="black", lw=0.8)
        ax.set_xlabel("reduced angle [deg]")
        ax.set_ylabel("max real part of the poles [1/s]")
        ax.set_title(f"{robot.name}, {args.controller.upper()} on {args.outputs}: "
                     f"{100 * m.unstable_share:.1f} % unstable", fontsize=9)
        fig.tight_layout()
        picture = stem + ".png"
        fig.savefig(picture, dpi=130)
        plt.close(fig)
    elif len(groups) == 2:
        picture = _map_figure(args.output, robot, {args.controller.upper(): m}, os.path.basename(stem) + ".png")
        picture = os.path.join(args.output, picture)
    print(f"{robot.name}, {args.controller.upper()} on q = {args.outputs}: {100 * m.unstable_share:.2f} % of "
          f"{m.feasible.sum()} feasible points unstable ({(~m.feasible).sum()} without a taut equilibrium)")
    print(f"wrote {stem}.npz" + (f" and {picture}" if picture else ""))


def _simulate_command(args: argparse.Namespace) -> None:
    """xjoint simulate SCENARIO -o OUT: one CSV per run and the scenario's figure."""
    import os

    from .report.sim import plot_runs
    from .scenario import load

    sc = load(args.scenario)
    os.makedirs(args.output, exist_ok=True)
    runs = sc.run()
    for k, run in enumerate(runs):
        path = os.path.join(args.output, f"{sc.name}-{k}.csv")
        run.result.to_csv(path)
        stop = "completed" if run.result.stopped is None else f"stopped at {run.result.stopped[0]:.3f} s: {run.result.stopped[1]}"
        print(f"{run.label}: {stop}; wrote {path}")
    fig = plot_runs(sc, runs, os.path.join(args.output, f"{sc.name}.png"))
    print(f"wrote {fig}")


def _identify_command(args: argparse.Namespace) -> None:
    """xjoint identify ROBOT DATA.csv: the three models of seed 003 §5, printed and written as JSON."""
    import json

    from . import ident

    robot = load_robot(args.robot)
    data = ident.read_csv(args.data, robot.n_cables, robot.n_joints, camera=args.camera)
    s = ident.prepare(robot, data, cutoff_hz=args.cutoff_hz)
    friction = ident.identify_friction(robot, s)
    fits = {
        "friction (rigid cables, Eq. 38 with x_c = 0)": friction,
        "friction and constant stiffness (Eqs. 43-45)": ident.identify_linear_cables(robot, s),
        "stiffness growing with tension (Eqs. 54-57)": ident.identify_variable_stiffness(robot, s, friction.values),
    }
    rate = 1.0 / float(np.median(np.diff(s.t)))
    print(f"{robot.name}: {len(s.t)} samples at {rate:.2f} Hz, low-pass {args.cutoff_hz:g} Hz")
    out = {}
    for title, res in fits.items():
        print(f"{title}: residual rms {res.residual_rms:.3g}, condition number {res.condition:.3g}")
        for name, v, rel in zip(res.names, res.values, res.relative_sigma):
            print(f"  {name:<10} {v:12.5g}   relative sigma {rel:5.1f} %")
        out[title] = {"names": list(res.names), "values": res.values.tolist(), "sigma": res.sigma.tolist(),
                      "residual_rms": res.residual_rms, "condition": res.condition, "rows": res.rows}
    with open(args.output, "w", encoding="utf-8") as fh:
        json.dump(out, fh, indent=1)
    print(f"wrote {args.output}")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="xjoint", description="Tendon-driven robots built from stacked X-joints.")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("presets", help="list the built-in robots")
    p_info = sub.add_parser("info", help="joints, springs, masses and the routing table of a robot")
    p_info.add_argument("robot", help="preset name or path of a .toml description")
    p_draw = sub.add_parser("draw", help="draw a robot at given joint angles")
    p_draw.add_argument("robot")
    p_draw.add_argument("--alpha-deg", default="0", help="joint angles in degrees, comma separated (default 0)")
    p_draw.add_argument("-o", "--output", default="robot.png", help="picture file (.png, .svg, .pdf)")
    p_rest = sub.add_parser("rest", help="rest pose (no tension) of a robot")
    p_rest.add_argument("robot")
    p_rest.add_argument("--start-deg", default=None, help="start angles in degrees (default straight)")
    p_eq = sub.add_parser("equilibrium", help="static equilibrium with minimum tension for a target")
    p_eq.add_argument("robot")
    p_eq.add_argument("--x", type=float, help="end-effector x [m]")
    p_eq.add_argument("--y", type=float, help="end-effector y [m]")
    p_eq.add_argument("--gamma-deg", type=float, help="end-effector orientation [deg]")
    p_eq.add_argument("--joint-deg", action="append", default=[], metavar="I=DEG", help="joint I (0-based) angle, repeatable")
    p_eq.add_argument("--reduced-deg", action="append", default=[], metavar="I=DEG", help="reduced angle of metamodule I, repeatable")
    p_eq.add_argument("--f-min", type=float, default=10.0, help="lowest tension [N] (default 10)")
    p_eq.add_argument("--f-ext", default=None, help="end-effector force 'fx,fy' [N]")
    p_eq.add_argument("--plot", default=None, help="draw the pose into this picture file")
    p_st = sub.add_parser("stability", help="stability map over the reduced angles (seed 001 Figs. 6, 9, 10, 14, 15)")
    p_st.add_argument("robot")
    p_st.add_argument("--controller", choices=["ctc", "pctc", "cobot"], default="pctc",
                      help="task-space CTC, PCTC, or admittance on PCTC with K_d = 0 (seed 000 Fig. 8)")
    p_st.add_argument("--outputs", default="xy", help="controlled coordinates among x, y, g (default xy)")
    p_st.add_argument("--grid", type=int, default=181, help="points per reduced angle over [-90, 90] deg (default 181)")
    p_st.add_argument("--omega", type=float, default=10.0)
    p_st.add_argument("--f-min", type=float, default=10.0)
    p_st.add_argument("--m-d", type=float, default=2.0, help="cobot: desired inertia M_d (default 2)")
    p_st.add_argument("--d-d", type=float, default=40.0, help="cobot: desired damping D_d (default 40)")
    p_st.add_argument("--quiet", action="store_true", help="no progress bar")
    p_st.add_argument("-o", "--output", default="stability", help="output folder")
    p_sim = sub.add_parser("simulate", help="run a scenario file (examples/*.toml): CSV logs and figures")
    p_sim.add_argument("scenario", help="path of a scenario .toml")
    p_sim.add_argument("-o", "--output", default="out", help="output folder (default out)")
    p_id = sub.add_parser("identify", help="identify motor friction and cable stiffness from measurements (seed 003 §5)")
    p_id.add_argument("robot")
    p_id.add_argument("data", help="CSV with columns t, theta0.., f0.. (and alpha0..), e.g. from xjoint simulate")
    p_id.add_argument("--camera", default=None, help="CSV with the camera's t, alpha0.. (default: the alpha columns of DATA)")
    p_id.add_argument("--cutoff-hz", type=float, default=3.0, help="low-pass cutoff [Hz] (default 3)")
    p_id.add_argument("-o", "--output", default="identification.json", help="JSON file of the results")
    p_rep = sub.add_parser("report", help="write the report (drawings of every preset, index page)")
    p_rep.add_argument("-o", "--output", default="report", help="output folder")
    p_rep.add_argument("--quick", action="store_true", help="coarse stability grids (a faster, rougher report)")
    args = parser.parse_args(argv)
    try:
        if args.command == "presets":
            for name in presets():
                print(name)
        elif args.command == "info":
            print(info_text(load_robot(args.robot)))
        elif args.command == "draw":
            import matplotlib

            matplotlib.use("Agg")
            from .plots import save_drawing

            robot = load_robot(args.robot)
            save_drawing(robot, parse_angles_deg(args.alpha_deg, robot.n_joints), args.output)
            print(f"wrote {args.output}")
        elif args.command == "rest":
            robot = load_robot(args.robot)
            start = None if args.start_deg is None else parse_angles_deg(args.start_deg, robot.n_joints)
            info = robot.rest_pose_info(start)
            print(f"rest pose of {robot.name}: alpha = {_deg_list(info.alpha)} deg")
            print(f"residual {info.residual:.2e} N m, smallest stiffness {info.min_stiffness:.4f} N m/rad, {info.iterations} iterations")
        elif args.command == "equilibrium":
            robot = load_robot(args.robot)
            target = _target_from_args(args)
            f_ext = None if args.f_ext is None else [float(v) for v in args.f_ext.split(",")]
            eq = robot.equilibrium(target, f_min=args.f_min, f_ext=f_ext)
            print(f"equilibrium of {robot.name} for {target}:")
            print(f"alpha = {_deg_list(eq.alpha)} deg")
            print("tensions = " + ", ".join(f"{c.name} {t:.3f} N" for c, t in zip(robot.cables, eq.tensions)))
            print(f"cable at f_min: {robot.cables[eq.min_cable].name}; residual {eq.residual:.2e} N m; {eq.iterations} iterations")
            if args.plot:
                import matplotlib

                matplotlib.use("Agg")
                from .plots import save_drawing

                save_drawing(robot, eq.alpha, args.plot)
                print(f"wrote {args.plot}")
        elif args.command == "stability":
            _stability_command(args)
        elif args.command == "simulate":
            _simulate_command(args)
        elif args.command == "identify":
            _identify_command(args)
        elif args.command == "report":
            from .report import write_report

            index = write_report(args.output, quick=args.quick)
            print(f"wrote {index}")
    except (XjointError, OSError, ScenarioError, IdentificationError) as e:  # bad input: named, no traceback
        print(f"xjoint: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

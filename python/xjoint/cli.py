"""The ``xjoint`` command line: ``presets``, ``info`` (:meth:`xjoint.Robot.summary`),
``draw``, ``rest``, ``equilibrium``, ``stability`` (a map over the reduced angles), ``workspace``
(the wrench- or tension-feasible workspace), ``study`` (a design study on Dask),
``simulate`` (a scenario file, planar or spatial: for a spatial robot its logs, figures, 3D
players and a summary), ``identify`` (seed 003 §5 from CSV measurements),
``export-mjcf`` (the robot as a MuJoCo model, :func:`xjoint.mujoco.to_mjcf`), ``report``,
``view`` (an animation player of a run, :mod:`xjoint.view`) and ``plan`` (fast motions: the
time-optimal motion along a joint path, the minimum-time motion, the strike; :mod:`xjoint.plan`,
:mod:`xjoint.strike`).
Bad input (an :class:`xjoint.XjointError`, scenario and identification errors included, or a
file that cannot be read or written) is printed on one line and exits with status 2; an
internal error (a bug: :class:`xjoint.InternalError` or any other exception) on one line too,
with status 70. Ctrl-C or SIGTERM stops a command with status 130 and no traceback, keeping
what it finished (a study's or an optimisation's rows are on disk, and the message says how
many and how to resume). Output files are written through a temporary file renamed over them,
so a failed write leaves no partial file.

Angles on the command line are in degrees (``--alpha-deg``); everything
inside is SI and radians. Options left out take the defaults of the API (the
controllers' constructors, :func:`xjoint.ident.prepare`).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import os
import signal
import sys
import threading
import tomllib
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import InternalError, XjointError, __version__
from .robot import Robot, presets
from .spatial import SpatialRobot, spatial_presets

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .scenario import Scenario, SpatialScenarioRun

EXIT_BAD_INPUT, EXIT_INTERNAL = 2, 70  # 70: EX_SOFTWARE of sysexits.h
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports a command stopped by Ctrl-C


@contextlib.contextmanager
def output_file(path: str, option: str = "-o") -> Iterator[str]:
    """The name to write ``path`` under: a temporary file beside it (same extension), renamed
    over it when the body succeeds and removed when it fails, so that no partial file is left.
    A device (``/dev/full``, ``/dev/null``) is written directly. A failed write is an
    :class:`XjointError` naming ``option`` and the file."""
    target = os.path.realpath(path)
    direct = os.path.exists(target) and not os.path.isfile(target)
    stem, ext = os.path.splitext(os.path.basename(path))
    tmp = path if direct else os.path.join(os.path.dirname(os.path.abspath(path)), f".{stem}.partial-{os.getpid()}{ext}")
    try:
        yield tmp
        if not direct:
            os.replace(tmp, path)
    except OSError as e:
        raise XjointError(f"{option}: could not write {path}: {e.strerror or e}") from None
    finally:
        if not direct and os.path.exists(tmp):
            os.remove(tmp)


def load_robot(name_or_path: str) -> Robot:
    """A preset name or the path of a TOML description."""
    if name_or_path in presets():
        return Robot.preset(name_or_path)
    if name_or_path.endswith(".toml"):
        return Robot.from_toml(name_or_path)
    raise XjointError(f"'{name_or_path}' is neither a preset ({', '.join(presets())}) nor a .toml file")


def load_robot_or_spatial(name_or_path: str) -> Robot | SpatialRobot:
    """A preset name (planar or spatial) or the path of a TOML description (spatial when it has
    a ``[spatial]`` table)."""
    if name_or_path in spatial_presets():
        return SpatialRobot.preset(name_or_path)
    if name_or_path.endswith(".toml"):
        with open(name_or_path, "rb") as f:
            try:
                spatial = "spatial" in tomllib.load(f)
            except tomllib.TOMLDecodeError:
                spatial = False  # the robot's own reader says what is wrong
        if spatial:
            return SpatialRobot.from_toml(name_or_path)
    try:
        return load_robot(name_or_path)
    except XjointError:
        raise XjointError(f"'{name_or_path}' is neither a preset ({', '.join(presets() + spatial_presets())}) "
                          "nor a .toml file") from None


def parse_numbers(option: str, text: str) -> list[float]:
    """Comma-separated numbers of a command-line option, or an error naming the option."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise XjointError(f"{option}: expected numbers separated by commas, got {text!r}") from None
    if not all(np.isfinite(values)):
        raise XjointError(f"{option}: expected finite numbers, got {text!r}")
    return values


def _write_figure(fig: Figure, path: str, *, dpi: int, svg: bool = False) -> None:
    """Writes a figure of :mod:`xjoint.plots` to ``path`` (and, with ``svg``, an SVG beside the
    PNG), then closes it."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi)
    if svg and path.endswith(".png"):
        fig.savefig(path[:-4] + ".svg")
    plt.close(fig)


def _check_picture_name(option: str, path: str) -> None:
    """A picture file name whose extension matplotlib writes, checked before any work."""
    from matplotlib.figure import Figure

    formats = Figure().canvas.get_supported_filetypes()
    ext = path.rsplit(".", 1)[-1].lower() if "." in os.path.basename(path) else ""
    if ext not in formats:
        raise XjointError(f"{option}: cannot write a picture as '.{ext}' ({path}); use one of .{', .'.join(sorted(formats))}")


def _grid_points(text: str) -> int:
    """An argparse type: a grid of at least two points."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of points, got {text!r}") from None
    if not 2 <= n <= 100_001:
        raise argparse.ArgumentTypeError(f"expected 2 to 100001 points, got {n}")
    return n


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
            option_name = f"--{prefix.replace('alpha', 'joint')}-deg"
            target[f"{prefix}{int(index)}"] = float(np.radians(_option_number(option_name, value, "I=DEG")))
    if not target:
        raise XjointError("give a target: --x, --y, --gamma-deg, --joint-deg I=DEG or --reduced-deg I=DEG")
    return target


def _stability_command(args: argparse.Namespace) -> None:
    import os

    import matplotlib

    matplotlib.use("Agg")

    from .control import Admittance, Pctc, TaskCtc
    from .papers import det_jc_at_equilibria
    from .plots import map_figure, map_line_figure
    from .stability import stability_map

    robot = load_robot(args.robot)
    groups, _ = robot.metamodules()
    # only the options given: the defaults are the controllers' own
    given = {k: v for k, v in (("omega", args.omega), ("f_min", args.f_min)) if v is not None}
    ctrl: Admittance | Pctc | TaskCtc
    if args.controller == "cobot":
        # seed 000 §IV-B-2: admittance on PCTC with K_d = 0
        given.update({k: v for k, v in (("m_d", args.m_d), ("d_d", args.d_d)) if v is not None})
        ctrl = Admittance.cobot(robot, outputs=args.outputs, **given)
    else:
        cls = Pctc if args.controller == "pctc" else TaskCtc
        ctrl = cls(robot, outputs=args.outputs, **given)
    map_kw = {} if args.f_min is None else {"f_min": args.f_min}
    axis = np.linspace(-90.0, 90.0, args.grid)
    m = stability_map(robot, ctrl, axes=[np.radians(axis)] * len(groups), progress=not args.quiet, **map_kw)
    os.makedirs(args.output, exist_ok=True)
    stem = os.path.join(args.output, f"{robot.name}-{args.controller}-{args.outputs}")
    with output_file(stem + ".npz") as path:
        m.save(path)
    picture = None
    if len(groups) == 1:
        picture = stem + ".png"
        _write_figure(map_line_figure(m, title=f"{robot.name}, {args.controller.upper()} on {args.outputs}: "
                                      f"{100 * m.unstable_share:.1f} % unstable"), picture, dpi=130)
    elif len(groups) == 2:
        picture = stem + ".png"
        law = args.controller.upper()
        fig = map_figure(robot, {law: m}, singular={law: det_jc_at_equilibria(robot, m, ctrl.outputs)})
        _write_figure(fig, picture, dpi=110, svg=True)
    # the points without a result, by the map's own reasons (the status of each point)
    reasons = ", ".join(f"{count} {name}" for name, count in m.status_counts().items() if name != "ok" and count)
    print(f"{robot.name}, {args.controller.upper()} on q = {args.outputs}: {100 * m.unstable_share:.2f} % of "
          f"{m.feasible.sum()} feasible points unstable ({(~m.feasible).sum()} points without a result"
          f"{': ' + reasons if reasons else ''})")
    print(f"wrote {stem}.npz" + (f" and {picture}" if picture else ""))


def _workspace_command(args: argparse.Namespace) -> None:
    """xjoint workspace ROBOT: the wrench- or tension-feasible workspace, NPZ and figure."""
    import os

    import matplotlib

    matplotlib.use("Agg")
    from .plots import workspace_figure
    from .workspace import box_forces, feasible_workspace

    robot = load_robot(args.robot)
    fully_actuated = robot.workspace_kind() == "wrench-feasible"
    n_axes = robot.n_joints if fully_actuated else len(robot.metamodules()[0])
    axis = np.linspace(-args.range_deg, args.range_deg, args.grid)
    forces = None
    if args.force_box is not None:
        values = parse_numbers("--force-box", args.force_box)
        if len(values) != 2:
            raise XjointError(f"--force-box: expected FX,FY in N, got {args.force_box!r}")
        forces = box_forces(values[0], values[1])
    ws = feasible_workspace(robot, axes=[np.radians(axis)] * n_axes, f_min=args.f_min, f_max=args.f_max, forces=forces)
    os.makedirs(args.output, exist_ok=True)
    stem = os.path.join(args.output, f"{robot.name}-{ws.kind}")
    with output_file(stem + ".npz") as path:
        ws.save(path)
    picture = stem + ".png"
    _write_figure(workspace_figure(ws, title=f"{robot.name}, tensions in [{args.f_min:g}, {args.f_max:g}] N"
                                   + ("" if forces is None else f", forces in the box +-({args.force_box}) N")),
                  picture, dpi=110)
    area = "" if ws.area is None else f", {1e4 * ws.area:.2f} cm^2 in the (x, y) plane"
    print(f"{robot.name}: {ws.kind} workspace on {100 * ws.share:.1f} % of {ws.feasible.size} grid points{area}")
    print(f"wrote {stem}.npz and {picture}")


def _study_command(args: argparse.Namespace) -> None:
    """xjoint study STUDY.toml -o OUT: the designs on Dask, rows into OUT (Parquet)."""
    from . import study

    s = study.load(args.study)
    result = study.run(s, args.output, scheduler=args.scheduler, workers=args.workers, progress=True, chunks=args.chunks)
    failed = sum(r["error"] is not None for r in result.rows)
    print(f"study {s.name}: {len(result.rows)} designs stored in {args.output} ({result.evaluated} evaluated now, "
          f"{failed} with an error)")


def _optimize_command(args: argparse.Namespace) -> None:
    """xjoint optimize STUDY.toml --objective METRIC:min|max [--constraint METRIC>=VALUE ...]."""
    import re

    from . import study
    from .optimize import optimize

    s = study.load(args.study)
    name, _, sense = args.objective.partition(":")
    if sense not in ("min", "max"):
        raise study.StudyError(f"--objective: expected METRIC:min or METRIC:max, got {args.objective!r}")
    constraints = []
    for text in args.constraint:
        m = re.fullmatch(r"\s*(\w+)\s*(>=|<=)\s*([-+0-9.eE]+)\s*", text)
        if m is None:
            raise study.StudyError(f"--constraint: expected METRIC>=VALUE or METRIC<=VALUE, got {text!r}")
        constraints.append((m.group(1), m.group(2), _option_number("--constraint", m.group(3), "METRIC>=VALUE or METRIC<=VALUE")))
    result = optimize(s, (name, sense), constraints=constraints, output=args.output, scheduler=args.scheduler,
                      workers=args.workers, maxiter=args.maxiter, popsize=args.popsize, seed=args.seed, progress=True)
    print(f"optimize {s.name}: {len(result.history)} designs ({result.evaluated} evaluated now, {result.reused} stored)")
    if result.best is None:
        print("no design met the constraints")
    else:
        print(f"best {name} = {result.value:.6g} at {result.parameters}")


def _simulate_command(args: argparse.Namespace) -> None:
    """xjoint simulate SCENARIO -o OUT: one CSV per run and the scenario's figure."""
    import os

    import matplotlib

    matplotlib.use("Agg")
    from .plots import runs_figure
    from .scenario import load

    sc = load(args.scenario)
    os.makedirs(args.output, exist_ok=True)
    if sc.spatial:
        _simulate_spatial(sc, args.output)
        return
    runs = sc.run()
    for k, run in enumerate(runs):
        path = os.path.join(args.output, f"{sc.name}-{k}.csv")
        with output_file(path) as tmp:
            run.result.to_csv(tmp)
        stop = "completed" if run.result.stopped is None else f"stopped at {run.result.stopped[0]:.3f} s: {run.result.stopped[1]}"
        print(f"{run.label}: {stop}; wrote {path}")
    picture = os.path.join(args.output, f"{sc.name}.png")
    _write_figure(runs_figure(sc, runs), picture, dpi=100, svg=True)
    print(f"wrote {picture}")


def _spatial_players(folder: str, name: str, runs: list[SpatialScenarioRun]) -> None:
    """One 3D player page per run of a spatial scenario into ``folder`` (a warning when the
    player's three.js bundle is missing: a checkout without ``make vendor``)."""
    from .view3d import PlayerScriptMissing, three_script, write_spatial_player

    try:
        three_script()
    except PlayerScriptMissing as e:
        print(f"xjoint: warning: no 3D player written: {e}", file=sys.stderr)
        return
    for k, run in enumerate(runs):
        page = os.path.join(folder, f"{name}-{k}.html")
        with output_file(page) as tmp:
            write_spatial_player(tmp, run.robot, run.result, title=f"{name}: {run.label}")
        print(f"{run.label}: wrote {page}")


def _simulate_spatial(sc: Scenario, folder: str) -> None:
    """A spatial robot's scenario: per run its log (CSV), its figure (PNG) and its 3D player
    (HTML); the summary of every run (JSON) and one line per run on stdout."""
    import json

    from .plots import spatial_run_figure

    runs = sc.run_spatial()
    summaries = []
    for k, run in enumerate(runs):
        log = os.path.join(folder, f"{sc.name}-{k}.csv")
        with output_file(log) as tmp:
            run.to_csv(tmp)
        picture = os.path.join(folder, f"{sc.name}-{k}.png")
        _write_figure(spatial_run_figure(run.result), picture, dpi=100)
        s = run.summary()
        summaries.append(s)
        limit = "none" if s["f_max"] is None else f"{s['f_max']:g}"
        print(f"{run.label}: tracking error mean {1e3 * s['tracking_error_mean']:.3f}, max {1e3 * s['tracking_error_max']:.3f} "
              f"(x1e-3 of the outputs' units); tensions in [{s['tension_min']:.2f}, {s['tension_max']:.2f}] N (limits "
              f"[{s['f_min']:g}, {limit}] N); base torque up to {s['base_torque_max']:.3f} N m; wrote {log} and {picture}")
    _spatial_players(folder, sc.name, runs)
    summary = os.path.join(folder, f"{sc.name}-summary.json")
    with output_file(summary) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        json.dump({"scenario": sc.name, "runs": summaries}, fh, indent=1)
    print(f"wrote {summary}")


def _view_command(args: argparse.Namespace) -> None:
    """xjoint view RUN.csv --robot NAME [-o RUN.html] | xjoint view SCENARIO.toml [-o FOLDER]."""
    from . import view

    if args.source.endswith(".toml"):
        from .scenario import load

        sc = load(args.source)
        folder = args.output or "view"
        os.makedirs(folder, exist_ok=True)
        if sc.spatial:
            if args.gif:
                raise XjointError("--gif: not available for spatial robots (their player is 3D, in the page)")
            _spatial_players(folder, sc.name, sc.run_spatial())
            return
        runs = sc.run()
        for (file, label), run in zip(view.write_run_players(folder, sc.name, runs), runs):
            print(f"{label}: wrote {os.path.join(folder, file)}")
            if args.gif:
                wall = run.settings.get("wall")
                gif = view.write_gif(os.path.join(folder, file[:-5] + ".gif"), run.robot, run.result, title=label,
                                     wall=None if wall is None else wall.position)
                print(f"wrote {gif}")
        return
    if args.robot is None:
        raise XjointError("view: a CSV needs --robot (the preset or .toml it was simulated with)")
    any_robot = load_robot_or_spatial(args.robot)
    if isinstance(any_robot, SpatialRobot):  # a spatial run's log: the 3D player
        from .scenario import read_spatial_csv
        from .view3d import write_spatial_player

        if args.gif or args.wall is not None or args.outputs:
            raise XjointError("--gif, --wall, --outputs: not for a spatial robot's log (its outputs are in its columns)")
        spatial_run, _ = read_spatial_csv(args.source, any_robot)
        out = args.output or os.path.splitext(args.source)[0] + ".html"
        with output_file(out) as tmp:
            write_spatial_player(tmp, any_robot, spatial_run, title=os.path.basename(args.source))
        print(f"wrote {out}")
        return
    robot = any_robot
    try:
        track = view.Track.read_csv(args.source, robot, args.outputs)
    except ValueError as e:
        raise XjointError(str(e)) from None
    out = args.output or os.path.splitext(args.source)[0] + ".html"
    view.write_player(out, robot, track, title=os.path.basename(args.source), wall=args.wall)
    print(f"wrote {out}")
    if args.gif:
        print(f"wrote {view.write_gif(os.path.splitext(out)[0] + '.gif', robot, track, wall=args.wall)}")


def _identify_command(args: argparse.Namespace) -> None:
    """xjoint identify ROBOT DATA.csv: the three models of seed 003 §5, printed and written as JSON."""
    import json

    from . import ident

    robot = load_robot(args.robot)
    data = ident.read_csv(args.data, robot.n_cables, robot.n_joints, camera=args.camera)
    cutoff_hz = ident.CUTOFF_HZ if args.cutoff_hz is None else args.cutoff_hz
    s = ident.prepare(robot, data, cutoff_hz=cutoff_hz)
    friction = ident.identify_friction(robot, s)
    fits = {
        "friction (rigid cables, Eq. 38 with x_c = 0)": friction,
        "friction and constant stiffness (Eqs. 43-45)": ident.identify_linear_cables(robot, s),
        "stiffness growing with tension (Eqs. 54-57)": ident.identify_variable_stiffness(robot, s, friction.values),
    }
    rate = 1.0 / float(np.median(np.diff(s.t)))
    print(f"{robot.name}: {len(s.t)} samples at {rate:.2f} Hz, low-pass {cutoff_hz:g} Hz")
    out = {}
    for title, res in fits.items():
        print(f"{title}: residual rms {res.residual_rms:.3g}, condition number {res.condition:.3g}")
        for name, v, rel in zip(res.names, res.values, res.relative_sigma):
            print(f"  {name:<10} {v:12.5g}   relative sigma {rel:5.1f} %")
        out[title] = {"names": list(res.names), "values": res.values.tolist(), "sigma": res.sigma.tolist(),
                      "residual_rms": res.residual_rms, "condition": res.condition, "rows": res.rows}
    with output_file(args.output) as path, open(path, "w", encoding="utf-8") as fh:
        json.dump(out, fh, indent=1)
    print(f"wrote {args.output}")


def _export_mjcf_command(args: argparse.Namespace) -> None:
    from .mujoco import to_mjcf

    if not args.output.lower().endswith(".xml"):
        raise XjointError(f"-o: an MJCF model is written as a .xml file, got '{args.output}'")
    robot = load_robot_or_spatial(args.robot)
    wall = None
    if args.wall is not None:
        values = parse_numbers("--wall", args.wall)
        if len(values) != 1:
            raise XjointError(f"--wall: expected one x position [m], got {args.wall!r}")
        wall = values[0]
    obstacle = None
    if args.obstacle is not None:
        obstacle = parse_numbers("--obstacle", args.obstacle)
        if len(obstacle) != 3 or obstacle[2] <= 0:
            raise XjointError(f"--obstacle: expected X,Y,RADIUS [m] with a radius > 0, got {args.obstacle!r}")
    xml = to_mjcf(robot, timestep=args.timestep, integrator=args.integrator, pulleys=args.pulleys, wall=wall,
                  obstacle=obstacle)
    loaded = " (MuJoCo is not installed: not loaded)"
    if importlib.util.find_spec("mujoco") is not None:  # the export is loaded by MuJoCo before it is written
        import mujoco

        model = mujoco.MjModel.from_xml_string(xml)
        loaded = f" (loaded by MuJoCo {mujoco.__version__}: {model.nbody - 1} bodies, {model.njnt} joints, " \
                 f"{model.neq} equality constraints, {model.ntendon} tendons, {model.nu} motors)"
    with output_file(args.output) as path, open(path, "w", encoding="utf-8") as fh:
        fh.write(xml)
    print(f"wrote {args.output}{loaded}")


def _finite(text: str) -> float:
    """An argparse type: a finite number (argparse's float takes "nan" and "inf")."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _option_number(option: str, text: str, what: str) -> float:
    """A finite number in the text of ``option`` (``what`` says what was expected), or an error naming it."""
    try:
        value = float(text)
    except ValueError:
        raise XjointError(f"{option}: expected {what}, got {text!r}") from None
    if not np.isfinite(value):
        raise XjointError(f"{option}: expected {what} (a finite number), got {text!r}")
    return value


def _timestep(text: str) -> float:
    """An argparse type: a positive, finite time step [s]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a time step in seconds, got {text!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive, finite time step in seconds, got {text!r}")
    return value


def _add_model_commands(sub: Any) -> None:
    """presets, info, draw, rest, equilibrium: the robot and its statics."""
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
    p_eq.add_argument("--x", type=_finite, help="end-effector x [m]")
    p_eq.add_argument("--y", type=_finite, help="end-effector y [m]")
    p_eq.add_argument("--gamma-deg", type=_finite, help="end-effector orientation [deg]")
    p_eq.add_argument("--joint-deg", action="append", default=[], metavar="I=DEG", help="joint I (0-based) angle, repeatable")
    p_eq.add_argument("--reduced-deg", action="append", default=[], metavar="I=DEG",
                      help="reduced angle of metamodule I, repeatable")
    p_eq.add_argument("--f-min", type=_finite, default=10.0, help="lowest tension [N] (default 10)")
    p_eq.add_argument("--f-ext", default=None, help="end-effector force 'fx,fy' [N]")
    p_eq.add_argument("--plot", default=None, help="draw the pose into this picture file")


def _add_analysis_commands(sub: Any) -> None:
    """stability, workspace: maps over the reduced angles or the joints."""
    p_st = sub.add_parser("stability", help="stability map over the reduced angles (seed 001 Figs. 6, 9, 10, 14, 15)")
    p_st.add_argument("robot")
    p_st.add_argument("--controller", choices=["task-ctc", "pctc", "cobot"], default="pctc",
                      help="task-space CTC, PCTC, or the admittance on PCTC in cobot mode, K_d = 0 (seed 000 Fig. 8)")
    p_st.add_argument("--outputs", default="xy", help="controlled coordinates among x, y, g (default xy)")
    p_st.add_argument("--grid", type=_grid_points, default=181, help="points per reduced angle over [-90, 90] deg (default 181)")
    p_st.add_argument("--omega", type=_finite, default=None, help="gain [rad/s] (default: the controller's)")
    p_st.add_argument("--f-min", type=_finite, default=None, help="lowest tension [N] (default: the controller's)")
    p_st.add_argument("--m-d", type=_finite, default=None, help="cobot: desired inertia M_d (default: Admittance.cobot's, 2)")
    p_st.add_argument("--d-d", type=_finite, default=None, help="cobot: desired damping D_d (default: Admittance.cobot's, 40)")
    p_st.add_argument("--quiet", action="store_true", help="no progress bar")
    p_st.add_argument("-o", "--output", default="stability", help="output folder")
    p_ws = sub.add_parser("workspace", help="wrench-feasible (fully actuated) or tension-feasible workspace of a robot")
    p_ws.add_argument("robot")
    p_ws.add_argument("--grid", type=_grid_points, default=61, help="points per axis (joints, or reduced angles; default 61)")
    p_ws.add_argument("--range-deg", type=_finite, default=90.0, help="each axis over [-R, R] deg (default 90)")
    p_ws.add_argument("--f-min", type=_finite, default=10.0, help="lowest tension [N] (default 10)")
    p_ws.add_argument("--f-max", type=_finite, default=100.0, help="highest tension [N] (default 100)")
    p_ws.add_argument("--force-box", default=None, help="FX,FY: hold every end-effector force of the box +-FX, +-FY [N]")
    p_ws.add_argument("-o", "--output", default="workspace", help="output folder")


def _add_design_commands(sub: Any) -> None:
    """study, optimize: design studies and their optimisation on Dask."""
    p_study = sub.add_parser("study", help="a design study (examples/studies/*.toml) on Dask, results as Parquet")
    p_study.add_argument("study", help="path of a study .toml")
    p_study.add_argument("-o", "--output", default="study", help="output folder (a Parquet dataset; resumable)")
    p_study.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (default: a local cluster)")
    p_study.add_argument("--workers", type=int, default=None, help="worker processes of a local cluster (default: one per core)")
    p_study.add_argument("--chunks", type=int, default=1, help="split each design's maps into this many tasks (default 1)")
    p_opt = sub.add_parser("optimize", help="differential evolution over a study's parameter ranges, on Dask")
    p_opt.add_argument("study", help="path of a study .toml (its parameters' low and high are the bounds)")
    p_opt.add_argument("--objective", required=True, help="METRIC:min or METRIC:max")
    p_opt.add_argument("--constraint", action="append", default=[], help="METRIC>=VALUE or METRIC<=VALUE (repeatable)")
    p_opt.add_argument("-o", "--output", default="optimize", help="output folder (a Parquet dataset; resumable)")
    p_opt.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (default: a local cluster)")
    p_opt.add_argument("--workers", type=int, default=None, help="worker processes of a local cluster (default: one per core)")
    p_opt.add_argument("--maxiter", type=int, default=20, help="generations (default 20)")
    p_opt.add_argument("--popsize", type=int, default=10, help="population per parameter (default 10)")
    p_opt.add_argument("--seed", type=int, default=0)


def _add_run_commands(sub: Any) -> None:
    """simulate, identify, export-mjcf, report, view: runs and what is made of them."""
    p_sim = sub.add_parser("simulate", help="run a scenario file (examples/*.toml): CSV logs and figures")
    p_sim.add_argument("scenario", help="path of a scenario .toml")
    p_sim.add_argument("-o", "--output", default="out", help="output folder (default out)")
    p_id = sub.add_parser("identify", help="identify motor friction and cable stiffness from measurements (seed 003 §5)")
    p_id.add_argument("robot")
    p_id.add_argument("data", help="CSV with columns t, theta0.., f0.. (and alpha0..), e.g. from xjoint simulate")
    p_id.add_argument("--camera", default=None, help="CSV with the camera's t, alpha0.. (default: the alpha columns of DATA)")
    p_id.add_argument("--cutoff-hz", type=_finite, default=None, help="low-pass cutoff [Hz] (default 3)")
    p_id.add_argument("-o", "--output", default="identification.json", help="JSON file of the results")
    p_mj = sub.add_parser("export-mjcf", help="the robot as a MuJoCo model (MJCF): bars, loop constraints, springs, cables")
    p_mj.add_argument("robot", help="preset name (planar or spatial) or path of a .toml description")
    p_mj.add_argument("-o", "--output", default="robot.xml", help="MJCF file (.xml, default robot.xml)")
    p_mj.add_argument("--timestep", type=_timestep, default=2e-4, help="MuJoCo's time step [s] (default 2e-4)")
    p_mj.add_argument("--integrator", choices=["RK4", "Euler", "implicit", "implicitfast"], default="RK4",
                      help="MuJoCo's integrator (default RK4)")
    p_mj.add_argument("--pulleys", choices=["wrap", "ignore"], default="wrap",
                      help="pulleys (r > 0): seed 003 Eqs. 3-6 by a wrap and a fixed tendon (default), or ignored (r = 0)")
    p_mj.add_argument("--wall", default=None, metavar="X", help="a wall at x = X [m] the end effector touches")
    p_mj.add_argument("--obstacle", default=None, metavar="X,Y,R",
                      help="a round obstacle [m] the bars touch (--obstacle=-0.07,0.15,0.01)")
    p_rep = sub.add_parser("report", help="write the report (drawings of every preset, index page)")
    p_rep.add_argument("-o", "--output", default="report", help="output folder")
    p_rep.add_argument("--quick", action="store_true", help="coarse stability grids (a faster, rougher report)")
    p_rep.add_argument("--full-studies", action="store_true",
                       help="the design studies at full size (the seed 001 spring study at 20 x 20 designs with 101 x 101 maps)")
    p_rep.add_argument("--section", action="append", default=None, metavar="NAME",
                       help="write only this section (repeatable; default all): statics, stability, simulation "
                            "(with the identification), discussion, cables, spatial, plan, studies, mujoco, c-abi, "
                            "orientation, presets")
    p_view = sub.add_parser("view", help="an animation player (self-contained HTML) of a run: a CSV of xjoint simulate "
                            "(with --robot) or a scenario file (one player per run)")
    p_view.add_argument("source", help="RUN.csv (written by xjoint simulate) or SCENARIO.toml")
    p_view.add_argument("--robot", default=None, help="the robot of a CSV: a preset name or a .toml file (a spatial "
                        "robot's log: the 3D player)")
    p_view.add_argument("--outputs", default="", help="the controlled coordinates of the CSV's q_d columns (e.g. xy)")
    p_view.add_argument("--wall", default=None, type=_finite, metavar="X", help="draw a wall at x = X [m] (a CSV)")
    p_view.add_argument("--gif", action="store_true", help="also an animated GIF of the robot beside each player")
    p_view.add_argument("-o", "--output", default=None,
                        help="the HTML file (a CSV; default RUN.html) or the folder (a scenario; default view/)")


def _add_plan_commands(sub: Any) -> None:
    """plan: fast motions within the tension bounds (time-optimal path, minimum time, strike)."""
    p_plan = sub.add_parser("plan", help="fast motions within the tension bounds: the time-optimal motion along a "
                            "joint path (fully actuated robots), the minimum-time motion or the strike (any robot)")
    kinds = p_plan.add_subparsers(dest="plan_kind", required=True)
    p_path = kinds.add_parser("path", help="the fastest rest-to-rest motion along a joint path (TOPP-RA in the core; "
                              "fully actuated robots)")
    p_path.add_argument("robot")
    p_path.add_argument("--waypoints-deg", required=True, metavar="A;B;...",
                        help="joint waypoints [deg], one pose per ';' with comma-separated angles, joined by the "
                             "natural cubic spline (two waypoints: the straight line)")
    p_path.add_argument("--grid", type=_grid_points, default=1000, help="grid points along the path (default 1000)")
    p_path.add_argument("--velocity-limit", type=_finite, default=None, help="joint rate limit [rad/s] (default none)")
    p_path.add_argument("--motor-speed-limit", type=_finite, default=None,
                        help="motor shaft speed limit [rad/s] (default none)")
    for name, helps in (("min-time", "the shortest rest-to-rest motion between two end-effector points "
                         "(collocation on the full dynamics; needs the extra 'plan': CasADi)"),
                        ("strike", "the largest end-effector speed through a target point, from rest and back "
                         "to rest (collocation on the full dynamics; needs the extra 'plan': CasADi)")):
        p = kinds.add_parser(name, help=helps)
        p.add_argument("robot")
        p.add_argument("--start", required=True, metavar="X,Y", help="start point of the end effector [m] (at rest)")
        p.add_argument("--goal" if name == "min-time" else "--target", required=True, metavar="X,Y",
                       help="goal point [m] (at rest)" if name == "min-time" else "point the end effector strikes [m]")
        p.add_argument("--nodes", type=_grid_points, default=20 if name == "min-time" else 16,
                       help="collocation intervals (per phase for the strike; default %(default)s)")
        p.add_argument("--velocity-limit", type=_finite, default=None, help="joint rate limit [rad/s] (default none)")
    p_strike = kinds.choices["strike"]
    p_strike.add_argument("--shortest-time", action="store_true",
                          help="the earliest hit instead of the fastest (with at least --speed there), then to rest")
    p_strike.add_argument("--speed", type=_finite, default=None, metavar="V",
                          help="with --shortest-time: the least speed [m/s] at the target along the start-to-target "
                               "direction (default 0: any)")
    p_strike.add_argument("--tension-rate", type=_finite, default=None, metavar="R",
                          help="tension rate limit |df/dt| <= R [N/s] on every cable (default none)")
    p_strike.add_argument("--refine", type=_finite, default=None, metavar="TOL",
                          help="double the intervals until the hit speed (the hit time with --shortest-time) changes "
                               "by at most TOL relative (default: one mesh)")
    p_strike.add_argument("--max-nodes", type=_grid_points, default=160,
                          help="with --refine: the most intervals in all (default %(default)s)")
    for p in (p_path, *(kinds.choices[k] for k in ("min-time", "strike"))):
        p.add_argument("--t-min", type=_finite, default=None, help="lowest tension [N] (default: the robot's f_min)")
        p.add_argument("--t-max", type=_finite, default=None, help="highest tension [N] (default: the robot's f_max)")
        p.add_argument("-o", "--output", default="plan", help="output folder: plan.csv, plan.png, summary.json "
                       "(default plan)")


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: one sub-command per entry of :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(prog="xjoint", description="Tendon-driven robots built from stacked X-joints.")
    parser.add_argument("--version", action="version", version=f"xjoint {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (_add_model_commands, _add_analysis_commands, _add_design_commands, _add_plan_commands,
                _add_run_commands):
        add(sub)
    return parser


def _presets_command(args: argparse.Namespace) -> None:
    for name in presets():
        print(name)


def _info_command(args: argparse.Namespace) -> None:
    print(load_robot(args.robot).summary())


def _draw_picture(robot: Robot, alpha: np.ndarray, picture: str, option: str) -> None:
    """Draws the robot at ``alpha`` into the picture file given with ``option``."""
    import matplotlib

    matplotlib.use("Agg")
    from .plots import robot_figure

    with output_file(picture, option) as path:
        _write_figure(robot_figure(robot, alpha), path, dpi=150)
    print(f"wrote {picture}")


def _draw_command(args: argparse.Namespace) -> None:
    robot = load_robot(args.robot)
    alpha = parse_angles_deg(args.alpha_deg, robot.n_joints)
    _check_picture_name("-o", args.output)
    _draw_picture(robot, alpha, args.output, "-o")


def _rest_command(args: argparse.Namespace) -> None:
    robot = load_robot(args.robot)
    start = None if args.start_deg is None else parse_angles_deg(args.start_deg, robot.n_joints)
    info = robot.rest_pose_info(start)
    print(f"rest pose of {robot.name}: alpha = {_deg_list(info.alpha)} deg")
    print(f"residual {info.residual:.2e} N m, smallest stiffness {info.min_stiffness:.4f} N m/rad, "
          f"{info.iterations} iterations")


def _equilibrium_command(args: argparse.Namespace) -> None:
    robot = load_robot(args.robot)
    target = _target_from_args(args)
    f_ext = None if args.f_ext is None else parse_numbers("--f-ext", args.f_ext)
    eq = robot.equilibrium(target, f_min=args.f_min, f_ext=f_ext)
    print(f"equilibrium of {robot.name} for {target}:")
    print(f"alpha = {_deg_list(eq.alpha)} deg")
    print("tensions = " + ", ".join(f"{c.name} {t:.3f} N" for c, t in zip(robot.cables, eq.tensions)))
    print(f"cable at f_min: {robot.cables[eq.min_cable].name}; residual {eq.residual:.2e} N m; "
          f"{eq.iterations} iterations")
    if eq.over_f_max is not None:
        over = eq.over_f_max
        print(f"xjoint: warning: cable {robot.cables[over.cable].name} needs {over.tension:.1f} N, above the motors' "
              f"f_max = {over.f_max:.1f} N: the model has this equilibrium, the robot's motors cannot hold it",
              file=sys.stderr)
    if args.plot:
        _draw_picture(robot, eq.alpha, args.plot, "--plot")


def _plan_command(args: argparse.Namespace) -> None:
    """xjoint plan path|min-time|strike: the plan, its CSV (a run that ``xjoint view --robot`` plays),
    its figure and a JSON summary."""
    import json

    import matplotlib

    matplotlib.use("Agg")
    robot = load_robot(args.robot)
    t_bounds = {"t_min": args.t_min, "t_max": args.t_max}
    os.makedirs(args.output, exist_ok=True)
    if args.plan_kind == "path":
        from .plan import time_optimal
        from .plots import velocity_profile_figure

        poses = [p for p in args.waypoints_deg.split(";") if p.strip()]
        if len(poses) < 2:
            raise XjointError(f"--waypoints-deg: expected at least two poses separated by ';', got {args.waypoints_deg!r}")
        rows = [parse_numbers("--waypoints-deg", p) for p in poses]
        if len({len(r) for r in rows}) != 1:
            raise XjointError(f"--waypoints-deg: every pose needs the same number of angles, got {[len(r) for r in rows]}")
        waypoints = np.radians(np.array(rows))
        if waypoints.shape[1] != robot.n_joints:
            raise XjointError(f"--waypoints-deg: the robot {robot.name} has {robot.n_joints} joints, "
                              f"the poses have {waypoints.shape[1]} angles")
        topp = time_optimal(robot, waypoints, grid=args.grid, velocity_limit=args.velocity_limit,
                            motor_speed_limit=args.motor_speed_limit, **t_bounds)
        t, alpha, alpha_dot, tensions = topp.t, topp.q, topp.q_dot, topp.tensions
        summary = {"kind": "time-optimal path", "duration": topp.duration, "grid": len(topp.s)}
        fig = velocity_profile_figure({robot.name: topp})
    else:
        from . import strike as planner
        from .plots import strike_figure

        start = parse_numbers("--start", args.start)
        end = parse_numbers("--goal" if args.plan_kind == "min-time" else "--target",
                            args.goal if args.plan_kind == "min-time" else args.target)
        for option, point in (("--start", start), ("--goal" if args.plan_kind == "min-time" else "--target", end)):
            if len(point) != 2:
                raise XjointError(f"{option}: expected an end-effector point X,Y [m], got {len(point)} numbers")
        if args.plan_kind == "min-time":
            plan = planner.min_time(robot, start, end, nodes=args.nodes, velocity_limit=args.velocity_limit, **t_bounds)
        else:
            if args.speed is not None and not args.shortest_time:
                raise XjointError("--speed: only with --shortest-time (the fastest strike has no speed to reach)")
            speed = (0.0 if args.speed is None else args.speed) if args.shortest_time else None
            plan = planner.strike(robot, start, end, nodes=(args.nodes, args.nodes), velocity_limit=args.velocity_limit,
                                  speed=speed, tension_rate=args.tension_rate, refine=args.refine,
                                  max_nodes=args.max_nodes, **t_bounds)
        t, alpha, alpha_dot, tensions = plan.t, plan.alpha, plan.alpha_dot, plan.tensions
        summary = {"kind": args.plan_kind, "duration": plan.duration, "phase_ends": list(plan.phase_ends),
                   "hit_speed": plan.hit_speed, "converged": plan.converged, "ipopt_status": plan.status,
                   "iterations": plan.iterations}
        if args.plan_kind == "strike":
            summary["objective"] = "shortest time" if args.shortest_time else "largest speed"
        if plan.mesh:
            summary["mesh"] = [{"nodes": list(m.nodes), "value": m.value, "change": m.change,
                                "rk4_error": list(m.rk4_error), "ipopt_status": m.status} for m in plan.mesh]
            summary["mesh_converged"] = plan.mesh_converged
        fig = strike_figure(plan)
    ee = np.array([robot.end_effector(a)[:2] for a in alpha])
    summary.update({"robot": robot.name, "tension_min": float(tensions.min()), "tension_max": float(tensions.max())})
    names = (["t", *(f"alpha{i}" for i in range(robot.n_joints)), *(f"alpha_dot{i}" for i in range(robot.n_joints)),
              "x", "y", "f_ext_x", "f_ext_y", *(f"f{j}" for j in range(robot.n_cables))])
    table = np.column_stack([t, alpha, alpha_dot, ee, np.zeros((len(t), 2)), tensions])
    with output_file(os.path.join(args.output, "plan.csv"), "-o") as path:
        np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    with output_file(os.path.join(args.output, "plan.png"), "-o") as path:
        _write_figure(fig, path, dpi=120)
    with output_file(os.path.join(args.output, "summary.json"), "-o") as path, open(path, "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=2)
    extra = (f", {summary['hit_speed']:.3f} m/s at the target at {plan.phase_ends[0]:.4f} s"
             if args.plan_kind == "strike" else "")
    print(f"{summary['kind']} of {robot.name}: {summary['duration']:.4f} s{extra}; tensions "
          f"{summary['tension_min']:.2f} to {summary['tension_max']:.2f} N")
    print(f"wrote {args.output}/plan.csv, plan.png and summary.json (play it: xjoint view {args.output}/plan.csv "
          f"--robot {args.robot})")


def _report_command(args: argparse.Namespace) -> None:
    from .report import write_report

    index = write_report(args.output, quick=args.quick, full=args.full_studies, sections=args.section)
    print(f"wrote {index}")


#: What each sub-command runs.
COMMANDS: dict[str, Callable[[argparse.Namespace], None]] = {
    "presets": _presets_command, "info": _info_command, "draw": _draw_command, "rest": _rest_command,
    "equilibrium": _equilibrium_command, "stability": _stability_command, "workspace": _workspace_command,
    "study": _study_command, "optimize": _optimize_command, "simulate": _simulate_command,
    "identify": _identify_command, "export-mjcf": _export_mjcf_command, "report": _report_command,
    "view": _view_command, "plan": _plan_command,
}


def _terminated(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")


def _with_notes(message: str, error: BaseException) -> str:
    """The message and what the command added to the error (``add_note``: e.g. how many designs
    of a study are stored and how to resume)."""
    return "\n".join([message, *(f"xjoint: {note}" for note in getattr(error, "__notes__", []))])


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line ``argv`` (default ``sys.argv[1:]``; ``xjoint --help`` lists the
    commands, ``xjoint COMMAND --help`` their options) and returns the exit status: 0, 2 for
    bad input, whose message is printed on one line to stderr (``xjoint: error: ...``), 70 for
    an internal error, 130 when stopped by Ctrl-C or SIGTERM."""
    args = build_parser().parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    if in_main_thread:  # SIGTERM stops a command as Ctrl-C does: what is done is kept (a study's rows)
        previous = signal.signal(signal.SIGTERM, _terminated)
    try:
        COMMANDS[args.command](args)
    except KeyboardInterrupt as e:
        print(_with_notes("xjoint: interrupted", e), file=sys.stderr)
        return EXIT_INTERRUPTED
    except InternalError as e:  # a panic of the core: a bug, not the input
        print(_with_notes(f"xjoint: {e}", e), file=sys.stderr)
        return EXIT_INTERNAL
    except (XjointError, OSError) as e:  # bad input (scenario and identification errors too): named, no traceback
        print(_with_notes(f"xjoint: error: {e}", e), file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as e:  # noqa: BLE001 - a bug of the Python layers: one line, no traceback
        print(_with_notes(f"xjoint: internal error, please report: {type(e).__name__}: {e}", e), file=sys.stderr)
        return EXIT_INTERNAL
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)
        if "matplotlib.pyplot" in sys.modules:  # a figure left open by a command that failed half-way
            sys.modules["matplotlib.pyplot"].close("all")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

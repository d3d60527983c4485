"""A simulated run as an animation: a self-contained HTML player (no network at view time) that
draws the robot frame by frame (bars, springs, cables in their colours, the end effector, the
wall, the force on the end effector as an arrow, the user's hand) beside its time plots (end
effector, tensions, force) with a cursor, a play/pause button and a time slider; and
:func:`write_gif`, the same robot as an animated GIF (matplotlib).

``xjoint view RUN.csv --robot NAME`` writes the player of a CSV written by ``xjoint simulate``;
``xjoint view SCENARIO.toml`` runs the scenario and writes one player per run.

>>> import xjoint, xjoint.view  # doctest: +SKIP
>>> xjoint.view.write_player("run.html", robot, result, title="my run")  # doctest: +SKIP
"""

from __future__ import annotations

import html
import json
import os
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import PythonLayerError
from .plots.robot import _zigzag, cable_paths
from .robot import Robot

#: the frames of a player: about this many, evenly spread over the run
MAX_FRAMES = 200
#: the samples of each time plot
PLOT_SAMPLES = 1200


@dataclass(frozen=True)
class Track:
    """What a player shows of a run: time [s], joint angles [rad] (N x n), end effector [m]
    (N x 2), the reference of the controlled coordinates (N x k, may be empty) and their names,
    tensions [N] (N x m), the force on the end effector [N] (N x 2); where known (a run, not a
    CSV), whether a tension is saturated (N) and where and why the run stopped."""

    t: np.ndarray
    alpha: np.ndarray
    ee: np.ndarray
    q_d: np.ndarray
    outputs: str
    tensions: np.ndarray
    f_ext: np.ndarray
    saturated: np.ndarray | None = None
    stopped: tuple[float, str] | None = None

    @classmethod
    def of(cls, result: Any, outputs: str = "") -> Track:
        """From a :class:`xjoint.SimResult`."""
        q_d = np.asarray(result.q_d)
        keep = q_d.ndim == 2 and bool(outputs) and q_d.shape[1] == len(outputs)
        return cls(np.asarray(result.t), np.asarray(result.alpha), np.asarray(result.ee)[:, :2],
                   q_d if keep else np.zeros((len(result.t), 0)), outputs if keep else "", np.asarray(result.tensions),
                   np.asarray(result.f_ext), np.asarray(result.saturated, dtype=bool), result.stopped)

    @classmethod
    def read_csv(cls, path: str, robot: Robot, outputs: str = "") -> Track:
        """From a CSV of ``xjoint simulate`` (:meth:`xjoint.SimResult.to_csv`); ``outputs``: the
        controlled coordinates of its ``q_d`` columns (guessed from their number when left out)."""
        try:
            with open(path, encoding="utf-8") as f:
                names = f.readline().strip().split(",")
            with warnings.catch_warnings():  # an empty file is refused below, by name, not warned about
                warnings.simplefilter("ignore", UserWarning)
                table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        except (UnicodeDecodeError, ValueError) as e:
            raise PythonLayerError(f"{path}: not a CSV of numbers written by xjoint simulate ({e})") from None

        def cols(prefix: str, count: int | None = None) -> np.ndarray:
            idx = [i for i, n in enumerate(names) if n.startswith(prefix) and n[len(prefix):].isdigit()]
            return table[:, idx[:count] if count else idx]

        missing = [n for n in ("t", "x", "y", "f_ext_x", "f_ext_y") if n not in names]
        if missing:
            raise PythonLayerError(f"{path}: not a run of xjoint simulate (no column {missing[0]!r})")
        if len(table) == 0 or table.shape[1] != len(names):
            raise PythonLayerError(f"{path}: {len(table)} rows of {table.shape[1]} values under {len(names)} column names")
        alpha = cols("alpha", robot.n_joints)
        if alpha.shape[1] != robot.n_joints:
            raise PythonLayerError(f"{path}: {alpha.shape[1]} joint-angle columns, the robot {robot.name} has {robot.n_joints}")
        q_d = cols("q_d")
        if not outputs:
            outputs = {1: "x", 2: "xy", 3: "xyg"}.get(q_d.shape[1], "")
        elif len(outputs) != q_d.shape[1]:
            raise PythonLayerError(f"outputs: {outputs!r} names {len(outputs)} coordinates, the run {path} has "
                                   f"{q_d.shape[1]} reference column(s) q_d", field="outputs")
        t = table[:, names.index("t")]
        ee = table[:, [names.index("x"), names.index("y")]]
        f_ext = table[:, [names.index("f_ext_x"), names.index("f_ext_y")]]
        return cls(t, alpha, ee, q_d if outputs else np.zeros((len(t), 0)), outputs, cols("f", robot.n_cables), f_ext)


#: the significant digits of the time plots' values (5: a part in 10^4 of the plot's range at least
#: where the curve spans a tenth of its scale; the plots are 200 px high)
PLOT_DIGITS = 5


def frame_rows(track: Track, max_frames: int, key: int) -> np.ndarray:
    """The log rows a player shows: ``max_frames`` (or every row of a shorter run) evenly spread
    over the run, and the moment that matters (``key``, a row of :func:`key_moment`) among them."""
    even = np.linspace(0, len(track.t) - 1, min(max_frames, len(track.t))).round().astype(int)
    return np.unique(np.append(even, key))


def _spring_shape() -> list[list[float]]:
    """A spring's zigzag (:func:`xjoint.plots.robot._zigzag`) from (0, 0) to (1, 0): each point
    as (share of the spring's length, offset across it [m]), which the page maps onto the springs
    of every frame (from a bar tip A, B to the tip C, D above it) instead of carrying their points."""
    return [[float(u), float(v)] for u, v in _zigzag(np.zeros(2), np.array([1.0, 0.0]))]


def _frames(robot: Robot, track: Track, rows: np.ndarray,
            stops: list[tuple[int, float, float]] | None = None) -> list[dict[str, Any]]:
    frames = []
    for i in rows:
        a = track.alpha[i]
        pts = robot.joint_points(a)
        bars = [[[round(float(v), 4) for v in p] for p in joint] for joint in pts]
        cables = [[[round(float(v), 4) for v in q] for q in path] for path in cable_paths(robot, a)]
        top = (np.asarray(pts[-1][2]) + np.asarray(pts[-1][3])) / 2
        ee = robot.end_effector(a)[:2]
        held = [j for j, lo, hi in (stops or []) if a[j] >= hi - 1e-3 or a[j] <= lo + 1e-3]
        frames.append({"bars": bars, "cables": cables, "top": [float(top[0]), float(top[1])],
                       "ee": [float(ee[0]), float(ee[1])], "f": [float(track.f_ext[i, 0]), float(track.f_ext[i, 1])],
                       "held": [[float(v) for v in (np.asarray(pts[j][2]) + np.asarray(pts[j][3])) / 2] for j in held]})
    return frames


def _series(track: Track, robot: Robot, hand: np.ndarray | None = None) -> list[dict[str, Any]]:
    """The time plots: end-effector coordinates with their references (or the hand's anchor),
    tensions, force, at the rows of :func:`_plot_rows`."""
    idx = _plot_rows(track)

    def line(v: np.ndarray, label: str, colour: str, dash: bool = False) -> dict[str, Any]:
        return {"label": label, "colour": colour, "dash": dash, "y": [float(f"{x:.{PLOT_DIGITS}g}") for x in v[idx]]}

    coords = []
    for k, c in enumerate("xy"):
        lines = [line(track.ee[:, k], c, "#1f77b4")]
        if c in track.outputs:
            lines.append(line(track.q_d[:, track.outputs.index(c)], f"{c}_d", "#ff7f0e", dash=True))
        if hand is not None:
            lines.append(line(hand[:, k], f"hand {c}", "#2ca02c", dash=True))
        coords.append(lines)
    tens = [line(track.tensions[:, j], c.name, c.color) for j, c in enumerate(robot.cables)]
    force = [line(track.f_ext[:, 0], "f_x", "#1f77b4"), line(track.f_ext[:, 1], "f_y", "#ff7f0e")]
    return [{"title": "x of the end effector [m]", "lines": coords[0]},
            {"title": "y of the end effector [m]", "lines": coords[1]},
            {"title": "tensions [N]", "lines": tens}, {"title": "force on the end effector [N]", "lines": force}]


def _plot_rows(track: Track) -> np.ndarray:
    """The log rows of the time plots: :data:`PLOT_SAMPLES` evenly spread (their times, one list for
    the four plots, are the page's ``plot_t``)."""
    return np.unique(np.linspace(0, len(track.t) - 1, min(PLOT_SAMPLES, len(track.t))).round().astype(int))


_SCRIPT = r"""
(function () {
  const D = JSON.parse(document.getElementById('xjoint-data').textContent);
  const robot = document.getElementById('robot'), plots = document.getElementById('plots');
  const slider = document.getElementById('slider'), button = document.getElementById('play');
  const label = document.getElementById('time');
  const b = D.bounds, W = robot.width, H = robot.height;
  const s = Math.min(W / (b[2] - b[0]), H / (b[3] - b[1]));
  const ox = (W - s * (b[2] - b[0])) / 2, oy = (H - s * (b[3] - b[1])) / 2;
  const X = (x) => ox + s * (x - b[0]), Y = (y) => H - oy - s * (y - b[1]);
  function poly(ctx, pts, colour, width, dash) {
    ctx.beginPath(); ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.setLineDash(dash || []);
    pts.forEach((p, i) => i ? ctx.lineTo(X(p[0]), Y(p[1])) : ctx.moveTo(X(p[0]), Y(p[1]))); ctx.stroke();
    ctx.setLineDash([]);
  }
  function springs(k) {
    // each spring from a bar tip (A, B) to the tip above it (C, D): D.spring, the zigzag of xjoint's
    // drawings from (0, 0) to (1, 0), mapped onto it: a point p + u d + v n (d = q - p, n its unit normal)
    const out = [];
    D.frames[k].bars.forEach((j) => [[j[0], j[2]], [j[1], j[3]]].forEach(([p, q]) => {
      const dx = q[0] - p[0], dy = q[1] - p[1], l = Math.hypot(dx, dy), nx = -dy / l, ny = dx / l;
      out.push(D.spring.map(([u, v]) => [p[0] + u * dx + v * nx, p[1] + u * dy + v * ny]));
    }));
    return out;
  }
  function drawRobot(k) {
    const f = D.frames[k], c = robot.getContext('2d');
    c.clearRect(0, 0, W, H); c.fillStyle = '#ffffff'; c.fillRect(0, 0, W, H);
    if (D.wall !== null) { poly(c, [[D.wall, b[1]], [D.wall, b[3]]], '#888888', 6); }
    if (D.hand) { const h = D.hand[k]; c.fillStyle = '#2ca02c'; c.beginPath(); c.arc(X(h[0]), Y(h[1]), 5, 0, 7); c.fill();
      poly(c, [h, f.ee], '#2ca02c', 1, [4, 3]); }
    springs(k).forEach((p) => poly(c, p, '#b8860b', 1));
    f.bars.forEach((j) => { poly(c, [j[0], j[3]], '#777777', 3); poly(c, [j[1], j[2]], '#777777', 3);
      poly(c, [j[0], j[1]], '#222222', 5); poly(c, [j[2], j[3]], '#222222', 5); });
    f.cables.forEach((p, i) => poly(c, p, D.colours[i], 2));
    poly(c, [f.top, f.ee], '#222222', 3);
    c.fillStyle = 'crimson'; c.beginPath(); c.arc(X(f.ee[0]), Y(f.ee[1]), 6, 0, 7); c.fill();
    const fn = Math.hypot(f.f[0], f.f[1]);
    if (fn > 1e-6) {
      // length in pixels proportional to the force, at least 30 px: a small force stays readable
      const x0 = X(f.ee[0]), y0 = Y(f.ee[1]), ux = f.f[0] / fn, uy = -f.f[1] / fn;
      const len = Math.max(30, s * D.fscale * fn), x1 = x0 + len * ux, y1 = y0 + len * uy;
      [['#ffffff', 8], ['#d62728', 4]].forEach(([col, w]) => { c.beginPath(); c.strokeStyle = col; c.lineWidth = w;
        c.moveTo(x0, y0); c.lineTo(x1 - 8 * ux, y1 - 8 * uy); c.stroke(); });
      const a = Math.atan2(uy, ux);
      c.beginPath(); c.fillStyle = '#d62728'; c.strokeStyle = '#ffffff'; c.lineWidth = 2; c.moveTo(x1, y1);
      c.lineTo(x1 - 16 * Math.cos(a - 0.45), y1 - 16 * Math.sin(a - 0.45));
      c.lineTo(x1 - 16 * Math.cos(a + 0.45), y1 - 16 * Math.sin(a + 0.45)); c.closePath(); c.stroke(); c.fill();
      c.font = 'bold 15px sans-serif'; c.lineWidth = 4; c.strokeStyle = '#ffffff';
      c.strokeText(fn.toFixed(1) + ' N', x1 + 8, y1 + 5);
      c.fillStyle = '#d62728'; c.fillText(fn.toFixed(1) + ' N', x1 + 8, y1 + 5);
    }
    f.held.forEach((p) => { c.fillStyle = '#ff7f0e'; c.fillRect(X(p[0]) - 7, Y(p[1]) - 7, 14, 14);
      c.fillText('obstacle', X(p[0]) + 10, Y(p[1]) + 4); });
    c.fillStyle = '#000'; c.font = '13px sans-serif'; c.fillText('t = ' + D.t[k].toFixed(2) + ' s', 10, 18);
    robot.dataset.ee = X(f.ee[0]).toFixed(1) + ',' + Y(f.ee[1]).toFixed(1);
  }
  function drawPlots(k) {
    const c = plots.getContext('2d'), PW = plots.width, PH = plots.height, n = D.series.length, h = PH / n;
    c.clearRect(0, 0, PW, PH); c.fillStyle = '#ffffff'; c.fillRect(0, 0, PW, PH);
    D.series.forEach((p, r) => {
      const top = r * h + 18, bottom = (r + 1) * h - 22, left = 60, right = PW - 10;
      let lo = Infinity, hi = -Infinity;
      p.lines.forEach((l) => l.y.forEach((v) => { lo = Math.min(lo, v); hi = Math.max(hi, v); }));
      if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
      const T = D.plot_t, t0 = T[0], t1 = T[T.length - 1] || 1;
      const PX = (t) => left + (right - left) * (t - t0) / (t1 - t0 || 1);
      const PY = (v) => bottom - (bottom - top) * (v - lo) / (hi - lo);
      c.strokeStyle = '#999'; c.lineWidth = 1; c.strokeRect(left, top, right - left, bottom - top);
      c.fillStyle = '#000'; c.font = '12px sans-serif'; c.fillText(p.title, left, top - 5);
      c.fillText(hi.toPrecision(3), 2, top + 10); c.fillText(lo.toPrecision(3), 2, bottom);
      c.fillText(t0.toFixed(1) + ' s', left, bottom + 14); c.fillText(t1.toFixed(1) + ' s', right - 40, bottom + 14);
      p.lines.forEach((l, i) => {
        c.beginPath(); c.strokeStyle = l.colour; c.lineWidth = 1.5; c.setLineDash(l.dash ? [5, 4] : []);
        l.y.forEach((v, j) => j ? c.lineTo(PX(T[j]), PY(v)) : c.moveTo(PX(T[j]), PY(v))); c.stroke();
        c.setLineDash([]); c.fillStyle = l.colour; c.fillText(l.label, right - 70 - 0 * i, top + 14 + 13 * i);
      });
      c.strokeStyle = '#000'; c.lineWidth = 1; c.beginPath(); c.moveTo(PX(D.t[k]), top); c.lineTo(PX(D.t[k]), bottom); c.stroke();
    });
  }
  function show(k) { slider.value = k; label.textContent = D.t[k].toFixed(2) + ' s'; drawRobot(k); drawPlots(k); }
  let timer = null;
  function play() {
    if (timer) { clearInterval(timer); timer = null; button.textContent = 'play'; return; }
    button.textContent = 'pause';
    timer = setInterval(() => { let k = +slider.value + 1; if (k >= D.frames.length) { k = 0; } show(k); }, 1000 * D.dt);
  }
  slider.max = D.frames.length - 1;
  slider.addEventListener('input', () => show(+slider.value));
  button.addEventListener('click', play);
  window.xjointPlayer = { show: show, frames: D.frames.length, start: D.start, springs: springs };
  show(D.start);
})();
"""


def player_html(robot: Robot, track: Track, *, title: str, wall: float | None = None, hand: np.ndarray | None = None,
                max_frames: int = MAX_FRAMES, stops: list[tuple[int, float, float]] | None = None) -> str:
    """The player's page: its data (frames of the robot, time plots) inline as JSON, drawn by a
    small inline script on two canvases; ``wall``: the wall's x [m]; ``hand``: the hand's anchor
    (N x 2) [m]; ``stops``: (joint, lower, upper [rad]) of the joint stops (an obstacle), a joint
    held by one is marked."""
    key, what = key_moment(track)
    idx = frame_rows(track, max_frames, key)
    frames = _frames(robot, track, idx, stops)
    pts = np.array([p for f in frames for j in f["bars"] for p in j] + [f["ee"] for f in frames])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    if wall is not None:
        lo[0], hi[0] = min(lo[0], wall), max(hi[0], wall)
    span = float(max(hi - lo))
    pad = 0.12 * span
    fmax = float(np.abs(track.f_ext).max()) if track.f_ext.size else 0.0
    dt = float((track.t[idx[-1]] - track.t[idx[0]]) / max(len(idx) - 1, 1))
    plot_t = [round(float(x), 5) for x in track.t[_plot_rows(track)]]
    data = {
        "t": [float(track.t[i]) for i in idx], "frames": frames, "colours": [c.color for c in robot.cables],
        "bounds": [float(lo[0] - pad), float(lo[1] - pad), float(hi[0] + pad), float(hi[1] + pad)],
        "wall": wall, "fscale": 0.2 * span / fmax if fmax > 0 else 0.0,
        "hand": None if hand is None else [[float(v) for v in hand[i]] for i in idx],
        "dt": dt, "series": _series(track, robot, hand), "plot_t": plot_t,
        "start": int(np.searchsorted(idx, key)), "spring": _spring_shape(),
    }
    try:  # JSON has no NaN: a value the run does not have is refused here, never written
        payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    except ValueError:
        raise PythonLayerError(f"{title}: the run has values that are not finite (NaN or infinite): no player is "
                               "written for it") from None
    return (
        "<!doctype html><html><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>body{{font-family:sans-serif;margin:12px}}"
        "#wrap{display:flex;gap:12px;flex-wrap:wrap}canvas{border:1px solid #ccc}#controls{margin:8px 0}"
        "#slider{width:640px;vertical-align:middle}</style></head><body>"
        f"<h2>{html.escape(title)}</h2><div id='controls'><button id='play'>play</button> "
        "<input id='slider' type='range' min='0' value='0' step='1'> <span id='time'></span></div>"
        "<div id='wrap'><canvas id='robot' width='520' height='560'></canvas>"
        "<canvas id='plots' width='560' height='640'></canvas></div>"
        f"<p>The player opens at the moment that matters: {html.escape(what)} (t = {track.t[key]:.2f} s). "
        + (f"{len(frames)} frames of the robot, one every {dt:.3g} s of the run ({1.0 / dt:.3g} frames per second, "
           "played in real time), that moment among them; " if dt > 0 else "One frame; ")
        + f"the time plots have {len(plot_t)} samples.</p>"
        "<p>Bars (black), diagonal bars (grey), springs (gold), cables in their colours, the end effector (red dot), "
        "the force on it (red arrow), the wall (grey), the user's hand (green) and a joint held by an obstacle "
        "(orange) where there are. Written by "
        "<code>xjoint view</code>; no network needed.</p>"
        f"<script type='application/json' id='xjoint-data'>{payload}</script><script>{_SCRIPT}</script>"
        "</body></html>")


def write_player(path: str, robot: Robot, result: Any, *, title: str, outputs: str = "", wall: float | None = None,
                 hand: Any = None, max_frames: int = MAX_FRAMES, stops: Any = None) -> str:
    """Writes the player of a :class:`xjoint.SimResult` (or a :class:`Track`) to ``path``;
    ``hand``: a :class:`xjoint.sim.Hand` (its anchor is drawn); ``stops``: the plant's
    :class:`xjoint.sim.JointStop` list. Returns ``path``."""
    track = result if isinstance(result, Track) else Track.of(result, outputs)
    anchor = None if hand is None else np.asarray(hand.path(track.t)[0])[:, :2]
    limits = [(int(st.joint), float(st.lower), float(st.upper)) for st in (stops or [])]
    with open(path, "w", encoding="utf-8") as f:
        f.write(player_html(robot, track, title=title, wall=wall, hand=anchor, max_frames=max_frames, stops=limits))
    return path


def write_run_players(folder: str, name: str, runs: list[Any]) -> list[tuple[str, str]]:
    """One player per run of a scenario (``anim-NAME-K.html`` in ``folder``); (file, label) each."""
    out = []
    for k, run in enumerate(runs):
        wall = run.settings.get("wall")
        k_d = getattr(run.controller, "k_d", None)
        cobot = k_d is not None and bool(np.all(np.asarray(k_d) == 0.0))  # no reference to show
        file = f"anim-{name}-{k}.html"
        write_player(os.path.join(folder, file), run.robot, run.result,
                     title=name if run.label == name else f"{name}: {run.label}",
                     outputs="" if cobot else getattr(run.controller, "outputs", ""),
                     wall=None if wall is None else wall.position,
                     hand=run.settings.get("hand"), stops=getattr(run.settings.get("plant"), "joint_stops", None))
        out.append((file, run.label))
    return out


def key_moment(result: Any, outputs: str = "") -> tuple[int, str]:
    """The moment of a run that matters, as (log row, what happens): the first contact (a wall
    or a user's force), else the first saturation of a tension (a divergence), else where the run
    stopped, else the largest tracking error of the controlled coordinates ``outputs`` (of a
    :class:`xjoint.SimResult`; a :class:`Track` has its own), else the end."""
    track = result if isinstance(result, Track) else Track.of(result, outputs)
    n = len(track.t)
    if n == 0:
        raise PythonLayerError("result: the run has no rows")
    contact = np.hypot(track.f_ext[:, 0], track.f_ext[:, 1]) > 1e-9
    if contact.any():
        return int(np.argmax(contact)), "the first contact"
    saturated, stopped = track.saturated, track.stopped
    if saturated is not None and saturated.any():
        return int(np.argmax(saturated)), "the first saturation of a tension (the divergence)"
    if stopped is not None:
        return int(np.argmin(np.abs(track.t - stopped[0]))), f"where the run stopped ({stopped[1][:80]})"
    if track.q_d.size and track.outputs and track.q_d.shape[1] == len(track.outputs):
        cols = ["xyg".index(c) for c in track.outputs]
        err = np.abs(track.ee[:, cols] - track.q_d).max(axis=1)
        if np.isfinite(err).any() and err.max() > 0.0:
            return int(np.nanargmax(err)), "the largest tracking error"
    return n - 1, "the end of the run"


def _draw_frame(ax: Any, robot: Robot, track: Track, i: int, *, title: str, wall: float | None,
                bounds: tuple[np.ndarray, np.ndarray], fmax: float) -> None:
    """The robot at log row ``i`` on ``ax``: the drawing of :func:`xjoint.plots.robot_figure`
    without its key, the wall, and the force on the end effector as a red arrow (at least a tenth
    of the view long) with its value."""
    from .plots import robot_figure

    lo, hi = bounds
    robot_figure(robot, track.alpha[i], ax=ax, title=f"{title}\nt = {track.t[i]:.2f} s")
    if wall is not None:
        ax.axvline(wall, color="0.4", lw=4, alpha=0.6)
    f = track.f_ext[i]
    fn = float(np.hypot(*f))
    if fn > 1e-6:
        e = track.ee[i]
        span = float(max(hi - lo))
        length = max(0.1 * span, 0.2 * span * fn / fmax)
        tip = (e[0] + length * f[0] / fn, e[1] + length * f[1] / fn)
        ax.annotate("", tip, (e[0], e[1]), arrowprops={"arrowstyle": "-|>,head_width=0.35,head_length=0.7",
                                                       "color": "#d62728", "lw": 2.5}, zorder=8)
        ax.annotate(f"{fn:.1f} N", tip, textcoords="offset points", xytext=(5, 3), color="#d62728", fontsize=10,
                    fontweight="bold", zorder=8)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    legend = ax.get_legend()
    if legend is not None:
        legend.remove()


def _view_bounds(robot: Robot, track: Track, idx: np.ndarray, wall: float | None) -> tuple[np.ndarray, np.ndarray]:
    pts = np.array([p for i in idx for j in robot.joint_points(track.alpha[i]) for p in j])
    lo, hi = pts.min(axis=0) - 0.05, pts.max(axis=0) + 0.05
    if wall is not None:
        lo[0], hi[0] = min(lo[0], wall - 0.02), max(hi[0], wall + 0.02)
    return lo, hi


def write_still(path: str, robot: Robot, result: Any, *, title: str = "", outputs: str = "",
                wall: float | None = None, dpi: int = 90) -> tuple[str, float, str]:
    """A PNG of the robot at the run's :func:`key_moment` (the wall and the force arrow drawn):
    the still beside a player. Returns (``path``, the moment's time [s], what happens then)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    track = result if isinstance(result, Track) else Track.of(result, outputs)
    key, what = key_moment(track)
    idx = np.unique(np.linspace(0, len(track.t) - 1, min(80, len(track.t))).round().astype(int))
    fig, ax = plt.subplots(figsize=(4.2, 4.6))
    _draw_frame(ax, robot, track, key, title=f"{title}: {what}" if title else what, wall=wall,
                bounds=_view_bounds(robot, track, idx, wall), fmax=float(np.abs(track.f_ext).max()) or 1.0)
    ax.title.set_fontsize(9)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path, float(track.t[key]), what


def write_gif(path: str, robot: Robot, result: Any, *, title: str = "", frames: int = 60, fps: int = 12,
              wall: float | None = None) -> str:
    """The robot of a run as an animated GIF (matplotlib's Pillow writer): ``frames`` poses evenly
    spread over the run, the wall and the force arrow drawn. Returns ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    track = result if isinstance(result, Track) else Track.of(result)
    idx = np.unique(np.linspace(0, len(track.t) - 1, min(frames, len(track.t))).round().astype(int))
    bounds = _view_bounds(robot, track, idx, wall)
    fig, ax = plt.subplots(figsize=(4.5, 5.0))
    fmax = float(np.abs(track.f_ext).max()) or 1.0

    def update(k: int) -> list[Any]:
        ax.clear()
        _draw_frame(ax, robot, track, int(idx[k]), title=title, wall=wall, bounds=bounds, fmax=fmax)
        return []

    anim = FuncAnimation(fig, update, frames=len(idx))
    anim.save(path, writer=PillowWriter(fps=fps), dpi=70)
    plt.close(fig)
    return path


__all__ = ["Track", "player_html", "write_player", "write_run_players", "write_gif", "write_still", "key_moment",
           "MAX_FRAMES"]

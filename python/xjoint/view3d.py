"""A run of a spatial robot (:class:`xjoint.SpatialRun`) as a 3D animation: a self-contained HTML
player (no network at view time, so a report page works offline from disk) in which three.js
draws the robot frame by frame and the user turns the camera with the mouse (OrbitControls:
drag to turn, wheel to zoom, right-drag to pan).

It draws, from the run's link frames (:meth:`xjoint.SpatialRobot.link_frames`): the short bars
of every X-joint (black), its two crossed long bars (grey), the springs on its sides (gold,
where the robot has them), the cables in their colours, the end effector (red ball) on its
mount from the last link's centre, the end effector's trail (the whole path faint, the part
travelled so far red), the ground grid normal to gravity with the base's turntable on it, the
gravity axis (a purple arrow) and the base frame's axes (x red, y green, z blue). A tendon
around the axis is drawn through its guides, link by link (exact: it runs straight from guide
to guide); a side-routed cable through the bar tips of its route in each joint's plane, as
straight segments (its wrap on the pulleys is not drawn, as in the planar player). A time
slider, play/pause and a button that puts the camera back go with it.

three.js (with its OrbitControls) is vendored at build time (``make vendor``: the versions of
``web/package-lock.json``, bundled into one script that the wheel carries in
``xjoint/_vendor/``) and inlined into every page.

>>> import xjoint, xjoint.view3d  # doctest: +SKIP
>>> xjoint.view3d.write_spatial_player("run.html", robot, run, title="pick and place")  # doctest: +SKIP
"""

from __future__ import annotations

import html
import json
import os
import re
from typing import Any

import numpy as np

from .errors import PythonLayerError
from .spatial import SpatialRobot, SpatialRun

#: the frames of a player: about this many, evenly spread over the run
MAX_FRAMES = 200
#: the samples of the end effector's trail
TRAIL_SAMPLES = 600
#: the bundle's file name, in the package's ``_vendor/`` (a wheel) or the checkout's ``target/web/``
SCRIPT_NAME = "xjoint-three.js"

_HERE = os.path.dirname(os.path.abspath(__file__))
_PACKAGED = os.path.join(_HERE, "_vendor", SCRIPT_NAME)
_CHECKOUT = os.path.join(_HERE, "..", "..", "target", "web", SCRIPT_NAME)


class PlayerScriptMissing(FileNotFoundError):
    """The 3D player's three.js bundle is neither in the installed package nor in the checkout."""


def three_script() -> str:
    """The text of the vendored three.js bundle (a classic script defining ``XJOINT_THREE``):
    the wheel's copy, else the checkout's (``make vendor`` writes it)."""
    for path in (_PACKAGED, _CHECKOUT):
        if os.path.isfile(path):
            with open(path, encoding="utf-8") as f:
                text = f.read()
            if re.search(r"</script|<!--", text, re.IGNORECASE):
                # the page inlines the script: either would end or garble the <script> element
                raise RuntimeError(f"{path}: the bundle holds '</script' or '<!--' and cannot be inlined")
            return text
    raise PlayerScriptMissing(
        f"the 3D player's three.js bundle is missing: not in the package ({_PACKAGED}) nor in the checkout "
        f"({os.path.normpath(_CHECKOUT)}); in a checkout, `make vendor` builds it (the wheel carries it)")


def _quaternion(rotation: np.ndarray) -> np.ndarray:
    """(x, y, z, w) of rotation matrices (..., 3, 3), as three.js's Quaternion takes them."""
    from scipy.spatial.transform import Rotation

    return np.asarray(Rotation.from_matrix(rotation.reshape(-1, 3, 3)).as_quat())


class _Points:
    """Points fixed in the links' frames, each named once: (link, x, y, z in the link's frame)."""

    def __init__(self) -> None:
        self.rows: list[list[float]] = []

    def add(self, link: int, local: np.ndarray) -> int:
        self.rows.append([link, *(round(float(v), 6) for v in local)])
        return len(self.rows) - 1


def _in_plane(phi: float) -> np.ndarray:
    """The x axis of a joint's plane in its link's frame: R_y(phi) x (docs/spatial.rst)."""
    return np.array([np.cos(phi), 0.0, -np.sin(phi)])


def _geometry(robot: SpatialRobot) -> dict[str, Any]:
    """What is drawn, as points fixed in the link frames and the pieces between them: the bars,
    springs and cables of every joint (docs/spatial.rst: joint j's base bar lies along its
    plane's x axis in link j, its top bar along the same axis in link j + 1)."""
    from matplotlib.colors import to_hex

    p = robot.parameters()
    b = p.planar.short_length
    planes = p.joint_planes
    pts = _Points()
    corners = []  # per joint: base left, base right, top left, top right (as the planar robot's joint points)
    for j, phi in enumerate(planes):
        e = _in_plane(phi)
        corners.append([pts.add(j, -b / 2 * e), pts.add(j, b / 2 * e), pts.add(j + 1, -b / 2 * e), pts.add(j + 1, b / 2 * e)])
    bars = [[a, c] for joint in corners for a, c in ((joint[0], joint[1]), (joint[2], joint[3]))]
    diagonals = [[a, c] for joint in corners for a, c in ((joint[0], joint[3]), (joint[1], joint[2]))]
    springs = []
    for j, joint in enumerate(corners):
        if p.planar.k_left[j] > 0:
            springs.append([joint[0], joint[2]])
        if p.planar.k_right[j] > 0:
            springs.append([joint[1], joint[3]])
    cables = []
    rank = {"left": 0, "right": 0}
    for cable, tendon in zip(robot.cables, p.tendons):
        crossed = [j for j, word in enumerate(cable.route) if word != "none"]
        chain: list[int] = []
        if tendon is not None:  # through its guide on every link it passes
            guide = tendon.radius * np.array([np.cos(tendon.angle), 0.0, -np.sin(tendon.angle)])
            last = crossed[-1] + 1 if crossed else 0
            chain = [pts.add(k, guide) for k in range(last + 1)]
        else:  # side-routed: the bar tips of its route, shifted outwards so that cables do not overlap
            rank[cable.side] = rank.get(cable.side, 0) + 1
            tip = b / 2 + 0.003 * rank[cable.side]
            for j, word in enumerate(cable.route):
                ends = {"left": (-tip, -tip), "right": (tip, tip), "diagonal-right": (tip, -tip),
                        "diagonal-left": (-tip, tip)}.get(word)
                if ends is None:
                    break
                e = _in_plane(planes[j])
                if not chain:  # it comes up from its motor, below the base bar
                    chain.append(pts.add(0, ends[0] * e - np.array([0.0, 0.03, 0.0])))
                chain += [pts.add(j, ends[0] * e), pts.add(j + 1, ends[1] * e)]
        cables.append({"name": cable.name, "colour": to_hex(cable.color), "points": chain})
    top = pts.add(len(planes), np.zeros(3))
    return {"points": pts.rows, "bars": bars, "diagonals": diagonals, "springs": springs, "cables": cables, "top": top}


def _spread(count: int, samples: int) -> np.ndarray:
    """About ``samples`` indices evenly spread over ``count`` rows, first and last included."""
    return np.unique(np.linspace(0, count - 1, min(samples, count)).round().astype(int))


def player_data(robot: SpatialRobot, run: SpatialRun, *, frames: int = MAX_FRAMES) -> dict[str, Any]:
    """The player's data (what the page's JSON holds): the geometry in the link frames, per frame
    the links' poses (quaternion x, y, z, w and origin [m], flattened) and the end effector, the
    trail, the scene's size, up direction and gravity."""
    if frames < 2:
        raise PythonLayerError(f"frames: a player needs at least 2, got {frames}")
    q = np.asarray(run.q, dtype=float)
    if q.ndim != 2 or q.shape[1] != robot.n_dof:
        raise PythonLayerError(f"run.q: expected (N, {robot.n_dof}) for the robot {robot.name}, got {q.shape}")
    if len(q) < 2:
        raise PythonLayerError(f"run: a player needs at least 2 rows, got {len(q)}")
    idx = _spread(len(q), frames)
    poses = np.array([robot.link_frames(q[i]) for i in idx])  # (F, links, 4, 4)
    quats = _quaternion(poses[:, :, :3, :3]).reshape(len(idx), -1, 4)
    origins = poses[:, :, :3, 3]
    per_frame = np.concatenate([quats.round(5), origins.round(5)], axis=2).reshape(len(idx), -1)
    ee = np.asarray(run.ee, dtype=float)
    trail_idx = _spread(len(ee), TRAIL_SAMPLES)
    t = np.asarray(run.t, dtype=float)
    b = robot.parameters().planar.short_length
    every = np.vstack([origins.reshape(-1, 3), ee])
    lo, hi = every.min(axis=0) - b, every.max(axis=0) + b
    gravity = robot.parameters().gravity
    g = float(np.linalg.norm(gravity))
    up = -gravity / g if g > 0 else np.array([0.0, 1.0, 0.0])
    base = robot.parameters().base
    return {
        "t": [round(float(t[i]), 4) for i in idx],
        "dt": float((t[idx[-1]] - t[idx[0]]) / (len(idx) - 1)),
        "links": int(poses.shape[1]),
        "frames": per_frame.tolist(),
        "ee": ee[idx].round(5).tolist(),
        "trail": ee[trail_idx].round(5).ravel().tolist(),
        # per frame, the trail's samples up to its time
        "trail_upto": np.searchsorted(trail_idx, idx, side="right").tolist(),
        "centre": ((lo + hi) / 2).round(4).tolist(), "span": round(float(max(hi - lo)), 4),
        "up": up.round(6).tolist(), "gravity": None if g == 0 else (gravity / g).round(6).tolist(),
        "base_axis": None if base is None else np.asarray(base.axis, dtype=float).round(6).tolist(),
        "bar": b, **_geometry(robot),
    }


_SCRIPT = r"""
(function () {
  const T = XJOINT_THREE, D = JSON.parse(document.getElementById('xjoint-data').textContent);
  const canvas = document.getElementById('view'), slider = document.getElementById('slider');
  const button = document.getElementById('play'), label = document.getElementById('time');
  const renderer = new T.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(canvas.width, canvas.height, false);
  const scene = new T.Scene();
  scene.background = new T.Color('#ffffff');
  scene.add(new T.AmbientLight(0xffffff, 1.2));
  const up = new T.Vector3().fromArray(D.up), centre = new T.Vector3().fromArray(D.centre), span = D.span;
  const sun = new T.DirectionalLight(0xffffff, 2.0);
  sun.position.copy(centre).addScaledVector(up, 2 * span).add(new T.Vector3(span, 0, span));
  scene.add(sun);
  // the ground: a grid normal to gravity through the base, the base's turntable on it
  const grid = new T.GridHelper(2 * span, 20, 0x999999, 0xdddddd);
  grid.quaternion.setFromUnitVectors(new T.Vector3(0, 1, 0), up);
  scene.add(grid);
  const yAxis = new T.Vector3(0, 1, 0);
  if (D.base_axis) {
    const axis = new T.Vector3().fromArray(D.base_axis);
    const disc = new T.Mesh(new T.CylinderGeometry(0.7 * D.bar, 0.7 * D.bar, 0.12 * D.bar, 32),
                            new T.MeshLambertMaterial({ color: 0xbbbbbb }));
    disc.quaternion.setFromUnitVectors(yAxis, axis);
    disc.position.copy(axis).multiplyScalar(-0.07 * D.bar);
    scene.add(disc);
  }
  scene.add(new T.AxesHelper(0.25 * span));
  if (D.gravity) {
    const g = new T.Vector3().fromArray(D.gravity), side = new T.Vector3(1, 0, 0).projectOnPlane(up).normalize();
    const origin = centre.clone().addScaledVector(up, 0.3 * span).addScaledVector(side, -0.6 * span);
    scene.add(new T.ArrowHelper(g, origin, 0.3 * span, 0x9467bd, 0.06 * span, 0.03 * span));
  }
  // the robot: rods between points fixed in the link frames, placed at every frame
  const rods = [];
  function rod(i, j, radius, colour) {
    const mesh = new T.Mesh(new T.CylinderGeometry(radius, radius, 1, 10), new T.MeshLambertMaterial({ color: colour }));
    scene.add(mesh);
    rods.push([mesh, i, j]);
  }
  const r = D.bar;
  D.bars.forEach(([i, j]) => rod(i, j, 0.05 * r, 0x222222));
  D.diagonals.forEach(([i, j]) => rod(i, j, 0.035 * r, 0x888888));
  D.springs.forEach(([i, j]) => rod(i, j, 0.018 * r, 0xb8860b));
  D.cables.forEach((c) => c.points.slice(1).forEach((p, k) => rod(c.points[k], p, 0.014 * r, c.colour)));
  const ee = new T.Mesh(new T.SphereGeometry(0.11 * r, 20, 14), new T.MeshLambertMaterial({ color: 0xdc143c }));
  scene.add(ee);
  const mount = new T.Mesh(new T.CylinderGeometry(0.04 * r, 0.04 * r, 1, 10), new T.MeshLambertMaterial({ color: 0x222222 }));
  scene.add(mount);
  // the end effector's trail: all of it faint, the part travelled red
  function line(colour) {
    const geometry = new T.BufferGeometry();
    geometry.setAttribute('position', new T.Float32BufferAttribute(D.trail, 3));
    const l = new T.Line(geometry, new T.LineBasicMaterial({ color: colour }));
    scene.add(l);
    return l;
  }
  line(0xf4b6c2);
  const travelled = line(0xdc143c);
  const camera = new T.PerspectiveCamera(40, canvas.width / canvas.height, span / 100, span * 50);
  camera.up.copy(up);
  const side = new T.Vector3(0.9, 0, 1.6).projectOnPlane(up).normalize();
  camera.position.copy(centre).addScaledVector(side, 1.3 * span).addScaledVector(up, 0.45 * span);
  const controls = new T.OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();
  controls.saveState();
  const world = D.points.map(() => new T.Vector3()), pose = Array.from({ length: D.links }, () => new T.Matrix4());
  const q = new T.Quaternion(), o = new T.Vector3(), one = new T.Vector3(1, 1, 1), d = new T.Vector3();
  function place(mesh, a, b) {
    d.subVectors(b, a);
    const length = Math.max(d.length(), 1e-9);
    mesh.position.addVectors(a, b).multiplyScalar(0.5);
    mesh.quaternion.setFromUnitVectors(yAxis, d.divideScalar(length));
    mesh.scale.set(1, length, 1);
  }
  function render() { renderer.render(scene, camera); }
  let current = 0;
  function show(k) {
    current = k;
    const f = D.frames[k];
    pose.forEach((m, i) => m.compose(o.fromArray(f, 7 * i + 4), q.fromArray(f, 7 * i), one));
    D.points.forEach((p, i) => world[i].set(p[1], p[2], p[3]).applyMatrix4(pose[p[0]]));
    rods.forEach(([mesh, i, j]) => place(mesh, world[i], world[j]));
    ee.position.fromArray(D.ee[k]);
    place(mount, world[D.top], ee.position);
    travelled.geometry.setDrawRange(0, D.trail_upto[k]);
    slider.value = k;
    label.textContent = 't = ' + D.t[k].toFixed(2) + ' s';
    render();
  }
  controls.addEventListener('change', render);
  let timer = null;
  function play() {
    if (timer) { clearInterval(timer); timer = null; button.textContent = 'play'; return; }
    button.textContent = 'pause';
    timer = setInterval(() => show(current + 1 < D.frames.length ? current + 1 : 0), 1000 * D.dt);
  }
  slider.max = D.frames.length - 1;
  slider.addEventListener('input', () => show(+slider.value));
  button.addEventListener('click', play);
  document.getElementById('reset').addEventListener('click', () => { controls.reset(); render(); });
  function project(point) {  // a world point [m] on the canvas [px from the top left]
    const p = new T.Vector3().fromArray(point).project(camera);
    return [(p.x + 1) / 2 * canvas.clientWidth, (1 - p.y) / 2 * canvas.clientHeight];
  }
  window.xjointPlayer3d = { show: show, frames: D.frames.length, ee: () => ee.position.toArray(),
                            camera: () => camera.position.toArray(), project: project };
  show(0);
})();
"""


def spatial_player_html(robot: SpatialRobot, run: SpatialRun, *, title: str, frames: int = MAX_FRAMES) -> str:
    """The player's page: three.js and the player's script inline, its data (about ``frames``
    poses evenly spread over the run) inline as JSON; no file or network is read at view time."""
    payload = json.dumps(player_data(robot, run, frames=frames), separators=(",", ":")).replace("</", "<\\/")
    name = html.escape(title)
    return (
        "<!doctype html><html><head><meta charset='utf-8'>"
        f"<title>{name}</title><style>body{{font-family:sans-serif;margin:12px}}#controls{{margin:8px 0}}"
        "#slider{width:560px;vertical-align:middle}canvas{border:1px solid #ccc;display:block}</style></head><body>"
        f"<h2>{name}</h2><div id='controls'><button id='play'>play</button> "
        "<input id='slider' type='range' min='0' value='0' step='1'> <span id='time'></span> "
        "<button id='reset'>reset view</button></div>"
        "<canvas id='view' width='800' height='600'></canvas>"
        "<p>Drag to turn the camera, scroll to zoom, right-drag to pan. Short bars (black), crossed bars (grey), "
        "springs (gold), cables in their colours (side-routed cables straight from bar tip to bar tip, their pulleys "
        "not drawn), the end effector (red ball) and its path (faint: the whole run; red: so far), the ground grid "
        "normal to gravity with the base's turntable, gravity (purple arrow), the base frame's axes (x red, y green, "
        "z blue). Drawn by three.js; written by <code>xjoint.view3d</code>; no network needed.</p>"
        f"<script>{three_script()}</script>"
        f"<script type='application/json' id='xjoint-data'>{payload}</script><script>{_SCRIPT}</script>"
        "</body></html>")


def write_spatial_player(path: str | os.PathLike[str], robot: SpatialRobot, run: SpatialRun, *, title: str,
                         frames: int = MAX_FRAMES) -> str:
    """Writes the player of a spatial run to ``path``. Returns ``path``."""
    page = spatial_player_html(robot, run, title=title, frames=frames)
    with open(path, "w", encoding="utf-8") as f:
        f.write(page)
    return os.fspath(path)


__all__ = ["MAX_FRAMES", "PlayerScriptMissing", "player_data", "spatial_player_html", "three_script",
           "write_spatial_player"]

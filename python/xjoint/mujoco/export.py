"""The export of an xjoint robot as an MJCF model (:func:`to_mjcf`), and how the model is built.

Every X-joint becomes three bodies with a hinge each, the closed loop of the
anti-parallelogram an equality ``connect``:

- ``j<i>_left``: the left diagonal bar A-D, hinged on the base bar at A;
- ``j<i>_top``: the top bar C-D, a child of the left bar, hinged at D; its frame is
  the frame of joint i + 1 (origin at the top-bar centre, x from C to D);
- ``j<i>_right``: the right diagonal bar B-C, hinged on the base bar at B, joined to
  the top bar at C by the ``connect`` (the fourth pivot).

The model is written at the straight pose (qpos = 0 is alpha = 0); the state conversion
between alpha and MuJoCo's qpos / qvel is :class:`xjoint.mujoco.MujocoRobot`'s
(:mod:`xjoint.mujoco.model`).

Springs are spatial tendons A-C and B-D with ``stiffness`` and ``springlength``; the joints'
viscous friction f_v (2 phi'^2 + 2 psi'^2) is the damping of the three hinges plus a fixed
tendon for the fourth pivot (rate q_left + q_top - q_right); the cables are spatial
tendons through the bar tips (the pulley centres), each driven by a ``motor`` whose control
is the tension [N] (``gear = -1``: a positive tension shortens the cable), clamped to
[0, f_max]. Every cable site is on the base or on a top bar, so a cable's Jacobian lies on
the chain left bar -> top bar -> ... and MuJoCo's tree-sparse mass matrix keeps the whole
of a tendon's armature.

Pulleys (r > 0, seed 003 Eqs. 3-6), ``pulleys="wrap"`` (the default): MuJoCo cannot wrap a
cable from pulley to pulley (a wrapping geom must sit between two sites), so the law is
split in two exact parts. The terms linear in the hinge angles (-r alpha of case c,
+r alpha of c', r (2 psi - alpha) = r (q_top - q_left) + const of d and d') are a fixed
tendon driven by a second motor with the same tension; the attachment joint's wrapped side
(cases a, b: sqrt(l^2 - r^2) - r atan(sqrt(l^2 - r^2) / r) -+ r alpha / 2) is a MuJoCo
wrap around the pulley cylinder, from a site on the pulley's bar (below the pulley, so the
wrapped arc stays in (0, pi) for ``|alpha| < 90`` deg) on the cable's side (``sidesite``).
MuJoCo refuses armature on a wrapping tendon, and the armature of two tendons would miss
their cross term, so with motor inertia each motor is a slide joint of its own (mass
I_a (R / r_d)^2, sliding along z where gravity does nothing), its position
x = -(l - l(0)) = (r_d / R) theta (seed 003 Eq. 20) tied to its cable by a tendon
equality, and the motor drives that joint. ``pulleys="ignore"`` exports the r = 0 law.

Spatial robots (:class:`xjoint.SpatialRobot`, conventions in ``docs/spatial.rst``): every
X-joint is the planar one laid in its plane frame E_k = R_k R_y(phi_k): joint k + 1's bodies
(and the tips and pulleys of link k it uses) are in a ``frame`` turned about y by the plane's
twist, phi_0 on the base and phi_k - phi_{k-1} on the top bar of joint k (where it is not 0,
link k's tips of joint k + 1's plane are ``t<k>_left_j<k+1>`` and so on; a side cable passes
from one set to the other on the same bar, a constant length), so the hinges are about each
plane's normal and the planar springs, pulleys, wraps and fixed tendons carry over unchanged.
A site ``link<k>`` on each link has the link's (untwisted) frame; the end effector's site has
the last link's. A base joint is a hinge ``base`` of the base body about the stated axis, its
inertia ``base.inertia`` the hinge's armature, ``base.viscous`` its damping, its motor a
``motor`` of gear 1 (control: the torque, within +-``torque_max``) after the cables' motors.
A tendon around the axis is a spatial tendon through its guides ``cable<j>_guide<k>`` at
r (cos theta, 0, -sin theta) in every link frame it passes, up to its attachment link (no
pulley on its way). The bars are thin rods in 3D (m L^2 / 12 about the axes normal to the bar,
a floor of 1e-14 about it), the end effector's inertia isotropic; gravity is the robot's
3-vector (a motor joint then slides normal to it). A planar robot exports as before.

MuJoCo's equality constraints are soft: the export makes them as stiff as MuJoCo allows
(``solref`` = (2 timestep, 1), ``solimp`` 0.9999, Newton to 1e-12), so the loops sag by
O(timestep^2) under load and MuJoCo's trajectories converge to the rigid ones as the
step shrinks (second order with RK4).

>>> import xjoint
>>> from xjoint.mujoco import to_mjcf
>>> xml = to_mjcf(xjoint.Robot.preset("2j2c"))
>>> xml.count('<connect '), xml.count('<motor ')
(2, 2)
>>> xml = to_mjcf(xjoint.SpatialRobot.preset("neck-6j4c-spatial"))  # planes 0, 90, 0, ... deg
>>> xml.count('<frame '), xml.count('<joint name="base"'), xml.count('<motor ')
(5, 1, 5)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from ..errors import PythonLayerError
from ..robot import Cable, Robot
from ..spatial import SpatialRobot

INTEGRATORS = ("RK4", "Euler", "implicit", "implicitfast")
PULLEY_MODES = ("wrap", "ignore")
_TINY = 1e-14
"""Floor of a moving body's mass and rotary inertia (MuJoCo refuses zero, mjMINVAL = 1e-15)."""


class MujocoError(PythonLayerError):
    """A bad argument of the MuJoCo export or plant: ``field`` names it."""


def _num(x: float) -> str:
    """A float written so that MuJoCo's parser reads back the same double."""
    return repr(float(x))


def _vec(*xs: float) -> str:
    return " ".join(_num(x) for x in xs)


@dataclass(frozen=True)
class _Params:
    n: int
    L: float
    b: float
    r: float
    h0: float
    base_angle: float
    gravity: tuple[float, float]
    m_left: list[float]
    m_right: list[float]
    m_top: float
    rod: bool
    ee_offset: float
    ee_mass: float
    ee_inertia: float
    k_left: list[float]
    k_right: list[float]
    free_left: list[float]
    free_right: list[float]
    f_v: float
    armature: float
    f_max: float | None


def _planar_parameters(robot: Any) -> Any:
    """The planar parameters of a robot (:meth:`xjoint.Robot.parameters`, or a spatial robot's
    ``parameters().planar``)."""
    if isinstance(robot, Robot):
        return robot.parameters()
    spatial = _spatial_parameters(robot)
    if spatial is None:
        raise MujocoError(f"robot: expected an xjoint.Robot or an xjoint.SpatialRobot, got {type(robot).__name__}")
    return spatial.planar


def _spatial_parameters(robot: Any) -> Any:
    """A spatial robot's ``parameters()`` (planes, base, gravity, tendons around the axis), or None
    for anything else (a planar :class:`xjoint.Robot` included). Any object whose ``parameters()``
    has those fields is a spatial robot here, not only an :class:`xjoint.SpatialRobot`."""
    if isinstance(robot, SpatialRobot):
        return robot.parameters()
    if isinstance(robot, Robot) or not callable(getattr(robot, "parameters", None)):
        return None
    p = robot.parameters()
    return p if all(hasattr(p, a) for a in ("planar", "joint_planes", "gravity", "base", "tendons")) else None


def _params(robot: Any) -> _Params:
    """The parameters the export writes, read from the core (:meth:`xjoint.Robot.parameters`,
    or a spatial robot's ``parameters().planar``: the values the model computes with, defaults
    applied there, not here)."""
    p = _planar_parameters(robot)
    L, b = p.diagonal_length, p.short_length
    return _Params(
        n=p.n_joints, L=L, b=b, r=p.pulley_radius, h0=math.sqrt(L * L - b * b), base_angle=p.base_angle,
        gravity=(float(p.gravity[0]), float(p.gravity[1])),
        m_left=p.left_diagonal_mass.tolist(), m_right=p.right_diagonal_mass.tolist(), m_top=p.short_bar_mass,
        rod=p.inertia_model == "rod", ee_offset=p.ee_offset, ee_mass=p.ee_mass, ee_inertia=p.ee_inertia,
        k_left=p.k_left.tolist(), k_right=p.k_right.tolist(),
        free_left=p.free_length_left.tolist(), free_right=p.free_length_right.tolist(),
        f_v=p.f_v, armature=p.reflected_inertia, f_max=p.f_max,
    )


@dataclass(frozen=True)
class _Base:
    axis: tuple[float, float, float]
    """The unit axis of the base joint in the base frame."""
    inertia: float
    viscous: float
    torque_max: float | None


@dataclass(frozen=True)
class _Spatial:
    """What a spatial robot adds to the planar parameters."""

    planes: list[float]
    """phi_k [rad]: joint k + 1 bends in the plane of link k turned by phi_k about its y axis."""
    gravity: tuple[float, float, float]
    base: _Base | None
    tendons: list[tuple[float, float] | None]
    """Per cable (theta [rad], r [m]) of a tendon around the axis, None for a side-routed one."""

    def twist(self, k: int) -> float:
        """The turn of the joint plane at link k about its y axis: phi_0 at the base, phi_k -
        phi_{k-1} between the planes of joints k and k + 1 (0 past the last joint)."""
        if k >= len(self.planes):
            return 0.0
        return self.planes[0] if k == 0 else self.planes[k] - self.planes[k - 1]

    def suffix(self, k: int) -> str:
        """The suffix of the names of link k's tips and pulleys in the plane of joint k + 1 where
        the plane turns there (link k >= 1: they are not the tips of joint k's top bar then)."""
        return f"_j{k + 1}" if k >= 1 and self.twist(k) != 0.0 else ""


def _spatial(robot: Any, n_joints: int, n_cables: int) -> _Spatial | None:
    """The spatial parameters of a spatial robot, checked; None for a planar robot."""
    s = _spatial_parameters(robot)
    if s is None:
        return None
    planes = [float(v) for v in np.asarray(s.joint_planes, dtype=float).reshape(-1)]
    gravity = np.asarray(s.gravity, dtype=float).reshape(-1)
    if len(planes) != n_joints or gravity.shape != (3,):
        raise MujocoError(f"robot: expected {n_joints} joint planes and a gravity of 3 values, got {len(planes)} and "
                          f"{gravity.shape}")
    base = None
    if s.base is not None:
        axis = np.asarray(s.base.axis, dtype=float).reshape(-1)
        norm = float(np.linalg.norm(axis)) if axis.shape == (3,) else 0.0
        if not norm > 0:
            raise MujocoError(f"base.axis: expected a nonzero 3-vector, got {s.base.axis!r}")
        t_max = getattr(s.base, "torque_max", None)
        axis = axis / norm
        base = _Base(axis=(float(axis[0]), float(axis[1]), float(axis[2])), inertia=float(s.base.inertia),
                     viscous=float(s.base.viscous), torque_max=None if t_max is None else float(t_max))
    tendons: list[tuple[float, float] | None] = []
    for t in s.tendons:
        tendons.append(None if t is None else (float(t.angle), float(t.radius)))
    if len(tendons) != n_cables:
        raise MujocoError(f"robot: expected a tendon entry per cable ({n_cables}), got {len(tendons)}")
    return _Spatial(planes=planes, gravity=(float(gravity[0]), float(gravity[1]), float(gravity[2])), base=base,
                    tendons=tendons)


def _wall_args(wall: Any) -> tuple[float, float, float, float, float] | None:
    """(position, normal_sign, stiffness, damping, friction) of a wall given as a number or an xjoint Wall."""
    if wall is None:
        return None
    if isinstance(wall, (int, float)) and not isinstance(wall, bool):
        pos, sign, k, c, mu = float(wall), 1.0, 1e5, 100.0, 0.0
    elif all(hasattr(wall, a) for a in ("position", "normal_sign", "stiffness", "damping", "friction")):
        pos, sign, k, c, mu = (float(getattr(wall, a)) for a in ("position", "normal_sign", "stiffness", "damping", "friction"))
    else:
        raise MujocoError(f"wall: expected an x position [m] or an xjoint.Wall, got {type(wall).__name__}")
    if not math.isfinite(pos):
        raise MujocoError(f"wall.position: must be finite, got {pos}")
    if sign not in (1.0, -1.0):
        raise MujocoError(f"wall.normal_sign: must be +1 or -1, got {sign}")
    if not (k > 0 and math.isfinite(k)) or not (c >= 0 and math.isfinite(c)):
        raise MujocoError(f"wall.stiffness: stiffness must be > 0 and damping >= 0, got {k} and {c}")
    return pos, sign, k, c, mu


def _segment_sites(case: str, i: int, below: str = "") -> tuple[str, str] | None:
    """The tips a cable joins across joint i (1-based): side A-C / B-D, diagonal B-C / A-D (as
    :func:`xjoint.plots.cable_paths` draws them); ``below``, the suffix of the base tips' names
    (a spatial robot's plane turning at link i - 1: :meth:`_Spatial.suffix`)."""
    lo, hi = f"t{i - 1}", f"t{i}"
    return {
        "a": (f"{lo}_left{below}", f"{hi}_left"),
        "c": (f"{lo}_left{below}", f"{hi}_left"),
        "b": (f"{lo}_right{below}", f"{hi}_right"),
        "c'": (f"{lo}_right{below}", f"{hi}_right"),
        "d": (f"{lo}_right{below}", f"{hi}_left"),
        "d'": (f"{lo}_left{below}", f"{hi}_right"),
    }.get(case)


def to_mjcf(
    robot: Robot | SpatialRobot,
    *,
    timestep: float = 2e-4,
    integrator: str = "RK4",
    pulleys: str = "wrap",
    wall: Any = None,
    obstacle: Sequence[float] | None = None,
    tolerance: float = 1e-12,
    visual: bool = True,
    obstacles: Sequence[Mapping[str, Any]] | None = None,
) -> str:
    """The robot (an :class:`xjoint.Robot` or an :class:`xjoint.SpatialRobot`) as an MJCF
    document (a string to give ``mujoco.MjModel.from_xml_string``).

    ``timestep`` [s] and ``integrator`` ("RK4", "Euler", "implicit", "implicitfast") set
    MuJoCo's step; the loop constraints are as stiff as MuJoCo allows: ``solref`` =
    (2 timestep, 1), the smallest time constant MuJoCo accepts, and ``solimp`` = 0.9999,
    its largest impedance, solved by Newton to ``tolerance``. ``pulleys``: "wrap" (seed 003
    Eqs. 3-6) or "ignore" (the r = 0 law; see the module's notes). ``wall``: an x position [m] or an
    :class:`xjoint.Wall` (a plane the end-effector sphere touches at the wall's
    position, its stiffness and damping as MuJoCo's direct ``solref``). ``obstacle``:
    (x, y, radius) [m] of a fixed round obstacle (a cylinder along z) that the bars
    (capsules of radius 4 mm) and the end effector touch (seed 001 §5.3). ``visual``: capsules
    for the bars (massless; they touch nothing but an obstacle). ``obstacles``: ``[[obstacles]]``
    tables as dicts (docs' page ``contact``; a planar robot), each fixed geoms that the bars and
    the end effector touch, frictionless and stiff as the round obstacle: a half-plane is a
    plane, a circle a cylinder along z, a box a box, a capsule a box between two cylinders (its
    2D shape extruded along z: the diagonal bars lie 6 mm off the plane, where a capsule in the
    plane would miss them), a segment the same with a radius of 0.1 mm (MuJoCo's geoms need a
    size > 0).
    """
    p = _params(robot)
    wall_args = _checked_options(robot, timestep, integrator, pulleys, tolerance, wall, obstacle)
    shapes = _obstacle_shapes(robot, obstacles)
    if obstacle is not None:
        shapes.insert(0, ("obstacle", {"shape": "circle", "center": [float(obstacle[0]), float(obstacle[1])],
                                       "radius": float(obstacle[2])}))
    e = _Export.of(robot, p, timestep=timestep, pulleys=pulleys, wall=wall_args, obstacle=shapes or None, visual=visual)
    out = (_header(robot, e, timestep, integrator, tolerance)
           + ["  <worldbody>", '    <light pos="0 0 2" dir="0 0 -1" directional="true"/>']
           + _surroundings(wall_args, shapes) + _bodies(e) + _motor_bodies(e) + ["  </worldbody>"]
           + _equalities(e) + _tendons(e) + _actuators(e) + _sensors() + ["</mujoco>"])
    return "\n".join(out) + "\n"


def _checked_options(robot: Any, timestep: float, integrator: str, pulleys: str, tolerance: float, wall: Any,
                     obstacle: Sequence[float] | None) -> tuple[float, float, float, float, float] | None:
    """The options of :func:`to_mjcf` checked, in the order of its signature; returns the wall's
    (position, normal_sign, stiffness, damping, friction) or None."""
    if not (isinstance(timestep, (int, float)) and math.isfinite(timestep) and 0 < timestep <= 1.0):
        raise MujocoError(f"timestep: must be a number of seconds in (0, 1], got {timestep!r}")
    if integrator not in INTEGRATORS:
        raise MujocoError(f"integrator: unknown integrator {integrator!r}; use one of {', '.join(INTEGRATORS)}")
    if pulleys not in PULLEY_MODES:
        raise MujocoError(f"pulleys: unknown mode {pulleys!r}; use one of {', '.join(PULLEY_MODES)}")
    contact = getattr(robot, "pulley_contact_model", "wrapped")
    if contact != "wrapped":
        raise MujocoError(f"geometry.pulley_contact: the MuJoCo export models the papers' wrapped pulleys only, got "
                          f"{contact!r} (a taut cable's length couples the joints it crosses)")
    if not (isinstance(tolerance, (int, float)) and tolerance > 0 and math.isfinite(tolerance)):
        raise MujocoError(f"tolerance: must be a positive number, got {tolerance!r}")
    wall_args = _wall_args(wall)
    if obstacle is not None:
        ob = np.asarray(obstacle, dtype=float)
        if ob.shape != (3,) or not np.all(np.isfinite(ob)) or ob[2] <= 0:
            raise MujocoError(f"obstacle: expected (x, y, radius) [m] with a radius > 0, got {obstacle!r}")
    return wall_args


@dataclass(frozen=True)
class _Export:
    """What the steps of :func:`to_mjcf` share: the robot's parameters and cables, and what the
    options make of them."""

    p: _Params
    cables: list[Cable]
    spatial: _Spatial | None
    """A spatial robot's planes, base, gravity and tendons around the axis (None: planar)."""
    wall: tuple[float, float, float, float, float] | None
    obstacle: bool
    """Obstacles are in the scene (the bars and the end effector then touch them)."""
    visual: bool
    drawn: bool
    """The bars get capsules (to be seen, or to touch an obstacle)."""
    bar_contact: str
    """The attributes of a bar's capsule: its radius and what it touches."""
    wrap: bool
    """A cable is a spatial tendon with a wrap plus a fixed tendon of its pulley terms."""
    motor_dofs: bool
    """Each motor is a slide joint of its own, tied to its cable by an equality."""
    wraps: set[tuple[int, str]]
    """The tips whose pulley a cable wraps at its attachment joint: (tip index, side)."""
    solref: str
    """The loop and motor constraints' ``solref`` and ``solimp`` attributes."""

    @staticmethod
    def of(robot: Any, p: _Params, *, timestep: float, pulleys: str,
           wall: tuple[float, float, float, float, float] | None, obstacle: Sequence[Any] | None,
           visual: bool) -> _Export:
        cables = robot.cables
        spatial = _spatial(robot, p.n, len(cables))
        around = [spatial is not None and spatial.tendons[j] is not None for j in range(len(cables))]
        for j, cable in enumerate(cables):
            if around[j] and any(word not in ("around", "none") for word in cable.route):
                raise MujocoError(f"cables[{j}].route: a tendon around the axis is routed \"around\" only, got "
                                  f"{' '.join(cable.route)}")
        # with pulleys a cable is a spatial tendon with a wrap plus a fixed tendon of the terms linear in the hinges
        wrap = pulleys == "wrap" and p.r > 0.0
        return _Export(
            p=p, cables=cables, spatial=spatial, wall=wall, obstacle=obstacle is not None, visual=visual,
            drawn=visual or obstacle is not None,
            # the bars' capsules touch an obstacle only (contype 0, conaffinity 2 against the obstacle's contype 2)
            bar_contact=f' size="{_num(0.004)}"' + (' contype="0" conaffinity="2"' if obstacle is not None else ""),
            wrap=wrap,
            # ... which cannot carry the motor's inertia as tendon armature: each motor is then a slide
            # joint of its own, tied to its cable's length by an equality
            motor_dofs=wrap and p.armature > 0.0,
            # the tips whose pulley a side cable wraps at its attachment joint (cases a, b): (tip index k, side)
            wraps={(c.attach, "left" if c.cases[c.attach] == "a" else "right")
                   for j, c in enumerate(cables) if not around[j]} if wrap else set(),
            solref=f'solref="{_vec(2.0 * timestep, 1.0)}" solimp="0.9999 0.9999 0.001 0.5 2"',
        )

    def around(self, j: int) -> tuple[float, float] | None:
        """(theta, r) of cable j if it is a tendon around the axis."""
        return None if self.spatial is None else self.spatial.tendons[j]

    def below(self, k: int) -> str:
        """The suffix of the names of link k's tips and pulleys in the plane of joint k + 1."""
        return "" if self.spatial is None else self.spatial.suffix(k)


def _header(robot: Any, e: _Export, timestep: float, integrator: str, tolerance: float) -> list[str]:
    """The model's name, the compiler and the solver's options, the rendering defaults."""
    p, s = e.p, e.spatial
    name = str(getattr(robot, "name", "xjoint"))
    gravity = (p.gravity[0], p.gravity[1], 0.0) if s is None else s.gravity
    comment = "" if s is None else (" spatial" + (", with a base joint (qpos[0] = psi)" if s.base is not None else "")
                                    + f", joint planes {_vec(*s.planes)} rad;")
    return [
        f"<mujoco model={quoteattr(name)}>",
        f"  <!-- exported by xjoint.mujoco.to_mjcf from {_comment(name)}: {p.n} X-joints, {len(e.cables)} cables;"
        f"{comment} qpos = 0 is the straight pose alpha = 0 -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'  <option timestep="{_num(timestep)}" integrator="{integrator}" solver="Newton" tolerance="{_num(tolerance)}"'
        f' iterations="100" ls_iterations="50" cone="elliptic" gravity="{_vec(*gravity)}">',
        '    <flag energy="enable"/>',
        "  </option>",
        "  <visual><global offwidth=\"800\" offheight=\"800\"/><headlight ambient=\"0.5 0.5 0.5\"/></visual>",
        "  <asset><texture type=\"skybox\" builtin=\"flat\" rgb1=\"1 1 1\" rgb2=\"1 1 1\" width=\"8\" height=\"8\"/></asset>",
        "  <default>",
        '    <geom contype="0" conaffinity="0" group="1" rgba="0.25 0.25 0.3 1"/>',
        '    <site size="0.002" rgba="0.8 0.2 0.2 1"/>',
        "  </default>",
    ]


def _obstacle_shapes(robot: Any, obstacles: Sequence[Mapping[str, Any]] | None) -> list[tuple[str, dict[str, Any]]]:
    """The ``[[obstacles]]`` tables of :func:`to_mjcf` checked by the core (an error names the
    table and the field) and named ``obstacle<i>``."""
    if obstacles is None:
        return []
    if isinstance(robot, SpatialRobot):
        raise MujocoError("obstacles: body contacts are planar; a spatial robot takes none")
    tables = [dict(o) for o in obstacles]
    from .. import contact  # the core's reading of the tables (not at import: contact imports the bindings)

    contact.contacts(robot, np.zeros(robot.n_joints), obstacles=tables, margin=0.0)
    return [(f"obstacle{i}", t) for i, t in enumerate(tables)]


# Every obstacle geom: frictionless (condim 1), touched by the bars (conaffinity 2) and the end
# effector (contype 1), stiff (solref 2 ms) and hard (solimp as the loop constraints').
_OBSTACLE = ' contype="2" conaffinity="1" condim="1" solref="0.002 1.0" solimp="0.9999 0.9999 0.001 0.5 2" rgba="0.8 0.4 0.3 0.6"'
_SEGMENT_RADIUS = 1e-4  # [m]: a segment (radius 0) as MuJoCo geoms, which need a size > 0
_DEPTH = 0.05  # half depth along z of the extruded obstacles [m]


def _obstacle_geoms(name: str, table: Mapping[str, Any]) -> list[str]:
    """The fixed geoms of one obstacle (the 2D shape extruded along z; docstring of :func:`to_mjcf`)."""
    shape = table["shape"]
    if shape == "half-plane":
        (px, py), (nx, ny) = table["point"], table["normal"]
        norm = math.hypot(nx, ny)
        # a plane's solid side is behind its z axis, as a half-plane's behind its normal
        return [f'    <geom name={quoteattr(name)} type="plane" size="1 1 0.01" pos="{_vec(px, py, 0.0)}"'
                f' zaxis="{_vec(nx / norm, ny / norm, 0.0)}"{_OBSTACLE}/>']
    if shape == "circle":
        (cx, cy), radius = table["center"], float(table["radius"])
        return [f'    <geom name={quoteattr(name)} type="cylinder" pos="{_vec(cx, cy, 0.0)}"'
                f' size="{_vec(radius, _DEPTH)}"{_OBSTACLE}/>']
    if shape == "box":
        (cx, cy), (hx, hy) = table["center"], table["half_extents"]
        half_angle = math.radians(float(table.get("angle_deg", 0.0))) / 2
        return [f'    <geom name={quoteattr(name)} type="box" pos="{_vec(cx, cy, 0.0)}" size="{_vec(hx, hy, _DEPTH)}"'
                f' quat="{_vec(math.cos(half_angle), 0.0, 0.0, math.sin(half_angle))}"{_OBSTACLE}/>']
    # capsule or segment: a box along a-b, as wide as the diameter, between two cylinders at a and b
    (ax, ay), (bx, by) = table["a"], table["b"]
    radius = float(table["radius"]) if shape == "capsule" else _SEGMENT_RADIUS
    radius = max(radius, _SEGMENT_RADIUS)
    out = [f'    <geom name={quoteattr(f"{name}_{end}")} type="cylinder" pos="{_vec(x, y, 0.0)}"'
           f' size="{_vec(radius, _DEPTH)}"{_OBSTACLE}/>' for end, (x, y) in (("a", (ax, ay)), ("b", (bx, by)))]
    length = math.hypot(bx - ax, by - ay)
    if length > 0.0:
        half_angle = math.atan2(by - ay, bx - ax) / 2
        out.insert(0, f'    <geom name={quoteattr(name)} type="box" pos="{_vec((ax + bx) / 2, (ay + by) / 2, 0.0)}"'
                      f' size="{_vec(length / 2, radius, _DEPTH)}"'
                      f' quat="{_vec(math.cos(half_angle), 0.0, 0.0, math.sin(half_angle))}"{_OBSTACLE}/>')
    return out


def _surroundings(wall: tuple[float, float, float, float, float] | None,
                  obstacles: Sequence[tuple[str, Mapping[str, Any]]]) -> list[str]:
    """The world's fixed geoms: the wall's plane and the obstacles."""
    out = []
    if wall is not None:
        pos, sign, k, c, mu = wall
        # the plane is shifted by the contact sphere's radius, so that contact starts with the end-effector point at x = pos
        out.append(f'    <geom name="wall" type="plane" size="0.5 0.5 0.01" pos="{_vec(pos - sign * 0.002, 0.0, 0.0)}"'
                   f' zaxis="{_vec(sign, 0.0, 0.0)}" contype="1" conaffinity="1" condim="{3 if mu > 0 else 1}"'
                   f' friction="{_vec(mu, 0.005, 0.0001)}" solref="{_vec(-k, -c)}" solimp="0.9999 0.9999 0.001 0.5 2"'
                   f' rgba="0.6 0.6 0.6 0.5"/>')
    for name, table in obstacles:
        out += _obstacle_geoms(name, table)
    return out


def _mass(m: float) -> str:
    return _num(max(m, _TINY))


def _inertia(p: _Params, m: float, length: float) -> str:
    # only I_zz acts (every hinge is about z); MuJoCo needs three positive principal values
    i = max(m * length * length / 12.0 if p.rod else 0.0, _TINY)
    return _vec(i, i, i)


def _quat_y(a: float) -> str:
    """The quaternion of R_y(a), the rotation by a about y."""
    return _vec(math.cos(0.5 * a), 0.0, math.sin(0.5 * a), 0.0)


def _diagonal_inertial(e: _Export, m: float, x_bottom: float) -> str:
    """The attributes of a diagonal bar's ``inertial`` (its centre at (0, h0 / 2) in the bar's
    body frame at qpos = 0, from its bottom tip at (x_bottom, 0)): planar, isotropic (only I_zz
    acts); spatial, the thin rod along the bar (m L^2 / 12 about the axes normal to it, a floor
    about it)."""
    p = e.p
    head = f'pos="{_vec(0, p.h0 / 2, 0)}" mass="{_mass(m)}" '
    if e.spatial is None:
        return head + f'diaginertia="{_inertia(p, m, p.L)}"'
    i = max(m * p.L * p.L / 12.0 if p.rod else 0.0, _TINY)
    half = 0.5 * math.atan2(p.h0, -2.0 * x_bottom)  # the principal x axis along the bar, from the bottom tip up
    return head + f'quat="{_vec(math.cos(half), 0.0, 0.0, math.sin(half))}" diaginertia="{_vec(_TINY, i, i)}"'


def _top_inertial(e: _Export, last: bool) -> str:
    """The ``inertial`` of a top bar, the end effector lumped into the last one (exact: it is
    welded to it): planar isotropic with the in-plane I_zz; spatial, the thin rod along x plus the
    point mass at h_o on y and the end effector's isotropic inertia."""
    p = e.p
    b = p.b
    m_top, com_y, i_top = p.m_top, 0.0, (p.m_top * b * b / 12.0 if p.rod else 0.0)
    i_x, i_ee = 0.0, 0.0  # about the rod (x), and the isotropic inertia of the end effector
    if last and (p.ee_mass > 0 or p.ee_inertia > 0):
        m_total = p.m_top + p.ee_mass
        com_y = p.ee_mass * p.ee_offset / m_total if m_total > 0 else 0.0
        shift = p.m_top * com_y**2 + p.ee_mass * (p.ee_offset - com_y) ** 2
        i_x, i_ee = shift, p.ee_inertia
        i_top = i_top + p.m_top * com_y**2 + p.ee_inertia + p.ee_mass * (p.ee_offset - com_y) ** 2
        m_top = m_total
    if e.spatial is None:
        i_top = max(i_top, _TINY)
        return f'pos="{_vec(0, com_y, 0)}" mass="{_mass(m_top)}" diaginertia="{_vec(i_top, i_top, i_top)}"'
    i_rod = p.m_top * b * b / 12.0 if p.rod else 0.0
    diag = (max(i_x + i_ee, _TINY), max(i_rod + i_ee, _TINY), max(i_top, _TINY))
    return f'pos="{_vec(0, com_y, 0)}" mass="{_mass(m_top)}" diaginertia="{_vec(*diag)}"'


def _pulley_elements(e: _Export, k: int, ind: str, suffix: str = "", wraps: bool = True) -> list[str]:
    """The pulleys of tip bar k (0: the base), and where a cable ends on one, its wrap sites
    (``wraps``: these are the pulleys of joint k + 1's plane, named with ``suffix``)."""
    p, b = e.p, e.p.b
    out: list[str] = []
    if p.r <= 0:
        return out
    for side, x in (("left", -b / 2), ("right", b / 2)):
        name = f"p{k}_{side}{suffix}"
        out.append(f'{ind}<geom name="{name}" type="cylinder" pos="{_vec(x, 0, 0)}" size="{_vec(p.r, 0.002)}"'
                   f' rgba="0.7 0.6 0.2 1"/>')
        if wraps and (k, side) in e.wraps:
            # the cable leaves the pulley at its bottom point along the tangent (away from the
            # pulley's side), and wraps it on the outer side: the arc stays within (0, pi) for |alpha| < 90 deg
            out_dir = 1.0 if side == "left" else -1.0
            out.append(f'{ind}<site name="{name}_in" pos="{_vec(x + out_dir * 3 * p.r, -p.r, 0)}"/>')
            out.append(f'{ind}<site name="{name}_side" pos="{_vec(x - out_dir * 1.5 * p.r, -1.5 * p.r, 0)}"/>')
    return out


def _link_sites(e: _Export, k: int, ind: str) -> list[str]:
    """A spatial robot's sites on link k, in the body that carries it (the base, or joint k's top
    bar, whose frame is the link's turned by phi_{k-1} about y): the link's frame, and the guide of
    every tendon around the axis that passes it, at r (cos theta, 0, -sin theta) in that frame."""
    s = e.spatial
    if s is None:
        return []
    turn = 0.0 if k == 0 else s.planes[k - 1]
    quat = f' quat="{_quat_y(-turn)}"' if turn != 0.0 else ""
    out = [f'{ind}<site name="link{k}" pos="0 0 0"{quat} size="0.001"/>']
    for j, cable in enumerate(e.cables):
        t = s.tendons[j]
        if t is None or k > _crossed(cable):
            continue
        theta, r = t
        pos = _vec(r * math.cos(theta - turn), 0.0, -r * math.sin(theta - turn))
        out.append(f'{ind}<site name="cable{j}_guide{k}" pos="{pos}" rgba="0.2 0.3 0.9 1"/>')
    return out


def _crossed(cable: Cable) -> int:
    """The number of joints a cable crosses from the base (its attachment link's index)."""
    return sum(1 for word in cable.route if word != "none")


def _bodies(e: _Export) -> list[str]:
    """The base (on a spatial robot's base joint) and the chain of bodies with their hinges,
    inertias, capsules, pulleys and tip sites: per X-joint its right bar, its left bar and, inside
    it, its top bar, which holds the next joint; the end effector on the last top bar. A spatial
    robot's joint k + 1 is in a ``frame`` turned by its plane's twist about y."""
    p, s = e.p, e.spatial
    b = p.b
    bar = 0.004  # capsule radius of the drawn bars [m]
    out: list[str] = []
    w = out.append
    half = 0.5 * p.base_angle
    w(f'    <body name="base" quat="{_vec(math.cos(half), 0.0, 0.0, math.sin(half))}">')
    ind = "      "
    framed = False
    if s is not None:
        if s.base is not None:
            # the base joint about the axis a (given in the base frame; the body is turned by the base angle)
            c, si = math.cos(p.base_angle), math.sin(p.base_angle)
            ax, ay, az = s.base.axis
            damping = f' damping="{_num(s.base.viscous)}"' if s.base.viscous > 0 else ""
            armature = f' armature="{_num(s.base.inertia)}"' if s.base.inertia > 0 else ""
            w(f'{ind}<joint name="base" type="hinge" axis="{_vec(c * ax + si * ay, -si * ax + c * ay, az)}" pos="0 0 0"'
              f'{damping}{armature}/>')
            w(f'{ind}<inertial pos="0 0 0" mass="{_mass(0.0)}" diaginertia="{_vec(_TINY, _TINY, _TINY)}"/>')
        out += _link_sites(e, 0, ind)
        if s.twist(0) != 0.0:
            w(f'{ind}<frame name="plane1" quat="{_quat_y(s.twist(0))}">')
            ind += "  "
            framed = True
    if e.visual:
        w(f'{ind}<geom type="capsule" fromto="{_vec(-b / 2, 0, 0, b / 2, 0, 0)}" size="{_num(bar)}"/>')
    w(f'{ind}<site name="t0_left" pos="{_vec(-b / 2, 0, 0)}"/>')
    w(f'{ind}<site name="t0_right" pos="{_vec(b / 2, 0, 0)}"/>')
    out += _pulley_elements(e, 0, ind)
    out += _joint_bodies(e, 1, ind)
    if framed:
        w(f"{ind[:-2]}</frame>")
    w("    </body>")
    return out


def _joint_bodies(e: _Export, i: int, ind: str) -> list[str]:
    """The bodies of X-joint i (1-based) in its plane, and inside its top bar those of the next."""
    p, s = e.p, e.spatial
    n, b, h0 = p.n, p.b, p.h0
    k = i - 1
    damping = f' damping="{_num(p.f_v)}"' if p.f_v > 0 else ""
    out: list[str] = []
    w = out.append
    w(f'{ind}<body name="j{i}_right">')
    w(f'{ind}  <joint name="j{i}_right" type="hinge" axis="0 0 1" pos="{_vec(b / 2, 0, 0)}"{damping}/>')
    w(f'{ind}  <inertial {_diagonal_inertial(e, p.m_right[k], b / 2)}/>')
    if e.drawn:
        w(f'{ind}  <geom type="capsule" fromto="{_vec(b / 2, 0, 0.006, -b / 2, h0, 0.006)}" {e.bar_contact}/>')
    w(f"{ind}</body>")
    w(f'{ind}<body name="j{i}_left">')
    w(f'{ind}  <joint name="j{i}_left" type="hinge" axis="0 0 1" pos="{_vec(-b / 2, 0, 0)}"{damping}/>')
    w(f'{ind}  <inertial {_diagonal_inertial(e, p.m_left[k], -b / 2)}/>')
    if e.drawn:
        w(f'{ind}  <geom type="capsule" fromto="{_vec(-b / 2, 0, -0.006, b / 2, h0, -0.006)}" {e.bar_contact}/>')
    w(f'{ind}  <body name="j{i}_top" pos="{_vec(0, h0, 0)}">')
    top = ind + "    "
    w(f'{top}<joint name="j{i}_top" type="hinge" axis="0 0 1" pos="{_vec(b / 2, 0, 0)}"{damping}/>')
    w(f"{top}<inertial {_top_inertial(e, i == n)}/>")
    if e.drawn:
        w(f'{top}<geom type="capsule" fromto="{_vec(-b / 2, 0, 0, b / 2, 0, 0)}" {e.bar_contact}/>')
    twisted = e.below(i) != ""
    out += _pulley_elements(e, i, top, wraps=not twisted)
    w(f'{top}<site name="t{i}_left" pos="{_vec(-b / 2, 0, 0)}"/>')
    w(f'{top}<site name="t{i}_right" pos="{_vec(b / 2, 0, 0)}"/>')
    out += _link_sites(e, i, top)
    if i == n:
        out += _end_effector(e, top)
    else:
        inner = top
        if twisted:
            # joint i + 1's plane: link i's frame (this body's turned by -phi_{i-1} about y) turned by phi_i
            assert s is not None
            w(f'{top}<frame name="plane{i + 1}" quat="{_quat_y(s.twist(i))}">')
            inner = top + "  "
            sfx = e.below(i)
            w(f'{inner}<site name="t{i}_left{sfx}" pos="{_vec(-b / 2, 0, 0)}"/>')
            w(f'{inner}<site name="t{i}_right{sfx}" pos="{_vec(b / 2, 0, 0)}"/>')
            out += _pulley_elements(e, i, inner, suffix=sfx)
        out += _joint_bodies(e, i + 1, inner)
        if twisted:
            w(f"{top}</frame>")
    w(f"{ind}  </body>")
    w(f"{ind}</body>")
    return out


def _end_effector(e: _Export, ind: str) -> list[str]:
    """The end-effector body on the last top bar (a spatial robot's turned to the last link's
    frame): its site, and a contact sphere when there is a wall or an obstacle to touch."""
    s = e.spatial
    turn = 0.0 if s is None else s.planes[-1]
    quat = f' quat="{_quat_y(-turn)}"' if turn != 0.0 else ""
    out = [f'{ind}<body name="end_effector" pos="{_vec(0, e.p.ee_offset, 0)}"{quat}>',
           f'{ind}  <site name="ee" pos="0 0 0" size="0.004" rgba="0.1 0.5 0.9 1"/>']
    if e.wall is not None or e.obstacle:
        mu = 0.0 if e.wall is None else e.wall[4]
        out.append(f'{ind}  <geom name="ee_contact" type="sphere" size="0.002" contype="1" conaffinity="1"'
                   f' condim="{3 if mu > 0 else 1}" friction="{_vec(mu, 0.005, 0.0001)}" rgba="0.1 0.5 0.9 1"/>')
    out.append(f"{ind}</body>")
    return out


def _motor_axis(e: _Export) -> tuple[float, float, float]:
    """The motors' slide axis: z, or for a spatial robot whose gravity has a z part, an axis
    normal to gravity (the motors' potential energy stays 0)."""
    g = (0.0, 0.0, 0.0) if e.spatial is None else e.spatial.gravity
    if g[2] == 0.0:
        return (0.0, 0.0, 1.0)
    gv = np.asarray(g)
    other = np.eye(3)[int(np.argmin(np.abs(gv)))]
    axis = np.cross(gv, other)
    axis /= np.linalg.norm(axis)
    return (float(axis[0]), float(axis[1]), float(axis[2]))


def _motor_bodies(e: _Export) -> list[str]:
    """With motor joints, one body per motor."""
    out: list[str] = []
    if not e.motor_dofs:
        return out
    axis = "0 0 1" if _motor_axis(e) == (0.0, 0.0, 1.0) else _vec(*_motor_axis(e))
    for j in range(len(e.cables)):
        # the motor of cable j, reflected to the cable: x = -(l - l(alpha = 0)) = (r_d / R) theta
        # (seed 003 Eq. 20), mass I_a (R / r_d)^2; it slides along z (normal to gravity) from the
        # origin, where gravity neither acts nor stores energy
        out += [f'    <body name="motor{j}">',
                f'      <joint name="motor{j}" type="slide" axis="{axis}"/>',
                f'      <inertial pos="0 0 0" mass="{_num(e.p.armature)}" diaginertia="{_vec(*(3 * [e.p.armature]))}"/>',
                "    </body>"]
    return out


def _equalities(e: _Export) -> list[str]:
    """The fourth pivot of every X-joint (a ``connect``) and, with motor joints, each motor tied
    to its cable."""
    b, h0 = e.p.b, e.p.h0
    out = ["  <equality>"]
    for i in range(1, e.p.n + 1):
        # C, the right bar's top tip, in the right bar's frame (= joint i's frame at qpos = 0)
        out.append(f'    <connect name="j{i}_pivot_c" body1="j{i}_right" body2="j{i}_top" anchor="{_vec(-b / 2, h0, 0)}" '
                   f'{e.solref}/>')
    if e.motor_dofs:
        for j in range(len(e.cables)):
            # (motor + pulley terms) - its value at qpos0 = -(spatial cable - its value at qpos0)
            out.append(f'    <tendon name="cable{j}_drive" tendon1="cable{j}_motor" tendon2="cable{j}" polycoef="0 -1 0 0 0" '
                       f'{e.solref}/>')
    out.append("  </equality>")
    return out


def _tendons(e: _Export) -> list[str]:
    """The springs (spatial tendons A-C and B-D), the fourth pivot's damping (a fixed tendon), and
    per cable its spatial tendon through the tips (wrapping its attachment pulley), the fixed
    tendon of its pulley terms and, with motor joints, the one that ties it to its motor."""
    p = e.p
    out = ["  <tendon>"]
    w = out.append
    for i in range(1, p.n + 1):
        k = i - 1
        for side, kk, l0 in (("left", p.k_left[k], p.free_left[k]), ("right", p.k_right[k], p.free_right[k])):
            if kk > 0:
                w(f'    <spatial name="spring{i}_{side}" stiffness="{_num(kk)}" springlength="{_num(l0)}" width="0.001"'
                  f' rgba="0.2 0.6 0.2 1">')
                w(f'      <site site="t{k}_{side}{e.below(k)}"/><site site="t{i}_{side}"/>')
                w("    </spatial>")
        if p.f_v > 0:
            w(f'    <fixed name="pivot{i}_c" damping="{_num(p.f_v)}">')
            w(f'      <joint joint="j{i}_left" coef="1"/><joint joint="j{i}_top" coef="1"/><joint joint="j{i}_right" coef="-1"/>')
            w("    </fixed>")
    for j, cable in enumerate(e.cables):
        out += _cable_tendons(e, j, cable)
    w("  </tendon>")
    return out


def _cable_tendons(e: _Export, j: int, cable: Cable) -> list[str]:
    """Cable j's tendons: the spatial one through the tips its route joins (a tendon around the
    axis: through its guides on the links it passes), and with pulleys the fixed ones of its
    pulley terms (and of its motor)."""
    p = e.p
    around = e.around(j) is not None
    sites: list[str] = []
    if around:
        sites = [f"cable{j}_guide{k}" for k in range(_crossed(cable) + 1)]
    for i, case in enumerate(() if around else cable.cases, start=1):
        seg = _segment_sites(case, i, e.below(i - 1))
        if seg is None:
            break
        for s in seg:
            if not sites or sites[-1] != s:
                sites.append(s)
    path = [f'<site site="{s}"/>' for s in sites]
    if e.wrap and not around:
        # seed 003 Eqs. 3-4 at the attachment joint: from a site fixed on the pulley's body, around
        # the pulley on the cable's side, to the attachment tip (the arc holds -+ r alpha / 2 - r atan(t / r))
        k, side = cable.attach, ("left" if cable.cases[cable.attach] == "a" else "right")
        pulley = f"p{k}_{side}{e.below(k)}"
        path = path[:-1] + [f'<site site="{pulley}_in"/>', f'<geom geom="{pulley}" sidesite="{pulley}_side"/>', path[-1]]
    arm = f' armature="{_num(p.armature)}"' if p.armature > 0 and not e.motor_dofs else ""
    out = [f"    <!-- cable {j}: {_comment(cable.name)}, route {' '.join(cable.route)} -->",
           f'    <spatial name="cable{j}"{arm} width="0.001" rgba="0.2 0.3 0.9 1">',
           "      " + "".join(path),
           "    </spatial>"]
    if e.wrap:
        terms = [] if around else _pulley_terms(cable.cases, p.r)
        if terms:
            out += [f'    <fixed name="cable{j}_pulleys">',
                    "      " + "".join(f'<joint joint="{jn}" coef="{_num(cf)}"/>' for jn, cf in terms),
                    "    </fixed>"]
        if e.motor_dofs:
            out += [f'    <fixed name="cable{j}_motor">',
                    "      " + "".join(f'<joint joint="{jn}" coef="{_num(cf)}"/>' for jn, cf in terms + [(f"motor{j}", 1.0)]),
                    "    </fixed>"]
    return out


def _actuators(e: _Export) -> list[str]:
    """Per cable the motor whose control is its tension, clamped to [0, f_max]: on the cable's
    tendon (and its pulley tendon), or with motor joints on its motor; then a spatial robot's base
    motor (control: its torque [N m], within +-torque_max when the robot states one)."""
    p = e.p
    out = ["  <actuator>"]
    limit = f' ctrlrange="0 {_num(p.f_max)}"' if p.f_max is not None else ' ctrlrange="0 1e9"'
    for j, cable in enumerate(e.cables):
        if e.motor_dofs:  # the tension drives the motor, which pulls the cable through the equality
            out.append(f'    <motor name="cable{j}" joint="motor{j}" gear="1"{limit}/>')
            continue
        out.append(f'    <motor name="cable{j}" tendon="cable{j}" gear="-1"{limit}/>')
        if e.wrap and e.around(j) is None and _pulley_terms(cable.cases, p.r):
            out.append(f'    <motor name="cable{j}_pulleys" tendon="cable{j}_pulleys" gear="-1"{limit}/>')
    if e.spatial is not None and e.spatial.base is not None:
        t_max = e.spatial.base.torque_max
        out.append('    <motor name="base" joint="base" gear="1"'
                   + (f' ctrlrange="{_vec(-t_max, t_max)}"/>' if t_max is not None else ' ctrllimited="false"/>'))
    out.append("  </actuator>")
    return out


def _sensors() -> list[str]:
    """The force, torque and position of the end-effector site."""
    return ["  <sensor>",
            '    <force name="ee_force" site="ee"/>',
            '    <torque name="ee_torque" site="ee"/>',
            '    <framepos name="ee_pos" objtype="site" objname="ee"/>',
            "  </sensor>"]


def _comment(text: str) -> str:
    return text.replace("--", "- -")


def _pulley_terms(cases: Sequence[str], r: float) -> list[tuple[str, float]]:
    """(hinge, coefficient) of the fixed tendon of a cable's pulley terms linear in the hinges
    (seed 003 Eqs. 5-6 and mirrors): -r alpha (case c) and +r alpha (c') with alpha = q_left + q_top;
    r (2 psi - alpha) (d) and r (alpha - 2 phi) (d'), both r (q_top - q_left) + const since
    psi = alpha + pi - phi. The attachment joint's terms (a, b) are in the spatial tendon's wrap."""
    coefficients = {"c": (-r, -r), "c'": (r, r), "d": (-r, r), "d'": (-r, r)}
    terms: list[tuple[str, float]] = []
    for i, case in enumerate(cases, start=1):
        if case in coefficients:
            left, top = coefficients[case]
            terms += [(f"j{i}_left", left), (f"j{i}_top", top)]
    return terms


__all__ = ["to_mjcf", "MujocoError", "INTEGRATORS", "PULLEY_MODES"]

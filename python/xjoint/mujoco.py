"""MuJoCo interoperability: any xjoint robot as an MJCF model, the state conversion
between the joint angles alpha and MuJoCo's qpos / qvel, and MuJoCo as a plant for
xjoint's controllers.

Every X-joint becomes three bodies with a hinge each, the closed loop of the
anti-parallelogram an equality ``connect``:

- ``j<i>_left``: the left diagonal bar A-D, hinged on the base bar at A;
- ``j<i>_top``: the top bar C-D, a child of the left bar, hinged at D; its frame is
  the frame of joint i + 1 (origin at the top-bar centre, x from C to D);
- ``j<i>_right``: the right diagonal bar B-C, hinged on the base bar at B, joined to
  the top bar at C by the ``connect`` (the fourth pivot).

The model is written at the straight pose (qpos = 0 is alpha = 0). With phi the angle
of the left bar (``robot.joint_geometry``), the hinges are
q_left = phi(alpha) - phi(0) and q_top = q_right = alpha - q_left, so alpha = q_left + q_top
exactly, and qvel = G alpha_dot with G from phi' (:meth:`MujocoRobot.qpos`,
:meth:`MujocoRobot.qvel`, :meth:`MujocoRobot.alpha`).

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

MuJoCo's equality constraints are soft: the export makes them as stiff as MuJoCo allows
(``solref`` = (2 timestep, 1), ``solimp`` 0.9999, Newton to 1e-12), so the loops sag by
O(timestep^2) under load and MuJoCo's trajectories converge to the rigid ones as the
step shrinks (second order with RK4).

>>> import xjoint
>>> from xjoint.mujoco import to_mjcf
>>> xml = to_mjcf(xjoint.Robot.preset("2j2c"))
>>> xml.count('<connect '), xml.count('<motor ')
(2, 2)
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import PythonLayerError
from .robot import Robot

Array = NDArray[np.float64]

INTEGRATORS = ("RK4", "Euler", "implicit", "implicitfast")
PULLEY_MODES = ("wrap", "ignore")
_TINY = 1e-14
"""Floor of a moving body's mass and rotary inertia (MuJoCo refuses zero, mjMINVAL = 1e-15)."""


class MujocoError(PythonLayerError):
    """A bad argument of the MuJoCo export or plant: ``field`` names it."""


# MuJoCo picks its OpenGL platform when it is first imported: offscreen EGL (Debian's Mesa gives a
# software one, no display needed) for :func:`render`, unless the user chose one
os.environ.setdefault("MUJOCO_GL", "egl")


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError:  # pragma: no cover - mujoco is a test dependency
        raise MujocoError("mujoco: the MuJoCo Python package is not installed (pip install mujoco)") from None
    return mujoco


def _num(x: float) -> str:
    """A float written so that MuJoCo's parser reads back the same double."""
    return repr(float(x))


def _vec(*xs: float) -> str:
    return " ".join(_num(x) for x in xs)


def _per(value: Any, n: int) -> list[float]:
    return [float(v) for v in value] if isinstance(value, list) else [float(value)] * n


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


def _params(robot: Robot) -> _Params:
    if not isinstance(robot, Robot):
        raise MujocoError(f"robot: expected an xjoint.Robot, got {type(robot).__name__}")
    d = robot.description()
    n = robot.n_joints
    g, m, sp, act = d["geometry"], d["mass"], d["springs"], d["actuation"]
    ee = d.get("end_effector", {})
    base = g.get("base_angle")
    if base is None:
        base = math.radians(g.get("base_angle_deg", 0.0))
    L, b = float(g["diagonal_length"]), float(g["short_length"])
    free = sp["free_length"]
    return _Params(
        n=n, L=L, b=b, r=float(g.get("pulley_radius", 0.0)), h0=math.sqrt(L * L - b * b), base_angle=float(base),
        gravity=(float(g["gravity"][0]), float(g["gravity"][1])),
        m_left=_per(m["left_diagonal_bar"], n), m_right=_per(m["right_diagonal_bar"], n), m_top=float(m["short_bar"]),
        rod=m.get("inertia", "rod") == "rod",
        ee_offset=float(ee.get("offset", 0.0)), ee_mass=float(ee.get("mass", 0.0)), ee_inertia=float(ee.get("inertia", 0.0)),
        k_left=_per(sp["k_left"], n), k_right=_per(sp["k_right"], n),
        free_left=_per(sp.get("free_length_left", free), n), free_right=_per(sp.get("free_length_right", free), n),
        f_v=float(d.get("friction", {}).get("f_v", 0.0)),
        armature=float(act.get("motor_inertia", 0.0)) * (float(act.get("gear_ratio", 1.0)) / float(act["drum_radius"])) ** 2,
        f_max=None if act.get("f_max") is None else float(act["f_max"]),
    )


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


def _segment_sites(case: str, i: int) -> tuple[str, str] | None:
    """The tips a cable joins across joint i (1-based): side A-C / B-D, diagonal B-C / A-D (as drawn by plots.py)."""
    below, above = f"t{i - 1}", f"t{i}"
    return {
        "a": (f"{below}_left", f"{above}_left"),
        "c": (f"{below}_left", f"{above}_left"),
        "b": (f"{below}_right", f"{above}_right"),
        "c'": (f"{below}_right", f"{above}_right"),
        "d": (f"{below}_right", f"{above}_left"),
        "d'": (f"{below}_left", f"{above}_right"),
    }.get(case)


def to_mjcf(
    robot: Robot,
    *,
    timestep: float = 2e-4,
    integrator: str = "RK4",
    pulleys: str = "wrap",
    wall: Any = None,
    obstacle: Sequence[float] | None = None,
    tolerance: float = 1e-12,
    visual: bool = True,
) -> str:
    """The robot as an MJCF document (a string to give ``mujoco.MjModel.from_xml_string``).

    ``timestep`` [s] and ``integrator`` ("RK4", "Euler", "implicit", "implicitfast") set
    MuJoCo's step; the loop constraints are as stiff as MuJoCo allows: ``solref`` =
    (2 timestep, 1), the smallest time constant MuJoCo accepts, and ``solimp`` = 0.9999,
    its largest impedance, solved by Newton to ``tolerance``. ``pulleys``: "wrap" (seed 003
    Eqs. 3-6) or "ignore" (the r = 0 law; see the module's notes). ``wall``: an x position [m] or an
    :class:`xjoint.Wall` (a plane the end-effector sphere touches at the wall's
    position, its stiffness and damping as MuJoCo's direct ``solref``). ``obstacle``:
    (x, y, radius) [m] of a fixed round obstacle (a cylinder across the plane) that the bars
    (capsules of radius 4 mm) and the end effector touch (seed 001 §5.3). ``visual``: capsules
    for the bars (massless; they touch nothing but an obstacle).
    """
    p = _params(robot)
    if not (isinstance(timestep, (int, float)) and math.isfinite(timestep) and timestep > 0):
        raise MujocoError(f"timestep: must be a positive number of seconds, got {timestep!r}")
    if integrator not in INTEGRATORS:
        raise MujocoError(f"integrator: unknown integrator {integrator!r}; use one of {', '.join(INTEGRATORS)}")
    if pulleys not in PULLEY_MODES:
        raise MujocoError(f"pulleys: unknown mode {pulleys!r}; use one of {', '.join(PULLEY_MODES)}")
    if robot.pulley_contact_model != "wrapped":
        raise MujocoError(f"geometry.pulley_contact: the MuJoCo export models the papers' wrapped pulleys only, got "
                          f"{robot.pulley_contact_model!r} (a taut cable's length couples the joints it crosses)")
    if not (isinstance(tolerance, (int, float)) and tolerance > 0 and math.isfinite(tolerance)):
        raise MujocoError(f"tolerance: must be a positive number, got {tolerance!r}")
    wall_args = _wall_args(wall)
    if obstacle is not None:
        ob = np.asarray(obstacle, dtype=float)
        if ob.shape != (3,) or not np.all(np.isfinite(ob)) or ob[2] <= 0:
            raise MujocoError(f"obstacle: expected (x, y, radius) [m] with a radius > 0, got {obstacle!r}")
    # the bars' capsules touch an obstacle only (contype 0, conaffinity 2 against the obstacle's contype 2)
    bar_contact = f' size="{_num(0.004)}"' + (' contype="0" conaffinity="2"' if obstacle is not None else "")
    drawn = visual or obstacle is not None
    n, L, b, h0 = p.n, p.L, p.b, p.h0
    cables = robot.cables
    # with pulleys a cable is a spatial tendon with a wrap plus a fixed tendon of the terms linear in the hinges
    wrap = pulleys == "wrap" and p.r > 0.0
    # ... which cannot carry the motor's inertia as tendon armature: each motor is then a slide
    # joint of its own, tied to its cable's length by an equality
    motor_dofs = wrap and p.armature > 0.0
    # the tips whose pulley a cable wraps at its attachment joint (cases a, b): (tip index k, side)
    wraps = {(c.attach, "left" if c.cases[c.attach] == "a" else "right") for c in cables} if wrap else set()
    bar = 0.004  # capsule radius of the drawn bars [m]
    solref = f'solref="{_vec(2.0 * timestep, 1.0)}" solimp="0.9999 0.9999 0.001 0.5 2"'

    def mass(m: float) -> str:
        return _num(max(m, _TINY))

    def inertia(m: float, length: float) -> str:
        # only I_zz acts (every hinge is about z); MuJoCo needs three positive principal values
        i = max(m * length * length / 12.0 if p.rod else 0.0, _TINY)
        return _vec(i, i, i)

    out: list[str] = []
    w = out.append

    def pulley_elements(k: int, ind: str) -> None:
        """The pulleys of tip bar k (0: the base), and where a cable ends on one, its wrap sites."""
        if p.r <= 0:
            return
        for side, x in (("left", -b / 2), ("right", b / 2)):
            w(f'{ind}<geom name="p{k}_{side}" type="cylinder" pos="{_vec(x, 0, 0)}" size="{_vec(p.r, 0.002)}"'
              f' rgba="0.7 0.6 0.2 1"/>')
            if (k, side) in wraps:
                # the cable leaves the pulley at its bottom point along the tangent (away from the
                # pulley's side), and wraps it on the outer side: the arc stays within (0, pi) for |alpha| < 90 deg
                out_dir = 1.0 if side == "left" else -1.0
                w(f'{ind}<site name="p{k}_{side}_in" pos="{_vec(x + out_dir * 3 * p.r, -p.r, 0)}"/>')
                w(f'{ind}<site name="p{k}_{side}_side" pos="{_vec(x - out_dir * 1.5 * p.r, -1.5 * p.r, 0)}"/>')

    w(f"<mujoco model={quoteattr(robot.name)}>")
    w(f"  <!-- exported by xjoint.mujoco.to_mjcf from {robot.name}: {n} X-joints, {robot.n_cables} cables;"
      f" qpos = 0 is the straight pose alpha = 0 -->")
    w('  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>')
    w(f'  <option timestep="{_num(timestep)}" integrator="{integrator}" solver="Newton" tolerance="{_num(tolerance)}"'
      f' iterations="100" ls_iterations="50" cone="elliptic" gravity="{_vec(p.gravity[0], p.gravity[1], 0.0)}">')
    w('    <flag energy="enable"/>')
    w("  </option>")
    w("  <visual><global offwidth=\"800\" offheight=\"800\"/><headlight ambient=\"0.5 0.5 0.5\"/></visual>")
    w("  <asset><texture type=\"skybox\" builtin=\"flat\" rgb1=\"1 1 1\" rgb2=\"1 1 1\" width=\"8\" height=\"8\"/></asset>")
    w("  <default>")
    w('    <geom contype="0" conaffinity="0" group="1" rgba="0.25 0.25 0.3 1"/>')
    w('    <site size="0.002" rgba="0.8 0.2 0.2 1"/>')
    w("  </default>")
    w("  <worldbody>")
    w('    <light pos="0 0 2" dir="0 0 -1" directional="true"/>')
    if wall_args is not None:
        pos, sign, k, c, mu = wall_args
        # the plane is shifted by the contact sphere's radius, so that contact starts with the end-effector point at x = pos
        w(f'    <geom name="wall" type="plane" size="0.5 0.5 0.01" pos="{_vec(pos - sign * 0.002, 0.0, 0.0)}"'
          f' zaxis="{_vec(sign, 0.0, 0.0)}" contype="1" conaffinity="1" condim="{3 if mu > 0 else 1}"'
          f' friction="{_vec(mu, 0.005, 0.0001)}" solref="{_vec(-k, -c)}" solimp="0.9999 0.9999 0.001 0.5 2"'
          f' rgba="0.6 0.6 0.6 0.5"/>')
    if obstacle is not None:
        ox, oy, radius = (float(v) for v in obstacle)
        w(f'    <geom name="obstacle" type="cylinder" pos="{_vec(ox, oy, 0.0)}" size="{_vec(radius, 0.05)}"'
          f' contype="2" conaffinity="1" condim="1" solref="0.002 1.0" solimp="0.9999 0.9999 0.001 0.5 2"'
          f' rgba="0.8 0.4 0.3 0.6"/>')
    half = 0.5 * p.base_angle
    w(f'    <body name="base" quat="{_vec(math.cos(half), 0.0, 0.0, math.sin(half))}">')
    if visual:
        w(f'      <geom type="capsule" fromto="{_vec(-b / 2, 0, 0, b / 2, 0, 0)}" size="{_num(bar)}"/>')
    w(f'      <site name="t0_left" pos="{_vec(-b / 2, 0, 0)}"/>')
    w(f'      <site name="t0_right" pos="{_vec(b / 2, 0, 0)}"/>')
    pulley_elements(0, "      ")
    damping = f' damping="{_num(p.f_v)}"' if p.f_v > 0 else ""
    closing: list[str] = []
    for i in range(1, n + 1):
        ind = "      " + "    " * (i - 1)
        k = i - 1
        w(f'{ind}<body name="j{i}_right">')
        w(f'{ind}  <joint name="j{i}_right" type="hinge" axis="0 0 1" pos="{_vec(b / 2, 0, 0)}"{damping}/>')
        w(f'{ind}  <inertial pos="{_vec(0, h0 / 2, 0)}" mass="{mass(p.m_right[k])}" diaginertia="{inertia(p.m_right[k], L)}"/>')
        if drawn:
            w(f'{ind}  <geom type="capsule" fromto="{_vec(b / 2, 0, 0.006, -b / 2, h0, 0.006)}" {bar_contact}/>')
        w(f"{ind}</body>")
        w(f'{ind}<body name="j{i}_left">')
        w(f'{ind}  <joint name="j{i}_left" type="hinge" axis="0 0 1" pos="{_vec(-b / 2, 0, 0)}"{damping}/>')
        w(f'{ind}  <inertial pos="{_vec(0, h0 / 2, 0)}" mass="{mass(p.m_left[k])}" diaginertia="{inertia(p.m_left[k], L)}"/>')
        if drawn:
            w(f'{ind}  <geom type="capsule" fromto="{_vec(-b / 2, 0, -0.006, b / 2, h0, -0.006)}" {bar_contact}/>')
        w(f'{ind}  <body name="j{i}_top" pos="{_vec(0, h0, 0)}">')
        w(f'{ind}    <joint name="j{i}_top" type="hinge" axis="0 0 1" pos="{_vec(b / 2, 0, 0)}"{damping}/>')
        m_top, com_y, i_top = p.m_top, 0.0, (p.m_top * b * b / 12.0 if p.rod else 0.0)
        if i == n and (p.ee_mass > 0 or p.ee_inertia > 0):
            # the end-effector body is lumped into the last top bar (exact: it is welded to it)
            m_total = p.m_top + p.ee_mass
            com_y = p.ee_mass * p.ee_offset / m_total if m_total > 0 else 0.0
            i_top = i_top + p.m_top * com_y**2 + p.ee_inertia + p.ee_mass * (p.ee_offset - com_y) ** 2
            m_top = m_total
        i_top = max(i_top, _TINY)
        w(f'{ind}    <inertial pos="{_vec(0, com_y, 0)}" mass="{mass(m_top)}" diaginertia="{_vec(i_top, i_top, i_top)}"/>')
        if drawn:
            w(f'{ind}    <geom type="capsule" fromto="{_vec(-b / 2, 0, 0, b / 2, 0, 0)}" {bar_contact}/>')
        pulley_elements(i, ind + "    ")
        w(f'{ind}    <site name="t{i}_left" pos="{_vec(-b / 2, 0, 0)}"/>')
        w(f'{ind}    <site name="t{i}_right" pos="{_vec(b / 2, 0, 0)}"/>')
        if i == n:
            w(f'{ind}    <body name="end_effector" pos="{_vec(0, p.ee_offset, 0)}">')
            w(f'{ind}      <site name="ee" pos="0 0 0" size="0.004" rgba="0.1 0.5 0.9 1"/>')
            if wall_args is not None or obstacle is not None:
                mu = 0.0 if wall_args is None else wall_args[4]
                w(f'{ind}      <geom name="ee_contact" type="sphere" size="0.002" contype="1" conaffinity="1"'
                  f' condim="{3 if mu > 0 else 1}" friction="{_vec(mu, 0.005, 0.0001)}" rgba="0.1 0.5 0.9 1"/>')
            w(f"{ind}    </body>")
        closing.append(f"{ind}  </body>\n{ind}</body>")
    for tags in reversed(closing):
        w(tags)
    w("    </body>")
    if motor_dofs:
        for j in range(len(cables)):
            # the motor of cable j, reflected to the cable: x = -(l - l(alpha = 0)) = (r_d / R) theta
            # (seed 003 Eq. 20), mass I_a (R / r_d)^2; it slides along z from the origin, where
            # gravity neither acts nor stores energy
            w(f'    <body name="motor{j}">')
            w(f'      <joint name="motor{j}" type="slide" axis="0 0 1"/>')
            w(f'      <inertial pos="0 0 0" mass="{_num(p.armature)}" diaginertia="{_vec(*(3 * [p.armature]))}"/>')
            w("    </body>")
    w("  </worldbody>")
    w("  <equality>")
    for i in range(1, n + 1):
        # C, the right bar's top tip, in the right bar's frame (= joint i's frame at qpos = 0)
        w(f'    <connect name="j{i}_pivot_c" body1="j{i}_right" body2="j{i}_top" anchor="{_vec(-b / 2, h0, 0)}" {solref}/>')
    if motor_dofs:
        for j in range(len(cables)):
            # (motor + pulley terms) - its value at qpos0 = -(spatial cable - its value at qpos0)
            w(f'    <tendon name="cable{j}_drive" tendon1="cable{j}_motor" tendon2="cable{j}" polycoef="0 -1 0 0 0" {solref}/>')
    w("  </equality>")
    w("  <tendon>")
    for i in range(1, n + 1):
        k = i - 1
        for side, kk, l0 in (("left", p.k_left[k], p.free_left[k]), ("right", p.k_right[k], p.free_right[k])):
            if kk > 0:
                w(f'    <spatial name="spring{i}_{side}" stiffness="{_num(kk)}" springlength="{_num(l0)}" width="0.001"'
                  f' rgba="0.2 0.6 0.2 1">')
                w(f'      <site site="t{k}_{side}"/><site site="t{i}_{side}"/>')
                w("    </spatial>")
        if p.f_v > 0:
            w(f'    <fixed name="pivot{i}_c" damping="{_num(p.f_v)}">')
            w(f'      <joint joint="j{i}_left" coef="1"/><joint joint="j{i}_top" coef="1"/><joint joint="j{i}_right" coef="-1"/>')
            w("    </fixed>")
    for j, cable in enumerate(cables):
        sites: list[str] = []
        for i, case in enumerate(cable.cases, start=1):
            seg = _segment_sites(case, i)
            if seg is None:
                break
            for s in seg:
                if not sites or sites[-1] != s:
                    sites.append(s)
        path = [f'<site site="{s}"/>' for s in sites]
        if wrap:
            # seed 003 Eqs. 3-4 at the attachment joint: from a site fixed on the pulley's body, around
            # the pulley on the cable's side, to the attachment tip (the arc holds -+ r alpha / 2 - r atan(t / r))
            k, side = cable.attach, ("left" if cable.cases[cable.attach] == "a" else "right")
            path = path[:-1] + [f'<site site="p{k}_{side}_in"/>',
                                f'<geom geom="p{k}_{side}" sidesite="p{k}_{side}_side"/>', path[-1]]
        arm = f' armature="{_num(p.armature)}"' if p.armature > 0 and not motor_dofs else ""
        w(f"    <!-- cable {j}: {_comment(cable.name)}, route {' '.join(cable.route)} -->")
        w(f'    <spatial name="cable{j}"{arm} width="0.001" rgba="0.2 0.3 0.9 1">')
        w("      " + "".join(path))
        w("    </spatial>")
        if wrap:
            terms = _pulley_terms(cable.cases, p.r)
            if terms:
                w(f'    <fixed name="cable{j}_pulleys">')
                w("      " + "".join(f'<joint joint="{jn}" coef="{_num(cf)}"/>' for jn, cf in terms))
                w("    </fixed>")
            if motor_dofs:
                w(f'    <fixed name="cable{j}_motor">')
                w("      " + "".join(f'<joint joint="{jn}" coef="{_num(cf)}"/>' for jn, cf in terms + [(f"motor{j}", 1.0)]))
                w("    </fixed>")
    w("  </tendon>")
    w("  <actuator>")
    limit = f' ctrlrange="0 {_num(p.f_max)}"' if p.f_max is not None else ' ctrlrange="0 1e9"'
    for j, cable in enumerate(cables):
        if motor_dofs:  # the tension drives the motor, which pulls the cable through the equality
            w(f'    <motor name="cable{j}" joint="motor{j}" gear="1"{limit}/>')
            continue
        w(f'    <motor name="cable{j}" tendon="cable{j}" gear="-1"{limit}/>')
        if wrap and _pulley_terms(cable.cases, p.r):
            w(f'    <motor name="cable{j}_pulleys" tendon="cable{j}_pulleys" gear="-1"{limit}/>')
    w("  </actuator>")
    w("  <sensor>")
    w('    <force name="ee_force" site="ee"/>')
    w('    <torque name="ee_torque" site="ee"/>')
    w('    <framepos name="ee_pos" objtype="site" objname="ee"/>')
    w("  </sensor>")
    w("</mujoco>")
    return "\n".join(out) + "\n"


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


class MujocoRobot:
    """An xjoint robot and its MuJoCo model, with the exact state conversion.

    ``MujocoRobot(robot, **options)`` exports the robot with :func:`to_mjcf` (same keywords)
    and loads it; ``model`` is the ``mujoco.MjModel``, ``xml`` the MJCF text.

    >>> import numpy as np, xjoint
    >>> mj = MujocoRobot(xjoint.Robot.preset("2j2c"))
    >>> a = np.array([0.3, -0.2])
    >>> bool(np.allclose(mj.alpha(mj.qpos(a)), a, atol=1e-15))
    True
    """

    def __init__(self, robot: Robot, **options: Any):
        mujoco = _mujoco()
        self.robot = robot
        self.options = dict(options)
        self.xml = to_mjcf(robot, **options)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        m = self.model
        n = robot.n_joints

        def jid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name))

        self._qadr = np.array([[m.jnt_qposadr[jid(f"j{i}_{s}")] for s in ("left", "top", "right")] for i in range(1, n + 1)])
        self._vadr = np.array([[m.jnt_dofadr[jid(f"j{i}_{s}")] for s in ("left", "top", "right")] for i in range(1, n + 1)])
        self._phi0 = np.array([g["phi"][0] for g in robot.joint_geometry(np.zeros(n))])
        motors = [jid(f"motor{j}") for j in range(robot.n_cables)]
        self._motor_q = np.array([m.jnt_qposadr[k] for k in motors if k >= 0], dtype=int)
        self._motor_v = np.array([m.jnt_dofadr[k] for k in motors if k >= 0], dtype=int)
        self._lengths_at_zero = robot.cable_lengths(np.zeros(n))
        self._base_angle = _params(robot).base_angle

        def tid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, name))

        def aid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name))

        self.cable_tendons = [tid(f"cable{j}") for j in range(robot.n_cables)]
        self.pulley_tendons = [tid(f"cable{j}_pulleys") for j in range(robot.n_cables)]
        # per actuator, the cable it belongs to (the tension is its control)
        self._actuator_cable = np.full(m.nu, -1, dtype=int)
        for j in range(robot.n_cables):
            for name in (f"cable{j}", f"cable{j}_pulleys"):
                a = aid(name)
                if a >= 0:
                    self._actuator_cable[a] = j
        self.ee_site = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "ee"))
        data = mujoco.MjData(m)
        mujoco.mj_forward(m, data)
        self._length_offset = self._raw_lengths(data) - robot.cable_lengths(np.zeros(n))

    # ---- state conversion ------------------------------------------------
    def _alpha_checked(self, alpha: ArrayLike, name: str = "alpha") -> Array:
        a = np.asarray(alpha, dtype=float)
        if a.shape != (self.robot.n_joints,):
            raise MujocoError(f"{name}: expected {self.robot.n_joints} values, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise MujocoError(f"{name}: must be finite")
        return a

    def _phi(self, alpha: Array) -> Array:
        """phi, phi', phi'' per joint, shape (n, 3), from xjoint's joint geometry."""
        return np.array([g["phi"] for g in self.robot.joint_geometry(alpha)])

    def qpos(self, alpha: ArrayLike) -> Array:
        """MuJoCo's qpos at joint angles alpha: q_left = phi - phi(0), q_top = q_right = alpha - q_left."""
        a = self._alpha_checked(alpha)
        q_left = self._phi(a)[:, 0] - self._phi0
        q = np.zeros(self.model.nq)
        q[self._qadr[:, 0]] = q_left
        q[self._qadr[:, 1]] = a - q_left
        q[self._qadr[:, 2]] = a - q_left
        if self._motor_q.size:  # the motors (r > 0 with motor inertia): x = -(l - l(0))
            q[self._motor_q] = -(self.robot.cable_lengths(a) - self._lengths_at_zero)
        return q

    def tangent(self, alpha: ArrayLike) -> Array:
        """G = d qvel / d alpha_dot, shape (nv, n): qvel = G alpha_dot on the loop constraints."""
        a = self._alpha_checked(alpha)
        d1 = self._phi(a)[:, 1]
        g = np.zeros((self.model.nv, self.robot.n_joints))
        idx = np.arange(self.robot.n_joints)
        g[self._vadr[:, 0], idx] = d1
        g[self._vadr[:, 1], idx] = 1.0 - d1
        g[self._vadr[:, 2], idx] = 1.0 - d1
        if self._motor_v.size:  # x_dot = Z^T alpha_dot
            g[self._motor_v, :] = self.robot.cable_matrix(a).T
        return g

    def qvel(self, alpha: ArrayLike, alpha_dot: ArrayLike) -> Array:
        """MuJoCo's qvel at (alpha, alpha_dot)."""
        return self.tangent(alpha) @ self._alpha_checked(alpha_dot, "alpha_dot")

    def qacc_bias(self, alpha: ArrayLike, alpha_dot: ArrayLike) -> Array:
        """G_dot alpha_dot: qacc = G alpha_ddot + G_dot alpha_dot on the loop constraints."""
        a = self._alpha_checked(alpha)
        v = self._alpha_checked(alpha_dot, "alpha_dot")
        d2 = self._phi(a)[:, 2] * v * v
        out = np.zeros(self.model.nv)
        out[self._vadr[:, 0]] = d2
        out[self._vadr[:, 1]] = -d2
        out[self._vadr[:, 2]] = -d2
        if self._motor_v.size:  # x_ddot = Z^T alpha_ddot + Z_dot^T alpha_dot
            out[self._motor_v] = self.robot.evaluate(a, v).z_dot_t_alpha_dot
        return out

    def alpha(self, qpos: ArrayLike) -> Array:
        """Joint angles from qpos: the angle of each top bar on its base bar, q_left + q_top."""
        q = np.asarray(qpos, dtype=float)
        return np.asarray(q[self._qadr[:, 0]] + q[self._qadr[:, 1]])

    def alpha_dot(self, qvel: ArrayLike) -> Array:
        v = np.asarray(qvel, dtype=float)
        return np.asarray(v[self._vadr[:, 0]] + v[self._vadr[:, 1]])

    # ---- data ------------------------------------------------------------
    def make_data(self, alpha: ArrayLike | None = None, alpha_dot: ArrayLike | None = None) -> Any:
        """A new ``mujoco.MjData`` at (alpha, alpha_dot) (default straight, at rest), forwarded."""
        mujoco = _mujoco()
        data = mujoco.MjData(self.model)
        n = self.robot.n_joints
        self.set_state(data, np.zeros(n) if alpha is None else alpha, np.zeros(n) if alpha_dot is None else alpha_dot)
        return data

    def set_state(self, data: Any, alpha: ArrayLike, alpha_dot: ArrayLike) -> None:
        """Writes qpos, qvel of (alpha, alpha_dot) into ``data`` and runs ``mj_forward``."""
        data.qpos[:] = self.qpos(alpha)
        data.qvel[:] = self.qvel(alpha, alpha_dot)
        _mujoco().mj_forward(self.model, data)

    def set_tensions(self, data: Any, tensions: ArrayLike) -> None:
        """The cable tensions [N] as the controls of the cables' motors."""
        f = np.asarray(tensions, dtype=float)
        if f.shape != (self.robot.n_cables,):
            raise MujocoError(f"tensions: expected {self.robot.n_cables} values, got shape {f.shape}")
        data.ctrl[:] = f[self._actuator_cable]

    def _raw_lengths(self, data: Any) -> Array:
        out = np.array([data.ten_length[t] for t in self.cable_tendons])
        for j, t in enumerate(self.pulley_tendons):
            if t >= 0:
                out[j] += data.ten_length[t]
        return out

    def cable_lengths(self, data: Any) -> Array:
        """Variable part of each cable length as xjoint counts it (spatial plus pulley tendon,
        less the constant segments), after ``mj_forward`` (or a step)."""
        return self._raw_lengths(data) - self._length_offset

    def cable_jacobian(self, data: Any) -> Array:
        """d l / d qvel of every cable (rows: cables), from MuJoCo's tendon Jacobians."""
        ten_j = _tendon_jacobian(self.model, data)
        out = np.array([ten_j[t] for t in self.cable_tendons])
        for j, t in enumerate(self.pulley_tendons):
            if t >= 0:
                out[j] += ten_j[t]
        return out

    def end_effector(self, data: Any) -> Array:
        """[x, y, gamma] of the end-effector site; gamma, the angle of its frame, not wrapped to
        (-pi, pi] (the base angle plus the turns of the top bars, as xjoint counts it)."""
        pos = np.asarray(data.site_xpos[self.ee_site])
        mat = np.asarray(data.site_xmat[self.ee_site]).reshape(3, 3)
        turns = self._base_angle + float(np.sum(self.alpha(data.qpos)))
        frame = math.atan2(mat[1, 0], mat[0, 0])
        return np.array([pos[0], pos[1], frame + 2.0 * math.pi * round((turns - frame) / (2.0 * math.pi))])

    def state(self, data: Any) -> tuple[Array, Array]:
        """(alpha, alpha_dot) of ``data``."""
        return self.alpha(data.qpos), self.alpha_dot(data.qvel)

    # ---- the model's own dynamics on the constraint manifold ---------------
    def reduced(self, data: Any, alpha: ArrayLike, alpha_dot: ArrayLike) -> tuple[Array, Array]:
        """(M_alpha, tau) of MuJoCo's model at the state of ``data`` (set by :meth:`set_state`
        at alpha, alpha_dot), projected on the loop constraints: M_alpha = G^T M G and
        tau = G^T (qfrc_actuator + qfrc_passive + qfrc_applied - qfrc_bias - M G_dot alpha_dot),
        so that M_alpha alpha_ddot = tau is MuJoCo's model with rigid loops."""
        mujoco = _mujoco()
        nv = self.model.nv
        full = np.zeros((nv, nv))
        if hasattr(data, "qM"):  # MuJoCo 3: mj_fullM(m, dst, qM)
            mujoco.mj_fullM(self.model, full, data.qM)
        else:
            mujoco.mj_fullM(self.model, data, full)
        g = self.tangent(alpha)
        force = np.asarray(data.qfrc_actuator) + np.asarray(data.qfrc_passive) + np.asarray(data.qfrc_applied) \
            - np.asarray(data.qfrc_bias)
        tau = g.T @ (force - full @ self.qacc_bias(alpha, alpha_dot))
        return g.T @ full @ g, tau


def _tendon_jacobian(model: Any, data: Any) -> Array:
    """The tendon Jacobians as a dense (ntendon, nv) array (MuJoCo keeps them sparse, rows by model.ten_J_*)."""
    values = np.asarray(data.ten_J)
    if values.size == model.ntendon * model.nv and not hasattr(model, "ten_J_colind"):
        return values.reshape(model.ntendon, model.nv)
    out = np.zeros((model.ntendon, model.nv))
    for t in range(model.ntendon):
        adr, nnz = int(model.ten_J_rowadr[t]), int(model.ten_J_rownnz[t])
        out[t, model.ten_J_colind[adr:adr + nnz]] = values[adr:adr + nnz]
    return out


def forward_dynamics(mj: MujocoRobot, alpha: ArrayLike, alpha_dot: ArrayLike, tensions: ArrayLike,
                     f_ext: ArrayLike | None = None) -> Array:
    """alpha_ddot of MuJoCo's model with rigid loops (:meth:`MujocoRobot.reduced`), the
    tensions on the cables' motors and ``f_ext`` = [f_x, f_y(, m_z)] on the end-effector site."""
    mujoco = _mujoco()
    data = mujoco.MjData(mj.model)
    mj.set_tensions(data, tensions)
    if f_ext is not None:
        fe = np.asarray(f_ext, dtype=float)
        if fe.shape not in ((2,), (3,)):
            raise MujocoError(f"f_ext: expected [f_x, f_y] or [f_x, f_y, m_z], got shape {fe.shape}")
        data.qpos[:] = mj.qpos(alpha)
        mujoco.mj_kinematics(mj.model, data)
        mujoco.mj_comPos(mj.model, data)
        body = int(mj.model.site_bodyid[mj.ee_site])
        torque = np.array([0.0, 0.0, fe[2] if fe.shape == (3,) else 0.0])
        qfrc = np.zeros(mj.model.nv)
        mujoco.mj_applyFT(mj.model, data, np.array([fe[0], fe[1], 0.0]), torque, data.site_xpos[mj.ee_site], body, qfrc)
        data.qfrc_applied[:] = qfrc
    mj.set_state(data, alpha, alpha_dot)
    m_a, tau = mj.reduced(data, alpha, alpha_dot)
    return np.asarray(np.linalg.solve(m_a, tau))


class Plant:
    """MuJoCo as the plant of a closed loop: the robot's MJCF model (:func:`to_mjcf`, same
    keywords, ``wall`` included) stepped at its ``timestep`` with the cable tensions held
    (zero-order hold) between two :meth:`step` calls.

    >>> import xjoint
    >>> plant = Plant(xjoint.Robot.preset("2j2c"))
    >>> plant.reset([0.2, 0.1])
    >>> plant.step([0.0, 0.0], 0.01)
    >>> round(plant.time, 6), plant.alpha.shape
    (0.01, (2,))
    """

    def __init__(self, robot: Robot, **options: Any):
        self.mj = MujocoRobot(robot, **options)
        self.robot = robot
        self.model = self.mj.model
        self.data = self.mj.make_data()
        mujoco = _mujoco()
        self._ee_geom = int(mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "ee_contact"))

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, alpha: ArrayLike, alpha_dot: ArrayLike | None = None) -> None:
        """Back to time 0 at (alpha, alpha_dot) (default at rest), no tension."""
        _mujoco().mj_resetData(self.model, self.data)
        n = self.robot.n_joints
        self.mj.set_state(self.data, alpha, np.zeros(n) if alpha_dot is None else alpha_dot)

    def step(self, tensions: ArrayLike, duration: float) -> None:
        """Holds ``tensions`` [N] for ``duration`` [s] (a whole number of MuJoCo steps)."""
        if not (math.isfinite(duration) and duration >= 0):
            raise MujocoError(f"duration: must be a finite time >= 0 [s], got {duration}")
        steps = int(round(duration / self.timestep))
        if abs(steps * self.timestep - duration) > 1e-9 * max(duration, 1.0):
            raise MujocoError(f"duration: {duration} s is not a whole number of MuJoCo steps of {self.timestep} s")
        self.mj.set_tensions(self.data, tensions)
        if steps:
            _mujoco().mj_step(self.model, self.data, steps)
        if not np.all(np.isfinite(self.data.qpos)):
            raise MujocoError(f"plant: MuJoCo's state is not finite at t = {self.time:.4f} s (diverged)")

    @property
    def alpha(self) -> Array:
        return self.mj.alpha(self.data.qpos)

    @property
    def alpha_dot(self) -> Array:
        return self.mj.alpha_dot(self.data.qvel)

    @property
    def ee(self) -> Array:
        return self.mj.end_effector(self.data)

    def contact_force(self) -> Array:
        """[f_x, f_y] of the contacts on the end effector (the wall's push), world frame [N]."""
        mujoco = _mujoco()
        total = np.zeros(3)
        out = np.zeros(6)
        for i in range(self.data.ncon):
            con = self.data.contact[i]
            geoms = (int(con.geom[0]), int(con.geom[1])) if hasattr(con, "geom") else (int(con.geom1), int(con.geom2))
            if self._ee_geom not in geoms:
                continue
            mujoco.mj_contactForce(self.model, self.data, i, out)
            frame = np.asarray(con.frame).reshape(3, 3)
            force = frame.T @ out[:3]  # the force of geom 1 on geom 2, world frame
            total += force if geoms[1] == self._ee_geom else -force
        return total[:2]


@dataclass(frozen=True)
class MujocoRun:
    """The log of :func:`simulate`, one row per control period (as :class:`xjoint.SimResult`)."""

    t: Array
    alpha: Array
    alpha_dot: Array
    ee: Array
    tensions: Array
    """The controller's tensions [N] (MuJoCo clamps the motors to [0, f_max])."""
    f_ext: Array
    """Contact force on the end effector [N]."""
    in_contact: NDArray[np.bool_]
    q_d: Array | None = None
    """The reference of the controlled coordinates at each period (or of the joints)."""
    diagnostics: list[Any] | None = None
    """The controller's :class:`xjoint.control.Diagnostics` of each period."""

    def to_sim_result(self, robot: Robot, f_max: float | None = None) -> Any:
        """The log as an :class:`xjoint.SimResult` (what the scenario runner, the CSV writer and the
        figures take): ideal sensors (measured = true), rigid cables (cable tensions = commands
        clamped to [0, f_max], the motor angles of seed 003 Eq. 20, no elongation)."""
        from .sim import SimResult

        if self.q_d is None or self.diagnostics is None:
            raise MujocoError("to_sim_result: a run of xjoint.mujoco.simulate carries its reference and diagnostics")
        n = len(self.t)
        upper = np.inf if f_max is None else float(f_max)
        cable = np.clip(self.tensions, 0.0, upper)
        diag = self.diagnostics
        return SimResult(
            t=self.t, alpha=self.alpha, alpha_dot=self.alpha_dot, alpha_measured=self.alpha, alpha_dot_measured=self.alpha_dot,
            ee=self.ee, q_d=self.q_d, tensions=self.tensions, cable_tensions=cable,
            theta=np.array([robot.motor_angles(a) for a in self.alpha]).reshape(n, robot.n_cables),
            elongation=np.zeros((n, robot.n_cables)), f_ext=self.f_ext, f_measured=self.f_ext,
            saturated=np.array([bool(np.any(d.saturated)) for d in diag], dtype=bool),
            clamped=np.any(cable != self.tensions, axis=1), in_contact=self.in_contact,
            lam=np.array([d.lam for d in diag], dtype=float),
            min_cable=np.array([-1 if d.min_cable is None else d.min_cable for d in diag], dtype=np.int64),
            w=_padded([d.w for d in diag], n), gamma=_padded([d.gamma for d in diag], n),
            stopped=None,
        )


def _padded(rows: list[Any], n: int) -> Array:
    """Rows of varying width (w has fewer entries while a force is controlled) in one table,
    NaN where a row has no value, as the core's log."""
    width = max((len(np.atleast_1d(r)) for r in rows), default=0)
    out = np.full((n, width), np.nan)
    for k, r in enumerate(rows):
        v = np.atleast_1d(np.asarray(r, dtype=float))
        out[k, : len(v)] = v
    return out


def simulate(robot: Robot, controller: Any, reference: Any, *, duration: float, alpha0: ArrayLike | None = None,
             control_period: float = 1e-3, plant: Plant | None = None, **options: Any) -> MujocoRun:
    """Runs an xjoint controller against MuJoCo: at every control period the controller's
    :meth:`step` reads the true joint angles and rates and the contact force on the end effector
    (ideal sensors), and its tensions are held over the period while MuJoCo steps.

    ``plant``: a :class:`Plant` (else one is made from ``options``, the keywords of
    :func:`to_mjcf`). ``reference``: an :class:`xjoint.trajectory.Trajectory`. xjoint's own
    :func:`xjoint.simulate` runs its loop in the core, which takes no Python plant: this loop
    is the Python equivalent for MuJoCo (no encoder quantisation, filters or noise)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise MujocoError(f"duration: must be a positive time [s], got {duration!r}")
    if not (isinstance(control_period, (int, float)) and math.isfinite(control_period) and 0 < control_period <= duration):
        raise MujocoError(f"control_period: must be in (0, duration], got {control_period!r}")
    if not callable(reference):
        raise MujocoError(f"reference: expected a trajectory (called at t for q, q_dot, q_ddot), got {type(reference).__name__}")
    plant = Plant(robot, **options) if plant is None else plant
    if plant.robot is not robot and plant.robot.to_toml() != robot.to_toml():
        raise MujocoError("plant: made for another robot")
    n = robot.n_joints
    plant.reset(np.zeros(n) if alpha0 is None else alpha0)
    rows = int(round(duration / control_period))  # t = 0, T, ..., as xjoint.simulate logs
    log_t, log_a, log_v = np.zeros(rows), np.zeros((rows, n)), np.zeros((rows, n))
    log_ee, log_f, log_fe = np.zeros((rows, 3)), np.zeros((rows, robot.n_cables)), np.zeros((rows, 2))
    contact = np.zeros(rows, dtype=bool)
    log_qd: list[Array] = []
    diagnostics: list[Any] = []
    for k in range(rows):
        t = k * control_period
        alpha, alpha_dot = plant.alpha, plant.alpha_dot
        f_ext = plant.contact_force()
        ref = reference(t)
        tensions = controller.step(alpha, alpha_dot, ref, f_ext=f_ext, dt=control_period)
        log_t[k], log_a[k], log_v[k], log_ee[k], log_f[k], log_fe[k] = t, alpha, alpha_dot, plant.ee, tensions, f_ext
        contact[k] = bool(np.any(f_ext != 0.0))
        log_qd.append(np.atleast_1d(np.asarray(ref[0], dtype=float)))
        diagnostics.append(getattr(controller, "last", None))
        plant.step(tensions, control_period)
    return MujocoRun(log_t, log_a, log_v, log_ee, log_f, log_fe, contact, np.array(log_qd).reshape(rows, -1), diagnostics)


def render(robot: Robot, poses: Sequence[ArrayLike], *, width: int = 400, height: int = 400, wall: Any = None,
           margin: float = 1.25) -> list[NDArray[np.uint8]]:
    """Pictures of the exported robot at each joint-angle vector of ``poses``, by MuJoCo's
    offscreen renderer (``MUJOCO_GL``, default EGL), viewed square-on to the plane of motion
    with every tendon drawn (springs and cables), the same framing for all; ``wall`` as in
    :func:`to_mjcf`. Raises :class:`MujocoError` when no offscreen OpenGL context can be made."""
    mujoco = _mujoco()
    options: dict[str, Any] = {"visual": True}
    if wall is not None:
        options["wall"] = wall
    mj = MujocoRobot(robot, **options)
    poses = [np.asarray(p, dtype=float) for p in poses]
    if not poses:
        raise MujocoError("poses: give at least one pose")
    points = np.array([pt for pose in poses for joint in robot.joint_points(pose) for pt in joint]
                      + [robot.end_effector(pose)[:2] for pose in poses])
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = [points[:, 0].mean(), points[:, 1].mean(), 0.0]
    cam.distance = margin * 2.0 * max(float(np.ptp(points[:, 0])), float(np.ptp(points[:, 1])), 0.05)
    cam.azimuth, cam.elevation = 90.0, -90.0  # looking down the z axis: x to the right, y up
    scene = mujoco.MjvOption()
    scene.flags[mujoco.mjtVisFlag.mjVIS_TENDON] = 1
    try:
        renderer = mujoco.Renderer(mj.model, int(height), int(width))
    except Exception as e:
        raise MujocoError(f"render: no offscreen OpenGL context ({type(e).__name__}: {e}); set MUJOCO_GL to egl or "
                          "osmesa with Mesa installed") from None
    images = []
    try:
        for pose in poses:
            data = mj.make_data(pose)
            mujoco.mj_forward(mj.model, data)
            renderer.update_scene(data, camera=cam, scene_option=scene)
            images.append(np.asarray(renderer.render()).copy())
    finally:
        renderer.close()
    return images


@dataclass(frozen=True)
class Check:
    """One row of :func:`cross_validation`: the largest difference between xjoint and MuJoCo."""

    quantity: str
    robot: str
    difference: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return bool(self.difference <= self.tolerance)


def _relative(a: ArrayLike, b: ArrayLike) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.abs(a - b).max() / max(float(np.abs(b).max()), 1e-300))


def cross_validation(robot: Robot, *, states: int = 5, seed: int = 0, timestep: float = 2e-4) -> list[Check]:
    """xjoint against MuJoCo's own evaluation of the exported model at random states
    (alpha in [-1.2, 1.2] rad, rates in [-3, 3] rad/s, tensions in [0, 40] N, an end-effector
    force and moment in [-5, 5]): the largest differences, with the tolerances the tests hold
    them to. Then the rest pose: MuJoCo's forces there, and the drift of 0.5 s of MuJoCo from it.

    >>> import xjoint
    >>> all(c.passed for c in cross_validation(xjoint.Robot.preset("2j2c"), states=2))
    True
    """
    mujoco = _mujoco()
    mj = MujocoRobot(robot, timestep=timestep)
    m = mj.model
    rng = np.random.default_rng(seed)
    n, nc = robot.n_joints, robot.n_cables
    worst: dict[str, float] = {}

    def note(key: str, value: float) -> None:
        worst[key] = max(worst.get(key, 0.0), float(value))

    site = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, k): k for k in range(m.nsite)}
    for _ in range(states):
        alpha, alpha_dot = rng.uniform(-1.2, 1.2, n), rng.uniform(-3.0, 3.0, n)
        tensions, f_ext = rng.uniform(0.0, 40.0, nc), rng.uniform(-5.0, 5.0, 3)
        data = mj.make_data(alpha, alpha_dot)
        pts = robot.joint_points(alpha)
        tips = max(float(np.abs(data.site_xpos[site[f"t{i + j // 2}_{('left', 'right')[j % 2]}"]][:2] - pts[i][j]).max())
                   for i in range(n) for j in range(4))
        note("bar tips [m]", tips)
        note("end-effector pose [m, rad]", float(np.abs(mj.end_effector(data) - robot.end_effector(alpha)).max()))
        note("loop and motor constraints at qpos(alpha) [m]", float(np.abs(data.efc_pos[: data.nefc]).max()))
        ev = robot.evaluate(alpha, alpha_dot)
        note("cable lengths [m]", float(np.abs(mj.cable_lengths(data) - ev.lengths).max()))
        note("Z [m]", float(np.abs(-(mj.cable_jacobian(data) @ mj.tangent(alpha)).T - ev.z).max()))
        m_alpha, _ = mj.reduced(data, alpha, alpha_dot)
        note("M (relative)", _relative(m_alpha, ev.mass))
        kinetic = robot.kinetic_energy(alpha, alpha_dot)
        note("kinetic energy (relative)", abs(data.energy[1] - kinetic) / kinetic)
        potential = robot.potential_energy(alpha)
        note("potential energy [J] / max(1, |U|)", abs(data.energy[0] - potential) / max(1.0, abs(potential)))
        expected = robot.forward_dynamics(alpha, alpha_dot, tensions, f_ext)
        note("forward dynamics (relative)", _relative(forward_dynamics(mj, alpha, alpha_dot, tensions, f_ext), expected))
    rest = robot.rest_pose()
    data = mj.make_data(rest)
    note("forces at xjoint's rest pose [N m]", float(np.abs(mj.reduced(data, rest, np.zeros(n))[1]).max()))
    mujoco.mj_step(m, data, int(round(0.5 / timestep)))
    note(f"drift from the rest pose in 0.5 s at {timestep:g} s [rad]", float(np.abs(mj.alpha(data.qpos) - rest).max()))
    tolerance = {"M (relative)": 1e-9, "kinetic energy (relative)": 1e-9, "potential energy [J] / max(1, |U|)": 1e-9,
                 "forward dynamics (relative)": 1e-9, "forces at xjoint's rest pose [N m]": 1e-9}
    return [Check(key, robot.name, value, tolerance.get(key, 1e-6 if key.startswith("drift") else 1e-12))
            for key, value in worst.items()]


def rigid_trajectory_end(robot: Robot, alpha0: ArrayLike, alpha_dot0: ArrayLike, tensions: ArrayLike,
                         duration: float) -> Array:
    """alpha at ``duration`` of xjoint's own dynamics (rigid loops, tensions held), integrated
    by SciPy's DOP853 to rtol 1e-12."""
    from scipy.integrate import solve_ivp

    n = robot.n_joints
    f = np.asarray(tensions, dtype=float)

    def rhs(_t: float, y: Array) -> Array:
        return np.concatenate([y[n:], robot.forward_dynamics(y[:n], y[n:], f)])

    y0 = np.concatenate([np.asarray(alpha0, dtype=float), np.asarray(alpha_dot0, dtype=float)])
    return np.asarray(solve_ivp(rhs, (0.0, duration), y0, method="DOP853", rtol=1e-12, atol=1e-13).y[:n, -1])


def trajectory_errors(robot: Robot, alpha0: ArrayLike, alpha_dot0: ArrayLike, tensions: ArrayLike, duration: float,
                      timesteps: Sequence[float] = (2e-4, 1e-4, 5e-5)) -> list[float]:
    """The largest ``|alpha|`` difference at ``duration`` between MuJoCo (the exported model at each
    of ``timesteps``, RK4, the tensions held) and :func:`rigid_trajectory_end`."""
    mujoco = _mujoco()
    f = np.asarray(tensions, dtype=float)
    expected = rigid_trajectory_end(robot, alpha0, alpha_dot0, f, duration)
    errors = []
    for dt in timesteps:
        mj = MujocoRobot(robot, timestep=dt, visual=False)
        data = mj.make_data(alpha0, alpha_dot0)
        mj.set_tensions(data, f)
        mujoco.mj_step(mj.model, data, int(round(duration / dt)))
        errors.append(float(np.abs(mj.alpha(data.qpos) - expected).max()))
    return errors


__all__ = ["to_mjcf", "MujocoRobot", "MujocoError", "forward_dynamics", "Plant", "MujocoRun", "simulate", "Check",
           "cross_validation", "rigid_trajectory_end", "trajectory_errors", "render", "INTEGRATORS", "PULLEY_MODES"]

"""Time-domain simulation of the closed loop: the plant (rigid cables, or
elastic cables with motor dynamics, seed 003 §3.3; RK4 at a fine step), the
sensors (encoders, filtered differentiation, force noise, joint angles from
the motor encoders), the controller at its own period with zero-order hold, a
reference trajectory, a wall, a user's force or hand, joint stops, body contacts with
obstacles (``obstacles=``, ``contact=``: docs' page ``contact``): :func:`simulate`
with its options (:class:`Wall`, :class:`Hand`, :class:`JointStop`, :class:`PlantOptions`,
:class:`SensorOptions`) and its log (:class:`SimResult`, the contacts in :class:`ContactLog`).

>>> import numpy as np, xjoint
>>> from xjoint import trajectory
>>> robot = xjoint.Robot.preset("2j2c")
>>> x_end = robot.end_effector(np.radians([30.0, 30.0]))[0]
>>> run = xjoint.simulate(robot, xjoint.Pctc(robot, outputs="x"), trajectory.cycloidal([0.0], [x_end], 2.0),
...                       duration=2.5)
>>> run.stopped is None, bool(abs(run.ee[-1, 0] - x_end) < 1e-4)
(True, True)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._native import JointStop, PlantOptions, SensorOptions, Wall
from ._progress import Progress, reporter
from .errors import count
from .robot import Robot
from .trajectory import Trajectory

if TYPE_CHECKING:
    from .contact import ContactParams

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ContactLog:
    """Every penetrating body contact at each control instant of a run, one entry per contact
    (``row``: its control period); forces on the robot, normal from the obstacle to the body."""

    row: NDArray[np.int64]
    body: NDArray[np.int64]
    """The body, an index into the list ``xjoint.contact.bodies`` returns."""
    obstacle: NDArray[np.int64]
    feature: NDArray[np.int64]
    point: Array
    """Contact points on the bodies' surfaces [m], one row [x, y] per contact."""
    normal: Array
    gap: Array
    normal_velocity: Array
    tangential_velocity: Array
    normal_force: Array
    """f_n >= 0 [N]."""
    tangential_force: Array
    """f_t along t = S n (n turned by +90 degrees) [N]."""

    def force(self) -> Array:
        """The force of each contact on its body [f_x, f_y] [N]: f_n n + f_t S n."""
        t = np.column_stack([-self.normal[:, 1], self.normal[:, 0]])
        return self.normal_force[:, None] * self.normal + self.tangential_force[:, None] * t

    def on_row(self, row: int) -> np.ndarray:
        """Indices of the contacts of control period ``row``."""
        return np.flatnonzero(self.row == row)


@dataclass(frozen=True)
class Hand:
    """A user's hand pulling the end effector along ``path`` ([x, y] over time) through a spring-damper."""

    path: Trajectory
    stiffness: float = 200.0
    damping: float = 10.0


@dataclass(frozen=True)
class SimResult:
    """Time series, one row per control period."""

    t: Array
    alpha: Array
    """True joint angles [rad]."""
    alpha_dot: Array
    alpha_measured: Array
    """Joint angles given to the controller (measured or estimated)."""
    alpha_dot_measured: Array
    ee: Array
    """End-effector pose [x, y, gamma]."""
    q_d: Array
    tensions: Array
    """Motor commands from the controller [N]."""
    cable_tensions: Array
    """Tensions in the cables of the plant (elastic: seed 003 Eq. 54; rigid: commands less motor friction)."""
    theta: Array
    """Motor angles [rad] (rigid cables: seed 003 Eq. 20)."""
    elongation: Array
    """Cable elongations [m] (zero for rigid cables)."""
    f_ext: Array
    """Force on the end effector (wall and user) [N]."""
    f_measured: Array
    """Force given to the controller (sensor)."""
    saturated: NDArray[np.bool_]
    """Some tension clamped at f_max by the controller."""
    clamped: NDArray[np.bool_]
    """Some command clamped by the actuator limit of the plant."""
    in_contact: NDArray[np.bool_]
    lam: Array
    """Internal tension lambda of the tension distribution."""
    min_cable: NDArray[np.int64]
    w: Array
    """Corrected accelerations w of the controller."""
    gamma: Array
    """Torques Gamma given to the tension distribution."""
    stopped: tuple[float, str] | None
    """(time, reason) when the run stopped early (divergence), else None."""
    obstacle_forces: Array | None = None
    """The force of each obstacle on the robot, [f_x, f_y] per obstacle per row (None without body contacts)."""
    contact_power: Array | None = None
    """The power the body contacts dissipate [W] at each control instant, never positive (None without them)."""
    contacts: ContactLog | None = None
    """Every body contact at each control instant (None without body contacts)."""

    def columns(self) -> tuple[list[str], Array]:
        """Column names and the table (one row per control period) written by :meth:`to_csv`."""
        n, nc = self.alpha.shape[1], self.tensions.shape[1]
        blocks: list[tuple[str, Array]] = [
            ("t", self.t[:, None]), ("alpha", self.alpha), ("alpha_dot", self.alpha_dot),
            ("alpha_meas", self.alpha_measured), ("alpha_dot_meas", self.alpha_dot_measured),
            ("", self.ee), ("q_d", self.q_d), ("f", self.tensions), ("t_c", self.cable_tensions),
            ("theta", self.theta), ("x_c", self.elongation), ("f_ext_", self.f_ext), ("f_meas_", self.f_measured),
            ("saturated", self.saturated[:, None].astype(float)), ("clamped", self.clamped[:, None].astype(float)),
            ("in_contact", self.in_contact[:, None].astype(float)), ("lambda", self.lam[:, None]),
            ("min_cable", self.min_cable[:, None].astype(float)), ("w", self.w), ("Gamma", self.gamma),
        ]
        if self.obstacle_forces is not None and self.contact_power is not None:
            blocks += [("f_obs", self.obstacle_forces), ("contact_power", self.contact_power[:, None])]
        names: list[str] = []
        for prefix, block in blocks:
            if prefix == "":
                names += ["x", "y", "gamma"]
            elif prefix in ("f_ext_", "f_meas_"):
                names += [prefix + "x", prefix + "y"]
            elif prefix == "f_obs":
                names += [f"f_obs{i // 2}_{'xy'[i % 2]}" for i in range(block.shape[1])]
            elif prefix == "contact_power":
                names.append(prefix)
            elif block.shape[1] == 1 and prefix in ("t", "saturated", "clamped", "in_contact", "lambda", "min_cable"):
                names.append(prefix)
            else:
                names += [f"{prefix}{i}" for i in range(block.shape[1])]
        del n, nc
        return names, np.hstack([b for _, b in blocks])

    def to_csv(self, path: str) -> None:
        """Writes the log as CSV (one row per control period, a header line of column names)."""
        names, table = self.columns()
        np.savetxt(path, table, delimiter=",", header=",".join(names), comments="", fmt="%.9g")


def simulate(robot: Robot, controller: Any, reference: Trajectory, *, duration: float, alpha0: ArrayLike | None = None,
             control_period: float = 1e-3, substeps: int = 10, integrator: str = "rk4",
             force_reference: ArrayLike | None = None,
             wall: Wall | None = None, user_force: ArrayLike | None = None, hand: Hand | None = None,
             plant: PlantOptions | None = None, sensors: SensorOptions | None = None,
             max_saturated_time: float | None = None, sensor_model: Robot | None = None,
             progress: Progress = None, obstacles: Sequence[Mapping[str, Any]] | None = None,
             contact: ContactParams | None = None, force_sensor: Sequence[int] | None = None,
             obstacle_sensor: int | None = None) -> SimResult:
    """Runs ``controller`` on ``robot`` following ``reference`` (controlled coordinates,
    or joint angles for :class:`xjoint.JointCtc`) from ``alpha0`` at rest (default straight),
    the controller from its reset state (integrators at zero: the same call gives the same run).
    The plant takes ``substeps`` steps per control period with ``integrator`` "rk4" (four model
    evaluations a step) or "semi-implicit-euler" (one: velocities, then positions from the new
    velocities). ``force_reference``: desired forces of a PHFMC / supervisor.
    ``max_saturated_time``: stop when some tension stays at f_max longer than this [s].
    ``sensor_model``: the robot the sensors estimate with (motor-encoder estimate, seed 003
    Eq. 35), default the controller's own model (``controller.robot``): seed 003 Table 3 runs a
    control without pulleys, estimator included, on the robot with pulleys. Ctrl-C stops the
    run (KeyboardInterrupt); ``progress`` (True for a bar on stderr, or ``progress(done,
    total)``) follows its control periods. Body contacts (docs' page ``contact``): ``obstacles``
    (``[[obstacles]]`` tables as dicts) and ``contact`` (:class:`xjoint.contact.ContactParams`);
    either one turns them on (only ``contact``: the robot's own ``[[obstacles]]``); the log then
    has :attr:`SimResult.contacts`. The force sensor measures the end effector's force, or with
    ``obstacle_sensor`` (an obstacle's index) that obstacle's force on the robot (a load cell
    holding it: every body's contacts with it, counted once), or with ``force_sensor`` (body
    indices, :func:`xjoint.contact.bodies`) the contact force on those bodies."""
    a0 = np.zeros(robot.n_joints) if alpha0 is None else np.asarray(alpha0, dtype=float)
    fr = getattr(controller, "_f_desired", None) if force_reference is None else np.atleast_1d(np.asarray(force_reference, float))
    uf = None if user_force is None else cast("tuple[float, float]", tuple(float(v) for v in np.ravel(user_force)))
    controller._freeze_last()  # the run steps the controller's own core
    with reporter(progress, "simulation") as report:
        raw = _native.simulate(
            robot._native, controller._native, reference._native, a0, duration=duration,
            control_period=control_period, substeps=count("substeps", substeps, 1), integrator=integrator,
            force_reference=fr, wall=wall, user_force=uf,
            hand_path=None if hand is None else hand.path._native,
            hand_stiffness=0.0 if hand is None else hand.stiffness, hand_damping=0.0 if hand is None else hand.damping,
            plant=plant, sensors=sensors, max_saturated_time=max_saturated_time,
            sensor_model=(sensor_model or controller.robot)._native, progress=report,
            obstacles=None if obstacles is None else [dict(o) for o in obstacles],
            contact=None if contact is None else asdict(contact),
            force_sensor=None if force_sensor is None else [int(b) for b in force_sensor],
            obstacle_sensor=None if obstacle_sensor is None else int(obstacle_sensor))
    n, nc, rows = robot.n_joints, robot.n_cables, int(raw["rows"])

    def arr(key: str, width: int) -> Array:
        return raw[key].reshape(rows, width)  # a view of the log the core wrote (no copy)

    return SimResult(
        t=raw["t"], alpha=arr("alpha", n), alpha_dot=arr("alpha_dot", n),
        alpha_measured=arr("alpha_measured", n), alpha_dot_measured=arr("alpha_dot_measured", n), ee=arr("ee", 3),
        q_d=arr("q_d", reference._native.dim), tensions=arr("tensions", nc), cable_tensions=arr("cable_tensions", nc),
        theta=arr("theta", nc), elongation=arr("elongation", nc), f_ext=arr("f_ext", 2),
        f_measured=arr("f_measured", 2),
        saturated=raw["saturated"], clamped=raw["clamped"], in_contact=raw["in_contact"], lam=raw["lambda"],
        min_cable=raw["min_cable"], w=arr("w", int(raw["w_dim"])),
        gamma=arr("gamma", int(raw["gamma_dim"])),
        stopped=None if raw["stopped"] is None else (float(raw["stopped"][0]), str(raw["stopped"][1])),
        **_contact_fields(raw, rows, contacts_on=obstacles is not None or contact is not None),
    )


def _contact_fields(raw: dict[str, Any], rows: int, *, contacts_on: bool) -> dict[str, Any]:
    """The contact columns of a run's raw log (none when the run had no body contacts)."""
    if not contacts_on:
        return {}
    k = len(raw["contact_row"])
    log = ContactLog(
        row=raw["contact_row"], body=raw["contact_body"], obstacle=raw["contact_obstacle"],
        feature=raw["contact_feature"], point=raw["contact_point"].reshape(k, 2),
        normal=raw["contact_normal"].reshape(k, 2), gap=raw["contact_gap"],
        normal_velocity=raw["contact_normal_velocity"], tangential_velocity=raw["contact_tangential_velocity"],
        normal_force=raw["contact_normal_force"], tangential_force=raw["contact_tangential_force"])
    return {"obstacle_forces": raw["obstacle_forces"].reshape(rows, 2 * int(raw["n_obstacles"])),
            "contact_power": raw["contact_power"], "contacts": log}


__all__ = ["Wall", "Hand", "JointStop", "PlantOptions", "SensorOptions", "SimResult", "ContactLog", "simulate"]

"""Closed-loop stability: :func:`linearize` (plant + controller around an equilibrium, in
free motion, on a rigid wall or in cobot mode; continuous time or sampled at the control
period) giving a :class:`LinearModel` (state space, poles, DC gains, python-control export),
the indicators of seed 001 (:func:`indicators`: B_q, K_q, B_q'), maps over the reduced angles
(:func:`stability_map`, in the Rust core, in parallel) and along paths of equilibria
(:func:`stability_path`).

The state matrix comes from central differences of the controller's own
``output`` and ``state_derivative`` (the code that runs in simulation and in a
real-time loop), with the tension active set held; task-space CTC and PCTC also have a
closed-form linearisation (``closed_form=True``, what the maps use).

>>> import numpy as np, xjoint
>>> robot = xjoint.Robot.preset("2j2c")
>>> a = np.radians([60.0, 60.0])
>>> eq = robot.equilibrium({"x": robot.end_effector(a)[0]}, f_min=10.0, start=a)
>>> xjoint.linearize(robot, xjoint.TaskCtc(robot, outputs="x"), eq).stable
False
>>> xjoint.linearize(robot, xjoint.Pctc(robot, outputs="x"), eq).stable
True
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._deprecation import grid_in_radians, warn_renamed
from ._progress import Progress, reporter
from .errors import PythonLayerError, count
from .robot import Robot
from .sim import Wall
from .statics import Equilibrium

Array = NDArray[np.float64]


class _PolesAttribute:
    """The poles read as an attribute (``model.poles``, before ``poles()``): works as the array it
    was, with a DeprecationWarning; calling it (``model.poles()``) is the new form."""

    def __init__(self, poles: NDArray[np.complex128]):
        self._poles = poles

    def __call__(self) -> NDArray[np.complex128]:
        return self._poles

    def _old(self) -> NDArray[np.complex128]:
        warn_renamed("LinearModel.poles as an attribute", "LinearModel.poles() (python-control's name)", stacklevel=4)
        return self._poles

    def __array__(self, dtype: Any = None, copy: Any = None) -> NDArray[Any]:
        return np.asarray(self._old(), dtype=dtype)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._old(), name)

    def __getitem__(self, index: Any) -> Any:
        return self._old()[index]

    def __iter__(self) -> Any:
        return iter(self._old())

    def __len__(self) -> int:
        return len(self._old())

    def __add__(self, other: Any) -> Any:
        return self._old() + other

    def __sub__(self, other: Any) -> Any:
        return self._old() - other


@dataclass(frozen=True)
class LinearModel:
    """dx/dt = A x + B u, y = C x + D u (continuous time) or x_{k+1} = A x_k + B u_k (sampled,
    ``dt`` the control period) around an equilibrium, in deviations; the names are
    python-control's (``dt``, ``state_labels``, ``input_labels``, ``output_labels``,
    ``poles()``) and :meth:`to_control` gives its ``StateSpace``.

    States: joint angles and rates (on a wall, the n - 1 tangent coordinates ``xi`` of the
    constraint manifold), then the controller state. Inputs: the reference ``q_d<i>`` and its
    derivatives ``q_dot_d<i>``, ``q_ddot_d<i>``, the desired forces ``f_d<i>`` (PHFMC) and in
    free motion the force on the end effector ``f_ext_x``, ``f_ext_y`` (the user's hand).
    Outputs: ``x``, ``y``, ``gamma``, their rates, the tensions ``f<j>`` and on a wall the
    contact force ``f_contact`` (on the robot, along the wall normal)."""

    A: Array
    state_labels: list[str]
    dt: float | None = None
    """None for continuous time; the control period of a sampled model [s]."""
    B: Array | None = None
    C: Array | None = None
    D: Array | None = None
    input_labels: list[str] = field(default_factory=list)
    output_labels: list[str] = field(default_factory=list)
    structural_zeros: int = 0
    """Poles at 0 that belong to the setting, not to stability: in cobot mode (K_d = 0) the
    end-effector position is an integral of the user's force, one zero pole per coordinate."""
    _poles: NDArray[np.complex128] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_poles", np.linalg.eigvals(self.A))

    @property
    def poles(self) -> _PolesAttribute:
        """``poles()``: the eigenvalues of A (python-control's name). Read as an attribute it is
        the array, deprecated."""
        return _PolesAttribute(self._poles)

    @property
    def period(self) -> float | None:
        """Deprecated: :attr:`dt`."""
        warn_renamed("LinearModel.period", "LinearModel.dt")
        return self.dt

    @property
    def state_names(self) -> list[str]:
        """Deprecated: :attr:`state_labels`."""
        warn_renamed("LinearModel.state_names", "LinearModel.state_labels")
        return self.state_labels

    @property
    def input_names(self) -> list[str]:
        """Deprecated: :attr:`input_labels`."""
        warn_renamed("LinearModel.input_names", "LinearModel.input_labels")
        return self.input_labels

    @property
    def output_names(self) -> list[str]:
        """Deprecated: :attr:`output_labels`."""
        warn_renamed("LinearModel.output_names", "LinearModel.output_labels")
        return self.output_labels

    @property
    def _decisive_poles(self) -> NDArray[np.complex128]:
        if self.structural_zeros == 0:
            return self._poles
        order = np.argsort(np.abs(self._poles if self.dt is None else self._poles - 1.0))
        return self._poles[np.sort(order[self.structural_zeros:])]

    @property
    def max_real(self) -> float:
        """Largest real part of the poles (continuous time), or ``log(max |pole|) / period`` (sampled),
        the structural zero poles excluded."""
        if self.dt is None:
            return float(self._decisive_poles.real.max())
        return float(np.log(self.max_modulus) / self.dt)

    @property
    def max_modulus(self) -> float:
        """Largest modulus of the poles (the stability measure of a sampled model)."""
        return float(np.abs(self._decisive_poles).max())

    @property
    def stable(self) -> bool:
        """All poles strictly in the left half-plane (continuous) or inside the unit circle
        (sampled), with a margin of 1e-9 for the differencing noise."""
        return self.max_real < -1e-9

    def _columns(self, inputs: Sequence[str] | None, s: complex, fold: bool = True) -> tuple[Array, Array]:
        """B and D columns of the named inputs; a reference ``q_d<i>`` carries its derivatives
        (s q_d, s^2 q_d), the way the papers write G(s) from Q^d."""
        assert self.B is not None and self.D is not None
        names = self.input_labels
        if inputs is None:
            chosen = [n for n in names if not (fold and n.startswith(("q_dot_d", "q_ddot_d")))]
        else:
            chosen = list(inputs)
        bs, ds = [], []
        for name in chosen:
            if name not in names:
                raise PythonLayerError(f"inputs: unknown input {name!r} (known: {', '.join(names)})")
            k = names.index(name)
            b, d = self.B[:, k].astype(complex), self.D[:, k].astype(complex)
            if fold and re.fullmatch(r"q_d\d+", name):
                i = name[3:]
                for power, prefix in ((1, "q_dot_d"), (2, "q_ddot_d")):
                    j = names.index(prefix + i)
                    b = b + s**power * self.B[:, j]
                    d = d + s**power * self.D[:, j]
            bs.append(b)
            ds.append(d)
        return np.array(bs).T, np.array(ds).T

    def _rows(self, outputs: Sequence[str] | None) -> list[int]:
        if outputs is None:
            return list(range(len(self.output_labels)))
        for name in outputs:
            if name not in self.output_labels:
                raise PythonLayerError(f"outputs: unknown output {name!r} (known: {', '.join(self.output_labels)})")
        return [self.output_labels.index(n) for n in outputs]

    def transfer(self, s: complex, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None, *,
                 fold_reference: bool = True) -> NDArray[np.complex128]:
        """Transfer matrix C (sI - A)^-1 B + D at s (at z for a sampled model) from the named inputs
        to the named outputs (all by default). With ``fold_reference`` (continuous time) a reference
        input ``q_d<i>`` includes its derivatives (s q_d, s^2 q_d): the papers' G(s) from Q^d(s)."""
        if self.B is None or self.C is None:
            raise PythonLayerError("transfer: this model has no inputs and outputs (the closed-form model carries A only)")
        if self.dt is not None and fold_reference:
            fold_reference = False  # a sampled model takes the reference and its derivatives as held inputs
        b, d = self._columns(inputs, s, fold_reference)
        rows = self._rows(outputs)
        n = self.A.shape[0]
        g = self.C[rows] @ np.linalg.solve(s * np.eye(n) - self.A, b) + d[rows]
        return np.asarray(g)

    def dc_gain(self, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None) -> Array:
        """Static gain G(0) (G(z = 1) for a sampled model). With structural zero poles (cobot mode) it uses
        the group inverse of A, A# = (A + R L)^-1 - R L (R, L: right and left null vectors, L R = I), valid
        for outputs that do not see the zero modes (rates, forces): the cobot's velocity per unit force."""
        if self.B is None or self.C is None:
            raise PythonLayerError("dc_gain: this model has no inputs and outputs")
        b, d = self._columns(inputs, 0.0, self.dt is None)
        rows = self._rows(outputs)
        # steady state: A x + B u = 0 (continuous) or x = A x + B u (sampled, z = 1)
        a = self.A if self.dt is None else self.A - np.eye(len(self.A))
        if self.structural_zeros == 0:
            inverse = np.linalg.inv(a)
        else:
            k = self.structural_zeros
            u, _, vt = np.linalg.svd(a)
            right = vt[-k:].T
            left = u[:, -k:].T
            left = np.linalg.solve(left @ right, left)
            if np.abs(self.C[rows] @ right).max() > 1e-6 * max(1.0, np.abs(self.C).max()):
                raise PythonLayerError("dc_gain: these outputs see the structural zero poles (the gain is infinite); "
                                 "choose rates or forces")
            e = right @ left
            inverse = np.linalg.inv(a + e) - e
        return np.real(self.C[rows] @ (-inverse @ b) + d[rows])

    def to_control(self) -> Any:
        """The model as a python-control ``StateSpace`` with named signals (needs ``control``)."""
        import control

        if self.B is None:
            return control.ss(self.A, np.zeros((len(self.A), 0)), np.zeros((0, len(self.A))), np.zeros((0, 0)),
                              dt=self.dt, states=self.state_labels)
        return control.ss(self.A, self.B, self.C, self.D, dt=0 if self.dt is None else self.dt,
                          states=self.state_labels, inputs=self.input_labels, outputs=self.output_labels)


def _contact_axis(contact: Any) -> int | None:
    """None (free motion, cobot), "x" / "y" (a rigid wall normal to that axis) or a :class:`xjoint.Wall`."""
    if contact is None or contact == "cobot":
        return None
    if isinstance(contact, Wall):
        return 0
    if contact in ("x", "y"):
        return "xy".index(contact)
    raise PythonLayerError(f"contact: expected None, 'cobot', 'x', 'y' or a Wall, got {contact!r}")



def _reference_at(robot: Robot, controller: Any, alpha: Array) -> Array:
    """The reference that holds ``controller`` at the pose ``alpha``: the joint angles for a
    joint-space law, else the end-effector coordinates of its outputs there."""
    if controller._native.dim == robot.n_joints and controller.outputs == "":
        return alpha
    return robot.end_effector(alpha)[["xyg".index(c) for c in controller.outputs]]


def linearize(robot: Robot, controller: Any, equilibrium: Equilibrium | ArrayLike, contact: Any = None,
              dt: float | None = None, *, reference: Any = None, f_ext: ArrayLike | None = None,
              eps: float | None = None, substeps: int = 4, closed_form: bool = False,
              progress: Progress = None, period: float | None = None) -> LinearModel:
    """Linearises the closed loop of ``controller`` (any xjoint controller) on ``robot``
    around ``equilibrium`` (an :class:`Equilibrium` or joint angles) with zero velocity and
    zero controller state. The reference defaults to the end-effector coordinates of the
    equilibrium (or its joint angles for :class:`xjoint.JointCtc`), held constant; ``f_ext``
    defaults to the force the equilibrium was solved with.

    ``contact``: None or ``"cobot"`` (free motion; the force on the end effector is an input),
    ``"x"`` / ``"y"`` or a :class:`xjoint.Wall` (a rigid wall holding that coordinate; the
    contact force is measured and solved with the tensions). With ``dt`` (the control period
    [s]; ``period=`` is its deprecated name), the sampled closed loop over one control period
    (free motion): the controller's discrete step and the plant integrated with the tensions
    held (zero-order hold).

    ``closed_form=True`` (task-space CTC and PCTC at an :class:`Equilibrium`, free motion): the
    state matrix from M, K, D, J, Z and P in closed form instead of differencing the controller
    (what the stability maps use; the tests check that both agree). It carries A only.

    Ctrl-C stops the differenced models (KeyboardInterrupt; a sampled one with many
    ``substeps`` takes long); ``progress`` (True for a bar on stderr, or ``progress(done,
    total)``) follows their differenced columns."""
    if period is not None:
        warn_renamed("linearize(period=...)", "linearize(dt=...) (python-control's name)")
        dt = period if dt is None else dt
    if isinstance(equilibrium, Equilibrium):
        alpha0 = equilibrium.alpha
        if f_ext is None and equilibrium.f_ext is not None:
            f_ext = equilibrium.f_ext
    else:
        alpha0 = np.asarray(equilibrium, dtype=float)
    nat = controller._native
    controller._freeze_last()  # the linearisation runs the controller's own code
    k_d = getattr(controller, "k_d", None)
    if reference is None:
        reference = _reference_at(robot, controller, alpha0)
        if nat.dim != robot.n_joints or controller.outputs != "":
            rows = ["xyg".index(c) for c in controller.outputs]
            if k_d is not None and f_ext is not None:
                # the admittance at rest: K_d (q_r - q_d) = f_q with q_r = q (seed 000 Eq. 32)
                fq = np.zeros(3)
                fq[: len(np.asarray(f_ext))] = np.asarray(f_ext, dtype=float)
                kd = np.asarray(k_d, dtype=float)
                reference = reference - np.divide(fq[rows], kd, out=np.zeros(len(rows)), where=kd > 0)
    axis = _contact_axis(contact)
    if isinstance(contact, Wall):
        x_wall = robot.end_effector(alpha0)[0]
        if abs(x_wall - contact.position) > 1e-6:
            raise PythonLayerError(f"contact: the equilibrium's end effector is at x = {x_wall:.6f} m, not on the wall at "
                             f"x = {contact.position:.6f} m")
        push = 0.0 if f_ext is None else float(np.asarray(f_ext, dtype=float)[0]) * contact.normal_sign
        if push < 0.0:
            raise PythonLayerError("contact: the equilibrium's force would pull the end effector onto the wall "
                                   "(a wall only pushes)")
    q, qd, qdd, force = controller._reference(reference)
    state0 = [0.0] * nat.n_state
    structural = 0
    if k_d is not None:
        # the admittance reference at rest: K_d (q_r - q_d) = f_q (seed 000 Eq. 32), q = q_r
        rows = ["xyg".index(c) for c in controller.outputs]
        state0 = list(robot.end_effector(alpha0)[rows]) + [0.0] * (2 * len(q))
        structural = int(np.sum(np.asarray(k_d) == 0.0)) if contact is None or contact == "cobot" else 0
    fe = None if f_ext is None else np.asarray(f_ext, dtype=float).tolist()
    n = robot.n_joints
    names = [f"alpha{i}" for i in range(n)] + [f"alpha_dot{i}" for i in range(n)] + [f"z{i}" for i in range(nat.n_state)]
    if closed_form:
        if not isinstance(equilibrium, Equilibrium) or contact is not None or dt is not None:
            raise PythonLayerError("closed_form: needs an Equilibrium, free motion and continuous time")
        if f_ext is not None and np.any(np.asarray(f_ext, dtype=float) != 0.0):
            raise PythonLayerError("closed_form: the closed form holds without external force; use the differenced model")
        A = np.asarray(nat.linearize_closed_form(robot._native, alpha0.tolist(), equilibrium.tensions.tolist()))
        return LinearModel(A=A, state_labels=names)
    if dt is None:
        with reporter(progress, "linearisation") as report:
            raw = nat.state_space(robot._native, alpha0.tolist(), state0, q, qd, qdd, force=force, f_ext=fe,
                                  wall_axis=axis, eps=1e-6 if eps is None else eps, progress=report)
        A = np.asarray(raw["a"])
        return LinearModel(A=A, state_labels=raw["states"], B=np.asarray(raw["b"]), C=np.asarray(raw["c"]),
                           D=np.asarray(raw["d"]), input_labels=raw["inputs"], output_labels=raw["outputs"],
                           structural_zeros=structural)
    if axis is not None:
        raise PythonLayerError("dt: the sampled model is built in free motion (and cobot mode) only")
    with reporter(progress, "linearisation") as report:
        raw = nat.linearize_discrete(robot._native, alpha0.tolist(), state0, q, qd, qdd,
                                     period=dt, substeps=count("substeps", substeps, 1),
                                     force=force, f_ext=fe, eps=1e-7 if eps is None else eps, progress=report)
    A = np.asarray(raw["a"])
    return LinearModel(A=A, state_labels=raw["states"], dt=dt, B=np.asarray(raw["b"]), C=np.asarray(raw["c"]),
                       D=np.asarray(raw["d"]), input_labels=raw["inputs"], output_labels=raw["outputs"],
                       structural_zeros=structural)


def indicators(robot: Robot, alpha: ArrayLike, outputs: str = "x") -> dict[str, Array]:
    """B_q = J_q M^-1 T (seed 001 Eq. 27), K_q = J_q K^-1 T (Eq. 29) and
    B_q' = (P M J_q^+)^-1 P T (§4.3.1) at alpha, K at zero tension (degenerate robots)."""
    a = np.asarray(alpha, dtype=float)
    _, T = robot.metamodules()
    J = robot.jacobian(a, outputs)
    M = robot.mass_matrix(a)
    K = robot.stiffness(a, np.zeros(robot.n_cables))
    P = robot.projection(a).P
    return {
        "B_q": J @ np.linalg.solve(M, T),
        "K_q": J @ np.linalg.solve(K, T),
        "B_q_prime": np.linalg.solve(P @ M @ np.linalg.pinv(J), P @ T),
    }





def unstable_share(max_real: Array, feasible: NDArray[np.bool_]) -> float:
    """Share of the feasible points whose largest real part is > -1e-9 (NaN if none is feasible)."""
    return float(np.mean(max_real[feasible] > -1e-9)) if feasible.any() else float("nan")


STATUS_NAMES = tuple(_native.map_status_names())
"""What the codes of :attr:`StabilityMap.status` mean (index = code)."""


@dataclass(frozen=True)
class StabilityMap:
    """Max real part of the closed-loop poles over a grid of reduced angles."""

    axes: list[Array]
    """Grid values of each reduced angle [rad]."""
    max_real: Array
    """Largest real part of the poles at each grid point; NaN where ``feasible`` is False."""
    feasible: NDArray[np.bool_]
    """False where no equilibrium with tensions >= f_min exists, the controlled coordinates are at a
    singularity (J_q loses rank, e.g. y on a straight robot), or the controller cannot keep every cable
    taut there (mixed-sign null vector): those points are not stability results."""
    det_jc: Array
    """det(J_c), J_c = J_q T (seed 001 §4.3.2), for the singularity curve."""
    alpha: Array | None = None
    """Equilibrium joint angles at each grid point [rad] (NaN where not feasible), shape grid + (n,)."""
    status: NDArray[np.uint8] | None = None
    """Why each point is or is not feasible, a code of :data:`STATUS_NAMES`: 0 ok, 1 no equilibrium
    with tensions >= f_min, 2 singular controlled coordinates, 3 the controller cannot hold the
    equilibrium, 4 numerical failure."""
    evaluated: NDArray[np.bool_] | None = None
    """True at the grid points computed; False at those an adaptive map (``refine=``) filled from
    the agreeing corners of their cell (their status and stability; ``max_real``, ``det_jc`` and
    ``alpha`` interpolated between the corners)."""

    @property
    def axes_deg(self) -> list[Array]:
        """Deprecated: :attr:`axes`, in radians (degrees: ``np.degrees(m.axes[k])``)."""
        warn_renamed("StabilityMap.axes_deg", "StabilityMap.axes (radians)")
        return [np.degrees(a) for a in self.axes]

    @property
    def unstable_share(self) -> float:
        """Share of the feasible grid points that are unstable."""
        return unstable_share(self.max_real, self.feasible)

    def status_counts(self) -> dict[str, int]:
        """Number of grid points of each status, by name (see :data:`STATUS_NAMES`)."""
        if self.status is None:
            raise PythonLayerError("status_counts: this map carries no status")
        codes = np.bincount(self.status.ravel(), minlength=len(STATUS_NAMES))
        return {name: int(c) for name, c in zip(STATUS_NAMES, codes)}

    @property
    def stable(self) -> Array:
        """1 where stable, 0 where unstable, NaN where not feasible."""
        return np.where(self.feasible, (self.max_real < -1e-9).astype(float), np.nan)

    def save(self, path: str) -> None:
        """Writes the map as NPZ: axes<k> [rad], max_real, feasible, det_jc, alpha, status."""
        arrays: dict[str, Any] = {"max_real": self.max_real, "feasible": self.feasible, "det_jc": self.det_jc,
                                  **{f"axes{k}": a for k, a in enumerate(self.axes)}}
        if self.alpha is not None:
            arrays["alpha"] = self.alpha
        if self.status is not None:
            arrays["status"] = self.status
        np.savez_compressed(path, **arrays)

    def end_effector(self, robot: Robot) -> Array:
        """End-effector position [x, y] of each equilibrium (NaN where not feasible), grid + (2,)."""
        if self.alpha is None:
            raise PythonLayerError("end_effector: this map carries no equilibria")
        flat = self.alpha.reshape(-1, self.alpha.shape[-1])
        out = np.full((len(flat), 2), np.nan)
        for i, a in enumerate(flat):
            if np.all(np.isfinite(a)):
                out[i] = robot.end_effector(a)[:2]
        return out.reshape(self.alpha.shape[:-1] + (2,))


def stability_map(robot: Robot, controller: Any, *deprecated_axes_deg: list[ArrayLike],
                  axes: Sequence[ArrayLike] | None = None, outputs: str | None = None, f_min: float = 10.0,
                  progress: Progress = False, threads: int = 0, closed_form: bool = True,
                  axes_deg: list[ArrayLike] | None = None, refine: int | None = None) -> StabilityMap:
    """Stability over a grid of reduced angles alpha_R (``axes``: the grid of each, one per
    metamodule [rad]): alpha = T alpha_R for degenerate robots; for others the first joint of
    each metamodule is fixed and the rest comes from the statics (seed 001 Eq. 39, seed 000
    Eq. 52). The axes in degrees (given third without keyword, or ``axes_deg=``) are the former
    form: deprecated.

    ``controller``: an xjoint controller (or ``make_controller(robot)`` returning one); each
    thread runs its own copy. The computation runs in the Rust core, in parallel over the
    rows of the grid (``threads=0``: every core), warm-started along each row; Ctrl-C stops it,
    ``progress`` (True for a bar on stderr, or ``progress(done, total)``) follows its grid
    points. Task-space CTC and PCTC use the closed-form linearisation
    (``closed_form=False``: central differences of the controller code, slower); an admittance
    controller with K_d = 0 (cobot, seed 000 Fig. 8) leaves its structural zero poles out.

    ``refine=step`` (an integer >= 2) computes the map adaptively: a coarse grid of every
    ``step``-th point of each axis (and the last) first, then, round by round, only the cells whose
    computed points disagree (status, stable or not) are bisected, as marching squares / cubes
    locate a boundary, each point's equilibrium warm-started from the nearest point of an earlier
    round that has one (as the full grid warm-starts along its rows; from alpha = T alpha_R on the
    coarse grid or when that fails); the other points take the class of their cell (``evaluated``
    says which). Where it and the full grid find the same equilibrium, a computed point is
    classified as on the full grid. They can differ (a) where a region crosses no computed point of
    a cell (smaller than ``step`` grid steps, between a coarse cell's corners): it is not seen; (b)
    where only one solver's start reaches an equilibrium that exists (the full grid cold-starts the
    points after a failure in its row), or where the statics have several equilibria and the
    two starts reach different ones (the 10-joint chain's 11^3 map: 94 and 9 of 1,206 computed
    points, and 2). ``None``: every point."""
    grid = grid_in_radians("stability_map", deprecated_axes_deg, axes, axes_deg)
    if refine is not None:
        refine = count("refine", refine, 2)
    ctrl = controller if hasattr(controller, "_native") else controller(robot)
    if ctrl._kind in ("phfmc", "contact-supervisor", "joint-ctc"):
        raise PythonLayerError(f"controller: a map over reduced angles is for motion controllers in free motion, not "
                         f"{type(ctrl).__name__} (use stability_path with contact= for force control)")
    if outputs is not None and outputs != ctrl.outputs:
        raise PythonLayerError(f"outputs: the controller controls {ctrl.outputs!r}, got {outputs!r}")
    outputs = ctrl.outputs
    k_d = getattr(ctrl, "k_d", None)
    structural = int(np.sum(np.asarray(k_d) == 0.0)) if k_d is not None else 0
    with reporter(progress, "stability map") as report:
        raw = _native.stability_map(robot._native, ctrl._native, outputs, [a.tolist() for a in grid],
                                    f_min=f_min, threads=count("threads", threads), progress=report,
                                    structural_zeros=structural, closed_form=closed_form, refine=refine)
    shape = tuple(raw["shape"])
    return StabilityMap(axes=grid, max_real=np.asarray(raw["max_real"]).reshape(shape),
                        feasible=np.asarray(raw["feasible"], dtype=bool).reshape(shape),
                        det_jc=np.asarray(raw["det_jc"]).reshape(shape),
                        alpha=np.asarray(raw["alpha"]).reshape(shape + (robot.n_joints,)),
                        status=np.frombuffer(raw["status"], dtype=np.uint8).reshape(shape).copy(),
                        evaluated=np.asarray(raw["evaluated"], dtype=bool).reshape(shape))


@dataclass(frozen=True)
class StabilityPath:
    """Largest real part of the closed-loop poles along a sequence of equilibrium targets."""

    targets: list[dict[str, float]]
    max_real: Array
    """NaN where ``feasible`` is False."""
    feasible: NDArray[np.bool_]
    alpha: Array
    """Equilibrium joint angles [rad], one row per target (NaN where not feasible)."""

    @property
    def unstable_share(self) -> float:
        """Share of the feasible points of the path that are unstable."""
        return unstable_share(self.max_real, self.feasible)


def stability_path(robot: Robot, controller: Any, targets: Sequence[dict[str, float]], *, f_ext: ArrayLike | None = None,
                   contact: Any = None, f_min: float = 10.0, reference: Any = None,
                   progress: Progress = None) -> StabilityPath:
    """Stability along a path of equilibria (seed 000 Fig. 5: the end effector moving along a wall).

    Each target (as in :meth:`Robot.equilibrium`, e.g. ``{"x": -0.22, "y": 0.2}``) is solved with
    ``f_ext`` at the end effector, warm-started from the previous one, and the closed loop of
    ``controller`` (an xjoint controller, or ``make_controller(robot)``) is linearised there in the
    setting ``contact`` (see :func:`linearize`). ``reference(robot, equilibrium)`` gives the
    reference when it is not the equilibrium itself (an admittance pushing into a wall).
    Ctrl-C stops it between points and within each; ``progress`` (True for a bar on stderr, or
    ``progress(done, total)``) follows the points."""
    from . import XjointError

    ctrl = controller if hasattr(controller, "_native") else controller(robot)
    n = len(targets)
    max_real = np.full(n, np.nan)
    feasible = np.zeros(n, dtype=bool)
    alpha = np.full((n, robot.n_joints), np.nan)
    prev = None
    with reporter(progress, "stability path") as report:
        for i, target in enumerate(targets):
            try:
                eq = robot.equilibrium(target, f_min=f_min, f_ext=f_ext, start=prev)
                ref = None if reference is None else reference(robot, eq)
                max_real[i] = linearize(robot, ctrl, eq, contact=contact, reference=ref).max_real
                prev = eq
                feasible[i] = True
                alpha[i] = eq.alpha
            except XjointError:
                prev = None
            if report is not None:
                report(i + 1, n)
    return StabilityPath(targets=list(targets), max_real=max_real, feasible=feasible, alpha=alpha)


__all__ = ["STATUS_NAMES", "unstable_share",
           "LinearModel", "StabilityMap", "StabilityPath", "linearize", "indicators", "stability_map",
           "stability_path"]

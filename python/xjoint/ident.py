"""Identification of the motor friction and the cable stiffness by least squares (seed 003 §5).

The data are what the prototype of seed 003 records: the motor forces ``f`` and the motor
angles ``theta`` (encoders) at the control rate, and the joint angles ``alpha`` from a camera
at a lower rate (its ``alpha_IP``). :func:`prepare` filters them without phase shift, brings
them to one rate (31.25 Hz, seed 003 §5.2.1) and differentiates them by central differences;
the elongations follow from seed 003 Eq. 27, zero at the straight start. Three models are
then fitted, each by least squares with the covariance of Eq. 50 (the cable law only where a
cable is taut):

* :func:`identify_friction`: dry friction alone, cables taken as rigid (Table 1, 2nd column);
* :func:`identify_linear_cables`: Eqs. 43-45, friction with constant stiffness and damping
  (Table 1, 1st column and stiffness);
* :func:`identify_variable_stiffness`: Eqs. 54-57, stiffness growing with tension, the
  friction known (Table 2);
* :func:`identify_motor_friction`: a Stribeck or LuGre law for the motors, which seed 003 §5
  finds Eq. 37 "not efficient" at low velocities for (:func:`friction_reconstruction`
  compares the laws' torque reconstruction);
* :func:`identify_capstan`: the pulleys' capstan friction mu with the motor friction, rigid
  cables (not in seed 003: its pulleys' friction shows in f_s growing with the cable index).

:func:`measurements_from_simulation` turns a simulated run into such data (encoder
quantisation, camera rate and noise), so the method can be checked against known parameters;
:func:`read_csv` reads measured data. With the models identified, :func:`predicted_elongation`
(Eq. 58) and :func:`reconstruct_alpha` (Eqs. 33, 35) estimate the joint angles from the motor
encoders (seed 003 §4.1, §5.5).

Signs: xjoint's elongation is x_c = l(alpha) - l_0 + (r_d / R) theta (see plant.rs), so the
reflected motor inertia enters Eq. 38 as - I_a (R / r_d)^2 Z x_c''; the paper's + sign goes
with its own sign of x_c. Seed 003 prints Eqs. 46-47 (the friction-only model) without Z and
the dynamics, which would fit the friction to the whole motor force; we read them as Eq. 38
with x_c = 0 (the rigid-cable model the text names), which gives its Table 1 column.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._deprecation import warn_renamed
from .errors import PythonLayerError
from .robot import Robot
from .sim import SimResult

Array = NDArray[np.float64]


class IdentificationError(PythonLayerError):
    """Bad identification data or settings; the message names the quantity and the reason
    (an :class:`xjoint.XjointError`, so a ``ValueError``)."""


#: Seed 003 §5.1.3: Eq. 38 is multiplied by W = 100, its Z being of the order of 1e-2.
DYNAMICS_WEIGHT = 100.0
#: The low-pass cutoff of :func:`prepare` [Hz] (the cutoff of seed 003's Ref. [37] is not stated).
CUTOFF_HZ = 3.0


@dataclass(frozen=True)
class Measurements:
    """Raw identification data. ``t``, ``theta`` [rad] and ``f`` [N] at the control rate (one row
    per sample, one column per cable); ``t_camera`` and ``alpha_camera`` [rad] from the camera."""

    t: Array
    theta: Array
    f: Array
    t_camera: Array
    alpha_camera: Array


@dataclass(frozen=True)
class Samples:
    """Filtered, resampled and differentiated data (one row per sample), ready for the regressors."""

    t: Array
    alpha: Array
    alpha_dot: Array
    alpha_ddot: Array
    theta: Array
    theta_dot: Array
    theta_ddot: Array
    f: Array
    x_c: Array
    """Cable elongations [m], seed 003 Eq. 27 (xjoint's sign, see the module doc)."""
    x_c_dot: Array
    x_c_ddot: Array


@dataclass(frozen=True)
class Identification:
    """Least-squares estimate (seed 003 Eqs. 48-50): ``values`` and their standard deviations
    ``sigma`` (the confidence interval is 2 sigma), in the order of ``names``."""

    names: tuple[str, ...]
    values: Array
    sigma: Array
    residual_rms: float
    """``sqrt(|Y - W v|^2 / r)``: the fit's residual, in the units of Y."""
    condition: float
    """Condition number of the observation matrix W."""
    rows: int

    @property
    def relative_sigma(self) -> Array:
        """``100 sigma_i / |v_i|`` [%], the quality index of seed 003 §5.2."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 100.0 * self.sigma / np.abs(self.values)

    def __getitem__(self, name: str) -> float:
        return float(self.values[self.names.index(name)])

    def group(self, prefix: str) -> Array:
        """The values whose names are ``prefix(1)``, ``prefix(2)``, ... in order, e.g. ``group("f_s")``."""
        return np.array([v for n, v in zip(self.names, self.values) if n.split("(")[0] == prefix])


def read_csv(path: str, n_cables: int, n_joints: int, camera: str | None = None) -> Measurements:
    """Measurements from CSV files with a header line of column names, as ``xjoint simulate`` writes
    them: ``t``, ``theta0``.., ``f0``.. (and ``alpha0``..). The camera's ``t`` and ``alpha0``..
    come from ``camera`` if given, else from the ``alpha`` columns of the same file."""

    def table(file: str) -> dict[str, Array]:
        try:
            with open(file, encoding="utf-8") as fh:
                names = [n.strip().strip('"') for n in fh.readline().strip().split(",")]
        except UnicodeDecodeError as e:
            raise IdentificationError(f"{file}: not UTF-8 text ({e.reason} at byte {e.start})") from None
        import warnings

        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # an empty table: said below
                values = np.loadtxt(file, delimiter=",", skiprows=1, ndmin=2)
        except (ValueError, UnicodeDecodeError) as e:
            raise IdentificationError(f"{file}: not a table of numbers after its header line ({e})") from None
        if values.size == 0:
            raise IdentificationError(f"{file}: no rows of data after its header line")
        if values.shape[1] != len(names):
            raise IdentificationError(f"{file}: {len(names)} column names for {values.shape[1]} columns")
        tab = dict(zip(names, values.T))
        t = tab.get("t")
        if t is not None and not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0.0)):
            raise IdentificationError(f"{file}: column t must be finite and increasing")
        return tab

    def columns(tab: dict[str, Array], file: str, prefix: str, count: int) -> Array:
        missing = [f"{prefix}{i}" for i in range(count) if f"{prefix}{i}" not in tab]
        if missing or "t" not in tab:
            raise IdentificationError(f"{file}: missing column(s) {', '.join((['t'] if 't' not in tab else []) + missing)}")
        return np.column_stack([tab[f"{prefix}{i}"] for i in range(count)])

    data = table(path)
    cam_file = camera or path
    cam = table(camera) if camera else data
    # a file of a robot with more cables or joints than this one is the wrong robot, not extra data
    for tab, file, prefix, count in ((data, path, "theta", n_cables), (data, path, "f", n_cables),
                                     (cam, cam_file, "alpha", n_joints)):
        if f"{prefix}{count}" in tab:
            raise IdentificationError(f"{file}: has column {prefix}{count}, but the robot has {count} "
                                      f"{'cables' if prefix != 'alpha' else 'joints'} (a file of another robot?)")
    if "clamped" in data and np.any(data["clamped"] != 0.0):
        raise IdentificationError(f"{path}: the plant clamped some commands (column clamped), so the forces f are "
                                  "not the applied ones")
    theta, f = columns(data, path, "theta", n_cables), columns(data, path, "f", n_cables)
    alpha = columns(cam, cam_file, "alpha", n_joints)  # each checks t too
    return Measurements(data["t"], theta, f, cam["t"], alpha)


def least_squares(w: ArrayLike, y: ArrayLike, names: tuple[str, ...] | list[str]) -> Identification:
    """``v = W^+ Y`` with ``C_X = sigma_rho^2 (W^T W)^-1``, ``sigma_rho^2 = |Y - W v|^2 / (r - n_p)`` (Eqs. 48-50)."""
    w = np.asarray(w, dtype=float)
    y = np.asarray(y, dtype=float)
    r, n_p = w.shape
    if y.shape != (r,):
        raise IdentificationError(f"Y: expected {r} values (one per row of W), got shape {y.shape}")
    if len(names) != n_p:
        raise IdentificationError(f"names: expected {n_p} (one per column of W), got {len(names)}")
    if r <= n_p:
        raise IdentificationError(f"W: {r} rows for {n_p} parameters; seed 003 §5.2 needs more rows than parameters")
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(y))):
        raise IdentificationError("W and Y must be finite (check the data for gaps)")
    v, _, rank, sv = np.linalg.lstsq(w, y, rcond=None)
    if rank < n_p:
        zero = [names[i] for i in np.nonzero(np.all(w == 0.0, axis=0))[0]]
        why = (f"the data do not excite {', '.join(zero)}" if zero
               else "its columns are linearly dependent (the trajectory does not separate the parameters)")
        raise IdentificationError(f"W has rank {rank} < {n_p}: {why}")
    residual = y - w @ v
    sigma2 = float(residual @ residual) / (r - n_p)
    # (W^T W)^-1 = V diag(1 / s^2) V^T, without squaring the condition number
    vt = np.linalg.svd(w, full_matrices=False)[2]
    covariance = sigma2 * (vt.T / sv**2) @ vt
    return Identification(tuple(names), v, np.sqrt(np.diag(covariance)), float(np.sqrt(np.mean(residual**2))),
                          float(sv[0] / sv[-1]), r)


def measurements_from_simulation(result: SimResult, *, camera_rate: float = 30.0, camera_noise: float = 0.0,
                                 motor_resolution_bits: int | None = 12, seed: int = 0,
                                 camera_noise_deg: float | None = None) -> Measurements:
    """The data the prototype would record during a simulated run: the commanded forces, the motor
    angles quantised by encoders of ``motor_resolution_bits`` per motor turn (None: exact), and
    the true joint angles sampled by a camera at ``camera_rate`` Hz with Gaussian noise of
    standard deviation ``camera_noise`` [rad] (seed 003 §4.2: 30 frames per second, a precision
    of about 1 deg); ``camera_noise_deg`` is its former name, in degrees (deprecated)."""
    if camera_noise_deg is not None:
        warn_renamed("measurements_from_simulation(camera_noise_deg=...)", "camera_noise= in radians")
        camera_noise = float(np.radians(camera_noise_deg))
    if not camera_rate > 0.0:
        raise IdentificationError(f"camera_rate must be > 0 Hz, got {camera_rate}")
    if not camera_noise >= 0.0:
        raise IdentificationError(f"camera_noise must be >= 0 rad, got {camera_noise}")
    if np.any(result.clamped):
        raise IdentificationError("result: the plant clamped some commands at its f_max, so the logged forces are not the "
                         "applied ones; raise the plant's f_max")
    theta = np.array(result.theta, dtype=float)
    if motor_resolution_bits is not None:
        step = 2.0 * np.pi / 2.0**motor_resolution_bits
        theta = np.round(theta / step) * step
    t_camera = np.arange(result.t[0], result.t[-1], 1.0 / camera_rate)
    alpha_camera = np.column_stack([np.interp(t_camera, result.t, a) for a in result.alpha.T])
    rng = np.random.default_rng(seed)
    alpha_camera = alpha_camera + camera_noise * rng.standard_normal(alpha_camera.shape)
    return Measurements(np.array(result.t), theta, np.array(result.tensions), t_camera, alpha_camera)


def _central(x: Array, h: float) -> Array:
    """First derivative by central differences (one-sided at the ends), along the rows."""
    return np.gradient(x, h, axis=0)


#: The largest magnitude a measurement may have: a force [N] or an angle [rad] beyond it is a
#: corrupt sample (it would swamp the regressor and pass for a rank deficiency).
MEASUREMENT_LIMIT = {"theta": (1e6, "rad"), "f": (1e6, "N"), "alpha_camera": (1e3, "rad")}


def _check_range(name: str, x: Array, times: Array) -> None:
    """Names the first sample of ``x`` (rows: times; columns: cables or joints) that is not
    finite or beyond :data:`MEASUREMENT_LIMIT`."""
    limit, unit = MEASUREMENT_LIMIT[name]
    bad = np.argwhere(~(np.abs(x) <= limit))
    if len(bad):
        row, col = bad[0]
        column = {"theta": "theta", "f": "f", "alpha_camera": "alpha"}[name] + str(col)
        raise IdentificationError(f"{column}: sample {row} (t = {times[row]:g} s) is {x[row, col]:g} {unit}, out of range "
                                  f"(|{column}| <= {limit:g} {unit}); {len(bad)} such sample(s) in all",
                                  field=column)


def prepare(robot: Robot, data: Measurements, *, rate: float = 31.25, cutoff_hz: float = CUTOFF_HZ,
            order: int = 4, trim: float = 1.0, alpha0: ArrayLike | None = None) -> Samples:
    """Seed 003 §5.2.1: a Butterworth low-pass of ``order`` at ``cutoff_hz`` run forward and
    backward (no phase shift) on every signal, the control-rate data decimated and the camera
    data interpolated to ``rate`` Hz (31.25 Hz: 500 Hz / 16, the rate closest to the camera's),
    derivatives by central differences, and ``trim`` seconds dropped at both ends of the span
    both sources cover (filter edges). The elongations x_c = l(alpha) - l(alpha0) + (r_d / R)
    (theta - theta_0) take the cables as unstretched at the first motor sample, where the robot
    is at ``alpha0`` (default straight: the identification trajectory starts there, seed 003
    §5.2.1); taking alpha0 from the first camera frame would carry that frame's noise into every
    elongation."""
    t = np.asarray(data.t, dtype=float)
    if t.ndim != 1 or t.size < 3 or np.any(np.diff(t) <= 0.0):
        raise IdentificationError("t: expected increasing sample times")
    nc = robot.n_cables
    for name, x, width, times in (("theta", data.theta, nc, t), ("f", data.f, nc, t),
                                  ("alpha_camera", data.alpha_camera, robot.n_joints, data.t_camera)):
        if np.shape(x) != (len(times), width):
            raise IdentificationError(f"{name}: expected shape ({len(times)}, {width}), got {np.shape(x)}")
        _check_range(name, np.asarray(x, dtype=float), times)
    period = float(np.median(np.diff(t)))
    factor = int(round(1.0 / (period * rate)))
    if factor < 1:
        raise IdentificationError(f"rate: {rate} Hz is above the data's {1.0 / period:.1f} Hz")
    camera_period = float(np.median(np.diff(data.t_camera)))
    if not 0.0 < cutoff_hz < 0.5 / max(camera_period, period * factor):
        raise IdentificationError(f"cutoff_hz must be in (0, {0.5 / max(camera_period, period * factor):.2f}) Hz "
                         f"(below the Nyquist frequency of the camera and of the resampled data), got {cutoff_hz}")

    from scipy import signal  # here, so that `import xjoint` does not load scipy

    def low_pass(x: Array, fs: float, name: str) -> Array:
        sos = signal.butter(order, cutoff_hz, fs=fs, output="sos")
        # forward and backward: the series must outlast the filter's edge padding (3 x its length)
        pad = 3 * (2 * len(sos) + 1)
        if len(x) <= pad:
            raise IdentificationError(f"{name}: {len(x)} samples; the order-{order} zero-phase filter needs more than {pad}")
        return signal.sosfiltfilt(sos, x, axis=0)

    theta = low_pass(np.asarray(data.theta, dtype=float), 1.0 / period, "theta")[::factor]
    f = low_pass(np.asarray(data.f, dtype=float), 1.0 / period, "f")[::factor]
    ts = t[::factor]
    alpha_filtered = low_pass(np.asarray(data.alpha_camera, dtype=float), 1.0 / camera_period, "alpha_camera")
    alpha = np.column_stack([np.interp(ts, data.t_camera, a) for a in alpha_filtered.T])
    h = period * factor
    ratio, _, _ = _actuation(robot)
    start = np.zeros(robot.n_joints) if alpha0 is None else np.asarray(alpha0, dtype=float)
    if start.shape != (robot.n_joints,):
        raise IdentificationError(f"alpha0: expected {robot.n_joints} angles, got shape {start.shape}")
    lengths = np.array([robot.cable_lengths(a) for a in alpha])
    x_c = lengths - robot.cable_lengths(start) + ratio * (theta - theta[0])
    first, last = max(ts[0], data.t_camera[0]), min(ts[-1], data.t_camera[-1])
    keep = (ts >= first + trim) & (ts <= last - trim)
    if keep.sum() < 3:
        raise IdentificationError(f"trim: {trim} s at both ends leaves no data")
    alpha_dot = _central(alpha, h)
    theta_dot = _central(theta, h)
    x_c_dot = _central(x_c, h)
    return Samples(ts[keep], alpha[keep], alpha_dot[keep], _central(alpha_dot, h)[keep], theta[keep], theta_dot[keep],
                   _central(theta_dot, h)[keep], f[keep], x_c[keep], x_c_dot[keep], _central(x_c_dot, h)[keep])


def _actuation(robot: Robot) -> tuple[float, float, float]:
    p = robot.parameters()
    return p.drum_radius / p.gear_ratio, p.motor_inertia, p.c_s


def _smooth_sign(c_s: float, theta_dot: ArrayLike) -> Array:
    """(2/pi) atan(c_s theta'), the regressor of the dry friction (seed 003 Eq. 37), from the
    core's one friction law (``model/friction.rs``), in the shape of ``theta_dot``."""
    v = np.asarray(theta_dot, dtype=float)
    return _native.dry_friction_sign(float(c_s), v.ravel()).reshape(v.shape)


def _names(prefix: str, nc: int) -> list[str]:
    return [f"{prefix}({j + 1})" for j in range(nc)]


def _dynamics_rows(robot: Robot, s: Samples, with_elongation: bool) -> tuple[Array, Array]:
    """Per sample, Z(alpha) and the right-hand side of Eq. 38 without its friction term:
    Z (f - I_a (R/r_d)^2 x_c'') - M alpha'' - c - g, where M and c hold the reflected motor
    inertia (seed 003 Eqs. 24, 26); ``with_elongation`` False: x_c = 0 (rigid cables)."""
    ratio, inertia, _ = _actuation(robot)
    zs, rhs = [], []
    for k in range(len(s.t)):
        z = robot.cable_matrix(s.alpha[k])
        force = s.f[k] - (inertia / ratio**2 * s.x_c_ddot[k] if with_elongation else 0.0)
        zs.append(z)
        rhs.append(z @ force - robot.inverse_dynamics(s.alpha[k], s.alpha_dot[k], s.alpha_ddot[k]))
    return np.array(zs), np.array(rhs)


def _cable_tension_rhs(robot: Robot, s: Samples) -> Array:
    """f - (R / r_d) I_a theta'' per sample: the cable tension plus the friction (Eq. 41)."""
    ratio, inertia, _ = _actuation(robot)
    return s.f - inertia / ratio * s.theta_ddot


def identify_friction(robot: Robot, s: Samples) -> Identification:
    """f_s with rigid cables: Z diag((2/pi) atan(c_s theta')) f_s = Z f - M alpha'' - c - g
    (seed 003 Eq. 38 with x_c = 0; the module doc says why this is our reading of Eqs. 46-47)."""
    _, _, c_s = _actuation(robot)
    z, rhs = _dynamics_rows(robot, s, with_elongation=False)
    sign = _smooth_sign(c_s, s.theta_dot)
    w = np.einsum("kij,kj->kij", z, sign).reshape(-1, robot.n_cables)
    return least_squares(w, rhs.reshape(-1), _names("f_s", robot.n_cables))


def identify_capstan(robot: Robot, s: Samples, *, per_cable: bool = True, mu_start: float = 0.05,
                     mu_max: float = 1.0) -> Identification:
    """v = [mu, f_s] of rigid cables with capstan friction on their pulleys: the dynamics of
    seed 003 Eq. 38 with x_c = 0, the cable tensions reaching the joints through Z_mu
    (``model/capstan.rs``), M alpha'' + c + g = Z_mu(alpha, alpha'; mu) (f - f_friction(theta')).

    Nonlinear in mu (one per cable, or one for all with ``per_cable`` False): for each mu, f_s is the linear least-squares fit of
    :func:`identify_friction` with Z_mu in place of Z (variable projection), and mu minimises
    the residual (SciPy's ``least_squares``, bounded to [0, ``mu_max``]). The sliding
    directions come from the samples' alpha' with the robot's ``capstan_velocity``. The
    standard deviations are those of the linearised fit at the solution (Eq. 50 with the
    Jacobian in place of W)."""
    from scipy.optimize import least_squares as nonlinear_least_squares

    nc, rows = robot.n_cables, len(s.t)
    _, _, c_s = _actuation(robot)
    sign = _smooth_sign(c_s, s.theta_dot)
    rhs = np.array([robot.inverse_dynamics(s.alpha[k], s.alpha_dot[k], s.alpha_ddot[k]) for k in range(rows)])

    def transmissions(mu: Array) -> Array:
        r = robot.replace(capstan_mu=[float(m) for m in np.broadcast_to(mu, (nc,))])
        return np.array([r.capstan_transmission(s.alpha[k], s.alpha_dot[k]) for k in range(rows)])

    def fit(mu: Array) -> tuple[Array, Array, Array]:
        # Z_mu (f - diag(sign) f_s) = M a + c + g  ->  Z_mu diag(sign) f_s = Z_mu f - (M a + c + g)
        z = transmissions(mu)
        w = np.einsum("kij,kj->kij", z, sign).reshape(-1, nc)
        y = (np.einsum("kij,kj->ki", z, s.f) - rhs).reshape(-1)
        f_s = np.linalg.lstsq(w, y, rcond=None)[0]
        return y - w @ f_s, f_s, w

    if not 0.0 <= mu_start < mu_max:
        raise IdentificationError(f"mu_start must be in [0, mu_max = {mu_max}), got {mu_start}")
    start = np.full(nc if per_cable else 1, mu_start)
    solution = nonlinear_least_squares(lambda mu: fit(mu)[0], start, bounds=(0.0, mu_max),
                                       diff_step=1e-4, x_scale=0.1)
    mu = solution.x
    residual, f_s, w = fit(mu)
    # the linearised fit at the solution: the columns of d(residual)/d(mu) and of f_s
    names = (_names("mu", nc) if per_cable else ["mu"]) + _names("f_s", nc)
    return _linearised(names, np.concatenate([mu, f_s]), np.column_stack([-solution.jac, w]), residual)


def _linearised(names: list[str], values: Array, jac: Array, residual: Array) -> Identification:
    """The estimate ``values`` of a nonlinear fit with the standard deviations of its
    linearisation at the solution: Eq. 50 with the Jacobian ``jac`` of ``residual`` in place of W."""
    dof = jac.shape[0] - jac.shape[1]
    if dof <= 0:
        raise IdentificationError(f"{jac.shape[0]} rows for {jac.shape[1]} parameters")
    sigma2 = float(residual @ residual) / dof
    sv = np.linalg.svd(jac, compute_uv=False)
    covariance = sigma2 * np.linalg.pinv(jac.T @ jac)
    return Identification(tuple(names), values, np.sqrt(np.abs(np.diag(covariance))),
                          float(np.sqrt(np.mean(residual**2))), float(sv[0] / max(sv[-1], 1e-300)), jac.shape[0])


def _nonlinear_identification(residual: Any, x: Array, names: list[str], **options: Any) -> Identification:
    """``residual(x)`` minimised by SciPy's bounded ``least_squares`` from ``x``, linearised at the solution."""
    from scipy.optimize import least_squares as nonlinear_least_squares

    solution = nonlinear_least_squares(residual, x, **options)
    return _linearised(names, solution.x, solution.jac, solution.fun)


#: The friction parameters of :func:`identify_motor_friction`, per cable, and the shared Stribeck speed.
STRIBECK_PARAMETERS = ("f_s", "f_breakaway", "motor_viscous")
LUGRE_PARAMETERS = STRIBECK_PARAMETERS + ("lugre_sigma0", "lugre_sigma1")


def with_motor_friction(robot: Robot, law: str, values: Identification) -> Robot:
    """``robot`` with the motor friction law ``law`` ("stribeck" or "lugre") and the parameters of
    an :func:`identify_motor_friction` fit."""
    names = STRIBECK_PARAMETERS if law == "stribeck" else LUGRE_PARAMETERS
    changes: dict[str, Any] = {key: values.group(key).tolist() for key in names}
    return robot.replace(motor_friction_model=law, stribeck_velocity=values["stribeck_velocity"], **changes)


def identify_motor_friction(robot: Robot, s: Samples, law: str = "stribeck", *,
                            start: Identification | None = None) -> Identification:
    """The motors' friction with a low-velocity law, rigid cables (seed 003 Eq. 38 with x_c = 0,
    as :func:`identify_friction`): ``"stribeck"``, f = g(v) tanh(v / v_eps) + f_visc v with
    g(v) = f_s + (f_b - f_s) exp(-(v / v_s)^2) and the regularisation speed v_eps of
    ``friction.stribeck_regularisation`` (not fitted; by default v_s / 100, following the fitted
    v_s); ``"lugre"``, with bristles of stiffness sigma_0 and damping sigma_1, whose steady state
    g(v) sign(v) + f_visc v is that curve for |v| >= 10 v_eps, simulated along the samples' motor
    rates (held between samples). Both are the core's law (``model/friction.rs``, as
    :meth:`Robot.motor_friction` and the plant apply it). Per cable f_s, f_breakaway,
    motor_viscous (and lugre_sigma0, lugre_sigma1), one stribeck_velocity v_s for all; by bounded nonlinear least
    squares (``start``: a Stribeck fit to start LuGre from, else one is made). LuGre's bristle
    dynamics are fast (g / (sigma_0 |v|)): samples at seed 003's 31.25 Hz barely see them."""
    if law not in ("stribeck", "lugre"):
        raise IdentificationError(f"law: expected 'stribeck' or 'lugre', got {law!r}")
    nc = robot.n_cables
    z, y = _dynamics_rows(robot, s, with_elongation=False)
    t, rates = np.asarray(s.t, dtype=float), np.asarray(s.theta_dot, dtype=float)
    f_s0 = identify_friction(robot, s).values
    names = [f"{key}({j + 1})" for key in (STRIBECK_PARAMETERS if law == "stribeck" else LUGRE_PARAMETERS)
             for j in range(nc)] + ["stribeck_velocity"]

    def robot_of(x: Array) -> Robot:
        keys = LUGRE_PARAMETERS if law == "lugre" else STRIBECK_PARAMETERS
        groups = {key: x[k * nc:(k + 1) * nc].tolist() for k, key in enumerate(keys)}
        return robot.replace(motor_friction_model=law, stribeck_velocity=float(x[-1]), **groups)

    def residual(x: Array) -> Array:
        friction = robot_of(x)._native.motor_friction_along(t, rates)
        return (np.einsum("kij,kj->ki", z, friction) - y).reshape(-1)

    if law == "stribeck" or start is None:
        x0 = np.concatenate([np.abs(f_s0), 1.2 * np.abs(f_s0), np.zeros(nc), [2.0]])
        lower = np.concatenate([np.full(2 * nc, 1e-3), np.zeros(nc), [1e-2]])
        upper = np.concatenate([np.full(2 * nc, 1e4), np.full(nc, 1e3), [1e3]])
        fit = _nonlinear_identification(residual if law == "stribeck" else
                                        (lambda x: _stribeck_residual(robot, z, y, t, rates, x, nc)),
                                        x0, names if law == "stribeck" else
                                        [f"{k}({j + 1})" for k in STRIBECK_PARAMETERS for j in range(nc)] + ["stribeck_velocity"],
                                        bounds=(lower, upper), x_scale="jac")
        if law == "stribeck":
            return fit
        start = fit
    x0 = np.concatenate([start.values[:3 * nc], np.full(nc, 300.0), np.full(nc, 1.0), [start["stribeck_velocity"]]])
    lower = np.concatenate([np.full(2 * nc, 1e-3), np.zeros(nc), np.full(nc, 1.0), np.zeros(nc), [1e-2]])
    upper = np.concatenate([np.full(2 * nc, 1e4), np.full(nc, 1e3), np.full(nc, 1e7), np.full(nc, 1e4), [1e3]])
    return _nonlinear_identification(residual, x0, names, bounds=(lower, upper), x_scale="jac")


def _stribeck_residual(robot: Robot, z: Array, y: Array, t: Array, rates: Array, x: Array, nc: int) -> Array:
    groups = {key: x[k * nc:(k + 1) * nc].tolist() for k, key in enumerate(STRIBECK_PARAMETERS)}
    r = robot.replace(motor_friction_model="stribeck", stribeck_velocity=float(x[-1]), **groups)
    friction = r._native.motor_friction_along(t, rates)
    return (np.einsum("kij,kj->ki", z, friction) - y).reshape(-1)


def friction_reconstruction(robot: Robot, s: Samples, *, slow_below: float = 2.0) -> tuple[float, float]:
    """How well the motor friction law of ``robot`` reconstructs the joint torques of the
    samples (rigid cables, Eq. 38 with x_c = 0): the mean norm of Z (f - f_friction) - (M
    alpha'' + c + g) [N m] over all samples, and over the slow ones, where some motor turns
    slower than ``slow_below`` [rad/s]."""
    z, y = _dynamics_rows(robot, s, with_elongation=False)
    friction = robot._native.motor_friction_along(s.t, s.theta_dot)
    error = np.linalg.norm(np.einsum("kij,kj->ki", z, friction) - y, axis=1)
    slow = np.abs(np.asarray(s.theta_dot)).min(axis=1) < slow_below
    if not slow.any():
        raise IdentificationError(f"slow_below: no sample has a motor slower than {slow_below} rad/s")
    return float(error.mean()), float(error[slow].mean())


def identify_linear_cables(robot: Robot, s: Samples, *, weight: float = DYNAMICS_WEIGHT) -> Identification:
    """v = [k, c_a, f_s] of seed 003 Eqs. 43-45: the cable equations (Eq. 42) stacked with the
    dynamics (Eq. 38) multiplied by ``weight``. A cable's equation is left out where its
    elongation is not positive: the cable is slack there (motor friction above the command)
    and carries no tension, whatever Eq. 40 says."""
    nc = robot.n_cables
    _, _, c_s = _actuation(robot)
    sign = _smooth_sign(c_s, s.theta_dot)
    rows, ys = [], []
    eye = np.eye(nc)
    z, rhs = _dynamics_rows(robot, s, with_elongation=True)
    t_rhs = _cable_tension_rhs(robot, s)
    taut = s.x_c > 0.0
    for k in range(len(s.t)):
        # the cable law (Eq. 42) only where the cable is stretched; Eq. 38 holds throughout
        rows.append(np.hstack([eye * s.x_c[k], eye * s.x_c_dot[k], eye * sign[k]])[taut[k]])
        ys.append(t_rhs[k][taut[k]])
        rows.append(np.hstack([np.zeros((robot.n_joints, 2 * nc)), weight * z[k] * sign[k]]))
        ys.append(weight * rhs[k])
    names = _names("k", nc) + _names("c_a", nc) + _names("f_s", nc)
    return least_squares(np.vstack(rows), np.concatenate(ys), names)


def identify_variable_stiffness(robot: Robot, s: Samples, f_s: ArrayLike, *, taut_above: float = 1.0) -> Identification:
    """v = [k, lambda, c_a] of seed 003 Eqs. 54-57: t_c = (k + lambda t_c) x_c + c_a x_c' with
    t_c from Eq. 55 and the friction ``f_s`` identified before. Only rows of taut cables: x_c > 0
    and t_c above ``taut_above`` [N] (near slack the filtered data mix both states; on the
    simulated identification run 1 N takes k(1) from 1.5 % to 0.1 % off)."""
    nc = robot.n_cables
    f_s = np.asarray(f_s, dtype=float)
    if f_s.shape != (nc,):
        raise IdentificationError(f"f_s: expected {nc} values (one per cable), got shape {f_s.shape}")
    _, _, c_s = _actuation(robot)
    t_c = _cable_tension_rhs(robot, s) - _smooth_sign(c_s, s.theta_dot) * f_s
    eye = np.eye(nc)
    w = np.vstack([np.hstack([eye * s.x_c[k], eye * (s.x_c[k] * t_c[k]), eye * s.x_c_dot[k]]) for k in range(len(s.t))])
    taut = ((s.x_c > 0.0) & (t_c > taut_above)).reshape(-1)  # Eq. 54 holds where the cable is stretched
    names = _names("k", nc) + _names("lambda", nc) + _names("c_a", nc)
    return least_squares(w[taut], t_c.reshape(-1)[taut], names)


def torque_reconstruction(robot: Robot, s: Samples, f_s: ArrayLike) -> tuple[Array, Array, Array]:
    """Seed 003 Eqs. 51-53 per sample: Gamma_m = Z f from the motor forces, and the torques the
    model gives with the friction ``f_s`` (Gamma_rf) and without it (Gamma_r)."""
    ratio, inertia, c_s = _actuation(robot)
    f_s = np.asarray(f_s, dtype=float)
    gamma_m, gamma_rf, gamma_r = [], [], []
    for k in range(len(s.t)):
        z = robot.cable_matrix(s.alpha[k])
        # M, c with the reflected motor inertia; the elongation's share of the motor inertia
        model = robot.inverse_dynamics(s.alpha[k], s.alpha_dot[k], s.alpha_ddot[k]) + z @ (inertia / ratio**2 * s.x_c_ddot[k])
        gamma_m.append(z @ s.f[k])
        gamma_r.append(model)
        gamma_rf.append(model + z @ (_smooth_sign(c_s, s.theta_dot[k]) * f_s))
    return np.array(gamma_m), np.array(gamma_rf), np.array(gamma_r)


def tension_reconstruction(robot: Robot, s: Samples, f_s: ArrayLike, stiffness: Identification) -> tuple[Array, Array]:
    """Cable tensions two ways (seed 003 Figs. 5 and 7): from the forces (Eq. 55, the right-hand
    side of Eq. 42) and from the cable model of ``stiffness`` at the elongations, the left-hand
    side of the fitted equation: k x_c + c_a x_c' (Eq. 40), or (k + lambda t_c) x_c + c_a x_c'
    (Eq. 54) with t_c from the forces."""
    _, _, c_s = _actuation(robot)
    from_forces = _cable_tension_rhs(robot, s) - _smooth_sign(c_s, s.theta_dot) * np.asarray(f_s, dtype=float)
    k, c_a = stiffness.group("k"), stiffness.group("c_a")
    lam = stiffness.group("lambda") if any(n.startswith("lambda") for n in stiffness.names) else np.zeros_like(k)
    from_model = (k + lam * from_forces) * s.x_c + c_a * s.x_c_dot
    return from_forces, from_model


def predicted_elongation(robot: Robot, t: ArrayLike, theta: ArrayLike, f: ArrayLike, *, k: ArrayLike,
                         lambda_: ArrayLike, c_a: ArrayLike, f_s: ArrayLike, stiffness_at_tension: bool = False) -> Array:
    """Seed 003 Eq. 58, from zero elongation at the first sample: x_c(t + dt) = x_c(t) + dt / c_a
    (t_c - (k + lambda f) x_c) with t_c = f - f_s (2/pi) atan(c_s theta'), theta' by backward
    difference of the encoder angles (the estimator of ``sensors.rs`` offline). lambda = 0: cable
    model 1. Eq. 58 takes the stiffness at the motor force f; ``stiffness_at_tension`` takes it at
    t_c, as Eq. 54 does (on the simulated identification run 20-40 times closer to the plant's
    elongations: the friction, 14-19 N, is not small against k / lambda)."""
    t = np.asarray(t, dtype=float)
    theta, f = np.asarray(theta, dtype=float), np.asarray(f, dtype=float)
    nc = robot.n_cables
    k, lam, c_a, f_s = (np.broadcast_to(np.asarray(v, dtype=float), (nc,)) for v in (k, lambda_, c_a, f_s))
    if np.any(c_a <= 0.0):
        raise IdentificationError("c_a: Eq. 58 divides by the damping; every c_a must be > 0")
    # the estimator of the simulation's sensors (crates/xjoint/src/sim/estimator.rs), offline
    x = _native.predict_elongations(robot._native, t, theta, f, k=k, lambda_=lam, c_a=c_a, f_s=f_s,
                                    stiffness_at_tension=stiffness_at_tension)
    return x.reshape(len(t), nc)


def reconstruct_alpha(robot: Robot, theta: ArrayLike, x_c: ArrayLike | None = None, *, method: str = "pseudo-inverse",
                      alpha0: ArrayLike | None = None, cables: tuple[int, ...] | None = None) -> Array:
    """Joint angles from the motor angles (seed 003 §4.1), the cables' elongations ``x_c`` given
    (None: inelastic cables); the robot at ``alpha0`` (default straight) at the first sample.

    ``method="pseudo-inverse"``: Eq. 35 with all the cables, alpha += (Z^T)^+ [(r_d / R) d theta
    - d x_c] sample by sample (our sign of x_c, see the module doc). ``method="triangular"``:
    Eq. 33, one cable per joint (``cables``, default 0, 1, .., n-1), the length of the i-th
    depending on joints 1..i only; each joint angle solved in turn from its cable's length."""
    from scipy.optimize import brentq

    theta = np.asarray(theta, dtype=float)
    n, nc = robot.n_joints, robot.n_cables
    if theta.ndim != 2 or theta.shape[1] != nc:
        raise IdentificationError(f"theta: expected shape (samples, {nc}), got {theta.shape}")
    x = np.zeros_like(theta) if x_c is None else np.asarray(x_c, dtype=float)
    if x.shape != theta.shape:
        raise IdentificationError(f"x_c: expected shape {theta.shape}, got {x.shape}")
    start = np.zeros(n) if alpha0 is None else np.asarray(alpha0, dtype=float)
    ratio, _, _ = _actuation(robot)
    # cable lengths the motors and elongations give: l = l(alpha0) + x_c - (r_d / R)(theta - theta_0)
    lengths = robot.cable_lengths(start) + x - ratio * (theta - theta[0])
    out = np.empty((len(theta), n))
    if method == "pseudo-inverse":
        # the estimator of the simulation's sensors (crates/xjoint/src/sim/estimator.rs), offline
        return _native.estimate_joint_angles(robot._native, start, theta, None if x_c is None else x).reshape(len(theta), n)
    if method != "triangular":
        raise IdentificationError(f"method: expected 'pseudo-inverse' or 'triangular', got {method!r}")
    order = tuple(range(n)) if cables is None else tuple(cables)
    if len(order) != n or len(set(order)) != n or not all(0 <= c < nc for c in order):
        raise IdentificationError(f"cables: expected {n} distinct cable indices in [0, {nc}), got {order}")
    for i, c in enumerate(order):
        later = [j for j, word in enumerate(robot.cables[c].route) if j > i and word != "none"]
        if later or robot.cables[c].route[i] == "none":
            raise IdentificationError(f"cables: cable {c} ({robot.cables[c].name}) must cross joint {i + 1} and no joint "
                                      "above it (Eq. 33 solves the joints in turn)")
    limit = robot.parameters().alpha_limit
    for s_i in range(len(theta)):
        alpha = np.zeros(n)
        for i, c in enumerate(order):
            def residual(a: float, alpha: Array = alpha, i: int = i, c: int = c, s_i: int = s_i) -> float:
                trial = alpha.copy()
                trial[i] = a
                return float(robot.cable_lengths(trial)[c] - lengths[s_i, c])
            lo, hi = -0.99 * limit, 0.99 * limit
            if residual(lo) * residual(hi) > 0.0:
                raise IdentificationError(f"sample {s_i}: no angle of joint {i + 1} in (-{limit:.3f}, {limit:.3f}) rad gives "
                                 f"the length of cable {c}")
            alpha[i] = brentq(residual, lo, hi, xtol=1e-10)
        out[s_i] = alpha
    return out



@dataclass(frozen=True)
class RestPoseFit:
    """Parameters of a robot identified from a measured rest pose (:func:`fit_rest_pose`):
    ``values`` [SI: rad, m, ...] in the order of ``names``, their standard deviations ``sigma``
    and ``covariance`` (the linearisation at the solution, with the angles' noise ``noise``),
    the data ``measured`` and the calibrated robot's rest pose ``fitted`` [rad], their difference
    ``residual`` [rad], and the calibrated robot itself."""

    names: tuple[str, ...]
    values: Array
    sigma: Array
    covariance: Array
    start: Array
    """The values the fit started from (the robot's own)."""
    measured: Array
    fitted: Array
    residual: Array
    noise: float
    """The standard deviation of each measured angle [rad] the covariance assumes."""
    noise_source: str
    """Where ``noise`` comes from: ``"assumed"`` (given) or ``"residual"`` (``|residual| / sqrt(dof)``)."""
    residual_noise: float | None
    """``|residual| / sqrt(n_angles - n_parameters)`` [rad], None without a spare angle."""
    condition: float
    """Condition number of the fit's Jacobian (each parameter scaled by its bounds' width)."""
    robot: Robot

    def __getitem__(self, name: str) -> float:
        return float(self.values[self.names.index(name)])

    @property
    def correlation(self) -> Array:
        """The covariance scaled to unit diagonal."""
        return self.covariance / np.outer(self.sigma, self.sigma)


def _current_value(robot: Robot, name: str) -> float:
    p = robot.parameters()
    if name == "free_length":
        left, right = np.atleast_1d(p.free_length_left), np.atleast_1d(p.free_length_right)
        if np.ptp(np.concatenate([left, right])) == 0.0:
            return float(left[0])
    value = getattr(p, name, None)
    if value is not None and np.ndim(value) == 0:
        return float(value)
    raise IdentificationError(f"start: give the starting value of '{name}' (the robot has no single value of it)")


def fit_rest_pose(robot: Robot, measured: ArrayLike, parameters: dict[str, tuple[float, float]], *,
                  start: dict[str, float] | None = None, noise: float | None = None) -> RestPoseFit:
    """Identifies ``parameters`` (names of :meth:`Robot.replaceable`, each with its bounds
    (low, high) in SI units) so that the robot's rest pose (no tension, :meth:`Robot.rest_pose`,
    started from the measurement) matches ``measured`` [rad, one angle per joint]: SciPy's
    bounded ``least_squares`` on the angles' differences weighted by ``1 / noise``, from
    ``start`` (default: the robot's own values). The covariance is the linearisation at the
    solution, ``noise^2 (J^T J)^-1`` (seed 003 Eq. 50 with the Jacobian J of the rest pose in
    place of W); ``noise`` [rad] is the standard deviation of one measured angle, or, if None,
    estimated from the residual, which needs more angles than parameters.

    Raises:
        IdentificationError: ``measured`` not finite or of the wrong length, bounds not finite or
            empty, a start outside its bounds, ``noise`` not positive, too few angles, or no rest
            pose at some parameters."""
    from scipy.optimize import least_squares as nonlinear_least_squares

    from .errors import XjointError

    y = np.asarray(measured, dtype=float)
    n = robot.n_joints
    if y.shape != (n,) or not np.all(np.isfinite(y)):
        raise IdentificationError(f"measured: expected {n} finite joint angles [rad], got {np.asarray(measured)!r}")
    names = tuple(parameters)
    if not names:
        raise IdentificationError("parameters: give at least one parameter to fit")
    lo = np.array([float(parameters[k][0]) for k in names])
    hi = np.array([float(parameters[k][1]) for k in names])
    for k, a, b in zip(names, lo, hi):
        if not (np.isfinite(a) and np.isfinite(b) and a < b):
            raise IdentificationError(f"parameters.{k}: expected finite bounds low < high, got ({a}, {b})")
    given = start or {}
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise IdentificationError(f"start.{unknown[0]}: not one of the fitted parameters ({', '.join(names)})")
    x0 = np.array([float(given[k]) if k in given else _current_value(robot, k) for k in names])
    for k, v, a, b in zip(names, x0, lo, hi):
        if not (np.isfinite(v) and a <= v <= b):
            raise IdentificationError(f"start.{k}: {v} is not within its bounds [{a}, {b}]")
    dof = n - len(names)
    if noise is None and dof <= 0:
        raise IdentificationError(f"noise: {n} angles for {len(names)} parameters leave no residual to estimate the "
                                  "noise from: give the measurement's noise")
    if dof < 0:
        raise IdentificationError(f"parameters: {len(names)} parameters for {n} measured angles")
    if noise is not None and not (np.isfinite(noise) and noise > 0.0):
        raise IdentificationError(f"noise: expected a positive standard deviation [rad], got {noise}")
    width = hi - lo
    weight = 1.0 / (noise if noise is not None else 1.0)

    def calibrated(u: Array) -> Robot:
        return robot.replace(**{k: float(v) for k, v in zip(names, lo + width * u)})

    def residual(u: Array) -> Array:
        try:
            return weight * (calibrated(u).rest_pose(y) - y)
        except XjointError as e:
            values = ", ".join(f"{k} = {v:.6g}" for k, v in zip(names, lo + width * u))
            raise IdentificationError(f"no rest pose at {values}: {e}") from None

    solution = nonlinear_least_squares(residual, (x0 - lo) / width, bounds=(0.0, 1.0), diff_step=1e-7,
                                       xtol=1e-12, ftol=1e-12, gtol=1e-12)
    values = lo + width * solution.x
    robot_fit = calibrated(solution.x)
    fitted = robot_fit.rest_pose(y)
    r = fitted - y
    jac = solution.jac / weight  # d(rest pose) / du [rad]
    residual_noise = float(np.sqrt(r @ r / dof)) if dof > 0 else None
    sigma_y, source = (float(noise), "assumed") if noise is not None else (float(residual_noise or 0.0), "residual")
    sv = np.linalg.svd(jac, compute_uv=False)
    if sv[-1] <= 1e-12 * sv[0]:
        raise IdentificationError(f"the rest pose does not separate {', '.join(names)} (its Jacobian has rank < "
                                  f"{len(names)})")
    covariance = sigma_y**2 * np.outer(width, width) * np.linalg.inv(jac.T @ jac)
    return RestPoseFit(names, values, np.sqrt(np.diag(covariance)), covariance, x0, y, fitted, r, sigma_y, source,
                       residual_noise, float(sv[0] / sv[-1]), robot_fit)

__all__ = ["IdentificationError", "Measurements", "Samples", "read_csv", "Identification", "DYNAMICS_WEIGHT", "least_squares",
           "measurements_from_simulation", "prepare", "identify_friction", "identify_capstan",
           "identify_motor_friction", "with_motor_friction",
           "friction_reconstruction", "STRIBECK_PARAMETERS", "LUGRE_PARAMETERS", "identify_linear_cables",
           "identify_variable_stiffness", "torque_reconstruction", "tension_reconstruction",
           "predicted_elongation", "reconstruct_alpha", "RestPoseFit", "fit_rest_pose"]

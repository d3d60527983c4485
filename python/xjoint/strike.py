"""Fast motions of underactuated robots by trajectory optimisation on the full dynamics:
:func:`min_time` (the shortest rest-to-rest motion between two end-effector points) and
:func:`strike` (the largest end-effector speed through a target point, from rest and back to
rest), by Hermite-Simpson direct collocation solved with CasADi and IPOPT (the optional extra
``plan``: ``pip install xjoint[plan]``). :func:`track` runs a plan in closed loop with an xjoint
controller on the rigid-cable plant, and :func:`frozen_time_poles` linearises that closed loop
at states along the plan. ``docs/plan.rst`` says what the solver assumes.

The dynamics are the core's (Rust, not symbolic): :meth:`Robot.forward_dynamics` wrapped in a
CasADi ``Callback`` whose Jacobian is computed by central differences of the same core call
(step 1e-6 (1 + |z_i|)). Central differences rather than a symbolic re-implementation: the
optimiser then plans on exactly the model the simulator and the controllers use, and the core
offers no derivatives of its own. The Hessian is IPOPT's limited-memory (L-BFGS)
approximation. The accelerations are linear in the tensions, so their tension columns are
exact up to rounding (the tests check them against M^-1 Z, and the state columns against a
Richardson-extrapolated reference).

Variables: the joint states (alpha, alpha_dot) at the nodes and the interval midpoints, the
cable tensions there (bounded [t_min, t_max]), and the durations. The tensions are piecewise
linear between the nodes (the midpoint tension is held at the mean of the nodes'), so that
bounds at the nodes hold at every instant; a bang-bang switch then takes one interval. Joint
angles are bounded by the robot's alpha_limit.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._native import XjointError
from .errors import PythonLayerError, count
from .robot import Robot
from .statics import Equilibrium
from .trajectory import Trajectory, sampled

Array = NDArray[np.float64]


def _casadi() -> Any:
    try:
        import casadi
    except ImportError as e:  # pragma: no cover - the extra is in the lock
        raise PythonLayerError("casadi: the trajectory optimiser needs CasADi (pip install xjoint[plan])") from e
    return casadi


def _fd_jacobian(fun: Callable[[Array], Array], z: Array, rel: float = 1e-6) -> Array:
    """Central differences of ``fun`` at ``z``, step rel (1 + |z_i|) per input."""
    f0 = fun(z)
    jac = np.empty((f0.size, z.size))
    for i in range(z.size):
        h = rel * (1.0 + abs(z[i]))
        zp, zm = z.copy(), z.copy()
        zp[i] += h
        zm[i] -= h
        jac[:, i] = (fun(zp) - fun(zm)) / (2.0 * h)
    return jac


def _callback(name: str, fun: Callable[[Array], Array], n_in: int, n_out: int) -> Any:
    """A CasADi function of one dense input calling ``fun`` (NumPy), with a central-difference Jacobian."""
    ca = _casadi()

    class _Jac(ca.Callback):  # type: ignore[name-defined]
        def __init__(self) -> None:
            ca.Callback.__init__(self)
            self.construct(name + "_jac", {})

        def get_n_in(self) -> int:
            return 2

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i: int) -> Any:
            return ca.Sparsity.dense(n_in, 1) if i == 0 else ca.Sparsity(n_out, 1)

        def get_sparsity_out(self, i: int) -> Any:
            return ca.Sparsity.dense(n_out, n_in)

        def eval(self, arg: list[Any]) -> list[Any]:
            return [_fd_jacobian(fun, np.asarray(arg[0], dtype=float).ravel())]

    class _Fun(ca.Callback):  # type: ignore[name-defined]
        def __init__(self) -> None:
            ca.Callback.__init__(self)
            self._jacs: list[Any] = []
            self.construct(name, {})

        def get_n_in(self) -> int:
            return 1

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i: int) -> Any:
            return ca.Sparsity.dense(n_in, 1)

        def get_sparsity_out(self, i: int) -> Any:
            return ca.Sparsity.dense(n_out, 1)

        def eval(self, arg: list[Any]) -> list[Any]:
            return [fun(np.asarray(arg[0], dtype=float).ravel())]

        def has_jacobian(self) -> bool:
            return True

        def get_jacobian(self, jname: str, inames: Any, onames: Any, opts: Any) -> Any:
            jac = _Jac()
            self._jacs.append(jac)  # kept alive as long as the callback (CasADi holds no reference)
            return jac

    return _Fun()


@dataclass(frozen=True)
class Plan:
    """A planned motion at the collocation points (nodes and interval midpoints, in time order)."""

    t: Array
    """Time [s] from 0 at every collocation point (2 K + 1 of them for K intervals)."""
    alpha: Array
    """Joint angles [rad], shape (len(t), n_joints)."""
    alpha_dot: Array
    alpha_ddot: Array
    """The core's forward dynamics at each point with the planned tensions."""
    tensions: Array
    """Cable tensions [N], shape (len(t), n_cables)."""
    ee: Array
    """End-effector pose [x, y, gamma] at each point."""
    ee_velocity: Array
    """End-effector velocity [x_dot, y_dot] [m/s]."""
    duration: float
    phase_ends: tuple[float, ...]
    """End time of each phase [s] (for a strike, the hit and then the stop)."""
    hit: int | None
    """Index of the strike's target point in ``t`` (None for a point-to-point motion)."""
    robot: Robot = field(repr=False)
    t_bounds: tuple[Array, Array] = field(default=(np.zeros(0), np.zeros(0)), repr=False)
    """The tension bounds [t_min, t_max] the plan was solved with."""
    iterations: int = 0
    status: str = ""
    """IPOPT's return status."""
    converged: bool = False
    """IPOPT proved a local optimum (to its tolerance); False: a feasible motion (every constraint
    within 1e-5) at the iteration cap, not proven optimal."""
    solve_time: float = 0.0
    """Wall-clock time of IPOPT [s]."""
    warm_start: dict[str, Array] = field(default_factory=dict, repr=False)
    """The quasi-static warm start (``t``, ``alpha``, ``tensions`` at the collocation points)."""
    mesh: tuple[MeshStep, ...] = ()
    """A refined strike's meshes, coarsest first (this plan is the last); empty without ``refine``."""
    mesh_converged: bool = False
    """The refined strike met its tolerance (False without ``refine``)."""

    @property
    def hit_speed(self) -> float:
        """End-effector speed at the strike's target [m/s] (0.0 for a point-to-point motion)."""
        return 0.0 if self.hit is None else float(np.linalg.norm(self.ee_velocity[self.hit]))

    def state(self, t: float | ArrayLike) -> tuple[Array, Array, Array]:
        """(alpha, alpha_dot, alpha_ddot) at times ``t``: cubic Hermite interpolation of alpha
        (with alpha_dot) and of alpha_dot (with alpha_ddot) through the collocation points;
        alpha_ddot is the derivative of the interpolated alpha_dot. Held at rest beyond the end."""
        from scipy.interpolate import CubicHermiteSpline

        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.t[0], self.t[-1])
        a = CubicHermiteSpline(self.t, self.alpha, self.alpha_dot, axis=0)(tt)
        vs = CubicHermiteSpline(self.t, self.alpha_dot, self.alpha_ddot, axis=0)
        v, acc = vs(tt), vs.derivative()(tt)
        if np.ndim(t) == 0:
            return a[0], v[0], acc[0]
        return a, v, acc

    def tension(self, t: float | ArrayLike) -> Array:
        """The planned tensions at times ``t``: linear over each interval (the midpoint tension is
        constrained to the mean of the nodes', so that tensions within the bounds at the nodes are
        within them everywhere), clipped to the plan's bounds against rounding; held beyond the end."""
        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.t[0], self.t[-1])
        k = np.clip(np.searchsorted(self.t[::2], tt, side="right") - 1, 0, (len(self.t) - 1) // 2 - 1)
        t0, t1 = self.t[2 * k], self.t[2 * k + 2]
        s = ((tt - t0) / (t1 - t0))[:, None]
        u0, um, u1 = self.tensions[2 * k], self.tensions[2 * k + 1], self.tensions[2 * k + 2]
        out = u0 * (2 * s - 1) * (s - 1) + um * 4 * s * (1 - s) + u1 * s * (2 * s - 1)
        lo, hi = self.t_bounds
        if lo.size:
            out = np.clip(out, lo, hi)
        return out[0] if np.ndim(t) == 0 else out

    def reference(self, outputs: str = "xy") -> Callable[[float], tuple[Array, Array, Array]]:
        """The plan as a controller reference: t -> (q, q_dot, q_ddot) of the coordinates ``outputs``
        ("x", "y", "g"), from the interpolated joint motion (q_dot = J alpha_dot, q_ddot = J
        alpha_ddot + J_dot alpha_dot); ``outputs=""``: the joint motion itself (joint CTC)."""
        robot = self.robot
        rows = ["xyg".index(c) for c in outputs]

        def ref(t: float) -> tuple[Array, Array, Array]:
            a, v, acc = self.state(float(t))
            if not outputs:
                return a, v, acc
            J = robot.jacobian(a, outputs)
            return robot.end_effector(a)[rows], J @ v, J @ acc + robot.jacobian_dot_times(a, v, outputs)

        return ref

    def trajectory(self, outputs: str = "xy", sample_period: float = 1e-3) -> Trajectory:
        """The plan as a :class:`xjoint.trajectory.Trajectory` of the coordinates ``outputs`` (as
        :meth:`reference`; ``""``: the joint angles), sampled at the collocation points and every
        ``sample_period`` [s] and followed between samples by quintic Hermite interpolation, then
        held at rest: the reference :func:`xjoint.simulate` takes, so that a plan runs on every
        plant option (elastic cables, motor friction, capstan, sensors, contacts)."""
        period = float(sample_period)
        if not (np.isfinite(period) and 0.0 < period <= self.duration):
            raise PythonLayerError(f"sample_period: expected a period in (0, {self.duration:g}] s, got {sample_period!r}")
        times = np.union1d(self.t, np.arange(0.0, self.duration, period))
        times = times[np.concatenate([[True], np.diff(times) > 1e-12])]
        ref = self.reference(outputs)
        q, qd, qdd = (np.array(v) for v in zip(*(ref(t) for t in times), strict=True))
        return sampled(times - times[0], q, qd, qdd)


def _targets(robot: Robot, xy: Array, gamma: float) -> dict[str, float]:
    """The equilibrium's targets at the end-effector point ``xy``: (x, y), and the orientation
    ``gamma`` too when the robot needs n_cables - 1 = 3 targets (the 10j4c neck: the head keeps
    the start's orientation)."""
    out = {"x": float(xy[0]), "y": float(xy[1])}
    if robot.n_cables - 1 == 3:
        out["g"] = float(gamma)
    return out


def _point(robot: Robot, target: Any, f_min: float, start: Any = None) -> Equilibrium:
    """The minimum-tension equilibrium at an end-effector point (x, y) (with the start pose's
    orientation where the robot needs it) or a given Equilibrium."""
    if isinstance(target, Equilibrium):
        return target
    xy = np.asarray(target, dtype=float).ravel()
    if xy.shape != (2,):
        raise PythonLayerError(f"target: expected an end-effector point [x, y] or an Equilibrium, got {target!r}")
    gamma = 0.0 if start is None else float(robot.end_effector(np.asarray(start, dtype=float))[2])
    return robot.equilibrium(_targets(robot, xy, gamma), f_min=f_min, start=start)


def _quasi_static(robot: Robot, a: Equilibrium, b: Equilibrium, count_: int, f_min: float) -> tuple[Array, Array]:
    """Equilibria at ``count_`` end-effector points on the segment from a to b (the warm start)."""
    pa, pb = robot.end_effector(a.alpha), robot.end_effector(b.alpha)
    alphas, tens = [], []
    prev: Any = a
    for s in np.linspace(0.0, 1.0, count_):
        p = (1 - s) * pa + s * pb
        try:
            prev = robot.equilibrium(_targets(robot, p[:2], p[2]), f_min=f_min, start=prev)
            alphas.append(prev.alpha)
            tens.append(prev.tensions)
        except Exception:  # a point off the equilibrium set: interpolate the joints there
            alphas.append((1 - s) * a.alpha + s * b.alpha)
            tens.append((1 - s) * a.tensions + s * b.tensions)
    return np.array(alphas), np.array(tens)


class _Problem:
    """Hermite-Simpson collocation over phases sharing their boundary nodes."""

    def __init__(self, robot: Robot, intervals: list[int], t_min: Array, t_max: Array,
                 duration_bounds: list[tuple[float, float]], velocity_limit: float | None,
                 tension_rate: Array | None = None):
        ca = _casadi()
        self.ca, self.robot = ca, robot
        n, m = robot.n_joints, robot.n_cables
        self.n, self.m, self.intervals = n, m, intervals
        K = sum(intervals)
        self.K, self.P = K, 2 * K + 1  # collocation points
        nx = 2 * n
        self.nv = self.P * (nx + m) + len(intervals)
        self.w = ca.MX.sym("w", self.nv)
        self.lb = np.full(self.nv, -np.inf)
        self.ub = np.full(self.nv, np.inf)
        lim = robot.parameters().alpha_limit
        for p in range(self.P):
            sl = self._x(p)
            self.lb[sl.start:sl.start + n] = -lim
            self.ub[sl.start:sl.start + n] = lim
            if velocity_limit is not None:
                self.lb[sl.start + n:sl.stop] = -velocity_limit
                self.ub[sl.start + n:sl.stop] = velocity_limit
            self.lb[self._u(p)], self.ub[self._u(p)] = t_min, t_max
        for i, (lo, hi) in enumerate(duration_bounds):
            self.lb[self._T(i)], self.ub[self._T(i)] = lo, hi
        self.t_min, self.t_max = t_min, t_max

        def accel(z: Array) -> Array:
            return robot.forward_dynamics(z[:n], z[n:2 * n], z[2 * n:])

        def ee_xy(z: Array) -> Array:
            return robot.end_effector(z)[:2]

        def ee_vel(z: Array) -> Array:
            return robot.jacobian(z[:n], "xy") @ z[n:]

        self.accel_fn = accel
        self.dyn = _callback("xjoint_forward_dynamics", accel, 2 * n + m, n)
        self.ee = _callback("xjoint_end_effector", ee_xy, n, 2)
        self.eev = _callback("xjoint_ee_velocity", ee_vel, 2 * n, 2)
        self.g: list[Any] = []
        self.glb: list[Array] = []
        self.gub: list[Array] = []
        self.families: list[tuple[str, int, int]] = []  # (name, start, stop) in g
        self._size = 0
        self._collocation()
        if tension_rate is not None:
            self._rate_limit(tension_rate)

    def _x(self, p: int) -> slice:
        b = p * (2 * self.n + self.m)
        return slice(b, b + 2 * self.n)

    def _u(self, p: int) -> slice:
        b = p * (2 * self.n + self.m) + 2 * self.n
        return slice(b, b + self.m)

    def _T(self, i: int) -> int:
        return self.P * (2 * self.n + self.m) + i

    def X(self, p: int) -> Any:
        return self.w[self._x(p)]

    def U(self, p: int) -> Any:
        return self.w[self._u(p)]

    def add(self, name: str, expr: Any, lo: float | Array = 0.0, hi: float | Array = 0.0) -> None:
        size = int(expr.shape[0])
        self.g.append(expr)
        self.glb.append(np.broadcast_to(np.asarray(lo, dtype=float), (size,)).copy())
        self.gub.append(np.broadcast_to(np.asarray(hi, dtype=float), (size,)).copy())
        self.families.append((name, self._size, self._size + size))
        self._size += size

    def f(self, p: int) -> Any:
        x = self.X(p)
        return self.ca.vertcat(x[self.n:], self.dyn(self.ca.vertcat(x, self.U(p))))

    def phase_of(self, k: int) -> int:
        edges = np.cumsum(self.intervals)
        return int(np.searchsorted(edges, k, side="right"))

    def _collocation(self) -> None:
        ca = self.ca
        fs = [self.f(p) for p in range(self.P)]
        self.fs = fs
        mids, ends = [], []
        for k in range(self.K):
            ph = self.phase_of(k)
            h = self.w[self._T(ph)] / self.intervals[ph]
            a, mid, b = 2 * k, 2 * k + 1, 2 * k + 2
            xa, xm, xb = self.X(a), self.X(mid), self.X(b)
            mids.append(xm - (xa + xb) / 2 - h / 8 * (fs[a] - fs[b]))
            ends.append(xb - xa - h / 6 * (fs[a] + 4 * fs[mid] + fs[b]))
        self.add("dynamics (Hermite-Simpson midpoints)", ca.vertcat(*mids))
        self.add("dynamics (Hermite-Simpson nodes)", ca.vertcat(*ends))
        # piecewise-linear tensions: within the bounds at the nodes, within them everywhere
        self.add("tensions piecewise linear", ca.vertcat(*[self.U(2 * k + 1) - (self.U(2 * k) + self.U(2 * k + 2)) / 2
                                                           for k in range(self.K)]))

    def _rate_limit(self, rate: Array) -> None:
        """|df/dt| <= rate on every interval: the tensions are linear over an interval, so
        -rate h <= f(t_k+1) - f(t_k) <= rate h (linear in the variables, h the interval's duration)."""
        ca = self.ca
        ups, downs = [], []
        for k in range(self.K):
            ph = self.phase_of(k)
            h = self.w[self._T(ph)] / self.intervals[ph]
            step = self.U(2 * k + 2) - self.U(2 * k)
            ups.append(step - rate * h)
            downs.append(step + rate * h)
        self.add("tension rate |df/dt| <= tension_rate", ca.vertcat(*ups, *downs),
                 np.concatenate([np.full(self.K * self.m, -np.inf), np.zeros(self.K * self.m)]),
                 np.concatenate([np.zeros(self.K * self.m), np.full(self.K * self.m, np.inf)]))

    def node(self, k: int) -> int:
        """Collocation point index of node k (0..K)."""
        return 2 * k

    def times(self, w: Array) -> Array:
        t, out = 0.0, [0.0]
        for k in range(self.K):
            ph = self.phase_of(k)
            h = w[self._T(ph)] / self.intervals[ph]
            out += [t + h / 2, t + h]
            t += h
        return np.array(out)

    def solve(self, objective: Any, w0: Array, options: dict[str, Any]) -> tuple[Array, dict[str, Any], float]:
        ca = self.ca
        nlp = {"x": self.w, "f": objective, "g": ca.vertcat(*self.g)}
        opts = {"ipopt.hessian_approximation": "limited-memory", "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False,
                "ipopt.max_iter": 1000, "ipopt.tol": 1e-6, "ipopt.acceptable_tol": 1e-4,
                "ipopt.constr_viol_tol": 1e-7}
        opts.update({k if k.startswith("ipopt.") or k == "print_time" else "ipopt." + k: v for k, v in options.items()})
        solver = ca.nlpsol("xjoint_plan", "ipopt", nlp, opts)
        t0 = time.perf_counter()
        sol = solver(x0=np.clip(w0, self.lb, self.ub), lbx=self.lb, ubx=self.ub,
                     lbg=np.concatenate(self.glb), ubg=np.concatenate(self.gub))
        elapsed = time.perf_counter() - t0
        stats = solver.stats()
        return np.asarray(sol["x"], dtype=float).ravel(), stats, elapsed

    def violations(self, w: Array) -> list[tuple[str, float, int]]:
        """(family, largest violation, where) of every constraint family at ``w``, the largest first."""
        g = np.asarray(self.ca.Function("g", [self.w], [self.ca.vertcat(*self.g)])(w), dtype=float).ravel()
        lo, hi = np.concatenate(self.glb), np.concatenate(self.gub)
        viol = np.maximum(lo - g, g - hi)
        out = []
        for name, a, b in self.families:
            v = viol[a:b]
            out.append((name, float(v.max()), int(np.argmax(v))))
        bound = np.maximum(self.lb - w, w - self.ub)
        u_idx = np.concatenate([np.arange(self.nv)[self._u(p)] for p in range(self.P)])
        out.append(("tensions within [t_min, t_max]", float(bound[u_idx].max()), int(np.argmax(bound[u_idx]))))
        return sorted(out, key=lambda r: -r[1])

    def at_bounds(self, w: Array) -> str:
        u = np.array([w[self._u(p)] for p in range(self.P)])
        hi = np.mean(np.isclose(u, self.t_max, atol=1e-3 * (1 + np.abs(self.t_max))))
        lo = np.mean(np.isclose(u, self.t_min, atol=1e-3 * (1 + np.abs(self.t_min))))
        return f"{100 * hi:.0f}% of the planned tensions at t_max, {100 * lo:.0f}% at t_min"

    def plan(self, w: Array, stats: dict[str, Any], elapsed: float, hit: int | None, warm: dict[str, Array]) -> Plan:
        n, robot = self.n, self.robot
        t = self.times(w)
        X = np.array([w[self._x(p)] for p in range(self.P)])
        U = np.array([w[self._u(p)] for p in range(self.P)])
        alpha, alpha_dot = X[:, :n], X[:, n:]
        acc = np.array([robot.forward_dynamics(alpha[p], alpha_dot[p], U[p]) for p in range(self.P)])
        ee = np.array([robot.end_effector(a) for a in alpha])
        eev = np.array([robot.jacobian(alpha[p], "xy") @ alpha_dot[p] for p in range(self.P)])
        ends = tuple(float(v) for v in np.cumsum([w[self._T(i)] for i in range(len(self.intervals))]))
        return Plan(t=t, alpha=alpha, alpha_dot=alpha_dot, alpha_ddot=acc, tensions=U, ee=ee, ee_velocity=eev,
                    duration=float(t[-1]), phase_ends=ends, hit=hit, robot=robot, t_bounds=(self.t_min, self.t_max),
                    iterations=int(stats.get("iter_count", 0)), solve_time=elapsed, warm_start=warm,
                    status=str(stats.get("return_status", "")),
                    converged=str(stats.get("return_status", "")) in ("Solve_Succeeded", "Solved_To_Acceptable_Level"))

    def check(self, w: Array, stats: dict[str, Any], what: str) -> None:
        status = str(stats.get("return_status", ""))
        worst = self.violations(w)[0]
        infeasible = status in ("Infeasible_Problem_Detected", "Restoration_Failed", "Invalid_Number_Detected",
                                "Error_In_Step_Computation", "Not_Enough_Degrees_Of_Freedom")
        if worst[1] <= 1e-5 and not infeasible:
            return  # a feasible motion: optimal, or at the iteration cap (Plan.converged says which)
        name, value, where = worst
        raise PythonLayerError(
            f"{what}: no feasible motion found (IPOPT: {status}); the binding constraint is {name} "
            f"(violated by {value:.3g} at entry {where} of that family) with {self.at_bounds(w)}: "
            "allow more tension (t_max), more time, or a nearer target", field=what,
            reason=f"no feasible motion found (IPOPT: {status}); binding: {name}")


def _bounds(robot: Robot, t_min: float | ArrayLike | None, t_max: float | ArrayLike | None) -> tuple[Array, Array]:
    p = robot.parameters()
    lo = np.broadcast_to(np.asarray(p.f_min if t_min is None else t_min, dtype=float), (robot.n_cables,)).copy()
    if t_max is None and p.f_max is None:
        raise PythonLayerError("t_max: the robot has no f_max: give the upper tension bound")
    hi = np.broadcast_to(np.asarray(p.f_max if t_max is None else t_max, dtype=float), (robot.n_cables,)).copy()
    if np.any(hi <= lo):
        raise PythonLayerError(f"t_max: must exceed t_min ({hi.tolist()} <= {lo.tolist()})")
    return lo, hi


def _start_rest(pr: _Problem, start: Equilibrium, lo: Array, hi: Array, what: str) -> None:
    """Fixes the first node at rest at the start equilibrium, its tensions those that hold it."""
    if np.any(start.tensions > hi + 1e-9) or np.any(start.tensions < lo - 1e-9):
        j = int(np.argmax(np.maximum(start.tensions - hi, lo - start.tensions)))
        raise PythonLayerError(
            f"{what}: no feasible motion: the binding constraint is tensions within [t_min, t_max] at the start: "
            f"holding the start pose at rest needs cable {j} at {start.tensions[j]:.2f} N, outside "
            f"[{lo[j]:.2f}, {hi[j]:.2f}] N", field=what, reason="the start pose needs tensions outside the bounds")
    x0 = pr._x(0)
    pr.lb[x0] = pr.ub[x0] = np.concatenate([start.alpha, np.zeros(pr.n)])
    u0 = pr._u(0)
    pr.lb[u0] = pr.ub[u0] = start.tensions


def _end_rest(pr: _Problem, k: int) -> None:
    """Node k at rest: zero velocity and zero acceleration with its tensions."""
    xs = pr._x(pr.node(k))
    pr.lb[xs.start + pr.n:xs.stop] = pr.ub[xs.start + pr.n:xs.stop] = 0.0
    p = pr.node(k)
    pr.add("rest at the end (zero acceleration)", pr.dyn(pr.ca.vertcat(pr.X(p), pr.U(p))))


def _pack(pr: _Problem, alphas: Array, rates: Array, tens: Array, durations: list[float]) -> Array:
    """The decision vector from joint angles, rates and tensions at the collocation points and the phases' durations."""
    w0 = np.zeros(pr.nv)
    for p in range(pr.P):
        w0[pr._x(p)] = np.concatenate([alphas[p], rates[p]])
        w0[pr._u(p)] = tens[p]
    for i, d in enumerate(durations):
        w0[pr._T(i)] = d
    return w0


def _warm(pr: _Problem, alphas: Array, tens: Array, t: Array, durations: list[float]) -> Array:
    """The initial guess: joint angles and tensions at the collocation points, rates by differences."""
    return _pack(pr, alphas, np.gradient(alphas, t, axis=0), tens, durations)


def min_time(robot: Robot, start: Any, goal: Any, *, t_min: float | ArrayLike | None = None,
             t_max: float | ArrayLike | None = None, nodes: int = 20, duration_bounds: tuple[float, float] = (0.02, 5.0),
             guess: float = 1.0, velocity_limit: float | None = None, f_min: float | None = None,
             ipopt: dict[str, Any] | None = None) -> Plan:
    """The shortest motion from rest at ``start`` to rest at ``goal`` on the full dynamics.

    ``start``, ``goal``: end-effector points [x, y] [m] (the minimum-tension equilibria there,
    :meth:`Robot.equilibrium` with ``f_min``, default t_min's smallest) or :class:`Equilibrium`
    objects. The motion starts at rest at the start equilibrium with the tensions that hold it,
    and ends with the end effector at the goal point, at rest (zero rates, zero acceleration):
    the final pose is any equilibrium at that point. ``t_min``, ``t_max``: tension bounds [N]
    (one value or one per cable; default the robot's f_min and f_max). ``nodes``: the
    collocation intervals K; ``duration_bounds``: [s]; ``guess``: the warm start's duration [s]
    (the quasi-static path, equilibria interpolated along the segment). ``velocity_limit``:
    |alpha_dot| bound [rad/s] (default none). Raises :class:`~xjoint.XjointError` naming the
    binding constraint when IPOPT finds no feasible motion."""
    lo, hi = _bounds(robot, t_min, t_max)
    fm = float(lo.min()) if f_min is None else float(f_min)
    a, b = _point(robot, start, fm), None
    b = _point(robot, goal, fm, start=a.alpha)
    K = count("nodes", nodes, 2)
    pr = _Problem(robot, [K], lo, hi, [duration_bounds], velocity_limit)
    _start_rest(pr, a, lo, hi, "min_time")
    _end_rest(pr, K)
    pr.add("goal point", pr.ee(pr.X(pr.node(K))[: pr.n]) - np.asarray(robot.end_effector(b.alpha)[:2]))
    alphas, tens = _quasi_static(robot, a, b, pr.P, fm)
    s = np.linspace(0.0, 1.0, pr.P)
    t_guess = guess * np.arccos(1 - 2 * s) / np.pi  # the cycloid-like timing: slow at both ends
    w0 = _warm(pr, alphas, tens, t_guess, [guess])
    w, stats, elapsed = pr.solve(pr.w[pr._T(0)], w0, ipopt or {})
    pr.check(w, stats, "min_time")
    return pr.plan(w, stats, elapsed, None, {"t": t_guess, "alpha": alphas, "tensions": tens})


@dataclass(frozen=True)
class MeshStep:
    """One mesh of a refined strike (:func:`strike` with ``refine``)."""

    nodes: tuple[int, int]
    """Collocation intervals (run-up, stop)."""
    value: float
    """The objective's quantity on this mesh: the hit speed [m/s], or the hit time [s] for the
    shortest-time strike."""
    change: float
    """|value - the previous mesh's value| / |value| (inf for the first mesh)."""
    rk4_error: tuple[float, float]
    """:func:`rk4_check`'s largest error over the intervals: [rad], [rad/s]."""
    status: str
    iterations: int
    solve_time: float
    plan: Plan = field(repr=False, compare=False)
    """This mesh's plan (the last mesh's: the refined plan's motion, without its ``mesh``)."""


def strike(robot: Robot, start_target: Any, strike_target: Any, *, t_min: float | ArrayLike | None = None,
           t_max: float | ArrayLike | None = None, nodes: tuple[int, int] = (16, 16),
           duration_bounds: tuple[tuple[float, float], tuple[float, float]] = ((0.05, 2.0), (0.05, 2.0)),
           guess: tuple[float, float] = (0.3, 0.3), direction: ArrayLike | None = None,
           velocity_limit: float | None = None, tension_rate: float | ArrayLike | None = None,
           speed: float | None = None, refine: float | None = None, max_nodes: int = 160,
           warm_start: Plan | None = None, f_min: float | None = None,
           ipopt: dict[str, Any] | None = None) -> Plan:
    """The strike: from rest at ``start_target`` through ``strike_target`` with the largest
    end-effector speed there along ``direction``, then to rest (anywhere: zero rates, zero
    acceleration), in two phases of ``nodes`` intervals each (the hit at their common node).

    ``start_target``: an end-effector point [x, y] (its minimum-tension equilibrium) or an
    :class:`Equilibrium`; ``strike_target``: the point [x, y] [m]; ``direction``: default from
    the start point to the target. A robot whose equilibria need three targets (four cables:
    the 10j4c neck) holds the orientation too: gamma 0 at a start point (pass an Equilibrium
    for another), and the start's gamma at the target. The objective is the speed along ``direction`` at the hit,
    nothing else (the durations are free within ``duration_bounds``).

    ``speed`` [m/s]: the shortest-time strike instead: the earliest hit, with a speed along
    ``direction`` of at least ``speed`` there (0: any speed), then to rest.
    ``tension_rate`` [N/s] (one value or one per cable): |df/dt| <= tension_rate on every
    interval (the tensions are piecewise linear, so at every instant).

    ``refine``: a relative tolerance: after the first solve the intervals of both phases are
    doubled, warm-started from the previous plan, until the objective's quantity (the hit speed,
    or the hit time) changes by at most ``refine`` relative, or the next mesh would exceed
    ``max_nodes`` intervals in all; :attr:`Plan.mesh` holds each mesh's value and
    :func:`rk4_check` error, :attr:`Plan.mesh_converged` whether the tolerance was met.

    Warm start: ``warm_start`` (a plan of the same robot, re-sampled on this mesh), else the
    quasi-static path to the target at a uniform pace over ``guess[0]``, then held there. The
    other keywords as for :func:`min_time`."""
    lo, hi = _bounds(robot, t_min, t_max)
    fm = float(lo.min()) if f_min is None else float(f_min)
    a = _point(robot, start_target, fm)
    target = np.asarray(strike_target, dtype=float).ravel()
    if target.shape != (2,) or not np.all(np.isfinite(target)):
        raise PythonLayerError(f"strike_target: expected a finite end-effector point [x, y], got {strike_target!r}")
    pa = robot.end_effector(a.alpha)[:2]
    d = (target - pa) if direction is None else np.asarray(direction, dtype=float).ravel()
    if d.shape != (2,) or not np.linalg.norm(d) > 0 or not np.all(np.isfinite(d)):
        raise PythonLayerError(f"direction: expected a finite non-zero [d_x, d_y], got {direction!r}")
    d = d / np.linalg.norm(d)
    rate = None if tension_rate is None else _positive_per_cable(robot, "tension_rate", tension_rate)
    if speed is not None and not (np.isfinite(speed) and speed >= 0.0):
        raise PythonLayerError(f"speed: expected a finite speed >= 0 [m/s], got {speed!r}")
    if refine is not None and not (np.isfinite(refine) and refine > 0.0):
        raise PythonLayerError(f"refine: expected a relative tolerance > 0, got {refine!r}")
    if warm_start is not None and (warm_start.hit is None or warm_start.robot.n_joints != robot.n_joints
                                   or warm_start.robot.n_cables != robot.n_cables):
        raise PythonLayerError("warm_start: expected a strike plan of a robot with the same joints and cables")
    b = _point(robot, target, fm, start=a.alpha)
    if len(nodes) != 2:
        raise PythonLayerError(f"nodes: expected the intervals of the two phases (run-up, stop), got {nodes!r}")
    K = (count("nodes", nodes[0], 2), count("nodes", nodes[1], 2))
    limit = count("max_nodes", max_nodes, 4)
    if sum(K) > limit:
        raise PythonLayerError(f"max_nodes: {limit} is fewer than the first mesh's {sum(K)} intervals")

    def solve(K: tuple[int, int], warm: Plan | None) -> Plan:
        pr = _Problem(robot, list(K), lo, hi, list(duration_bounds), velocity_limit, rate)
        _start_rest(pr, a, lo, hi, "strike")
        _end_rest(pr, K[0] + K[1])
        hit = pr.node(K[0])
        pr.add("strike target point", pr.ee(pr.X(hit)[: pr.n]) - target)
        along = pr.ca.dot(pr.eev(pr.X(hit)), d)
        if speed is not None:
            pr.add("strike speed at the target >= speed", along, speed, np.inf)
        q1, t1 = _quasi_static(robot, a, b, 2 * K[0] + 1, fm)
        quasi = {"t": np.concatenate([np.linspace(0, guess[0], 2 * K[0] + 1),
                                      guess[0] + np.linspace(0, guess[1], 2 * K[1] + 1)[1:]]),
                 "alpha": np.vstack([q1, np.repeat(q1[-1:], 2 * K[1], axis=0)]),
                 "tensions": np.vstack([t1, np.repeat(t1[-1:], 2 * K[1], axis=0)])}
        if warm is None:
            w0 = _warm(pr, quasi["alpha"], quasi["tensions"], quasi["t"], list(guess))
        else:
            w0 = _warm_from_plan(pr, warm)
        objective = pr.w[pr._T(0)] if speed is not None else -along
        w, stats, elapsed = pr.solve(objective, w0, ipopt or {})
        pr.check(w, stats, "strike")
        return pr.plan(w, stats, elapsed, hit, quasi)

    def value(p: Plan) -> float:
        return p.phase_ends[0] if speed is not None else float(p.ee_velocity[p.hit] @ d)

    def step(p: Plan, K: tuple[int, int], previous: float | None) -> MeshStep:
        err = rk4_check(p).max(axis=0)
        v = value(p)
        change = np.inf if previous is None else abs(v - previous) / max(abs(v), 1e-12)
        return MeshStep(nodes=K, value=v, change=float(change), rk4_error=(float(err[0]), float(err[1])),
                        status=p.status, iterations=p.iterations, solve_time=p.solve_time, plan=p)

    plan = solve(K, warm_start)
    if refine is None:
        return plan
    history = [step(plan, K, None)]
    while history[-1].change > refine and 2 * sum(K) <= limit:
        K = (2 * K[0], 2 * K[1])
        plan = solve(K, plan)
        history.append(step(plan, K, history[-1].value))
    return replace(plan, mesh=tuple(history), mesh_converged=history[-1].change <= refine)


def _positive_per_cable(robot: Robot, name: str, value: float | ArrayLike) -> Array:
    """A bound per cable (one value or one per cable), each finite and > 0, else an error naming ``name``."""
    v = np.asarray(value, dtype=float).ravel()
    if v.size not in (1, robot.n_cables):
        raise PythonLayerError(f"{name}: expected one value or one per cable ({robot.n_cables}), got {v.size}")
    v = np.broadcast_to(v, (robot.n_cables,)).copy()
    if not np.all(np.isfinite(v)) or np.any(v <= 0.0):
        raise PythonLayerError(f"{name}: every value must be finite and > 0, got {v.tolist()}")
    return v


def _warm_from_plan(pr: _Problem, plan: Plan) -> Array:
    """The initial guess from another plan of the same phases: its phase durations, its motion
    (:meth:`Plan.state`) and tensions (:meth:`Plan.tension`) sampled at this mesh's points."""
    ends = np.asarray(plan.phase_ends, dtype=float)
    if ends.size != len(pr.intervals):
        raise PythonLayerError(f"warm_start: a plan of {ends.size} phases for a problem of {len(pr.intervals)}")
    durations = np.diff(np.concatenate([[0.0], ends]))
    t, start = [0.0], 0.0
    for dur, k in zip(durations, pr.intervals):
        t += list(start + dur * np.arange(1, 2 * k + 1) / (2 * k))
        start += dur
    t_arr = np.minimum(np.array(t), plan.t[-1])
    alpha, alpha_dot, _ = plan.state(t_arr)
    return _pack(pr, alpha, alpha_dot, plan.tension(t_arr), list(durations))


@dataclass(frozen=True)
class Margins:
    """Planning margins that leave a feedback controller room (:func:`tracking_margins`)."""

    t_min: Array
    t_max: Array
    tension_rate: Array
    """|df/dt| bound [N/s] per cable."""

    def as_kwargs(self) -> dict[str, Any]:
        """The keywords of :func:`strike` and :func:`min_time`: ``t_min``, ``t_max``, ``tension_rate``."""
        return {"t_min": self.t_min, "t_max": self.t_max, "tension_rate": self.tension_rate}


def tracking_margins(robot: Robot, omega: float, share: float = 0.1, *, f_min: float | ArrayLike | None = None,
                     f_max: float | ArrayLike | None = None) -> Margins:
    """The rule for a plan a controller of closed-loop pole ``omega`` [rad/s] can follow: of the
    motors' range D = f_max - f_min (default the robot's), a ``share`` on each side is left to
    the feedback (the plan's bounds [f_min + share D, f_max - share D]), and within one
    closed-loop time constant 1 / omega the planned tension moves by at most that margin:
    |df/dt| <= share D omega. A controller lagging the plan by about 1 / omega then commands
    tensions within the motors' range. The rule is a design choice, not a guarantee: the
    tracking run (:func:`track`) says whether it holds."""
    if not (np.isfinite(omega) and omega > 0.0):
        raise PythonLayerError(f"omega: expected a finite pole > 0 [rad/s], got {omega!r}")
    if not (np.isfinite(share) and 0.0 < share < 0.5):
        raise PythonLayerError(f"share: expected a share of the tension range in (0, 0.5), got {share!r}")
    lo, hi = _bounds(robot, f_min, f_max)
    span = hi - lo
    return Margins(t_min=lo + share * span, t_max=hi - share * span, tension_rate=share * span * omega)


def rk4_check(plan: Plan, max_step: float = 2e-4) -> Array:
    """An independent check of the dynamics: the core's forward dynamics integrated by RK4
    (steps of at most ``max_step`` [s]: the 4J3C robot's fastest open-loop mode, about
    -1000 1/s from the pivots' viscous friction on light bars, makes RK4 unstable beyond about
    2.7 ms) from each node to the next with the planned tensions; returns, per interval,
    the largest |alpha| and |alpha_dot| difference from the planned next node
    (shape (K, 2): [rad], [rad/s])."""
    robot, n = plan.robot, plan.robot.n_joints
    out = []
    for k in range((len(plan.t) - 1) // 2):
        t0, t1 = plan.t[2 * k], plan.t[2 * k + 2]
        x = np.concatenate([plan.alpha[2 * k], plan.alpha_dot[2 * k]])
        substeps = max(1, int(np.ceil((t1 - t0) / max_step)))
        h = (t1 - t0) / substeps

        def f(t: float, x: Array) -> Array:
            return np.concatenate([x[n:], robot.forward_dynamics(x[:n], x[n:], plan.tension(t))])

        t = t0
        for _ in range(substeps):
            k1 = f(t, x)
            k2 = f(t + h / 2, x + h / 2 * k1)
            k3 = f(t + h / 2, x + h / 2 * k2)
            k4 = f(t + h, x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
        out.append([np.abs(x[:n] - plan.alpha[2 * k + 2]).max(), np.abs(x[n:] - plan.alpha_dot[2 * k + 2]).max()])
    return np.array(out)


@dataclass(frozen=True)
class Tracking:
    """A closed-loop run of a plan (one row per control period)."""

    t: Array
    alpha: Array
    alpha_dot: Array
    ee: Array
    """End-effector pose [x, y, gamma]."""
    ee_velocity: Array
    q_d: Array
    """The reference of the controlled coordinates."""
    tensions: Array
    """The controller's commands [N] (the rigid plant applies them, clamped at >= 0)."""
    state: Array
    """The controller's internal state (PID integrals) after each step."""
    error: Array
    """|q - q_d| of the controlled coordinates (Euclidean) [m]."""
    saturated: NDArray[np.bool_]
    """Some tension clamped by the controller (at f_min or f_max) at that step."""
    stopped: tuple[float, str] | None = None
    """(time, reason) when the run stopped early (the controller or the model refused the state:
    a diverging loop), else None; the rows end there."""


def track(robot: Robot, controller: Any, plan: Plan, *, duration: float | None = None, control_period: float = 1e-3,
          substeps: int = 10) -> Tracking:
    """Runs ``controller`` (any xjoint controller: :class:`~xjoint.Pctc`, :class:`~xjoint.TaskCtc`,
    :class:`~xjoint.JointCtc`) on ``robot`` along ``plan`` from the plan's start at rest: the
    rigid-cable plant of :func:`xjoint.simulate` with its default options (the commands clamped
    at >= 0, no motor friction, exact sensors), RK4 with ``substeps`` steps per control period,
    the commands held over the period. This loop logs the controller's internal state, which
    :func:`frozen_time_poles` needs; for the plant options (elastic cables, motor friction,
    capstan, sensors, contacts) run :func:`xjoint.simulate` on :meth:`Plan.trajectory`: on the
    rigid plant the two agree (the tests check both, and this loop against
    :func:`xjoint.simulate` on a cycloidal reference). The
    reference is :meth:`Plan.reference` in the controller's coordinates. A run whose state leaves
    the model (a joint angle beyond +-pi, a refused step: a diverging loop) stops there, with
    ``stopped`` set, as :func:`xjoint.simulate` does."""
    ref = plan.reference(controller.outputs)
    n = robot.n_joints
    T = plan.duration + 0.2 if duration is None else float(duration)
    steps = int(round(T / control_period))
    x = np.concatenate([plan.alpha[0], np.zeros(n)])
    h = control_period / count("substeps", substeps, 1)
    rows: dict[str, list[Array]] = {k: [] for k in ("t", "alpha", "alpha_dot", "ee", "eev", "q_d", "f", "z", "err", "sat")}
    rows_ = ["xyg".index(c) for c in controller.outputs]
    controller.reset()
    stopped: tuple[float, str] | None = None
    for i in range(steps + 1):
        t = i * control_period
        q, qd, qdd = ref(t)
        try:
            f = np.array(controller.step(x[:n], x[n:], (q, qd, qdd), dt=control_period), dtype=float)
        except XjointError as e:
            stopped = (t, str(e))
            break
        ee = robot.end_effector(x[:n])
        now = ee[rows_] if rows_ else x[:n]
        for key, val in (("t", np.array([t])), ("alpha", x[:n].copy()), ("alpha_dot", x[n:].copy()), ("ee", ee),
                         ("eev", robot.jacobian(x[:n], "xy") @ x[n:]), ("q_d", q), ("f", f),
                         ("z", np.asarray(controller.state, dtype=float)), ("err", np.array([np.linalg.norm(now - q)])),
                         ("sat", np.array([bool(np.any(controller.last.saturated))]))):
            rows[key].append(val)
        if i == steps:
            break
        fp = np.maximum(f, 0.0)

        def dyn(x: Array, fp: Array = fp) -> Array:
            return np.concatenate([x[n:], robot.forward_dynamics(x[:n], x[n:], fp)])

        try:
            for _ in range(substeps):
                k1 = dyn(x)
                k2 = dyn(x + h / 2 * k1)
                k3 = dyn(x + h / 2 * k2)
                k4 = dyn(x + h * k3)
                x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            if not np.all(np.isfinite(x)) or np.abs(x[:n]).max() >= np.pi:
                raise XjointError(f"the state left the model (alpha = {np.round(x[:n], 3).tolist()} rad)")
        except XjointError as e:
            stopped = (t + control_period, f"the closed loop diverged: {e}")
            break
    r = {k: np.array(v) for k, v in rows.items()}
    return Tracking(t=r["t"].ravel(), alpha=r["alpha"], alpha_dot=r["alpha_dot"], ee=r["ee"], ee_velocity=r["eev"],
                    q_d=r["q_d"], tensions=r["f"], state=r["z"], error=r["err"].ravel(),
                    saturated=r["sat"].ravel().astype(bool), stopped=stopped)


def closed_loop_matrix(robot: Robot, controller: Any, alpha: Array, alpha_dot: Array, z: Array,
                       reference: tuple[Array, Array, Array], eps: float = 1e-6) -> Array:
    """The state matrix of the continuous closed loop (alpha, alpha_dot, controller state) at a
    state that need not be at rest, the reference frozen: central differences of the core's
    forward dynamics with the controller's own ``output`` (clamped at >= 0 as the plant does)
    and ``state_derivative``."""
    n = robot.n_joints
    nz = len(z)

    def rhs(x: Array) -> Array:
        controller.state = x[2 * n:]
        f = np.maximum(np.asarray(controller.output(x[:n], x[n:2 * n], reference), dtype=float), 0.0)
        zd = np.asarray(controller.state_derivative(x[:n], x[n:2 * n], reference), dtype=float) if nz else np.zeros(0)
        return np.concatenate([x[n:2 * n], robot.forward_dynamics(x[:n], x[n:2 * n], f), zd])

    x0 = np.concatenate([alpha, alpha_dot, z])
    saved = np.asarray(controller.state, dtype=float)
    try:
        return _fd_jacobian(rhs, x0, eps)
    finally:
        controller.state = saved


def frozen_time_poles(robot: Robot, controller: Any, run: Tracking, plan: Plan, *,
                      every: int = 5) -> tuple[Array, Array]:
    """The frozen-time linearisation of the closed loop along a run: at every ``every``-th row of
    ``run`` (its state, the controller's state, the plan's reference at that time), the state
    matrix of :func:`closed_loop_matrix`; returns (t, the largest real part of its eigenvalues).
    Where a tension is clamped (``run.saturated``) the clamped cable's column is zero and the
    matrix describes the saturated loop. A frozen-time spectrum in the left half plane does not
    prove the time-varying loop stable, nor does a positive real part prove it unstable; it
    says where the loop, frozen, would diverge."""
    ref = plan.reference(controller.outputs)
    idx = np.arange(0, len(run.t), count("every", every, 1))
    reals = [float(np.linalg.eigvals(closed_loop_matrix(robot, controller, run.alpha[i], run.alpha_dot[i],
                                                         run.state[i], ref(run.t[i]))).real.max()) for i in idx]
    return run.t[idx], np.array(reals)


__all__ = ["Plan", "MeshStep", "Margins", "tracking_margins", "Tracking", "min_time", "strike", "rk4_check", "track",
           "closed_loop_matrix", "frozen_time_poles"]

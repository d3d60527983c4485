//! Time-optimal path parameterisation by reachability analysis (TOPP-RA: Pham & Pham 2018,
//! *A new approach to time-optimal path parameterization based on reachability analysis*,
//! IEEE T-RO 34(3)), for fully actuated robots under cable-tension limits. Equation numbers are
//! not cited for that paper: its steps are named as it names them.
//!
//! Along a path q(s), s in [s_0, s_N], with u = s_ddot and x = s_dot^2, the dynamics
//! M q_ddot + d = Z t (seed 000 Eq. 5) with q_dot = q' s_dot, q_ddot = q' u + q'' x need the
//! generalised forces tau(s) = a(s) u + b(s) x + c(s), a = M q', b = M q'' + C(q, q') q',
//! c = grad U (the Coriolis vector is quadratic in the rates, so C(q, q' s_dot) q' s_dot =
//! C(q, q') q' x). M and the Coriolis terms include the motors' reflected inertia (seed 003
//! Eqs. 24, 26), c holds gravity and the springs. The tensions are admissible when tau lies in
//! the zonotope Z [t_min, t_max]^m, {tau : N tau <= h} (`zonotope.rs`): per grid point linear
//! inequalities in (u, x). Velocity limits bound x alone. Stage i runs from s_i to s_{i+1} with
//! u_i constant, so x_{i+1} = x_i + 2 Delta_i u_i; the constraints are collocated: (u_i, x_i)
//! admissible at s_i.
//!
//! Backward pass: the controllable sets K_i = [lo_i, hi_i] of the x from which the robot can
//! still reach rest at s_N: K_N = {0} and K_i = {x : exists u, (u, x) admissible at i,
//! x + 2 Delta_i u in K_{i+1}}, two 2-variable LPs per stage (`lp2.rs`). Forward pass: x_0 = 0
//! and the greedy u_i = max{u : (u, x_i) admissible, x_i + 2 Delta_i u in K_{i+1}}, which the
//! paper proves time-optimal. Times: t_{i+1} - t_i = 2 Delta_i / (s_dot_i + s_dot_{i+1})
//! (constant s_ddot on each stage).

use nalgebra::DMatrix;

use super::lp2::{self, Row};
use super::zonotope::Zonotope;
use crate::error::{check_vector, Error, Result};
use crate::model::robot::Robot;
use crate::{QpTda, Tda, UpperBound};

/// The largest s_dot^2 the programmes consider [1/s^2 in s's unit]: s_dot up to 10^4 (a
/// bound for the LPs' box where no limit bounds x; a path of unit length is then run in 0.1 ms).
const X_BIG: f64 = 1e8;

/// A joint path sampled on a grid: s, and q, dq/ds, d2q/ds2 at each grid point (row-major,
/// one row of n values per point). Checked when made, read-only after.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPath {
    n: usize,
    s: Vec<f64>,
    q: Vec<f64>,
    q_s: Vec<f64>,
    q_ss: Vec<f64>,
}

impl JointPath {
    /// A path given directly at its grid points (each of q, q_s, q_ss row-major, s.len() x n).
    pub fn new(n: usize, s: Vec<f64>, q: Vec<f64>, q_s: Vec<f64>, q_ss: Vec<f64>) -> Result<Self> {
        let k = s.len();
        if k < 2 {
            return Err(Error::input("path.s", format!("a path needs at least two grid points, got {k}")));
        }
        check_vector("path.s", &s, k)?;
        if let Some(i) = (1..k).find(|&i| !(s[i] > s[i - 1])) {
            return Err(Error::input(format!("path.s[{i}]"), format!("must increase strictly, got {} after {}", s[i], s[i - 1])));
        }
        check_vector("path.q", &q, k * n)?;
        check_vector("path.q_s", &q_s, k * n)?;
        check_vector("path.q_ss", &q_ss, k * n)?;
        Ok(JointPath { n, s, q, q_s, q_ss })
    }

    /// The natural cubic spline through `waypoints` (row-major, K x n) at the knots `knots`
    /// (K values, strictly increasing; None: 0, 1, ..., normalised to [0, 1]), sampled at `grid`.
    pub fn from_waypoints(n: usize, waypoints: &[f64], knots: Option<&[f64]>, grid: &[f64]) -> Result<Self> {
        if n == 0 || !waypoints.len().is_multiple_of(n) {
            return Err(Error::input("waypoints", format!("expected rows of {n} joint angles, got {} values", waypoints.len())));
        }
        let k = waypoints.len() / n;
        let uniform: Vec<f64> = (0..k).map(|i| i as f64 / (k.max(2) - 1) as f64).collect();
        let knots = knots.unwrap_or(&uniform);
        let [q, q_s, q_ss] = super::spline::natural_cubic(knots, waypoints, n, grid)?;
        JointPath::new(n, grid.to_vec(), q, q_s, q_ss)
    }

    /// Path parameter at the grid points, strictly increasing.
    pub fn s(&self) -> &[f64] {
        &self.s
    }

    /// Joint angles q(s_i) [rad], row-major.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// dq/ds at s_i [rad per unit of s], row-major.
    pub fn q_s(&self) -> &[f64] {
        &self.q_s
    }

    /// d2q/ds2 at s_i, row-major.
    pub fn q_ss(&self) -> &[f64] {
        &self.q_ss
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.n
    }

    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// True when there is no grid point (never, for a path made by `new`).
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    fn row<'a>(&self, v: &'a [f64], i: usize) -> &'a [f64] {
        &v[i * self.n..(i + 1) * self.n]
    }
}

/// The limits of a time-optimal parameterisation.
#[derive(Clone, Debug, PartialEq)]
pub struct PathLimits {
    /// Lower tension bound per cable [N].
    pub t_min: Vec<f64>,
    /// Upper tension bound per cable [N] (a motor torque limit tau_max maps to
    /// tau_max R / r_d: the model's tensions are the motors' drive forces).
    pub t_max: Vec<f64>,
    /// Joint rate limit per joint [rad/s], or none.
    pub joint_velocity: Option<Vec<f64>>,
    /// Motor speed limit per motor [rad/s at the motor shaft: theta_dot = (R / r_d) Z^T q_dot,
    /// seed 003 Eq. 20], or none.
    pub motor_speed: Option<Vec<f64>>,
}

impl PathLimits {
    /// The robot's tension bounds [f_min, f_max] and no velocity limit; an error when the
    /// robot has no f_max (without an upper bound internal tension makes any motion feasible).
    pub fn of_robot(robot: &Robot) -> Result<Self> {
        let m = robot.n_cables();
        let t_max = robot.f_max().ok_or_else(|| {
            Error::input(
                "t_max",
                "the robot has no f_max: give the upper tension bound (without one, internal tension makes any motion feasible)",
            )
        })?;
        Ok(PathLimits { t_min: vec![robot.f_min(); m], t_max: vec![t_max; m], joint_velocity: None, motor_speed: None })
    }

    fn check(&self, robot: &Robot) -> Result<()> {
        let (n, m) = (robot.n_joints(), robot.n_cables());
        check_vector("t_min", &self.t_min, m)?;
        check_vector("t_max", &self.t_max, m)?;
        if let Some(j) = (0..m).find(|&j| !(self.t_max[j] > self.t_min[j])) {
            return Err(Error::input(
                format!("t_max[{j}]"),
                format!("must be > t_min[{j}] = {} N, got {} N", self.t_min[j], self.t_max[j]),
            ));
        }
        for (name, limit, len) in [("velocity_limit", &self.joint_velocity, n), ("motor_speed_limit", &self.motor_speed, m)] {
            if let Some(v) = limit {
                check_vector(name, v, len)?;
                if let Some(k) = v.iter().position(|v| !(*v > 0.0)) {
                    return Err(Error::input(format!("{name}[{k}]"), format!("must be > 0 rad/s, got {}", v[k])));
                }
            }
        }
        Ok(())
    }
}

/// A time-optimal parameterisation: every array at the path's grid points (row-major).
#[derive(Clone, Debug, PartialEq)]
pub struct TimeOptimal {
    /// Path parameter.
    pub s: Vec<f64>,
    /// ds/dt.
    pub s_dot: Vec<f64>,
    /// d2s/dt2 of the stage starting at each point (the last point: the nearest admissible
    /// value to the last stage's).
    pub s_ddot: Vec<f64>,
    /// Time stamps [s], t_0 = 0.
    pub t: Vec<f64>,
    /// Total duration [s].
    pub duration: f64,
    /// Cable tensions [N], m per point, from the tension distribution (`control/tension.rs`).
    pub tensions: Vec<f64>,
    /// Joint angles [rad], n per point.
    pub q: Vec<f64>,
    /// Joint rates q' s_dot [rad/s].
    pub q_dot: Vec<f64>,
    /// Joint accelerations q' s_ddot + q'' s_dot^2 [rad/s^2].
    pub q_ddot: Vec<f64>,
}

/// One grid point's constraints: tau = a u + b x + c, the zonotope's rows on (u, x), the
/// velocity bound on x and Z.
pub(super) struct Stage {
    pub(super) rows: std::ops::Range<usize>,
    pub(super) x_max: f64,
}

impl Robot {
    /// The time-optimal parameterisation of `path` from rest to rest under `limits`
    /// (TOPP-RA, see the module's doc). Errors: a path beyond the joint limit (naming the joint
    /// and the grid point), a robot that is not fully actuated along the path, joint viscous
    /// friction (linear in s_dot, not in s_dot^2), and an infeasible path (naming the grid
    /// points and the binding tension facet).
    pub fn time_optimal(&self, path: &JointPath, limits: &PathLimits) -> Result<TimeOptimal> {
        let (n, m) = (self.n_joints(), self.n_cables());
        if path.n_joints() != n {
            return Err(Error::input("path", format!("expected {n} joint angles per point, got {}", path.n_joints())));
        }
        if self.f_v() != 0.0 {
            return Err(Error::input(
                "friction.f_v",
                "the time-optimal parameterisation needs forces linear in s_dot^2; joint viscous friction is linear in s_dot (set f_v = 0)",
            ));
        }
        limits.check(self)?;
        let np = path.len();
        // joint limits, on every grid point
        for i in 0..np {
            if let Some((j, a)) = path.row(&path.q, i).iter().enumerate().find(|(_, a)| !(a.abs() <= self.alpha_limit)) {
                return Err(Error::input(
                    "path",
                    format!(
                        "joint {j} reaches {:.2} deg at grid point {i} (s = {}), beyond the joint limit {:.2} deg",
                        a.to_degrees(),
                        path.s[i],
                        self.alpha_limit.to_degrees()
                    ),
                ));
            }
        }
        let mut data = self.create_data();
        let mut zon = Zonotope::new(n, m)?;
        let mut stages = Vec::with_capacity(np);
        let mut rows: Vec<Row> = Vec::with_capacity(np * 2 * n * m);
        // tau's coefficients a, b, c per point (n each) and Z (n x m, column-major)
        let mut abc = vec![0.0; np * 3 * n];
        let mut zs = vec![0.0; np * n * m];
        let k_motor = self.gear_ratio / self.drum_radius;
        for i in 0..np {
            let (q, q_s, q_ss) = (path.row(&path.q, i), path.row(&path.q_s, i), path.row(&path.q_ss, i));
            // at alpha_dot = q' the Coriolis vector is C(q, q') q' (quadratic in the rates)
            self.evaluate_for_control(&mut data, q, q_s).map_err(|e| at_point(e, i, path.s[i]))?;
            let coef = &mut abc[i * 3 * n..(i + 1) * 3 * n];
            for r in 0..n {
                let (mut a, mut b) = (0.0, data.coriolis[r]);
                for k in 0..n {
                    a += data.mass[(r, k)] * q_s[k];
                    b += data.mass[(r, k)] * q_ss[k];
                }
                coef[r] = a;
                coef[n + r] = b;
                coef[2 * n + r] = data.potential_gradient[r];
            }
            zs[i * n * m..(i + 1) * n * m].copy_from_slice(data.z.as_slice());
            zon.update(&data.z, &limits.t_min, &limits.t_max).map_err(|e| at_point(e, i, path.s[i]))?;
            let start = rows.len();
            for f in 0..zon.len() {
                let nu = zon.normal(f);
                let dot = |v: &[f64]| nu.iter().zip(v).map(|(p, q)| p * q).sum::<f64>();
                rows.push(lp2::normalise([dot(&coef[..n]), dot(&coef[n..2 * n]), zon.offset(f) - dot(&coef[2 * n..])]));
            }
            // velocity limits: |q'_k| s_dot <= v_k, |(R / r_d) Z^T q'|_j s_dot <= w_j
            let mut x_max = X_BIG;
            if let Some(v) = &limits.joint_velocity {
                for k in 0..n {
                    if q_s[k] != 0.0 {
                        x_max = x_max.min((v[k] / q_s[k]).powi(2));
                    }
                }
            }
            if let Some(w) = &limits.motor_speed {
                for j in 0..m {
                    let rate = k_motor * (0..n).map(|k| data.z[(k, j)] * q_s[k]).sum::<f64>();
                    if rate != 0.0 {
                        x_max = x_max.min((w[j] / rate).powi(2));
                    }
                }
            }
            stages.push(Stage { rows: start..rows.len(), x_max });
        }

        let (x, u) = match reachability(&path.s, &rows, &stages) {
            Ok(xu) => xu,
            Err(Failure::Empty(i)) => return Err(self.infeasible(path, &stages, &rows, i, limits)),
            Err(Failure::NotAtRest(lo, hi)) => {
                return Err(Error::input(
                    "path",
                    format!(
                        "the path cannot start at rest: at grid point 0 (s = {}) the controllable set is s_dot^2 in [{lo:.4e}, {hi:.4e}]",
                        path.s[0]
                    ),
                ))
            }
            Err(Failure::Left(i, x)) => {
                return Err(Error::numerical(
                    "path",
                    format!("the forward pass left the controllable set at grid point {i} (s = {}, s_dot^2 = {x:.6e})", path.s[i]),
                ))
            }
        };
        let last = np - 1;

        // times, rates, accelerations
        let s_dot: Vec<f64> = x.iter().map(|v| v.max(0.0).sqrt()).collect();
        let mut t = vec![0.0; np];
        for i in 0..last {
            let v = s_dot[i] + s_dot[i + 1];
            if !(v > 0.0) {
                return Err(Error::input(
                    "path",
                    format!("s_dot is zero at grid points {i} and {} (s = {}): the limits stop the motion there", i + 1, path.s[i]),
                ));
            }
            t[i + 1] = t[i] + 2.0 * (path.s[i + 1] - path.s[i]) / v;
        }
        let mut q_dot = vec![0.0; np * n];
        let mut q_ddot = vec![0.0; np * n];
        for i in 0..np {
            for k in 0..n {
                let (qs, qss) = (path.q_s[i * n + k], path.q_ss[i * n + k]);
                q_dot[i * n + k] = qs * s_dot[i];
                q_ddot[i * n + k] = qs * u[i] + qss * x[i];
            }
        }

        // tensions by the project's tension distribution: Z t = tau, t_min <= t <= t_max
        let tensions = self.path_tensions(path, &abc, &zs, &u, &x, limits)?;
        let duration = t[last];
        if !duration.is_finite() {
            return Err(Error::numerical("duration", format!("non-finite duration {duration}")));
        }
        Ok(TimeOptimal { s: path.s.clone(), s_dot, s_ddot: u, t, duration, tensions, q: path.q.clone(), q_dot, q_ddot })
    }

    /// Z t = tau at each point: the closed form (one degree of redundancy: seed 003 Eq. 63,
    /// minimum tension), the QP for more (or where the closed form fails), a solve for m = n.
    fn path_tensions(&self, path: &JointPath, abc: &[f64], zs: &[f64], u: &[f64], x: &[f64], limits: &PathLimits) -> Result<Vec<f64>> {
        let (n, m, np) = (self.n_joints(), self.n_cables(), path.len());
        let mut tda = Tda::new(m);
        let mut qp = QpTda::new(n, m, true)?;
        // rounding: u_i sits on a facet, so a tension may exceed t_max by ~1e-12 relative
        let loose: Vec<f64> = limits.t_max.iter().map(|v| v + 1e-7 * (1.0 + v.abs())).collect();
        let mut z = DMatrix::zeros(n, m);
        let mut tau = vec![0.0; n];
        let mut out = vec![0.0; np * m];
        for i in 0..np {
            z.as_mut_slice().copy_from_slice(&zs[i * n * m..(i + 1) * n * m]);
            let coef = &abc[i * 3 * n..(i + 1) * 3 * n];
            for r in 0..n {
                tau[r] = coef[r] * u[i] + coef[n + r] * x[i] + coef[2 * n + r];
            }
            let t = &mut out[i * m..(i + 1) * m];
            let solved = if m == n {
                z.clone().lu().solve(&nalgebra::DVector::from_column_slice(&tau)).map(|v| t.copy_from_slice(v.as_slice())).is_some()
            } else {
                let closed = m == n + 1
                    && tda
                        .solve(&z, &tau, &limits.t_min, Some(&loose), UpperBound::Fail)
                        .map(|d| t.copy_from_slice(d.tensions.as_slice()))
                        .is_ok();
                closed || qp.solve(&z, &tau, &limits.t_min, Some(&loose)).map(|f| t.copy_from_slice(f.as_slice())).is_ok()
            };
            let worst = (0..m).map(|j| (limits.t_min[j] - t[j]).max(t[j] - limits.t_max[j])).fold(f64::NEG_INFINITY, f64::max);
            if !solved || !(worst <= 1e-6 * (1.0 + limits.t_max.iter().fold(0.0_f64, |a, b| a.max(b.abs())))) {
                return Err(Error::numerical(
                    "tensions",
                    format!(
                        "the tension distribution found no tensions within bounds at grid point {i} (s = {}), off by {worst:.3e} N",
                        path.s[i]
                    ),
                ));
            }
            for j in 0..m {
                t[j] = t[j].clamp(limits.t_min[j], limits.t_max[j]);
            }
        }
        Ok(out)
    }

    /// The error of an infeasible path, from the point where the backward pass stopped: the
    /// grid points where no (u, x) is admissible at all and, at the first of them, the tension
    /// facet the nearest rest state violates most; else why the controllable set is empty.
    fn infeasible(&self, path: &JointPath, stages: &[Stage], rows: &[Row], at: usize, limits: &PathLimits) -> Error {
        let empty = format!(
            "the controllable set is empty at grid point {at} (s = {}): no admissible motion from there brings the robot to rest at the end of the path \
             under the tension limits [{:?} N, {:?} N]",
            path.s[at], limits.t_min, limits.t_max
        );
        // the points where not even rest is admissible (x = 0, any s_ddot): the robot cannot be held there
        let held = |i: usize| lp2::interval_at(&rows[stages[i].rows.clone()], 0.0, -X_BIG, X_BIG).is_some();
        let bad: Vec<usize> = (0..path.len()).filter(|&i| !held(i)).collect();
        let Some(&first) = bad.first() else {
            return Error::input("path", empty);
        };
        // runs of consecutive infeasible points: "12-40, 77"
        let mut runs = Vec::new();
        let mut k = 0;
        while k < bad.len() {
            let mut e = k;
            while e + 1 < bad.len() && bad[e + 1] == bad[e] + 1 {
                e += 1;
            }
            runs.push(if e > k { format!("{}-{}", bad[k], bad[e]) } else { format!("{}", bad[k]) });
            k = e + 1;
        }
        // at the first one, at rest: the u that minimises the largest facet violation v
        // (a 2-variable LP in (u, v): nu_f . (a u + c) - h_f <= v), and the facet that attains it
        let mut data = self.create_data();
        let (n, m) = (self.n_joints(), self.n_cables());
        let q = path.row(&path.q, first);
        let q_s = path.row(&path.q_s, first);
        let mut detail = String::new();
        let mut zon = Zonotope::new(n, m).ok();
        if let (Some(zon), Ok(())) = (zon.as_mut(), self.evaluate(&mut data, q, &vec![0.0; n])) {
            if zon.update(&data.z, &limits.t_min, &limits.t_max).is_ok() {
                let a: Vec<f64> = (0..n).map(|r| (0..n).map(|k| data.mass[(r, k)] * q_s[k]).sum()).collect();
                let c: Vec<f64> = data.potential_gradient.as_slice().to_vec();
                let dot = |nu: &[f64], v: &[f64]| nu.iter().zip(v).map(|(p, q)| p * q).sum::<f64>();
                let minmax: Vec<Row> = (0..zon.len())
                    .map(|f| lp2::normalise([dot(zon.normal(f), &a), -1.0, zon.offset(f) - dot(zon.normal(f), &c)]))
                    .collect();
                if let Some([u, v]) = lp2::maximise([0.0, -1.0], &minmax, [-X_BIG, -X_BIG], [X_BIG, X_BIG]) {
                    let tau: Vec<f64> = (0..n).map(|r| a[r] * u + c[r]).collect();
                    let names: Vec<String> = self.cables.iter().map(|c| c.name.clone()).collect();
                    // the facets that attain the smallest largest violation (usually two)
                    let binding: Vec<String> = (0..zon.len())
                        .filter(|&f| dot(zon.normal(f), &tau) - zon.offset(f) >= v - 1e-9 * (1.0 + v.abs()))
                        .map(|f| zon.describe(f, &names))
                        .collect();
                    detail = format!(
                        "; at grid point {first} the generalised forces at rest miss the tension limits by {v:.4} N m at best, beyond {}",
                        binding.join(" and ")
                    );
                }
            }
        }
        Error::input(
            "path",
            format!(
                "infeasible: {empty}; the tensions cannot hold the robot on the path even at rest at grid points {} (s = {} first){detail}",
                runs.join(", "),
                path.s[first]
            ),
        )
    }
}

/// Why the passes stopped.
#[derive(Debug, PartialEq)]
pub(super) enum Failure {
    /// The controllable set of this grid point is empty (or its rest state inadmissible, at the end).
    Empty(usize),
    /// K_0 = [lo, hi] excludes rest.
    NotAtRest(f64, f64),
    /// The forward pass found no admissible u at this point and x (rounding).
    Left(usize, f64),
}

/// TOPP-RA's two passes on the stages' rows (a u + b x <= r each, normalised): x = s_dot^2 and
/// u = s_ddot at every grid point, from rest to rest.
pub(super) fn reachability(s: &[f64], rows: &[Row], stages: &[Stage]) -> std::result::Result<(Vec<f64>, Vec<f64>), Failure> {
    let np = s.len();
    let last = np - 1;
    // backward pass: the controllable sets K_i
    let mut k_lo = vec![0.0; np];
    let mut k_hi = vec![0.0; np];
    // K_N: rest, if some u holds the robot there
    if lp2::interval_at(&rows[stages[last].rows.clone()], 0.0, -X_BIG, X_BIG).is_none() {
        return Err(Failure::Empty(last));
    }
    let widest = stages.iter().map(|st| st.rows.len()).max().unwrap_or(0);
    let mut buf: Vec<Row> = Vec::with_capacity(2 + widest);
    for i in (0..last).rev() {
        let delta = s[i + 1] - s[i];
        let st = &stages[i];
        buf.clear();
        // x + 2 Delta u in [lo_{i+1}, hi_{i+1}] first: the rows that bind u most
        buf.push(lp2::normalise([2.0 * delta, 1.0, k_hi[i + 1]]));
        buf.push(lp2::normalise([-2.0 * delta, -1.0, -k_lo[i + 1]]));
        buf.extend_from_slice(&rows[st.rows.clone()]);
        // a box that cuts nothing: x in [0, x_max] and u from the two rows above
        let lower = [(k_lo[i + 1] - st.x_max) / (2.0 * delta), 0.0];
        let upper = [k_hi[i + 1] / (2.0 * delta), st.x_max];
        let hi = lp2::maximise([0.0, 1.0], &buf, lower, upper);
        let lo = lp2::maximise([0.0, -1.0], &buf, lower, upper);
        match (lo, hi) {
            (Some(lo), Some(hi)) => {
                k_lo[i] = lo[1].max(0.0);
                k_hi[i] = hi[1].max(k_lo[i]);
            }
            _ => return Err(Failure::Empty(i)),
        }
    }
    if k_lo[0] > 1e-9 * (1.0 + k_hi[0]) {
        return Err(Failure::NotAtRest(k_lo[0], k_hi[0]));
    }
    // forward pass: the greedy largest u
    let mut x = vec![0.0; np];
    let mut u = vec![0.0; np];
    for i in 0..last {
        let delta = s[i + 1] - s[i];
        // u such that x_i + 2 Delta u in K_{i+1}
        let (u_lo, u_hi) = ((k_lo[i + 1] - x[i]) / (2.0 * delta), (k_hi[i + 1] - x[i]) / (2.0 * delta));
        let Some((_, best)) = lp2::interval_at(&rows[stages[i].rows.clone()], x[i], u_lo, u_hi) else {
            return Err(Failure::Left(i, x[i]));
        };
        u[i] = best;
        x[i + 1] = (x[i] + 2.0 * delta * best).clamp(k_lo[i + 1], k_hi[i + 1]);
    }
    x[last] = 0.0;
    // the last point: the admissible u at rest nearest the last stage's
    let (lo, hi) = lp2::interval_at(&rows[stages[last].rows.clone()], 0.0, -X_BIG, X_BIG).unwrap_or((0.0, 0.0));
    u[last] = if last > 0 { u[last - 1].clamp(lo, hi) } else { 0.0_f64.clamp(lo, hi) };
    Ok((x, u))
}

/// An error of the model at a grid point, with the point named.
fn at_point(e: Error, i: usize, s: f64) -> Error {
    let reason = format!("at grid point {i} (s = {s}): {}", e.reason());
    match e {
        Error::Numerical { quantity, .. } => Error::Numerical { quantity, reason },
        other => Error::input(other.field().to_string(), reason),
    }
}

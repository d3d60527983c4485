//! Closed-loop linearisation: the plant (seed 001 Eq. 1, seed 000 Eq. 5) and
//! a controller of [`crate::control`] around an equilibrium, linearised by
//! central differences of the very functions that run in simulation
//! (`Controller::output` and `Controller::state_derivative`), with the
//! tension active set held (the cable at f_min stays at f_min for small
//! perturbations, seed 000 §III-B-1).
//!
//! State x = [alpha, alpha_dot, controller state]; dx/dt = A x for small deviations.

use nalgebra::DMatrix;

use crate::control::{Controller, Measurement, Reference};
use crate::error::{check_vector, Error, Result};
use crate::robot::Robot;

/// Jacobian (rows x len(x0)) of `f` at x0 by central differences, with steps eps (1 + |x_i|).
fn central_differences(
    x0: &[f64],
    rows: usize,
    eps: f64,
    mut f: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<DMatrix<f64>> {
    let size = x0.len();
    let mut a = DMatrix::zeros(rows, size);
    let (mut fp, mut fm) = (vec![0.0; rows], vec![0.0; rows]);
    let mut x = x0.to_vec();
    for i in 0..size {
        let h = eps * (1.0 + x0[i].abs());
        x[i] = x0[i] + h;
        f(&x, &mut fp)?;
        x[i] = x0[i] - h;
        f(&x, &mut fm)?;
        x[i] = x0[i];
        for k in 0..rows {
            a[(k, i)] = (fp[k] - fm[k]) / (2.0 * h);
        }
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(Error::numerical("linearisation", "non-finite matrix"));
    }
    Ok(a)
}

/// The state matrix A of the closed loop around (alpha0, alpha_dot = 0,
/// controller state `state0`), by central differences with steps `eps`
/// (scaled per state). `f_ext` is a constant force on the end effector,
/// applied to the plant and measured by the controller.
pub fn linearize(
    robot: &Robot,
    ctrl: &mut dyn Controller,
    alpha0: &[f64],
    state0: &[f64],
    r: &Reference,
    f_ext: Option<&[f64]>,
    eps: f64,
) -> Result<DMatrix<f64>> {
    let (mut cl, point, nx) = ClosedLoop::at(robot, ctrl, alpha0, state0, r, f_ext, Contact::Free, eps)?;
    let (x0, u0) = point.split_at(nx);
    let mut y = vec![0.0; cl.n_outputs()];
    let mut rate = vec![0.0; nx];
    let at_rest = cl.evaluate(x0, u0, &mut rate, &mut y).and_then(|_| check_at_rest(&rate));
    let a = at_rest.and_then(|_| central_differences(x0, nx, eps, |x, out| cl.evaluate(x, u0, out, &mut y)));
    cl.ctrl.set_state(state0)?;
    a
}

/// The linearisation point must be an equilibrium of the closed loop: the
/// state derivative there (joint accelerations, controller state rates) must vanish.
fn check_at_rest(rate: &[f64]) -> Result<()> {
    let worst = rate.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if worst <= 1e-3 {
        Ok(())
    } else {
        Err(Error::input(
            "equilibrium",
            format!(
                "the closed loop is not at rest at the linearisation point (a state rate of {worst:.3e}): give the \
                 equilibrium's external force, and a reference and controller state that hold it there"
            ),
        ))
    }
}

/// Largest real part of the eigenvalues of A; NaN when A is not finite or
/// the QR iteration fails (see [`max_real_excluding`]).
pub fn max_real_part(a: &DMatrix<f64>) -> f64 {
    max_real_excluding(a, 0)
}

/// Largest real part of the eigenvalues of A, leaving out the `skip`
/// eigenvalues closest to 0 (structural zero poles, e.g. cobot mode); NaN
/// when A is not finite or the QR iteration does not converge.
pub fn max_real_excluding(a: &DMatrix<f64>, skip: usize) -> f64 {
    let n = a.nrows();
    max_real_in_place(&mut a.clone(), skip, &mut vec![0.0; n], &mut vec![0.0; n], &[]).unwrap_or(f64::NAN)
}

/// [`max_real_excluding`] on caller buffers (`re`, `im` of length >= n), `a`
/// overwritten; `hints`: expected poles as double shifts (see
/// [`crate::linalg::eigenvalues_with_shifts`]), which save QR steps only.
pub(crate) fn max_real_in_place(a: &mut DMatrix<f64>, skip: usize, re: &mut [f64], im: &mut [f64], hints: &[(f64, f64)]) -> Result<f64> {
    let n = a.nrows();
    crate::linalg::eigenvalues_with_shifts(a, re, im, hints)?;
    if skip == 0 {
        return Ok(re[..n].iter().copied().fold(f64::NEG_INFINITY, f64::max));
    }
    // (modulus, real part), on the stack up to 64 poles
    let mut stack = [(0.0f64, 0.0f64); 64];
    let mut heap = Vec::new();
    let poles: &mut [(f64, f64)] = if n <= stack.len() {
        &mut stack[..n]
    } else {
        heap.resize(n, (0.0, 0.0));
        &mut heap
    };
    for (k, pole) in poles.iter_mut().enumerate() {
        *pole = (re[k].hypot(im[k]), re[k]);
    }
    poles.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
    Ok(poles[skip.min(n)..].iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max))
}

/// One control period of the sampled closed loop: the controller's discrete
/// `step` (its state integrated as in a real-time loop) and the plant
/// integrated by RK4 over the period with the tensions held (zero-order hold).
/// `u` = [q_d, q_d', q_d'', desired forces, f_ext deviation]; writes the next
/// state into `next` and the outputs at the start of the period into `y`.
#[allow(clippy::too_many_arguments)]
fn sampled_map(
    robot: &Robot,
    ws: &mut crate::Workspace,
    ctrl: &mut dyn Controller,
    x: &[f64],
    u: &[f64],
    (dim, n_force): (usize, usize),
    f_ext0: [f64; 3],
    (period, substeps): (f64, usize),
    next: &mut [f64],
    y: &mut [f64],
) -> Result<()> {
    let n = robot.n_joints();
    let (alpha, rest) = x.split_at(n);
    let (alpha_dot, z) = rest.split_at(n);
    let (q, rest) = u.split_at(dim);
    let (q_dot, rest) = rest.split_at(dim);
    let (q_ddot, rest) = rest.split_at(dim);
    let (force, df) = rest.split_at(n_force);
    let f_ext = [f_ext0[0] + df[0], f_ext0[1] + df[1], f_ext0[2]];
    let r = Reference { q, q_dot, q_ddot, force: if n_force > 0 { Some(force) } else { None } };
    ctrl.set_state(z)?;
    let m = Measurement { alpha, alpha_dot, f_ext: Some(&f_ext) };
    let tensions = ctrl.step(&m, &r, period)?.to_vec();
    robot.update(ws, alpha, alpha_dot)?;
    for row in 0..3 {
        y[row] = ws.ee[row];
        y[3 + row] = (0..n).map(|j| ws.jacobian[(row, j)] * alpha_dot[j]).sum::<f64>();
    }
    y[6..].copy_from_slice(&tensions);
    let (mut a, mut v) = (alpha.to_vec(), alpha_dot.to_vec());
    for _ in 0..substeps {
        crate::sim::rk4_plant_step(robot, ws, &mut a, &mut v, &tensions, period / substeps as f64, &|_, _| f_ext)?;
    }
    next[..n].copy_from_slice(&a);
    next[n..2 * n].copy_from_slice(&v);
    let z_next = ctrl.state();
    check_vector("controller state after a step", z_next, next.len() - 2 * n)?;
    next[2 * n..].copy_from_slice(z_next);
    Ok(())
}

/// The sampled closed loop over one control period (`period`, plant
/// integrated in `substeps` RK4 steps) as x_{k+1} = A x_k + B u_k,
/// y_k = C x_k + D u_k, by central differences of the controller's own
/// discrete step; stable when every eigenvalue of A lies inside the unit
/// circle. Signals as in [`linearize_state_space`] in free motion (the
/// inputs held over the period; the tensions are those applied over it).
#[allow(clippy::too_many_arguments)]
pub fn linearize_discrete_state_space(
    robot: &Robot,
    ctrl: &mut dyn Controller,
    alpha0: &[f64],
    state0: &[f64],
    r: &Reference,
    f_ext0: Option<&[f64]>,
    period: f64,
    substeps: usize,
    eps: f64,
) -> Result<StateSpace> {
    let n = robot.n_joints();
    check_vector("alpha0", alpha0, n)?;
    check_vector("controller state", state0, ctrl.n_state())?;
    if !(period > 0.0 && period.is_finite()) || substeps == 0 || !(eps > 0.0 && eps.is_finite()) {
        return Err(Error::input("period / substeps / eps", "must be > 0"));
    }
    ctrl.check_linearizable()?;
    let dim = r.q.len();
    check_vector("reference q_dot", r.q_dot, dim)?;
    check_vector("reference q_ddot", r.q_ddot, dim)?;
    let force0 = r.force.unwrap_or(&[]);
    let f_ext0 = crate::statics::wrench(f_ext0)?;
    let (nx, nu, ny) = (2 * n + state0.len(), 3 * dim + force0.len() + 2, 6 + robot.n_cables());
    let mut point = vec![0.0; nx + nu];
    point[..n].copy_from_slice(alpha0);
    point[2 * n..nx].copy_from_slice(state0);
    put_reference(&mut point[nx..], r, force0);
    let mut ws = robot.workspace();
    let (mut next0, mut y0) = (vec![0.0; nx], vec![0.0; ny]);
    let at_rest = sampled_map(robot, &mut ws, ctrl, &point[..nx], &point[nx..], (dim, force0.len()), f_ext0, (period, substeps), &mut next0, &mut y0)
        .and_then(|_| {
            let rate: Vec<f64> = next0.iter().zip(&point[..nx]).map(|(a, b)| (a - b) / period).collect();
            check_at_rest(&rate)
        });
    let jac = at_rest.and_then(|_| {
        central_differences(&point, nx + ny, eps, |p, out| {
            let (x, u) = p.split_at(nx);
            let (next, y) = out.split_at_mut(nx);
            sampled_map(robot, &mut ws, ctrl, x, u, (dim, force0.len()), f_ext0, (period, substeps), next, y)
        })
    });
    ctrl.set_state(state0)?;
    Ok(StateSpace::from_jacobian(&jac?, nx, signal_names(robot, Contact::Free, n, state0.len(), dim, force0.len())))
}

/// The transition matrix A of [`linearize_discrete_state_space`] with the
/// reference held and the equilibrium force `f_ext`.
#[allow(clippy::too_many_arguments)]
pub fn linearize_discrete(
    robot: &Robot,
    ctrl: &mut dyn Controller,
    alpha0: &[f64],
    state0: &[f64],
    r: &Reference,
    f_ext: Option<&[f64]>,
    period: f64,
    substeps: usize,
    eps: f64,
) -> Result<DMatrix<f64>> {
    Ok(linearize_discrete_state_space(robot, ctrl, alpha0, state0, r, f_ext, period, substeps, eps)?.a)
}

/// Largest modulus of the eigenvalues of a transition matrix.
/// NaN when A is not finite or the QR iteration does not converge.
pub fn max_modulus(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    match crate::linalg::eigenvalues_in_place(&mut a.clone(), &mut re, &mut im) {
        Ok(()) => re.iter().zip(&im).map(|(x, y)| x.hypot(*y)).fold(0.0, f64::max),
        Err(_) => f64::NAN,
    }
}

/// Where the end effector is during a linearisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// Free motion. The external force on the end effector is an input, applied
    /// to the plant and measured by the controller (the cobot setting: the
    /// user's hand, seed 000 §IV-B-2).
    Free,
    /// A rigid wall holding end-effector coordinate `axis` (0 = x, 1 = y) at
    /// its value at the equilibrium: a holonomic constraint. The contact force
    /// is a Lagrange multiplier, measured by the controller; the algebraic loop
    /// between it and the tensions is solved at every evaluation, and the model
    /// lives on the constraint manifold (n - 1 joint coordinates), so the
    /// constraint adds no spurious zero poles (seed 000 §III-C, §IV-B-1).
    Wall { axis: usize },
}

/// A linear state-space model dx/dt = A x + B u, y = C x + D u (deviations
/// around an equilibrium), with named states, inputs and outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
}

/// The closed loop as a nonlinear system (x, u) -> (dx/dt, y), evaluated
/// with the controller's own `output` and `state_derivative`.
struct ClosedLoop<'a> {
    robot: &'a Robot,
    ws: crate::Workspace,
    ctrl: &'a mut dyn Controller,
    contact: Contact,
    alpha0: Vec<f64>,
    /// Wall: orthonormal basis of the tangent space {J_axis d_alpha = 0} at alpha0 (n x (n-1)).
    tangent: DMatrix<f64>,
    /// Wall: the constrained coordinate's value.
    wall_value: f64,
    /// The equilibrium's wrench on the end effector [f_x, f_y, m_z].
    f_ext0: [f64; 3],
    dim: usize,
    n_force: usize,
    // buffers
    alpha: Vec<f64>,
    alpha_dot: Vec<f64>,
    acc: Vec<f64>,
    tensions: Vec<f64>,
    dz: Vec<f64>,
}

impl ClosedLoop<'_> {
    fn n_config(&self) -> usize {
        self.tangent.ncols()
    }

    fn n_inputs(&self) -> usize {
        3 * self.dim + self.n_force + if self.contact == Contact::Free { 2 } else { 0 }
    }

    fn n_outputs(&self) -> usize {
        6 + self.robot.n_cables() + if self.contact == Contact::Free { 0 } else { 1 }
    }

    /// Moves alpha back onto the wall: alpha += J_axis^T mu (Newton on the constrained coordinate).
    fn project_on_wall(&mut self, axis: usize) -> Result<()> {
        let n = self.robot.n_joints();
        let zero = vec![0.0; n];
        for _ in 0..30 {
            self.robot.update(&mut self.ws, &self.alpha, &zero)?;
            let residual = self.ws.ee[axis] - self.wall_value;
            if residual.abs() <= 1e-14 * (1.0 + self.wall_value.abs()) {
                return Ok(());
            }
            let norm2: f64 = (0..n).map(|j| self.ws.jacobian[(axis, j)].powi(2)).sum();
            for j in 0..n {
                self.alpha[j] -= residual * self.ws.jacobian[(axis, j)] / norm2;
            }
        }
        Err(Error::numerical("wall constraint", "the end effector could not be moved back onto the wall"))
    }

    /// Tensions, accelerations and the constraint acceleration for a contact force lambda.
    fn accelerations(&mut self, z: &[f64], u: &[f64], lambda: f64) -> Result<f64> {
        let dim = self.dim;
        let (q, rest) = u.split_at(dim);
        let (q_dot, rest) = rest.split_at(dim);
        let (q_ddot, rest) = rest.split_at(dim);
        let (force, rest) = rest.split_at(self.n_force);
        let mut f_ext = self.f_ext0;
        match self.contact {
            Contact::Free => {
                f_ext[0] += rest[0];
                f_ext[1] += rest[1];
            }
            Contact::Wall { axis } => f_ext[axis] = lambda,
        }
        let r = Reference { q, q_dot, q_ddot, force: if self.n_force > 0 { Some(force) } else { None } };
        self.ctrl.set_state(z)?;
        let m = Measurement { alpha: &self.alpha, alpha_dot: &self.alpha_dot, f_ext: Some(&f_ext) };
        self.tensions.copy_from_slice(self.ctrl.output(&m, &r)?);
        self.ctrl.state_derivative(&m, &r, &mut self.dz)?;
        self.robot.update(&mut self.ws, &self.alpha, &self.alpha_dot)?;
        self.robot.forward_dynamics_in(&mut self.ws, &self.tensions, Some(&f_ext), &mut self.acc)?;
        Ok(match self.contact {
            Contact::Free => 0.0,
            // acceleration of the constrained coordinate: J_axis alpha_ddot + (Jdot alpha_dot)_axis
            Contact::Wall { axis } => {
                (0..self.acc.len()).map(|j| self.ws.jacobian[(axis, j)] * self.acc[j]).sum::<f64>()
                    + self.ws.jacobian_dot_alpha_dot[axis]
            }
        })
    }

    /// x = [configuration (alpha, or tangent coordinates on the wall), its rate, controller state].
    fn evaluate(&mut self, x: &[f64], u: &[f64], xdot: &mut [f64], y: &mut [f64]) -> Result<()> {
        let k = self.n_config();
        let (xi, rest) = x.split_at(k);
        let (xi_dot, z) = rest.split_at(k);
        // configuration and velocity from the chart alpha = alpha0 + N xi (+ wall correction)
        for i in 0..self.alpha.len() {
            self.alpha[i] = self.alpha0[i] + (0..k).map(|j| self.tangent[(i, j)] * xi[j]).sum::<f64>();
            self.alpha_dot[i] = (0..k).map(|j| self.tangent[(i, j)] * xi_dot[j]).sum::<f64>();
        }
        let mut lambda = 0.0;
        if let Contact::Wall { axis } = self.contact {
            self.project_on_wall(axis)?;
            // the contact force enters the tensions through the measurement: solve the
            // constraint acceleration = 0 for it (affine with the active set held; secant steps)
            let mut l0 = self.f_ext0[axis];
            let mut g0 = self.accelerations(z, u, l0)?;
            let mut l1 = l0 + 1.0;
            let mut converged = false;
            for _ in 0..20 {
                let g1 = self.accelerations(z, u, l1)?;
                if g1.abs() < 1e-13 * (1.0 + g0.abs()) {
                    converged = true;
                    break;
                }
                let slope = (g1 - g0) / (l1 - l0);
                if slope == 0.0 || !slope.is_finite() {
                    break;
                }
                (l0, g0) = (l1, g1);
                l1 -= g1 / slope;
            }
            if !converged {
                return Err(Error::numerical("wall contact force", "the algebraic loop between contact force and tensions has no solution"));
            }
            lambda = l1;
        } else {
            self.accelerations(z, u, 0.0)?;
        }
        xdot[..k].copy_from_slice(xi_dot);
        for j in 0..k {
            xdot[k + j] = (0..self.acc.len()).map(|i| self.tangent[(i, j)] * self.acc[i]).sum::<f64>();
        }
        xdot[2 * k..].copy_from_slice(&self.dz);
        // outputs: pose, pose rate J alpha_dot, tensions, contact force
        for row in 0..3 {
            y[row] = self.ws.ee[row];
            y[3 + row] = (0..self.alpha.len()).map(|j| self.ws.jacobian[(row, j)] * self.alpha_dot[j]).sum::<f64>();
        }
        let nc = self.tensions.len();
        y[6..6 + nc].copy_from_slice(&self.tensions);
        if self.contact != Contact::Free {
            y[6 + nc] = lambda;
        }
        Ok(())
    }
}

impl<'a> ClosedLoop<'a> {
    /// The closed loop around (alpha0, alpha_dot = 0, controller state `state0`,
    /// reference `r`, the equilibrium's wrench `f_ext0`) in the setting `contact`,
    /// checked; with the operating point [x0, u0] and the size of x.
    #[allow(clippy::too_many_arguments)]
    fn at(
        robot: &'a Robot,
        ctrl: &'a mut dyn Controller,
        alpha0: &[f64],
        state0: &[f64],
        r: &Reference,
        f_ext0: Option<&[f64]>,
        contact: Contact,
        eps: f64,
    ) -> Result<(Self, Vec<f64>, usize)> {
        let n = robot.n_joints();
        check_vector("alpha0", alpha0, n)?;
        check_vector("controller state", state0, ctrl.n_state())?;
        if !(eps > 0.0 && eps.is_finite()) {
            return Err(Error::input("eps", format!("must be > 0, got {eps}")));
        }
        ctrl.check_linearizable()?;
        let dim = r.q.len();
        check_vector("reference q_dot", r.q_dot, dim)?;
        check_vector("reference q_ddot", r.q_ddot, dim)?;
        let force0 = r.force.unwrap_or(&[]);
        check_vector("reference force", force0, force0.len())?;
        let f_ext0 = crate::statics::wrench(f_ext0)?;
        let mut ws = robot.workspace();
        robot.update(&mut ws, alpha0, &vec![0.0; n])?;
        let (tangent, wall_value) = match contact {
            Contact::Free => (DMatrix::identity(n, n), 0.0),
            Contact::Wall { axis } => {
                if axis > 1 {
                    return Err(Error::input("contact axis", format!("must be 0 (x) or 1 (y), got {axis}")));
                }
                let row: Vec<f64> = (0..n).map(|j| ws.jacobian[(axis, j)]).collect();
                (null_space_of_row(&row)?, ws.ee[axis])
            }
        };
        let cl = ClosedLoop {
            robot,
            ws,
            ctrl,
            contact,
            alpha0: alpha0.to_vec(),
            tangent,
            wall_value,
            f_ext0,
            dim,
            n_force: force0.len(),
            alpha: vec![0.0; n],
            alpha_dot: vec![0.0; n],
            acc: vec![0.0; n],
            tensions: vec![0.0; robot.n_cables()],
            dz: vec![0.0; state0.len()],
        };
        let k = cl.n_config();
        let (nx, nu) = (2 * k + state0.len(), cl.n_inputs());
        let mut point = vec![0.0; nx + nu];
        point[2 * k..nx].copy_from_slice(state0);
        put_reference(&mut point[nx..], r, force0);
        Ok((cl, point, nx))
    }
}

/// Orthonormal basis of the null space of the row vector `row` (n x (n-1)),
/// from the Householder reflection that maps `row` onto the first axis.
fn null_space_of_row(row: &[f64]) -> Result<DMatrix<f64>> {
    let n = row.len();
    let norm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(norm > 1e-12) {
        return Err(Error::numerical("wall constraint", "the end effector cannot move along the wall normal (singular Jacobian row)"));
    }
    let mut v: Vec<f64> = row.iter().map(|x| x / norm).collect();
    v[0] += if v[0] >= 0.0 { 1.0 } else { -1.0 };
    let vv: f64 = v.iter().map(|x| x * x).sum();
    // H = I - 2 v v^T / v^T v; its columns 1.. span the complement of `row`
    Ok(DMatrix::from_fn(n, n - 1, |i, j| f64::from(i == j + 1) - 2.0 * v[i] * v[j + 1] / vv))
}

/// The closed loop of `ctrl` on `robot` linearised around an equilibrium at
/// `alpha0` (zero velocity) with controller state `state0`, reference `r`
/// (held) and the equilibrium's force on the end effector `f_ext0`, by central
/// differences (steps `eps`) of the controller's own functions.
///
/// States: the joint angles and rates (on a wall: n - 1 tangent coordinates
/// xi, alpha = alpha0 + N xi projected onto the wall), then the controller
/// state. Inputs: the reference q_d, q_d', q_d'' (one per controlled
/// coordinate), the desired forces (PHFMC), and in free motion the force on
/// the end effector [f_x, f_y]. Outputs: x, y, gamma, their rates, the
/// tensions, and on a wall the contact force along the wall normal.
#[allow(clippy::too_many_arguments)]
pub fn linearize_state_space(
    robot: &Robot,
    ctrl: &mut dyn Controller,
    alpha0: &[f64],
    state0: &[f64],
    r: &Reference,
    f_ext0: Option<&[f64]>,
    contact: Contact,
    eps: f64,
) -> Result<StateSpace> {
    let (mut cl, point, nx) = ClosedLoop::at(robot, ctrl, alpha0, state0, r, f_ext0, contact, eps)?;
    let ny = cl.n_outputs();
    let (mut rate, mut y0) = (vec![0.0; nx], vec![0.0; ny]);
    let at_rest = cl.evaluate(&point[..nx], &point[nx..], &mut rate, &mut y0).and_then(|_| check_at_rest(&rate));
    let jac = at_rest.and_then(|_| {
        central_differences(&point, nx + ny, eps, |p, out| {
            let (x, u) = p.split_at(nx);
            let (xdot, y) = out.split_at_mut(nx);
            cl.evaluate(x, u, xdot, y)
        })
    });
    cl.ctrl.set_state(state0)?;
    Ok(StateSpace::from_jacobian(&jac?, nx, signal_names(robot, contact, cl.n_config(), state0.len(), cl.dim, cl.n_force)))
}

/// The closed-form state matrix ([`linearize_task_law`]) of a task-space CTC
/// or PCTC controller at a model equilibrium (alpha0, tensions0) without
/// external force. The controller runs there first: it must return the
/// equilibrium tensions, and the cable it holds at f_min sets the active set.
pub fn linearize_task_controller(robot: &Robot, ctrl: &mut dyn Controller, alpha0: &[f64], tensions0: &[f64]) -> Result<DMatrix<f64>> {
    let (law, outputs, gains) = match ctrl.task_law() {
        Some((law, outputs, gains)) => (law, outputs, gains.clone()),
        None => return Err(Error::input("controller", "the closed-form linearisation exists for task-space CTC and PCTC only")),
    };
    check_vector("tensions0", tensions0, robot.n_cables())?;
    let ee = robot.end_effector(alpha0)?;
    let q: Vec<f64> = outputs.rows().iter().map(|&r| ee[r]).collect();
    let (zeros, still, state) = (vec![0.0; q.len()], vec![0.0; robot.n_joints()], vec![0.0; ctrl.n_state()]);
    let cable = controller_tensions_at_rest(ctrl, alpha0, tensions0, &q, &zeros, &state, &still)?;
    linearize_task_law(robot, law, outputs, &gains, alpha0, tensions0, cable)
}

/// Runs `ctrl` at rest at alpha0 (zero velocity, controller state `state`, all
/// zeros, reference q held): it must return `tensions0`; the cable it holds at
/// f_min, which sets the active set. Its tension distribution can fail where a
/// model equilibrium exists (a null vector of mixed signs): no stability result there.
#[allow(clippy::too_many_arguments)]
pub(crate) fn controller_tensions_at_rest(
    ctrl: &mut dyn Controller,
    alpha0: &[f64],
    tensions0: &[f64],
    q: &[f64],
    zeros: &[f64],
    state: &[f64],
    still: &[f64],
) -> Result<usize> {
    let r = Reference { q, q_dot: zeros, q_ddot: zeros, force: None };
    ctrl.set_state(state)?;
    let f = ctrl.output(&Measurement { alpha: alpha0, alpha_dot: still, f_ext: None }, &r)?;
    let scale = 1.0 + tensions0.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    if f.iter().zip(tensions0).any(|(a, b)| (a - b).abs() > 1e-6 * scale) {
        return Err(Error::input(
            "equilibrium",
            "the controller does not return the equilibrium tensions there (not a model equilibrium without external force?)",
        ));
    }
    ctrl.diagnostics().min_cable.ok_or_else(|| Error::numerical("linearisation", "no cable at f_min"))
}

/// The state matrix of task-space CTC or PCTC with a PID (gains `gains`) at a
/// model equilibrium (alpha0, tensions0, cable `min_cable` at f_min, no
/// external force), in closed form: a second implementation, independent of
/// the controller code, which the tests check against [`linearize`], and
/// which the stability maps use for speed.
///
/// At an equilibrium, w = 0, alpha_dot = 0 and Z f0 = d(alpha0), so the
/// derivatives of P, J^+, J M^-1 multiply zero: the linearised laws are
/// P (Z df - K da - D da' - M J^+ dw) = 0 for PCTC (seed 001 Eqs. 33-36) and
/// J M^-1 (Z df - K da - D da') = dw for CTC (Eqs. 20-25), with df = 0 on the
/// cable held at f_min, K the stiffness at constant tension (seed 001 Eq. 12)
/// and D the viscous friction. The state is [alpha, alpha_dot, PID integral].
pub fn linearize_task_law(
    robot: &Robot,
    law: crate::control::TaskLaw,
    outputs: crate::workspace::Outputs,
    gains: &crate::control::Gains,
    alpha0: &[f64],
    tensions0: &[f64],
    min_cable: usize,
) -> Result<DMatrix<f64>> {
    let mut lin = TaskLawLinearizer::new(robot, law, outputs, gains)?;
    lin.compute(robot, &mut robot.workspace(), alpha0, tensions0, min_cable)?;
    Ok(lin.a)
}

/// The buffers of [`linearize_task_law`], so that a stability map allocates
/// nothing per point: `compute` leaves the state matrix in `a`, and
/// `max_real_part` gives its largest real pole.
pub(crate) struct TaskLawLinearizer {
    law: crate::control::TaskLaw,
    rows: Vec<usize>,
    gains: crate::control::Gains,
    /// a zero joint velocity, and the viscous friction coefficients
    zeros: Vec<f64>,
    friction: Vec<f64>,
    subspace: crate::linalg::DominantSubspace,
    /// stiffness K, L D L^T factor of M, H = G X - I, an n x n product
    k: DMatrix<f64>,
    mass_factor: DMatrix<f64>,
    h: DMatrix<f64>,
    /// J_q (m x n), X (m x n: P or J M^-1), J J^T (m x m), W (m x m: P M J^+ or I)
    j: DMatrix<f64>,
    x: DMatrix<f64>,
    jjt: DMatrix<f64>,
    w_map: DMatrix<f64>,
    /// J^+ and M J^+ (n x m), G = Z S^-1 E and G W (n x m)
    j_pinv: DMatrix<f64>,
    m_j_pinv: DMatrix<f64>,
    g: DMatrix<f64>,
    gw: DMatrix<f64>,
    /// S (nc x nc) and S^-1 E (nc x m)
    s: DMatrix<f64>,
    s_inv_e: DMatrix<f64>,
    column: Vec<f64>,
    /// the state matrix (2n + m square)
    a: DMatrix<f64>,
    /// the deflation of the designed poles, where the law and gains allow it
    deflation: Option<Deflation>,
}

/// The designed poles of a task-space PID, the roots of s^3 + kd s^2 + kp s + ki
/// per coordinate (a triple pole at -omega for [`crate::control::Gains::from_omega`]),
/// paired as double shifts (sum, product) for the QR iteration: CTC places
/// them exactly, PCTC some of them, and as a defective cluster they cost the
/// usual shifts many steps.
pub(crate) fn designed_shifts(gains: &crate::control::Gains) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for r in 0..gains.kp.len() {
        let Some(roots) = pid_roots(gains.kp[r], gains.kd[r], gains.ki[r]) else {
            continue; // no hint for absurd gains (hints only save QR steps)
        };
        if roots[1].1 != 0.0 {
            // a real root and a complex pair
            let (re, im) = roots[1];
            out.push((2.0 * re, re * re + im * im));
            out.push((2.0 * roots[0].0, roots[0].0 * roots[0].0));
        } else {
            out.push((roots[0].0 + roots[1].0, roots[0].0 * roots[1].0));
            out.push((2.0 * roots[2].0, roots[2].0 * roots[2].0));
        }
    }
    out
}

/// The roots (re, im) of s^3 + kd s^2 + kp s + ki by Cardano's formula: s =
/// u - kd / 3, u^3 + p u + q = 0, which keeps the triple root of (s + omega)^3
/// exact (p = q = 0) where an eigensolver would split it by eps^(1/3). With a
/// complex pair, it is roots 1 and 2. None for non-finite intermediate values.
fn pid_roots(kp: f64, kd: f64, ki: f64) -> Option<[(f64, f64); 3]> {
    let shift = kd / 3.0;
    let p = kp - kd * shift;
    let q = 2.0 * shift * shift * shift - kp * shift + ki;
    let disc = (q / 2.0).powi(2) + (p / 3.0).powi(3);
    if !(p.is_finite() && q.is_finite() && disc.is_finite()) {
        return None;
    }
    if disc > 0.0 {
        // one real root a + b and the pair -(a + b) / 2 +- i sqrt(3) / 2 (a - b)
        let (a, b) = ((-q / 2.0 + disc.sqrt()).cbrt(), (-q / 2.0 - disc.sqrt()).cbrt());
        let (pair_re, pair_im) = (-(a + b) / 2.0 - shift, 3f64.sqrt() / 2.0 * (a - b));
        Some([(a + b - shift, 0.0), (pair_re, pair_im), (pair_re, -pair_im)])
    } else if p == 0.0 {
        Some([(-shift, 0.0); 3]) // a triple root
    } else {
        // three real roots (trigonometric form)
        let m = 2.0 * (-p / 3.0).sqrt();
        let theta = ((3.0 * q / (p * m)).clamp(-1.0, 1.0)).acos() / 3.0;
        Some([0.0, 1.0, 2.0].map(|k: f64| (m * (theta - 2.0 * std::f64::consts::PI * k / 3.0).cos() - shift, 0.0)))
    }
}

/// Buffers of [`TaskLawLinearizer::max_real_part`]'s deflation of the designed poles.
///
/// Task-space CTC makes q'' = w exactly, so with the PID the rows C =
/// blockdiag(L J, L J, L) of the closed loop (L = I) obey C A = A_d C, A_d the
/// designed task dynamics [[0, I, 0], [-Kp, -Kd, Ki], [-I, 0, 0]]: the
/// eigenvalues of A are the designed poles (the PID cubics' roots) and those of
/// A on ker C, V^T A V with V an orthonormal basis of ker C (seed 001 Eqs.
/// 21-25: the transmission zeros). PCTC satisfies P M (alpha'' - J^+ w) = 0
/// only, so alpha'' - J^+ w lies along M^-1 U, U the complement of P's rows:
/// the combinations L q with L J M^-1 U = 0 (2m - n of them when positive)
/// follow the designed dynamics when the gains are the same for every
/// coordinate. The identity is checked at every point (to rounding), else the
/// whole matrix goes to the QR iteration.
struct Deflation {
    /// number of deflated combinations
    k: usize,
    l: DMatrix<f64>,
    lj: DMatrix<f64>,
    /// PCTC: U (n x (n - m)), J M^-1 U (m x (n - m)) and its transpose
    u: DMatrix<f64>,
    jmu_t: DMatrix<f64>,
    lt: DMatrix<f64>,
    /// L Kp L^T, L Kd L^T, L Ki L^T
    kp: DMatrix<f64>,
    kd: DMatrix<f64>,
    ki: DMatrix<f64>,
    /// ker(L J) in R^n, ker(L) in R^m, and the scratch of their bases
    ker_lj: DMatrix<f64>,
    ker_l: DMatrix<f64>,
    work_n_m: DMatrix<f64>,
    work_m: DMatrix<f64>,
    work_n_k: DMatrix<f64>,
    work_m_k: DMatrix<f64>,
    column: Vec<f64>,
    /// V^T A V
    b: DMatrix<f64>,
    /// the largest real part of the designed poles
    designed_max_real: f64,
}

impl Deflation {
    fn new(law: crate::control::TaskLaw, n: usize, m: usize, gains: &crate::control::Gains) -> Option<Self> {
        let uniform = |v: &[f64]| v.iter().all(|x| *x == v[0]);
        let k = match law {
            crate::control::TaskLaw::Ctc => m,
            crate::control::TaskLaw::Pctc if 2 * m > n && uniform(&gains.kp) && uniform(&gains.kd) && uniform(&gains.ki) => 2 * m - n,
            crate::control::TaskLaw::Pctc => return None,
        };
        let mut designed_max_real = f64::NEG_INFINITY;
        for r in 0..m {
            designed_max_real = pid_roots(gains.kp[r], gains.kd[r], gains.ki[r])?.iter().map(|z| z.0).fold(designed_max_real, f64::max);
        }
        let size = 2 * n + m;
        let r = size - 3 * k;
        let u_cols = n.saturating_sub(m);
        Some(Deflation {
            k,
            l: DMatrix::zeros(k, m),
            lj: DMatrix::zeros(k, n),
            u: DMatrix::zeros(n, u_cols),
            jmu_t: DMatrix::zeros(u_cols, m),
            lt: DMatrix::zeros(m, k),
            kp: DMatrix::zeros(k, k),
            kd: DMatrix::zeros(k, k),
            ki: DMatrix::zeros(k, k),
            ker_lj: DMatrix::zeros(n, n - k),
            ker_l: DMatrix::zeros(m, m - k),
            work_n_m: DMatrix::zeros(n, m),
            work_m: DMatrix::zeros(m, u_cols),
            work_n_k: DMatrix::zeros(n, k),
            work_m_k: DMatrix::zeros(m, k),
            column: vec![0.0; n],
            b: DMatrix::zeros(r, r),
            designed_max_real,
        })
    }

    /// The largest real part of the poles of `a` by deflating the designed
    /// ones; None where the identity C A = A_d C does not hold (to rounding).
    #[allow(clippy::too_many_arguments)]
    fn max_real(
        &mut self,
        law: crate::control::TaskLaw,
        gains: &crate::control::Gains,
        a: &DMatrix<f64>,
        j: &DMatrix<f64>,
        p: &DMatrix<f64>,
        mass_factor: &DMatrix<f64>,
        re: &mut [f64],
        im: &mut [f64],
    ) -> Result<Option<f64>> {
        let (m, n) = j.shape();
        let (k, size) = (self.k, 2 * n + m);
        match law {
            crate::control::TaskLaw::Ctc => self.l.fill_with_identity(),
            crate::control::TaskLaw::Pctc => {
                // U: the complement of P's rows; L: the combinations with L J M^-1 U = 0
                if !crate::linalg::complement_basis(p, &mut self.u, &mut self.work_n_m) {
                    return Ok(None);
                }
                for c in 0..n - m {
                    self.column.copy_from_slice(self.u.column(c).as_slice());
                    crate::linalg::ldlt_solve(mass_factor, &mut self.column);
                    for r in 0..m {
                        self.jmu_t[(c, r)] = (0..n).map(|i| j[(r, i)] * self.column[i]).sum();
                    }
                }
                if !crate::linalg::complement_basis(&self.jmu_t, &mut self.lt, &mut self.work_m) {
                    return Ok(None);
                }
                self.l.tr_copy_from(&self.lt);
            }
        }
        self.lj.gemm(1.0, &self.l, j, 0.0);
        for r in 0..k {
            for c in 0..k {
                let project = |g: &[f64]| (0..m).map(|q| self.l[(r, q)] * g[q] * self.l[(c, q)]).sum::<f64>();
                self.kp[(r, c)] = project(&gains.kp);
                self.kd[(r, c)] = project(&gains.kd);
                self.ki[(r, c)] = project(&gains.ki);
            }
        }
        // C A - A_d C, C = blockdiag(L J, L J, L), A_d = [[0, I, 0], [-Kp, -Kd, Ki], [-I, 0, 0]]. With
        // A's first and last block rows [0, I, 0] and [-J, 0, 0] (as `compute` writes them), the
        // first and last block rows of the identity hold exactly: only L J [Aa, Ar, Ai] is checked.
        let tolerance = 1e-11 * (1.0 + a.amax()) * (1.0 + self.lj.amax());
        for col in 0..size {
            for r in 0..k {
                let ca: f64 = (0..n).map(|i| self.lj[(r, i)] * a[(n + i, col)]).sum();
                let ad: f64 = (0..k)
                    .map(|s| match col {
                        c if c < n => -self.kp[(r, s)] * self.lj[(s, c)],
                        c if c < 2 * n => -self.kd[(r, s)] * self.lj[(s, c - n)],
                        c => self.ki[(r, s)] * self.l[(s, c - 2 * n)],
                    })
                    .sum();
                if !((ca - ad).abs() <= tolerance) {
                    return Ok(None);
                }
            }
        }
        // A on ker C: V = blockdiag(N, N, N2), N = ker(L J), N2 = ker(L), and V^T A V =
        // [[0, I, 0], [N^T Aa N, N^T Ar N, N^T Ai N2], [-N2^T J N, 0, 0]]
        if !crate::linalg::complement_basis(&self.lj, &mut self.ker_lj, &mut self.work_n_k)
            || !crate::linalg::complement_basis(&self.l, &mut self.ker_l, &mut self.work_m_k)
        {
            return Ok(None);
        }
        let r = size - 3 * k;
        if r == 0 {
            return Ok(Some(self.designed_max_real));
        }
        let (p, p2) = (n - k, m - k);
        let (nn, n2) = (&self.ker_lj, &self.ker_l);
        // B[row, col] = sum over a, b of left[a, row] A[a0 + a, b0 + b] right[b, col]
        let project = |left: &DMatrix<f64>, row: usize, a0: usize, b0: usize, right: &DMatrix<f64>, col: usize| -> f64 {
            let mut sum = 0.0;
            for a_i in 0..left.nrows() {
                let inner: f64 = (0..right.nrows()).map(|b_i| a[(a0 + a_i, b0 + b_i)] * right[(b_i, col)]).sum();
                sum += left[(a_i, row)] * inner;
            }
            sum
        };
        self.b.fill(0.0);
        for i in 0..p {
            self.b[(i, p + i)] = 1.0;
            for c in 0..p {
                self.b[(p + i, c)] = project(nn, i, n, 0, nn, c);
                self.b[(p + i, p + c)] = project(nn, i, n, n, nn, c);
            }
            for c in 0..p2 {
                self.b[(p + i, 2 * p + c)] = project(nn, i, n, 2 * n, n2, c);
            }
        }
        for i in 0..p2 {
            for c in 0..p {
                self.b[(2 * p + i, c)] = project(n2, i, 2 * n, 0, nn, c);
            }
        }
        crate::linalg::eigenvalues_in_place(&mut self.b, re, im)?;
        Ok(Some(re[..r].iter().copied().fold(self.designed_max_real, f64::max)))
    }
}

impl TaskLawLinearizer {
    pub(crate) fn new(
        robot: &Robot,
        law: crate::control::TaskLaw,
        outputs: crate::workspace::Outputs,
        gains: &crate::control::Gains,
    ) -> Result<Self> {
        let (n, nc, m) = (robot.n_joints(), robot.n_cables(), outputs.len());
        if m + 1 != nc {
            return Err(Error::input("outputs", format!("need n_cables - 1 = {} outputs, got {m}", nc - 1)));
        }
        for (name, v) in [("kp", &gains.kp), ("kd", &gains.kd), ("ki", &gains.ki)] {
            check_vector(&format!("gains.{name}"), v, m)?;
        }
        let size = 2 * n + m;
        Ok(TaskLawLinearizer {
            law,
            rows: outputs.rows().to_vec(),
            gains: gains.clone(),
            zeros: vec![0.0; n],
            friction: vec![0.0; n],
            subspace: crate::linalg::DominantSubspace::new(n, nc),
            k: DMatrix::zeros(n, n),
            mass_factor: DMatrix::zeros(n, n),
            h: DMatrix::zeros(n, n),
            j: DMatrix::zeros(m, n),
            x: DMatrix::zeros(m, n),
            jjt: DMatrix::zeros(m, m),
            w_map: DMatrix::zeros(m, m),
            j_pinv: DMatrix::zeros(n, m),
            m_j_pinv: DMatrix::zeros(n, m),
            g: DMatrix::zeros(n, m),
            gw: DMatrix::zeros(n, m),
            s: DMatrix::zeros(nc, nc),
            s_inv_e: DMatrix::zeros(nc, m),
            column: vec![0.0; n.max(nc)],
            a: DMatrix::zeros(size, size),
            deflation: Deflation::new(law, n, m, gains),
        })
    }

    /// The largest real part of the poles of the last `compute`: the designed
    /// poles deflated where [`Deflation`] applies (`self.a` kept), else the QR
    /// iteration on `self.a` (overwritten) with them as first shifts (`hints`).
    pub(crate) fn max_real_part(&mut self, re: &mut [f64], im: &mut [f64], hints: &[(f64, f64)]) -> Result<f64> {
        if let Some(d) = self.deflation.as_mut() {
            if let Some(v) = d.max_real(self.law, &self.gains, &self.a, &self.j, &self.x, &self.mass_factor, re, im)? {
                return Ok(v);
            }
        }
        max_real_in_place(&mut self.a, 0, re, im, hints)
    }

    /// The state matrix at (alpha0, tensions0, cable `min_cable` at f_min) into
    /// `self.a`, from the model evaluation in `ws`: kept when it is already at
    /// alpha0 (M, Z and J do not depend on the velocity), made otherwise.
    pub(crate) fn compute(&mut self, robot: &Robot, ws: &mut crate::Workspace, alpha0: &[f64], tensions0: &[f64], min_cable: usize) -> Result<()> {
        let (n, nc, m) = (robot.n_joints(), robot.n_cables(), self.rows.len());
        check_vector("tensions0", tensions0, nc)?;
        if min_cable >= nc {
            return Err(Error::input("min_cable", format!("must be a cable index < {nc}, got {min_cable}")));
        }
        robot.stiffness_into(&mut self.k, alpha0, tensions0, &[0.0; 3])?;
        if !ws.holds_configuration(alpha0) {
            robot.update_for_control(ws, alpha0, &self.zeros)?;
        }
        let ws = &*ws;
        for (r, &row) in self.rows.iter().enumerate() {
            for c in 0..n {
                self.j[(r, c)] = ws.jacobian[(row, c)];
            }
        }
        self.mass_factor.copy_from(&ws.mass);
        if !crate::linalg::ldlt_in_place(&mut self.mass_factor) {
            return Err(Error::numerical("mass matrix", "not positive definite"));
        }
        let singular = || Error::numerical("linearisation", "singular tension equations (a kinematic singularity?)");
        // rows of the tension equations: S df = [E rhs; 0], S = [[X Z], [e_min^T]]
        match self.law {
            crate::control::TaskLaw::Pctc => {
                self.subspace.compute(&ws.z, &mut self.x)?; // P
                // J^+ = J^T (J J^T)^-1, row by row of its transpose
                for r in 0..m {
                    for q in 0..m {
                        self.jjt[(r, q)] = (0..n).map(|c| self.j[(r, c)] * self.j[(q, c)]).sum();
                    }
                }
                if !crate::linalg::ldlt_in_place(&mut self.jjt) {
                    return Err(singular());
                }
                for c in 0..n {
                    let b = &mut self.column[..m];
                    b.copy_from_slice(self.j.column(c).as_slice());
                    crate::linalg::ldlt_solve(&self.jjt, b);
                    for r in 0..m {
                        self.j_pinv[(c, r)] = b[r];
                    }
                }
                self.m_j_pinv.gemm(1.0, &ws.mass, &self.j_pinv, 0.0);
                self.w_map.gemm(1.0, &self.x, &self.m_j_pinv, 0.0); // P M J^+
            }
            crate::control::TaskLaw::Ctc => {
                // X = J M^-1, row by row
                for r in 0..m {
                    let b = &mut self.column[..n];
                    for c in 0..n {
                        b[c] = self.j[(r, c)];
                    }
                    crate::linalg::ldlt_solve(&self.mass_factor, b);
                    for c in 0..n {
                        self.x[(r, c)] = b[c];
                    }
                }
                self.w_map.fill_with_identity();
            }
        }
        self.s.fill(0.0);
        self.s.view_mut((0, 0), (m, nc)).gemm(1.0, &self.x, &ws.z, 0.0);
        self.s[(m, min_cable)] = 1.0;
        self.s_inv_e.fill_with_identity(); // E: the first m columns of the identity
        if !crate::linalg::solve_in_place(&mut self.s, &mut self.s_inv_e) {
            return Err(singular());
        }
        self.g.gemm(1.0, &ws.z, &self.s_inv_e, 0.0); // Z S^-1 E
        // dalpha'' = M^-1 [(G X - I)(K da + D da') + G W dw], dw = -Kp J da - Kd J da' + Ki z
        self.h.gemm(1.0, &self.g, &self.x, 0.0);
        for i in 0..n {
            self.h[(i, i)] -= 1.0;
        }
        self.gw.gemm(1.0, &self.g, &self.w_map, 0.0);
        let size = 2 * n + m;
        self.a.fill(0.0);
        let (h, gw, j, k, gains) = (&self.h, &self.gw, &self.j, &self.k, &self.gains);
        // the viscous friction coefficients (the workspace's friction torque at unit rate)
        let friction = &mut self.friction;
        for (c, joint) in ws.joints.iter().enumerate() {
            friction[c] = robot.viscous_friction_coefficient(joint);
        }
        let a = self.a.as_mut_slice(); // column-major: the columns of each block are contiguous
        for c in 0..size {
            let col = &mut a[c * size..(c + 1) * size];
            let (top, rest) = col.split_at_mut(n);
            let (acc, bottom) = rest.split_at_mut(n);
            if c < n {
                for i in 0..n {
                    acc[i] = (0..n).map(|l| h[(i, l)] * k[(l, c)]).sum::<f64>()
                        - (0..m).map(|r| gw[(i, r)] * gains.kp[r] * j[(r, c)]).sum::<f64>();
                }
                for r in 0..m {
                    bottom[r] = -j[(r, c)];
                }
            } else if c < 2 * n {
                let cc = c - n;
                top[cc] = 1.0;
                for i in 0..n {
                    acc[i] = h[(i, cc)] * friction[cc] - (0..m).map(|r| gw[(i, r)] * gains.kd[r] * j[(r, cc)]).sum::<f64>();
                }
            } else {
                let r = c - 2 * n;
                for i in 0..n {
                    acc[i] = gw[(i, r)] * gains.ki[r];
                }
            }
            crate::linalg::ldlt_solve(&self.mass_factor, acc);
        }
        if self.a.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical("linearisation", "non-finite matrix"));
        }
        Ok(())
    }
}

impl StateSpace {
    /// Splits the Jacobian of [dx/dt or x_next; y] with respect to [x; u].
    fn from_jacobian(jac: &DMatrix<f64>, nx: usize, (states, inputs, outputs): (Vec<String>, Vec<String>, Vec<String>)) -> Self {
        let (nu, ny) = (inputs.len(), outputs.len());
        StateSpace {
            a: jac.view((0, 0), (nx, nx)).into_owned(),
            b: jac.view((0, nx), (nx, nu)).into_owned(),
            c: jac.view((nx, 0), (ny, nx)).into_owned(),
            d: jac.view((nx, nx), (ny, nu)).into_owned(),
            states,
            inputs,
            outputs,
        }
    }
}

/// Writes the reference inputs [q_d, q_d', q_d'', desired forces] at the start of `u`.
fn put_reference(u: &mut [f64], r: &Reference, force: &[f64]) {
    let mut at = 0;
    for part in [r.q, r.q_dot, r.q_ddot, force] {
        u[at..at + part.len()].copy_from_slice(part);
        at += part.len();
    }
}

/// Names of the states (k configuration coordinates), inputs and outputs of a closed-loop model.
fn signal_names(
    robot: &Robot,
    contact: Contact,
    k: usize,
    n_state: usize,
    dim: usize,
    n_force: usize,
) -> (Vec<String>, Vec<String>, Vec<String>) {
    let coord = if contact == Contact::Free { "alpha" } else { "xi" };
    let mut states: Vec<String> = (0..k).map(|i| format!("{coord}{i}")).collect();
    states.extend((0..k).map(|i| format!("{coord}_dot{i}")));
    states.extend((0..n_state).map(|i| format!("z{i}")));
    let mut inputs = Vec::new();
    for prefix in ["q_d", "q_dot_d", "q_ddot_d"] {
        inputs.extend((0..dim).map(|i| format!("{prefix}{i}")));
    }
    inputs.extend((0..n_force).map(|i| format!("f_d{i}")));
    if contact == Contact::Free {
        inputs.extend(["f_ext_x".to_string(), "f_ext_y".to_string()]);
    }
    let mut outputs: Vec<String> = ["x", "y", "gamma", "x_dot", "y_dot", "gamma_dot"].iter().map(|s| s.to_string()).collect();
    outputs.extend((0..robot.n_cables()).map(|j| format!("f{j}")));
    if contact != Contact::Free {
        outputs.push("f_contact".to_string());
    }
    (states, inputs, outputs)
}

#[cfg(test)]
mod tests {
    /// The designed poles: a triple -omega for from_omega, otherwise roots of the PID cubic.
    #[test]
    fn designed_shifts_are_the_roots_of_the_pid_cubic() {
        let gains = crate::control::Gains::from_omega(12.0, 2);
        assert_eq!(super::designed_shifts(&gains), vec![(-24.0, 144.0), (-24.0, 144.0), (-24.0, 144.0), (-24.0, 144.0)]);
        for (kp, kd, ki) in [(50.0, 9.0, 40.0), (5.0, 1.0, 30.0), (300.0, 40.0, 10.0)] {
            let gains = crate::control::Gains { kp: vec![kp], kd: vec![kd], ki: vec![ki] };
            let mut roots = Vec::new();
            for (sum, product) in super::designed_shifts(&gains) {
                // the pair's roots, complex or real
                let disc = sum * sum / 4.0 - product;
                let (re, im) = (sum / 2.0, disc.abs().sqrt());
                if disc >= 0.0 {
                    roots.extend([(re + im, 0.0), (re - im, 0.0)]);
                } else {
                    roots.extend([(re, im), (re, -im)]);
                }
            }
            // three roots of the cubic (a real pair's second entry repeats the first)
            let cubic = |(r, i): (f64, f64)| {
                let s = nalgebra::Complex::new(r, i);
                (s * s * s + s * s * kd + s * kp + ki).norm()
            };
            assert!(roots.iter().all(|z| cubic(*z) < 1e-8 * (1.0 + ki + kp * 10.0)), "{roots:?}");
        }
    }

    /// The deflated designed poles and the QR iteration on the whole closed loop
    /// give the same largest real part (CTC and PCTC on the degenerate and
    /// prototype robots); the deflation applies to CTC always and to PCTC where
    /// 2 m > n with uniform gains.
    #[test]
    fn deflated_max_real_part_equals_the_whole_spectrum() {
        use crate::control::TaskLaw;
        for (name, outputs) in [("2j2c", "x"), ("3j3c-degenerate", "xy"), ("3j3c-prototype", "xy"), ("6j4c-degenerate", "xyg")] {
            let robot = crate::presets::load(name).unwrap();
            let out = crate::Outputs::parse(outputs).unwrap();
            let (n, m) = (robot.n_joints(), out.len());
            let groups = robot.metamodules().groups.len();
            for law in [TaskLaw::Ctc, TaskLaw::Pctc] {
                let omega = 12.0;
                let gains = crate::Gains::from_omega(omega, m);
                let mut lin = super::TaskLawLinearizer::new(&robot, law, out, &gains).unwrap();
                let expect_deflation = law == TaskLaw::Ctc || 2 * m > n;
                assert_eq!(lin.deflation.is_some(), expect_deflation, "{name} {law:?}");
                let mut checked = 0;
                for seed in 0..12 {
                    let targets: Vec<crate::statics::Target> =
                        (0..groups).map(|g| crate::statics::Target::Reduced(g, 1.2 * ((seed * 7 + g * 3) as f64 * 0.61).sin())).collect();
                    let Ok(eq) = robot.equilibrium(&targets, &crate::statics::EquilibriumOptions { f_min: 10.0, ..Default::default() }) else {
                        continue;
                    };
                    if lin.compute(&robot, &mut robot.workspace(), &eq.alpha, &eq.tensions, eq.min_cable).is_err() {
                        continue;
                    }
                    let whole = super::max_real_part(&lin.a);
                    let size = 2 * n + m;
                    let (mut re, mut im) = (vec![0.0; size], vec![0.0; size]);
                    if let Some(d) = lin.deflation.as_mut() {
                        let fast = d.max_real(law, &lin.gains, &lin.a, &lin.j, &lin.x, &lin.mass_factor, &mut re, &mut im).unwrap();
                        let fast = fast.unwrap_or_else(|| panic!("{name} {law:?}: the identity C A = A_d C failed"));
                        // the designed triple pole is known to eps^(1/3) only by the whole QR
                        let tol = if (whole + omega).abs() < 0.5 { 2e-3 } else { 1e-8 * (1.0 + whole.abs()) };
                        assert!((fast - whole).abs() < tol, "{name} {law:?} seed {seed}: {fast} vs {whole}");
                    }
                    assert!((lin.max_real_part(&mut re, &mut im, &[]).unwrap() - whole).abs() < 2e-3);
                    checked += 1;
                }
                assert!(checked >= 6, "{name} {law:?}: only {checked} equilibria");
            }
        }
    }
}

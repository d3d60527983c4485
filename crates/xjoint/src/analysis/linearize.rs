//! Closed-loop linearisation: the plant (seed 001 Eq. 1, seed 000 Eq. 5) and
//! a controller of [`crate::control`] around an equilibrium, linearised by
//! central differences of the very functions that run in simulation
//! (`Controller::output` and `Controller::state_derivative`), with the
//! tension active set held (the cable at f_min stays at f_min for small
//! perturbations, seed 000 §III-B-1).
//!
//! State x = [alpha, alpha_dot, controller state]; dx/dt = A x for small deviations.

use nalgebra::DMatrix;

pub(super) use crate::math::central_differences;

use crate::control::{Controller, Measurement, Reference};
use crate::error::{check_vector, Error, Result};
use crate::model::robot::Robot;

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
    let a = at_rest.and_then(|_| central_differences(x0, nx, eps, None, |x, out| cl.evaluate(x, u0, out, &mut y)));
    cl.ctrl.set_state(state0)?;
    a
}

/// The linearisation point must be an equilibrium of the closed loop: the
/// state derivative there (joint accelerations, controller state rates) must vanish.
pub(super) fn check_at_rest(rate: &[f64]) -> Result<()> {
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
    Wall {
        /// The end-effector coordinate held: 0 = x, 1 = y.
        axis: usize,
    },
}

/// A linear state-space model dx/dt = A x + B u, y = C x + D u (deviations
/// around an equilibrium), with named states, inputs and outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    /// State matrix A (states x states).
    pub a: DMatrix<f64>,
    /// Input matrix B (states x inputs).
    pub b: DMatrix<f64>,
    /// Output matrix C (outputs x states).
    pub c: DMatrix<f64>,
    /// Feedthrough matrix D (outputs x inputs).
    pub d: DMatrix<f64>,
    /// Names of the states: "alpha{i}" ("xi{i}" on a wall), "alpha_dot{i}" ("xi_dot{i}"), then the controller state "z{i}".
    pub states: Vec<String>,
    /// Names of the inputs: "q_d{i}", "q_dot_d{i}", "q_ddot_d{i}", the desired forces "f_d{i}", and in free motion "f_ext_x", "f_ext_y".
    pub inputs: Vec<String>,
    /// Names of the outputs: "x", "y", "gamma", "x_dot", "y_dot", "gamma_dot", the tensions "f{j}", and on a wall "f_contact".
    pub outputs: Vec<String>,
}

/// The closed loop as a nonlinear system (x, u) -> (dx/dt, y), evaluated
/// with the controller's own `output` and `state_derivative`.
struct ClosedLoop<'a> {
    robot: &'a Robot,
    data: crate::Data,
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
            self.robot.evaluate(&mut self.data, &self.alpha, &zero)?;
            let residual = self.data.ee[axis] - self.wall_value;
            if residual.abs() <= 1e-14 * (1.0 + self.wall_value.abs()) {
                return Ok(());
            }
            let norm2: f64 = (0..n).map(|j| self.data.jacobian[(axis, j)].powi(2)).sum();
            for j in 0..n {
                self.alpha[j] -= residual * self.data.jacobian[(axis, j)] / norm2;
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
        self.robot.evaluate(&mut self.data, &self.alpha, &self.alpha_dot)?;
        self.robot.forward_dynamics_into(&mut self.data, &self.tensions, Some(&f_ext), &mut self.acc)?;
        Ok(match self.contact {
            Contact::Free => 0.0,
            // acceleration of the constrained coordinate: J_axis alpha_ddot + (Jdot alpha_dot)_axis
            Contact::Wall { axis } => {
                (0..self.acc.len()).map(|j| self.data.jacobian[(axis, j)] * self.acc[j]).sum::<f64>()
                    + self.data.jacobian_dot_alpha_dot[axis]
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
                return Err(Error::numerical(
                    "wall contact force",
                    "the algebraic loop between contact force and tensions has no solution",
                ));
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
            y[row] = self.data.ee[row];
            y[3 + row] = (0..self.alpha.len()).map(|j| self.data.jacobian[(row, j)] * self.alpha_dot[j]).sum::<f64>();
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
        crate::control::check_controller_robot(ctrl, robot)?;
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
        let f_ext0 = crate::model::statics::wrench(f_ext0)?;
        let mut data = robot.create_data();
        robot.evaluate(&mut data, alpha0, &vec![0.0; n])?;
        let (tangent, wall_value) = match contact {
            Contact::Free => (DMatrix::identity(n, n), 0.0),
            Contact::Wall { axis } => {
                if axis > 1 {
                    return Err(Error::input("contact axis", format!("must be 0 (x) or 1 (y), got {axis}")));
                }
                let row: Vec<f64> = (0..n).map(|j| data.jacobian[(axis, j)]).collect();
                (null_space_of_row(&row)?, data.ee[axis])
            }
        };
        let cl = ClosedLoop {
            robot,
            data,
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
/// `interrupt`: stops it between columns; its progress counts the columns.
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
    interrupt: Option<&crate::Interrupt>,
) -> Result<StateSpace> {
    let (mut cl, point, nx) = ClosedLoop::at(robot, ctrl, alpha0, state0, r, f_ext0, contact, eps)?;
    let ny = cl.n_outputs();
    let (mut rate, mut y0) = (vec![0.0; nx], vec![0.0; ny]);
    if let Some(i) = interrupt {
        i.begin(point.len() as u64 + 1); // the point itself, then a column per state and input
        i.advance(1);
    }
    let at_rest = cl.evaluate(&point[..nx], &point[nx..], &mut rate, &mut y0).and_then(|_| check_at_rest(&rate));
    let jac = at_rest.and_then(|_| {
        central_differences(&point, nx + ny, eps, interrupt, |p, out| {
            let (x, u) = p.split_at(nx);
            let (xdot, y) = out.split_at_mut(nx);
            cl.evaluate(x, u, xdot, y)
        })
    });
    cl.ctrl.set_state(state0)?;
    Ok(StateSpace::from_jacobian(&jac?, nx, signal_names(robot, contact, cl.n_config(), state0.len(), cl.dim, cl.n_force)))
}

impl StateSpace {
    /// Splits the Jacobian of [dx/dt or x_next; y] with respect to [x; u].
    pub(super) fn from_jacobian(jac: &DMatrix<f64>, nx: usize, (states, inputs, outputs): (Vec<String>, Vec<String>, Vec<String>)) -> Self {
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
pub(super) fn put_reference(u: &mut [f64], r: &Reference, force: &[f64]) {
    let mut at = 0;
    for part in [r.q, r.q_dot, r.q_ddot, force] {
        u[at..at + part.len()].copy_from_slice(part);
        at += part.len();
    }
}

/// Names of the states (k configuration coordinates), inputs and outputs of a closed-loop model.
pub(super) fn signal_names(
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

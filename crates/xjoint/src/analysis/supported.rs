//! The closed loop at a supported equilibrium (docs/contact.rst): a controller of
//! [`crate::control`] on a robot some of whose bodies rest on obstacles, its equilibrium
//! found by Newton's method and its state matrix A by central differences of the very
//! functions that run in simulation (`Controller::output`, `state_derivative`, the contact
//! law), with the active contacts in one of two models ([`SupportModel`]):
//!
//! - `Compliant`: the contact law of the plant (`model::contact`: a spring k, a damper c and
//!   the regularised friction, a viscous damping mu f_n / v_eps at rest), state
//!   [alpha, alpha_dot, controller state];
//! - `Constrained`: the active contacts as holonomic constraints g_c(alpha) = 0 (rigid,
//!   bilateral near the equilibrium, where every force is > 0), reduced coordinates xi on the
//!   constraint manifold alpha = alpha* + N xi (N an orthonormal basis of the null space of
//!   the gaps' gradients a_c, then moved back onto the manifold along a_c^T), the normal
//!   forces lambda_c Lagrange multipliers solved from a_c alpha_ddot = 0 at every evaluation
//!   (the controller may measure them: the loop is affine in lambda with the tension active
//!   set held, and is solved by Newton), the tangential forces the same regularised friction
//!   -mu lambda tanh(v_t / v_eps). State [xi, xi_dot, controller state]. The curvature term
//!   a_c_dot alpha_dot of the constraint's acceleration is quadratic in the rates: it has no
//!   part in the linearisation at rest and is left out.
//!
//! As k grows the compliant model's poles split into those of the constrained model and
//! two fast ones per contact (about +-i sqrt(k / m_c), m_c the contact's effective mass).

use nalgebra::{DMatrix, DVector};

use crate::control::{Controller, Measurement, Reference};
use crate::error::{check_vector, Error, Result};
use crate::math::central_differences;
use crate::model::contact::{ContactModel, ContactPoint, ContactSet};
use crate::model::robot::Robot;
use crate::sim::ForceSensor;

/// How the active contacts enter the linearisation (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SupportModel {
    /// The compliant contact law of the plant.
    #[default]
    Compliant,
    /// The active contacts as holonomic constraints (reduced coordinates).
    Constrained,
}

/// Settings of [`linearize_supported`].
#[derive(Clone, Debug, PartialEq)]
pub struct SupportedOptions {
    /// The contact model (default compliant).
    pub model: SupportModel,
    /// What the controller's force sensor measures (default: the end effector's force, which
    /// is zero here: no wall or hand).
    pub force_sensor: ForceSensor,
    /// Constrained: the contacts with a gap below this at the start pose are the active ones [m]
    /// (default 1e-4: the touching ones and those a compliant rest penetrates).
    pub touch: f64,
    /// Relative step of the central differences (default 1e-6).
    pub eps: f64,
    /// Newton iterations of the equilibrium (default 40).
    pub max_iterations: usize,
}

impl Default for SupportedOptions {
    fn default() -> Self {
        SupportedOptions {
            model: SupportModel::Compliant,
            force_sensor: ForceSensor::EndEffector,
            touch: 1e-4,
            eps: 1e-6,
            max_iterations: 40,
        }
    }
}

/// The closed loop linearised at a supported equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportedLinearization {
    /// State matrix A: dx/dt = A x for small deviations of x = [q, q_dot, controller state],
    /// q = alpha (compliant) or the reduced coordinates xi (constrained).
    pub a: DMatrix<f64>,
    /// Names of the states ("alpha{i}" or "xi{i}", their rates, "z{i}").
    pub states: Vec<String>,
    /// The equilibrium's joint angles [rad].
    pub alpha: Vec<f64>,
    /// The equilibrium's controller state.
    pub state: Vec<f64>,
    /// The active contacts at the equilibrium with their forces (the normal force is the
    /// multiplier lambda in the constrained model).
    pub contacts: Vec<ContactPoint>,
    /// n x k: alpha = alpha* + N xi to first order (the identity for the compliant model).
    pub tangent: DMatrix<f64>,
    /// The largest state rate at the equilibrium (joint accelerations, controller rates).
    pub residual: f64,
    /// Newton iterations taken to the equilibrium.
    pub iterations: usize,
}

/// Contact identity across poses: (body, obstacle, feature).
type Key = (usize, usize, usize);

/// The closed loop with body contacts as a nonlinear system x -> dx/dt.
struct SupportedLoop<'a> {
    robot: &'a Robot,
    model: &'a ContactModel,
    ctrl: &'a mut dyn Controller,
    r: &'a Reference<'a>,
    options: &'a SupportedOptions,
    data: crate::Data,
    /// The constrained model's active contacts (empty for the compliant one).
    keys: Vec<Key>,
    /// The chart's centre (on the manifold) and its tangent basis.
    centre: Vec<f64>,
    tangent: DMatrix<f64>,
    /// The multipliers of the last evaluation (the next one's start).
    lambda: Vec<f64>,
    all: ContactSet,
    set: ContactSet,
    alpha: Vec<f64>,
    alpha_dot: Vec<f64>,
    acc: Vec<f64>,
    tensions: Vec<f64>,
    dz: Vec<f64>,
    torque: DVector<f64>,
}

impl SupportedLoop<'_> {
    fn n_config(&self) -> usize {
        self.tangent.ncols()
    }

    /// The active contacts at `self.alpha` (by key, from every body-obstacle pair) into
    /// `self.set`, with their normal Jacobians; None when one is gone.
    fn find_active(&mut self) -> Result<bool> {
        self.model.contacts_into(&self.data, &self.alpha_dot, f64::INFINITY, &mut self.all)?;
        let mut order = Vec::with_capacity(self.keys.len());
        for key in &self.keys {
            match (0..self.all.len()).find(|&i| (self.all.points[i].body, self.all.points[i].obstacle, self.all.points[i].feature) == *key)
            {
                Some(i) => order.push(i),
                None => return Ok(false),
            }
        }
        self.set.select_from(&self.all, &order);
        Ok(true)
    }

    /// Moves `self.alpha` onto the manifold g_active = 0 (Gauss-Newton along the gradients).
    fn project(&mut self) -> Result<()> {
        let n = self.robot.n_joints();
        let m = self.keys.len();
        for _ in 0..50 {
            self.robot.evaluate(&mut self.data, &self.alpha, &vec![0.0; n])?;
            if !self.find_active()? {
                return Err(Error::numerical("supported linearisation", "an active contact was lost on the constraint manifold"));
            }
            let g = DVector::from_iterator(m, self.set.points.iter().map(|c| c.gap));
            if g.amax() <= 1e-14 {
                return Ok(());
            }
            let a = DMatrix::from_fn(m, n, |i, j| self.set.normal_jacobian(i)[j]);
            let step = (&a * a.transpose())
                .lu()
                .solve(&g)
                .ok_or_else(|| Error::numerical("supported linearisation", "the active contacts' gap gradients are dependent"))?;
            let da = a.transpose() * step;
            for j in 0..n {
                self.alpha[j] -= da[j];
            }
        }
        Err(Error::numerical("supported linearisation", "could not move the pose back onto the active contacts"))
    }

    /// Tensions, controller rates and joint accelerations at (self.alpha, self.alpha_dot) with
    /// controller state `z` and, constrained, normal forces `lambda` on `self.set`.
    fn accelerations(&mut self, z: &[f64], lambda: Option<&[f64]>) -> Result<()> {
        let n = self.robot.n_joints();
        if let Some(lambda) = lambda {
            let mu = self.model.params().friction;
            let v_eps = self.model.params().slip_velocity;
            for (c, &l) in self.set.points.iter_mut().zip(lambda) {
                c.normal_force = l;
                c.tangential_force = -mu * l * (c.tangential_velocity / v_eps).tanh();
            }
        }
        let sensed = match &self.options.force_sensor {
            ForceSensor::EndEffector => [0.0, 0.0],
            ForceSensor::Bodies(bodies) => self.set.force_on_bodies(bodies),
            ForceSensor::Obstacle(k) => self.set.force_of_obstacle(*k),
        };
        self.ctrl.set_state(z)?;
        let m = Measurement { alpha: &self.alpha, alpha_dot: &self.alpha_dot, f_ext: Some(&sensed) };
        self.tensions.copy_from_slice(self.ctrl.output(&m, self.r)?);
        self.ctrl.state_derivative(&m, self.r, &mut self.dz)?;
        self.robot.evaluate(&mut self.data, &self.alpha, &self.alpha_dot)?;
        self.robot.forward_dynamics_into(&mut self.data, &self.tensions, None, &mut self.acc)?;
        // + M^-1 sum J_c^T f_c (the factor of M is the forward dynamics')
        self.torque.fill(0.0);
        ContactModel::add_torques(&self.set, self.torque.as_mut_slice());
        self.data.solve_factored_vector(&mut self.torque)?;
        for i in 0..n {
            self.acc[i] += self.torque[i];
        }
        Ok(())
    }

    /// a_c alpha_ddot for every active contact at the multipliers `lambda`.
    fn normal_accelerations(&mut self, z: &[f64], lambda: &[f64]) -> Result<DVector<f64>> {
        self.accelerations(z, Some(lambda))?;
        let n = self.robot.n_joints();
        Ok(DVector::from_iterator(
            lambda.len(),
            (0..lambda.len()).map(|c| (0..n).map(|j| self.set.normal_jacobian(c)[j] * self.acc[j]).sum()),
        ))
    }

    /// dx/dt at x = [q, q_dot, z] (module doc).
    fn evaluate(&mut self, x: &[f64], xdot: &mut [f64]) -> Result<()> {
        let n = self.robot.n_joints();
        let k = self.n_config();
        let (q, rest) = x.split_at(k);
        let (q_dot, z) = rest.split_at(k);
        for i in 0..n {
            self.alpha[i] = self.centre[i] + (0..k).map(|j| self.tangent[(i, j)] * q[j]).sum::<f64>();
            self.alpha_dot[i] = (0..k).map(|j| self.tangent[(i, j)] * q_dot[j]).sum::<f64>();
        }
        match self.options.model {
            SupportModel::Compliant => {
                self.robot.evaluate(&mut self.data, &self.alpha, &self.alpha_dot)?;
                self.model.contacts_into(&self.data, &self.alpha_dot, 0.0, &mut self.set)?;
                self.accelerations(z, None)?;
            }
            SupportModel::Constrained => {
                self.project()?;
                // the contact points' velocities at the rates (their friction)
                self.robot.evaluate(&mut self.data, &self.alpha, &self.alpha_dot)?;
                self.find_active()?;
                // the normal accelerations are affine in lambda (tension active set held): Newton
                let m = self.keys.len();
                let mut lambda = self.lambda.clone();
                let mut converged = false;
                for _ in 0..8 {
                    let r0 = self.normal_accelerations(z, &lambda)?;
                    let scale = 1.0 + self.acc.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
                    if r0.amax() <= 1e-12 * scale {
                        converged = true;
                        break;
                    }
                    let mut jac = DMatrix::zeros(m, m);
                    for c in 0..m {
                        let mut bumped = lambda.clone();
                        bumped[c] += 1.0;
                        let rc = self.normal_accelerations(z, &bumped)?;
                        jac.set_column(c, &(rc - &r0));
                    }
                    let step = jac.lu().solve(&r0).ok_or_else(|| {
                        Error::numerical(
                            "supported linearisation",
                            "the contact forces do not move the constrained accelerations (dependent contacts)",
                        )
                    })?;
                    for c in 0..m {
                        lambda[c] -= step[c];
                    }
                }
                if !converged {
                    return Err(Error::numerical(
                        "supported linearisation",
                        "the algebraic loop between contact forces and tensions has no solution",
                    ));
                }
                self.lambda.copy_from_slice(&lambda);
            }
        }
        xdot[..k].copy_from_slice(q_dot);
        for j in 0..k {
            xdot[k + j] = (0..n).map(|i| self.tangent[(i, j)] * self.acc[i]).sum::<f64>();
        }
        xdot[2 * k..].copy_from_slice(&self.dz);
        if xdot.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical("supported linearisation", "non-finite state rate"));
        }
        Ok(())
    }

    /// Re-centres the chart at `self.alpha` (constrained: on the manifold, with the null space
    /// of the active gaps' gradients there).
    fn recentre(&mut self) -> Result<()> {
        let n = self.robot.n_joints();
        if self.options.model == SupportModel::Compliant {
            self.centre.copy_from_slice(&self.alpha);
            return Ok(());
        }
        self.alpha_dot.fill(0.0);
        self.project()?;
        self.centre.copy_from_slice(&self.alpha);
        let m = self.keys.len();
        let a = DMatrix::from_fn(m, n, |i, j| self.set.normal_jacobian(i)[j]);
        self.tangent = null_space(&a)?;
        Ok(())
    }
}

/// An orthonormal basis of the null space of `a` (m x n, rank m): the eigenvectors of a^T a
/// of its n - m smallest eigenvalues.
fn null_space(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let (m, n) = a.shape();
    if m >= n {
        return Err(Error::input("active contacts", format!("{m} contacts hold all {n} joints: no motion is left to linearise")));
    }
    let eig = (a.transpose() * a).symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let largest = eig.eigenvalues.amax();
    if eig.eigenvalues[order[n - m]] <= 1e-12 * largest.max(1e-300) {
        return Err(Error::numerical("active contacts", "their gap gradients are dependent (two contacts hold the same motion)"));
    }
    Ok(DMatrix::from_fn(n, n - m, |i, j| eig.eigenvectors[(i, order[j])]))
}

/// The closed loop of `ctrl` on `robot` with the body contacts of `contacts`, at the
/// equilibrium found by Newton's method from (`alpha0`, controller state `state0`) under the
/// reference `r` (held), linearised (module doc). Constrained: the active contacts are those
/// with a gap below `options.touch` at `alpha0`. Errors when no equilibrium is found, when a
/// constrained contact would pull (a multiplier < 0: not a supported equilibrium) or a
/// compliant one is not pressed, and as [`crate::analysis::linearize`].
pub fn linearize_supported(
    robot: &Robot,
    ctrl: &mut dyn Controller,
    contacts: &ContactModel,
    alpha0: &[f64],
    state0: &[f64],
    r: &Reference,
    options: &SupportedOptions,
) -> Result<SupportedLinearization> {
    let n = robot.n_joints();
    crate::control::check_controller_robot(ctrl, robot)?;
    check_vector("alpha0", alpha0, n)?;
    check_vector("controller state", state0, ctrl.n_state())?;
    if contacts.n_joints() != n {
        return Err(Error::input("contacts", format!("the contact model is for {} joints, the robot has {n}", contacts.n_joints())));
    }
    if !(options.eps > 0.0 && options.eps.is_finite()) {
        return Err(Error::input("eps", format!("must be finite and > 0, got {}", options.eps)));
    }
    if !(options.touch.is_finite()) {
        return Err(Error::input("touch", format!("must be finite, got {}", options.touch)));
    }
    match &options.force_sensor {
        ForceSensor::Bodies(b) if b.iter().any(|&i| i >= contacts.bodies().len()) => {
            return Err(Error::input(
                "force_sensor",
                format!("a body does not exist: the contact model has {} bodies", contacts.bodies().len()),
            ))
        }
        ForceSensor::Obstacle(k) if *k >= contacts.obstacles().len() => {
            return Err(Error::input(
                "force_sensor",
                format!("obstacle {k} does not exist: the contact model has {} obstacles", contacts.obstacles().len()),
            ))
        }
        _ => {}
    }
    ctrl.check_linearizable()?;
    let mut data = robot.create_data();
    robot.evaluate(&mut data, alpha0, &vec![0.0; n])?;
    let mut all = contacts.create_set();
    contacts.contacts_into(&data, &vec![0.0; n], f64::INFINITY, &mut all)?;
    let keys: Vec<Key> = match options.model {
        SupportModel::Compliant => Vec::new(),
        SupportModel::Constrained => all.points.iter().filter(|c| c.gap < options.touch).map(|c| (c.body, c.obstacle, c.feature)).collect(),
    };
    if options.model == SupportModel::Constrained && keys.is_empty() {
        return Err(Error::input(
            "alpha0",
            format!("no contact has a gap below touch = {} m there: nothing supports the robot", options.touch),
        ));
    }
    let m = keys.len();
    let mut cl = SupportedLoop {
        robot,
        model: contacts,
        ctrl,
        r,
        options,
        data,
        keys,
        centre: alpha0.to_vec(),
        tangent: DMatrix::identity(n, n),
        lambda: vec![0.0; m],
        set: contacts.create_set(),
        all,
        alpha: alpha0.to_vec(),
        alpha_dot: vec![0.0; n],
        acc: vec![0.0; n],
        tensions: vec![0.0; robot.n_cables()],
        dz: vec![0.0; state0.len()],
        torque: DVector::zeros(n),
    };
    let result = solve_and_linearize(&mut cl, state0);
    cl.ctrl.set_state(state0)?;
    result
}

/// Newton on (q, z) with q_dot = 0 to the equilibrium, then A there.
fn solve_and_linearize(cl: &mut SupportedLoop, state0: &[f64]) -> Result<SupportedLinearization> {
    let n = cl.robot.n_joints();
    let ns = state0.len();
    cl.recentre()?;
    let mut z = state0.to_vec();
    let mut iterations = 0;
    let residual = loop {
        let k = cl.n_config();
        let nx = 2 * k + ns;
        let mut x = vec![0.0; nx];
        x[2 * k..].copy_from_slice(&z);
        let mut rate = vec![0.0; nx];
        cl.evaluate(&x, &mut rate)?;
        // the equations: the joint accelerations and the controller rates
        let equations: Vec<f64> = rate[k..].to_vec();
        let worst = equations.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
        if worst <= 1e-10 || iterations >= cl.options.max_iterations {
            if worst > 1e-7 {
                return Err(Error::numerical(
                    "supported equilibrium",
                    format!("no equilibrium of the closed loop near the start (a state rate of {worst:.3e} after {iterations} Newton steps): a reference the support lets the controller reach, or a better start"),
                ));
            }
            break worst;
        }
        iterations += 1;
        // unknowns y = (q, z): the rates' Jacobian by central differences
        let unknowns: Vec<usize> = (0..k).chain(2 * k..nx).collect();
        let jac = central_differences(&unknowns.iter().map(|&i| x[i]).collect::<Vec<f64>>(), k + ns, cl.options.eps, None, |y, out| {
            let mut xx = x.clone();
            for (&i, &v) in unknowns.iter().zip(y) {
                xx[i] = v;
            }
            let mut rr = vec![0.0; nx];
            cl.evaluate(&xx, &mut rr)?;
            out.copy_from_slice(&rr[k..]);
            Ok(())
        })?;
        // least squares (a controller state without influence, as a zero-gain integral, leaves it singular)
        let tolerance = 1e-12 * jac.amax().max(1e-300);
        let step = jac
            .svd(true, true)
            .solve(&DVector::from_column_slice(&equations), tolerance)
            .map_err(|e| Error::numerical("supported equilibrium", e.to_string()))?;
        // a damped step: at most 0.05 rad on the joints
        let largest = (0..k).map(|i| step[i].abs()).fold(0.0_f64, f64::max);
        let damp = if largest > 0.05 { 0.05 / largest } else { 1.0 };
        for i in 0..n {
            cl.alpha[i] = cl.centre[i] - damp * (0..k).map(|j| cl.tangent[(i, j)] * step[j]).sum::<f64>();
        }
        for s in 0..ns {
            z[s] -= damp * step[k + s];
        }
        cl.recentre()?;
    };
    // the equilibrium's contacts and their forces
    let k = cl.n_config();
    let nx = 2 * k + ns;
    let mut x0 = vec![0.0; nx];
    x0[2 * k..].copy_from_slice(&z);
    let mut rate = vec![0.0; nx];
    cl.evaluate(&x0, &mut rate)?;
    let contacts: Vec<ContactPoint> = cl.set.points.clone();
    let alpha = cl.alpha.clone();
    match cl.options.model {
        SupportModel::Constrained => {
            if let Some(c) = contacts.iter().find(|c| c.normal_force < 0.0) {
                return Err(Error::input(
                    "supported equilibrium",
                    format!(
                        "the contact of body {} with obstacle {} would pull ({:.3e} N): the controller does not press the robot on it there",
                        c.body, c.obstacle, c.normal_force
                    ),
                ));
            }
        }
        SupportModel::Compliant => {
            if contacts.iter().all(|c| c.normal_force <= 0.0) {
                return Err(Error::input(
                    "supported equilibrium",
                    "no contact is pressed at the equilibrium: the robot rests free of the obstacles",
                ));
            }
        }
    }
    let a = central_differences(&x0, nx, cl.options.eps, None, |x, out| cl.evaluate(x, out))?;
    let coord = if cl.options.model == SupportModel::Compliant { "alpha" } else { "xi" };
    let mut states: Vec<String> = (0..k).map(|i| format!("{coord}{i}")).collect();
    states.extend((0..k).map(|i| format!("{coord}_dot{i}")));
    states.extend((0..ns).map(|i| format!("z{i}")));
    Ok(SupportedLinearization { a, states, alpha, state: z, contacts, tangent: cl.tangent.clone(), residual, iterations })
}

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

/// Right-hand side of the closed loop at state x (allocating: analysis only).
fn closed_loop_rhs(
    robot: &Robot,
    ws: &mut crate::Workspace,
    ctrl: &mut dyn Controller,
    x: &[f64],
    r: &Reference,
    f_ext: Option<&[f64]>,
    out: &mut [f64],
) -> Result<()> {
    let n = robot.n_joints();
    let (alpha, rest) = x.split_at(n);
    let (alpha_dot, z) = rest.split_at(n);
    ctrl.set_state(z)?;
    let m = Measurement { alpha, alpha_dot, f_ext };
    let tensions = ctrl.output(&m, r)?.to_vec();
    robot.update(ws, alpha, alpha_dot)?;
    let mut acc = vec![0.0; n];
    robot.forward_dynamics_in(ws, &tensions, f_ext, &mut acc)?;
    let mut dz = vec![0.0; z.len()];
    ctrl.state_derivative(&m, r, &mut dz)?;
    out[..n].copy_from_slice(alpha_dot);
    out[n..2 * n].copy_from_slice(&acc);
    out[2 * n..].copy_from_slice(&dz);
    Ok(())
}

/// Jacobian of `f` at x0 by central differences, with steps eps (1 + |x_i|).
fn central_differences(
    x0: &[f64],
    eps: f64,
    mut f: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<DMatrix<f64>> {
    let size = x0.len();
    let mut a = DMatrix::zeros(size, size);
    let (mut fp, mut fm) = (vec![0.0; size], vec![0.0; size]);
    let mut x = x0.to_vec();
    for i in 0..size {
        let h = eps * (1.0 + x0[i].abs());
        x[i] = x0[i] + h;
        f(&x, &mut fp)?;
        x[i] = x0[i] - h;
        f(&x, &mut fm)?;
        x[i] = x0[i];
        for k in 0..size {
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
    let n = robot.n_joints();
    check_vector("alpha0", alpha0, n)?;
    check_vector("controller state", state0, ctrl.n_state())?;
    if !(eps > 0.0 && eps.is_finite()) {
        return Err(Error::input("eps", format!("must be > 0, got {eps}")));
    }
    let size = 2 * n + ctrl.n_state();
    let mut x0 = vec![0.0; size];
    x0[..n].copy_from_slice(alpha0);
    x0[2 * n..].copy_from_slice(state0);
    let mut ws = robot.workspace();
    let a = central_differences(&x0, eps, |x, out| closed_loop_rhs(robot, &mut ws, ctrl, x, r, f_ext, out));
    ctrl.set_state(state0)?;
    a
}

/// Largest real part of the eigenvalues of A.
pub fn max_real_part(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues().iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max)
}

/// One control period of the sampled closed loop: the controller's discrete
/// `step` (its state integrated as in a real-time loop) and the plant
/// integrated by RK4 over the period with the tensions held (zero-order hold).
#[allow(clippy::too_many_arguments)]
fn sampled_map(
    robot: &Robot,
    ws: &mut crate::Workspace,
    ctrl: &mut dyn Controller,
    x: &[f64],
    r: &Reference,
    f_ext: Option<&[f64]>,
    period: f64,
    substeps: usize,
    out: &mut [f64],
) -> Result<()> {
    let n = robot.n_joints();
    let (alpha, rest) = x.split_at(n);
    let (alpha_dot, z) = rest.split_at(n);
    ctrl.set_state(z)?;
    let m = Measurement { alpha, alpha_dot, f_ext };
    let tensions = ctrl.step(&m, r, period)?.to_vec();
    let (mut a, mut v) = (alpha.to_vec(), alpha_dot.to_vec());
    let wrench = match f_ext {
        None => [0.0; 3],
        Some(f) if f.len() == 2 || f.len() == 3 => [f[0], f[1], if f.len() > 2 { f[2] } else { 0.0 }],
        Some(f) => return Err(Error::input("f_ext", format!("expected [f_x, f_y] or [f_x, f_y, m_z], got {} values", f.len()))),
    };
    for _ in 0..substeps {
        crate::sim::rk4_plant_step(robot, ws, &mut a, &mut v, &tensions, period / substeps as f64, &|_, _| wrench)?;
    }
    out[..n].copy_from_slice(&a);
    out[n..2 * n].copy_from_slice(&v);
    out[2 * n..].copy_from_slice(ctrl.state());
    Ok(())
}

/// The transition matrix of the sampled closed loop over one control period
/// (`period`, plant integrated in `substeps` RK4 steps), by central
/// differences of the controller's own discrete step: stable when every
/// eigenvalue lies inside the unit circle.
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
    let n = robot.n_joints();
    check_vector("alpha0", alpha0, n)?;
    check_vector("controller state", state0, ctrl.n_state())?;
    if !(period > 0.0 && period.is_finite()) || substeps == 0 || !(eps > 0.0) {
        return Err(Error::input("period / substeps / eps", "must be > 0"));
    }
    let size = 2 * n + ctrl.n_state();
    let mut x0 = vec![0.0; size];
    x0[..n].copy_from_slice(alpha0);
    x0[2 * n..].copy_from_slice(state0);
    let mut ws = robot.workspace();
    let a = central_differences(&x0, eps, |x, out| sampled_map(robot, &mut ws, ctrl, x, r, f_ext, period, substeps, out));
    ctrl.set_state(state0)?;
    a
}

/// Largest modulus of the eigenvalues of a transition matrix.
pub fn max_modulus(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues().iter().map(|c| c.norm()).fold(0.0, f64::max)
}

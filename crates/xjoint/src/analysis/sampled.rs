//! The sampled-data closed loop over one control period: the controller's own
//! discrete `step` and the plant integrated by RK4 with the tensions held
//! (zero-order hold), linearised by central differences into x_{k+1} = A x_k + B u_k.

use nalgebra::DMatrix;

use super::linearize::*;
use crate::control::{Controller, Measurement, Reference};
use crate::error::{check_vector, Error, Result};
use crate::model::Robot;
use crate::sim::{Plant, PlantOptions};

/// One control period of the sampled closed loop: the controller's discrete
/// `step` (its state integrated as in a real-time loop) and the plant
/// integrated by RK4 over the period with the tensions held (zero-order hold).
/// `u` = [q_d, q_d', q_d'', desired forces, f_ext deviation]; writes the next
/// state into `next` and the outputs at the start of the period into `y`.
#[allow(clippy::too_many_arguments)]
fn sampled_map(
    robot: &Robot,
    plant: &mut Plant,
    ctrl: &mut dyn Controller,
    x: &[f64],
    u: &[f64],
    (dim, n_force): (usize, usize),
    f_ext0: [f64; 3],
    (period, substeps): (f64, usize),
    next: &mut [f64],
    y: &mut [f64],
    interrupt: Option<&crate::Interrupt>,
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
    plant.set_commands(ctrl.step(&m, &r, period)?)?;
    plant.set_joint_state(alpha, alpha_dot)?;
    plant.evaluate()?;
    let data = plant.data();
    for row in 0..3 {
        y[row] = data.ee[row];
        y[3 + row] = (0..n).map(|j| data.jacobian[(row, j)] * alpha_dot[j]).sum::<f64>();
    }
    y[6..].copy_from_slice(plant.commands());
    // the plant of the simulation, rigid cables, RK4 with the tensions held (zero-order hold)
    let mut external = |_: &crate::Data, _: &[f64]| f_ext;
    for _ in 0..substeps {
        crate::interrupt::check(interrupt, "linearisation")?;
        plant.step(period / substeps as f64, &mut external)?;
    }
    next[..2 * n].copy_from_slice(&plant.state()[..2 * n]); // without friction: LuGre's bristles stay at rest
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
/// `interrupt`: stops it within a period's substeps; its progress counts the columns.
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
    interrupt: Option<&crate::Interrupt>,
) -> Result<StateSpace> {
    let n = robot.n_joints();
    check_vector("alpha0", alpha0, n)?;
    check_vector("controller state", state0, ctrl.n_state())?;
    if !(period > 0.0 && period.is_finite() && eps > 0.0 && eps.is_finite()) {
        return Err(Error::input("period / eps", format!("must be finite and > 0, got {period} and {eps}")));
    }
    if substeps == 0 || substeps > crate::sim::MAX_SUBSTEPS {
        return Err(Error::input("substeps", format!("must be in 1..={}, got {substeps}", crate::sim::MAX_SUBSTEPS)));
    }
    ctrl.check_linearizable()?;
    crate::control::check_controller_robot(ctrl, robot)?;
    let dim = r.q.len();
    check_vector("reference q_dot", r.q_dot, dim)?;
    check_vector("reference q_ddot", r.q_ddot, dim)?;
    let force0 = r.force.unwrap_or(&[]);
    let f_ext0 = crate::model::statics::wrench(f_ext0)?;
    let (nx, nu, ny) = (2 * n + state0.len(), 3 * dim + force0.len() + 2, 6 + robot.n_cables());
    let mut point = vec![0.0; nx + nu];
    point[..n].copy_from_slice(alpha0);
    point[2 * n..nx].copy_from_slice(state0);
    put_reference(&mut point[nx..], r, force0);
    // rigid cables, RK4, no actuator limit: the tensions are the controller's (all >= f_min >= 0)
    let mut plant = Plant::new(robot, PlantOptions::default())?;
    let (mut next0, mut y0) = (vec![0.0; nx], vec![0.0; ny]);
    if let Some(i) = interrupt {
        i.begin(point.len() as u64 + 1); // the point itself, then a column per state and input
        i.advance(1);
    }
    let at_rest = sampled_map(
        robot,
        &mut plant,
        ctrl,
        &point[..nx],
        &point[nx..],
        (dim, force0.len()),
        f_ext0,
        (period, substeps),
        &mut next0,
        &mut y0,
        interrupt,
    )
    .and_then(|_| {
        let rate: Vec<f64> = next0.iter().zip(&point[..nx]).map(|(a, b)| (a - b) / period).collect();
        check_at_rest(&rate)
    });
    let jac = at_rest.and_then(|_| {
        central_differences(&point, nx + ny, eps, interrupt, |p, out| {
            let (x, u) = p.split_at(nx);
            let (next, y) = out.split_at_mut(nx);
            sampled_map(robot, &mut plant, ctrl, x, u, (dim, force0.len()), f_ext0, (period, substeps), next, y, interrupt)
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
    Ok(linearize_discrete_state_space(robot, ctrl, alpha0, state0, r, f_ext, period, substeps, eps, None)?.a)
}

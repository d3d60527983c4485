//! Time-domain simulation: the rigid-cable plant (seed 001 Eq. 1, seed 000
//! Eq. 5) integrated by RK4 at a fine step, a controller of [`crate::control`]
//! called at its own period with zero-order hold, a reference trajectory, and
//! an optional wall at the end effector (spring-damper with Coulomb friction).
//!
//! Divergence (non-finite state, a joint beyond the limit) stops the run and
//! is reported with the time and the reason.

use crate::control::{Controller, Measurement, Reference};
use crate::error::{check_vector, Error, Result};
use crate::robot::Robot;
use crate::trajectory::Trajectory;

/// A wall x = position (vertical), the workspace on the side given by
/// `normal_sign` (+1: the robot is at x > position, the wall on its left).
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    pub position: f64,
    pub normal_sign: f64,
    /// Contact stiffness [N/m] and damping [N s/m] (seed 000 §VI: finite stiffness).
    pub stiffness: f64,
    pub damping: f64,
    /// Coulomb friction coefficient along the wall.
    pub friction: f64,
}

/// Simulation settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Controller period [s] (1 ms by default).
    pub control_period: f64,
    /// Plant steps per control period.
    pub substeps: usize,
    /// Simulated time [s].
    pub duration: f64,
    pub wall: Option<Wall>,
    /// Constant force on the end effector (a user's hand) [N].
    pub user_force: Option<[f64; 2]>,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions { control_period: 1e-3, substeps: 10, duration: 1.0, wall: None, user_force: None }
    }
}

/// Time series of a run, one row per control period.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimLog {
    pub t: Vec<f64>,
    pub alpha: Vec<Vec<f64>>,
    pub alpha_dot: Vec<Vec<f64>>,
    /// End-effector pose [x, y, gamma].
    pub ee: Vec<[f64; 3]>,
    /// Reference position of the controlled coordinates.
    pub q_d: Vec<Vec<f64>>,
    pub tensions: Vec<Vec<f64>>,
    /// Force on the end effector (wall + user) [N].
    pub f_ext: Vec<[f64; 2]>,
    /// Some cable clamped at f_max during the step.
    pub saturated: Vec<bool>,
    pub in_contact: Vec<bool>,
    /// Why the run stopped early, if it did (time and reason).
    pub stopped: Option<(f64, String)>,
}

fn wall_force(wall: &Wall, ee: [f64; 3], ee_vel: [f64; 2]) -> [f64; 2] {
    let penetration = (wall.position - ee[0]) * wall.normal_sign;
    if penetration <= 0.0 {
        return [0.0, 0.0];
    }
    let normal = (wall.stiffness * penetration - wall.damping * ee_vel[0] * wall.normal_sign).max(0.0);
    // Coulomb friction, smoothed over 1 mm/s
    let tangential = -wall.friction * normal * (ee_vel[1] / 1e-3).tanh();
    [normal * wall.normal_sign, tangential]
}

/// One RK4 step of length h of the rigid-cable plant with the tensions held,
/// in place. `external(ws, alpha_dot)` gives the end-effector wrench
/// [f_x, f_y, m_z] from the evaluated workspace (constant, or a wall). Returns
/// the wrench at the start of the step. Shared by the simulation and the
/// sampled linearisation.
pub(crate) fn rk4_plant_step(
    robot: &Robot,
    ws: &mut crate::Workspace,
    alpha: &mut [f64],
    alpha_dot: &mut [f64],
    tensions: &[f64],
    h: f64,
    external: &dyn Fn(&crate::Workspace, &[f64]) -> [f64; 3],
) -> Result<[f64; 3]> {
    let n = alpha.len();
    let accel = |ws: &mut crate::Workspace, a: &[f64], v: &[f64], out: &mut [f64]| -> Result<[f64; 3]> {
        robot.update(ws, a, v)?;
        let fe = external(ws, v);
        robot.forward_dynamics_in(ws, tensions, Some(&fe), out)?;
        Ok(fe)
    };
    let (a0, v0) = (alpha.to_vec(), alpha_dot.to_vec());
    let stage = |c: f64, da: &[f64], dv: &[f64]| -> (Vec<f64>, Vec<f64>) {
        ((0..n).map(|i| a0[i] + c * da[i]).collect(), (0..n).map(|i| v0[i] + c * dv[i]).collect())
    };
    let mut k = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let f0 = accel(ws, &a0, &v0, &mut k[0])?;
    let (a1, v1) = stage(h / 2.0, &v0, &k[0]);
    accel(ws, &a1, &v1, &mut k[1])?;
    let (a2, v2) = stage(h / 2.0, &v1, &k[1]);
    accel(ws, &a2, &v2, &mut k[2])?;
    let (a3, v3) = stage(h, &v2, &k[2]);
    accel(ws, &a3, &v3, &mut k[3])?;
    for i in 0..n {
        alpha[i] = a0[i] + h / 6.0 * (v0[i] + 2.0 * v1[i] + 2.0 * v2[i] + v3[i]);
        alpha_dot[i] = v0[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
    }
    Ok(f0)
}

/// Runs the closed loop from (alpha0, alpha_dot = 0) following `trajectory`
/// (of the controlled coordinates, or of the joints for a joint-space law).
pub fn simulate(
    robot: &Robot,
    ctrl: &mut dyn Controller,
    trajectory: &Trajectory,
    force_reference: Option<&[f64]>,
    alpha0: &[f64],
    options: &SimOptions,
) -> Result<SimLog> {
    let n = robot.n_joints();
    check_vector("alpha0", alpha0, n)?;
    if !(options.control_period > 0.0 && options.duration > 0.0 && options.substeps > 0) {
        return Err(Error::input("simulation options", "control_period, duration and substeps must be > 0"));
    }
    let dim = trajectory.dim();
    let (mut q, mut qd, mut qdd) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
    let mut ws = robot.workspace();
    let (mut alpha, mut alpha_dot) = (alpha0.to_vec(), vec![0.0; n]);
    let mut log = SimLog::default();
    let steps = (options.duration / options.control_period).round() as usize;
    let h = options.control_period / options.substeps as f64;
    let mut f_ext = [0.0; 2];
    let external = |ws: &crate::Workspace, alpha_dot: &[f64]| -> [f64; 3] {
        let mut f = options.user_force.unwrap_or([0.0; 2]);
        if let Some(wall) = &options.wall {
            let mut v = [0.0; 2];
            for i in 0..n {
                v[0] += ws.jacobian[(0, i)] * alpha_dot[i];
                v[1] += ws.jacobian[(1, i)] * alpha_dot[i];
            }
            let fw = wall_force(wall, [ws.ee[0], ws.ee[1], ws.ee[2]], v);
            f = [f[0] + fw[0], f[1] + fw[1]];
        }
        [f[0], f[1], 0.0]
    };
    for step in 0..steps {
        let t = step as f64 * options.control_period;
        trajectory.eval_into(t, &mut q, &mut qd, &mut qdd);
        let m = Measurement { alpha: &alpha, alpha_dot: &alpha_dot, f_ext: Some(&f_ext) };
        let r = Reference { q: &q, q_dot: &qd, q_ddot: &qdd, force: force_reference };
        let tensions = match ctrl.step(&m, &r, options.control_period) {
            Ok(f) => f.to_vec(),
            Err(e) => {
                log.stopped = Some((t, format!("controller: {e}")));
                break;
            }
        };
        let d = ctrl.diagnostics();
        robot.update(&mut ws, &alpha, &alpha_dot)?;
        log.t.push(t);
        log.alpha.push(alpha.clone());
        log.alpha_dot.push(alpha_dot.clone());
        log.ee.push([ws.ee[0], ws.ee[1], ws.ee[2]]);
        log.q_d.push(q.clone());
        log.tensions.push(tensions.clone());
        log.f_ext.push(f_ext);
        log.saturated.push(d.saturated.iter().any(|s| *s));
        log.in_contact.push(d.in_contact);
        // plant: RK4 over the control period with the tensions held (zero-order hold)
        let mut failure = None;
        for _ in 0..options.substeps {
            match rk4_plant_step(robot, &mut ws, &mut alpha, &mut alpha_dot, &tensions, h, &external) {
                Ok(f) => f_ext = [f[0], f[1]],
                Err(e) => {
                    failure = Some(format!("plant: {e}"));
                    break;
                }
            }
            if let Some((i, a)) = alpha.iter().enumerate().find(|(_, a)| !a.is_finite() || a.abs() > std::f64::consts::PI) {
                failure = Some(format!("joint {i} left the workspace (alpha = {a:.3} rad)"));
                break;
            }
        }
        if let Some(reason) = failure {
            log.stopped = Some((t + options.control_period, reason));
            break;
        }
    }
    Ok(log)
}

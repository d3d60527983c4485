//! Stability of a spatial robot under task control, at rest and in steady rotation
//! (docs/spatial.rst): the closed loop's equilibrium, its linearisation and poles, and the maps
//! of the largest real part over the base rate Omega ([`omega_map`]) and over two outputs'
//! targets ([`target_map`], the task space).
//!
//! The closed loop: state s = (q, q_dot, z) with z the controller's integral, q_ddot from the
//! rigid-cable model under the controller's continuous output (no sampling), z_dot = r - y.
//! In steady rotation the reference of `psi` is Omega t (rate Omega) and the other outputs are
//! constant; when gravity lies along the base axis the model does not depend on psi, so in the
//! coordinates that turn with the reference (psi - Omega t) the loop is autonomous and the
//! steady rotation is an equilibrium of it (the other outputs must then turn with the base:
//! xl, yl, zl, or y along a vertical axis). Its linearisation is taken by central differences
//! of that vector field (steps scaled to each state), the poles are A's eigenvalues.
//!
//! The equilibrium: the configuration and the integral for which the outputs sit on their
//! targets and q_ddot = 0, by Newton's method on those equations (their Jacobian by central
//! differences too), from the tension-free relative equilibrium.

use nalgebra::{DMatrix, DVector};

use crate::math::central_differences;

use crate::control::{Reference, SpatialLaw, SpatialMeasurement};
use crate::error::{check_vector, Error, Result};
use crate::model::spatial::{SpatialData, SpatialRobot};
use crate::sim::SpatialWall;

/// The wall's force on the end effector at (q, q_dot), what the 3D force sensor measures.
fn wall_force(robot: &SpatialRobot, data: &mut SpatialData, wall: &SpatialWall, q: &[f64], v: &[f64]) -> Result<[f64; 3]> {
    robot.evaluate(data, q, v)?;
    let (p, p_dot) = crate::sim::spatial::end_effector_motion(data, v);
    let f = wall.force(&p, &p_dot);
    Ok([f.x, f.y, f.z])
}

/// The closed loop's equilibrium and its linearisation.
#[derive(Clone, Debug)]
pub struct SpatialLinearization {
    /// The base rate [rad/s].
    pub omega: f64,
    /// The equilibrium state q (psi = 0).
    pub q: Vec<f64>,
    /// The controller's integral there.
    pub integral: Vec<f64>,
    /// The tensions [N] and base torque [N m] that hold it.
    pub tensions: Vec<f64>,
    /// Base motor torque [N m].
    pub base_torque: f64,
    /// A of s_dot = A s, s = (q, q_dot, z).
    pub a: DMatrix<f64>,
    /// Its eigenvalues (real, imaginary parts).
    pub poles: Vec<(f64, f64)>,
}

impl SpatialLinearization {
    /// The largest real part of the poles.
    pub fn max_real_part(&self) -> f64 {
        self.poles.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The closed loop of one controller at one base rate.
struct Loop<'a> {
    robot: &'a SpatialRobot,
    data: SpatialData,
    controller: Box<dyn SpatialLaw + Send + Sync>,
    targets: Vec<f64>,
    omega: f64,
    psi_output: Option<usize>,
    /// A wall at the end effector (its force on the plant and on the force sensor) and the
    /// desired forces of a force law.
    wall: Option<SpatialWall>,
    desired_force: Vec<f64>,
}

impl Loop<'_> {
    /// s_dot at s = (q, q_dot, z), the reference at t = 0 (psi_d = 0, rate omega).
    fn field(&mut self, s: &[f64]) -> Result<Vec<f64>> {
        let (nd, m) = (self.robot.n_dof(), self.targets.len());
        let (q, v, z) = (&s[..nd], &s[nd..2 * nd], &s[2 * nd..]);
        let mut r_dot = vec![0.0; m];
        if let Some(k) = self.psi_output {
            r_dot[k] = self.omega;
        }
        self.controller.law_set_state(z)?;
        let force_reference = if self.controller.force_dim() > 0 { Some(&self.desired_force[..]) } else { None };
        let r = Reference { q: &self.targets, q_dot: &r_dot, q_ddot: &vec![0.0; m], force: force_reference };
        let sensed = match &self.wall {
            Some(w) => Some(wall_force(self.robot, &mut self.data, w, q, v)?),
            None => None,
        };
        let measurement = SpatialMeasurement { q, q_dot: v, force: sensed };
        self.controller.law_output(&measurement, &r)?;
        let (f, tau) = (self.controller.tensions().to_vec(), self.controller.base_torque());
        let a = crate::sim::spatial::acceleration(self.robot, &mut self.data, q, v, &f, tau, self.wall.as_ref())?;
        let mut z_dot = vec![0.0; z.len()];
        self.controller.law_state_derivative(&measurement, &r, &mut z_dot)?;
        let mut out = v.to_vec();
        if self.psi_output.is_some() {
            // in the coordinates turning with the reference: (psi - omega t)' = psi_dot - omega
            out[0] -= self.omega;
        }
        out.extend(a);
        out.extend(z_dot);
        Ok(out)
    }
}

/// The equilibrium of the closed loop of `controller` holding its outputs at `targets` (psi's
/// target is 0) with the base turning at `omega`, and its linearisation. `start`: a guess of
/// alpha (default: the tension-free relative equilibrium at omega).
pub fn linearize_spatial(
    robot: &SpatialRobot,
    controller: &dyn SpatialLaw,
    targets: &[f64],
    omega: f64,
    start: Option<&[f64]>,
) -> Result<SpatialLinearization> {
    if controller.law_robot() != robot {
        return Err(Error::input("controller", "its model is another robot than this one"));
    }
    if controller.force_dim() > 0 {
        return Err(Error::input("controller", "a force law's loop needs its wall: not linearised here"));
    }
    let (nd, nb, m, ns) = (robot.n_dof(), robot.base_dof(), controller.reference_dim(), controller.law_state().len());
    check_vector("targets", targets, m)?;
    if !omega.is_finite() {
        return Err(Error::input("omega", format!("must be finite, got {omega}")));
    }
    let psi_output = controller.psi_index();
    if let Some(k) = psi_output {
        if targets[k] != 0.0 {
            return Err(Error::input("targets", "the target of psi is 0 (the equilibrium is taken at psi = 0)"));
        }
    }
    if omega != 0.0 {
        let Some(base) = robot.base() else {
            return Err(Error::input("omega", "this robot has no base joint: only omega = 0"));
        };
        if psi_output.is_none() {
            return Err(Error::input("omega", "a steady rotation needs 'psi' among the outputs (its reference turns at omega)"));
        }
        if base.axis.cross(&robot.gravity()).norm() > 1e-12 * robot.gravity().norm().max(1.0) {
            return Err(Error::input("omega", "the base axis is not along gravity: a steady rotation is not a relative equilibrium"));
        }
        if !controller.turns_with_base() {
            return Err(Error::input("omega", "x and z turn with the base in steady rotation: use xl, yl, zl"));
        }
    }
    let mut lp = Loop {
        robot,
        data: robot.create_data(),
        controller: controller.boxed_law(),
        targets: targets.to_vec(),
        omega,
        psi_output,
        wall: None,
        desired_force: Vec::new(),
    };
    let alpha0 = match start {
        Some(s) => {
            check_vector("start", s, robot.n_joints())?;
            s.to_vec()
        }
        None => robot.relative_equilibrium(omega, 0.0, None)?.alpha,
    };
    // unknowns: q (psi fixed at 0 when psi is an output) and the integral z
    let free_psi = nb == 1 && psi_output.is_none();
    let first = if free_psi { 0 } else { nb };
    let mut x: Vec<f64> = Vec::new();
    if free_psi {
        x.push(0.0);
    }
    x.extend(&alpha0);
    x.extend(vec![0.0; ns]);
    let state_of = |x: &[f64]| -> Vec<f64> {
        let mut q = vec![0.0; nd];
        q[first..].copy_from_slice(&x[..nd - first]);
        let mut v = vec![0.0; nd];
        if nb == 1 {
            v[0] = omega;
        }
        let mut s = q;
        s.extend(v);
        s.extend(&x[nd - first..]);
        s
    };
    // equations: the outputs on their targets (psi's dropped when fixed), q_ddot = 0
    let residual = |lp: &mut Loop, x: &[f64]| -> Result<Vec<f64>> {
        let s = state_of(x);
        let f = lp.field(&s)?;
        let y = lp.controller.reference_values(&s[..nd], &s[nd..2 * nd])?;
        let mut out: Vec<f64> = (0..m).filter(|k| Some(*k) != psi_output).map(|k| y[k] - lp.targets[k]).collect();
        out.extend(&f[nd..2 * nd]);
        Ok(out)
    };
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut r = residual(&mut lp, &x)?;
    let mut converged = false;
    for _ in 0..60 {
        if norm(&r) < 1e-10 {
            converged = true;
            break;
        }
        let jac = central_differences(&x, r.len(), 1e-7, None, |x, out| {
            out.copy_from_slice(&residual(&mut lp, x)?);
            Ok(())
        })?;
        let Some(step) = jac.lu().solve(&DVector::from_column_slice(&r)) else {
            return Err(not_found(&mut lp, &state_of(&x), omega, "a singular Jacobian of the equilibrium's equations"));
        };
        let mut t = 1.0;
        loop {
            let trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, s)| a - t * s).collect();
            if let Ok(rt) = residual(&mut lp, &trial) {
                if norm(&rt) < norm(&r) {
                    x = trial;
                    r = rt;
                    break;
                }
            }
            t *= 0.5;
            if t < 1e-8 {
                return Err(not_found(&mut lp, &state_of(&x), omega, &format!("no descent (residual {:e})", norm(&r))));
            }
        }
    }
    if !converged {
        return Err(not_found(&mut lp, &state_of(&x), omega, &format!("no convergence (residual {:e})", norm(&r))));
    }
    let s0 = state_of(&x);
    lp.field(&s0)?;
    let (tensions, base_torque) = (lp.controller.tensions().to_vec(), lp.controller.base_torque());
    let a = central_differences(&s0, s0.len(), 1e-6, None, |s, out| {
        out.copy_from_slice(&lp.field(s)?);
        Ok(())
    })?;
    let eig = a.clone().complex_eigenvalues();
    let poles = eig.iter().map(|c| (c.re, c.im)).collect();
    Ok(SpatialLinearization { omega, q: s0[..nd].to_vec(), integral: s0[2 * nd..].to_vec(), tensions, base_torque, a, poles })
}

/// The equilibrium of the closed loop of `controller` against `wall` (the wall's force on the
/// plant and on the 3D force sensor) holding the reference `targets` with the desired forces
/// `desired_force` (the base at rest), and its linearisation: a force law's loop (PHFMC,
/// admittance) in contact. `start`: a state s = (q, q_dot, z) near the equilibrium (the end of a
/// run, say). The equilibrium: Newton's method on the whole vector field s_dot(s) = 0 (its
/// Jacobian by central differences), which is regular where no pole is at 0; the poles: the
/// eigenvalues of that Jacobian, A, at the root. In contact the wall's spring-damper is smooth
/// (the contact force > 0), so A is the loop's linearisation there.
pub fn linearize_spatial_contact(
    robot: &SpatialRobot,
    controller: &dyn SpatialLaw,
    wall: &SpatialWall,
    targets: &[f64],
    desired_force: &[f64],
    start: &[f64],
) -> Result<SpatialLinearization> {
    if controller.law_robot() != robot {
        return Err(Error::input("controller", "its model is another robot than this one"));
    }
    let (nd, m, ns) = (robot.n_dof(), controller.reference_dim(), controller.law_state().len());
    check_vector("targets", targets, m)?;
    check_vector("desired_force", desired_force, controller.force_dim())?;
    check_vector("start", start, 2 * nd + ns)?;
    let mut lp = Loop {
        robot,
        data: robot.create_data(),
        controller: controller.boxed_law(),
        targets: targets.to_vec(),
        omega: 0.0,
        psi_output: None,
        wall: Some(wall.clone()),
        desired_force: desired_force.to_vec(),
    };
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut x = start.to_vec();
    let mut r = lp.field(&x)?;
    let mut converged = false;
    for _ in 0..60 {
        if norm(&r) < 1e-9 {
            converged = true;
            break;
        }
        let jac = central_differences(&x, r.len(), 1e-7, None, |x, out| {
            out.copy_from_slice(&lp.field(x)?);
            Ok(())
        })?;
        let Some(step) = jac.lu().solve(&DVector::from_column_slice(&r)) else {
            return Err(not_found(&mut lp, &x, 0.0, "a singular Jacobian of the closed loop in contact"));
        };
        let mut t = 1.0;
        loop {
            let trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, s)| a - t * s).collect();
            if let Ok(rt) = lp.field(&trial) {
                if norm(&rt) < norm(&r) {
                    x = trial;
                    r = rt;
                    break;
                }
            }
            t *= 0.5;
            if t < 1e-8 {
                return Err(not_found(&mut lp, &x, 0.0, &format!("no descent (residual {:e})", norm(&r))));
            }
        }
    }
    if !converged {
        return Err(not_found(&mut lp, &x, 0.0, &format!("no convergence (residual {:e})", norm(&r))));
    }
    let (p, _) = {
        robot.evaluate(&mut lp.data, &x[..nd], &x[nd..2 * nd])?;
        crate::sim::spatial::end_effector_motion(&lp.data, &x[nd..2 * nd])
    };
    if wall.penetration(&p) <= 0.0 {
        return Err(Error::numerical("closed-loop equilibrium", "the equilibrium found is off the wall (no contact)"));
    }
    lp.field(&x)?;
    let (tensions, base_torque) = (lp.controller.tensions().to_vec(), lp.controller.base_torque());
    let a = central_differences(&x, x.len(), 1e-6, None, |s, out| {
        out.copy_from_slice(&lp.field(s)?);
        Ok(())
    })?;
    let eig = a.clone().complex_eigenvalues();
    let poles = eig.iter().map(|c| (c.re, c.im)).collect();
    Ok(SpatialLinearization { omega: 0.0, q: x[..nd].to_vec(), integral: x[2 * nd..].to_vec(), tensions, base_torque, a, poles })
}

/// Why Newton's method found no equilibrium: the limits the inputs reached at its last iterate
/// (the targets cannot be held within them), else the numerical reason.
fn not_found(lp: &mut Loop, s: &[f64], omega: f64, why: &str) -> Error {
    if lp.field(s).is_ok() {
        let c = &lp.controller;
        let (cables, base) = c.saturation();
        let at_max: Vec<String> =
            cables.iter().enumerate().filter(|(_, s)| **s).map(|(j, _)| lp.robot.planar().cables()[j].name.clone()).collect();
        if !at_max.is_empty() || base {
            let what = if at_max.is_empty() {
                "the base motor reaches its torque limit".to_string()
            } else {
                format!("cable(s) {} reach f_max", at_max.join(", "))
            };
            return Error::Infeasible { reason: format!("at omega = {omega} rad/s {what} before the targets are held ({why})") };
        }
    }
    Error::numerical("closed-loop equilibrium", format!("{why} at omega = {omega} rad/s"))
}

/// The largest real part of the closed loop's poles at each base rate of `omegas` (warm-started
/// from one rate to the next); `Err` entries where no equilibrium was found, with the reason.
pub fn omega_map(robot: &SpatialRobot, controller: &dyn SpatialLaw, targets: &[f64], omegas: &[f64]) -> Vec<Result<SpatialLinearization>> {
    let mut start: Option<Vec<f64>> = None;
    let nb = robot.base_dof();
    omegas
        .iter()
        .map(|&omega| {
            let lin = linearize_spatial(robot, controller, targets, omega, start.as_deref());
            if let Ok(l) = &lin {
                start = Some(l.q[nb..].to_vec());
            }
            lin
        })
        .collect()
}

/// The largest real part of the closed loop's poles over a grid of two of the outputs'
/// targets (task space), the others held at `targets`, with the base turning at `omega`:
/// `first` = (output index, values), `second` likewise; rows follow the first axis, each row
/// warm-started from its neighbour. `Err` cells say why no equilibrium was found there.
pub fn target_map(
    robot: &SpatialRobot,
    controller: &dyn SpatialLaw,
    targets: &[f64],
    first: (usize, &[f64]),
    second: (usize, &[f64]),
    omega: f64,
) -> Result<Vec<Vec<Result<f64>>>> {
    let m = controller.reference_dim();
    check_vector("targets", targets, m)?;
    for (k, values) in [first, second] {
        if k >= m {
            return Err(Error::input("axes", format!("output index {k} for {m} outputs")));
        }
        check_vector("axes", values, values.len())?;
    }
    if first.0 == second.0 {
        return Err(Error::input("axes", "the two axes must be two different outputs"));
    }
    let nb = robot.base_dof();
    let mut row_start: Option<Vec<f64>> = None;
    let mut rows = Vec::with_capacity(first.1.len());
    for &a in first.1 {
        let mut start = row_start.clone();
        let mut row = Vec::with_capacity(second.1.len());
        for (j, &b) in second.1.iter().enumerate() {
            let mut t = targets.to_vec();
            t[first.0] = a;
            t[second.0] = b;
            let lin = linearize_spatial(robot, controller, &t, omega, start.as_deref());
            let lin = match lin {
                Err(_) if start.is_some() => linearize_spatial(robot, controller, &t, omega, None),
                other => other,
            };
            row.push(lin.map(|l| {
                start = Some(l.q[nb..].to_vec());
                if j == 0 {
                    row_start = start.clone();
                }
                l.max_real_part()
            }));
        }
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Gains, SpatialOutput, SpatialTaskController, TaskLaw, TensionLimits};

    fn controller(robot: &SpatialRobot, outputs: &[SpatialOutput]) -> SpatialTaskController {
        let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
        SpatialTaskController::new(robot, TaskLaw::Pctc, outputs, Gains::from_omega(10.0, outputs.len()), limits).unwrap()
    }

    /// (psi, xl, yl) of the rest pose's end effector: the targets of the loops below.
    fn rest_point(robot: &SpatialRobot, c: &mut SpatialTaskController) -> [f64; 3] {
        let rest = robot.relative_equilibrium(0.0, 0.0, None).unwrap().alpha;
        let mut q = vec![0.0];
        q.extend(&rest);
        let y = c.task_values(&q, &[0.0; 5]).unwrap().0.to_vec();
        [0.0, y[1], y[2]]
    }

    /// At rest, the PCTC of the 4J3C robot on its base holding (psi, xl, yl) at its rest pose's
    /// point: the equilibrium holds with every cable taut, psi's designed triple pole at -omega
    /// is among the closed loop's poles (the base decouples from the bending in the chain's
    /// plane, and its row is exact), the loop is stable, and A predicts the simulated response
    /// to a small perturbation (exp(A t) against the closed loop sampled at 0.1 ms).
    #[test]
    fn the_loop_at_rest_holds_and_its_linearisation_predicts_a_perturbation() {
        use crate::control::trajectory::Trajectory;
        use crate::sim::spatial::{simulate_spatial, SpatialSimOptions};
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let outputs = [SpatialOutput::Psi, SpatialOutput::LocalX, SpatialOutput::LocalY];
        let mut c = controller(&robot, &outputs);
        let targets = rest_point(&robot, &mut c);
        let lin = linearize_spatial(&robot, &c, &targets, 0.0, None).unwrap();
        assert!(lin.tensions.iter().all(|f| *f >= 10.0 - 1e-9));
        let designed = lin.poles.iter().filter(|p| (p.0 + 10.0).abs() < 0.05 && p.1.abs() < 0.05).count();
        assert!(designed >= 3, "{:?}", lin.poles);
        assert!(lin.max_real_part() < 0.0, "{:?}", lin.poles);
        // the response to a perturbation of alpha_1 and psi_dot
        let (nd, ns) = (5, lin.a.nrows());
        let mut delta = DVector::zeros(ns);
        delta[1] = 1e-4;
        delta[nd] = 1e-3;
        let t = 0.3;
        let predicted = (&lin.a * t).exp() * &delta;
        let mut ctrl = c.clone();
        ctrl.set_state(&lin.integral).unwrap();
        let q0: Vec<f64> = (0..nd).map(|i| lin.q[i] + delta[i]).collect();
        let v0: Vec<f64> = (0..nd).map(|i| delta[nd + i]).collect();
        let options = SpatialSimOptions { duration: t, control_period: 1e-4, plant_step: 1e-4, spin: 0.0 };
        let log = simulate_spatial(&robot, &mut ctrl, &Trajectory::new(&targets).unwrap(), &q0, &v0, &options).unwrap();
        let (qt, vt) = (log.q.last().unwrap(), log.q_dot.last().unwrap());
        let scale = predicted.rows(0, 2 * nd).amax();
        for i in 0..nd {
            let (eq, ev) = (qt[i] - lin.q[i] - predicted[i], vt[i] - predicted[nd + i]);
            assert!(eq.abs() < 0.02 * scale && ev.abs() < 0.05 * scale, "state {i}: {eq:e} {ev:e} (scale {scale:e})");
        }
    }

    /// The map over two targets: finite cells around the rest pose's point agree with the
    /// single linearisation there, and a target out of reach is an `Err` cell.
    #[test]
    fn the_target_map_is_the_linearisation_cell_by_cell() {
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let outputs = [SpatialOutput::Psi, SpatialOutput::LocalX, SpatialOutput::LocalY];
        let mut c = controller(&robot, &outputs);
        let targets = rest_point(&robot, &mut c);
        let xs = [targets[1] - 0.01, targets[1], targets[1] + 0.01, 2.0];
        let ys = [targets[2] - 0.01, targets[2]];
        let map = target_map(&robot, &c, &targets, (1, &xs), (2, &ys), 0.0).unwrap();
        let single = linearize_spatial(&robot, &c, &targets, 0.0, None).unwrap().max_real_part();
        assert!((map[1][1].as_ref().unwrap() - single).abs() < 1e-6, "{:?} vs {single}", map[1][1]);
        assert!(map[..3].iter().flatten().all(|c| c.as_ref().is_ok_and(|v| *v < 0.0)), "{map:?}");
        assert!(map[3].iter().all(|c| c.is_err()));
        assert!(target_map(&robot, &c, &targets, (1, &xs), (1, &ys), 0.0).is_err());
    }

    /// In steady rotation the equilibrium is a relative one: the outputs in the turning frame
    /// hold while psi follows Omega t; the centrifugal load is carried by the cables, and a
    /// simulation started there stays there.
    #[test]
    fn the_steady_rotation_is_an_equilibrium_of_the_turning_loop() {
        use crate::control::trajectory::Trajectory;
        use crate::sim::spatial::{simulate_spatial, SpatialSimOptions};
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let outputs = [SpatialOutput::Psi, SpatialOutput::LocalX, SpatialOutput::LocalY];
        let mut c = controller(&robot, &outputs);
        let targets = rest_point(&robot, &mut c);
        let map = omega_map(&robot, &c, &targets, &[0.0, 1.0, 2.0]);
        let at_two = map[2].as_ref().unwrap();
        // simulate from that state: it stays (the closed loop with the controller sampled at 1 ms)
        let mut ctrl = c.clone();
        ctrl.set_state(&at_two.integral).unwrap();
        let traj = Trajectory::new(&targets).unwrap();
        let mut v0 = vec![0.0; 5];
        v0[0] = 2.0;
        let options = SpatialSimOptions { duration: 1.0, control_period: 1e-4, plant_step: 1e-4, spin: 2.0 };
        let log = simulate_spatial(&robot, &mut ctrl, &traj, &at_two.q, &v0, &options).unwrap();
        let last = log.outputs.last().unwrap();
        assert!((last[1] - targets[1]).abs() < 1e-4 && (last[2] - targets[2]).abs() < 1e-4, "{last:?} vs {targets:?}");
        assert!((log.q.last().unwrap()[0] - 2.0).abs() < 1e-3, "psi {}", log.q.last().unwrap()[0]);
        for l in map.iter() {
            let l = l.as_ref().unwrap();
            eprintln!("omega {}: max Re {:.4}, tensions {:?}, alpha {:?}", l.omega, l.max_real_part(), l.tensions, &l.q[1..]);
        }
    }
}

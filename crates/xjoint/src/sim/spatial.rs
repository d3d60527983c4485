//! The closed loop of a spatial robot ([`simulate_spatial`]): the rigid-cable plant (q_ddot from
//! the spatial model's forward dynamics, the motors' inertia reflected in M, the pivots' and the
//! base's viscous friction in d), a [`SpatialTaskController`] sampled every control period with
//! its inputs held (zero-order hold), classical RK4 steps in between; ideal sensors (the
//! controller measures q and q_dot).
//!
//! What the planar plant has and this one does not yet: elastic cables, motor dry friction
//! and its other laws, capstan friction, joint stops, quantised and filtered sensors, the
//! wall, the hand and obstacles (issue 29 lists them; `sim/plant.rs` is the planar plant).

use crate::control::trajectory::Trajectory;
use crate::control::{Reference, SpatialOutput, SpatialTaskController};
use crate::error::{check_vector, Error, Result};
use crate::model::spatial::{SpatialData, SpatialRobot};

/// The timing of a spatial run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialSimOptions {
    /// Length of the run [s].
    pub duration: f64,
    /// The controller's period [s].
    pub control_period: f64,
    /// The plant's RK4 step [s] (the control period is a whole number of steps).
    pub plant_step: f64,
    /// A steady base rotation added to the reference of the `psi` output: psi_d + spin t,
    /// psi_dot_d + spin [rad/s].
    pub spin: f64,
}

/// What a spatial run records, once per control period.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpatialLog {
    /// Time [s].
    pub t: Vec<f64>,
    /// State q = (psi, alpha) [rad].
    pub q: Vec<Vec<f64>>,
    /// Its rates [rad/s].
    pub q_dot: Vec<Vec<f64>>,
    /// The controlled coordinates.
    pub outputs: Vec<Vec<f64>>,
    /// Their reference.
    pub reference: Vec<Vec<f64>>,
    /// Cable tensions [N].
    pub tensions: Vec<Vec<f64>>,
    /// Base motor torque [N m].
    pub base_torque: Vec<f64>,
    /// End-effector position [m].
    pub ee: Vec<[f64; 3]>,
    /// Some input was clamped at its limit (a tension at f_max or the base torque).
    pub saturated: Vec<bool>,
}

/// Runs the closed loop from (q0, q_dot0) following `trajectory` (one coordinate per output of
/// the controller; held at its end).
pub fn simulate_spatial(
    robot: &SpatialRobot,
    controller: &mut SpatialTaskController,
    trajectory: &Trajectory,
    q0: &[f64],
    q_dot0: &[f64],
    options: &SpatialSimOptions,
) -> Result<SpatialLog> {
    if controller.robot() != robot {
        return Err(Error::input("controller", "its model is another robot than the simulated one"));
    }
    let (nd, m) = (robot.n_dof(), controller.outputs().len());
    check_vector("q0", q0, nd)?;
    check_vector("q_dot0", q_dot0, nd)?;
    if trajectory.dim() != m {
        return Err(Error::input("trajectory", format!("has {} coordinates; the controller controls {m}", trajectory.dim())));
    }
    let SpatialSimOptions { duration, control_period, plant_step, spin } = *options;
    for (name, v) in [("duration", duration), ("control_period", control_period), ("plant_step", plant_step)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::input(name, format!("must be > 0, got {v}")));
        }
    }
    if !spin.is_finite() {
        return Err(Error::input("spin", format!("must be finite, got {spin}")));
    }
    let psi_output = controller.outputs().iter().position(|o| *o == SpatialOutput::Psi);
    if spin != 0.0 && psi_output.is_none() {
        return Err(Error::input("spin", "a steady rotation needs 'psi' among the controller's outputs"));
    }
    let substeps = (control_period / plant_step).round().max(1.0) as usize;
    if ((substeps as f64) * plant_step - control_period).abs() > 1e-9 * control_period {
        return Err(Error::input(
            "plant_step",
            format!("the control period {control_period} s must be a whole number of plant steps ({plant_step} s)"),
        ));
    }
    let ticks = (duration / control_period).round() as usize;
    if ticks > crate::sim::MAX_LOG_ROWS {
        return Err(Error::input("duration", format!("{ticks} control periods exceed the log's {} rows", crate::sim::MAX_LOG_ROWS)));
    }
    let h = control_period / substeps as f64;
    let (mut q, mut v) = (q0.to_vec(), q_dot0.to_vec());
    let (mut r_q, mut r_qd, mut r_qdd) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let mut data = robot.create_data();
    let mut log = SpatialLog::default();
    for tick in 0..=ticks {
        let t = tick as f64 * control_period;
        trajectory.eval_into(t, &mut r_q, &mut r_qd, &mut r_qdd);
        if let Some(k) = psi_output {
            r_q[k] += spin * t;
            r_qd[k] += spin;
        }
        let r = Reference { q: &r_q, q_dot: &r_qd, q_ddot: &r_qdd, force: None };
        controller.step(&q, &v, &r, control_period)?;
        let (tensions, base_torque) = (controller.tensions().to_vec(), controller.base_torque());
        let (values, _) = controller.task_values(&q, &v)?;
        log.t.push(t);
        log.q.push(q.clone());
        log.q_dot.push(v.clone());
        log.outputs.push(values.to_vec());
        log.reference.push(r_q.clone());
        log.tensions.push(tensions.clone());
        log.base_torque.push(base_torque);
        log.saturated.push(controller.base_saturated() || controller.saturated().iter().any(|s| *s));
        robot.evaluate(&mut data, &q, &v)?;
        log.ee.push([data.ee_position.x, data.ee_position.y, data.ee_position.z]);
        if tick == ticks {
            break;
        }
        for _ in 0..substeps {
            rk4_step(robot, &mut data, &mut q, &mut v, &tensions, base_torque, h)?;
        }
    }
    Ok(log)
}

/// One classical RK4 step of the rigid-cable plant under constant inputs.
pub fn rk4_step(
    robot: &SpatialRobot,
    data: &mut SpatialData,
    q: &mut [f64],
    v: &mut [f64],
    tensions: &[f64],
    base_torque: f64,
    h: f64,
) -> Result<()> {
    let axpy = |x: &[f64], a: f64, y: &[f64]| -> Vec<f64> { x.iter().zip(y).map(|(x, y)| x + a * y).collect() };
    let a1 = robot.forward_dynamics(data, q, v, tensions, base_torque)?;
    let (q2, v2) = (axpy(q, h / 2.0, v), axpy(v, h / 2.0, &a1));
    let a2 = robot.forward_dynamics(data, &q2, &v2, tensions, base_torque)?;
    let (q3, v3) = (axpy(q, h / 2.0, &v2), axpy(v, h / 2.0, &a2));
    let a3 = robot.forward_dynamics(data, &q3, &v3, tensions, base_torque)?;
    let (q4, v4) = (axpy(q, h, &v3), axpy(v, h, &a3));
    let a4 = robot.forward_dynamics(data, &q4, &v4, tensions, base_torque)?;
    for i in 0..q.len() {
        q[i] += h / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        v[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::trajectory::Profile;
    use crate::control::{Gains, TaskLaw, TensionLimits};

    fn pick_and_place(law: TaskLaw, lower: f64, closer: f64) -> (SpatialLog, Vec<f64>) {
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let rest = robot.relative_equilibrium(0.0, 0.0, None).unwrap().alpha;
        let mut q0 = vec![0.0];
        q0.extend(&rest);
        let outputs = [SpatialOutput::X, SpatialOutput::Y, SpatialOutput::Z];
        let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
        let mut ctrl = SpatialTaskController::new(&robot, law, &outputs, Gains::from_omega(10.0, 3), limits).unwrap();
        let start = ctrl.task_values(&q0, &[0.0; 5]).unwrap().0.to_vec();
        // pick: 60 deg around the axis, 3 cm lower and 2 cm closer to it; place: back
        let radius = (start[0] * start[0] + start[2] * start[2]).sqrt() - closer;
        let angle0 = (-start[2]).atan2(start[0]);
        let pick = [radius * (angle0 + 60f64.to_radians()).cos(), start[1] - lower, -radius * (angle0 + 60f64.to_radians()).sin()];
        let mut traj = Trajectory::new(&start).unwrap();
        traj.pause(0.5)
            .unwrap()
            .move_to(&pick, 1.5, Profile::Quintic)
            .unwrap()
            .pause(0.5)
            .unwrap()
            .move_to(&start, 1.5, Profile::Quintic)
            .unwrap()
            .pause(0.5)
            .unwrap();
        let options = SpatialSimOptions { duration: traj.duration(), control_period: 1e-3, plant_step: 2e-4, spin: 0.0 };
        (simulate_spatial(&robot, &mut ctrl, &traj, &q0, &[0.0; 5], &options).unwrap(), pick.to_vec())
    }

    /// A 3D pick-and-place of the 4J3C robot on its base under PCTC on (x, y, z): the end
    /// effector follows the reference, the tensions stay in [f_min, f_max]. (The task CTC cannot
    /// keep every cable taut on this motion: its tension map's null vector has a component of
    /// -1.6e-3 against 0.4 and 0.9 already near the rest pose, where the planar robot's CTC sits
    /// on that boundary too; `ctc_and_pctc_in_the_turning_plane_are_the_planar_laws` checks it.)
    #[test]
    fn pick_and_place_in_3d_tracks_within_the_tension_bounds() {
        {
            let law = TaskLaw::Pctc;
            let (log, pick) = pick_and_place(law, 0.03, 0.02);
            let err = log
                .outputs
                .iter()
                .zip(&log.reference)
                .map(|(y, r)| ((y[0] - r[0]).powi(2) + (y[1] - r[1]).powi(2) + (y[2] - r[2]).powi(2)).sqrt());
            let errors: Vec<f64> = err.collect();
            let max = errors.iter().skip(500).fold(0.0f64, |m, e| m.max(*e));
            let mean = errors.iter().skip(500).sum::<f64>() / (errors.len() - 500) as f64;
            let (lo, hi) = log.tensions.iter().flatten().fold((f64::INFINITY, 0.0f64), |(lo, hi), f| (lo.min(*f), hi.max(*f)));
            let psi_max = log.q.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
            let at_pick = log.outputs[2500].clone();
            eprintln!("{law:?}: mean {mean:e} max {max:e} m; tensions [{lo}, {hi}]; psi max {psi_max}; at the pick {at_pick:?} vs {pick:?}; base torque max {}", log.base_torque.iter().fold(0.0f64, |m, t| m.max(t.abs())));
            assert!(max < 2e-3 && mean < 5e-4, "{law:?}: tracking error mean {mean:e}, max {max:e} m");
            assert!(lo >= 10.0 - 1e-9 && hi <= 92.3 + 1e-9, "{law:?}: tensions in [{lo}, {hi}]");
            assert!(psi_max > 0.9, "{law:?}: the base turned to the pick ({psi_max} rad)");
            assert!(!log.saturated.iter().any(|s| *s));
        }
    }

    /// At psi = 0 the 4J3C robot on its base is the planar robot in the x-y plane: with an error
    /// in that plane only, the spatial CTC and PCTC on (x, y, z) give the planar laws' tensions
    /// on (x, y) (the base eliminated, or its row exact), and no base torque at rest.
    #[test]
    fn ctc_and_pctc_in_the_turning_plane_are_the_planar_laws() {
        use crate::control::{Controller, Measurement, TaskController};
        use crate::model::Outputs;
        let spatial = SpatialRobot::preset("4j3c-spatial").unwrap();
        let planar = crate::presets::load("4j3c-force").unwrap();
        let rest = planar.rest_pose(None).unwrap().alpha;
        let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
        let mut q = vec![0.0];
        q.extend(&rest);
        let zero = vec![0.0; 5];
        for (law, error) in [(TaskLaw::Ctc, [0.0, 0.0]), (TaskLaw::Pctc, [0.0, 0.0]), (TaskLaw::Ctc, [2e-3, -1e-3])] {
            let outputs = [SpatialOutput::X, SpatialOutput::Y, SpatialOutput::Z];
            let mut ours = SpatialTaskController::new(&spatial, law, &outputs, Gains::from_omega(10.0, 3), limits.clone()).unwrap();
            let y = ours.task_values(&q, &zero).unwrap().0.to_vec();
            let target = [y[0] + error[0], y[1] + error[1], y[2]];
            let r = Reference { q: &target, q_dot: &[0.0; 3], q_ddot: &[0.0; 3], force: None };
            ours.output(&q, &zero, &r).unwrap();
            let mut theirs =
                TaskController::new(&planar, law, Outputs::parse("xy").unwrap(), Gains::from_omega(10.0, 2), limits.clone()).unwrap();
            let r2 = Reference { q: &target[..2], q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
            let f = theirs.output(&Measurement { alpha: &rest, alpha_dot: &[0.0; 4], f_ext: None }, &r2).unwrap().to_vec();
            for (a, b) in ours.tensions().iter().zip(&f) {
                assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{law:?}: {:?} vs {f:?}", ours.tensions());
            }
            assert!(ours.base_torque().abs() < 1e-9, "{law:?}: base torque {}", ours.base_torque());
        }
    }
}

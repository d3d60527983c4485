//! The closed loop of a spatial robot ([`simulate_spatial`], [`simulate_spatial_with`],
//! [`simulate_spatial_on`]): the plant ([`SpatialPlant`], `sim/spatial_plant.rs`: q_ddot from
//! the spatial model's forward dynamics, the pivots' and the base's viscous friction in d; with
//! the planar plant's options: rigid or elastic cables with the motors as states, the motors'
//! friction laws, capstan friction on the pulleys, the actuator limit, joint stops), a
//! controller ([`SpatialLaw`]: task CTC, PCTC, joint CTC, PHFMC, admittance) sampled every
//! control period with its inputs held (zero-order hold), classical RK4 steps in between; the
//! sensors ([`SpatialSensors`], `sim/spatial_sensors.rs`: the planar sensors' encoders,
//! filtered rates and force noise, a base encoder, a 3D force sensor; ideal by default).
//!
//! The wall ([`SpatialWall`]): a compliant plane of any orientation, a spring-damper along its
//! normal n acting on the end effector where it is behind the plane, penetration
//! e = (o - p) . n > 0: F = max(k e - c p_dot . n, 0) n (it pushes, never pulls; frictionless).
//! M q_dd + d = [tau_psi; Z f] + J_v^T F. The wall is passive: with E_w = k e^2 / 2 its stored
//! energy, F . p_dot + dE_w/dt = -c (p_dot . n)^2 in contact (the damping dissipates) and
//! -k e (p_dot . n) < 0 where the force is clamped at zero (leaving faster than the spring
//! relaxes), so the wall never gives the robot more energy than it stored.
//!
//! What the planar plant has and this one does not yet: wall friction, the hand (a user's
//! spring-damper at the end effector), obstacles (body contacts), the semi-implicit Euler
//! integrator, a sensor model other than the simulated robot (seed 003 Table 3) and a stop on
//! saturation (issue 29 lists them; `sim/plant.rs` and `sim/run.rs` are the planar ones).

use nalgebra::Vector3;

use crate::control::trajectory::Trajectory;
use crate::control::{Reference, SpatialLaw, SpatialMeasurement, WallFrame};
use crate::error::{check_vector, Error, Result};
use crate::model::spatial::{SpatialData, SpatialRobot};
use crate::sim::plant::PlantOptions;
use crate::sim::sensors::SensorOptions;
use crate::sim::spatial_plant::{generalised_forces_into, SpatialPlant};
use crate::sim::spatial_sensors::SpatialSensors;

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

/// A compliant plane wall at the end effector (see the module's text).
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialWall {
    /// The plane: a point on it, its normal (out of the wall, towards the robot), tangents.
    pub frame: WallFrame,
    /// Contact stiffness [N/m].
    pub stiffness: f64,
    /// Contact damping [N s/m].
    pub damping: f64,
}

impl SpatialWall {
    /// A wall through `frame`'s plane; errors on a negative or non-finite stiffness or damping.
    pub fn new(frame: WallFrame, stiffness: f64, damping: f64) -> Result<Self> {
        for (name, v) in [("wall.stiffness", stiffness), ("wall.damping", damping)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::input(name, format!("must be finite and >= 0, got {v}")));
            }
        }
        Ok(SpatialWall { frame, stiffness, damping })
    }

    /// The penetration e = (o - p) . n of the point p behind the plane [m] (negative in front).
    pub fn penetration(&self, p: &Vector3<f64>) -> f64 {
        (self.frame.point - p).dot(&self.frame.normal())
    }

    /// The wall's force on the end effector at p moving at p_dot [N], base frame.
    pub fn force(&self, p: &Vector3<f64>, p_dot: &Vector3<f64>) -> Vector3<f64> {
        let e = self.penetration(p);
        if e <= 0.0 {
            return Vector3::zeros();
        }
        let n = self.frame.normal();
        n * (self.stiffness * e - self.damping * p_dot.dot(&n)).max(0.0)
    }

    /// The energy its spring stores at p [J].
    pub fn stored_energy(&self, p: &Vector3<f64>) -> f64 {
        0.5 * self.stiffness * self.penetration(p).max(0.0).powi(2)
    }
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
    /// End-effector velocity [m/s].
    pub ee_velocity: Vec<[f64; 3]>,
    /// The force on the end effector (the 3D force sensor), base frame [N]; zero without a wall.
    pub force: Vec<[f64; 3]>,
    /// Some input was clamped at its limit (a tension at f_max or the base torque).
    pub saturated: Vec<bool>,
    /// The tensions in the plant's cables [N] (elastic: seed 003 Eq. 54; rigid: the commands less
    /// the motors' friction, clamped at zero).
    pub cable_tensions: Vec<Vec<f64>>,
    /// The cables' elongations x_c [m] (zero for rigid cables).
    pub elongation: Vec<Vec<f64>>,
    /// Some command was clamped by the plant's actuator limit.
    pub clamped: Vec<bool>,
    /// q and q_dot as the controller measured them (the sensors).
    pub q_measured: Vec<Vec<f64>>,
    /// q_dot as the controller measured it.
    pub q_dot_measured: Vec<Vec<f64>>,
    /// The force as the force sensor measured it (noise, filter) [N].
    pub force_measured: Vec<[f64; 3]>,
}

/// Runs the closed loop from (q0, q_dot0) following `trajectory` (one coordinate per reference
/// coordinate of the controller; held at its end), without a wall.
pub fn simulate_spatial(
    robot: &SpatialRobot,
    controller: &mut dyn SpatialLaw,
    trajectory: &Trajectory,
    q0: &[f64],
    q_dot0: &[f64],
    options: &SpatialSimOptions,
) -> Result<SpatialLog> {
    simulate_spatial_with(robot, controller, trajectory, q0, q_dot0, options, None, &[])
}

/// [`simulate_spatial`] with a wall at the end effector and the desired forces of a force law
/// (`desired_force`: `controller.force_dim()` values, held over the run; the PHFMC's normal force).
#[allow(clippy::too_many_arguments)]
pub fn simulate_spatial_with(
    robot: &SpatialRobot,
    controller: &mut dyn SpatialLaw,
    trajectory: &Trajectory,
    q0: &[f64],
    q_dot0: &[f64],
    options: &SpatialSimOptions,
    wall: Option<&SpatialWall>,
    desired_force: &[f64],
) -> Result<SpatialLog> {
    let plant = SpatialPlantOptions::default();
    simulate_spatial_on(robot, controller, trajectory, q0, q_dot0, options, &plant, wall, desired_force)
}

/// What the spatial closed loop's plant and sensors take beyond its timing: the planar plant's
/// options (cables, motor friction, actuator limit, joint stops: `sim/spatial_plant.rs`) and the
/// planar sensors' options (`sim/spatial_sensors.rs`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpatialPlantOptions {
    /// The plant: rigid or elastic cables, the motors' friction, f_max, joint stops (RK4 only).
    pub plant: PlantOptions,
    /// The sensors: encoders, filtered rates, the force sensor's noise and filter
    /// (`sim/spatial_sensors.rs`); the default is ideal.
    pub sensors: SensorOptions,
}

/// [`simulate_spatial_with`] on the plant and sensors of `plant_options` ([`SpatialPlant`]:
/// elastic cables, the motors' friction laws, capstan friction, f_max, joint stops;
/// [`SpatialSensors`]: encoders, filtered rates, the force sensor's noise and filter).
#[allow(clippy::too_many_arguments)]
pub fn simulate_spatial_on(
    robot: &SpatialRobot,
    controller: &mut dyn SpatialLaw,
    trajectory: &Trajectory,
    q0: &[f64],
    q_dot0: &[f64],
    options: &SpatialSimOptions,
    plant_options: &SpatialPlantOptions,
    wall: Option<&SpatialWall>,
    desired_force: &[f64],
) -> Result<SpatialLog> {
    if controller.law_robot() != robot {
        return Err(Error::input("controller", "its model is another robot than the simulated one"));
    }
    let (nd, m) = (robot.n_dof(), controller.reference_dim());
    check_vector("q0", q0, nd)?;
    check_vector("q_dot0", q_dot0, nd)?;
    check_vector("desired_force", desired_force, controller.force_dim())?;
    if trajectory.dim() != m {
        return Err(Error::input("trajectory", format!("has {} coordinates; the controller follows {m}", trajectory.dim())));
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
    let psi_output = controller.psi_index();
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
    let mut plant = SpatialPlant::new(robot, plant_options.plant.clone())?;
    plant.set_state(q0, q_dot0)?;
    let mut data = robot.create_data();
    if let Some(w) = wall {
        check_wall_step(plant.model_robot(), &mut data, w, q0, h)?;
    }
    check_plant_step(&mut plant, h)?;
    let mut derivative = vec![0.0; plant.state().len()];
    let mut sensors = SpatialSensors::new(robot, plant_options.sensors.clone(), control_period)?;
    let (nc, l0, ratio) = (robot.n_cables(), robot.drive.lengths_at_zero.clone(), robot.drive.drum_radius() / robot.drive.gear_ratio());
    let mut theta_true = vec![0.0; nc];
    let (mut r_q, mut r_qd, mut r_qdd) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let mut log = SpatialLog::default();
    let force_reference = if controller.force_dim() > 0 { Some(desired_force) } else { None };
    for tick in 0..=ticks {
        let t = tick as f64 * control_period;
        trajectory.eval_into(t, &mut r_q, &mut r_qd, &mut r_qdd);
        if let Some(k) = psi_output {
            r_q[k] += spin * t;
            r_qd[k] += spin;
        }
        // the sensors: the state, the motor encoders and the force on the end effector
        let (q, v) = (plant.q().to_vec(), plant.q_dot().to_vec());
        robot.evaluate(&mut data, &q, &v)?;
        let (p, p_dot) = end_effector_motion(&data, &v);
        let force = wall.map(|w| w.force(&p, &p_dot));
        match plant.motors() {
            Some((theta, _)) => theta_true.copy_from_slice(theta),
            // rigid cables: seed 003 Eq. 20
            None => (0..nc).for_each(|j| theta_true[j] = -(data.lengths[j] - l0[j]) / ratio),
        }
        let true_force = force.map_or([0.0; 3], |f| [f.x, f.y, f.z]);
        sensors.measure(robot, &data, &theta_true, true_force, plant.commands())?;
        let r = Reference { q: &r_q, q_dot: &r_qd, q_ddot: &r_qdd, force: force_reference };
        let measurement = SpatialMeasurement { q: &sensors.q, q_dot: &sensors.q_dot, force: force.map(|_| sensors.force) };
        controller.law_step(&measurement, &r, control_period)?;
        let base_torque = controller.base_torque();
        plant.set_commands(controller.tensions(), base_torque)?;
        // the cables' tensions at this instant under the new commands
        plant.derivative(wall, &mut derivative)?;
        log.t.push(t);
        log.outputs.push(controller.reference_values(&q, &v)?);
        log.q.push(q);
        log.q_dot.push(v);
        log.q_measured.push(sensors.q.clone());
        log.q_dot_measured.push(sensors.q_dot.clone());
        log.force_measured.push(sensors.force);
        log.reference.push(r_q.clone());
        log.tensions.push(controller.tensions().to_vec());
        log.base_torque.push(base_torque);
        log.saturated.push(controller.any_saturated());
        log.ee.push([p.x, p.y, p.z]);
        log.ee_velocity.push([p_dot.x, p_dot.y, p_dot.z]);
        log.force.push(force.map_or([0.0; 3], |f| [f.x, f.y, f.z]));
        log.cable_tensions.push(plant.tensions().to_vec());
        log.elongation.push(plant.elongation().to_vec());
        log.clamped.push(plant.clamped);
        if tick == ticks {
            break;
        }
        for _ in 0..substeps {
            plant.step(h, wall)?;
        }
    }
    Ok(log)
}

/// The plant's RK4 step must resolve its fastest modes at the start state (the elastic cables,
/// the motors' friction slope: [`SpatialPlant::fast_rates`]).
fn check_plant_step(plant: &mut SpatialPlant, h: f64) -> Result<()> {
    let (rate, omega) = plant.fast_rates()?;
    if rate == 0.0 && omega == 0.0 {
        return Ok(());
    }
    let limit = crate::sim::Integrator::Rk4.stable_step(rate, omega);
    if h > limit {
        return Err(Error::input(
            "plant_step",
            format!(
                "the plant step {h:.2e} s is above the RK4 stability limit {limit:.2e} s of the elastic cables or the motors' \
                 friction (damping rate {rate:.0} 1/s, frequency {omega:.0} rad/s at the start state)"
            ),
        ));
    }
    Ok(())
}

/// The end effector's position and velocity J_v q_dot from an evaluation.
pub(crate) fn end_effector_motion(data: &SpatialData, q_dot: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    let mut p_dot = Vector3::zeros();
    for (j, qd) in q_dot.iter().enumerate() {
        p_dot += data.jacobian.fixed_view::<3, 1>(0, j) * *qd;
    }
    (data.ee_position, p_dot)
}

/// The RK4 step must resolve the contact: the spring-damper on the end effector's inverse mass
/// along the normal at the start pose, w_n = n^T J_v M^-1 J_v^T n (frequency sqrt(k w_n), rate
/// c w_n), within [`crate::sim::Integrator::stable_step`].
fn check_wall_step(robot: &SpatialRobot, data: &mut SpatialData, wall: &SpatialWall, q0: &[f64], h: f64) -> Result<()> {
    robot.evaluate(data, q0, &vec![0.0; robot.n_dof()])?;
    let jn = data.jacobian.fixed_rows::<3>(0).transpose() * wall.frame.normal();
    let chol = data.mass.clone().cholesky().ok_or_else(|| Error::numerical("mass matrix", "not positive definite at q0"))?;
    let inverse_mass = jn.dot(&chol.solve(&jn));
    let (rate, omega) = (wall.damping * inverse_mass, (wall.stiffness * inverse_mass).sqrt());
    let limit = crate::sim::Integrator::Rk4.stable_step(rate, omega);
    if h > limit {
        return Err(Error::input(
            "plant_step",
            format!(
                "the plant step {h:.2e} s is above the RK4 stability limit {limit:.2e} s of the wall contact \
                 (damping rate {rate:.0} 1/s, frequency {omega:.0} rad/s at the start pose)"
            ),
        ));
    }
    Ok(())
}

/// q_ddot of the ideal rigid-cable plant with the wall's force on the end effector:
/// M q_dd = [tau; Z f] - d + J_v^T F.
pub(crate) fn acceleration(
    robot: &SpatialRobot,
    data: &mut SpatialData,
    q: &[f64],
    v: &[f64],
    tensions: &[f64],
    base_torque: f64,
    wall: Option<&SpatialWall>,
) -> Result<Vec<f64>> {
    crate::error::check_tensions("tensions", tensions, robot.n_cables())?;
    if !base_torque.is_finite() {
        return Err(Error::input("base_torque", format!("must be finite, got {base_torque}")));
    }
    robot.evaluate(data, q, v)?;
    let mut a = vec![0.0; robot.n_dof()];
    generalised_forces_into(robot, data, v, tensions, None, base_torque, wall, &mut a);
    data.solve_mass(&mut a)?;
    Ok(a)
}

/// One classical RK4 step of the ideal rigid-cable plant (the commands are the tensions, no
/// wall) under constant inputs: the stateless step of the C ABI. [`SpatialPlant`] with the
/// default options takes the same step (a test compares their bits).
pub fn rk4_step(
    robot: &SpatialRobot,
    data: &mut SpatialData,
    q: &mut [f64],
    v: &mut [f64],
    tensions: &[f64],
    base_torque: f64,
    h: f64,
) -> Result<()> {
    let wall = None;
    let axpy = |x: &[f64], a: f64, y: &[f64]| -> Vec<f64> { x.iter().zip(y).map(|(x, y)| x + a * y).collect() };
    let a1 = acceleration(robot, data, q, v, tensions, base_torque, wall)?;
    let (q2, v2) = (axpy(q, h / 2.0, v), axpy(v, h / 2.0, &a1));
    let a2 = acceleration(robot, data, &q2, &v2, tensions, base_torque, wall)?;
    let (q3, v3) = (axpy(q, h / 2.0, &v2), axpy(v, h / 2.0, &a2));
    let a3 = acceleration(robot, data, &q3, &v3, tensions, base_torque, wall)?;
    let (q4, v4) = (axpy(q, h, &v3), axpy(v, h, &a3));
    let a4 = acceleration(robot, data, &q4, &v4, tensions, base_torque, wall)?;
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
    use crate::control::{Gains, SpatialOutput, SpatialTaskController, TaskLaw, TensionLimits};

    /// The wall's spring is the negative gradient of its stored energy (central differences),
    /// zero in front of the plane, and its damping only ever reduces the push, never pulls.
    #[test]
    fn the_wall_force_is_its_energy_gradient_and_never_pulls() {
        let frame = WallFrame::new([0.1, 0.2, -0.3], [0.3, -1.0, 0.4], [1.0, 0.0, 0.0]).unwrap();
        let spring = SpatialWall::new(frame.clone(), 2e4, 0.0).unwrap();
        let n = frame.normal();
        let behind = frame.point - 3e-3 * n + Vector3::new(0.02, 0.0, -0.01).cross(&n);
        let h = 1e-7;
        let f = spring.force(&behind, &Vector3::zeros());
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            let grad = (spring.stored_energy(&(behind + e)) - spring.stored_energy(&(behind - e))) / (2.0 * h);
            assert!((f[k] + grad).abs() < 1e-6 * f.norm(), "force {f:?}, energy gradient {grad} along {k}");
        }
        assert_eq!(spring.force(&(frame.point + 1e-3 * n), &Vector3::zeros()), Vector3::zeros());
        let damped = SpatialWall::new(frame, 2e4, 1e3).unwrap();
        let leaving = damped.force(&behind, &(10.0 * n));
        assert_eq!(leaving, Vector3::zeros(), "leaving fast: clamped at zero, not pulling");
        let entering = damped.force(&behind, &(-0.01 * n));
        assert!((entering - f).dot(&n) > 0.0 && entering.cross(&n).norm() < 1e-12);
    }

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

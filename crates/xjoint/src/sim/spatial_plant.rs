//! The spatial plant ([`SpatialPlant`]): a spatial robot under held motor commands and base
//! torque, with the planar plant's options ([`PlantOptions`], `sim/plant.rs`) and the planar
//! laws called, not copied: rigid or elastic cables (seed 003 Eqs. 27-30, tension of Eq. 39 or
//! 54: [`ElasticCables::tension`]), the motors' friction in every law of `Robot::motor_friction`
//! (seed 003 Eq. 37, Stribeck, LuGre with its bristle states: `plant::motor_friction_force`),
//! capstan friction on the pulleys (`Robot::capstan_transmission_into`, when the description
//! has `friction.capstan_mu`), the pulleys' contact model (the in-plane part's Z and lengths),
//! the actuator limit f_max and joint stops ([`JointStop::torque`]), and the compliant wall at the
//! end effector ([`SpatialWall`]).
//!
//! State x = [q, q_dot, (theta, theta_dot), (z)]: q = (psi, alpha), the motors of elastic
//! cables, LuGre's bristle deflections (one per motor). With elastic cables the motors'
//! inertia leaves M (the robot side is Eq. 30's M_m) and each motor is
//! I_a theta_ddot = (r_d / R) (f - t_c - f_friction) (Eq. 29, the sign of Eq. 20: `plant.rs`);
//! with rigid cables the tension is the command less the motor's friction at
//! theta_dot = (R / r_d) Z^T q_dot, clamped at zero. The robot: M q_ddot + d = [tau_psi; Z_mu t_c]
//! + J_v^T F_wall + stops. Classical RK4 (the planar plant's semi-implicit Euler is not offered).

use nalgebra::DMatrix;

use crate::error::{all_finite, check_vector, Error, Result};
use crate::model::spatial::{SpatialData, SpatialRobot};
use crate::model::Sliding;
#[cfg(test)]
use crate::sim::plant::CableModel;
use crate::sim::plant::{motor_friction_force, ElasticCables, Integrator, PlantOptions};
use crate::sim::spatial::{end_effector_motion, SpatialWall};

/// The simulated spatial robot: model, options, state and buffers.
#[derive(Clone, Debug)]
pub struct SpatialPlant {
    /// The robot side: for elastic cables without the motors' inertia, else the robot itself.
    robot: SpatialRobot,
    options: PlantOptions,
    elastic: Option<ElasticCables>,
    f_max: f64,
    /// r_d / R [m/rad].
    ratio: f64,
    /// I_a of the described robot [kg m^2].
    motor_inertia: f64,
    /// Cable lengths at alpha = 0 (l_c0 of seed 003 Eq. 27).
    l0: Vec<f64>,
    data: SpatialData,
    x: Vec<f64>,
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
    commands: Vec<f64>,
    base_torque: f64,
    /// Cable tensions and elongations of the last derivative, and at the start of the last step.
    work_tensions: Vec<f64>,
    work_elongation: Vec<f64>,
    tensions: Vec<f64>,
    elongation: Vec<f64>,
    rhs: Vec<f64>,
    z_mu: Vec<f64>,
    /// Some command was clamped at the last [`SpatialPlant::set_commands`].
    pub clamped: bool,
}

impl SpatialPlant {
    /// The plant of `robot` with `options` (validated as the planar plant's, on the in-plane
    /// part), at q = 0, at rest, until [`SpatialPlant::set_state`]. Errors as
    /// [`crate::sim::Plant::new`] does, and on an integrator other than RK4.
    pub fn new(robot: &SpatialRobot, options: PlantOptions) -> Result<Self> {
        if options.integrator != Integrator::Rk4 {
            return Err(Error::input("integrator", "the spatial plant integrates by RK4 (\"rk4\")"));
        }
        let drive = &robot.drive;
        let (elastic, f_max) = options.validate(&robot.planar)?;
        let model = if elastic.is_some() {
            let mut spec = robot.spec().clone();
            spec.actuation.motor_inertia = 0.0;
            SpatialRobot::from_spec(spec)?
        } else {
            robot.clone()
        };
        let (nd, nc) = (robot.n_dof(), robot.n_cables());
        let len = 2 * nd + if elastic.is_some() { 2 * nc } else { 0 } + drive.motor_friction().states(nc);
        Ok(SpatialPlant {
            data: model.create_data(),
            ratio: drive.drum_radius() / drive.gear_ratio(),
            motor_inertia: drive.motor_inertia(),
            l0: drive.lengths_at_zero.clone(),
            robot: model,
            options,
            elastic,
            f_max,
            x: vec![0.0; len],
            k: [vec![0.0; len], vec![0.0; len], vec![0.0; len], vec![0.0; len]],
            stage: vec![0.0; len],
            commands: vec![0.0; nc],
            base_torque: 0.0,
            work_tensions: vec![0.0; nc],
            work_elongation: vec![0.0; nc],
            tensions: vec![0.0; nc],
            elongation: vec![0.0; nc],
            rhs: vec![0.0; nd],
            z_mu: vec![0.0; robot.n_joints() * nc],
            clamped: false,
        })
    }

    /// True for elastic cables (motor states in the plant state).
    pub fn is_elastic(&self) -> bool {
        self.elastic.is_some()
    }

    /// The robot the plant integrates (for elastic cables, without the motors' inertia).
    pub fn model_robot(&self) -> &SpatialRobot {
        &self.robot
    }

    /// Sets (q, q_dot); elastic cables get their motors where every elongation and its rate
    /// are zero (seed 003 Eq. 20, theta_dot = (R / r_d) Z^T q_dot); LuGre's bristles at rest.
    pub fn set_state(&mut self, q: &[f64], q_dot: &[f64]) -> Result<()> {
        let (nd, nc) = (self.robot.n_dof(), self.robot.n_cables());
        check_vector("q0", q, nd)?;
        check_vector("q_dot0", q_dot, nd)?;
        self.x.fill(0.0);
        self.x[..nd].copy_from_slice(q);
        self.x[nd..2 * nd].copy_from_slice(q_dot);
        self.robot.evaluate(&mut self.data, q, q_dot)?;
        if self.elastic.is_some() {
            for j in 0..nc {
                let zv: f64 = (0..nd).map(|i| self.data.z[(i, j)] * q_dot[i]).sum();
                self.x[2 * nd + j] = -(self.data.lengths[j] - self.l0[j]) / self.ratio;
                self.x[2 * nd + nc + j] = zv / self.ratio;
            }
        }
        self.tensions.fill(0.0);
        self.elongation.fill(0.0);
        Ok(())
    }

    /// Sets the whole state [q, q_dot, (theta, theta_dot), (z)] (its length: [`SpatialPlant::state`]'s).
    pub fn set_state_vector(&mut self, x: &[f64]) -> Result<()> {
        check_vector("state", x, self.x.len())?;
        self.x.copy_from_slice(x);
        Ok(())
    }

    /// The whole state [q, q_dot, (theta, theta_dot), (z)].
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// q = (psi, alpha) [rad].
    pub fn q(&self) -> &[f64] {
        &self.x[..self.robot.n_dof()]
    }

    /// q_dot [rad/s].
    pub fn q_dot(&self) -> &[f64] {
        let nd = self.robot.n_dof();
        &self.x[nd..2 * nd]
    }

    /// Motor angles and rates of elastic cables [rad, rad/s] (None for rigid cables).
    pub fn motors(&self) -> Option<(&[f64], &[f64])> {
        let (nd, nc) = (self.robot.n_dof(), self.robot.n_cables());
        self.elastic.as_ref().map(|_| (&self.x[2 * nd..2 * nd + nc], &self.x[2 * nd + nc..2 * nd + 2 * nc]))
    }

    /// Holds new motor commands, clamped to [0, f_max] (actuator saturation), and the base torque.
    pub fn set_commands(&mut self, commands: &[f64], base_torque: f64) -> Result<()> {
        check_vector("tensions", commands, self.robot.n_cables())?;
        if !base_torque.is_finite() {
            return Err(Error::input("base_torque", format!("must be finite, got {base_torque}")));
        }
        self.clamped = false;
        for (c, f) in self.commands.iter_mut().zip(commands) {
            let v = f.clamp(0.0, self.f_max);
            self.clamped |= v != *f;
            *c = v;
        }
        self.base_torque = base_torque;
        Ok(())
    }

    /// Motor commands held [N], after clamping.
    pub fn commands(&self) -> &[f64] {
        &self.commands
    }

    /// Cable tensions at the start of the last step (rigid: the clamped commands less friction).
    pub fn tensions(&self) -> &[f64] {
        &self.tensions
    }

    /// Cable elongations x_c at the start of the last step (zero for rigid cables).
    pub fn elongation(&self) -> &[f64] {
        &self.elongation
    }

    /// The evaluation of the last derivative (the robot side's model).
    pub fn data(&self) -> &SpatialData {
        &self.data
    }

    /// The state derivative at the current state into `out`, and the tensions there into
    /// [`SpatialPlant::tensions`] (what a log records at a control instant).
    pub fn derivative(&mut self, wall: Option<&SpatialWall>, out: &mut [f64]) -> Result<()> {
        check_vector("out", out, self.x.len())?;
        let x = self.x.clone();
        self.derivative_at(&x, wall, out)?;
        self.tensions.copy_from_slice(&self.work_tensions);
        self.elongation.copy_from_slice(&self.work_elongation);
        Ok(())
    }

    /// The time derivative of the state `x` with the inputs held.
    fn derivative_at(&mut self, x: &[f64], wall: Option<&SpatialWall>, out: &mut [f64]) -> Result<()> {
        let robot = &self.robot;
        let (nd, nb, n, nc) = (robot.n_dof(), robot.base_dof(), robot.n_joints(), robot.n_cables());
        let (q, v) = (&x[..nd], &x[nd..2 * nd]);
        robot.evaluate(&mut self.data, q, v)?;
        let data = &mut self.data;
        let drive = &robot.drive;
        // LuGre's bristle deflections, after the other states
        let bristles = x.len() - drive.motor_friction().states(nc);
        out[bristles..].fill(0.0); // held when the plant runs without motor friction
        for j in 0..nc {
            // Z^T q_dot = -l_dot: the cable's reeling-in speed
            let zv: f64 = (0..nd).map(|i| data.z[(i, j)] * v[i]).sum();
            let mut f = self.commands[j];
            match &self.elastic {
                None => {
                    if self.options.motor_friction {
                        // rigid cable: theta_dot = (R/r_d) Z^T q_dot (seed 003 Eq. 21); f - f_friction (Eq. 32, x_c = 0)
                        f -= motor_friction_force(drive, j, zv / self.ratio, x, out, bristles);
                    }
                    // a cable pulls only: friction larger than the command leaves it slack
                    self.work_tensions[j] = f.max(0.0);
                    self.work_elongation[j] = 0.0;
                }
                Some(el) => {
                    let (theta, theta_dot) = (x[2 * nd + j], x[2 * nd + nc + j]);
                    // elongation and its rate (seed 003 Eq. 27 with the sign of Eq. 20, `plant.rs`)
                    let xc = data.lengths[j] - self.l0[j] + self.ratio * theta;
                    let xc_dot = -zv + self.ratio * theta_dot;
                    let t = el.tension(j, xc, xc_dot).ok_or_else(|| {
                        Error::numerical(
                            "cable tension",
                            format!("cable {j}: elongation {xc:.4e} m reached 1/lambda (seed 003 Eq. 54 has no finite tension)"),
                        )
                    })?;
                    self.work_tensions[j] = t;
                    self.work_elongation[j] = xc;
                    if self.options.motor_friction {
                        f -= motor_friction_force(drive, j, theta_dot, x, out, bristles);
                    }
                    // motor: I_a theta_ddot = (r_d/R) (f - t_c - f_friction) (Eq. 29)
                    out[2 * nd + j] = theta_dot;
                    out[2 * nd + nc + j] = self.ratio * (f - t) / self.motor_inertia;
                }
            }
        }
        // M q_ddot + d = [tau; Z t_c] + J_v^T F + stops; capstan friction on the pulleys: Z_mu t_c
        let capstan = if drive.has_capstan() {
            drive.capstan_transmission_into(&mut self.z_mu, data.planar.z.as_slice(), &q[nb..], &v[nb..], Sliding::Velocity)?;
            Some(&self.z_mu[..])
        } else {
            None
        };
        generalised_forces_into(robot, data, v, &self.work_tensions, capstan, self.base_torque, wall, &mut self.rhs);
        for stop in &self.options.joint_stops {
            self.rhs[nb + stop.joint] += stop.torque(q[nb + stop.joint], v[nb + stop.joint]);
        }
        debug_assert_eq!(n, robot.n_joints());
        data.solve_mass(&mut self.rhs)?;
        out[..nd].copy_from_slice(v);
        out[nd..2 * nd].copy_from_slice(&self.rhs);
        if !all_finite(out) {
            return Err(Error::numerical("plant state derivative", "non-finite value"));
        }
        Ok(())
    }

    /// One classical RK4 step of length h with the inputs held.
    pub fn step(&mut self, h: f64, wall: Option<&SpatialWall>) -> Result<()> {
        let len = self.x.len();
        let [mut k0, mut k1, mut k2, mut k3] = std::mem::take(&mut self.k);
        let mut stage = std::mem::take(&mut self.stage);
        let x = self.x.clone();
        let result = (|| -> Result<()> {
            self.derivative_at(&x, wall, &mut k0)?;
            self.tensions.copy_from_slice(&self.work_tensions);
            self.elongation.copy_from_slice(&self.work_elongation);
            for i in 0..len {
                stage[i] = x[i] + 0.5 * h * k0[i];
            }
            self.derivative_at(&stage, wall, &mut k1)?;
            for i in 0..len {
                stage[i] = x[i] + 0.5 * h * k1[i];
            }
            self.derivative_at(&stage, wall, &mut k2)?;
            for i in 0..len {
                stage[i] = x[i] + h * k2[i];
            }
            self.derivative_at(&stage, wall, &mut k3)?;
            for i in 0..len {
                self.x[i] += h / 6.0 * (k0[i] + 2.0 * k1[i] + 2.0 * k2[i] + k3[i]);
            }
            Ok(())
        })();
        self.k = [k0, k1, k2, k3];
        self.stage = stage;
        result
    }

    /// The fastest rates the explicit step must resolve at the current pose, (damping rate
    /// [1/s], frequency [rad/s]): with elastic cables the robot side's lambda_max(M_m^-1 Z C Z^T)
    /// for C the cables' damping and stiffness (at the largest tension, as the planar plant's
    /// `fast_rates`) and each motor's (r_d/R)^2 c / I_a, k (r_d/R)^2 / I_a on a fixed cable; the
    /// motors' friction slope ([`crate::model::friction::MotorFriction::max_slope`]) on the
    /// motor (elastic) or through Z on the robot (rigid). (0, 0) when nothing is stiff.
    pub fn fast_rates(&mut self) -> Result<(f64, f64)> {
        let (nd, nc, ratio) = (self.robot.n_dof(), self.robot.n_cables(), self.ratio);
        let (q, v) = (self.x[..nd].to_vec(), self.x[nd..2 * nd].to_vec());
        self.robot.evaluate(&mut self.data, &q, &v)?;
        let (mut rate, mut omega) = (0.0f64, 0.0f64);
        let drive = &self.robot.drive;
        let slope: Option<Vec<f64>> = if self.options.motor_friction {
            (0..nc).map(|j| drive.motor_friction().max_slope(j, drive.f_s()[j], drive.c_s())).collect()
        } else {
            None
        };
        match &self.elastic {
            Some(e) => {
                let t_max = if self.f_max.is_finite() { Some(self.f_max) } else { self.robot.planar.f_max() };
                let stiffening: Vec<f64> = (0..nc).map(|j| 1.0 + e.lambda[j] * t_max.unwrap_or(0.0) / e.k[j]).collect();
                let damping: Vec<f64> = (0..nc).map(|j| e.c_a[j] * stiffening[j]).collect();
                let stiffness: Vec<f64> = (0..nc).map(|j| e.k[j] * stiffening[j] * stiffening[j]).collect();
                rate = rate.max(self.largest_eigenvalue(&damping)?);
                omega = omega.max(self.largest_eigenvalue(&stiffness)?.max(0.0).sqrt());
                let to_motor = ratio * ratio / self.motor_inertia;
                for j in 0..nc {
                    rate = rate.max(damping[j] * to_motor);
                    omega = omega.max((stiffness[j] * to_motor).sqrt());
                    if let Some(s) = &slope {
                        rate = rate.max(ratio * s[j] / self.motor_inertia);
                    }
                }
            }
            None => {
                if let Some(s) = &slope {
                    let per_length: Vec<f64> = s.iter().map(|c| c / ratio).collect();
                    rate = rate.max(self.largest_eigenvalue(&per_length)?);
                }
            }
        }
        Ok((rate, omega))
    }

    /// lambda_max(M^-1 Z diag(c) Z^T) at the last evaluation (real: similar to a symmetric
    /// positive semi-definite matrix).
    fn largest_eigenvalue(&mut self, c: &[f64]) -> Result<f64> {
        let nd = self.robot.n_dof();
        let z = self.data.z.clone();
        let mut a = DMatrix::zeros(nd, nd);
        let mut column = vec![0.0; nd];
        for k in 0..nd {
            for (i, slot) in column.iter_mut().enumerate() {
                *slot = (0..c.len()).map(|j| z[(i, j)] * c[j] * z[(k, j)]).sum();
            }
            self.data.solve_mass(&mut column)?;
            a.set_column(k, &nalgebra::DVector::from_column_slice(&column));
        }
        Ok(a.complex_eigenvalues().iter().map(|v| v.norm()).fold(0.0, f64::max))
    }
}

/// The generalised forces [tau_psi; Z_mu t] - d + J_v^T F(wall) at the evaluation in `data`
/// (q_dot = `v`) into `rhs`: `z_mu` (n x n_cables, column-major, the alpha rows) in place of Z
/// when capstan friction is on. The ideal rigid plant (`spatial::acceleration`) and
/// [`SpatialPlant`] share it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn generalised_forces_into(
    robot: &SpatialRobot,
    data: &SpatialData,
    v: &[f64],
    tensions: &[f64],
    z_mu: Option<&[f64]>,
    base_torque: f64,
    wall: Option<&SpatialWall>,
    rhs: &mut [f64],
) {
    let (nb, n) = (robot.base_dof(), robot.n_joints());
    for (r, d) in rhs.iter_mut().zip(data.bias.iter()) {
        *r = -d;
    }
    if nb == 1 {
        rhs[0] += base_torque;
    }
    for (j, t) in tensions.iter().enumerate() {
        match z_mu {
            Some(z) => (0..n).for_each(|i| rhs[nb + i] += z[j * n + i] * t),
            None => (0..n).for_each(|i| rhs[nb + i] += data.z[(nb + i, j)] * t),
        }
    }
    if let Some(w) = wall {
        let (p, p_dot) = end_effector_motion(data, v);
        let f = w.force(&p, &p_dot);
        for (i, r) in rhs.iter_mut().enumerate() {
            *r += data.jacobian[(0, i)] * f.x + data.jacobian[(1, i)] * f.y + data.jacobian[(2, i)] * f.z;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::spec::{ElasticitySpec, PerItem, RobotSpec};
    use crate::model::Robot;
    use crate::sim::plant::{JointStop, Plant};
    use crate::sim::spatial::rk4_step;

    /// The motors' friction laws of the tests: Eq. 37, Stribeck, LuGre (sigma_1 = 0 keeps its
    /// bristles passive with the storage sigma_0 z^2 / 2 alone).
    fn with_motor_law(mut spec: RobotSpec, law: &str) -> RobotSpec {
        spec.friction.f_s = Some(PerItem::Same(2.0));
        if law != "atan" {
            spec.friction.motor_model = Some(law.to_string());
            spec.friction.f_breakaway = Some(PerItem::Same(3.0));
            spec.friction.stribeck_velocity = Some(2.0);
            spec.friction.motor_viscous = Some(PerItem::Same(0.01));
        }
        if law == "lugre" {
            spec.friction.lugre_sigma0 = Some(PerItem::Same(500.0));
        }
        spec
    }

    fn elastic_spec(mut spec: RobotSpec, k: f64, c_a: f64) -> RobotSpec {
        spec.elasticity = Some(ElasticitySpec { k: PerItem::Same(k), lambda: PerItem::Same(0.0), c_a: PerItem::Same(c_a) });
        spec
    }

    fn elastic_options(robot: &Robot, motor_friction: bool) -> PlantOptions {
        PlantOptions { cables: CableModel::Elastic(ElasticCables::from_robot(robot, false).unwrap()), motor_friction, ..Default::default() }
    }

    /// A deterministic spread of numbers in [-1, 1] (no dependency on a random crate).
    fn spread(i: usize) -> f64 {
        ((i as f64 * 12.9898).sin() * 43758.5453).fract()
    }

    /// The plant's energy with its inputs held: kinetic + gravity + joint springs, the base
    /// torque's potential -tau psi and the commands' potential: f . l on rigid cables; on
    /// elastic ones (lambda = 0) the motors' kinetic energy, the cables' springs k x^2 / 2 when
    /// taut and the commands' potential on the motors -(r_d/R) f theta.
    fn held_input_energy(plant: &SpatialPlant, f: &[f64], tau: f64) -> f64 {
        let robot = plant.model_robot();
        let mut data = robot.create_data();
        robot.evaluate(&mut data, plant.q(), plant.q_dot()).unwrap();
        let mut e = data.kinetic_energy + data.potential_energy - tau * plant.q()[0];
        // the joint stops' springs (their damping only dissipates)
        let nb = robot.base_dof();
        for stop in &plant.options.joint_stops {
            let a = plant.q()[nb + stop.joint];
            let beyond = (a - stop.upper).max(0.0) + (stop.lower - a).max(0.0);
            e += 0.5 * stop.stiffness * beyond * beyond;
        }
        match plant.motors() {
            None => e += (0..f.len()).map(|j| f[j] * data.lengths[j]).sum::<f64>(),
            Some((theta, theta_dot)) => {
                let k = &plant.elastic.as_ref().unwrap().k;
                for j in 0..f.len() {
                    let x = data.lengths[j] - plant.l0[j] + plant.ratio * theta[j];
                    e += 0.5 * plant.motor_inertia * theta_dot[j].powi(2) + 0.5 * k[j] * x.max(0.0).powi(2) - plant.ratio * f[j] * theta[j];
                }
            }
        }
        e
    }

    /// With the default options the plant's step is the ideal rigid plant's RK4 step, bit for bit.
    #[test]
    fn the_default_plant_takes_the_ideal_rk4_step() {
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let mut plant = SpatialPlant::new(&robot, PlantOptions::default()).unwrap();
        let (mut q, mut v) = (vec![0.2, 0.1, -0.05, 0.15, 0.1], vec![0.8, -0.3, 0.2, 0.1, -0.4]);
        plant.set_state(&q, &v).unwrap();
        let f = [30.0, 20.0, 25.0];
        plant.set_commands(&f, 0.3).unwrap();
        let mut data = robot.create_data();
        for _ in 0..20 {
            plant.step(1e-4, None).unwrap();
            rk4_step(&robot, &mut data, &mut q, &mut v, &f, 0.3, 1e-4).unwrap();
        }
        assert_eq!(plant.q(), &q[..]);
        assert_eq!(plant.q_dot(), &v[..]);
    }

    /// A spatial robot in the plane (every phi = 0, no base) is the planar robot: its plant,
    /// with elastic cables or rigid ones and each motor friction law, gives the planar plant's
    /// trajectory under the same commands (the strongest independent check: the planar plant
    /// is a separate dynamics, composite bodies in the plane).
    #[test]
    fn a_planar_spatial_robot_follows_the_planar_plant() {
        let base = crate::presets::load("3x-fully-actuated").unwrap().spec().clone();
        for law in ["atan", "stribeck", "lugre"] {
            for elastic in [false, true] {
                let planar = Robot::from_spec(elastic_spec(with_motor_law(base.clone(), law), 5000.0, 5.0)).unwrap();
                let spatial = SpatialRobot::from_planar(&planar).unwrap();
                let stops = vec![JointStop { joint: 1, lower: -0.05, upper: 0.05, stiffness: 50.0, damping: 0.5 }];
                let mut options =
                    if elastic { elastic_options(&planar, true) } else { PlantOptions { motor_friction: true, ..Default::default() } };
                options.joint_stops = stops;
                options.f_max = Some(60.0);
                let mut theirs = Plant::new(&planar, options.clone()).unwrap();
                let mut ours = SpatialPlant::new(&spatial, options).unwrap();
                let alpha0 = [0.1, -0.05, 0.08];
                theirs.set_rest(&alpha0).unwrap();
                ours.set_state(&alpha0, &[0.0; 3]).unwrap();
                let h = if elastic { 2e-5 } else { 1e-4 };
                for step in 0..3000 {
                    if step % 300 == 0 {
                        let f: Vec<f64> = (0..4).map(|j| 40.0 + 25.0 * spread(step + 7 * j)).collect();
                        theirs.set_commands(&f).unwrap();
                        ours.set_commands(&f, 0.0).unwrap();
                    }
                    theirs.step(h, &mut |_: &crate::model::Data, _: &[f64]| [0.0; 3]).unwrap();
                    ours.step(h, None).unwrap();
                }
                let (a, b) = (theirs.state(), ours.state());
                assert_eq!(a.len(), b.len());
                let scale = a.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                let gap = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
                eprintln!("{law}, elastic {elastic}: largest state difference {gap:.2e} (scale {scale:.2e})");
                for (i, (x, y)) in a.iter().zip(b).enumerate() {
                    assert!((x - y).abs() < 1e-9 * scale, "{law}, elastic {elastic}: state {i}: planar {x}, spatial {y}");
                }
                assert!(a[..3].iter().zip(&alpha0).any(|(x, y)| (x - y).abs() > 1e-3), "{law}: the robot moved");
            }
        }
    }

    /// Friction never creates energy: from random states of the spatial 4J3C robot (on its
    /// base, planes turned), with held commands and base torque, the energy including the
    /// inputs' potentials (and LuGre's bristles, sigma_0 z^2 / 2 at the cable) never rises over
    /// a run, for each motor law, with capstan friction on the pulleys and a joint stop.
    #[test]
    fn friction_never_creates_energy_in_the_spatial_plant() {
        let mut base = SpatialRobot::preset("4j3c-spatial").unwrap().spec().clone();
        base.spatial.as_mut().unwrap().joint_planes_deg = PerItem::Each(vec![0.0, 30.0, -45.0, 90.0]);
        for law in ["atan", "stribeck", "lugre"] {
            for capstan in [false, true] {
                let mut spec = with_motor_law(base.clone(), law);
                if capstan {
                    spec.friction.capstan_mu = Some(PerItem::Same(0.15));
                }
                let robot = SpatialRobot::from_spec(spec).unwrap();
                assert_eq!(robot.drive.has_capstan(), capstan);
                let stops = vec![JointStop { joint: 2, lower: -0.1, upper: 0.1, stiffness: 30.0, damping: 0.2 }];
                let options = PlantOptions { motor_friction: true, joint_stops: stops, ..Default::default() };
                for trial in 0..3 {
                    let mut plant = SpatialPlant::new(&robot, options.clone()).unwrap();
                    let q: Vec<f64> = (0..5).map(|i| 0.2 * spread(100 * trial + i)).collect();
                    let v: Vec<f64> = (0..5).map(|i| 2.0 * spread(100 * trial + i + 50)).collect();
                    plant.set_state(&q, &v).unwrap();
                    let f: Vec<f64> = (0..3).map(|j| 40.0 + 10.0 * spread(trial + 11 * j)).collect();
                    let tau = 0.2 * spread(trial + 3);
                    plant.set_commands(&f, tau).unwrap();
                    let bristles = |p: &SpatialPlant| -> f64 {
                        if law != "lugre" {
                            return 0.0;
                        }
                        let z = &p.state()[10..];
                        z.iter().map(|z| 0.5 * 500.0 * z * z * p.ratio).sum()
                    };
                    let mut e = held_input_energy(&plant, &f, tau) + bristles(&plant);
                    let e0 = e;
                    for _ in 0..3000 {
                        plant.step(5e-5, None).unwrap();
                        let next = held_input_energy(&plant, &f, tau) + bristles(&plant);
                        assert!(next <= e + 1e-9 * (1.0 + e.abs()), "{law}, capstan {capstan}: energy rose from {e} to {next}");
                        e = next;
                    }
                    assert!(e < e0 - 1e-4, "{law}, capstan {capstan}: the friction dissipated ({e0} -> {e})");
                }
            }
        }
    }

    /// Capstan friction on the pulleys in 3D: at random states the power the motors give the
    /// cables, t . Z^T q_dot, is the joints' power q_dot . Z_mu t plus the pulleys' losses,
    /// which are never negative (the 4J3C robot on its base with its joints' planes turned;
    /// the neck's tendons run on guides, over no pulley, so it has no capstan friction).
    #[test]
    fn capstan_losses_are_never_negative_in_3d() {
        let mut spec = SpatialRobot::preset("4j3c-spatial").unwrap().spec().clone();
        spec.spatial.as_mut().unwrap().joint_planes_deg = PerItem::Each(vec![0.0, 45.0, 90.0, -30.0]);
        spec.friction.capstan_mu = Some(PerItem::Same(0.2));
        let robot = SpatialRobot::from_spec(spec).unwrap();
        assert!(robot.drive.has_capstan());
        let (nd, nb, n, nc) = (robot.n_dof(), robot.base_dof(), robot.n_joints(), robot.n_cables());
        let mut data = robot.create_data();
        let mut z_mu = vec![0.0; n * nc];
        let mut losses = 0;
        for trial in 0..200 {
            let q: Vec<f64> = (0..nd).map(|i| 0.3 * spread(trial * 31 + i)).collect();
            let v: Vec<f64> = (0..nd).map(|i| 1.5 * spread(trial * 31 + i + 17)).collect();
            let t: Vec<f64> = (0..nc).map(|j| 20.0 + 15.0 * spread(trial * 7 + j + 3)).collect();
            robot.evaluate(&mut data, &q, &v).unwrap();
            robot.drive.capstan_transmission_into(&mut z_mu, data.planar.z.as_slice(), &q[nb..], &v[nb..], Sliding::Velocity).unwrap();
            let reel: f64 = (0..nc).map(|j| t[j] * (0..nd).map(|i| data.z[(i, j)] * v[i]).sum::<f64>()).sum();
            let joints: f64 = (0..nc).map(|j| t[j] * (0..n).map(|i| z_mu[j * n + i] * v[nb + i]).sum::<f64>()).sum();
            assert!(reel - joints >= -1e-12 * reel.abs().max(1.0), "trial {trial}: reel {reel} W, joints {joints} W");
            losses += usize::from(reel - joints > 1e-6);
        }
        assert!(losses > 100, "the pulleys lose power at most states ({losses} of 200)");
    }

    /// Elastic cables without any friction or damping conserve the plant's energy: kinetic
    /// (robot and motors) + gravity + joint springs + cable springs, less the held commands'
    /// and base torque's work, over a free run of the spatial robot on its base.
    #[test]
    fn the_frictionless_elastic_spatial_plant_conserves_energy() {
        let mut spec = elastic_spec(SpatialRobot::preset("4j3c-spatial").unwrap().spec().clone(), 2000.0, 0.0);
        spec.friction.f_v = 0.0;
        spec.spatial.as_mut().unwrap().base.as_mut().unwrap().viscous = 0.0;
        spec.spatial.as_mut().unwrap().joint_planes_deg = PerItem::Each(vec![0.0, 20.0, -30.0, 60.0]);
        let robot = SpatialRobot::from_spec(spec).unwrap();
        let options = elastic_options(robot.planar(), false);
        let mut plant = SpatialPlant::new(&robot, options).unwrap();
        plant.set_state(&[0.1, 0.05, -0.1, 0.1, 0.05], &[1.0, 0.5, -0.3, 0.2, 0.4]).unwrap();
        let f = [35.0, 30.0, 40.0];
        // the motors wound by the commands' static stretch f / k, so that the cables stay taut
        let mut x = plant.state().to_vec();
        for j in 0..3 {
            x[10 + j] += f[j] / 2000.0 / plant.ratio;
        }
        plant.set_state_vector(&x).unwrap();
        plant.set_commands(&f, 0.05).unwrap();
        let e0 = held_input_energy(&plant, &f, 0.05);
        let (mut lo, mut hi) = (e0, e0);
        let mut kinetic_max = 0.0f64;
        for _ in 0..10_000 {
            plant.step(1e-4, None).unwrap();
            let e = held_input_energy(&plant, &f, 0.05);
            (lo, hi) = (lo.min(e), hi.max(e));
            kinetic_max = kinetic_max.max(plant.data().kinetic_energy);
        }
        assert!(plant.elongation().iter().all(|x| *x > 0.0), "the cables are stretched");
        assert!(kinetic_max > 1e-2, "the robot moves (kinetic energy up to {kinetic_max} J)");
        eprintln!("energy in [{lo}, {hi}] J over 1 s, kinetic energy up to {kinetic_max} J");
        assert!(hi - lo < 1e-10 * lo.abs(), "energy in [{lo}, {hi}] J over 1 s");
    }

    /// Bad options are refused with the field named.
    #[test]
    fn bad_spatial_plant_options_are_named() {
        let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
        let e = SpatialPlant::new(&robot, PlantOptions { integrator: Integrator::SemiImplicitEuler, ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains("integrator"), "{e}");
        let stop = JointStop { joint: 4, lower: -0.1, upper: 0.1, stiffness: 1.0, damping: 0.0 };
        let e = SpatialPlant::new(&robot, PlantOptions { joint_stops: vec![stop], ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains("plant.joint_stops[0]"), "{e}");
        let elastic = ElasticCables { k: vec![1e3; 3], lambda: vec![0.0; 3], c_a: vec![0.0; 3] };
        let mut spec = robot.spec().clone();
        spec.actuation.motor_inertia = 0.0;
        let no_motor = SpatialRobot::from_spec(spec).unwrap();
        let e = SpatialPlant::new(&no_motor, PlantOptions { cables: CableModel::Elastic(elastic), ..Default::default() }).unwrap_err();
        assert!(e.to_string().contains("motor_inertia"), "{e}");
        let mut plant = SpatialPlant::new(&robot, PlantOptions::default()).unwrap();
        assert!(plant.set_commands(&[1.0, 2.0, f64::NAN], 0.0).unwrap_err().to_string().contains("tensions"));
        assert!(plant.set_commands(&[1.0, 2.0, 3.0], f64::INFINITY).unwrap_err().to_string().contains("base_torque"));
    }
}

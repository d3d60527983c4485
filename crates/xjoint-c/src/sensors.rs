//! The sensor chain of a loop, as `xjoint simulate` runs it: quantised joint
//! encoders (seed 001 Eq. 38) or the seed 003 joint-angle estimator from the
//! motor encoders (Eqs. 35 and 58), the backward difference with the
//! third-order Butterworth low-pass on the velocities, the force-sensor noise
//! and filter. It measures an `XjPlant` (`xj_sensors_measure`: hardware-in-the-loop
//! and the bit-for-bit comparison with `xjoint simulate`) or the raw readings of a
//! real robot (`xj_sensors_measure_raw`: the same filters and estimator on
//! encoder angles that are already quantised, and a force that is already noisy).

use std::ffi::{c_char, c_int};

use xjoint::sim::sensors::Butterworth3;
use xjoint::sim::{ElasticCables, JointSource, MotorEncoderEstimate, SensorOptions, Sensors};
use xjoint::Robot;

use crate::plant::XjPlant;
use crate::robot::{robot_ref, XjRobot};
use crate::{
    check_output, copy_last_error, finite, free_handle, input, make_handle, with_handle, write_output, ErrorSlot, Fault, Handle, Res,
};

/// Where the controller's joint angles come from.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XjJointSource {
    /// The true angles (ideal sensors).
    XJ_JOINTS_EXACT = 0,
    /// Encoders on the diagonal bars, quantised (seed 000 §V-A, seed 001 Eq. 38).
    XJ_JOINTS_ENCODERS = 1,
    /// The motor encoders and the seed 003 estimator (Eq. 35; Eq. 58 with `estimator_elastic`).
    XJ_JOINTS_MOTOR_ENCODERS = 2,
}

/// Sensor settings (`xj_sensor_options_default` fills the ideal sensors).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct XjSensorOptions {
    /// An `XjJointSource` code.
    pub joints: i32,
    /// Joint encoder resolution [rad] (0: not quantised; 2 pi / 2^19 for a 19-bit encoder).
    pub joint_resolution: f64,
    /// Motor encoder resolution [rad at the motor shaft] (0: not quantised).
    pub motor_resolution: f64,
    /// Cutoff of the Butterworth filter after the backward difference [Hz] (0: true velocities, or the raw difference for motor encoders).
    pub velocity_filter_hz: f64,
    /// Standard deviation of the force-sensor noise [N] (seeded).
    pub force_noise: f64,
    /// Cutoff of the Butterworth filter on the force [Hz] (0: unfiltered).
    pub force_filter_hz: f64,
    pub seed: u64,
    /// Motor encoders: 1 predicts the cable elongations by seed 003 Eq. 58 from the robot's [elasticity].
    pub estimator_elastic: i32,
    /// Eq. 58 with the stiffness at the cable tension (see the core's `JointSource`).
    pub estimator_stiffness_at_tension: i32,
}

/// The sensor chain (opaque).
pub struct XjSensors {
    sensors: Sensors,
    /// The model the sensors estimate with.
    model: Robot,
    theta: Vec<f64>,
    theta_dot: Vec<f64>,
    n: usize,
    nc: usize,
    /// Which measure function this handle serves (the two keep separate states).
    mode: Mode,
    raw: Raw,
    slot: ErrorSlot,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Unused,
    Plant,
    Raw,
}

/// The state of the raw-readings path, allocated with the handle.
struct Raw {
    source: i32,
    period: f64,
    started: bool,
    start: Vec<f64>,
    alpha: Vec<f64>,
    previous: Vec<f64>,
    alpha_dot: Vec<f64>,
    theta_prev: Vec<f64>,
    d_theta: Vec<f64>,
    velocity_filter: Option<Butterworth3>,
    force_filter: Option<Butterworth3>,
    /// The core's motor-encoder estimate (seed 003 Eqs. 35, 58), as the simulated chain uses it.
    motor: Option<MotorEncoderEstimate>,
    force: [f64; 2],
}

impl Raw {
    /// One sample of raw readings: joint angles, bar-encoder angles or motor angles.
    fn measure(&mut self, model: &Robot, readings: &[f64], force: Option<&[f64]>, commands: &[f64]) -> Res<()> {
        let (n, dt) = (self.alpha.len(), self.period);
        let first = !self.started;
        self.previous.copy_from_slice(&self.alpha);
        match self.source {
            0 => self.alpha.copy_from_slice(readings),
            1 => {
                let (l, b) = (model.diagonal_length(), model.short_length());
                for i in 0..n {
                    self.alpha[i] = xjoint::alpha_from_encoder(readings[i], i % 2 == 0, l, b);
                }
            }
            _ => {
                let motor = self.motor.as_mut().ok_or(Fault::State("no estimator"))?;
                if first {
                    motor.start(&self.start)?;
                    self.alpha.copy_from_slice(&self.start);
                } else {
                    for j in 0..readings.len() {
                        self.d_theta[j] = readings[j] - self.theta_prev[j];
                    }
                    self.alpha.copy_from_slice(motor.step(model, &self.d_theta, commands, dt)?);
                }
                self.theta_prev.copy_from_slice(readings);
            }
        }
        if first {
            // the first sample: at rest (no earlier angle to difference)
            self.previous.copy_from_slice(&self.alpha);
        }
        for i in 0..n {
            self.alpha_dot[i] = (self.alpha[i] - self.previous[i]) / dt;
        }
        if let Some(filter) = &mut self.velocity_filter {
            if first {
                filter.reset_to(&self.alpha_dot);
            }
            for i in 0..n {
                self.alpha_dot[i] = filter.filter(i, self.alpha_dot[i]);
            }
        }
        let mut f = match force {
            Some(f) => [f[0], f[1]],
            None => [0.0; 2],
        };
        if let Some(filter) = &mut self.force_filter {
            if first {
                filter.reset_to(&f);
            }
            f = [filter.filter(0, f[0]), filter.filter(1, f[1])];
        }
        self.force = f;
        self.started = true;
        Ok(())
    }
}

impl Handle for XjSensors {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

/// The ideal sensors: exact angles, velocities and force.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_sensor_options_default(options: *mut XjSensorOptions) -> c_int {
    crate::guard(|| unsafe {
        crate::write_scalar(
            options,
            XjSensorOptions {
                joints: 0,
                joint_resolution: 0.0,
                motor_resolution: 0.0,
                velocity_filter_hz: 0.0,
                force_noise: 0.0,
                force_filter_hz: 0.0,
                seed: 0,
                estimator_elastic: 0,
                estimator_stiffness_at_tension: 0,
            },
            "options",
        )
    })
}

fn cutoff(v: f64, what: &'static str) -> Res<Option<f64>> {
    if v == 0.0 {
        Ok(None)
    } else if v > 0.0 {
        Ok(Some(v))
    } else {
        Err(Fault::Invalid(what, "must be > 0 (0: no filter)"))
    }
}

/// The core's sensor options of `o`, the motor-encoder estimator on `robot`'s `[elasticity]`.
pub(crate) fn sensor_options(robot: &Robot, o: &XjSensorOptions) -> Res<SensorOptions> {
    finite(&[o.joint_resolution, o.motor_resolution, o.velocity_filter_hz, o.force_noise, o.force_filter_hz], "options")?;
    let joints = match o.joints {
        0 => JointSource::Exact,
        1 => JointSource::JointEncoders,
        2 => JointSource::MotorEncoders {
            elastic: if o.estimator_elastic != 0 { Some(ElasticCables::from_robot(robot, false)?) } else { None },
            stiffness_at_tension: o.estimator_stiffness_at_tension != 0,
        },
        _ => return Err(Fault::Invalid("options.joints", "not an XjJointSource code (0 to 2)")),
    };
    Ok(SensorOptions {
        joints,
        joint_resolution: o.joint_resolution,
        motor_resolution: o.motor_resolution,
        velocity_filter_hz: cutoff(o.velocity_filter_hz, "options.velocity_filter_hz")?,
        force_noise: o.force_noise,
        force_filter_hz: cutoff(o.force_filter_hz, "options.force_filter_hz")?,
        seed: o.seed,
    })
}

fn make(robot: &Robot, o: &XjSensorOptions, period: f64) -> Res<XjSensors> {
    finite(&[period], "period")?;
    if period <= 0.0 {
        return Err(Fault::Invalid("period", "must be > 0"));
    }
    let options = sensor_options(robot, o)?;
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    let motor = match &options.joints {
        JointSource::MotorEncoders { elastic, stiffness_at_tension } => {
            Some(MotorEncoderEstimate::new(robot, elastic.as_ref(), *stiffness_at_tension)?)
        }
        _ => None,
    };
    let sensors = Sensors::new(robot, options.clone(), period)?; // checks the cutoffs
    let filter = |fc: Option<f64>, ch: usize| fc.map(|f| Butterworth3::new(f, 1.0 / period, ch)).transpose();
    let raw = Raw {
        source: o.joints,
        period,
        started: false,
        start: vec![0.0; n],
        alpha: vec![0.0; n],
        previous: vec![0.0; n],
        alpha_dot: vec![0.0; n],
        theta_prev: vec![0.0; nc],
        d_theta: vec![0.0; nc],
        velocity_filter: filter(options.velocity_filter_hz, n)?,
        force_filter: filter(options.force_filter_hz, 2)?,
        motor,
        force: [0.0; 2],
    };
    Ok(XjSensors {
        sensors,
        model: robot.clone(),
        theta: vec![0.0; nc],
        theta_dot: vec![0.0; nc],
        n,
        nc,
        mode: Mode::Unused,
        raw,
        slot: ErrorSlot::new(),
    })
}

/// A sensor chain sampled every `period` [s] that estimates with the model of
/// `robot` (usually the plant's; seed 003 Table 3 estimates without pulleys), into `*out`.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_sensors_new(
    robot: *const XjRobot,
    options: *const XjSensorOptions,
    period: f64,
    out: *mut *mut XjSensors,
) -> c_int {
    unsafe {
        make_handle(out, || {
            if options.is_null() {
                return Err(Fault::Null("options"));
            }
            make(robot_ref(robot)?, &*options, period)
        })
    }
}

/// Frees a sensor chain (NULL: nothing to do).
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_sensors_free(sensors: *mut XjSensors) -> c_int {
    unsafe { free_handle(sensors) }
}

/// The last error message of this sensor chain (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_sensors_last_error(sensors: *mut XjSensors, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(sensors, buf, cap) }
}

/// One sample of the plant's current state: evaluates the plant, computes the
/// environment force, reads the motor angles and runs the chain; writes what
/// the controller is given: the joint angles `alpha` [rad] and velocities
/// `alpha_dot` [rad/s] (n_joints each) and the measured force `force` [f_x, f_y]
/// [N] (2). `commands` (n_cables) are the motor tensions sent at the last
/// period (zeros at the first sample), which Eq. 58 uses. The plant's truth is
/// then readable by `xj_plant_observe`. Errors are reported on the sensor handle.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_sensors_measure(
    sensors: *mut XjSensors,
    plant: *mut XjPlant,
    commands: *const f64,
    n_commands: usize,
    alpha: *mut f64,
    n_alpha: usize,
    alpha_dot: *mut f64,
    n_alpha_dot: usize,
    force: *mut f64,
    n_force: usize,
) -> c_int {
    with_handle(sensors, "sensors", |s| {
        if plant.is_null() {
            return Err(Fault::Null("plant"));
        }
        crate::check_live(plant, "plant")?;
        // SAFETY: a live plant handle made by this library, not the sensors' own memory
        let p = unsafe { &mut *plant };
        if p.slot().poisoned_flag() {
            return Err(Fault::Poisoned);
        }
        let pr = p.plant.model_robot();
        if pr.n_joints() != s.n || pr.n_cables() != s.nc {
            return Err(Fault::Invalid("plant", "has other sizes than the sensors' robot"));
        }
        if s.mode == Mode::Raw {
            return Err(Fault::State("this sensor chain measures raw readings (xj_sensors_measure_raw): make another for a plant"));
        }
        let c = unsafe { input(commands, n_commands, s.nc, "commands")? };
        check_output(alpha, n_alpha, s.n, "alpha")?;
        check_output(alpha_dot, n_alpha_dot, s.n, "alpha_dot")?;
        check_output(force, n_force, 2, "force")?;
        p.observe()?;
        p.plant.motors(&mut s.theta, &mut s.theta_dot);
        let fe = [p.force[0], p.force[1]];
        s.mode = Mode::Plant;
        s.sensors.measure(&s.model, p.plant.data(), p.plant.alpha_dot(), &s.theta, fe, c)?;
        unsafe {
            write_output(alpha, &s.sensors.alpha);
            write_output(alpha_dot, &s.sensors.alpha_dot);
            write_output(force, &s.sensors.force);
        }
        Ok(())
    })
}

/// The pose at the first raw sample (`xj_sensors_measure_raw`), n_joints angles
/// [rad]: where the motor-encoder estimator starts (seed 003: the robot straight
/// at rest, the default 0). Takes effect at the next first sample (after
/// creation or `xj_sensors_restart`).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_sensors_set_start(sensors: *mut XjSensors, alpha0: *const f64, n_alpha0: usize) -> c_int {
    with_handle(sensors, "sensors", |s| {
        let a = unsafe { input(alpha0, n_alpha0, s.n, "alpha0")? };
        s.raw.start.copy_from_slice(a);
        Ok(())
    })
}

/// Makes the next raw sample a first one (the filters restart from it, the
/// estimator from the start pose), e.g. after the loop was stopped.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_sensors_restart(sensors: *mut XjSensors) -> c_int {
    with_handle(sensors, "sensors", |s| {
        s.raw.started = false;
        if let Some(p) = s.raw.motor.as_mut().and_then(|m| m.elongation.as_mut()) {
            p.reset();
        }
        Ok(())
    })
}

/// One sample of a real robot's raw readings through the chain: `readings` are
/// the joint angles [rad] (n_joints, XJ_JOINTS_EXACT), the diagonal-bar encoder
/// angles [rad] (n_joints, XJ_JOINTS_ENCODERS: the left bar phi on joints 0, 2,
/// ..., the right bar psi on joints 1, 3, ..., seed 001 Eq. 38) or the motor
/// angles [rad at the shaft] (n_cables, XJ_JOINTS_MOTOR_ENCODERS, seed 003 Eqs.
/// 35 and 58, which use `commands`, the tensions sent at the last period);
/// `force` the force sensor's [f_x, f_y] [N] on the robot ((NULL, 0) without
/// one). Velocities by backward difference (zero at the first sample, the
/// robot at rest) and the Butterworth filter; the force filtered. The readings
/// are taken as they come: no quantisation and no noise are added. Writes
/// `alpha`, `alpha_dot` (n_joints each) and the filtered force (2).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_sensors_measure_raw(
    sensors: *mut XjSensors,
    readings: *const f64,
    n_readings: usize,
    force: *const f64,
    n_force: usize,
    commands: *const f64,
    n_commands: usize,
    alpha: *mut f64,
    n_alpha: usize,
    alpha_dot: *mut f64,
    n_alpha_dot: usize,
    force_out: *mut f64,
    n_force_out: usize,
) -> c_int {
    with_handle(sensors, "sensors", |s| {
        if s.mode == Mode::Plant {
            return Err(Fault::State("this sensor chain measures a plant (xj_sensors_measure): make another for raw readings"));
        }
        let expected = if s.raw.source == 2 { s.nc } else { s.n };
        let r = unsafe { input(readings, n_readings, expected, "readings")? };
        let f = unsafe { crate::optional_input(force, n_force, &[2], "force")? };
        let c = unsafe { input(commands, n_commands, s.nc, "commands")? };
        check_output(alpha, n_alpha, s.n, "alpha")?;
        check_output(alpha_dot, n_alpha_dot, s.n, "alpha_dot")?;
        check_output(force_out, n_force_out, 2, "force_out")?;
        s.mode = Mode::Raw;
        s.raw.measure(&s.model, r, f, c)?;
        unsafe {
            write_output(alpha, &s.raw.alpha);
            write_output(alpha_dot, &s.raw.alpha_dot);
            write_output(force_out, &s.raw.force);
        }
        Ok(())
    })
}

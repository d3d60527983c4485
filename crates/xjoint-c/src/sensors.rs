//! The sensor chain of a loop, as `xjoint simulate` runs it: quantised joint
//! encoders (seed 001 Eq. 38) or the seed 003 joint-angle estimator from the
//! motor encoders (Eqs. 35 and 58), the backward difference with the
//! third-order Butterworth low-pass on the velocities, the force-sensor noise
//! and filter. It measures an `XjPlant` (hardware-in-the-loop and the bit-for-bit
//! comparison with `xjoint simulate`).

use std::ffi::{c_char, c_int};

use xjoint::sim::{ElasticCables, JointSource, SensorOptions, Sensors};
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
    slot: ErrorSlot,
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

fn make(robot: &Robot, o: &XjSensorOptions, period: f64) -> Res<XjSensors> {
    finite(&[o.joint_resolution, o.motor_resolution, o.velocity_filter_hz, o.force_noise, o.force_filter_hz], "options")?;
    finite(&[period], "period")?;
    if period <= 0.0 {
        return Err(Fault::Invalid("period", "must be > 0"));
    }
    let joints = match o.joints {
        0 => JointSource::Exact,
        1 => JointSource::JointEncoders,
        2 => JointSource::MotorEncoders {
            elastic: if o.estimator_elastic != 0 { Some(ElasticCables::from_robot(robot, false)?) } else { None },
            stiffness_at_tension: o.estimator_stiffness_at_tension != 0,
        },
        _ => return Err(Fault::Invalid("options.joints", "not an XjJointSource code (0 to 2)")),
    };
    let options = SensorOptions {
        joints,
        joint_resolution: o.joint_resolution,
        motor_resolution: o.motor_resolution,
        velocity_filter_hz: cutoff(o.velocity_filter_hz, "options.velocity_filter_hz")?,
        force_noise: o.force_noise,
        force_filter_hz: cutoff(o.force_filter_hz, "options.force_filter_hz")?,
        seed: o.seed,
    };
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    Ok(XjSensors {
        sensors: Sensors::new(robot, options, period)?,
        model: robot.clone(),
        theta: vec![0.0; nc],
        theta_dot: vec![0.0; nc],
        n,
        nc,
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
        // SAFETY: a plant handle made by this library, not the sensors' own memory
        let p = unsafe { &mut *plant };
        if p.slot().poisoned_flag() {
            return Err(Fault::Poisoned);
        }
        let pr = p.plant.model_robot();
        if pr.n_joints() != s.n || pr.n_cables() != s.nc {
            return Err(Fault::Invalid("plant", "has other sizes than the sensors' robot"));
        }
        let c = unsafe { input(commands, n_commands, s.nc, "commands")? };
        check_output(alpha, n_alpha, s.n, "alpha")?;
        check_output(alpha_dot, n_alpha_dot, s.n, "alpha_dot")?;
        check_output(force, n_force, 2, "force")?;
        p.observe()?;
        p.plant.motors(&mut s.theta, &mut s.theta_dot);
        let fe = [p.force[0], p.force[1]];
        s.sensors.measure(&s.model, p.plant.data(), p.plant.alpha_dot(), &s.theta, fe, c)?;
        unsafe {
            write_output(alpha, &s.sensors.alpha);
            write_output(alpha_dot, &s.sensors.alpha_dot);
            write_output(force, &s.sensors.force);
        }
        Ok(())
    })
}

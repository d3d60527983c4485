//! The simulated robot for hardware-in-the-loop tests: rigid or elastic cables,
//! motor friction, actuator limit, a wall and a constant user force, integrated
//! as `xjoint simulate` does (the same core code and the same environment force).

use std::ffi::{c_char, c_int};

use xjoint::sim::{environment_force, CableModel, ElasticCables, Integrator, JointStop, Plant, PlantOptions, SimOptions, Wall};

use crate::robot::{robot_ref, XjRobot};
use crate::{
    check_output, copy_last_error, finite, free_handle, input, make_handle, optional_input, with_handle, write_output, write_scalar,
    ErrorSlot, Fault, Handle, Res,
};

/// The simulated robot (opaque): its state, the held commands and the environment.
pub struct XjPlant {
    pub(crate) plant: Plant,
    /// The environment (only `wall` and `user_force` are used).
    pub(crate) env: SimOptions,
    /// The environment force at the last observation [f_x, f_y, m_z].
    pub(crate) force: [f64; 3],
    /// The plant was evaluated at its current state (by an observation or a measurement).
    pub(crate) observed: bool,
    theta: Vec<f64>,
    theta_dot: Vec<f64>,
    n: usize,
    nc: usize,
    slot: ErrorSlot,
}

impl Handle for XjPlant {
    fn slot(&mut self) -> &mut ErrorSlot {
        &mut self.slot
    }
}

impl XjPlant {
    /// Evaluates the model at the current state and the environment force there.
    pub(crate) fn observe(&mut self) -> Res<()> {
        self.observed = false;
        self.plant.evaluate()?;
        self.force = environment_force(&self.env, None, self.plant.data(), self.plant.alpha_dot());
        self.observed = true;
        Ok(())
    }
}

/// How the cables are modelled.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XjCables {
    /// Inextensible: the motor force is the cable tension.
    XJ_CABLES_RIGID = 0,
    /// Elastic cables with motor dynamics, the robot's [elasticity] (seed 003 Eq. 54).
    XJ_CABLES_ELASTIC = 1,
    /// The same with lambda = 0 (seed 003 Eq. 39).
    XJ_CABLES_ELASTIC_CONSTANT = 2,
}

/// The plant's integrator.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XjIntegrator {
    /// Classical fourth-order Runge-Kutta (the default of the scenario files).
    XJ_RK4 = 0,
    /// Semi-implicit Euler.
    XJ_SEMI_IMPLICIT_EULER = 1,
}

/// Plant settings (`xj_plant_options_default` fills the defaults).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct XjPlantOptions {
    /// An `XjCables` code.
    pub cables: i32,
    /// An `XjIntegrator` code.
    pub integrator: i32,
    /// 1: motor dry friction f_s, c_s of the robot (seed 003 Eq. 37).
    pub motor_friction: i32,
    /// Actuator limit [N]: commands are clamped to [0, f_max]; 0: only to >= 0.
    pub f_max: f64,
    /// Joint stops (an obstacle blocking joints, seed 001 §5.3): `n_joint_stops`
    /// of them at `joint_stops` (read at creation), or (NULL, 0).
    pub joint_stops: *const XjJointStop,
    pub n_joint_stops: usize,
}

/// A one-sided stop on a joint angle: a spring-damper that only pushes when the
/// angle leaves [lower, upper] (either may be -INFINITY / INFINITY).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct XjJointStop {
    /// The joint, from 0.
    pub joint: u32,
    /// [rad].
    pub lower: f64,
    pub upper: f64,
    /// [N m/rad] and [N m s/rad].
    pub stiffness: f64,
    pub damping: f64,
}

impl XjPlantOptions {
    /// The defaults of `xj_plant_options_default`.
    pub const DEFAULT: XjPlantOptions =
        XjPlantOptions { cables: 0, integrator: 0, motor_friction: 0, f_max: 0.0, joint_stops: std::ptr::null(), n_joint_stops: 0 };
}

/// A wall x = position (vertical); the robot on the side `normal_sign` (+1: x > position).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct XjWall {
    /// [m].
    pub position: f64,
    /// +1 or -1.
    pub normal_sign: f64,
    /// Contact stiffness [N/m] and damping [N s/m].
    pub stiffness: f64,
    pub damping: f64,
    /// Coulomb friction coefficient along the wall (smoothed over 1 mm/s).
    pub friction: f64,
}

/// The default plant options: rigid cables, RK4, no motor friction, no actuator limit.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_options_default(options: *mut XjPlantOptions) -> c_int {
    crate::guard(|| unsafe { write_scalar(options, XjPlantOptions::DEFAULT, "options") })
}

/// The core's plant options of `o` for `robot` (its `[elasticity]` for elastic cables).
pub(crate) fn plant_options(robot: &xjoint::Robot, o: &XjPlantOptions) -> Res<PlantOptions> {
    let cables = match o.cables {
        0 => CableModel::Rigid,
        1 => CableModel::Elastic(ElasticCables::from_robot(robot, false)?),
        2 => CableModel::Elastic(ElasticCables::from_robot(robot, true)?),
        _ => return Err(Fault::Invalid("options.cables", "not an XjCables code (0 to 2)")),
    };
    let integrator = match o.integrator {
        0 => Integrator::Rk4,
        1 => Integrator::SemiImplicitEuler,
        _ => return Err(Fault::Invalid("options.integrator", "not an XjIntegrator code (0 or 1)")),
    };
    finite(&[o.f_max], "options.f_max")?;
    let f_max = if o.f_max == 0.0 {
        None
    } else if o.f_max > 0.0 {
        Some(o.f_max)
    } else {
        return Err(Fault::Invalid("options.f_max", "must be > 0 (0: no limit)"));
    };
    if o.joint_stops.is_null() && o.n_joint_stops != 0 {
        return Err(Fault::Null("options.joint_stops"));
    }
    let stops: &[XjJointStop] = if o.joint_stops.is_null() {
        &[]
    } else {
        // SAFETY: n_joint_stops values at joint_stops (the caller's contract)
        unsafe { std::slice::from_raw_parts(o.joint_stops, o.n_joint_stops) }
    };
    let joint_stops = stops
        .iter()
        .map(|s| JointStop { joint: s.joint as usize, lower: s.lower, upper: s.upper, stiffness: s.stiffness, damping: s.damping })
        .collect();
    // the core checks each stop (joint index, lower < upper, NaN, stiffness > 0, damping >= 0)
    Ok(PlantOptions { integrator, cables, motor_friction: o.motor_friction != 0, f_max, joint_stops })
}

fn make(robot: &xjoint::Robot, o: &XjPlantOptions) -> Res<XjPlant> {
    let options = plant_options(robot, o)?;
    let plant = Plant::new(robot, options)?;
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    let mut p = XjPlant {
        plant,
        env: SimOptions::default(),
        force: [0.0; 3],
        observed: false,
        theta: vec![0.0; nc],
        theta_dot: vec![0.0; nc],
        n,
        nc,
        slot: ErrorSlot::new(),
    };
    p.plant.set_rest(&vec![0.0; n])?;
    Ok(p)
}

/// A plant of `robot` with `options` into `*out`, at rest at alpha = 0 with zero commands.
/// Allocates: yes. Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_new(robot: *const XjRobot, options: *const XjPlantOptions, out: *mut *mut XjPlant) -> c_int {
    unsafe {
        make_handle(out, || {
            if options.is_null() {
                return Err(Fault::Null("options"));
            }
            make(robot_ref(robot)?, &*options)
        })
    }
}

/// Frees a plant (NULL: nothing to do).
/// Allocates: no (frees). Real-time: no.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_free(plant: *mut XjPlant) -> c_int {
    unsafe { free_handle(plant) }
}

/// The last error message of this plant (NUL-terminated, truncated to `cap` bytes).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_last_error(plant: *mut XjPlant, buf: *mut c_char, cap: usize) -> c_int {
    unsafe { copy_last_error(plant, buf, cap) }
}

/// Puts a wall in the environment (replacing any), or removes it when `wall` is NULL.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_set_wall(plant: *mut XjPlant, wall: *const XjWall) -> c_int {
    with_handle(plant, "plant", |p| {
        if wall.is_null() {
            p.env.wall = None;
            p.observed = false;
            return Ok(());
        }
        // SAFETY: non-NULL, the caller's contract
        let w = unsafe { *wall };
        finite(&[w.position, w.normal_sign, w.stiffness, w.damping, w.friction], "wall")?;
        if !(w.normal_sign == 1.0 || w.normal_sign == -1.0) {
            return Err(Fault::Invalid("wall.normal_sign", "must be +1 or -1"));
        }
        if w.stiffness < 0.0 || w.damping < 0.0 || w.friction < 0.0 {
            return Err(Fault::Invalid("wall", "stiffness, damping and friction must be >= 0"));
        }
        p.env.wall = Some(Wall {
            position: w.position,
            normal_sign: w.normal_sign,
            stiffness: w.stiffness,
            damping: w.damping,
            friction: w.friction,
        });
        p.observed = false;
        Ok(())
    })
}

/// Sets a constant user force [f_x, f_y] [N] on the end effector (2 values), or removes it with (NULL, 0).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_set_user_force(plant: *mut XjPlant, force: *const f64, n_force: usize) -> c_int {
    with_handle(plant, "plant", |p| {
        let f = unsafe { optional_input(force, n_force, &[2], "force")? };
        p.env.user_force = f.map(|f| [f[0], f[1]]);
        p.observed = false;
        Ok(())
    })
}

/// Sets the robot at rest at `alpha0` (n_joints) [rad]; for elastic cables the
/// motors so that every elongation is zero. The commands are kept.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_set_rest(plant: *mut XjPlant, alpha0: *const f64, n_alpha0: usize) -> c_int {
    with_handle(plant, "plant", |p| {
        let a = unsafe { input(alpha0, n_alpha0, p.n, "alpha0")? };
        p.observed = false;
        p.plant.set_rest(a)?;
        Ok(())
    })
}

/// Holds new motor commands `tensions` [N] (n_cables), clamped to [0, f_max];
/// `*clamped` (optional, may be NULL) is set to 1 when some command was clamped.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_set_commands(plant: *mut XjPlant, tensions: *const f64, n_tensions: usize, clamped: *mut i32) -> c_int {
    with_handle(plant, "plant", |p| {
        let t = unsafe { input(tensions, n_tensions, p.nc, "tensions")? };
        p.plant.set_commands(t)?;
        if !clamped.is_null() {
            // SAFETY: non-NULL, the caller's contract
            unsafe { clamped.write(p.plant.clamped as i32) };
        }
        Ok(())
    })
}

/// Advances the plant by `substeps` steps of `h` [s] with the commands held
/// (zero-order hold) and the environment force at each stage, as `xjoint
/// simulate` does over one control period (h = period / substeps). A
/// non-finite state or a joint beyond pi is XJ_ERR_NUMERICAL.
/// Allocates: no. Real-time: yes (its duration grows with substeps).
#[no_mangle]
pub unsafe extern "C" fn xj_plant_step(plant: *mut XjPlant, h: f64, substeps: usize) -> c_int {
    with_handle(plant, "plant", |p| {
        finite(&[h], "h")?;
        if h <= 0.0 {
            return Err(Fault::Invalid("h", "must be > 0"));
        }
        if substeps == 0 || substeps > xjoint::sim::MAX_SUBSTEPS {
            return Err(Fault::Invalid("substeps", "must be in 1..=100000"));
        }
        p.observed = false;
        let env = &p.env;
        for _ in 0..substeps {
            let mut external = |data: &xjoint::Data, v: &[f64]| environment_force(env, None, data, v);
            p.plant.step(h, &mut external)?;
            if p.plant.alpha().iter().any(|a| !a.is_finite() || a.abs() > std::f64::consts::PI) {
                return Err(Fault::Core(xjoint::Error::Numerical {
                    quantity: "plant".into(),
                    reason: "a joint left the workspace (|alpha| > pi or not finite)".into(),
                }));
            }
        }
        Ok(())
    })
}

/// Evaluates the plant at its current state and writes the truth: joint angles
/// `alpha` [rad] and velocities `alpha_dot` [rad/s] (n_joints each), the
/// end-effector pose `ee` [x, y, gamma] (3) and the environment force on the
/// end effector `f_ext` [f_x, f_y] [N] (2).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_observe(
    plant: *mut XjPlant,
    alpha: *mut f64,
    n_alpha: usize,
    alpha_dot: *mut f64,
    n_alpha_dot: usize,
    ee: *mut f64,
    n_ee: usize,
    f_ext: *mut f64,
    n_f_ext: usize,
) -> c_int {
    with_handle(plant, "plant", |p| {
        check_output(alpha, n_alpha, p.n, "alpha")?;
        check_output(alpha_dot, n_alpha_dot, p.n, "alpha_dot")?;
        check_output(ee, n_ee, 3, "ee")?;
        check_output(f_ext, n_f_ext, 2, "f_ext")?;
        p.observe()?;
        unsafe {
            write_output(alpha, p.plant.alpha());
            write_output(alpha_dot, p.plant.alpha_dot());
            write_output(ee, p.plant.data().ee.as_slice());
            write_output(f_ext, &p.force[..2]);
        }
        Ok(())
    })
}

/// The cable tensions [N] at the start of the last step (n_cables; rigid: the
/// clamped commands less the motor friction; elastic: seed 003 Eq. 54).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_tensions(plant: *mut XjPlant, out: *mut f64, len: usize) -> c_int {
    with_handle(plant, "plant", |p| {
        check_output(out, len, p.nc, "out")?;
        unsafe { write_output(out, p.plant.tensions()) };
        Ok(())
    })
}

/// What the robot's encoders would read at the plant's current state, before
/// any quantisation: the diagonal-bar angles (n_joints: phi of the left bar on
/// joints 0, 2, ..., psi of the right bar on 1, 3, ...) [rad] into `bars`, and
/// the motor angles (n_cables) [rad at the shaft] into `motors` (rigid cables:
/// seed 003 Eq. 20; elastic: the motor states). For hardware-in-the-loop tests
/// of `xj_sensors_measure_raw`.
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_encoders(plant: *mut XjPlant, bars: *mut f64, n_bars: usize, motors: *mut f64, n_motors: usize) -> c_int {
    with_handle(plant, "plant", |p| {
        check_output(bars, n_bars, p.n, "bars")?;
        check_output(motors, n_motors, p.nc, "motors")?;
        p.observe()?;
        for (i, g) in p.plant.data().joints.iter().enumerate() {
            let angle = if i % 2 == 0 { g.phi.v } else { g.psi.v };
            // SAFETY: checked for n_joints values
            unsafe { bars.add(i).write(angle) };
        }
        p.plant.motors(&mut p.theta, &mut p.theta_dot);
        unsafe { write_output(motors, &p.theta) };
        Ok(())
    })
}

/// The cable elongations x_c [m] at the start of the last step (n_cables; zero
/// for rigid cables; elastic: seed 003 Eq. 27 with the sign of Eq. 20).
/// Allocates: no. Real-time: yes.
#[no_mangle]
pub unsafe extern "C" fn xj_plant_elongations(plant: *mut XjPlant, out: *mut f64, len: usize) -> c_int {
    with_handle(plant, "plant", |p| {
        check_output(out, len, p.nc, "out")?;
        unsafe { write_output(out, p.plant.elongation()) };
        Ok(())
    })
}

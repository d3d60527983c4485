//! The real-time calls of the ABI allocate nothing: a counting global allocator
//! (the core's, `crates/xjoint/tests/support`) around repeated loops of sensor
//! measurement, controller step, diagnostics, plant commands and plant steps,
//! for every controller, and around the model evaluation and its getters.

#[path = "../../xjoint/tests/support/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::allocations;

use std::ffi::CString;
use std::ptr::null;

use xjoint_c::*;

const OK: i32 = XjStatus::XJ_OK as i32;

fn robot(name: &str) -> *mut XjRobot {
    let name = CString::new(name).unwrap();
    let mut r = std::ptr::null_mut();
    assert_eq!(unsafe { xj_robot_from_preset(name.as_ptr(), &mut r) }, OK);
    r
}

fn controller(r: *mut XjRobot, toml: &str) -> *mut XjController {
    let t = CString::new(toml).unwrap();
    let mut c = std::ptr::null_mut();
    let s = unsafe { xj_controller_from_toml(r, t.as_ptr(), &mut c) };
    assert_eq!(s, OK, "{toml}");
    c
}

fn equilibrium(r: *mut XjRobot, x: f64, y: f64, n: usize, nc: usize) -> Vec<f64> {
    let targets = [XjTarget { kind: 0, index: 0, value: x }, XjTarget { kind: 1, index: 0, value: y }];
    let (mut alpha, mut f) = (vec![0.0; n], vec![0.0; nc]);
    let (mut mc, mut res) = (0u32, 0.0);
    let s = unsafe {
        xj_robot_equilibrium(
            r,
            targets.as_ptr(),
            nc - 1,
            10.0,
            null(),
            0,
            null(),
            0,
            alpha.as_mut_ptr(),
            n,
            f.as_mut_ptr(),
            nc,
            &mut mc,
            &mut res,
        )
    };
    assert_eq!(s, OK);
    alpha
}

/// One control period of the C loop; returns the number of allocations it made.
struct Loop {
    ctrl: *mut XjController,
    sensors: *mut XjSensors,
    plant: *mut XjPlant,
    traj: *mut XjTrajectory,
    n: usize,
    nc: usize,
    m: usize,
    nf: usize,
    commands: Vec<f64>,
    alpha: Vec<f64>,
    alpha_dot: Vec<f64>,
    force: Vec<f64>,
    q: [Vec<f64>; 3],
    gamma: Vec<f64>,
    w: Vec<f64>,
    sat: Vec<u8>,
    t: f64,
}

impl Loop {
    fn period(&mut self) {
        let dt = 1e-3;
        unsafe {
            let (q, rest) = self.q.split_at_mut(1);
            let (qd, qdd) = rest.split_at_mut(1);
            assert_eq!(xj_trajectory_eval(self.traj, self.t, q[0].as_mut_ptr(), qd[0].as_mut_ptr(), qdd[0].as_mut_ptr(), self.m), OK);
            let s = xj_sensors_measure(
                self.sensors,
                self.plant,
                self.commands.as_ptr(),
                self.nc,
                self.alpha.as_mut_ptr(),
                self.n,
                self.alpha_dot.as_mut_ptr(),
                self.n,
                self.force.as_mut_ptr(),
                2,
            );
            assert_eq!(s, OK);
            let fd = [3.0];
            let (fd_ptr, nf) = if self.nf > 0 { (fd.as_ptr(), self.nf) } else { (null(), 0) };
            let s = xj_controller_step(
                self.ctrl,
                self.alpha.as_ptr(),
                self.n,
                self.alpha_dot.as_ptr(),
                self.n,
                self.force.as_ptr(),
                2,
                self.q[0].as_ptr(),
                self.q[1].as_ptr(),
                self.q[2].as_ptr(),
                self.m,
                fd_ptr,
                nf,
                dt,
                self.commands.as_mut_ptr(),
                self.nc,
            );
            assert_eq!(s, OK);
            let mut d = XjDiagnostics::default();
            let s = xj_controller_diagnostics(
                self.ctrl,
                &mut d,
                self.gamma.as_mut_ptr(),
                self.gamma.len(),
                self.w.as_mut_ptr(),
                self.w.len(),
                self.sat.as_mut_ptr(),
                self.nc,
            );
            assert_eq!(s, OK);
            let mut clamped = 0;
            assert_eq!(xj_plant_set_commands(self.plant, self.commands.as_ptr(), self.nc, &mut clamped), OK);
            assert_eq!(xj_plant_step(self.plant, dt / 10.0, 10), OK);
        }
        self.t += dt;
    }
}

fn run_loop(preset: &str, toml: &str, sensors: XjSensorOptions, start: Option<(f64, f64)>, wall: bool) {
    let r = robot(preset);
    let (mut n, mut nc, mut no) = (0, 0, 0);
    assert_eq!(unsafe { xj_robot_sizes(r, &mut n, &mut nc, &mut no) }, OK);
    let alpha0 = match start {
        Some((x, y)) => equilibrium(r, x, y, n, nc),
        None => vec![0.05; n],
    };
    let ctrl = controller(r, toml);
    let mut sizes = XjControllerSizes::default();
    assert_eq!(unsafe { xj_controller_sizes(ctrl, &mut sizes) }, OK);
    let m = sizes.n_reference;
    // the reference: the start pose, then 2 cm along -x (or the joints)
    let start_q: Vec<f64> = if m == n {
        alpha0.clone()
    } else {
        assert_eq!(unsafe { xj_robot_evaluate(r, alpha0.as_ptr(), n, vec![0.0; n].as_ptr(), n) }, OK);
        let mut ee = [0.0; 3];
        assert_eq!(unsafe { xj_robot_end_effector(r, ee.as_mut_ptr(), 3) }, OK);
        ee[..m].to_vec()
    };
    let mut traj = std::ptr::null_mut();
    assert_eq!(unsafe { xj_trajectory_new(start_q.as_ptr(), m, &mut traj) }, OK);
    let mut target = start_q.clone();
    target[0] -= 0.02;
    assert_eq!(unsafe { xj_trajectory_move_to(traj, target.as_ptr(), m, 0.5, 0) }, OK);
    let mut s = std::ptr::null_mut();
    assert_eq!(unsafe { xj_sensors_new(r, &sensors, 1e-3, &mut s) }, OK);
    let mut po = XjPlantOptions::DEFAULT;
    assert_eq!(unsafe { xj_plant_options_default(&mut po) }, OK);
    let mut p = std::ptr::null_mut();
    assert_eq!(unsafe { xj_plant_new(r, &po, &mut p) }, OK);
    assert_eq!(unsafe { xj_plant_set_rest(p, alpha0.as_ptr(), n) }, OK);
    if wall {
        let w = XjWall { position: start_q[0] - 0.01, normal_sign: 1.0, stiffness: 1e4, damping: 100.0, friction: 0.1 };
        assert_eq!(unsafe { xj_plant_set_wall(p, &w) }, OK);
    }
    let mut lp = Loop {
        ctrl,
        sensors: s,
        plant: p,
        traj,
        n,
        nc,
        m,
        nf: sizes.n_force,
        commands: vec![0.0; nc],
        alpha: vec![0.0; n],
        alpha_dot: vec![0.0; n],
        force: vec![0.0; 2],
        q: [vec![0.0; m], vec![0.0; m], vec![0.0; m]],
        gamma: vec![0.0; sizes.max_gamma],
        w: vec![0.0; sizes.max_w],
        sat: vec![0; nc],
        t: 0.0,
    };
    for _ in 0..5 {
        lp.period();
    }
    let before = allocations();
    for _ in 0..300 {
        lp.period();
    }
    let count = allocations() - before;
    assert_eq!(count, 0, "{preset} / {toml}: {count} allocations in 300 control periods");
    // the loop did something: the tensions are positive and the robot moved
    assert!(lp.commands.iter().all(|f| *f > 0.0), "{toml}: {:?}", lp.commands);
    let (mut a, mut ad, mut ee, mut fe) = (vec![0.0; n], vec![0.0; n], [0.0; 3], [0.0; 2]);
    assert_eq!(unsafe { xj_plant_observe(p, a.as_mut_ptr(), n, ad.as_mut_ptr(), n, ee.as_mut_ptr(), 3, fe.as_mut_ptr(), 2) }, OK);
    assert!(a.iter().zip(&alpha0).any(|(x, y)| (x - y).abs() > 1e-4), "{toml}: the robot did not move");
    unsafe {
        xj_trajectory_free(traj);
        xj_plant_free(p);
        xj_sensors_free(s);
        xj_controller_free(ctrl);
        xj_robot_free(r);
    }
}

fn fig11_sensors() -> XjSensorOptions {
    XjSensorOptions {
        joints: XjJointSource::XJ_JOINTS_ENCODERS as i32,
        joint_resolution: 2.0 * std::f64::consts::PI / 2f64.powi(19),
        motor_resolution: 0.0,
        velocity_filter_hz: 30.0,
        force_noise: 0.05,
        force_filter_hz: 30.0,
        seed: 11,
        estimator_elastic: 0,
        estimator_stiffness_at_tension: 0,
    }
}

#[test]
fn the_loop_of_every_task_space_controller_allocates_nothing() {
    for toml in [
        "kind = \"task-ctc\"\nf_max = 92.3",
        "kind = \"pctc\"\nomega = 12.0\nf_max = 92.3",
        "kind = \"phfmc\"\nf_desired = [3.0]\nf_max = 92.3",
        "kind = \"admittance\"\nk_d = 100.0",
        "kind = \"contact-supervisor\"\nforce_outputs = \"x\"\nomega = 12.0\nkp_force = 0.1\nki_force = 10.0\nf_desired = [3.0]\nf_max = 92.3",
    ] {
        run_loop("4j3c-force", toml, fig11_sensors(), Some((-0.19, 0.34)), toml.contains("supervisor") || toml.contains("phfmc"));
    }
}

#[test]
fn the_joint_ctc_loop_with_the_motor_encoder_estimator_allocates_nothing() {
    let sensors = XjSensorOptions {
        joints: XjJointSource::XJ_JOINTS_MOTOR_ENCODERS as i32,
        joint_resolution: 0.0,
        motor_resolution: 2.0 * std::f64::consts::PI / 4096.0,
        velocity_filter_hz: 30.0,
        force_noise: 0.0,
        force_filter_hz: 0.0,
        seed: 0,
        estimator_elastic: 0,
        estimator_stiffness_at_tension: 0,
    };
    run_loop("3x-fully-actuated", "kind = \"joint-ctc\"", sensors, None, false);
}

#[test]
fn evaluation_and_getters_allocate_nothing() {
    let r = robot("6j4c");
    let (n, nc) = (6, 4);
    let alpha = [0.1, 0.2, -0.1, 0.3, 0.2, -0.2];
    let alpha_dot = [0.1; 6];
    let (mut ee, mut j, mut z, mut m, mut d) = ([0.0; 3], vec![0.0; 3 * n], vec![0.0; n * nc], vec![0.0; n * n], vec![0.0; n]);
    let (tensions, f_ext, mut acc) = ([20.0, 25.0, 30.0, 22.0], [1.0, -0.5], vec![0.0; n]);
    let before = allocations();
    for _ in 0..10 {
        unsafe {
            assert_eq!(xj_robot_evaluate(r, alpha.as_ptr(), n, alpha_dot.as_ptr(), n), OK);
            assert_eq!(xj_robot_end_effector(r, ee.as_mut_ptr(), 3), OK);
            assert_eq!(xj_robot_jacobian(r, j.as_mut_ptr(), 3 * n), OK);
            assert_eq!(xj_robot_cable_matrix(r, z.as_mut_ptr(), n * nc), OK);
            assert_eq!(xj_robot_mass_matrix(r, m.as_mut_ptr(), n * n), OK);
            assert_eq!(xj_robot_bias(r, d.as_mut_ptr(), n), OK);
            assert_eq!(xj_robot_end_effector_at(r, alpha.as_ptr(), n, ee.as_mut_ptr(), 3), OK);
            let status = xj_robot_forward_dynamics(
                r,
                alpha.as_ptr(),
                n,
                alpha_dot.as_ptr(),
                n,
                tensions.as_ptr(),
                nc,
                f_ext.as_ptr(),
                2,
                acc.as_mut_ptr(),
                n,
            );
            assert_eq!(status, OK);
            // the ABI's own errors do not allocate either
            assert_eq!(xj_robot_evaluate(r, alpha.as_ptr(), n - 1, alpha_dot.as_ptr(), n), XjStatus::XJ_ERR_SIZE as i32);
            assert_eq!(xj_robot_bias(r, std::ptr::null_mut(), n), XjStatus::XJ_ERR_NULL as i32);
        }
    }
    assert_eq!(allocations() - before, 0);
    // the counter sees the library's allocations: a constructor allocates
    let before = allocations();
    let other = robot("2j2c");
    assert!(allocations() > before, "the counting allocator does not count the ABI's allocations");
    unsafe { xj_robot_free(other) };
    unsafe { xj_robot_free(r) };
}

#[test]
fn the_raw_sensor_path_and_the_plant_encoders_allocate_nothing() {
    for (preset, source) in
        [("4j3c-force", XjJointSource::XJ_JOINTS_ENCODERS), ("3x-fully-actuated", XjJointSource::XJ_JOINTS_MOTOR_ENCODERS)]
    {
        let r = robot(preset);
        let (mut n, mut nc, mut no) = (0, 0, 0);
        assert_eq!(unsafe { xj_robot_sizes(r, &mut n, &mut nc, &mut no) }, OK);
        let mut options = fig11_sensors();
        options.joints = source as i32;
        let mut s = std::ptr::null_mut();
        assert_eq!(unsafe { xj_sensors_new(r, &options, 1e-3, &mut s) }, OK);
        let po = XjPlantOptions::DEFAULT;
        let mut p = std::ptr::null_mut();
        assert_eq!(unsafe { xj_plant_new(r, &po, &mut p) }, OK);
        let alpha0 = vec![0.05; n];
        assert_eq!(unsafe { xj_plant_set_rest(p, alpha0.as_ptr(), n) }, OK);
        let (mut bars, mut motors) = (vec![0.0; n], vec![0.0; nc]);
        let (mut a, mut ad, mut f) = (vec![0.0; n], vec![0.0; n], [0.0; 2]);
        let commands = vec![12.0; nc];
        let force = [0.3, -0.1];
        let before = allocations();
        for k in 0..200 {
            unsafe {
                assert_eq!(xj_plant_encoders(p, bars.as_mut_ptr(), n, motors.as_mut_ptr(), nc), OK);
                let readings = if source == XjJointSource::XJ_JOINTS_ENCODERS { &bars } else { &motors };
                let s = xj_sensors_measure_raw(
                    s,
                    readings.as_ptr(),
                    readings.len(),
                    force.as_ptr(),
                    2,
                    commands.as_ptr(),
                    nc,
                    a.as_mut_ptr(),
                    n,
                    ad.as_mut_ptr(),
                    n,
                    f.as_mut_ptr(),
                    2,
                );
                assert_eq!(s, OK, "{preset}: sample {k}");
                assert_eq!(xj_plant_set_commands(p, commands.as_ptr(), nc, std::ptr::null_mut()), OK);
                assert_eq!(xj_plant_step(p, 1e-4, 10), OK);
            }
        }
        assert_eq!(allocations() - before, 0, "{preset}: the raw sensor path allocated");
        assert!(a.iter().zip(&alpha0).any(|(x, y)| (x - y).abs() > 1e-4), "{preset}: the estimate did not move");
        unsafe {
            xj_plant_free(p);
            xj_sensors_free(s);
            xj_robot_free(r);
        }
    }
}

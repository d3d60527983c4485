//! The hardware path of the sensor chain (`xj_sensors_measure_raw`, readings as a
//! real robot gives them) computes what the simulated chain (`xj_sensors_measure`
//! on the plant) computes, bit for bit, when it is fed the same quantised
//! readings: the joint angles, the bar encoders (seed 001 Eq. 38) and the motor
//! encoders with the seed 003 estimator (Eq. 35), in a closed loop.

use std::ffi::CString;
use std::ptr::null;

use xjoint_c::*;

const OK: i32 = XjStatus::XJ_OK as i32;

fn quantise(v: f64, step: f64) -> f64 {
    if step > 0.0 {
        (v / step).round() * step
    } else {
        v
    }
}

fn compare(preset: &str, table: &str, options: XjSensorOptions, periods: usize) {
    let name = CString::new(preset).unwrap();
    let mut r = std::ptr::null_mut();
    assert_eq!(unsafe { xj_robot_from_preset(name.as_ptr(), &mut r) }, OK);
    let (mut n, mut nc, mut no) = (0, 0, 0);
    assert_eq!(unsafe { xj_robot_sizes(r, &mut n, &mut nc, &mut no) }, OK);
    let text = CString::new(table).unwrap();
    let mut c = std::ptr::null_mut();
    assert_eq!(unsafe { xj_controller_from_toml(r, text.as_ptr(), &mut c) }, OK);
    let mut sizes = XjControllerSizes::default();
    assert_eq!(unsafe { xj_controller_sizes(c, &mut sizes) }, OK);
    let m = sizes.n_reference;
    let (mut sim, mut raw) = (std::ptr::null_mut(), std::ptr::null_mut());
    assert_eq!(unsafe { xj_sensors_new(r, &options, 1e-3, &mut sim) }, OK);
    assert_eq!(unsafe { xj_sensors_new(r, &options, 1e-3, &mut raw) }, OK);
    let mut po = XjPlantOptions::DEFAULT;
    assert_eq!(unsafe { xj_plant_options_default(&mut po) }, OK);
    let mut p = std::ptr::null_mut();
    assert_eq!(unsafe { xj_plant_new(r, &po, &mut p) }, OK);
    let alpha0: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64 + 1.0).cos()).collect();
    assert_eq!(unsafe { xj_plant_set_rest(p, alpha0.as_ptr(), n) }, OK);
    assert_eq!(unsafe { xj_plant_set_user_force(p, [0.5, -0.2].as_ptr(), 2) }, OK);
    assert_eq!(unsafe { xj_sensors_set_start(raw, alpha0.as_ptr(), n) }, OK);
    // the reference: the start, moving slowly
    let mut start = vec![0.0; m];
    let (mut a, mut ad, mut ee, mut fe) = (vec![0.0; n], vec![0.0; n], [0.0; 3], [0.0; 2]);
    assert_eq!(unsafe { xj_plant_observe(p, a.as_mut_ptr(), n, ad.as_mut_ptr(), n, ee.as_mut_ptr(), 3, fe.as_mut_ptr(), 2) }, OK);
    start.copy_from_slice(if m == n { &alpha0[..] } else { &ee[..m] });
    let mut commands = vec![0.0; nc];
    let (mut sa, mut sad, mut sf) = (vec![0.0; n], vec![0.0; n], [0.0; 2]);
    let (mut ra, mut rad, mut rf) = (vec![0.0; n], vec![0.0; n], [0.0; 2]);
    let (mut bars, mut motors) = (vec![0.0; n], vec![0.0; nc]);
    for k in 0..periods {
        let t = k as f64 * 1e-3;
        // the raw readings first (the plant has not moved since the last step)
        assert_eq!(unsafe { xj_plant_observe(p, a.as_mut_ptr(), n, ad.as_mut_ptr(), n, ee.as_mut_ptr(), 3, fe.as_mut_ptr(), 2) }, OK);
        assert_eq!(unsafe { xj_plant_encoders(p, bars.as_mut_ptr(), n, motors.as_mut_ptr(), nc) }, OK);
        let readings: Vec<f64> = match options.joints {
            0 => a.clone(),
            1 => bars.iter().map(|v| quantise(*v, options.joint_resolution)).collect(),
            _ => motors.iter().map(|v| quantise(*v, options.motor_resolution)).collect(),
        };
        let s = unsafe {
            xj_sensors_measure_raw(
                raw,
                readings.as_ptr(),
                readings.len(),
                fe.as_ptr(),
                2,
                commands.as_ptr(),
                nc,
                ra.as_mut_ptr(),
                n,
                rad.as_mut_ptr(),
                n,
                rf.as_mut_ptr(),
                2,
            )
        };
        assert_eq!(s, OK);
        let s = unsafe { xj_sensors_measure(sim, p, commands.as_ptr(), nc, sa.as_mut_ptr(), n, sad.as_mut_ptr(), n, sf.as_mut_ptr(), 2) };
        assert_eq!(s, OK);
        assert_eq!(ra, sa, "{preset} source {}: alpha at period {k}", options.joints);
        assert_eq!(rad, sad, "{preset} source {}: alpha_dot at period {k}", options.joints);
        assert_eq!(rf, sf, "{preset}: force at period {k}");
        let mut q = start.clone();
        q[0] += 0.01 * (t * 2.0).sin();
        let q_dot: Vec<f64> = (0..m).map(|i| if i == 0 { 0.02 * (t * 2.0).cos() } else { 0.0 }).collect();
        let q_ddot = vec![0.0; m];
        let s = unsafe {
            xj_controller_step(
                c,
                sa.as_ptr(),
                n,
                sad.as_ptr(),
                n,
                sf.as_ptr(),
                2,
                q.as_ptr(),
                q_dot.as_ptr(),
                q_ddot.as_ptr(),
                m,
                null(),
                0,
                1e-3,
                commands.as_mut_ptr(),
                nc,
            )
        };
        assert_eq!(s, OK, "step {k}");
        assert_eq!(unsafe { xj_plant_set_commands(p, commands.as_ptr(), nc, std::ptr::null_mut()) }, OK);
        assert_eq!(unsafe { xj_plant_step(p, 1e-4, 10) }, OK);
    }
    // the robot moved, so the comparison saw changing readings
    assert_eq!(unsafe { xj_plant_observe(p, a.as_mut_ptr(), n, ad.as_mut_ptr(), n, ee.as_mut_ptr(), 3, fe.as_mut_ptr(), 2) }, OK);
    assert!(a.iter().zip(&alpha0).any(|(x, y)| (x - y).abs() > 1e-3), "{preset}: the robot did not move");
    // a handle serves one path
    assert_eq!(
        unsafe { xj_sensors_measure(raw, p, commands.as_ptr(), nc, sa.as_mut_ptr(), n, sad.as_mut_ptr(), n, sf.as_mut_ptr(), 2) },
        XjStatus::XJ_ERR_STATE as i32
    );
    unsafe {
        xj_plant_free(p);
        xj_sensors_free(sim);
        xj_sensors_free(raw);
        xj_controller_free(c);
        xj_robot_free(r);
    }
}

fn options(joints: XjJointSource) -> XjSensorOptions {
    XjSensorOptions {
        joints: joints as i32,
        joint_resolution: 2.0 * std::f64::consts::PI / 2f64.powi(19),
        motor_resolution: 2.0 * std::f64::consts::PI / 4096.0,
        velocity_filter_hz: 30.0,
        force_noise: 0.0,
        force_filter_hz: 30.0,
        seed: 0,
        estimator_elastic: 0,
        estimator_stiffness_at_tension: 0,
    }
}

#[test]
fn raw_joint_angles_and_bar_encoders_give_the_simulated_chain() {
    compare("4j3c-force", "kind = \"pctc\"", options(XjJointSource::XJ_JOINTS_EXACT), 1500);
    compare("4j3c-force", "kind = \"pctc\"", options(XjJointSource::XJ_JOINTS_ENCODERS), 1500);
}

#[test]
fn raw_motor_encoders_give_the_simulated_estimator() {
    compare("3x-fully-actuated", "kind = \"joint-ctc\"", options(XjJointSource::XJ_JOINTS_MOTOR_ENCODERS), 1500);
    // with the elongations predicted by seed 003 Eq. 58 (from the commands), both stiffness laws
    for at_tension in [0, 1] {
        let o = XjSensorOptions {
            estimator_elastic: 1,
            estimator_stiffness_at_tension: at_tension,
            ..options(XjJointSource::XJ_JOINTS_MOTOR_ENCODERS)
        };
        compare("3x-fully-actuated", "kind = \"joint-ctc\"", o, 1500);
    }
}

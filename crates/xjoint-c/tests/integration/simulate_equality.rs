//! A loop written against the ABI (trajectory, sensor chain, controller, plant)
//! logs what the core's `simulate` logs, bit for bit: the seed 003 §7 set-up
//! (3-X robot, joint CTC, elastic cables with motor friction, the joint angles
//! estimated from 12-bit motor encoders, 500 Hz control, 220 plant steps per
//! period), the first 3 s. (The rigid-cable Fig. 11 wall scenario is compared
//! with `xjoint simulate` itself by `examples/c/compare_fig11.py`.)

use std::ffi::CString;

use xjoint::control::trajectory::{Profile, Trajectory};
use xjoint::sim::{simulate, CableModel, ElasticCables, JointSource, PlantOptions, SensorOptions, SimOptions};
use xjoint::ControllerConfig;
use xjoint_c::*;

const OK: i32 = XjStatus::XJ_OK as i32;
const TABLE: &str = "kind = \"joint-ctc\"\nomega = 11.0\nf_min = 2.0\nt_min = 8.5\nf_max = 60.0\nfriction_compensation = false";

#[test]
fn the_abi_loop_logs_what_simulate_logs_on_the_seed003_elastic_set_up() {
    let (period, substeps, duration) = (2e-3, 220usize, 3.0);
    let target = [50f64.to_radians(); 3];
    let resolution = 2.0 * std::f64::consts::PI / 4096.0;
    // the core's run
    let robot = xjoint::presets::load("3x-fully-actuated").unwrap();
    let mut trajectory = Trajectory::new(&[0.0; 3]).unwrap();
    trajectory.pause(0.5).unwrap().move_to(&target, 2.5, Profile::Cycloidal).unwrap();
    let mut ctrl = ControllerConfig::from_toml_str(TABLE).unwrap().build(&robot).unwrap();
    let options = SimOptions {
        control_period: period,
        substeps,
        duration,
        plant: PlantOptions {
            cables: CableModel::Elastic(ElasticCables::from_robot(&robot, false).unwrap()),
            motor_friction: true,
            f_max: Some(60.0),
            ..Default::default()
        },
        sensors: SensorOptions {
            joints: JointSource::MotorEncoders { elastic: None, stiffness_at_tension: false },
            motor_resolution: resolution,
            ..Default::default()
        },
        ..Default::default()
    };
    let log = simulate(&robot, ctrl.as_mut(), &trajectory, None, &[0.0; 3], &options).unwrap();
    assert!(log.stopped.is_none(), "{:?}", log.stopped);
    // the same through the ABI
    let name = CString::new("3x-fully-actuated").unwrap();
    let table = CString::new(TABLE).unwrap();
    let (mut r, mut c, mut tr, mut s, mut p) =
        (std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut());
    let (n, nc) = (robot.n_joints(), robot.n_cables());
    unsafe {
        assert_eq!(xj_robot_from_preset(name.as_ptr(), &mut r), OK);
        assert_eq!(xj_controller_from_toml(r, table.as_ptr(), &mut c), OK);
        assert_eq!(xj_trajectory_new([0.0; 3].as_ptr(), 3, &mut tr), OK);
        assert_eq!(xj_trajectory_pause(tr, 0.5), OK);
        assert_eq!(xj_trajectory_move_to(tr, target.as_ptr(), 3, 2.5, XjProfile::XJ_CYCLOIDAL as i32), OK);
        let mut so = XjSensorOptions {
            joints: 0,
            joint_resolution: 0.0,
            motor_resolution: 0.0,
            velocity_filter_hz: 0.0,
            force_noise: 0.0,
            force_filter_hz: 0.0,
            seed: 0,
            estimator_elastic: 0,
            estimator_stiffness_at_tension: 0,
        };
        assert_eq!(xj_sensor_options_default(&mut so), OK);
        so.joints = XjJointSource::XJ_JOINTS_MOTOR_ENCODERS as i32;
        so.motor_resolution = resolution;
        assert_eq!(xj_sensors_new(r, &so, period, &mut s), OK);
        let po = XjPlantOptions { cables: XjCables::XJ_CABLES_ELASTIC as i32, motor_friction: 1, f_max: 60.0, ..XjPlantOptions::DEFAULT };
        assert_eq!(xj_plant_new(r, &po, &mut p), OK);
        assert_eq!(xj_plant_set_rest(p, [0.0; 3].as_ptr(), n), OK);
    }
    let steps = (duration / period).round() as usize;
    assert_eq!(log.rows(), steps);
    let mut commands = vec![0.0; nc];
    let (mut a, mut ad, mut f) = (vec![0.0; n], vec![0.0; n], [0.0; 2]);
    let (mut ta, mut tad, mut ee, mut fe) = (vec![0.0; n], vec![0.0; n], [0.0; 3], [0.0; 2]);
    let (mut q, mut qd, mut qdd) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]);
    let mut t_c = vec![0.0; nc];
    for k in 0..steps {
        let t = k as f64 * period;
        unsafe {
            assert_eq!(xj_sensors_measure(s, p, commands.as_ptr(), nc, a.as_mut_ptr(), n, ad.as_mut_ptr(), n, f.as_mut_ptr(), 2), OK);
            assert_eq!(xj_plant_observe(p, ta.as_mut_ptr(), n, tad.as_mut_ptr(), n, ee.as_mut_ptr(), 3, fe.as_mut_ptr(), 2), OK);
            assert_eq!(xj_trajectory_eval(tr, t, q.as_mut_ptr(), qd.as_mut_ptr(), qdd.as_mut_ptr(), 3), OK);
            let st = xj_controller_step(
                c,
                a.as_ptr(),
                n,
                ad.as_ptr(),
                n,
                f.as_ptr(),
                2,
                q.as_ptr(),
                qd.as_ptr(),
                qdd.as_ptr(),
                3,
                std::ptr::null(),
                0,
                period,
                commands.as_mut_ptr(),
                nc,
            );
            assert_eq!(st, OK, "step {k}");
            assert_eq!(xj_plant_set_commands(p, commands.as_ptr(), nc, std::ptr::null_mut()), OK);
            assert_eq!(xj_plant_step(p, period / substeps as f64, 1), OK);
            assert_eq!(xj_plant_tensions(p, t_c.as_mut_ptr(), nc), OK);
            assert_eq!(xj_plant_step(p, period / substeps as f64, substeps - 1), OK);
        }
        let row = |v: &Vec<f64>, w: usize| v[k * w..(k + 1) * w].to_vec();
        assert_eq!(ta, row(&log.alpha, n), "true joint angles at t = {t}");
        assert_eq!(a, row(&log.alpha_measured, n), "estimated joint angles at t = {t}");
        assert_eq!(ad, row(&log.alpha_dot_measured, n), "estimated rates at t = {t}");
        assert_eq!(commands, row(&log.tensions, nc), "motor tensions at t = {t}");
        assert_eq!(t_c, row(&log.cable_tensions, nc), "cable tensions at t = {t}");
    }
    // the run did move the robot and the estimate differs from the truth (elastic cables)
    assert!(ta.iter().all(|x| *x > 0.5), "{ta:?}");
    assert!(ta.iter().zip(&a).any(|(x, y)| x != y));
    unsafe {
        xj_plant_free(p);
        xj_sensors_free(s);
        xj_trajectory_free(tr);
        xj_controller_free(c);
        xj_robot_free(r);
    }
}

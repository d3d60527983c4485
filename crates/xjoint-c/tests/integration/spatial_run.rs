//! `xj_simulate_spatial` runs the core's spatial closed loop (`simulate_spatial_on`, what
//! `xjoint.simulate_spatial` and `xjoint simulate` of a spatial scenario call) bit for bit, for
//! the spatial laws beside the task controller: joint CTC with the base motor (the 3-X robot of
//! seed 003 on a base, motor friction, joint encoders with filtered rates), PHFMC and admittance
//! against a wall tilted out of the chain's plane (the 4J3C robot on its base, force noise and
//! filter); its errors name the field.

use std::ffi::{c_char, CString};

use xjoint::control::trajectory::Trajectory;
use xjoint::control::{SpatialAdmittance, SpatialJointCtc, SpatialLaw, SpatialPhfmc, WallFrame};
use xjoint::sim::{
    simulate_spatial_on, JointSource, PlantOptions, SensorOptions, SpatialLog, SpatialPlantOptions, SpatialSimOptions, SpatialWall,
};
use xjoint::{Gains, JointCtcOptions, SpatialRobot, TensionLimits};
use xjoint_c::*;

const OK: i32 = XjStatus::XJ_OK as i32;

const BASE: &str =
    "\n[spatial]\njoint_planes_deg = 0.0\n\n[spatial.base]\naxis = [0.0, 1.0, 0.0]\ninertia = 5e-3\nviscous = 0.01\ntorque_max = 5.0\n";

fn last_error(law: *mut XjSpatialLaw) -> String {
    let mut buf = vec![0 as c_char; 512];
    unsafe { xj_spatial_law_last_error(law, buf.as_mut_ptr(), buf.len()) };
    unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
}

/// The ABI's run of `table` on `robot_text` from (q0, 0) for `duration` at rest on the
/// trajectory's start, its series against the core's log, bit for bit.
#[allow(clippy::too_many_arguments)]
fn compare(
    robot_text: &str,
    table: &str,
    core_law: &mut dyn SpatialLaw,
    q0: &[f64],
    duration: f64,
    wall: Option<XjSpatialWall>,
    desired: &[f64],
    plant: (PlantOptions, XjPlantOptions),
    sensors: (SensorOptions, XjSensorOptions),
) {
    let robot = SpatialRobot::from_toml_str(robot_text, "test").unwrap();
    let nd = robot.n_dof();
    let start = core_law.reference_values(q0, &vec![0.0; nd]).unwrap();
    let mut traj = Trajectory::new(&start).unwrap();
    traj.pause(duration).unwrap();
    let core_wall = wall.map(|w| SpatialWall::new(WallFrame::new(w.point, w.normal, w.tangent).unwrap(), w.stiffness, w.damping).unwrap());
    let timing = SpatialSimOptions { duration, control_period: 1e-3, plant_step: 2e-4, spin: 0.0 };
    let setup = SpatialPlantOptions { plant: plant.0, sensors: sensors.0 };
    let log = simulate_spatial_on(&robot, core_law, &traj, q0, &vec![0.0; nd], &timing, &setup, core_wall.as_ref(), desired).unwrap();
    let text = CString::new(robot_text).unwrap();
    let table = CString::new(table).unwrap();
    let (mut r, mut law, mut tr, mut run) = (std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut());
    unsafe {
        assert_eq!(xj_spatial_robot_from_toml(text.as_ptr(), &mut r), OK);
        let status = xj_spatial_law_from_toml(r, table.as_ptr(), &mut law);
        assert_eq!(status, OK, "{}", if law.is_null() { String::new() } else { last_error(law) });
        let (mut m, mut n_force) = (0usize, 0usize);
        assert_eq!(xj_spatial_law_sizes(law, &mut m, &mut n_force), OK);
        assert_eq!((m, n_force), (start.len(), desired.len()));
        assert_eq!(xj_trajectory_new(start.as_ptr(), start.len(), &mut tr), OK);
        assert_eq!(xj_trajectory_pause(tr, duration), OK);
        let mut o = std::mem::zeroed::<XjSpatialSimOptions>();
        assert_eq!(xj_spatial_sim_options_default(&mut o), OK);
        o.duration = duration;
        o.plant = plant.1;
        o.sensors = sensors.1;
        let w = wall;
        o.wall = w.as_ref().map_or(std::ptr::null(), |w| w as *const XjSpatialWall);
        let v0 = vec![0.0; nd];
        let (fp, fl) = if desired.is_empty() { (std::ptr::null(), 0) } else { (desired.as_ptr(), desired.len()) };
        let status = xj_simulate_spatial(r, law, tr, q0.as_ptr(), nd, v0.as_ptr(), nd, fp, fl, &o, &mut run);
        assert_eq!(status, OK, "{}", last_error(law));
        let mut rows = 0usize;
        assert_eq!(xj_spatial_run_rows(run, &mut rows), OK);
        assert_eq!(rows, log.t.len());
        let flat = |v: &[Vec<f64>]| -> Vec<f64> { v.iter().flatten().copied().collect() };
        let flat3 = |v: &[[f64; 3]]| -> Vec<f64> { v.iter().flatten().copied().collect() };
        let bits = |v: &[bool]| -> Vec<f64> { v.iter().map(|b| f64::from(u8::from(*b))).collect() };
        let expected: Vec<(&str, Vec<f64>)> = vec![
            ("t", log.t.clone()),
            ("q", flat(&log.q)),
            ("q_dot", flat(&log.q_dot)),
            ("q_measured", flat(&log.q_measured)),
            ("q_dot_measured", flat(&log.q_dot_measured)),
            ("outputs", flat(&log.outputs)),
            ("reference", flat(&log.reference)),
            ("tensions", flat(&log.tensions)),
            ("cable_tensions", flat(&log.cable_tensions)),
            ("elongation", flat(&log.elongation)),
            ("base_torque", log.base_torque.clone()),
            ("ee", flat3(&log.ee)),
            ("ee_velocity", flat3(&log.ee_velocity)),
            ("force", flat3(&log.force)),
            ("force_measured", flat3(&log.force_measured)),
            ("saturated", bits(&log.saturated)),
            ("clamped", bits(&log.clamped)),
        ];
        for (name, want) in expected {
            let c = CString::new(name).unwrap();
            let mut width = 0usize;
            assert_eq!(xj_spatial_run_width(run, c.as_ptr(), &mut width), OK, "{name}");
            assert_eq!(width * rows, want.len(), "{name}");
            let mut got = vec![f64::NAN; want.len()];
            assert_eq!(xj_spatial_run_series(run, c.as_ptr(), got.as_mut_ptr(), got.len()), OK, "{name}");
            let same = got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{name}: the ABI's series differs from the core's");
        }
        check_the_log_moved(&log);
        assert_eq!(xj_spatial_run_free(run), OK);
        assert_eq!(xj_spatial_law_free(law), OK);
        assert_eq!(xj_trajectory_free(tr), OK);
        assert_eq!(xj_spatial_robot_free(r), OK);
    }
}

fn check_the_log_moved(log: &SpatialLog) {
    let first = &log.q[0];
    assert!(log.q.iter().any(|q| q.iter().zip(first).any(|(a, b)| (a - b).abs() > 1e-9)), "the run moved");
}

fn sensors(joints: i32, resolution: f64, filter: f64, noise: f64) -> XjSensorOptions {
    let mut s = unsafe { std::mem::zeroed::<XjSensorOptions>() };
    unsafe { assert_eq!(xj_sensor_options_default(&mut s), OK) };
    s.joints = joints;
    s.joint_resolution = resolution;
    s.velocity_filter_hz = filter;
    s.force_noise = noise;
    s.force_filter_hz = filter;
    s.seed = 7;
    s
}

#[test]
fn joint_ctc_with_the_base_motor_runs_as_the_core() {
    let text = xjoint::presets::text("3x-fully-actuated").unwrap().to_string() + BASE;
    let robot = SpatialRobot::from_toml_str(&text, "test").unwrap();
    let mut q0 = vec![0.05];
    q0.extend(robot.relative_equilibrium(0.0, 0.0, None).unwrap().alpha);
    let limits = TensionLimits { f_min: 2.0, f_max: Some(150.0) };
    let options = JointCtcOptions { friction_compensation: true, coriolis: true, t_min: 8.5 };
    let mut ctrl = SpatialJointCtc::new(&robot, Gains::from_omega(15.0, 4), limits, options).unwrap();
    let table =
        "kind = \"joint-ctc\"\nomega = 15.0\nf_min = 2.0\nf_max = 150.0\nfriction_compensation = true\ncoriolis = true\nt_min = 8.5";
    let plant = PlantOptions { motor_friction: true, ..Default::default() };
    let mut xp = XjPlantOptions::DEFAULT;
    xp.motor_friction = 1;
    let res = 2.0 * std::f64::consts::PI / 2f64.powi(16);
    let s = SensorOptions {
        joints: JointSource::JointEncoders,
        joint_resolution: res,
        velocity_filter_hz: Some(30.0),
        force_filter_hz: Some(30.0),
        force_noise: 0.0,
        seed: 7,
        ..Default::default()
    };
    compare(&text, table, &mut ctrl, &q0, 0.3, None, &[], (plant, xp), (s, sensors(1, res, 30.0, 0.0)));
}

fn tilted() -> XjSpatialWall {
    let tilt = 25f64.to_radians();
    XjSpatialWall {
        point: [-0.22, 0.34, 0.04],
        normal: [tilt.cos(), 0.0, tilt.sin()],
        tangent: [0.0, 1.0, 0.0],
        stiffness: 1e5,
        damping: 200.0,
    }
}

fn at_the_wall(robot: &SpatialRobot, w: &XjSpatialWall, distance: f64) -> Vec<f64> {
    use xjoint::control::SpatialOutput;
    let n = nalgebra::Vector3::from(w.normal).normalize();
    let p = nalgebra::Vector3::from(w.point) + distance * n;
    let targets = [(SpatialOutput::X, p.x), (SpatialOutput::Y, p.y), (SpatialOutput::Z, p.z)];
    let options = xjoint::model::spatial::SpatialEquilibriumOptions { f_min: 10.0, f_max: Some(92.3), omega: 0.0, start: None };
    robot.equilibrium(&targets, &options).unwrap().q
}

#[test]
fn phfmc_and_admittance_against_a_tilted_wall_run_as_the_core() {
    let text = SpatialRobot::preset_text("4j3c-spatial").unwrap();
    let robot = SpatialRobot::preset("4j3c-spatial").unwrap();
    let w = tilted();
    let frame = WallFrame::new(w.point, w.normal, w.tangent).unwrap();
    let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
    let wall_table =
        "wall = { point = [-0.22, 0.34, 0.04], normal = [0.9063077870366499, 0.0, 0.42261826174069944], tangent = [0.0, 1.0, 0.0] }";
    assert_eq!(w.normal, [0.9063077870366499, 0.0, 0.42261826174069944]);
    let mut fs =
        (SensorOptions { force_noise: 0.05, force_filter_hz: Some(30.0), seed: 7, ..Default::default() }, sensors(0, 0.0, 0.0, 0.05));
    fs.1.force_filter_hz = 30.0;
    // PHFMC: 3 N along the normal from 2 mm in front of the wall
    let q0 = at_the_wall(&robot, &w, 0.002);
    let mut phfmc = SpatialPhfmc::new(&robot, frame.clone(), &[], Gains::from_omega(12.0, 2), 0.1, 10.0, false, limits.clone()).unwrap();
    let table = format!("kind = \"phfmc\"\nomega = 12.0\nf_min = 10.0\nf_max = 92.3\nkp_force = 0.1\nki_force = 10.0\n{wall_table}");
    compare(text, &table, &mut phfmc, &q0, 0.3, Some(w), &[3.0], (PlantOptions::default(), XjPlantOptions::DEFAULT), fs.clone());
    // admittance: K_d = 100 N/m, from 3 cm in front
    let q0 = at_the_wall(&robot, &w, 0.03);
    let mut adm =
        SpatialAdmittance::new(&robot, frame, &[], Gains::from_omega(12.0, 3), vec![2.0; 3], vec![20.0; 3], vec![100.0; 3], limits)
            .unwrap();
    let table = format!("kind = \"admittance\"\nomega = 12.0\nf_min = 10.0\nf_max = 92.3\nm_d = [2.0, 2.0, 2.0]\nd_d = [20.0, 20.0, 20.0]\nk_d = [100.0, 100.0, 100.0]\n{wall_table}");
    compare(text, &table, &mut adm, &q0, 0.3, Some(w), &[], (PlantOptions::default(), XjPlantOptions::DEFAULT), fs);
}

#[test]
fn bad_spatial_laws_and_runs_name_the_field() {
    let name = CString::new("4j3c-spatial").unwrap();
    let mut r = std::ptr::null_mut();
    unsafe {
        assert_eq!(xj_spatial_robot_from_preset(name.as_ptr(), &mut r), OK);
        for (table, field) in [
            ("kind = \"pctc\"\noutputs = [\"x\", \"y\", \"w\"]\nf_min = 10.0", "w"),
            ("kind = \"phfmc\"\nf_min = 10.0", "wall"),
            ("kind = \"admittance\"\nf_min = 10.0\nwall = { point = [0, 0, 0], normal = [1, 0, 0], tangent = [0, 1, 0] }", "m_d"),
            ("kind = \"pctc\"\noutputs = [\"x\", \"y\", \"z\"]\nf_min = 10.0\nwings = 2", "wings"),
            ("kind = \"pctc\"\noutputs = [\"x\", \"y\", \"z\"]", "f_min"),
            ("kind = \"joint\"\nf_min = 1.0", "kind"),
            ("kind = \"phfmc\"\nf_min = 10.0\nwall = { point = [0, 0, 0], normal = [0, 0, 0], tangent = [0, 1, 0] }", "wall.normal"),
        ] {
            let t = CString::new(table).unwrap();
            let mut law = std::ptr::null_mut();
            let status = xj_spatial_law_from_toml(r, t.as_ptr(), &mut law);
            assert_ne!(status, OK, "{table}");
            assert!(law.is_null());
            let mut buf = vec![0 as c_char; 512];
            xj_last_error(buf.as_mut_ptr(), buf.len());
            let msg = std::ffi::CStr::from_ptr(buf.as_ptr()).to_string_lossy().into_owned();
            assert!(msg.contains(field), "{table}: {msg}");
        }
        // a run with a wrong q0 length names q0
        let t = CString::new("kind = \"pctc\"\noutputs = [\"x\", \"y\", \"z\"]\nf_min = 10.0").unwrap();
        let (mut law, mut tr, mut run) = (std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut());
        assert_eq!(xj_spatial_law_from_toml(r, t.as_ptr(), &mut law), OK);
        assert_eq!(xj_trajectory_new([0.3, 0.2, 0.0].as_ptr(), 3, &mut tr), OK);
        let mut o = std::mem::zeroed::<XjSpatialSimOptions>();
        assert_eq!(xj_spatial_sim_options_default(&mut o), OK);
        let q = [0.0; 4];
        assert_ne!(xj_simulate_spatial(r, law, tr, q.as_ptr(), 4, q.as_ptr(), 4, std::ptr::null(), 0, &o, &mut run), OK);
        assert!(run.is_null());
        assert!(last_error(law).contains("q0"), "{}", last_error(law));
        o.plant.integrator = 1;
        let q = [0.0; 5];
        assert_ne!(xj_simulate_spatial(r, law, tr, q.as_ptr(), 5, q.as_ptr(), 5, std::ptr::null(), 0, &o, &mut run), OK);
        assert!(last_error(law).contains("integrator"), "{}", last_error(law));
        assert_eq!(xj_spatial_law_free(law), OK);
        assert_eq!(xj_trajectory_free(tr), OK);
        assert_eq!(xj_spatial_robot_free(r), OK);
    }
}

//! Times the 4J3C contact-supervisor wall run of the sim benchmark over 30 s once per
//! integrator (criterion does the careful measurement; this is for profiling):
//! `cargo run --release -p xjoint --example sim_timing [rk4|euler] [sensors]`; with
//! `sensors`, those of the scenario file (19-bit joint encoders, 30 Hz filters, force noise).
use std::time::Instant;
use xjoint::control::{ContactSupervisor, Phfmc, TaskController, TaskLaw};
use xjoint::plant::{Integrator, PlantOptions};
use xjoint::sim::{simulate, SimOptions, Wall};
use xjoint::trajectory::{Profile, Trajectory};
use xjoint::{presets, Gains, Outputs, TensionLimits};

fn main() {
    let only = std::env::args().nth(1);
    let sensors = if std::env::args().nth(2).as_deref() == Some("sensors") {
        xjoint::sensors::SensorOptions {
            joints: xjoint::sensors::JointSource::JointEncoders,
            joint_resolution: 2.0 * std::f64::consts::PI / 2f64.powi(19),
            velocity_filter_hz: Some(30.0),
            force_noise: 0.05,
            force_filter_hz: Some(30.0),
            seed: 11,
            ..Default::default()
        }
    } else {
        Default::default()
    };
    let robot = presets::load("4j3c-force").unwrap();
    let eq = robot
        .equilibrium(&[xjoint::Target::X(-0.19), xjoint::Target::Y(0.34)], &xjoint::EquilibriumOptions { f_min: 10.0, ..Default::default() })
        .unwrap();
    let mut tr = Trajectory::new(&[-0.19, 0.34]).unwrap();
    for _ in 0..3 {
        for (to, d) in [([-0.23, 0.34], 1.0), ([-0.23, 0.29], 3.0), ([-0.23, 0.34], 3.0), ([-0.19, 0.34], 1.0)] {
            tr.move_to(&to, d, Profile::Cycloidal).unwrap().pause(1.0).unwrap();
        }
    }
    let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
    let xy = || Outputs::parse("xy").unwrap();
    for (label, integrator) in [("rk4", Integrator::Rk4), ("euler", Integrator::SemiImplicitEuler)] {
        if only.as_deref().is_some_and(|o| o != label) {
            continue;
        }
        let pctc = TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(12.0, 2), limits.clone()).unwrap();
        let phfmc = Phfmc::new(&robot, xy(), Outputs::parse("x").unwrap(), Gains::from_omega(12.0, 1), vec![0.1], vec![10.0], false, limits.clone()).unwrap();
        let mut ctrl = ContactSupervisor::new(pctc, phfmc, 0.5, 1.0).unwrap();
        let options = SimOptions {
            duration: 30.0,
            wall: Some(Wall { position: -0.22, normal_sign: 1.0, stiffness: 1e5, damping: 200.0, friction: 0.1 }),
            plant: PlantOptions { integrator, ..Default::default() },
            sensors: sensors.clone(),
            ..Default::default()
        };
        let t = Instant::now();
        simulate(&robot, &mut ctrl, &tr, Some(&[3.0]), &eq.alpha, &options).unwrap();
        let s = t.elapsed().as_secs_f64();
        println!("{label}: 30 s simulated in {s:.3} s, {:.0}x real time", 30.0 / s);
    }
}

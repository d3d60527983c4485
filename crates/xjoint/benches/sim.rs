//! Simulation speed: the 4J3C contact supervisor (PCTC -> PHFMC at 3 N) on the wall of seed
//! 000 Fig. 11, 30 s at 1 kHz control and 10 kHz plant (semi-implicit Euler, and RK4), with the
//! sensors of the scenario file `examples/seed000-fig11-phfmc-wall.toml` (19-bit joint
//! encoders, 30 Hz Butterworth filters on the velocities and the force, force noise) and with
//! ideal sensors. The figure of merit is the real-time factor = 30 s / the time per iteration
//! (issue 6 asks >= 200).
use criterion::{criterion_group, criterion_main, Criterion};
use xjoint::control::{ContactSupervisor, Phfmc, TaskController, TaskLaw};
use xjoint::plant::{Integrator, PlantOptions};
use xjoint::sensors::{JointSource, SensorOptions};
use xjoint::sim::{simulate, SimOptions, Wall};
use xjoint::trajectory::{Profile, Trajectory};
use xjoint::{presets, Gains, Outputs, TensionLimits};

const DURATION: f64 = 30.0;

/// The robot, the path (the scenario's, three times over) and the start pose.
fn setup() -> (xjoint::Robot, Trajectory, Vec<f64>) {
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
    (robot, tr, eq.alpha.clone())
}

fn scenario_sensors() -> SensorOptions {
    SensorOptions {
        joints: JointSource::JointEncoders,
        joint_resolution: 2.0 * std::f64::consts::PI / 2f64.powi(19),
        velocity_filter_hz: Some(30.0),
        force_noise: 0.05,
        force_filter_hz: Some(30.0),
        seed: 11,
        ..Default::default()
    }
}

fn bench(c: &mut Criterion) {
    let (robot, tr, alpha0) = setup();
    let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
    let xy = || Outputs::parse("xy").unwrap();
    let make = || {
        let pctc = TaskController::new(&robot, TaskLaw::Pctc, xy(), Gains::from_omega(12.0, 2), limits.clone()).unwrap();
        let phfmc = Phfmc::new(&robot, xy(), Outputs::parse("x").unwrap(), Gains::from_omega(12.0, 1), vec![0.1], vec![10.0], false, limits.clone()).unwrap();
        ContactSupervisor::new(pctc, phfmc, 0.5, 1.0).unwrap()
    };
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    let cases = [
        ("semi-implicit Euler, scenario sensors", Integrator::SemiImplicitEuler, scenario_sensors()),
        ("semi-implicit Euler, ideal sensors", Integrator::SemiImplicitEuler, SensorOptions::default()),
        ("RK4, scenario sensors", Integrator::Rk4, scenario_sensors()),
    ];
    for (label, integrator, sensors) in cases {
        let options = SimOptions {
            duration: DURATION,
            wall: Some(Wall { position: -0.22, normal_sign: 1.0, stiffness: 1e5, damping: 200.0, friction: 0.1 }),
            plant: PlantOptions { integrator, f_max: Some(92.3), ..Default::default() },
            sensors,
            ..Default::default()
        };
        g.bench_function(format!("4j3c supervisor wall, 30 s simulated, {label}"), |b| {
            b.iter(|| {
                let mut ctrl = make();
                let log = simulate(&robot, &mut ctrl, &tr, Some(&[3.0]), &alpha0, &options).unwrap();
                assert!(log.stopped.is_none(), "{:?}", log.stopped);
                log
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

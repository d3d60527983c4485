//! Simulation speed: the 4J3C contact supervisor (PCTC -> PHFMC at 3 N) on the wall of seed
//! 000 Fig. 11, 1 kHz control, 10 kHz plant (RK4, and semi-implicit Euler), ideal sensors. The
//! figure of merit is the real-time factor = simulated time / wall-clock time (issue 6 asks
//! >= 200 for 30 s).
use criterion::{criterion_group, criterion_main, Criterion};
use xjoint::control::{ContactSupervisor, Phfmc, TaskController, TaskLaw};
use xjoint::plant::{Integrator, PlantOptions};
use xjoint::sim::{simulate, SimOptions, Wall};
use xjoint::trajectory::{Profile, Trajectory};
use xjoint::{presets, Gains, Outputs, TensionLimits};

fn setup() -> (xjoint::Robot, Trajectory, Vec<f64>) {
    let robot = presets::load("4j3c-force").unwrap();
    let eq = robot
        .equilibrium(&[xjoint::Target::X(-0.19), xjoint::Target::Y(0.34)], &xjoint::EquilibriumOptions { f_min: 10.0, ..Default::default() })
        .unwrap();
    let mut tr = Trajectory::new(&[-0.19, 0.34]).unwrap();
    for (to, d) in [([-0.23, 0.34], 1.0), ([-0.23, 0.29], 3.0), ([-0.23, 0.34], 3.0), ([-0.19, 0.34], 1.0)] {
        tr.move_to(&to, d, Profile::Cycloidal).unwrap().pause(1.0).unwrap();
    }
    (robot, tr, eq.alpha.clone())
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
    for (label, integrator) in [("RK4", Integrator::Rk4), ("semi-implicit Euler", Integrator::SemiImplicitEuler)] {
        let options = SimOptions {
            duration: 1.0,
            wall: Some(Wall { position: -0.22, normal_sign: 1.0, stiffness: 1e5, damping: 200.0, friction: 0.1 }),
            plant: PlantOptions { integrator, ..Default::default() },
            ..Default::default()
        };
        g.bench_function(format!("4j3c supervisor wall, 1 s simulated, {label}"), |b| {
            b.iter(|| {
                let mut ctrl = make();
                simulate(&robot, &mut ctrl, &tr, Some(&[3.0]), &alpha0, &options).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

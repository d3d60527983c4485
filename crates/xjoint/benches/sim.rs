//! Simulation speed: the 4J3C contact supervisor (PCTC -> PHFMC at 3 N) on the wall of seed
//! 000 Fig. 11, 30 s at 1 kHz control and 10 kHz plant (semi-implicit Euler, and RK4), with the
//! sensors of the scenario file `examples/seed000-fig11-phfmc-wall.toml` (19-bit joint
//! encoders, 30 Hz Butterworth filters on the velocities and the force, force noise) and with
//! ideal sensors. The figure of merit is the real-time factor = 30 s / the time per iteration
//! (the goal set for the simulator: >= 200).
use criterion::{criterion_group, criterion_main, Criterion};
use xjoint::sim::plant::Integrator;
use xjoint::sim::sensors::SensorOptions;
use xjoint::sim::simulate;

#[path = "support/wall_run.rs"]
mod wall_run;

fn bench(c: &mut Criterion) {
    let (robot, tr, alpha0) = wall_run::setup();
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    let cases = [
        ("semi-implicit Euler, scenario sensors", Integrator::SemiImplicitEuler, wall_run::scenario_sensors()),
        ("semi-implicit Euler, ideal sensors", Integrator::SemiImplicitEuler, SensorOptions::default()),
        ("RK4, scenario sensors", Integrator::Rk4, wall_run::scenario_sensors()),
    ];
    for (label, integrator, sensors) in cases {
        let options = wall_run::options(integrator, sensors);
        g.bench_function(format!("4j3c supervisor wall, 30 s simulated, {label}"), |b| {
            b.iter(|| {
                let mut ctrl = wall_run::controller(&robot);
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

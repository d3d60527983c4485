//! Times the 4J3C contact-supervisor wall run of the sim benchmark over 30 s once per
//! integrator (criterion does the careful measurement; this is for profiling):
//! `cargo run --release -p xjoint --example sim_timing [rk4|euler] [sensors]`; with
//! `sensors`, those of the scenario file (19-bit joint encoders, 30 Hz filters, force noise),
//! else ideal sensors.
use std::time::Instant;
use xjoint::sim::plant::Integrator;
use xjoint::sim::simulate;

#[path = "../benches/support/wall_run.rs"]
mod wall_run;

fn main() {
    let only = std::env::args().nth(1);
    let sensors = if std::env::args().nth(2).as_deref() == Some("sensors") { wall_run::scenario_sensors() } else { Default::default() };
    let (robot, tr, alpha0) = wall_run::setup();
    for (label, integrator) in [("rk4", Integrator::Rk4), ("euler", Integrator::SemiImplicitEuler)] {
        if only.as_deref().is_some_and(|o| o != label) {
            continue;
        }
        let mut ctrl = wall_run::controller(&robot);
        let options = wall_run::options(integrator, sensors.clone());
        let t = Instant::now();
        let log = simulate(&robot, &mut ctrl, &tr, Some(&[3.0]), &alpha0, &options).unwrap();
        let s = t.elapsed().as_secs_f64();
        assert!(log.stopped.is_none(), "{:?}", log.stopped);
        println!("{label}: {} s simulated in {s:.3} s, {:.0}x real time", wall_run::DURATION, wall_run::DURATION / s);
    }
}

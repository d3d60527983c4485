//! The closed loop's cost per control period (issue 34): the 4J3C preset under PCTC on x, y
//! (1 ms control period, RK4 plant) along a 5 cm move and back, `substeps` plant steps per
//! period; prints the wall-clock time per period. A fit over 1 to 20 substeps
//! (`benchmarks/bench_period.py`) splits it into the plant step and the rest (sensors,
//! controller, log): `cargo run --release -p xjoint --example period_cost SUBSTEPS SECONDS [sensors]`.
use std::time::Instant;
use xjoint::control::trajectory::{Profile, Trajectory};
use xjoint::sim::plant::{Integrator, PlantOptions};
use xjoint::sim::{simulate, SimOptions};
use xjoint::{presets, Gains, Outputs, TaskController, TaskLaw, TensionLimits};

#[path = "../benches/support/wall_run.rs"]
#[allow(dead_code)]
mod wall_run;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(substeps), Some(seconds)) = (args.get(1).and_then(|s| s.parse().ok()), args.get(2).and_then(|s| s.parse::<f64>().ok()))
    else {
        eprintln!("usage: period_cost SUBSTEPS SECONDS [sensors]");
        std::process::exit(2);
    };
    let sensors = if args.get(3).map(String::as_str) == Some("sensors") { wall_run::scenario_sensors() } else { Default::default() };
    let robot = presets::load("4j3c-force").expect("a preset");
    let start = [-0.19, 0.34];
    let eq = robot
        .equilibrium(&[xjoint::Target::X(start[0]), xjoint::Target::Y(start[1])], &xjoint::EquilibriumOptions::default())
        .expect("an equilibrium");
    let mut tr = Trajectory::new(&start).expect("a trajectory");
    while tr.duration() < seconds {
        tr.move_to(&[-0.21, 0.31], 1.0, Profile::Cycloidal).expect("a move");
        tr.move_to(&start, 1.0, Profile::Cycloidal).expect("a move");
    }
    let limits = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
    let mut ctrl = TaskController::new(&robot, TaskLaw::Pctc, Outputs::parse("xy").expect("letters"), Gains::from_omega(12.0, 2), limits)
        .expect("a controller");
    let options = SimOptions {
        duration: seconds,
        control_period: 1e-3,
        substeps,
        plant: PlantOptions { integrator: Integrator::Rk4, f_max: Some(92.3), ..Default::default() },
        sensors,
        ..Default::default()
    };
    let t = Instant::now();
    let log = simulate(&robot, &mut ctrl, &tr, None, &eq.alpha, &options).expect("a run");
    let s = t.elapsed().as_secs_f64();
    assert!(log.stopped.is_none(), "{:?}", log.stopped);
    println!("{substeps} {:.4} us_per_period", s / log.rows() as f64 * 1e6);
}

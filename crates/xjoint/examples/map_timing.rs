//! Times the stability maps of the benchmarks once (criterion does the careful measurement):
//! `cargo run --release -p xjoint --example map_timing [PRESET] [THREADS]`.
use std::time::Instant;
use xjoint::analysis::maps::{reduced_angle_map, MapOptions};
use xjoint::{presets, Gains, Outputs, TaskController, TaskLaw, TensionLimits};

fn main() {
    let only = std::env::args().nth(1);
    let threads: usize = std::env::args().nth(2).and_then(|t| t.parse().ok()).unwrap_or(0);
    for (name, points) in [("3j3c-degenerate", 201), ("3j3c-prototype", 181)] {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let robot = presets::load(name).unwrap();
        let out = Outputs::parse("xy").unwrap();
        let ctrl = TaskController::new(&robot, TaskLaw::Pctc, out, Gains::from_omega(10.0, 2), TensionLimits { f_min: 10.0, f_max: None })
            .unwrap();
        let axis: Vec<f64> = (0..points).map(|i| (-90.0 + 180.0 * i as f64 / (points - 1) as f64).to_radians()).collect();
        let t = Instant::now();
        let map = reduced_angle_map(&robot, &ctrl, out, &[axis.clone(), axis], &MapOptions { threads, ..Default::default() }).unwrap();
        let feasible = map.feasible.iter().filter(|f| **f).count();
        println!(
            "{name}: {points}x{points} PCTC map in {:.3} s, feasible {feasible}, unstable share {:.2} %",
            t.elapsed().as_secs_f64(),
            100.0 * map.unstable_share()
        );
    }
}

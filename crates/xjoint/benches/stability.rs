//! Stability analysis: one closed-loop linearisation plus eigenvalues (3J3C,
//! 6J4C; differenced controller and closed form), a 201 x 201 PCTC map of the
//! degenerate 3J3C, and a 181 x 181 PCTC map of the 3J3C prototype including
//! the equilibrium solves. Run with `cargo bench -p xjoint --bench stability`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use xjoint::analysis::maps::{reduced_angle_map, MapOptions};
use xjoint::analysis::{linearize, linearize_task_law, max_real_part};
use xjoint::{presets, EquilibriumOptions, Gains, Outputs, Reference, Target, TaskController, TaskLaw, TensionLimits};

fn linearisation(c: &mut Criterion) {
    for (name, outputs, reduced) in [("3j3c-degenerate", "xy", vec![0.5, -0.8]), ("6j4c-degenerate", "xyg", vec![0.3, -0.2, 0.4])] {
        let robot = presets::load(name).unwrap();
        let out = Outputs::parse(outputs).unwrap();
        let m = out.len();
        let targets: Vec<Target> = reduced.iter().enumerate().map(|(g, v)| Target::Reduced(g, *v)).collect();
        let eq = robot.equilibrium(&targets, &EquilibriumOptions::default()).unwrap();
        let ee = robot.end_effector(&eq.alpha).unwrap();
        let q: Vec<f64> = out.rows().iter().map(|r| ee[*r]).collect();
        let zeros = vec![0.0; m];
        let gains = Gains::from_omega(10.0, m);
        let mut ctrl = TaskController::new(&robot, TaskLaw::Pctc, out, gains.clone(), TensionLimits { f_min: 10.0, f_max: None }).unwrap();
        c.bench_function(&format!("{name}: PCTC linearisation (differenced controller) + eigenvalues"), |b| {
            b.iter(|| {
                let r = Reference { q: &q, q_dot: &zeros, q_ddot: &zeros, force: None };
                let a = linearize(&robot, &mut ctrl, black_box(&eq.alpha), &zeros, &r, None, 1e-6).unwrap();
                max_real_part(&a)
            })
        });
        c.bench_function(&format!("{name}: PCTC linearisation (closed form) + eigenvalues"), |b| {
            b.iter(|| {
                let a = linearize_task_law(&robot, TaskLaw::Pctc, out, &gains, black_box(&eq.alpha), &eq.tensions, eq.min_cable).unwrap();
                max_real_part(&a)
            })
        });
    }
}

fn maps(c: &mut Criterion) {
    let mut group = c.benchmark_group("maps");
    group.sample_size(10).measurement_time(Duration::from_secs(20));
    for (name, points) in [("3j3c-degenerate", 201), ("3j3c-prototype", 181)] {
        let robot = presets::load(name).unwrap();
        let out = Outputs::parse("xy").unwrap();
        let ctrl = TaskController::new(&robot, TaskLaw::Pctc, out, Gains::from_omega(10.0, 2), TensionLimits { f_min: 10.0, f_max: None })
            .unwrap();
        let axis: Vec<f64> = (0..points).map(|i| (-90.0 + 180.0 * i as f64 / (points - 1) as f64).to_radians()).collect();
        let axes = [axis.clone(), axis];
        group.bench_function(format!("{name}: {points}x{points} PCTC map with equilibria"), |b| {
            b.iter(|| reduced_angle_map(&robot, &ctrl, out, black_box(&axes), &MapOptions::default()).unwrap().unstable_share())
        });
    }
    group.finish();
}

criterion_group!(benches, linearisation, maps);
criterion_main!(benches);

//! One tension distribution (closed form and QP re-solve) and one warm-started
//! equilibrium solve. Run with `cargo bench -p xjoint --bench statics`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use xjoint::{presets, EquilibriumOptions, QpTda, Target, Tda, UpperBound};

fn statics(c: &mut Criterion) {
    for name in ["4j3c-force", "6j4c"] {
        let robot = presets::load(name).unwrap();
        let n = robot.n_joints();
        let nc = robot.n_cables();
        let alpha: Vec<f64> = (0..n).map(|i| 0.3 * (i as f64 * 0.9).sin()).collect();
        let p = robot.projection(&alpha).unwrap();
        let gamma: Vec<f64> = (0..nc - 1).map(|i| 0.5 - 0.3 * i as f64).collect();
        let lower = vec![10.0; nc];
        let upper = vec![1000.0; nc];
        let mut tda = Tda::new(nc);
        c.bench_function(&format!("{name}: closed-form TDA"), |b| {
            b.iter(|| tda.solve(black_box(&p.pz), black_box(&gamma), &lower, Some(&upper), UpperBound::Saturate).unwrap().lambda)
        });
        let mut qp = QpTda::new(nc - 1, nc, true).unwrap();
        c.bench_function(&format!("{name}: QP TDA re-solve"), |b| {
            b.iter(|| qp.solve(black_box(&p.pz), black_box(&gamma), &lower, Some(&upper)).unwrap()[0])
        });
    }
    let robot = presets::load("6j4c").unwrap();
    let targets = [Target::X(-0.26), Target::Y(0.36), Target::Gamma(std::f64::consts::FRAC_PI_4)];
    let cold = robot.equilibrium(&targets, &EquilibriumOptions::default()).unwrap();
    let warm = EquilibriumOptions {
        f_min: 11.0,
        start_alpha: Some(cold.alpha.clone()),
        start_tensions: Some(cold.tensions.clone()),
        start_min_cable: Some(cold.min_cable),
        ..Default::default()
    };
    c.bench_function("6j4c: warm-started equilibrium (f_min 10 -> 11 N)", |b| {
        b.iter(|| robot.equilibrium(black_box(&targets), &warm).unwrap().residual)
    });
    c.bench_function("6j4c: cold equilibrium", |b| {
        b.iter(|| robot.equilibrium(black_box(&targets), &EquilibriumOptions::default()).unwrap().residual)
    });
}

criterion_group!(benches, statics);
criterion_main!(benches);

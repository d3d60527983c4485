//! One evaluation of the model (M, d, Z, J, J_dot alpha_dot, cable lengths)
//! and one forward-dynamics solve, on the 4J3C preset and a 26-joint chain.
//! Run with `cargo bench -p xjoint --bench model` (or `make bench`).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use xjoint::{presets, Robot};

fn state(robot: &Robot) -> (Vec<f64>, Vec<f64>) {
    let n = robot.n_joints();
    let alpha = (0..n).map(|i| 0.3 * (i as f64 * 0.9).sin()).collect();
    let alpha_dot = (0..n).map(|i| 0.5 * (i as f64 * 0.4).cos()).collect();
    (alpha, alpha_dot)
}

fn bench_robot(c: &mut Criterion, label: &str, robot: Robot) {
    let (alpha, alpha_dot) = state(&robot);
    let mut data = robot.create_data();
    c.bench_function(&format!("{label}: update (M, d, Z, J, Jdot*alpha_dot)"), |b| {
        b.iter(|| robot.evaluate(&mut data, black_box(&alpha), black_box(&alpha_dot)).unwrap())
    });
    let tensions = vec![20.0; robot.n_cables()];
    let mut acc = vec![0.0; robot.n_joints()];
    c.bench_function(&format!("{label}: update + forward dynamics"), |b| {
        b.iter(|| {
            robot.evaluate(&mut data, black_box(&alpha), black_box(&alpha_dot)).unwrap();
            robot.forward_dynamics_into(&mut data, &tensions, None, &mut acc).unwrap();
        })
    });
}

fn model(c: &mut Criterion) {
    bench_robot(c, "4j3c-force", presets::load("4j3c-force").unwrap());
    bench_robot(c, "chain-26j4c", presets::chain(26, 4).unwrap());
}

criterion_group!(benches, model);
criterion_main!(benches);

//! Rough timing of the pieces of a controller step (a developer tool; the
//! reference figures come from the criterion benches).
use std::hint::black_box;
use std::time::Instant;
use xjoint::{presets, JointGeometry};

fn time<F: FnMut()>(label: &str, mut f: F) {
    let n = 200_000;
    for _ in 0..1000 {
        f();
    }
    let t = Instant::now();
    for _ in 0..n {
        f();
    }
    println!("{label:<40} {:8.1} ns", t.elapsed().as_nanos() as f64 / n as f64);
}

fn main() {
    let robot = presets::load("4j3c-force").unwrap();
    let alpha = [0.1, 0.2, 0.3, -0.2];
    let v = [0.1, -0.1, 0.2, 0.0];
    time("JointGeometry::new x4", || {
        for a in alpha {
            black_box(JointGeometry::new(black_box(a), 0.1, 0.05));
        }
    });
    let mut ws = robot.workspace();
    time("update", || robot.update(&mut ws, black_box(&alpha), black_box(&v)).unwrap());
    let p = robot.projection(&alpha).unwrap();
    let mut tda = xjoint::Tda::new(3);
    time("TDA", || {
        black_box(tda.solve(&p.pz, &[0.5, -0.2], &[10.0; 3], Some(&[92.3; 3]), xjoint::UpperBound::Saturate).unwrap());
    });
    time("factor + solve mass", || {
        ws.factor_mass().unwrap();
    });
}

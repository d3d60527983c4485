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
    let mut data = robot.create_data();
    time("update", || robot.evaluate(&mut data, black_box(&alpha), black_box(&v)).unwrap());
    let p = robot.projection(&alpha).unwrap();
    let mut tda = xjoint::Tda::new(3);
    time("TDA", || {
        black_box(tda.solve(&p.pz, &[0.5, -0.2], &[10.0; 3], Some(&[92.3; 3]), xjoint::UpperBound::Saturate).unwrap());
    });
    time("factor + solve mass", || {
        data.factor_mass().unwrap();
    });
    use xjoint::{Controller, Gains, Measurement, Outputs, Reference, TaskController, TaskLaw, TensionLimits};
    let ee = robot.end_effector(&alpha).unwrap();
    let q = [ee[0] + 0.005, ee[1]];
    let m = Measurement { alpha: &alpha, alpha_dot: &v, f_ext: None };
    let r = Reference { q: &q, q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
    for law in [TaskLaw::Ctc, TaskLaw::Pctc] {
        let mut c = TaskController::new(
            &robot,
            law,
            Outputs::parse("xy").unwrap(),
            Gains::from_omega(12.0, 2),
            TensionLimits { f_min: 10.0, f_max: Some(92.3) },
        )
        .unwrap();
        time(&format!("{law:?} step"), || {
            black_box(c.step(&m, &r, 1e-3).unwrap());
        });
        time(&format!("{law:?} output"), || {
            black_box(c.output(&m, &r).unwrap());
        });
    }
    let p = robot.projection(&alpha).unwrap();
    time("projection (nalgebra SVD, allocating)", || {
        black_box(xjoint::projection(&p.pz.transpose()).ok());
    });
}

#[allow(dead_code)]
fn unused() {}

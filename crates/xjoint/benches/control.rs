//! One step of each controller on the 4J3C preset, PCTC on a 26-joint chain,
//! and the joint CTC on the 3-X robot. Run with `cargo bench -p xjoint --bench control`.
//! Each iteration alternates between two measurements, as in a real loop (a
//! controller evaluates the model once per new measurement and reuses it for
//! a repeated one, which a constant measurement would otherwise measure).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use xjoint::{
    presets, Admittance, ContactSupervisor, Controller, Gains, JointCtc, JointCtcOptions, Measurement, Outputs, Phfmc, Reference,
    TaskController, TaskLaw, TensionLimits,
};

fn control(c: &mut Criterion) {
    let robot = presets::load("4j3c-force").unwrap();
    let xy = Outputs::parse("xy").unwrap();
    let lim = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
    let alpha = [0.1, 0.2, 0.3, -0.2];
    let ee = robot.end_effector(&alpha).unwrap();
    let q = [ee[0] + 0.005, ee[1]];
    let f_ext = [2.0, 0.1];
    let alpha2 = [0.1001, 0.2, 0.3, -0.2];
    let ms = [
        Measurement { alpha: &alpha, alpha_dot: &[0.1, -0.1, 0.2, 0.0], f_ext: Some(&f_ext) },
        Measurement { alpha: &alpha2, alpha_dot: &[0.1, -0.1, 0.2, 0.0], f_ext: Some(&f_ext) },
    ];
    let r = Reference { q: &q, q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: Some(&[3.0]) };
    let phfmc = || {
        Phfmc::new(&robot, xy, Outputs::parse("x").unwrap(), Gains::from_omega(12.0, 1), vec![0.1], vec![10.0], false, lim.clone()).unwrap()
    };
    let pctc = || TaskController::new(&robot, TaskLaw::Pctc, xy, Gains::from_omega(12.0, 2), lim.clone()).unwrap();
    let mut controllers: Vec<(&str, Box<dyn Controller>)> = vec![
        ("task CTC", Box::new(TaskController::new(&robot, TaskLaw::Ctc, xy, Gains::from_omega(12.0, 2), lim.clone()).unwrap())),
        ("PCTC", Box::new(pctc())),
        ("PHFMC", Box::new(phfmc())),
        (
            "admittance",
            Box::new(
                Admittance::new(&robot, xy, Gains::from_omega(12.0, 2), vec![1.0; 2], vec![40.0; 2], vec![100.0; 2], lim.clone()).unwrap(),
            ),
        ),
        ("contact supervisor", Box::new(ContactSupervisor::new(pctc(), phfmc(), 0.5, 1.0).unwrap())),
    ];
    // the supervisor stays on the wall when the desired x is beyond it (x_d < x for normal_sign = 1);
    // with the reference of the others it would switch mode at every step and each of its two
    // controllers would see a repeated measurement (a cached model evaluation)
    let q_wall = [ee[0] - 0.005, ee[1]];
    let r_wall = Reference { q: &q_wall, ..r };
    for (name, ctrl) in controllers.iter_mut() {
        let reference = if *name == "contact supervisor" { &r_wall } else { &r };
        c.bench_function(&format!("4j3c-force: {name} step"), |b| {
            let mut k = 0;
            b.iter(|| {
                k ^= 1;
                ctrl.step(black_box(&ms[k]), black_box(reference), 1e-3).expect("the benchmarked step succeeds")[0]
            })
        });
    }
    let chain = presets::chain(26, 4).unwrap();
    let alpha: Vec<f64> = (0..26).map(|i| 0.05 * (i as f64 * 0.7).sin()).collect();
    let ee = chain.end_effector(&alpha).unwrap();
    let q = [ee[0], ee[1] - 0.01, ee[2]];
    let mut pctc = TaskController::new(
        &chain,
        TaskLaw::Pctc,
        Outputs::parse("xyg").unwrap(),
        Gains::from_omega(10.0, 3),
        TensionLimits { f_min: 10.0, f_max: None },
    )
    .unwrap();
    let mut alpha2 = alpha.clone();
    alpha2[0] += 1e-4;
    let ms = [
        Measurement { alpha: &alpha, alpha_dot: &[0.0; 26], f_ext: None },
        Measurement { alpha: &alpha2, alpha_dot: &[0.0; 26], f_ext: None },
    ];
    let r = Reference { q: &q, q_dot: &[0.0; 3], q_ddot: &[0.0; 3], force: None };
    c.bench_function("chain-26j4c: PCTC step", |b| {
        let mut k = 0;
        b.iter(|| {
            k ^= 1;
            pctc.step(black_box(&ms[k]), black_box(&r), 1e-3).unwrap()[0]
        })
    });
    let x3 = presets::load("3x-fully-actuated").unwrap();
    let mut ctc =
        JointCtc::new(&x3, Gains::from_omega(11.0, 3), TensionLimits { f_min: 2.0, f_max: None }, JointCtcOptions::default()).unwrap();
    let m = Measurement { alpha: &[0.1, 0.2, 0.3], alpha_dot: &[0.1, 0.0, -0.1], f_ext: None };
    let r = Reference { q: &[0.12, 0.2, 0.3], q_dot: &[0.1, 0.1, 0.0], q_ddot: &[0.5, 0.0, 0.0], force: None };
    c.bench_function("3x-fully-actuated: joint CTC step", |b| b.iter(|| ctc.step(black_box(&m), black_box(&r), 2e-3).unwrap()[0]));
}

criterion_group!(benches, control);
criterion_main!(benches);

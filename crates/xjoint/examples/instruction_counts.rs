//! The workloads of the instruction-count guard (`benchmarks/instruction_counts.py`, run by
//! `make bench-guard` under valgrind's callgrind): `instruction_counts CASE REPS` builds the
//! case's inputs, then runs its workload REPS times, single-threaded. The guard counts the
//! instructions of REPS and of 0 repetitions and takes the difference per repetition, so the
//! set-up (parsing the preset, building the controller) is left out.
//!
//! Cases: `evaluate` (the 4J3C model evaluation), `pctc-step` (a 4J3C PCTC step, alternating
//! two measurements as in a loop), `plant-step` (a 4J3C rigid plant RK4 step at 0.2 ms under
//! constant tensions), `map-21` (the 3-X prototype's 21 x 21 PCTC map, one thread).
use std::hint::black_box;
use xjoint::analysis::maps::{reduced_angle_map, MapOptions};
use xjoint::sim::{Integrator, Plant, PlantOptions};
use xjoint::{presets, Controller, Gains, Measurement, Outputs, Reference, TaskController, TaskLaw, TensionLimits};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(case), Some(reps)) = (args.get(1), args.get(2).and_then(|r| r.parse::<usize>().ok())) else {
        eprintln!("usage: instruction_counts evaluate|pctc-step|plant-step|map-21 REPS");
        std::process::exit(2);
    };
    let xy = Outputs::parse("xy").expect("valid letters");
    let sum = match case.as_str() {
        "evaluate" => {
            let robot = presets::load("4j3c-force").expect("a preset");
            let mut data = robot.create_data();
            let (alpha, alpha_dot) = ([0.1, 0.2, 0.3, -0.2], [0.1, -0.1, 0.2, 0.0]);
            let mut s = 0.0;
            for k in 0..reps {
                let a = [alpha[0] + 1e-4 * (k % 7) as f64, alpha[1], alpha[2], alpha[3]];
                robot.evaluate(&mut data, black_box(&a), black_box(&alpha_dot)).expect("evaluates");
                s += data.mass[(0, 0)];
            }
            s
        }
        "pctc-step" => {
            let robot = presets::load("4j3c-force").expect("a preset");
            let lim = TensionLimits { f_min: 10.0, f_max: Some(92.3) };
            let mut ctrl = TaskController::new(&robot, TaskLaw::Pctc, xy, Gains::from_omega(12.0, 2), lim).expect("a controller");
            let (alpha, alpha2) = ([0.1, 0.2, 0.3, -0.2], [0.1001, 0.2, 0.3, -0.2]);
            let ee = robot.end_effector(&alpha).expect("a pose");
            let q = [ee[0] + 0.005, ee[1]];
            let v = [0.1, -0.1, 0.2, 0.0];
            let ms =
                [Measurement { alpha: &alpha, alpha_dot: &v, f_ext: None }, Measurement { alpha: &alpha2, alpha_dot: &v, f_ext: None }];
            let r = Reference { q: &q, q_dot: &[0.0; 2], q_ddot: &[0.0; 2], force: None };
            let mut s = 0.0;
            for k in 0..reps {
                s += ctrl.step(black_box(&ms[k % 2]), black_box(&r), 1e-3).expect("a step")[0];
            }
            s
        }
        "plant-step" => {
            let robot = presets::load("4j3c-force").expect("a preset");
            let options = PlantOptions { integrator: Integrator::Rk4, ..Default::default() };
            let mut plant = Plant::new(&robot, options).expect("a plant");
            plant.set_rest(&[0.1, 0.2, 0.3, -0.2]).expect("a start");
            plant.set_commands(&[20.0, 15.0, 25.0]).expect("commands");
            let mut none = |_: &xjoint::Data, _: &[f64]| [0.0; 3];
            for _ in 0..reps {
                plant.step(black_box(2e-4), &mut none).expect("a step");
            }
            plant.alpha()[0]
        }
        "map-21" => {
            let robot = presets::load("3j3c-prototype").expect("a preset");
            let lim = TensionLimits { f_min: 10.0, f_max: None };
            let ctrl = TaskController::new(&robot, TaskLaw::Pctc, xy, Gains::from_omega(10.0, 2), lim).expect("a controller");
            let axis: Vec<f64> = (0..21).map(|i| (-80.0 + 8.0 * i as f64).to_radians()).collect();
            let options = MapOptions { threads: 1, ..Default::default() };
            let mut s = 0.0;
            for _ in 0..reps {
                let map = reduced_angle_map(&robot, &ctrl, xy, &[axis.clone(), axis.clone()], &options).expect("a map");
                s += map.unstable_share();
            }
            s
        }
        other => {
            eprintln!("unknown case {other:?}");
            std::process::exit(2);
        }
    };
    println!("{case} {reps}: {sum}");
}

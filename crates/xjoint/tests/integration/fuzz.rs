//! Property tests: mutated robot descriptions of the presets and adversarial
//! arguments to evaluate, the statics, the controllers, the tension distribution, the
//! linearisations and short simulations. The promise: Ok with finite outputs, or a typed
//! `Error` with a message; never a panic (proptest reports one as a failure), never an
//! abort (the test process would die). Seeded (the same cases every run), 64 cases per
//! target in `make test`; `XJOINT_PROPTEST_CASES=10000` is the long run.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

use xjoint::analysis::{linearize_discrete_state_space, linearize_state_space, Contact};
use xjoint::control::trajectory::{Profile, Trajectory};
use xjoint::sim::{simulate, SimOptions, Wall};
use xjoint::{
    presets, ControllerConfig, ControllerKind, EquilibriumOptions, Measurement, QpTda, Reference, Robot, Target, Tda, UpperBound,
};

fn config() -> Config {
    let cases = std::env::var("XJOINT_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(64);
    Config { cases, rng_seed: RngSeed::Fixed(17), failure_persistence: None, max_shrink_iters: 512, ..Config::default() }
}

/// Numbers a user (or a bug upstream) may pass: ordinary ones, and the edges.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -1.5..1.5f64,
        2 => -200.0..200.0f64,
        1 => prop::sample::select(vec![0.0, -0.0, 1.0, -1.0, 1e300, -1e300, 1e-300, 5e-324, f64::MAX, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    ]
}

/// A vector of `n` numbers, sometimes of another length.
fn vector(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![8 => prop::collection::vec(number(), n), 1 => prop::collection::vec(number(), 0..8)]
}

/// A small positive step (a period, dt, eps) drawn in `range`, sometimes an edge number.
fn step_in(range: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
    prop_oneof![4 => range, 1 => number()]
}

fn finite(what: &str, values: &[f64]) -> Result<(), TestCaseError> {
    prop_assert!(values.iter().all(|v| v.is_finite()), "{what}: a non-finite value in an Ok result: {values:?}");
    Ok(())
}

/// An Err must say something (its message names the field or quantity).
fn typed<T>(r: &xjoint::Result<T>) -> Result<(), TestCaseError> {
    if let Err(e) = r {
        prop_assert!(!e.to_string().is_empty() && !e.field().is_empty() || matches!(e, xjoint::Error::Infeasible { .. }), "{e:?}");
    }
    Ok(())
}

fn preset() -> impl Strategy<Value = &'static str> {
    prop::sample::select(presets::names())
}

// ---- robot descriptions ---------------------------------------------------------------

/// A TOML value a mutation writes.
fn toml_value() -> impl Strategy<Value = toml::Value> {
    use toml::Value;
    let int = prop::sample::select(vec![0i64, 1, -1, 2, 3, 7, 64, 65, 1000, 1001, 10_000_000_000, i64::MAX, i64::MIN]);
    prop_oneof![
        3 => number().prop_map(Value::Float),
        2 => int.prop_map(Value::Integer),
        1 => prop::sample::select(vec!["", "left", "right", "none", "x", "pulley", "over", "under", "é"]).prop_map(|s| Value::String(s.into())),
        1 => any::<bool>().prop_map(Value::Boolean),
        2 => prop::collection::vec(number(), 0..5).prop_map(|v| Value::Array(v.into_iter().map(Value::Float).collect())),
        1 => Just(Value::Table(toml::Table::new())),
    ]
}

#[derive(Clone, Debug)]
enum Mutation {
    Set(usize, toml::Value),
    Remove(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![4 => (any::<usize>(), toml_value()).prop_map(|(at, v)| Mutation::Set(at, v)), 1 => any::<usize>().prop_map(Mutation::Remove)]
}

/// Every value's path in a TOML tree (table keys and array indices).
fn paths(v: &toml::Value, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                prefix.push(k.clone());
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(i.to_string());
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn apply(root: &mut toml::Value, m: &Mutation) {
    let mut all = Vec::new();
    paths(root, &mut Vec::new(), &mut all);
    let (at, value) = match m {
        Mutation::Set(at, v) => (*at, Some(v.clone())),
        Mutation::Remove(at) => (*at, None),
    };
    let path = &all[at % all.len()];
    let mut node = &mut *root;
    for key in &path[..path.len() - 1] {
        node = match node {
            toml::Value::Table(t) => t.get_mut(key).expect("a path of the tree"),
            toml::Value::Array(a) => &mut a[key.parse::<usize>().expect("an index")],
            _ => unreachable!("paths go through tables and arrays"),
        };
    }
    let last = &path[path.len() - 1];
    match (node, value) {
        (toml::Value::Table(t), Some(v)) => {
            t.insert(last.clone(), v);
        }
        (toml::Value::Table(t), None) => {
            t.remove(last);
        }
        (toml::Value::Array(a), Some(v)) => a[last.parse::<usize>().expect("an index")] = v,
        (toml::Value::Array(a), None) => {
            a.remove(last.parse::<usize>().expect("an index"));
        }
        _ => unreachable!("paths end in tables and arrays"),
    }
}

/// What a loaded robot must survive: evaluations, and the statics while it is small.
fn exercise(robot: &Robot, alpha: &[f64]) -> Result<(), TestCaseError> {
    let n = robot.n_joints();
    let a: Vec<f64> = (0..n).map(|i| alpha[i % alpha.len()]).collect();
    let mut data = robot.create_data();
    let r = robot.evaluate(&mut data, &a, &vec![0.1; n]);
    typed(&r)?;
    if r.is_ok() {
        finite("mass", data.mass.as_slice())?;
        finite("bias", data.bias.as_slice())?;
        finite("z", data.z.as_slice())?;
        finite("ee", data.ee.as_slice())?;
        finite("jacobian", data.jacobian.as_slice())?;
        finite("lengths", data.lengths.as_slice())?;
    }
    if n > 12 {
        return Ok(()); // the statics of a long chain take seconds: the API target covers them
    }
    let rest = robot.rest_pose(None);
    typed(&rest)?;
    if let Ok(p) = &rest {
        finite("rest pose", &p.alpha)?;
        finite("rest residual", &[p.residual, p.min_stiffness])?;
    }
    let targets: Vec<Target> = (0..robot.n_cables().saturating_sub(1)).map(|i| Target::Joint(i % n, a[i % n] * 0.5)).collect();
    let eq = robot.equilibrium(&targets, &EquilibriumOptions { max_iterations: 30, ..Default::default() });
    typed(&eq)?;
    if let Ok(e) = &eq {
        finite("equilibrium", &[e.alpha.as_slice(), e.tensions.as_slice(), &[e.residual]].concat())?;
    }
    let k = robot.stiffness(&a, &vec![10.0; robot.n_cables()], None);
    typed(&k)?;
    if let Ok(k) = &k {
        finite("stiffness", k.as_slice())?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_robot_descriptions_load_or_are_refused(name in preset(), mutations in prop::collection::vec(mutation(), 1..4),
                                                     alpha in prop::collection::vec(-1.0..1.0f64, 1..4)) {
        let mut root = toml::Value::Table(presets::text(name).unwrap().parse::<toml::Table>().unwrap());
        for m in &mutations {
            apply(&mut root, m);
        }
        let text = toml::to_string(&root).unwrap();
        let robot = Robot::from_toml_str(&text, name);
        typed(&robot)?;
        if let Ok(robot) = robot {
            exercise(&robot, &alpha)?;
        }
    }
}

// ---- API arguments --------------------------------------------------------------------

fn target() -> impl Strategy<Value = Target> {
    prop_oneof![
        number().prop_map(Target::X),
        number().prop_map(Target::Y),
        number().prop_map(Target::Gamma),
        (0usize..8, number()).prop_map(|(i, v)| Target::Joint(i, v)),
        (0usize..4, number()).prop_map(|(i, v)| Target::Reduced(i, v)),
    ]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn model_and_statics_take_any_arguments(name in preset(), alpha in vector(6), alpha_dot in vector(6), tensions in vector(4),
                                            f_ext in prop::option::of(vector(3)), targets in prop::collection::vec(target(), 0..5),
                                            f_min in number(), tolerance in number(), max_iterations in 0usize..40,
                                            start in prop::option::of(vector(6))) {
        let robot = presets::load(name).unwrap();
        let (n, nc) = (robot.n_joints(), robot.n_cables());
        let fit = |v: &[f64], k: usize| if v.len() >= k && v.len() <= 6 { v[..k].to_vec() } else { v.to_vec() };
        let (a, ad, f) = (fit(&alpha, n), fit(&alpha_dot, n), fit(&tensions, nc));
        let mut data = robot.create_data();
        let r = robot.evaluate(&mut data, &a, &ad);
        typed(&r)?;
        if r.is_ok() {
            finite("mass", data.mass.as_slice())?;
            finite("bias", data.bias.as_slice())?;
            finite("jacobian", data.jacobian.as_slice())?;
        }
        let fe = f_ext.as_deref();
        let acc = robot.forward_dynamics(&a, &ad, &f, fe);
        typed(&acc)?;
        if let Ok(v) = &acc { finite("forward dynamics", v)?; }
        let k = robot.stiffness(&a, &f, fe);
        typed(&k)?;
        if let Ok(k) = &k { finite("stiffness", k.as_slice())?; }
        let p = robot.projection(&a);
        typed(&p)?;
        if let Ok(p) = &p { finite("projection", p.pz.as_slice())?; }
        let rest = robot.rest_pose(start.as_deref().map(|s| &s[..s.len().min(n)]));
        typed(&rest)?;
        if let Ok(p) = &rest { finite("rest pose", &p.alpha)?; }
        let options = EquilibriumOptions {
            f_min, f_ext: f_ext.clone(), start_alpha: start.clone(), max_iterations, tolerance, ..Default::default()
        };
        let eq = robot.equilibrium(&targets, &options);
        typed(&eq)?;
        if let Ok(e) = &eq {
            finite("equilibrium", &[e.alpha.as_slice(), e.tensions.as_slice(), &[e.residual]].concat())?;
            prop_assert!(e.residual <= tolerance, "residual {} above the tolerance {tolerance}", e.residual);
        }
    }

    #[test]
    fn tension_distributions_take_any_matrix((nc, rows) in (1usize..6).prop_flat_map(|nc| (Just(nc), prop_oneof![3 => Just(nc - 1), 1 => 0usize..6])),
                                             entries in prop::collection::vec(number(), 36), gamma in vector(5),
                                             lower in prop::collection::vec(step_in(0.0..20.0), 5), upper in prop::option::of(vector(5)),
                                             saturate in any::<bool>()) {
        let a = nalgebra::DMatrix::from_fn(rows, nc, |i, j| entries[i * 6 + j]);
        let fit = |v: &[f64], k: usize| if v.len() >= k && v.len() <= 5 { v[..k].to_vec() } else { v.to_vec() };
        let (g, lo) = (fit(&gamma, rows), fit(&lower, nc));
        let up = upper.as_ref().map(|u| fit(u, nc));
        let policy = if saturate { UpperBound::Saturate } else { UpperBound::Fail };
        let mut tda = Tda::new(nc);
        let d = tda.solve(&a, &g, &lo, up.as_deref(), policy).map(|d| d.tensions.as_slice().to_vec());
        typed(&d)?;
        if let Ok(t) = &d { finite("closed-form tensions", t)?; }
        match QpTda::new(rows, nc, up.is_some()) {
            Ok(mut qp) => {
                let f = qp.solve(&a, &g, &lo, up.as_deref()).map(|f| f.as_slice().to_vec());
                typed(&f)?;
                if let Ok(t) = &f { finite("QP tensions", t)?; }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

// ---- controllers, linearisations, simulations ------------------------------------------

fn kind() -> impl Strategy<Value = ControllerKind> {
    prop::sample::select(ControllerKind::ALL.to_vec())
}

/// A controller of `kind` with some of its settings drawn (refused settings are a typed Err).
fn controller(
    robot: &Robot,
    kind: ControllerKind,
    omega: Option<f64>,
    f_min: Option<f64>,
    f_max: Option<f64>,
) -> xjoint::Result<Box<dyn xjoint::Controller + Send + Sync>> {
    let outputs =
        if kind == ControllerKind::JointCtc { None } else { Some(["x", "xy", "xyg"][robot.n_cables().clamp(2, 4) - 2].to_string()) };
    ControllerConfig { omega, f_min, f_max, outputs, ..ControllerConfig::of_kind(kind) }.build(robot)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn controller_steps_take_any_measurement(name in preset(), kind in kind(), omega in prop::option::of(number()),
                                             f_min in prop::option::of(number()), f_max in prop::option::of(number()),
                                             steps in prop::collection::vec((vector(6), vector(6), vector(3), vector(3), step_in(1e-4..1e-2)), 1..5),
                                             f_ext in prop::option::of(vector(2)), force in prop::option::of(vector(1))) {
        let robot = presets::load(name).unwrap();
        let built = controller(&robot, kind, omega, f_min, f_max);
        typed(&built)?;
        let Ok(mut ctrl) = built else { return Ok(()) };
        let n = robot.n_joints();
        let dim = ctrl.reference_dim();
        for (alpha, alpha_dot, q, q_dot, dt) in &steps {
            let fit = |v: &[f64], k: usize| if v.len() >= k && v.len() <= 6 { v[..k].to_vec() } else { v.to_vec() };
            let (a, ad, q, qd) = (fit(alpha, n), fit(alpha_dot, n), fit(q, dim), fit(q_dot, dim));
            let m = Measurement { alpha: &a, alpha_dot: &ad, f_ext: f_ext.as_deref() };
            let r = Reference { q: &q, q_dot: &qd, q_ddot: &qd, force: force.as_deref() };
            let out = ctrl.step(&m, &r, *dt).map(|f| f.to_vec());
            typed(&out)?;
            if let Ok(f) = &out { finite("tensions", f)?; }
            finite("controller state", ctrl.state())?;
        }
    }

    #[test]
    fn linearisations_take_any_point(name in preset(), kind in kind(), alpha in vector(6), eps in step_in(1e-8..1e-4),
                                     period in step_in(1e-4..1e-2),
                                     substeps in 0usize..40, q in vector(3)) {
        let robot = presets::load(name).unwrap();
        let built = controller(&robot, kind, None, None, None);
        typed(&built)?;
        let Ok(mut ctrl) = built else { return Ok(()) };
        let n = robot.n_joints();
        let a: Vec<f64> = if alpha.len() >= n && alpha.len() <= 6 { alpha[..n].to_vec() } else { alpha.clone() };
        let dim = ctrl.reference_dim();
        let q: Vec<f64> = if q.len() >= dim { q[..dim].to_vec() } else { q.clone() };
        let zeros = vec![0.0; dim];
        let r = Reference { q: &q, q_dot: &zeros, q_ddot: &zeros, force: None };
        let state0 = vec![0.0; ctrl.n_state()];
        let ss = linearize_state_space(&robot, ctrl.as_mut(), &a, &state0, &r, None, Contact::Free, eps, None);
        typed(&ss)?;
        if let Ok(ss) = &ss { finite("A", ss.a.as_slice())?; }
        let sampled = linearize_discrete_state_space(&robot, ctrl.as_mut(), &a, &state0, &r, None, period, substeps, eps, None);
        typed(&sampled)?;
        if let Ok(ss) = &sampled { finite("sampled A", ss.a.as_slice())?; }
    }

    #[test]
    fn short_simulations_take_any_settings(name in preset(), kind in kind(), alpha0 in vector(6), goal in vector(3),
                                           duration in prop::sample::select(vec![0.0, 0.002, 0.02, 0.05, -1.0, 1e300, f64::NAN, f64::INFINITY]),
                                           control_period in prop::sample::select(vec![1e-3, 5e-3, 2e-4, 0.0, -1e-3, 1.0, 1e-12, f64::NAN]),
                                           substeps in 0usize..12, move_time in number(), euler in any::<bool>(),
                                           wall in prop::option::of((number(), number(), number())), user_force in prop::option::of((number(), number()))) {
        let robot = presets::load(name).unwrap();
        let built = controller(&robot, kind, None, None, None);
        typed(&built)?;
        let Ok(mut ctrl) = built else { return Ok(()) };
        let n = robot.n_joints();
        let a0: Vec<f64> = if alpha0.len() >= n && alpha0.len() <= 6 { alpha0[..n].to_vec() } else { alpha0.clone() };
        let dim = ctrl.reference_dim();
        let start = vec![0.0; dim];
        let target: Vec<f64> = if goal.len() >= dim { goal[..dim].to_vec() } else { goal.clone() };
        let Ok(mut path) = Trajectory::new(&start) else { return Ok(()) };
        typed(&path.move_to(&target, move_time, Profile::Cycloidal).map(|_| ()))?;
        let mut options = SimOptions { duration, control_period, substeps, ..Default::default() };
        if euler { options.plant.integrator = xjoint::sim::plant::Integrator::SemiImplicitEuler; }
        options.wall = wall.map(|(position, normal_sign, stiffness)| Wall { position, normal_sign, stiffness, damping: 10.0, friction: 0.0 });
        options.user_force = user_force.map(|(x, y)| [x, y]);
        let force = if matches!(kind, ControllerKind::Phfmc | ControllerKind::ContactSupervisor) { Some(vec![1.0]) } else { None };
        let log = simulate(&robot, ctrl.as_mut(), &path, force.as_deref(), &a0, &options);
        typed(&log)?;
        if let Ok(log) = &log {
            finite("t", &log.t)?;
            finite("alpha", &log.alpha)?;
            finite("alpha_dot", &log.alpha_dot)?;
            finite("tensions", &log.tensions)?;
        }
    }
}

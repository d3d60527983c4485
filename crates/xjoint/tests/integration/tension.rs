//! Projection and tension distribution: properties on random torques and the presets' Z.

use crate::support::random_vector;

use nalgebra::{DMatrix, DVector};
use rand::{rngs::StdRng, Rng, SeedableRng};
use xjoint::{closed_form_applies, null_vector_of_one_sign, presets, projection, Error, QpTda, Tda, UpperBound};

fn random_alpha(n: usize, rng: &mut StdRng) -> Vec<f64> {
    random_vector(n, 1.2, rng)
}

#[test]
fn projection_has_a_positive_null_vector_on_every_preset() {
    let mut rng = StdRng::seed_from_u64(11);
    for name in presets::names() {
        let robot = presets::load(name).unwrap();
        for _ in 0..50 {
            let alpha = random_alpha(robot.n_joints(), &mut rng);
            let p = robot.projection(&alpha).unwrap();
            let nc = robot.n_cables();
            assert_eq!(p.p.shape(), (nc - 1, robot.n_joints()));
            assert!((&p.p * p.p.transpose() - DMatrix::identity(nc - 1, nc - 1)).amax() < 1e-12, "orthonormal rows");
            assert!((&p.pz * &p.n_pz).amax() < 1e-12 * p.pz.amax(), "{name}: PZ n = 0");
            assert!(p.n_pz.iter().all(|v| *v > 0.0), "{name}: n_PZ > 0");
            assert!((p.n_pz.norm() - 1.0).abs() < 1e-12);
            let sv = &p.singular_values;
            assert!(sv.iter().zip(sv.iter().skip(1)).all(|(a, b)| a >= b), "sorted");
        }
    }
}

#[test]
fn degenerate_robots_have_a_zero_singular_value_at_equal_angles() {
    for name in ["2j2c", "3j3c-degenerate", "6j4c-degenerate"] {
        let robot = presets::load(name).unwrap();
        let mm = robot.metamodules();
        let reduced: Vec<f64> = (0..mm.groups.len()).map(|g| 0.3 - 0.25 * g as f64).collect();
        let alpha = &mm.t * DVector::from_vec(reduced);
        let p = robot.projection(alpha.as_slice()).unwrap();
        let sv = &p.singular_values;
        assert!(sv[sv.len() - 1] < 1e-14 * sv[0], "{name}: smallest singular value {sv}");
    }
    // a non-degenerate robot does not have one
    let robot = presets::load("3j3c-prototype").unwrap();
    let sv = robot.projection(&[0.2, 0.2, -0.1]).unwrap().singular_values;
    assert!(sv[sv.len() - 1] > 1e-6 * sv[0]);
}

#[test]
fn closed_form_tda_properties_on_random_torques() {
    let mut rng = StdRng::seed_from_u64(12);
    for name in presets::names() {
        let robot = presets::load(name).unwrap();
        let nc = robot.n_cables();
        let mut tda = Tda::new(nc);
        for _ in 0..200 {
            let alpha = random_alpha(robot.n_joints(), &mut rng);
            let p = robot.projection(&alpha).unwrap();
            let gamma: Vec<f64> = (0..nc - 1).map(|_| rng.random_range(-3.0..3.0)).collect();
            let lower: Vec<f64> = (0..nc).map(|_| rng.random_range(0.0..20.0)).collect();
            let d = tda.solve(&p.pz, &gamma, &lower, None, UpperBound::Fail).unwrap();
            let err = (&p.pz * &d.tensions - DVector::from_column_slice(&gamma)).amax();
            assert!(err < 1e-9, "{name}: PZ f = Gamma, error {err}");
            let at_bound = (0..nc).filter(|j| (d.tensions[*j] - lower[*j]).abs() < 1e-12).count();
            assert!(at_bound >= 1, "{name}: one cable at its bound");
            let m = d.min_cable.unwrap();
            assert_eq!(d.tensions[m], lower[m]);
            assert!((0..nc).all(|j| d.tensions[j] >= lower[j] - 1e-12), "{name}: bounds");
        }
    }
}

#[test]
fn upper_bounds_fail_or_saturate() {
    let robot = presets::load("4j3c-force").unwrap();
    let p = robot.projection(&[0.1, 0.2, 0.3, -0.2]).unwrap();
    let mut tda = Tda::new(3);
    let gamma = [4.0, -3.0];
    let lower = [10.0; 3];
    let free = tda.solve(&p.pz, &gamma, &lower, None, UpperBound::Fail).unwrap().tensions.clone();
    let top = free.max();
    let upper = [top - 1.0; 3];
    let err = tda.solve(&p.pz, &gamma, &lower, Some(&upper), UpperBound::Fail).unwrap_err();
    assert!(matches!(err, Error::Infeasible { .. }), "{err}");
    assert!(err.to_string().contains("upper bound"), "{err}");
    let sat = tda.solve(&p.pz, &gamma, &lower, Some(&upper), UpperBound::Saturate).unwrap();
    assert!(sat.saturated.iter().any(|s| *s));
    assert!(sat.tensions.iter().all(|f| *f <= top - 1.0));
}

#[test]
fn mixed_sign_null_vector_is_reported() {
    // two cables on the same side: no internal tension keeps both taut
    let a = DMatrix::from_row_slice(1, 2, &[-1.0, -2.0]);
    let err = Tda::new(2).solve(&a, &[1.0], &[0.0, 0.0], None, UpperBound::Fail).unwrap_err();
    assert!(err.to_string().contains("not positive"), "{err}");
    // a right cable pulling harder on the lower joint than the two others on top: mixed signs
    let z = DMatrix::from_row_slice(2, 3, &[0.03, -0.03, -0.001, 0.03, -0.028, 0.0]);
    assert!(matches!(projection(&z), Err(Error::Infeasible { .. })));
    let z = DMatrix::from_row_slice(2, 3, &[0.03, -0.03, 0.0, 0.03, 0.0, -0.03]);
    assert!(projection(&z).unwrap().n_pz.iter().all(|v| *v > 0.0));
}

#[test]
fn qp_agrees_with_the_closed_form_for_one_redundancy() {
    let mut rng = StdRng::seed_from_u64(13);
    let robot = presets::load("6j4c").unwrap();
    let mut tda = Tda::new(4);
    let mut qp = QpTda::new(3, 4, true).unwrap();
    for _ in 0..30 {
        let alpha = random_alpha(6, &mut rng);
        let p = robot.projection(&alpha).unwrap();
        let gamma: Vec<f64> = (0..3).map(|_| rng.random_range(-2.0..2.0)).collect();
        let lower = [10.0; 4];
        let upper = [1e4; 4];
        let closed = tda.solve(&p.pz, &gamma, &lower, None, UpperBound::Fail).unwrap().tensions.clone();
        let f = qp.solve(&p.pz, &gamma, &lower, Some(&upper)).unwrap().clone();
        let scale = closed.amax();
        assert!((&f - &closed).amax() < 1e-6 * scale, "QP {f} vs closed form {closed}");
    }
}

#[test]
fn qp_handles_more_redundancy_and_reports_infeasibility() {
    // 2 joints, 4 cables: two degrees of redundancy
    let z = DMatrix::from_row_slice(2, 4, &[0.03, -0.03, 0.02, -0.01, 0.0, 0.0, 0.025, -0.025]);
    let mut qp = QpTda::new(2, 4, true).unwrap();
    let gamma = [0.2, -0.1];
    let lower = [5.0; 4];
    let upper = [80.0; 4];
    let f = qp.solve(&z, &gamma, &lower, Some(&upper)).unwrap().clone();
    assert!((&z * &f - DVector::from_column_slice(&gamma)).amax() < 1e-7);
    assert!(f.iter().all(|v| *v >= 5.0 - 1e-6 && *v <= 80.0 + 1e-6));
    // optimality: moving along the null space of Z within the bounds does not lower ||f||
    let mut best = f64::INFINITY;
    for a in 0..=200 {
        for b in 0..=200 {
            // f + s1 n1 + s2 n2 on a grid of the null space of Z (n1, n2 span it)
            let n1 = DVector::from_vec(vec![1.0, 1.0, 0.0, 0.0]);
            let n2 = DVector::from_vec(vec![-1.0 / 6.0, 1.0 / 6.0, 1.0, 1.0]);
            assert!((&z * &n1).amax() < 1e-15 && (&z * &n2).amax() < 1e-15);
            let g = &f + &n1 * ((a as f64 - 100.0) * 0.05) + &n2 * ((b as f64 - 100.0) * 0.05);
            if g.iter().all(|v| *v >= 5.0 && *v <= 80.0) {
                best = best.min(g.norm());
            }
        }
    }
    assert!(f.norm() <= best + 1e-6, "QP optimum {} vs grid {best}", f.norm());
    let err = qp.solve(&z, &[50.0, -0.1], &lower, Some(&upper)).unwrap_err();
    assert!(matches!(err, Error::Infeasible { .. }), "{err}");
}

#[test]
fn null_vector_sign_decides_and_the_qp_keeps_its_bounds_exactly() {
    // the same Z as above: mixed signs, then one sign; a wrong shape is a named error
    let mixed = DMatrix::from_row_slice(2, 3, &[0.03, -0.03, -0.001, 0.03, -0.028, 0.0]);
    let one_sign = DMatrix::from_row_slice(2, 3, &[0.03, -0.03, 0.0, 0.03, 0.0, -0.03]);
    assert!(!null_vector_of_one_sign(&mixed).unwrap());
    assert!(null_vector_of_one_sign(&one_sign).unwrap());
    let err = null_vector_of_one_sign(&DMatrix::zeros(2, 2)).unwrap_err();
    assert!(err.to_string().contains("N_c - 1 rows"), "{err}");
    // the "auto" choice of the bindings: the closed form for the one-sign Z only
    assert!(closed_form_applies(&one_sign).unwrap() && !closed_form_applies(&mixed).unwrap());
    assert!(!closed_form_applies(&DMatrix::zeros(2, 3)).unwrap() && !closed_form_applies(&DMatrix::zeros(2, 2)).unwrap());
    // a mixed-sign Z still has tensions within bounds for some Gamma: the QP finds them, each
    // within its bounds exactly (projected), meeting A f = Gamma
    let mut rng = StdRng::seed_from_u64(29);
    let mut qp = QpTda::new(2, 3, true).unwrap();
    let (lower, upper) = ([10.0; 3], [60.0; 3]);
    let mut solved = 0;
    for _ in 0..300 {
        let f0 = DVector::from_iterator(3, (0..3).map(|_| rng.random_range(10.0..60.0)));
        let gamma = &mixed * &f0;
        let f = qp.solve(&mixed, gamma.as_slice(), &lower, Some(&upper)).unwrap().clone();
        assert!(f.iter().all(|v| (10.0..=60.0).contains(v)), "{f}");
        assert!((&mixed * &f - &gamma).amax() < 1e-7 * (1.0 + gamma.amax() + 0.03 * 60.0));
        solved += 1;
    }
    assert_eq!(solved, 300);
}

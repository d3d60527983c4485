//! Tests of the small dense linear algebra against nalgebra.

use nalgebra::{DMatrix, DVector};

use super::symmetric_eigen::{jacobi_eigen, smallest_eigenvector_3x3};
use super::*;

fn random_matrix(n: usize, nc: usize, seed: u64) -> DMatrix<f64> {
    let mut x = seed;
    DMatrix::from_fn(n, nc, |_, _| {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    })
}

/// The rows span the same space as nalgebra's dominant left singular vectors.
#[test]
fn dominant_subspace_matches_the_svd() {
    for (n, nc) in [(2, 2), (3, 3), (4, 3), (6, 4), (26, 4), (5, 5)] {
        for seed in 0..20 {
            let z = random_matrix(n, nc, seed * 31 + n as u64);
            let mut sub = DominantSubspace::new(n, nc);
            let mut p = DMatrix::zeros(nc - 1, n);
            sub.compute(&z, &mut p).unwrap();
            let svd = z.clone().svd(true, false);
            let mut order: Vec<usize> = (0..nc).collect();
            order.sort_by(|a, b| svd.singular_values[*b].total_cmp(&svd.singular_values[*a]));
            let u = svd.u.unwrap();
            let reference = DMatrix::from_fn(n, nc - 1, |i, c| u[(i, order[c])]);
            // orthonormal rows, and the projector P^T P equals U U^T
            let ppt = &p * p.transpose();
            assert!((ppt - DMatrix::identity(nc - 1, nc - 1)).amax() < 1e-12, "{n}x{nc}: rows not orthonormal");
            let diff = p.transpose() * &p - &reference * reference.transpose();
            assert!(diff.amax() < 1e-9, "{n}x{nc} seed {seed}: subspaces differ by {}", diff.amax());
        }
    }
}

#[test]
fn closed_form_3x3_matches_jacobi_and_refuses_close_eigenvalues() {
    for seed in 0..50 {
        let z = random_matrix(4, 3, seed);
        let g = z.transpose() * &z;
        let v = smallest_eigenvector_3x3(&g).unwrap();
        let (mut a, mut vec) = (g.clone(), DMatrix::zeros(3, 3));
        jacobi_eigen(&mut a, &mut vec);
        let k = (0..3).min_by(|x, y| a[(*x, *x)].total_cmp(&a[(*y, *y)])).unwrap();
        let dot: f64 = (0..3).map(|i| v[i] * vec[(i, k)]).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-10, "seed {seed}: |v . v_jacobi| = {}", dot.abs());
    }
    // near a double smallest eigenvalue: accepted (and accurate) down to a gap of 1e-3 of the spread
    let q = random_matrix(3, 3, 5).qr().q();
    for (gap, accepted) in [(1.5e-3, true), (0.5e-3, false)] {
        let g = &q * DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0 + gap, 2.0])) * q.transpose();
        match smallest_eigenvector_3x3(&g) {
            Some(v) => {
                assert!(accepted, "gap {gap} should fall back on Jacobi");
                let dot: f64 = (0..3).map(|i| v[i] * q[(i, 0)]).sum();
                assert!(1.0 - dot.abs() < 1e-9, "gap {gap}: 1 - |v . v_exact| = {:e}", 1.0 - dot.abs());
            }
            None => assert!(!accepted, "gap {gap} should be accepted"),
        }
    }
    let double = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 3.0]));
    assert!(smallest_eigenvector_3x3(&double).is_none());
    assert!(smallest_eigenvector_3x3(&DMatrix::identity(3, 3)).is_none());
}

#[test]
fn ldlt_solves_like_nalgebra() {
    for n in 1..6 {
        let b = random_matrix(n + 2, n, n as u64);
        let a = b.transpose() * &b;
        let rhs = random_matrix(n, 1, 99).column(0).clone_owned();
        let mut l = a.clone();
        assert!(ldlt_in_place(&mut l));
        let mut x = rhs.clone();
        ldlt_solve(&l, x.as_mut_slice());
        let reference = a.clone().cholesky().unwrap().solve(&rhs);
        assert!((x - reference).amax() < 1e-10);
    }
    let mut indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    assert!(!ldlt_in_place(&mut indefinite));
}

#[test]
fn rank_deficient_z_is_an_error() {
    let mut z = random_matrix(4, 3, 7);
    let c0 = z.column(0).clone_owned();
    z.set_column(1, &(c0 * 2.0));
    z.set_column(2, &(z.column(0) * -1.0));
    let mut p = DMatrix::zeros(2, 4);
    assert!(DominantSubspace::new(4, 3).compute(&z, &mut p).is_err());
}

fn sorted_eigenvalues(a: &DMatrix<f64>) -> Vec<(f64, f64)> {
    let n = a.nrows();
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    eigenvalues_in_place(&mut a.clone(), &mut re, &mut im).unwrap();
    let mut v: Vec<(f64, f64)> = re.into_iter().zip(im).collect();
    v.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
    v
}

/// The QR iteration agrees with nalgebra's Schur decomposition on random
/// matrices of sizes 1 to 12, and on badly scaled similar matrices
/// D A D^-1 (same spectrum; nalgebra is given the unscaled A).
#[test]
fn eigenvalues_match_nalgebra() {
    for n in 1..=12 {
        for seed in 0..20u64 {
            let plain = random_matrix(n, n, 1000 * n as u64 + seed);
            let mut a = plain.clone();
            if seed % 4 == 3 {
                // rows and columns scaled over 8 decades, as in a closed loop
                // mixing stiffness, friction and integral gains
                for i in 0..n {
                    let f = 10f64.powi((i % 9) as i32 - 4);
                    for j in 0..n {
                        a[(i, j)] *= f;
                        a[(j, i)] /= f;
                    }
                }
            }
            let ours = sorted_eigenvalues(&a);
            let mut theirs: Vec<(f64, f64)> = plain.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect();
            theirs.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
            let scale = plain.norm();
            for (o, t) in ours.iter().zip(&theirs) {
                let err = ((o.0 - t.0).powi(2) + (o.1 - t.1).powi(2)).sqrt();
                assert!(err <= 1e-9 * scale, "n = {n}, seed {seed}: {o:?} vs {t:?}");
            }
        }
    }
}

/// Known spectra: a companion matrix, a rotation-like block, a zero and a
/// triangular matrix; a non-finite matrix is refused.
#[test]
fn eigenvalues_of_known_spectra() {
    // companion matrix of (s + 1)(s + 2)(s + 3)(s^2 + 2 s + 5): roots -1, -2, -3, -1 +- 2i
    let c = [1.0, 8.0, 28.0, 58.0, 67.0, 30.0]; // s^5 + 8 s^4 + 28 s^3 + 58 s^2 + 67 s + 30
    let mut comp = DMatrix::zeros(5, 5);
    for j in 0..5 {
        comp[(0, j)] = -c[j + 1];
    }
    for i in 1..5 {
        comp[(i, i - 1)] = 1.0;
    }
    let got = sorted_eigenvalues(&comp);
    let want = [(-3.0, 0.0), (-2.0, 0.0), (-1.0, -2.0), (-1.0, 0.0), (-1.0, 2.0)];
    for w in &want {
        assert!(got.iter().any(|g| (g.0 - w.0).abs() < 1e-9 && (g.1 - w.1).abs() < 1e-9), "{w:?} not in {got:?}");
    }
    let rot = DMatrix::from_row_slice(2, 2, &[0.5, -3.0, 3.0, 0.5]);
    assert_eq!(sorted_eigenvalues(&rot), vec![(0.5, -3.0), (0.5, 3.0)]);
    assert!(sorted_eigenvalues(&DMatrix::zeros(6, 6)).iter().all(|v| *v == (0.0, 0.0)));
    let tri = DMatrix::from_fn(4, 4, |i, j| if j >= i { (i + 1) as f64 * if i == j { 1.0 } else { 7.0 } } else { 0.0 });
    let got: Vec<f64> = sorted_eigenvalues(&tri).iter().map(|v| v.0).collect();
    assert_eq!(got, vec![1.0, 2.0, 3.0, 4.0]);
    let mut bad = DMatrix::from_element(3, 3, 1.0);
    bad[(1, 2)] = f64::NAN;
    let (mut re, mut im) = ([0.0; 3], [0.0; 3]);
    assert!(eigenvalues_in_place(&mut bad, &mut re, &mut im).is_err());
}

/// The one-sided Jacobi singular values equal nalgebra's, the tiny one of a
/// nearly rank-deficient matrix included.
#[test]
fn singular_value_range_matches_nalgebra() {
    for (m, n, seed) in [(1, 3, 1u64), (2, 3, 2), (2, 4, 3), (3, 3, 4), (3, 5, 5)] {
        let a = random_matrix(m, n, seed);
        let sv = a.singular_values();
        let (lo, hi) = singular_value_range(&a, &mut DMatrix::zeros(m, n));
        assert!((lo - sv.min()).abs() < 1e-13 && (hi - sv.max()).abs() < 1e-13, "{lo} {hi} vs {sv}");
    }
    // second row = first + 1e-12 e_3: s_min s_max = |r x 1e-12 e_3|, s_max = sqrt(2) |r|
    let mut a = DMatrix::from_row_slice(2, 3, &[0.3, -0.2, 0.5, 0.3, -0.2, 0.5]);
    a[(1, 2)] += 1e-12;
    let (lo, hi) = singular_value_range(&a, &mut DMatrix::zeros(2, 3));
    let exact = 1e-12 * 0.13f64.sqrt() / 0.76f64.sqrt();
    assert!((lo - exact).abs() < 1e-3 * exact, "{lo} vs {exact}");
    assert!((hi - (2.0 * 0.38f64).sqrt()).abs() < 1e-12);
}

#[test]
fn solve_in_place_matches_nalgebra() {
    let a = random_matrix(5, 5, 11);
    let b = random_matrix(5, 3, 12);
    let (mut a2, mut x) = (a.clone(), b.clone());
    assert!(solve_in_place(&mut a2, &mut x));
    assert!((&a * &x - &b).amax() < 1e-12);
    let mut singular = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
    assert!(!solve_in_place(&mut singular, &mut DMatrix::identity(2, 2)));
}

/// Shift hints change the number of QR steps, not the eigenvalues: wrong
/// hints on random matrices, exact ones on a matrix with a defective
/// triple eigenvalue (a Jordan block at -10, hidden by a similarity).
#[test]
fn shift_hints_leave_the_eigenvalues_unchanged() {
    for n in 2..=10 {
        let a = random_matrix(n, n, 77 + n as u64);
        let plain = sorted_eigenvalues(&a);
        let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
        eigenvalues_with_shifts(&mut a.clone(), &mut re, &mut im, &[(-3.0, 2.5), (0.4, 7.0), (1.0, 0.25)]).unwrap();
        for (r, i) in re.iter().zip(&im) {
            assert!(plain.iter().any(|p| (p.0 - r).abs() < 1e-9 && (p.1 - i).abs() < 1e-9), "n = {n}: {r} {i} not in {plain:?}");
        }
    }
    let mut jordan = DMatrix::zeros(6, 6);
    for i in 0..3 {
        jordan[(i, i)] = -10.0;
        if i < 2 {
            jordan[(i, i + 1)] = 1.0;
        }
    }
    jordan[(3, 3)] = -2.0;
    jordan[(4, 4)] = -1.0;
    jordan[(4, 5)] = 3.0;
    jordan[(5, 4)] = -3.0;
    jordan[(5, 5)] = -1.0;
    let q = random_matrix(6, 6, 5) + DMatrix::identity(6, 6) * 2.0;
    let a = &q * jordan * q.clone().try_inverse().unwrap();
    let (mut re, mut im) = ([0.0; 6], [0.0; 6]);
    eigenvalues_with_shifts(&mut a.clone(), &mut re, &mut im, &[(-20.0, 100.0), (-20.0, 100.0)]).unwrap();
    let mut near_ten = 0;
    for (r, i) in re.iter().zip(&im) {
        if (r + 10.0).abs() < 1e-3 {
            near_ten += 1; // a defective triple eigenvalue is known to eps^(1/3) at best
        } else {
            assert!([(-2.0, 0.0), (-1.0, 3.0), (-1.0, -3.0)].iter().any(|p| (p.0 - r).abs() < 1e-9 && (p.1 - i).abs() < 1e-9));
        }
    }
    assert_eq!(near_ten, 3);
}

/// Hard cases from the review: a CTC-shaped closed loop (two Jordan blocks at
/// -12, which stalled a 60-step budget), cyclic permutations (which need the
/// exceptional shifts), extreme scalings, a size above the stack buffer, and
/// non-finite hints, which are ignored.
#[test]
fn eigenvalues_of_hard_cases() {
    #[rustfmt::skip]
    let ctc = DMatrix::from_row_slice(8, 8, &[
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
        -425.106_577_325_748_3, 22.936299104537035, 83.840_286_840_414_83, -34.001_089_910_616_83, 1.3092723102850898, 7.102_826_141_629_661, 1012.1712259195209, -673.887_709_547_850_9,
        4.576_255_626_922_103, -416.77354823606487, 55.658_067_486_463_79, 1.3269929868683483, -35.130_828_753_690_76, 4.715_269_849_779_136, -927.952_310_888_177_4, -340.2013396813789,
        29.462407430393313, 98.029_472_599_632_53, -73.667_600_160_394_09, 8.543_318_211_156_167, 5.595_814_454_702_573, -5.642604613003833, -92.686_828_162_731_57, 210.51372419423618,
        -0.615_941_041_876_852_7, 1.1944588970817445, -0.04141573656885713, 0.0, 0.0, 0.0, 0.0, 0.0,
        1.5089764170640172, 1.7076863033963408, -0.618_307_290_274_016_2, 0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    let got = sorted_eigenvalues(&ctc);
    for hints in [vec![], vec![(-24.0, 144.0); 4]] {
        let (mut re, mut im) = ([0.0; 8], [0.0; 8]);
        eigenvalues_with_shifts(&mut ctc.clone(), &mut re, &mut im, &hints).unwrap();
    }
    assert!(got.iter().any(|p| (p.0 + 1.387).abs() < 1e-3 && (p.1.abs() - 7.044).abs() < 1e-3), "{got:?}");
    assert_eq!(got.iter().filter(|p| (p.0 + 12.0).abs() < 1e-2).count(), 6, "{got:?}");
    for n in 2..=12 {
        let cyclic = DMatrix::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 });
        for (k, v) in sorted_eigenvalues(&cyclic).iter().enumerate() {
            assert!(((v.0 * v.0 + v.1 * v.1).sqrt() - 1.0).abs() < 1e-12, "n = {n}, root {k}: {v:?}");
        }
    }
    let tiny = DMatrix::from_row_slice(2, 2, &[0.5e-170, -3e-170, 3e-170, 0.5e-170]);
    let got = sorted_eigenvalues(&tiny);
    assert!((got[0].0 - 0.5e-170).abs() < 1e-184 && (got[1].1 - 3e-170).abs() < 1e-184, "{got:?}");
    let wide = DMatrix::from_row_slice(2, 2, &[1e300, 1e-300, 1e300, 1.0]);
    let got = sorted_eigenvalues(&wide);
    assert!((got[0].0 - 1.0).abs() < 1e-12 && (got[1].0 / 1e300 - 1.0).abs() < 1e-12, "{got:?}");
    let big = random_matrix(70, 70, 3);
    let ours = sorted_eigenvalues(&big);
    let mut theirs: Vec<(f64, f64)> = big.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect();
    theirs.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1)));
    assert_eq!(ours, theirs);
    let a = random_matrix(6, 6, 9);
    let plain = sorted_eigenvalues(&a);
    let (mut re, mut im) = ([0.0; 6], [0.0; 6]);
    eigenvalues_with_shifts(&mut a.clone(), &mut re, &mut im, &[(f64::NAN, 1.0), (1e200, 1.0), (f64::INFINITY, 0.0)]).unwrap();
    for (r, i) in re.iter().zip(&im) {
        assert!(plain.iter().any(|p| (p.0 - r).abs() < 1e-12 && (p.1 - i).abs() < 1e-12));
    }
}

/// The complement basis is orthonormal and orthogonal to the rows; dependent rows are refused.
#[test]
fn complement_basis_is_orthonormal_and_orthogonal() {
    for (k, n, seed) in [(1, 3, 1u64), (2, 3, 2), (2, 5, 3), (3, 4, 4), (1, 1, 5)] {
        let rows = random_matrix(k, n, seed);
        let (mut out, mut work) = (DMatrix::zeros(n, n - k), DMatrix::zeros(n, k));
        assert!(complement_basis(&rows, &mut out, &mut work));
        assert!((out.transpose() * &out - DMatrix::identity(n - k, n - k)).amax() < 1e-14);
        assert!((&rows * &out).amax() < 1e-14);
    }
    let mut rows = random_matrix(2, 4, 7);
    let first = rows.row(0).clone_owned();
    rows.row_mut(1).copy_from(&(first * 2.0));
    assert!(!complement_basis(&rows, &mut DMatrix::zeros(4, 2), &mut DMatrix::zeros(4, 2)));
}

/// The QR least squares equals the SVD's on full-rank problems and refuses rank-deficient ones.
#[test]
fn least_squares_matches_the_svd() {
    for (n, k, seed) in [(3, 2, 1u64), (3, 3, 2), (6, 3, 3), (4, 1, 4)] {
        let a = random_matrix(n, k, seed);
        let b = DVector::from_column_slice(random_matrix(n, 1, seed + 10).as_slice());
        let want = a.clone().svd(true, true).solve(&b, 1e-12).unwrap();
        let (mut a2, mut x) = (a.clone(), b.clone());
        assert!(least_squares_in_place(&mut a2, &mut x));
        assert!((x.rows(0, k) - &want).amax() < 1e-12, "{x} vs {want}");
    }
    let mut a = random_matrix(3, 2, 9);
    let first = a.column(0).clone_owned();
    a.column_mut(1).copy_from(&(first * 3.0));
    assert!(!least_squares_in_place(&mut a, &mut DVector::zeros(3)));
}

//! The smallest and largest singular values of a wide matrix by one-sided
//! Jacobi rotations (the stability maps' singularity test on the task Jacobian).

use nalgebra::DMatrix;

/// Smallest and largest singular values of `a` (rows <= columns) by one-sided
/// Jacobi rotations of its rows in `scratch` (same shape): the small one keeps
/// its relative accuracy down to about 1e-12 of the largest (a few % at 1e-15),
/// where the eigenvalues of A A^T lose it below 1e-8; enough for the maps'
/// singularity test at 1e-9. (inf, 0) for a matrix with NaN.
pub(crate) fn singular_value_range(a: &DMatrix<f64>, scratch: &mut DMatrix<f64>) -> (f64, f64) {
    let (m, n) = a.shape();
    scratch.copy_from(a);
    let dot = |s: &DMatrix<f64>, p: usize, q: usize| (0..n).map(|c| s[(p, c)] * s[(q, c)]).sum::<f64>();
    for _sweep in 0..30 {
        let mut rotated = false;
        for p in 0..m {
            for q in p + 1..m {
                let (alpha, beta, gamma) = (dot(scratch, p, p), dot(scratch, q, q), dot(scratch, p, q));
                if gamma.abs() <= 1e-15 * (alpha * beta).sqrt() || gamma == 0.0 {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let t = if zeta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for k in 0..n {
                    let (x, y) = (scratch[(p, k)], scratch[(q, k)]);
                    scratch[(p, k)] = c * x - s * y;
                    scratch[(q, k)] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    (0..m).map(|r| dot(scratch, r, r).sqrt()).fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

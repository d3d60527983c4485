//! Householder QR of a tall matrix in place: an orthonormal basis of the
//! complement of a row space (constraint manifolds, deflation), and least squares.

use nalgebra::{DMatrix, DVector};

/// Householder QR of a tall n x k matrix (k <= 8) in place: column j below
/// the diagonal holds v_j (H_j = I - beta_j v_j v_j^T), the strict upper
/// triangle R's, and `diag` R's diagonal. False when a diagonal entry of R
/// falls below `tol` times the largest column norm (dependent columns).
fn householder_qr_in_place(a: &mut DMatrix<f64>, beta: &mut [f64; 8], diag: &mut [f64; 8], tol: f64) -> bool {
    let (n, k) = a.shape();
    if k > beta.len() || n < k {
        return false;
    }
    let largest = (0..k).map(|c| a.column(c).norm()).fold(0.0, f64::max);
    for j in 0..k {
        let norm = (j..n).map(|i| a[(i, j)] * a[(i, j)]).sum::<f64>().sqrt();
        if !(norm > tol * largest) {
            return false;
        }
        // v = x - alpha e_1 with alpha = -sign(x_0) |x|, stored in place of x
        let alpha = if a[(j, j)] > 0.0 { -norm } else { norm };
        a[(j, j)] -= alpha;
        beta[j] = 2.0 / (j..n).map(|i| a[(i, j)] * a[(i, j)]).sum::<f64>();
        for c in j + 1..k {
            let dot: f64 = (j..n).map(|i| a[(i, j)] * a[(i, c)]).sum();
            for i in j..n {
                a[(i, c)] -= beta[j] * dot * a[(i, j)];
            }
        }
        diag[j] = alpha;
    }
    true
}

/// y <- H_j y for the reflector j of [`householder_qr_in_place`].
fn apply_reflector(a: &DMatrix<f64>, beta: f64, j: usize, y: &mut [f64]) {
    let n = a.nrows();
    let dot: f64 = (j..n).map(|i| a[(i, j)] * y[i]).sum();
    for i in j..n {
        y[i] -= beta * dot * a[(i, j)];
    }
}

/// An orthonormal basis (the columns of `out`, n x (n - k)) of the orthogonal
/// complement of the span of the k rows of `rows` (k x n), from the Householder
/// QR factorisation of rows^T in `work` (n x k): the last n - k columns of Q.
/// False when the rows are numerically dependent (1e-10).
pub(crate) fn complement_basis(rows: &DMatrix<f64>, out: &mut DMatrix<f64>, work: &mut DMatrix<f64>) -> bool {
    let (k, n) = rows.shape();
    let (mut beta, mut diag) = ([0.0f64; 8], [0.0f64; 8]);
    if out.shape() != (n, n - k) || work.shape() != (n, k) {
        return false;
    }
    work.tr_copy_from(rows);
    if !householder_qr_in_place(work, &mut beta, &mut diag, 1e-10) {
        return false;
    }
    // Q e_{k + c} = H_1 ... H_k e_{k + c}
    for c in 0..n - k {
        let col = out.column_mut(c);
        let y = col.data.into_slice_mut();
        y.fill(0.0);
        y[k + c] = 1.0;
        for j in (0..k).rev() {
            apply_reflector(work, beta[j], j, y);
        }
    }
    true
}

/// Least squares min |A x - b| by Householder QR, in place: on success the
/// first k entries of `b` hold x (A is n x k, n >= k, overwritten). False when
/// A is numerically rank-deficient (a diagonal entry of R below 1e-12 of the
/// largest column), where the caller falls back on the SVD's least-norm answer.
pub(crate) fn least_squares_in_place(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let k = a.ncols();
    let (mut beta, mut diag) = ([0.0f64; 8], [0.0f64; 8]);
    if b.len() != a.nrows() || !householder_qr_in_place(a, &mut beta, &mut diag, 1e-12) {
        return false;
    }
    for j in 0..k {
        apply_reflector(a, beta[j], j, b.as_mut_slice()); // Q^T b
    }
    // R x = (Q^T b)[..k]
    for j in (0..k).rev() {
        let s: f64 = (j + 1..k).map(|c| a[(j, c)] * b[c]).sum();
        b[j] = (b[j] - s) / diag[j];
    }
    true
}

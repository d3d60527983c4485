//! L D L^T (square-root-free Cholesky) factorisation in place and its solve:
//! the mass matrix of the forward dynamics and the small SPD systems of the
//! pseudo-inverses in a controller step. A copy of the loops for each size 1 to 6,
//! which the compiler unrolls.

use nalgebra::DMatrix;

/// Square-root-free Cholesky factorisation (A = L D L^T, L unit lower
/// triangular) in place of a small symmetric positive definite matrix: its
/// strict lower triangle becomes that of L and its diagonal holds 1 / D_jj; the
/// upper triangle is left as it was. Read it only through [`ldlt_solve`]. Each
/// column waits on the previous one through one division, where L L^T waits on
/// a square root and a division; and the substitutions multiply by 1 / D_jj
/// instead of dividing. False when A is not positive definite (some D_jj <= 0).
pub(crate) fn ldlt_in_place(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    let a = a.as_mut_slice();
    // sizes up to 6 (a mass matrix or a tension system of the presets) get a
    // copy of the loop with the size known, which the compiler unrolls
    match n {
        1 => ldlt_columns_n(&mut a[..1], 1),
        2 => ldlt_columns_n(&mut a[..4], 2),
        3 => ldlt_columns_n(&mut a[..9], 3),
        4 => ldlt_columns_n(&mut a[..16], 4),
        5 => ldlt_columns_n(&mut a[..25], 5),
        6 => ldlt_columns_n(&mut a[..36], 6),
        _ => ldlt_columns_n(a, n),
    }
}

/// The column-major (i, j) at i + j n; D_jj on the diagonal during the loop.
#[inline(always)]
fn ldlt_columns_n(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        // D_jj = A_jj - sum_k L_jk^2 D_kk
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n] * a[k + k * n];
        }
        if !(d > 0.0) {
            return false;
        }
        a[j + j * n] = d;
        let inv = 1.0 / d;
        // L_ij = (A_ij - sum_k L_ik L_jk D_kk) / D_jj
        for i in j + 1..n {
            let mut v = a[i + j * n];
            for k in 0..j {
                v -= a[i + k * n] * a[j + k * n] * a[k + k * n];
            }
            a[i + j * n] = v * inv;
        }
    }
    // the inverses for the solves, off the chain above (independent divisions)
    for j in 0..n {
        a[j + j * n] = 1.0 / a[j + j * n];
    }
    true
}

/// Solves L D L^T x = b in place, the factor from [`ldlt_in_place`].
pub(crate) fn ldlt_solve(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    let l = l.as_slice();
    match n {
        1 => ldlt_solve_n(&l[..1], &mut b[..1], 1),
        2 => ldlt_solve_n(&l[..4], &mut b[..2], 2),
        3 => ldlt_solve_n(&l[..9], &mut b[..3], 3),
        4 => ldlt_solve_n(&l[..16], &mut b[..4], 4),
        5 => ldlt_solve_n(&l[..25], &mut b[..5], 5),
        6 => ldlt_solve_n(&l[..36], &mut b[..6], 6),
        _ => ldlt_solve_n(l, b, n),
    }
}

#[inline(always)]
fn ldlt_solve_n(l: &[f64], b: &mut [f64], n: usize) {
    // L y = b (unit diagonal)
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i + k * n] * b[k];
        }
        b[i] = s;
    }
    // L^T x = D^-1 y
    for i in (0..n).rev() {
        let mut s = b[i] * l[i + i * n];
        for k in i + 1..n {
            s -= l[k + i * n] * b[k];
        }
        b[i] = s;
    }
}

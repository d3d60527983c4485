//! Gaussian elimination with partial pivoting in place: determinants (the TDA
//! null vector, det(J_c) of the maps) and solves of small square systems.

use nalgebra::DMatrix;

/// Gaussian elimination with partial pivoting, in place: `a` becomes upper
/// triangular (the same row operations applied to `b`). The determinant, or
/// None at a zero or NaN pivot. Hand-written so that the tension null vector,
/// the maps' det(J_c) and the linearisation's tension equations need no allocation.
fn eliminate(a: &mut DMatrix<f64>, mut b: Option<&mut DMatrix<f64>>) -> Option<f64> {
    let n = a.nrows();
    let mut det = 1.0;
    for col in 0..n {
        let (pivot, value) = (col..n).map(|r| (r, a[(r, col)].abs())).fold((col, -1.0), |p, q| if q.1 > p.1 { q } else { p });
        if !(value > 0.0) {
            return None;
        }
        if pivot != col {
            a.swap_rows(pivot, col);
            if let Some(b) = b.as_deref_mut() {
                b.swap_rows(pivot, col);
            }
            det = -det;
        }
        det *= a[(col, col)];
        let inv = 1.0 / a[(col, col)];
        for r in col + 1..n {
            let factor = a[(r, col)] * inv;
            if factor != 0.0 {
                for c in col..n {
                    a[(r, c)] -= factor * a[(col, c)];
                }
                if let Some(b) = b.as_deref_mut() {
                    for c in 0..b.ncols() {
                        b[(r, c)] -= factor * b[(col, c)];
                    }
                }
            }
        }
    }
    Some(det)
}

/// Determinant of a small square matrix, in place (0 when singular, NaN with a NaN entry).
pub(crate) fn determinant_in_place(m: &mut DMatrix<f64>) -> f64 {
    let has_nan = m.iter().any(|v| v.is_nan());
    match eliminate(m, None) {
        Some(det) => det,
        None if has_nan => f64::NAN,
        None => 0.0,
    }
}

/// Solves A X = B in place by Gaussian elimination with partial pivoting (A
/// square and small; B becomes X, A is overwritten). False when a pivot is 0.
pub(crate) fn solve_in_place(a: &mut DMatrix<f64>, b: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    if eliminate(a, Some(b)).is_none() {
        return false;
    }
    for c in 0..b.ncols() {
        for r in (0..n).rev() {
            let s = b[(r, c)] - (r + 1..n).map(|k| a[(r, k)] * b[(k, c)]).sum::<f64>();
            b[(r, c)] = s / a[(r, r)];
        }
    }
    true
}

//! Small dense linear algebra that runs inside a controller step and must not
//! allocate: the dominant left singular subspace of Z for PCTC and PHFMC
//! (seed 001 §4.1), and L D L^T (square-root-free Cholesky) solves of the small systems of the
//! tension distribution and the pseudo-inverses. nalgebra's SVD and symmetric
//! eigen-decomposition allocate their results, and its generic Cholesky costs
//! more than the whole solve at these sizes; hence these few hand-written
//! routines on caller buffers.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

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

/// Symmetric eigen-decomposition by cyclic Jacobi rotations, in place: on
/// return the diagonal of `a` holds the eigenvalues and the columns of `v`
/// the eigenvectors (any size; used when no closed form applies).
pub(crate) fn jacobi_eigen(a: &mut DMatrix<f64>, v: &mut DMatrix<f64>) {
    let k = a.nrows();
    v.fill_with_identity();
    let scale: f64 = a.iter().map(|x| x * x).sum();
    for _sweep in 0..30 {
        let mut off = 0.0;
        for p in 0..k {
            for q in p + 1..k {
                off += a[(p, q)] * a[(p, q)];
            }
        }
        // relative: off-diagonal entries below 1e-15 of the matrix norm
        if off <= 1e-30 * scale {
            return;
        }
        for p in 0..k {
            for q in p + 1..k {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for r in 0..k {
                    let (arp, arq) = (a[(r, p)], a[(r, q)]);
                    a[(r, p)] = c * arp - s * arq;
                    a[(r, q)] = s * arp + c * arq;
                }
                for r in 0..k {
                    let (apr, aqr) = (a[(p, r)], a[(q, r)]);
                    a[(p, r)] = c * apr - s * aqr;
                    a[(q, r)] = s * apr + c * aqr;
                }
                for r in 0..k {
                    let (vrp, vrq) = (v[(r, p)], v[(r, q)]);
                    v[(r, p)] = c * vrp - s * vrq;
                    v[(r, q)] = s * vrp + c * vrq;
                }
            }
        }
    }
}

/// Unit eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix, in
/// closed form: the eigenvalues by the trigonometric solution of the
/// characteristic cubic (O. K. Smith, Comm. ACM 4(4), 1961), the eigenvector
/// as the largest cross product of two rows of G - lambda_min I. `None` when
/// lambda_min is not separated from the middle eigenvalue by 1e-3 of the
/// spread: near a double eigenvalue phi = acos(r) / 3 is small, lambda_min
/// carries an error of about eps p / phi and the eigenvector one of eps / phi^2
/// (2e-5 rad at a gap of 1e-6), so the caller falls back on Jacobi rotations.
fn smallest_eigenvector_3x3(g: &DMatrix<f64>) -> Option<[f64; 3]> {
    let (a, b, c) = (g[(0, 0)], g[(1, 1)], g[(2, 2)]);
    let (d, e, f) = (g[(0, 1)], g[(1, 2)], g[(0, 2)]);
    let q = (a + b + c) / 3.0;
    let p2 = (a - q).powi(2) + (b - q).powi(2) + (c - q).powi(2) + 2.0 * (d * d + e * e + f * f);
    if !(p2 > 0.0) {
        return None; // a multiple of the identity: every vector is an eigenvector
    }
    let p = (p2 / 6.0).sqrt();
    let (ba, bb, bc) = ((a - q) / p, (b - q) / p, (c - q) / p);
    let (bd, be, bf) = (d / p, e / p, f / p);
    let det = ba * (bb * bc - be * be) - bd * (bd * bc - be * bf) + bf * (bd * be - bb * bf);
    let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
    // cos(phi + 2 pi / 3) = -cos(phi) / 2 - sin(phi) sqrt(3) / 2
    let (sin_phi, cos_phi) = phi.sin_cos();
    let largest = q + 2.0 * p * cos_phi;
    let smallest = q - p * (cos_phi + 3f64.sqrt() * sin_phi);
    let middle = 3.0 * q - largest - smallest;
    if !(middle - smallest > 1e-3 * (largest - smallest)) {
        return None;
    }
    let rows = [[a - smallest, d, f], [d, b - smallest, e], [f, e, c - smallest]];
    let cross = |u: [f64; 3], v: [f64; 3]| [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let norm2 = |u: [f64; 3]| u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    let candidates = [cross(rows[0], rows[1]), cross(rows[0], rows[2]), cross(rows[1], rows[2])];
    let best = candidates.into_iter().max_by(|x, y| norm2(*x).total_cmp(&norm2(*y)))?;
    let n = norm2(best).sqrt();
    if !(n > 0.0) {
        return None;
    }
    let inv = 1.0 / n;
    Some([best[0] * inv, best[1] * inv, best[2] * inv])
}

/// Buffers for [`DominantSubspace::compute`], sized for an N_j x N_c matrix.
#[derive(Clone, Debug)]
pub(crate) struct DominantSubspace {
    gram: DMatrix<f64>,
    eigvec: DMatrix<f64>,
    /// unit right singular vector of the smallest singular value
    v_min: DVector<f64>,
    /// Z w, w the Householder vector
    zw: DVector<f64>,
}

impl DominantSubspace {
    pub(crate) fn new(n: usize, nc: usize) -> Self {
        DominantSubspace { gram: DMatrix::zeros(nc, nc), eigvec: DMatrix::zeros(nc, nc), v_min: DVector::zeros(nc), zw: DVector::zeros(n) }
    }

    /// Writes into the rows of `p` ((N_c - 1) x N_j) an orthonormal basis of the
    /// span of the N_c - 1 dominant left singular vectors of `z` (seed 001 §4.1).
    ///
    /// That span is Z W for any basis W of the orthogonal complement of v_min,
    /// the right singular vector of the smallest singular value (Z v_i = s_i u_i):
    /// v_min comes from the Gram matrix Z^T Z (closed form for three cables,
    /// Jacobi rotations otherwise), W from the Householder reflector that maps
    /// v_min to a unit axis, and the basis from Gram-Schmidt on Z W. Fails
    /// when Z has rank < N_c - 1.
    pub(crate) fn compute(&mut self, z: &DMatrix<f64>, p: &mut DMatrix<f64>) -> Result<()> {
        let (n, nc) = z.shape();
        for a in 0..nc {
            for b in 0..=a {
                let g = z.column(a).dot(&z.column(b));
                self.gram[(a, b)] = g;
                self.gram[(b, a)] = g;
            }
        }
        let scale = self.gram.trace();
        match if nc == 3 { smallest_eigenvector_3x3(&self.gram) } else { None } {
            Some(v) => self.v_min.copy_from_slice(&v),
            None => {
                jacobi_eigen(&mut self.gram, &mut self.eigvec);
                let k = (0..nc).min_by(|a, b| self.gram[(*a, *a)].total_cmp(&self.gram[(*b, *b)])).unwrap_or(0);
                self.v_min.copy_from(&self.eigvec.column(k));
            }
        }
        // Householder: H = I - 2 w w^T / (w^T w), w = v + sign(v_a) e_a, maps v to -sign(v_a) e_a;
        // its other columns e_j - (2 w_j / w^T w) w are orthonormal and orthogonal to v.
        let v = &self.v_min;
        let axis = v.iamax();
        let sign = if v[axis] < 0.0 { -1.0 } else { 1.0 };
        let ww = 2.0 * (1.0 + v[axis].abs()); // |v| = 1
        self.zw.gemv(1.0, z, v, 0.0);
        for i in 0..n {
            self.zw[i] += sign * z[(i, axis)];
        }
        let mut row = 0;
        for j in (0..nc).filter(|&j| j != axis) {
            let beta = 2.0 * v[j] / ww; // w_j = v_j off the axis
            for i in 0..n {
                p[(row, i)] = z[(i, j)] - beta * self.zw[i];
            }
            // modified Gram-Schmidt against the rows already written
            for prev in 0..row {
                let dot: f64 = (0..n).map(|i| p[(row, i)] * p[(prev, i)]).sum();
                for i in 0..n {
                    p[(row, i)] -= dot * p[(prev, i)];
                }
            }
            let norm = (0..n).map(|i| p[(row, i)] * p[(row, i)]).sum::<f64>().sqrt();
            // a diagonal entry of the QR factor of Z W below 1e-12 of |Z|_F: rank < N_c - 1
            // (it catches exact rank loss; a tiny but nonzero s_{N_c - 1} passes, as before)
            if !(norm * norm > 1e-24 * scale) {
                return Err(Error::numerical("projection", "Z has rank < N_c - 1"));
            }
            let inv = 1.0 / norm;
            for i in 0..n {
                p[(row, i)] *= inv;
            }
            row += 1;
        }
        Ok(())
    }
}

/// Eigenvalues of a small real square matrix, without allocating: balancing
/// by powers of two, Householder reduction to upper Hessenberg form, then the
/// Francis double-shift QR iteration (the EISPACK `balanc` / `orthes` / `hqr`
/// sequence, as in Numerical Recipes §11.5-11.6 and JAMA). Written here
/// because nalgebra's Schur decomposition allocates and costs a third of a
/// stability-map point; the tests check it against nalgebra. `a` is
/// overwritten; `re[k] + i im[k]` are the eigenvalues (conjugate pairs next
/// to each other). Above 64 x 64, nalgebra's Schur decomposition is used
/// instead (allocating). Fails on a non-finite matrix, or when the QR
/// iteration does not converge in LAPACK's budget of 30 max(10, n) steps per
/// eigenvalue (as LAPACK's dlahqr reports it).
///
/// Accuracy is normwise (backward error of a few eps times the norm of A):
/// an eigenvalue much smaller than the largest ones carries an absolute error
/// of about eps |A|, which is what the stability sign test needs.
pub(crate) fn eigenvalues_in_place(a: &mut DMatrix<f64>, re: &mut [f64], im: &mut [f64]) -> Result<()> {
    eigenvalues_with_shifts(a, re, im, &[])
}

/// [`eigenvalues_in_place`] with expected eigenvalues given as double shifts
/// (sum, product) of pairs: the first QR steps take them in turn, once each,
/// instead of the trailing 2 x 2 block's. A shift at a defective cluster (the
/// designed poles of a controller, which the usual shifts reach only
/// linearly) brings it to the bottom in a step or two. Any shift gives a
/// similarity transformation, so the result does not depend on the hints,
/// only the number of steps.
pub(crate) fn eigenvalues_with_shifts(a: &mut DMatrix<f64>, re: &mut [f64], im: &mut [f64], hints: &[(f64, f64)]) -> Result<()> {
    let n = a.nrows();
    assert!(a.ncols() == n && re.len() >= n && im.len() >= n, "eigenvalues_in_place: sizes");
    if a.iter().any(|v| !v.is_finite()) {
        return Err(Error::numerical("eigenvalues", "non-finite matrix"));
    }
    if n > HQR_MAX_SIZE {
        return schur_eigenvalues(a, re, im);
    }
    hessenberg_qr(a, re, im, hints)
}

/// Largest matrix of [`hessenberg_qr`] (its stack buffer).
const HQR_MAX_SIZE: usize = 64;

/// The eigenvalues from nalgebra's Schur decomposition (allocates).
fn schur_eigenvalues(a: &DMatrix<f64>, re: &mut [f64], im: &mut [f64]) -> Result<()> {
    let values = a.complex_eigenvalues();
    for (k, v) in values.iter().enumerate() {
        re[k] = v.re;
        im[k] = v.im;
    }
    if values.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
        Ok(())
    } else {
        Err(Error::numerical("eigenvalues", "non-finite eigenvalues"))
    }
}

/// The balanc / orthes / hqr sequence of [`eigenvalues_with_shifts`] (n <= 64).
fn hessenberg_qr(a: &mut DMatrix<f64>, re: &mut [f64], im: &mut [f64], hints: &[(f64, f64)]) -> Result<()> {
    let n = a.nrows();
    let h = a.as_mut_slice(); // column-major: (i, j) at i + j n
    macro_rules! at {
        ($i:expr, $j:expr) => {
            h[$i + ($j) * n]
        };
    }
    // balancing: D^-1 A D with D a power of two per row/column, so that rows
    // and columns have comparable norms (exact in floating point)
    loop {
        let mut done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += at!(j, i).abs();
                    r += at!(i, j).abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / 2.0;
            while c < g {
                f *= 2.0;
                c *= 4.0;
            }
            g = r * 2.0;
            while c > g {
                f /= 2.0;
                c /= 4.0;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                // the diagonal entry is unchanged (scaled by 1/f and f): left out, so that it
                // cannot overflow in between
                for j in (0..n).filter(|j| *j != i) {
                    at!(i, j) /= f;
                    at!(j, i) *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    // Householder reduction to upper Hessenberg form, H = Q^T A Q
    let mut u = [0.0f64; HQR_MAX_SIZE];
    for m in 1..n.saturating_sub(1) {
        let scale: f64 = (m..n).map(|i| at!(i, m - 1).abs()).sum();
        if scale == 0.0 {
            continue;
        }
        let mut norm2 = 0.0;
        for i in (m..n).rev() {
            u[i] = at!(i, m - 1) / scale;
            norm2 += u[i] * u[i];
        }
        let g = if u[m] > 0.0 { -norm2.sqrt() } else { norm2.sqrt() };
        let beta = norm2 - u[m] * g;
        u[m] -= g;
        for j in m..n {
            let f = (m..n).rev().map(|i| u[i] * at!(i, j)).sum::<f64>() / beta;
            for i in m..n {
                at!(i, j) -= f * u[i];
            }
        }
        for i in 0..n {
            let f = (m..n).rev().map(|j| u[j] * at!(i, j)).sum::<f64>() / beta;
            for j in m..n {
                at!(i, j) -= f * u[j];
            }
        }
        at!(m, m - 1) = scale * g;
        for i in m + 1..n {
            at!(i, m - 1) = 0.0;
        }
    }
    // Francis double-shift QR on the Hessenberg matrix (1-based indices below
    // as in the references: element (i, j) is at!(i - 1, j - 1))
    macro_rules! a1 {
        ($i:expr, $j:expr) => {
            h[($i - 1) + ($j - 1) * n]
        };
    }
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in i.saturating_sub(1).max(1)..=n {
            anorm += a1!(i, j).abs();
        }
    }
    // far from 1, scale by a power of two (exact) so that the 2 x 2 and shift
    // formulas (squares of entries) neither overflow nor underflow
    let mut unscale = 1.0;
    if anorm > 0.0 && !(1e-100..=1e100).contains(&anorm) {
        let scale = 2f64.powi(-(anorm.log2().round() as i32));
        for v in h.iter_mut() {
            *v *= scale;
        }
        anorm *= scale;
        unscale = 1.0 / scale;
    }
    let hint_ok = |&(sum, product): &(f64, f64)| {
        let (sum, product) = (sum / unscale, product / (unscale * unscale));
        // a non-finite or remote hint would only spoil or waste a step
        sum.is_finite() && product.is_finite() && sum.abs() <= 1e3 * anorm && product.abs() <= 1e6 * anorm * anorm
    };
    // LAPACK's budget (dlahqr): exceptional shifts every 10 steps, 30 max(10, n) steps per eigenvalue
    let max_steps = 30 * n.max(10);
    let mut nn = n;
    let mut t = 0.0; // exceptional shifts accumulated
    let mut next_hint = 0;
    let (mut p, mut q, mut r, mut s, mut w, mut x, mut y, mut z);
    while nn >= 1 {
        let mut its = 0;
        loop {
            // look for a small subdiagonal element
            let mut l = nn;
            while l >= 2 {
                s = a1!(l - 1, l - 1).abs() + a1!(l, l).abs();
                if s == 0.0 {
                    s = anorm;
                }
                // negligible next to its diagonal neighbours, or to the whole matrix
                // (a normwise backward error of eps, which ends the slow convergence
                // of the near-defective cluster of the designed poles sooner)
                if a1!(l, l - 1).abs() + s == s || a1!(l, l - 1).abs() <= f64::EPSILON * anorm {
                    a1!(l, l - 1) = 0.0;
                    break;
                }
                l -= 1;
            }
            x = a1!(nn, nn);
            if l == nn {
                // one root found
                re[nn - 1] = x + t;
                im[nn - 1] = 0.0;
                nn -= 1;
            } else {
                y = a1!(nn - 1, nn - 1);
                w = a1!(nn, nn - 1) * a1!(nn - 1, nn);
                if l == nn - 1 {
                    // two roots found
                    p = 0.5 * (y - x);
                    q = p * p + w;
                    z = q.abs().sqrt();
                    x += t;
                    if q >= 0.0 {
                        z = p + z.copysign(p);
                        re[nn - 2] = x + z;
                        re[nn - 1] = if z != 0.0 { x - w / z } else { x + z };
                        im[nn - 2] = 0.0;
                        im[nn - 1] = 0.0;
                    } else {
                        re[nn - 2] = x + p;
                        re[nn - 1] = x + p;
                        im[nn - 2] = z;
                        im[nn - 1] = -z;
                    }
                    nn -= 2;
                } else {
                    if its == max_steps {
                        return Err(Error::numerical("eigenvalues", "the QR iteration did not converge"));
                    }
                    while next_hint < hints.len() && !hint_ok(&hints[next_hint]) {
                        next_hint += 1;
                    }
                    if next_hint < hints.len() {
                        // the hinted pair, in the frame shifted by t (and scaled): x = y = sum / 2,
                        // x y - w = product
                        let (sum, product) = (hints[next_hint].0 / unscale, hints[next_hint].1 / (unscale * unscale));
                        next_hint += 1;
                        x = 0.5 * sum - t;
                        y = x;
                        w = x * x - (product - t * sum + t * t);
                    } else if its > 0 && its % 10 == 0 {
                        // exceptional shift
                        t += x;
                        for i in 1..=nn {
                            a1!(i, i) -= x;
                        }
                        s = a1!(nn, nn - 1).abs() + a1!(nn - 1, nn - 2).abs();
                        x = 0.75 * s;
                        y = x;
                        w = -0.4375 * s * s;
                    }
                    its += 1;
                    // form the shift and look for two consecutive small subdiagonal elements
                    let mut m = nn - 2;
                    loop {
                        z = a1!(m, m);
                        r = x - z;
                        s = y - z;
                        p = (r * s - w) / a1!(m + 1, m) + a1!(m, m + 1);
                        q = a1!(m + 1, m + 1) - z - r - s;
                        r = a1!(m + 2, m + 1);
                        s = p.abs() + q.abs() + r.abs();
                        p /= s;
                        q /= s;
                        r /= s;
                        if m == l {
                            break;
                        }
                        let uu = a1!(m, m - 1).abs() * (q.abs() + r.abs());
                        let vv = p.abs() * (a1!(m - 1, m - 1).abs() + z.abs() + a1!(m + 1, m + 1).abs());
                        if uu + vv == vv {
                            break;
                        }
                        m -= 1;
                    }
                    for i in m + 2..=nn {
                        a1!(i, i - 2) = 0.0;
                        if i != m + 2 {
                            a1!(i, i - 3) = 0.0;
                        }
                    }
                    // double QR step on rows l..nn and columns m..nn
                    for k in m..nn {
                        if k != m {
                            p = a1!(k, k - 1);
                            q = a1!(k + 1, k - 1);
                            r = if k != nn - 1 { a1!(k + 2, k - 1) } else { 0.0 };
                            x = p.abs() + q.abs() + r.abs();
                            if x != 0.0 {
                                p /= x;
                                q /= x;
                                r /= x;
                            }
                        }
                        s = (p * p + q * q + r * r).sqrt().copysign(p);
                        if s != 0.0 {
                            if k == m {
                                if l != m {
                                    a1!(k, k - 1) = -a1!(k, k - 1);
                                }
                            } else {
                                a1!(k, k - 1) = -s * x;
                            }
                            p += s;
                            x = p / s;
                            y = q / s;
                            z = r / s;
                            q /= p;
                            r /= p;
                            for j in k..=nn {
                                p = a1!(k, j) + q * a1!(k + 1, j);
                                if k != nn - 1 {
                                    p += r * a1!(k + 2, j);
                                    a1!(k + 2, j) -= p * z;
                                }
                                a1!(k + 1, j) -= p * y;
                                a1!(k, j) -= p * x;
                            }
                            let mmin = if nn < k + 3 { nn } else { k + 3 };
                            for i in l..=mmin {
                                p = x * a1!(i, k) + y * a1!(i, k + 1);
                                if k != nn - 1 {
                                    p += z * a1!(i, k + 2);
                                    a1!(i, k + 2) -= p * r;
                                }
                                a1!(i, k + 1) -= p * q;
                                a1!(i, k) -= p;
                            }
                        }
                    }
                }
            }
            if nn < 2 || l + 1 >= nn {
                break;
            }
        }
    }
    for v in re[..n].iter_mut().chain(im[..n].iter_mut()) {
        *v *= unscale;
    }
    if re[..n].iter().chain(&im[..n]).all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::numerical("eigenvalues", "non-finite eigenvalues"))
    }
}

#[cfg(test)]
mod tests {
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
            -425.10657732574828, 22.936299104537035, 83.840286840414834, -34.001089910616827, 1.3092723102850898, 7.1028261416296612, 1012.1712259195209, -673.88770954785093,
            4.5762556269221033, -416.77354823606487, 55.658067486463793, 1.3269929868683483, -35.130828753690757, 4.7152698497791361, -927.95231088817741, -340.2013396813789,
            29.462407430393313, 98.029472599632527, -73.667600160394088, 8.5433182111561674, 5.5958144547025732, -5.642604613003833, -92.686828162731572, 210.51372419423618,
            -0.61594104187685272, 1.1944588970817445, -0.04141573656885713, 0.0, 0.0, 0.0, 0.0, 0.0,
            1.5089764170640172, 1.7076863033963408, -0.61830729027401621, 0.0, 0.0, 0.0, 0.0, 0.0,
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
}

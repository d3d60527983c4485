//! Symmetric eigen-decomposition by cyclic Jacobi rotations, the closed-form
//! smallest eigenvector of a 3x3 Gram matrix, and from them the dominant left
//! singular subspace of Z (the projection P of PCTC and PHFMC, seed 001 §4.1)
//! on preallocated buffers.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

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
pub(super) fn smallest_eigenvector_3x3(g: &DMatrix<f64>) -> Option<[f64; 3]> {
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
        for (row, j) in (0..nc).filter(|&j| j != axis).enumerate() {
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
        }
        Ok(())
    }
}

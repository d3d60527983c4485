//! Eigenvalues of a general real matrix without allocating (the closed-loop
//! poles of every stability-map point): balancing, Householder Hessenberg
//! reduction and the Francis double-shift QR iteration, optionally started
//! from given shifts (a controller's designed poles).

use nalgebra::DMatrix;

use crate::error::{Error, Result};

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

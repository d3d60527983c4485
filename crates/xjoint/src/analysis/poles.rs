//! The poles of a linearised loop: the largest real part (continuous time) or
//! modulus (sampled) of the eigenvalues, and the designed poles of a task-space
//! PID (Cardano) as shifts for the QR iteration.

use nalgebra::DMatrix;

use crate::error::Result;

/// Largest real part of the eigenvalues of A; NaN when A is not finite or
/// the QR iteration fails (see [`max_real_excluding`]).
pub fn max_real_part(a: &DMatrix<f64>) -> f64 {
    max_real_excluding(a, 0)
}

/// Largest real part of the eigenvalues of A, leaving out the `skip`
/// eigenvalues closest to 0 (structural zero poles, e.g. cobot mode); NaN
/// when A is not finite or the QR iteration does not converge.
pub fn max_real_excluding(a: &DMatrix<f64>, skip: usize) -> f64 {
    let n = a.nrows();
    max_real_in_place(&mut a.clone(), skip, &mut vec![0.0; n], &mut vec![0.0; n], &[]).unwrap_or(f64::NAN)
}

/// [`max_real_excluding`] on caller buffers (`re`, `im` of length >= n), `a`
/// overwritten; `hints`: expected poles as double shifts (see
/// [`crate::math::eigenvalues_with_shifts`]), which save QR steps only.
pub(crate) fn max_real_in_place(a: &mut DMatrix<f64>, skip: usize, re: &mut [f64], im: &mut [f64], hints: &[(f64, f64)]) -> Result<f64> {
    let n = a.nrows();
    crate::math::eigenvalues_with_shifts(a, re, im, hints)?;
    if skip == 0 {
        return Ok(re[..n].iter().copied().fold(f64::NEG_INFINITY, f64::max));
    }
    // (modulus, real part), on the stack up to 64 poles
    let mut stack = [(0.0f64, 0.0f64); 64];
    let mut heap = Vec::new();
    let poles: &mut [(f64, f64)] = if n <= stack.len() {
        &mut stack[..n]
    } else {
        heap.resize(n, (0.0, 0.0));
        &mut heap
    };
    for (k, pole) in poles.iter_mut().enumerate() {
        *pole = (re[k].hypot(im[k]), re[k]);
    }
    poles.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
    Ok(poles[skip.min(n)..].iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max))
}

/// Largest modulus of the eigenvalues of a transition matrix.
/// NaN when A is not finite or the QR iteration does not converge.
pub fn max_modulus(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    match crate::math::eigenvalues_in_place(&mut a.clone(), &mut re, &mut im) {
        Ok(()) => re.iter().zip(&im).map(|(x, y)| x.hypot(*y)).fold(0.0, f64::max),
        Err(_) => f64::NAN,
    }
}

/// The designed poles of a task-space PID, the roots of s^3 + kd s^2 + kp s + ki
/// per coordinate (a triple pole at -omega for [`crate::control::Gains::from_omega`]),
/// paired as double shifts (sum, product) for the QR iteration: CTC places
/// them exactly, PCTC some of them, and as a defective cluster they cost the
/// usual shifts many steps.
pub(crate) fn designed_shifts(gains: &crate::control::Gains) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for r in 0..gains.kp.len() {
        let Some(roots) = pid_roots(gains.kp[r], gains.kd[r], gains.ki[r]) else {
            continue; // no hint for absurd gains (hints only save QR steps)
        };
        if roots[1].1 != 0.0 {
            // a real root and a complex pair
            let (re, im) = roots[1];
            out.push((2.0 * re, re * re + im * im));
            out.push((2.0 * roots[0].0, roots[0].0 * roots[0].0));
        } else {
            out.push((roots[0].0 + roots[1].0, roots[0].0 * roots[1].0));
            out.push((2.0 * roots[2].0, roots[2].0 * roots[2].0));
        }
    }
    out
}

/// The roots (re, im) of s^3 + kd s^2 + kp s + ki by Cardano's formula: s =
/// u - kd / 3, u^3 + p u + q = 0, which keeps the triple root of (s + omega)^3
/// exact (p = q = 0) where an eigensolver would split it by eps^(1/3). With a
/// complex pair, it is roots 1 and 2. None for non-finite intermediate values.
pub(super) fn pid_roots(kp: f64, kd: f64, ki: f64) -> Option<[(f64, f64); 3]> {
    let shift = kd / 3.0;
    let p = kp - kd * shift;
    let q = 2.0 * shift * shift * shift - kp * shift + ki;
    let disc = (q / 2.0).powi(2) + (p / 3.0).powi(3);
    if !(p.is_finite() && q.is_finite() && disc.is_finite()) {
        return None;
    }
    if disc > 0.0 {
        // one real root a + b and the pair -(a + b) / 2 +- i sqrt(3) / 2 (a - b)
        let (a, b) = ((-q / 2.0 + disc.sqrt()).cbrt(), (-q / 2.0 - disc.sqrt()).cbrt());
        let (pair_re, pair_im) = (-(a + b) / 2.0 - shift, 3f64.sqrt() / 2.0 * (a - b));
        Some([(a + b - shift, 0.0), (pair_re, pair_im), (pair_re, -pair_im)])
    } else if p == 0.0 {
        Some([(-shift, 0.0); 3]) // a triple root
    } else {
        // three real roots (trigonometric form)
        let m = 2.0 * (-p / 3.0).sqrt();
        let theta = ((3.0 * q / (p * m)).clamp(-1.0, 1.0)).acos() / 3.0;
        Some([0.0, 1.0, 2.0].map(|k: f64| (m * (theta - 2.0 * std::f64::consts::PI * k / 3.0).cos() - shift, 0.0)))
    }
}

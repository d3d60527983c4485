//! Jacobians by central differences (the linearisations, the spatial statics' Newton steps).

use nalgebra::DMatrix;

use crate::error::{Error, Result};

/// Jacobian (rows x len(x0)) of `f` at x0 by central differences, with steps eps (1 + |x_i|).
pub(crate) fn central_differences(
    x0: &[f64],
    rows: usize,
    eps: f64,
    interrupt: Option<&crate::Interrupt>,
    mut f: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<DMatrix<f64>> {
    let size = x0.len();
    let mut a = DMatrix::zeros(rows, size);
    let (mut fp, mut fm) = (vec![0.0; rows], vec![0.0; rows]);
    let mut x = x0.to_vec();
    for i in 0..size {
        crate::interrupt::check(interrupt, "linearisation")?;
        if let Some(int) = interrupt {
            int.advance(1);
        }
        let h = eps * (1.0 + x0[i].abs());
        x[i] = x0[i] + h;
        f(&x, &mut fp)?;
        x[i] = x0[i] - h;
        f(&x, &mut fm)?;
        x[i] = x0[i];
        for k in 0..rows {
            a[(k, i)] = (fp[k] - fm[k]) / (2.0 * h);
        }
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(Error::numerical("linearisation", "non-finite matrix"));
    }
    Ok(a)
}

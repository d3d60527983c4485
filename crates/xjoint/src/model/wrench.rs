//! The force the environment applies on the end effector, f_q = [f_x, f_y, m_z]
//! in the base frame (a planar wrench; seed 000 Eq. 5: M alpha'' + d = Z f + J^T f_q),
//! given as [f_x, f_y] or [f_x, f_y, m_z]: one check of that input for the
//! dynamics, the statics and the controllers' measurements.

use crate::error::{check_vector, Error, Result};

/// A planar wrench [f_x, f_y, m_z] on the end effector [N, N, N m].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench(pub [f64; 3]);

impl Wrench {
    /// From [f_x, f_y] (m_z = 0) or [f_x, f_y, m_z]; the error names `quantity`
    /// and says what is wrong (length, non-finite value).
    pub fn from_slice(quantity: &str, f: &[f64]) -> Result<Self> {
        if f.len() != 2 && f.len() != 3 {
            return Err(Error::input(quantity, format!("expected [f_x, f_y] or [f_x, f_y, m_z], got {} values", f.len())));
        }
        check_vector(quantity, f, f.len())?;
        Ok(Wrench([f[0], f[1], f.get(2).copied().unwrap_or(0.0)]))
    }

    /// As [`Wrench::from_slice`], zero when there is no force.
    pub fn from_option(quantity: &str, f: Option<&[f64]>) -> Result<Self> {
        f.map_or(Ok(Wrench::default()), |f| Wrench::from_slice(quantity, f))
    }

    /// Component `row` of an already checked force given as a slice (0 for
    /// m_z when only [f_x, f_y] is given, and when there is no force).
    #[inline]
    pub fn component_of(f: Option<&[f64]>, row: usize) -> f64 {
        f.and_then(|f| f.get(row).copied()).unwrap_or(0.0)
    }
}

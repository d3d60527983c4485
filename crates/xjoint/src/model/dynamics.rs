//! Forward and inverse dynamics, energies, and the external end-effector force
//! (seed 000 Eq. 5: M alpha_ddot + d = Z f + J^T f_q).

use nalgebra::DVector;

use crate::error::{check_vector, Error, Result};
use crate::model::robot::Robot;
use crate::model::Data;

/// Adds J^T f_q to `out`, where f_q is a force [f_x, f_y] at the end-effector
/// point or a wrench [f_x, f_y, m_z].
pub(crate) fn add_external(data: &Data, f_ext: &[f64], out: &mut DVector<f64>) -> Result<()> {
    crate::model::Wrench::from_slice("f_ext", f_ext)?;
    for j in 0..data.n_joints() {
        for (row, f) in f_ext.iter().enumerate() {
            out[j] += data.jacobian[(row, j)] * f;
        }
    }
    Ok(())
}

impl Robot {
    /// Joint accelerations alpha_ddot = M^-1 (Z f + J^T f_q - d) from the state
    /// already evaluated in `data` by [`Robot::evaluate`]. Writes into `out`;
    /// allocates nothing.
    pub fn forward_dynamics_into(&self, data: &mut Data, tensions: &[f64], f_ext: Option<&[f64]>, out: &mut [f64]) -> Result<()> {
        crate::error::check_tensions("tensions", tensions, self.n_cables())?;
        check_vector("alpha_ddot (output)", out, self.n_joints())?;
        for i in 0..self.n_joints() {
            let mut v = -data.bias[i];
            for (j, f) in tensions.iter().enumerate() {
                v += data.z[(i, j)] * f;
            }
            data.rhs[i] = v;
        }
        if let Some(f) = f_ext {
            let mut rhs = std::mem::replace(&mut data.rhs, DVector::zeros(0));
            let res = add_external(data, f, &mut rhs);
            data.rhs = rhs;
            res?;
        }
        data.solve_mass_in_place()?;
        out.copy_from_slice(data.rhs.as_slice());
        if out.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical("alpha_ddot", "non-finite joint acceleration"));
        }
        Ok(())
    }

    /// Forward dynamics at (alpha, alpha_dot) with tensions f and an optional
    /// end-effector force (allocating convenience form).
    pub fn forward_dynamics(&self, alpha: &[f64], alpha_dot: &[f64], tensions: &[f64], f_ext: Option<&[f64]>) -> Result<Vec<f64>> {
        let mut data = self.create_data();
        self.evaluate(&mut data, alpha, alpha_dot)?;
        let mut out = vec![0.0; self.n_joints()];
        self.forward_dynamics_into(&mut data, tensions, f_ext, &mut out)?;
        Ok(out)
    }

    /// Joint torques M alpha_ddot + d needed for the motion (inverse dynamics);
    /// the cables and the external force must supply Z f + J^T f_q = this.
    pub fn inverse_dynamics(&self, alpha: &[f64], alpha_dot: &[f64], alpha_ddot: &[f64]) -> Result<Vec<f64>> {
        let mut data = self.create_data();
        self.evaluate(&mut data, alpha, alpha_dot)?;
        check_vector("alpha_ddot", alpha_ddot, self.n_joints())?;
        let a = DVector::from_column_slice(alpha_ddot);
        Ok((&data.mass * a + &data.bias).as_slice().to_vec())
    }

    /// Kinetic energy 1/2 alpha_dot^T M alpha_dot, motors included [J].
    pub fn kinetic_energy(&self, alpha: &[f64], alpha_dot: &[f64]) -> Result<f64> {
        let mut data = self.create_data();
        self.evaluate(&mut data, alpha, alpha_dot)?;
        let v = DVector::from_column_slice(alpha_dot);
        Ok(0.5 * v.dot(&(&data.mass * &v)))
    }

    /// Potential energy of gravity and springs [J].
    pub fn potential_energy(&self, alpha: &[f64]) -> Result<f64> {
        let mut data = self.create_data();
        self.evaluate(&mut data, alpha, &vec![0.0; self.n_joints()])?;
        Ok(data.potential_energy)
    }
}

//! The coordinates a spatial robot's controllers and statics can hold ([`SpatialOutput`]): the
//! end effector's x, y, z in the base frame, the base angle psi, and xl, yl, zl, the end
//! effector in the frame that turns with the base (p_l = R^T p, R the base rotation); their
//! values, Jacobian rows and J_dot q_dot from an evaluation ([`OutputKinematics`]).

use nalgebra::{DVector, Matrix3, Matrix3xX, Rotation3, Unit, Vector3};

use crate::error::{Error, Result};
use crate::model::spatial::{SpatialData, SpatialRobot};

/// A coordinate a spatial task controller can control.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpatialOutput {
    /// End-effector x in the base frame [m].
    X,
    /// End-effector y [m].
    Y,
    /// End-effector z [m].
    Z,
    /// The base angle psi [rad].
    Psi,
    /// End-effector x in the frame turning with the base [m].
    LocalX,
    /// End-effector y in the frame turning with the base [m].
    LocalY,
    /// End-effector z in the frame turning with the base [m].
    LocalZ,
}

/// The names of the outputs, as in scenario files and Python.
pub const SPATIAL_OUTPUT_NAMES: &str = "x, y, z, psi, xl, yl, zl";

impl SpatialOutput {
    /// Reads a name ("x", "y", "z", "psi", "xl", "yl", "zl").
    pub fn parse(word: &str) -> Result<Self> {
        Ok(match word.trim().to_ascii_lowercase().as_str() {
            "x" => SpatialOutput::X,
            "y" => SpatialOutput::Y,
            "z" => SpatialOutput::Z,
            "psi" => SpatialOutput::Psi,
            "xl" => SpatialOutput::LocalX,
            "yl" => SpatialOutput::LocalY,
            "zl" => SpatialOutput::LocalZ,
            other => return Err(Error::input("outputs", format!("unknown coordinate '{other}'; use {SPATIAL_OUTPUT_NAMES}"))),
        })
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            SpatialOutput::X => "x",
            SpatialOutput::Y => "y",
            SpatialOutput::Z => "z",
            SpatialOutput::Psi => "psi",
            SpatialOutput::LocalX => "xl",
            SpatialOutput::LocalY => "yl",
            SpatialOutput::LocalZ => "zl",
        }
    }
}

/// The kinematics of every output at one evaluation.
pub(crate) struct OutputKinematics {
    q: Vec<f64>,
    p: Vector3<f64>,
    jv: Matrix3xX<f64>,
    jdot_v: Vector3<f64>,
    /// p_l, J_l, J_l_dot q_dot in the frame turning with the base (with a base)
    local: Option<(Vector3<f64>, Matrix3xX<f64>, Vector3<f64>)>,
}

impl OutputKinematics {
    /// From the evaluation `data` at (q, q_dot).
    pub(crate) fn new(robot: &SpatialRobot, data: &SpatialData, q: &[f64], q_dot: &[f64]) -> Self {
        let p = data.ee_position;
        let jv: Matrix3xX<f64> = data.jacobian.fixed_rows::<3>(0).into_owned();
        let v = &jv * DVector::from_column_slice(q_dot);
        let p_dot = Vector3::new(v[0], v[1], v[2]);
        let jdot_v = Vector3::new(data.jacobian_dot_q_dot[0], data.jacobian_dot_q_dot[1], data.jacobian_dot_q_dot[2]);
        // the frame turning with the base: p_l = R^T p, J_l = R^T (J_v - (a x p) e_psi^T),
        // J_l_dot q_dot = R^T (J_v_dot q_dot - 2 psi_dot a x p_dot + psi_dot^2 a x (a x p))
        let local = robot.base().map(|b| {
            let r_t: Matrix3<f64> = Rotation3::from_axis_angle(&Unit::new_unchecked(b.axis), -q[0]).into_inner();
            let a = b.axis;
            let mut jl = r_t * &jv;
            let axp = r_t * a.cross(&p);
            for i in 0..3 {
                jl[(i, 0)] -= axp[i];
            }
            let w = q_dot[0];
            let jl_dot = r_t * (jdot_v - 2.0 * w * a.cross(&p_dot) + w * w * a.cross(&a.cross(&p)));
            (r_t * p, jl, jl_dot)
        });
        OutputKinematics { q: q.to_vec(), p, jv, jdot_v, local }
    }

    /// (value, Jacobian row, J_dot q_dot) of one output (psi and the local coordinates need a base).
    pub(crate) fn of(&self, output: SpatialOutput) -> (f64, Vec<f64>, f64) {
        match output {
            SpatialOutput::X | SpatialOutput::Y | SpatialOutput::Z => {
                let i = output as usize; // X, Y, Z are 0, 1, 2
                (self.p[i], self.jv.row(i).iter().copied().collect(), self.jdot_v[i])
            }
            SpatialOutput::Psi => {
                let mut row = vec![0.0; self.q.len()];
                row[0] = 1.0;
                (self.q[0], row, 0.0)
            }
            SpatialOutput::LocalX | SpatialOutput::LocalY | SpatialOutput::LocalZ => {
                let i = output as usize - SpatialOutput::LocalX as usize;
                let (pl, jl, jl_dot) = self.local.as_ref().expect("local coordinates need a base (checked by the caller)");
                (pl[i], jl.row(i).iter().copied().collect(), jl_dot[i])
            }
        }
    }
}

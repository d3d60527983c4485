//! The buffers and results of one evaluation of a robot ([`Data`]), allocated
//! once per robot (as Pinocchio's Data / MuJoCo's mjData) so that evaluating
//! the model in a control loop allocates nothing; [`Robot::evaluate`] fills
//! them (`evaluate.rs`). Also the mass-matrix factorisation and solves on
//! these buffers (L D L^T, `math::ldlt`).

use nalgebra::{DMatrix, DVector, Vector3};

use crate::error::{Error, Result};
use crate::math::{ldlt_in_place, ldlt_solve};
use crate::model::evaluate::Aggregate;
use crate::model::joint::JointGeometry;
use crate::model::robot::Robot;

/// Reusable buffers and results of one evaluation of a robot.
#[derive(Clone, Debug)]
pub struct Data {
    pub(super) n: usize,
    pub(super) nc: usize,
    /// The fingerprint of the robot this `Data` is for.
    pub(super) model: u64,
    /// Joint angles of the last evaluation.
    pub alpha: Vec<f64>,
    /// Joint velocities of the last evaluation.
    pub alpha_dot: Vec<f64>,
    /// Joint geometry of every joint at the last evaluated alpha.
    pub joints: Vec<JointGeometry>,
    pub(super) frame_origin: Vec<[f64; 2]>,
    pub(super) frame_angle: Vec<f64>,
    /// (cos, sin) of the frame angles, computed once per evaluation.
    pub(super) frame_trig: Vec<(f64, f64)>,
    pub(super) frame_omega: Vec<f64>,
    pub(super) frame_bias: Vec<[f64; 2]>,
    pub(super) aggregates: Vec<Aggregate>,
    /// V_k = dO_{k+1}/dalpha_k - S O_{k+1}: a point p beyond joint k has the
    /// Jacobian column V_k + S p (S the 90 deg rotation).
    pub(super) twists: Vec<[f64; 2]>,
    /// Inertia matrix M(alpha), motor inertia included (seed 003 Eq. 24).
    pub mass: DMatrix<f64>,
    /// d(alpha, alpha_dot) = coriolis + potential_gradient + friction.
    pub bias: DVector<f64>,
    /// Coriolis and centrifugal terms, motors included (seed 003 Eq. 26).
    pub coriolis: DVector<f64>,
    /// Gradient of the potential energy (gravity and springs).
    pub potential_gradient: DVector<f64>,
    /// Viscous joint friction torque f_v (2 phi'^2 + 2 psi'^2) alpha_dot (seed 001 §2.2).
    pub friction: DVector<f64>,
    /// Potential energy (gravity and springs) [J].
    pub potential_energy: f64,
    /// Variable cable lengths [m].
    pub lengths: DVector<f64>,
    /// Transmission matrix Z[i, j] = -d l_j / d alpha_i.
    pub z: DMatrix<f64>,
    /// Z_dot^T alpha_dot (the cable-length accelerations' velocity part, negated).
    pub z_dot_t_alpha_dot: DVector<f64>,
    /// End-effector pose [x, y, gamma].
    pub ee: Vector3<f64>,
    /// End-effector Jacobian, rows x, y, gamma.
    pub jacobian: DMatrix<f64>,
    /// J_dot * alpha_dot, rows x, y, gamma.
    pub jacobian_dot_alpha_dot: Vector3<f64>,
    /// L D L^T factor of M after `factor_mass` (`math::ldlt_in_place`: strict lower triangle of L, 1 / D_jj on the diagonal).
    pub(super) factor: DMatrix<f64>,
    pub(super) factored: bool,
    /// The last evaluation succeeded (its `alpha` is the one above).
    pub(super) evaluated: bool,
    pub(crate) rhs: DVector<f64>,
}

impl Data {
    /// Buffers sized for `robot`; nothing evaluated yet.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.n_joints();
        let nc = robot.n_cables();
        Data {
            n,
            nc,
            model: robot.fingerprint,
            alpha: vec![0.0; n],
            alpha_dot: vec![0.0; n],
            joints: vec![JointGeometry::default(); n],
            frame_origin: vec![[0.0; 2]; n + 1],
            frame_angle: vec![0.0; n + 1],
            frame_trig: vec![(1.0, 0.0); n + 1],
            frame_omega: vec![0.0; n + 1],
            frame_bias: vec![[0.0; 2]; n + 1],
            aggregates: vec![Aggregate::default(); n],
            twists: vec![[0.0; 2]; n],
            mass: DMatrix::zeros(n, n),
            bias: DVector::zeros(n),
            coriolis: DVector::zeros(n),
            potential_gradient: DVector::zeros(n),
            friction: DVector::zeros(n),
            potential_energy: 0.0,
            lengths: DVector::zeros(nc),
            z: DMatrix::zeros(n, nc),
            z_dot_t_alpha_dot: DVector::zeros(nc),
            ee: Vector3::zeros(),
            jacobian: DMatrix::zeros(3, n),
            jacobian_dot_alpha_dot: Vector3::zeros(),
            factor: DMatrix::zeros(n, n),
            factored: false,
            evaluated: false,
            rhs: DVector::zeros(n),
        }
    }

    /// Copies another `Data` of the same robot into this one without
    /// allocating (an evaluation shared by two users of the same model: the
    /// stability maps hand theirs to the controller they check). False, with
    /// nothing copied, when it was made for another robot.
    pub(crate) fn copy_from(&mut self, other: &Data) -> bool {
        if (self.model, self.n, self.nc) != (other.model, other.n, other.nc) {
            return false;
        }
        self.alpha.copy_from_slice(&other.alpha);
        self.alpha_dot.copy_from_slice(&other.alpha_dot);
        self.joints.copy_from_slice(&other.joints);
        self.frame_origin.copy_from_slice(&other.frame_origin);
        self.frame_angle.copy_from_slice(&other.frame_angle);
        self.frame_trig.copy_from_slice(&other.frame_trig);
        self.frame_omega.copy_from_slice(&other.frame_omega);
        self.frame_bias.copy_from_slice(&other.frame_bias);
        self.aggregates.copy_from_slice(&other.aggregates);
        self.twists.copy_from_slice(&other.twists);
        self.mass.copy_from(&other.mass);
        self.bias.copy_from(&other.bias);
        self.coriolis.copy_from(&other.coriolis);
        self.potential_gradient.copy_from(&other.potential_gradient);
        self.friction.copy_from(&other.friction);
        self.potential_energy = other.potential_energy;
        self.lengths.copy_from(&other.lengths);
        self.z.copy_from(&other.z);
        self.z_dot_t_alpha_dot.copy_from(&other.z_dot_t_alpha_dot);
        self.ee = other.ee;
        self.jacobian.copy_from(&other.jacobian);
        self.jacobian_dot_alpha_dot = other.jacobian_dot_alpha_dot;
        self.factor.copy_from(&other.factor);
        self.factored = other.factored;
        self.evaluated = other.evaluated;
        self.rhs.copy_from(&other.rhs);
        true
    }

    /// True when the last evaluation succeeded.
    pub(crate) fn is_evaluated(&self) -> bool {
        self.evaluated
    }

    /// True when the last evaluation succeeded at exactly these joint angles
    /// (then M, Z, J and the joint geometry hold there, whatever the velocity).
    pub(crate) fn holds_configuration(&self, alpha: &[f64]) -> bool {
        self.holds_configuration_near(alpha, 0.0)
    }

    /// The same, to `tol` rad in each joint angle.
    pub(crate) fn holds_configuration_near(&self, alpha: &[f64], tol: f64) -> bool {
        self.evaluated && self.alpha.len() == alpha.len() && self.alpha.iter().zip(alpha).all(|(a, b)| (a - b).abs() <= tol)
    }

    /// Number of joints of the robot this `Data` is for.
    pub fn n_joints(&self) -> usize {
        self.n
    }

    /// Number of cables of the robot this `Data` is for.
    pub fn n_cables(&self) -> usize {
        self.nc
    }

    /// Origin (top-bar centre) of frame k: k = 0 is the base, k = i the top of joint i.
    pub fn frame_origin(&self, k: usize) -> [f64; 2] {
        self.frame_origin[k]
    }

    /// Absolute angle of frame k.
    pub fn frame_angle(&self, k: usize) -> f64 {
        self.frame_angle[k]
    }

    /// Factorises M (L D L^T, square-root-free Cholesky) into a buffer held by the `Data`; the
    /// `solve_factored_*` methods then apply M^-1 without allocating.
    #[inline] // on the plant's hot path: out of line it costs 0.3 % of the wall run (callgrind)
    pub fn factor_mass(&mut self) -> Result<()> {
        self.factor.copy_from(&self.mass);
        self.factored = ldlt_in_place(&mut self.factor);
        if self.factored {
            Ok(())
        } else {
            Err(Error::numerical("mass matrix", "not positive definite (check the masses and actuation.motor_inertia)"))
        }
    }

    /// b <- M^-1 b with the factor of the last `factor_mass`.
    pub fn solve_factored_vector(&self, b: &mut DVector<f64>) -> Result<()> {
        self.check_factored(b.len())?;
        ldlt_solve(&self.factor, b.as_mut_slice());
        Ok(())
    }

    /// B <- M^-1 B with the factor of the last `factor_mass`.
    pub fn solve_factored_matrix(&self, b: &mut DMatrix<f64>) -> Result<()> {
        self.check_factored(b.nrows())?;
        for mut column in b.column_iter_mut() {
            ldlt_solve(&self.factor, column.as_mut_slice());
        }
        Ok(())
    }

    fn check_factored(&self, rows: usize) -> Result<()> {
        if !self.factored {
            return Err(Error::numerical("mass matrix", "not factorised"));
        }
        if rows != self.n {
            return Err(Error::input("right-hand side", format!("expected {} rows, got {rows}", self.n)));
        }
        Ok(())
    }

    /// Solves M x = rhs in place (`rhs` is `self.rhs`), allocation-free.
    pub(crate) fn solve_mass_in_place(&mut self) -> Result<()> {
        self.factor_mass()?;
        let mut rhs = std::mem::replace(&mut self.rhs, DVector::zeros(0));
        let res = self.solve_factored_vector(&mut rhs);
        self.rhs = rhs;
        res
    }
}

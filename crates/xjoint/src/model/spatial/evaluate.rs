//! The evaluation of a spatial robot into a [`SpatialData`]: link frames, the end effector's
//! pose, Jacobian and J_dot q_dot, M and d from the bodies in 3D, Z and the planar laws of the
//! in-plane part, forward dynamics and energies (docs/spatial.rst).
//!
//! Bodies and their sums. Every body b (the two diagonal bars and the top bar of each joint,
//! the end effector) has, by a recursion up the links with q_ddot = 0, its centre p, its
//! linear and angular Jacobians J_v, J_w (3 x n_dof), its angular velocity w and its
//! velocity-product accelerations a (linear) and e (angular). Lagrange's equations of a
//! rigid body give
//!   M = sum_b m J_v^T J_v + J_w^T I J_w,
//!   d = sum_b J_v^T m (a - g) + J_w^T (I e + w x I w)
//! (Newton-Euler projected on the joint space), which holds the centrifugal and gyroscopic
//! couplings between the base rotation and the bending. The motors, springs and pivots'
//! friction are the planar laws of each joint (`SpatialRobot::drive`), added on the alpha rows.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, Matrix4, Rotation3, Unit, Vector3, Vector6};

use crate::error::{Error, Result};
use crate::math::{ldlt_in_place, ldlt_solve};
use crate::model::data::Data;
use crate::model::joint::{D2, P2};
use crate::model::robot::InertiaModel;
use crate::model::spatial::SpatialRobot;

/// The kinematics of one link frame (or one body) with q_ddot = 0.
#[derive(Clone, Debug)]
struct Moving {
    origin: Vector3<f64>,
    rotation: Matrix3<f64>,
    omega: Vector3<f64>,
    /// velocity-product accelerations, linear (of the origin) and angular
    accel: Vector3<f64>,
    angular_accel: Vector3<f64>,
    jv: Matrix3xX<f64>,
    jw: Matrix3xX<f64>,
}

impl Moving {
    fn new(n_dof: usize) -> Self {
        Moving {
            origin: Vector3::zeros(),
            rotation: Matrix3::identity(),
            omega: Vector3::zeros(),
            accel: Vector3::zeros(),
            angular_accel: Vector3::zeros(),
            jv: Matrix3xX::zeros(n_dof),
            jw: Matrix3xX::zeros(n_dof),
        }
    }
}

/// Reusable buffers and results of one evaluation of a spatial robot.
#[derive(Clone, Debug)]
pub struct SpatialData {
    model: u64,
    /// State of the last evaluation: (psi, alpha) with a base, alpha without.
    pub q: Vec<f64>,
    /// Its rates.
    pub q_dot: Vec<f64>,
    /// The in-plane part's evaluation (joint geometry, Z, the motors, springs and friction).
    pub planar: Data,
    links: Vec<Moving>,
    body: Moving,
    /// M(q), motors and base included.
    pub mass: DMatrix<f64>,
    /// d(q, q_dot) in M q_ddot + d = [tau_psi; Z f] + J^T w.
    pub bias: DVector<f64>,
    /// Z (n_dof x n_cables): Z[i, j] = -d l_j / d q_i; the base's row is zero.
    pub z: DMatrix<f64>,
    /// Variable cable lengths [m].
    pub lengths: DVector<f64>,
    /// Z_dot^T q_dot (the cable-length accelerations' velocity part, negated).
    pub z_dot_t_q_dot: DVector<f64>,
    /// End-effector position in the base frame [m].
    pub ee_position: Vector3<f64>,
    /// Rotation of the last link (the end effector's orientation).
    pub ee_rotation: Matrix3<f64>,
    /// End-effector Jacobian (6 x n_dof): linear velocity rows, then angular velocity rows.
    pub jacobian: DMatrix<f64>,
    /// J_dot q_dot (linear, angular).
    pub jacobian_dot_q_dot: Vector6<f64>,
    /// Potential energy: gravity and springs [J].
    pub potential_energy: f64,
    /// Kinetic energy 1/2 q_dot^T M q_dot [J].
    pub kinetic_energy: f64,
    factor: DMatrix<f64>,
    rhs: DVector<f64>,
}

impl SpatialData {
    /// Buffers sized for `robot`.
    pub fn new(robot: &SpatialRobot) -> Self {
        let (n, nd, nc) = (robot.n_joints(), robot.n_dof(), robot.n_cables());
        SpatialData {
            model: robot.fingerprint,
            q: vec![0.0; nd],
            q_dot: vec![0.0; nd],
            planar: robot.drive.create_data(),
            links: vec![Moving::new(nd); n + 1],
            body: Moving::new(nd),
            mass: DMatrix::zeros(nd, nd),
            bias: DVector::zeros(nd),
            z: DMatrix::zeros(nd, nc),
            lengths: DVector::zeros(nc),
            z_dot_t_q_dot: DVector::zeros(nc),
            ee_position: Vector3::zeros(),
            ee_rotation: Matrix3::identity(),
            jacobian: DMatrix::zeros(6, nd),
            jacobian_dot_q_dot: Vector6::zeros(),
            potential_energy: 0.0,
            kinetic_energy: 0.0,
            factor: DMatrix::zeros(nd, nd),
            rhs: DVector::zeros(nd),
        }
    }

    /// Solves M(q) x = b in place (`b` of length n_dof) with the mass matrix of the last
    /// evaluation (L D L^T); errors when M is not positive definite.
    pub(crate) fn solve_mass(&mut self, b: &mut [f64]) -> Result<()> {
        self.factor.copy_from(&self.mass);
        if !ldlt_in_place(&mut self.factor) {
            return Err(Error::numerical("mass matrix", format!("not positive definite at q = {:?}", self.q)));
        }
        ldlt_solve(&self.factor, b);
        Ok(())
    }

    /// Origin and rotation of link k (0: the base bar of joint 1; k: the top bar of joint k).
    pub fn link_frame(&self, k: usize) -> Matrix4<f64> {
        let l = &self.links[k];
        let mut t = Matrix4::identity();
        t.fixed_view_mut::<3, 3>(0, 0).copy_from(&l.rotation);
        t.fixed_view_mut::<3, 1>(0, 3).copy_from(&l.origin);
        t
    }
}

fn rotation_z(c: f64, s: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The body at planar point `point(alpha)` of the plane frame `plane` (= R_k R_y(phi_k)) of
/// link `frame`, turning in the plane with angle `angle(alpha)`: its kinematics into `out`.
fn body_in_plane(frame: &Moving, plane: &Matrix3<f64>, point: &P2, angle: &D2, column: usize, rate: f64, out: &mut Moving) {
    let normal: Vector3<f64> = plane.column(2).into();
    let r = plane * Vector3::new(point.x.v, point.y.v, 0.0);
    let r1 = plane * Vector3::new(point.x.d1, point.y.d1, 0.0);
    let r2 = plane * Vector3::new(point.x.d2, point.y.d2, 0.0);
    let w = frame.omega;
    out.origin = frame.origin + r;
    // d/dt (E q) = w x E q + E q' alpha_dot, once more with alpha_ddot = 0
    out.accel = frame.accel + frame.angular_accel.cross(&r) + w.cross(&w.cross(&r)) + 2.0 * rate * w.cross(&r1) + rate * rate * r2;
    for j in 0..frame.jv.ncols() {
        let wj: Vector3<f64> = frame.jw.column(j).into();
        let v = frame.jv.column(j) + wj.cross(&r);
        out.jv.set_column(j, &v);
    }
    let own = out.jv.column(column) + r1;
    out.jv.set_column(column, &own);
    out.jw.copy_from(&frame.jw);
    let own_w = out.jw.column(column) + normal * angle.d1;
    out.jw.set_column(column, &own_w);
    out.omega = w + normal * (angle.d1 * rate);
    out.angular_accel = frame.angular_accel + w.cross(&normal) * (angle.d1 * rate) + normal * (angle.d2 * rate * rate);
    let (s, c) = angle.v.sin_cos();
    out.rotation = plane * rotation_z(c, s);
}

impl SpatialRobot {
    /// The evaluation buffers sized for this robot.
    pub fn create_data(&self) -> SpatialData {
        SpatialData::new(self)
    }

    /// Evaluates kinematics, cables and dynamics at (q, q_dot) into `data`. Fails on a wrong
    /// length, a non-finite input or a non-finite result.
    pub fn evaluate(&self, data: &mut SpatialData, q: &[f64], q_dot: &[f64]) -> Result<()> {
        if data.model != self.fingerprint {
            return Err(Error::input("data", "was made for another robot"));
        }
        let (n, nb, nd) = (self.n_joints(), self.base_dof(), self.n_dof());
        crate::error::check_vector("q", q, nd)?;
        crate::error::check_vector("q_dot", q_dot, nd)?;
        data.q.copy_from_slice(q);
        data.q_dot.copy_from_slice(q_dot);
        let (alpha, alpha_dot) = (&q[nb..], &q_dot[nb..]);
        self.drive.evaluate(&mut data.planar, alpha, alpha_dot)?;
        let p = &self.planar;
        // link 0: the base bar, turned by the base joint about its axis
        let base_in_plane = Rotation3::from_axis_angle(&Vector3::z_axis(), p.base_angle).into_inner();
        {
            let l0 = &mut data.links[0];
            l0.origin = Vector3::zeros();
            l0.accel = Vector3::zeros();
            l0.angular_accel = Vector3::zeros();
            l0.jv.fill(0.0);
            l0.jw.fill(0.0);
            match &self.base {
                Some(b) => {
                    l0.rotation = Rotation3::from_axis_angle(&Unit::new_unchecked(b.axis), q[0]).into_inner() * base_in_plane;
                    l0.omega = b.axis * q_dot[0];
                    l0.jw.set_column(0, &b.axis);
                }
                None => {
                    l0.rotation = base_in_plane;
                    l0.omega = Vector3::zeros();
                }
            }
        }
        data.mass.fill(0.0);
        data.bias.fill(0.0);
        let g = self.gravity;
        let mut gravity_energy = 0.0;
        let rod = p.inertia_model == InertiaModel::Rod;
        let (diag_unit, short_unit) = if rod { (p.diagonal_length.powi(2) / 12.0, p.short_length.powi(2) / 12.0) } else { (0.0, 0.0) };
        for k in 0..n {
            let geo = data.planar.joints[k];
            let (column, rate) = (nb + k, alpha_dot[k]);
            let plane = data.links[k].rotation * self.plane_rotations[k];
            let half = |x: D2| D2 { v: 0.5 * x.v, d1: 0.5 * x.d1, d2: 0.5 * x.d2 };
            let top_angle = D2 { v: alpha[k], d1: 1.0, d2: 0.0 };
            // the bars' centres (joint.rs): left at l_r / 2, right at l_l / 2 along the sides, top at h
            let bars = [
                (geo.along(&half(geo.l_right)), geo.phi, p.left_diagonal_mass[k], diag_unit),
                (geo.along(&half(geo.l_left)), geo.psi, p.right_diagonal_mass[k], diag_unit),
                (geo.top, top_angle, p.short_bar_mass, short_unit),
            ];
            for (point, angle, m, unit_inertia) in bars {
                body_in_plane(&data.links[k], &plane, &point, &angle, column, rate, &mut data.body);
                // a thin rod along the bar: m L^2 / 12 about the axes normal to it
                let axis: Vector3<f64> = data.body.rotation.column(0).into();
                let inertia = (Matrix3::identity() - axis * axis.transpose()) * (m * unit_inertia);
                gravity_energy -= m * g.dot(&data.body.origin);
                add_body(&mut data.mass, &mut data.bias, &data.body, m, &inertia, &g);
            }
            // the next link: the top bar's frame, untwisted (R_{k+1} = R_k R_y(phi) R_z(alpha) R_y(-phi))
            let (head, tail) = data.links.split_at_mut(k + 1);
            let (frame, next) = (&head[k], &mut tail[0]);
            body_in_plane(frame, &plane, &geo.top, &top_angle, column, rate, next);
            next.rotation *= self.plane_rotations[k].transpose();
        }
        // the end effector: a point h_o along the last link's y axis, isotropic inertia
        {
            let last = &data.links[n];
            let r = last.rotation * Vector3::new(0.0, p.ee_offset, 0.0);
            let body = &mut data.body;
            body.origin = last.origin + r;
            body.rotation = last.rotation;
            body.omega = last.omega;
            body.accel = last.accel + last.angular_accel.cross(&r) + last.omega.cross(&last.omega.cross(&r));
            body.angular_accel = last.angular_accel;
            for j in 0..nd {
                let wj: Vector3<f64> = last.jw.column(j).into();
                let v = last.jv.column(j) + wj.cross(&r);
                body.jv.set_column(j, &v);
            }
            body.jw.copy_from(&last.jw);
            data.ee_position = body.origin;
            data.ee_rotation = body.rotation;
            data.jacobian.view_mut((0, 0), (3, nd)).copy_from(&body.jv);
            data.jacobian.view_mut((3, 0), (3, nd)).copy_from(&body.jw);
            data.jacobian_dot_q_dot =
                Vector6::new(body.accel.x, body.accel.y, body.accel.z, body.angular_accel.x, body.angular_accel.y, body.angular_accel.z);
            if p.ee_mass > 0.0 || p.ee_inertia > 0.0 {
                gravity_energy -= p.ee_mass * g.dot(&body.origin);
                add_body(&mut data.mass, &mut data.bias, body, p.ee_mass, &(Matrix3::identity() * p.ee_inertia), &g);
            }
        }
        // the planar laws of the in-plane part on the alpha rows: motors, springs, pivots' friction
        let pl = &data.planar;
        let mut block = data.mass.view_mut((nb, nb), (n, n));
        block += &pl.mass;
        for i in 0..n {
            data.bias[nb + i] += pl.coriolis[i] + pl.potential_gradient[i] + pl.friction[i];
        }
        if let Some(b) = &self.base {
            data.mass[(0, 0)] += b.inertia;
            data.bias[0] += b.viscous * q_dot[0];
        }
        data.z.fill(0.0);
        data.z.view_mut((nb, 0), (n, self.n_cables())).copy_from(&pl.z);
        data.lengths.copy_from(&pl.lengths);
        data.z_dot_t_q_dot.copy_from(&pl.z_dot_t_alpha_dot);
        data.potential_energy = gravity_energy + pl.potential_energy;
        let v = DVector::from_column_slice(q_dot);
        data.kinetic_energy = 0.5 * v.dot(&(&data.mass * &v));
        let finite = data.mass.iter().chain(data.bias.iter()).chain(data.jacobian.iter()).all(|x| x.is_finite());
        if !finite {
            return Err(Error::numerical("dynamics", format!("non-finite M or d at q = {q:?}")));
        }
        Ok(())
    }

    /// q_ddot at (q, q_dot) under cable tensions f [N] and the base motor's torque [N m]
    /// (ignored without a base): M q_ddot = [tau; Z f] - d.
    pub fn forward_dynamics(
        &self,
        data: &mut SpatialData,
        q: &[f64],
        q_dot: &[f64],
        tensions: &[f64],
        base_torque: f64,
    ) -> Result<Vec<f64>> {
        crate::error::check_tensions("tensions", tensions, self.n_cables())?;
        if !base_torque.is_finite() {
            return Err(Error::input("base_torque", format!("must be finite, got {base_torque}")));
        }
        self.evaluate(data, q, q_dot)?;
        let f = DVector::from_column_slice(tensions);
        data.rhs = &data.z * f - &data.bias;
        if self.base.is_some() {
            data.rhs[0] += base_torque;
        }
        let mut out = data.rhs.as_slice().to_vec();
        data.solve_mass(&mut out)?;
        Ok(out)
    }

    /// The homogeneous transforms of links 0..n (0: the base bar) at q.
    pub fn link_frames(&self, q: &[f64]) -> Result<Vec<Matrix4<f64>>> {
        let mut data = self.create_data();
        self.evaluate(&mut data, q, &vec![0.0; self.n_dof()])?;
        Ok((0..=self.n_joints()).map(|k| data.link_frame(k)).collect())
    }
}

/// m J_v^T J_v + J_w^T I J_w into M and J_v^T m (a - g) + J_w^T (I e + w x I w) into d.
fn add_body(mass: &mut DMatrix<f64>, bias: &mut DVector<f64>, b: &Moving, m: f64, inertia: &Matrix3<f64>, g: &Vector3<f64>) {
    let iw = inertia * &b.jw;
    *mass += m * b.jv.transpose() * &b.jv + b.jw.transpose() * iw;
    let linear = m * (b.accel - g);
    let angular = inertia * b.angular_accel + b.omega.cross(&(inertia * b.omega));
    *bias += b.jv.transpose() * linear + b.jw.transpose() * angular;
}

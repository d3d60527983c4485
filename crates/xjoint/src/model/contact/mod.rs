//! Contact along the body: obstacles (`[[obstacles]]`), the robot's bodies as
//! 2D capsules, their distances and contact points with the joint-space
//! Jacobians, a compliant contact law, and the statics on supports
//! (docs/contact.rst).
//!
//! - `geometry`: analytic distances between a body's core segment and an obstacle's core;
//! - `obstacle`: the obstacle descriptions (serde) and their validated form;
//! - `bodies`: the bars, pulleys and end effector as capsules, their material points and Jacobians;
//! - `statics`: the rest pose on supports and the minimum tensions with supports (complementarity, Clarabel).
//!
//! The contact law ([`ContactParams`]), per contact of gap g (< 0 in contact),
//! normal n from the obstacle to the body and tangent t = S n, with the
//! contact point's velocity v (normal part v_n = n.v, tangential v_t = t.v):
//!
//!   f_n = max(0, k (-g) - c v_n)              (spring-damper on the penetration, never pulling)
//!   f_t = -mu f_n tanh(v_t / v_eps)           (regularised Coulomb friction)
//!
//! and the joint torques J_c^T (f_n n + f_t t) with J_c the Jacobian of the
//! contact point on the body's surface (the core point less the radius along n).
//!
//! A pivot (the tip C_k or D_k of a top bar, which is also the end of joint k's diagonal and
//! of joint k + 1's, and the centre of a pulley) is one physical point: when several bodies'
//! closest points to an obstacle are that pivot, it is one contact, the deepest body's (the
//! pulley when it is wider than the bars; at the same depth the link's own top bar), so a
//! pressed tip is as stiff as one contact (k), not three.

pub mod bodies;
pub mod geometry;
pub mod obstacle;
pub mod statics;
#[cfg(test)]
mod tests;

pub use bodies::{robot_bodies, Body, BodyKind, MaterialPoint};
pub use geometry::{CoreBox, Proximity, V2};
pub use obstacle::{compile_obstacles, Core, Obstacle, ObstacleSpec};
pub use statics::{SupportForce, SupportOptions, SupportedPose, SupportedTensions};

use crate::error::{Error, Result};
use crate::model::contact::geometry::{dot, half_plane_distance, perp, scale, sub};
use crate::model::data::Data;
use crate::model::robot::Robot;

/// Parameters of the contact law and of the bodies' shapes (docs/contact.rst).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactParams {
    /// Normal stiffness k [N/m] (default 2e4: 1 mm of penetration under 20 N).
    pub stiffness: f64,
    /// Normal damping c [N s/m] (default 20).
    pub damping: f64,
    /// Coulomb friction coefficient mu (default 0.3).
    pub friction: f64,
    /// Sliding speed v_eps of the regularised friction [m/s] (default 1 mm/s): below it
    /// friction acts as a viscous damping mu f_n / v_eps, so it cannot hold a body still.
    pub slip_velocity: f64,
    /// Radius of the bars' capsules [m] (default 4 mm).
    pub bar_radius: f64,
    /// Radius of the end effector's circle [m] (default 1 cm; 0: no end-effector body).
    pub ee_radius: f64,
    /// The pulleys at the top-bar tips as circles of the robot's pulley radius (default true).
    pub pulleys: bool,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            stiffness: 2e4,
            damping: 20.0,
            friction: 0.3,
            slip_velocity: 1e-3,
            bar_radius: 0.004,
            ee_radius: 0.01,
            pulleys: true,
        }
    }
}

impl ContactParams {
    fn check(&self) -> Result<()> {
        let positive = [("contact.stiffness", self.stiffness), ("contact.slip_velocity", self.slip_velocity)];
        for (name, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::input(name, format!("must be finite and > 0, got {v}")));
            }
        }
        let non_negative = [
            ("contact.damping", self.damping),
            ("contact.friction", self.friction),
            ("contact.bar_radius", self.bar_radius),
            ("contact.ee_radius", self.ee_radius),
        ];
        for (name, v) in non_negative {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::input(name, format!("must be finite and >= 0, got {v}")));
            }
        }
        if self.bar_radius == 0.0 {
            return Err(Error::input("contact.bar_radius", "must be > 0: a bar of radius 0 has no thickness to resolve its contacts"));
        }
        Ok(())
    }
}

/// The robot's bodies, the obstacles and the contact law: what a plant or the
/// statics needs to find and apply contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactModel {
    n: usize,
    obstacles: Vec<Obstacle>,
    bodies: Vec<Body>,
    params: ContactParams,
}

/// One contact (or near contact): a body's point closest to an obstacle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactPoint {
    /// Index of the body in [`ContactModel::bodies`].
    pub body: usize,
    /// Index of the obstacle.
    pub obstacle: usize,
    /// Which end of the body for a half-plane (0 or 1), else 0.
    pub feature: usize,
    /// Gap [m]: distance less both radii, negative when penetrating.
    pub gap: f64,
    /// Unit normal from the obstacle to the body.
    pub normal: V2,
    /// The contact point on the body's surface (world) [m].
    pub point: V2,
    /// Normal and tangential velocity of that point [m/s] (n.v, t.v, t = S n).
    pub normal_velocity: f64,
    /// Tangential velocity t.v [m/s].
    pub tangential_velocity: f64,
    /// Normal force f_n >= 0 on the body [N].
    pub normal_force: f64,
    /// Tangential force f_t along t on the body [N].
    pub tangential_force: f64,
}

impl ContactPoint {
    /// The force on the body [f_x, f_y] [N].
    pub fn force(&self) -> V2 {
        let t = perp(self.normal);
        [
            self.normal_force * self.normal[0] + self.tangential_force * t[0],
            self.normal_force * self.normal[1] + self.tangential_force * t[1],
        ]
    }
}

/// The contacts of one evaluation and their Jacobians, buffers reused without allocating.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactSet {
    /// The contacts with a gap below the margin asked for.
    pub points: Vec<ContactPoint>,
    /// Per contact, the Jacobian of its point on the body's surface, 2 x n row-major
    /// (row x then row y).
    pub jacobians: Vec<f64>,
    /// Per contact, the normal Jacobian n^T J_c (1 x n): the gap's gradient.
    pub normal_jacobians: Vec<f64>,
    /// Per contact, the pivot it is at (a bar's end or a pulley's centre), else None.
    pivots: Vec<Option<MaterialPoint>>,
    n: usize,
}

impl ContactSet {
    /// Copies `other` into this set, allocating nothing when this one was made by
    /// the same model's [`ContactModel::create_set`].
    pub fn copy_from(&mut self, other: &ContactSet) {
        self.points.clone_from(&other.points);
        self.jacobians.clone_from(&other.jacobians);
        self.normal_jacobians.clone_from(&other.normal_jacobians);
        self.pivots.clone_from(&other.pivots);
        self.n = other.n;
    }

    /// Sets this set to the contacts `indices` of `other`, in that order (allocating nothing
    /// when this one was made by the same model's [`ContactModel::create_set`]).
    pub fn select_from(&mut self, other: &ContactSet, indices: &[usize]) {
        let n = other.n;
        self.n = n;
        self.points.clear();
        self.jacobians.clear();
        self.normal_jacobians.clear();
        self.pivots.clear();
        for &i in indices {
            self.points.push(other.points[i]);
            self.jacobians.extend_from_slice(&other.jacobians[2 * i * n..2 * (i + 1) * n]);
            self.normal_jacobians.extend_from_slice(other.normal_jacobian(i));
            self.pivots.push(other.pivots[i]);
        }
    }

    /// Number of contacts in the set.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the set holds no contact.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The normal Jacobian of contact `i` (the gradient of its gap in alpha).
    pub fn normal_jacobian(&self, i: usize) -> &[f64] {
        &self.normal_jacobians[i * self.n..(i + 1) * self.n]
    }
    /// The surface point Jacobian of contact `i`, rows x and y.
    pub fn jacobian(&self, i: usize) -> (&[f64], &[f64]) {
        let j = &self.jacobians[2 * i * self.n..2 * (i + 1) * self.n];
        j.split_at(self.n)
    }
    /// Total force [f_x, f_y] of the contacts on the bodies listed in `bodies` (indices into
    /// [`ContactModel::bodies`]): what a force sensor on those bodies measures.
    pub fn force_on_bodies(&self, bodies: &[usize]) -> V2 {
        let mut f = [0.0; 2];
        for c in self.points.iter().filter(|c| bodies.contains(&c.body)) {
            let fc = c.force();
            f = [f[0] + fc[0], f[1] + fc[1]];
        }
        f
    }
    /// Total force [f_x, f_y] of obstacle `obstacle` on the robot (all its contacts).
    pub fn force_of_obstacle(&self, obstacle: usize) -> V2 {
        let mut f = [0.0; 2];
        for c in self.points.iter().filter(|c| c.obstacle == obstacle) {
            let fc = c.force();
            f = [f[0] + fc[0], f[1] + fc[1]];
        }
        f
    }
    /// Total force of every contact on each obstacle's bodies, [f_x, f_y] per obstacle
    /// (the force the robot feels from it) into `out` (2 per obstacle).
    pub fn forces_per_obstacle(&self, out: &mut [f64]) {
        out.fill(0.0);
        for c in &self.points {
            let f = c.force();
            if 2 * c.obstacle + 1 < out.len() {
                out[2 * c.obstacle] += f[0];
                out[2 * c.obstacle + 1] += f[1];
            }
        }
    }
}

impl ContactModel {
    /// The contact model of `robot` with `obstacles` and the law `params`.
    pub fn new(robot: &Robot, obstacles: Vec<Obstacle>, params: ContactParams) -> Result<Self> {
        params.check()?;
        let bodies = robot_bodies(robot, params.bar_radius, params.pulleys, params.ee_radius);
        Ok(ContactModel { n: robot.n_joints(), obstacles, bodies, params })
    }

    /// The contact model of the robot's own `[[obstacles]]` with `params`.
    pub fn from_robot(robot: &Robot, params: ContactParams) -> Result<Self> {
        Self::new(robot, compile_obstacles(&robot.spec().obstacles)?, params)
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }
    /// The robot's bodies.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// The contact law's parameters.
    pub fn params(&self) -> &ContactParams {
        &self.params
    }
    /// Number of joints of the robot the model is for.
    pub fn n_joints(&self) -> usize {
        self.n
    }

    /// Buffers sized for every contact this model can have.
    pub fn create_set(&self) -> ContactSet {
        let most = self.bodies.len() * self.obstacles.len() * 2;
        ContactSet {
            points: Vec::with_capacity(most),
            jacobians: Vec::with_capacity(most * 2 * self.n),
            normal_jacobians: Vec::with_capacity(most * self.n),
            pivots: Vec::with_capacity(most),
            n: self.n,
        }
    }

    /// The smallest thickness a body could cross in one step unseen: the bar
    /// (or body) radius plus the thinnest obstacle's half width [m].
    pub fn thinnest(&self) -> f64 {
        let body = self.bodies.iter().map(|b| b.radius).fold(f64::INFINITY, f64::min);
        let obstacle = self.obstacles.iter().map(|o| 0.5 * o.thickness()).fold(f64::INFINITY, f64::min);
        body + obstacle
    }

    /// An upper bound of the speed of every body point [m/s] at the evaluated
    /// `data` with rates `alpha_dot` (a bar's points move at most as fast as its
    /// ends, a circle's at its centre's speed plus |omega| r).
    pub fn max_point_speed(&self, data: &Data, alpha_dot: &[f64]) -> f64 {
        let mut most: f64 = 0.0;
        for body in &self.bodies {
            let ends = body.ends(data);
            let mut v = [[0.0; 2]; 2];
            let mut omega = 0.0;
            for (j, &r) in alpha_dot.iter().enumerate().take(self.n) {
                let (c0, w) = body.columns(data, ends, 0.0, j);
                let (c1, _) = body.columns(data, ends, 1.0, j);
                v[0] = [v[0][0] + c0[0] * r, v[0][1] + c0[1] * r];
                v[1] = [v[1][0] + c1[0] * r, v[1][1] + c1[1] * r];
                omega += w * r;
            }
            let speed = geometry::norm(v[0]).max(geometry::norm(v[1])) + omega.abs() * body.radius;
            most = most.max(speed);
        }
        most
    }

    /// Finds the contacts with a gap below `margin` at the evaluated `data`
    /// (frames and twists at alpha) moving at `alpha_dot`, with their Jacobians
    /// and the forces of the contact law. Allocates nothing once `set` has been
    /// made by [`ContactModel::create_set`].
    pub fn contacts_into(&self, data: &Data, alpha_dot: &[f64], margin: f64, set: &mut ContactSet) -> Result<()> {
        let n = self.n;
        if data.n_joints() != n || alpha_dot.len() != n {
            return Err(Error::input("contacts", format!("the contact model is for {n} joints, got {}", data.n_joints())));
        }
        set.points.clear();
        set.jacobians.clear();
        set.normal_jacobians.clear();
        set.pivots.clear();
        set.n = n;
        for (bi, body) in self.bodies.iter().enumerate() {
            let ends = body.ends(data);
            for (oi, obstacle) in self.obstacles.iter().enumerate() {
                match obstacle.core {
                    Core::HalfPlane { point, normal } => {
                        // both ends of a bar: a line contact held at its ends (module doc of docs/contact.rst)
                        let features = if body.is_circle() { 1 } else { 2 };
                        for feature in 0..features {
                            let p = if feature == 0 { ends.0 } else { ends.1 };
                            let gap = half_plane_distance(point, normal, p) - body.radius;
                            let prox = Proximity { distance: gap + body.radius, normal, s: feature as f64 };
                            self.push(set, data, alpha_dot, bi, oi, feature, ends, prox, 0.0, margin);
                        }
                    }
                    Core::Rounded { core, radius } => {
                        let prox = core.proximity(ends.0, ends.1);
                        self.push(set, data, alpha_dot, bi, oi, 0, ends, prox, radius, margin);
                    }
                }
            }
        }
        if set.points.iter().any(|c| !(c.gap.is_finite() && c.normal_force.is_finite() && c.tangential_force.is_finite())) {
            return Err(Error::numerical("contact forces", "non-finite gap or force"));
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn push(
        &self,
        set: &mut ContactSet,
        data: &Data,
        alpha_dot: &[f64],
        bi: usize,
        oi: usize,
        feature: usize,
        ends: (V2, V2),
        prox: Proximity,
        obstacle_radius: f64,
        margin: f64,
    ) {
        let body = &self.bodies[bi];
        let gap = prox.distance - body.radius - obstacle_radius;
        if gap >= margin {
            return;
        }
        // a pivot is the end of up to three bars and the centre of a pulley: one physical
        // point, so one contact per pivot and obstacle, the deepest body's (module doc)
        let pivot = body.pivot_at(prox.s);
        let held = pivot.and_then(|p| set.points.iter().zip(&set.pivots).position(|(c, q)| c.obstacle == oi && *q == Some(p)));
        let slot = match (held, pivot) {
            (Some(i), Some(p)) => {
                // the deeper body takes the contact; at the same depth the link's own (its top bar)
                let other = set.points[i];
                let link_own = body.is_fixed_in(p.frame) && !self.bodies[other.body].is_fixed_in(p.frame);
                if !(gap < other.gap || (gap == other.gap && link_own)) {
                    return;
                }
                i
            }
            _ => {
                set.points.push(ContactPoint::default());
                set.pivots.push(pivot);
                set.jacobians.resize(set.jacobians.len() + 2 * self.n, 0.0);
                set.normal_jacobians.resize(set.normal_jacobians.len() + self.n, 0.0);
                set.points.len() - 1
            }
        };
        let n = prox.normal;
        let t = perp(n);
        let core = geometry::add(ends.0, scale(prox.s, sub(ends.1, ends.0)));
        let point = sub(core, scale(body.radius, n));
        // surface point c = core - r n: J_c = J_core - r (S n) J_theta (rigid body, omega x (c - core))
        let arm = scale(-body.radius, t);
        let (mut v_n, mut v_t) = (0.0, 0.0);
        let (jacobian, normal_jacobian) =
            (&mut set.jacobians[2 * slot * self.n..2 * (slot + 1) * self.n], &mut set.normal_jacobians[slot * self.n..(slot + 1) * self.n]);
        for j in 0..self.n {
            let (col, omega) = body.columns(data, ends, prox.s, j);
            let c = [col[0] + omega * arm[0], col[1] + omega * arm[1]];
            jacobian[j] = c[0];
            jacobian[self.n + j] = c[1];
            normal_jacobian[j] = dot(n, c);
            v_n += dot(n, c) * alpha_dot[j];
            v_t += dot(t, c) * alpha_dot[j];
        }
        let (f_n, f_t) = self.law(gap, v_n, v_t);
        set.points[slot] = ContactPoint {
            body: bi,
            obstacle: oi,
            feature,
            gap,
            normal: n,
            point,
            normal_velocity: v_n,
            tangential_velocity: v_t,
            normal_force: f_n,
            tangential_force: f_t,
        };
    }

    /// The contact law (module doc): normal and tangential force at gap `gap`
    /// with the contact point's normal and tangential velocities.
    #[inline]
    pub fn law(&self, gap: f64, v_n: f64, v_t: f64) -> (f64, f64) {
        if gap >= 0.0 {
            return (0.0, 0.0);
        }
        let p = &self.params;
        let f_n = (p.stiffness * (-gap) - p.damping * v_n).max(0.0);
        (f_n, -p.friction * f_n * (v_t / p.slip_velocity).tanh())
    }

    /// Adds the joint torques of the contacts' forces, sum J_c^T f, to `out` (n values).
    pub fn add_torques(set: &ContactSet, out: &mut [f64]) {
        let n = set.n;
        for (i, c) in set.points.iter().enumerate() {
            if c.normal_force == 0.0 && c.tangential_force == 0.0 {
                continue;
            }
            let f = c.force();
            let (jx, jy) = set.jacobian(i);
            for k in 0..n.min(out.len()) {
                out[k] += jx[k] * f[0] + jy[k] * f[1];
            }
        }
    }

    /// The power the contacts dissipate [W]: their forces' power less the springs'
    /// (conservative) part, sum (f_n - k (-g)) v_n + f_t v_t over g < 0. Never positive: the
    /// normal force is k (-g) - c v_n (power -c v_n^2) or 0 when the damper would pull (then
    /// v_n > 0 and -k (-g) v_n < 0), and friction opposes sliding (f_t v_t <= 0).
    pub fn dissipated_power(&self, set: &ContactSet) -> f64 {
        let k = self.params.stiffness;
        set.points
            .iter()
            .filter(|c| c.gap < 0.0)
            .map(|c| (c.normal_force - k * (-c.gap)) * c.normal_velocity + c.tangential_force * c.tangential_velocity)
            .sum()
    }

    /// The elastic energy stored in the contacts' normal springs, sum k g^2 / 2 over g < 0 [J].
    pub fn potential(&self, set: &ContactSet) -> f64 {
        set.points.iter().filter(|c| c.gap < 0.0).map(|c| 0.5 * self.params.stiffness * c.gap * c.gap).sum()
    }
}

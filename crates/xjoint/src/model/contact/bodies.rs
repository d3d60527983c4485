//! The robot's bodies as 2D shapes for contact: every body is a capsule
//! whose core segment joins two material points (a point when both are the
//! same: a circle).
//!
//! Joint k (0-based) has the tips A_k, B_k of its base bar (fixed in frame k
//! at (-b/2, 0) and (b/2, 0)) and C_k, D_k of its top bar (fixed in frame
//! k + 1 at the same local points; frame k + 1 is the top bar's, the
//! kinematics' `frame_origin`). Its bodies are the crossed diagonal bars A-D
//! and B-C and the top bar C-D (capsules of the bar radius), the pulleys at C
//! and D (circles of the robot's pulley radius), and the end effector is a
//! circle at the offset point h_o of the last frame. The fixed base bar is no
//! body (it cannot move). Pulleys turn with their top bar here: a pulley free
//! to spin on its pivot would roll on an obstacle instead, which changes the
//! friction only (the normal force is the same).
//!
//! A point p fixed in frame m has the Jacobian column V_j + S p for j < m and
//! 0 beyond (`Data::twists`, S the +90 degree rotation); a point of a bar at
//! P0 + s (P1 - P0) has (1 - s) J_P0 + s J_P1 (a rigid body's velocities are
//! affine in the point), and the bar's angular rate is (d x (v1 - v0)) / |d|^2.

use crate::model::contact::geometry::{add, cross, perp, scale, sub, V2};
use crate::model::data::Data;
use crate::model::robot::Robot;

/// What a body is, for labels and messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// The diagonal bar of joint k from A_k (base bar, left) to D_k (top bar, right).
    DiagonalAd(usize),
    /// The diagonal bar of joint k from B_k (base bar, right) to C_k (top bar, left).
    DiagonalBc(usize),
    /// The top bar C_k-D_k of joint k.
    TopBar(usize),
    /// The pulley at tip C_k (left end of the top bar of joint k).
    PulleyC(usize),
    /// The pulley at tip D_k (right end of the top bar of joint k).
    PulleyD(usize),
    /// The end effector.
    EndEffector,
}

impl BodyKind {
    /// A short label, joints counted from 1: "joint 2 top bar", "end effector".
    pub fn label(&self) -> String {
        match *self {
            BodyKind::DiagonalAd(k) => format!("joint {} diagonal A-D", k + 1),
            BodyKind::DiagonalBc(k) => format!("joint {} diagonal B-C", k + 1),
            BodyKind::TopBar(k) => format!("joint {} top bar", k + 1),
            BodyKind::PulleyC(k) => format!("joint {} pulley C", k + 1),
            BodyKind::PulleyD(k) => format!("joint {} pulley D", k + 1),
            BodyKind::EndEffector => "end effector".to_string(),
        }
    }

    /// The joint the body belongs to (0-based; the end effector: the last joint).
    pub fn joint(&self, n: usize) -> usize {
        match *self {
            BodyKind::DiagonalAd(k) | BodyKind::DiagonalBc(k) | BodyKind::TopBar(k) | BodyKind::PulleyC(k) | BodyKind::PulleyD(k) => k,
            BodyKind::EndEffector => n - 1,
        }
    }
}

/// A point fixed in frame `frame` at `local` (frame coordinates) [m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialPoint {
    /// Frame index: 0 the base, k + 1 the top bar of joint k.
    pub frame: usize,
    /// Coordinates in that frame [m].
    pub local: V2,
}

impl MaterialPoint {
    /// World position from an evaluated `Data`.
    #[inline]
    pub fn position(&self, data: &Data) -> V2 {
        let (c, s) = data.frame_trig[self.frame];
        let o = data.frame_origin[self.frame];
        [o[0] + c * self.local[0] - s * self.local[1], o[1] + s * self.local[0] + c * self.local[1]]
    }

    /// Column j of the point's Jacobian at world position p.
    #[inline]
    pub fn column(&self, data: &Data, p: V2, j: usize) -> V2 {
        if j < self.frame {
            add(data.twists[j], perp(p))
        } else {
            [0.0, 0.0]
        }
    }
}

/// One body: a capsule from `p0` to `p1` of `radius`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// What it is.
    pub kind: BodyKind,
    /// First end of the core segment.
    pub p0: MaterialPoint,
    /// Second end (the same point for a circle).
    pub p1: MaterialPoint,
    /// Radius [m].
    pub radius: f64,
}

impl Body {
    /// True when the core is a point (a circle).
    pub fn is_circle(&self) -> bool {
        self.p0 == self.p1
    }

    /// The pivot at the core parameter `s` (a circle's centre, a bar's end at s = 0 or 1),
    /// None inside a bar. Bars meeting at a pivot share its material point (C_k is A_(k+1)).
    pub fn pivot_at(&self, s: f64) -> Option<MaterialPoint> {
        if self.is_circle() || s == 0.0 {
            Some(self.p0)
        } else if s == 1.0 {
            Some(self.p1)
        } else {
            None
        }
    }

    /// True when both ends are fixed in frame `frame` (the top bar of joint frame - 1, its pulleys).
    pub fn is_fixed_in(&self, frame: usize) -> bool {
        self.p0.frame == frame && self.p1.frame == frame
    }

    /// The core's ends in the world from an evaluated `Data`.
    pub fn ends(&self, data: &Data) -> (V2, V2) {
        (self.p0.position(data), self.p1.position(data))
    }

    /// Column j of the Jacobians of the core point at s and of the body's angle
    /// (the ends at `ends`).
    #[inline]
    pub fn columns(&self, data: &Data, ends: (V2, V2), s: f64, j: usize) -> (V2, f64) {
        let c0 = self.p0.column(data, ends.0, j);
        if self.is_circle() {
            // a circle turns with its frame
            return (c0, if j < self.p0.frame { 1.0 } else { 0.0 });
        }
        let c1 = self.p1.column(data, ends.1, j);
        let d = sub(ends.1, ends.0);
        let omega = cross(d, sub(c1, c0)) / (d[0] * d[0] + d[1] * d[1]);
        (add(scale(1.0 - s, c0), scale(s, c1)), omega)
    }
}

/// The bodies of `robot`: per joint its two diagonal bars and top bar (radius
/// `bar_radius`), its two top pulleys when `pulleys` and the pulley radius is > 0,
/// and the end effector when `ee_radius` > 0.
pub fn robot_bodies(robot: &Robot, bar_radius: f64, pulleys: bool, ee_radius: f64) -> Vec<Body> {
    let half = 0.5 * robot.short_length();
    let mut out = Vec::new();
    for k in 0..robot.n_joints() {
        let a = MaterialPoint { frame: k, local: [-half, 0.0] };
        let b = MaterialPoint { frame: k, local: [half, 0.0] };
        let c = MaterialPoint { frame: k + 1, local: [-half, 0.0] };
        let d = MaterialPoint { frame: k + 1, local: [half, 0.0] };
        out.push(Body { kind: BodyKind::DiagonalAd(k), p0: a, p1: d, radius: bar_radius });
        out.push(Body { kind: BodyKind::DiagonalBc(k), p0: b, p1: c, radius: bar_radius });
        out.push(Body { kind: BodyKind::TopBar(k), p0: c, p1: d, radius: bar_radius });
        if pulleys && robot.pulley_radius() > 0.0 {
            out.push(Body { kind: BodyKind::PulleyC(k), p0: c, p1: c, radius: robot.pulley_radius() });
            out.push(Body { kind: BodyKind::PulleyD(k), p0: d, p1: d, radius: robot.pulley_radius() });
        }
    }
    if ee_radius > 0.0 {
        let e = MaterialPoint { frame: robot.n_joints(), local: [0.0, robot.ee_offset()] };
        out.push(Body { kind: BodyKind::EndEffector, p0: e, p1: e, radius: ee_radius });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The material points sit where the kinematics draws the tips, the
    /// diagonal bars have length L, and every Jacobian column (points and
    /// angles) matches central finite differences.
    #[test]
    fn body_points_and_jacobians_match_the_kinematics_and_finite_differences() {
        let mut worst: f64 = 0.0;
        for name in ["3j3c-prototype", "2j2c", "6j4c"] {
            let robot = crate::model::presets::load(name).unwrap();
            let n = robot.n_joints();
            let bodies = robot_bodies(&robot, 0.004, true, 0.01);
            let alpha: Vec<f64> = (0..n).map(|i| 0.4 * ((i as f64) * 1.7 + 0.3).sin()).collect();
            let mut data = robot.create_data();
            robot.evaluate(&mut data, &alpha, &vec![0.0; n]).unwrap();
            let tips = robot.joint_points(&alpha).unwrap();
            for body in &bodies {
                let (p0, p1) = body.ends(&data);
                match body.kind {
                    BodyKind::DiagonalAd(k) => {
                        for (p, q) in [(p0, tips[k].a), (p1, tips[k].d)] {
                            assert!((p[0] - q[0]).abs() + (p[1] - q[1]).abs() < 1e-12, "{name}: {:?}", body.kind);
                        }
                        let l = crate::model::contact::geometry::norm(sub(p1, p0));
                        assert!((l - robot.diagonal_length()).abs() < 1e-12, "{name}: diagonal length {l}");
                    }
                    BodyKind::DiagonalBc(k) => {
                        for (p, q) in [(p0, tips[k].b), (p1, tips[k].c)] {
                            assert!((p[0] - q[0]).abs() + (p[1] - q[1]).abs() < 1e-12, "{name}: {:?}", body.kind);
                        }
                    }
                    BodyKind::EndEffector => {
                        assert!((p0[0] - data.ee[0]).abs() + (p0[1] - data.ee[1]).abs() < 1e-12);
                    }
                    _ => {}
                }
                for s in [0.0, 0.3, 1.0] {
                    let point_at = |a: &[f64]| {
                        let mut d = robot.create_data();
                        robot.evaluate(&mut d, a, &vec![0.0; n]).unwrap();
                        let (q0, q1) = body.ends(&d);
                        let angle = if body.is_circle() { d.frame_angle(body.p0.frame) } else { (q1[1] - q0[1]).atan2(q1[0] - q0[0]) };
                        (add(scale(1.0 - s, q0), scale(s, q1)), angle)
                    };
                    for j in 0..n {
                        let h = 1e-6;
                        let (mut up, mut down) = (alpha.clone(), alpha.clone());
                        up[j] += h;
                        down[j] -= h;
                        let ((pu, au), (pd, ad)) = (point_at(&up), point_at(&down));
                        let fd = scale(0.5 / h, sub(pu, pd));
                        let fd_angle = (au - ad) / (2.0 * h);
                        let (col, omega) = body.columns(&data, (p0, p1), s, j);
                        let err = (col[0] - fd[0]).abs().max((col[1] - fd[1]).abs()).max((omega - fd_angle).abs());
                        assert!(err < 1e-8, "{name} {:?} s={s} column {j}: {col:?} {omega} vs {fd:?} {fd_angle}", body.kind);
                        worst = worst.max(err);
                    }
                }
            }
        }
        eprintln!("body Jacobians: worst gap to central differences {worst:.2e}");
    }
}

//! Cable routing through the X-joints and the variable cable lengths with
//! pulleys (seed 003 §3.1), the transmission matrix Z (seed 003 Eq. 22) and
//! the motor angles of inextensible cables (seed 003 Eq. 20).
//!
//! A cable's variable length is a sum of one term per joint it crosses, each a
//! function of that joint's angle only, so Z[i, j] = -d l_j / d alpha_i is the
//! derivative of one term.

use num_dual::{Dual2_64, DualNum};

use crate::error::{Error, Result};
use crate::model::joint::{JointGeometry, D2};
use crate::model::robot::{Cable, Robot};
use crate::model::spec::CableSpec;

/// Side of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The left side (tips A and C, the left spring).
    Left,
    /// The right side (tips B and D, the right spring).
    Right,
}

/// How a cable crosses one joint (seed 003 Fig. 3 and Eqs. 3-6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// The cable does not reach this joint.
    None,
    /// Along the left side, attached to the left tip of the top bar: case (a), Eq. 3.
    EndLeft,
    /// Along the right side, attached to the right tip of the top bar: case (b), Eq. 4.
    EndRight,
    /// Along the left side, over the pulleys of both bars: case (c), Eq. 5.
    PassLeft,
    /// Mirror image of case (c) on the right side: l_r + r alpha.
    PassRight,
    /// Strut-routed along a diagonal bar, as for the right-side cables of
    /// seed 003: case (d), Eq. 6, r (2 psi - alpha).
    DiagonalRight,
    /// Mirror image of case (d) for left-side cables: r (alpha - 2 phi).
    DiagonalLeft,
    /// A tendon around the axis, straight from a guide on the base bar to a guide on the top
    /// bar at the in-plane coordinate u [m] of the joint's plane: h + 2 u sin(alpha / 2)
    /// (docs/spatial.rst; u = -b/2 and b/2 give the sides l_l and l_r, seed 003 Eqs. 1-2).
    Around(f64),
}

impl Segment {
    /// The word used in robot descriptions and tables.
    pub fn word(self) -> &'static str {
        match self {
            Segment::None => "none",
            Segment::EndLeft | Segment::PassLeft => "left",
            Segment::EndRight | Segment::PassRight => "right",
            Segment::DiagonalRight => "diagonal-right",
            Segment::DiagonalLeft => "diagonal-left",
            Segment::Around(_) => "around",
        }
    }

    /// The case letter of seed 003 Fig. 3 ("a'" etc. for mirror images).
    pub fn case(self) -> &'static str {
        match self {
            Segment::None => "-",
            Segment::EndLeft => "a",
            Segment::EndRight => "b",
            Segment::PassLeft => "c",
            Segment::PassRight => "c'",
            Segment::DiagonalRight => "d",
            Segment::DiagonalLeft => "d'",
            Segment::Around(_) => "around",
        }
    }
}

const ROUTE_WORDS: &str = "\"none\", \"left\", \"right\", \"diagonal\", \"diagonal-left\", \"diagonal-right\", \"around\"";

enum Word {
    None,
    Left,
    Right,
    Diagonal,
    DiagonalLeft,
    DiagonalRight,
    Around,
}

/// Compiles the route words of one cable into segments, with validation. `planes` are the
/// joints' plane angles phi_i [rad] (zeros for a planar robot): a tendon around the axis at
/// angle theta and radius r crosses joint i at the in-plane coordinate r cos(theta - phi_i).
pub(crate) fn compile_route(field: &str, spec: &CableSpec, n_joints: usize, planes: &[f64], short_length: f64) -> Result<Cable> {
    if spec.route.len() != n_joints {
        return Err(Error::invalid(
            format!("{field}.route"),
            format!("expected one word per joint ({n_joints}), got {}", spec.route.len()),
        ));
    }
    let mut words = Vec::with_capacity(n_joints);
    for (i, w) in spec.route.iter().enumerate() {
        let word = match w.trim().to_ascii_lowercase().as_str() {
            "none" | "-" => Word::None,
            "left" => Word::Left,
            "right" => Word::Right,
            "diagonal" => Word::Diagonal,
            "diagonal-left" => Word::DiagonalLeft,
            "diagonal-right" => Word::DiagonalRight,
            "around" => Word::Around,
            _ => {
                return Err(Error::invalid(format!("{field}.route[{i}]"), format!("unknown routing word '{w}'; use one of {ROUTE_WORDS}")))
            }
        };
        words.push(word);
    }
    let last = words
        .iter()
        .rposition(|w| !matches!(w, Word::None))
        .ok_or_else(|| Error::invalid(format!("{field}.route"), "the cable crosses no joint"))?;
    let attach = match spec.attach_joint {
        Some(0) => {
            return Err(Error::invalid(format!("{field}.attach_joint"), "joints are numbered from 1"));
        }
        Some(j) if j > n_joints => {
            return Err(Error::invalid(format!("{field}.attach_joint"), format!("the robot has {n_joints} joints, got {j}")));
        }
        Some(j) if j - 1 < last => {
            return Err(Error::invalid(
                format!("{field}.route[{last}]"),
                format!("the cable continues past its attachment joint {j} (route goes up to joint {})", last + 1),
            ));
        }
        Some(j) if j - 1 > last => {
            return Err(Error::invalid(
                format!("{field}.route[{}]", j - 1),
                format!("the cable is attached to joint {j} but its route stops at joint {}", last + 1),
            ));
        }
        _ => last,
    };
    let around = around_offsets(field, spec, &words, planes, short_length)?;
    let side = match words[attach] {
        Word::Left => Side::Left,
        Word::Right => Side::Right,
        // drawings only: the side of the joint's plane the guide is on
        Word::Around if around[attach] < 0.0 => Side::Left,
        Word::Around => Side::Right,
        _ => {
            return Err(Error::invalid(
                format!("{field}.route[{attach}]"),
                "a cable is attached to a tip of the top bar, so its last joint must be \"left\" or \"right\"",
            ))
        }
    };
    let mut segments = Vec::with_capacity(n_joints);
    for (i, w) in words.iter().enumerate() {
        let seg = match (w, i == attach) {
            (Word::None, _) => {
                if i < attach {
                    return Err(Error::invalid(
                        format!("{field}.route[{i}]"),
                        format!("the cable must cross every joint below its attachment joint {}", attach + 1),
                    ));
                }
                Segment::None
            }
            (Word::Left, true) => Segment::EndLeft,
            (Word::Right, true) => Segment::EndRight,
            (Word::Left, false) => Segment::PassLeft,
            (Word::Right, false) => Segment::PassRight,
            (Word::Diagonal, _) => match side {
                Side::Left => Segment::DiagonalLeft,
                Side::Right => Segment::DiagonalRight,
            },
            (Word::DiagonalLeft, _) => Segment::DiagonalLeft,
            (Word::DiagonalRight, _) => Segment::DiagonalRight,
            (Word::Around, _) => Segment::Around(around[i]),
        };
        segments.push(seg);
    }
    Ok(Cable { name: spec.name.clone(), color: spec.color.clone().unwrap_or_else(|| spec.name.clone()), segments, attach, side })
}

/// The in-plane coordinate u_i of a tendon around the axis in each joint (0 where it does not
/// pass): r cos(theta - phi_i); checks that `around` and the "around" words come together.
fn around_offsets(field: &str, spec: &CableSpec, words: &[Word], planes: &[f64], short_length: f64) -> Result<Vec<f64>> {
    let uses_around = words.iter().any(|w| matches!(w, Word::Around));
    let Some(around) = &spec.around else {
        if uses_around {
            return Err(Error::invalid(format!("{field}.around"), "the route says \"around\": give around = { angle_deg, radius }"));
        }
        return Ok(vec![0.0; words.len()]);
    };
    if let Some(i) = words.iter().position(|w| !matches!(w, Word::Around | Word::None)) {
        return Err(Error::invalid(
            format!("{field}.route[{i}]"),
            "a tendon placed around the axis runs on its guides: its route words are \"around\" (then \"none\" above its attachment)",
        ));
    }
    if !uses_around {
        return Err(Error::invalid(format!("{field}.route"), "the cable has an `around` table but no route word is \"around\""));
    }
    if !around.angle_deg.is_finite() {
        return Err(Error::invalid(format!("{field}.around.angle_deg"), format!("must be a finite angle, got {}", around.angle_deg)));
    }
    let r = around.radius;
    if !(r.is_finite() && r > 0.0 && r <= short_length / 2.0) {
        return Err(Error::invalid(
            format!("{field}.around.radius"),
            format!("the guides are on the bars: must be in (0, b/2 = {}] m, got {r}", short_length / 2.0),
        ));
    }
    let theta = around.angle_deg.to_radians();
    Ok(planes.iter().zip(words).map(|(phi, w)| if matches!(w, Word::Around) { r * (theta - phi).cos() } else { 0.0 }).collect())
}

/// What a segment length depends on: side lengths, diagonal-bar angles, and for tendons around
/// the axis the centre distance h and sin(alpha / 2).
pub(crate) struct SegmentInputs<D> {
    pub(crate) l_left: D,
    pub(crate) l_right: D,
    pub(crate) phi: D,
    pub(crate) psi: D,
    pub(crate) h: D,
    pub(crate) sin_half: D,
}

/// Seed 003 Eqs. 3-4: a side of length `side` ending on a pulley of radius r:
/// sqrt(l^2 - r^2) - r atan(sqrt(l^2 - r^2) / r).
fn wrapped_side<D: DualNum<Primitive = f64> + Copy>(side: D, r: f64) -> D {
    if r == 0.0 {
        return side;
    }
    let t = (side * side - r * r).sqrt();
    t - (t / r).atan() * r
}

/// Variable length of one cable segment (seed 003 Eqs. 3-6 and mirrors),
/// generic over the scalar so that dual numbers give exact derivatives.
pub(crate) fn segment_length_generic<D: DualNum<Primitive = f64> + Copy>(seg: Segment, s: &SegmentInputs<D>, alpha: D, r: f64) -> D {
    match seg {
        Segment::None => D::from(0.0),
        // Eq. 3: sqrt(l_l^2 - r^2) + r(-atan(sqrt(l_l^2 - r^2)/r) - alpha/2)
        Segment::EndLeft => wrapped_side(s.l_left, r) - alpha * (0.5 * r),
        // Eq. 4: sqrt(l_r^2 - r^2) + r(alpha/2 - atan(sqrt(l_r^2 - r^2)/r))
        Segment::EndRight => wrapped_side(s.l_right, r) + alpha * (0.5 * r),
        // Eq. 5: l_l - r alpha
        Segment::PassLeft => s.l_left - alpha * r,
        Segment::PassRight => s.l_right + alpha * r,
        // Eq. 6: r (2 psi - alpha)
        Segment::DiagonalRight => (s.psi * 2.0 - alpha) * r,
        Segment::DiagonalLeft => (alpha - s.phi * 2.0) * r,
        Segment::Around(u) => s.h + s.sin_half * (2.0 * u),
    }
}

fn dual(x: D2) -> Dual2_64 {
    Dual2_64::new(x.v, x.d1, x.d2)
}

/// Variable length of one cable segment with its first and second
/// derivative with respect to the joint angle, in closed form (this runs in
/// every controller step; `segment_length_generic` gives the same through
/// dual numbers and the tests compare both).
pub fn segment_length(seg: Segment, g: &JointGeometry, alpha: f64, r: f64) -> D2 {
    segment_length_parts(seg, g, alpha, r, true)
}

/// As [`segment_length`]; without `value` the value is left NaN (its atan
/// skipped) and only the two derivatives are computed.
#[inline(always)]
pub(crate) fn segment_length_parts(seg: Segment, g: &JointGeometry, alpha: f64, r: f64, value: bool) -> D2 {
    let lin = |f: D2, slope: f64| D2 { v: f.v + slope * alpha, d1: f.d1 + slope, d2: f.d2 };
    // Eqs. 3-4: t - r atan(t / r) with t = sqrt(l^2 - r^2); d/dalpha = l' t / l,
    // d2/dalpha2 = l'' t / l + l'^2 r^2 / (t l^2)
    let wrapped = |l: D2| -> D2 {
        if r == 0.0 {
            return l;
        }
        let t = (l.v * l.v - r * r).sqrt();
        D2 {
            v: if value { t - r * (t / r).atan() } else { f64::NAN },
            d1: l.d1 * t / l.v,
            d2: l.d2 * t / l.v + l.d1 * l.d1 * r * r / (t * l.v * l.v),
        }
    };
    match seg {
        Segment::None => D2::default(),
        Segment::EndLeft => lin(wrapped(g.l_left), -0.5 * r),
        Segment::EndRight => lin(wrapped(g.l_right), 0.5 * r),
        Segment::PassLeft => lin(g.l_left, -r),
        Segment::PassRight => lin(g.l_right, r),
        Segment::DiagonalRight => D2 { v: r * (2.0 * g.psi.v - alpha), d1: r * (2.0 * g.psi.d1 - 1.0), d2: 2.0 * r * g.psi.d2 },
        Segment::DiagonalLeft => D2 { v: r * (alpha - 2.0 * g.phi.v), d1: r * (1.0 - 2.0 * g.phi.d1), d2: -2.0 * r * g.phi.d2 },
        // h + 2 u sin(alpha/2): (sin(alpha/2))' = cos(alpha/2) / 2, (sin(alpha/2))'' = -sin(alpha/2) / 4
        Segment::Around(u) => D2 { v: g.h.v + 2.0 * u * g.sin_half, d1: g.h.d1 + u * g.cos_half, d2: g.h.d2 - 0.5 * u * g.sin_half },
    }
}

/// The same through dual numbers (reference for the tests).
pub fn segment_length_dual(seg: Segment, g: &JointGeometry, alpha: f64, r: f64) -> D2 {
    if seg == Segment::None {
        return D2::default();
    }
    let a = Dual2_64::new(alpha, 1.0, 0.0);
    let inputs = SegmentInputs {
        l_left: dual(g.l_left),
        l_right: dual(g.l_right),
        phi: dual(g.phi),
        psi: dual(g.psi),
        h: dual(g.h),
        sin_half: (a * 0.5).sin(),
    };
    segment_length_generic(seg, &inputs, a, r).into()
}

impl Robot {
    #[inline]
    pub(crate) fn joint_geometry(&self, alpha: f64) -> JointGeometry {
        JointGeometry::new(alpha, self.diagonal_length, self.short_length)
    }

    /// Variable part of every cable length at `alpha` [m] (seed 003 Eqs. 8-19; with the taut
    /// contact model, the taut path of [`crate::model::pulleys`]).
    pub fn cable_lengths(&self, alpha: &[f64]) -> Result<Vec<f64>> {
        self.check_alpha(alpha)?;
        if self.pulley_contact == crate::model::PulleyContact::Taut {
            return (0..self.n_cables()).map(|j| self.taut_length(j, alpha)).collect();
        }
        let mut out = vec![0.0; self.n_cables()];
        for (i, &a) in alpha.iter().enumerate() {
            let g = self.joint_geometry(a);
            for (j, c) in self.cables.iter().enumerate() {
                out[j] += segment_length(c.segments[i], &g, a, self.pulley_radius).v;
            }
        }
        Ok(out)
    }

    /// Motor angles of inextensible cables, zero at alpha = 0 (seed 003 Eq. 20):
    /// theta = -(R / r_d) (l_c - l_c0).
    pub fn motor_angles(&self, alpha: &[f64]) -> Result<Vec<f64>> {
        let lengths = self.cable_lengths(alpha)?;
        let k = self.gear_ratio / self.drum_radius;
        Ok(lengths.iter().zip(&self.lengths_at_zero).map(|(l, l0)| -k * (l - l0)).collect())
    }

    /// Cable lengths at alpha = 0, the reference of the motor angles.
    pub fn lengths_at_zero(&self) -> &[f64] {
        &self.lengths_at_zero
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_segments_match_dual_numbers() {
        let segments = [
            Segment::EndLeft,
            Segment::EndRight,
            Segment::PassLeft,
            Segment::PassRight,
            Segment::DiagonalLeft,
            Segment::DiagonalRight,
            Segment::Around(0.013),
            Segment::Around(-0.02),
        ];
        for k in -8..=8 {
            let a = 0.19 * k as f64 + 0.007;
            let g = JointGeometry::new(a, 0.1, 0.05);
            for seg in segments {
                for r in [0.0, 0.0046, 0.007] {
                    let (x, y) = (segment_length(seg, &g, a, r), segment_length_dual(seg, &g, a, r));
                    assert!(
                        (x.v - y.v).abs() < 1e-15 && (x.d1 - y.d1).abs() < 1e-14 && (x.d2 - y.d2).abs() < 1e-13,
                        "{seg:?}: {x:?} vs {y:?}"
                    );
                }
            }
        }
    }

    /// A tendon around the axis at u = -b/2 or b/2 is the left or right side (r = 0).
    #[test]
    fn around_at_the_pivots_is_the_side() {
        for k in -8..=8 {
            let a = 0.19 * k as f64 + 0.007;
            let g = JointGeometry::new(a, 0.1, 0.05);
            let (left, right) = (segment_length(Segment::Around(-0.025), &g, a, 0.0), segment_length(Segment::Around(0.025), &g, a, 0.0));
            let (pl, pr) = (segment_length(Segment::PassLeft, &g, a, 0.0), segment_length(Segment::PassRight, &g, a, 0.0));
            for (x, y) in [(left, pl), (right, pr)] {
                assert!((x.v - y.v).abs() < 1e-15 && (x.d1 - y.d1).abs() < 1e-14 && (x.d2 - y.d2).abs() < 1e-13, "{x:?} vs {y:?}");
            }
        }
    }
}

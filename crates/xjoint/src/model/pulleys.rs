//! Pulley contact: which pulleys a taut cable touches, and the cable's length
//! when it leaves some of them.
//!
//! Seed 003 Eqs. 3-6 assume that a cable wraps every pulley on its route, for
//! both bending directions. Written as a path, that length is a sum of straight
//! tangent segments and of arcs r theta_k, where theta_k is the angle the cable
//! turns on pulley k; on a pulley on the inside of a bend theta_k < 0, an arc no
//! cable can have: a taut cable leaves that pulley and runs straight from the
//! previous contact to the next one. Seed 003 §2.2 says its routing was adjusted
//! so that its cables never lose contact; other robots need not be.
//!
//! The path of a cable (the same for both models):
//! - its pulleys are on the pivots it passes, from the base bar (level 0) up to
//!   the level below its attachment, one per joint; a cable passes a pulley on
//!   the outside of the robot (left pivots on their left, right pivots on their
//!   right), which is what makes Eqs. 3-6 the sum of the arcs below;
//! - it reaches the base pulley from a guide far below, along the base bar's
//!   normal (the papers' motors are below the base), and ends at the tip of the
//!   top bar it is attached to (Eqs. 3-4);
//! - along a side it passes from a pivot to the pivot above (cases a-c); along a
//!   diagonal bar (case d) from one side to the other, so that consecutive
//!   diagonal joints alternate between the two bars. Eq. 6's r (2 psi - alpha)
//!   and its mirror r (alpha - 2 phi) differ by a constant, 2 r (psi + phi - alpha)
//!   (the X-joint's symmetry), so the route word does not choose the bar: the
//!   side the cable is on does.
//!
//! Lengths: a segment between two circles of radius r on the same side of the
//! cable is parallel to their centres' line, of the same length; between circles
//! on opposite sides it is the inner tangent, sqrt(d^2 - 4 r^2); from a circle to
//! the end point sqrt(d^2 - r^2). With every pulley in contact this path is Eqs.
//! 3-6 up to a constant, exactly (the tests check it). In the taut model a
//! pulley whose wrap angle would be negative is dropped (the most negative first,
//! then the wraps are computed again), and every dropped pulley is checked to
//! lie clear of the path. The length is continuous with its first derivative
//! across a switch (the cable is tangent to the pulley there); the second
//! derivative jumps. The path chosen is the scan's (`taut_contacts`), a
//! function of the pose alone, continuous over random sweeps while every link is
//! within a quarter turn of the base. When the chain curls below its base several paths
//! pass the scan's test (the cable passing a curled link on either side) and the
//! scan's order picks one; where its choice flips the length jumps (README,
//! "Pulley contact": outside the model's validity).
//!
//! Everything is generic over the scalar, so that dual numbers give Z and its
//! derivative exactly on each side of a switch; the active set is chosen on
//! the real parts.

use num_dual::{Dual2_64, Dual64, DualNum};

use crate::error::{Error, Result};
use crate::model::cables::{Segment, Side};
use crate::model::joint::shape;
use crate::model::robot::{Cable, Robot};

/// Which pulleys a cable is taken to touch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PulleyContact {
    /// Every pulley on the route, for both bending directions (seed 003 Eqs. 3-6), the papers' model.
    #[default]
    Wrapped,
    /// Only the pulleys a taut cable touches: where a wrap angle would be negative the cable runs straight.
    Taut,
}

impl PulleyContact {
    /// The word of the file format: "wrapped" or "taut".
    pub fn word(self) -> &'static str {
        match self {
            PulleyContact::Wrapped => "wrapped",
            PulleyContact::Taut => "taut",
        }
    }

    pub(crate) fn from_word(field: &str, word: Option<&str>) -> Result<Self> {
        match word.map(|w| w.trim().to_ascii_lowercase()).as_deref() {
            None | Some("wrapped") => Ok(PulleyContact::Wrapped),
            Some("taut") => Ok(PulleyContact::Taut),
            Some(other) => Err(Error::invalid(field, format!("unknown pulley contact model '{other}'; use \"wrapped\" or \"taut\""))),
        }
    }
}

/// Where a cable runs: its pulleys from the base and the tip it ends on.
#[derive(Clone, Debug, PartialEq)]
pub struct CablePath {
    /// (level, side) of each pulley, from the base bar (level 0) up; level k is the top bar of joint k.
    pub pulleys: Vec<(usize, Side)>,
    /// (level, side) of the tip of the top bar the cable is attached to.
    pub end: (usize, Side),
}

/// The pivots a cable passes, from its attachment down (see the module text); an
/// error names the first joint where the route is not a continuous path.
pub(crate) fn cable_path(cable: &Cable) -> std::result::Result<CablePath, String> {
    let a = cable.attach;
    let mut side = cable.side; // side of the pivot at the top of the joint being walked
    let mut pulleys = Vec::with_capacity(a + 1);
    for i in (0..=a).rev() {
        let start = match cable.segments[i] {
            Segment::Around(_) => {
                return Err(format!(
                    "route[{i}] ('around'): a tendon around the axis runs on guides, over no pulley, \
                     so the taut pulley model does not apply to it"
                ))
            }
            Segment::EndLeft | Segment::PassLeft if side == Side::Left => Side::Left,
            Segment::EndRight | Segment::PassRight if side == Side::Right => Side::Right,
            Segment::DiagonalLeft | Segment::DiagonalRight => opposite(side),
            seg => {
                return Err(format!(
                    "route[{i}] ('{}') starts at the {} pivot of joint {} while the joint above is entered from the {} side; \
                     a cable can change sides only along a diagonal bar",
                    seg.word(),
                    word(if matches!(seg, Segment::PassLeft | Segment::EndLeft) { Side::Left } else { Side::Right }),
                    i + 1,
                    word(side)
                ))
            }
        };
        pulleys.push((i, start));
        side = start;
    }
    pulleys.reverse();
    Ok(CablePath { pulleys, end: (a + 1, cable.side) })
}

fn opposite(side: Side) -> Side {
    match side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
    }
}

fn word(side: Side) -> &'static str {
    match side {
        Side::Left => "left",
        Side::Right => "right",
    }
}

/// +1 where the cable passes a pulley on its right (a right pivot: it wraps turning
/// counter-clockwise), -1 on its left.
fn sigma(side: Side) -> f64 {
    match side {
        Side::Left => -1.0,
        Side::Right => 1.0,
    }
}

pub(crate) type Pt<D> = (D, D);

/// Left and right tips of the bars at levels 0..=levels, in the base frame (base bar along x).
fn pivots<D: DualNum<Primitive = f64> + Copy>(robot: &Robot, alpha: &[D], levels: usize) -> Vec<[Pt<D>; 2]> {
    let (l, b) = (robot.diagonal_length, robot.short_length);
    let half = 0.5 * b;
    let zero = D::from(0.0);
    let mut out = Vec::with_capacity(levels + 1);
    out.push([(D::from(-half), zero), (D::from(half), zero)]);
    let (mut origin, mut theta) = ((zero, zero), zero);
    for &a in &alpha[..levels] {
        let sh = shape(a, l, b);
        let (s, c) = theta.sin_cos();
        // the top-bar centre h u, u = (-sin(a/2), cos(a/2)) in the joint frame
        let (qx, qy) = (-(sh.h * sh.sin_half), sh.h * sh.cos_half);
        origin = (origin.0 + c * qx - s * qy, origin.1 + s * qx + c * qy);
        theta += a;
        let (s, c) = theta.sin_cos();
        out.push([(origin.0 - c * half, origin.1 - s * half), (origin.0 + c * half, origin.1 + s * half)]);
    }
    out
}

/// The tangent from node (q, sq) to node (p, s) (sides +1/-1, 0 for a point): its
/// direction and length. With D = p - q, its direction is D turned by beta,
/// |D| sin(beta) = -(s - sq) r, and its length |D| cos(beta).
fn tangent<D: DualNum<Primitive = f64> + Copy>(
    (q, sq): (Pt<D>, f64),
    (p, s): (Pt<D>, f64),
    r: f64,
) -> std::result::Result<(Pt<D>, D), String> {
    let (dx, dy) = (p.0 - q.0, p.1 - q.1);
    let dist = (dx * dx + dy * dy).sqrt();
    let sin_b = D::from(-(s - sq) * r) / dist;
    if !(sin_b.re().abs() < 1.0) {
        return Err(format!("two contacts closer than their tangent allows ({:.3e} m apart)", dist.re()));
    }
    let cos_b = (-(sin_b * sin_b) + 1.0).sqrt();
    let (ux, uy) = (dx / dist, dy / dist);
    Ok(((ux * cos_b - uy * sin_b, ux * sin_b + uy * cos_b), dist * cos_b))
}

/// The counter-clockwise angle from direction `a` to direction `b`, in (-pi, pi].
fn turn<D: DualNum<Primitive = f64> + Copy>(a: Pt<D>, b: Pt<D>) -> D {
    (a.0 * b.1 - a.1 * b.0).atan2(a.0 * b.0 + a.1 * b.1)
}

/// The direction of the ray the cable comes from, below the base: +y of the base frame.
fn ray<D: DualNum<Primitive = f64> + Copy>() -> Pt<D> {
    (D::from(0.0), D::from(1.0))
}

/// One contact of a path: the direction the cable arrives in, the angle it wraps
/// the pulley (in its wrapping sense; 0 at the end point), the direction it
/// leaves in and the length of the straight segment to the next contact (0 at the end).
pub(crate) struct Contact<D> {
    pub(crate) arrive: Pt<D>,
    pub(crate) wrap: D,
    pub(crate) leave: Pt<D>,
    pub(crate) segment: D,
}

/// The contacts of the path through `nodes` (centre and side: +1/-1 for a pulley,
/// 0 for the end point, last), from the ray along +y.
pub(crate) fn path_contacts<D: DualNum<Primitive = f64> + Copy>(
    nodes: &[(Pt<D>, f64)],
    r: f64,
) -> std::result::Result<Vec<Contact<D>>, String> {
    let mut out = Vec::with_capacity(nodes.len());
    let mut dir = ray::<D>();
    for (k, &(_, s)) in nodes.iter().enumerate() {
        let contact = match nodes.get(k + 1) {
            Some(&next) => {
                let (leave, segment) = tangent(nodes[k], next, r)?;
                Contact { arrive: dir, wrap: turn(dir, leave) * s, leave, segment }
            }
            None => Contact { arrive: dir, wrap: D::from(0.0), leave: dir, segment: D::from(0.0) },
        };
        dir = contact.leave;
        out.push(contact);
    }
    Ok(out)
}

/// The length of the path through `nodes` (up to a constant), and the wrap angle
/// at every node but the last, written into `wraps` (real parts).
fn path_length<D: DualNum<Primitive = f64> + Copy>(nodes: &[(Pt<D>, f64)], r: f64, wraps: &mut [f64]) -> std::result::Result<D, String> {
    // the ray along e = (0, 1) touches the first node at T = P + s r R(e), R(e) = (1, 0): e . T = P_y
    let mut length = nodes[0].0 .1;
    for (k, c) in path_contacts(nodes, r)?.iter().enumerate() {
        if k + 1 < nodes.len() {
            wraps[k] = c.wrap.re();
        }
        length += c.segment + c.wrap * r;
    }
    Ok(length)
}

/// Whether every pulley left out of `active` lies clear of the path (on its side, at least r from the cable).
fn clears(centres: &[Pt<f64>], sig: &[f64], active: &[bool], end: Pt<f64>, r: f64) -> std::result::Result<bool, String> {
    let nodes: Vec<(Pt<f64>, f64)> = contacts(centres, sig, active, end);
    let mut next = 0; // index in `nodes` of the next contact at or above pulley k
    for k in 0..centres.len() {
        if active[k] {
            next += 1;
            continue;
        }
        let (p, s) = nodes[next];
        // a point T of the cable line near pulley k and its direction d
        let (t, d) = if next == 0 {
            ((p.0 + s * r, p.1), ray::<f64>())
        } else {
            let (q, sq) = nodes[next - 1];
            let (d, _) = tangent((q, sq), (p, s), r)?;
            ((q.0 + sq * r * d.1, q.1 - sq * r * d.0), d)
        };
        // clear when sigma (P - T) . R(d) <= -r, R(d) = (d_y, -d_x) the right normal
        let c = centres[k];
        if sig[k] * ((c.0 - t.0) * d.1 - (c.1 - t.1) * d.0) > -r * (1.0 - 1e-9) - 1e-12 {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The contacts of a path: the active pulleys, then the end point.
fn contacts<D: Copy>(centres: &[Pt<D>], sig: &[f64], active: &[bool], end: Pt<D>) -> Vec<(Pt<D>, f64)> {
    (0..centres.len()).filter(|&k| active[k]).map(|k| (centres[k], sig[k])).chain([(end, 0.0)]).collect()
}

/// The pulleys a taut cable touches: a scan up the cable (as Graham's scan of a
/// convex hull) that drops the last contact while its wrap angle, between the
/// contact below it and the next pulley, is negative.
fn taut_contacts(centres: &[Pt<f64>], sig: &[f64], end: Pt<f64>, r: f64) -> std::result::Result<Vec<bool>, String> {
    let m = centres.len();
    let node = |k: usize| if k == m { (end, 0.0) } else { (centres[k], sig[k]) };
    let mut stack: Vec<usize> = Vec::with_capacity(m);
    for k in 0..=m {
        while let Some(&top) = stack.last() {
            let into = match stack.len() {
                1 => ray::<f64>(),
                len => tangent(node(stack[len - 2]), node(top), r)?.0,
            };
            let (out, _) = tangent(node(top), node(k), r)?;
            if sig[top] * turn(into, out) < -1e-12 {
                stack.pop();
            } else {
                break;
            }
        }
        if k < m {
            stack.push(k);
        }
    }
    let mut active = vec![false; m];
    for k in stack {
        active[k] = true;
    }
    Ok(active)
}

/// Contact of one cable at one pose.
#[derive(Clone, Debug, PartialEq)]
pub struct CableContact {
    /// (level, side) of each pulley, as in [`CablePath::pulleys`].
    pub pulleys: Vec<(usize, Side)>,
    /// Wrap angle of each pulley in the papers' model (every pulley in contact) [rad];
    /// negative where the papers' model assumes an arc the cable cannot have.
    pub wrapped_angles: Vec<f64>,
    /// Whether a taut cable touches each pulley.
    pub touched: Vec<bool>,
}

impl Robot {
    /// The path of cable `j`, or an error naming its route where it is not continuous.
    pub(crate) fn path_of(&self, j: usize) -> Result<&CablePath> {
        self.cable_paths[j].as_ref().map_err(|why| Error::invalid(format!("cables[{j}] ('{}')", self.cables[j].name), why.clone()))
    }

    pub(crate) fn centres<D: DualNum<Primitive = f64> + Copy>(&self, path: &CablePath, alpha: &[D]) -> (Vec<Pt<D>>, Vec<f64>, Pt<D>) {
        let tips = pivots(self, alpha, path.end.0);
        let at = |(level, side): (usize, Side)| tips[level][if side == Side::Left { 0 } else { 1 }];
        (path.pulleys.iter().map(|&p| at(p)).collect(), path.pulleys.iter().map(|&(_, s)| sigma(s)).collect(), at(path.end))
    }

    /// The pulleys a taut cable `j` touches at `alpha`, and its wrap angles with every pulley in contact.
    fn contact_of(&self, j: usize, alpha: &[f64]) -> Result<(Vec<bool>, Vec<f64>)> {
        let (centres, sig, end) = self.centres(self.path_of(j)?, alpha);
        let mut wrapped = vec![0.0; centres.len()];
        path_length(&contacts(&centres, &sig, &vec![true; centres.len()], end), self.pulley_radius, &mut wrapped)
            .map_err(|why| Error::numerical(format!("pulley contact of cable '{}'", self.cables[j].name), why))?;
        Ok((self.touched(j, alpha)?, wrapped))
    }

    /// The pulleys a taut cable `j` touches at `alpha`, checked clear of the path where it leaves them.
    fn touched(&self, j: usize, alpha: &[f64]) -> Result<Vec<bool>> {
        let (centres, sig, end) = self.centres(self.path_of(j)?, alpha);
        let r = self.pulley_radius;
        let fail = |why: String| Error::numerical(format!("pulley contact of cable '{}'", self.cables[j].name), why);
        let active = taut_contacts(&centres, &sig, end, r).map_err(fail)?;
        if !clears(&centres, &sig, &active, end, r).map_err(fail)? {
            // the cable would cross a pulley it left: a pose where the chain curls back on itself
            return Err(fail(format!("the taut cable crosses a pulley it does not touch at alpha = {alpha:?} (the chain curls back)")));
        }
        Ok(active)
    }

    /// The pulleys cable `j` touches in the robot's own contact model: all in the wrapped one.
    pub(crate) fn contacts_in_model(&self, j: usize, alpha: &[f64]) -> Result<Vec<bool>> {
        match self.pulley_contact {
            PulleyContact::Wrapped => Ok(vec![true; self.path_of(j)?.pulleys.len()]),
            PulleyContact::Taut => self.touched(j, alpha),
        }
    }

    /// Which pulleys each cable touches at `alpha` when taut, and the wrap angles the
    /// papers' model (every pulley in contact) gives them (see [`crate::model::pulleys`]).
    pub fn pulley_contact(&self, alpha: &[f64]) -> Result<Vec<CableContact>> {
        self.check_alpha(alpha)?;
        (0..self.n_cables())
            .map(|j| {
                let (touched, wrapped_angles) = self.contact_of(j, alpha)?;
                Ok(CableContact { pulleys: self.path_of(j)?.pulleys.clone(), wrapped_angles, touched })
            })
            .collect()
    }

    /// Variable length of a taut cable `j` (the taut model; `alpha` as dual numbers for its derivatives).
    pub(crate) fn taut_length<D: DualNum<Primitive = f64> + Copy>(&self, j: usize, alpha: &[D]) -> Result<D> {
        let re: Vec<f64> = alpha.iter().map(|a| a.re()).collect();
        let active = self.touched(j, &re)?;
        self.path_with(j, alpha, &active)
    }

    fn path_with<D: DualNum<Primitive = f64> + Copy>(&self, j: usize, alpha: &[D], active: &[bool]) -> Result<D> {
        let (centres, sig, end) = self.centres(self.path_of(j)?, alpha);
        let mut wraps = vec![0.0; centres.len()];
        path_length(&contacts(&centres, &sig, active, end), self.pulley_radius, &mut wraps)
            .map_err(|why| Error::numerical(format!("length of cable '{}'", self.cables[j].name), why))
    }

    /// The length of cable `j` at `alpha` along the path touching the pulleys of `active`
    /// (up to a constant), the wrap angles of those pulleys, and whether the others lie
    /// clear of it: a brute-force reference for the tests (a taut cable is the shortest
    /// such path with no negative wrap angle).
    #[doc(hidden)]
    pub fn path_touching(&self, j: usize, alpha: &[f64], active: &[bool]) -> Result<(f64, Vec<f64>, bool)> {
        self.check_alpha(alpha)?;
        let (centres, sig, end) = self.centres(self.path_of(j)?, alpha);
        crate::error::check_vector("active", &vec![0.0; active.len()], centres.len())?;
        let fail = |why: String| Error::numerical("path", why);
        let nodes = contacts(&centres, &sig, active, end);
        let mut wraps = vec![0.0; nodes.len() - 1];
        let length = path_length(&nodes, self.pulley_radius, &mut wraps).map_err(fail)?;
        Ok((length, wraps, clears(&centres, &sig, active, end, self.pulley_radius).map_err(fail)?))
    }

    /// The path length with every pulley in contact (the papers' model written as a path; for the tests).
    #[doc(hidden)]
    pub fn wrapped_path_length(&self, j: usize, alpha: &[f64]) -> Result<f64> {
        self.check_alpha(alpha)?;
        let m = self.path_of(j)?.pulleys.len();
        self.path_with(j, alpha, &vec![true; m])
    }

    /// Taut cable `j` at (alpha, alpha_dot): its length, -dl/dalpha into `column`
    /// (a column of Z) and -alpha_dot^T (d2 l/dalpha2) alpha_dot ((Z_dot^T alpha_dot)_j).
    pub(crate) fn taut_cable_into(&self, j: usize, alpha: &[f64], alpha_dot: &[f64], column: &mut [f64]) -> Result<(f64, f64)> {
        let reach = self.cables[j].attach + 1; // joints above the attachment do not move the cable
        let mut seed: Vec<Dual64> = alpha.iter().map(|&a| Dual64::from_re(a)).collect();
        let mut length = 0.0;
        column.fill(0.0);
        for i in 0..reach {
            seed[i].eps = 1.0;
            let l = self.taut_length(j, &seed)?;
            seed[i].eps = 0.0;
            column[i] = -l.eps;
            length = l.re;
        }
        // along alpha_dot: d2/dt2 l(alpha + t alpha_dot) = alpha_dot^T H alpha_dot
        let along: Vec<Dual2_64> = alpha.iter().zip(alpha_dot).map(|(&a, &v)| Dual2_64::new(a, v, 0.0)).collect();
        let curvature = self.taut_length(j, &along)?.v2;
        Ok((length, -curvature))
    }
}
